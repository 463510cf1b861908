"""The mission pipeline, the limits report, the vehicle file, the ULog streams and ``refshaper smooth``."""

from __future__ import annotations

import json
from pathlib import Path

from conftest import SHARED_DATA

import numpy as np
import pytest

from refshaper.cli import main
from refshaper.errors import BoundsError, InputError
from refshaper.missions import Mission, Waypoint, read_plan
from refshaper.missions.limits_check import distance_to_path, settle_time
from refshaper.missions import REFERENCE_COLUMNS, read_file as load_input, smooth_mission, write_outputs
from refshaper.missions.plan import time_parametrise
from refshaper.vehicles.vehicle import DEFAULT_VEHICLE, PRESETS, Vehicle, load_vehicle

DATA = Path(__file__).parent / "data" / "missions"
BOX = DATA / "px4_MC_mission_box.plan"
ULOG = SHARED_DATA / "ulog" / "pyulog_sample_px4_events.ulg"


# ------------------------------------------------------------------------------------------ timing
def test_time_parametrisation_per_leg_speed_and_x2():
    m = Mission((Waypoint((0, 0, 0)), Waypoint((0, 10, 0), speed=2.0), Waypoint((30, 10, 40), hold=1.5),
                 Waypoint((30, 10, 0), speed=8.0)), default_speed=5.0)
    tp = time_parametrise(m, default_speed=1.0, ref_speed_cap=6.0)
    # 10 m at 2 m/s, 50 m at the mission default 5 m/s, 1.5 s hold, 40 m asked at 8 m/s capped to 6 m/s
    assert tp.arrival.tolist() == pytest.approx([0.0, 5.0, 15.0, 15.0 + 1.5 + 40 / 6])
    assert tp.slowed == (3,)
    assert tp.ref_speed_max == pytest.approx(6.0)  # the largest component: the capped East leg
    assert tp.leg_velocity[1].tolist() == pytest.approx([3.0, 0.0, 4.0])
    t = np.array([2.5, 15.5, 100.0])
    assert np.allclose(tp.sample(t), [[0, 5, 0], [30, 10, 40], [30, 10, 0]])
    assert np.allclose(tp.velocity(t), [[0, 2, 0], [0, 0, 0], [0, 0, 0]])
    tp2 = time_parametrise(m, default_speed=1.0, ref_speed_cap=6.0, speed=1.0)  # --speed overrides all
    assert tp2.leg_speed.tolist() == [1.0, 1.0, 1.0]


# ------------------------------------------------------------------------------------------ report
def test_distance_and_settle_helpers():
    path = np.array([[0.0, 0, 0], [10, 0, 0], [10, 10, 0]])
    assert distance_to_path([[5, 3, 0], [12, 5, 0], [-1, 0, 0]], path).tolist() == pytest.approx([3, 2, 1])
    t = np.arange(5.0)
    x1 = np.array([[0.0], [0.5], [0.99], [1.0], [1.0]])
    x2 = np.array([[1.0], [1.0], [0.0], [0.0], [0.0]])
    assert settle_time(t, x1, x2, [1.0]) == 2.0
    assert settle_time(t, x1[:, :] * 0, x2, [1.0]) is None


# ------------------------------------------------------------------------------------------ pipeline
@pytest.fixture(scope="module")
def box_result():
    return smooth_mission(read_plan(BOX))


