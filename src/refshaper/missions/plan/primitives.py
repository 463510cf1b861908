"""The path's primitives (straight legs, arcs and helices, holds) and the per-axis caps of their speed, acceleration
and jerk from the vehicle's limits."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...limits import Limits
from ..model import Orbit
from .timed_path import _ARC

__all__ = ["PLAN_SHARE", "ARC_ACCEL_SHARE"]


#: Share of the acceleration and jerk limits the planned reference uses for its speed changes: the rest is the
#: shaper's margin to catch up the lag it builds where the path's curvature steps.
PLAN_SHARE = 0.8

#: On an arc, at most this share of each acceleration and jerk limit is taken by the curvature (centripetal), the
#: rest by the speed changes along it (so their sum stays within the limit on every axis).
ARC_ACCEL_SHARE = 0.5


_NORTH, _UP, _EAST = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])

#: Points at which an arc's tangent and normal are sampled for its per-axis caps.
_ARC_SAMPLES = 65


@dataclass
class _Prim:
    kind: int
    length: float = 0.0          # arc length along it (of the circular part on a helix)
    p0: np.ndarray = field(default_factory=lambda: np.zeros(3))   # line start / hold point
    u: np.ndarray = field(default_factory=lambda: np.zeros(3))    # line direction
    arc: np.ndarray = field(default_factory=lambda: np.zeros(16))  # c(3), r, phi0, k, e1(3), e2(3), e3(3), 0
    cruise: float = math.inf     # largest speed along it, m/s
    accel: float = math.inf      # largest acceleration along it, m/s^2
    jerk: float = math.inf       # largest jerk along it, m/s^3
    comp: float = 0.0            # largest velocity component per unit speed
    hold: float = 0.0
    allowance: float = 0.0       # acceptance radius of the waypoint at its end
    pass_through: bool = False   # the junction at its end may be cut by a turn arc
    waypoint_end: int = -1       # the waypoint it arrives at, or -1
    orbit: Orbit | None = None
    closest: int = -1            # a turn arc: the waypoint it cuts

    def point(self, s: float) -> np.ndarray:
        if self.kind == _ARC:
            c, r, phi0, k = self.arc[0:3], self.arc[3], self.arc[4], self.arc[5]
            phi = phi0 + s / r
            return c + r * (math.cos(phi) * self.arc[6:9] + math.sin(phi) * self.arc[9:12]) + k * s * self.arc[12:15]
        return self.p0 + self.u * s

    def tangent(self, s: float) -> np.ndarray:
        if self.kind == _ARC:
            phi = self.arc[4] + s / self.arc[3]
            t = -math.sin(phi) * self.arc[6:9] + math.cos(phi) * self.arc[9:12] + self.arc[5] * self.arc[12:15]
            return t / np.linalg.norm(t)
        return self.u


class _Caps:
    """Per-axis speed caps and acceleration and jerk limits; a primitive's cruise speed, acceleration and jerk.

    With ``horizontal_norm="euclid"`` the horizontal axes (0 and 2, North and East) count as one: the component of a
    direction there is the norm of its horizontal part (``_comp``), so the plan keeps the norms, as the tracker does."""

    def __init__(self, limits: Limits | None, ref_speed_cap: float) -> None:
        self.norm = limits is not None and limits.horizontal_norm == "euclid"
        if limits is None:
            self.v_lo, self.v_hi = np.full(3, -ref_speed_cap), np.full(3, ref_speed_cap)
            self.acc, self.jerk = np.full(3, math.inf), np.full(3, math.inf)
        else:
            v_lo, v_hi, acc, jerk = limits.per_axis(3)
            self.v_lo, self.v_hi = np.maximum(v_lo, -ref_speed_cap), np.minimum(v_hi, ref_speed_cap)
            self.acc, self.jerk = acc, jerk

    def _comp(self, dirs: np.ndarray) -> np.ndarray:
        """``|dirs|`` per axis (m, 3), the horizontal pair replaced by its norm under a Euclidean limit."""
        c = np.abs(dirs)
        if self.norm:
            c[:, 0] = c[:, 2] = np.hypot(dirs[:, 0], dirs[:, 2])
        return c

    def _speed_cap(self, dirs: np.ndarray) -> float:
        """Largest speed with every velocity component within its cap, for unit-speed directions ``dirs`` (m, 3)."""
        up = np.max(np.maximum(dirs, 0.0), axis=0)
        down = np.max(np.maximum(-dirs, 0.0), axis=0)
        if self.norm:  # the horizontal speed is a norm: its cap is symmetric (v_lo = -v_hi there)
            up[0] = up[2] = down[0] = down[2] = float(np.max(np.hypot(dirs[:, 0], dirs[:, 2])))
        cap = math.inf
        for i in range(3):
            if up[i] > 1e-12:
                cap = min(cap, self.v_hi[i] / up[i])
            if down[i] > 1e-12:
                cap = min(cap, -self.v_lo[i] / down[i])
        return cap

    def _rate_caps(self, dirs: np.ndarray) -> tuple[float, float]:
        comp = self._comp(dirs).max(axis=0)
        acc = jerk = math.inf
        for i in range(3):
            if comp[i] > 1e-12:
                acc = min(acc, self.acc[i] / comp[i])
                jerk = min(jerk, self.jerk[i] / comp[i])
        return PLAN_SHARE * acc, PLAN_SHARE * jerk

    def line(self, prim: _Prim) -> None:
        d = prim.u[None, :]
        prim.cruise = min(prim.cruise, self._speed_cap(d))
        prim.accel, prim.jerk = self._rate_caps(d)
        prim.comp = float(np.abs(prim.u).max())

    def arc(self, prim: _Prim, lateral: float = math.inf) -> None:
        """Caps on an arc; ``lateral`` bounds its centripetal acceleration (the corner rule's ``a_turn``)."""
        r = prim.arc[3]
        ss = np.linspace(0.0, prim.length, _ARC_SAMPLES)
        phi = prim.arc[4] + ss / r
        e1, e2, e3, k = prim.arc[6:9], prim.arc[9:12], prim.arc[12:15], prim.arc[5]
        tang = -np.sin(phi)[:, None] * e1 + np.cos(phi)[:, None] * e2 + k * e3
        normal = -(np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2)
        cap = self._speed_cap(tang)
        n_comp = self._comp(normal).max(axis=0)
        t_comp = np.abs(tang).max(axis=0)
        for i in range(3):
            if n_comp[i] > 1e-12:
                cap = min(cap, math.sqrt(ARC_ACCEL_SHARE * self.acc[i] * r / n_comp[i]),
                          (ARC_ACCEL_SHARE * self.jerk[i] * r * r / n_comp[i]) ** (1.0 / 3.0))
        if math.isfinite(lateral):
            cap = min(cap, math.sqrt(lateral * r))
        acc, jerk = self._rate_caps(tang)
        prim.cruise = min(prim.cruise, cap)
        prim.accel, prim.jerk = (1.0 - ARC_ACCEL_SHARE) * acc, (1.0 - ARC_ACCEL_SHARE) * jerk
        prim.comp = float(t_comp.max())


def _angle_about(centre: np.ndarray, frm: np.ndarray) -> float:
    d = frm[[0, 2]] - centre[[0, 2]]
    return math.atan2(d[1], d[0]) if math.hypot(d[0], d[1]) > 1e-9 else 0.0


def _circle_point(centre: np.ndarray, radius: float, phi: float, height: float) -> np.ndarray:
    return np.array([centre[0] + radius * math.cos(phi), height, centre[2] + radius * math.sin(phi)])
