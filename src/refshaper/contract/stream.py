"""The streaming face of the estimator contract: :class:`Stream`, and :class:`KernelStream`, the one streaming
face of every compiled method (its rules: bad input, the NaN policy, times, gaps, ``dt`` changes).

A stream takes one sample per :meth:`Stream.update`, in time order, and returns the :class:`Estimate` at that
sample; :meth:`Stream.update_into` writes the same into a caller's ``(3, n_axes)`` array with no allocation. The
batch face and the estimator itself are :mod:`.estimator`.
"""

from __future__ import annotations

import math
import warnings
from abc import ABC, abstractmethod
from types import ModuleType
from typing import TYPE_CHECKING, Any, ClassVar, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import integrators
from .._kernels import contract
from .._validation import axis_count, positive_finite, sample_vector
from ..errors import InputError
from .nan_policy import NanPolicy, check_finite, check_nan_policy, fill_nonfinite
from .series import Estimate

__all__ = ["Stream", "KernelStream", "KernelMethod", "check_out"]

_tuple_new = tuple.__new__  # builds an Estimate without its Python-level __new__ (0.1 us less per update)


class KernelMethod(Protocol):
    """What a :class:`KernelStream` reads of its method (a :class:`refshaper.contract.estimator.KernelEstimator`)."""

    kernel: ClassVar[ModuleType]
    outputs: tuple[bool, bool, bool]

    def params(self) -> NDArray[np.float64]: ...

    def initial_state(self, first: NDArray[np.float64]) -> NDArray[np.float64]: ...

    def check_interval(self, interval: float) -> None: ...


def legacy_order(first, legacy: tuple, t):
    """Arguments of the 0.1 call ``update(t, sample)``: warn, return ``(sample, t)``."""
    if len(legacy) != 1 or t is not None:
        raise TypeError("update takes (sample, *, t=None)")
    warnings.warn("Stream.update(t, sample) is deprecated since 0.2.0: call update(sample, t=t)", DeprecationWarning,
                  stacklevel=3)
    return legacy[0], first


def check_out(out, shape: tuple[int, int]) -> None:
    """Refuse an ``update_into`` output that is not a C-contiguous float64 array of ``shape``."""
    if not (isinstance(out, np.ndarray) and out.shape == shape and out.dtype == np.float64
            and out.flags.c_contiguous and out.flags.writeable):
        got = (f"{type(out).__name__}" if not isinstance(out, np.ndarray)
               else f"{out.dtype} array of shape {out.shape}{'' if out.flags.c_contiguous else ', not C-contiguous'}")
        raise InputError(f"out must be a writeable, C-contiguous float64 array of shape {shape} "
                         f"(rows x, dx, ddx), got {got}")


class Stream(ABC):
    """Streaming face of an estimator: one :meth:`update` per sample, in time order.

    Every stream follows the streaming rules stated on :class:`KernelStream` (refusals that change nothing, the
    NaN policy, times, gaps, ``dt`` changes).
    """

    if TYPE_CHECKING:  # every stream of the package has this property (declared for the type checker only)
        @property
        def dt(self) -> float | None:
            """Nominal sample period of untimed updates, s (None: not given); assign it to change the period."""

        @dt.setter
        def dt(self, value: float) -> None: ...

    @abstractmethod
    def update(self, sample: ArrayLike, *legacy, t: float | None = None) -> Estimate:
        """Take the next sample (at time ``t``, or one nominal period after the previous) and return estimates there."""

    def update_into(self, sample: ArrayLike, out: NDArray[np.float64], *, t: float | None = None) -> None:
        """As :meth:`update`, writing ``x, dx, ddx`` into the rows of ``out`` (3, n_axes); NaN where there is none."""
        e = self.update(sample, t=t)
        first = next(v for v in e if v is not None)
        check_out(out, (3, first.size))
        for i, v in enumerate(e):
            out[i] = math.nan if v is None else v


