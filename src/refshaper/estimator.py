"""One contract for every estimator: the sigmoid generator and every baseline.

An estimator turns samples ``(t_k, s_k)`` of a signal with any number of axes into estimates of the
signal and of its first two derivatives. It has two faces that must agree sample for sample:

* the **streaming** face: ``stream = est.stream()``, then ``stream.update(t_k, s_k)`` once per sample, in
  order, returning an :class:`Estimate` ``(x, dx, ddx)`` *at* ``t_k``; the first call initialises the state
  from its sample;
* the **batch** face: ``est.run(t, signal)`` returns an :class:`EstimateSeries` whose row k is what the
  k-th ``update`` returns.

A method that has no estimate of some order returns ``None`` there (in both faces). Experiments loop
over estimators with no special cases. Compiled estimators override :meth:`Estimator.run` with their
batch kernel; the default implementation simply feeds the stream.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, ClassVar, Mapping, NamedTuple

import numpy as np

from ._validation import signal_2d, time_vector

__all__ = ["Estimate", "EstimateSeries", "Stream", "Estimator", "as_samples"]


class Estimate(NamedTuple):
    """Estimates at one sample time, each of shape (n_axes,), or None where the method has none."""

    x: np.ndarray | None
    dx: np.ndarray | None
    ddx: np.ndarray | None


@dataclass(frozen=True)
class EstimateSeries:
    """Estimates over a whole signal: arrays of shape (n_samples, n_axes), or None.

    Attributes
    ----------
    t : numpy.ndarray
        Sample times, shape (n_samples,).
    x, dx, ddx : numpy.ndarray or None
        Estimates of the signal and of its first and second time derivatives; row k is at ``t[k]``.
    method : str
        Name of the estimator that produced them.
    info : Mapping
        Method-specific extras (flags, parameters used), never needed to read the estimates.
    """

    t: np.ndarray
    x: np.ndarray | None
    dx: np.ndarray | None
    ddx: np.ndarray | None
    method: str = ""
    info: Mapping[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def row(self, k: int) -> Estimate:
        """The estimate at sample ``k``, as a streaming update would return it."""
        pick = lambda a: None if a is None else a[k]  # noqa: E731
        return Estimate(pick(self.x), pick(self.dx), pick(self.ddx))


class Stream(ABC):
    """Streaming face of an estimator: one :meth:`update` per sample, in time order."""

    @abstractmethod
    def update(self, t: float, sample) -> Estimate:
        """Take the sample at time ``t`` (strictly after the previous one) and return estimates at ``t``."""


class Estimator(ABC):
    """An estimator with a streaming and a batch face (see the module docstring).

    Subclasses are configured at construction (keyword-only options, validated there) and hold no
    per-signal state: :meth:`stream` creates a fresh state each time.
    """

    #: Short name used in result tables (``generator``, ``levant``, ...).
    name: ClassVar[str] = ""

    @abstractmethod
    def stream(self) -> Stream:
        """A fresh streaming state; its first :meth:`Stream.update` initialises it."""

    def run(self, t, signal) -> EstimateSeries:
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
        rows = [st.update(float(tk), sk) for tk, sk in zip(t, signal)]
        stack = lambda i: None if rows[0][i] is None else np.vstack([r[i] for r in rows])  # noqa: E731
        return EstimateSeries(t=t, x=stack(0), dx=stack(1), ddx=stack(2), method=self.name)


def as_samples(t, signal) -> tuple[np.ndarray, np.ndarray]:
    """Validate a batch input: ``t`` strictly increasing and finite, ``signal`` (n_samples, n_axes) finite."""
    s = signal_2d("signal", signal)
    return time_vector("t", t, s.shape[0]), s
