"""A constant-acceleration Kalman filter, one independent filter per axis.

Model (the textbook "white-noise jerk" or Wiener-process-acceleration model; Y. Bar-Shalom,
X. R. Li, T. Kirubarajan, *Estimation with Applications to Tracking and Navigation*, Wiley 2001,
Section 6.2.3)::

    state (p, v, a),  F(dt) = [[1, dt, dt^2/2], [0, 1, dt], [0, 0, 1]],
    Q(dt) = q [[dt^5/20, dt^4/8, dt^3/6], [dt^4/8, dt^3/3, dt^2/2], [dt^3/6, dt^2/2, dt]],
    measurement y = p + noise,  R = r,

with ``q`` the power spectral density of the jerk (m^2/s^5) and ``r`` the measurement variance (m^2).
Each sample is one predict over ``dt = t_k - t_{k-1}`` and one update with the sample at ``t_k``;
the estimate at ``t_k`` is the filtered (a posteriori) state. The covariance update is the Joseph
form. The filter is started from the first sample: ``(p, v, a) = (y0, 0, 0)``,
``P0 = diag(r, velocity_var0, accel_var0)``. Our own code, checked against ``filterpy``'s
``KalmanFilter`` with ``Q_continuous_white_noise`` in the tests.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .._validation import positive_finite
from ._base import KernelEstimator

__all__ = ["ConstantAccelerationKalman"]


@njit(cache=True)
def _init(state, y, p):
    r, var_v0, var_a0 = p[1], p[2], p[3]
    for j in range(state.shape[0]):
        state[j, 0] = y[j]
        state[j, 1] = 0.0
        state[j, 2] = 0.0
        for i in range(9):
            state[j, 3 + i] = 0.0
        state[j, 3] = r
        state[j, 7] = var_v0
        state[j, 11] = var_a0


@njit(cache=True)
def _step(state, y, dt, p):
    q, r = p[0], p[1]
    f = np.eye(3)
    f[0, 1] = dt
    f[0, 2] = 0.5 * dt * dt
    f[1, 2] = dt
    d2 = dt * dt
    d3 = d2 * dt
    qm = np.empty((3, 3))
    qm[0, 0] = q * d3 * d2 / 20.0
    qm[0, 1] = qm[1, 0] = q * d2 * d2 / 8.0
    qm[0, 2] = qm[2, 0] = q * d3 / 6.0
    qm[1, 1] = q * d3 / 3.0
    qm[1, 2] = qm[2, 1] = q * d2 / 2.0
    qm[2, 2] = q * dt
    x = np.empty(3)
    cov = np.empty((3, 3))
    for j in range(state.shape[0]):
        for i in range(3):
            x[i] = state[j, i]
            for k in range(3):
                cov[i, k] = state[j, 3 + 3 * i + k]
        x = f @ x
        cov = f @ cov @ f.T + qm
        s = cov[0, 0] + r
        gain = cov[:, 0] / s
        innov = y[j] - x[0]
        x = x + gain * innov
        ikh = np.eye(3)
        ikh[:, 0] -= gain
        cov = ikh @ cov @ ikh.T + r * np.outer(gain, gain)
        for i in range(3):
            state[j, i] = x[i]
            for k in range(3):
                state[j, 3 + 3 * i + k] = cov[i, k]


@njit(cache=True)
def _run(t, signal, p, n_state):
    n, m = signal.shape
    out = np.empty((n, m, 3))
    state = np.zeros((m, n_state))
    _init(state, signal[0], p)
    out[0] = state[:, :3]
    for k in range(1, n):
        _step(state, signal[k], t[k] - t[k - 1], p)
        out[k] = state[:, :3]
    return out


class ConstantAccelerationKalman(KernelEstimator):
    """Constant-acceleration (white-jerk) Kalman filter per axis.

    Parameters
    ----------
    q : float
        Power spectral density of the jerk, m^2/s^5 (the process noise).
    r : float
        Measurement noise variance, m^2.
    velocity_var0, accel_var0 : float
        Initial variances of the velocity and acceleration (the filter starts at rest).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 20.0, 0.01)
    >>> est = ConstantAccelerationKalman(q=1e-3, r=1e-4).run(t, 0.25 * t**2)   # the model is exact
    >>> abs(float(est.ddx[-1, 0]) - 0.5) < 1e-3
    True
    """

    name = "kalman"
    n_state = 12
    _init_kernel = staticmethod(_init)
    _step_kernel = staticmethod(_step)
    _run_kernel = staticmethod(_run)

    def __init__(self, *, q: float, r: float, velocity_var0: float = 1.0, accel_var0: float = 1.0) -> None:
        self.q = positive_finite("q", q)
        self.r = positive_finite("r", r)
        self.velocity_var0 = positive_finite("velocity_var0", velocity_var0)
        self.accel_var0 = positive_finite("accel_var0", accel_var0)

    def params(self) -> np.ndarray:
        return np.array([self.q, self.r, self.velocity_var0, self.accel_var0])

    def describe(self) -> dict:
        return {"q": self.q, "r": self.r}
