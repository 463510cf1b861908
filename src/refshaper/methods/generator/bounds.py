"""Design limits of a vehicle, (14) and (17): what the generated reference must respect."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..._validation import positive_finite
from ...constants import GRAVITY
from ...errors import BoundsError

__all__ = ["Bounds"]


@dataclass(frozen=True)
class Bounds:
    """Limits of the vehicle and of the reference, in the l-infinity norm over axes.

    Parameters
    ----------
    v_max : float
        ``V_bar`` of (14): largest speed component the vehicle may fly, m/s.
    overload_max : float
        ``U`` of (14): largest overload component ``||u||``, in g. By (15) the acceleration is then at
        most ``3 g U``.
    overload_rate_max : float
        ``U_bar`` of (14): largest rate of change of the overload ``||du/dt||``, in g/s.
    ref_speed_max : float
        ``X2`` of (17): largest speed component of the (non-smooth) reference ``chi``, m/s.
        Must be below ``v_max``.

    Notes
    -----
    The paper also states ``V_bar^2 < U`` and ``U^2 < U_bar`` in (14) and says they make (32) solvable.
    Taken literally these compare a squared speed with an overload (a 26 m/s vehicle would need
    U > 676 g), so they are *not* enforced; :func:`refshaper.synthesize` checks the solvability of
    (32)-(35) itself and names the inequality that fails.

    Examples
    --------
    >>> b = Bounds(v_max=5.0, overload_max=2.0, overload_rate_max=100.0, ref_speed_max=2.0)
    >>> round(b.accel_max, 1)   # 3 g U, eq. (15)
    58.8
    >>> Bounds(v_max=2.0, overload_max=2.0, overload_rate_max=100.0, ref_speed_max=2.0)
    Traceback (most recent call last):
    ...
    refshaper.errors.BoundsError: ref_speed_max X2 = 2 must be below v_max V_bar = 2 (17): raise v_max or slow the reference
    """

    v_max: float
    overload_max: float
    overload_rate_max: float
    ref_speed_max: float

    def __post_init__(self) -> None:
        for name in ("v_max", "overload_max", "overload_rate_max", "ref_speed_max"):
            object.__setattr__(self, name, positive_finite(f"Bounds.{name}", getattr(self, name), error=BoundsError))
        if not self.ref_speed_max < self.v_max:
            raise BoundsError(
                f"ref_speed_max X2 = {self.ref_speed_max:g} must be below v_max V_bar = {self.v_max:g} (17): "
                "raise v_max or slow the reference"
            )

    @property
    def accel_max(self) -> float:
        """Acceleration bound ``3 g U`` of (15) and (18), m/s^2."""
        return 3.0 * GRAVITY * self.overload_max

    def accel_budget(self, overload_norm: str = "paper") -> float:
        """Acceleration budget ``A`` the synthesis (32)-(35) distributes, m/s^2.

        ``"paper"``: ``A = 3 g U`` of (15)/(18). It bounds the acceleration a vehicle with ``||u|| <= U`` can
        have, but an acceleration within it may still need ``||w|| > U`` (up to ``sqrt(3) (A + g) / g``).
        ``"strict"``: ``A = g (U - 1) / sqrt(3)``, which guarantees ``||w|| <= U`` for the overload
        ``w = B^T (dx2 - a g) / g`` (``||w||_inf <= ||w||_2 = ||dx2 - a g||_2 / g <= (sqrt(3) A + g) / g``);
        it needs ``U > 1``: gravity alone takes 1 g.

        Examples
        --------
        >>> b = Bounds(5.0, 2.0, 100.0, 2.0)
        >>> round(b.accel_budget("paper"), 2), round(b.accel_budget("strict"), 3)
        (58.8, 5.658)
        """
        if overload_norm == "paper":
            return self.accel_max
        if overload_norm == "strict":
            if not self.overload_max > 1.0:
                raise BoundsError(
                    f"overload_norm='strict' needs overload_max U > 1 (gravity alone takes 1 g), got {self.overload_max:g}: "
                    "raise overload_max or use overload_norm='paper'")
            return GRAVITY * (self.overload_max - 1.0) / math.sqrt(3.0)
        raise BoundsError(f"overload_norm must be 'paper' or 'strict', got {overload_norm!r}")

    @property
    def jerk_max(self) -> float:
        """Jerk allowed by ``U_bar``: ``g U_bar / sqrt(3)``, m/s^3 (see ``docs/k2_bar.md``).

        With ``w = B^T (dx2/dt - a g) / g`` the analogue of ``u`` in (16), and ``B`` held fixed over the
        step (the generator has no attitude of its own), ``||dw/dt|| <= sqrt(3) ||d^2 x2/dt^2|| / g``
        because the rows of the rotation ``B^T`` have l1-norm at most sqrt(3).
        """
        return GRAVITY * self.overload_rate_max / math.sqrt(3.0)
