"""Limits changed in flight (``Tracker.set_limits``, ``track(limits_schedule=)``): the landing on the new bound
(monotone, no reversal, no undershoot, its closed-form duration), the new limits kept at every integration step from
the entry into their set on (the checking path), batch == stream, bad input (``docs/tracker.md``, section 2)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import step_check
from refshaper import InputError, Limits, Tracker, TrackingGenerator, track
from refshaper._kernels import step_observer as so
from refshaper.limits import LIMIT_RTOL
from refshaper.methods.tracker import _tracker_kernel
from refshaper.methods.tracker.limits_change import apply_limits, check_schedule, redesign, run_scheduled


def landing_time(dv: float, a0: float, A: float, J: float) -> float:
    """The continuous time-optimal landing from ``dv`` above the bound with acceleration ``a0`` (``|a0| <= A``):
    ``docs/tracker.md``, section 2, "Limits changed in flight"."""
    ap = math.sqrt(J * dv + 0.5 * a0 * a0)
    if ap <= A:
        return (a0 + 2.0 * ap) / J
    return (a0 + 2.0 * A) / J + (dv + 0.5 * a0 * a0 / J - A * A / J) / A


def one_step_stream(limits, v_cmd, dt, n, switch, new):
    """A 10 m/s ramp (too fast for either limit), one integration step per update (``dt <= h``): the recorded
    ``V, A, JERK`` are those of every step. ``set_limits(new)`` before update ``switch``."""
    trk = Tracker(limits, dt=dt, noise_std=0.0)
    rows = []
    for k in range(n):
        if k == switch:
            trk.set_limits(new)
        _, dx, ddx = trk.update([v_cmd * k * dt])
        rows.append((dx[0], ddx[0], trk.jerk[0], bool(trk.recovering[0])))
    return np.array(rows)


def test_set_limits_from_8_to_3_at_full_speed_lands_on_3_monotonically():
    dt, switch = 0.01, 1500
    r = one_step_stream(Limits(8.0, 3.0, 4.0), 10.0, dt, 2400, switch, Limits(3.0, 3.0, 4.0))
    v0 = r[switch - 1, 0]
    assert v0 > 7.99  # at full speed
    rec = r[switch:, 3]
    n_rec = int(np.argmin(rec))  # the first update whose step started inside S
    v = r[switch - 1:switch + n_rec, 0]  # through the landing's last step (update n_rec's jerk is the filter's)
    assert np.all(np.diff(v) <= 0.0), "the velocity reversed during the landing"
    assert r[switch:, 0].min() >= 3.0 * (1 - 1e-9), "undershoot below the new bound"
    assert abs(r[switch + n_rec, 0] - 3.0) <= 1e-9 and abs(r[switch + n_rec, 1]) <= 1e-9  # landed on it, a = 0
    assert np.abs(r[switch:, 2]).max() <= 4.0 * (1 + LIMIT_RTOL)  # the landing's jerk within the new limit
    t_star = landing_time(v0 - 3.0, r[switch - 1, 1], 3.0, 4.0)  # 2.417 s
    assert t_star <= n_rec * dt <= t_star + 2 * dt, (n_rec * dt, t_star)
    after = r[switch + n_rec:]
    assert np.all(after[:, 0] <= 3.0 * (1 + LIMIT_RTOL)) and np.all(np.abs(after[:, 1]) <= 3.0 * (1 + LIMIT_RTOL))
    # the same through the checking path: every integration step from the entry on, the extremum inside it too
    t = dt * np.arange(2400)
    (_, before), (_, obs) = observed_schedule(TrackingGenerator(Limits(8.0, 3.0, 4.0), dt=dt), t, 10.0 * t[:, None],
                                              [(float(t[switch]), Limits(3.0, 3.0, 4.0))])
    assert obs[0, so.O_NSTEP] == len(t) - switch - n_rec  # the landing's steps are not the guarantee's
    step_check.assert_within(obs, Limits(3.0, 3.0, 4.0))
    step_check.assert_within(before, Limits(8.0, 3.0, 4.0))


def test_batch_schedule_is_the_stream_bitwise_and_keeps_the_new_limits_at_every_step():
    t = 0.01 * np.arange(3000)
    sched = [(10.0, Limits(3.0, 3.0, 4.0)), (20.0, Limits(8.0, 3.0, 4.0))]
    res = track(Limits(8.0, 3.0, 4.0), 10.0 * t, dt=0.01, limits_schedule=sched)
    trk = Tracker(Limits(8.0, 3.0, 4.0), dt=0.01)
    xs = []
    for k, tk in enumerate(t):
        for ts, lim in sched:
            if k > 0 and t[k - 1] < ts <= tk:
                trk.set_limits(lim)
        xs.append(trk.update([10.0 * tk])[1])
    assert np.array_equal(np.array(xs), res.dx)
    assert res.dx[1999, 0] == pytest.approx(3.0, abs=1e-9) and res.dx[-1, 0] > 7.99  # slowed, then loosened


@st.composite
def limit_modes(draw, n):
    """Per-axis, scalar or vertical limits (every limit mode of ``Limits`` but the euclid norm)."""
    mode = draw(st.sampled_from(["scalar", "per_axis", "vertical"]))
    f = st.floats(0.3, 20.0)
    if mode == "scalar":
        return Limits(draw(f), draw(st.floats(0.3, 10.0)), draw(st.floats(0.5, 50.0)))
    if mode == "per_axis":
        return Limits(tuple(draw(f) for _ in range(n)), tuple(draw(st.floats(0.3, 10.0)) for _ in range(n)),
                      tuple(draw(st.floats(0.5, 50.0)) for _ in range(n)))
    v = draw(f)
    return Limits(v, draw(st.floats(0.3, 10.0)), draw(st.floats(0.5, 50.0)), v_up_max=v * draw(st.floats(0.1, 1.0)),
                  v_down_max=v * draw(st.floats(0.1, 1.0)), vertical_axis=n - 1)


def observed_schedule(est, t, x, sched):
    """The batch face's segments (:func:`run_scheduled`) with one observer per regime, told of its steps once its
    state is inside the regime's set (the observer skips the landing's steps). Returns ``[(limits, obs), ...]``."""
    state = est.initial_state(x[0])
    n, na = x.shape
    out, jerk, extra = np.empty((3, n, na)), np.empty_like(x), np.empty((len(_tracker_kernel.EXTRA_ROWS), n, na))
    p, d, iv = est.params(), est.design, np.r_[0.0, np.diff(t)]
    cuts = [max(int(np.searchsorted(t, ts, side="left")), 1) for ts, _ in sched]
    seen, k0, lim = [], 0, est.limits
    for k1, nxt in [*zip(cuts, [s_[1] for s_ in sched]), (n, None)]:
        obs = so.fresh(na)
        _tracker_kernel.run_range(state, iv, x, p, out, jerk, extra, k0, min(k1, n), obs)
        seen.append((lim, obs))
        k0 = min(k1, n)
        if nxt is not None:
            d = redesign(d, nxt, None)
            apply_limits(state, p, nxt, d.step)
            lim = nxt
    ref = run_scheduled(est, t, x, iv, None, check_schedule(sched, float(t[0])), None)
    assert np.array_equal(ref.x, out[0])  # the same run as the batch face's
    return seen


@settings(max_examples=40, deadline=None)
@given(data=st.data(), n=st.integers(1, 3), seed=st.integers(0, 2**31 - 1), kind=st.sampled_from(
    ["fast_ramp", "steps", "noise", "sine"]))
def test_random_schedules_keep_every_new_limit_from_the_entry_on(data, n, seed, kind):
    """Tighten and loosen at random times on adversarial inputs, every limit mode: every integration step from the
    entry into the new set on keeps the new limits (the checking path)."""
    rng = np.random.default_rng(seed)
    first = data.draw(limit_modes(n))
    times = np.unique(np.round(rng.uniform(1.0, 19.0, data.draw(st.integers(1, 4))), 2))
    sched = [(float(ts), data.draw(limit_modes(n))) for ts in times]
    t = 0.01 * np.arange(2000)
    x = {"fast_ramp": 30.0 * t[:, None] * rng.choice([-1.0, 1.0], n),
         "steps": np.cumsum(rng.uniform(-50, 50, (2000, n)) * (rng.random((2000, 1)) < 0.01), axis=0),
         "noise": rng.normal(0.0, 5.0, (2000, n)),
         "sine": 20.0 * np.sin(rng.uniform(0.5, 3.0) * t[:, None] + rng.uniform(0, 6, n))}[kind]
    checked = 0
    for lim, obs in observed_schedule(TrackingGenerator(first, dt=0.01), t, x, sched):
        seen = obs[:, so.O_NSTEP] > 0
        if seen.any():
            v_lo, v_hi, acc, jerk = lim.per_axis(n)
            r = LIMIT_RTOL
            assert np.all(obs[seen, so.O_VMAX] <= v_hi[seen] * (1 + r)), (obs, lim)
            assert np.all(obs[seen, so.O_VMIN] >= v_lo[seen] * (1 + r)), (obs, lim)
            assert np.all(obs[seen, so.O_AABS] <= acc[seen] * (1 + r)) and np.all(obs[seen, so.O_JABS] <= jerk[seen] * (1 + r))
            assert np.all(obs[seen, so.O_HRATIO] <= 1.0)
            checked += 1
    assert checked >= 1


def test_bad_input_is_one_line():
    trk = Tracker(Limits(8.0, 3.0, 4.0), dt=0.01)
    trk.update([0.0, 0.0])
    for call, words in [
        (lambda: trk.set_limits(Limits((8.0, 8.0, 8.0), 3.0, 4.0)), "2 axes"),
        (lambda: trk.set_limits("fast"), "refshaper.Limits"),
        (lambda: track(Limits(8.0, 3.0, 4.0), np.zeros(10), 0.01, limits_schedule=[(0.0, Limits(3, 3, 4))]),
         "after the first sample"),
        (lambda: track(Limits(8.0, 3.0, 4.0), np.zeros(10), 0.01, limits_schedule=[(0.05, 3.0)]), "not a Limits"),
        (lambda: track(Limits(8.0, 3.0, 4.0), np.zeros(10), 0.01, limits_schedule=[0.05]), r"\(t, Limits\) pairs"),
    ]:
        with pytest.raises(InputError, match=words) as exc:
            call()
        assert "\n" not in str(exc.value)
    assert trk.limits == Limits(8.0, 3.0, 4.0)  # a refused call changed nothing


def test_the_landing_from_random_states_is_monotone_exact_and_near_the_closed_form():
    """The landing alone (:func:`recovery_jerk` step by step) from random states above the bound, random limits and
    steps: every jerk within ``J``, the velocity monotone once ``a <= 0``, no undershoot of its target (the bound less
    ``LAND_RTOL`` of the span) beyond rounding, the duration within two steps of the continuous optimum ``T``, and the
    entry state admitted with braking from it ending *within* the bound, exactly (``docs/tracker.md``, section 2; the
    velocity span up to 60 times the bound landed on, as in session 5's stress run whose entry was 1.1e-11 outside)."""
    from refshaper.methods.tracker import _tracker_layout as L
    from refshaper.methods.tracker._limits_change_kernel import recovery_jerk
    from refshaper.methods.tracker._limits_change_kernel import LAND_RTOL
    from refshaper.methods.tracker._safety_filter_kernel import v_stop

    rng = np.random.default_rng(20)
    st_ = np.zeros((L.N_STATE, 1))
    worst_under, worst_extra = 0.0, -np.inf
    for _ in range(400):
        A, J = rng.uniform(0.5, 5.0), rng.uniform(0.5, 20.0)
        hmax = min(0.01, A / (12.0 * J))
        h = hmax * rng.uniform(0.3, 1.0)
        vt, vlo = rng.uniform(0.5, 5.0), -rng.uniform(0.5, 5.0) * rng.choice([1.0, 30.0])
        v0 = v = vt + rng.uniform(0.0, 10.0) * rng.choice([1.0, 0.01])
        a0 = a = rng.uniform(-A, A)
        if a0 < 0 and (v0 - vt) - a0 * a0 / (2 * J) < 0:
            continue  # heading in faster than the jerk limit can stop at the bound: no landing exists
        st_[L.REC, 0] = 1.0
        vs, n = [v], 0
        while True:
            j = recovery_jerk(st_, 0, v, a, vlo, vt, A, J, h, hmax)
            if math.isnan(j):
                break
            assert abs(j) <= J
            v, a, n = v + a * h + 0.5 * j * h * h, a + j * h, n + 1
            vs.append(v)
        vs = np.array(vs)
        k = int(np.ceil(max(a0, 0.0) / (J * h))) + 1  # past the first ramp's turn (a0 > 0)
        assert np.all(np.diff(vs[k:]) <= 1e-12 * vt), "the velocity reversed"
        assert v <= vt and v_stop(v, a, J, hmax) <= vt, (v - vt, a)  # the entry: inside S, no tolerance
        target = vt - LAND_RTOL * (abs(vt) + abs(vlo))
        worst_under = max(worst_under, (target - vs.min()) / (J * h * h))
        worst_extra = max(worst_extra, n - landing_time(v0 - vt, a0, A, J) / h)
    assert worst_under < 1e-6, worst_under
    assert worst_extra <= 2.0, worst_extra


def test_angle_axes_keep_their_modes():
    # (the timed faces take angle axes since h20n's second landing: tests/test_tracker_angles.py, the late heading)
    yaw = Tracker(Limits(8.0, 3.0, 4.0, wrap_axes=(1,)), dt=0.01)
    yaw.update([0.0, 0.0])
    with pytest.raises(InputError, match="wrap_axes"):
        yaw.set_limits(Limits(3.0, 3.0, 4.0))
    yaw.set_limits(Limits(3.0, 3.0, 4.0, wrap_axes=(1,)))  # the same angle axes: per axis, as any axis
