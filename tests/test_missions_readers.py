"""Mission readers: the real files of tests/data/missions (copied from /work/shared/data, see LICENSE.md),
the semantics of the MAVLink items, and bad input refused with one-line InputErrors."""

from __future__ import annotations

import json
from pathlib import Path

from conftest import SHARED_DATA

import numpy as np
import pytest

from refshaper.errors import InputError
from refshaper.missions import Mission, Waypoint, parse_plan, read_plan
from refshaper.missions.readers.csv_waypoints import parse_csv_waypoints, read_csv_waypoints
from refshaper.missions.readers.geodetic import to_local
from refshaper.missions import read_file as load_input
from refshaper.missions.readers.wpl import parse_wpl, read_wpl

DATA = Path(__file__).parent / "data" / "missions"
SHARED = SHARED_DATA / "missions"

# (file, number of waypoints including the start at home, number of skipped items) -- counted by hand
# from the files: e.g. the box is start, takeoff climb, takeoff point, 4 waypoints, land (above, ground).
LOADS = {
    "px4_MC_mission_box.plan": (9, 0),
    "mavsdk_qgroundcontrol_sample.plan": (7, 1),  # the camera item 2 (command 2000) is skipped
    "mavsdk_qgroundcontrol_sample_with_survey.plan": (9, 5),  # 8 transect points; 530 + four 206 skipped
    "mavsdk_mission_planner_sample.txt": (6, 0),
    "qgc_MissionPlanner.waypoints": (6, 0),  # home row + 5 waypoints
}
REFUSED = {
    "mavsdk_qgroundcontrol_sample_without_mission.plan": "no 'mission' section",
    "mavsdk_qgroundcontrol_sample_wrong_overall_version.plan": "unsupported plan file version 42",
}


def test_fixture_set_matches_shared_data():
    if not SHARED.is_dir():
        pytest.skip("shared data folder not present")
    assert sorted(p.name for p in SHARED.iterdir()) == sorted(set(LOADS) | set(REFUSED))
    for p in SHARED.iterdir():
        assert (DATA / p.name).read_bytes() == p.read_bytes()


@pytest.mark.parametrize("name", sorted(LOADS))
def test_real_file_loads(name):
    m = load_input(DATA / name)
    n, n_skipped = LOADS[name]
    assert isinstance(m, Mission)
    assert len(m) == n
    assert len(m.skipped) == n_skipped
    assert m.waypoints[0].position == (0.0, 0.0, 0.0)
    assert np.all(np.isfinite(m.positions))


@pytest.mark.parametrize("name", sorted(REFUSED))
def test_real_broken_file_refused(name):
    with pytest.raises(InputError, match=REFUSED[name]) as exc:
        load_input(DATA / name)
    assert "\n" not in str(exc.value) and name in str(exc.value)


def test_box_geometry():
    m = read_plan(DATA / "px4_MC_mission_box.plan")
    p = m.positions
    # takeoff climbs vertically to 5 m, then the waypoints are at 10 m relative to home (frame 3)
    assert p[1].tolist() == [0.0, 5.0, 0.0]
    assert np.allclose(p[3:7, 1], 10.0)
    # the box: ~14.8 m North-South, ~19.1 m East-West (pymap3d about the planned home)
    assert p[4, 0] - p[5, 0] == pytest.approx(14.845, abs=0.01)
    assert p[3, 2] - p[4, 2] == pytest.approx(19.007, abs=0.01)
    assert m.waypoints[-1].kind == "land" and m.waypoints[-1].position[1] == 0.0
    # North is L, East is Z: waypoint 1 is north of home, waypoint 2 west of waypoint 1
    ref = to_local(47.39787292480469, 8.54559326171875, 498.0, (47.397742, 8.545594, 488.0))
    assert np.allclose(p[3], ref)


def test_survey_expanded_from_items():
    m = read_plan(DATA / "mavsdk_qgroundcontrol_sample_with_survey.plan")
    survey = [w for w in m.waypoints if w.item and w.item.startswith("1.")]
    assert len(survey) == 8 and all(w.position[1] == 50.0 for w in survey)
    assert {s.command for s in m.skipped} == {530, 206}


def _plan(name="px4_MC_mission_box.plan") -> dict:
    return json.loads((DATA / name).read_text())


