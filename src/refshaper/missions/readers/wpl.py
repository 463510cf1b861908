"""``QGC WPL 110`` text missions (``.waypoints``, ``.txt``), as QGroundControl and Mission Planner write them.

After the header line ``QGC WPL 110``, one item per line, tab (or space) separated::

    index  current  frame  command  param1  param2  param3  param4  lat  lon  alt  autocontinue

Row 0 is the home position when it is a NAV_WAYPOINT (16), the convention of both planners; its altitude
is then the home altitude AMSL (frame 0) and it is not flown. Otherwise there is no home in the file: the
first item with a position gives the origin and, for AMSL altitudes, a datum of 0 m AMSL is assumed
(reported in :attr:`Mission.notes`). Items then follow :mod:`refshaper.missions.mavlink`.
"""

from __future__ import annotations

import math
import os

from ...errors import InputError
from ._io import read_text
from .geodetic import check_latlon
from .mavlink import MissionItem, build_mission
from ..model import Mission

__all__ = ["read_wpl", "parse_wpl", "WPL_HEADER"]

WPL_HEADER = "QGC WPL 110"


def read_wpl(path: str | os.PathLike, *, default_speed: float | None = None, rtl_altitude: float = 0.0) -> Mission:
    """Read a ``QGC WPL 110`` mission file.

    Parameters
    ----------
    path : str or path-like
    default_speed : float, optional
        Speed of the legs (m/s); the format stores none, so the vehicle's default is used when omitted.
    rtl_altitude : float
        Return altitude of NAV_RETURN_TO_LAUNCH (m above home; 0: return at the current altitude).

    Raises
    ------
    InputError
        A wrong header or version, a row with the wrong number of fields, a non-numeric or non-finite
        field, indices out of order, bad coordinates, no position, ... naming the file and line.
    """
    return parse_wpl(read_text(path), source=str(path), default_speed=default_speed, rtl_altitude=rtl_altitude)


def parse_wpl(text: str, *, source: str = "<wpl>", default_speed: float | None = None,
              rtl_altitude: float = 0.0) -> Mission:
    """Parse the text of a ``QGC WPL 110`` file (see :func:`read_wpl`)."""
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise InputError(f"{source}: empty file, expected the header '{WPL_HEADER}'")
    head = lines[0].strip().split()
    if head[:2] != ["QGC", "WPL"]:
        raise InputError(f"{source}: line 1: not a QGC WPL mission (header {lines[0].strip()[:30]!r}, expected '{WPL_HEADER}')")
    if len(head) != 3 or head[2] != "110":
        raise InputError(f"{source}: line 1: unsupported WPL version {' '.join(head[2:])[:20]!r} (supported: 110)")
    rows: list[tuple[int, list[float], int]] = []
    for ln, line in enumerate(lines[1:], start=2):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        fields = line.split()
        if len(fields) != 12:
            raise InputError(f"{source}: line {ln}: expected 12 fields (index current frame command p1..p4 lat lon alt autocontinue), got {len(fields)}")
        try:
            vals = [float(f) for f in fields]
        except ValueError:
            bad = next(f for f in fields if not _is_float(f))
            raise InputError(f"{source}: line {ln}: field {bad[:20]!r} is not a number") from None
        for j in (0, 1, 2, 3, 11):
            if not (math.isfinite(vals[j]) and vals[j] == int(vals[j]) and vals[j] >= 0):
                raise InputError(f"{source}: line {ln}: field {j + 1} must be a non-negative integer, got {fields[j][:20]!r}")
        for j in range(4, 11):
            if not math.isfinite(vals[j]):
                raise InputError(f"{source}: line {ln}: item {int(vals[0])}: param{j - 3} is not finite ({fields[j][:20]})")
        index = int(vals[0])
        if index != len(rows):
            raise InputError(f"{source}: line {ln}: item index {index} out of order (expected {len(rows)})")
        rows.append((index, vals, ln))
    if not rows:
        raise InputError(f"{source}: the mission is empty (no items after the header)")
    notes: list[str] = []
    first = rows[0][1]
    if int(first[3]) == 16:
        lat0, lon0 = check_latlon(first[8], first[9], where=f"{source}: item 0 (home)")
        if int(first[2]) in (0, 5):
            alt0 = first[10]
        else:
            alt0 = 0.0
            notes.append("home altitude AMSL unknown (row 0 is not in an AMSL frame): 0 m assumed")
        body = rows[1:]
        notes.append("row 0 taken as the home position")
    else:
        pos = next((r for r in rows if not (r[1][8] == 0.0 and r[1][9] == 0.0)), None)
        if pos is None:
            raise InputError(f"{source}: no item has a position (all latitudes/longitudes are 0)")
        lat0, lon0 = check_latlon(pos[1][8], pos[1][9], where=f"{source}: item {pos[0]}")
        alt0 = 0.0
        body = rows
        notes.append(f"no home row: origin at item {pos[0]} ({lat0:.7f}, {lon0:.7f}), altitude datum 0 m AMSL assumed")
    if abs(alt0) > 20_000:
        raise InputError(f"{source}: item 0 (home): altitude {alt0:g} m AMSL is not plausible")
    if lat0 == 0.0 and lon0 == 0.0:
        raise InputError(f"{source}: item 0 (home) is at 0N 0E (unset home position)")
    items = [MissionItem(str(i), int(v[3]), int(v[2]), (v[4], v[5], v[6], v[7], v[8], v[9], v[10])) for i, v, _ in body]
    if not items:
        raise InputError(f"{source}: the mission has only a home row, no item to fly")
    return build_mission(items, home=(lat0, lon0, alt0), source=source, format="qgc-wpl",
                         default_speed=default_speed, notes=notes, rtl_altitude=rtl_altitude)


def _is_float(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True
