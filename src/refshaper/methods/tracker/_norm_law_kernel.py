"""Kernel of the nested law in vector form, for the horizontal axes under a Euclidean norm (``horizontal_norm="euclid"``).

One integration step of the horizontal group (every axis but the vertical one and the angle axes), after
:func:`._law_kernel.integrate` has stepped the other axes: the per-axis law of ``docs/tracker.md`` section 3 with
each saturation and sigmoid made radial, so that the law commutes with rotations of the horizontal plane and a
straight leg at any heading is flown as one along an axis::

    v_cmd = sat_V(sat_V(v^) - c1(|e1|) e1/|e1|),   a_cmd = sat_A(sat_A(a^) - c2(|e2|) e2/|e2|),
    j_n   = sat_J(sat_J(j^) - J sigma(k3 |e3|) e3/|e3|),      sat_X(x) = x min(1, X / |x|),

``e1 = p - r``, ``e2 = v - v_cmd``, ``e3 = a - a_cmd``, the caps of ``c1``, ``c2`` and the braking authorities
``b1``, ``b2`` with the norms of ``a^``, ``j^``, the gains of the group's slowest axis (the predictor's bandwidth
may differ per axis). Near the target ``sigma`` is linear, so the linearisation (the triple pole) is the per-axis
one. The safety filter of the norm (:mod:`._norm_filter_kernel`) then decides the jerk and the state advances
exactly. The rules are :mod:`.norm_law`; ``docs/tracker.md``, section 2.1.
"""

from __future__ import annotations

import math

from numba import njit

from ..._kernels.elementary import tanh_exp
from ..._kernels.step_observer import observe_jerk_step, observe_norm_step
from ._norm_filter_kernel import braking_scale, in_group, norm_of, safe_mix
from ._tracker_layout import (ACMD, AMAX, B1, B2, HNORM, JERK, JMAX, KW, M1, NFILT, VCMD, VHI, WRAP, XA, JF,
                              XR, XV, A, P, V)

#: As :data:`._law_kernel.AUTH_FLOOR` (the same rule, ``docs/tracker.md``
#: section 3; repeated here because a kernel file imports no other's module constants it does not inline).
AUTH_FLOOR = 0.1


@njit(cache=True, inline="always", _nrt=False)
def _unit(x: float, n: float) -> float:
    return x / n if n > 0.0 else 0.0


@njit(cache=True, inline="always", _nrt=False)
def _sat(n: float, cap: float) -> float:
    """The factor ``min(1, cap / n)`` of a radial saturation (1 at 0)."""
    return min(1.0, cap / n) if n > cap else 1.0


