"""Plots of a comparison: estimates against the truth, one figure per scenario.

:func:`plot_scenario` draws on the figure it is given, or on a new one (:func:`refshaper.output.plots.new_figure`), and
returns it; :func:`write_scenario_plot` writes it as a PNG. matplotlib is imported only when a figure is made, and
the backend is never switched here.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any
from collections.abc import Sequence

import numpy as np

from ..output.plots import new_figure
from . import METHODS
from .comparison import MethodResult
from .error_metrics import pareto_front
from .scenarios import Scenario

__all__ = ["plot_scenario", "write_scenario_plot", "plot_pareto", "write_pareto_plot"]


def plot_scenario(sc: Scenario, results: Sequence[MethodResult], *, axis: int | None = None, fig: Any = None) -> Any:
    """Error of x, and dx, ddx against the truth, for one axis (default: the one whose true speed varies
    most), every method that ran; on ``fig`` (a new figure if None), returned."""
    from matplotlib import colormaps

    if axis is None:
        ref = sc.dx if sc.dx is not None else sc.x
        axis = int(np.argmax(np.nanstd(ref, axis=0))) if ref is not None and ref.ndim == 2 else 0
    fig = new_figure(fig, figsize=(10, 9))
    axes = fig.subplots(3, 1, sharex=True)
    t = sc.t
    cmap = colormaps["tab10"]
    rows = [r for r in results if r.scenario == sc.name and r.series is not None]
    assert sc.limits is not None  # Scenario.__post_init__ fills it in
    amax = float(np.min(np.atleast_1d(sc.limits.accel_max)))
    vmax = float(np.min(np.atleast_1d(sc.limits.v_max)))
    if sc.dx is not None:
        axes[1].plot(t, sc.dx[:, axis], color="black", lw=2.0, label="truth")
    if sc.ddx is not None:
        axes[2].plot(t, sc.ddx[:, axis], color="black", lw=2.0, label="truth")
    # noisiest second derivative first, so that it does not hide the others
    rows.sort(key=lambda r: -float(np.nanstd(r.series.ddx)) if r.series is not None and r.series.ddx is not None
              else 0.0)
    for r in rows:
        c = cmap(METHODS.index(r.method) % 10 if r.method in METHODS else 9)
        s = r.series
        assert s is not None  # rows: the methods that ran
        if s.x is not None:
            axes[0].plot(t, s.x[:, axis] - sc.x[:, axis], color=c, lw=0.8, label=r.method)
        if s.dx is not None:
            axes[1].plot(t, s.dx[:, axis], color=c, lw=0.8, label=r.method)
        if s.ddx is not None:
            axes[2].plot(t, s.ddx[:, axis], color=c, lw=0.6, alpha=0.8, label=r.method)
    axes[0].set_ylabel(f"x_hat - x, axis {axis} (m)")
    axes[1].set_ylabel("dx (m/s)")
    axes[2].set_ylabel("ddx (m/s^2)")
    axes[2].set_ylim(-1.5 * amax, 1.5 * amax)
    for lim in (vmax, -vmax):
        axes[1].axhline(lim, color="grey", ls="--", lw=0.8)
    for lim in (amax, -amax):
        axes[2].axhline(lim, color="grey", ls="--", lw=0.8)
    if np.isfinite(sc.score_from):
        for ax in axes:
            ax.axvline(sc.score_from, color="grey", ls=":", lw=0.8)
    axes[2].set_xlabel("t (s)")
    axes[0].legend(loc="upper right", fontsize=7, ncol=4)
    if sc.dx is not None:
        axes[1].legend(handles=axes[1].get_lines()[:1], loc="upper right", fontsize=7)  # the truth curve
    axes[0].set_title(f"{sc.name}: {sc.description}")
    fig.tight_layout()
    return fig


def write_scenario_plot(path: Path, sc: Scenario, results: Sequence[MethodResult], *, axis: int | None = None) -> Path:
    """Write :func:`plot_scenario` as a PNG file at ``path``; return it."""
    import matplotlib.pyplot as plt  # to close the figure once written

    fig = plot_scenario(sc, results, axis=axis)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def plot_pareto(scenario: str, results: Sequence[MethodResult], *, x: str = "rmse_dx", fig: Any = None) -> Any:
    """Error (``x``: ``rmse_dx`` or ``rmse_ddx``) against roughness, one point per method and seed, hollow where the
    method broke a limit on that seed; the front of the methods' means drawn as a line; on ``fig``, returned."""
    from matplotlib import colormaps

    fig = new_figure(fig, figsize=(7, 5.5))
    ax = fig.subplots()
    cmap = colormaps["tab20"]
    rows = [r for r in results if r.scenario == scenario and not r.note.startswith("not run")]
    means = []
    for m in METHODS:
        pts = [r for r in rows if r.method == m and np.isfinite(r.metrics.get(x, np.nan))
               and np.isfinite(r.metrics.get("roughness", np.nan))]
        if not pts:
            continue
        c = cmap(METHODS.index(m) % 20)
        for r in pts:
            bad = any(r.metrics.get(k, 0) for k in ("v_violations", "a_violations", "j_violations"))
            ax.scatter(r.metrics[x], r.metrics["roughness"], s=36, edgecolors=c, facecolors="none" if bad else c,
                       linewidths=1.2)
        mx, my = float(np.mean([r.metrics[x] for r in pts])), float(np.mean([r.metrics["roughness"] for r in pts]))
        means.append((mx, my))
        ax.annotate(m, (mx, my), fontsize=7, xytext=(3, 3), textcoords="offset points", color=c)
    if means:
        pm = np.array(means)
        front = pm[pareto_front(pm)]
        front = front[np.argsort(front[:, 0])]
        ax.plot(front[:, 0], front[:, 1], color="grey", lw=0.8, ls="--", label="front of the means")
        ax.legend(fontsize=7)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(f"{x} (truth)")
    ax.set_ylabel("roughness: total variation of ddx per sample (m/s^2)")
    ax.set_title(f"{scenario}: error against roughness (hollow: broke a limit)", fontsize=9)
    fig.tight_layout()
    return fig


def write_pareto_plot(path: Path, scenario: str, results: Sequence[MethodResult], *, x: str = "rmse_dx") -> Path:
    """Write :func:`plot_pareto` as a PNG file at ``path``; return it."""
    import matplotlib.pyplot as plt

    fig = plot_pareto(scenario, results, x=x)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
