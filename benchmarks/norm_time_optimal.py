"""The time-optimal velocity law under the horizontal Euclidean norm, on PyNumDiff's protocol in two dimensions;
writes the block ``norm-time-optimal`` of docs/tracker.md (section 2.1).

    python benchmarks/norm_time_optimal.py [--seeds 5] [--lags 0 0.05] [--no-docs]

The horizontal plane ``(x, y)`` of a three-axis record ``(x, y, z up)``: PyNumDiff's simulated signals
(:func:`estimation_protocol.cases`), one on ``x`` and one on ``y`` (pairs below; ``sine`` on both is the diagonal,
the same truth with independent noise), ``z`` the vertical axis at rest, each axis with its own N(0, 0.1) noise
(PyNumDiff's ``random_seed`` s, s + 100, s + 200 for seed s). Horizontal limits on the Euclidean norms: three
times the truth's largest speed ``|(dx, dy)|``, acceleration norm and jerk norm (central differences of the true
velocity, as :func:`estimation_protocol.limits_of` sets one axis'); the vertical axis the largest of them.

Four trackers (the bank, nothing tuned): the nested vector law (``law="nested"``, ``horizontal_norm="euclid"``),
the time-optimal law of the norm (``law="time_optimal"``, ``horizontal_norm="euclid"``), the per-axis
time-optimal law (``law="time_optimal"``, ``horizontal_norm="inf"``) with the same numbers applied to each axis (its
norm may reach ``sqrt(2)`` times the limit), and with the limits divided by ``sqrt(2)`` (the per-axis way to keep
the norm). Scores per horizontal axis: dx RMSE from 0.5 s on against the oracle
Kalman filter (smoother at a lag) of :func:`estimation_protocol.oracle` (constant acceleration or constant jerk,
``q`` tuned on the truth of that axis; the better of the two), the mean over seeds; the horizontal position RMSE
``|p - p_true|``; the largest sampled speed, acceleration norm and jerk norm over their limits (the run's worst of
the three) and the runs above ``1 + LIMIT_RTOL`` (violations).

What the synthesis loses against the vector problem's own optimum (:func:`loss`): from random states
``(e, a)`` of the velocity error and the acceleration (``J = 1``, ``h = 0.01``, no acceleration bound), the steps the
law (:func:`refshaper.methods.tracker._norm_law_kernel.time_optimal_jerk`, the chain advanced exactly) takes to
``|e| <= 1e-3 J h^2`` and ``|a| <= 1e-3 J h``, over the fewest steps ``N`` in which any jerk sequence within the
``J``-disc reaches ``(0, 0)`` exactly: ``N`` by bisection on the feasibility of a linear programme (the terminal
state is linear in the jerks; the disc replaced by the 48-gon around it, which gives a lower bound on ``N``, and by
the 48-gon inside it, an upper bound).
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np
from scipy.optimize import linprog

import _common
import refshaper as rs
from estimation_protocol import DT, T_SCORE, cases, oracle
from refshaper.limits import LIMIT_RTOL
from refshaper.methods.tracker import _norm_law_kernel as NL
from refshaper.methods.tracker import _tracker_layout as L

#: (signal on x, signal on y)
PAIRS = (("sine", "sine"), ("sine", "triangle"), ("pop_dyn", "linear_autonomous"), ("pi_cruise_control", "lorenz_x"))
#: (law, horizontal_norm, the factor on the limits): the per-axis law at 1 (its norm up to sqrt(2) times the limit)
#: and at 1 / sqrt(2) (the per-axis way to keep the norm)
MODES = (("nested", "euclid", 1.0), ("time_optimal", "euclid", 1.0), ("time_optimal", "inf", 1.0),
         ("time_optimal", "inf", 1.0 / math.sqrt(2.0)))
LAGS = (0.0, 0.05)


def _norm_limit(dx: np.ndarray) -> tuple[float, float, float]:
    """Three times the truth's largest speed, acceleration norm, jerk norm (``dx``: (n, 2, seeds); one truth)."""
    v = dx[:, :, 0]
    a = np.gradient(v, DT, axis=0)
    j = np.gradient(a, DT, axis=0)
    return tuple(3.0 * float(np.linalg.norm(w, axis=1).max()) for w in (v, a, j))


