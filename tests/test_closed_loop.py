"""Closed loop (44)/(46) + generator + law (37)/(47) + UAV (1) or (6): naive twin, full vs canonical, flight mode."""

import math

import numpy as np
import pytest

import naive
from refshaper import (PAPER_GAINS_39, PAPER_GAINS_43, FilterConstant, FlightModeError, InputError,
                       StabilityError, generate, lowpass, simulate)
from refshaper.vehicles.controller import PAPER_C1, PAPER_C2
from refshaper.references import paper_polyline

ON_FIRST_SEGMENT = [0.0, 100.0, 0.0, 2 * math.sqrt(2), math.pi / 4, -math.pi / 2]  # flying (38) at t = 0


@pytest.mark.parametrize("plant", ["full", "canonical"])
@pytest.mark.parametrize("method, step", [("rk4", 1e-3), ("euler", 1e-4)])
@pytest.mark.parametrize("filters", [(0.0, 0.0), (0.1, 0.05)], ids=["nofilter", "filters"])
@pytest.mark.parametrize("hold", ["zoh", "linear"])
def test_kernel_matches_naive_loop(plant, method, step, filters, hold):
    dt = 0.01
    t = np.arange(0.0, 0.3, dt)
    chi = paper_polyline(t + 4.85)  # crosses the corner at t = 5 s of (38)
    T1, T2 = filters
    res = simulate(chi, dt, PAPER_GAINS_39, plant=plant, method=method, step=step, hold=hold,
                   prefilter=FilterConstant(time_constant=T1) if T1 else None,
                   postfilter=FilterConstant(time_constant=T2) if T2 else None)
    ref = naive.simulate(chi, dt, tuple(PAPER_GAINS_39.as_array()), c1=PAPER_C1, c2=PAPER_C2, T1=T1, T2=T2,
                         plant=plant, method=method, step=step, hold=hold)
    for name, tol in (("x1", 1e-12), ("x2", 1e-12), ("dx2", 1e-11), ("y1", 1e-11), ("y2", 1e-11), ("u", 1e-10)):
        scale = 1.0 + np.max(np.abs(ref[name]))
        assert np.max(np.abs(getattr(res, name) - ref[name])) <= tol * scale, name


@pytest.mark.parametrize("plant", ["full", "canonical"])
def test_kernel_matches_naive_loop_from_a_given_state(plant):
    # the benchmarks start both from the state a run recorded at its first sample (tests/naive.py, state0)
    dt = 0.01
    chi = paper_polyline(np.arange(0.0, 0.3, dt) + 4.85)
    offset = [0.3, -0.2, 0.1] if plant == "canonical" else 0.0  # the model (1) must stay in its flight mode
    res = simulate(chi, dt, PAPER_GAINS_39, plant=plant, method="euler", step=dt / 4, hold="zoh",
                   prefilter=FilterConstant(time_constant=0.1), tau1_0=chi[0] + offset)
    flight = res.flight[0] if plant == "full" else res.y2[0]  # the plant's state: (V, theta, Psi) or y2
    s0 = np.concatenate([res.x1[0], res.x2[0], res.tau1[0], res.tau2[0], res.y1[0], flight])
    ref = naive.simulate(chi, dt, tuple(PAPER_GAINS_39.as_array()), c1=PAPER_C1, c2=PAPER_C2, T1=0.1, plant=plant,
                         method="euler", step=dt / 4, hold="zoh", state0=s0)
    for name in ("x1", "x2", "y1", "y2", "u"):
        scale = 1.0 + np.max(np.abs(ref[name]))
        assert np.max(np.abs(getattr(res, name) - ref[name])) <= 1e-10 * scale, name
    with pytest.raises(ValueError, match="not both"):
        naive.simulate(chi, dt, tuple(PAPER_GAINS_39.as_array()), c1=PAPER_C1, c2=PAPER_C2, step=dt, state0=s0,
                       plant_state0=(0.0, 100.0, 0.0, 1.0, 0.0, 0.0))


