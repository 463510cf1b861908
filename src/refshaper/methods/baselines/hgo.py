"""The paper's standard dynamic differentiator (12) with linear high-gain corrections.

Eq. (12) of Antipov, Kokunko, Krasnova and Utkin (Sensors 2022, 22(23), 9472) is an observer of the
canonical model (11) chi1' = chi2, chi2' = chi3, chi3' = chi4 (chi4 unknown)::

    z1' = z2 + v1,   z2' = z3 + v2,   z3' = v3,   v_i = l_i (chi_bar - z1).

With linear corrections this is the classic high-gain observer (Khalil and Praly, "High-gain observers
in nonlinear feedback control", IJRNC 24(6), 2014; refs. [6-8] of the paper): ``l_i = alpha_i / eps^i``
with ``s^3 + alpha_1 s^2 + alpha_2 s + alpha_3`` Hurwitz. We take ``eps = 1/omega`` and
``alpha = (3, 3, 1)`` by default, i.e. all three observer poles at ``-omega`` (``bandwidth``, rad/s), so
a single parameter sets the speed, as the paper describes ("controlled by just one parameter").

Discretisation: exact. Between samples the input is the straight line through the previous and the
new sample (first-order hold), and the linear ODE is solved exactly over the interval with the
exponential of the augmented matrix ``[[A - L C, L, 0], [0, 0, 1], [0, 0, 0]] * dt``. The result is
the continuous observer (12) driven by the piecewise-linear interpolation of the samples (checked
against ``scipy.integrate.solve_ivp`` in the tests), stable for any step and exact on polylines whose
corners fall on samples. Estimates: ``x = z1``, ``dx = z2``, ``ddx = z3``; the initial state is
``z1 = chi_bar(t0)``, ``z2 = z3 = 0``.
"""

from __future__ import annotations

from types import ModuleType
from typing import ClassVar

import numpy as np

from . import _hgo_kernel as _kernel
from ..._validation import positive_finite
from ...errors import InputError
from ...contract import KernelEstimator

__all__ = ["HighGainObserver"]


class HighGainObserver(KernelEstimator):
    """Linear high-gain dynamic differentiator (12): x, dx, ddx of a sampled signal.

    Parameters
    ----------
    bandwidth : float
        ``omega = 1/eps`` in rad/s; the gains are ``l_i = alpha_i omega^i``.
    coefficients : tuple of 3 floats
        ``(alpha_1, alpha_2, alpha_3)`` of a Hurwitz cubic; the default (3, 3, 1) puts the three
        observer poles at ``-omega``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 10.0, 0.01)
    >>> est = HighGainObserver(bandwidth=10.0).run(t, 2.0 * t)   # a ramp, speed 2
    >>> round(float(est.dx[-1, 0]), 9), round(float(est.ddx[-1, 0]), 9)
    (2.0, 0.0)
    """

    name = "hgo"
    kernel: ClassVar[ModuleType] = _kernel

    def __init__(self, *, bandwidth: float, coefficients: tuple[float, float, float] = (3.0, 3.0, 1.0)) -> None:
        self.bandwidth = positive_finite("bandwidth", bandwidth)
        try:
            a1, a2, a3 = (positive_finite(f"coefficients[{i}]", c) for i, c in enumerate(coefficients))
        except (TypeError, ValueError) as exc:
            if isinstance(exc, InputError):
                raise
            raise InputError("coefficients must be three positive numbers (alpha_1, alpha_2, alpha_3)") from None
        if not a1 * a2 > a3:  # Routh-Hurwitz for s^3 + a1 s^2 + a2 s + a3
            raise InputError(
                f"coefficients {coefficients} do not give a Hurwitz cubic: need alpha_1 alpha_2 > alpha_3"
            )
        self.coefficients = (a1, a2, a3)

    @classmethod
    def example(cls) -> HighGainObserver:
        return cls(bandwidth=5.0)

    def params(self) -> np.ndarray:
        w = self.bandwidth
        a1, a2, a3 = self.coefficients
        return _kernel.PARAMS.pack(l1=a1 * w, l2=a2 * w * w, l3=a3 * w**3)

    def describe(self) -> dict:
        return {"bandwidth": self.bandwidth, "coefficients": self.coefficients}
