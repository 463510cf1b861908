"""The mission pipeline: mission -> the plan within the vehicle's limits ``chi`` -> a shaper -> report.

Two shapers: ``"tracker"`` (the default, :func:`refshaper.track`: velocity, acceleration and jerk within the
vehicle's :class:`~refshaper.Limits` for any input, the plan's own velocity and acceleration fed forward) and
``"paper"`` (the paper's generator (30) with gains synthesised by (32)-(35) from the vehicle's bounds).

:func:`smooth_mission` returns a :class:`SmoothResult` (data only); :func:`write_outputs` writes it to a
directory all-or-nothing; plots live in :mod:`refshaper.missions.mission_plots`.
"""

from __future__ import annotations

import csv
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import numpy as np

from .._validation import positive_finite, time_vector
from ..output.atomic import output_directory
from ..bounds import Bounds
from ..vehicles.closed_loop import ClosedLoopResult, simulate, simulate_reference
from ..output.dataframes import axis_columns, frame
from ..errors import FlightModeError, InputError
from ..gains import Gains
from ..generator import Generator, Method, generate
from ..limits import Limits, rate
from ..vehicles.multicopter import MulticopterModel, MulticopterResult
from ..vehicles.multicopter import fly as simulate_multicopter
from ..synthesis import synthesize
from ..methods.tracker import track
from ..vehicle import DEFAULT_VEHICLE, Vehicle
from ._io import read_bytes, read_text
from .csv_waypoints import parse_csv_waypoints
from .limits_report import LimitsReport, distance_to_path, limits_report
from .mission_plots import plot_path3d, plot_timeseries
from .model import AXES, Mission
from .qgc_plan import read_plan
from .readers.rosbag import BagStream, is_rosbag, read_rosbag
from .timing import TimedPath, time_parametrise
from .trajectory_csv import Trajectory, is_timed_header, parse_trajectory_csv
from .ulog import LogStreams, read_ulog
from .wpl import read_wpl

__all__ = ["SmoothResult", "smooth_mission", "smooth_stream", "smooth_log", "smooth_trajectory", "smooth_bag",
           "write_outputs",
           "load_input", "REFERENCE_COLUMNS", "DEFAULT_DT", "SHAPERS"]

#: Sample period of chi and of the written reference, s (100 Hz).
DEFAULT_DT = 0.01
#: The shapers ``smooth`` offers: the tracking generator (default) and the paper's generator (30).
SHAPERS = ("tracker", "paper")
#: Time the shaper is run after chi stops, at first; doubled until the reference settles or _MAX_TAIL_S.
_TAIL_S = 20.0
_MAX_TAIL_S = 320.0

_SHORT = ("L", "H", "Z")
#: Columns of ``reference.csv``: time, the reference chi, the smoothed reference x and its first three derivatives
#: (dx, ddx, and the jerk dddx), each in (L, H, Z) = (North, Up, East), SI units, and the held flag.
REFERENCE_COLUMNS = (
    ["t"] + [f"chi_{a}" for a in _SHORT] + [f"x_{a}" for a in _SHORT] + [f"dx_{a}" for a in _SHORT]
    + [f"ddx_{a}" for a in _SHORT] + [f"dddx_{a}" for a in _SHORT] + ["held"]
)


