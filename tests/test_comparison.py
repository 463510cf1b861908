"""Scenarios, tuning, the comparison loop, its report and the ``refshaper compare`` command, on small cases."""

from __future__ import annotations

import csv
import importlib.util
import math

import numpy as np
import pytest

from refshaper.cli import main
from refshaper import methods
from refshaper.compare import METHODS, entries, scenarios, tuning
from refshaper.compare.comparison import FLIGHT_COLUMNS, METRIC_COLUMNS, compare, score, stream_timed
from refshaper.limits import exceedances, rate
from refshaper.contract.series import Series
from refshaper.methods.generator.synthesis import check_gains


def _short(sc, n=600):
    """The first n samples of a scenario and of its twin (fast tests)."""
    from dataclasses import replace

    cut = lambda s: replace(s, t=s.t[:n], signal=s.signal[:n], x=s.x[:n], dx=s.dx[:n], ddx=s.ddx[:n],  # noqa: E731
                            corners=tuple(c for c in s.corners if c < s.t[n - 1]),
                            stretch=None if s.stretch is None or s.stretch[1] > s.t[n - 1] else s.stretch)
    return replace(cut(sc), training=None if sc.training is None else cut(sc.training))


def test_paper_scenario_truth_and_noise():
    sc = scenarios.paper(noisy=True, seed=3)
    assert sc.t[1] - sc.t[0] == pytest.approx(scenarios.SAMPLE_PERIOD)
    noise = sc.signal - sc.x
    assert np.var(noise) == pytest.approx(scenarios.NOISE_VARIANCE, rel=0.05)
    # the truth velocity integrates to the truth position (trapezoid on a polyline with corners on samples)
    x = sc.x[0] + np.concatenate([[0.0 * sc.x[0]], np.cumsum(0.5 * (sc.dx[1:] + sc.dx[:-1]) * 0.01, axis=0)])
    assert np.abs(x - sc.x).max() < 0.02 + 1e-9  # one sample of the jump at each corner
    again = scenarios.paper(noisy=True, seed=3)
    np.testing.assert_array_equal(again.signal, sc.signal)
    assert not np.array_equal(scenarios.paper(noisy=True, seed=4).signal, sc.signal)
    assert not np.array_equal(sc.training.signal, sc.signal)  # the tuning never sees the scored noise


def test_sine_scenario_derivatives_are_consistent():
    sc = scenarios.sine(noisy=False)
    dt = sc.t[1] - sc.t[0]
    np.testing.assert_allclose(np.gradient(sc.x, dt, axis=0)[1:-1], sc.dx[1:-1], atol=5e-4)
    np.testing.assert_allclose(np.gradient(sc.dx, dt, axis=0)[1:-1], sc.ddx[1:-1], atol=2e-3)
    assert np.abs(sc.dx).max() <= sc.bounds.ref_speed_max


def test_paper_gains_are_admissible_for_comparison_bounds():
    # COMPARISON_BOUNDS are the smallest round limits for which (43) satisfies the paper's conditions (27),
    # (32)-(35) and the jerk bound; the input-agnostic guarantee (docs/k2_bar.md, section 7) asks more of them
    from refshaper import PAPER_GAINS_43

    assert all(i.holds for i in check_gains(PAPER_GAINS_43, scenarios.COMPARISON_BOUNDS, jerk=True, guarantee="paper"))
    fails = [i.label for i in check_gains(PAPER_GAINS_43, scenarios.COMPARISON_BOUNDS, guarantee="any_input")
             if not i.holds]
    assert fails == ["(any input) m2 + 0.5 m1 k1 V_bar <= 3 g U, so ||dx2|| <= 3 g U"]


def test_reference_derivatives_error_on_a_known_signal():
    """The smoothing spline used as truth for real records: on 100 Hz samples of sin(t) with 1 mm noise
    its velocity is within 2 cm/s RMS (a tenth of what the estimators are judged on)."""
    t = np.arange(0.0, 20.0, 0.01)
    rng = np.random.default_rng(0)
    y = np.column_stack([np.sin(t)]) + 1e-3 * rng.standard_normal((t.size, 1))
    x, dx, ddx, res = scenarios.reference_derivatives(t, y)
    inner = slice(100, -100)
    assert np.sqrt(np.mean((dx[inner, 0] - np.cos(t[inner])) ** 2)) < 0.02
    assert res == pytest.approx(1e-3, rel=0.3)


