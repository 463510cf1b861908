"""An ArduPilot-style shaper: square-root position and velocity controllers, feedforward, acceleration limit, jerk slew.

Source: the position shaping of ArduPilot's multicopter position controller (functions ``shape_pos_vel_accel``,
``shape_vel_accel``, ``shape_accel`` and ``sqrt_controller`` of ``libraries/AP_Math/control.cpp``, the cascade of
Copter 4.1-4.6, used by ``AC_PosControl::input_pos_xyz``), implemented here from its published description;
no ArduPilot code is used. Per axis and per sample of interval ``dt``:

1. the internal target moves on: ``p += v dt + a dt^2 / 2``, ``v += a dt``;
2. the position error ``e = s_k - p`` passes a square-root controller with gain ``k_p = J / (2 A)`` and second-order
   limit ``A / 2`` (linear within ``|e| <= (A/2) / k_p^2``, ``sqrt(2 (A/2) (|e| - (A/2) / (2 k_p^2)))`` beyond, and
   never more than ``|e| / dt``); the correction, clamped to ``+-V``, plus the velocity feedforward, clamped to
   ``+-V``, is the velocity target (``[V_lo, V]`` when the velocity bound is asymmetric, ``v_min = V_lo``);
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

from . import _sqrt_shaper_kernel as _kernel
from ..._validation import axis_limit, axis_limits_length, limit_per_axis, positive_finite
from ...contract import KernelEstimator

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
    v_max, a_max, j_max : float or sequence of float
        Velocity, acceleration and jerk limits: one value for every axis, or one value per axis.
    ff_time_constant : float, optional
        Time constant (s) of the low-pass filter on the sample-difference velocity feedforward; None for none.
    v_min : float or sequence of float, optional
        Lower velocity bound (< 0), one value or one per axis, for an asymmetric bound (a climb faster than the
        descent, say); default ``-v_max``.

    Notes
    -----
    The velocity clamps of step 2 (module docstring) use ``[v_min, v_max]`` of each axis, the acceleration clamp
    and the jerk slew ``a_max`` and ``j_max`` of each axis. A signal's number of axes must match the limits given
    per axis (:class:`~refshaper.errors.InputError` otherwise, on its first sample).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 20.0, 0.01)
    >>> est = SqrtShaper(v_max=2.0, a_max=2.0, j_max=5.0).run(t, np.where(t > 0, 5.0, 0.0))
    >>> round(float(est.x[-1, 0]), 6), float(np.abs(np.diff(est.ddx[:, 0])).max()) <= 5.0 * 0.01 + 1e-12
    (5.0, True)

    A climb at up to 3 m/s and a descent at up to 1.5 m/s on the third axis:

    >>> sh = SqrtShaper(v_max=(12.0, 12.0, 3.0), v_min=(-12.0, -12.0, -1.5), a_max=3.0, j_max=4.0)
    >>> down = sh.run(t, np.column_stack([0 * t, 0 * t, -4.0 * t]))
    >>> bool(down.dx[:, 2].min() >= -1.5)
    True
    """

    name = "sqrt_shaper"
    kernel: ClassVar[ModuleType] = _kernel

    def __init__(self, *, v_max: float | tuple[float, ...], a_max: float | tuple[float, ...],
                 j_max: float | tuple[float, ...], ff_time_constant: float | None = 0.1,
                 v_min: float | tuple[float, ...] | None = None) -> None:
        self.v_max = axis_limit("v_max", v_max)
        self.a_max = axis_limit("a_max", a_max)
        self.j_max = axis_limit("j_max", j_max)
        self.v_min = None if v_min is None else axis_limit("v_min", v_min, negative=True)
        #: Number of axes the limits are given for (None: the same limits on any number of axes).
        self.n_axes = axis_limits_length(v_max=self.v_max, a_max=self.a_max, j_max=self.j_max, v_min=self.v_min)
        self.ff_time_constant = None if ff_time_constant is None else positive_finite("ff_time_constant",
                                                                                        ff_time_constant)

    @classmethod
    def example(cls) -> SqrtShaper:
        return cls(v_max=5.0, a_max=3.0, j_max=4.0)

    def params(self) -> np.ndarray:
        """The kernel's parameter vector: ``VMAX, AMAX, JMAX, FF_TAU``, then the per-axis blocks ``v_hi, v_lo,
        a_max, j_max`` when a limit is given per axis or ``v_min`` is given (:mod:`refshaper.methods.baselines._sqrt_shaper_kernel`;
        the scalar slots are NaN for a limit given per axis)."""
        vmax, amax, jmax = (v if not isinstance(v, tuple) else np.nan for v in (self.v_max, self.a_max, self.j_max))
        p = _kernel.PARAMS.pack(vmax=vmax, amax=amax, jmax=jmax, ff_tau=self.ff_time_constant or 0.0)
        if self.n_axes is None and self.v_min is None:
            return p
        m = self.n_axes or 1
        v_hi = limit_per_axis("v_max", self.v_max, m)
        v_lo = -v_hi if self.v_min is None else limit_per_axis("v_min", self.v_min, m)
        blocks = (v_hi, v_lo, limit_per_axis("a_max", self.a_max, m), limit_per_axis("j_max", self.j_max, m))
        return np.concatenate([p, *blocks])

    def initial_state(self, first: np.ndarray) -> np.ndarray:
        if self.n_axes is not None and first.shape[0] != self.n_axes:  # the kernel reads m = n_axes values per block
            for name in ("v_max", "v_min", "a_max", "j_max"):
                limit_per_axis(name, getattr(self, name) or 1.0, first.shape[0])  # the first misfit says so
        return super().initial_state(first)

    def describe(self) -> dict:
        d = {"v_max": self.v_max, "a_max": self.a_max, "j_max": self.j_max, "ff_time_constant": self.ff_time_constant}
        if self.v_min is not None:
            d["v_min"] = self.v_min
        return d
