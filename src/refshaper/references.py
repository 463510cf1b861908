"""Reference signals used by the paper and by the tests: the polyline (38)."""

from __future__ import annotations

import numpy as np

__all__ = ["paper_polyline", "paper_polyline_velocity", "PAPER_CORNERS"]

#: Times (s) at which the velocity of the polyline (38) jumps.
PAPER_CORNERS = (5.0, 10.0, 15.0, 20.0)

# Segment k of (38) on [start_k, end_k): chi = a_k + b_k t, per axis (L, H, Z).
_SEG_START = np.array([0.0, 5.0, 10.0, 15.0, 20.0])
_SEG_A = np.array([[0.0, 100.0, 0.0], [-10.0, 115.0, 10.0], [10.0, 125.0, 30.0], [40.0, 80.0, 0.0], [0.0, 60.0, -40.0]])
_SEG_B = np.array([[0.0, 2.0, 2.0], [2.0, -1.0, 0.0], [0.0, -2.0, -2.0], [-2.0, 1.0, 0.0], [0.0, 2.0, 2.0]])


def _segment(t: np.ndarray) -> np.ndarray:
    return np.clip(np.searchsorted(_SEG_START, t, side="right") - 1, 0, 4)


def paper_polyline(t) -> np.ndarray:
    """The reference polyline (38), chi_1(t) = (L, H, Z) in metres, shape (n, 3).

    Examples
    --------
    >>> paper_polyline([0.0, 5.0, 25.0]).tolist()
    [[0.0, 100.0, 0.0], [0.0, 110.0, 10.0], [0.0, 110.0, 10.0]]
    """
    t = np.asarray(t, dtype=float).reshape(-1)
    k = _segment(t)
    return _SEG_A[k] + _SEG_B[k] * t[:, None]


def paper_polyline_velocity(t) -> np.ndarray:
    """Right-continuous time derivative of (38), shape (n, 3); its l-inf norm is X2 = 2 m/s."""
    t = np.asarray(t, dtype=float).reshape(-1)
    return _SEG_B[_segment(t)].copy()
