"""The mission readers, one module per format, and :func:`read_input`, which picks one by content and returns the
pipeline's one input type (:class:`refshaper.missions.inputs.MissionInput`).

======================  ========================================================================  ===================
module                  format                                                                    returns
======================  ========================================================================  ===================
:mod:`.qgc_plan`        QGroundControl ``.plan`` (JSON)                                           :class:`Mission`
:mod:`.wpl`             ``QGC WPL 110`` text (``.waypoints``, ``.txt``)                           :class:`Mission`
:mod:`.csv_waypoints`   CSV waypoints (``x,y,z`` or ``lat,lon,alt``)                              :class:`Mission`
:mod:`.trajectory_csv`  timed CSV (``t`` and ``x,y,z`` or ``lat,lon,alt``)                        :class:`Trajectory`
:mod:`.ulog`            PX4 ULog (``.ulg``)                                                       :class:`LogStreams`
:mod:`.rosbag`          a topic of a ROS bag (ROS 2 folder, ``.mcap``, ``.db3``; ROS 1 ``.bag``)  :class:`BagStream`
======================  ========================================================================  ===================

:mod:`.mavlink` holds the mission-item semantics the two QGC formats share, :mod:`.geodetic` the local frame of
geodetic positions, :mod:`.ros_frames` that of ROS frames.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np

from ...errors import InputError
from ..inputs import MissionInput
from ..model import Mission
from ._io import read_bytes, read_text
from .csv_waypoints import parse_csv_waypoints
from .ros_frames import heading_of_yaw
from .qgc_plan import read_plan
from .rosbag import BagStream, is_rosbag, read_rosbag
from .trajectory_csv import Trajectory, is_timed_header, parse_trajectory_csv
from .ulog import LogStreams, read_ulog
from .wpl import read_wpl

__all__ = ["read_input", "read_file", "log_input", "trajectory_input", "bag_input", "LOG_TOPICS", "load_input"]

#: The topics of a PX4 log that can be smoothed: the setpoints (default) and the vehicle's estimated position.
LOG_TOPICS = ("trajectory_setpoint", "vehicle_local_position")
_ULOG_MAGIC = b"ULog\x01\x12\x35"


def read_file(path: str | os.PathLike, *, default_speed: float | None = None, rtl_altitude: float = 0.0,
              topic: str | None = None, frame: str | None = None) -> Mission | Trajectory | LogStreams | BagStream:
    """Read an input file with the reader of its format, chosen by content, then by extension: the reader's own
    result (a :class:`Mission`, a :class:`Trajectory`, a :class:`LogStreams` or a :class:`BagStream`: a ROS bag's
    ``topic``, and ``frame`` for ``/tf``). ``default_speed`` is the leg speed of formats that store none;
    ``rtl_altitude`` the return altitude of NAV_RETURN_TO_LAUNCH."""
    p = Path(path)
    if is_rosbag(p):
        return read_rosbag(p, topic=topic, frame=frame)
    if topic is not None or frame is not None:
        raise InputError(f"{p}: --topic and --frame choose what to read from a ROS bag (a ROS 2 bag directory, .mcap, "
                         ".db3 or .bag file); this input is not one")
    if p.is_dir():
        raise InputError(f"{p}: is a directory, not an input file nor a ROS 2 bag (no metadata.yaml)")
    try:
        with open(p, "rb") as fh:
            head = fh.read(64)
    except OSError as exc:
        raise InputError(f"{p}: cannot read the input file: {exc.strerror or exc}") from None
    if head.startswith(_ULOG_MAGIC) or p.suffix.lower() == ".ulg":
        return read_ulog(p)
    read_bytes(p)  # size and readability check before decoding
    stripped = head.lstrip(b"\xef\xbb\xbf \t\r\n")
    if stripped.startswith(b"{") or p.suffix.lower() == ".plan":
        return read_plan(p, rtl_altitude=rtl_altitude)
    if stripped.startswith(b"QGC WPL") or p.suffix.lower() in (".waypoints", ".mission"):
        return read_wpl(p, default_speed=default_speed, rtl_altitude=rtl_altitude)
    if p.suffix.lower() == ".csv":
        text = read_text(p)
        if is_timed_header(text):
            return parse_trajectory_csv(text, source=str(p))
        return parse_csv_waypoints(text, source=str(p), default_speed=default_speed)
    raise InputError(f"{p}: unknown input format (expected a .plan, QGC WPL 110, .csv waypoints or trajectory, .ulg "
                     "file, or a ROS bag)")


def read_input(path: str | os.PathLike, *, default_speed: float | None = None, rtl_altitude: float = 0.0,
               topic: str | None = None, frame: str | None = None) -> MissionInput:
    """Read an input file (:func:`read_file`; ``topic`` and ``frame`` choose what a ROS bag gives) into the
    pipeline's one input type; a PX4 log gives its setpoints (:func:`log_input`)."""
    data = read_file(path, default_speed=default_speed, rtl_altitude=rtl_altitude, topic=topic, frame=frame)
    if isinstance(data, Mission):
        return MissionInput.from_mission(data)
    if isinstance(data, Trajectory):
        return trajectory_input(data)
    if isinstance(data, BagStream):
        return bag_input(data)
    return log_input(data)


