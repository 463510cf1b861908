"""The evidence a default would need from the adapted predictor (issue 19 items 1 and 5; docs/tracker.md s.4).

``python benchmarks/adaptive_evidence.py --seeds 5``: the adapted predictor (``predictor="adaptive"``, order 3,
nothing tuned) beside the bank (the default) on

* ``benchmarks/tracker_bench.py``'s 70 targets (its signals, noises, vehicles and seeds ``0 .. N-1``, against Ruckig
  online and the paper's generator, as that benchmark counts them): how many each meets, and the rows where they
  differ;
* ``benchmarks/tracker_calibration.py``'s causal rows (the comparison's noisy scenarios, seeds ``1 .. N``): the truth
  within the output's published +-2 sd and the mean-square error over the mean-square sd, x, dx, ddx.

``lag`` is not measured: ``Tracker(..., predictor="adaptive", lag=...)`` is refused in one line (the fixed-lag
smoother is the bank's, built from its members' gains; docs/tracker.md s.4). Writes the block ``adaptive-evidence``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import tracker_bench as tb  # noqa: E402
import tracker_calibration as tc  # noqa: E402

import _common  # noqa: E402
import refshaper as rs  # noqa: E402
from refshaper.compare.scenarios import NOISY_SCENARIOS  # noqa: E402

PREDICTORS = ("bank", "adaptive")


def bench_targets(predictor: str, seeds) -> list:
    """tracker_bench's (description, met, value) rows with the tracker's predictor set."""
    tb.TRACKER_KW = {"predictor": predictor}
    try:
        rows = []
        for vehicle, lim in tb.VEHICLES.items():
            results = {s: tb.evaluate(lim, s, seeds) for s in tb.TRACKING_SIGNALS}
            rows += [(f"{vehicle}: {d}", ok, v) for d, ok, v in tb.targets(results)]
        return rows
    finally:
        tb.TRACKER_KW = {}


def report(targets: dict, calib: dict, n_seeds: int, elapsed: float) -> str:
    when = _common.utc_now()
    bank, adapt = targets["bank"], targets["adaptive"]
    lines = [f"Measured by `python benchmarks/adaptive_evidence.py --seeds {n_seeds}` on {when} (load average "
             f"{_common.load_average():.1f}; refshaper {rs.__version__}): the adapted predictor of order 3 beside the bank, "
             "nothing tuned.", "",
             f"**tracker_bench's targets** (its signals, noises 0 / 0.02 / 0.3 m, seeds 0..{n_seeds - 1}, both vehicles): "
             f"the bank meets {sum(ok for _, ok, _ in bank)} of {len(bank)}, the adapted predictor "
             f"{sum(ok for _, ok, _ in adapt)} of {len(adapt)}. The rows where they differ:", "",
             "| target | bank | adaptive |", "|---|---:|---:|"]
    for (d, ok_b, v_b), (_, ok_a, v_a) in zip(bank, adapt):
        if ok_b != ok_a:
            lines.append(f"| {d} | {tb.fmt(v_b)} ({'met' if ok_b else 'missed'}) | {tb.fmt(v_a)} "
                         f"({'met' if ok_a else 'missed'}) |")
    lines += ["", f"**The published sd, causal** (tracker_calibration's scenarios, seeds 1..{n_seeds}, every axis and "
              "seed pooled): the truth within the output's +-2 sd, and the mean-square error over the mean-square sd, "
              "x, dx, ddx.", "", "| scenario | bank: coverage | bank: MS ratio | adaptive: coverage | adaptive: MS ratio |",
              "|---|---:|---:|---:|---:|"]
    c = lambda v: ", ".join(f"{a:.3f}" for a in v)  # noqa: E731
    g = lambda v: ", ".join(f"{a:.2f}" for a in v)  # noqa: E731
    for name in calib["bank"]:
        b, a = calib["bank"][name], calib["adaptive"][name]
        lines.append(f"| {name} | {c(b['cover'])} | {g(b['ms'])} | {c(a['cover'])} | {g(a['ms'])} |")
    for p in PREDICTORS:
        rows = calib[p].values()
        lines += ["", f"{p}: lowest and highest coverage over the scenarios: " + "; ".join(
            f"{f} {min(r['cover'][i] for r in rows):.3f}-{max(r['cover'][i] for r in rows):.3f}"
            for i, f in enumerate(tc.FIELDS)) + "."]
    lines += ["", f"Whole run: {elapsed:.0f} s."]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = _common.parser(__doc__)
    ap.add_argument("--seeds", type=int, default=5)
    args = _common.parse(ap, argv)
    t0 = time.perf_counter()
    targets = {p: bench_targets(p, list(range(args.seeds))) for p in PREDICTORS}
    seeds = list(range(1, args.seeds + 1))
    calib = {p: {name: tc.evaluate(name, seeds, 0.0, predictor=p) for name in NOISY_SCENARIOS} for p in PREDICTORS}
    text = report(targets, calib, args.seeds, time.perf_counter() - t0)
    _common.publish(text, "adaptive-evidence", args.no_docs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
