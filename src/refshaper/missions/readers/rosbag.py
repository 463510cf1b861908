"""ROS bags by topic (via the optional ``rosbags`` package): a timed position stream, like a log.

Bags read: a ROS 2 bag directory (``metadata.yaml`` with its ``.mcap`` or ``.db3`` files, or a directory holding one
such file alone), a single ``.mcap`` or ``.db3`` file, a ROS 1 ``.bag`` file. The messages (``docs/data.md``):

* ``geometry_msgs/PoseStamped``, ``geometry_msgs/PoseWithCovarianceStamped``: position, yaw of the orientation;
* ``nav_msgs/Odometry``: position, yaw, and the velocity ``twist.twist.linear``, which the message defines in its
  ``child_frame_id`` (the body): it is rotated by the orientation into the header's frame;
* ``geometry_msgs/TransformStamped`` and ``tf2_msgs/TFMessage`` (``/tf``; the transforms whose ``child_frame_id``
  is ``frame``): the translation and the rotation's yaw of the child in its parent frame;
* ``geometry_msgs/PointStamped``: position only.

**Times** are the header stamps, in the order the bag stores the messages (their receive order), and must increase
strictly, as a trajectory CSV's rows: a repeated or earlier stamp is refused naming the message. Where every stamp is
unset (0), the bag's receive times are used instead, and a note says so; a few unset stamps among set ones drop those
messages (noted). **Frames**: ROS frames are East-North-Up (REP 103: x East, y North, z Up), mapped to the missions'
``(L, H, Z) = (North, Up, East) = (y, z, x)``; a frame whose name ends in ``_ned`` (the MAVROS convention) is taken as
North-East-Down, ``(L, H, Z) = (x, -z, y)``. Yaw is kept as the message states it (about the frame's vertical axis).

A position that is not finite is refused naming the message, as a trajectory CSV's row is; a non-finite velocity
or orientation drops that quantity for the whole stream (noted). ``rosbags`` is imported lazily: without it, one
line names the extra (``pip install "refshaper[ros]"``).
"""

from __future__ import annotations

import math
import os
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..._optional import import_optional
from ...errors import InputError
from ..model import MAX_HEIGHT_M, MAX_RANGE_M
from .ros_frames import _rotate, enu_to_local, local_to_enu, yaw_of

__all__ = ["BagStream", "read_rosbag", "is_rosbag", "list_topics", "POSITION_TYPES", "TF_TYPES", "MAX_BAG_MESSAGES",
           "yaw_of", "enu_to_local", "local_to_enu"]

#: Message types with a position, by their ROS 2 names (a ROS 1 bag's ``pkg/Type`` is read as ``pkg/msg/Type``).
POSITION_TYPES = ("geometry_msgs/msg/PoseStamped", "geometry_msgs/msg/PoseWithCovarianceStamped",
                  "nav_msgs/msg/Odometry", "geometry_msgs/msg/TransformStamped", "geometry_msgs/msg/PointStamped")
#: Message types holding a list of transforms (``/tf``): read with ``frame``, the child frame.
TF_TYPES = ("tf2_msgs/msg/TFMessage", "tf/msg/tfMessage")
#: Most messages of a topic read (a bag of 1e6 poses is about 3 hours at 100 Hz).
MAX_BAG_MESSAGES = 1_000_000
#: Largest |coordinate| accepted (m): beyond it the frame is not a local one (ECEF is 6.4e6 m).
MAX_COORDINATE_M = 1e7

_MAGIC = {b"#ROSBAG V2.0": ".bag", b"\x89MCAP0\r\n": ".mcap", b"SQLite format 3\x00": ".db3"}
_SUFFIXES = (".bag", ".mcap", ".db3")


