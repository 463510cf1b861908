"""First-order block low-pass filters (44) and (46).

The paper writes both as ``mu * dtau/dt = -tau + input`` and calls ``mu`` the filter *time constant*,
but also relates it to a cutoff frequency by ``mu = 1/omega_c``. The parameter is named explicitly here:
give either ``time_constant`` (s) or ``cutoff`` (rad/s, ``time_constant = 1/cutoff``), never a bare "mu".
Which reading of the paper's "mu_1 = 10, mu_2 = 20" reproduces Table 2 is examined in ``docs/`` and by
``refshaper reproduce`` (both readings are run).

(46) is typeset with a second derivative of ``tau_2``, but the text treats it as a first-order block filter
like (44); it is implemented as first order.

Two faces, one kernel: :func:`lowpass` (batch) and :class:`LowPass` (streaming) both call
:func:`_update`. With the input held over a sample interval, the filter's linear ODE is advanced exactly
as the chosen scheme would (``tau <- u + (tau - u) R(-h/T)`` per step, ``R`` the scheme's stability
function, or ``exp`` for ``method="exact"``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ._validation import positive_finite, sample_vector, signal_2d, vector
from .errors import InputError
from .integrators import check_stable, default_step, elapsed, stability_function, substeps

__all__ = ["FilterConstant", "LowPass", "lowpass", "FILTER_METHODS"]

FILTER_METHODS = ("exact", "euler", "rk4")


@dataclass(frozen=True)
class FilterConstant:
    """The constant of a first-order low-pass filter, given as a time constant or as a cutoff frequency.

    Examples
    --------
    >>> FilterConstant(cutoff=10.0).time_constant
    0.1
    >>> FilterConstant(time_constant=0.1).cutoff
    10.0
    """

    time_constant: float | None = None
    cutoff: float | None = None

    def __post_init__(self) -> None:
        if (self.time_constant is None) == (self.cutoff is None):
            raise InputError("give exactly one of time_constant (s) or cutoff (rad/s) for a low-pass filter")
        if self.time_constant is not None:
            T = positive_finite("time_constant", self.time_constant)
            object.__setattr__(self, "time_constant", T)
            object.__setattr__(self, "cutoff", 1.0 / T)
        else:
            w = positive_finite("cutoff", self.cutoff)
            object.__setattr__(self, "cutoff", w)
            object.__setattr__(self, "time_constant", 1.0 / w)


def _decay(h: float, T: float, method: str) -> float:
    if method == "exact":
        return math.exp(-h / T)
    return float(stability_function(-h / T, method).real)


@njit(cache=True, _nrt=False)  # allocates nothing: no reference counting of its array arguments
def _update(tau, held, sample, decay: float, n_sub: int, out) -> None:
    """Advance ``tau`` over ``n_sub`` steps with ``held`` held (``tau <- u + (tau - u) decay``), output at ``sample``."""
    d = decay**n_sub
    for j in range(tau.shape[0]):
        u = held[j]
        tau[j] = u + (tau[j] - u) * d
        out[j] = tau[j]
        held[j] = sample[j]


@njit(cache=True)
def _run(tau, signal, decay, n_sub, out) -> None:
    _loop(tau, signal[0].copy(), signal, decay, n_sub, out)


@njit(cache=True, _nrt=False)
def _loop(tau, held, signal, decay, n_sub, out) -> None:
    """The sample loop of :func:`_run`, without reference counting (no atomics per row view)."""
    for k in range(signal.shape[0]):
        _update(tau, held, signal[k], decay[k], n_sub[k], out[k])


def _check_method(method: str, T: float, step: float) -> None:
    if method not in FILTER_METHODS:
        raise InputError(f"unknown filter method {method!r}: choose one of {list(FILTER_METHODS)}")
    if method != "exact":
        check_stable(step, [-1.0 / T], method, what=f"a low-pass filter with time constant {T:g} s")


def lowpass(signal, dt: float, *, time_constant: float | None = None, cutoff: float | None = None,
            tau0=None, method: str = "exact", step: float | None = None) -> np.ndarray:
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
        Integration step for ``euler``/``rk4`` (default as for the generator).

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
    if method not in FILTER_METHODS:
        raise InputError(f"unknown filter method {method!r}: choose one of {list(FILTER_METHODS)}")
    dt = positive_finite("dt", dt)
    x = signal_2d("signal", signal)
    n, n_axes = x.shape
    step = dt if method == "exact" else (min(default_step(method), dt) if step is None else positive_finite("step", step))
    n_step, h = substeps(dt, step)
    _check_method(method, c.time_constant, h)
    tau = x[0].copy() if tau0 is None else vector("tau0", tau0, n_axes)
    decay = np.full(n, _decay(h, c.time_constant, method))
    n_sub = np.full(n, n_step, dtype=np.int64)
    n_sub[0] = 0
    out = np.empty((n, n_axes))
    _run(tau, x, decay, n_sub, out)
    return out


class LowPass:
    """Streaming first-order low-pass filter (44)/(46): one :meth:`update` per sample; same kernel as :func:`lowpass`.

    Examples
    --------
    >>> f = LowPass(n_axes=1, dt=1e-3, cutoff=10.0, tau0=0.0)
    >>> out = [f.update([1.0]) for _ in range(101)]
    >>> round(float(out[-1][0]), 4)
    0.6321
    """

    def __init__(self, n_axes: int, *, dt: float | None = None, time_constant: float | None = None,
                 cutoff: float | None = None, tau0=None, method: str = "exact", step: float | None = None) -> None:
        self.constant = FilterConstant(time_constant, cutoff)
        if method not in FILTER_METHODS:
            raise InputError(f"unknown filter method {method!r}: choose one of {list(FILTER_METHODS)}")
        self.method = method
        self.dt = None if dt is None else positive_finite("dt", dt)
        self.step = None if method == "exact" else (default_step(method) if step is None else positive_finite("step", step))
        #: Largest integration step checked for stability so far (updates with t may need a longer one).
        self._h_checked = None if self.step is None else (self.step if self.dt is None else substeps(self.dt, self.step)[1])
        if self.step is not None:
            _check_method(method, self.constant.time_constant, self._h_checked)
        self._tau = None if tau0 is None else vector("tau0", tau0, n_axes)
        self._n_axes = int(n_axes)
        self._held = np.zeros(self._n_axes)
        self._out = np.empty(self._n_axes)
        self._t: float | None = None
        self._n = 0

    def _plan(self, interval: float) -> tuple[int, float]:
        if self.method == "exact":
            return 1, math.exp(-interval / self.constant.time_constant)
        n, h = substeps(interval, self.step)
        if h > self._h_checked:
            _check_method(self.method, self.constant.time_constant, h)
            self._h_checked = h
        return n, _decay(h, self.constant.time_constant, self.method)

    def update(self, sample, *, t: float | None = None) -> np.ndarray:
        """Take the next sample; return the filter output at its time (held-input integration as in :func:`lowpass`)."""
        s = vector("sample", sample_vector("sample", sample, self._n_axes), self._n_axes)
        if self._tau is None:
            self._tau = s.copy()
        interval = elapsed(t, self._t, self._n, self.dt, what="LowPass")
        n_sub, decay = (0, 1.0) if interval is None else self._plan(interval)
        self._n += 1
        if t is not None:
            self._t = float(t)
        _update(self._tau, self._held, s, decay, n_sub, self._out)
        return self._out.copy()
