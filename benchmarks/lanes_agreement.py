"""The measured figures of docs/lanes.md: the Philox normals' statistics and the lanes' agreement with the exact paths.

    python benchmarks/lanes_agreement.py [--draws 30000000] [--seeds 256] [--exact-seeds 3] [--lanes-seeds 1000]
                                         [--numpy-seeds 256] [--out docs/lanes.md]

1. ``philox``: ``--draws`` normals of ``PhiloxNormals`` (seeds 0, 1, ..., 10^6 normals each, as (n, 3) samples of
   three axes): mean, variance, skewness, excess kurtosis (each in standard errors of N(0, 1)'s), the lag-1
   correlation along each axis and the correlations between axes, the Kolmogorov-Smirnov distance against N(0, 1)
   (and its p-value), the counts beyond 3, 4 and 5 sigma against N(0, 1)'s expectation.
2. ``fast vs exact``: exp2 (25 s, one Euler step per sample), seeds 0 .. ``--seeds`` - 1, the same Philox noise
   through the fast lanes kernel and its exact variant: the largest relative difference of each Table 2 indicator
   (zeta11's absolute) and of each ``check_run`` worst value, and the verdicts.
3. ``exact vs run_experiment``: seeds 0 .. ``--exact-seeds`` - 1 through ``run_experiment(..., noise_generator=
   "philox")``: the maxima (bitwise equal?) and the largest relative difference of the means and stds.
4. ``in distribution``: the lanes (``--lanes-seeds`` seeds, Philox) against the per-run path with numpy's noise
   (``--numpy-seeds`` seeds): the difference of the means over seeds of e11's and u1's mean, std and max, in
   standard errors; the constraints' verdicts of both.

Writes the ``lanes-figures`` block of docs/lanes.md.
"""

from __future__ import annotations

import argparse
import datetime
import math
import os
import sys
import time
from pathlib import Path

import numpy as np
from scipy import stats

import refshaper as rs
from refshaper.experiments import lanes, load_experiment, run_experiment
from refshaper.experiments.noise import PhiloxNormals
from refshaper.experiments.sweep import INDICATORS, run_sweep
from refshaper.output.markdown import replace_block

ROOT = Path(__file__).resolve().parents[1]
EXP2 = load_experiment("exp2")
CHECK_OF = {"speed": "x2_max", "acceleration": "dx2_max", "jerk": "jerk_max", "overload": "w_max",
            "overload rate": "w_rate_max", "control": "u_abs_max", "control rate": "u_rate_max"}
PER = 1_000_000  # normals per seed


