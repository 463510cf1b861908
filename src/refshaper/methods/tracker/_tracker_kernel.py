"""Kernel of the tracking generator: its faces ``init``, ``step``, ``run``, ``stream`` (the estimator contract) and
the batch loops with the jerk recorded or the caller's feedforward.

A chain of three integrators per axis, nested sigmoid corrective actions, an online predictor of the target and a
safety filter that keeps velocity, acceleration and jerk within limits. Per sample of interval ``dt``:

1. **prediction** (:mod:`._predictor_kernel`): the target's estimate ``XR .. XJ`` and the noise;
2. **tracking** (:mod:`._law_kernel`): the nested law over ``n`` equal steps ``h <= HMAX``;
3. **the guarantee** (:mod:`._safety_filter_kernel`): the safe jerk of each step, the exact advance.

:func:`step` runs the axes stage by stage (every axis' noise estimate, then their corrections, then
:func:`._law_kernel.integrate`), so that the processor overlaps the axes' chains; the numbers are those of axis by
axis, bit for bit. The method, its derivation and its guarantee are in :mod:`.tracker` and ``docs/tracker.md``;
the state rows and parameter slots are declared once in :mod:`._tracker_layout` (re-exported here, the contract's
``N_STATE``, ``HELD``, ``N_PARAMS``, ``STATE_NAMES``).
"""

from __future__ import annotations

import math

from numba import njit

from ..._kernels.contract import record
from ..._kernels.faces import batch_face, stream_face
from ._angles_kernel import is_angle, nearest_turn
from ._band_kernel import band
from ._lag_kernel import lag_estimate, lag_restore
from ._law_kernel import _cache, integrate
from ._predictor_kernel import _correct, _noise, estimate
from ._tracker_layout import (ASD, BAND, FF, GO, HELD, LAG, JERK, N_PARAMS, N_STATE, PARAMS, PM, PS, STATE, STATE_NAMES, V0, VSD,
                              WE, WMIX, WRAP, XA, XJ, XR, XSD, XV, C_DT, P, V)

__all__ = ["init", "step", "run", "stream", "run_feedforward", "run_with_jerk", "run_with_std", "run_observed",
           "run_range", "N_STATE", "N_PARAMS", "HELD", "STATE_NAMES", "STATE", "PARAMS", "EXTRA_ROWS"]

#: The rows :func:`run_with_std` records: the predictor's estimate, its standard deviations, the bank's bandwidth.
EXTRA_ROWS = (XR, XV, XA, XSD, VSD, ASD, WMIX, PM, PM + 1, PM + 2, PS, PS + 1, PS + 2)
N_EXTRA = len(EXTRA_ROWS)
_EXTRA = EXTRA_ROWS


@njit(cache=True, _nrt=False)
def measure(state, y, dt: float, p, lag: bool) -> None:
    """The predictor's part of a sample ``y`` at ``dt`` after the previous: every axis' noise estimate (an angle's
    sample moved by whole turns to the branch nearest the causal estimate ``XR``; with ``lag`` the causal estimate
    restored first), then every correction, then the lagged estimate the law follows (``lag``) and the law's
    bandwidth from the estimate's noise (:mod:`._band_kernel`). Shared by :func:`step` and the timed step."""
    st = state
    na = state.shape[1]
    _cache(st, dt, p)
    ff = p[FF] > 0.0
    wm = int(p[WRAP])
    for j in range(na):
        yj = y[j] if math.isfinite(y[j]) else st[HELD, j]
        if lag:  # the declared lag: the predictor runs on its causal estimate (:mod:`._lag_kernel`)
            lag_restore(st, j, dt)
        if wm != 0 and is_angle(j, wm) and math.isfinite(y[j]):  # an angle: the branch nearest the causal estimate
            yj = nearest_turn(yj, st[XR, j])
        st[HELD, j] = yj
        if ff:
            st[GO, j] = 1.0 if _noise(st, j, yj, dt, p) else 0.0
    if ff:
        for j in range(na):
            if st[GO, j] > 0.0:
                _correct(st, j, st[HELD, j], dt, p)
    if lag:  # ... and the law follows its estimate of t_k - lag
        for j in range(na):
            lag_estimate(st, j, p)
    if ff and p[BAND] > 0.0:  # the law's bandwidth from the estimate's noise (:mod:`._band_kernel`)
        for j in range(na):
            band(st, j, dt, p)


@njit(cache=True, _nrt=False)
def turn_position(state, p) -> None:
    """Angle axes (``p[WRAP]``): the position ``P`` by whole turns to the branch nearest the estimate the law
    follows (the short way, :mod:`._angles_kernel`)."""
    wm = int(p[WRAP])
    if wm != 0:
        for j in range(state.shape[1]):
            if is_angle(j, wm):
                state[P, j] = nearest_turn(state[P, j], state[XR, j])


