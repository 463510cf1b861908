"""Stress test of the guarantees at scale: 10^6 random (limits, input) runs per generator; writes docs/reliability.md.

    python benchmarks/stress_limits.py [--runs 1000000] [--samples 400]

For each generator with a guarantee (the tracking generator; the paper's generator with any-input gains) the runs
draw random limits and a random adversarial input (refshaper.experiments.reliability) and count the violations of each
guaranteed bound beyond rounding (relative 1e-9), checked at every integration sub-step through the kernels'
checking path (the velocity's extremum inside each step included), per input kind, per limit mode and per class of
initial state. The runs are split into chunks so that memory stays small; the wall time is this machine's (numba
threads on all cores).
"""

from __future__ import annotations

import argparse
import datetime
import os
import sys
import time
from pathlib import Path


from refshaper import __version__
from refshaper.experiments.progress import advance
from refshaper.experiments.progress import bar as progress_bar
from refshaper.output.markdown import replace_block
from refshaper.limits import LIMIT_RTOL
from refshaper.experiments.reliability import INPUT_KINDS, stress

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1_000_000)
    ap.add_argument("--samples", type=int, default=400)
    ap.add_argument("--chunk", type=int, default=100_000)
    ap.add_argument("--out", default=str(ROOT / "docs" / "reliability.md"))
    ap.add_argument("--no-progress", action="store_true",
                    help="no progress bar on stderr (by default: runs done per generator, with an ETA)")
    args = ap.parse_args(argv)
    load_start = os.getloadavg()[0]
    started = time.perf_counter()
    stress(200, seed=999, n_samples=50, gain_pool=20)  # compile (numba caches it) before timing
    compile_s = time.perf_counter() - started
    totals: dict = {}
    modes: dict = {}
    steps: dict = {}
    seconds: dict = {}
    notes = ()
    done = 0
    chunk = 0
    n_methods = 2  # stress()'s default methods: the tracker and the paper's generator
    bar = progress_bar(n_methods * args.runs, "stress", "run", not args.no_progress)
    shown = bar.__enter__()
    while done < args.runs:
        n = min(args.chunk, args.runs - done)
        res = stress(n, seed=chunk, n_samples=args.samples,
                     on_method_done=lambda method, k: advance(k))
        notes = res.notes
        for method, per in res.table.items():
            seconds[method] = seconds.get(method, 0.0) + res.seconds[method]
            for kind, q in per.items():
                for quantity, (v, w) in q.items():
                    key = (method, kind, quantity)
                    old_v, old_w = totals.get(key, (0, 0.0))
                    totals[key] = (old_v + v, max(old_w, w))
        for method, per in res.by_mode.items():
            for row, q in per.items():
                for quantity, (v, w) in q.items():
                    old_v, old_w = modes.get((method, row, quantity), (0, 0.0))
                    modes[(method, row, quantity)] = (old_v + v, max(old_w, w))
        for method, fig in res.steps.items():
            acc = steps.setdefault(method, {"substeps": 0.0, "h_ratio": 0.0, "inside_worse": 0.0, "runs": 0.0})
            for k in ("substeps", "inside_worse", "runs"):
                acc[k] += fig[k]
            acc["h_ratio"] = max(acc["h_ratio"], fig["h_ratio"])
        done += n
        chunk += 1
        if shown is None and not args.no_progress:
            print(f"{done} runs, {time.perf_counter() - started:.0f} s", file=sys.stderr, flush=True)
    bar.__exit__(None, None, None)
    wall = time.perf_counter() - started
    print(f"stress: {wall:.0f} s: compilation {compile_s:.0f} s, "
          + ", ".join(f"{m} {s:.0f} s" for m, s in seconds.items()) + f", the rest (the random draws and gain syntheses, the tables) "
          f"{wall - compile_s - sum(seconds.values()):.0f} s", file=sys.stderr)
    lines = [f"Measured by `python benchmarks/stress_limits.py --runs {args.runs} --samples {args.samples}` on "
             f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, refshaper {__version__}, "
             f"{os.cpu_count()} cores: {args.runs:,} runs per generator of {args.samples} samples (one axis, three "
             f"in the per_axis and euclid modes) in "
             f"{wall:.0f} s wall, of which compilation {compile_s:.0f} s and the kernels "
             + ", ".join(f"{m} {s:.0f} s" for m, s in seconds.items()) + ". Every integration sub-step is "
             f"checked (the velocity's extremum inside it too); a run violates a bound when its worst ratio exceeds "
             f"1 + {LIMIT_RTOL:g}. Load average (1 min) {load_start:.2f} at the start, "
             f"{os.getloadavg()[0]:.2f} at the end; the target is 10 minutes.", ""]
    for method in seconds:
        quantities = [q for (m, k, q) in totals if m == method and k == INPUT_KINDS[0]]
        lines += [f"| {method}: input | " + " | ".join(f"{q}: violations / worst ratio" for q in quantities) + " |",
                  "|---|" + "---:|" * len(quantities)]
        for kind in INPUT_KINDS:
            cells = [f"{totals[(method, kind, q)][0]} / {totals[(method, kind, q)][1]:.15f}" for q in quantities]
            lines.append(f"| {kind} | " + " | ".join(cells) + " |")
        rows = [r for (m, r, q) in modes if m == method and q == quantities[0]]
        if rows:
            lines += ["", f"| {method}: limit mode / initial state | "
                      + " | ".join(f"{q}: violations / worst ratio" for q in quantities) + " |",
                      "|---|" + "---:|" * len(quantities)]
            for r in rows:
                cells = [f"{modes[(method, r, q)][0]} / {modes[(method, r, q)][1]:.15f}" for q in quantities]
                lines.append(f"| {r} | " + " | ".join(cells) + " |")
        total_v = sum(totals[(method, k, q)][0] for k in INPUT_KINDS for q in quantities)
        fig = steps[method]
        lines += ["", f"{method}: **{total_v} violations** in {args.runs:,} runs, {fig['substeps']:,.0f} integration "
                  f"sub-steps checked ({fig['substeps'] / max(fig['runs'], 1.0):,.0f} a run); largest sub-step "
                  f"{fig['h_ratio']:.15f} of its largest step; in {fig['inside_worse']:,.0f} runs "
                  f"({100.0 * fig['inside_worse'] / max(fig['runs'], 1.0):.1f} %) the worst velocity lies between "
                  "samples, where a check of the samples alone does not see it.", ""]
    lines += [f"- {n}" for n in notes]
    replace_block(args.out, "stress", "\n".join(lines), append=False)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