def test_box_within_the_limits_by_default(box_result):
    # 0.2.0: the default is the tracking generator on PX4's default multicopter (v 12, a 3, j 4, climb 3, sink 1.5)
    r, rep = box_result, box_result.limits_check
    assert r.shaper == "tracker" and r.vehicle.name == "px4-multicopter" and r.gains is None
    assert rep.speed_ok and rep.accel_ok and rep.jerk_ok
    lo, hi, _, _ = r.limits.per_axis(3)
    assert np.all(r.velocity <= hi * (1 + 1e-9)) and np.all(r.velocity >= lo * (1 + 1e-9))
    assert np.abs(r.acceleration).max() <= 3.0 * (1 + 1e-9) and np.abs(r.jerk).max() <= 4.0 * (1 + 1e-9)
    assert r.velocity[:, 1].min() == pytest.approx(-1.5, rel=1e-6)  # the landing descent at the vertical limit
    assert 2.5 < r.velocity[:, 1].max() <= 3.0 * (1 + 1e-9)         # the 5 m takeoff climb: too short to reach 3 m/s
    # the smoothed path ends on the landing point and passes every corner inside its acceptance radius (2 m)
    assert np.abs(r.position[-1] - r.mission.positions[-1]).max() < 0.05
    assert all(w.within for w in rep.waypoints) and 0.2 < rep.max_corner_deviation_m < 2.0
    assert rep.time_to_complete_s > rep.polyline_duration_s
    # x2 and dx2 are the derivatives of x1: trapezoidal increments over each 0.01 s sample interval match
    dt = r.t[1] - r.t[0]
    assert np.abs(np.diff(r.position, axis=0) / dt - 0.5 * (r.velocity[:-1] + r.velocity[1:])).max() < 0.01
    assert np.abs(np.diff(r.velocity, axis=0) / dt - 0.5 * (r.acceleration[:-1] + r.acceleration[1:])).max() < 0.02


def test_box_with_the_paper_generator_on_the_0_1_vehicle():
    # --shaper paper with refshaper 0.1's default vehicle: the generator (30) within its own a-priori bounds
    r = smooth_mission(read_plan(BOX), vehicle=PRESETS["refshaper-0.1"], shaper="paper")
    b, g, rep = r.bounds, r.gains, r.limits_check
    assert rep.speed_ok and rep.accel_ok
    assert np.abs(r.velocity).max() <= g.speed_bound() <= b.v_max
    assert np.abs(r.acceleration).max() <= g.accel_bound() <= b.accel_max
    assert np.abs(r.position[-1] - r.mission.positions[-1]).max() < 0.05
    assert rep.time_to_complete_s > rep.reference_duration_s


def test_the_paper_generator_under_the_px4_limits_is_sluggish():
    # the paper's bounds derived from PX4's limits (U = a/3g, U_bar = sqrt 3 j/g): within them, but slow and wide
    r = smooth_mission(read_plan(BOX), shaper="paper")
    assert r.bounds.overload_max == pytest.approx(3.0 / (3 * 9.8)) and r.limits_check.speed_ok and r.limits_check.accel_ok
    assert any("derived from the limits" in n for n in r.limits_check.notes)
    fast = smooth_mission(read_plan(BOX))
    assert r.limits_check.max_corner_deviation_m > 3 * fast.limits_check.max_corner_deviation_m
    assert r.limits_check.time_to_complete_s > 1.5 * fast.limits_check.time_to_complete_s


def test_limits_from_options_and_refusal():
    m = read_plan(BOX)
    slow = smooth_mission(m, vehicle=PRESETS["refshaper-0.1"], shaper="paper", speed=2.0, overload=1.5,
                          overload_rate=300.0)
    assert slow.bounds.ref_speed_max == pytest.approx(2.0)
    assert slow.bounds.overload_max == 1.5 and slow.bounds.overload_rate_max == 300.0
    assert slow.limits_check.polyline_duration_s == pytest.approx(2.5 * 16.83, abs=0.1)
    with pytest.raises(BoundsError, match=r"\(33\) has no solution"):
        smooth_mission(m, vehicle=PRESETS["refshaper-0.1"], shaper="paper", overload_rate=0.1)
    with pytest.raises(InputError, match="speed must be > 0"):
        smooth_mission(m, speed=-1.0)
    with pytest.raises(InputError, match="with --shaper paper"):
        smooth_mission(m, overload=1.5)
    with pytest.raises(InputError, match="unknown shaper"):
        smooth_mission(m, shaper="ruckig")


