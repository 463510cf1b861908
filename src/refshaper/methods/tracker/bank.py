"""The predictor's bank: steady white-jerk Kalman filters over log-spaced bandwidths (``docs/tracker.md``, section 4).

The target's agility is not set from the limits but learned online: the predictor runs :data:`BANK_SIZE` Kalman
filters of the chain position, velocity, acceleration driven by white jerk, member ``i`` at the bandwidth
``omega_i = omega_max / BANK_RATIO^i``, and mixes them by their innovation likelihood with forgetting (multiple-model
adaptive estimation: Magill, IEEE Trans. Automatic Control 10(4), 1965; Maybeck, *Stochastic Models, Estimation and
Control*, vol. 2, ch. 10). This module is the design-time half (the kernel is :mod:`._bank_kernel`): each member's
steady gains, innovation variance and error variances, from the discrete algebraic Riccati equation solved by the
structure-preserving doubling algorithm (Chu, Fan, Lin, Linear Algebra Appl. 396, 2005). They depend on
``omega dt`` only: member ``i``'s white-jerk intensity is ``q_i = omega_i^6 R dt`` (``q_i dt^5 / R = (omega_i
dt)^6``), so the noise variance ``R``, estimated online, scales the variances and enters the likelihood, never the
gains.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from ._tracker_layout import NB, NBC

__all__ = ["BANK_SIZE", "BANK_RATIO", "FORGET_TIME", "COLUMNS", "edge", "member", "omega_max", "table"]

BANK_SIZE = NB                 # members (the kernel's layout holds this many)
BANK_RATIO = math.sqrt(2.0)    # neighbouring bandwidths; 20 filters span a factor 2^9.5 = 724
FORGET_TIME = 1.5              # s, the likelihoods' memory: the noise estimate's (predictor.NOISE_TIME)
#: The columns of a member's row in the kernel's parameters (``p[BT + NBC i + c]``).
COLUMNS = ("log_omega", "g0", "g1", "g2", "inv_s", "half_log_s", "px", "pv", "pa", "s")
assert len(COLUMNS) == NBC




def _mm(a, b):
    return [[a[i][0] * b[0][k] + a[i][1] * b[1][k] + a[i][2] * b[2][k] for k in range(3)] for i in range(3)]


def _inv3(m):
    """The inverse by cofactors (the C core's ``inv3``, operation for operation)."""
    c00, c01 = m[1][1] * m[2][2] - m[1][2] * m[2][1], m[1][2] * m[2][0] - m[1][0] * m[2][2]
    c02, c10 = m[1][0] * m[2][1] - m[1][1] * m[2][0], m[0][2] * m[2][1] - m[0][1] * m[2][2]
    c11, c12 = m[0][0] * m[2][2] - m[0][2] * m[2][0], m[0][1] * m[2][0] - m[0][0] * m[2][1]
    c20, c21 = m[0][1] * m[1][2] - m[0][2] * m[1][1], m[0][2] * m[1][0] - m[0][0] * m[1][2]
    c22 = m[0][0] * m[1][1] - m[0][1] * m[1][0]
    det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02
    return [[c00 / det, c10 / det, c20 / det], [c01 / det, c11 / det, c21 / det], [c02 / det, c12 / det, c22 / det]]


def _riccati(q: float) -> list[list[float]]:
    """The predicted covariance ``P-`` of the steady filter (``R = 1``, ``dt = 1``): the fixed point of
    ``P = F (P - P H^T H P / (H P H^T + 1)) F^T + Q`` by the doubling iteration ``A <- A (I + G X)^-1 A``,
    ``G <- G + A (I + G X)^-1 G A^T``, ``X <- X + A^T X (I + G X)^-1 A`` from ``A = F^T``, ``G = H^T H``, ``X = Q``
    (quadratic convergence: 7 to 17 iterations over the bank's range). Plain floats, the order of operations of the
    C core's ``riccati`` (c/tracker_bank_design.c), so that both give the same bits."""
    qj = ((1.0 / 20.0, 1.0 / 8.0, 1.0 / 6.0), (1.0 / 8.0, 1.0 / 3.0, 1.0 / 2.0), (1.0 / 6.0, 1.0 / 2.0, 1.0))
    a = [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.5, 1.0, 1.0]]  # F^T
    g = [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    x = [[q * qj[i][k] for k in range(3)] for i in range(3)]
    for _ in range(100):
        gx = _mm(g, x)
        w = _inv3([[(1.0 if i == k else 0.0) + gx[i][k] for k in range(3)] for i in range(3)])
        aw = _mm(a, w)
        a_new = _mm(aw, a)
        at = [[a[k][i] for k in range(3)] for i in range(3)]
        agat = _mm(_mm(aw, g), at)
        xwa = _mm(_mm(_mm(at, x), w), a)
        g_new = [[g[i][k] + agat[i][k] for k in range(3)] for i in range(3)]
        x_new = [[x[i][k] + xwa[i][k] for k in range(3)] for i in range(3)]
        g = [[0.5 * (g_new[i][k] + g_new[k][i]) for k in range(3)] for i in range(3)]
        xs = [[0.5 * (x_new[i][k] + x_new[k][i]) for k in range(3)] for i in range(3)]
        diff = big = 0.0
        for i in range(3):
            for k in range(3):
                diff = max(diff, abs(xs[i][k] - x[i][k]))
                big = max(big, abs(xs[i][k]))
        x, a = xs, a_new
        if diff <= 1e-15 * big:
            break
    return x


def member(omega_dt: float) -> tuple[float, float, float, float, float, float, float]:
    """One member's steady Kalman filter for the white-jerk chain at ``omega dt`` (``R = 1``, ``dt = 1``).

    Returns ``(g0, g1, g2, S, px, pv, pa)``: the scaled gains ``L_k dt^k``, the innovation variance over ``R`` and
    the filtered variances over ``R`` of position, velocity times ``dt``, acceleration times ``dt^2``. The model:
    ``F = [[1, 1, 1/2], [0, 1, 1], [0, 0, 1]]``, ``Q = q [[1/20, 1/8, 1/6], [1/8, 1/3, 1/2], [1/6, 1/2, 1]]`` with
    ``q = (omega dt)^6``, ``H = [1, 0, 0]``; ``S = P-_00 + 1``, ``L = P-_:0 / S``, ``P = P- - L L^T S``.
    """
    pm = _riccati(float(omega_dt) ** 6)
    s = pm[0][0] + 1.0
    g0, g1, g2 = pm[0][0] / s, pm[1][0] / s, pm[2][0] / s
    return g0, g1, g2, s, pm[0][0] - g0 * g0 * s, pm[1][1] - g1 * g1 * s, pm[2][2] - g2 * g2 * s


def omega_max(jerk_over_accel: float, dt: float, c_omega: float) -> float:
    """The fastest member: ``min(c_omega J / A, 1 / dt)`` (the tightest axis' ``J / A``): a target a vehicle can follow
    turns no faster than the limits' own time scale ``A / J``, and no filter resolves more than the sample rate."""
    return min(c_omega * jerk_over_accel, 1.0 / dt)


@lru_cache(maxsize=64)
def _rows(w_max_dt: float) -> tuple[tuple[float, ...], ...]:
    rows = []
    for i in range(BANK_SIZE):
        wdt = w_max_dt / BANK_RATIO ** i
        g0, g1, g2, s, px, pv, pa = member(wdt)
        rows.append((math.log(wdt), g0, g1, g2, 1.0 / s, 0.5 * math.log(s), px, pv, pa, s))
    return tuple(rows)


def table(w_max: float, dt: float) -> NDArray[np.float64]:
    """The members' rows (:data:`COLUMNS`) at the nominal period ``dt``, shape ``(BANK_SIZE, NBC)``: the filters at
    ``w_max / BANK_RATIO^i``; ``log omega`` with omega in rad/s, the variances over ``R`` in m^2, (m/s)^2,
    (m/s^2)^2."""
    t = np.array(_rows(float(w_max * dt)))
    t[:, 0] -= math.log(dt)
    t[:, 7] /= dt * dt
    t[:, 8] /= dt ** 4
    return t


def _mm6(a, b, transpose: bool = False) -> list[list[float]]:
    """The 6 x 6 product ``a b`` (``a b^T`` with ``transpose``) of plain floats, each entry summed over ``k`` in
    order from 0.0: the order of operations of the C core's ``mm6`` (c/tracker_bank_design.c), so that both give the
    same bits."""
    out = [[0.0] * 6 for _ in range(6)]
    for r in range(6):
        for c in range(6):
            acc = 0.0
            for k in range(6):
                acc += a[r][k] * (b[c][k] if transpose else b[k][c])
            out[r][c] = acc
    return out


def _edge_variance(w0dt: float, g_0, g_1) -> list[float]:
    """The variance over ``R`` of ``x_0 - x_1`` (position, velocity times ``dt``, acceleration times ``dt^2``) of two
    steady members with scaled gains ``g_0, g_1`` when the first one's model is true (white jerk at ``(w0dt)^6``,
    ``R = 1``, ``dt = 1``): the errors ``e_i = x - x_i`` evolve as ``e_i <- (I - L_i H) (F e_i + w) - L_i v``, jointly
    ``E <- A E + B (w, v)``, and their covariance solves ``C = A C A^T + B Q B^T``, here by the doubling iteration
    ``C <- C + A C A^T``, ``A <- A A`` from ``C = B Q B^T`` (plain floats, the order of operations of the C core's
    ``edge_variance``, c/tracker_bank_design.c, so that both give the same bits)."""
    q = float(w0dt) ** 6
    qj = ((1.0 / 20.0, 1.0 / 8.0, 1.0 / 6.0), (1.0 / 8.0, 1.0 / 3.0, 1.0 / 2.0), (1.0 / 6.0, 1.0 / 2.0, 1.0))
    f = ((1.0, 1.0, 0.5), (0.0, 1.0, 1.0), (0.0, 0.0, 1.0))
    a = [[0.0] * 6 for _ in range(6)]
    ik = [[[0.0] * 3 for _ in range(3)] for _ in range(2)]  # I - L_i H
    gs = (g_0, g_1)
    for m in range(2):
        for r in range(3):
            for c in range(3):
                ik[m][r][c] = (1.0 if r == c else 0.0) - (gs[m][r] if c == 0 else 0.0)
        for r in range(3):
            for c in range(3):
                acc = 0.0
                for k in range(3):
                    acc += ik[m][r][k] * f[k][c]
                a[3 * m + r][3 * m + c] = acc
    x = [[0.0] * 6 for _ in range(6)]
    for r in range(6):  # B Q B^T: the white jerk through I - L_i H, the noise through -L_i
        for c in range(6):
            mr, rr, mc, rc = r // 3, r % 3, c // 3, c % 3
            acc = 0.0
            for k in range(3):
                for n in range(3):
                    acc += ik[mr][rr][k] * qj[k][n] * ik[mc][rc][n]
            x[r][c] = q * acc + gs[mr][rr] * gs[mc][rc]
    for _ in range(100):
        axa = _mm6(_mm6(a, x), a, transpose=True)  # A C A^T
        diff = big = 0.0
        for r in range(6):
            for c in range(6):
                x[r][c] += axa[r][c]
                diff = max(diff, abs(axa[r][c]))
                big = max(big, abs(x[r][c]))
        a = _mm6(a, a)
        if diff <= 1e-17 * big:
            break
    return [x[k][k] + x[3 + k][3 + k] - 2.0 * x[k][3 + k] for k in range(3)]


@lru_cache(maxsize=64)
def _edge(w_max_dt: float) -> tuple[float, ...]:
    g_0 = member(w_max_dt)[:3]
    g_1 = member(w_max_dt / BANK_RATIO)[:3]
    v = _edge_variance(w_max_dt, g_0, g_1)
    fac = [1.0 / (BANK_RATIO ** (3 - k) - 1.0) for k in range(3)]
    return (v[0], v[1], v[2], fac[0] * fac[0], fac[1] * fac[1], fac[2] * fac[2])


def edge(w_max: float, dt: float) -> NDArray[np.float64]:
    """The bank's edge (``docs/tracker.md`` s.4, "The uncertainty published"): the variance over ``R`` of the
    difference ``d = x_0 - x_1`` of the two fastest members (position, velocity, acceleration, in m^2, (m/s)^2,
    (m/s^2)^2 at ``R = 1``) when the fastest member's own model is true, then the squared factors
    ``1 / (r^(3 - k) - 1)^2`` (``r`` = :data:`BANK_RATIO`) that map the part of ``d^2`` beyond it to the fastest
    member's lag: against a locally constant jerk a member at ``omega`` lags by ``j / omega^3, 2 j / omega^2,
    2 j / omega``, so the slower neighbour lags ``r^(3 - k)`` times as much."""
    e = list(_edge(float(w_max * dt)))
    e[1] /= dt * dt
    e[2] /= dt ** 4
    return np.array(e)
