"""The tracker as an estimator, on PyNumDiff's benchmark protocol; writes the block ``estimation-protocol`` of
docs/tracker.md.

    python benchmarks/estimation_protocol.py [--seeds 5] [--lags 0 0.02 0.05 0.1 0.2] [--no-docs]

Protocol (PyNumDiff's own simulated signals, ``pynumdiff.utils.simulate``): ``sine``, ``triangle``, ``pop_dyn``,
``linear_autonomous``, ``pi_cruise_control``, ``lorenz_x``, 4 s at dt = 0.01 s, normal noise of std 0.1 drawn by
PyNumDiff itself (``random_seed`` = 1 .. N). Limits per signal: three times the truth's own largest |v|, |a| and
|jerk| (the acceleration and jerk are central differences of the true velocity at dt: at a corner of ``triangle``
that is the velocity step over a sample period; an engineer sets a vehicle's limits above what the reference needs).

Opponents, each given the true noise variance 0.01:

* **the oracle Kalman filters**: causal Kalman filters of the constant-acceleration (white-jerk) and the
  constant-jerk (white-snap) model, exact discretisation, a diffuse start (the first sample's position, large
  velocity / acceleration / jerk variances), whose process-noise intensity ``q`` is tuned **on the truth**: the ``q``
  that minimises the mean dx RMSE over the seeds of the signal (a grid of log q over 18 decades, then a golden-section
  search in the best bracket). The ratio "tracker / oracle" therefore compares an untuned method with the best of a
  kind that was shown the answer;
* with a lag ``L``: the **fixed-lag Kalman smoother** of the same models (the Rauch-Tung-Striebel smoother over the
  data up to ``t_k + L``, evaluated at ``t_k``), its ``q`` tuned on the truth at that lag;
* the **feasible oracle** (a column, not an opponent): the same oracle with its ``q`` lowered until its own velocity
  could be a limit-keeping output's (over the scored rows, its differences within ``A`` and its second differences
  within ``J dt^2``, as every output within the limits has), the largest such ``q``. The output of a chain within
  the limits that is such a Kalman estimate is at best that one: where it is above 1.1 times the oracle, the target
  "within 1.1 times the oracle" is out of reach for such an output (the tracker's chain is not one: no bound on it);
* the **yardstick followers** (columns; ``benchmarks/bench/follower_yardstick.py``): causal followers of a given
  estimate within the limits at every instant, an LQ one and a time-optimal one (Ruckig), tuned **on the truth**,
  on the best oracle's estimate and on the bank's (there also with the x RMSE held within the tracker's). Where
  even the oracle's yardsticks are above 1.1, no follower of those kinds meets the target there.

The tracker: ``refshaper.track(limits, noisy, dt, predictor="bank", lag=L)``, nothing tuned (and in tables of their
own the opt-in follower ``follow="estimate"`` and the time-optimal velocity law ``law="time_optimal"``); its row k is
compared with the truth at the row's own time (``Series.t``). Where the Series carries ``x_std, dx_std, ddx_std``
(the output's uncertainty, ``docs/tracker.md`` section 4) the table gives the fraction of the truth within +-2 sd of
the output's x, dx and ddx (the true acceleration: central differences of the true velocity), and of the predictor's
own dx estimate within its own +-2 sd (``info["predictor_estimate"]``, ``info["predictor_std"]``), and that
estimate's dx RMSE; the output's mean-square dx error split about that estimate (:func:`split`: the output's
deviation from it, its own error, and twice their covariance, which is not small where the limits bind). Scores:
dx RMSE (and x RMSE) against the truth over the samples from 0.5 s on (a start-up common to every method: the
tracker starts at rest, the truth does not); the largest |v|/v_max, |a|/a_max, |jerk|/j_max of the tracker's
output (a violation is a ratio above 1 + 1e-9).
"""

from __future__ import annotations

import inspect
import math
import sys
import time
import warnings

import numpy as np

import _common
import refshaper as rs
from bench.follower_yardstick import held, split, time_optimal_yardstick, yardstick
from refshaper.limits import LIMIT_RTOL

