"""The kernels' elementary functions (``refshaper._kernels.elementary``) against libm: the accuracy its docstring
states, measured on the grid it names."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from refshaper._kernels.elementary import tanh_exp


@njit(cache=False)
def _on_grid(x, out):
    for i in range(x.shape[0]):
        out[i] = tanh_exp(x[i])


def test_tanh_exp_is_within_its_stated_absolute_error_of_libm_tanh():
    # "absolute error at most 2.3e-16 (measured on a grid of [-20, 20])"; odd, exactly 0 at 0, exactly +-1 far out
    pos = np.linspace(0.0, 20.0, 200_001)[1:]
    x = np.concatenate([-pos[::-1], [0.0], pos])
    got = np.empty_like(x)
    _on_grid(x, got)
    want = np.tanh(x)
    assert np.abs(got - want).max() <= 2.3e-16
    assert np.array_equal(got[::-1], -got)  # odd, bit for bit (the grid is symmetric)
    out = np.empty(4)
    _on_grid(np.array([0.0, -0.0, 40.0, -1e300]), out)
    assert out[0] == 0.0 and math.copysign(1.0, out[1]) == -1.0 and out[2] == 1.0 and out[3] == -1.0
