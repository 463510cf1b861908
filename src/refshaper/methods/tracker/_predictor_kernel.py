"""Kernel of the tracker's predictor: the target's position, velocity, acceleration and jerk, and the noise.

Per axis and per sample (:func:`estimate`): a 4-state observer of the target on the chain of integrators,
fading-memory gains (a quadruple closed-loop eigenvalue ``rho = exp(-omega_e dt)``) after a Kalman start-up
(``ORDER = 3``: a 3-state observer of position, velocity and acceleration, a triple eigenvalue, the jerk estimate 0);
the bandwidth ``omega_e`` follows the noise, given or estimated online from third differences of the samples
(:func:`_noise`); with ``BANK`` (the default design) the fading gains are replaced, after the same start-up, by the
bank of steady Kalman filters of :mod:`._bank_kernel`; an innovation gate rejects outliers and re-acquires after two rejections in a row (a real step,
:func:`_correct`). The rules that set it are :mod:`.predictor`; the derivation is ``docs/tracker.md``, section 4.
State rows and parameters: :mod:`._tracker_layout`.
"""

from __future__ import annotations

import math

from numba import njit

from ._adaptive_kernel import adaptive_correct, adaptive_start
from ._bank_kernel import bank_correct, bank_start, fading_gains3, innovation_ratio3, kalman_std
from ._uncertainty_kernel import bank_prime
from ._tracker_layout import (AMAX, BAND, BANK, BETA, BUF, BUFI, CCLIP, FADE, GATE, I1, I2, JMAX, KACC, ND3, NKF, NOISE, NREJ,
                              NRESET, NSEEN, NWARM, ORDER, PK, RNOISE, S2, SIGFLOOR, SNU, V0, VHI, VLO, WE, XA, XJ, XR,
                              XV, Y1, Y2, Y3, C_DTT, Q, REJ, SMIX, WMIX, BWMAX, D3, FMTOP, RF, S2F, DR2, DV2, DA2, ADAPT)


@njit(cache=True, inline="always", _nrt=False)
def _root8(x: float) -> float:
    return math.sqrt(math.sqrt(math.sqrt(x)))


@njit(cache=True, inline="always", _nrt=False)
def fading_gains(rho: float):
    """Scaled gains ``L_i dt^i`` that give ``(I - L H) F`` the quadruple eigenvalue ``rho`` (derived with sympy)."""
    s = 1.0 - rho
    r2 = rho * rho
    return (1.0 - r2 * r2, s * s * ((11.0 * rho + 14.0) * rho + 11.0) / 6.0, 2.0 * s * s * s * (1.0 + rho),
            s * s * s * s)


@njit(cache=True, inline="always", _nrt=False)
def innovation_ratio(rho: float) -> float:
    """Steady innovation variance over ``sigma^2`` of the fading-memory observer under white noise."""
    r1 = 1.0 + rho
    r2 = r1 * r1
    return 2.0 * (((rho + 7.0) * rho + 21.0) * rho + 35.0) / (r1 * r2 * r2 * r2)


@njit(cache=True, inline="always", _nrt=False)
def noise_bandwidth(R: float, dt: float, q: float, order: int) -> float:
    """``omega_e``: the steady Kalman bandwidth of the chain, ``(q / (R dt))^(1 / (2 order))`` (``inf`` without noise
    or interval). With the bank and the band rule (``p[BAND]``) running, :func:`_noise` defers it (``WE`` NaN): the
    band's bound replaces it after the correction, and :func:`_omega_e` or :func:`._band_kernel.band` compute it only
    where it is read (the same value, bit for bit: only the pow of every sample is saved)."""
    if R > 0.0 and dt > 0.0:
        return _root8(q / (R * dt)) if order == 4 else (q / (R * dt)) ** (1.0 / 6.0)
    return math.inf


@njit(cache=True, inline="always", _nrt=False)
def _omega_e(st, j: int, dt: float, p) -> float:
    """``WE``, computed now if :func:`_noise` deferred it (:func:`noise_bandwidth`)."""
    we = st[WE, j]
    if we != we:
        we = noise_bandwidth(st[RNOISE, j], dt, p[Q], 3 if p[ORDER] == 3.0 else 4)
        st[WE, j] = we
    return we


