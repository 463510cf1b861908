"""Result files of a comparison: ``results.csv`` (one row per scenario, seed and method), ``results.md`` (mean +- sd
over seeds, the best method and those tied with it, the Pareto fronts, the targets) and the "which method when"
verdict, derived from the measured numbers only.

Only formatting and pure summaries here; the numbers come from :func:`refshaper.compare.comparison.compare`.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path
from collections.abc import Iterable, Sequence

import numpy as np

from ..output.markdown import replace_block
from . import METHODS, OURS
from .comparison import FLIGHT_COLUMNS, METRIC_COLUMNS, MethodResult
from .error_metrics import intervals_overlap, pareto_front
from .scenarios import NOISY_SCENARIOS, Scenario

__all__ = ["write_csv", "write_markdown", "CSV_COLUMNS", "Summary", "summarise", "best_and_tied", "pareto_methods",
           "verdict", "targets", "update_docs", "VIOLATION_COLUMNS", "overview_table"]

CSV_COLUMNS = ("scenario", "seed", "method") + METRIC_COLUMNS + FLIGHT_COLUMNS + ("params", "note")
VIOLATION_COLUMNS = ("v_violations", "a_violations", "j_violations")


def _params_text(params: dict) -> str:
    return json.dumps({k: (round(v, 6) if isinstance(v, float) else v) for k, v in params.items()}, sort_keys=True)


def _num(v) -> str:
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if v is None or not math.isfinite(v):
        return "nan"
    return f"{v:.6g}"


def _fmt(v, digits: int = 3) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return f"{v:.{digits}g}"


def write_csv(path: Path, results: Sequence[MethodResult]) -> None:
    """One row per (scenario, seed, method), one column per metric (NaN where not applicable)."""
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(CSV_COLUMNS)
        for r in results:
            w.writerow([r.scenario, r.seed, r.method]
                       + [_num(r.metrics.get(c, math.nan)) for c in METRIC_COLUMNS + FLIGHT_COLUMNS]
                       + [_params_text(r.params), r.note])


# --- summaries over seeds -------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Summary:
    """One method on one scenario over its seeds: mean and sample sd of each metric, and the verdicts."""

    scenario: str
    method: str
    seeds: int
    mean: dict[str, float]
    sd: dict[str, float]
    #: Zero velocity, acceleration and jerk violations on every seed of the held-out signal.
    within_limits: bool
    ran: bool
    note: str = ""


def summarise(results: Iterable[MethodResult]) -> list[Summary]:
    """Per (scenario, method), in first-seen order: mean and sd (ddof 1; 0 for one seed) of every metric."""
    groups: dict[tuple[str, str], list[MethodResult]] = {}
    for r in results:
        groups.setdefault((r.scenario, r.method), []).append(r)
    out = []
    for (sc, m), rows in groups.items():
        ran = [r for r in rows if not r.note.startswith("not run")]
        mean, sd = {}, {}
        for c in METRIC_COLUMNS + FLIGHT_COLUMNS:
            vals = np.array([float(r.metrics.get(c, math.nan)) for r in ran], dtype=float)
            vals = vals[np.isfinite(vals)]
            mean[c] = float(vals.mean()) if vals.size else math.nan
            sd[c] = float(vals.std(ddof=1)) if vals.size > 1 else 0.0
        within = bool(ran) and all(all(r.metrics.get(c, 0) == 0 for c in VIOLATION_COLUMNS) for r in ran)
        out.append(Summary(sc, m, len(rows), mean, sd, within, bool(ran), rows[0].note if not ran else ""))
    return out


def best_and_tied(summaries: Sequence[Summary], scenario: str, metric: str = "rmse_dx") -> tuple[str | None, list[str]]:
    """The method with the smallest mean ``metric`` among those within the limits on every seed, and the methods
    whose mean +- sd interval overlaps the best one's (ties at this spread)."""
    rows = [s for s in summaries if s.scenario == scenario and s.ran and s.within_limits
            and math.isfinite(s.mean.get(metric, math.nan))]
    if not rows:
        return None, []
    best = min(rows, key=lambda s: s.mean[metric])
    tied = [s.method for s in rows if s is not best
            and intervals_overlap(best.mean[metric], best.sd[metric], s.mean[metric], s.sd[metric])]
    return best.method, tied


