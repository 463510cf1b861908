"""Monte Carlo over seeds and grids over parameters for any experiment, with Table 2 indicators aggregated.

A sweep is the product ``grid points x seeds``; each pair is one :func:`refshaper.experiments.run_experiment`
call (a *task*) whose Table 2 indicators are kept. Tasks run on the task engine of :mod:`.tasks` (the one
``refshaper reproduce`` uses):

* embedded (default): on a process pool over all local cores, no set-up;
* on a Dask cluster: ``scheduler="tcp://host:8786"`` (or a ``dask.distributed.Client``), with the
  ``cluster`` extra installed.

A task depends only on its spec, its parameter values and its seed, so local and distributed sweeps give
the same numbers for the same seeds.

Parameters that can be swept (``PARAMETERS``): the generator gains ``gains.m1``, ``gains.k1``,
``gains.m2``, ``gains.k2``; the filters ``prefilter.cutoff`` / ``prefilter.time_constant`` and
``postfilter.cutoff`` / ``postfilter.time_constant`` (of an experiment that has that filter); the noise
``noise.variance`` (a constant variance, replacing the schedule) and ``noise.sample_period``.

Examples
--------
>>> grid = parse_grid(["gains.k1=1,1.5", "noise.variance=0.1"])
>>> grid
{'gains.k1': [1.0, 1.5], 'noise.variance': [0.1]}
>>> grid_points(grid)
[{'gains.k1': 1.0, 'noise.variance': 0.1}, {'gains.k1': 1.5, 'noise.variance': 0.1}]
"""

from __future__ import annotations

import csv
import itertools
import math
import os
from dataclasses import dataclass, field, replace
from operator import itemgetter
from collections.abc import Iterable, Mapping, Sequence, Sized
from typing import Any, cast

import numpy as np

from ..output.dataframes import pandas
from ..errors import InputError
from ..methods.lowpass.filters import FilterConstant
from ..methods.generator.gains import Gains
from . import lanes as _lanes
from .execute import check_fits, run_experiment
from .figures import plot_sweep
from .spec import ExperimentSpec, FilterSpec
from .tasks import TaskError, aggregate_seeds, call_guarded, run_tasks
from .progress import advance
from .progress import bar as progress_bar

__all__ = ["PARAMETERS", "INDICATORS", "SweepResult", "parse_grid", "grid_points", "apply_parameters", "run_task",
           "run_sweep", "summarise", "ENGINES", "LANES_PER_TASK", "PER_RUN_NS_PER_STEP", "check_size"]

#: ``run_sweep(engine=...)``: ``"auto"`` (the lanes when the experiment is in their class, else per run), ``"lanes"``
#: (refuse an experiment outside it), ``"per-run"`` (one :func:`run_experiment` per task, the spec's noise generator).
ENGINES = ("auto", "lanes", "per-run")
#: Runs per Dask task on the lanes engine (a task is a block of lanes).
LANES_PER_TASK = 128
#: CPU time per run and step of the per-run path (docs/benchmarks.md), for the size estimate.
PER_RUN_NS_PER_STEP = 800.0
#: Largest estimated wall time and share of the physical memory a sweep may need (:func:`check_size`).
MAX_HOURS = 24.0
MAX_MEMORY_SHARE = 0.5
_BYTES_PER_ROW = 3000  # a runs.csv row as a dict in memory, with its summary share

PARAMETERS = ("gains.m1", "gains.k1", "gains.m2", "gains.k2", "prefilter.cutoff", "prefilter.time_constant",
              "postfilter.cutoff", "postfilter.time_constant", "noise.variance", "noise.sample_period")

#: Table 2 indicators kept per run: ``<variable>_<indicator>`` (see refshaper.experiments.table2).
INDICATORS = ("e11_mean", "e11_std", "e11_max", "zeta11_mean", "zeta11_std", "zeta11_max", "zeta11_max_abs",
              "u1_mean", "u1_std", "u1_max")
_STATS = ("mean", "std", "q05", "q50", "q95")


