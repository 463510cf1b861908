"""First-order block low-pass filters (44) and (46): closed form, naive twin, streaming vs batch, bad input."""

import math

import numpy as np
import pytest

from refshaper import FilterConstant, InputError, LowPass, StabilityError, lowpass


def naive_lowpass(u, t, T, method, step, tau0):
    """T dtau/dt = -tau + u with u held between samples; row k is tau(t_k) before u_k acts."""
    u = np.asarray(u, float).reshape(len(t), -1)
    tau = np.array(tau0, float) * np.ones(u.shape[1])
    out = np.empty_like(u)
    for k in range(len(t)):
        if k:
            interval = t[k] - t[k - 1]
            if method == "exact":
                tau = u[k - 1] + (tau - u[k - 1]) * math.exp(-interval / T)
            else:
                m = max(1, math.ceil(interval / step - 1e-9))
                h = interval / m
                f = lambda x, uk=u[k - 1]: (uk - x) / T  # noqa: E731
                for _ in range(m):
                    if method == "euler":
                        tau = tau + h * f(tau)
                    else:
                        a = f(tau); b = f(tau + h / 2 * a); c = f(tau + h / 2 * b); d = f(tau + h * c)  # noqa: E702
                        tau = tau + h / 6 * (a + 2 * b + 2 * c + d)
        out[k] = tau
    return out


def test_step_response_closed_form():
    # tau(t) = 1 - exp(-t/T) for a unit step from tau(0) = 0 (the paper's tau(0) = 0 in (44), (46))
    dt, T = 1e-3, 0.1
    t = dt * np.arange(1001)
    y = lowpass(np.ones(1001), dt, time_constant=T, tau0=0.0)
    np.testing.assert_allclose(y[:, 0], 1 - np.exp(-t / T), rtol=0, atol=1e-12)
    # same filter given by its cutoff omega_c = 1/T
    np.testing.assert_array_equal(lowpass(np.ones(1001), dt, cutoff=1 / T, tau0=0.0), y)


def test_ramp_lag_is_the_time_constant():
    # For u = v t the filter settles to u(t) - v T. With the hold, exact discretisation gives
    # tau_k = u_{k-1} + (tau_{k-1} - u_{k-1}) d, d = exp(-dt/T); with tau_k = v t_k - L this needs
    # L (1 - d) = v dt, i.e. L = v dt / (1 - exp(-dt/T)) = v (T + dt/2 + dt^2/(12 T) + ...).
    dt, T, v = 1e-3, 0.05, 3.0
    t = dt * np.arange(2000)  # 40 time constants: settled
    y = lowpass(v * t, dt, time_constant=T)
    lag = v * dt / (1 - math.exp(-dt / T))
    assert y[-1, 0] - v * t[-1] == pytest.approx(-lag, rel=1e-9)
    assert lag == pytest.approx(v * (T + dt / 2), abs=v * dt**2 / (10 * T))
    np.testing.assert_allclose(y, naive_lowpass(v * t, t, T, "exact", dt, 0.0), rtol=0, atol=1e-9)


@pytest.mark.parametrize("method", ["exact", "euler", "rk4"])
def test_kernel_matches_naive_recursion(method):
    rng = np.random.default_rng(3)
    dt, T = 0.01, 0.2
    t = dt * np.arange(300)
    u = np.cumsum(rng.normal(0, 1, (300, 2)), axis=0)
    step = 2e-3
    y = lowpass(u, dt, time_constant=T, method=method, step=step, tau0=[0.5, -0.5])
    ref = naive_lowpass(u, t, T, method, step, [0.5, -0.5])
    np.testing.assert_allclose(y, ref, rtol=1e-12, atol=1e-10)


@pytest.mark.parametrize("method", ["exact", "euler", "rk4"])
def test_streaming_equals_batch(method):
    rng = np.random.default_rng(4)
    u = rng.normal(0, 1, (200, 3))
    y = lowpass(u, 0.01, time_constant=0.1, method=method)
    f = LowPass(3, dt=0.01, time_constant=0.1, method=method)
    np.testing.assert_allclose(np.vstack([f.update(s) for s in u]), y, rtol=0, atol=1e-12)


@pytest.mark.parametrize("method", ["exact", "euler", "rk4"])
def test_irregular_times_match_naive(method):
    rng = np.random.default_rng(5)
    t = np.cumsum(rng.uniform(1e-3, 2e-2, 200))
    u = np.sin(3 * t)
    f = LowPass(1, time_constant=0.1, method=method, step=1e-3)
    y = np.array([f.update([uk], t=tk)[0] for tk, uk in zip(t, u)])
    ref = naive_lowpass(u, t, 0.1, method, 1e-3, u[0])[:, 0]
    np.testing.assert_allclose(y, ref, rtol=0, atol=1e-12)


def test_euler_filter_order_one():
    # Euler's decay (1 - h/T)^n vs exp(-dt/T): first order in h
    u = np.ones(201)
    exact = lowpass(u, 0.01, time_constant=0.05, tau0=0.0)
    errs = [np.max(np.abs(lowpass(u, 0.01, time_constant=0.05, tau0=0.0, method="euler", step=0.01 / n) - exact))
            for n in (4, 8, 16, 32)]
    p = np.polyfit(np.log([0.01 / n for n in (4, 8, 16, 32)]), np.log(errs), 1)[0]
    assert p == pytest.approx(1.0, abs=0.1)


@pytest.mark.parametrize("kw", [dict(), dict(time_constant=0.1, cutoff=10.0), dict(time_constant=0.0),
                                dict(cutoff=-1.0), dict(time_constant=math.nan)])
def test_filter_constant_must_be_one_positive_number(kw):
    with pytest.raises(InputError):
        FilterConstant(**kw)


def test_bad_filter_input():
    with pytest.raises(InputError, match="non-finite"):
        lowpass([0.0, math.nan], 0.01, time_constant=0.1)
    with pytest.raises(InputError, match="dt"):
        lowpass([0.0, 1.0], 0.0, time_constant=0.1)
    with pytest.raises(InputError, match="method"):
        lowpass([0.0, 1.0], 0.01, time_constant=0.1, method="trapezoid")
    with pytest.raises(InputError, match="tau0"):
        lowpass(np.zeros((3, 2)), 0.01, time_constant=0.1, tau0=[0, 0, 0])
    f = LowPass(2, dt=0.01, time_constant=0.1)
    with pytest.raises(InputError, match="sample"):
        f.update([1.0])
    with pytest.raises(InputError, match="sample"):
        f.update([1.0, math.nan])


@pytest.mark.parametrize("method", ["euler", "rk4"])
def test_unstable_filter_step(method):
    # Euler needs h < 2 T; RK4 h < 2.785 T
    with pytest.raises(StabilityError):
        lowpass(np.zeros(10), 0.1, time_constant=0.01, method=method, step=0.1)
    with pytest.raises(StabilityError):
        LowPass(1, time_constant=0.01, method=method, step=0.1)
    f = LowPass(1, dt=1e-3, time_constant=0.01, method=method, step=0.1)  # nominal step dt is fine ...
    f.update([0.0], t=0.0)
    f.update([0.0], t=1e-3)
    with pytest.raises(StabilityError):  # ... but a long interval would use the long step
        f.update([1.0], t=0.201)
