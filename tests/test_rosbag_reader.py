"""The bag reader and the bag writer on small bags written with rosbags (every format, every message type)."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

pytest.importorskip("rosbags")

from rosbag_samples import FORMATS, TYPES, bag_path, circle, make_message, write_bag, write_topics  # noqa: E402

from refshaper._optional import MissingDependencyError  # noqa: E402
from refshaper.errors import InputError  # noqa: E402
from refshaper.missions.readers.rosbag import enu_to_local, local_to_enu, read_rosbag, yaw_of  # noqa: E402
from refshaper.missions import rosbag_out  # noqa: E402
from refshaper.missions.rosbag_out import TOPICS, write_reference_bag  # noqa: E402

POSE = "geometry_msgs/msg/PoseStamped"


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("msgtype", TYPES)
def test_every_format_and_type(tmp_path, fmt, msgtype):
    st, pos, yaw = circle(n=40)
    body = np.tile([1.0, 0.0, 0.5], (40, 1))  # forward and up in the body frame
    p = write_bag(bag_path(tmp_path, fmt), fmt, msgtype, st, pos, yaws=yaw, body_velocities=body)
    s = read_rosbag(p)
    assert len(s) == 40 and s.stamp0_ns == st[0] and s.time_source == "header"
    np.testing.assert_allclose(s.t, (st - st[0]) / 1e9, atol=1e-12)
    np.testing.assert_array_equal(s.enu(), pos)
    np.testing.assert_array_equal(s.position, pos[:, [1, 2, 0]])  # (L, H, Z) = (North, Up, East)
    assert s.frame_id == "map" and s.frame == "ENU"
    if msgtype.endswith("PointStamped"):
        assert s.yaw is None
    else:
        np.testing.assert_allclose(s.yaw, yaw, atol=1e-12)
    if msgtype.endswith("Odometry"):  # the twist is the body's: rotated by the yaw into the map frame
        want = np.column_stack([np.cos(yaw), np.sin(yaw), np.full(40, 0.5)])
        np.testing.assert_allclose(s.enu_velocity(), want, atol=1e-12)
        assert s.child_frame_id == "base_link"
    else:
        assert s.velocity is None


def test_frames_and_yaw_closed_forms():
    a = np.array([[1.0, 2.0, 3.0]])
    np.testing.assert_array_equal(enu_to_local(a), [[2.0, 3.0, 1.0]])
    np.testing.assert_array_equal(enu_to_local(a, "NED"), [[1.0, -3.0, 2.0]])
    for f in ("ENU", "NED"):
        np.testing.assert_array_equal(local_to_enu(enu_to_local(a, f), f), a)
    th = np.linspace(-3, 3, 7)
    q = np.column_stack([np.zeros(7), np.zeros(7), np.sin(th / 2), np.cos(th / 2)])
    np.testing.assert_allclose(yaw_of(q), th, atol=1e-12)


def test_ned_frame(tmp_path):
    st, pos, _ = circle(n=10)
    s = read_rosbag(write_bag(tmp_path / "b", "mcap", POSE, st, pos, frame_id="odom_ned"))
    assert s.frame == "NED"
    np.testing.assert_array_equal(s.position, np.column_stack([pos[:, 0], -pos[:, 2], pos[:, 1]]))


def test_receive_times_when_stamps_unset(tmp_path):
    st, pos, _ = circle(n=10)
    s = read_rosbag(write_bag(tmp_path / "b", "mcap", POSE, np.zeros(10, dtype=np.int64), pos, receive_ns=st))
    assert s.time_source == "receive" and any("receive times" in n for n in s.notes)
    np.testing.assert_allclose(s.t, (st - st[0]) / 1e9)


def test_a_few_unset_stamps_dropped(tmp_path):
    st, pos, _ = circle(n=10)
    st2 = st.copy()
    st2[3] = 0
    s = read_rosbag(write_bag(tmp_path / "b", "sqlite3", POSE, st2, pos, receive_ns=st))
    assert len(s) == 9 and any("1 message(s) with an unset" in n for n in s.notes)


@pytest.mark.parametrize("kind", ["repeat", "back"])
def test_stamps_not_increasing_refused(tmp_path, kind):
    st, pos, _ = circle(n=10)
    st2 = st.copy()
    st2[5] = st2[4] if kind == "repeat" else st2[3]
    with pytest.raises(InputError, match="message 5: stamp .* (repeats|goes back from)"):
        read_rosbag(write_bag(tmp_path / "b.bag", "ros1", POSE, st2, pos, receive_ns=st))


def test_nan_position_refused(tmp_path):
    st, pos, _ = circle(n=10)
    pos[6, 1] = math.nan
    with pytest.raises(InputError, match="message 6: the position .* is not finite"):
        read_rosbag(write_bag(tmp_path / "b", "mcap", POSE, st, pos))


def test_nan_orientation_drops_yaw(tmp_path):
    st, pos, yaw = circle(n=10)
    yaw[2] = math.nan
    s = read_rosbag(write_bag(tmp_path / "b", "mcap", POSE, st, pos, yaws=yaw))
    assert s.yaw is None and any("no yaw" in n for n in s.notes)


def test_topic_choice(tmp_path):
    st, pos, _ = circle(n=10)
    extra = {"/other": ("geometry_msgs/msg/PointStamped", 3), "/tf_static": ("tf2_msgs/msg/TFMessage", 1)}
    p = write_bag(tmp_path / "b", "mcap", POSE, st, pos, extra=extra)
    with pytest.raises(InputError, match=r"2 topics with positions.*/other \(geometry_msgs/PointStamped, 3\), /pose "
                                         r"\(geometry_msgs/PoseStamped, 10\).*--topic"):
        read_rosbag(p)
    assert len(read_rosbag(p, topic="/pose")) == 10
    with pytest.raises(InputError, match="no topic '/nope' in the bag; its topics: /other .*/tf_static"):
        read_rosbag(p, topic="/nope")
    with pytest.raises(InputError, match="1 message"):
        read_rosbag(p, topic="/tf_static")
    q = write_bag(tmp_path / "c", "mcap", POSE, st, pos, extra={"/imu": ("geometry_msgs/msg/Vector3", 0)})
    s = read_rosbag(q)  # the one suitable topic
    assert s.topic == "/pose" and any("one topic with positions" in n for n in s.notes)


def test_wrong_type_refused(tmp_path):
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    v = store.types["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
    p = write_topics(tmp_path / "b", "mcap", {"/v": ("geometry_msgs/msg/Vector3", [(1, v), (2, v)])})
    with pytest.raises(InputError, match="topic /v is a geometry_msgs/Vector3, not a position message"):
        read_rosbag(p, topic="/v")
    with pytest.raises(InputError, match="no topic with positions"):
        read_rosbag(p)


def test_tf_frames(tmp_path):
    from rosbag_samples import _store

    store = _store("mcap")
    T = store.types
    msgs = []
    for k in range(10):
        a = make_message(store, "tf2_msgs/msg/TFMessage", 10**9 + k * 10**8, (k, 0, 0), child="base_link")
        b = make_message(store, "tf2_msgs/msg/TFMessage", 10**9 + k * 10**8, (0, k, 0), child="camera")
        msgs.append((10**9 + k * 10**8, T["tf2_msgs/msg/TFMessage"](transforms=a.transforms + b.transforms)))
    p = write_topics(tmp_path / "b", "mcap", {"/tf": ("tf2_msgs/msg/TFMessage", msgs)})
    with pytest.raises(InputError, match=r"2 child frames: choose one with --frame; .*base_link \(10\), camera \(10\)"):
        read_rosbag(p)
    s = read_rosbag(p, frame="camera")
    np.testing.assert_array_equal(s.enu()[:, 1], np.arange(10.0))
    assert s.child_frame_id == "camera" and "camera" in s.source
    with pytest.raises(InputError, match="no transform to child frame 'arm'"):
        read_rosbag(p, frame="arm")


@pytest.mark.parametrize("fmt", FORMATS)
def test_damaged_bags_refused(tmp_path, fmt):
    st, pos, _ = circle(n=200)
    p = write_bag(bag_path(tmp_path, fmt), fmt, POSE, st, pos)
    f = p if fmt == "ros1" else next(x for x in p.iterdir() if x.suffix in (".mcap", ".db3"))
    data = f.read_bytes()
    for frac in (0.3, 0.9, 0.999):
        cut = tmp_path / f"cut{frac}{f.suffix}"
        cut.write_bytes(data[: int(len(data) * frac)])
        with pytest.raises(InputError, match="truncated"):
            read_rosbag(cut)
    for content in (b"", bytes(range(256)) * 8):
        bad = tmp_path / f"bad{f.suffix}"
        bad.write_bytes(content)
        with pytest.raises(InputError, match="not a"):
            read_rosbag(bad)


def test_no_messages_and_not_bags(tmp_path):
    for fmt in FORMATS:
        with pytest.raises(InputError, match="no topics"):
            read_rosbag(write_topics(bag_path(tmp_path, fmt, "e" + fmt), fmt, {}))
    (tmp_path / "d").mkdir()
    with pytest.raises(InputError, match="not a ROS 2 bag"):
        read_rosbag(tmp_path / "d")
    with pytest.raises(InputError, match="no such bag"):
        read_rosbag(tmp_path / "missing.bag")
    ros1 = tmp_path / "r.bag"
    write_bag(ros1, "ros1", POSE, *circle(n=5)[:2])
    renamed = tmp_path / "r.mcap"
    renamed.write_bytes(ros1.read_bytes())
    with pytest.raises(InputError, match="holds a .bag bag .* rename it"):
        read_rosbag(renamed)


def test_without_rosbags_one_line(tmp_path, monkeypatch):
    p = write_bag(tmp_path / "b", "mcap", POSE, *circle(n=5)[:2])
    monkeypatch.setitem(sys.modules, "rosbags.highlevel", None)
    with pytest.raises(MissingDependencyError, match=r'pip install "refshaper\[ros\]"'):
        read_rosbag(p)


def test_writer_round_trip(tmp_path, monkeypatch):
    monkeypatch.setattr(rosbag_out, "MAX_PATH_POSES", 100)  # 301 samples: every ceil(301 / 100) = 4th, 76 poses
    n = 301
    t = np.arange(n) * 0.01
    pos = np.column_stack([np.sin(t), np.cos(t), 0.1 * t])
    vel, acc = np.gradient(pos, axis=0), -pos
    yaw = np.where(t < 2, 0.2, np.nan)
    stamp0 = 1_700_000_000_123_456_789
    out = write_reference_bag(tmp_path / "ref", t=t, position=pos, velocity=vel, acceleration=acc, planned=2 * pos,
                              yaw=yaw, stamp0_ns=stamp0, frame_id="odom",
                              limits={"ok": False, "message": "LIMITS EXCEEDED", "values": {"jerk": "5 / 4"}})
    assert (out / "metadata.yaml").is_file() and (out / "ref.mcap").is_file()
    s = read_rosbag(out, topic="/refshaper/reference/pose")
    assert s.stamp0_ns == stamp0 and s.frame_id == "odom"
    np.testing.assert_array_equal(s.enu(), pos)
    np.testing.assert_allclose(s.t, t, atol=1e-9)
    assert s.yaw is not None and np.allclose(s.yaw[t < 2], 0.2) and np.all(s.yaw[t >= 2] == 0.0)
    from rosbags.highlevel import AnyReader

    with AnyReader([out]) as r:
        assert {k: v.msgtype for k, v in r.topics.items()} == TOPICS
        got = {}
        for c, stamp, raw in r.messages():
            got.setdefault(c.topic, []).append((stamp, r.deserialize(raw, c.msgtype)))
    tw = np.array([[m.twist.linear.x, m.twist.linear.y, m.twist.linear.z] for _, m in got["/refshaper/reference/twist"]])
    ac = np.array([[m.accel.linear.x, m.accel.linear.y, m.accel.linear.z] for _, m in got["/refshaper/reference/accel"]])
    np.testing.assert_array_equal(tw, vel)
    np.testing.assert_array_equal(ac, acc)
    assert [s for s, _ in got["/refshaper/reference/twist"]] == list(stamp0 + np.rint(t * 1e9).astype(np.int64))
    (_, plan), = got["/refshaper/plan/path"]
    assert len(plan.poses) == 76 and plan.poses[-1].pose.position.z == 2 * pos[-1, 2]
    (_, diag), = got["/refshaper/limits"]
    assert diag.status[0].level == 2 and diag.status[0].values[0].key == "jerk"
    q = got["/refshaper/reference/pose"][-1][1].pose.orientation
    assert (q.x, q.y, q.z, q.w) == (0.0, 0.0, 0.0, 1.0)  # no yaw there: the identity


def test_writer_refuses_bad_arrays(tmp_path):
    with pytest.raises(InputError, match="shape"):
        write_reference_bag(tmp_path / "r", t=[0, 1], position=np.zeros((3, 3)), velocity=np.zeros((2, 3)),
                            acceleration=np.zeros((2, 3)))


def test_message_cap(tmp_path, monkeypatch):
    from refshaper.missions.readers import rosbag

    p = write_bag(tmp_path / "b", "mcap", POSE, *circle(n=10)[:2])
    monkeypatch.setattr(rosbag, "MAX_BAG_MESSAGES", 9)
    with pytest.raises(InputError, match="10 messages, more than 9"):
        read_rosbag(p)


def test_the_mcap_opens_with_foxglove_s_own_reader(tmp_path):
    """The written ``.mcap`` decoded by the MCAP project's Python reader and ROS 2 decoder (what Foxglove reads), not
    by rosbags: every topic, schema and message, and the same values."""
    pytest.importorskip("mcap_ros2", reason="the independent check needs mcap-ros2-support")
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    t = np.arange(50) * 0.02
    pos = np.column_stack([t, 2 * t, np.ones(50)])
    out = write_reference_bag(tmp_path / "ref", t=t, position=pos, velocity=pos, acceleration=-pos, planned=pos,
                              yaw=np.full(50, 0.3), stamp0_ns=5 * 10**9,
                              limits={"ok": True, "message": "within the limits", "values": {}})
    with open(out / "ref.mcap", "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()} == TOPICS
        assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
        got: dict[str, list] = {}
        for _, channel, message, msg in reader.iter_decoded_messages():
            got.setdefault(channel.topic, []).append((message.log_time, msg))
    poses = got["/refshaper/reference/pose"]
    assert [s for s, _ in poses] == [5 * 10**9 + int(round(k * 2e7)) for k in range(50)]
    np.testing.assert_array_equal([[m.pose.position.x, m.pose.position.y, m.pose.position.z] for _, m in poses], pos)
    assert all(abs(2 * math.atan2(m.pose.orientation.z, m.pose.orientation.w) - 0.3) < 1e-12 for _, m in poses)
    accel = [[m.accel.linear.x, m.accel.linear.y, m.accel.linear.z] for _, m in got["/refshaper/reference/accel"]]
    np.testing.assert_array_equal(accel, -pos)
    assert len(got["/refshaper/plan/path"][0][1].poses) == 50 and got["/refshaper/limits"][0][1].status[0].level == 0
