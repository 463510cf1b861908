"""Han's tracking differentiator, the discrete ``fhan`` form used in active disturbance rejection control.

Source: J. Han, "From PID to active disturbance rejection control", IEEE Trans. Industrial
Electronics 56(3), 900-906, 2009, eqs. (14)-(15): the discrete second-order tracking differentiator::

    fh = fhan(x1(k) - v(k), x2(k), r, h0),
    x1(k+1) = x1(k) + h x2(k),
    x2(k+1) = x2(k) + h fh,

with ``h`` the sample period, ``r`` the "speed factor" (the largest acceleration the tracker may use)
and ``h0 >= h`` the "filtering factor", and the time-optimal synthesis function, written without
branches as in that paper::

    d = r h0^2,  a0 = h0 x2,  y = x1 + a0,  a1 = sqrt(d (d + 8 |y|)),
    a2 = a0 + sign(y) (a1 - d) / 2,  sy = (sign(y + d) - sign(y - d)) / 2,
    a = (a0 + y - a2) sy + a2,  sa = (sign(a + d) - sign(a - d)) / 2,
    fhan = -r (a / d - sign(a)) sa - r sign(a).

``fhan`` is the time-optimal (bang-bang, ``|fhan| <= r``) control of the double integrator of the
discrete system, so the tracker reaches the moving input v in minimum time with acceleration bounded
by ``r``; ``h0 > h`` smooths the switching and filters noise.

Use in the estimator contract: at each sample ``v(k)`` the step above is applied with
``h = t_k - t_{k-1}`` and the updated ``x1, x2`` are returned at ``t_k``, as an ADRC loop uses them
in the same control cycle. ``x = x1``, ``dx = x2``, and ``ddx = fh`` (the acceleration just applied,
bounded by ``r``): the TD has no second derivative of its own; fhan is the natural one (it is what
x2 integrates). Initial state ``x1 = v(t0)``, ``x2 = 0``, ``fh = 0``.
"""

from __future__ import annotations

from types import ModuleType
from typing import ClassVar

import numpy as np

from . import _han_td_kernel as _kernel
from ..._validation import positive_finite
from ...errors import InputError
from ...contract import KernelEstimator

__all__ = ["HanTrackingDifferentiator", "fhan"]


def fhan(x1: float, x2: float, r: float, h0: float) -> float:
    """Han's time-optimal synthesis function ``fhan(x1, x2, r, h0)`` (scalar), see the module docstring.

    Examples
    --------
    >>> fhan(1.0, 0.0, 2.0, 0.01)       # far from the origin: full braking, -r
    -2.0
    >>> fhan(-1.0, 0.0, 2.0, 0.01)      # and full acceleration the other way
    2.0
    """
    return float(_kernel.fhan(float(x1), float(x2), positive_finite("r", r), positive_finite("h0", h0)))


class HanTrackingDifferentiator(KernelEstimator):
    """Han's discrete tracking differentiator (fhan form).

    Parameters
    ----------
    r : float
        Speed factor: the bound on the tracker's acceleration (m/s^2 for positions in m).
    h0 : float, optional
        Filtering factor in seconds. Give either ``h0`` or ``h0_ratio``.
    h0_ratio : float, optional
        Filtering factor as a multiple of the current sample period (``h0 = h0_ratio * h``, >= 1);
        the default, 1, is Han's plain tracker ``h0 = h``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 10.0, 0.01)
    >>> step = np.where(t > 0.0, 1.0, 0.0)                      # a unit step after the first sample
    >>> est = HanTrackingDifferentiator(r=5.0).run(t, step)
    >>> abs(float(est.x[-1, 0]) - 1.0) < 1e-9, float(abs(est.ddx[:, 0]).max()) <= 5.0
    (True, True)
    """

    name = "han_td"
    kernel: ClassVar[ModuleType] = _kernel

    def __init__(self, *, r: float, h0: float | None = None, h0_ratio: float | None = None) -> None:
        self.r = positive_finite("r", r)
        if h0 is not None and h0_ratio is not None:
            raise InputError("give either h0 (seconds) or h0_ratio (multiple of the sample period), not both")
        self.h0 = None if h0 is None else positive_finite("h0", h0)
        self.h0_ratio = 1.0 if h0_ratio is None else positive_finite("h0_ratio", h0_ratio)

    @classmethod
    def example(cls) -> HanTrackingDifferentiator:
        return cls(r=5.0)

    def params(self) -> np.ndarray:
        return _kernel.PARAMS.pack(r=self.r, h0_ratio=self.h0_ratio, h0_abs=0.0 if self.h0 is None else self.h0)

    def describe(self) -> dict:
        return {"r": self.r, "h0": self.h0} if self.h0 is not None else {"r": self.r, "h0_ratio": self.h0_ratio}
