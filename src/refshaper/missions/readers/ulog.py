"""PX4 ULog files (via ``pyulog``): reference streams from ``trajectory_setpoint`` and
``vehicle_local_position``. This module only reads logs; :func:`refshaper.missions.pipeline.smooth_log` smooths them.

PX4 logs positions in its local NED frame (x North, y East, z Down); they are returned in the paper's
``(L, H, Z) = (North, Up, East) = (x, -z, y)``. Times are seconds from the log start. Samples with a zero
(unset) timestamp are dropped and reported. ``trajectory_setpoint`` positions are NaN where PX4 controls
velocity only (e.g. during takeoff); they are kept as NaN for the streaming generator to hold.
"""

from __future__ import annotations

import contextlib
import io
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...errors import InputError
from ._io import MAX_LOG_BYTES, read_bytes
from .geodetic import ned_to_local

__all__ = ["TopicStream", "LogStreams", "read_ulog", "TruncatedLogWarning"]


class TruncatedLogWarning(UserWarning):
    """A ULog ends inside a message: it was read up to there (the message says how much)."""


@dataclass(frozen=True)
class TopicStream:
    """One logged topic: times (n,) s from the log start, positions and velocities (n, 3) in (L, H, Z).

    NaN marks a value the log does not have at that sample.
    """

    topic: str
    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    dropped: int = 0
    yaw: np.ndarray | None = None  # heading (rad from North towards East): trajectory_setpoint yaw, the position's heading

    def __len__(self) -> int:
        return int(self.t.size)


@dataclass(frozen=True)
class LogStreams:
    """Reference streams of a PX4 log.

    Attributes
    ----------
    source : str
    setpoint : TopicStream or None
        ``trajectory_setpoint``.
    local_position : TopicStream or None
        ``vehicle_local_position`` (the estimate; its velocity is the truth the generator's ``x2`` is
        compared with).
    notes : tuple of str
    truncated : str or None
        How much of a log cut short was read (None for a complete log).
    parameters : dict
        The log's initial parameters (name -> value).
    extra : dict
        Other topics read for :mod:`refshaper.missions.px4_replay` (``position_setpoint_triplet``,
        ``trajectory_setpoint`` accelerations and jerks, ``vehicle_local_position`` accelerations and its origin).
    """

    source: str
    setpoint: TopicStream | None
    local_position: TopicStream | None
    notes: tuple[str, ...] = field(default_factory=tuple)
    truncated: str | None = None
    parameters: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)


def _topic(ulog, name: str, source: str, notes: list[str]) -> TopicStream | None:
    ds = [d for d in ulog.data_list if d.name == name]
    if not ds:
        return None
    d = min(ds, key=lambda x: x.multi_id).data
    if name == "trajectory_setpoint":
        pk, vk = ("position[0]", "position[1]", "position[2]"), ("velocity[0]", "velocity[1]", "velocity[2]")
    else:
        pk, vk = ("x", "y", "z"), ("vx", "vy", "vz")
    if "timestamp" not in d or any(k not in d for k in pk):
        raise InputError(f"{source}: topic {name} lacks timestamp or position fields")
    ts = np.asarray(d["timestamp"], dtype=np.int64)
    pos = ned_to_local(np.column_stack([np.asarray(d[k], dtype=np.float64) for k in pk]))
    vel = (ned_to_local(np.column_stack([np.asarray(d[k], dtype=np.float64) for k in vk]))
           if all(k in d for k in vk) else np.full_like(pos, np.nan))
    if name == "vehicle_local_position":
        for flag, arr in (("xy_valid", pos[:, [0, 2]]), ("z_valid", pos[:, 1:2]),
                          ("v_xy_valid", vel[:, [0, 2]]), ("v_z_valid", vel[:, 1:2])):
            if flag in d:
                bad = np.asarray(d[flag]) == 0
                cols = [0, 2] if arr.shape[1] == 2 else [1]
                target = pos if flag in ("xy_valid", "z_valid") else vel
                target[np.ix_(bad, cols)] = np.nan
    keep = ts > 0
    dropped = int((~keep).sum())
    if dropped:
        notes.append(f"{name}: {dropped} sample(s) with an unset (zero) timestamp dropped")
    yk = "yaw" if name == "trajectory_setpoint" else "heading"
    yaw = np.asarray(d[yk], dtype=np.float64) if yk in d else None
    ts, pos, vel = ts[keep], pos[keep], vel[keep]
    yaw = None if yaw is None or not np.isfinite(yaw[keep]).any() else yaw[keep]
    if ts.size < 2:
        raise InputError(f"{source}: topic {name} has fewer than two timed samples")
    back = np.flatnonzero(np.diff(ts) <= 0)
    if back.size:
        k = int(back[0]) + 1
        raise InputError(f"{source}: topic {name}: timestamps not increasing at sample {k} ({ts[k - 1]} then {ts[k]} us)")
    # in floats: exact below 2^53 us (285 years), and a corrupt start time wider than the samples' integer type
    # (a mutated log: OverflowError in integers) gives times the interval checks then refuse in one line
    t0 = float(ulog.start_timestamp)
    return TopicStream(name, (ts.astype(np.float64) - t0) / 1e6, pos, vel, dropped, yaw)


