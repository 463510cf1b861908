"""The comparison's report on hand-made results: spread over seeds, best and tied, Pareto methods, the overview,
the targets and the "which method when" verdict follow from the numbers given, not from the method names."""

from __future__ import annotations

import math

import numpy as np
import pytest

from refshaper.compare import comparison_report as rep
from refshaper.compare.comparison import FLIGHT_COLUMNS, METRIC_COLUMNS, MethodResult
from refshaper.compare.scenarios import COMPARISON_BOUNDS, Scenario


def _row(scenario, method, seed, dx, rough, *, a_viol=0, u_std=math.nan):
    m = {c: 0.0 for c in METRIC_COLUMNS + FLIGHT_COLUMNS}
    m.update(rmse_dx=dx, roughness=rough, a_violations=float(a_viol), u_std=u_std)
    return MethodResult(scenario, method, m, seed=seed)


def _scenario(name, kind="noisy"):
    t = np.arange(3) * 0.01
    z = np.zeros((3, 3))
    return Scenario(name, name, t, z, z, z, z, COMPARISON_BOUNDS, kind=kind)


RESULTS = (
    # paper_noisy: kalman best (0.50 +- 0.01), tracker tied (0.52 +- 0.02), hgo breaks a limit on one seed
    [_row("paper_noisy", "kalman", s, 0.50 + 0.01 * (-1) ** s, 0.08, u_std=0.6) for s in range(4)]
    + [_row("paper_noisy", "tracker", s, 0.52 + 0.02 * (-1) ** s, 0.05, u_std=0.5) for s in range(4)]
    + [_row("paper_noisy", "hgo", s, 0.30, 0.01, a_viol=int(s == 2), u_std=0.3) for s in range(4)]
    + [_row("paper_noisy", "generator_any", s, 0.90, 0.02, u_std=0.4) for s in range(4)]
    + [MethodResult("paper_noisy", "ruckig", {c: math.nan for c in METRIC_COLUMNS + FLIGHT_COLUMNS},
                    note="not run: ruckig missing")]
)


def test_summaries_mean_and_sample_sd():
    s = {x.method: x for x in rep.summarise(RESULTS)}
    assert s["kalman"].mean["rmse_dx"] == pytest.approx(0.50)
    assert s["kalman"].sd["rmse_dx"] == pytest.approx(np.std([0.51, 0.49, 0.51, 0.49], ddof=1))
    assert s["kalman"].seeds == 4 and s["kalman"].within_limits
    assert not s["hgo"].within_limits  # one violating seed is enough
    assert not s["ruckig"].ran and s["ruckig"].note.startswith("not run")


def test_best_tied_and_pareto_use_only_the_numbers():
    summ = rep.summarise(RESULTS)
    best, tied = rep.best_and_tied(summ, "paper_noisy")
    assert best == "kalman" and tied == ["tracker"]  # hgo is more accurate but broke a limit: not eligible
    # the Pareto methods (dx RMSE, roughness) include limit breakers: hgo dominates every other point
    assert rep.pareto_methods(summ, "paper_noisy") == ["hgo"]


def test_overview_targets_and_verdict():
    summ = rep.summarise(RESULTS)
    scen = [_scenario("paper_noisy")]
    table = rep.overview_table(summ, scen, "rmse_dx")
    assert "| kalman | **0.5** |" in table and "| hgo | 0.3* |" in table and "| ruckig | - |" in table
    tg = {d: (ok, e) for d, ok, e in rep.targets(summ, scen)}
    ok, ev = tg["paper_noisy: tracker dx RMSE within 1.1 x the best within the limits (kalman)"]
    assert ok and ev == "ratio 1.04"
    assert not tg["paper_noisy: tracker on the Pareto front (dx RMSE, roughness)"][0]
    ok, ev = tg["paper_noisy: the smoothest control in closed loop is one of refshaper's generators"]
    assert not ok and ev.startswith("lowest control std: hgo (0.3)")
    assert "among the methods within the limits: generator_any (0.4)" in ev
    only = tg["the tracker is the only method with zero violations on every seed of every scenario"]
    assert not only[0] and "kalman" in only[1]
    (cat, dx_best, rough_best, u_best), = rep.verdict(summ, scen)
    assert cat == "noisy reference" and dx_best == "kalman" and rough_best == "generator_any"
    assert u_best == "generator_any"


def test_update_docs_replaces_only_the_marked_block(tmp_path):
    doc = tmp_path / "d.md"
    doc.write_text("intro\n<!-- compare:begin -->\nold\n<!-- compare:end -->\noutro\n")
    rep.update_docs(doc, "new")
    assert doc.read_text() == "intro\n<!-- compare:begin -->\nnew\n<!-- compare:end -->\noutro\n"
    other = tmp_path / "e.md"
    other.write_text("text\n")
    rep.update_docs(other, "block")
    assert other.read_text() == "text\n\n<!-- compare:begin -->\nblock\n<!-- compare:end -->\n"


def test_a_benchmark_block_is_rewritten_in_place_appended_under_a_heading_or_refused(tmp_path):
    from refshaper.output.markdown import replace_block
    from refshaper.errors import InputError

    doc = tmp_path / "b.md"
    doc.write_text("a\n<!-- x:begin -->\n1\n<!-- x:end -->\nb\n<!-- y:begin -->\n2\n<!-- y:end -->\n")
    replace_block(doc, "x", "one", append=False)  # only its own block, the others kept
    assert doc.read_text() == "a\n<!-- x:begin -->\none\n<!-- x:end -->\nb\n<!-- y:begin -->\n2\n<!-- y:end -->\n"
    replace_block(doc, "z", "three", heading="## Z")
    assert doc.read_text().endswith("\n\n## Z\n\n<!-- z:begin -->\nthree\n<!-- z:end -->\n")
    with pytest.raises(InputError, match="no <!-- w:begin -->"):
        replace_block(doc, "w", "four", append=False)
