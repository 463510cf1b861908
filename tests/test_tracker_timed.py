"""The tracker's timed faces (``refshaper.methods.tracker.timed``): late samples, the output between samples, held
samples; the limits at every integration step through the checking path; bad input (``docs/tracker.md``, 5)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import step_check
from refshaper import InputError, Limits, Tracker
from refshaper._kernels import step_observer as so
from refshaper.methods.tracker.timed import HOLD_PERIODS

LIMITS = Limits(8.0, 3.0, 4.0)
PREDICTORS = ("fading", "bank")


def circle(t, r=20.0, v=5.0):
    w = v / r
    return np.array([r * np.cos(w * t), r * np.sin(w * t)])


def follow(trk, *, late, period=0.25, rate=0.01, duration=14.0, stamped=True):
    """Feed the 4 Hz leader (held between messages) to ``trk`` at ``1 / rate``; RMS position error after 10 s."""
    err = []
    for k in range(int(round(duration / rate)) + 1):
        t = k * rate
        m = max(np.floor((t - late) / period + 1e-9), 0.0) * period
        x, _, _ = trk.update(circle(m), t=t, measured_at=min(m, t) if stamped else None)
        if t >= 10.0:
            err.append(np.linalg.norm(x - circle(t)))
    return float(np.sqrt(np.mean(np.square(err))))


@pytest.mark.parametrize("predictor", PREDICTORS)
def test_measured_at_equal_to_t_is_the_timed_tracker_bitwise(predictor):
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.005, 0.03, 300))
    y = np.cumsum(rng.normal(0.0, 0.05, (300, 2)), axis=0)
    a, b = Tracker(LIMITS, dt=0.01, predictor=predictor), Tracker(LIMITS, dt=0.01, predictor=predictor)
    for tk, yk in zip(t, y):
        xa = a.update(yk, t=tk)
        xb = b.update(yk, t=tk, measured_at=tk)
        assert all(np.array_equal(u, v) for u, v in zip(xa, xb))


@pytest.mark.parametrize("predictor", PREDICTORS)
def test_a_4hz_leader_is_followed_at_100hz_fresh_and_late(predictor):
    fresh = follow(Tracker(LIMITS, dt=0.01, sample_period=0.25, predictor=predictor), late=0.0)
    late = follow(Tracker(LIMITS, dt=0.01, sample_period=0.25, predictor=predictor), late=0.2)
    held = follow(Tracker(LIMITS, dt=0.01), late=0.0, stamped=False)  # every held copy taken as a measurement
    assert fresh < 0.1 and late < 0.2, (fresh, late)
    assert held > 5.0  # the staircase: the failure the timed faces remove


def test_advance_between_samples_is_update_with_held_copies():
    a = Tracker(LIMITS, dt=0.01, sample_period=0.25)
    b = Tracker(LIMITS, dt=0.01, sample_period=0.25)
    for k in range(400):
        t = 0.01 * k
        m = np.floor(t / 0.25 + 1e-9) * 0.25
        xa = a.update(circle(m), t=t, measured_at=m)
        xb = b.update(circle(m), t=t, measured_at=m) if abs(t - m) < 1e-12 or k == 0 else b.advance(t)
        assert all(np.array_equal(u, v) for u, v in zip(xa, xb))
    assert not a.last_measured and a.measured_at == pytest.approx(3.75)


def test_held_copies_are_not_a_stopped_target_until_the_timeout():
    trk = Tracker(LIMITS, dt=0.01, sample_period=0.1)
    trk.update([0.0], t=0.0)
    trk.update([0.5], t=0.1)
    assert trk.last_measured
    trk.update([0.5], t=0.15)
    assert not trk.last_measured  # a held copy: predicted, not measured
    trk.update([0.5], t=0.1 + HOLD_PERIODS * 0.1 + 1e-9)
    assert trk.last_measured  # repeated past the timeout: the source stopped
    plain = Tracker(LIMITS, dt=0.01)
    plain.update([0.0], t=0.0)
    plain.update([0.0], t=0.1, measured_at=0.1)
    plain.update([0.0], t=0.2)
    assert plain.last_measured  # without sample_period nor measured_at every update is a measurement


@st.composite
def schedules(draw):
    n = draw(st.integers(1, 3))
    v = draw(st.floats(0.5, 20.0))
    vertical = draw(st.sampled_from([None, 0]))
    lim = Limits(v, draw(st.floats(0.3, 10.0)), draw(st.floats(0.5, 50.0)),
                 **({} if vertical is None else dict(v_up_max=v * draw(st.floats(0.2, 1.0)),
                                                    v_down_max=v * draw(st.floats(0.2, 1.0)), vertical_axis=0)))
    return n, lim, draw(st.floats(0.02, 1.0)), draw(st.floats(0.0, 0.5)), draw(st.integers(0, 2**31 - 1))


@settings(max_examples=30, deadline=None)
@given(case=schedules(), predictor=st.sampled_from(PREDICTORS))
def test_limits_hold_at_every_step_with_late_samples_and_advances(case, predictor):
    """Adversarial leaders (steps, noise, outliers, NaN, too fast) heard at a random rate and latency, output at
    random loop times: every integration step keeps the limits (the checking path)."""
    n, lim, period, late, seed = case
    rng = np.random.default_rng(seed)
    trk = Tracker(lim, dt=0.01, sample_period=period, predictor=predictor, nan_policy="hold")
    t, m, x = 0.0, 0.0, np.zeros(n)
    trk.update(x, t=t)
    trk._obs = so.fresh(n)
    for _ in range(300):
        t += rng.uniform(0.001, 0.05)
        if t - late >= m + period:  # a new message
            m = max(m + period, t - late - rng.uniform(0.0, period))
            kind = rng.integers(5)
            step = (rng.uniform(-100, 100, n) if kind == 0 else rng.normal(0, 3, n) if kind == 1 else
                    rng.normal(0, 1e3, n) * (rng.random(n) < 0.2) if kind == 2 else 50.0 * lim.as_dict()["v_max"]
                    * period * np.ones(n))
            x = x + step
            y = np.where(rng.random(n) < 0.1, np.nan, x)
            trk.update(y, t=t, measured_at=m)
        elif rng.random() < 0.5:
            trk.advance(t)
        else:
            trk.update(y if m > 0 else x, t=t, measured_at=m)
    step_check.assert_within(trk._obs, lim)


def test_bad_input_is_one_line():
    trk = Tracker(LIMITS, dt=0.01)
    with pytest.raises(InputError, match="advance needs a first sample"):
        trk.advance(1.0)
    trk.update([0.0, 0.0], t=1.0, measured_at=0.8)
    cases = [
        (lambda: trk.update([1.0, 0.0], t=1.1, measured_at=1.2), "later than t"),
        (lambda: trk.update([1.0, 0.0], t=1.1, measured_at=0.7), "earlier than the previous"),
        (lambda: trk.update([1.0, 0.0], t=1.1, measured_at=0.8), "other values"),
        (lambda: trk.advance(0.9), "goes back before the last update"),
        (lambda: trk.update([1.0, 0.0], t=None, measured_at=0.9), "needs its time t"),
    ]
    for call, words in cases:
        with pytest.raises(InputError, match=words) as exc:
            call()
        assert "\n" not in str(exc.value)
    untimed = Tracker(LIMITS, dt=0.01)
    untimed.update([0.0])
    with pytest.raises(InputError, match="timed stream"):
        untimed.advance(1.0)
    given = Tracker(LIMITS, dt=0.01, feedforward="given")
    with pytest.raises(InputError, match="feedforward='estimate'"):
        given.update([0.0], t=0.0, measured_at=0.0, velocity=[0.0])
    # a refused update changed nothing: the stream goes on as if it had not been made
    x = trk.update([0.1, 0.0], t=1.1, measured_at=0.9)
    ref = Tracker(LIMITS, dt=0.01)
    ref.update([0.0, 0.0], t=1.0, measured_at=0.8)
    assert all(np.array_equal(u, v) for u, v in zip(x, ref.update([0.1, 0.0], t=1.1, measured_at=0.9)))