@njit(cache=True, _nrt=False)
def norm_substep(st, p, tau: float, h: float, hmax: float, obs=None) -> None:
    """One step ``h`` of the horizontal group at ``tau`` (time into the interval, < 0), its three stages and the
    exact advance (module docstring). ``obs``: the observer of :mod:`refshaper._kernels.step_observer`, or omitted."""
    hn = p[HNORM]
    wm = int(p[WRAP])
    na = st.shape[1]
    g0 = -1
    wg = math.inf
    for j in range(na):
        if in_group(j, hn, wm):
            if g0 < 0:
                g0 = j
            wg = min(wg, st[KW, j])
    if g0 < 0:
        return
    vmax, amax, jmax, m1 = st[VHI, g0], st[AMAX, g0], st[JMAX, g0], st[M1, g0]
    k1 = 2.0 * (wg / 3.0) / m1
    k2 = 2.0 * wg / amax
    k3 = 6.0 * wg / jmax
    # v_cmd: VCMD holds v^ and ACMD e1 until the norms are known
    se = sv = sa = 0.0
    for j in range(na):
        if in_group(j, hn, wm):
            x0, x1, x2, x3 = st[XR, j], st[XV, j], st[XA, j], st[JF, j]
            e = st[P, j] - (x0 + tau * (x1 + tau * (0.5 * x2 + tau * x3 / 6.0)))
            vh = x1 + tau * (x2 + 0.5 * tau * x3)
            ah = x2 + tau * x3
            st[VCMD, j], st[ACMD, j] = vh, e
            se += e * e
            sv += vh * vh
            sa += ah * ah
    ne, nvh, nah = math.sqrt(se), math.sqrt(sv), math.sqrt(sa)
    b1 = p[B1] * max(amax - min(nah, amax), AUTH_FLOOR * amax)
    u = 0.5 * b1 * b1 / jmax
    c1 = min(m1 * tanh_exp(0.5 * k1 * ne), math.sqrt(u * u + 2.0 * b1 * ne) - u)
    fv = _sat(nvh, vmax)
    sc = 0.0
    for j in range(na):
        if in_group(j, hn, wm):
            c = st[VCMD, j] * fv - c1 * _unit(st[ACMD, j], ne)
            st[VCMD, j] = c
            sc += c * c
    fc = _sat(math.sqrt(sc), vmax)
    # a_cmd: ACMD holds e2 until its norm is known
    se = sa = sj = 0.0
    for j in range(na):
        if in_group(j, hn, wm):
            st[VCMD, j] *= fc
            e = st[V, j] - st[VCMD, j]
            ah = st[XA, j] + tau * st[JF, j]
            st[ACMD, j] = e
            se += e * e
            sa += ah * ah
            sj += st[JF, j] * st[JF, j]
    ne, nah, njh = math.sqrt(se), math.sqrt(sa), math.sqrt(sj)
    taken = min(njh, jmax)
    b2 = p[B2] * max(jmax - taken, AUTH_FLOOR * jmax)
    c2 = min(amax * tanh_exp(0.5 * k2 * ne), math.sqrt(2.0 * b2 * ne))
    fa = _sat(nah, amax)
    sc = 0.0
    for j in range(na):
        if in_group(j, hn, wm):
            c = (st[XA, j] + tau * st[JF, j]) * fa - c2 * _unit(st[ACMD, j], ne)
            st[ACMD, j] = c
            sc += c * c
    fc = _sat(math.sqrt(sc), amax)
    # the nominal jerk into JERK, then the filter
    se = 0.0
    for j in range(na):
        if in_group(j, hn, wm):
            st[ACMD, j] *= fc
            e = st[A, j] - st[ACMD, j]
            se += e * e
    ne = math.sqrt(se)
    fj = _sat(njh, jmax)
    t3 = jmax * tanh_exp(0.5 * k3 * ne)
    sc = 0.0
    finite = True
    for j in range(na):
        if in_group(j, hn, wm):
            c = st[JF, j] * fj - t3 * _unit(st[A, j] - st[ACMD, j], ne)
            st[JERK, j] = c
            sc += c * c
            finite = finite and math.isfinite(c)
    fc = _sat(math.sqrt(sc), jmax)
    for j in range(na):
        if in_group(j, hn, wm):
            st[JERK, j] = st[JERK, j] * fc if finite else 0.0
    if finite:
        mu, sb = safe_mix(st, hn, wm, vmax, amax, jmax, h, hmax)
    else:  # not finite: brake
        mu, sb = 1.0, braking_scale(st, hn, wm, jmax, h)
    for j in range(na):
        if in_group(j, hn, wm):
            if mu != 0.0:
                st[JERK, j] = (1.0 - mu) * st[JERK, j] - mu * sb * st[A, j]
                st[NFILT, j] += 1.0
    observe_norm_step(obs, st, V, A, JERK, hn, wm, h)
    for j in range(na):
        if in_group(j, hn, wm):
            pos, vel, acc, jerk = st[P, j], st[V, j], st[A, j], st[JERK, j]
            st[P, j] = pos + h * (vel + h * (0.5 * acc + h * jerk / 6.0))
            st[V, j] = vel + h * (acc + 0.5 * h * jerk)
            st[A, j] = acc + h * jerk
            observe_jerk_step(obs, j, vel, acc, jerk, st[V, j], st[A, j], h, hmax)


__all__ = ["norm_substep", "norm_of"]