# ----------------------------------------------------------------------------------------------------
# grids
# ----------------------------------------------------------------------------------------------------
def _values(name: str, text: str) -> list[float]:
    text = text.strip()
    try:
        if ":" in text:  # start:stop:count, both ends included
            a, b, n = text.split(":")
            count = int(n)
            if count < 1:
                raise ValueError
            vals = np.linspace(float(a), float(b), count).tolist()
        else:
            vals = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InputError(f"bad values for {name}: {text!r}; give a,b,c or start:stop:count") from None
    if not vals or not all(math.isfinite(v) for v in vals):
        raise InputError(f"bad values for {name}: {text!r}; give finite numbers")
    return vals


def parse_grid(items: Iterable[str]) -> dict[str, list[float]]:
    """Parse ``NAME=v1,v2,...`` or ``NAME=start:stop:count`` items into a grid (see ``PARAMETERS``)."""
    grid: dict[str, list[float]] = {}
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep:
            raise InputError(f"bad --param {item!r}: write NAME=v1,v2,... or NAME=start:stop:count")
        if name not in PARAMETERS:
            raise InputError(f"unknown parameter {name!r}: choose from {', '.join(PARAMETERS)}")
        if name in grid:
            raise InputError(f"parameter {name} given twice")
        grid[name] = _values(name, text)
    return grid


def grid_points(grid: Mapping[str, Sequence[float]] | None) -> list[dict[str, float]]:
    """All combinations of the grid's values (one empty point for no grid), first parameter slowest."""
    if not grid:
        return [{}]
    names = list(grid)
    return [dict(zip(names, combo)) for combo in itertools.product(*(grid[n] for n in names))]


def _filter(spec: ExperimentSpec, which: str, kind: str, value: float) -> ExperimentSpec:
    f: FilterSpec | None = getattr(spec, which)
    if f is None:
        raise InputError(f"{spec.name} has no {which}: {which}.{kind} cannot be swept on it")
    const = FilterConstant(**{kind: value})
    return spec.with_changes(**{which: FilterSpec(const, f.tau0)})


def apply_parameters(spec: ExperimentSpec, values: dict[str, float]) -> ExperimentSpec:
    """``spec`` with the swept parameters replaced (names from ``PARAMETERS``)."""
    for name, v in values.items():
        group, _, key = name.partition(".")
        if name not in PARAMETERS:
            raise InputError(f"unknown parameter {name!r}: choose from {', '.join(PARAMETERS)}")
        if group == "gains":
            g = spec.gains
            spec = spec.with_changes(gains=Gains(**{**{k: getattr(g, k) for k in ("m1", "k1", "m2", "k2")}, key: v}))
        elif group in ("prefilter", "postfilter"):
            spec = _filter(spec, group, key, v)
        else:
            if spec.noise is None:
                raise InputError(f"{spec.name} has no noise: {name} cannot be swept on it")
            if key == "variance":
                if not v >= 0:
                    raise InputError(f"noise.variance must be >= 0, got {v}")
                noise = replace(spec.noise, schedule=((0.0, v),))
            else:
                if not v > 0:
                    raise InputError(f"noise.sample_period must be > 0, got {v}")
                noise = replace(spec.noise, sample_period=v)
            spec = spec.with_changes(noise=noise)
    return spec


# ----------------------------------------------------------------------------------------------------
# one task
# ----------------------------------------------------------------------------------------------------
def _measure(task: tuple[ExperimentSpec, dict[str, float], int | None]) -> dict:
    """Table 2 indicators and the constraint verdict of one run (raises what the run raises)."""
    spec, values, seed = task
    m = run_experiment(apply_parameters(spec, values), seed).metrics
    out: dict = {}
    for k in INDICATORS:
        var, _, ind = k.partition("_")
        out[k] = float(m[var][ind])
    out["constraints_hold"] = bool(m["constraints"]["all_hold"])
    return out


def _row(values: dict[str, float], seed: int | None, outcome) -> dict:
    """The ``runs.csv`` row of one task: its parameters and seed, then its indicators (NaN and ``error`` if it
    failed)."""
    row: dict = {**values, "seed": seed}
    if isinstance(outcome, TaskError):  # a grid point outside what the loop can fly, an unstable step, ...
        row.update({k: math.nan for k in INDICATORS})
        row["constraints_hold"] = False
        row["error"] = str(outcome)
    else:
        row.update(outcome)
        row["error"] = ""
    return row


def _lanes_task(task: tuple) -> list[dict]:
    """One Dask task of the lanes engine: a block of seeds of one grid point, in this worker, one thread."""
    setup, values, seeds = task
    return _lane_rows(setup, values, seeds, threads=1)


