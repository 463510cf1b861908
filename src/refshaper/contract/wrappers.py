"""A composable wrapper that gives the NaN policy to any estimator of the contract.

* :class:`NanHold` implements ``nan_policy="hold"``: a non-finite value takes its axis' last valid value, in the
  streaming face (per update) and in the batch face (a forward fill), so both still agree sample for sample.

Wrappers are estimators themselves: ``NanHold(Prefiltered(SigmoidGenerator(gains), FilterConstant(cutoff=10)))``
holds NaN before the filter (:class:`refshaper.methods.lowpass.prefiltered.Prefiltered`), as
:class:`refshaper.SigmoidGenerator` does with ``prefilter=`` and ``nan_policy="hold"``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._validation import sample_vector
from ..errors import InputError
from .estimator import Estimator, KernelEstimator
from .nan_policy import check_finite, fill_nonfinite, forward_fill
from .series import Estimate, Series
from .stream import Stream, check_out, legacy_order

__all__ = ["NanHold"]


class NanHold(Estimator):
    """``inner`` with ``nan_policy="hold"``: each non-finite value takes its axis' last valid value.

    The first sample must be finite (there is nothing to hold). The streaming face counts the updates that held
    something in ``held_count`` and flags the last in ``last_held``.
    """

    def __init__(self, inner: Estimator) -> None:
        if not isinstance(inner, Estimator):
            raise InputError(f"NanHold wraps an estimator, got {type(inner).__name__}")
        self.inner = inner
        self.name = inner.name
        self.outputs = inner.outputs

    def describe(self) -> dict[str, Any]:
        return {**self.inner.describe(), "nan_policy": "hold"}

    def stream(self, *, dt: float | None = None) -> Stream:
        if isinstance(self.inner, KernelEstimator):  # the compiled stream has the policy built in (same rule)
            return self.inner.stream(dt=dt, nan_policy="hold")
        return _NanHoldStream(self.inner.stream(dt=dt))

    def run(self, t: ArrayLike, signal: ArrayLike) -> Series:
        try:
            a = np.array(signal, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError("signal must be a numeric array of shape (n_samples, n_axes)") from None
        if a.ndim == 1:
            a = a[:, None]
        if a.ndim != 2 or a.shape[0] == 0:
            return self.inner.run(t, a)  # the inner estimator names the shape error
        filled, rows = forward_fill(a)
        res = self.inner.run(t, filled)
        return Series(t=res.t, x=res.x, dx=res.dx, ddx=res.ddx, method=res.method,
                      info={**res.info, "held": rows}, dddx=res.dddx, input=res.input)


class _NanHoldStream(Stream):
    """``nan_policy="hold"`` around any stream: the held sample is fed to it, and the counters change only when it
    accepts the update."""

    def __init__(self, inner: Stream) -> None:
        self._inner = inner
        self._last: np.ndarray | None = None
        self.last_held = False
        self.held_count = 0

    @property
    def dt(self) -> float | None:
        """Nominal sample period of untimed updates (the inner stream's)."""
        return self._inner.dt

    @dt.setter
    def dt(self, value: float) -> None:
        self._inner.dt = value

    def update(self, sample: ArrayLike, *legacy, t: float | None = None) -> Estimate:
        if legacy:
            sample, t = legacy_order(sample, legacy, t)
        s = sample_vector("sample", sample, None if self._last is None else self._last.size)
        check_finite(s, 0 if self._last is None else 1, "hold")
        held = fill_nonfinite(s, self._last)
        out = self._inner.update(s, t=t)
        self.last_held = held
        self.held_count += held
        self._last = s
        return out

    def update_into(self, sample, out, *, t=None) -> None:
        e = self.update(sample, t=t)
        assert self._last is not None  # set by the accepted update
        check_out(out, (3, self._last.size))
        for i, v in enumerate(e):
            out[i] = np.nan if v is None else v
