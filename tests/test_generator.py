"""The generator (30)/(40): closed-form steady state, naive twin, streaming vs batch, convergence order, bad input."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import fsolve

import naive
from refshaper import (PAPER_GAINS_39, PAPER_GAINS_43, FilterConstant, Gains, Generator, InputError,
                       SigmoidGenerator, StabilityError, generate)
from refshaper.methods.generator.generator import linearised_eigenvalues
from refshaper.contract.integrators import max_stable_step
from refshaper.references import paper_polyline

SOFT = Gains(3.5, 2.0, 10.0, 5.0)  # meets (27) for X2 = 2: 10 > 7.5, 3.5 > 3.05


def ramp_steady_state(g, v):
    """Equilibrium of (24) for chi' = v: m1 s(k1 e1) = e2 - v, m2 s(k2 e2) = -0.5 m1 k1 (1 - s^2(k1 e1)) v."""
    s = naive.sigma

    def f(z):
        e1, e2 = z
        return [g.m1 * s(g.k1 * e1) - (e2 - v), g.m2 * s(g.k2 * e2) + 0.5 * g.m1 * g.k1 * (1 - s(g.k1 * e1) ** 2) * v]

    (e1, e2), info, ok, msg = fsolve(f, [-v / (g.m1 * g.k1), 0.0], xtol=1e-13, full_output=True)
    assert ok == 1, msg
    assert np.max(np.abs(f([e1, e2]))) < 1e-12
    return float(e1), float(e2)


# --- tier 1: closed-form values ---------------------------------------------------------------------
@pytest.mark.parametrize("g", [PAPER_GAINS_39, PAPER_GAINS_43, SOFT], ids=["39", "43", "soft"])
@pytest.mark.parametrize("v", [2.0, -1.5, 0.5])
@pytest.mark.parametrize("method, dt", [("rk4", 1e-3), ("rk4", 1e-2), ("euler", 1e-3)])
def test_ramp_steady_state_error_24(g, v, method, dt):
    e1, e2 = ramp_steady_state(g, v)
    # the equilibrium lies in the neighbourhoods (25) when (27) holds
    assert abs(e2) <= 2.2 / g.k2 and abs(e1) <= 2.2 / g.k1
    t = np.arange(0.0, 10.0, dt)  # slowest mode: -8 (39), -3 (43), -1.6 (soft): settled by t = 10 s
    res = generate(g, v * t, dt=dt, method=method, hold="zoh")
    # Zero-order hold: the generator sees a staircase = the ramp delayed by dt/2 plus a zero-mean sawtooth,
    # so at the sample times e1 = x1 - chi(t_k) = e1_ss - v dt/2 + ripple. The ripple is the sawtooth
    # (amplitude |v| dt/2) passed through error dynamics whose fastest mode is |lam|: O(|v| dt^2 |lam| / 8).
    # Euler (step h = 1e-4) adds a bias of order |v| h; RK4's own error is negligible here.
    lam = np.max(np.abs(linearised_eigenvalues(g)))
    tol = abs(v) * dt**2 * lam / 8 + (abs(v) * res.step if method == "euler" else 0.0) + 1e-9
    assert res.e1[-1, 0] == pytest.approx(e1 - v * dt / 2, abs=tol)
    assert abs(v) * dt / 2 > 3 * tol  # the test does see the hold: without the dt/2 shift it would fail
    # the speed is recovered on average over the last second, and the acceleration vanishes
    last = t > 9.0
    assert np.mean(res.x2[last, 0]) == pytest.approx(v, abs=abs(v) * dt * lam / 4 + 1e-9)
    assert abs(np.mean(res.dx2[last, 0])) < abs(v) * dt * lam**2 / 4 + 1e-9


