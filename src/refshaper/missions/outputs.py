"""The writers of the mission pipeline: a :class:`~refshaper.missions.result.SmoothResult` into a folder, all or
nothing (:func:`refshaper.output.atomic.output_directory`).

``reference.csv`` (:data:`~refshaper.missions.result.REFERENCE_COLUMNS`), ``limits.json`` and ``limits.md`` (the
limits check), ``columns.json``, and as the result has them ``waypoints.csv``, ``closed_loop.csv``; the plots
``path3d.png`` and ``timeseries.png`` (:mod:`refshaper.missions.mission_plots`), the page ``report.html``
(:mod:`refshaper.missions.mission_html`), the reference as a ROS 2 bag (``reference_bag/``,
:mod:`refshaper.missions.rosbag_out`), and the tables in another format (:mod:`refshaper.output.tables`).
"""

from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path

import numpy as np

from ..output.atomic import output_directory
from ..output.tables import convert_tables
from .mission_html import write_mission_html
from .mission_plots import plot_path3d, plot_timeseries
from .model import AXES
from .result import REFERENCE_COLUMNS, SmoothResult
from .rosbag_out import BAG_DIRECTORY, write_smooth_bag

__all__ = ["write_outputs"]


def write_outputs(result: SmoothResult, out: str | os.PathLike, *, force: bool = False, plots: bool = True,
                  html: bool = False, rosbag: bool = False, table_format: str = "csv") -> Path:
    """Write ``result`` into the folder ``out``, all or nothing (module docstring); ``html`` adds ``report.html``,
    ``rosbag`` the reference bag, ``table_format`` ``"parquet"`` turns the tables into Parquet files.

    Raises
    ------
    InputError
        ``out`` exists and is not empty and ``force`` is false.
    """
    with output_directory(out, force=force) as tmp:
        _write_reference(tmp / "reference.csv", result)
        (tmp / "limits.json").write_text(result.limits_check.to_json() + "\n")
        (tmp / "limits.md").write_text(result.limits_check.to_markdown())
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
        columns: dict = {"reference.csv": result.columns, "axes": list(AXES), "units": "s, m, m/s, m/s^2, m/s^3"}
        if result.heading is not None:
            columns["heading_units"] = "rad, rad/s, rad/s^2, rad/s^3 (North = 0, East = pi/2)"
        (tmp / "columns.json").write_text(json.dumps(columns, indent=2) + "\n")
        if rosbag:
            write_smooth_bag(result, tmp / BAG_DIRECTORY)
        if html:
            write_mission_html(tmp / "report.html", result)
        convert_tables(tmp, table_format)
    return Path(out)


def _write_reference(path: Path, r: SmoothResult) -> None:
    data = np.column_stack([r.t, r.chi, r.position, r.velocity, r.acceleration, r.jerk, r.held.astype(float)]
                           + ([r.heading.columns()] if r.heading is not None else []))
    held = len(REFERENCE_COLUMNS) - 1
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(r.columns)
        for row in data:
            w.writerow([f"{v:.6f}" if j == 0 else (str(int(v)) if j == held else f"{v:.9g}")
                        for j, v in enumerate(row)])


def _write_waypoints(path: Path, r: SmoothResult) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["index", "item", "kind", "L", "H", "Z", "speed_in", "hold_s", "chi_arrival_s", "closest_pass_m",
                    "allowance_m"])
        speeds = [math.nan] + list(r.path.leg_speed) if r.path is not None else []
        assert r.mission is not None  # written for a mission only
        for dev, wp, s in zip(r.limits_check.waypoints, r.mission.waypoints, speeds):
            w.writerow([dev.index, dev.item or "", dev.kind, *(f"{v:.4f}" for v in dev.position),
                        "" if math.isnan(s) else f"{s:.4g}", f"{wp.hold:g}", f"{dev.arrival_s:.4f}",
                        f"{dev.deviation_m:.4f}", "" if dev.allowance_m is None else f"{dev.allowance_m:g}"])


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
