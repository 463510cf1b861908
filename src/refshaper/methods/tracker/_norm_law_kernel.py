"""Kernel of the law in vector form, for the horizontal axes under a Euclidean norm (``horizontal_norm="euclid"``).

One integration step of the horizontal group (every axis but the vertical one and the angle axes), after
:func:`._law_kernel.integrate` has stepped the other axes: the per-axis law of ``docs/tracker.md`` section 3 with
each saturation and sigmoid made radial, so that the law commutes with rotations of the horizontal plane and a
straight leg at any heading is flown as one along an axis::

    v_cmd = sat_V(sat_V(v^) - c1(|e1|) e1/|e1|),   a_cmd = sat_A(sat_A(a^) - c2(|e2|) e2/|e2|),
    j_n   = sat_J(sat_J(j^) - J sigma(k3 |e3|) e3/|e3|),      sat_X(x) = x min(1, X / |x|),

``e1 = p - r``, ``e2 = v - v_cmd``, ``e3 = a - a_cmd``, the caps of ``c1``, ``c2`` and the braking authorities
``b1``, ``b2`` with the norms of ``a^``, ``j^``, the gains of the group's slowest axis (the predictor's bandwidth
may differ per axis). Near the target ``sigma`` is linear, so the linearisation (the triple pole) is the per-axis
one. With ``law="time_optimal"``, where the group's verdict (:func:`norm_verdict`, from the per-axis rule
:func:`._velocity_law_kernel.acts`) is on, the nominal jerk is instead the time-optimal law's in vector form
(:func:`time_optimal_jerk`: each component Han's ``fhan`` at its share of ``J``, toward the per-axis stage's velocity
target). The safety filter of the norm (:mod:`._norm_filter_kernel`) then decides the jerk and the state advances
exactly, whichever law asked. The rules are :mod:`.norm_law`; ``docs/tracker.md``, section 2.1.
"""

from __future__ import annotations

import math

from numba import njit

from ..._kernels.elementary import tanh_exp
from ..._kernels.step_observer import observe_jerk_step, observe_norm_step
from ._norm_filter_kernel import braking_scale, in_group, norm_of, safe_mix
from ._velocity_law_kernel import fhan
from ._tracker_layout import (ACMD, AMAX, B1, B2, HNORM, JERK, JMAX, KW, LAW, M1, NFILT, TOACT, VCMD, VHI, WRAP, XA,
                              JF, XR, XV, A, P, V)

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


@njit(cache=True, inline="always", _nrt=False)
def _alone_time(z: float, a: float, jmax: float) -> float:
    """The least time to bring ``(z, a)`` of ``z'' = u`` to rest at 0 with ``|u| <= J`` (bang-bang, one switch):
    ``(g a + 2 sqrt(g z J + a^2 / 2)) / J``, ``g`` the side of the switching curve ``z + a |a| / (2 J)``."""
    s = z + a * abs(a) / (2.0 * jmax)
    g = 1.0 if s > 0.0 else (-1.0 if s < 0.0 else (1.0 if a > 0.0 else -1.0))
    return (g * a + 2.0 * math.sqrt(max(g * z * jmax + 0.5 * a * a, 0.0))) / jmax


@njit(cache=True, inline="always", _nrt=False)
def _least_jerk(z: float, a: float, t: float) -> float:
    """The least jerk bound that brings ``(z, a)`` to rest at 0 in the time ``t`` (:func:`_alone_time` solved for
    ``J``): ``(|c| + sqrt(c^2 + a^2 t^2)) / t^2``, ``c = t a + 2 z``."""
    c = t * a + 2.0 * z
    return (abs(c) + math.sqrt(c * c + a * a * t * t)) / (t * t)


@njit(cache=True, _nrt=False)
def norm_verdict(st, hn: float, wm: int) -> None:
    """``law="time_optimal"``: one verdict for the group, written into each horizontal axis' ``TOACT``: on where any
    horizontal axis' own verdict (:func:`._velocity_law_kernel.acts`, just taken) is on. The limits are the norm's, so
    where the estimate's noise asks more jerk than ``J`` on one component, it asks more of the norm; each axis' verdict
    is then held (as :func:`._velocity_law_kernel.acts` holds its own) until it is taken off again."""
    on = 0.0
    for j in range(st.shape[1]):
        if in_group(j, hn, wm) and st[TOACT, j] > 0.0:
            on = 1.0
    for j in range(st.shape[1]):
        if in_group(j, hn, wm):
            st[TOACT, j] = on


@njit(cache=True, _nrt=False)
def nested_jerk(st, p, tau: float, hn: float, wm: int, g0: int) -> bool:
    """The vector nested law's nominal jerk into ``JERK`` (module docstring; the group's first axis ``g0``); returns
    whether every component is finite (else ``JERK`` is 0)."""
    na = st.shape[1]
    wg = math.inf
    for j in range(na):
        if in_group(j, hn, wm):
            wg = min(wg, st[KW, j])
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
    return finite



