"""The C core's update against the numba batch kernel and Ruckig's Python update; writes docs/benchmarks.md (c_core).

One run, on one input: a 3-axis target sampled at 100 Hz for 10^4 s (10^6 samples: sinusoids, a step every 20 s on
average, white noise of 2 cm), the limits (8 m/s, 3 m/s^2, 4 m/s^3) of PX4's default multicopter.

* **C**: ``c/tests/bench.c`` (built by ``make -C c``, -O2 -ffp-contract=off) times every ``rs_tracker_update`` with
  ``clock_gettime``: p50, p99, p99.9 and max ns per 3-axis update over the 10^6; the outputs of the timed run are
  checked bitwise against ``rs.track`` on the same input (the timed code computes the kernel's numbers).
* **numba**: the kernel's batch loop alone (``_tracker_kernel.run_with_jerk``, what ``rs_tracker_update`` computes:
  the C core publishes no output standard deviations) and ``rs.track`` (which also computes the output's standard
  deviations and the predictor's records) over the same 10^6 samples, time per sample (batch: no per-call overhead).
* **Ruckig** (its Python package, community edition: the C++ library called through its Python binding, so each
  call includes the binding's overhead): ``Ruckig.update`` per sample, the target position each new sample, the same
  limits, as ``refshaper.baselines.ruckig_online``; 10^4 calls, each timed.
* the paper's generator likewise (C ``rs_generator_update`` against ``rs.generate``), Euler at 1e-4 s: 100 steps
  per 0.01 s sample, 10^5 samples.

The implementations run in turn, ``--repeat`` times; the table keeps the best mean and the distribution of the best
run. The load average is stated: the machine is shared.

    python benchmarks/c_core_bench.py [--repeat 3] [--out docs/benchmarks.md]
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import refshaper as rs
from refshaper.methods.tracker import _tracker_kernel as kernel
from refshaper.output.markdown import replace_block

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "c"))
import rs_ctypes  # noqa: E402

DT = 0.01
LIMITS = (8.0, 3.0, 4.0)
GAINS = rs.PAPER_GAINS_39


def target(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = DT * np.arange(n)[:, None]
    x = 4.0 * np.sin(0.3 * t + rng.uniform(0, 6, 3)) + 2.0 * np.sin(1.1 * t + rng.uniform(0, 6, 3))
    steps = np.where(rng.random((n, 3)) < DT / 20.0, rng.uniform(-10, 10, (n, 3)), 0.0)
    return np.ascontiguousarray(x + np.cumsum(steps, axis=0) + rng.normal(0.0, 0.02, (n, 3)))


def c_run(bench: Path, kind: str, signal: np.ndarray, tmp: Path, check: bool) -> tuple[dict, np.ndarray | None]:
    src = tmp / f"{kind}_signal.f64"
    signal.tofile(src)
    args = [str(bench), kind, str(src), str(signal.shape[0]), repr(DT)]
    args += [repr(v) for v in LIMITS] if kind == "tracker" else [repr(GAINS.m1), repr(GAINS.k1), repr(GAINS.m2),
                                                                 repr(GAINS.k2), "1e-4"]
    out = tmp / f"{kind}_out.f64"
    if check:
        args.append(str(out))
    line = subprocess.run(args, check=True, capture_output=True, text=True).stdout.split()
    stats = {line[i]: float(line[i + 1]) for i in range(0, len(line), 2)}
    res = np.fromfile(out).reshape(signal.shape[0], 3, 3) if check else None
    return stats, res


def ruckig_times(signal: np.ndarray) -> np.ndarray:
    import ruckig as rk

    otg = rk.Ruckig(3, DT)
    inp, out = rk.InputParameter(3), rk.OutputParameter(3)
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [[v] * 3 for v in LIMITS]
    inp.synchronization = rk.Synchronization.No
    inp.current_position = signal[0].tolist()
    rows = [s.tolist() for s in signal]
    ns = np.empty(len(rows), dtype=np.int64)
    clock = time.perf_counter_ns
    for k, s in enumerate(rows):
        t0 = clock()
        inp.target_position = s
        otg.update(inp, out)
        out.pass_to_input(inp)
        ns[k] = clock() - t0
    return ns


def python_update_times(signal: np.ndarray) -> np.ndarray:
    st = rs.Tracker(rs.Limits(*LIMITS), dt=DT)
    ns = np.empty(signal.shape[0], dtype=np.int64)
    clock = time.perf_counter_ns
    for k in range(signal.shape[0]):
        s = signal[k]
        t0 = clock()
        st.update(s)
        ns[k] = clock() - t0
    return ns


def dist(ns: np.ndarray) -> dict:
    q = np.sort(ns)
    n = q.size
    return {"mean": float(q.mean()), "p50": float(q[n // 2]), "p99": float(q[int(0.99 * n)]),
            "p999": float(q[int(0.999 * n)]), "max": float(q[-1])}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=1_000_000)
    ap.add_argument("--generator-samples", type=int, default=100_000)
    ap.add_argument("--ruckig-samples", type=int, default=10_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "docs" / "benchmarks.md"))
    args = ap.parse_args(argv)
    started = time.perf_counter()
    load0 = os.getloadavg()
    x = target(args.samples)
    xg = x[:args.generator_samples]
    lim = rs.Limits(*LIMITS)
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        rs_ctypes.build(tmp, target=str(tmp / "bench"))
        bench = tmp / "bench"
        # equality first: the timed C run against the numba kernel on the same input
        _, c_out = c_run(bench, "tracker", x, tmp, check=True)
        py = rs.track(lim, x, DT)
        same = all(np.array_equal(c_out[:, i].view(np.uint64), getattr(py, n).view(np.uint64))
                   for i, n in enumerate(("x", "dx", "ddx")))
        _, g_out = c_run(bench, "generator", xg, tmp, check=True)
        pg = rs.generate(GAINS, xg, DT, x1_0=xg[0], step=1e-4)
        same_g = all(np.array_equal(g_out[:, i].view(np.uint64), getattr(pg, n).view(np.uint64))
                     for i, n in enumerate(("x1", "x2", "dx2")))
        gen = rs.TrackingGenerator(lim, dt=DT)
        iv = np.full(x.shape[0], DT)
        iv[0] = 0.0
        kout, kjerk = np.empty((3, x.shape[0], 3)), np.empty((x.shape[0], 3))
        kernel.run_with_jerk(gen.initial_state(x[0]), iv[:10], x[:10], gen.params(), kout[:, :10], kjerk[:10])
        best: dict = {}
        for _ in range(args.repeat):  # the implementations in turn
            c_stats, _ = c_run(bench, "tracker", x, tmp, check=False)
            if "c" not in best or c_stats["cpu"] < best["c"]["cpu"]:
                best["c"] = c_stats
            st, pk = gen.initial_state(x[0]), gen.params()
            t0, c0 = time.perf_counter(), time.process_time()
            kernel.run_with_jerk(st, iv, x, pk, kout, kjerk)
            best["kernel"] = min(best.get("kernel", np.inf), (time.perf_counter() - t0) / x.shape[0] * 1e9)
            best["kernel_cpu"] = min(best.get("kernel_cpu", np.inf), (time.process_time() - c0) / x.shape[0] * 1e9)
            t0, c0 = time.perf_counter(), time.process_time()
            rs.track(lim, x, DT)
            best["numba"] = min(best.get("numba", np.inf), (time.perf_counter() - t0) / x.shape[0] * 1e9)
            best["numba_cpu"] = min(best.get("numba_cpu", np.inf), (time.process_time() - c0) / x.shape[0] * 1e9)
            r = dist(ruckig_times(x[:args.ruckig_samples]))
            if "ruckig" not in best or r["mean"] < best["ruckig"]["mean"]:
                best["ruckig"] = r
            u = dist(python_update_times(x[:args.ruckig_samples]))
            if "update" not in best or u["mean"] < best["update"]["mean"]:
                best["update"] = u
            g_stats, _ = c_run(bench, "generator", xg, tmp, check=False)
            if "cg" not in best or g_stats["cpu"] < best["cg"]["cpu"]:
                best["cg"] = g_stats
            t0, c0 = time.perf_counter(), time.process_time()
            rs.generate(GAINS, xg, DT, x1_0=xg[0], step=1e-4)
            best["numba_g"] = min(best.get("numba_g", np.inf), (time.perf_counter() - t0) / xg.shape[0] * 1e9)
            best["numba_g_cpu"] = min(best.get("numba_g_cpu", np.inf),
                                      (time.process_time() - c0) / xg.shape[0] * 1e9)
    load1 = os.getloadavg()
    cc = rs_ctypes.compiler()
    version = subprocess.run([cc, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    c, rk, up, cg = best["c"], best["ruckig"], best["update"], best["cg"]
    verdict = "met" if c["cpu"] <= best["kernel_cpu"] else "**missed**"
    lines = [
        f"Measured by `python benchmarks/c_core_bench.py --repeat {args.repeat}` on "
        f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC (Python {platform.python_version()}, "
        f"refshaper {rs.__version__}, C: `{cc}` -O2 -ffp-contract=off, {version}); load average (1, 5, 15 min) "
        f"{', '.join(f'{v:.2f}' for v in load0)} at the start, {', '.join(f'{v:.2f}' for v in load1)} at the end "
        f"(2 cores shared with other work: the tails include other processes' time slices). Input: a 3-axis target at "
        f"100 Hz (sinusoids, steps, 2 cm noise), limits {LIMITS} (m/s, m/s^2, m/s^3); the implementations in turn, "
        f"best of {args.repeat} runs.",
        "",
        "| what | calls | CPU mean | wall mean | p50 | p99 | p99.9 | max |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
        f"| C `rs_tracker_update`, 3 axes (ns) | {int(c['n']):,} | {c['cpu']:.0f} | {c['mean']:.0f} | {c['p50']:.0f} | "
        f"{c['p99']:.0f} | {c['p999']:.0f} | {c['max']:.0f} |",
        f"| numba kernel alone (`run_with_jerk`), per 3-axis sample (ns) | {x.shape[0]:,} | {best['kernel_cpu']:.0f} | "
        f"{best['kernel']:.0f} | | | | |",
        f"| numba batch `rs.track` (with the output's std), per 3-axis sample (ns) | {x.shape[0]:,} | "
        f"{best['numba_cpu']:.0f} | {best['numba']:.0f} | | | | |",
        f"| Ruckig `update`, Python package (ns, per call through its binding) | {args.ruckig_samples:,} | | "
        f"{rk['mean']:.0f} | {rk['p50']:.0f} | {rk['p99']:.0f} | {rk['p999']:.0f} | {rk['max']:.0f} |",
        f"| Python `rs.Tracker.update` (ns) | {args.ruckig_samples:,} | | {up['mean']:.0f} | {up['p50']:.0f} | "
        f"{up['p99']:.0f} | {up['p999']:.0f} | {up['max']:.0f} |",
        f"| C `rs_generator_update`, 3 axes, 100 Euler steps (ns) | {int(cg['n']):,} | {cg['cpu']:.0f} | "
        f"{cg['mean']:.0f} | {cg['p50']:.0f} | {cg['p99']:.0f} | {cg['p999']:.0f} | {cg['max']:.0f} |",
        f"| numba batch `rs.generate`, per 3-axis sample (ns) | {xg.shape[0]:,} | {best['numba_g_cpu']:.0f} | "
        f"{best['numba_g']:.0f} | | | | |",
        "",
        f"The default predictor is the bank (C `RS_TRK_DEFAULT_BANK`, numba `PREDICTOR`). The C tracker update: "
        f"{c['cpu'] / best['kernel_cpu']:.2f} x the numba kernel's per-sample CPU time (target <= 1: {verdict}; "
        f"{c['mean'] / best['kernel']:.2f} x in wall time; {c['cpu'] / best['numba_cpu']:.2f} x `rs.track`'s, which "
        f"also records the predictor's estimate and computes the output's standard deviations), its p50 "
        f"{rk['p50'] / c['p50']:.1f} times "
        f"below Ruckig's Python update's, whose figure is the "
        f"binding's as much as Ruckig's own (its C++ core is not timed here). The C generator: "
        f"{cg['cpu'] / best['numba_g_cpu']:.2f} x its numba kernel's CPU time. The timed C runs give the numba "
        f"kernels' numbers bit for bit: tracker {'yes' if same else '**no**'}, generator "
        f"{'yes' if same_g else '**no**'}. The clock's own "
        f"cost, {c['clock']:.0f} ns, is inside each C figure. Whole run: {time.perf_counter() - started:.0f} s.",
    ]
    replace_block(args.out, "c_core", "\n".join(lines), heading="## The C core against numba and Ruckig")
    print("\n".join(lines))
    return 0 if same and same_g else 1


if __name__ == "__main__":
    sys.exit(main())
