"""Scenarios from files: the TUM RGB-D motion-capture record, the missions of the data folder flown at their plan's
speeds, and a user's record (``--input``, a CSV of ``t,x,y,z`` and optional ``vx,vy,vz``), each refused in one line
when it is not what the comparison takes. Tuned on the first half, scored on the second.
"""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..._kernels import smoothing_spline
from ..._validation import cells
from ...errors import BoundsError, InputError, RefshaperError
from ...limits import Limits
from ...missions.readers.rosbag import read_rosbag
from ...missions.plan import time_parametrise
from ...missions.readers import read_input
from ...vehicles.vehicle import DEFAULT_VEHICLE
from .scenario import SAMPLE_PERIOD, Scenario, _constant_velocity_stretch, _split_record, data_dir
from .truth import _reference_error, derive_bounds, reference_derivatives

__all__ = ["tum", "missions", "from_csv", "from_bag", "BagInput", "input_limits", "VehicleFitError", "MAX_RECORD_BYTES", "MAX_RECORD_SAMPLES",
           "MAX_RECORD_MAGNITUDE", "MIN_RECORD_INTERVAL", "MIN_RECORD_SPEED"]

_TUM_FILE = Path("trajectories") / "tum_freiburg1_xyz_groundtruth.txt"
_MISSION_DIR = Path("missions")


def tum(*, data: Path | None = None, seed: int = 0) -> Scenario:
    """The TUM RGB-D freiburg1_xyz ground truth: raw positions in, spline reference as the truth."""
    path = data_dir(data) / _TUM_FILE
    if not path.is_file():
        raise FileNotFoundError(str(path))
    raw = np.loadtxt(path, comments="#")
    t = raw[:, 0] - raw[0, 0]
    keep = np.concatenate(([True], np.diff(t) > 0))
    t, pos = t[keep], raw[keep, 1:4]
    x, dx, ddx, res_std = reference_derivatives(t, pos)
    ex, edx, eddx = _reference_error(t, res_std, float(np.sqrt(np.mean(dx**2))), seed)
    bounds, bnote = derive_bounds(dx, ddx)
    notes = (
        f"{path.name}: {t.size} samples, {t[-1]:.1f} s, median period {np.median(np.diff(t)) * 1e3:.1f} ms",
        f"truth: cubic smoothing spline per axis (GCV); residual std {res_std * 1e3:.2f} mm",
        f"truth error on a synthetic twin (same times, same residual noise): x {ex * 1e3:.3f} mm, "
        f"dx {edx * 1e3:.2f} mm/s, ddx {eddx * 1e3:.1f} mm/s^2 RMSE",
        bnote,
    )
    return _split_record("tum", "TUM RGB-D freiburg1_xyz, hand-held motion capture", t, pos, x, dx, ddx, bounds, notes)


def missions(*, data: Path | None = None, dt: float = SAMPLE_PERIOD) -> tuple[list[Scenario], list[str]]:
    """One scenario per mission file that its reader accepts; returns (scenarios, notes on skipped files).

    The truth is the plan flown leg by leg at constant speed (the polyline, at the plan's speeds, default 5 m/s), the
    input the same polyline sampled; the binding limits are those of the default vehicle, PX4's multicopter
    (:data:`refshaper.vehicles.vehicle.DEFAULT_VEHICLE`: v 12 m/s horizontal, 3 up, 1.5 down, a 3 m/s^2, jerk 4 m/s^3,
    vertical axis H of the missions' frame (North, Up, East)). Its corners need an infinite acceleration, so these
    limits bind at every corner (``tight``): every method must round them. (Before 0.2 the comparison used the
    loose limits of 0.1's default vehicle, ``PRESETS["refshaper-0.1"]``.)
    """
    veh = DEFAULT_VEHICLE
    folder = data_dir(data) / _MISSION_DIR
    if not folder.is_dir():
        raise FileNotFoundError(str(folder))
    out, skipped = [], []
    for path in sorted(folder.iterdir()):
        if not path.is_file():
            continue
        try:
            mission = read_input(path).mission
            if mission is None:
                skipped.append(f"{path.name}: skipped, not a waypoint mission")
                continue
            tp = time_parametrise(mission, default_speed=veh.default_speed, ref_speed_cap=veh.ref_speed_max)
        except RefshaperError as exc:
            skipped.append(f"{path.name}: skipped, its reader refuses it ({exc})")
            continue
        t = np.arange(0.0, tp.duration + 10.0, dt)
        x, dx = tp.sample(t), tp.velocity(t)
        bounds = veh.bounds(tp.ref_speed_max)
        corners = tuple(float(c) for c in np.unique(tp.knot_t[1:-1]) if c < t[-1])
        notes = (f"{path.name}: {len(mission)} waypoints, {tp.duration:.1f} s at the plan's speeds "
                 f"(default {veh.default_speed:g} m/s), X2 = {tp.ref_speed_max:.3g} m/s; vehicle {veh.name!r} limits",
                 "clean polyline input; true acceleration 0 between corners",
                 "tight limits: the corners need an infinite acceleration, every method must round them",
                 "closed loop: the point-mass multicopter of refshaper.vehicles.multicopter (PX4's gains and limits)")
        name = "mission_" + path.stem.replace("-", "_")
        out.append(_split_record(name, f"mission {path.name}", t, x.copy(), x, dx, np.zeros_like(x), bounds, notes,
                                 corners=corners, stretch=_constant_velocity_stretch(t, dx), kind="clean",
                                 limits=veh.limits(), tight=True))
    return out, skipped


