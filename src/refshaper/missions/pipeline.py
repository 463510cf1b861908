"""The mission pipeline, one way: a :class:`~refshaper.missions.inputs.MissionInput` -> the plan ``chi`` within the
vehicle's limits -> a shaper -> the flight (optional) -> the limits check -> one :class:`SmoothResult`.

:func:`smooth_input` is the pipeline; the planning of each kind of input is its first step (a waypoint mission is
time-parametrised within the limits, :func:`refshaper.missions.plan.time_parametrise`; a timed stream is resampled as
a real-time loop sees it, :mod:`refshaper.missions.plan.resample`). :func:`smooth_mission`, :func:`smooth_stream`,
:func:`smooth_log` and :func:`smooth_trajectory` are the same pipeline on one reader's result. It returns data
only: :func:`refshaper.missions.outputs.write_outputs` writes a result, the plots live in
:mod:`refshaper.missions.mission_plots`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._validation import positive_finite
from ..errors import InputError
from ..methods.generator.generator import Method
from ..vehicles.vehicle import Vehicle
from .flight import fly, lead
from .inputs import MissionInput, TimedStream
from .limits_check import check_reference
from .model import Mission
from .plan import time_parametrise
from .plan.heading import heading_check, heading_plan, shape_heading, shape_heading_samples
from .plan.resample import held_at, resample, stream_ref_speed
from .readers import bag_input, log_input, trajectory_input
from .readers.rosbag import BagStream
from .readers.trajectory_csv import Trajectory
from .readers.ulog import LogStreams
from .result import SmoothResult
from .shapers import shape_path, shape_samples, shaper_vehicle

__all__ = ["smooth_input", "check_options", "smooth_mission", "smooth_stream", "smooth_log", "smooth_trajectory",
           "smooth_bag", "DEFAULT_DT"]

#: Sample period of chi and of the written reference, s (100 Hz).
DEFAULT_DT = 0.01


def smooth_input(
    data: MissionInput,
    *,
    vehicle: Vehicle | None = None,
    shaper: str = "tracker",
    speed: float | None = None,
    overload: float | None = None,
    overload_rate: float | None = None,
    ref_speed: float | None = None,
    dt: float = DEFAULT_DT,
    method: Method = "euler",
    closed_loop: bool = False,
) -> SmoothResult:
    """Smooth any input into a flyable reference with its derivatives, within the vehicle's limits.

    Parameters
    ----------
    data : MissionInput
        From :func:`refshaper.missions.readers.read_input` (any file) or a constructor of
        :class:`~refshaper.missions.inputs.MissionInput`.
    vehicle : Vehicle, optional
        Default: :data:`refshaper.vehicles.vehicle.DEFAULT_VEHICLE` (PX4's default multicopter).
    shaper : {"tracker", "paper"}
        The tracking generator (default: every limit kept; a mission's plan feeds its velocity and acceleration
        forward), or the paper's generator (30) with gains from the vehicle's bounds
        (:meth:`refshaper.vehicles.vehicle.Vehicle.bounds`).
    speed : float, optional
        Speed of every leg of a waypoint mission (m/s), overriding the mission's own speeds.
    overload, overload_rate : float, optional
        Override the paper's ``U`` (g) and ``U_bar`` (g/s) (``shaper="paper"`` only).
    ref_speed : float, optional
        The paper generator's ``X2`` for a stream (default: the stream's largest per-axis speed between finite
        samples, capped at the vehicle's ``ref_speed_max``); a mission's is its plan's.
    dt : float
        Sample period of chi and of the output (s).
    method : {"euler", "rk4"}
        Integration scheme of the paper's generator.
    closed_loop : bool
        Also fly the reference of a waypoint mission (:func:`refshaper.missions.flight.fly`).

    Returns
    -------
    SmoothResult

    Raises
    ------
    InputError, BoundsError, FlightModeError
        Bad options (``speed`` or ``closed_loop`` for a stream), limits for which (33) has no solution (the message
        says which limit to raise), a reference the aircraft model (1) cannot fly.
    """
    check_options(data, speed=speed, closed_loop=closed_loop)
    dt = positive_finite("dt", dt)
    veh = shaper_vehicle(vehicle, shaper, overload=overload, overload_rate=overload_rate)
    if data.mission is not None:
        return _mission(data.mission, veh, shaper, speed=speed, dt=dt, method=method, closed_loop=closed_loop,
                        overloads_given=overload is not None and overload_rate is not None)
    assert data.stream is not None  # a MissionInput holds one of the two
    return _stream(data.stream, veh, shaper, ref_speed=ref_speed, dt=dt, method=method)


def check_options(data: MissionInput, *, speed: float | None = None, closed_loop: bool = False) -> None:
    """Refuse the options of :func:`smooth_input` that ``data`` does not take (``speed``, ``closed_loop``: waypoint
    missions only), before any work."""
    if not isinstance(data, MissionInput):
        raise InputError(f"smooth_input needs a MissionInput (refshaper.missions.read_input), got {type(data).__name__}")
    if data.stream is not None:
        if speed is not None:
            raise InputError("--speed applies to waypoint missions, not to a timed stream")
        if closed_loop:
            raise InputError("--closed-loop applies to waypoint missions, not to a timed stream")


def _mission(mission: Mission, veh: Vehicle, shaper: str, *, speed: float | None, dt: float, method: Method,
             closed_loop: bool, overloads_given: bool) -> SmoothResult:
    """A waypoint mission: planned within the limits, shaped until settled, flown, checked."""
    if speed is not None:
        speed = positive_finite("--speed", speed)
    limits = veh.limits()
    path = time_parametrise(mission, default_speed=veh.default_speed, ref_speed_cap=veh.ref_speed_max, speed=speed,
                            limits=limits, acceptance_radius=veh.acceptance_radius, corner_accel=veh.corner_accel)
    polyline = time_parametrise(mission, default_speed=veh.default_speed, ref_speed_cap=veh.ref_speed_max,
                                speed=speed)
    v0 = lead(path) if closed_loop and veh.kind == "fixed_wing" else None
    shaped = shape_path(path, shaper, veh, limits, dt=dt, method=method, v0=v0)
    notes = list(mission.notes) + list(path.notes)
    if path.slowed:
        notes.append(f"legs to waypoints {', '.join(map(str, path.slowed))} slowed to keep every speed component "
                     f"within its cap (ref_speed_max {veh.ref_speed_max:g} m/s and the vertical limits)")
    if shaper == "paper":
        u, ubar, derived = veh.overloads()
        if derived and not overloads_given:
            notes.append(f"paper's bounds derived from the limits: U = accel_max / 3g = {u:.4g} g, "
                         f"U_bar = sqrt(3) jerk_max / g = {ubar:.4g} g/s")
    notes += [f"skipped {s}" for s in mission.skipped]
    wps = []
    for i, w in enumerate(mission.waypoints):
        allow = (w.acceptance if w.acceptance is not None else veh.acceptance_radius) or None
        wps.append((w.item, w.kind, w.position, float(path.arrival[i]), allow,
                    w.orbits[0].radius if w.orbits and w.kind == "loiter" else None))
    extra: dict[str, Any] = {"leg_speeds": path.leg_speed.tolist(), "method": method if shaper == "paper" else None}
    cl = None
    if closed_loop:
        cl, extra["closed_loop"] = fly(veh, shaper, shaped, dt, mission)
    plan = heading_plan(mission, path)
    heading = None if plan is None else shape_heading(plan, shaped.t, veh, dt)
    if heading is not None:
        extra["heading"] = heading_check(heading, veh)
    check = check_reference(source=mission.source, vehicle=veh.name, limits=limits, t=shaped.t, chi=shaped.chi,
                            x1=shaped.position, x2=shaped.velocity, dx2=shaped.acceleration, waypoints=wps,
                            reference_duration=path.duration, target=path.end, shaper=shaper, bounds=shaped.bounds,
                            gains=shaped.gains, ref_speed_max=path.ref_speed_max, polyline_duration=polyline.duration,
                            orbits=path.orbits, notes=tuple(notes), extra=extra)
    return _result(mission.source, veh, shaper, limits, shaped, check, mission=mission, path=path, polyline=polyline,
                   closed_loop=cl, heading=heading)


def _stream(stream: TimedStream, veh: Vehicle, shaper: str, *, ref_speed: float | None, dt: float,
            method: Method) -> SmoothResult:
    """A timed stream: resampled, shaped sample by sample (NaN held), checked; its velocity against a logged one."""
    grid, chi_raw = resample(stream, dt)
    limits = veh.limits()
    x2 = None
    if shaper == "paper":
        x2 = stream_ref_speed(stream, veh.ref_speed_max) if ref_speed is None else positive_finite("ref_speed",
                                                                                                  ref_speed)
    shaped = shape_samples(grid, chi_raw, shaper, veh, limits, dt=dt, method=method, x2=x2)
    extra: dict[str, Any] = {"method": method if shaper == "paper" else None}
    heading = None
    if stream.yaw is not None:
        heading = shape_heading_samples(held_at(stream.t, stream.yaw, grid), veh, dt)
        extra["heading"] = heading_check(heading, veh)
    if stream.truth_velocity is not None:
        vt, vv = stream.truth_velocity
        ok = np.isfinite(vv).all(axis=1)
        if ok.sum() >= 2:
            ref = np.stack([np.interp(grid, vt[ok], vv[ok, j]) for j in range(vv.shape[1])], axis=1)
            inside = (grid >= vt[ok][0]) & (grid <= vt[ok][-1])
            err = (shaped.velocity - ref)[inside]
            if err.size:
                extra["velocity_vs_logged"] = {"rms": float(np.sqrt(np.mean(err**2))),
                                               "max_abs": float(np.abs(err).max())}
    tt = stream.t
    check = check_reference(source=stream.source, vehicle=veh.name, limits=limits, t=shaped.t, chi=shaped.chi,
                            x1=shaped.position, x2=shaped.velocity, dx2=shaped.acceleration, waypoints=None,
                            reference_duration=float(tt[-1] - tt[0]), target=shaped.chi[-1], shaper=shaper,
                            bounds=shaped.bounds, gains=shaped.gains, ref_speed_max=x2,
                            held_samples=int(shaped.held.sum()), notes=stream.notes, extra=extra)
    return _result(stream.source, veh, shaper, limits, shaped, check, info={"t0": float(grid[0]), **stream.info},
                   heading=heading)


def _result(source, veh, shaper, limits, shaped, check, **kw) -> SmoothResult:
    return SmoothResult(source=source, vehicle=veh, shaper=shaper, limits=limits, bounds=shaped.bounds,
                        gains=shaped.gains, t=shaped.t, chi=shaped.chi, position=shaped.position,
                        velocity=shaped.velocity, acceleration=shaped.acceleration, jerk=shaped.jerk, held=shaped.held,
                        limits_check=check, **kw)


# --- the pipeline on one reader's result -----------------------------------------------------------------------
def smooth_mission(mission: Mission, *, vehicle: Vehicle | None = None, shaper: str = "tracker",
                   speed: float | None = None, overload: float | None = None, overload_rate: float | None = None,
                   dt: float = DEFAULT_DT, method: Method = "euler", closed_loop: bool = False) -> SmoothResult:
    """Smooth a waypoint mission (:func:`smooth_input` on :meth:`MissionInput.from_mission`).

    Examples
    --------
    >>> from refshaper.missions import Mission, Waypoint
    >>> m = Mission((Waypoint((0, 0, 0)), Waypoint((0, 10, 0)), Waypoint((20, 10, 0))))
    >>> r = smooth_mission(m)
    >>> r.limits_check.speed_ok and r.limits_check.accel_ok and r.limits_check.jerk_ok
    True
    """
    return smooth_input(MissionInput.from_mission(mission), vehicle=vehicle, shaper=shaper, speed=speed,
                        overload=overload, overload_rate=overload_rate, dt=dt, method=method, closed_loop=closed_loop)


def smooth_stream(t, samples, *, source: str = "<stream>", vehicle: Vehicle | None = None, shaper: str = "tracker",
                  overload: float | None = None, overload_rate: float | None = None, ref_speed: float | None = None,
                  dt: float = DEFAULT_DT, method: Method = "euler",
                  truth_velocity: tuple[np.ndarray, np.ndarray] | None = None,
                  notes: tuple[str, ...] = ()) -> SmoothResult:
    """Smooth a timed position stream (a log, a timed CSV; irregular times, NaN gaps) as a real-time loop would.

    The stream is resampled every ``dt`` with a zero-order hold (what a real-time loop sees: the last sample
    received); a non-finite sample holds the last valid one (``nan_policy="hold"``) and is flagged. Samples before
    the first finite one are dropped. The tracker estimates the stream's velocity and acceleration online (its
    predictor); the paper's generator takes ``X2`` = ``ref_speed`` when given, otherwise the largest per-axis speed of
    the finite-sample differences, capped at the vehicle's ``ref_speed_max``.

    Parameters
    ----------
    t : array_like (n,)
        Strictly increasing sample times, s.
    samples : array_like (n, 3)
        Positions in (L, H, Z); NaN allowed.
    source : str
    vehicle : Vehicle, optional
    shaper : {"tracker", "paper"}
    overload, overload_rate, ref_speed : float, optional
        The paper generator's ``U``, ``U_bar`` and ``X2``.
    dt : float
    method : {"euler", "rk4"}
    truth_velocity : (t, v), optional
        A logged velocity (e.g. ``vehicle_local_position``) to compare the generated velocity with.
    notes : tuple of str

    Returns
    -------
    SmoothResult
    """
    data = MissionInput.from_samples(t, samples, source=source, truth_velocity=truth_velocity, notes=notes)
    return smooth_input(data, vehicle=vehicle, shaper=shaper, overload=overload, overload_rate=overload_rate,
                        ref_speed=ref_speed, dt=dt, method=method)


def smooth_log(logs: LogStreams, *, vehicle=None, shaper: str = "tracker", overload: float | None = None,
               overload_rate: float | None = None, dt: float = DEFAULT_DT,
               topic: str = "trajectory_setpoint") -> SmoothResult:
    """Smooth a logged position stream (from :func:`refshaper.missions.readers.ulog.read_ulog`) as a stream.

    ``topic`` is ``"trajectory_setpoint"`` (default; falls back to ``vehicle_local_position`` when the log
    has no finite setpoint position) or ``"vehicle_local_position"``. The generated velocity is compared
    with the logged ``vehicle_local_position`` velocity where it is valid.
    """
    return smooth_input(log_input(logs, topic), vehicle=vehicle, shaper=shaper, overload=overload,
                        overload_rate=overload_rate, dt=dt)


def smooth_trajectory(traj: Trajectory, *, vehicle=None, shaper: str = "tracker", overload: float | None = None,
                      overload_rate: float | None = None, dt: float = DEFAULT_DT) -> SmoothResult:
    """Smooth a timed trajectory (:func:`refshaper.missions.readers.trajectory_csv.read_trajectory_csv`) as a stream.

    Parameters
    ----------
    traj : Trajectory
    vehicle : Vehicle, optional
    shaper : {"tracker", "paper"}
    overload, overload_rate : float, optional
        The paper generator's ``U`` and ``U_bar`` (``shaper="paper"`` only).
    dt : float
        Sample period of the output, s.

    Returns
    -------
    SmoothResult
        As :func:`smooth_stream`.
    """
    return smooth_input(trajectory_input(traj), vehicle=vehicle, shaper=shaper, overload=overload,
                        overload_rate=overload_rate, dt=dt)


def smooth_bag(stream: BagStream, *, vehicle=None, shaper: str = "tracker", overload: float | None = None,
               overload_rate: float | None = None, dt: float = DEFAULT_DT) -> SmoothResult:
    """Smooth a topic read from a ROS bag (:func:`refshaper.missions.readers.rosbag.read_rosbag`) as a stream.

    As :func:`smooth_trajectory`; an Odometry's velocity is compared with the generated one
    (``velocity_vs_logged``), and ``info["rosbag"]`` keeps what a bag of the reference needs: the first stamp (ns),
    the frame, the input's times and yaw.
    """
    return smooth_input(bag_input(stream), vehicle=vehicle, shaper=shaper, overload=overload,
                        overload_rate=overload_rate, dt=dt)
