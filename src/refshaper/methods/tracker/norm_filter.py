"""The horizontal norm's safety filter: the vector invariant set ``S_2``, the guarantee of ``horizontal_norm="euclid"``.

With ``Limits(..., vertical_axis=k, horizontal_norm="euclid")`` the horizontal axes (all but the vertical one and
the angle axes) share one velocity, acceleration and jerk limit on their Euclidean norm. The kernel
(:mod:`._norm_filter_kernel`) keeps the state in::

    S_2 = { |a| <= A,  |v| <= V,  |b(v, a)| <= V },   b(v, a) = v + a/|a| (|a|^2 / 2J + min(|a| h / 2, J h^2 / 8)),

where ``b`` is where braking at the jerk limit along ``-a/|a|`` takes the velocity (``docs/tracker.md``, section
2.1, the argument). :func:`admissible_norm` tells whether a horizontal state is in ``S_2`` (an initial state must
be), :func:`stop_velocity_norm` returns ``b``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._norm_filter_kernel import NORM_MARGIN, admitted_norm, stop_term
from ._safety_filter_kernel import EPS

__all__ = ["admissible_norm", "stop_velocity_norm", "start_margin_norm", "NORM_MARGIN"]


def stop_velocity_norm(v: ArrayLike, a: ArrayLike, j_max: float, step: float) -> NDArray[np.float64]:
    """``b(v, a) = v + a/|a| (|a|^2 / 2J + min(|a| h / 2, J h^2 / 8))``: the end of the segment along which braking
    at ``j_max`` (steps ``<= step``) moves the horizontal velocity ``v`` (``v`` itself at ``a = 0``)."""
    v = np.asarray(v, dtype=np.float64)
    a = np.asarray(a, dtype=np.float64)
    na = float(np.sqrt(np.sum(a * a)))
    d = float(stop_term(na, j_max, step)) / na if na > 0.0 else 0.0
    return v + d * a


def start_margin_norm(a_norm: float, v_max: float, j_max: float, step: float) -> float:
    """How far below ``V`` the braking speed ``|b|`` of a given initial state must be (:func:`admissible_norm`):
    ``NORM_MARGIN eps V (|a| / (J h) + 2)``, 0 at rest."""
    return NORM_MARGIN * EPS * v_max * (a_norm / (j_max * step) + 2.0) if a_norm > 0.0 else 0.0


def admissible_norm(v: ArrayLike, a: ArrayLike, v_max: float, a_max: float, j_max: float, step: float) -> bool:
    """Whether the horizontal state ``(v, a)`` is admitted as an initial state: ``|v| <= V``, ``|a| <= A`` and
    braking from it keeps the speed within ``V`` less the rounding margin ``NORM_MARGIN eps V (|a| / (J h) + 2)``
    (``|b(v, a)| <= V - m``; at rest ``m = 0``), the margin the kernel keeps its own states by."""
    v = np.ascontiguousarray(v, dtype=np.float64).reshape(-1)
    a = np.ascontiguousarray(a, dtype=np.float64).reshape(-1)
    return bool(admitted_norm(v, a, float(v_max), float(a_max), float(j_max), float(step)))
