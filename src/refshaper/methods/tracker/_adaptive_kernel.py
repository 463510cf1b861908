"""Kernel of the adapted predictor: ONE steady Kalman filter whose bandwidth follows its innovations' likelihood.

Per axis, after the start-up (:func:`adaptive_start` at the hand-over, then :func:`adaptive_correct` each sample, in
place of the bank's :func:`._bank_kernel.bank_start` / :func:`._bank_kernel.bank_correct`): the filter at the grid
index ``u`` (``theta = log(omega_max dt) - u h``, :mod:`.adaptive`) predicts its state and its sensitivity
``psi = d x^- / d theta`` over the interval, corrects both with the gains of the grid point nearest ``u`` (scaled
by ``dt^-k``, as the bank's members; 1/8 octave apart, so within 1/16 octave of ``theta``), and moves ``theta`` by the Fisher-scoring step of its innovation's log-likelihood
``score / I_bar``, ``I_bar <- lambda I_bar + I(theta)`` (``lambda = 1 / (1 + dt / T)``, ``T`` the likelihoods'
memory, :data:`.bank.FORGET_TIME`), ``|score| <= 9 I`` per sample, ``u`` within the grid: the limits only bound the
adaptation (``docs/tracker.md`` s.4, "The adapted predictor"). The bank's noise member (order 3) is mixed with it by
likelihood where it is awake, as in the bank.

State: the bank's rows, which this predictor does not otherwise use: ``BX + 0 .. 3`` the filter's position ..
jerk (order 3: jerk 0), ``BX + 4 .. 7`` its ``psi``, ``BX + 8`` the grid index ``u``, ``BX + 9`` ``I_bar``, ``BL``
its log-likelihood (only while the noise member is awake). Parameters: ``ATAB + NAC n + c``, columns
:data:`.adaptive.COLUMNS`.
"""

from __future__ import annotations

import math

from numba import njit

from ._bank_kernel import add_member, add_noise_member, noise_member, write_mixture
from ._tracker_layout import (AIP, ASD, ATAB, BL, BX, FMR, FMTOP, GATE, IFORGET, NA, NAC, ORDER, SMIX, VSD, WE, WMIX, XA, XJ,
                              XR, XSD, XV)

ADAPT_H = math.log(2.0) / 8.0  # :data:`.adaptive.ADAPT_STEP` (checked in the tests)
STEP_CLIP = 9.0                # :data:`.adaptive.STEP_CLIP`


@njit(cache=True, _nrt=False)
def adaptive_start(st, j: int, p) -> None:
    """The filter starts from the start-up filter's estimate ``XR .. XJ`` at the start-up's bandwidth ``omega_e``
    (``WE``, computed at the hand-over) within the grid, ``psi = 0``, ``I_bar`` the information of a uniform prior over
    the grid's span (``p[AIP]``, :func:`.adaptive.prior_information`)."""
    st[BX, j], st[BX + 1, j], st[BX + 2, j], st[BX + 3, j] = st[XR, j], st[XV, j], st[XA, j], st[XJ, j]
    for k in range(4):
        st[BX + 4 + k, j] = 0.0
    w_max = p[ATAB + 16]
    we = st[WE, j]
    u = math.log(w_max / we) / ADAPT_H if we > 0.0 and we < math.inf else 0.0
    st[BX + 8, j] = min(max(u, 0.0), NA - 1.0)
    st[BL, j] = 0.0
    st[SMIX, j] = p[_row(st[BX + 8, j]) + 12]  # the gate's scale at the hand-over
    st[BX + 9, j] = p[AIP]  # the prior's information: the recursive ML estimate from a uniform prior
    st[FMR, j] = math.nan
    st[FMTOP, j] = 0.0


@njit(cache=True, inline="always", _nrt=False)
def _row(u: float) -> int:
    """The first parameter of the grid point nearest ``u`` (within the grid)."""
    return ATAB + NAC * min(int(u + 0.5), NA - 1)


@njit(cache=True, inline="always", _nrt=False)
def _write_member(st, j: int, p, c0: int, R: float) -> None:
    """The filter alone as the estimate: ``XR .. XJ``, its std (``sqrt(R)`` times those of the grid point whose
    gains made it, its first parameter ``c0``), ``SMIX`` and ``WMIX``."""
    sr = math.sqrt(R)
    st[XR, j], st[XV, j], st[XA, j], st[XJ, j] = st[BX, j], st[BX + 1, j], st[BX + 2, j], st[BX + 3, j]
    st[XSD, j] = sr * p[c0 + 13]
    st[VSD, j] = sr * p[c0 + 14]
    st[ASD, j] = sr * p[c0 + 15]
    st[SMIX, j] = p[c0 + 12]
    st[WMIX, j] = p[c0 + 16]


