"""A mission's heading: read from a plan (param4, CONDITION_YAW), planned in time, shaped within the vehicle's heading
limits the short way across +-pi, written after the reference's columns (issue 20, item 2)."""

import csv
import json
import math
import re

import numpy as np
import pytest

from refshaper import cli
from refshaper.errors import InputError
from refshaper.missions import smooth_mission
from refshaper.missions.model import Mission, Waypoint
from refshaper.missions.plan.heading import HEADING_COLUMNS, HeadingPlan, heading_plan, shape_heading
from refshaper.missions.readers.qgc_plan import parse_plan
from refshaper.missions.readers.wpl import parse_wpl
from refshaper.missions.result import REFERENCE_COLUMNS
from refshaper.vehicles.vehicle import DEFAULT_VEHICLE, Vehicle

HOME = [47.3977, 8.5456, 488.0]


def _item(command, params, n):
    return {"type": "SimpleItem", "command": command, "frame": 3, "doJumpId": n, "autoContinue": True,
            "params": params}


def _plan(*items) -> str:
    body = [_item(c, p, n + 1) for n, (c, p) in enumerate(items)]
    return json.dumps({"fileType": "Plan", "version": 1, "groundStation": "QGroundControl",
                       "mission": {"version": 2, "firmwareType": 12, "vehicleType": 2, "cruiseSpeed": 5,
                                   "hoverSpeed": 5, "plannedHomePosition": HOME, "items": body},
                       "geoFence": {"version": 2, "circles": [], "polygons": []},
                       "rallyPoints": {"version": 2, "points": []}})


def _wp(north_m, east_m, yaw=None, alt=10.0):
    return 16, [0, 0, 0, yaw, HOME[0] + north_m / 111_200.0,
                HOME[1] + east_m / (111_200.0 * math.cos(math.radians(HOME[0]))), alt]


def _headings(mission):
    return [None if w.heading is None else round(math.degrees(w.heading), 6) for w in mission.waypoints]


def test_param4_is_the_heading_and_null_leaves_it_to_the_autopilot():
    m = parse_plan(_plan((22, [0, 0, 0, None, 0, 0, 10]), _wp(20, 0, 90), _wp(20, 20), _wp(0, 20, -135.0),
                         _wp(0, 0, 270)))
    assert m.has_heading
    # start, takeoff climb, then the points: 270 degrees is -90 (wrapped to (-180, 180])
    assert _headings(m) == [None, None, 90.0, None, -135.0, -90.0]


def test_condition_yaw_absolute_and_relative_for_the_next_point():
    m = parse_plan(_plan(_wp(20, 0), (115, [170, 10, 0, 0, 0, 0, 0]), _wp(20, 20),
                         (115, [30, 10, 1, 1, 0, 0, 0]), _wp(0, 20), (115, [90, 10, -1, 1, 0, 0, 0]), _wp(0, 0)))
    # 170; 170 + 30 clockwise = 200 = -160; -160 - 90 counter-clockwise = -250 = 110
    assert _headings(m)[-3:] == [170.0, -160.0, 110.0]
    assert not [s for s in m.skipped if s.command == 115]


def test_a_relative_condition_yaw_with_no_heading_before_is_skipped_and_reported():
    m = parse_plan(_plan(_wp(20, 0), (115, [30, 10, 1, 1, 0, 0, 0]), _wp(20, 20)))
    assert not m.has_heading
    assert [s.reason for s in m.skipped if s.command == 115] == [
        "CONDITION_YAW relative to a heading the mission has not given: no change"]
    m = parse_plan(_plan(_wp(20, 0), _wp(20, 20), (115, [30, 10, 0, 0, 0, 0, 0])))
    assert any("after the last point" in n for n in m.notes) and not m.has_heading


def test_a_wpl_files_param4_is_not_read_but_its_condition_yaw_is():
    lines = ["QGC WPL 110", "0\t1\t0\t16\t0\t0\t0\t0\t47.3977\t8.5456\t488\t1",
             "1\t0\t3\t16\t0\t0\t0\t45\t47.3979\t8.5456\t10\t1",
             "2\t0\t3\t115\t60\t10\t0\t0\t0\t0\t0\t1",
             "3\t0\t3\t16\t0\t0\t0\t0\t47.3979\t8.5459\t10\t1"]
    m = parse_wpl("\n".join(lines) + "\n")
    assert _headings(m) == [None, None, 60.0]


