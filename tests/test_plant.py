"""The UAV model (1), the overload map (2), the change of variables (5), its inverse (7) and the canonical form (6)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import naive
from refshaper import FlightModeError, InputError
from refshaper.constants import GRAVITY
from refshaper.vehicles.plant import (A_GRAVITY, b_matrix, canonical_acceleration, canonical_velocity, flight_state,
                             overloads_from_u, u_from_overloads, uav_derivatives)

speed = st.floats(0.05, 60.0)
theta = st.floats(-1.5, 1.5)  # |theta| < pi/2 (flight mode)
psi = st.floats(-math.pi, math.pi, exclude_max=True)  # the full circle
u_st = st.lists(st.floats(-5.0, 5.0), min_size=3, max_size=3)


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


@settings(max_examples=60, deadline=None)
@given(V=speed, th=theta, ps=psi)
def test_5_then_7_round_trip(V, th, ps):
    y2 = canonical_velocity(V, th, ps)
    np.testing.assert_allclose(y2, naive.velocity(V, th, ps), rtol=0, atol=1e-12 * V)
    V2, th2, ps2 = flight_state(y2)
    assert V2 == pytest.approx(V, rel=1e-12)
    assert th2 == pytest.approx(th, abs=1e-9)  # (7) corrected: sin(theta) = y22 / V
    assert wrap(ps2 - ps) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("ps", [-math.pi / 2, math.pi / 2, 0.0, math.pi - 1e-12, -math.pi, 3.0, -3.0])
def test_round_trip_at_the_quadrant_edges(ps):
    # (38) starts with y2 = (0, 2, 2): Psi = -pi/2, outside the |Psi| < pi/2 the text assumes for (7)
    V, th = 2.5, 0.4
    V2, th2, ps2 = flight_state(canonical_velocity(V, th, ps))
    assert (V2, th2) == pytest.approx((V, th), abs=1e-12)
    assert wrap(ps2 - ps) == pytest.approx(0.0, abs=1e-9)
    assert abs(ps2) <= math.pi


def test_first_segment_of_38():
    V, th, ps = flight_state([0.0, 2.0, 2.0])
    assert (V, th, ps) == pytest.approx((2 * math.sqrt(2), math.pi / 4, -math.pi / 2), abs=1e-12)
    # the paper's misprint sin(Psi) = y22/V would give Psi = +pi/4 here, not a flight-path angle of -pi/2
    assert math.asin(2.0 / V) != pytest.approx(ps)


@settings(max_examples=60, deadline=None)
@given(th=theta, ps=psi)
def test_b_is_a_rotation(th, ps):
    B = b_matrix(th, ps)
    np.testing.assert_allclose(B, naive.b_matrix(th, ps), rtol=0, atol=1e-15)
    np.testing.assert_allclose(B @ B.T, np.eye(3), rtol=0, atol=1e-14)  # B^-1 = B^T
    assert np.linalg.det(B) == pytest.approx(1.0, abs=1e-13)  # det B = 1
    # the first column of B is the unit velocity direction of (5)
    np.testing.assert_allclose(B[:, 0], canonical_velocity(1.0, th, ps), rtol=0, atol=1e-15)


@settings(max_examples=60, deadline=None)
@given(nx=st.floats(-3, 3), ny=st.floats(0.0, 5.0), gam=st.floats(-math.pi, math.pi, exclude_min=True))
def test_2_both_ways(nx, ny, gam):
    u = u_from_overloads(nx, ny, gam)
    assert u.tolist() == pytest.approx([nx, ny * math.cos(gam), ny * math.sin(gam)], abs=1e-15)
    nx2, ny2, gam2 = overloads_from_u(u)
    assert nx2 == nx and ny2 == pytest.approx(ny, abs=1e-12)
    if ny > 1e-9:
        assert wrap(gam2 - gam) == pytest.approx(0.0, abs=1e-9)
    np.testing.assert_allclose(u_from_overloads(nx2, ny2, gam2), u, rtol=0, atol=1e-12)


def test_overloads_from_u_branch():
    # n_y >= 0 and gamma in (-pi, pi]: u = (0, -1, 0) is n_y = 1 with gamma = pi (inverted flight)
    assert overloads_from_u([0.0, -1.0, 0.0]) == pytest.approx((0.0, 1.0, math.pi))
    assert overloads_from_u([0.0, 0.0, 0.0]) == (0.0, 0.0, 0.0)


@settings(max_examples=60, deadline=None)
@given(V=speed, th=theta, ps=psi, u=u_st, pos=st.lists(st.floats(-100, 100), min_size=3, max_size=3))
def test_canonical_form_6_is_model_1_differentiated_through_5(V, th, ps, u, pos):
    state = np.array([*pos, V, th, ps])
    d = uav_derivatives(state, u)
    np.testing.assert_allclose(d, naive.uav_rhs(state, u), rtol=1e-13, atol=1e-12)
    # first three rows of (1) are y2 of (5)
    np.testing.assert_allclose(d[:3], canonical_velocity(V, th, ps), rtol=0, atol=1e-12 * V)
    # d/dt (5) along (1) by the chain rule: J(V, theta, Psi) (dV, dtheta, dPsi)
    ct, st_, cp, sp = math.cos(th), math.sin(th), math.cos(ps), math.sin(ps)
    J = np.array([[ct * cp, -V * st_ * cp, -V * ct * sp],
                  [st_, V * ct, 0.0],
                  [-ct * sp, V * st_ * sp, -V * ct * cp]])
    chain = J @ d[3:]
    acc = canonical_acceleration(th, ps, u)
    scale = GRAVITY * (1 + np.max(np.abs(u)))
    np.testing.assert_allclose(chain, acc, rtol=0, atol=1e-11 * scale / min(1.0, ct))
    np.testing.assert_allclose(acc, GRAVITY * (A_GRAVITY + naive.b_matrix(th, ps) @ np.asarray(u)), rtol=0,
                               atol=1e-12 * scale)


def test_canonical_form_by_finite_differences_in_time():
    # an independent check of (6): move the state of (1) by +-eps along its own flow and difference (5)
    state = np.array([0.0, 100.0, 0.0, 12.0, 0.3, -2.0])
    u = np.array([0.4, 0.9, -0.3])
    eps = 1e-6
    d = uav_derivatives(state, u)
    fd = (canonical_velocity(*(state + eps * d)[3:]) - canonical_velocity(*(state - eps * d)[3:])) / (2 * eps)
    np.testing.assert_allclose(fd, canonical_acceleration(0.3, -2.0, u), rtol=1e-7, atol=1e-7)


def test_level_flight_trim():
    # u = (sin theta, cos theta, 0) = (0, 1, 0) at theta = 0 cancels gravity: dV = dtheta = dPsi = 0
    d = uav_derivatives([0, 0, 0, 20.0, 0.0, 0.7], [0.0, 1.0, 0.0])
    assert d[3:].tolist() == [0.0, 0.0, 0.0]
    np.testing.assert_allclose(canonical_acceleration(0.0, 0.7, [0.0, 1.0, 0.0]), 0.0, atol=1e-15)


@pytest.mark.parametrize("state", [[0, 0, 0, 0.0, 0.1, 0.0], [0, 0, 0, -1.0, 0.1, 0.0],
                                   [0, 0, 0, 10.0, math.pi / 2, 0.0], [0, 0, 0, 10.0, -2.0, 0.0]])
def test_outside_the_flight_mode(state):
    with pytest.raises(FlightModeError, match="flight mode"):
        uav_derivatives(state, [0, 1, 0])


def test_attitude_undefined_without_horizontal_speed():
    with pytest.raises(FlightModeError, match="Psi is undefined"):
        flight_state([0.0, 3.0, 0.0])
    with pytest.raises(FlightModeError):
        flight_state([0.0, 0.0, 0.0])


def test_bad_shapes():
    with pytest.raises(InputError, match="expected 6"):
        uav_derivatives([1, 2, 3], [0, 0, 0])
    with pytest.raises(InputError, match="expected 3"):
        canonical_acceleration(0.0, 0.0, [1.0, 2.0])
    with pytest.raises(InputError, match="finite"):
        flight_state([math.nan, 1.0, 1.0])
