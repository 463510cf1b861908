"""The ArduPilot-style square-root shaper (``sqrt_shaper``) and the feedforward variant of the Ruckig baseline.

Tiers: closed forms (the square-root controller's joint, the steady ramp lag 2 A v / J without feedforward and
none with it, the limits by construction), the compiled kernel against a naive twin written here from the module's
description (the same limits on every axis, and per-axis limits with an asymmetric velocity bound), the vertical
limits of a climb and a descent, and the Ruckig variants on a ramp.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from refshaper.methods.baselines import SqrtShaper
from refshaper.methods.baselines.sqrt_shaper import sqrt_controller


# --- closed forms -------------------------------------------------------------------------------------------
@settings(deadline=None)  # the first call compiles the kernel
@given(p=st.floats(0.1, 10.0), d=st.floats(0.1, 50.0))
def test_sqrt_controller_value_and_slope_are_continuous_at_the_joint(p, d):
    joint = d / p**2
    eps = 1e-7 * joint
    below, at, above = (sqrt_controller(e, p, d) for e in (joint - eps, joint, joint + eps))
    assert at == pytest.approx(p * joint, rel=1e-12)  # linear side: p e
    assert above == pytest.approx(math.sqrt(2 * d * (joint + eps - 0.5 * joint)), rel=1e-12)
    assert (above - below) / (2 * eps) == pytest.approx(p, rel=1e-4)  # slope p on both sides
    assert sqrt_controller(-3.0 * joint, p, d) == -sqrt_controller(3.0 * joint, p, d)  # odd


def test_sqrt_controller_never_overshoots_in_one_step():
    assert sqrt_controller(0.01, 100.0, 1e6, dt=0.01) == pytest.approx(1.0)  # |e| / dt, not p e = 1 -> 1
    assert sqrt_controller(0.001, 100.0, 1e6, dt=0.01) == pytest.approx(0.1)
    assert sqrt_controller(0.001, 1000.0, 1e6, dt=0.01) == pytest.approx(0.1)  # p e = 1 capped at 0.1


def _ramp(v, n=6000, dt=0.01):
    t = np.arange(n) * dt
    return t, np.column_stack([v * t, -0.5 * v * t])


def _ramp_lag(v, a, j):
    """The steady error e at which the outer square-root controller (gain p = J / 2A, limit d = A / 2) outputs v:
    e = v / p in its linear zone (v <= d / p), else v^2 / 2d + d / 2p^2."""
    p, d = j / (2 * a), a / 2
    return v / p if v <= d / p else v * v / (2 * d) + d / (2 * p * p)


def test_steady_ramp_lag_without_feedforward_is_the_sqrt_controllers_inverse():
    v, a, j = 1.0, 2.0, 8.0  # axis 0 in the square-root zone (v > d / p = 0.5), axis 1 on the joint (v = 0.5)
    t, s = _ramp(v)
    out = SqrtShaper(v_max=3.0, a_max=a, j_max=j, ff_time_constant=None).run(t, s)
    lag = s[-1] - out.x[-1]
    np.testing.assert_allclose(lag, [_ramp_lag(1.0, a, j), -_ramp_lag(0.5, a, j)], rtol=1e-6)
    assert lag[0] == pytest.approx(0.625) and lag[1] == pytest.approx(-2 * a * 0.5 / j)  # 2 A v / J, linear zone
    np.testing.assert_allclose(out.dx[-1], [v, -0.5 * v], rtol=1e-9)


def test_steady_ramp_with_feedforward_has_no_lag():
    t, s = _ramp(1.0)
    out = SqrtShaper(v_max=3.0, a_max=2.0, j_max=8.0, ff_time_constant=0.1).run(t, s)
    np.testing.assert_allclose(out.x[-1], s[-1], atol=1e-9)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), v=st.floats(0.5, 5.0), a=st.floats(0.5, 10.0), j=st.floats(1.0, 100.0),
       ff=st.sampled_from([None, 0.05, 0.3]))
def test_acceleration_and_jerk_hold_on_any_input(seed, v, a, j, ff):
    """|a| <= A by the clamps and |a_k - a_{k-1}| <= J dt by the slew, whatever the samples (steps, noise, outliers)."""
    rng = np.random.default_rng(seed)
    n, dt = 800, 0.01
    t = np.arange(n) * dt
    s = np.cumsum(rng.standard_normal((n, 2)), axis=0) * 0.2
    s[rng.integers(0, n, 10)] += 50.0 * rng.standard_normal((10, 2))  # outliers
    out = SqrtShaper(v_max=v, a_max=a, j_max=j, ff_time_constant=ff).run(t, s)
    assert np.abs(out.ddx).max() <= a * (1 + 1e-12)
    assert np.abs(np.diff(out.ddx, axis=0)).max() <= j * dt * (1 + 1e-9)


# --- naive twin --------------------------------------------------------------------------------------------
def _naive_sqrt(e, p, d, dt):
    if abs(e) <= d / p**2:
        r = p * e
    else:
        r = math.copysign(math.sqrt(2 * d * (abs(e) - d / (2 * p**2))), e)
    return max(-abs(e) / dt, min(abs(e) / dt, r))


def _clip(x, lim, lo=None):
    return max(-lim if lo is None else lo, min(lim, x))


def naive_sqrt_shaper(t, s, V, A, J, tau, V_lo=None):
    """Per axis, per sample, as the module docstring describes it (plain Python floats); ``V, A, J`` (and the lower
    velocity bound ``V_lo``, default ``-V``) one number or one per axis."""
    n, m = s.shape
    out = np.zeros((3, n, m))
    per_axis = lambda x, j: float(x[j]) if np.ndim(x) else float(x)  # noqa: E731
    limits = (V, A, J)
    for j in range(m):
        V, A, J = (per_axis(x, j) for x in limits)
        lo = -V if V_lo is None else per_axis(V_lo, j)
        p, v, a, ff, held = s[0, j], 0.0, 0.0, 0.0, s[0, j]
        out[:, 0, j] = p, v, a
        for k in range(1, n):
            dt = t[k] - t[k - 1]
            if tau:
                ff = ff + (1 - math.exp(-dt / tau)) * ((s[k, j] - held) / dt - ff)
            # the increment summed first, as the kernel sums it (else a rounding the sqrt amplifies exceeds 1e-12)
            p, v = p + (v * dt + a * dt * dt / 2), v + a * dt
            v_target = _clip(_clip(_naive_sqrt(s[k, j] - p, J / (2 * A), A / 2, dt), V, lo) + _clip(ff, V, lo), V, lo)
            a_target = _clip(_naive_sqrt(v_target - v, J / A, J, dt), A)
            a = a + _clip(a_target - a, J * dt)
            held = s[k, j]
            out[:, k, j] = p, v, a
    return out


#: Limits of the naive-twin tests: the same on every axis, then per axis with an asymmetric velocity bound (a
#: climb and a descent limit on axis 2), then a scalar asymmetric bound (broadcast to every axis).
TWIN_LIMITS = {
    "scalar": dict(v_max=2.0, a_max=3.0, j_max=12.0),
    "per_axis": dict(v_max=(2.0, 1.5, 0.4), v_min=(-2.0, -0.7, -0.25), a_max=(3.0, 1.0, 2.0), j_max=(12.0, 30.0, 4.0)),
    "scalar_asymmetric": dict(v_max=2.0, v_min=-0.5, a_max=3.0, j_max=12.0),
}


def _twin_signal():
    rng = np.random.default_rng(4)
    t = np.cumsum(rng.uniform(0.005, 0.02, 700))
    s = np.column_stack([np.sin(t), 3 * np.sign(np.sin(0.7 * t)), 0.3 * t - 0.1 * t**2])
    return t, s + 0.02 * rng.standard_normal((700, 3))


@pytest.mark.parametrize("limits", list(TWIN_LIMITS))
@pytest.mark.parametrize("tau", [None, 0.2])
def test_kernel_matches_the_naive_twin(tau, limits):
    t, s = _twin_signal()
    lim = TWIN_LIMITS[limits]
    out = SqrtShaper(**lim, ff_time_constant=tau).run(t, s)
    twin = naive_sqrt_shaper(t, s, lim["v_max"], lim["a_max"], lim["j_max"], tau, V_lo=lim.get("v_min"))
    for got, want in zip((out.x, out.dx, out.ddx), twin):
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    if limits != "scalar":  # the bounds bind: the asymmetric ones are not a symmetric run in disguise
        assert (out.dx.min(axis=0) <= 0.99 * np.asarray(lim["v_min"])).any()


@pytest.mark.parametrize("tau", [None, 0.2])
def test_per_axis_limits_of_equal_values_are_the_scalar_limits_bitwise(tau):
    t, s = _twin_signal()
    scalar = SqrtShaper(v_max=2.0, a_max=3.0, j_max=12.0, ff_time_constant=tau)
    per_axis = SqrtShaper(v_max=(2.0,) * 3, v_min=(-2.0,) * 3, a_max=[3.0] * 3, j_max=np.full(3, 12.0),
                          ff_time_constant=tau)
    assert scalar.params().size == 4 and per_axis.params().size == 4 + 4 * 3  # the scalar vector is unchanged
    a, b = scalar.run(t, s), per_axis.run(t, s)
    for f in ("x", "dx", "ddx"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f))


def test_per_axis_stream_equals_batch_and_describes_its_limits():
    t, s = _twin_signal()
    est = SqrtShaper(**TWIN_LIMITS["per_axis"])
    batch = est.run(t, s)
    st = est.stream()
    rows = np.array([np.concatenate(st.update(y, t=tk)) for tk, y in zip(t, s)])
    np.testing.assert_array_equal(rows, np.hstack([batch.x, batch.dx, batch.ddx]))
    d = est.describe()
    assert d["v_max"] == (2.0, 1.5, 0.4) and d["v_min"] == (-2.0, -0.7, -0.25) and d["j_max"] == (12.0, 30.0, 4.0)
    assert "v_min" not in SqrtShaper(v_max=1.0, a_max=1.0, j_max=1.0).describe()  # the scalar description as before


@pytest.mark.parametrize("opts,match", [
    (dict(v_max=(1.0, -1.0), a_max=1.0, j_max=1.0), "v_max must be finite and > 0"),
    (dict(v_max=1.0, a_max=(1.0, np.inf), j_max=1.0), "a_max must be finite and > 0"),
    (dict(v_max=1.0, a_max=1.0, j_max=[[1.0]]), "j_max must be a number or one number per axis"),
    (dict(v_max=1.0, a_max=1.0, j_max=()), "j_max must be a number or one number per axis"),
    (dict(v_max=1.0, a_max=1.0, j_max=1.0, v_min=0.5), "v_min must be < 0"),
    (dict(v_max=1.0, a_max=1.0, j_max=1.0, v_min=(-1.0, np.nan)), "v_min must be finite and < 0"),
    (dict(v_max=(1.0, 2.0), a_max=(1.0, 1.0, 1.0), j_max=1.0), "per-axis limits have different lengths"),
])
def test_bad_per_axis_limits_are_refused(opts, match):
    from refshaper.errors import InputError

    with pytest.raises(InputError, match=match):
        SqrtShaper(**opts)


def test_a_signal_the_per_axis_limits_do_not_fit_is_refused_on_both_faces():
    from refshaper.errors import InputError

    est = SqrtShaper(v_max=(1.0, 2.0), a_max=1.0, j_max=1.0)
    with pytest.raises(InputError, match="v_max has 2 values for a signal with 3 axes"):
        est.run([0.0, 0.1], np.zeros((2, 3)))
    st = est.stream(dt=0.01)
    with pytest.raises(InputError, match="v_max has 2 values for a signal with 3 axes"):
        st.update([0.0, 0.0, 0.0])
    st.update([0.0, 0.0])  # the refused update changed nothing: the stream starts on this one
    assert st.n_axes == 2


# --- vertical limits: a climb and a descent --------------------------------------------------------------------
def vertical_case():
    """PX4-like multicopter limits (12 m/s horizontally, climb 3 m/s, descent 1.5 m/s on axis 2) and a 3-axis
    reference that climbs 40 m at 4 m/s, holds, then descends 40 m at 4 m/s, while it moves horizontally: the
    vertical bounds bind."""
    from refshaper import Limits

    lim = Limits(v_max=12.0, accel_max=3.0, jerk_max=4.0, v_up_max=3.0, v_down_max=1.5, vertical_axis=2)
    t = np.arange(0.0, 75.0, 0.01)
    z = 4.0 * (np.clip(t - 5.0, 0.0, 10.0) - np.clip(t - 35.0, 0.0, 10.0))
    return lim, t, np.column_stack([2.0 * t, 5.0 * np.sin(0.3 * t), z])


@pytest.mark.parametrize("ff", [0.1, None])
def test_vertical_limits_hold_on_a_descent_and_a_climb(ff):
    from refshaper.limits import exceedances

    lim, t, s = vertical_case()
    v_lo, v_hi, acc, jerk = lim.per_axis(3)
    out = SqrtShaper(v_max=v_hi, v_min=v_lo, a_max=acc, j_max=jerk, ff_time_constant=ff).run(t, s)
    assert exceedances(out.dx, v_hi, v_lo)[0] == 0  # within [v_lo, v_hi] per axis, to LIMIT_RTOL = 1e-9
    assert exceedances(out.ddx, acc)[0] == 0
    assert out.dx[:, 2].min() == pytest.approx(-1.5, rel=1e-3) and out.dx[:, 2].max() == pytest.approx(3.0, rel=1e-3)
    # told only the horizontal limit (what the comparison gave it before 0.2.0), it breaks the descent limit
    blind = SqrtShaper(v_max=12.0, a_max=3.0, j_max=4.0, ff_time_constant=ff).run(t, s)
    assert exceedances(blind.dx, v_hi, v_lo)[0] > 100


# --- Ruckig with an estimated target velocity ------------------------------------------------------------------
def test_ruckig_estimated_target_follows_a_ramp_that_rest_lags():
    pytest.importorskip("ruckig")
    from refshaper.methods.baselines import RuckigOnline

    t, s = _ramp(1.0, n=1500)
    lim = dict(v_max=3.0, a_max=4.0, j_max=20.0)
    rest = RuckigOnline(**lim).run(t, s)
    est = RuckigOnline(**lim, target="estimated", ff_time_constant=0.1).run(t, s)
    err_rest = np.abs(rest.x[-1] - s[-1]).max()
    err_est = np.abs(est.x[-1] - s[-1]).max()
    # the target at rest makes Ruckig stop and go 0.22 m behind the ramp; the estimated target velocity closes the gap
    assert err_rest > 0.2 and err_est < 0.1 * err_rest
    np.testing.assert_allclose(est.dx[-1], [1.0, -0.5], atol=2e-3)
    for out in (rest, est):
        assert np.abs(out.dx).max() <= 3.0 + 1e-9 and np.abs(out.ddx).max() <= 4.0 + 1e-9


def test_ruckig_estimated_target_survives_steps_and_counts_fallbacks():
    pytest.importorskip("ruckig")
    from refshaper.methods.baselines import RuckigOnline

    rng = np.random.default_rng(2)
    n = 600
    s = np.cumsum(rng.standard_normal((n, 2)), axis=0)
    s[::50] += 20.0  # steps the velocity estimate overshoots on
    est = RuckigOnline(v_max=2.0, a_max=3.0, j_max=10.0, target="estimated", ff_time_constant=0.05)
    stream = est.stream(dt=0.01)
    vmax = amax = 0.0
    for y in s:
        e = stream.update(y)
        vmax, amax = max(vmax, np.abs(e.dx).max()), max(amax, np.abs(e.ddx).max())
    assert vmax <= 2.0 + 1e-9 and amax <= 3.0 + 1e-9
    assert stream.fallbacks >= 0 and isinstance(stream.fallbacks, int)


def test_ruckig_bad_target_is_refused():
    pytest.importorskip("ruckig")
    from refshaper.methods.baselines import RuckigOnline
    from refshaper.errors import InputError

    with pytest.raises(InputError, match="target must be 'rest' or 'estimated'"):
        RuckigOnline(v_max=1.0, a_max=1.0, j_max=1.0, target="moving")


@pytest.mark.parametrize("target", ["rest", "estimated"])
def test_ruckig_vertical_limits_hold_on_a_descent_and_a_climb(target):
    pytest.importorskip("ruckig")
    from refshaper.methods.baselines import RuckigOnline
    from refshaper.limits import exceedances

    lim, t, s = vertical_case()
    v_lo, v_hi, acc, jerk = lim.per_axis(3)
    out = RuckigOnline(v_max=v_hi, v_min=v_lo, a_max=acc, j_max=jerk, target=target).run(t, s)
    assert exceedances(out.dx, v_hi, v_lo)[0] == 0  # within [v_lo, v_hi] per axis, to LIMIT_RTOL = 1e-9
    assert exceedances(out.ddx, acc)[0] == 0
    assert out.dx[:, 2].min() == pytest.approx(-1.5, rel=1e-6) and out.dx[:, 2].max() == pytest.approx(3.0, rel=1e-6)
    np.testing.assert_allclose(out.x[-1, 2], s[-1, 2], atol=1e-6)  # it gets there, at the vertical speeds
    blind = RuckigOnline(v_max=12.0, a_max=3.0, j_max=4.0, target=target).run(t, s)  # the horizontal limit only
    assert exceedances(blind.dx, v_hi, v_lo)[0] > 100
