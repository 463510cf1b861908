"""Kernel of the tracking generator: a chain of three integrators per axis, nested sigmoid corrective actions,
an online predictor of the target and a safety filter that keeps velocity, acceleration and jerk within limits.

The method, its derivation and its guarantee are in :mod:`refshaper.tracker` and ``docs/tracker.md``. Per axis and
per sample of interval ``dt``:

1. **prediction** (:func:`estimate`): a 4-state observer of the target's position, velocity, acceleration and
   jerk on the chain of integrators, fading-memory gains (a quadruple closed-loop eigenvalue
   ``rho = exp(-omega_e dt)``) after a Kalman start-up (``ORDER = 3``: a 3-state observer of position, velocity and
   acceleration, a triple eigenvalue, the jerk estimate 0); the bandwidth ``omega_e`` follows the noise, given or
   estimated online from third differences of the samples; an innovation gate rejects outliers and re-acquires
   after two rejections in a row (a real step);
2. **tracking** (:func:`integrate`): over ``[t_{k-1}, t_k]`` in ``n`` equal steps ``h <= HMAX``, the estimate
   extrapolated back over the interval it closes drives the nested law
   ``v_cmd = v_hat - c1(e1)``, ``a_cmd = a_hat - c2(v - v_cmd)``, ``j = j_hat - J sigma(k3 (a - a_cmd))``
   (``sigma(x) = tanh(x/2)``, each correction capped by a braking curve at the authority the feedforward leaves,
   ``b1 = B1 max(A - |a_hat|, AUTH_FLOOR A)`` and ``b2 = B2 max(J - |j_hat|, AUTH_FLOOR J)``, with
   ``|j_hat| = ORDER3_JERK_SHARE J`` for the order-3 predictor, which estimates no jerk);
3. **the guarantee** (:func:`safe_jerk`): the jerk is the nominal one when the next state stays in the invariant
   set ``S``, else the feasible end of a bisection toward the braking jerk; the state advances exactly for a
   constant jerk over the step.

State rows (``N_STATE`` x n_axes): ``P, V, A`` the output, ``JERK`` the last jerk, ``HELD`` the last valid sample;
the per-axis limits ``VLO, VHI, AMAX, JMAX`` (presets); the estimate ``XR, XV, XA, XJ``; the noise estimate
``S2, ND3, Y1, Y2, Y3, I1, I2``; the gate ``REJ, SNU``; the mode ``FADE``, ``WE`` (omega_e), ``NKF``, ``NSEEN``, ``V0`` (the initial velocity, the
estimator's prior);
the Kalman covariance ``PK .. PK + 15``; the start-up buffer ``BUF`` (samples) and ``BUFI`` (intervals); counters
``NFILT`` (filter corrections), ``NREJ`` (rejected samples), ``NRESET`` (re-acquisitions); then working rows of one
step, which carry nothing from one sample to the next: the law's slopes ``K1, K2, K3`` and ``M1``, its commands
``VCMD, ACMD``, the sample's noise variance ``RNOISE`` and ``GO`` (the sample goes on to the correction); and a cache
of what depends only on the interval, the limits and ``p`` (:func:`_cache`, valid for the interval ``C_DT``, NaN after
:func:`init`): the steps ``C_N`` and ``C_H``, the bandwidth's bound ``C_W0 = min(COMEGA J / A, HK / (3 h))``,
``C_DTT = dt / TEWMA``, the largest rounding margin of :func:`step_ok` ``C_MM``; ``K1 .. K3``
are kept for the bandwidth ``KW`` they were computed for.

Speed: a step is a chain of dependent ``exp``, ``sqrt`` and divisions on each axis, while the axes are independent;
:func:`step` therefore runs the axes stage by stage (noise estimate of every axis, then their corrections, then each
stage of the law for every axis), so that the processor overlaps the axes' chains. Every value is computed by the
same expression as axis by axis: the numbers are the same bit for bit. What does not change from one sample to the
next is cached (above), and the nominal jerk is accepted with the largest rounding margin (:func:`_nominal_ok`), one
division fewer, before the exact test: the cache holds the values the expressions gave, so the numbers stay the same.

Parameters ``p``: ``HMAX`` the largest integration step; ``NOISE`` (>= 0 a given noise std, < 0 auto); ``Q`` the
white-snap intensity; ``GATE``, ``KACC``; ``CCLIP``, ``TEWMA``, ``NWARM``, ``BETA``, ``SIGFLOOR`` (noise
estimate); ``COMEGA``, ``HK``, ``CE`` (tracker bandwidth rule: ``min(COMEGA J / A, HK / (3 h), CE omega_e)``); ``B1``, ``B2`` (braking fractions); ``FF`` (1: the
estimator, 0: the caller's feedforward in ``XR .. XJ``); ``ORDER`` the predictor's order, 4 (position .. jerk, white
snap of intensity ``Q``) or 3 (position .. acceleration, white jerk of intensity ``Q``; ``XJ`` stays 0 and the
Kalman covariance uses the upper-left 3 x 3 block of ``PK``).
"""

