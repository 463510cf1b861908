"""Kernel of the first-order low-pass filter followed by backward finite differences.

Equations in :mod:`refshaper.methods.baselines.lowpass_fd`. State rows: ``Y`` (filtered signal), ``DY``, ``DDY``
(its backward differences), ``HELD``
(the last sample). Parameter: ``TAU`` (the filter's time constant).
"""

from __future__ import annotations

import math

from numba import njit

from ..._kernels.contract import all_finite, emit, fits, record, unpack
from ..._kernels.layout import Declaration

_s = Declaration("lowpass_fd state")
Y = _s.add("Y", doc="filtered signal")
DY = _s.add("DY", doc="its first difference")
DDY = _s.add("DDY", doc="its second difference")
HELD = _s.add("HELD", doc="the last sample")
N_STATE = _s.size
STATE = _s.done(globals())

_p = Declaration("lowpass_fd parameters")
TAU = _p.add("TAU", doc="the filter's time constant, s")
N_PARAMS = _p.size
PARAMS = _p.done(globals())


@njit(cache=True)
def init(state, y, p) -> None:
    for j in range(state.shape[1]):
        state[Y, j] = y[j]
        state[DY, j] = 0.0
        state[DDY, j] = 0.0
        state[HELD, j] = y[j]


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


@njit(cache=True)
def run(state, intervals, signal, p, out) -> None:
    for k in range(signal.shape[0]):
        init(state, signal[0], p) if k == 0 else step(state, signal[k], intervals[k], p)
        record(out, k, state)


@njit(cache=True)
def stream(buf, y, out) -> bool:
    if not (fits(buf, y, out, N_STATE) and all_finite(y)):
        return False
    dt, p, state = unpack(buf, y.shape[0], N_STATE)
    step(state, y, dt, p), emit(out, state)
    return True
