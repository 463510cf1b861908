/*
 * px4_module_sketch.cpp -- a SKETCH of the tracking generator as a PX4 module (not built here: it needs the PX4
 * tree; see c/examples/README.md for where it goes and what to check). It shows the three things that matter:
 *
 *   1. the rs_tracker lives in the module object (no heap, no global state: one per vehicle, re-entrant);
 *   2. it runs on a scheduled work item at a fixed rate, taking the LATEST raw setpoint each cycle;
 *   3. every return code is handled: init errors refuse to start, update errors (only a first setpoint that is
 *      not finite, with the hold policy) skip the cycle without publishing.
 *
 * Topics: the raw setpoints arrive on a trajectory_setpoint instance of their own (here: an offboard source
 * remapped to instance 1); the shaped position, velocity and acceleration go out on trajectory_setpoint, which the
 * multicopter position controller follows. Limits from the module's parameters (MPC_XY_VEL_MAX, MPC_ACC_HOR,
 * MPC_JERK_MAX, MPC_Z_VEL_MAX_UP, MPC_Z_VEL_MAX_DN, MPC_ACC_UP_MAX). Axes are PX4's NED: the vertical axis is 2,
 * pointing down, so climb is the negative direction (v_up_max bounds -vz).
 */
#include <px4_platform_common/module.h>
#include <px4_platform_common/module_params.h>
#include <px4_platform_common/px4_work_queue/ScheduledWorkItem.hpp>
#include <uORB/Publication.hpp>
#include <uORB/Subscription.hpp>
#include <uORB/topics/trajectory_setpoint.h>

extern "C" {
#include "refshaper.h"
}

class RefShaper : public ModuleBase<RefShaper>, public ModuleParams, public px4::ScheduledWorkItem
{
public:
	RefShaper() : ModuleParams(nullptr), ScheduledWorkItem(MODULE_NAME, px4::wq_configurations::nav_and_controllers) {}

	bool init()
	{
		const double v[3] = {_xy_vel.get(), _xy_vel.get(), _z_vel_dn.get()};  /* +z is down in NED */
		const double a[3] = {_acc_hor.get(), _acc_hor.get(), _acc_up.get()};
		const double j[3] = {_jerk.get(), _jerk.get(), _jerk.get()};
		rs_tracker_options opt = RS_TRACKER_OPTIONS_DEFAULT;
		opt.nan_policy = RS_NAN_HOLD;        /* a NaN field (PX4's "not set") holds that axis */
		opt.vertical_axis = 2;
		opt.v_up_max = _z_vel_dn.get();      /* the positive direction of axis 2 is down */
		opt.v_down_max = _z_vel_up.get();    /* ... so the negative bound is the climb speed */
		const int rc = rs_tracker_init_opt(&_tracker, 3, v, a, j, kDt, nullptr, &opt);
		if (rc != RS_OK) {
			PX4_ERR("refshaper: %s", rs_strerror(rc));   /* bad parameters: do not start */
			return false;
		}
		ScheduleOnInterval(static_cast<uint32_t>(kDt * 1e6));  /* 100 Hz */
		return true;
	}

	void Run() override
	{
		if (should_exit()) {
			ScheduleClear();
			exit_and_cleanup();
			return;
		}
		trajectory_setpoint_s raw;
		if (_raw_sub.copy(&raw)) {          /* the latest raw setpoint; if none is new, the last one is held */
			for (int i = 0; i < 3; ++i) {
				_setpoint[i] = raw.position[i];
			}
			_have_setpoint = true;
		}
		if (!_have_setpoint) {
			return;
		}
		double x[3], dx[3], ddx[3];
		const int rc = rs_tracker_update(&_tracker, _setpoint, x, dx, ddx);
		if (rc != RS_OK) {                  /* a first setpoint that is not finite: wait for a valid one */
			PX4_WARN("refshaper: %s", rs_strerror(rc));
			return;
		}
		trajectory_setpoint_s out{};
		out.timestamp = hrt_absolute_time();
		for (int i = 0; i < 3; ++i) {
			out.position[i] = static_cast<float>(x[i]);
			out.velocity[i] = static_cast<float>(dx[i]);
			out.acceleration[i] = static_cast<float>(ddx[i]);
			out.jerk[i] = NAN;
		}
		out.yaw = raw.yaw;
		out.yawspeed = NAN;
		_shaped_pub.publish(out);
	}

	/* ModuleBase boilerplate (task_spawn, custom_command, print_usage) as in any PX4 work-queue module */
	static int task_spawn(int argc, char *argv[]);
	static int custom_command(int argc, char *argv[]);
	static int print_usage(const char *reason = nullptr);

private:
	static constexpr double kDt = 0.01;
	rs_tracker _tracker{};                   /* 3.6 kB inside the module object */
	double _setpoint[3]{};
	bool _have_setpoint{false};
	uORB::Subscription _raw_sub{ORB_ID(trajectory_setpoint), 1};
	uORB::Publication<trajectory_setpoint_s> _shaped_pub{ORB_ID(trajectory_setpoint)};

	DEFINE_PARAMETERS(
		(ParamFloat<px4::params::MPC_XY_VEL_MAX>) _xy_vel,
		(ParamFloat<px4::params::MPC_Z_VEL_MAX_UP>) _z_vel_up,
		(ParamFloat<px4::params::MPC_Z_VEL_MAX_DN>) _z_vel_dn,
		(ParamFloat<px4::params::MPC_ACC_HOR>) _acc_hor,
		(ParamFloat<px4::params::MPC_ACC_UP_MAX>) _acc_up,
		(ParamFloat<px4::params::MPC_JERK_MAX>) _jerk
	)
};
