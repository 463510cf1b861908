"""The horizontal Euclidean norm (``Limits(..., horizontal_norm="euclid")``): the vector safety filter keeps the set
``S_2`` of docs/tracker.md section 2.1, the tracker keeps the norms at every integration step for any input, and a
straight leg at any heading reaches the full horizontal speed."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import step_check
from refshaper import Limits, Tracker, TrackingGenerator, track
from refshaper.errors import BoundsError, InputError
from refshaper.methods.tracker import _norm_filter_kernel as NF
from refshaper.methods.tracker import _tracker_layout as L
from refshaper.methods.tracker.norm_filter import admissible_norm, start_margin_norm
from refshaper.methods.tracker.safety_filter import admissible
from test_tracker import adversarial

BOX = Path(__file__).parent / "data" / "missions" / "px4_MC_mission_box.plan"


# --- the set S_2 and the filter, written from their definitions --------------------------------------------------
def in_S2(v, a, V, A, J, hmax, tol=0.0):
    """S_2 of docs/tracker.md 2.1 from its definition: |v| <= V, |a| <= A, |v + a/|a| (|a|^2/2J + min(|a| h/2,
    J h^2/8))| <= V."""
    na = float(np.hypot(*a))
    d = na * na / (2.0 * J) + min(na * hmax / 2.0, J * hmax * hmax / 8.0)
    b = v + (a / na) * d if na > 0.0 else v
    return np.hypot(*v) <= V * (1 + tol) and na <= A * (1 + tol) and np.hypot(*b) <= V * (1 + tol)


def peak_speed(v, a, j, h):
    """The largest |v + a t + j t^2/2| on [0, h]: the ends and the real roots in (0, h) of d|v|^2/dt (numpy.roots)."""
    coef = np.array([0.5 * j @ j, 1.5 * a @ j, a @ a + v @ j, v @ a])
    big = np.abs(coef).max()
    while len(coef) > 1 and abs(coef[0]) <= 1e-14 * big:  # a vanishing leading term: its root is far off
        coef = coef[1:]
    roots = np.roots(coef) if big > 0 and len(coef) > 1 else []
    ts = [0.0, h] + [r.real for r in roots if abs(r.imag) < 1e-9 * h and 0.0 < r.real < h] + list(
        np.linspace(0.0, h, 201))  # and a dense grid, a lower bound whatever the roots
    return max(float(np.hypot(*(v + a * t + 0.5 * j * t * t))) for t in ts)


@settings(max_examples=300, deadline=None)
@given(ang_a=st.floats(0.0, 2 * math.pi), ang_v=st.floats(0.0, 2 * math.pi), fa=st.floats(0.0, 1.0),
       fv=st.floats(0.0, 1.0), boundary=st.booleans(), hmax=st.floats(1e-4, 0.1), hfrac=st.floats(1e-3, 1.0),
       J=st.floats(0.1, 100.0),
       jn=st.lists(st.tuples(st.floats(-1e6, 1e6), st.floats(-1e6, 1e6)), min_size=1, max_size=30))
def test_the_norm_filter_keeps_any_state_of_S2_in_S2(ang_a, ang_v, fa, fv, boundary, hmax, hfrac, J, jn):
    # a state anywhere in S_2 (or on its boundary, |b| = V), any nominal jerks, any step h <= hmax: every step's
    # jerk in the J-disc, the speed <= V at every instant of the step (the exact peak), the state in S_2 after
    V, A = 3.0, 2.0
    a = fa * A * np.array([math.cos(ang_a), math.sin(ang_a)])
    na = np.hypot(*a)
    d = na * na / (2 * J) + min(na * hmax / 2, J * hmax * hmax / 8)
    b = (V if boundary else fv * V) * np.array([math.cos(ang_v), math.sin(ang_v)])
    v = b - (a / na) * d if na > 0 else b
    assume(in_S2(v, a, V, A, J, hmax))
    h = hmax * hfrac
    s = np.zeros((L.N_STATE, 3))  # axes 0, 1 horizontal, 2 vertical (hnorm = 1 + 2)
    for jx, jy in jn:
        j_n = np.array([jx, jy])
        j_n *= J / np.hypot(*j_n) if np.hypot(*j_n) > J else 1.0  # the law's output: in the J-disc
        s[L.V, :2], s[L.A, :2], s[L.JERK, :2] = v, a, j_n
        mu, sb = NF.safe_mix(s, 3.0, 0, V, A, J, h, hmax)
        assert 0.0 <= mu <= 1.0
        j = (1.0 - mu) * j_n - mu * sb * a
        assert np.hypot(*j) <= J * (1 + 1e-12)
        assert peak_speed(v, a, j, h) <= V * (1 + 1e-12)
        v, a = v + a * h + 0.5 * j * h * h, a + j * h
        assert in_S2(v, a, V, A, J, hmax, tol=1e-12), (v, a)


def test_braking_along_a_moves_v_on_the_segment_to_b():
    # docs/tracker.md 2.1: under j_b the acceleration keeps its direction and the velocity runs along [v, b(v, a)]
    J, h, V = 4.0, 0.01, 5.0
    a = np.array([1.8, -2.1])
    u = a / np.hypot(*a)
    d = np.hypot(*a) ** 2 / (2 * J) + J * h * h / 8
    b = np.array([0.0, -V]) * 0.999
    v = b - u * d
    s = np.zeros((L.N_STATE, 3))
    for _ in range(10000):
        s[L.V, :2], s[L.A, :2] = v, a
        j = -NF.braking_scale(s, 3.0, 0, J, h) * a
        v, a = v + a * h + 0.5 * j * h * h, a + j * h
        w = v - b
        assert abs(w[0] * u[1] - w[1] * u[0]) < 1e-12 and w @ u <= 1e-12 and np.hypot(*v) <= V
        assert a @ u >= 0.0  # never past 0
        if not a.any() or np.hypot(*a) < 1e-14:
            break
    assert np.hypot(*a) < 1e-14 and np.hypot(*(v - b)) < J * h * h  # braking ends within the step term of b


# --- the tracker under the norm, at every integration step, both modes ------------------------------------------
@st.composite
def norm_case(draw):
    v = draw(st.floats(0.3, 30.0))
    acc = draw(st.floats(0.1, 30.0))
    jerk = draw(st.floats(0.1, 300.0))
    f = [draw(st.floats(0.1, 1.0)) for _ in range(4)]
    kw = dict(v_up_max=v * f[0], v_down_max=v * f[1], accel_vertical_max=acc * f[2], vertical_axis=2)
    jerks = (jerk, jerk, jerk * f[3])
    kind = draw(st.sampled_from(["steps", "noise", "outliers", "fast_ramp", "nan_bursts", "jittered"]))
    start = draw(st.sampled_from(["rest", "inside", "boundary"]))
    return (v, acc, jerks, kw), kind, draw(st.integers(0, 2**31 - 1)), draw(st.floats(1e-3, 5e-2)), start


def start_in_S2(lim, h, start, rng):
    """``(v0, a0)`` with the horizontal pair in S_2 (rest, inside, on the boundary) and the vertical axis in S."""
    v_lo, v_hi, acc, jerk = lim.per_axis(3)
    v0, a0 = np.zeros(3), np.zeros(3)
    if start == "rest":
        return v0, a0
    V, A, J = v_hi[0], acc[0], jerk[0]
    for _ in range(100):
        a = rng.uniform(0, A) * np.array([math.cos(q := rng.uniform(0, 2 * math.pi)), math.sin(q)])
        na = np.hypot(*a)
        d = na * na / (2 * J) + min(na * h / 2, J * h * h / 8)
        r = V if start == "boundary" else rng.uniform(0, V)
        v = r * np.array([math.cos(q := rng.uniform(0, 2 * math.pi)), math.sin(q)]) - (a / na) * d
        v *= 1 - start_margin_norm(na, V, J, h) / V  # the admission's rounding margin: inward by it
        for _ in range(64):
            if admissible_norm(v, a, V, A, J, h):
                break
            v *= 1 - 1e-15  # rounding: inward
        if admissible_norm(v, a, V, A, J, h):
            v0[:2], a0[:2] = v, a
            break
    a = rng.uniform(-acc[2], acc[2])  # the vertical axis: as tests/test_tracker.py's admissible_start
    d = a * a / (2 * jerk[2]) + min(abs(a) * h / 2, jerk[2] * h * h / 8)
    lo, hi = (v_lo[2], v_hi[2] - d) if a > 0 else (v_lo[2] + d, v_hi[2])
    if lo <= hi:
        vz = rng.uniform(lo, hi)
        if admissible(vz, a, v_lo[2], v_hi[2], acc[2], jerk[2], h):
            v0[2], a0[2] = vz, a
    return v0, a0


@settings(max_examples=40, deadline=None)
@given(case=norm_case(), mode=st.sampled_from(["euclid", "inf"]))
def test_the_norms_hold_at_every_step_on_adversarial_inputs(case, mode):
    (v, acc, jerks, kw), kind, seed, dt, start = case
    lim = Limits(v, acc, jerks, horizontal_norm=mode, **kw)
    rng = np.random.default_rng(seed)
    t, x = adversarial(kind, rng, 600, v, dt)
    est = TrackingGenerator(lim, dt=dt)
    v0, a0 = start_in_S2(lim, est.design.step, start, rng) if mode == "euclid" else (None, None)
    est = TrackingGenerator(lim, dt=dt, v0=v0, a0=a0)
    out, obs = step_check.tracker_run(est, t, x)
    res = est.run(t, x, nan_policy="hold")
    assert np.array_equal(out, np.stack([res.x, res.dx, res.ddx]))  # the checking path is the production kernel
    step_check.assert_within(obs, lim)


def test_the_step_check_sees_a_broken_norm():
    # the check can fail: a tracker under a horizontal limit of 9 m/s flies the diagonal at 9 m/s (6.4 m/s per
    # axis, within 8), and the step check of the norm against 8 m/s refuses the run
    lim = Limits(8.0, 3.0, 4.0, vertical_axis=2, horizontal_norm="euclid")
    t = np.arange(0.0, 20.0, 0.01)
    x = np.column_stack([100.0 * (t > 0.5), 100.0 * (t > 0.5), 0 * t])
    est = TrackingGenerator(lim, dt=0.01)
    out, obs = step_check.tracker_run(est, t, x)
    step_check.assert_within(obs, lim)
    loose = TrackingGenerator(Limits(9.0, 3.0, 4.0, vertical_axis=2, horizontal_norm="euclid"), dt=0.01)
    out, obs = step_check.tracker_run(loose, t, x)
    with pytest.raises(AssertionError, match="speed"):
        step_check.assert_within(obs, lim)


# --- direction preserved ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("target", ["far_point", "too_fast_ramp"])
def test_a_straight_leg_at_any_heading_reaches_the_horizontal_speed_limit(target):
    lim = Limits(8.0, 3.0, 4.0, v_up_max=3.0, v_down_max=1.5, vertical_axis=2, horizontal_norm="euclid")
    t = np.arange(0.0, 30.0, 0.01)
    worst = []
    for deg in range(0, 360, 15):
        u = np.array([math.cos(math.radians(deg)), math.sin(math.radians(deg))])
        s = 300.0 * (t > 0.5) if target == "far_point" else 20.0 * t
        x = np.column_stack([s * u[0], s * u[1], 0.0 * t])
        r = track(lim, x, 0.01)
        speed = np.hypot(r.dx[:, 0], r.dx[:, 1])
        cross = np.abs(r.x[:, 0] * u[1] - r.x[:, 1] * u[0])
        assert speed.max() <= 8.0 * (1 + 1e-9) and cross.max() < 1e-6 * 300.0, (deg, speed.max(), cross.max())
        worst.append(speed.max() / 8.0)
    assert min(worst) >= 0.95, worst  # today's per-axis filter on the same legs: 1.414 on the diagonals


def test_the_per_axis_mode_is_what_it_was_on_a_diagonal():
    # the default ("inf") keeps each axis within v_max: the diagonal flies at sqrt(2) v_max (why the norm exists)
    lim = Limits(8.0, 3.0, 4.0, vertical_axis=2)
    t = np.arange(0.0, 30.0, 0.01)
    x = np.column_stack([300.0 * (t > 0.5), 300.0 * (t > 0.5), 0.0 * t])
    r = track(lim, x, 0.01)
    assert np.hypot(r.dx[:, 0], r.dx[:, 1]).max() == pytest.approx(8.0 * math.sqrt(2), rel=1e-6)


def test_stream_equals_batch_bitwise_under_the_norm():
    lim = Limits(5.0, 3.0, 4.0, vertical_axis=2, horizontal_norm="euclid")
    rng = np.random.default_rng(5)
    t = np.arange(0.0, 10.0, 0.01)
    x = np.cumsum(rng.normal(0, 0.3, (len(t), 3)), axis=0)
    r = track(lim, x, 0.01)
    trk = Tracker(lim, dt=0.01)
    got = np.array([trk.update(x[k])[1] for k in range(len(t))])
    assert np.array_equal(got, r.dx)


def test_an_initial_state_outside_S2_is_refused_in_one_line():
    lim = Limits(5.0, 3.0, 4.0, vertical_axis=2, horizontal_norm="euclid")
    # each component within the limits and in the per-axis S, the norm not: 4.9 m/s at 45 degrees accelerating
    with pytest.raises(BoundsError, match="cannot be kept within the norm limits") as e:
        track(lim, np.zeros((10, 3)), 0.01, v0=[3.5, 3.5, 0.0], a0=[1.0, 1.0, 0.0])
    assert "\n" not in str(e.value)
    with pytest.raises(BoundsError, match="one jerk_max for the horizontal axes"):
        Limits(5.0, 3.0, (4.0, 5.0, 1.0), vertical_axis=2, horizontal_norm="euclid")
    Limits(5.0, 3.0, (4.0, 4.0, 1.0), vertical_axis=2, horizontal_norm="euclid")  # a vertical jerk of its own: fine


# --- vehicles: the key, a mission under the norm, the CLI's refusal ----------------------------------------------
def test_a_vehicle_file_under_the_norm_flies_a_mission_within_the_norms(tmp_path, capsys):
    from refshaper.cli import main
    from refshaper.missions import read_plan, smooth_mission
    from refshaper.vehicles.vehicle import load_vehicle

    veh = tmp_path / "quad.toml"
    veh.write_text('name = "norm quad"\nhorizontal_norm = "euclid"\n')
    v = load_vehicle(veh)
    assert v.limits().horizontal_norm == "euclid" and v.limits().horizontal_axes(3) == [0, 2]
    res = smooth_mission(read_plan(BOX),
                         vehicle=v)
    h = np.hypot(res.velocity[:, 0], res.velocity[:, 2]), np.hypot(res.acceleration[:, 0], res.acceleration[:, 2])
    assert h[0].max() <= v.v_max * (1 + 1e-9) and h[1].max() <= v.accel_max * (1 + 1e-9)
    assert res.limits_check.all_within  # the report checks the norms (refshaper.limits.check_limits)
    veh.write_text('name = "bad"\nhorizontal_norm = "l2"\n')
    out = tmp_path / "o"
    assert main(["smooth", str(BOX),
                 "--vehicle", str(veh), "--out", str(out), "--no-plots"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "horizontal_norm must be" in err and not out.exists()


def test_limits_changed_in_flight_under_the_norm():
    # the values may change (the horizontal state inside the new set); the shape may not; a horizontal state outside
    # the new S_2 is refused before any change (the landing into new limits is per axis only)
    lim = Limits(8.0, 3.0, 4.0, vertical_axis=2, horizontal_norm="euclid")
    t = np.arange(0.0, 30.0, 0.01)
    x = np.column_stack([300.0 * (t > 0.5), 300.0 * (t > 0.5), 0 * t])
    trk = Tracker(lim, dt=0.01)
    for k in range(1500):
        trk.update(x[k])
    with pytest.raises(InputError, match="outside the new limits' set"):
        trk.set_limits(Limits(3.0, 3.0, 4.0, vertical_axis=2, horizontal_norm="euclid"))
    assert trk.limits is lim
    with pytest.raises(InputError, match="change horizontal_norm"):
        trk.set_limits(Limits(8.0, 3.0, 4.0, vertical_axis=2))
    trk.set_limits(Limits(10.0, 3.0, 4.0, vertical_axis=2, horizontal_norm="euclid"))
    speed = [np.hypot(*trk.update(x[k])[1][:2]) for k in range(1500, 2500)]
    assert max(speed) <= 10.0 * (1 + 1e-9) and max(speed) > 9.5  # the new limit, reached
    assert not trk.recovering.any()
