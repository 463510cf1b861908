"""Kernel of the tracker's safety filter: braking, the safe jerk, the exact advance's test. This carries the guarantee.

The jerk is the nominal one when the next state stays in the invariant set ``S``, else the feasible end of a
bisection toward the braking jerk; the state then advances exactly for a constant jerk over the step
(:func:`refshaper.methods.tracker._law_kernel.integrate`). The proof is ``docs/tracker.md``, section 2; the Python
side is :mod:`.safety_filter`. Pure functions of scalars: no state layout.
"""

from __future__ import annotations

import math

from numba import njit

EPS = 2.220446049250313e-16


@njit(cache=True, inline="always", _nrt=False)
def v_stop(v: float, a: float, jmax: float, hmax: float) -> float:
    """Where braking takes the velocity: ``v + sign(a) (a^2 / (2 J) + min(|a| hmax / 2, J hmax^2 / 8))``, a bound
    (above for ``a > 0``, below for ``a < 0``) of the velocity reached by ``j = -sign(a) min(J, |a|/h)`` step after step
    with any steps ``h <= hmax``; continuous in ``a`` (``docs/tracker.md``, section 2)."""
    aa = abs(a)
    d = 0.5 * aa * aa / jmax + min(0.5 * aa * hmax, 0.125 * jmax * hmax * hmax)
    return v + d if a > 0.0 else v - d


@njit(cache=True, inline="always", _nrt=False)
def start_margin(a: float, vlo: float, vhi: float, jmax: float, hmax: float) -> float:
    """How far inside the velocity limits braking from a *given* state must end for it to be admitted as a start
    (:func:`admitted`): the margin the filter keeps its own states by (:func:`step_ok`'s, ``4 eps (|v_hi| + |v_lo|)
    (|a| / (J h) + 2)``, the rounding along the ``|a| / (J h)`` braking steps), at the largest step; 0 at rest, where
    braking does not move the state (``docs/tracker.md``, section 2, "Rounding")."""
    if a == 0.0:
        return 0.0
    return 4.0 * EPS * (abs(vhi) + abs(vlo)) * (abs(a) / (jmax * hmax) + 2.0)


@njit(cache=True, _nrt=False)
def admitted(v: float, a: float, vlo: float, vhi: float, amax: float, jmax: float, hmax: float) -> bool:
    """Whether ``(v, a)`` is admitted as an initial state: within the limits, and braking from it ends at least
    :func:`start_margin` inside them (``S`` less the rounding margin; a state at rest may be on a limit)."""
    if not (vlo <= v <= vhi and abs(a) <= amax):
        return False
    m = start_margin(a, vlo, vhi, jmax, hmax)
    vs = v_stop(v, a, jmax, hmax)
    return vlo + m <= vs <= vhi - m


@njit(cache=True, inline="always", _nrt=False)
def brake(a: float, jmax: float, h: float) -> float:
    """The braking jerk ``-sign(a) min(J, |a| / h)``: drives ``a`` to 0 as fast as the limit allows, never past it."""
    if a > 0.0:
        return -min(jmax, a / h)
    if a < 0.0:
        return min(jmax, -a / h)
    return 0.0


@njit(cache=True, inline="always", _nrt=False)
def step_ok(v: float, a: float, j: float, vlo: float, vhi: float, amax: float, jmax: float, h: float,
            hmax: float) -> bool:
    """Whether a step of jerk ``j`` from ``(v, a)`` ends in ``S`` with the velocity inside its limits within the step."""
    a1 = a + j * h
    if abs(a1) > amax:
        return False
    v1 = v + a * h + 0.5 * j * h * h
    if v1 < vlo or v1 > vhi:
        return False
    margin = 4.0 * EPS * (abs(vhi) + abs(vlo)) * (abs(a1) / (jmax * h) + 2.0)  # rounding along the braking
    vs = v_stop(v1, a1, jmax, hmax)
    if vs < vlo + margin or vs > vhi - margin:
        return False
    if a * a1 < 0.0:  # a changes sign inside the step: the velocity has an extremum there
        ve = v - 0.5 * a * a / j
        if ve < vlo or ve > vhi:
            return False
    return True


