"""The fuzz corpus of every command that reads a file, and the contract each case is judged by.

A *kind* is one input file format with a small valid template (:data:`KINDS`); a *command* is a ``refshaper``
command line that reads one kind (:data:`COMMANDS`). :func:`corpus` derives from each template the classes of
bad input of issue 11: binary garbage, an empty file, a truncated file, wrong encodings, huge (1e300), tiny (1e-300)
and subnormal (5e-324) magnitudes and non-finite values (nan, inf, -inf) in every column or field, a million rows,
duplicate and decreasing times (or their analogue in a format without times), a directory and a missing file in
place of the file.

The contract (:func:`judge`), whatever the input:

* exit 0 with a complete output directory, or exit 2 with exactly one ``error:`` line on stderr, last, naming the
  file (other lines only warnings or progress);
* never a traceback (in process: no exception out of :func:`refshaper.cli.main`);
* after a refusal, no output directory and no partial (``.NAME.partial-*``) or old (``.NAME.old-*``) one beside it.

It does not judge the wording (the mission readers are being rewritten): only the contract.

``python tests/fuzz_corpus.py`` runs the whole corpus in process and prints the table of ``docs/reliability.md``.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import struct
import sys
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

# --------------------------------------------------------------------------------------------- templates
HUGE, TINY, SUBNORMAL = 1e300, 1e-300, 5e-324
NONFINITE = (math.nan, math.inf, -math.inf)
MILLION = 1_000_000


def _plan_item(seq: int, command: int, lat: float, lon: float, alt: float, hold: float = 0.0) -> dict:
    return {"AMSLAltAboveTerrain": None, "Altitude": alt, "AltitudeMode": 1, "autoContinue": True,
            "command": command, "doJumpId": seq, "frame": 3, "params": [hold, 0, 0, None, lat, lon, alt],
            "type": "SimpleItem"}


def plan_template(n_waypoints: int = 4) -> dict:
    lat0, lon0 = 47.3977, 8.5456
    items = [_plan_item(1, 22, lat0, lon0, 10.0)]
    for k in range(n_waypoints):
        items.append(_plan_item(k + 2, 16, lat0 + 2e-4 * ((k + 1) % 2), lon0 + 2e-4 * (k // 2 + 1), 10.0 + k))
    return {"fileType": "Plan", "groundStation": "QGroundControl", "version": 1,
            "geoFence": {"circles": [], "polygons": [], "version": 2},
            "rallyPoints": {"points": [], "version": 2},
            "mission": {"cruiseSpeed": 15, "firmwareType": 12, "hoverSpeed": 5, "vehicleType": 2, "version": 2,
                        "plannedHomePosition": [lat0, lon0, 488.0], "items": items}}


def plan_bytes(plan: dict) -> bytes:
    return json.dumps(plan, indent=1).encode()  # NaN and Infinity as Python writes them (not JSON, but seen)


#: The fields of a plan a value is substituted in: (label, path into the JSON).
PLAN_FIELDS = (("cruiseSpeed", ("mission", "cruiseSpeed")), ("hoverSpeed", ("mission", "hoverSpeed")),
               ("home.lat", ("mission", "plannedHomePosition", 0)), ("home.alt", ("mission", "plannedHomePosition", 2)),
               ("item.hold", ("mission", "items", 2, "params", 0)), ("item.lat", ("mission", "items", 2, "params", 4)),
               ("item.lon", ("mission", "items", 2, "params", 5)), ("item.alt", ("mission", "items", 2, "params", 6)),
               ("item.command", ("mission", "items", 2, "command")), ("item.frame", ("mission", "items", 2, "frame")))


def _set(root, path, value):
    node = root
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return root


WPL_COLUMNS = ("index", "current", "frame", "command", "p1", "p2", "p3", "p4", "lat", "lon", "alt", "autocontinue")


def wpl_rows(n: int = 5) -> list[list[float]]:
    rows = [[0, 1, 0, 16, 0, 0, 0, 0, 47.660459, -122.103167, 5.21, 1]]
    for k in range(1, n):
        rows.append([k, 0, 3, 16, 0, 0, 0, 0, 47.6613 + 2e-4 * (k % 2), -122.1033 + 2e-4 * k, 20.0 + k, 1])
    return rows


def wpl_bytes(rows) -> bytes:
    fmt = lambda v: repr(v) if isinstance(v, float) else str(v)  # noqa: E731
    return ("QGC WPL 110\n" + "".join("\t".join(fmt(v) for v in r) + "\n" for r in rows)).encode()


CSV_WAYPOINT_COLUMNS = ("x", "y", "z", "speed")


def csv_waypoint_rows(n: int = 5) -> list[list[float]]:
    return [[10.0 * (k % 2), 10.0 * (k // 2), 5.0 + k, 3.0] for k in range(n)]


def table_bytes(header, rows) -> bytes:
    return (",".join(header) + "\n" + "".join(",".join(repr(float(v)) for v in r) + "\n" for r in rows)).encode()


RECORD_COLUMNS = ("t", "x", "y", "z", "vx", "vy", "vz")


def record_rows(n: int = 60) -> np.ndarray:
    t = 0.05 * np.arange(n)
    return np.column_stack([t, np.sin(t), np.cos(t), 0.1 * t, np.cos(t), -np.sin(t), np.full(n, 0.1)])


ULOG_COLUMNS = ("timestamp", "position[0]", "position[1]", "position[2]", "velocity[0]", "velocity[1]", "velocity[2]")


def ulog_columns(n: int = 300) -> np.ndarray:
    """``(n, 7)``: timestamp (us) and the setpoint's NED position and velocity."""
    k = np.arange(n)
    t = 1_000_000 + 10_000 * k
    return np.column_stack([t, np.sin(0.01 * k), 0.01 * k, np.full(n, -5.0), np.cos(0.01 * k), np.ones(n), np.zeros(n)])


