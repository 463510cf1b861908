"""``refshaper replay LOG.ulg --out DIR``: PX4's own trajectory as the yardstick of refshaper's reference."""

from __future__ import annotations

import argparse

from ..errors import InputError
from ..missions.px4_replay import replay, write_replay
from ..missions.pipeline import DEFAULT_DT
from ..missions.readers.ulog import LogStreams, read_ulog
from ..vehicles.vehicle import DEFAULT_VEHICLE, PRESETS, load_vehicle

__all__ = ["register", "run"]

_HELP = """Replay a PX4 log: refshaper's reference for the targets PX4's navigator gave (position_setpoint_triplet),
planned and smoothed within the limits PX4 flew with (the log's MPC_* parameters), compared with what PX4 commanded
(trajectory_setpoint) and what the vehicle flew (vehicle_local_position): RMS and worst difference, time to
complete, peak acceleration and jerk.

Writes into DIR (all or nothing): replay.md and replay.json (the figures), replay.csv (t, chi_*, x_*, dx_*, ddx_*,
dddx_*: refshaper's plan and reference in L = North, H = Up, Z = East) and replay.png."""


def register(sub) -> None:
    """Add the ``replay`` sub-command to ``sub`` (an ``argparse`` sub-parsers object)."""
    p = sub.add_parser("replay", help="compare refshaper's reference with PX4's trajectory in a PX4 log",
                       description=_HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("log", metavar="LOG.ulg", help="a PX4 ULog with position_setpoint_triplet, trajectory_setpoint and "
                                                  "vehicle_local_position")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (must not exist or be empty)")
    p.add_argument("--force", action="store_true", help="replace a non-empty output directory")
    p.add_argument("--vehicle", metavar="NAME|FILE.toml",
                   help=f"values for the parameters the log lacks: a preset ({', '.join(PRESETS)}) or a vehicle file "
                        f"(default: {DEFAULT_VEHICLE.name})")
    p.add_argument("--dt", type=float, default=None, metavar="S", help="sample period of the reference, s (default 0.01)")
    p.add_argument("--no-plots", action="store_true", help="do not draw replay.png")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``replay`` for parsed arguments; returns the exit code."""
    vehicle = load_vehicle(args.vehicle) if args.vehicle else DEFAULT_VEHICLE
    logs = read_ulog(args.log)
    if not isinstance(logs, LogStreams):  # pragma: no cover - read_ulog returns LogStreams or raises
        raise InputError(f"{args.log}: not a PX4 log")
    result = replay(logs, vehicle=vehicle, dt=DEFAULT_DT if args.dt is None else args.dt)
    out = write_replay(result, args.out, force=args.force, plots=not args.no_plots)
    m = result.metrics
    d, f = m["differences"], m["figures"]
    ttc = lambda s: "-" if s["time_to_complete_s"] is None else f"{s['time_to_complete_s']:.2f} s"  # noqa: E731
    print(f"{args.log}: refshaper vs PX4 set point RMS {d['refshaper_vs_px4']['rms']:.3f} m (worst "
          f"{d['refshaper_vs_px4']['worst']:.3f} m); time to complete refshaper {ttc(f['refshaper'])}, PX4 "
          f"{ttc(f['px4'])}, flown {ttc(f['flown'])} -> {out}")
    return 0
