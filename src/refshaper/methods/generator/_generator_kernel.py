"""Kernel of the sigmoid generator (30)/(40): one axis is ``dx1/dt = x2``, ``dx2/dt = accel(x1, x2, chi)``.

State rows (``(N_STATE, n_axes)``): ``X1`` the smoothed reference, ``X2`` its speed, ``DX2`` its
acceleration at the last sample (the right side of the second block of (30) evaluated with that sample),
``HELD`` the last sample. Presets kept by :func:`init`: ``X1`` and ``X2`` (the caller sets the initial state
(28), by default ``x1(0) = chi(0)``, ``x2(0) = 0.01``).

Parameters ``p``: ``M1, K1, M2, K2`` the gains, ``STEP`` the largest integration step, ``CODE`` the method
code of :mod:`.stepping` (scheme + input hold).

``DX2`` doubles as a cache: it is ``accel`` at the current state with the held sample, exactly the first
stage of the next step, so it is not evaluated twice (bitwise the same numbers, half the ``tanh`` calls at
one step per sample).
"""

from __future__ import annotations

import math

from numba import njit

from ..._kernels.contract import record
from ..._kernels.faces import stream_face
from ..._kernels.layout import Declaration
from ..._kernels.step_observer import observe_euler_step
from ..._kernels.stepping import hold_points, substeps

_s = Declaration("generator state")
X1, X2, DX2, HELD = _s.rows(X1="the smoothed reference x1 (preset: x1(0))", X2="its speed x2 (preset: x2(0))",
                            DX2="its acceleration at the last sample", HELD="the last sample")
N_STATE, STATE = _s.size, _s.done(globals())  # STATE.names: the discrete states of interop

_p = Declaration("generator parameters")
M1, K1, M2, K2, STEP, CODE = _p.rows(M1="gain m1", K1="gain k1", M2="gain m2", K2="gain k2",
                                     STEP="the largest integration step, s",
                                     CODE="the method code of stepping (scheme + input hold)")
N_PARAMS, PARAMS = _p.size, _p.done(globals())


@njit(cache=True, inline="always", _nrt=False)
def accel(x1: float, x2: float, chi: float, m1: float, k1: float, m2: float, k2: float) -> float:
    """Right side of the second block of (30)/(40) for one axis: the generated second derivative.

    ``-m2 sigma(k2 e2) - 0.5 m1 k1 (1 - sigma^2(k1 e1)) x2`` with ``e1 = x1 - chi``, ``e2 = x2 + m1 sigma(k1 e1)``
    (20) and ``sigma(x) = tanh(x / 2)``.
    """
    s1 = math.tanh(0.5 * k1 * (x1 - chi))
    s2 = math.tanh(0.5 * k2 * (x2 + m1 * s1))
    return -m2 * s2 - 0.5 * m1 * k1 * (1.0 - s1 * s1) * x2


@njit(cache=True, inline="always", _nrt=False)
def _explicit_step(x1: float, x2: float, a1: float, chi_mid: float, chi_end: float, m1: float, k1: float, m2: float,
                   k2: float, h: float, rk4: bool):
    """One explicit step of length ``h`` of one axis; ``a1 = accel`` at the step's start (the first stage).

    Euler uses only ``a1``; RK4 evaluates its middle stages at ``chi_mid`` and its last at ``chi_end``.
    """
    if not rk4:
        return x1 + h * x2, x2 + h * a1
    v2 = x2 + 0.5 * h * a1
    a2 = accel(x1 + 0.5 * h * x2, v2, chi_mid, m1, k1, m2, k2)
    v3 = x2 + 0.5 * h * a2
    a3 = accel(x1 + 0.5 * h * v2, v3, chi_mid, m1, k1, m2, k2)
    v4 = x2 + h * a3
    a4 = accel(x1 + h * v3, v4, chi_end, m1, k1, m2, k2)
    return (x1 + h / 6.0 * (x2 + 2.0 * v2 + 2.0 * v3 + v4),
            x2 + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4))


@njit(cache=True, inline="always", _nrt=False)
def _advance(state, y, n_sub: int, h: float, m1: float, k1: float, m2: float, k2: float, rk4: bool,
             linear: bool, obs, step_max: float) -> None:
    """Integrate every axis over ``n_sub`` steps of ``h`` from the held sample to ``y``, then evaluate ``DX2``.

    ``obs``: ``None`` (compiled away) or the observer of :mod:`refshaper._kernels.step_observer`, told of every sub-step (the velocity
    at its ends, the acceleration at its start, ``h / step_max``)."""
    for j in range(state.shape[1]):
        x1 = state[X1, j]
        x2 = state[X2, j]
        a = state[DX2, j]
        c = state[HELD, j]
        for i in range(n_sub):
            c0, cm, ce = hold_points(c, y[j], i, n_sub, linear)
            if i > 0:
                a = accel(x1, x2, c0, m1, k1, m2, k2)
            x2_start = x2
            x1, x2 = _explicit_step(x1, x2, a, cm, ce, m1, k1, m2, k2, h, rk4)
            observe_euler_step(obs, j, x2_start, a, x2, h, step_max)
        state[X1, j] = x1
        state[X2, j] = x2
        state[DX2, j] = accel(x1, x2, y[j], m1, k1, m2, k2)
        state[HELD, j] = y[j]


@njit(cache=True, _nrt=False)
def step(state, y, dt: float, p, obs=None) -> None:
    """Integrate every axis over ``dt`` from the held sample to ``y`` (sub-steps and hold of :mod:`.stepping`).

    ``obs`` (the checking path, :mod:`refshaper._kernels.step_observer`): omitted in production, where it compiles to nothing."""
    code = int(p[CODE])
    n_sub, h = substeps(dt, p[STEP])
    _advance(state, y, n_sub, h, p[M1], p[K1], p[M2], p[K2], (code & 1) != 0, (code & 2) != 0, obs, p[STEP])


@njit(cache=True, _nrt=False)
def init(state, y, p) -> None:
    """Start at the first sample: ``X1``, ``X2`` preset by the caller; ``DX2`` evaluated there (no step)."""
    step(state, y, 0.0, p)


@njit(cache=True, _nrt=False)
def run(state, intervals, signal, p, out) -> None:
    # step() for every sample, with the parameters decoded once and the sub-step plan kept while the interval
    # does not change (the same numbers: substeps is a function of the interval alone)
    m1, k1, m2, k2, step_max = p[M1], p[K1], p[M2], p[K2], p[STEP]
    code = int(p[CODE])
    rk4, linear = (code & 1) != 0, (code & 2) != 0
    last, n_sub, h = -1.0, 0, 0.0
    for k in range(signal.shape[0]):
        dt = 0.0 if k == 0 else intervals[k]
        if dt != last:
            n_sub, h = substeps(dt, step_max)
            last = dt
        _advance(state, signal[k], n_sub, h, m1, k1, m2, k2, rk4, linear, None, step_max)
        record(out, k, state)


stream = stream_face(globals(), nrt=False)


@njit(cache=True, _nrt=False)
def run_observed(state, intervals, signal, p, out, obs) -> None:
    """:func:`run` through the checking path: :func:`step` per sample with the observer ``obs`` of
    :mod:`refshaper._kernels.step_observer` (the same numbers as :func:`run`: its sub-step plan is a function of the
    interval alone)."""
    for k in range(signal.shape[0]):
        step(state, signal[k], 0.0 if k == 0 else intervals[k], p, obs)
        record(out, k, state)