def test_vehicle_file(tmp_path):
    f = tmp_path / "v.toml"
    f.write_text('name = "slow quad"\nv_max = 8\nref_speed_max = 3.0\n')
    v = load_vehicle(f)
    assert (v.name, v.v_max, v.ref_speed_max, v.accel_max) == ("slow quad", 8.0, 3.0, DEFAULT_VEHICLE.accel_max)
    r = smooth_mission(read_plan(BOX), vehicle=v)
    assert np.abs(r.path.leg_velocity).max() <= 3.0 * (1 + 1e-12) and r.path.slowed and r.limits_check.all_within
    for text, msg in [("v_max = [", "malformed TOML"), ("speed = 3", "unknown vehicle key"),
                      ('v_max = "fast"', "must be a finite number"), ("ref_speed_max = 13",
                       r"ref_speed_max = 13 must be below v_max = 12 \(v_max comes from the base"),
                      ('base = "x-wing"', "unknown vehicle 'x-wing'"), ("kind = 3", "must be a string")]:
        f.write_text(text)
        with pytest.raises(InputError, match=msg):
            load_vehicle(f)
    with pytest.raises(InputError, match="must be > 0"):
        Vehicle(v_max=-1.0)


# ------------------------------------------------------------------------------------------ outputs / CLI
def test_write_outputs_all_or_nothing(tmp_path, box_result):
    out = write_outputs(box_result, tmp_path / "res", plots=False)
    header = (out / "reference.csv").read_text().splitlines()[0].split(",")
    assert header == REFERENCE_COLUMNS
    rows = np.loadtxt(out / "reference.csv", delimiter=",", skiprows=1)
    assert rows.shape == (box_result.limits_check.n_samples, len(REFERENCE_COLUMNS))
    assert np.allclose(rows[:, 4:7], box_result.position, atol=1e-6)
    rep = json.loads((out / "limits.json").read_text())
    assert rep["worst_speed_inf"] == pytest.approx(box_result.limits_check.worst_speed_inf)
    with pytest.raises(InputError, match="not empty"):
        write_outputs(box_result, out, plots=False)


def test_cli_smooth_alone_writes_everything(tmp_path, capsys):
    out = tmp_path / "box"
    assert main(["smooth", str(BOX), "--out", str(out)]) == 0
    names = {p.name for p in out.iterdir()}
    assert {"reference.csv", "limits.json", "limits.md", "waypoints.csv", "path3d.png", "timeseries.png"} <= names
    assert (out / "path3d.png").read_bytes()[:4] == b"\x89PNG"
    before = (out / "reference.csv").read_bytes()
    assert main(["smooth", str(BOX), "--out", str(out), "--speed", "2"]) == 2  # no --force: untouched
    assert "--force" in capsys.readouterr().err
    assert (out / "reference.csv").read_bytes() == before
    assert main(["smooth", str(BOX), "--out", str(out), "--speed", "2", "--force", "--no-plots"]) == 0
    assert (out / "reference.csv").read_bytes() != before


@pytest.mark.parametrize("name", ["mavsdk_qgroundcontrol_sample_without_mission.plan",
                                  "mavsdk_qgroundcontrol_sample_wrong_overall_version.plan"])
