"""The tracking generator: the paper's hypothesis 3 with prediction.

A chain of three integrators per axis (position, velocity, acceleration), driven by nested sigmoid corrective
actions, with an online predictor of the target fed forward, and a safety filter that keeps::

    |velocity| <= v_max (or within [-v_down_max, v_up_max] on a vertical axis),  |acceleration| <= accel_max,
    |jerk| <= jerk_max

on every axis at every integration step, **for any input** (steps, noise, outliers, targets faster than the
limits, NaN runs under the NaN policy) and any initial state from which the limits can be kept. The derivation,
the rules that set every parameter from the limits, and what is guaranteed versus only measured are in
``docs/tracker.md``; the room's files are listed in :mod:`refshaper.methods.tracker`.

Faces, one kernel: :func:`track` (batch), :class:`Tracker` (streaming; ``update(sample, *, t=None)`` returns
``(x, dx, ddx)`` at the sample, ``update_into`` writes them allocation-free) and :class:`TrackingGenerator` (the
estimator contract, ``name = "tracker"``). Batch and stream agree bitwise. Limits changed in flight
(``Tracker.set_limits``, ``track(..., limits_schedule=)``): :mod:`.limits_change`; late and low-rate samples
(``update(..., measured_at=)``, ``Tracker.advance``, ``sample_period``): :mod:`.timed`.

Examples
--------
>>> import numpy as np
>>> from refshaper import Limits, track
>>> t = np.arange(0.0, 30.0, 0.01)
>>> res = track(Limits(v_max=5.0, accel_max=3.0, jerk_max=4.0), 2.0 * t, dt=0.01)   # a 2 m/s ramp
>>> bool(abs(res.x[-1, 0] - 2.0 * t[-1]) < 1e-6)                                     # no lag once settled
True
>>> float(np.abs(res.dddx).max()) <= 4.0
True
"""

from __future__ import annotations

import math
from types import ModuleType
from typing import Any, ClassVar, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..._validation import finite, positive_finite, sample_vector, signal_2d, vector
from ...errors import BoundsError, InputError
from ...contract import (Estimate, KernelEstimator, KernelStream, NanPolicy, as_samples, check_nan_policy, check_out,
                          forward_fill, intervals_of)
from ...contract.integrators import substeps
from ...limits import Limits
from ...contract.series import Series
from . import _tracker_kernel as _kernel
from ._tracker_layout import (ASD, FF, JERK, N_STATE, NFILT, NREJ, NRESET, VHI, VLO, WMIX, XA, XJ, XR, XSD, XV,
                              A, AMAX, JMAX, P, V)
from .angles import unwrap_near, wrap_angle
from .design import design
from .norm_filter import admissible_norm, start_margin_norm, stop_velocity_norm
from .follower import Follow
from .velocity_law import Law
from .predictor import NoiseStd, Predictor, runs_bank
from .safety_filter import admissible, start_margin, stop_velocity
from .limits_change import LimitsChange, check_schedule, run_scheduled
from .timed import TimedFaces
from . import _uncertainty_kernel
from .uncertainty import std_fields, wrap_mask

__all__ = ["TrackerStream", "Tracker", "TrackingGenerator", "track"]

_NDARRAY = np.ndarray  # the fast path's type test (a module global: one lookup less than np.ndarray)

