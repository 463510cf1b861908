"""Kernel of Levant's second-order robust exact differentiator, explicit and implicit discretisations.

The equations and their sources are in :mod:`refshaper.methods.baselines.levant`. State rows: ``Z0, Z1, Z2`` (the
estimates of the signal and its first two derivatives) and ``HELD`` (the last sample). Parameters: ``K2, K1, K0`` (the gains
``lambda_i L^(...)`` of the non-recursive form) and ``MODE`` (0 explicit, 1 implicit).
"""

from __future__ import annotations

from numba import njit

from ..._kernels.contract import start_at_rest
from ..._kernels.faces import batch_face, stream_face
from ..._kernels.layout import Declaration

_s = Declaration("levant state")
Z0, Z1, Z2, HELD = _s.rows(Z0="position estimate", Z1="velocity estimate", Z2="acceleration estimate",
                           HELD="the last sample")
N_STATE, STATE = _s.size, _s.done(globals())

_p = Declaration("levant parameters")
K2, K1, K0, MODE = _p.rows(K2="gain on the position error (lambda2 L^(1/3))",
                           K1="gain of the velocity layer (lambda1 L^(1/2))",
                           K0="gain of the acceleration layer (lambda0 L)", MODE="EXPLICIT or IMPLICIT")
N_PARAMS, PARAMS = _p.size, _p.done(globals())
EXPLICIT, IMPLICIT = 0, 1
_NEWTON_MAX = 60


@njit(cache=True)
def init(state, y, p) -> None:
    start_at_rest(state, y)  # Z0 = y, Z1 = Z2 = 0, HELD = y


@njit(cache=True)
def solve_implicit(pred: float, tau: float, k2: float, k1: float, k0: float):
    """Return ``(sigma, s)`` solving ``sigma + tau k2 phi2 + tau^2 k1 phi1 + tau^3 k0 s = pred``, ``s in Sign(sigma)``."""
    c0 = tau * tau * tau * k0
    a = abs(pred)
    if a <= c0:
        return 0.0, pred / c0
    b2 = tau * k2
    b1 = tau * tau * k1
    rhs = a - c0
    u = a ** (1.0 / 3.0)  # g(u) >= 0 here: an upper bound of the root
    for _ in range(_NEWTON_MAX):
        g = ((u + b2) * u + b1) * u - rhs
        dg = (3.0 * u + 2.0 * b2) * u + b1
        du = g / dg
        u -= du
        if u <= 0.0:
            u = 0.0
            break
        if du <= 1e-15 * u:
            break
    sgn = 1.0 if pred > 0.0 else -1.0
    return sgn * u * u * u, sgn


@njit(cache=True)
def step(state, y, dt: float, p) -> None:
    k2, k1, k0, mode = p[K2], p[K1], p[K0], p[MODE]
    tau = dt
    for j in range(state.shape[1]):
        z0, z1, z2 = state[Z0, j], state[Z1, j], state[Z2, j]
        pred = z0 + tau * z1 + 0.5 * tau * tau * z2 - y[j]
        if mode == EXPLICIT:
            s = 1.0 if pred > 0.0 else (-1.0 if pred < 0.0 else 0.0)
            a = abs(pred)
            phi1 = s * a ** (1.0 / 3.0)
            phi2 = s * a ** (2.0 / 3.0)
            state[Z0, j] = z0 + tau * z1 + 0.5 * tau * tau * z2 - tau * k2 * phi2
            state[Z1, j] = z1 + tau * z2 - tau * k1 * phi1
            state[Z2, j] = z2 - tau * k0 * s
        else:
            sigma, s = solve_implicit(pred, tau, k2, k1, k0)
            if sigma > 0.0:
                phi1 = sigma ** (1.0 / 3.0)
            elif sigma < 0.0:
                phi1 = -((-sigma) ** (1.0 / 3.0))
            else:
                phi1 = 0.0
            state[Z2, j] = z2 - tau * k0 * s
            state[Z1, j] = z1 + tau * z2 - tau * k1 * phi1 - tau * tau * k0 * s
            state[Z0, j] = y[j] + sigma
        state[HELD, j] = y[j]


run = batch_face(globals())
stream = stream_face(globals())


