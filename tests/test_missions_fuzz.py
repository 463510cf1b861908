"""Fuzzing every reader: random bytes and mutated real files give InputError or a valid result, never
another exception."""

from __future__ import annotations

import json
from pathlib import Path

from conftest import SHARED_DATA

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from refshaper.errors import InputError
from refshaper.missions import Mission
from refshaper.missions import read_file as load_input
from refshaper.missions.readers.ulog import LogStreams, read_ulog

DATA = Path(__file__).parent / "data" / "missions"
REAL = {p.name: p.read_bytes() for p in sorted(DATA.iterdir()) if p.suffix != ".md"}
ULOG = SHARED_DATA / "ulog" / "pyulog_sample_px4_events.ulg"
FUZZ = settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                        HealthCheck.too_slow])


def _check_mission(m) -> None:
    assert isinstance(m, Mission)
    p = m.positions
    assert len(m) >= 2 and np.all(np.isfinite(p))
    assert np.all(np.linalg.norm(np.diff(p, axis=0), axis=1) > 0)


def _load(tmp_path, name: str, data: bytes):
    f = tmp_path / name
    f.write_bytes(data)
    try:
        out = load_input(f)
    except InputError as exc:
        assert "\n" not in str(exc)
        return None
    if isinstance(out, LogStreams):
        return out
    _check_mission(out)
    return out


@st.composite
def mutated(draw, original: bytes):
    """A real file with a few bytes flipped, inserted, deleted, or cut short."""
    data = bytearray(original)
    for _ in range(draw(st.integers(1, 6))):
        op = draw(st.sampled_from(["flip", "insert", "delete", "truncate", "digit"]))
        if not data:
            break
        i = draw(st.integers(0, len(data) - 1))
        if op == "flip":
            data[i] = draw(st.integers(0, 255))
        elif op == "insert":
            data[i:i] = draw(st.binary(min_size=1, max_size=8))
        elif op == "delete":
            del data[i : i + draw(st.integers(1, 20))]
        elif op == "truncate":
            del data[i:]
        else:  # change a digit: keeps the syntax, changes numbers (coordinates, commands, versions)
            digits = [k for k, c in enumerate(data) if chr(c).isdigit()]
            if digits:
                data[draw(st.sampled_from(digits))] = ord(str(draw(st.integers(0, 9))))
    return bytes(data)


@FUZZ
@given(st.binary(max_size=400), st.sampled_from([".plan", ".waypoints", ".txt", ".csv"]))
def test_random_bytes(tmp_path_factory, data, ext):
    _load(tmp_path_factory.mktemp("f"), "x" + ext, data)


@FUZZ
@given(st.data())
def test_mutated_real_missions(tmp_path_factory, data):
    name = data.draw(st.sampled_from(sorted(REAL)))
    _load(tmp_path_factory.mktemp("m"), name, data.draw(mutated(REAL[name])))


_JSON = st.recursive(st.none() | st.booleans() | st.integers(-10**6, 10**6) | st.floats() | st.text(max_size=5),
                     lambda c: st.lists(c, max_size=4) | st.dictionaries(st.text(max_size=5), c, max_size=4),
                     max_leaves=10)


@FUZZ
@given(st.data())
def test_plan_with_random_json_values(tmp_path_factory, data):
    """Replace one value anywhere in a real plan by arbitrary JSON (NaN and Infinity included)."""
    name = data.draw(st.sampled_from([n for n in REAL if n.endswith(".plan")]))
    root = json.loads(REAL[name])
    paths = []

    def walk(node, path):
        paths.append(path)
        if isinstance(node, dict):
            for k, v in node.items():
                walk(v, path + [k])
        elif isinstance(node, list):
            for i, v in enumerate(node):
                walk(v, path + [i])

    walk(root, [])
    path = data.draw(st.sampled_from(paths[1:]))
    node = root
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = data.draw(_JSON)
    _load(tmp_path_factory.mktemp("j"), name, json.dumps(root).encode())


@st.composite
def csv_text(draw):
    header = draw(st.sampled_from(["x,y,z", "lat,lon,alt", "x,y,z,speed", "speed,lat,lon,alt"]))
    ncol = header.count(",") + 1
    cell = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr), st.integers(-200, 200).map(str),
                     st.just(""), st.text(max_size=3))
    rows = draw(st.lists(st.lists(cell, min_size=ncol - 1, max_size=ncol + 1), max_size=6))
    return (header + "\n" + "\n".join(",".join(r) for r in rows)).encode()


@FUZZ
@given(csv_text())
def test_random_csv(tmp_path_factory, data):
    _load(tmp_path_factory.mktemp("c"), "w.csv", data)


@pytest.mark.skipif(not ULOG.exists(), reason=f"the sample PX4 log {ULOG} is absent (no shared data folder)")
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.data())
def test_mutated_ulog(tmp_path_factory, data):
    raw = ULOG.read_bytes()[:300_000]  # the header, definitions and the first seconds of data
    f = tmp_path_factory.mktemp("u") / "x.ulg"
    f.write_bytes(data.draw(mutated(raw)))
    try:
        out = read_ulog(f)
    except InputError as exc:
        assert "\n" not in str(exc)
        return
    for s in (out.setpoint, out.local_position):
        if s is not None:
            assert np.all(np.diff(s.t) > 0) and s.position.shape == (len(s), 3)
