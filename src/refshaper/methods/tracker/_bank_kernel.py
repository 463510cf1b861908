"""Kernel of the predictor's bank: steady white-jerk Kalman filters mixed by their innovation likelihood.

Per axis, after the start-up (:func:`bank_start` at the hand-over, then :func:`bank_correct` each sample): member
``i`` predicts its position, velocity, acceleration over the interval, corrects them with its steady gains
``g_i / dt^k``, and updates its log-likelihood with forgetting ``l_i <- gamma l_i - nu_i^2 / (2 S_i R) -
log(S_i) / 2``; the estimate is the mixture ``sum w_i x_i``, ``w_i = exp(l_i - max l) / sum``, its variance
``sum w_i (R P_i + (x_i - x^)^2)``, the fastest member's ``R P_0`` with its lag beyond the bank added
(:func:`edge_bias2`, the bank's edge). The design-time half (the members' gains, variances) is :mod:`.bank`; the
method ``docs/tracker.md``, section 4; rows and slots :mod:`._tracker_layout`.

Member ``i``'s parameters are ``p[BT + NBC i + c]``, columns ``c``: 0 ``log omega_i``, 1-3 the scaled gains
``g0, g1, g2`` (``L_k dt^k`` at the nominal period), 4 ``1 / S_i``, 5 ``log(S_i) / 2``, 6-8 the filtered variances
over ``R`` of position, velocity, acceleration, 9 ``S_i``. Where the members run at the measurement interval
(``p[BRDT] > 0``, the timed face) and the interval ``h`` is not the nominal one, these come instead from the grid
of :mod:`._rate_kernel` at ``x = omega_i h``, interpolated (:func:`._rate_kernel.grid_position`,
:func:`._rate_kernel.member_gains`, :func:`._rate_kernel.member_variances`).

The noise member (rows ``FMX``, ``FML``, ``FMR``, ``FMTOP``): the order-3 fading observer at the noise's bandwidth
``omega_e`` (its closed forms below), a member of the mixture while ``omega_e`` exceeds the fastest member's bandwidth
(a clean record), dormant otherwise; ``FMTOP`` tells the gate (:func:`._predictor_kernel.clean_feasible`) whether it is
the most likely member.
"""

from __future__ import annotations

import math

from numba import njit

from ._rate_kernel import edge_variances, grid_position, member_gains, member_variances
from ._tracker_layout import (ASD, BL, BT, BX, ED2, EDGE, FML, FMR, FMTOP, FMX, IFORGET, NB, NBC, PA, PG, PK, PL0, PM, PN,
                              PS, RNOISE, SMIX, VSD, WMIX, XA, XJ, XR, XSD, XV)

# the order-3 fading-memory observer's closed forms (a triple eigenvalue rho of (I - L H) F, F the chain position,
# velocity, acceleration; derived with sympy): the fading predictor of order 3 (:mod:`._predictor_kernel`) and the
# bank's noise member use them (docs/tracker.md, section 4)


@njit(cache=True, inline="always", _nrt=False)
def fading_gains3(rho: float):
    """Order 3: scaled gains ``L_i dt^i`` that give ``(I - L H) F`` (``F`` the 3-state chain) the triple eigenvalue
    ``rho`` (derived with sympy, matching the characteristic polynomial to ``(z - rho)^3``)::

        L0 = 1 - rho^3,   L1 dt = 3 (1 - rho)^2 (1 + rho) / 2,   L2 dt^2 = (1 - rho)^3.

    At ``rho = 0`` it is dead-beat: the parabola through the last three samples."""
    s = 1.0 - rho
    return 1.0 - rho * rho * rho, 1.5 * s * s * (1.0 + rho), s * s * s


@njit(cache=True, inline="always", _nrt=False)
def innovation_ratio3(rho: float) -> float:
    """Order 3: steady innovation variance over ``sigma^2`` under white noise, ``2 (rho^2 + 5 rho + 10) / (1 + rho)^5``
    (20 at ``rho = 0``: the variance of a third difference; 1 at ``rho = 1``)."""
    r1 = 1.0 + rho
    r2 = r1 * r1
    return 2.0 * ((rho + 5.0) * rho + 10.0) / (r1 * r2 * r2)


