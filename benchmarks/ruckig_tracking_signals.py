"""Issue 19's Ruckig row as written: Ruckig's own tracking signals with noise, v 0.8, a 2, jerk 5; docs/tracker.md.

    python benchmarks/ruckig_tracking_signals.py [--seeds 10] [--no-docs]

The signals are those of Ruckig Pro's tracking example (its documentation and example 14, described here, not
copied): a ramp at 0.5 m/s that stops at 1 m, a constant acceleration of 0.05 m/s^2 from rest at 0, and sin(0.4 t);
a 100 Hz cycle, 500 cycles (5 s), the follower starting at rest at 0, the limits of that example (v 0.8 m/s,
a 2 m/s^2, jerk 5 m/s^3). Each sample is the true position plus N(0, 0.05^2) (seeds 1..N), and once clean.

Methods, all from the samples only unless said:
* ``tracker`` (the default ``track``: since session 5 the bank predictor) and ``tracker fading``
  (``predictor="fading"``, the default before);
* ``ruckig rest``: Ruckig's open-source online interface, each sample the target at rest (what a user without the
  tracking interface does; ``refshaper.methods.baselines.ruckig_online``, ``target="rest"``);
* ``ruckig est``: the same with the target velocity and acceleration estimated from the samples (low-passed
  differences, ``target="estimated"``);
* ``ruckig true v, a``: each sample's noisy position with the TRUE target velocity and acceleration: Ruckig Pro's
  tracking interface fed what a user would wish to know (its best case; an oracle, not a method a user has).

Metrics against the clean truth, over the whole run (the follower starts at rest, as in the example): RMS position
error; RMS output acceleration; the acceleration noise (RMS of a(noisy) - a(clean) of the same method). The issue's
targets: with noise, RMS acceleration <= 0.5 of Ruckig's with RMS error <= Ruckig's; clean results kept.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

import _common
import refshaper as rs
from refshaper.methods.baselines.ruckig_online import RuckigOnline

DT, N, NOISE = 0.01, 500, 0.05
LIMITS = (0.8, 2.0, 5.0)


def signal(name: str, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity, acceleration of Ruckig's tracking example signals at times ``t``."""
    if name == "ramp":
        on = t < 1.0 / 0.5
        return np.where(on, 0.5 * t, 1.0), np.where(on, 0.5, 0.0), np.zeros_like(t)
    if name == "constant acceleration":
        return 0.05 * t * t, 0.1 * t, np.full_like(t, 0.1)
    if name == "sine":
        return np.sin(0.4 * t), 0.4 * np.cos(0.4 * t), -0.16 * np.sin(0.4 * t)
    raise ValueError(name)


SIGNALS = ("ramp", "constant acceleration", "sine")


