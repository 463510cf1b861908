"""Figures laid out like the paper's (Figures 1-3 for each experiment, Figure 19 for the noise), and of a sweep.

Each ``plot_*`` function draws on the figure it is given, or on a new one (:func:`refshaper.output.plots.new_figure`),
and returns it; :func:`experiment_figures` and :func:`noise_figure` write them as PNG files. matplotlib is imported
only when a figure is made, and the backend is never switched here: ``refshaper`` commands choose the
non-interactive one (:func:`refshaper.cli.main`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..output.plots import new_figure
from .execute import ExperimentResult

__all__ = ["plot_tracking", "plot_derivatives", "plot_closed_loop", "plot_noise", "plot_sweep", "experiment_figures",
           "noise_figure"]

#: Resolution of the written PNG figures.
DPI = 110


def _decimate(n: int, max_points: int = 5000) -> slice:
    return slice(None, None, max(1, n // max_points))


def _title(res: ExperimentResult) -> str:
    return res.spec.title + (f" (seed {res.seed})" if res.seed is not None else "")


def _samples(res: ExperimentResult):
    L = res.loop
    sl = _decimate(L.t.size)
    chi = L.chi_true[sl] if L.chi_true is not None else L.chi[sl]
    return L, sl, L.t[sl], chi


def plot_tracking(res: ExperimentResult, *, fig: Any = None) -> Any:
    """Like Figures 1, 4, 7, 10, 13, 16, 20: (a) ``e11`` above, ``chi11`` and ``x11`` below; (b) the reference
    polyline and the generator's path in space."""
    L, sl, t, chi = _samples(res)
    fig = new_figure(fig, figsize=(12, 5))
    gs = fig.add_gridspec(2, 2, width_ratios=[1.2, 1])
    ax_e = fig.add_subplot(gs[0, 0])
    ax_x = fig.add_subplot(gs[1, 0], sharex=ax_e)
    ax_3d = fig.add_subplot(gs[:, 1], projection="3d")
    ax_e.plot(t, L.e1[sl, 0], lw=0.8, color="C3")
    ax_e.set_ylabel("e11 = x11 - chi11 [m]")
    ax_x.plot(t, chi[:, 0], "k--", lw=1.0, label="chi11 (38)")
    ax_x.plot(t, L.x1[sl, 0], lw=1.0, color="C0", label="x11")
    ax_x.set_xlabel("t [s]")
    ax_x.set_ylabel("[m]")
    ax_x.legend(loc="best", fontsize=8)
    ax_3d.plot(chi[:, 0], chi[:, 2], chi[:, 1], "k--", lw=1.0, label="chi1")
    ax_3d.plot(L.x1[sl, 0], L.x1[sl, 2], L.x1[sl, 1], lw=1.0, color="C0", label="x1")
    ax_3d.set_xlabel("L [m]")
    ax_3d.set_ylabel("Z [m]")
    ax_3d.set_zlabel("H [m]")
    ax_3d.legend(fontsize=8)
    fig.suptitle(f"{_title(res)}\n(a) tracking error and reference; (b) spatial path")
    fig.tight_layout()
    return fig


def plot_derivatives(res: ExperimentResult, *, fig: Any = None) -> Any:
    """Like Figures 2, 5, 8, 11, 14, 17, 21: (a) ``x21``, (b) ``dx21`` (and ``tau21`` with a post-filter)."""
    L, sl, t, _ = _samples(res)
    fig = new_figure(fig, figsize=(12, 3.6))
    a, b = fig.subplots(1, 2)
    a.plot(t, L.x2[sl, 0], lw=0.8)
    a.set_title("(a) x21 (first derivative)")
    a.set_xlabel("t [s]")
    a.set_ylabel("[m/s]")
    b.plot(t, L.dx2[sl, 0], lw=0.6, color="C1", label="dx21")
    if res.spec.postfilter is not None:
        b.plot(t, L.tau2[sl, 0], lw=0.8, color="C2", label="tau21 (46)")
        b.legend(fontsize=8)
    b.set_title("(b) dx21 (second derivative)")
    b.set_xlabel("t [s]")
    b.set_ylabel("[m/s^2]")
    fig.suptitle(_title(res))
    fig.tight_layout()
    return fig


def plot_closed_loop(res: ExperimentResult, *, fig: Any = None) -> Any:
    """Like Figures 3, 6, 9, 12, 15, 18, 22: (a) ``zeta11`` above, ``chi11`` and ``y11`` below; (b) the controls
    ``u1, u2, u3``."""
    L, sl, t, chi = _samples(res)
    fig = new_figure(fig, figsize=(12, 5))
    gs = fig.add_gridspec(2, 2)
    ax_z = fig.add_subplot(gs[0, 0])
    ax_y = fig.add_subplot(gs[1, 0], sharex=ax_z)
    ax_u = fig.add_subplot(gs[:, 1])
    ax_z.plot(t, L.zeta1[sl, 0], lw=0.8, color="C3")
    ax_z.set_ylabel("zeta11 = y11 - x11 [m]")
    ax_y.plot(t, chi[:, 0], "k--", lw=1.0, label="chi11 (38)")
    ax_y.plot(t, L.y1[sl, 0], lw=1.0, color="C0", label="y11")
    ax_y.set_xlabel("t [s]")
    ax_y.legend(fontsize=8)
    for j in range(3):
        ax_u.plot(t, L.u[sl, j], lw=0.6, label=f"u{j + 1}")
    ax_u.set_xlabel("t [s]")
    ax_u.set_title("(b) controls u (2)")
    ax_u.legend(fontsize=8)
    fig.suptitle(f"{_title(res)}\n(a) plant tracking error and output")
    fig.tight_layout()
    return fig