def test_loop_generator_equals_standalone_generator():
    # the generator in the loop receives nothing from the plant (Section 3.1): same x1, x2, dx2 as generate()
    dt = 0.01
    t = np.arange(0.0, 6.0, dt)
    chi = paper_polyline(t)
    res = simulate(chi, dt, PAPER_GAINS_43, method="rk4", hold="zoh")
    gen = generate(PAPER_GAINS_43, chi, dt, method="rk4", hold="zoh")  # the loop holds its reference
    for name in ("x1", "x2", "dx2"):
        np.testing.assert_allclose(getattr(res, name), getattr(gen, name), rtol=0, atol=1e-11)


def test_filters_inside_the_loop_are_44_and_46():
    dt = 0.01
    t = np.arange(0.0, 3.0, dt)
    chi = paper_polyline(t + 3.0)
    res = simulate(chi, dt, PAPER_GAINS_43, method="rk4", hold="zoh", prefilter=FilterConstant(time_constant=0.1),
                   postfilter=FilterConstant(cutoff=20.0), tau2_0=0.0)
    # (44) is linear and independent: the same as the standalone filter integrated with the same RK4 steps
    np.testing.assert_allclose(res.tau1, lowpass(chi, dt, time_constant=0.1, method="rk4", step=1e-3), rtol=0,
                               atol=1e-10)
    # (45): the generator reads tau1, and x1(0) = tau1(0) = chi(0)
    gen = generate(PAPER_GAINS_43, res.tau1, dt, method="rk4", hold="zoh")
    np.testing.assert_allclose(res.x1[:50], gen.x1[:50], rtol=0, atol=0.05)  # differ only by the hold of tau1
    # (46) first order on dx2 from tau2(0) = 0; the law (47) uses tau2, so u differs from (37)
    assert res.tau2[0].tolist() == [0.0, 0.0, 0.0]
    # with the pre-filter on, dx2 is continuous in time (the generator reads the state tau1, not the held
    # samples), so a central difference of tau2 must match (dx2 - tau2) / T2 up to O(dt^2) (here ~3 %)
    fd = (res.tau2[2:] - res.tau2[:-2]) / (2 * dt)
    rhs = (res.dx2[1:-1] - res.tau2[1:-1]) / 0.05
    assert np.max(np.abs(fd - rhs)) < 0.05 * np.max(np.abs(rhs))
    assert res.info["prefilter_time_constant"] == 0.1 and res.info["postfilter_time_constant"] == 0.05


def _gap(method, step, ps0, T=3.0):
    dt = 0.01
    t = np.arange(0.0, T, dt)
    chi = paper_polyline(t + 3.5)
    kw = dict(method=method, step=step, plant_state0=ps0)
    full = simulate(chi, dt, PAPER_GAINS_39, plant="full", **kw)
    can = simulate(chi, dt, PAPER_GAINS_39, plant="canonical", **kw)
    return max(np.max(np.abs(full.y1 - can.y1)), np.max(np.abs(full.y2 - can.y2)) * 0.1)


@pytest.mark.parametrize("method, steps, order, slack", [("rk4", [4e-3, 2e-3, 1e-3], 4.0, 0.6),
                                                         ("euler", [2e-4, 1e-4], 1.0, 0.2)])
def test_full_model_equals_canonical_form_up_to_integration_error(method, steps, order, slack):
    # (1) through (5) is (6) exactly, so the two plants differ only by how each is integrated; the gap
    # shrinks at the order of the scheme. Plant started on the first segment of (38), V = 2.83 m/s.
    ps0 = [0.0, 107.0, 7.0, 2 * math.sqrt(2), math.pi / 4, -math.pi / 2]  # on (38) at t = 3.5 s
    gaps = [_gap(method, h, ps0) for h in steps]
    assert gaps[-1] < (1e-7 if method == "rk4" else 2e-5)
    p = np.polyfit(np.log(steps), np.log(gaps), 1)[0]
    assert p == pytest.approx(order, abs=slack), gaps


