"""What a vehicle would fly (issue 14): loiter circles on closed forms, acceptance radii as corner allowances, holds,
vertical limits on a climb and a descent, the vehicle presets, the plan within the limits.

The fixtures named refshaper_*.plan in tests/data/missions are ours (see LICENSE.md there).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from refshaper import Limits
from refshaper.errors import InputError
from refshaper.missions import (
    Mission,
    Waypoint,
    read_plan,
    smooth_mission,
)
from refshaper.missions.plan import time_parametrise
from refshaper.vehicles.vehicle import (
    DEFAULT_VEHICLE,
    PRESETS,
    Vehicle,
    load_vehicle,
    vehicle_preset,
)

DATA = Path(__file__).parent / "data" / "missions"


def _plan(name: str) -> dict:
    return json.loads((DATA / name).read_text())


# ------------------------------------------------------------------------------------------ loiters
@pytest.fixture(scope="module")
def loiters():
    m = read_plan(DATA / "refshaper_loiters.plan")
    v = DEFAULT_VEHICLE
    tp = time_parametrise(m, default_speed=v.default_speed, ref_speed_cap=v.ref_speed_max, limits=v.limits(),
                          acceptance_radius=v.acceptance_radius, corner_accel=v.corner_accel)
    return m, tp


def _swept(tp, o, n=4001):
    t = np.linspace(o.t_start, o.t_end, n)
    p = tp.sample(t) - np.asarray(o.centre)
    angle = np.unwrap(np.arctan2(p[:, 2], p[:, 0]))  # from North towards East: increasing = clockwise from above
    return p, angle[-1] - angle[0], t


def test_loiter_turns_on_a_closed_form(loiters):
    _m, tp = loiters
    o = next(o for o in tp.orbits if o.item == "1")  # NAV_LOITER_TURNS: 2 turns, radius +15 m (clockwise)
    p, swept, _ = _swept(tp, o)
    assert np.hypot(p[:, 0], p[:, 2]) == pytest.approx(15.0, abs=1e-9)  # on the circle, at its altitude
    assert p[:, 1] == pytest.approx(0.0, abs=1e-9)
    assert swept == pytest.approx(2 * 2 * math.pi, rel=1e-9)  # two turns, clockwise
    # the speed on the circle: the limits allow sqrt(0.5 a r) (half the acceleration is centripetal) on every axis
    assert o.speed == pytest.approx(math.sqrt(0.5 * 3.0 * 0.8 * 15.0 / 0.8), rel=1e-9)


def test_loiter_time_on_a_closed_form(loiters):
    _m, tp = loiters
    o = next(o for o in tp.orbits if o.item == "3")  # NAV_LOITER_TIME: 20 s, radius -10 m (counter-clockwise)
    p, swept, _ = _swept(tp, o)
    assert np.hypot(p[:, 0], p[:, 2]) == pytest.approx(10.0, abs=1e-9)
    # counter-clockwise; the circle's length is the loiter time at the circle's speed
    assert swept == pytest.approx(-20.0 * o.speed / 10.0, rel=1e-9)
    assert not o.clockwise


def test_loiter_to_alt_climbs_on_a_helix_at_the_vertical_limit(loiters):
    _m, tp = loiters
    o = next(o for o in tp.orbits if o.item == "4")  # NAV_LOITER_TO_ALT: radius +12 m in param2, from 30 m to 50 m
    p, swept, t = _swept(tp, o)
    assert np.hypot(p[:, 0], p[:, 2]) == pytest.approx(12.0, abs=1e-9) and swept > 0
    assert p[0, 1] == pytest.approx(0.0, abs=1e-9) and p[-1, 1] == pytest.approx(20.0, abs=1e-9)
    v = tp.velocity(t)
    assert v[:, 1].max() == pytest.approx(3.0, rel=1e-3)  # climbing at the climb limit while circling


def test_acceptance_radius_hold_and_rtl(loiters):
    m, _tp = loiters
    wp = m.waypoints[3]
    assert (wp.item, wp.acceptance) == ("2", 5.0)
    r = smooth_mission(m)
    dev = r.limits_check.waypoints[3]
    assert dev.allowance_m == 5.0 and dev.within and dev.deviation_m > 1.0  # the corner is cut inside its radius
    assert m.waypoints[6].hold == 5.0  # items 5 and 6 at one position: one hold of 2 + 3 s
    assert [w.kind for w in m.waypoints[-2:]] == ["rtl", "rtl"] and m.positions[-1].tolist() == [0.0, 0.0, 0.0]
    assert r.limits_check.all_within and {o.item for o in r.limits_check.orbits} == {"1", "3", "4"}
    assert max(o.max_radial_deviation_m for o in r.limits_check.orbits) < 0.1


def test_vertical_limits_on_a_climb_and_a_descent():
    m = Mission((Waypoint((0, 0, 0)), Waypoint((0, 60, 0)), Waypoint((0, 60, 30)), Waypoint((0, 0, 30), kind="land")))
    r = smooth_mission(m)
    up, down = r.velocity[:, 1].max(), r.velocity[:, 1].min()
    # a 60 m climb at the climb limit (3 m/s, not the 5 m/s leg speed), the landing at the descent limit (1.5 m/s)
    assert up == pytest.approx(3.0, rel=1e-6) and down == pytest.approx(-1.5, rel=1e-6)
    assert np.abs(r.acceleration[:, 1]).max() <= 3.0 * (1 + 1e-9) and r.limits_check.all_within
    # the horizontal leg planned at the leg speed (5 m/s), flown within v_max 12
    assert np.abs(r.path.velocity(r.t)[:, 2]).max() == pytest.approx(5.0, rel=1e-9)
    assert np.abs(r.velocity[:, 2]).max() < 12.0
    # the plan: 60 m at 3 m/s and 60 m at 1.5 m/s take at least 20 s and 40 s
    assert r.path.duration > 20.0 + 6.0 + 40.0


def test_presets_and_their_limits():
    assert DEFAULT_VEHICLE is PRESETS["px4-multicopter"]
    lim = DEFAULT_VEHICLE.limits()
    lo, hi, acc, jerk = lim.per_axis(3)
    assert hi.tolist() == [12.0, 3.0, 12.0] and lo.tolist() == [-12.0, -1.5, -12.0]
    assert acc.tolist() == [3.0, 3.0, 3.0] and jerk.tolist() == [4.0, 4.0, 4.0]
    fw = vehicle_preset("px4-fixed-wing")
    assert (fw.kind, fw.v_max, fw.default_speed, fw.v_up_max, fw.accel_vertical_max) == ("fixed_wing", 20.0, 15.0, 5.0,
                                                                                         7.0)
    paper = PRESETS["paper-aircraft"]
    assert paper.bounds(1.0).overload_max == 2.0 and paper.accel_max == pytest.approx(3 * 9.8 * 2)
    # the paper generator's bounds derived from the limits when the vehicle gives none: 3 g U = a, g U_bar/sqrt 3 = j
    b = DEFAULT_VEHICLE.bounds(5.0)
    assert b.accel_max == pytest.approx(3.0) and b.jerk_max == pytest.approx(4.0)
    with pytest.raises(InputError, match="unknown vehicle 'hexa'"):
        vehicle_preset("hexa")


def test_vehicle_file_keys_are_the_limits_names(tmp_path):
    f = tmp_path / "v.toml"
    f.write_text('base = "px4-fixed-wing"\naccel_max = 5\njerk_max = 6\nv_up_max = 4\nv_down_max = 2\n'
                 'accel_vertical_max = 3\noverload_max = 1.5\n')
    v = load_vehicle(f)
    assert (v.kind, v.v_max, v.accel_max, v.jerk_max, v.v_up_max, v.v_down_max, v.accel_vertical_max) == (
        "fixed_wing", 20.0, 5.0, 6.0, 4.0, 2.0, 3.0)
    assert v.overloads()[:2] == (1.5, pytest.approx(math.sqrt(3) * 6.0 / 9.8))  # U given, U_bar derived
    assert load_vehicle("paper-aircraft") is PRESETS["paper-aircraft"]
    with pytest.raises(InputError, match="bracket the weight"):
        Vehicle(thrust_min=1.2, thrust_max=1.5)
    with pytest.raises(InputError, match="kind must be one of"):
        Vehicle(kind="blimp")


# ------------------------------------------------------------------------------------------ the timed reference
def test_the_plan_keeps_every_component_within_the_limits():
    m = read_plan(DATA / "refshaper_survey_v5.plan")
    lim = Limits(12.0, 3.0, 4.0, v_up_max=3.0, v_down_max=1.5, accel_vertical_max=3.0, vertical_axis=1)
    tp = time_parametrise(m, default_speed=5.0, ref_speed_cap=10.0, limits=lim, acceptance_radius=2.0,
                          corner_accel=1.5)
    t = np.arange(0.0, tp.duration + 1.0, 0.005)
    x, v, a = tp.sample(t), tp.velocity(t), tp.acceleration(t)
    assert np.abs(np.diff(x, axis=0)).max() < 0.05  # continuous
    assert v[:, 1].max() <= 3.0 + 1e-9 and v[:, 1].min() >= -1.5 - 1e-9 and np.abs(v).max() <= 5.0 + 1e-9
    assert np.abs(a).max() <= 3.0 + 1e-9
    # the velocity is the derivative of the position, the acceleration that of the velocity (continuous velocity:
    # corners are cut by arcs, loiters entered at rest)
    assert np.abs(np.gradient(x, t, axis=0) - v).max() < 0.02
    assert np.abs(np.diff(v, axis=0)).max() < 0.05
    assert tp.end == pytest.approx([0.0, 0.0, 0.0], abs=1e-9)
