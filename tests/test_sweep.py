"""refshaper.experiments.sweep and `refshaper sweep`: grids, aggregation, local vs Dask runs (identical for the same seeds)."""

import csv
import json
import math

import numpy as np
import pytest

from refshaper.output import html as html_report
from refshaper.cli import main
from refshaper.errors import InputError
from refshaper.experiments import load_experiment
from refshaper.experiments.sweep import INDICATORS, apply_parameters, grid_points, parse_grid, run_sweep, run_task

# exp2 shortened to the 10.5 s Table 2 needs, sampled at 1 ms (10 Euler steps of 1e-4 s per sample): fast
SHORT = load_experiment("exp2").with_changes(duration=10.5, dt=1e-3)


def short_toml(tmp_path):
    from importlib import resources

    text = (resources.files("refshaper.experiments") / "exp2.toml").read_text()
    lines = ["duration = 10.5" if l.startswith("duration") else "dt = 1e-3" if l.startswith("dt ") else l
             for l in text.splitlines()]
    path = tmp_path / "short.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_parse_grid():
    assert parse_grid(["gains.k1=1,2", "prefilter.cutoff=5:15:3"]) == {"gains.k1": [1.0, 2.0],
                                                                       "prefilter.cutoff": [5.0, 10.0, 15.0]}
    for bad in (["gains.k1"], ["nope=1"], ["gains.k1=a,b"], ["gains.k1=1", "gains.k1=2"], ["gains.k1=1:2:0"],
                ["gains.k1=inf"]):
        with pytest.raises(InputError):
            parse_grid(bad)


def test_grid_points_order():
    pts = grid_points({"a": [1, 2], "b": [3, 4, 5]})
    assert len(pts) == 6 and pts[0] == {"a": 1, "b": 3} and pts[-1] == {"a": 2, "b": 5}
    assert grid_points(None) == [{}]


def test_apply_parameters():
    s = apply_parameters(SHORT, {"gains.k1": 2.0, "prefilter.cutoff": 5.0, "noise.variance": 0.2,
                                 "noise.sample_period": 1e-3})
    assert s.gains.k1 == 2.0 and s.gains.m1 == SHORT.gains.m1
    assert s.prefilter.constant.time_constant == pytest.approx(0.2) and s.prefilter.tau0 == SHORT.prefilter.tau0
    assert s.noise.schedule == ((0.0, 0.2),) and s.noise.sample_period == 1e-3
    with pytest.raises(InputError, match="no postfilter"):
        apply_parameters(SHORT, {"postfilter.cutoff": 20.0})
    with pytest.raises(InputError, match="no noise"):
        apply_parameters(load_experiment("deterministic"), {"noise.variance": 0.1})


def test_task_is_deterministic_and_failures_are_recorded():
    a, b = run_task(SHORT, {}, 3), run_task(SHORT, {}, 3)
    assert a == b and a["error"] == "" and a["seed"] == 3
    assert run_task(SHORT, {}, 4)["e11_mean"] != a["e11_mean"]
    bad = run_task(SHORT, {"gains.k1": -1.0}, 0)  # Gains refuse it: recorded, not raised
    assert bad["error"] and math.isnan(bad["e11_mean"])


def test_local_pool_equals_in_process_and_summary():
    grid = {"prefilter.cutoff": [5.0, 10.0]}
    one = run_sweep(SHORT, seeds=[0, 1, 2], grid=grid, workers=1)
    two = run_sweep(SHORT, seeds=[0, 1, 2], grid=grid, workers=2)
    assert one.runs == two.runs and one.summary == two.summary
    assert len(one.runs) == 6 and one.info["points"] == 2 and one.info["failed"] == 0
    s = one.summary[1]
    x = np.array([r["u1_std"] for r in one.runs if r["prefilter.cutoff"] == 10.0])
    assert s["prefilter.cutoff"] == 10.0 and s["runs"] == 3
    assert s["u1_std__mean"] == pytest.approx(x.mean()) and s["u1_std__std"] == pytest.approx(x.std(ddof=1))
    assert s["u1_std__q50"] == pytest.approx(np.median(x))
    # the filter smooths the control more at the lower cutoff (Table 2 logic of Experiment 2)
    assert one.summary[0]["u1_std__mean"] < one.summary[1]["u1_std__mean"]


def test_dask_cluster_gives_identical_results():
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster:
        remote = run_sweep(SHORT, seeds=[5, 6], grid={"gains.k1": [1.5, 2.0]}, scheduler=cluster.scheduler_address)
    local = run_sweep(SHORT, seeds=[5, 6], grid={"gains.k1": [1.5, 2.0]}, workers=2)
    assert remote.info["runner"] == "dask" and remote.info["workers"] == 1
    assert remote.runs == local.runs and remote.summary == local.summary


def test_unreachable_scheduler_is_input_error(monkeypatch):
    pytest.importorskip("dask.distributed")
    monkeypatch.setattr("refshaper.experiments.tasks.CONNECT_TIMEOUT", "1s")
    with pytest.raises(InputError, match="Dask scheduler"):
        run_sweep(SHORT, seeds=[0], scheduler="tcp://127.0.0.1:1", workers=1)


def test_cli_writes_csv_plot_and_json(tmp_path, capsys):
    out = tmp_path / "sw"
    rc = main(["sweep", str(short_toml(tmp_path)), "--seeds", "2", "--seed-start", "10", "--param",
               "noise.variance=0.05,0.1", "--out", str(out), "--workers", "2", "--no-progress"])
    assert rc == 0
    page = ["report.html"] if html_report.available() else []  # written by default when plotly is installed
    assert sorted(p.name for p in out.iterdir()) == page + ["runs.csv", "summary.csv", "sweep.json", "sweep.png"]
    rows = list(csv.DictReader(open(out / "runs.csv")))
    assert [int(r["seed"]) for r in rows] == [10, 11, 10, 11]
    assert set(INDICATORS) <= set(rows[0])
    summary = list(csv.DictReader(open(out / "summary.csv")))
    assert len(summary) == 2 and float(summary[0]["u1_std__mean"]) < float(summary[1]["u1_std__mean"])
    info = json.loads((out / "sweep.json").read_text())
    assert info["tasks"] == 4 and info["grid"] == {"noise.variance": [0.05, 0.1]}
    assert "4 runs" in capsys.readouterr().err


@pytest.mark.parametrize("args, match", [(["--param", "bogus=1"], "unknown parameter"), (["--seeds", "0"], "--seeds"),
                                          (["--param", "postfilter.cutoff=5"], "no postfilter")])
def test_cli_bad_input_exit_2(tmp_path, capsys, args, match):
    rc = main(["sweep", "exp2", "--out", str(tmp_path / "x"), "--no-progress", *args])
    err = capsys.readouterr().err
    assert rc == 2 and match in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x").exists()


def test_cli_refuses_non_empty_out_without_force(tmp_path, capsys):
    out = tmp_path / "full"
    out.mkdir()
    (out / "keep.txt").write_text("x")
    rc = main(["sweep", str(short_toml(tmp_path)), "--seeds", "1", "--out", str(out), "--workers", "1",
               "--no-progress", "--no-plot"])
    assert rc == 2 and "--force" in capsys.readouterr().err and (out / "keep.txt").exists()
