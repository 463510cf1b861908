"""How far apart the bank's members may be: the loss of a mismatched member; writes the block ``bank-spacing`` of
docs/tracker.md.

    python benchmarks/bank_spacing.py [--samples 200000] [--seeds 5] [--no-docs]

The bank (``methods/tracker/bank.py``) runs steady white-jerk Kalman filters at bandwidths ``omega_max / r^i``. A
target whose optimal filter (the oracle: the steady Kalman filter of its own white-jerk intensity) lies between two
members is estimated with a loss. Two figures per ratio ``r``, in the units ``R = 1``, ``dt = 1`` (the gains depend on
``omega dt`` only), for the target midway between two members in log scale (``omega* = omega_i r^(-1/2)``, the worst
place):

* **closed form** (the steady error covariances of the mismatched filters, by the discrete Lyapunov equation of the
  joint error of two filters driven by the same target and noise): the dx RMSE over the oracle's of the nearer
  member alone, and of the best fixed convex mixture of the two neighbours (the mixture's own weights can do no
  better on average than the best fixed ones); the worst over ``omega* dt`` in 1e-3 .. 1;
* **the bank itself** (Monte Carlo): the likelihood mixture with the kernel's forgetting (``FORGET_TIME`` at 100 Hz,
  150 samples) on white-jerk targets at ``omega* dt = 0.071 r^(-f)``, ``f = 0, 1/4, 1/2`` of a step from a member,
  ``--samples`` samples and ``--seeds`` seeds each (the first tenth not scored): its dx RMSE over the oracle filter's
  on the same data.

And the smallest ``r`` whose closed-form mixture loss is 0.5, 1 and 2 % of the oracle's dx RMSE (a twentieth, a tenth
and a fifth of issue 19's 1.1 x budget), with the members a span of 2^9.5 needs at that ratio.
"""

from __future__ import annotations

import datetime
import math
import os
import sys
import time
import warnings

import numpy as np
from numba import njit
from scipy.linalg import solve_discrete_lyapunov
from scipy.optimize import brentq

import _common
from refshaper.methods.tracker.bank import BANK_RATIO, BANK_SIZE, FORGET_TIME, member

F = np.array([[1.0, 1.0, 0.5], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]])
QJ = np.array([[1 / 20, 1 / 8, 1 / 6], [1 / 8, 1 / 3, 1 / 2], [1 / 6, 1 / 2, 1.0]])
H = np.array([[1.0, 0.0, 0.0]])
SPAN = math.log2(BANK_RATIO ** (BANK_SIZE - 1))  # the bank's span, log2 (9.5)
WDT = (1e-3, 1e-2, 0.1, 0.5, 1.0)


def _gain(wdt: float) -> np.ndarray:
    return np.array(member(wdt)[:3]).reshape(3, 1)


def joint(wdt: float, wa: float, wb: float) -> np.ndarray:
    """Steady covariance of the joint error (6 states) of the filters at ``wa``, ``wb`` on a target at ``wdt``."""
    la, lb = _gain(wa), _gain(wb)
    ma, mb = np.eye(3) - la @ H, np.eye(3) - lb @ H
    a = np.zeros((6, 6))
    a[:3, :3], a[3:, 3:] = ma @ F, mb @ F
    g, lv = np.vstack([ma, mb]), np.vstack([la, lb])
    return solve_discrete_lyapunov(a, g @ (wdt ** 6 * QJ) @ g.T + lv @ lv.T)


def closed_form(wdt: float, r: float) -> tuple[float, float]:
    """(nearer member, best fixed mixture of the two): dx RMSE over the oracle's, the target midway."""
    k = math.sqrt(r)
    p, po = joint(wdt, wdt / k, wdt * k), joint(wdt, wdt, wdt)[1, 1]
    a, b, c = p[1, 1], p[4, 4], p[1, 4]
    w = min(max((b - c) / (a + b - 2 * c), 0.0), 1.0)  # the variance's minimiser over the weight
    return math.sqrt(min(a, b) / po), math.sqrt((w * w * a + (1 - w) ** 2 * b + 2 * w * (1 - w) * c) / po)


def worst(r: float) -> tuple[float, float]:
    vals = [closed_form(w, r) for w in WDT]
    return max(v[0] for v in vals), max(v[1] for v in vals)


