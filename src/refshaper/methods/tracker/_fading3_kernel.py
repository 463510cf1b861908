"""Closed forms of the order-3 fading-memory observer (a triple eigenvalue ``rho`` of ``(I - L H) F``, ``F`` the
chain position, velocity, acceleration): its gains, its steady innovation variance and its filtered error variances
under white noise. The fading predictor of order 3 (:mod:`._predictor_kernel`) and the bank's noise member
(:mod:`._bank_kernel`) use them; ``docs/tracker.md``, section 4 (derived with sympy: the characteristic polynomial
matched to ``(z - rho)^3``, the variances from the Lyapunov equation ``P = M P M^T + L L^T``, ``M = (I - L H) F``).
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always", _nrt=False)
def fading_gains3(rho: float):
    """Order 3: scaled gains ``L_i dt^i`` that give ``(I - L H) F`` (``F`` the 3-state chain) the triple eigenvalue
    ``rho`` (derived with sympy, matching the characteristic polynomial to ``(z - rho)^3``)::

        L0 = 1 - rho^3,   L1 dt = 3 (1 - rho)^2 (1 + rho) / 2,   L2 dt^2 = (1 - rho)^3.

    At ``rho = 0`` it is dead-beat: the parabola through the last three samples."""
    s = 1.0 - rho
    return 1.0 - rho * rho * rho, 1.5 * s * s * (1.0 + rho), s * s * s


@njit(cache=True, inline="always", _nrt=False)
def innovation_ratio3(rho: float) -> float:
    """Order 3: steady innovation variance over ``sigma^2`` under white noise, ``2 (rho^2 + 5 rho + 10) / (1 + rho)^5``
    (20 at ``rho = 0``: the variance of a third difference; 1 at ``rho = 1``)."""
    r1 = 1.0 + rho
    r2 = r1 * r1
    return 2.0 * ((rho + 5.0) * rho + 10.0) / (r1 * r2 * r2)


@njit(cache=True, inline="always", _nrt=False)
def filtered_variances3(rho: float):
    """Order 3: the steady filtered error variances over ``sigma^2`` under white noise of position, velocity times
    ``dt`` and acceleration times ``dt^2`` (the diagonal of ``P = M P M^T + L L^T``)::

        (1 - rho) (19 rho^4 + 24 rho^3 + 16 rho^2 + 6 rho + 1) / (1 + rho)^5,
        (1 - rho)^3 (49 rho^2 + 50 rho + 13) / (2 (1 + rho)^5),     6 (1 - rho)^5 / (1 + rho)^5

    (``1, 13/2, 6`` at ``rho = 0``: the sample, the parabola's slope and curvature through three samples)."""
    s = 1.0 - rho
    r1 = 1.0 + rho
    r2 = r1 * r1
    r5 = r2 * r2 * r1
    s3 = s * s * s
    return (s * ((((19.0 * rho + 24.0) * rho + 16.0) * rho + 6.0) * rho + 1.0) / r5,
            s3 * ((49.0 * rho + 50.0) * rho + 13.0) / (2.0 * r5), 6.0 * s3 * s * s / r5)