def _pt(cmd, lat, lon, alt, frame=3, p1=0):
    return {"type": "SimpleItem", "command": cmd, "frame": frame, "autoContinue": True,
            "params": [p1, 0, 0, None, lat, lon, alt]}


def test_survey_without_items_is_refused_its_display_points_are_not_flown():
    # before 0.2.0 a survey without Items was flown through its VisualTransectPoints: those are the points QGC
    # draws, not the items it uploads, and QGC's and MAVSDK's importers refuse such a survey
    d = _plan("mavsdk_qgroundcontrol_sample_with_survey.plan")
    del d["mission"]["items"][1]["TransectStyleComplexItem"]["Items"]
    with pytest.raises(InputError, match=r"item 1 \(survey\): has no TransectStyleComplexItem.Items"):
        parse_plan(json.dumps(d), source="x.plan")
    m = read_plan(DATA / "mavsdk_qgroundcontrol_sample_with_survey.plan")
    (label, pts), = m.display  # kept for plots
    assert "item 1" in label and len(pts) == 8


def test_structure_scan_refused():
    d = _plan("mavsdk_qgroundcontrol_sample_with_survey.plan")
    d["mission"]["items"][1]["complexItemType"] = "StructureScan"
    with pytest.raises(InputError, match=r"item 1: complex item \"StructureScan\""):
        parse_plan(json.dumps(d), source="x.plan")


def test_zero_latlon_means_here_and_change_speed():
    d = _plan()
    home = d["mission"]["plannedHomePosition"]
    d["mission"]["items"] = [
        _pt(22, 0, 0, 20),  # takeoff "here"
        {"type": "SimpleItem", "command": 178, "frame": 2, "params": [1, 3.0, -1, 0, 0, 0, 0]},
        _pt(16, home[0] + 1e-4, home[1], 20),
        _pt(16, 0, 0, 30),  # "here", climb only
        _pt(20, 0, 0, 0, frame=2),
    ]
    m = parse_plan(json.dumps(d))
    p = m.positions
    assert p[1].tolist() == [0.0, 20.0, 0.0]  # not 0N 0E
    assert p[3][[0, 2]].tolist() == p[2][[0, 2]].tolist() and p[3][1] == 30.0
    assert [w.speed for w in m.waypoints] == [None, None, 3.0, 3.0, 3.0, 3.0]
    assert p[-1].tolist() == [0.0, 0.0, 0.0] and p[-2].tolist() == [0.0, 30.0, 0.0]  # RTL: home, then down


def test_amsl_and_terrain_frames():
    d = _plan()
    home = d["mission"]["plannedHomePosition"]
    d["mission"]["items"] = [_pt(16, home[0] + 1e-4, home[1], home[2] + 25, frame=0),
                             _pt(16, home[0] + 2e-4, home[1], 25, frame=10)]
    m = parse_plan(json.dumps(d))
    assert m.positions[1, 1] == pytest.approx(25.0, abs=0.01)
    assert m.positions[2, 1] == 25.0
    assert any("terrain" in n for n in m.notes)


def test_hold_time_and_items_without_position():
    d = _plan()
    home = d["mission"]["plannedHomePosition"]
    d["mission"]["items"] = [_pt(16, home[0] + 1e-4, home[1], 10, p1=4.5), _pt(203, 0, 0, 0, frame=2),
                             _pt(19, home[0] + 2e-4, home[1], 10, p1=3), _pt(17, home[0], home[1], 10),
                             _pt(16, home[0] + 3e-4, home[1], 10)]
    m = parse_plan(json.dumps(d))
    assert [w.hold for w in m.waypoints] == [0.0, 4.5, 3.0, 0.0]
    assert [s.item for s in m.skipped] == ["1", "4"]  # a camera (no position), after LOITER_UNLIM (never reached)


def _mutate(path, value):
    d = _plan()
    node = d
    for k in path[:-1]:
        node = node[k]
    if value is _DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return json.dumps(d)


