"""The plots of the results and the applications (a Series, experiments, sweeps, comparison, missions): they draw on
the figure they are given, never switch matplotlib's backend, and show what their docstrings say — every trace's
data is the result's column it is labelled with, the axes are titled with their quantity and unit, and the limits
are drawn where the limits are (a plot that drew dx in the ddx panel, another axis's column, or a limit line at the
wrong limit fails here)."""

from __future__ import annotations

from conftest import SHARED_DATA

import matplotlib
import numpy as np
import pytest
from matplotlib.figure import Figure

from refshaper import Limits, track
from refshaper.compare import scenarios
from refshaper.compare.comparison import compare
from refshaper.compare.comparison_plots import plot_scenario
from refshaper.experiments import load_experiment, run_experiment
from refshaper.experiments.figures import plot_closed_loop, plot_derivatives, plot_noise, plot_tracking
from refshaper.experiments.sweep import run_sweep
from refshaper.missions import Mission, Waypoint, read_ulog, replay, smooth_mission
from refshaper.missions.mission_plots import plot_path3d, plot_replay, plot_timeseries

SHORT = load_experiment("exp2").with_changes(duration=10.5, dt=1e-3)


@pytest.fixture(scope="module")
def run():
    return run_experiment(SHORT, seed=0)


def _draws_on(draw, *args):
    backend = matplotlib.get_backend()
    fig = Figure()  # a figure of the caller's, not registered with pyplot
    assert draw(*args, fig=fig) is fig
    assert fig.axes and matplotlib.get_backend() == backend
    return fig


def _traces(ax) -> dict:
    """The axes' data lines (not the horizontal ones) by label: (x, y)."""
    return {ln.get_label(): (np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float))
            for ln in ax.get_lines() if len(ln.get_xdata()) > 2}


def _levels(ax) -> list[float]:
    """The heights of the horizontal lines (``axhline``: two points, constant y, drawn across the axes)."""
    return sorted(float(ln.get_ydata()[0]) for ln in ax.get_lines()
                  if len(ln.get_xdata()) == 2 and list(ln.get_xdata()) == [0, 1] and
                  ln.get_ydata()[0] == ln.get_ydata()[1])


