"""The comparison loop: every method, tuned the same way, on every scenario and seed; no special cases.

For each (scenario, seed) — one task of the task engine (:mod:`refshaper.experiments.tasks`, local processes or
Dask), which builds its scenario itself — and each method: :func:`refshaper.compare.tuning.tune` chooses the
parameters on the training twin with the limits as constraints, the tuned estimator runs through its *streaming*
face on the scenario (the wall time per sample is measured there, after a short warm-up that triggers compilation),
:func:`score` computes the metrics, and on the paper's scenarios the method's ``(x, dx, ddx)`` flies the paper's
law (37) on the full UAV model (1) (:func:`fly`).
"""

from __future__ import annotations


import math
import os
import time
from dataclasses import dataclass, field, replace
from typing import Any
from collections.abc import Callable, Iterable

import numpy as np

from ..vehicles.closed_loop import simulate_reference
from ..output.dataframes import frame
from ..errors import RefshaperError
from ..contract import Estimator
from ..experiments import progress
from ..experiments.tasks import TaskError, run_tasks
from ..limits import exceedances, rate
from ..vehicles.multicopter import MulticopterModel
from ..vehicles.multicopter import fly as simulate_multicopter
from ..contract.series import Series
from . import METHODS, error_metrics
from .scenarios import NOISY_SCENARIOS, Scenario, build
from .tuning import Tuned, objective, tune
from ..methods.tracker.timed import stamp_period

__all__ = ["MethodResult", "METRIC_COLUMNS", "FLIGHT_COLUMNS", "score", "fly", "fly_multicopter", "stream_timed", "compare",
           "compare_tasks", "FLIGHT_FROM", "to_dataframe", "units_per_method"]

#: Metric columns of ``results.csv``, in order.
METRIC_COLUMNS = (
    "rmse_x", "rmse_dx", "rmse_ddx", "max_err_x", "max_err_dx", "max_err_ddx", "lag_dx_s", "corner_overshoot",
    "v_violations", "v_worst_excess", "a_violations", "a_worst_excess", "j_violations", "j_worst_excess",
    "roughness", "noise_ddx_std", "us_per_sample", "train_objective", "eval_objective", "limits_ok_train",
)
#: The closed-loop columns (the paper's scenarios): the control (2) of the law (37) on model (1).
FLIGHT_COLUMNS = ("u_std", "u_peak", "u_peak_over_U", "u_rate_peak_over_U_bar", "path_rms_m", "path_max_m",
                  "flight_completed")
#: The closed loop starts here (s): every method has left its own start-up by then, and the plant starts on the
#: method's reference state at this time (the aircraft of (1) cannot start at rest, as the estimators do).
FLIGHT_FROM = 2.0


@dataclass
class MethodResult:
    """One method on one scenario and seed: the metrics, the parameters chosen, the estimates."""

    scenario: str
    method: str
    metrics: dict[str, float]
    params: dict[str, Any] = field(default_factory=dict)
    series: Series | None = None
    note: str = ""
    seed: int = 0
    #: Wall time of this method's phases, s: ``tuning`` (the candidates on the training twin), ``evaluation`` (the
    #: streaming run and the metrics), ``flight`` (the closed loop, when flown).
    seconds: dict[str, float] = field(default_factory=dict)

    def to_dataframe(self):
        """The method's estimates on the scenario as a :class:`pandas.DataFrame`: ``scenario``, ``seed``, ``method``,
        then the columns of :meth:`refshaper.Series.to_dataframe` (``docs/data.md``); empty without estimates."""
        df = self.series.to_dataframe() if self.series is not None else frame({"t": np.empty(0)})
        df.insert(0, "method", self.method)
        df.insert(0, "seed", self.seed)
        df.insert(0, "scenario", self.scenario)
        return df


def to_dataframe(results: Iterable[MethodResult]):
    """The metrics of :func:`compare` as a :class:`pandas.DataFrame`, one row per (scenario, seed, method): the
    columns of ``results.csv`` (:data:`METRIC_COLUMNS`, :data:`FLIGHT_COLUMNS`, ``docs/data.md``), the parameters
    as a dict and the note."""
    results = list(results)
    return frame({
        "scenario": [r.scenario for r in results],
        "seed": [r.seed for r in results],
        "method": [r.method for r in results],
        **{c: [float(r.metrics.get(c, math.nan)) for r in results] for c in METRIC_COLUMNS + FLIGHT_COLUMNS},
        "params": [dict(r.params) for r in results],
        "note": [r.note for r in results],
    })


