"""An ArduPilot-style shaper: square-root position and velocity controllers, feedforward, acceleration limit, jerk slew.

Source: the position shaping of ArduPilot's multicopter position controller (functions ``shape_pos_vel_accel``,
``shape_vel_accel``, ``shape_accel`` and ``sqrt_controller`` of ``libraries/AP_Math/control.cpp``, the cascade of
Copter 4.1-4.6, used by ``AC_PosControl::input_pos_xyz``), implemented here from its published description;
no ArduPilot code is used. Per axis and per sample of interval ``dt``:

1. the internal target moves on: ``p += v dt + a dt^2 / 2``, ``v += a dt``;
2. the position error ``e = s_k - p`` passes a square-root controller with gain ``k_p = J / (2 A)`` and second-order
   limit ``A / 2`` (linear within ``|e| <= (A/2) / k_p^2``, ``sqrt(2 (A/2) (|e| - (A/2) / (2 k_p^2)))`` beyond, and
   never more than ``|e| / dt``); the correction, clamped to ``+-V``, plus the velocity feedforward, clamped to
   ``+-V``, is the velocity target;
3. the velocity error passes a square-root controller with gain ``J / A`` and second-order limit ``J``; clamped to
   ``+-A`` it is the acceleration target;
4. the acceleration moves toward it by at most ``J dt`` (the jerk slew).

The feedforward is where an online shaper differs from ArduPilot's, which receives the planner's velocity: here
it is estimated from the samples, a backward difference low-passed with time constant ``ff_time_constant``
(``None``: no feedforward, the shaper chases the position alone, as ArduPilot does for a bare position target).

Estimates: ``x = p``, ``dx = v``, ``ddx = a``; the state starts at rest on the first sample. The jerk is bounded
by construction (``|da| <= J dt``), the acceleration by the clamps; the velocity is not guaranteed (the slew can
carry ``v`` past ``V`` while ``a`` comes down), which the comparison reports.
"""

from __future__ import annotations

from types import ModuleType
from typing import ClassVar

import numpy as np

from .._kernels import sqrt_controller as _kernel
from .._validation import positive_finite
from ..estimator import KernelEstimator

__all__ = ["SqrtShaper", "sqrt_controller"]


def sqrt_controller(error: float, p: float, d_max: float, dt: float = 0.0) -> float:
    """ArduPilot's square-root controller (module docstring), for one value.

    Examples
    --------
    >>> sqrt_controller(1.0, 1.0, 2.5)           # inside the linear zone 2.5 / 1^2
    1.0
    >>> round(sqrt_controller(10.0, 1.0, 2.5), 4)   # sqrt(2 * 2.5 * (10 - 1.25))
    6.6144
    """
    return float(_kernel.sqrt_controller(float(error), float(p), float(d_max), float(dt)))


class SqrtShaper(KernelEstimator):
    """ArduPilot-style position shaper (see the module docstring).

    Parameters
    ----------
    v_max, a_max, j_max : float
        Velocity, acceleration and jerk limits (the same on every axis).
    ff_time_constant : float, optional
        Time constant (s) of the low-pass filter on the sample-difference velocity feedforward; None for none.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 20.0, 0.01)
    >>> est = SqrtShaper(v_max=2.0, a_max=2.0, j_max=5.0).run(t, np.where(t > 0, 5.0, 0.0))
    >>> round(float(est.x[-1, 0]), 6), float(np.abs(np.diff(est.ddx[:, 0])).max()) <= 5.0 * 0.01 + 1e-12
    (5.0, True)
    """

    name = "sqrt_shaper"
    kernel: ClassVar[ModuleType] = _kernel

    def __init__(self, *, v_max: float, a_max: float, j_max: float, ff_time_constant: float | None = 0.1) -> None:
        self.v_max = positive_finite("v_max", v_max)
        self.a_max = positive_finite("a_max", a_max)
        self.j_max = positive_finite("j_max", j_max)
        self.ff_time_constant = None if ff_time_constant is None else positive_finite("ff_time_constant",
                                                                                        ff_time_constant)

    @classmethod
    def example(cls) -> SqrtShaper:
        return cls(v_max=5.0, a_max=3.0, j_max=4.0)

    def params(self) -> np.ndarray:
        return np.array([self.v_max, self.a_max, self.j_max, self.ff_time_constant or 0.0])

    def describe(self) -> dict:
        return {"v_max": self.v_max, "a_max": self.a_max, "j_max": self.j_max,
                "ff_time_constant": self.ff_time_constant}