def load_input(path: str | os.PathLike, *, default_speed: float | None = None, rtl_altitude: float = 0.0,
               topic: str | None = None, frame: str | None = None):
    """Deprecated since 0.3.0: :func:`read_input` (the pipeline's one input type) or :func:`read_file` (the
    reader's own result, which this returns)."""
    warnings.warn("refshaper.missions.load_input is deprecated since 0.3.0: use read_input (one input type) or "
                  "read_file (the reader's own result)", DeprecationWarning, stacklevel=2)
    return read_file(path, default_speed=default_speed, rtl_altitude=rtl_altitude, topic=topic, frame=frame)


def trajectory_input(traj: Trajectory) -> MissionInput:
    """A timed CSV trajectory (:func:`refshaper.missions.readers.trajectory_csv.read_trajectory_csv`)."""
    if not isinstance(traj, Trajectory):
        raise InputError(f"smooth_trajectory needs a Trajectory, got {type(traj).__name__}")
    return MissionInput.from_samples(traj.t, traj.position, source=traj.source, notes=traj.notes)


def log_input(logs: LogStreams, topic: str = "trajectory_setpoint") -> MissionInput:
    """A PX4 log's position stream (:func:`refshaper.missions.readers.ulog.read_ulog`): ``topic`` is
    ``"trajectory_setpoint"`` (default; ``vehicle_local_position`` when the log has no finite setpoint
    position) or ``"vehicle_local_position"``; the logged ``vehicle_local_position`` velocity is kept to compare
    the generated velocity with."""
    if not isinstance(logs, LogStreams):
        raise InputError(f"smooth_log needs LogStreams, got {type(logs).__name__}")
    if topic not in LOG_TOPICS:
        raise InputError(f"unknown topic {topic!r}: use trajectory_setpoint or vehicle_local_position")
    notes = list(logs.notes)
    stream = logs.setpoint if topic == "trajectory_setpoint" else logs.local_position
    usable = lambda s: s is not None and np.isfinite(s.position).all(axis=1).sum() >= 2  # noqa: E731
    if not usable(stream) and topic == "trajectory_setpoint" and usable(logs.local_position):
        notes.append("trajectory_setpoint has no finite positions: vehicle_local_position smoothed instead")
        stream = logs.local_position
    if not usable(stream):
        raise InputError(f"{logs.source}: {topic} has fewer than two finite position samples")
    assert stream is not None  # usable() says so
    nfirst = int(np.argmax(np.isfinite(stream.position).all(axis=1)))
    if nfirst:
        notes.append(f"{stream.topic}: the first {nfirst} samples have no position (velocity control): the "
                     f"reference starts at t = {stream.t[nfirst]:.2f} s")
    truth = None
    if logs.local_position is not None:
        truth = (logs.local_position.t, logs.local_position.velocity)
    return MissionInput.from_samples(stream.t, stream.position, source=f"{logs.source} [{stream.topic}]",
                                     truth_velocity=truth, notes=tuple(notes),
                                     info={"stamp0_ns": int(logs.extra.get("start_timestamp", 0)) * 1000},
                                     yaw=stream.yaw)


def bag_input(stream: BagStream) -> MissionInput:
    """A topic of a ROS bag (:func:`refshaper.missions.readers.rosbag.read_rosbag`); an Odometry's velocity is kept
    to compare the generated velocity with, and ``info["rosbag"]`` what a bag of the reference needs (the first
    stamp, the frame, the input's times and yaw)."""
    if not isinstance(stream, BagStream):
        raise InputError(f"smooth_bag needs a BagStream, got {type(stream).__name__}")
    truth = None if stream.velocity is None else (stream.t, stream.velocity)
    info = {"rosbag": {"stamp0_ns": stream.stamp0_ns, "frame_id": stream.frame_id, "frame": stream.frame,
                       "t": stream.t, "yaw": stream.yaw, "topic": stream.topic, "type": stream.msgtype,
                       "time_source": stream.time_source}}
    heading = None if stream.yaw is None else heading_of_yaw(stream.yaw, stream.frame)
    return MissionInput.from_samples(stream.t, stream.position, source=stream.source, truth_velocity=truth,
                                     notes=stream.notes, info=info, yaw=heading)