@dataclass(frozen=True)
class SmoothResult:
    """Everything :func:`smooth_mission` / :func:`smooth_stream` computed.

    Attributes
    ----------
    source : str
    vehicle : Vehicle
    shaper : {"tracker", "paper"}
    limits : Limits
        The vehicle's limits the result is measured against.
    bounds : Bounds or None
        The paper's bounds the gains were synthesised for (``shaper="paper"``).
    gains : Gains or None
        The paper generator's gains (``shaper="paper"``).
    t, chi, x1, x2, dx2, jerk : numpy.ndarray
        Time (n,), the reference, the smoothed reference and its first three derivatives (n, 3) in (L, H, Z) (the
        paper's names: ``x1`` = x, ``x2`` = dx, ``dx2`` = ddx).
    held : numpy.ndarray
        (n,) bool: the input sample at this time was not finite and the last valid one was used.
    report : LimitsReport
    mission : Mission or None
        The waypoint mission (None for a stream).
    path : TimedPath or None
        The plan within the limits (``chi``).
    polyline : TimedPath or None
        The same mission flown as the constant-speed polyline (for its duration).
    closed_loop : object or None
        :class:`refshaper.multicopter.MulticopterResult` or :class:`refshaper.closed_loop.ClosedLoopResult`.
    """

    source: str
    vehicle: Vehicle
    shaper: str
    limits: Limits
    bounds: Bounds | None
    gains: Gains | None
    t: np.ndarray
    chi: np.ndarray
    x1: np.ndarray
    x2: np.ndarray
    dx2: np.ndarray
    jerk: np.ndarray
    held: np.ndarray
    report: LimitsReport
    mission: Mission | None = None
    path: TimedPath | None = None
    polyline: TimedPath | None = None
    closed_loop: Any = None
    info: dict[str, Any] = field(default_factory=dict)

    def to_dataframe(self) -> Any:
        """The reference as a :class:`pandas.DataFrame` with the columns of ``reference.csv``
        (:data:`REFERENCE_COLUMNS`, ``docs/data.md``). Needs pandas: ``pip install "refshaper[data]"``."""
        cols: dict[str, Any] = {"t": self.t}
        for name, values in (("chi", self.chi), ("x", self.x1), ("dx", self.x2), ("ddx", self.dx2), ("dddx", self.jerk)):
            cols.update(axis_columns(name, values, _SHORT))
        cols["held"] = self.held
        return frame(cols)


def _vehicle(vehicle: Vehicle | None, shaper: str, *, overload: float | None, overload_rate: float | None) -> Vehicle:
    v = DEFAULT_VEHICLE if vehicle is None else vehicle
    if not isinstance(v, Vehicle):
        raise InputError(f"vehicle must be a refshaper.vehicle.Vehicle, got {type(v).__name__}")
    if shaper not in SHAPERS:
        raise InputError(f"unknown shaper {shaper!r}: choose one of {', '.join(SHAPERS)}")
    if shaper == "tracker" and (overload is not None or overload_rate is not None):
        raise InputError("--overload and --overload-rate are the paper generator's bounds: use them with --shaper paper "
                         "(the tracker takes the vehicle's accel_max and jerk_max)")
    return v.replace(overload_max=overload, overload_rate_max=overload_rate)


def _synthesize(vehicle: Vehicle, x2: float) -> tuple[Bounds, Gains]:
    bounds = vehicle.bounds(x2)
    return bounds, synthesize(bounds, overload_norm=vehicle.overload_norm)


def _shape(shaper: str, vehicle: Vehicle, limits: Limits, chi: np.ndarray, vel: np.ndarray | None,
           acc: np.ndarray | None, dt: float, method: Method, x2: float, v0: np.ndarray | None):
    """Run a shaper over ``chi``: ``(t, x, dx, ddx, jerk, bounds, gains)``."""
    if shaper == "tracker":
        res = track(limits, chi, dt, velocity=vel, acceleration=acc, v0=v0)
        return res.t, res.x, res.dx, res.ddx, res.dddx, None, None
    bounds, gains = _synthesize(vehicle, x2)
    res = generate(gains, chi, dt, x1_0=chi[0], x2_0=np.zeros(chi.shape[1]) if v0 is None else v0, method=method)
    return res.t, res.x1, res.x2, res.dx2, rate(res.dx2, res.t), bounds, gains