@njit(cache=True, inline="always", _nrt=False)
def feasible_jerk(p) -> bool:
    """The fading predictor of order 3 (not the bank): the jerk of a feasible target is outside its model, so the part
    of the samples' third differences and of the innovation that a jerk within ``J`` can make is neither noise nor an
    outlier (``docs/tracker.md``, section 4)."""
    return p[ORDER] == 3.0 and p[BANK] == 0.0


@njit(cache=True, inline="always", _nrt=False)
def clean_feasible(st, j: int, dt: float, gate: float) -> bool:
    """The bank's gate: where the noise member is the most likely member (the record is clean at its scale), a sample
    that a target within the jerk limit makes is no outlier.

    Through the last four samples, a target whose jerk stays within ``J`` has a third difference within ``J dt^3``
    (the third difference is the jerk averaged against a B-spline of mass ``dt^3``), and white noise of variance
    ``R_f`` (the noise member's, ``RF``) adds ``sqrt(20 R_f)``: the sample is feasible if
    ``|d3| <= J dt^3 + gate sqrt(20 R_f)``. Elsewhere the innovation test alone judges; ``D3`` NaN (unequal
    intervals, fewer than four samples): no verdict."""
    jd = st[JMAX, j] * dt * dt * dt
    return st[FMTOP, j] > 0.0 and abs(st[D3, j]) <= jd + gate * math.sqrt(20.0 * st[RF, j])


@njit(cache=True, inline="always", _nrt=False)
def feasible_innovation(jmax: float, dt: float, we: float) -> float:
    """The largest innovation the order-3 fading observer (triple eigenvalue ``rho = exp(-omega_e dt)``) shows in
    steady state on a target whose jerk stays within ``J``: ``nu = (1 - rho z^-1)^-3 d3``, ``|d3| <= J dt^3`` (the
    third difference of the target), and the impulse response of ``(1 - rho z^-1)^-3``, ``C(k + 2, 2) rho^k >= 0``,
    sums to ``(1 - rho)^-3``: ``|nu| <= J dt^3 / (1 - rho)^3``."""
    s = 1.0 - math.exp(-we * dt)
    return jmax * dt * dt * dt / (s * s * s) if s > 0.0 else math.inf  # omega_e = 0 (R overflowed): no bound


@njit(cache=True, inline="always", _nrt=False)
def _predict(st, j: int, dt: float) -> None:
    x0, x1, x2, x3 = st[XR, j], st[XV, j], st[XA, j], st[XJ, j]
    st[XR, j] = x0 + dt * (x1 + dt * (0.5 * x2 + dt * x3 / 6.0))
    st[XV, j] = x1 + dt * (x2 + 0.5 * dt * x3)
    st[XA, j] = x2 + dt * x3


@njit(cache=True, _nrt=False)
def _kf_prior(st, j: int, pos_var: float, order: int) -> None:
    """Kalman covariance from the limits: position ``pos_var``, velocity ~ V, acceleration ~ A, jerk ~ J (order 3:
    jerk 0, the jerk row and column stay 0, so the correction leaves ``XJ`` at 0)."""
    vm = max(st[VHI, j], -st[VLO, j])
    d0, d1, d2 = pos_var, vm * vm, st[AMAX, j] * st[AMAX, j]
    d3 = st[JMAX, j] * st[JMAX, j] if order == 4 else 0.0
    for i in range(16):
        st[PK + i, j] = 0.0
    st[PK, j], st[PK + 5, j], st[PK + 10, j], st[PK + 15, j] = d0, d1, d2, d3