def test_cli_bad_input_one_line_exit_2_no_output(tmp_path, capsys, name):
    out = tmp_path / "o"
    assert main(["smooth", str(DATA / name), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and name in err
    assert not out.exists() and not any(tmp_path.iterdir())


def test_cli_bad_vehicle_and_bounds(tmp_path, capsys):
    assert main(["smooth", str(BOX), "--out", str(tmp_path / "a"), "--overload-rate", "0.1", "--shaper", "paper",
                 "--vehicle", "refshaper-0.1"]) == 2
    assert "(33)" in capsys.readouterr().err
    assert main(["smooth", str(BOX), "--out", str(tmp_path / "b"), "--vehicle", str(tmp_path / "none.toml")]) == 2
    assert main(["smooth", str(BOX), "--out", str(tmp_path / "c"), "--overload", "2"]) == 2
    assert "with --shaper paper" in capsys.readouterr().err
    assert main(["smooth", str(BOX), "--out", str(tmp_path / "d"), "--vehicle", "x-wing"]) == 2
    assert "unknown vehicle 'x-wing'" in capsys.readouterr().err
    assert not any((tmp_path / n).exists() for n in "abcd")


# ------------------------------------------------------------------------------------------ ULog
@pytest.fixture(scope="module")
def logs():
    if not ULOG.exists():
        pytest.skip("shared ULog not present")
    return load_input(ULOG)


def test_ulog_streams(logs):
    sp, lp = logs.setpoint, logs.local_position
    assert (len(sp), len(lp)) == (157, 313)
    assert np.all(np.diff(sp.t) > 0) and np.all(np.diff(lp.t) > 0)
    # takeoff: velocity-controlled setpoints first (NaN position), then positions; up is positive H
    assert np.isnan(sp.position[:50]).all() and np.isfinite(sp.position[50:]).all()
    assert np.nanmax(lp.position[:, 1]) > 2.0  # PX4 z is down: the climb shows as positive H
    assert sp.velocity[10, 1] == pytest.approx(-0.7, abs=0.01)  # setpoint vz = +0.7 (down) during the start


def test_ulog_smooth(logs, tmp_path):
    from refshaper.missions import smooth_log

    r = smooth_log(logs)
    rep = r.limits_check
    assert rep.speed_ok and rep.accel_ok
    assert rep.extra["velocity_vs_logged"]["rms"] < 0.5
    assert main(["smooth", str(ULOG), "--out", str(tmp_path / "u"), "--no-plots"]) == 0


def test_ulog_truncated_and_broken(tmp_path):
    if not ULOG.exists():
        pytest.skip("shared ULog not present")
    from refshaper.missions.readers.ulog import read_ulog

    data = ULOG.read_bytes()
    f = tmp_path / "t.ulg"
    f.write_bytes(data[:5000])
    with pytest.raises(InputError, match="neither trajectory_setpoint nor"):
        read_ulog(f)
    f.write_bytes(data[:400_000])  # cut mid-flight: what is there is read
    part = read_ulog(f)
    assert 0 < len(part.setpoint) < 157
    f.write_bytes(b"NOTULOG" + data[7:2000])
    with pytest.raises(InputError, match="not a ULog"):
        read_ulog(f)


# ------------------------------------------------------------------------------------------ timed CSV trajectories
def test_a_timed_csv_trajectory_is_smoothed_as_a_stream(tmp_path):
    from refshaper.missions import Trajectory, read_trajectory_csv

    t = np.arange(0.0, 20.0, 0.05)
    rows = np.column_stack([t, 10 * np.sin(0.3 * t), 10 * np.cos(0.3 * t) - 10, 0.2 * t, np.ones_like(t)])
    f = tmp_path / "traj.csv"
    np.savetxt(f, rows, delimiter=",", header="t,x,y,z,yaw", comments="")
    traj = load_input(f)
    assert isinstance(traj, Trajectory) and len(traj) == t.size and any("yaw ignored" in n for n in traj.notes)
    # x East -> Z, y North -> L, z Up -> H
    assert traj.position[10].tolist() == pytest.approx([rows[10, 2], rows[10, 3], rows[10, 1]])
    assert read_trajectory_csv(f).t.tolist() == pytest.approx(t.tolist())
    out = tmp_path / "o"
    assert main(["smooth", str(f), "--out", str(out), "--no-plots"]) == 0
    rep = json.loads((out / "limits.json").read_text())
    assert rep["speed_ok"] and rep["accel_ok"] and rep["jerk_ok"]
    ref = np.loadtxt(out / "reference.csv", delimiter=",", skiprows=1)
    settled = (ref[:, 0] > 7.0) & (ref[:, 0] < 19.0)  # after the start from rest, before the sudden stop at the end,
    # within the 20 Hz staircase of the held samples (steps of 3 m/s x 0.05 s = 0.15 m). The start from rest: the
    # default (the bank) is within 0.12 m from 6.5 s on (0.16 at 6.05 s, its band rule slower while the staircase
    # reads as noise); the fading predictor within 0.10 m from 5.5 s on
    assert np.linalg.norm(ref[settled, 4:7] - ref[settled, 1:4], axis=1).max() < 0.15
    assert main(["smooth", str(f), "--out", str(tmp_path / "p"), "--speed", "3"]) == 2
