"""Progress at the level of the work (refshaper.experiments.progress): units reported from inside a task move the
bar, in this process and from the workers of the local pool; the commands show it, with an ETA, and say their
phases' times in their summary line; ``--no-progress`` silences the bar."""

from __future__ import annotations

import time

import numpy as np

from refshaper.cli import main
from refshaper.experiments import progress
from refshaper.experiments.tasks import run_tasks


def _work(n: int) -> int:
    with progress.share(n) as step:
        for _ in range(n - 1):  # one unit short: leaving the block reports it
            time.sleep(0.01)
            step()
    return n


def test_units_inside_one_task_move_the_bar_in_process():
    with progress.bar(7, "t", "unit", True) as b:
        assert _work(7) == 7
        assert b.n == 7
    progress.advance()  # outside a bar: nothing happens


def test_the_pool_workers_report_their_units(capsys):
    out = run_tasks(_work, [3, 4, 5], workers=2, progress=True, units=[3, 4, 5], unit="candidate", desc="w")
    assert out.results == [3, 4, 5]
    err = capsys.readouterr().err
    assert "12/12" in err and "candidate" in err


def test_phases_in_order_with_their_times():
    ph = progress.Phases()
    with ph("tuning"):
        pass
    ph.add("evaluation", 2.4)
    ph.add("tuning", 1.0)
    assert ph.summary(total=4.0) == "4 s: tuning 1 s, evaluation 2 s"


def _record(tmp_path):
    t = np.arange(0.0, 8.0, 0.01)
    p = tmp_path / "r.csv"
    np.savetxt(p, np.column_stack([t, t, np.sin(t), np.full_like(t, 5.0)]), delimiter=",", header="t,x,y,z",
               comments="")
    return p


def test_compare_counts_candidates_and_gives_its_phases(tmp_path, capsys):
    rec = _record(tmp_path)
    argv = ["compare", "--input", str(rec), "--budget", "2", "--methods", "tracker,kalman", "--no-html"]
    assert main([*argv, "--out", str(tmp_path / "a")]) == 0
    err = capsys.readouterr().err
    assert "6/6" in err and "candidate" in err  # 2 methods x (2 candidates + the evaluation), in one task
    summary = err.strip().splitlines()[-1]
    for phase in ("scenarios", "tuning", "evaluation", "plots", "report"):
        assert f"{phase} " in summary
    assert main([*argv, "--out", str(tmp_path / "b"), "--no-progress"]) == 0
    err = capsys.readouterr().err
    assert "candidate/s" not in err and "s/candidate" not in err and "tuning" in err.strip().splitlines()[-1]


def test_sweep_and_reproduce_give_their_phases(tmp_path, capsys):
    assert main(["sweep", "exp1b", "--seeds", "40", "--no-html", "--no-plot", "--out", str(tmp_path / "s")]) == 0
    err = capsys.readouterr().err
    assert "40/40" in err and "run" in err  # the lanes report runs as their blocks end
    assert "runs " in err.strip().splitlines()[-1] and "tables " in err.strip().splitlines()[-1]
    assert main(["reproduce", "--seeds", "2", "--no-studies", "--no-figures", "--no-html", "--no-progress",
                 "--out", str(tmp_path / "r")]) == 0
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert "runs " in last and "tables " in last and "report " in last
