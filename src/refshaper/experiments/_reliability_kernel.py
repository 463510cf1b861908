"""Kernels of the stress test of the guarantees (:mod:`refshaper.experiments.reliability`): many random runs,
inputs drawn in the kernel, only the worst ratio of each guaranteed quantity to its limit kept per run.

The runs go through the checking path of the production kernels (the same source, with the observer of
:mod:`refshaper._kernels.step_observer`): every integration sub-step is checked, with the velocity's extremum inside a constant-jerk
step, not only the state at the samples (which is also kept, to show what a sample-level check misses).

Inputs (``draw_input``), one kind per run, from numba's per-thread generator seeded with the run's seed (so a run
does not depend on how runs are split across threads): random steps of up to 1000 times the speed limit times a
second, white noise of up to 100 times that, 1 % outliers of 100 sigma on a moving target, ramps at 3 to 10 times
the speed limit, NaN bursts, and irregular, jittered sample times. The NaN bursts reach the tracker's kernel as NaN
(it holds them itself, the NaN policy "hold"); the paper's generator, whose kernel has no NaN policy, gets them held
as its ``NanHold`` wrapper hands them on.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .._kernels import step_observer as so
from ..methods.generator import _generator_kernel as gen
from ..methods.tracker import _tracker_kernel as trk
from ..methods.tracker import _tracker_layout as trl
from ..methods.tracker._norm_filter_kernel import stop_term
from ..methods.tracker._safety_filter_kernel import v_stop

STEPS, NOISE, OUTLIERS, FAST_RAMP, NAN_BURSTS, JITTERED = 0, 1, 2, 3, 4, 5
N_KINDS = 6


@njit(cache=True)
def draw_input(kind: int, n: int, scale: float, dt: float, x, iv, raw_nan: bool = False) -> None:
    """Fill ``x`` (n,) and the intervals ``iv`` (n,) with an input of ``kind``; ``scale`` is the speed limit (m/s).

    ``raw_nan``: the NaN bursts are NaN (else held at the last valid sample, what a ``NanHold`` wrapper passes on)."""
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
        for _ in range(5):  # NaN, or held at the last valid value (nan_policy "hold")
            start = np.random.randint(1, n - 1)
            length = np.random.randint(1, 50)
            for k in range(start, min(n, start + length)):
                x[k] = math.nan if raw_nan else x[start - 1]
    else:  # jittered times, steps and noise
        t = 0.0
        for k in range(n):
            t += iv[k]
            x[k] = np.random.normal(0.0, 10.0 * scale) + (100.0 * scale if k > n // 2 else 0.0)



#: Columns of ``worst`` (tracker): the step-level worst ratios, the sub-steps checked, the largest ``h / HMAX``, the
#: sample-level velocity ratio (the old check, kept to show what it misses), and the initial state's class.
W_V, W_A, W_J, W_NSTEP, W_HRATIO, W_V_SAMPLE = 0, 1, 2, 3, 4, 5
N_WORST = 6
#: Initial states: at rest, anywhere in the admissible set ``S``, on its boundary (braking ends on a velocity limit).
INIT_REST, INIT_INSIDE, INIT_BOUNDARY = 0, 1, 2


@njit(cache=True)
def _initial_state(vlo: float, vhi: float, amax: float, jmax: float, hmax: float, how: int):
    """``(v0, a0)`` in the set ``S`` the tracker keeps invariant (``safety_filter.admissible``): at rest with a random
    velocity, uniform over ``S`` (rejection from the box), or on its boundary (``a0`` random, ``v0`` where braking from
    it ends on a limit, moved inward by ulps until admissible)."""
    if how == INIT_REST:
        return np.random.uniform(vlo, vhi), 0.0
    for _ in range(1000):
        v = np.random.uniform(vlo, vhi)
        a = np.random.uniform(-amax, amax)
        if how == INIT_BOUNDARY:
            d = v_stop(0.0, a, jmax, hmax)  # the braking overshoot of a (signed)
            v = vhi - d if a > 0.0 else vlo - d
            if not (vlo <= v <= vhi):
                continue
            for _ in range(64):
                vs = v_stop(v, a, jmax, hmax)
                if vlo <= vs <= vhi:
                    break
                v = np.nextafter(v, vlo if a > 0.0 else vhi)
        vs = v_stop(v, a, jmax, hmax)
        if vlo <= v <= vhi and vlo <= vs <= vhi:
            return v, a
    return np.random.uniform(vlo, vhi), 0.0


@njit(cache=True)
def _initial_norm(vmax: float, amax: float, jmax: float, hmax: float, how: int):
    """``(vx, vy, ax, ay)`` in the horizontal norm's set ``S_2`` (``norm_filter.admissible_norm``): at rest with a
    random velocity in the disc, anywhere in ``S_2`` (``|b|`` uniform in ``[0, V]``), or on its boundary (``|b| = V``,
    moved inward by a relative ulp at a time until admissible)."""
    q = np.random.uniform(0.0, 2.0 * math.pi)
    if how == INIT_REST:
        r = vmax * math.sqrt(np.random.random())
        return r * math.cos(q), r * math.sin(q), 0.0, 0.0
    na = np.random.uniform(0.0, amax)
    qa = np.random.uniform(0.0, 2.0 * math.pi)
    ax, ay = na * math.cos(qa), na * math.sin(qa)
    d = stop_term(na, jmax, hmax) / na if na > 0.0 else 0.0
    r = vmax if how == INIT_BOUNDARY else vmax * math.sqrt(np.random.random())
    vx, vy = r * math.cos(q) - d * ax, r * math.sin(q) - d * ay
    for _ in range(200):
        if math.hypot(vx + d * ax, vy + d * ay) <= vmax and math.hypot(vx, vy) <= vmax:
            return vx, vy, ax, ay
        vx *= 1.0 - 2.2e-16
        vy *= 1.0 - 2.2e-16
        ax *= 1.0 - 2.2e-16
        ay *= 1.0 - 2.2e-16
        na = math.hypot(ax, ay)
        d = stop_term(na, jmax, hmax) / na if na > 0.0 else 0.0
    return r * math.cos(q) * 0.5, r * math.sin(q) * 0.5, 0.0, 0.0


@njit(cache=True, parallel=True)
def stress_tracker(seeds, kinds, limits, n_axes, dts, steps, qs, orders, inits, p_base, n: int, worst,
                   hnorms) -> None:
    """Run ``len(seeds)`` tracker runs of ``n`` samples through the checking path of its kernel: run ``r`` has
    ``n_axes[r]`` axes (1, or 3 with limits of their own), axis ``i`` the limits ``limits[r, i]`` = (v_lo, v_hi,
    a_max, j_max), sample period ``dts[r]``, largest step ``steps[r]``, predictor order ``orders[r]`` (3 or 4) and its
    intensity ``qs[r]``; even runs use the bank predictor (the bank design's table, ``p_base``, with its law
    bandwidth from the estimate's noise) and every fourth run also its declared lag (``p_base``'s), odd runs the
    fading gains; initial state of class ``inits[r]`` (:func:`_initial_state`), NaN bursts as NaN. ``hnorms[r]``
    (the slot ``HNORM``: 0 per axis): 3 puts axes 0 and 1 (limits ``limits[r, 0]``) under one Euclidean norm, axis 2
    vertical (initial states :func:`_initial_norm`); their columns then hold the worst of the vertical axis' ratios
    and the norms' (``|v| / V`` over every step, the velocity's largest norm inside the step included).
    ``worst[r]`` receives the columns ``W_*`` over every sub-step of every axis: ``v / v_hi`` or ``v / v_lo`` (with
    the extremum inside each step), ``|a| / a_max``, ``|j| / j_max``, the sub-steps, ``h / HMAX``, and the velocity
    ratio at the samples only."""
    for r in prange(seeds.shape[0]):
        np.random.seed(seeds[r])
        na = n_axes[r]
        x = np.empty((n, na))
        iv = np.empty(n)
        col = np.empty(n)
        for i in range(na):
            draw_input(kinds[r], n, limits[r, i, 1], dts[r], col, iv, True)
            x[:, i] = col
        if kinds[r] == JITTERED:  # one time base for every axis
            np.random.seed(seeds[r] + 1)
            for k in range(1, n):
                iv[k] = dts[r] * np.random.uniform(0.2, 3.0)
        p = p_base.copy()
        p[trl.HMAX] = steps[r]
        p[trl.Q] = qs[r]
        p[trl.ORDER] = orders[r]
        p[trl.BANK] = 1.0 if r % 2 == 0 else 0.0  # the bank (its table p_base's) or the fading gains
        p[trl.BAND] = p[trl.BANK]  # the law's bandwidth from the estimate's noise: the bank's
        lag = p[trl.LAG]
        p[trl.LAG] = lag if r % 4 == 0 else 0.0  # every other bank run with the declared lag
        hn = hnorms[r]
        p[trl.HNORM] = hn
        state = np.zeros((trl.N_STATE, na))
        for i in range(na):
            vlo, vhi, amax, jmax = limits[r, i, 0], limits[r, i, 1], limits[r, i, 2], limits[r, i, 3]
            state[trl.P, i] = x[0, i]
            state[trl.V, i], state[trl.A, i] = _initial_state(vlo, vhi, amax, jmax, steps[r], inits[r])
            state[trl.VLO, i], state[trl.VHI, i], state[trl.AMAX, i], state[trl.JMAX, i] = vlo, vhi, amax, jmax
        if hn > 0.0:
            vx, vy, ax, ay = _initial_norm(limits[r, 0, 1], limits[r, 0, 2], limits[r, 0, 3], steps[r], inits[r])
            state[trl.V, 0], state[trl.V, 1], state[trl.A, 0], state[trl.A, 1] = vx, vy, ax, ay
        obs = np.empty((na, so.N_OBS))
        so.reset(obs)
        y = np.empty(na)
        y[:] = x[0]
        trk.init(state, y, p)
        ws = 0.0
        for i in range(na):  # the initial state counts
            v = state[trl.V, i]
            obs[i, so.O_VMAX], obs[i, so.O_VMIN], obs[i, so.O_AABS] = v, v, abs(state[trl.A, i])
        if hn > 0.0:
            for i in range(2):
                obs[i, so.O_HVMAX] = math.hypot(state[trl.V, 0], state[trl.V, 1])
                obs[i, so.O_HAMAX] = math.hypot(state[trl.A, 0], state[trl.A, 1])
        for k in range(1, n):
            y[:] = x[k]
            trk.step(state, y, iv[k], p, obs)
            for i in range(na):
                v = state[trl.V, i]
                ws = max(ws, v / limits[r, i, 1] if v >= 0.0 else v / limits[r, i, 0])
                if not (math.isfinite(v) and math.isfinite(state[trl.A, i])):
                    ws = math.inf
            if hn > 0.0:
                ws = max(ws, math.hypot(state[trl.V, 0], state[trl.V, 1]) / limits[r, 0, 1])
        wv = wa = wj = wh = 0.0
        ns = 0.0
        for i in range(na):
            hi, lo = obs[i, so.O_VMAX], obs[i, so.O_VMIN]
            wv = max(wv, hi / limits[r, i, 1], lo / limits[r, i, 0])
            if not (math.isfinite(hi) and math.isfinite(lo) and math.isfinite(obs[i, so.O_AABS])):
                wv = math.inf
            wa = max(wa, obs[i, so.O_AABS] / limits[r, i, 2])
            wj = max(wj, obs[i, so.O_JABS] / limits[r, i, 3])
            wh = max(wh, obs[i, so.O_HRATIO])
            ns += obs[i, so.O_NSTEP]
        if hn > 0.0:  # the norms of the horizontal pair (the per-axis ratios above are within them)
            wv = max(wv, obs[0, so.O_HVMAX] / limits[r, 0, 1])
            if not math.isfinite(obs[0, so.O_HVMAX]):
                wv = math.inf
            wa = max(wa, obs[0, so.O_HAMAX] / limits[r, 0, 2])
            wj = max(wj, obs[0, so.O_HJMAX] / limits[r, 0, 3])
        worst[r, W_V], worst[r, W_A], worst[r, W_J] = wv, wa, wj
        worst[r, W_NSTEP], worst[r, W_HRATIO], worst[r, W_V_SAMPLE] = ns, wh, ws


@njit(cache=True, parallel=True)
def stress_generator(seeds, kinds, gains_idx, gains, v_max, a_max, dts, n: int, worst) -> None:
    """Run ``len(seeds)`` runs of the paper's generator (Euler, steps ``gains[g, STEP]``) on one axis through the
    checking path of its kernel: run ``r`` uses the gains row ``gains_idx[r]`` (a kernel parameter vector) with limits
    ``v_max[g]``, ``a_max[g]``. ``worst[r]`` gets the largest ``|x2| / V_bar`` and ``|dx2| / (3 g U)`` over every
    Euler sub-step (the velocity at both ends, the slope of the step), the sub-steps, the largest ``h / STEP`` and the
    speed ratio at the samples only (columns ``W_V, W_A, W_NSTEP, W_HRATIO, W_V_SAMPLE`` less one: 0, 1, 2, 3, 4)."""
    for r in prange(seeds.shape[0]):
        np.random.seed(seeds[r])
        g = gains_idx[r]
        x = np.empty(n)
        iv = np.empty(n)
        draw_input(kinds[r], n, v_max[g], dts[r], x, iv, False)
        p = gains[g].copy()
        state = np.empty((gen.N_STATE, 1))
        state[gen.X1, 0] = x[0]
        state[gen.X2, 0] = np.random.uniform(-1.0, 1.0) * v_max[g]  # any initial speed within the bound
        obs = np.empty((1, so.N_OBS))
        so.reset(obs)
        y = np.empty(1)
        y[0] = x[0]
        gen.init(state, y, p)
        ws = abs(state[gen.X2, 0]) / v_max[g]
        for k in range(1, n):
            y[0] = x[k]
            gen.step(state, y, iv[k], p, obs)
            ws = max(ws, abs(state[gen.X2, 0]) / v_max[g])
            if not math.isfinite(state[gen.X2, 0]):
                ws = math.inf
        wv = max(obs[0, so.O_VMAX], -obs[0, so.O_VMIN]) / v_max[g]
        if not (math.isfinite(obs[0, so.O_VMAX]) and math.isfinite(obs[0, so.O_VMIN])):
            wv = math.inf
        worst[r, 0] = wv
        worst[r, 1] = obs[0, so.O_AABS] / a_max[g]
        worst[r, 2] = obs[0, so.O_NSTEP]
        worst[r, 3] = obs[0, so.O_HRATIO]
        worst[r, 4] = ws
