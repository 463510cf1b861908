"""The paper's generator over many signals at once, in parallel over the machine's cores (:mod:`refshaper.contract.channels`).

A thin parallel caller of the generator's kernel: channel ``i`` of the result is bitwise what
:func:`refshaper.generate` returns for signal ``i``.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange
from numpy.typing import ArrayLike

from ..._validation import positive_finite
from ...contract.channels import channel_blocks, from_channels, per_channel, signals_3d, to_channels, uniform_intervals
from ...contract.series import Series
from . import _generator_kernel as _gen_kernel
from .gains import Gains
from .generator import DEFAULT_X2_0, Hold, Method, _SigmoidCore

__all__ = ["generate_many"]


@njit(cache=True, parallel=True)
def _generator_blocks(state, intervals, signal, p, out, bounds) -> None:
    """Block ``b`` is channels ``bounds[b]:bounds[b+1]`` of ``state`` (N, n_ch), ``signal`` (n, n_ch), ``out`` (3, n, n_ch)."""
    for b in prange(bounds.shape[0] - 1):
        lo, hi = bounds[b], bounds[b + 1]
        _gen_kernel.run(state[:, lo:hi], intervals, signal[:, lo:hi], p, out[:, :, lo:hi])



def generate_many(gains: Gains, chi: ArrayLike, dt: float, *, x1_0: ArrayLike | None = None,
                  x2_0: ArrayLike | None = None, method: Method = "euler", step: float | None = None,
                  hold: Hold = "linear", t0: float = 0.0, n_blocks: int | None = None) -> Series:
    """Run the generator (30)/(40) over many signals at once, in parallel over cores.

    Parameters
    ----------
    gains : Gains
    chi : array_like, shape (n_signals, n_samples, n_axes) or (n_signals, n_samples)
        One reference per signal, all sampled every ``dt``.
    dt, method, step, hold, t0 :
        As for :func:`refshaper.generate`.
    x1_0, x2_0 : array_like, optional
        Initial state, broadcast to (n_signals, n_axes); defaults as for :func:`refshaper.generate`.
    n_blocks : int, optional
        Number of channel blocks run in parallel (default: the number of numba threads).

    Returns
    -------
    Series
        With a channel axis: ``x1[i]`` etc. equal ``generate(gains, chi[i], dt, ...).x1`` bitwise.

    Examples
    --------
    >>> import numpy as np
    >>> from refshaper import Gains, generate
    >>> t = np.arange(0, 1, 1e-3)
    >>> chi = np.stack([np.sin(t), np.cos(t)])[:, :, None]          # 2 signals, 1 axis
    >>> out = generate_many(Gains(4, 4, 22, 10), chi, 1e-3)
    >>> bool(np.array_equal(out.x2[1], generate(Gains(4, 4, 22, 10), chi[1], 1e-3).x2))
    True
    """
    dt = positive_finite("dt", dt)
    a = signals_3d("chi", chi)
    n_sig, n, n_axes = a.shape
    core = _SigmoidCore(gains, method=method, step=step, hold=hold, dt=dt)
    x = to_channels(a)
    state = np.full((_gen_kernel.N_STATE, x.shape[1]), np.nan)
    state[_gen_kernel.X1] = x[0] if x1_0 is None else per_channel("x1_0", x1_0, None, n_sig, n_axes)
    state[_gen_kernel.X2] = per_channel("x2_0", x2_0, DEFAULT_X2_0, n_sig, n_axes)
    out = np.empty((3, n, x.shape[1]))
    _generator_blocks(state, uniform_intervals(n, dt), x, core.params(), out, channel_blocks(x.shape[1], n_blocks))
    return Series(t=float(t0) + dt * np.arange(n, dtype=np.float64), x=from_channels(out, 0, n_sig, n_axes), dx=from_channels(out, 1, n_sig, n_axes),
                  ddx=from_channels(out, 2, n_sig, n_axes), method=core.name, info=core.describe(), input=a)


def __getattr__(name: str):
    if name == "GeneratorBatch":  # the 0.1 name of the batch result (now a Series with a channel axis)
        import warnings

        warnings.warn("refshaper.batch.GeneratorBatch is deprecated since 0.2.0: use refshaper.Series",
                      DeprecationWarning, stacklevel=2)
        return Series
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