def _lane_rows(setup, values: dict[str, float], seeds: list[int], *, threads: int | None) -> list[dict]:
    res = _lanes.lane_results(setup, _lanes.run_lanes(setup, seeds, threads=threads))
    rows = []
    for i, s in enumerate(seeds):
        row: dict = {**values, "seed": s}
        if res["ok"][i]:
            row.update({k: float(res[k][i]) for k in INDICATORS})
            row["constraints_hold"] = bool(res["constraints_hold"][i])
            row["error"] = ""
        else:
            row.update({k: math.nan for k in INDICATORS})
            row["constraints_hold"] = False
            row["error"] = (f"FlightModeError: the UAV left the flight mode (lanes; 'refshaper run {setup.experiment} "
                            f"--seed {s} --noise-generator philox' gives the time)")
        rows.append(row)
    return rows


def check_size(spec: ExperimentSpec, n_runs: int, *, engine: str, threads: int | None = None,
               distributed: bool = False) -> None:
    """Refuse (one-line :class:`InputError`) a sweep whose estimated wall time exceeds :data:`MAX_HOURS` (not
    checked on Dask, whose size is unknown here) or whose rows would need more than :data:`MAX_MEMORY_SHARE` of
    the physical memory; the message gives the estimates."""
    n_steps = int(round(spec.duration / spec.dt)) + 1
    workers = max(1, int(threads or _lanes.default_threads()))
    ns = _lanes.NS_PER_RUN_STEP if engine == "lanes" else PER_RUN_NS_PER_STEP
    hours = n_runs * n_steps * ns * 1e-9 / workers / 3600.0
    need = n_runs * _BYTES_PER_ROW
    try:
        have = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        have = 0
    too_long = not distributed and hours > MAX_HOURS
    too_big = have > 0 and need > MAX_MEMORY_SHARE * have
    if too_long or too_big:
        raise InputError(
            f"{n_runs} runs of {spec.name} are too many for one sweep: about {hours:.3g} h on {workers} "
            f"{engine} worker(s) ({ns:g} ns per run-step, {n_steps} steps) and {need / 1e9:.3g} GB of rows "
            f"(limits {MAX_HOURS:g} h and {MAX_MEMORY_SHARE * have / 1e9:.3g} GB); run it in parts with --seed-start")


def run_task(spec: ExperimentSpec, values: dict[str, float], seed: int | None) -> dict:
    """One run of ``spec`` with ``values`` applied: its Table 2 indicators (NaN and ``error`` if it failed)."""
    return _row(values, seed, call_guarded(_measure, (spec, values, seed)))


# ----------------------------------------------------------------------------------------------------
# results
# ----------------------------------------------------------------------------------------------------
def summarise(runs: list[dict], parameters: Sequence[str]) -> list[dict]:
    """Per grid point: runs, failures, and mean / std (ddof 1) / 5-50-95 % quantiles of each indicator
    (:func:`.tasks.aggregate_seeds`, failed runs excluded)."""
    groups: dict[tuple, list[dict]] = {}
    for r in runs:
        groups.setdefault(tuple(r[p] for p in parameters), []).append(r)
    out = []
    for key, rows in groups.items():
        agg = aggregate_seeds(rows, {k: itemgetter(k) for k in INDICATORS}, stats=_STATS)
        s: dict = {**dict(zip(parameters, key)), "runs": agg.runs, "failed": agg.failed,
                   "constraints_hold": sum(bool(r["constraints_hold"]) for r in agg.ok)}
        for k in INDICATORS:
            stats = agg.stats[k] or dict.fromkeys(_STATS, math.nan)
            for st, v in stats.items():
                s[f"{k}__{st}"] = v
        out.append(s)
    return out


