"""Fixed-step explicit integration: step planning and the stability check.

The paper integrates with explicit Euler at a fixed step of 1e-4 s (MATLAB-Simulink). refshaper offers
Euler and classical RK4. The input is held constant over each sample interval (zero-order hold), which
is split into ``n_sub`` equal integration steps.

Stability is checked on the linearisation of the system at its equilibrium, where the sigmoids are
steepest (``sigma'(0) = 1/2`` is the largest slope): a step is refused when ``|R(h lambda)| > 1`` for an
eigenvalue ``lambda`` of that linearisation, ``R`` being the method's stability function
(``1 + z`` for Euler, ``1 + z + z^2/2 + z^3/6 + z^4/24`` for RK4).
"""

from __future__ import annotations

import math

import numpy as np

from .._validation import MAX_INTERVAL, MIN_INTERVAL, finite, positive_finite
from ..errors import InputError, StabilityError

__all__ = ["METHODS", "MAX_SUBSTEPS", "method_code", "default_step", "substeps", "elapsed", "stability_function", "max_stable_step",
           "check_stable"]

#: Most integration steps one sample interval may take (:func:`substeps`): a second or two of computing for the
#: generator's axes, so that an update or a sample of a batch always ends (an hour's gap at Euler's 1e-4 s step
#: would take 3.6e7, 3.3 s for two axes).
MAX_SUBSTEPS = 10_000_000
#: Integration methods and the integer code the kernels take.
METHODS = {"euler": 0, "rk4": 1}
_DEFAULT_STEP = {"euler": 1e-4, "rk4": 1e-3}


def method_code(method: str) -> int:
    """Kernel code of an integration method name (``"euler"`` or ``"rk4"``)."""
    try:
        return METHODS[method]
    except (KeyError, TypeError):
        raise InputError(f"unknown integration method {method!r}: choose one of {sorted(METHODS)}") from None


def default_step(method: str) -> float:
    """Default largest integration step: 1e-4 s for Euler (the paper's), 1e-3 s for RK4."""
    method_code(method)
    return _DEFAULT_STEP[method]


def substeps(interval: float, step: float) -> tuple[int, float]:
    """Split a sample interval into ``n`` equal steps no longer than ``step``; return ``(n, interval / n)``.

    Raises :class:`InputError` when that takes more than :data:`MAX_SUBSTEPS` steps (an interval far longer than
    the step, or a step far shorter than the interval): one interval is integrated in one call, which must end.

    Examples
    --------
    >>> substeps(0.01, 1e-4)
    (100, 0.0001)
    >>> substeps(1e-4, 1e-3)
    (1, 0.0001)
    """
    ratio = interval / step * (1.0 - 1e-12)
    if not ratio <= MAX_SUBSTEPS:
        raise InputError(f"an interval of {interval:g} s at steps of at most {step:g} s takes {ratio:.3g} integration "
                         f"steps, more than the {MAX_SUBSTEPS:.0e} one interval may take: "
                         "use a larger step, or shorter intervals")
    n = max(1, int(math.ceil(ratio)))
    return n, interval / n


def elapsed(t: float | None, previous_t: float | None, n_seen: int, dt: float | None, *, what: str) -> float | None:
    """Interval a streaming face integrates on this update: ``None`` for the first sample, else ``t - previous_t``
    when the samples carry their times, else the nominal ``dt``.

    The first update decides: a stream whose first sample came with its time ``t`` needs ``t`` on every
    update, one started without needs none (mixing would integrate the wrong interval).

    Raises :class:`InputError` for a non-finite or non-numeric ``t``, a mix of timed and untimed updates, no
    ``dt`` for an untimed stream, or a ``t`` not after the previous sample time by at least
    :data:`~refshaper._validation.MIN_INTERVAL` (1 ns) and at most :data:`~refshaper._validation.MAX_INTERVAL`.
    """
    if t is not None:
        t = finite("sample time t", t)
    if n_seen == 0:
        return None
    if t is None:
        if previous_t is not None:
            raise InputError(f"this {what} was started with sample times: pass t to every update")
        if dt is None:
            raise InputError(f"this {what} has no dt: pass the sample time t to every update")
        return dt
    if previous_t is None:
        raise InputError(f"this {what} was started without sample times: pass t to every update, including the "
                         "first, or to none")
    interval = t - previous_t
    if not (math.isfinite(interval) and interval > 0.0):
        raise InputError(f"sample time {t!r} is not after the previous one ({previous_t!r})")
    if not MIN_INTERVAL <= interval <= MAX_INTERVAL:
        raise InputError(f"sample time {t!r} is {interval:g} s after the previous one ({previous_t!r}), outside the "
                         f"[{MIN_INTERVAL:g}, {MAX_INTERVAL:g}] s a stream integrates: "
                         + ("drop the repeated sample" if interval < MIN_INTERVAL else "start a new stream"))
    return interval


def stability_function(z, method: str):
    """Stability function ``R(z)`` of the explicit method (``y_{n+1} = R(h lambda) y_n`` on ``y' = lambda y``)."""
    z = np.asarray(z, dtype=complex)
    if method_code(method) == 0:
        return 1.0 + z
    return 1.0 + z + z**2 / 2.0 + z**3 / 6.0 + z**4 / 24.0


def max_stable_step(eigenvalues, method: str) -> float:
    """Largest step ``h`` with ``|R(h lambda)| <= 1`` for every eigenvalue (by bisection along each ray)."""
    hmax = math.inf
    for lam in np.atleast_1d(np.asarray(eigenvalues, dtype=complex)):
        if lam.real >= 0:
            continue  # not damped: no explicit step makes it contract; the model itself is not stable
        lo, hi = 0.0, 10.0 / abs(lam)
        while abs(stability_function(hi * lam, method)) <= 1.0:
            hi *= 2.0
        for _ in range(100):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if abs(stability_function(mid * lam, method)) <= 1.0 else (lo, mid)
        hmax = min(hmax, lo)
    return hmax


def check_stable(step: float, eigenvalues, method: str, *, what: str) -> None:
    """Raise :class:`StabilityError` if ``step`` exceeds :func:`max_stable_step` for these eigenvalues."""
    step = positive_finite("integration step", step)
    hmax = max_stable_step(eigenvalues, method)
    if step > hmax:
        fastest = max(np.abs(np.atleast_1d(eigenvalues)))
        raise StabilityError(
            f"integration step {step:.3g} s is too large for {method} on {what}: its fastest mode "
            f"(|lambda| = {fastest:.4g} 1/s) needs a step below {hmax:.3g} s; pass a smaller step"
            + (" or method='rk4'" if method == "euler" else "")
        )
