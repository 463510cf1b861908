"""Kernel of the linear high-gain differentiator (12), solved exactly under a first-order hold.

Equations and sources in :mod:`refshaper.methods.baselines.hgo`. State rows: ``Z1, Z2, Z3`` (the estimates) and
``HELD`` (the previous sample). Parameters: ``L1, L2, L3`` (the gains ``alpha_i omega^i``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..._kernels.contract import start_at_rest
from ..._kernels.faces import batch_face, stream_face
from ..._kernels.layout import Declaration
from ..._kernels.small_linalg import expm_small

_s = Declaration("hgo state")
Z1, Z2, Z3, HELD = _s.rows(Z1="position estimate", Z2="velocity estimate", Z3="acceleration estimate",
                           HELD="the last sample")
N_STATE, STATE = _s.size, _s.done(globals())

_p = Declaration("hgo parameters")
L1, L2, L3 = _p.rows(L1="gain l1", L2="gain l2", L3="gain l3")
N_PARAMS, PARAMS = _p.size, _p.done(globals())


@njit(cache=True)
def init(state, y, p) -> None:
    start_at_rest(state, y)  # Z1 = y, Z2 = Z3 = 0, HELD = y


@njit(cache=True)
def transition(p, dt: float):
    """``exp(M dt)`` of the observer augmented with the first-order-hold input (``u' = r``, ``r' = 0``)."""
    l1, l2, l3 = p[L1], p[L2], p[L3]
    m = np.zeros((5, 5))
    m[0, 0] = -l1
    m[0, 1] = 1.0
    m[0, 3] = l1
    m[1, 0] = -l2
    m[1, 2] = 1.0
    m[1, 3] = l2
    m[2, 0] = -l3
    m[2, 3] = l3
    m[3, 4] = 1.0
    return expm_small(m * dt)


@njit(cache=True)
def step(state, y, dt: float, p) -> None:
    e = transition(p, dt)
    w = np.empty(5)
    for j in range(state.shape[1]):
        w[0] = state[Z1, j]
        w[1] = state[Z2, j]
        w[2] = state[Z3, j]
        w[3] = state[HELD, j]
        w[4] = (y[j] - state[HELD, j]) / dt
        for i in range(3):
            acc = 0.0
            for k in range(5):
                acc += e[i, k] * w[k]
            state[i, j] = acc
        state[HELD, j] = y[j]


run = batch_face(globals())
stream = stream_face(globals())