@njit(cache=True, _nrt=False)
def _bisect(v: float, a: float, j_nom: float, js: float, vlo: float, vhi: float, amax: float, jmax: float, h: float,
            hmax: float) -> float:
    """The feasible end of a bisection on the segment from ``j_nom`` (infeasible) to the braking jerk ``js``."""
    lo = 0.0
    hi = 1.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if step_ok(v, a, (1.0 - mid) * j_nom + mid * js, vlo, vhi, amax, jmax, h, hmax):
            hi = mid
        else:
            lo = mid
    return js if hi == 1.0 else (1.0 - hi) * j_nom + hi * js


@njit(cache=True, _nrt=False)
def safe_jerk(v: float, a: float, j_nom: float, vlo: float, vhi: float, amax: float, jmax: float, h: float,
              hmax: float) -> float:
    """The jerk closest to ``j_nom`` whose step stays in ``S`` (``docs/tracker.md``, section 2).

    With ``u = a + j h`` the acceleration at the step's end, the conditions of :func:`step_ok` are bounds on ``u``:
    ``|u| <= A``, the velocity ``v + (a + u) h / 2`` within its limits, and the braking outcome
    ``v + (a + u) h / 2 + sign(u) (u^2 / 2J + J hmax^2 / 8)`` within them (a quadratic in ``u`` on each side of 0).
    ``j_nom`` is clipped into that interval; the result is verified with :func:`step_ok`, and where it fails (the
    velocity extremum inside the step, rounding at the boundary) a bisection toward the braking jerk
    ``-sign(a) min(J, |a|/h)``, which keeps ``S`` invariant, decides.
    """
    if not math.isfinite(j_nom):
        return brake(a, jmax, h)
    j_nom = min(max(j_nom, -jmax), jmax)
    if step_ok(v, a, j_nom, vlo, vhi, amax, jmax, h, hmax):
        return j_nom
    return _clip_or_bisect(v, a, j_nom, vlo, vhi, amax, jmax, h, hmax)


@njit(cache=True, _nrt=False)
def _clip_or_bisect(v: float, a: float, j_nom: float, vlo: float, vhi: float, amax: float, jmax: float, h: float,
                    hmax: float) -> float:
    """:func:`safe_jerk` where the (clipped) nominal jerk fails: the analytic clip, else the bisection."""
    js = brake(a, jmax, h)
    c = 0.125 * jmax * hmax * hmax + 4.0 * EPS * (abs(vhi) + abs(vlo)) * (amax / (jmax * h) + 3.0)
    u_hi = min(amax, a + jmax * h, 2.0 * (vhi - v) / h - a)
    u_lo = max(-amax, a - jmax * h, 2.0 * (vlo - v) / h - a)
    d_hi = 0.25 * h * h - 2.0 * (v + 0.5 * a * h + c - vhi) / jmax  # u >= 0: u^2/2J + u h/2 + (v + a h/2 + c - vhi) <= 0
    u_hi = min(u_hi, max(jmax * (-0.5 * h + math.sqrt(d_hi)), 0.0) if d_hi >= 0.0 else 0.0)
    d_lo = 0.25 * h * h - 2.0 * (vlo + c - v - 0.5 * a * h) / jmax  # u <= 0, mirrored
    u_lo = max(u_lo, -max(jmax * (-0.5 * h + math.sqrt(d_lo)), 0.0) if d_lo >= 0.0 else 0.0)
    if u_lo <= u_hi:
        u = min(max(a + j_nom * h, u_lo), u_hi)
        j = min(max((u - a) / h, -jmax), jmax)
        if step_ok(v, a, j, vlo, vhi, amax, jmax, h, hmax):
            return j
    return _bisect(v, a, j_nom, js, vlo, vhi, amax, jmax, h, hmax)


@njit(cache=True, inline="always", _nrt=False)
def _nominal_ok(v: float, a: float, j: float, vlo: float, vhi: float, amax: float, jmax: float, h: float, hmax: float,
                mmax: float) -> bool:
    """:func:`step_ok` with its rounding margin at the largest it takes for ``|a1| <= A``, ``mmax`` (``C_MM``): True
    only where :func:`step_ok` is True (the margin and the bounds it shifts are monotone in ``|a1|``)."""
    a1 = a + j * h
    if abs(a1) > amax:
        return False
    v1 = v + a * h + 0.5 * j * h * h
    if v1 < vlo or v1 > vhi:
        return False
    vs = v_stop(v1, a1, jmax, hmax)
    if vs < vlo + mmax or vs > vhi - mmax:
        return False
    if a * a1 < 0.0:
        ve = v - 0.5 * a * a / j
        if ve < vlo or ve > vhi:
            return False
    return True
