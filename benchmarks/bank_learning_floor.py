"""The bank's own estimate on PyNumDiff's protocol against what a learner of the agility can reach; writes the block
``learning-floor`` of docs/tracker.md (section 6).

    python benchmarks/bank_learning_floor.py [--seeds 5] [--no-docs]

The protocol is ``benchmarks/estimation_protocol.py``'s (PyNumDiff's six signals, dt 0.01 s, N(0, 0.1), limits 3x
the truth's, dx RMSE from 0.5 s on, the oracle Kalman filter whose ``q`` is tuned on the truth). Three things per
signal:

* **the bank's own estimate** (``info["predictor_estimate"]`` of the default ``refshaper.track``): its dx RMSE over
  the best oracle's, its hand-over time (the first row with a bank bandwidth), and its mean-square dx error split
  over three windows, before the hand-over, the first second after it, the rest (each over the oracle's whole
  mean square, the oracle's own share beside it);
* **the learner's yardstick**: the exact multiple-model posterior over the bank's own members (white jerk at
  ``q_i = omega_i^6 R dt``, ``omega_i = omega_max / sqrt(2)^i``, the design's ``omega_max``) run as time-varying
  Kalman filters from the oracle's own diffuse start at the first sample, given the true noise variance as the
  oracle is, their log-likelihoods (prediction-error decomposition) from the fourth sample on, without forgetting
  and with the bank's ``FORGET_TIME``. It knows nothing the bank could not know but ``R``; what it loses against the
  oracle is the price of learning ``q`` from the samples;
* the best single member (the grid's own reach: the oracle's ``q`` between two members).
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

import estimation_protocol as ep
import refshaper as rs
from _common import measured_by, parse, parser, publish
from refshaper.methods.tracker import bank


def posterior(y: np.ndarray, omegas: np.ndarray, gamma: float) -> tuple[np.ndarray, np.ndarray]:
    """The members' causal dx estimates (shape (members, n, seeds)) and the posterior mixture's dx (n, seeds), the
    log-likelihoods forgotten by ``gamma`` per sample (1: none)."""
    r = ep.NOISE_STD ** 2
    n = y.shape[0]
    est, inc = [], []
    for w in omegas:
        q = w ** 6 * r * ep.DT
        F, _, _, Pp = ep._filter_gains(3, n, ep.DT, q, r, np.array([r, 1e8, 1e8]))
        xf = ep.kalman(y, 3, q, r)
        xp = np.einsum("ab,kbs->kas", F, np.concatenate([xf[:1], xf[:-1]]))
        s = Pp[:, 0, 0][:, None] + r
        d = -0.5 * ((y - xp[:, 0, :]) ** 2 / s + np.log(s))
        d[:3] = 0.0  # a three-state filter from a diffuse start: its first three samples say nothing of q
        est.append(xf[:, 1, :])
        inc.append(d)
    est, inc = np.array(est), np.array(inc)
    acc = np.zeros(inc[:, 0, :].shape)
    mix = np.empty(y.shape)
    for k in range(n):
        acc = gamma * acc + inc[:, k, :]
        w = np.exp(acc - acc.max(axis=0))
        mix[k] = (w * est[:, k, :]).sum(axis=0) / w.sum(axis=0)
    return est, mix


def evaluate(signal: str, seeds) -> dict:
    y, _, dx, t, lim = ep.cases(signal, seeds)
    mask = t >= ep.T_SCORE
    best = min((ep.oracle(y, dx, o, 0, mask) + (o,) for o in (3, 4)), key=lambda b: b[0])
    ko = ep.kalman(y, best[3], 10.0 ** best[1], ep.NOISE_STD ** 2)[:, 1, :]
    own, handover, parts = [], [], np.zeros((len(seeds), 2, 3))
    for i in range(len(seeds)):
        r = rs.track(lim, y[:, i], ep.DT)
        e = r.info["predictor_estimate"]["dx"][:, 0]
        running = np.flatnonzero(r.info["predictor_bandwidth"][:, 0] > 0.0)
        th = t[running[0]] if running.size else math.inf
        handover.append(th)
        own.append(math.sqrt(np.mean((e[mask] - dx[mask, i]) ** 2)))
        for k, (a, b) in enumerate(((0.0, th), (th, th + 1.0), (th + 1.0, math.inf))):
            m = mask & (t >= a) & (t < b)
            parts[i, 0, k] = np.sum((e[m] - dx[m, i]) ** 2)
            parts[i, 1, k] = np.sum((ko[m, i] - dx[m, i]) ** 2)
    parts /= parts[:, 1].sum(axis=1)[:, None, None]  # over the oracle's whole mean square, per seed
    wmax = rs.TrackingGenerator(lim, dt=ep.DT).design.bank_omega_max
    omegas = wmax / bank.BANK_RATIO ** np.arange(bank.BANK_SIZE)
    est, exact = posterior(y, omegas, 1.0)
    _, forgot = posterior(y, omegas, math.exp(-ep.DT / bank.FORGET_TIME))
    single = [ep._dx_rmse(e, dx, mask) for e in est]
    i = int(np.argmin(single))
    return {"oracle": best[0], "q": best[1], "order": best[3], "own": float(np.mean(own)), "handover": handover,
            "parts": parts.mean(axis=0), "exact": ep._dx_rmse(exact, dx, mask), "forgot": ep._dx_rmse(forgot, dx, mask),
            "single": single[i], "member": i, "omega": float(omegas[i]), "wmax": wmax}


def report(results: dict, seeds, elapsed: float) -> str:
    lines = [measured_by(f"benchmarks/bank_learning_floor.py --seeds {len(seeds)}")
             + f"; PyNumDiff's protocol (seeds {seeds[0]}..{seeds[-1]}), dx "
             f"RMSE from {ep.T_SCORE} s on over the best oracle's; the mean squares over the oracle's whole one (the "
             "oracle's own share in brackets).", "",
             "| signal | the bank's own estimate | its hand-over (s) | MS before the hand-over | the first second after | "
             "the rest | exact posterior over the members | with the bank's forgetting | best single member (rad/s) |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for s, r in results.items():
        p, o = r["parts"], r["oracle"]
        lines.append(f"| {s} | {r['own'] / o:.3f} | {min(r['handover']):.2f}-{max(r['handover']):.2f} | "
                     + " | ".join(f"{p[0, k]:.2f} ({p[1, k]:.2f})" for k in range(3))
                     + f" | {r['exact'] / o:.3f} | {r['forgot'] / o:.3f} | {r['single'] / o:.3f} (member "
                     f"{r['member']}, {r['omega']:.1f}) |")
    lines += ["", f"Whole run: {elapsed:.0f} s."]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = parser(__doc__)
    ap.add_argument("--seeds", type=int, default=5)
    args = parse(ap, argv)
    seeds = list(range(1, args.seeds + 1))
    t0 = time.perf_counter()
    results = {s: evaluate(s, seeds) for s in ep.SIGNALS}
    text = report(results, seeds, time.perf_counter() - t0)
    publish(text, "learning-floor", args.no_docs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
