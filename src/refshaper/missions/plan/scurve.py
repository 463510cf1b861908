"""The S-curve speed profile along the primitives: jerk-limited speed changes (at most three phases each), the junction
speeds (forward and backward passes) and the phases of :class:`~.timed_path.TimedPath`."""

from __future__ import annotations

import math

import numpy as np

from ...errors import InputError
from .corners import _junction_ok
from .timed_path import _HOLD, OrbitFlight, TimedPath

__all__ = ["MAX_PHASES"]


#: Most phases a mission may have (each primitive has at most seven).
MAX_PHASES = 2_000_000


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
