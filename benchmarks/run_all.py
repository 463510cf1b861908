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
"""

from __future__ import annotations

import argparse
import ctypes
import datetime
import inspect
import json
import os
import platform
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT / "tests"))  # the one naive twin, shared with the tests

import naive  # noqa: E402

import numba  # noqa: E402
import refshaper  # noqa: E402
import refshaper.methods  # noqa: E402
from refshaper import closed_loop as cl  # noqa: E402
from refshaper.methods.generator import generator as gen  # noqa: E402
from refshaper._kernels import loop as loop_kernel  # noqa: E402
from refshaper.methods.generator import _generator_kernel as gen_kernel  # noqa: E402
from refshaper._kernels.contract import STREAM_SIGNATURE  # noqa: E402
from refshaper.methods.generator.generator_batch import generate_many  # noqa: E402
from refshaper.experiments import load_experiment, reference_signal, run_experiment  # noqa: E402
from refshaper.contract.integrators import substeps  # noqa: E402

#: The source tree measured: the one this process imported refshaper from; subprocesses get the same.
SRC = Path(refshaper.__file__).resolve().parents[1]
MISSIONS = ROOT.parent / "shared" / "data" / "missions"
#: The pre-change tree of the before/after section: version 0.1 (commit 448cedd) checked out beside this one.
DEFAULT_BASE = ROOT.parent / "base-0.1"
SECTIONS = ("single", "batch", "stream", "mc", "start", "base")
CFLAGS = ["-O3", "-march=native", "-ffp-contract=off", "-shared", "-fPIC"]
#: The targets of the speed issue ("Speed at the machine's limit") and, for the closed loop and the batch, of the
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


# ----------------------------------------------------------------------------------------------------
# timing
# ----------------------------------------------------------------------------------------------------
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


# ----------------------------------------------------------------------------------------------------
# the C loops
# ----------------------------------------------------------------------------------------------------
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


# ----------------------------------------------------------------------------------------------------
# the machine
# ----------------------------------------------------------------------------------------------------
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


# ----------------------------------------------------------------------------------------------------
# 1. one paper trajectory
# ----------------------------------------------------------------------------------------------------
def exp2_input():
    spec = load_experiment("exp2")
    rng = np.random.default_rng(0)
    _, chi_true = reference_signal(spec)
    chi = np.ascontiguousarray(chi_true + rng.normal(0.0, np.sqrt(0.1), chi_true.shape))
    return spec, chi_true, chi


def bench_single(so, quick):
    """One paper trajectory (exp2): generator only and full closed loop, ns per step, CPU and wall."""
    spec, chi_true, chi = exp2_input()
    n = chi.shape[0]
    rep = 5 if quick else 9
    res = {"steps": n - 1, "rep": rep}

    # --- generator: kernel, public function, C loops, NumPy per step
    gains = spec.gains.as_array()
    # the kernel's parameters as generate() sets them by default: Euler, step 1e-4 s (one step per sample here),
    # linear input hold (with one Euler step per sample every input hold is the same)
    p = np.array([*gains, spec.dt, float(gen.kernel_code("euler", "linear"))])
    dts = intervals(n, spec.dt)
    n_sub, h = c_plan(n, spec.dt, spec.dt)
    out_nb = np.empty((3, n, 3))  # the kernel's layout: rows x, dx, ddx, each (n, n_axes)
    out_c = np.empty((n, 3, 3))  # the C loops': sample-major
    out_c3 = np.empty((n, 3, 3))
    chi1 = np.ascontiguousarray(chi[:, :1])
    out_c1 = np.empty((n, 3, 1))
    gen_kernel.run(gen_state(chi[0]), dts, chi, p, out_nb)
    ref = refshaper.generate(spec.gains, chi, spec.dt)

    def c_sm():
        so.gen_run_sample_major(n, 3, ptr(c_gen_state(chi[0])), ptr(chi), ptr(gains), ptr(n_sub), ptr(h), ptr(out_c))

    def c_3():
        so.gen_run3(n, ptr(c_gen_state(chi[0])), ptr(chi), ptr(gains), ptr(n_sub), ptr(h), ptr(out_c3))

    def c_1():  # one axis alone: 3x this is the time without the axes' overlap
        so.gen_run_sample_major(n, 1, ptr(c_gen_state(chi1[0])), ptr(chi1), ptr(gains), ptr(n_sub), ptr(h),
                                ptr(out_c1))

    c_sm(), c_3(), c_1()
    res["gen_c_vs_numba_maxdiff"] = max(float(np.abs(out_c.transpose(1, 0, 2) - out_nb).max()),
                                        float(np.abs(out_c3.transpose(1, 0, 2) - out_nb).max()),
                                        float(np.abs(out_c1[:, :, 0] - out_nb[:, :, 0].T).max()))
    res["generate_vs_kernel_maxdiff"] = max(float(np.abs(getattr(ref, a) - out_nb[i]).max())
                                            for i, a in enumerate(("x1", "x2", "dx2")))
    tm = alternate({
        "kernel": lambda: gen_kernel.run(gen_state(chi[0]), dts, chi, p, out_nb),
        "generate": lambda: refshaper.generate(spec.gains, chi, spec.dt),
        "c_sample_major": c_sm,
        "c_3_registers": c_3,
        "c_1_axis": c_1,
    }, rep)
    m = 25_000  # the NumPy loop is run on the first 2.5 s

    def numpy_gen():
        return naive.generate(gains, chi[:m], spec.dt * np.arange(m), step=spec.dt, method="euler", hold="zoh")

    ref_np = np.stack(numpy_gen())
    res["gen_numpy_vs_numba_maxdiff"] = float(np.abs(ref_np - out_nb[:, :m]).max())
    tm["numpy"] = alternate({"numpy": numpy_gen}, 1 if quick else 2)["numpy"]
    tm["numpy"] = {k: v * n / m if k != "cores" else v for k, v in tm["numpy"].items()}
    res["gen"] = scaled(tm, 1e9 / (n - 1))

    # --- closed loop (exp2: canonical plant, pre-filter, Euler 1e-4): kernel, simulate, C, NumPy
    pre = spec.prefilter
    kw = dict(chi_true=chi_true, c1=spec.c1, c2=spec.c2, prefilter=pre.constant, tau1_0=pre.tau0,
              x2_0=spec.x2_0, plant=spec.plant, method=spec.method)
    r = refshaper.simulate(chi, spec.dt, spec.gains, **kw)
    s0 = np.concatenate([r.x1[0], r.x2[0], r.tau1[0], r.tau2[0], r.y1[0], r.y2[0]])
    g = spec.gains
    cfg = np.array([g.m1, g.k1, g.m2, g.k2, pre.constant.time_constant, 0.0, refshaper.constants.GRAVITY])
    c1, c2 = np.array(spec.c1), np.array(spec.c2)
    code = cl.PLANTS[spec.plant]
    euler = 0  # method code of refshaper._kernels.stepping: Euler, zero-order hold (one step per sample)
    y1_group = loop_kernel.R_Y1 // 3
    onb = np.empty((loop_kernel.N_GROUPS, n, 3))
    oc = np.empty((loop_kernel.N_GROUPS, n, 3))
    loop_kernel.run(s0.copy(), chi, cfg, c1, c2, 1, spec.dt, euler, code, onb)
    so.loop_run(n, ptr(s0.copy()), ptr(chi), ptr(cfg), ptr(c1), ptr(c2), 1, spec.dt, code, ptr(oc))
    res["loop_c_vs_numba_maxdiff"] = float(np.abs(oc - onb).max())
    res["loop_simulate_vs_kernel_maxdiff"] = float(np.abs(r.y1 - onb[y1_group]).max())
    tm = alternate({
        "kernel": lambda: loop_kernel.run(s0.copy(), chi, cfg, c1, c2, 1, spec.dt, euler, code, onb),
        "simulate": lambda: refshaper.simulate(chi, spec.dt, spec.gains, **kw),
        "c": lambda: so.loop_run(n, ptr(s0.copy()), ptr(chi), ptr(cfg), ptr(c1), ptr(c2), 1, spec.dt, code, ptr(oc)),
    }, rep)
    m = 10_000

    def numpy_loop():
        return naive.simulate(chi[:m], spec.dt, tuple(g.as_array()), c1=c1, c2=c2, T1=cfg[loop_kernel.C_T1],
                              T2=cfg[loop_kernel.C_T2], plant=spec.plant, method="euler", step=spec.dt, hold="zoh",
                              state0=s0)["y1"]

    res["loop_numpy_vs_numba_maxdiff"] = float(np.abs(numpy_loop() - onb[y1_group, :m]).max())
    tm["numpy"] = alternate({"numpy": numpy_loop}, 1)["numpy"]
    tm["numpy"] = {k: v * n / m if k != "cores" else v for k, v in tm["numpy"].items()}
    res["loop"] = scaled(tm, 1e9 / (n - 1))
    return res


# ----------------------------------------------------------------------------------------------------
# batch
# ----------------------------------------------------------------------------------------------------
def bench_batch(so, quick):
    """Batch: ns per channel-step, 1 and 2 threads, 10^3..10^5 channels, against the C loop (1 core)."""
    gains = refshaper.PAPER_GAINS_43
    p = gains.as_array()
    dt, step = 1e-2, 1e-4  # 100 Euler steps per sample
    total = 5e6 if quick else 2e7  # channel-steps per measurement
    rep = 2 if quick else 3
    rng = np.random.default_rng(1)
    rows = []
    threads = [1, 2] if numba.config.NUMBA_NUM_THREADS >= 2 else [1]
    # the input held between samples, as the C loop integrates it
    hold = {"hold": "zoh"} if "hold" in inspect.signature(generate_many).parameters else {}
    for n_ch in (1_000, 10_000, 100_000):
        n = max(3, int(round(total / (n_ch * 100))) + 1)
        chi = np.cumsum(rng.normal(0.0, 0.05, (1, n, n_ch)), axis=1)  # 1 signal x n_ch axes
        n_sub, h = c_plan(n, dt, step)
        steps = float(n_sub.sum()) * n_ch
        x = np.ascontiguousarray(chi[0])
        out_c = np.empty((n, 3, n_ch))

        def c_run():
            so.gen_run_sample_major(n, n_ch, ptr(c_gen_state(x[0])), ptr(x), ptr(p), ptr(n_sub), ptr(h), ptr(out_c))

        fns = {"c": c_run}
        for nt in threads:
            def nb(nt=nt):
                numba.set_num_threads(nt)
                generate_many(gains, chi, dt, step=step, **hold)
            fns[f"numba_{nt}"] = nb
        nb_out = generate_many(gains, chi, dt, step=step, **hold)
        c_run()
        diff = float(np.abs(out_c[:, 2, :].T - nb_out.dx2[0].T).max())
        tm = alternate(fns, rep)
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        rows.append({"channels": n_ch, "samples": n, "diff": diff,
                     **{k: v["wall"] / steps * 1e9 for k, v in tm.items()},
                     **{f"cpu_{k}": v["cpu"] / steps * 1e9 for k, v in tm.items()},
                     **{f"cores_{k}": v["cores"] for k, v in tm.items()}})
    return rows


# ----------------------------------------------------------------------------------------------------
# 3. streaming
# ----------------------------------------------------------------------------------------------------
@numba.njit(STREAM_SIGNATURE, _nrt=False)
def _noop_stream(buf, y, out):  # the call of a compiled stream kernel with nothing inside: the dispatch alone
    return True


def stream_methods():
    """The streams timed: name -> (factory of a fresh stream, nominal period, what it is)."""
    limits = refshaper.Limits(v_max=5, accel_max=3, jerk_max=4)
    return {
        "generator": (lambda x0: refshaper.Generator(refshaper.PAPER_GAINS_43, x0, dt=1e-4), 1e-4,
                      "`refshaper.Generator(PAPER_GAINS_43, x0, dt=1e-4)` (step 1e-4: one Euler step per update)"),
        "tracker": (lambda x0: refshaper.Tracker(limits, dt=0.01), 0.01,
                    "`refshaper.Tracker(Limits(v_max=5, accel_max=3, jerk_max=4), dt=0.01)`"),
        "lowpass": (lambda x0: refshaper.methods.create("lowpass").stream(dt=0.01), 0.01,
                    "`refshaper.methods.create(\"lowpass\").stream(dt=0.01)` (cutoff 10 Hz, exact)"),
    }


def bench_stream(quick):
    """Streaming: us per 3-axis update from Python (update_into, update), against Ruckig's update, per method."""
    n = 20_000 if quick else 100_000
    rep = 3 if quick else 7
    rng = np.random.default_rng(2)
    samples = np.cumsum(rng.normal(0.0, 0.01, (n, 3)), axis=0)
    arrays = [np.ascontiguousarray(s) for s in samples]  # 1-D float64 arrays, made before timing
    lists = samples.tolist()
    try:
        import ruckig
    except ImportError:
        ruckig = None
    res = {"n": n, "rep": rep, "methods": {},
           "ruckig_version": None if ruckig is None else getattr(ruckig, "__version__", "?")}

    def per_update(tm):
        return {k: {"cpu": v["cpu"] / n * 1e6, "wall": v["wall"] / n * 1e6} for k, v in tm.items()}

    for name, (make, dt, label) in stream_methods().items():
        out = np.empty((3, 3))

        def fresh():
            st = make(samples[0])
            st.update_into(arrays[0], out)  # the first sample opens the fast path
            return st

        def t_into():
            upd = fresh().update_into
            for s in arrays:
                upd(s, out)

        def t_update():
            upd = fresh().update
            for s in arrays:
                upd(s)

        def t_update_list():
            upd = fresh().update
            for s in lists:
                upd(s)

        fns = {"update_into": t_into, "update": t_update, "update_list": t_update_list}
        if ruckig is not None:
            def rk(new_target: bool, dt=dt):
                otg = ruckig.Ruckig(3, dt)
                inp, o = ruckig.InputParameter(3), ruckig.OutputParameter(3)
                inp.current_position = lists[0]
                inp.current_velocity = [0.0, 0.0, 0.0]
                inp.current_acceleration = [0.0, 0.0, 0.0]
                inp.target_position = lists[-1]
                inp.max_velocity = [5.0, 5.0, 5.0]
                inp.max_acceleration = [3.0, 3.0, 3.0]
                inp.max_jerk = [4.0, 4.0, 4.0]
                upd = otg.update
                if new_target:
                    for s in lists:
                        inp.target_position = s
                        upd(inp, o)
                        o.pass_to_input(inp)
                else:
                    for _ in lists:
                        upd(inp, o)
                        o.pass_to_input(inp)

            fns["ruckig_new_target"] = lambda: rk(True)
            fns["ruckig_same_target"] = lambda: rk(False)
        t_into()  # compile / load everything before timing
        tm = per_update(alternate(fns, rep))

        # where an update's time goes: its parts timed alone (CPU time, the timing loop's own cost subtracted)
        st = fresh()
        s, o = arrays[1], np.empty((3, 3))
        buf = st._fast[0]
        kern = st._kernel.stream
        parts = {
            "dispatch": lambda: _noop_stream(buf, s, o),
            "kernel": lambda: kern(buf, s, o),
            "asarray": lambda: np.asarray(s, dtype=np.float64),
            "empty": lambda: np.empty((3, 3)),
            "estimate": lambda: st._estimate(o),  # the method's own Estimate of the output rows
        }
        _noop_stream(buf, s, o)
        m = n

        def each(fn):
            c0 = time.process_time()
            for _ in range(m):
                fn()
            return (time.process_time() - c0) / m * 1e6

        empty = min(each(lambda: None) for _ in range(rep))
        pt = {k: max(0.0, min(each(f) for _ in range(rep)) - empty) for k, f in parts.items()}
        res["methods"][name] = {"label": label, "dt": dt, "t": tm, "parts": pt}
    return res


