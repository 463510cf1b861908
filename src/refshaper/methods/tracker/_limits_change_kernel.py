"""Kernel of the tracker's recovery into new limits (``Tracker.set_limits``): the jerk that lands on the new bound.

After a change of limits the state may lie outside the new invariant set ``S`` (``docs/tracker.md``, section 2),
say at 8 m/s when the new ``v_max`` is 3. While an axis recovers (its row ``REC`` is 1) its jerk is not the law's:
it is the landing profile of :func:`landing_jerk`, the discrete form of the time-optimal jerk-limited deceleration
that ends on the bound with zero acceleration (the acceleration ramps to ``-A`` at ``J``, holds, ramps back to 0),
so the velocity moves monotonically toward the bound and never passes it (``docs/tracker.md``, section 2, "Limits
changed in flight"). The landing aims :data:`LAND_RTOL` of the velocity span inside the bound, and the row is
cleared at the first step that starts in the *admitted* set (:func:`._safety_filter_kernel.admitted`: ``S`` less the
filter's rounding margin, the test of a given initial state), so the safety filter takes over from a state that
meets the theorem's premise, with the guarantee of section 2 from there on. Pure functions of scalars and the
state's row ``REC``.
"""

from __future__ import annotations

import math

from numba import njit

from ._norm_filter_kernel import in_group
from ._safety_filter_kernel import admitted, brake, v_stop
from ._tracker_layout import AMAX, C_DT, HMAX, HNORM, JMAX, REC, VHI, VLO, WRAP, A, V

#: Ramps tried per step: ``k0 .. k0 + WINDOW - 1`` steps from the smallest a ramp at the jerk limit allows.
WINDOW = 6
#: The ramp's rounding tolerance (relative): the last step of a ramp ends at ``a1 = +-ulp``, a ramp at ``J`` computes
#: ``J (1 +- ulp)``.
ENTRY_RTOL = 1e-12
#: The landing aims this far inside the bound, relative to the velocity span ``|v_hi| + |v_lo|``: its end, exact to
#: the landing's rounding (a few ulps of the velocity), is then inside ``S`` and admitted, not on its edge (session 5's
#: stress found an entry 1.1e-11 of ``|v_lo|`` outside ``S`` when the landing aimed at the bound itself and ``S`` was
#: entered "within 1e-12 of the span": the theorem's premise not met, its braking ending there).
LAND_RTOL = 1e-12


@njit(cache=True, _nrt=False)
def _ramp_into(d: float, a: float, amax: float, jmax: float, h: float) -> float:
    """The jerk of one step after which a ramp of ``k`` whole steps at a constant jerk ``<= J`` ends at the bound
    with zero acceleration, ``d`` above it (NaN when no ``k`` of the window allows one).

    After the step ``(d1, a1)``, a ramp of ``k`` steps at ``-a1 / (k h)`` ends at ``d1 + a1 k h / 2``: zero when
    ``2 d1 = -k a1 h``. With ``d1 = d + a h + j h^2 / 2`` and ``a1 = a + j h`` that is linear in ``j``:
    ``j = -(2 d + (2 + k) a h) / ((1 + k) h^2)``; it must be within ``[-J, J]``, leave ``-A <= a1 <= 0`` and
    ``-a1 <= J k h`` (the ramp's jerk within the limit). The smallest such ``k`` lands soonest."""
    k0 = max(1, int(math.ceil(abs(a) / (jmax * h))) - 1)
    tol = 1.0 + ENTRY_RTOL  # rounding: the last step of a ramp ends at a1 = +-ulp, a ramp at J computes J (1 +- ulp)
    for k in range(k0, k0 + WINDOW):
        j = -(2.0 * d + (2.0 + k) * a * h) / ((1.0 + k) * h * h)
        a1 = a + j * h
        if abs(j) <= jmax * tol and -amax * tol <= a1 <= ENTRY_RTOL * amax and -a1 <= jmax * k * h * tol:
            return min(max(j, -jmax), jmax)
    return math.nan


