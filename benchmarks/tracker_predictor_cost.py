"""The cost of the tracker's predictors per sample; writes the block ``predictor-cost`` of docs/tracker.md.

    python benchmarks/tracker_predictor_cost.py [--repeat 7] [--samples 20000] [--no-docs]

The kernel alone (``_tracker_kernel.run_with_jerk``, the batch loop of ``track``) over a noisy 3-axis record at
100 Hz under the limits (8, 3, 4), for the fading predictor (0.2's), the bank (the default) without and with its law
bandwidth from the estimate's noise (``docs/tracker.md`` section 4), and the bank with the declared lag of 50 and
200 ms; the bank's own step alone (``_bank_kernel.bank_correct``: the members' predict, correct and likelihood, and
the mixture, every axis, on the state the default kernel left after the record, its noise estimate held), and the
same while the hand-over's priming runs (from the state 10 s into the record, over its next samples, at most 20 s:
the primed posterior's second set of weights, docs/tracker.md s.4, "The uncertainty published"); the
adapted predictor (``predictor="adaptive"``, one filter in the bank's place, order 3 with and without the band rule,
and order 4); and ``Tracker.update_into`` (3 axes) for the fading predictor, the bank and the adapted predictor. Each configuration is timed in
turn, ``--repeat`` rounds, the best of each kept (the configurations alternate, so a change of the machine's load
falls on all of them), timed by the wall clock and by the thread's CPU time; the load average is written beside
the figures.
"""

from __future__ import annotations

import dataclasses
import datetime
import os
import platform
import sys
import time

import math

import numpy as np
from numba import njit

import _common
import refshaper as rs
from refshaper.methods.tracker import _tracker_kernel as kernel
from refshaper.methods.tracker._bank_kernel import bank_correct
from refshaper.methods.tracker._tracker_layout import PG, RNOISE

LIMITS = rs.Limits(8.0, 3.0, 4.0)
DT = 0.01


def _generator(predictor: str, lag: float = 0.0, band: bool = True, order: int | None = None) -> rs.TrackingGenerator:
    g = rs.TrackingGenerator(LIMITS, dt=DT, predictor=predictor, lag=lag, **({} if order is None else {"order": order}))
    if not band:
        g.design = dataclasses.replace(g.design, band=False)
    return g


CONFIGS = {"fading (0.2's)": ("fading", 0.0, True), "bank, without the bandwidth rule": ("bank", 0.0, False),
           "bank (default)": ("bank", 0.0, True), "bank, lag 50 ms": ("bank", 0.05, True),
           "bank, lag 200 ms": ("bank", 0.2, True), "adaptive (one filter), order 3": ("adaptive", 0.0, True),
           "adaptive, order 3, without the bandwidth rule": ("adaptive", 0.0, False),
           "adaptive, order 4": ("adaptive", 0.0, True, 4)}
STREAMS = {"fading (0.2's)": ("fading", None), "bank (default)": ("bank", None),
           "adaptive (one filter), order 3": ("adaptive", None), "adaptive, order 4": ("adaptive", 4)}
MEMBERS = "bank: its members and mixture alone (bank_correct)"
PRIMED = "bank_correct while the hand-over's priming runs (the state 10 s in, its next 20 s)"


@njit(cache=True)
def _members(st, x, dt: float, p, R) -> None:
    """``bank_correct`` on every axis of every sample (accepted, the noise member asleep), ``R`` per axis."""
    for k in range(x.shape[0]):
        for j in range(x.shape[1]):
            bank_correct(st, j, x[k, j], dt, p, R[j], False, math.nan, math.nan)


