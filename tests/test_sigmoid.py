"""The sigmoid of Section 3.1: sigma(x) = -th(-x/2), its scaled form and its derivative."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from naive import sigma as naive_sigma
from refshaper import sigmoid, sigmoid_derivative
from refshaper.methods.generator.sigmoid import LINEAR_ZONE

finite = st.floats(-50, 50, allow_nan=False)
positive = st.floats(0.1, 30)


def test_values_at_the_division_point_19():
    # (19): sigma(+-2.2) ~ +-0.8; exactly tanh(1.1) = 0.800499...
    assert LINEAR_ZONE == 2.2
    assert sigmoid(2.2) == pytest.approx(math.tanh(1.1), abs=1e-15)
    assert sigmoid(-2.2) == pytest.approx(-0.8, abs=1e-3)
    # 0.8 is a rounding *down*: sigma(2.2) > 0.8, so the constant 0.8 in (29), (31) is not a strict sup.
    assert sigmoid(2.2) > 0.8


@settings(max_examples=60, deadline=None)
@given(x=finite, m=positive, k=positive)
def test_matches_the_papers_formula(x, m, k):
    # m sigma(k x) = m (1 - exp(-k x)) / (1 + exp(-k x)), Section 3.1
    assert sigmoid(x, m=m, k=k) == pytest.approx(m * float(naive_sigma(k * x)), rel=1e-12, abs=1e-12)


@settings(max_examples=60, deadline=None)
@given(x=finite, m=positive, k=positive)
def test_odd_and_bounded_by_m(x, m, k):
    assert sigmoid(-x, m=m, k=k) == -sigmoid(x, m=m, k=k)
    assert abs(float(sigmoid(x, m=m, k=k))) <= m


@settings(max_examples=60, deadline=None)
@given(x=st.floats(-10, 10), m=positive, k=st.floats(0.1, 5))
def test_derivative_recursive_form(x, m, k):
    # m sigma'(k x) = 0.5 m k (1 - sigma^2(k x)), 0 < . <= 0.5 m k; compared with a central difference
    h = 1e-5
    fd = (sigmoid(x + h, m=m, k=k) - sigmoid(x - h, m=m, k=k)) / (2 * h)
    d = float(sigmoid_derivative(x, m=m, k=k))
    assert d == pytest.approx(float(fd), rel=1e-6, abs=1e-8)
    assert 0.0 <= d <= 0.5 * m * k  # > 0 in exact arithmetic; underflows to 0 far out
    assert float(sigmoid_derivative(0.0, m=m, k=k)) == pytest.approx(0.5 * m * k, rel=1e-15)


def test_saturation_zone_19():
    # (19): 0.8 m <= m |sigma(k x)| < m for |x| > 2.2 / k
    k, m = 3.0, 2.0
    x = np.linspace(2.2 / k + 1e-9, 20.0, 1000)
    s = np.abs(sigmoid(np.concatenate([x, -x]), m=m, k=k))
    assert np.all(s >= 0.8 * m) and np.all(s <= m)


def test_arrays_keep_their_shape():
    x = np.zeros((4, 3))
    assert sigmoid(x).shape == (4, 3)
    assert sigmoid_derivative(x).shape == (4, 3)
