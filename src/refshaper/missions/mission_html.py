"""``report.html`` of ``refshaper smooth``: the limits table, the waypoints, the time series and the 3-D path of a
:class:`~refshaper.missions.result.SmoothResult`, on one self-contained page (:mod:`refshaper.output.html`)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..output.html import HtmlPage, Panel, Trace, Trace3D
from .limits_check import AXIS_NAMES

__all__ = ["mission_page", "write_mission_html"]

_NAMES = AXIS_NAMES


def mission_page(result) -> HtmlPage:
    """The page of one smoothing run (``result``: a ``SmoothResult``)."""
    r = result.limits_check
    lim = r.limits
    ok = lambda f: "ok" if f else "EXCEEDED"  # noqa: E731
    name = os.path.basename(result.source)
    how = ("the tracking generator (the plan's velocity and acceleration fed forward)" if r.shaper == "tracker"
           else "the paper's generator (30) with gains synthesised by (32)-(35)")
    page = HtmlPage(f"refshaper smooth: {name}",
                      intro=f"{result.source} smoothed by {how} within the limits of the vehicle {r.vehicle}; "
                            f"{r.n_samples} samples every {r.dt:g} s. Axes (L, H, Z) = (North, Up, East), SI units.")
    page.section("Limits")
    page.table(["quantity (worst axis)", "worst", "limit", "worst / limit", "verdict"],
               [[c["name"], f"{c['worst']:.3f}", f"{c['limit']:.4g}", f"{c['ratio']:.4f}", ok(c["holds"])]
                for c in r.checks],
               caption="The smoothed reference against the vehicle's limits, per axis (the vertical ones on H; the "
                       "jerk is numpy.gradient of the acceleration)")
    if r.per_axis:
        page.table(["axis", "velocity (m/s)", "acceleration (m/s²)", "jerk (m/s³)"], r.per_axis_rows(),
                   caption="Per axis: worst / limit (ratio) against that axis' own limit (on H the climb and descent "
                           "speeds and the vertical acceleration)")
    ttc = "not settled" if r.time_to_complete_s is None else f"{r.time_to_complete_s:.2f} s"
    rows = [["limits", f"v_max {lim['v_max']:g} m/s (up {lim['v_up_max']:g}, down {lim['v_down_max']:g}), accel_max "
                       f"{lim['accel_max']:g} m/s² (vertical {lim['accel_vertical_max']:g}), jerk_max "
                       f"{lim['jerk_max']:g} m/s³"]]
    if r.bounds is not None:
        b = r.bounds
        rows += [["the paper's bounds", f"V_bar = {b['v_max']:g} m/s, U = {b['overload_max']:.4g} g, U_bar = "
                                        f"{b['overload_rate_max']:.4g} g/s, X2 = {r.ref_speed_max:.3g} m/s"],
                 ["gains (30)", ", ".join(f"{k} = {v:.4g}" for k, v in r.gains.items())],
                 ["a-priori bounds (29), (31)", f"{r.speed_bound_29:.3f} m/s, {r.accel_bound_31:.3f} m/s²"]]
    rows += [
        ["largest components", f"speed {r.worst_speed_inf:.3f} m/s (Euclidean {r.worst_speed_euclid:.3f}), "
                               f"acceleration {r.worst_accel_inf:.3f} m/s², jerk {r.worst_jerk_inf:.3f} m/s³"],
        ["largest tracking error |position - plan|", f"{r.max_tracking_error_m:.3f} m"],
        ["largest corner deviation", f"{r.max_corner_deviation_m:.3f} m"],
        ["planned reference duration", f"{r.reference_duration_s:.2f} s"],
        ["constant-speed polyline duration", "-" if r.polyline_duration_s is None else f"{r.polyline_duration_s:.2f} s"],
        ["time to complete", ttc],
        ["held (non-finite) input samples", str(r.held_samples)],
    ]
    page.table(["figure", "value"], rows, caption="Summary")
    if r.waypoints:
        page.section("Waypoints")
        page.table(["#", "item", "kind", "L (N) m", "H (up) m", "Z (E) m", "plan arrives (s)", "closest pass (m)",
                    "allowance (m)"],
                   [[w.index, w.item or "-", w.kind, f"{w.position[0]:.2f}", f"{w.position[1]:.2f}",
                     f"{w.position[2]:.2f}", f"{w.arrival_s:.2f}", f"{w.deviation_m:.3f}",
                     "-" if w.allowance_m is None else f"{w.allowance_m:g}" + ("" if w.within else " EXCEEDED")]
                    for w in r.waypoints],
                   caption="How close the smoothed path passes each waypoint (a loiter: its circle), against its "
                           "acceptance radius")
    if r.notes:
        page.bullets(list(r.notes))
    page.section("Time series")
    t = result.t
    series = lambda values: [Trace(_NAMES[j], values[:, j], group=_NAMES[j]) for j in range(3)]  # noqa: E731
    page.plot(t, [Panel("position - plan (m)", series(result.position - result.chi)),
                  Panel("velocity (m/s)", series(result.velocity),
                        lines=[("v_max", lim["v_max"]), ("-v_max", -lim["v_max"]),
                               ("climb", lim["v_up_max"]), ("descent", -lim["v_down_max"])]),
                  Panel("acceleration (m/s²)", series(result.acceleration),
                        lines=[("accel_max", lim["accel_max"]), ("-accel_max", -lim["accel_max"])]),
                  Panel("jerk (m/s³)", series(result.jerk),
                        lines=[("jerk_max", lim["jerk_max"]), ("-jerk_max", -lim["jerk_max"])])],
              caption="The smoothed reference per axis: its position less the plan's, its velocity, acceleration "
                      "and jerk, with the limits (dotted). Click an axis in the legend to hide it.")
    page.section("3-D path")
    order = [2, 0, 1]  # East, North, Up
    traces = [Trace3D("the plan (within the limits)", result.chi[:, order], color="#333333", dash="dash"),
              Trace3D("smoothed path", result.position[:, order], color="#1f77b4")]
    if result.closed_loop is not None:
        traces.append(Trace3D("flown (closed loop)", np.asarray(result.closed_loop.y1)[:, order], color="#2ca02c"))
    if result.mission is not None:
        traces.append(Trace3D("waypoints", np.asarray(result.mission.positions)[:, order], color="#d62728",
                              markers=True))
    page.path3d(traces, labels=("East (m)", "North (m)", "Up (m)"),
                caption="The plan, the smoothed path and the waypoints (drag to rotate, scroll to zoom).")
    return page


def write_mission_html(path: str | os.PathLike, result) -> Path:
    """Write :func:`mission_page` of ``result`` to ``path``; return it."""
    return mission_page(result).write(path)
