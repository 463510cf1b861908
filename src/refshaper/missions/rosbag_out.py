"""The reference as a ROS 2 bag (MCAP storage, via the optional ``rosbags`` package): Foxglove opens the ``.mcap``
file, ``ros2 bag play`` the directory.

Topics (``docs/data.md``), every message stamped (header and bag time alike) ``stamp0_ns + t``:

* ``/refshaper/reference/pose`` ``geometry_msgs/msg/PoseStamped``: the reference's position and its yaw: the heading
  reference where the result has one (a mission that gives a heading, a log's setpoint yaw, a bag's orientation;
  ``SmoothResult.heading``), else a bag input's yaw held, otherwise the identity orientation;
* ``/refshaper/reference/twist`` ``geometry_msgs/msg/TwistStamped``: its velocity (``linear``; ``angular`` 0);
* ``/refshaper/reference/accel`` ``geometry_msgs/msg/AccelStamped``: its acceleration;
* ``/refshaper/reference/path`` and ``/refshaper/plan/path`` ``nav_msgs/msg/Path``: the smoothed and the planned path,
  one message each at the first stamp (at most :data:`MAX_PATH_POSES` poses, every k-th sample and the last), with a
  latched QoS (transient local, reliable, depth 1) so that a late subscriber of a replay still gets them;
* ``/refshaper/limits`` ``diagnostic_msgs/msg/DiagnosticArray``: the limits check (level OK or ERROR, the worst value
  of each quantity against its limit), once at the first stamp, latched.

The positions are in the frame given (``frame_id``; ENU axes, or NED for a ``*_ned`` frame), the velocity and the
acceleration in the same frame (not the body's: ``TwistStamped`` says its frame in its header).
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from .._optional import import_optional
from ..errors import InputError
from .readers.ros_frames import yaw_of_heading
from .readers.rosbag import enu_to_local, local_to_enu

__all__ = ["write_reference_bag", "write_smooth_bag", "write_record_bag", "held_yaw", "NO_CLOCK_STAMP0_NS", "TOPICS", "LATCHED", "MAX_PATH_POSES", "BAG_DIRECTORY"]

#: Topic name -> message type of the bag written.
TOPICS = {
    "/refshaper/reference/pose": "geometry_msgs/msg/PoseStamped",
    "/refshaper/reference/twist": "geometry_msgs/msg/TwistStamped",
    "/refshaper/reference/accel": "geometry_msgs/msg/AccelStamped",
    "/refshaper/reference/path": "nav_msgs/msg/Path",
    "/refshaper/plan/path": "nav_msgs/msg/Path",
    "/refshaper/limits": "diagnostic_msgs/msg/DiagnosticArray",
}
#: Topics written once, at the first stamp, with a latched QoS.
LATCHED = ("/refshaper/reference/path", "/refshaper/plan/path", "/refshaper/limits")
#: Most poses in one nav_msgs/Path message (a path is drawn, not replayed: 60000 poses of a 10-minute reference at
#: 100 Hz would be a 5 MB message).
MAX_PATH_POSES = 10_000
#: Bag time (ns) of ``t = 0`` for an input without a clock (a mission): 1 s, as a zero stamp means "no time" in ROS
#: (tf2 reads it as "the latest", bag readers as unset).
NO_CLOCK_STAMP0_NS = 1_000_000_000
#: Name of the bag directory ``smooth --rosbag-out`` writes beside ``reference.csv``.
BAG_DIRECTORY = "reference_bag"


def _stores():
    ts = import_optional("rosbags.typesys", extra="ros", package="rosbags")
    r2 = import_optional("rosbags.rosbag2", extra="ros", package="rosbags")
    itf = import_optional("rosbags.interfaces", extra="ros", package="rosbags")
    return ts.get_typestore(ts.Stores.ROS2_JAZZY), r2, itf


def _latched(itf):
    zero = itf.QosTime(0, 0)
    return [itf.Qos(itf.QosHistory.KEEP_LAST, 1, itf.QosReliability.RELIABLE, itf.QosDurability.TRANSIENT_LOCAL,
                    zero, zero, itf.QosLiveliness.AUTOMATIC, zero, False)]


def _array(name: str, a, n: int) -> np.ndarray:
    out = np.asarray(a, dtype=np.float64)
    if out.shape != (n, 3):
        raise InputError(f"write_reference_bag: {name} must have shape ({n}, 3), got {out.shape}")
    return out


def write_reference_bag(path: str | os.PathLike, *, t, position, velocity, acceleration, planned=None, yaw=None,
                        stamp0_ns: int = NO_CLOCK_STAMP0_NS, frame_id: str = "map", limits: dict | None = None) -> Path:
    """Write a reference as a ROS 2 bag directory ``path`` (MCAP storage; the module docstring lists the topics).

    Parameters
    ----------
    path : path-like
        The bag directory to create (must not exist); it holds ``metadata.yaml`` and ``<name>.mcap``.
    t : array_like (n,)
        s from ``stamp0_ns``, increasing.
    position, velocity, acceleration : array_like (n, 3)
        m, m/s, m/s^2 in the frame's own axes (x, y, z).
    planned : array_like (n, 3), optional
        The plan the reference smooths (``chi``), for ``/refshaper/plan/path``.
    yaw : array_like (n,), optional
        rad; NaN (or None) writes the identity orientation.
    stamp0_ns : int
        The time of ``t = 0`` on the bag's clock, ns (the input's first stamp), > 0 (a zero stamp is "no time").
    frame_id : str
    limits : dict, optional
        ``{"ok": bool, "message": str, "values": {key: text}}`` for ``/refshaper/limits``.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    t = np.asarray(t, dtype=np.float64)
    n = t.size
    if t.ndim != 1 or n < 1 or not np.isfinite(t).all():
        raise InputError("write_reference_bag: t must be a non-empty vector of finite times")
    pos, vel, acc = (_array(k, a, n) for k, a in (("position", position), ("velocity", velocity),
                                                   ("acceleration", acceleration)))
    plan = None if planned is None else _array("planned", planned, n)
    yaws = np.full(n, np.nan) if yaw is None else np.asarray(yaw, dtype=np.float64).reshape(n)
    stamps = int(stamp0_ns) + np.rint(t * 1e9).astype(np.int64)
    if stamps[0] <= 0:
        raise InputError(f"write_reference_bag: the first stamp must be > 0 ns (0 is 'no time' in ROS), got {stamps[0]}")
    if np.any(np.diff(stamps) <= 0):
        raise InputError("write_reference_bag: the stamps must increase (t is finer than a nanosecond)")
    store, r2, itf = _stores()
    T = store.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    Vec, Point, Quat = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Point"], T["geometry_msgs/msg/Quaternion"]
    Pose, PoseStamped = T["geometry_msgs/msg/Pose"], T["geometry_msgs/msg/PoseStamped"]
    Twist, TwistStamped = T["geometry_msgs/msg/Twist"], T["geometry_msgs/msg/TwistStamped"]
    Accel, AccelStamped = T["geometry_msgs/msg/Accel"], T["geometry_msgs/msg/AccelStamped"]
    PathMsg = T["nav_msgs/msg/Path"]
    zero = Vec(x=0.0, y=0.0, z=0.0)

    def header(ns: int):
        return Header(stamp=Time(sec=int(ns // 1_000_000_000), nanosec=int(ns % 1_000_000_000)), frame_id=frame_id)

    def pose(k: int, p: np.ndarray):
        y = yaws[k]
        q = (Quat(x=0.0, y=0.0, z=0.0, w=1.0) if not math.isfinite(y)
             else Quat(x=0.0, y=0.0, z=math.sin(0.5 * y), w=math.cos(0.5 * y)))
        return PoseStamped(header=header(stamps[k]), pose=Pose(position=Point(x=p[0], y=p[1], z=p[2]), orientation=q))

    def path_msg(points: np.ndarray):
        keep = np.unique(np.r_[np.arange(0, n, max(1, math.ceil(n / MAX_PATH_POSES))), n - 1])
        return PathMsg(header=header(stamps[0]), poses=[pose(int(k), points[k]) for k in keep])

    p = Path(path)
    ser = store.serialize_cdr
    writer = r2.Writer(p, version=9, storage_plugin=r2.StoragePlugin.MCAP)
    with writer:
        conns = {name: writer.add_connection(name, typ, typestore=store,
                                             offered_qos_profiles=_latched(itf) if name in LATCHED else ())
                 for name, typ in TOPICS.items()}
        first = int(stamps[0])
        writer.write(conns["/refshaper/reference/path"], first, ser(path_msg(pos), TOPICS["/refshaper/reference/path"]))
        if plan is not None:
            writer.write(conns["/refshaper/plan/path"], first, ser(path_msg(plan), TOPICS["/refshaper/plan/path"]))
        if limits is not None:
            writer.write(conns["/refshaper/limits"], first, ser(_diagnostics(T, header(first), limits),
                                                                TOPICS["/refshaper/limits"]))
        for k in range(n):
            ns = int(stamps[k])
            writer.write(conns["/refshaper/reference/pose"], ns, ser(pose(k, pos[k]), TOPICS["/refshaper/reference/pose"]))
            v, a = vel[k], acc[k]
            writer.write(conns["/refshaper/reference/twist"], ns,
                         ser(TwistStamped(header=header(ns), twist=Twist(linear=Vec(x=v[0], y=v[1], z=v[2]),
                                                                         angular=zero)),
                             TOPICS["/refshaper/reference/twist"]))
            writer.write(conns["/refshaper/reference/accel"], ns,
                         ser(AccelStamped(header=header(ns), accel=Accel(linear=Vec(x=a[0], y=a[1], z=a[2]),
                                                                         angular=zero)),
                             TOPICS["/refshaper/reference/accel"]))
    return p


def _diagnostics(T, header, limits: dict):
    Status, KeyValue = T["diagnostic_msgs/msg/DiagnosticStatus"], T["diagnostic_msgs/msg/KeyValue"]
    level = Status.OK if limits.get("ok") else Status.ERROR
    values = [KeyValue(key=str(k), value=str(v)) for k, v in limits.get("values", {}).items()]
    status = Status(level=level, name="refshaper: limits", message=str(limits.get("message", "")),
                    hardware_id="refshaper", values=values)
    return T["diagnostic_msgs/msg/DiagnosticArray"](header=header, status=[status])


def held_yaw(t_in: np.ndarray, yaw: np.ndarray | None, t_out: np.ndarray) -> np.ndarray | None:
    """The input's yaw at the times ``t_out``, the last sample received (zero-order hold, as the positions)."""
    if yaw is None:
        return None
    k = np.clip(np.searchsorted(t_in, t_out, side="right") - 1, 0, len(t_in) - 1)
    return np.asarray(yaw)[k]


def write_smooth_bag(result, path: str | os.PathLike) -> Path:
    """Write a :class:`refshaper.missions.result.SmoothResult` as a reference bag (:func:`write_reference_bag`).

    From a bag (``smooth_bag``), stamped like the input (its first stamp plus the reference's time), in its frame,
    with its yaw held (the heading reference's yaw when the result has one: a mission's heading, a stream's); from a PX4 log, on the log's clock (``info["stamp0_ns"]``: its start, microseconds since boot);
    from a mission, from :data:`NO_CLOCK_STAMP0_NS`; both in the frame ``map`` (ENU about the home position).
    """
    bag = result.info.get("rosbag")
    t0 = float(result.info.get("t0", 0.0))
    frame = "ENU" if bag is None else bag["frame"]
    yaw: np.ndarray | None = None
    if result.heading is not None:  # the heading reference, in the frame's yaw
        yaw = yaw_of_heading(result.heading.yaw, frame)
    elif bag is not None:
        yaw = held_yaw(bag["t"], bag["yaw"], t0 + result.t)
    rep = result.limits_check
    values = {c["name"]: f"{c['worst']:.6g} / {c['limit']:.6g}" for c in rep.checks}
    values.update({"vehicle": str(result.vehicle.name), "shaper": result.shaper, "source": result.source})
    limits = {"ok": bool(rep.all_within),
              "message": "within the limits" if rep.all_within else "LIMITS EXCEEDED", "values": values}
    return write_reference_bag(path, t=t0 + result.t, position=local_to_enu(result.position, frame),
                               velocity=local_to_enu(result.velocity, frame),
                               acceleration=local_to_enu(result.acceleration, frame),
                               planned=local_to_enu(result.chi, frame), yaw=yaw,
                               stamp0_ns=_stamp0(result, bag, t0), frame_id="map" if bag is None else (bag["frame_id"] or "map"), limits=limits)


def _stamp0(result, bag, t0: float) -> int:
    """The bag time of the result's ``t = 0``: the input's clock (a bag's first stamp, a log's start), or
    :data:`NO_CLOCK_STAMP0_NS` for a mission, and for a log whose clock would put the first sample at 0."""
    if bag is not None:
        return int(bag["stamp0_ns"])
    clock = result.info.get("stamp0_ns")
    if clock is None or clock + round(t0 * 1e9) <= 0:
        return NO_CLOCK_STAMP0_NS
    return int(clock)


def write_record_bag(path: str | os.PathLike, *, t, x, dx, ddx, record, bag=None, limits: dict | None = None) -> Path:
    """Write an estimate of a ``compare --input`` record (columns ``x, y, z``, z up) as a reference bag.

    ``record`` is the input the method saw (``/refshaper/plan/path``); ``bag`` the
    :class:`~refshaper.missions.readers.rosbag.BagStream` of a bag input (its first stamp, frame and yaw), or None
    for a CSV record (stamped from :data:`NO_CLOCK_STAMP0_NS`, frame ``map``).
    """
    t = np.asarray(t, dtype=np.float64)
    frame = "ENU" if bag is None else bag.frame

    def out(a):
        return local_to_enu(enu_to_local(a), frame)

    dd = np.zeros_like(np.asarray(x, dtype=np.float64)) if ddx is None else ddx
    d = np.zeros_like(np.asarray(x, dtype=np.float64)) if dx is None else dx
    return write_reference_bag(path, t=t, position=out(x), velocity=out(d), acceleration=out(dd), planned=out(record),
                               yaw=None if bag is None else held_yaw(bag.t, bag.yaw, t),
                               stamp0_ns=NO_CLOCK_STAMP0_NS if bag is None else bag.stamp0_ns,
                               frame_id="map" if bag is None else (bag.frame_id or "map"), limits=limits)
