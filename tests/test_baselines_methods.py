"""Each baseline on signals with known derivatives, against closed forms or independent implementations."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import solve_ivp

from refshaper.methods.baselines import (
    ConstantAccelerationKalman,
    HanTrackingDifferentiator,
    HighGainObserver,
    LevantDifferentiator,
    LowPassFiniteDifference,
    fhan,
)
from refshaper._kernels.small_linalg import expm_small
from refshaper.methods.baselines.levant import _solve_implicit


# --------------------------------------------------------------------------------------------- linalg
def test_expm_small_matches_scipy():
    rng = np.random.default_rng(0)
    for scale in (1e-3, 0.3, 3.0, 40.0):
        m = scale * rng.standard_normal((5, 5))
        ref = scipy.linalg.expm(m)
        np.testing.assert_allclose(expm_small(m), ref, rtol=1e-11, atol=1e-13 * np.abs(ref).max())


# ------------------------------------------------------------------------------------------------ hgo
def test_hgo_equals_continuous_observer_on_interpolated_samples():
    """The discrete observer is (12) driven by the linear interpolation of the samples, solved exactly."""
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.02, 0.06, 60))
    t -= t[0]
    y = np.sin(2 * t) + 0.1 * rng.standard_normal(t.size)
    est = HighGainObserver(bandwidth=6.0)
    l1, l2, l3 = est.params()

    def rhs(tt, z):
        chi = np.interp(tt, t, y)
        e = chi - z[0]
        return [z[1] + l1 * e, z[2] + l2 * e, l3 * e]

    sol = solve_ivp(rhs, (t[0], t[-1]), [y[0], 0.0, 0.0], t_eval=t, rtol=1e-11, atol=1e-12, max_step=0.005)
    out = est.run(t, y)
    np.testing.assert_allclose(out.x[:, 0], sol.y[0], atol=1e-7)
    np.testing.assert_allclose(out.dx[:, 0], sol.y[1], atol=1e-6)
    np.testing.assert_allclose(out.ddx[:, 0], sol.y[2], atol=1e-5)


def test_hgo_sinusoid_matches_transfer_function():
    """Steady state on sin(w t) equals the observer's frequency response C_i (jw - A + LC)^-1 L.

    The interpolation error of the samples, <= (w dt)^2 / 8 = 1.1e-4 relative here, bounds the mismatch.
    """
    w, dt, omega = 1.5, 0.01, 5.0
    t = np.arange(0.0, 30.0, dt)
    est = HighGainObserver(bandwidth=omega)
    l = est.params()
    a = np.array([[-l[0], 1, 0], [-l[1], 0, 1], [-l[2], 0, 0]])
    h = np.linalg.solve(1j * w * np.eye(3) - a, l.astype(complex))
    expect = [np.imag(h[i] * np.exp(1j * w * t)) for i in range(3)]  # response to Im e^{jwt} = sin
    out = est.run(t, np.sin(w * t))
    tail = t > 15.0  # transients (poles at -5) have decayed by e^-75
    for i, got in enumerate((out.x, out.dx, out.ddx)):
        err = np.abs(got[tail, 0] - expect[i][tail]).max()
        assert err < 2e-4 * w**i, (i, err)
    # the derivative error is the observer's own: |H_2(jw) / (jw) - 1| = 0.23 at w / omega = 0.3
    rel = np.abs(out.dx[tail, 0] - w * np.cos(w * t[tail])).max() / w
    assert rel == pytest.approx(abs(h[1] / (1j * w) - 1.0), rel=0.01)


# --------------------------------------------------------------------------------------------- levant
def _levant_naive(t, f, lipschitz, discretisation):
    """A slow, obviously-correct twin of the Levant kernels (pure Python, bisection for the implicit)."""
    k2, k1, k0 = 2.0 * lipschitz ** (1 / 3), 1.5 * math.sqrt(2.0) * lipschitz ** (2 / 3), 1.1 * lipschitz
    z = np.array([f[0], 0.0, 0.0])
    out = [z.copy()]
    for k in range(1, t.size):
        tau = t[k] - t[k - 1]
        p = z[0] + tau * z[1] + tau * tau / 2 * z[2] - f[k]
        phi = lambda s, a: math.copysign(abs(s) ** a, s)  # noqa: E731
        if discretisation == "explicit":
            s = np.sign(p)
            z = np.array([z[0] + tau * z[1] + tau**2 / 2 * z[2] - tau * k2 * phi(p, 2 / 3),
                          z[1] + tau * z[2] - tau * k1 * phi(p, 1 / 3), z[2] - tau * k0 * s])
        else:
            g = lambda sg: sg + tau * k2 * phi(sg, 2 / 3) + tau**2 * k1 * phi(sg, 1 / 3)  # noqa: E731
            if abs(p) <= tau**3 * k0:
                sigma, s = 0.0, p / (tau**3 * k0)
            else:
                s = math.copysign(1.0, p)
                lo, hi = 0.0, abs(p)
                for _ in range(200):
                    mid = 0.5 * (lo + hi)
                    lo, hi = (mid, hi) if g(mid) + tau**3 * k0 < abs(p) else (lo, mid)
                sigma = s * 0.5 * (lo + hi)
            z2 = z[2] - tau * k0 * s
            z1 = z[1] + tau * z[2] - tau * k1 * phi(sigma, 1 / 3) - tau**2 * k0 * s
            z = np.array([f[k] + sigma, z1, z2])
        out.append(z.copy())
    return np.array(out)


@pytest.mark.parametrize("disc", ["explicit", "implicit"])
def test_levant_kernel_matches_naive_twin(disc):
    rng = np.random.default_rng(5)
    t = np.cumsum(rng.uniform(0.005, 0.02, 300))
    f = np.sin(t) + 0.01 * rng.standard_normal(t.size)
    got = LevantDifferentiator(lipschitz=3.0, discretisation=disc).run(t, f)
    ref = _levant_naive(t, f, 3.0, disc)
    np.testing.assert_allclose(np.column_stack([got.x[:, 0], got.dx[:, 0], got.ddx[:, 0]]), ref, rtol=0, atol=1e-9)


def test_levant_implicit_solver_satisfies_its_equation():
    rng = np.random.default_rng(6)
    for _ in range(200):
        p, tau = rng.standard_normal() * 10 ** rng.uniform(-9, 2), 10 ** rng.uniform(-4, -1)
        k2, k1, k0 = 10 ** rng.uniform(-1, 2, 3)
        sigma, s = _solve_implicit(p, tau, k2, k1, k0)
        assert -1.0 <= s <= 1.0
        lhs = sigma + tau * k2 * np.cbrt(sigma) ** 2 * np.sign(sigma) + tau**2 * k1 * np.cbrt(sigma) + tau**3 * k0 * s
        assert abs(lhs - p) <= 1e-12 * max(abs(p), 1e-300) + 1e-300
        if sigma != 0.0:
            assert s == np.sign(sigma)


def test_levant_implicit_is_exact_on_quadratics_explicit_chatters():
    """f''' = 0 <= L: the implicit form converges to the exact derivatives; the explicit one keeps
    chattering in z2 with amplitude of order tau k0 = tau 1.1 L (Levant 2003, Livne and Levant 2014)."""
    dt, lip = 0.01, 2.0
    t = np.arange(0.0, 12.0, dt)
    f = 0.7 * t**2 - t
    tail = t > 8.0
    imp = LevantDifferentiator(lipschitz=lip, discretisation="implicit").run(t, f)
    assert np.abs(imp.dx[tail, 0] - (1.4 * t[tail] - 1.0)).max() < 1e-8
    assert np.abs(imp.ddx[tail, 0] - 1.4).max() < 1e-8
    exp = LevantDifferentiator(lipschitz=lip, discretisation="explicit").run(t, f)
    chatter = np.abs(exp.ddx[tail, 0] - 1.4).max()
    assert 1e-4 < chatter <= 3.0 * dt * 1.1 * lip


@pytest.mark.parametrize("disc", ["explicit", "implicit"])
def test_levant_accuracy_order_on_a_sinusoid(disc):
    """No noise: |z_i - f^(i)| = O(L tau^(3-i)) (Levant 2003, Thm. 7). Halving tau must shrink the max
    error of dx by > 3 (order 2 gives 4) and of ddx by > 1.6 (order 1 gives 2)."""
    lip = 4.0  # |f'''| = 1 for f = sin t
    errs = []
    for dt in (0.004, 0.002):
        t = np.arange(0.0, 20.0, dt)
        out = LevantDifferentiator(lipschitz=lip, discretisation=disc).run(t, np.sin(t))
        tail = t > 10.0
        errs.append((np.abs(out.dx[tail, 0] - np.cos(t[tail])).max(), np.abs(out.ddx[tail, 0] + np.sin(t[tail])).max()))
    (d1, a1), (d2, a2) = errs
    assert d1 / d2 > 3.0 and a1 / a2 > 1.6, errs
    assert d1 < 10 * lip * 0.004**2 and a1 < 10 * lip * 0.004  # constants mu_i <= 10


