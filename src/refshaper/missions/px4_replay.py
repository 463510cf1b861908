"""PX4's own trajectory as the yardstick: refshaper's reference for the targets a PX4 log's navigator gave, compared
with what PX4 commanded (``trajectory_setpoint``) and what the vehicle flew (``vehicle_local_position``).

From a ULog that holds ``position_setpoint_triplet``, ``trajectory_setpoint`` and ``vehicle_local_position``:

1. the **targets**: each new valid ``current`` set point of the triplet (latitude, longitude, altitude, type), in the
   estimator's local frame (its origin ``ref_lat``, ``ref_lon``, ``ref_alt``), active from the time PX4 switched to
   it;
2. the **limits** PX4 flew with, from the log's parameters: ``MPC_XY_VEL_MAX``, ``MPC_ACC_HOR``, ``MPC_JERK_AUTO``,
   ``MPC_Z_V_AUTO_UP``/``_DN``, the smaller of ``MPC_ACC_UP_MAX`` and ``MPC_ACC_DOWN_MAX`` (the vehicle's where one is
   missing, noted); legs at ``MPC_XY_CRUISE``, takeoffs climbing at ``MPC_TKO_SPEED``, landings descending at
   ``MPC_LAND_SPEED``, corners within ``NAV_ACC_RAD``;
3. **refshaper's reference**: from the vehicle's position when the first target came, each target's leg planned
   within those limits (:func:`refshaper.missions.plan.time_parametrise`) from where the reference is when the
   target comes (a leg still under way is cut short by the next target), smoothed by the tracking generator with
   the plan's velocity and acceleration fed forward;
4. the **comparison** over the time from the first target to the end of the log: RMS and worst distance between
   each pair of refshaper's reference, PX4's set point and the flown position (at the logged series' sample times,
   the other interpolated, where both are finite); the time to complete (from the first target until the position
   first comes within :data:`COMPLETE_TOL_M` of the last target once it is active); the largest acceleration and jerk component of each (PX4's logged ``acceleration`` and ``jerk``
   fields; the flown acceleration is the estimator's ``ax, ay, az``, its jerk their :func:`numpy.gradient`).

What PX4 does that this reference does not: the takeoff's thrust ramp (``MPC_TKO_RAMP_T``), the landing's
push-down below the ground until the land detector triggers, yaw. They show in the comparison.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._validation import positive_finite
from ..output.atomic import output_directory
from ..errors import InputError
from ..limits import Limits, check_limits, peak, rate
from ..methods.tracker import track
from ..vehicles.vehicle import DEFAULT_VEHICLE, Vehicle
from .readers.geodetic import ned_to_local, to_local
from .mission_plots import plot_replay
from .model import MIN_LEG_M, Mission, Waypoint
from .plan import time_parametrise
from .readers.ulog import LogStreams

__all__ = ["Replay", "replay", "write_replay", "COMPLETE_TOL_M", "TARGET_TYPES"]

#: A position has completed the flight when it first comes this close (m, Euclidean) to the last target.
COMPLETE_TOL_M = 0.1
#: PX4's position_setpoint types.
TARGET_TYPES = {0: "position", 1: "velocity", 2: "loiter", 3: "takeoff", 4: "land", 5: "idle"}
#: Log parameter -> Limits / vehicle field.
_PARAMS = {"MPC_XY_VEL_MAX": "v_max", "MPC_ACC_HOR": "accel_max", "MPC_JERK_AUTO": "jerk_max",
           "MPC_Z_V_AUTO_UP": "v_up_max", "MPC_Z_V_AUTO_DN": "v_down_max", "MPC_XY_CRUISE": "default_speed",
           "NAV_ACC_RAD": "acceptance_radius"}


@dataclass(frozen=True)
class Replay:
    """The comparison of :func:`replay`. Times are seconds from the log's start; positions (n, 3) in (L, H, Z).

    Attributes
    ----------
    source : str
    limits : Limits
        The limits refshaper's reference keeps (PX4's, from the log).
    targets : tuple of (float, str, tuple)
        ``(time, type, position)`` of each navigator target.
    t, chi, x, dx, ddx, jerk : numpy.ndarray
        The grid, refshaper's planned reference and its smoothed reference with its derivatives.
    setpoint_t, setpoint, setpoint_acc, setpoint_jerk : numpy.ndarray
        PX4's ``trajectory_setpoint``: times, positions, logged acceleration and jerk.
    flown_t, flown, flown_acc : numpy.ndarray
        ``vehicle_local_position``: times, positions, the estimator's acceleration.
    metrics : dict
        The figures (see the module docstring).
    notes : tuple of str
    """

    source: str
    limits: Limits
    targets: tuple
    t: np.ndarray
    chi: np.ndarray
    x: np.ndarray
    dx: np.ndarray
    ddx: np.ndarray
    jerk: np.ndarray
    setpoint_t: np.ndarray
    setpoint: np.ndarray
    setpoint_acc: np.ndarray
    setpoint_jerk: np.ndarray
    flown_t: np.ndarray
    flown: np.ndarray
    flown_acc: np.ndarray
    metrics: dict[str, Any]
    notes: tuple[str, ...] = field(default_factory=tuple)

    def to_markdown(self) -> str:
        """The comparison as a short Markdown report."""
        m = self.metrics
        lim = m["limits"]
        rows = [f"# PX4 replay: {self.source}", "",
                f"Limits (the log's parameters): v_max {lim['v_max']:g} m/s (up {lim['v_up_max']:g}, down "
                f"{lim['v_down_max']:g}), accel_max {lim['accel_max']:g} m/s^2 (vertical {lim['accel_vertical_max']:g}), "
                f"jerk_max {lim['jerk_max']:g} m/s^3; takeoff {m['speeds']['takeoff']:g} m/s, landing "
                f"{m['speeds']['land']:g} m/s, legs {m['speeds']['cruise']:g} m/s.",
                f"Targets: {', '.join(f'{tt:.2f} s {kind}' for tt, kind, _ in self.targets)}; compared from "
                f"{m['window'][0]:.2f} s to {m['window'][1]:.2f} s.", "",
                "| difference | RMS (m) | worst (m) | samples |", "|---|---:|---:|---:|"]
        for key, label in (("refshaper_vs_px4", "refshaper's reference vs PX4's trajectory_setpoint"),
                           ("refshaper_vs_flown", "refshaper's reference vs the flown position"),
                           ("px4_vs_flown", "PX4's trajectory_setpoint vs the flown position")):
            d = m["differences"][key]
            rows.append(f"| {label} | {d['rms']:.3f} | {d['worst']:.3f} | {d['n']} |")
        rows += ["", "| | time to complete (s) | peak acceleration (m/s^2) | peak jerk (m/s^3) |", "|---|---:|---:|---:|"]
        for key, label in (("refshaper", "refshaper (tracker)"), ("px4", "PX4 trajectory_setpoint"),
                           ("flown", "flown (vehicle_local_position)")):
            s = m["figures"][key]
            ttc = "-" if s["time_to_complete_s"] is None else f"{s['time_to_complete_s']:.2f}"
            rows.append(f"| {label} | {ttc} | {s['peak_accel']:.3f} | {s['peak_jerk']:.3f} |")
        rows += ["", f"refshaper's reference within its limits: {'yes' if m['refshaper_within_limits'] else 'NO'} "
                 f"(worst velocity, acceleration, jerk ratios {', '.join(f'{r:.4f}' for r in m['refshaper_ratios'])})."]
        if self.notes:
            rows += ["", "Notes:"] + [f"- {n}" for n in self.notes]
        return "\n".join(rows) + "\n"


def _limits_from_log(params: dict, vehicle: Vehicle, notes: list[str]) -> tuple[Vehicle, dict]:
    changes = {}
    missing = []
    for name, fld in _PARAMS.items():
        v = params.get(name)
        if v is not None and math.isfinite(v) and v > 0:
            changes[fld] = float(v)
        else:
            missing.append(name)
    acc_logged = [params.get(k) for k in ("MPC_ACC_UP_MAX", "MPC_ACC_DOWN_MAX")]
    acc_v = [float(a) for a in acc_logged if a is not None and math.isfinite(a) and a > 0]
    if acc_v:
        changes["accel_vertical_max"] = min(acc_v)
    else:
        missing.append("MPC_ACC_UP_MAX/MPC_ACC_DOWN_MAX")
    if "v_max" in changes:
        changes["ref_speed_max"] = min(vehicle.ref_speed_max, 0.999 * changes["v_max"])
    if missing:
        notes.append(f"parameters not in the log, the vehicle {vehicle.name!r}'s values used: {', '.join(missing)}")
    veh = vehicle.replace(name=f"{vehicle.name} with the log's parameters", **changes)
    speeds = {"cruise": veh.default_speed,
              "takeoff": _param(params, "MPC_TKO_SPEED", veh.v_up_max, notes),
              "land": _param(params, "MPC_LAND_SPEED", veh.v_down_max, notes)}
    return veh, speeds


def _param(params: dict, name: str, default: float, notes: list[str]) -> float:
    v = params.get(name)
    if v is not None and math.isfinite(v) and v > 0:
        return float(v)
    notes.append(f"{name} not in the log: {default:g} m/s used")
    return default


def _targets(logs: LogStreams) -> list[tuple[float, int, np.ndarray]]:
    tri = logs.extra.get("position_setpoint_triplet")
    lp = logs.extra.get("vehicle_local_position")
    if tri is None:
        raise InputError(f"{logs.source}: the log has no position_setpoint_triplet (the navigator's targets): nothing "
                         "to replay")
    if lp is None:
        raise InputError(f"{logs.source}: the log's vehicle_local_position has no ref_lat/ref_lon/ref_alt (the origin "
                         "of the local frame)")
    ok = np.isfinite(lp["ref_lat"]) & np.isfinite(lp["ref_lon"]) & np.isfinite(lp["ref_alt"])
    if not ok.any():
        raise InputError(f"{logs.source}: the local frame's origin (vehicle_local_position ref_lat/ref_lon) is never set")
    k = int(np.flatnonzero(ok)[-1])
    origin = (float(lp["ref_lat"][k]), float(lp["ref_lon"][k]), float(lp["ref_alt"][k]))
    t0 = logs.extra["start_timestamp"]
    out: list[tuple[float, int, np.ndarray]] = []
    for i in range(tri["timestamp"].size):
        lat, lon, alt = tri["current.lat"][i], tri["current.lon"][i], tri["current.alt"][i]
        if tri["current.valid"][i] < 0.5 or not (math.isfinite(lat) and math.isfinite(lon) and math.isfinite(alt)):
            continue
        if not (-90 <= lat <= 90 and -180 <= lon <= 180 and abs(alt - origin[2]) < 20_000):
            continue
        p = to_local(lat, lon, alt, origin)
        if out and np.linalg.norm(p - out[-1][2]) < MIN_LEG_M:
            continue
        out.append(((int(tri["timestamp"][i]) - t0) / 1e6, int(tri["current.type"][i]), p))
    if not out:
        raise InputError(f"{logs.source}: position_setpoint_triplet has no valid target with a position")
    return out


def _plan(targets, start: np.ndarray, veh: Vehicle, speeds: dict, grid: np.ndarray):
    """chi, its velocity and acceleration on ``grid``: each target's leg from where chi is when the target comes."""
    chi = np.tile(start, (grid.size, 1))
    vel = np.zeros_like(chi)
    acc = np.zeros_like(chi)
    here = start.copy()
    times = [tt for tt, _, _ in targets] + [math.inf]
    for k, (tk, kind, target) in enumerate(targets):
        seg = (grid >= tk) & (grid < times[k + 1])
        if not seg.any():
            continue
        first = int(np.argmax(seg))
        here = chi[first - 1] if first > 0 else here
        if np.linalg.norm(target - here) < MIN_LEG_M:
            chi[seg] = here
            continue
        v = veh
        if kind == 3:
            v = veh.replace(v_up_max=min(veh.v_up_max, speeds["takeoff"]))
        elif kind == 4:
            v = veh.replace(v_down_max=min(veh.v_down_max, speeds["land"]))
        m = Mission((Waypoint(tuple(here)), Waypoint(tuple(target))), source="replay")
        tp = time_parametrise(m, default_speed=speeds["cruise"], ref_speed_cap=v.ref_speed_max, limits=v.limits(),
                              acceptance_radius=v.acceptance_radius, corner_accel=v.corner_accel)
        tau = grid[seg] - tk
        chi[seg], vel[seg], acc[seg] = tp.sample(tau), tp.velocity(tau), tp.acceleration(tau)
    return chi, vel, acc


