"""Batch layer (refshaper.batch) and the streaming fast path: every channel equals the single-signal face bitwise."""

import numba
import numpy as np
import pytest

from refshaper import (PAPER_GAINS_43, FilterConstant, Generator, InputError, generate, lowpass, simulate)
from refshaper.vehicles.closed_loop import simulate_many
from refshaper.contract.channels import channel_blocks
from refshaper.methods.generator.generator_batch import generate_many
from refshaper.methods.lowpass.filters_batch import lowpass_many
from refshaper.references import paper_polyline

RNG = np.random.default_rng(7)


def noisy_signals(n_signals, n, n_axes, dt=1e-3):
    t = dt * np.arange(n)
    base = paper_polyline(t + 4.5)[:, :n_axes]
    return base[None] + RNG.normal(0.0, 0.3, (n_signals, n, n_axes))


@pytest.mark.parametrize("method, dt, step", [("euler", 1e-3, 1e-4), ("euler", 1e-4, None), ("rk4", 1e-2, 1e-3)])
@pytest.mark.parametrize("n_blocks", [1, 3, None])
def test_generate_many_equals_generate(method, dt, step, n_blocks):
    chi = noisy_signals(5, 300, 3, dt)
    out = generate_many(PAPER_GAINS_43, chi, dt, method=method, step=step, n_blocks=n_blocks)
    assert out.x1.shape == chi.shape
    for i in range(chi.shape[0]):
        ref = generate(PAPER_GAINS_43, chi[i], dt, method=method, step=step)
        for name in ("x1", "x2", "dx2"):
            np.testing.assert_array_equal(getattr(out, name)[i], getattr(ref, name))


def test_generate_many_initial_state_broadcasts():
    chi = noisy_signals(3, 50, 2)
    x1_0 = np.array([[0.0, 1.0], [2.0, 3.0], [4.0, 5.0]])
    out = generate_many(PAPER_GAINS_43, chi, 1e-3, x1_0=x1_0, x2_0=0.5)
    for i in range(3):
        ref = generate(PAPER_GAINS_43, chi[i], 1e-3, x1_0=x1_0[i], x2_0=[0.5, 0.5])
        np.testing.assert_array_equal(out.x2[i], ref.x2)


def test_generate_many_same_on_one_and_two_threads():
    chi = noisy_signals(4, 200, 3)
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = generate_many(PAPER_GAINS_43, chi, 1e-3)
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        many = generate_many(PAPER_GAINS_43, chi, 1e-3)
    finally:
        numba.set_num_threads(before)
    np.testing.assert_array_equal(one.dx2, many.dx2)


@pytest.mark.parametrize("bad, match", [(np.zeros((2, 3, 4, 5)), "shape"), (np.full((2, 3, 1), np.nan), "non-finite"),
                                        ("abc", "numeric")])
def test_generate_many_refuses_bad_input(bad, match):
    with pytest.raises(InputError, match=match):
        generate_many(PAPER_GAINS_43, bad, 1e-3)


def test_generate_many_refuses_bad_initial_state():
    with pytest.raises(InputError, match="broadcast"):
        generate_many(PAPER_GAINS_43, np.zeros((2, 5, 3)), 1e-3, x1_0=[1.0, 2.0])


@pytest.mark.parametrize("method", ["exact", "euler", "rk4"])
def test_lowpass_many_equals_lowpass(method):
    x = noisy_signals(4, 200, 2)
    y = lowpass_many(x, 1e-3, cutoff=10.0, method=method, tau0=0.0)
    for i in range(4):
        np.testing.assert_array_equal(y[i], lowpass(x[i], 1e-3, cutoff=10.0, method=method, tau0=0.0))


def test_simulate_many_equals_simulate():
    dt = 1e-3
    t = dt * np.arange(400)
    truth = paper_polyline(t)
    chi = truth[None] + RNG.normal(0.0, 0.3, (3, t.size, 3))
    kw = dict(prefilter=FilterConstant(time_constant=0.1), plant="canonical")
    runs = simulate_many(chi, dt, PAPER_GAINS_43, chi_true=truth, workers=2, **kw)
    for i, r in enumerate(runs):
        ref = simulate(chi[i], dt, PAPER_GAINS_43, chi_true=truth, **kw)
        for name in ("x1", "dx2", "y1", "u", "flight"):
            np.testing.assert_array_equal(getattr(r, name), getattr(ref, name))
        np.testing.assert_array_equal(r.e1, ref.e1)


def test_simulate_many_refuses_bad_truth():
    with pytest.raises(InputError, match="chi_true"):
        simulate_many(np.zeros((2, 10, 3)), 1e-3, PAPER_GAINS_43, chi_true=np.zeros((5, 3)))


def test_channel_blocks_cover_all_channels():
    for n, b in ((10, 3), (5, 8), (1, 1), (100_001, 2)):
        bounds = channel_blocks(n, b)
        assert bounds[0] == 0 and bounds[-1] == n and np.all(np.diff(bounds) > 0)


def test_streaming_fast_path_equals_batch():
    """The fast path (ndarray, nominal dt) and the general path (lists, held NaN) give the batch numbers."""
    chi = noisy_signals(1, 500, 3)[0]
    ref = generate(PAPER_GAINS_43, chi, 1e-3)
    gen = Generator(PAPER_GAINS_43, chi[0], dt=1e-3)
    outs = [gen.update(row if k % 3 else row.tolist()) for k, row in enumerate(chi)]
    np.testing.assert_array_equal(np.array([o.ddx for o in outs]), ref.dx2)
    np.testing.assert_array_equal(np.array([o.x for o in outs]), ref.x1)
    # returned arrays are the caller's: the next update does not change them
    kept = outs[-1].dx.copy()
    gen.update(chi[-1])
    np.testing.assert_array_equal(outs[-1].dx, kept)


def test_streaming_fast_path_keeps_nan_policy():
    chi = noisy_signals(1, 20, 2)[0]
    held = chi.copy()
    held[5, 1] = np.nan
    ref = generate(PAPER_GAINS_43, np.where(np.isnan(held), np.roll(held, 1, axis=0), held), 1e-3)
    gen = Generator(PAPER_GAINS_43, chi[0], dt=1e-3, nan_policy="hold")
    outs = []
    for k, row in enumerate(held):
        outs.append(gen.update(row))
        assert gen.last_held == (k == 5)
    assert gen.held_count == 1
    np.testing.assert_array_equal(np.array([o.ddx for o in outs]), ref.dx2)
    strict = Generator(PAPER_GAINS_43, chi[0], dt=1e-3)
    strict.update(chi[0])
    with pytest.raises(InputError, match="not finite"):
        strict.update(held[5])
    with pytest.raises(InputError, match="expected 2"):
        strict.update(np.zeros(3))
