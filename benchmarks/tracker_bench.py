"""The tracking generator against Ruckig (online) and the paper's generator; writes docs/tracker.md section 7.

    python benchmarks/tracker_bench.py [--seeds 3] [--quick]

One run, every ratio from figures of this run. Signals: refshaper.references.tracking_signal (ramp, constant
acceleration, sinusoid, polyline, step), clean and with white noise of std 0.02 m and 0.3 m (seeds 0..N-1), at
dt = 0.01 s, under the limits of a small vehicle (v 5 m/s, a 3 m/s^2, jerk 4 m/s^3) and PX4-like ones (8, 3, 4).

Opponents:
* Ruckig community edition online: each new sample is the target position with target velocity and acceleration
  0, the same per-axis limits, Synchronization.No (as refshaper.methods.baselines.ruckig_online);
* the paper's generator (30) with gains synthesize(Bounds(v_max, A/(3 g), sqrt(3) J / g, X2 = 0.7 v_max),
  guarantee="any_input"), when (33) has a solution for these limits.

Metrics (against the clean truth): RMS position error; RMS output acceleration; RMS acceleration error; the noise
the output's acceleration carries (RMS of a(noisy) - a(clean), second half of the record); the steady error (the
largest error over the last 30 % of the record over the signal's amplitude); the largest |v|/v_max, |a|/a_max,
|jerk|/j_max (jerk: the applied jerk for the tracker, the numpy.gradient of the output acceleration otherwise).
"""

from __future__ import annotations

import argparse
import datetime
import math
import os
import platform
import sys
import time
import warnings
from pathlib import Path

import numpy as np

import refshaper as rs
from refshaper.output.markdown import replace_block
from refshaper.methods.baselines.ruckig_online import RuckigOnline
from refshaper.constants import GRAVITY
from refshaper.limits import rate
from refshaper.references import TRACKING_SIGNALS, tracking_signal

ROOT = Path(__file__).resolve().parents[1]
DT = 0.01
DURATION = {"ramp": 40.0, "constant_acceleration": 24.0, "sinusoid": 40.0, "polyline": 40.0, "step": 30.0}
VEHICLES = {"small (5, 3, 4)": (5.0, 3.0, 4.0), "PX4-like (8, 3, 4)": (8.0, 3.0, 4.0)}
NOISES = (0.0, 0.02, 0.3)
SMOOTH = ("ramp", "constant_acceleration", "sinusoid")
TRACKER_KW: dict = {}  # the tracker's keywords (benchmarks/adaptive_evidence.py runs the adapted predictor)


def run_method(name, lim, t, y):
    v, a, j = lim
    if name == "tracker":
        r = rs.track(rs.Limits(v, a, j), y, DT, **TRACKER_KW)
        return r.x, r.dx, r.ddx, r.dddx
    if name == "ruckig":
        r = RuckigOnline(v_max=v, a_max=a, j_max=j).run(t, y)
        return r.x, r.dx, r.ddx, rate(r.ddx, t)
    if name == "paper":
        b = rs.Bounds(v_max=v, overload_max=a / (3 * GRAVITY), overload_rate_max=math.sqrt(3) * j / GRAVITY,
                      ref_speed_max=0.7 * v)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            g = rs.synthesize(b)
        r = rs.generate(g, y, DT)
        return r.x, r.dx, r.ddx, rate(r.ddx, t)
    raise KeyError(name)


def evaluate(lim, signal, seeds):
    t = np.arange(0.0, DURATION[signal], DT)
    x, dx, ddx = tracking_signal(signal, t)
    out = {}
    for method in ("tracker", "ruckig", "paper"):
        try:
            clean = run_method(method, lim, t, x)
        except rs.RefshaperError as exc:
            out[method] = {"error": str(exc)}
            continue
        rows = {}
        for sd in NOISES:
            vals = []
            for seed in (seeds if sd > 0 else [0]):
                y = x + sd * np.random.default_rng([seed, 5]).normal(size=x.shape) if sd > 0 else x
                p, v, a, j = run_method(method, lim, t, y) if sd > 0 else clean
                half = t > 0.5 * t[-1]
                tail = t > 0.7 * t[-1]
                amp = max(float(np.abs(x - x[0]).max()), 1e-12)
                vals.append({
                    "rms_err": float(np.sqrt(np.mean(np.sum((p - x) ** 2, axis=1)))),
                    "rms_acc": float(np.sqrt(np.mean(np.sum(a ** 2, axis=1)))),
                    "rms_dacc": float(np.sqrt(np.mean(np.sum((a - ddx) ** 2, axis=1)))),
                    "acc_noise": float(np.sqrt(np.mean(np.sum((a - clean[2])[half] ** 2, axis=1)))),
                    "steady": float(np.abs(p - x)[tail].max() / amp),
                    "max_v": float(np.abs(v).max() / lim[0]), "max_a": float(np.abs(a).max() / lim[1]),
                    "max_j": float(np.abs(j).max() / lim[2]),
                })
            rows[sd] = {k: (float(np.mean([r[k] for r in vals])) if not k.startswith("max") else
                            float(np.max([r[k] for r in vals]))) for k in vals[0]}
        out[method] = rows
    return out


