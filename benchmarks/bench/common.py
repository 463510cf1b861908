"""What every section shares: the paths, the targets and the timing rules (best of several, CPU and wall,
implementations alternated; commands in subprocesses on the measured source tree)."""

from __future__ import annotations

import os
import re
import resource
import subprocess
import sys
import time
from pathlib import Path


import refshaper


#: The benchmarks folder.
HERE = Path(__file__).resolve().parents[1]


ROOT = HERE.parent


#: The source tree measured: the one this process imported refshaper from; subprocesses get the same.
SRC = Path(refshaper.__file__).resolve().parents[1]


MISSIONS = ROOT.parent / "shared" / "data" / "missions"


#: The pre-change tree of the before/after section: version 0.1 (commit 448cedd) checked out beside this one.
DEFAULT_BASE = ROOT.parent / "base-0.1"


SECTIONS = ("single", "batch", "stream", "mc", "start", "base")


CFLAGS = ["-O3", "-march=native", "-ffp-contract=off", "-shared", "-fPIC"]


#: The targets of issue 13 ("Speed at the machine's limit") and, for the closed loop and the batch, of the
#: kernel issue before it. Ratios are "at most" unless listed in AT_LEAST.
TARGETS = {
    "generate_vs_c": 1.2,  # refshaper.generate on exp2's polyline / the C loop stepping the three axes together
    "generate_vs_kernel": 1.10,  # the public call adds at most 10% to the kernel
    "loop_vs_c": 3.0,  # closed-loop kernel / C loop
    "batch_vs_c": 2.0,  # generate_many, 1 thread / C loop, per channel-step
    "speedup": 1.7,  # generate_many, 1 -> 2 threads
    "update_into_us": 0.5,  # one 3-axis update_into(sample, out) from Python
    "update_us": 1.0,  # one 3-axis update(sample) from Python
    "mc_1000_s": 10.0,  # refshaper sweep exp2 --seeds 1000, wall
    "import_s": 0.3,  # import refshaper
}


AT_LEAST = {"speedup"}


#: Heavy modules ``import refshaper`` must not load.
HEAVY = ("matplotlib", "scipy", "pyulog", "pandas", "numba", "plotly")


MUST_NOT_LOAD = ("matplotlib", "scipy", "pyulog")


BLOCK = re.compile(r"<!-- (?P<name>[\w.-]+):begin -->.*?<!-- (?P=name):end -->", re.DOTALL)


def alternate(fns: dict, repeat: int) -> dict:
    """Call the functions in turn ``repeat`` times; per function the best process CPU time and the best wall
    time (s, each the minimum over the calls), and ``cores``: CPU / wall of the call with the best wall time."""
    out = {k: {"cpu": float("inf"), "wall": float("inf"), "cores": float("nan")} for k in fns}
    for _ in range(repeat):
        for k, f in fns.items():
            c0 = time.process_time()
            t0 = time.perf_counter()
            f()
            wall = time.perf_counter() - t0
            cpu = time.process_time() - c0
            o = out[k]
            o["cpu"] = min(o["cpu"], cpu)
            if wall < o["wall"]:
                o["wall"], o["cores"] = wall, cpu / wall
    return out


def scaled(tm: dict, factor: float) -> dict:
    """The timings of :func:`alternate` times ``factor`` (e.g. 1e9 / steps for ns per step)."""
    return {k: {"cpu": v["cpu"] * factor, "wall": v["wall"] * factor, "cores": v["cores"]} for k, v in tm.items()}


def verdict(value: float, target: float, *, at_most: bool = True, unit: str = "") -> str:
    ok = value <= target if at_most else value >= target
    return f"{'met' if ok else '**missed**'} (target {'<=' if at_most else '>='} {target:g}{unit})"


def judged(value: float, key: str, fmt: str = ".2f", unit: str = "") -> str:
    return f"{value:{fmt}}{unit}: {verdict(value, TARGETS[key], at_most=key not in AT_LEAST, unit=unit)}"


def run_cli(args: list[str], *, src: Path = SRC, cache: Path | None = None, cwd: Path | None = None) -> dict:
    """Wall time and CPU time (s; the CPU of the process and of every process it waited for, such as a sweep's
    workers) of ``python -m refshaper ARGS`` on the source tree ``src`` (numba cache ``cache``)."""
    env = dict(os.environ, PYTHONPATH=str(src))
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = str(cache)
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "refshaper", *args], env=env, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        raise RuntimeError(f"refshaper {' '.join(args)} failed ({p.returncode}):\n{p.stderr[-2000:]}")
    return {"wall": wall, "cpu": (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)}


def fastest(runs) -> dict:
    """The best wall time and the best CPU time of several :func:`run_cli` results."""
    runs = list(runs)
    return {q: min(r[q] for r in runs) for q in ("wall", "cpu")}
