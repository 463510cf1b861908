"""Kernel of the tracking control laws (9)/(37)/(47) on the canonical form (6).

``u = -B^T(theta, Psi) (C1 (y1 - r) + C2 (y2 - dr) + a g - ddr) / g``: the reference ``(r, dr, ddr)`` is the
true one (9), the generator's (37), or the generator's with a post-filtered second derivative (47).
"""

from __future__ import annotations

from numba import njit

from ._plant_kernel import b_matrix


@njit(cache=True, inline="always", _nrt=False)
def control(y1, y2, theta: float, psi: float, r, dr, ddr, c1, c2, g: float, B, u) -> None:
    """Fill ``u`` (3,) with the law (9)/(37)/(47); ``B`` (3x3) is scratch space."""
    b_matrix(theta, psi, B)
    v0 = c1[0] * (y1[0] - r[0]) + c2[0] * (y2[0] - dr[0]) - ddr[0]
    v1 = c1[1] * (y1[1] - r[1]) + c2[1] * (y2[1] - dr[1]) - g - ddr[1]
    v2 = c1[2] * (y1[2] - r[2]) + c2[2] * (y2[2] - dr[2]) - ddr[2]
    for i in range(3):  # u = -B^T v / g
        u[i] = -(B[0, i] * v0 + B[1, i] * v1 + B[2, i] * v2) / g
