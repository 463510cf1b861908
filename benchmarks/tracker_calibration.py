"""The calibration of the tracker's published uncertainty on the comparison's noisy scenarios; writes the block
``calibration`` of docs/tracker.md.

    python benchmarks/tracker_calibration.py [--seeds 5] [--lags 0 0.05] [--follow estimate] [--no-docs]

For each noisy scenario of ``refshaper compare`` (:data:`refshaper.compare.scenarios.NOISY_SCENARIOS`: the paper's
polyline and sinusoids with its noise, tight limits, PyNumDiff's sine and triangle, Mojallizadeh's sinusoid), seeds
1 .. N (the noise redrawn as the comparison draws it), the tracker at its default design with the bank predictor
(``track(limits, signal, dt, predictor="bank", lag=L)``, nothing tuned) on the scenario's limits, scored on the
scenario's scored samples (``Scenario.mask``) against its truth at the row's own time (``Series.t``; with a lag the
truth ``L`` earlier). Per derivative (x, dx, ddx; every axis pooled): the fraction of the truth within +-2 of the
published sd (``x_std, dx_std, ddx_std``: the output's, ``docs/tracker.md`` section 4; target about 0.95), the mean
square of the error over the mean square of the sd (1 when calibrated in the mean; above 1: the sd too small), the
same over the samples from ``bank.FORGET_TIME`` after the bank's hand-over on (the first samples, where the members'
likelihoods start equal, hold most of the pooled ddx variance on the fast-limit scenarios: docs/tracker.md s.4), for
comparison the predictor's own sd (``info["predictor_std"]``) beside the same output, which is what ``dx_std``
published before 2026-12-24, and the predictor's posterior itself: the truth within its estimate's +-2 of its own sd
(``info["predictor_estimate"]``), the mean-square ratio of that estimate's error to its variance, and the mean of
``(o - e)(e - z)`` over that of ``(e - z)^2`` (0 when the posterior is right: then the estimate's error is
orthogonal to the output's gap ``o - e``, and the published sd is exact in the mean). Then the timed face
(``measured_at``) on ``follow_circle`` and ``follow_circle_late`` (a leader heard at 4 Hz, on time or 0.2 s late).
"""

from __future__ import annotations

import sys
import time

import numpy as np

import _common
import refshaper as rs
from refshaper.compare.scenarios import NOISY_SCENARIOS, build
from refshaper.methods.tracker.bank import FORGET_TIME

FIELDS = ("x", "dx", "ddx")


def evaluate(name: str, seeds, lag: float, follow: str = "off", predictor: str = "bank") -> dict:
    """Pooled coverage and mean-square ratio per derivative, for the output's sd and the predictor's own."""
    hit = {f: [] for f in FIELDS}
    own = {f: [] for f in FIELDS}
    post = {f: [] for f in FIELDS}
    sums = {f: np.zeros(7) for f in FIELDS}  # err^2, sd^2, (e - z)^2, s^2, (o - e)(e - z); err^2, sd^2 settled
    for seed in seeds:
        (sc,), _ = build(name, seed=seed)
        dt = float(np.median(np.diff(sc.t)))
        r = rs.track(sc.limits, sc.signal, dt, predictor=predictor, lag=lag, follow=follow)
        k = np.rint((r.t - sc.t[0]) / dt).astype(int)  # the truth at each row's own time
        ok = (k >= 0) & sc.mask
        kk = k[ok]
        bw = r.info["predictor_bandwidth"][ok]  # 0 before the bank's hand-over
        th = np.array([r.t[ok][np.argmax(bw[:, j] > 0.0)] for j in range(bw.shape[1])])
        settled = r.t[ok][:, None] >= th[None, :] + FORGET_TIME  # the likelihoods have forgotten the equal start
        for f, truth in zip(FIELDS, (sc.x, sc.dx, sc.ddx)):
            o = getattr(r, f)[ok]
            err = o - truth[kk]
            sd = getattr(r, f + "_std")[ok]
            e, s = r.info["predictor_estimate"][f][ok], r.info["predictor_std"][f][ok]
            ee = e - truth[kk]
            hit[f].append(np.abs(err) <= 2.0 * sd)
            own[f].append(np.abs(err) <= 2.0 * s)
            post[f].append(np.abs(ee) <= 2.0 * s)
            sums[f] += [np.sum(err * err), np.sum(sd * sd), np.sum(ee * ee), np.sum(s * s), np.sum((o - e) * ee),
                        np.sum(err[settled] ** 2), np.sum(sd[settled] ** 2)]
    return {"cover": [float(np.mean(np.concatenate(hit[f]))) for f in FIELDS],
            "ms": [sums[f][0] / sums[f][1] for f in FIELDS],
            "ms_settled": [sums[f][5] / sums[f][6] for f in FIELDS],
            "own": [float(np.mean(np.concatenate(own[f]))) for f in FIELDS],
            "post": [float(np.mean(np.concatenate(post[f]))) for f in FIELDS],
            "post_ms": [sums[f][2] / sums[f][3] for f in FIELDS],
            "corr": [sums[f][4] / sums[f][2] for f in FIELDS]}


