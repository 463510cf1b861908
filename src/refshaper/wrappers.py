"""Composable wrappers that add a pre-filter or a NaN policy to any estimator of the contract.

* :class:`Prefiltered` passes the samples through the low-pass filter (44) (exact discretisation, started on the
  first sample) before the wrapped estimator, as the paper's Experiment 2 does for the generator (45).
* :class:`NanHold` implements ``nan_policy="hold"``: a non-finite value takes its axis' last valid value, in the
  streaming face (per update) and in the batch face (a forward fill), so both still agree sample for sample.

Wrappers are estimators themselves: ``NanHold(Prefiltered(SigmoidGenerator(gains), FilterConstant(cutoff=10)))``
holds NaN before the filter, as :class:`refshaper.SigmoidGenerator` does with ``prefilter=`` and
``nan_policy="hold"``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ._validation import sample_vector, signal_2d, time_vector
from .errors import InputError
from .estimator import (Estimate, Estimator, KernelEstimator, KernelStream, Stream, check_finite, check_out,
                        fill_nonfinite, forward_fill, intervals_of, legacy_order)
from .filters import FilterConstant, FirstOrderLowPass
from .series import Series

__all__ = ["Prefiltered", "NanHold"]


class Prefiltered(Estimator):
    """``inner`` driven by the low-pass-filtered samples (44): ``T dtau/dt = -tau + sample``, exact, ``tau(0) = s_0``.

    The estimates are the inner estimator's, of the filtered signal (the input is not kept).
    """

    def __init__(self, inner: Estimator, prefilter: FilterConstant) -> None:
        if not isinstance(inner, Estimator):
            raise InputError(f"Prefiltered wraps an estimator, got {type(inner).__name__}")
        if not isinstance(prefilter, FilterConstant):
            raise InputError("prefilter must be a refshaper.FilterConstant (time constant or cutoff)")
        self.inner = inner
        self.prefilter = prefilter
        self._filter = FirstOrderLowPass(prefilter)
        self.name = inner.name
        self.outputs = inner.outputs

    def describe(self) -> dict[str, Any]:
        return {**self.inner.describe(), "prefilter_time_constant": self.prefilter.time_constant}

    def stream(self, *, dt: float | None = None) -> Stream:
        return _PrefilteredStream(self._filter.stream(dt=dt), self.inner.stream(dt=dt))

    def run(self, t: ArrayLike, signal: ArrayLike) -> Series:
        s = signal_2d("signal", signal)
        t = time_vector("t", t, s.shape[0])
        filtered = self._filter.run_checked(t, s, intervals_of(t)).x
        assert filtered is not None  # the filter estimates x
        inner = self.inner.run(t, filtered)
        return Series(t=inner.t, x=inner.x, dx=inner.dx, ddx=inner.ddx, method=self.name, info=self.describe(),
                      dddx=inner.dddx)


class _PrefilteredStream(Stream):
    """The filter's stream, then the inner one; an update the inner stream refuses is undone in the filter, so that a
    refused update changes nothing (the streaming rules of :class:`refshaper.estimator.KernelStream`)."""

    def __init__(self, filt: KernelStream, inner: Stream) -> None:
        self._filter = filt
        self._inner = inner

    @property
    def dt(self) -> float | None:
        """Nominal sample period of untimed updates (the filter's and the inner stream's)."""
        return self._filter.dt

    @dt.setter
    def dt(self, value: float) -> None:
        old = self._filter.dt
        self._filter.dt = value
        try:
            self._inner.dt = value
        except BaseException:
            if old is not None:
                self._filter.dt = old
            raise

    def update(self, sample: ArrayLike, *legacy, t: float | None = None) -> Estimate:
        if legacy:
            sample, t = legacy_order(sample, legacy, t)
        before = self._filter._snapshot()
        filtered = self._filter.update(sample, t=t).x
        assert filtered is not None  # the filter estimates x
        try:
            return self._inner.update(filtered, t=t)
        except BaseException:
            self._filter._restore(before)
            raise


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
