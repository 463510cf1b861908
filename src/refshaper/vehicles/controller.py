"""The tracking control laws (9), (37) and (47).

All three are the same feedback-linearising law on the canonical form (6),

    u = -B^T(theta, Psi) (C1 (y1 - r) + C2 (y2 - dr) + a g - ddr) / g,

differing only in where the reference ``r`` and its derivatives come from:

* (9): the true reference and its derivatives, ``(chi, dchi, ddchi)``;
* (37): the generator, ``(x1, x2, dx2)``;
* (47): the generator with the post-filtered second derivative, ``(x1, x2, tau2)``.

In closed loop with (6) it gives ``d(zeta2)/dt = -C1 zeta1 - C2 zeta2`` (10): ``c1j = l1j l2j``,
``c2j = -l1j - l2j`` place the eigenvalues.
"""

from __future__ import annotations

import math  # noqa: F401  (the examples below use it)

import numpy as np
from ._controller_kernel import control as _control
from .._validation import vector
from ..constants import GRAVITY

__all__ = ["tracking_control", "PAPER_C1", "PAPER_C2", "gains_from_eigenvalues"]

#: C1 of Section 3.2.2 (the text's "C_i" is C_1).
PAPER_C1 = np.array([14.0, 15.5, 14.5])
#: C2 of Section 3.2.2.
PAPER_C2 = np.array([167.0, 166.0, 165.0])


def tracking_control(y1, y2, theta: float, psi: float, r, dr, ddr, c1=PAPER_C1, c2=PAPER_C2,
                     g: float = GRAVITY) -> np.ndarray:
    """Control ``u`` (2) of the law (9)/(37)/(47) for one time instant.

    Parameters
    ----------
    y1, y2 : array_like, shape (3,)
        Plant position ``(L, H, Z)`` and velocity (5).
    theta, psi : float
        Flight-path inclination and angle.
    r, dr, ddr : array_like, shape (3,)
        Reference and its first two derivatives (see the module docstring for which).
    c1, c2 : array_like, shape (3,)
        Diagonals of ``C1``, ``C2``.

    Examples
    --------
    >>> # steady climb along the first segment of (38): only gravity is compensated
    >>> u = tracking_control([0, 100, 0], [0, 2, 2], math.pi / 4, -math.pi / 2, [0, 100, 0], [0, 2, 2], [0, 0, 0])
    >>> (np.round(u, 4) + 0.0).tolist()                  # n_x = sin(theta) = 0.7071
    [0.7071, 0.7071, 0.0]
    """
    vals = [vector(n, v, 3) for n, v in (("y1", y1), ("y2", y2), ("r", r), ("dr", dr), ("ddr", ddr), ("c1", c1), ("c2", c2))]
    u = np.empty(3)
    _control(vals[0], vals[1], float(theta), float(psi), vals[2], vals[3], vals[4], vals[5], vals[6], g,
             np.empty((3, 3)), u)
    return u


def gains_from_eigenvalues(l1, l2) -> tuple[np.ndarray, np.ndarray]:
    """``C1 = l1 l2``, ``C2 = -(l1 + l2)`` per axis, the eigenvalue placement after (9)."""
    l1 = np.asarray(l1, dtype=complex)
    l2 = np.asarray(l2, dtype=complex)
    return np.real(l1 * l2), np.real(-(l1 + l2))
