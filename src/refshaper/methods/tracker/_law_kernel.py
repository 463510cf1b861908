"""Kernel of the tracker's nested law: ``v_cmd``, ``a_cmd``, the nominal jerk, integrated over an interval.

Over ``[t_{k-1}, t_k]`` in ``n`` equal steps ``h <= HMAX``, the estimate extrapolated back over the interval it
closes drives the nested law ``v_cmd = v_hat - c1(e1)``, ``a_cmd = a_hat - c2(v - v_cmd)``,
``j = j_hat - J sigma(k3 (a - a_cmd))`` (``sigma(x) = tanh(x/2)``, each correction capped by a braking curve at the
authority the feedforward leaves, ``b1 = B1 max(A - |a_hat|, AUTH_FLOOR A)`` and
``b2 = B2 max(J - |j_hat|, AUTH_FLOOR J)``; ``j_hat`` is the law's jerk feedforward ``JF``, the predictor's jerk
estimate for order 4 and the filtered slope of the acceleration estimate for order 3, :func:`jerk_feedforward`); the
safety filter (:mod:`._safety_filter_kernel`) then decides the jerk of each step. The gains are a triple pole at ``-w``
(``kappa = (w/3, w, 3w)``), except that while the band rule (:mod:`._band_kernel`) sets ``w`` the acceleration loop
is deadbeat on the step, ``kappa3 = HK / h``. The rules that set the law from the limits are :mod:`.law`; the
derivation is ``docs/tracker.md``, section 3.

Speed: the axes are independent, so each step runs its stages for every axis in turn (the processor overlaps the
axes' chains of ``exp``, ``sqrt`` and divisions; the numbers are those of axis by axis, bit for bit). What depends
only on the interval, the limits and ``p`` is cached in the rows ``C_*`` (:func:`_cache`), and the nominal jerk is
accepted with the largest rounding margin (:func:`._safety_filter_kernel._nominal_ok`) before the exact test.
State rows and parameters: :mod:`._tracker_layout`.
"""

from __future__ import annotations

import math

from numba import njit

from ..._kernels.elementary import tanh_exp
from ..._kernels.step_observer import observe_jerk_step
from ._follower_kernel import follow_band, follow_reference, follow_restore
from ._limits_change_kernel import recovery_jerk
from ._norm_filter_kernel import in_group
from ._norm_law_kernel import norm_substep, norm_verdict
from ._safety_filter_kernel import EPS, _nominal_ok, safe_jerk
from ._velocity_law_kernel import acts, velocity_jerk
from ._tracker_layout import (ACMD, AHP, AMAX, B1, B2, BAND, BW, CE, COMEGA, DA2, DR2, DV2, FOLLOW, HK, HMAX, HNORM, JERK,
                              JF, JMAX, JS, K1, K2, K3, KW, LAW, M1, TOACT, NFILT, ORDER, REC, TEWMA, VCMD, VHI, VLO, WE, WRAP, XA,
                              XJ, XR, XV, A, C_DT, C_DTT, C_H, C_MM, C_N, C_W0, P, V)

#: The braking curves of the law assume at least this fraction of the acceleration (jerk) limit is left to undo a
#: correction when the feedforward takes the rest (``docs/tracker.md``, section 3).
AUTH_FLOOR = 0.1


@njit(cache=True, inline="always", _nrt=False)
def _capped(m: float, k: float, e: float, b: float) -> float:
    """``m sigma(k e)`` capped by ``sqrt(2 b |e|)``: a correction that braking at ``b`` can undo within ``e``."""
    c = m * tanh_exp(0.5 * k * e)
    cap = math.sqrt(2.0 * b * abs(e))
    return min(max(c, -cap), cap)