def test_generator_candidates_stay_in_the_guaranteed_set():
    sc = scenarios.paper(noisy=False)
    # every candidate the tuner draws builds (none is skipped: a candidate that cannot be built fails here) and lies
    # in the set its guarantee needs
    for method, guarantee in (("generator", "paper"), ("generator_any", "any_input")):
        drawn = tuning.candidates(method, sc, 12, seed=1)[1:]
        assert len(drawn) == 11, method
        for params in drawn:
            est = tuning.make_estimator(method, params, sc)
            checks = check_gains(est.gains, sc.bounds, jerk=guarantee == "paper", guarantee=guarantee)
            assert all(i.holds for i in checks), (method, params, [i.label for i in checks if not i.holds])


def test_tuning_is_seeded_and_respects_budget():
    sc = _short(scenarios.sine(noisy=True))
    a = tuning.tune("kalman", sc, budget=5, seed=2)
    b = tuning.tune("kalman", sc, budget=5, seed=2)
    assert a.params == b.params and a.evaluations == 5
    assert tuning.tune("kalman", sc, budget=1).params == tuning.DEFAULTS["kalman"](sc)


def test_objective_is_the_documented_formula_and_limits_are_constraints():
    from refshaper.compare import error_metrics

    sc = _short(scenarios.paper(noisy=False))
    est = tuning.make_estimator("lowpass_fd", {"tau": 0.01}, sc).run(sc.t, sc.signal)
    m = score(est, sc)
    assert m["a_violations"] > 0 and tuning.violations(est, sc)["a"] == m["a_violations"]
    a = sc.limits.accel_max
    x2 = sc.bounds.ref_speed_max
    j = m["rmse_x"] / x2 + m["rmse_dx"] / x2 + m["rmse_ddx"] / a
    j += tuning.roughness_weight(0.01) * error_metrics.roughness(est.ddx, sc.mask) / a
    assert tuning.objective(est, sc) == pytest.approx(j)
    # a candidate that breaks a limit on the training twin is discarded: with a budget of 1 there is no other,
    # so the result says the limits were not kept
    tuned = tuning.tune("lowpass_fd", sc, budget=1)
    assert not tuned.limits_ok


def _vertical_scenario():
    """A 3-axis climb and descent at 4 m/s under PX4-like multicopter limits (12 m/s horizontally, climb 3 m/s,
    descent 1.5 m/s, vertical acceleration 2 m/s^2 on axis 2), its own training twin."""
    from refshaper import Limits

    lim = Limits(v_max=12.0, accel_max=3.0, jerk_max=(4.0, 5.0, 6.0), v_up_max=3.0, v_down_max=1.5,
                 accel_vertical_max=2.0, vertical_axis=2)
    t = np.arange(0.0, 40.0, 0.01)
    z = 4.0 * (np.clip(t - 2.0, 0.0, 5.0) - np.clip(t - 20.0, 0.0, 5.0))
    x = np.column_stack([2.0 * t, 0.0 * t, z])
    dx = np.gradient(x, t, axis=0)
    return scenarios.Scenario("vertical", "climb and descent", t, x, x, dx, np.gradient(dx, t, axis=0),
                              scenarios.COMPARISON_BOUNDS, limits=lim)


