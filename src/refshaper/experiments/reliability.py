"""The stress test of the guarantees: many random (limits, input) runs through the kernels, every violation counted.

For each generator with a guarantee — the tracking generator (velocity, acceleration and jerk within
:class:`refshaper.Limits`, ``docs/tracker.md``) and the paper's generator with ``synthesize(...,
guarantee="any_input")`` gains (``||x2|| <= V_bar``, ``||dx2/dt|| <= 3 g U``, ``docs/k2_bar.md`` section 7) —
:func:`stress` draws random limits and random adversarial inputs (:mod:`refshaper.experiments._reliability_kernel`: steps,
white noise, 1 % outliers of 100 sigma, ramps beyond the limits, NaN bursts held by the NaN policy, jittered sample
times), runs each through the compiled kernel on all cores, and keeps per run the worst ratio of each guaranteed
quantity to its limit. A run violates a bound when the ratio exceeds ``1 + LIMIT_RTOL`` (rounding).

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

__all__ = ["StressResult", "stress", "INPUT_KINDS"]

INPUT_KINDS = ("steps", "noise", "outliers", "fast_ramp", "nan_bursts", "jittered")


@dataclass(frozen=True)
class StressResult:
    """Per method: the runs, and per input kind the violations of each bound and the worst ratio."""

    n_runs: int
    n_samples: int
    seconds: dict[str, float]
    table: dict[str, dict[str, dict[str, tuple[int, float]]]]  # method -> kind -> quantity -> (violations, worst)
    notes: tuple[str, ...] = field(default_factory=tuple)

    def violations(self, method: str | None = None) -> int:
        return sum(v for m, per in self.table.items() if method in (None, m)
                   for q in per.values() for v, _ in q.values())

    def worst(self, method: str, quantity: str) -> float:
        return max(q[quantity][1] for q in self.table[method].values())


def _loguniform(rng, lo, hi, n):
    return np.exp(rng.uniform(math.log(lo), math.log(hi), n))


def _tracker_runs(rng, n_runs: int, n: int):
    v_hi = _loguniform(rng, 0.3, 30.0, n_runs)
    asym = rng.random(n_runs) < 1.0 / 3.0
    v_lo = -np.where(asym, v_hi * rng.uniform(0.1, 1.0, n_runs), v_hi)
    acc = _loguniform(rng, 0.1, 30.0, n_runs)
    jerk = _loguniform(rng, 0.1, 300.0, n_runs)
    dts = rng.uniform(1e-3, 3e-2, n_runs)
    steps = np.minimum(dts, acc / (12.0 * jerk))  # design(): 3 omega h <= 1 with omega = 4 J / A
    orders = np.where(rng.random(n_runs) < 0.5, 3.0, 4.0)  # half the runs with each predictor order
    qs = np.where(orders == 4.0, SNAP_SCALE * jerk ** 3 / acc, JERK_SCALE * jerk * acc)  # design()'s intensities
    limits = np.column_stack([v_lo, v_hi, acc, jerk])
    p_base = design(Limits(1.0, 1.0, 1.0), 0.01).params()
    return limits, dts, steps, qs, orders, p_base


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
    if "tracker" in methods:
        limits, dts, steps, qs, orders, p_base = _tracker_runs(rng, n_runs, n_samples)
        worst = np.empty((n_runs, 3))
        t0 = time.perf_counter()
        _loops.stress_tracker(seeds, kinds, limits, dts, steps, qs, orders, p_base, n_samples, worst)
        seconds["tracker"] = time.perf_counter() - t0
        if on_method_done is not None:
            on_method_done("tracker", n_runs)
        table["tracker"] = _tabulate(kinds, worst, ("velocity", "acceleration", "jerk"))
        notes.append("the tracker: predictor order 3 or 4 with probability 1/2 each per run, each with design()'s "
                     "intensity for its limits")
    if "generator" in methods:
        gains, v_max, a_max = _gain_pool(rng, gain_pool)
        idx = rng.integers(0, gains.shape[0], n_runs)
        worst = np.empty((n_runs, 2))
        t0 = time.perf_counter()
        _loops.stress_generator(seeds, kinds, idx, gains, v_max, a_max, dts_gen, n_samples, worst)
        seconds["generator"] = time.perf_counter() - t0
        if on_method_done is not None:
            on_method_done("generator", n_runs)
        table["generator"] = _tabulate(kinds, worst, ("speed (29)", "acceleration (31)"))
        notes.append(f"the paper's generator: {gains.shape[0]} random bound sets synthesised with guarantee='any_input' "
                     "(those where (33) has no solution are skipped: nothing is promised for them), Euler at the "
                     "any-input step (at most 1e-3 s), linear hold, random initial speed within V_bar")
    return StressResult(n_runs, n_samples, seconds, table, tuple(notes))


def _tabulate(kinds, worst, names):
    out = {}
    for k, kind in enumerate(INPUT_KINDS):
        m = kinds == k
        out[kind] = {q: (int(np.sum(worst[m, i] > 1.0 + LIMIT_RTOL)), float(worst[m, i].max()) if m.any() else 0.0)
                     for i, q in enumerate(names)}
    return out