@pytest.mark.parametrize("bad,what", [((16, [0, 0, 0, float("inf"), 47.3979, 8.5456, 10]), "yaw (param4)"),
                                      ((115, [1e9, 10, 0, 0, 0, 0, 0]), "CONDITION_YAW angle")])
def test_an_absurd_heading_is_refused_in_one_line(bad, what):
    text = _plan(_wp(20, 0), bad, _wp(20, 20)).replace("Infinity", "1e999")
    with pytest.raises(InputError, match=re.escape(what)) as e:
        parse_plan(text, source="x.plan")
    assert "\n" not in str(e.value) and str(e.value).startswith("x.plan: item 1: ")


def test_the_plan_steps_to_a_heading_when_chi_reaches_the_waypoint_before():
    m = Mission((Waypoint((0, 10, 0)), Waypoint((30, 10, 0), heading=1.0), Waypoint((30, 10, 30)),
                 Waypoint((0, 10, 30), heading=-2.0)))
    r = smooth_mission(m)
    plan = heading_plan(m, r.path)
    assert plan is not None and r.path is not None
    # before the first heading given: that heading (no turn on the ground); then -2 from chi at waypoint 2
    np.testing.assert_array_equal(plan.t, [0.0, r.path.arrival[2]])
    np.testing.assert_array_equal(plan.heading, [1.0, -2.0])
    assert r.heading is not None
    np.testing.assert_array_equal(r.heading.target, plan.sample(r.t))
    assert abs(r.heading.yaw[-1] - -2.0) < 1e-6 and r.limits_check.extra["heading"]["end_gap_rad"] < 1e-6


def test_the_heading_turns_the_short_way_across_pi_within_its_limits():
    veh = DEFAULT_VEHICLE
    t = np.arange(0.0, 30.0, 0.01)
    h = shape_heading(HeadingPlan(np.array([0.0, 1.0, 12.0]), np.array([3.0, -3.0, 0.5])), t, veh, 0.01)
    turned = np.unwrap(h.yaw)
    k = np.searchsorted(t, 11.99)
    assert abs(turned[k] - (3.0 + (2 * math.pi - 6.0))) < 1e-9  # 3 -> -3 rad is +0.283 rad, not -6 rad
    turn = 2 * math.pi - 6.0  # the tracker's step response overshoots by 0.25 % of it (0.0007 rad) here
    assert turned[:k].min() >= 3.0 - 1e-9 and turned[:k].max() <= 3.0 + 1.01 * turn
    assert abs(turned[-1] - 0.5) < 1e-6  # then -3 -> 0.5 rad down by 2.78 rad, not up by 3.5
    assert np.all((h.yaw > -math.pi) & (h.yaw <= math.pi))
    lim = veh.heading_limits()
    for values, bound in ((h.rate, lim.v_max), (h.accel, lim.accel_max), (h.jerk, lim.jerk_max)):
        assert np.abs(values).max() <= bound * (1 + 1e-9)
    # the second turn (-3 -> 0.5 rad, 2.78 rad the short way) reaches the acceleration limit: the limits bind
    assert np.abs(h.accel).max() > 0.99 * lim.accel_max


def test_the_vehicles_heading_limits_come_from_its_file_and_absurd_ones_are_refused(tmp_path):
    from refshaper.vehicles.vehicle import load_vehicle

    f = tmp_path / "slow_yaw.toml"
    f.write_text('yaw_rate_max = 15.0\nyaw_accel_max = 10.0\n')
    v = load_vehicle(f)
    assert v.heading_limits().v_max == pytest.approx(math.radians(15.0)) and v.heading_limits().wrap_axes == (0,)
    with pytest.raises(InputError, match="yaw_rate_max = 1e\\+06 deg/s is not plausible"):
        Vehicle(yaw_rate_max=1e6)


def test_smooth_writes_the_heading_columns_after_the_reference_and_only_with_a_heading(tmp_path, capsys):
    with_yaw = tmp_path / "yaw.plan"
    with_yaw.write_text(_plan(_wp(20, 0, 90), _wp(20, 20, 180), _wp(0, 20, -170)))
    without = tmp_path / "plain.plan"
    without.write_text(_plan(_wp(20, 0), _wp(20, 20), _wp(0, 20)))
    for plan, cols in ((with_yaw, REFERENCE_COLUMNS + HEADING_COLUMNS), (without, REFERENCE_COLUMNS)):
        out = tmp_path / f"out-{plan.stem}"
        code = cli.main(["smooth", str(plan), "--out", str(out), "--no-plots"])   # in process: the kernels warm
        printed = capsys.readouterr()
        assert code == 0, printed.err
        assert ("heading: rate" in printed.out) == (plan is with_yaw)
        with open(out / "reference.csv") as fh:
            rows = list(csv.reader(fh))
        assert rows[0] == cols and all(len(r) == len(cols) for r in rows)
        assert json.loads((out / "columns.json").read_text())["reference.csv"] == cols
    last = dict(zip(rows[0], rows[-1]))  # noqa: F821 (the plan without a heading was read last)
    assert "yaw" not in last


