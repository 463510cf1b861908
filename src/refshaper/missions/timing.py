"""Time parametrisation of a mission: the reference ``chi(t)`` a shaper smooths.

Two ways, one result type (:class:`TimedPath`):

* **the polyline** (``limits=None``): each leg at constant speed, each hold a pause; ``chi`` is continuous and
  piecewise linear like the paper's polyline (38). This is the reference of refshaper 0.1 and of the comparison.
* **the plan within the limits** (``limits`` given; what :func:`refshaper.missions.smooth_mission` flies). The path
  is a chain of primitives: straight legs, turn arcs, loiter circles (helices for NAV_LOITER_TO_ALT) and holds.

  - At a waypoint the vehicle passes (no hold), the corner is **cut inside its acceptance radius** ``R`` by the
    arc tangent to both legs at the distance ``R`` from the waypoint (at most half of either leg), flown at most at
    PX4's corner speed ``sqrt(a_turn R tan(alpha / 2))`` (``a_turn`` = ``MPC_XY_TRAJ_P * MPC_ACC_HOR``, ``alpha``
    the angle between the legs): that speed is exactly the one that keeps the lateral acceleration on this arc
    (radius ``R tan(alpha / 2)``) at ``a_turn``. The path passes the waypoint at ``R (1 - sin(alpha/2)) /
    cos(alpha/2)`` (0.41 R for a right angle).
  - A loiter circle is entered and left at rest (where its line meets it); with no corner rule (``corner_accel``
    0) corners are flown at the leg speed, as the polyline flies them.
  - Along the path, a jerk-limited speed profile per primitive (an S-curve: at most three phases to change speed,
    one to cruise, three to change again), starting and ending at rest, stopping for each hold, keeping every
    velocity, acceleration and jerk component within the per-axis limits (the vertical ones on the vertical axis:
    vertical legs are flown at the climb or descent limit). On an arc, the centripetal acceleration and its jerk
    ``v^3 / r^2`` use at most :data:`ARC_ACCEL_SHARE` of the limits, the speed change the rest. The speed changes
    are jerk-limited; the path's curvature steps where an arc meets a line (the acceleration steps by at most
    ``a_turn``): smoothing that is the shaper's job.

The reference speed bound ``X2`` of (17) is the largest per-axis speed component of ``chi``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._validation import positive_finite
from ..errors import InputError
from ..limits import Limits
from .model import MIN_LEG_M, Mission, Orbit

__all__ = ["TimedPath", "OrbitFlight", "time_parametrise", "MAX_PHASES", "MAX_DURATION_S", "ARC_ACCEL_SHARE",
           "PLAN_SHARE"]

#: Most phases a mission may have (each primitive has at most seven).
MAX_PHASES = 2_000_000
#: Longest mission accepted (s): a hundred days; a longer one has a speed or a time in the wrong unit.
MAX_DURATION_S = 1e7
#: Share of the acceleration and jerk limits the planned reference uses for its speed changes: the rest is the
#: shaper's margin to catch up the lag it builds where the path's curvature steps.
PLAN_SHARE = 0.8
#: On an arc, at most this share of each acceleration and jerk limit is taken by the curvature (centripetal), the
#: rest by the speed changes along it (so their sum stays within the limit on every axis).
ARC_ACCEL_SHARE = 0.5

_LINE, _ARC, _HOLD = 0, 1, 2
_NORTH, _UP, _EAST = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])
#: Points at which an arc's tangent and normal are sampled for its per-axis caps.
_ARC_SAMPLES = 65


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


# ------------------------------------------------------------------------------------------------------------
# the primitives
# ------------------------------------------------------------------------------------------------------------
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
    """Per-axis speed caps and acceleration and jerk limits; a primitive's cruise speed, acceleration and jerk."""

    def __init__(self, limits: Limits | None, ref_speed_cap: float) -> None:
        if limits is None:
            self.v_lo, self.v_hi = np.full(3, -ref_speed_cap), np.full(3, ref_speed_cap)
            self.acc, self.jerk = np.full(3, math.inf), np.full(3, math.inf)
        else:
            v_lo, v_hi, acc, jerk = limits.per_axis(3)
            self.v_lo, self.v_hi = np.maximum(v_lo, -ref_speed_cap), np.minimum(v_hi, ref_speed_cap)
            self.acc, self.jerk = acc, jerk

    def _speed_cap(self, dirs: np.ndarray) -> float:
        """Largest speed with every velocity component within its cap, for unit-speed directions ``dirs`` (m, 3)."""
        up = np.max(np.maximum(dirs, 0.0), axis=0)
        down = np.max(np.maximum(-dirs, 0.0), axis=0)
        cap = math.inf
        for i in range(3):
            if up[i] > 1e-12:
                cap = min(cap, self.v_hi[i] / up[i])
            if down[i] > 1e-12:
                cap = min(cap, -self.v_lo[i] / down[i])
        return cap

    def _rate_caps(self, dirs: np.ndarray) -> tuple[float, float]:
        comp = np.abs(dirs).max(axis=0)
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
        n_comp = np.abs(normal).max(axis=0)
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


