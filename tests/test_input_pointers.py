"""A file given to the wrong command gets one line that names the command that reads it, and one fault gets one
wording whichever command meets it (a NaN in a CSV from ``smooth`` and from ``compare --input``)."""

from __future__ import annotations

import numpy as np
import pytest

from refshaper.cli import main

from test_docs_toml import MISSION


def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err.strip()


@pytest.mark.parametrize("name, content, says", [
    ("m.plan", None, "a mission, not a record: use refshaper smooth m.plan --out DIR"),
    ("m.txt", b"QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t47.0\t8.0\t0\t1\n", "a mission, not a record: use refshaper smooth"),
    ("f.ulg", b"ULog\x01\x125" + bytes(64), "a PX4 log, not a record: use refshaper smooth f.ulg --out DIR"),
    ("w.csv", b"x,y,z\n0,0,0\n1,1,1\n", "a CSV of waypoints (x,y,z without times) is a mission: use refshaper smooth"),
])
def test_compare_input_points_a_mission_to_smooth(name, content, says, tmp_path, capsys):
    path = tmp_path / name
    path.write_bytes(MISSION.read_bytes() if content is None else content)
    assert main(["compare", "--input", str(path), "--out", str(tmp_path / "o")]) == 2
    err = _one_line(capsys)
    assert says in err and ("t,x,y,z" in err) and not (tmp_path / "o").exists()


def test_one_nan_one_wording(tmp_path, capsys):
    t = np.arange(0.0, 3.0, 0.01)
    a = np.column_stack([t, t, np.sin(t), np.full_like(t, 5.0)])
    a[50, 1] = np.nan
    path = tmp_path / "nan.csv"
    np.savetxt(path, a, delimiter=",", header="t,x,y,z", comments="")
    said = []
    for argv in (["smooth", str(path)], ["compare", "--input", str(path)]):
        assert main([*argv, "--out", str(tmp_path / "o")]) == 2
        said.append(_one_line(capsys).split(": error: ", 1)[1])
    assert said[0] == said[1] == f"{path}: line 52: column x is not finite (nan): remove the sample or fill it in"
