"""First-order block low-pass filters (44) and (46).

The paper writes both as ``mu * dtau/dt = -tau + input`` and calls ``mu`` the filter *time constant*, but also
relates it to a cutoff frequency by ``mu = 1/omega_c``. The parameter is named explicitly here: give either
``time_constant`` (s) or ``cutoff`` (rad/s, ``time_constant = 1/cutoff``), never a bare "mu". Which reading of
the paper's "mu_1 = 10, mu_2 = 20" reproduces Table 2 is examined by ``refshaper reproduce``.

(46) is typeset with a second derivative of ``tau_2``, but the text treats it as a first-order block filter like
(44); it is implemented as first order.

Three faces on one kernel (:mod:`refshaper.methods.lowpass._filters_kernel`): :func:`lowpass` (batch, an array out),
:class:`LowPass` (streaming, an array out per sample) and :class:`FirstOrderLowPass` (the estimator contract,
``name = "lowpass"``, estimating ``x`` only). The held input is integrated over a sample interval exactly as the
chosen scheme would (``tau <- u + (tau - u) R(-h/T)`` per step, ``R`` the scheme's stability function, or ``exp``
for ``method="exact"``).
"""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType
from typing import ClassVar, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _filters_kernel as _kernel
from ..._validation import positive_finite, signal_2d, vector
from ...errors import InputError
from ...contract import KernelEstimator, KernelStream, intervals_of
from ...contract.integrators import check_stable, default_step, substeps

__all__ = ["FilterConstant", "FirstOrderLowPass", "LowPassStream", "LowPass", "lowpass", "FILTER_METHODS"]

FILTER_METHODS = ("exact", "euler", "rk4")
FilterMethod = Literal["exact", "euler", "rk4"]
_SCHEME = {"exact": _kernel.EXACT, "euler": _kernel.EULER, "rk4": _kernel.RK4}


@dataclass(frozen=True, init=False)
class FilterConstant:
    """The constant of a first-order low-pass filter, given as a time constant or as a cutoff frequency.

    Examples
    --------
    >>> FilterConstant(cutoff=10.0).time_constant
    0.1
    >>> FilterConstant(time_constant=0.1).cutoff
    10.0
    """

    #: Both are set once built, whichever was given (``cutoff = 1 / time_constant``).
    time_constant: float
    cutoff: float

    def __init__(self, time_constant: float | None = None, cutoff: float | None = None) -> None:
        if (time_constant is None) == (cutoff is None):
            raise InputError("give exactly one of time_constant (s) or cutoff (rad/s) for a low-pass filter")
        if time_constant is not None:
            T = positive_finite("time_constant", time_constant)
            object.__setattr__(self, "time_constant", T)
            object.__setattr__(self, "cutoff", 1.0 / T)
        else:
            w = positive_finite("cutoff", cutoff)
            object.__setattr__(self, "cutoff", w)
            object.__setattr__(self, "time_constant", 1.0 / w)


class FirstOrderLowPass(KernelEstimator):
    """The filter (44)/(46) under the estimator contract: ``x`` is the filtered signal, no derivatives.

    Parameters
    ----------
    constant : FilterConstant
    method : {"exact", "euler", "rk4"}
        How the held input is integrated over an interval (``exact``: the closed-form exponential).
    step : float, optional
        Largest integration step for ``euler``/``rk4`` (default as for the generator).
    tau0 : array_like, optional
        Initial state; default the first sample (no start-up transient). The paper's ``tau(0) = 0``: ``tau0=0``.
    """

    name = "lowpass"
    kernel: ClassVar[ModuleType] = _kernel
    outputs = (True, False, False)

    def __init__(self, constant: FilterConstant, *, method: FilterMethod = "exact", step: float | None = None,
                 tau0: ArrayLike | None = None) -> None:
        if not isinstance(constant, FilterConstant):
            raise InputError("constant must be a refshaper.FilterConstant (time constant or cutoff)")
        if method not in FILTER_METHODS:
            raise InputError(f"unknown filter method {method!r}: choose one of {list(FILTER_METHODS)}")
        self.constant = constant
        self.method = method
        self.step = None if method == "exact" else (default_step(method) if step is None else positive_finite("step", step))
        self.tau0 = None if tau0 is None else np.asarray(tau0, dtype=np.float64)

    @classmethod
    def example(cls) -> FirstOrderLowPass:
        return cls(FilterConstant(cutoff=10.0))

    def params(self) -> NDArray[np.float64]:
        return _kernel.PARAMS.pack(t=self.constant.time_constant, step=0.0 if self.step is None else self.step,
                                   scheme=_SCHEME[self.method])

    def initial_state(self, first: NDArray[np.float64]) -> NDArray[np.float64]:
        state = np.full((_kernel.N_STATE, first.shape[0]), np.nan)
        state[_kernel.TAU] = first if self.tau0 is None else vector("tau0", self.tau0, first.shape[0])
        return state

    def check_interval(self, interval: float) -> None:
        if self.step is not None:
            T = self.constant.time_constant
            check_stable(substeps(interval, self.step)[1], [-1.0 / T], self.method,
                         what=f"a low-pass filter with time constant {T:g} s")

    def describe(self) -> dict:
        return {"time_constant": self.constant.time_constant, "method": self.method}


