"""MAVLink mission items to a waypoint polyline: the semantics shared by ``.plan`` and ``QGC WPL`` files.

Rules (``docs/missions.md`` lists each command and how it is flown):

* The vehicle starts on the ground at home, ``(L, H, Z) = (0, 0, 0)``.
* NAV_WAYPOINT (16): a point of the path; param1 is a hold time, param2 the acceptance radius (the corner
  allowance; 0 = the vehicle's default). NAV_SPLINE_WAYPOINT (82): a point (the spline is not modelled).
* NAV_LOITER_UNLIM / TURNS / TIME (17/18/19): a circle of radius ``|param3|`` about the position, clockwise for a
  positive radius, for one turn (17, which never ends: later items are skipped), param1 turns (18) or param1
  seconds (19); radius 0 is a hold at the point (19: for its time). NAV_LOITER_TO_ALT (31): fly to the position at
  the current altitude, then climb or descend to its altitude on a circle of radius ``|param2|`` (MAVLink puts this
  radius in param2), or vertically for radius 0.
* NAV_TAKEOFF (22) / NAV_VTOL_TAKEOFF (84): climb vertically to the takeoff altitude, then (if it has a
  position) fly to it.
* NAV_LAND (21) / NAV_VTOL_LAND (85): fly to the position at the current altitude, then descend to the
  ground (H = 0: flat ground at the home altitude, the paper's flat-Earth assumption), at the vertical limit.
* NAV_RETURN_TO_LAUNCH (20): climb to the vehicle's return altitude if below it (0: none), fly home, descend
  to H = 0.
* NAV_DELAY (93): param1 seconds (>= 0) of hold where the vehicle is.
* Latitude and longitude both 0 (or both absent / NaN in a ``.plan``, which QGC writes as ``null``)
  mean "here": the current horizontal position (the centre of the last loiter circle after one).
* Consecutive items at the same position are one place with the holds added (a zero-length leg is a hold).
* DO_CHANGE_SPEED (178): speed types 0 (air) and 1 (ground) set the speed of the following legs;
  -2 restores the default; -1 and types 2/3 (climb/descent) change nothing (reported).
* Heading (:attr:`refshaper.missions.model.Waypoint.heading`): in a ``.plan``, param4 of NAV_WAYPOINT,
  NAV_SPLINE_WAYPOINT, NAV_TAKEOFF and NAV_LAND is the yaw at the point (degrees from North; NaN / ``null``, QGC's
  default, leaves the heading to the autopilot: none). A ``QGC WPL`` file's param4 is not read (Mission Planner
  writes 0 there and ArduPilot does not fly it). CONDITION_YAW (115), in either: param1 degrees, absolute
  (param4 0) or relative to the last heading given (param4 1, param3 -1 counter-clockwise), for the next point;
  its rate (param2) and turn direction are not modelled (the vehicle's heading limits, the short way).
* DO_JUMP (177) is refused (loops are not unrolled). Every other item has no position on the path
  (camera, gimbal, ROI, ...) and is skipped and reported.
* Frames: 0/5 global AMSL; 3/6 relative to home; 10/11 above terrain, taken as relative to home (no
  terrain data: flat ground at the home altitude, reported); anything else is refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from .geodetic import check_latlon, to_local
from ..model import (
    MAX_HOLD_S,
    MAX_LOITER_RADIUS_M,
    MAX_TURNS,
    MIN_LEG_M,
    Mission,
    Orbit,
    SkippedItem,
    Waypoint,
    wrap_angle,
)

__all__ = ["MissionItem", "build_mission", "COMMAND_NAMES"]

COMMAND_NAMES = {
    16: "NAV_WAYPOINT", 17: "NAV_LOITER_UNLIM", 18: "NAV_LOITER_TURNS", 19: "NAV_LOITER_TIME",
    20: "NAV_RETURN_TO_LAUNCH", 21: "NAV_LAND", 22: "NAV_TAKEOFF", 31: "NAV_LOITER_TO_ALT",
    82: "NAV_SPLINE_WAYPOINT", 84: "NAV_VTOL_TAKEOFF", 85: "NAV_VTOL_LAND", 93: "NAV_DELAY",
    115: "CONDITION_YAW", 177: "DO_JUMP", 178: "DO_CHANGE_SPEED", 189: "DO_LAND_START",
    195: "DO_SET_ROI_LOCATION", 201: "DO_SET_ROI", 203: "DO_DIGICAM_CONTROL", 205: "DO_MOUNT_CONTROL",
    206: "DO_SET_CAM_TRIGG_DIST", 530: "SET_CAMERA_MODE", 2000: "IMAGE_START_CAPTURE",
    2001: "IMAGE_STOP_CAPTURE", 2500: "VIDEO_START_CAPTURE", 2501: "VIDEO_STOP_CAPTURE",
}

_POINT = {16, 17, 18, 19, 31, 82}
_TAKEOFF = {22, 84}
_LAND = {21, 85}
_RTL = 20
_DELAY = 93
_CONDITION_YAW = 115
_FRAMES_AMSL = {0, 5}
_FRAMES_RELATIVE = {3, 6}
_FRAMES_TERRAIN = {10, 11}


@dataclass(frozen=True)
class MissionItem:
    """One raw MAVLink mission item as a file stores it.

    Parameters
    ----------
    item : str
        Its index in the file (``"4"``, ``"1.3"`` inside a complex item), for messages.
    command : int
        MAV_CMD id.
    frame : int
        MAV_FRAME id.
    params : tuple of float
        param1..param7 (param5/6/7 = latitude, longitude, altitude); NaN where the file has none.
    """

    item: str
    command: int
    frame: int
    params: tuple[float, float, float, float, float, float, float]

    def name(self) -> str:
        """The MAV_CMD name (``"MAV_CMD <id>"`` for commands this module does not name)."""
        return COMMAND_NAMES.get(self.command, f"MAV_CMD {self.command}")


def _is_here(lat: float, lon: float) -> bool:
    return (lat == 0.0 and lon == 0.0) or (math.isnan(lat) and math.isnan(lon))


def _radius(value: float, where: str, what: str) -> float:
    """A signed loiter radius (NaN = not given = 0), refusing infinite or absurd values."""
    if math.isnan(value):
        return 0.0
    if not math.isfinite(value) or abs(value) > MAX_LOITER_RADIUS_M:
        raise InputError(f"{where}: {what} radius {value:g} m is not valid (|radius| at most {MAX_LOITER_RADIUS_M:g} m)")
    return float(value)


def _seconds(value: float, where: str, what: str) -> float:
    if math.isnan(value):
        return 0.0
    if not (0.0 <= value <= MAX_HOLD_S):
        raise InputError(f"{where}: {what} {value:g} s is not valid (0 to {MAX_HOLD_S:g} s)")
    return float(value)


def build_mission(
    items: list[MissionItem],
    *,
    home: tuple[float, float, float],
    source: str,
    format: str,
    default_speed: float | None,
    notes: list[str] | None = None,
    rtl_altitude: float = 0.0,
    display: tuple = (),
) -> Mission:
    """Interpret ``items`` (in order) into a :class:`Mission` about ``home = (lat, lon, alt_amsl)``.

    Parameters
    ----------
    items : list of MissionItem
    home : tuple of float
        ``(lat, lon, alt_amsl)`` of the local frame's origin.
    source, format : str
        For messages and :attr:`Mission.format`.
    default_speed : float or None
        The plan's default leg speed.
    notes : list of str, optional
        Notes already made by the reader.
    rtl_altitude : float
        NAV_RETURN_TO_LAUNCH climbs to at least this height above home before flying home (0: no climb).
    display : tuple
        Display-only points (:attr:`Mission.display`).

    Raises
    ------
    InputError
        An item with an unsupported frame or command (DO_JUMP), a bad coordinate, altitude, radius, time or
        turn count, or a path with fewer than two places. The message names file and item.
    """
    notes = list(notes or [])
    skipped: list[SkippedItem] = []
    wps: list[Waypoint] = [Waypoint((0.0, 0.0, 0.0), kind="start", item=None)]
    speed: float | None = None
    terrain_noted = False
    ended_by: str | None = None
    heading: float | None = None  # set by CONDITION_YAW or a point's param4, for the next point added
    last_heading: float | None = None  # the last heading given, for a relative CONDITION_YAW

    def cur() -> np.ndarray:
        return np.array(wps[-1].position)

    def add(pos, kind: str, item: str | None, *, hold: float = 0.0, implied: bool = False,
            acceptance: float | None = None, orbit: Orbit | None = None) -> None:
        nonlocal heading
        pos = tuple(float(v) for v in pos)
        if implied and np.linalg.norm(np.subtract(pos, wps[-1].position)) < MIN_LEG_M:
            return  # a leg the mission implies (climb, descent, return) that is already flown
        wps.append(Waypoint(pos, kind=kind, item=item, speed=speed, hold=hold, acceptance=acceptance,
                            orbits=() if orbit is None else (orbit,), heading=heading))
        heading = None

    def yaw_param(value: float, where: str, what: str) -> float | None:
        """A point's param4 as a heading (rad), None when NaN or in a WPL file."""
        if math.isnan(value) or format != "qgc-plan":
            return None
        if not abs(value) <= 3600.0:
            raise InputError(f"{where}: {what} yaw (param4) {value:g} degrees is not a valid heading")
        return wrap_angle(math.radians(value))

    for it in items:
        where = f"{source}: item {it.item}"
        cmd = it.command
        if ended_by is not None:
            skipped.append(SkippedItem(it.item, cmd, f"never reached: the mission loiters forever at item {ended_by}"))
            continue
        p = it.params
        if cmd == 178:
            kind, value = p[0], p[1]
            if not math.isfinite(value):
                if math.isinf(value):
                    raise InputError(f"{where}: DO_CHANGE_SPEED speed {value:g} m/s is not a valid speed")
                skipped.append(SkippedItem(it.item, cmd, "DO_CHANGE_SPEED without a speed: no change"))
            elif value == -2:
                speed = None
            elif value == -1 or value == 0:
                skipped.append(SkippedItem(it.item, cmd, f"DO_CHANGE_SPEED {value:g}: no change"))
            elif value < 0 or value > 1000:
                raise InputError(f"{where}: DO_CHANGE_SPEED speed {value:g} m/s is not a valid speed")
            elif kind in (2.0, 3.0):
                skipped.append(SkippedItem(it.item, cmd, "DO_CHANGE_SPEED of climb/descent speed: not modelled"))
            else:
                speed = float(value)
            continue
        if cmd == _CONDITION_YAW:
            angle, relative = p[0], p[3]
            if not (math.isfinite(angle) and abs(angle) <= 3600.0):
                raise InputError(f"{where}: CONDITION_YAW angle (param1) {angle:g} degrees is not a valid heading")
            if relative == 1.0:
                if last_heading is None:
                    skipped.append(SkippedItem(it.item, cmd, "CONDITION_YAW relative to a heading the mission has "
                                               "not given: no change"))
                    continue
                turn = math.radians(abs(angle)) * (-1.0 if p[2] == -1.0 else 1.0)
                heading = wrap_angle(last_heading + turn)
            else:
                heading = wrap_angle(math.radians(angle))
            last_heading = heading
            continue
        if cmd == 177:
            raise InputError(f"{where}: DO_JUMP (177) is not supported: unroll the loop into waypoints in the planner")
        if cmd == _RTL:
            here = cur()
            h = max(float(here[1]), float(rtl_altitude))
            add((here[0], h, here[2]), "rtl", it.item, implied=True)
            add((0.0, h, 0.0), "rtl", it.item, implied=True)
            add((0.0, 0.0, 0.0), "rtl", it.item, implied=True)
            continue
        if cmd == _DELAY:
            if math.isfinite(p[0]) and p[0] >= 0:
                add(tuple(cur()), "waypoint", it.item, hold=_seconds(p[0], where, "NAV_DELAY delay"))
            else:
                skipped.append(SkippedItem(it.item, cmd, "NAV_DELAY until a time of day: not modelled"))
            continue
        if cmd not in _POINT | _TAKEOFF | _LAND:
            skipped.append(SkippedItem(it.item, cmd, f"{it.name()} has no position on the path"))
            continue
        # --- a command with a position
        lat, lon, alt = p[4], p[5], p[6]
        if math.isinf(lat) or math.isinf(lon):
            raise InputError(f"{where}: {it.name()} latitude/longitude is infinite")
        here_h = _is_here(lat, lon)
        frame = it.frame
        if frame in _FRAMES_TERRAIN and not terrain_noted:
            notes.append("altitudes above terrain are taken as relative to home (no terrain data: flat ground at the home altitude)")
            terrain_noted = True
        elif frame not in _FRAMES_AMSL | _FRAMES_RELATIVE | _FRAMES_TERRAIN:
            raise InputError(
                f"{where}: {it.name()} uses MAV_FRAME {frame}; supported frames are 0/5 (AMSL), 3/6 (relative to home), "
                "10/11 (above terrain)"
            )
        if cmd in _LAND:
            height = 0.0
        else:
            if not math.isfinite(alt):
                raise InputError(f"{where}: {it.name()} has no finite altitude ({alt!r})")
            if abs(alt) > 1e6:
                raise InputError(f"{where}: {it.name()} altitude {alt:g} m is not plausible")
            height = alt - home[2] if frame in _FRAMES_AMSL else alt
        if here_h:
            horiz = cur()[[0, 2]]
        else:
            la, lo = check_latlon(lat, lon, where=f"{where}: {it.name()}")
            q = to_local(la, lo, home[2] + height, home)
            horiz = q[[0, 2]]
            height = float(q[1]) if frame in _FRAMES_AMSL else height
        if cmd in _TAKEOFF | _LAND | {16, 82}:
            own = yaw_param(p[3], where, it.name())
            if own is not None:
                heading = last_heading = own
        if cmd in _TAKEOFF:
            here = cur()
            add((here[0], height, here[2]), "takeoff", it.item, implied=True)
            add((horiz[0], height, horiz[1]), "takeoff", it.item, implied=True)
            continue
        if cmd in _LAND:
            here = cur()
            add((horiz[0], here[1], horiz[1]), "land", it.item, implied=True)
            add((horiz[0], 0.0, horiz[1]), "land", it.item, implied=True)
            continue
        pos = (horiz[0], height, horiz[1])
        if cmd in (16, 82):
            hold = _seconds(p[0], where, f"{it.name()} hold time")
            acc = p[1] if cmd == 16 and math.isfinite(p[1]) and p[1] > 0 else None
            if cmd == 16 and math.isfinite(p[1]) and (p[1] < 0 or p[1] > MAX_LOITER_RADIUS_M):
                raise InputError(f"{where}: NAV_WAYPOINT acceptance radius {p[1]:g} m is not valid")
            if cmd == 16 and math.isfinite(p[2]) and p[2] != 0:
                notes.append(f"item {it.item}: NAV_WAYPOINT pass radius {p[2]:g} m is not modelled (the leg passes "
                             "through the waypoint)")
            if cmd == 82:
                notes.append(f"item {it.item}: NAV_SPLINE_WAYPOINT flown as a waypoint (the spline is not modelled)")
            add(pos, "waypoint", it.item, hold=hold, acceptance=acc)
            continue
        # --- loiters
        if cmd == 31:
            r = _radius(p[1], where, "NAV_LOITER_TO_ALT")
            start = (horiz[0], float(cur()[1]), horiz[1])
            if abs(r) >= MIN_LEG_M:
                add(start, "loiter", it.item, orbit=Orbit(abs(r), r > 0, to_height=height, item=it.item))
            else:
                add(start, "loiter", it.item)
                add(pos, "loiter", it.item, implied=True)
            continue
        r = _radius(p[2], where, it.name())
        circle = abs(r) >= MIN_LEG_M
        if cmd == 17:
            ended_by = it.item
            if circle:
                notes.append(f"item {it.item}: NAV_LOITER_UNLIM loiters until told otherwise: one turn flown, the "
                             "reference ends on the circle")
            add(pos, "loiter", it.item, orbit=Orbit(abs(r), r > 0, turns=1.0, item=it.item) if circle else None)
        elif cmd == 18:
            turns = p[0]
            if not math.isfinite(turns) or turns < 0 or turns > MAX_TURNS:
                raise InputError(f"{where}: NAV_LOITER_TURNS turns {turns:g} is not valid (0 to {MAX_TURNS:g})")
            if circle and turns > 0:
                add(pos, "loiter", it.item, orbit=Orbit(abs(r), r > 0, turns=turns, item=it.item))
            else:
                notes.append(f"item {it.item}: NAV_LOITER_TURNS with {'radius 0' if not circle else '0 turns'}: "
                             "flown as a point")
                add(pos, "loiter", it.item)
        else:  # 19
            t = _seconds(p[0], where, "NAV_LOITER_TIME time")
            if circle and t > 0:
                add(pos, "loiter", it.item, orbit=Orbit(abs(r), r > 0, duration=t, item=it.item))
            else:
                add(pos, "loiter", it.item, hold=t)
    if len(wps) == 1:
        raise InputError(f"{source}: the mission has no item with a position (nothing to fly)")
    if heading is not None:
        notes.append("a heading given after the last point (CONDITION_YAW) is not flown: no point follows it")
    return Mission(tuple(wps), source=source, format=format, home=home, default_speed=default_speed,
                   skipped=tuple(skipped), notes=tuple(notes), display=display)
