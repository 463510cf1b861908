"""``refshaper compare``: the generator against the baselines on the comparison scenarios."""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time

from .._optional import import_optional
from ..output.atomic import check_output, output_directory
from ..compare import METHODS
from ..compare.comparison import compare_tasks
from ..compare.comparison_html import write_comparison_html
from ..compare.comparison_plots import write_pareto_plot, write_scenario_plot
from ..compare.comparison_report import update_docs, write_csv, write_markdown
from ..compare.scenarios import NOISY_SCENARIOS, SCENARIO_NAMES, BagInput, build
from ..compare.scenarios.recorded import VehicleFitError
from ..errors import InputError
from ..experiments.progress import Phases
from ..missions.readers.rosbag import is_rosbag, read_rosbag
from ..missions.rosbag_out import BAG_DIRECTORY, write_record_bag
from ..vehicles.vehicle import load_vehicle
from . import add_output_options, output_options

__all__ = ["register", "run"]

HELP = "compare refshaper's generators with the baselines (" + ", ".join(METHODS[3:]) + ")"


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "compare",
        help=HELP,
        description=(
            "Tune every method by the same procedure on a training twin of each scenario (limits as constraints), run "
            "it through its streaming face, fly it in closed loop on the paper's scenarios, over several noise seeds, "
            "and write results.csv, results.md, report.html, a time plot and a Pareto plot per scenario to --out."
        ),
    )
    p.add_argument("--scenario", default=None, metavar="NAME",
                   help=f"one of {', '.join(SCENARIO_NAMES)}, mission_<file>, input, or all "
                        "(default: all, or input when --input is given)")
    p.add_argument("--input", metavar="FILE.csv|BAG",
                   help="a CSV with columns t,x,y,z and optional vx,vy,vz, or a ROS bag (ROS 2 bag directory, .mcap, "
                        ".db3, ROS 1 .bag) with --topic")
    p.add_argument("--topic", metavar="NAME", help="--input BAG: the topic of the record (default: the bag's one topic "
                   "with positions)")
    p.add_argument("--frame", metavar="CHILD", help="--input BAG with a /tf topic: the child frame read")
    p.add_argument("--rosbag-out", nargs="?", const="tracker", default=None, metavar="METHOD",
                   help="also write METHOD's estimate of the --input record (default tracker) as a ROS 2 bag (MCAP) "
                        "in DIR/reference_bag, stamped like the input (needs rosbags: pip install \"refshaper[ros]\")")
    p.add_argument("--vehicle", metavar="FILE.toml",
                   help="limits for the --input record (the vehicle file of 'refshaper smooth'; default: derived "
                        "from the record)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (must be new or empty)")
    p.add_argument("--force", action="store_true", help="overwrite a non-empty --out")
    p.add_argument("--seeds", type=int, default=5, metavar="N",
                   help="noise seeds per noisy scenario (training and evaluation noise redrawn; default 5)")
    p.add_argument("--workers", type=int, default=None, metavar="N", help="local processes (default: all cores)")
    p.add_argument("--docs", metavar="FILE.md",
                   help="also write the targets and the 'which method when' table into FILE.md (between its "
                        "<!-- compare:begin --> and <!-- compare:end --> markers, e.g. docs/baselines.md)")
    p.add_argument("--budget", type=int, default=30,
                   help="parameter sets tried per method and scenario (default 30; 1 keeps the defaults)")
    p.add_argument("--data-dir", metavar="DIR", help="shared data folder (default $REFSHAPER_DATA_DIR or ../shared/data)")
    p.add_argument("--methods", metavar="M,M", help="comma-separated subset of the methods (default all)")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.add_argument("--no-progress", action="store_true",
                   help="no progress bar on stderr (by default a bar counts the candidates tried and the methods "
                        "evaluated, with an ETA); the first and the summary lines stay")
    p.add_argument("--quiet", action="store_true", help="nothing on stderr but warnings and errors")
    add_output_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    check_output(args.out, force=args.force)  # before the work, not after it
    outputs = output_options(args, "compare")
    if args.budget < 1:
        raise InputError(f"--budget must be at least 1, got {args.budget}")
    if args.seeds < 1:
        raise InputError(f"--seeds must be at least 1, got {args.seeds}")
    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers must be at least 1, got {args.workers}")
    methods: tuple[str, ...] = METHODS
    if args.methods:
        methods = tuple(m.strip() for m in args.methods.split(",") if m.strip())
        bad = [m for m in methods if m not in METHODS]
        if bad:
            raise InputError(f"unknown method(s) {', '.join(bad)}: choose from {', '.join(METHODS)}")
    if args.rosbag_out is not None:
        if args.input is None:
            raise InputError("--rosbag-out writes a method's estimate of the --input record: give --input too")
        if args.rosbag_out not in methods:
            raise InputError(f"--rosbag-out {args.rosbag_out}: not among the methods run ({', '.join(methods)})")
        import_optional("rosbags.rosbag2", extra="ros", package="rosbags")
    input_path = args.input
    if args.input is not None:
        if is_rosbag(args.input):
            input_path = BagInput(args.input, args.topic, args.frame)
        elif args.topic is not None or args.frame is not None:
            raise InputError(f"{args.input}: --topic and --frame choose what to read from a ROS bag; this input is "
                             "not one")
    elif args.topic is not None or args.frame is not None:
        raise InputError("--topic and --frame choose the record of an --input bag: give --input too")
    if args.scenario is None:
        args.scenario = "input" if args.input is not None else "all"
    name = args.scenario
    if args.input is not None and name not in ("input", "all"):
        raise InputError("--input is used by --scenario input (or all): drop one of them")
    started = time.perf_counter()
    vehicle = None
    if args.vehicle is not None:
        if args.input is None:
            raise InputError("--vehicle sets the limits of the --input record: give --input FILE.csv too")
        vehicle = load_vehicle(args.vehicle, require=("v_max", "accel_max", "jerk_max"))
    phases = Phases()
    with phases("scenarios"):
        try:
            scenarios, skipped = build(name, seed=0, data=args.data_dir, input_path=input_path, vehicle=vehicle)
        except VehicleFitError as exc:  # name the vehicle's file too: the fault may be either file's
            raise InputError(f"{exc} (--vehicle {args.vehicle}: a vehicle that flies this record needs larger "
                             "limits)") from None
    if any(m.startswith("ruckig") for m in methods) and importlib.util.find_spec("ruckig") is None:
        methods = tuple(m for m in methods if not m.startswith("ruckig"))
        note = "ruckig, ruckig_ff: not installed, not run (pip install 'refshaper[compare]')"
        skipped = [*skipped, note]
        print(f"refshaper compare: warning: {note}", file=sys.stderr)
    if not scenarios:
        raise InputError(f"no scenario to run for {name!r}: {'; '.join(skipped) or 'nothing found'}")
    say = None if args.quiet else (lambda msg: print(f"refshaper compare: {msg}", file=sys.stderr, flush=True))
    names = [sc.name for sc in scenarios]
    if say:
        n_tasks = sum(args.seeds if n in NOISY_SCENARIOS else 1 for n in names)
        say(f"{len(names)} scenario(s), {n_tasks} (scenario, seed) tasks, {len(methods)} methods, budget {args.budget}")
    work = time.perf_counter()
    results = compare_tasks(names, seeds=args.seeds, methods=methods, budget=args.budget, data=args.data_dir,
                            input_path=input_path, vehicle=vehicle, workers=args.workers,
                            progress=not (args.quiet or args.no_progress))
    work = time.perf_counter() - work
    for phase in ("tuning", "evaluation", "flight"):
        if any(phase in r.seconds for r in results):
            phases.add(phase, sum(r.seconds.get(phase, 0.0) for r in results))
    elapsed = time.perf_counter() - started
    argv = ["refshaper", "compare", "--scenario", args.scenario, "--seeds", str(args.seeds), "--budget",
            str(args.budget)]
    if args.input:
        argv += ["--input", args.input]
    for flag, value in (("--topic", args.topic), ("--frame", args.frame)):
        if value is not None:
            argv += [flag, value]
    header = [f"Command: `{' '.join(argv)}`; {elapsed:.0f} s wall time.",
              "Tuning: random search, the same budget and objective for every method, on each scenario's training "
              "twin, candidates that break a limit discarded (see docs/baselines.md)."]
    with output_directory(args.out, force=args.force) as tmp:
        with phases("tables"):
            write_csv(tmp / "results.csv", results)
            summary = write_markdown(tmp / "results.md", results, scenarios, skipped=skipped, header=header)
        if not args.no_plots:
            with phases("plots"):
                for sc in scenarios:
                    write_scenario_plot(tmp / f"plot_{sc.name}.png", sc, results)
                    write_pareto_plot(tmp / f"pareto_{sc.name}.png", sc.name, results)
        if args.rosbag_out is not None:
            with phases("bag"):
                _write_bag(tmp, results, scenarios, input_path, args.rosbag_out)
        with phases("report"):
            outputs.finish(tmp, lambda p: write_comparison_html(p, results, scenarios, header=header,
                                                                skipped=skipped))
    if args.docs:
        update_docs(args.docs, "\n".join(header) + "\n\n" + summary)
    if say:
        total = time.perf_counter() - started
        say(f"wrote {args.out} ({len(results)} rows) in {phases.summary(total=total)}; the tasks took {work:.0f} s "
            "of wall time, tuning, evaluation and flight are summed over the workers")
    return 0


