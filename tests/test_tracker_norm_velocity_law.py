"""The time-optimal velocity law under the horizontal Euclidean norm (``law="time_optimal"``,
``horizontal_norm="euclid"``, docs/tracker.md section 2.1): the vector synthesis against a naive twin, the per-axis
law along a line at any heading, the components' common time in closed form, the axes' symmetries, the acceleration
and jerk discs; clean targets unchanged (the nested vector law bit for
bit), one verdict for the group, and the norms at every integration step on hostile input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings

import step_check
from refshaper import Limits, Tracker, TrackingGenerator, track
from refshaper.methods.tracker import _norm_law_kernel as NL
from refshaper.methods.tracker import _tracker_layout as L
from refshaper.methods.tracker._velocity_law_kernel import velocity_jerk
from scipy.optimize import brentq
from test_tracker_velocity_law import _naive_jerk
from test_tracker import adversarial
from test_tracker_norm import norm_case, start_in_S2

DT = 0.01
HN = 3.0  # (x, y, z up): the vertical axis 2, the group (0, 1)


def _alone_time(z, a, jmax):
    """The least time of z'' = u, |u| <= J, from (z, a) to rest at 0 (Pontryagin's bang-bang with one switch)."""
    x, v = z / jmax, a / jmax
    s = x + v * abs(v) / 2.0
    g = 1.0 if s > 0 or (s == 0 and v > 0) else -1.0
    return g * v + 2.0 * math.sqrt(max(g * x + v * v / 2.0, 0.0))


def _least_jerk_by_bisection(z, a, t):
    """The least J with _alone_time(z, a, J) <= t, by bisection (the kernel solves it in closed form)."""
    if z == 0.0 and a == 0.0:
        return 0.0
    lo, hi = 1e-300, 1e300
    for _ in range(2200):
        mid = math.sqrt(lo * hi)
        lo, hi = (lo, mid) if _alone_time(z, a, mid) <= t else (mid, hi)
        if hi <= lo * (1 + 1e-15):
            break
    return hi


def _naive(v, a, vt, vmax, amax, jmax, h):
    """docs/tracker.md section 2.1 in plain numpy: v_t within the V-disc; the common time t of the components
    (sum J_i(t)^2 = J^2, brentq) with each J_i by bisection; each component Han's fhan at J_i (the per-axis law's naive
    twin, tests/test_tracker_velocity_law.py); a + h u projected onto the A-disc and u onto the J-disc."""
    nt = np.linalg.norm(vt)
    vt = vt * (vmax / nt) if nt > vmax else vt
    z = (v - vt) - 0.5 * h * a
    hi = max(_alone_time(z[i], a[i], jmax / math.sqrt(2.0)) for i in range(2))
    if hi > 0.0:
        lo = max(_alone_time(z[i], a[i], jmax) for i in range(2))
        f = lambda t: sum(_least_jerk_by_bisection(z[i], a[i], t) ** 2 for i in range(2)) - jmax ** 2
        t = brentq(f, lo, hi, xtol=1e-15 * hi, rtol=1e-15) if lo < hi and f(lo) > 0 else hi
        js = [_least_jerk_by_bisection(z[i], a[i], t) for i in range(2)]
    else:
        js = [0.0, 0.0]
    u = np.array([_naive_jerk(z[i] + 0.5 * h * a[i], a[i], 0.0, math.inf, js[i], h) if js[i] > 0 else 0.0
                  for i in range(2)])
    a1 = a + h * u
    na1 = np.linalg.norm(a1)
    if na1 > amax:
        u = (a1 * (amax / na1) - a) / h
    nu = np.linalg.norm(u)
    return u * (jmax / nu) if nu > jmax else u


def _kernel(v, a, vt, vmax, amax, jmax, h):
    st = np.zeros((L.N_STATE, 3))
    st[L.V, :2], st[L.A, :2], st[L.VCMD, :2] = v, a, vt
    st[L.JERK, 2] = 123.0  # the vertical axis: not the group's
    finite = NL.time_optimal_jerk(st, HN, 0, vmax, amax, jmax, h)
    assert st[L.JERK, 2] == 123.0
    return finite, st[L.JERK, :2].copy()


def _draw(rng):
    jmax, amax, h = rng.uniform(0.5, 50.0), rng.uniform(0.5, 10.0), rng.choice([1e-3, 3e-3, 1e-2])
    vmax = rng.uniform(0.5, 30.0)
    scale = jmax * h * h * 10.0 ** rng.uniform(-2, 3)
    v, vt = rng.normal(size=2) * scale, rng.normal(size=2) * scale * rng.choice([1.0, 1e4])
    a = rng.normal(size=2)
    a *= rng.uniform(0.0, amax) / np.linalg.norm(a) * rng.choice([1.0, 1e-3])
    return v, a, vt, vmax, amax, jmax, h


def test_the_vector_law_is_its_naive_twin():
    rng = np.random.default_rng(11)
    for _ in range(1500):
        v, a, vt, vmax, amax, jmax, h = _draw(rng)
        finite, u = _kernel(v, a, vt, vmax, amax, jmax, h)
        assert finite
        np.testing.assert_allclose(u, _naive(v, a, vt, vmax, amax, jmax, h), rtol=1e-7, atol=1e-7 * jmax)


def test_along_a_line_it_is_the_per_axis_law():
    # z and a collinear (a velocity step from rest, a braking along the error): the fewest-steps synthesis of the
    # line, the per-axis kernel's (velocity_jerk) along it, at any heading
    rng = np.random.default_rng(12)
    for _ in range(3000):
        _, _, _, vmax, amax, jmax, h = _draw(rng)
        n = np.array([math.cos(q := rng.uniform(0, 2 * math.pi)), math.sin(q)])
        scale = jmax * h * h * 10.0 ** rng.uniform(-2, 3)
        e, acc, vt = rng.normal() * scale, rng.uniform(-amax, amax) * rng.choice([1.0, 1e-3]), rng.uniform(-1, 1)
        vt *= vmax
        _, u = _kernel(n * (vt + e), n * acc, n * vt, vmax, amax, jmax, h)
        np.testing.assert_allclose(u, n * velocity_jerk(vt + e, acc, vt, amax, jmax, h), rtol=1e-7,
                                   atol=1e-7 * jmax)


def test_it_commutes_with_the_axes_symmetries_and_keeps_the_discs():
    # the components' shares are the axes' (not rotation-invariant off a line): swaps and reflections of the axes
    rng = np.random.default_rng(13)
    for _ in range(3000):
        v, a, vt, vmax, amax, jmax, h = _draw(rng)
        R = np.array([[0.0, 1.0], [1.0, 0.0]]) if rng.random() < 0.5 else np.diag(rng.choice([-1.0, 1.0], 2))
        _, u = _kernel(v, a, vt, vmax, amax, jmax, h)
        _, ur = _kernel(R @ v, R @ a, R @ vt, vmax, amax, jmax, h)
        np.testing.assert_allclose(ur, R @ u, rtol=1e-9, atol=1e-9 * jmax)
        assert np.linalg.norm(u) <= jmax * (1 + 1e-12)
        assert np.linalg.norm(a + h * u) <= amax * (1 + 1e-12)


def test_the_shares_bring_the_components_to_rest_together():
    # the common time t: each component alone at its share J_i(t) takes t, and sum J_i^2 = J^2 (closed forms)
    rng = np.random.default_rng(14)
    for _ in range(2000):
        z, a, t = rng.normal() * 10.0 ** rng.uniform(-3, 2), rng.normal() * 10.0 ** rng.uniform(-3, 2), 0.0
        t = _alone_time(z, a, 1.0) * rng.uniform(0.2, 5.0)
        j = NL._least_jerk(z, a, t)
        assert _alone_time(z, a, j) == pytest.approx(t, rel=1e-9)
        assert j == pytest.approx(_least_jerk_by_bisection(z, a, t), rel=1e-9)
        assert NL._alone_time(z, a, 1.0) == pytest.approx(_alone_time(z, a, 1.0), rel=1e-12, abs=1e-300)


def test_a_non_finite_target_gives_a_zero_jerk_and_says_so():
    finite, u = _kernel(np.zeros(2), np.zeros(2), np.array([math.nan, 1.0]), 5.0, 3.0, 4.0, 0.01)
    assert not finite and np.array_equal(u, np.zeros(2))


# --- the tracker -----------------------------------------------------------------------------------------------
LIM = Limits(8.0, 3.0, 4.0, v_up_max=3.0, v_down_max=1.5, vertical_axis=2, horizontal_norm="euclid")


def _clean(kind, heading):
    t = DT * np.arange(2500)
    c, s = math.cos(heading), math.sin(heading)
    u = {"ramp": 3.0 * t, "sine": 6.0 * np.sin(0.4 * t), "step": np.where(t > 2.0, 40.0, 0.0)}[kind]
    return t, np.column_stack([c * u, s * u, 0.2 * u])


@pytest.mark.parametrize("kind", ["ramp", "sine", "step"])
@pytest.mark.parametrize("heading", [0.0, 0.7, math.pi / 4, 2.5])
def test_clean_targets_give_the_nested_vector_law_bit_for_bit(kind, heading):
    t, x = _clean(kind, heading)
    a = track(LIM, x, DT, predictor="bank")
    b = track(LIM, x, DT, predictor="bank", law="time_optimal")
    for f in ("x", "dx", "ddx", "dddx"):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f


def test_on_noise_the_group_has_one_verdict_and_the_law_acts():
    rng = np.random.default_rng(4)
    t = DT * np.arange(600)
    x = np.column_stack([3.0 * np.sin(t), 0.0 * t, 2.0 * np.cos(0.5 * t)]) + 0.1 * rng.normal(size=(t.size, 3))
    x[:, 1] = 0.1 * rng.normal(size=t.size) * 1e-6  # y: all but clean
    lim = Limits(10.0, 10.0, 30.0, vertical_axis=2, horizontal_norm="euclid")
    trk = Tracker(lim, dt=DT, predictor="bank", law="time_optimal")
    verdicts = []
    for k in range(t.size):
        trk.update(x[k])
        verdicts.append(trk._state[L.TOACT, :2].copy())
    verdicts = np.array(verdicts)
    assert np.all(verdicts[:, 0] == verdicts[:, 1])  # one verdict for the pair
    assert verdicts[100:, 0].mean() > 0.5  # it acts on the noisy record
    nested = track(lim, x, DT, predictor="bank")
    to = track(lim, x, DT, predictor="bank", law="time_optimal")
    assert not np.array_equal(nested.dx[:, :2], to.dx[:, :2])
    tn = np.linalg.norm(to.dddx[:, :2], axis=1)
    assert tn.max() <= 30.0 * (1 + 1e-9) and np.linalg.norm(to.ddx[:, :2], axis=1).max() <= 10.0 * (1 + 1e-9)


def test_a_noisy_record_along_an_axis_is_the_per_axis_law():
    # y and z at rest, exactly: the pair's motion is on the x line, where the vector law is the per-axis law (the
    # target, its position correction and the verdict the per-axis stage's; the norm's filter the scalar one there)
    rng = np.random.default_rng(4)
    t = DT * np.arange(800)
    u = 3.0 * np.sin(t) + 0.1 * rng.normal(size=t.size)
    vec = track(Limits(10.0, 10.0, 30.0, vertical_axis=2, horizontal_norm="euclid"),
                np.column_stack([u, 0.0 * t, 0.0 * t]), DT, predictor="bank", law="time_optimal")
    one = track(Limits(10.0, 10.0, 30.0), u, DT, predictor="bank", law="time_optimal")
    nested = track(Limits(10.0, 10.0, 30.0, vertical_axis=2, horizontal_norm="euclid"),
                   np.column_stack([u, 0.0 * t, 0.0 * t]), DT, predictor="bank")
    assert np.all(vec.dx[:, 1:] == 0.0)
    np.testing.assert_allclose(vec.dx[:, 0], one.dx[:, 0], rtol=0, atol=1e-9)  # measured 4e-15
    np.testing.assert_allclose(vec.x[:, 0], one.x[:, 0], rtol=0, atol=1e-9)
    assert np.abs(nested.dx[:, 0] - one.dx[:, 0]).max() > 0.1  # measured 1.8: the law is not the nested one


def test_a_noisy_leg_faster_than_the_limit_keeps_its_heading():
    rng = np.random.default_rng(2)
    t = np.arange(0.0, 30.0, DT)
    u = np.array([math.cos(math.radians(15.0)), math.sin(math.radians(15.0))])
    x = np.column_stack([20.0 * t * u[0], 20.0 * t * u[1], 0.0 * t]) + 0.1 * rng.normal(size=(t.size, 3))
    nested = track(LIM, x, DT, predictor="bank")
    to = track(LIM, x, DT, predictor="bank", law="time_optimal")
    cross = lambda r: np.abs(r.x[500:, 0] * u[1] - r.x[500:, 1] * u[0]).max()
    assert cross(nested) < 1.0  # measured 0.56 m
    assert cross(to) < 1.0  # before the mend 104.5 m (the heading of the components clipped at +-V, toward 45 degrees)


@settings(max_examples=40, deadline=None)
@given(case=norm_case())
def test_the_norms_hold_at_every_step_on_hostile_input(case):
    (v, acc, jerks, kw), kind, seed, dt, start = case
    lim = Limits(v, acc, jerks, horizontal_norm="euclid", **kw)
    rng = np.random.default_rng(seed)
    t, x = adversarial(kind, rng, 600, v, dt)
    est = TrackingGenerator(lim, dt=dt, predictor="bank", law="time_optimal")
    v0, a0 = start_in_S2(lim, est.design.step, start, rng)
    est = TrackingGenerator(lim, dt=dt, v0=v0, a0=a0, predictor="bank", law="time_optimal")
    out, obs = step_check.tracker_run(est, t, x)
    res = est.run(t, x, nan_policy="hold")
    assert np.array_equal(out, np.stack([res.x, res.dx, res.ddx]))  # the checking path is the production kernel
    step_check.assert_within(obs, lim)
