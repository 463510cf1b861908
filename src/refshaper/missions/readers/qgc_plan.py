"""QGroundControl ``.plan`` files (JSON): plan version 1, mission version 2, as QGC writes them.

Simple items become :class:`~refshaper.missions.mavlink.MissionItem` s interpreted by
:func:`~refshaper.missions.mavlink.build_mission`. Complex items are flown from the mission items QGC stores in
``TransectStyleComplexItem.Items`` (what it uploads to the vehicle: transects, turnaround legs, camera commands):

* ``survey`` of version 4 or 5 (QGC also loads 2 and 3, which store no items: it regenerates them; refused
  here), ``CorridorScan`` of version 2 (the only one QGC loads); the nested ``TransectStyleComplexItem`` of
  version 1 or 2 (a missing version is 1, as in QGC);
* ``StructureScan`` stores no items (QGC regenerates them from the polygon): refused;
* a complex item of another type or version, or whose ``Items`` is missing or malformed, is refused in one line
  naming the item and the field.

``VisualTransectPoints`` are the points QGC draws; they are kept in :attr:`Mission.display` for plots and never
flown.
"""

from __future__ import annotations

import json
import math
import os
from typing import Any

from ...errors import InputError
from ._io import read_text
from .geodetic import check_latlon, to_local
from .mavlink import MissionItem, build_mission
from ..model import Mission

__all__ = ["read_plan", "parse_plan", "ROTARY_WING_TYPES", "COMPLEX_VERSIONS"]

#: MAV_TYPE values that hover (their legs default to the plan's ``hoverSpeed``, others to ``cruiseSpeed``).
ROTARY_WING_TYPES = {2, 3, 4, 13, 14, 15, 29}
#: Complex item type -> the versions flown here (the ones QGroundControl loads that store their items).
COMPLEX_VERSIONS = {"survey": (4, 5), "CorridorScan": (2,)}
#: Versions of the nested ``TransectStyleComplexItem`` QGroundControl loads (a missing version is 1).
TRANSECT_STYLE_VERSIONS = (1, 2)


def read_plan(path: str | os.PathLike, *, rtl_altitude: float = 0.0) -> Mission:
    """Read a QGroundControl ``.plan`` file.

    Parameters
    ----------
    path : str or path-like
    rtl_altitude : float
        Return altitude of NAV_RETURN_TO_LAUNCH (m above home; 0: return at the current altitude).

    Returns
    -------
    Mission

    Raises
    ------
    InputError
        Malformed JSON, a file that is not a Plan, an unknown version, a missing or malformed section or
        item, no position at all, ... The message is one line naming the file and the item.

    Examples
    --------
    >>> m = read_plan("tests/data/px4_MC_mission_box.plan")   # doctest: +SKIP
    >>> len(m)                                                # doctest: +SKIP
    8
    """
    return parse_plan(read_text(path), source=str(path), rtl_altitude=rtl_altitude)


def _num(value: Any, where: str, *, allow_null: bool = True) -> float:
    if value is None and allow_null:
        return math.nan
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"{where} must be a number, got {json.dumps(value)[:40]}")
    v = float(value)
    if math.isnan(v):
        raise InputError(f"{where} is NaN (QGC writes a missing value as null)")
    return v


def _get(obj: Any, key: str, typ: type | tuple, where: str) -> Any:
    if not isinstance(obj, dict):
        raise InputError(f"{where} must be a JSON object")
    if key not in obj:
        raise InputError(f"{where} has no '{key}'")
    v = obj[key]
    if not isinstance(v, typ) or isinstance(v, bool) and typ in (int, float, (int, float)):
        names = typ.__name__ if isinstance(typ, type) else "/".join(t.__name__ for t in typ)
        raise InputError(f"{where}: '{key}' must be {names}, got {json.dumps(v)[:40]}")
    return v


def _simple(obj: Any, label: str, source: str, where: str | None = None) -> MissionItem:
    where = where or f"{source}: item {label}"
    if not isinstance(obj, dict):
        raise InputError(f"{where} must be a JSON object")
    command = _get(obj, "command", int, where)
    frame = _get(obj, "frame", int, where)
    params = _get(obj, "params", list, where)
    if len(params) != 7:
        raise InputError(f"{where}: 'params' must have 7 values, got {len(params)}")
    vals = tuple(_num(v, f"{where}: param{i + 1}") for i, v in enumerate(params))
    return MissionItem(label, command, frame, vals)  # type: ignore[arg-type]


