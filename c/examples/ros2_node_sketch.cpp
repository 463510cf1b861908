/*
 * ros2_node_sketch.cpp -- a SKETCH of the tracking generator as a ROS 2 node (rclcpp; not built here: it needs a
 * ROS 2 workspace, see c/examples/README.md). The setpoint subscription only stores the latest setpoint; a wall
 * timer at the fixed rate shapes it and publishes position, velocity and acceleration, so the output rate does not
 * depend on the input's. The rs_tracker is a member: no allocation in the loop, one per node instance.
 */
#include <chrono>
#include <cmath>
#include <memory>

#include <geometry_msgs/msg/point_stamped.hpp>
#include <rclcpp/rclcpp.hpp>
#include <trajectory_msgs/msg/multi_dof_joint_trajectory_point.hpp>

extern "C" {
#include "refshaper.h"
}

class RefShaperNode : public rclcpp::Node
{
public:
	RefShaperNode() : Node("refshaper")
	{
		const double dt = declare_parameter("dt", 0.01);
		const double v = declare_parameter("v_max", 8.0), a = declare_parameter("accel_max", 3.0);
		const double j = declare_parameter("jerk_max", 4.0);
		const double vv[3] = {v, v, v}, aa[3] = {a, a, a}, jj[3] = {j, j, j};
		rs_tracker_options opt = RS_TRACKER_OPTIONS_DEFAULT;
		opt.nan_policy = RS_NAN_HOLD;
		const int rc = rs_tracker_init_opt(&tracker_, 3, vv, aa, jj, dt, nullptr, &opt);
		if (rc != RS_OK) {
			throw std::invalid_argument(rs_strerror(rc));   /* bad parameters: the node does not start */
		}
		sub_ = create_subscription<geometry_msgs::msg::PointStamped>(
			"setpoint", rclcpp::SensorDataQoS(), [this](geometry_msgs::msg::PointStamped::ConstSharedPtr m) {
				setpoint_[0] = m->point.x;
				setpoint_[1] = m->point.y;
				setpoint_[2] = m->point.z;
				have_ = true;
			});
		pub_ = create_publisher<trajectory_msgs::msg::MultiDOFJointTrajectoryPoint>("reference", 10);
		timer_ = create_wall_timer(std::chrono::duration<double>(dt), [this] { tick(); });
	}

private:
	void tick()
	{
		if (!have_) {
			return;
		}
		double x[3], dx[3], ddx[3];
		const int rc = rs_tracker_update(&tracker_, setpoint_, x, dx, ddx);
		if (rc != RS_OK) {
			RCLCPP_WARN_THROTTLE(get_logger(), *get_clock(), 1000, "refshaper: %s", rs_strerror(rc));
			return;
		}
		trajectory_msgs::msg::MultiDOFJointTrajectoryPoint out;
		out.transforms.resize(1);
		out.velocities.resize(1);
		out.accelerations.resize(1);
		out.transforms[0].translation.x = x[0];
		out.transforms[0].translation.y = x[1];
		out.transforms[0].translation.z = x[2];
		out.transforms[0].rotation.w = 1.0;
		out.velocities[0].linear.x = dx[0];
		out.velocities[0].linear.y = dx[1];
		out.velocities[0].linear.z = dx[2];
		out.accelerations[0].linear.x = ddx[0];
		out.accelerations[0].linear.y = ddx[1];
		out.accelerations[0].linear.z = ddx[2];
		pub_->publish(out);
	}

	rs_tracker tracker_{};
	double setpoint_[3]{};
	bool have_{false};
	rclcpp::Subscription<geometry_msgs::msg::PointStamped>::SharedPtr sub_;
	rclcpp::Publisher<trajectory_msgs::msg::MultiDOFJointTrajectoryPoint>::SharedPtr pub_;
	rclcpp::TimerBase::SharedPtr timer_;
};

int main(int argc, char **argv)
{
	rclcpp::init(argc, argv);
	rclcpp::spin(std::make_shared<RefShaperNode>());
	rclcpp::shutdown();
	return 0;
}