def pareto_methods(summaries: Sequence[Summary], scenario: str, x: str = "rmse_dx", y: str = "roughness") -> list[str]:
    """Methods whose mean ``(x, y)`` no other method's dominates (both minimised), on one scenario."""
    rows = [s for s in summaries if s.scenario == scenario and s.ran
            and math.isfinite(s.mean.get(x, math.nan)) and math.isfinite(s.mean.get(y, math.nan))]
    if not rows:
        return []
    front = pareto_front([[s.mean[x], s.mean[y]] for s in rows])
    return [s.method for s, f in zip(rows, front) if f]


def _category(sc: Scenario) -> str:
    if sc.tight:
        return "tight limits (the reference breaks them)"
    if sc.kind == "real":
        return "real records"
    if sc.name.startswith("mission_"):
        return "missions (clean polylines)"
    return "noisy reference" if sc.name in NOISY_SCENARIOS or sc.kind == "noisy" else "clean reference"


def verdict(summaries: Sequence[Summary], scenarios: Sequence[Scenario]) -> list[tuple[str, str, str, str]]:
    """The "which method when" table: per category of scenario, the method best within the limits most often on
    dx error (ties counted), on acceleration roughness, and the smoothest control in closed loop (where flown)."""
    cats: dict[str, list[str]] = {}
    for sc in scenarios:
        cats.setdefault(_category(sc), []).append(sc.name)
    rows = []
    for cat, names in cats.items():
        counts: dict[str, dict[str, float]] = {"rmse_dx": {}, "roughness": {}, "u_std": {}}
        for metric in counts:
            for name in names:
                best, tied = best_and_tied(summaries, name, metric)
                for m in ([best] if best else []) + tied:
                    counts[metric][m] = counts[metric].get(m, 0) + (1.0 if m == best else 0.5)

        def top(d: dict[str, float]) -> str:
            if not d:
                return "-"
            hi = max(d.values())
            return ", ".join(sorted(m for m, v in d.items() if v == hi))

        rows.append((cat, top(counts["rmse_dx"]), top(counts["roughness"]), top(counts["u_std"])))
    return rows


def targets(summaries: Sequence[Summary], scenarios: Sequence[Scenario]) -> list[tuple[str, bool, str]]:
    """The comparison's targets (issue 12: the Pareto front, dx within 1.1 x, no violation, the closed loop), evaluated on the measured summaries: (target, met, evidence)."""
    noisy = [sc.name for sc in scenarios if sc.kind == "noisy"]
    out = []
    for name in noisy:
        front = pareto_methods(summaries, name)
        out.append((f"{name}: tracker on the Pareto front (dx RMSE, roughness)", "tracker" in front,
                    "front: " + ", ".join(front)))
        best, _ = best_and_tied(summaries, name)
        rows = {s.method: s for s in summaries if s.scenario == name}
        if best and "tracker" in rows and rows["tracker"].ran:
            ratio = rows["tracker"].mean["rmse_dx"] / rows[best].mean["rmse_dx"]
            out.append((f"{name}: tracker dx RMSE within 1.1 x the best within the limits ({best})", ratio <= 1.1,
                        f"ratio {ratio:.3g}"))
    clean_everywhere: dict[str, bool] = {}
    for s in summaries:
        if s.ran:
            clean_everywhere[s.method] = clean_everywhere.get(s.method, True) and s.within_limits
    only = [m for m, ok in clean_everywhere.items() if ok]
    out.append(("the tracker is the only method with zero violations on every seed of every scenario",
                only == ["tracker"], "within the limits everywhere: " + (", ".join(only) or "none")))
    flown = [sc.name for sc in scenarios if sc.kind == "noisy" and sc.name.startswith("paper_")]
    for name in flown:
        flown_rows = [s for s in summaries
                      if s.scenario == name and s.ran and math.isfinite(s.mean.get("u_std", math.nan))]
        if flown_rows:
            smooth = min(flown_rows, key=lambda s: s.mean["u_std"])
            ok = [s for s in flown_rows if s.within_limits]
            smooth_ok = min(ok, key=lambda s: s.mean["u_std"]) if ok else None
            evidence = f"lowest control std: {smooth.method} ({smooth.mean['u_std']:.3g})"
            if smooth_ok is not None and smooth_ok is not smooth:
                evidence += (f"; among the methods within the limits: {smooth_ok.method} "
                             f"({smooth_ok.mean['u_std']:.3g})")
            out.append((f"{name}: the smoothest control in closed loop is one of refshaper's generators",
                        smooth.method in OURS, evidence))
    return out


