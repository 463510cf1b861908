"""``REPORT.md`` of ``refshaper reproduce``: Table 2 side by side, the studies, the figures, and a discussion
whose every number is read from the runs just made; and the table formatting ``table2.md`` shares."""

from __future__ import annotations

import math
from pathlib import Path

from ..methods.generator.steady_state import ramp_tracking_error
from ..methods.tracker.predictor import PREDICTOR
from .spec import ExperimentSpec
from .table2 import TABLE2_EXPERIMENTS, TABLE2_ROWS

__all__ = ["write_report", "best_noise_period", "table2_tables", "study_table", "fmt"]

_KEYS = [("e11", "mean"), ("e11", "std"), ("zeta11", "mean"), ("zeta11", "std"), ("zeta11", "max_abs"), ("u1", "mean"),
         ("u1", "std"), ("u1", "max")]


def _v(agg: dict, key: str) -> float:
    return agg.get(key, {}).get("mean", float("nan"))


def best_noise_period(studies: dict, specs: dict[str, ExperimentSpec]) -> tuple[float | None, dict[float, float]]:
    """Noise period whose ``u1`` std best matches Table 2 (mean |log ratio| over Experiments 1b-4)."""
    score: dict[float, float] = {}
    for study, per in studies.items():
        if not study.startswith("noise_period="):
            continue
        logs = []
        for name, a in per.items():
            paper = specs[name].paper.get("u1", {}).get("std")
            ours = _v(a, "u1.std")
            if paper and ours > 0:
                logs.append(abs(math.log(ours / paper)))
        if logs:
            score[float(study.split("=")[1])] = sum(logs) / len(logs)
    if not score:
        return None, score
    return min(score, key=score.__getitem__), score


def fmt(x: float) -> str:
    """A number in a table cell: 3 significant digits, scientific notation outside [1e-3, 1e4)."""
    if x == 0 or not math.isfinite(x):
        return f"{x:g}"
    return f"{x:.3g}" if 1e-3 <= abs(x) < 1e4 else f"{x:.2e}"


def table2_tables(specs: dict[str, ExperimentSpec], agg: dict[str, dict]) -> tuple[str, list[list[str]]]:
    """Table 2, the paper's values and ours side by side: the Markdown table and the rows of ``table2.csv``."""
    header = ["variable", "indicator"]
    for name in TABLE2_EXPERIMENTS:
        header += [f"{name} paper", f"{name} ours", f"{name} ratio"]
    csv_rows = [header]
    md = ["| variable | indicator | " + " | ".join(f"{n} paper | {n} ours (mean ± sd over seeds) | ratio"
                                                  for n in TABLE2_EXPERIMENTS) + " |",
          "|---|---|" + "---|---|---|" * len(TABLE2_EXPERIMENTS)]
    for var, ind in TABLE2_ROWS:
        cells_md = [var, ind]
        cells_csv = [var, ind]
        for name in TABLE2_EXPERIMENTS:
            paper = specs[name].paper.get(var, {}).get(ind)
            ours = agg[name].get(f"{var}.{ind}")
            ratio = (ours["mean"] / paper) if (paper and ours) else float("nan")
            cells_md += [fmt(paper) if paper is not None else "-",
                         f"{fmt(ours['mean'])} ± {fmt(ours['std'])}" if ours else "-",
                         fmt(ratio)]
            cells_csv += ["" if paper is None else repr(paper), "" if not ours else repr(ours["mean"]),
                          "" if not math.isfinite(ratio) else repr(ratio)]
        md.append("| " + " | ".join(cells_md) + " |")
        csv_rows.append(cells_csv)
    return "\n".join(md), csv_rows


