"""Time parametrisation of a mission (:func:`time_parametrise`): the constant-speed polyline, or the plan within the
limits built from the primitives, their corners and the S-curve profile (the package docstring says how)."""

from __future__ import annotations

import math

import numpy as np

from ..._validation import positive_finite
from ...errors import InputError
from ...limits import Limits
from ..model import MIN_LEG_M, Mission, Orbit
from .corners import _cut_corners
from .primitives import _EAST, _NORTH, _UP, _angle_about, _Caps, _circle_point, _Prim
from .scurve import _profile
from .timed_path import _ARC, _HOLD, _LINE, TimedPath

__all__ = ["time_parametrise", "MAX_DURATION_S"]


#: Longest mission accepted (s): a hundred days; a longer one has a speed or a time in the wrong unit.
MAX_DURATION_S = 1e7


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
