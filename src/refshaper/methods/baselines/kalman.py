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

from types import ModuleType
from typing import ClassVar

import numpy as np

from . import _kalman_kernel as _kernel
from ..._validation import positive_finite
from ...contract import KernelEstimator

__all__ = ["ConstantAccelerationKalman"]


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
    kernel: ClassVar[ModuleType] = _kernel

    def __init__(self, *, q: float, r: float, velocity_var0: float = 1.0, accel_var0: float = 1.0) -> None:
        self.q = positive_finite("q", q)
        self.r = positive_finite("r", r)
        self.velocity_var0 = positive_finite("velocity_var0", velocity_var0)
        self.accel_var0 = positive_finite("accel_var0", accel_var0)

    @classmethod
    def example(cls) -> ConstantAccelerationKalman:
        return cls(q=1.0, r=0.01)

    def params(self) -> np.ndarray:
        return _kernel.PARAMS.pack(q=self.q, r=self.r, var_v0=self.velocity_var0, var_a0=self.accel_var0)

    def describe(self) -> dict:
        return {"q": self.q, "r": self.r}