from __future__ import annotations

import math

from numba import njit

from .contract import all_finite, emit, fits, record, unpack
from .elementary import tanh_exp

P, V, A, JERK, HELD = 0, 1, 2, 3, 4
VLO, VHI, AMAX, JMAX = 5, 6, 7, 8
XR, XV, XA, XJ = 9, 10, 11, 12
S2, ND3, Y1, Y2, Y3, I1, I2 = 13, 14, 15, 16, 17, 18, 19
REJ, SNU, FADE, WE, NKF, NSEEN, V0 = 20, 21, 22, 23, 24, 25, 26
PK = 27
NBUF = 24
BUF = PK + 16
BUFI = BUF + NBUF
NFILT, NREJ, NRESET = BUFI + NBUF, BUFI + NBUF + 1, BUFI + NBUF + 2
K1, K2, K3, M1, VCMD, ACMD, RNOISE, GO = range(NRESET + 1, NRESET + 9)
C_DT, C_N, C_H, C_W0, C_DTT, C_MM, KW = range(GO + 1, GO + 8)
N_STATE = KW + 1
STATE_NAMES = (("p", "v", "a", "jerk", "held", "v_lo", "v_hi", "a_max", "j_max", "r_hat", "v_hat", "a_hat", "j_hat",
                 "s2", "n_d3", "y1", "y2", "y3", "i1", "i2", "rejected", "s_nu", "fading", "omega_e", "n_kf", "n_seen", "v0")
               + tuple(f"pk{i}" for i in range(16)) + tuple(f"buf{i}" for i in range(NBUF))
               + tuple(f"bufi{i}" for i in range(NBUF)) + ("n_filtered", "n_rejected", "n_reacquired", "k1", "k2", "k3", "m1", "v_cmd", "a_cmd", "r_noise", "go",
                  "c_dt", "c_n", "c_h", "c_w0", "c_dtt", "c_mm", "k_w"))

HMAX, NOISE, Q, GATE, KACC, CCLIP, TEWMA, NWARM, BETA, SIGFLOOR, COMEGA, HK, B1, B2, FF, CE, ORDER = range(17)
N_PARAMS = 17

EPS = 2.220446049250313e-16
#: The braking curves of the law assume at least this fraction of the acceleration (jerk) limit is left to undo a
#: correction when the feedforward takes the rest (``docs/tracker.md``, section 3).
AUTH_FLOOR = 0.1
#: The order-3 predictor has no jerk estimate: the law assumes the target takes this share of the jerk limit.
ORDER3_JERK_SHARE = 0.5


# ------------------------------------------------------------------------------------------- the guarantee
@njit(cache=True, inline="always", _nrt=False)
def v_stop(v: float, a: float, jmax: float, hmax: float) -> float:
    """Where braking takes the velocity: ``v + sign(a) (a^2 / (2 J) + min(|a| hmax / 2, J hmax^2 / 8))``, a bound
    (above for ``a > 0``, below for ``a < 0``) of the velocity reached by ``j = -sign(a) min(J, |a|/h)`` step after step
    with any steps ``h <= hmax``; continuous in ``a`` (``docs/tracker.md``, section 2)."""
    aa = abs(a)
    d = 0.5 * aa * aa / jmax + min(0.5 * aa * hmax, 0.125 * jmax * hmax * hmax)
    return v + d if a > 0.0 else v - d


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


# ------------------------------------------------------------------------------------------- the nominal law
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


