"""QGC complex items from their flown Items and their refusals, the loiter items, acceptance radii, RTL (issue 14):
what the readers make of a plan.

The fixtures named refshaper_*.plan in tests/data/missions are ours (see LICENSE.md there).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from refshaper.errors import InputError
from refshaper.missions import Waypoint, read_file as load_input, parse_plan, read_plan
from refshaper.missions.model import Orbit

DATA = Path(__file__).parent / "data" / "missions"


def _plan(name: str) -> dict:
    return json.loads((DATA / name).read_text())


# ------------------------------------------------------------------------------------------ complex items
@pytest.mark.parametrize("name", ["refshaper_survey_v5.plan", "refshaper_survey_v4.plan", "refshaper_corridor_v2.plan"])
def test_complex_items_are_flown_from_their_items(name):
    m = read_plan(DATA / name)
    d = _plan(name)
    items = d["mission"]["items"][1]["TransectStyleComplexItem"]["Items"]
    flown = [it for it in items if it["command"] == 16]
    inner = [w for w in m.waypoints if w.item and w.item.startswith("1.")]
    # every NAV_WAYPOINT of Items is a waypoint, in order, turnaround legs included (8: 2 transects + 4 turnarounds)
    assert [w.item for w in inner] == [f"1.{items.index(it)}" for it in flown] and len(inner) == 8
    assert all(w.position[1] == pytest.approx(30.0) for w in inner)
    # the speed change inside Items sets the survey legs' speed; the camera commands are skipped and reported
    assert all(w.speed == 4.0 for w in inner)
    assert [s.command for s in m.skipped] == [206, 206]
    # the display points are kept apart, for plots: moving them moves no waypoint
    (label, pts), = m.display
    assert len(pts) == 4 and "item 1" in label
    d["mission"]["items"][1]["TransectStyleComplexItem"]["VisualTransectPoints"] = [[47.01, 8.01], [47.02, 8.0]]
    moved = parse_plan(json.dumps(d))
    assert np.array_equal(moved.positions, m.positions) and len(moved.display[0][1]) == 2


REFUSED = {
    "refshaper_structure_scan_v3.plan": r"item 1: complex item \"StructureScan\" stores no flown items",
    "refshaper_survey_no_items.plan": r"item 1 \(survey\): has no TransectStyleComplexItem.Items",
    "refshaper_survey_v6.plan": r"item 1 \(survey\): 'version' 6 is not one QGroundControl writes \(flown: 4, 5\)",
    "refshaper_survey_v3.plan": r"item 1 \(survey\): 'version' 3 stores no flown items",
    "refshaper_corridor_v3.plan": r"item 1 \(CorridorScan\): 'version' 3 .*\(flown: 2\)",
    "refshaper_transect_style_v3.plan": r"item 1 \(survey\): TransectStyleComplexItem.version 3 is not supported",
    "refshaper_survey_bad_items.plan": r"item 1 \(survey\): TransectStyleComplexItem.Items\[3\] \(item 1.3\) has no "
                                       r"'params'",
}


@pytest.mark.parametrize("name", sorted(REFUSED))
def test_complex_item_refusals_name_the_item_and_the_field(name):
    with pytest.raises(InputError, match=REFUSED[name]) as exc:
        load_input(DATA / name)
    assert "\n" not in str(exc.value) and name in str(exc.value)


@pytest.mark.parametrize("change, message", [
    (lambda c: c.update(Items={}), r"Items must be a list"),
    (lambda c: c.update(Items=[]), r"Items is empty"),
    (lambda c: c["Items"].__setitem__(0, [1, 2]), r"Items\[0\] must be a SimpleItem object"),
    (lambda c: c["Items"][1].__setitem__("type", "ComplexItem"), r"Items\[1\] must be a SimpleItem"),
    (lambda c: c.update(Items=[it for it in c["Items"] if it["command"] != 16]), r"has no waypoint"),
    (lambda c: c.update(version="2"), r"'version' must be an integer"),
    (lambda c: c["VisualTransectPoints"].__setitem__(0, [47.0]), r"VisualTransectPoints\[0\] must be \[lat, lon\]"),
    (lambda c: c["Items"][2].__setitem__("params", [0, 0, 0, None, 47.0, 8.0, "high"]), r"Items\[2\].*param7"),
])
def test_malformed_transect_items_are_refused(change, message):
    d = _plan("refshaper_survey_v5.plan")
    change(d["mission"]["items"][1]["TransectStyleComplexItem"])
    with pytest.raises(InputError, match=message):
        parse_plan(json.dumps(d), source="x.plan")


def test_unknown_complex_type_and_missing_transect_section():
    d = _plan("refshaper_survey_v5.plan")
    d["mission"]["items"][1]["complexItemType"] = "Spiral"
    with pytest.raises(InputError, match=r"complexItemType \"Spiral\" is not known"):
        parse_plan(json.dumps(d), source="x.plan")
    d["mission"]["items"][1]["complexItemType"] = []  # found by tests/test_missions_fuzz.py: was a TypeError
    with pytest.raises(InputError, match=r"complexItemType \[\] is not known"):
        parse_plan(json.dumps(d), source="x.plan")
    d = _plan("refshaper_survey_v5.plan")
    del d["mission"]["items"][1]["TransectStyleComplexItem"]
    with pytest.raises(InputError, match="has no 'TransectStyleComplexItem'"):
        parse_plan(json.dumps(d), source="x.plan")


# ------------------------------------------------------------------------------------------ loiter items
def test_loiter_items_become_orbits():
    m = read_plan(DATA / "refshaper_loiters.plan")
    orbits = {w.item: w.orbits[0] for w in m.waypoints if w.orbits}
    assert orbits["1"] == Orbit(15.0, True, turns=2.0, item="1")        # NAV_LOITER_TURNS: 2 turns, +15 m
    assert orbits["3"] == Orbit(10.0, False, duration=20.0, item="3")   # NAV_LOITER_TIME: 20 s, -10 m
    assert orbits["4"] == Orbit(12.0, True, to_height=50.0, item="4")   # NAV_LOITER_TO_ALT: radius in param2
    assert m.waypoints[5].position[1] == 30.0  # LOITER_TO_ALT starts at the current altitude
    assert m.waypoints[3].acceptance == 5.0    # NAV_WAYPOINT param2
    assert m.waypoints[6].hold == 5.0          # items 5 and 6 at one position: one hold of 2 + 3 s


def test_loiter_radius_zero_is_a_hold_and_unlimited_ends_the_mission():
    d = _plan("refshaper_loiters.plan")
    items = d["mission"]["items"]
    items[3]["params"][2] = 0.0   # LOITER_TIME 20 s with radius 0: a 20 s hold at the point
    items[4] = dict(items[4], command=17)  # LOITER_UNLIM, radius param3 = 0: the mission ends there
    m = parse_plan(json.dumps(d), source="x.plan")
    assert m.waypoints[4].hold == 20.0 and not m.waypoints[4].orbits
    assert [s.item for s in m.skipped] == ["5", "6", "7"]




def test_loiter_parameters_out_of_range_are_refused():
    for k, j, value, message in [(1, 0, -1.0, "NAV_LOITER_TURNS turns -1"), (1, 0, 1e300, "NAV_LOITER_TURNS turns"),
                                 (1, 2, 1e300, "NAV_LOITER_TURNS radius"), (3, 0, 1e9, "NAV_LOITER_TIME time"),
                                 (2, 1, -3.0, "acceptance radius -3"), (4, 1, float("inf"), "NAV_LOITER_TO_ALT radius")]:
        d = _plan("refshaper_loiters.plan")
        d["mission"]["items"][k]["params"][j] = value
        text = json.dumps(d).replace("Infinity", "1e999")
        with pytest.raises(InputError, match=message):
            parse_plan(text, source="x.plan")




def test_orbit_and_waypoint_validation():
    with pytest.raises(InputError, match="exactly one of"):
        Orbit(5.0, turns=1.0, duration=2.0)
    with pytest.raises(InputError, match="loiter radius"):
        Orbit(0.0, turns=1.0)
    with pytest.raises(InputError, match="acceptance radius"):
        Waypoint((0, 0, 0), acceptance=-1.0)


# ------------------------------------------------------------------------------------------ vertical limits, LAND


def test_rtl_climbs_to_the_return_altitude_first():
    d = _plan("refshaper_loiters.plan")
    d["mission"]["items"] = [d["mission"]["items"][0], d["mission"]["items"][2], d["mission"]["items"][-1]]
    m = parse_plan(json.dumps(d), source="x.plan", rtl_altitude=45.0)
    assert [tuple(np.round(w.position, 2)) for w in m.waypoints[-3:]] == [(59.99, 45.0, 60.18), (0.0, 45.0, 0.0),
                                                                           (0.0, 0.0, 0.0)]


# ------------------------------------------------------------------------------------------ vehicles