def _version(obj: dict, where: str, field: str, default: int | None = None) -> int:
    v = obj.get("version", default)
    if isinstance(v, bool) or not isinstance(v, int):
        raise InputError(f"{where}: {field}'version' must be an integer, got {json.dumps(v)[:20]}")
    return v


def _complex(obj: dict, label: str, source: str, display: list) -> list[MissionItem]:
    where = f"{source}: item {label}"
    kind = obj.get("complexItemType")
    if kind == "StructureScan":
        raise InputError(f"{where}: complex item \"StructureScan\" stores no flown items in the plan (QGroundControl "
                         "regenerates them from its polygon when it loads it): convert it to waypoints in QGroundControl")
    if not isinstance(kind, str) or kind not in COMPLEX_VERSIONS:
        raise InputError(f"{where}: complexItemType {json.dumps(kind)[:40]} is not known (flown: survey, CorridorScan)")
    version = _version(obj, f"{where} ({kind})", "")
    if version not in COMPLEX_VERSIONS[kind]:
        known = ", ".join(map(str, COMPLEX_VERSIONS[kind]))
        why = (" stores no flown items (QGroundControl regenerates them): open and save the plan again in "
               "QGroundControl" if kind == "survey" and version in (2, 3) else " is not one QGroundControl writes")
        raise InputError(f"{where} ({kind}): 'version' {version}{why} (flown: {known})")
    where = f"{where} ({kind})"
    if "TransectStyleComplexItem" not in obj:
        raise InputError(f"{where}: has no 'TransectStyleComplexItem' (where its flown Items are)")
    tsc = _get(obj, "TransectStyleComplexItem", dict, where)
    tv = _version(tsc, where, "TransectStyleComplexItem.", default=1)
    if tv not in TRANSECT_STYLE_VERSIONS:
        raise InputError(f"{where}: TransectStyleComplexItem.version {tv} is not supported (QGroundControl loads 1 and 2)")
    if "Items" not in tsc:
        raise InputError(f"{where}: has no TransectStyleComplexItem.Items (the flown items); its VisualTransectPoints "
                         "are display points and are not flown")
    inner = tsc["Items"]
    if not isinstance(inner, list):
        raise InputError(f"{where}: TransectStyleComplexItem.Items must be a list of mission items, got "
                         f"{json.dumps(inner)[:40]}")
    if not inner:
        raise InputError(f"{where}: TransectStyleComplexItem.Items is empty (no flight path stored)")
    out = []
    for j, o in enumerate(inner):
        sub = f"{label}.{j}"
        if not isinstance(o, dict) or o.get("type") != "SimpleItem":
            got = o.get("type") if isinstance(o, dict) else o
            raise InputError(f"{where}: TransectStyleComplexItem.Items[{j}] must be a SimpleItem object, got "
                             f"{json.dumps(got)[:40]}")
        out.append(_simple(o, sub, source, where=f"{where}: TransectStyleComplexItem.Items[{j}] (item {sub})"))
    if not any(it.command in (16, 82) for it in out):
        raise InputError(f"{where}: TransectStyleComplexItem.Items has no waypoint (NAV_WAYPOINT) to fly")
    pts = tsc.get("VisualTransectPoints")
    if pts is not None:
        if not isinstance(pts, list):
            raise InputError(f"{where}: TransectStyleComplexItem.VisualTransectPoints must be a list of [lat, lon]")
        cam = tsc.get("CameraCalc")
        h = cam.get("DistanceToSurface") if isinstance(cam, dict) else None
        h = float(h) if isinstance(h, (int, float)) and not isinstance(h, bool) and math.isfinite(h) else 0.0
        latlon = []
        for j, pt in enumerate(pts):
            if not isinstance(pt, list) or len(pt) != 2:
                raise InputError(f"{where}: VisualTransectPoints[{j}] must be [lat, lon]")
            la = _num(pt[0], f"{where}: VisualTransectPoints[{j}] latitude", allow_null=False)
            lo = _num(pt[1], f"{where}: VisualTransectPoints[{j}] longitude", allow_null=False)
            latlon.append(check_latlon(la, lo, where=f"{where}: VisualTransectPoints[{j}]"))
        display.append((label, latlon, h))
    return out