def _check_method(method: str) -> None:
    if method not in FILTER_METHODS:
        raise InputError(f"unknown filter method {method!r}: choose one of {list(FILTER_METHODS)}")


def lowpass(signal: ArrayLike, dt: float, *, time_constant: float | None = None, cutoff: float | None = None,
            tau0: ArrayLike | None = None, method: FilterMethod = "exact", step: float | None = None) -> NDArray[np.float64]:
    """Filter a whole signal with ``T dtau/dt = -tau + signal``, eq. (44)/(46); input held between samples.

    Parameters
    ----------
    signal : array_like, shape (n_samples, n_axes) or (n_samples,)
    dt : float
        Sample period, s.
    time_constant, cutoff : float
        Exactly one: ``T`` in s, or ``omega_c = 1/T`` in rad/s.
    tau0 : array_like, optional
        Initial filter state. Default: the first sample (no start-up transient). The paper uses
        ``tau(0) = 0``; pass ``tau0=0`` to reproduce that.
    method : {"exact", "euler", "rk4"}
        How the held input is integrated over an interval (``exact``: the closed-form exponential).
    step : float, optional
        Integration step for ``euler``/``rk4`` (default as for the generator, at most ``dt``).

    Returns
    -------
    numpy.ndarray, shape (n_samples, n_axes)
        Row k is the filter state at ``t_k`` (before sample k acts).

    Examples
    --------
    >>> import numpy as np
    >>> y = lowpass(np.ones(1001), 1e-3, time_constant=0.1, tau0=0.0)
    >>> round(float(y[100, 0]), 4)        # 1 - exp(-1) after one time constant
    0.6321
    """
    c = FilterConstant(time_constant, cutoff)
    _check_method(method)
    dt = positive_finite("dt", dt)
    x = signal_2d("signal", signal)
    if method != "exact" and step is None:
        step = min(default_step(method), dt)
    est = FirstOrderLowPass(c, method=method, step=step, tau0=tau0)
    intervals = np.full(x.shape[0], dt)
    intervals[0] = 0.0
    y = est.run_checked(dt * np.arange(x.shape[0], dtype=np.float64), x, intervals).x
    assert y is not None  # the filter estimates x
    return y


class LowPassStream(KernelStream):
    """Streaming first-order low-pass filter (44)/(46): one :meth:`update` per sample; same kernel as :func:`lowpass`.

    ``update(sample, *, t=None)`` returns the filter output (an array, shape (n_axes,)) at the sample's time. Bad input,
    gaps and changes of ``dt``: the streaming rules of :class:`refshaper.contract.KernelStream`.

    Examples
    --------
    >>> f = LowPass(n_axes=1, dt=1e-3, cutoff=10.0, tau0=0.0)
    >>> out = [f.update([1.0]) for _ in range(101)]
    >>> round(float(out[-1][0]), 4)
    0.6321
    """

    def __init__(self, n_axes: int, *, dt: float | None = None, time_constant: float | None = None,
                 cutoff: float | None = None, tau0: ArrayLike | None = None, method: FilterMethod = "exact",
                 step: float | None = None) -> None:
        est = FirstOrderLowPass(FilterConstant(time_constant, cutoff), method=method, step=step, tau0=tau0)
        if tau0 is not None:
            vector("tau0", tau0, int(n_axes))
        super().__init__(est, dt=dt)
        if self.dt is None and est.step is not None:  # untimed intervals unknown: the largest step must be stable
            est.check_interval(est.step)
        self._n_axes = int(n_axes)

    @property
    def n_axes(self) -> int:
        return self._n_axes

    def update(self, sample: ArrayLike, *legacy, t: float | None = None):  # type: ignore[override]
        """Take the next sample; return the filter output at its time (held-input integration as in :func:`lowpass`)."""
        return super().update(sample, *legacy, t=t).x


#: The 0.2 name of :class:`LowPassStream` (a streaming face: the name now says so).
LowPass = LowPassStream


def run_lowpass(constant: FilterConstant, t: NDArray[np.float64], signal: NDArray[np.float64],
                intervals: NDArray[np.float64] | None = None, tau0: ArrayLike | None = None) -> NDArray[np.float64]:
    """The exact filter over validated samples at times ``t`` (a pre-filter's batch face)."""
    est = FirstOrderLowPass(constant, tau0=tau0)
    y = est.run_checked(t, signal, intervals_of(t) if intervals is None else intervals).x
    assert y is not None  # the filter estimates x
    return y