# --------------------------------------------------------------------------------------------- han_td
def _fhan_piecewise(x1, x2, r, h):
    """Han's fhan in its original branching form (Han 2009, the form before eq. (15))."""
    d = r * h
    d0 = h * d
    y = x1 + h * x2
    a0 = math.sqrt(d * d + 8.0 * r * abs(y))
    a = x2 + (a0 - d) / 2.0 * np.sign(y) if abs(y) > d0 else x2 + y / h
    return -r * np.sign(a) if abs(a) > d else -r * a / d


def test_fhan_branch_free_equals_piecewise_form():
    rng = np.random.default_rng(7)
    for _ in range(2000):
        x1, x2 = rng.standard_normal(2) * 10 ** rng.uniform(-6, 1)
        r, h = 10 ** rng.uniform(-1, 2), 10 ** rng.uniform(-3, -1)
        assert fhan(x1, x2, r, h) == pytest.approx(_fhan_piecewise(x1, x2, r, h), rel=1e-9, abs=1e-9 * r)


def test_han_td_step_is_near_time_optimal_and_bounded():
    """A unit step with acceleration bound r: the time-optimal rest-to-rest time is 2 sqrt(1/r)."""
    r, dt = 4.0, 0.001
    t = np.arange(0.0, 3.0, dt)
    out = HanTrackingDifferentiator(r=r).run(t, np.where(t > 0, 1.0, 0.0))
    assert np.abs(out.ddx).max() <= r + 1e-12
    t_reach = t[np.argmax(np.abs(out.x[:, 0] - 1.0) < 1e-6)]
    assert abs(t_reach - 2.0 * math.sqrt(1.0 / r)) < 0.02
    assert np.abs(out.x[t > 1.5, 0] - 1.0).max() < 1e-9 and np.abs(out.dx[t > 1.5, 0]).max() < 1e-9