class KernelStream(Stream):
    """Streaming face of a :class:`KernelEstimator`: the state lives in one packed buffer (:mod:`._kernels.contract`).

    The streaming rules, the same for every method of the registry (:mod:`refshaper.methods`; the wrappers of
    :mod:`refshaper.contract.wrappers` and Ruckig's stream follow them too), tested over all of them in
    ``tests/test_streaming_rules.py``:

    * **A refused update changes nothing.** Every refusal below is an :class:`~refshaper.errors.InputError` (a
      :class:`~refshaper.errors.StabilityError` for an unstable step) raised before the state is touched: the
      stream continues as if the update had not been made.
    * **Shapes.** A sample is one real number per axis: a 1-D sequence or array of ints or floats of the stream's
      length (a scalar for one axis). A wrong length, a 2-D array (even ``(1, n_axes)``), an empty sample, text,
      ``None``, booleans, complex numbers or a ragged sequence are refused.
    * **Non-finite values** (NaN, +-inf): refused under ``nan_policy="raise"``; under ``"hold"`` each such axis
      takes its last valid value (flagged in :attr:`last_held`, counted in :attr:`held_count`), exactly as if that
      value had been fed. The first sample must be finite under either policy (there is nothing to hold).
    * **Times.** ``t`` must be finite and later than the previous one by at least 1 ns and at most 1e9 s
      (:data:`refshaper._validation.MIN_INTERVAL`, ``MAX_INTERVAL``): a repeated, decreasing or too close ``t`` is
      refused. A stream started with ``t`` needs it on every update, one started without on none; an untimed
      update needs the stream's ``dt``.
    * **Gaps.** A long interval (an hour, say) is integrated like any other: the method's own dynamics over it,
      the input held as the method holds it (the generators end at rest on the held input, within their limits).
      Methods that integrate split an interval into sub-steps; one that needs more than
      :data:`refshaper.contract.integrators.MAX_SUBSTEPS` (1e7, a second or two of computing) is refused, naming the
      interval: for the Euler generator at its default 1e-4 s step that is an interval longer than 1000 s, so an
      hour's gap is refused and the stream should be started again at the new sample (or built with
      ``method="rk4"``, whose 1e-3 s step integrates 1e4 s).
    * **dt changes.** Timed updates integrate each interval as given, whatever its length. For untimed updates,
      assigning :attr:`dt` changes the nominal period from the next update on; it is validated like the
      constructor's (positive, finite, a stable step within the sub-step budget).
    * **Outputs** are finite for every accepted input: samples of any finite magnitude (1e300 included) and any
      accepted interval.
    """

    def __init__(self, owner: KernelMethod, *, dt: float | None = None, nan_policy: NanPolicy = "raise",
                 state: NDArray[np.float64] | None = None, n_axes: int | None = None) -> None:
        self._owner = owner
        self._declared = None if n_axes is None else axis_count("n_axes", n_axes)
        if state is not None and self._declared is not None and state.shape[1] != self._declared:
            raise InputError(f"the initial state has {state.shape[1]} axes, but n_axes = {self._declared}: give x0 "
                             f"with {self._declared} values, or n_axes = {state.shape[1]}")
        self._kernel = owner.kernel
        contract.lock_stream(self._kernel.stream)  # typed: the fast paths below call it without checks
        self._dt = None if dt is None else positive_finite("dt", dt)
        self.nan_policy = check_nan_policy(nan_policy)
        self._p = owner.params()
        self._outputs = owner.outputs
        self._preset = state
        self._buf: NDArray[np.float64] | None = None
        self._state: NDArray[np.float64] | None = None
        self._t: float | None = None
        self._n = 0
        self._checked = 0.0  # longest interval checked by owner.check_interval
        #: (buffer, sample shape, output shape) once the fast path is open (dt given, first sample taken).
        self._fast: tuple | None = None
        #: Whether the last update held an axis because its sample was not finite.
        self.last_held = False
        #: Number of updates in which at least one axis was held.
        self.held_count = 0
        if self._dt is not None:
            self._check(self._dt)

    @property
    def dt(self) -> float | None:
        """Nominal sample period of untimed updates, s; assign it to change the period from the next update on."""
        return self._dt

    @dt.setter
    def dt(self, value: float) -> None:
        dt = positive_finite("dt", value)
        self._check(dt, what=f"dt = {dt:g} s")
        self._dt = dt
        if self._buf is not None and self._t is None:  # untimed: the kernel reads the period from the buffer
            self._buf[contract.BUF_DT] = dt

    @property
    def n_axes(self) -> int | None:
        """The number of axes: declared (``n_axes``), or set by the initial state or the first sample (else None)."""
        if self._state is not None:
            return int(self._state.shape[1])
        return self._declared if self._preset is None else int(self._preset.shape[1])

    def _check(self, interval: float, *, what: str | None = None) -> None:
        """Refuse an interval the method cannot integrate (``what``: the assignment of ``dt`` it comes from)."""
        if interval > self._checked:
            try:
                self._owner.check_interval(interval)
            except InputError as exc:  # the sub-step budget: say what to do with a stream
                if what is not None:
                    raise InputError(f"{what}: {exc}") from None
                if self._n == 0:
                    raise
                raise InputError(f"sample {self._n} comes {interval:g} s after the previous one: {exc}; after a gap "
                                 "this long start a new stream at the new sample") from None
            self._checked = interval

    def _estimate(self, o: NDArray[np.float64]) -> Estimate:
        if self._outputs == (True, True, True):
            return _tuple_new(Estimate, (o[0], o[1], o[2]))
        return Estimate(*(o[i] if self._outputs[i] else None for i in range(3)))

    def update(self, sample: ArrayLike, *legacy, t: float | None = None) -> Estimate:
        """Take the next sample and return the estimates at its time (see the class docstring for bad input)."""
        if legacy:
            sample, t = legacy_order(sample, legacy, t)
        fast = self._fast
        if fast is not None and t is None:
            # fast path: a float sample of the right shape at the nominal period, one kernel call (the kernel's
            # typed signature and shape check refuse anything else, which then takes the checked path; text is not
            # parsed as numbers)
            try:
                s: NDArray[Any] | None
                if sample.__class__ is np.ndarray and sample.dtype == np.float64:
                    s = sample
                else:
                    s = np.asarray(sample)
                    s = s.astype(np.float64) if s.dtype.kind in "iuf" else None
                o = np.empty(fast[2])
                ok = self._kernel.stream(fast[0], s, o)
            except (TypeError, ValueError):
                ok = False
            if ok:
                self._n += 1
                if self.last_held:
                    self.last_held = False
                return self._estimate(o)
        o = np.empty((3, self._axes_for(sample)))
        self._slow(sample, t, o)
        return self._estimate(o)

    def update_into(self, sample: ArrayLike, out: NDArray[np.float64], *, t: float | None = None) -> None:
        """As :meth:`update`, writing ``x, dx, ddx`` into the rows of ``out`` ((3, n_axes) float64, C-contiguous).

        Allocates nothing on the nominal path (an ndarray sample, no ``t``). Rows the method does not estimate
        keep whatever the kernel leaves there (NaN for the filters).
        """
        fast = self._fast
        if fast is not None and t is None and sample.__class__ is np.ndarray and out.__class__ is np.ndarray:
            try:  # the kernel's typed signature refuses a wrong type or layout, its shape check a wrong shape
                ok = self._kernel.stream(fast[0], sample, out)
            except (TypeError, ValueError):
                ok = False
            if ok:
                self._n += 1
                if self.last_held:
                    self.last_held = False
                return
        check_out(out, (3, self._axes_for(sample)))
        self._slow(sample, t, out)

    def _axes_for(self, sample) -> int:
        n = self.n_axes
        return sample_vector("sample", sample, n).size if n is None else n

    def _slow(self, sample: ArrayLike, t: float | None, out: NDArray[np.float64], prepare=None) -> None:
        """Validate, apply the NaN policy and the interval, then one kernel call; ``prepare(state, sample)``, when
        given, sets state rows just before the kernel integrates (a method's caller-given inputs)."""
        s = sample_vector("sample", sample, self.n_axes)
        finite = bool(np.all(np.isfinite(s)))
        if not finite:
            check_finite(s, self._n, self.nan_policy)
        interval = integrators.elapsed(t, self._t, self._n, self._dt, what=type(self._owner).__name__ + " stream")
        if interval is not None:
            self._check(interval)
        # accepted: from here on the state changes
        self.last_held = False
        if not finite:
            assert self._state is not None  # a first sample that is not finite was refused above
            self.last_held = fill_nonfinite(s, self._state[self._kernel.HELD])
            self.held_count += 1
        if t is not None:
            self._t = float(t)
        if self._buf is None:
            state = self._owner.initial_state(s) if self._preset is None else self._preset
            self._kernel.init(state, s, self._p)
            self._buf, _, self._state = contract.pack(0.0 if self._dt is None else self._dt, self._p, state)
            if prepare is not None:
                prepare(self._state, s)
            contract.emit(out, self._state)
            if self._dt is not None and t is None and prepare is None:
                self._fast = (self._buf, (s.size,), (3, s.size))
        else:
            if t is not None:
                self._buf[contract.BUF_DT] = interval
            if prepare is not None:
                prepare(self._state, s)
            self._kernel.stream(self._buf, s, out)
        self._n += 1

    @property
    def state(self) -> NDArray[np.float64] | None:
        """A copy of the kernel state (rows named in the kernel module), None before the first sample."""
        return None if self._state is None else self._state.copy()

    def _snapshot(self) -> tuple:
        """Everything an update changes (for a wrapper that must undo one when a later stage refuses it)."""
        return (None if self._buf is None else self._buf.copy(), self._t, self._n, self.last_held, self.held_count)

    def _restore(self, snap: tuple) -> None:
        buf, self._t, self._n, self.last_held, self.held_count = snap
        if buf is None:
            self._buf = self._state = self._fast = None
        else:
            assert self._buf is not None, "a snapshot with a buffer restores a stream that has one"
            self._buf[:] = buf