@njit(cache=True, _nrt=False)
def _fill_cache(st, dt: float, p) -> None:
    hmax = p[HMAX]
    n = max(1, int(math.ceil(dt / hmax * (1.0 - 1e-12))))
    h = dt / n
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
def integrate(st, dt: float, p) -> None:
    """Advance every axis (the columns of the state ``st``) over the interval ``dt`` closed by the current estimate.

    ``n`` equal steps ``h <= HMAX``; on step ``i`` the estimate is extrapolated back to ``tau = -dt + i h``. Each step
    runs its three stages (``v_cmd``, ``a_cmd``, the jerk and the state's advance) for every axis in turn.
    """
    na = st.shape[1]
    if na == 0:
        return
    _cache(st, dt, p)
    hmax = p[HMAX]
    n = int(st[C_N, 0])
    h = st[C_H, 0]
    ce, pb1, pb2 = p[CE], p[B1], p[B2]
    for j in range(na):  # w = min(COMEGA J / A, HK / (3 h), CE omega_e)
        w = min(st[C_W0, j], ce * st[WE, j])
        if w != st[KW, j]:
            m1 = st[M1, j]
            st[K1, j] = 2.0 * (w / 3.0) / m1  # kappa1 = m1 k1 / 2 = w / 3, kappa2 = w, kappa3 = 3 w: a triple pole at -w
            st[K2, j] = 2.0 * w / st[AMAX, j]
            st[K3, j] = 6.0 * w / st[JMAX, j]
            st[KW, j] = w
    for i in range(n):
        tau = -dt + i * h
        for j in range(na):  # v_cmd = v_hat - c1(e1)
            vlo, vhi = st[VLO, j], st[VHI, j]
            x0, x1, x2, x3 = st[XR, j], st[XV, j], st[XA, j], st[XJ, j]
            r = x0 + tau * (x1 + tau * (0.5 * x2 + tau * x3 / 6.0))
            vh = min(max(x1 + tau * (x2 + 0.5 * tau * x3), vlo), vhi)
            amax, jmax = st[AMAX, j], st[JMAX, j]
            b1 = pb1 * max(amax - min(abs(x2 + tau * x3), amax), AUTH_FLOOR * amax)  # what a^ leaves to brake with
            c1 = _capped_jerk(st[M1, j], st[K1, j], st[P, j] - r, b1, 0.5 * b1 * b1 / jmax)
            st[VCMD, j] = min(max(vh - c1, vlo), vhi)
        for j in range(na):  # a_cmd = a_hat - c2(v - v_cmd)
            amax = st[AMAX, j]
            ah = min(max(st[XA, j] + tau * st[XJ, j], -amax), amax)
            jmax = st[JMAX, j]
            taken = min(abs(st[XJ, j]), jmax) if p[ORDER] != 3.0 else ORDER3_JERK_SHARE * jmax  # by the target
            b2 = pb2 * max(jmax - taken, AUTH_FLOOR * jmax)  # what the target's jerk leaves to brake with
            c2 = _capped(amax, st[K2, j], st[V, j] - st[VCMD, j], b2)
            st[ACMD, j] = min(max(ah - c2, -amax), amax)
        for j in range(na):  # j = j_hat - J sigma(k3 (a - a_cmd)), then the safety filter and the exact advance
            vlo, vhi, amax, jmax = st[VLO, j], st[VHI, j], st[AMAX, j], st[JMAX, j]
            pos, vel, acc = st[P, j], st[V, j], st[A, j]
            jh = min(max(st[XJ, j], -jmax), jmax)
            jn = min(max(jh - jmax * tanh_exp(0.5 * st[K3, j] * (acc - st[ACMD, j])), -jmax), jmax)
            if math.isfinite(jn) and _nominal_ok(vel, acc, jn, vlo, vhi, amax, jmax, h, hmax, st[C_MM, j]):
                jerk = jn  # what safe_jerk returns then (jn is already within +-J)
            else:
                jerk = safe_jerk(vel, acc, jn, vlo, vhi, amax, jmax, h, hmax)
            if jerk != jn:
                st[NFILT, j] += 1.0
            st[P, j] = pos + h * (vel + h * (0.5 * acc + h * jerk / 6.0))
            st[V, j] = vel + h * (acc + 0.5 * h * jerk)
            st[A, j] = acc + h * jerk
            st[JERK, j] = jerk


