"""The tracking generator (issue 10): closed forms, the guarantee, kernel vs naive twin, faces, bad input.

Sources of the expected values: docs/tracker.md (the invariant set, section 2; the linearisation, section 3).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from refshaper import BoundsError, InputError, Limits, Tracker, TrackingGenerator, track
from refshaper.methods.tracker import _predictor_kernel as PK
from refshaper.methods.tracker import _safety_filter_kernel as SF
from refshaper.methods.tracker import _tracker_kernel as K
from refshaper.methods.tracker import _tracker_layout as L
from refshaper.limits import LIMIT_RTOL
from refshaper.methods.tracker import admissible, design
from refshaper.methods.tracker.safety_filter import start_margin

import naive_tracker as naive
import step_check

SMALL = Limits(v_max=5.0, accel_max=3.0, jerk_max=4.0)
DT = 0.01


def within_limits(res, limits: Limits, rtol: float = LIMIT_RTOL) -> None:
    v_lo, v_hi, acc, jerk = limits.per_axis(res.x.shape[1])
    assert np.all(res.dx <= v_hi * (1 + rtol)) and np.all(res.dx >= v_lo * (1 + rtol))
    assert np.all(np.abs(res.ddx) <= acc * (1 + rtol))
    assert np.all(np.abs(res.dddx) <= jerk * (1 + rtol))


# --- closed forms ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name, make", [
    ("ramp", lambda t: 2.0 * t),
    ("constant acceleration", lambda t: 0.1 * t * t),         # 0.2 m/s^2, 4.8 m/s at 24 s < v_max
    ("sinusoid", lambda t: 3.0 * np.sin(0.5 * t)),            # |v| 1.5, |a| 0.75, |j| 0.375: within the limits
])
def test_zero_steady_error_on_clean_targets_within_the_limits(name, make):
    t = np.arange(0.0, 24.0, DT)
    x = make(t)
    res = track(SMALL, x, DT)
    tail = t > 0.7 * t[-1]
    amplitude = np.abs(x - x[0]).max()
    assert np.abs(res.x[tail, 0] - x[tail]).max() < 1e-3 * amplitude  # issue 10's target: below 1e-3 of it
    within_limits(res, SMALL)


@pytest.mark.parametrize("predictor, steady", [(dict(order=4), 1e-2), (dict(order=3), 2e-2),
                                               (dict(predictor="bank"), 2e-2)])  # order 3: 0.7-1.4 % (its lag)
@pytest.mark.parametrize("fraction", [0.67, 0.8, 0.9, 0.95, 1.0])
def test_a_demanding_target_started_from_rest_is_caught_not_circled(fraction, predictor, steady):
    # A sinusoid whose jerk uses `fraction` of the limit, its velocity and acceleration less (PX4-like limits), from
    # rest: the catch-up saturates the law. With braking curves at the full limits the correction overshot (the
    # feedforward already used most of the authority) and the tracker settled into a limit cycle of about twice the
    # amplitude (tail error 1.6-2.4 x the amplitude before the authority rule of docs/tracker.md, section 3); order 3
    # without a jerk feedforward circled at 100 % of the jerk limit (2.2 amplitudes, before the feedforward JF).
    lim = Limits(v_max=8.0, accel_max=3.0, jerk_max=4.0)
    w = 4.0 / 3.0                                              # J / A: the jerk binds first
    amp = fraction * min(8.0 / w, 3.0 / w**2, 4.0 / w**3)
    t = np.arange(0.0, 40.0 / w, DT)
    x = amp * np.sin(w * t + 0.3)
    res = track(lim, x, DT, **predictor)
    tail = t > 0.75 * t[-1]
    assert np.abs(res.x[tail, 0] - x[tail]).max() < steady * amp  # a limit cycle: 1.6-2.4 amplitudes
    within_limits(res, lim)


_BANK_FAST = pytest.mark.xfail(strict=True, reason="the bank circles on (12.7, 115, 1100) at 100 % of the jerk limit "
                               "(0.38 amplitudes): the law's bandwidth rule reads the target's own jerk as the "
                               "estimate's noise and leaves the jerk feedforward no room, docs/tracker.md section 4")


@pytest.mark.parametrize("predictor", [dict(order=3), dict(predictor="bank")])
@pytest.mark.parametrize("fraction", [0.67, 0.9, 1.0])
def test_a_fast_vehicles_demanding_target_is_caught_not_circled(fraction, predictor, request):
    if fraction >= 1.0 and predictor == dict(predictor="bank"):
        request.applymarker(_BANK_FAST)
    # (12.7, 115, 1100) at w = J / A = 9.6 rad/s, 100 Hz: the order-3 fading predictor read the target's own jerk as
    # noise and as steps (0.61-0.69 amplitudes at 90-100 % before docs/tracker.md section 3's bounds; now <= 5.3 %,
    # order 4 2.9 %); a tenth of the amplitude tells a lag from a limit cycle
    lim = Limits(v_max=12.7, accel_max=115.0, jerk_max=1100.0)
    w = 1100.0 / 115.0
    amp = fraction * min(12.7 / w, 115.0 / w**2, 1100.0 / w**3)
    t = np.arange(0.0, 40.0 / w, DT)
    x = amp * np.sin(w * t + 0.3)
    res = track(lim, x, DT, **predictor)
    tail = t > 0.75 * t[-1]
    assert np.abs(res.x[tail, 0] - x[tail]).max() < 0.1 * amp
    within_limits(res, lim)


def test_ramp_from_rest_settles_to_machine_precision():
    t = np.arange(0.0, 30.0, DT)
    res = track(SMALL, 2.0 * t, DT)
    assert abs(res.x[-1, 0] - 2.0 * t[-1]) < 1e-9 and abs(res.dx[-1, 0] - 2.0) < 1e-9


def test_linearised_error_dynamics_has_a_triple_pole_at_minus_omega():
    # On a clean constant target with the estimate exact, a small position offset decays as the linearisation
    # e''' + 3 w e'' + 3 w^2 e' + w^3 e = 0 says (docs/tracker.md, section 3): e(t) = e0 (1 + w t + (w t)^2 / 2) exp(-w t)
    lim = Limits(5.0, 3.0, 4.0)
    d = design(lim, DT)
    w = d.bandwidth
    est = TrackingGenerator(lim, dt=DT, noise_std=0.0)
    e0 = 1e-4
    state = est.initial_state(np.array([0.0]), x0=[e0])
    p = est.params()
    p[L.FF] = 0.0  # feed the exact target (rest at 0) forward, the estimator out of the loop
    t = np.arange(0.0, 3.0, DT)
    errs = []
    K.init(state, np.array([0.0]), p)
    for _ in t[1:]:
        state[L.XR, 0] = state[L.XV, 0] = state[L.XA, 0] = state[L.XJ, 0] = 0.0
        K.step(state, np.array([0.0]), DT, p)
        errs.append(state[L.P, 0])
    tt = t[1:]
    expected = e0 * (1 + w * tt + (w * tt) ** 2 / 2) * np.exp(-w * tt)
    assert np.abs(np.array(errs) - expected).max() < 0.02 * e0  # explicit steps of h = 0.01 s against w = 5.3 rad/s


# --- the guarantee ---------------------------------------------------------------------------------------------
def test_braking_keeps_the_invariant_set():
    # from (v, a) on the boundary v_stop = v_hi, braking at the limit ends at or below v_hi, a shrinking
    J, h = 4.0, 0.01
    for a in (3.0, 1.234, 0.02, 0.004):
        v = 5.0 - (a * a / (2 * J) + J * h * h / 8)
        vmax = v
        while a > 0:
            j = SF.brake(a, J, h)
            v, a = v + a * h + 0.5 * j * h * h, a + j * h
            vmax = max(vmax, v)
        assert vmax <= 5.0 * (1 + 1e-15)


@st.composite
def limits_and_input(draw):
    v = draw(st.floats(0.3, 30.0))
    acc = draw(st.floats(0.1, 30.0))
    jerk = draw(st.floats(0.1, 300.0))
    mode = draw(st.sampled_from(["symmetric", "vertical", "per_axis"]))
    if mode == "vertical":
        lim = Limits(v, acc, jerk, v_up_max=v * draw(st.floats(0.1, 1.0)), v_down_max=v * draw(st.floats(0.1, 1.0)),
                     accel_vertical_max=acc * draw(st.floats(0.1, 1.0)), vertical_axis=1)
    elif mode == "per_axis":  # a limit of its own per axis, the last one vertical
        f = [draw(st.floats(0.1, 1.0)) for _ in range(7)]
        lim = Limits((v, v * f[0], v * f[1]), (acc, acc * f[2], acc * f[3]), (jerk, jerk * f[4], jerk * f[5]),
                     v_up_max=v * f[6], v_down_max=v * f[1], vertical_axis=2)
    else:
        lim = Limits(v, acc, jerk)
    kind = draw(st.sampled_from(["steps", "noise", "outliers", "fast_ramp", "nan_bursts", "jittered"]))
    start = draw(st.sampled_from(["rest", "inside", "boundary"]))
    return lim, kind, draw(st.integers(0, 2**31 - 1)), draw(st.floats(1e-3, 5e-2)), start


def admissible_start(lim, h, start, rng, n_axes=3):
    """``(v0, a0)`` per axis in the invariant set S: rest, uniform in S, or on its boundary (braking ends on a limit)."""
    v_lo, v_hi, acc, jerk = lim.per_axis(n_axes)
    v0, a0 = np.zeros(n_axes), np.zeros(n_axes)
    for j in range(n_axes):
        if start == "rest":
            continue
        a = rng.uniform(-acc[j], acc[j])
        d = a * a / (2 * jerk[j]) + min(abs(a) * h / 2, jerk[j] * h * h / 8)  # docs/tracker.md, section 2
        lo, hi = (v_lo[j], v_hi[j] - d) if a > 0 else (v_lo[j] + d, v_hi[j])
        if lo > hi:
            continue
        v = hi if start == "boundary" and a > 0 else lo if start == "boundary" else rng.uniform(lo, hi)
        m = start_margin(a, v_lo[j], v_hi[j], jerk[j], h)  # the admission's rounding margin: inward by it
        v = min(max(v, lo + m), hi - m) if lo + m <= hi - m else v
        while not admissible(v, a, v_lo[j], v_hi[j], acc[j], jerk[j], h):  # rounding: move inward by ulps
            v = np.nextafter(v, lo if a > 0 else hi)
        v0[j], a0[j] = v, a
    return v0, a0


def checked(lim, dt, t, x, start, rng, **kw):
    """The run through the kernel's checking path (every step observed, NaN fed to the kernel), which must give
    bitwise the numbers of the production face ``run(..., nan_policy="hold")``, and every step within the limits."""
    est = TrackingGenerator(lim, dt=dt, **kw)
    v0, a0 = admissible_start(lim, est.design.step, start, rng)
    est = TrackingGenerator(lim, dt=dt, v0=v0, a0=a0, **kw)
    out, obs = step_check.tracker_run(est, t, x)
    res = est.run(t, x, nan_policy="hold")
    assert np.array_equal(out, np.stack([res.x, res.dx, res.ddx]))  # the checking path is the production kernel
    step_check.assert_within(obs, lim)


def adversarial(kind, rng, n, v, dt):
    t = dt * np.arange(n)
    if kind == "steps":
        x = np.cumsum(rng.uniform(-1000, 1000, (n, 3)) * (rng.random((n, 1)) < 0.02), axis=0)
    elif kind == "noise":
        x = rng.normal(0.0, rng.uniform(0.01, 100.0), (n, 3))
    elif kind == "outliers":
        s = rng.uniform(0.01, 1.0)
        x = 0.3 * v * t[:, None] + rng.normal(0, s, (n, 3)) + 100 * s * (rng.random((n, 3)) < 0.01)
    elif kind == "fast_ramp":
        x = rng.uniform(3, 10) * v * t[:, None] * rng.choice([-1.0, 1.0], 3)
    elif kind == "nan_bursts":
        x = rng.normal(0, 5 * v * dt, (n, 3)).cumsum(axis=0)
        for s0 in rng.integers(1, n - 1, 5):
            x[s0:s0 + rng.integers(1, 50)] = np.nan
    else:
        t = np.cumsum(dt * rng.uniform(0.2, 3.0, n))
        x = rng.normal(0, 10.0, (n, 3)) + 100.0 * (t[:, None] > t[n // 2])
    return t, x


@settings(max_examples=60, deadline=None)
@given(case=limits_and_input())
def test_no_limit_is_ever_broken_on_adversarial_inputs(case):
    lim, kind, seed, dt, start = case
    rng = np.random.default_rng(seed)
    t, x = adversarial(kind, rng, 600, float(np.max(lim.v_max)), dt)
    checked(lim, dt, t, x, start, rng)


def in_S(v, a, vlo, vhi, A, J, hmax, tol=0.0):
    """The invariant set S of docs/tracker.md, section 2, written from its definition (not the kernel's function):
    within the limits, and braking at J with steps <= hmax ends within [vlo, vhi]: v + sign(a) (a^2 / 2J +
    min(|a| hmax / 2, J hmax^2 / 8))."""
    d = a * a / (2.0 * J) + min(abs(a) * hmax / 2.0, J * hmax * hmax / 8.0)
    vs = v + math.copysign(d, a)
    s = tol * (abs(vlo) + abs(vhi))
    return vlo - s <= v <= vhi + s and abs(a) <= A * (1 + tol) and vlo - s <= vs <= vhi + s


def step_extremes(v, a, j, h):
    """Lowest and highest velocity over a step of constant jerk j from (v, a): its ends and, where a changes sign
    inside the step, the extremum v - a^2 / 2j."""
    v1 = v + a * h + 0.5 * j * h * h
    a1 = a + j * h
    vals = [v, v1] + ([v - a * a / (2.0 * j)] if a * a1 < 0.0 else [])
    return min(vals), max(vals), v1, a1


@settings(max_examples=200, deadline=None)
@given(u=st.floats(0.0, 1.0), a=st.floats(-1.0, 1.0), jn=st.lists(st.floats(-1e300, 1e300) | st.just(math.nan),
       min_size=1, max_size=30), hmax=st.floats(1e-4, 0.1), hfrac=st.floats(1e-3, 1.0), J=st.floats(0.1, 100.0),
       boundary=st.booleans())
def test_safety_filter_keeps_any_admissible_state_admissible(u, a, jn, hmax, hfrac, J, boundary):
    # a state anywhere in S (or on its boundary), steps of any h <= hmax, any sequence of nominal jerks (NaN too):
    # every step's jerk within J, the velocity within its limits at every instant of the step, the state in S after
    vlo, vhi, A = -1.5, 3.0, 2.0
    a = A * a
    d = a * a / (2 * J) + min(abs(a) * hmax / 2, J * hmax * hmax / 8)
    lo, hi = (vlo, vhi - d) if a > 0 else (vlo + d, vhi)
    assume(lo <= hi)
    v = (hi if a > 0 else lo) if boundary else lo + u * (hi - lo)
    assume(in_S(v, a, vlo, vhi, A, J, hmax))
    h = hmax * hfrac
    for jk in jn:
        j = SF.safe_jerk(v, a, jk, vlo, vhi, A, J, h, hmax)
        assert abs(j) <= J
        lo_v, hi_v, v, a = step_extremes(v, a, j, h)
        assert vlo * (1 + 1e-12) <= lo_v and hi_v <= vhi * (1 + 1e-12), (lo_v, hi_v)
        assert in_S(v, a, vlo, vhi, A, J, hmax, tol=1e-12)


# --- faces, twin ---------------------------------------------------------------------------------------------------
def test_stream_equals_batch_bitwise_regular_and_irregular():
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 20.0, DT)
    x = np.c_[2.0 * t, 3.0 * np.sin(0.5 * t), 10.0 * (t > 5)] + 0.02 * rng.normal(size=(t.size, 3))
    # every sample, every axis, all three outputs, bit for bit
    batch = track(SMALL, x, DT)
    stream = Tracker(SMALL, dt=DT)
    rows = np.array([np.concatenate(stream.update(s)) for s in x])
    assert np.array_equal(rows, np.hstack([batch.x, batch.dx, batch.ddx]))
    tj = np.cumsum(DT * rng.uniform(0.5, 1.5, t.size))
    est = TrackingGenerator(SMALL, dt=DT)
    b2 = est.run(tj, x)
    s2 = est.stream()
    rows = np.array([np.concatenate(s2.update(s, t=tk)) for tk, s in zip(tj, x)])
    assert np.array_equal(rows, np.hstack([b2.x, b2.dx, b2.ddx]))
    out = np.empty((3, 3))
    s3 = Tracker(SMALL, dt=DT)
    for k, s in enumerate(x):
        s3.update_into(s, out)
        assert np.array_equal(out, np.stack([batch.x[k], batch.dx[k], batch.ddx[k]])), k


@pytest.mark.parametrize("kind", ["clean", "noise", "outliers", "irregular"])
def test_kernel_matches_the_naive_twin(kind):
    t, x = naive.twin_input(kind, 11, DT)
    est = TrackingGenerator(SMALL, dt=DT, predictor="fading")  # 0.2's predictor (the bank: test_tracker_bank.py)
    res = est.run(t, x)
    d = est.design
    opts = dict(gate=5.0, k_accept=1, c_clip=3.0, t_ewma=1.5, n_warm=20, beta=est.params()[L.BETA], floor=1e-12,
                c_omega=4.0, hk=1.0, b1=0.5, b2=0.7)
    ax = naive.Axis(x[0], x[0], 0.0, 0.0, (-5.0, 5.0, 3.0, 4.0), (d.step, d.snap_intensity, -1.0), opts)
    rows = [(x[0], 0.0, 0.0, 0.0)] + [ax.update(x[k], t[k] - t[k - 1]) for k in range(1, len(x))]
    rows = np.array(rows)
    assert np.allclose(rows[:, 0], res.x[:, 0], rtol=0, atol=1e-8)
    assert np.allclose(rows[:, 1], res.dx[:, 0], rtol=0, atol=1e-8)
    assert np.allclose(rows[:, 2], res.ddx[:, 0], rtol=0, atol=1e-7)


def test_integration_converges_at_first_order_in_the_step():
    # jerk held over each step, evaluated at the step's start: an explicit first-order scheme for the law
    t = np.arange(0.0, 6.0, 0.02)
    x = 3.0 * np.sin(1.5 * t)
    ref = track(SMALL, x, 0.02, step=0.02 / 256, noise_std=0.0).x
    errs = [np.abs(track(SMALL, x, 0.02, step=0.02 / m, noise_std=0.0).x - ref).max() for m in (2, 4, 8, 16)]
    order = np.polyfit(np.log([1 / 2, 1 / 4, 1 / 8, 1 / 16]), np.log(errs), 1)[0]
    assert 0.8 < order < 1.3


def test_given_feedforward_is_used_and_matches_the_stream():
    t = np.arange(0.0, 20.0, DT)
    x = 2.0 * t
    res = track(SMALL, x, DT, velocity=np.full(t.size, 2.0))
    assert res.info["feedforward"] == "given" and abs(res.x[-1, 0] - x[-1]) < 1e-9
    s = Tracker(SMALL, dt=DT, feedforward="given")
    last = [s.update([xk], velocity=[2.0]) for xk in x][-1]
    assert np.array_equal(last.x, res.x[-1])


# --- bad input -----------------------------------------------------------------------------------------------------
def test_bad_input_is_one_clear_error():
    with pytest.raises(BoundsError, match="finite and > 0"):
        Limits(5.0, 3.0, math.inf)
    with pytest.raises(BoundsError, match="need vertical_axis"):
        Limits(5.0, 3.0, 4.0, v_up_max=2.0)
    with pytest.raises(BoundsError, match=r"step 0.1 s is too large .* use step <= 0.0625"):
        design(SMALL, 0.1, step=0.1)
    with pytest.raises(InputError, match="3 values, expected 2"):
        Tracker(SMALL, dt=DT, x0=[0.0, 0.0]).update([0.0, 0.0, 0.0])
    with pytest.raises(BoundsError, match="cannot be kept within the limits"):
        track(SMALL, np.zeros(10), DT, v0=5.0, a0=3.0)
    with pytest.raises(InputError, match="feedforward='given'"):
        Tracker(SMALL, dt=DT, feedforward="given").update([0.0])
    with pytest.raises(InputError, match="noise_std"):
        track(SMALL, np.zeros(10), DT, noise_std=-1.0)


# --- the order-3 predictor (position, velocity, acceleration; docs/tracker.md, section 4) ------------------------
def _char_poly(M):
    """Coefficients of det(z I - M) for a 3 x 3 matrix, from its invariants (no eigenvalue solver: a triple
    eigenvalue moves by ~eps^(1/3) under rounding, while the coefficients stay exact to rounding)."""
    minors = sum(np.linalg.det(M[np.ix_(ix, ix)]) for ix in ([0, 1], [0, 2], [1, 2]))
    return np.array([1.0, -np.trace(M), minors, -np.linalg.det(M)])


@pytest.mark.parametrize("rho", [0.0, 0.3, 0.9, 0.99, 0.9995])
@pytest.mark.parametrize("dt", [1.0, 0.01, 0.05])
def test_order3_fading_gains_give_a_triple_eigenvalue_rho(rho, dt):
    g0, g1, g2 = PK.fading_gains3(rho)
    F = np.array([[1.0, dt, dt * dt / 2], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    L = np.array([[g0], [g1 / dt], [g2 / dt ** 2]])
    M = (np.eye(3) - L @ np.array([[1.0, 0.0, 0.0]])) @ F
    D = np.diag([1.0, dt, dt * dt])  # the same matrix in scaled coordinates (the eigenvalues do not depend on dt)
    Ms = D @ M @ np.linalg.inv(D)
    assert np.allclose(_char_poly(Ms), np.poly([rho] * 3), rtol=0, atol=1e-9)
    # the characteristic polynomial is (z - rho)^3: every eigenvalue is rho
    assert abs(np.linalg.det(Ms - rho * np.eye(3))) < 1e-12 and np.abs(np.linalg.matrix_power(Ms - rho * np.eye(3),
                                                                                                3)).max() < 1e-9


@pytest.mark.parametrize("rho", [0.0, 0.5, 0.95])
def test_order3_innovation_ratio_is_the_white_noise_innovation_variance(rho):
    # steady error covariance P = M P M^T + L L^T of the fading observer under unit white noise; innovation variance
    # 1 + (F P F^T)_00 (docs/tracker.md, section 4)
    g = np.array(PK.fading_gains3(rho))
    F = np.array([[1.0, 1.0, 0.5], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]])
    M = (np.eye(3) - np.outer(g, [1.0, 0.0, 0.0])) @ F
    P = np.zeros((3, 3))
    for _ in range(20000):
        P = M @ P @ M.T + np.outer(g, g)
    assert abs(1.0 + (F @ P @ F.T)[0, 0] - PK.innovation_ratio3(rho)) < 1e-9
    assert PK.innovation_ratio3(0.0) == 20.0  # dead-beat: the variance of a third difference


@pytest.mark.parametrize("q, R, dt", [(1.0, 0.1, 0.01), (1.0, 1e-3, 0.05), (1e-3, 0.1, 0.01)])
def test_order3_bandwidth_rule_is_the_steady_kalman_pole_modulus(q, R, dt):
    # white jerk of intensity q, noise variance R: the steady Kalman filter's poles z = exp(s dt) have |s| = omega_e,
    # omega_e = (q / (R dt))^(1/6) (a Butterworth pattern of radius omega_e; docs/tracker.md, section 4)
    F = np.array([[1.0, dt, dt * dt / 2], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    Q = q * np.array([[dt ** 5 / 20, dt ** 4 / 8, dt ** 3 / 6], [dt ** 4 / 8, dt ** 3 / 3, dt ** 2 / 2],
                      [dt ** 3 / 6, dt ** 2 / 2, dt]])
    P = np.eye(3)
    for _ in range(100000):
        Pp = F @ P @ F.T + Q
        k = Pp[:, 0] / (Pp[0, 0] + R)
        P_new = Pp - np.outer(k, Pp[0])
        if np.abs(P_new - P).max() <= 1e-15 * np.abs(P).max():
            break
        P = P_new
    lam = np.linalg.eigvals((np.eye(3) - np.outer(k, [1.0, 0.0, 0.0])) @ F)
    we = (q / (R * dt)) ** (1.0 / 6.0)
    assert np.allclose(np.abs(np.log(lam)) / dt, we, rtol=1e-6)


@pytest.mark.parametrize("kind", ["clean", "noise", "outliers", "irregular", "given_noise"])
def test_order3_kernel_matches_the_naive_twin(kind):
    rng = np.random.default_rng(12)
    n = 700
    t = DT * np.arange(n)
    x = 3.0 * np.sin(0.5 * t) + (0.5 * t > 1.5) * 2.0
    if kind in ("noise", "outliers", "given_noise"):
        x = x + 0.05 * rng.normal(size=n)
    if kind == "outliers":
        x[rng.integers(50, n, 8)] += 5.0
    if kind == "irregular":
        t = np.cumsum(DT * rng.uniform(0.5, 1.5, n))
        x = 3.0 * np.sin(0.5 * t)
    noise = 0.05 if kind == "given_noise" else "auto"
    est = TrackingGenerator(SMALL, dt=DT, order=3, noise_std=noise, bandwidth_ratio=2.0)
    res = est.run(t, x)
    d = est.design
    opts = dict(gate=5.0, k_accept=1, c_clip=3.0, t_ewma=1.5, n_warm=20, beta=est.params()[L.BETA], floor=1e-12,
                c_omega=4.0, hk=1.0, b1=0.5, b2=0.7, c_e=2.0, order=3)
    ax = naive.Axis(x[0], x[0], 0.0, 0.0, (-5.0, 5.0, 3.0, 4.0),
                    (d.step, d.snap_intensity, -1.0 if noise == "auto" else noise), opts)
    rows = np.array([(x[0], 0.0, 0.0, 0.0)] + [ax.update(x[k], t[k] - t[k - 1]) for k in range(1, len(x))])
    assert np.allclose(rows[:, 0], res.x[:, 0], rtol=0, atol=1e-8)
    assert np.allclose(rows[:, 1], res.dx[:, 0], rtol=0, atol=1e-8)
    assert np.allclose(rows[:, 2], res.ddx[:, 0], rtol=0, atol=1e-7)


@pytest.mark.parametrize("rho, dt", [(0.0, 0.01), (0.44, 0.01), (0.97, 0.01), (0.8, 0.1)])
def test_order3_feasible_innovation_is_the_steady_innovation_of_the_whole_jerk(rho, dt):
    # docs/tracker.md section 3: on the fading observer of order 3 (gains of section 4) a constant jerk J leaves the
    # innovation J dt^3 / (1 - rho)^3 in steady state; no jerk within J leaves more (the impulse response of
    # (1 - rho z^-1)^-3 is >= 0), so the gate's bound is the tight one
    J = 4.0
    L0, L1, L2 = 1 - rho**3, 1.5 * (1 - rho)**2 * (1 + rho), (1 - rho)**3
    x = np.zeros(3)
    for k in range(1, int(60 / (1 - rho)) + 10):  # converged (rho^k k^2 < 1e-20), the cubic still small
        x = np.array([x[0] + dt * x[1] + dt * dt / 2 * x[2], x[1] + dt * x[2], x[2]])  # predict
        nu = J * (k * dt)**3 / 6 - x[0]
        x = x + np.array([L0, L1 / dt, L2 / dt**2]) * nu
    we = -math.log(rho) / dt if rho > 0 else math.inf
    assert nu == pytest.approx(J * dt**3 / (1 - rho)**3, rel=1e-9)
    assert PK.feasible_innovation(J, dt, we) == pytest.approx(nu, rel=1e-9)


def test_order3_gate_takes_no_feasible_jerk_for_an_outlier():
    # a sinusoid using the whole jerk limit of a fast vehicle, 0.1 mm of white noise given: every innovation is within
    # the gate's bound (before it, 66 rejections and re-acquisitions of 419 samples)
    lim = Limits(v_max=12.7, accel_max=115.0, jerk_max=1100.0)
    w = 1100.0 / 115.0
    t = np.arange(0.0, 40.0 / w, DT)
    x = 1100.0 / w**3 * np.sin(w * t + 0.3) + 1e-4 * np.random.default_rng(0).normal(size=t.size)
    res = track(lim, x, DT, order=3, noise_std=1e-4)
    assert res.info["rejected_samples"] == [0.0] and res.info["reacquisitions"] == [0.0]


def test_order3_predictor_keeps_no_jerk_and_a_lower_default_intensity():
    # the jerk row of the estimate stays 0; the default intensity is the white-jerk one, q3 = q4 (A / 4J)^2
    est = TrackingGenerator(SMALL, dt=DT, order=3)
    s = est.stream(dt=DT)
    rng = np.random.default_rng(0)
    for k in range(300):
        s.update([0.01 * k * k * DT * DT + 0.05 * rng.normal()])
    assert s._state[L.XJ, 0] == 0.0 and s._state[L.FADE, 0] == 1.0
    q4 = design(SMALL, DT, order=4).snap_intensity
    assert design(SMALL, DT, order=3).snap_intensity == pytest.approx(q4 * (3.0 / 16.0) ** 2, rel=1e-12)
    assert est.run(np.arange(3) * DT, np.zeros(3)).info["order"] == 3


@pytest.mark.parametrize("name, make", [
    ("ramp", lambda t: 2.0 * t),
    ("constant acceleration", lambda t: 0.1 * t * t),
])
def test_order3_zero_steady_error_on_ramps_and_parabolas(name, make):
    # both are in the order-3 model (constant acceleration): no steady lag, clean or with the noise estimate
    t = np.arange(0.0, 24.0, DT)
    x = make(t)
    res = track(SMALL, x, DT, order=3)
    tail = t > 0.7 * t[-1]
    assert np.abs(res.x[tail, 0] - x[tail]).max() < 1e-9 * np.abs(x).max()
    within_limits(res, SMALL)


@settings(max_examples=40, deadline=None)
@given(case=limits_and_input())
def test_no_limit_is_ever_broken_on_adversarial_inputs_order3(case):
    lim, kind, seed, dt, start = case
    rng = np.random.default_rng(seed)
    t, x = adversarial(kind, rng, 600, float(np.max(lim.v_max)), dt)
    checked(lim, dt, t, x, start, rng, order=3)


def test_order_is_threaded_through_every_face_and_validated():
    t = np.arange(0.0, 5.0, DT)
    x = 3.0 * np.sin(0.5 * t) + 0.02 * np.random.default_rng(1).normal(size=t.size)
    batch = track(SMALL, x, DT, order=3, bandwidth_ratio=2.0)
    s = Tracker(SMALL, dt=DT, order=3, bandwidth_ratio=2.0)
    rows = np.array([s.update([xk]).x for xk in x])
    assert np.array_equal(rows, batch.x) and s.design.order == 3 and s.design.bandwidth_ratio == 2.0
    assert not np.array_equal(batch.x, track(SMALL, x, DT, order=4, bandwidth_ratio=2.0).x)
    for bad in (2, 5, 3.0, "3", True):
        with pytest.raises(InputError, match="order must be 3 or 4"):
            design(SMALL, DT, order=bad)
    assert design(SMALL, DT).predictor == "bank" and design(SMALL, DT, order=None).order == 3  # the default
    assert design(SMALL, DT, predictor="bank").order == 3
    assert design(SMALL, DT, order=4).predictor == "fading"  # an order alone is 0.2's predictor of that order
    with pytest.raises(InputError, match="needs predictor='fading'"):
        design(SMALL, DT, order=4, predictor="bank")
    with pytest.raises(InputError, match="predictor must be 'bank'"):
        Tracker(SMALL, dt=DT, predictor="kalman")
    with pytest.raises(InputError, match="order must be 3 or 4"):
        Tracker(SMALL, dt=DT, order=5)


def test_declared_axis_count_refuses_a_wrong_first_sample():
    from refshaper import Limits, Tracker
    from refshaper.errors import InputError

    lim = Limits(5.0, 3.0, 4.0)
    trk = Tracker(lim, dt=0.01, n_axes=3)
    assert trk.n_axes == 3
    with pytest.raises(InputError, match=r"^sample has 2 values, expected 3 \(one per axis\)$"):
        trk.update([0.0, 1.0])  # the first sample: refused at once, not at the second
    out = np.empty((3, 2))
    with pytest.raises(InputError, match="out"):
        trk.update_into(np.zeros(2), out)
    x, _, _ = trk.update([0.0, 1.0, 2.0])  # the refusals changed nothing
    assert x.tolist() == [0.0, 1.0, 2.0]
    with pytest.raises(InputError, match="initial state has 2 axes, but n_axes = 3"):
        Tracker(lim, dt=0.01, x0=[0.0, 0.0], n_axes=3)
    for bad in (0, 2.0, True, "3"):
        with pytest.raises(InputError, match="n_axes must be a whole number of axes >= 1"):
            Tracker(lim, dt=0.01, n_axes=bad)
    assert Tracker(lim, dt=0.01).n_axes is None  # undeclared: the first sample's length sets it
