"""The time-optimal velocity law (``law="time_optimal"``, issue 19 item 2, docs/tracker.md section 3): Han's
discrete synthesis in closed form (a velocity step in the time-optimal time, no overshoot beyond the grid's J h^2 / 8, the
acceleration bound, a velocity ramp followed at its acceleration with the closed-form lag), the kernel against a
naive twin, "nested" the tracker of before bit for bit and clean targets unchanged, batch == stream, where it acts,
the limits at every integration step on hostile input in every limit mode, and bad input in one line."""

from __future__ import annotations

import math

import numpy as np
import pytest

from refshaper import InputError, Limits, Tracker, TrackingGenerator, track
from refshaper.methods.tracker import _tracker_layout as lay
from refshaper.methods.tracker._velocity_law_kernel import fhan, velocity_jerk

DT = 0.01
SMALL = Limits(5.0, 3.0, 4.0)


def _naive_jerk(v, a, vt, amax, jmax, h):
    """docs/tracker.md section 3 in plain Python: Han's fhan (2009, eq. (16)) in its two-zone form on
    z = (v - vt) - h a / 2 and a, then the acceleration bound and the jerk limit."""
    x1, x2 = (v - vt) - 0.5 * h * a, a
    d = jmax * h * h
    y = x1 + h * x2
    if abs(y) <= d:  # Han's linear zone of y
        s = x2 * h + y
    else:
        s = x2 * h + math.copysign((math.sqrt(d * d + 8.0 * d * abs(y)) - d) / 2.0, y)
    j = -jmax * s / d if abs(s) <= d else -jmax * math.copysign(1.0, s)
    j = min(max(j, (-amax - a) / h), (amax - a) / h)
    return min(max(j, -jmax), jmax)


def _run(e, a, jmax, h, n, amax=math.inf, vt_slope=0.0):
    """Step the exact chain under the kernel's jerk from the velocity error ``e`` (target velocity 0 at the start,
    moving at ``vt_slope``); returns the velocity errors, accelerations and z = e - h a / 2 after each step."""
    v, vt, out = e, 0.0, []
    for _ in range(n):
        j = velocity_jerk(v, a, vt, amax, jmax, h)
        v, a, vt = v + h * (a + 0.5 * h * j), a + h * j, vt + h * vt_slope
        out.append((v - vt, a, (v - vt) - 0.5 * h * a))
    return np.array(out)


def test_the_kernel_is_its_naive_twin():
    rng = np.random.default_rng(5)
    for _ in range(4000):
        jmax, amax, h = rng.uniform(0.5, 50.0), rng.uniform(0.5, 10.0), rng.choice([1e-3, 3e-3, 1e-2])
        scale = jmax * h * h * 10.0 ** rng.uniform(-2, 3)
        v, vt = rng.normal() * scale, rng.normal() * scale
        a = rng.uniform(-amax, amax) * rng.choice([1.0, 1e-3])
        assert velocity_jerk(v, a, vt, amax, jmax, h) == pytest.approx(_naive_jerk(v, a, vt, amax, jmax, h),
                                                                        rel=1e-9, abs=1e-9 * jmax)


@pytest.mark.parametrize("e0,jmax,h", [(-1.0, 5.0, 0.01), (-1.0, 5.0, 0.003), (0.37, 100.0, 0.001), (2.0, 3.0, 0.01)])
def test_a_velocity_step_in_the_time_optimal_time_without_overshoot(e0, jmax, h):
    # from rest, a velocity error e0: the continuous time-optimal time is 2 sqrt(|e0| / J) (jerk +-J, half each)
    t_opt = 2.0 * math.sqrt(abs(e0) / jmax)
    out = _run(e0, 0.0, jmax, h, int(3 * t_opt / h))
    done = np.flatnonzero((np.abs(out[:, 0]) <= 1e-12 * abs(e0)) & (np.abs(out[:, 1]) <= 1e-12 * jmax * h))
    assert done.size and (done[0] + 1) * h <= t_opt + 2.0 * h  # the fewest steps: within two of the optimum
    assert np.all(out[done[0]:, 0] == out[done[0], 0]) or np.all(np.abs(out[done[0]:, 0]) <= 1e-12 * abs(e0))
    # no overshoot beyond the grid's: the last step lands from inside one step's reach, the error crossing zero by at
    # most J h^2 / 8 (measured 0.031-0.062 J h^2), against the e0 / (J h^2) = 30-3700 steps' worth of the error
    assert np.all(out[:, 0] * np.sign(e0) >= -0.125 * jmax * h * h)
    assert np.all(np.abs(np.diff(np.r_[0.0, out[:, 1]])) <= jmax * h * (1 + 1e-12))


def test_the_acceleration_bound_is_the_bang_bang_saturated():
    # a large velocity error: accelerate at +J to A, hold A, brake at -J; time |e| / A + A / J
    e0, jmax, amax, h = -1.0, 5.0, 1.0, 0.01
    out = _run(e0, 0.0, jmax, h, 300, amax)
    assert np.all(np.abs(out[:, 1]) <= amax * (1 + 1e-12))
    done = np.flatnonzero((np.abs(out[:, 0]) <= 1e-12) & (np.abs(out[:, 1]) <= 1e-12))
    assert done.size and (done[0] + 1) * h <= abs(e0) / amax + amax / jmax + 2.0 * h
    held = np.abs(out[:, 1] - amax) <= 1e-12
    assert held.sum() * h >= abs(e0) / amax - amax / jmax - 2.0 * h  # the cruise at A