def time_parametrise(
    mission: Mission,
    *,
    default_speed: float,
    ref_speed_cap: float,
    speed: float | None = None,
    limits: Limits | None = None,
    acceptance_radius: float = 0.0,
    corner_accel: float = 0.0,
) -> TimedPath:
    """Time-parametrise ``mission``: the constant-speed polyline, or the plan within ``limits`` (module docstring).

    Parameters
    ----------
    mission : Mission
    default_speed : float
        Speed of legs with no speed of their own when the mission has no default either, m/s.
    ref_speed_cap : float
        Largest allowed per-axis speed component (below the vehicle's ``v_max``); a leg asking for more is slowed
        to it, and listed in :attr:`TimedPath.slowed`.
    speed : float, optional
        Speed of *every* leg (overrides the mission's speeds, and the vertical limits' own speed), m/s.
    limits : Limits, optional
        The vehicle's limits (vertical axis 1): the plan within them; None: the constant-speed polyline.
    acceptance_radius : float
        Corner allowance (m) of waypoints that give none (with ``limits``).
    corner_accel : float
        Lateral acceleration of the corner rule, m/s^2 (with ``limits``; 0: corners flown at the leg speed).

    Returns
    -------
    TimedPath

    Examples
    --------
    >>> from refshaper.missions import Mission, Waypoint
    >>> m = Mission((Waypoint((0, 0, 0)), Waypoint((10, 0, 0)), Waypoint((10, 0, 10), hold=2.0)))
    >>> tp = time_parametrise(m, default_speed=5.0, ref_speed_cap=4.0)
    >>> tp.arrival.tolist(), tp.duration, tp.ref_speed_max
    ([0.0, 2.5, 5.0], 7.0, 4.0)
    >>> from refshaper import Limits
    >>> tp = time_parametrise(m, default_speed=5.0, ref_speed_cap=4.0, limits=Limits(4.0, 2.0, 1e9))
    >>> round(tp.duration, 3)   # 2.5 s up to 4 m/s at 0.8 x 2 m/s^2, 1.25 s at 4 m/s, the corner, back, the hold
    9.5
    >>> tp = time_parametrise(m, default_speed=5.0, ref_speed_cap=4.0, limits=Limits(4.0, 2.0, 1e9), corner_accel=1.5)
    >>> round(tp.duration, 3)   # the corner rule with no acceptance radius: a stop at the corner
    12.0
    """
    default_speed = positive_finite("default_speed", default_speed)
    cap = positive_finite("ref_speed_cap", ref_speed_cap)
    if speed is not None:
        speed = positive_finite("speed", speed)
    if not isinstance(mission, Mission):
        raise InputError(f"time_parametrise needs a Mission, got {type(mission).__name__}")
    if limits is not None and not isinstance(limits, Limits):
        raise InputError(f"limits must be a refshaper.Limits, got {type(limits).__name__}")
    acceptance_radius = float(acceptance_radius)
    corner_accel = float(corner_accel)
    if not (math.isfinite(acceptance_radius) and acceptance_radius >= 0 and math.isfinite(corner_accel)
            and corner_accel >= 0):
        raise InputError("acceptance_radius and corner_accel must be finite numbers >= 0")
    if limits is None and not any(w.orbits for w in mission.waypoints):
        return _polyline(mission, default_speed, cap, speed)
    return _planned(mission, default_speed, cap, speed, limits, acceptance_radius, corner_accel)