def test_the_timeseries_plot_draws_the_heading_panel_only_with_a_heading():
    pytest.importorskip("matplotlib")
    from refshaper.missions.mission_plots import plot_timeseries

    m = Mission((Waypoint((0, 10, 0)), Waypoint((30, 10, 0), heading=3.0), Waypoint((30, 10, 30), heading=-3.0)))
    r = smooth_mission(m)
    fig = plot_timeseries(r)
    ax = fig.axes[-1]
    assert len(fig.axes) == 5 and ax.get_ylabel() == "heading (deg from N)"
    asked, drawn = (line.get_ydata() for line in ax.get_lines())
    np.testing.assert_allclose(drawn, np.degrees(np.unwrap(r.heading.yaw)))
    assert np.ptp(drawn) < 17.0  # 3 -> -3 rad drawn as the +16.2 degree turn it is, not a 344 degree jump
    assert abs(asked[-1] - drawn[-1]) < 1e-4
    plain = smooth_mission(Mission((Waypoint((0, 10, 0)), Waypoint((30, 10, 0)))))
    assert len(plot_timeseries(plain).axes) == 4


def test_a_streams_heading_is_held_through_nan_and_shaped_the_short_way():
    from refshaper.missions.inputs import MissionInput
    from refshaper.missions.pipeline import smooth_input

    t = np.arange(0.0, 12.0, 0.05)
    pos = np.column_stack([t, np.full_like(t, 5.0), np.zeros_like(t)])
    yaw = np.where(t < 4.0, 3.0, -3.0)  # across +-pi at 4 s
    yaw[(t > 6.0) & (t < 7.0)] = np.nan  # a gap: the last heading held
    r = smooth_input(MissionInput.from_samples(t, pos, yaw=yaw), dt=0.01)
    h = r.heading
    assert h is not None and r.columns == REFERENCE_COLUMNS + HEADING_COLUMNS
    assert np.isfinite(h.target).all() and np.all(h.target[(r.t > 6.0) & (r.t < 7.0)] == -3.0)
    turned = np.unwrap(h.yaw)
    assert turned.min() >= 3.0 - 1e-9 and abs(turned[-1] - (2 * math.pi - 3.0)) < 1e-6  # +0.283 rad, not -6 rad
    lim = DEFAULT_VEHICLE.heading_limits()
    assert np.abs(h.rate).max() <= lim.v_max * (1 + 1e-9) and np.abs(h.accel).max() <= lim.accel_max * (1 + 1e-9)
    assert r.limits_check.extra["heading"]["end_gap_rad"] < 1e-6
    plain = smooth_input(MissionInput.from_samples(t, pos), dt=0.01)
    assert plain.heading is None and plain.columns == REFERENCE_COLUMNS


@pytest.mark.parametrize("yaw,what", [(np.zeros(3), "one value per sample"), (np.full(5, np.inf), "finite angles")])
def test_a_streams_bad_heading_is_refused_in_one_line(yaw, what):
    from refshaper.missions.inputs import MissionInput

    with pytest.raises(InputError, match=what) as e:
        MissionInput.from_samples(np.arange(5.0), np.zeros((5, 3)), source="s.csv", yaw=yaw)
    assert "\n" not in str(e.value) and str(e.value).startswith("s.csv: ")


def test_a_px4_logs_setpoint_yaw_is_the_streams_heading():
    from conftest import SHARED_DATA

    from refshaper.missions.readers import log_input
    from refshaper.missions.readers.ulog import read_ulog

    logs = read_ulog(SHARED_DATA / "ulog" / "pyulog_sample_px4_events.ulg")
    sp = logs.setpoint
    assert sp is not None and sp.yaw is not None and np.isfinite(sp.yaw).any()
    stream = log_input(logs).stream
    assert stream is not None and stream.yaw is not None
    np.testing.assert_array_equal(stream.yaw, sp.yaw[-len(stream.t):])  # NED yaw is the heading itself