def ruckig_given(y: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Ruckig's online position interface each cycle aiming at (sample, true v, true a); its acceleration out."""
    import ruckig as rk

    otg, inp, out = rk.Ruckig(1, DT), rk.InputParameter(1), rk.OutputParameter(1)
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [LIMITS[0]], [LIMITS[1]], [LIMITS[2]]
    inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [0.0], [0.0]
    xs, accs = np.zeros(len(y)), np.zeros(len(y))
    for k in range(1, len(y)):
        inp.target_position, inp.target_velocity, inp.target_acceleration = [y[k]], [v[k]], [a[k]]
        res = otg.update(inp, out)
        if res not in (rk.Result.Working, rk.Result.Finished):
            raise RuntimeError(f"Ruckig refused cycle {k}: {res}")
        out.pass_to_input(inp)
        xs[k], accs[k] = out.new_position[0], out.new_acceleration[0]
    return xs, accs


def run(method: str, y: np.ndarray, v: np.ndarray, a: np.ndarray, t: np.ndarray):
    """The method's position and acceleration outputs, 1-D."""
    x_out, a_out = _run(method, y, v, a, t)
    return np.ravel(x_out), np.ravel(a_out)


def _run(method: str, y: np.ndarray, v: np.ndarray, a: np.ndarray, t: np.ndarray):
    lim = rs.Limits(*LIMITS)
    if method == "tracker":
        r = rs.track(lim, y, DT, x0=0.0)
        return r.x, r.ddx
    if method == "tracker fading":
        r = rs.track(lim, y, DT, x0=0.0, predictor="fading")
        return r.x, r.ddx
    if method in ("ruckig rest", "ruckig est"):
        target = "rest" if method == "ruckig rest" else "estimated"
        r = RuckigOnline(v_max=LIMITS[0], a_max=LIMITS[1], j_max=LIMITS[2], target=target).run(t, y)
        return r.x, r.ddx
    return ruckig_given(y, v, a)


METHODS = ("tracker", "tracker fading", "ruckig rest", "ruckig est", "ruckig true v, a")


def measure(seeds: int) -> dict:
    t = np.arange(N) * DT
    out = {}
    for name in SIGNALS:
        x, v, a = signal(name, t)
        for method in METHODS:
            clean_x, clean_a = run(method, x, v, a, t)
            rows = []
            for seed in range(1, seeds + 1):
                y = x + np.random.default_rng(seed).normal(0.0, NOISE, N)
                nx, na = run(method, y, v, a, t)
                rows.append((math.sqrt(np.mean((nx - x) ** 2)), math.sqrt(np.mean(na ** 2)),
                             math.sqrt(np.mean((na - clean_a) ** 2))))
            out[name, method] = {"clean_err": math.sqrt(np.mean((clean_x - x) ** 2)),
                                 "clean_acc": math.sqrt(np.mean(clean_a ** 2)),
                                 "err": float(np.mean([r[0] for r in rows])),
                                 "acc": float(np.mean([r[1] for r in rows])),
                                 "acc_noise": float(np.mean([r[2] for r in rows]))}
    return out


def report(res: dict, seeds: int, seconds: float) -> str:
    lines = [_common.measured_by(f"benchmarks/ruckig_tracking_signals.py --seeds {seeds}") + ": Ruckig's tracking "
             f"signals, 5 s at 100 Hz from rest, v 0.8, a 2, jerk 5, noise N(0, 0.05^2) (seeds 1..{seeds}, means); "
             "RMS over the whole run.", "",
             "| signal | method | clean RMS error | clean RMS acc | noisy RMS error | noisy RMS acc | acc noise |",
             "|---|---|---:|---:|---:|---:|---:|"]
    for name in SIGNALS:
        for method in METHODS:
            r = res[name, method]
            lines.append(f"| {name} | {method} | {r['clean_err']:.3g} | {r['clean_acc']:.3g} | {r['err']:.3g} | "
                         f"{r['acc']:.3g} | {r['acc_noise']:.3g} |")
    lines += ["", "The issue's target, per Ruckig variant (noisy rows: tracker RMS acceleration / Ruckig's <= 0.5 with "
              "RMS error / Ruckig's <= 1; clean: RMS error / Ruckig's <= 1):", "",
              "| signal | tracker | against | acc ratio | error ratio | clean error ratio | met |",
              "|---|---|---|---:|---:|---:|---|"]
    met = total = 0
    for name in SIGNALS:
        for tracker in ("tracker", "tracker fading"):
            for ruck in ("ruckig rest", "ruckig est", "ruckig true v, a"):
                tr, rk = res[name, tracker], res[name, ruck]
                acc, err = tr["acc"] / rk["acc"], tr["err"] / rk["err"]
                clean = tr["clean_err"] / rk["clean_err"] if rk["clean_err"] > 0 else math.inf
                ok = acc <= 0.5 and err <= 1.0 and clean <= 1.0
                met, total = met + ok, total + 1
                lines.append(f"| {name} | {tracker} | {ruck} | {acc:.2f} | {err:.2f} | {clean:.2f} | "
                             f"{'yes' if ok else '**no**'} |")
    lines += ["", f"{met} of {total} met. Whole run: {seconds:.0f} s."]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = _common.parser(__doc__)
    ap.add_argument("--seeds", type=int, default=10)
    args = _common.parse(ap, argv)
    start = time.perf_counter()
    res = measure(args.seeds)
    text = report(res, args.seeds, time.perf_counter() - start)
    _common.publish(text, "ruckig-tracking", args.no_docs, append=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
