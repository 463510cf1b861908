"""Section ``single``: one paper trajectory (exp2), the generator alone and the closed loop: numba against C and NumPy."""

from __future__ import annotations


import numpy as np

import naive
import refshaper
from refshaper.vehicles import closed_loop as cl
from refshaper.methods.generator import generator as gen
from refshaper.vehicles import _closed_loop_kernel as loop_kernel
from refshaper.methods.generator import _generator_kernel as gen_kernel
from refshaper.experiments import load_experiment, reference_signal

from .c_loops import c_gen_state, c_plan, gen_state, intervals, ptr
from .common import alternate, judged, scaled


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
         row("refshaper kernel `vehicles._closed_loop_kernel.run`", lp["kernel"]),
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
