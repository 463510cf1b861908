"""``refshaper smooth MISSION --out DIR``: a mission, a timed trajectory or a PX4 log in, a flyable reference out."""

from __future__ import annotations

import argparse

from .._optional import import_optional
from ..errors import InputError, RefshaperError
from ..missions.outputs import write_outputs
from ..missions.pipeline import DEFAULT_DT, check_options, smooth_input
from ..missions.readers import read_input
from ..missions.shapers import SHAPERS
from ..vehicles.vehicle import DEFAULT_VEHICLE, PRESETS, load_vehicle
from . import add_output_options, output_options

__all__ = ["register", "run"]

_HELP = f"""Smooth a mission (QGroundControl .plan, QGC WPL 110 .waypoints/.txt, CSV waypoints), a timed trajectory
(CSV with t and x,y,z or lat,lon,alt), a PX4 ULog (.ulg: the trajectory_setpoint stream) or a topic of a ROS bag
(a ROS 2 bag directory, .mcap, .db3 or ROS 1 .bag; --topic, --frame for /tf) into a reference whose velocity,
acceleration and jerk stay within the vehicle's limits.

The mission is first planned within the limits (legs at their speeds, corners cut inside the acceptance radius at
PX4's corner speed, loiter circles, vertical legs at the climb/descent limits), then shaped: by default with the
tracking generator (--shaper tracker: the plan's velocity and acceleration fed forward, every limit kept for any
input), or with the paper's generator (30) (--shaper paper; its overload bounds are the vehicle's, or derived from its
limits).

Vehicles: a preset ({', '.join(PRESETS)}; default {DEFAULT_VEHICLE.name}) or a .toml file (docs/missions.md).

Writes into DIR (all or nothing): reference.csv (t, chi_*, x_*, dx_*, ddx_*, dddx_*, held; axes L = North,
H = Up, Z = East, SI units), limits.json and limits.md (worst speed / acceleration / jerk against the limits,
closest pass at each waypoint against its acceptance radius, loiters, time to complete against the polyline's),
waypoints.csv, path3d.png, timeseries.png and report.html (interactive, self-contained); with --closed-loop also
closed_loop.csv; with --rosbag-out the reference as a ROS 2 bag (MCAP), reference_bag/ (docs/data.md)."""


