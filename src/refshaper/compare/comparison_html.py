"""``report.html`` of ``refshaper compare``: the verdict ("which method when" and the targets), one table per scenario
(mean ± sd over the seeds), the estimates against the truth and the 3-D paths, on one self-contained page
(:mod:`refshaper.output.html`). Only formatting; the numbers and the verdicts are those of
:mod:`refshaper.compare.comparison_report` (``results.md``), from :func:`refshaper.compare.comparison.compare`."""

from __future__ import annotations

import math
import os
from pathlib import Path
from collections.abc import Iterable, Sequence

import numpy as np

from ..output.html import HtmlPage, Panel, Trace, Trace3D
from . import METHODS
from .comparison import MethodResult
from .comparison_report import VIOLATION_COLUMNS, Summary, best_and_tied, pareto_methods, summarise, targets, verdict
from .scenarios import Scenario

__all__ = ["comparison_page", "write_comparison_html"]

#: Columns of the per-scenario tables: title, metric.
_COLS = (("rmse x (m)", "rmse_x"), ("rmse dx (m/s)", "rmse_dx"), ("rmse ddx (m/s²)", "rmse_ddx"),
         ("lag (s)", "lag_dx_s"), ("roughness (m/s²)", "roughness"))
_FLIGHT = (("u std", "u_std"), ("u peak / U", "u_peak_over_U"), ("du/dt peak / U_bar", "u_rate_peak_over_U_bar"),
           ("path RMS (m)", "path_rms_m"))


def _fmt(v, digits: int = 3) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.{digits}g}"


def _cell(s: Summary, metric: str) -> str:
    m, sd = s.mean.get(metric, math.nan), s.sd.get(metric, math.nan)
    if not math.isfinite(m):
        return "-"
    return _fmt(m) if s.seeds == 1 or not sd else f"{_fmt(m)} ± {_fmt(sd, 2)}"


def _order(name: str) -> int:
    return METHODS.index(name) if name in METHODS else len(METHODS)


def comparison_page(results: Sequence[MethodResult], scenarios: Iterable[Scenario], *, header: Sequence[str] = (),
                    skipped: Sequence[str] = ()) -> HtmlPage:
    """The page of one comparison run."""
    scenarios = list(scenarios)
    summaries = summarise(results)
    page = HtmlPage("refshaper compare: refshaper's generators against the baselines", intro=" ".join(header))
    page.section("Verdict")
    page.table(["when", "lowest dx error within the limits", "smoothest acceleration within the limits",
                "smoothest control in closed loop"], [list(r) for r in verdict(summaries, scenarios)],
               caption="Which method when: per kind of scenario, the method best within the limits on each column in "
                       "most scenarios of the row (a tie counts half); methods that broke a limit on some seed are not "
                       "eligible")
    tg = targets(summaries, scenarios)
    if tg:
        page.table(["target", "met", "evidence"], [[d, "yes" if ok else "no", e] for d, ok, e in tg],
                   caption=f"The comparison's targets: {sum(ok for _, ok, _ in tg)} of {len(tg)} met")
    if skipped:
        page.text("Skipped:")
        page.bullets(list(skipped))
    page.text("Columns (mean ± sd over the seeds): RMSE of x, dx, ddx against the truth; lag = delay best aligning dx "
              "with the truth; roughness = total variation of ddx per sample; v / a / j viol = samples breaking the "
              "scenario's velocity, acceleration, jerk limits on the held-out signal (jerk = numpy.gradient of ddx); "
              "closed loop (the paper's scenarios): std and peak of the control u of (37) on model (1), its peak "
              "against U, its rate's peak against U_bar, and the RMS distance of the flown path from the true one. "
              "best = smallest dx RMSE among the methods within the limits on every seed; tied = its interval "
              "overlaps the best's; P = on the Pareto front of (dx RMSE, roughness).", note=True)
    for sc in scenarios:
        _scenario(page, sc, summaries, [r for r in results if r.scenario == sc.name])
    return page