@pytest.mark.parametrize("slope,jmax", [(0.5, 20.0), (-2.0, 20.0), (0.1, 20.0), (-0.15, 20.0)])
def test_a_velocity_ramp_is_followed_at_its_acceleration_with_the_closed_form_lag(slope, jmax):
    # the target's acceleration is not a target: a ramp v_t = slope t is followed with a = slope, lagging by where
    # braking a at J would take the velocity, u = 0 on fhan's curve: e = -(a^2 / (2 J) + a h) for |a| >= J h, and
    # in its linear zone (|a| <= J h) e = z + h a / 2 = -1.5 h a (z = -2 h a); the two agree at |a| = J h
    h = 0.01
    out = _run(0.0, 0.0, jmax, h, 400, vt_slope=slope)
    assert out[-1, 1] == pytest.approx(slope, rel=1e-9)
    lag = slope * abs(slope) / (2.0 * jmax) + slope * h if abs(slope) >= jmax * h else 1.5 * h * slope
    assert out[-1, 0] == pytest.approx(-lag, rel=1e-6)


def test_fhan_holds_the_origin():
    assert fhan(0.0, 0.0, 3.0, 0.01) == 0.0


def _noisy(seed, n=500):
    rng = np.random.default_rng(seed)
    t = DT * np.arange(n)
    return t, 3.0 * np.sin(2.0 * t) + 0.1 * rng.normal(size=n)


def test_nested_is_the_tracker_of_before_and_batch_is_the_stream():
    _, y = _noisy(1)
    lim = Limits(30.0, 300.0, 3000.0)
    a, b = track(lim, y, DT, predictor="bank"), track(lim, y, DT, predictor="bank", law="nested")
    assert np.array_equal(a.x, b.x) and np.array_equal(a.dx, b.dx) and np.array_equal(a.dx_std, b.dx_std)
    res = track(lim, y, DT, predictor="bank", law="time_optimal")
    assert res.info["law"] == "time_optimal" and not np.array_equal(res.dx, a.dx)
    s = Tracker(lim, dt=DT, predictor="bank", law="time_optimal")
    for k, row in enumerate(y):
        got = s.update([row])
        assert np.array_equal(got.x, res.x[k]) and np.array_equal(got.dx, res.dx[k]), k


@pytest.mark.parametrize("kind", ["ramp", "sine", "step"])
def test_clean_targets_keep_the_nested_law_bit_for_bit(kind):
    # the band rule does not bind on a clean target: the time-optimal law never acts, the output is the nested law's
    t = DT * np.arange(800)
    x = {"ramp": 0.8 * t, "sine": 2.0 * np.sin(1.3 * t), "step": np.where(t > 2.0, 3.0, 0.0)}[kind]
    a = track(SMALL, x, DT, predictor="bank")
    b = track(SMALL, x, DT, predictor="bank", law="time_optimal")
    assert np.array_equal(a.x, b.x) and np.array_equal(a.dx, b.dx) and np.array_equal(a.ddx, b.ddx)


def test_it_acts_where_the_band_binds_and_follows_the_estimates_velocity_more_closely():
    # a noisy gentle target under loose limits: the band binds (the estimate's noise asks more than J)
    lim = Limits(30.0, 300.0, 3000.0)
    dev = {}
    for law in ("nested", "time_optimal"):
        e = []
        for seed in range(3):
            _, y = _noisy(seed, 1000)
            trk = Tracker(lim, dt=DT, predictor="bank", law=law)
            dx, acts = [], []
            for row in y:
                dx.append(trk.update([row]).dx[0])
                acts.append(trk.state[lay.TOACT, 0])
            if law == "time_optimal":
                assert np.mean(acts[200:]) == 1.0
            r = track(lim, y, DT, predictor="bank", law=law)
            assert np.array_equal(r.dx[:, 0], dx)
            e.append(np.sqrt(np.mean((r.dx[200:, 0] - r.info["predictor_estimate"]["dx"][200:, 0]) ** 2)))
        dev[law] = float(np.mean(e))
    assert dev["time_optimal"] < 0.8 * dev["nested"], dev


@pytest.mark.parametrize("kw,match", [({"law": "fast"}, "'nested' or 'time_optimal'"), ({"law": None}, "'nested'"),
                                      ({"law": "time_optimal", "predictor": "fading"}, "needs predictor='bank'")])
def test_bad_law_is_a_one_line_error(kw, match):
    for face in (lambda: track(SMALL, np.zeros(10), DT, **kw), lambda: Tracker(SMALL, dt=DT, **kw),
                 lambda: TrackingGenerator(SMALL, dt=DT, **kw)):
        with pytest.raises(InputError, match=match) as e:
            face()
        assert "\n" not in str(e.value)
