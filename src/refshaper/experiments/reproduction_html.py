"""``report.html`` of ``refshaper reproduce``: Table 2 side by side with the paper, the constraint checks, the studies
and, per experiment, the interactive time series and 3-D path of its seed-0 run, on one self-contained page
(:mod:`refshaper.output.html`)."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..output.html import Decimation, HtmlPage, Panel, Trace, Trace3D, decimation
from .execute import ExperimentResult
from .reproduction_report import fmt, table2_tables
from .spec import ExperimentSpec
from .table2 import TABLE2_EXPERIMENTS

__all__ = ["RunSeries", "run_series", "reproduction_page", "write_reproduction_html"]

_AXES = ("L (range)", "H (altitude)", "Z (cross-range)")


@dataclass(frozen=True)
class RunSeries:
    """The time series of one run, decimated for the page (:data:`refshaper.output.html.DECIMATION_RULE`)."""

    name: str
    seed: int | None
    decimation: Decimation
    t: np.ndarray
    chi: np.ndarray
    chi_received: np.ndarray
    x1: np.ndarray
    x2: np.ndarray
    dx2: np.ndarray
    y1: np.ndarray
    u: np.ndarray


def run_series(res: ExperimentResult) -> RunSeries:
    """The decimated copy of ``res`` the page shows (a few hundred kB instead of the run's tens of MB)."""
    L = res.loop
    d = decimation(L.t.size)
    i = d.index
    chi = L.chi if L.chi_true is None else L.chi_true
    return RunSeries(res.spec.name, res.seed, d, L.t[i], chi[i], L.chi[i], L.x1[i], L.x2[i], L.dx2[i], L.y1[i], L.u[i])


def reproduction_page(summary) -> HtmlPage:
    """The page of one ``reproduce`` run (``summary``: a ``ReproduceSummary``; its ``series`` are shown when kept)."""
    main, specs = summary.main, summary.specs
    page = HtmlPage("refshaper reproduce: the paper's experiments",
                      intro=f"{summary.n_runs} closed-loop runs of the paper's experiments in {summary.seconds:.1f} s. "
                            "Paper: Antipov, Kokunko, Krasnova, Utkin, Dynamic Smoothing, Filtering and "
                            "Differentiation of Signals Defining the Path of the UAV, Sensors 2022, 22(23), 9472. "
                            "REPORT.md in the same folder discusses every difference.")
    page.section("Table 2")
    _, rows = table2_tables(specs, main)
    n_seeds = main.get("exp1b", {}).get("n", "?")

    def num(s: str) -> str:
        return "-" if s == "" else fmt(float(s))

    header = ["variable", "indicator"]
    for name in TABLE2_EXPERIMENTS:
        header += [f"{name} paper", f"{name} ours", f"{name} ratio"]
    body = []
    for r in rows[1:]:
        cells = r[:2]
        for j, name in enumerate(TABLE2_EXPERIMENTS):
            paper, ours, ratio = r[2 + 3 * j: 5 + 3 * j]
            sd = main[name].get(f"{r[0]}.{r[1]}", {}).get("std")
            cells += [num(paper), "-" if ours == "" else f"{num(ours)} ± {fmt(sd) if sd is not None else '-'}",
                      num(ratio)]
        body.append(cells)
    page.table(header, body, caption=f"Table 2, the paper's values and ours side by side: ours are the mean ± "
                                     f"standard deviation over {n_seeds} noise seeds; ratio = ours / paper")
    page.section("Constraint checks")
    page.table(["experiment", "runs", "failed", "(29), (31), (18) hold in every run", "checks that fail"],
               [[n, a.get("n", 0), a.get("failed", 0), "holds" if a.get("all_constraints_hold") else "fails",
                 ", ".join(a.get("constraint_failures", [])) or "-"] for n, a in main.items()],
               caption="Every run is checked against (29), (31) and the design limits (18) (V_bar = 4 m/s, U = 2, "
                       "U_bar = 800 1/s)")
    if summary.studies:
        page.section("Studies")
        keys = (("e11", "mean"), ("zeta11", "std"), ("zeta11", "max_abs"), ("u1", "mean"), ("u1", "std"),
                ("u1", "max"))
        rows = []
        for study, per in summary.studies.items():
            for name, a in per.items():
                cells = [study, name, f"{a.get('n', 0)}" + (f" (+{a['failed']} failed)" if a.get("failed") else "")]
                for v, i in keys:
                    st = a.get(f"{v}.{i}")
                    cells.append("-" if not st else f"{fmt(st['mean'])} ± {fmt(st['std'])}")
                rows.append(cells)
        page.table(["study", "experiment", "runs", *(f"{v} {i}" for v, i in keys)], rows,
                   caption="The choices the paper leaves open: mean ± sd over the seeds of each study point")
    series = getattr(summary, "series", None) or {}
    if series:
        page.section("Experiments")
        page.text("The seed-0 run of each experiment (the one whose PNG figures are in the experiment's folder); "
                  "axes L (range), H (altitude), Z (cross-range), SI units.")
    for name, s in series.items():
        _experiment(page, specs[name], s)
    return page


def _experiment(page: HtmlPage, spec: ExperimentSpec, s: RunSeries) -> None:
    page.section(spec.title, level=3)
    if spec.description:
        page.text(spec.description, note=True)
    figs = f" (the paper's Figures {spec.figures})" if spec.figures else ""
    seed = "" if s.seed is None else f", seed {s.seed}"
    e = s.x1 - s.chi
    # one legend entry per axis: it hides or shows that axis in every panel
    axis_traces = lambda a: [Trace(_AXES[j], a[:, j], group=_AXES[j]) for j in range(3)]  # noqa: E731
    page.plot(s.t, [
        Panel("e1 = x1 - chi (m)", axis_traces(e)),
        Panel("range L (m)", [Trace("chi11 (useful)", s.chi[:, 0], group="chi", color="#333333", dash="dash"),
                              Trace("chi11 received", s.chi_received[:, 0], group="received", color="#aaaaaa",
                                    width=0.8, visible="legendonly"),
                              Trace("x11", s.x1[:, 0], group="x1", color="#1f77b4"),
                              Trace("y11 (plant)", s.y1[:, 0], group="y1", color="#2ca02c", dash="dot")]),
        Panel("x2 (m/s)", axis_traces(s.x2)),
        Panel("dx2/dt (m/s²)", axis_traces(s.dx2)),
        Panel("zeta1 = y1 - x1 (m)", axis_traces(s.y1 - s.x1)),
        Panel("u (2)", axis_traces(s.u)),
    ], decimated=s.decimation, caption=f"{spec.title}{seed}{figs}: the generator's tracking error, the reference and "
                                       "the generator's and plant's range, the generator's derivatives, the plant's "
                                       "tracking error and the controls. The received (noisy) reference starts hidden: "
                                       "click it in the legend.")
    order = [0, 2, 1]  # L, Z, H as in the paper's figures
    page.path3d([Trace3D("chi1 (38)", s.chi[:, order], color="#333333", dash="dash"),
                 Trace3D("x1 (generator)", s.x1[:, order], color="#1f77b4"),
                 Trace3D("y1 (plant)", s.y1[:, order], color="#2ca02c")],
                labels=("L (m)", "Z (m)", "H (m)"),
                caption=f"{spec.title}: the reference polyline, the generator's path and the plant's path in space"
                        f"{' (' + s.decimation.text() + ')' if s.decimation.every > 1 else ''}.")


def write_reproduction_html(path: str | os.PathLike, summary) -> Path:
    """Write :func:`reproduction_page` of ``summary`` to ``path``; return it."""
    return reproduction_page(summary).write(path)
