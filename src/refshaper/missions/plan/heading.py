"""The heading a mission asks for, in time (:class:`HeadingPlan`), and its reference within the vehicle's heading
limits (:func:`shape_heading`; a stream's logged headings: :func:`shape_heading_samples`).

A waypoint's heading (:attr:`refshaper.missions.model.Waypoint.heading`, from a plan's yaw parameter or
CONDITION_YAW) is asked for on the leg that arrives at it: the plan's heading steps to it when ``chi`` reaches the
waypoint before (:attr:`TimedPath.arrival`), and holds until a later waypoint gives another. Before the first
heading given the plan holds that first heading (the vehicle is taken to start facing it: no turn on the ground).

The reference is the tracking generator on one angle axis (:meth:`refshaper.vehicles.vehicle.Vehicle.heading_limits`:
``wrap_axes=(0,)``), fed the plan's steps with zero rate feedforward: it turns the short way across +-pi, with its
rate, acceleration and jerk within ``yaw_rate_max``, ``yaw_accel_max``, ``yaw_jerk_max`` at every integration step
(the tracker's guarantee, ``docs/tracker.md``), and its angle wrapped to (-pi, pi].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...methods.tracker import track
from ...vehicles.vehicle import Vehicle
from ..model import Mission
from .timed_path import TimedPath

__all__ = ["HeadingPlan", "heading_plan", "shape_heading", "shape_heading_samples", "ShapedHeading", "heading_check",
           "HEADING_COLUMNS"]

#: Columns a mission with a heading adds to ``reference.csv``: the asked heading, the heading reference, its rate,
#: acceleration and jerk (rad, rad/s, rad/s^2, rad/s^3; North = 0, East = pi/2).
HEADING_COLUMNS = ["chi_yaw", "yaw", "dyaw", "ddyaw", "dddyaw"]


@dataclass(frozen=True)
class HeadingPlan:
    """The asked heading as steps: ``heading[k]`` (rad, in (-pi, pi]) from time ``t[k]`` (s, ``t[0] = 0``, increasing)
    to the next step."""

    t: np.ndarray
    heading: np.ndarray

    def sample(self, t: np.ndarray) -> np.ndarray:
        """The asked heading at the times ``t`` (rad)."""
        k = np.searchsorted(self.t, np.asarray(t, dtype=np.float64), side="right") - 1
        return self.heading[np.clip(k, 0, len(self.heading) - 1)]


@dataclass(frozen=True)
class ShapedHeading:
    """The heading reference on the reference's time grid (n,): the plan's steps ``target``, the heading ``yaw``
    (rad, in (-pi, pi]), its rate, acceleration and jerk (rad/s, rad/s^2, rad/s^3)."""

    target: np.ndarray
    yaw: np.ndarray
    rate: np.ndarray
    accel: np.ndarray
    jerk: np.ndarray

    def columns(self) -> np.ndarray:
        """(n, 5): the values of :data:`HEADING_COLUMNS`."""
        return np.column_stack([self.target, self.yaw, self.rate, self.accel, self.jerk])


def heading_plan(mission: Mission, path: TimedPath) -> HeadingPlan | None:
    """The heading steps of ``mission`` flown along ``path`` (module docstring); None when no waypoint gives one."""
    given = [(i, w.heading) for i, w in enumerate(mission.waypoints) if w.heading is not None]
    if not given:
        return None
    times, values = [0.0], [float(given[0][1])]
    for i, h in given:
        at = 0.0 if i == 0 else float(path.arrival[i - 1])
        if at <= times[-1]:
            values[-1] = float(h)  # a later step at the same time replaces it
        else:
            times.append(at)
            values.append(float(h))
    return HeadingPlan(np.array(times), np.array(values))


def shape_heading(plan: HeadingPlan, t: np.ndarray, vehicle: Vehicle, dt: float) -> ShapedHeading:
    """The heading reference of ``plan`` on the grid ``t`` (every ``dt``), within ``vehicle``'s heading limits."""
    target = plan.sample(t)
    zeros = np.zeros((len(t), 1))
    res = track(vehicle.heading_limits(), target[:, None], dt, velocity=zeros, acceleration=zeros)
    assert res.x is not None and res.dx is not None and res.ddx is not None and res.dddx is not None
    return ShapedHeading(target, res.x[:, 0], res.dx[:, 0], res.ddx[:, 0], res.dddx[:, 0])


def shape_heading_samples(yaw_raw: np.ndarray, vehicle: Vehicle, dt: float) -> ShapedHeading:
    """The heading reference of a stream's headings ``yaw_raw`` (rad, one per grid time, NaN where the sample held
    has none), shaped sample by sample as a real-time loop would (a NaN holds the last valid heading; before the
    first one, the first one)."""
    first = int(np.argmax(np.isfinite(yaw_raw)))
    raw = yaw_raw.copy()
    raw[:first] = raw[first]
    res = track(vehicle.heading_limits(), raw[:, None], dt, nan_policy="hold")
    assert res.x is not None and res.dx is not None and res.ddx is not None and res.dddx is not None
    target = raw.copy()
    for k in range(1, len(target)):
        if not np.isfinite(target[k]):
            target[k] = target[k - 1]
    return ShapedHeading(target, res.x[:, 0], res.dx[:, 0], res.ddx[:, 0], res.dddx[:, 0])


def heading_check(h: ShapedHeading, vehicle: Vehicle) -> dict[str, float]:
    """The heading reference's largest rate, acceleration and jerk as shares of the vehicle's heading limits (at
    most 1 by the tracker's guarantee), and its largest gap to the asked heading at the end (rad)."""
    lim = vehicle.heading_limits()
    gap = float(np.abs(np.remainder(h.yaw[-1] - h.target[-1] + np.pi, 2 * np.pi) - np.pi))
    return {"rate_share": float(np.abs(h.rate).max() / lim.v_max),
            "accel_share": float(np.abs(h.accel).max() / lim.accel_max),
            "jerk_share": float(np.abs(h.jerk).max() / lim.jerk_max), "end_gap_rad": gap}