# ----------------------------------------------------------------------------------------------------
# 4. Monte Carlo
# ----------------------------------------------------------------------------------------------------
def sweep_args(n_seeds: int, out: Path) -> list[str]:
    return ["sweep", "exp2", "--seeds", str(n_seeds), "--out", str(out), "--no-plot", "--no-progress", "--no-html"]


def bench_mc(n_seeds: int, quick: bool):
    """Monte Carlo: ``refshaper sweep exp2 --seeds N`` end to end in a subprocess, cold and warm numba cache."""
    res = {"seeds": n_seeds, "args": " ".join(sweep_args(n_seeds, Path("DIR"))), "workers": os.cpu_count()}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        cache = tmp / "cache"
        res["cold"] = run_cli(sweep_args(n_seeds, tmp / "cold"), cache=cache)
        res["warm"] = fastest(run_cli(sweep_args(n_seeds, tmp / f"warm{i}"), cache=cache)
                              for i in range(1 if quick else 2))
        # the same with 2 seeds: wall = fixed + per seed x seeds, to scale a run of fewer than 1000 seeds
        res["small"] = fastest(run_cli(sweep_args(2, tmp / f"small{i}"), cache=cache) for i in range(1 if quick else 2))
    # where one run's time goes, in this process (run_experiment; the sweep may take another path)
    spec = load_experiment("exp2")
    run_experiment(spec, 0)
    import cProfile
    import pstats

    t0 = time.perf_counter()
    run_experiment(spec, 1)
    res["one_run"] = time.perf_counter() - t0
    prof = cProfile.Profile()
    prof.enable()
    run_experiment(spec, 1)
    prof.disable()
    st = pstats.Stats(prof)
    total = max(v[3] for v in st.stats.values())  # cumulative time of run_experiment
    shares = {}
    for (file, _, name), v in st.stats.items():
        for label, want in (("constraint checks (check_run)", "check_run"),
                            ("closed-loop kernel (_kernels.loop.run)", "run"),
                            ("noise (held_gaussian_noise)", "held_gaussian_noise"),
                            ("Table 2 indicators", "table2_indicators"), ("simulate, whole", "simulate")):
            if name == want and (want != "run" or Path(file).parts[-2:] == ("_kernels", "loop.py")):
                shares[label] = v[3] / total
    res["shares"] = shares
    res["steps"] = int(round(spec.duration / spec.dt))
    return res


