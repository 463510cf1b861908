"""Angle axes (``Limits(..., wrap_axes=...)``, docs/tracker.md section 2.2): the tracker turns the shortest way, its
output angle is in (-pi, pi], its rate, acceleration and jerk are within the axis' limits at every step."""

from __future__ import annotations

import math

import numpy as np
import pytest

import step_check
from refshaper import Limits, Tracker, TrackingGenerator, track
from refshaper.errors import BoundsError, InputError
from refshaper.methods.tracker.angles import wrap_angle

# x, y, z up, yaw: the heading at 1 rad/s, 2 rad/s^2, 3 rad/s^3
LIM = Limits((8.0, 8.0, 3.0, 1.0), (3.0, 3.0, 3.0, 2.0), (4.0, 4.0, 4.0, 3.0), vertical_axis=2, wrap_axes=(3,))
DT = 0.01


def turned(x):
    """The angle a wrapped output turned through, sample to sample the short way (the output steps are small)."""
    return float(np.sum(wrap_angle(np.diff(x))))


def test_yaw_across_pi_takes_the_short_way_within_its_limits():
    t = np.arange(0.0, 8.0, DT)
    yaw = np.where(t < 0.5, 3.0, -3.0)
    x = np.column_stack([0 * t, 0 * t, 0 * t, yaw])
    est = TrackingGenerator(LIM, dt=DT)
    out, obs = step_check.tracker_run(est, t, x)
    step_check.assert_within(obs, LIM)  # the rate, acceleration and jerk at every step (the continuous angle)
    r = est.run(t, x)
    assert turned(r.x[:, 3]) == pytest.approx(2 * math.pi - 6.0, abs=1e-6)  # +0.283 rad, not -6 rad
    assert r.x[-1, 3] == pytest.approx(-3.0, abs=1e-6)
    assert np.all(r.x[:, 3] > -math.pi) and np.all(r.x[:, 3] <= math.pi)
    plain = Limits(LIM.v_max, LIM.accel_max, LIM.jerk_max, vertical_axis=2)  # no angle axis: the short way by hand
    short = track(plain, np.column_stack([0 * t, 0 * t, 0 * t, np.where(t < 0.5, 3.0, 3.0 + 2 * math.pi - 6.0)]), DT)
    assert np.abs(wrap_angle(r.x[:, 3] - short.x[:, 3])).max() < 1e-9  # the same move (its overshoot included)
    assert np.abs(r.dx - short.dx).max() < 1e-9
    assert np.array_equal(out[1:], np.stack([r.x, r.dx, r.ddx])[1:])  # the rates are the kernel's, x wrapped
    assert np.abs(wrap_angle(out[0][:, 3] - r.x[:, 3])).max() < 1e-12


def test_a_target_spinning_faster_than_the_limits_is_not_unwound_afterwards():
    # a heading turning at 10 rad/s for 3 s (ten times the rate limit) then held: the tracker turns the short way
    # to where the target stopped, not back through the turns it could not follow
    t = np.arange(0.0, 20.0, DT)
    yaw = wrap_angle(10.0 * np.clip(t - 1.0, 0.0, 3.0))
    x = np.column_stack([0 * t, 0 * t, 0 * t, yaw])
    r = track(LIM, x, DT)
    assert abs(wrap_angle(r.x[-1, 3] - yaw[-1])) < 1e-3
    after = t >= 4.0
    assert abs(turned(r.x[after, 3])) <= math.pi + 0.5  # at most half a turn (and the braking) once it stopped
    assert np.abs(r.dx[:, 3]).max() <= 1.0 * (1 + 1e-9)


def test_samples_given_as_any_angle_and_the_stream_agree_with_the_batch():
    rng = np.random.default_rng(2)
    t = np.arange(0.0, 10.0, DT)
    heading = 0.8 * np.sin(0.7 * t) + 2.5 + rng.normal(0, 0.01, len(t))
    x = np.column_stack([t, 0 * t, 0 * t, heading + 2 * math.pi * rng.integers(-3, 4, len(t))])  # any branch
    r = track(LIM, x, DT)
    ref = track(LIM, np.column_stack([t, 0 * t, 0 * t, heading]), DT)
    assert np.abs(wrap_angle(r.x[:, 3] - ref.x[:, 3])).max() < 1e-9
    assert np.abs(r.dx - ref.dx).max() < 1e-9  # the branches differ by whole turns up to rounding
    trk = Tracker(LIM, dt=DT)
    got = np.array([trk.update(x[k])[0] for k in range(len(t))])
    assert np.array_equal(got, r.x)
    out = np.empty((3, 4))
    trk2 = Tracker(LIM, dt=DT)
    for k in range(len(t)):
        trk2.update_into(x[k], out)
    assert np.array_equal(out[0], r.x[-1])


def test_a_given_feedforward_of_angles_is_made_continuous():
    t = np.arange(0.0, 10.0, DT)
    heading = 2.8 + 0.5 * t / 10.0  # crosses pi at t = 6.8 s
    x = np.column_stack([0 * t, 0 * t, 0 * t, wrap_angle(heading)])
    vel = np.column_stack([0 * t, 0 * t, 0 * t, 0 * t + 0.05])
    r = track(LIM, x, DT, velocity=vel)
    plain = track(Limits(LIM.v_max, LIM.accel_max, LIM.jerk_max, vertical_axis=2),
                  np.column_stack([0 * t, 0 * t, 0 * t, heading]), DT, velocity=vel)  # the unwrapped path by hand
    assert np.abs(wrap_angle(r.x[:, 3] - plain.x[:, 3])).max() < 1e-9
    assert np.abs(r.dx - plain.dx).max() < 1e-9 and np.abs(r.dx[:, 3]).max() <= 1.0  # no 2 pi jump in the rate