def ulog_bytes(cols: np.ndarray) -> bytes:
    """A minimal ULog (format version 1): one ``trajectory_setpoint`` topic with timestamp, position, velocity."""
    msg = lambda kind, payload: struct.pack("<HB", len(payload), ord(kind)) + payload  # noqa: E731
    out = bytearray(b"ULog\x01\x12\x35\x01" + struct.pack("<Q", 0))
    out += msg("B", bytes(40))  # flag bits: no incompatible flags, no appended data
    out += msg("F", b"trajectory_setpoint:uint64_t timestamp;float[3] position;float[3] velocity;")
    out += msg("A", struct.pack("<BH", 0, 1) + b"trajectory_setpoint")
    rec = np.zeros(len(cols), dtype=[("size", "<u2"), ("kind", "u1"), ("id", "<u2"), ("t", "<u8"), ("p", "<f4", 3),
                                     ("v", "<f4", 3)])
    rec["size"], rec["kind"], rec["id"] = 2 + 8 + 24, ord("D"), 1
    with np.errstate(over="ignore", invalid="ignore"):
        rec["t"] = np.clip(np.nan_to_num(cols[:, 0], nan=0.0), 0, 2**63).astype(np.uint64)
        rec["p"] = cols[:, 1:4]
        rec["v"] = cols[:, 4:7]
    return bytes(out) + rec.tobytes()


#: Numeric keys of an experiment TOML (dotted: table.key; [i] an element of a list).
EXPERIMENT_FIELDS = ("duration", "dt", "step", "gains.m1", "gains.k1", "gains.m2", "gains.k2", "controller.c1[0]",
                     "controller.c2[1]", "generator.x2_0[0]", "noise.variance", "noise.sample_period",
                     "prefilter.cutoff")


def experiment_table() -> dict:
    """A small, fast experiment (the paper's gains (39), 10.5 s at 1 ms, 2 noise seeds, a pre-filter)."""
    return {"name": "fuzz", "title": "fuzz template", "duration": 10.5, "dt": 1e-3, "step": 1e-3, "hold": "zoh",
            "gains": {"m1": 4.0, "k1": 4.0, "m2": 22.0, "k2": 10.0},
            "controller": {"c1": [14.0, 15.5, 14.5], "c2": [167.0, 166.0, 165.0]},
            "generator": {"x2_0": [0.01, 0.01, 0.01]},
            "noise": {"variance": 0.1, "sample_period": 0.01, "seeds": 2, "seed": 0},
            "prefilter": {"cutoff": 10.0}}


VEHICLE_FIELDS = ("v_max", "accel_max", "jerk_max", "v_up_max", "v_down_max", "accel_vertical_max", "ref_speed_max",
                  "default_speed", "overload_max", "overload_rate_max")


def vehicle_table() -> dict:
    """A multicopter from the default preset, every limit given (the paper's overload bounds too)."""
    return {"name": "fuzz quad", "base": "px4-multicopter", "v_max": 12.0, "accel_max": 2.5, "jerk_max": 3.0,
            "v_up_max": 2.0, "v_down_max": 1.0, "accel_vertical_max": 2.0, "ref_speed_max": 6.0, "default_speed": 4.0,
            "overload_max": 2.0, "overload_rate_max": 200.0}


