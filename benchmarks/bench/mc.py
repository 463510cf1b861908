"""Section ``mc``: ``refshaper sweep exp2 --seeds N`` end to end, cold and warm numba cache, and one run's profile."""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path


from refshaper.experiments import load_experiment, run_experiment

from .common import TARGETS, fastest, judged, run_cli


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
                            ("closed-loop kernel (vehicles._closed_loop_kernel.run)", "run"),
                            ("noise (held_gaussian_noise)", "held_gaussian_noise"),
                            ("Table 2 indicators", "table2_indicators"), ("simulate, whole", "simulate")):
            if name == want and (want != "run" or Path(file).parts[-2:] == ("vehicles", "_closed_loop_kernel.py")):
                shares[label] = v[3] / total
    res["shares"] = shares
    res["steps"] = int(round(spec.duration / spec.dt))
    return res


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