def case(pair, seeds):
    """The noisy records (n, 3, seeds), the true positions and velocities of the horizontal axes (n, 2, seeds)."""
    yx, xx, dxx = cases(pair[0], seeds)[:3]
    yy, xy, dxy = cases(pair[1], [s + 100 for s in seeds])[:3]
    yz, xz = cases("sine", [s + 200 for s in seeds])[:2]  # z: PyNumDiff's noise alone
    return np.stack([yx, yy, yz - xz], axis=1), np.stack([xx, xy], axis=1), np.stack([dxx, dxy], axis=1)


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
        for law, hn, f in MODES:
            lim = rs.Limits(f * vn, f * an, f * jn, vertical_axis=2, horizontal_norm=hn)
            runs = [run(lim, y[:, :, s], x[:, :, s], dx[:, :, s], lag, law, norm) for s in range(len(seeds))]
            m = np.mean(runs, axis=0)
            row[(law, hn, f)] = {"dx": (m[0] / best[0], m[1] / best[1]), "x": m[2],
                              "max_ratio": max(r[3] for r in runs),
                              "violations": sum(r[3] > 1.0 + LIMIT_RTOL for r in runs)}
        out["lags"][lag] = row
    return out


def law_steps(e: np.ndarray, a: np.ndarray, jmax: float, h: float, tol: float = 1e-3, nmax: int = 100000) -> int:
    """Steps the vector law takes from the velocity error ``e`` and acceleration ``a`` (target at rest) to within
    ``tol J h^2`` and ``tol J h``, the chain advanced exactly under each step's jerk."""
    st = np.zeros((L.N_STATE, 3))
    st[L.V, :2], st[L.A, :2] = e, a
    for n in range(nmax):
        if np.linalg.norm(st[L.V, :2]) <= tol * jmax * h * h and np.linalg.norm(st[L.A, :2]) <= tol * jmax * h:
            return n
        st[L.VCMD, :2] = 0.0
        NL.time_optimal_jerk(st, 3.0, 0, math.inf, math.inf, jmax, h)
        u = st[L.JERK, :2]
        st[L.V, :2], st[L.A, :2] = st[L.V, :2] + h * st[L.A, :2] + 0.5 * h * h * u, st[L.A, :2] + h * u
    return nmax


def _reachable(n: int, e: np.ndarray, a: np.ndarray, jmax: float, h: float, sides: int, inner: bool) -> bool:
    """Whether some ``n`` jerks within the ``sides``-gon around (``inner``: inside) the ``J``-disc take ``(e, a)``
    to ``(0, 0)``: ``e_n = e + n h a + sum_k h^2 (n - k - 1/2) u_k``, ``a_n = a + h sum_k u_k``."""
    c = h * h * (n - np.arange(n) - 0.5)
    a_eq = np.zeros((4, 2 * n))
    b_eq = np.zeros(4)
    for i in range(2):
        a_eq[i, i::2], b_eq[i] = c, -(e[i] + n * h * a[i])
        a_eq[2 + i, i::2], b_eq[2 + i] = h, -a[i]
    q = 2.0 * np.pi * np.arange(sides) / sides
    facets = np.column_stack([np.cos(q), np.sin(q)])
    a_ub = np.zeros((sides * n, 2 * n))
    for k in range(n):
        a_ub[k * sides:(k + 1) * sides, 2 * k:2 * k + 2] = facets
    r = jmax * math.cos(math.pi / sides) if inner else jmax
    res = linprog(np.zeros(2 * n), A_ub=a_ub, b_ub=np.full(sides * n, r), A_eq=a_eq, b_eq=b_eq,
                  bounds=(None, None), method="highs")
    return res.status == 0


def fewest_steps(e: np.ndarray, a: np.ndarray, jmax: float, h: float, sides: int = 48, inner: bool = False) -> int:
    """The fewest steps to ``(0, 0)`` with the jerk within the polygon (:func:`_reachable`; bisection)."""
    lo, hi = 0, 16
    while not _reachable(hi, e, a, jmax, h, sides, inner):
        lo, hi = hi, 2 * hi
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if _reachable(mid, e, a, jmax, h, sides, inner) else (mid, hi)
    return hi


def loss(n_states: int, seed: int = 1) -> dict:
    """The law's steps over the fewest (lower and upper bound) from ``n_states`` random states: ``|e|`` log-uniform
    in [0.01, 1] m/s (20-200 steps), ``a`` at a uniform angle to it with ``|a|`` up to ``2 sqrt(J |e|)``; and as many
    collinear states (``a`` along ``e`` or against it)."""
    rng = np.random.default_rng(seed)
    jmax, h = 1.0, 0.01
    out = {}
    for kind in ("any angle", "collinear"):
        rows = []
        for _ in range(n_states):
            q = rng.uniform(0.0, 2.0 * np.pi)
            e = 10.0 ** rng.uniform(-2.0, 0.0) * np.array([math.cos(q), math.sin(q)])
            q += rng.uniform(0.0, 2.0 * np.pi) if kind == "any angle" else np.pi * rng.integers(0, 2)
            a = rng.uniform(0.0, 2.0) * math.sqrt(jmax * np.linalg.norm(e)) * np.array([math.cos(q), math.sin(q)])
            rows.append((law_steps(e, a, jmax, h), fewest_steps(e, a, jmax, h), fewest_steps(e, a, jmax, h, inner=True)))
        out[kind] = np.array(rows, float)
    return out


