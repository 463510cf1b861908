"""The declared lag (issue 19 item 3, docs/tracker.md section 4): the bank's fixed-lag smoother is the
Rauch-Tung-Striebel smoother of each member (closed form), the output is the reference for t_k - lag and keeps the
limits, batch and stream agree, the lagged estimate is better than the causal one and its uncertainty calibrated, and
bad lags are one-line errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from refshaper import Limits, Tracker, TrackingGenerator, track
from refshaper.errors import InputError
from refshaper.methods.tracker import _lag_kernel, bank, lag as lagmod
from refshaper.methods.tracker import _tracker_layout as lay

DT = 0.01
SMALL = Limits(5.0, 3.0, 4.0)


def _f(tau):
    return np.array([[1.0, tau, 0.5 * tau * tau], [0.0, 1.0, tau], [0.0, 0.0, 1.0]])


@pytest.mark.parametrize("member,n_lag,frac", [(3, 5, 0.0), (9, 12, 0.3), (15, 1, 0.0)])
def test_the_lagged_estimate_of_a_member_is_its_rts_fixed_lag_smoother(member, n_lag, frac):
    # one member with all the weight, its own innovations in the ring: the kernel's x(t_k - lag) and its variance
    # are the RTS smoother's x_{k-L|k} (steady gains C = Pf F^T Pp^-1) carried forward by F(frac dt)
    lag = (n_lag - frac) * DT
    est = TrackingGenerator(Limits(1e3, 1e4, 1e6), dt=DT, predictor="bank", lag=lag)
    p = est.params()
    assert p[lay.PARAMS.offset("LAGN")] == n_lag and abs(p[lay.PARAMS.offset("LAGF")] - frac) < 1e-9
    w_max = est.design._w_max()
    wdt = w_max * DT / bank.BANK_RATIO ** member
    g0, g1, g2, s, *_ = bank.member(wdt)
    pm = np.array(bank._riccati(wdt ** 6))
    R = 0.04
    D = np.diag([1.0, 1.0 / DT, 1.0 / DT ** 2])
    F = _f(DT)
    K = D @ np.array([g0, g1, g2])
    Pp = R * D @ pm @ D                       # the steady predicted covariance in physical units
    Pf = Pp - np.outer(K, K) * (Pp[0, 0] + R)
    rng = np.random.default_rng(member)
    n = 60
    y = np.cumsum(np.cumsum(rng.normal(size=n))) * 1e-3 + 0.2 * rng.normal(size=n)
    xf, xp, nus = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(n)
    x = np.array([y[0], 0.0, 0.0])
    for k in range(n):
        xp[k] = F @ x
        nus[k] = y[k] - xp[k][0]
        x = xp[k] + K * nus[k]
        xf[k] = x
    C = Pf @ F.T @ np.linalg.inv(Pp)
    xs, Ps = xf[-1].copy(), Pf.copy()
    for i in range(n - 2, n - 2 - n_lag, -1):
        xs = xf[i] + C @ (xs - xp[i + 1])
        Ps = Pf + C @ (Ps - Pp) @ C.T
    want, want_p = _f(frac * DT) @ xs, _f(frac * DT) @ Ps @ _f(frac * DT).T
    st = np.zeros((lay.N_STATE, 1))
    st[lay.BL:lay.BL + lay.NB, 0] = -1e3
    st[lay.BL + member, 0] = 0.0
    st[lay.FMR, 0] = np.nan  # the bank's noise member dormant
    b = lay.BX + 3 * member
    st[b:b + 3, 0] = xf[-1]
    st[lay.FADE, 0] = st[lay.LFADE, 0] = st[lay.GO, 0] = 1.0
    st[lay.RNOISE, 0] = R
    st[lay.HELD, 0], st[lay.LPRED, 0] = y[-1], xp[-1][0]
    ptr = 17
    for a in range(1, n_lag):  # the older innovations, newest first, behind the slot of this sample's
        st[lay.LNU + (ptr - a) % lay.NLAG, 0] = nus[n - 1 - a]
    st[lay.LPTR, 0], st[lay.LCNT, 0] = ptr, lay.NLAG
    _lag_kernel.lag_estimate(st, 0, p)
    got = st[[lay.XR, lay.XV, lay.XA], 0]
    assert np.allclose(got, want, rtol=1e-9, atol=1e-9 * np.abs(want).max()), (got, want)
    sd = st[[lay.XSD, lay.VSD, lay.ASD], 0]
    assert np.allclose(sd ** 2, np.diag(want_p), rtol=1e-7), (sd ** 2, np.diag(want_p))
    assert np.array_equal(st[[lay.CXR, lay.CXV, lay.CXA], 0], [0.0, 0.0, 0.0])  # the causal one saved: the mixture's


def _white_jerk(q, n, seed):
    rng = np.random.default_rng(seed)
    F = _f(DT)
    Q = q * np.array([[DT ** 5 / 20, DT ** 4 / 8, DT ** 3 / 6], [DT ** 4 / 8, DT ** 3 / 3, DT ** 2 / 2],
                      [DT ** 3 / 6, DT ** 2 / 2, DT]])
    L = np.linalg.cholesky(Q)
    s, out = np.zeros(3), np.empty((n, 3))
    for k in range(n):
        s = F @ s + L @ rng.normal(size=3)
        out[k] = s
    return out


def test_the_lagged_estimate_is_better_and_its_uncertainty_calibrated():
    lim = Limits(1e3, 1e4, 1e6)
    t = DT * np.arange(2000)
    rms = {0.0: [], 0.05: []}
    cover = []
    for seed in range(3):
        truth = _white_jerk(1.0, t.size, seed)
        y = truth[:, 0] + 0.01 * np.random.default_rng(seed + 10).normal(size=t.size)
        for lag in rms:
            res = track(lim, y, DT, predictor="bank", lag=lag)
            k0 = int(round(lag / DT))
            assert np.allclose(res.t, t - lag)
            v = truth[np.arange(t.size) - k0, 1]
            ok = slice(300, None)
            e = res.info["predictor_estimate"]["dx"][ok, 0] - v[ok]
            rms[lag].append(float(np.sqrt(np.mean(e * e))))
            if lag:
                cover.append(float(np.mean(np.abs(e) <= 2.0 * res.info["predictor_std"]["dx"][ok, 0])))
    assert np.mean(rms[0.05]) < 0.8 * np.mean(rms[0.0]), rms
    assert 0.9 < float(np.mean(cover)) < 0.99, cover


@pytest.mark.parametrize("seed", range(4))
def test_the_lagged_output_keeps_the_limits_on_hostile_input(seed):
    rng = np.random.default_rng(seed)
    n = 1500
    t = DT * np.arange(n)
    x = np.c_[4.0 * np.sin(rng.uniform(0.3, 3.0) * t) + 3.0 * (t > rng.uniform(2, 10)),
              np.cumsum(rng.normal(size=n)) * 0.05] + rng.uniform(0.0, 0.3) * rng.normal(size=(n, 2))
    x[rng.integers(0, n, 10)] += rng.normal(size=(10, 2)) * 20.0
    lim = Limits(rng.uniform(0.5, 5), rng.uniform(0.5, 5), rng.uniform(0.5, 20))
    res = track(lim, x, DT, lag=float(rng.uniform(0.005, 0.6)))
    assert np.abs(res.dx).max() <= lim.v_max * (1 + 1e-9)
    assert np.abs(res.ddx).max() <= lim.accel_max * (1 + 1e-9)
    assert np.abs(res.dddx).max() <= lim.jerk_max * (1 + 1e-9)


def test_batch_and_stream_agree_with_a_lag_and_zero_lag_is_the_causal_tracker():
    t = np.arange(0.0, 5.0, DT)
    rng = np.random.default_rng(5)
    x = np.c_[np.sin(t), 0.3 * t * t] + 0.02 * rng.normal(size=(t.size, 2))
    x[200] += 3.0
    res = track(SMALL, x, DT, lag=0.07)
    assert res.info["predictor"] == "bank" and res.info["lag"] == 0.07
    s = Tracker(SMALL, dt=DT, lag=0.07)
    for k, row in enumerate(x):
        got = s.update(row)
        assert np.array_equal(got.dx, res.dx[k]) and np.array_equal(s.std[1], res.dx_std[k])
    a, b = track(SMALL, x, DT, predictor="bank"), track(SMALL, x, DT, predictor="bank", lag=0.0)
    assert np.array_equal(a.dx, b.dx) and np.array_equal(a.t, b.t) and np.array_equal(a.dx_std, b.dx_std)
    assert np.array_equal(TrackingGenerator(SMALL, predictor="bank").params(),
                          TrackingGenerator(SMALL, predictor="bank", lag=0.0).params())


@pytest.mark.parametrize("lag,match", [(-0.01, ">= 0"), (math.nan, "finite"), (math.inf, "finite"), ("1", "number"),
                                       (True, "number"), (0.65, "at most 64")])
def test_a_bad_lag_is_a_one_line_error(lag, match):
    for face in (lambda: track(SMALL, np.zeros(10), DT, lag=lag), lambda: Tracker(SMALL, dt=DT, lag=lag),
                 lambda: TrackingGenerator(SMALL, dt=DT, lag=lag)):
        with pytest.raises(InputError, match=match) as e:
            face()
        assert "\n" not in str(e.value)
    assert lagmod.check_lag(0.64, DT) == 0.64


def test_a_lag_needs_the_bank_and_the_estimated_feedforward():
    with pytest.raises(InputError, match="needs predictor='bank'"):
        track(SMALL, np.zeros(10), DT, lag=0.05, predictor="fading")
    with pytest.raises(InputError, match="needs predictor='bank'"):
        track(SMALL, np.zeros(10), DT, lag=0.05, order=4)
    with pytest.raises(InputError, match="feedforward"):
        Tracker(SMALL, dt=DT, lag=0.05, feedforward="given")
    with pytest.raises(InputError, match="velocity"):
        track(SMALL, np.zeros(10), DT, lag=0.05, velocity=np.zeros(10))