@njit(cache=True, inline="always", _nrt=False)
def _capped_jerk(m: float, k: float, e: float, b: float, u: float) -> float:
    """``m sigma(k e)`` capped by the speed whose braking distance at ``b`` with the jerk phase, ``c^2/(2 b) + c b/(2 J)``,
    is ``|e|``: ``c = sqrt(u^2 + 2 b |e|) - u``, ``u = b^2 / (2 J)``."""
    c = m * tanh_exp(0.5 * k * e)
    cap = math.sqrt(u * u + 2.0 * b * abs(e)) - u
    return min(max(c, -cap), cap)


@njit(cache=True, inline="always", _nrt=False)
def jerk_feedforward(st, j: int, dt: float, p) -> None:
    """The law's jerk feedforward ``JF`` of axis ``j`` for the interval ``dt`` (``docs/tracker.md``, section 3).

    Order 4: the predictor's jerk estimate, ``JF = XJ``. Order 3 (the fading predictor of order 3 and the bank, which
    estimate no jerk): the slope of the acceleration estimate the law follows, over the interval, low-passed at the
    law's own bandwidth ``w`` (``KW``): ``JS <- JS + g ((XA - AHP) / dt - JS)``, ``g = min(1, w dt)``, ``AHP <- XA``.
    Without it the feedback alone must make a demanding target's jerk, and ``J sigma(k3 e)`` reaches ``J`` only as
    ``e`` grows without bound (the limit cycle at 100 % of the jerk limit).

    ``JF = f JS``: with the law's bandwidth from the estimate's noise (``BAND``, the bank), the jerk the law answers
    the estimate's unexplained increments with, ``D = w (3 s_a + w (3 s_v + w s_r))`` (:mod:`._band_kernel`), and
    the RMS of ``JS`` on those increments, ``s_a sqrt(g / (2 - g)) / dt``, share the jerk limit:
    ``f = min(1, max(J - D, 0) / (s_a sqrt(g / (2 - g)) / dt))`` (1 without ``BAND``). While the Kalman start-up
    runs (after a re-acquisition) the increments are its corrections' under its own model
    (:func:`._predictor_kernel.startup_increments`)."""
    if p[ORDER] != 3.0:
        st[JF, j] = st[XJ, j]
        return
    g = min(1.0, st[KW, j] * dt)
    st[JS, j] += g * ((st[XA, j] - st[AHP, j]) / dt - st[JS, j])
    st[AHP, j] = st[XA, j]
    f = 1.0
    if p[BAND] > 0.0:  # the feedforward's noise gets the room the feedback's leaves
        w = st[KW, j]
        sa, sv, sr = math.sqrt(st[DA2, j]), math.sqrt(st[DV2, j]), math.sqrt(st[DR2, j])
        room = st[JMAX, j] - w * (3.0 * sa + w * (3.0 * sv + w * sr))
        sj = sa * math.sqrt(g / (2.0 - g)) / dt
        if sj > 0.0:
            f = min(1.0, max(room, 0.0) / sj)
    st[JF, j] = f * st[JS, j]


@njit(cache=True, _nrt=False)
def _fill_cache(st, dt: float, p) -> None:
    hmax = p[HMAX]
    n = max(1, int(math.ceil(dt / hmax * (1.0 - 1e-12))))  # a whole number of steps up to rounding stays that number
    h = min(dt / n, hmax)  # ... and no step beyond HMAX, not even by that rounding: the braking bound assumes h <= HMAX
    dtt = dt / p[TEWMA]
    for j in range(st.shape[1]):
        vlo, vhi, amax, jmax = st[VLO, j], st[VHI, j], st[AMAX, j], st[JMAX, j]
        st[C_DT, j], st[C_N, j], st[C_H, j], st[C_DTT, j] = dt, n, h, dtt
        st[C_W0, j] = min(p[COMEGA] * jmax / amax, p[HK] / (3.0 * h))
        st[C_MM, j] = 4.0 * EPS * (abs(vhi) + abs(vlo)) * (amax / (jmax * h) + 2.0)
        st[M1, j] = max(vhi, -vlo)
        st[KW, j] = math.nan


