"""``refshaper sweep EXPERIMENT --out DIR``: Monte Carlo over seeds and grids over parameters.

Writes ``runs.csv`` (one row per grid point and seed), ``summary.csv`` (per grid point: mean, std and
5/50/95 % quantiles of each Table 2 indicator), ``sweep.png``, ``sweep.json`` and ``report.html`` into DIR. The runs
come from the Monte Carlo lanes when the experiment is in their class (Philox noise per seed), else from one run per
task; ``sweep.json`` and the closing line say which (``docs/lanes.md``); ``--exact`` forces one run per task.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from ..output.atomic import output_directory
from ..errors import InputError
from ..experiments.progress import Phases
from ..experiments import load_experiment
from ..experiments.figures import DPI
from ..experiments.sweep import PARAMETERS, parse_grid, run_sweep
from ..experiments.sweep_html import write_sweep_html
from . import add_output_options, nonnegative_int, output_options


def register(sub) -> None:
    p = sub.add_parser(
        "sweep", help="Monte Carlo over seeds and grids over parameters of an experiment",
        description="Run an experiment for every combination of the --param values and every seed, and "
                    "aggregate the Table 2 indicators (mean, std, quantiles) into CSV files and a plot. "
                    "Runs on all local cores by default, or on a Dask cluster with --scheduler. An experiment in the "
                    "class of the Monte Carlo lanes (Euler, one step per sample, canonical plant, no post-filter, a "
                    "noise draw per sample) runs on them, with Philox noise per seed (row s is 'refshaper run "
                    "EXPERIMENT --seed s --noise-generator philox'); --exact runs each seed on its own with the "
                    "experiment's noise generator (numpy's by default) instead.",
        epilog="parameters: " + ", ".join(PARAMETERS) + ". Example: refshaper sweep exp2 --seeds 100 "
               "--param prefilter.cutoff=5,10,20 --out sweep-exp2")
    p.add_argument("experiment", metavar="EXPERIMENT_OR_FILE", help="built-in name (see 'refshaper list') or a TOML file")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (must not exist or be empty)")
    p.add_argument("--seeds", type=int, default=None, metavar="N",
                   help="number of noise seeds per grid point (default: the experiment's noise.seeds)")
    p.add_argument("--seed-start", type=nonnegative_int, default=None, metavar="S",
                   help="first seed (default: the experiment's noise.seed); seeds are S, S+1, ...")
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUES",
                   help="a swept parameter: NAME=v1,v2,... or NAME=start:stop:count (repeat for a grid)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on the Dask distributed scheduler at ADDRESS (e.g. tcp://host:8786) instead of locally")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="local worker processes, or threads on the lanes (default: all cores)")
    p.add_argument("--exact", action="store_true",
                   help="one run per seed (the per-run path and the experiment's noise generator), not the lanes")
    p.add_argument("--no-plot", action="store_true", help="skip sweep.png")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--force", action="store_true", help="replace a non-empty output directory")
    add_output_options(p)
    p.set_defaults(func=_main)


def _main(args: argparse.Namespace) -> int:
    if args.seeds is not None and args.seeds < 1:
        raise InputError("--seeds must be >= 1")
    if args.workers is not None and args.workers < 1:
        raise InputError("--workers must be >= 1")
    outputs = output_options(args, "sweep")
    spec = load_experiment(args.experiment)
    grid = parse_grid(args.param)
    seeds = None
    if spec.noise is not None and (args.seeds is not None or args.seed_start is not None):
        start = spec.noise.seed if args.seed_start is None else args.seed_start
        seeds = range(start, start + (spec.noise.seeds if args.seeds is None else args.seeds))
    engine = "per-run" if args.exact else "auto"
    with output_directory(args.out, force=args.force) as tmp:  # refused before any run; nothing left on failure
        t0 = time.perf_counter()
        phases = Phases()
        with phases("runs"):
            res = run_sweep(spec, seeds=seeds, grid=grid, scheduler=args.scheduler, workers=args.workers,
                            progress=not args.no_progress, engine=engine)
        wall = time.perf_counter() - t0
        with phases("tables"):
            res.write_csv(tmp / "runs.csv", tmp / "summary.csv")
        if not args.no_plot:
            import matplotlib.pyplot as plt  # to close the figure once written

            with phases("plot"):
                fig = res.plot()
                fig.savefig(tmp / "sweep.png", dpi=DPI)
                plt.close(fig)
        info = {**res.info, "experiment": spec.name, "source": spec.source, "grid": grid, "wall_time_s": wall,
                "seed_list": [r["seed"] for r in res.runs[: res.info["seeds"]]]}
        (tmp / "sweep.json").write_text(json.dumps(info, indent=2) + "\n")
        with phases("report"):
            outputs.finish(tmp, lambda p: write_sweep_html(p, res, title=spec.title, wall_time_s=wall))
    i = res.info
    print(f"{spec.name}: {i['points'] * i['seeds']} runs ({i['points']} point(s) x {i['seeds']} seed(s)) on the "
          f"{i['engine']} engine ({i['engine_note']}; noise generator {i['noise_generator']}), {i['workers']} "
          f"{i['runner']} worker(s), in {wall:.1f} s, {i['failed']} failed; wrote {args.out} "
          f"({phases.summary(total=time.perf_counter() - t0)})", file=sys.stderr)
    return 0