class _ReadBudgetExceeded(RuntimeError):
    """Raised by :class:`_BudgetedReader`; not one of the exception types pyulog swallows."""


class _BudgetedReader(io.BytesIO):
    """The log bytes, with a cap on read calls and bytes read.

    pyulog 1.x can loop forever on some corrupt definition sections (it seeks back further than it read
    near the end of the data); a normal parse reads each byte about once, so a budget of a few passes
    over the data stops that loop without touching valid logs.
    """

    def __init__(self, data: bytes) -> None:
        super().__init__(data)
        self._calls_left = 4 * len(data) + 10_000
        self._bytes_left = 8 * len(data) + 1_000_000
        #: Offset of the first read that got less than it asked for (the file ends inside a message), or None.
        self.cut_at: int | None = None

    def read(self, size: int | None = -1) -> bytes:
        start = self.tell()
        out = super().read(size)
        self._calls_left -= 1
        self._bytes_left -= len(out)
        if self._calls_left < 0 or self._bytes_left < 0:
            raise _ReadBudgetExceeded("the parser keeps re-reading the same bytes")
        # pyulog reads a 3-byte header, then the message: a clean end is a header read that gets nothing
        if size is not None and size > 0 and len(out) < size and not (len(out) == 0 and size == 3):
            if self.cut_at is None:
                self.cut_at = start
        return out


def read_ulog(path: str | os.PathLike) -> LogStreams:
    """Read the reference streams of a PX4 ULog file.

    Raises
    ------
    InputError
        Not a ULog, truncated or corrupt beyond what ``pyulog`` can read, no ``trajectory_setpoint`` nor
        ``vehicle_local_position``, non-monotonic timestamps, too few samples.
    """
    p = Path(path)
    data = read_bytes(p, max_bytes=MAX_LOG_BYTES, what="log")
    if not data.startswith(b"ULog"):
        raise InputError(f"{p}: not a ULog file (bad magic bytes)")
    from pyulog import ULog

    topics = ["trajectory_setpoint", "vehicle_local_position", "position_setpoint_triplet"]
    sink = io.StringIO()
    reader = _BudgetedReader(data)
    try:
        with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ulog = ULog(reader, topics)
    except Exception as exc:  # pyulog raises many types on corrupt input; the boundary turns them into one
        raise InputError(f"{p}: cannot read the ULog ({type(exc).__name__}: {str(exc)[:80]}): the file is corrupt or truncated") from None
    notes: list[str] = []
    if getattr(ulog, "file_corruption", False):
        notes.append("pyulog reports file corruption: the log was read up to the damaged part")
    sp = _topic(ulog, "trajectory_setpoint", str(p), notes)
    lp = _topic(ulog, "vehicle_local_position", str(p), notes)
    if sp is None and lp is None:
        raise InputError(f"{p}: the log has neither trajectory_setpoint nor vehicle_local_position")
    truncated = None
    if reader.cut_at is not None:
        spans = [s.t[-1] for s in (sp, lp) if s is not None and len(s)]
        truncated = (f"{p}: the log is cut short (its last message is incomplete at byte {reader.cut_at} of "
                     f"{len(data)}): read up to t = {max(spans):.2f} s, {0 if sp is None else len(sp)} "
                     f"trajectory_setpoint and {0 if lp is None else len(lp)} vehicle_local_position samples")
        notes.append(truncated)
        warnings.warn(truncated, TruncatedLogWarning, stacklevel=2)
    params = {k: float(v) for k, v in getattr(ulog, "initial_parameters", {}).items()
              if isinstance(v, (int, float)) and not isinstance(v, bool)}
    return LogStreams(str(p), sp, lp, tuple(notes), truncated, params, _extra(ulog))


def _columns(ulog, name: str, keys: tuple[str, ...]) -> dict | None:
    """The named fields of a topic's first instance (float64 arrays; int64 timestamps), or None."""
    ds = [d for d in ulog.data_list if d.name == name]
    if not ds:
        return None
    d = min(ds, key=lambda x: x.multi_id).data
    if any(k not in d for k in keys):
        return None
    return {k: np.asarray(d[k], dtype=np.int64 if k == "timestamp" else np.float64) for k in keys}


def _extra(ulog) -> dict:
    """Topics and fields the PX4 comparison reads (:mod:`refshaper.missions.px4_replay`); absent ones are left out."""
    out: dict = {"start_timestamp": int(ulog.start_timestamp)}
    tri = _columns(ulog, "position_setpoint_triplet", ("timestamp", "current.valid", "current.type", "current.lat",
                                                        "current.lon", "current.alt"))
    if tri is not None:
        out["position_setpoint_triplet"] = tri
    sp = _columns(ulog, "trajectory_setpoint", ("timestamp",) + tuple(f"{q}[{i}]" for q in ("acceleration", "jerk")
                                                                       for i in range(3)))
    if sp is not None:
        out["trajectory_setpoint"] = sp
    lp = _columns(ulog, "vehicle_local_position", ("timestamp", "ax", "ay", "az", "ref_lat", "ref_lon", "ref_alt",
                                                   "xy_global", "z_global"))
    if lp is not None:
        out["vehicle_local_position"] = lp
    return out