@njit(cache=True, _nrt=False)
def _kf_predict(st, j: int, dt: float, q: float) -> None:
    """``P <- F P F^T + Q`` for the chain over ``dt``; white snap of intensity ``q``:
    ``Q_ij = q dt^(7-i-j) / ((3-i)! (3-j)! (7-i-j))``."""
    f01, f02, f03, f12, f13, f23 = dt, 0.5 * dt * dt, dt * dt * dt / 6.0, dt, 0.5 * dt * dt, dt
    # M = F P (F upper triangular with unit diagonal)
    for c in range(4):
        p0, p1, p2, p3 = st[PK + c, j], st[PK + 4 + c, j], st[PK + 8 + c, j], st[PK + 12 + c, j]
        st[PK + c, j] = p0 + f01 * p1 + f02 * p2 + f03 * p3
        st[PK + 4 + c, j] = p1 + f12 * p2 + f13 * p3
        st[PK + 8 + c, j] = p2 + f23 * p3
    # P = M F^T + Q
    fact = (6.0, 2.0, 1.0, 1.0)
    for r in range(4):
        m0, m1, m2, m3 = st[PK + 4 * r, j], st[PK + 4 * r + 1, j], st[PK + 4 * r + 2, j], st[PK + 4 * r + 3, j]
        st[PK + 4 * r, j] = m0 + f01 * m1 + f02 * m2 + f03 * m3
        st[PK + 4 * r + 1, j] = m1 + f12 * m2 + f13 * m3
        st[PK + 4 * r + 2, j] = m2 + f23 * m3
    for r in range(4):
        for c in range(4):
            st[PK + 4 * r + c, j] += q * dt ** (7 - r - c) / (fact[r] * fact[c] * (7 - r - c))
    for r in range(4):  # keep it symmetric
        for c in range(r + 1, 4):
            m = 0.5 * (st[PK + 4 * r + c, j] + st[PK + 4 * c + r, j])
            st[PK + 4 * r + c, j] = m
            st[PK + 4 * c + r, j] = m


@njit(cache=True, _nrt=False)
def _kf_predict3(st, j: int, dt: float, q: float) -> None:
    """Order 3: ``P <- F P F^T + Q`` on the upper-left 3 x 3 block of ``PK`` (row 3 and column 3 stay 0); white jerk
    of intensity ``q``: ``Q_ij = q dt^(5-i-j) / ((2-i)! (2-j)! (5-i-j))``."""
    f01, f02, f12 = dt, 0.5 * dt * dt, dt
    for c in range(3):  # M = F P
        p0, p1, p2 = st[PK + c, j], st[PK + 4 + c, j], st[PK + 8 + c, j]
        st[PK + c, j] = p0 + f01 * p1 + f02 * p2
        st[PK + 4 + c, j] = p1 + f12 * p2
    fact = (2.0, 1.0, 1.0)
    for r in range(3):  # P = M F^T + Q
        m0, m1, m2 = st[PK + 4 * r, j], st[PK + 4 * r + 1, j], st[PK + 4 * r + 2, j]
        st[PK + 4 * r, j] = m0 + f01 * m1 + f02 * m2
        st[PK + 4 * r + 1, j] = m1 + f12 * m2
    for r in range(3):
        for c in range(3):
            st[PK + 4 * r + c, j] += q * dt ** (5 - r - c) / (fact[r] * fact[c] * (5 - r - c))
    for r in range(3):  # keep it symmetric
        for c in range(r + 1, 3):
            m = 0.5 * (st[PK + 4 * r + c, j] + st[PK + 4 * c + r, j])
            st[PK + 4 * r + c, j] = m
            st[PK + 4 * c + r, j] = m


@njit(cache=True, inline="always", _nrt=False)
def startup_increments(st, j: int, R: float) -> None:
    """The bank's start-up (``BAND``): the mean squares of the Kalman start-up filter's coming corrections under its own
    model, into the band rule's rows ``DR2, DV2, DA2`` (called on the predicted covariance, before the correction).

    The correction is ``K nu`` with ``K = P- H^T / S``, ``nu ~ N(0, S)``, ``S = P-_00 + R``: its mean squares are
    ``K_i^2 S = (P-_i0)^2 / S``. The law's order-3 jerk feedforward gives its noise the room the feedback's leaves
    (:func:`._law_kernel.jerk_feedforward`); while the start-up runs, no measured increments exist (the band rule
    starts at the hand-over and replaces these at its second sample), and these are the ones the estimate the law
    follows makes (``docs/tracker.md``, section 4)."""
    s = st[PK, j] + R
    st[DR2, j] = st[PK, j] * st[PK, j] / s
    st[DV2, j] = st[PK + 4, j] * st[PK + 4, j] / s
    st[DA2, j] = st[PK + 8, j] * st[PK + 8, j] / s