def _cell(s: Summary, metric: str, digits: int = 3) -> str:
    m, sd = s.mean.get(metric, math.nan), s.sd.get(metric, math.nan)
    if not math.isfinite(m):
        return "-"
    return _fmt(m, digits) if s.seeds == 1 or not sd else f"{_fmt(m, digits)} ± {_fmt(sd, 2)}"


_OVERVIEW_TITLES = {"rmse_dx": "dx RMSE", "roughness": "roughness of ddx (total variation per sample, m/s^2)",
                    "u_std": "closed loop: std of the control u of (37) (flown scenarios only)"}


def overview_table(summaries: Sequence[Summary], scenarios: Sequence[Scenario], metric: str) -> str:
    """One metric, methods down, scenarios across (mean over the seeds): **bold** the best within the limits,
    a trailing ``*`` where the method broke a limit on some seed. Scenarios without the metric are left out."""
    names = [sc.name for sc in scenarios
             if any(s.scenario == sc.name and s.ran and math.isfinite(s.mean.get(metric, math.nan)) for s in summaries)]
    if not names:
        return ""
    cells = {(s.scenario, s.method): s for s in summaries}
    best = {}
    for n in names:
        ok = [s for s in summaries if s.scenario == n and s.ran and s.within_limits
              and math.isfinite(s.mean.get(metric, math.nan))]
        best[n] = min(ok, key=lambda s: s.mean[metric]).method if ok else None
    methods = [m for m in METHODS if any((n, m) in cells for n in names)]
    out = [f"{_OVERVIEW_TITLES.get(metric, metric)}:", "", "| method | " + " | ".join(names) + " |",
           "|---|" + "---|" * len(names)]
    for m in methods:
        row = []
        for n in names:
            s = cells.get((n, m))
            if s is None or not s.ran:
                row.append("-")
                continue
            v = _fmt(s.mean.get(metric, math.nan), 3)
            v = f"**{v}**" if best[n] == m else v
            row.append(v + ("" if s.within_limits else "*"))
        out.append(f"| {m} | " + " | ".join(row) + " |")
    return "\n".join(out)


