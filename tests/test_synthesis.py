"""Gain synthesis (32)-(35) and k2_bar(U_bar) of (33)."""

import math
import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from refshaper import PAPER_GAINS_39, Bounds, BoundsError, Gains, check_gains, k2_bar, synthesize
from refshaper.constants import GRAVITY
from refshaper.synthesis import k2_min


@st.composite
def admissible_bounds(draw):
    """Bounds that pass their own consistency checks: 0 < X2 < V_bar, U > 0, U_bar > 0."""
    v_max = draw(st.floats(0.5, 50.0))
    x2 = v_max * draw(st.floats(0.02, 0.95))
    u = draw(st.floats(0.2, 10.0))
    u_rate = 10.0 ** draw(st.floats(-1.0, 4.5))
    return Bounds(v_max=v_max, overload_max=u, overload_rate_max=u_rate, ref_speed_max=x2)


def failing(rows):
    return [str(r) for r in rows if not r.holds]


@pytest.mark.filterwarnings("ignore:overload_rate_max U_bar:RuntimeWarning")  # slow-generator notice
@settings(max_examples=50, deadline=None)
@given(b=admissible_bounds())
def test_synthesised_gains_satisfy_27_and_32_to_35(b):
    try:
        g = synthesize(b)
    except BoundsError as e:
        # the only way (32)-(35) can be unsolvable is (33) with k2_bar(U_bar) <= 4.4/(V_bar - X2) ...
        msg = str(e)
        assert msg.startswith("(33) has no solution")
        # ... and the overload rate the message asks for is indeed enough
        need = float(re.search(r"at least ([0-9.eE+-]+)", msg).group(1))
        assert need > b.overload_rate_max
        g = synthesize(Bounds(b.v_max, b.overload_max, need * 1.001, b.ref_speed_max))
        b = Bounds(b.v_max, b.overload_max, need * 1.001, b.ref_speed_max)
    assert failing(check_gains(g, b, jerk=True)) == []
    assert g.check(b.ref_speed_max) == []  # (27) via the Gains method as well
    # the consequences the synthesis promises: (29) <= V_bar and (31) <= 3 g U
    assert g.speed_bound() <= b.v_max * (1 + 1e-12)
    assert g.accel_bound() <= b.accel_max * (1 + 1e-12)


@settings(max_examples=30, deadline=None)
@given(b=admissible_bounds(), k1f=st.floats(0.01, 0.99), m2f=st.floats(0.01, 1.0), extra=st.floats(1.01, 20.0))
def test_explicit_k2_and_fractions_satisfy_32_to_35(b, k1f, m2f, extra):
    k2 = k2_min(b) * extra
    g = synthesize(b, k2=k2, k1_fraction=k1f, m2_fraction=m2f)
    assert g.k2 == k2
    assert failing(check_gains(g, b)) == []  # jerk not enforced with an explicit k2


def test_k2_min_33():
    b = Bounds(4.0, 2.0, 800.0, 2.0)
    assert k2_min(b) == pytest.approx(2.2)  # 4.4 / (4 - 2)
    with pytest.raises(BoundsError, match=r"\(33\) fails: k2 = 2"):
        synthesize(b, k2=2.0)


def test_paper_gains_39_are_admissible_for_a_slow_vehicle():
    # (39) was chosen "on the basis of (32)-(35)" for X2 = 2 (the polyline (38)); with V_bar = 4, U = 2 every
    # inequality holds (hand check: 4 <= 1.25*4 - 0.275 = 4.725; 4 < 6*9.8*2/(4*6) = 4.9; 22 <= 73.5 - 40 = 33.5)
    b = Bounds(4.0, 2.0, 800.0, 2.0)
    assert failing(check_gains(PAPER_GAINS_39, b, jerk=True)) == []
    # ... but not with U = 1.5: k1 = 4 > 6*9.8*1.5/24 = 3.675
    bad = failing(check_gains(PAPER_GAINS_39, Bounds(4.0, 1.5, 800.0, 2.0)))
    assert any(r.startswith("(35) 0 < k1") for r in bad)


def test_k2_bar_sits_on_the_jerk_limit():
    b = Bounds(5.0, 2.0, 2000.0, 2.0)
    kb = k2_bar(b)
    assert kb > k2_min(b)
    from refshaper.synthesis import _dependent_gains

    at = _dependent_gains(b, kb, 0.05, 0.9, 0.5).jerk_bound(b.ref_speed_max)
    above = _dependent_gains(b, kb * 1.001, 0.05, 0.9, 0.5).jerk_bound(b.ref_speed_max)
    assert at <= b.jerk_max and at == pytest.approx(b.jerk_max, rel=1e-6)
    assert above > b.jerk_max
    g = synthesize(b)  # k2 = k2_bar - alpha (text after (36))
    assert g.k2 == pytest.approx(kb - 0.05, rel=1e-9)
    assert g.m1 == pytest.approx(2.75 / g.k2 + 1.25 * 2.0 + 0.05, rel=1e-12)  # lower end of (34) + alpha


def test_k2_bar_grows_with_the_overload_rate():
    ks = [k2_bar(Bounds(5.0, 2.0, ur, 2.0)) for ur in (500.0, 1000.0, 2000.0, 4000.0)]
    assert all(a < b for a, b in zip(ks, ks[1:]))


def test_k2_bar_is_nan_when_no_k2_meets_the_jerk_limit():
    b = Bounds(5.0, 2.0, 1e-3, 2.0)
    assert math.isnan(k2_bar(b))
    with pytest.raises(BoundsError, match=r"\(33\) has no solution.*raise overload_rate_max to at least"):
        synthesize(b, k1_fraction=0.5)


@pytest.mark.parametrize("kw, match", [
    (dict(alpha=0.0), "alpha"),
    (dict(alpha=math.nan), "alpha"),
    (dict(k1_fraction=1.0), "k1_fraction"),
    (dict(k1_fraction=-0.1), "k1_fraction"),
    (dict(m2_fraction=1.5), "m2_fraction"),
    (dict(k2=math.inf), "k2"),
])
def test_bad_options(kw, match):
    with pytest.raises(BoundsError, match=match):
        synthesize(Bounds(5.0, 2.0, 2000.0, 2.0), **kw)


def test_synthesize_needs_bounds():
    with pytest.raises(BoundsError, match="Bounds"):
        synthesize((5.0, 2.0, 2000.0, 2.0))


def test_check_gains_labels_and_failure():
    b = Bounds(4.0, 2.0, 800.0, 2.0)
    rows = check_gains(Gains(4, 4, 40, 10), b)  # m2 = 40 > 33.5, and (31): 32 + 27.36 = 59.36 > 58.8
    bad = failing(rows)
    assert any("(35) 0.625 m1 k1 X2 < m2" in r for r in bad)
    assert any(r.startswith("(31)") for r in bad)
    assert 3 * GRAVITY * 2.0 == pytest.approx(58.8)
