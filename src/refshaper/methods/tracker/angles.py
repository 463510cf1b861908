"""Angle axes (``Limits(..., wrap_axes=...)``): what the tracker's faces do with an angle.

The kernel (:mod:`._angles_kernel`) unwraps each sample to the branch nearest the predictor's estimate and moves
the position by whole turns to the branch nearest it: the state stays continuous and the tracker takes the
shortest way (from 3.0 rad to -3.0 rad: +0.28 rad). The faces report the angle wrapped to ``(-pi, pi]``
(:func:`wrap_angle`); its rate, acceleration and jerk are the continuous ones, within the axis' limits
(``docs/tracker.md``, section 2.2).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._angles_kernel import TWO_PI, nearest_turn

__all__ = ["wrap_angle", "unwrap_near", "TWO_PI"]


def wrap_angle(x: ArrayLike) -> NDArray[np.float64]:
    """``x`` moved by whole turns into ``(-pi, pi]`` (``pi`` stays ``pi``, ``-pi`` becomes ``pi``).

    >>> wrap_angle([3.5, -math.pi, math.pi, 7.0]).round(4).tolist()
    [-2.7832, 3.1416, 3.1416, 0.7168]
    """
    x = np.asarray(x, dtype=np.float64)
    r = x - TWO_PI * np.ceil((x - math.pi) / TWO_PI)
    return np.where(r <= -math.pi, r + TWO_PI, r)  # rounding just above pi


def unwrap_near(x: float, ref: float) -> float:
    """``x + 2 pi k`` nearest ``ref`` (the kernel's rule for a sample of an angle axis)."""
    return float(nearest_turn(float(x), float(ref)))
