"""Plots of results, apart from the data: matplotlib is imported here, lazily, and the backend is never switched.

Each function draws on the figure it is given, or on a new one from :func:`matplotlib.pyplot.figure`, and
returns it; writing a file is the caller's business (``fig.savefig``). Command-line tools choose a
non-interactive backend themselves, before any figure is made.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["new_figure", "plot_series"]


def new_figure(fig=None, **kwargs) -> Any:
    """``fig`` itself, or a new figure (``matplotlib.pyplot.figure(**kwargs)``)."""
    if fig is not None:
        return fig
    from .._optional import import_optional

    plt = import_optional("matplotlib.pyplot", extra="plot", package="matplotlib")
    return plt.figure(**kwargs)


def plot_series(series, *, fig=None, axis: int | None = None, title: str | None = None):
    """The signal, its first and second derivatives (and jerk when present) against time, one panel each.

    ``axis`` picks one axis (default: all, one line each); a batch Series draws its first signal.
    """
    s = series.signal(0) if series.n_signals is not None else series
    rows = [(name, getattr(s, name)) for name in ("x", "dx", "ddx", "dddx") if getattr(s, name) is not None]
    fig = new_figure(fig, figsize=(9, 2.2 * len(rows) + 0.8))
    axes = fig.subplots(len(rows), 1, sharex=True, squeeze=False)[:, 0]
    labels = [str(a) for a in s.info.get("axes", range(s.n_axes))]
    pick = range(s.n_axes) if axis is None else [int(axis)]
    units = {"x": "", "dx": "/s", "ddx": "/s^2", "dddx": "/s^3"}
    for ax, (name, values) in zip(axes, rows):
        for j in pick:
            if name == "x" and s.input is not None:
                ax.plot(s.t, s.input[:, j], color="0.7", lw=0.8, label=f"input {labels[j]}")
            ax.plot(s.t, np.asarray(values)[:, j], lw=1.0, label=f"{name} {labels[j]}")
        ax.set_ylabel(f"{name} [unit{units[name]}]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=4)
    axes[-1].set_xlabel("t, s")
    fig.suptitle(title or f"{s.method or 'series'}")
    return fig