def register(sub) -> None:
    """Add the ``smooth`` sub-command to ``sub`` (an ``argparse`` sub-parsers object)."""
    p = sub.add_parser("smooth", help="smooth a mission, trajectory or PX4 log into a flyable reference",
                       description=_HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("mission", metavar="MISSION",
                   help="input: .plan, .waypoints/.txt (QGC WPL 110), .csv (waypoints or t,x,y,z), .ulg, or a ROS bag "
                        "(ROS 2 bag directory, .mcap, .db3, ROS 1 .bag)")
    p.add_argument("--topic", metavar="NAME", help="the bag's topic to smooth (PoseStamped, PoseWithCovarianceStamped, "
                   "Odometry, TransformStamped, TFMessage, PointStamped; default: the bag's one such topic)")
    p.add_argument("--frame", metavar="CHILD", help="with a /tf topic: the child frame whose transforms are read")
    p.add_argument("--rosbag-out", action="store_true",
                   help="also write the reference as a ROS 2 bag (MCAP) in DIR/reference_bag: pose, twist, accel, the "
                        "planned and smoothed paths, the limits check; stamped like the input (needs rosbags: pip "
                        "install \"refshaper[ros]\")")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (must not exist or be empty)")
    p.add_argument("--force", action="store_true", help="replace a non-empty output directory")
    p.add_argument("--shaper", choices=SHAPERS, default="tracker",
                   help="tracker: the tracking generator (default); paper: the paper's generator (30)")
    p.add_argument("--vehicle", metavar="NAME|FILE.toml",
                   help=f"a vehicle preset ({', '.join(PRESETS)}) or a vehicle file (default: {DEFAULT_VEHICLE.name})")
    p.add_argument("--speed", type=float, metavar="V", help="speed of every leg, m/s (default: the mission's own speeds)")
    p.add_argument("--overload", type=float, metavar="U", help="--shaper paper: overload bound U, g (default: the vehicle's)")
    p.add_argument("--overload-rate", type=float, metavar="UBAR",
                   help="--shaper paper: overload-rate bound U_bar, g/s (default: the vehicle's)")
    p.add_argument("--overload-norm", choices=("paper", "strict"), default=None,
                   help="--shaper paper: acceleration budget of the gain synthesis, the paper's 3 g U or 'strict' "
                        "g (U - 1)/sqrt 3 that keeps the overload the reference needs within U")
    p.add_argument("--closed-loop", action="store_true",
                   help="also fly the reference: a multicopter with the point-mass multicopter model, a fixed-wing "
                        "vehicle with the paper's aircraft model (1) and law (37)")
    p.add_argument("--dt", type=float, default=None, metavar="S", help="sample period of the reference, s (default 0.01)")
    p.add_argument("--no-plots", action="store_true", help="do not draw the PNG plots")
    add_output_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``smooth`` for parsed arguments; returns the exit code."""
    outputs = output_options(args, "smooth")
    if args.rosbag_out:  # refused at once, before any work, when rosbags is missing
        import_optional("rosbags.rosbag2", extra="ros", package="rosbags")
    vehicle = load_vehicle(args.vehicle) if args.vehicle else DEFAULT_VEHICLE
    if args.shaper == "tracker" and (args.overload is not None or args.overload_rate is not None
                                     or args.overload_norm is not None):
        raise InputError("--overload, --overload-rate and --overload-norm are the paper generator's: use them with "
                         "--shaper paper (the tracker takes the vehicle's accel_max and jerk_max)")
    if args.overload_norm is not None:
        vehicle = vehicle.replace(overload_norm=args.overload_norm)
    data = read_input(args.mission, rtl_altitude=vehicle.rtl_altitude, topic=args.topic, frame=args.frame)
    check_options(data, speed=args.speed, closed_loop=args.closed_loop)
    try:  # the command only wires the pipeline: read -> smooth -> write
        result = smooth_input(data, vehicle=vehicle, shaper=args.shaper, overload=args.overload,
                              overload_rate=args.overload_rate, dt=DEFAULT_DT if args.dt is None else args.dt,
                              speed=args.speed, closed_loop=args.closed_loop)
    except RefshaperError as exc:  # the limits and the timing come from the vehicle: name its file
        if args.vehicle is None:
            raise
        raise type(exc)(f"{args.vehicle}: with this vehicle's limits: {exc}") from None
    out = write_outputs(result, args.out, force=args.force, plots=not args.no_plots, html=outputs.wants_html(),
                        rosbag=args.rosbag_out, table_format=outputs.format)
    r = result.limits_check
    ttc = "not settled" if r.time_to_complete_s is None else f"{r.time_to_complete_s:.2f} s"
    # per quantity, the axis nearest its own limit (the vertical axis has its own): value / that axis' limit
    worst = "worst axis: " + ", ".join(f"{c['name']} {c['worst']:.3f}/{c['limit']:.3g}" for c in r.checks)
    where = (f"max corner deviation {r.max_corner_deviation_m:.3f} m, time to complete {ttc} (polyline "
             f"{r.polyline_duration_s:.2f} s)" if r.waypoints
             else f"max tracking error {r.max_tracking_error_m:.3f} m, {r.held_samples} held samples")
    verdict = "within the limits" if r.all_within else "LIMITS EXCEEDED"
    h = r.extra.get("heading")
    heading = ("" if h is None else f"; heading: rate {h['rate_share']:.3f}, acceleration {h['accel_share']:.3f}, "
               f"jerk {h['jerk_share']:.3f} of its limits")
    print(f"{args.mission} [{args.shaper}, {vehicle.name}]: {worst} ({verdict}){heading}; {where} -> {out}")
    return 0
