"""The tracker's default predictor, the bank of Kalman filters (issue 19, docs/tracker.md section 4): each member is
the steady Kalman filter of its model, the bank learns the target's agility, its uncertainty is calibrated, the
faces agree on it, and the kernel matches the naive twin."""

from __future__ import annotations


import numpy as np
import pytest

import naive_tracker as naive
from refshaper import Limits, Tracker, TrackingGenerator, track
from refshaper.methods.tracker import bank

DT = 0.01
SMALL = Limits(5.0, 3.0, 4.0)


def _ca_target(q: float, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A white-jerk random target of intensity q (exact discretisation): position and velocity."""
    rng = np.random.default_rng(seed)
    F = np.array([[1.0, DT, DT * DT / 2], [0.0, 1.0, DT], [0.0, 0.0, 1.0]])
    Q = q * np.array([[DT ** 5 / 20, DT ** 4 / 8, DT ** 3 / 6], [DT ** 4 / 8, DT ** 3 / 3, DT ** 2 / 2],
                      [DT ** 3 / 6, DT ** 2 / 2, DT]])
    L = np.linalg.cholesky(Q)
    s = np.zeros(3)
    out = np.empty((n, 3))
    for k in range(n):
        s = F @ s + L @ rng.normal(size=3)
        out[k] = s
    return out[:, 0], out[:, 1]


@pytest.mark.parametrize("omega_dt", [0.5, 0.05, 0.002])
def test_a_member_is_the_steady_kalman_filter_of_its_model(omega_dt):
    # P- solves the filter Riccati equation P = F (P - P H^T H P / S) F^T + Q, and the gain is P- H^T / S
    g0, g1, g2, S, px, pv, pa = bank.member(omega_dt)
    F = np.array([[1.0, 1.0, 0.5], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]])
    Q = omega_dt ** 6 * np.array([[1 / 20, 1 / 8, 1 / 6], [1 / 8, 1 / 3, 1 / 2], [1 / 6, 1 / 2, 1.0]])
    L = np.array([g0, g1, g2])
    P = np.diag([px, pv, pa])  # only the diagonal is reported; rebuild P- by iterating from it to the fixed point
    Pm = np.eye(3)
    for _ in range(200000):
        Sm = Pm[0, 0] + 1.0
        Pn = F @ (Pm - np.outer(Pm[:, 0], Pm[:, 0]) / Sm) @ F.T + Q
        if np.abs(Pn - Pm).max() <= 1e-13 * np.abs(Pn).max():
            Pm = Pn
            break
        Pm = Pn
    assert np.allclose(Pm[0, 0] + 1.0, S, rtol=1e-7)
    assert np.allclose(Pm[:, 0] / (Pm[0, 0] + 1.0), L, rtol=1e-6)
    Pf = Pm - np.outer(Pm[:, 0], Pm[:, 0]) / (Pm[0, 0] + 1.0)
    assert np.allclose(np.diag(Pf), np.diag(P), rtol=1e-6)
    # the closed loop of each member is stable
    assert np.abs(np.linalg.eigvals((np.eye(3) - np.outer(L, [1.0, 0.0, 0.0])) @ F)).max() < 1.0


def test_the_bank_learns_the_targets_agility():
    # random targets whose white-jerk intensities differ by 10^5: the bank's bandwidth follows each, within a factor
    # 1.6 of the steady Kalman bandwidth (q / (R dt))^(1/6) of the truth, with the noise estimated online
    lim = Limits(1e3, 1e4, 1e6)  # loose: the limits only bound the adaptation (the fastest member: 100 rad/s)
    for q in (1e-2, 1e3):
        x, _ = _ca_target(q, 3000, 1)
        y = x + 0.01 * np.random.default_rng(2).normal(size=x.size)
        res = track(lim, y, DT, predictor="bank")
        truth = (q / (1e-4 * DT)) ** (1.0 / 6.0)
        got = float(np.median(res.info["predictor_bandwidth"][1000:, 0]))
        assert truth / 1.6 < got < truth * 1.6, (q, truth, got)


def test_the_uncertainty_is_calibrated_on_a_target_of_the_model():
    # the truth inside +-2 sd of the predictor's velocity estimate: about 95 % on random white-jerk targets
    lim = Limits(1e3, 1e4, 1e6)
    cover = []
    for seed in range(3):
        x, v = _ca_target(1.0, 2000, seed)
        y = x + 0.01 * np.random.default_rng(seed + 10).normal(size=x.size)
        res = track(lim, y, DT, predictor="bank")
        k = slice(300, None)
        est, sd = res.info["predictor_estimate"]["dx"], res.info["predictor_std"]
        cover.append(np.mean(np.abs(est[k, 0] - v[k]) <= 2.0 * sd["dx"][k, 0]))
        assert np.all(sd["x"][k] > 0) and np.all(sd["ddx"][k] > 0)
    assert 0.9 < float(np.mean(cover)) < 0.99, cover


def test_batch_and_stream_agree_on_the_estimate_and_its_uncertainty():
    t = np.arange(0.0, 6.0, DT)
    rng = np.random.default_rng(3)
    x = np.c_[np.sin(t), 0.3 * t * t] + 0.02 * rng.normal(size=(t.size, 2))
    res = track(SMALL, x, DT, predictor="bank")
    s = Tracker(SMALL, dt=DT, predictor="bank")
    for k, row in enumerate(x):
        s.update(row)
        sd, own = s.std, s.predictor_std
        assert np.array_equal(sd[1], res.dx_std[k]) and np.array_equal(sd[0], res.x_std[k])
        assert np.array_equal(sd[2], res.ddx_std[k]) and np.array_equal(own[1], res.info["predictor_std"]["dx"][k])


@pytest.mark.parametrize("kind, lim", [("clean", SMALL), ("noise", SMALL), ("outliers", SMALL), ("irregular", SMALL),
                                       ("noise", Limits(50.0, 30.0, 400.0))])
def test_bank_kernel_matches_the_naive_twin(kind, lim):
    # the last case: limits loose enough that the band rule sets the law's bandwidth (kappa3 h = 1, section 3)
    t, x = naive.twin_input(kind, 21, DT)
    est = TrackingGenerator(lim, dt=DT, predictor="bank")
    res = est.run(t, x)
    d = est.design
    tab = d.bank_table()
    opts = dict(gate=5.0, k_accept=1, c_clip=3.0, t_ewma=1.5, n_warm=20, beta=est.params()[_beta_slot()],
                floor=1e-12, c_omega=4.0, hk=1.0, b1=0.5, b2=0.7, order=3, t_forget=bank.FORGET_TIME,
                bank=[list(r) for r in tab], band=True, w_max=d.bank_omega_max, dt=DT)
    ax = naive.Axis(x[0], x[0], 0.0, 0.0, (-lim.v_max, lim.v_max, lim.accel_max, lim.jerk_max),
                    (d.step, d.snap_intensity, -1.0), opts)
    rows, sds, osd, primed = [(x[0], 0.0, 0.0, 0.0)], [ax.std], [ax.output_std()], 0
    for k in range(1, len(x)):
        rows.append(ax.update(x[k], t[k] - t[k - 1]))
        sds.append(ax.std)
        osd.append(ax.output_std())
        primed += ax.primed is not None
    rows, sds, osd = np.array(rows), np.array(sds), np.array(osd)
    assert np.allclose(rows[:, 0], res.x[:, 0], rtol=0, atol=1e-8)
    assert np.allclose(rows[:, 1], res.dx[:, 0], rtol=0, atol=1e-8)
    assert np.allclose(rows[:, 2], res.ddx[:, 0], rtol=0, atol=1e-7)
    assert np.allclose(sds[:, 1], res.info["predictor_std"]["dx"][:, 0], rtol=1e-7, atol=1e-9)
    # the output's sd, about the primed posterior after the hand-over (docs/tracker.md s.4, the hand-over)
    # the primed posterior runs after the hand-over (irregular times: no third differences, no hand-over, none)
    assert (primed > 100) == bool(np.any(res.info["predictor_bandwidth"][:, 0] > 0.0)) == (kind != "irregular")
    for k, field in enumerate(("x_std", "dx_std", "ddx_std")):
        assert np.allclose(osd[:, k], getattr(res, field)[:, 0], rtol=1e-7, atol=1e-9), field


def _beta_slot() -> int:
    from refshaper.methods.tracker import _tracker_layout as lay
    return lay.PARAMS.offset("BETA")


@pytest.mark.parametrize("omega_dt", [1.0, 0.2, 0.01])
def test_the_edge_variance_solves_its_lyapunov_equation(omega_dt):
    # bank.edge's doubling iteration against scipy's solver of the same equation (the twin's edge_variance)
    e = bank.edge(omega_dt / 0.05, 0.05)
    g0, g1 = bank.member(omega_dt)[:3], bank.member(omega_dt / bank.BANK_RATIO)[:3]
    assert np.allclose(e[:3], naive.edge_variance(omega_dt, g0, g1, 0.05), rtol=1e-9, atol=0)
    assert np.allclose(e[3:], [1 / (bank.BANK_RATIO ** (3 - k) - 1) ** 2 for k in range(3)], rtol=1e-15)


def test_the_bank_edge_matches_the_naive_twin():
    # sin(t) at 20 Hz under (1.5, 1.5, 1.5) (Mojallizadeh's scenario): the fastest member carries the weight and its
    # lag enters the variance (docs/tracker.md s.4, "The uncertainty published")
    dt, lim = 0.05, Limits(1.5, 1.5, 1.5)
    t = dt * np.arange(160)
    x = (np.sin(t) + 0.0224 * np.random.default_rng(7).normal(size=t.size))[:, None]
    est = TrackingGenerator(lim, dt=dt, predictor="bank")
    res = est.run(t, x)
    d = est.design
    opts = dict(gate=5.0, k_accept=1, c_clip=3.0, t_ewma=1.5, n_warm=20, beta=est.params()[_beta_slot()],
                floor=1e-12, c_omega=4.0, hk=1.0, b1=0.5, b2=0.7, order=3, t_forget=bank.FORGET_TIME,
                bank=[list(r) for r in d.bank_table()], band=True, w_max=d.bank_omega_max, dt=dt)
    ax = naive.Axis(x[0, 0], x[0, 0], 0.0, 0.0, (-1.5, 1.5, 1.5, 1.5), (d.step, d.snap_intensity, -1.0), opts)
    sds = [ax.std] + [(ax.update(x[k, 0], dt), ax.std)[1] for k in range(1, len(x))]
    assert max(ax.ed2) > 0.0  # the edge's mean square runs (the twin without the edge's term fails below)
    assert np.allclose(np.array(sds)[:, 2], res.info["predictor_std"]["ddx"][:, 0], rtol=1e-7, atol=1e-9)


def test_the_6x6_product_is_the_matrix_product_in_the_c_cores_order():
    # bank._mm6, the products of the edge's doubling iteration (bank._edge_variance): a b and a b^T against numpy,
    # and exactly (bit for bit) the sum over k in order from 0.0, the C core's loop (c/tracker_bank_design.c); the
    # edge's slots themselves are compared with the C core's bit for bit in tests/test_c_core.py
    rng = np.random.default_rng(5)
    a, b = rng.normal(size=(6, 6)), rng.normal(size=(6, 6))
    la, lb = a.tolist(), b.tolist()
    assert np.allclose(bank._mm6(la, lb), a @ b, rtol=1e-13, atol=1e-13)
    assert np.allclose(bank._mm6(la, lb, transpose=True), a @ b.T, rtol=1e-13, atol=1e-13)
    for r, c in ((0, 0), (2, 5), (5, 3)):
        acc = 0.0
        for k in range(6):
            acc += la[r][k] * lb[k][c]
        assert bank._mm6(la, lb)[r][c] == acc
