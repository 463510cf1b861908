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

from ..._kernels.contract import start_at_rest
from ..._kernels.faces import batch_face, stream_face
from ..._kernels.layout import Declaration

_s = Declaration("sqrt_shaper state")
P, V, A, FF, HELD = _s.rows(P="position", V="velocity", A="acceleration",
                            FF="the target's velocity estimate (feedforward)", HELD="the last sample")
N_STATE, STATE = _s.size, _s.done(globals())

_p = Declaration("sqrt_shaper parameters")
VMAX, AMAX, JMAX, FF_TAU = _p.rows(VMAX="velocity limit", AMAX="acceleration limit", JMAX="jerk limit",
                                   FF_TAU="time constant of the feedforward estimate, s")
N_PARAMS, PARAMS = _p.size, _p.done(globals())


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
    start_at_rest(state, y)  # P = y, V = A = FF = 0, HELD = y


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


run = batch_face(globals())
stream = stream_face(globals())