@njit(cache=True, inline="always", _nrt=False)
def filtered_variances3(rho: float):
    """Order 3: the steady filtered error variances over ``sigma^2`` under white noise of position, velocity times
    ``dt`` and acceleration times ``dt^2`` (the diagonal of ``P = M P M^T + L L^T``)::

        (1 - rho) (19 rho^4 + 24 rho^3 + 16 rho^2 + 6 rho + 1) / (1 + rho)^5,
        (1 - rho)^3 (49 rho^2 + 50 rho + 13) / (2 (1 + rho)^5),     6 (1 - rho)^5 / (1 + rho)^5

    (``1, 13/2, 6`` at ``rho = 0``: the sample, the parabola's slope and curvature through three samples)."""
    s = 1.0 - rho
    r1 = 1.0 + rho
    r2 = r1 * r1
    r5 = r2 * r2 * r1
    s3 = s * s * s
    return (s * ((((19.0 * rho + 24.0) * rho + 16.0) * rho + 6.0) * rho + 1.0) / r5,
            s3 * ((49.0 * rho + 50.0) * rho + 13.0) / (2.0 * r5), 6.0 * s3 * s * s / r5)


#: A member whose log-likelihood is this far below the best one has a weight below 4e-18 of it: it is skipped in the
#: mixture (a sum of 20 terms cannot see it).
WEIGHT_FLOOR = -40.0

#: The primed posterior (:func:`bank_correct`) ends where the start-up's likelihoods, forgotten, move no member's
#: log-weight by more than the double's epsilon: ``g (max PL0 - min PL0) < 2^-52`` (then it is the bank's own, to the
#: rounding of its weights).
PRIME_END = 2.0 ** -52


@njit(cache=True, inline="always", _nrt=False)
def add_member(ws, m0, m1, m2, q0, q1, q2, w, d0, d1, d2, v0, v1, v2):
    """The mixture's sums with one more member: weight ``w``, its estimate's offsets ``d`` from the reference and its
    variances ``v`` of x, dx, ddx (docs/tracker.md s.4: the mixture's mean and the second moment about the reference,
    ``sum w (v + d^2)``). Shared by the causal mixture (:func:`bank_correct`) and the lagged one (``_lag_kernel``)."""
    return (ws + w, m0 + w * d0, m1 + w * d1, m2 + w * d2,
            q0 + w * (v0 + d0 * d0), q1 + w * (v1 + d1 * d1), q2 + w * (v2 + d2 * d2))


@njit(cache=True, inline="always", _nrt=False)
def write_mixture(st, j: int, r0, r1, r2, ws, m0, m1, m2, q0, q1, q2) -> float:
    """The mixture's estimate (rows ``XR .. XJ``, no jerk) and standard deviations (``XSD .. ASD``) from the sums of
    :func:`add_member` about the reference ``r``; returns ``1 / ws`` for the caller's further means."""
    iw = 1.0 / ws
    m0, m1, m2 = m0 * iw, m1 * iw, m2 * iw
    st[XR, j], st[XV, j], st[XA, j], st[XJ, j] = r0 + m0, r1 + m1, r2 + m2, 0.0
    st[XSD, j] = math.sqrt(max(q0 * iw - m0 * m0, 0.0))
    st[VSD, j] = math.sqrt(max(q1 * iw - m1 * m1, 0.0))
    st[ASD, j] = math.sqrt(max(q2 * iw - m2 * m2, 0.0))
    return iw