@dataclass(frozen=True)
class SweepResult:
    """All runs of a sweep (one row per grid point and seed) and their summary per grid point."""

    experiment: str
    parameters: tuple[str, ...]
    runs: list[dict]
    summary: list[dict]
    info: dict = field(default_factory=dict)

    def write_csv(self, runs_path, summary_path) -> None:
        """``runs.csv`` (every run) and ``summary.csv`` (per grid point)."""
        for rows, path in ((self.runs, runs_path), (self.summary, summary_path)):
            if not rows:
                continue
            with open(path, "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=list(rows[0]))
                w.writeheader()
                w.writerows(rows)

    def to_dataframe(self, which: str = "runs"):
        """``runs`` (one row per grid point and seed) or ``summary`` (one per grid point) as a
        :class:`pandas.DataFrame`, the columns of ``runs.csv`` / ``summary.csv`` (``docs/data.md``)."""
        if which not in ("runs", "summary"):
            raise InputError(f"which must be 'runs' or 'summary', got {which!r}")
        rows = self.runs if which == "runs" else self.summary
        return pandas().DataFrame(rows)

    def plot(self, *, fig=None):
        """Draw the Table 2 indicators against the first swept parameter (:func:`.figures.plot_sweep`) on ``fig``
        (a new figure if None) and return it."""
        return plot_sweep(self, fig=fig)


# ----------------------------------------------------------------------------------------------------
# running
# ----------------------------------------------------------------------------------------------------
def run_sweep(spec: ExperimentSpec, *, seeds: Iterable[int | None] | None = None,
              grid: Mapping[str, Sequence[float]] | None = None,
              scheduler=None, workers: int | None = None, progress: bool = False, engine: str = "auto") -> SweepResult:
    """Run ``spec`` for every grid point and seed; aggregate the Table 2 indicators.

    Two engines give the runs (``info["engine"]`` says which ran, ``info["engine_note"]`` why):

    * ``"lanes"``: the Monte Carlo lanes (:mod:`.lanes`), many runs per compiled kernel call, threads over blocks of
      runs locally, a block of :data:`LANES_PER_TASK` runs per task on Dask; noise from the Philox stream of each
      seed (``info["noise_generator"] = "philox"``: row ``s`` is ``run_experiment(spec, s,
      noise_generator="philox")`` to ~1e-13, ``docs/lanes.md``);
    * ``"per-run"``: one :func:`run_experiment` per task with the spec's noise generator (numpy's by default).

    ``engine="auto"`` takes the lanes when every grid point is in their class (:func:`.lanes.unsupported`).

    Parameters
    ----------
    spec : ExperimentSpec
        E.g. ``refshaper.experiments.load_experiment("exp2")``.
    seeds : iterable of int, optional
        Noise seeds (default: the experiment's ``noise.seeds`` seeds from its ``noise.seed``; a
        noise-free experiment runs once per point).
    grid : dict, optional
        ``{parameter: [values]}`` (see ``PARAMETERS`` and :func:`parse_grid`).
    scheduler : str or dask.distributed.Client, optional
        Run on this Dask cluster instead of the local process pool.
    workers : int, optional
        Local processes (default: all cores). Ignored with ``scheduler``.
    progress : bool
        Show a progress bar on stderr.
    engine : {"auto", "lanes", "per-run"}
        See above. On the lanes ``workers`` is the number of threads (default: the CPUs this process may use).
    """
    if engine not in ENGINES:
        raise InputError(f"engine must be one of {', '.join(ENGINES)}, got {engine!r}")
    if not isinstance(spec, ExperimentSpec):
        raise InputError("spec must be a refshaper.experiments.ExperimentSpec (see load_experiment)")
    check_fits(spec)  # one run must fit in memory: refused before anything starts (the grid changes no size)
    if seeds is None:
        seeds = [None] if spec.noise is None else [spec.noise.seed + i for i in range(spec.noise.seeds)]
    points = grid_points(grid)
    specs = [apply_parameters(spec, p) for p in points]  # refuse a bad grid before starting any run
    reasons = [_lanes.unsupported(sp) for sp in specs]
    why = next((r for r in reasons if r is not None), None)
    if engine == "lanes" and why is not None:
        raise InputError(f"{spec.name} cannot run on the lanes engine: {why}")
    use_lanes = engine != "per-run" and why is None
    if hasattr(seeds, "__len__") and spec.noise is not None:
        check_size(spec, len(cast(Sized, seeds)) * len(points), engine="lanes" if use_lanes else "per-run", threads=workers,
                   distributed=scheduler is not None)
    seeds = [None if s is None else int(s) for s in seeds]
    if not seeds:
        raise InputError("no seeds to run")
    if spec.noise is None and len(seeds) > 1:
        seeds = seeds[:1]  # no noise: every seed gives the same run
    params = tuple(grid or ())
    if use_lanes:
        with progress_bar(len(points) * len(seeds), f"sweep {spec.name}", "run", progress and scheduler is None):
            return _run_lanes_sweep(spec, specs, points, seeds, params, scheduler=scheduler, workers=workers,
                                    progress=progress)
    tasks = [(spec, p, s) for p in points for s in seeds]
    done = run_tasks(_measure, tasks, workers=workers, scheduler=scheduler, progress=progress,
                     desc=f"sweep {spec.name}")
    runs = [_row(p, s, outcome) for (_, p, s), outcome in zip(tasks, done.results)]
    _refuse_if_every_run_failed(spec, runs)
    info = {"runner": done.runner, "workers": done.workers, "seeds": len(seeds), "points": len(points),
            "tasks": len(tasks), "failed": done.failed, "engine": "per-run",
            "engine_note": "forced (engine='per-run')" if engine == "per-run" else f"not in the lanes' class: {why}",
            "noise_generator": None if spec.noise is None else spec.noise.generator}
    return SweepResult(experiment=spec.name, parameters=params, runs=runs, summary=summarise(runs, params), info=info)


def _refuse_if_every_run_failed(spec: ExperimentSpec, runs: list[dict]) -> None:
    """Nothing to aggregate when every run failed: the experiment itself cannot run, say why (the first error)."""
    if runs and all(r["error"] for r in runs):
        where = spec.source or spec.name
        first = runs[0]["error"].replace(f"{where}: ", "", 1)
        raise InputError(f"{where}: every run of the sweep failed ({len(runs)} of {len(runs)}), the first with {first}")


def _run_lanes_sweep(spec, specs, points, seeds, params, *, scheduler, workers, progress: bool = False) -> SweepResult:
    """The lanes engine: per grid point one set-up, then all its seeds in one threaded call (locally) or in
    tasks of :data:`LANES_PER_TASK` seeds (Dask). A point whose set-up fails (an unstable step, ...) gives an error
    row per seed, as the per-run path does."""
    runs: list[dict] = []
    threads = max(1, int(workers or _lanes.default_threads()))
    tasks: list[tuple[Any, dict[str, float], list[int | None]]] = []
    where: list[tuple[dict[str, float], Any, TaskError | None]] = []  # (point, its rows or its tasks' range, error)
    for sp, p in zip(specs, points):
        setup = call_guarded(_lanes.LanesSetup.from_spec, sp)
        if isinstance(setup, TaskError):
            where.append((p, None, setup))
            advance(len(seeds))  # its runs are done: they failed
            continue
        if scheduler is None:
            where.append((p, _lane_rows(setup, p, seeds, threads=threads), None))
        else:
            chunks = [seeds[i:i + LANES_PER_TASK] for i in range(0, len(seeds), LANES_PER_TASK)]
            where.append((p, (len(tasks), len(tasks) + len(chunks)), None))
            tasks += [(setup, p, c) for c in chunks]
    runner, n_workers = "local", threads
    if scheduler is not None:
        done = run_tasks(_lanes_task, tasks, scheduler=scheduler, desc=f"sweep {spec.name}", progress=progress,
                         units=[len(c) for _, _, c in tasks], unit="run")
        runner, n_workers = done.runner, done.workers
        bad = [r for r in done.results if isinstance(r, TaskError)]
        if bad:  # a lanes task raises nothing a row could hold: a bug
            raise RuntimeError(f"a lanes task failed: {bad[0]}")
    for p, got, err in where:
        if err is not None:
            runs += [_row(p, s, err) for s in seeds]
        elif scheduler is None:
            runs += got
        else:
            runs += [row for rows in done.results[got[0]:got[1]] for row in rows]
    _refuse_if_every_run_failed(spec, runs)
    failed = sum(1 for r in runs if r["error"])
    info = {"runner": runner, "workers": n_workers, "seeds": len(seeds), "points": len(points),
            "tasks": len(tasks) if scheduler is not None else len(points), "failed": failed, "engine": "lanes",
            "engine_note": "in the lanes' class (Euler, one step per sample, canonical plant, no post-filter, "
                           "a draw per sample)",
            "noise_generator": "philox", "lanes_per_block": _lanes.K.L}
    return SweepResult(experiment=spec.name, parameters=params, runs=runs, summary=summarise(runs, params), info=info)
