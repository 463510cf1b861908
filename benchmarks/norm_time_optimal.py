"""The time-optimal velocity law under the horizontal Euclidean norm, on PyNumDiff's protocol in two dimensions;
writes the block ``norm-time-optimal`` of docs/tracker.md (section 2.1).

    python benchmarks/norm_time_optimal.py [--seeds 5] [--lags 0 0.05] [--no-docs]

The horizontal plane ``(x, y)`` of a three-axis record ``(x, y, z up)``: PyNumDiff's simulated signals
(:func:`estimation_protocol.simulate`), one on ``x`` and one on ``y`` (pairs below; ``sine`` on both is the diagonal,
the same truth with independent noise), ``z`` the vertical axis at rest, each axis with its own N(0, 0.1) noise
(PyNumDiff's ``random_seed`` s, s + 100, s + 200 for seed s). Horizontal limits on the Euclidean norms: three
times the truth's largest speed ``|(dx, dy)|``, acceleration norm and jerk norm (central differences of the true
velocity, as :func:`estimation_protocol.limits_of` sets one axis'); the vertical axis the largest of them.

Three trackers (the bank, nothing tuned): the nested vector law (``law="nested"``, ``horizontal_norm="euclid"``),
the time-optimal law of the norm (``law="time_optimal"``, ``horizontal_norm="euclid"``), and the per-axis
time-optimal law (``law="time_optimal"``, ``horizontal_norm="inf"``: the same numbers applied to each axis, so its
norm may reach ``sqrt(2)`` times the limit). Scores per horizontal axis: dx RMSE from 0.5 s on against the oracle
Kalman filter (smoother at a lag) of :func:`estimation_protocol.oracle` (constant acceleration or constant jerk,
``q`` tuned on the truth of that axis; the better of the two), the mean over seeds; the horizontal position RMSE
``|p - p_true|``; the largest sampled speed, acceleration norm and jerk norm over their limits (the run's worst of
the three) and the runs above ``1 + LIMIT_RTOL`` (violations).
"""

from __future__ import annotations

import sys
import time

import numpy as np

import _common
import refshaper as rs
from estimation_protocol import DT, T_SCORE, oracle, simulate
from refshaper.limits import LIMIT_RTOL

#: (signal on x, signal on y)
PAIRS = (("sine", "sine"), ("sine", "triangle"), ("pop_dyn", "linear_autonomous"), ("pi_cruise_control", "lorenz_x"))
MODES = (("nested", "euclid"), ("time_optimal", "euclid"), ("time_optimal", "inf"))
LAGS = (0.0, 0.05)


def _norm_limit(dx: np.ndarray) -> tuple[float, float, float]:
    """Three times the truth's largest speed, acceleration norm, jerk norm (``dx``: (n, 2, seeds); one truth)."""
    v = dx[:, :, 0]
    a = np.gradient(v, DT, axis=0)
    j = np.gradient(a, DT, axis=0)
    return tuple(3.0 * float(np.linalg.norm(w, axis=1).max()) for w in (v, a, j))


def case(pair, seeds):
    """The noisy records (n, 3, seeds), the true positions and velocities of the horizontal axes (n, 2, seeds)."""
    sims = [[simulate(pair[0], s), simulate(pair[1], s + 100)] for s in seeds]
    rest = [np.subtract(*simulate("sine", s + 200)[:2]) for s in seeds]  # z: PyNumDiff's noise alone
    y = np.stack([np.column_stack([a[0], b[0], z]) for (a, b), z in zip(sims, rest)], axis=2)
    x = np.stack([np.column_stack([a[1], b[1]]) for a, b in sims], axis=2)
    dx = np.stack([np.column_stack([a[2], b[2]]) for a, b in sims], axis=2)
    return y, x, dx