def _toml_value(v) -> str:
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v == math.inf else "-inf" if v == -math.inf else repr(v))
    return str(v)


def toml_bytes(table: dict) -> bytes:
    top = [f"{k} = {_toml_value(v)}" for k, v in table.items() if not isinstance(v, dict)]
    sections = [f"\n[{k}]\n" + "\n".join(f"{kk} = {_toml_value(vv)}" for kk, vv in v.items())
                for k, v in table.items() if isinstance(v, dict)]
    return ("\n".join(top) + "\n" + "\n".join(sections) + "\n").encode()


def _set_dotted(table: dict, field: str, value) -> dict:
    t = json.loads(json.dumps(table))
    key, _, index = field.partition("[")
    *parents, last = key.split(".")
    node = t
    for p in parents:
        node = node[p]
    if index:
        node[last][int(index.rstrip("]"))] = value
    else:
        node[last] = value
    return t


# --------------------------------------------------------------------------------------------- the corpus
@dataclass(frozen=True)
class Case:
    """One file of the corpus: ``data`` None for a directory (``name`` ends with ``/``) or a missing file."""

    kind: str
    cls: str
    label: str
    name: str
    data: bytes | None
    #: Whether the command must refuse it (exit 2); otherwise exit 0 with a complete output is allowed too.
    must_refuse: bool = False

    def materialise(self, folder: Path) -> Path:
        p = folder / self.name.rstrip("/")
        if self.name.endswith("/"):
            p.mkdir()
            (p / "inside.txt").write_text("a directory, not a file\n")
        elif self.data is not None:
            p.write_bytes(self.data)
        return p


def _garbage(n: int = 2048, seed: int = 11) -> bytes:
    b = bytearray(np.random.default_rng(seed).integers(0, 256, n, dtype=np.uint8).tobytes())
    b[0], b[1] = 0xC0, 0xFF  # never valid UTF-8, never a ULog magic
    return bytes(b)


def _text_encodings(kind: str, name: str, valid: bytes) -> list[Case]:
    text = valid.decode()
    latin = text.replace("fuzz", "Müller") if "fuzz" in text else text + "# Müller\n"
    return [Case(kind, "wrong encoding", "utf-16", name, text.encode("utf-16"), True),
            Case(kind, "wrong encoding", "latin-1", name, latin.encode("latin-1"))]


def _common(kind: str, ext: str, valid: bytes, *, truncate_at: float = 0.5) -> list[Case]:
    name = f"input{ext}"
    return [Case(kind, "binary garbage", "random bytes", name, _garbage(), True),
            Case(kind, "empty file", "0 bytes", name, b"", True),
            Case(kind, "truncated file", f"cut at {truncate_at:.0%}", name, valid[: int(len(valid) * truncate_at)]),
            Case(kind, "directory", "a directory", name + "/", None, True),
            Case(kind, "missing file", "no such file", name, None, True)]


def _magnitudes(kind: str, name: str, fields, make: Callable[[str, float, str], bytes | None], *,
                unread: tuple[str, ...] = ()) -> list[Case]:
    """For every field: huge, tiny and subnormal values (``make(field, value, mode)``), and nan, inf, -inf, which
    must be refused in every field the reader reads (``unread``: fields it ignores)."""
    out = []
    for f in fields:
        for cls, v in (("huge 1e300", HUGE), ("tiny 1e-300", TINY), ("subnormal 5e-324", SUBNORMAL)):
            data = make(f, v, "magnitude")
            if data is not None:
                out.append(Case(kind, cls, f, name, data))
        for v in NONFINITE:
            data = make(f, v, "nonfinite")
            if data is not None:
                out.append(Case(kind, "non-finite", f"{v} in {f}", name, data, f not in unread))
    return out