@dataclass(frozen=True)
class BagStream:
    """A timed position stream read from one topic of a bag.

    Attributes
    ----------
    source : str
        ``"PATH [TOPIC]"`` (with the child frame of a tf topic), used in every message.
    topic, msgtype : str
    frame_id : str
        The frame the positions are in (the header's; a transform's parent).
    child_frame_id : str or None
        Odometry's body frame, a transform's child.
    frame : {"ENU", "NED"}
        How the frame's axes were read.
    stamp0_ns : int
        The first sample's time (ns, the bag's clock): ``t`` is counted from it.
    t : numpy.ndarray
        (n,) s from ``stamp0_ns``, strictly increasing.
    position : numpy.ndarray
        (n, 3) m, in the missions' ``(L, H, Z)`` = (North, Up, East).
    velocity : numpy.ndarray or None
        (n, 3) m/s in ``(L, H, Z)`` (Odometry only).
    yaw : numpy.ndarray or None
        (n,) rad, the orientation's yaw about the frame's vertical axis, as the message states it.
    time_source : {"header", "receive"}
    notes : tuple of str
    """

    source: str
    topic: str
    msgtype: str
    frame_id: str
    child_frame_id: str | None
    frame: str
    stamp0_ns: int
    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray | None = None
    yaw: np.ndarray | None = None
    time_source: str = "header"
    notes: tuple[str, ...] = field(default_factory=tuple)

    def __len__(self) -> int:
        return int(self.t.size)

    def enu(self) -> np.ndarray:
        """The positions as (x East, y North, z Up), shape (n, 3)."""
        return local_to_enu(self.position)

    def enu_velocity(self) -> np.ndarray | None:
        """The velocities as (East, North, Up), or None."""
        return None if self.velocity is None else local_to_enu(self.velocity)


def is_rosbag(path: str | os.PathLike) -> bool:
    """Whether ``path`` looks like a bag: a ``.bag``/``.mcap``/``.db3`` name or magic bytes, or a directory with a
    ``metadata.yaml`` or one ``.mcap``/``.db3`` file."""
    p = Path(path)
    if p.is_dir():
        return (p / "metadata.yaml").is_file() or len(_storage_files(p)) == 1
    if p.suffix.lower() in _SUFFIXES:
        return True
    return _magic(p) is not None


def _storage_files(p: Path) -> list[Path]:
    try:
        return sorted(f for f in p.iterdir() if f.is_file() and f.suffix in (".mcap", ".db3"))
    except OSError:
        return []


def _magic(p: Path) -> str | None:
    try:
        with open(p, "rb") as fh:
            head = fh.read(16)
    except OSError:
        return None
    return next((suffix for magic, suffix in _MAGIC.items() if head.startswith(magic)), None)


def _bag_path(p: Path) -> Path:
    """The path ``rosbags`` opens for ``p``, or a one-line refusal of what cannot be a bag."""
    if not p.exists():
        raise InputError(f"{p}: no such bag file or directory")
    if p.is_dir():
        files = _storage_files(p)
        for f in files:
            if f.suffix == ".db3":
                _check_sqlite(f)
        if (p / "metadata.yaml").is_file():
            return p
        if len(files) == 1:
            return files[0]
        raise InputError(f"{p}: a directory without metadata.yaml and with {len(files)} .mcap/.db3 files is not a ROS 2 "
                         "bag: give the bag directory or one .mcap, .db3 or .bag file")
    kind = _magic(p)
    suffix = p.suffix.lower()
    if kind is None:
        what = {".bag": "ROS 1 bag (no '#ROSBAG V2.0' header)", ".mcap": "MCAP file (no MCAP magic bytes)",
                ".db3": "ROS 2 sqlite3 bag (not an SQLite file)"}.get(suffix, "bag")
        raise InputError(f"{p}: not a {what}: the file is something else or damaged")
    if kind != suffix:
        raise InputError(f"{p}: the file holds a {kind} bag but its name ends in {suffix!r}: rename it to *{kind}")
    if kind == ".db3":
        _check_sqlite(p)
    return p