@njit(cache=True, _nrt=False)
def adaptive_correct(st, j: int, y: float, dt: float, p, R: float, reject: bool, rho: float, lwf: float) -> None:
    """Advance the filter and its sensitivity over ``dt`` and, unless the sample is rejected, correct them and step
    its ``theta``; write the estimate into ``XR .. XJ``, its std into ``XSD .. ASD``, its innovation variance over
    ``R`` into ``SMIX`` and its bandwidth into ``WMIX`` (the arguments of :func:`._bank_kernel.bank_correct`;
    ``rho``: the noise member's eigenvalue or NaN, dormant)."""
    idt = 1.0 / dt
    idt2 = idt * idt
    idt3 = idt2 * idt
    u = st[BX + 8, j]
    c0 = _row(u)
    b = BX
    o4 = p[ORDER] == 4.0  # order 3: the jerk lane stays 0 and is skipped
    x0, x1, x2, x3 = st[b, j], st[b + 1, j], st[b + 2, j], st[b + 3, j]
    s0, s1, s2, s3 = st[b + 4, j], st[b + 5, j], st[b + 6, j], st[b + 7, j]
    if o4:
        x0 = x0 + dt * (x1 + dt * (0.5 * x2 + dt * x3 / 6.0))
        x1 = x1 + dt * (x2 + 0.5 * dt * x3)
        x2 = x2 + dt * x3
        s0 = s0 + dt * (s1 + dt * (0.5 * s2 + dt * s3 / 6.0))
        s1 = s1 + dt * (s2 + 0.5 * dt * s3)
        s2 = s2 + dt * s3
    else:
        x0 = x0 + dt * (x1 + 0.5 * dt * x2)
        x1 = x1 + dt * x2
        s0 = s0 + dt * (s1 + 0.5 * dt * s2)
        s1 = s1 + dt * s2
    nu = 0.0
    if not reject:
        nu = y - x0
        g0, g1, g2 = p[c0 + 0], p[c0 + 1] * idt, p[c0 + 2] * idt2
        d0, d1, d2 = p[c0 + 4], p[c0 + 5] * idt, p[c0 + 6] * idt2
        inv_s = p[c0 + 8]
        e = s0  # H psi^-: the predicted position's sensitivity (nu's is -e)
        if o4:
            g3, d3 = p[c0 + 3] * idt3, p[c0 + 7] * idt3
            x3, s3 = x3 + g3 * nu, s3 - g3 * e + d3 * nu
        x0, x1, x2 = x0 + g0 * nu, x1 + g1 * nu, x2 + g2 * nu
        s0, s1, s2 = s0 - g0 * e + d0 * nu, s1 - g1 * e + d1 * nu, s2 - g2 * e + d2 * nu
        # the score of the innovation's log-likelihood in theta, its Fisher information, the scoring step
        ir = inv_s / R
        info = p[c0 + 11]
        n2 = nu * nu * ir
        score = 0.5 * p[c0 + 10] * (n2 - 1.0)
        gate = p[GATE]
        if gate <= 0.0 or n2 <= gate * gate:  # beyond the gate's bound the sensitivity's sign is not to be trusted
            score += nu * e * ir
        lim = STEP_CLIP * info
        score = min(max(score, -lim), lim)
        ib = st[b + 9, j] / (1.0 + dt * p[IFORGET]) + info
        st[b + 9, j] = ib
        u = min(max(u - score / (ib * ADAPT_H), 0.0), NA - 1.0)
        st[b + 8, j] = u
    st[b, j], st[b + 1, j], st[b + 2, j], st[b + 3, j] = x0, x1, x2, x3
    st[b + 4, j], st[b + 5, j], st[b + 6, j], st[b + 7, j] = s0, s1, s2, s3
    if rho != rho:  # the noise member dormant: the filter is the estimate
        st[FMTOP, j] = 0.0
        st[FMR, j] = rho
        st[BL, j] = 0.0
        _write_member(st, j, p, c0, R)
        return
    # the noise member awake (order 3, a clean record): the two mixed by likelihood, as in the bank
    gam = math.exp(-dt * p[IFORGET])
    hir = 0.5 / R
    if not reject:  # the likelihood at the gains this sample used (grid point u before its step)
        st[BL, j] = gam * st[BL, j] - (hir * nu * nu * p[c0 + 8] + p[c0 + 9])
    lmax = st[BL, j]
    lmax, sf = noise_member(st, j, y, dt, reject, rho, lmax, gam, idt, idt2, hir)
    st[FMR, j] = rho
    r0, r1, r2 = x0, x1, x2
    w = math.exp(st[BL, j] - lmax)
    sx, sv, sa = p[c0 + 13], p[c0 + 14], p[c0 + 15]
    ws, m0, m1, m2, q0, q1, q2 = add_member(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, w, 0.0, 0.0, 0.0, R * sx * sx, R * sv * sv,
                                            R * sa * sa)
    sm = w * p[c0 + 12]
    lw = w * math.log(p[c0 + 16])
    ws, m0, m1, m2, q0, q1, q2, sm, lw = add_noise_member(st, j, R, rho, idt2, lmax, r0, r1, r2, sf, lwf, ws, m0, m1,
                                                          m2, q0, q1, q2, sm, lw)
    iw = write_mixture(st, j, r0, r1, r2, ws, m0, m1, m2, q0, q1, q2)
    st[SMIX, j] = sm * iw
    st[WMIX, j] = math.exp(lw * iw)