def _ratio(r: float) -> str:
    """A limit ratio: six decimals, or its distance from 1 where it is within rounding of 1."""
    if abs(r - 1.0) >= 5e-7:
        return f"{r:.6f}"
    return "1" if r == 1.0 else f"1 {'+' if r > 1.0 else '-'} {abs(r - 1.0):.0e}"


def report(results, loss_res, n_loss: int, seeds, elapsed: float) -> str:
    lines = [_common.measured_by(f"benchmarks/norm_time_optimal.py --seeds {len(seeds)}") + "; PyNumDiff's signals on "
             f"x and y (z at rest), dt {DT} s, N(0, 0.1) noise on each axis (seeds {seeds[0]}..{seeds[-1]}), the "
             "horizontal limits on the Euclidean norms 3x the truth's speed, acceleration and jerk norms; dx RMSE per "
             f"axis from {T_SCORE} s on over the best oracle's of that axis (CA or CJ Kalman, q tuned on the truth), "
             "mean over seeds; the horizontal position RMSE (m); the largest sampled speed, |a|, |jerk| over the norm "
             "limits (worst of the three and of the seeds) and the runs above 1 + LIMIT_RTOL:", "",
             "| x, y | lag (ms) | nested vector dx / oracle (x; y) | position | max ratio | violations | "
             "time-optimal vector dx / oracle (x; y) | position | max ratio | violations | "
             "per-axis time-optimal dx / oracle (x; y) | position | max norm ratio | "
             "per-axis time-optimal at the limits / sqrt(2) | position | max norm ratio | violations |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for pair, res in results.items():
        for lag, row in res["lags"].items():
            cells = []
            for mode in MODES:
                o = row[mode]
                cells += [f"{o['dx'][0]:.3f}; {o['dx'][1]:.3f}", f"{o['x']:.3f}", _ratio(o["max_ratio"])]
                if mode[2] < 1.0 or mode[1] == "euclid":
                    cells.append(str(o["violations"]))
            lines.append(f"| {pair[0]}, {pair[1]} | {1000 * lag:g} | " + " | ".join(cells) + " |")
    lines += ["", "Limits used (speed, |a|, |jerk|): " + "; ".join(
        f"{p[0]}, {p[1]} {r['limits'][0]:.3g}, {r['limits'][1]:.3g}, {r['limits'][2]:.3g}"
        for p, r in results.items()) + "."]
    lines += ["", f"What the synthesis loses (`loss()`, {n_loss} random states of each kind, `J = 1`, `h = "
              "0.01`, no acceleration bound; 20-200 steps): the law's steps to the target against the fewest steps "
              "in which any jerk within the `J`-disc reaches it (a linear programme on the 48-gon around the disc, a "
              "lower bound; the 48-gon inside gives an upper bound, apart by the largest difference shown):", "",
              "| states | law / fewest: median | 90th percentile | largest | extra steps: median, largest | "
              "bounds apart by (steps) |", "|---|---:|---:|---:|---:|---:|"]
    for kind, r in loss_res.items():
        ratio, extra = r[:, 0] / r[:, 1], r[:, 0] - r[:, 1]
        lines.append(f"| {kind} | {np.median(ratio):.3f} | {np.percentile(ratio, 90):.3f} | {ratio.max():.3f} | "
                     f"{np.median(extra):.0f}, {extra.max():.0f} | {np.abs(r[:, 2] - r[:, 1]).max():.0f} |")
    lines += ["", f"Whole run: {elapsed:.0f} s."]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = _common.parser(__doc__)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--lags", type=float, nargs="*", default=list(LAGS))
    ap.add_argument("--states", type=int, default=40, help="random states of the loss table, of each kind")
    args = _common.parse(ap, argv)
    seeds = list(range(1, args.seeds + 1))
    t0 = time.perf_counter()
    results = {pair: evaluate(pair, seeds, args.lags) for pair in PAIRS}
    loss_res = loss(args.states)
    _common.publish(report(results, loss_res, args.states, seeds, time.perf_counter() - t0), "norm-time-optimal",
                    args.no_docs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
