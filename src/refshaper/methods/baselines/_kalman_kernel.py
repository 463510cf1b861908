"""Kernel of the constant-acceleration (white-jerk) Kalman filter, one independent filter per axis.

Model and source in :mod:`refshaper.methods.baselines.kalman`. State rows: ``P, V, A`` (the estimate) and the
covariance ``COV .. COV + 8`` (row-major 3x3), ``HELD`` the last sample. Parameters: ``Q`` (jerk power spectral density), ``R``
(measurement variance), ``VAR_V0``, ``VAR_A0`` (initial variances). Predict with ``F(dt)``, ``Q(dt)``; update
with the Joseph form. Written with scalars: no allocation per step.
"""

from __future__ import annotations

from numba import njit

from ..._kernels.contract import start_at_rest
from ..._kernels.faces import batch_face, stream_face
from ..._kernels.layout import Declaration

_s = Declaration("kalman state")
P, V, A, COV, HELD = _s.rows(P="position estimate", V="velocity estimate", A="acceleration estimate",
                             COV=(9, "covariance, 3 x 3 row-major"), HELD="the last sample")
N_STATE, STATE = _s.size, _s.done(globals())

_p = Declaration("kalman parameters")
Q, R, VAR_V0, VAR_A0 = _p.rows(Q="jerk power spectral density", R="measurement variance",
                               VAR_V0="initial velocity variance", VAR_A0="initial acceleration variance")
N_PARAMS, PARAMS = _p.size, _p.done(globals())


@njit(cache=True)
def init(state, y, p) -> None:
    start_at_rest(state, y)  # P = y, V = A = 0, the covariance 0, HELD = y; then its diagonal
    for j in range(state.shape[1]):
        state[COV, j] = p[R]
        state[COV + 4, j] = p[VAR_V0]
        state[COV + 8, j] = p[VAR_A0]


@njit(cache=True)
def step(state, y, dt: float, p) -> None:
    q, r = p[Q], p[R]
    d2 = dt * dt
    d3 = d2 * dt
    f01, f02, f12 = dt, 0.5 * d2, dt
    q00, q01, q02 = q * d3 * d2 / 20.0, q * d2 * d2 / 8.0, q * d3 / 6.0
    q11, q12, q22 = q * d3 / 3.0, q * d2 / 2.0, q * dt
    for j in range(state.shape[1]):
        x0 = state[P, j] + f01 * state[V, j] + f02 * state[A, j]
        x1 = state[V, j] + f12 * state[A, j]
        x2 = state[A, j]
        c = state[COV:COV + 9, j]
        # M = F C (rows of F: (1, f01, f02), (0, 1, f12), (0, 0, 1))
        m00 = c[0] + f01 * c[3] + f02 * c[6]
        m01 = c[1] + f01 * c[4] + f02 * c[7]
        m02 = c[2] + f01 * c[5] + f02 * c[8]
        m10 = c[3] + f12 * c[6]
        m11 = c[4] + f12 * c[7]
        m12 = c[5] + f12 * c[8]
        m20, m21, m22 = c[6], c[7], c[8]
        # predicted covariance S = M F^T + Q (symmetric)
        s00 = m00 + f01 * m01 + f02 * m02 + q00
        s01 = m01 + f12 * m02 + q01
        s02 = m02 + q02
        s11 = m11 + f12 * m12 + q11
        s12 = m12 + q12
        s22 = m22 + q22
        s10 = m10 + f01 * m11 + f02 * m12 + q01
        s20 = m20 + f01 * m21 + f02 * m22 + q02
        s21 = m21 + f12 * m22 + q12
        inn = s00 + r
        g0, g1, g2 = s00 / inn, s10 / inn, s20 / inn
        e = y[j] - x0
        state[P, j] = x0 + g0 * e
        state[V, j] = x1 + g1 * e
        state[A, j] = x2 + g2 * e
        # Joseph form: (I - g h) S (I - g h)^T + r g g^T, with h = (1, 0, 0)
        n00, n01, n02 = (1.0 - g0) * s00, (1.0 - g0) * s01, (1.0 - g0) * s02
        n10, n11, n12 = s10 - g1 * s00, s11 - g1 * s01, s12 - g1 * s02
        n20, n21, n22 = s20 - g2 * s00, s21 - g2 * s01, s22 - g2 * s02
        c[0] = n00 * (1.0 - g0) + r * g0 * g0
        c[1] = n00 * (-g1) + n01 + r * g0 * g1
        c[2] = n00 * (-g2) + n02 + r * g0 * g2
        c[3] = n10 * (1.0 - g0) + r * g1 * g0
        c[4] = n10 * (-g1) + n11 + r * g1 * g1
        c[5] = n10 * (-g2) + n12 + r * g1 * g2
        c[6] = n20 * (1.0 - g0) + r * g2 * g0
        c[7] = n20 * (-g1) + n21 + r * g2 * g1
        c[8] = n20 * (-g2) + n22 + r * g2 * g2
        state[HELD, j] = y[j]


run = batch_face(globals())
stream = stream_face(globals())