@njit(cache=True, _nrt=False)
def time_optimal_jerk(st, hn: float, wm: int, vmax: float, amax: float, jmax: float, h: float) -> bool:
    """The time-optimal law's nominal jerk vector into ``JERK`` (``docs/tracker.md`` section 2.1): ``(v, a)`` to
    ``(v_t, 0)`` with ``|j| <= J`` and ``|a| <= A``, ``v_t = sat_V(sat_V(VCMD) - JERK)`` (the per-axis stage
    leaves the estimate's velocity ``v^`` in ``VCMD`` and the position correction ``w_r e1`` in ``JERK``: the
    heading is the estimate's, not its components' clipped at ``+-V``). On ``z = e - h a / 2``, ``e = v - v_t``, each component runs Han's
    ``fhan`` (Han 2009, eq. (16); :func:`._velocity_law_kernel.fhan`) at its share ``J_i`` of the bound, the shares
    those that bring every component to rest at one time ``t``, the least with ``sum J_i(t)^2 <= J^2``::

        J_i(t) = (|c_i| + sqrt(c_i^2 + a_i^2 t^2)) / t^2,   c_i = t a_i + 2 z_i     (:func:`_least_jerk`),

    ``t`` by bisection between the components' times alone at ``J`` and at ``J / sqrt(m)`` (:func:`_alone_time`);
    then ``a + h u`` projected onto the ``A``-disc (``u = (sat_A(a + h u) - a) / h``, within the ``J``-disc since
    the projection is non-expansive and ``|a| <= A``) and ``u`` within the ``J``-disc (rounding). On one axis, and
    wherever ``z`` and ``a`` are collinear along ``n``, ``J_i = |n_i| J`` and it is
    :func:`._velocity_law_kernel.velocity_jerk` along their line (``fhan`` is homogeneous).
    Returns whether every component is finite (else ``JERK`` is 0)."""
    na = st.shape[1]
    sc = 0.0
    for j in range(na):
        if in_group(j, hn, wm):
            sc += st[VCMD, j] * st[VCMD, j]
    fv = _sat(math.sqrt(sc), vmax)
    sc = 0.0
    for j in range(na):  # v_t = sat_V(sat_V(v^) - w_r e1): VCMD holds v^, JERK the position correction
        if in_group(j, hn, wm):
            st[VCMD, j] = st[VCMD, j] * fv - st[JERK, j]
            sc += st[VCMD, j] * st[VCMD, j]
    fv = _sat(math.sqrt(sc), vmax)
    m = 0
    sz = 0.0
    for j in range(na):  # z into JERK
        if in_group(j, hn, wm):
            st[VCMD, j] *= fv
            st[ACMD, j] = 0.0
            z = (st[V, j] - st[VCMD, j]) - 0.5 * h * st[A, j]
            st[JERK, j] = z
            sz += z * z
            m += 1
    if not math.isfinite(sz):
        for j in range(na):
            if in_group(j, hn, wm):
                st[JERK, j] = 0.0
        return False
    t_lo = t_hi = 0.0  # the common time's bracket: each component alone at J, and at J / sqrt(m)
    for j in range(na):
        if in_group(j, hn, wm):
            t_lo = max(t_lo, _alone_time(st[JERK, j], st[A, j], jmax))
            t_hi = max(t_hi, _alone_time(st[JERK, j], st[A, j], jmax / math.sqrt(m)))
    if t_hi > 0.0 and math.isfinite(t_hi):
        for _ in range(50):  # the common time: sum J_i(t)^2 = J^2, t_hi kept on the side within the disc
            t = 0.5 * (t_lo + t_hi)
            sj = 0.0
            for j in range(na):
                if in_group(j, hn, wm):
                    ji = _least_jerk(st[JERK, j], st[A, j], t)
                    sj += ji * ji
            if sj <= jmax * jmax:
                t_hi = t
            else:
                t_lo = t
    for j in range(na):  # each component's fhan at its share of the jerk
        if in_group(j, hn, wm):
            ji = min(_least_jerk(st[JERK, j], st[A, j], t_hi), jmax) if t_hi > 0.0 else 0.0
            st[JERK, j] = fhan(st[JERK, j], st[A, j], ji, h) if ji * h * h > 0.0 else 0.0
    sa = 0.0
    for j in range(na):  # u into JERK
        if in_group(j, hn, wm):
            a1 = st[A, j] + h * st[JERK, j]
            sa += a1 * a1
    fa = _sat(math.sqrt(sa), amax)
    sj = 0.0
    for j in range(na):  # the acceleration bound
        if in_group(j, hn, wm):
            if fa < 1.0:
                st[JERK, j] = ((st[A, j] + h * st[JERK, j]) * fa - st[A, j]) / h
            sj += st[JERK, j] * st[JERK, j]
    fj = _sat(math.sqrt(sj), jmax)
    finite = math.isfinite(sj)
    for j in range(na):
        if in_group(j, hn, wm):
            st[JERK, j] = st[JERK, j] * fj if finite else 0.0
    return finite


@njit(cache=True, _nrt=False)
def norm_substep(st, p, tau: float, h: float, hmax: float, obs=None) -> None:
    """One step ``h`` of the horizontal group at ``tau`` (time into the interval, < 0): the nominal jerk vector (the
    vector nested law, :func:`nested_jerk`, or where the time-optimal law acts, ``p[LAW] > 0`` and the group's
    ``TOACT``, :func:`time_optimal_jerk`), the norm's safety filter and the exact advance (module docstring).
    ``obs``: the observer of :mod:`refshaper._kernels.step_observer`, or omitted."""
    hn = p[HNORM]
    wm = int(p[WRAP])
    na = st.shape[1]
    g0 = -1
    for j in range(na):
        if in_group(j, hn, wm):
            g0 = j
            break
    if g0 < 0:
        return
    vmax, amax, jmax = st[VHI, g0], st[AMAX, g0], st[JMAX, g0]
    if p[LAW] > 0.0 and st[TOACT, g0] > 0.0:
        finite = time_optimal_jerk(st, hn, wm, vmax, amax, jmax, h)
    else:
        finite = nested_jerk(st, p, tau, hn, wm, g0)
    if finite:
        mu, sb = safe_mix(st, hn, wm, vmax, amax, jmax, h, hmax)
    else:  # not finite (JERK 0): brake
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


__all__ = ["norm_substep", "norm_verdict", "nested_jerk", "time_optimal_jerk", "norm_of"]