@pytest.mark.parametrize("g", [PAPER_GAINS_39, PAPER_GAINS_43, SOFT], ids=["39", "43", "soft"])
@pytest.mark.parametrize("v", [2.0, -1.5, 0.5])
@pytest.mark.parametrize("method, dt", [("rk4", 1e-3), ("rk4", 1e-2), ("euler", 1e-3)])
def test_ramp_steady_state_with_linear_hold_is_exact(g, v, method, dt):
    # First-order hold: between samples the generator sees the ramp itself, so at the sample times
    # e1 = e1_ss of (24) up to the scheme's own error (Euler, step h = 1e-4: a bias of order |v| h; RK4 at
    # h = 1e-3 with |lambda| <= 110: below 1e-9), with no dt/2 shift, and dx2 = 0 (no staircase bias).
    e1, _ = ramp_steady_state(g, v)
    t = np.arange(0.0, 10.0, dt)
    res = generate(g, v * t, dt=dt, method=method, hold="linear")
    tol = (abs(v) * res.step if method == "euler" else 1e-9) + 1e-12
    assert res.e1[-1, 0] == pytest.approx(e1, abs=tol)
    # ... and a zero-order hold would be seen at this tolerance: it lags by v dt / 2 more (v (dt - h) / 2 with
    # Euler steps h, whose first step sees the held sample either way), several times tol
    zoh = generate(g, v * t, dt=dt, method=method, hold="zoh")
    shift = -v * (dt - (res.step if method == "euler" else 0.0)) / 2
    assert zoh.e1[-1, 0] - e1 == pytest.approx(shift, rel=0.1)
    assert abs(shift) > 4 * tol
    last = t > 9.0
    assert np.max(np.abs(res.x2[last, 0] - v)) < 1e-6
    assert np.max(np.abs(res.dx2[last, 0])) < 1e-6


def test_steady_state_numbers_for_the_papers_gains():
    # For reference in docs and the report: (39) and (43) at the 2 m/s of the polyline (38)
    assert ramp_steady_state(PAPER_GAINS_39, 2.0)[0] == pytest.approx(-0.294427, abs=1e-6)
    assert ramp_steady_state(PAPER_GAINS_43, 2.0)[0] == pytest.approx(-0.787141, abs=1e-6)


def test_polyline_38_error_exceeds_the_papers_0256():
    # The paper reads |e11| <= 0.256 m off its Figure 2a for (38) with (39). The L-axis of (38) holds 2 m/s
    # for 5 s (t in [5, 10)), long enough to settle (slowest mode 8 1/s), and the steady error of (24) at
    # 2 m/s is 0.2944 m: the true sup is above 0.256. We test what is true.
    dt = 1e-3
    t = np.arange(0.0, 12.0, dt)
    res = generate(PAPER_GAINS_39, paper_polyline(t), dt=dt, method="rk4", hold="zoh")
    worst = np.max(np.abs(res.e1[:, 0]))
    assert worst == pytest.approx(0.294427 + 2.0 * dt / 2, abs=2e-4)
    assert worst > 0.256


def test_constant_input_is_an_equilibrium():
    # chi = const, x1 = chi, x2 = 0: e1 = e2 = 0 and the right side of (30) is 0
    res = generate(PAPER_GAINS_39, np.full((500, 3), 7.0), dt=1e-2, x2_0=0.0)
    assert np.all(res.x1 == 7.0) and np.all(res.x2 == 0.0) and np.all(res.dx2 == 0.0)


def test_initial_state_28_and_row_zero():
    chi = np.array([[1.0, 2.0], [1.5, 2.5]])
    res = generate(PAPER_GAINS_39, chi, dt=0.1)
    assert res.x1[0].tolist() == [1.0, 2.0]  # x1(0) = chi(0), e1(0) = 0
    assert res.x2[0].tolist() == [0.01, 0.01]  # the paper's x2(0)
    assert res.t.tolist() == [0.0, 0.1]
    assert res.e1.shape == (2, 2)