def _scenario(page: HtmlPage, sc: Scenario, summaries: Sequence[Summary], results: list[MethodResult]) -> None:
    lim = sc.limits
    page.section(f"{sc.name}: {sc.description}")
    rows = sorted((s for s in summaries if s.scenario == sc.name), key=lambda s: _order(s.method))
    seeds = rows[0].seeds if rows else 0
    notes = list(sc.notes)
    if lim is not None:
        notes.append(f"limits: v {_fmt(float(np.min(lim.v_max)), 4)} m/s, a {_fmt(float(np.min(lim.accel_max)), 4)} "
                     f"m/s², jerk {_fmt(float(np.min(lim.jerk_max)), 4)} m/s³; {sc.n_samples} samples; {seeds} seed(s)")
    page.bullets(notes)
    best, tied = best_and_tied(summaries, sc.name)
    front = pareto_methods(summaries, sc.name)
    flown = any(math.isfinite(s.mean.get("u_std", math.nan)) for s in rows)
    cols = _COLS + (_FLIGHT if flown else ())
    table = []
    for s in rows:
        if not s.ran:
            table.append([s.method, "-", "-", *["-"] * (len(cols) + 1), s.note])
            continue
        mark = "best" if s.method == best else ("tied" if s.method in tied else "")
        mark += " P" if s.method in front else ""
        viol = " / ".join(_fmt(s.mean[c]) for c in VIOLATION_COLUMNS)
        table.append([s.method, mark.strip() or "-", "ok" if s.within_limits else "EXCEEDED",
                      *(_cell(s, k) for _, k in cols), viol, s.note or ""])
    page.table(["method", "mark", "within limits", *(c for c, _ in cols), "v / a / j viol", "note"], table,
               caption=f"{sc.name}: every method tuned by the same procedure on the training twin, run through its "
                       f"streaming face; mean ± sd over {seeds} seed(s)")
    ran = sorted((r for r in results if r.series is not None), key=lambda r: _order(r.method))
    if ran:
        _figures(page, sc, ran, lim)


def _figures(page: HtmlPage, sc: Scenario, ran: list[MethodResult], lim) -> None:
    ref = sc.dx if sc.dx is not None else sc.x
    axis = int(np.argmax(np.nanstd(ref, axis=0))) if ref is not None and ref.ndim == 2 else 0
    x_err, dx, ddx = [], [], []
    if sc.dx is not None:
        dx.append(Trace("truth", sc.dx[:, axis], group="truth", color="#000000", width=2.4))
    if sc.ddx is not None:
        ddx.append(Trace("truth", sc.ddx[:, axis], group="truth", color="#000000", width=2.4))
    for r in ran:
        s = r.series
        assert s is not None  # ran: the methods with a series
        if s.x is not None:
            x_err.append(Trace(r.method, s.x[:, axis] - sc.x[:, axis], group=r.method))
        if s.dx is not None:
            dx.append(Trace(r.method, s.dx[:, axis], group=r.method))
        if s.ddx is not None:
            ddx.append(Trace(r.method, s.ddx[:, axis], group=r.method, width=1.0))
    lines_v, lines_a = [], []
    if lim is not None:
        v_lo, v_hi, acc, _ = lim.per_axis(sc.signal.shape[1])
        lines_v = [("v max", float(v_hi[axis])), ("v min", float(v_lo[axis]))]
        lines_a = [("a max", float(acc[axis])), ("-a max", -float(acc[axis]))]
    panels = [Panel(f"x̂ - x, axis {axis} (m)", x_err)]
    if dx:
        panels.append(Panel("dx (m/s)", dx, lines=lines_v))
    if ddx:
        panels.append(Panel("ddx (m/s²)", ddx, lines=lines_a))
    seed = ran[0].seed
    page.plot(sc.t, panels, caption=f"{sc.name}, seed {seed}, axis {axis} (the one whose true speed varies most): the "
                                    "error of each method's x, and its dx and ddx against the truth (black), with the "
                                    "scenario's limits (dotted). Click a method in the legend to hide it in every panel.")
    if sc.x.ndim == 2 and sc.x.shape[1] == 3:
        traces = [Trace3D("truth", sc.x, color="#000000"), Trace3D("input (as received)", sc.signal, color="#aaaaaa")]
        traces += [Trace3D(r.method, r.series.x) for r in ran if r.series is not None and r.series.x is not None]
        page.path3d(traces, labels=("axis 0 (m)", "axis 1 (m)", "axis 2 (m)"),
                    caption=f"{sc.name}, seed {seed}: the paths of the truth, of the input and of each method's x.")


def write_comparison_html(path: str | os.PathLike, results: Sequence[MethodResult], scenarios: Iterable[Scenario], *,
                          header: Sequence[str] = (), skipped: Sequence[str] = ()) -> Path:
    """Write :func:`comparison_page` to ``path``; return it."""
    return comparison_page(results, scenarios, header=header, skipped=skipped).write(path)
