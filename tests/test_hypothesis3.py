"""The hypothesis-3 study of `refshaper reproduce`: the tracking generator in the paper's closed loop."""

from __future__ import annotations

import math

import pytest

from refshaper.errors import InputError
from refshaper.experiments import load_experiment, run_experiment
from refshaper.experiments.hypothesis3 import SETTINGS, run_tracker_experiment
from refshaper.experiments.reproduce import _study_jobs
from refshaper.experiments.reproduction_report import hypothesis3_section
from refshaper.experiments.table2 import dx2_std


def _short(name="exp1b"):
    # 10.5 s at a 1 ms sample period: Table 2's windows fit, the run takes a fraction of a second
    s = load_experiment(name)
    return s.with_changes(duration=10.5, dt=1e-3)


def test_dx2_std_is_the_corrected_std_on_the_open_window():
    import numpy as np

    t = np.arange(0.0, 12.0, 0.5)
    dx2 = np.column_stack([t, -t])
    w = (t > 7.0) & (t < 10.0)  # 7.5 .. 9.5: the open window drops both ends
    assert dx2_std(t, dx2) == pytest.approx(np.std(t[w], ddof=1))
    assert math.isnan(dx2_std(t[:3], dx2[:3]))


def test_tracker_in_the_closed_loop_keeps_its_limits_and_removes_the_lag():
    spec = _short()
    paper = run_experiment(spec, seed=3).metrics
    m = run_tracker_experiment(spec, 3, "tracker (omega_e=5)")
    assert m["constraints"]["all_hold"] and [c["name"] for c in m["constraints"]["checks"]] == [
        "velocity", "acceleration", "jerk"]
    assert m["max_abs_jerk"] <= 4526.43  # g U_bar / sqrt 3 of the design checks' limits
    # the prediction removes the type-1 lag of (40): |e11| on the 2 m/s ramp is far below (40)'s
    assert m["e11"]["mean"] < 0.2 * paper["e11"]["mean"]
    # and its second derivative is smoother than the unfiltered (40)'s (the point of hypothesis 3)
    assert m["dx2"]["std"] < 0.5 * paper["dx2"]["std"]
    assert set(m) >= {"e11", "zeta11", "u1", "dx2", "constraints", "seed", "experiment", "setting"}
    again = run_tracker_experiment(spec, 3, "tracker (omega_e=5)")
    assert again["u1"] == m["u1"]  # seeded


def test_bad_settings_are_refused():
    with pytest.raises(InputError, match="unknown hypothesis-3 setting 'fast'"):
        run_tracker_experiment(_short(), 0, "fast")
    with pytest.raises(InputError, match="has no noise"):
        run_tracker_experiment(load_experiment("deterministic"), 0, "tracker (design)")


def test_reproduce_schedules_the_study_and_the_report_shows_it():
    from refshaper.experiments import builtin_names

    specs = {n: load_experiment(n) for n in builtin_names()}
    jobs = [j for j in _study_jobs(specs, 2) if j.tracker is not None]
    assert [j.tracker for j in jobs] == [s for s in SETTINGS for _ in range(2)]
    assert {j.spec.name for j in jobs} == {"exp1b"}
    agg = {"n": 2, "failed": 0, "all_constraints_hold": True, "constraint_failures": [],
           **{k: {"mean": 1.0, "std": 0.1} for k in ("e11.mean", "u1.mean", "u1.std", "u1.max", "dx2.std")}}
    main = {n: dict(agg) for n in ("exp1b", "exp2", "exp3", "exp4")}
    studies = {f"hypothesis3: {s}": {"exp1b": dict(agg)} for s in SETTINGS}
    text = hypothesis3_section(main, studies)
    assert "## Hypothesis 3" in text and text.count("| tracker (") == len(SETTINGS)
    assert "| generator (40), exp2 | 2 |" in text
    assert "At the default design (`design`) the dx2 std is 1 m/s^2" in text  # the default's own sentence
    assert hypothesis3_section(main, {}) == ""  # no study run (--no-studies): no section