def test_linearised_eigenvalues_match_a_numerical_jacobian():
    g = Gains(2.0, 3.0, 5.0, 7.0)
    eps = 1e-7

    def f(y):
        return np.concatenate(naive.generator_rhs(np.array([y[0]]), np.array([y[1]]), np.zeros(1), g.as_array()))

    J = np.column_stack([(f(np.eye(2)[i] * eps) - f(-np.eye(2)[i] * eps)) / (2 * eps) for i in range(2)])
    assert np.sort_complex(np.linalg.eigvals(J)) == pytest.approx(np.sort_complex(linearised_eigenvalues(g)), rel=1e-6)


# --- tier 2: the kernel against the naive twin ------------------------------------------------------
gains_st = st.builds(Gains, m1=st.floats(0.5, 6), k1=st.floats(0.3, 6), m2=st.floats(1, 30), k2=st.floats(1, 15))


@settings(max_examples=30, deadline=None)
@given(g=gains_st, method=st.sampled_from(["euler", "rk4"]), n_axes=st.integers(1, 4), seed=st.integers(0, 2**32 - 1),
       hold=st.sampled_from(["zoh", "linear"]))
def test_kernel_matches_naive_twin(g, method, n_axes, seed, hold):
    rng = np.random.default_rng(seed)
    dt = 0.01
    step = 1e-3
    while step > 0.5 * max_stable_step(linearised_eigenvalues(g), method):
        step /= 2
    n = 40
    chi = np.cumsum(rng.normal(0, 0.05, (n, n_axes)), axis=0) + rng.normal(0, 1, n_axes)
    x1_0 = chi[0] + rng.normal(0, 0.1, n_axes)
    x2_0 = rng.normal(0, 0.05, n_axes)
    res = generate(g, chi, dt=dt, method=method, step=step, x1_0=x1_0, x2_0=x2_0, hold=hold)
    x1, x2, dx2 = naive.generate(g.as_array(), chi, dt * np.arange(n), step=step, method=method, x1_0=x1_0, x2_0=x2_0,
                                 hold=hold)
    scale = 1.0 + np.max(np.abs(chi))
    assert np.max(np.abs(res.x1 - x1)) <= 1e-12 * scale
    assert np.max(np.abs(res.x2 - x2)) <= 1e-12 * scale
    assert np.max(np.abs(res.dx2 - dx2)) <= 1e-12 * scale * (1 + g.m1 * g.k1 + g.m2 * g.k2)


# --- tier 3: streaming vs batch ---------------------------------------------------------------------
def _signal(n, rng):
    t = np.arange(n) * 0.01
    return np.column_stack([np.sin(t), 2 * t, np.abs(np.sin(3 * t))]) + rng.normal(0, 0.05, (n, 3))


@pytest.mark.parametrize("method", ["euler", "rk4"])
def test_streaming_equals_batch(method):
    rng = np.random.default_rng(0)
    chi = _signal(400, rng)
    res = generate(PAPER_GAINS_39, chi, dt=0.01, method=method)
    gen = Generator(PAPER_GAINS_39, x1_0=chi[0], dt=0.01, method=method)
    rows = [gen.update(s) for s in chi]
    for i, name in enumerate(("x1", "x2", "dx2")):
        np.testing.assert_array_equal(np.vstack([r[i] for r in rows]), getattr(res, name))  # bit for bit
    assert gen.state[0].tolist() == res.x1[-1].tolist()


