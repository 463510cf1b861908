"""The stress test of the guarantees: many random (limits, input) runs through the kernels, every violation counted.

For each generator with a guarantee — the tracking generator (velocity, acceleration and jerk within
:class:`refshaper.Limits`, ``docs/tracker.md``) and the paper's generator with ``synthesize(...,
guarantee="any_input")`` gains (``||x2|| <= V_bar``, ``||dx2/dt|| <= 3 g U``, ``docs/k2_bar.md`` section 7) —
:func:`stress` draws random limits and random adversarial inputs (:mod:`refshaper.experiments._reliability_kernel`: steps,
white noise, 1 % outliers of 100 sigma, ramps beyond the limits, NaN bursts held by the NaN policy, jittered sample
times), runs each through the checking path of the compiled kernel on all cores (the production kernel with its
sub-step observer, :mod:`refshaper._kernels.step_observer`: every integration step is checked, and the velocity's
extremum inside it), and keeps per run the worst ratio of each guaranteed quantity to its limit. A run violates a
bound when the ratio exceeds ``1 + LIMIT_RTOL`` (rounding). The tracker's runs cover its limit modes (one symmetric
axis; a vertical axis with its own climb and descent speeds; three axes with limits of their own; a horizontal pair
under one Euclidean norm and a vertical axis, where the velocity, acceleration and jerk ratios are the norms'; four
axes with angle axes, ``wrap_axes``), initial states at rest, anywhere in its admitted set (``S``, or ``S_2`` for the
pair, less the admission's rounding margin) and on that set's boundary, the fading, the bank and the adapted
predictors (the band rule, the declared lag, the follower, the time-optimal law), the timed face (late samples, held samples, ``advance``) and limits changed in flight
(``set_limits``: the kernel's ``enter_limits``, the steps checked against the new limits from the entry into their
set on). The runs are tabulated per input kind and regrouped per limit mode, initial class, predictor, face and
schedule (``StressResult.by_mode``, with the runs of each row in ``StressResult.counts``).

The limits of the paper's generator come from a pool of random bounds synthesised once (``synthesize`` costs about
10 ms; each pool entry meets many inputs); the tracker's are drawn per run (its design is closed-form).
``benchmarks/stress_limits.py`` runs 10^6 runs and writes ``docs/reliability.md``; the test suite runs 1500.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from . import _reliability_kernel as _loops
from ..methods.generator.bounds import Bounds
from ..errors import BoundsError
from ..methods.generator.generator import kernel_code
from ..limits import LIMIT_RTOL, Limits
from ..methods.tracker import JERK_SCALE, SNAP_SCALE, design
from ..methods.generator.synthesis import any_input_step, synthesize

#: The declared lag of every other bank run of the tracker's stress test (s; its table at 0.01 s, docs/tracker.md 4).
STRESS_LAG = 0.05

__all__ = ["StressResult", "stress", "INPUT_KINDS"]

INPUT_KINDS = ("steps", "noise", "outliers", "fast_ramp", "nan_bursts", "jittered")
#: The tracker's limit modes: one axis with ``v_lo = -v_hi``; one vertical axis (climb ``v_hi`` and descent ``-v_lo``
#: drawn apart); three axes, each with limits of their own, the last a vertical one (``Limits`` with per-axis tuples);
#: three axes, the first two under one Euclidean norm (``horizontal_norm="euclid"``), the last vertical; four axes
#: with angle axes (``wrap_axes``): x, y, z and a heading, half the runs with x, y under the norm (z vertical), the
#: others per axis with x an angle too.
LIMIT_MODES = ("symmetric", "vertical", "per_axis", "euclid", "angles")
INITIAL_STATES = ("rest", "inside S", "boundary of S")
#: The other groupings of the same runs in the tables: the predictor, the face, whether the limits change.
PREDICTORS = ("fading, order 3", "fading, order 4", "bank, order 3", "bank, order 4", "bank + lag",
              "bank + follower", "adaptive, order 3", "adaptive, order 4", "bank + time-optimal law")
FACES = ("step", "timed")
SCHEDULES = ("limits fixed", "limits changed")
#: Per run, the probability of the timed face (lag 0 only: the timed faces refuse a lag) and of limits changes.
P_TIMED, P_CHANGE = 0.25, 0.3


@dataclass(frozen=True)
class StressResult:
    """Per method: the runs, and per input kind the violations of each bound and the worst ratio."""

    n_runs: int
    n_samples: int
    seconds: dict[str, float]
    table: dict[str, dict[str, dict[str, tuple[int, float]]]]  # method -> kind -> quantity -> (violations, worst)
    notes: tuple[str, ...] = field(default_factory=tuple)
    #: method -> row ("mode: ..." / "initial: ..." / "predictor: ..." / "face: ..." / "limits ...") -> quantity ->
    #: (violations, worst), the same runs regrouped
    by_mode: dict[str, dict[str, dict[str, tuple[int, float]]]] = field(default_factory=dict)
    #: method -> figures of the step-level check: "substeps" checked, "h_ratio" the largest h / h_max,
    #: "inside_worse" the runs whose worst velocity inside the samples exceeds the worst at the samples; the tracker
    #: also the limits changes applied / refused, the axes sent landing / still landing, the timed runs, advances
    #: and held samples
    steps: dict[str, dict[str, float]] = field(default_factory=dict)
    #: method -> row of ``by_mode`` -> its runs
    counts: dict[str, dict[str, int]] = field(default_factory=dict)

    def violations(self, method: str | None = None) -> int:
        return sum(v for m, per in self.table.items() if method in (None, m)
                   for q in per.values() for v, _ in q.values())

    def worst(self, method: str, quantity: str) -> float:
        return max(q[quantity][1] for q in self.table[method].values())


def _loguniform(rng, lo, hi, n):
    return np.exp(rng.uniform(math.log(lo), math.log(hi), n))


def _axis_limits(rng, n_runs: int, vertical):
    """(n_runs, 4) limits (v_lo, v_hi, a_max, j_max); where ``vertical`` the descent is drawn apart from the climb."""
    v_hi = _loguniform(rng, 0.3, 30.0, n_runs)
    v_down = np.where(vertical, _loguniform(rng, 0.3, 30.0, n_runs), v_hi)
    acc = _loguniform(rng, 0.1, 30.0, n_runs)
    jerk = _loguniform(rng, 0.1, 300.0, n_runs)
    return np.column_stack([-v_down, v_hi, acc, jerk])


def _mode_limits(rng, modes, hnorms):
    """(n_runs, MAX_AXES, 4) limits of each run's mode: axis 0 vertical in the mode ``vertical``, axis 2 always (the
    z of three or four axes), the horizontal pair sharing axis 0's under the norm."""
    n_runs = len(modes)
    lim = np.empty((n_runs, _loops.MAX_AXES, 4))
    lim[:, 0] = _axis_limits(rng, n_runs, modes == 1)
    lim[:, 1] = _axis_limits(rng, n_runs, np.zeros(n_runs, bool))
    lim[:, 2] = _axis_limits(rng, n_runs, np.ones(n_runs, bool))
    lim[:, 3] = _axis_limits(rng, n_runs, np.zeros(n_runs, bool))
    pair = hnorms > 0.0
    lim[pair, 1] = lim[pair, 0]
    return lim


