"""Kernel of the declared lag: the bank's fixed-lag smoother, the estimate of ``t_k - lag`` that the law follows.

Per axis and sample (the derivation and the design-time half are :mod:`.lag`, ``docs/tracker.md`` section 4):
:func:`lag_restore` puts the causal estimate back into ``XR .. XJ`` before the predictor runs; :func:`lag_estimate`
after it pushes the mixture's innovation into the ring ``LNU`` (0 where the bank did not correct: a rejected sample,
the start-up), saves the causal estimate into ``CXR .. CXJ`` and writes the lagged one into ``XR .. XJ`` and its
standard deviations into ``XSD .. ASD``. Member ``i``'s lagged estimate::

    x_i(t_k - lag) = F(-lag) x_i,k|k + F(f) D [P-_i w_i / S_i - z_i],
    w_i = sum_{d=1}^{L} (A_i^T)^d e1 nu_{m+d},    z_i = sum_{d=1}^{L} F^{-d} K_i nu_{m+d}    (scaled units, dt = 1)

with ``A_i^T u = (I - e1 K_i^T) F^T u`` and ``D = diag(1, 1/dt, 1/dt^2)``, both sums by Horner's rule from the
newest innovation; the mixture and its variance as in :func:`._bank_kernel.bank_correct`. Without the bank running
(start-up, re-acquisition) the lagged estimate is the start-up filter's predicted back over ``lag``.
"""

from __future__ import annotations

import math

from numba import njit

from ._bank_kernel import WEIGHT_FLOOR, add_member, edge_bias2, filtered_variances3, primed_max, write_mixture, write_primed
from ._tracker_layout import (ASD, BANK, BL, BT, BTL, BX, CXA, CXJ, CXR, CXV, FADE, FML, FMR, FMX, GO, HELD, LAG, LAGF, LAGN, LCNT,
                              EDGE, LDT, LFADE, LNU, LPRED, LPTR, NB, NBC, NBL, NLAG, PG, PK, PL0, REJ, RNOISE, VSD, XA, XJ,
                              XR, XSD, XV)


@njit(cache=True, inline="always", _nrt=False)
def lag_restore(st, j: int, dt: float) -> None:
    """Before the predictor: the causal estimate back into ``XR .. XJ``, and whether the bank was running."""
    x0, x1, x2, x3 = st[CXR, j], st[CXV, j], st[CXA, j], st[CXJ, j]
    st[XR, j], st[XV, j], st[XA, j], st[XJ, j] = x0, x1, x2, x3
    st[LFADE, j] = st[FADE, j]
    st[LPRED, j] = x0 + dt * (x1 + dt * (0.5 * x2 + dt * x3 / 6.0))  # the predictor's own _predict


@njit(cache=True, _nrt=False)
def _back(st, j: int, lag: float) -> None:
    """The start-up filter's estimate predicted back over ``lag``, its std from ``F(-lag) P F(-lag)^T``."""
    x0, x1, x2, x3 = st[XR, j], st[XV, j], st[XA, j], st[XJ, j]
    t = -lag
    st[XR, j] = x0 + t * (x1 + t * (0.5 * x2 + t * x3 / 6.0))
    st[XV, j] = x1 + t * (x2 + 0.5 * t * x3)
    st[XA, j] = x2 + t * x3
    f01, f02, f12 = t, 0.5 * t * t, t
    p00, p01, p02 = st[PK, j], st[PK + 1, j], st[PK + 2, j]
    p11, p12, p22 = st[PK + 5, j], st[PK + 6, j], st[PK + 10, j]
    v0 = p00 + 2.0 * f01 * p01 + 2.0 * f02 * p02 + f01 * f01 * p11 + 2.0 * f01 * f02 * p12 + f02 * f02 * p22
    v1 = p11 + 2.0 * f12 * p12 + f12 * f12 * p22
    st[XSD, j] = math.sqrt(max(v0, 0.0))
    st[VSD, j] = math.sqrt(max(v1, 0.0))
    st[ASD, j] = math.sqrt(max(p22, 0.0))