def _difference(ta, a, tb, b, window) -> dict:
    """RMS and worst Euclidean distance between ``a`` at its sample times ``ta`` and ``b`` interpolated there (``b``
    the denser or the smoother series), inside ``window``."""
    ok_b = np.isfinite(b).all(axis=1)
    inside = (ta >= max(window[0], tb[ok_b][0] if ok_b.any() else math.inf)) & (ta <= min(window[1], tb[ok_b][-1] if
                                                                                             ok_b.any() else -math.inf))
    inside &= np.isfinite(a).all(axis=1)
    if not inside.any():
        return {"rms": math.nan, "worst": math.nan, "n": 0}
    bi = np.column_stack([np.interp(ta[inside], tb[ok_b], b[ok_b, j]) for j in range(3)])
    d = np.linalg.norm(a[inside] - bi, axis=1)
    return {"rms": float(np.sqrt(np.mean(d**2))), "worst": float(d.max()), "n": int(inside.sum())}


def _time_to_complete(t, p, target, t_start: float, t_last: float) -> float | None:
    """Time from ``t_start`` until ``p`` first comes within :data:`COMPLETE_TOL_M` of ``target`` after ``t_last``
    (the time the last target came), or None."""
    ok = np.isfinite(p).all(axis=1)
    if ok.sum() < 2:
        return None
    fine = np.arange(max(t[ok][0], t_last), t[ok][-1], 0.01)
    if fine.size == 0:
        return None
    q = np.column_stack([np.interp(fine, t[ok], p[ok, j]) for j in range(3)])
    hit = np.flatnonzero(np.linalg.norm(q - target, axis=1) <= COMPLETE_TOL_M)
    return None if hit.size == 0 else float(fine[hit[0]] - t_start)