DT = 0.01
DURATION = 4.0
NOISE_STD = 0.1
T_SCORE = 0.5
SIGNALS = ("sine", "triangle", "pop_dyn", "linear_autonomous", "pi_cruise_control", "lorenz_x")
LAGS = (0.0, 0.02, 0.05, 0.1, 0.2)
PREDICTOR_KW: dict = {"predictor": "bank"}  # the tracker measured: the bank (--predictor)
FOLLOWS = "follow" in inspect.signature(rs.track).parameters  # the follower's table (follow="estimate")
LAWS = "law" in inspect.signature(rs.track).parameters  # the time-optimal velocity law's table (law="time_optimal")


# ------------------------------------------------------------------------------------------- the signals
def simulate(signal: str, seed: int):
    """PyNumDiff's signal: (noisy x, true x, true dx), 1-D arrays at DT."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from pynumdiff.utils import simulate as sim
    f = getattr(sim, signal)
    noisy, x, dx = f(duration=DURATION, noise_type="normal", noise_parameters=(0, NOISE_STD), random_seed=seed, dt=DT)
    return np.asarray(noisy, float), np.asarray(x, float), np.asarray(dx, float)


def cases(signal: str, seeds):
    """The protocol's records of ``signal``, one column a seed: noisy y, true x, true dx (``(n, seeds)`` arrays), the
    times and the limits (:func:`limits_of` the truth, the same for every seed)."""
    sims = [simulate(signal, s) for s in seeds]
    y, x, dx = (np.stack([s[i] for s in sims], axis=1) for i in range(3))
    return y, x, dx, DT * np.arange(y.shape[0]), limits_of(dx[:, 0])


def limits_of(dx: np.ndarray, factor: float = 3.0) -> rs.Limits:
    """``factor`` times the truth's largest |v|, |a|, |jerk| (a, jerk: central differences of the true velocity)."""
    a = np.gradient(dx, DT)
    j = np.gradient(a, DT)
    return rs.Limits(v_max=factor * float(np.abs(dx).max()), accel_max=factor * float(np.abs(a).max()),
                     jerk_max=factor * float(np.abs(j).max()))


# ------------------------------------------------------------------------------------------- the oracle
def _model(order: int, dt: float, q: float):
    """``F`` and ``Q`` of the chain of ``order`` integrators (states position .. derivative order-1) driven by white
    noise of intensity ``q`` on its last derivative, exact discretisation."""
    n = order
    F = np.zeros((n, n))
    for i in range(n):
        for k in range(i, n):
            F[i, k] = dt ** (k - i) / math.factorial(k - i)
    Q = np.zeros((n, n))
    m = n - 1
    for i in range(n):
        for k in range(n):
            p = 2 * m + 1 - i - k
            Q[i, k] = q * dt ** p / (math.factorial(m - i) * math.factorial(m - k) * p)
    return F, Q


def _filter_gains(order: int, n: int, dt: float, q: float, r: float, prior: np.ndarray):
    """The data-independent part of the Kalman filter: gains K_k, filtered P_k|k and predicted P_k|k-1."""
    F, Q = _model(order, dt, q)
    K = np.zeros((n, order))
    Pf = np.zeros((n, order, order))
    Pp = np.zeros((n, order, order))
    P = np.diag(prior).astype(float)
    for k in range(n):
        if k > 0:
            P = F @ P @ F.T + Q
        Pp[k] = P
        s = P[0, 0] + r
        g = P[:, 0] / s
        P = P - np.outer(g, g) * s
        P = 0.5 * (P + P.T)
        K[k] = g
        Pf[k] = P
    return F, K, Pf, Pp


