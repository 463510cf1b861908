"""The limits checked where the docs state them: at every integration step, through the kernels' checking path.

``docs/reliability.md`` (section 1) promises the tracker's limits "at every integration step (and between steps)".
A check of the samples sees the state after the last sub-step of each interval only, and the jerk of that last
sub-step only. :func:`tracker_run` runs the tracker's production kernel with the observer of
:mod:`refshaper._kernels.step_observer` (the same source, compiled with the observer; without it, it is compiled
away), feeding non-finite samples to the kernel as they are (its NaN policy "hold"), and :func:`assert_within`
checks what the observer saw: the velocity over every sub-step including the extremum inside it, the acceleration,
the jerk of every sub-step, and that no sub-step was longer than the largest step.
"""

from __future__ import annotations

import numpy as np

from refshaper._kernels import step_observer as so
from refshaper.methods.generator import _generator_kernel as G
from refshaper.contract.estimator import intervals_of
from refshaper.contract.nan_policy import forward_fill
from refshaper.limits import LIMIT_RTOL
from refshaper.methods.tracker import _tracker_kernel as K
from refshaper.methods.tracker import _tracker_layout as L


def tracker_run(est, t, x, *, v0=None, a0=None):
    """``est`` (a ``TrackingGenerator``) over ``(t, x)`` through the checking path; NaN passed to the kernel.

    Returns ``(out, obs)``: ``out`` (3, n, n_axes) the position, velocity and acceleration at the samples (the same
    numbers as ``est.run(t, x, nan_policy="hold")``), ``obs`` (n_axes, N_OBS) what the observer saw."""
    t = np.asarray(t, dtype=np.float64)
    x = np.asarray(x, dtype=np.float64).reshape(len(t), -1)
    state = est.initial_state(x[0])
    if v0 is not None:
        state[L.V] = v0
    if a0 is not None:
        state[L.A] = a0
    out = np.empty((3, x.shape[0], x.shape[1]))
    obs = so.fresh(x.shape[1])
    obs[:, so.O_VMAX] = obs[:, so.O_VMIN] = state[L.V]  # the initial state counts
    obs[:, so.O_AABS] = np.abs(state[L.A])
    K.run_observed(state, intervals_of(t), x, est.params(), out, obs)
    return out, obs


def assert_within(obs, limits, rtol: float = LIMIT_RTOL) -> None:
    """Every sub-step the observer saw kept ``limits`` (and was no longer than the largest step); with
    ``horizontal_norm="euclid"`` the horizontal norms too, and with per-axis limits no norm step was taken."""
    v_lo, v_hi, acc, jerk = limits.per_axis(obs.shape[0])
    assert np.all(obs[:, so.O_NSTEP] > 0), "no integration step was observed"
    assert np.all(obs[:, so.O_VMAX] <= v_hi * (1 + rtol)), ("velocity above v_hi", obs[:, so.O_VMAX], v_hi)
    assert np.all(obs[:, so.O_VMIN] >= v_lo * (1 + rtol)), ("velocity below v_lo", obs[:, so.O_VMIN], v_lo)
    assert np.all(obs[:, so.O_AABS] <= acc * (1 + rtol)), ("acceleration", obs[:, so.O_AABS], acc)
    assert np.all(obs[:, so.O_JABS] <= jerk * (1 + rtol)), ("jerk", obs[:, so.O_JABS], jerk)
    assert np.all(obs[:, so.O_HRATIO] <= 1.0), ("a step longer than h_max", obs[:, so.O_HRATIO] - 1.0)
    group = limits.horizontal_axes(obs.shape[0]) if limits.horizontal_norm == "euclid" else []
    if group:  # the Euclidean norms over every step (the velocity's largest norm inside the step included)
        k = group[0]
        assert np.all(obs[group, so.O_HVMAX] > -np.inf), "no norm step was observed"
        assert np.all(obs[group, so.O_HVMAX] <= v_hi[k] * (1 + rtol)), ("speed", obs[group, so.O_HVMAX], v_hi[k])
        assert np.all(obs[group, so.O_HAMAX] <= acc[k] * (1 + rtol)), ("|a|", obs[group, so.O_HAMAX], acc[k])
        assert np.all(obs[group, so.O_HJMAX] <= jerk[k] * (1 + rtol)), ("|j|", obs[group, so.O_HJMAX], jerk[k])
    else:
        assert np.all(obs[:, so.O_HVMAX] == -np.inf), "a norm step observed with per-axis limits"


def generator_run(gains, step, t, x):
    """The paper's generator (Euler, linear hold: ``SigmoidGenerator(gains, step=step, nan_policy="hold")``) over
    ``(t, x)`` through its kernel's checking path, non-finite samples held as that policy holds them. Returns
    ``(out, obs)`` as :func:`tracker_run`."""
    from refshaper.methods.generator.generator import _SigmoidCore  # the batch core of SigmoidGenerator (its kernel face)

    est = _SigmoidCore(gains, step=step)
    t = np.asarray(t, dtype=np.float64)
    x, _ = forward_fill(np.asarray(x, dtype=np.float64).reshape(len(t), -1))
    state = est.initial_state(x[0])
    out = np.empty((3, x.shape[0], x.shape[1]))
    obs = so.fresh(x.shape[1])
    obs[:, so.O_VMAX] = obs[:, so.O_VMIN] = state[G.X2]
    obs[:, so.O_AABS] = 0.0
    G.run_observed(state, intervals_of(t), x, est.params(), out, obs)
    return out, obs