@njit(cache=True, inline="always", _nrt=False)
def noise_member(st, j: int, y: float, dt: float, reject: bool, rho: float, lmax: float, gam: float, idt: float,
                 idt2: float, hir: float):
    """The noise member, awake (``rho`` finite): the fading order-3 observer at ``omega_e`` (docs/tracker.md,
    section 4) advanced and, unless ``reject``, corrected and its likelihood updated; waking, it starts from the
    mixture's prediction ``XR .. XA`` as likely as the best member (``lmax``). Returns the new ``lmax`` and its
    innovation variance over ``R``. Shared by the bank (:func:`bank_correct`) and the adapted filter
    (:mod:`._adaptive_kernel`)."""
    if st[FMR, j] == st[FMR, j]:
        x0, x1, x2 = st[FMX, j], st[FMX + 1, j], st[FMX + 2, j]
        x0 = x0 + dt * (x1 + 0.5 * dt * x2)
        x1 = x1 + dt * x2
    else:  # waking: from the mixture's prediction, as likely as the best member
        x0, x1, x2 = st[XR, j], st[XV, j], st[XA, j]
        st[FML, j] = lmax
    sf = innovation_ratio3(rho)
    if not reject:
        g0, g1, g2 = fading_gains3(rho)
        nu = y - x0
        x0 += g0 * nu
        x1 += g1 * idt * nu
        x2 += g2 * idt2 * nu
        st[FML, j] = gam * st[FML, j] - (hir * nu * nu / sf + 0.5 * math.log(sf))
    st[FMX, j], st[FMX + 1, j], st[FMX + 2, j] = x0, x1, x2
    st[FMTOP, j] = 1.0 if st[FML, j] >= lmax else 0.0
    return max(lmax, st[FML, j]), sf


@njit(cache=True, inline="always", _nrt=False)
def add_noise_member(st, j: int, R: float, rho: float, idt2: float, lmax: float, r0, r1, r2, sf, lwf, ws, m0, m1, m2,
                     q0, q1, q2, sm, lw):
    """The awake noise member's terms in the mixture's sums (:func:`add_member`), its ``S_F`` and ``log omega_e``
    in ``sm`` and ``lw``, unless its weight is below the floor."""
    z = st[FML, j] - lmax
    if z >= WEIGHT_FLOOR:
        w = math.exp(z)
        d0, d1, d2 = st[FMX, j] - r0, st[FMX + 1, j] - r1, st[FMX + 2, j] - r2
        px, pv, pa = filtered_variances3(rho)
        ws, m0, m1, m2, q0, q1, q2 = add_member(ws, m0, m1, m2, q0, q1, q2, w, d0, d1, d2,
                                                R * px, R * pv * idt2, R * pa * idt2 * idt2)
        sm += w * sf
        lw += w * lwf
    return ws, m0, m1, m2, q0, q1, q2, sm, lw


@njit(cache=True, inline="always", _nrt=False)
def edge_bias2(st, j: int, p, R: float, k: int, e: float) -> float:
    """The bank's edge: the fastest member's squared lag in derivative ``k`` (0 position, 1 velocity, 2 acceleration),
    ``max(<d_k^2> - R E_k, 0) / (r^(3 - k) - 1)^2``: ``<d_k^2>`` the mean square (rows ``ED2``, over the likelihoods'
    memory) of the difference ``x_0 - x_1`` of the two fastest members, ``R E_k`` its value were the fastest member's
    own model true (``p[EDGE + k]``, :func:`.bank.edge`); against a locally constant jerk a member at ``omega`` lags
    by ``j / omega^3, 2 j / omega^2, 2 j / omega``, so the difference is the fastest member's lag times
    ``r^(3 - k) - 1`` (Richardson's extrapolation; docs/tracker.md s.4, "The uncertainty published"). ``e``: ``E_k``
    at this interval (:func:`._rate_kernel.edge_variances`)."""
    return max(st[ED2 + k, j] - R * e, 0.0) * p[EDGE + 3 + k]


@njit(cache=True, _nrt=False)
def bank_start(st, j: int, p) -> None:
    """Every member starts from the start-up filter's estimate ``XR .. XA``, with equal likelihoods (the noise member
    too: awake, with the members' likelihood, until the next sample says whether the noise lets it in). The shadows'
    likelihoods of the start-up's samples (:func:`._uncertainty_kernel.bank_prime`) are kept for the published sd, less the best
    one's, into ``PL0``, at full weight (``PG = 1``): :func:`bank_correct`."""
    s = 0.0
    lm = -math.inf
    hir = 0.5 / st[RNOISE, j]
    for i in range(NB):
        st[PL0 + i, j] = st[BL + i, j] - hir * st[PA + i, j]
        lm = max(lm, st[PL0 + i, j])
    lo = 0.0
    for i in range(NB):
        b = BX + 3 * i
        st[b, j], st[b + 1, j], st[b + 2, j] = st[XR, j], st[XV, j], st[XA, j]
        st[PL0 + i, j] = st[PL0 + i, j] - lm
        lo = min(lo, st[PL0 + i, j])
        st[BL + i, j] = 0.0
        s += p[BT + NBC * i + 9]
    st[PG, j] = 1.0 if st[PN, j] > 0.0 and -lo < math.inf else 0.0  # (no shadow, or not finite: no priming)
    st[PN, j] = 0.0
    st[SMIX, j] = s / NB
    st[ED2, j] = st[ED2 + 1, j] = st[ED2 + 2, j] = 0.0
    st[FMX, j], st[FMX + 1, j], st[FMX + 2, j] = st[XR, j], st[XV, j], st[XA, j]
    st[FML, j] = 0.0
    st[FMR, j] = 0.0
    st[FMTOP, j] = 1.0


