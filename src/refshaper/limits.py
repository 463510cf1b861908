"""Vehicle limits as engineers state them, and the one limits checker every result is measured with.

:class:`Limits` holds the velocity, acceleration and jerk limits of a vehicle in SI units (m/s, m/s^2, m/s^3),
each a scalar or one value per axis, with optional vertical limits (climb and descent speed, vertical
acceleration) for an axis named by ``vertical_axis`` (1 for the paper's (North, Up, East), 2 for (x, y, z up)).
By default the limits apply per axis (the infinity norm of the paper's (14), (18)); ``horizontal_norm="euclid"``
applies the horizontal velocity, acceleration and jerk limits to the Euclidean norm of the horizontal axes instead;
``wrap_axes`` names angle axes (a heading, radians).

The checker (:func:`check_limits`, and :func:`peak`, :func:`exceedances`, :func:`rate` it is built from) is the
one :func:`refshaper.check_run`, the mission report and the comparison's metrics use. Its rules, stated once:

* a value holds its limit when ``|value| <= limit * (1 + LIMIT_RTOL)`` (rounding, ``LIMIT_RTOL = 1e-9``);
* a rate (jerk from the acceleration, the overload rate from the overload) is :func:`numpy.gradient` along the
  sample times: second-order central differences inside, one-sided at the ends. It is an average of the true
  rate over one or two intervals, so it never overstates the peak rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._kernels.peaks import linf_peak
from .constants import GRAVITY
from .errors import BoundsError, InputError

__all__ = ["Limits", "LimitCheck", "LIMIT_RTOL", "check_limits", "check_limits_per_axis", "peak", "exceedances",
           "rate"]

#: Relative tolerance of every limit check (rounding).
LIMIT_RTOL = 1e-9

HorizontalNorm = Literal["inf", "euclid"]


def _positive(name: str, value, *, allow_none: bool = False):
    if value is None and allow_none:
        return None
    try:
        a = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise BoundsError(f"Limits.{name} must be a number or one number per axis, got {value!r}") from None
    if a.ndim > 1 or a.size == 0:
        raise BoundsError(f"Limits.{name} must be a number or one number per axis, got {value!r}")
    if not (np.all(np.isfinite(a)) and np.all(a > 0)):
        raise BoundsError(f"Limits.{name} must be finite and > 0, got {a.tolist()}: give the vehicle's limit in SI units")
    return float(a) if a.ndim == 0 else tuple(float(v) for v in a)


@dataclass(frozen=True)
class Limits:
    """Velocity, acceleration and jerk limits of a vehicle (SI units), per axis or with a vertical axis.

    Parameters
    ----------
    v_max : float or sequence of float
        Largest speed along each axis, m/s (horizontal axes when a vertical axis is named).
    accel_max : float or sequence of float
        Largest acceleration along each axis, m/s^2.
    jerk_max : float or sequence of float
        Largest jerk along each axis, m/s^3.
    v_up_max, v_down_max : float, optional
        Largest climb and descent speeds on the vertical axis, m/s (default ``v_max`` of that axis).
    accel_vertical_max : float, optional
        Largest vertical acceleration, m/s^2 (default ``accel_max`` of that axis).
    vertical_axis : int, optional
        Index of the vertical (up) axis: 1 for (North, Up, East), 2 for (x, y, z up). Required by the vertical
        limits and by ``horizontal_norm="euclid"``.
    horizontal_norm : {"inf", "euclid"}
        Apply the horizontal ``v_max``, ``accel_max`` and ``jerk_max`` to each axis (default) or to the Euclidean
        norm of the horizontal axes (every axis but the vertical one and the angle axes; per-axis tuples then give
        the horizontal axes one value), as PX4's ``MPC_XY_VEL_MAX`` does; the tracker keeps the norms
        (``docs/tracker.md``, 2.1).
    wrap_axes : sequence of int
        Axes whose values are angles in radians (a heading): samples are taken modulo ``2 pi``, the tracker turns
        the shortest way and its output angle is in ``(-pi, pi]``; their limits (rad/s, rad/s^2, rad/s^3) are
        per axis as usual (``docs/tracker.md``, 2.2).

    Examples
    --------
    >>> lim = Limits(8.0, 3.0, 4.0, v_up_max=3.0, v_down_max=1.5, vertical_axis=1)
    >>> lo, hi, a, j = lim.per_axis(3)
    >>> lo.tolist(), hi.tolist()
    ([-8.0, -1.5, -8.0], [8.0, 3.0, 8.0])
    >>> Limits(5.0, 3.0, float("nan"))
    Traceback (most recent call last):
    ...
    refshaper.errors.BoundsError: Limits.jerk_max must be finite and > 0, got nan: give the vehicle's limit in SI units
    """

    v_max: float | tuple[float, ...]
    accel_max: float | tuple[float, ...]
    jerk_max: float | tuple[float, ...]
    v_up_max: float | None = None
    v_down_max: float | None = None
    accel_vertical_max: float | None = None
    vertical_axis: int | None = None
    horizontal_norm: HorizontalNorm = "inf"
    wrap_axes: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        for name in ("v_max", "accel_max", "jerk_max"):
            object.__setattr__(self, name, _positive(name, getattr(self, name)))
        for name in ("v_up_max", "v_down_max", "accel_vertical_max"):
            v = _positive(name, getattr(self, name), allow_none=True)
            if isinstance(v, tuple):
                raise BoundsError(f"Limits.{name} is one number (the vertical axis), got {getattr(self, name)!r}")
            object.__setattr__(self, name, v)
        sizes = {len(v) for v in (self.v_max, self.accel_max, self.jerk_max) if isinstance(v, tuple)}
        if len(sizes) > 1:
            raise BoundsError(f"Limits: per-axis values of different lengths {sorted(sizes)}: give one value per axis")
        if self.horizontal_norm not in ("inf", "euclid"):
            raise BoundsError(f"Limits.horizontal_norm must be 'inf' or 'euclid', got {self.horizontal_norm!r}")
        vertical = (self.v_up_max, self.v_down_max, self.accel_vertical_max)
        if self.vertical_axis is None:
            if any(v is not None for v in vertical):
                raise BoundsError("Limits: vertical limits (v_up_max, v_down_max, accel_vertical_max) need "
                                  "vertical_axis, the index of the up axis (1 for North-Up-East, 2 for x-y-z up)")
            if self.horizontal_norm == "euclid":
                raise BoundsError("Limits: horizontal_norm='euclid' needs vertical_axis (which axes are horizontal)")
        else:
            if isinstance(self.vertical_axis, bool) or not isinstance(self.vertical_axis, (int, np.integer)) \
                    or self.vertical_axis < 0:
                raise BoundsError(f"Limits.vertical_axis must be an axis index >= 0, got {self.vertical_axis!r}")
            object.__setattr__(self, "vertical_axis", int(self.vertical_axis))
            if sizes and self.vertical_axis >= sizes.pop():
                raise BoundsError(f"Limits.vertical_axis {self.vertical_axis} is not one of the given axes")
        self._check_wrap_axes()

    def _check_wrap_axes(self) -> None:
        sizes = {len(v) for v in (self.v_max, self.accel_max, self.jerk_max) if isinstance(v, tuple)}
        w = self.wrap_axes
        if isinstance(w, (int, np.integer)) and not isinstance(w, bool):
            w = (w,)
        if not isinstance(w, (tuple, list)) or any(isinstance(k, bool) or not isinstance(k, (int, np.integer))
                                                   or k < 0 for k in w):
            raise BoundsError(f"Limits.wrap_axes must be axis indices >= 0 (the angle axes, e.g. (3,)), got {w!r}")
        w = tuple(int(k) for k in w)
        if len(set(w)) != len(w):
            raise BoundsError(f"Limits.wrap_axes names an axis twice: {list(w)}; name each angle axis once")
        if sizes and w and max(w) >= max(sizes):
            raise BoundsError(f"Limits.wrap_axes names axis {max(w)} but the limits have {max(sizes)} axes")
        if self.vertical_axis is not None and self.vertical_axis in w:
            raise BoundsError(f"Limits: axis {self.vertical_axis} is the vertical axis and an angle axis (wrap_axes); "
                              "it can be one of them")
        if w and max(w) >= 53:
            raise BoundsError(f"Limits.wrap_axes: axis {max(w)} is beyond the 53 axes an angle mask holds")
        object.__setattr__(self, "wrap_axes", w)
        for name in ("v_max", "accel_max", "jerk_max"):
            value = getattr(self, name)
            if self.horizontal_norm == "euclid" and isinstance(value, tuple):
                hv = {value[k] for k in self.horizontal_axes(len(value))}
                if len(hv) > 1:
                    raise BoundsError(f"Limits: horizontal_norm='euclid' takes one {name} for the horizontal axes, got "
                                      f"{sorted(hv)}: give the horizontal limit once (the vertical and angle axes "
                                      "may differ)")

    # --- conversions -------------------------------------------------------------------------------------
    @classmethod
    def from_bounds(cls, bounds) -> Limits:
        """The limits a :class:`refshaper.Bounds` implies: ``V_bar``, ``3 g U`` (15) and ``g U_bar / sqrt 3``."""
        return cls(bounds.v_max, bounds.accel_max, bounds.jerk_max)

    def per_axis(self, n_axes: int) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64],
                                               NDArray[np.float64]]:
        """``(v_lo, v_hi, accel_max, jerk_max)`` per axis for ``n_axes`` axes (the velocity bounds may be asymmetric)."""
        def axes(name: str, v) -> NDArray[np.float64]:
            a = np.broadcast_to(np.asarray(v, dtype=np.float64), (n_axes,)) if not isinstance(v, tuple) else np.array(v)
            if a.size != n_axes:
                raise InputError(f"Limits.{name} has {a.size} values for a signal with {n_axes} axes")
            return a.astype(np.float64).copy()

        v_hi = axes("v_max", self.v_max)
        acc = axes("accel_max", self.accel_max)
        jerk = axes("jerk_max", self.jerk_max)
        v_lo = -v_hi
        k = self.vertical_axis
        if k is not None:
            if k >= n_axes:
                raise InputError(f"Limits.vertical_axis is {k} but the signal has {n_axes} axes")
            v_hi[k] = self.v_up_max if self.v_up_max is not None else v_hi[k]
            v_lo[k] = -(self.v_down_max if self.v_down_max is not None else -v_lo[k])
            acc[k] = self.accel_vertical_max if self.accel_vertical_max is not None else acc[k]
        if self.wrap_axes and max(self.wrap_axes) >= n_axes:
            raise InputError(f"Limits.wrap_axes names axis {max(self.wrap_axes)} but the signal has {n_axes} axes")
        return v_lo, v_hi, acc, jerk

    def wrap_mask(self) -> int:
        """The angle axes as a bit mask (``sum 2^k``; the tracker's parameter slot ``WRAP``)."""
        return sum(1 << k for k in self.wrap_axes)

    def horizontal_axes(self, n_axes: int) -> list[int]:
        """The axes other than the vertical one and the angle axes (``wrap_axes``)."""
        return [j for j in range(n_axes) if j != self.vertical_axis and j not in self.wrap_axes]

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in ("v_max", "accel_max", "jerk_max", "v_up_max", "v_down_max",
                                              "accel_vertical_max", "vertical_axis", "horizontal_norm", "wrap_axes")}


