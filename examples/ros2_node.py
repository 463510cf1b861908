"""A minimal ROS 2 node: subscribe to a pose topic, publish refshaper's reference at a fixed rate
==============================================================================================

The node (``rclpy``) subscribes to ``geometry_msgs/PoseStamped`` on ``--topic`` (default ``/setpoint/pose``), feeds
the last pose received to ``refshaper.Tracker`` every tick of a fixed-rate timer (``--rate``, default 100 Hz) and
publishes the reference's pose, velocity and acceleration on ``/refshaper/reference/{pose,twist,accel}``
(``geometry_msgs/PoseStamped``, ``TwistStamped``, ``AccelStamped``), within the vehicle's limits (``--vehicle``, a
preset; default PX4's multicopter). The frame is the input's (ENU, REP 103).

The loop itself, :class:`ReferenceLoop`, holds no ROS: ``--bag BAG`` drives it from a recorded bag instead (read the
topic, tick at the rate over the bag's stamps, write the reference as a ROS 2 bag with ``refshaper``'s writer),
which is how the test suite runs it without ROS. Without ``--bag`` and without rclpy, it writes a small demo bag
(a noisy square) and drives the loop from it.

Run: ``python examples/ros2_node.py`` (a sourced ROS 2 environment), or ``python examples/ros2_node.py --bag BAG
--topic /mavros/local_position/pose``. Needs ``pip install "refshaper[ros]"`` for the bags.
"""

import argparse

import numpy as np

import refshaper as rs
from _common import SMALL, out_dir
from refshaper.missions.readers.rosbag import enu_to_local, local_to_enu
from refshaper.vehicles.vehicle import PRESETS


class ReferenceLoop:
    """The node's logic without ROS: poses in (ENU, stamps in ns), the reference out at every tick.

    Positions are turned into the missions' axes (North, Up, East: the vehicle's vertical limits apply to Up) and the
    reference back into the frame's, so the loop is the streaming twin of ``refshaper smooth`` on a bag.
    """

    def __init__(self, vehicle_name: str = "px4-multicopter", rate_hz: float = 100.0):
        self.dt = 1.0 / rate_hz
        self.tracker = rs.Tracker(PRESETS[vehicle_name].limits(), dt=self.dt, nan_policy="hold")
        self.latest = None

    def on_pose(self, position_enu) -> None:
        """A pose message arrived: keep its position (the last one received is what the next tick sees)."""
        self.latest = enu_to_local(np.asarray(position_enu, dtype=float).reshape(1, 3))[0]

    def tick(self):
        """One timer tick: ``(x, dx, ddx)`` in the frame's ENU axes, or None before the first pose."""
        if self.latest is None:
            return None
        x, dx, ddx = self.tracker.update(self.latest)
        return tuple(local_to_enu(np.asarray(v).reshape(1, 3))[0] for v in (x, dx, ddx))


def run_bag(path, topic=None, rate_hz=100.0, vehicle="px4-multicopter", out=None):
    """Drive :class:`ReferenceLoop` from a bag: the ticks at ``rate_hz`` from the first stamp to the last, each seeing
    the messages stamped up to it; write the reference as a bag. Returns (stamps in ns, x, dx, ddx, output path)."""
    from refshaper.missions.readers.rosbag import read_rosbag
    from refshaper.missions.rosbag_out import held_yaw, write_reference_bag

    stream = read_rosbag(path, topic=topic)
    loop = ReferenceLoop(vehicle, rate_hz)
    enu = stream.enu()
    ticks = np.arange(0.0, stream.t[-1] + 0.5 * loop.dt, loop.dt)
    rows, k = [], 0
    for tick in ticks:
        while k < len(stream) and stream.t[k] <= tick:
            loop.on_pose(enu[k])
            k += 1
        rows.append(loop.tick())
    x, dx, ddx = (np.array([r[i] for r in rows]) for i in range(3))
    out = out_dir() / "reference_bag" if out is None else out
    write_reference_bag(out, t=ticks, position=x, velocity=dx, acceleration=ddx, planned=None,
                        yaw=held_yaw(stream.t, stream.yaw, ticks), stamp0_ns=stream.stamp0_ns,
                        frame_id=stream.frame_id or "map")
    return stream.stamp0_ns + np.rint(ticks * 1e9).astype(np.int64), x, dx, ddx, out


