"""Bags through ``refshaper smooth`` and ``compare --input`` (every format, every message type), the reference back
as a bag (a round trip whose poses equal ``reference.csv``), the bag-driven loop of ``examples/ros2_node.py``."""

from __future__ import annotations

import csv
import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rosbags")

from rosbag_samples import FORMATS, TYPES, bag_path, circle, write_bag  # noqa: E402

from refshaper.cli import main  # noqa: E402
from refshaper.missions.readers.ros_frames import heading_of_yaw  # noqa: E402
from refshaper.compare.scenarios import BagInput, build  # noqa: E402
from refshaper.missions.readers.rosbag import read_rosbag  # noqa: E402

POSE = "geometry_msgs/msg/PoseStamped"
FAST = ["--no-plots", "--no-html", "--dt", "0.05"]
EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "ros2_node.py"


def _run(argv, capsys):
    code = main([str(a) for a in argv])
    return code, capsys.readouterr()


def _reference(out: Path) -> tuple[np.ndarray, dict]:
    with open(out / "reference.csv") as fh:
        rows = list(csv.reader(fh))
    data = np.array(rows[1:], dtype=float)
    return data, {name: j for j, name in enumerate(rows[0])}


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("msgtype", TYPES)
def test_smooth_reads_every_format_and_type(tmp_path, capsys, fmt, msgtype):
    st, pos, yaw = circle(n=60)
    bag = write_bag(bag_path(tmp_path, fmt), fmt, msgtype, st, pos, yaws=yaw,
                    body_velocities=np.tile([0.9, 0.0, 0.05], (60, 1)))
    code, io = _run(["smooth", bag, "--topic", "/pose", "--out", tmp_path / "out", *FAST], capsys)
    assert code == 0, io.err
    data, col = _reference(tmp_path / "out")
    # the plan of a stream is the input held every dt: its first row is the first position, in (L, H, Z)
    np.testing.assert_allclose(data[0, [col["chi_L"], col["chi_H"], col["chi_Z"]]], pos[0, [1, 2, 0]], atol=1e-8)
    rep = json.loads((tmp_path / "out" / "limits.json").read_text())
    assert rep["speed_ok"] and rep["accel_ok"] and rep["jerk_ok"]
    assert ("velocity_vs_logged" in json.dumps(rep)) == msgtype.endswith("Odometry")


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("msgtype", TYPES)
def test_compare_reads_every_format_and_type(tmp_path, fmt, msgtype):
    st, pos, yaw = circle(n=60)
    bag = write_bag(bag_path(tmp_path, fmt), fmt, msgtype, st, pos, yaws=yaw,
                    body_velocities=np.tile([0.9, 0.0, 0.05], (60, 1)))
    (sc,), _ = build("input", input_path=BagInput(str(bag), "/pose"))
    np.testing.assert_array_equal(sc.signal, pos)  # the record's x, y, z: the frame's ENU axes, z up
    np.testing.assert_allclose(sc.t, (st - st[0]) / 1e9, atol=1e-12)
    if msgtype.endswith("Odometry"):  # the twist, rotated into the frame, is the truth's velocity
        np.testing.assert_allclose(sc.dx[:, 2], 0.05, atol=1e-12)
        np.testing.assert_allclose(np.hypot(sc.dx[:, 0], sc.dx[:, 1]), 0.9, atol=1e-12)


@pytest.mark.parametrize("fmt", FORMATS)
def test_compare_command_on_a_bag_writes_the_methods_bag(tmp_path, capsys, fmt):
    st, pos, yaw = circle(n=60)
    bag = write_bag(bag_path(tmp_path, fmt), fmt, "nav_msgs/msg/Odometry", st, pos, yaws=yaw, frame_id="odom",
                    body_velocities=np.tile([0.9, 0.0, 0.05], (60, 1)))  # the circle's own velocity, in the body
    out = tmp_path / "out"
    code, io = _run(["compare", "--input", bag, "--topic", "/pose", "--methods", "tracker", "--budget", "1", "--seeds",
                     "1", "--workers", "1", "--quiet", "--no-plots", "--no-html", "--rosbag-out", "--out", out], capsys)
    assert code == 0, io.err
    assert "--topic /pose" in (out / "results.md").read_text()
    ref = read_rosbag(out / "reference_bag", topic="/refshaper/reference/pose")
    assert ref.stamp0_ns == st[0] and ref.frame_id == "odom" and len(ref) == 60
    np.testing.assert_allclose(ref.t, (st - st[0]) / 1e9, atol=1e-9)  # stamped like the input
    np.testing.assert_allclose(ref.yaw, yaw, atol=1e-12)
    assert np.abs(ref.enu() - pos).max() < 1.0  # the tracker's estimate of the record


