"""One result type for every batch face: :class:`Series` (and :class:`Estimate`, one sample of it).

A :class:`Series` holds the estimates of a signal and of its derivatives at the sample times, as arrays of
shape ``(n_samples, n_axes)``, or ``(n_signals, n_samples, n_axes)`` for a batch of many signals (the
optional leading *channel axis*, see :attr:`Series.n_signals`). It is data: conversions (:meth:`to_csv`,
:meth:`to_dataframe`) and :meth:`plot` only read it, and plotting lives in :mod:`refshaper.plotting`.

Column names of a table (``to_csv``, ``to_dataframe``; documented once in ``docs/data.md``): ``t`` (s), then
per axis ``a`` (``0, 1, ...`` or the names in ``info["axes"]``) ``input_a``, ``x_a``, ``dx_a``, ``ddx_a``,
``dddx_a`` in SI units (m, m/s, m/s^2, m/s^3 for positions in m), then, for a method that reports its uncertainty
(the tracking generator), ``x_std_a``, ``dx_std_a``, ``ddx_std_a``; with a channel axis a leading ``signal``
column numbers the signals (long format).
"""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass, field, replace
from typing import Any, NamedTuple
from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

from ..output.dataframes import pandas

__all__ = ["Estimate", "Series", "SERIES_FIELDS"]

#: The estimate fields of a :class:`Series`, in table order after ``input``.
SERIES_FIELDS = ("x", "dx", "ddx", "dddx", "x_std", "dx_std", "ddx_std")


class Estimate(NamedTuple):
    """Estimates at one sample time, each of shape (n_axes,), or None where the method has none."""

    x: NDArray[np.float64] | None
    dx: NDArray[np.float64] | None
    ddx: NDArray[np.float64] | None