def _write_bag(folder, results, scenarios, input_path, method: str) -> None:
    """``--rosbag-out METHOD``: that method's estimate of the ``input`` record (seed 0) as a reference bag."""
    found = [r for r in results if r.scenario == "input" and r.method == method and r.seed == 0 and r.series is not None]
    if not found or found[0].series.x is None:
        raise InputError(f"--rosbag-out {method}: the method has no estimate of the input record"
                         f"{': ' + found[0].note if found and found[0].note else ''}")
    r = found[0]
    sc = next(s for s in scenarios if s.name == "input")
    bag = (read_rosbag(input_path.path, topic=input_path.topic, frame=input_path.frame)
           if isinstance(input_path, BagInput) else None)
    m = r.metrics
    ok = all(m.get(k, 0) == 0 for k in ("v_violations", "a_violations", "j_violations"))
    values = {k: f"{m[k]:g}" for k in ("v_violations", "a_violations", "j_violations", "v_worst_excess",
                                        "a_worst_excess", "j_worst_excess", "rmse_x", "rmse_dx") if k in m}
    values["method"] = method
    limits = {"ok": ok, "message": "within the limits" if ok else "LIMITS EXCEEDED", "values": values}
    s = r.series
    write_record_bag(folder / BAG_DIRECTORY, t=s.t, x=s.x, dx=s.dx, ddx=s.ddx, record=sc.signal, bag=bag,
                     limits=limits)
