"""Kernel of the angle axes (``Limits(..., wrap_axes=...)``): a value moved by whole turns to the branch nearest a
reference. The tracker's kernel unwraps each sample of an angle axis to the branch nearest the predictor's estimate
(so the samples it sees are continuous) and moves its position by whole turns to the branch nearest that estimate
(so it takes the shortest way); velocity, acceleration and jerk are untouched by either, so the limits hold as on
any axis. The Python side (the output wrapped to ``(-pi, pi]``) is :mod:`.angles`; ``docs/tracker.md``, 2.2.
"""

from __future__ import annotations

import math

from numba import njit

TWO_PI = 2.0 * math.pi


@njit(cache=True, inline="always", _nrt=False)
def is_angle(j: int, wrap_mask: int) -> bool:
    """Whether axis ``j`` is an angle axis (bit ``j`` of the mask)."""
    return ((wrap_mask >> j) & 1) == 1


@njit(cache=True, inline="always", _nrt=False)
def nearest_turn(x: float, ref: float) -> float:
    """``x + 2 pi k`` with the integer ``k`` that brings it nearest ``ref`` (within ``pi``)."""
    k = math.floor((ref - x) / TWO_PI + 0.5)
    return x + TWO_PI * k if k != 0.0 else x