def experiment_figures(res: ExperimentResult, out_dir: Path, *, prefix: str = "") -> list[Path]:
    """Write the three figures of one experiment into ``out_dir``; return their paths.

    ``<name>_tracking.png`` (:func:`plot_tracking`), ``<name>_derivatives.png`` (:func:`plot_derivatives`) and
    ``<name>_closed_loop.png`` (:func:`plot_closed_loop`), ``<name>`` being ``prefix`` or the experiment's name.
    """
    import matplotlib.pyplot as plt  # to close the figures once written

    name = prefix or res.spec.name
    paths = []
    for suffix, draw in (("tracking", plot_tracking), ("derivatives", plot_derivatives),
                         ("closed_loop", plot_closed_loop)):
        fig = draw(res)
        p = out_dir / f"{name}_{suffix}.png"
        fig.savefig(p, dpi=DPI)
        plt.close(fig)
        paths.append(p)
    return paths


def plot_noise(constant: ExperimentResult, varying: ExperimentResult, *, fig: Any = None) -> Any:
    """Figure 19: (a) the noise with constant variance, (b) with the variance of Experiment 5."""
    fig = new_figure(fig, figsize=(12, 3.4))
    axes = fig.subplots(1, 2, sharey=True)
    for ax, res, label in ((axes[0], constant, "(a) constant variance 0.1"), (axes[1], varying, "(b) Experiment 5 schedule")):
        L = res.loop
        sl = _decimate(L.t.size, 20000)
        ax.plot(L.t[sl], (L.chi - L.chi_true)[sl, 0], lw=0.3)
        ax.set_title(label)
        ax.set_xlabel("t [s]")
    axes[0].set_ylabel("eta_1 [m]")
    fig.tight_layout()
    return fig


def noise_figure(constant: ExperimentResult, varying: ExperimentResult, out_dir: Path) -> Path:
    """Write Figure 19 (:func:`plot_noise`) as ``noise.png`` into ``out_dir``; return its path."""
    import matplotlib.pyplot as plt  # to close the figure once written

    fig = plot_noise(constant, varying)
    p = out_dir / "noise.png"
    fig.savefig(p, dpi=DPI)
    plt.close(fig)
    return p


#: Panels of the sweep figure: indicator of ``runs.csv`` and its label.
_SWEEP_PANELS = (("e11_mean", "|e11| mean, m"), ("e11_std", "|e11| std, m"), ("e11_max", "|e11| max, m"),
                 ("zeta11_mean", "zeta11 mean, m"), ("zeta11_std", "zeta11 std, m"), ("zeta11_max", "zeta11 max, m"),
                 ("u1_mean", "|u1| mean"), ("u1_std", "|u1| std"), ("u1_max", "|u1| max"))


def plot_sweep(result, *, fig: Any = None) -> Any:
    """Table 2 indicators of a :class:`~refshaper.experiments.sweep.SweepResult` against the first swept parameter
    (median and 5-95 % band, one line per value of the others), or their spread over seeds when nothing is swept."""
    fig = new_figure(fig, figsize=(11, 8.5), constrained_layout=True)
    axes = fig.subplots(3, 3)
    for ax, (k, label) in zip(axes.flat, _SWEEP_PANELS):
        if result.parameters:
            p = result.parameters[0]
            others = result.parameters[1:]
            lines: dict[tuple, list[dict]] = {}
            for s in result.summary:
                lines.setdefault(tuple(s[o] for o in others), []).append(s)
            for key, rows in lines.items():
                x = [r[p] for r in rows]
                mid = np.array([r[f"{k}__q50"] for r in rows])
                lab = ", ".join(f"{o}={v:g}" for o, v in zip(others, key)) or None
                ax.plot(x, mid, "o-", label=lab)
                ax.fill_between(x, [r[f"{k}__q05"] for r in rows], [r[f"{k}__q95"] for r in rows], alpha=0.25)
            ax.set_xlabel(p)
            if others and k == "e11_mean":
                ax.legend(fontsize=7)
        else:
            values = np.array([r[k] for r in result.runs if not r["error"]])
            ax.hist(values, bins=max(5, min(40, values.size // 5 or 1)))
            ax.set_xlabel("value over seeds")
        ax.set_title(label, fontsize=9)
    fig.suptitle(f"{result.experiment}: Table 2 indicators, {result.info.get('seeds', '?')} seeds per point")
    return fig