def smooth_mission(
    mission: Mission,
    *,
    vehicle: Vehicle | None = None,
    shaper: str = "tracker",
    speed: float | None = None,
    overload: float | None = None,
    overload_rate: float | None = None,
    dt: float = DEFAULT_DT,
    method: Method = "euler",
    closed_loop: bool = False,
) -> SmoothResult:
    """Smooth a waypoint mission into a flyable reference with its derivatives, within the vehicle's limits.

    Parameters
    ----------
    mission : Mission
        From :func:`load_input` or any reader.
    vehicle : Vehicle, optional
        Default: :data:`refshaper.vehicle.DEFAULT_VEHICLE` (PX4's default multicopter).
    shaper : {"tracker", "paper"}
        The tracking generator (default: the plan's velocity and acceleration fed forward, every limit kept), or
        the paper's generator (30) with gains from the vehicle's bounds (:meth:`refshaper.vehicle.Vehicle.bounds`).
    speed : float, optional
        Speed of every leg (m/s), overriding the mission's own speeds.
    overload, overload_rate : float, optional
        Override the paper's ``U`` (g) and ``U_bar`` (g/s) (``shaper="paper"`` only).
    dt : float
        Sample period of chi and of the output (s).
    method : {"euler", "rk4"}
        Integration scheme of the paper's generator.
    closed_loop : bool
        Also fly the reference: a multicopter vehicle with :mod:`refshaper.multicopter`, a fixed-wing one with the
        paper's aircraft model (1) and law (37) (:mod:`refshaper.closed_loop`).

    Returns
    -------
    SmoothResult

    Raises
    ------
    InputError, BoundsError, FlightModeError
        Bad options, limits for which (33) has no solution (the message says which limit to raise), a reference
        the aircraft model (1) cannot fly.

    Examples
    --------
    >>> from refshaper.missions import Mission, Waypoint
    >>> m = Mission((Waypoint((0, 0, 0)), Waypoint((0, 10, 0)), Waypoint((20, 10, 0))))
    >>> r = smooth_mission(m)
    >>> r.report.speed_ok and r.report.accel_ok and r.report.jerk_ok
    True
    """
    if not isinstance(mission, Mission):
        raise InputError(f"smooth_mission needs a Mission, got {type(mission).__name__}")
    dt = positive_finite("dt", dt)
    veh = _vehicle(vehicle, shaper, overload=overload, overload_rate=overload_rate)
    if speed is not None:
        speed = positive_finite("--speed", speed)
    limits = veh.limits()
    path = time_parametrise(mission, default_speed=veh.default_speed, ref_speed_cap=veh.ref_speed_max, speed=speed,
                            limits=limits, acceptance_radius=veh.acceptance_radius, corner_accel=veh.corner_accel)
    polyline = time_parametrise(mission, default_speed=veh.default_speed, ref_speed_cap=veh.ref_speed_max,
                                speed=speed)
    target = path.end
    x2 = path.ref_speed_max
    v0 = _lead(path) if closed_loop and veh.kind == "fixed_wing" else None
    tail = _TAIL_S
    _check_samples((path.duration + tail) / dt, dt)
    while True:
        t = np.arange(0.0, path.duration + tail + 0.5 * dt, dt)
        chi = path.sample(t)
        vel, acc = (path.velocity(t), path.acceleration(t)) if shaper == "tracker" else (None, None)
        tt, x, dx, ddx, jerk, bounds, gains = _shape(shaper, veh, limits, chi, vel, acc, dt, method, x2, v0)
        settled = np.abs(x[-1] - target).max() <= 0.01 and np.abs(dx[-1]).max() <= 0.01
        if settled or tail >= _MAX_TAIL_S:
            break
        tail *= 2
    notes = list(mission.notes) + list(path.notes)
    if path.slowed:
        notes.append(f"legs to waypoints {', '.join(map(str, path.slowed))} slowed to keep every speed component "
                     f"within its cap (ref_speed_max {veh.ref_speed_max:g} m/s and the vertical limits)")
    if shaper == "paper":
        u, ubar, derived = veh.overloads()
        if derived and (overload is None or overload_rate is None):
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
        cl, extra["closed_loop"] = _closed_loop(veh, shaper, tt, x, dx, ddx, chi, dt, gains, mission)
    rep = limits_report(source=mission.source, vehicle=veh.name, limits=limits, t=tt, chi=chi, x1=x, x2=dx, dx2=ddx,
                        waypoints=wps, reference_duration=path.duration, target=target, shaper=shaper, bounds=bounds,
                        gains=gains, ref_speed_max=x2, polyline_duration=polyline.duration, orbits=path.orbits,
                        notes=tuple(notes), extra=extra)
    return SmoothResult(source=mission.source, vehicle=veh, shaper=shaper, limits=limits, bounds=bounds, gains=gains,
                        t=tt, chi=chi, x1=x, x2=dx, dx2=ddx, jerk=jerk, held=np.zeros(len(tt), dtype=bool),
                        report=rep, mission=mission, path=path, polyline=polyline, closed_loop=cl)


