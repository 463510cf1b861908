"""What every mission reader returns: a local waypoint polyline with per-leg speeds and a report.

Coordinates are local, in metres, in the paper's axis order ``(L, H, Z)`` of (1)/(3):
``L`` = North, ``H`` = Up (altitude above the home position), ``Z`` = East (see ``docs/missions.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError

__all__ = ["Waypoint", "Orbit", "SkippedItem", "Mission", "AXES", "wrap_angle", "MAX_RANGE_M", "MAX_HEIGHT_M", "MIN_LEG_M",
           "MAX_HOLD_S", "MAX_TURNS", "MAX_LOITER_RADIUS_M", "merge_holds"]

#: Names of the local axes, in column order: the paper's (L, H, Z).
AXES = ("L_north", "H_up", "Z_east")

#: Largest horizontal distance of a waypoint from home accepted as a mission (m); beyond it the file
#: is refused as absurd (a wrong sign, degrees given as radians, a 0N 0E point taken literally, ...).
MAX_RANGE_M = 100_000.0
#: Largest ``|height|`` above home accepted (m).
MAX_HEIGHT_M = 20_000.0
#: Two consecutive waypoints closer than this (m) are at the same place: the second is a hold at the first.
MIN_LEG_M = 0.01
#: Longest hold or loiter time accepted (s): a day.
MAX_HOLD_S = 86_400.0
#: Most turns of one loiter accepted.
MAX_TURNS = 1000.0
#: Largest loiter or acceptance radius accepted (m).
MAX_LOITER_RADIUS_M = 10_000.0


@dataclass(frozen=True)
class Orbit:
    """A loiter circle flown at a waypoint: about its position, at its altitude, after it is reached.

    Exactly one of ``turns``, ``duration``, ``to_height`` is given.

    Parameters
    ----------
    radius : float
        m, > 0.
    clockwise : bool
        Seen from above (MAVLink: a positive radius is clockwise, a negative one counter-clockwise).
    turns : float, optional
        Full turns to fly (NAV_LOITER_TURNS; one for NAV_LOITER_UNLIM, which never ends).
    duration : float, optional
        Time on the circle, s (NAV_LOITER_TIME), from the moment it is reached.
    to_height : float, optional
        Height (m above home) to climb or descend to on the circle (NAV_LOITER_TO_ALT), at the vertical limit.
    item : str or None
        The file item.
    """

    radius: float
    clockwise: bool = True
    turns: float | None = None
    duration: float | None = None
    to_height: float | None = None
    item: str | None = None

    def __post_init__(self) -> None:
        r = float(self.radius)
        if not (math.isfinite(r) and MIN_LEG_M <= r <= MAX_LOITER_RADIUS_M):
            raise InputError(f"{_where(self.item)}loiter radius {self.radius!r} m must be between {MIN_LEG_M} and "
                             f"{MAX_LOITER_RADIUS_M:g} m")
        object.__setattr__(self, "radius", r)
        given = [k for k in ("turns", "duration", "to_height") if getattr(self, k) is not None]
        if len(given) != 1:
            raise InputError(f"{_where(self.item)}an orbit needs exactly one of turns, duration, to_height, got {given}")
        k = given[0]
        v = float(getattr(self, k))
        limit = {"turns": MAX_TURNS, "duration": MAX_HOLD_S, "to_height": MAX_HEIGHT_M}[k]
        if not (math.isfinite(v) and (abs(v) if k == "to_height" else v) <= limit and (k == "to_height" or v > 0)):
            raise InputError(f"{_where(self.item)}loiter {k} {getattr(self, k)!r} is not valid "
                             f"({'|height|' if k == 'to_height' else k} at most {limit:g}{'' if k == 'to_height' else ', > 0'})")
        object.__setattr__(self, k, v)
        object.__setattr__(self, "clockwise", bool(self.clockwise))


@dataclass(frozen=True)
class Waypoint:
    """One vertex of the mission polyline.

    Parameters
    ----------
    position : tuple of float
        ``(L, H, Z)`` in metres: North, Up, East of the home position (the centre of its orbits, if any).
    kind : str
        What put it there: ``"start"``, ``"takeoff"``, ``"waypoint"``, ``"loiter"``, ``"land"``, ``"rtl"``,
        ``"survey"``, ``"csv"``.
    item : str or None
        Index of the file item it comes from (``"3"``, or ``"2.5"`` inside a complex item; a CSV row
        number), None for points the mission implies (the start at home, the return of an RTL).
    speed : float or None
        Speed (m/s, along the path) of the leg that *arrives* at this waypoint; None uses the default.
    hold : float
        Time (s) spent at this waypoint before the next leg (hold time of NAV_WAYPOINT, loiter time).
    acceptance : float or None
        Acceptance radius (m) of the waypoint: the corner allowance within which the vehicle may cut it; None
        uses the vehicle's (NAV_WAYPOINT param2 = 0 means the autopilot's default).
    orbits : tuple of Orbit
        Loiter circles flown about ``position`` once it is reached (a loiter item's own circle is entered at the
        point nearest the vehicle, without passing the centre).
    heading : float or None
        Heading (rad, from North towards East, as MAVLink's yaw) the vehicle turns to on the leg that arrives at
        this waypoint and holds after it, until a later waypoint gives another; None: no heading given here.
        Wrapped to (-pi, pi].
    """

    position: tuple[float, float, float]
    kind: str = "waypoint"
    item: str | None = None
    speed: float | None = None
    hold: float = 0.0
    acceptance: float | None = None
    orbits: tuple[Orbit, ...] = ()
    heading: float | None = None

    def __post_init__(self) -> None:
        p = tuple(float(v) for v in self.position)
        if len(p) != 3:
            raise InputError(f"waypoint {self.item}: position needs 3 coordinates (L, H, Z), got {len(p)}")
        if not all(math.isfinite(v) for v in p):
            raise InputError(f"{_where(self.item)}position is not finite: {p}")
        object.__setattr__(self, "position", p)
        if self.speed is not None:
            s = float(self.speed)
            if not (math.isfinite(s) and s > 0.0):
                raise InputError(f"{_where(self.item)}speed must be a finite number > 0, got {self.speed!r}")
            object.__setattr__(self, "speed", s)
        h = float(self.hold)
        if not (math.isfinite(h) and 0.0 <= h <= MAX_HOLD_S):
            raise InputError(f"{_where(self.item)}hold time must be a finite number >= 0 (at most {MAX_HOLD_S:g} s), "
                             f"got {self.hold!r}")
        object.__setattr__(self, "hold", h)
        if self.acceptance is not None:
            a = float(self.acceptance)
            if not (math.isfinite(a) and 0.0 < a <= MAX_LOITER_RADIUS_M):
                raise InputError(f"{_where(self.item)}acceptance radius must be > 0 and at most "
                                 f"{MAX_LOITER_RADIUS_M:g} m, got {self.acceptance!r}")
            object.__setattr__(self, "acceptance", a)
        if self.heading is not None:
            y = float(self.heading)
            if not (math.isfinite(y) and abs(y) <= 1e3):
                raise InputError(f"{_where(self.item)}heading must be a finite angle in radians, got {self.heading!r}")
            object.__setattr__(self, "heading", wrap_angle(y))
        orbits = tuple(self.orbits)
        if not all(isinstance(o, Orbit) for o in orbits):
            raise InputError(f"{_where(self.item)}orbits must be Orbit objects")
        object.__setattr__(self, "orbits", orbits)


@dataclass(frozen=True)
class SkippedItem:
    """A file item that is not part of the path (no position, or not reachable), and why."""

    item: str
    command: int | None
    reason: str

    def __str__(self) -> str:
        cmd = "" if self.command is None else f" (command {self.command})"
        return f"item {self.item}{cmd}: {self.reason}"


def wrap_angle(a: float) -> float:
    """``a`` (rad) wrapped to (-pi, pi].

    >>> wrap_angle(3 * math.pi / 2), wrap_angle(-math.pi)
    (-1.5707963267948966, 3.141592653589793)
    """
    w = math.remainder(a, 2.0 * math.pi)
    return math.pi if w == -math.pi else w


def _where(item: str | None) -> str:
    return "" if item is None else f"item {item}: "


def merge_holds(waypoints) -> tuple[tuple[Waypoint, ...], tuple[str, ...]]:
    """Merge consecutive waypoints at the same place (closer than :data:`MIN_LEG_M`) into one: a zero-length leg is
    a hold, not an error. The first keeps its position, kind and arriving speed; holds add up, orbits follow one
    another, the smaller acceptance radius stays. Returns the waypoints and one note per merge."""
    out: list[Waypoint] = []
    notes: list[str] = []
    for w in waypoints:
        if out and math.dist(out[-1].position, w.position) < MIN_LEG_M:
            a = out.pop()
            acc = [r for r in (a.acceptance, w.acceptance) if r is not None]
            out.append(Waypoint(a.position, kind=a.kind, item=a.item, speed=a.speed, hold=min(a.hold + w.hold, MAX_HOLD_S),
                                acceptance=min(acc) if acc else None, orbits=a.orbits + w.orbits,
                                heading=w.heading if w.heading is not None else a.heading))
            what = (f"a hold of {w.hold:g} s" if w.hold > 0 else "no leg") + (" and its loiter" if w.orbits else "")
            notes.append(f"{_where(w.item) or 'a point '}at the same position as "
                         f"{'item ' + a.item if a.item is not None else 'the ' + a.kind}: {what} there")
            continue
        out.append(w)
    return tuple(out), tuple(notes)


@dataclass(frozen=True)
class Mission:
    """A mission as a local polyline: the input of :func:`refshaper.missions.smooth_mission`.

    Parameters
    ----------
    waypoints : tuple of Waypoint
        At least two places, all within :data:`MAX_RANGE_M` / :data:`MAX_HEIGHT_M` of home. Consecutive
        waypoints at the same place (closer than :data:`MIN_LEG_M`) are merged into one with the holds added
        (:func:`merge_holds`, noted in ``notes``): PX4 and ArduPilot fly such plans.
    source : str
        The file it was read from (used in every message).
    format : str
        ``"qgc-plan"``, ``"qgc-wpl"``, ``"csv"``.
    home : tuple of float or None
        Geodetic origin ``(lat, lon, alt_amsl)`` of the local frame, None for local-metre inputs.
    default_speed : float or None
        Speed of legs whose waypoint has no speed of its own (the plan's hover/cruise speed).
    skipped : tuple of SkippedItem
        Items not on the path, with the reason.
    notes : tuple of str
        Assumptions made while reading (altitude datum, "here" positions, frames, ...).
    display : tuple of (str, tuple of points)
        Points a planner draws but the vehicle does not fly (QGC's ``VisualTransectPoints``, at the item's
        altitude), labelled by item: plotted, never flown.

    Raises
    ------
    InputError
        Fewer than two places, absurd coordinates; the message names the file and the item.
    """

    waypoints: tuple[Waypoint, ...]
    source: str = "<memory>"
    format: str = "local"
    home: tuple[float, float, float] | None = None
    default_speed: float | None = None
    skipped: tuple[SkippedItem, ...] = field(default_factory=tuple)
    notes: tuple[str, ...] = field(default_factory=tuple)
    display: tuple[tuple[str, tuple[tuple[float, float, float], ...]], ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        wps = tuple(self.waypoints)
        object.__setattr__(self, "skipped", tuple(self.skipped))
        object.__setattr__(self, "display", tuple((str(k), tuple(tuple(map(float, p)) for p in pts))
                                                  for k, pts in self.display))
        src = self.source
        if not all(isinstance(w, Waypoint) for w in wps):
            raise InputError(f"{src}: waypoints must be Waypoint objects")
        if len(wps) == 0:
            raise InputError(f"{src}: the mission has no waypoint with a position")
        for w in wps:
            L, H, Z = w.position
            if math.hypot(L, Z) > MAX_RANGE_M or abs(H) > MAX_HEIGHT_M:
                raise InputError(
                    f"{src}: {_where(w.item)}waypoint {w.position[0]:.0f} m N, {w.position[2]:.0f} m E, "
                    f"{w.position[1]:.0f} m up of home is absurdly far (limit {MAX_RANGE_M / 1000:.0f} km, "
                    f"{MAX_HEIGHT_M / 1000:.0f} km up): check the coordinates and the home position"
                )
        wps, merged = merge_holds(wps)
        object.__setattr__(self, "waypoints", wps)
        object.__setattr__(self, "notes", tuple(self.notes) + merged)
        if len(wps) == 1 and not wps[0].orbits:
            raise InputError(f"{src}: {_where(wps[0].item)}the mission has a single place: a path needs at least two "
                             "(consecutive points at the same position are one place)")
        if self.default_speed is not None:
            s = float(self.default_speed)
            if not (math.isfinite(s) and s > 0):
                raise InputError(f"{src}: default speed must be a finite number > 0, got {self.default_speed!r}")
            object.__setattr__(self, "default_speed", s)

    @property
    def has_heading(self) -> bool:
        """Some waypoint gives a heading (the reference then has a heading channel)."""
        return any(w.heading is not None for w in self.waypoints)

    @property
    def positions(self) -> np.ndarray:
        """Waypoint positions, shape (n, 3), columns ``(L, H, Z)`` in metres."""
        return np.array([w.position for w in self.waypoints], dtype=np.float64)

    def __len__(self) -> int:
        return len(self.waypoints)