@njit(cache=True, _nrt=False)
def _kf_correct(st, j: int, nu: float, R: float) -> float:
    """Kalman correction with innovation ``nu`` on the predicted covariance; returns the position gain."""
    s = st[PK, j] + R
    k0, k1, k2, k3 = st[PK, j] / s, st[PK + 4, j] / s, st[PK + 8, j] / s, st[PK + 12, j] / s
    kk = (k0, k1, k2, k3)
    for r in range(4):
        for c in range(4):
            st[PK + 4 * r + c, j] -= kk[r] * kk[c] * s
    st[XR, j] += k0 * nu
    st[XV, j] += k1 * nu
    st[XA, j] += k2 * nu
    st[XJ, j] += k3 * nu
    return k0


@njit(cache=True, _nrt=False)
def _replay(st, j: int, n: int, R: float, q: float, order: int, band: bool) -> None:
    """Start-up: restart the Kalman filter from the first buffered sample and run it over the buffer with ``R``."""
    st[XR, j], st[XV, j], st[XA, j], st[XJ, j] = st[BUF, j], st[V0, j], 0.0, 0.0
    _kf_prior(st, j, R, order)
    for i in range(1, n + 1):
        d = st[BUFI + i, j]
        _predict(st, j, d)
        if order == 4:
            _kf_predict(st, j, d, q)
        else:
            _kf_predict3(st, j, d, q)
        if i == n and band:
            startup_increments(st, j, R)
        _kf_correct(st, j, st[BUF + i, j] - st[XR, j], R)


@njit(cache=True, inline="always", _nrt=False)
def _noise(st, j: int, y: float, dt: float, p) -> bool:
    """The first half of :func:`estimate`: the noise estimate, ``R`` (into ``RNOISE``), ``omega_e`` (``WE``) and the
    start-up; whether the sample goes on to :func:`_correct`."""
    n = int(st[NSEEN, j])
    auto = p[NOISE] < 0.0
    q = p[Q]
    order = 3 if p[ORDER] == 3.0 else 4
    # noise: third differences of equally spaced samples, robust EWMA (clipped at CCLIP^2 times the estimate)
    even = n >= 3 and abs(dt - st[I1, j]) <= 1e-6 * dt and abs(dt - st[I2, j]) <= 1e-6 * dt
    if p[BANK] > 0.0:  # the bank's gate reads it (clean_feasible)
        st[D3, j] = y - 3.0 * st[Y1, j] + 3.0 * st[Y2, j] - st[Y3, j] if even else math.nan
    if auto:
        if even:
            d3 = y - 3.0 * st[Y1, j] + 3.0 * st[Y2, j] - st[Y3, j]
            if feasible_jerk(p):  # the part of a third difference a jerk within J makes is the target's, not noise
                d3 = abs(d3) - st[JMAX, j] * dt * dt * dt
                if d3 < 0.0:  # (a NaN stays NaN, as in the C core)
                    d3 = 0.0
            z = d3 * d3 / 20.0
            m = st[ND3, j] + 1.0
            s2 = st[S2, j]
            if m > 4.0:
                z = min(z, p[CCLIP] * p[CCLIP] * s2)
            dtt = st[C_DTT, j]  # max(dt / TEWMA, 1 / m): 1 / m < dt / TEWMA for sure once m dt / TEWMA > 1 + 1e-9
            gain = dtt if m * dtt > 1.0 + 1e-9 else max(dtt, 1.0 / m)
            st[S2, j] = s2 + gain * (z - s2)
            if p[BANK] > 0.0:  # the noise member's: the part beyond what a jerk within J makes (feasible_jerk)
                d3 = abs(d3) - st[JMAX, j] * dt * dt * dt
                if d3 < 0.0:
                    d3 = 0.0
                z = d3 * d3 / 20.0
                s2 = st[S2F, j]
                if m > 4.0:
                    z = min(z, p[CCLIP] * p[CCLIP] * s2)
                st[S2F, j] = s2 + gain * (z - s2)
            st[ND3, j] = m
        sig = math.sqrt(st[S2, j] / p[BETA]) if st[ND3, j] > 0.0 else 0.0
        if p[BANK] > 0.0:
            sf = math.sqrt(st[S2F, j] / p[BETA]) if st[ND3, j] > 0.0 else 0.0
            sf = max(sf, p[SIGFLOOR] * (1.0 + abs(y)))
            st[RF, j] = sf * sf
    else:
        sig = p[NOISE]
    sig = max(sig, p[SIGFLOOR] * (1.0 + abs(y)))
    R = sig * sig
    if not auto and p[BANK] > 0.0:
        st[RF, j] = R
    st[Y3, j], st[Y2, j], st[Y1, j] = st[Y2, j], st[Y1, j], y
    st[I2, j], st[I1, j] = st[I1, j], dt
    # omega_e, unless the bank runs with the band rule: its bound replaces it (NaN: deferred, noise_bandwidth)
    st[WE, j] = math.nan if p[BAND] > 0.0 and st[FADE, j] > 0.0 else noise_bandwidth(R, dt, q, order)
    st[RNOISE, j] = R
    st[NSEEN, j] = n + 1.0
    if n == 0:  # the first sample: the level, the velocity prior of the initial state
        st[XR, j], st[XV, j], st[XA, j], st[XJ, j] = y, st[V0, j], 0.0, 0.0
        _kf_prior(st, j, R, order)
        kalman_std(st, j, p)
        st[BUF, j] = y
        return False
    nw = int(p[NWARM])
    if auto and n < nw:  # start-up: replay the buffered samples with the current noise estimate
        st[BUF + n, j] = y
        st[BUFI + n, j] = dt
        if st[ND3, j] < 3.0:  # too few third differences to tell noise from motion: follow the level only
            st[XR, j] = y
            return False
        _replay(st, j, n, R, q, order, p[BAND] > 0.0)
        kalman_std(st, j, p)
        return False
    return True