def _lead(path: TimedPath) -> np.ndarray:
    """A 0.01 m/s velocity along the first move of ``chi``: the aircraft (1) cannot start at rest (V > 0)."""
    t = np.linspace(0.0, path.duration, 2001)
    x = path.sample(t)
    moved = np.flatnonzero(np.any(np.abs(x - x[0]) > 1e-9, axis=1))
    lead = x[moved[0]] - x[0] if moved.size else np.zeros(3)
    return 0.01 * lead / max(float(np.linalg.norm(lead)), 1e-300)


def _closed_loop(veh: Vehicle, shaper: str, t, x, dx, ddx, chi, dt: float, gains, mission: Mission | None):
    """Fly the reference: the multicopter model, or the paper's aircraft (1) under (37); (result, summary)."""
    res: MulticopterResult | ClosedLoopResult
    if veh.kind == "multicopter":
        model = MulticopterModel.from_vehicle(veh)
        res = simulate_multicopter((x, dx, ddx), dt, model)
        flown, effort, name = res.position, res.effort(), "point-mass multicopter (refshaper.multicopter)"
    else:
        try:
            if shaper == "paper":
                x2_0 = _lead_from(chi)
                res = simulate(chi, dt, gains, x2_0=x2_0, plant="full")
            else:
                res = simulate_reference((x, dx, ddx), dt, plant="full", on_exit="truncate")
                m = len(res.t)
                if m < len(t):  # an aeroplane cannot stop: it may leave its flight mode where the reference stops
                    if np.linalg.norm(dx[min(m, len(t) - 1)]) > 0.05:
                        raise FlightModeError(res.info["exit_message"])
                    res.info["stopped_with_the_reference"] = float(res.t[-1])
        except FlightModeError as exc:
            raise FlightModeError(f"--closed-loop: the aircraft model (1) of the paper cannot fly this reference: {exc}"
                                  " (hover and vertical legs are outside its flight mode: fly it with a multicopter "
                                  "vehicle)") from None
        u_max = veh.overloads()[0]
        flown, name = res.y1, "the paper's aircraft (1) under the law (37) (refshaper.closed_loop)"
        effort = {"max_overload_g": float(np.abs(res.u).max()), "overload_max_g": float(u_max),
                  "min_speed": float(res.flight[:, 0].min()), "max_speed": float(res.flight[:, 0].max()),
                  "max_deviation_m": float(np.linalg.norm(res.y1 - res.x1, axis=1).max()),
                  "rms_deviation_m": float(np.sqrt(np.mean(np.sum((res.y1 - res.x1) ** 2, axis=1))))}
    corner = 0.0
    if mission is not None:
        corner = float(distance_to_path(mission.positions, flown).max())
    summary = {"model": name, "max_deviation_m": effort["max_deviation_m"], "rms_deviation_m": effort["rms_deviation_m"],
               "max_corner_deviation_m": corner, "effort": effort}
    return res, summary


def _lead_from(chi: np.ndarray) -> np.ndarray:
    moved = np.flatnonzero(np.any(chi != chi[0], axis=1))
    lead = chi[moved[0]] - chi[0] if moved.size else np.zeros(chi.shape[1])
    return 0.01 * lead / max(float(np.linalg.norm(lead)), 1e-300)