def plan_cases() -> list[Case]:
    valid = plan_bytes(plan_template())

    def make(field, v, mode):
        return plan_bytes(_set(plan_template(), dict(PLAN_FIELDS)[field], v))

    big = plan_template(0)
    big["mission"]["items"] = [{"type": "SimpleItem"}] * MILLION  # a million items: 22 MB, over the readers' limit
    cases = _common("plan", ".plan", valid) + _text_encodings("plan", "input.plan", valid)
    # a multicopter plan (vehicleType 2) flies at hoverSpeed: cruiseSpeed is not read
    cases += _magnitudes("plan", "input.plan", [f for f, _ in PLAN_FIELDS], make, unread=("cruiseSpeed",))
    cases.append(Case("plan", "a million rows", "1e6 items", "input.plan", json.dumps(big, separators=(",", ":")).encode(),
                      True))
    dup = plan_template()
    dup["mission"]["items"].insert(3, json.loads(json.dumps(dup["mission"]["items"][2])))
    cases.append(Case("plan", "duplicate times", "a waypoint repeated", "input.plan", plan_bytes(dup)))
    rev = plan_template()
    for i, it in enumerate(rev["mission"]["items"]):
        it["doJumpId"] = 100 - i
    cases.append(Case("plan", "decreasing times", "doJumpId decreasing", "input.plan", plan_bytes(rev)))
    return cases


def wpl_cases(ext: str = ".waypoints") -> list[Case]:
    rows = wpl_rows()
    valid = wpl_bytes(rows)
    name = f"input{ext}"

    def make(field, v, mode):
        r = [list(x) for x in rows]
        r[2][WPL_COLUMNS.index(field)] = v
        return wpl_bytes(r)

    cases = _common("wpl", ext, valid) + _text_encodings("wpl", name, valid)
    cases += _magnitudes("wpl", name, WPL_COLUMNS, make)
    line = "\t".join(str(v) for v in rows[1]) + "\n"
    cases.append(Case("wpl", "a million rows", "1e6 lines", name, b"QGC WPL 110\n" + line.encode() * MILLION, True))
    cases.append(Case("wpl", "duplicate times", "an index repeated", name, wpl_bytes(rows[:3] + [rows[2]] + rows[3:])))
    cases.append(Case("wpl", "decreasing times", "indices decreasing", name, wpl_bytes(rows[:1] + rows[:0:-1])))
    return cases


