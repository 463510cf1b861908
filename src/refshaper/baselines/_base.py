"""Shared plumbing of the compiled baselines: one stream class, one batch wrapper.

Every compiled baseline is three module-level numba kernels over a per-axis state array
``state[n_axes, n_state]`` whose first three columns are the estimates ``x, dx, ddx``:

* ``init(state, y, params)``: set the state from the first sample ``y[n_axes]``;
* ``step(state, y, dt, params)``: advance the state over ``dt`` to the time of the new sample ``y``;
* ``run(t, signal, params, n_state) -> out[n_samples, n_axes, 3]``: the batch loop, calling ``init``
  once and ``step`` per sample.

The streaming face (:class:`KernelStream`) calls the very same ``init`` / ``step`` kernels once per
sample, so the two faces agree to the last bit; nothing of the maths is written twice.

The ten-line ``run`` loop does stand in every module, on purpose: numba's on-disk cache (``cache=True``)
does not serve a kernel that receives another jitted function as an argument, nor a closure made by a
factory (the cache misses on every new process), so one shared loop over a passed-in ``step`` would
recompile in every process. The loops differ only in the ``init``/``step`` they call.
"""

from __future__ import annotations

from typing import Callable, ClassVar

import numpy as np

from .._validation import vector
from ..errors import InputError
from ..estimator import Estimate, EstimateSeries, Estimator, Stream, as_samples

__all__ = ["KernelEstimator", "KernelStream"]


class KernelStream(Stream):
    """Streaming face of a :class:`KernelEstimator`: holds the state, calls the step kernel per sample."""

    def __init__(self, owner: "KernelEstimator") -> None:
        self._owner = owner
        self._params = owner.params()
        self._state: np.ndarray | None = None
        self._t = -np.inf

    def update(self, t: float, sample) -> Estimate:
        t = float(t)
        if not np.isfinite(t):
            raise InputError(f"sample time must be finite, got {t!r}")
        if not t > self._t:
            raise InputError(f"sample times must increase strictly: {t!r} after {self._t!r}")
        o = self._owner
        if self._state is None:
            y = np.atleast_1d(np.asarray(sample, dtype=np.float64)).reshape(-1)
            y = vector("sample", y, y.size)
            self._state = np.zeros((y.size, o.n_state))
            o._init_kernel(self._state, y, self._params)
        else:
            y = vector("sample", sample, self._state.shape[0])
            o._step_kernel(self._state, y, t - self._t, self._params)
        self._t = t
        s = self._state
        return Estimate(*(s[:, i].copy() if o.outputs[i] else None for i in range(3)))


class KernelEstimator(Estimator):
    """An :class:`~refshaper.estimator.Estimator` whose faces both call one set of numba kernels.

    Subclasses set ``n_state``, ``outputs`` (which of x, dx, ddx they estimate) and the three kernels
    ``_init_kernel``, ``_step_kernel``, ``_run_kernel`` (as ``staticmethod``), and implement
    :meth:`params` (the float64 parameter vector the kernels take).
    """

    n_state: ClassVar[int] = 3
    outputs: ClassVar[tuple[bool, bool, bool]] = (True, True, True)
    _init_kernel: ClassVar[Callable]
    _step_kernel: ClassVar[Callable]
    _run_kernel: ClassVar[Callable]

    def params(self) -> np.ndarray:  # pragma: no cover - abstract in spirit
        raise NotImplementedError

    def stream(self) -> Stream:
        return KernelStream(self)

    def run(self, t, signal) -> EstimateSeries:
        t, s = as_samples(t, signal)
        out = self._run_kernel(t, s, self.params(), self.n_state)
        cols = [np.ascontiguousarray(out[:, :, i]) if self.outputs[i] else None for i in range(3)]
        return EstimateSeries(t=t, x=cols[0], dx=cols[1], ddx=cols[2], method=self.name, info=self.describe())

    def describe(self) -> dict:
        """The options this estimator was built with (for result tables)."""
        return {}

    def __repr__(self) -> str:
        opts = ", ".join(f"{k}={v!r}" for k, v in self.describe().items())
        return f"{type(self).__name__}({opts})"