def smooth_stream(
    t,
    samples,
    *,
    source: str = "<stream>",
    vehicle: Vehicle | None = None,
    shaper: str = "tracker",
    overload: float | None = None,
    overload_rate: float | None = None,
    ref_speed: float | None = None,
    dt: float = DEFAULT_DT,
    method: Method = "euler",
    truth_velocity: tuple[np.ndarray, np.ndarray] | None = None,
    notes: tuple[str, ...] = (),
) -> SmoothResult:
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
    try:
        s = np.array(samples, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{source}: samples must be numeric") from None
    if s.ndim != 2 or s.shape[0] < 2 or s.shape[1] != 3:
        raise InputError(f"{source}: need a (n >= 2, 3) array of positions, got shape {s.shape}")
    tt = time_vector(f"{source}: t", t, s.shape[0])
    finite = cast(np.ndarray, np.isfinite(s).all(axis=1))  # all() over an axis: an array, not a numpy bool
    if finite.sum() < 2:
        raise InputError(f"{source}: fewer than two finite samples: nothing to smooth")
    first = int(np.argmax(finite))
    tt, s, finite = tt[first:], s[first:], finite[first:]
    dt = positive_finite("dt", dt)
    veh = _vehicle(vehicle, shaper, overload=overload, overload_rate=overload_rate)
    if not (tt[-1] - tt[0]) >= dt:
        raise InputError(f"{source}: the stream lasts {tt[-1] - tt[0]:.3g} s, less than one sample period "
                         f"({dt:g} s): nothing to smooth")
    _check_samples((tt[-1] - tt[0]) / dt, dt)
    limits = veh.limits()
    grid = np.arange(tt[0], tt[-1] + 0.5 * dt, dt)
    idx = np.searchsorted(tt, grid, side="right") - 1  # zero-order hold: last sample received
    chi_raw = s[idx]
    held = cast(np.ndarray, ~np.isfinite(chi_raw).all(axis=1))  # all() over an axis: an array
    bounds = gains = None
    if shaper == "tracker":
        res = track(limits, chi_raw, dt, nan_policy="hold")
        x1, xd, xdd, jerk = res.x, res.dx, res.ddx, res.dddx
        assert x1 is not None and xd is not None and xdd is not None and jerk is not None  # the tracker estimates all
        x2 = None
    else:
        if ref_speed is None:
            ft, fs = tt[finite], s[finite]
            v = np.abs(np.diff(fs, axis=0)) / np.diff(ft)[:, None]
            x2 = float(v.max()) if v.size else 0.0
            x2 = min(max(x2, 1e-3), veh.ref_speed_max)
        else:
            x2 = positive_finite("ref_speed", ref_speed)
        bounds, gains = _synthesize(veh, x2)
        gen = Generator(gains, chi_raw[0], x2_0=np.zeros(3), dt=dt, method=method, nan_policy="hold")
        n = len(grid)
        x1, xd, xdd = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
        for k in range(n):
            est = gen.update(chi_raw[k])
            held[k] = gen.last_held
            x1[k], xd[k], xdd[k] = est.x, est.dx, est.ddx
        jerk = rate(xdd, grid)
    chi = chi_raw.copy()
    last = chi_raw[0].copy()
    for k in range(len(grid)):
        last = np.where(np.isfinite(chi_raw[k]), chi_raw[k], last)
        chi[k] = last
    extra: dict[str, Any] = {"method": method if shaper == "paper" else None}
    if truth_velocity is not None:
        vt, vv = truth_velocity
        ok = np.isfinite(vv).all(axis=1)
        if ok.sum() >= 2:
            ref = np.stack([np.interp(grid, vt[ok], vv[ok, j]) for j in range(vv.shape[1])], axis=1)
            inside = (grid >= vt[ok][0]) & (grid <= vt[ok][-1])
            err = (xd - ref)[inside]
            if err.size:
                extra["velocity_vs_logged"] = {"rms": float(np.sqrt(np.mean(err**2))),
                                               "max_abs": float(np.abs(err).max())}
    rep = limits_report(source=source, vehicle=veh.name, limits=limits, t=grid - grid[0], chi=chi, x1=x1, x2=xd,
                        dx2=xdd, waypoints=None, reference_duration=float(tt[-1] - tt[0]), target=chi[-1],
                        shaper=shaper, bounds=bounds, gains=gains, ref_speed_max=x2, held_samples=int(held.sum()),
                        notes=tuple(notes), extra=extra)
    return SmoothResult(source=source, vehicle=veh, shaper=shaper, limits=limits, bounds=bounds, gains=gains,
                        t=grid - grid[0], chi=chi, x1=x1, x2=xd, dx2=xdd, jerk=jerk, held=held, report=rep,
                        info={"t0": float(grid[0])})


def smooth_log(logs: LogStreams, *, vehicle=None, shaper: str = "tracker", overload: float | None = None,
               overload_rate: float | None = None, dt: float = DEFAULT_DT,
               topic: str = "trajectory_setpoint") -> SmoothResult:
    """Smooth a logged position stream (from :func:`refshaper.missions.ulog.read_ulog`) with :func:`smooth_stream`.

    ``topic`` is ``"trajectory_setpoint"`` (default; falls back to ``vehicle_local_position`` when the log
    has no finite setpoint position) or ``"vehicle_local_position"``. The generated velocity is compared
    with the logged ``vehicle_local_position`` velocity where it is valid.
    """
    if not isinstance(logs, LogStreams):
        raise InputError(f"smooth_log needs LogStreams, got {type(logs).__name__}")
    if topic not in ("trajectory_setpoint", "vehicle_local_position"):
        raise InputError(f"unknown topic {topic!r}: use trajectory_setpoint or vehicle_local_position")
    notes = list(logs.notes)
    stream = logs.setpoint if topic == "trajectory_setpoint" else logs.local_position
    usable = lambda s: s is not None and np.isfinite(s.position).all(axis=1).sum() >= 2  # noqa: E731
    if not usable(stream) and topic == "trajectory_setpoint" and usable(logs.local_position):
        notes.append("trajectory_setpoint has no finite positions: vehicle_local_position smoothed instead")
        stream = logs.local_position
    if not usable(stream):
        raise InputError(f"{logs.source}: {topic} has fewer than two finite position samples")
    assert stream is not None  # usable() says so
    nfirst = int(np.argmax(np.isfinite(stream.position).all(axis=1)))
    if nfirst:
        notes.append(f"{stream.topic}: the first {nfirst} samples have no position (velocity control): the "
                     f"reference starts at t = {stream.t[nfirst]:.2f} s")
    truth = None
    if logs.local_position is not None:
        truth = (logs.local_position.t, logs.local_position.velocity)
    r = smooth_stream(stream.t, stream.position, source=f"{logs.source} [{stream.topic}]", vehicle=vehicle,
                      shaper=shaper, overload=overload, overload_rate=overload_rate, dt=dt, truth_velocity=truth,
                      notes=tuple(notes))
    r.info["stamp0_ns"] = int(logs.extra.get("start_timestamp", 0)) * 1000  # the log's clock: us since boot
    return r


def smooth_trajectory(traj: Trajectory, *, vehicle=None, shaper: str = "tracker", overload: float | None = None,
                      overload_rate: float | None = None, dt: float = DEFAULT_DT) -> SmoothResult:
    """Smooth a timed trajectory (:func:`refshaper.missions.trajectory_csv.read_trajectory_csv`) as a stream.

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
    if not isinstance(traj, Trajectory):
        raise InputError(f"smooth_trajectory needs a Trajectory, got {type(traj).__name__}")
    return smooth_stream(traj.t, traj.position, source=traj.source, vehicle=vehicle, shaper=shaper, overload=overload,
                         overload_rate=overload_rate, dt=dt, notes=traj.notes)


def smooth_bag(stream: BagStream, *, vehicle=None, shaper: str = "tracker", overload: float | None = None,
               overload_rate: float | None = None, dt: float = DEFAULT_DT) -> SmoothResult:
    """Smooth a topic read from a ROS bag (:func:`refshaper.missions.readers.rosbag.read_rosbag`) as a stream.

    As :func:`smooth_trajectory`; an Odometry's velocity is compared with the generated one
    (``velocity_vs_logged``), and ``info["rosbag"]`` keeps what a bag of the reference needs: the first stamp (ns),
    the frame, the input's times and yaw.
    """
    if not isinstance(stream, BagStream):
        raise InputError(f"smooth_bag needs a BagStream, got {type(stream).__name__}")
    truth = None if stream.velocity is None else (stream.t, stream.velocity)
    r = smooth_stream(stream.t, stream.position, source=stream.source, vehicle=vehicle, shaper=shaper,
                      overload=overload, overload_rate=overload_rate, dt=dt, truth_velocity=truth, notes=stream.notes)
    r.info["rosbag"] = {"stamp0_ns": stream.stamp0_ns, "frame_id": stream.frame_id, "frame": stream.frame,
                        "t": stream.t, "yaw": stream.yaw, "topic": stream.topic, "type": stream.msgtype,
                        "time_source": stream.time_source}
    return r


#: Most samples a smoothing run builds (about 1.2 GB of float64 arrays for the reference and its outputs).
_MAX_SAMPLES = 10_000_000


def _check_samples(n: float, dt: float) -> None:
    if not n <= _MAX_SAMPLES:
        raise InputError(f"the run needs {n:.3g} samples of {dt:g} s (more than {_MAX_SAMPLES:.0e}): the mission or "
                         "stream is too long for --dt (check its speeds and times, or use a larger --dt)")


# ----------------------------------------------------------------------------------------------------
# input dispatch and output files
# ----------------------------------------------------------------------------------------------------
_ULOG_MAGIC = b"ULog\x01\x12\x35"


def load_input(path: str | os.PathLike, *, default_speed: float | None = None, rtl_altitude: float = 0.0,
               topic: str | None = None, frame: str | None = None):
    """Read an input file, choosing the reader by content, then by extension.

    Returns a :class:`Mission` (``.plan``, ``QGC WPL``, ``.csv`` waypoints), a
    :class:`refshaper.missions.trajectory_csv.Trajectory` (a ``.csv`` with a ``t`` column), a
    :class:`refshaper.missions.ulog.LogStreams` (``.ulg``) or a
    :class:`refshaper.missions.readers.rosbag.BagStream` (a ROS bag: ``topic``, and ``frame`` for ``/tf``).
    ``default_speed`` is the leg speed of formats that store none; ``rtl_altitude`` the return altitude of
    NAV_RETURN_TO_LAUNCH.
    """
    p = Path(path)
    if is_rosbag(p):
        return read_rosbag(p, topic=topic, frame=frame)
    if topic is not None or frame is not None:
        raise InputError(f"{p}: --topic and --frame choose what to read from a ROS bag (a ROS 2 bag directory, .mcap, "
                         ".db3 or .bag file); this input is not one")
    if p.is_dir():
        raise InputError(f"{p}: is a directory, not an input file nor a ROS 2 bag (no metadata.yaml)")
    try:
        with open(p, "rb") as fh:
            head = fh.read(64)
    except OSError as exc:
        raise InputError(f"{p}: cannot read the input file: {exc.strerror or exc}") from None
    if head.startswith(_ULOG_MAGIC) or p.suffix.lower() == ".ulg":
        return read_ulog(p)
    read_bytes(p)  # size and readability check before decoding
    stripped = head.lstrip(b"\xef\xbb\xbf \t\r\n")
    if stripped.startswith(b"{") or p.suffix.lower() == ".plan":
        return read_plan(p, rtl_altitude=rtl_altitude)
    if stripped.startswith(b"QGC WPL") or p.suffix.lower() in (".waypoints", ".mission"):
        return read_wpl(p, default_speed=default_speed, rtl_altitude=rtl_altitude)
    if p.suffix.lower() == ".csv":
        text = read_text(p)
        if is_timed_header(text):
            return parse_trajectory_csv(text, source=str(p))
        return parse_csv_waypoints(text, source=str(p), default_speed=default_speed)
    raise InputError(f"{p}: unknown input format (expected a .plan, QGC WPL 110, .csv waypoints or trajectory, .ulg "
                     "file, or a ROS bag)")


def _write_reference(path: Path, r: SmoothResult) -> None:
    data = np.column_stack([r.t, r.chi, r.x1, r.x2, r.dx2, r.jerk, r.held.astype(float)])
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(REFERENCE_COLUMNS)
        for row in data:
            w.writerow([f"{v:.6f}" if j == 0 else (str(int(v)) if j == data.shape[1] - 1 else f"{v:.9g}")
                        for j, v in enumerate(row)])


def _write_waypoints(path: Path, r: SmoothResult) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["index", "item", "kind", "L", "H", "Z", "speed_in", "hold_s", "chi_arrival_s", "closest_pass_m",
                    "allowance_m"])
        speeds = [math.nan] + list(r.path.leg_speed) if r.path is not None else []
        assert r.mission is not None  # written for a mission only
        for dev, wp, s in zip(r.report.waypoints, r.mission.waypoints, speeds):
            w.writerow([dev.index, dev.item or "", dev.kind, *(f"{v:.4f}" for v in dev.position),
                        "" if math.isnan(s) else f"{s:.4g}", f"{wp.hold:g}", f"{dev.arrival_s:.4f}",
                        f"{dev.deviation_m:.4f}", "" if dev.allowance_m is None else f"{dev.allowance_m:g}"])


def write_outputs(result: SmoothResult, out: str | os.PathLike, *, force: bool = False, plots: bool = True,
                  finish=None) -> Path:
    """Write ``reference.csv``, ``limits.json``, ``limits.md`` (and ``waypoints.csv``, ``closed_loop.csv``,
    ``path3d.png``, ``timeseries.png``) into ``out``, all or nothing; ``finish(folder)``, when given, adds its own
    files to the same all-or-nothing folder last (``refshaper smooth``: ``report.html``, the table format).

    Raises
    ------
    InputError
        ``out`` exists and is not empty and ``force`` is false.
    """
    with output_directory(out, force=force) as tmp:
        _write_reference(tmp / "reference.csv", result)
        (tmp / "limits.json").write_text(result.report.to_json() + "\n")
        (tmp / "limits.md").write_text(result.report.to_markdown())
        if result.mission is not None:
            _write_waypoints(tmp / "waypoints.csv", result)
        if result.closed_loop is not None:
            _write_closed_loop(tmp / "closed_loop.csv", result)
        if plots:
            import matplotlib.pyplot as plt  # to close the figures once written

            for name, draw in (("path3d.png", plot_path3d), ("timeseries.png", plot_timeseries)):
                fig = draw(result)
                fig.savefig(tmp / name, dpi=110)
                plt.close(fig)
        (tmp / "columns.json").write_text(json.dumps({"reference.csv": REFERENCE_COLUMNS, "axes": list(AXES),
                                                      "units": "s, m, m/s, m/s^2, m/s^3"}, indent=2) + "\n")
        if finish is not None:
            finish(tmp)
    return Path(out)


def _write_closed_loop(path: Path, r: SmoothResult) -> None:
    cl = r.closed_loop
    y = np.asarray(cl.y1)
    t = np.asarray(getattr(cl, "t", r.t))
    extra_cols: list[str] = []
    extra: list[np.ndarray] = []
    if hasattr(cl, "tilt_deg"):  # the multicopter
        extra_cols = ["tilt_deg", "thrust_g", "limited"]
        extra = [cl.tilt_deg, cl.thrust_g, cl.limited.astype(float)]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["t", "y_L", "y_H", "y_Z"] + extra_cols)
        for k, (tk, row) in enumerate(zip(t, y[:, :3])):
            w.writerow([f"{tk:.6f}", *(f"{v:.9g}" for v in row), *(f"{e[k]:.6g}" for e in extra)])