# --- the checker ---------------------------------------------------------------------------------------------
def rate(values: ArrayLike, t: ArrayLike) -> NDArray[np.float64]:
    """Time derivative of a series by :func:`numpy.gradient` along the sample times (module docstring)."""
    v = np.asarray(values, dtype=np.float64)
    t = np.asarray(t, dtype=np.float64)
    if v.shape[0] < 2:
        return np.zeros_like(v)
    return np.gradient(v, t, axis=0)


def peak(values: ArrayLike, t: ArrayLike | None = None, *, of_rate: bool = False) -> tuple[float, int]:
    """Largest l-inf norm over the rows of ``values`` (or of its :func:`rate`) and its row (compiled, one pass)."""
    v = np.asarray(values, dtype=np.float64)
    v = v[:, None] if v.ndim == 1 else v
    tt = np.arange(v.shape[0], dtype=np.float64) if t is None else np.asarray(t, dtype=np.float64)
    worst, k = linf_peak(np.ascontiguousarray(v), tt, of_rate)
    return float(worst), int(k)


def exceedances(values: ArrayLike, upper, lower=None, *, mask: ArrayLike | None = None,
                rtol: float = LIMIT_RTOL) -> tuple[int, float, float]:
    """Samples over their limit, the worst excess and the worst ratio ``|value| / limit``.

    ``upper`` (and ``lower``, default ``-upper``) broadcast against the axes; a sample is over when any axis is.

    >>> exceedances([[1.0, -3.0], [0.5, 0.5], [2.5, 0.0]], 2.0)
    (2, 1.0, 1.5)
    """
    e = np.asarray(values, dtype=np.float64)
    e = e[:, None] if e.ndim == 1 else e
    if mask is not None:
        e = e[np.asarray(mask, bool)]
    if e.size == 0:
        return 0, 0.0, 0.0
    hi = np.asarray(upper, dtype=np.float64)
    lo = -hi if lower is None else np.asarray(lower, dtype=np.float64)
    excess = np.maximum(e - hi, lo - e)
    scale = np.where(e >= 0, hi, -lo)
    over = excess > np.abs(scale) * rtol
    ratio = np.abs(e) / np.abs(scale)
    return int(over.any(axis=1).sum()), float(max(excess.max(), 0.0)), float(ratio.max())


