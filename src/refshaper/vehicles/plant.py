"""The UAV point-mass model (1) and its canonical form (6).

State ``(L, H, Z, V, theta, Psi)``: longitudinal range, altitude, lateral deviation (m), ground speed
(m/s), flight-path inclination and flight-path angle (rad). Inputs: longitudinal and transverse overloads
``n_x, n_y`` (g) and roll angle ``gamma`` (rad), or equivalently ``u = (n_x, n_y cos gamma, n_y sin gamma)``
of (2). With ``y1 = (L, H, Z)`` and ``y2 = dy1/dt`` the change of variables (5) gives the canonical form

    dy1/dt = y2,   dy2/dt = a g + B(theta, Psi) g u,   a = (0, -1, 0),            (6)

with the rotation ``B`` (``det B = 1``, ``B^-1 = B^T``). Its inverse (7) recovers ``V, theta, Psi`` from
``y2``; the first line of (7) in the paper reads ``sin Psi = y22/V`` and must be ``sin theta = y22/V``. The
angle ``Psi`` is recovered over the full circle with the two-argument arctangent (the paper's reference
(38) flies its first segment at ``Psi = -pi/2``, outside the ``|Psi| < pi/2`` the text assumes).

The flight mode is ``V > 0`` and ``|theta| < pi/2``; model (1) is singular outside it.
"""

from __future__ import annotations

import math

import numpy as np
from ._plant_kernel import b_matrix as _b
from ._plant_kernel import flight_state as _flight_state
from ._plant_kernel import rhs as _rhs
from .._validation import vector
from ..constants import A_GRAVITY, GRAVITY
from ..errors import FlightModeError

__all__ = [
    "b_matrix",
    "uav_derivatives",
    "canonical_velocity",
    "flight_state",
    "u_from_overloads",
    "overloads_from_u",
    "canonical_acceleration",
    "A_GRAVITY",
]


# --- public, array-friendly wrappers -----------------------------------------------------------------
def b_matrix(theta: float, psi: float) -> np.ndarray:
    """The matrix ``B(theta, Psi)`` of (6).

    Examples
    --------
    >>> B = b_matrix(0.3, -1.2)
    >>> bool(np.allclose(B @ B.T, np.eye(3))) and round(float(np.linalg.det(B)), 12) == 1.0
    True
    """
    B = np.empty((3, 3))
    _b(float(theta), float(psi), B)
    return B


def uav_derivatives(state, u, g: float = GRAVITY) -> np.ndarray:
    """Right side of model (1) at ``state = (L, H, Z, V, theta, Psi)`` for ``u = (n_x, n_y cos g, n_y sin g)``.

    Raises :class:`FlightModeError` outside the flight mode.
    """
    s = vector("state", state, 6)
    uu = vector("u", u, 3)
    if not (s[3] > 0.0 and abs(s[4]) < math.pi / 2):
        raise FlightModeError(f"state outside the flight mode (V = {s[3]:g}, theta = {s[4]:g}): need V > 0, |theta| < pi/2")
    d = np.empty(6)
    _rhs(s[3], s[4], s[5], uu[0], uu[1], uu[2], g, d)
    return d


def canonical_velocity(V: float, theta: float, psi: float) -> np.ndarray:
    """Change of variables (5): ``y2 = (V cos theta cos Psi, V sin theta, -V cos theta sin Psi)``."""
    return np.array([V * math.cos(theta) * math.cos(psi), V * math.sin(theta), -V * math.cos(theta) * math.sin(psi)])


def flight_state(y2) -> tuple[float, float, float]:
    """Inverse (7): ``(V, theta, Psi)`` from ``y2``. ``Psi`` over the full circle (atan2).

    Raises :class:`FlightModeError` when ``V = 0`` or ``|theta| = pi/2`` (no horizontal speed), where
    ``Psi`` is undefined.

    Examples
    --------
    >>> V, theta, psi = flight_state([0.0, 2.0, 2.0])       # first segment of (38)
    >>> round(theta, 6), round(psi, 6)                      # 45 deg up, Psi = -pi/2
    (0.785398, -1.570796)
    """
    y = vector("y2", y2, 3)
    if y[0] == 0.0 and y[2] == 0.0:
        raise FlightModeError("y21 = y23 = 0: no horizontal speed, the flight-path angle Psi is undefined (7)")
    return _flight_state(y[0], y[1], y[2])


def u_from_overloads(n_x: float, n_y: float, gamma: float) -> np.ndarray:
    """The map (2): ``u = (n_x, n_y cos gamma, n_y sin gamma)``."""
    return np.array([n_x, n_y * math.cos(gamma), n_y * math.sin(gamma)])


def overloads_from_u(u) -> tuple[float, float, float]:
    """Inverse of (2): ``n_x = u1``, ``n_y = sqrt(u2^2 + u3^2) >= 0``, ``gamma = atan2(u3, u2)`` in (-pi, pi].

    Examples
    --------
    >>> nx, ny, gam = overloads_from_u(u_from_overloads(0.5, 1.2, -2.0))
    >>> round(nx, 12), round(ny, 12), round(gam, 12)
    (0.5, 1.2, -2.0)
    """
    uu = vector("u", u, 3)
    return float(uu[0]), float(math.hypot(uu[1], uu[2])), float(math.atan2(uu[2], uu[1]))


def canonical_acceleration(theta: float, psi: float, u, g: float = GRAVITY) -> np.ndarray:
    """Second block of (6): ``dy2/dt = a g + B(theta, Psi) g u``."""
    return A_GRAVITY * g + b_matrix(theta, psi) @ (g * vector("u", u, 3))


