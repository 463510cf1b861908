"""The follower (``follow="estimate"``, issue 19 item 2, docs/tracker.md section 3): its gain's closed form, the
kernel against a naive twin of the reference's recursion, "off" the tracker of before bit for bit, batch == stream,
the limits at every integration step on adversarial input in every limit mode (limits changed in flight too), the
output nearer the estimate's velocity, and bad input in one line."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import step_check
from refshaper import InputError, Limits, Tracker, TrackingGenerator, track
from refshaper._kernels import step_observer as so
from refshaper.limits import LIMIT_RTOL
from refshaper.methods.tracker import _follower_kernel, _tracker_layout as lay
from refshaper.methods.tracker.follower import position_gain
from test_tracker_set_limits import limit_modes, observed_schedule

DT = 0.01
SMALL = Limits(5.0, 3.0, 4.0)


@pytest.mark.parametrize("s2,xsd", [(1e-4, 0.05), (4e-2, 0.01), (1e-8, 1.0)])
def test_the_offset_of_white_jumps_has_the_estimates_variance(s2, xsd):
    # d_k = rho (d_{k-1} - u_k), rho = 1 / (1 + w_r dt): stationary variance s2 rho^2 / (1 - rho^2) = xsd^2
    # (rho^2 / (1 - rho^2) = 1 / (x (2 + x)), x = w_r dt: the form without the cancellation near rho = 1)
    x = position_gain(s2, xsd, DT) * DT
    assert s2 / (x * (2.0 + x)) == pytest.approx(xsd * xsd, rel=1e-9)
    assert position_gain(0.0, xsd, DT) == math.inf and position_gain(s2, 0.0, DT) == math.inf


def _naive_reference(est, xsd, jf, kw, c_dtt):
    """The reference of docs/tracker.md section 3 in plain Python: r(-dt) = the last reference, v_f = v^ - w_r d,
    w_r from the EWMA of the squared jumps (weight max(dt / T, 1 / m)), at most the law's kappa1 = w / 3."""
    x_f, s2, prev = est[0, 0], 0.0, est[0]
    out = [(est[0, 0], est[0, 1])]
    for k in range(1, est.shape[0]):
        x, v, a = est[k]
        xb = x - DT * v + 0.5 * DT * DT * a - DT ** 3 * jf[k] / 6.0
        u = xb - prev[0]
        s2 += max(c_dtt, 1.0 / k) * (u * u - s2)
        wr = min(position_gain(s2, xsd[k], DT), kw[k] / 3.0)
        d = (x_f - xb) / (1.0 + wr * DT)
        x_f = x + d
        out.append((x_f, v - wr * d))
        prev = est[k]
    return np.array(out)


def test_the_kernels_reference_is_its_naive_twin_and_continuous():
    rng = np.random.default_rng(3)
    n = 300
    t = DT * np.arange(n)
    est = np.c_[np.sin(t) + 0.01 * rng.normal(size=n), np.cos(t) + 0.1 * rng.normal(size=n), rng.normal(size=n)]
    xsd, jf, kw = 0.01 + 0.005 * rng.random(n), rng.normal(size=n), rng.uniform(5.0, 200.0, n)
    st_ = np.zeros((lay.N_STATE, 1))
    st_[lay.FADE, 0], st_[lay.C_DTT, 0] = 1.0, DT / 1.5
    got = []
    for k in range(n):
        st_[[lay.XR, lay.XV, lay.XA, lay.JF, lay.XSD, lay.KW], 0] = *est[k], jf[k], xsd[k], kw[k]
        last = st_[lay.FR, 0]
        _follower_kernel.follow_reference(st_, DT, np.zeros(lay.N_PARAMS))
        r, v, a = st_[lay.XR, 0], st_[lay.XV, 0], est[k, 2]
        if k > 0:  # the law's back-extrapolation of the reference starts where the last interval ended
            assert r - DT * v + 0.5 * DT * DT * a - DT ** 3 * jf[k] / 6.0 == pytest.approx(last, abs=1e-12)
        got.append((r, v))
        _follower_kernel.follow_restore(st_)
        assert st_[lay.XR, 0] == est[k, 0] and st_[lay.XV, 0] == est[k, 1]
    twin = _naive_reference(est, xsd, jf, kw, DT / 1.5)
    assert np.allclose(np.array(got), twin, rtol=0, atol=1e-12)
    assert np.std(np.array(got)[1:, 0] - est[1:, 0]) < 2.0 * xsd.max()  # the offset within the estimate's sd


def _case(seed):
    rng = np.random.default_rng(seed)
    t = DT * np.arange(800)
    x = np.c_[np.sin(1.3 * t) + 0.05 * rng.normal(size=t.size), 0.2 * t * t + 0.02 * rng.normal(size=t.size)]
    x[300] += 4.0  # a real step, then an outlier
    x[500, 1] -= 30.0
    return t, x


def test_off_is_the_tracker_of_before_and_batch_is_the_stream():
    t, x = _case(1)
    a, b = track(SMALL, x, DT, predictor="bank"), track(SMALL, x, DT, predictor="bank", follow="off")
    assert np.array_equal(a.x, b.x) and np.array_equal(a.dx, b.dx) and np.array_equal(a.dx_std, b.dx_std)
    res = track(SMALL, x, DT, predictor="bank", follow="estimate")
    assert res.info["follow"] == "estimate" and not np.array_equal(res.dx, a.dx)
    s = Tracker(SMALL, dt=DT, predictor="bank", follow="estimate")
    for k, row in enumerate(x):
        got = s.update(row)
        assert np.array_equal(got.x, res.x[k]) and np.array_equal(got.dx, res.dx[k]), k