def stream_timed(est: Estimator, t: np.ndarray, signal: np.ndarray, *, warmup: int = 5,
                 stamps: np.ndarray | None = None) -> tuple[Series, float]:
    """Run the streaming face over the whole signal; return the estimates and the seconds per sample.

    A separate warm-up stream over the first ``warmup`` samples triggers any compilation first. ``stamps`` (when
    each sample was measured, :attr:`Scenario.stamps`): passed as ``measured_at`` to an estimator that takes them
    (``takes_stamps``, its :meth:`timed_stream`), the others get the samples alone.
    """
    timed = stamps is not None and getattr(est, "takes_stamps", False)
    stamp = np.asarray(t if stamps is None else stamps, dtype=np.float64)
    make = (lambda: est.timed_stream(sample_period=stamp_period(stamp))) if timed else est.stream  # type: ignore[attr-defined]
    kw = (lambda k: {"t": float(t[k]), "measured_at": float(stamp[k])}) if timed else (lambda k: {"t": float(t[k])})
    w = make()
    for k in range(min(warmup, t.size)):
        w.update(signal[k], **kw(k))
    st = make()
    rows: list[tuple[Any, ...]] = []  # (x, dx, ddx) per sample: a stream gives the same ones (or None) every sample
    t0 = time.perf_counter()
    for k in range(t.size):
        rows.append(st.update(signal[k], **kw(k)))
    elapsed = time.perf_counter() - t0
    stack = lambda i: None if rows[0][i] is None else np.vstack([r[i] for r in rows])  # noqa: E731
    series = Series(t=t, x=stack(0), dx=stack(1), ddx=stack(2), method=est.name)
    return series, elapsed / t.size


def _over(est: np.ndarray | None, hi, lo, mask: np.ndarray) -> tuple[int, float]:
    """Samples of ``est`` outside its limits and the worst excess (:func:`refshaper.limits.exceedances`); (0, NaN)
    for a method with no such estimate."""
    if est is None:
        return 0, math.nan
    n_over, worst, _ = exceedances(est, hi, lo, mask=mask)
    return n_over, worst


def score(series: Series, sc: Scenario) -> dict[str, float]:
    """Every metric of :data:`METRIC_COLUMNS` except timing and tuning, on the scored samples.

    The limit violations are counted by the one limits checker, :mod:`refshaper.limits`, against the scenario's
    limits (:attr:`Scenario.limits`): samples whose velocity, acceleration or jerk (:func:`refshaper.limits.rate`
    of ``ddx``) break them on some axis.
    """
    m = sc.mask
    assert sc.limits is not None  # Scenario.__post_init__ fills it in
    v_lo, v_hi, acc, jerk_max = sc.limits.per_axis(sc.signal.shape[1])
    out = {
        "rmse_x": error_metrics.rmse(series.x, sc.x, m),
        "rmse_dx": error_metrics.rmse(series.dx, sc.dx, m),
        "rmse_ddx": error_metrics.rmse(series.ddx, sc.ddx, m),
        "max_err_x": error_metrics.max_error(series.x, sc.x, m),
        "max_err_dx": error_metrics.max_error(series.dx, sc.dx, m),
        "max_err_ddx": error_metrics.max_error(series.ddx, sc.ddx, m),
        "lag_dx_s": error_metrics.lag(sc.t, series.dx, sc.dx, mask=m),
        "corner_overshoot": error_metrics.corner_overshoot(sc.t, series.x, sc.x, [c for c in sc.corners if c >= sc.score_from]),
    }
    out["v_violations"], out["v_worst_excess"] = _over(series.dx, v_hi, v_lo, m)
    out["a_violations"], out["a_worst_excess"] = _over(series.ddx, acc, -acc, m)
    jerk = None if series.ddx is None else rate(series.ddx, sc.t)
    out["j_violations"], out["j_worst_excess"] = _over(jerk, jerk_max, -jerk_max, m)
    out["roughness"] = error_metrics.roughness(series.ddx, m)
    out["noise_ddx_std"] = error_metrics.noise_amplification(sc.t, series.ddx, sc.stretch)
    out["eval_objective"] = objective(series, sc)
    return out


