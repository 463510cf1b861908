"""The control laws (9)/(37)/(47) and the linear closed loop (10) they produce on the canonical form (6)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import expm

import naive
from refshaper import PAPER_GAINS_39, InputError, simulate
from refshaper.vehicles.controller import PAPER_C1, PAPER_C2, gains_from_eigenvalues, tracking_control
from refshaper.vehicles.plant import canonical_acceleration, flight_state
from refshaper.references import paper_polyline

vec3 = st.lists(st.floats(-20.0, 20.0), min_size=3, max_size=3).map(np.array)
pos3 = st.lists(st.floats(0.5, 200.0), min_size=3, max_size=3).map(np.array)


@settings(max_examples=60, deadline=None)
@given(y1=vec3, y2=vec3, r=vec3, dr=vec3, ddr=vec3, c1=pos3, c2=pos3)
def test_law_37_linearises_6_into_10(y1, y2, r, dr, ddr, c1, c2):
    if abs(y2[0]) + abs(y2[2]) < 1e-3:
        y2 = y2 + np.array([1.0, 0.0, 0.0])  # keep Psi defined
    _, th, ps = flight_state(y2)
    u = tracking_control(y1, y2, th, ps, r, dr, ddr, c1, c2)
    np.testing.assert_allclose(u, naive.control(y1, y2, th, ps, r, dr, ddr, c1, c2), rtol=1e-12, atol=1e-12)
    # (6) with this u: dy2/dt = -C1 (y1 - r) - C2 (y2 - dr) + ddr, i.e. (10) for the errors
    acc = canonical_acceleration(th, ps, u)
    expected = -c1 * (y1 - r) - c2 * (y2 - dr) + ddr
    np.testing.assert_allclose(acc, expected, rtol=1e-11, atol=1e-11 * (1 + np.max(np.abs(expected))))


def test_steady_climb_needs_only_gravity_compensation():
    # on the first segment of (38), zero errors and ddr = 0: u = B^T (0, 1, 0) = (sin theta, cos theta, 0)
    u = tracking_control([0, 100, 0], [0, 2, 2], math.pi / 4, -math.pi / 2, [0, 100, 0], [0, 2, 2], [0, 0, 0])
    np.testing.assert_allclose(u, [math.sin(math.pi / 4), math.cos(math.pi / 4), 0.0], atol=1e-15)


def test_gains_from_eigenvalues_after_9():
    # c1 = l1 l2, c2 = -(l1 + l2)
    c1, c2 = gains_from_eigenvalues([-2.0, -1 + 2j], [-3.0, -1 - 2j])
    assert c1.tolist() == [6.0, 5.0] and c2.tolist() == [5.0, 2.0]
    # and back: the paper's C1, C2 place the poles at the roots of s^2 + c2 s + c1
    for a, b in zip(PAPER_C1, PAPER_C2):
        l1, l2 = np.roots([1.0, b, a])
        cc1, cc2 = gains_from_eigenvalues([l1], [l2])
        assert (cc1[0], cc2[0]) == pytest.approx((a, b))
    # note: with C1 = diag{14, ...}, C2 = diag{167, ...} one pole is slow (~ -0.084 1/s) - see the report
    assert min(abs(np.roots([1.0, PAPER_C2[0], PAPER_C1[0]]))) == pytest.approx(0.0839, abs=1e-4)


def test_bad_controller_input():
    with pytest.raises(InputError, match="y1"):
        tracking_control([0, 0], [1, 0, 0], 0.0, 0.0, [0, 0, 0], [0, 0, 0], [0, 0, 0])
    with pytest.raises(InputError, match="ddr"):
        tracking_control([0, 0, 0], [1, 0, 0], 0.0, 0.0, [0, 0, 0], [0, 0, 0], [0, math.nan, 0])


def _rk4_matrix(A, h):
    Z = h * A
    I = np.eye(2)
    return I + Z + Z @ Z / 2 + Z @ Z @ Z / 6 + Z @ Z @ Z @ Z / 24


@pytest.mark.parametrize("c1, c2", [(PAPER_C1, PAPER_C2), (np.array([167.0, 166.0, 165.0]), np.array([14.0, 15.5, 14.5]))])
def test_canonical_closed_loop_error_is_exactly_linear_10(c1, c2):
    # With plant (6) and law (37), zeta = y1 - x1 obeys zeta'' = -C1 zeta - C2 zeta' whatever chi does.
    # RK4 commutes with linear changes of coordinates, so the simulated zeta is R(hA)^n zeta(0) to
    # round-off, R the RK4 polynomial; and it is exp(A t) zeta(0) up to RK4's O(h^4) error.
    dt, step = 0.01, 1e-3
    t = np.arange(0.0, 2.0, dt)
    chi = paper_polyline(t + 4.0)  # crosses the corner at t = 1 s
    ps0 = [0.3, 99.8, 0.2, 2.0, 0.5, -1.2]  # off the generator's initial state
    res = simulate(chi, dt, PAPER_GAINS_39, c1=c1, c2=c2, plant="canonical", method="rk4", step=step,
                   plant_state0=ps0)
    z0 = res.y1[0] - res.x1[0]
    dz0 = res.y2[0] - res.x2[0]
    for j in range(3):
        A = np.array([[0.0, 1.0], [-c1[j], -c2[j]]])
        Rn = np.linalg.matrix_power(_rk4_matrix(A, step), 10)  # one sample = 10 steps
        z = np.array([z0[j], dz0[j]])
        for k in range(1, len(t)):
            z = Rn @ z
            assert res.zeta1[k, j] == pytest.approx(z[0], abs=1e-9)
        exact = expm(A * t[-1]) @ np.array([z0[j], dz0[j]])
        assert res.zeta1[-1, j] == pytest.approx(exact[0], abs=1e-6 * (abs(z0[j]) + abs(dz0[j])))


def test_zero_initial_error_stays_zero_in_canonical_form():
    # default initial state puts the plant on the generator (y1 = x1, y2 = x2): zeta = 0 to round-off,
    # cf. Table 2's zeta_11 means of 1e-14..1e-16 m
    dt = 0.01
    t = np.arange(0.0, 8.0, dt)
    res = simulate(paper_polyline(t), dt, PAPER_GAINS_39, plant="canonical", method="rk4")
    assert np.max(np.abs(res.zeta1)) < 1e-9