@njit(cache=True, inline="always", _nrt=False)
def primed_max(st, j: int, g: float, awake: bool) -> float:
    """The primed posterior's largest log-weight, ``max(l_i + g L0_i)`` with the noise member's ``l_f`` if
    ``awake`` (:func:`bank_correct`); NaN, and the priming ended (``PG`` 0, ``PM`` and ``PS`` NaN), where ``g``
    no longer moves a weight by more than the double's epsilon (:data:`PRIME_END`)."""
    lm = -math.inf
    lo = 0.0
    for i in range(NB):
        lm = max(lm, st[BL + i, j] + g * st[PL0 + i, j])
        lo = min(lo, st[PL0 + i, j])
    if -g * lo < PRIME_END:
        st[PG, j] = 0.0
        for k in range(3):
            st[PM + k, j] = math.nan
            st[PS + k, j] = math.nan
        return math.nan
    if awake:
        lm = max(lm, st[FML, j])
    return lm


@njit(cache=True, inline="always", _nrt=False)
def write_primed(st, j: int, r0, r1, r2, ws, m0, m1, m2, q0, q1, q2) -> None:
    """The primed posterior's mean less the published estimate (``XR .. XA``, already written) into ``PM`` and its std
    about its mean into ``PS`` from the sums of :func:`add_member` about ``r``; the published estimate's
    root-mean-square error under it into ``XSD .. ASD``: ``sqrt(PS^2 + PM^2)``. (An offset, not the mean: the timed
    face predicts the estimate to the output's time and keeps the last measurement's offset and sd, as it keeps
    the sd, docs/tracker.md s.5.)"""
    iw = 1.0 / ws
    m0, m1, m2 = m0 * iw, m1 * iw, m2 * iw
    d0, d1, d2 = (r0 + m0) - st[XR, j], (r1 + m1) - st[XV, j], (r2 + m2) - st[XA, j]
    st[PM, j], st[PM + 1, j], st[PM + 2, j] = d0, d1, d2
    s0, s1, s2 = max(q0 * iw - m0 * m0, 0.0), max(q1 * iw - m1 * m1, 0.0), max(q2 * iw - m2 * m2, 0.0)
    st[PS, j], st[PS + 1, j], st[PS + 2, j] = math.sqrt(s0), math.sqrt(s1), math.sqrt(s2)
    st[XSD, j] = math.sqrt(s0 + d0 * d0)
    st[VSD, j] = math.sqrt(s1 + d1 * d1)
    st[ASD, j] = math.sqrt(s2 + d2 * d2)


@njit(cache=True, inline="always", _nrt=False)
def _predict_members(st, j: int, dt: float) -> float:
    """A rejected sample: every member keeps its prediction and its likelihood; returns the largest (``li > lmax``:
    ``max``'s own test, the same bits)."""
    lmax = -math.inf
    for i in range(NB):
        b = BX + 3 * i
        x0, x1, x2 = st[b, j], st[b + 1, j], st[b + 2, j]
        st[b, j], st[b + 1, j] = x0 + dt * (x1 + 0.5 * dt * x2), x1 + dt * x2
        li = st[BL + i, j]
        if li > lmax:
            lmax = li
    return lmax