def fly_multicopter(series: Series, sc: Scenario) -> dict[str, float]:
    """The method's reference flown by the point-mass multicopter (:mod:`refshaper.vehicles.multicopter`, PX4's gains and
    limits) from :data:`FLIGHT_FROM` on, for the missions. ``u`` is the specific thrust in g (the multicopter's
    overload), its peak against the model's largest thrust; there is no rate limit (NaN)."""
    nan = {c: math.nan for c in FLIGHT_COLUMNS}
    if series.x is None or series.dx is None or series.ddx is None or sc.signal.shape[1] != 3:
        return nan
    k0 = int(np.searchsorted(sc.t, FLIGHT_FROM))
    dt = float(np.median(np.diff(sc.t)))
    model = MulticopterModel()
    try:
        res = simulate_multicopter((series.x[k0:], series.dx[k0:], series.ddx[k0:]), dt, model)
    except RefshaperError:
        return {**nan, "flight_completed": 0.0}
    u = res.thrust / model.gravity
    dev = np.linalg.norm(res.position - sc.x[k0:k0 + res.t.size], axis=1)
    return {"u_std": float(np.sqrt(np.mean(np.var(u, axis=0)))), "u_peak": float(res.thrust_g.max()),
            "u_peak_over_U": float(res.thrust_g.max() / model.thrust_max), "u_rate_peak_over_U_bar": math.nan,
            "path_rms_m": float(np.sqrt(np.mean(dev ** 2))), "path_max_m": float(dev.max()),
            "flight_completed": 1.0}


def fly(series: Series, sc: Scenario) -> dict[str, float]:
    """The method's reference flown by the paper's law (37) on the full model (1) from :data:`FLIGHT_FROM` on.

    The plant starts on the method's own reference state then; the columns are the control's std and peak (l-inf
    over axes, against ``U``), the peak control rate (numpy.gradient) against ``U_bar``, and the RMS and largest
    Euclidean distance of the flown path from the true path, all from the start time on.
    """
    nan = {c: math.nan for c in FLIGHT_COLUMNS}
    if series.x is None or series.dx is None or series.ddx is None or sc.signal.shape[1] != 3:
        return nan
    k0 = int(np.searchsorted(sc.t, FLIGHT_FROM))
    dt = float(np.median(np.diff(sc.t)))
    try:
        loop = simulate_reference((series.x[k0:], series.dx[k0:], series.ddx[k0:]), dt, plant="full",
                                  on_exit="truncate")
    except RefshaperError:
        return {**nan, "flight_completed": 0.0}
    n = loop.t.size
    b = sc.bounds
    u = loop.u
    dev = np.linalg.norm(loop.y1 - sc.x[k0:k0 + n], axis=1)
    u_rate = np.abs(rate(u, loop.t)).max() if n > 2 else math.nan
    return {"u_std": float(np.sqrt(np.mean(np.var(u, axis=0)))), "u_peak": float(np.abs(u).max()),
            "u_peak_over_U": float(np.abs(u).max() / b.overload_max),
            "u_rate_peak_over_U_bar": float(u_rate / b.overload_rate_max),
            "path_rms_m": float(np.sqrt(np.mean(dev ** 2))), "path_max_m": float(dev.max()),
            "flight_completed": float(loop.info["completed"])}


def units_per_method(budget: int) -> int:
    """Units of progress of one method on one scenario: its ``budget`` candidates, and the evaluation."""
    return budget + 1


def _one(sc: Scenario, method: str, budget: int, seed: int, closed_loop: bool, keep_series: bool) -> MethodResult:
    with progress.share(units_per_method(budget)) as step:
        return _one_reported(sc, method, budget, seed, closed_loop, keep_series, step)


