"""The stress test of the guarantees at test-suite scale (6000 runs per generator; 10^6 in benchmarks/stress_limits.py),
checked at every integration step through the kernels' checking path (docs/reliability.md, section 2).

Every run draws random limits (each limit mode of the tracker), a random initial state of the invariant set and a
random adversarial input (steps, noise, outliers, too-fast ramps, NaN bursts fed to the kernel, jittered times);
zero runs may break a guaranteed bound beyond rounding at any sub-step, and no sub-step may exceed its largest step.

The runs take one process of their own, started with the session, on the other core while the other tests run
(tests/background.py): the test checks their result.
"""

from __future__ import annotations

import os
import pickle
import sys
from pathlib import Path

import background
import refshaper
from refshaper.experiments.reliability import INITIAL_STATES, INPUT_KINDS, LIMIT_MODES

#: The runs: what ``stress(...)`` is called with.
RUNS = "stress(6_000, seed=1, n_samples=300, gain_pool=300)"


@background.job("stress", needed_by=("test_six_thousand_random_runs_break_no_guaranteed_bound_at_any_step",))
def _stress(workdir: Path, env: dict):
    """The runs, in a process of their own (in the background from the start of the session: tests/background.py):
    the refshaper under test, its result handed back pickled."""
    code = ("import pickle, sys\nfrom refshaper.experiments.reliability import stress\n"
            f"sys.stdout.buffer.write(pickle.dumps({RUNS}))\n")
    here = str(Path(refshaper.__file__).resolve().parents[1])
    env = {**env, "PYTHONPATH": os.pathsep.join([here, *[p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]])}
    done = background.run([sys.executable, "-c", code], env=env, capture_output=True, timeout=1800)
    assert done.returncode == 0, done.stderr.decode(errors="replace")
    return pickle.loads(done.stdout)


def test_six_thousand_random_runs_break_no_guaranteed_bound_at_any_step():
    res = background.result("stress")
    assert set(res.table) == {"tracker", "generator"}
    for method, per in res.table.items():
        assert set(per) == set(INPUT_KINDS)
        for kind, q in per.items():
            for quantity, (violations, worst) in q.items():
                assert violations == 0, (method, kind, quantity, worst)
    rows = res.by_mode["tracker"]
    assert set(rows) == {f"mode: {m}" for m in LIMIT_MODES} | {f"initial: {i}" for i in INITIAL_STATES}
    for row, q in rows.items():
        assert all(v == 0 for v, _ in q.values()), (row, q)
    for method, fig in res.steps.items():
        assert fig["h_ratio"] <= 1.0 if method == "tracker" else fig["h_ratio"] <= 1.0 + 1e-12, (method, fig)
        # the check looks inside the samples: many sub-steps per run, and runs whose worst velocity lies between
        # the samples (a check of the samples alone would not have seen it)
        assert fig["substeps"] > 10 * fig["runs"] and fig["inside_worse"] > 0.05 * fig["runs"], (method, fig)
    # the runs press against the velocity limit in every mode (not true by construction: the acceleration and the
    # jerk reach their limits by clipping alone, the velocity only where the inputs drive the state to the boundary)
    for m in LIMIT_MODES:
        assert rows[f"mode: {m}"]["velocity"][1] > 0.999, m
    assert res.worst("generator", "speed (29)") > 0.9