def write_markdown(path: Path, results: Sequence[MethodResult], scenarios: Iterable[Scenario], *,
                   skipped: Sequence[str] = (), header: Sequence[str] = ()) -> str:
    """Readable tables, one per scenario (mean +- sd over seeds), the targets and the verdict; returns the verdict
    section's text (also written at the end of the file)."""
    scenarios = list(scenarios)
    summaries = summarise(results)
    lines = ["# Comparison: refshaper's generators against the baselines", ""] + list(header) + [""]
    if skipped:
        lines += ["Skipped:", ""] + [f"- {s}" for s in skipped] + [""]
    lines += [
        "Columns (mean ± sd over the seeds): RMSE of x, dx, ddx against the truth; lag = delay best aligning dx with",
        "the truth (s); roughness = total variation of ddx per sample (m/s^2); v/a/j = samples breaking the scenario's",
        "velocity, acceleration, jerk limits on the held-out signal (jerk = numpy.gradient of ddx); closed loop (the",
        "paper's scenarios): std and peak of the control u of (37) on model (1), its peak against U, its rate's peak",
        "against U_bar, and the RMS distance of the flown path from the true one (m); on the missions the point-mass",
        "multicopter (PX4's gains and limits) flies it: u is its thrust in g, the peak against its largest thrust, no",
        "rate limit. Marks: **best** = smallest dx",
        "RMSE among the methods within the limits on every seed; (tied) = its interval overlaps the best's; "
        "*outside limits* = broke a limit on some seed; P = on the Pareto front of (dx RMSE, roughness).",
        "",
    ]
    by_scenario: dict[str, list[Summary]] = {}
    for s in summaries:
        by_scenario.setdefault(s.scenario, []).append(s)
    for sc in scenarios:
        rows = sorted(by_scenario.get(sc.name, []), key=lambda s: METHODS.index(s.method) if s.method in METHODS else 99)
        best, tied = best_and_tied(summaries, sc.name)
        front = pareto_methods(summaries, sc.name)
        lim = sc.limits
        assert lim is not None  # Scenario.__post_init__ fills it in
        lines += [f"## {sc.name}: {sc.description}", ""]
        lines += [f"- {n}" for n in sc.notes]
        lines += [f"- limits: v {_fmt(np.min(lim.v_max), 4)} m/s, a {_fmt(np.min(lim.accel_max), 4)} m/s^2, "
                  f"jerk {_fmt(np.min(lim.jerk_max), 4)} m/s^3; {sc.n_samples} samples; "
                  f"{rows[0].seeds if rows else 0} seed(s); Pareto plot: pareto_{sc.name}.png", ""]
        flown = any(math.isfinite(s.mean.get("u_std", math.nan)) for s in rows)
        head = "| method | mark | rmse x | rmse dx | rmse ddx | lag (s) | roughness | v / a / j viol |"
        sep = "|---|---|---|---|---|---|---|---|"
        if flown:
            head += " u std | u peak / U | du/dt peak / U_bar | path RMS (m) |"
            sep += "---|---|---|---|"
        lines += [head + " parameters |", sep + "---|"]
        for s in rows:
            if not s.ran:
                lines.append(f"| {s.method} | {s.note} |" + " |" * (head.count("|") - 2))
                continue
            mark = "**best**" if s.method == best else ("(tied)" if s.method in tied else "")
            if not s.within_limits:
                mark = (mark + " " if mark else "") + "*outside limits*"
            if s.method in front:
                mark += " P"
            viol = " / ".join(_fmt(s.mean[c], 3) for c in VIOLATION_COLUMNS)
            row = (f"| {s.method} | {mark} | {_cell(s, 'rmse_x')} | {_cell(s, 'rmse_dx')} | {_cell(s, 'rmse_ddx')} | "
                   f"{_cell(s, 'lag_dx_s')} | {_cell(s, 'roughness')} | {viol} |")
            if flown:
                row += (f" {_cell(s, 'u_std')} | {_cell(s, 'u_peak_over_U')} | {_cell(s, 'u_rate_peak_over_U_bar')} | "
                        f"{_cell(s, 'path_rms_m')} |")
            params = next((r.params for r in results if r.scenario == s.scenario and r.method == s.method), {})
            lines.append(row + f" `{_params_text(params)}` |")
        lines.append("")
    overview = [overview_table(summaries, scenarios, m) for m in ("rmse_dx", "roughness", "u_std")]
    tg = targets(summaries, scenarios)
    lines += [f"## Targets: {sum(ok for _, ok, _ in tg)} of {len(tg)} met", "", "| target | met | evidence |",
              "|---|---|---|"] + [f"| {d} | {'yes' if ok else '**no**'} | {e} |" for d, ok, e in tg] + [""]
    verdict_text = "\n".join(["| when | lowest dx error within the limits | smoothest acceleration within the limits "
                              "| smoothest control in closed loop |", "|---|---|---|---|"]
                             + [f"| {c} | {a} | {b} | {d} |" for c, a, b, d in verdict(summaries, scenarios)])
    lines += ["## Which method when (derived from the tables above)", "", verdict_text, "",
              "Each cell names the method best within the limits on that column in most scenarios of the row "
              "(a tie counts half); methods that broke a limit on some seed are not eligible."]
    start = lines.index(f"## Targets: {sum(ok for _, ok, _ in tg)} of {len(tg)} met")
    lines[start:start] = ["## Overview (mean over the seeds)", ""] + [t for o in overview for t in (o, "")]
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")
    return "\n".join(lines[start:])


def update_docs(path: Path, text: str, marker: str = "compare") -> None:
    """Replace the text between ``<!-- marker:begin -->`` and ``<!-- marker:end -->`` of a Markdown file (appended
    when the markers are absent)."""
    replace_block(path, marker, text)