def test_the_output_follows_the_estimates_velocity_more_closely():
    # a noisy gentle target under loose limits (the estimate within them): the law of before re-filters the
    # estimate's position jumps into velocity, the follower does not
    rng = np.random.default_rng(7)
    t = DT * np.arange(1500)
    lim = Limits(30.0, 300.0, 3000.0)
    dev = {}
    for follow in ("off", "estimate"):
        e = []
        for seed in range(3):
            y = 3.0 * np.sin(2.0 * t + seed) + 0.1 * rng.normal(size=t.size)
            r = track(lim, y, DT, predictor="bank", follow=follow)
            e.append(np.sqrt(np.mean((r.dx[200:, 0] - r.info["predictor_estimate"]["dx"][200:, 0]) ** 2)))
        dev[follow] = float(np.mean(e))
    assert dev["estimate"] < 0.9 * dev["off"], dev  # measured 0.81 (3 seeds)


def _hostile(rng, kind, n, na):
    t = DT * np.arange(n)
    x = {"steps": np.cumsum(rng.uniform(-50, 50, (n, na)) * (rng.random((n, 1)) < 0.01), axis=0),
         "noise": rng.normal(0.0, 5.0, (n, na)),
         "too_fast": 30.0 * t[:, None] * rng.choice([-1.0, 1.0], na) + 0.05 * rng.normal(size=(n, na)),
         "sine": 20.0 * np.sin(rng.uniform(0.5, 3.0) * t[:, None] + rng.uniform(0, 6, na))
         + rng.uniform(0, 0.3) * rng.normal(size=(n, na))}[kind]
    bad = rng.integers(0, n, 8)
    x[bad] += rng.normal(size=(8, na)) * 40.0  # outliers
    k0 = int(rng.integers(50, n - 40))
    x[k0:k0 + int(rng.integers(1, 30))] = np.nan  # a NaN burst
    return t, x


@pytest.mark.parametrize("option", [{"follow": "estimate"}, {"law": "time_optimal"}])
@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), kind=st.sampled_from(["steps", "noise", "too_fast", "sine"]),
       shape=st.sampled_from(["per_axis", "euclid", "angles"]))
def test_the_follower_and_the_time_optimal_law_keep_the_limits_at_every_step_on_hostile_input(option, seed, kind,
                                                                                               shape):
    rng = np.random.default_rng(seed)
    v, a, j = (float(rng.uniform(0.3, 20)), float(rng.uniform(0.3, 10)), float(rng.uniform(0.5, 50)))
    lim = {"per_axis": Limits((v, 2 * v, v), (a, a, 0.5 * a), (j, 3 * j, j)),
           "euclid": Limits(v, a, j, horizontal_norm="euclid", vertical_axis=2),
           "angles": Limits(v, a, j, wrap_axes=(1,))}[shape]
    t, x = _hostile(rng, kind, 700, 3)
    out, obs = step_check.tracker_run(TrackingGenerator(lim, dt=DT, predictor="bank", **option), t, x)
    step_check.assert_within(obs, lim)
    assert np.all(np.isfinite(out))


@settings(max_examples=25, deadline=None)
@given(data=st.data(), n=st.integers(1, 3), seed=st.integers(0, 2**31 - 1))
def test_the_follower_keeps_new_limits_changed_in_flight(data, n, seed):
    rng = np.random.default_rng(seed)
    first = data.draw(limit_modes(n))
    sched = [(float(ts), data.draw(limit_modes(n))) for ts in np.unique(np.round(rng.uniform(1.0, 7.0, 2), 2))]
    t, x = _hostile(rng, str(rng.choice(["steps", "noise", "too_fast", "sine"])), 800, n)
    x = np.where(np.isfinite(x), x, 0.0)  # the schedule's batch face refuses NaN (nan_policy "raise")
    checked = 0
    for lim, obs in observed_schedule(TrackingGenerator(first, dt=DT, predictor="bank", follow="estimate"), t, x,
                                      sched):
        seen = obs[:, so.O_NSTEP] > 0
        if seen.any():
            v_lo, v_hi, acc, jerk = lim.per_axis(n)
            r = LIMIT_RTOL
            assert np.all(obs[seen, so.O_VMAX] <= v_hi[seen] * (1 + r)) and np.all(
                obs[seen, so.O_VMIN] >= v_lo[seen] * (1 + r))
            assert np.all(obs[seen, so.O_AABS] <= acc[seen] * (1 + r)) and np.all(
                obs[seen, so.O_JABS] <= jerk[seen] * (1 + r))
            checked += 1
    assert checked >= 1


@pytest.mark.parametrize("kw,match", [({"follow": "yes"}, "'off' or 'estimate'"), ({"follow": None}, "'off'"),
                                      ({"follow": "estimate", "predictor": "fading"}, "needs predictor='bank'")])
def test_bad_follow_is_a_one_line_error(kw, match):
    for face in (lambda: track(SMALL, np.zeros(10), DT, **kw), lambda: Tracker(SMALL, dt=DT, **kw),
                 lambda: TrackingGenerator(SMALL, dt=DT, **kw)):
        with pytest.raises(InputError, match=match) as e:
            face()
        assert "\n" not in str(e.value)
    with pytest.raises(InputError, match="feedforward"):
        Tracker(SMALL, dt=DT, predictor="bank", follow="estimate", feedforward="given")
    with pytest.raises(InputError, match="velocity"):
        track(SMALL, np.zeros(10), DT, predictor="bank", follow="estimate", velocity=np.zeros(10))
