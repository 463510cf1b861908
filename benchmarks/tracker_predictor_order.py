"""The tracker's predictor of order 3 (position, velocity, acceleration) against order 4 (.. jerk); writes
docs/tracker.md between ``<!-- predictor-order:begin -->`` and ``<!-- predictor-order:end -->``.

    python benchmarks/tracker_predictor_order.py [--seeds 5] [--out docs/tracker.md]

Noisy scenarios (refshaper.compare.scenarios, seeds 1..N): ``paper(noisy=True)`` (the polyline (38), 100 Hz, noise
variance 0.1), ``sine(noisy=True)`` and ``mojallizadeh`` (sin t at 20 Hz, 30 dB). For each order and each point of a
grid of ``snap_scale`` (the predictor's intensity over its default from the limits) and ``bandwidth_ratio``, the
tracker runs with the online noise estimate (``tuning.make_estimator("tracker", ...)``); measured on the scored
samples of each scenario (``Scenario.mask``): the RMSE of the predictor's own velocity estimate (the kernel's state
row ``XV`` after each sample) and, with ``refshaper.compare.comparison.score``, the tracker output's ``rmse_dx``,
``rmse_ddx`` and ``roughness``. Rows: the default (scale 1, ratio 1), the grid point with the lowest mean predictor
RMSE and the one with the lowest mean output ``rmse_dx`` (means over seeds, the same point for every seed); the
references: a 3-state constant-acceleration Kalman filter (q = 1, r = 0.1) and a 3-pole high-gain observer
(bandwidth 3), as ``make_estimator`` builds them.

Clean targets (``refshaper.track``, default design, limits 5 / 3 / 4, dt = 0.01 s, 24 s): ramp, parabola, sinusoid:
the steady error (largest |x - r| over the last 30 %, over the amplitude), and the clean ``paper`` / ``sine``
scenarios' scores.
"""

from __future__ import annotations

import argparse
import datetime
import itertools
import platform
import sys
import time
from pathlib import Path

import numpy as np

import refshaper as rs
from refshaper.output.markdown import replace_block
from refshaper.methods.tracker import _tracker_kernel as K
from refshaper.methods.tracker import _tracker_layout as L
from refshaper.compare import scenarios, tuning
from refshaper.compare.comparison import score
from refshaper.compare.error_metrics import rmse
from refshaper.contract import intervals_of
from refshaper.contract.series import Series

ROOT = Path(__file__).resolve().parents[1]
ORDERS = (3, 4)
SNAP_SCALES = (1.0, 1e-1, 1e-2, 1e-4, 1e-6)
BANDWIDTH_RATIOS = (0.5, 1.0, 3.0)
SCENARIOS = {"paper_noisy": lambda s: scenarios.paper(noisy=True, seed=s),
             "sine_noisy": lambda s: scenarios.sine(noisy=True, seed=s),
             "mojallizadeh": lambda s: scenarios.mojallizadeh(seed=s)}
REFERENCES = {"kalman (q=1, r=0.1)": ("kalman", {"q": 1.0, "r": 0.1}), "hgo (bandwidth 3)": ("hgo", {"bandwidth": 3.0})}
METRICS = ("pred_dx", "rmse_dx", "rmse_ddx", "roughness")


def run_tracker(est, sc):
    """The kernel's batch loop in Python, recording the predictor's velocity row too; returns (Series, v_hat)."""
    s = np.ascontiguousarray(sc.signal, dtype=np.float64)
    intervals = intervals_of(sc.t)
    state = est.initial_state(s[0])
    p = est.params()
    n = s.shape[0]
    out = np.empty((3, n, s.shape[1]))
    vh = np.empty_like(s)
    for k in range(n):
        K.init(state, s[0], p) if k == 0 else K.step(state, s[k], intervals[k], p)
        out[:, k] = state[:3]
        vh[k] = state[L.XV]
    return Series(t=sc.t, x=out[0], dx=out[1], ddx=out[2], method="tracker"), vh


def measure(seeds):
    """{(scenario, order, scale, ratio): {metric: per-seed array}} and {(scenario, reference): ...}."""
    res, refs = {}, {}
    for name, make in SCENARIOS.items():
        for seed in seeds:
            sc = make(seed)
            for order, ss, bw in itertools.product(ORDERS, SNAP_SCALES, BANDWIDTH_RATIOS):
                est = tuning.make_estimator("tracker", {"noise": "auto", "snap_scale": ss, "bandwidth_ratio": bw,
                                                        "order": order, "predictor": "fading"}, sc)  # not the bank
                series, vh = run_tracker(est, sc)
                m = score(series, sc)
                row = res.setdefault((name, order, ss, bw), {k: [] for k in METRICS})
                row["pred_dx"].append(rmse(vh, sc.dx, sc.mask))
                for k in METRICS[1:]:
                    row[k].append(m[k])
            for ref, (method, params) in REFERENCES.items():
                m = score(tuning.make_estimator(method, params, sc).run(sc.t, sc.signal), sc)
                row = refs.setdefault((name, ref), {k: [] for k in METRICS})
                row["pred_dx"].append(np.nan)
                for k in METRICS[1:]:
                    row[k].append(m[k])
    return res, refs


