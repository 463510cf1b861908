"""`smooth --closed-loop`: the paper's aircraft model (1) flies a horizontal mission; a vertical start is refused."""

from __future__ import annotations

import numpy as np
import pytest

from refshaper.cli import main
from refshaper.errors import FlightModeError
from refshaper.missions import smooth_mission
from refshaper.missions.csv_waypoints import read_csv_waypoints


def _csv(tmp_path, rows):
    p = tmp_path / "m.csv"
    p.write_text("x,y,z\n" + "\n".join(",".join(str(v) for v in r) for r in rows) + "\n")
    return p


def test_horizontal_mission_flies_closed_loop(tmp_path):
    mission = read_csv_waypoints(_csv(tmp_path, [(0, 0, 50), (100, 0, 50), (100, 100, 50)]))
    res = smooth_mission(mission, closed_loop=True)
    loop = res.closed_loop
    assert loop is not None and loop.info["completed"]
    # the plant (1) under (37) follows the generator's reference closely (the loop is exactly linear on (6))
    assert np.max(np.abs(loop.y1 - loop.x1)) < 0.05
    assert np.all(loop.flight[:, 0] > 0)  # V > 0 throughout


def test_vertical_start_is_refused_with_the_reason(tmp_path):
    mission = read_csv_waypoints(_csv(tmp_path, [(0, 0, 0), (0, 0, 20), (50, 0, 20)]))
    with pytest.raises(FlightModeError, match="no horizontal speed"):
        smooth_mission(mission, closed_loop=True)


def test_cli_closed_loop_writes_its_csv(tmp_path):
    out = tmp_path / "o"
    assert main(["smooth", str(_csv(tmp_path, [(0, 0, 50), (100, 0, 50)])), "--out", str(out), "--closed-loop",
                 "--no-plots"]) == 0
    assert (out / "closed_loop.csv").exists()