def test_han_td_tracks_a_sinusoid_within_one_sample_of_acceleration():
    """With r above |f''| the tracker follows: its velocity error stays within r h (one sample of full
    acceleration) and its position error within a lag of 4 samples, 4 h max|f'| (outside fhan's linear
    zone |y| <= r h^2 the discrete tracker settles a few samples behind a ramp; measured 3 here)."""
    r, dt = 20.0, 0.01
    t = np.arange(0.0, 20.0, dt)
    out = HanTrackingDifferentiator(r=r).run(t, np.sin(t))
    tail = t > 3.0
    assert np.abs(out.dx[tail, 0] - np.cos(t[tail])).max() < r * dt
    assert np.abs(out.x[tail, 0] - np.sin(t[tail])).max() < 4 * dt * 1.0


# --------------------------------------------------------------------------------------------- kalman
def test_kalman_matches_filterpy():
    filterpy = pytest.importorskip("filterpy")  # noqa: F841
    from filterpy.common import Q_continuous_white_noise
    from filterpy.kalman import KalmanFilter

    rng = np.random.default_rng(8)
    t = np.cumsum(rng.uniform(0.005, 0.02, 300))
    y = np.sin(t) + 0.3 * rng.standard_normal(t.size)
    q, r = 2.0, 0.09
    ours = ConstantAccelerationKalman(q=q, r=r, velocity_var0=4.0, accel_var0=9.0).run(t, y)
    kf = KalmanFilter(dim_x=3, dim_z=1)
    kf.x = np.array([[y[0]], [0.0], [0.0]])
    kf.P = np.diag([r, 4.0, 9.0])
    kf.H = np.array([[1.0, 0.0, 0.0]])
    kf.R = np.array([[r]])
    ref = [kf.x[:, 0].copy()]
    for k in range(1, t.size):
        dt = t[k] - t[k - 1]
        kf.F = np.array([[1.0, dt, dt * dt / 2], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
        kf.Q = Q_continuous_white_noise(dim=3, dt=dt, spectral_density=q)
        kf.predict()
        kf.update(np.array([[y[k]]]))
        ref.append(kf.x[:, 0].copy())
    ref = np.array(ref)
    np.testing.assert_allclose(np.column_stack([ours.x[:, 0], ours.dx[:, 0], ours.ddx[:, 0]]), ref, rtol=1e-9, atol=1e-9)


def test_kalman_steady_state_noise_matches_riccati():
    """On pure noise the estimate's variance equals the steady-state covariance of the filter (DARE)."""
    dt, q, r = 0.01, 1.0, 0.1
    f = np.array([[1.0, dt, dt * dt / 2], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    qm = q * np.array([[dt**5 / 20, dt**4 / 8, dt**3 / 6], [dt**4 / 8, dt**3 / 3, dt**2 / 2], [dt**3 / 6, dt**2 / 2, dt]])
    h = np.array([[1.0, 0.0, 0.0]])
    p_pred = scipy.linalg.solve_discrete_are(f.T, h.T, qm, np.array([[r]]))
    k = p_pred @ h.T / (p_pred[0, 0] + r)
    # the estimate of a zero signal is x_k = (I - K H) F x_{k-1} + K v_k: its stationary covariance
    a = (np.eye(3) - k @ h) @ f
    cov = scipy.linalg.solve_discrete_lyapunov(a, r * (k @ k.T))
    rng = np.random.default_rng(9)
    n = 200_000
    out = ConstantAccelerationKalman(q=q, r=r).run(np.arange(n) * dt, math.sqrt(r) * rng.standard_normal(n))
    for i, est in enumerate((out.x, out.dx, out.ddx)):
        assert np.std(est[5000:, 0]) == pytest.approx(math.sqrt(cov[i, i]), rel=0.03)


# ----------------------------------------------------------------------------------------- lowpass_fd
def test_lowpass_fd_ramp_closed_form():
    c, dt, tau = 3.0, 0.01, 0.2
    t = np.arange(0.0, 10.0, dt)
    out = LowPassFiniteDifference(tau=tau).run(t, c * t)
    alpha = 1.0 - math.exp(-dt / tau)
    lag = c * dt * (1.0 - alpha) / alpha  # steady state of y_k = y_{k-1} + alpha (c k h - y_{k-1})
    assert np.abs(out.x[-100:, 0] - (c * t[-100:] - lag)).max() < 1e-9
    assert np.abs(out.dx[-100:, 0] - c).max() < 1e-9 and np.abs(out.ddx[-100:, 0]).max() < 1e-6


def test_lowpass_fd_noise_amplification_closed_form():
    """White noise of variance s2 in: var(dx) = 2 alpha^2 s2 / ((2 - alpha) h^2) exactly."""
    dt, tau, s2 = 0.01, 0.05, 0.1
    n = 200_000
    rng = np.random.default_rng(10)
    out = LowPassFiniteDifference(tau=tau).run(np.arange(n) * dt, math.sqrt(s2) * rng.standard_normal(n))
    alpha = 1.0 - math.exp(-dt / tau)
    expect = math.sqrt(2.0 * alpha**2 * s2 / ((2.0 - alpha) * dt**2))
    assert np.std(out.dx[100:, 0]) == pytest.approx(expect, rel=0.02)


# --------------------------------------------------------------------------------------------- ruckig
def test_ruckig_respects_limits_and_reaches_target():
    pytest.importorskip("ruckig")
    from refshaper.methods.baselines import RuckigOnline

    dt = 0.01
    t = np.arange(0.0, 8.0, dt)
    target = np.where(t[:, None] > 0, [3.0, -1.0], [0.0, 0.0])
    out = RuckigOnline(v_max=2.0, a_max=3.0, j_max=10.0).run(t, target)
    assert np.abs(out.dx).max() <= 2.0 + 1e-9 and np.abs(out.ddx).max() <= 3.0 + 1e-9
    np.testing.assert_allclose(out.x[-1], [3.0, -1.0], atol=1e-9)
    jerk = np.diff(out.ddx, axis=0) / dt
    assert np.abs(jerk).max() <= 10.0 * (1 + 1e-6)


def _ruckig_signal(n=700, seed=3):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.005, 0.02, n))
    s = np.column_stack([np.sin(t), 3.0 * np.sign(np.sin(0.7 * t)), 0.3 * t - 0.1 * t**2])
    return t, s + 0.02 * rng.standard_normal((n, 3))


@pytest.mark.parametrize("target", ["rest", "estimated"])
def test_ruckig_per_axis_limits_of_equal_values_are_the_scalar_limits_bitwise(target):
    pytest.importorskip("ruckig")
    from refshaper.methods.baselines import RuckigOnline

    t, s = _ruckig_signal()
    a = RuckigOnline(v_max=2.0, a_max=3.0, j_max=12.0, target=target).run(t, s)
    b = RuckigOnline(v_max=(2.0,) * 3, v_min=[-2.0] * 3, a_max=np.full(3, 3.0), j_max=(12.0,) * 3,
                     target=target).run(t, s)
    for f in ("x", "dx", "ddx"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f))


@pytest.mark.parametrize("target", ["rest", "estimated"])
def test_ruckig_per_axis_asymmetric_limits_hold_per_axis(target):
    pytest.importorskip("ruckig")
    from refshaper.methods.baselines import RuckigOnline
    from refshaper.limits import exceedances

    t, s = _ruckig_signal()
    v_hi, v_lo, acc, jerk = (2.0, 1.5, 0.4), (-2.0, -0.7, -0.25), (3.0, 1.0, 2.0), (12.0, 30.0, 4.0)
    est = RuckigOnline(v_max=v_hi, v_min=v_lo, a_max=acc, j_max=jerk, target=target)
    out = est.run(t, s)
    assert exceedances(out.dx, v_hi, v_lo)[0] == 0 and exceedances(out.ddx, acc)[0] == 0
    # the lower bounds bind, each its own (the step of axis 1, the braking ramp of axis 2)
    assert out.dx[:, 1].min() == pytest.approx(-0.7, rel=1e-6) and out.dx[:, 2].min() == pytest.approx(-0.25, rel=1e-6)
    # the same limits on the stream (Ruckig's per-axis limits are set on the first cycle)
    st = est.stream()
    rows = np.array([np.concatenate(st.update(y, t=tk)) for tk, y in zip(t, s)])
    np.testing.assert_array_equal(rows, np.hstack([out.x, out.dx, out.ddx]))
    d = est.describe()
    assert d["v_max"] == v_hi and d["v_min"] == v_lo and d["a_max"] == acc and d["j_max"] == jerk
    assert "v_min" not in RuckigOnline(v_max=1.0, a_max=1.0, j_max=1.0).describe()  # the scalar description as before


@pytest.mark.parametrize("opts,match", [
    (dict(v_max=(1.0, 0.0), a_max=1.0, j_max=1.0), "v_max must be finite and > 0"),
    (dict(v_max=1.0, a_max=(1.0, np.nan), j_max=1.0), "a_max must be finite and > 0"),
    (dict(v_max=1.0, a_max=1.0, j_max=[]), "j_max must be a number or one number per axis"),
    (dict(v_max=1.0, a_max=1.0, j_max=1.0, v_min=1.0), "v_min must be < 0"),
    (dict(v_max=1.0, a_max=1.0, j_max=1.0, v_min=(-1.0, 0.0)), "v_min must be finite and < 0"),
    (dict(v_max=(1.0, 1.0), a_max=1.0, j_max=1.0, v_min=(-1.0, -1.0, -1.0)), "per-axis limits have different"),
])
def test_ruckig_bad_per_axis_limits_are_refused(opts, match):
    pytest.importorskip("ruckig")
    from refshaper.methods.baselines import RuckigOnline
    from refshaper.errors import InputError

    with pytest.raises(InputError, match=match):
        RuckigOnline(**opts)


def test_ruckig_signal_the_per_axis_limits_do_not_fit_is_refused():
    pytest.importorskip("ruckig")
    from refshaper.methods.baselines import RuckigOnline
    from refshaper.errors import InputError

    est = RuckigOnline(v_max=1.0, v_min=(-1.0, -0.5), a_max=1.0, j_max=1.0)
    with pytest.raises(InputError, match="v_min has 2 values for a signal with 3 axes"):
        est.run([0.0, 0.1], np.zeros((2, 3)))
    st = est.stream(dt=0.01)
    with pytest.raises(InputError, match="v_min has 2 values for a signal with 3 axes"):
        st.update([0.0, 0.0, 0.0])
    st.update([0.0, 0.0])  # the refused update changed nothing: the stream starts on this one
    assert st.update([-1.0, -1.0]).dx[1] < 0.0


def test_ruckig_missing_is_one_line_error(monkeypatch):
    from refshaper.methods.baselines import MissingDependencyError, RuckigOnline

    monkeypatch.setitem(sys.modules, "ruckig", None)  # makes "import ruckig" raise ImportError
    with pytest.raises(MissingDependencyError) as exc:
        RuckigOnline(v_max=1.0, a_max=1.0, j_max=1.0)
    msg = str(exc.value)
    assert "\n" not in msg and "refshaper[compare]" in msg
