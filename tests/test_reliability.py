"""The stress test of the guarantees at test-suite scale (1500 runs per generator; 10^6 in benchmarks/stress_limits.py),
checked at every integration step through the kernels' checking path (docs/reliability.md, section 2).

Every run draws random limits (each limit mode of the tracker: one axis, a vertical axis, three axes per axis,
the horizontal Euclidean norm, angle axes), a random initial state admitted by the tracker (at rest, inside its
invariant set, on its boundary less the admission's rounding margin), the bank (with the declared lag in a quarter of
the runs, the follower ``follow="estimate"`` in a quarter, the time-optimal law ``law="time_optimal"`` in an eighth), the adapted or the fading predictor, the timed face or the step, limits changed in flight or not, and a random
adversarial input (steps, noise, outliers, too-fast ramps, NaN bursts fed to the kernel, jittered times); zero runs
may break a guaranteed bound beyond rounding at any sub-step, and no sub-step may exceed its largest step.
"""

from __future__ import annotations

from refshaper.experiments.reliability import (FACES, INITIAL_STATES, INPUT_KINDS, LIMIT_MODES, PREDICTORS, SCHEDULES,
                                               stress)


def test_random_runs_in_every_limit_mode_break_no_guaranteed_bound_at_any_step():
    n = 1_500
    res = stress(n, seed=1, n_samples=300, gain_pool=100)
    assert set(res.table) == {"tracker", "generator"}
    for method, per in res.table.items():
        assert set(per) == set(INPUT_KINDS)
        for kind, q in per.items():
            for quantity, (violations, worst) in q.items():
                assert violations == 0, (method, kind, quantity, worst)
    rows = res.by_mode["tracker"]
    groups = ({f"mode: {m}" for m in LIMIT_MODES}, {f"initial: {i}" for i in INITIAL_STATES},
              {f"predictor: {p}" for p in PREDICTORS}, {f"face: {f}" for f in FACES}, set(SCHEDULES))
    assert set(rows) == set().union(*groups)
    for g in groups:  # each grouping covers every run once, and every row has runs
        assert sum(res.counts["tracker"][r] for r in g) == n and min(res.counts["tracker"][r] for r in g) > 0, g
    for row, q in rows.items():
        assert all(v == 0 for v, _ in q.values()), (row, q)
    for method, fig in res.steps.items():
        assert fig["h_ratio"] <= 1.0 if method == "tracker" else fig["h_ratio"] <= 1.0 + 1e-12, (method, fig)
        # the check looks inside the samples: many sub-steps per run, and runs whose worst velocity lies between
        # the samples (a check of the samples alone would not have seen it)
        assert fig["substeps"] > 10 * fig["runs"] and fig["inside_worse"] > 0.05 * fig["runs"], (method, fig)
    fig = res.steps["tracker"]  # the modes were exercised: limits changed and landed, the timed face advanced and held
    assert fig["changes"] > 0.1 * n and fig["landed"] > 0.1 * n and fig["refused"] > 0, fig
    assert fig["advances"] > n and fig["held"] > n, fig
    # the runs press against the velocity limit in every mode (not true by construction: the acceleration and the
    # jerk reach their limits by clipping alone, the velocity only where the inputs drive the state to the boundary)
    for r in rows:
        assert rows[r]["velocity"][1] > 0.999, r
    assert res.worst("generator", "speed (29)") > 0.9
