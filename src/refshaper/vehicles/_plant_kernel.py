"""Kernels of the UAV point-mass model (1), its canonical form (6) and the inverse change of variables (7).

State of model (1): ``(L, H, Z, V, theta, Psi)``; inputs ``u = (n_x, n_y cos gamma, n_y sin gamma)`` of (2).
The canonical form (6) is ``dy1/dt = y2``, ``dy2/dt = a g + B(theta, Psi) g u`` with ``a = (0, -1, 0)``.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, inline="always", _nrt=False)
def b_matrix(theta: float, psi: float, B) -> None:
    """Fill the 3x3 matrix ``B(theta, Psi)`` of (6)."""
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    B[0, 0] = ct * cp
    B[0, 1] = -st * cp
    B[0, 2] = sp
    B[1, 0] = st
    B[1, 1] = ct
    B[1, 2] = 0.0
    B[2, 0] = -ct * sp
    B[2, 1] = st * sp
    B[2, 2] = cp


@njit(cache=True, inline="always", _nrt=False)
def rhs(V: float, theta: float, psi: float, u1: float, u2: float, u3: float, g: float, d) -> None:
    """Right side of (1) with ``u`` of (2): ``d = (dL, dH, dZ, dV, dtheta, dPsi)``."""
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    d[0] = V * ct * cp
    d[1] = V * st
    d[2] = -V * ct * sp
    d[3] = (u1 - st) * g
    d[4] = (u2 - ct) * g / V
    d[5] = -g * u3 / (V * ct)


@njit(cache=True, inline="always", _nrt=False)
def flight_state(y21: float, y22: float, y23: float):
    """Inverse change of variables (7), typo corrected (``sin theta = y22 / V``), with ``Psi = atan2(-y23, y21)``."""
    V = math.sqrt(y21 * y21 + y22 * y22 + y23 * y23)
    theta = math.asin(max(-1.0, min(1.0, y22 / V))) if V > 0.0 else 0.0
    psi = math.atan2(-y23, y21)
    return V, theta, psi