def demo_bag(path):
    """A small bag of noisy PoseStamped setpoints around a 10 m square (the input when there is neither ROS nor a bag)."""
    from refshaper.missions.rosbag_out import write_reference_bag

    rng = np.random.default_rng(1)
    t = np.arange(0.0, 8.0 if SMALL else 40.0, 0.05)
    corners = np.array([[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]], dtype=float)
    s = (t / t[-1]) * 4
    leg = np.minimum(s.astype(int), 3)
    xy = corners[leg] + (s - leg)[:, None] * (corners[leg + 1] - corners[leg])
    pos = np.column_stack([xy, np.full(t.size, 2.0)]) + rng.normal(0.0, 0.05, (t.size, 3))
    zero = np.zeros_like(pos)
    return write_reference_bag(path, t=t, position=pos, velocity=zero, acceleration=zero,
                               stamp0_ns=1_700_000_000_000_000_000)


def spin_node(topic, rate_hz, vehicle):  # pragma: no cover - needs a ROS 2 installation
    import rclpy
    from geometry_msgs.msg import AccelStamped, PoseStamped, TwistStamped
    from rclpy.node import Node

    class ReferenceNode(Node):
        def __init__(self):
            super().__init__("refshaper_reference")
            self.loop = ReferenceLoop(vehicle, rate_hz)
            self.frame_id = "map"
            self.create_subscription(PoseStamped, topic, self.on_pose, 10)
            self.pubs = {name: self.create_publisher(typ, f"/refshaper/reference/{name}", 10)
                         for name, typ in (("pose", PoseStamped), ("twist", TwistStamped), ("accel", AccelStamped))}
            self.create_timer(1.0 / rate_hz, self.on_tick)

        def on_pose(self, msg):
            p = msg.pose.position
            self.frame_id = msg.header.frame_id or self.frame_id
            self.loop.on_pose((p.x, p.y, p.z))

        def on_tick(self):
            out = self.loop.tick()
            if out is None:
                return
            x, dx, ddx = out
            stamp = self.get_clock().now().to_msg()
            pose, twist, accel = PoseStamped(), TwistStamped(), AccelStamped()
            for m in (pose, twist, accel):
                m.header.stamp, m.header.frame_id = stamp, self.frame_id
            pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = map(float, x)
            pose.pose.orientation.w = 1.0
            twist.twist.linear.x, twist.twist.linear.y, twist.twist.linear.z = map(float, dx)
            accel.accel.linear.x, accel.accel.linear.y, accel.accel.linear.z = map(float, ddx)
            for name, m in (("pose", pose), ("twist", twist), ("accel", accel)):
                self.pubs[name].publish(m)

    rclpy.init()
    node = ReferenceNode()
    try:
        rclpy.spin(node)
    finally:
        node.destroy_node()
        rclpy.shutdown()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)  # the gallery runs it bare
    ap.add_argument("--bag", help="drive the loop from this bag instead of ROS")
    ap.add_argument("--topic", default=None, help="the pose topic (node default /setpoint/pose)")
    ap.add_argument("--rate", type=float, default=100.0, help="Hz")
    ap.add_argument("--vehicle", default="px4-multicopter", choices=sorted(PRESETS))
    args = ap.parse_args(argv)
    bag = args.bag
    if bag is None:
        try:
            import rclpy  # noqa: F401
        except ImportError:
            bag = demo_bag(out_dir() / "demo_input_bag")
            print(f"rclpy not found: the loop driven by a demo bag, {bag}")
        else:
            if not SMALL:
                spin_node(args.topic or "/setpoint/pose", args.rate, args.vehicle)
                return
            bag = demo_bag(out_dir() / "demo_input_bag")
    stamps, x, dx, ddx, out = run_bag(bag, args.topic, args.rate, args.vehicle)
    print(f"{len(stamps)} ticks at {args.rate:g} Hz: |v| <= {np.abs(dx).max():.3f} m/s, |a| <= {np.abs(ddx).max():.3f} "
          f"m/s^2 (limits {PRESETS[args.vehicle].v_max:g}, {PRESETS[args.vehicle].accel_max:g})")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()  # (no sys.exit: the gallery runs the script inside the documentation build)