#: Largest ``--input`` record file (bytes) and number of samples: the comparison tunes every method on the record
#: (``--budget`` runs per method) and runs each through its streaming face, so a longer record takes hours.
MAX_RECORD_BYTES = 64 * 1024 * 1024
MAX_RECORD_SAMPLES = 200_000

#: Largest magnitude of a value of an ``--input`` record (s, m, m/s). Beyond it the record is not in SI units,
#: and the spline truth (its squared second differences) would overflow.
MAX_RECORD_MAGNITUDE = 1e10

#: Shortest interval between two samples of a record, s (the streaming faces refuse shorter ones).
MIN_RECORD_INTERVAL = 1e-9

#: Slowest record the comparison takes: its largest speed component must reach this, m/s.
MIN_RECORD_SPEED = 1e-6


#: What ``compare --input`` takes, as a refusal says it.
RECORD_FORMAT = "compare --input takes a CSV record with the header t,x,y,z[,vx,vy,vz]"


def _not_a_record(p: Path, data: bytes) -> None:
    """Refuse a mission or a PX4 log given as a record, pointing to the command that reads it."""
    head, suffix = data[:64].lstrip(), p.suffix.lower()
    if head.startswith(b"ULog") or suffix == ".ulg":
        raise InputError(f"{p}: a PX4 log, not a record: use refshaper smooth {p.name} --out DIR (its setpoints "
                         f"within the limits) or refshaper replay {p.name} --out DIR; {RECORD_FORMAT}")
    if head.startswith((b"{", b"QGC WPL")) or suffix in (".plan", ".waypoints", ".mission"):
        raise InputError(f"{p}: a mission, not a record: use refshaper smooth {p.name} --out DIR; {RECORD_FORMAT}")


def _record_text(p: Path) -> str:
    """The text of a record file, refusing what is not a UTF-8 text file of a sensible size, in one line."""
    try:
        size = p.stat().st_size
        if p.is_dir():
            raise InputError(f"{p}: is a directory, not a ROS 2 bag (no metadata.yaml): give a CSV file with the "
                             "header t,x,y,z[,vx,vy,vz] or a ROS bag")
        if size > MAX_RECORD_BYTES:
            raise InputError(f"{p}: {size} bytes is larger than a record can be ({MAX_RECORD_BYTES} bytes, "
                             f"{MAX_RECORD_SAMPLES} samples): cut or decimate it")
        data = p.read_bytes()
    except OSError as exc:
        raise InputError(f"{p}: cannot read the input file: {exc.strerror or exc}") from None
    _not_a_record(p, data)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise InputError(f"{p}: line {line}: not UTF-8 text (byte {exc.start}): save the record as a UTF-8 CSV "
                         "with the header t,x,y,z[,vx,vy,vz]") from None
    if "\x00" in text:
        line = text[: text.index("\x00")].count("\n") + 1
        raise InputError(f"{p}: line {line}: contains NUL bytes, so it is not a text CSV (UTF-16?): save it as UTF-8")
    return text


#: Records already built in this process (and in the workers it forks), by file identity, seed and vehicle: the
#: command builds the scenario for its report and the comparison's task builds it again (a 90 s record at 200 Hz
#: costs 6 smoothing splines of 18000 samples).
_BUILT: dict[tuple, Scenario] = {}


def from_csv(path: str | os.PathLike, *, seed: int = 0, vehicle=None) -> Scenario:
    """A user's record: columns ``t,x,y,z`` and optional ``vx,vy,vz`` (taken as the true velocity).

    Refused with an :class:`InputError` naming the file and line: a file that is not UTF-8 CSV text, more than
    :data:`MAX_RECORD_SAMPLES` samples, a missing column, a non-numeric or non-finite value, a value beyond
    :data:`MAX_RECORD_MAGNITUDE` (not SI units), times not increasing by at least :data:`MIN_RECORD_INTERVAL`,
    fewer than 20 samples, a record that does not move. A record built before in this process (the same file,
    unchanged: path, size and modification time; the same seed and vehicle) is not built again.
    """
    p = Path(path)
    try:
        st = p.stat()
        key: tuple | None = (str(p.resolve()), st.st_size, st.st_mtime_ns, seed, vehicle)
        hash(key)
    except (OSError, TypeError):
        key = None
    if key is not None and key in _BUILT:
        return _BUILT[key]
    sc = _from_csv(p, seed=seed, vehicle=vehicle)
    if key is not None:
        _BUILT.clear()  # one record at a time: a command compares one
        _BUILT[key] = sc
    return sc