def _same(trace, x, y) -> None:
    """The trace is ``y`` against ``x``: every point of it, or of every k-th sample (a decimated long run)."""
    step = -(-len(x) // len(trace[0]))
    np.testing.assert_array_equal(trace[0], x[::step])
    np.testing.assert_array_equal(trace[1], y[::step])


def test_a_series_plot_draws_each_column_in_its_titled_panel():
    t = np.arange(0.0, 6.0, 0.01)
    signal = np.column_stack([np.sin(t), 2.0 * np.cos(0.5 * t)])
    res = track(Limits(5.0, 3.0, 4.0), signal, 0.01)
    fig = _draws_on(res.plot)
    names = ["x", "dx", "ddx", "dddx"]
    assert len(fig.axes) == 4  # the tracker's result has a jerk
    for ax, name, unit in zip(fig.axes, names, ("[unit]", "[unit/s]", "[unit/s^2]", "[unit/s^3]")):
        assert ax.get_ylabel() == f"{name} {unit}"
        lines = _traces(ax)
        for j in range(2):
            _same(lines[f"{name} {j}"], res.t, getattr(res, name)[:, j])
        assert len(lines) == (4 if name == "x" else 2)
    _same(_traces(fig.axes[0])["input 1"], res.t, signal[:, 1])
    assert fig.axes[-1].get_xlabel() == "t, s"
    one = _draws_on(lambda fig: res.plot(fig=fig, axis=1))  # axis= draws that axis alone
    assert set(_traces(one.axes[1])) == {"dx 1"}
    _same(_traces(one.axes[1])["dx 1"], res.t, res.dx[:, 1])


def test_experiment_figures_draw_the_loop_columns(run):
    L = run.loop
    tr = _draws_on(plot_tracking, run)
    ax_e, ax_x = tr.axes[0], tr.axes[1]
    assert ax_e.get_ylabel().startswith("e11")
    _same(next(iter(_traces(ax_e).values())), L.t, L.e1[:, 0])
    chi = L.chi_true if L.chi_true is not None else L.chi
    _same(_traces(ax_x)["x11"], L.t, L.x1[:, 0])
    _same(_traces(ax_x)["chi11 (38)"], L.t, chi[:, 0])
    de = _draws_on(plot_derivatives, run)
    assert de.axes[0].get_ylabel() == "[m/s]" and de.axes[1].get_ylabel() == "[m/s^2]"
    _same(next(iter(_traces(de.axes[0]).values())), L.t, L.x2[:, 0])
    _same(_traces(de.axes[1])["dx21"], L.t, L.dx2[:, 0])
    cl = _draws_on(plot_closed_loop, run)
    _same(next(iter(_traces(cl.axes[0]).values())), L.t, L.zeta1[:, 0])
    _same(_traces(cl.axes[1])["y11"], L.t, L.y1[:, 0])
    for j in range(3):
        _same(_traces(cl.axes[2])[f"u{j + 1}"], L.t, L.u[:, j])
    noise = _draws_on(plot_noise, run, run)
    assert noise.axes[0].get_ylabel() == "eta_1 [m]"
    _same(next(iter(_traces(noise.axes[0]).values())), L.t, (L.chi - L.chi_true)[:, 0])


def test_sweep_plot_draws_each_indicator_median_against_the_swept_parameter():
    res = run_sweep(SHORT, seeds=[0, 1], grid={"prefilter.cutoff": [5.0, 10.0]}, workers=1)
    fig = _draws_on(res.plot)
    names = ("e11_mean", "e11_std", "e11_max", "zeta11_mean", "zeta11_std", "zeta11_max", "u1_mean", "u1_std",
             "u1_max")
    assert len(fig.axes) == len(names)
    for ax, k in zip(fig.axes, names):
        assert ax.get_title().startswith(("|" + k.split("_")[0], k.split("_")[0]))
        assert ax.get_title().endswith(k.split("_")[1] + (", m" if not k.startswith("u1") else ""))
        assert ax.get_xlabel() == "prefilter.cutoff"
        (line,) = ax.get_lines()
        assert list(line.get_xdata()) == [s["prefilter.cutoff"] for s in res.summary]
        assert list(line.get_ydata()) == [s[f"{k}__q50"] for s in res.summary]


def test_comparison_plot_draws_each_method_against_the_truth_and_the_limits():
    sc = scenarios.paper(noisy=False)
    results = compare([sc], methods=("generator", "lowpass_fd"), budget=1)
    fig = _draws_on(plot_scenario, sc, results)
    ref = sc.dx if sc.dx is not None else sc.x
    axis = int(np.argmax(np.nanstd(ref, axis=0)))
    vmax, amax = float(np.min(sc.limits.v_max)), float(np.min(sc.limits.accel_max))
    assert _levels(fig.axes[1]) == [-vmax, vmax] and _levels(fig.axes[2]) == [-amax, amax]
    assert fig.axes[1].get_ylabel() == "dx (m/s)" and fig.axes[2].get_ylabel() == "ddx (m/s^2)"
    _same(_traces(fig.axes[1])["truth"], sc.t, sc.dx[:, axis])
    for r in results:
        _same(_traces(fig.axes[0])[r.method], sc.t, r.series.x[:, axis] - sc.x[:, axis])
        _same(_traces(fig.axes[1])[r.method], sc.t, r.series.dx[:, axis])


def test_mission_plots_draw_the_result_and_its_limits():
    r = smooth_mission(Mission((Waypoint((0, 0, 0)), Waypoint((0, 10, 0)), Waypoint((20, 10, 0)))), closed_loop=True)
    _draws_on(plot_path3d, r)
    fig = _draws_on(plot_timeseries, r)
    lim = r.limits_check.limits
    names = ("L (N)", "H (up)", "Z (E)")
    for ax, values in zip(fig.axes, (r.position - r.chi, r.velocity, r.acceleration, r.jerk)):
        for j in range(3):
            _same(_traces(ax)[names[j]], r.t, values[:, j])
    assert _levels(fig.axes[1]) == sorted([lim["v_max"], -lim["v_max"], lim["v_up_max"], -lim["v_down_max"]])
    assert _levels(fig.axes[2]) == sorted([lim["accel_max"], -lim["accel_max"], lim["accel_vertical_max"],
                                           -lim["accel_vertical_max"]])
    assert _levels(fig.axes[3]) == [-lim["jerk_max"], lim["jerk_max"]]
    assert [ax.get_ylabel() for ax in fig.axes] == ["position - plan (m)", "velocity (m/s)", "acceleration (m/s^2)",
                                                    "jerk (m/s^3)"]


def test_replay_plot_draws_on_a_given_figure():
    log = SHARED_DATA / "ulog" / "pyulog_sample_px4_events.ulg"
    if not log.exists():
        pytest.skip("shared ULog not present")
    _draws_on(plot_replay, replay(read_ulog(log)))
