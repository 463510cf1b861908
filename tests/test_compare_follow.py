"""The ``follow_*`` scenarios of ``refshaper compare``: a leader heard at 4 Hz (fresh or 0.2 s late), followed at
100 Hz; the tracker gets each sample's stamp, the other methods the same held samples (issue 20, part 5)."""

from __future__ import annotations

import numpy as np

from refshaper.compare.comparison import compare, stream_timed
from refshaper.compare.scenarios import SCENARIO_NAMES, build
from refshaper.compare.tuning import DEFAULTS, make_estimator


def test_the_follow_scenarios_hold_the_4hz_messages_and_stamp_them():
    assert {"follow_circle", "follow_circle_late"} <= set(SCENARIO_NAMES)
    (sc,), _ = build("follow_circle_late")
    assert sc.stamps is not None and np.all(sc.stamps <= sc.t) and np.all(np.diff(sc.stamps) >= 0)
    new = np.flatnonzero(np.diff(sc.stamps) > 0) + 1
    assert np.allclose(np.diff(sc.t[new]), 0.25) and np.allclose((sc.t - sc.stamps)[new], 0.2)
    same = np.diff(sc.stamps) == 0
    assert np.array_equal(sc.signal[1:][same], sc.signal[:-1][same])  # held between messages: bitwise repeats
    assert sc.training is not None and sc.training.stamps is not None


def test_the_tracker_takes_the_stamps_and_the_baselines_the_same_held_samples():
    (sc,), _ = build("follow_circle_late")
    res = {r.method: r for r in compare([sc], methods=("tracker", "sqrt_shaper"), budget=1, keep_series=False)}
    assert res["tracker"].metrics["rmse_x"] < 0.05, res["tracker"].metrics["rmse_x"]
    assert res["sqrt_shaper"].metrics["rmse_x"] > 1.0  # the held staircase, 0.2 s late, without stamps
    assert all(res["tracker"].metrics[k] == 0 for k in ("v_violations", "a_violations", "j_violations"))
    shaper = make_estimator("sqrt_shaper", DEFAULTS["sqrt_shaper"](sc), sc)
    a, _ = stream_timed(shaper, sc.t[:300], sc.signal[:300], stamps=sc.stamps[:300])
    b, _ = stream_timed(shaper, sc.t[:300], sc.signal[:300])
    assert np.array_equal(a.x, b.x)  # a method that takes no stamps gets the samples alone