def _from_csv(p: Path, *, seed: int, vehicle) -> Scenario:
    text = _record_text(p)
    lines = [(n, line) for n, line in enumerate(text.splitlines(), start=1)
             if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise InputError(f"{p}: the file is empty: expected a header t,x,y,z[,vx,vy,vz]")
    if len(lines) - 1 > MAX_RECORD_SAMPLES:
        n = lines[MAX_RECORD_SAMPLES + 1][0]
        raise InputError(f"{p}: line {n}: more than {MAX_RECORD_SAMPLES} samples, the most the comparison takes "
                         "(it tunes every method on the record): cut or decimate it")
    try:
        rows = [(n, row) for (n, _), row in zip(lines, csv.reader(line for _, line in lines))]
    except csv.Error as exc:
        raise InputError(f"{p}: malformed CSV: {exc}") from None
    head = [h.strip().lower() for h in rows[0][1]]
    for col in ("t", "x", "y", "z"):
        if col not in head:
            waypoints = col == "t" and all(c in head for c in ("x", "y", "z"))
            raise InputError(f"{p}: column {col!r} is missing: the header must name t,x,y,z (and optionally vx,vy,vz)"
                             + ("; a CSV of waypoints (x,y,z without times) is a mission: use refshaper smooth "
                                f"{p.name} --out DIR" if waypoints else ""))
    has_v = all(c in head for c in ("vx", "vy", "vz"))
    if not has_v and any(c in head for c in ("vx", "vy", "vz")):
        raise InputError(f"{p}: give all of vx,vy,vz or none of them")
    cols = ["t", "x", "y", "z"] + (["vx", "vy", "vz"] if has_v else [])
    idx = [head.index(c) for c in cols]
    data = []
    for n, row in rows[1:]:
        if len(row) <= max(idx):
            raise InputError(f"{p}: line {n}: expected numbers in columns {','.join(cols)}, "
                             f"got {','.join(row)[:80]!r}")
        vals = cells(p, n, head, row, idx)
        for c, v in zip(cols, vals):
            if abs(v) > MAX_RECORD_MAGNITUDE:
                raise InputError(f"{p}: line {n}: column {c} = {v:g} is beyond +-{MAX_RECORD_MAGNITUDE:g}: the record "
                                 "must be in s, m and m/s")
        data.append(vals)
    if len(data) < 20:
        raise InputError(f"{p}: needs at least 20 samples, got {len(data)}")
    a = np.array(data)
    t = a[:, 0]
    short = np.flatnonzero(~(np.diff(t) >= MIN_RECORD_INTERVAL))
    if short.size:
        k = int(short[0]) + 1
        what = ("decreasing" if t[k] < t[k - 1] else "repeated" if t[k] == t[k - 1]
                else f"less than {MIN_RECORD_INTERVAL:g} s after the previous")
        raise InputError(f"{p}: line {rows[k + 1][0]}: time t = {float(t[k])!r} is {what} ({float(t[k - 1])!r} "
                         "before it): sort, de-duplicate or resample the samples")
    return _record(p, p.name, a[:, 0], a[:, 1:4], a[:, 4:7] if has_v else None, seed=seed, vehicle=vehicle)


@dataclass(frozen=True)
class BagInput:
    """A ``--input`` record that is a topic of a ROS bag (``--topic``, ``--frame``): what the comparison's workers
    read again, each in its own process."""

    path: str
    topic: str | None = None
    frame: str | None = None


def from_bag(source: BagInput, *, seed: int = 0, vehicle=None) -> Scenario:
    """A topic of a ROS bag as a user's record (:func:`refshaper.missions.readers.rosbag.read_rosbag`): the positions
    in the frame's ENU axes as ``x, y, z`` (z up), the header stamps as ``t``, an Odometry's velocity (rotated into
    the frame) as the true velocity; the checks of :func:`from_csv` (at least 20 messages, at most
    :data:`MAX_RECORD_SAMPLES`, a record that moves)."""
    stream = read_rosbag(source.path, topic=source.topic, frame=source.frame)
    p = Path(source.path)
    if len(stream) > MAX_RECORD_SAMPLES:
        raise InputError(f"{stream.source}: {len(stream)} messages, more than {MAX_RECORD_SAMPLES}, the most the "
                         "comparison takes (it tunes every method on the record): cut or decimate the bag")
    if len(stream) < 20:
        raise InputError(f"{stream.source}: needs at least 20 messages, got {len(stream)}")
    vel = stream.enu_velocity()
    if vel is not None and not np.abs(vel).max() <= MAX_RECORD_MAGNITUDE:
        raise InputError(f"{stream.source}: a velocity beyond +-{MAX_RECORD_MAGNITUDE:g} m/s: the record must be in m/s")
    name = f"{p.name} [{stream.topic}]"
    return _record(p, name, stream.t, stream.enu(), vel, seed=seed, vehicle=vehicle, notes=stream.notes)


def _record(p: Path, name: str, t, pos, vel, *, seed: int, vehicle, notes=()) -> Scenario:
    """The ``input`` scenario of a record: times (s, strictly increasing), positions (m) and optionally the true
    velocity (m/s), columns ``x, y, z`` with ``z`` up."""
    t = t - t[0]
    has_v = vel is not None
    x, dx, ddx, res_std = reference_derivatives(t, pos)
    notes = [f"{name}: {t.size} samples, {t[-1]:.2f} s", *notes,
             f"truth x: cubic smoothing spline (GCV), residual std {res_std:.3g}"]
    if has_v:
        dx = vel
        ddx = np.column_stack([smoothing_spline.smooth(t, dx[:, j])[1] for j in range(3)])
        notes.append("truth dx: the record's velocity (vx,vy,vz); truth ddx: derivative of a smoothing spline of it")
    else:
        ex, edx, eddx = _reference_error(t, res_std, float(np.sqrt(np.mean(dx**2))), seed)
        notes.append(f"truth dx, ddx: spline derivatives; their error on a synthetic twin: dx {edx:.3g}, ddx {eddx:.3g} RMSE")
    speed = float(np.abs(dx).max())
    if not speed >= MIN_RECORD_SPEED:
        raise InputError(f"{p}: the record does not move (largest speed component {speed:.3g} m/s, below "
                         f"{MIN_RECORD_SPEED:g}): nothing to compare the methods on")
    limits = None
    if vehicle is None:
        try:
            bounds, bnote = derive_bounds(dx, ddx)
        except RefshaperError as exc:
            raise InputError(f"{p}: no limits can be derived from the record ({exc}): give them with --vehicle") from None
    else:  # the user's vehicle limits; X2 is the record's own largest speed component
        x2 = float(np.abs(dx).max()) * 1.0001
        try:
            bounds = vehicle.bounds(x2)
        except BoundsError as exc:
            raise VehicleFitError(f"{p}: the record does not fit vehicle {vehicle.name!r}: {exc}") from None
        limits = input_limits(vehicle)
        bnote = (f"binding limits of vehicle {vehicle.name!r}: v {vehicle.v_max:.3g} m/s, a {vehicle.accel_max:.3g} "
                 f"m/s^2, jerk {vehicle.jerk_max:.3g} m/s^3"
                 + ("" if limits.vertical_axis is None else
                    f" (z: up {vehicle.v_up_max:.3g}, down {vehicle.v_down_max:.3g} m/s, a {limits.accel_vertical_max:.3g} m/s^2)")
                 + f"; the sigmoid generators' V_bar = {bounds.v_max:.3g} m/s, 3gU = {bounds.accel_max:.3g} m/s^2, "
                 f"U_bar = {bounds.overload_rate_max:.3g} g/s; X2 = {x2:.3g} m/s from the record")
    notes.append(bnote)
    return _split_record("input", f"user file {name}", t, pos, x, dx, ddx, bounds, notes, limits=limits)


class VehicleFitError(InputError):
    """A record the given vehicle cannot fly (its speed beyond the vehicle's): a command that read the vehicle from a
    file adds the file's name (the fault may be either file's)."""


def input_limits(vehicle) -> Limits:
    """The binding limits of a ``--input`` record flown by ``vehicle``: its ``v_max``, ``accel_max`` and ``jerk_max``
    on every axis, and its vertical limits (``v_up_max``, ``v_down_max``, ``accel_vertical_max``, when it has them)
    on the record's third column, ``z`` (the columns are ``t, x, y, z`` with ``z`` up)."""
    vertical = any(getattr(vehicle, k, None) is not None for k in ("v_up_max", "v_down_max", "accel_vertical_max"))
    if not vertical:
        return Limits(vehicle.v_max, vehicle.accel_max, vehicle.jerk_max)
    return Limits(vehicle.v_max, vehicle.accel_max, vehicle.jerk_max, v_up_max=vehicle.v_up_max,
                  v_down_max=vehicle.v_down_max, accel_vertical_max=vehicle.accel_vertical_max, vertical_axis=2)
