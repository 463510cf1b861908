"""Run every refshaper benchmark and write docs/benchmarks.md.

    python benchmarks/run_all.py [--quick] [--only SECTION[,SECTION]] [--mc-seeds N] [--base DIR]
                                 [--out docs/benchmarks.md]

The full run is meant to be run once, on a quiet machine; develop with --quick and --only.

Sections (``--only``): single (one paper trajectory: numba vs C), batch (many channels, 1 and 2 threads), stream
(one update from Python, against Ruckig), mc (Monte Carlo through ``refshaper sweep``), start (``import refshaper``
and each command cold and warm), base (before/after against the pre-change tree ``--base``, default ../base-0.1
beside this checkout; skipped when it is not there). The machine
section (CPU, cores, load, the cores the machine gave) is always written.

Every figure is measured in this run, and every ratio compares two figures of this run. Each timing is the best of
several repetitions (the machine is shared: the minimum is the least disturbed run), taken both as process CPU time
(``time.process_time``: what this process itself ran, robust to other processes on the other core) and as wall time;
compared implementations are timed alternately. The C loops of benchmarks/c/kernels.c are compiled here with the
system C compiler and checked to give the numbers refshaper gives. Commands run in subprocesses with
``python -m refshaper`` on the same source tree as this process (not whatever ``refshaper`` is on the PATH).

Blocks ``<!-- NAME:begin --> ... <!-- NAME:end -->`` found in the output file (sections other tools write, such as
the lanes section of the sweep) are kept: copied, in their order, to the end of the rewritten file.

With ``--only``, the sections run replace their namesakes in the existing page and everything else of it is kept
as it was (each rerun section says when it was rerun and under which load); without it the page is rewritten.

Each section is one module of ``benchmarks/bench/`` (what it measures beside how it reports it); this file only
runs the chosen sections and writes the page.
"""

from __future__ import annotations

import argparse
import datetime
import os
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))  # the one naive twin, shared with the tests
sys.path.insert(0, str(HERE))

from bench.batch import bench_batch, report_batch  # noqa: E402
from bench.before_after import bench_base, report_base  # noqa: E402
from bench.c_loops import build_c  # noqa: E402
from bench.common import BLOCK, DEFAULT_BASE, ROOT, SECTIONS  # noqa: E402
from bench.machine import bench_capacity, machine  # noqa: E402
from bench.mc import bench_mc, report_mc  # noqa: E402
from bench.single import bench_single, report_single  # noqa: E402
from bench.start import bench_start, previous_cold, report_start  # noqa: E402
from bench.stream import bench_stream, report_stream  # noqa: E402


def report(res, args, wall, load, capacity, compiler, blocks, prev) -> str:
    now = datetime.datetime.now(datetime.timezone.utc)
    L = ["# Benchmarks", "",
         f"Produced by `{res['command']}` on {now:%Y-%m-%d %H:%M} UTC in {wall:.0f} s"
         f"{' (--quick: fewer repetitions, smaller sizes; not for the record)' if args.quick else ''}. "
         "Every ratio compares two figures measured in this same run; timings are the best of several repetitions "
         "(process CPU time and wall time), compared implementations timed alternately. Verdicts: 'met' or "
         "'**missed**' against the speed targets of issue 13 (\"Speed at the machine's limit\").", "",
         "## Machine", ""] + [f"- {l}" for l in machine()]
    if compiler:
        L.append(f"- C compiler: `{compiler}`")
    L.append(f"- load average (1, 5, 15 min) at the start {', '.join(f'{x:.2f}' for x in load[0])}; at the end "
             f"{', '.join(f'{x:.2f}' for x in load[1])} (the machine is shared with other work)")
    if capacity:
        when = ["at the start", "before the batch runs", "after them", "at the end"] if len(capacity) == 4 else \
            ["at the start", "at the end"]
        L.append("- what the machine gave, in cores of 2 (the same pure-Python loop in 1 process, then in 2 processes "
                 "at once): " + ", ".join(f"{c:.2f} {w}" for c, w in zip(capacity, when)))
    L.append("")
    if "single" in res:
        L += report_single(res["single"], compiler)
    if "batch" in res:
        L += report_batch(res["batch"], capacity[1:-1])
    if "stream" in res:
        L += report_stream(res["stream"])
    if "mc" in res:
        L += report_mc(res["mc"], res.get("single"))
    if "start" in res:
        L += report_start(res["start"], prev)
    if "base" in res:
        L += report_base(res["base"])
    elif args.base_note:
        L += ["## Before / after", "", args.base_note, ""]
    text = "\n".join(L)
    for b in blocks:
        text += "\n" + b + "\n"
    return text


def _chunks(text: str) -> list[str]:
    """``text`` cut before every ``## `` heading line (the first chunk: what precedes the first heading)."""
    out, cur = [], []
    for line in text.splitlines(keepends=True):
        if line.startswith("## ") and cur:
            out.append("".join(cur))
            cur = []
        cur.append(line)
    return out + ["".join(cur)] if cur else out