def _step(lim, n_axes, dts):
    """design()'s largest step for every axis: ``3 omega h <= 1`` with ``omega = 4 J / A``, and ``h <= dt``."""
    ratio = lim[:, :, 2] / lim[:, :, 3]
    used = np.arange(lim.shape[1])[None, :] < n_axes[:, None]
    return np.minimum(dts, np.min(np.where(used, ratio, np.inf), axis=1) / 12.0)


def _tracker_runs(rng, n_runs: int, n: int):
    """The per-run configuration of the tracker's runs: limits, ``cfg`` (columns ``_loops.C_*``), the limits changes,
    the bank's parameter vector; and the groupings of the tables (mode, initial class, predictor, face, schedule)."""
    modes = rng.integers(0, len(LIMIT_MODES), n_runs)
    angles = modes == 4
    pair_angles = angles & (rng.random(n_runs) < 0.5)
    hnorms = np.where((modes == 3) | pair_angles, 3.0, 0.0)  # the slot HNORM: 1 + the vertical axis (2)
    wraps = np.where(pair_angles, 8.0, np.where(angles, 9.0, 0.0))  # the heading (axis 3); per axis also x (axis 0)
    n_axes = np.select([angles, (modes == 2) | (modes == 3)], [4, 3], 1)
    limits = _mode_limits(rng, modes, hnorms)
    dts = rng.uniform(1e-3, 3e-2, n_runs)
    steps = _step(limits, n_axes, dts)
    orders = np.where(rng.random(n_runs) < 0.5, 3.0, 4.0)  # half the runs with each predictor order
    acc, jerk = limits[:, 0, 2], limits[:, 0, 3]
    qs = np.where(orders == 4.0, SNAP_SCALE * jerk ** 3 / acc, JERK_SCALE * jerk * acc)  # design()'s, axis 0
    inits = rng.integers(0, len(INITIAL_STATES), n_runs)
    bank = rng.random(n_runs) < 0.5
    lag = bank & (rng.random(n_runs) < 0.5)  # half the bank runs with the declared lag
    timed = ~lag & (rng.random(n_runs) < P_TIMED)
    adapt = ~bank & (rng.random(n_runs) < 0.5)  # half the other runs with the adapted predictor, half fading
    # the parameter vectors: the bank's (its table and lag table), the adapted predictor's of order 3 and of order 4
    p_base = np.stack([design(Limits(1.0, 1.0, 1.0), 0.01, predictor="bank", lag=STRESS_LAG).params()]
                      + [design(Limits(1.0, 1.0, 1.0), 0.01, predictor="adaptive", order=o).params() for o in (3, 4)])
    nch = np.where(rng.random(n_runs) < P_CHANGE, rng.integers(1, _loops.MAX_CHANGES + 1, n_runs), 0)
    changes = np.zeros((n_runs, _loops.MAX_CHANGES, _loops.N_CH))
    for c in range(_loops.MAX_CHANGES):
        lim_c = _mode_limits(rng, modes, hnorms)
        changes[:, c, _loops.CH_STEP] = _step(lim_c, n_axes, dts)
        changes[:, c, _loops.CH_LIM:] = lim_c.reshape(n_runs, -1)
    ks = np.sort(rng.integers(1, n, (n_runs, _loops.MAX_CHANGES)), axis=1)  # before these samples (distinct below)
    for c in range(1, _loops.MAX_CHANGES):
        ks[:, c] = np.maximum(ks[:, c], ks[:, c - 1] + 1)
    changes[:, :, _loops.CH_K] = ks
    cfg = np.zeros((n_runs, _loops.N_CFG))
    cfg[:, _loops.C_NA], cfg[:, _loops.C_DT], cfg[:, _loops.C_STEP] = n_axes, dts, steps
    cfg[:, _loops.C_Q], cfg[:, _loops.C_ORDER], cfg[:, _loops.C_INIT] = qs, orders, inits
    cfg[:, _loops.C_HNORM], cfg[:, _loops.C_WRAP], cfg[:, _loops.C_TIMED] = hnorms, wraps, timed
    cfg[:, _loops.C_BANK], cfg[:, _loops.C_LAG], cfg[:, _loops.C_NCH] = bank, np.where(lag, STRESS_LAG, 0.0), nch
    u_follow = rng.random(n_runs)
    follow = bank & (u_follow < 0.5)  # half the bank runs, with the lag or not, with the follower
    law = bank & (u_follow >= 0.75)  # a quarter, with the lag or not, with law="time_optimal" (the same draw)
    cfg[:, _loops.C_FOLLOW] = follow
    cfg[:, _loops.C_ADAPT] = adapt
    cfg[:, _loops.C_LAW] = law
    predictor = np.where(adapt, 6 + (orders == 4.0), np.where(law, 8, np.where(
        follow, 5, np.where(lag, 4, np.where(bank, 2, 0) + (orders == 4.0)))))
    groups = {"mode": (modes, LIMIT_MODES), "initial": (inits, INITIAL_STATES), "predictor": (predictor, PREDICTORS),
              "face": (timed.astype(int), FACES), "schedule": ((nch > 0).astype(int), SCHEDULES)}
    return limits, cfg, changes, p_base, groups


