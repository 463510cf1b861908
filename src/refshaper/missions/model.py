"""What every mission reader returns: a local waypoint polyline with per-leg speeds and a report.

Coordinates are local, in metres, in the paper's axis order ``(L, H, Z)`` of (1)/(3):
``L`` = North, ``H`` = Up (altitude above the home position), ``Z`` = East (see ``docs/missions.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError

__all__ = ["Waypoint", "SkippedItem", "Mission", "AXES", "MAX_RANGE_M", "MAX_HEIGHT_M", "MIN_LEG_M"]

#: Names of the local axes, in column order: the paper's (L, H, Z).
AXES = ("L_north", "H_up", "Z_east")

#: Largest horizontal distance of a waypoint from home accepted as a mission (m); beyond it the file
#: is refused as absurd (a wrong sign, degrees given as radians, a 0N 0E point taken literally, ...).
MAX_RANGE_M = 100_000.0
#: Largest |height| above home accepted (m).
MAX_HEIGHT_M = 20_000.0
#: Two consecutive waypoints closer than this (m) are duplicates.
MIN_LEG_M = 0.01


@dataclass(frozen=True)
class Waypoint:
    """One vertex of the mission polyline.

    Parameters
    ----------
    position : tuple of float
        ``(L, H, Z)`` in metres: North, Up, East of the home position.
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
    """

    position: tuple[float, float, float]
    kind: str = "waypoint"
    item: str | None = None
    speed: float | None = None
    hold: float = 0.0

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
        if not (math.isfinite(h) and h >= 0.0):
            raise InputError(f"{_where(self.item)}hold time must be a finite number >= 0, got {self.hold!r}")
        object.__setattr__(self, "hold", h)


@dataclass(frozen=True)
class SkippedItem:
    """A file item that is not part of the path (no position, or not reachable), and why."""

    item: str
    command: int | None
    reason: str

    def __str__(self) -> str:
        cmd = "" if self.command is None else f" (command {self.command})"
        return f"item {self.item}{cmd}: {self.reason}"


def _where(item: str | None) -> str:
    return "" if item is None else f"item {item}: "


@dataclass(frozen=True)
class Mission:
    """A mission as a local polyline: the input of :func:`refshaper.missions.smooth_mission`.

    Parameters
    ----------
    waypoints : tuple of Waypoint
        At least two, no two consecutive ones closer than :data:`MIN_LEG_M`, all within
        :data:`MAX_RANGE_M` / :data:`MAX_HEIGHT_M` of home.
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

    Raises
    ------
    InputError
        Fewer than two waypoints, consecutive duplicates, absurd coordinates; the message names the file
        and the item.
    """

    waypoints: tuple[Waypoint, ...]
    source: str = "<memory>"
    format: str = "local"
    home: tuple[float, float, float] | None = None
    default_speed: float | None = None
    skipped: tuple[SkippedItem, ...] = field(default_factory=tuple)
    notes: tuple[str, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        wps = tuple(self.waypoints)
        object.__setattr__(self, "waypoints", wps)
        object.__setattr__(self, "skipped", tuple(self.skipped))
        object.__setattr__(self, "notes", tuple(self.notes))
        src = self.source
        if not all(isinstance(w, Waypoint) for w in wps):
            raise InputError(f"{src}: waypoints must be Waypoint objects")
        if len(wps) == 0:
            raise InputError(f"{src}: the mission has no waypoint with a position")
        if len(wps) == 1:
            raise InputError(f"{src}: {_where(wps[0].item)}the mission has a single waypoint: a path needs at least two")
        if self.default_speed is not None:
            s = float(self.default_speed)
            if not (math.isfinite(s) and s > 0):
                raise InputError(f"{src}: default speed must be a finite number > 0, got {self.default_speed!r}")
            object.__setattr__(self, "default_speed", s)
        for w in wps:
            L, H, Z = w.position
            if math.hypot(L, Z) > MAX_RANGE_M or abs(H) > MAX_HEIGHT_M:
                raise InputError(
                    f"{src}: {_where(w.item)}waypoint {w.position[0]:.0f} m N, {w.position[2]:.0f} m E, "
                    f"{w.position[1]:.0f} m up of home is absurdly far (limit {MAX_RANGE_M / 1000:.0f} km, "
                    f"{MAX_HEIGHT_M / 1000:.0f} km up): check the coordinates and the home position"
                )
        p = self.positions
        d = np.linalg.norm(np.diff(p, axis=0), axis=1)
        for k in np.flatnonzero(d < MIN_LEG_M):
            a, b = wps[k], wps[k + 1]
            raise InputError(
                f"{src}: {_where(b.item or a.item)}waypoint duplicates the previous one"
                f"{'' if a.item is None else f' (item {a.item})'} at ({', '.join(f'{v:.2f}' for v in b.position)}) m: "
                "remove one of them"
            )

    @property
    def positions(self) -> np.ndarray:
        """Waypoint positions, shape (n, 3), columns ``(L, H, Z)`` in metres."""
        return np.array([w.position for w in self.waypoints], dtype=np.float64)

    def __len__(self) -> int:
        return len(self.waypoints)