# ------------------------------------------------------------------------------------------- the prediction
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
def innovation_ratio(rho: float) -> float:
    """Steady innovation variance over ``sigma^2`` of the fading-memory observer under white noise."""
    r1 = 1.0 + rho
    r2 = r1 * r1
    return 2.0 * (((rho + 7.0) * rho + 21.0) * rho + 35.0) / (r1 * r2 * r2 * r2)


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
def _replay(st, j: int, n: int, R: float, q: float, order: int) -> None:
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
    if auto:
        if n >= 3 and abs(dt - st[I1, j]) <= 1e-6 * dt and abs(dt - st[I2, j]) <= 1e-6 * dt:
            d3 = y - 3.0 * st[Y1, j] + 3.0 * st[Y2, j] - st[Y3, j]
            z = d3 * d3 / 20.0
            m = st[ND3, j] + 1.0
            s2 = st[S2, j]
            if m > 4.0:
                z = min(z, p[CCLIP] * p[CCLIP] * s2)
            dtt = st[C_DTT, j]  # max(dt / TEWMA, 1 / m): 1 / m < dt / TEWMA for sure once m dt / TEWMA > 1 + 1e-9
            st[S2, j] = s2 + (dtt if m * dtt > 1.0 + 1e-9 else max(dtt, 1.0 / m)) * (z - s2)
            st[ND3, j] = m
        sig = math.sqrt(st[S2, j] / p[BETA]) if st[ND3, j] > 0.0 else 0.0
    else:
        sig = p[NOISE]
    sig = max(sig, p[SIGFLOOR] * (1.0 + abs(y)))
    R = sig * sig
    st[Y3, j], st[Y2, j], st[Y1, j] = st[Y2, j], st[Y1, j], y
    st[I2, j], st[I1, j] = st[I1, j], dt
    if R > 0.0 and dt > 0.0:  # the steady Kalman bandwidth of the chain: (q / (R dt))^(1 / (2 order))
        we = _root8(q / (R * dt)) if order == 4 else (q / (R * dt)) ** (1.0 / 6.0)
    else:
        we = math.inf
    st[WE, j] = we
    st[RNOISE, j] = R
    st[NSEEN, j] = n + 1.0
    if n == 0:  # the first sample: the level, the velocity prior of the initial state
        st[XR, j], st[XV, j], st[XA, j], st[XJ, j] = y, st[V0, j], 0.0, 0.0
        _kf_prior(st, j, R, order)
        st[BUF, j] = y
        return False
    nw = int(p[NWARM])
    if auto and n < nw:  # start-up: replay the buffered samples with the current noise estimate
        st[BUF + n, j] = y
        st[BUFI + n, j] = dt
        if st[ND3, j] < 3.0:  # too few third differences to tell noise from motion: follow the level only
            st[XR, j] = y
            return False
        _replay(st, j, n, R, q, order)
        return False
    return True


@njit(cache=True, inline="always", _nrt=False)
def _correct(st, j: int, y: float, dt: float, p) -> None:
    """The second half of :func:`estimate` (after :func:`_noise` returned True): predict, gate, correct."""
    auto = p[NOISE] < 0.0
    q = p[Q]
    order = 3 if p[ORDER] == 3.0 else 4
    R = st[RNOISE, j]
    we = st[WE, j]
    nw = int(p[NWARM])
    _predict(st, j, dt)
    rho = math.exp(-we * dt)
    fade = st[FADE, j] > 0.0
    if fade:
        ratio = innovation_ratio(rho) if order == 4 else innovation_ratio3(rho)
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
        if nu * nu > gate * gate * scale2:
            st[REJ, j] += 1.0
            if st[REJ, j] <= p[KACC]:  # an outlier: keep the prediction
                st[NREJ, j] += 1.0
                return
            st[NRESET, j] += 1.0  # the second rejection in a row: a real step, re-acquire
            st[REJ, j] = 0.0
            _kf_prior(st, j, nu * nu, order)
            st[FADE, j] = 0.0
            st[NKF, j] = 0.0
            fade = False
        else:
            st[REJ, j] = 0.0
    if fade:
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
        k0 = _kf_correct(st, j, nu, R)
        st[NKF, j] += 1.0
        g0 = 1.0 - rho ** 4 if order == 4 else 1.0 - rho ** 3
        if k0 <= g0 and st[NKF, j] >= order and (not auto or st[ND3, j] >= nw):
            st[FADE, j] = 1.0  # the Kalman gain has fallen to the fading one: switch
            st[SNU, j] = (innovation_ratio(rho) if order == 4 else innovation_ratio3(rho)) * R