def _check_sqlite(p: Path) -> None:
    """Refuse an SQLite file shorter than its header says: SQLite reads a cut file's missing pages as zeros."""
    with open(p, "rb") as fh:
        head = fh.read(100)
    size = p.stat().st_size
    page = int.from_bytes(head[16:18], "big") if len(head) >= 100 else 0
    page = 65536 if page == 1 else page
    pages = int.from_bytes(head[28:32], "big")
    if page < 512 or size % page or size < pages * page:
        raise InputError(f"{p}: the SQLite file is cut short ({size} bytes, its header says {pages} pages of {page}): "
                         "the bag is truncated or damaged")


class _Bag:
    """An open bag: ``rosbags.highlevel.AnyReader`` with every failure of a damaged file turned into one line."""

    def __init__(self, path: Path) -> None:
        self.path = path
        hl = import_optional("rosbags.highlevel", extra="ros", package="rosbags")
        ts = import_optional("rosbags.typesys", extra="ros", package="rosbags")
        # ROS 2 bags recorded before Iron store no type definitions: read them with the standard ones
        store = ts.get_typestore(ts.Stores.ROS2_HUMBLE)
        try:
            self.reader = hl.AnyReader([_bag_path(path)], default_typestore=store)
            self.reader.open()
        except InputError:
            raise
        except Exception as exc:  # rosbags, sqlite, zstd, lz4 and struct raise many types on damaged input
            raise _damaged(path, exc) from None

    def close(self) -> None:
        try:
            self.reader.close()
        except Exception:  # noqa: BLE001 - closing a damaged bag must not hide the first error
            pass

    def topics(self) -> dict[str, tuple[str, int]]:
        """Topic name -> (message type, message count)."""
        try:
            return {name: (info.msgtype or "(several types)", int(info.msgcount))
                    for name, info in self.reader.topics.items()}
        except Exception as exc:
            raise _damaged(self.path, exc) from None

    def messages(self, topic: str, limit: int):
        """``(receive time ns, message)`` of ``topic``, at most ``limit`` (refused beyond)."""
        conns = [c for c in self.reader.connections if c.topic == topic]
        n = 0
        try:
            for conn, stamp, raw in self.reader.messages(connections=conns):
                n += 1
                if n > limit:
                    raise InputError(f"{self.path}: topic {topic} has more than {limit} messages, the most read: cut "
                                     "the bag (ros2 bag convert / rosbag filter)")
                yield int(stamp), self.reader.deserialize(raw, conn.msgtype)
        except InputError:
            raise
        except Exception as exc:
            raise _damaged(self.path, exc, after=n) from None


def _damaged(p: Path, exc: BaseException, after: int | None = None) -> InputError:
    where = f" after {after} messages" if after else ""
    text = " ".join(str(exc).split())[:100]
    tool = {".bag": "rosbag reindex", ".mcap": "mcap recover", ".db3": "ros2 bag reindex"}.get(p.suffix.lower(),
                                                                                                 "ros2 bag reindex")
    return InputError(f"{p}: cannot read the bag{where} ({type(exc).__name__}: {text}): the bag is damaged or truncated "
                      f"(try {tool})")


def _suitable(topics: dict[str, tuple[str, int]]) -> dict[str, tuple[str, int]]:
    return {k: v for k, v in topics.items() if (v[0] in POSITION_TYPES or v[0] in TF_TYPES) and v[1] >= 2}


def _listing(topics: dict[str, tuple[str, int]]) -> str:
    if not topics:
        return "none"
    return ", ".join(f"{k} ({v[0].replace('/msg/', '/')}, {v[1]})" for k, v in sorted(topics.items()))


def list_topics(path: str | os.PathLike) -> dict[str, tuple[str, int]]:
    """Every topic of a bag: name -> (message type, message count)."""
    bag = _Bag(Path(path))
    try:
        return bag.topics()
    finally:
        bag.close()


