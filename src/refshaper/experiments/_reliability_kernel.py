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
from ..methods.tracker import _timed_kernel as tms
from ..methods.tracker import _tracker_kernel as trk
from ..methods.tracker import _tracker_layout as trl
from ..methods.tracker._angles_kernel import TWO_PI
from ..methods.tracker._limits_change_kernel import enter_limits
from ..methods.tracker._norm_filter_kernel import NORM_MARGIN, admitted_norm, in_group, stop_term
from ..methods.tracker._safety_filter_kernel import EPS, admitted, start_margin, v_stop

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
#: sample-level velocity ratio (the old check, kept to show what it misses); the limits changes applied, refused
#: (the horizontal state outside the new ``S_2``: ``set_limits`` refuses them) and the axes they sent landing
#: (``REC``), the axes still landing at the end; the timed face's advances and held samples.
W_V, W_A, W_J, W_NSTEP, W_HRATIO, W_V_SAMPLE, W_CHANGED, W_REFUSED, W_LANDED, W_STILL, W_ADV, W_HELD = range(12)
N_WORST = 12
#: Initial states: at rest (one in ten exactly on a velocity limit), anywhere in the admitted set (``S``, or
#: ``S_2`` for the horizontal pair), on its boundary (braking ends on a velocity limit, less the admission's rounding
#: margin, :func:`refshaper.methods.tracker._safety_filter_kernel.admitted`).
INIT_REST, INIT_INSIDE, INIT_BOUNDARY = 0, 1, 2
#: Columns of ``cfg`` (tracker, one row per run): axes, sample period, largest step, predictor intensity and order,
#: initial class, the slots HNORM and WRAP, 1 for the timed face, the bank, its declared lag (s), the limits changes,
#: 1 for the follower (``follow="estimate"``, the slot FOLLOW), 1 for the adapted predictor (``predictor="adaptive"``),
#: 1 for the time-optimal velocity law (``law="time_optimal"``, the slot LAW).
C_NA, C_DT, C_STEP, C_Q, C_ORDER, C_INIT, C_HNORM, C_WRAP, C_TIMED, C_BANK, C_LAG, C_NCH, C_FOLLOW, C_ADAPT, C_LAW = \
    range(15)
N_CFG = 15
#: At most this many axes (x, y, z and a heading) and limits changes per run; ``changes[r, c]`` = (the sample
#: before which the limits change, the new largest step, the new limits (v_lo, v_hi, a_max, j_max) of each axis).
MAX_AXES, MAX_CHANGES = 4, 3
CH_K, CH_STEP, CH_LIM = 0, 1, 2
N_CH = CH_LIM + 4 * MAX_AXES


@njit(cache=True)
def _initial_state(vlo: float, vhi: float, amax: float, jmax: float, hmax: float, how: int):
    """``(v0, a0)`` admitted as an initial state (``safety_filter.admissible``, the kernel's :func:`admitted`): at
    rest with a random velocity (one in ten on a limit: at rest the admission has no margin), uniform over ``S``
    (rejection from the box), or on its boundary (``a0`` random, ``v0`` where braking from it ends on a limit, moved
    inward by the admission's margin and then by ulps until admitted)."""
    if how == INIT_REST:
        u = np.random.random()
        return (vhi if u < 0.05 else vlo if u < 0.1 else np.random.uniform(vlo, vhi)), 0.0
    for _ in range(1000):
        v = np.random.uniform(vlo, vhi)
        a = np.random.uniform(-amax, amax)
        if how == INIT_BOUNDARY:
            d = v_stop(0.0, a, jmax, hmax)  # the braking overshoot of a (signed)
            m = start_margin(a, vlo, vhi, jmax, hmax)
            v = vhi - d - m if a > 0.0 else vlo - d + m
            if not (vlo <= v <= vhi):
                continue
            for _ in range(64):
                if admitted(v, a, vlo, vhi, amax, jmax, hmax):
                    break
                v = np.nextafter(v, vlo if a > 0.0 else vhi)
        if admitted(v, a, vlo, vhi, amax, jmax, hmax):
            return v, a
    return np.random.uniform(vlo, vhi), 0.0


