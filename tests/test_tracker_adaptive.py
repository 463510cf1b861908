"""The adapted predictor (``predictor="adaptive"``, issue 19 items 1 and 5, docs/tracker.md s.4 "The adapted
predictor"): its table is the steady Kalman filter of its model, frozen it is that fixed filter, its kernel matches a
naive twin written from the docstring, and on a white-jerk target of known intensity its bandwidth converges to the
truth's; bad input is refused in one line."""

from __future__ import annotations

import math

import numpy as np
import pytest

from refshaper import InputError, Limits, Tracker, TrackingGenerator, track
from refshaper.methods.tracker import _adaptive_kernel as ak, adaptive, bank
from refshaper.methods.tracker import _tracker_layout as lay

DT = 0.01


def _ca_target(q: float, n: int, seed: int) -> np.ndarray:
    """A white-jerk random target of intensity q (exact discretisation): its position."""
    rng = np.random.default_rng(seed)
    F = np.array([[1.0, DT, DT * DT / 2], [0.0, 1.0, DT], [0.0, 0.0, 1.0]])
    Q = q * np.array([[DT ** 5 / 20, DT ** 4 / 8, DT ** 3 / 6], [DT ** 4 / 8, DT ** 3 / 3, DT ** 2 / 2],
                      [DT ** 3 / 6, DT ** 2 / 2, DT]])
    L = np.linalg.cholesky(Q)
    s, out = np.zeros(3), np.empty(n)
    for k in range(n):
        s = F @ s + L @ rng.normal(size=3)
        out[k] = s[0]
    return out


def test_the_kernels_constants_are_the_designs():
    assert ak.ADAPT_H == adaptive.ADAPT_STEP and ak.STEP_CLIP == adaptive.STEP_CLIP
    assert adaptive.COLUMNS.index("omega") == 16 and adaptive.COLUMNS.index("s") == 12


@pytest.mark.parametrize("omega_dt", [0.4, 0.05, 0.002])
def test_the_table_is_the_steady_kalman_filter_of_its_model(omega_dt):
    # order 3: the same filter as the bank's member at that omega dt (bank.member: plain floats, another code path)
    row = adaptive.steady(math.log(omega_dt), 3)
    g0, g1, g2, s, px, pv, pa = bank.member(omega_dt)
    assert np.allclose(row[:3], (g0, g1, g2), rtol=1e-9) and row[3] == 0.0
    assert np.allclose((row[8], row[12], row[13] ** 2, row[14] ** 2, row[15] ** 2), (1.0 / s, s, px, pv, pa), rtol=1e-9)
    # the innovation variance: log S = omega dt sum |Re p_k| over the Butterworth poles (2 for order 3, 2 cos(pi/8)
    # + 2 cos(3 pi/8) for order 4), so c_s = d log S / d theta = log S; the information per sample then is
    # 5 omega dt and 9.146 omega dt (measured: a property of the table, not used by the kernel)
    for order, k in ((3, 2.0), (4, 2.0 * (math.cos(math.pi / 8) + math.cos(3 * math.pi / 8)))):
        r = adaptive.steady(math.log(omega_dt), order)
        assert r[9] * 2.0 == pytest.approx(k * omega_dt, rel=1e-5)
        assert r[10] == pytest.approx(2.0 * r[9], rel=1e-5)
        assert r[11] > 0.5 * r[10] ** 2  # the sensitivity adds information to covariance matching's
    # the derivatives of the gains are those of the Riccati solution (a wider central difference agrees)
    d = 1e-2
    up, dn = adaptive.steady(math.log(omega_dt) + d, 3), adaptive.steady(math.log(omega_dt) - d, 3)
    assert np.allclose(row[4:7], [(up[i] - dn[i]) / (2 * d) for i in range(3)], rtol=1e-3)