def measure(repeat: int, n: int):
    t = np.arange(n) * DT
    x = np.c_[np.sin(t), np.cos(0.5 * t), 0.1 * t] + 0.02 * np.random.default_rng(0).normal(size=(n, 3))
    iv = np.full(n, DT)
    iv[0] = 0.0
    out, jerk = np.empty((3, n, 3)), np.empty((n, 3))
    gens = {k: _generator(*v) for k, v in CONFIGS.items()}
    m = min(n, 5000)
    buf = np.empty((3, 3))
    for name, order in STREAMS.values():  # compile the stream's kernel
        s = rs.Tracker(LIMITS, dt=DT, predictor=name, **({} if order is None else {"order": order}))
        for k in range(10):
            s.update_into(x[k], buf)
    g = gens["bank (default)"]
    settled, pm = g.initial_state(x[0]), g.params()
    kernel.run_with_jerk(settled, iv, x, pm, out, jerk)  # the bank running, its noise estimate settled
    r = settled[RNOISE].copy()
    _members(settled.copy(), x[:10], DT, pm, r)
    mp = min(n // 2, 1000)  # 10 s in: the hand-over's priming runs (docs/tracker.md s.4), for about 40 s more
    primed = g.initial_state(x[0])
    kernel.run_with_jerk(primed, iv[:mp], x[:mp], pm, out[:, :mp], jerk[:mp])
    rp, xp = primed[RNOISE].copy(), x[mp:mp + 2000]  # the record's next samples (at most 20 s)
    batch = {k: [np.inf, np.inf] for k in [*CONFIGS, MEMBERS, PRIMED]}  # [wall, CPU]
    stream = {k: [np.inf, np.inf] for k in STREAMS}
    rows = [x[k].copy() for k in range(m)]
    for _ in range(repeat):
        for name, g in gens.items():
            st, p = g.initial_state(x[0]), g.params()
            t0, c0 = time.perf_counter(), time.thread_time()
            kernel.run_with_jerk(st, iv, x, p, out, jerk)
            c1, t1 = time.thread_time(), time.perf_counter()
            batch[name] = [min(batch[name][0], (t1 - t0) / n), min(batch[name][1], (c1 - c0) / n)]
        st = settled.copy()
        t0, c0 = time.perf_counter(), time.thread_time()
        _members(st, x, DT, pm, r)
        c1, t1 = time.thread_time(), time.perf_counter()
        batch[MEMBERS] = [min(batch[MEMBERS][0], (t1 - t0) / n), min(batch[MEMBERS][1], (c1 - c0) / n)]
        st = primed.copy()
        t0, c0 = time.perf_counter(), time.thread_time()
        _members(st, xp, DT, pm, rp)
        c1, t1 = time.thread_time(), time.perf_counter()
        batch[PRIMED] = [min(batch[PRIMED][0], (t1 - t0) / len(xp)), min(batch[PRIMED][1], (c1 - c0) / len(xp))]
        assert st[PG].min() > 0.0, "the priming ended within the primed row's samples"
        for name, (pred, order) in STREAMS.items():
            s = rs.Tracker(LIMITS, dt=DT, predictor=pred, **({} if order is None else {"order": order}))
            update = s.update_into
            t0, c0 = time.perf_counter(), time.thread_time()
            for r in rows:
                update(r, buf)
            c1, t1 = time.thread_time(), time.perf_counter()
            stream[name] = [min(stream[name][0], (t1 - t0) / m), min(stream[name][1], (c1 - c0) / m)]
    return batch, stream


def report(batch, stream, repeat: int, n: int, load0: float, load1: float) -> str:
    now = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    f, fs = batch["fading (0.2's)"], stream["fading (0.2's)"]
    lines = [f"Measured by `python benchmarks/tracker_predictor_cost.py --repeat {repeat} --samples {n}` on {now} "
             f"(Python {platform.python_version()}, refshaper {rs.__version__}, {os.cpu_count()} cores, load average "
             f"{load0:.1f} at the start, {load1:.1f} at the end): best of {repeat} alternated rounds, wall-clock time "
             "and the thread's CPU time (what the machine's other load changes less).", "",
             "| configuration | kernel, ns per 3-axis sample (wall) | (CPU) | over the fading predictor's (CPU) |",
             "|---|---:|---:|---:|"]
    lines += [f"| {k} | {1e9 * v[0]:.0f} | {1e9 * v[1]:.0f} | {v[1] / f[1]:.2f} |" for k, v in batch.items()]
    lines += ["", "| configuration | `Tracker.update_into`, us per 3-axis update (wall) | (CPU) | over the fading "
              "predictor's (CPU) |", "|---|---:|---:|---:|"]
    lines += [f"| {k} | {1e6 * v[0]:.2f} | {1e6 * v[1]:.2f} | {v[1] / fs[1]:.2f} |" for k, v in stream.items()]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = _common.parser(__doc__)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--samples", type=int, default=20000)
    args = _common.parse(ap, argv)
    load0 = os.getloadavg()[0]
    batch, stream = measure(args.repeat, args.samples)
    text = report(batch, stream, args.repeat, args.samples, load0, os.getloadavg()[0])
    _common.publish(text, "predictor-cost", args.no_docs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
