"""`smooth --closed-loop`: a multicopter mission flies with the point-mass multicopter (the default vehicle since
0.2.0); the paper's aircraft model (1) flies a horizontal mission of a fixed-wing vehicle and refuses a vertical
start."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from refshaper.cli import main
from refshaper.errors import FlightModeError
from refshaper.missions import smooth_mission
from refshaper.missions.readers.csv_waypoints import read_csv_waypoints
from refshaper.missions.readers.qgc_plan import read_plan
from refshaper.vehicles.multicopter import MulticopterResult
from refshaper.vehicles.vehicle import PRESETS

BOX = Path(__file__).parent / "data" / "missions" / "px4_MC_mission_box.plan"


def _csv(tmp_path, rows):
    p = tmp_path / "m.csv"
    p.write_text("x,y,z\n" + "\n".join(",".join(str(v) for v in r) for r in rows) + "\n")
    return p


def test_the_box_mission_flies_closed_loop_with_the_multicopter():
    res = smooth_mission(read_plan(BOX), closed_loop=True)
    loop = res.closed_loop
    assert isinstance(loop, MulticopterResult)
    eff = loop.effort()
    # takeoff, the box at 10 m, landing: flown within 0.3 m of the reference, well inside the tilt and thrust limits
    assert eff["max_deviation_m"] < 0.3 and eff["rms_deviation_m"] < 0.1
    assert eff["max_tilt_deg"] < 0.5 * eff["tilt_max_deg"] and eff["limited_share"] == 0.0
    assert eff["min_thrust_g"] > eff["thrust_min_g"] and eff["max_thrust_g"] < eff["thrust_max_g"]
    assert np.abs(loop.position[-1] - res.mission.positions[-1]).max() < 0.05  # landed on the landing point
    cl = res.limits_check.extra["closed_loop"]
    assert cl["max_corner_deviation_m"] < 2.0  # the flown path passes each corner inside its acceptance radius
    assert "Closed loop" in res.limits_check.to_markdown()


def test_a_vertical_start_flies_with_the_multicopter(tmp_path):
    mission = read_csv_waypoints(_csv(tmp_path, [(0, 0, 0), (0, 0, 20), (50, 0, 20)]))
    loop = smooth_mission(mission, closed_loop=True).closed_loop
    assert loop.deviation.max() < 0.3 and loop.position[:, 1].max() == pytest.approx(20.0, abs=0.1)


def test_horizontal_mission_flies_closed_loop_with_the_aircraft(tmp_path):
    mission = read_csv_waypoints(_csv(tmp_path, [(0, 0, 50), (100, 0, 50), (100, 100, 50)]))
    for shaper in ("paper", "tracker"):
        res = smooth_mission(mission, vehicle=PRESETS["paper-aircraft"], shaper=shaper, closed_loop=True)
        loop = res.closed_loop
        # the tracker stops the reference at the end, where the aeroplane leaves its flight mode (V = 0): flown so far
        assert loop.info["completed"] or loop.info["stopped_with_the_reference"] > res.path.duration - 1.0
        # the plant (1) under (37) follows the reference closely (the loop is exactly linear on (6))
        assert np.max(np.abs(loop.y1 - loop.x1)) < 0.05
        assert np.all(loop.flight[:, 0] > 0)  # V > 0 throughout
        assert res.limits_check.extra["closed_loop"]["effort"]["max_overload_g"] > 0


def test_vertical_start_is_refused_by_the_aircraft_with_the_reason(tmp_path):
    mission = read_csv_waypoints(_csv(tmp_path, [(0, 0, 0), (0, 0, 20), (50, 0, 20)]))
    with pytest.raises(FlightModeError, match="no horizontal speed.*multicopter"):
        smooth_mission(mission, vehicle=PRESETS["paper-aircraft"], shaper="paper", closed_loop=True)


def test_cli_closed_loop_writes_its_csv(tmp_path):
    out = tmp_path / "o"
    assert main(["smooth", str(_csv(tmp_path, [(0, 0, 50), (100, 0, 50)])), "--out", str(out), "--closed-loop",
                 "--no-plots"]) == 0
    head = (out / "closed_loop.csv").read_text().splitlines()[0]
    assert head == "t,y_L,y_H,y_Z,tilt_deg,thrust_g,limited"
    rep = json.loads((out / "limits.json").read_text())
    assert rep["extra"]["closed_loop"]["effort"]["max_tilt_deg"] < 45
