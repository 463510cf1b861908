"""The tracker's published uncertainty (``x_std, dx_std, ddx_std``, ``Tracker.std``): the output's standard deviation.

Tiers: the closed form (:func:`output_std` against its definition, the angle axes), calibration on seeded noisy
targets (the truth within +-2 sd about 95 % of the time, and the mean-square error over the mean-square sd near 1,
which a std that is too large fails as well as one too small), and every face (batch, stream, lag, limits schedule,
timed, angle axes: finite, positive, of the output's shape; None where there is no posterior).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from refshaper import Limits, Tracker, track
from refshaper.methods.tracker import _tracker_layout as lay
from refshaper.methods.tracker import _uncertainty_kernel
from refshaper.methods.tracker.angles import wrap_angle
from refshaper.methods.tracker.uncertainty import output_std

DT = 0.01


def test_output_std_is_the_rms_error_under_the_posterior():
    rng = np.random.default_rng(0)
    o, e = rng.normal(size=(3, 50, 2)), rng.normal(size=(3, 50, 2))
    s = rng.uniform(0.1, 2.0, size=(3, 50, 2))
    got = output_std(o, e, s)
    assert np.allclose(got ** 2, (o - e) ** 2 + s ** 2, rtol=1e-12)
    assert np.all(got >= s) and np.array_equal(output_std(e, e, s), s)  # the output on the estimate: the estimate's
    # Monte Carlo: truth z ~ N(e, s^2), the mean square of o - z is the square of output_std
    z = e[..., None] + s[..., None] * rng.normal(size=(3, 50, 2, 4000))
    ms = np.mean((o[..., None] - z) ** 2, axis=-1)
    assert np.allclose(ms, got ** 2, rtol=0.1)


def test_the_kernel_matches_the_naive_twin_on_random_angles():
    # the twin: numpy, the difference wrapped to (-pi, pi] on the angle axes (axes 0 and 2 here)
    rng = np.random.default_rng(1)
    o, e = rng.uniform(-10.0, 10.0, size=(3, 200, 3)), rng.uniform(-10.0, 10.0, size=(3, 200, 3))
    s = rng.uniform(0.0, 1.0, size=(3, 200, 3))
    d = o - e
    d[0, :, [0, 2]] = wrap_angle(d[0, :, [0, 2]])
    assert np.allclose(output_std(o, e, s, wrap_axes=(0, 2)), np.sqrt(d * d + s * s), rtol=1e-12, atol=1e-12)
    st = np.zeros((lay.N_STATE, 3))
    st[[lay.P, lay.V, lay.A]], st[[lay.XR, lay.XV, lay.XA]], st[[lay.XSD, lay.VSD, lay.ASD]] = o[:, 7], e[:, 7], s[:, 7]
    st[lay.PM:lay.PM + 3] = st[lay.PS:lay.PS + 3] = np.nan  # no primed posterior: the estimate's
    res = np.empty((3, 3))
    _uncertainty_kernel.state_std(st, 0b101, res)
    assert np.array_equal(res, output_std(o[:, 7], e[:, 7], s[:, 7], wrap_axes=(0, 2)))
    st[lay.PM:lay.PM + 3], st[lay.PS:lay.PS + 3] = e[:, 8], s[:, 8]  # after a hand-over: about the primed one
    _uncertainty_kernel.state_std(st, 0b101, res)
    assert np.array_equal(res, output_std(o[:, 7], e[:, 7] + e[:, 8], s[:, 8], wrap_axes=(0, 2)))


def test_an_angle_axis_difference_is_taken_the_short_way():
    o = np.array([[math.pi - 0.01, 1.0], [0.0, 0.0], [0.0, 0.0]])
    e = np.array([[-math.pi + 0.01, 1.0], [0.0, 0.0], [0.0, 0.0]])
    s = np.full((3, 2), 1e-3)
    got = output_std(o, e, s, wrap_axes=(0,))
    assert got[0, 0] == pytest.approx(math.hypot(0.02, 1e-3), rel=1e-9)
    assert output_std(o, e, s)[0, 0] > 6.0  # without the wrap: almost a turn


def _case(kind: str, seed: int):
    t = DT * np.arange(600)
    if kind == "sine":  # limits three times the truth's (PyNumDiff protocol's rule): the chain lags the estimate
        truth = (2.0 * np.sin(3.0 * t), 6.0 * np.cos(3.0 * t), -18.0 * np.sin(3.0 * t))
        lim = Limits(18.0, 162.0, 486.0)
    else:  # a ramp with a slow sinusoid under a vehicle's limits (5, 3, 4)
        truth = (0.5 * np.sin(0.7 * t) + 1.5 * t, 0.35 * np.cos(0.7 * t) + 1.5, -0.245 * np.sin(0.7 * t))
        lim = Limits(5.0, 3.0, 4.0)
    y = truth[0] + 0.1 * np.random.default_rng(seed).normal(size=t.size)
    return t, y, truth, lim


@pytest.mark.parametrize("lag", [0.0, 0.05])
@pytest.mark.parametrize("kind", ["sine", "ramp"])
def test_the_output_std_is_calibrated_on_noisy_targets(kind, lag):
    cover, ms = [], []
    for seed in range(3):
        t, y, truth, lim = _case(kind, seed)
        r = track(lim, y, DT, predictor="bank", lag=lag)
        k = np.rint((r.t - t[0]) / DT).astype(int)  # with a lag, row k is the reference for t_k - lag
        ok = r.t >= 0.5
        for out, z, sd in zip((r.x, r.dx, r.ddx), truth, (r.x_std, r.dx_std, r.ddx_std)):
            err = out[ok, 0] - z[k[ok]]
            cover.append(np.mean(np.abs(err) <= 2.0 * sd[ok, 0]))
            ms.append(np.mean(err ** 2) / np.mean(sd[ok, 0] ** 2))
    cover, ms = np.array(cover).reshape(3, 3).mean(axis=0), np.array(ms).reshape(3, 3).mean(axis=0)
    # x, dx, ddx: the truth within +-2 sd 90-99.9 % of the time (the predictor's own sd beside the output: 8-83 %),
    # and the mean-square error within a factor 2 of the mean-square sd (a std twice too large gives 0.25; at 50 ms
    # the lagged mixture at the bank's hand-over, before 2026-12-24, gave ddx 0.00 on the ramp: one sample of sd ~500)
    # (ddx's coverage may reach 1 where the chain's gap |o - e| dominates the sd: the interval is centred on the output,
    # the error's mean is o - e, docs/tracker.md s.4; an over-stated ddx sd is what the mean-square bound catches)
    assert np.all(0.9 <= cover) and np.all(cover[:2] < 0.999), cover
    assert np.all((0.5 < ms) & (ms < 1.6)), ms


@pytest.mark.parametrize("lag", [0.0, 0.05])
@pytest.mark.parametrize("name", ["paper_noisy", "sine_noisy"])
def test_the_std_through_the_hand_over_is_calibrated(name, lag):
    # the comparison's scenarios whose hand-over comes late (samples 50-92): the members restart with equal
    # likelihoods, and before the primed posterior (docs/tracker.md s.4, "The uncertainty published", the hand-over)
    # the equal-weight mixture's spread and its fastest members' variances over-stated the sd there: whole-record
    # mean-square ratio of ddx 0.03-0.30 (seeds 1, 2), the predictor's own ddx 0.05-0.19; now 0.94-0.98 and 0.81-0.98
    from refshaper.compare.scenarios import build

    ms, own, cover = np.zeros((2, 3)), np.zeros((2, 3)), []
    for seed in (1, 2):
        (sc,), _ = build(name, seed=seed)
        dt = float(np.median(np.diff(sc.t)))
        r = track(sc.limits, sc.signal, dt, lag=lag)
        k = np.rint((r.t - sc.t[0]) / dt).astype(int)
        ok = sc.mask & (k >= 0)
        for i, (f, z) in enumerate(zip(("x", "dx", "ddx"), (sc.x, sc.dx, sc.ddx))):
            err, sd = getattr(r, f)[ok] - z[k[ok]], getattr(r, f + "_std")[ok]
            ee, s = r.info["predictor_estimate"][f][ok] - z[k[ok]], r.info["predictor_std"][f][ok]
            ms[:, i] += np.sum(err * err), np.sum(sd * sd)
            own[:, i] += np.sum(ee * ee), np.sum(s * s)
            cover.append(np.mean(np.abs(err) <= 2.0 * sd))
    ms, own = ms[0] / ms[1], own[0] / own[1]
    assert np.all((0.6 < ms) & (ms < 1.6)), ms  # the published sd (the output's), x, dx, ddx
    assert np.all(np.array(cover) >= 0.9), cover
    if lag == 0.0:  # the predictor's own posterior (info["predictor_std"]) through the hand-over
        assert 0.6 < own[2] < 1.6, own


def test_the_lagged_std_at_the_hand_over_is_the_start_up_filters():
    # at the sample where the bank takes over it has corrected nothing: the lagged estimate and its std are the
    # start-up filter's predicted back (as the sample before), not a mixture of 21 uncorrected members (the noise
    # member at its dead-beat variance 6 R / dt^4 among them: an sd of ~500 m/s^2 there before 2026-12-24)
    t, y, truth, lim = _case("ramp", 0)
    r = track(lim, y, DT, predictor="bank", lag=0.05)
    h = int(np.argmax(r.info["predictor_bandwidth"][:, 0] > 0.0))  # the hand-over (the bank's bandwidth is 0 before)
    assert h > 0
    ps = r.info["predictor_std"]["ddx"][:, 0]
    assert ps[h] <= 1.5 * ps[h - 1], ps[h - 1:h + 2]


def _finite_positive(a, shape):
    assert a is not None and a.shape == shape
    assert np.all(np.isfinite(a)) and np.all(a > 0.0)


@pytest.mark.parametrize("lag", [0.0, 0.05])
def test_the_std_on_every_face_is_finite_positive_and_shaped_like_the_output(lag):
    t = np.arange(0.0, 3.0, DT)
    rng = np.random.default_rng(4)
    x = np.c_[np.sin(t), 0.3 * t * t, 2.0 * np.cos(0.5 * t)] + 0.02 * rng.normal(size=(t.size, 3))
    x[150] += 2.0  # an outlier: the gate's path
    lim = Limits(5.0, 3.0, 4.0)
    r = track(lim, x, DT, predictor="bank", lag=lag)
    for sd in (r.x_std, r.dx_std, r.ddx_std):
        _finite_positive(sd, x.shape)
    own = r.info["predictor_std"]
    assert np.all(r.dx_std >= own["dx"]) and np.all(r.x_std >= own["x"])
    s = Tracker(lim, dt=DT, predictor="bank", lag=lag)
    assert s.std is None  # before the first sample
    for k, row in enumerate(x):
        s.update(row)
        _finite_positive(s.std, (3, 3))
        assert np.array_equal(s.std, np.stack([r.x_std[k], r.dx_std[k], r.ddx_std[k]]))
        assert np.array_equal(s.predictor_std[1], own["dx"][k])
    if lag == 0.0:
        sched = track(lim, x, DT, predictor="bank", limits_schedule=[(1.5, Limits(4.0, 2.0, 3.0))])
        _finite_positive(sched.dx_std, x.shape)
        assert np.array_equal(sched.dx_std[:100], r.dx_std[:100])  # the same run up to the change


def test_the_timed_and_angle_faces_and_where_there_is_no_posterior():
    lim = Limits(5.0, 3.0, 4.0, wrap_axes=(0,))
    t = np.arange(0.0, 2.0, DT)
    x = np.c_[np.angle(np.exp(1j * (3.0 + 0.8 * t))), t]  # crosses pi
    r = track(lim, x, DT, predictor="bank")
    _finite_positive(r.x_std, x.shape)
    assert r.x_std[50:, 0].max() < 1.0  # the wrap at pi is not an error of a turn
    s = Tracker(lim, predictor="bank")
    for k in range(t.size):  # timed: measured 20 ms before it is used
        s.update(x[k], t=float(t[k]) + 0.02, measured_at=float(t[k]))
        _finite_positive(s.std, (3, 2))
    assert track(lim, x, DT, predictor="fading").dx_std is None
    assert Tracker(lim, predictor="fading").std is None
    g = Tracker(lim, predictor="bank", feedforward="given")
    g.update(x[0], velocity=[0.0, 0.0])
    assert g.std is None and g.predictor_std is None


@pytest.mark.parametrize("lag", [0.0, 0.05])
@pytest.mark.parametrize("name", ["paper_noisy", "sine_noisy"])
def test_the_std_is_calibrated_once_the_bank_has_forgotten_its_equal_start(name, lag):
    # the comparison's fast-limit noisy scenarios: from FORGET_TIME after the bank's hand-over on (before it, the
    # members' equal likelihoods put ~1/20 of the weight on members whose acceleration sd is ~4000 m/s^2, measured in
    # docs/tracker.md s.4), x, dx, ddx within +-2 sd at least 90 % and the mean-square error within a factor 2 of the
    # mean-square sd (publishing the predictor's own sd instead: ddx coverage 0.3-0.4; twice the sd: 0.25)
    from refshaper.compare.scenarios import build
    from refshaper.methods.tracker.bank import FORGET_TIME

    cover, sums = [], np.zeros((2, 3))
    for seed in (1, 2):
        (sc,), _ = build(name, seed=seed)
        r = track(sc.limits, sc.signal, DT, predictor="bank", lag=lag)
        k = np.rint((r.t - sc.t[0]) / DT).astype(int)
        ok = k >= 0
        start = r.t[np.argmax(r.info["predictor_bandwidth"] > 0.0, axis=0)]  # per axis: 0 before the hand-over
        settled = (r.t[:, None] >= start[None, :] + FORGET_TIME)[ok]
        for i, (f, z) in enumerate(zip(("x", "dx", "ddx"), (sc.x, sc.dx, sc.ddx))):
            err, sd = (getattr(r, f)[ok] - z[k[ok]])[settled], getattr(r, f + "_std")[ok][settled]
            cover.append(np.mean(np.abs(err) <= 2.0 * sd))
            sums[:, i] += [np.sum(err ** 2), np.sum(sd ** 2)]
    ms = sums[0] / sums[1]
    assert min(cover) >= 0.9, cover
    assert np.all((0.5 < ms) & (ms < 1.6)), ms


@pytest.mark.parametrize("lag", [0.0, 0.05])
def test_the_std_at_the_banks_edge_includes_the_fastest_members_lag(lag):
    # Mojallizadeh's sin(t) at 20 Hz under (1.5, 1.5, 1.5): the weight sits on the fastest member (4 J / A = 4 rad/s),
    # whose acceleration lags the target's jerk by about 2 j / omega, beyond its own model's variance; the edge's lag
    # term (docs/tracker.md s.4, "The uncertainty published") counts it. Without it (seeds 1, 2) ddx is within +-2 sd
    # 0.80 and 0.85 of the time causally (mean-square ratio 1.6-1.9 over seeds 1..5); with it 0.93-0.97, the
    # mean-square ratios x, dx, ddx 0.99-1.27.
    from refshaper.compare.scenarios import build

    cover, sums = [], np.zeros((2, 3))
    for seed in (1, 2):
        (sc,), _ = build("mojallizadeh_sin", seed=seed)
        r = track(sc.limits, sc.signal, 0.05, predictor="bank", lag=lag)
        k = np.rint((r.t - sc.t[0]) / 0.05).astype(int)
        ok = (k >= 0) & sc.mask
        for i, (f, z) in enumerate(zip(("x", "dx", "ddx"), (sc.x, sc.dx, sc.ddx))):
            err, sd = getattr(r, f)[ok] - z[k[ok]], getattr(r, f + "_std")[ok]
            cover.append(np.mean(np.abs(err) <= 2.0 * sd))
            sums[:, i] += [np.sum(err ** 2), np.sum(sd ** 2)]
    ms = sums[0] / sums[1]
    assert min(cover) >= 0.92, cover
    assert np.all((0.6 < ms) & (ms < 1.4)), ms
