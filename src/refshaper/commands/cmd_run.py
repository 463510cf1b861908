"""``refshaper run EXPERIMENT_OR_FILE --out DIR``: one experiment, its metrics, time series and figures."""

from __future__ import annotations

import argparse
import sys

from ..output.atomic import check_output, output_directory
from ..errors import InputError
from ..experiments import check_fits, load_experiment, run_experiment
from ..experiments.run_files import write_run
from . import add_output_options, nonnegative_int, output_options


def register(sub) -> None:
    p = sub.add_parser(
        "run", help="run one experiment (built-in name or TOML file)",
        description="Run one experiment and write metrics.json (Table 2 indicators and constraint checks), "
                    "timeseries.csv and the paper-style figures into DIR.")
    p.add_argument("experiment", metavar="EXPERIMENT_OR_FILE", help="built-in name (see 'refshaper list') or a TOML file")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (must not exist or be empty)")
    p.add_argument("--seed", type=nonnegative_int, default=None, help="noise seed (default: the experiment's)")
    p.add_argument("--noise-generator", choices=("numpy", "philox"), default=None,
                   help="noise generator (default: the experiment's noise.generator, numpy's unless it says); "
                        "philox reproduces a row of a lanes sweep")
    p.add_argument("--every", type=int, default=10, metavar="N", help="keep every N-th sample in timeseries.csv (default 10)")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--force", action="store_true", help="replace a non-empty output directory")
    add_output_options(p, html=False)
    p.set_defaults(func=_main)


def _main(args: argparse.Namespace) -> int:
    check_output(args.out, force=args.force)  # before the run, not after it
    if args.every < 1:
        raise InputError("--every must be >= 1")
    outputs = output_options(args, "run")
    spec = load_experiment(args.experiment)
    check_fits(spec)  # a run too large for memory is refused before the "running" line
    print(f"running {spec.name}: {spec.title} ...", file=sys.stderr)
    res = run_experiment(spec, seed=args.seed, noise_generator=args.noise_generator)
    with output_directory(args.out, force=args.force) as tmp:
        write_run(res, tmp, every=args.every, figures=not args.no_figures)
        outputs.finish(tmp)
    m = res.metrics
    print(f"{spec.name}: |e11| mean {m['e11']['mean']:.4g} m, zeta11 max {m['zeta11']['max']:.3g} m, "
          f"|u1| std {m['u1']['std']:.3g}; constraints {'all hold' if m['constraints']['all_hold'] else 'VIOLATED'}; "
          f"wrote {args.out}")
    return 0