def _peak_finite(values, window_mask) -> float:
    v = np.asarray(values)[window_mask]
    v = v[np.isfinite(v).all(axis=1)]
    return float(peak(v)[0]) if v.size else math.nan


def replay(logs: LogStreams, *, vehicle: Vehicle | None = None, dt: float = 0.01) -> Replay:
    """Compare refshaper's reference for a PX4 log's navigator targets with PX4's set points and the flight.

    Parameters
    ----------
    logs : LogStreams
        From :func:`refshaper.missions.read_ulog`.
    vehicle : Vehicle, optional
        Values for the parameters the log does not hold (default :data:`refshaper.vehicles.vehicle.DEFAULT_VEHICLE`).
    dt : float
        Sample period of refshaper's reference, s.

    Returns
    -------
    Replay

    Raises
    ------
    InputError
        The log lacks the targets, the set points, the estimate or the local frame's origin.
    """
    if not isinstance(logs, LogStreams):
        raise InputError(f"replay needs LogStreams (refshaper.missions.read_ulog), got {type(logs).__name__}")
    dt = positive_finite("dt", dt)
    vehicle = DEFAULT_VEHICLE if vehicle is None else vehicle
    if not isinstance(vehicle, Vehicle):
        raise InputError(f"vehicle must be a refshaper.vehicles.vehicle.Vehicle, got {type(vehicle).__name__}")
    sp, lp = logs.setpoint, logs.local_position
    if sp is None or lp is None:
        raise InputError(f"{logs.source}: the replay needs both trajectory_setpoint and vehicle_local_position")
    notes = list(logs.notes)
    veh, speeds = _limits_from_log(logs.parameters, vehicle, notes)
    limits = veh.limits()
    targets = _targets(logs)
    t_first = targets[0][0]
    ok_lp = np.isfinite(lp.position).all(axis=1)
    if not ok_lp.any():
        raise InputError(f"{logs.source}: vehicle_local_position has no valid position")
    start = np.array([np.interp(t_first, lp.t[ok_lp], lp.position[ok_lp, j]) for j in range(3)])
    t_end = max(float(lp.t[-1]), float(sp.t[-1]))
    if not t_end > t_first + dt:
        raise InputError(f"{logs.source}: the log ends before its first target ({t_first:.2f} s)")
    grid = np.arange(t_first, t_end + 0.5 * dt, dt)
    chi, vel, acc = _plan(targets, start, veh, speeds, grid)
    res = track(limits, chi, dt, x0=start, velocity=vel, acceleration=acc, t0=t_first)
    x, dx, ddx, jerk = res.x, res.dx, res.ddx, res.dddx
    assert x is not None and dx is not None and ddx is not None and jerk is not None  # the tracker estimates all
    extra_sp = logs.extra.get("trajectory_setpoint")
    sp_acc = sp_jerk = np.full_like(sp.position, math.nan)
    if extra_sp is not None and extra_sp["timestamp"].size == sp.t.size + sp.dropped:
        keep = extra_sp["timestamp"] > 0
        sp_acc = ned_to_local(np.column_stack([extra_sp[f"acceleration[{i}]"][keep] for i in range(3)]))
        sp_jerk = ned_to_local(np.column_stack([extra_sp[f"jerk[{i}]"][keep] for i in range(3)]))
    extra_lp = logs.extra.get("vehicle_local_position")
    lp_acc = np.full_like(lp.position, math.nan)
    if extra_lp is not None and extra_lp["timestamp"].size == lp.t.size + lp.dropped:
        keep = extra_lp["timestamp"] > 0
        lp_acc = ned_to_local(np.column_stack([extra_lp[k][keep] for k in ("ax", "ay", "az")]))
    window = (t_first, t_end)
    final, t_last = targets[-1][2], targets[-1][0]
    in_sp = (sp.t >= t_first) & (sp.t <= t_end)
    in_lp = (lp.t >= t_first) & (lp.t <= t_end)
    ok_acc = np.isfinite(lp_acc).all(axis=1) & in_lp
    lp_jerk = rate(lp_acc[ok_acc], lp.t[ok_acc]) if ok_acc.sum() > 2 else np.zeros((0, 3))
    checks = check_limits(grid, dx, ddx, limits)
    lo, hi, a_lim, j_lim = limits.per_axis(3)
    metrics = {
        "limits": {"v_max": float(hi[0]), "v_up_max": float(hi[1]), "v_down_max": float(-lo[1]),
                   "accel_max": float(a_lim[0]), "accel_vertical_max": float(a_lim[1]), "jerk_max": float(j_lim[0])},
        "speeds": speeds,
        "window": [float(window[0]), float(window[1])],
        "differences": {"refshaper_vs_px4": _difference(sp.t, sp.position, grid, x, window),
                        "refshaper_vs_flown": _difference(lp.t, lp.position, grid, x, window),
                        "px4_vs_flown": _difference(sp.t, sp.position, lp.t, lp.position, window)},
        "figures": {
            "refshaper": {"time_to_complete_s": _time_to_complete(grid, x, final, t_first, t_last),
                          "peak_accel": float(peak(ddx)[0]), "peak_jerk": float(peak(jerk)[0])},
            "px4": {"time_to_complete_s": _time_to_complete(sp.t, sp.position, final, t_first, t_last),
                    "peak_accel": _peak_finite(sp_acc, in_sp), "peak_jerk": _peak_finite(sp_jerk, in_sp)},
            "flown": {"time_to_complete_s": _time_to_complete(lp.t, lp.position, final, t_first, t_last),
                      "peak_accel": _peak_finite(lp_acc, in_lp),
                      "peak_jerk": float(peak(lp_jerk)[0]) if lp_jerk.size else math.nan},
        },
        "refshaper_within_limits": all(c.holds for c in checks),
        "refshaper_ratios": [c.ratio for c in checks],
        "targets": [{"t": tt, "type": TARGET_TYPES.get(kind, str(kind)), "position": p.tolist()}
                    for tt, kind, p in targets],
    }
    notes.append("the flown jerk is the numpy.gradient of the estimator's logged acceleration (noisy); PX4's "
                 "acceleration and jerk are its logged set-point fields")
    return Replay(source=logs.source, limits=limits,
                  targets=tuple((tt, TARGET_TYPES.get(kind, str(kind)), tuple(p.tolist())) for tt, kind, p in targets),
                  t=grid, chi=chi, x=x, dx=dx, ddx=ddx, jerk=jerk, setpoint_t=sp.t, setpoint=sp.position,
                  setpoint_acc=sp_acc, setpoint_jerk=sp_jerk, flown_t=lp.t, flown=lp.position, flown_acc=lp_acc,
                  metrics=metrics, notes=tuple(notes))


