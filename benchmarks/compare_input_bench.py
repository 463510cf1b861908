"""``refshaper compare --input`` on a 90-second 200 Hz record: wall and CPU time, before and after; docs/benchmarks.md.

    python benchmarks/compare_input_bench.py [--before SRC] [--repeats 2] [--out docs/benchmarks.md]

The record is synthetic and seeded (a figure of eight 40 m x 20 m flown every 30 s, a 3 m climb and descent every
45 s, 2 cm of white position noise, 18000 samples at 200 Hz, the columns ``t,x,y,z`` of ``compare --input``). Each
repetition runs the command as a user does (a new process, default options: budget 30, all methods, all cores,
figures and report.html), for this tree and, with ``--before SRC`` (a ``src`` folder of an older refshaper, e.g. a
worktree of main before the change), for that one, alternately; the best of the repetitions of each is kept. The
numba caches are warm (one untimed run of each first). The load average is stated beside the figures; the machine
has 2 cores, shared.
"""

from __future__ import annotations

import argparse
import datetime
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def record(path: Path) -> Path:
    """Write the benchmark's record (module docstring) to ``path``."""
    rng = np.random.default_rng(21)
    t = np.arange(0.0, 90.0, 0.005)
    pos = np.column_stack([20 * np.sin(2 * np.pi * t / 30), 10 * np.sin(4 * np.pi * t / 30),
                           10 + 3 * np.sin(2 * np.pi * t / 45)]) + 0.02 * rng.standard_normal((t.size, 3))
    np.savetxt(path, np.column_stack([t, pos]), delimiter=",", header="t,x,y,z", comments="", fmt="%.6f")
    return path


def run_once(src: Path, rec: Path, out: Path) -> dict:
    """One ``compare --input`` run with ``src`` on the path: wall, CPU (this process's children) and the summary
    (the progress bar goes to the captured stderr: an older tree has no ``--no-progress``)."""
    env = {**os.environ, "PYTHONPATH": str(src)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "refshaper", "compare", "--input", str(rec), "--out", str(out),
                           "--force"], env=env, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    lines = [ln for ln in done.stderr.splitlines() if ln.startswith("refshaper compare: wrote")]
    return {"wall": wall, "cpu": cpu, "summary": lines[-1] if lines else ""}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", type=Path, help="the src folder of the refshaper to compare with")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--out", default=str(ROOT / "docs" / "benchmarks.md"))
    args = ap.parse_args(argv)
    trees = {"after": ROOT / "src"}
    if args.before is not None:
        trees = {"before": args.before.resolve(), **trees}
    best: dict[str, dict] = {}
    loads = [os.getloadavg()[0]]
    with tempfile.TemporaryDirectory() as tmp:
        rec = record(Path(tmp) / "record_90s_200Hz.csv")
        for name, src in trees.items():  # warm the numba caches, untimed
            run_once(src, rec, Path(tmp) / f"warm_{name}")
        for _ in range(args.repeats):
            for name, src in trees.items():
                r = run_once(src, rec, Path(tmp) / name)
                loads.append(os.getloadavg()[0])
                print(f"{name}: {r['wall']:.1f} s wall, {r['cpu']:.1f} s CPU", file=sys.stderr, flush=True)
                if name not in best or r["wall"] < best[name]["wall"]:
                    best[name] = r
    lines = ["## `refshaper compare --input` on a 90-second 200 Hz record", "",
             "What the command does with one long record, before and after issue 21's changes (the truth's GCV "
             "smoothing spline compiled in Reinsch form, the record built once, one task per method over the cores). "
             "Figures written by the benchmark itself, in this marked block.", "",
             f"Measured by `python benchmarks/compare_input_bench.py"
             f"{' --before SRC' if args.before else ''} --repeats {args.repeats}` on "
             f"{datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC, {os.cpu_count()} cores, load average (1 min) "
             f"{min(loads):.1f}-{max(loads):.1f} during the runs; best of {args.repeats}, alternating, warm caches. "
             "The record: 90 s at 200 Hz (18000 samples), synthetic (module docstring of the benchmark).", "",
             "| tree | wall time | CPU time (all processes) | the command's summary line |", "|---|---:|---:|---|"]
    for name, r in best.items():
        summary = re.sub(r"^refshaper compare: wrote \S+ ", "", r["summary"])
        lines.append(f"| {name} | {r['wall']:.1f} s | {r['cpu']:.1f} s | {summary} |")
    if "before" in best:
        lines += ["", f"After / before: wall {best['after']['wall'] / best['before']['wall']:.2f}, CPU "
                      f"{best['after']['cpu'] / best['before']['cpu']:.2f}."]
    text = "\n".join(lines)
    print(text)
    from refshaper.output.markdown import replace_block

    replace_block(args.out, "compare-input", text, append=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
