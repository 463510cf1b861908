"""Bad input of every mission reader and of ``refshaper smooth``: binary garbage, empty, truncated, non-UTF-8, huge and
tiny magnitudes (1e300, 1e-300, subnormals), non-finite values, duplicate or decreasing times, a directory or a missing
file in place of a file. Each is either read (and then smoothed) or refused in one line (an InputError; exit 2 from the
command line, nothing written); never a traceback, never a partial output directory."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from conftest import SHARED_DATA

from refshaper.cli import main
from refshaper.errors import InputError
from refshaper.missions import read_file as load_input
from refshaper.vehicles.vehicle import load_vehicle

DATA = Path(__file__).parent / "data" / "missions"
BOX = (DATA / "px4_MC_mission_box.plan").read_text()
WPL = (DATA / "qgc_MissionPlanner.waypoints").read_text()
ULOG = SHARED_DATA / "ulog" / "pyulog_sample_px4_events.ulg"
SUBNORMAL = 5e-324


def _plan_with(path, value) -> str:
    d = json.loads(BOX)
    node = d
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return json.dumps(d).replace("Infinity", "1e999").replace("NaN", "nan")


def _wpl_with(row: int, col: int, text: str) -> str:
    lines = WPL.splitlines()
    f = lines[row].split("\t")
    f[col] = text
    lines[row] = "\t".join(f)
    return "\n".join(lines) + "\n"


CASES = {
    # name: (bytes or text, True when ``smooth`` must refuse it: its reader, or the smoothing of what was read)
    "garbage.plan": (b"\x00\x9f\x13garbage\xff" * 20, True),
    "garbage.waypoints": (b"\x89PNG\r\n\x1a\n\x00\x00", True),
    "garbage.csv": (bytes(range(256)), True),
    "empty.plan": (b"", True),
    "empty.waypoints": (b"", True),
    "empty.csv": (b"", True),
    "truncated.plan": (BOX[: len(BOX) // 2], True),
    "truncated.waypoints": (WPL[: len(WPL) // 3 + 7], False),  # cut inside a row, or a shorter mission
    "latin1.plan": (BOX.replace("QGroundControl", "QGroundCöntrol").encode("latin-1"), True),
    "latin1.csv": ("x,y,z\n0,0,0\n1,2,3 # ü\n".encode("latin-1"), True),
    "huge_alt.plan": (_plan_with(["mission", "items", 1, "params", 6], 1e300), True),
    "huge_lat.plan": (_plan_with(["mission", "items", 1, "params", 4], 1e300), True),
    "huge_speed.plan": (_plan_with(["mission", "hoverSpeed"], 1e300), False),  # capped by the vehicle
    "tiny_speed.plan": (_plan_with(["mission", "hoverSpeed"], 1e-300), True),  # would take 1e301 s
    "subnormal_speed.plan": (_plan_with(["mission", "hoverSpeed"], SUBNORMAL), True),
    "tiny_coords.plan": (_plan_with(["mission", "items", 1, "params", 4], 1e-300), True),  # 47 degrees away
    "subnormal_hold.plan": (_plan_with(["mission", "items", 1, "params", 0], SUBNORMAL), False),
    "inf_alt.plan": (_plan_with(["mission", "items", 1, "params", 6], float("inf")), True),
    "nan_hover.plan": (_plan_with(["mission", "hoverSpeed"], float("nan")), True),
    "huge.waypoints": (_wpl_with(2, 10, "1e300"), True),
    "tiny.waypoints": (_wpl_with(2, 8, "1e-300"), True),
    "subnormal.waypoints": (_wpl_with(2, 4, "5e-324"), False),  # a hold of 5e-324 s
    "inf.waypoints": (_wpl_with(2, 9, "inf"), True),
    "nan.waypoints": (_wpl_with(2, 9, "nan"), True),
    "huge.csv": ("x,y,z\n0,0,0\n1e300,0,0\n", True),
    "tiny.csv": ("x,y,z\n0,0,0\n1e-300,5e-324,0\n", True),  # one place
    "nonfinite.csv": ("x,y,z\n0,0,0\n1,inf,0\n", True),
    "speed_tiny.csv": ("x,y,z,speed\n0,0,0,\n10,0,0,1e-300\n", True),
    "trajectory_ok.csv": ("t,x,y,z\n0,0,0,0\n0.5,1,0,0\n1.0,2,0,1\n1.5,3,1,1\n", False),
    "trajectory_dup.csv": ("t,x,y,z\n0,0,0,0\n0.5,1,0,0\n0.5,2,0,0\n", True),
    "trajectory_back.csv": ("t,x,y,z\n0,0,0,0\n0.5,1,0,0\n0.4,2,0,0\n", True),
    "trajectory_huge_t.csv": ("t,x,y,z\n0,0,0,0\n1e300,1,0,0\n", True),
    "trajectory_tiny_t.csv": ("t,x,y,z\n0,0,0,0\n1e-300,1,0,0\n2e-300,2,0,0\n", True),
    "trajectory_subnormal_t.csv": ("t,x,y,z\n0,0,0,0\n5e-324,1,0,0\n1e-323,2,0,0\n", True),
    "trajectory_huge_x.csv": ("t,x,y,z\n0,0,0,0\n1,1e300,0,0\n", True),
    "trajectory_nan.csv": ("t,x,y,z\n0,0,0,0\n1,nan,0,0\n", True),
    "trajectory_one_row.csv": ("t,x,y,z\n0,0,0,0\n", True),
    "trajectory_geo.csv": ("t,lat,lon,alt\n0,47,8,10\n1,47.00001,8,10\n2,47.00002,8,11\n", False),
    "trajectory_bad_lat.csv": ("t,lat,lon,alt\n0,47,8,10\n1,91,8,10\n", True),
}


def _write(tmp_path, name, content) -> Path:
    f = tmp_path / name
    f.write_bytes(content if isinstance(content, bytes) else content.encode())
    return f


@pytest.mark.parametrize("name", sorted(CASES))
def test_reader_and_cli(tmp_path, capsys, name):
    content, refused = CASES[name]
    f = _write(tmp_path, name, content)
    try:
        load_input(f)
    except InputError as exc:
        assert "\n" not in str(exc) and name in str(exc)
    out = tmp_path / "out"
    rc = main(["smooth", str(f), "--out", str(out), "--no-plots"])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    if rc == 2:
        assert err.count("\n") == 1 and not out.exists() and not list(tmp_path.glob(".*partial*"))
    else:
        assert rc == 0 and (out / "reference.csv").exists() and (out / "limits.json").exists()
    if refused:
        assert rc == 2


@pytest.mark.parametrize("make", [lambda p: p.mkdir(), lambda p: None], ids=["directory", "missing"])
@pytest.mark.parametrize("name", ["m.plan", "m.waypoints", "m.csv", "m.ulg", "m.txt"])
def test_a_directory_or_a_missing_file(tmp_path, capsys, make, name):
    f = tmp_path / name
    make(f)
    with pytest.raises(InputError, match=name) as exc:
        load_input(f)
    assert "\n" not in str(exc.value)
    assert main(["smooth", str(f), "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err.count("\n") == 1 and not (tmp_path / "o").exists()


def test_truncated_ulog_warns_in_one_line_with_how_much_was_read(tmp_path, capsys):
    if not ULOG.exists():
        pytest.skip("shared ULog not present")
    f = tmp_path / "cut.ulg"
    f.write_bytes(ULOG.read_bytes()[:1_100_000])  # cut during the takeoff
    with pytest.warns(UserWarning, match=r"cut short \(its last message is incomplete at byte 1099993 of 1100000\): "
                                         r"read up to t = 21\.40 s, 109 trajectory_setpoint and 216 vehicle_local_"):
        logs = load_input(f)
    assert logs.truncated and logs.truncated in logs.notes and len(logs.setpoint) == 109
    assert main(["smooth", str(f), "--out", str(tmp_path / "o"), "--no-plots"]) == 0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "warning:" in err and "cut short" in err
    assert load_input(ULOG).truncated is None  # the complete log: no warning


@pytest.mark.parametrize("data", [b"", b"\x00\xff" * 10, b"ULog\x01\x12\x35", b"ULog\x01\x12\x35" + b"\x00" * 5000])
def test_garbage_ulogs(tmp_path, capsys, data):
    f = _write(tmp_path, "x.ulg", data)
    with pytest.raises(InputError):
        load_input(f)
    assert main(["smooth", str(f), "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err.count("\n") == 1 and not (tmp_path / "o").exists()


@pytest.mark.parametrize("text, message", [
    (b"\xff\xfe garbage", "not UTF-8"),
    (b"", None),  # an empty file: every key from the base preset
    (b"accel_max = 1e300", "not plausible"),
    (b"jerk_max = 1e-300", "not plausible"),
    (b"v_max = 5e-324", "not plausible"),
    (b"v_up_max = inf", "finite number"),
    (b"v_down_max = nan", "finite number"),
    (b"v_max = ", "malformed TOML"),
])
def test_vehicle_files(tmp_path, text, message):
    f = _write(tmp_path, "v.toml", text)
    if message is None:
        assert load_vehicle(f).name == "v"
        return
    with pytest.raises(InputError, match=message) as exc:
        load_vehicle(f)
    assert "\n" not in str(exc.value)
    with pytest.raises(InputError, match="is a directory"):
        load_vehicle(tmp_path)