def fmt(x):
    if isinstance(x, str):
        return x
    if not math.isfinite(x):
        return "-"
    if x == 0:
        return "0"
    return f"{x:.3g}" if 1e-3 <= abs(x) < 1e4 else f"{x:.1e}"


def tables(results, vehicle):
    lines = [f"### {vehicle}", "",
             "| signal | noise (m) | tracker RMS err (m) | Ruckig | paper | tracker / Ruckig | tracker steady err (of amplitude) "
             "| tracker RMS acc (m/s^2) | Ruckig | tracker acc noise | Ruckig acc noise | tracker max v, a, j (of limit) |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    for signal in TRACKING_SIGNALS:
        res = results[signal]
        for sd in NOISES:
            tr, rk = res["tracker"][sd], res["ruckig"][sd]
            pp = res["paper"].get(sd) if "error" not in res["paper"] else None
            lines.append(
                f"| {signal} | {sd:g} | {fmt(tr['rms_err'])} | {fmt(rk['rms_err'])} | "
                f"{fmt(pp['rms_err']) if pp else 'not run'} | {fmt(tr['rms_err'] / rk['rms_err'])} | {fmt(tr['steady'])} | "
                f"{fmt(tr['rms_acc'])} | {fmt(rk['rms_acc'])} | {fmt(tr['acc_noise']) if sd else '-'} | "
                f"{fmt(rk['acc_noise']) if sd else '-'} | {tr['max_v']:.4f}, {tr['max_a']:.4f}, {tr['max_j']:.4f} |")
    paper_err = next((r["paper"]["error"] for r in results.values() if "error" in r["paper"]), None)
    if paper_err:
        lines += ["", f"The paper's generator could not be built for these limits: {paper_err}"]
    return lines


def targets(results):
    """The tracking generator's targets (issue 10) and its speed target (issue 13), evaluated row by row: (description, met, value)."""
    rows = []
    for signal in TRACKING_SIGNALS:
        res = results[signal]
        tr, rk = res["tracker"], res["ruckig"]
        ratio0 = tr[0.0]["rms_err"] / rk[0.0]["rms_err"]
        rows.append((f"clean {signal}: RMS error <= Ruckig's", ratio0 <= 1.0, ratio0))
        if signal in ("sinusoid", "constant_acceleration"):
            rows.append((f"clean {signal}: RMS error <= 0.5 Ruckig's", ratio0 <= 0.5, ratio0))
        if signal in SMOOTH:
            rows.append((f"clean {signal}: steady error < 1e-3 of amplitude", tr[0.0]["steady"] < 1e-3, tr[0.0]["steady"]))
        for sd in NOISES[1:]:
            r_acc = tr[sd]["rms_acc"] / rk[sd]["rms_acc"]
            rows.append((f"{signal}, noise {sd:g}: RMS acceleration <= 0.5 Ruckig's", r_acc <= 0.5, r_acc))
            bound = 1.0 if signal in SMOOTH else 1.5
            r_err = tr[sd]["rms_err"] / rk[sd]["rms_err"]
            rows.append((f"{signal}, noise {sd:g}: RMS error <= {bound:g} Ruckig's", r_err <= bound, r_err))
        worst = max(max(tr[sd][k] for k in ("max_v", "max_a", "max_j")) for sd in NOISES)
        rows.append((f"{signal}: no limit violation (max ratio <= 1 + 1e-9)", worst <= 1 + 1e-9, worst))
    return rows


def speed(repeat: int):
    """ns per integration step of the batch faces; us per streaming update (3 axes), against Ruckig's update: the
    thread's CPU time, best of ``repeat`` alternated rounds, and the wall-clock time beside it."""
    import ruckig as rk
    t = np.arange(0.0, 25.0, DT)
    rng = np.random.default_rng(0)
    x = rs.references.paper_polyline(t) + 0.02 * rng.normal(size=(t.size, 3))
    lim = rs.Limits(5.0, 3.0, 4.0)
    gains = rs.PAPER_GAINS_43
    fine_t = np.arange(0.0, 25.0, 1e-4)
    fine = rs.references.paper_polyline(fine_t)
    rs.track(lim, x, DT)
    rs.generate(gains, fine[:1000], 1e-4)
    best = {"tracker": math.inf, "paper": math.inf}  # the thread's CPU time (the machine is shared); wall beside it
    wall = dict(best)
    for _ in range(repeat):
        for k, f, n in (("tracker", lambda: rs.track(lim, x, DT), t.size),
                        ("paper", lambda: rs.generate(gains, fine, 1e-4), fine_t.size)):
            t0, c0 = time.perf_counter(), time.thread_time()
            f()
            c1, t1 = time.thread_time(), time.perf_counter()
            best[k], wall[k] = min(best[k], (c1 - c0) / n), min(wall[k], (t1 - t0) / n)
    # streaming: tracker update / update_into and ruckig update, alternating, best of several
    rows = x[:2000]
    otg = rk.Ruckig(3, DT)
    inp, out = rk.InputParameter(3), rk.OutputParameter(3)
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [5.0] * 3, [3.0] * 3, [4.0] * 3
    inp.synchronization = rk.Synchronization.No
    inp.current_position = rows[0].tolist()

    def ruckig_loop():
        for s in rows:
            inp.target_position = s.tolist()
            otg.update(inp, out)
            out.pass_to_input(inp)

    def tracker_update():
        st = rs.Tracker(lim, dt=DT)
        for s in rows:
            st.update(s)

    def tracker_into():
        st = rs.Tracker(lim, dt=DT)
        o = np.empty((3, 3))
        for s in rows:
            st.update_into(s, o)

    stream = {"ruckig": math.inf, "update": math.inf, "update_into": math.inf}
    for _ in range(repeat):
        for k, f in (("ruckig", ruckig_loop), ("update", tracker_update), ("update_into", tracker_into)):
            t0, c0 = time.perf_counter(), time.thread_time()
            f()
            c1, t1 = time.thread_time(), time.perf_counter()
            stream[k] = min(stream[k], (c1 - c0) / rows.shape[0])
            wall[k] = min(wall.get(k, math.inf), (t1 - t0) / rows.shape[0])
    return best, stream, wall


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--out", default=str(ROOT / "docs" / "tracker.md"))
    args = ap.parse_args(argv)
    started = time.perf_counter()
    seeds = list(range(args.seeds))
    lines = [f"Measured by `python benchmarks/tracker_bench.py --seeds {args.seeds}` on "
             f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC (Python {platform.python_version()}, "
             f"refshaper {rs.__version__}); noisy rows are means over {args.seeds} seeds, the max ratios maxima.", ""]
    all_targets = []
    for vehicle, lim in VEHICLES.items():
        results = {s: evaluate(lim, s, seeds) for s in TRACKING_SIGNALS}
        lines += tables(results, vehicle) + [""]
        all_targets += [(f"{vehicle}: {d}", ok, v) for d, ok, v in targets(results)]
    met = sum(ok for _, ok, _ in all_targets)
    lines += [f"### Targets: {met} of {len(all_targets)} met", "", "| target | value | met |", "|---|---:|---|"]
    lines += [f"| {d} | {fmt(v)} | {'yes' if ok else '**no**'} |" for d, ok, v in all_targets]
    load0 = os.getloadavg()[0]
    best, stream, wall = speed(args.repeat)
    lines += ["", "### Speed (this machine, this run; best of several, compared implementations alternated)", "",
              f"The thread's CPU time, best of {args.repeat} alternated rounds (the wall-clock time in parentheses), "
              f"load average {load0:.1f} at the start of the speed runs, {os.getloadavg()[0]:.1f} at the end.", "",
              "| what | measured | ratio | target |", "|---|---:|---:|---|",
              f"| batch `track`, 3 axes, ns per integration step (one step per 0.01 s sample) | {best['tracker'] * 1e9:.0f} "
              f"({wall['tracker'] * 1e9:.0f}) | "
              f"{best['tracker'] / best['paper']:.2f} x the paper generator's {best['paper'] * 1e9:.0f} ns per step "
              f"(`generate`, 3 axes, Euler at 1e-4 s) | <= 2 x: {'met' if best['tracker'] <= 2 * best['paper'] else '**missed**'} |",
              f"| per 0.01 s sample | tracker {best['tracker'] * 1e9:.0f} ns | paper generator {best['paper'] * 100 * 1e9:.0f} ns "
              f"(100 steps) | |",
              f"| streaming `Tracker.update`, 3 axes | {stream['update'] * 1e6:.2f} us ({wall['update'] * 1e6:.2f}) | "
              f"{stream['update'] / stream['ruckig']:.2f} x Ruckig's `update` ({stream['ruckig'] * 1e6:.2f} us, new target each call) | "
              f"<= 1 us and faster than Ruckig: {'met' if stream['update'] <= 1e-6 and stream['update'] < stream['ruckig'] else '**missed**'} |",
              f"| streaming `Tracker.update_into`, 3 axes | {stream['update_into'] * 1e6:.2f} us "
              f"({wall['update_into'] * 1e6:.2f}) | "
              f"{stream['update_into'] / stream['ruckig']:.2f} x Ruckig's | <= 0.5 us (issue 13's target): "
              f"{'met' if stream['update_into'] <= 0.5e-6 else '**missed**'} |", "",
              f"Whole run: {time.perf_counter() - started:.0f} s."]
    replace_block(args.out, "tracker_bench", "\n".join(lines), append=False)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