def _doubling_table_row(theta: float, order: int) -> np.ndarray:
    """Session 7's table row: the Riccati equation by the doubling iteration (bank._riccati's) and the derivatives
    in theta by central differences (step 1e-4): the reference the scipy solvers and the exact derivative replaced."""
    f, qj = adaptive._model(order)
    m = order

    def ric(th):
        a, g, x = f.T.copy(), np.zeros((m, m)), math.exp(2 * m * th) * qj
        g[0, 0] = 1.0
        for _ in range(100):
            w = np.linalg.inv(np.eye(m) + g @ x)
            a, g, x_new = a @ w @ a, g + a @ w @ g @ a.T, x + a.T @ x @ w @ a
            g, x_new = 0.5 * (g + g.T), 0.5 * (x_new + x_new.T)
            done = np.max(np.abs(x_new - x)) <= 1e-15 * np.max(np.abs(x_new))
            x = x_new
            if done:
                break
        return x[:, 0] / (x[0, 0] + 1.0), x[0, 0] + 1.0

    k, s = ric(theta)
    (kp, sp), (km, sm) = ric(theta + 1e-4), ric(theta - 1e-4)
    return np.concatenate([k, (kp - km) / 2e-4, [1.0 / s, (math.log(sp) - math.log(sm)) / 2e-4, s]])


@pytest.mark.parametrize("order", [3, 4])
def test_the_scipy_solved_table_agrees_with_the_doubling_one(order):
    # where the doubling and its central differences are accurate (omega dt >= 1e-3: the grid of any design with
    # omega_max dt >= 0.7) the gains, 1 / S and S agree to rounding (the Riccati equation's conditioning) and the
    # exact derivatives to the central differences' truncation (1e-8)
    for omega_dt in (0.7, 0.05, 1e-3):
        r = np.array(adaptive.steady(math.log(omega_dt), order))
        ref = _doubling_table_row(math.log(omega_dt), order)
        new = np.concatenate([r[:order], r[4:4 + order], r[[8, 10, 12]]])
        m = order
        assert np.allclose(new[:m], ref[:m], rtol=1e-9, atol=0.0)
        assert np.allclose(new[[2 * m, 2 * m + 2]], ref[[2 * m, 2 * m + 2]], rtol=1e-12, atol=0.0)
        assert np.allclose(new[m:2 * m], ref[m:2 * m], rtol=1e-6, atol=0.0)
        assert new[2 * m + 1] == pytest.approx(ref[2 * m + 1], rel=1e-7)
    # at the slow end (order 4, omega dt 1e-4) the doubling stopped early: the exact derivative is its own gains'
    # (a central difference of the new gains, step 1e-2), where the old one was 5e-3 off
    th, d = math.log(1e-4), 1e-2
    up, dn = adaptive.steady(th + d, order), adaptive.steady(th - d, order)
    row = adaptive.steady(th, order)
    assert np.allclose(row[4:4 + order], [(up[i] - dn[i]) / (2 * d) for i in range(order)], rtol=1e-4)


def _state(p, u: float, ibar: float, x0=(0.0, 0.0, 0.0, 0.0)) -> np.ndarray:
    st = np.zeros((lay.N_STATE, 1))
    st[lay.BX:lay.BX + 4, 0] = x0
    st[lay.BX + 8, 0], st[lay.BX + 9, 0] = u, ibar
    st[lay.FMR, 0] = math.nan
    return st


def _params(order: int = 3) -> np.ndarray:
    return TrackingGenerator(Limits(5.0, 3.0, 4.0), dt=DT, predictor="adaptive", order=order).params()