def write_replay(r: Replay, out: str | os.PathLike, *, force: bool = False, plots: bool = True) -> Path:
    """Write ``replay.json``, ``replay.md``, ``replay.csv`` (and ``replay.png``) into ``out``, all or nothing.

    Parameters
    ----------
    r : Replay
    out : str or path-like
        The output directory (must not exist or be empty unless ``force``).
    force : bool
    plots : bool

    Returns
    -------
    pathlib.Path

    Raises
    ------
    InputError
        ``out`` exists and is not empty and ``force`` is false.
    """
    with output_directory(out, force=force) as tmp:
        (tmp / "replay.json").write_text(json.dumps(_clean(r.metrics), indent=2, allow_nan=False) + "\n")
        (tmp / "replay.md").write_text(r.to_markdown())
        cols = ["t"] + [f"{q}_{a}" for q in ("chi", "x", "dx", "ddx", "dddx") for a in "LHZ"]
        data = np.column_stack([r.t, r.chi, r.x, r.dx, r.ddx, r.jerk])
        np.savetxt(tmp / "replay.csv", data, delimiter=",", header=",".join(cols), comments="", fmt="%.9g")
        if plots:
            import matplotlib.pyplot as plt  # to close the figure once written

            fig = plot_replay(r)
            fig.savefig(tmp / "replay.png", dpi=110)
            plt.close(fig)
    return Path(out)


def _clean(obj):
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    return obj
