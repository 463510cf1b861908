"""``report.html`` of ``refshaper sweep``: the summary per grid point and the Table 2 indicators against the swept
parameter (or over the seeds), on one self-contained page (:mod:`refshaper.output.html`)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..output.html import HtmlPage, Panel, Trace
from .figures import _SWEEP_PANELS
from .reproduction_report import fmt
from .sweep import SweepResult

__all__ = ["sweep_page", "write_sweep_html"]


def sweep_page(result: SweepResult, *, title: str = "", wall_time_s: float | None = None) -> HtmlPage:
    """The page of one sweep."""
    i = result.info
    wall = "" if wall_time_s is None else f" in {wall_time_s:.1f} s"
    page = HtmlPage(f"refshaper sweep: {result.experiment}",
                      intro=f"{title + ': ' if title else ''}{i.get('tasks', len(result.runs))} runs "
                            f"({i.get('points', '?')} grid point(s) x {i.get('seeds', '?')} seed(s)) on "
                            f"{i.get('workers', '?')} {i.get('runner', '')} worker(s){wall}, {i.get('failed', 0)} "
                            "failed. Indicators as in Table 2 of the paper.")
    params = list(result.parameters)
    page.section("Summary per grid point")
    header = params + ["runs", "failed", "constraints hold"] + [label for _, label in _SWEEP_PANELS]
    rows = []
    for s in result.summary:
        cells = [f"{s[p]:g}" for p in params] + [s["runs"], s["failed"], f"{s['constraints_hold']} of {s['runs']}"]
        for k, _ in _SWEEP_PANELS:
            q = [s.get(f"{k}__{st}", float("nan")) for st in ("q50", "q05", "q95")]
            cells.append("-" if not np.isfinite(q[0]) else f"{fmt(q[0])} [{fmt(q[1])}, {fmt(q[2])}]")
        rows.append(cells)
    page.table(header, rows, caption="Median [5 %, 95 %] over the seeds of each Table 2 indicator")
    page.section("Indicators")
    if params:
        p, others = params[0], params[1:]
        lines: dict[tuple, list[dict]] = {}
        for s in result.summary:
            lines.setdefault(tuple(s[o] for o in others), []).append(s)
        x = np.array(sorted({s[p] for s in result.summary}), dtype=float)
        panels = []
        for k, label in _SWEEP_PANELS:
            traces = []
            for key, group in lines.items():
                by_x = {r[p]: r for r in group}
                col = lambda st, by_x=by_x, k=k: np.array([by_x[v][f"{k}__{st}"] if v in by_x else np.nan for v in x])
                name = ", ".join(f"{o}={v:g}" for o, v in zip(others, key)) or "median"
                traces.append(Trace(name, col("q50"), group=name, markers=True, lo=col("q05"), hi=col("q95")))
            panels.append(Panel(label, traces))
        page.plot(x, panels, xlabel=p, height_per_panel=170,
                  caption=f"The Table 2 indicators against {p}: the median over the seeds, with bars from the 5 % to "
                          "the 95 % quantile" + (f"; one curve per value of {', '.join(others)}" if others else ""))
    else:
        ok = [r for r in result.runs if not r.get("error")]
        seeds = np.array([r["seed"] if r["seed"] is not None else 0 for r in ok], dtype=float)
        panels = [Panel(label, [Trace(label, np.array([r[k] for r in ok], dtype=float), group="runs", markers=True,
                                      width=0.5)]) for k, label in _SWEEP_PANELS]
        page.plot(seeds, panels, xlabel="seed", height_per_panel=170,
                  caption="The Table 2 indicators of each run, against its noise seed (nothing swept)")
    failed = [r for r in result.runs if r.get("error")]
    if failed:
        page.section("Failed runs")
        page.table(params + ["seed", "error"], [[*(f"{r[q]:g}" for q in params), r["seed"], r["error"]]
                                                for r in failed])
    return page


def write_sweep_html(path: str | os.PathLike, result: SweepResult, *, title: str = "",
                     wall_time_s: float | None = None) -> Path:
    """Write :func:`sweep_page` to ``path``; return it."""
    return sweep_page(result, title=title, wall_time_s=wall_time_s).write(path)