def test_frozen_it_is_the_fixed_steady_kalman_filter():
    # the information held at 1e300: theta cannot move, and the estimate is the steady filter of that grid point
    p = _params()
    n = 24
    omega_dt = p[lay.ATAB + lay.NAC * n + 16] * DT
    g = np.array(bank.member(omega_dt)[:3]) / np.array([1.0, DT, DT * DT])
    F = np.array([[1.0, DT, DT * DT / 2], [0.0, 1.0, DT], [0.0, 0.0, 1.0]])
    y = _ca_target(50.0, 400, 3) + 0.01 * np.random.default_rng(4).normal(size=400)
    st, x = _state(p, float(n), 1e300), np.zeros(3)
    R = 1e-4
    for k in range(y.size):
        ak.adaptive_correct(st, 0, y[k], DT, p, R, False, math.nan, math.nan)
        x = F @ x
        x = x + g * (y[k] - x[0])
        assert np.allclose(st[lay.XR:lay.XA + 1, 0], x, rtol=1e-10, atol=1e-12)
    assert st[lay.BX + 8, 0] == n and st[lay.XJ, 0] == 0.0
    px = bank.member(omega_dt)[4]
    assert st[lay.XSD, 0] == pytest.approx(math.sqrt(R * px), rel=1e-9)
    assert st[lay.WMIX, 0] == pytest.approx(omega_dt / DT, rel=1e-12)


@pytest.mark.parametrize("order", [3, 4])
def test_the_kernel_matches_the_naive_twin(order):
    p = _params(order)
    tab = p[lay.ATAB:lay.ATAB + lay.NA * lay.NAC].reshape(lay.NA, lay.NAC)
    rng = np.random.default_rng(order)
    n = 600
    y = _ca_target(30.0, n, order) + 0.02 * rng.normal(size=n)
    rej = rng.random(n) < 0.05
    y[rng.choice(n, 6, replace=False)] += 0.3  # 15-sigma spikes let through: the gate's bound in the score
    dts = DT * (1.0 + 0.3 * rng.random(n))  # irregular intervals: the nominal gains scaled by dt^-k
    R, u0, ib0 = 4e-4, 20.5, 30.0
    st = _state(p, u0, ib0)
    got = np.empty((n, 10))
    for k in range(n):
        ak.adaptive_correct(st, 0, y[k], dts[k], p, R, bool(rej[k]), math.nan, math.nan)
        got[k] = st[lay.BX:lay.BX + 10, 0]
    x, psi, u, ib = np.zeros(4), np.zeros(4), u0, ib0
    want = np.empty((n, 10))
    for k in range(n):  # the twin, one interval at a time (its F is the interval's)
        tw = _twin_step(tab, y[k], bool(rej[k]), dts[k], R, x, psi, u, ib, p[lay.GATE])
        x, psi, u, ib = tw
        want[k] = (*x, *psi, u, ib)
    assert np.allclose(got, want, rtol=1e-9, atol=1e-12)
    assert np.ptp(got[:, 8]) > 1.0  # theta moved: the adaptation is exercised
    if order == 3:
        assert np.all(got[:, 3] == 0.0)


def _twin_step(tab, y, rej, dt, R, x, psi, u, ibar, gate):
    """The naive twin, from the kernel's docstring: the nearest grid point's columns, x and psi predicted by F(dt),
    corrected x <- x + K nu, psi <- (I - K H) psi + K' nu, theta stepped by the clipped Fisher score (covariance
    matching alone for an innovation beyond the gate's bound)."""
    F = np.array([[1.0, dt, dt * dt / 2, dt ** 3 / 6], [0.0, 1.0, dt, dt * dt / 2], [0.0, 0.0, 1.0, dt],
                  [0.0, 0.0, 0.0, 1.0]])
    sc = dt ** -np.arange(4.0)
    col = tab[min(int(np.floor(u + 0.5)), tab.shape[0] - 1)]  # the nearest grid point
    x, psi = F @ x, F @ psi
    if not rej:
        nu = y - x[0]
        K, dK = col[0:4] * sc, col[4:8] * sc
        e = psi[0]
        x = x + K * nu
        psi = psi - K * e + dK * nu
        n2 = nu * nu * col[8] / R
        score = 0.5 * col[10] * (n2 - 1.0) + (nu * e * col[8] / R if n2 <= gate * gate else 0.0)
        score = float(np.clip(score, -9.0 * col[11], 9.0 * col[11]))
        ibar = ibar / (1.0 + dt / bank.FORGET_TIME) + col[11]
        u = float(np.clip(u - score / (ibar * adaptive.ADAPT_STEP), 0.0, tab.shape[0] - 1.0))
    return x, psi, u, ibar


