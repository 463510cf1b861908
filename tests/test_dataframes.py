"""Every series result converts to a pandas DataFrame with the columns ``docs/data.md`` names."""

from __future__ import annotations

import math

import numpy as np
import pytest

pd = pytest.importorskip("pandas", reason="pandas is not installed (pip install 'refshaper[data]')")

import refshaper as rs  # noqa: E402
from refshaper.vehicles.closed_loop import simulate  # noqa: E402
from refshaper.compare.comparison import FLIGHT_COLUMNS, METRIC_COLUMNS, MethodResult, to_dataframe  # noqa: E402
from refshaper.compare.comparison_report import CSV_COLUMNS  # noqa: E402
from refshaper.experiments.sweep import SweepResult  # noqa: E402
from refshaper.missions import Mission, Waypoint  # noqa: E402
from refshaper.missions import REFERENCE_COLUMNS, smooth_mission  # noqa: E402


def test_series_frame_is_its_table():
    t = np.arange(0.0, 1.0, 0.01)
    res = rs.generate(rs.PAPER_GAINS_39, np.column_stack([t, 2 * t]), 0.01)
    df = res.to_dataframe()
    assert list(df.columns) == res.columns()
    np.testing.assert_array_equal(df["dx_1"].to_numpy(), res.dx[:, 1])


def test_closed_loop_frame_has_every_series_in_si_units():
    t = np.arange(0.0, 2.0, 0.01)
    chi = np.column_stack([2 * t, 100 + 0 * t, 0 * t])
    r = simulate(chi, 0.01, rs.PAPER_GAINS_39)
    df = r.to_dataframe()
    names = ["chi", "x1", "x2", "dx2", "tau1", "tau2", "y1", "y2", "u"]
    assert list(df.columns) == ["t"] + [f"{n}_{j}" for n in names for j in (1, 2, 3)] + ["V", "theta", "Psi"]
    assert len(df) == len(r.t)
    np.testing.assert_array_equal(df["y1_2"].to_numpy(), r.y1[:, 1])
    np.testing.assert_array_equal(df["V"].to_numpy(), r.flight[:, 0])


def test_smoothing_frame_is_reference_csv():
    m = Mission((Waypoint((0, 0, 0)), Waypoint((0, 10, 0)), Waypoint((20, 10, 0))))
    r = smooth_mission(m)
    df = r.to_dataframe()
    assert list(df.columns) == REFERENCE_COLUMNS
    assert df["held"].dtype == bool
    np.testing.assert_array_equal(df["ddx_Z"].to_numpy(), r.acceleration[:, 2])


def test_comparison_frames():
    t = np.arange(0.0, 1.0, 0.1)
    s = rs.Series(t, np.zeros((10, 2)), np.ones((10, 2)), None, method="demo")
    rows = [MethodResult("sc", "demo", dict.fromkeys(METRIC_COLUMNS + FLIGHT_COLUMNS, 1.0), {"k": 2}, s, seed=3),
            MethodResult("sc", "other", dict.fromkeys(METRIC_COLUMNS, math.nan), note="not run: missing")]
    df = to_dataframe(iter(rows))
    assert tuple(df.columns) == CSV_COLUMNS  # the columns of results.csv
    assert df.loc[0, "params"] == {"k": 2} and df.loc[0, "seed"] == 3 and math.isnan(df.loc[1, "rmse_x"])
    est = rows[0].to_dataframe()
    assert list(est.columns[:4]) == ["scenario", "seed", "method", "t"] and len(est) == 10
    assert len(rows[1].to_dataframe()) == 0


def test_sweep_frames():
    runs = [{"gains.k1": 1.0, "seed": 0, "e11_mean": 0.5}, {"gains.k1": 1.0, "seed": 1, "e11_mean": 0.7}]
    res = SweepResult("exp2", ("gains.k1",), runs, [{"gains.k1": 1.0, "runs": 2}])
    assert res.to_dataframe()["e11_mean"].tolist() == [0.5, 0.7]
    assert res.to_dataframe("summary")["runs"].tolist() == [2]
    with pytest.raises(rs.errors.InputError):
        res.to_dataframe("nope")
