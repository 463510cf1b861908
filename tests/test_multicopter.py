"""The point-mass multicopter (refshaper.vehicles.multicopter): closed forms of its linear loop, its tilt and thrust limits,
drag, and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from refshaper import Limits, track
from refshaper.errors import InputError, StabilityError
from refshaper.vehicles.multicopter import PX4_GAINS, MulticopterModel, fly as simulate


def _ref(x, dt=0.01):
    x = np.asarray(x, dtype=float)
    dx = np.gradient(x, dt, axis=0)
    return x, dx, np.gradient(dx, dt, axis=0)


def test_hover_is_an_equilibrium():
    x = np.tile([1.0, 10.0, -2.0], (500, 1))
    res = simulate((x, 0 * x, 0 * x), 0.01)
    assert res.deviation.max() < 1e-12
    assert res.thrust_g == pytest.approx(1.0) and res.tilt_deg.max() < 1e-9


def test_a_small_offset_decays_as_the_linear_loop_says():
    # no lag, no limit reached: per axis e'' + kv e' + kv kp e = 0 (the cascade's closed loop), from e(0) = e0, e'(0) = 0
    model = MulticopterModel(response_time=0.0)
    dt, n = 0.01, 800
    x = np.zeros((n, 3))
    res = simulate((x, 0 * x, 0 * x), dt, model, position0=[0.3, -0.2, 0.1], step=1e-4)
    t = res.t
    for j, e0 in enumerate((0.3, -0.2, 0.1)):
        kp, kv = model.kp[j], model.kv[j]
        r1, r2 = np.roots([1.0, kv, kv * kp])
        if np.iscomplex(r1):  # e0 e^(sigma t) (cos w t - sigma/w sin w t)
            sigma, w = r1.real, abs(r1.imag)
            e = e0 * np.exp(sigma * t) * (np.cos(w * t) - sigma / w * np.sin(w * t))
        else:
            r1, r2 = r1.real, r2.real
            e = e0 * (r2 * np.exp(r1 * t) - r1 * np.exp(r2 * t)) / (r2 - r1) if r1 != r2 else e0 * (1 - r1 * t) * np.exp(r1 * t)
        assert np.abs(res.position[:, j] - e).max() < 1e-6


def test_the_px4_gains_and_their_poles():
    m = MulticopterModel()
    assert (m.kp, m.kv) == (PX4_GAINS["kp"], PX4_GAINS["kv"])
    assert np.all(m.eigenvalues().real < 0)  # with the 0.15 s response lag too


def test_a_reference_within_the_limits_is_flown_closely_and_without_the_lag_exactly():
    t = np.arange(0.0, 15.0, 0.01)
    target = np.column_stack([np.minimum(t, 8.0), np.minimum(0.5 * t, 3.0), -np.minimum(t, 4.0)])
    ref = track(Limits(5.0, 3.0, 4.0), target, dt=0.01)
    lagged = simulate(ref, 0.01)
    assert lagged.effort()["max_deviation_m"] < 0.3 and not lagged.limited.any()
    exact = simulate(ref, 0.01, MulticopterModel(response_time=0.0, drag=0.4))  # drag is compensated
    assert exact.deviation.max() < 1e-3


def test_tilt_and_thrust_limits_shape_the_command_vertical_first():
    # a 20 m step sideways: the controller asks for far more than 30 degrees of tilt
    n = 2000
    x = np.tile([20.0, 0.0, 0.0], (n, 1))
    res = simulate((x, 0 * x, 0 * x), 0.01, MulticopterModel(tilt_max=30.0, response_time=0.0),
                   position0=[0.0, 0.0, 0.0])
    assert res.limited[:50].all()
    assert res.tilt_deg.max() == pytest.approx(30.0, abs=1e-9)
    assert np.all(res.thrust[:, 1] >= 0.24 * 9.8 - 1e-9)  # the vertical thrust holds the weight: altitude kept
    assert np.abs(res.position[:, 1]).max() < 1e-9
    assert res.position[-1, 0] == pytest.approx(20.0, abs=0.05)
    # a climb asking for more than the largest thrust: held at thrust_max
    x = np.tile([0.0, 30.0, 0.0], (n, 1))
    res = simulate((x, 0 * x, 0 * x), 0.01, MulticopterModel(thrust_max=1.5, response_time=0.0), position0=[0, 0, 0])
    assert res.thrust_g.max() == pytest.approx(1.5, rel=1e-12) and res.limited[:10].all()


def test_bad_input():
    with pytest.raises(InputError, match="below 90"):
        MulticopterModel(tilt_max=95.0)
    with pytest.raises(InputError, match="bracket the weight"):
        MulticopterModel(thrust_max=0.9)
    with pytest.raises(InputError, match="> 0 on every axis"):
        MulticopterModel(kp=(1.0, -1.0, 1.0))
    x = np.zeros((10, 3))
    with pytest.raises(InputError, match="non-finite"):
        simulate((x + math.nan, x, x), 0.01)
    with pytest.raises(InputError, match="x, dx and ddx"):
        simulate((x, x, None), 0.01)
    with pytest.raises(StabilityError, match="too large"):
        simulate((x, x, x), 0.5, MulticopterModel(response_time=0.01), step=0.5, method="euler")
