"""Kernel of Han's discrete tracking differentiator (the ``fhan`` form of ADRC).

Equations and source in :mod:`refshaper.methods.baselines.han_td`. State rows: ``X1, X2`` (tracked signal and its
speed) and ``FH`` (the acceleration just applied), ``HELD`` (the last sample). Parameters: ``R`` (speed factor), ``H0_RATIO`` and
``H0_ABS`` (filtering factor as a multiple of the interval, or in seconds when > 0).
"""

from __future__ import annotations

import math

from numba import njit

from ..._kernels.contract import all_finite, emit, fits, record, unpack
from ..._kernels.layout import Declaration

_s = Declaration("han_td state")
X1 = _s.add("X1", doc="position estimate")
X2 = _s.add("X2", doc="velocity estimate")
FH = _s.add("FH", doc="the last fhan (acceleration)")
HELD = _s.add("HELD", doc="the last sample")
N_STATE = _s.size
STATE = _s.done(globals())

_p = Declaration("han_td parameters")
R = _p.add("R", doc="speed factor r")
H0_RATIO = _p.add("H0_RATIO", doc="filter factor h0 over the interval")
H0_ABS = _p.add("H0_ABS", doc="filter factor h0, s (> 0: fixed)")
N_PARAMS = _p.size
PARAMS = _p.done(globals())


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
    for j in range(state.shape[1]):
        state[X1, j] = y[j]
        state[X2, j] = 0.0
        state[FH, j] = 0.0
        state[HELD, j] = y[j]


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