@njit(cache=True, inline="always", _nrt=False)
def _cache(st, dt: float, p) -> None:
    """Make the cache rows valid for the interval ``dt`` (the limits rows and ``p`` do not change over a state's
    life)."""
    if st.shape[1] > 0 and st[C_DT, 0] != dt:
        _fill_cache(st, dt, p)


@njit(cache=True, _nrt=False)
def integrate(st, dt: float, p, obs=None) -> None:
    """Advance every axis (the columns of the state ``st``) over the interval ``dt`` closed by the current estimate.

    ``n`` equal steps ``h <= HMAX``; on step ``i`` the estimate is extrapolated back to ``tau = -dt + i h``. Each step
    runs its three stages (``v_cmd``, ``a_cmd``, the jerk and the state's advance) for every axis in turn. ``obs``:
    omitted in production (compiled to nothing), else the observer of :mod:`refshaper._kernels.step_observer`, told
    of every step (the checking path of the stress test and the property tests). With ``p[HNORM] > 0``
    (``horizontal_norm="euclid"``) the horizontal axes skip the per-axis jerk stage and are stepped together by
    :func:`._norm_law_kernel.norm_substep` (the vector law and the norm's safety filter).
    """
    na = st.shape[1]
    if na == 0:
        return
    _cache(st, dt, p)
    hmax = p[HMAX]
    n = int(st[C_N, 0])
    h = st[C_H, 0]
    ce, pb1, pb2 = p[CE], p[B1], p[B2]
    hn, wm = p[HNORM], int(p[WRAP])
    follow = p[FOLLOW] != 0.0
    if follow:  # the bandwidth from the reference's increments (:mod:`._follower_kernel`)
        follow_band(st)
    band = p[BAND] > 0.0
    tol = p[LAW] > 0.0  # law="time_optimal": where the band rule binds, :mod:`._velocity_law_kernel`
    wr = 1.0 / p[TEWMA]  # its position rate: the noise statistics' own time (docs/tracker.md, section 3)
    for j in range(na):  # w = min(COMEGA J / A, HK / (3 h), CE omega_e)
        w = min(st[C_W0, j], ce * st[WE, j])
        if w != st[KW, j]:
            m1 = st[M1, j]
            st[K1, j] = 2.0 * (w / 3.0) / m1  # kappa1 = m1 k1 / 2 = w / 3, kappa2 = w, kappa3 = 3 w: a triple pole at -w
            st[K2, j] = 2.0 * w / st[AMAX, j]
            st[KW, j] = w
        # K3 every interval: it depends on w and on whether the band rule sets w (BW cleared with w unchanged)
        if band and st[BW, j] > 0.0 and w < st[C_W0, j]:  # the band rule sets w: kappa3 h = HK, deadbeat
            st[K3, j] = 2.0 * (p[HK] / h) / st[JMAX, j]
        else:
            st[K3, j] = 6.0 * w / st[JMAX, j]
        jerk_feedforward(st, j, dt, p)  # JF: XJ (order 4) or the filtered slope of XA (order 3)
        if tol:  # where the time-optimal law acts this interval (:func:`._velocity_law_kernel.acts`)
            st[TOACT, j] = 1.0 if acts(st, j, band) else 0.0
    if tol and hn > 0.0:  # the horizontal group's one verdict (:func:`._norm_law_kernel.norm_verdict`)
        norm_verdict(st, hn, wm)
    if follow:  # the law follows the follower's reference (:mod:`._follower_kernel`), the estimate kept aside
        follow_reference(st, dt, p)
    for i in range(n):
        tau = -dt + i * h
        for j in range(na):  # v_cmd = v_hat - c1(e1)
            vlo, vhi = st[VLO, j], st[VHI, j]
            x0, x1, x2, x3 = st[XR, j], st[XV, j], st[XA, j], st[JF, j]
            r = x0 + tau * (x1 + tau * (0.5 * x2 + tau * x3 / 6.0))
            vh = min(max(x1 + tau * (x2 + 0.5 * tau * x3), vlo), vhi)
            amax, jmax = st[AMAX, j], st[JMAX, j]
            b1 = pb1 * max(amax - min(abs(x2 + tau * x3), amax), AUTH_FLOOR * amax)  # what a^ leaves to brake with
            if tol and st[TOACT, j] > 0.0:  # the time-optimal law's target velocity: v^ less the position rate's
                if hn > 0.0 and in_group(j, hn, wm):  # the norm's group: v^ and the correction kept apart (VCMD,
                    st[VCMD, j] = x1 + tau * (x2 + 0.5 * tau * x3)  # JERK, free until the norm's sub-step writes
                    st[JERK, j] = wr * (st[P, j] - r)  # it) and composed there, sat_V(sat_V(v^) - w_r e1)
                    continue
                st[VCMD, j] = min(max(vh - wr * (st[P, j] - r), vlo), vhi)
                continue
            c1 = _capped_jerk(st[M1, j], st[K1, j], st[P, j] - r, b1, 0.5 * b1 * b1 / jmax)
            st[VCMD, j] = min(max(vh - c1, vlo), vhi)
        for j in range(na):  # a_cmd = a_hat - c2(v - v_cmd)
            amax = st[AMAX, j]
            ah = min(max(st[XA, j] + tau * st[JF, j], -amax), amax)
            if tol and st[TOACT, j] > 0.0:  # the time-optimal law: no acceleration command (its target's is 0)
                st[ACMD, j] = 0.0
                continue
            jmax = st[JMAX, j]
            taken = min(abs(st[JF, j]), jmax)  # by the target
            b2 = pb2 * max(jmax - taken, AUTH_FLOOR * jmax)  # what the target's jerk leaves to brake with
            c2 = _capped(amax, st[K2, j], st[V, j] - st[VCMD, j], b2)
            st[ACMD, j] = min(max(ah - c2, -amax), amax)
        for j in range(na):  # j = j_hat - J sigma(k3 (a - a_cmd)), then the safety filter and the exact advance
            if hn > 0.0 and in_group(j, hn, wm):
                continue
            vlo, vhi, amax, jmax = st[VLO, j], st[VHI, j], st[AMAX, j], st[JMAX, j]
            pos, vel, acc = st[P, j], st[V, j], st[A, j]
            jh = min(max(st[JF, j], -jmax), jmax)
            if tol and st[TOACT, j] > 0.0:  # (v, a) to (v_t, a_t) time-optimally (Han's fhan, the acceleration bound)
                jn = velocity_jerk(vel, acc, st[VCMD, j], amax, jmax, h)
            else:
                jn = min(max(jh - jmax * tanh_exp(0.5 * st[K3, j] * (acc - st[ACMD, j])), -jmax), jmax)
            rj = recovery_jerk(st, j, vel, acc, vlo, vhi, amax, jmax, h, hmax) if st[REC, j] > 0.0 else math.nan
            if rj == rj:  # recovering into new limits (set_limits): the landing's jerk, not the law's
                jerk = rj
            elif math.isfinite(jn) and _nominal_ok(vel, acc, jn, vlo, vhi, amax, jmax, h, hmax, st[C_MM, j]):
                jerk = jn  # what safe_jerk returns then (jn is already within +-J)
            else:
                jerk = safe_jerk(vel, acc, jn, vlo, vhi, amax, jmax, h, hmax)
            if jerk != jn:
                st[NFILT, j] += 1.0
            st[P, j] = pos + h * (vel + h * (0.5 * acc + h * jerk / 6.0))
            st[V, j] = vel + h * (acc + 0.5 * h * jerk)
            st[A, j] = acc + h * jerk
            st[JERK, j] = jerk
            if st[REC, j] == 0.0:  # the guarantee holds from the entry into S on (docs/tracker.md, section 2)
                observe_jerk_step(obs, j, vel, acc, jerk, st[V, j], st[A, j], h, hmax)
        if hn > 0.0:
            norm_substep(st, p, tau, h, hmax, obs)
    if follow:
        follow_restore(st)