def study_table(studies: dict[str, dict[str, dict]], keys: list[tuple[str, str]]) -> str:
    """The studies as one Markdown table: mean ± sd over seeds of each ``(variable, indicator)`` of ``keys``."""
    lines = ["| study | experiment | runs | " + " | ".join(f"{v} {i}" for v, i in keys) + " |",
             "|---|---|---|" + "---|" * len(keys)]
    for study, per in studies.items():
        for name, a in per.items():
            if "error" in a:
                lines.append(f"| {study} | {name} | {a['n']} ok, {a['failed']} failed | "
                             + " | ".join("-" for _ in keys) + f" |\n|  |  | failure: {a['error']} |")
                continue
            cells = [f"{fmt(a[f'{v}.{i}']['mean'])} ± {fmt(a[f'{v}.{i}']['std'])}" for v, i in keys]
            runs = f"{a['n']}" + (f" (+{a['failed']} failed)" if a["failed"] else "")
            lines.append(f"| {study} | {name} | {runs} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def hypothesis3_section(main: dict[str, dict], studies: dict[str, dict[str, dict]]) -> str:
    """The hypothesis-3 study (:mod:`.hypothesis3`) next to Experiments 1b-4: a Markdown section."""
    rows = [(f"generator (40), {n}", main.get(n, {})) for n in TABLE2_EXPERIMENTS]
    rows += [(s.split(": ", 1)[1], per.get("exp1b", {})) for s, per in studies.items() if s.startswith("hypothesis3: ")]
    if len(rows) == len(TABLE2_EXPERIMENTS):
        return ""
    keys = [("e11", "mean"), ("u1", "mean"), ("u1", "std"), ("u1", "max"), ("dx2", "std")]

    def cell(a, k):
        v = a.get(k)
        return f"{fmt(v['mean'])} ± {fmt(v['std'])}" if v else "-"

    L = ["## Hypothesis 3: the third-order generator in the paper's closed loop\n",
         "Section 3.3.1 proposes a generator on the extended canonical model (one more integrator), so that the "
         "second derivative fed to (37) is an integrator's output rather than the noisy right side of (30), and "
         "leaves it untested. Here the tracking generator (`refshaper.track`, docs/tracker.md) replaces (40) and the "
         "filters, in the conditions of Experiments 1b-4 (noise variance 0.1 drawn every 1e-4 s, law (37), canonical "
         "plant (6)), with the limits of the design checks (v 4 m/s, a 58.8 m/s^2, jerk 4526 m/s^3). `dx2 std` is "
         "the std of the reference's second derivative on (7; 10) s; `omega_e` the fading predictor's bandwidth "
         "(rad/s) set through its white-snap intensity; `design` the default design (`track`'s defaults: predictor "
         f"\"{PREDICTOR}\", the rules from the limits, noise estimated online). Mean ± sd over the "
         "seeds. Checks: for (40) the design checks (29), (31), (18) of every run; for the tracker its velocity, "
         "acceleration and jerk limits.\n",
         "| generator | runs | " + " | ".join(f"{v} {i}" for v, i in keys) + " | checks hold |",
         "|---|---|" + "---|" * len(keys) + "---|"]
    for label, a in rows:
        if not a or "error" in a:
            L.append(f"| {label} | {a.get('error', 'not run') if a else 'not run'} |" + " |" * (len(keys) + 1))
            continue
        holds = "yes" if a.get("all_constraints_hold") else "no: " + ", ".join(a.get("constraint_failures", []))
        L.append(f"| {label} | {a['n']} | " + " | ".join(cell(a, f"{v}.{i}") for v, i in keys) + f" | {holds} |")
    e1b, e2 = main.get("exp1b", {}), main.get("exp2", {})
    h5 = studies.get("hypothesis3: tracker (omega_e=5)", {}).get("exp1b", {})
    if all("dx2.std" in a and "e11.mean" in a for a in (e1b, e2, h5)):
        L.append(
            f"\nAt a predictor bandwidth of 5 rad/s and no filter, the tracker's dx2 std is {_v(h5, 'dx2.std'):.3g} "
            f"m/s^2: {_v(e1b, 'dx2.std') / _v(h5, 'dx2.std'):.3g} times smaller than that of (40) without filters "
            f"(Experiment 1b, {_v(e1b, 'dx2.std'):.3g}) and {_v(h5, 'dx2.std') / _v(e2, 'dx2.std'):.3g} times that of "
            f"(40) behind the pre-filter (44) (Experiment 2, {_v(e2, 'dx2.std'):.3g}); its u1 std is "
            f"{_v(h5, 'u1.std'):.3g} ({_v(h5, 'u1.std') / _v(e2, 'u1.std'):.3g} times Experiment 2's), and its |e11| "
            f"mean {_v(h5, 'e11.mean'):.3g} m against {_v(e2, 'e11.mean'):.3g} m "
            f"({_v(e2, 'e11.mean') / _v(h5, 'e11.mean'):.3g} times smaller: the prediction removes the type-1 lag). "
            f"Its u1 max over (0; 5) is higher ({_v(h5, 'u1.max'):.3g} against {_v(e2, 'u1.max'):.3g}): from "
            "x2(0) = 0.01 m/s it catches the moving reference within its acceleration limit 3 g U = 58.8 m/s^2, "
            "which these loose limits make large.")
    hd = studies.get("hypothesis3: tracker (design)", {}).get("exp1b", {})
    if "dx2.std" in hd and "e11.mean" in hd:
        if PREDICTOR == "bank":
            why = ("the bank's own estimate is smooth (it learns the target's agility from the samples), but the "
                   "law's bandwidth, which the band rule sets from the jerk budget and these loose limits leave large, "
                   "passes the estimate's per-sample corrections on (docs/tracker.md, section 6, item 2)")
        else:
            why = ("the predictor is set for a target as agile as these limits allow and passes the noise on")
        L.append(f"\nAt the default design (`design`) the dx2 std is {_v(hd, 'dx2.std'):.3g} m/s^2 and the |e11| mean "
                 f"{_v(hd, 'e11.mean'):.3g} m: {why}; the rules are made for vehicle limits, not for the limits of the "
                 "design checks.")
    return "\n".join(L) + "\n"


def write_report(out_dir: Path, specs: dict[str, ExperimentSpec], summary, table2_md: str,
                 figures: dict[str, list[str]]) -> Path:
    """Write ``REPORT.md`` into ``out_dir`` from the aggregates of ``summary`` (a ``ReproduceSummary``), the
    Markdown of Table 2 and the figure paths per experiment; return its path."""
    main, studies = summary.main, summary.studies
    best, score = best_noise_period(studies, specs)
    mu_tc = studies.get("mu_as_time_constant", {})
    e1b, e2, e3, e4 = (main[n] for n in ("exp1b", "exp2", "exp3", "exp4"))
    det = main["deterministic"]
    L = []
    L.append("# refshaper reproduce: report\n")
    L.append(f"{summary.n_runs} closed-loop runs of 25 s at the paper's Euler step 1e-4 s, in {summary.seconds:.1f} s "
             "on this machine. Paper: Antipov, Kokunko, Krasnova, Utkin, *Sensors* 2022, 22(23), 9472.\n")
    L.append("## What the paper leaves open, and what we chose\n")
    L.append("| question | our choice | evidence (from this run) |\n|---|---|---|")
    noise_1b = specs["exp1b"].noise
    assert noise_1b is not None  # experiment 1b is a noisy one
    L.append(f"| noise sample period | {noise_1b.sample_period:g} s (a new draw every integration step) | "
             "u1 std match to Table 2 per period (mean abs log-ratio over 1b-4, lower is better): "
             + ", ".join(f"{p:g} s: {s:.2f}" for p, s in sorted(score.items()))
             + (f"; best: {best:g} s |" if best is not None else " |"))
    e2_tc = mu_tc.get("exp2", {})
    L.append("| mu_1 = 10, mu_2 = 20 | cutoff omega_c = mu (time constants 0.1 s and 0.05 s) | exp2 |e11| mean: "
             f"{_v(e2, 'e11.mean'):.3g} m with omega_c = 10 rad/s, {_v(e2_tc, 'e11.mean'):.3g} m with a 10 s time "
             f"constant (paper 0.81); exp2 u1 std: {_v(e2, 'u1.std'):.3g} vs {_v(e2_tc, 'u1.std'):.3g} (paper 0.02). "
             "A 10 s filter lags the 2 m/s ramp by about 20 m at steady state; only the cutoff reading keeps e11 "
             "near the paper's |")
    lit = studies.get("tau1_0=0", {}).get("exp2", {})
    L.append("| tau_1(0) of (44) | the useful chi(0) = (0, 100, 0) (the text says 0) | "
             f"exp2 u1 max over (0;5): {_v(e2, 'u1.max'):.3g} with tau_1(0) = chi(0), {_v(lit, 'u1.max'):.3g} with "
             f"tau_1(0) = 0 (paper 1.36); u1 mean over (2;5): {_v(e2, 'u1.mean'):.3g} and {_v(lit, 'u1.mean'):.3g} "
             "(paper 0.71). Started at 0, the filter drags the altitude channel of the generator down from 100 m for "
             "the first second, and the control peaks with it |")
    sw = studies.get("C_swapped_plant_at_rest", {})
    L.append("| plant initial state, C1/C2 | y1(0) = x1(0) = chi(0), y2(0) = x2(0) (V(0) = 0.017 m/s); C1, C2 as printed | "
             f"printed: 1b max|zeta11| {_v(e1b, 'zeta11.max_abs'):.2g} m (paper Max 4.3e-4), exp3 zeta11 std "
             f"{_v(e3, 'zeta11.std'):.2g} m (paper 5.3e-5). With C1, C2 exchanged and the plant at rest (y2(0) = 0): "
             f"1b max|zeta11| {_v(sw.get('exp1b', {}), 'zeta11.max_abs'):.2g} m, mean {_v(sw.get('exp1b', {}), 'zeta11.mean'):.2g} "
             f"(paper 1.1e-14), exp3 std {_v(sw.get('exp3', {}), 'zeta11.std'):.2g} m. Neither reading fits every "
             "zeta11 column; we keep the printed values. With the printed C (poles -0.084 and -167 1/s) any initial "
             "velocity mismatch leaves a slow tail far above the paper's means over (2;5) |")
    full = studies.get("plant=full", {})
    full_b = full.get("exp1b", {})
    L.append("| plant model | canonical form (6), as the figure captions say (\"closed-loop system (6), (37)\") | "
             f"full model (1): deterministic zeta11 mean {_v(full.get('deterministic', {}), 'zeta11.mean'):.2g} m "
             "(the Euler error of integrating (1) in its own coordinates); exp1b: "
             + (f"{full_b.get('failed', 0)} of {full_b.get('n', 0) + full_b.get('failed', 0)} runs leave the flight mode"
                if full_b else "not run") + " |")
    L.append("| metrics | Table 2 as the paper describes it: |e11|, |u1| absolute, zeta11 signed, corrected std, open windows | "
             "see the discussion on |u1| vs u1 below |\n")
    L.append("## Table 2\n")
    L.append(table2_md + "\n")
    L.append("## Discussion\n")
    L.append(
        f"* **Tracking error e11.** Our |e11| mean over (7;10) is {_v(e1b, 'e11.mean'):.3g} m in 1b and "
        f"{_v(e2, 'e11.mean'):.3g} m in 2 (paper 0.58 and 0.81). The noise-free steady state of (24) on the 2 m/s ramp "
        f"is {abs(ramp_tracking_error(specs['exp1b'].gains, 2.0)[0]):.3g} m for gains (43) and "
        f"{abs(ramp_tracking_error(specs['deterministic'].gains, 2.0)[0]):.3g} m for gains (39) "
        "(refshaper.methods.generator.steady_state.ramp_tracking_error); our deterministic "
        f"run reaches {_v(det, 'e11.max'):.3g} m, while the paper's text reports |e11| <= 0.256 m for (39). The paper's "
        "values are below the steady state that (24) implies, for both gain sets; we found no reading of sigma or of "
        "(30) that gives both. Our std of |e11| is small because x11 is smooth; the paper's std (0.30-0.31) and max "
        "(1.91-2.11) are of the size of the noise itself (sd 0.316), as if e11 had been computed against the noisy "
        f"reference. Computed that way ours are: 1b std {_v(e1b, 'e11_vs_received.std'):.3g}, max "
        f"{_v(e1b, 'e11_vs_received.max'):.3g}; 2 std {_v(e2, 'e11_vs_received.std'):.3g}, max "
        f"{_v(e2, 'e11_vs_received.max'):.3g} (the means do not change: {_v(e1b, 'e11_vs_received.mean'):.3g} and "
        f"{_v(e2, 'e11_vs_received.mean'):.3g}).")
    order_ours = sorted(("exp1b", "exp2", "exp3", "exp4"), key=lambda n: _v(main[n], "u1.std"))
    order_paper = sorted(("exp1b", "exp2", "exp3", "exp4"), key=lambda n: specs[n].paper["u1"]["std"])
    L.append(
        f"* **Control u1.** Ratios of u1 std to Experiment 1b, ours vs paper: exp2 "
        f"{_v(e2, 'u1.std') / _v(e1b, 'u1.std'):.3g} vs 0.020, exp3 {_v(e3, 'u1.std') / _v(e1b, 'u1.std'):.3g} vs "
        f"0.10, exp4 {_v(e4, 'u1.std') / _v(e1b, 'u1.std'):.3g} vs 0.020. Ordering from smoothest u1: ours "
        f"{' < '.join(order_ours)}, paper {' < '.join(order_paper)} (exp2 and exp4 tie in the paper). Filtering the "
        "reference (exp2) smooths the control more than filtering dx2 (exp3), as the paper concludes. The paper's u1 "
        "mean of 0.71 = sin(45 deg) in every experiment fits the signed mean: ours, signed, "
        f"{_v(e1b, 'u1_signed.mean'):.3g} (std {_v(e1b, 'u1_signed.std'):.3g}) in 1b, while the mean of |u1| is "
        f"{_v(e1b, 'u1.mean'):.3g} once the noise makes u1 change sign.")
    L.append(
        f"* **Plant error zeta11.** With the canonical form and a plant started on the generator, zeta11 is at "
        f"rounding level (mean {_v(e1b, 'zeta11.mean'):.2g} m in 1b) unless a post-filter makes the control law (47) "
        f"use tau2 instead of dx2 (exp3: std {_v(e3, 'zeta11.std'):.2g} m, paper 5.3e-5). We do not reproduce the "
        "paper's zeta11 max of 4.3e-4 m in (0;5) with the printed C1, C2; exchanged, with the plant at rest, it is "
        f"{_v(studies.get('C_swapped_plant_at_rest', {}).get('exp1b', {}), 'zeta11.max_abs'):.2g} m (see the first table).")
    L.append(
        "* **Limits.** Every run is checked against (29), (31) and the design limits (18) with V_bar = 4 m/s, U = 2, "
        "U_bar = 800 1/s (the paper gives no numbers; gains (39) satisfy (32)-(35) for these). Failures seen: "
        + "; ".join(f"{n}: {', '.join(a.get('constraint_failures', [])) or 'none'}" for n, a in main.items()) + ". "
        "The implied overload ||w|| = ||B^T (dx2 - a g)|| / g can exceed U although ||dx2|| <= 3 g U holds: (18) "
        "implies the acceleration bound from the overload bound, not the converse (docs/k2_bar.md).\n")
    L.append(hypothesis3_section(main, studies))
    L.append("## Studies\n")
    L.append("Each row: mean ± sd over the seeds of the study.\n")
    L.append(study_table(studies, _KEYS) + "\n")
    L.append("## Figures\n")
    for name, paths in figures.items():
        title = specs[name].title if name in specs else "Figure 19: the noise"
        L.append(f"### {title}\n")
        L += [f"![{p}]({p})" for p in paths]
        L.append("")
    p = out_dir / "REPORT.md"
    p.write_text("\n".join(L) + "\n", encoding="utf-8")
    return p
