"""The C loops of ``benchmarks/c/kernels.c``, compiled here with the system compiler, and the states and plans they
start from (the kernels' own)."""

from __future__ import annotations

import ctypes
import shutil
import subprocess
from pathlib import Path

import numpy as np

from refshaper.methods.generator import generator as gen
from refshaper.methods.generator import _generator_kernel as gen_kernel
from refshaper.contract.integrators import substeps

from .common import CFLAGS, HERE


def build_c(tmp: Path):
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        raise SystemExit("no C compiler found (gcc)")
    lib = tmp / "kernels.so"
    subprocess.run([cc, *CFLAGS, str(HERE / "c" / "kernels.c"), "-o", str(lib), "-lm"], check=True)
    version = subprocess.run([cc, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    so = ctypes.CDLL(str(lib))
    P = ctypes.c_void_p
    L = ctypes.c_long
    for name in ("gen_run", "gen_run_sample_major"):
        f = getattr(so, name)
        f.argtypes = [L, L, P, P, P, P, P, P]
        f.restype = None
    so.gen_run3.argtypes = [L, P, P, P, P, P, P]
    so.gen_run3.restype = None
    so.loop_run.argtypes = [L, P, P, P, P, P, L, ctypes.c_double, ctypes.c_int, P]
    so.loop_run.restype = L
    return so, f"{cc} {' '.join(CFLAGS[:3])} ({version})"


def ptr(a: np.ndarray):
    """A pointer to ``a``'s data for ctypes that keeps ``a`` alive for the call (``ptr(c_gen_state(x))`` passes a
    temporary: with the bare address, a large one would be freed, unmapped, before the C loop writes to it)."""
    assert a.flags.c_contiguous
    return a.ctypes.data_as(ctypes.c_void_p)


def gen_state(first: np.ndarray) -> np.ndarray:
    """The generator kernel's state before its ``init``: ``X1`` the first sample, ``X2`` the default 0.01."""
    st = np.full((gen_kernel.N_STATE, first.size), np.nan)
    st[gen_kernel.X1] = first
    st[gen_kernel.X2] = gen.DEFAULT_X2_0
    return st


def c_gen_state(first: np.ndarray) -> np.ndarray:
    """The C loop's generator state: rows x1, x2 and the cached dx2 (set at the first sample)."""
    st = np.full((3, first.size), np.nan)
    st[0] = first
    st[1] = gen.DEFAULT_X2_0
    return st


def c_plan(n: int, dt: float, step: float) -> tuple[np.ndarray, np.ndarray]:
    """Sub-steps and their length before each of ``n`` samples every ``dt`` (none before the first), for the C
    loop: the plan the kernel makes itself (``refshaper.contract.integrators.substeps``)."""
    m, h = substeps(dt, step)
    n_sub = np.full(n, m, dtype=np.int64)
    hk = np.full(n, h)
    n_sub[0], hk[0] = 0, 0.0
    return n_sub, hk


def intervals(n: int, dt: float) -> np.ndarray:
    """The interval each sample closes, as the kernels' ``run`` takes them (0 for the first)."""
    out = np.full(n, dt)
    out[0] = 0.0
    return out
