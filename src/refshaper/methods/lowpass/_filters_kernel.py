"""Kernel of the first-order block low-pass filters (44)/(46): ``T dtau/dt = -tau + input``.

The input is held at the previous sample over each interval and the linear ODE is advanced exactly as the
chosen scheme would: per sub-step ``tau <- u + (tau - u) R(-h / T)``, with ``R`` the scheme's stability
function (Euler ``1 + z``, RK4 ``1 + z + z^2/2 + z^3/6 + z^4/24``), or ``exp`` for the exact solution (one
step over the whole interval). The output at a sample is the state *before* that sample acts.

State rows: ``TAU`` (the filter state, the output ``X``), two unused rows (a filter has no derivative
estimates), ``HELD`` the previous sample. Parameters: ``T`` the time constant, ``STEP`` the largest step
(Euler, RK4), ``SCHEME`` (``EXACT``, ``EULER``, ``RK4``).
"""

from __future__ import annotations

import math

from numba import njit

from ..._kernels.faces import batch_face, stream_face
from ..._kernels.layout import Declaration
from ..._kernels.stepping import substeps

_s = Declaration("filter state")
TAU, UNUSED1, UNUSED2, HELD = _s.rows(TAU="the filter state, the output", UNUSED1="no derivative estimate",
                                      UNUSED2="no derivative estimate", HELD="the previous sample")
N_STATE, STATE = _s.size, _s.done(globals())  # STATE.names: the discrete states of interop

_p = Declaration("filter parameters")
T, STEP, SCHEME = _p.rows(T="the time constant, s", STEP="the largest step (Euler, RK4), s",
                          SCHEME="EXACT, EULER or RK4")
N_PARAMS, PARAMS = _p.size, _p.done(globals())
EXACT, EULER, RK4 = 0, 1, 2


@njit(cache=True, inline="always", _nrt=False)
def decay(h: float, time_constant: float, scheme: int) -> float:
    """Factor one step of length ``h`` multiplies ``tau - u`` by."""
    z = -h / time_constant
    if scheme == EXACT:
        return math.exp(z)
    if scheme == EULER:
        return 1.0 + z
    return 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0


@njit(cache=True, _nrt=False)
def step(state, y, dt: float, p) -> None:
    scheme = int(p[SCHEME])
    if scheme == EXACT:
        n_sub, h = (1, dt) if dt > 0.0 else (0, 0.0)
    else:
        n_sub, h = substeps(dt, p[STEP])
    d = decay(h, p[T], scheme) ** n_sub
    for j in range(state.shape[1]):
        u = state[HELD, j]
        state[TAU, j] = u + (state[TAU, j] - u) * d
        state[HELD, j] = y[j]


@njit(cache=True, _nrt=False)
def init(state, y, p) -> None:
    """``TAU`` is a preset (default the first sample, the paper's ``tau(0) = 0`` on request); ``HELD = y``."""
    for j in range(state.shape[1]):
        state[1, j] = math.nan
        state[2, j] = math.nan
        state[HELD, j] = y[j]


run = batch_face(globals(), nrt=False)
stream = stream_face(globals(), nrt=False)


