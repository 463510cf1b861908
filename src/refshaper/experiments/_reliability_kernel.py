"""Kernels of the stress test of the guarantees (:mod:`refshaper.experiments.reliability`): many random runs,
inputs drawn in the kernel, only the worst ratio of each guaranteed quantity to its limit kept per run.

Inputs (``draw_input``), one kind per run, from numba's per-thread generator seeded with the run's seed (so a run
does not depend on how runs are split across threads): random steps of up to 1000 times the speed limit times a
second, white noise of up to 100 times that, 1 % outliers of 100 sigma on a moving target, ramps at 3 to 10 times
the speed limit, NaN bursts (held, the NaN policy "hold"), and irregular, jittered sample times.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..methods.generator import _generator_kernel as gen
from ..methods.tracker import _tracker_kernel as trk
from ..methods.tracker import _tracker_layout as trl

STEPS, NOISE, OUTLIERS, FAST_RAMP, NAN_BURSTS, JITTERED = 0, 1, 2, 3, 4, 5
N_KINDS = 6


@njit(cache=True)
def draw_input(kind: int, n: int, scale: float, dt: float, x, iv) -> None:
    """Fill ``x`` (n,) and the intervals ``iv`` (n,) with an input of ``kind``; ``scale`` is the speed limit (m/s)."""
    iv[0] = 0.0
    for k in range(1, n):
        iv[k] = dt if kind != JITTERED else dt * np.random.uniform(0.2, 3.0)
    if kind == STEPS:
        level = 0.0
        for k in range(n):
            if np.random.random() < 0.02:
                level += np.random.uniform(-1000.0, 1000.0) * scale
            x[k] = level
    elif kind == NOISE:
        s = np.random.uniform(0.01, 100.0) * scale
        for k in range(n):
            x[k] = np.random.normal(0.0, s)
    elif kind == OUTLIERS:
        s = np.random.uniform(0.01, 1.0) * scale
        for k in range(n):
            x[k] = 0.3 * scale * k * dt + np.random.normal(0.0, s)
            if np.random.random() < 0.01:
                x[k] += 100.0 * s * (1.0 if np.random.random() < 0.5 else -1.0)
    elif kind == FAST_RAMP:
        speed = np.random.uniform(3.0, 10.0) * scale * (1.0 if np.random.random() < 0.5 else -1.0)
        for k in range(n):
            x[k] = speed * k * dt
    elif kind == NAN_BURSTS:
        level = 0.0
        for k in range(n):
            level += np.random.normal(0.0, 5.0 * scale * dt)
            x[k] = level + np.random.normal(0.0, 0.1 * scale)
        for _ in range(5):  # held at the last valid value (nan_policy "hold"): the value the kernel sees
            start = np.random.randint(1, n - 1)
            length = np.random.randint(1, 50)
            for k in range(start, min(n, start + length)):
                x[k] = x[start - 1]
    else:  # jittered times, steps and noise
        t = 0.0
        for k in range(n):
            t += iv[k]
            x[k] = np.random.normal(0.0, 10.0 * scale) + (100.0 * scale if k > n // 2 else 0.0)


@njit(cache=True, parallel=True)
def stress_tracker(seeds, kinds, limits, dts, steps, qs, orders, p_base, n: int, worst) -> None:
    """Run ``len(seeds)`` tracker runs of ``n`` samples on one axis: run ``r`` has limits ``limits[r]`` = (v_lo, v_hi,
    a_max, j_max), sample period ``dts[r]``, largest step ``steps[r]``, predictor order ``orders[r]`` (3 or 4) and its
    intensity ``qs[r]``; even runs use the bank predictor (the default design's table, ``p_base``), odd runs the
    fading gains.
    ``worst[r]`` receives the largest ``v / v_hi`` (or ``v / v_lo``), ``|a| / a_max``, ``|j| / j_max`` at every step."""
    for r in prange(seeds.shape[0]):
        np.random.seed(seeds[r])
        x = np.empty(n)
        iv = np.empty(n)
        draw_input(kinds[r], n, limits[r, 1], dts[r], x, iv)
        p = p_base.copy()
        p[trl.HMAX] = steps[r]
        p[trl.Q] = qs[r]
        p[trl.ORDER] = orders[r]
        p[trl.BANK] = 1.0 if r % 2 == 0 else 0.0  # the bank (the default, its table p_base's) or the fading gains
        state = np.zeros((trl.N_STATE, 1))
        state[trl.P, 0] = x[0]
        state[trl.V, 0] = np.random.uniform(limits[r, 0], limits[r, 1])  # any initial speed within the limits
        state[trl.VLO, 0], state[trl.VHI, 0], state[trl.AMAX, 0], state[trl.JMAX, 0] = (
            limits[r, 0], limits[r, 1], limits[r, 2], limits[r, 3])
        y = np.empty(1)
        y[0] = x[0]
        trk.init(state, y, p)
        wv = 0.0
        wa = 0.0
        wj = 0.0
        for k in range(1, n):
            y[0] = x[k]
            trk.step(state, y, iv[k], p)
            v = state[trl.V, 0]
            wv = max(wv, v / limits[r, 1] if v >= 0.0 else v / limits[r, 0])
            wa = max(wa, abs(state[trl.A, 0]) / limits[r, 2])
            wj = max(wj, abs(state[trl.JERK, 0]) / limits[r, 3])
            if not (math.isfinite(v) and math.isfinite(state[trl.A, 0])):
                wv = math.inf
        worst[r, 0] = wv
        worst[r, 1] = wa
        worst[r, 2] = wj


@njit(cache=True, parallel=True)
def stress_generator(seeds, kinds, gains_idx, gains, v_max, a_max, dts, n: int, worst) -> None:
    """Run ``len(seeds)`` runs of the paper's generator (Euler, steps ``gains[g, STEP]``) on one axis: run ``r`` uses the
    gains row ``gains_idx[r]`` (a kernel parameter vector) with limits ``v_max[g]``, ``a_max[g]``. ``worst[r]`` gets
    the largest ``|x2| / V_bar`` and ``|dx2| / (3 g U)`` over the samples (the step's end states)."""
    for r in prange(seeds.shape[0]):
        np.random.seed(seeds[r])
        g = gains_idx[r]
        x = np.empty(n)
        iv = np.empty(n)
        draw_input(kinds[r], n, v_max[g], dts[r], x, iv)
        p = gains[g].copy()
        state = np.empty((gen.N_STATE, 1))
        state[gen.X1, 0] = x[0]
        state[gen.X2, 0] = np.random.uniform(-1.0, 1.0) * v_max[g]  # any initial speed within the bound
        y = np.empty(1)
        y[0] = x[0]
        gen.init(state, y, p)
        wv = 0.0
        wa = 0.0
        for k in range(1, n):
            y[0] = x[k]
            gen.step(state, y, iv[k], p)
            wv = max(wv, abs(state[gen.X2, 0]) / v_max[g])
            wa = max(wa, abs(state[gen.DX2, 0]) / a_max[g])
            if not math.isfinite(state[gen.X2, 0]):
                wv = math.inf
        worst[r, 0] = wv
        worst[r, 1] = wa
