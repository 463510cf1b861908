"""Every command that reads a file, on the fuzz corpus of ``fuzz_corpus.py``: a result or one line, never a traceback.

Each command runs in process (:func:`refshaper.cli.main`) on every case of its corpus and on hypothesis mutations of
its template; one case per command also runs as a subprocess of the real ``refshaper`` command (exit code, stderr).
The contract is :func:`fuzz_corpus.judge`: exit 0 with a complete output, or exit 2 with one ``error:`` line naming
the file and nothing written; the wording is not judged.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import fuzz_corpus as fc
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import refshaper

SRC = str(Path(refshaper.__file__).resolve().parents[1])
DOCS = Path(__file__).resolve().parents[1] / "docs"


@pytest.fixture(scope="module")
def support(tmp_path_factory):
    return fc.support_files(tmp_path_factory.mktemp("support"))


@pytest.mark.parametrize("command", list(fc.COMMANDS))
def test_every_case_of_the_corpus_ends_in_a_result_or_one_line(command, support, tmp_path):
    cmd = fc.COMMANDS[command]
    verdicts: dict[str, set] = {}
    counted: dict[str, list] = {}
    for i, case in enumerate(fc.corpus(cmd.kind)):
        verdict, _ = fc.check(case, cmd, tmp_path / str(i), support)
        verdicts.setdefault(case.cls, set()).add(verdict)
        counted.setdefault(case.cls, []).append(verdict)
    # every cell of the table in docs/reliability.md (benchmarks/fuzz_table.py writes it) is what the corpus gives
    doc = fc.documented(DOCS / "reliability.md")
    column = {cls: c for (cls, cname), c in doc.items() if cname == command}
    assert column == {cls: fc.cell(counted.get(cls)) for cls in column}, "docs/reliability.md's fuzz table is stale"
    assert set(counted) <= set(column), f"classes missing from the documented table: {set(counted) - set(column)}"
    # every class of issue 11 is in the corpus of every command (times: their analogue where a format has none)
    expected = {"binary garbage", "empty file", "truncated file", "directory", "missing file", "wrong encoding",
                "huge 1e300", "tiny 1e-300", "subnormal 5e-324", "non-finite", "a million rows"}
    if cmd.kind != "vehicle":
        expected |= {"duplicate times", "decreasing times"}
    if cmd.kind == "rosbag":  # a bag of 1e6 messages takes 9 s and 91 MB to write: the cap is tested with a lower one
        expected -= {"a million rows"}
    assert expected <= set(verdicts), f"classes missing from the corpus: {expected - set(verdicts)}"
    for cls in ("binary garbage", "empty file", "directory", "missing file"):
        if not (cls == "empty file" and cmd.kind == "vehicle"):  # the base preset, nothing overridden
            assert verdicts[cls] == {"refused"}


# issue 11's three tracebacks, and one case per command, through the real console command
SUBPROCESS_CASES = [
    ("compare --input", "binary garbage", None),  # was UnicodeDecodeError
    ("compare --input", "huge 1e300", "x"),  # was ValueError from scipy's spline
    ("run FILE.toml", "huge 1e300", "duration = 1e9 (issue 11)"),  # was MemoryError (72.8 TiB)
    ("smooth .plan", "truncated file", None),
    ("smooth .waypoints", "wrong encoding", "utf-16"),
    ("smooth .csv", "non-finite", "nan in z"),
    ("smooth .ulg", "binary garbage", None),
    ("sweep FILE.toml", "directory", None),
    ("smooth --vehicle", "missing file", None),
    ("compare --vehicle", "binary garbage", None),
]


@pytest.mark.parametrize("command,cls,label", SUBPROCESS_CASES)
def test_as_a_subprocess(command, cls, label, support, tmp_path):
    cmd = fc.COMMANDS[command]
    case = next(c for c in fc.corpus(cmd.kind) if c.cls == cls and (label is None or c.label == label))
    if command == "smooth .waypoints":  # the other extension of the format
        case = fc.Case(case.kind, case.cls, case.label, "input.txt", case.data, case.must_refuse)
    file = case.materialise(tmp_path)
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    p = subprocess.run([sys.executable, "-m", "refshaper", *cmd.argv(file, out, support)], capture_output=True,
                       text=True, env=env, timeout=120)
    errors = [line for line in p.stderr.splitlines() if ": error: " in line]
    outcome = fc.Outcome(p.returncode, errors[-1] if errors else "", p.stderr)
    assert fc.judge(case, cmd, outcome, file, out) == "refused"


# ------------------------------------------------------------------------- hypothesis: mutations of the templates
FUZZ = settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                        HealthCheck.too_slow])
EXTREME = st.one_of(st.sampled_from([fc.HUGE, -fc.HUGE, fc.TINY, -fc.TINY, fc.SUBNORMAL, 0.0, -0.0, *fc.NONFINITE]),
                    st.floats(allow_nan=True, allow_infinity=True))


def _numbers_in(kind: str, draw) -> bytes:
    """The template of ``kind`` with one to three values replaced by extreme ones."""
    if kind == "plan":
        plan = fc.plan_template()
        for _ in range(draw(st.integers(1, 3))):
            fc._set(plan, dict(fc.PLAN_FIELDS)[draw(st.sampled_from([f for f, _ in fc.PLAN_FIELDS]))], draw(EXTREME))
        return fc.plan_bytes(plan)
    if kind == "rosbag":
        rows = fc.bag_columns()
        for _ in range(draw(st.integers(1, 3))):
            rows[draw(st.integers(0, rows.shape[0] - 1)), draw(st.integers(0, rows.shape[1] - 1))] = draw(EXTREME)
        data = fc.bag_bytes(rows)
        return fc.bag_bytes(fc.bag_columns()) if data is None else data
    if kind in ("wpl", "waypoints_csv", "record", "ulog"):
        rows = {"wpl": lambda: np.array(fc.wpl_rows(), dtype=float), "waypoints_csv": lambda: np.array(
            fc.csv_waypoint_rows()), "record": fc.record_rows, "ulog": fc.ulog_columns}[kind]()
        for _ in range(draw(st.integers(1, 3))):
            rows[draw(st.integers(0, rows.shape[0] - 1)), draw(st.integers(0, rows.shape[1] - 1))] = draw(EXTREME)
        if kind == "wpl":
            return fc.wpl_bytes(rows.tolist())
        if kind == "ulog":
            return fc.ulog_bytes(rows)
        return fc.table_bytes(fc.CSV_WAYPOINT_COLUMNS if kind == "waypoints_csv" else fc.RECORD_COLUMNS, rows)
    table, fields = ((fc.experiment_table(), fc.EXPERIMENT_FIELDS) if kind == "experiment"
                     else (fc.vehicle_table(), fc.VEHICLE_FIELDS))
    for _ in range(draw(st.integers(1, 3))):
        table = fc._set_dotted(table, draw(st.sampled_from(fields)), draw(EXTREME))
    return fc.toml_bytes(table)


def _template(kind: str) -> bytes:
    return {"plan": lambda: fc.plan_bytes(fc.plan_template()), "wpl": lambda: fc.wpl_bytes(fc.wpl_rows()),
            "waypoints_csv": lambda: fc.table_bytes(fc.CSV_WAYPOINT_COLUMNS, fc.csv_waypoint_rows()),
            "ulog": lambda: fc.ulog_bytes(fc.ulog_columns()),
            "record": lambda: fc.table_bytes(fc.RECORD_COLUMNS, fc.record_rows()),
            "experiment": lambda: fc.toml_bytes(fc.experiment_table()),
            "vehicle": lambda: fc.toml_bytes(fc.vehicle_table()),
            "rosbag": lambda: fc.bag_bytes(fc.bag_columns())}[kind]()


@st.composite
def mutated(draw, kind: str) -> bytes:
    how = draw(st.sampled_from(["numbers", "truncate", "bytes"]))
    if how == "numbers":
        return _numbers_in(kind, draw)
    data = bytearray(_template(kind))
    if how == "truncate":
        return bytes(data[: draw(st.integers(0, len(data)))])
    for _ in range(draw(st.integers(1, 8))):  # flip, insert or delete a few bytes
        i = draw(st.integers(0, len(data) - 1))
        op = draw(st.sampled_from(["flip", "insert", "delete"]))
        if op == "flip":
            data[i] = draw(st.integers(0, 255))
        elif op == "insert":
            data[i:i] = draw(st.binary(min_size=1, max_size=6))
        else:
            del data[i: i + draw(st.integers(1, 12))]
    return bytes(data)


@pytest.mark.parametrize("command", list(fc.COMMANDS))
def test_mutated_templates_end_in_a_result_or_one_line(command, support, tmp_path_factory):
    cmd = fc.COMMANDS[command]
    name = next(c.name for c in fc.corpus(cmd.kind) if c.cls == "empty file")

    @FUZZ
    @given(mutated(cmd.kind))
    def run(data):
        case = fc.Case(cmd.kind, "mutation", "hypothesis", name, data)
        fc.check(case, cmd, tmp_path_factory.mktemp("m"), support)

    run()


# ------------------------------------------------------------------------- what the refusals say
@pytest.mark.parametrize("command", list(fc.COMMANDS))
def test_the_templates_themselves_give_a_result(command, support, tmp_path):
    """The corpus is derived from valid files: its refusals are the bad inputs', not the template's."""
    cmd = fc.COMMANDS[command]
    case = fc.Case(cmd.kind, "template", "valid", next(c.name for c in fc.corpus(cmd.kind) if c.cls == "empty file"),
                   _template(cmd.kind))
    verdict, err = fc.check(case, cmd, tmp_path, support)
    assert verdict == "result", err


def test_refusals_of_the_issue_name_the_line_or_field_and_what_to_do(support, tmp_path):
    record = fc.COMMANDS["compare --input"]
    cases = {c.label: c for c in fc.corpus("record") if c.cls in ("binary garbage", "huge 1e300", "non-finite")}
    _, err = fc.check(cases["random bytes"], record, tmp_path / "a", support)
    assert "line 1" in err and "UTF-8" in err
    _, err = fc.check(cases["x"], record, tmp_path / "b", support)
    assert "line 3" in err and "column x" in err and "s, m and m/s" in err
    _, err = fc.check(cases["nan in vz"], record, tmp_path / "c", support)
    assert "line 9" in err and "column vz" in err
    run = fc.COMMANDS["run FILE.toml"]
    big = next(c for c in fc.corpus("experiment") if c.label == "duration = 1e9 (issue 11)")
    _, err = fc.check(big, run, tmp_path / "d", support)
    # the size, and the largest that fits
    assert "duration = 1e+09 s" in err and "1e+12 samples" in err and "PiB" in err and "duration at most" in err


def test_an_experiment_too_large_is_refused_before_allocating(monkeypatch, tmp_path):
    from refshaper.experiments import check_fits, load_experiment
    from refshaper import _memory

    spec = load_experiment("exp1a")  # 25 s at 1e-4 s: 250001 samples
    assert check_fits(spec) == 250_001
    monkeypatch.setattr(_memory, "available_bytes", lambda: 200 * 1024 * 1024)  # 200 MiB
    with pytest.raises(refshaper.errors.InputError) as exc:
        check_fits(spec)
    largest = 200 * 1024 * 1024 // 1400
    assert f"fit at most {largest:.3g} samples" in str(exc.value)
    assert f"duration at most {(largest - 1) * 1e-4:.4g} s" in str(exc.value)
    with pytest.raises(refshaper.errors.InputError, match="exp1a.toml: duration = 25 s"):
        refshaper.experiments.run_experiment(spec)  # the run itself refuses it too, before allocating


def test_a_sweep_whose_every_run_fails_writes_nothing(support, tmp_path):
    cmd = fc.COMMANDS["sweep FILE.toml"]
    case = next(c for c in fc.corpus("experiment") if c.cls == "huge 1e300" and c.label == "gains.k2")
    verdict, err = fc.check(case, cmd, tmp_path, support)
    assert verdict == "refused" and "every run of the sweep failed (1 of 1)" in err


def test_the_corpus_is_what_it_says(tmp_path):
    """The generators produce what the case names promise (a million rows, the encodings, the extreme values)."""
    by = {(c.kind, c.cls, c.label): c for kind in fc.KINDS for c in fc.corpus(kind)}
    rows = by[("record", "a million rows", "1e6 samples")].data
    assert rows.count(b"\n") == fc.MILLION + 1
    assert by[("record", "wrong encoding", "utf-16")].data[:2] in (b"\xff\xfe", b"\xfe\xff")
    assert b"1e+300" in by[("record", "huge 1e300", "y")].data
    z = [float(r.split(b",")[2]) for r in by[("waypoints_csv", "subnormal 5e-324", "z")].data.splitlines()[1:]]
    assert all(0.0 < v < sys.float_info.min for v in z)  # subnormal
    plan = json.loads(by[("plan", "non-finite", "nan in item.lat")].data)
    assert math.isnan(plan["mission"]["items"][2]["params"][4])
    from refshaper.missions.readers.ulog import read_ulog

    f = tmp_path / "template.ulg"
    f.write_bytes(fc.ulog_bytes(fc.ulog_columns()))
    log = read_ulog(f)
    assert len(log.setpoint) == 300 and np.allclose(log.setpoint.t[:2], [1.0, 1.01])


def test_a_ulog_start_time_beyond_the_samples_integers_is_read(tmp_path):
    """The header's start time is a uint64: one beyond int64 (a mutated log, found by the mutation test above) was an
    OverflowError with a traceback; the times are taken in floats (exact below 2^53 us)."""
    import struct

    from refshaper.missions.readers.ulog import read_ulog

    data = bytearray(fc.ulog_bytes(fc.ulog_columns()))
    data[8:16] = struct.pack("<Q", 2 ** 64 - 1)
    f = tmp_path / "late_start.ulg"
    f.write_bytes(bytes(data))
    log = read_ulog(f)
    assert len(log.setpoint) == 300 and np.all(np.diff(log.setpoint.t) > 0.0)
