"""
Compare the generator and the baselines on your own CSV log
===========================================================

The log has columns ``t,x,y,z`` (s, m) and, if you have them, the true velocity ``vx,vy,vz`` (m/s), e.g. a motion
capture record; the limits are derived from the record unless you give a vehicle file (``refshaper compare
--vehicle``). With no argument a small noisy log is made here. The same comparison is ``refshaper compare --input
LOG.csv --out DIR`` on the command line, which also writes ``report.html``.

Run: ``python examples/compare_own_log.py [LOG.csv]``
"""

import sys

import numpy as np

from _common import SMALL, out_dir
from refshaper.compare.comparison import compare
from refshaper.compare.comparison_report import write_markdown
from refshaper.compare.scenarios import build


def make_log(path):
    """A circle flown at 2 m/s, sampled at 50 Hz with 2 cm of position noise, as a motion-capture log."""
    rng = np.random.default_rng(0)
    t = np.arange(0.0, 8.0 if SMALL else 40.0, 0.02)
    w = 2.0 / 5.0                                      # 2 m/s on a 5 m radius
    pos = np.column_stack([5 * np.cos(w * t), 5 * np.sin(w * t), 1.5 + 0 * t])
    vel = np.column_stack([-5 * w * np.sin(w * t), 5 * w * np.cos(w * t), 0 * t])
    noisy = pos + rng.normal(0.0, 0.02, pos.shape)
    np.savetxt(path, np.column_stack([t, noisy, vel]), delimiter=",", header="t,x,y,z,vx,vy,vz", comments="",
               fmt="%.6f")
    return path


def main():
    log = sys.argv[1] if len(sys.argv) > 1 else make_log(out_dir() / "my_log.csv")
    scenarios, skipped = build("input", input_path=log)
    # refshaper's generators first; Ruckig ("ruckig", "ruckig_ff") needs the compare extra
    methods = ("tracker", "generator_any", "hgo", "kalman") if SMALL else (
        "tracker", "generator_any", "generator", "sqrt_shaper", "hgo", "levant", "han_td", "kalman", "lowpass_fd")
    results = compare(scenarios, methods=methods, budget=1 if SMALL else 20)
    print(f"{'method':14s} {'rmse x':>9s} {'rmse dx':>9s} {'v viol':>7s}")
    for r in results:
        m = r.metrics
        print(f"{r.method:14s} {m['rmse_x']:9.4f} {m['rmse_dx']:9.4f} {m['v_violations']:7d}")
    path = out_dir() / "comparison.md"
    write_markdown(path, results, scenarios, skipped=skipped)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