@njit(cache=True, inline="always", _nrt=False)
def _correct_member(st, j: int, i: int, y: float, dt: float, p, gam: float, idt: float, idt2: float,
                    hir: float, pos: float) -> float:
    """Member ``i`` predicted over ``dt``, corrected with its steady gains (at ``pos``, :func:`._rate_kernel.member_gains`); its
    likelihood updated and returned."""
    b = BX + 3 * i
    g0, g1, g2, inv_s, half_log_s = member_gains(p, i, pos)
    x0, x1, x2 = st[b, j], st[b + 1, j], st[b + 2, j]
    x0 = x0 + dt * (x1 + 0.5 * dt * x2)
    x1 = x1 + dt * x2
    nu = y - x0
    st[b, j], st[b + 1, j], st[b + 2, j] = x0 + g0 * nu, x1 + g1 * idt * nu, x2 + g2 * idt2 * nu
    li = gam * st[BL + i, j] - (hir * nu * nu * inv_s + half_log_s)
    st[BL + i, j] = li
    return li


@njit(cache=True, inline="always", _nrt=False)
def _edge_mean_square(st, j: int, gam: float) -> None:
    """The bank's edge: the mean square of the two fastest members' difference (rows ``ED2``, :func:`edge_bias2`)."""
    for k in range(3):
        d = st[BX + k, j] - st[BX + 3 + k, j]
        st[ED2 + k, j] += (1.0 - gam) * (d * d - st[ED2 + k, j])


@njit(cache=True, inline="always", _nrt=False)
def _noise(st, j: int, y: float, dt: float, reject: bool, rho: float, lmax: float, gam: float, idt: float,
           idt2: float, hir: float):
    """The noise member advanced (:func:`noise_member`) if awake (``rho`` finite); returns awake, ``lmax``, ``S_F``."""
    awake = rho == rho
    sf = 0.0
    if awake:
        lmax, sf = noise_member(st, j, y, dt, reject, rho, lmax, gam, idt, idt2, hir)
    else:
        st[FMTOP, j] = 0.0
    st[FMR, j] = rho
    return awake, lmax, sf


@njit(cache=True, inline="always", _nrt=False)
def _write_bank(st, j: int, p, R: float, rho: float, lwf: float, idt2: float, awake: bool, lmax: float, sf: float,
                r0, r1, r2, ws, m0, m1, m2, q0, q1, q2, sm, lw, pos: float) -> None:
    """The bank's mixture from its members' sums, with the noise member's terms if awake, else the bank's edge (the
    fastest member's lag, which no member can see): estimate, std, ``SMIX``, ``WMIX``."""
    if awake:
        ws, m0, m1, m2, q0, q1, q2, sm, lw = add_noise_member(st, j, R, rho, idt2, lmax, r0, r1, r2, sf, lwf, ws, m0,
                                                              m1, m2, q0, q1, q2, sm, lw)
    z = st[BL, j] - lmax
    if not awake and z >= WEIGHT_FLOOR:
        w = math.exp(z)
        e0, e1, e2 = edge_variances(p, pos, idt2)
        q0 += w * edge_bias2(st, j, p, R, 0, e0)
        q1 += w * edge_bias2(st, j, p, R, 1, e1)
        q2 += w * edge_bias2(st, j, p, R, 2, e2)
    iw = write_mixture(st, j, r0, r1, r2, ws, m0, m1, m2, q0, q1, q2)
    st[SMIX, j] = sm * iw
    st[WMIX, j] = math.exp(lw * iw)