def test_shapers_are_built_on_the_per_axis_and_vertical_limits():
    # Ruckig (both targets) and the square-root shaper get the scenario's bounds per axis, the vertical ones
    # included (before 0.2.0 they got the smallest horizontal scalar and broke the descent limit)
    pytest.importorskip("ruckig")
    sc = _vertical_scenario()
    v_lo, v_hi, acc, jerk = (tuple(a.tolist()) for a in sc.limits.per_axis(3))
    assert v_lo == (-12.0, -12.0, -1.5) and v_hi == (12.0, 12.0, 3.0) and acc == (3.0, 3.0, 2.0)
    cases = {"ruckig": {"jerk_fraction": 0.5}, "ruckig_ff": {"jerk_fraction": 0.5, "ff_time_constant": 0.1},
             "sqrt_shaper": {"feedforward": True, "ff_time_constant": 0.1}}
    for method, params in cases.items():
        est = tuning.make_estimator(method, params, sc)
        d = est.describe()
        assert (d["v_min"], d["v_max"], d["a_max"]) == (v_lo, v_hi, acc), method
        assert d["j_max"] == (jerk if method == "sqrt_shaper" else tuple(0.5 * j for j in jerk)), method
        series = est.run(sc.t, sc.signal)
        assert tuning.violations(series, sc)["v"] == 0, method  # the comparison's own limits checker
        assert score(series, sc)["v_violations"] == 0, method
        assert series.dx[:, 2].min() == pytest.approx(-1.5, rel=1e-3), method  # the descent limit binds


def test_the_entries_are_the_registry_s_methods():
    # every registry method is compared (as one entry or more) or excluded with a reason, and nothing else is
    compared = {e.method for e in entries.ENTRIES}
    assert compared | set(entries.EXCLUDED) == set(methods.names())
    assert not compared & set(entries.EXCLUDED)
    assert all(entries.EXCLUDED.values())
    assert len(set(METHODS)) == len(METHODS)
    # each entry builds its registry method's class
    sc = _short(scenarios.paper(noisy=False), n=50)
    for e in entries.ENTRIES:
        if e.method == "ruckig" and importlib.util.find_spec("ruckig") is None:
            continue
        est = tuning.make_estimator(e.name, tuning.DEFAULTS[e.name](sc), sc)
        assert type(est) is methods.get(e.method), e


def test_stream_timed_equals_batch():
    sc = _short(scenarios.paper(noisy=True))
    est = tuning.make_estimator("levant", {"lipschitz": 5.0, "discretisation": "implicit"}, sc)
    series, per = stream_timed(est, sc.t, sc.signal)
    batch = est.run(sc.t, sc.signal)
    np.testing.assert_allclose(series.ddx, batch.ddx, rtol=0, atol=1e-12)
    assert per > 0


def test_compare_rows_for_every_method():
    sc = _short(scenarios.paper(noisy=True), n=400)
    res = compare([sc], budget=2, seed=0)
    assert [r.method for r in res] == list(METHODS)
    b, m = sc.bounds, sc.mask
    for r in res:
        if r.method == "ruckig" and r.note.startswith("not run"):
            continue
        assert set(r.metrics) == set(METRIC_COLUMNS + FLIGHT_COLUMNS)
        assert math.isfinite(r.metrics["rmse_dx"]) and r.series is not None and r.series.method == r.method
        # the violation counts are the limits checker's on the very estimates the row carries
        s = r.series
        assert r.metrics["v_violations"] == exceedances(s.dx, b.v_max, mask=m)[0]
        assert r.metrics["a_violations"] == exceedances(s.ddx, b.accel_max, mask=m)[0]
        assert r.metrics["j_violations"] == exceedances(rate(s.ddx, s.t), b.jerk_max, mask=m)[0]
    gen = next(r for r in res if r.method == "generator")
    # the generator's a-priori bounds (29), (31) hold on the noisy input; finite differences of the noise do not
    assert gen.metrics["v_violations"] == 0 and gen.metrics["a_violations"] == 0
    assert next(r for r in res if r.method == "lowpass_fd").metrics["a_violations"] > sc.n_samples // 2


def test_cli_compare_writes_results(tmp_path):
    out = tmp_path / "res"
    code = main(["compare", "--scenario", "paper_clean", "--out", str(out), "--budget", "1", "--quiet",
                 "--methods", "generator,levant,kalman"])
    assert code == 0
    rows = list(csv.DictReader(open(out / "results.csv")))
    assert [r["method"] for r in rows] == ["generator", "levant", "kalman"]
    assert {"rmse_dx", "rmse_ddx", "lag_dx_s", "a_violations", "us_per_sample"} <= set(rows[0])
    assert "| generator |" in (out / "results.md").read_text()
    assert (out / "plot_paper_clean.png").stat().st_size > 1000
    # a second run into the same directory needs --force
    assert main(["compare", "--scenario", "paper_clean", "--out", str(out), "--budget", "1", "--quiet",
                 "--methods", "kalman"]) == 2