def run(lim: rs.Limits, y: np.ndarray, x: np.ndarray, dx: np.ndarray, lag: float, law: str, norm: dict):
    """One tracker over one seed: (dx RMSE of x, of y, the horizontal position RMSE, the worst norm ratio)."""
    kw = {"lag": lag} if lag > 0 else {}
    r = rs.track(lim, y, DT, predictor="bank", law=law, **kw)
    t = DT * np.arange(y.shape[0])
    k = np.rint((r.t - t[0]) / DT).astype(int)  # the truth at each row's own time
    ok = (k >= 0) & (r.t >= T_SCORE - 1e-9)
    e = r.dx[ok, :2] - dx[k[ok]]
    ep = r.x[ok, :2] - x[k[ok]]
    ratio = max(float(np.linalg.norm(r.dx[:, :2], axis=1).max()) / norm["v"],
                float(np.linalg.norm(r.ddx[:, :2], axis=1).max()) / norm["a"],
                float(np.linalg.norm(r.dddx[:, :2], axis=1).max()) / norm["j"])
    return (float(np.sqrt(np.mean(e[:, 0] ** 2))), float(np.sqrt(np.mean(e[:, 1] ** 2))),
            float(np.sqrt(np.mean(np.sum(ep * ep, axis=1)))), ratio)


def evaluate(pair, seeds, lags):
    y, x, dx = case(pair, seeds)
    t = DT * np.arange(y.shape[0])
    mask = t >= T_SCORE
    vn, an, jn = _norm_limit(dx)
    norm = {"v": vn, "a": an, "j": jn}
    out = {"limits": (vn, an, jn), "lags": {}}
    for lag in lags:
        L = int(round(lag / DT))
        best = [min(oracle(y[:, i, :], dx[:, i, :], order, L, mask)[0] for order in (3, 4)) for i in (0, 1)]
        row = {"oracle": best}
        for law, hn in MODES:
            lim = rs.Limits(vn, an, jn, vertical_axis=2, horizontal_norm=hn)
            runs = [run(lim, y[:, :, s], x[:, :, s], dx[:, :, s], lag, law, norm) for s in range(len(seeds))]
            m = np.mean(runs, axis=0)
            row[(law, hn)] = {"dx": (m[0] / best[0], m[1] / best[1]), "x": m[2],
                              "max_ratio": max(r[3] for r in runs),
                              "violations": sum(r[3] > 1.0 + LIMIT_RTOL for r in runs)}
        out["lags"][lag] = row
    return out


def report(results, seeds, elapsed: float) -> str:
    lines = [_common.measured_by(f"benchmarks/norm_time_optimal.py --seeds {len(seeds)}") + "; PyNumDiff's signals on "
             f"x and y (z at rest), dt {DT} s, N(0, 0.1) noise on each axis (seeds {seeds[0]}..{seeds[-1]}), the "
             "horizontal limits on the Euclidean norms 3x the truth's speed, acceleration and jerk norms; dx RMSE per "
             f"axis from {T_SCORE} s on over the best oracle's of that axis (CA or CJ Kalman, q tuned on the truth), "
             "mean over seeds; the horizontal position RMSE (m); the largest sampled speed, |a|, |jerk| over the norm "
             "limits (worst of the three and of the seeds) and the runs above 1 + LIMIT_RTOL:", "",
             "| x, y | lag (ms) | nested vector dx / oracle (x; y) | position | max ratio | violations | "
             "time-optimal vector dx / oracle (x; y) | position | max ratio | violations | "
             "per-axis time-optimal dx / oracle (x; y) | position | max norm ratio |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for pair, res in results.items():
        for lag, row in res["lags"].items():
            cells = []
            for mode in MODES:
                o = row[mode]
                cells += [f"{o['dx'][0]:.3f}; {o['dx'][1]:.3f}", f"{o['x']:.3f}", f"{o['max_ratio']:.4f}"]
                if mode[1] == "euclid":
                    cells.append(str(o["violations"]))
            lines.append(f"| {pair[0]}, {pair[1]} | {1000 * lag:g} | " + " | ".join(cells) + " |")
    lines += ["", "Limits used (speed, |a|, |jerk|): " + "; ".join(
        f"{p[0]}, {p[1]} {r['limits'][0]:.3g}, {r['limits'][1]:.3g}, {r['limits'][2]:.3g}"
        for p, r in results.items()) + f". Whole run: {elapsed:.0f} s."]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = _common.parser(__doc__)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--lags", type=float, nargs="*", default=list(LAGS))
    args = _common.parse(ap, argv)
    seeds = list(range(1, args.seeds + 1))
    t0 = time.perf_counter()
    results = {pair: evaluate(pair, seeds, args.lags) for pair in PAIRS}
    _common.publish(report(results, seeds, time.perf_counter() - t0), "norm-time-optimal", args.no_docs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
