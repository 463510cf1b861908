"""One contract for every estimator and generator: the sigmoid generator, the tracking generator, the filters and
every baseline.

An estimator turns samples ``(t_k, s_k)`` of a signal with any number of axes into estimates of the signal and of
its derivatives. It has two faces that agree sample for sample:

* the **streaming** face: ``stream = est.stream(dt=...)``, then ``stream.update(s_k)`` once per sample (or
  ``stream.update(s_k, t=t_k)`` for irregular sample times), returning an :class:`Estimate` ``(x, dx, ddx)``
  *at* that sample; ``stream.update_into(s_k, out)`` writes the same into the rows of a caller's ``(3, n_axes)``
  float64 array with no allocation. The first update initialises the state from its sample.
* the **batch** face: ``est.run(t, signal)`` returns a :class:`~refshaper.contract.series.Series` whose row ``k`` is what
  the ``k``-th update returns.

A method with no estimate of some order returns ``None`` there (NaN rows in ``update_into``). Experiments loop over
estimators with no special cases; :mod:`refshaper.methods` is the registry of them, and the contract test runs
over every entry. Compiled methods derive from :class:`KernelEstimator`, whose two faces call the same kernel of
:mod:`refshaper._kernels` (bitwise equal results). Composable wrappers (:mod:`refshaper.contract.wrappers`) add a
pre-filter or a NaN policy to any estimator.

``Stream.update(t, sample)``, the argument order of version 0.1, still works for this release and warns.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from types import ModuleType
from typing import Any, ClassVar, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import signal_2d, time_vector
from .nan_policy import NanPolicy
from .series import Series
from .stream import KernelStream, Stream

__all__ = ["Estimator", "KernelEstimator", "as_samples", "intervals_of"]


class Estimator(ABC):
    """An estimator with a streaming and a batch face (see the module docstring).

    Subclasses are configured at construction (keyword-only options, validated there) and hold no per-signal
    state: :meth:`stream` creates a fresh state each time.
    """

    #: Short name used in result tables and in the registry (``generator``, ``tracker``, ``levant``, ...); a class
    #: attribute of a method, an instance attribute of a wrapper (the wrapped estimator's).
    name: str = ""
    #: Which of ``(x, dx, ddx)`` the method estimates (set as ``name`` is).
    outputs: tuple[bool, bool, bool] = (True, True, True)

    @abstractmethod
    def stream(self, *, dt: float | None = None) -> Stream:
        """A fresh streaming state; ``dt`` is the nominal sample period of untimed updates."""

    def run(self, t: ArrayLike, signal: ArrayLike) -> Series:
        """Batch face: feed every sample to a fresh stream and stack the estimates.

        Parameters
        ----------
        t : array_like, shape (n_samples,)
            Strictly increasing sample times.
        signal : array_like, shape (n_samples, n_axes) or (n_samples,)
            The samples.
        """
        t, signal = as_samples(t, signal)
        st = self.stream()
        rows = [st.update(sk, t=float(tk)) for tk, sk in zip(t, signal)]
        # a method estimates the same orders at every sample: a row is None in one estimate only if in all of them
        stack = lambda i: None if rows[0][i] is None else np.vstack([cast(NDArray[np.float64], r[i]) for r in rows])
        return Series(t=t, x=stack(0), dx=stack(1), ddx=stack(2), method=self.name, info=self.describe())

    def describe(self) -> dict[str, Any]:
        """The options this estimator was built with (for result tables)."""
        return {}

    @classmethod
    def example(cls) -> Estimator:
        """An instance with typical parameters for a signal in metres sampled at 100 Hz (tests, docs)."""
        raise NotImplementedError(f"{cls.__name__} does not provide an example instance")

    def __repr__(self) -> str:
        opts = ", ".join(f"{k}={v!r}" for k, v in self.describe().items())
        return f"{type(self).__name__}({opts})"


def as_samples(t: ArrayLike, signal: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Validate a batch input: ``t`` strictly increasing and finite, ``signal`` (n_samples, n_axes) finite."""
    s = signal_2d("signal", signal)
    return time_vector("t", t, s.shape[0]), s


def intervals_of(t: NDArray[np.float64]) -> NDArray[np.float64]:
    """The interval each sample closes (``t[k] - t[k-1]``; 0 for the first), as a kernel's ``run`` takes them."""
    out = np.zeros(t.shape[0])
    out[1:] = np.diff(t)
    return out


class KernelEstimator(Estimator):
    """An :class:`Estimator` whose two faces call one kernel module of :mod:`refshaper._kernels`.

    Subclasses set ``kernel`` (the module: ``N_STATE``, ``init``, ``step``, ``run``, ``stream``), ``name`` and
    ``outputs``, and implement :meth:`params` (the kernel's float64 parameter vector). They may override
    :meth:`initial_state` (to preset rows the kernel keeps, such as an initial speed) and :meth:`check_interval`
    (to refuse a sample interval the scheme cannot integrate stably).
    """

    kernel: ClassVar[ModuleType]

    def params(self) -> NDArray[np.float64]:  # pragma: no cover - abstract in spirit
        raise NotImplementedError

    def initial_state(self, first: NDArray[np.float64]) -> NDArray[np.float64]:
        """The state array before ``init`` on the first sample (presets set here; the rest NaN)."""
        return np.full((self.kernel.N_STATE, first.shape[0]), np.nan)

    def check_interval(self, interval: float) -> None:
        """Raise if a sample interval this long cannot be integrated (default: any interval is fine)."""

    def stream(self, *, dt: float | None = None, nan_policy: NanPolicy = "raise") -> KernelStream:
        return KernelStream(self, dt=dt, nan_policy=nan_policy)

    def run(self, t: ArrayLike, signal: ArrayLike) -> Series:
        t, s = as_samples(t, signal)
        return self.run_checked(t, s, intervals_of(t))

    def run_checked(self, t: NDArray[np.float64], s: NDArray[np.float64], intervals: NDArray[np.float64],
                    state: NDArray[np.float64] | None = None, *, keep_input: bool = False) -> Series:
        """Batch face on validated arrays: ``intervals[k]`` closes sample ``k``; ``state`` preset or default."""
        if intervals.size > 1:
            self.check_interval(float(intervals[1:].max()))
        if state is None:
            state = self.initial_state(s[0])
        out = np.empty((3, s.shape[0], s.shape[1]))
        self.kernel.run(state, intervals, s, self.params(), out)
        est = [out[i] if self.outputs[i] else None for i in range(3)]
        return Series(t=t, x=est[0], dx=est[1], ddx=est[2], method=self.name, info=self.describe(),
                      input=s if keep_input else None)
