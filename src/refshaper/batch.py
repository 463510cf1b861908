"""Many independent signals at once, in parallel over the machine's cores.

The batch functions here are thin parallel callers of the same kernels as the single-signal faces
(:mod:`refshaper._kernels`): no maths is repeated, so channel ``i`` of a batch result is bitwise what the
single-signal function returns for signal ``i``.

* :func:`generate_many` and :func:`lowpass_many` take ``signals`` of shape (n_signals, n_samples, n_axes).
  Every (signal, axis) pair is an independent *channel* (a column of the kernel's state); the channels are split
  into contiguous blocks, one per thread (numba ``prange``), and each block is advanced over the whole signal
  by the kernel's batch loop.
* :func:`simulate_many` runs the closed loop for several references (one per run, e.g. one per noise seed), one
  :func:`refshaper.simulate` call per thread at a time (its kernel releases the GIL).

The number of threads is numba's (``numba.set_num_threads``, or the ``NUMBA_NUM_THREADS`` environment variable);
by default all cores.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numba
import numpy as np
from numba import njit, prange
from numpy.typing import ArrayLike, NDArray

from ._kernels import first_order_filter as _flt_kernel
from ._kernels import sigmoid_generator as _gen_kernel
from ._validation import positive_finite
from .vehicles.closed_loop import simulate
from .errors import InputError
from .filters import FilterConstant, FirstOrderLowPass
from .gains import Gains
from .generator import DEFAULT_X2_0, Hold, Method, _SigmoidCore
from .integrators import default_step
from .series import Series

__all__ = ["generate_many", "lowpass_many", "simulate_many", "channel_blocks"]


@njit(cache=True, parallel=True)
def _generator_blocks(state, intervals, signal, p, out, bounds) -> None:
    """Block ``b`` is channels ``bounds[b]:bounds[b+1]`` of ``state`` (N, n_ch), ``signal`` (n, n_ch), ``out`` (3, n, n_ch)."""
    for b in prange(bounds.shape[0] - 1):
        lo, hi = bounds[b], bounds[b + 1]
        _gen_kernel.run(state[:, lo:hi], intervals, signal[:, lo:hi], p, out[:, :, lo:hi])


@njit(cache=True, parallel=True)
def _filter_blocks(state, intervals, signal, p, out, bounds) -> None:
    for b in prange(bounds.shape[0] - 1):
        lo, hi = bounds[b], bounds[b + 1]
        _flt_kernel.run(state[:, lo:hi], intervals, signal[:, lo:hi], p, out[:, :, lo:hi])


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


def _channels(a: NDArray[np.float64]) -> NDArray[np.float64]:
    """(n_signals, n, n_axes) -> (n, n_signals * n_axes), channel ``i * n_axes + j``."""
    return np.ascontiguousarray(a.transpose(1, 0, 2).reshape(a.shape[1], -1))


def _per_channel(name: str, value, default, n_signals: int, n_axes: int) -> NDArray[np.float64]:
    v = np.asarray(default if value is None else value, dtype=np.float64)
    try:
        v = np.broadcast_to(v, (n_signals, n_axes))
    except ValueError:
        raise InputError(f"{name} must broadcast to (n_signals, n_axes) = ({n_signals}, {n_axes}), got shape {v.shape}") from None
    if not np.all(np.isfinite(v)):
        raise InputError(f"{name} must be finite")
    return np.ascontiguousarray(v).reshape(-1)


def _back(out: NDArray[np.float64], i: int, n_sig: int, n_axes: int) -> NDArray[np.float64]:
    n = out.shape[1]
    return np.ascontiguousarray(out[i].reshape(n, n_sig, n_axes).transpose(1, 0, 2))


def _uniform(n: int, dt: float) -> NDArray[np.float64]:
    intervals = np.full(n, dt)
    intervals[0] = 0.0
    return intervals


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
    x = _channels(a)
    state = np.full((_gen_kernel.N_STATE, x.shape[1]), np.nan)
    state[_gen_kernel.X1] = x[0] if x1_0 is None else _per_channel("x1_0", x1_0, None, n_sig, n_axes)
    state[_gen_kernel.X2] = _per_channel("x2_0", x2_0, DEFAULT_X2_0, n_sig, n_axes)
    out = np.empty((3, n, x.shape[1]))
    _generator_blocks(state, _uniform(n, dt), x, core.params(), out, channel_blocks(x.shape[1], n_blocks))
    return Series(t=float(t0) + dt * np.arange(n, dtype=np.float64), x=_back(out, 0, n_sig, n_axes), dx=_back(out, 1, n_sig, n_axes),
                  ddx=_back(out, 2, n_sig, n_axes), method=core.name, info=core.describe(), input=a)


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
    x = _channels(a)
    state = est.initial_state(x[0])
    if tau0 is not None:
        state[_flt_kernel.TAU] = _per_channel("tau0", tau0, None, n_sig, n_axes)
    out = np.empty((3, n, x.shape[1]))
    _filter_blocks(state, _uniform(n, dt), x, est.params(), out, channel_blocks(x.shape[1], n_blocks))
    return _back(out, 0, n_sig, n_axes)


def simulate_many(chi: ArrayLike, dt: float, gains: Gains, *, chi_true: ArrayLike | None = None,
                  workers: int | None = None, **options) -> list:
    """:func:`refshaper.simulate` for several references at once (n_runs, n_samples, 3), in parallel.

    Each run is one :func:`refshaper.simulate` call; the calls run in ``workers`` threads (default: the number of
    numba threads), which overlap because the closed-loop kernel releases the GIL. Every keyword option of
    :func:`refshaper.simulate` applies to all runs. ``chi_true`` is one useful signal (n_samples, 3) shared by all
    runs, or one per run. Returns the list of :class:`refshaper.ClosedLoopResult`, equal bitwise to
    ``[simulate(chi[i], dt, gains, ...) for i]``. Memory: each run keeps its full time series; pass a few runs per
    call.
    """
    a = signals_3d("chi", chi, n_axes=3)
    truth = None
    if chi_true is not None:
        truth = np.asarray(chi_true, dtype=np.float64)
        if truth.ndim == 2 and truth.shape == a.shape[1:]:
            truth = np.broadcast_to(truth, a.shape)
        if truth.shape != a.shape:
            raise InputError(f"chi_true must have shape (n_samples, 3) or {a.shape}, got {truth.shape}")
    n_workers = numba.get_num_threads() if workers is None else max(1, int(workers))

    def one(i: int):
        return simulate(a[i], dt, gains, chi_true=None if truth is None else truth[i], **options)

    with ThreadPoolExecutor(max_workers=min(n_workers, a.shape[0])) as pool:
        return list(pool.map(one, range(a.shape[0])))


def __getattr__(name: str):
    if name == "GeneratorBatch":  # the 0.1 name of the batch result (now a Series with a channel axis)
        import warnings

        warnings.warn("refshaper.batch.GeneratorBatch is deprecated since 0.2.0: use refshaper.Series",
                      DeprecationWarning, stacklevel=2)
        return Series
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