def read_rosbag(path: str | os.PathLike, *, topic: str | None = None, frame: str | None = None) -> BagStream:
    """Read one topic of a bag as a timed position stream (the module docstring says what is read and how).

    Parameters
    ----------
    path : path-like
        A ROS 2 bag directory, an ``.mcap`` or ``.db3`` file, a ROS 1 ``.bag`` file.
    topic : str, optional
        The topic. Without it, the bag's one suitable topic (a type above, at least two messages) is read; with
        several, the refusal lists them with their types and counts.
    frame : str, optional
        The child frame of a ``/tf`` (``tf2_msgs/TFMessage``) topic; needed when it carries several.

    Raises
    ------
    InputError
        Not a bag, a damaged or truncated bag, a missing topic or one of another type, no or too few messages,
        times not increasing, non-finite or absurd positions: one line naming the bag (and the topics it has).
    """
    p = Path(path)
    bag = _Bag(p)
    try:
        topics = bag.topics()
        name = _choose(p, topics, topic, frame)
        msgtype, count = topics[name]
        if count > MAX_BAG_MESSAGES:  # refused before reading (the count of the bag's index or metadata)
            raise InputError(f"{p}: topic {name} has {count} messages, more than {MAX_BAG_MESSAGES}, the most read: cut "
                             "the bag (ros2 bag convert / rosbag filter)")
        chosen: str | None
        if msgtype in TF_TYPES:
            rows, chosen = _tf_rows(p, bag, name, frame)
        else:
            if frame is not None and msgtype != "geometry_msgs/msg/TransformStamped":
                raise InputError(f"{p}: --frame selects the child frame of a tf topic; {name} is a "
                                 f"{msgtype.replace('/msg/', '/')}")
            rows, chosen = _rows(bag, name, msgtype, frame), frame
    finally:
        bag.close()
    return _stream(p, name, msgtype, chosen, rows, auto=topic is None)


def _choose(p: Path, topics: dict[str, tuple[str, int]], topic: str | None, frame: str | None) -> str:
    suitable = _suitable(topics)
    if topic is not None:
        if topic not in topics:
            raise InputError(f"{p}: no topic {topic!r} in the bag; its topics: {_listing(topics)}")
        msgtype, count = topics[topic]
        if msgtype not in POSITION_TYPES and msgtype not in TF_TYPES:
            raise InputError(f"{p}: topic {topic} is a {msgtype.replace('/msg/', '/')}, not a position message "
                             f"({', '.join(t.split('/')[-1] for t in POSITION_TYPES)}, TFMessage); suitable topics: "
                             f"{_listing(suitable)}")
        if count < 2:
            raise InputError(f"{p}: topic {topic} has {count} message(s): a stream needs at least two; suitable "
                             f"topics: {_listing(suitable)}")
        return topic
    if not topics:
        raise InputError(f"{p}: the bag has no topics (no messages)")
    if frame is not None:
        suitable = {k: v for k, v in suitable.items() if v[0] in TF_TYPES or v[0].endswith("TransformStamped")}
    if len(suitable) == 1:
        return next(iter(suitable))
    what = "no topic" if not suitable else f"{len(suitable)} topics"
    raise InputError(f"{p}: {what} with positions to read (suitable: {_listing(suitable)}): choose one with --topic; the "
                     f"bag's topics: {_listing(topics)}")


def _stamp(header) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def _xyz(v) -> tuple[float, float, float]:
    return float(v.x), float(v.y), float(v.z)


def _xyzw(q) -> tuple[float, float, float, float]:
    return float(q.x), float(q.y), float(q.z), float(q.w)


_NAN4 = (math.nan,) * 4


