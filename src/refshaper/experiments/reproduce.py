"""``refshaper reproduce``: every experiment, Table 2 side by side with the paper, the studies behind our
choices of what the paper leaves open, and a report.

Runs are independent, so they are spread over the local cores by the task engine of :mod:`.tasks` (the one
``refshaper sweep`` uses); each run returns only its metrics, aggregated over seeds by :func:`.tasks.aggregate_seeds`.
The figures come from seed 0 of each experiment, re-run in the main process.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..methods.lowpass.filters import FilterConstant
from .execute import run_experiment
from .hypothesis3 import SETTINGS as H3_SETTINGS
from .hypothesis3 import run_tracker_experiment
from .figures import noise_figure
from .reproduction_html import RunSeries, run_series
from .reproduction_report import table2_tables, write_report
from .run_files import write_run
from .spec import ExperimentSpec, FilterSpec, builtin_names, load_experiment
from .table2 import TABLE2_EXPERIMENTS, TABLE2_ROWS
from .progress import Phases, advance
from .progress import bar as progress_bar
from .tasks import TaskError, aggregate_seeds, run_tasks

__all__ = ["Job", "reproduce", "run_jobs", "NOISE_PERIODS", "TABLE2_EXPERIMENTS"]

#: Noise sample periods of the sensitivity study (s).
NOISE_PERIODS = (1e-4, 1e-3, 1e-2, 0.1)
_INDICATORS = list(TABLE2_ROWS)
_EXTRA = [("zeta11", "max_abs")]


@dataclass(frozen=True)
class Job:
    """One run: a study label, the spec, a seed, an optional noise period override and, for the hypothesis-3 study,
    the tracking generator's setting (:data:`.hypothesis3.SETTINGS`) in place of the generator (40)."""

    study: str
    spec: ExperimentSpec
    seed: int | None
    noise_period: float | None = None
    tracker: str | None = None


def _job_metrics(job: Job) -> dict:
    if job.tracker is not None:
        return run_tracker_experiment(job.spec, job.seed, job.tracker)
    return run_experiment(job.spec, seed=job.seed, noise_sample_period=job.noise_period).metrics


def run_jobs(jobs: list[Job], *, workers: int | None = None, progress: bool = True) -> list[tuple[Job, dict]]:
    """Run jobs on ``workers`` processes (default: all cores) with :func:`.tasks.run_tasks`; results in the order
    of ``jobs``. A job that fails (:class:`~refshaper.errors.RefshaperError`) gives ``{"error": message}``."""
    done = run_tasks(_job_metrics, jobs, workers=workers, progress=progress, desc="runs")
    return [(j, {"error": m.message} if isinstance(m, TaskError) else m) for j, m in zip(jobs, done.results)]


def _seeds(spec: ExperimentSpec, n: int | None) -> list[int | None]:
    if spec.noise is None:
        return [None]
    count = spec.noise.seeds if n is None else n
    return [spec.noise.seed + i for i in range(count)]