def _gain_pool(rng, size: int):
    rows: list[list[float]] = []
    v_max: list[float] = []
    a_max: list[float] = []
    tries = 0
    while len(rows) < size and tries < 20 * size:
        tries += 1
        v = float(_loguniform(rng, 0.3, 30.0, 1)[0])
        b = Bounds(v_max=v, overload_max=float(rng.uniform(0.03, 5.0)), overload_rate_max=float(rng.uniform(1.0, 1000.0)),
                   ref_speed_max=v * float(rng.uniform(0.05, 0.75)))
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                g = synthesize(b)
        except BoundsError:
            continue  # (33) unsolvable: nothing is promised for these limits
        h = min(1e-3, any_input_step(g))
        rows.append([g.m1, g.k1, g.m2, g.k2, h, float(kernel_code("euler", "linear"))])
        v_max.append(b.v_max)
        a_max.append(b.accel_max)
    return np.array(rows), np.array(v_max), np.array(a_max)


def stress(n_runs: int, *, seed: int = 0, n_samples: int = 400, methods=("tracker", "generator"),
           gain_pool: int = 1000, on_method_done: Callable[[str, int], object] | None = None) -> StressResult:
    """``n_runs`` random runs of ``n_samples`` samples per method (module docstring); all cores (numba threads).
    ``on_method_done(method, n_runs)``, when given, is called as each method's runs end (a progress bar's)."""
    rng = np.random.default_rng([seed, 29])
    kinds = rng.integers(0, _loops.N_KINDS, n_runs)
    seeds = rng.integers(0, 2**31 - 1, n_runs)
    dts_gen = rng.uniform(1e-3, 3e-2, n_runs)
    table: dict = {}
    seconds: dict = {}
    notes = []
    by_mode: dict = {}
    step_figures: dict = {}
    counts: dict = {}
    if "tracker" in methods:
        limits, cfg, changes, p_base, groups = _tracker_runs(rng, n_runs, n_samples)
        worst = np.empty((n_runs, _loops.N_WORST))
        t0 = time.perf_counter()
        _loops.stress_tracker(seeds, kinds, limits, cfg, changes, p_base, n_samples, worst)
        seconds["tracker"] = time.perf_counter() - t0
        if on_method_done is not None:
            on_method_done("tracker", n_runs)
        names = ("velocity", "acceleration", "jerk")
        table["tracker"] = _tabulate(kinds, INPUT_KINDS, worst, names)
        by_mode["tracker"] = {}
        counts["tracker"] = {}
        for g, (codes, labels) in groups.items():
            prefix = "" if g == "schedule" else f"{g}: "
            for k, v in _tabulate(codes, labels, worst, names).items():
                by_mode["tracker"][prefix + k] = v
                counts["tracker"][prefix + k] = int(np.sum(codes == labels.index(k)))
        step_figures["tracker"] = _step_figures(worst[:, _loops.W_NSTEP], worst[:, _loops.W_HRATIO],
                                                worst[:, _loops.W_V], worst[:, _loops.W_V_SAMPLE])
        for key, col in (("changes", _loops.W_CHANGED), ("refused", _loops.W_REFUSED), ("landed", _loops.W_LANDED),
                         ("still_landing", _loops.W_STILL), ("advances", _loops.W_ADV), ("held", _loops.W_HELD)):
            step_figures["tracker"][key] = float(np.sum(worst[:, col]))
        notes.append("the tracker: predictor order 3 or 4 with probability 1/2 each per run, the bank (with the band "
                     "rule; half of its runs with the declared lag of 0.05 s, half of them, with the lag or not, with the "
                     "follower follow='estimate', tabulated as 'bank + follower', a quarter, with the lag or not, with the "
                     "time-optimal velocity law law='time_optimal', tabulated as 'bank + time-optimal law') or, half each, the adapted predictor "
                     "(predictor='adaptive', of the run's order) or the fading gains, with "
                     "design()'s intensity for its limits (of axis 0) and design()'s step for every axis; the bank's "
                     "table and lag table are design()'s for Limits(1, 1, 1) at 10 ms in every run (not rescaled to "
                     "the run's limits and period: the guarantee does not depend on the estimate); "
                     f"the timed face in {P_TIMED:.0%} of the causal runs; limits changed 1-3 times in "
                     f"{P_CHANGE:.0%} of the runs, the landing's steps not observed (the guarantee holds from the "
                     "entry into the new S on); NaN bursts reach the kernel as NaN (held there, nan_policy 'hold')")
    if "generator" in methods:
        gains, v_max, a_max = _gain_pool(rng, gain_pool)
        idx = rng.integers(0, gains.shape[0], n_runs)
        worst = np.empty((n_runs, 5))
        t0 = time.perf_counter()
        _loops.stress_generator(seeds, kinds, idx, gains, v_max, a_max, dts_gen, n_samples, worst)
        seconds["generator"] = time.perf_counter() - t0
        if on_method_done is not None:
            on_method_done("generator", n_runs)
        table["generator"] = _tabulate(kinds, INPUT_KINDS, worst, ("speed (29)", "acceleration (31)"))
        step_figures["generator"] = _step_figures(worst[:, 2], worst[:, 3], worst[:, 0], worst[:, 4])
        notes.append(f"the paper's generator: {gains.shape[0]} random bound sets synthesised with guarantee='any_input' "
                     "(those where (33) has no solution are skipped: nothing is promised for them), Euler at the "
                     "any-input step (at most 1e-3 s), linear hold, random initial speed within V_bar, NaN bursts "
                     "held as its NanHold wrapper passes them on (its kernel has no NaN policy)")
    return StressResult(n_runs, n_samples, seconds, table, tuple(notes), by_mode, step_figures, counts)


def _step_figures(n_steps, h_ratio, v_steps, v_samples) -> dict[str, float]:
    return {"substeps": float(np.sum(n_steps)), "h_ratio": float(np.max(h_ratio)) if len(h_ratio) else 0.0,
            "inside_worse": float(np.sum(v_steps > v_samples)), "runs": float(len(n_steps))}


def _tabulate(kinds, labels, worst, names):
    out = {}
    for k, kind in enumerate(labels):
        m = kinds == k
        out[kind] = {q: (int(np.sum(worst[m, i] > 1.0 + LIMIT_RTOL)), float(worst[m, i].max()) if m.any() else 0.0)
                     for i, q in enumerate(names)}
    return out