class TrackingGenerator(KernelEstimator):
    """The tracking generator under the estimator contract (``name = "tracker"``).

    Parameters
    ----------
    limits : Limits
        The vehicle's velocity, acceleration and jerk limits (SI units).
    dt : float
        Nominal sample period, s (sets the largest integration step; intervals may vary).
    noise_std : float or "auto"
        Measurement noise std of the samples, m; ``"auto"`` estimates it online (``docs/tracker.md``).
    step : float, optional
        Largest integration step, s (default from :func:`design`).
    v0, a0 : array_like, optional
        Initial velocity and acceleration (default rest); refused when braking from them would break a limit.
    snap_intensity : float, optional
        The predictor's white-snap intensity ``q`` (m^2/s^7; default ``3e-3 J^3 / A``): lower is smoother and slower.
    bandwidth_ratio : float
        The tracker's bandwidth is at most this times its predictor's (default 1).
    order : int, optional
        The fading predictor's order, 4 (default; up to jerk) or 3 (up to acceleration); the bank's is 3
        (:func:`design`).
    predictor : {"bank", "fading", "adaptive"}
        ``"bank"``: Kalman filters that learn the target's agility and report the uncertainty (``x_std``,
        ``dx_std``, ``ddx_std`` on the Series: the output's); ``"fading"``: 0.2's predictor (no uncertainty);
        ``"adaptive"``: one Kalman filter whose agility is adapted (order 3 or 4, opt-in, Python only);
        default :data:`.predictor.PREDICTOR` (``docs/tracker.md``, 4).
    lag : float
        The declared lag, s (default 0): the output of sample ``k`` is the reference for ``t_k - lag``, following
        the bank's fixed-lag smoothed estimate (``docs/tracker.md``, section 4; needs the bank, at most
        ``NLAG = 64`` periods ``dt``); the limits hold as without it.
    follow : {"off", "estimate"}
        ``"estimate"`` (opt-in, needs the bank): the law follows the estimate made a trajectory (:mod:`.follower`).
    law : {"nested", "time_optimal"}
        ``"time_optimal"`` (opt-in, the bank): where the limits bind on noise, velocity followed time-optimally.
    """

    name = "tracker"
    kernel: ClassVar[ModuleType] = _kernel
    #: It takes timestamped samples (``measured_at``, :mod:`.timed`): the comparison feeds it their stamps.
    takes_stamps: ClassVar[bool] = True

    def __init__(self, limits: Limits, *, dt: float = 0.01, noise_std: NoiseStd = "auto", step: float | None = None,
                 v0: ArrayLike | None = None, a0: ArrayLike | None = None, snap_intensity: float | None = None,
                 bandwidth_ratio: float = 1.0, order: int | None = None, predictor: Predictor | None = None,
                 lag: float = 0.0, follow: Follow = "off", law: Law = "nested") -> None:
        self._kwargs: dict[str, Any] = dict(noise_std=noise_std, step=step, v0=v0, a0=a0, snap_intensity=snap_intensity,
                            bandwidth_ratio=bandwidth_ratio, order=order, predictor=predictor, lag=lag, follow=follow,
                            law=law)
        self.design = design(limits, dt, **{k: v for k, v in self._kwargs.items() if k not in ("v0", "a0")})
        self.limits = limits
        self.v0 = v0
        self.a0 = a0

    @classmethod
    def example(cls) -> TrackingGenerator:
        return cls(Limits(v_max=5.0, accel_max=3.0, jerk_max=4.0))

    def params(self) -> NDArray[np.float64]:
        return self.design.params()

    def timed_stream(self, *, sample_period: float | None = None) -> TrackerStream:
        """A :class:`Tracker` of this estimator's parameters for timestamped samples (``update(..., t=,
        measured_at=)``, :mod:`.timed`), the source's ``sample_period`` declared when known."""
        return TrackerStream(self.limits, dt=self.design.dt, sample_period=sample_period, **self._kwargs)

    def initial_state(self, first: NDArray[np.float64], x0: ArrayLike | None = None) -> NDArray[np.float64]:
        n = first.shape[0]
        v_lo, v_hi, acc, jerk = self.limits.per_axis(n)
        state = np.zeros((N_STATE, n))
        state[P] = first if x0 is None else vector("x0", x0, n)
        v0 = np.zeros(n) if self.v0 is None else vector("v0", self.v0, n)
        a0 = np.zeros(n) if self.a0 is None else vector("a0", self.a0, n)
        group = self._norm_group(n)
        if group:
            h = self.design.step
            k = group[0]
            if not admissible_norm(v0[group], a0[group], v_hi[k], acc[k], jerk[k], h):
                b = np.linalg.norm(stop_velocity_norm(v0[group], a0[group], jerk[k], h))
                na = float(np.linalg.norm(a0[group]))
                m = start_margin_norm(na, v_hi[k], jerk[k], h)
                raise BoundsError(
                    f"initial horizontal state (|v0| = {np.linalg.norm(v0[group]):g} m/s, |a0| = "
                    f"{na:g} m/s^2) cannot be kept within the norm limits: braking at jerk_max "
                    f"from it ends at a speed of {b:.17g} m/s, not at least {m:.2g} m/s (rounding) below v_max = "
                    f"{v_hi[k]:g}, or |a0| is above accel_max; start with a smaller |a0| or a slower v0")
        for j in range(n):
            if j in group:
                continue
            if not admissible(v0[j], a0[j], v_lo[j], v_hi[j], acc[j], jerk[j], self.design.step):
                h = self.design.step
                raise BoundsError(
                    f"initial state of axis {j} (v0 = {v0[j]:g} m/s, a0 = {a0[j]:g} m/s^2) cannot be kept within the "
                    f"limits: braking at jerk_max from it ends at {stop_velocity(v0[j], a0[j], jerk[j], h):.17g} m/s, "
                    f"not at least {start_margin(a0[j], v_lo[j], v_hi[j], jerk[j], h):.2g} m/s (rounding) inside "
                    f"[{v_lo[j]:g}, {v_hi[j]:g}], or |a0| is above accel_max; start with a smaller |a0| or a v0 further "
                    "from the limit")
        state[V] = v0
        state[A] = a0
        state[VLO], state[VHI], state[AMAX], state[JMAX] = v_lo, v_hi, acc, jerk
        return state

    def _norm_group(self, n_axes: int) -> list[int]:
        """The axes under the horizontal Euclidean norm (empty with per-axis limits)."""
        lim = self.limits
        return lim.horizontal_axes(n_axes) if lim.horizontal_norm == "euclid" else []

    def wrap_output(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """``x`` (..., n_axes) with the angle axes wrapped to ``(-pi, pi]``, in place (``docs/tracker.md``, 2.2)."""
        w = list(self.limits.wrap_axes)
        if w:
            x[..., w] = wrap_angle(x[..., w])
        return x

    def check_interval(self, interval: float) -> None:
        if not math.isfinite(interval) or interval <= 0.0:
            raise InputError(f"sample interval {interval!r} must be finite and > 0")
        substeps(interval, self.design.step)  # the kernel's sub-steps: refused beyond the budget

    def describe(self) -> dict:
        d = self.design
        return {"limits": self.limits.as_dict(), "dt": d.dt, "step": d.step, "bandwidth": d.bandwidth,
                "noise_std": d.noise_std, "snap_intensity": d.snap_intensity, "bandwidth_ratio": d.bandwidth_ratio,
                "order": d.order, "predictor": d.predictor, "lag": d.lag, "follow": d.follow, "law": d.law}

    def run(self, t: ArrayLike, signal: ArrayLike, *, nan_policy: NanPolicy = "raise") -> Series:
        if check_nan_policy(nan_policy) == "hold":
            a = np.asarray(signal, dtype=np.float64)
            signal, _ = forward_fill(a.reshape(len(a), -1))
        t, s = as_samples(t, signal)
        return self._run(t, s, intervals_of(t))

    def _run(self, t, s, intervals, x0=None, velocity=None, acceleration=None) -> Series:
        if velocity is not None and (self.design.lag > 0.0 or self.design.follow != "off"):
            raise InputError("lag and follow work on the predictor's estimate: they cannot be combined with a given "
                             "velocity feedforward (drop them, or the velocity)")
        state = self.initial_state(s[0], x0)
        t = t - self.design.lag if self.design.lag > 0.0 else t  # row k is the reference for t_k - lag
        out = np.empty((3, s.shape[0], s.shape[1]))
        jerk = np.empty_like(s)
        extra = None
        if velocity is None and runs_bank(self.design.predictor):
            extra = np.empty((len(_kernel.EXTRA_ROWS), s.shape[0], s.shape[1]))
            _kernel.run_with_std(state, intervals, s, self.params(), out, jerk, extra)
        elif velocity is None:
            _kernel.run_with_jerk(state, intervals, s, self.params(), out, jerk)
        else:
            path = s
            if self.limits.wrap_axes:  # a given path of angles: made continuous (each sample within pi of the last)
                path = s.copy()
                w = list(self.limits.wrap_axes)
                path[:, w] = np.unwrap(s[:, w], axis=0)
            p = self.params()
            p[FF] = 0.0
            _kernel.run_feedforward(state, intervals, path, velocity, acceleration, p, out, jerk)
        self.wrap_output(out[0])
        info = {**self.describe(), "filtered_steps": state[NFILT].tolist(),
                "rejected_samples": state[NREJ].tolist(), "reacquisitions": state[NRESET].tolist(),
                "feedforward": "estimated" if velocity is None else "given"}
        if extra is None:
            return Series(t=t, x=out[0], dx=out[1], ddx=out[2], method=self.name, info=info, dddx=jerk, input=s)
        return Series(t=t, x=out[0], dx=out[1], ddx=out[2], method=self.name, info=info, dddx=jerk, input=s,
                      **std_fields(out, extra, self.limits.wrap_axes, info))


def track(limits: Limits, signal: ArrayLike, dt: float, *, x0: ArrayLike | None = None, v0: ArrayLike | None = None,
          a0: ArrayLike | None = None, noise_std: NoiseStd = "auto", step: float | None = None,
          velocity: ArrayLike | None = None, acceleration: ArrayLike | None = None, nan_policy: NanPolicy = "raise",
          t0: float = 0.0, snap_intensity: float | None = None, bandwidth_ratio: float = 1.0,
          order: int | None = None, predictor: Predictor | None = None, lag: float = 0.0,
          limits_schedule: list[tuple[float, Limits]] | None = None, follow: Follow = "off", law: Law = "nested"
          ) -> Series:
    """Run the tracking generator over a signal sampled every ``dt``.

    Parameters
    ----------
    limits : Limits
        Velocity, acceleration and jerk limits, SI units.
    signal : array_like, shape (n_samples, n_axes) or (n_samples,)
        The target samples (a noisy stream of setpoints, or a timed polyline).
    dt : float
        Sample period, s.
    x0, v0, a0 : array_like, optional
        Initial position (default the first sample), velocity and acceleration (default rest).
    noise_std : float or "auto"
        Noise std of the samples (m), or online estimation (default).
    step : float, optional
        Largest integration step (default :func:`design`'s).
    velocity, acceleration : array_like, optional
        The target's own velocity (and acceleration) per sample, when known (a mission's planned speeds): then they
        are fed forward instead of the predictor's estimates.
    nan_policy : {"raise", "hold"}
        Non-finite samples: refuse, or hold each axis' last valid value.
    t0 : float
        Time of the first sample.
    snap_intensity : float, optional
        The predictor's white-snap intensity (default from the limits, :func:`design`).
    bandwidth_ratio : float
        The tracker's bandwidth is at most this times its predictor's (default 1).
    order : int, optional
        The fading predictor's order, 4 (default) or 3; the bank's is 3 (:func:`design`).
    predictor : {"bank", "fading", "adaptive"}
        The predictor after the start-up (default :data:`.predictor.PREDICTOR`, ``docs/tracker.md`` section 4).
    lag : float
        The declared lag, s (default 0, causal): a fixed-lag smoother, row ``k`` is the reference for
        ``t_k - lag`` (``Series.t`` says so), the limits kept as without it (needs the bank, at most 64 periods).
    limits_schedule : list of (float, Limits), optional
        Limits changed in flight: from each time ``t`` on (the interval ending at the first sample at or after it),
        those limits, as :meth:`Tracker.set_limits` between two updates (:mod:`.limits_change`; causal only).
    follow : {"off", "estimate"}
        ``"estimate"`` (opt-in, needs the bank): the law follows the estimate made a trajectory (:mod:`.follower`).
    law : {"nested", "time_optimal"}
        ``"time_optimal"`` (opt-in, the bank): where the limits bind on noise, velocity followed time-optimally.

    Returns
    -------
    Series
        ``x, dx, ddx, dddx`` of shape (n_samples, n_axes), row k at ``t0 + k dt``; ``dddx`` is the jerk applied over
        the interval that ends at the sample (piecewise constant). With the bank (and the predictor's feedforward):
        ``x_std, dx_std, ddx_std``, the standard deviations of the *output's* error (of ``x, dx, ddx`` as returned:
        ``sqrt((o - e)^2 + s^2)``, :mod:`.uncertainty`; the truth within +-2 of them about 95 % of the time,
        ``docs/tracker.md`` section 4), and in ``info`` the predictor's own estimate of the target
        (``"predictor_estimate"``: ``x, dx, ddx``), its own standard deviations (``"predictor_std"``) and the bank's
        bandwidth per sample (``"predictor_bandwidth"``, rad/s). With ``predictor="fading"``: None (no posterior).
    """
    dt = positive_finite("dt", dt)
    est = TrackingGenerator(limits, dt=dt, noise_std=noise_std, step=step, v0=v0, a0=a0,
                            snap_intensity=snap_intensity, bandwidth_ratio=bandwidth_ratio, order=order,
                            predictor=predictor, lag=lag, follow=follow, law=law)
    if check_nan_policy(nan_policy) == "hold":
        raw = np.asarray(signal, dtype=np.float64)
        signal, _ = forward_fill(raw.reshape(raw.shape[0], -1) if raw.ndim else raw)
    s = signal_2d("signal", signal)
    n = s.shape[0]
    t = finite("t0", t0) + dt * np.arange(n)
    intervals = np.full(n, dt)
    intervals[0] = 0.0
    if acceleration is not None and velocity is None:
        raise InputError("acceleration feedforward needs the velocity feedforward too")
    if limits_schedule is not None:
        if velocity is not None or est.design.lag > 0.0:
            raise InputError("limits_schedule needs the causal predictor's feedforward: drop velocity/acceleration "
                             "and lag")
        return run_scheduled(est, t, s, intervals, x0, check_schedule(limits_schedule, float(t[0])), step)
    vel = acc = None
    if velocity is not None:
        vel = signal_2d("velocity", velocity, n_axes=s.shape[1])
        acc = np.zeros_like(s) if acceleration is None else signal_2d("acceleration", acceleration, n_axes=s.shape[1])
        if vel.shape[0] != n or acc.shape[0] != n:
            raise InputError(f"velocity and acceleration need one row per sample ({n})")
    return est._run(t, s, intervals, x0, vel, acc)


class TrackerStream(TimedFaces, LimitsChange, KernelStream):
    """Streaming tracking generator: one :meth:`update` per sample, the kernel of :func:`track` (bitwise the same).

    ``update(sample, *, t=None, measured_at=None)`` returns ``(x, dx, ddx)`` at ``t``; :attr:`jerk` is the jerk just
    applied. Bad input, gaps and changes of ``dt``: the streaming rules of :class:`refshaper.estimator.KernelStream`.
    Late and low-rate samples (``measured_at``, :meth:`advance`, ``sample_period``, held samples): :mod:`.timed`;
    limits changed in flight (:meth:`set_limits`): :mod:`.limits_change`.

    Parameters
    ----------
    limits : Limits
    dt : float, optional
        Nominal sample period (required unless every update passes ``t``; sets the largest integration step,
        default 0.01 s then).
    x0 : array_like, optional
        Initial position (default: the first sample); its length, or the first sample's, sets the axes.
    n_axes : int, optional
        The number of axes the stream takes: a first sample (or ``x0``) of another length is refused at once.
        ``None`` (the default): the first sample's length sets it.
    v0, a0, noise_std, step, nan_policy, snap_intensity, bandwidth_ratio, order, predictor, lag, follow, law :
        As for :func:`track`; with ``lag`` each update returns the reference for the sample's time minus ``lag``.
    feedforward : {"estimate", "given"}
        ``"given"``: every update passes the target's ``velocity`` (and optionally ``acceleration``).
    sample_period : float, optional
        The period of the source's messages, s, when it is slower than the updates (a leader heard at 4 Hz,
        followed at 100 Hz): the predictor is designed for it, and a bitwise repeat of the last measurement is a
        held copy, not a stopped target (the rule: :mod:`.timed`). Every update then passes ``t``.

    Examples
    --------
    >>> from refshaper import Limits, Tracker
    >>> trk = Tracker(Limits(5.0, 3.0, 4.0), dt=0.01)
    >>> x, dx, ddx = trk.update([0.0, 1.0])
    >>> x.tolist(), dx.tolist()
    ([0.0, 1.0], [0.0, 0.0])
    >>> Tracker(Limits(5.0, 3.0, 4.0), dt=0.01, n_axes=3).update([0.0, 1.0])
    Traceback (most recent call last):
    ...
    refshaper.errors.InputError: sample has 2 values, expected 3 (one per axis)
    """

    def __init__(self, limits: Limits, *, dt: float | None = None, x0: ArrayLike | None = None,
                 v0: ArrayLike | None = None, a0: ArrayLike | None = None, noise_std: NoiseStd = "auto",
                 step: float | None = None, nan_policy: NanPolicy = "raise",
                 feedforward: Literal["estimate", "given"] = "estimate", snap_intensity: float | None = None,
                 bandwidth_ratio: float = 1.0, order: int | None = None,
                 predictor: Predictor | None = None, n_axes: int | None = None, lag: float = 0.0,
                 sample_period: float | None = None, follow: Follow = "off", law: Law = "nested") -> None:
        period = None if sample_period is None else positive_finite("sample_period", sample_period)
        nominal = period if period is not None else 0.01 if dt is None else dt
        est = TrackingGenerator(limits, dt=nominal, noise_std=noise_std, step=step, v0=v0, a0=a0,
                                snap_intensity=snap_intensity, bandwidth_ratio=bandwidth_ratio, order=order,
                                predictor=predictor, lag=lag, follow=follow, law=law)
        if feedforward not in ("estimate", "given"):
            raise InputError(f"feedforward must be 'estimate' or 'given', got {feedforward!r}")
        if period is not None and est.design.lag > 0.0:
            raise InputError("sample_period needs lag=0: the declared lag smooths samples taken at their own times")
        if feedforward == "given" and (est.design.lag > 0.0 or est.design.follow != "off"):
            raise InputError("lag and follow work on the predictor's estimate: they cannot be combined with "
                             "feedforward='given'")
        self.feedforward = feedforward
        preset = None
        if x0 is not None:
            x = sample_vector("x0", x0)
            preset = est.initial_state(vector("x0", x, x.size))
        super().__init__(est, dt=dt, nan_policy=nan_policy, state=preset, n_axes=n_axes)
        if feedforward == "given":
            self._p = self._p.copy()
            self._p[FF] = 0.0
        self.limits = limits
        self.design = est.design
        self._generator = est  # its wrap_output: the angle axes' outputs in (-pi, pi]
        self._timed_init(period)
        self._step_arg = step
        self._wrap_mask = wrap_mask(limits.wrap_axes)  # the angle axes of :attr:`std`

    @property
    def std(self) -> NDArray[np.float64] | None:
        """The standard deviations of the last output's error, rows ``x, dx, ddx`` of shape (3, n_axes): what a user
        gates on, for the values :meth:`update` returned (``sqrt((o - e)^2 + s^2)``, the output ``o``, the
        predictor's estimate ``e`` and its std ``s``: :mod:`.uncertainty`). None before the first sample, with
        ``predictor="fading"`` (no model of the target's motion: no posterior) or ``feedforward="given"``."""
        if self._state is None or not runs_bank(self.design.predictor) or self.feedforward == "given":
            return None
        res = np.empty((3, self._state.shape[1]))
        _uncertainty_kernel.state_std(self._state, self._wrap_mask, res)
        return res

    @property
    def predictor_std(self) -> NDArray[np.float64] | None:
        """The standard deviations of the predictor's own estimate of the target (its posterior, not the output's:
        :attr:`std`), rows ``x, dx, ddx`` of shape (3, n_axes); None as for :attr:`std`."""
        if self._state is None or not runs_bank(self.design.predictor) or self.feedforward == "given":
            return None
        return self._state[XSD:ASD + 1].copy()  # rows XSD, VSD, ASD (consecutive, _tracker_layout)

    @property
    def predictor_bandwidth(self) -> NDArray[np.float64] | None:
        """The bank's bandwidth ``exp(sum w_i log omega_i)`` per axis, rad/s (None as for :attr:`std`)."""
        if self._state is None or not runs_bank(self.design.predictor) or self.feedforward == "given":
            return None
        return self._state[WMIX].copy()

    @property
    def jerk(self) -> NDArray[np.float64] | None:
        """The jerk applied over the last interval, per axis (None before the first sample)."""
        return None if self._state is None else self._state[JERK].copy()

    def update(self, sample: ArrayLike, *legacy, t: float | None = None, velocity: ArrayLike | None = None,  # type: ignore[override]
               acceleration: ArrayLike | None = None, measured_at: float | None = None) -> Estimate:
        """Take the next sample (and, with ``feedforward="given"``, the target's velocity and acceleration);
        ``measured_at`` (<= ``t``): when it was measured (:mod:`.timed`)."""
        if measured_at is not None or self._timed:
            o = np.empty((3, self._axes_for(sample)))
            self._timed_update(sample, t, measured_at, o)
            self._generator.wrap_output(o[0])
            return Estimate(o[0], o[1], o[2])
        if self.feedforward == "given":
            o = self._update_given(sample, t, velocity, acceleration)
            return Estimate(o[0], o[1], o[2])
        if velocity is not None or acceleration is not None:
            raise InputError("this Tracker estimates the feedforward: build it with feedforward='given' to pass velocity")
        est = super().update(sample, *legacy, t=t)
        if self.limits.wrap_axes and est[0] is not None:
            return Estimate(self._generator.wrap_output(est[0]), est[1], est[2])  # x (n_axes,): a fresh array
        return est

    def update_into(self, sample: ArrayLike, out: NDArray[np.float64], *, t: float | None = None,  # type: ignore[override]
                    velocity: ArrayLike | None = None, acceleration: ArrayLike | None = None,
                    measured_at: float | None = None) -> None:
        """As :meth:`update`, writing ``x, dx, ddx`` into the rows of ``out`` ((3, n_axes) float64, C-contiguous)."""
        fast = self._fast
        if (fast is not None and t is None and measured_at is None and not self._timed
                and sample.__class__ is _NDARRAY and out.__class__ is _NDARRAY):
            # the nominal path of KernelStream.update_into, inlined (one kernel call; its typed signature and shape
            # check refuse anything else, which then takes the checked path below)
            try:
                ok = self._kernel.stream(fast[0], sample, out)
            except (TypeError, ValueError):
                ok = False
            if ok:
                self._n += 1
                if self.last_held:
                    self.last_held = False
                if self.limits.wrap_axes:
                    self._generator.wrap_output(out[0])
                return
        if measured_at is not None or self._timed:
            check_out(out, (3, self._axes_for(sample)))
            self._timed_update(sample, t, measured_at, out)
            self._generator.wrap_output(out[0])
            return
        if self.feedforward == "given":
            check_out(out, (3, self.n_axes or sample_vector("sample", sample).size))
            out[...] = self._update_given(sample, t, velocity, acceleration)
            return
        super().update_into(sample, out, t=t)
        if self.limits.wrap_axes:
            self._generator.wrap_output(out[0])

    def _update_given(self, sample, t, velocity, acceleration) -> NDArray[np.float64]:
        """One update with the given feedforward: the rows x, dx, ddx of its estimate, shape (3, n_axes)."""
        if velocity is None:
            raise InputError("feedforward='given': pass the target's velocity to every update")
        n = self.n_axes or sample_vector("sample", sample).size
        vel = vector("velocity", velocity, n)
        acc = np.zeros(n) if acceleration is None else vector("acceleration", acceleration, n)

        def prepare(state, y):  # the estimate of this sample: the sample itself and the given derivatives
            y = y.copy()
            for k in self.limits.wrap_axes:  # an angle: the branch nearest the last one (the kernel's rule)
                y[k] = unwrap_near(y[k], state[XR, k])
            state[XR], state[XV], state[XA], state[XJ] = y, vel, acc, 0.0

        out = np.empty((3, n))
        self._slow(sample, t, out, prepare=prepare)
        return self._generator.wrap_output(out)


#: The 0.2 name of :class:`TrackerStream` (a streaming face: the name now says so).
Tracker = TrackerStream