@njit(cache=False)
def _bank_mc(q, rows, orow, n, nf, seed):
    np.random.seed(seed)
    m = rows.shape[0]
    x, lk, xo, t = np.zeros((m, 3)), np.zeros(m), np.zeros(3), np.zeros(3)
    gam = math.exp(-1.0 / nf)
    c = np.linalg.cholesky(np.array([[1 / 20, 1 / 8, 1 / 6], [1 / 8, 1 / 3, 1 / 2], [1 / 6, 1 / 2, 1.0]]) * q)
    eb = eo = 0.0
    for k in range(n):
        t = np.array([t[0] + t[1] + 0.5 * t[2], t[1] + t[2], t[2]]) + c @ np.random.randn(3)
        y = t[0] + np.random.randn()
        lmax = -math.inf
        for i in range(m):
            x0, x1, x2 = x[i, 0] + x[i, 1] + 0.5 * x[i, 2], x[i, 1] + x[i, 2], x[i, 2]
            nu = y - x0
            x[i, 0], x[i, 1], x[i, 2] = x0 + rows[i, 0] * nu, x1 + rows[i, 1] * nu, x2 + rows[i, 2] * nu
            lk[i] = gam * lk[i] - 0.5 * (nu * nu / rows[i, 3] + math.log(rows[i, 3]))
            lmax = max(lmax, lk[i])
        ws = v = 0.0
        for i in range(m):
            w = math.exp(lk[i] - lmax)
            ws, v = ws + w, v + w * x[i, 1]
        x0, x1, x2 = xo[0] + xo[1] + 0.5 * xo[2], xo[1] + xo[2], xo[2]
        nu = y - x0
        xo[0], xo[1], xo[2] = x0 + orow[0] * nu, x1 + orow[1] * nu, x2 + orow[2] * nu
        if k > n // 10:
            eb += (v / ws - t[1]) ** 2
            eo += (xo[1] - t[1]) ** 2
    return math.sqrt(eb / eo)


def monte_carlo(r: float, nb: int, n: int, seeds: int) -> list[float]:
    top = 0.071 * r ** 3  # member 3 at omega dt = 0.071: three members above, the rest below
    rows = np.array([member(top / r ** i)[:4] for i in range(nb)])
    nf = FORGET_TIME / 0.01
    out = []
    for f in (0.0, 0.25, 0.5):
        w = 0.071 / r ** f
        out.append(float(np.mean([_bank_mc(w ** 6, rows, np.array(member(w)[:4]), n, nf, s) for s in range(seeds)])))
    return out


def report(n: int, seeds: int) -> str:
    t0 = time.perf_counter()
    load0 = os.getloadavg()[0]
    lines = [f"Measured by `python benchmarks/bank_spacing.py --samples {n} --seeds {seeds}` on "
             f"{datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC (load average {load0:.1f}). dx RMSE over the "
             "oracle filter's, the target midway between two members (closed form, worst over omega dt 1e-3 .. 1), "
             "and the bank's own likelihood mixture on white-jerk targets at a member, a quarter and half a step from "
             f"it ({seeds} seeds of {n} samples).", "",
             "| ratio r | members for the span 2^9.5 | nearer member alone | best mixture of the two | the bank: at a member "
             "| a quarter step | half a step |", "|---:|---:|---:|---:|---:|---:|---:|"]
    cands = [(BANK_RATIO, BANK_SIZE)] + [(2 ** (SPAN / (nb - 1)), nb) for nb in (17, 14, 10)]
    for r, nb in cands:
        near, mix = worst(r)
        mc = monte_carlo(r, nb, n, seeds)
        lines.append(f"| {r:.3f} | {nb} | {near:.3f} | {mix:.4f} | {mc[0]:.3f} | {mc[1]:.3f} | {mc[2]:.3f} |")
    lines += ["", "| the best mixture's loss | the largest r | members for the span 2^9.5 |", "|---:|---:|---:|"]
    for share in (0.005, 0.01, 0.02):
        r = min(math.exp(brentq(lambda lr, w=w, s=share: closed_form(w, math.exp(lr))[1] - 1 - s, math.log(1.05),
                                math.log(4.0), xtol=1e-5)) for w in WDT)
        lines.append(f"| {100 * share:g} % | {r:.4f} | {1 + math.ceil(SPAN * math.log(2) / math.log(r))} |")
    lines += ["", f"Whole run: {time.perf_counter() - t0:.0f} s."]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = _common.parser(__doc__)
    ap.add_argument("--samples", type=int, default=200000)
    ap.add_argument("--seeds", type=int, default=5)
    args = _common.parse(ap, argv)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # scipy's Lyapunov solver warns of its conditioning at omega dt = 1e-3
        text = report(args.samples, args.seeds)
    _common.publish(text, "bank-spacing", args.no_docs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
