"""The GCV smoothing spline of the comparison's truth (``refshaper._kernels.smoothing_spline``): a closed form, the
kernel against a dense naive twin written from Green and Silverman's equations, and against scipy's own
``make_smoothing_spline`` (the same spline at the same parameter; a GCV choice that agrees)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.interpolate import make_smoothing_spline

from refshaper._kernels import smoothing_spline as S


def _times(n, seed=0):
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.uniform(0.5, 1.5, n)) * 0.01


def _naive(t, y, lam):
    """Dense Reinsch form: Q, R as printed (Green and Silverman 1994, section 2.1), g, and the GCV score."""
    n = t.size
    h = np.diff(t)
    Q = np.zeros((n, n - 2))
    R = np.zeros((n - 2, n - 2))
    for j in range(1, n - 1):
        Q[j - 1, j - 1], Q[j, j - 1], Q[j + 1, j - 1] = 1 / h[j - 1], -1 / h[j - 1] - 1 / h[j], 1 / h[j]
        R[j - 1, j - 1] = (h[j - 1] + h[j]) / 3
        if j < n - 2:
            R[j - 1, j] = R[j, j - 1] = h[j] / 6
    gamma = np.linalg.solve(R + lam * Q.T @ Q, Q.T @ y)
    g = y - lam * Q @ gamma
    A = np.eye(n) - lam * Q @ np.linalg.solve(R + lam * Q.T @ Q, Q.T)
    v = n * np.sum((y - g) ** 2) / (n - np.trace(A)) ** 2
    return g, np.concatenate([[0.0], gamma, [0.0]]), math.log(v)


@pytest.mark.parametrize("lam", [1e-7, 1e-4, 1e-1])
def test_kernel_against_the_dense_twin(lam):
    t = _times(60)
    y = np.sin(3 * t) + 0.01 * np.random.default_rng(1).standard_normal(t.size)
    g_ref, gamma_ref, v_ref = _naive(t, y, lam)
    gamma, g, work = np.empty(t.size), np.empty(t.size), np.empty((9, t.size - 2))
    v = S.gcv(t, y, math.log(lam), gamma, g, work)
    assert np.allclose(g, g_ref, rtol=0, atol=1e-9) and np.allclose(gamma, gamma_ref, rtol=1e-7, atol=1e-7)
    assert v == pytest.approx(v_ref, abs=1e-8)


def test_a_straight_line_is_its_own_smoothing_spline():
    t = _times(200)
    x, dx, ddx, _ = S.smooth(t, 2.0 - 3.0 * t)
    assert np.allclose(x, 2.0 - 3.0 * t, atol=1e-9) and np.allclose(dx, -3.0, atol=1e-7)
    assert np.abs(ddx).max() < 1e-6


def test_scipys_spline_at_the_same_parameter_and_a_gcv_choice_that_agrees():
    t = _times(800, seed=2)
    y = 5 * np.sin(0.7 * t) + np.cos(2.1 * t) + 0.02 * np.random.default_rng(3).standard_normal(t.size)
    x, dx, ddx, lam = S.smooth(t, y)
    same = make_smoothing_spline(t, y, lam=lam)
    assert np.abs(x - same(t)).max() < 1e-8 * np.ptp(x)
    assert np.abs(dx - same.derivative(1)(t)).max() < 1e-7 * np.ptp(dx)
    assert np.abs(ddx - same.derivative(2)(t)).max() < 1e-6 * np.ptp(ddx)
    own = make_smoothing_spline(t, y)  # scipy's own GCV search
    assert np.abs(x - own(t)).max() < 1e-3 * np.ptp(x)
    assert np.abs(dx - own.derivative(1)(t)).max() < 1e-2 * np.ptp(dx)
