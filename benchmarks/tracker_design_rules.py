"""The design-rule study of docs/tracker.md, section 3: each rule of the law varied alone around its value.

    python benchmarks/tracker_design_rules.py [--seeds 3] [--out docs/tracker.md]

The rules (``refshaper.methods.tracker.design``): the bandwidth ``omega = c J / A`` (``c = 4``; the step follows,
``h = A / (3 c J)``, so that ``3 omega h <= 1`` still holds and the faster bandwidth is the one run), the braking
fractions ``beta1 = 0.5`` and ``beta2 = 0.7`` and the predictor's white-snap intensity ``q = s J^3 / A``
(``s = 3e-3``; the default predictor, fading order 4, noise estimated online). Each is set, the others kept, to a
value below and one above (``c`` 2 and 8, ``beta1`` 0.3 and 0.7, ``beta2`` 0.5 and 0.9, ``s`` 1e-3 and 1e-2).

Signals (``refshaper.references.tracking_signal``: ramp, constant acceleration, sinusoid, polyline, 10 m step) at
dt = 0.01 s, clean and with white noise of std 0.02 m and 0.3 m (seeds 0..N-1), on three vehicles (small (5, 3, 4),
PX4-like (8, 3, 4), harsh (10, 10, 100) in m/s, m/s^2, m/s^3). Measured against the clean truth, per variant:
the steady error of the clean smooth signals (ramp, constant acceleration, sinusoid: the largest error over the last
30 % over the amplitude, worst case), the overshoot of the clean step beyond its level (% of the step, worst
vehicle), the RMS position error of the clean step and polyline (how fast the catch-up is; mean of the vehicles),
the acceleration noise the output carries at 0.3 m (RMS of a(noisy) - a(clean) over the second half, mean of
vehicles, signals and seeds), and the RMS position error on the sinusoid at 0.02 m and 0.3 m over the second half
(the lag and the noise passed on together, once caught). Writes the ``design-rules`` block of docs/tracker.md.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

import refshaper as rs
from refshaper.methods.tracker import _tracker_layout as L
from refshaper.methods.tracker.law import BANDWIDTH_PER_JERK_TIME, BRAKING_FRACTIONS, STEP_BANDWIDTH
from refshaper.methods.tracker.predictor import SNAP_SCALE
from refshaper.output.markdown import replace_block
from refshaper.references import tracking_signal

ROOT = Path(__file__).resolve().parents[1]
DT = 0.01
DURATION = {"ramp": 40.0, "constant_acceleration": 24.0, "sinusoid": 40.0, "polyline": 40.0, "step": 30.0}
VEHICLES = {"small": (5.0, 3.0, 4.0), "PX4-like": (8.0, 3.0, 4.0), "harsh": (10.0, 10.0, 100.0)}
NOISES = (0.02, 0.3)
SMOOTH = ("ramp", "constant_acceleration", "sinusoid")
DEFAULT = {"c": BANDWIDTH_PER_JERK_TIME, "beta1": BRAKING_FRACTIONS[0], "beta2": BRAKING_FRACTIONS[1],
           "s": SNAP_SCALE}
VARIED = {"c": (2.0, 8.0), "beta1": (0.3, 0.7), "beta2": (0.5, 0.9), "s": (1e-3, 1e-2)}


def variants() -> list[tuple[str, dict]]:
    """The default rules, then each rule alone at its lower and upper value."""
    out = [("default", dict(DEFAULT))]
    for rule, values in VARIED.items():
        out += [(f"{rule} = {v:g}", {**DEFAULT, rule: v}) for v in values]
    return out


def run(rules: dict, lim: tuple, y: np.ndarray) -> rs.Series:
    """The tracker (default predictor) on ``y`` with the rules ``rules``."""
    v, a, j = lim
    est = rs.TrackingGenerator(rs.Limits(v, a, j), dt=DT, snap_intensity=rules["s"] * j ** 3 / a)
    p = est.params()
    p[L.COMEGA] = rules["c"]
    p[L.HMAX] = min(DT, STEP_BANDWIDTH * a / (3.0 * rules["c"] * j))
    p[L.B1], p[L.B2] = rules["beta1"], rules["beta2"]
    est.params = lambda: p.copy()  # type: ignore[method-assign]
    return est.run(np.arange(y.shape[0]) * DT, y)


def study(rules: dict, seeds: int) -> dict[str, float]:
    steady, overshoot, catch_rms, noise_a, sin_rms = [], [], [], [], {sd: [] for sd in NOISES}
    for lim in VEHICLES.values():
        for signal in DURATION:
            t = np.arange(0.0, DURATION[signal], DT)
            x, dx, ddx = tracking_signal(signal, t)
            clean = run(rules, lim, x)
            err = clean.x - x
            if signal in SMOOTH:
                tail = t > 0.7 * t[-1]
                steady.append(float(np.abs(err[tail]).max() / np.abs(x - x[0]).max()))
            if signal == "step":
                overshoot.append(float(100.0 * max(0.0, (clean.x[:, 0] - 10.0).max()) / 10.0))
            if signal in ("step", "polyline"):
                catch_rms.append(float(np.sqrt(np.mean(err ** 2))))
            half = t > 0.5 * t[-1]
            for sd in NOISES:
                for seed in range(seeds):
                    rng = np.random.default_rng([seed, 25])
                    noisy = run(rules, lim, x + sd * rng.standard_normal(x.shape))
                    if sd == NOISES[-1]:
                        noise_a.append(float(np.sqrt(np.mean((noisy.ddx[half] - clean.ddx[half]) ** 2))))
                    if signal == "sinusoid":
                        sin_rms[sd].append(float(np.sqrt(np.mean((noisy.x[half] - x[half]) ** 2))))
    return {"steady": max(steady), "overshoot": max(overshoot), "catch": float(np.mean(catch_rms)),
            "noise_a": float(np.mean(noise_a)), **{f"sin_{sd:g}": float(np.mean(v)) for sd, v in sin_rms.items()}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "docs" / "tracker.md"))
    args = ap.parse_args(argv)
    load0, t0 = os.getloadavg()[0], time.perf_counter()
    rows = [(name, study(rules, args.seeds)) for name, rules in variants()]
    lines = [f"Written by `python benchmarks/tracker_design_rules.py --seeds {args.seeds}` on "
             f"{datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC (Python {platform.python_version()}, "
             f"refshaper {rs.__version__}; {time.perf_counter() - t0:.0f} s, load average {load0:.1f}): each rule "
             f"alone at a lower and a higher value, the others at theirs (the module docstring; defaults c = "
             f"{DEFAULT['c']:g}, beta1 = {DEFAULT['beta1']:g}, beta2 = {DEFAULT['beta2']:g}, s = {DEFAULT['s']:g}); "
             f"three vehicles, five signals, clean and noisy ({', '.join(f'{sd:g}' for sd in NOISES)} m, "
             f"{args.seeds} seeds).", "",
             "| rules | clean steady error, worst (of the amplitude) | clean step overshoot, worst (%) | clean step "
             "and polyline RMS error (m) | acceleration noise at 0.3 m (m/s^2 RMS) | sinusoid RMS error at 0.02 m, 2nd half (m) "
             "| sinusoid RMS error at 0.3 m, 2nd half (m) |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for name, r in rows:
        lines.append(f"| {name} | {r['steady']:.2e} | {r['overshoot']:.2f} | {r['catch']:.3f} | {r['noise_a']:.3f} "
                     f"| {r['sin_0.02']:.4f} | {r['sin_0.3']:.4f} |")
    replace_block(args.out, "design-rules", "\n".join(lines), append=False)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
