"""A mission in time (:class:`TimedPath`): the phases of the reference ``chi`` along the path's primitives, evaluated
at any time (position, velocity, acceleration), and the loiter circles as flown (:class:`OrbitFlight`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["TimedPath", "OrbitFlight"]


#: Kinds of primitive (:attr:`TimedPath.prim_kind`): a straight leg, an arc or helix, a hold.
_LINE, _ARC, _HOLD = 0, 1, 2


@dataclass(frozen=True)
class OrbitFlight:
    """A loiter circle as flown by ``chi``: which item, where, how fast, from when to when."""

    item: str | None
    centre: tuple[float, float, float]
    radius: float
    clockwise: bool
    turns: float
    speed: float
    t_start: float
    t_end: float


@dataclass(frozen=True)
class TimedPath:
    """A mission in time: the phases of the reference ``chi``.

    Phase ``k`` runs from ``phase_t[k]`` to ``phase_t[k + 1]`` along primitive ``phase_prim[k]``, with the arc length
    from the primitive's start ``s(tau) = phase_s[k] + phase_v[k] tau + phase_a[k] tau^2 / 2 + phase_j[k] tau^3 / 6``.
    A primitive is a line ``p0 + u s``, a hold at ``p0``, or an arc ``c + r (cos phi e1 + sin phi e2) + k s e3``
    with ``phi = phi0 + s / r`` (``prim_arc`` holds ``c, r, phi0, k, e1, e2, e3``: 16 numbers).

    Attributes
    ----------
    arrival : numpy.ndarray
        Time ``chi`` reaches each waypoint or passes closest to it (n_waypoints,) (a loiter: reaches its circle).
    leg_speed : numpy.ndarray
        Cruise speed of the leg arriving at each waypoint but the first (n_waypoints - 1,), m/s.
    leg_velocity : numpy.ndarray
        Velocity of ``chi`` at cruise speed on each leg (n_waypoints - 1, 3).
    slowed : tuple of int
        Legs (index of the arriving waypoint) flown slower than asked to keep within the speed caps.
    orbits : tuple of OrbitFlight
        The loiter circles.
    planned : bool
        True for the plan within the limits, False for the constant-speed polyline.
    """

    phase_t: np.ndarray
    phase_prim: np.ndarray
    phase_s: np.ndarray
    phase_v: np.ndarray
    phase_a: np.ndarray
    phase_j: np.ndarray
    prim_kind: np.ndarray
    prim_p0: np.ndarray
    prim_u: np.ndarray
    prim_arc: np.ndarray
    prim_comp: np.ndarray
    arrival: np.ndarray
    leg_speed: np.ndarray
    leg_velocity: np.ndarray
    slowed: tuple[int, ...]
    orbits: tuple[OrbitFlight, ...] = ()
    planned: bool = False
    notes: tuple[str, ...] = field(default_factory=tuple)
    polyline_knots: np.ndarray | None = None

    @property
    def duration(self) -> float:
        """Time at which ``chi`` reaches the last place and stops, s."""
        return float(self.phase_t[-1])

    @property
    def knot_t(self) -> np.ndarray:
        """Phase boundary times (n_phases + 1,): the polyline's corners and hold ends."""
        return self.phase_t

    @property
    def knot_x(self) -> np.ndarray:
        """Positions at :attr:`knot_t` (n_phases + 1, 3)."""
        return self.polyline_knots if self.polyline_knots is not None else self.sample(self.phase_t)

    @property
    def end(self) -> np.ndarray:
        """Where ``chi`` stops, (3,)."""
        return self.sample(self.phase_t[-1:])[0]

    @property
    def ref_speed_max(self) -> float:
        """``X2`` of (17): the largest per-axis speed component of ``chi``, m/s."""
        dur = np.diff(self.phase_t)
        v_end = self.phase_v + self.phase_a * dur + 0.5 * self.phase_j * dur**2
        peak = np.maximum(np.abs(self.phase_v), np.abs(v_end))
        return float((peak * self.prim_comp[self.phase_prim]).max()) if peak.size else 0.0

    def _polyline_eval(self, t: np.ndarray, order: int) -> np.ndarray:
        kt, kx = self.phase_t, self.polyline_knots
        assert kx is not None  # called for a polyline only
        if order == 0:
            return np.stack([np.interp(t, kt, kx[:, j]) for j in range(3)], axis=1)
        out = np.zeros((t.size, 3))
        if order == 2:
            return out
        k = np.searchsorted(kt, t, side="right") - 1
        ok = (k >= 0) & (k < kt.size - 1)
        dt = np.diff(kt)
        dx = np.diff(kx, axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            v = np.where(dt[:, None] > 0, dx / np.where(dt > 0, dt, 1.0)[:, None], 0.0)
        out[ok] = v[k[ok]]
        return out

    def _eval(self, t, order: int) -> np.ndarray:
        t = np.asarray(t, dtype=np.float64).reshape(-1)
        if self.polyline_knots is not None:  # the polyline, exactly as 0.1 sampled it
            return self._polyline_eval(t, order)
        out = np.zeros((t.size, 3))
        m = self.phase_prim.size
        k = np.clip(np.searchsorted(self.phase_t, t, side="right") - 1, 0, m - 1)
        dur = self.phase_t[k + 1] - self.phase_t[k]
        outside = (t >= self.phase_t[-1]) | (t < self.phase_t[0])
        tau = np.clip(t - self.phase_t[k], 0.0, dur)
        jk = self.phase_j[k]
        s = self.phase_s[k] + self.phase_v[k] * tau + 0.5 * self.phase_a[k] * tau**2 + jk * tau**3 / 6.0
        v = np.where(outside, 0.0, self.phase_v[k] + self.phase_a[k] * tau + 0.5 * jk * tau**2)
        a = np.where(outside, 0.0, self.phase_a[k] + jk * tau)
        i = self.phase_prim[k]
        arc = self.prim_kind[i] == _ARC
        flat = ~arc
        u = self.prim_u[i[flat]]
        q = (s, v, a)[order][flat]
        out[flat] = u * q[:, None] + (self.prim_p0[i[flat]] if order == 0 else 0.0)
        if arc.any():
            P = self.prim_arc[i[arc]]
            c, r, phi0, kk = P[:, 0:3], P[:, 3], P[:, 4], P[:, 5]
            e1, e2, e3 = P[:, 6:9], P[:, 9:12], P[:, 12:15]
            sa = s[arc]
            phi = phi0 + sa / r
            cs, sn = np.cos(phi)[:, None], np.sin(phi)[:, None]
            if order == 0:
                out[arc] = c + r[:, None] * (cs * e1 + sn * e2) + (kk * sa)[:, None] * e3
            else:
                tang = -sn * e1 + cs * e2 + kk[:, None] * e3
                if order == 1:
                    out[arc] = tang * v[arc, None]
                else:
                    normal = -(cs * e1 + sn * e2) / r[:, None]
                    out[arc] = tang * a[arc, None] + normal * (v[arc] ** 2)[:, None]
        return out

    def sample(self, t) -> np.ndarray:
        """``chi(t)`` (n, 3); held at the last place after :attr:`duration`."""
        return self._eval(t, 0)

    def velocity(self, t) -> np.ndarray:
        """Right-continuous ``d chi/dt`` (n, 3); zero during holds and after the end."""
        return self._eval(t, 1)

    def acceleration(self, t) -> np.ndarray:
        """Right-continuous ``d^2 chi/dt^2`` (n, 3) (zero on the polyline)."""
        return self._eval(t, 2)