@pytest.mark.parametrize("method", ["euler", "rk4"])
def test_irregular_sample_times_agree_everywhere(method):
    rng = np.random.default_rng(1)
    n = 300
    t = 0.25 + np.cumsum(rng.uniform(0.001, 0.03, n))  # jittered sampling with dropouts up to 30 ms
    chi = np.column_stack([np.sin(t), np.cos(2 * t)])
    est = SigmoidGenerator(PAPER_GAINS_43, method=method)
    batch = est.run(t, chi)
    stream = est.stream()
    srows = [stream.update(ck, t=tk) for tk, ck in zip(t, chi)]
    gen = Generator(PAPER_GAINS_43, x1_0=chi[0], method=method)  # no dt: every update passes t
    grows = [gen.update(ck, t=tk) for tk, ck in zip(t, chi)]
    for k in range(n):  # every sample, all three outputs, bit for bit
        for i, name in enumerate(("x", "dx", "ddx")):
            np.testing.assert_array_equal(srows[k][i], batch.row(k)[i])
            np.testing.assert_array_equal(grows[k][i], getattr(batch, name)[k])
    assert batch.method == "generator"
    np.testing.assert_array_equal(batch.t, t)  # the irregular times themselves, not a regular grid
    # and the naive twin, with the same irregular intervals
    step = est.step
    x1, x2, dx2 = naive.generate(PAPER_GAINS_43.as_array(), chi, t, step=step, method=method)
    np.testing.assert_allclose(batch.x, x1, rtol=0, atol=1e-11)
    np.testing.assert_allclose(batch.ddx, dx2, rtol=0, atol=1e-10)


def test_regular_t_equals_nominal_dt():
    chi = np.linspace(0, 1, 50)[:, None]
    a = Generator(PAPER_GAINS_39, x1_0=[0.0], dt=0.02)
    b = Generator(PAPER_GAINS_39, x1_0=[0.0], dt=0.02)
    ra = [a.update(c) for c in chi]
    rb = [b.update(c, t=0.02 * k) for k, c in enumerate(chi)]
    assert max(abs(float(p.x[0] - q.x[0])) for p, q in zip(ra, rb)) <= 1e-12


# --- tier 4: convergence order ----------------------------------------------------------------------
@pytest.mark.parametrize("hold", ["zoh", "linear"])
@pytest.mark.parametrize("g", [PAPER_GAINS_39, PAPER_GAINS_43], ids=["39", "43"])
@pytest.mark.parametrize("method, ns, order, slack", [("euler", [8, 16, 32, 64], 1.0, 0.15),
                                                      ("rk4", [4, 8, 16, 32], 4.0, 0.4)])
def test_convergence_order(g, method, ns, order, slack, hold):
    # Smooth input held piecewise constant (zoh) or piecewise linear (linear) at a coarse sample period
    # (the same for every step), so the right side is smooth inside each sample interval and the scheme's
    # order is visible; reference: RK4 with 400 steps per sample, same hold. Errors at the sample times.
    # RK4 starts at 4 steps per sample: at 2 (h |lambda| = 1.1 for (39)) it is not yet asymptotic.
    dts = 0.02
    t = np.arange(0.0, 3.0, dts)
    chi = np.column_stack([np.sin(1.3 * t), 0.5 * np.cos(0.7 * t) + t, 2 * np.sin(2 * t)])
    ref = generate(g, chi, dts, method="rk4", step=dts / 400, hold=hold)
    hs, errs = [], []
    for n in ns:
        r = generate(g, chi, dts, method=method, step=dts / n, hold=hold)
        assert r.step == pytest.approx(dts / n)
        hs.append(dts / n)
        errs.append(max(np.max(np.abs(r.x1 - ref.x1)), np.max(np.abs(r.x2 - ref.x2))))
    p = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert p == pytest.approx(order, abs=slack), (errs, p)


# --- bad input --------------------------------------------------------------------------------------
@pytest.mark.parametrize("chi, match", [
    (np.zeros((4, 2, 2)), "dimensions"),
    (np.zeros((0, 3)), "at least 1"),
    (np.zeros((5, 0)), "no axes"),
    ([[0.0, 1.0], [math.nan, 1.0]], r"non-finite value \(nan\) at sample 1, axis 0"),
    ([[0.0], [math.inf]], "non-finite"),
    ([["a"], ["b"]], "numeric"),
])
def test_bad_signal(chi, match):
    with pytest.raises(InputError, match=match):
        generate(PAPER_GAINS_39, chi, dt=0.01)


