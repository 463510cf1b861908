"""The strict acceleration budget for missions: the overload the smoothed reference needs stays within U.

Reference: docs/k2_bar.md, section 5 (the paper's (31) ||dx2|| <= 3 g U does not imply ||w|| <= U).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from refshaper.cli import main
from refshaper.methods.generator.constraints import check_run
from refshaper.errors import InputError
from refshaper.missions import smooth_mission
from refshaper.missions.readers.qgc_plan import read_plan
from refshaper.vehicles.vehicle import PRESETS, Vehicle

BOX = Path(__file__).parent / "data" / "missions" / "px4_MC_mission_box.plan"
#: The paper's generator on refshaper 0.1's default vehicle (U = 2 g), the setting these figures were taken in.
VEHICLE = PRESETS["refshaper-0.1"]


def _overload(res):
    return next(c for c in check_run(res, bounds=res.bounds, gains=res.gains).checks if c.name == "overload")


def test_strict_budget_keeps_the_needed_overload_within_U():
    mission = read_plan(BOX)
    paper = smooth_mission(mission, vehicle=VEHICLE, shaper="paper")
    strict = smooth_mission(mission, vehicle=VEHICLE.replace(overload_norm="strict"), shaper="paper")
    # the paper's budget 3 g U lets the reference ask for more than U (here 2.12 g against U = 2 g, at takeoff) ...
    assert not _overload(paper).holds
    # ... the strict budget g (U - 1)/sqrt 3 guarantees it, at the price of a slower, wider path
    assert _overload(strict).holds
    assert strict.gains.accel_bound() <= 9.8 * (VEHICLE.overload_max - 1) / 3**0.5 * (1 + 1e-12)
    assert strict.limits_check.max_corner_deviation_m > paper.limits_check.max_corner_deviation_m


def test_strict_needs_more_than_one_g():
    with pytest.raises(InputError, match="needs overload_max > 1 g"):
        Vehicle(overload_max=0.9, overload_norm="strict")
    with pytest.raises(InputError, match='must be "strict" or "paper"'):
        Vehicle(overload_norm="fast")


def test_cli_option(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["smooth", str(BOX), "--out", str(out), "--overload-norm", "strict", "--no-plots", "--shaper", "paper",
                 "--vehicle", "refshaper-0.1"]) == 0
    assert "max corner deviation" in capsys.readouterr().out
    assert (out / "reference.csv").exists()