@pytest.mark.parametrize("kw, message", [
    (dict(wrap_axes=(3, 3)), "names an axis twice"),
    (dict(wrap_axes=(4,)), "names axis 4 but the limits have 4 axes"),
    (dict(wrap_axes=(-1,)), "must be axis indices >= 0"),
    (dict(wrap_axes=("yaw",)), "must be axis indices >= 0"),
    (dict(wrap_axes=(2,)), "is the vertical axis and an angle axis"),
])
def test_bad_angle_axes_are_refused_in_one_line(kw, message):
    with pytest.raises(BoundsError, match=message) as e:
        Limits((8.0, 8.0, 3.0, 1.0), 3.0, 4.0, vertical_axis=2, **kw)
    assert "\n" not in str(e.value)


def test_an_angle_axis_beyond_the_signal_is_refused_at_the_signal():
    with pytest.raises(InputError, match="wrap_axes names axis 3 but the signal has 3 axes"):
        track(Limits(8.0, 3.0, 4.0, wrap_axes=(3,)), np.zeros((5, 3)), DT)


def test_wrap_angle_is_in_the_half_open_interval():
    x = np.array([-math.pi, math.pi, np.nextafter(math.pi, 4.0), 3 * math.pi, -3 * math.pi, 0.0, 1e3])
    w = wrap_angle(x)
    assert np.all(w > -math.pi) and np.all(w <= math.pi)
    assert np.allclose(np.cos(w), np.cos(x)) and np.allclose(np.sin(w), np.sin(x), atol=1e-12)


def test_a_heading_beside_a_horizontal_norm():
    # x, y under one norm, z vertical, the heading an angle axis with limits of its own: every limit at every step
    lim = Limits((8.0, 8.0, 3.0, 1.0), (3.0, 3.0, 3.0, 2.0), (4.0, 4.0, 4.0, 3.0), vertical_axis=2, wrap_axes=(3,),
                 horizontal_norm="euclid")
    assert lim.horizontal_axes(4) == [0, 1]
    t = np.arange(0.0, 20.0, DT)
    x = np.column_stack([200.0 * (t > 0.5), 200.0 * (t > 0.5), 5.0 * (t > 0.5), np.where(t < 0.5, 3.0, -3.0)])
    est = TrackingGenerator(lim, dt=DT)
    out, obs = step_check.tracker_run(est, t, x)
    step_check.assert_within(obs, lim)
    r = est.run(t, x)
    assert np.hypot(r.dx[:, 0], r.dx[:, 1]).max() >= 0.95 * 8.0
    assert turned(r.x[:, 3]) == pytest.approx(2 * math.pi - 6.0, abs=1e-6)
    with pytest.raises(BoundsError, match="one v_max for the horizontal axes"):
        Limits((8.0, 7.0, 3.0, 1.0), 3.0, 4.0, vertical_axis=2, wrap_axes=(3,), horizontal_norm="euclid")


def test_a_late_heading_heard_at_4_hz_takes_the_short_way_between_samples():
    # the timed faces (update(t=, measured_at=), advance): a heading at 4 Hz, 0.2 s late, followed at 100 Hz,
    # across +-pi: the short way, every output in (-pi, pi], the rate within its limit
    trk = Tracker(LIM, dt=DT)
    xs, rates = [], []
    for k in range(2000):
        t = k * DT
        if k % 25 == 0:
            m = max(t - 0.2, 0.0)
            yaw = 3.0 if m < 1.0 else -3.0
            x, dx, _ = trk.update([0.0, 0.0, 0.0, yaw], t=t, measured_at=m if k else t)
        else:
            x, dx, _ = trk.advance(t)
        xs.append(x[3])
        rates.append(dx[3])
    xs = np.array(xs)
    assert np.all(xs > -math.pi) and np.all(xs <= math.pi)
    assert turned(xs) == pytest.approx(2 * math.pi - 6.0, abs=1e-3) and abs(xs[-1] + 3.0) < 1e-3
    assert np.abs(rates).max() <= 1.0 * (1 + 1e-9)


def test_a_late_heading_turning_steadily_through_pi_is_followed_smoothly():
    # a steady turn at 0.5 rad/s through +-pi, heard at 4 Hz and 0.2 s late: the samples reach the predictor
    # unwrapped, so the output turns on at the target's rate through the crossing (no 2 pi jump in the estimate)
    trk = Tracker(LIM, dt=DT)
    rates = []
    for k in range(2000):
        t = k * DT
        if k % 25 == 0:
            m = max(t - 0.2, 0.0)
            trk.update([0.0, 0.0, 0.0, float(wrap_angle(2.0 + 0.5 * m))], t=t, measured_at=m if k else t)
        else:
            trk.advance(t)
        rates.append(trk.advance(t)[1][3])
    rates = np.array(rates)
    assert np.abs(rates[800:] - 0.5).max() < 0.05, np.abs(rates[800:] - 0.5).max()  # it crosses +-pi at 2.5 s and at 15 s
