"""The adapted predictor against the bank on PyNumDiff's protocol (issue 19 items 1 and 5; docs/tracker.md s.4).

``python benchmarks/adaptive_predictor.py --seeds 5``: the signals, noise, limits (three times the truth's) and the
oracle of ``benchmarks/estimation_protocol.py`` (a causal Kalman filter of constant acceleration or constant jerk, its
``q`` tuned on the truth, the better of the two), causal only. For the bank (the default) and the adapted predictor
of order 3 and 4 (``predictor="adaptive"``, nothing tuned): the predictor's own dx RMSE over the oracle's
(``info["predictor_estimate"]``), the output's, the fraction of the truth's dx within the predictor's own +-2 sd,
and the output's largest v, a, jerk ratio to the limits. Writes the block ``adaptive-protocol`` of docs/tracker.md.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import estimation_protocol as ep  # noqa: E402

import _common  # noqa: E402
import refshaper as rs  # noqa: E402

CONFIGS = (("bank (default)", {"predictor": "bank"}), ("adaptive, order 3", {"predictor": "adaptive"}),
           ("adaptive, order 4", {"predictor": "adaptive", "order": 4}))


def evaluate(signal: str, seeds) -> dict:
    y, _, dx, t, lim = ep.cases(signal, seeds)
    mask = t >= ep.T_SCORE
    oracle = min(ep.oracle(y, dx, order, 0, mask)[0] for order in (3, 4))
    rows = {}
    for name, kw in CONFIGS:
        pdx, odx, cover, ratio = [], [], [], 0.0
        for s in range(y.shape[1]):
            r = rs.track(lim, y[:, s], ep.DT, **kw)
            e, sd = r.info["predictor_estimate"]["dx"][:, 0], r.info["predictor_std"]["dx"][:, 0]
            pdx.append(np.sqrt(np.mean((e[mask] - dx[mask, s]) ** 2)))
            odx.append(np.sqrt(np.mean((r.dx[mask, 0] - dx[mask, s]) ** 2)))
            cover.append(np.mean(np.abs(e[mask] - dx[mask, s]) <= 2.0 * sd[mask]))
            ratio = max(ratio, float(np.abs(r.dx).max()) / lim.v_max, float(np.abs(r.ddx).max()) / lim.accel_max,
                        float(np.abs(r.dddx).max()) / lim.jerk_max)
        rows[name] = (float(np.mean(pdx)) / oracle, float(np.mean(odx)) / oracle, float(np.mean(cover)), ratio)
    return {"oracle": oracle, "rows": rows}


def report(results: dict, seeds, elapsed: float) -> str:
    load = _common.load_average()
    when = _common.utc_now()
    lines = [f"Measured by `python benchmarks/adaptive_predictor.py --seeds {len(seeds)}` on {when} (load average "
             f"{load:.1f}): PyNumDiff's signals at dt {ep.DT}, N(0, {ep.NOISE_STD}) noise, limits 3x the truth's, seeds "
             f"1..{len(seeds)}, scored from {ep.T_SCORE} s, causal. The oracle: the better of the constant-acceleration "
             "and constant-jerk Kalman filters, q tuned on the truth (`estimation_protocol.py`'s). Each cell: the "
             "predictor's own dx RMSE / the oracle's, the output's / the oracle's, the truth within the predictor's "
             "+-2 dx sd.", "",
             "| signal | oracle dx RMSE | " + " | ".join(name for name, _ in CONFIGS) + " |",
             "|---|---:|" + "---:|" * len(CONFIGS)]
    worst = {name: 0.0 for name, _ in CONFIGS}
    for sig, res in results.items():
        cells = []
        for name, _ in CONFIGS:
            p, o, c, ratio = res["rows"][name]
            worst[name] = max(worst[name], ratio)
            cells.append(f"{p:.3f} / {o:.2f} / {c:.2f}")
        lines.append(f"| {sig} | {res['oracle']:.3f} | " + " | ".join(cells) + " |")
    lines += ["", "The output's largest v, a, jerk over its limits: " + ", ".join(
        f"{name} {worst[name]:.4f}" for name, _ in CONFIGS) + f". Whole run: {elapsed:.0f} s."]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = _common.parser(__doc__)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--signals", nargs="*", default=list(ep.SIGNALS))
    args = _common.parse(ap, argv)
    seeds = list(range(1, args.seeds + 1))
    t0 = time.perf_counter()
    results = {s: evaluate(s, seeds) for s in args.signals}
    text = report(results, seeds, time.perf_counter() - t0)
    _common.publish(text, "adaptive-protocol", args.no_docs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
