"""The pre-filter wrapper: any estimator of the contract driven by the low-pass-filtered samples.

:class:`Prefiltered` passes the samples through the low-pass filter (44) (exact discretisation, started on the
first sample) before the wrapped estimator, as the paper's Experiment 2 does for the generator (45).
"""

from __future__ import annotations

from typing import Any

from numpy.typing import ArrayLike

from ..._validation import signal_2d, time_vector
from ...contract import (Estimate, Estimator, KernelStream, Stream, intervals_of, legacy_order)
from ...contract.series import Series
from ...errors import InputError
from .filters import FilterConstant, FirstOrderLowPass

__all__ = ["Prefiltered"]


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
    refused update changes nothing (the streaming rules of :class:`refshaper.contract.KernelStream`)."""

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