def kalman(y: np.ndarray, order: int, q: float, r: float, lag_samples: int = 0) -> np.ndarray:
    """Estimates of (x, dx, ...) for samples ``y`` of shape (n, n_seeds): causal (``lag_samples = 0``) or the
    fixed-lag smoother, row k the estimate of ``t_k`` from the data up to ``t_{k + lag}`` (rows whose window runs past
    the record use the data there is). Returns shape (n, order, n_seeds)."""
    n = y.shape[0]
    prior = np.array([r] + [1e8] * (order - 1))
    F, K, Pf, Pp = _filter_gains(order, n, DT, q, r, prior)
    xf = np.zeros((n, order, y.shape[1]))
    xp = np.zeros_like(xf)
    x = np.zeros((order, y.shape[1]))
    x[0] = y[0]
    for k in range(n):
        if k > 0:
            x = F @ x
        xp[k] = x
        if k == 0:
            xf[k] = x
            continue
        x = x + np.outer(K[k], y[k] - x[0])
        xf[k] = x
    if lag_samples == 0:
        return xf
    C = np.zeros((n, order, order))  # RTS gains C_k = P_k|k F^T P_k+1|k^-1
    for k in range(n - 1):
        C[k] = np.linalg.solve(Pp[k + 1].T, (Pf[k] @ F.T).T).T
    idx = np.minimum(np.arange(n) + lag_samples, n - 1)  # each row's smoothing runs back from its window's end
    out = xf[idx].copy()
    rows = np.arange(n)
    for _ in range(lag_samples):
        go = idx > rows
        i = idx[go]
        out[go] = xf[i - 1] + np.einsum("kab,kbs->kas", C[i - 1], out[go] - xp[i])
        idx[go] -= 1
    return out


def _dx_rmse(est_dx: np.ndarray, dx: np.ndarray, mask: np.ndarray) -> float:
    """The mean over seeds of each seed's dx RMSE over the scored rows."""
    e = est_dx[mask] - dx[mask]
    return float(np.mean(np.sqrt(np.mean(e * e, axis=0))))