@njit(cache=True, inline="always", _nrt=False)
def _bank_plain(st, j: int, y: float, dt: float, p, R: float, reject: bool, rho: float, lwf: float,
                pos: float) -> None:
    """:func:`bank_correct` without the priming, the members' rows at ``pos`` (:func:`grid_position`)."""
    gam = math.exp(-dt * p[IFORGET])
    idt = 1.0 / dt
    idt2 = idt * idt
    hir = 0.5 / R
    if reject:
        lmax = _predict_members(st, j, dt)
    else:
        lmax = -math.inf
        for i in range(NB):
            li = _correct_member(st, j, i, y, dt, p, gam, idt, idt2, hir, pos)
            if li > lmax:
                lmax = li
        _edge_mean_square(st, j, gam)
    awake, lmax, sf = _noise(st, j, y, dt, reject, rho, lmax, gam, idt, idt2, hir)
    r0, r1, r2 = st[BX, j], st[BX + 1, j], st[BX + 2, j]  # a shift: the sums of squares stay accurate
    ws = m0 = m1 = m2 = q0 = q1 = q2 = sm = lw = 0.0
    for i in range(NB):
        z = st[BL + i, j] - lmax
        if z < WEIGHT_FLOOR:
            continue
        w = math.exp(z)
        b = BX + 3 * i
        px, pv, pa, s = member_variances(p, i, pos, idt2)
        d0, d1, d2 = st[b, j] - r0, st[b + 1, j] - r1, st[b + 2, j] - r2
        ws, m0, m1, m2, q0, q1, q2 = add_member(ws, m0, m1, m2, q0, q1, q2, w, d0, d1, d2, R * px, R * pv, R * pa)
        sm += w * s
        lw += w * p[BT + NBC * i]
    _write_bank(st, j, p, R, rho, lwf, idt2, awake, lmax, sf, r0, r1, r2, ws, m0, m1, m2, q0, q1, q2, sm, lw, pos)


@njit(cache=True, inline="always", _nrt=False)
def _bank_primed(st, j: int, y: float, dt: float, p, R: float, reject: bool, rho: float, lwf: float,
                 pos: float) -> None:
    """:func:`bank_correct` while the priming runs (``PG > 0``): the primed posterior's largest log-weight and lowest
    ``PL0`` taken in the members' loop (as :func:`primed_max`), its sums in the mixture's (:func:`add_member`)."""
    gam = math.exp(-dt * p[IFORGET])
    idt = 1.0 / dt
    idt2 = idt * idt
    hir = 0.5 / R
    g = st[PG, j]
    if reject:
        lmax = _predict_members(st, j, dt)
        lp = lo = 0.0
    else:
        g *= gam
        st[PG, j] = g
        lmax = lp = -math.inf
        lo = 0.0
        for i in range(NB):
            li = _correct_member(st, j, i, y, dt, p, gam, idt, idt2, hir, pos)
            if li > lmax:
                lmax = li
            l0 = st[PL0 + i, j]
            lpi = li + g * l0
            if lpi > lp:
                lp = lpi
            if l0 < lo:
                lo = l0
        _edge_mean_square(st, j, gam)
    awake, lmax, sf = _noise(st, j, y, dt, reject, rho, lmax, gam, idt, idt2, hir)
    if reject:
        lp = primed_max(st, j, g, awake)
    elif -g * lo < PRIME_END:  # the priming ends (primed_max)
        lp = math.nan
        st[PG, j] = 0.0
        for k in range(3):
            st[PM + k, j] = math.nan
            st[PS + k, j] = math.nan
    elif awake:
        lp = max(lp, st[FML, j])
    primed = lp == lp
    r0, r1, r2 = st[BX, j], st[BX + 1, j], st[BX + 2, j]  # a shift: the sums of squares stay accurate
    ws = m0 = m1 = m2 = q0 = q1 = q2 = sm = lw = 0.0
    vs = n0 = n1 = n2 = u0 = u1 = u2 = 0.0  # the primed posterior's sums
    for i in range(NB):
        li = st[BL + i, j]
        z = li - lmax
        zp = li + g * st[PL0 + i, j] - lp if primed else -math.inf
        if z < WEIGHT_FLOOR and not zp >= WEIGHT_FLOOR:
            continue
        b = BX + 3 * i
        px, pv, pa, s = member_variances(p, i, pos, idt2)
        d0, d1, d2 = st[b, j] - r0, st[b + 1, j] - r1, st[b + 2, j] - r2
        v0, v1, v2 = R * px, R * pv, R * pa
        if z >= WEIGHT_FLOOR:
            w = math.exp(z)
            ws, m0, m1, m2, q0, q1, q2 = add_member(ws, m0, m1, m2, q0, q1, q2, w, d0, d1, d2, v0, v1, v2)
            sm += w * s
            lw += w * p[BT + NBC * i]
        if zp >= WEIGHT_FLOOR:
            if i == 0 and not awake:  # the bank's edge (edge_bias2)
                e0, e1, e2 = edge_variances(p, pos, idt2)
                v0, v1, v2 = (v0 + edge_bias2(st, j, p, R, 0, e0), v1 + edge_bias2(st, j, p, R, 1, e1),
                              v2 + edge_bias2(st, j, p, R, 2, e2))
            vs, n0, n1, n2, u0, u1, u2 = add_member(vs, n0, n1, n2, u0, u1, u2, math.exp(zp), d0, d1, d2, v0, v1, v2)
    zp = st[FML, j] - lp
    if primed and awake and zp >= WEIGHT_FLOOR:
        px, pv, pa = filtered_variances3(rho)
        vs, n0, n1, n2, u0, u1, u2 = add_member(vs, n0, n1, n2, u0, u1, u2, math.exp(zp), st[FMX, j] - r0,
                                                st[FMX + 1, j] - r1, st[FMX + 2, j] - r2,
                                                R * px, R * pv * idt2, R * pa * idt2 * idt2)
    _write_bank(st, j, p, R, rho, lwf, idt2, awake, lmax, sf, r0, r1, r2, ws, m0, m1, m2, q0, q1, q2, sm, lw, pos)
    if primed:
        write_primed(st, j, r0, r1, r2, vs, n0, n1, n2, u0, u1, u2)