def test_round_trip_bag_smooth_bag(tmp_path, capsys):
    st, pos, yaw = circle(n=100)
    bag = write_bag(tmp_path / "in", "mcap", POSE, st, pos, yaws=yaw, frame_id="odom")
    out = tmp_path / "out"
    code, io = _run(["smooth", bag, "--out", out, "--rosbag-out", *FAST], capsys)
    assert code == 0, io.err
    data, col = _reference(out)
    ref = read_rosbag(out / "reference_bag", topic="/refshaper/reference/pose")
    assert ref.frame_id == "odom" and ref.stamp0_ns == st[0] and len(ref) == len(data)
    # poses equal reference.csv (which prints 9 significant digits), in the frame's ENU axes
    want = data[:, [col["x_Z"], col["x_L"], col["x_H"]]]
    np.testing.assert_allclose(ref.enu(), want, rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(ref.t, data[:, col["t"]], atol=1e-6)
    # the yaw is the heading reference's (reference.csv's yaw, from North towards East) in the frame's ENU yaw, and
    # that reference follows the input's yaw held (the last received) at every reference sample, within its limits
    assert col["yaw"] == len(col) - 4
    np.testing.assert_allclose(ref.yaw, heading_of_yaw(data[:, col["yaw"]]), atol=1e-8)
    k = np.searchsorted((st - st[0]) / 1e9, data[:, col["t"]] + 1e-9, side="right") - 1
    np.testing.assert_allclose(data[:, col["chi_yaw"]], heading_of_yaw(yaw[k]), atol=1e-8)
    lag = np.remainder(data[:, col["yaw"]] - data[:, col["chi_yaw"]] + np.pi, 2 * np.pi) - np.pi
    half = len(lag) // 2  # after the start from rest (the circle turns from its first sample): caught up
    assert np.abs(lag[half:]).max() < 0.2 * np.abs(lag[:half]).max(), (np.abs(lag[:half]).max(), np.abs(lag[half:]).max())
    assert np.abs(data[:, col["dyaw"]]).max() <= np.radians(60.0) * (1 + 1e-9)
    from rosbags.highlevel import AnyReader

    with AnyReader([out / "reference_bag"]) as r:
        conns = [c for c in r.connections if c.topic in ("/refshaper/reference/twist", "/refshaper/limits")]
        msgs = {}
        for c, _, raw in r.messages(conns):
            msgs.setdefault(c.topic, []).append(r.deserialize(raw, c.msgtype))
    tw = np.array([[m.twist.linear.x, m.twist.linear.y, m.twist.linear.z] for m in msgs["/refshaper/reference/twist"]])
    np.testing.assert_allclose(tw, data[:, [col["dx_Z"], col["dx_L"], col["dx_H"]]], rtol=1e-8, atol=1e-8)
    (diag,) = msgs["/refshaper/limits"]
    assert diag.status[0].level == 0 and diag.status[0].message == "within the limits"


def test_mission_as_a_bag(tmp_path, capsys):
    mission = tmp_path / "m.csv"
    mission.write_text("x,y,z\n0,0,0\n0,0,5\n10,0,5\n")
    out = tmp_path / "out"
    code, io = _run(["smooth", mission, "--out", out, "--rosbag-out", *FAST], capsys)
    assert code == 0, io.err
    data, col = _reference(out)
    ref = read_rosbag(out / "reference_bag", topic="/refshaper/reference/pose")
    assert ref.frame_id == "map" and ref.stamp0_ns == 10**9 and ref.yaw is not None and not ref.yaw.any()
    np.testing.assert_allclose(ref.enu(), data[:, [col["x_Z"], col["x_L"], col["x_H"]]], rtol=1e-8, atol=1e-8)
    plan = read_rosbag(out / "reference_bag", topic="/refshaper/reference/pose")
    assert len(plan) == len(data)


@pytest.mark.parametrize("case", ["missing topic", "wrong type", "no messages", "not a bag", "cut", "two topics",
                                  "topic on a csv"])
def test_bad_bags_one_line_exit_2(tmp_path, capsys, case):
    st, pos, _ = circle(n=30)
    argv_extra = []
    if case == "not a bag":
        bag = tmp_path / "flight.mcap"
        bag.write_text("t,x,y,z\n")
    elif case == "cut":
        full = write_bag(tmp_path / "f", "mcap", POSE, st, pos) / "f.mcap"
        bag = tmp_path / "flight.mcap"
        bag.write_bytes(full.read_bytes()[:2000])
    elif case == "topic on a csv":
        bag = tmp_path / "flight.csv"
        bag.write_text("t,x,y,z\n0,0,0,0\n1,1,0,0\n")
        argv_extra = ["--topic", "/pose"]
    elif case == "no messages":
        bag = write_bag(tmp_path / "flight", "sqlite3", POSE, st[:0], pos[:0])
    elif case == "wrong type":
        from rosbag_samples import _store, make_message, write_topics

        store = _store("ros1")
        v = store.types["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
        poses = [(int(t), make_message(store, POSE, int(t), p)) for t, p in zip(st, pos)]
        bag = write_topics(tmp_path / "flight.bag", "ros1", {"/pose": (POSE, poses), "/accel": (
            "geometry_msgs/msg/Vector3", [(int(t), v) for t in st])})
        argv_extra = ["--topic", "/accel"]
    else:
        extra = {"/other": ("geometry_msgs/msg/PointStamped", 4)} if case == "two topics" else None
        bag = write_bag(tmp_path / "flight", "mcap", POSE, st, pos, extra=extra)
        argv_extra = ["--topic", "/mavros/local_position/pose"] if case == "missing topic" else []
    for command in (["smooth", bag, "--out", tmp_path / "o1", *FAST, *argv_extra],
                    ["compare", "--input", bag, *argv_extra, "--methods", "tracker", "--budget", "1", "--seeds", "1",
                     "--workers", "1", "--quiet", "--no-plots", "--no-html", "--out", tmp_path / "o2"]):
        code, io = _run(command, capsys)
        lines = io.err.strip().splitlines()
        assert code == 2 and len(lines) == 1 and ": error: " in lines[0] and "flight" in lines[0], io.err
        assert "Traceback" not in io.err and not (tmp_path / "o1").exists() and not (tmp_path / "o2").exists()
        if case == "wrong type":
            assert "/accel is a geometry_msgs/Vector3, not a position message" in lines[0]
        if case in ("missing topic", "two topics", "wrong type"):
            assert "/pose (geometry_msgs/PoseStamped, 30)" in lines[0]  # what the bag has
        if case == "two topics":
            assert "/other (geometry_msgs/PointStamped, 4)" in lines[0] and "--topic" in lines[0]


def test_compare_rosbag_out_needs_an_input_and_a_method_run(tmp_path, capsys):
    code, io = _run(["compare", "--scenario", "sine_clean", "--rosbag-out", "--out", tmp_path / "o"], capsys)
    assert code == 2 and "give --input too" in io.err
    bag = write_bag(tmp_path / "b", "mcap", POSE, *circle(n=30)[:2])
    code, io = _run(["compare", "--input", bag, "--methods", "hgo", "--rosbag-out", "tracker", "--out", tmp_path / "o"],
                    capsys)
    assert code == 2 and "not among the methods run" in io.err


def _example():
    spec = importlib.util.spec_from_file_location("ros2_node_example", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(EXAMPLE.parent))  # its _common helper
    try:
        spec.loader.exec_module(mod)
    finally:
        sys.path.remove(str(EXAMPLE.parent))
    return mod


def test_the_node_loop_driven_by_a_bag_is_the_streaming_twin_of_smooth(tmp_path):
    """read the bag -> Tracker stream at a fixed rate -> write the bag: the reference of ``smooth`` on the same bag."""
    from refshaper.missions import smooth_bag

    ex = _example()
    st, pos, yaw = circle(n=120)
    bag = write_bag(tmp_path / "in", "mcap", "nav_msgs/msg/Odometry", st, pos, yaws=yaw)
    stamps, x, dx, ddx, out = ex.run_bag(bag, rate_hz=100.0, out=tmp_path / "ref")
    r = smooth_bag(read_rosbag(bag), dt=0.01)
    assert len(stamps) == len(r.t)
    np.testing.assert_allclose(x, r.position[:, [2, 0, 1]], rtol=0, atol=1e-12)  # the same kernel, sample by sample
    np.testing.assert_allclose(dx, r.velocity[:, [2, 0, 1]], rtol=0, atol=1e-12)
    back = read_rosbag(out, topic="/refshaper/reference/pose")
    np.testing.assert_array_equal(back.enu(), x)
    assert back.stamp0_ns == st[0] and np.all(np.diff(back.t) > 0)


def test_the_node_itself_where_rclpy_is_installed():
    pytest.importorskip("rclpy", reason="the ROS 2 node needs rclpy (a ROS 2 installation)")
    import rclpy

    ex = _example()
    rclpy.init()
    try:
        assert callable(ex.spin_node)
    finally:
        rclpy.shutdown()


def test_a_px4_log_as_a_bag_on_the_logs_clock(tmp_path, capsys):
    import fuzz_corpus as fc

    log = tmp_path / "flight.ulg"
    log.write_bytes(fc.ulog_bytes(fc.ulog_columns()))  # setpoints from 1 s to 3.99 s after boot, NED
    out = tmp_path / "out"
    code, io = _run(["smooth", log, "--out", out, "--rosbag-out", *FAST], capsys)
    assert code == 0, io.err
    data, col = _reference(out)
    ref = read_rosbag(out / "reference_bag", topic="/refshaper/reference/pose")
    assert ref.stamp0_ns == 1_000_000_000  # the first setpoint's time on the log's clock (us since boot)
    np.testing.assert_allclose(ref.t, data[:, col["t"]], atol=1e-6)
    np.testing.assert_allclose(ref.enu(), data[:, [col["x_Z"], col["x_L"], col["x_H"]]], rtol=1e-8, atol=1e-8)
