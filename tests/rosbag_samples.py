"""Small bags for the tests, written with ``rosbags``: every format, every message type the reader takes.

``write_bag(path, fmt, msgtype, stamps_ns, positions, ...)`` writes one topic; ``fmt`` is ``"ros1"`` (a ``.bag``
file), ``"sqlite3"`` or ``"mcap"`` (ROS 2 bag directories). Positions are (x, y, z) of the message's frame.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

FORMATS = ("ros1", "sqlite3", "mcap")
TYPES = ("geometry_msgs/msg/PoseStamped", "geometry_msgs/msg/PoseWithCovarianceStamped", "nav_msgs/msg/Odometry",
         "geometry_msgs/msg/TransformStamped", "tf2_msgs/msg/TFMessage", "geometry_msgs/msg/PointStamped")
_TF_MSG = "geometry_msgs/TransformStamped[] transforms\n"


def _store(fmt: str):
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS1_NOETIC if fmt == "ros1" else Stores.ROS2_HUMBLE)
    if "tf2_msgs/msg/TFMessage" not in store.types:
        store.register(get_types_from_msg(_TF_MSG, "tf2_msgs/msg/TFMessage"))
    return store


def make_message(store, msgtype: str, stamp_ns: int, p, *, yaw: float = 0.0, body_velocity=(0.0, 0.0, 0.0),
                 frame_id: str = "map", child: str = "base_link"):
    """One message of ``msgtype`` at ``stamp_ns`` with position ``p`` and orientation ``yaw`` about z."""
    T = store.types
    hk = {"stamp": T["builtin_interfaces/msg/Time"](sec=int(stamp_ns // 10**9), nanosec=int(stamp_ns % 10**9)),
          "frame_id": frame_id}
    if "seq" in T["std_msgs/msg/Header"].__dataclass_fields__:
        hk["seq"] = 0
    header = T["std_msgs/msg/Header"](**hk)
    point = T["geometry_msgs/msg/Point"](x=float(p[0]), y=float(p[1]), z=float(p[2]))
    q = T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))
    pose = T["geometry_msgs/msg/Pose"](position=point, orientation=q)
    cov = np.zeros(36)
    if msgtype == "geometry_msgs/msg/PoseStamped":
        return T[msgtype](header=header, pose=pose)
    if msgtype == "geometry_msgs/msg/PoseWithCovarianceStamped":
        return T[msgtype](header=header, pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=cov))
    if msgtype == "nav_msgs/msg/Odometry":
        v = T["geometry_msgs/msg/Vector3"](x=float(body_velocity[0]), y=float(body_velocity[1]), z=float(body_velocity[2]))
        w = T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
        tw = T["geometry_msgs/msg/TwistWithCovariance"](twist=T["geometry_msgs/msg/Twist"](linear=v, angular=w),
                                                         covariance=cov)
        return T[msgtype](header=header, child_frame_id=child,
                          pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=cov), twist=tw)
    if msgtype in ("geometry_msgs/msg/TransformStamped", "tf2_msgs/msg/TFMessage"):
        tr = T["geometry_msgs/msg/Transform"](translation=T["geometry_msgs/msg/Vector3"](x=point.x, y=point.y, z=point.z),
                                             rotation=q)
        ts = T["geometry_msgs/msg/TransformStamped"](header=header, child_frame_id=child, transform=tr)
        if msgtype == "geometry_msgs/msg/TransformStamped":
            return ts
        return T[msgtype](transforms=[ts])
    if msgtype == "geometry_msgs/msg/PointStamped":
        return T[msgtype](header=header, point=point)
    raise ValueError(msgtype)


def bag_path(tmp: Path, fmt: str, name: str = "flight") -> Path:
    return tmp / (f"{name}.bag" if fmt == "ros1" else name)


def write_topics(path: Path, fmt: str, topics: dict) -> Path:
    """``topics``: name -> (msgtype, [(receive_ns, message) ...]) built with :func:`make_message` on
    ``_store(fmt)``. Returns the path to read (the .bag file or the ROS 2 directory)."""
    store = _store(fmt)
    if fmt == "ros1":
        from rosbags.rosbag1 import Writer

        w = Writer(path)
        ser = store.serialize_ros1
    else:
        from rosbags.rosbag2 import StoragePlugin, Writer

        w = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP if fmt == "mcap" else StoragePlugin.SQLITE3)
        ser = store.serialize_cdr
    with w:
        for name, (msgtype, msgs) in topics.items():
            c = w.add_connection(name, msgtype, typestore=store)
            for recv, m in msgs:
                w.write(c, int(recv), ser(m, msgtype))
    return path


def write_bag(path: Path, fmt: str, msgtype: str, stamps_ns, positions, *, topic: str = "/pose", yaws=None,
              body_velocities=None, frame_id: str = "map", child: str = "base_link", receive_ns=None,
              extra: dict | None = None) -> Path:
    """One topic of ``msgtype`` (plus ``extra`` topics, name -> (msgtype, count)) in a bag of format ``fmt``."""
    store = _store(fmt)
    n = len(stamps_ns)
    yaws = np.zeros(n) if yaws is None else yaws
    bv = np.zeros((n, 3)) if body_velocities is None else body_velocities
    recv = stamps_ns if receive_ns is None else receive_ns
    msgs = [(recv[k] if recv[k] > 0 else 10**9 + k, make_message(store, msgtype, stamps_ns[k], positions[k],
                                                                 yaw=yaws[k], body_velocity=bv[k], frame_id=frame_id,
                                                                 child=child)) for k in range(n)]
    topics = {topic: (msgtype, msgs)}
    for name, (typ, count) in (extra or {}).items():
        topics[name] = (typ, [(10**9 + k, make_message(store, typ, 10**9 + k, (0, 0, 0))) for k in range(count)])
    return write_topics(path, fmt, topics)


def circle(n: int = 200, dt: float = 0.05, t0_ns: int = 1_700_000_000_000_000_000, radius: float = 3.0):
    """Stamps (ns), ENU positions and yaw of a slow climbing circle: a stream the reader and smooth take."""
    t = np.arange(n) * dt
    w = 0.3
    pos = np.column_stack([radius * np.cos(w * t), radius * np.sin(w * t), 1.0 + 0.05 * t])
    yaw = np.mod(w * t + math.pi / 2 + math.pi, 2 * math.pi) - math.pi
    stamps = t0_ns + np.rint(t * 1e9).astype(np.int64)
    return stamps, pos, yaw
