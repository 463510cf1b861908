"""Benchmark of the Monte Carlo lanes: ``refshaper sweep exp2 --seeds 1000`` end to end, cold and warm, and the
kernel's CPU time per run and step; writes the section between ``<!-- lanes:begin -->`` and ``<!-- lanes:end -->``
of docs/benchmarks.md.

    PYTHONPATH=src python benchmarks/sweep_lanes.py [--seeds 1000] [--repeat 3] [--no-write]

*Cold* is an empty numba cache (``src/refshaper/_kernels/__pycache__/*.nb*`` and ``src/refshaper/__pycache__/*.nb*``
deleted before the run): every kernel the command uses is compiled. *Warm* is the same command again. Each figure
is the best of ``--repeat`` runs (the machine is shared; the minimum is the least disturbed run), with the load
average at the time. The command is run as a user runs it, a new process, plot and all.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
DOC = ROOT / "docs" / "benchmarks.md"


def clear_cache() -> None:
    for d in (SRC / "refshaper" / "_kernels" / "__pycache__", SRC / "refshaper" / "__pycache__"):
        for p in d.glob("*.nb*"):
            p.unlink()


def sweep_once(seeds: int) -> tuple[float, float, str]:
    """Wall and user+sys CPU seconds of one ``refshaper sweep exp2 --seeds N`` process, and its closing line."""
    out = Path(tempfile.mkdtemp(prefix="lanes-bench-"))
    shutil.rmtree(out)
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    t0 = time.perf_counter()
    before = os.times()
    p = subprocess.run([sys.executable, "-m", "refshaper", "sweep", "exp2", "--seeds", str(seeds), "--out", str(out),
                        "--no-progress"], capture_output=True, text=True, env=env, check=True)
    wall = time.perf_counter() - t0
    after = os.times()
    cpu = (after.children_user - before.children_user) + (after.children_system - before.children_system)
    shutil.rmtree(out, ignore_errors=True)
    return wall, cpu, p.stderr.strip().splitlines()[-1]


def kernel_ns(n_runs: int = 64) -> tuple[float, float]:
    """CPU ns per run-step of the fast kernel on one thread, and wall ns per run-step on all threads (exp2)."""
    sys.path.insert(0, str(SRC))
    from refshaper.experiments import lanes, load_experiment

    setup = lanes.LanesSetup.from_spec(load_experiment("exp2"))
    lanes.run_lanes(setup, range(32), threads=1)  # compiled or loaded
    best_cpu = best_wall = float("inf")
    for _ in range(3):
        c0 = time.process_time()
        lanes.run_lanes(setup, range(n_runs), threads=1)
        best_cpu = min(best_cpu, time.process_time() - c0)
        w0 = time.perf_counter()
        lanes.run_lanes(setup, range(4 * n_runs))
        best_wall = min(best_wall, time.perf_counter() - w0)
    steps = setup.n_steps
    return best_cpu / (n_runs * steps) * 1e9, best_wall / (4 * n_runs * steps) * 1e9


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    rows = []
    for kind in ("cold", "warm"):
        best = None
        loads = []
        for _ in range(args.repeat):
            if kind == "cold":
                clear_cache()
            loads.append(os.getloadavg()[0])
            got = sweep_once(args.seeds)
            best = got if best is None or got[0] < best[0] else best
            print(f"{kind}: {got[0]:.2f} s wall, {got[1]:.2f} s CPU, load {loads[-1]:.2f}", file=sys.stderr)
        rows.append((kind, best, min(loads), max(loads)))
    cpu_ns, wall_ns = kernel_ns()
    load = os.getloadavg()[0]
    lines = ["",
             f"`refshaper sweep exp2 --seeds {args.seeds}` (`benchmarks/sweep_lanes.py`, {time.strftime('%Y-%m-%d')}, "
             f"{os.cpu_count()} CPUs; best of {args.repeat}; a new process each, plot included):", "",
             "| cache | wall (s) | CPU (s) | load average (1 min) during the runs |", "|---|---:|---:|---|"]
    for kind, (wall, cpu, _), lo, hi in rows:
        lines.append(f"| {kind} | {wall:.1f} | {cpu:.1f} | {lo:.1f} - {hi:.1f} |")
    lines += ["", f"Fast lanes kernel on exp2 (250,001 steps): **{cpu_ns:.0f} CPU-ns per run-step** on one thread, "
              f"{wall_ns:.0f} wall-ns per run-step on all threads (load {load:.1f}). The target is under 10 s wall, "
              "cold; a load average near or above the CPU count means another process had a core, and the wall "
              "time then grows by up to the ratio shown by CPU / wall.", "", f"Closing line: `{rows[-1][1][2]}`", ""]
    section = "\n".join(lines)
    print(section)
    if not args.no_write:
        sys.path.insert(0, str(SRC))
        from refshaper.output.markdown import replace_block

        replace_block(DOC, "lanes", section, heading="## Monte Carlo lanes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