def oracle(y: np.ndarray, dx: np.ndarray, order: int, lag_samples: int, mask: np.ndarray):
    """The Kalman filter (smoother) of ``order`` whose ``log10 q`` minimises the mean dx RMSE over the seeds."""
    r = NOISE_STD ** 2

    def cost(lq: float) -> float:
        e = kalman(y, order, 10.0 ** lq, r, lag_samples)[:, 1, :]
        return _dx_rmse(e, dx, mask)

    grid = np.arange(-6.0, 12.01, 0.5)
    vals = [cost(g) for g in grid]
    i = int(np.argmin(vals))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    g = (math.sqrt(5.0) - 1.0) / 2.0
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = cost(c), cost(d)
    for _ in range(25):
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = cost(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = cost(d)
    best = min((fc, c), (fd, d), (vals[i], grid[i]))
    return best[0], best[1], bool(i in (0, grid.size - 1))


def keeps_limits(est_dx: np.ndarray, lim: rs.Limits, mask: np.ndarray) -> bool:
    """Whether an estimate's velocity could be a limit-keeping output's: over the scored rows of every seed its own
    differences stay within the limits, ``max |diff(dx)| / dt <= A`` and ``max |diff(dx, 2)| / dt^2 <= J`` (any
    output within the limits has both, since its jerk between two samples is within ``J``)."""
    v = est_dx[mask]
    return bool(np.abs(np.diff(v, axis=0)).max() / DT <= lim.accel_max
                and np.abs(np.diff(v, n=2, axis=0)).max() / DT ** 2 <= lim.jerk_max)


def feasible_oracle(y: np.ndarray, dx: np.ndarray, order: int, lag_samples: int, mask: np.ndarray, lim: rs.Limits,
                    log10_q: float):
    """The **feasible oracle**: the oracle Kalman filter (smoother) of ``order`` with its ``q`` lowered until its own
    estimate keeps the limits (:func:`keeps_limits`): the largest ``log10 q <= log10_q`` that does, found by a scan
    down in quarter decades to the grid's bottom (1e-6) and a bisection on the last bracket. Returns (its dx RMSE,
    its log10 q), or (nan, nan) when no ``q`` down to the grid's bottom keeps the limits. An output within the limits
    that is such a Kalman estimate can at best be this one; the tracker's chain is not one (it is no linear
    estimate), so this is no bound on it."""
    r = NOISE_STD ** 2

    def ok(lq: float) -> bool:
        return keeps_limits(kalman(y, order, 10.0 ** lq, r, lag_samples)[:, 1, :], lim, mask)

    hi, lo = math.nan, log10_q
    while not ok(lo):
        hi, lo = lo, lo - 0.25
        if lo < -6.0:
            return math.nan, math.nan
    if hi == hi:
        for _ in range(12):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return _dx_rmse(kalman(y, order, 10.0 ** lo, r, lag_samples)[:, 1, :], dx, mask), lo


def implied(est_dx: np.ndarray, lim: rs.Limits, mask: np.ndarray):
    """What an estimate's velocity would ask of a vehicle: the largest |a|/A and the median |jerk|/J of its own
    differences (``diff(dx) / dt``, ``diff(dx, 2) / dt^2``) over the scored rows (all seeds)."""
    v = est_dx[mask]
    a = np.diff(v, axis=0) / DT
    j = np.diff(v, n=2, axis=0) / DT ** 2
    return float(np.abs(a).max() / lim.accel_max), float(np.median(np.abs(j)) / lim.jerk_max)


# ------------------------------------------------------------------------------------------- the tracker
def tracker_supports_lag() -> bool:
    return "lag" in inspect.signature(rs.track).parameters


def run_tracker(lim: rs.Limits, y: np.ndarray, lag: float, follow: str = "off", law: str = "nested"):
    """The tracker's default (``follow``: the follower, ``law``: the time-optimal velocity law, ``docs/tracker.md``
    section 3); (t, x, dx, max ratio of v, a, jerk to their limits, the output's sd, the predictor's dx and its sd)."""
    kw = {"lag": lag} if lag > 0 else {}
    if follow != "off":
        kw["follow"] = follow
    if law != "nested":
        kw["law"] = law
    r = rs.track(lim, y, DT, **PREDICTOR_KW, **kw)
    ratio = max(float(np.abs(r.dx).max()) / lim.v_max, float(np.abs(r.ddx).max()) / lim.accel_max,
                float(np.abs(r.dddx).max()) / lim.jerk_max)
    sd = None if getattr(r, "dx_std", None) is None else (r.x_std[:, 0], r.dx_std[:, 0], r.ddx_std[:, 0], r.ddx[:, 0])
    est, own = r.info.get("predictor_estimate"), r.info.get("predictor_std")
    return (r.t, r.x[:, 0], r.dx[:, 0], ratio, sd,
            None if est is None else (est["dx"][:, 0], own["dx"][:, 0], est["x"][:, 0], est["ddx"][:, 0]))



def evaluate(signal: str, seeds, lags):
    y, x, dx, t, lim = cases(signal, seeds)
    ddx = np.gradient(dx, DT, axis=0)
    out = {"limits": (lim.v_max, lim.accel_max, lim.jerk_max), "rms_dx": float(np.sqrt(np.mean(dx[:, 0] ** 2))),
           "lags": {}}
    for lag in lags:
        L = int(round(lag / DT))
        mask = t >= T_SCORE
        row = {}
        for order, name in ((3, "kf_ca"), (4, "kf_cj")):
            val, lq, edge = oracle(y, dx, order, L, mask)
            a_ratio, j_ratio = implied(kalman(y, order, 10.0 ** lq, NOISE_STD ** 2, L)[:, 1, :], lim, mask)
            fdx, flq = feasible_oracle(y, dx, order, L, mask, lim, lq)
            row[name] = {"dx": val, "log10_q": lq, "edge": edge, "a_ratio": a_ratio, "j_ratio": j_ratio,
                         "feasible_dx": fdx, "feasible_log10_q": flq}
        bo = min(row.values(), key=lambda o: o["dx"])
        order = 3 if bo is row["kf_ca"] else 4
        ko = kalman(y, order, 10.0 ** bo["log10_q"], NOISE_STD ** 2, L)  # the yardstick on the oracle's estimate
        jz = np.zeros(y.shape[0])
        ocases = [(np.ascontiguousarray(ko[:, :3, s]), np.ascontiguousarray(ko[:, 3, s]) if order == 4 else jz,
                   x[:, s], dx[:, s], mask) for s in range(y.shape[1])]
        yo = yardstick(ocases, DT, lim)
        row["yard_oracle"] = {"dx": yo["dx"], "x": yo["x"], "params": yo["params"]}
        row["to_oracle"] = time_optimal_yardstick(ocases, DT, lim)
        if lag == 0 or tracker_supports_lag():
            dxs, ratios, xs, cover, pdx, pcover, px, splits, bcases = [], [], [], [], [], [], [], [], []
            for s in range(y.shape[1]):
                tt, xe, de, ratio, sd, pe = run_tracker(lim, y[:, s], lag)
                k = np.rint((tt - t[0]) / DT).astype(int)  # the truth at each row's own time
                ok = (k >= 0) & (tt >= T_SCORE - 1e-9)
                if pe is not None:
                    kk = np.maximum(k, 0)
                    splits.append(split(de[ok], pe[0][ok], dx[k[ok], s]))
                    bcases.append((held(np.stack([pe[2], pe[0], pe[3]], axis=1)), np.zeros(tt.size), x[kk, s],
                                   dx[kk, s], ok))
                dxs.append(float(np.sqrt(np.mean((de[ok] - dx[k[ok], s]) ** 2))))
                xs.append(float(np.sqrt(np.mean((xe[ok] - x[k[ok], s]) ** 2))))
                ratios.append(ratio)
                if sd is not None:  # the output's x, dx, ddx within +-2 of their sd
                    cover.append([float(np.mean(np.abs(o[ok] - z[k[ok], s]) <= 2.0 * d[ok]))
                                  for o, z, d in ((xe, x, sd[0]), (de, dx, sd[1]), (sd[3], ddx, sd[2]))])
                if pe is not None:
                    pdx.append(float(np.sqrt(np.mean((pe[0][ok] - dx[k[ok], s]) ** 2))))
                    pcover.append(float(np.mean(np.abs(pe[0][ok] - dx[k[ok], s]) <= 2.0 * pe[1][ok])))
                    px.append(float(np.sqrt(np.mean((pe[2][ok] - x[k[ok], s]) ** 2))))
            if FOLLOWS:  # the follower (opt-in): its dx and x RMSE, its limits
                fd, fx, fr, fs = [], [], [], []
                for s in range(y.shape[1]):
                    tt, xe, de, ratio, _, pe = run_tracker(lim, y[:, s], lag, "estimate")
                    k = np.rint((tt - t[0]) / DT).astype(int)
                    ok = (k >= 0) & (tt >= T_SCORE - 1e-9)
                    fd.append(float(np.sqrt(np.mean((de[ok] - dx[k[ok], s]) ** 2))))
                    fx.append(float(np.sqrt(np.mean((xe[ok] - x[k[ok], s]) ** 2))))
                    fr.append(ratio)
                    fs.append(split(de[ok], pe[0][ok], dx[k[ok], s]))
                row["follow"] = {"dx": float(np.mean(fd)), "x": float(np.mean(fx)), "max_ratio": float(max(fr)),
                                 "violations": int(sum(r > 1.0 + LIMIT_RTOL for r in fr)),
                                 "split": tuple(np.mean(fs, axis=0))}
            if LAWS:  # the time-optimal velocity law (opt-in): its dx and x RMSE, its limits
                ld, lx, lr = [], [], []
                for s in range(y.shape[1]):
                    tt, xe, de, ratio, _, _ = run_tracker(lim, y[:, s], lag, law="time_optimal")
                    k = np.rint((tt - t[0]) / DT).astype(int)
                    ok = (k >= 0) & (tt >= T_SCORE - 1e-9)
                    ld.append(float(np.sqrt(np.mean((de[ok] - dx[k[ok], s]) ** 2))))
                    lx.append(float(np.sqrt(np.mean((xe[ok] - x[k[ok], s]) ** 2))))
                    lr.append(ratio)
                row["law"] = {"dx": float(np.mean(ld)), "x": float(np.mean(lx)), "max_ratio": float(max(lr)),
                              "violations": int(sum(r > 1.0 + LIMIT_RTOL for r in lr))}
            row["tracker"] = {"dx": float(np.mean(dxs)), "x": float(np.mean(xs)), "max_ratio": float(max(ratios)),
                              "violations": int(sum(r > 1.0 + LIMIT_RTOL for r in ratios)),
                              "cover": tuple(np.mean(cover, axis=0)) if cover else (math.nan,) * 3,
                              "pred_dx": float(np.mean(pdx)) if pdx else math.nan,
                              "pred_x": float(np.mean(px)) if px else math.nan,
                              "pred_cover": float(np.mean(pcover)) if pcover else math.nan,
                              "split": tuple(np.mean(splits, axis=0)) if splits else (math.nan,) * 4}
            if bcases:  # the yardstick on the bank's estimate: dx-best, and dx-best with x within the tracker's
                yb = yardstick(bcases, DT, lim, x_cap=float(np.mean(xs)))
                row["yard_bank"] = {"dx": yb["dx"], "x": yb["x"], "params": yb["params"],
                                    "capped": yb["capped"]}
                row["to_bank"] = time_optimal_yardstick(bcases, DT, lim, x_cap=float(np.mean(xs)))
        out["lags"][lag] = row
    return out


def fmt(v: float) -> str:
    if not math.isfinite(v):
        return "-"
    return f"{v:.3g}" if 1e-3 <= abs(v) < 1e4 else f"{v:.1e}"


def _or_inf(v: float) -> float:
    return v if v == v else math.inf


def _feasible_ratio(row) -> float:
    """The best feasible oracle's dx RMSE over the best oracle's (inf where none keeps the limits)."""
    best = min(row["kf_ca"]["dx"], row["kf_cj"]["dx"])
    return min(_or_inf(row["kf_ca"]["feasible_dx"]), _or_inf(row["kf_cj"]["feasible_dx"])) / best


def report(results, seeds, lags, elapsed: float) -> str:
    lines = [_common.measured_by(f"benchmarks/estimation_protocol.py --seeds {len(seeds)}") + "; PyNumDiff's signals, "
             f"dt {DT} s, N(0, {NOISE_STD}) noise (seeds {seeds[0]}..{seeds[-1]}), limits 3x the truth's; dx RMSE "
             f"from {T_SCORE} s on, mean over seeds. Oracle: the Kalman filter (smoother at a lag) of constant "
             "acceleration (CA) or constant jerk (CJ) whose q is tuned on the truth.", ""]
    lines += ["| signal | lag (ms) | RMS dx of truth | oracle CA dx RMSE (log10 q) | oracle CJ dx RMSE (log10 q) | "
              "best oracle's own max \\|a\\|/A, median \\|jerk\\|/J | feasible oracle / best oracle (model, log10 q) | "
              "tracker dx RMSE | tracker / best oracle | "
              "tracker max v, a, j ratio | violations | truth within the output's x, dx, ddx +-2 sd | its predictor's "
              "dx RMSE / best "
              "oracle | truth within the predictor's dx +-2 sd |",
              "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    worst: dict = {}
    for signal, res in results.items():
        for lag, row in res["lags"].items():
            ca, cj = row["kf_ca"], row["kf_cj"]
            best = min(ca["dx"], cj["dx"])
            bo = ca if ca["dx"] <= cj["dx"] else cj
            tr = row.get("tracker")
            ratio = tr["dx"] / best if tr else math.nan
            worst[lag] = max(worst.get(lag, 0.0), ratio) if tr else math.nan
            edge = lambda o: " (grid edge)" if o["edge"] else ""
            fo, fname = min((ca, "CA"), (cj, "CJ"), key=lambda o: _or_inf(o[0]["feasible_dx"]))
            feas = (f"{fo['feasible_dx'] / best:.2f} ({fname}, {fo['feasible_log10_q']:.2f})"
                    if math.isfinite(_or_inf(fo["feasible_dx"])) else "none down to q = 1e-6")
            lines.append(
                f"| {signal} | {1000 * lag:g} | {fmt(res['rms_dx'])} | {fmt(ca['dx'])} ({ca['log10_q']:.2f}){edge(ca)} "
                f"| {fmt(cj['dx'])} ({cj['log10_q']:.2f}){edge(cj)} | {bo['a_ratio']:.2f}, {bo['j_ratio']:.2f} | {feas} | "
                f"{fmt(tr['dx']) if tr else 'no lag mode'} | {fmt(ratio)} | "
                f"{(tr['max_ratio'] if tr else math.nan):.4f} | {tr['violations'] if tr else '-'} | "
                f"{', '.join(f'{c:.3f}' for c in tr['cover']) if tr else '-'} | "
                f"{fmt(tr['pred_dx'] / best) if tr else '-'} | "
                f"{fmt(tr['pred_cover']) if tr else '-'} |")
    lags_run = list(next(iter(results.values()))["lags"])
    if FOLLOWS:
        lines += ["", "The follower (`follow=\"estimate\"`, opt-in, section 3) against the law of before: the output's dx "
                  "RMSE / best oracle and x RMSE (m), the bank's estimate's own x RMSE; the follower's largest v, a, j "
                  "ratio and its violations:", "",
                  "| signal | lag (ms) | today dx / oracle | today x RMSE | follower dx / oracle | follower x RMSE | "
                  "estimate's x RMSE | follower max v, a, j ratio | violations |",
                  "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for signal, res in results.items():
            for lag, row in res["lags"].items():
                best = min(row["kf_ca"]["dx"], row["kf_cj"]["dx"])
                tr, fo = row.get("tracker"), row.get("follow")
                if tr and fo:
                    lines.append(f"| {signal} | {1000 * lag:g} | {tr['dx'] / best:.3f} | {tr['x']:.4f} | "
                                 f"{fo['dx'] / best:.3f} | {fo['x']:.4f} | {tr['pred_x']:.4f} | {fo['max_ratio']:.4f} | "
                                 f"{fo['violations']} |")
    if LAWS:
        lines += ["", "The time-optimal velocity law (`law=\"time_optimal\"`, opt-in, section 3) against the nested law "
                  "(today's default): the output's dx RMSE / best oracle and x RMSE (m); the time-optimal yardstick on "
                  "the bank's estimate (Ruckig, `w_r` tuned on the truth, the table below) with its x RMSE; the law's "
                  "largest v, a, j ratio and its violations:", "",
                  "| signal | lag (ms) | nested dx / oracle | nested x RMSE | time_optimal dx / oracle | "
                  "time_optimal x RMSE | yardstick time-optimal on the bank's dx / oracle (x RMSE) | "
                  "time_optimal max v, a, j ratio | violations |",
                  "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for signal, res in results.items():
            for lag, row in res["lags"].items():
                best = min(row["kf_ca"]["dx"], row["kf_cj"]["dx"])
                tr, lw, tb = row.get("tracker"), row.get("law"), row.get("to_bank")
                if tr and lw:
                    yard = f"{tb['dx'] / best:.3f} ({tb['x']:.3f})" if tb else "-"
                    lines.append(f"| {signal} | {1000 * lag:g} | {tr['dx'] / best:.3f} | {tr['x']:.4f} | "
                                 f"{lw['dx'] / best:.3f} | {lw['x']:.4f} | {yard} | {lw['max_ratio']:.4f} | "
                                 f"{lw['violations']} |")
    lines += ["", "What a follower of the estimate can do, and where the output's error goes. Two **yardstick "
              "followers** (`benchmarks/bench/follower_yardstick.py`), causal and within the limits at every instant, "
              "each tuned on the truth like the oracle's `q`: *LQ*, a linear-quadratic state feedback on the error "
              "from the estimate, its jerk clipped at `J` and passed through the tracker's own safety filter (weights "
              "`w` rad/s, `cx`, `ca`); *time-optimal*, Ruckig's time-optimal profile to the estimate's velocity and "
              "acceleration re-targeted every sample, the position corrected only through the velocity target at "
              "the rate `w_r` (rad/s; 0: the position free). Each run on the best oracle's estimate and on the "
              "bank's: dx RMSE / best oracle (x RMSE m; the tuned weights); then the best of the two on the bank's "
              "estimate with its x RMSE held within the tracker's; the tracker; and the output's mean-square dx "
              "error split about the bank's estimate it follows, `E(y - z)^2 = E(y - e)^2 + E(e - z)^2 + 2 E(y - "
              "e)(e - z)` (output, estimate, truth), each term over the best oracle's mean square, for today's law "
              "and the follower:", "",
              "| signal | lag (ms) | LQ on the oracle's estimate | time-optimal on the oracle's | LQ on the bank's | "
              "time-optimal on the bank's | the better, on the bank's, x within the tracker's | tracker dx / oracle "
              "(x RMSE) | today: deviation^2 + estimate^2 + cross | follower: deviation^2 + estimate^2 + cross |",
              "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for signal, res in results.items():
        for lag, row in res["lags"].items():
            best = min(row["kf_ca"]["dx"], row["kf_cj"]["dx"])
            tr, fo = row.get("tracker"), row.get("follow")
            yb, tb = row.get("yard_bank"), row.get("to_bank")
            ys = lambda o, b=best: (f"{o['dx'] / b:.3f} ({o['x']:.3f}; " + ", ".join(f"{v:.0f}" if v >= 10 else f"{v:g}"
                                                                              for v in o["params"]) + ")" if o else "-")
            sp = lambda t, b=best: (f"{t[1] / b ** 2:.2f} + {t[2] / b ** 2:.2f} {'+' if t[3] >= 0 else '-'} "
                                    f"{abs(t[3]) / b ** 2:.2f}" if t is not None and math.isfinite(t[0]) else "-")
            caps = [c for c in ((yb or {}).get("capped"), (tb or {}).get("capped")) if c]
            cap = min(caps, key=lambda c: c["dx"]) if caps else None
            if not tr:
                lines.append(f"| {signal} | {1000 * lag:g} | {ys(row['yard_oracle'])} | {ys(row['to_oracle'])} | "
                             "- | - | - | - | - | - |")
                continue
            lines.append(f"| {signal} | {1000 * lag:g} | {ys(row['yard_oracle'])} | {ys(row['to_oracle'])} | "
                         f"{ys(yb)} | {ys(tb)} | {ys(cap)} | {tr['dx'] / best:.3f} ({tr['x']:.3f}) | "
                         f"{sp(tr['split'])} | {sp(fo['split'] if fo else None)} |")
    ratios = [o["max_ratio"] for res in results.values() for row in res["lags"].values()
              for o in (row.get("to_oracle"), row.get("to_bank")) if o]
    lines += ["", f"The time-optimal yardstick's largest sampled v, a ratio to the limits: {max(ratios):.4f}."]
    lines += ["", "The RMSE-vs-lag curve: the output's dx RMSE (its ratio to the fixed-lag oracle of that lag; the "
              "predictor's own lagged estimate's ratio in brackets):", "",
              "| signal | " + " | ".join(f"{1000 * lag:g} ms" for lag in lags_run) + " |",
              "|---|" + "---:|" * len(lags_run)]
    for signal, res in results.items():
        cells = []
        for lag in lags_run:
            row = res["lags"][lag]
            best = min(row["kf_ca"]["dx"], row["kf_cj"]["dx"])
            tr = row.get("tracker")
            cells.append(f"{fmt(tr['dx'])} ({tr['dx'] / best:.2f}; [{tr['pred_dx'] / best:.2f}])" if tr else "-")
        lines.append(f"| {signal} | " + " | ".join(cells) + " |")
    cov = {lag: [row["tracker"]["cover"] for res in results.values() for lg, row in res["lags"].items()
                 if lg == lag and row.get("tracker")] for lag in lags_run}
    lines += ["", "Calibration, the truth within the output's +-2 sd over the six signals (target about 0.95), lowest "
              "and highest for x, dx, ddx: " + "; ".join(
                  f"{1000 * lag:g} ms: " + ", ".join(f"{min(c[i] for c in cs):.3f}-{max(c[i] for c in cs):.3f}"
                                                     for i in range(3)) for lag, cs in cov.items() if cs) + "."]
    lines += ["", "Worst tracker / best-oracle ratio per lag (target: <= 1.1 causal and at 50 ms): "
              + ", ".join(f"{1000 * lag:g} ms: {fmt(v)}" for lag, v in worst.items()) + ". Signals where even the "
              "feasible oracle (the oracle's q lowered until its own velocity's differences keep the limits) is above "
              "1.1 times the oracle, i.e. where no output that is such a Kalman estimate can meet the target: "
              + "; ".join(f"{1000 * lag:g} ms: " + (", ".join(
                  s for s, r in results.items() if _feasible_ratio(r["lags"][lag]) > 1.1) or "none")
                  for lag in lags_run) + ".",
              "", "Limits used (v, a, jerk): " + "; ".join(
                  f"{s} {fmt(r['limits'][0])}, {fmt(r['limits'][1])}, {fmt(r['limits'][2])}" for s, r in results.items())
              + f". Whole run: {elapsed:.0f} s."]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = _common.parser(__doc__)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--lags", type=float, nargs="*", default=list(LAGS))
    ap.add_argument("--signals", nargs="*", default=list(SIGNALS))
    args = _common.parse(ap, argv)
    seeds = list(range(1, args.seeds + 1))
    t0 = time.perf_counter()
    results = {s: evaluate(s, seeds, args.lags) for s in args.signals}
    text = report(results, seeds, args.lags, time.perf_counter() - t0)
    _common.publish(text, "estimation-protocol", args.no_docs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