def _study_jobs(specs: dict[str, ExperimentSpec], n_seeds: int) -> list[Job]:
    jobs: list[Job] = []
    for name in TABLE2_EXPERIMENTS:
        s = specs[name]
        assert s.noise is not None  # the Table 2 experiments are noisy
        for period in NOISE_PERIODS:
            if math.isclose(period, s.noise.sample_period):
                continue  # the main runs cover it
            jobs += [Job(f"noise_period={period:g}", s, seed, period) for seed in _seeds(s, n_seeds)]
    # mu read as a time constant (mu_1 = 10 s, mu_2 = 20 s) instead of 1/omega_c
    e2, e3 = specs["exp2"], specs["exp3"]
    assert e2.prefilter is not None and e3.postfilter is not None  # experiment 2 prefilters, 3 postfilters
    e2_tc = e2.with_changes(prefilter=FilterSpec(FilterConstant(time_constant=10.0), e2.prefilter.tau0))
    e3_tc = e3.with_changes(postfilter=FilterSpec(FilterConstant(time_constant=20.0), e3.postfilter.tau0))
    jobs += [Job("mu_as_time_constant", e2_tc, seed) for seed in _seeds(e2, n_seeds)]
    jobs += [Job("mu_as_time_constant", e3_tc, seed) for seed in _seeds(e3, n_seeds)]
    # the literal tau_1(0) = 0 of (44)
    e2_lit = e2.with_changes(prefilter=FilterSpec(e2.prefilter.constant, 0.0))
    jobs += [Job("tau1_0=0", e2_lit, seed) for seed in _seeds(e2, n_seeds)]
    # C1 and C2 exchanged, with the plant started at rest (y2(0) = 0): fits Table 2's zeta11 max of 1b and 2
    for name in ("deterministic", "exp1b", "exp3"):
        s = specs[name]
        swapped = s.with_changes(c1=s.c2, c2=s.c1, plant_initial=(0.0, 100.0, 0.0, 0.0, 0.0, 0.0))
        jobs += [Job("C_swapped_plant_at_rest", swapped, seed) for seed in _seeds(s, n_seeds)]
    # the full nonlinear model (1) instead of the canonical form (6)
    for name in ("deterministic", "exp1b", "exp2"):
        s = specs[name]
        jobs += [Job("plant=full", s.with_changes(plant="full"), seed) for seed in _seeds(s, n_seeds)]
    # hypothesis 3: the tracking generator in place of (40) and of the filters, in the conditions of 1b-4
    e1b = specs["exp1b"]
    for setting in H3_SETTINGS:
        jobs += [Job(f"hypothesis3: {setting}", e1b, seed, tracker=setting) for seed in _seeds(e1b, n_seeds)]
    return jobs


def _read(var: str, ind: str):
    return lambda r: r[var][ind]


def _read_if_present(key: str, ind: str):
    return lambda r: r[key][ind] if key in r and ind in r[key] else None


#: Indicators aggregated over seeds (``summary.json``): Table 2's, the max of |zeta11|, e11 against the received
#: (noisy) reference and the signed u1.
_AGGREGATED = {**{f"{v}.{i}": _read(v, i) for v, i in _INDICATORS + _EXTRA},
               **{f"{k}.{i}": _read_if_present(k, i) for k in ("e11_vs_received", "u1_signed")
                  for i in ("mean", "std", "max")},
               "dx2.std": _read_if_present("dx2", "std")}


def _aggregate(rows: list[dict]) -> dict:
    """Mean, sample std, min and max over seeds of each Table 2 indicator (failed runs excluded)."""
    agg = aggregate_seeds(rows, _AGGREGATED, stats=("mean", "std", "min", "max"), failed=lambda r: "error" in r)
    out: dict = {"n": len(agg.ok), "failed": agg.failed}
    if rows and not agg.ok:
        out["error"] = agg.first_error
    out.update({name: st for name, st in agg.stats.items() if st is not None})
    if agg.ok:
        out["all_constraints_hold"] = all(r["constraints"]["all_hold"] for r in agg.ok)
        fails = sorted({c["name"] + " " + c["equation"] for r in agg.ok for c in r["constraints"]["checks"]
                        if not c["holds"]})
        out["constraint_failures"] = fails
    return out


@dataclass
class ReproduceSummary:
    """What :func:`reproduce` computed: aggregates per experiment and per study, and timings."""

    main: dict[str, dict]
    studies: dict[str, dict[str, dict]]
    seconds: float
    n_runs: int
    files: list[str] = field(default_factory=list)
    #: The specs of the experiments, by name.
    specs: dict[str, ExperimentSpec] = field(default_factory=dict)
    #: The seed-0 run of each experiment decimated for report.html (with ``series=True``).
    series: dict[str, RunSeries] = field(default_factory=dict)
    #: Wall time of each phase, s (:class:`refshaper.experiments.progress.Phases`): runs, tables, figures, report.
    phases: Phases = field(default_factory=Phases)