@njit(cache=True, _nrt=False)
def estimate(st, j: int, y: float, dt: float, p) -> None:
    """One sample ``y`` (finite) at ``dt`` after the previous one: noise estimate, predict, gate, correct."""
    if _noise(st, j, y, dt, p):
        _correct(st, j, y, dt, p)


# ------------------------------------------------------------------------------------------- one sample
@njit(cache=True, _nrt=False)
def step(state, y, dt: float, p) -> None:
    """One sample ``y`` at ``dt`` after the previous: predict (or take the caller's feedforward), then track.

    The axes go stage by stage (the module docstring): every axis' noise estimate, then every correction, then
    :func:`integrate`."""
    st = state
    na = state.shape[1]
    _cache(st, dt, p)
    ff = p[FF] > 0.0
    for j in range(na):
        yj = y[j] if math.isfinite(y[j]) else st[HELD, j]
        st[HELD, j] = yj
        if ff:
            st[GO, j] = 1.0 if _noise(st, j, yj, dt, p) else 0.0
    if ff:
        for j in range(na):
            if st[GO, j] > 0.0:
                _correct(st, j, st[HELD, j], dt, p)
    integrate(st, dt, p)


@njit(cache=True, _nrt=False)
def init(state, y, p) -> None:
    """Start at the first sample: ``P, V, A``, the limits rows and ``JERK = 0`` are presets; the estimator starts."""
    st = state
    for j in range(state.shape[1]):
        yj = y[j] if math.isfinite(y[j]) else st[P, j]
        st[HELD, j] = yj
        for i in range(XR, N_STATE):
            st[i, j] = 0.0
        st[WE, j] = math.inf
        st[V0, j] = st[V, j]
        st[C_DT, j] = math.nan
        if p[FF] > 0.0:
            estimate(st, j, yj, 0.0, p)
        else:
            st[XR, j] = yj


@njit(cache=True, _nrt=False)
def run(state, intervals, signal, p, out) -> None:
    for k in range(signal.shape[0]):
        init(state, signal[0], p) if k == 0 else step(state, signal[k], intervals[k], p)
        record(out, k, state)


@njit(cache=True, _nrt=False)
def stream(buf, y, out) -> bool:
    if not (fits(buf, y, out, N_STATE) and all_finite(y)):
        return False
    dt, p, state = unpack(buf, y.shape[0], N_STATE)
    step(state, y, dt, p), emit(out, state)
    return True


@njit(cache=True, _nrt=False)
def run_feedforward(state, intervals, signal, velocity, acceleration, p, out, jerk) -> None:
    """Batch loop with the caller's feedforward (a mission's planned speeds): ``p[FF] = 0``; the estimate of sample
    ``k`` is ``(signal[k], velocity[k], acceleration[k], 0)``. ``jerk[k]`` receives the last jerk applied."""
    for k in range(signal.shape[0]):
        if k == 0:
            init(state, signal[0], p)
        st = state
        for j in range(state.shape[1]):
            st[XR, j], st[XV, j], st[XA, j], st[XJ, j] = signal[k, j], velocity[k, j], acceleration[k, j], 0.0
            if k > 0:
                st[HELD, j] = signal[k, j]
        if k > 0:
            integrate(st, intervals[k], p)
        for j in range(state.shape[1]):
            jerk[k, j] = st[JERK, j]
        record(out, k, state)


@njit(cache=True, _nrt=False)
def run_with_jerk(state, intervals, signal, p, out, jerk) -> None:
    """:func:`run` that also records the jerk applied over each interval (``jerk[k]``, the last step's)."""
    for k in range(signal.shape[0]):
        init(state, signal[0], p) if k == 0 else step(state, signal[k], intervals[k], p)
        record(out, k, state)
        for j in range(state.shape[1]):
            jerk[k, j] = state[JERK, j]
