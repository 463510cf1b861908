"""Gains (m1, k1, m2, k2) of (30), their a-priori bounds (29), (31), the jerk bound, and Bounds (14), (17)."""

import math

import numpy as np
import pytest

from refshaper import PAPER_GAINS_39, PAPER_GAINS_43, Bounds, BoundsError, Gains
from refshaper.constants import GRAVITY


# --- Gains ------------------------------------------------------------------------------------------
def test_paper_gain_sets():
    # (39) and (43)
    assert (PAPER_GAINS_39.m1, PAPER_GAINS_39.k1, PAPER_GAINS_39.m2, PAPER_GAINS_39.k2) == (4, 4, 22, 10)
    assert (PAPER_GAINS_43.m1, PAPER_GAINS_43.k1, PAPER_GAINS_43.m2, PAPER_GAINS_43.k2) == (4, 1.5, 8, 10)
    assert PAPER_GAINS_39.as_array().tolist() == [4.0, 4.0, 22.0, 10.0]
    assert PAPER_GAINS_39.as_array().dtype == np.float64


@pytest.mark.parametrize("name", ["m1", "k1", "m2", "k2"])
@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf, -math.inf, "x", None])
def test_non_positive_or_non_finite_gain_is_refused_by_name(name, bad):
    kw = dict(m1=4.0, k1=4.0, m2=22.0, k2=10.0)
    kw[name] = bad
    with pytest.raises(BoundsError, match=f"Gains.{name}"):
        Gains(**kw)


def test_gains_are_frozen_and_stored_as_float():
    g = Gains(4, 4, 22, 10)
    assert all(type(v) is float for v in (g.m1, g.k1, g.m2, g.k2))
    with pytest.raises(AttributeError):
        g.m1 = 5.0


def test_speed_and_acceleration_bounds_for_39():
    # (29): 2.2/10 + 0.8*4 = 3.42 ; (31): 0.8*22 + 0.5*4*4*3.42 = 17.6 + 27.36 = 44.96 (hand computation)
    assert PAPER_GAINS_39.speed_bound() == pytest.approx(3.42, abs=1e-12)
    assert PAPER_GAINS_39.accel_bound() == pytest.approx(44.96, abs=1e-12)
    # (43): 3.42 ; 0.8*8 + 0.5*4*1.5*3.42 = 6.4 + 10.26 = 16.66
    assert PAPER_GAINS_43.accel_bound() == pytest.approx(16.66, abs=1e-12)


def test_jerk_bound_by_hand_for_39():
    # docs/k2_bar.md: J = 0.5 m2 k2 (0.8 m2 + 0.5 m1 k1 X2) + 0.5 m1 k1 (2/(3 sqrt3) k1 (S + X2) S + A)
    # (39), X2 = 2: 0.5*220*(17.6 + 16) = 3696 ; 0.5*16*(0.3849*4*5.42*3.42 + 44.96)
    s, a, x2 = 3.42, 44.96, 2.0
    c = 2.0 / (3.0 * math.sqrt(3.0))
    expected = 0.5 * 22 * 10 * (0.8 * 22 + 0.5 * 16 * x2) + 0.5 * 16 * (c * 4 * (s + x2) * s + a)
    assert PAPER_GAINS_39.jerk_bound(2.0) == pytest.approx(expected, rel=1e-14)
    assert expected == pytest.approx(4283.99, abs=0.01)
    # the constant is max |s (1 - s^2)| over |s| < 1 (at s = 1/sqrt 3)
    grid = np.linspace(-1, 1, 200001)
    assert np.max(np.abs(grid * (1 - grid**2))) == pytest.approx(c, rel=1e-9)


def test_jerk_bound_grows_with_every_gain_and_with_x2():
    base = Gains(4, 4, 22, 10)
    j0 = base.jerk_bound(2.0)
    for name in ("m1", "k1", "m2", "k2"):
        kw = dict(m1=4.0, k1=4.0, m2=22.0, k2=10.0)
        kw[name] *= 1.1
        assert Gains(**kw).jerk_bound(2.0) > j0, name
    assert base.jerk_bound(2.5) > j0
    with pytest.raises(BoundsError, match="ref_speed_max"):
        base.jerk_bound(-1.0)


def test_check_27():
    assert PAPER_GAINS_39.check(2.0) == []  # 22 > 0.625*16*2 = 20 ; 4 > 0.275 + 2.5
    assert PAPER_GAINS_43.check(2.0) == []  # 8 > 0.625*6*2 = 7.5
    assert PAPER_GAINS_43.check(2.2)[0].startswith("(27) first")  # 8 < 0.625*6*2.2 = 8.25
    msgs = Gains(2.0, 4.0, 1.0, 10.0).check(2.0)
    assert [m[:12] for m in msgs] == ["(27) first: ", "(27) second:"]
    with pytest.raises(BoundsError):
        PAPER_GAINS_39.check(math.nan)


# --- Bounds -----------------------------------------------------------------------------------------
def test_bounds_derived_limits():
    b = Bounds(v_max=4.0, overload_max=2.0, overload_rate_max=800.0, ref_speed_max=2.0)
    assert b.accel_max == pytest.approx(3 * 9.8 * 2.0)  # (15): 3 g U
    assert b.jerk_max == pytest.approx(9.8 * 800.0 / math.sqrt(3.0))  # docs/k2_bar.md
    assert GRAVITY == 9.8  # the paper's g, not the standard 9.80665


@pytest.mark.parametrize("name", ["v_max", "overload_max", "overload_rate_max", "ref_speed_max"])
@pytest.mark.parametrize("bad", [0.0, -2.0, math.nan, math.inf])
def test_bad_bound_is_refused_by_name(name, bad):
    kw = dict(v_max=4.0, overload_max=2.0, overload_rate_max=800.0, ref_speed_max=2.0)
    kw[name] = bad
    with pytest.raises(BoundsError, match=f"Bounds.{name}"):
        Bounds(**kw)


@pytest.mark.parametrize("x2", [4.0, 5.0])
def test_reference_faster_than_vehicle_is_inconsistent_17(x2):
    # (17): X2 < V_bar
    with pytest.raises(BoundsError, match=r"\(17\)"):
        Bounds(v_max=4.0, overload_max=2.0, overload_rate_max=800.0, ref_speed_max=x2)


def test_14_squared_speed_condition_is_not_enforced():
    # (14) "V_bar^2 < U" compares a squared speed with an overload; a 26 m/s micro-UAV (Table 1) would need
    # U > 676 g. The library deliberately accepts such bounds (docs/k2_bar.md).
    b = Bounds(v_max=26.0, overload_max=2.0, overload_rate_max=3.0, ref_speed_max=20.0)
    assert b.v_max**2 > b.overload_max and b.overload_max**2 > b.overload_rate_max  # violates both of (14)
