"""The adapted predictor: ONE steady Kalman filter whose bandwidth follows the likelihood (``docs/tracker.md`` s.4).

``predictor="adaptive"`` (opt-in; the default stays the bank, :mod:`.bank`): instead of 20 filters at fixed
bandwidths mixed by their likelihood, one filter of the white-jerk chain (order 3: position, velocity, acceleration)
or of the white-snap chain (order 4: .. jerk) whose log-bandwidth ``theta = log(omega dt)`` is estimated online by a
recursive maximum-likelihood step (Fisher scoring with forgetting) on its innovations: the recursive prediction-error
method (Ljung, IEEE Trans. Automatic Control 24(1), 1979, "Asymptotic behavior of the extended Kalman filter as a
parameter estimator for linear systems"; Ljung and Soderstrom, *Theory and Practice of Recursive Identification*,
1983, ch. 3-4), here on the steady filter, whose innovation variance ``S`` and gains ``K`` are functions of
``theta`` alone (the bank's ``q = omega^(2m) R dt``, :mod:`.bank`): the score of one innovation ``nu`` is

    d/dtheta log N(nu; 0, S R) = c_s (nu^2 / (S R) - 1) / 2 + nu (H psi) / (S R),

``c_s = d log S / d theta`` (covariance matching of the innovation, Mehra, IEEE Trans. Automatic Control 17(5), 1972)
and the sensitivity ``psi = d x^- / d theta`` of the predicted state (the part covariance matching leaves out),
carried by ``psi <- F ((I - K H) psi + K' nu)``. This module is the design-time half: the table of the steady filter
over a grid of ``theta`` (1/8 octave over the bank's span), its derivatives and its Fisher information per
sample ``I = c_s^2 / 2 + E[(H psi)^2] / S``; the kernel is :mod:`._adaptive_kernel`.
"""

from __future__ import annotations

import math
import warnings
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import solve_discrete_are, solve_discrete_lyapunov

from . import bank
from ._tracker_layout import NA, NAC

__all__ = ["ADAPT_SIZE", "ADAPT_STEP", "COLUMNS", "STEP_CLIP", "prior_information", "steady", "table"]

ADAPT_SIZE = NA                         # grid points (the kernel's layout holds this many)
ADAPT_STEP = math.log(2.0) / 8.0        # the grid's step in theta: 1/8 octave
STEP_CLIP = 3.0 * 3.0                   # |score / I| at most 9 per sample (a 3-sigma innovation's covariance term)
#: The columns of a grid point's row in the kernel's parameters (``p[ATAB + NAC n + c]``).
COLUMNS = ("g0", "g1", "g2", "g3", "dg0", "dg1", "dg2", "dg3", "inv_s", "half_log_s", "c_s", "info", "s", "sx",
           "sv", "sa", "omega")
assert len(COLUMNS) == NAC
assert abs((ADAPT_SIZE - 1) * ADAPT_STEP - math.log(bank.BANK_RATIO ** (bank.BANK_SIZE - 1))) < 1e-12  # the span


