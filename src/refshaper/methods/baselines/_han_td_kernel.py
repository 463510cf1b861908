"""Kernel of Han's discrete tracking differentiator (the ``fhan`` form of ADRC).

Equations and source in :mod:`refshaper.methods.baselines.han_td`. State rows: ``X1, X2`` (tracked signal and its
speed) and ``FH`` (the acceleration just applied), ``HELD`` (the last sample). Parameters: ``R`` (speed factor), ``H0_RATIO`` and
``H0_ABS`` (filtering factor as a multiple of the interval, or in seconds when > 0).
"""

from __future__ import annotations

import math

from numba import njit

from ..._kernels.contract import start_at_rest
from ..._kernels.faces import batch_face, stream_face
from ..._kernels.layout import Declaration

_s = Declaration("han_td state")
X1, X2, FH, HELD = _s.rows(X1="position estimate", X2="velocity estimate", FH="the last fhan (acceleration)",
                           HELD="the last sample")
N_STATE, STATE = _s.size, _s.done(globals())

_p = Declaration("han_td parameters")
R, H0_RATIO, H0_ABS = _p.rows(R="speed factor r", H0_RATIO="filter factor h0 over the interval",
                              H0_ABS="filter factor h0, s (> 0: fixed)")
N_PARAMS, PARAMS = _p.size, _p.done(globals())


@njit(cache=True, inline="always")
def _sign(x: float) -> float:
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@njit(cache=True)
def fhan(x1: float, x2: float, r: float, h0: float) -> float:
    """Han's time-optimal synthesis function (branch-free form of Han 2009, eq. (15))."""
    d = r * h0 * h0
    a0 = h0 * x2
    y = x1 + a0
    a1 = math.sqrt(d * (d + 8.0 * abs(y)))
    a2 = a0 + _sign(y) * (a1 - d) / 2.0
    sy = (_sign(y + d) - _sign(y - d)) / 2.0
    a = (a0 + y - a2) * sy + a2
    sa = (_sign(a + d) - _sign(a - d)) / 2.0
    return -r * (a / d - _sign(a)) * sa - r * _sign(a)


@njit(cache=True)
def init(state, y, p) -> None:
    start_at_rest(state, y)  # X1 = y, X2 = FH = 0, HELD = y


@njit(cache=True)
def step(state, y, dt: float, p) -> None:
    r = p[R]
    h0 = p[H0_ABS] if p[H0_ABS] > 0.0 else p[H0_RATIO] * dt
    for j in range(state.shape[1]):
        x1, x2 = state[X1, j], state[X2, j]
        fh = fhan(x1 - y[j], x2, r, h0)
        state[X1, j] = x1 + dt * x2
        state[X2, j] = x2 + dt * fh
        state[FH, j] = fh
        state[HELD, j] = y[j]


run = batch_face(globals())
stream = stream_face(globals())


