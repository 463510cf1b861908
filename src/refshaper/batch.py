"""Many independent signals at once, in parallel over the machine's cores.

The batch functions here are thin parallel callers of the same step kernels as the single-signal faces
(:func:`refshaper.generator._update`, :func:`refshaper.filters._update`, :func:`refshaper.simulate`):
no maths is repeated, so channel ``i`` of a batch result is bitwise what the single-signal function returns
for signal ``i``.

* :func:`generate_many` and :func:`lowpass_many` take ``signals`` of shape (n_signals, n_samples, n_axes).
  Every (signal, axis) pair is an independent *channel*; the channels are split into contiguous blocks,
  one per thread (numba ``prange``), and each block is advanced over the whole signal by the step kernel.
* :func:`simulate_many` runs the closed loop for several references (one per run, e.g. one per noise
  seed), one :func:`refshaper.simulate` call per thread at a time (its kernel releases the GIL).

The number of threads is numba's (``numba.set_num_threads``, or the ``NUMBA_NUM_THREADS`` environment
variable); by default all cores.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from numba import njit, prange

from . import closed_loop as _cl
from . import filters as _flt
from . import generator as _gen
from ._validation import positive_finite
from .errors import InputError
from .gains import Gains
from .integrators import default_step, substeps

__all__ = ["generate_many", "GeneratorBatch", "lowpass_many", "simulate_many", "channel_blocks"]


# ----------------------------------------------------------------------------------------------------
# kernels: parallel loops around the single-signal step kernels
# ----------------------------------------------------------------------------------------------------
@njit(cache=True, parallel=True)
def _generate_blocks(state, chi, p, n_sub, h, method: int, out, bounds) -> None:
    """``state`` (3, n_ch), ``chi`` (n, n_ch), ``out`` (n, 3, n_ch); block ``b`` is channels ``bounds[b]:bounds[b+1]``."""
    for b in prange(bounds.shape[0] - 1):
        lo, hi = bounds[b], bounds[b + 1]
        st = state[:, lo:hi]
        held = chi[0, lo:hi].copy()
        for k in range(chi.shape[0]):
            _gen._update(st, held, chi[k, lo:hi], p, n_sub[k], h[k], method, out[k, :, lo:hi])


@njit(cache=True, parallel=True)
def _lowpass_blocks(tau, x, decay, n_sub, out, bounds) -> None:
    """``tau`` (n_ch,), ``x`` and ``out`` (n, n_ch)."""
    for b in prange(bounds.shape[0] - 1):
        lo, hi = bounds[b], bounds[b + 1]
        t = tau[lo:hi]
        held = x[0, lo:hi].copy()
        for k in range(x.shape[0]):
            _flt._update(t, held, x[k, lo:hi], decay[k], n_sub[k], out[k, lo:hi])


def channel_blocks(n_channels: int, n_blocks: int | None = None) -> np.ndarray:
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


def _signals_3d(name: str, values, n_axes: int | None = None) -> np.ndarray:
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


def _channels(a: np.ndarray) -> np.ndarray:
    """(n_signals, n, n_axes) -> (n, n_signals * n_axes), channel ``i * n_axes + j``."""
    return np.ascontiguousarray(a.transpose(1, 0, 2).reshape(a.shape[1], -1))


def _per_channel(name: str, value, default, n_signals: int, n_axes: int) -> np.ndarray:
    v = np.asarray(default if value is None else value, dtype=np.float64)
    try:
        v = np.broadcast_to(v, (n_signals, n_axes))
    except ValueError:
        raise InputError(f"{name} must broadcast to (n_signals, n_axes) = ({n_signals}, {n_axes}), got shape {v.shape}") from None
    if not np.all(np.isfinite(v)):
        raise InputError(f"{name} must be finite")
    return np.ascontiguousarray(v).reshape(-1)


# ----------------------------------------------------------------------------------------------------
# generator
# ----------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class GeneratorBatch:
    """Output of :func:`generate_many`: arrays of shape (n_signals, n_samples, n_axes)."""

    t: np.ndarray
    x1: np.ndarray
    x2: np.ndarray
    dx2: np.ndarray
    gains: Gains
    method: str
    step: float


def generate_many(gains: Gains, chi, dt: float, *, x1_0=None, x2_0=None, method: str = "euler",
                  step: float | None = None, hold: str = "linear", t0: float = 0.0,
                  n_blocks: int | None = None) -> GeneratorBatch:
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
    GeneratorBatch
        ``x1[i]`` etc. equal ``generate(gains, chi[i], dt, ...).x1`` bitwise.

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
    if not isinstance(gains, Gains):
        raise InputError(f"gains must be a refshaper.Gains, got {type(gains).__name__}")
    dt = positive_finite("dt", dt)
    a = _signals_3d("chi", chi)
    n_sig, n, n_axes = a.shape
    step = _gen._resolve_step(gains, method, step, dt)
    x = _channels(a)
    n_ch = x.shape[1]
    state = np.full((3, n_ch), np.nan)
    state[0] = x[0] if x1_0 is None else _per_channel("x1_0", x1_0, None, n_sig, n_axes)
    state[1] = _per_channel("x2_0", x2_0, _gen.DEFAULT_X2_0, n_sig, n_axes)
    n_sub, h = _gen.plan_intervals(np.full(n, dt), step)
    out = np.empty((n, 3, n_ch))
    code = _gen.kernel_code(method, hold)
    _generate_blocks(state, x, gains.as_array(), n_sub, h, code, out, channel_blocks(n_ch, n_blocks))
    back = lambda i: np.ascontiguousarray(out[:, i, :].reshape(n, n_sig, n_axes).transpose(1, 0, 2))  # noqa: E731
    return GeneratorBatch(t=float(t0) + dt * np.arange(n), x1=back(0), x2=back(1), dx2=back(2), gains=gains,
                          method=method, step=step)


# ----------------------------------------------------------------------------------------------------
# filters
# ----------------------------------------------------------------------------------------------------
def lowpass_many(signals, dt: float, *, time_constant: float | None = None, cutoff: float | None = None,
                 tau0=None, method: str = "exact", step: float | None = None, n_blocks: int | None = None) -> np.ndarray:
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
    c = _flt.FilterConstant(time_constant, cutoff)
    dt = positive_finite("dt", dt)
    a = _signals_3d("signals", signals)
    n_sig, n, n_axes = a.shape
    if method not in _flt.FILTER_METHODS:
        raise InputError(f"unknown filter method {method!r}: choose one of {list(_flt.FILTER_METHODS)}")
    step = dt if method == "exact" else (min(default_step(method), dt) if step is None else positive_finite("step", step))
    n_step, hh = substeps(dt, step)
    _flt._check_method(method, c.time_constant, hh)
    x = _channels(a)
    tau = x[0].copy() if tau0 is None else _per_channel("tau0", tau0, None, n_sig, n_axes).copy()
    decay = np.full(n, _flt._decay(hh, c.time_constant, method))
    n_sub = np.full(n, n_step, dtype=np.int64)
    n_sub[0] = 0
    out = np.empty((n, x.shape[1]))
    _lowpass_blocks(tau, x, decay, n_sub, out, channel_blocks(x.shape[1], n_blocks))
    return np.ascontiguousarray(out.reshape(n, n_sig, n_axes).transpose(1, 0, 2))


# ----------------------------------------------------------------------------------------------------
# closed loop
# ----------------------------------------------------------------------------------------------------
def simulate_many(chi, dt: float, gains: Gains, *, chi_true=None, workers: int | None = None, **options) -> list:
    """:func:`refshaper.simulate` for several references at once (n_runs, n_samples, 3), in parallel.

    Each run is one :func:`refshaper.simulate` call; the calls run in ``workers`` threads (default: the
    number of numba threads), which overlap because the closed-loop kernel releases the GIL. Every
    keyword option of :func:`refshaper.simulate` applies to all runs. ``chi_true`` is one useful signal
    (n_samples, 3) shared by all runs, or one per run. Returns the list of
    :class:`refshaper.ClosedLoopResult`, equal bitwise to ``[simulate(chi[i], dt, gains, ...) for i]``.
    Memory: each run keeps its full time series; pass a few runs per call.
    """
    from concurrent.futures import ThreadPoolExecutor

    a = _signals_3d("chi", chi, n_axes=3)
    truth = None
    if chi_true is not None:
        truth = np.asarray(chi_true, dtype=np.float64)
        if truth.ndim == 2 and truth.shape == a.shape[1:]:
            truth = np.broadcast_to(truth, a.shape)
        if truth.shape != a.shape:
            raise InputError(f"chi_true must have shape (n_samples, 3) or {a.shape}, got {truth.shape}")
    n_workers = numba.get_num_threads() if workers is None else max(1, int(workers))

    def one(i: int):
        return _cl.simulate(a[i], dt, gains, chi_true=None if truth is None else truth[i], **options)

    with ThreadPoolExecutor(max_workers=min(n_workers, a.shape[0])) as pool:
        return list(pool.map(one, range(a.shape[0])))