@njit(cache=True)
def _initial_norm(vmax: float, amax: float, jmax: float, hmax: float, how: int):
    """``(vx, vy, ax, ay)`` admitted for the horizontal pair (``norm_filter.admissible_norm``, the kernel's
    :func:`admitted_norm`): at rest with a random velocity in the disc, anywhere in ``S_2`` (``|b|`` uniform in
    ``[0, V]``), or on its boundary (``|b| = V`` less the admission's margin, then inward by a relative ulp at a time
    until admitted)."""
    q = np.random.uniform(0.0, 2.0 * math.pi)
    if how == INIT_REST:
        r = vmax * math.sqrt(np.random.random())
        return r * math.cos(q), r * math.sin(q), 0.0, 0.0
    na = np.random.uniform(0.0, amax)
    qa = np.random.uniform(0.0, 2.0 * math.pi)
    v, a = np.empty(2), np.empty(2)
    a[0], a[1] = na * math.cos(qa), na * math.sin(qa)
    d = stop_term(na, jmax, hmax) / na if na > 0.0 else 0.0
    m = NORM_MARGIN * EPS * vmax * (na / (jmax * hmax) + 2.0) if na > 0.0 else 0.0
    r = vmax - m if how == INIT_BOUNDARY else vmax * math.sqrt(np.random.random())
    v[0], v[1] = r * math.cos(q) - d * a[0], r * math.sin(q) - d * a[1]
    for _ in range(200):
        if admitted_norm(v, a, vmax, amax, jmax, hmax):
            return v[0], v[1], a[0], a[1]
        for i in range(2):
            v[i] *= 1.0 - 2.2e-16
            a[i] *= 1.0 - 2.2e-16
    return r * math.cos(q) * 0.5, r * math.sin(q) * 0.5, 0.0, 0.0


@njit(cache=True)
def _start_obs(obs, state, na: int, hn: float, wm: int) -> None:
    """The observer reset, the current state counted (its velocity, |a| and, for the pair, their norms)."""
    so.reset(obs)
    for i in range(na):
        v = state[trl.V, i]
        obs[i, so.O_VMAX], obs[i, so.O_VMIN], obs[i, so.O_AABS] = v, v, abs(state[trl.A, i])
    if hn > 0.0:
        for i in range(na):
            if in_group(i, hn, wm):
                obs[i, so.O_HVMAX] = math.hypot(state[trl.V, 0], state[trl.V, 1])
                obs[i, so.O_HAMAX] = math.hypot(state[trl.A, 0], state[trl.A, 1])


@njit(cache=True)
def _fold(obs, state, na: int, hn: float, w) -> None:
    """The observer's figures as ratios to the limits in the state's rows (those they were observed under), into
    ``w`` (worst velocity, acceleration, jerk ratios, sub-steps, ``h / HMAX``)."""
    for i in range(na):
        hi, lo = obs[i, so.O_VMAX], obs[i, so.O_VMIN]
        if obs[i, so.O_NSTEP] == 0.0 and hi == -math.inf and lo == math.inf:
            continue  # not observed (landing into new limits since the last change)
        w[0] = max(w[0], hi / state[trl.VHI, i], lo / state[trl.VLO, i])
        if not (math.isfinite(hi) and math.isfinite(lo) and math.isfinite(obs[i, so.O_AABS])):
            w[0] = math.inf
        w[1] = max(w[1], obs[i, so.O_AABS] / state[trl.AMAX, i])
        w[2] = max(w[2], obs[i, so.O_JABS] / state[trl.JMAX, i])
        w[3] += obs[i, so.O_NSTEP]
        w[4] = max(w[4], obs[i, so.O_HRATIO])
    if hn > 0.0:  # the norms of the horizontal pair, axes 0 and 1 (the per-axis ratios above are within them)
        w[0] = max(w[0], obs[0, so.O_HVMAX] / state[trl.VHI, 0])
        if not math.isfinite(obs[0, so.O_HVMAX]):
            w[0] = math.inf
        w[1] = max(w[1], obs[0, so.O_HAMAX] / state[trl.AMAX, 0])
        w[2] = max(w[2], obs[0, so.O_HJMAX] / state[trl.JMAX, 0])