def parse_plan(text: str, *, source: str = "<plan>", rtl_altitude: float = 0.0) -> Mission:
    """Parse the text of a ``.plan`` file (see :func:`read_plan`)."""
    try:
        root = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"{source}: malformed JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}") from None
    except RecursionError:
        raise InputError(f"{source}: malformed JSON (nested too deeply)") from None
    if not isinstance(root, dict):
        raise InputError(f"{source}: not a QGroundControl plan (the JSON is not an object)")
    if root.get("fileType") != "Plan":
        raise InputError(f"{source}: not a QGroundControl plan (fileType is {json.dumps(root.get('fileType'))[:40]}, expected \"Plan\")")
    version = root.get("version")
    if version != 1 or isinstance(version, bool):
        raise InputError(f"{source}: unsupported plan file version {json.dumps(version)[:20]} (supported: 1)")
    if "mission" not in root:
        raise InputError(f"{source}: the plan has no 'mission' section")
    mission = _get(root, "mission", dict, f"{source}: plan")
    mv = mission.get("version")
    if mv != 2 or isinstance(mv, bool):
        raise InputError(f"{source}: unsupported mission section version {json.dumps(mv)[:20]} (supported: 2)")
    where = f"{source}: mission"
    home_raw = _get(mission, "plannedHomePosition", list, where)
    if len(home_raw) != 3:
        raise InputError(f"{where}: 'plannedHomePosition' must be [lat, lon, alt], got {len(home_raw)} values")
    hl = [_num(v, f"{where}: plannedHomePosition[{i}]", allow_null=False) for i, v in enumerate(home_raw)]
    lat0, lon0 = check_latlon(hl[0], hl[1], where=f"{where}: plannedHomePosition")
    if not math.isfinite(hl[2]) or abs(hl[2]) > 20_000:
        raise InputError(f"{where}: plannedHomePosition altitude {hl[2]!r} m AMSL is not plausible")
    if lat0 == 0.0 and lon0 == 0.0:
        raise InputError(f"{where}: plannedHomePosition is 0N 0E (unset): set the home position in QGroundControl")
    home = (lat0, lon0, hl[2])
    items_raw = _get(mission, "items", list, where)
    if not items_raw:
        raise InputError(f"{source}: the mission is empty (no items)")
    vehicle = mission.get("vehicleType")
    if vehicle is not None and (isinstance(vehicle, bool) or not isinstance(vehicle, int)):
        raise InputError(f"{where}: 'vehicleType' must be a MAV_TYPE number, got {json.dumps(vehicle)[:40]}")
    key = "hoverSpeed" if vehicle in ROTARY_WING_TYPES or vehicle is None else "cruiseSpeed"
    default_speed = None
    notes: list[str] = []
    if key in mission:
        s = _num(mission[key], f"{where}: {key}")
        if math.isinf(s):
            raise InputError(f"{where}: {key} is {s} (not a number QGC writes): give a finite speed or null")
        if math.isfinite(s) and s > 0:
            default_speed = s
            notes.append(f"default leg speed {s:g} m/s from the plan's {key}")
    items: list[MissionItem] = []
    shown: list = []
    for i, obj in enumerate(items_raw):
        label = str(i)
        if not isinstance(obj, dict):
            raise InputError(f"{source}: item {label} must be a JSON object")
        typ = obj.get("type")
        if typ == "SimpleItem":
            items.append(_simple(obj, label, source))
        elif typ == "ComplexItem":
            items.extend(_complex(obj, label, source, shown))
        else:
            raise InputError(f"{source}: item {label} has unknown type {json.dumps(typ)[:40]} (expected SimpleItem or ComplexItem)")
    display = tuple((f"item {lab} display points", tuple(tuple(float(v) for v in to_local(la, lo, home[2] + h, home))
                                                          for la, lo in pts)) for lab, pts, h in shown)
    return build_mission(items, home=home, source=source, format="qgc-plan", default_speed=default_speed, notes=notes,
                         rtl_altitude=rtl_altitude, display=display)
