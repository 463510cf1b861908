"""Ruckig run online: each cycle, the current reference sample is the target position.

Source: L. Berscheid and T. Kroeger, "Jerk-limited real-time trajectory generation with arbitrary
target states", Robotics: Science and Systems XVII, 2021, and its ``ruckig`` Python package (an
optional extra: ``pip install "refshaper[compare]"``; imported only when this baseline is built).

Each sample ``s_k`` at ``t_k``: the current kinematic state is the one Ruckig output at the previous cycle, the
target is ``(position, velocity, acceleration) = (s_k, v_k, a_k)`` and Ruckig, with the velocity bounds
``[V_lo, V]``, acceleration and jerk limits of each axis (one value for every axis, or one per axis), computes the
time-optimal jerk-limited trajectory to it and advances it by ``dt = t_k - t_{k-1}``; that new state is the
estimate at ``t_k``. The target's own derivatives are unknown online; two choices:

* ``target="rest"``: ``v_k = a_k = 0`` (Ruckig stops at every sample and goes again: it lags a moving target);
* ``target="estimated"``: ``v_k`` is the backward difference of the samples passed through a first-order low-pass
  filter of time constant ``ff_time_constant`` (exact discretisation, ``alpha = 1 - exp(-dt / T)``), ``a_k`` the
  backward difference of that estimate through the same filter; both clipped to 99 % of the limits (``v_k`` to
  ``[0.99 V_lo, 0.99 V]`` when the velocity bound is asymmetric), and ``a_k`` further toward the limit it heads
  for, to ``sqrt(2 J (0.99 V - v_k))`` when ``v_k > 0`` and to ``sqrt(2 J (v_k - 0.99 V_lo))`` when ``v_k < 0``
  (``V_lo = -V`` by default), so that the target state is one Ruckig accepts; a cycle whose target state Ruckig
  still refuses aims at the target at rest (``fallbacks`` counts them).

Axes are not synchronised (``Synchronization.No``), like the per-axis l-inf limits of the paper. The first sample sets the
state ``(s_0, 0, 0)``.

Ruckig is a trajectory *generator*, not an estimator: by construction its output never exceeds the
limits, but chasing a stationary target every cycle makes it lag and, on noisy input, switch its
jerk at every sample.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..._optional import MissingDependencyError, import_optional
from ..._validation import axis_limit, axis_limits_length, limit_per_axis, positive_finite, sample_vector
from ...errors import InputError
from ...contract import Estimate, Estimator, Stream, check_finite, legacy_order
from ...contract.integrators import elapsed

__all__ = ["RuckigOnline", "MissingDependencyError", "import_ruckig"]


def import_ruckig():
    """Import the optional ``ruckig`` package, or raise a one-line :class:`MissingDependencyError`."""
    return import_optional("ruckig", extra="compare")


class _RuckigStream(Stream):
    """Ruckig's stream, under the streaming rules of :class:`refshaper.contract.KernelStream` (a refused update
    changes nothing; non-finite samples are refused: wrap the estimator in :class:`refshaper.NanHold` to hold them).
    A target Ruckig cannot plan for (beyond its numerical range: a trajectory of more than about 7e3 s, say) is
    refused with an :class:`~refshaper.errors.InputError`."""

    def __init__(self, owner: RuckigOnline, dt: float | None) -> None:
        self._owner = owner
        self._rk = import_ruckig()
        # ruckig's Ruckig, InputParameter and OutputParameter (no type information), made on the second sample
        self._otg: Any = None
        self._inp: Any = None
        self._out: Any = None
        self._dt = None if dt is None else positive_finite("dt", dt)
        self._t: float | None = None
        self._seen = 0
        self._n = 0
        self._prev: np.ndarray | None = None
        #: Cycles whose estimated target state Ruckig refused (they aimed at the target at rest instead).
        self.fallbacks = 0
        self._v_est: np.ndarray | None = None
        self._a_est: np.ndarray | None = None
        #: ``(v_lo, v_hi, a_max, j_max)`` per axis, set on the first sample.
        self._limits: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None

    def _targets(self, y: np.ndarray, dt: float) -> tuple[list, list]:
        """Target velocity and acceleration: zero, or estimated online from the samples (module docstring)."""
        o = self._owner
        if o.target == "rest":
            return [0.0] * y.size, [0.0] * y.size
        alpha = 1.0 - math.exp(-dt / o.ff_time_constant)
        raw_v = (y - self._prev) / dt
        v_old = self._v_est
        self._v_est = self._v_est + alpha * (raw_v - self._v_est)
        self._a_est = self._a_est + alpha * ((self._v_est - v_old) / dt - self._a_est)
        assert self._limits is not None  # set by the first sample, before any target or set-up
        v_lo, v_hi, a_max, j_max = self._limits
        v = np.clip(self._v_est, 0.99 * v_lo, 0.99 * v_hi)
        # a target state Ruckig accepts: within the acceleration limit, and braking from it at the jerk limit stays
        # within the velocity bound it heads for (v + a^2 / 2J <= v_hi when v > 0, v - a^2 / 2J >= v_lo when v < 0)
        room_up = np.sqrt(np.maximum(2.0 * j_max * (0.99 * v_hi - v), 0.0))
        room_down = np.sqrt(np.maximum(2.0 * j_max * (v - 0.99 * v_lo), 0.0))
        a = np.clip(self._a_est, -np.minimum(0.99 * a_max, np.where(v < 0, room_down, np.inf)),
                    np.minimum(0.99 * a_max, np.where(v > 0, room_up, np.inf)))
        return v.tolist(), a.tolist()

    @property
    def dt(self) -> float | None:
        """Nominal sample period of untimed updates, s; assign it to change the period from the next update on."""
        return self._dt

    @dt.setter
    def dt(self, value: float) -> None:
        self._dt = positive_finite("dt", value)

    def _setup(self, n: int, dt: float) -> None:
        rk = self._rk
        assert self._limits is not None  # set by the first sample, before any target or set-up
        v_lo, v_hi, a_max, j_max = self._limits
        self._otg = rk.Ruckig(n, dt)
        inp = rk.InputParameter(n)
        inp.max_velocity = v_hi.tolist()
        inp.min_velocity = v_lo.tolist()
        inp.max_acceleration = a_max.tolist()
        inp.max_jerk = j_max.tolist()
        inp.target_velocity = [0.0] * n
        inp.target_acceleration = [0.0] * n
        inp.synchronization = rk.Synchronization.No
        self._inp = inp
        self._out = rk.OutputParameter(n)

    def update(self, sample, *legacy, t: float | None = None) -> Estimate:
        if legacy:
            sample, t = legacy_order(sample, legacy, t)
        y = sample_vector("sample", sample, self._n or None)
        check_finite(y, self._seen, "raise", hint="wrap the estimator in refshaper.NanHold")
        interval = elapsed(t, self._t, self._seen, self._dt, what="ruckig stream")
        if self._n == 0:
            self._limits = self._owner.per_axis(y.size)  # refuses a signal the per-axis limits do not fit
            self._n = y.size
            self._pos, self._vel, self._acc = y.copy(), np.zeros(y.size), np.zeros(y.size)
            self._v_est, self._a_est = np.zeros(y.size), np.zeros(y.size)
        else:
            dt = interval
            assert dt is not None  # elapsed() gives an interval from the second sample on
            if self._otg is None:
                self._setup(self._n, dt)
            elif abs(self._otg.delta_time - dt) > 1e-12 * dt:
                self._otg.delta_time = dt
            inp, out = self._inp, self._out
            inp.current_position = self._pos.tolist()
            inp.current_velocity = self._vel.tolist()
            inp.current_acceleration = self._acc.tolist()
            inp.target_position = y.tolist()
            kept = (self._v_est, self._a_est, self.fallbacks)  # a refused update changes nothing
            inp.target_velocity, inp.target_acceleration = self._targets(y, dt)
            failure = (getattr(self._rk, "RuckigError", RuntimeError), ValueError)  # ValueError: a code its enum lacks
            try:
                try:
                    result = self._otg.update(inp, out)
                except self._rk.RuckigError:
                    if self._owner.target == "rest":
                        raise
                    # Ruckig refuses an estimated target state it cannot reach within the limits: this cycle aims at
                    # the target at rest instead (counted in fallbacks)
                    self.fallbacks += 1
                    inp.target_velocity, inp.target_acceleration = [0.0] * y.size, [0.0] * y.size
                    result = self._otg.update(inp, out)
                ok = result in (self._rk.Result.Working, self._rk.Result.Finished)
            except failure as exc:
                result, ok = f"{type(exc).__name__}: {str(exc).strip().splitlines()[0][:80]}", False
            if not ok:
                self._v_est, self._a_est, self.fallbacks = kept
                raise InputError(f"ruckig cannot plan to sample {self._seen} ({result}): the target is beyond its "
                                 f"numerical range for these limits (|target - position| = "
                                 f"{float(np.abs(y - self._pos).max()):.3g})")
            self._pos = np.array(out.new_position)
            self._vel = np.array(out.new_velocity)
            self._acc = np.array(out.new_acceleration)
        if t is not None:
            self._t = float(t)
        self._seen += 1
        self._prev = y
        return Estimate(self._pos.copy(), self._vel.copy(), self._acc.copy())


class RuckigOnline(Estimator):
    """Ruckig as an online reference shaper (see the module docstring).

    Parameters
    ----------
    v_max, a_max, j_max : float or sequence of float
        Velocity, acceleration and jerk limits: one value for every axis, or one value per axis (Ruckig's
        ``max_velocity``, ``max_acceleration``, ``max_jerk``).
    target : {"rest", "estimated"}
        The target velocity and acceleration of every cycle (module docstring).
    ff_time_constant : float
        Time constant of the estimate's low-pass filters, s (``target="estimated"``).
    v_min : float or sequence of float, optional
        Lower velocity bound (< 0), one value or one per axis (Ruckig's ``min_velocity``), for an asymmetric bound
        (a climb faster than the descent, say); default ``-v_max``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 5.0, 0.01)
    >>> est = RuckigOnline(v_max=2.0, a_max=4.0, j_max=20.0).run(t, np.where(t > 0, 1.0, 0.0))
    >>> round(float(est.x[-1, 0]), 9), float(abs(est.dx).max()) <= 2.0
    (1.0, True)

    A descent limited to 1.5 m/s on the third axis (and a climb to 3 m/s):

    >>> rk = RuckigOnline(v_max=(12.0, 12.0, 3.0), v_min=(-12.0, -12.0, -1.5), a_max=3.0, j_max=4.0)
    >>> down = rk.run(t, np.column_stack([0 * t, 0 * t, -4.0 * t]))
    >>> bool(down.dx[:, 2].min() >= -1.5)
    True
    """

    name = "ruckig"

    def __init__(self, *, v_max: float | tuple[float, ...], a_max: float | tuple[float, ...],
                 j_max: float | tuple[float, ...], target: str = "rest", ff_time_constant: float = 0.1,
                 v_min: float | tuple[float, ...] | None = None) -> None:
        import_ruckig()
        self.v_max = axis_limit("v_max", v_max)
        self.a_max = axis_limit("a_max", a_max)
        self.j_max = axis_limit("j_max", j_max)
        self.v_min = None if v_min is None else axis_limit("v_min", v_min, negative=True)
        #: Number of axes the limits are given for (None: the same limits on any number of axes).
        self.n_axes = axis_limits_length(v_max=self.v_max, a_max=self.a_max, j_max=self.j_max, v_min=self.v_min)
        if target not in ("rest", "estimated"):
            raise InputError(f"target must be 'rest' or 'estimated', got {target!r}")
        self.target = target
        self.ff_time_constant = positive_finite("ff_time_constant", ff_time_constant)

    @classmethod
    def example(cls) -> RuckigOnline:
        return cls(v_max=5.0, a_max=3.0, j_max=4.0)

    def stream(self, *, dt: float | None = None) -> Stream:
        return _RuckigStream(self, dt)

    def per_axis(self, n_axes: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(v_lo, v_hi, a_max, j_max)`` for a signal with ``n_axes`` axes, one float64 value per axis.

        Raises :class:`~refshaper.errors.InputError` when a limit given per axis has another number of values.
        """
        v_hi = limit_per_axis("v_max", self.v_max, n_axes)
        v_lo = -v_hi if self.v_min is None else limit_per_axis("v_min", self.v_min, n_axes)
        return v_lo, v_hi, limit_per_axis("a_max", self.a_max, n_axes), limit_per_axis("j_max", self.j_max, n_axes)

    def describe(self) -> dict:
        d = {"v_max": self.v_max, "a_max": self.a_max, "j_max": self.j_max, "target": self.target}
        if self.v_min is not None:
            d["v_min"] = self.v_min
        if self.target == "estimated":
            d["ff_time_constant"] = self.ff_time_constant
        return d
