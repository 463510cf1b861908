"""What a long gap costs a stream: the timings of docs/reliability.md, section 5 (the gap rule).

    python benchmarks/stream_gap_timing.py [--repeats 3] [--out docs/reliability.md]

A stream integrates an interval like any other, up to a budget of 1e7 integration sub-steps
(``refshaper.contract.stream``), and refuses a longer one. Timed here, best of ``--repeats`` (process CPU time and
wall time, fresh streams, compiled beforehand): the RK4 generator (``SigmoidGenerator(PAPER_GAINS_39,
method="rk4")``, 1e-3 s steps) integrating an hour in one update (3.6e6 sub-steps); the Euler generator
(``Generator(PAPER_GAINS_39)``, 1e-4 s) refusing it (3.6e7 sub-steps, over the budget), and integrating 1000 s (1e7
sub-steps, the longest gap it takes), from which the hour it no longer integrates would cost 3.6 times that; the
tracker (``Tracker(Limits(5, 3, 4), dt=0.01)``, steps of A / (12 J) = 62.5 ms) integrating an hour. Writes the
``gap-timings`` block of docs/reliability.md.
"""

from __future__ import annotations

import argparse
import datetime
import os
import sys
import time
from pathlib import Path

import refshaper as rs
from refshaper.errors import InputError
from refshaper.output.markdown import replace_block

ROOT = Path(__file__).resolve().parents[1]
DT = 0.01
HOUR = 3600.0


def _gap(make, gap: float) -> tuple[float, float, str]:
    """CPU and wall seconds of one update ``gap`` s after the previous one, on a fresh stream; what it did."""
    s = make()
    s.update([0.0, 1.0], t=0.0)
    s.update([0.0, 1.0], t=DT)
    c0, w0 = time.process_time(), time.perf_counter()
    try:
        s.update([5.0, 1.0], t=DT + gap)
        what = "integrated"
    except InputError:
        what = "refused"
    return time.process_time() - c0, time.perf_counter() - w0, what


CASES = (
    ("RK4 generator (1e-3 s), an hour", lambda: rs.SigmoidGenerator(rs.PAPER_GAINS_39, method="rk4").stream(), HOUR),
    ("Euler generator (1e-4 s), an hour", lambda: rs.Generator(rs.PAPER_GAINS_39, [0.0, 1.0]), HOUR),
    ("Euler generator (1e-4 s), 1000 s", lambda: rs.Generator(rs.PAPER_GAINS_39, [0.0, 1.0]), 1000.0),
    ("tracker (5, 3, 4), an hour", lambda: rs.Tracker(rs.Limits(5.0, 3.0, 4.0), dt=DT), HOUR),
)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "docs" / "reliability.md"))
    args = ap.parse_args(argv)
    for _, make, _gap_s in CASES:  # compile every stream's kernel before timing
        _gap(make, 1.0)
    load0 = os.getloadavg()
    best = {}
    for _ in range(args.repeats):  # the cases in turn, best of the repeats
        for name, make, gap in CASES:
            cpu, wall, what = _gap(make, gap)
            old = best.get(name)
            best[name] = (min(cpu, old[0]) if old else cpu, min(wall, old[1]) if old else wall, what)
    load1 = os.getloadavg()
    euler_1000 = best["Euler generator (1e-4 s), 1000 s"]
    lines = [f"Written by `python benchmarks/stream_gap_timing.py --repeats {args.repeats}` on "
             f"{datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC (refshaper {rs.__version__}, {os.cpu_count()} "
             f"cores, load average (1 min) {load0[0]:.2f} at the start, {load1[0]:.2f} at the end): one update after "
             f"a gap, best of {args.repeats} (the module docstring).", "",
             "| update | what it does | CPU (s) | wall (s) |", "|---|---|---:|---:|"]
    for name, (cpu, wall, what) in best.items():
        lines.append(f"| {name} | {what} | {cpu:.3f} | {wall:.3f} |")
    lines += ["", f"The hour the Euler generator refuses would take about {3.6 * euler_1000[0]:.1f} s of CPU in one "
              "update (3.6 times its 1000 s)."]
    replace_block(args.out, "gap-timings", "\n".join(lines), append=False)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