def csv_waypoint_cases() -> list[Case]:
    rows = csv_waypoint_rows()
    valid = table_bytes(CSV_WAYPOINT_COLUMNS, rows)

    def make(field, v, mode):
        r = [list(x) for x in rows]
        j = CSV_WAYPOINT_COLUMNS.index(field)
        if mode == "magnitude":
            for x in r:
                x[j] = x[j] * v if field != "speed" else v
        else:
            r[2][j] = v
        return table_bytes(CSV_WAYPOINT_COLUMNS, r)

    cases = _common("waypoints_csv", ".csv", valid) + _text_encodings("waypoints_csv", "input.csv", valid)
    cases += _magnitudes("waypoints_csv", "input.csv", CSV_WAYPOINT_COLUMNS, make)
    k = np.arange(MILLION)
    body = "\n".join(f"{a},{b},5" for a, b in zip((k % 100).tolist(), (k // 100).tolist()))
    cases.append(Case("waypoints_csv", "a million rows", "1e6 waypoints", "input.csv",
                      ("x,y,z\n" + body + "\n").encode(), True))
    cases.append(Case("waypoints_csv", "duplicate times", "a row repeated", "input.csv",
                      table_bytes(CSV_WAYPOINT_COLUMNS, rows[:3] + [rows[2]] + rows[3:])))
    cases.append(Case("waypoints_csv", "decreasing times", "rows reversed", "input.csv",
                      table_bytes(CSV_WAYPOINT_COLUMNS, rows[::-1])))
    return cases


def ulog_cases() -> list[Case]:
    cols = ulog_columns()
    valid = ulog_bytes(cols)

    def make(field, v, mode):
        c = cols.copy()
        j = ULOG_COLUMNS.index(field)
        if mode == "magnitude":
            c[:, j] = c[:, j] * v if j else np.round(c[:, j] * v)  # a timestamp column of ~0 or ~1e306 us
        else:
            c[5, j] = v
        return ulog_bytes(c)

    cases = _common("ulog", ".ulg", valid)
    cases.append(Case("ulog", "wrong encoding", "a UTF-16 text named .ulg", "input.ulg",
                      "ULog is binary\n".encode("utf-16"), True))
    cases.append(Case("ulog", "wrong encoding", "big-endian sizes", "input.ulg",
                      valid[:16] + b"".join(struct.pack(">H", 40) + b"B" + bytes(40) for _ in range(3)), True))
    # a non-finite setpoint is a sample the log does not have (velocity control): held by the NaN policy; the
    # timestamps are integers (a non-finite one becomes 0 or 2^63 in the file: unset, dropped)
    cases += _magnitudes("ulog", "input.ulg", ULOG_COLUMNS, make, unread=ULOG_COLUMNS)
    k = np.arange(MILLION)
    big = np.column_stack([1_000_000 + k, np.sin(1e-4 * k), 1e-5 * k, np.full(MILLION, -5.0), np.zeros((MILLION, 3))])
    cases.append(Case("ulog", "a million rows", "1e6 setpoints, 1 us apart", "input.ulg", ulog_bytes(big)))
    dup = cols.copy()
    dup[10, 0] = dup[9, 0]
    cases.append(Case("ulog", "duplicate times", "timestamp repeated", "input.ulg", ulog_bytes(dup), True))
    dec = cols.copy()
    dec[10, 0] = dec[8, 0]
    cases.append(Case("ulog", "decreasing times", "timestamp decreasing", "input.ulg", ulog_bytes(dec), True))
    return cases


def record_cases() -> list[Case]:
    rows = record_rows()
    valid = table_bytes(RECORD_COLUMNS, rows)

    def make(field, v, mode):
        r = rows.copy()
        j = RECORD_COLUMNS.index(field)
        if mode == "magnitude":
            r[:, j] = r[:, j] * v if j else r[:, j] * v * 1e3  # times scaled: intervals of 5e-299 s ... 0
        else:
            r[7, j] = v
        return table_bytes(RECORD_COLUMNS, r)

    cases = _common("record", ".csv", valid) + _text_encodings("record", "input.csv", valid)
    cases += _magnitudes("record", "input.csv", RECORD_COLUMNS, make)
    t = 0.01 * np.arange(MILLION)
    body = "\n".join(f"{a:.2f},{b:.4f},1,2" for a, b in zip(t.tolist(), np.sin(t).tolist()))
    cases.append(Case("record", "a million rows", "1e6 samples", "input.csv", ("t,x,y,z\n" + body + "\n").encode(), True))
    dup = rows.copy()
    dup[10, 0] = dup[9, 0]
    cases.append(Case("record", "duplicate times", "t repeated", "input.csv", table_bytes(RECORD_COLUMNS, dup), True))
    cases.append(Case("record", "decreasing times", "t reversed", "input.csv", table_bytes(RECORD_COLUMNS, rows[::-1]),
                      True))
    return cases


#: The fields of a bag's PoseStamped messages a value is substituted in (the stamp: the offsets from the first).
BAG_FIELDS = ("stamp", "x", "y", "z", "qz")


def bag_columns(n: int = 60) -> np.ndarray:
    """``(n, 5)``: the offset of each stamp from the first (s), an ENU position (m), the orientation's z (yaw)."""
    t = 0.05 * np.arange(n)
    return np.column_stack([t, np.sin(t), np.cos(t), 1.0 + 0.1 * t, np.zeros(n)])


def bag_bytes(cols: np.ndarray, fmt: str = "mcap") -> bytes | None:
    """A single-file bag (``.mcap`` or ROS 1 ``.bag``) of PoseStamped on ``/pose``; None when the stamps cannot be
    written (beyond int64 nanoseconds)."""
    import tempfile

    from rosbag_samples import _store

    base = 1_700_000_000_000_000_000
    with np.errstate(over="ignore", invalid="ignore"):
        offsets = cols[:, 0] * 1e9
    if not np.isfinite(offsets).all() or np.abs(offsets).max() > 1e18:
        return None
    store = _store("ros1" if fmt == "bag" else "mcap")
    T = store.types
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / ("b.bag" if fmt == "bag" else "b")
        if fmt == "bag":
            from rosbags.rosbag1 import Writer as W1

            writer, ser = W1(path), store.serialize_ros1
        else:
            from rosbags.rosbag2 import StoragePlugin, Writer

            writer, ser = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP), store.serialize_cdr
        with writer:
            c = writer.add_connection("/pose", "geometry_msgs/msg/PoseStamped", typestore=store)
            for k, (dt, x, y, z, qz) in enumerate(cols):
                ns = base + int(np.rint(dt * 1e9))
                hk = {"stamp": T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9), "frame_id": "map"}
                if fmt == "bag":
                    hk["seq"] = k
                pose = T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=x, y=y, z=z),
                                                   orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=qz,
                                                                                                 w=1.0))
                msg = T["geometry_msgs/msg/PoseStamped"](header=T["std_msgs/msg/Header"](**hk), pose=pose)
                writer.write(c, base + k * 50_000_000, ser(msg, "geometry_msgs/msg/PoseStamped"))
        f = path if fmt == "bag" else path / "b.mcap"
        return f.read_bytes()