def philox_figures(draws: int) -> list[str]:
    n_seeds = max(1, draws // PER)
    s1 = s2 = s3 = s4 = 0.0
    lag = np.zeros(3)
    cross = np.zeros(3)
    n = 0
    tails = np.zeros(3)
    ks_d, ks_p = [], []
    for seed in range(n_seeds):
        z = PhiloxNormals(seed).standard_normal((PER // 3, 3))
        f = z.ravel()
        n += f.size
        s1 += f.sum()
        s2 += (f * f).sum()
        s3 += (f ** 3).sum()
        s4 += (f ** 4).sum()
        lag += (z[1:] * z[:-1]).mean(axis=0) / n_seeds
        cross += np.array([(z[:, 0] * z[:, 1]).mean(), (z[:, 0] * z[:, 2]).mean(), (z[:, 1] * z[:, 2]).mean()]) / n_seeds
        a = np.abs(f)
        tails += [np.sum(a > 3), np.sum(a > 4), np.sum(a > 5)]
        r = stats.kstest(f, "norm")
        ks_d.append(r.statistic)
        ks_p.append(r.pvalue)
    mean, m2 = s1 / n, s2 / n
    skew, kurt = s3 / n, s4 / n - 3.0
    expect = [n * 2 * stats.norm.sf(k) for k in (3, 4, 5)]
    se_corr = 1 / math.sqrt((PER // 3 - 1) * n_seeds)
    return ([f"Philox normals: {n:,} draws ({n_seeds} seeds of {PER:,}, as samples of three axes).", "",
            "| statistic | measured | N(0, 1) |", "|---|---:|---:|",
            f"| mean | {mean:+.2e} ({mean / math.sqrt(1 / n):+.2f} standard errors) | 0 |",
            f"| variance - 1 | {m2 - 1:+.2e} ({(m2 - 1) / math.sqrt(2 / n):+.2f}) | 0 |",
            f"| skewness | {skew:+.2e} ({skew / math.sqrt(15 / n):+.2f}) | 0 |",
            f"| excess kurtosis | {kurt:+.2e} ({kurt / math.sqrt(96 / n):+.2f}) | 0 |",
            "| lag-1 correlation per axis | " + ", ".join(f"{c:+.1e}" for c in lag)
            + f" (standard error {se_corr:.1e}) | 0 |",
            "| correlation between axes (0-1, 0-2, 1-2) | " + ", ".join(f"{c:+.1e}" for c in cross) + " | 0 |",
            f"| Kolmogorov-Smirnov distance per seed | at most {max(ks_d):.2e} (p-values {min(ks_p):.2f} to "
            f"{max(ks_p):.2f}) | |"]
            + [f"| beyond {k} sigma | {int(t):,} | {e:,.1f} |" for k, t, e in zip((3, 4, 5), tails, expect)] + [""])


def _rel(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    with np.errstate(invalid="ignore", divide="ignore"):
        r = np.abs(a - b) / np.abs(b)
    r[(a == b)] = 0.0
    return float(np.nanmax(r)) if r.size else 0.0


def agreement(seeds: int, exact_seeds: int) -> tuple[list[str], dict]:
    setup = lanes.LanesSetup.from_spec(EXP2)
    ids = list(range(seeds))
    fast = lanes.lane_results(setup, lanes.run_lanes(setup, ids))
    exact = lanes.lane_results(setup, lanes.run_lanes(setup, ids, exact=True))
    ind = {k: (float(np.max(np.abs(fast[k] - exact[k]))) if k.startswith("zeta11") else _rel(fast[k], exact[k]))
           for k in INDICATORS}
    chk = {name: _rel(fast[acc], exact[acc]) for name, acc in CHECK_OF.items()}
    same = int(np.sum(fast["constraints_hold"] == exact["constraints_hold"]))
    lines = [f"| fast vs exact, exp2 (25 s), seeds 0-{seeds - 1}, Table 2 (zeta11 aside), max relative difference | "
             + ", ".join(f"{k} {v:.1e}" for k, v in ind.items() if not k.startswith("zeta11")) + " |",
             "| fast vs exact, zeta11 (rounding noise of y11 - x11), max absolute difference | "
             + ", ".join(f"{k} {v:.1e}" for k, v in ind.items() if k.startswith("zeta11")) + " |",
             "| fast vs exact, `check_run` worst values, max relative difference | "
             + ", ".join(f"{k} {v:.1e}" for k, v in chk.items()) + " |",
             f"| fast vs exact, verdicts | equal in {same}/{seeds} (constraints hold on "
             f"{int(fast['constraints_hold'].sum())} fast, {int(exact['constraints_hold'].sum())} exact) |"]
    maxima_equal, rel_ms = 0, 0.0
    n_max = 0
    for s in range(exact_seeds):
        m = run_experiment(EXP2, s, noise_generator="philox").metrics
        for k in INDICATORS:
            v = m[k.partition("_")[0]][k.partition("_")[2]]
            if k.endswith("_max") or k.endswith("_max_abs"):
                n_max += 1
                maxima_equal += int(exact[k][s] == v)
            elif not k.startswith("zeta11"):
                rel_ms = max(rel_ms, _rel([exact[k][s]], [v]))
    lines += [f"| exact variant vs `run_experiment`, seeds 0-{exact_seeds - 1} | Table 2 maxima bitwise equal in "
              f"{maxima_equal} of {n_max}; means and stds (zeta11 aside) within {rel_ms:.1e} relative |"]
    return lines, fast


def distribution(fast_ids: int, numpy_seeds: int) -> list[str]:
    setup = lanes.LanesSetup.from_spec(EXP2)
    a_all = lanes.lane_results(setup, lanes.run_lanes(setup, list(range(fast_ids))))
    per = run_sweep(EXP2, seeds=list(range(numpy_seeds)), engine="per-run")
    cells = []
    for k in ("e11_mean", "e11_std", "e11_max", "u1_mean", "u1_std", "u1_max"):
        a = a_all[k]
        b = np.array([r[k] for r in per.runs])
        se = math.sqrt(a.var(ddof=1) / a.size + b.var(ddof=1) / b.size)
        cells.append(f"{k} {(a.mean() - b.mean()) / se:+.2f}")
    hold_b = sum(bool(r["constraints_hold"]) for r in per.runs)
    return [f"| in distribution: the lanes ({fast_ids} seeds, Philox) against the per-run path with numpy's noise "
            f"({numpy_seeds} seeds) | the means over seeds differ by " + ", ".join(cells) + " standard errors; "
            f"constraints hold on {int(a_all['constraints_hold'].sum())}/{fast_ids} lanes runs and "
            f"{hold_b}/{numpy_seeds} per-run runs |", ""]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", type=int, default=30_000_000)
    ap.add_argument("--seeds", type=int, default=256)
    ap.add_argument("--exact-seeds", type=int, default=3)
    ap.add_argument("--lanes-seeds", type=int, default=1000)
    ap.add_argument("--numpy-seeds", type=int, default=256)
    ap.add_argument("--out", default=str(ROOT / "docs" / "lanes.md"))
    args = ap.parse_args(argv)
    load0, t0 = os.getloadavg()[0], time.perf_counter()
    lines = philox_figures(args.draws)
    more, _ = agreement(args.seeds, args.exact_seeds)
    lines += ["| comparison (exp2, 25 s; the same Philox noise unless said) | measured |", "|---|---|"] + more \
        + distribution(args.lanes_seeds, args.numpy_seeds)
    head = (f"Written by `python benchmarks/lanes_agreement.py --draws {args.draws} --seeds {args.seeds} --exact-seeds "
            f"{args.exact_seeds} --lanes-seeds {args.lanes_seeds} --numpy-seeds {args.numpy_seeds}` on "
            f"{datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC (refshaper {rs.__version__}; "
            f"{time.perf_counter() - t0:.0f} s, load average {load0:.1f} at the start, {os.getloadavg()[0]:.1f} at "
            "the end).")
    replace_block(args.out, "lanes-figures", "\n".join([head, ""] + lines).rstrip(), append=False)
    print("\n".join([head, ""] + lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