def test_full_vs_canonical_with_the_default_slow_start():
    # default plant state = generator state, V(0) = |(0.01, 0.01, 0.01)| = 0.017 m/s: model (1) is stiff there
    # (dtheta/dt ~ g/V ~ 570 1/s), and the gap is far larger than from a realistic start (2e-4 vs 7e-9 at
    # RK4 1e-3 s); it still shrinks fast with the step (measured 2.1e-4, 6.9e-6, 4.1e-7 at 1e-3, 5e-4, 2.5e-4).
    gaps = [_gap("rk4", h, None) for h in (1e-3, 5e-4, 2.5e-4)]
    assert gaps[0] < 5e-4 and gaps[1] < 2e-5 and gaps[2] < 1e-6


def test_leaving_the_flight_mode_is_reported_never_nan():
    # a vertical climb: the horizontal speed decays to 0, theta -> pi/2, where (1) is singular
    dt = 0.01
    t = np.arange(0.0, 5.0, dt)
    chi = np.column_stack([0 * t, 100 + 3 * t, 0 * t])
    with pytest.raises(FlightModeError, match="left the flight mode .* between t = "):
        simulate(chi, dt, PAPER_GAINS_39, method="rk4")
    res = simulate(chi, dt, PAPER_GAINS_39, method="rk4", on_exit="truncate")
    assert not res.info["completed"] and 0 < len(res.t) < len(t)
    assert res.info["exit_time"] == pytest.approx(len(res.t) * dt)
    assert "exit_message" in res.info
    for name in ("x1", "x2", "dx2", "y1", "y2", "u", "flight"):
        assert np.all(np.isfinite(getattr(res, name))), name
    assert np.all(res.flight[:, 0] > 0) and np.all(np.abs(res.flight[:, 1]) < math.pi / 2)
    # a reversal the full model cannot fly: V would have to pass through 0
    rev = np.column_stack([-3 * t, 100 + 0 * t, 0 * t])
    res = simulate(rev, dt, PAPER_GAINS_39, method="rk4", plant_state0=[0, 100, 0, 3.0, 0, 0], on_exit="truncate")
    assert not res.info["completed"] and np.all(np.isfinite(res.u))


def test_result_layout_and_errors():
    dt = 0.01
    t = np.arange(0.0, 1.0, dt)
    chi = paper_polyline(t)
    res = simulate(chi, dt, PAPER_GAINS_39, chi_true=chi, method="rk4")
    assert res.t.shape == (100,) and res.u.shape == (100, 3)
    np.testing.assert_array_equal(res.e1, res.x1 - chi)
    np.testing.assert_array_equal(res.zeta1, res.y1 - res.x1)
    # default plant state: y1 = x1, y2 = x2 at t = 0
    np.testing.assert_allclose(res.y2[0], [0.01, 0.01, 0.01], atol=1e-15)
    assert res.info["completed"] and res.info["plant"] == "full"


@pytest.mark.parametrize("kw, err, match", [
    (dict(chi=np.zeros((10, 2))), InputError, "expected 3"),
    (dict(chi=np.full((10, 3), math.nan)), InputError, "non-finite"),
    (dict(dt=0.0), InputError, "dt"),
    (dict(gains=(4, 4, 22, 10)), InputError, "Gains"),
    (dict(plant="linear"), InputError, "plant"),
    (dict(on_exit="ignore"), InputError, "on_exit"),
    (dict(method="midpoint"), InputError, "method"),
    (dict(prefilter=0.1), InputError, "prefilter"),
    (dict(c1=[14.0, -1.0, 14.0]), InputError, "c1 and c2"),
    (dict(chi_true=np.zeros((5, 3))), InputError, "chi_true has 5"),
    (dict(step=0.05, method="euler"), StabilityError, "closed loop"),
    (dict(step=0.01, method="rk4", c2=[400.0, 400.0, 400.0]), StabilityError, "too large"),
    (dict(plant_state0=[0, 0, 0, -1.0, 0, 0]), FlightModeError, "plant_state0"),
    (dict(plant_state0=[0, 0, 0]), InputError, "plant_state0"),
])
def test_bad_input(kw, err, match):
    args = dict(chi=np.zeros((10, 3)) + [0, 100, 0], dt=0.05, gains=PAPER_GAINS_39)
    args.update(kw)
    with pytest.raises(err, match=match):
        simulate(args.pop("chi"), args.pop("dt"), args.pop("gains"), **args)