def rosbag_cases() -> list[Case]:
    cols = bag_columns()
    valid = bag_bytes(cols)
    assert valid is not None

    def make(field, v, mode):
        c = cols.copy()
        j = BAG_FIELDS.index(field)
        if mode == "magnitude":
            c[:, j] = c[:, j] * v
        else:
            c[7, j] = v
        return bag_bytes(c)

    cases = _common("rosbag", ".mcap", valid)
    ros1 = bag_bytes(cols, "bag")
    assert ros1 is not None
    cases += [Case("rosbag", "binary garbage", "random bytes named .bag", "input.bag", _garbage(), True),
              Case("rosbag", "truncated file", "a ROS 1 bag cut at 50%", "input.bag", ros1[: len(ros1) // 2], True),
              Case("rosbag", "wrong encoding", "a UTF-16 text named .mcap", "input.mcap",
                   "MCAP is binary\n".encode("utf-16"), True),
              Case("rosbag", "wrong encoding", "a ROS 1 bag named .mcap", "input.mcap", ros1, True)]
    # a non-finite orientation drops the yaw (not used for smoothing); every position and stamp is refused
    cases += _magnitudes("rosbag", "input.mcap", BAG_FIELDS, make, unread=("qz",))
    dup = cols.copy()
    dup[10, 0] = dup[9, 0]
    cases.append(Case("rosbag", "duplicate times", "stamp repeated", "input.mcap", bag_bytes(dup), True))
    dec = cols.copy()
    dec[10, 0] = dec[8, 0]
    cases.append(Case("rosbag", "decreasing times", "stamp decreasing", "input.mcap", bag_bytes(dec), True))
    return cases


def experiment_cases() -> list[Case]:
    valid = toml_bytes(experiment_table())

    def make(field, v, mode):
        return toml_bytes(_set_dotted(experiment_table(), field, v))

    cases = _common("experiment", ".toml", valid) + _text_encodings("experiment", "input.toml", valid)
    cases += _magnitudes("experiment", "input.toml", EXPERIMENT_FIELDS, make)
    cases.append(Case("experiment", "a million rows", "1e6 lines", "input.toml",
                      valid + b"".join(b"# padding line %d\n" % k for k in range(MILLION)), True))
    cases.append(Case("experiment", "huge 1e300", "duration = 1e9 (issue 11)", "input.toml",
                      toml_bytes(_set_dotted(experiment_table(), "duration", 1e9)), True))
    sched = experiment_table()
    del sched["noise"]["variance"]
    sched["noise"]["schedule"] = [[0.0, 0.1], [5.0, 0.2], [5.0, 0.3]]
    cases.append(Case("experiment", "duplicate times", "noise.schedule time repeated", "input.toml", toml_bytes(sched),
                      True))
    sched["noise"]["schedule"] = [[0.0, 0.1], [5.0, 0.2], [2.0, 0.3]]
    cases.append(Case("experiment", "decreasing times", "noise.schedule times decreasing", "input.toml",
                      toml_bytes(sched), True))
    return cases


def vehicle_cases() -> list[Case]:
    valid = toml_bytes(vehicle_table())

    def make(field, v, mode):
        return toml_bytes(_set_dotted(vehicle_table(), field, v))

    cases = _common("vehicle", ".toml", valid) + _text_encodings("vehicle", "vehicle.toml", valid)
    # an empty vehicle file is the base preset (px4-multicopter) with nothing overridden: a valid file
    cases = [Case(c.kind, c.cls, c.label, c.name.replace("input", "vehicle"), c.data,
                  c.must_refuse and c.cls != "empty file") for c in cases]
    cases += _magnitudes("vehicle", "vehicle.toml", VEHICLE_FIELDS, make)
    cases.append(Case("vehicle", "a million rows", "1e6 lines", "vehicle.toml",
                      valid + b"".join(b"# padding line %d\n" % k for k in range(MILLION)), True))
    return cases


# --------------------------------------------------------------------------------------------- commands
@dataclass(frozen=True)
class Command:
    """A command line reading one kind; ``argv(file, out, support)`` builds it (``support``: valid files of the
    other inputs it needs); ``outputs``: the files of a complete output."""

    name: str
    kind: str
    argv: Callable[[Path, Path, dict], list[str]]
    outputs: tuple[str, ...]


_SMOOTH_OUT = ("reference.csv", "limits.json", "limits.md", "columns.json")
_SMOOTH = ["--no-plots", "--no-html", "--dt", "0.05"]  # 20 Hz: the same checks, a fifth of the rows to write
_COMPARE = ["--budget", "1", "--no-plots", "--no-html", "--quiet", "--methods", "generator", "--seeds", "1",
            "--workers", "1"]

COMMANDS = {
    "smooth .plan": Command("smooth .plan", "plan", lambda f, o, s: ["smooth", str(f), "--out", str(o), *_SMOOTH],
                            _SMOOTH_OUT),
    "smooth .waypoints": Command("smooth .waypoints", "wpl",
                                 lambda f, o, s: ["smooth", str(f), "--out", str(o), *_SMOOTH], _SMOOTH_OUT),
    "smooth .csv": Command("smooth .csv", "waypoints_csv",
                           lambda f, o, s: ["smooth", str(f), "--out", str(o), *_SMOOTH], _SMOOTH_OUT),
    "smooth .ulg": Command("smooth .ulg", "ulog", lambda f, o, s: ["smooth", str(f), "--out", str(o), *_SMOOTH],
                           _SMOOTH_OUT),
    "smooth bag": Command("smooth bag", "rosbag", lambda f, o, s: ["smooth", str(f), "--out", str(o), *_SMOOTH],
                          _SMOOTH_OUT),
    "compare --input": Command("compare --input", "record",
                               lambda f, o, s: ["compare", "--input", str(f), "--out", str(o), *_COMPARE],
                               ("results.csv", "results.md")),
    "compare --input bag": Command("compare --input bag", "rosbag",
                                   lambda f, o, s: ["compare", "--input", str(f), "--out", str(o), *_COMPARE],
                                   ("results.csv", "results.md")),
    "run FILE.toml": Command("run FILE.toml", "experiment",
                             lambda f, o, s: ["run", str(f), "--out", str(o), "--no-figures"],
                             ("metrics.json", "timeseries.csv")),
    "sweep FILE.toml": Command("sweep FILE.toml", "experiment",
                               lambda f, o, s: ["sweep", str(f), "--out", str(o), "--no-plot", "--no-html",
                                                "--no-progress", "--workers", "1", "--seeds", "1"],
                               ("runs.csv", "summary.csv", "sweep.json")),
    "smooth --vehicle": Command("smooth --vehicle", "vehicle",
                                lambda f, o, s: ["smooth", str(s["plan"]), "--vehicle", str(f), "--out", str(o),
                                                 *_SMOOTH], _SMOOTH_OUT),
    "compare --vehicle": Command("compare --vehicle", "vehicle",
                                 lambda f, o, s: ["compare", "--input", str(s["record"]), "--vehicle", str(f), "--out",
                                                  str(o), *_COMPARE], ("results.csv", "results.md")),
}

KINDS: dict[str, Callable[[], list[Case]]] = {
    "plan": plan_cases, "wpl": wpl_cases, "waypoints_csv": csv_waypoint_cases, "ulog": ulog_cases,
    "record": record_cases, "experiment": experiment_cases, "vehicle": vehicle_cases, "rosbag": rosbag_cases,
}

_CACHE: dict[str, list[Case]] = {}


def corpus(kind: str) -> list[Case]:
    """Every case of one kind (built once per process)."""
    if kind not in _CACHE:
        _CACHE[kind] = KINDS[kind]()
    return _CACHE[kind]


def support_files(folder: Path) -> dict[str, Path]:
    """Valid inputs the ``--vehicle`` commands need besides the vehicle file."""
    folder.mkdir(parents=True, exist_ok=True)
    plan = folder / "good.plan"
    plan.write_bytes(plan_bytes(plan_template()))
    record = folder / "good.csv"
    record.write_bytes(table_bytes(RECORD_COLUMNS[:4], record_rows()[:, :4]))
    return {"plan": plan, "record": record}


# --------------------------------------------------------------------------------------------- the contract
@dataclass(frozen=True)
class Outcome:
    code: int
    error: str  # the error line ("" on success)
    stderr: str


def run_in_process(argv: list[str]) -> Outcome:
    """``refshaper.cli.main(argv)`` with stderr captured; an exception out of it is re-raised with its traceback."""
    from refshaper.cli import main

    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse
            code = int(exc.code or 0)
        except BaseException as exc:  # noqa: BLE001 - reported as the contract's failure
            raise AssertionError(f"refshaper {' '.join(argv)} raised {type(exc).__name__}: {exc}\n"
                                 + traceback.format_exc()) from None
    text = err.getvalue()
    errors = [line for line in text.splitlines() if ": error: " in line]
    return Outcome(code, errors[-1] if errors else "", text)


def leftovers(out: Path) -> list[str]:
    """Partial or old copies of ``out`` beside it (what an interrupted or failed write could leave)."""
    return sorted(p.name for p in out.parent.iterdir() if p.name.startswith(f".{out.name}."))


def judge(case: Case, command: Command, outcome: Outcome, file: Path, out: Path) -> str:
    """Check the contract (module docstring); return ``"refused"`` or ``"result"``, or raise AssertionError."""
    where = f"{command.name} on {case.cls} ({case.label})"
    assert "Traceback" not in outcome.stderr, f"{where}: a traceback:\n{outcome.stderr}"
    assert not leftovers(out), f"{where}: left {leftovers(out)} beside the output"
    if outcome.code == 2:
        lines = outcome.stderr.strip().splitlines()
        errors = [line for line in lines if ": error: " in line]
        assert len(errors) == 1 and lines[-1] == errors[0], f"{where}: not one error line:\n{outcome.stderr}"
        others = [line for line in lines[:-1] if ": warning: " not in line and not line.startswith("running ")]
        assert not others, f"{where}: more than one line:\n{outcome.stderr}"
        assert file.name in errors[0], f"{where}: the error does not name {file.name}: {errors[0]}"
        assert not out.exists(), f"{where}: refused, but {out} exists"
        return "refused"
    assert outcome.code == 0, f"{where}: exit code {outcome.code}:\n{outcome.stderr}"
    assert not case.must_refuse, f"{where}: accepted, but it must be refused"
    missing = [f for f in command.outputs if not (out / f).is_file()]
    assert not missing, f"{where}: exit 0 but {missing} missing from {out}"
    return "result"


def check(case: Case, command: Command, folder: Path, support: dict) -> tuple[str, str]:
    """Materialise ``case`` in ``folder``, run ``command`` on it in process, judge it: ``(verdict, error line)``."""
    folder.mkdir(parents=True, exist_ok=True)
    file = case.materialise(folder)
    out = folder / "out"
    outcome = run_in_process(command.argv(file, out, support))
    return judge(case, command, outcome, file, out), outcome.error


# --------------------------------------------------------------------------------------------- the table
def cell(verdicts: list[str] | None) -> str:
    """A cell of the table: ``exit 2 (refused)``, ``exit 0 (results)``, both, or ``n/a`` (no such case)."""
    if not verdicts:
        return "n/a"
    r, ok = verdicts.count("refused"), verdicts.count("result")
    return f"exit 2 ({r})" if not ok else f"exit 0 ({ok})" if not r else f"exit 2 ({r}), exit 0 ({ok})"


def table(root: Path) -> str:
    """Run the corpus (in process) and return the markdown table input class x command -> outcome."""
    support = support_files(root / "support")
    results: dict[tuple[str, str], list[str]] = {}
    classes: list[str] = []
    for cname, cmd in COMMANDS.items():
        for i, case in enumerate(corpus(cmd.kind)):
            verdict, _ = check(case, cmd, root / cname.replace(" ", "_").replace(".", "") / str(i), support)
            results.setdefault((case.cls, cname), []).append(verdict)
            if case.cls not in classes:
                classes.append(case.cls)
    head = "| input class | " + " | ".join(f"`{c}`" for c in COMMANDS) + " |"
    rows = [head, "|---|" + "---|" * len(COMMANDS)]
    for cls in classes:
        rows.append(f"| {cls} | " + " | ".join(cell(results.get((cls, cname))) for cname in COMMANDS) + " |")
    return "\n".join(rows)


def documented(doc: Path) -> dict[tuple[str, str], str]:
    """The cells of the ``fuzz`` block of ``doc``: (input class, command) -> cell text."""
    text = doc.read_text(encoding="utf-8")
    block = text.split("<!-- fuzz:begin -->", 1)[1].split("<!-- fuzz:end -->", 1)[0]
    rows = [r for r in block.splitlines() if r.startswith("|")]
    commands = [c.strip().strip("`") for c in rows[0].strip("|").split("|")][1:]
    cells = {}
    for r in rows[2:]:
        parts = [c.strip() for c in r.strip("|").split("|")]
        for cname, c in zip(commands, parts[1:]):
            cells[(parts[0], cname)] = c
    return cells


if __name__ == "__main__":  # pragma: no cover
    print("the table is written into docs/reliability.md by: python benchmarks/fuzz_table.py")