def splice(old: str, new: str, note: str) -> str:
    """``old`` with each section of ``new`` (but its preamble and Machine) in place of the one with its heading (or
    added at the end), ``note`` as the first line under each heading put in."""
    fresh = {c.splitlines()[0]: c for c in _chunks(new)[1:] if not c.startswith("## Machine")}
    done = set()
    chunks = []
    for c in _chunks(old):
        head = c.splitlines()[0] if c else ""
        if head in fresh:
            body = fresh[head].split("\n", 1)
            c = body[0] + "\n\n" + note + "\n" + (body[1] if len(body) > 1 else "\n")
            c = c.rstrip("\n") + "\n\n"
            done.add(head)
        chunks.append(c)
    for head, c in fresh.items():
        if head not in done:
            body = c.split("\n", 1)
            chunks.append("\n" + body[0] + "\n\n" + note + "\n" + (body[1] if len(body) > 1 else ""))
    return "".join(chunks)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions and smaller sizes (a smoke run)")
    ap.add_argument("--only", default=None, help=f"comma-separated sections to run, of {','.join(SECTIONS)} "
                    "(default all; the machine section is always written)")
    ap.add_argument("--mc-seeds", type=int, default=1000, help="seeds of the Monte Carlo benchmark (default 1000; 0 skips)")
    ap.add_argument("--base", default=None, metavar="DIR",
                    help=f"pre-change source tree (with src/refshaper) for the before/after section (default "
                         f"{DEFAULT_BASE}); the section is skipped when DIR/src/refshaper does not exist")
    ap.add_argument("--out", default=str(ROOT / "docs" / "benchmarks.md"))
    args = ap.parse_args(argv)
    only = SECTIONS if args.only is None else tuple(s.strip() for s in args.only.split(",") if s.strip())
    unknown = [s for s in only if s not in SECTIONS]
    if unknown:
        ap.error(f"unknown section(s) {', '.join(unknown)}: choose from {', '.join(SECTIONS)}")
    args.base_note = None
    base = Path(args.base) if args.base else DEFAULT_BASE
    if "base" in only and not (base / "src" / "refshaper").is_dir():
        args.base_note = (f"Not measured in this run: `{base}/src/refshaper` does not exist (the pre-change tree, "
                          "`--base DIR`).")
        only = tuple(s for s in only if s != "base")
    if args.mc_seeds <= 0:
        only = tuple(s for s in only if s != "mc")
    command = ("python benchmarks/run_all.py" + (" --quick" if args.quick else "")
               + (f" --only {args.only}" if args.only else "")
               + (f" --mc-seeds {args.mc_seeds}" if args.mc_seeds != 1000 else "")
               + (f" --base {args.base}" if args.base else ""))
    out_path = Path(args.out)
    old_text = out_path.read_text() if out_path.exists() else ""
    blocks = [m.group(0) for m in BLOCK.finditer(old_text)]
    prev = previous_cold(old_text)

    t0 = time.perf_counter()
    load0 = os.getloadavg()
    res = {"command": command}
    capacity = [bench_capacity()]
    compiler = None
    with tempfile.TemporaryDirectory() as tmp:
        if "single" in only or "batch" in only:
            so, compiler = build_c(Path(tmp))
        if "single" in only:
            print("single trajectory ...", file=sys.stderr)
            res["single"] = bench_single(so, args.quick)
        if "batch" in only:
            print("batch ...", file=sys.stderr)
            capacity.append(bench_capacity())
            res["batch"] = bench_batch(so, args.quick)
            capacity.append(bench_capacity())
    if "stream" in only:
        print("streaming ...", file=sys.stderr)
        res["stream"] = bench_stream(args.quick)
    if "mc" in only:
        print(f"Monte Carlo, {args.mc_seeds} seeds ...", file=sys.stderr)
        res["mc"] = bench_mc(args.mc_seeds, args.quick)
    if "start" in only:
        print("start-up ...", file=sys.stderr)
        res["start"] = bench_start(args.quick)
    if "base" in only:
        print(f"before/after against {base} ...", file=sys.stderr)
        res["base"] = bench_base(base.resolve(), args.quick)
    capacity.append(bench_capacity())
    wall = time.perf_counter() - t0
    load1 = os.getloadavg()
    text = report(res, args, wall, (load0, load1), capacity, compiler, blocks, prev)
    if args.only is not None and old_text:
        now = datetime.datetime.now(datetime.UTC)
        note = (f"Rerun alone by `{command}` on {now:%Y-%m-%d %H:%M} UTC ({wall:.0f} s; load average (1 min) "
                f"{load0[0]:.2f} at the start, {load1[0]:.2f} at the end; the machine gave "
                + ", ".join(f"{c:.2f}" for c in capacity) + " cores of 2); the rest of this page is the run above.")
        text = splice(old_text, report(res, args, wall, (load0, load1), capacity, compiler, [], prev), note)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    out_path.write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