def _one_reported(sc: Scenario, method: str, budget: int, seed: int, closed_loop: bool, keep_series: bool,
                  step: Callable[[], None]) -> MethodResult:
    seconds: dict[str, float] = {}
    start = time.perf_counter()
    try:
        tuned: Tuned = tune(method, sc, budget=budget, seed=seed, on_candidate=step)
        seconds["tuning"] = time.perf_counter() - start
        start = time.perf_counter()
        series, per_sample = stream_timed(tuned.estimator, sc.t, sc.signal, stamps=sc.stamps)
    except (RefshaperError, ImportError) as exc:
        nan = {c: math.nan for c in METRIC_COLUMNS + FLIGHT_COLUMNS}
        return MethodResult(sc.name, method, nan, note=f"not run: {exc}", seed=sc.seed, seconds=seconds)
    series = replace(series, method=method)  # the comparison's name (generator_any, ruckig_ff, ...)
    row = score(series, sc)
    row["us_per_sample"] = per_sample * 1e6
    row["train_objective"] = tuned.objective
    row["limits_ok_train"] = float(tuned.limits_ok)
    seconds["evaluation"] = time.perf_counter() - start
    step()
    start = time.perf_counter()
    flight = fly_multicopter if sc.name.startswith("mission_") else fly
    row.update(flight(series, sc) if closed_loop else {c: math.nan for c in FLIGHT_COLUMNS})
    if closed_loop:
        seconds["flight"] = time.perf_counter() - start
    notes = []
    if tuned.failures:
        notes.append(f"{tuned.failures} of {tuned.evaluations} candidates could not be built")
    if not tuned.limits_ok:
        notes.append(f"every candidate broke a limit on the training twin ({tuned.discarded} of {tuned.evaluations})")
    return MethodResult(sc.name, method, {c: row[c] for c in METRIC_COLUMNS + FLIGHT_COLUMNS}, dict(tuned.params),
                        series if keep_series else None, "; ".join(notes), seed=sc.seed, seconds=seconds)


def compare(
    scenarios: Iterable[Scenario],
    *,
    methods: Iterable[str] = METHODS,
    budget: int = 30,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
    closed_loop: bool | None = None,
    keep_series: bool = True,
) -> list[MethodResult]:
    """Tune and score every method on every given scenario (in this process); a method that cannot run gets a
    note, not a crash. ``closed_loop`` (default: on the paper's scenarios, with :func:`fly`, and on the missions, with
    :func:`fly_multicopter`) adds the flight columns."""
    results = []
    for sc in scenarios:
        fly_it = sc.name.startswith(("paper_", "mission_")) if closed_loop is None else closed_loop
        for method in methods:
            if progress is not None:
                progress(f"{sc.name} (seed {sc.seed}): {method}")
            results.append(_one(sc, method, budget, seed, fly_it, keep_series))
    return results


def _task(task: tuple) -> list[MethodResult]:
    """One (scenario, seed) of :func:`compare_tasks`: build it here (nothing heavy is pickled), run every method."""
    name, seed, methods, budget, data, input_path, vehicle = task
    scenarios, _ = build(name, seed=seed, data=data, input_path=input_path, vehicle=vehicle)
    out = compare(scenarios, methods=methods, budget=budget, seed=seed, keep_series=seed == 0)
    for r in out:  # only the first seed keeps its time series (for the plots); the rest returns numbers
        if seed != 0:
            r.series = None
    return out


def compare_tasks(names: Iterable[str], *, seeds: int = 5, methods: Iterable[str] = METHODS, budget: int = 30,
                  data=None, input_path=None, vehicle=None, workers: int | None = None, scheduler=None,
                  progress: bool = False) -> list[MethodResult]:
    """Every (scenario, seed) on the task engine: noisy scenarios over ``seeds`` seeds (noise redrawn for the
    evaluation and the training twin alike), the others once. Results in (scenario, seed, method) order.

    ``progress`` shows a bar on stderr that counts candidates and evaluations (:func:`units_per_method` per method
    and task), with an ETA."""
    show_progress = progress
    methods = tuple(methods)
    pairs = [(name, s) for name in names for s in range(seeds if name in NOISY_SCENARIOS else 1)]
    n_workers = max(1, int(workers or os.cpu_count() or 1))
    # fewer (scenario, seed) pairs than workers (one --input record): one task per method, so that every core works;
    # the scenario is built once in this process and the forked workers inherit it (scenarios.from_csv)
    split = scheduler is None and len(pairs) < n_workers
    groups = [(m,) for m in methods] if split else [methods]
    tasks = [(name, s, group, budget, data, input_path, vehicle) for name, s in pairs for group in groups]
    units = [len(task[2]) * units_per_method(budget) for task in tasks]
    run = run_tasks(_task, tasks, workers=workers, scheduler=scheduler, progress=show_progress, desc="compare",
                    units=units, unit="candidate")
    out: list[MethodResult] = []
    for task, res in zip(tasks, run.results):
        if isinstance(res, TaskError):
            raise RefshaperError(f"comparison of {task[0]} (seed {task[1]}) failed: {res.message}")
        out += res
    return out