@pytest.mark.parametrize("dt", [0.0, -0.01, math.nan, math.inf])
def test_bad_dt(dt):
    with pytest.raises(InputError, match="dt"):
        generate(PAPER_GAINS_39, np.zeros(10), dt=dt)
    with pytest.raises(InputError, match="dt"):
        Generator(PAPER_GAINS_39, x1_0=[0.0], dt=dt)


def test_bad_options():
    with pytest.raises(InputError, match="Gains"):
        generate((4, 4, 22, 10), np.zeros(10), dt=0.01)
    with pytest.raises(InputError, match="method"):
        generate(PAPER_GAINS_39, np.zeros(10), dt=0.01, method="rk45")
    with pytest.raises(InputError, match="step"):
        generate(PAPER_GAINS_39, np.zeros(10), dt=0.01, step=-1.0)
    with pytest.raises(InputError, match="x1_0 has 2 values, expected 3"):
        generate(PAPER_GAINS_39, np.zeros((10, 3)), dt=0.01, x1_0=[0.0, 1.0])
    with pytest.raises(InputError, match="x2_0"):
        generate(PAPER_GAINS_39, np.zeros((10, 3)), dt=0.01, x2_0=[0.0, math.nan, 0.0])
    with pytest.raises(InputError, match="nan_policy"):
        Generator(PAPER_GAINS_39, x1_0=[0.0], dt=0.01, nan_policy="skip")
    with pytest.raises(InputError, match="Gains"):
        SigmoidGenerator("39")


@pytest.mark.parametrize("method", ["euler", "rk4"])
def test_unstable_step_is_refused(method):
    # linearisation at the steepest point: eigenvalues -110 and -8 for (39); Euler needs h < 2/110,
    # RK4 h < 2.785/110 (real-axis stability limit of RK4)
    limit = {"euler": 2.0 / 110.0, "rk4": 2.785293563405282 / 110.0}[method]
    assert max_stable_step([-110.0, -8.0], method) == pytest.approx(limit, rel=1e-9)
    chi = np.zeros(20)
    with pytest.raises(StabilityError, match="too large"):
        generate(PAPER_GAINS_39, chi, dt=0.05, method=method, step=0.05)
    with pytest.raises(StabilityError):
        Generator(PAPER_GAINS_39, x1_0=[0.0], dt=0.05, method=method, step=0.05)
    with pytest.raises(StabilityError):
        SigmoidGenerator(PAPER_GAINS_39, method=method, step=0.05)
    # a streaming Generator built with a short dt and a long step: the nominal step dt is stable, but an
    # update whose time t leaves a long interval would integrate with the long step (it used to run on
    # silently into a bounded but wrong limit cycle)
    gen = Generator(PAPER_GAINS_39, x1_0=[0.0], dt=0.001, method=method, step=0.05)
    gen.update([0.0], t=0.0)
    gen.update([0.0], t=0.001)
    with pytest.raises(StabilityError, match="too large"):
        gen.update([1.0], t=0.101)
    # just inside the limit the run is accepted and stays bounded
    res = generate(PAPER_GAINS_39, np.ones(200), dt=0.95 * limit, method=method, step=0.95 * limit, x1_0=[0.0])
    assert np.all(np.isfinite(res.x1)) and abs(res.x1[-1, 0] - 1.0) < 0.1


def test_unstable_behaviour_is_real():
    # the check is not just conservative: 5 % above the Euler limit the linearised dynamics diverge
    h = 1.05 * 2.0 / 110.0
    x = np.array([1e-3, 0.0])
    a, b = 880.0, 118.0  # s^2 + b s + a for (39)
    M = np.eye(2) + h * np.array([[0.0, 1.0], [-a, -b]])
    assert np.max(np.abs(np.linalg.eigvals(M))) > 1.0
    assert np.linalg.norm(np.linalg.matrix_power(M, 200) @ x) > 1.0