def _row(msgtype: str, m) -> tuple[int, str, tuple, tuple, tuple | None, str | None]:
    """(header stamp, frame_id, position, quaternion, body velocity or None, child frame) of one message."""
    if msgtype == "geometry_msgs/msg/PoseStamped":
        return _stamp(m.header), m.header.frame_id, _xyz(m.pose.position), _xyzw(m.pose.orientation), None, None
    if msgtype == "geometry_msgs/msg/PoseWithCovarianceStamped":
        pose = m.pose.pose
        return _stamp(m.header), m.header.frame_id, _xyz(pose.position), _xyzw(pose.orientation), None, None
    if msgtype == "nav_msgs/msg/Odometry":
        pose = m.pose.pose
        return (_stamp(m.header), m.header.frame_id, _xyz(pose.position), _xyzw(pose.orientation),
                _xyz(m.twist.twist.linear), m.child_frame_id)
    if msgtype == "geometry_msgs/msg/TransformStamped":
        tr = m.transform
        return _stamp(m.header), m.header.frame_id, _xyz(tr.translation), _xyzw(tr.rotation), None, m.child_frame_id
    return _stamp(m.header), m.header.frame_id, _xyz(m.point), _NAN4, None, None  # PointStamped


def _rows(bag: _Bag, topic: str, msgtype: str, frame: str | None) -> list[tuple[int, tuple]]:
    out = []
    for recv, m in bag.messages(topic, MAX_BAG_MESSAGES):
        r = _row(msgtype, m)
        if frame is not None and _norm(r[5]) != _norm(frame):
            continue
        out.append((recv, r))
    return out


def _norm(frame: str | None) -> str:
    return (frame or "").strip().lstrip("/")


def _tf_rows(p: Path, bag: _Bag, topic: str, frame: str | None) -> tuple[list[tuple[int, tuple]], str]:
    """The transforms of a tf topic whose child is ``frame`` (or its only child frame)."""
    by_child: dict[str, list[tuple[int, tuple]]] = {}
    for recv, m in bag.messages(topic, MAX_BAG_MESSAGES):
        for tr in m.transforms:
            r = _row("geometry_msgs/msg/TransformStamped", tr)
            by_child.setdefault(_norm(r[5]), []).append((recv, r))
    counts = ", ".join(f"{k} ({len(v)})" for k, v in sorted(by_child.items())) or "none"
    if frame is None:
        if len(by_child) != 1:
            raise InputError(f"{p}: topic {topic} carries the transforms of {len(by_child)} child frames: choose one "
                             f"with --frame; child frames (transforms): {counts}")
        frame = next(iter(by_child))
    if _norm(frame) not in by_child:
        raise InputError(f"{p}: topic {topic} has no transform to child frame {frame!r}; child frames (transforms): "
                         f"{counts}")
    rows = by_child[_norm(frame)]
    parents = Counter(_norm(r[1]) for _, r in rows)
    if len(parents) > 1:
        raise InputError(f"{p}: topic {topic}: frame {frame!r} has several parents "
                         f"({', '.join(f'{k} ({n})' for k, n in parents.items())}): one stream needs one parent frame")
    return rows, _norm(frame)


