"""Every baseline honours the estimator contract: streaming and batch faces agree, input is checked."""

from __future__ import annotations

import numpy as np
import pytest

from refshaper.methods.baselines import BASELINES
from refshaper.errors import InputError
from refshaper.contract import Estimator

OPTIONS = {
    "hgo": dict(bandwidth=8.0),
    "levant": dict(lipschitz=5.0),
    "han_td": dict(r=10.0, h0_ratio=3.0),
    "kalman": dict(q=1.0, r=0.1),
    "lowpass_fd": dict(tau=0.1),
    "ruckig": dict(v_max=3.0, a_max=10.0, j_max=100.0),
    "sqrt_shaper": dict(v_max=3.0, a_max=10.0, j_max=100.0),
}
EXTRA = [("levant", dict(lipschitz=5.0, discretisation="explicit")),
         ("sqrt_shaper", dict(v_max=3.0, a_max=10.0, j_max=100.0, ff_time_constant=None))]
CASES = list(OPTIONS.items()) + EXTRA


def _make(name, opts):
    if name == "ruckig":
        pytest.importorskip("ruckig")
    return BASELINES[name](**opts)


def _signal(seed=1, n=400):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.005, 0.015, n))  # irregular sampling
    s = np.stack([np.sin(t), 2.0 * t, np.cos(3 * t)], axis=1) + 0.05 * rng.standard_normal((n, 3))
    return t, s


def test_registry_names():
    assert sorted(BASELINES) == sorted(OPTIONS)
    for name, cls in BASELINES.items():
        assert issubclass(cls, Estimator) and cls.name == name


@pytest.mark.parametrize("name,opts", CASES, ids=[f"{n}-{i}" for i, (n, _) in enumerate(CASES)])
def test_stream_equals_batch(name, opts):
    est = _make(name, opts)
    t, s = _signal()
    batch = est.run(t, s)
    st = est.stream()
    rows = [st.update(sk, t=tk) for tk, sk in zip(t, s)]
    for i, field in enumerate(("x", "dx", "ddx")):
        b = getattr(batch, field)
        assert b is not None and b.shape == s.shape
        streamed = np.vstack([r[i] for r in rows])
        np.testing.assert_allclose(streamed, b, rtol=0, atol=1e-12)
    # the first estimate is the first sample, at rest
    np.testing.assert_array_equal(batch.x[0], s[0])
    np.testing.assert_array_equal(batch.dx[0], 0.0)


@pytest.mark.parametrize("name,opts", list(OPTIONS.items()))
def test_bad_input_is_refused(name, opts):
    est = _make(name, opts)
    with pytest.raises(InputError):
        est.run([0.0, 0.0, 1.0], [1.0, 2.0, 3.0])
    with pytest.raises(InputError):
        est.run([0.0, 1.0], [1.0, np.nan])
    st = est.stream()
    st.update([1.0, 2.0], t=0.0)
    with pytest.raises(InputError):
        st.update([1.0, 2.0], t=0.0)  # time does not advance
    with pytest.raises(InputError):
        st.update([1.0, 2.0, 3.0], t=1.0)  # axis count changed
    with pytest.raises(InputError):
        st.update([np.inf, 2.0], t=2.0)


@pytest.mark.parametrize(
    "cls,opts",
    [
        ("hgo", dict(bandwidth=-1.0)),
        ("hgo", dict(bandwidth=1.0, coefficients=(1.0, 1.0, 2.0))),
        ("levant", dict(lipschitz=0.0)),
        ("levant", dict(lipschitz=1.0, discretisation="rk4")),
        ("han_td", dict(r=1.0, h0=0.1, h0_ratio=2.0)),
        ("kalman", dict(q=1.0, r=np.nan)),
        ("lowpass_fd", dict(tau=0.0)),
    ],
)
def test_bad_options_are_refused(cls, opts):
    with pytest.raises(InputError):
        BASELINES[cls](**opts)


def test_the_0_1_argument_order_still_works_and_warns():
    # the one test of the deprecated call update(t, sample): the same estimates as update(sample, t=t), and a
    # DeprecationWarning naming the new call (every other test uses the new order)
    from refshaper import PAPER_GAINS_39, SigmoidGenerator

    t, s = _signal(n=20)
    for est in (SigmoidGenerator(PAPER_GAINS_39), _make("kalman", OPTIONS["kalman"])):
        new, old = est.stream(), est.stream()
        for tk, sk in zip(t, s):
            want = new.update(sk, t=tk)
            with pytest.warns(DeprecationWarning, match=r"call update\(sample, t=t\)"):
                got = old.update(tk, sk)
            for a, b in zip(got, want):
                np.testing.assert_array_equal(a, b)