# ----------------------------------------------------------------------------------------------------
# start-up: import and each command, cold and warm
# ----------------------------------------------------------------------------------------------------
IMPORT_PROBE = f"""
import sys, time, json
t0 = time.perf_counter()
import refshaper
t = time.perf_counter() - t0
print(json.dumps({{"import": t, "loaded": [m for m in {HEAVY!r} if m in sys.modules]}}))
"""


def commands() -> dict:
    """Label -> the arguments after ``refshaper`` (``{out}`` the output directory)."""
    mission = MISSIONS / "qgc_MissionPlanner.waypoints"
    cmds = {
        "run deterministic --no-figures": ["run", "deterministic", "--no-figures"],
        "sweep exp2 --seeds 4": ["sweep", "exp2", "--seeds", "4", "--no-progress"],
        f"smooth {mission.name} --no-plots": ["smooth", str(mission), "--no-plots"],
        "compare --scenario paper_clean --budget 1 --seeds 1 --no-plots --methods generator,tracker,kalman":
            ["compare", "--scenario", "paper_clean", "--budget", "1", "--seeds", "1", "--no-plots", "--methods",
             "generator,tracker,kalman"],
        # reproduce refuses --seeds 1 (a noisy experiment's spread needs two seeds): the smallest it takes
        "reproduce --seeds 2 --no-studies --no-figures": ["reproduce", "--seeds", "2", "--no-studies", "--no-figures"],
    }
    if not mission.exists():
        cmds = {k: v for k, v in cmds.items() if v[0] != "smooth"}
    return cmds


