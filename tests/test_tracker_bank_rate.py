"""The bank's members at the measurement interval (``docs/tracker.md`` s.4, "The members at the measurement
interval"; :mod:`refshaper.methods.tracker.rate`, its kernel ``_rate_kernel``): closed forms against
scipy's Riccati solver, the kernel against a naive twin, the nominal rows kept bit for bit, the limits on hostile
irregular streams."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

import step_check
from refshaper import Limits, Tracker
from refshaper._kernels import step_observer as so
from refshaper.methods.tracker import _bank_kernel as bk
from refshaper.methods.tracker import _rate_kernel as rk
from refshaper.methods.tracker import bank, rate
from refshaper.methods.tracker._tracker_layout import (BL, BRDT, BT, BX, ED2, EDGE, FMR, NB, NBC, PG, XA, XR, XSD,
                                                       XV)

LIMITS = Limits(8.0, 3.0, 4.0)
#: linear interpolation of e^(k z) between rows GRID_STEP apart: relative error at most k^2 GRID_STEP^2 / 8; the
#: gains go as x^(k+1) (k + 1 = 1, 2, 3) at the slow end, S and 1 / S as x^(+-6) beyond x = 1 (measured over the grid's
#: midpoints: 2.35e-4, 9.39e-4, 2.11e-3 and 8.46e-3, at these bounds)
BOUND = {k: k * k * rate.GRID_STEP ** 2 / 8 * 1.01 for k in (1, 2, 3, 6)}
#: log(S) / 2, interpolated in absolute terms: GRID_STEP^2 / 8 times its largest second derivative in log x (from the
#: grid's second differences, 4.5e-4)
HLS_BOUND = 1.05 * np.abs(np.diff(rate.grid()[:, 4], 2)).max() / 8


def kalman(omega: float, h: float, r: float):
    """The steady Kalman filter of the white-jerk chain at the interval ``h`` with the intensity ``q = omega^6 R h``
    and the sample variance ``R`` (scipy's DARE): gains ``L``, innovation variance ``S``, filtered covariance."""
    f = np.array([[1.0, h, h * h / 2], [0.0, 1.0, h], [0.0, 0.0, 1.0]])
    e = np.array([[5, 4, 3], [4, 3, 2], [3, 2, 1]])
    fac = np.array([[20.0, 8.0, 6.0], [8.0, 3.0, 2.0], [6.0, 2.0, 1.0]])
    q = omega ** 6 * r * h * h ** e / fac
    pm = scipy.linalg.solve_discrete_are(f.T, np.array([[1.0], [0.0], [0.0]]), q, np.array([[r]]))
    s = pm[0, 0] + r
    gain = pm[:, 0] / s
    return gain, s, pm - np.outer(gain, gain) * s


@pytest.mark.parametrize("omega, h", [(6.0, 0.25), (2.0, 0.1), (0.5, 0.04), (30.0, 0.01), (0.05, 1.0), (4.0, 0.6)])
def test_a_grid_row_is_its_models_steady_kalman_filter(omega, h):
    # at a grid row (x = omega h = GRID_TOP 2^(-n/16)) the columns are the DARE's, to its precision
    n = round(-16 * math.log2(omega * h / rate.GRID_TOP))
    h = rate.GRID_TOP * 2.0 ** (-n / 16) / omega
    r = 0.3
    gain, s, p = kalman(omega, h, r)
    row = rate.grid()[n]
    np.testing.assert_allclose(row[:3], gain * h ** np.arange(3), rtol=1e-8)
    np.testing.assert_allclose([row[3], row[4], row[8]], [r / s, 0.5 * math.log(s / r), s / r], rtol=1e-8)
    np.testing.assert_allclose(row[5:8], np.diag(p) / r * h ** (2 * np.arange(3)), rtol=1e-7)


@pytest.mark.parametrize("seed", range(4))
def test_a_member_runs_its_models_steady_gain_at_the_interval_met(seed):
    # between rows, the kernel's interpolated gains are the model's steady Kalman gains at h within the bound of
    # linear interpolation (BOUND); at the nominal period the nominal rows, bit for bit
    rng = np.random.default_rng(seed)
    trk = Tracker(LIMITS, dt=0.01)
    p = trk._p.copy()
    p[BRDT] = 0.01
    for _ in range(6):
        h = float(np.exp(rng.uniform(math.log(0.002), math.log(2.0))))
        pos = rk.grid_position(p, h)
        assert pos >= 0.0
        for i in (0, 7, 19):
            omega = math.exp(p[BT + NBC * i])
            g0, g1, g2, inv_s, half_log_s = rk.member_gains(p, i, pos)
            gain, s, _ = kalman(omega, h, 1.0)
            got = np.array([g0, g1 / h, g2 / h ** 2])
            rel = np.abs(got / gain - 1)
            assert rel[0] <= BOUND[1] and rel[1] <= BOUND[2] and rel[2] <= BOUND[3], (h, i, rel)
            assert abs(inv_s * s - 1) <= BOUND[6] and abs(half_log_s - 0.5 * math.log(s)) <= HLS_BOUND
    assert rk.grid_position(p, 0.01) == -1.0 and rk.grid_position(p, 0.01 * (1 + 0.9 * rate.RATE_TOLERANCE)) == -1.0
    for i in range(NB):
        c = BT + NBC * i
        assert rk.member_gains(p, i, -1.0) == tuple(p[c + 1:c + 6])


def test_every_interpolated_member_is_a_stable_filter():
    # the closed loop of a member, counted in samples, is (I - g H) F(1) whatever h: every row and every midpoint of
    # two rows (the interpolation) has its eigenvalues inside the unit circle
    g = rate.grid()
    f = np.array([[1.0, 1.0, 0.5], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]])
    mids = np.vstack([g[:, :3], 0.5 * (g[1:, :3] + g[:-1, :3])])
    for row in mids:
        m = (np.eye(3) - np.outer(row, [1.0, 0.0, 0.0])) @ f
        assert np.abs(np.linalg.eigvals(m)).max() < 1.0


