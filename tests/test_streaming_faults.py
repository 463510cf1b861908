"""The streaming generator meets NaN samples, dropouts and irregular sample times (hypothesis properties).

Properties:
* ``nan_policy="hold"`` is exactly "feed the last valid value instead", flagged and counted;
* updates at irregular times ``t`` integrate over the actual interval: a stream sampled at irregular
  multiples of a base period equals the batch run on the zero-order-held signal at that period;
* with synthesised gains and an admissible reference (per-axis speed <= X2), NaN gaps and irregular
  sampling (held values resume with a jump) never push ``x2`` past ``V_bar`` nor ``dx2`` past ``3 g U``;
  ``|x2| <= m1`` holds for any input at all (the sign of the sigmoid feedback of (30) forces it).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from refshaper import Bounds, synthesize
from refshaper.errors import InputError
from refshaper.methods.generator.generator import Generator, generate

BOUNDS = Bounds(v_max=5.0, overload_max=2.0, overload_rate_max=200.0, ref_speed_max=2.0)
GAINS = synthesize(BOUNDS)
SETTINGS = settings(max_examples=60, deadline=None)


@st.composite
def admissible_stream(draw, n_max=120):
    """Irregular sample times, a piecewise-linear reference with per-axis speed <= X2, and NaN gaps."""
    n = draw(st.integers(10, n_max))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    dts = rng.uniform(1e-3, 0.06, n - 1)
    t = np.concatenate([[0.0], np.cumsum(dts)])
    vel = rng.uniform(-1, 1, (n - 1, 3)) * BOUNDS.ref_speed_max
    # keep the velocity for runs of samples (corners are where it changes)
    runs = rng.integers(1, 30, n)
    for k in range(1, n - 1):
        if k % runs[k] != 0:
            vel[k] = vel[k - 1]
    chi = np.vstack([np.zeros(3), np.cumsum(vel * dts[:, None], axis=0)]) + rng.uniform(-50, 50, 3)
    noisy = chi.copy()
    p_nan = draw(st.sampled_from([0.0, 0.05, 0.3]))
    mask = rng.random((n, 3)) < p_nan
    mask[0] = False
    if draw(st.booleans()):  # one long dropout of all axes
        a = int(rng.integers(1, n - 1))
        mask[a : a + int(rng.integers(1, 40))] = True
    noisy[mask] = rng.choice([np.nan, np.inf, -np.inf], size=int(mask.sum()))
    return t, chi, noisy, mask


@SETTINGS
@given(admissible_stream())
def test_hold_equals_feeding_last_valid_value(data):
    t, _, noisy, mask = data
    held = noisy.copy()
    for k in range(1, len(t)):
        held[k] = np.where(mask[k], held[k - 1], held[k])
    g1 = Generator(GAINS, noisy[0], nan_policy="hold", method="rk4")
    g2 = Generator(GAINS, held[0], method="rk4")
    flags = []
    for k in range(len(t)):
        a = g1.update(noisy[k], t=t[k])
        b = g2.update(held[k], t=t[k])
        flags.append(g1.last_held)
        assert np.array_equal(a.x, b.x) and np.array_equal(a.dx, b.dx) and np.array_equal(a.ddx, b.ddx)
    assert flags == mask.any(axis=1).tolist()
    assert g1.held_count == int(mask.any(axis=1).sum())


@SETTINGS
@given(st.integers(0, 2**32 - 1), st.sampled_from(["euler", "rk4"]))
def test_irregular_times_equal_batch_on_held_signal(seed, method):
    rng = np.random.default_rng(seed)
    base = 0.01
    gaps = rng.integers(1, 8, 60)  # dropouts of 0..6 samples between received ones
    idx = np.concatenate([[0], np.cumsum(gaps)])
    chi_fine = np.cumsum(rng.uniform(-1, 1, (idx[-1] + 1, 2)) * BOUNDS.ref_speed_max * base, axis=0)
    # what a real-time loop holds between received samples
    held = chi_fine[idx[np.searchsorted(idx, np.arange(idx[-1] + 1), side="right") - 1]]
    step = 1e-4 if method == "euler" else 1e-3
    batch = generate(GAINS, held, base, method=method, step=step, hold="zoh")  # a zero-order hold across dropouts
    gen = Generator(GAINS, chi_fine[0], method=method, step=step, hold="zoh")
    for k in idx:
        est = gen.update(chi_fine[k], t=k * base)
        np.testing.assert_allclose(est.x, batch.x1[k], rtol=0, atol=1e-9)
        np.testing.assert_allclose(est.dx, batch.x2[k], rtol=0, atol=1e-9)
        np.testing.assert_allclose(est.ddx, batch.dx2[k], rtol=0, atol=1e-8)


@SETTINGS
@given(admissible_stream(n_max=200))
def test_bounds_hold_through_nan_gaps_and_irregular_times(data):
    t, _, noisy, _ = data
    gen = Generator(GAINS, noisy[0], x2_0=np.zeros(3), nan_policy="hold", method="rk4")
    for k in range(len(t)):
        est = gen.update(noisy[k], t=t[k])
        assert np.all(np.isfinite(est.x)) and np.all(np.isfinite(est.dx)) and np.all(np.isfinite(est.ddx))
        assert np.abs(est.dx).max() <= BOUNDS.v_max
        assert np.abs(est.dx).max() <= GAINS.m1 * (1 + 1e-12)
        assert np.abs(est.ddx).max() <= BOUNDS.accel_max


@SETTINGS
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True, width=64), min_size=3, max_size=90),
       st.floats(1e-3, 0.2))
def test_any_input_keeps_x2_within_m1(values, dt):
    """Arbitrary (even absurd) samples: x2 never exceeds m1 and nothing becomes non-finite."""
    s = np.array(values)
    s = s[: len(s) // 3 * 3].reshape(-1, 3)
    s = np.clip(np.nan_to_num(s, nan=np.nan, posinf=1e6, neginf=-1e6), -1e6, 1e6)
    first = np.where(np.isfinite(s[0]), s[0], 0.0)
    s[0] = first  # the first sample must be valid (there is nothing to hold yet): tested below
    gen = Generator(GAINS, first, x2_0=np.zeros(3), nan_policy="hold", method="rk4", dt=dt)
    for row in s:
        est = gen.update(row)
        assert np.all(np.isfinite(est.dx)) and np.abs(est.dx).max() <= GAINS.m1 * (1 + 1e-12)


def test_stream_errors_are_input_errors():
    gen = Generator(GAINS, [0.0, 0.0], nan_policy="raise", dt=0.01)
    with pytest.raises(InputError, match="not finite"):
        gen.update([np.nan, 0.0])
    g = Generator(GAINS, [0.0, 0.0], nan_policy="hold")
    g.update([0.0, 0.0], t=1.0)
    with pytest.raises(InputError, match="not after the previous"):
        g.update([0.0, 0.0], t=1.0)
    with pytest.raises(InputError, match="not after the previous"):
        g.update([0.0, 0.0], t=0.5)
    with pytest.raises(InputError):
        g.update([0.0, 0.0], t=float("nan"))
    with pytest.raises(InputError, match="first sample is not finite"):
        Generator(GAINS, [0.0, 0.0], nan_policy="hold", dt=0.01).update([np.nan, 0.0])