def _stream(p: Path, topic: str, msgtype: str, frame: str | None, rows: list[tuple[int, tuple]], *,
            auto: bool) -> BagStream:
    label = f"{p} [{topic}{'' if frame is None or msgtype not in TF_TYPES else ' ' + frame}]"
    notes: list[str] = []
    if auto:
        notes.append(f"topic {topic} read: the bag's one topic with positions")
    if len(rows) < 2:
        raise InputError(f"{label}: {len(rows)} message(s) with a position: a stream needs at least two")
    recv = np.array([r[0] for r in rows], dtype=np.int64)
    stamps = np.array([r[1][0] for r in rows], dtype=np.int64)
    time_source = "header"
    index = np.arange(len(rows))
    if not stamps.any():
        stamps, time_source = recv, "receive"
        notes.append("the header stamps are unset (0): the bag's receive times used")
    elif not stamps.all():
        keep = stamps != 0
        notes.append(f"{int((~keep).sum())} message(s) with an unset (0) header stamp dropped")
        index, stamps = index[keep], stamps[keep]
        if index.size < 2:
            raise InputError(f"{label}: fewer than two messages with a header stamp")
    d = np.diff(stamps)
    back = np.flatnonzero(d <= 0)
    if back.size:
        k = int(index[back[0] + 1])
        prev, now = stamps[back[0]], stamps[back[0] + 1]
        what = "repeats" if now == prev else "goes back from"
        raise InputError(f"{label}: message {k}: stamp {now / 1e9:.9f} s {what} the previous message's "
                         f"{prev / 1e9:.9f} s: times must increase strictly in the order the bag stores the messages "
                         "(re-stamp or filter the bag)")
    sel = [rows[i][1] for i in index]
    pos = np.array([r[2] for r in sel], dtype=np.float64)
    bad = np.flatnonzero(~np.isfinite(pos).all(axis=1))
    if bad.size:
        k = int(index[bad[0]])
        x, y, z = (float(v) for v in pos[bad[0]])
        raise InputError(f"{label}: message {k}: the position ({x:g}, {y:g}, {z:g}) is not finite: remove the message "
                         "or fill the sample")
    if np.abs(pos).max() > MAX_COORDINATE_M:
        k = int(index[int(np.argmax(np.abs(pos).max(axis=1)))])
        raise InputError(f"{label}: message {k}: a coordinate beyond {MAX_COORDINATE_M:g} m: the frame is not a local "
                         "one (positions in metres of a local ENU frame)")
    frames = Counter(_norm(r[1]) for r in sel)
    frame_id = frames.most_common(1)[0][0]
    if len(frames) > 1:
        notes.append(f"header frames differ ({', '.join(f'{k} ({n})' for k, n in frames.items())}): all read as "
                     f"{frame_id!r}")
    convention = "NED" if frame_id.lower().endswith("_ned") else "ENU"
    notes.append(f"frame {frame_id or '(empty)'!r} read as {convention} "
                 f"({'x North, y East, z Down' if convention == 'NED' else 'x East, y North, z Up; REP 103'})")
    local = enu_to_local(pos, convention)
    spread = local - local[0]
    if np.hypot(spread[:, 0], spread[:, 2]).max() > MAX_RANGE_M or np.abs(spread[:, 1]).max() > MAX_HEIGHT_M:
        raise InputError(f"{label}: the positions spread over more than {MAX_RANGE_M / 1000:.0f} km (or "
                         f"{MAX_HEIGHT_M / 1000:.0f} km up): check the topic and its units")
    quat = np.array([r[3] for r in sel], dtype=np.float64)
    norm = np.linalg.norm(quat, axis=1)
    have_q = bool(np.isfinite(quat).all() and (norm > 0.5).all())
    yaw = None
    if have_q:
        quat = quat / norm[:, None]
        yaw = yaw_of(quat)
    elif msgtype != "geometry_msgs/msg/PointStamped":
        notes.append("the orientation is unset or not finite in some messages: no yaw read")
    velocity = None
    if sel[0][4] is not None:
        body = np.array([r[4] for r in sel], dtype=np.float64)
        if not np.isfinite(body).all():
            notes.append("the odometry twist is not finite in some messages: no velocity read")
        elif not have_q:
            notes.append("the odometry twist (in the child frame) cannot be rotated without an orientation: no "
                         "velocity read")
        else:
            velocity = enu_to_local(_rotate(quat, body), convention)
            notes.append(f"velocity: the twist in {sel[0][5] or 'the child frame'!r} rotated into {frame_id!r}")
    t_ns = stamps - stamps[0]
    span = float(t_ns[-1]) / 1e9
    if span > 3.2e7:
        raise InputError(f"{label}: the stamps span {span:.3g} s, more than a year: check the topic's stamps")
    child = None if sel[0][5] is None else _norm(sel[0][5])
    return BagStream(source=label, topic=topic, msgtype=msgtype, frame_id=frame_id, child_frame_id=child,
                     frame=convention, stamp0_ns=int(stamps[0]), t=t_ns / 1e9, position=local, velocity=velocity,
                     yaw=yaw, time_source=time_source, notes=tuple(notes))