def _model(order: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``F`` and ``Q / q`` of the chain of ``order`` integrators over ``dt = 1`` (white noise on the last
    derivative): ``F_ik = 1 / (k - i)!``, ``Q_ij / q = 1 / ((m-1-i)! (m-1-j)! (2m-1-i-j))``."""
    m = order
    f = np.array([[1.0 / math.factorial(k - i) if k >= i else 0.0 for k in range(m)] for i in range(m)])
    qj = np.array([[1.0 / (math.factorial(m - 1 - i) * math.factorial(m - 1 - k) * (2 * m - 1 - i - k))
                    for k in range(m)] for i in range(m)])
    return f, qj


def _riccati(f, qj, q: float) -> NDArray[np.float64]:
    """The steady predicted covariance ``P-`` (``R = 1``): the discrete algebraic Riccati equation of the filter,
    ``P = F P F^T - F P H^T (H P H^T + 1)^-1 H P F^T + q Qj`` (``H = e_0``), by :func:`scipy.linalg.solve_discrete_are`
    on the dual (control) form."""
    h = np.zeros((f.shape[0], 1))
    h[0, 0] = 1.0
    with warnings.catch_warnings():  # its balancing and conditioning notes at the grid's slow end (omega dt ~ 1e-5):
        warnings.simplefilter("ignore")  # the table there is within 1e-7 of a 60-digit solution (s.4)
        x = solve_discrete_are(f.T, h, q * qj, np.ones((1, 1)))
    return 0.5 * (x + x.T)


def _lyapunov(a, c) -> NDArray[np.float64]:
    """``X = A X A^T + C`` (``A`` stable), by :func:`scipy.linalg.solve_discrete_lyapunov`."""
    x = solve_discrete_lyapunov(a, c, method="bilinear")
    return 0.5 * (x + x.T)


def steady(theta: float, order: int) -> tuple[float, ...]:
    """The steady filter at ``theta = log(omega dt)`` (``R = 1``, ``dt = 1``), the row :data:`COLUMNS` without
    ``omega``: gains ``L_k dt^k`` (``g3 = 0`` for order 3), their derivatives in ``theta``, ``1 / S``, ``log(S) / 2``,
    ``c_s = d log S / d theta``, the Fisher information per sample ``I = c_s^2 / 2 + Sigma_00 / S`` (``Sigma`` the
    steady covariance of ``psi``: ``Sigma = A Sigma A^T + S (F K')(F K')^T``, ``A = F (I - K H)``, the innovation white
    of variance ``S`` under the filter's own model), ``S`` and the filtered standard deviations over ``sqrt(R)`` of
    position, velocity ``dt``, acceleration ``dt^2``.

    The derivatives are exact: the Riccati equation differentiated at its solution (the gain's own variation drops
    out there, the filter being optimal) is the Lyapunov equation ``P' = A P' A^T + 2 m q Qj`` (``q = e^(2 m theta)``),
    and ``S' = P'_00``, ``K' = (P'_0 - K S') / S``, ``c_s = S' / S``."""
    f, qj = _model(order)
    m = order
    q = math.exp(2 * m * theta)
    pm = _riccati(f, qj, q)
    s = pm[0, 0] + 1.0
    k = pm[:, 0] / s
    h = np.zeros(m)
    h[0] = 1.0
    a = f @ (np.eye(m) - np.outer(k, h))
    dp = _lyapunov(a, 2 * m * q * qj)
    dk = (dp[:, 0] - k * dp[0, 0]) / s
    c_s = dp[0, 0] / s
    b = f @ dk
    sig = _lyapunov(a, s * np.outer(b, b))
    info = 0.5 * c_s * c_s + sig[0, 0] / s
    pf = pm - np.outer(k, k) * s
    g = list(k[:3]) + [k[3] if m == 4 else 0.0]
    dg = list(dk[:3]) + [dk[3] if m == 4 else 0.0]
    return (*g, *dg, 1.0 / s, 0.5 * math.log(s), c_s, info, s, math.sqrt(pf[0, 0]), math.sqrt(pf[1, 1]),
            math.sqrt(pf[2, 2]))


@lru_cache(maxsize=64)
def _rows(w_max_dt: float, order: int) -> tuple[tuple[float, ...], ...]:
    return tuple(steady(math.log(w_max_dt) - n * ADAPT_STEP, order) for n in range(ADAPT_SIZE))


def table(w_max: float, dt: float, order: int) -> NDArray[np.float64]:
    """The grid's rows (:data:`COLUMNS`) at the nominal period ``dt``, shape ``(ADAPT_SIZE, NAC)``: row ``n`` is the
    steady filter at ``omega = w_max 2^(-n / 8)`` (``w_max``: the bank's fastest member, :func:`.bank.omega_max`);
    the gains and their derivatives scaled (``L_k dt^k``), the standard deviations over ``sqrt(R)`` in m, m/s, m/s^2."""
    t = np.zeros((ADAPT_SIZE, NAC))
    t[:, :NAC - 1] = np.array(_rows(float(w_max * dt), int(order)))
    t[:, 14] /= dt
    t[:, 15] /= dt * dt
    t[:, 16] = w_max * np.exp(-ADAPT_STEP * np.arange(ADAPT_SIZE))
    return t


def prior_information() -> float:
    """``I_bar`` at the hand-over: the information of a uniform prior over the grid's span ``W``, ``12 / W^2`` (its
    variance ``W^2 / 12``): the recursion is the recursive maximum-likelihood estimate from that prior."""
    w = (ADAPT_SIZE - 1) * ADAPT_STEP
    return 12.0 / (w * w)
