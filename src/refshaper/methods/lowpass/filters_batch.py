"""The low-pass filter over many signals at once, in parallel over the machine's cores (:mod:`refshaper.contract.channels`).

A thin parallel caller of the filter's kernel: channel ``i`` of the result is bitwise what :func:`refshaper.lowpass`
returns for signal ``i``.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange
from numpy.typing import ArrayLike, NDArray

from ..._validation import positive_finite
from ...contract.channels import channel_blocks, from_channels, per_channel, signals_3d, to_channels, uniform_intervals
from ...contract.integrators import default_step
from . import _filters_kernel as _flt_kernel
from .filters import FilterConstant, FirstOrderLowPass

__all__ = ["lowpass_many"]


@njit(cache=True, parallel=True)
def _filter_blocks(state, intervals, signal, p, out, bounds) -> None:
    for b in prange(bounds.shape[0] - 1):
        lo, hi = bounds[b], bounds[b + 1]
        _flt_kernel.run(state[:, lo:hi], intervals, signal[:, lo:hi], p, out[:, :, lo:hi])


def lowpass_many(signals: ArrayLike, dt: float, *, time_constant: float | None = None, cutoff: float | None = None,
                 tau0: ArrayLike | None = None, method: str = "exact", step: float | None = None,
                 n_blocks: int | None = None) -> NDArray[np.float64]:
    """:func:`refshaper.lowpass` over many signals (n_signals, n_samples, n_axes), in parallel; same shape out.

    ``tau0`` broadcasts to (n_signals, n_axes); default the first sample of each channel.

    Examples
    --------
    >>> import numpy as np
    >>> from refshaper import lowpass
    >>> x = np.random.default_rng(0).normal(size=(4, 100, 2))
    >>> y = lowpass_many(x, 1e-3, cutoff=10.0)
    >>> bool(np.array_equal(y[3], lowpass(x[3], 1e-3, cutoff=10.0)))
    True
    """
    c = FilterConstant(time_constant, cutoff)
    dt = positive_finite("dt", dt)
    a = signals_3d("signals", signals)
    n_sig, n, n_axes = a.shape
    if method != "exact" and step is None:
        step = min(default_step(method), dt)
    est = FirstOrderLowPass(c, method=method, step=step)  # type: ignore[arg-type]
    est.check_interval(dt)
    x = to_channels(a)
    state = est.initial_state(x[0])
    if tau0 is not None:
        state[_flt_kernel.TAU] = per_channel("tau0", tau0, None, n_sig, n_axes)
    out = np.empty((3, n, x.shape[1]))
    _filter_blocks(state, uniform_intervals(n, dt), x, est.params(), out, channel_blocks(x.shape[1], n_blocks))
    return from_channels(out, 0, n_sig, n_axes)
