"""Kernel of the first-order low-pass filter followed by backward finite differences.

Equations in :mod:`refshaper.methods.baselines.lowpass_fd`. State rows: ``Y`` (filtered signal), ``DY``, ``DDY``
(its backward differences), ``HELD``
(the last sample). Parameter: ``TAU`` (the filter's time constant).
"""

from __future__ import annotations

import math

from numba import njit

from ..._kernels.contract import start_at_rest
from ..._kernels.faces import batch_face, stream_face
from ..._kernels.layout import Declaration

_s = Declaration("lowpass_fd state")
Y, DY, DDY, HELD = _s.rows(Y="filtered signal", DY="its first difference", DDY="its second difference",
                           HELD="the last sample")
N_STATE, STATE = _s.size, _s.done(globals())

_p = Declaration("lowpass_fd parameters")
(TAU,) = _p.rows(TAU="the filter's time constant, s")
N_PARAMS, PARAMS = _p.size, _p.done(globals())


@njit(cache=True)
def init(state, y, p) -> None:
    start_at_rest(state, y)  # Y = y, DY = DDY = 0, HELD = y


@njit(cache=True)
def step(state, y, dt: float, p) -> None:
    alpha = 1.0 - math.exp(-dt / p[TAU])
    for j in range(state.shape[1]):
        prev = state[Y, j]
        new = prev + alpha * (y[j] - prev)
        dx = (new - prev) / dt
        state[DDY, j] = (dx - state[DY, j]) / dt
        state[DY, j] = dx
        state[Y, j] = new
        state[HELD, j] = y[j]


run = batch_face(globals())
stream = stream_face(globals())