def test_streaming_bad_updates():
    gen = Generator(PAPER_GAINS_39, x1_0=[0.0, 0.0], dt=0.01)
    with pytest.raises(InputError, match="3 values, expected 2"):
        gen.update([0.0, 0.0, 0.0])
    with pytest.raises(InputError, match="sample 0 is not finite"):
        gen.update([math.nan, 0.0])
    g2 = Generator(PAPER_GAINS_39, x1_0=[0.0])
    g2.update([0.0], t=0.0)
    with pytest.raises(InputError, match="not after"):
        g2.update([0.0], t=0.0)
    with pytest.raises(InputError, match="not after"):
        g2.update([0.0], t=-1.0)
    g3 = Generator(PAPER_GAINS_39, x1_0=[0.0])
    g3.update([0.0])
    with pytest.raises(InputError, match="no dt"):
        g3.update([0.0])
    g4 = Generator(PAPER_GAINS_39, x1_0=[0.0], dt=0.01)
    g4.update([0.0])
    with pytest.raises(InputError, match="including the first"):
        g4.update([0.0], t=0.01)
    est = SigmoidGenerator(PAPER_GAINS_39)
    with pytest.raises(InputError, match=r"not strictly increasing at sample 2 \(0.1 then 0.1\)"):
        est.run([0.0, 0.1, 0.1], np.zeros(3))
    with pytest.raises(InputError, match="first sample"):
        est.stream().update([math.nan], t=0.0)


def test_nan_policy_hold_holds_the_last_value_and_flags_it():
    chi = np.column_stack([np.linspace(0, 1, 30), np.linspace(0, -1, 30)])
    bad = chi.copy()
    bad[10, 0] = math.nan
    bad[11, :] = math.inf
    clean = chi.copy()
    clean[10, 0] = clean[9, 0]
    clean[11, :] = clean[10, :]  # axis 0 holds the held value of sample 10, axis 1 its own sample 10
    gh = Generator(PAPER_GAINS_39, x1_0=chi[0], dt=0.01, nan_policy="hold")
    gc = Generator(PAPER_GAINS_39, x1_0=chi[0], dt=0.01)
    flags = []
    for b, c in zip(bad, clean):
        rh, rc = gh.update(b), gc.update(c)
        flags.append(gh.last_held)
        assert np.all(np.isfinite(rh.ddx))
        np.testing.assert_array_equal(rh.ddx, rc.ddx)
    assert flags == [k in (10, 11) for k in range(30)]
    assert gh.held_count == 2
    with pytest.raises(InputError, match="no valid value"):
        Generator(PAPER_GAINS_39, x1_0=[0.0], dt=0.01, nan_policy="hold").update([math.nan])
    # the estimator face honours the policy as well
    est = SigmoidGenerator(PAPER_GAINS_39, nan_policy="hold")
    s = est.stream()
    outs = [s.update(b, t=0.01 * k) for k, b in enumerate(bad)]
    np.testing.assert_allclose(outs[-1].x, gc.state[0], rtol=0, atol=1e-12)  # t-based intervals differ by ulps
    # the batch face honours it too and agrees with the stream sample for sample (estimator contract);
    # it used to refuse the NaN while the stream held it
    t = 0.01 * np.arange(30)
    for e in (est, SigmoidGenerator(PAPER_GAINS_39, nan_policy="hold", prefilter=FilterConstant(time_constant=0.1))):
        st_ = e.stream()
        rows = [st_.update(b, t=tk) for tk, b in zip(t, bad)]
        batch = e.run(t, bad)
        for name in ("x", "dx", "ddx"):
            np.testing.assert_array_equal(np.vstack([getattr(r, name) for r in rows]), getattr(batch, name))
    # with the default policy both faces refuse, naming the sample
    with pytest.raises(InputError, match="sample 10, axis 0"):
        SigmoidGenerator(PAPER_GAINS_39).run(t, bad)
    with pytest.raises(InputError, match="first sample"):
        est.run(t[:2], [[math.nan, 0.0], [0.0, 0.0]])
