"""report.html and the output options of the commands, without a browser: the page is self-contained, the
decimation rule is applied and stated, a missing optional package is handled as documented (refshaper.commands),
``--format parquet`` keeps every table's columns and values, and outputs stay all-or-nothing."""

from __future__ import annotations

import re
import sys

import numpy as np
import pytest

from conftest import SHARED_DATA
from refshaper.output import html as html_report
from refshaper.cli import main
from refshaper.output.html import MAX_POINTS, HtmlPage, Panel, Trace, Trace3D, decimation

BOX = SHARED_DATA / "missions" / "px4_MC_mission_box.plan"
needs_plotly = pytest.mark.skipif(not html_report.available(), reason="plotly is not installed (refshaper[report])")


@pytest.fixture
def csv_mission(tmp_path):
    p = tmp_path / "wp.csv"
    p.write_text("x,y,z\n0,0,10\n30,0,10\n30,20,10\n")
    return p


def test_decimation_rule():
    assert decimation(MAX_POINTS).every == 1 and decimation(MAX_POINTS).text() == ""
    d = decimation(10 * MAX_POINTS + 1)
    assert d.every == 11
    idx = d.index
    assert idx[0] == 0 and idx[-1] == d.n - 1 and np.all(np.diff(idx[:-1]) == 11) and len(idx) <= MAX_POINTS + 1
    assert f"every 11th of {d.n} samples" in d.text()


@needs_plotly
def test_page_is_self_contained_and_states_the_decimation(tmp_path):
    page = HtmlPage("demo <page>", intro="an `intro`")
    page.section("Tables")
    page.table(["quantity", "value", "verdict"], [["speed", "1.0", "ok"], ["jerk", "9", "EXCEEDED"]],
               caption="limits")
    t = np.linspace(0.0, 10.0, 25_001)
    page.plot(t, [Panel("x (m)", [Trace("x", np.sin(t)), Trace("y", np.cos(t), visible="legendonly")],
                        lines=[("max", 1.0)])], caption="a long curve")
    page.path3d([Trace3D("path", np.column_stack([t, np.sin(t), np.cos(t)]))], caption="a path")
    assert page.n_figures == 2
    text = page.write(tmp_path / "r.html").read_text(encoding="utf-8")
    assert "<title>demo &lt;page&gt;</title>" in text and "<code>intro</code>" in text
    assert re.search(r"<script[^>]+src=", text) is None  # nothing loaded from elsewhere
    assert 'http-equiv="Content-Security-Policy"' in text and "default-src 'none'" in text
    assert "MathJax" not in text.split("</head>")[1]
    assert text.count("Plotly.newPlot") == 2 and "window.refshaperFigures = 2" in text
    assert '"showSendToCloud": false' in text or '"showSendToCloud":false' in text
    assert "Shown: every 7th of 25001 samples, and the last (3573 points per curve)." in text
    assert "k = ceil(n / 4000)" in text
    assert 'class="ok">ok<' in text and 'class="bad">EXCEEDED<' in text


def test_missing_plotly_says_it_is_a_dependency(monkeypatch):
    monkeypatch.setitem(sys.modules, "plotly.io", None)
    with pytest.raises(ImportError, match=r'a dependency of refshaper, is not installed .*pip install "plotly>=6.0"'):
        HtmlPage("x").to_html()


# --- the commands ------------------------------------------------------------------------------------------
@needs_plotly
def test_smooth_writes_report_html_with_the_rest(tmp_path, csv_mission):
    out = tmp_path / "o"
    assert main(["smooth", str(csv_mission), "--out", str(out), "--no-plots"]) == 0
    files = {p.name for p in out.iterdir()}
    assert {"report.html", "reference.csv", "limits.md", "limits.json", "waypoints.csv"} <= files
    text = (out / "report.html").read_text(encoding="utf-8")
    assert "Limits" in text and "3-D path" in text and "Figure 2." in text