@njit(cache=True, _nrt=False)
def landing_jerk(v: float, a: float, vt: float, amax: float, jmax: float, h: float) -> float:
    """One step of the landing on the bound ``vt`` from above (``v > vt``, or rising toward it too fast).

    Greedy (the acceleration toward ``-A`` at the jerk limit, held there, or back to ``-A`` from beyond it) while a
    landing ramp remains possible after the step; else the step into the landing ramp (:func:`_ramp_into`), which
    each later step continues (the ramp of ``k`` steps is the step into the ramp of ``k - 1``). A state already
    moving toward the bound faster than the jerk limit can stop at it (``v - a^2 / (2 J) < vt``) brakes: the
    velocity then passes the bound by the least any jerk-limited motion can."""
    d = v - vt
    if a < 0.0 and d - 0.5 * a * a / jmax < 0.0:
        return brake(a, jmax, h)
    g = max(-jmax, (-amax - a) / h) if a > -amax else min(jmax, (-amax - a) / h)
    d1 = d + a * h + 0.5 * g * h * h
    a1 = a + g * h
    if d1 > 0.0 and not math.isnan(_ramp_into(d1, a1, amax, jmax, h)):
        return g
    j = _ramp_into(d, a, amax, jmax, h)
    if not math.isnan(j):
        return j
    k = max(1.0, math.ceil(abs(a) / (jmax * h)))  # no ramp now nor after the greedy step: too close, or still far?
    if a < 0.0 and -(2.0 * d + (2.0 + k) * a * h) / ((1.0 + k) * h * h) > 0.0:
        return brake(a, jmax, h)  # too close: a ramp at the jerk limit would end below the bound
    return g


@njit(cache=True, _nrt=False)
def recovery_jerk(st, j: int, v: float, a: float, vlo: float, vhi: float, amax: float, jmax: float, h: float,
                  hmax: float) -> float:
    """The jerk of axis ``j`` while it recovers (``REC``), NaN once its state is admitted (in ``S`` less the filter's
    rounding margin; ``REC`` cleared: the safety filter decides from this step on)."""
    if admitted(v, a, vlo, vhi, amax, jmax, hmax):
        st[REC, j] = 0.0
        return math.nan
    tol = LAND_RTOL * (abs(vhi) + abs(vlo))
    hi, lo = vhi - tol, vlo + tol  # the landing's targets, inside the bounds
    if v > hi or (a > 0.0 and v_stop(v, a, jmax, hmax) > hi):
        return landing_jerk(v, a, hi, amax, jmax, h)
    if v < lo or (a < 0.0 and v_stop(v, a, jmax, hmax) < lo):
        return -landing_jerk(-v, -a, -lo, amax, jmax, h)
    # |a| > A, or braking ends inside the targets but within the admission's margin (a tiny step): brake, at the
    # jerk limit, a to 0 (v moves on monotonically, braking's bound b does not grow: docs/tracker.md s.2)
    return brake(a, jmax, h)


@njit(cache=True, _nrt=False)
def enter_limits(st, p, lims, step: float) -> None:
    """Write new limits into a running tracker (``set_limits``, :func:`.limits_change.apply_limits`; the stress test
    calls it too): ``lims`` (4, n_axes) the rows ``v_lo, v_hi, a_max, j_max``, ``step`` the new largest step, the
    cache invalidated, and ``REC = 1`` on every axis outside the new limits' admitted set (:func:`admitted`: ``S``
    less the rounding margin) but those of the horizontal group (the caller has checked it is in the new ``S_2``)."""
    hn, wm = p[HNORM], int(p[WRAP])
    p[HMAX] = step
    for j in range(st.shape[1]):
        st[VLO, j], st[VHI, j], st[AMAX, j], st[JMAX, j] = lims[0, j], lims[1, j], lims[2, j], lims[3, j]
        st[C_DT, j] = math.nan  # the cache (steps per interval, the bandwidth's bound, the margins) is refilled
        ok = in_group(j, hn, wm) or admitted(st[V, j], st[A, j], lims[0, j], lims[1, j], lims[2, j], lims[3, j], step)
        st[REC, j] = 0.0 if ok else 1.0