@njit(cache=True, _nrt=False)
def step(state, y, dt: float, p, obs=None) -> None:
    """One sample ``y`` at ``dt`` after the previous: predict (or take the caller's feedforward), then track.

    The axes go stage by stage (the module docstring): :func:`measure` (every axis' noise estimate, then every
    correction), :func:`turn_position` for angle axes, then :func:`integrate` (``obs``: its observer, omitted in
    production)."""
    measure(state, y, dt, p, p[FF] > 0.0 and p[LAG] > 0.0)
    turn_position(state, p)
    integrate(state, dt, p, obs)


@njit(cache=True, _nrt=False)
def init(state, y, p) -> None:
    """Start at the first sample: ``P, V, A``, the limits rows and ``JERK = 0`` are presets; the estimator starts."""
    st = state
    for j in range(state.shape[1]):
        yj = y[j] if math.isfinite(y[j]) else st[P, j]
        st[HELD, j] = yj
        for i in range(XR, N_STATE):
            st[i, j] = 0.0
        st[WE, j] = math.inf
        st[V0, j] = st[V, j]
        st[C_DT, j] = math.nan
        if p[FF] > 0.0:
            estimate(st, j, yj, 0.0, p)
            if p[LAG] > 0.0:
                st[GO, j] = 0.0
                lag_estimate(st, j, p)
        else:
            st[XR, j] = yj


run = batch_face(globals(), nrt=False)
stream = stream_face(globals(), nrt=False)


@njit(cache=True, _nrt=False)
def run_feedforward(state, intervals, signal, velocity, acceleration, p, out, jerk, obs=None) -> None:
    """Batch loop with the caller's feedforward (a mission's planned speeds): ``p[FF] = 0``; the estimate of sample
    ``k`` is ``(signal[k], velocity[k], acceleration[k], 0)``. ``jerk[k]`` receives the last jerk applied; ``obs``:
    the observer of every step (the checking path), omitted in production."""
    for k in range(signal.shape[0]):
        if k == 0:
            init(state, signal[0], p)
        st = state
        for j in range(state.shape[1]):
            st[XR, j], st[XV, j], st[XA, j], st[XJ, j] = signal[k, j], velocity[k, j], acceleration[k, j], 0.0
            if k > 0:
                st[HELD, j] = signal[k, j]
        if k > 0:
            integrate(st, intervals[k], p, obs)
        for j in range(state.shape[1]):
            jerk[k, j] = st[JERK, j]
        record(out, k, state)


@njit(cache=True, _nrt=False)
def run_with_jerk(state, intervals, signal, p, out, jerk) -> None:
    """:func:`run` that also records the jerk applied over each interval (``jerk[k]``, the last step's)."""
    for k in range(signal.shape[0]):
        init(state, signal[0], p) if k == 0 else step(state, signal[k], intervals[k], p)
        record(out, k, state)
        for j in range(state.shape[1]):
            jerk[k, j] = state[JERK, j]


@njit(cache=True, _nrt=False)
def run_with_std(state, intervals, signal, p, out, jerk, extra) -> None:
    """:func:`run_with_jerk` that also records the predictor's estimate, its uncertainty and the bank's bandwidth:
    ``extra[0 .. 12, k]`` = ``XR, XV, XA, XSD, VSD, ASD, WMIX``, the primed posterior's ``PM``, ``PS`` after sample
    ``k`` (:data:`EXTRA_ROWS`)."""
    for k in range(signal.shape[0]):
        init(state, signal[0], p) if k == 0 else step(state, signal[k], intervals[k], p)
        record(out, k, state)
        for j in range(state.shape[1]):
            jerk[k, j] = state[JERK, j]
            for i in range(N_EXTRA):
                extra[i, k, j] = state[_EXTRA[i], j]


@njit(cache=True, _nrt=False)
def run_observed(state, intervals, signal, p, out, obs) -> None:
    """:func:`run` through the checking path: the same :func:`step`, with the observer ``obs`` of
    :mod:`refshaper._kernels.step_observer` told of every integration step (non-finite samples held by
    :func:`step` itself, the NaN policy "hold" inside the kernel)."""
    for k in range(signal.shape[0]):
        init(state, signal[0], p) if k == 0 else step(state, signal[k], intervals[k], p, obs)
        record(out, k, state)


@njit(cache=True, _nrt=False)
def run_range(state, intervals, signal, p, out, jerk, extra, k0: int, k1: int, obs=None) -> None:
    """:func:`run_with_std` over the samples ``k0 <= k < k1`` of ``signal`` (``k = 0`` starts the state): the
    segments of ``track(..., limits_schedule=)`` (:mod:`.limits_change`), the new limits written into the state
    between two of them; ``obs``: the step observer of the checking path, omitted in production."""
    for k in range(k0, k1):
        init(state, signal[0], p) if k == 0 else step(state, signal[k], intervals[k], p, obs)
        record(out, k, state)
        for j in range(state.shape[1]):
            jerk[k, j] = state[JERK, j]
            for i in range(N_EXTRA):
                extra[i, k, j] = state[_EXTRA[i], j]