def evaluate_timed(name: str) -> dict:
    """The timed face (``Tracker.update_into(..., t=, measured_at=)`` and :attr:`Tracker.std` after each update) on a
    ``follow_circle`` scenario (a leader heard at 4 Hz, on time or 0.2 s late): coverage and mean-square ratio of
    the published sd, and the predictor's own sd beside the output."""
    from refshaper.methods.tracker.timed import stamp_period

    (sc,), _ = build(name)
    est = rs.TrackingGenerator(sc.limits, dt=float(np.median(np.diff(sc.t))), predictor="bank")
    trk = est.timed_stream(sample_period=stamp_period(sc.stamps))
    n, na = sc.signal.shape
    out, sd, own = (np.empty((n, 3, na)) for _ in range(3))
    for k in range(n):
        trk.update_into(sc.signal[k], out[k], t=float(sc.t[k]), measured_at=float(sc.stamps[k]))
        sd[k], own[k] = trk.std, trk.predictor_std
    ok = sc.mask
    err = [out[ok, i] - z[ok] for i, z in enumerate((sc.x, sc.dx, sc.ddx))]
    return {"cover": [float(np.mean(np.abs(e) <= 2.0 * sd[ok, i])) for i, e in enumerate(err)],
            "ms": [float(np.mean(e * e) / np.mean(sd[ok, i] ** 2)) for i, e in enumerate(err)],
            "own": [float(np.mean(np.abs(e) <= 2.0 * own[ok, i])) for i, e in enumerate(err)]}


def report(results: dict, seeds, lags, elapsed: float, timed: dict | None = None) -> str:
    lines = [_common.measured_by(f"benchmarks/tracker_calibration.py --seeds {len(seeds)}") + ": the comparison's noisy "
             f"scenarios, seeds {seeds[0]}..{seeds[-1]}, the tracker's default design with the bank, every axis and "
             "seed pooled over the scored samples.", "",
             "| scenario | lag (ms) | truth within the output's +-2 sd: x, dx, ddx | mean-square error / mean-square sd: "
             f"x, dx, ddx | the same from {FORGET_TIME:g} s after the bank's hand-over | the predictor's own sd beside the output: x, dx, ddx | the predictor's posterior: truth within its "
             "estimate +-2 own sd | its mean-square error / its variance | mean (o - e)(e - z) / mean (e - z)^2 |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for (name, lag), r in results.items():
        c = lambda v: ", ".join(f"{a:.3f}" for a in v)  # noqa: E731
        g = lambda v: ", ".join(f"{a:.2f}" for a in v)  # noqa: E731
        lines.append(f"| {name} | {1000 * lag:g} | {c(r['cover'])} | {g(r['ms'])} | {g(r['ms_settled'])} | {c(r['own'])} | {c(r['post'])} | "
                     f"{g(r['post_ms'])} | {g(r['corr'])} |")
    for lag in lags:
        rows = [r for (n, lg), r in results.items() if lg == lag]
        lines += ["", f"At {1000 * lag:g} ms, lowest and highest over the scenarios: " + "; ".join(
            f"{f} {min(r['cover'][i] for r in rows):.3f}-{max(r['cover'][i] for r in rows):.3f}"
            for i, f in enumerate(FIELDS)) + "."]
    if timed:
        lines += ["", "The timed face (`Tracker.update(..., t=, measured_at=)`, `Tracker.std` after each update: the "
                  "estimate predicted to the output's time, its sd that of the last measurement), a leader on a 20 m "
                  "circle heard at 4 Hz:", "",
                  "| scenario | truth within the output's +-2 sd: x, dx, ddx | mean-square error / mean-square sd | "
                  "the predictor's own sd beside the output |", "|---|---:|---:|---:|"]
        for name, r in timed.items():
            lines.append(f"| {name} | {', '.join(f'{a:.3f}' for a in r['cover'])} | "
                         f"{', '.join(f'{a:.2f}' for a in r['ms'])} | {', '.join(f'{a:.3f}' for a in r['own'])} |")
    lines += ["", f"Whole run: {elapsed:.0f} s."]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = _common.parser(__doc__)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--lags", type=float, nargs="*", default=[0.0, 0.05])
    ap.add_argument("--follow", choices=("off", "estimate"), default="off",
                    help="the law's follow mode (not 'off': printed only, the docs block is the default's)")
    args = _common.parse(ap, argv)
    seeds = list(range(1, args.seeds + 1))
    t0 = time.perf_counter()
    results = {(name, lag): evaluate(name, seeds, lag, args.follow) for name in NOISY_SCENARIOS for lag in args.lags}
    timed = {name: evaluate_timed(name) for name in ("follow_circle", "follow_circle_late")}
    text = report(results, seeds, args.lags, time.perf_counter() - t0, timed)
    _common.publish(text, "calibration", args.no_docs or args.follow != "off")
    return 0


if __name__ == "__main__":
    sys.exit(main())
