"""Time parametrisation of a waypoint polyline: the non-smooth reference ``chi(t)`` of (17), (38).

Each leg is flown at constant speed along it and each hold is a pause, so ``chi`` is continuous and
piecewise linear, like the paper's polyline (38). The reference speed bound ``X2`` of (17) is the
largest per-axis speed component over the legs (the l-infinity norm the paper uses).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import positive_finite
from ..errors import InputError
from .model import Mission

__all__ = ["TimedPath", "time_parametrise"]


@dataclass(frozen=True)
class TimedPath:
    """A mission in time: knots of the piecewise-linear reference ``chi``.

    Attributes
    ----------
    knot_t : numpy.ndarray
        Knot times (n_knots,), non-decreasing from 0.
    knot_x : numpy.ndarray
        Positions at the knots (n_knots, 3), columns (L, H, Z).
    arrival : numpy.ndarray
        Time ``chi`` reaches each waypoint (n_waypoints,).
    leg_speed : numpy.ndarray
        Speed along each leg (n_waypoints - 1,), m/s.
    leg_velocity : numpy.ndarray
        Velocity of ``chi`` on each leg (n_waypoints - 1, 3).
    slowed : tuple of int
        Legs (index of the arriving waypoint) flown slower than asked to keep ``X2 <= ref_speed_cap``.
    """

    knot_t: np.ndarray
    knot_x: np.ndarray
    arrival: np.ndarray
    leg_speed: np.ndarray
    leg_velocity: np.ndarray
    slowed: tuple[int, ...]

    @property
    def duration(self) -> float:
        """Time at which ``chi`` reaches the last waypoint and stops, s."""
        return float(self.knot_t[-1])

    @property
    def ref_speed_max(self) -> float:
        """``X2`` of (17): the largest per-axis speed component of ``chi``, m/s."""
        return float(np.abs(self.leg_velocity).max())

    def sample(self, t) -> np.ndarray:
        """``chi(t)`` (n, 3); held at the last waypoint after :attr:`duration`."""
        t = np.asarray(t, dtype=np.float64)
        return np.stack([np.interp(t, self.knot_t, self.knot_x[:, j]) for j in range(3)], axis=1)

    def velocity(self, t) -> np.ndarray:
        """Right-continuous ``d chi/dt`` (n, 3); zero during holds and after the end."""
        t = np.asarray(t, dtype=np.float64)
        k = np.searchsorted(self.knot_t, t, side="right") - 1
        out = np.zeros((t.size, 3))
        ok = (k >= 0) & (k < self.knot_t.size - 1)
        dt = np.diff(self.knot_t)
        dx = np.diff(self.knot_x, axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            v = np.where(dt[:, None] > 0, dx / np.where(dt > 0, dt, 1.0)[:, None], 0.0)
        out[ok] = v[k[ok]]
        return out


def time_parametrise(
    mission: Mission,
    *,
    default_speed: float,
    ref_speed_cap: float,
    speed: float | None = None,
) -> TimedPath:
    """Fly ``mission`` at constant speed per leg, pausing for each waypoint's hold time.

    Parameters
    ----------
    mission : Mission
    default_speed : float
        Speed of legs with no speed of their own when the mission has no default either, m/s.
    ref_speed_cap : float
        Largest allowed per-axis speed component (must stay below the vehicle's ``v_max``); a leg asking
        for more is slowed to it, and listed in :attr:`TimedPath.slowed`.
    speed : float, optional
        Speed of *every* leg (overrides the mission's speeds), m/s.

    Examples
    --------
    >>> from refshaper.missions import Mission, Waypoint
    >>> m = Mission((Waypoint((0, 0, 0)), Waypoint((10, 0, 0)), Waypoint((10, 0, 10), hold=2.0)))
    >>> tp = time_parametrise(m, default_speed=5.0, ref_speed_cap=4.0)
    >>> tp.arrival.tolist(), tp.duration, tp.ref_speed_max
    ([0.0, 2.5, 5.0], 7.0, 4.0)
    """
    default_speed = positive_finite("default_speed", default_speed)
    cap = positive_finite("ref_speed_cap", ref_speed_cap)
    if speed is not None:
        speed = positive_finite("speed", speed)
    if not isinstance(mission, Mission):
        raise InputError(f"time_parametrise needs a Mission, got {type(mission).__name__}")
    p = mission.positions
    d = np.diff(p, axis=0)
    length = np.linalg.norm(d, axis=1)
    comp = np.abs(d).max(axis=1)
    fallback = mission.default_speed or default_speed
    speeds = np.empty(len(d))
    slowed = []
    for k, w in enumerate(mission.waypoints[1:]):
        s = speed if speed is not None else (w.speed or fallback)
        s_cap = cap * length[k] / comp[k]  # speed at which the largest component equals the cap
        if s > s_cap * (1 + 1e-12):
            s = s_cap
            slowed.append(k + 1)
        speeds[k] = s
    leg_t = length / speeds
    holds = np.array([w.hold for w in mission.waypoints])
    arrival = np.zeros(len(p))
    knot_t = [0.0]
    knot_x = [p[0]]
    t = 0.0
    if holds[0] > 0:
        t += holds[0]
        knot_t.append(t)
        knot_x.append(p[0])
    for k in range(len(d)):
        t += float(leg_t[k])
        arrival[k + 1] = t
        knot_t.append(t)
        knot_x.append(p[k + 1])
        if holds[k + 1] > 0:
            t += float(holds[k + 1])
            knot_t.append(t)
            knot_x.append(p[k + 1])
    if not math.isfinite(t):
        raise InputError(f"{mission.source}: the mission duration is not finite")
    vel = d / leg_t[:, None]
    return TimedPath(np.array(knot_t), np.array(knot_x), arrival, speeds, vel, tuple(slowed))
