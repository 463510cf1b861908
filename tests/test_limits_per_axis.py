"""The per-axis limits breakdown (``refshaper.limits.check_limits_per_axis``) and the mission outputs that show it,
with mission-facing names (position, velocity, acceleration, jerk) in the mission's plots and tables."""

from __future__ import annotations

import json

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from refshaper.cli import main
from refshaper.limits import Limits, check_limits, check_limits_per_axis

from test_docs_toml import MISSION


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.2, 3.0))
def test_the_worst_axis_is_check_limits_verdict(seed, scale):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.005, 0.02, 200))
    dx, ddx = scale * rng.standard_normal((200, 3)), scale * rng.standard_normal((200, 3))
    lim = Limits(2.0, 1.5, 40.0, v_up_max=1.0, v_down_max=0.5, accel_vertical_max=1.0, vertical_axis=1)
    whole = check_limits(t, dx, ddx, lim)
    per = check_limits_per_axis(t, dx, ddx, lim)
    for q in range(3):
        assert max(axis[q].ratio for axis in per) == whole[q].ratio
        assert all(axis[q].holds for axis in per) == whole[q].holds
    # the vertical axis against its own limits: a descent of 0.6 m/s breaks v_down_max = 0.5, not v_max = 2
    down = np.zeros((3, 3))
    down[:, 1] = -0.6
    v = check_limits_per_axis([0.0, 1.0, 2.0], down, np.zeros((3, 3)), lim)
    assert [a[0].holds for a in v] == [True, False, True] and v[1][0].limit == 0.5


def test_the_mission_outputs_break_the_limits_down_per_axis(tmp_path):
    out = tmp_path / "o"
    assert main(["smooth", str(MISSION), "--out", str(out)]) == 0
    md = (out / "limits.md").read_text(encoding="utf-8")
    assert "| axis | velocity (m/s) | acceleration (m/s^2) | jerk (m/s^3) |" in md
    for name in ("L (North)", "H (Up)", "Z (East)"):
        assert f"| {name} | " in md
    js = json.loads((out / "limits.json").read_text(encoding="utf-8"))
    assert [a["axis"] for a in js["per_axis"]] == ["L (North)", "H (Up)", "Z (East)"]
    assert max(a["velocity"]["ratio"] for a in js["per_axis"]) == js["checks"][0]["ratio"]
    page = (out / "report.html").read_text(encoding="utf-8")
    assert "Per axis: worst / limit" in page
    for label in ("position - plan (m)", "velocity (m/s)", "acceleration (m/s²)", "jerk (m/s³)"):
        assert label in page
    for paper_name in ("x2 (m/s)", "dx2/dt", "x1 - chi", "smoothed x1"):
        assert paper_name not in page and paper_name not in md
