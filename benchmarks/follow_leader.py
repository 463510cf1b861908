"""The leader benchmark of docs/tracker.md, section 5: a 4 Hz leader on a 20 m circle at 5 m/s, followed at 100 Hz.

    python benchmarks/follow_leader.py [--out docs/tracker.md] [--duration 40]

The leader flies ``20 (cos w t, sin w t)``, ``w = 5 / 20`` rad/s, and sends its position at 4 Hz (at ``t = 0.25 k``);
each message arrives ``latency`` later (0 or 0.2 s). The follower's loop runs at 100 Hz under the limits v 8, a 3,
j 4 per axis and on every tick has the last message it heard: the same held samples for every method. The tracker
gets them with their stamps (``update(sample, t=t, measured_at=stamp)``, ``sample_period=0.25``; ``docs/tracker.md``,
section 5), the fading and the bank predictors and the adapted one (``predictor="adaptive"``, order 3 and 4), and the
bank without ``sample_period`` (designed at the loop's period, its members run at the measurement interval:
``docs/tracker.md`` s.4, "The members at the measurement interval"); the others, which take no stamps, get the held values at 100 Hz: the tracker as before
(every tick a measurement), ArduPilot's square-root shaper (``sqrt_shaper``, its default feedforward) and Ruckig
(``ruckig``, target at rest, and with its estimated target velocity). Measured: the RMS position error to the
leader's true position after 10 s, and the largest velocity, acceleration and jerk over their limits (the jerk from
the tracker's own record, else from the differences of the acceleration). Targets (issue 20): at most 0.3 m with
fresh samples and 0.5 m with samples 0.2 s old. Writes the ``follow-leader`` block of docs/tracker.md.
"""

from __future__ import annotations

import argparse
import datetime
import platform
import time
from pathlib import Path

import numpy as np

import refshaper as rs
from refshaper.methods.baselines import MissingDependencyError
from refshaper.output.markdown import replace_block

ROOT = Path(__file__).resolve().parents[1]
LIMITS = rs.Limits(8.0, 3.0, 4.0)
PERIOD, LOOP, RADIUS, SPEED = 0.25, 0.01, 20.0, 5.0
TARGETS = {0.0: 0.3, 0.2: 0.5}


def leader(t):
    w = SPEED / RADIUS
    t = np.asarray(t, dtype=float)
    return np.stack([RADIUS * np.cos(w * t), RADIUS * np.sin(w * t)], axis=-1)


def held(duration: float, latency: float):
    """``(t, stamps, samples)``: the loop's times, the stamp of the last message heard at each, its position."""
    t = LOOP * np.arange(int(round(duration / LOOP)) + 1)
    stamps = np.maximum(np.floor((t - latency) / PERIOD + 1e-9), 0.0) * PERIOD
    return t, np.minimum(stamps, t), leader(stamps)


STAMPED = {"fading": {"predictor": "fading"}, "bank": {"predictor": "bank"},
           "adaptive3": {"predictor": "adaptive"}, "adaptive4": {"predictor": "adaptive", "order": 4},
           "bank_loop": {"predictor": "bank", "sample_period": None}}


def stamped(t, stamps, samples, predictor: str):
    kw = {"sample_period": PERIOD, **STAMPED[predictor]}
    trk = rs.Tracker(LIMITS, dt=LOOP, **kw)
    out, jerk = np.empty((3, len(t), 2)), np.empty((len(t), 2))
    for k in range(len(t)):
        out[:, k] = trk.update(samples[k], t=t[k], measured_at=stamps[k])
        jerk[k] = trk.jerk
    return out, jerk


def unstamped(t, samples, method: str):
    if method == "tracker":
        r = rs.track(LIMITS, samples, LOOP)
        return np.stack([r.x, r.dx, r.ddx]), r.dddx
    from refshaper.methods.baselines import RuckigOnline, SqrtShaper

    est = (SqrtShaper(v_max=8.0, a_max=3.0, j_max=4.0) if method == "sqrt_shaper" else
           RuckigOnline(v_max=8.0, a_max=3.0, j_max=4.0, target="estimated" if method == "ruckig_est" else "rest"))
    r = est.run(t, samples)
    return np.stack([r.x, r.dx, r.ddx]), np.vstack([np.zeros((1, 2)), np.diff(r.ddx, axis=0) / LOOP])


def score(t, out, jerk):
    after = t >= 10.0
    err = np.linalg.norm(out[0, after] - leader(t[after]), axis=1)
    ratios = (np.abs(out[1]).max() / 8.0, np.abs(out[2]).max() / 3.0, np.abs(jerk).max() / 4.0)
    return float(np.sqrt(np.mean(err ** 2))), ratios


METHODS = (("tracker, stamped (fading predictor)", "fading"), ("tracker, stamped (bank predictor)", "bank"),
           ("tracker, stamped (adaptive predictor, order 3)", "adaptive3"),
           ("tracker, stamped (adaptive predictor, order 4)", "adaptive4"),
           ("tracker, stamped (bank predictor), no sample_period: designed at the loop's 0.01 s", "bank_loop"),
           ("tracker, held values as samples (before)", "tracker"), ("square-root shaper (ArduPilot)", "sqrt_shaper"),
           ("Ruckig, target at rest", "ruckig"), ("Ruckig, estimated target velocity", "ruckig_est"))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "tracker.md"))
    ap.add_argument("--duration", type=float, default=40.0)
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    rows, met = {}, []
    for latency in TARGETS:
        t, stamps, samples = held(args.duration, latency)
        for label, m in METHODS:
            try:
                out, jerk = stamped(t, stamps, samples, m) if m in STAMPED else unstamped(t, samples, m)
            except MissingDependencyError:
                continue
            rows[(label, latency)] = score(t, out, jerk)
        for label, _ in METHODS[:5]:
            rms = rows[(label, latency)][0]
            met.append(f"{label}, samples {latency:g} s old: {rms:.3f} m (target <= {TARGETS[latency]:g} m): "
                       + ("met" if rms <= TARGETS[latency] else "**missed**"))
    lines = [f"Written by `python benchmarks/follow_leader.py` on {datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} "
             f"UTC (Python {platform.python_version()}, refshaper {rs.__version__}): a 4 Hz leader on a 20 m circle at "
             f"5 m/s followed at 100 Hz under v 8, a 3, j 4, {args.duration:g} s, RMS position error after 10 s (the "
             "module docstring).", "",
             "| method | fresh samples: RMS error (m) | max v, a, j (of limit) | 0.2 s old: RMS error (m) | "
             "max v, a, j (of limit) |", "|---|---:|---|---:|---|"]
    for label, _ in METHODS:
        if (label, 0.0) not in rows:
            continue
        cells = []
        for latency in TARGETS:
            rms, r = rows[(label, latency)]
            cells += [f"{rms:.3f}", ", ".join(f"{x:.3f}" for x in r)]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    lines += ["", "Targets: " + "; ".join(met) + f". Whole run: {time.perf_counter() - t0:.0f} s."]
    replace_block(args.out, "follow-leader", "\n".join(lines), append=False)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