def previous_cold(text: str) -> dict:
    """The cold times of the start-up table of a previous docs/benchmarks.md (label -> (wall, CPU) s), if any."""
    out = {}
    for m in re.finditer(r"^\| `refshaper ([^`]+)` \| ([\d.]+) \| ([\d.]+) \|", text, re.MULTILINE):
        out[m.group(1)] = (float(m.group(2)), float(m.group(3)))
    return out


def bench_start(quick):
    """``import refshaper`` (fresh interpreter) and every command with an empty numba cache, then warm."""
    env = dict(os.environ, PYTHONPATH=str(SRC))
    rep = 3 if quick else 7
    # the bytecode compiled first: "cold" is an empty numba cache, not Python compiling the package's modules
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(SRC)], check=True, capture_output=True)
    imports, loaded, bare, whole = [], set(), [], []
    for _ in range(rep):  # alternated: the interpreter alone, then the interpreter importing refshaper
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", "pass"], env=env, check=True)
        bare.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        p = subprocess.run([sys.executable, "-c", IMPORT_PROBE], env=env, check=True, capture_output=True, text=True)
        whole.append(time.perf_counter() - t0)
        d = json.loads(p.stdout.strip().splitlines()[-1])
        imports.append(d["import"])
        loaded |= set(d["loaded"])
    res = {"import": min(imports), "process": min(whole), "bare": min(bare), "loaded": sorted(loaded), "cmds": {}}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for i, (label, args) in enumerate(commands().items()):
            cache = tmp / f"cache{i}"  # a fresh numba cache for each command
            try:
                cold = run_cli([*args, "--out", str(tmp / f"out{i}-cold")], cache=cache, cwd=tmp)
                warm = fastest(run_cli([*args, "--out", str(tmp / f"out{i}-warm{k}")], cache=cache, cwd=tmp)
                               for k in range(1 if quick else 2))
            except RuntimeError as e:  # one failing command does not lose the others' figures
                print(e, file=sys.stderr)
                res["cmds"][label] = {"error": str(e).splitlines()[-1]}
                continue
            print(f"  {label}: cold {cold['wall']:.1f} s (CPU {cold['cpu']:.1f}), warm {warm['wall']:.1f} s "
                  f"(CPU {warm['cpu']:.1f})", file=sys.stderr)
            res["cmds"][label] = {"cold": cold, "warm": warm}
    return res


