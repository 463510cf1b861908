"""The bank's members at the measurement interval (``docs/tracker.md``, section 4, "The members at the measurement
interval"; the kernel is :mod:`._rate_kernel`).

The members' table of :mod:`.bank` is solved at the nominal period ``dt``: member ``i``'s steady filter at
``omega_i dt``. A member corrected over another interval ``h`` runs instead the steady Kalman filter of its own model
at ``h``: white jerk of intensity ``q_i = omega_i^6 R h`` at the samples' noise density ``R h``, discretised at
``h`` (``F(h)``, ``Q(h) = q_i Q_j(h)``). In sample-scaled units (velocity times ``h``, acceleration times ``h^2``)
``F(h)`` is ``F(1)`` and ``Q(h) / R`` is ``(omega_i h)^6 Q_j(1)``, so the filter depends on ``x = omega_i h`` only,
and one grid over ``x`` (:func:`grid`) serves every design. The timed face (:mod:`.timed`) switches it on
(:func:`at_measurement_interval`); untimed streams and the C core keep the nominal rows at every interval.
"""

from __future__ import annotations

import math

from numpy.typing import NDArray

from ._rate_kernel import GRID_COLUMNS, GRID_PER_MEMBER, GRID_SIZE, GRID_STEP, GRID_TOP, RATE_TOLERANCE, grid
from ._tracker_layout import BRDT
from .bank import BANK_RATIO

__all__ = ["GRID_COLUMNS", "GRID_PER_MEMBER", "GRID_SIZE", "GRID_STEP", "GRID_TOP", "RATE_TOLERANCE",
           "at_measurement_interval", "grid"]

assert BANK_RATIO == 2.0 ** (GRID_PER_MEMBER * GRID_STEP / math.log(2.0))  # a member step is GRID_PER_MEMBER rows


def at_measurement_interval(p: NDArray, dt: float) -> None:
    """Set the parameter vector ``p`` (in place) so that the bank's members run at the measurement interval: the
    slot ``BRDT`` holds the nominal period ``dt`` of their table (0, the design's value: the nominal rows at every
    interval). Within :data:`RATE_TOLERANCE` of ``dt`` the nominal rows are kept, bit for bit."""
    p[BRDT] = dt
