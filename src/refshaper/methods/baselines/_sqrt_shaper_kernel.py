"""Kernel of an ArduPilot-style position shaper: square-root controllers in cascade and a jerk slew.

The method and its sources are in :mod:`refshaper.methods.baselines.sqrt_shaper`. State rows: ``P, V, A`` (the shaped
target), ``FF`` (the low-passed velocity feedforward estimated from the samples) and ``HELD`` (the last sample).
Parameters: ``VMAX, AMAX, JMAX`` (the limits, the same on every axis, the velocity bound symmetric), ``FF_TAU``
(time constant of the feedforward filter; 0 = no feedforward). Per-axis limits and an asymmetric velocity bound
follow these ``N_PARAMS`` values as four blocks of ``m`` values each: ``v_hi, v_lo, a_max, j_max`` (``v_lo < 0``),
``m = 1`` for the same values on every axis or ``m = n_axes``; ``VMAX, AMAX, JMAX`` are then not read. The caller
checks that ``m`` fits the signal (:meth:`refshaper.methods.baselines.SqrtShaper.initial_state`).
"""

from __future__ import annotations

import math

from numba import njit

from ..._kernels.contract import all_finite, emit, fits, record, unpack
from ..._kernels.layout import Declaration

_s = Declaration("sqrt_shaper state")
P = _s.add("P", doc="position")
V = _s.add("V", doc="velocity")
A = _s.add("A", doc="acceleration")
FF = _s.add("FF", doc="the target's velocity estimate (feedforward)")
HELD = _s.add("HELD", doc="the last sample")
N_STATE = _s.size
STATE = _s.done(globals())

_p = Declaration("sqrt_shaper parameters")
VMAX = _p.add("VMAX", doc="velocity limit")
AMAX = _p.add("AMAX", doc="acceleration limit")
JMAX = _p.add("JMAX", doc="jerk limit")
FF_TAU = _p.add("FF_TAU", doc="time constant of the feedforward estimate, s")
N_PARAMS = _p.size
PARAMS = _p.done(globals())


@njit(cache=True, inline="always")
def sqrt_controller(error: float, p: float, d_max: float, dt: float) -> float:
    """Linear ``p e`` within ``|e| <= d_max / p^2``, ``sign(e) sqrt(2 d_max (|e| - d_max / (2 p^2)))`` beyond it.

    Value and slope are continuous at the joint; the output is clamped so that one step of ``dt`` cannot
    overshoot the error (``|r| <= |e| / dt``).
    """
    if d_max <= 0.0:
        r = p * error
    elif p == 0.0:
        r = math.copysign(math.sqrt(2.0 * d_max * abs(error)), error)
    else:
        linear = d_max / (p * p)
        if abs(error) <= linear:
            r = p * error
        else:
            r = math.copysign(math.sqrt(2.0 * d_max * (abs(error) - 0.5 * linear)), error)
    if dt > 0.0:
        cap = abs(error) / dt
        r = min(max(r, -cap), cap)
    return r


@njit(cache=True)
def init(state, y, p) -> None:
    for j in range(state.shape[1]):
        state[P, j] = y[j]
        state[V, j] = 0.0
        state[A, j] = 0.0
        state[FF, j] = 0.0
        state[HELD, j] = y[j]


@njit(cache=True, inline="always")
def axis_limits(p, j: int) -> tuple[float, float, float, float]:
    """``(v_hi, v_lo, a_max, j_max)`` of axis ``j``: the scalars ``VMAX, AMAX, JMAX`` (``v_lo = -VMAX``), or the
    per-axis blocks after them (module docstring)."""
    m = (p.shape[0] - N_PARAMS) // 4
    if m == 0:
        return p[VMAX], -p[VMAX], p[AMAX], p[JMAX]
    i = N_PARAMS + (j if m > 1 else 0)
    return p[i], p[i + m], p[i + 2 * m], p[i + 3 * m]


@njit(cache=True)
def step(state, y, dt: float, p) -> None:
    tau = p[FF_TAU]
    for j in range(state.shape[1]):
        vhi, vlo, amax, jmax = axis_limits(p, j)
        kpv = 0.5 * jmax / amax  # the outer loop at half the inner one's gain and acceleration (stable cascade)
        kpa = jmax / amax
        if tau > 0.0:  # velocity feedforward: backward difference of the samples, first-order low pass
            raw = (y[j] - state[HELD, j]) / dt
            state[FF, j] += (1.0 - math.exp(-dt / tau)) * (raw - state[FF, j])
        pos, vel, acc = state[P, j], state[V, j], state[A, j]
        pos += vel * dt + 0.5 * acc * dt * dt  # the internal target moves on first
        vel += acc * dt
        v_ff = min(max(state[FF, j], vlo), vhi)
        v_corr = min(max(sqrt_controller(y[j] - pos, kpv, 0.5 * amax, dt), vlo), vhi)
        v_target = min(max(v_corr + v_ff, vlo), vhi)
        a_corr = min(max(sqrt_controller(v_target - vel, kpa, jmax, dt), -amax), amax)
        acc += min(max(a_corr - acc, -jmax * dt), jmax * dt)  # jerk slew
        state[P, j] = pos
        state[V, j] = vel
        state[A, j] = acc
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
