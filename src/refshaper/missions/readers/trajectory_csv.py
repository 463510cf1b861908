"""Timed trajectory CSV files: a header with ``t`` and positions, one timed sample per row, like a log stream.

Layouts, told apart by the header (case-insensitive, any column order):

* ``t,x,y,z``: seconds and local metres, East-North-Up (``x`` East, ``y`` North, ``z`` Up, as for CSV waypoints),
  mapped to the paper's ``(L, H, Z) = (y, z, x)``;
* ``t,lat,lon,alt``: seconds, WGS-84 degrees and metres; the origin is the first row's position at altitude 0 and
  ``alt`` is the height above it.

Other columns (velocities, yaw, ...) are ignored and named in the notes. Times must be finite and strictly
increasing; positions finite and within :data:`~refshaper.missions.model.MAX_RANGE_M` /
:data:`~refshaper.missions.model.MAX_HEIGHT_M` of the origin. A CSV without a ``t`` column is a waypoint list
(:mod:`refshaper.missions.csv_waypoints`).
"""

from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import dataclass, field

import numpy as np

from ..._validation import cells
from ...errors import InputError
from ._io import read_text
from .geodetic import check_latlon, to_local
from ..model import MAX_HEIGHT_M, MAX_RANGE_M

__all__ = ["Trajectory", "read_trajectory_csv", "parse_trajectory_csv", "is_timed_header", "MAX_TIME_S"]

#: Largest time accepted in a trajectory (s): a year.
MAX_TIME_S = 3.2e7
_LAYOUTS = {("x", "y", "z"): "local", ("lat", "lon", "alt"): "geodetic"}


@dataclass(frozen=True)
class Trajectory:
    """A timed position stream: ``t`` (n,) seconds from the first sample, ``position`` (n, 3) in (L, H, Z)."""

    source: str
    t: np.ndarray
    position: np.ndarray
    home: tuple[float, float, float] | None = None
    notes: tuple[str, ...] = field(default_factory=tuple)

    def __len__(self) -> int:
        return int(self.t.size)


def _rows(text: str, source: str) -> list[list[str]]:
    try:
        rows = [r for r in csv.reader(io.StringIO(text)) if r and any(c.strip() for c in r)]
    except csv.Error as exc:
        raise InputError(f"{source}: malformed CSV: {exc}") from None
    return [r for r in rows if not r[0].lstrip().startswith("#")]


def is_timed_header(text: str) -> bool:
    """Whether the first non-comment row of CSV ``text`` names a ``t`` column (a timed trajectory).

    >>> is_timed_header("t,x,y,z"), is_timed_header("x,y,z")
    (True, False)
    """
    try:
        rows = _rows(text[:65536], "<csv>")
    except InputError:
        return False
    return bool(rows) and "t" in [c.strip().lower() for c in rows[0]]


def read_trajectory_csv(path: str | os.PathLike) -> Trajectory:
    """Read a timed trajectory CSV file (module docstring).

    Raises
    ------
    InputError
        No or unknown header, a missing, non-numeric or non-finite value, times not strictly increasing (a
        duplicate or decreasing time names its row), fewer than two rows, absurd coordinates.
    """
    return parse_trajectory_csv(read_text(path, what="trajectory"), source=str(path))


def parse_trajectory_csv(text: str, *, source: str = "<csv>") -> Trajectory:
    """Parse timed trajectory CSV text (see :func:`read_trajectory_csv`)."""
    rows = _rows(text, source)
    if not rows:
        raise InputError(f"{source}: empty CSV file (expected a header t,x,y,z or t,lat,lon,alt)")
    header = [c.strip().lower() for c in rows[0]]
    if header.count("t") != 1:
        raise InputError(f"{source}: line 1: header {','.join(rows[0])[:60]!r} needs one 't' column")
    layout, cols = None, []
    for names, lay in _LAYOUTS.items():
        if all(header.count(n) == 1 for n in names):
            layout, cols = lay, [header.index(n) for n in names]
            break
    if layout is None:
        raise InputError(f"{source}: line 1: header {','.join(rows[0])[:60]!r} names no positions: give x,y,z or "
                         "lat,lon,alt beside t")
    tcol = header.index("t")
    ignored = [h for j, h in enumerate(header) if j != tcol and j not in cols]
    data = rows[1:]
    if len(data) < 2:
        raise InputError(f"{source}: a trajectory needs at least two timed rows, got {len(data)}")
    t = np.empty(len(data))
    pos = np.empty((len(data), 3))
    origin: tuple[float, float] | None = None
    for k, r in enumerate(data):
        line = k + 2
        if len(r) != len(header):
            raise InputError(f"{source}: line {line}: expected {len(header)} values, got {len(r)}")
        vals = cells(source, line, header, r, [tcol] + cols)
        tk = vals[0]
        if abs(tk) > MAX_TIME_S:
            raise InputError(f"{source}: line {line}: t = {tk:g} s is not plausible (|t| at most {MAX_TIME_S:g} s)")
        if k and not tk > t[k - 1]:
            what = "repeats" if tk == t[k - 1] else "goes back from"
            raise InputError(f"{source}: line {line}: t = {tk!r} s {what} the previous row's {t[k - 1]!r} s: times must "
                             "increase strictly (sort or de-duplicate the rows)")
        t[k] = tk
        if layout == "local":
            x, y, z = vals[1:]
            p = (y, z, x)
        else:
            la, lo = check_latlon(vals[1], vals[2], where=f"{source}: line {line}")
            if origin is None:
                origin = (la, lo)
            q = to_local(la, lo, vals[3], (origin[0], origin[1], 0.0))
            p = (float(q[0]), vals[3], float(q[2]))
        if math.hypot(p[0], p[2]) > MAX_RANGE_M or abs(p[1]) > MAX_HEIGHT_M:
            raise InputError(f"{source}: line {line}: position {p[0]:.3g} m N, {p[2]:.3g} m E, {p[1]:.3g} m up is "
                             f"absurdly far (limit {MAX_RANGE_M / 1000:.0f} km, {MAX_HEIGHT_M / 1000:.0f} km up)")
        pos[k] = p
    notes = []
    if origin is not None:
        notes.append("origin at the first row, altitudes relative to it")
    if ignored:
        notes.append(f"columns {', '.join(ignored)} ignored")
    if t[0] != 0.0:
        notes.append(f"times shifted by {-t[0]:g} s to start at 0")
    span = t - t[0]
    if not span[-1] > 0.0 or not np.all(np.diff(span) > 0.0):
        raise InputError(f"{source}: the times span {span[-1]!r} s, too little to tell the rows apart: give times in "
                         "seconds")
    home = None if origin is None else (origin[0], origin[1], 0.0)
    return Trajectory(source, span, pos, home, tuple(notes))
