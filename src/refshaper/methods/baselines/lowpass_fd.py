"""A first-order low-pass filter followed by backward finite differences.

What many engineers do first: filter the samples with ``tau y' = -y + u`` and difference the
filtered signal. The filter is discretised exactly for an input held at the new sample over the
interval (``y_k = y_{k-1} + alpha (u_k - y_{k-1})``, ``alpha = 1 - exp(-dt/tau)``, the standard
exponential smoother); the derivatives are first-order backward differences
``dx_k = (y_k - y_{k-1}) / dt_k`` and ``ddx_k = (dx_k - dx_{k-1}) / dt_k`` (see e.g. the "filter then
differentiate" schemes reviewed in the paper's refs. [2], [4]). The filter starts at the first
sample with zero derivatives. For a ramp of slope c sampled every h the steady state is exact
in slope (``dx = c``, ``ddx = 0``) with the lag ``c h (1 - alpha) / alpha`` in position (tested).
"""

from __future__ import annotations

from types import ModuleType
from typing import ClassVar

import numpy as np

from . import _lowpass_fd_kernel as _kernel
from ..._validation import positive_finite
from ...contract import KernelEstimator

__all__ = ["LowPassFiniteDifference"]


class LowPassFiniteDifference(KernelEstimator):
    """First-order low-pass filter (time constant ``tau``) and backward differences.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 5.0, 0.01)
    >>> est = LowPassFiniteDifference(tau=0.1).run(t, 3.0 * t)
    >>> abs(float(est.dx[-1, 0]) - 3.0) < 1e-9, abs(float(est.ddx[-1, 0])) < 1e-6
    (True, True)
    """

    name = "lowpass_fd"
    kernel: ClassVar[ModuleType] = _kernel

    def __init__(self, *, tau: float) -> None:
        self.tau = positive_finite("tau", tau)

    @classmethod
    def example(cls) -> LowPassFiniteDifference:
        return cls(tau=0.1)

    def params(self) -> np.ndarray:
        return _kernel.PARAMS.pack(tau=self.tau)

    def describe(self) -> dict:
        return {"tau": self.tau}
