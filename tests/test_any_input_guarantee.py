"""The paper's generator with gains of ``synthesize(..., guarantee="any_input")``: (29) and (31) for any input.

The argument is in docs/k2_bar.md, section 7: with ``m1 <= V_bar``, ``m2 + 0.5 m1 k1 V_bar <= A`` and Euler steps
``h <= 2/(m1 k1 + m2 k2)``, one Euler step maps ``|x2| <= V_bar`` into itself whatever the input, and then
``|dx2/dt| <= m2 + 0.5 m1 k1 V_bar <= A``. Here random bounds meet random adversarial inputs; the printed
(32)-(35) gains are shown to break the same bounds on such inputs (the finding that motivated the guarantee).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import step_check
from refshaper import Bounds, BoundsError, Gains, SigmoidGenerator, check_gains, generate, synthesize
from refshaper._kernels import step_observer as so
from refshaper.limits import LIMIT_RTOL
from refshaper.methods.generator.synthesis import any_input_step

KINDS = ("steps", "noise", "outliers", "fast_ramp", "nan_bursts", "jittered")


def adversarial(kind: str, rng: np.random.Generator, n: int, v_max: float, dt: float):
    """``(t, signal)`` of an input the premise (17) of the paper's analysis does not cover (3 axes)."""
    t = dt * np.arange(n)
    if kind == "steps":
        jumps = rng.uniform(-1000.0, 1000.0, (n, 3)) * (rng.random((n, 1)) < 0.02)
        x = np.cumsum(jumps, axis=0)
    elif kind == "noise":
        x = rng.normal(0.0, rng.uniform(0.1, 100.0), (n, 3))
    elif kind == "outliers":
        sigma = rng.uniform(0.01, 1.0)
        x = v_max * 0.3 * t[:, None] + rng.normal(0.0, sigma, (n, 3))
        x += 100.0 * sigma * rng.choice([-1.0, 1.0], (n, 3)) * (rng.random((n, 3)) < 0.01)
    elif kind == "fast_ramp":
        x = rng.uniform(3.0, 10.0) * v_max * t[:, None] * rng.choice([-1.0, 1.0], 3)
    elif kind == "nan_bursts":
        x = rng.normal(0.0, 5.0 * v_max * dt, (n, 3)).cumsum(axis=0) + rng.normal(0.0, 1.0, (n, 3))
        for start in rng.integers(1, n - 1, 5):
            x[start:start + rng.integers(1, 50)] = np.nan
    else:  # jittered and irregular sample times, on a step-and-noise input
        t = np.cumsum(dt * rng.uniform(0.2, 3.0, n))
        x = rng.normal(0.0, 10.0, (n, 3)) + 100.0 * (t[:, None] > t[n // 2])
    return t, x


@st.composite
def any_input_bounds(draw):
    v = draw(st.floats(0.3, 30.0))
    return Bounds(v_max=v, overload_max=draw(st.floats(0.03, 5.0)), overload_rate_max=draw(st.floats(1.0, 1000.0)),
                  ref_speed_max=v * draw(st.floats(0.05, 0.75)))


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # slow-generator and step notices of the synthesis
@settings(max_examples=40, deadline=None)
@given(b=any_input_bounds(), kind=st.sampled_from(KINDS), seed=st.integers(0, 2**31 - 1),
       dt=st.floats(1e-3, 3e-2))
def test_any_input_gains_keep_29_and_31_on_adversarial_inputs(b, kind, seed, dt):
    try:
        g = synthesize(b)
    except BoundsError:
        return  # (33) unsolvable for these limits: nothing is promised, and the error says what to change
    rng = np.random.default_rng(seed)
    t, x = adversarial(kind, rng, 400, b.v_max, dt)
    step = min(1e-3, any_input_step(g))
    est = SigmoidGenerator(g, step=step, nan_policy="hold")
    res = est.run(t, x)
    assert np.abs(res.dx).max() <= b.v_max * (1 + LIMIT_RTOL)
    assert np.abs(res.ddx).max() <= b.accel_max * (1 + LIMIT_RTOL)
    # and at every Euler sub-step, through the kernel's checking path (bitwise the same run)
    out, obs = step_check.generator_run(g, step, t, x)
    assert np.array_equal(out, np.stack([res.x, res.dx, res.ddx]))
    assert np.all(obs[:, so.O_NSTEP] > 0)
    assert np.all(np.maximum(obs[:, so.O_VMAX], -obs[:, so.O_VMIN]) <= b.v_max * (1 + LIMIT_RTOL))
    assert np.all(obs[:, so.O_AABS] <= b.accel_max * (1 + LIMIT_RTOL))


def test_printed_synthesis_breaks_29_on_steps_and_any_input_does_not():
    # the failure the reliability issue reported: (34) lets m1 reach 1.25 V_bar, a stepping reference drives
    # ||x2|| above V_bar; the any-input gains of the same limits keep it within
    b = Bounds(v_max=4.0, overload_max=2.0, overload_rate_max=800.0, ref_speed_max=2.0)
    x = np.repeat(np.arange(0.0, 2000.0, 100.0), 100)[:, None] * np.ones(3)
    printed = Gains(m1=4.5, k1=3.0, m2=20.0, k2=10.0)  # inside (34): m1 <= 1.25 V_bar - 2.75/k2 = 4.725
    assert all(r.holds for r in check_gains(printed, b, guarantee="paper"))
    paper = generate(printed, x, dt=0.01)
    assert np.abs(paper.x2).max() > b.v_max  # the steps drive x2 to m1 = 4.5
    ours = generate(synthesize(b), x, dt=0.01)
    assert np.abs(ours.x2).max() <= b.v_max * (1 + LIMIT_RTOL)
    assert np.abs(ours.dx2).max() <= b.accel_max * (1 + LIMIT_RTOL)