def test_without_plotly_the_rest_is_written_with_one_warning(tmp_path, csv_mission, monkeypatch, capsys):
    monkeypatch.setattr(html_report, "available", lambda: False)
    out = tmp_path / "o"
    assert main(["smooth", str(csv_mission), "--out", str(out), "--no-plots"]) == 0
    assert not (out / "report.html").exists() and (out / "reference.csv").exists()
    err = capsys.readouterr().err
    assert err.count("report.html not written") == 1 and html_report.MISSING in err


@pytest.mark.parametrize("command", [
    ["smooth", "{mission}", "--no-plots"],
    ["compare", "--scenario", "paper_clean", "--budget", "1", "--quiet"],
    ["sweep", "deterministic", "--no-progress"],
    ["reproduce", "--seeds", "2"],
])
def test_html_asked_for_without_plotly_is_refused_before_any_work(tmp_path, csv_mission, monkeypatch, capsys,
                                                                 command):
    monkeypatch.setattr(html_report, "available", lambda: False)
    out = tmp_path / "o"
    argv = [a.replace("{mission}", str(csv_mission)) for a in command]
    assert main([*argv, "--out", str(out), "--html"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].endswith(f"--html: {html_report.MISSING}")
    assert not out.exists() and list(tmp_path.glob(".o*")) == []


def test_no_html_writes_no_page_and_says_nothing(tmp_path, csv_mission, capsys):
    out = tmp_path / "o"
    assert main(["smooth", str(csv_mission), "--out", str(out), "--no-plots", "--no-html"]) == 0
    assert not (out / "report.html").exists()
    assert "report.html" not in capsys.readouterr().err


def test_unknown_format_is_one_line_exit_2(tmp_path, csv_mission, capsys):
    out = tmp_path / "o"
    with pytest.raises(SystemExit) as exc:
        main(["smooth", str(csv_mission), "--out", str(out), "--format", "xlsx"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "invalid choice: 'xlsx'" in err[0] and not out.exists()


@pytest.mark.parametrize("missing", ["pandas", "pyarrow"])
def test_parquet_without_its_packages_is_refused_before_any_work(tmp_path, csv_mission, monkeypatch, capsys,
                                                                missing):
    monkeypatch.setitem(sys.modules, missing, None)
    out = tmp_path / "o"
    assert main(["smooth", str(csv_mission), "--out", str(out), "--format", "parquet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"optional package {missing}" in err[0] and 'pip install "refshaper[data]"' in err[0]
    assert not out.exists()


def test_parquet_tables_hold_the_csv_columns_and_values(tmp_path, csv_mission):
    pd = pytest.importorskip("pandas")
    pytest.importorskip("pyarrow")
    a, b = tmp_path / "csv", tmp_path / "pq"
    assert main(["smooth", str(csv_mission), "--out", str(a), "--no-plots", "--no-html"]) == 0
    assert main(["smooth", str(csv_mission), "--out", str(b), "--no-plots", "--no-html", "--format", "parquet"]) == 0
    assert not list(b.glob("*.csv"))
    for name in ("reference", "waypoints"):
        pd.testing.assert_frame_equal(pd.read_parquet(b / f"{name}.parquet"), pd.read_csv(a / f"{name}.csv"))


def test_run_command_takes_the_format_too(tmp_path):
    pytest.importorskip("pyarrow")
    pd = pytest.importorskip("pandas")
    out = tmp_path / "r"
    assert main(["run", "deterministic", "--out", str(out), "--no-figures", "--every", "500", "--format",
                 "parquet"]) == 0
    df = pd.read_parquet(out / "timeseries.parquet")
    assert list(df.columns[:4]) == ["t", "chi_1", "chi_2", "chi_3"] and len(df) == 501  # 25 s at 1e-4 s, every 500th sample


@needs_plotly
def test_a_failing_report_leaves_nothing(tmp_path, csv_mission, monkeypatch):
    import refshaper.missions.outputs as cmd  # the writers of smooth's files (the command only wires them)

    def broken(path, result):
        raise RuntimeError("boom")

    monkeypatch.setattr(cmd, "write_mission_html", broken)
    out = tmp_path / "o"
    with pytest.raises(RuntimeError):
        main(["smooth", str(csv_mission), "--out", str(out), "--no-plots"])
    assert not out.exists() and [p.name for p in tmp_path.iterdir()] == ["wp.csv"]