def _state_after(rng, n=400):
    """A tracker's state after ``n`` noisy samples of a ramp at the nominal period (the bank running, settled)."""
    trk = Tracker(LIMITS, dt=0.01)
    for k in range(n):
        trk.update([0.02 * k + 0.05 * rng.standard_normal()])
    return trk._state.copy(), trk._p.copy()


def _twin(st, p, y, h, R):
    """The bank at the interval ``h`` written from docs/tracker.md s.4 (the noise member dormant, no priming): each
    member predicted by ``F(h)``, corrected with the grid's row at ``x = omega_i h`` (numpy's linear interpolation
    in the row index), its likelihood forgotten by ``exp(-h / T)``; the mixture's estimate and variance with the
    bank's edge on the fastest member."""
    g = rate.grid()
    rows = np.arange(rate.GRID_SIZE)
    lo = math.log(rate.GRID_TOP)
    gam = math.exp(-h / bank.FORGET_TIME)
    xs, ls, var = [], [], []
    for i in range(NB):
        omega = math.exp(p[BT + NBC * i])
        pos = (lo - math.log(omega * h)) / rate.GRID_STEP
        col = [np.interp(pos, rows, g[:, c]) for c in range(12)]
        x = st[BX + 3 * i:BX + 3 * i + 3, 0].copy()
        x = np.array([x[0] + h * x[1] + h * h / 2 * x[2], x[1] + h * x[2], x[2]])
        nu = y - x[0]
        x = x + np.array([col[0], col[1] / h, col[2] / h ** 2]) * nu
        xs.append(x)
        ls.append(gam * st[BL + i, 0] - (nu * nu * col[3] / (2 * R) + col[4]))
        var.append(R * np.array([col[5], col[6] / h ** 2, col[7] / h ** 4]))
        if i == 0:
            edge = [col[9], col[10] / h ** 2, col[11] / h ** 4]
    ls = np.array(ls)
    w = np.exp(ls - ls.max())
    w[ls - ls.max() < bk.WEIGHT_FLOOR] = 0.0
    w /= w.sum()
    xs = np.array(xs)
    mean = w @ xs
    d2 = [(1 - gam) * ((xs[0, k] - xs[1, k]) ** 2 - st[ED2 + k, 0]) + st[ED2 + k, 0] for k in range(3)]
    var = np.array(var)
    var[0] += [max(d2[k] - R * edge[k], 0.0) * p[EDGE + 3 + k] for k in range(3)]
    sd = np.sqrt(w @ (var + (xs - mean) ** 2))
    return xs, ls, mean, sd