@njit(cache=True, _nrt=False)
def lag_estimate(st, j: int, p) -> None:
    """After the predictor: the ring (the innovation of this sample against ``LPRED``), the causal estimate saved, the
    lagged estimate of ``t_k - lag`` into ``XR .. XJ`` and its std into ``XSD .. ASD``."""
    nl = int(p[LAGN])
    lag = p[LAG]
    running = p[BANK] > 0.0 and st[FADE, j] > 0.0
    used = running and st[LFADE, j] > 0.0 and st[GO, j] > 0.0 and st[REJ, j] == 0.0
    ptr = int(st[LPTR, j])
    st[LNU + ptr, j] = st[HELD, j] - st[LPRED, j] if used else 0.0
    st[LPTR, j] = float((ptr + 1) % NLAG)
    st[LCNT, j] = min(st[LCNT, j] + 1.0, float(NLAG)) if running else 0.0
    st[CXR, j], st[CXV, j], st[CXA, j], st[CXJ, j] = st[XR, j], st[XV, j], st[XA, j], st[XJ, j]
    if not running or st[LFADE, j] <= 0.0:
        # before the bank runs, and at the hand-over itself: the bank has corrected nothing yet (bank_start only
        # copied the start-up filter's estimate into every member and marked the noise member awake at rho = 0, whose
        # dead-beat variances 6 R / dt^4 would enter the mixture with weight 1/21), so the estimate is the start-up
        # filter's and so is its variance (docs/tracker.md s.4, the declared lag)
        _back(st, j, lag)
        return
    cnt = int(st[LCNT, j])
    dt = p[LDT]
    fr = p[LAGF]
    idt = 1.0 / dt
    idt2 = idt * idt
    lmax = -math.inf
    for i in range(NB):
        lmax = max(lmax, st[BL + i, j])
    rho = st[FMR, j]  # the bank's noise member, if awake: its causal estimate carried back over the lag
    if rho == rho:
        lmax = max(lmax, st[FML, j])
    R = st[RNOISE, j]
    ws = m0 = m1 = m2 = q0 = q1 = q2 = 0.0
    # the hand-over's primed posterior (as _bank_kernel._bank_primed), its sums beside the bank's own
    g = st[PG, j]
    lp = primed_max(st, j, g, rho == rho) if g > 0.0 else math.nan
    primed = lp == lp
    ws_ = n0 = n1 = n2 = u0_ = u1_ = u2_ = 0.0
    t = -lag
    r0 = st[BX, j] + t * (st[BX + 1, j] + 0.5 * t * st[BX + 2, j])  # a shift: the sums of squares stay accurate
    r1 = st[BX + 1, j] + t * st[BX + 2, j]
    r2 = st[BX + 2, j]
    for i in range(NB):
        z = st[BL + i, j] - lmax
        zp = st[BL + i, j] + g * st[PL0 + i, j] - lp if primed else -math.inf
        if z < WEIGHT_FLOOR and not zp >= WEIGHT_FLOOR:
            continue
        c = BT + NBC * i
        cl = BTL + NBL * i
        k0, k1, k2 = p[c + 1], p[c + 2], p[c + 3]
        w0 = w1 = w2 = 0.0
        z0 = z1 = z2 = 0.0
        for a in range(nl):  # d = L - a: from the newest innovation (a = 0) back
            nu = st[LNU + (ptr - a) % NLAG, j] if a < cnt else 0.0
            u0, u1, u2 = w0 + nu, w1, w2  # w <- A^T (w + e1 nu),  A^T u = (I - e1 K^T) F^T u
            f0, f1, f2 = u0, u0 + u1, 0.5 * u0 + u1 + u2
            w0, w1, w2 = f0 - (k0 * f0 + k1 * f1 + k2 * f2), f1, f2
            g0, g1, g2 = z0 + k0 * nu, z1 + k1 * nu, z2 + k2 * nu  # z <- F^{-1} (K nu + z)
            z0, z1, z2 = g0 - g1 + 0.5 * g2, g1 - g2, g2
        is_ = p[c + 4]
        pa, pb, pc_, pd, pe, pf = p[cl], p[cl + 1], p[cl + 2], p[cl + 3], p[cl + 4], p[cl + 5]
        s0 = (pa * w0 + pb * w1 + pc_ * w2) * is_ - z0
        s1 = (pb * w0 + pd * w1 + pe * w2) * is_ - z1
        s2 = (pc_ * w0 + pe * w1 + pf * w2) * is_ - z2
        s0, s1 = s0 + fr * (s1 + 0.5 * fr * s2), s1 + fr * s2  # F(f) s
        b = BX + 3 * i
        x0, x1, x2 = st[b, j], st[b + 1, j], st[b + 2, j]
        d0 = x0 + t * (x1 + 0.5 * t * x2) + s0 - r0
        d1 = x1 + t * x2 + s1 * idt - r1
        d2 = x2 + s2 * idt2 - r2
        v0, v1, v2 = R * p[cl + 6], R * p[cl + 7], R * p[cl + 8]
        if z >= WEIGHT_FLOOR:
            ws, m0, m1, m2, q0, q1, q2 = add_member(ws, m0, m1, m2, q0, q1, q2, math.exp(z), d0, d1, d2, v0, v1, v2)
        if zp >= WEIGHT_FLOOR:
            if i == 0 and rho != rho:  # the bank's edge, as below
                v0, v1, v2 = (v0 + edge_bias2(st, j, p, R, 0, p[EDGE + 0]),
                              v1 + edge_bias2(st, j, p, R, 1, p[EDGE + 1]),
                              v2 + edge_bias2(st, j, p, R, 2, p[EDGE + 2]))
            ws_, n0, n1, n2, u0_, u1_, u2_ = add_member(ws_, n0, n1, n2, u0_, u1_, u2_, math.exp(zp), d0, d1, d2,
                                                        v0, v1, v2)
    z = st[BL, j] - lmax
    if rho != rho and z >= WEIGHT_FLOOR:  # the bank's edge: the causal fastest member's lag (a stated approximation)
        w = math.exp(z)
        q0 += w * edge_bias2(st, j, p, R, 0, p[EDGE + 0])
        q1 += w * edge_bias2(st, j, p, R, 1, p[EDGE + 1])
        q2 += w * edge_bias2(st, j, p, R, 2, p[EDGE + 2])
    z = st[FML, j] - lmax
    zp = st[FML, j] - lp if primed else -math.inf
    if rho == rho and (z >= WEIGHT_FLOOR or zp >= WEIGHT_FLOOR):
        x0, x1, x2 = st[FMX, j], st[FMX + 1, j], st[FMX + 2, j]
        d0 = x0 + t * (x1 + 0.5 * t * x2) - r0
        d1 = x1 + t * x2 - r1
        d2 = x2 - r2
        px, pv, pa = filtered_variances3(rho)
        if z >= WEIGHT_FLOOR:
            ws, m0, m1, m2, q0, q1, q2 = add_member(ws, m0, m1, m2, q0, q1, q2, math.exp(z), d0, d1, d2,
                                                    R * px, R * pv * idt2, R * pa * idt2 * idt2)
        if zp >= WEIGHT_FLOOR:
            ws_, n0, n1, n2, u0_, u1_, u2_ = add_member(ws_, n0, n1, n2, u0_, u1_, u2_, math.exp(zp), d0, d1, d2,
                                                        R * px, R * pv * idt2, R * pa * idt2 * idt2)
    write_mixture(st, j, r0, r1, r2, ws, m0, m1, m2, q0, q1, q2)
    if primed:
        write_primed(st, j, r0, r1, r2, ws_, n0, n1, n2, u0_, u1_, u2_)