def reproduce(out_dir: Path, *, seeds: int | None = None, study_seeds: int = 5, workers: int | None = None,
              progress: bool = True, studies: bool = True, figures: bool = True,
              series: bool = False) -> ReproduceSummary:
    """Run every built-in experiment (noisy ones over ``seeds`` seeds, default each spec's 20) and the studies.

    Writes into ``out_dir`` (which must exist): ``table2.md``, ``table2.csv``, ``summary.json``,
    ``REPORT.md`` and, per experiment, a folder with the seed-0 run (metrics, time series, figures). With
    ``series``, the seed-0 runs are also kept, decimated, in the summary (for ``report.html``).
    """
    t_start = time.perf_counter()
    phases = Phases()
    specs = {n: load_experiment(n) for n in builtin_names()}
    jobs = [Job("main", s, seed) for s in specs.values() for seed in _seeds(s, seeds)]
    if studies:
        jobs += _study_jobs(specs, study_seeds)
    with phases("runs"):
        results = run_jobs(jobs, workers=workers, progress=progress)
    tables = time.perf_counter()

    main: dict[str, list[dict]] = {}
    study_rows: dict[str, dict[str, list[dict]]] = {}
    for job, m in results:
        if job.study == "main":
            main.setdefault(job.spec.name, []).append(m)
        else:
            study_rows.setdefault(job.study, {}).setdefault(job.spec.name, []).append(m)
    # the main runs are the noise_period = spec default study point
    agg = {n: _aggregate(rows) for n, rows in main.items()}
    study_agg = {s: {n: _aggregate(r) for n, r in per.items()} for s, per in study_rows.items()}
    if studies:
        for name in TABLE2_EXPERIMENTS:
            noise = specs[name].noise
            assert noise is not None  # the Table 2 experiments are noisy
            p = noise.sample_period
            study_agg.setdefault(f"noise_period={p:g}", {})[name] = agg[name]
    study_agg = dict(sorted(study_agg.items(), key=lambda kv: _study_order(kv[0])))

    files: list[str] = []
    md, csv_rows = table2_tables(specs, agg)
    (out_dir / "table2.md").write_text(
        "# Table 2: the paper's values and ours\n\n"
        f"Ours: mean ± standard deviation over {agg['exp1b']['n']} noise seeds of each indicator.\n\n" + md + "\n",
        encoding="utf-8")
    (out_dir / "table2.csv").write_text("\n".join(",".join(r) for r in csv_rows) + "\n", encoding="utf-8")
    files += ["table2.md", "table2.csv"]

    phases.add("tables", time.perf_counter() - tables)
    figure_paths: dict[str, list[str]] = {}
    kept: dict[str, RunSeries] = {}
    if figures or series:
        seed0: dict = {}
        with phases("figures"), progress_bar(len(specs), "figures", "experiment", progress):
            _figures(specs, out_dir, figures, series, kept, seed0, figure_paths)
    seconds = time.perf_counter() - t_start
    summary = ReproduceSummary(main=agg, studies=study_agg, seconds=seconds, n_runs=len(jobs), files=files, specs=specs,
                               series=kept, phases=phases)
    (out_dir / "summary.json").write_text(json.dumps({"main": agg, "studies": study_agg, "seconds": seconds,
                                                       "n_runs": len(jobs)}, indent=2) + "\n", encoding="utf-8")
    with phases("report"):
        write_report(out_dir, specs, summary, md, figure_paths)
    return summary


def _figures(specs, out_dir: Path, figures: bool, series: bool, kept: dict, seed0: dict, figure_paths: dict) -> None:
    """The seed-0 run of each experiment: its figures (with ``figures``) and its decimated series (``series``)."""
    for name, spec in specs.items():
        res = run_experiment(spec, seed=None)
        if series:
            kept[name] = run_series(res)
        if figures:
            d = out_dir / name
            d.mkdir()
            figure_paths[name] = [str(p.relative_to(out_dir)) for p in write_run(res, d, every=100)
                                  if p.suffix == ".png"]
            if name in ("exp1b", "exp5"):
                seed0[name] = res
        del res
        advance()
    if figures and {"exp1b", "exp5"} <= set(seed0):
        figure_paths["noise"] = [str(noise_figure(seed0["exp1b"], seed0["exp5"], out_dir).relative_to(out_dir))]


def _study_order(name: str) -> tuple:
    if name.startswith("noise_period="):
        return (0, float(name.split("=")[1]))
    if name.startswith("hypothesis3: "):
        return (2, list(H3_SETTINGS).index(name.split(": ", 1)[1]))
    return (1, name)