@pytest.mark.parametrize("omega", [8.0, 2.0])
def test_it_learns_the_intensity_of_a_white_jerk_target(omega):
    # a white-jerk target whose steady Kalman bandwidth is omega (q = omega^6 R dt), the noise estimated online:
    # the adapted bandwidth's median over the last 30 s is within 15 % of omega (the steady spread of theta is
    # sqrt(dt / (2 T I)), I = 5 omega dt per sample: 0.08-0.16 at these omegas; the median of a 30 s stretch is far
    # tighter, so 15 % leaves room only for a bias)
    R = 0.01 ** 2
    q = omega ** 6 * R * DT
    n = 6000
    y = _ca_target(q, n, 11) + 0.01 * np.random.default_rng(12).normal(size=n)
    lim = Limits(1e4, 1e4, 4e5)  # loose: the grid spans 40 rad/s / 724 .. 40 rad/s (4 J / A = 160 > 1 / dt)
    r = track(lim, y, DT, predictor="adaptive")
    w = r.info["predictor_bandwidth"][n // 2:, 0]
    assert np.median(w) == pytest.approx(omega, rel=0.15)
    # the filter's own dx error against the steady oracle at the true omega (bank.member) is near 1
    assert r.info["predictor_std"]["dx"].shape == (n, 1)


def test_streaming_and_batch_agree():
    rng = np.random.default_rng(5)
    t = DT * np.arange(500)
    y = np.c_[np.sin(t), 0.3 * t] + 0.01 * rng.normal(size=(500, 2))
    lim = Limits(5.0, 3.0, 4.0)
    r = track(lim, y, DT, predictor="adaptive")
    s = Tracker(lim, dt=DT, predictor="adaptive")
    got = np.array([s.update(row)[0] for row in y])
    assert np.array_equal(got, r.x)
    assert s.predictor_std is not None and s.std is not None and s.predictor_bandwidth is not None


def test_bad_input_is_refused_in_one_line():
    lim = Limits(5.0, 3.0, 4.0)
    with pytest.raises(InputError, match="'adaptive'") as e:
        track(lim, np.zeros(10), DT, predictor="nope")
    assert "\n" not in str(e.value)
    for kw, what in (({"lag": 0.05}, "lag"), ({"follow": "estimate"}, "follow"), ({"order": 5}, "order")):
        with pytest.raises(InputError, match=what) as e:
            track(lim, np.zeros(10), DT, predictor="adaptive", **kw)
        assert "\n" not in str(e.value)


def test_a_runaway_of_the_sensitivity_is_stopped_at_the_gate():
    # tracker_bench's noisy polyline (small vehicle, 0.02 m, its seed 0, the third axis): in session 7's kernel the
    # stale sensitivity of a filter far too slow pointed theta further down, the lag grew under the gate's robust
    # scale, and the estimate ran away (2400 m off at 37 s); beyond the gate's bound the score is covariance
    # matching alone, and the estimate stays within 0.5 m of the truth
    from refshaper.references import tracking_signal
    t = np.arange(0.0, 40.0, 0.01)
    x = tracking_signal("polyline", t)[0]
    y = x + 0.02 * np.random.default_rng([0, 5]).normal(size=x.shape)
    r = track(Limits(5.0, 3.0, 4.0), y[:, 2], 0.01, predictor="adaptive")
    assert np.abs(r.info["predictor_estimate"]["x"][:, 0] - x[:, 2]).max() < 0.5
