"""Kernel of the horizontal norm's safety filter: the vector braking, the vector set ``S_2``, the safe jerk.

With ``horizontal_norm="euclid"`` the horizontal axes (every axis but the vertical one and the angle axes) form
one vector ``v, a, j`` in ``R^m`` whose Euclidean norms are kept within ``V, A, J``. The set kept invariant is::

    b(v, a) = v + a/|a| (|a|^2 / (2 J) + min(|a| h_max / 2, J h_max^2 / 8)),
    S_2 = { |a| <= A,  |v| <= V,  |b(v, a)| <= V },

the braking jerk ``j_b = -min(J, |a| / h) a / |a|`` moves ``a`` along its own direction to 0 and ``v`` along the
segment from ``v`` to ``b(v, a)``; inside a step ``v(t)`` is the quadratic Bezier curve with control points ``v``,
``v + a h / 2`` and ``v(h)``. The argument is ``docs/tracker.md``, section 2.1; the Python side is
:mod:`.norm_filter`. The group's columns are the state's; the candidate jerk of the filter is
``(1 - mu) j_n + mu j_b`` (``j_n`` in the row ``JERK`` while the step is decided), so nothing is allocated.
"""

from __future__ import annotations

import math

from numba import njit

from ._safety_filter_kernel import EPS
from ._tracker_layout import JERK, A, V

#: The rounding margin of ``|b|`` is ``NORM_MARGIN eps V (|a| / (J h) + 2)``: twice the per-axis one (``4 eps
#: (|v_hi| + |v_lo|)``), for the components rounded apart and the norm's square root (``docs/tracker.md``, 2.1).
NORM_MARGIN = 16.0


@njit(cache=True, inline="always", _nrt=False)
def in_group(j: int, hnorm: float, wrap_mask: int) -> bool:
    """Whether axis ``j`` is horizontal: ``hnorm = 1 + the vertical axis`` (0: no norm group), not an angle axis."""
    return hnorm > 0.0 and j != int(hnorm) - 1 and ((wrap_mask >> j) & 1) == 0


@njit(cache=True, inline="always", _nrt=False)
def stop_term(na: float, jmax: float, hmax: float) -> float:
    """How far braking moves the velocity along ``a / |a|``: ``|a|^2 / (2 J) + min(|a| h_max / 2, J h_max^2 / 8)``
    (the scalar ``b`` of ``docs/tracker.md`` section 2 less ``v``)."""
    return 0.5 * na * na / jmax + min(0.5 * na * hmax, 0.125 * jmax * hmax * hmax)


@njit(cache=True, _nrt=False)
def norm_of(st, row: int, hnorm: float, wrap_mask: int) -> float:
    """The Euclidean norm of row ``row`` over the horizontal axes."""
    s = 0.0
    for j in range(st.shape[1]):
        if in_group(j, hnorm, wrap_mask):
            s += st[row, j] * st[row, j]
    return math.sqrt(s)


@njit(cache=True, _nrt=False)
def braking_scale(st, hnorm: float, wrap_mask: int, jmax: float, h: float) -> float:
    """``s`` of the braking jerk ``j_b = -s a`` (``s = min(J, |a| / h) / |a|``, 0 at rest)."""
    na = norm_of(st, A, hnorm, wrap_mask)
    return min(jmax, na / h) / na if na > 0.0 else 0.0