@dataclass(frozen=True)
class LimitCheck:
    """One limit measured on one result: the worst ratio to the limit, when, and how many samples broke it."""

    name: str
    worst: float
    limit: float
    ratio: float
    at_time: float
    n_over: int
    holds: bool

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in ("name", "worst", "limit", "ratio", "at_time", "n_over", "holds")}


def _check(name: str, values: NDArray[np.float64], t: NDArray[np.float64], hi, lo, mask) -> LimitCheck:
    n_over, _, _ = exceedances(values, hi, lo, mask=mask)
    v = values if mask is None else values[mask]
    tt = t if mask is None else t[mask]
    scale = np.where(v >= 0, hi, -np.asarray(lo))
    ratio = np.abs(v) / scale
    k = int(np.unravel_index(np.argmax(ratio), ratio.shape)[0]) if ratio.size else 0
    worst_ratio = float(ratio.max()) if ratio.size else 0.0
    j = int(np.argmax(ratio[k])) if ratio.size else 0
    worst = float(abs(v[k, j])) if ratio.size else 0.0
    limit = float(np.broadcast_to(scale, v.shape)[k, j]) if ratio.size else math.nan
    return LimitCheck(name, worst, limit, worst_ratio, float(tt[k]) if tt.size else math.nan, n_over,
                      n_over == 0)


