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
under one Euclidean norm and a vertical axis, where the velocity, acceleration and jerk ratios are the norms') and
initial states at rest, anywhere in its invariant set (``S``, or ``S_2`` for the pair) and on the set's boundary.

The limits of the paper's generator come from a pool of random bounds synthesised once (``synthesize`` costs about
10 ms; each pool entry meets many inputs); the tracker's are drawn per run (its design is closed-form).
``benchmarks/stress_limits.py`` runs 10^6 runs and writes ``docs/reliability.md``; the test suite runs 10^4.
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
#: drawn apart); three axes, each with limits of its own, the last a vertical one (``Limits`` with per-axis tuples);
#: three axes, the first two under one Euclidean norm (``horizontal_norm="euclid"``), the last vertical.
LIMIT_MODES = ("symmetric", "vertical", "per_axis", "euclid")
INITIAL_STATES = ("rest", "inside S", "boundary of S")


@dataclass(frozen=True)
class StressResult:
    """Per method: the runs, and per input kind the violations of each bound and the worst ratio."""

    n_runs: int
    n_samples: int
    seconds: dict[str, float]
    table: dict[str, dict[str, dict[str, tuple[int, float]]]]  # method -> kind -> quantity -> (violations, worst)
    notes: tuple[str, ...] = field(default_factory=tuple)
    #: method -> row ("mode: ..." / "initial: ...") -> quantity -> (violations, worst), the same runs regrouped
    by_mode: dict[str, dict[str, dict[str, tuple[int, float]]]] = field(default_factory=dict)
    #: method -> figures of the step-level check: "substeps" checked, "h_ratio" the largest h / h_max,
    #: "inside_worse" the runs whose worst velocity inside the samples exceeds the worst at the samples
    steps: dict[str, dict[str, float]] = field(default_factory=dict)

    def violations(self, method: str | None = None) -> int:
        return sum(v for m, per in self.table.items() if method in (None, m)
                   for q in per.values() for v, _ in q.values())

    def worst(self, method: str, quantity: str) -> float:
        return max(q[quantity][1] for q in self.table[method].values())


def _loguniform(rng, lo, hi, n):
    return np.exp(rng.uniform(math.log(lo), math.log(hi), n))


def _tracker_limits(rng, n_runs: int, mode):
    """(n_runs, 4) limits (v_lo, v_hi, a_max, j_max); ``mode`` 1 (vertical) draws the descent apart from the climb."""
    v_hi = _loguniform(rng, 0.3, 30.0, n_runs)
    v_down = np.where(mode == 1, _loguniform(rng, 0.3, 30.0, n_runs), v_hi)
    acc = _loguniform(rng, 0.1, 30.0, n_runs)
    jerk = _loguniform(rng, 0.1, 300.0, n_runs)
    return np.column_stack([-v_down, v_hi, acc, jerk])


def _tracker_runs(rng, n_runs: int, n: int):
    modes = rng.integers(0, len(LIMIT_MODES), n_runs)
    limits = np.empty((n_runs, 3, 4))
    limits[:, 0] = _tracker_limits(rng, n_runs, modes)
    limits[:, 1] = _tracker_limits(rng, n_runs, np.zeros(n_runs))
    limits[:, 2] = _tracker_limits(rng, n_runs, np.ones(n_runs))
    euclid = modes == 3
    limits[euclid, 1] = limits[euclid, 0]  # the horizontal pair shares its limits
    hnorms = np.where(euclid, 3.0, 0.0)  # the slot HNORM: 1 + the vertical axis
    n_axes = np.where((modes == 2) | euclid, 3, 1)
    dts = rng.uniform(1e-3, 3e-2, n_runs)
    ratio = np.where(n_axes == 3, np.min(limits[:, :, 2] / limits[:, :, 3], axis=1), limits[:, 0, 2] / limits[:, 0, 3])
    steps = np.minimum(dts, ratio / 12.0)  # design(): 3 omega h <= 1 with omega = 4 J / A, for every axis
    orders = np.where(rng.random(n_runs) < 0.5, 3.0, 4.0)  # half the runs with each predictor order
    acc, jerk = limits[:, 0, 2], limits[:, 0, 3]
    qs = np.where(orders == 4.0, SNAP_SCALE * jerk ** 3 / acc, JERK_SCALE * jerk * acc)  # design()'s, axis 0
    inits = rng.integers(0, len(INITIAL_STATES), n_runs)
    p_base = design(Limits(1.0, 1.0, 1.0), 0.01, predictor="bank", lag=STRESS_LAG).params()  # the bank's table
    return limits, n_axes, dts, steps, qs, orders, inits, modes, p_base, hnorms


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
    if "tracker" in methods:
        limits, n_axes, dts, steps, qs, orders, inits, modes, p_base, hnorms = _tracker_runs(rng, n_runs, n_samples)
        worst = np.empty((n_runs, _loops.N_WORST))
        t0 = time.perf_counter()
        _loops.stress_tracker(seeds, kinds, limits, n_axes, dts, steps, qs, orders, inits, p_base, n_samples, worst,
                              hnorms)
        seconds["tracker"] = time.perf_counter() - t0
        if on_method_done is not None:
            on_method_done("tracker", n_runs)
        names = ("velocity", "acceleration", "jerk")
        table["tracker"] = _tabulate(kinds, INPUT_KINDS, worst, names)
        by_mode["tracker"] = {**{f"mode: {k}": v for k, v in _tabulate(modes, LIMIT_MODES, worst, names).items()},
                              **{f"initial: {k}": v for k, v in _tabulate(inits, INITIAL_STATES, worst, names).items()}}
        step_figures["tracker"] = _step_figures(worst[:, _loops.W_NSTEP], worst[:, _loops.W_HRATIO],
                                                worst[:, _loops.W_V], worst[:, _loops.W_V_SAMPLE])
        notes.append("the tracker: predictor order 3 or 4 with probability 1/2 each per run, each with design()'s "
                     "intensity for its limits (of axis 0), design()'s step for every axis; NaN bursts reach the "
                     "kernel as NaN (held there, nan_policy 'hold')")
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
    return StressResult(n_runs, n_samples, seconds, table, tuple(notes), by_mode, step_figures)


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