@pytest.mark.parametrize("argv", [
    ["compare", "--scenario", "nope", "--out", "X"],
    ["compare", "--scenario", "input", "--out", "X"],
    ["compare", "--methods", "generator,foo", "--out", "X"],
    ["compare", "--budget", "0", "--out", "X"],
    ["compare", "--seeds", "0", "--out", "X"],
    ["compare", "--scenario", "paper_noisy", "--methods", "tracker,kalmann", "--out", "X"],
])
def test_cli_compare_bad_input_is_one_line_exit_2(argv, tmp_path, capsys):
    argv = [a if a != "X" else str(tmp_path / "o") for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "error" in err
    assert not (tmp_path / "o").exists()


def test_user_csv_input(tmp_path):
    t = np.arange(0.0, 8.0, 0.02)
    x = np.column_stack([np.sin(t), 0.5 * t, np.cos(t)])
    v = np.column_stack([np.cos(t), 0.5 + 0 * t, -np.sin(t)])
    f = tmp_path / "rec.csv"
    with open(f, "w") as fh:
        fh.write("t,x,y,z,vx,vy,vz\n")
        for row in np.column_stack([t, x, v]):
            fh.write(",".join(f"{a:.9f}" for a in row) + "\n")
    sc = scenarios.from_csv(f)
    np.testing.assert_allclose(sc.dx, v)  # given velocity is the truth
    assert sc.score_from == pytest.approx(t[t.size // 2])
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x,y\n0,1,2\n")
    with pytest.raises(Exception, match="column 'z' is missing"):
        scenarios.from_csv(bad)
    bad.write_text("t,x,y,z\n" + "\n".join(f"{k},1,2,3" for k in range(30)) + "\n3,1,2,oops\n")
    with pytest.raises(Exception, match="line 32"):
        scenarios.from_csv(bad)


def test_real_data_scenarios_or_skip():
    d = scenarios.data_dir()
    if not (d / "trajectories" / "tum_freiburg1_xyz_groundtruth.txt").is_file():
        pytest.skip("shared data absent")
    found, skipped = scenarios.build("missions")
    assert found and all(s.name.startswith("mission_") for s in found)
    assert any("without_mission" in s for s in skipped)  # readers refuse it: skipped with a note
    for s in found:
        assert np.abs(s.dx).max() <= s.bounds.ref_speed_max * (1 + 1e-9)


def test_paper_bounds_is_deprecated_for_comparison_bounds():
    assert scenarios.COMPARISON_BOUNDS.overload_max == 0.65 and scenarios.COMPARISON_BOUNDS.overload_rate_max == 110.0
    with pytest.warns(DeprecationWarning, match="use refshaper.compare.scenarios.COMPARISON_BOUNDS"):
        assert scenarios.PAPER_BOUNDS is scenarios.COMPARISON_BOUNDS


def test_jerk_violations_are_the_gradient_of_ddx_as_check_run_takes_it():
    sc = _short(scenarios.paper(noisy=False), n=400)
    jerk_max = sc.bounds.jerk_max  # g U_bar / sqrt 3 = 622.4 m/s^3 for COMPARISON_BOUNDS
    assert jerk_max == pytest.approx(9.8 * 110.0 / math.sqrt(3.0))
    ddx = np.zeros_like(sc.x)
    ddx[200:, 0] = 9.0  # a step of 9 m/s^2: 900 m/s^3 by a backward difference, 450 by numpy.gradient
    m = score(Series(sc.t, sc.x, sc.dx, ddx, method="step"), sc)
    assert m["j_violations"] == 0 and m["j_worst_excess"] == 0.0 and m["a_violations"] == 0
    ddx[200:, 0] = 15.0  # 750 m/s^3 on the two samples beside the step
    m = score(Series(sc.t, sc.x, sc.dx, ddx, method="step"), sc)
    assert m["j_violations"] == 2 and m["j_worst_excess"] == pytest.approx(15.0 / 0.02 - jerk_max)
    assert m["v_violations"] == 0 and m["a_violations"] == 0