@dataclass(frozen=True, eq=False)
class Series:
    """Estimates over a whole signal (or many signals): row ``k`` is at ``t[k]``.

    The paper's notation is available for the generator (30): :attr:`x1`, :attr:`x2`, :attr:`dx2`,
    :attr:`chi` and :attr:`e1`.

    Attributes
    ----------
    t : numpy.ndarray
        Sample times, shape (n_samples,).
    x, dx, ddx : numpy.ndarray or None
        Estimates of the signal and of its first and second time derivatives.
    method : str
        Name of the method that produced them (a key of :mod:`refshaper.methods`).
    info : Mapping
        Method-specific extras (gains, integration scheme and step, flags), never needed to read the estimates.
    dddx : numpy.ndarray or None
        The third derivative (jerk), for methods that have one (the tracking generator).
    input : numpy.ndarray or None
        The samples the method was fed (the paper's ``chi``), when kept.
    x_std, dx_std, ddx_std : numpy.ndarray or None
        The standard deviations of the error of ``x``, ``dx``, ``ddx`` themselves (the values beside them), for
        methods that report one; a user can gate on them. The tracking generator with its bank predictor: the
        output's RMS error under the predictor's posterior, ``sqrt((x - e)^2 + s^2)`` with the predictor's estimate
        ``e`` and its own std ``s`` (those in ``info["predictor_estimate"]``, ``info["predictor_std"]``;
        ``docs/tracker.md`` section 4).

    Examples
    --------
    >>> import numpy as np
    >>> s = Series(np.arange(3.0), np.zeros((3, 2)), np.ones((3, 2)), None, method="demo")
    >>> s.n_samples, s.n_axes, s.n_signals, s.row(1).dx.tolist()
    (3, 2, None, [1.0, 1.0])
    """

    t: NDArray[np.float64]
    x: NDArray[np.float64] | None
    dx: NDArray[np.float64] | None
    ddx: NDArray[np.float64] | None
    method: str = ""
    info: Mapping[str, Any] = field(default_factory=dict)
    dddx: NDArray[np.float64] | None = None
    input: NDArray[np.float64] | None = None
    x_std: NDArray[np.float64] | None = None
    dx_std: NDArray[np.float64] | None = None
    ddx_std: NDArray[np.float64] | None = None

    # --- shape ----------------------------------------------------------------------------------------
    def _first(self) -> NDArray[np.float64]:
        for a in (self.x, self.dx, self.ddx, self.dddx, self.input):
            if a is not None:
                return a
        raise ValueError("this Series holds no estimate")

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def n_samples(self) -> int:
        return int(self.t.shape[0])

    @property
    def n_axes(self) -> int:
        return int(self._first().shape[-1])

    @property
    def n_signals(self) -> int | None:
        """Number of signals of a batch (the leading channel axis), None for a single signal."""
        a = self._first()
        return int(a.shape[0]) if a.ndim == 3 else None

    def row(self, k: int):
        """The estimate at sample ``k``, as the ``k``-th streaming update returns it (single signal)."""
        pick = lambda a: None if a is None else a[..., k, :]  # noqa: E731
        return Estimate(pick(self.x), pick(self.dx), pick(self.ddx))

    def signal(self, i: int) -> Series:
        """Signal ``i`` of a batch, as a single-signal Series."""
        if self.n_signals is None:
            raise ValueError("this Series has no channel axis: it is one signal")
        pick = lambda a: None if a is None else a[i]  # noqa: E731
        return replace(self, x=pick(self.x), dx=pick(self.dx), ddx=pick(self.ddx), dddx=pick(self.dddx),
                       input=pick(self.input), x_std=pick(self.x_std), dx_std=pick(self.dx_std),
                       ddx_std=pick(self.ddx_std))

    # --- the paper's notation for the generator (30) ---------------------------------------------------
    @property
    def x1(self):
        """``x1`` of (30): the smoothed reference (= :attr:`x`)."""
        return self.x

    @property
    def x2(self):
        """``x2`` of (30): its first derivative (= :attr:`dx`)."""
        return self.dx

    @property
    def dx2(self):
        """``dx2/dt`` of (30): its second derivative (= :attr:`ddx`)."""
        return self.ddx

    @property
    def chi(self):
        """The input ``chi`` the method saw (= :attr:`input`)."""
        return self.input

    @property
    def e1(self):
        """Tracking error ``e1 = x1 - chi`` against the input, eq. (20)."""
        if self.x is None or self.input is None:
            raise ValueError("e1 needs both x and the input")
        return self.x - self.input

    @property
    def gains(self):
        """The generator's gains, when the method has them (``info["gains"]``)."""
        return self.info.get("gains")

    @property
    def step(self):
        """The largest integration step used, when the method integrates (``info["step"]``)."""
        return self.info.get("step")

    # --- tables -------------------------------------------------------------------------------------------
    def columns(self) -> list[str]:
        """Column names of :meth:`to_csv` / :meth:`to_dataframe` (module docstring)."""
        axes = [str(a) for a in self.info.get("axes", range(self.n_axes))]
        cols = (["signal"] if self.n_signals is not None else []) + ["t"]
        for name in ("input",) + SERIES_FIELDS:
            if getattr(self, name) is not None:
                cols += [f"{name}_{a}" for a in axes]
        return cols

    def table(self) -> NDArray[np.float64]:
        """The data of :meth:`columns` as one float64 array (rows = samples, signals stacked)."""
        parts = [getattr(self, n) for n in ("input",) + SERIES_FIELDS if getattr(self, n) is not None]
        if self.n_signals is None:
            return np.column_stack([self.t] + parts)
        blocks = []
        for i in range(self.n_signals):
            blocks.append(np.column_stack([np.full(self.n_samples, float(i)), self.t] + [p[i] for p in parts]))
        return np.vstack(blocks)

    def to_csv(self, path: str | os.PathLike, *, every: int = 1) -> None:
        """Write the table (every ``every``-th sample) to a CSV file with a header row."""
        data = self.table()[:: max(1, int(every))]
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(self.columns())
            w.writerows(data.tolist())

    def to_dataframe(self):
        """The table as a :class:`pandas.DataFrame` (needs pandas: ``pip install "refshaper[data]"``)."""
        df = pandas().DataFrame(self.table(), columns=self.columns())
        if self.n_signals is not None:
            df["signal"] = df["signal"].astype(int)
        return df

    def plot(self, *, fig=None, axis: int | None = None, title: str | None = None):
        """Draw x, dx, ddx (and the input) against time on ``fig`` (a new figure if None); return the figure."""
        from ..output.plots import plot_series

        return plot_series(self, fig=fig, axis=axis, title=title)
