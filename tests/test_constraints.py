"""Constraint checks (29), (31), (18) on simulated runs, and the overload finding of docs/k2_bar.md."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from refshaper import (PAPER_GAINS_39, Bounds, BoundsError, InputError, check_run, generate, simulate,
                       synthesize)
from refshaper.constants import GRAVITY
from refshaper.methods.generator.constraints import implied_overload
from refshaper.methods.generator.generator import linearised_eigenvalues
from refshaper.contract.integrators import max_stable_step
from refshaper.vehicles.plant import b_matrix
from refshaper.references import paper_polyline


def random_polyline(rng, x2, duration, dt):
    """A continuous polyline whose per-axis speed stays within x2 (30 % of the components exactly at +-x2)."""
    knots = [0.0]
    while knots[-1] < duration:
        knots.append(knots[-1] + rng.uniform(0.2, 1.2))
    knots = np.array(knots)
    vel = rng.uniform(-x2, x2, (len(knots), 3))
    at_limit = rng.random(vel.shape) < 0.3
    vel[at_limit] = np.sign(vel[at_limit]) * x2
    pos = np.empty_like(vel)
    pos[0] = rng.uniform(-50, 50, 3)
    pos[1:] = pos[0] + np.cumsum(vel[:-1] * np.diff(knots)[:, None], axis=0)
    t = np.arange(0.0, duration, dt)
    k = np.searchsorted(knots, t, side="right") - 1
    return pos[k] + vel[k] * (t - knots[k])[:, None]


@st.composite
def admissible_bounds(draw):
    v_max = draw(st.floats(1.0, 20.0))
    return Bounds(v_max=v_max, overload_max=draw(st.floats(0.5, 5.0)),
                  overload_rate_max=10.0 ** draw(st.floats(1.0, 3.3)), ref_speed_max=v_max * draw(st.floats(0.1, 0.9)))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(b=admissible_bounds(), seed=st.integers(0, 2**32 - 1))
def test_random_admissible_references_respect_29_and_31(b, seed):
    try:
        g = synthesize(b)
    except BoundsError:
        assume(False)
    x2 = b.ref_speed_max
    # The guarantees are for a continuous reference. A sampled one is a staircase: each sample moves e1 by
    # x2 dt and e2 by up to 0.5 m1 k1 x2 dt; the sample period must resolve the linear zones 2.2/k1 and
    # 2.2/k2 of (25) (here to 1/44 of them) for the continuous-time argument to carry over.
    dt = min(1e-3, 0.05 / (g.k1 * x2), 0.05 * 4.4 / (g.k2 * g.m1 * g.k1 * x2))
    assume(dt >= 5e-5)
    h = min(dt, 0.5 * max_stable_step(linearised_eigenvalues(g), "rk4"))
    chi = random_polyline(np.random.default_rng(seed), x2, 2.0, dt)
    res = generate(g, chi, dt, method="rk4", step=h, x2_0=0.1 * 2.2 / g.k2)  # (28): 0 < |x2(0)| < 2.2/k2
    rep = check_run(res, bounds=b, gains=g)
    by = {(c.name, c.kind): c for c in rep.checks}
    for key in [("speed", "guaranteed"), ("acceleration", "guaranteed"), ("speed", "design"),
                ("acceleration", "design"), ("jerk", "design")]:
        assert by[key].holds, str(by[key])
    # the invariants behind (29) and (31): the neighbourhoods (25)
    e2 = res.x2 + g.m1 * np.tanh(0.5 * g.k1 * res.e1)
    assert np.max(np.abs(res.e1)) <= 2.2 / g.k1
    assert np.max(np.abs(e2)) <= 2.2 / g.k2
    # and the sufficient jerk bound of docs/k2_bar.md
    jerk = np.gradient(res.dx2, res.t, axis=0)
    assert np.max(np.abs(jerk)) <= g.jerk_bound(x2)


def test_overload_finding_31_does_not_imply_w_le_U():
    # docs/k2_bar.md: gains (39) meet (32)-(35) for V_bar = 4, U = 2, X2 = 2, and the run of (38) keeps
    # ||dx2|| <= 3 g U, but the overload w = B^T (dx2 - a g) / g reaches 2.53 > U = 2.
    t = np.arange(0.0, 25.0, 1e-3)
    res = generate(PAPER_GAINS_39, paper_polyline(t), dt=1e-3, hold="zoh")
    rep = check_run(res, bounds=Bounds(4.0, 2.0, 800.0, 2.0))
    assert [c.name for c in rep.failures()] == ["overload"]
    (ov,) = rep.failures()
    assert ov.worst == pytest.approx(2.528, abs=2e-3) and ov.limit == 2.0
    assert ov.at_time == pytest.approx(0.028, abs=2e-3)  # the start-up climb along (0, 2, 2)
    acc = next(c for c in rep.checks if c.name == "acceleration" and c.kind == "design")
    assert acc.holds and acc.worst == pytest.approx(17.17, abs=0.01) and acc.limit == pytest.approx(58.8)
    # the mechanism at that instant: theta = pi/4, Psi = -pi/2, dx2/g ~ (0, 1.288, 1.288), so
    # w1 = (sin theta)(1.288 + 1) + (cos theta)(1.288): gravity plus the acceleration on two axes add up
    k = int(round(ov.at_time / 1e-3))
    w = implied_overload(res.x2[k:k + 1], res.dx2[k:k + 1])[0]
    d = res.dx2[k] / GRAVITY
    assert w[0] == pytest.approx(math.sqrt(0.5) * (d[1] + 1.0) + math.sqrt(0.5) * d[2], abs=1e-3)


@settings(max_examples=60, deadline=None)
@given(th=st.floats(-1.5, 1.5), ps=st.floats(-math.pi, math.pi), v=st.lists(st.floats(-10, 10), min_size=3, max_size=3))
def test_rotation_can_amplify_the_inf_norm_by_sqrt3(th, ps, v):
    # ||B^T v||_inf <= sqrt(3) ||v||_inf: each row of B^T is a unit vector, so its l1 norm is <= sqrt(3).
    v = np.array(v)
    assert np.max(np.abs(b_matrix(th, ps).T @ v)) <= math.sqrt(3) * np.max(np.abs(v)) * (1 + 1e-12) + 1e-300


def test_sqrt3_is_attained():
    # the first column of B is (cos th cos Psi, sin th, -cos th sin Psi): all three = 1/sqrt(3) in modulus at
    # sin th = 1/sqrt 3, Psi = -pi/4; v = sign of that column gives (B^T v)_1 = sqrt 3 with ||v|| = 1.
    B = b_matrix(math.asin(1 / math.sqrt(3)), -math.pi / 4)
    v = np.sign(B[:, 0])
    assert (B.T @ v)[0] == pytest.approx(math.sqrt(3), abs=1e-12)
    # so ||dx2|| <= 3 g U allows ||w|| up to 3 sqrt(3) U + 1: (18)'s "||w|| <= U => ||dx2|| <= 3 g U"
    # is the direction (15) proves; the synthesis enforces the consequent, which does not give back the premise.


def test_implied_overload_in_steady_flight():
    # dx2 = 0: w = B^T (0, 1, 0) = (sin theta, cos theta, 0), gravity compensation only
    x2 = np.array([[3.0, 0.0, 0.0], [0.0, 2.0, 2.0], [1.0, 1.0, -1.0]])
    w = implied_overload(x2, np.zeros_like(x2))
    for row, v in zip(w, x2):
        th = math.asin(v[1] / np.linalg.norm(v))
        np.testing.assert_allclose(row, [math.sin(th), math.cos(th), 0.0], atol=1e-15)
    with pytest.raises(InputError):
        implied_overload(np.zeros((3, 2)), np.zeros((3, 2)))


def test_closed_loop_run_checks_the_control_too():
    dt = 0.01
    t = np.arange(0.0, 3.0, dt)
    res = simulate(paper_polyline(t), dt, PAPER_GAINS_39, method="rk4")
    rep = check_run(res, bounds=Bounds(4.0, 2.0, 800.0, 2.0))
    names = [c.name for c in rep.checks]
    assert "control" in names and "control rate" in names and "speed" in names
    assert rep.as_dict()["all_hold"] == rep.all_hold
    assert "limit" in str(rep)


def test_violations_are_found():
    # U = 0.05 g: 3 g U = 1.47 m/s^2 < the 17 m/s^2 the (39) generator uses at the corners
    t = np.arange(0.0, 8.0, 1e-3)
    res = generate(PAPER_GAINS_39, paper_polyline(t), dt=1e-3, hold="zoh")
    rep = check_run(res, bounds=Bounds(4.0, 0.05, 800.0, 2.0))
    failed = {(c.name, c.kind) for c in rep.failures()}
    assert ("acceleration", "design") in failed and ("acceleration", "guaranteed") not in failed
    # a bound (29) computed from other gains (m1 = 1: 2.2/10 + 0.8 = 1.02 m/s) is exceeded by the 2 m/s run
    from refshaper import Gains

    rep = check_run(res, gains=Gains(1.0, 4.0, 22.0, 10.0))
    assert [c.equation[:4] for c in rep.failures()] == ["(29)"]
    assert rep.failures()[0].worst == pytest.approx(2.0, abs=1e-3)


def test_check_run_needs_something_to_check():
    class Bare:
        t = np.arange(3.0)
        x2 = np.zeros((3, 3))
        dx2 = np.zeros((3, 3))

    with pytest.raises(InputError, match="needs gains"):
        check_run(Bare())