# ----------------------------------------------------------------------------------------------------
# before / after: the same small timing script on the pre-change tree and on this one
# ----------------------------------------------------------------------------------------------------
BEFORE_AFTER_PROBE = """
import json, sys, time
import numpy as np
K, M = int(sys.argv[1]), int(sys.argv[2])
import refshaper
from refshaper.experiments import load_experiment, reference_signal, run_experiment
spec = load_experiment("exp2")
t, chi_true = reference_signal(spec)
chi = np.ascontiguousarray(chi_true + np.random.default_rng(0).normal(0.0, 0.1 ** 0.5, chi_true.shape))
rows = [np.ascontiguousarray(r) for r in chi[:M]]


def best(fn, k):
    cpu = wall = float("inf")
    for _ in range(k):
        c0, t0 = time.process_time(), time.perf_counter()
        fn()
        wall, cpu = min(wall, time.perf_counter() - t0), min(cpu, time.process_time() - c0)
    return {"cpu": cpu, "wall": wall}


def updates():
    upd = refshaper.Generator(spec.gains, chi[0], dt=spec.dt).update
    for s in rows:
        upd(s)


out = {}
for name, fn, k in (("generate", lambda: refshaper.generate(spec.gains, chi, spec.dt), K),
                    ("run_experiment", lambda: run_experiment(spec, 0), max(1, K // 2)),
                    ("update", updates, K)):
    fn()  # compiled, or loaded from the cache
    out[name] = best(fn, k)
out["update"] = {k: v / M * 1e6 for k, v in out["update"].items()}
print(json.dumps({"version": refshaper.__version__, **out}))
"""


