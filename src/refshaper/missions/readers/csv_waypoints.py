"""CSV waypoint lists: a header row, then one waypoint per row.

Two layouts, told apart by the header (case-insensitive, any column order, extra columns refused):

* ``x,y,z``: local metres, East-North-Up (``x`` East, ``y`` North, ``z`` Up, the ROS REP 103 convention),
  mapped to the paper's ``(L, H, Z) = (y, z, x)``;
* ``lat,lon,alt``: WGS-84 degrees and metres; the origin of the local frame is the first row's position at
  altitude 0 and ``alt`` is the height above it (relative altitude, like a plan's frame 3).

An optional ``speed`` column (m/s, > 0, may be empty) sets the speed of the leg *arriving* at that row
(ignored on the first row); empty means the default speed. The path starts at the first row.
"""

from __future__ import annotations

import csv
import io
import math
import os

from ..._validation import cells
from ...errors import InputError
from ._io import read_text
from .geodetic import check_latlon, to_local
from ..model import Mission, Waypoint

__all__ = ["read_csv_waypoints", "parse_csv_waypoints"]

#: Most rows a CSV waypoint file may have (refused before parsing; a 1000-waypoint survey has 1000).
MAX_ROWS = 100_000
_LAYOUTS = {("x", "y", "z"): "local", ("lat", "lon", "alt"): "geodetic"}


def read_csv_waypoints(path: str | os.PathLike, *, default_speed: float | None = None) -> Mission:
    """Read a CSV waypoint file (see the module docstring for the layouts).

    Raises
    ------
    InputError
        No or unknown header, a row with a missing, non-numeric or non-finite value, a bad speed, fewer
        than two rows, consecutive duplicates, absurd coordinates; the message names the file and row.
    """
    return parse_csv_waypoints(read_text(path), source=str(path), default_speed=default_speed)


def parse_csv_waypoints(text: str, *, source: str = "<csv>", default_speed: float | None = None) -> Mission:
    """Parse CSV waypoint text (see :func:`read_csv_waypoints`)."""
    if text.count("\n") > MAX_ROWS:
        raise InputError(f"{source}: more than {MAX_ROWS} rows: a mission has fewer waypoints; split the file")
    try:
        rows = [r for r in csv.reader(io.StringIO(text)) if r and any(c.strip() for c in r)]
    except csv.Error as exc:
        raise InputError(f"{source}: malformed CSV: {exc}") from None
    rows = [r for r in rows if not r[0].lstrip().startswith("#")]
    if not rows:
        raise InputError(f"{source}: empty CSV file (expected a header 'x,y,z' or 'lat,lon,alt')")
    header = [c.strip().lower() for c in rows[0]]
    coords = tuple(c for c in header if c != "speed")
    layout = None
    for names, lay in _LAYOUTS.items():
        if sorted(coords) == sorted(names) and len(coords) == 3:
            layout = lay
            cols = [header.index(n) for n in names]
    if layout is None or header.count("speed") > 1:
        raise InputError(
            f"{source}: line 1: header {','.join(rows[0])[:60]!r} is not 'x,y,z' or 'lat,lon,alt' (optionally with 'speed')"
        )
    speed_col = header.index("speed") if "speed" in header else None
    data = rows[1:]
    if not data:
        raise InputError(f"{source}: the CSV has a header but no waypoint rows")
    wps: list[Waypoint] = []
    origin: tuple[float, float] | None = None
    for k, r in enumerate(data, start=2):
        if len(r) != len(header):
            raise InputError(f"{source}: line {k}: expected {len(header)} values, got {len(r)}")
        vals = cells(source, k, header, r, cols)
        speed = None
        if speed_col is not None and r[speed_col].strip():
            try:
                speed = float(r[speed_col])
            except ValueError:
                raise InputError(f"{source}: line {k}: speed {r[speed_col].strip()[:20]!r} is not a number") from None
            if not (math.isfinite(speed) and 0 < speed <= 1000):
                raise InputError(f"{source}: line {k}: speed {speed!r} m/s must be > 0 and finite")
        if layout == "local":
            x, y, z = vals
            pos = (y, z, x)
        else:
            la, lo = check_latlon(vals[0], vals[1], where=f"{source}: line {k}")
            if origin is None:
                origin = (la, lo)
            q = to_local(la, lo, vals[2], (origin[0], origin[1], 0.0))
            pos = (float(q[0]), vals[2], float(q[2]))
        wps.append(Waypoint(pos, kind="csv", item=f"line {k}", speed=speed if wps else None))
    home = None if origin is None else (origin[0], origin[1], 0.0)
    notes = [] if origin is None else ["origin at the first row, altitudes relative to it"]
    return Mission(tuple(wps), source=source, format="csv", home=home, default_speed=default_speed, notes=tuple(notes))