@njit(cache=True, inline="always", _nrt=False)
def _members(st, j: int, y: float, dt: float, p, R: float, reject: bool, rho: float, lwf: float) -> None:
    """The bank's members (:func:`._bank_kernel.bank_correct`), or the one adapted filter that replaces them
    (``ADAPT``, :func:`._adaptive_kernel.adaptive_correct`)."""
    if p[ADAPT] > 0.0:
        adaptive_correct(st, j, y, dt, p, R, reject, rho, lwf)
    else:
        bank_correct(st, j, y, dt, p, R, reject, rho, lwf)


@njit(cache=True, inline="always", _nrt=False)
def _correct(st, j: int, y: float, dt: float, p) -> None:
    """The second half of :func:`estimate` (after :func:`_noise` returned True): predict, gate, correct."""
    auto = p[NOISE] < 0.0
    q = p[Q]
    order = 3 if p[ORDER] == 3.0 else 4
    R = st[RNOISE, j]
    nw = int(p[NWARM])
    _predict(st, j, dt)
    fade = st[FADE, j] > 0.0
    bank = p[BANK] > 0.0
    # the fading gains' eigenvalue (the bank in fade reads none: its omega_e may be deferred, noise_bandwidth); the
    # bank's noise member is awake where omega_e exceeds the fastest member's bandwidth, q / (R dt) > w_max^6
    rho = math.nan if fade and bank else math.exp(-_omega_e(st, j, dt, p) * dt)
    rho_n = lw_n = math.nan
    if fade and bank and order == 3:  # (the adapted predictor of order 4 has no noise member: its q is a snap's)
        w2 = p[BWMAX] * p[BWMAX]
        rf = st[RF, j]
        if rf * dt * (w2 * w2 * w2) < q:
            we = noise_bandwidth(rf, dt, q, 3)
            rho_n = math.exp(-we * dt)
            lw_n = math.log(min(we, 1.0 / dt))
    if fade:
        ratio = st[SMIX, j] if bank else (innovation_ratio(rho) if order == 4 else innovation_ratio3(rho))
        scale2 = max(ratio * R, st[SNU, j])
    else:
        if order == 4:
            _kf_predict(st, j, dt, q)
        else:
            _kf_predict3(st, j, dt, q)
        scale2 = st[PK, j] + R
    nu = y - st[XR, j]
    gate = p[GATE]
    if gate > 0.0:
        if fade:  # robust EWMA of nu^2: the model mismatch on top of the noise
            c = p[CCLIP]
            st[SNU, j] += st[C_DTT, j] * (min(nu * nu, c * c * scale2) - st[SNU, j])
        mj = feasible_innovation(st[JMAX, j], dt, _omega_e(st, j, dt, p)) if feasible_jerk(p) else 0.0
        if ((nu * nu > gate * gate * scale2) if mj == 0.0 else (abs(nu) > gate * math.sqrt(scale2) + mj)) and not (
                bank and fade and clean_feasible(st, j, dt, gate)):
            st[REJ, j] += 1.0
            if st[REJ, j] <= p[KACC]:  # an outlier: keep the prediction
                st[NREJ, j] += 1.0
                if bank and fade:  # every member keeps its prediction
                    _members(st, j, y, dt, p, R, True, rho_n, lw_n)
                elif not fade:
                    kalman_std(st, j, p)  # the predicted covariance's
                    if bank and p[ADAPT] == 0.0:  # the start-up's shadow bank only predicts (bank_prime)
                        bank_prime(st, j, y, dt, p, R, True, False)
                return
            st[NRESET, j] += 1.0  # the second rejection in a row: a real step, re-acquire
            st[REJ, j] = 0.0
            _kf_prior(st, j, nu * nu, order)
            st[FADE, j] = 0.0
            st[NKF, j] = 0.0
            fade = False
            rho = math.exp(-_omega_e(st, j, dt, p) * dt)  # the Kalman start-up's switch reads it
        else:
            st[REJ, j] = 0.0
    if fade and bank:
        _members(st, j, y, dt, p, R, False, rho_n, lw_n)
    elif fade:
        if order == 4:
            g0, g1, g2, g3 = fading_gains(rho)
            st[XR, j] += g0 * nu
            st[XV, j] += g1 * nu / dt
            st[XA, j] += g2 * nu / (dt * dt)
            st[XJ, j] += g3 * nu / (dt * dt * dt)
        else:
            g0, g1, g2 = fading_gains3(rho)
            st[XR, j] += g0 * nu
            st[XV, j] += g1 * nu / dt
            st[XA, j] += g2 * nu / (dt * dt)
    else:
        if p[BAND] > 0.0:
            startup_increments(st, j, R)
        k0 = _kf_correct(st, j, nu, R)
        kalman_std(st, j, p)
        st[NKF, j] += 1.0
        if bank and p[ADAPT] == 0.0:  # the start-up's shadow bank scores the sample (the published sd's, bank_prime)
            bank_prime(st, j, y, dt, p, R, False, not auto or st[ND3, j] >= nw)
        g0 = 1.0 - rho ** 4 if order == 4 else 1.0 - rho ** 3
        if k0 <= g0 and st[NKF, j] >= order and (not auto or st[ND3, j] >= nw):
            st[FADE, j] = 1.0  # the Kalman gain has fallen to the fading one: switch
            st[SNU, j] = (innovation_ratio(rho) if order == 4 else innovation_ratio3(rho)) * R
            if bank:  # the bank (or the adapted filter) takes over from the start-up filter's estimate
                if p[ADAPT] > 0.0:
                    adaptive_start(st, j, p)
                else:
                    bank_start(st, j, p)
                st[WMIX, j] = st[WE, j]  # computed (not deferred): FADE was 0 at _noise or re-acquired
                st[SNU, j] = st[SMIX, j] * R


@njit(cache=True, _nrt=False)
def estimate(st, j: int, y: float, dt: float, p) -> None:
    """One sample ``y`` (finite) at ``dt`` after the previous one: noise estimate, predict, gate, correct."""
    if _noise(st, j, y, dt, p):
        _correct(st, j, y, dt, p)