def bench_base(base: Path, quick):
    """The same timings on the pre-change tree ``base`` and on this one, in subprocesses, old and new alternated."""
    trees = {"old": base / "src", "new": SRC}  # the old one run from a copy: nothing is written into the base tree
    rounds = 2 if quick else 5
    k, m = (3, 20_000) if quick else (5, 100_000)
    res = {"base": str(base), "rounds": rounds, "k": k, "m": m, "t": {v: {} for v in trees}, "version": {}}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        trees["old"] = shutil.copytree(trees["old"], tmp / "old-src",
                                       ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc"))

        def probe(v):
            env = dict(os.environ, PYTHONPATH=str(trees[v]), NUMBA_CACHE_DIR=str(tmp / f"cache-{v}"))
            p = subprocess.run([sys.executable, "-c", BEFORE_AFTER_PROBE, str(k), str(m)], env=env, capture_output=True,
                               text=True, cwd=tmp)
            if p.returncode != 0:
                raise RuntimeError(f"before/after probe on {trees[v]} failed:\n{p.stderr[-2000:]}")
            return json.loads(p.stdout.strip().splitlines()[-1])

        def cli(v, i):
            return run_cli(["run", "deterministic", "--no-figures", "--out", str(tmp / f"run-{v}-{i}")], src=trees[v],
                           cache=tmp / f"cache-{v}", cwd=tmp)

        # the first command on each tree fills its numba cache: timed, the cold start (the bytecode compiled first)
        for v in trees:
            subprocess.run([sys.executable, "-m", "compileall", "-q", str(trees[v])], check=True, capture_output=True)
            res["t"][v]["cli_cold"] = cli(v, "cold")
            probe(v)
        for i in range(rounds):
            for v in (("old", "new") if i % 2 == 0 else ("new", "old")):
                d = probe(v)
                res["version"][v] = d.pop("version")
                d["cli"] = cli(v, i)
                for name, val in d.items():
                    cur = res["t"][v].setdefault(name, {"cpu": float("inf"), "wall": float("inf")})
                    for q in ("cpu", "wall"):
                        cur[q] = min(cur[q], val[q])
    return res


# ----------------------------------------------------------------------------------------------------
# the report
# ----------------------------------------------------------------------------------------------------
def report_single(s, compiler) -> list[str]:
    g, lp = s["gen"], s["loop"]
    c_best = {q: min(g["c_sample_major"][q], g["c_3_registers"][q]) for q in ("cpu", "wall")}
    c_name = "c_3_registers" if g["c_3_registers"]["cpu"] <= g["c_sample_major"]["cpu"] else "c_sample_major"

    def row(label, d):
        return f"| {label} | {d['cpu']:.0f} | {d['wall']:.0f} |"

    def ratio(label, a, b, key=None, fmt=".2f"):
        cells = []
        for q in ("cpu", "wall"):
            r = a[q] / b[q]
            cells.append(judged(r, key) if key else f"{r:{fmt}}")
        return f"| {label} | {cells[0]} | {cells[1]} |"

    L = ["## Single trajectory: `refshaper.generate` on the paper's polyline against plain C", "",
         f"exp2's conditions: the polyline (38) with its noise, 25 s every 1e-4 s ({s['steps']:,} steps), 3 axes, "
         "explicit Euler with one step of 1e-4 s per sample. ns per step (all three axes), best of "
         f"{s['rep']} calls each, the implementations called in turn; process CPU time and wall time.", "",
         "| implementation | CPU ns/step | wall ns/step |", "|---|---:|---:|",
         row("refshaper kernel `methods.generator._generator_kernel.run` (state and output arrays made beforehand)", g["kernel"]),
         row("refshaper public call `refshaper.generate(gains, chi, dt)` (checks, allocation, the `Series`)",
             g["generate"]),
         row("C: `gen_run_sample_major`, the three axes stepped together in one loop", g["c_sample_major"]),
         row("C: `gen_run3`, the same with the three axes unrolled and held in registers", g["c_3_registers"]),
         row("C: `gen_run_sample_major` on one axis alone, times 3 (no overlap of the axes)",
             {q: 3 * g["c_1_axis"][q] for q in ("cpu", "wall")}),
         row("NumPy per step (the naive twin `tests/naive.py`, timed on the first 2.5 s)", g["numpy"]), "",
         f"C reference below: the faster C loop (`{c_name}` by CPU time, the minimum of the two per column).", "",
         "| ratio | CPU time | wall time |", "|---|---:|---:|",
         ratio("`generate` / C", g["generate"], c_best, "generate_vs_c"),
         ratio("kernel / C", g["kernel"], c_best),
         ratio("`generate` / kernel (what the public call adds)", g["generate"], g["kernel"], "generate_vs_kernel"),
         ratio("C, 3 axes together / 3 x one axis (below 1: the processor overlaps the axes' chains)",
               g["c_sample_major"], {q: 3 * g["c_1_axis"][q] for q in ("cpu", "wall")}),
         ratio("NumPy per step / kernel", g["numpy"], g["kernel"], fmt=".0f"), "",
         "Verdicts in both columns; the CPU time is the one robust to other processes on the other core (the wall "
         "time also counts the time this process waited for a core, see Machine).", "",
         f"The C loops (`benchmarks/c/kernels.c`) are compiled here with `{compiler}`: `-O3 -march=native`, "
         "floating-point contraction off so that the arithmetic is numba's (no FMA without fastmath), and they call "
         "the same libm `tanh` as numba, so they compute the same numbers: max difference C vs numba "
         f"{s['gen_c_vs_numba_maxdiff']:.1e}, `generate` vs the kernel {s['generate_vs_kernel_maxdiff']:.1e}, NumPy "
         f"vs numba {s['gen_numpy_vs_numba_maxdiff']:.1e}. The loops step the three axes together: per sample the "
         "three independent chains (two `tanh` each) are in one loop body, so the out-of-order core overlaps them "
         "(the ratio '3 axes together / 3 x one axis' above), and `gen_run3` also keeps the state in registers. Each "
         "step costs six `tanh`, which dominate; a faster C loop would need another `tanh` (a vectorised one, or "
         "`-ffast-math`), which changes the numbers.", "",
         "### Closed loop (exp2: canonical plant, pre-filter, Euler 1e-4; 18 states, 27 recorded outputs)", "",
         "| implementation | CPU ns/step | wall ns/step |", "|---|---:|---:|",
         row("refshaper kernel `_kernels.loop.run`", lp["kernel"]),
         row("refshaper public call `refshaper.simulate`", lp["simulate"]),
         row("C loop `loop_run`, same equations", lp["c"]),
         row("NumPy per step (`tests/naive.py`, timed on the first 1 s)", lp["numpy"]), "",
         "| ratio | CPU time | wall time |", "|---|---:|---:|",
         ratio("kernel / C", lp["kernel"], lp["c"], "loop_vs_c"),
         ratio("`simulate` / C", lp["simulate"], lp["c"]),
         ratio("NumPy per step / kernel", lp["numpy"], lp["kernel"], fmt=".0f"), "",
         f"Same numbers: C vs numba max difference {s['loop_c_vs_numba_maxdiff']:.1e} (all 27 recorded columns), "
         f"`simulate` vs the kernel {s['loop_simulate_vs_kernel_maxdiff']:.1e}, NumPy vs numba "
         f"{s['loop_numpy_vs_numba_maxdiff']:.1e}.", ""]
    return L


def report_batch(batch, capacity) -> list[str]:
    L = ["## Batch: many independent channels (`refshaper.methods.generator.generator_batch.generate_many`)", "",
         "ns per channel-step (wall); 100 Euler steps of 1e-4 s per sample, the sample held over them (zero-order "
         "hold); the C loop is the same sample-major loop on one core.", "",
         "| channels | samples | C loop, 1 core | numba, 1 thread | numba, 2 threads | numba 1 thread / C | speed-up 1 -> 2 | cores the 2-thread run got (CPU/wall) |",
         "|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in batch:
        two = r.get("numba_2", float("nan"))
        L.append(f"| {r['channels']:,} | {r['samples']} | {r['c']:.2f} | {r['numba_1']:.2f} | {two:.2f} | "
                 f"{judged(r['numba_1'] / r['c'], 'batch_vs_c')} | {judged(r['numba_1'] / two, 'speedup')} | "
                 f"{r.get('cores_numba_2', float('nan')):.2f} |")
    L += ["", f"Max difference numba vs C over all channels: {max(r['diff'] for r in batch):.1e}.", ""]
    if capacity:
        L += [f"Cores the machine gave around these runs (see Machine): {', '.join(f'{c:.2f}' for c in capacity)} of 2; "
              "the speed-up 1 -> 2 threads cannot exceed this.", ""]
    return L


def report_stream(st) -> list[str]:
    rv = st["ruckig_version"]
    L = ["## Streaming: one 3-axis update from Python", "",
         f"us per update, {st['n']:,} updates of a random walk per timing, best of {st['rep']}, every call of a method "
         "and Ruckig's timed in turn; ndarray samples made beforehand (`update(list)`: Python lists). "
         "Verdicts on CPU time. "
         + (f"Ruckig {rv}: `Ruckig(3, dt)` with the same nominal period and the tracker's limits (5, 3, 4) per axis, "
            "`update(inp, out)` then `out.pass_to_input(inp)`; 'new target' sets the target to each sample (a new "
            "trajectory every call, what a generator following a stream does), 'same target' samples one trajectory."
            if rv else "Ruckig is not installed: no comparison."), ""]
    hdr = "| method | `update_into(sample, out)` | `update(sample)` | `update(list)` |"
    sep = "|---|---:|---:|---:|"
    if rv:
        hdr += " Ruckig, new target | Ruckig, same target | `update_into` / Ruckig new target |"
        sep += "---:|---:|---:|"
    L += [hdr, sep]
    for name, m in st["methods"].items():
        t = m["t"]
        cells = [f"CPU {judged(t['update_into']['cpu'], 'update_into_us', unit=' us')}, wall "
                 f"{t['update_into']['wall']:.2f}",
                 f"CPU {judged(t['update']['cpu'], 'update_us', unit=' us')}, wall {t['update']['wall']:.2f}",
                 f"{t['update_list']['cpu']:.2f}"]
        if rv:
            cells += [f"{t['ruckig_new_target']['cpu']:.2f}", f"{t['ruckig_same_target']['cpu']:.2f}",
                      f"{t['update_into']['cpu'] / t['ruckig_new_target']['cpu']:.2f}"]
        L.append(f"| {m['label']} | " + " | ".join(cells) + " |")
    L += ["", "Where an update's time goes (CPU us, each part timed alone, the timing loop's own cost subtracted): "
          "'dispatch' is a call of a compiled function with the stream kernels' typed signature that does nothing "
          "(numba's dispatcher: type-checking and unboxing three arrays); 'kernel' the method's own compiled stream "
          "call (dispatch + the step); the rest of `update_into` is the Python method (attribute look-ups, the fast-"
          "path test); `update` adds `np.asarray` of the sample, `np.empty` of the result and the `Estimate` of "
          "three row views.", "",
          "| method | dispatch | step (kernel - dispatch) | Python in `update_into` | `np.asarray` | `np.empty` | `Estimate` | rest of `update` |",
          "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for name, m in st["methods"].items():
        p, t = m["parts"], m["t"]
        py_into = t["update_into"]["cpu"] - p["kernel"]
        rest = t["update"]["cpu"] - p["kernel"] - p["asarray"] - p["empty"] - p["estimate"]
        L.append(f"| {name} | {p['dispatch']:.2f} | {p['kernel'] - p['dispatch']:.2f} | {py_into:.2f} | "
                 f"{p['asarray']:.2f} | {p['empty']:.2f} | {p['estimate']:.2f} | {rest:.2f} |")
    return L + [""]


def report_mc(mc, single) -> list[str]:
    warm, cold = mc["warm"], mc["cold"]
    L = ["## Monte Carlo: `refshaper sweep exp2` end to end", "",
         f"`python -m refshaper {mc['args']}` in a subprocess (whatever path the sweep takes; all "
         f"{mc['workers']} local cores by default; no plot, no HTML report, no progress bar), first with an empty "
         "numba cache (cold: every kernel compiled), then again with that cache (warm). CPU: the process and its "
         "workers.", "",
         "| seeds | cold wall (s) | cold CPU (s) | warm wall (s) | warm CPU (s) | warm wall per seed (ms) |",
         "|---:|---:|---:|---:|---:|---:|",
         f"| {mc['seeds']} | {cold['wall']:.1f} | {cold['cpu']:.1f} | {warm['wall']:.1f} | {warm['cpu']:.1f} | "
         f"{warm['wall'] / mc['seeds'] * 1e3:.1f} |", ""]
    if mc["seeds"] == 1000:
        L += [f"1000 seeds, warm, wall: {judged(warm['wall'], 'mc_1000_s', '.1f', ' s')}.", ""]
    else:
        small = mc["small"]["wall"]
        per = (warm["wall"] - small) / (mc["seeds"] - 2) if mc["seeds"] > 2 else float("nan")
        L += [f"Measured on {mc['seeds']} seeds, not 1000, so no verdict. With 2 seeds (warm) the same command takes "
              f"{small:.1f} s; taking wall = fixed + per seed x seeds through the two, per seed {per * 1e3:.0f} ms, "
              f"fixed {small - 2 * per:.1f} s, and 1000 seeds would take about {small + 998 * per:.0f} s (target "
              f"<= {TARGETS['mc_1000_s']:g} s; a rough estimate from small runs).", ""]
    L += [f"One run in this process (`run_experiment(exp2)`): {mc['one_run']:.2f} s; its profile (`cProfile`, share "
          "of the run): " + "; ".join(f"{k} {v:.0%}" for k, v in mc["shares"].items()) + "."]
    if single is not None:
        c = single["loop"]["c"]["cpu"]
        L.append(f"Lower bound from the C closed loop above alone: 1000 x {mc['steps']:,} steps x {c:.0f} ns = "
                 f"{1000 * mc['steps'] * c * 1e-9:.0f} s of CPU, {1000 * mc['steps'] * c * 1e-9 / 2:.0f} s on 2 fully "
                 "available cores.")
    return L + [""]


def report_start(start, prev) -> list[str]:
    loaded = start["loaded"]
    bad = [m for m in MUST_NOT_LOAD if m in loaded]
    L = ["## Start-up: `import refshaper` and each command, cold and warm", "",
         f"- `import refshaper` in a fresh interpreter: {judged(start['import'], 'import_s', '.3f', ' s')} (timed inside "
         f"the process; the whole `python -c \"import refshaper\"` {start['process']:.3f} s against "
         f"{start['bare']:.3f} s for `python -c pass`; best of several).",
         f"- heavy modules it loads, of {', '.join(HEAVY)}: {', '.join(loaded) if loaded else 'none'}"
         + (f" (**missed**: {', '.join(bad)} must not be loaded)" if bad else
            f" (met: none of {', '.join(MUST_NOT_LOAD)})") + ".", "",
         "Each command as `python -m refshaper ... --out DIR` in a fresh process: cold with an empty numba cache (a "
         "fresh `NUMBA_CACHE_DIR` per command: every kernel it uses compiled), then warm (the same cache). CPU: the "
         "process and the processes it waited for. Cold - warm CPU is the compile time, to keep from growing"
         + ("; the last columns are the cold times in the file this run replaced." if prev else "."), "",
         "| command | cold wall (s) | cold CPU (s) | warm wall (s) | warm CPU (s) | compile: cold - warm CPU (s) |"
         + (" cold wall before (s) | cold CPU before (s) |" if prev else ""),
         "|---|---:|---:|---:|---:|---:|" + ("---:|---:|" if prev else "")]
    for label, d in start["cmds"].items():
        if "error" in d:
            L.append(f"| `refshaper {label}` | failed: {d['error']} | | | | |" + (" | |" if prev else ""))
            continue
        c, w = d["cold"], d["warm"]
        row = (f"| `refshaper {label}` | {c['wall']:.1f} | {c['cpu']:.1f} | {w['wall']:.1f} | {w['cpu']:.1f} | "
               f"{c['cpu'] - w['cpu']:.1f} |")
        if prev:
            row += " {:.1f} | {:.1f} |".format(*prev[label]) if label in prev else " - | - |"
        L.append(row)
    return L + [""]


def report_base(b) -> list[str]:
    o, n = b["t"]["old"], b["t"]["new"]
    labels = {"generate": "`refshaper.generate(gains, chi, dt)` on exp2's polyline (s)",
              "run_experiment": "one exp2 run, `run_experiment(spec, 0)` (simulate, checks, indicators) (s)",
              "update": "`Generator(gains, x0, dt=1e-4).update(ndarray)` (us per update)",
              "cli": "`refshaper run deterministic --no-figures`, warm cache, whole process (s)",
              "cli_cold": "the same, cold (empty numba cache, once each) (s)"}
    L = ["## Before / after: the pre-change tree against this one", "",
         f"The same timing script on `{b['base']}/src` (refshaper {b['version'].get('old', '?')}, \"old\"; run from "
         f"a copy) and on this tree (refshaper {b['version'].get('new', '?')}, \"new\"), each in its own subprocesses "
         "with its own numba cache (filled first by the cold run of the last row), old and new alternated, "
         f"{b['rounds']} rounds; best over the rounds of the best of {b['k']} calls in each (`update`: {b['m']:,} "
         "updates). CPU: process CPU time inside the script; for the commands, of the process.", "",
         "| what | old CPU | new CPU | new / old CPU | old wall | new wall | new / old wall |",
         "|---|---:|---:|---:|---:|---:|---:|"]
    for k, label in labels.items():
        if k not in o:
            continue
        f = ".2f" if k == "update" else ".3f"
        L.append(f"| {label} | {o[k]['cpu']:{f}} | {n[k]['cpu']:{f}} | {n[k]['cpu'] / o[k]['cpu']:.2f} | "
                 f"{o[k]['wall']:{f}} | {n[k]['wall']:{f}} | {n[k]['wall'] / o[k]['wall']:.2f} |")
    return L + ["", "Below 1 the new code is faster. Differences within a few per cent are the machine's noise "
                "(compare the spread of the figures above between runs).", ""]


def report(res, args, wall, load, capacity, compiler, blocks, prev) -> str:
    now = datetime.datetime.now(datetime.timezone.utc)
    L = ["# Benchmarks", "",
         f"Produced by `{res['command']}` on {now:%Y-%m-%d %H:%M} UTC in {wall:.0f} s"
         f"{' (--quick: fewer repetitions, smaller sizes; not for the record)' if args.quick else ''}. "
         "Every ratio compares two figures measured in this same run; timings are the best of several repetitions "
         "(process CPU time and wall time), compared implementations timed alternately. Verdicts: 'met' or "
         "'**missed**' against the targets of the speed issue.", "",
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
    text = report(res, args, wall, (load0, os.getloadavg()), capacity, compiler, blocks, prev)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    out_path.write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