@njit(cache=True, _nrt=False)
def step_ok(st, hnorm: float, wrap_mask: int, mu: float, sb: float, vmax: float, amax: float, jmax: float,
            h: float, hmax: float) -> bool:
    """Whether the step of the jerk ``(1 - mu) j_n - mu sb a`` ends in ``S_2`` with the velocity in the ``V``-disc
    within the step: ``|a(h)| <= A``; the Bezier control points ``v + a h / 2`` and ``v(h)`` in the disc (``v``
    is, ``S_2``); ``|b(v(h), a(h))| <= V`` less the rounding margin."""
    sa = sv = sm = 0.0
    for j in range(st.shape[1]):
        if in_group(j, hnorm, wrap_mask):
            vel, acc = st[V, j], st[A, j]
            jc = (1.0 - mu) * st[JERK, j] - mu * sb * acc
            a1 = acc + jc * h
            v1 = vel + acc * h + 0.5 * jc * h * h
            pm = vel + 0.5 * acc * h
            sa += a1 * a1
            sv += v1 * v1
            sm += pm * pm
    na1 = math.sqrt(sa)
    if na1 > amax or math.sqrt(sv) > vmax or math.sqrt(sm) > vmax:
        return False
    d = stop_term(na1, jmax, hmax) / na1 if na1 > 0.0 else 0.0
    sb2 = 0.0
    for j in range(st.shape[1]):
        if in_group(j, hnorm, wrap_mask):
            vel, acc = st[V, j], st[A, j]
            jc = (1.0 - mu) * st[JERK, j] - mu * sb * acc
            a1 = acc + jc * h
            b = vel + acc * h + 0.5 * jc * h * h + d * a1
            sb2 += b * b
    margin = NORM_MARGIN * EPS * vmax * (na1 / (jmax * h) + 2.0)
    return math.sqrt(sb2) <= vmax - margin


@njit(cache=True, _nrt=False)
def safe_mix(st, hnorm: float, wrap_mask: int, vmax: float, amax: float, jmax: float, h: float,
             hmax: float) -> tuple[float, float]:
    """``(mu, sb)``: the jerk is ``(1 - mu) j_n - mu sb a`` with ``j_n`` the nominal jerk (row ``JERK``, within
    the ``J``-disc) and ``-sb a`` the braking jerk; ``mu = 0`` when the nominal step passes :func:`step_ok`, else the
    feasible end of a bisection on ``[0, 1]`` (``mu = 1``, braking, which keeps ``S_2`` invariant, when nothing
    nearer passes)."""
    sb = braking_scale(st, hnorm, wrap_mask, jmax, h)
    if step_ok(st, hnorm, wrap_mask, 0.0, sb, vmax, amax, jmax, h, hmax):
        return 0.0, sb
    lo = 0.0
    hi = 1.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if step_ok(st, hnorm, wrap_mask, mid, sb, vmax, amax, jmax, h, hmax):
            hi = mid
        else:
            lo = mid
    return hi, sb


@njit(cache=True, _nrt=False)
def v_stop_norm(v0: float, v1: float, a0: float, a1: float, jmax: float, hmax: float) -> float:
    """``|b(v, a)|`` of a two-axis state (``v = (v0, v1)``, ``a = (a0, a1)``): where braking takes the speed."""
    na = math.sqrt(a0 * a0 + a1 * a1)
    d = stop_term(na, jmax, hmax) / na if na > 0.0 else 0.0
    return math.sqrt((v0 + d * a0) ** 2 + (v1 + d * a1) ** 2)


@njit(cache=True, _nrt=False)
def admitted_norm(v, a, vmax: float, amax: float, jmax: float, hmax: float) -> bool:
    """Whether the horizontal state ``(v, a)`` (1-D arrays) is admitted as an initial state: ``|v| <= V``, ``|a| <=
    A`` and ``|b(v, a)| <= V - m``, ``m = NORM_MARGIN eps V (|a| / (J h) + 2)`` the rounding margin the filter keeps
    its own states by (:func:`step_ok`), 0 at rest (``docs/tracker.md``, 2.1)."""
    sv = sa = 0.0
    for i in range(v.shape[0]):
        sv += v[i] * v[i]
        sa += a[i] * a[i]
    na = math.sqrt(sa)
    if not (math.sqrt(sv) <= vmax and na <= amax):
        return False
    if na == 0.0:
        return True
    d = stop_term(na, jmax, hmax) / na
    sb = 0.0
    for i in range(v.shape[0]):
        b = v[i] + d * a[i]
        sb += b * b
    return math.sqrt(sb) <= vmax - NORM_MARGIN * EPS * vmax * (na / (jmax * hmax) + 2.0)
