"""The machine section: CPU, cores, versions, and how many cores the machine gives right now."""

from __future__ import annotations

import os
import platform
import subprocess
import time

import numpy as np

import numba
import refshaper

from .common import SRC


def machine() -> list[str]:
    lines = []
    try:
        info = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        keep = ("Model name", "CPU(s):", "Thread(s) per core", "CPU max MHz", "L1d cache", "L2 cache", "L3 cache",
                "Hypervisor vendor")
        lines += [" ".join(l.split()) for l in info.splitlines() if l.startswith(keep)]
    except OSError:
        lines.append(f"CPU: {platform.processor()}; {os.cpu_count()} CPUs")
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    lines.append(f"cores this process may use: {usable}")
    lines.append(f"OS: {platform.platform()}; Python {platform.python_version()}; NumPy {np.__version__}; "
                 f"numba {numba.__version__} (threading layer {numba.config.THREADING_LAYER}, "
                 f"{numba.config.NUMBA_NUM_THREADS} threads); refshaper {refshaper.__version__} from `{SRC}`")
    return lines


def _spin(_=None) -> float:
    t0 = time.perf_counter()
    x = 0
    for i in range(5_000_000):
        x += i
    return time.perf_counter() - t0


def bench_capacity() -> float:
    """Cores this machine gives us right now: the same pure-Python loop in 1 process, then in 2 at once."""
    import multiprocessing as mp

    ctx = mp.get_context("fork")

    def run(k: int) -> float:
        procs = [ctx.Process(target=_spin) for _ in range(k)]
        t0 = time.perf_counter()
        for p in procs:
            p.start()
        for p in procs:
            p.join()
        return time.perf_counter() - t0

    one = min(run(1) for _ in range(2))
    two = min(run(2) for _ in range(2))
    return 2.0 * one / two
