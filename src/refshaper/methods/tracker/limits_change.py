"""Limits changed in flight: :meth:`Tracker.set_limits` and ``track(..., limits_schedule=...)``.

Between two updates the vehicle's limits may change (a slow survey leg, a geofence zone, ``DO_CHANGE_SPEED``).
From the next update on, the new limits are the safety filter's; an axis whose state is outside their invariant set
``S`` is first brought into it by the landing of :mod:`._limits_change_kernel` (the velocity moves monotonically to the
new bound and ends on it with zero acceleration, as fast as the new acceleration and jerk limits allow), and from the
step that starts inside ``S`` the guarantee of the new limits holds (``docs/tracker.md``, section 2, "Limits changed
in flight"). The predictor keeps its design (it models the target, not the vehicle); the law's bandwidth and the
largest integration step follow the new limits. Python only (the C core has no such call: ``docs/c.md``).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..._kernels import contract
from ...errors import InputError
from ...limits import Limits
from ._tracker_layout import HMAX, REC, A, V
from .design import design
from .predictor import runs_bank
from ._limits_change_kernel import enter_limits
from .norm_filter import admissible_norm

__all__ = ["LimitsChange", "apply_limits", "check_schedule", "run_scheduled"]


def _per_axis(limits: Limits, n: int):
    if not isinstance(limits, Limits):
        raise InputError(f"set_limits needs a refshaper.Limits, got {type(limits).__name__}")
    try:
        return limits.per_axis(n)
    except (InputError, ValueError) as exc:
        raise InputError(f"the new limits do not fit this tracker's {n} axes ({exc}): give limits for {n} axes") \
            from None


def redesign(old, limits: Limits, step: float | None):
    """The design of ``old`` (a :class:`.design.TrackerDesign`) for ``limits``: the same period, noise, order and
    predictor, and ``step`` (the user's explicit step, None: the rule's for the new limits)."""
    return design(limits, old.dt, noise_std=old.noise_std, step=step, snap_intensity=old.snap_intensity,
                  bandwidth_ratio=old.bandwidth_ratio, order=old.order, predictor=old.predictor, lag=old.lag,
                  follow=old.follow, law=old.law)


def same_shape(old: Limits, new: Limits) -> None:
    """Refuse new limits of another shape: the horizontal norm, its vertical axis and the angle axes stay (the kernel's
    slots ``HNORM`` and ``WRAP`` are the design's; ``docs/tracker.md``, 2.1 and 2.2)."""
    if not isinstance(new, Limits):
        return  # refused by the design, in its words
    if (old.horizontal_norm, old.wrap_axes) != (new.horizontal_norm, new.wrap_axes) or (
            new.horizontal_norm == "euclid" and old.vertical_axis != new.vertical_axis):
        raise InputError(f"the new limits change horizontal_norm, its vertical_axis or wrap_axes ({old.horizontal_norm!r}, "
                         f"{old.vertical_axis}, {old.wrap_axes} -> {new.horizontal_norm!r}, {new.vertical_axis}, "
                         f"{new.wrap_axes}): only the values of the limits change in flight; start a new tracker")


def apply_limits(state: NDArray[np.float64], p: NDArray[np.float64], limits: Limits, step: float) -> None:
    """Write ``limits`` into a running tracker's ``state`` and ``p``: the limit rows, the largest step, the cache
    invalidated, and ``REC = 1`` on every axis whose state is outside the new ``S``. Under a horizontal norm the
    landing is per axis only: a horizontal state outside the new ``S_2`` is refused (before any write)."""
    n = state.shape[1]
    v_lo, v_hi, acc, jerk = _per_axis(limits, n)
    group = limits.horizontal_axes(n) if limits.horizontal_norm == "euclid" else []
    if group and not admissible_norm(state[V, group], state[A, group], v_hi[group[0]], acc[group[0]],
                                     jerk[group[0]], step):
        raise InputError(f"set_limits under horizontal_norm='euclid': the horizontal state (speed "
                         f"{float(np.linalg.norm(state[V, group])):.4g} m/s, |a| {float(np.linalg.norm(state[A, group])):.4g}"
                         f" m/s^2) is outside the new limits' set; the landing into new limits is per axis only: "
                         f"slow down first (or change the limits where the vehicle is within them)")
    enter_limits(state, p, np.array([v_lo, v_hi, acc, jerk], dtype=np.float64), float(step))


def check_schedule(schedule, t0: float) -> list[tuple[float, Limits]]:
    """``[(t, limits), ...]`` validated: finite times after ``t0``, increasing, each with a :class:`Limits`."""
    try:
        items = [(float(t), lim) for t, lim in schedule]
    except (TypeError, ValueError):
        raise InputError("limits_schedule must be a list of (t, Limits) pairs") from None
    last = t0
    for t, lim in items:
        if not isinstance(lim, Limits):
            raise InputError(f"limits_schedule: at t = {t:g} the limits are a {type(lim).__name__}, not a Limits")
        if not math.isfinite(t) or t <= last:
            raise InputError(f"limits_schedule: the times must be finite, after the first sample ({t0:g}) and "
                             f"increasing; got {t!r} after {last!r}")
        last = t
    return items


def run_scheduled(est, t, s, intervals, x0, schedule, step_arg, obs=None):
    """``est`` (a :class:`.tracker.TrackingGenerator`) over ``(t, s)`` with the limits of ``schedule`` (validated by
    :func:`check_schedule`) from the first sample at or after each time on; ``obs``: the checking path's observer.
    Returns the :class:`~refshaper.contract.series.Series` of ``est._run``."""
    from ...contract.series import Series
    from . import _tracker_kernel
    from .uncertainty import std_fields

    state = est.initial_state(s[0], x0)
    n, na = s.shape
    out = np.empty((3, n, na))
    jerk = np.empty_like(s)
    extra = np.empty((len(_tracker_kernel.EXTRA_ROWS), n, na))
    p = est.params()
    k0, d, info_limits = 0, est.design, [(float(t[0]), est.limits.as_dict())]
    for ts, lim in schedule:
        same_shape(est.limits, lim)
        k1 = int(np.searchsorted(t, ts, side="left"))  # the first sample at or after ts: its interval is the new one's
        if k1 >= n:
            break
        _tracker_kernel.run_range(state, intervals, s, p, out, jerk, extra, k0, max(k1, 1), obs)
        k0 = max(k1, 1)
        d = redesign(d, lim, step_arg)
        apply_limits(state, p, lim, d.step)
        info_limits.append((float(ts), lim.as_dict()))
    _tracker_kernel.run_range(state, intervals, s, p, out, jerk, extra, k0, n, obs)
    info = {**est.describe(), "limits_schedule": info_limits, "feedforward": "estimated"}
    if not runs_bank(d.predictor):
        return Series(t=t, x=out[0], dx=out[1], ddx=out[2], method=est.name, info=info, dddx=jerk, input=s)
    return Series(t=t, x=out[0], dx=out[1], ddx=out[2], method=est.name, info=info, dddx=jerk, input=s,
                  **std_fields(out, extra, est.limits.wrap_axes, info))


class LimitsChange:
    """:meth:`set_limits` of :class:`refshaper.Tracker` (mixed into it)."""

    _state: NDArray[np.float64] | None
    _buf: NDArray[np.float64] | None
    _preset: NDArray[np.float64] | None
    _owner: Any
    _p: NDArray[np.float64]
    limits: Limits
    design: Any
    _step_arg: float | None
    _checked: float

    if TYPE_CHECKING:  # provided by refshaper.contract.KernelStream (the class this is mixed into)
        @property
        def n_axes(self) -> int | None: ...

    def set_limits(self, limits: Limits) -> None:
        """From the next update on, the vehicle's limits are ``limits`` (the same number of axes).

        A state outside the new limits' invariant set is brought into it first, as fast as the new acceleration and
        jerk limits allow, the velocity moving monotonically to the new bound and ending on it (no reversal, no
        undershoot); the guarantee of the new limits holds from the step that starts inside their set
        (``docs/tracker.md``, section 2). :attr:`recovering` tells which axes are still landing."""
        same_shape(self.limits, limits)
        d = redesign(self.design, limits, self._step_arg)
        n = self.n_axes
        if n is not None:
            _per_axis(limits, n)
        if self._state is None:  # before the first sample: the tracker starts under the new limits
            self._owner.limits, self._owner.design = limits, d
            self._p = self._owner.params()
            if self._preset is not None:
                self._preset = self._owner.initial_state(self._preset[0])
        else:
            assert self._buf is not None
            n_p = int(self._buf[contract.BUF_NP])
            apply_limits(self._state, self._buf[contract.BUF_P:contract.BUF_P + n_p], limits, d.step)
            self._p = self._p.copy()
            self._p[HMAX] = d.step
            self._owner.limits, self._owner.design = limits, d
        self.limits, self.design = limits, d
        self._checked = 0.0  # the sub-step budget is checked again with the new step

    @property
    def recovering(self) -> NDArray[np.bool_] | None:
        """Per axis, whether the state is still being brought into the set of the limits last set (None before the
        first sample)."""
        return None if self._state is None else self._state[REC] > 0.0
