"""Gain synthesis (32)-(35) and k2_bar(U_bar) of (33)."""

import math
import re

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from refshaper import PAPER_GAINS_39, Bounds, BoundsError, Gains, check_gains, k2_bar, synthesize
from refshaper.constants import GRAVITY
from refshaper.methods.generator.synthesis import any_input_step, k2_min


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
@pytest.mark.filterwarnings("ignore:the any-input guarantee:RuntimeWarning")  # step notice
@pytest.mark.parametrize("guarantee", ["paper", "any_input"])
@settings(max_examples=50, deadline=None)
@given(b=admissible_bounds())
# found by Hypothesis: the overload rate needed is U_bar itself to 4 digits; the message rounded it to "1", not enough
@example(b=Bounds(v_max=5.006, overload_max=2.876, overload_rate_max=1.0, ref_speed_max=0.979))
# found by Hypothesis: alpha = 0.05 against k2_bar = 0.2255; the gains at k2_bar - alpha broke the jerk bound (33)
@example(b=Bounds(v_max=47.25, overload_max=0.28515625, overload_rate_max=0.34598916608699326,
                  ref_speed_max=13.658203125))
def test_synthesised_gains_satisfy_their_conditions(guarantee, b):
    if guarantee == "any_input" and not b.ref_speed_max < 0.8 * b.v_max:
        with pytest.raises(BoundsError, match="needs ref_speed_max X2 < 0.8 v_max"):
            synthesize(b, guarantee=guarantee)
        return
    try:
        g = synthesize(b, guarantee=guarantee)
    except BoundsError as e:
        # the only way the synthesis can be unsolvable is (33) with k2_bar(U_bar) <= k2_min ...
        msg = str(e)
        assert msg.startswith("(33) has no solution")
        # ... and the overload rate the message asks for is indeed enough
        need = float(re.search(r"at least ([0-9.eE+-]+)", msg).group(1))
        assert need > b.overload_rate_max
        g = synthesize(Bounds(b.v_max, b.overload_max, need * 1.001, b.ref_speed_max), guarantee=guarantee)
        b = Bounds(b.v_max, b.overload_max, need * 1.001, b.ref_speed_max)
    assert failing(check_gains(g, b, jerk=True, guarantee=guarantee)) == []
    assert g.check(b.ref_speed_max) == []  # (27) via the Gains method as well
    if guarantee == "paper":  # the consequences (32)-(35) promise: (29) <= V_bar and (31) <= 3 g U
        assert g.speed_bound() <= b.v_max * (1 + 1e-12)
        assert g.accel_bound() <= b.accel_max * (1 + 1e-12)
    else:  # what the any-input conditions promise, with the any-input step
        assert g.m1 <= b.v_max * (1 + 1e-12)
        assert g.m2 + 0.5 * g.m1 * g.k1 * b.v_max <= b.accel_max * (1 + 1e-12)
        assert any_input_step(g) == pytest.approx(2.0 / (g.m1 * g.k1 + g.m2 * g.k2))


@pytest.mark.filterwarnings("ignore:the any-input guarantee:RuntimeWarning")
@pytest.mark.parametrize("guarantee", ["paper", "any_input"])
@settings(max_examples=30, deadline=None)
@given(b=admissible_bounds(), k1f=st.floats(0.01, 0.99), m2f=st.floats(0.01, 1.0), extra=st.floats(1.01, 20.0))
def test_explicit_k2_and_fractions_satisfy_their_conditions(guarantee, b, k1f, m2f, extra):
    if guarantee == "any_input" and not b.ref_speed_max < 0.8 * b.v_max:
        return  # refused, tested above
    k2 = k2_min(b, guarantee) * extra
    g = synthesize(b, k2=k2, k1_fraction=k1f, m2_fraction=m2f, guarantee=guarantee)
    assert g.k2 == k2
    assert failing(check_gains(g, b, guarantee=guarantee)) == []  # jerk not enforced with an explicit k2


def test_k2_min_33():
    b = Bounds(4.0, 2.0, 800.0, 2.0)
    assert k2_min(b, "paper") == pytest.approx(2.2)  # 4.4 / (4 - 2)
    assert k2_min(b) == pytest.approx(2.75 / 1.5)  # any input: 2.75 / (4 - 1.25 * 2)
    with pytest.raises(BoundsError, match=r"\(33\) fails: k2 = 2 must exceed 4.4"):
        synthesize(b, k2=2.0, guarantee="paper")
    with pytest.raises(BoundsError, match=r"\(33\) fails: k2 = 1.5 must exceed 2.75"):
        synthesize(b, k2=1.5)


def test_paper_gains_39_are_admissible_for_a_slow_vehicle():
    # (39) was chosen "on the basis of (32)-(35)" for X2 = 2 (the polyline (38)); with V_bar = 4, U = 2 every
    # inequality holds (hand check: 4 <= 1.25*4 - 0.275 = 4.725; 4 < 6*9.8*2/(4*6) = 4.9; 22 <= 73.5 - 40 = 33.5)
    b = Bounds(4.0, 2.0, 800.0, 2.0)
    assert failing(check_gains(PAPER_GAINS_39, b, jerk=True, guarantee="paper")) == []
    # ... but not with U = 1.5: k1 = 4 > 6*9.8*1.5/24 = 3.675
    bad = failing(check_gains(PAPER_GAINS_39, Bounds(4.0, 1.5, 800.0, 2.0), guarantee="paper"))
    assert any(r.startswith("(35) 0 < k1") for r in bad)


def test_k2_bar_sits_on_the_jerk_limit():
    b = Bounds(5.0, 2.0, 2000.0, 2.0)
    kb = k2_bar(b, guarantee="paper")
    assert kb > k2_min(b, "paper")
    from refshaper.methods.generator.synthesis import _dependent_gains

    at = _dependent_gains(b, kb, 0.05, 0.9, 0.5).jerk_bound(b.ref_speed_max)
    above = _dependent_gains(b, kb * 1.001, 0.05, 0.9, 0.5).jerk_bound(b.ref_speed_max)
    assert at <= b.jerk_max and at == pytest.approx(b.jerk_max, rel=1e-6)
    assert above > b.jerk_max
    g = synthesize(b, guarantee="paper")  # k2 = k2_bar - alpha (text after (36))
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
    rows = check_gains(Gains(4, 4, 40, 10), b, guarantee="paper")  # m2 = 40 > 33.5, and (31): 32 + 27.36 = 59.36 > 58.8
    bad = failing(rows)
    assert any("(35) 0.625 m1 k1 X2 < m2" in r for r in bad)
    assert any(r.startswith("(31)") for r in bad)
    assert 3 * GRAVITY * 2.0 == pytest.approx(58.8)


def test_check_gains_any_input_rows():
    b = Bounds(4.0, 2.0, 800.0, 2.0)
    # (39): m1 = 4 <= V_bar = 4 holds; m2 + 0.5 m1 k1 V_bar = 22 + 32 = 54 <= 58.8 holds
    assert failing(check_gains(PAPER_GAINS_39, b)) == []
    # m1 = 4.5 > V_bar breaks the any-input speed condition although the paper's (34) allows up to 4.725
    rows = failing(check_gains(Gains(4.5, 3.0, 20.0, 10.0), b))
    assert any(r.startswith("(any input) m1 <= V_bar") for r in rows)
    assert failing(check_gains(Gains(4.5, 3.0, 20.0, 10.0), b, guarantee="paper")) == []
    with pytest.raises(BoundsError, match="guarantee must be"):
        check_gains(PAPER_GAINS_39, b, guarantee="bogus")
