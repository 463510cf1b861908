"""The public missions under PX4's default multicopter, tracker and paper's generator; writes docs/missions.md's tables.

    python benchmarks/missions_bench.py [--data ../shared/data] [--out docs/missions.md]

For each file of ``<data>/missions`` (the shared data folder: ``$REFSHAPER_DATA_DIR``, ``../shared/data`` beside the
repository or ``/work/shared/data``), read by ``refshaper.missions.load_input`` and smoothed by ``smooth_mission``
with the ``px4-multicopter`` preset (the default vehicle), once with the tracking generator (the default shaper,
``closed_loop=True``: the multicopter model flies it) and once with the paper's generator (its bounds derived from
the limits: U = a / 3g, U_bar = sqrt(3) j / g). Figures: the worst velocity, acceleration and jerk of the smoothed
reference against the limits (``refshaper.limits.check_limits``: the axis whose ratio to its limit is worst, its
value and its limit), the largest corner deviation (closest pass to a waypoint; every waypoint's acceptance radius is
2 m), the duration of the constant-speed polyline (the plan's speeds, no limits), the duration of the plan within the
limits (``chi``) and the time to complete (the reference within 5 cm and 5 cm/s of the end, for good). Files a reader refuses are listed with the reason. Then
``refshaper replay`` on ``<data>/ulog/pyulog_sample_px4_events.ulg``.

Everything between ``<!-- missions_bench:begin -->`` and ``<!-- missions_bench:end -->`` of the output is replaced.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import sys
import time
from pathlib import Path

import refshaper as rs
from refshaper.output.markdown import replace_block
from refshaper.errors import RefshaperError
from refshaper.missions import Mission, read_file as load_input, read_ulog, replay, smooth_mission
from refshaper.vehicles.vehicle import DEFAULT_VEHICLE

ROOT = Path(__file__).resolve().parents[1]


def data_dir(given: str | None) -> Path:
    for p in (given, os.environ.get("REFSHAPER_DATA_DIR"), ROOT.parent / "shared" / "data", "/work/shared/data"):
        if p and Path(p).is_dir():
            return Path(p)
    raise SystemExit("no shared data folder found: pass --data")


def _check(rep, name: str) -> str:
    c = next(c for c in rep.checks if c["name"] == name)
    return f"{c['worst']:.3f} / {c['limit']:g}"


def mission_rows(folder: Path) -> tuple[list[str], list[str], list[str], list[str]]:
    tracker, paper, loop, refused = [], [], [], []
    for path in sorted(folder.iterdir()):
        try:
            m = load_input(path)
        except RefshaperError as exc:
            refused.append(f"- `{path.name}`: refused, \"{str(exc).split(': ', 1)[-1]}\"")
            continue
        if not isinstance(m, Mission):
            continue
        for shaper, rows in (("tracker", tracker), ("paper", paper)):
            r = smooth_mission(m, shaper=shaper, closed_loop=shaper == "tracker")
            rep = r.limits_check
            ttc = "not settled" if rep.time_to_complete_s is None else f"{rep.time_to_complete_s:.2f}"
            within = "yes" if rep.all_within else "**no**"
            corners = f"{rep.max_corner_deviation_m:.3f}" + ("" if all(w.within for w in rep.waypoints) else " (**out**)")
            rows.append(f"| {path.name} | {len(m)} | {_check(rep, 'velocity')} | {_check(rep, 'acceleration')} | "
                        f"{_check(rep, 'jerk')} | {within} | {corners} | {rep.polyline_duration_s:.2f} | "
                        f"{rep.reference_duration_s:.2f} | {ttc} |")
            if shaper == "tracker":
                e = r.closed_loop.effort()
                cl = rep.extra["closed_loop"]
                loop.append(f"| {path.name} | {e['max_deviation_m']:.3f} | {e['rms_deviation_m']:.3f} | "
                            f"{cl['max_corner_deviation_m']:.3f} | {e['max_tilt_deg']:.1f} / {e['tilt_max_deg']:g} | "
                            f"{e['min_thrust_g']:.2f} - {e['max_thrust_g']:.2f} / {e['thrust_min_g']:g} - "
                            f"{e['thrust_max_g']:g} | {100 * e['limited_share']:.1f} |")
    return tracker, paper, loop, refused


def replay_rows(log: Path) -> list[str]:
    if not log.exists():
        return [f"({log.name} not found: no replay)"]
    r = replay(read_ulog(log))
    text = r.to_markdown().splitlines()
    return text[2:]  # without the title


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=None, help="the shared data folder (missions/, ulog/)")
    ap.add_argument("--out", default=str(ROOT / "docs" / "missions.md"))
    args = ap.parse_args(argv)
    started = time.perf_counter()
    folder = data_dir(args.data)
    tracker, paper, loop, refused = mission_rows(folder / "missions")
    v = DEFAULT_VEHICLE
    head = ("| file | places | worst velocity (m/s) / limit | worst acceleration (m/s^2) / limit | worst jerk (m/s^3) / "
            "limit | all within | max corner deviation (m) | polyline (s) | plan (s) | time to complete (s) |\n"
            "|---|---:|---:|---:|---:|---|---:|---:|---:|---:|")
    lines = [f"Written by `python benchmarks/missions_bench.py` on "
             f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC (Python {platform.python_version()}, "
             f"refshaper {rs.__version__}), vehicle `{v.name}` (v_max {v.v_max:g}, climb {v.v_up_max:g}, descent "
             f"{v.v_down_max:g} m/s; accel_max {v.accel_max:g}, vertical {v.accel_vertical_max:g} m/s^2; jerk_max "
             f"{v.jerk_max:g} m/s^3; acceptance radius {v.acceptance_radius:g} m), dt 0.01 s.", "",
             "**The tracking generator** (`--shaper tracker`, the default):", "", head, *tracker, "",
             "**The paper's generator** (`--shaper paper`, bounds derived from the same limits), for contrast:", "",
             head, *paper, "", *refused, "",
             "**In closed loop** (`--closed-loop`, the tracker's reference flown by the point-mass multicopter of "
             "`refshaper.vehicles.multicopter`, PX4's gains, a 0.15 s thrust response):", "",
             "| file | max deviation from the reference (m) | RMS (m) | flown max corner deviation (m) | max tilt "
             "(deg) / limit | thrust (g) / limits | samples at a limit (%) |", "|---|---:|---:|---:|---:|---:|---:|",
             *loop, "",
             "**PX4's own trajectory as the yardstick** (`refshaper replay ulog/pyulog_sample_px4_events.ulg`):", "",
             *replay_rows(folder / "ulog" / "pyulog_sample_px4_events.ulg"), "",
             f"Whole run: {time.perf_counter() - started:.0f} s."]
    replace_block(args.out, "missions_bench", "\n".join(lines), append=False)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