def clean_checks():
    lim = rs.Limits(5.0, 3.0, 4.0)
    dt = 0.01
    t = np.arange(0.0, 24.0, dt)
    tail = t > 0.7 * t[-1]
    rows = []
    for name, x in (("ramp 2 t", 2.0 * t), ("parabola 0.1 t^2", 0.1 * t * t), ("sinusoid 3 sin(0.5 t)", 3.0 * np.sin(0.5 * t)),
                    ("sinusoid 2 sin(1.5 t)", 2.0 * np.sin(1.5 * t))):
        amp = np.abs(x - x[0]).max()
        cells = []
        for order in ORDERS:
            r = rs.track(lim, x, dt, order=order)
            cells += [np.abs(r.x[tail, 0] - x[tail]).max() / amp, float(np.sqrt(np.mean((r.x[:, 0] - x) ** 2)))]
        rows.append((name, cells))
    for name, sc in (("paper (clean)", scenarios.paper(noisy=False, seed=1)), ("sine (clean)", scenarios.sine(noisy=False, seed=1))):
        cells = []
        for order in ORDERS:
            m = score(tuning.make_estimator("tracker", {"order": order}, sc).run(sc.t, sc.signal), sc)
            cells += [m["rmse_x"], m["rmse_dx"]]
        rows.append((name, cells))
    return rows


def fmt(v: float) -> str:
    return "-" if not np.isfinite(v) else (f"{v:.3g}" if abs(v) >= 1e-3 or v == 0 else f"{v:.1e}")


def ms(vals) -> str:
    a = np.asarray(vals, dtype=float)
    return "-" if np.all(np.isnan(a)) else f"{fmt(a.mean())} ± {fmt(a.std(ddof=1) if a.size > 1 else 0.0)}"


def tables(res, refs, seeds):
    lines = []
    for name in SCENARIOS:
        lines += [f"#### {name} (seeds {seeds[0]}..{seeds[-1]}, mean ± sd)", "",
                  "| predictor | row | snap_scale | bandwidth_ratio | predictor dx RMSE | output rmse_dx | rmse_ddx | roughness |",
                  "|---|---|---:|---:|---:|---:|---:|---:|"]
        for order in ORDERS:
            pts = {(ss, bw): res[(name, order, ss, bw)] for ss, bw in itertools.product(SNAP_SCALES, BANDWIDTH_RATIOS)}
            picks = [("default", (1.0, 1.0)),
                     ("best predictor", min(pts, key=lambda k: np.mean(pts[k]["pred_dx"]))),
                     ("best output dx", min(pts, key=lambda k: np.mean(pts[k]["rmse_dx"])))]
            for label, key in picks:
                r = pts[key]
                lines.append(f"| order {order} | {label} | {key[0]:g} | {key[1]:g} | "
                             + " | ".join(ms(r[k]) for k in METRICS) + " |")
        for ref in REFERENCES:
            r = refs[(name, ref)]
            lines.append(f"| {ref} | reference | | | " + " | ".join(ms(r[k]) for k in METRICS) + " |")
        lines.append("")
    # the whole grid of output rmse_dx, one line per order and scenario (means over seeds)
    lines += ["Output `rmse_dx` over the whole grid (mean over seeds; rows snap_scale, columns bandwidth_ratio "
              + ", ".join(f"{b:g}" for b in BANDWIDTH_RATIOS) + "):", "",
              "| scenario | order | " + " | ".join(f"scale {s:g}" for s in SNAP_SCALES) + " |",
              "|---|---|" + "---|" * len(SNAP_SCALES)]
    for name in SCENARIOS:
        for order in ORDERS:
            cells = [" / ".join(fmt(np.mean(res[(name, order, ss, bw)]["rmse_dx"])) for bw in BANDWIDTH_RATIOS)
                     for ss in SNAP_SCALES]
            lines.append(f"| {name} | {order} | " + " | ".join(cells) + " |")
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--out", default=str(ROOT / "docs" / "tracker.md"))
    args = ap.parse_args(argv)
    started = time.perf_counter()
    seeds = list(range(1, args.seeds + 1))
    sc = scenarios.paper(noisy=True, seed=1)  # the recording loop is the kernel's batch run, bitwise
    est = tuning.make_estimator("tracker", {"order": 3}, sc)
    assert np.array_equal(run_tracker(est, sc)[0].dx, est.run(sc.t, sc.signal).dx)
    res, refs = measure(seeds)
    lines = [f"Measured by `python benchmarks/tracker_predictor_order.py --seeds {args.seeds}` on "
             f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC (Python {platform.python_version()}, "
             f"refshaper {rs.__version__}); noise estimated online; the predictor RMSE is on the scored samples.", ""]
    lines += tables(res, refs, seeds)
    lines += ["", "Clean targets, the default design of each order (steady error: the largest error over the last 30 % "
              "over the amplitude; scenarios: `score`'s `rmse_x`, `rmse_dx`):", "",
              "| target | order 3 steady err | order 3 RMS err | order 4 steady err | order 4 RMS err |",
              "|---|---:|---:|---:|---:|"]
    lines += [f"| {name} | " + " | ".join(fmt(c) for c in cells) + " |" for name, cells in clean_checks()]
    lines += ["", f"Whole run: {time.perf_counter() - started:.0f} s."]
    replace_block(args.out, "predictor-order", "\n".join(lines), append=False)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
