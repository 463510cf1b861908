"""Real missions in, flyable references out: the mission pipeline, one way.

The stages::

    read_input(path)            readers/: one module per format (.plan, QGC WPL, CSV waypoints, timed CSV, ULog,
                                a ROS bag's topic: read_rosbag)
      -> MissionInput           inputs.py: the one input type (a waypoint Mission or a TimedStream)
      -> plan                   plan/: a mission time-parametrised within the limits (path, corners, S-curve), a
                                stream resampled as a real-time loop sees it
      -> shaper                 shapers.py: the tracking generator (default) or the paper's generator (30)
      -> flight (optional)      flight.py: the reference flown by the vehicle's model
      -> LimitsCheck            limits_check.py: the reference against the vehicle's limits, waypoint by waypoint
      -> SmoothResult           result.py: the one result type (position, velocity, acceleration, jerk)
      -> write_outputs          outputs.py: the files, all or nothing (plots: mission_plots.py, page: mission_html.py)

:func:`smooth_input` (:mod:`.pipeline`) runs it on any input; :func:`smooth_mission`, :func:`smooth_stream`,
:func:`smooth_log` and :func:`smooth_trajectory` on one reader's result. A :class:`Mission` is a local polyline in
the paper's axes (L, H, Z) = (North, Up, East). :func:`replay` compares refshaper's reference with PX4's own
trajectory in a log (:mod:`.px4_replay`).
"""

from __future__ import annotations

from .inputs import MissionInput, TimedStream
from .limits_check import LimitsCheck
from .model import AXES, Mission, Orbit, SkippedItem, Waypoint
from .outputs import write_outputs
from .pipeline import (DEFAULT_DT, smooth_bag, smooth_input, smooth_log, smooth_mission, smooth_stream,
                       smooth_trajectory)
from .px4_replay import Replay, replay
from .readers import load_input, read_file, read_input
from .readers.csv_waypoints import read_csv_waypoints
from .readers.mavlink import MissionItem, build_mission
from .readers.qgc_plan import parse_plan, read_plan
from .readers.rosbag import BagStream, list_topics, read_rosbag
from .readers.trajectory_csv import Trajectory, read_trajectory_csv
from .readers.ulog import LogStreams, read_ulog
from .readers.wpl import read_wpl
from .result import REFERENCE_COLUMNS, SmoothResult
from .shapers import SHAPERS

__all__ = [
    "AXES",
    "Mission",
    "MissionItem",
    "SkippedItem",
    "Waypoint",
    "Replay",
    "replay",
    "Orbit",
    "Trajectory",
    "read_trajectory_csv",
    "smooth_trajectory",
    "build_mission",
    "parse_plan",
    "read_plan",
    "read_wpl",
    "read_csv_waypoints",
    "load_input",
    "read_input",
    "read_file",
    "MissionInput",
    "TimedStream",
    "smooth_input",
    "smooth_mission",
    "smooth_stream",
    "smooth_log",
    "smooth_bag",
    "read_rosbag",
    "list_topics",
    "BagStream",
    "read_ulog",
    "LogStreams",
    "write_outputs",
    "SmoothResult",
    "LimitsCheck",
    "DEFAULT_DT",
    "SHAPERS",
    "REFERENCE_COLUMNS",
]
