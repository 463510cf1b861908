"""The tracker's timed faces: late samples (``measured_at``), the output between samples (``advance``), held samples.

A leader heard at 4 Hz, its messages 0.2 s old when they arrive, followed by a control loop at 100 Hz: the loop
calls :meth:`Tracker.update` with each message (``t`` the loop's time, ``measured_at`` the message's) and
:meth:`Tracker.advance` in between, or ``update`` on every tick with the message it last heard (a *held* sample).
The predictor is corrected at the measurement times only (the bank's members with their gains at the measurement
interval: :mod:`.rate`) and predicted to the loop's time; the law and the safety filter integrate the output at the loop's rate, so the limits hold at every step as always (kernel
:mod:`._timed_kernel`; the rules ``docs/tracker.md``, section 5). The face is Python only (the C core refuses it:
``docs/c.md``).

**Which update is a new measurement** (the rule for held samples):

* with ``measured_at``: a sample whose ``measured_at`` equals the previous one's is the same message (it must repeat
  its values); a later ``measured_at`` is a new measurement, whatever its values (a stopped leader still reports);
* without ``measured_at``, on a stream built with ``sample_period=T``: a sample bitwise equal to the last
  measurement is a held copy while less than ``HOLD_PERIODS T`` have passed since that measurement; after that it
  is taken as a new measurement at its own time (the source stopped, and keeps saying so), and the clock restarts;
* otherwise every update is a measurement at its ``t`` (the default, bitwise the tracker of before).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..._kernels import contract
from ..._validation import MAX_INTERVAL, MIN_INTERVAL, finite, sample_vector
from ...contract import integrators
from ...contract.nan_policy import check_finite, fill_nonfinite
from ...errors import InputError
from . import _timed_kernel, rate
from ._tracker_layout import HELD, JERK, XJ, XR

__all__ = ["TimedFaces", "HOLD_PERIODS", "run_stamped", "stamp_period"]

#: A bitwise repeat of the last measurement is a held copy for this many declared sample periods.
HOLD_PERIODS = 2.0


class TimedFaces:
    """The timed faces of :class:`refshaper.Tracker` (mixed into it): ``update(..., measured_at=)``, :meth:`advance`."""

    _state: NDArray[np.float64] | None
    _buf: NDArray[np.float64] | None
    _t: float | None
    _n: int
    sample_period: float | None
    last_held: bool
    held_count: int
    feedforward: str
    nan_policy: str
    design: Any
    _generator: Any  # the TrackingGenerator (its wrap_output)

    if TYPE_CHECKING:  # provided by refshaper.contract.KernelStream (the class this is mixed into)
        @property
        def n_axes(self) -> int | None: ...

        def _check(self, interval: float, *, what: str | None = None) -> None: ...

        def _slow(self, sample, t, out, prepare=None) -> None: ...

    def _timed_init(self, sample_period: float | None) -> None:
        self.sample_period = sample_period
        self._timed = sample_period is not None  # once True, every update takes the timed path
        self._own: NDArray[np.float64] | None = None  # the predictor's estimate at its last measurement time
        self._t_meas: float | None = None  # the last measurement time
        self._last_meas: NDArray[np.float64] | None = None  # the last measured sample (after the NaN policy)
        #: Whether the last update was a new measurement (False: a held copy, or an advance).
        self.last_measured = False
        self._obs: NDArray[np.float64] | None = None  # the checking path's step observer (tests), else None

    @property
    def measured_at(self) -> float | None:
        """The time of the last measurement the predictor took (None before the first timed update)."""
        return self._t_meas

    def _p_live(self) -> NDArray[np.float64]:
        """The parameter vector the kernel reads (the packed buffer's), with the bank's members at the measurement
        interval (:func:`.rate.at_measurement_interval`, docs/tracker.md s.4)."""
        assert self._buf is not None
        n_p = int(self._buf[contract.BUF_NP])
        p = self._buf[contract.BUF_P:contract.BUF_P + n_p]
        rate.at_measurement_interval(p, self.design.dt)
        return p

    def _timed_update(self, sample, t, measured_at, out: NDArray[np.float64]) -> None:
        if self.feedforward == "given":
            raise InputError("measured_at, advance and sample_period need feedforward='estimate' (the predictor's)")
        if self.design.lag > 0.0:
            raise InputError("measured_at, advance and sample_period need lag=0: the declared lag smooths samples "
                             "taken at their own times")
        if t is None:
            raise InputError("a timed update (measured_at, sample_period or after advance) needs its time t: pass t "
                             "to every update")
        t = finite("sample time t", t)
        if self._n > 0 and self._t is None:
            raise InputError("this Tracker stream was started without sample times: measured_at and advance need t "
                             "on every update, from the first")
        s = sample_vector("sample", sample, self.n_axes)
        m = t if measured_at is None else finite("measured_at", measured_at)
        if m > t:
            raise InputError(f"measured_at = {m!r} is later than t = {t!r}: a sample is measured before it is used")
        ok = bool(np.all(np.isfinite(s)))
        if not ok:
            check_finite(s, self._n, self.nan_policy)
        interval = integrators.elapsed(t, self._t, self._n, None, what="Tracker stream")
        if interval is not None:
            self._check(interval)
        new = True
        if self._n > 0:
            self._engage()
            assert self._t_meas is not None and self._last_meas is not None and self._state is not None
            if not ok:
                s = s.copy()
                fill_nonfinite(s, self._state[HELD])
            if measured_at is not None:
                if m < self._t_meas:
                    raise InputError(f"measured_at = {m!r} is earlier than the previous sample's ({self._t_meas!r}): "
                                     "pass samples in the order they were measured")
                if m == self._t_meas:
                    if not np.array_equal(s, self._last_meas):
                        raise InputError(f"this sample has the previous one's measured_at ({m!r}) but other values: "
                                         "a new measurement needs a later measured_at")
                    new = False
                elif m - self._t_meas < MIN_INTERVAL:
                    raise InputError(f"measured_at = {m!r} is {m - self._t_meas:g} s after the previous one: less than "
                                     f"{MIN_INTERVAL:g} s, drop the repeated sample")
            elif self.sample_period is not None and np.array_equal(s, self._last_meas):
                new = t - self._t_meas >= HOLD_PERIODS * self.sample_period  # a held copy, or a source that stopped
            if new and m - self._t_meas > MAX_INTERVAL:
                raise InputError(f"measured_at = {m!r} is more than {MAX_INTERVAL:g} s after the previous one: start "
                                 "a new stream")
        # accepted: from here on the state changes
        self._timed = True
        self.last_held = not ok
        if not ok:
            self.held_count += 1
        if self._n == 0:
            self._slow(s, t, out)  # the first sample: the kernel's init, as any stream starts
            assert self._state is not None
            self._own = self._state[XR:XJ + 1].copy()
        else:
            assert self._state is not None and self._own is not None and self._t_meas is not None
            dt_meas = m - self._t_meas if new else 0.0
            lead = t - (m if new else self._t_meas)
            _timed_kernel.timed_step(self._state, s, dt_meas, lead, float(interval or 0.0), self._p_live(),
                                     self._own,
                                     self._obs)
            contract.emit(out, self._state)
            self._t = t
            self._n += 1
        if new:
            self._t_meas = m
            self._last_meas = s.copy()
        self.last_measured = new

    def _engage(self) -> None:
        """The first timed call on a started stream: the predictor's estimate is that of the last sample's time."""
        if not self._timed:
            assert self._state is not None
            self._own = self._state[XR:XJ + 1].copy()
            self._t_meas = self._t
            self._last_meas = self._state[HELD].copy()

    def advance(self, t: float):
        """The output at the later time ``t`` without a new sample: the predictor's estimate predicted to ``t``, the
        law and the safety filter integrated up to it (the limits hold as at every update).

        Returns ``(x, dx, ddx)`` as :meth:`update`. Needs a timed stream (``t`` on every update) and a ``t`` not
        before the last update; an ``advance`` to the last update's time returns its output again."""
        from ...contract.series import Estimate

        if self._n == 0 or self._state is None:
            raise InputError("advance needs a first sample: call update(sample, t=...) first")
        if self._t is None:
            raise InputError("advance needs a timed stream: pass t to every update, from the first")
        if self.feedforward == "given":
            raise InputError("advance needs feedforward='estimate': with the target's velocity given, call update")
        if self.design.lag > 0.0:
            raise InputError("advance needs lag=0: the declared lag smooths samples taken at their own times")
        t = finite("advance time t", t)
        if t < self._t:
            raise InputError(f"advance to t = {t!r} goes back before the last update (t = {self._t!r}): times only "
                             "move forward")
        out = np.empty((3, self._state.shape[1]))
        interval = t - self._t
        if interval > 0.0:
            if interval < MIN_INTERVAL or interval > MAX_INTERVAL:
                raise InputError(f"advance to t = {t!r} is {interval:g} s after the last update, outside the "
                                 f"[{MIN_INTERVAL:g}, {MAX_INTERVAL:g}] s a stream integrates")
            self._check(interval)
            self._engage()
            self._timed = True
            assert self._own is not None and self._t_meas is not None
            _timed_kernel.timed_step(self._state, self._state[0], 0.0, t - self._t_meas, interval, self._p_live(),
                                     self._own, self._obs)
            self._t = t
        self.last_measured = False
        contract.emit(out, self._state)
        self._generator.wrap_output(out[0])  # the angle axes in (-pi, pi] (docs/tracker.md, 2.2)
        return Estimate(out[0], out[1], out[2])


def stamp_period(stamps) -> float | None:
    """The source's message period from the samples' stamps: the median interval between distinct stamps."""
    u = np.unique(np.asarray(stamps, dtype=np.float64))
    return float(np.median(np.diff(u))) if u.size > 1 else None


def run_stamped(est, t, signal, stamps):
    """``est`` (a :class:`.tracker.TrackingGenerator`) over samples measured at ``stamps`` and used at ``t`` (held
    between messages): its :meth:`~.tracker.TrackingGenerator.timed_stream`, one update per sample with
    ``measured_at``. Returns the :class:`~refshaper.contract.series.Series` at ``t``."""
    from ...contract.series import Series

    t = np.asarray(t, dtype=np.float64)
    s = np.asarray(signal, dtype=np.float64).reshape(len(t), -1)
    trk = est.timed_stream(sample_period=stamp_period(stamps))
    out = np.empty((s.shape[0], 3, s.shape[1]))
    jerk = np.empty_like(s)
    for k in range(s.shape[0]):
        trk.update_into(s[k], out[k], t=float(t[k]), measured_at=float(stamps[k]))
        jerk[k] = trk._state[JERK] if trk._state is not None else 0.0
    return Series(t=t, x=out[:, 0], dx=out[:, 1], ddx=out[:, 2], method=est.name, info={**est.describe(), "stamped": True},
                  dddx=jerk, input=s)

