"""The stress test of the guarantees at test-suite scale (10^4 runs per generator; 10^6 in benchmarks/stress_limits.py).

Every run draws random limits and a random adversarial input (steps, noise, outliers, too-fast ramps, NaN bursts,
jittered times); zero runs may break a guaranteed bound beyond rounding (docs/reliability.md).
"""

from __future__ import annotations

from refshaper.experiments.reliability import INPUT_KINDS, stress


def test_ten_thousand_random_runs_break_no_guaranteed_bound():
    res = stress(10_000, seed=1, n_samples=300, gain_pool=300)
    assert set(res.table) == {"tracker", "generator"}
    for method, per in res.table.items():
        assert set(per) == set(INPUT_KINDS)
        for kind, q in per.items():
            for quantity, (violations, worst) in q.items():
                assert violations == 0, (method, kind, quantity, worst)
    # the runs do press against the limits (an input that never reaches them would prove nothing)
    assert res.worst("tracker", "velocity") > 0.99 and res.worst("tracker", "jerk") > 0.99
    assert res.worst("generator", "speed (29)") > 0.9
