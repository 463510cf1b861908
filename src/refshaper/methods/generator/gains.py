"""Gains of the sigmoid generator (30): amplitudes m1, m2 and slopes k1, k2."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..._validation import positive_finite
from ...errors import BoundsError
from .sigmoid import LINEAR_ZONE

__all__ = ["Gains", "PAPER_GAINS_39", "PAPER_GAINS_43"]

#: Largest value of |s (1 - s^2)| for |s| < 1, reached at s = 1/sqrt(3); used in the jerk bound.
_MAX_S_ONE_MINUS_S2 = 2.0 / (3.0 * math.sqrt(3.0))


@dataclass(frozen=True)
class Gains:
    """Gains of the generator (30): ``x2* = -m1 sigma(k1 e1)`` and ``-m2 sigma(k2 e2)``.

    All four must be finite and > 0. Whether they satisfy the paper's inequalities for a given
    reference speed is checked by :meth:`check` (27) and :func:`refshaper.synthesis.check_gains` (32)-(35).

    Parameters
    ----------
    m1, k1 : float
        Amplitude and slope of the local (fictitious) feedback on the tracking error ``e1 = x1 - chi``,
        eq. (20). ``m1`` bounds the generated speed, eq. (29).
    m2, k2 : float
        Amplitude and slope of the corrective action on the residual ``e2 = x2 + m1 sigma(k1 e1)``,
        eq. (23). Together they bound the generated acceleration, eq. (31).

    Examples
    --------
    >>> g = Gains(m1=4, k1=4, m2=22, k2=10)   # eq. (39)
    >>> round(g.speed_bound(), 3)             # eq. (29): 2.2/k2 + 0.8 m1
    3.42
    """

    m1: float
    k1: float
    m2: float
    k2: float

    def __post_init__(self) -> None:
        for name in ("m1", "k1", "m2", "k2"):
            object.__setattr__(self, name, positive_finite(f"Gains.{name}", getattr(self, name), error=BoundsError))

    def as_array(self) -> np.ndarray:
        """The gains as ``float64[m1, k1, m2, k2]``, the layout the kernels take."""
        return np.array([self.m1, self.k1, self.m2, self.k2], dtype=np.float64)

    # --- the paper's a-priori bounds -------------------------------------------------------------
    def speed_bound(self) -> float:
        """Bound (29) on ``||x2||``: ``2.2/k2 + 0.8 m1``."""
        return LINEAR_ZONE / self.k2 + 0.8 * self.m1

    def accel_bound(self) -> float:
        """Bound (31) on ``||dx2/dt||``: ``0.8 m2 + 0.5 m1 k1 (2.2/k2 + 0.8 m1)``."""
        return 0.8 * self.m2 + 0.5 * self.m1 * self.k1 * self.speed_bound()

    def jerk_bound(self, ref_speed_max: float) -> float:
        """Sufficient bound on ``||d^2 x2/dt^2||`` on intervals where chi is smooth (our derivation).

        Differentiating the second block of (30) and bounding each term inside the neighbourhoods (25)::

            J = 0.5 m2 k2 (0.8 m2 + 0.5 m1 k1 X2)
                + 0.5 m1 k1 (2/(3 sqrt 3) k1 (S + X2) S + A),

        with ``S`` the speed bound (29), ``A`` the acceleration bound (31) and ``X2`` the reference speed
        bound (17). See ``docs/k2_bar.md``; it is what defines ``k2_bar(U_bar)`` in (33).
        """
        x2 = positive_finite("ref_speed_max", ref_speed_max, error=BoundsError)
        s = self.speed_bound()
        a = self.accel_bound()
        p = self.m1 * self.k1
        term_e2 = 0.5 * self.m2 * self.k2 * (0.8 * self.m2 + 0.5 * p * x2)
        term_l1 = 0.5 * p * (_MAX_S_ONE_MINUS_S2 * self.k1 * (s + x2) * s + a)
        return term_e2 + term_l1

    def check(self, ref_speed_max: float) -> list[str]:
        """Failures of the stabilisation conditions (27) for reference speed ``X2``; empty when met.

        Examples
        --------
        >>> Gains(4, 4, 22, 10).check(2.0)
        []
        >>> Gains(4, 4, 10, 10).check(2.0)
        ['(27) first: m2 = 10 must exceed 0.625 m1 k1 X2 = 20']
        """
        x2 = positive_finite("ref_speed_max", ref_speed_max, error=BoundsError)
        out = []
        need_m2 = 0.625 * self.m1 * self.k1 * x2
        if not self.m2 > need_m2:
            out.append(f"(27) first: m2 = {self.m2:g} must exceed 0.625 m1 k1 X2 = {need_m2:g}")
        need_m1 = 2.75 / self.k2 + 1.25 * x2
        if not self.m1 > need_m1:
            out.append(f"(27) second: m1 = {self.m1:g} must exceed 2.75/k2 + 1.25 X2 = {need_m1:g}")
        return out


#: Gains (39) of the deterministic experiment and Experiment 1a.
PAPER_GAINS_39 = Gains(m1=4.0, k1=4.0, m2=22.0, k2=10.0)
#: Gains (43) of Experiments 1b-5.
PAPER_GAINS_43 = Gains(m1=4.0, k1=1.5, m2=8.0, k2=10.0)