_DELETE = object()
BAD_PLANS = [
    ("{not json", "malformed JSON at line 1"),
    ("[1, 2]", "not an object"),
    ('{"fileType": "Fence", "version": 1}', "fileType"),
    (_mutate(["version"], 2), "plan file version 2"),
    (_mutate(["mission", "version"], 1), "mission section version 1"),
    (_mutate(["mission", "items"], _DELETE), "no 'items'"),
    (_mutate(["mission", "items"], []), "mission is empty"),
    (_mutate(["mission", "plannedHomePosition"], _DELETE), "plannedHomePosition"),
    (_mutate(["mission", "plannedHomePosition"], [0, 0, 0]), "0N 0E"),
    (_mutate(["mission", "plannedHomePosition"], [91, 0, 0]), "out of range"),
    (_mutate(["mission", "items", 2, "params", 4], float("nan")), "item 2: param5 is NaN"),
    (_mutate(["mission", "items", 2, "params", 5], float("inf")), "item 2: NAV_WAYPOINT latitude/longitude is infinite"),
    (_mutate(["mission", "items", 2, "params", 6], "ten"), "item 2: param7 must be a number"),
    (_mutate(["mission", "items", 2, "params"], [0, 0]), "item 2: 'params' must have 7 values"),
    (_mutate(["mission", "items", 2, "command"], _DELETE), "item 2 has no 'command'"),
    (_mutate(["mission", "items", 2, "type"], "Weird"), "item 2 has unknown type"),
    (_mutate(["mission", "items", 2, "frame"], 1), "item 2: NAV_WAYPOINT uses MAV_FRAME 1"),
    (_mutate(["mission", "items", 2, "params", 4], 12.0), "item 2: waypoint .* absurdly far"),
    (_mutate(["mission", "items", 2, "params", 4], 47.39787292480469 + 5), "item 2: waypoint .* absurdly far"),
    (_mutate(["mission", "items", 2, "command"], 177), "item 2: DO_JUMP"),
    (_mutate(["mission", "items"], [_pt(2000, 0, 0, 0, frame=2)]), "no item with a position"),
]


@pytest.mark.parametrize("text,message", BAD_PLANS)
def test_bad_plan_refused_with_one_line(text, message):
    with pytest.raises(InputError, match=message) as exc:
        parse_plan(text, source="bad.plan")
    assert str(exc.value).startswith("bad.plan") and "\n" not in str(exc.value)


def test_consecutive_items_at_one_position_are_a_hold():
    # PX4 and ArduPilot fly a plan whose consecutive items share a position (a waypoint repeated, a loiter above the
    # take-off point): a zero-length leg is a hold, not an error (refused before 0.2.0)
    d = _plan()
    d["mission"]["items"][2]["params"][4:6] = d["mission"]["items"][1]["params"][4:6]
    d["mission"]["items"][2]["params"][0] = 3.0  # hold 3 s
    m = parse_plan(json.dumps(d), source="dup.plan")
    assert len(m) == 8 and m.waypoints[3].hold == 3.0 and m.waypoints[3].item == "1"
    assert any("item 2: at the same position as item 1: a hold of 3 s" in n for n in m.notes)
    text = "\n".join(_WPL_OK[:3]) + "\n2\t0\t3\t16\t0\t0\t0\t0\t47.661298\t-122.103274\t100\t1"
    assert len(parse_wpl(text)) == 2  # start and one place (the home row is not flown)
    m = parse_csv_waypoints("x,y,z\n0,0,0\n1,2,3\n1,2,3\n")
    assert len(m) == 2 and any("same position" in n for n in m.notes)


def test_single_waypoint_refused():
    with pytest.raises(InputError, match="single place"):
        Mission((Waypoint((0, 0, 0)),), source="x")
    with pytest.raises(InputError, match="no waypoint"):
        Mission((), source="x")


def test_file_too_large_and_missing(tmp_path):
    big = tmp_path / "big.plan"
    with open(big, "wb") as fh:
        fh.truncate(17 * 1024 * 1024)  # sparse: no disk cost
    with pytest.raises(InputError, match="too large to be a mission"):
        read_plan(big)
    with pytest.raises(InputError, match="cannot read"):
        read_plan(tmp_path / "absent.plan")
    (tmp_path / "bin.plan").write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(InputError, match="not a text mission"):
        read_plan(tmp_path / "bin.plan")


# ------------------------------------------------------------------------------------------ WPL
def test_wpl_home_row_and_frames():
    m = read_wpl(DATA / "qgc_MissionPlanner.waypoints")
    assert m.home == (47.660459, -122.103167, 5.21)
    assert np.allclose(m.positions[1:, 1], 100.0)  # frame 3: relative to home
    m2 = read_wpl(DATA / "mavsdk_mission_planner_sample.txt")
    assert any("no home row" in n for n in m2.notes)
    assert m2.positions[1].tolist() == pytest.approx([0.0, 15.0, 0.0], abs=1e-6)
    assert m2.waypoints[-1].kind == "rtl" and m2.positions[-1].tolist() == [0.0, 0.0, 0.0]