def check_limits(t: ArrayLike, dx: ArrayLike, ddx: ArrayLike, limits: Limits, *, mask: ArrayLike | None = None,
                 gravity: float = GRAVITY) -> tuple[LimitCheck, ...]:
    """Velocity, acceleration and jerk of a result against ``limits`` (rules in the module docstring).

    ``dx`` and ``ddx`` are (n_samples, n_axes); the jerk is :func:`rate` of ``ddx``. With
    ``horizontal_norm="euclid"`` the horizontal velocity, acceleration and jerk are checked as Euclidean norms (the
    vertical axis and the angle axes per axis).
    """
    t = np.asarray(t, dtype=np.float64)
    dx = np.asarray(dx, dtype=np.float64)
    ddx = np.asarray(ddx, dtype=np.float64)
    m = None if mask is None else np.asarray(mask, bool)
    v_lo, v_hi, acc, jerk = limits.per_axis(dx.shape[1])
    if limits.horizontal_norm == "euclid":
        h = limits.horizontal_axes(dx.shape[1])
        rest = [j for j in range(dx.shape[1]) if j not in h]  # the vertical axis, the angle axes
        j_all = rate(ddx, t)

        def cols(x):
            return np.column_stack([np.linalg.norm(x[:, h], axis=1), x[:, rest]])

        def lims(x_h, x):
            return np.concatenate([[x_h], x[rest]])

        vel = _check("velocity", cols(dx), t, lims(v_hi[h[0]], v_hi), lims(-v_hi[h[0]], v_lo), m)
        accel = _check("acceleration", cols(ddx), t, lims(acc[h[0]], acc), -lims(acc[h[0]], acc), m)
        return vel, accel, _check("jerk", cols(j_all), t, lims(jerk[h[0]], jerk), -lims(jerk[h[0]], jerk), m)
    vel = _check("velocity", dx, t, v_hi, v_lo, m)
    accel = _check("acceleration", ddx, t, acc, -acc, m)
    return vel, accel, _check("jerk", rate(ddx, t), t, jerk, -jerk, m)


def check_limits_per_axis(t: ArrayLike, dx: ArrayLike, ddx: ArrayLike, limits: Limits, *,
                          mask: ArrayLike | None = None) -> tuple[tuple[LimitCheck, LimitCheck, LimitCheck], ...]:
    """:func:`check_limits`, axis by axis: for each axis its velocity, acceleration and jerk checks against that
    axis' own limits (the climb and descent speeds and the vertical acceleration on the vertical axis).

    The worst of them per quantity is what :func:`check_limits` reports (with the default per-axis rule; with
    ``horizontal_norm="euclid"`` the horizontal axes are shown here against the per-axis limit, not the norm's).

    >>> lim = Limits(2.0, 1.0, 5.0, v_up_max=1.0, v_down_max=0.5, vertical_axis=1)
    >>> t = [0.0, 1.0, 2.0]
    >>> per = check_limits_per_axis(t, [[1.0, -0.5, 0.0]] * 3, [[0.0, 0.0, 0.0]] * 3, lim)
    >>> [round(axis[0].ratio, 3) for axis in per]  # velocity: 1 of 2 m/s, the 0.5 m/s descent limit, 0
    [0.5, 1.0, 0.0]
    """
    t = np.asarray(t, dtype=np.float64)
    dx = np.asarray(dx, dtype=np.float64)
    ddx = np.asarray(ddx, dtype=np.float64)
    m = None if mask is None else np.asarray(mask, bool)
    v_lo, v_hi, acc, jerk = limits.per_axis(dx.shape[1])
    j_all = rate(ddx, t)
    return tuple((_check("velocity", dx[:, [j]], t, v_hi[j], v_lo[j], m),
                  _check("acceleration", ddx[:, [j]], t, acc[j], -acc[j], m),
                  _check("jerk", j_all[:, [j]], t, jerk[j], -jerk[j], m)) for j in range(dx.shape[1]))
