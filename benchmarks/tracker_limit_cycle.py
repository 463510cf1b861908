"""The limit-cycle study of docs/tracker.md, section 3: demanding sinusoids from rest, caught or circled.

    python benchmarks/tracker_limit_cycle.py [--out docs/tracker.md] [--predictors 4 3 bank]

Four vehicles (v_max, accel_max, jerk_max) = (12.7, 115, 1100), (5, 3, 4), (8, 3, 4), (2, 10, 50); for each, three
frequencies at which a different limit binds first (the velocity: ``0.5 min(A / V, sqrt(J / V))``; the acceleration:
``sqrt(J / V)`` when ``A / V < J / A``, else ``A / V``; the jerk: ``J / A``, the fastest) and five fractions 0.3, 0.5,
0.67, 0.8, 0.9 of the binding limit (the amplitude ``f min(V / w, A / w^2, J / w^3)``): 60 sinusoids, and 24 more at
0.95 and 1 (the whole limit), counted apart;
``amp sin(w t + 0.3)``, 40 periods of the jerk time ``A / J`` (at least 40 / w s), 100 Hz, started from rest, the
default design of each predictor (the fading one of order 4 or 3, and the bank, of order 3). Measured: the tail
error (largest ``|x - r|`` over the last quarter) over the amplitude; a case "circles" when it exceeds 0.5 (a limit cycle: 1-2.4 amplitudes before the authority rule). Writes
the ``limit-cycle`` block of docs/tracker.md.
"""

from __future__ import annotations

import argparse
import datetime
import platform
import sys
from pathlib import Path

import numpy as np

import refshaper as rs
from refshaper.output.markdown import replace_block

ROOT = Path(__file__).resolve().parents[1]
VEHICLES = ((12.7, 115.0, 1100.0), (5.0, 3.0, 4.0), (8.0, 3.0, 4.0), (2.0, 10.0, 50.0))
FRACTIONS = (0.3, 0.5, 0.67, 0.8, 0.9)  # the study's 60 cases
BEYOND = (0.95, 1.0)  # and up to the whole limit (issue 25)
DT = 0.01


def frequencies(V: float, A: float, J: float) -> dict[str, float]:
    """The frequency at which each limit binds first (module docstring)."""
    return {"velocity": 0.5 * min(A / V, (J / V) ** 0.5),
            "acceleration": (J / V) ** 0.5 if A / V < J / A else A / V,
            "jerk": J / A}


def predictor(name: str) -> dict:
    """The tracker's keywords of a predictor named on the command line: ``4``, ``3`` (fading) or ``bank``."""
    return {"predictor": "bank"} if name == "bank" else {"order": int(name)}


def case(V: float, A: float, J: float, w: float, f: float, order: str) -> float:
    amp = f * min(V / w, A / w ** 2, J / w ** 3)
    t = np.arange(0.0, max(40.0 / w, 40.0 * A / J), DT)
    x = amp * np.sin(w * t + 0.3)
    res = rs.track(rs.Limits(V, A, J), x, DT, **predictor(order))
    tail = t > 0.75 * t[-1]
    return float(np.abs(res.x[tail, 0] - x[tail]).max() / amp)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "tracker.md"))
    ap.add_argument("--predictors", nargs="+", default=["4", "3", "bank"], choices=["4", "3", "bank"])
    args = ap.parse_args(argv)
    lines = [f"Written by `python benchmarks/tracker_limit_cycle.py` on "
             f"{datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC (Python {platform.python_version()}, "
             f"refshaper {rs.__version__}): tail error over the amplitude, 60 sinusoids from rest per predictor "
             "and 24 at 95-100 % (the module docstring); a case circles when it ends more than half an amplitude off.", ""]
    for order in args.predictors:
        errs = {}
        for V, A, J in VEHICLES:
            for q, w in frequencies(V, A, J).items():
                for f in FRACTIONS + BEYOND:
                    errs[(V, A, J, q, f)] = case(V, A, J, w, f, order)
        study = [e for k, e in errs.items() if k[-1] in FRACTIONS]
        beyond = [e for k, e in errs.items() if k[-1] in BEYOND]
        title = "The bank" if order == "bank" else f"Order {order}"
        lines += [f"**{title}**: at 30-90 % of the binding limit {sum(e > 0.5 for e in study)} of {len(study)} "
                  f"cases circle, worst tail error {max(study):.3f}, median {float(np.median(study)):.4f}; at 95-100 % "
                  f"{sum(e > 0.5 for e in beyond)} of {len(beyond)}, worst {max(beyond):.3f}.", "",
                  "| vehicle (V, A, J) | binding limit | " + " | ".join(f"{f:g}" for f in FRACTIONS + BEYOND) + " |",
                  "|---|---|" + "---:|" * len(FRACTIONS + BEYOND)]
        for V, A, J in VEHICLES:
            for q in ("velocity", "acceleration", "jerk"):
                cells = [f"{errs[(V, A, J, q, f)]:.4f}" for f in FRACTIONS + BEYOND]
                lines.append(f"| ({V:g}, {A:g}, {J:g}) | {q} | " + " | ".join(cells) + " |")
        lines.append("")
    replace_block(args.out, "limit-cycle", "\n".join(lines).rstrip(), append=False)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
