"""The channels of the parallel batch faces: many independent signals as the columns of one kernel state.

Every (signal, axis) pair of a batch of shape (n_signals, n_samples, n_axes) is an independent *channel* (a column
of the kernel's state); the channels are split into contiguous blocks, one per thread (numba ``prange``), and each
block is advanced over the whole signal by the kernel's batch loop. The batch faces are
:func:`refshaper.methods.generator.generator_batch.generate_many`,
:func:`refshaper.methods.lowpass.filters_batch.lowpass_many` and :func:`refshaper.closed_loop.simulate_many`
(``refshaper.batch`` of 0.2 still imports them all, with a deprecation warning). No maths is repeated, so channel
``i`` of a batch result is bitwise what the single-signal function returns for signal ``i``.

The number of threads is numba's (``numba.set_num_threads``, or the ``NUMBA_NUM_THREADS`` environment variable);
by default all cores.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError

__all__ = ["channel_blocks", "signals_3d", "to_channels", "per_channel", "from_channels", "uniform_intervals"]


def channel_blocks(n_channels: int, n_blocks: int | None = None) -> NDArray[np.int64]:
    """Bounds of ``n_blocks`` contiguous, nearly equal channel blocks (default: one per numba thread).

    Examples
    --------
    >>> channel_blocks(10, 3).tolist()
    [0, 3, 6, 10]
    """
    if n_blocks is None:
        n_blocks = numba.get_num_threads()
    n_blocks = max(1, min(int(n_blocks), int(n_channels)))
    return (np.arange(n_blocks + 1, dtype=np.int64) * n_channels) // n_blocks


def signals_3d(name: str, values: ArrayLike, n_axes: int | None = None) -> NDArray[np.float64]:
    """``values`` as a finite float64 array (n_signals, n_samples, n_axes); a 2-D array is one axis per signal."""
    try:
        a = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a numeric array of shape (n_signals, n_samples, n_axes)") from None
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or 0 in a.shape:
        raise InputError(f"{name} must have shape (n_signals, n_samples, n_axes), got shape {a.shape}")
    if n_axes is not None and a.shape[2] != n_axes:
        raise InputError(f"{name} has {a.shape[2]} axes, expected {n_axes}")
    if not np.all(np.isfinite(a)):
        i, k, j = np.argwhere(~np.isfinite(a))[0]
        raise InputError(f"{name} has a non-finite value at signal {i}, sample {k}, axis {j}")
    return a


def to_channels(a: NDArray[np.float64]) -> NDArray[np.float64]:
    """(n_signals, n, n_axes) -> (n, n_signals * n_axes), channel ``i * n_axes + j``."""
    return np.ascontiguousarray(a.transpose(1, 0, 2).reshape(a.shape[1], -1))


def per_channel(name: str, value, default, n_signals: int, n_axes: int) -> NDArray[np.float64]:
    v = np.asarray(default if value is None else value, dtype=np.float64)
    try:
        v = np.broadcast_to(v, (n_signals, n_axes))
    except ValueError:
        raise InputError(f"{name} must broadcast to (n_signals, n_axes) = ({n_signals}, {n_axes}), got shape {v.shape}") from None
    if not np.all(np.isfinite(v)):
        raise InputError(f"{name} must be finite")
    return np.ascontiguousarray(v).reshape(-1)


def from_channels(out: NDArray[np.float64], i: int, n_sig: int, n_axes: int) -> NDArray[np.float64]:
    n = out.shape[1]
    return np.ascontiguousarray(out[i].reshape(n, n_sig, n_axes).transpose(1, 0, 2))


def uniform_intervals(n: int, dt: float) -> NDArray[np.float64]:
    intervals = np.full(n, dt)
    intervals[0] = 0.0
    return intervals
