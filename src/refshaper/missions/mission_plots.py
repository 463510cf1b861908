"""Plots of a :class:`~refshaper.missions.result.SmoothResult` and of a :class:`~refshaper.missions.px4_replay.Replay`.

Each function draws on the figure it is given, or on a new one (:func:`refshaper.output.plots.new_figure`), and returns
it; :func:`refshaper.missions.outputs.write_outputs` writes them. matplotlib is imported only when a figure is made,
and the backend is never switched here.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from ..output.plots import new_figure

__all__ = ["plot_path3d", "plot_timeseries", "plot_replay"]


def plot_path3d(result, *, fig: Any = None) -> Any:
    """3D view of the reference chi, the smoothed path, the waypoints, QGC's display points (drawn, never flown) and
    the flown path of a closed-loop run, East / North / Up."""
    fig = new_figure(fig, figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    c, x = result.chi, result.position
    ax.plot(c[:, 2], c[:, 0], c[:, 1], "k--", lw=1, label="the plan (within the limits)")
    ax.plot(x[:, 2], x[:, 0], x[:, 1], "C0", lw=1.5, label=f"smoothed path ({result.shaper})")
    cl = result.closed_loop
    if cl is not None:
        y = cl.y1
        ax.plot(y[:, 2], y[:, 0], y[:, 1], "C2", lw=1, alpha=0.8, label="flown (closed loop)")
    if result.mission is not None:
        p = result.mission.positions
        ax.scatter(p[:, 2], p[:, 0], p[:, 1], c="C3", s=18, label="waypoints")
        for k, (_label, pts) in enumerate(result.mission.display):
            d = np.asarray(pts)
            ax.scatter(d[:, 2], d[:, 0], d[:, 1], c="0.6", marker="x", s=12,
                       label="display points (not flown)" if k == 0 else None)
    ax.set_xlabel("Z = East (m)")
    ax.set_ylabel("L = North (m)")
    ax.set_zlabel("H = Up (m)")
    ax.set_title(os.path.basename(result.source))
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    return fig


def plot_timeseries(result, *, fig: Any = None) -> Any:
    """Position less the plan, velocity, acceleration and jerk per axis against time, with the vehicle's limits
    (horizontal dotted, vertical dash-dotted); a fifth panel, the heading and the asked heading (degrees), when the
    mission gives one."""
    heading = getattr(result, "heading", None)
    fig = new_figure(fig, figsize=(9, 10 if heading is None else 12))
    axs = fig.subplots(4 if heading is None else 5, 1, sharex=True)
    t = result.t
    names = ("L (N)", "H (up)", "Z (E)")
    for j in range(3):
        for ax, values in zip(axs, (result.position - result.chi, result.velocity, result.acceleration, result.jerk)):
            ax.plot(t, values[:, j], lw=1, label=names[j])
    lim = result.limits_check.limits
    for ax, hi, lab in ((axs[1], lim["v_max"], "v_max"), (axs[2], lim["accel_max"], "accel_max"),
                        (axs[3], lim["jerk_max"], "jerk_max")):
        ax.axhline(hi, color="r", ls=":", lw=1)
        ax.axhline(-hi, color="r", ls=":", lw=1, label=lab)
    axs[1].axhline(lim["v_up_max"], color="m", ls="-.", lw=0.8)
    axs[1].axhline(-lim["v_down_max"], color="m", ls="-.", lw=0.8, label="climb / descent")
    axs[2].axhline(lim["accel_vertical_max"], color="m", ls="-.", lw=0.8)
    axs[2].axhline(-lim["accel_vertical_max"], color="m", ls="-.", lw=0.8, label="vertical")
    if result.held.any():
        axs[0].plot(t[result.held], np.zeros(int(result.held.sum())), "rx", ms=3, label="held (NaN input)")
    axs[0].set_ylabel("position - plan (m)")
    axs[1].set_ylabel("velocity (m/s)")
    axs[2].set_ylabel("acceleration (m/s^2)")
    axs[3].set_ylabel("jerk (m/s^3)")
    if heading is not None:
        turned = np.unwrap(heading.yaw)  # drawn without the wrap's jumps at +-180: the asked one beside it
        asked = turned + np.remainder(heading.target - heading.yaw + np.pi, 2 * np.pi) - np.pi
        axs[4].plot(t, np.degrees(asked), "k:", lw=1, label="asked")
        axs[4].plot(t, np.degrees(turned), lw=1, label="heading (unwrapped)")
        axs[4].set_ylabel("heading (deg from N)")
    axs[-1].set_xlabel("t (s)")
    for ax in axs:
        ax.legend(fontsize=7, loc="upper right", ncol=5)
        ax.grid(alpha=0.3)
    axs[0].set_title(os.path.basename(result.source))
    fig.tight_layout()
    return fig


def plot_replay(r, *, fig: Any = None) -> Any:
    """Height and horizontal position against time: refshaper's reference, PX4's set point, the flown position."""
    fig = new_figure(fig, figsize=(9, 7))
    axs = fig.subplots(3, 1, sharex=True)
    for ax, j, name in zip(axs, (1, 0, 2), ("H = up (m)", "L = North (m)", "Z = East (m)")):
        ax.plot(r.flown_t, r.flown[:, j], "C2", lw=1.5, label="flown (vehicle_local_position)")
        ax.plot(r.setpoint_t, r.setpoint[:, j], "C1.-", lw=1, ms=3, label="PX4 trajectory_setpoint")
        ax.plot(r.t, r.x[:, j], "C0", lw=1.2, label="refshaper (tracker)")
        ax.plot(r.t, r.chi[:, j], "k:", lw=0.8, label="refshaper's plan")
        for tt, _kind, _ in r.targets:
            ax.axvline(tt, color="0.7", lw=0.6)
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axs[0].legend(fontsize=7, loc="upper left")
    axs[0].set_title(os.path.basename(r.source))
    axs[-1].set_xlabel("t (s from the log's start)")
    fig.tight_layout()
    return fig