def _polyline(mission: Mission, default_speed: float, cap: float, speed: float | None) -> TimedPath:
    """Constant speed per leg, pauses for holds (refshaper 0.1's parametrisation, the same arithmetic)."""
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
    with np.errstate(over="ignore", divide="ignore"):
        leg_t = length / speeds
    _check_duration(mission, float(leg_t.sum()) + sum(w.hold for w in mission.waypoints))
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
    kt, kx = np.array(knot_t), np.array(knot_x)
    n = kt.size - 1
    seg = np.diff(kx, axis=0)
    seg_len = np.linalg.norm(seg, axis=1)
    dur = np.diff(kt)
    moving = seg_len > 0
    u = np.zeros((n, 3))
    u[moving] = seg[moving] / seg_len[moving, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        v = np.where(moving & (dur > 0), seg_len / np.where(dur > 0, dur, 1.0), 0.0)
    return TimedPath(phase_t=kt, phase_prim=np.arange(n), phase_s=np.zeros(n), phase_v=v, phase_a=np.zeros(n),
                     phase_j=np.zeros(n), prim_kind=np.where(moving, _LINE, _HOLD), prim_p0=kx[:-1].copy(), prim_u=u,
                     prim_arc=np.zeros((n, 16)), prim_comp=np.abs(u).max(axis=1), arrival=arrival, leg_speed=speeds,
                     leg_velocity=vel, slowed=tuple(slowed), planned=False, polyline_knots=kx)


def _planned(mission: Mission, default_speed: float, cap: float, speed: float | None, limits: Limits | None,
             acceptance: float, corner_accel: float) -> TimedPath:
    caps = _Caps(limits, cap)
    fallback = mission.default_speed or default_speed
    wps = mission.waypoints
    prims: list[_Prim] = []
    slowed: list[int] = []
    n_legs = max(len(wps) - 1, 0)
    leg_speed, leg_velocity = np.zeros(n_legs), np.zeros((n_legs, 3))
    here = np.array(wps[0].position, dtype=np.float64)

    def line_to(target: np.ndarray, asked: float, *, allowance: float = 0.0, wp: int = -1,
                pass_through: bool = False) -> _Prim | None:
        nonlocal here
        d = target - here
        L = float(np.linalg.norm(d))
        if L < MIN_LEG_M:
            here = target
            return None
        prim = _Prim(_LINE, L, p0=here.copy(), u=d / L, cruise=asked, allowance=allowance, waypoint_end=wp,
                     pass_through=pass_through)
        caps.line(prim)
        prims.append(prim)
        here = target
        return prim

    def hold(duration: float, wp: int = -1) -> None:
        if duration > 0:
            prims.append(_Prim(_HOLD, p0=here.copy(), hold=duration, waypoint_end=wp, cruise=0.0))

    def circle(o: Orbit, centre: np.ndarray, asked: float) -> None:
        nonlocal here
        r = o.radius
        phi0 = _angle_about(centre, here)
        e2 = _EAST if o.clockwise else -_EAST  # phi grows from North towards East: clockwise seen from above
        arc = np.zeros(16)
        arc[0:3] = (centre[0], here[1], centre[2])
        arc[3], arc[4] = r, phi0 if o.clockwise else -phi0
        arc[6:9], arc[9:12], arc[12:15] = _NORTH, e2, _UP
        prim = _Prim(_ARC, 2.0 * math.pi * r, arc=arc, cruise=asked, orbit=o)
        caps.arc(prim)
        v = prim.cruise
        if o.to_height is not None:
            dh = o.to_height - float(here[1])
            if abs(dh) < MIN_LEG_M:
                return
            v_vert = caps.v_hi[1] if dh > 0 else -caps.v_lo[1]
            if speed is not None:
                v_vert = min(v_vert, speed)
            prim.length = v * abs(dh) / v_vert
            arc[5] = dh / prim.length
            caps.arc(prim)  # the helix: its climb rate caps the speed too
            prim.length = max(prim.length, prim.cruise * abs(dh) / v_vert)
            arc[5] = dh / prim.length
        elif o.turns is not None:
            prim.length = 2.0 * math.pi * r * o.turns
        else:
            assert o.duration is not None  # an orbit has exactly one of turns, duration, to_height
            prim.length = v * o.duration
        caps.arc(prim)
        prims.append(prim)
        here = prim.point(prim.length)

    for k, w in enumerate(wps):
        pos = np.array(w.position, dtype=np.float64)
        allowance = acceptance if w.acceptance is None else w.acceptance
        orbit_speed = speed if speed is not None else (w.speed or fallback)
        own = k > 0 and w.kind == "loiter" and bool(w.orbits) and w.hold == 0.0
        if k > 0:
            d = pos - here
            horizontal = math.hypot(d[0], d[2]) >= MIN_LEG_M
            asked = speed if speed is not None else ((w.speed or fallback) if horizontal else math.inf)
            target = pos
            if own:  # a loiter's own circle: fly straight to its nearest point, not through the centre
                target = _circle_point(pos, w.orbits[0].radius, _angle_about(pos, here), pos[1])
            last = k == len(wps) - 1
            prim = line_to(target, asked, allowance=allowance, wp=k,
                           pass_through=not (own or w.hold > 0 or w.orbits or last))
            if prim is not None:
                leg_speed[k - 1] = prim.cruise
                leg_velocity[k - 1] = prim.u * prim.cruise
                if math.isfinite(asked) and prim.cruise < asked * (1 - 1e-12):
                    slowed.append(k)
        hold(w.hold, wp=k)
        for j, o in enumerate(w.orbits):
            if not (own and j == 0):  # the vehicle is at the centre (or elsewhere): out to the circle first
                line_to(_circle_point(pos, o.radius, _angle_about(pos, here), here[1]), orbit_speed)
            circle(o, pos, orbit_speed)
    if not prims:
        raise InputError(f"{mission.source}: the mission has no leg to fly")
    _check_duration(mission, sum(p.hold if p.kind == _HOLD else p.length / p.cruise for p in prims))
    if corner_accel > 0.0:
        prims = _cut_corners(prims, caps, corner_accel)
    return _profile(mission, prims, corner_accel, leg_speed, leg_velocity, slowed)


def _check_duration(mission: Mission, lower_bound: float) -> None:
    """Refuse a mission that would take longer than :data:`MAX_DURATION_S` (before any arithmetic overflows)."""
    if not lower_bound <= MAX_DURATION_S:
        raise InputError(f"{mission.source}: the mission would take at least {lower_bound:.3g} s at its speeds (more "
                         f"than {MAX_DURATION_S:.0e} s): check its speeds and hold times")


def _cut_corners(prims: list[_Prim], caps: _Caps, a_turn: float) -> list[_Prim]:
    """Replace each pass-through corner between two lines by the arc tangent to both at the acceptance radius."""
    out: list[_Prim] = []
    full = [p.length for p in prims]
    for k, p in enumerate(prims):
        out.append(p)
        if not (p.kind == _LINE and p.pass_through and p.allowance > 0 and k + 1 < len(prims)
                and prims[k + 1].kind == _LINE):
            continue
        q = prims[k + 1]
        cosang = float(np.clip(np.dot(p.u, q.u), -1.0, 1.0))
        turn = math.acos(cosang)
        if turn < 1e-6 or turn > math.pi - 1e-3:
            continue
        d = min(p.allowance, 0.5 * full[k], 0.5 * full[k + 1])
        rho = d / math.tan(0.5 * turn)
        corner = p.p0 + p.u * p.length  # the waypoint (p may already be shortened at its start)
        a_pt = corner - d * p.u
        inward = q.u - cosang * p.u
        inward /= np.linalg.norm(inward)
        centre = a_pt + rho * inward
        arc = np.zeros(16)
        arc[0:3], arc[3], arc[4] = centre, rho, 0.0
        arc[6:9], arc[9:12] = -inward, p.u
        prim = _Prim(_ARC, rho * turn, arc=arc, cruise=min(p.cruise, q.cruise), waypoint_end=p.waypoint_end,
                     closest=p.waypoint_end)
        caps.arc(prim, lateral=a_turn)
        p.length -= d
        p.waypoint_end = -1
        q.p0 = corner + d * q.u
        q.length -= d
        out.append(prim)
    return [p for p in out if p.kind != _LINE or p.length >= 1e-9]


def _change_time(dv: float, acc: float, jerk: float) -> float:
    """Time of a jerk-limited speed change by ``dv >= 0`` from zero acceleration to zero acceleration."""
    if dv <= 0.0:
        return 0.0
    if math.isinf(jerk):
        return 0.0 if math.isinf(acc) else dv / acc
    if math.isfinite(acc) and dv >= acc * acc / jerk:
        return dv / acc + acc / jerk
    return 2.0 * math.sqrt(dv / jerk)


def _change_distance(va: float, vb: float, acc: float, jerk: float) -> float:
    """Distance covered by that change from ``va`` to ``vb`` (its speed profile is symmetric: the mean speed)."""
    return 0.5 * (va + vb) * _change_time(abs(vb - va), acc, jerk)


def _change_phases(va: float, vb: float, acc: float, jerk: float) -> list[tuple[float, float, float]]:
    """(duration, initial acceleration, jerk) of the phases changing the speed from ``va`` to ``vb``."""
    dv = abs(vb - va)
    sg = 1.0 if vb >= va else -1.0
    if dv <= 0.0 or (math.isinf(acc) and math.isinf(jerk)):
        return []
    if math.isinf(jerk):
        return [(dv / acc, sg * acc, 0.0)]
    if math.isfinite(acc) and dv >= acc * acc / jerk:
        tj = acc / jerk
        return [(tj, 0.0, sg * jerk), (dv / acc - tj, sg * acc, 0.0), (tj, sg * acc, -sg * jerk)]
    ap = math.sqrt(dv * jerk)
    return [(ap / jerk, 0.0, sg * jerk), (ap / jerk, sg * ap, -sg * jerk)]


def _reach(v0: float, v_hi: float, length: float, acc: float, jerk: float) -> float:
    """The largest speed up to ``v_hi`` that can be reached from ``v0`` (or braked to ``v0``) within ``length``."""
    if v_hi <= v0 or _change_distance(v0, v_hi, acc, jerk) <= length:
        return v_hi
    lo, hi = v0, v_hi
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if _change_distance(v0, mid, acc, jerk) <= length:
            lo = mid
        else:
            hi = mid
    return lo


def _peak(v0: float, v1: float, vc: float, length: float, acc: float, jerk: float) -> float:
    """The largest cruise speed up to ``vc`` with which a primitive goes from ``v0`` to ``v1`` within ``length``."""
    lo = max(v0, v1)
    if vc <= lo:
        return lo

    def fits(v: float) -> bool:
        return _change_distance(v0, v, acc, jerk) + _change_distance(v, v1, acc, jerk) <= length

    if fits(vc):
        return vc
    hi = vc
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if fits(mid):
            lo = mid
        else:
            hi = mid
    return lo


def _junction_ok(a: _Prim, b: _Prim) -> bool:
    """The path's direction is continuous where ``a`` meets ``b`` (a turn arc, or straight on)."""
    ta, tb = a.tangent(a.length), b.tangent(0.0)
    return float(np.dot(ta, tb)) > 1.0 - 1e-6


def _profile(mission, prims, corner_accel, leg_speed, leg_velocity, slowed) -> TimedPath:
    """Junction speeds (continuity of direction, forward and backward passes) and an S-curve per primitive."""
    n = len(prims)
    if 7 * n > MAX_PHASES:
        raise InputError(f"{mission.source}: the mission has {n} legs and arcs (more than {MAX_PHASES // 7}): split it")
    junction = np.zeros(n + 1)  # speed at the start of primitive k = at the end of k - 1
    for k in range(1, n):
        a, b = prims[k - 1], prims[k]
        if a.kind == _HOLD or b.kind == _HOLD:
            continue
        if corner_accel <= 0.0 or _junction_ok(a, b):  # no corner rule: corners at the leg speed, as the polyline
            junction[k] = min(a.cruise, b.cruise)
    for k in range(n):  # forward: reachable from the start of the primitive
        p = prims[k]
        if p.kind != _HOLD:
            junction[k + 1] = _reach(junction[k], junction[k + 1], p.length, p.accel, p.jerk)
    for k in range(n - 1, -1, -1):  # backward: able to brake to the next junction
        p = prims[k]
        if p.kind != _HOLD:
            junction[k] = _reach(junction[k + 1], junction[k], p.length, p.accel, p.jerk)
    pt, pp, ps, pv, pa, pj = [0.0], [], [], [], [], []

    def phase_end(t_end: float, k: int, s: float, v: float, a: float, j: float) -> None:
        """Append one phase: its end time, primitive, start arc length, speed, acceleration and jerk."""
        pt.append(t_end)
        pp.append(k)
        ps.append(s)
        pv.append(v)
        pa.append(a)
        pj.append(j)

    t = 0.0
    arrival = np.full(len(mission.waypoints), -1.0)
    arrival[0] = 0.0
    orbit_flights = []
    for k, p in enumerate(prims):
        t_start = t
        if p.kind == _HOLD:
            t += p.hold
            phase_end(t, k, 0.0, 0.0, 0.0, 0.0)
        else:
            v0, v1, L = junction[k], junction[k + 1], p.length
            if math.isinf(p.accel) and math.isinf(p.jerk):
                phases, v = [(L / p.cruise, 0.0, 0.0)], p.cruise
            else:
                vp = _peak(v0, v1, p.cruise, L, p.accel, p.jerk)
                d_c = max(L - _change_distance(v0, vp, p.accel, p.jerk) - _change_distance(vp, v1, p.accel, p.jerk),
                          0.0)
                phases = (_change_phases(v0, vp, p.accel, p.jerk) + [(d_c / vp if vp > 0 else 0.0, 0.0, 0.0)]
                          + _change_phases(vp, v1, p.accel, p.jerk))
                v = v0
            s = 0.0
            for dur, a0, jj in phases:
                if dur <= 0.0:
                    continue
                t += dur
                phase_end(t, k, s, v, a0, jj)
                s += v * dur + 0.5 * a0 * dur * dur + jj * dur**3 / 6.0
                v += a0 * dur + 0.5 * jj * dur * dur
        if p.orbit is not None:
            o = p.orbit
            c = p.arc[0:3]
            orbit_flights.append(OrbitFlight(o.item, (float(c[0]), float(c[1]), float(c[2])), float(p.arc[3]),
                                             o.clockwise, p.length / (2.0 * math.pi * p.arc[3]), p.cruise, t_start, t))
        if p.waypoint_end >= 0 and arrival[p.waypoint_end] < 0:
            arrival[p.waypoint_end] = 0.5 * (t_start + t) if p.closest >= 0 else (t_start if p.kind == _HOLD else t)
    if not math.isfinite(t):
        raise InputError(f"{mission.source}: the mission duration is not finite")
    for k in range(1, len(arrival)):  # a waypoint no primitive ends at (a loiter's centre): the time before it
        if arrival[k] < 0:
            arrival[k] = arrival[k - 1]
    notes = tuple(f"loiter of item {o.item}: flown at {o.speed:.3g} m/s, what the limits allow on a {o.radius:g} m "
                  "circle" for o in orbit_flights if o.speed < 0.999 * (mission.default_speed or 0.0))
    kind = np.array([p.kind for p in prims])
    return TimedPath(phase_t=np.array(pt), phase_prim=np.array(pp, dtype=np.int64), phase_s=np.array(ps),
                     phase_v=np.array(pv), phase_a=np.array(pa), phase_j=np.array(pj), prim_kind=kind,
                     prim_p0=np.array([p.p0 for p in prims]), prim_u=np.array([p.u for p in prims]),
                     prim_arc=np.array([p.arc for p in prims]), prim_comp=np.array([p.comp for p in prims]),
                     arrival=arrival, leg_speed=leg_speed, leg_velocity=leg_velocity, slowed=tuple(slowed),
                     orbits=tuple(orbit_flights), planned=True, notes=notes)
