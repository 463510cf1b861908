"""``refshaper reproduce --out DIR``: all experiments, Table 2 side by side with the paper, REPORT.md."""

from __future__ import annotations

import argparse
import sys
import time

from ..output.atomic import output_directory
from ..errors import InputError
from ..experiments.reproduce import reproduce
from ..experiments.reproduction_html import write_reproduction_html
from . import add_output_options, output_options


def register(sub) -> None:
    p = sub.add_parser(
        "reproduce", help="reproduce every experiment of the paper and write Table 2 and a report",
        description="Run every built-in experiment (noisy ones over 20 seeds), the studies of the choices the paper "
                    "leaves open (noise sample period, meaning of mu, tau_1(0), plant model), and write table2.md, "
                    "table2.csv, summary.json, REPORT.md and per-experiment figures into DIR.")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (must not exist or be empty)")
    p.add_argument("--seeds", type=int, default=None, metavar="N", help="noise seeds per experiment (default 20)")
    p.add_argument("--study-seeds", type=int, default=5, metavar="N", help="seeds per study point (default 5)")
    p.add_argument("--workers", type=int, default=None, metavar="N", help="processes (default: all cores)")
    p.add_argument("--no-studies", action="store_true", help="only the experiments themselves")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.add_argument("--force", action="store_true", help="replace a non-empty output directory")
    p.add_argument("--no-progress", action="store_true",
                   help="no progress bars on stderr (by default shown when stderr is a terminal: the runs, then the "
                        "figures, each with an ETA)")
    add_output_options(p)
    p.set_defaults(func=_main)


def _main(args: argparse.Namespace) -> int:
    for name in ("seeds", "study_seeds", "workers"):
        v = getattr(args, name)
        if v is not None and v < (2 if name == "seeds" else 1):
            raise InputError(f"--{name.replace('_', '-')} must be >= {2 if name == 'seeds' else 1}")
    outputs = output_options(args, "reproduce")
    with output_directory(args.out, force=args.force) as tmp:
        started = time.perf_counter()
        s = reproduce(tmp, seeds=args.seeds, study_seeds=args.study_seeds, workers=args.workers,
                      progress=sys.stderr.isatty() and not args.no_progress, studies=not args.no_studies,
                      figures=not args.no_figures, series=outputs.html_wanted)
        with s.phases("report.html"):
            outputs.finish(tmp, lambda p: write_reproduction_html(p, s))
    total = time.perf_counter() - started
    print(f"{s.n_runs} runs, {s.phases.summary(total=total)}; wrote {args.out}/REPORT.md and table2.md",
          file=sys.stderr)
    return 0