_WPL_OK = (DATA / "qgc_MissionPlanner.waypoints").read_text().splitlines()
BAD_WPL = [
    ("", "empty file"),
    ("QGC WPL 120\n" + "\n".join(_WPL_OK[1:]), "unsupported WPL version '120'"),
    ("hello\n", "not a QGC WPL mission"),
    ("QGC WPL 110\n", "mission is empty"),
    ("\n".join(_WPL_OK[:2]), "only a home row"),
    ("\n".join(_WPL_OK[:3]) + "\n3\t0\t3\t16\t0\t0\t0\t0\t47.6\t-122.1\t100\t1", "line 4: item index 3 out of order"),
    ("\n".join(_WPL_OK[:2]) + "\n1\t0\t3\t16\t0\t0\t0\t0\t47.6\t-122.1\t100", "line 3: expected 12 fields"),
    ("\n".join(_WPL_OK[:2]) + "\n1\t0\t3\t16\t0\t0\t0\t0\tabc\t-122.1\t100\t1", "line 3: field 'abc' is not a number"),
    ("\n".join(_WPL_OK[:2]) + "\n1\t0\t3\t16\t0\t0\t0\t0\tnan\t-122.1\t100\t1", "line 3: item 1: param5 is not finite"),
    ("\n".join(_WPL_OK[:2]) + "\n1\t0\t3\t16\t0\t0\t0\t0\t47.661298\t-12.103274\t100\t1", "item 1: waypoint .* absurdly far"),
]


@pytest.mark.parametrize("text,message", BAD_WPL)
def test_bad_wpl_refused(text, message):
    with pytest.raises(InputError, match=message) as exc:
        parse_wpl(text, source="bad.waypoints")
    assert "\n" not in str(exc.value)


# ------------------------------------------------------------------------------------------ CSV
def test_csv_local_enu_mapping_and_speed():
    m = parse_csv_waypoints("x,y,z,speed\n0,0,0,\n10,0,5,2.5\n10,20,5,\n")
    # x East -> Z, y North -> L, z Up -> H
    assert m.positions.tolist() == [[0, 0, 0], [0, 5, 10], [20, 5, 10]]
    assert [w.speed for w in m.waypoints] == [None, 2.5, None]


def test_csv_geodetic(tmp_path):
    f = tmp_path / "w.csv"
    f.write_text("lat,lon,alt\n47.0,8.0,10\n47.001,8.0,10\n")
    m = read_csv_waypoints(f)
    assert m.positions[0].tolist() == pytest.approx([0.0, 10.0, 0.0], abs=1e-6)
    assert m.positions[1, 0] == pytest.approx(111.2, abs=0.2)


BAD_CSV = [
    ("", "empty CSV"),
    ("a,b,c\n1,2,3\n", "header"),
    ("x,y,z\n", "no waypoint rows"),
    ("x,y,z\n1,2,3\n", "single place"),
    ("x,y,z\n1,2,3\n1,2,3\n", "single place"),
    ("x,y,z\n1,2,3\n1,nan,3\n", "line 3: column y is not finite"),
    ("x,y,z\n1,2,3\n1,2\n", "line 3: expected 3 values"),
    ("x,y,z\n1,2,3\n1,two,3\n", "line 3: column y = 'two' is not a number"),
    ("x,y,z,speed\n1,2,3,\n4,5,6,-1\n", "line 3: speed"),
    ("x,y,z\n0,0,0\n1e9,0,0\n", "line 3: waypoint .* absurdly far"),
    ("lat,lon,alt\n47,8,0\n95,8,0\n", "line 3: latitude 95"),
]


@pytest.mark.parametrize("text,message", BAD_CSV)
def test_bad_csv_refused(text, message):
    with pytest.raises(InputError, match=message) as exc:
        parse_csv_waypoints(text, source="bad.csv")
    assert "\n" not in str(exc.value)


def test_unknown_format(tmp_path):
    f = tmp_path / "mission.xyz"
    f.write_text("hello")
    with pytest.raises(InputError, match="unknown input format"):
        load_input(f)
