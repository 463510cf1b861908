"""Kernel of the cubic smoothing spline with its smoothing parameter chosen by generalised cross-validation (GCV).

The natural cubic spline ``g`` through the sample times ``t_1 < ... < t_n`` minimising
``sum_i (y_i - g(t_i))^2 + lam * integral g''(u)^2 du``, in Reinsch's form (Green and Silverman, *Nonparametric
Regression and Generalized Linear Models*, 1994, sections 2.1-2.3): with ``h_i = t_{i+1} - t_i``, the band
matrices ``Q`` (n x (n-2): ``q_{j-1,j} = 1/h_{j-1}``, ``q_{j,j} = -1/h_{j-1} - 1/h_j``, ``q_{j+1,j} = 1/h_j``) and
``R`` ((n-2) x (n-2) tridiagonal: ``r_{jj} = (h_{j-1} + h_j)/3``, ``r_{j,j+1} = h_j/6``), the second derivatives at
the inner knots ``gamma`` solve ``(R + lam Q^T Q) gamma = Q^T y`` (a pentadiagonal system, solved by a banded
``L D L^T`` factorisation) and the fitted values are ``g = y - lam Q gamma``.

GCV (Craven and Wahba, 1979) chooses ``lam`` minimising ``V(lam) = n RSS / (n - tr A)^2`` with ``A`` the hat
matrix. Here ``n - tr A = lam tr(Q B^-1 Q^T)``, ``B = R + lam Q^T Q``, and ``RSS = lam^2 |Q gamma|^2``, so
``V = n |Q gamma|^2 / tr(Q B^-1 Q^T)^2``; the trace needs only the central five bands of ``B^-1``, which the
recursion of Hutchinson and de Hoog (*Numer. Math.* 47, 1985) gives from the factorisation in O(n). Everything here
is O(n) per value of ``lam``.

Arrays: ``t``, ``y`` of length n >= 4; bands of ``B`` as ``b0`` (diagonal), ``b1``, ``b2`` (first and second
super-diagonals), length n-2.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def bands(t, lam, b0, b1, b2, qtq0, qtq1, qtq2):
    """Fill the bands of ``B = R + lam Q^T Q`` (and of ``Q^T Q``, for the trace) for the knots ``t``."""
    m = t.size - 2
    for j in range(m):
        h0 = t[j + 1] - t[j]
        h1 = t[j + 2] - t[j + 1]
        a, c, e = 1.0 / h0, -1.0 / h0 - 1.0 / h1, 1.0 / h1  # column j of Q: rows j, j+1, j+2
        qtq0[j] = a * a + c * c + e * e
        if j + 1 < m:
            h2 = t[j + 3] - t[j + 2]
            a2, c2 = 1.0 / h1, -1.0 / h1 - 1.0 / h2  # column j+1: rows j+1, j+2 (, j+3)
            qtq1[j] = c * a2 + e * c2
        else:
            qtq1[j] = 0.0
        if j + 2 < m:
            qtq2[j] = e * (1.0 / (t[j + 3] - t[j + 2]))  # column j+2 starts at row j+2
        else:
            qtq2[j] = 0.0
        b0[j] = (h0 + h1) / 3.0 + lam * qtq0[j]
        b1[j] = (h1 / 6.0 if j + 1 < m else 0.0) + lam * qtq1[j]
        b2[j] = lam * qtq2[j]


@njit(cache=True)
def ldl(b0, b1, b2, d, l1, l2):
    """Banded ``B = L D L^T``: ``d`` the diagonal of D, ``l1``, ``l2`` the first and second sub-diagonals of the
    unit lower-triangular L (``l1[j] = L[j+1, j]``, ``l2[j] = L[j+2, j]``)."""
    m = b0.size
    for j in range(m):
        dj = b0[j]
        if j >= 1:
            dj -= l1[j - 1] ** 2 * d[j - 1]
        if j >= 2:
            dj -= l2[j - 2] ** 2 * d[j - 2]
        d[j] = dj
        if j + 1 < m:
            v = b1[j]
            if j >= 1:
                v -= l2[j - 1] * l1[j - 1] * d[j - 1]
            l1[j] = v / dj
        else:
            l1[j] = 0.0
        l2[j] = b2[j] / dj if j + 2 < m else 0.0


@njit(cache=True)
def fit(t, y, lam, gamma, g, work):
    """Solve for ``gamma`` (length n, zero at both ends) and the fitted values ``g`` at ``lam``; return
    ``(|Q gamma|^2, tr(Q B^-1 Q^T))``. ``work``: (9, n-2) scratch."""
    n = t.size
    m = n - 2
    b0, b1, b2, q0, q1, q2, d, l1, l2 = (work[0], work[1], work[2], work[3], work[4], work[5], work[6], work[7],
                                         work[8])
    bands(t, lam, b0, b1, b2, q0, q1, q2)
    ldl(b0, b1, b2, d, l1, l2)
    # right-hand side Q^T y, then forward (L), diagonal (D) and backward (L^T) substitution into gamma[1:n-1]
    z = gamma[1:n - 1]
    for j in range(m):
        h0 = t[j + 1] - t[j]
        h1 = t[j + 2] - t[j + 1]
        z[j] = y[j] / h0 - (1.0 / h0 + 1.0 / h1) * y[j + 1] + y[j + 2] / h1
    for j in range(m):
        if j >= 1:
            z[j] -= l1[j - 1] * z[j - 1]
        if j >= 2:
            z[j] -= l2[j - 2] * z[j - 2]
    for j in range(m):
        z[j] /= d[j]
    for j in range(m - 1, -1, -1):
        if j + 1 < m:
            z[j] -= l1[j] * z[j + 1]
        if j + 2 < m:
            z[j] -= l2[j] * z[j + 2]
    gamma[0] = 0.0
    gamma[n - 1] = 0.0
    # g = y - lam Q gamma; Q gamma at row i takes the columns i-1, i, i+1 (inner knots), i.e. gamma[i-1..i+1]
    qg2 = 0.0
    for i in range(n):
        s = 0.0
        if i >= 2:  # column i-2 of Q (gamma index i-1)
            s += gamma[i - 1] / (t[i] - t[i - 1])
        if 1 <= i <= m:  # column i-1 (gamma index i)
            s += gamma[i] * (-1.0 / (t[i] - t[i - 1]) - 1.0 / (t[i + 1] - t[i]))
        if i <= m - 1:  # column i (gamma index i+1)
            s += gamma[i + 1] / (t[i + 1] - t[i])
        qg2 += s * s
        g[i] = y[i] - lam * s
    # central bands of S = B^-1 (Hutchinson-de Hoog, backwards), reusing b0, b1, b2 as S's bands
    s0, s1, s2 = b0, b1, b2
    for j in range(m - 1, -1, -1):
        a1 = l1[j] if j + 1 < m else 0.0
        a2 = l2[j] if j + 2 < m else 0.0
        s11 = s0[j + 1] if j + 1 < m else 0.0
        s22 = s0[j + 2] if j + 2 < m else 0.0
        s12 = s1[j + 1] if j + 2 < m else 0.0
        v1 = -(a1 * s11 + a2 * s12)  # S[j, j+1]
        v2 = -(a1 * s12 + a2 * s22)  # S[j, j+2]
        s0[j] = 1.0 / d[j] - a1 * v1 - a2 * v2
        s1[j] = v1
        s2[j] = v2
    tr = 0.0
    for j in range(m):
        tr += s0[j] * q0[j]
        if j + 1 < m:
            tr += 2.0 * s1[j] * q1[j]
        if j + 2 < m:
            tr += 2.0 * s2[j] * q2[j]
    return qg2, tr


@njit(cache=True)
def gcv(t, y, log_lam, gamma, g, work):
    """``log V(lam)`` at ``lam = exp(log_lam)`` (the GCV score, module docstring)."""
    qg2, tr = fit(t, y, math.exp(log_lam), gamma, g, work)
    if not (tr > 0.0) or not (qg2 > 0.0):
        return math.inf
    return math.log(t.size * qg2) - 2.0 * math.log(tr)


@njit(cache=True)
def best_log_lam(t, y, lo, hi, n_grid, gamma, g, work):
    """The ``log lam`` of least GCV score: the best of ``n_grid`` points evenly spaced in ``[lo, hi]``, refined by a
    golden-section search between its neighbours to 1e-6 in ``log lam``."""
    step = (hi - lo) / (n_grid - 1)
    best, at = math.inf, 0
    for k in range(n_grid):
        v = gcv(t, y, lo + k * step, gamma, g, work)
        if v < best:
            best, at = v, k
    a = lo + max(at - 1, 0) * step
    b = lo + min(at + 1, n_grid - 1) * step
    r = (math.sqrt(5.0) - 1.0) / 2.0
    c, e = b - r * (b - a), a + r * (b - a)
    fc, fe = gcv(t, y, c, gamma, g, work), gcv(t, y, e, gamma, g, work)
    while b - a > 1e-6:
        if fc <= fe:
            b, e, fe = e, c, fc
            c = b - r * (b - a)
            fc = gcv(t, y, c, gamma, g, work)
        else:
            a, c, fc = c, e, fe
            e = a + r * (b - a)
            fe = gcv(t, y, e, gamma, g, work)
    return 0.5 * (a + b)


@njit(cache=True)
def derivatives_at_knots(t, g, gamma, dx):
    """The spline's first derivative at each knot from its values ``g`` and second derivatives ``gamma``."""
    n = t.size
    for i in range(n - 1):
        h = t[i + 1] - t[i]
        dx[i] = (g[i + 1] - g[i]) / h - h * (2.0 * gamma[i] + gamma[i + 1]) / 6.0
    h = t[n - 1] - t[n - 2]
    dx[n - 1] = (g[n - 1] - g[n - 2]) / h + h * (gamma[n - 2] + 2.0 * gamma[n - 1]) / 6.0


def smooth(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """``(x, dx, ddx, lam)`` of the GCV smoothing spline of ``y`` over ``t`` at the knots (float64, n >= 4)."""
    t = np.ascontiguousarray(t, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    n = t.size
    gamma, g, dx = np.empty(n), np.empty(n), np.empty(n)
    work = np.empty((9, n - 2))
    h = float(np.mean(np.diff(t)))
    span = float(t[-1] - t[0])
    lo, hi = math.log(h**3) - 3.0 * math.log(10.0), math.log(span**3) + 3.0 * math.log(10.0)
    log_lam = best_log_lam(t, y, lo, hi, int(max(40, 10 * (hi - lo) / math.log(10.0))), gamma, g, work)
    lam = math.exp(log_lam)
    fit(t, y, lam, gamma, g, work)
    derivatives_at_knots(t, g, gamma, dx)
    return g.copy(), dx, gamma.copy(), lam
