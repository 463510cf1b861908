"""The truth of a record that has none: non-causal derivatives by a smoothing spline, their own error measured on a
synthetic twin, and limits derived from them when no vehicle is given.
"""

from __future__ import annotations

import math

import numpy as np

from ..._kernels import smoothing_spline
from ...methods.generator.bounds import Bounds
from ...constants import GRAVITY
from ...errors import BoundsError, InputError
from ...methods.generator.synthesis import synthesize
from .synthetic import _sines

__all__ = ["reference_derivatives", "derive_bounds"]


def reference_derivatives(t: np.ndarray, y: np.ndarray):
    """Non-causal reference x, dx, ddx of noisy samples: a cubic smoothing spline per axis.

    The natural cubic smoothing spline with its smoothing parameter chosen by generalised cross-validation (GCV),
    in Reinsch's form, O(n) per trial parameter (:mod:`refshaper._kernels.smoothing_spline`); derivatives are those
    of the spline. At the same parameter it is ``scipy.interpolate.make_smoothing_spline``'s spline (to 1e-8 on a
    test record, ``tests/test_smoothing_spline.py``), which spends O(n) Python steps per trial parameter (8 s of CPU
    for one axis of 18000 samples). Returns ``(x, dx, ddx, residual_std)``.
    """
    xs, dxs, ddxs = [], [], []
    for j in range(y.shape[1]):
        xj, dxj, ddxj, _ = smoothing_spline.smooth(t, y[:, j])
        xs.append(xj)
        dxs.append(dxj)
        ddxs.append(ddxj)
    x, dx, ddx = (np.column_stack(a) for a in (xs, dxs, ddxs))
    return x, dx, ddx, float(np.std(y - x))


def _reference_error(t: np.ndarray, noise_std: float, speed_rms: float, seed: int) -> tuple[float, float, float]:
    """RMSE of :func:`reference_derivatives` on a synthetic twin: sinusoids with the record's RMS speed,
    sampled at the record's times, with white noise of the record's residual std."""
    rng = np.random.default_rng([seed, 9])
    phases = rng.uniform(0, 2 * math.pi, (3, 3))
    x, dx, ddx = _sines(t - t[0], phases)
    k = speed_rms / max(float(np.sqrt(np.mean(dx**2))), 1e-12)
    x, dx, ddx = k * x, k * dx, k * ddx
    xr, dxr, ddxr, _ = reference_derivatives(t, x + noise_std * rng.standard_normal(x.shape))
    inner = slice(int(0.05 * t.size), int(0.95 * t.size))  # spline ends are less accurate
    r = lambda a, b: float(np.sqrt(np.mean((a[inner] - b[inner]) ** 2)))  # noqa: E731
    return r(xr, x), r(dxr, dx), r(ddxr, ddx)


def derive_bounds(dx: np.ndarray, ddx: np.ndarray, *, margin: float = 1.5) -> tuple[Bounds, str]:
    """Limits for a record with no vehicle: X2 = max ||dx||, V_bar = margin X2, 3 g U = margin max ||ddx||,
    and U_bar the smallest of 10 g/s x 2^k for which (33) is solvable, times 4 (room for tuning k2)."""
    x2 = float(np.abs(dx).max()) * 1.0001
    amax = margin * float(np.abs(ddx).max())
    u = amax / (3.0 * GRAVITY)
    ubar = 10.0
    for _ in range(60):
        try:
            b = Bounds(v_max=margin * x2, overload_max=u, overload_rate_max=ubar, ref_speed_max=x2)
            synthesize(b)
            break
        except BoundsError:
            ubar *= 2.0
    else:  # pragma: no cover - (33) always becomes solvable for a large enough U_bar
        raise InputError("no overload-rate limit makes the gain synthesis (33) solvable for this record")
    b = Bounds(v_max=margin * x2, overload_max=u, overload_rate_max=4.0 * ubar, ref_speed_max=x2)
    note = (f"limits derived from the truth (margin {margin}): V_bar = {b.v_max:.3g} m/s, 3gU = {b.accel_max:.3g} m/s^2, "
            f"U_bar = {b.overload_rate_max:.3g} g/s, X2 = {x2:.3g} m/s")
    return b, note