@pytest.mark.parametrize("h", [0.25, 0.037, 0.003, 1.7])
def test_the_kernel_at_an_interval_equals_its_naive_twin(h):
    rng = np.random.default_rng(11)
    st, p = _state_after(rng)
    st[PG, 0] = 0.0  # the plain path (the priming ended)
    p[BRDT] = 0.01
    R = 0.05 ** 2
    y = float(st[XR, 0] + 0.1)
    xs, ls, mean, sd = _twin(st, p, y, h, R)
    bk.bank_correct(st, 0, y, h, p, R, False, math.nan, 0.0)
    got = np.array([st[BX + 3 * i:BX + 3 * i + 3, 0] for i in range(NB)])
    np.testing.assert_allclose(got, xs, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(st[BL:BL + NB, 0], ls, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(st[[XR, XV, XA], 0], mean, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(st[XSD:XSD + 3, 0], sd, rtol=1e-9)
    assert st[FMR, 0] != st[FMR, 0]  # the noise member dormant, as the twin has it


def test_at_the_nominal_period_the_rows_are_the_nominal_ones_bit_for_bit():
    # the slot set (the timed face) or not, a sample at the nominal period (or within the tolerance) gives the same
    # bits; away from it the members are those of the interval
    rng = np.random.default_rng(5)
    st, p = _state_after(rng)
    q = p.copy()
    q[BRDT] = 0.01
    for h, same in ((0.01, True), (0.01 * (1 + 1e-4), True), (0.0101, False), (0.25, False)):
        a, b = st.copy(), st.copy()
        for k in range(30):
            y = float(st[XR, 0] + 0.01 * k + 0.03 * rng.standard_normal())
            bk.bank_correct(a, 0, y, h, p, 0.05 ** 2, False, math.nan, 0.0)
            bk.bank_correct(b, 0, y, h, q, 0.05 ** 2, False, math.nan, 0.0)
        assert np.array_equal(a, b, equal_nan=True) == same


def test_a_late_4hz_heading_is_estimated_within_1e3_rad_from_10_s():
    # tests/test_tracker_angles.py's late heading (a heading at 4 Hz, 0.2 s late, followed at 100 Hz, its step of
    # 0.28 rad across +-pi at 1 s): with the members at the measurement interval the predictor's estimate is within
    # 1e-3 rad of the target from 10 s on (with the nominal rows, session 9: 0.02-0.11 rad off until 16.5 s; 0.097 rad
    # at most over 10-20 s, /work/notes/s10-hrate-rate.py)
    lim = Limits((8.0, 8.0, 3.0, 1.0), (3.0, 3.0, 3.0, 2.0), (4.0, 4.0, 4.0, 3.0), vertical_axis=2, wrap_axes=(3,))
    trk = Tracker(lim, dt=0.01)
    errs = []
    for k in range(2000):
        t = k * 0.01
        if k % 25 == 0:
            m = max(t - 0.2, 0.0)
            trk.update([0.0, 0.0, 0.0, 3.0 if m < 1.0 else -3.0], t=t, measured_at=m if k else t)
        else:
            trk.advance(t)
        if t >= 10.0:
            errs.append(abs((trk._own[0, 3] + 3.0 + math.pi) % (2 * math.pi) - math.pi))
    assert max(errs) < 1e-3, max(errs)


@st.composite
def hostile(draw):
    n = draw(st.integers(1, 3))
    lim = Limits(draw(st.floats(0.5, 20.0)), draw(st.floats(0.3, 10.0)), draw(st.floats(0.5, 50.0)))
    return n, lim, draw(st.sampled_from([None, 0.05, 0.5])), draw(st.integers(0, 2**31 - 1))


@settings(max_examples=30, deadline=None)
@given(case=hostile())
def test_limits_hold_on_hostile_irregular_measurement_intervals(case):
    """Measurements at intervals from 1 ms to 5 s (log-uniform: the members' rows from far above to far below the
    nominal ones, the grid's ends included), steps, noise, outliers, NaN, output at random loop times: every
    integration step keeps the limits (docs/tracker.md s.2: nothing of the guarantee uses the estimate)."""
    n, lim, period, seed = case
    rng = np.random.default_rng(seed)
    trk = Tracker(lim, dt=0.01, sample_period=period, nan_policy="hold")
    t, m, x = 0.0, 0.0, np.zeros(n)
    trk.update(x, t=t)
    trk._obs = so.fresh(n)
    for _ in range(300):
        t += rng.uniform(0.001, 0.05)
        if t - m > math.exp(rng.uniform(math.log(1e-3), math.log(5.0))):
            m = t - rng.uniform(0.0, min(0.3, t - m) * 0.99)
            kind = rng.integers(4)
            x = x + (rng.uniform(-100, 100, n) if kind == 0 else rng.normal(0, 3, n) if kind == 1 else
                     rng.normal(0, 1e3, n) * (rng.random(n) < 0.2) if kind == 2 else np.zeros(n))
            trk.update(np.where(rng.random(n) < 0.1, np.nan, x), t=t, measured_at=m)
        else:
            out = trk.advance(t)
            assert all(np.all(np.isfinite(o)) for o in out)
    step_check.assert_within(trk._obs, lim)