@njit(cache=True, _nrt=False)
def bank_correct(st, j: int, y: float, dt: float, p, R: float, reject: bool, rho: float, lwf: float) -> None:
    """Advance every member over ``dt`` and, unless the sample is rejected, correct it and its likelihood; write the
    mixture's estimate into ``XR .. XA`` (``XJ = 0``), its std into ``XSD .. ASD``, its innovation variance over
    ``R`` into ``SMIX`` and its bandwidth into ``WMIX``.

    ``rho``: the noise member's eigenvalue ``exp(-omega_e dt)`` (``lwf`` its ``log omega``), or NaN: the noise is
    above what the members resolve and the noise member stays out (dormant: not advanced, not mixed). Awake again,
    it starts from the mixture's prediction ``XR .. XA`` with the best member's likelihood.

    While the hand-over's priming runs (``PG > 0``, :func:`_bank_primed`; else :func:`_bank_plain`, free of its
    tests), also the primed posterior, for the published sd only (docs/tracker.md s.4, "The uncertainty published",
    the hand-over): weights ``exp(l_i + g L0_i)``, ``L0`` the shadows' likelihoods (``PL0``) forgotten by ``g``
    (``PG``), the noise member's ``exp(l_f)``, the members' estimates and variances (the edge's included) as in the
    bank's own mixture (:func:`write_primed`); ended (``PG`` 0, ``PM``, ``PS`` NaN) at :data:`PRIME_END`.

    The members' rows: their nominal ones (``p[BT ..]``), or, where they run at the measurement interval and ``dt``
    is not the nominal period, the grid's at ``omega_i dt`` (:func:`._rate_kernel.grid_position`; docs/tracker.md s.4, "The members
    at the measurement interval")."""
    pos = grid_position(p, dt)
    if pos < 0.0:  # the nominal rows (each path compiled with its constant: no test per member)
        if st[PG, j] > 0.0:
            _bank_primed(st, j, y, dt, p, R, reject, rho, lwf, -1.0)
        else:
            _bank_plain(st, j, y, dt, p, R, reject, rho, lwf, -1.0)
    elif st[PG, j] > 0.0:
        _bank_primed(st, j, y, dt, p, R, reject, rho, lwf, pos)
    else:
        _bank_plain(st, j, y, dt, p, R, reject, rho, lwf, pos)


@njit(cache=True, _nrt=False)
def kalman_std(st, j: int, p) -> None:
    """The start-up Kalman filter's own standard deviations (before the hand-over, after a re-acquisition; ``p``
    unused, as in the C core's ``rs_trk_kalman_std``); no primed posterior (``PM``, ``PS`` NaN)."""
    st[XSD, j] = math.sqrt(max(st[PK, j], 0.0))
    st[VSD, j] = math.sqrt(max(st[PK + 5, j], 0.0))
    st[ASD, j] = math.sqrt(max(st[PK + 10, j], 0.0))
    for k in range(3):
        st[PM + k, j] = math.nan
        st[PS + k, j] = math.nan