@njit(cache=True, parallel=True)
def stress_tracker(seeds, kinds, limits, cfg, changes, p_base, n: int, worst) -> None:
    """Run ``len(seeds)`` tracker runs of ``n`` samples through the checking path of its kernel; run ``r`` as
    ``cfg[r]`` says (columns ``C_*``): ``na`` axes, axis ``i`` the limits ``limits[r, i]`` = (v_lo, v_hi, a_max,
    j_max), sample period, largest step, predictor order and intensity; the bank (``p_base[0]``'s table, with its
    law bandwidth from the estimate's noise, the band rule) and its declared lag, the adapted predictor
    (``C_ADAPT``: ``p_base[1]`` for order 3, ``p_base[2]`` for order 4, its grid and prior), or the fading gains; initial state of
    its class (:func:`_initial_state`, :func:`_initial_norm`), NaN bursts as NaN. ``C_HNORM`` (the slot ``HNORM``,
    0 per axis; else axes 0 and 1 under one Euclidean norm, ``limits[r, 0]``, the vertical axis ``C_HNORM - 1``),
    ``C_WRAP`` (the angle axes' mask: their samples wrapped to ``(-pi, pi]``, as a heading arrives). ``C_TIMED``:
    the timed face (:func:`refshaper.methods.tracker._timed_kernel.timed_step`, as ``Tracker.update(t=,
    measured_at=)`` and ``advance`` call it): each sample measured up to two periods before it is used, one in five
    a held copy (no new measurement), and before three in ten of them an ``advance`` to a time between samples; the
    bank's members at the measurement interval (the slot ``BRDT``, as the timed face sets it:
    :mod:`refshaper.methods.tracker.rate`).
    ``changes[r, :C_NCH]``: the limits change before those samples (``set_limits``: the kernel's
    :func:`refshaper.methods.tracker._limits_change_kernel.enter_limits`; refused where the horizontal state is
    outside the new ``S_2``, as ``set_limits`` refuses it), the steps observed against the limits in force, the
    landing's steps (``REC``) not (the guarantee holds from the entry into the new ``S``, ``docs/tracker.md`` s. 2).
    ``worst[r]`` receives the columns ``W_*``: over every sub-step of every axis ``v / v_hi`` or ``v / v_lo`` (with
    the extremum inside each step), ``|a| / a_max``, ``|j| / j_max`` (the pair's norms over the norm), the
    sub-steps, ``h / HMAX``, the velocity ratio at the samples only, and the counts of the changes and timed calls."""
    for r in prange(seeds.shape[0]):
        np.random.seed(seeds[r])
        na = int(cfg[r, C_NA])
        dt = cfg[r, C_DT]
        hn, wm = cfg[r, C_HNORM], int(cfg[r, C_WRAP])
        x = np.empty((n, na))
        iv = np.empty(n)
        col = np.empty(n)
        for i in range(na):
            draw_input(kinds[r], n, limits[r, i, 1], dt, col, iv, True)
            if (wm >> i) & 1:  # an angle: the samples in (-pi, pi], as a heading arrives
                for k in range(n):
                    col[k] = col[k] - TWO_PI * math.floor(col[k] / TWO_PI + 0.5)
            x[:, i] = col
        if kinds[r] == JITTERED:  # one time base for every axis
            np.random.seed(seeds[r] + 1)
            for k in range(1, n):
                iv[k] = dt * np.random.uniform(0.2, 3.0)
        adapt = cfg[r, C_ADAPT] > 0.0
        p = p_base[1 + int(cfg[r, C_ORDER] == 4.0)].copy() if adapt else p_base[0].copy()
        p[trl.HMAX] = cfg[r, C_STEP]
        p[trl.Q] = cfg[r, C_Q]
        p[trl.ORDER] = cfg[r, C_ORDER]
        p[trl.BANK] = 1.0 if adapt else cfg[r, C_BANK]
        p[trl.BAND] = p[trl.BANK]  # the law's bandwidth from the estimate's noise: the bank's (and the adapted one's)
        p[trl.LAG] = cfg[r, C_LAG]
        p[trl.FOLLOW] = cfg[r, C_FOLLOW]
        p[trl.LAW] = cfg[r, C_LAW]
        p[trl.HNORM] = hn
        p[trl.WRAP] = wm
        state = np.zeros((trl.N_STATE, na))
        for i in range(na):
            vlo, vhi, amax, jmax = limits[r, i, 0], limits[r, i, 1], limits[r, i, 2], limits[r, i, 3]
            state[trl.P, i] = x[0, i]
            state[trl.V, i], state[trl.A, i] = _initial_state(vlo, vhi, amax, jmax, p[trl.HMAX], int(cfg[r, C_INIT]))
            state[trl.VLO, i], state[trl.VHI, i], state[trl.AMAX, i], state[trl.JMAX, i] = vlo, vhi, amax, jmax
        if hn > 0.0:
            vx, vy, ax, ay = _initial_norm(limits[r, 0, 1], limits[r, 0, 2], limits[r, 0, 3], p[trl.HMAX],
                                           int(cfg[r, C_INIT]))
            state[trl.V, 0], state[trl.V, 1], state[trl.A, 0], state[trl.A, 1] = vx, vy, ax, ay
        obs = np.empty((na, so.N_OBS))
        y = np.empty(na)
        y[:] = x[0]
        trk.init(state, y, p)
        _start_obs(obs, state, na, hn, wm)  # the initial state counts
        w = np.zeros(5)
        counts = np.zeros(N_WORST)
        timed = cfg[r, C_TIMED] > 0.0
        if timed:  # the bank's members at the measurement interval, as the timed face sets them (rate.py)
            p[trl.BRDT] = cfg[r, C_DT]
        own = np.empty((4, na))
        for i in range(na):
            for c in range(4):
                own[c, i] = state[trl.XR + c, i]
        t_prev = t_meas = 0.0
        lims = np.empty((4, na))
        gv, ga = np.empty(2), np.empty(2)
        nch, ci = int(cfg[r, C_NCH]), 0
        ws = 0.0
        for k in range(1, n):
            if ci < nch and int(changes[r, ci, CH_K]) == k:  # set_limits before this sample
                ci += 1
                ok = True
                if hn > 0.0:
                    for i in range(2):
                        gv[i], ga[i] = state[trl.V, i], state[trl.A, i]
                    ok = admitted_norm(gv, ga, changes[r, ci - 1, CH_LIM + 1], changes[r, ci - 1, CH_LIM + 2],
                                       changes[r, ci - 1, CH_LIM + 3], changes[r, ci - 1, CH_STEP])
                if not ok:
                    counts[W_REFUSED] += 1.0
                else:
                    _fold(obs, state, na, hn, w)  # the steps so far, against the limits they ran under
                    for i in range(na):
                        for c in range(4):
                            lims[c, i] = changes[r, ci - 1, CH_LIM + 4 * i + c]
                    enter_limits(state, p, lims, changes[r, ci - 1, CH_STEP])
                    counts[W_CHANGED] += 1.0
                    for i in range(na):
                        counts[W_LANDED] += state[trl.REC, i]
                    _start_obs(obs, state, na, hn, wm)
                    for i in range(na):  # a landing axis is not observed until it is in the new S
                        if state[trl.REC, i] > 0.0:
                            obs[i, so.O_VMAX], obs[i, so.O_VMIN], obs[i, so.O_AABS] = -math.inf, math.inf, -math.inf
            y[:] = x[k]
            if not timed:
                trk.step(state, y, iv[k], p, obs)
            else:  # the timed face: NaN held before the kernel, as TimedFaces does
                for i in range(na):
                    if not math.isfinite(y[i]):
                        y[i] = state[trl.HELD, i]
                t = t_prev + iv[k]
                if np.random.random() < 0.3:  # advance(ta) between the samples
                    ta = t_prev + np.random.uniform(0.1, 0.9) * iv[k]
                    tms.timed_step(state, y, 0.0, ta - t_meas, ta - t_prev, p, own, obs)
                    t_prev = ta
                    counts[W_ADV] += 1.0
                m = t - np.random.uniform(0.0, 2.0) * dt  # measured before it is used
                if np.random.random() < 0.2 or m <= t_meas + 1e-6 * dt:  # a held copy: no new measurement
                    tms.timed_step(state, y, 0.0, t - t_meas, t - t_prev, p, own, obs)
                    counts[W_HELD] += 1.0
                else:
                    tms.timed_step(state, y, m - t_meas, t - m, t - t_prev, p, own, obs)
                    t_meas = m
                t_prev = t
            for i in range(na):
                if state[trl.REC, i] > 0.0:
                    continue
                v = state[trl.V, i]
                ws = max(ws, v / state[trl.VHI, i] if v >= 0.0 else v / state[trl.VLO, i])
                if not (math.isfinite(v) and math.isfinite(state[trl.A, i])):
                    ws = math.inf
            if hn > 0.0:
                ws = max(ws, math.hypot(state[trl.V, 0], state[trl.V, 1]) / state[trl.VHI, 0])
        _fold(obs, state, na, hn, w)
        for i in range(na):
            counts[W_STILL] += state[trl.REC, i]
        worst[r, :] = counts
        worst[r, W_V], worst[r, W_A], worst[r, W_J] = w[0], w[1], w[2]
        worst[r, W_NSTEP], worst[r, W_HRATIO], worst[r, W_V_SAMPLE] = w[3], w[4], ws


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
