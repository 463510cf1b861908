"""The sigmoid dynamic admissible path generator (30), noisy-input form (40).

Each axis ``j`` of the generator is the block integrator

    dx1/dt = x2,
    dx2/dt = -m2 sigma(k2 e2) - 0.5 m1 k1 (1 - sigma^2(k1 e1)) x2,   (30), (40)
    e1 = x1 - chi,  e2 = x2 + m1 sigma(k1 e1),                        (20)

driven by the reference ``chi`` (noisy ``chi_bar`` in (40), pre-filtered ``tau1`` in (45)). Its outputs are
``x1`` (smoothed reference), ``x2`` (its first derivative) and ``dx2`` = the right side of the second
block (its second derivative). The axes are decoupled.

Two faces, one kernel: :func:`generate` (batch) and :class:`Generator` (streaming, one sample at a time)
both call :func:`_update`, a numba-compiled kernel that integrates the held previous sample over the
elapsed interval and then evaluates the outputs at the new sample. Row ``k`` of a batch result is what
the ``k``-th streaming update returns: the state at ``t_k`` and ``dx2`` evaluated with ``chi(t_k)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ._validation import finite, positive_finite, sample_vector, signal_2d, time_vector, vector
from .errors import InputError
from .estimator import Estimate, EstimateSeries, Estimator, Stream
from .gains import Gains
from .integrators import check_stable, default_step, elapsed, method_code, substeps

__all__ = ["generate", "Generator", "GeneratorResult", "SigmoidGenerator", "linearised_eigenvalues", "DEFAULT_X2_0",
           "HOLDS", "kernel_code"]

#: Default initial speed per axis, x2(0) = 0.01 as in the paper's simulations after (39).
DEFAULT_X2_0 = 0.01

# builds a NamedTuple instance directly (0.1 us less per streaming update than calling the class)
_tuple_new = tuple.__new__


# ----------------------------------------------------------------------------------------------------
# kernels
# ----------------------------------------------------------------------------------------------------
@njit(cache=True, inline="always")
def _accel(x1: float, x2: float, chi: float, m1: float, k1: float, m2: float, k2: float) -> float:
    """Right side of the second block of (30)/(40) for one axis: the generated second derivative."""
    s1 = math.tanh(0.5 * k1 * (x1 - chi))
    s2 = math.tanh(0.5 * k2 * (x2 + m1 * s1))
    return -m2 * s2 - 0.5 * m1 * k1 * (1.0 - s1 * s1) * x2


@njit(cache=True, inline="always")
def _step(x1: float, x2: float, a1: float, chi_mid: float, chi_end: float, p, h: float, method: int):
    """One explicit step of length ``h`` of one axis; the input is ``chi_mid`` at mid-step, ``chi_end`` at its end.

    ``a1 = _accel(x1, x2, chi_start, ...)`` is passed in: it is the first stage of both schemes, and the
    caller usually has it already (see :func:`_update`). Euler uses only ``a1``; RK4 evaluates its middle
    stages at ``chi_mid`` and its last at ``chi_end`` (all three equal under a zero-order hold).
    """
    m1, k1, m2, k2 = p[0], p[1], p[2], p[3]
    if method & 1 == 0:
        return x1 + h * x2, x2 + h * a1
    v2 = x2 + 0.5 * h * a1
    a2 = _accel(x1 + 0.5 * h * x2, v2, chi_mid, m1, k1, m2, k2)
    v3 = x2 + 0.5 * h * a2
    a3 = _accel(x1 + 0.5 * h * v2, v3, chi_mid, m1, k1, m2, k2)
    v4 = x2 + h * a3
    a4 = _accel(x1 + h * v3, v4, chi_end, m1, k1, m2, k2)
    return (x1 + h / 6.0 * (x2 + 2.0 * v2 + 2.0 * v3 + v4),
            x2 + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4))


@njit(cache=True)
def _update(state, held, sample, p, n_sub: int, h: float, method: int, out) -> None:
    """The step kernel both faces call.

    Integrates ``state`` (3, n_axes: rows x1, x2, dx2) over ``n_sub`` steps of ``h`` from the previous
    sample ``held`` (n_axes) to the new ``sample``, then writes the outputs at the new ``sample`` into ``out``
    (3, n_axes: x1, x2, dx2) and stores ``sample`` into ``held``. ``n_sub = 0`` for the first sample.

    ``method`` is the scheme (bit 0: 0 Euler, 1 RK4) plus the input hold (bit 1): 0, zero-order hold (the
    previous sample is held over the interval, Simulink's semantics); 2, first-order hold (the input moves
    linearly from the previous sample to the new one over the interval). Both are causal: the interval
    is integrated when its closing sample arrives.

    Row 2 of ``state`` caches ``dx2`` of the previous call, which is ``_accel`` at the current state with
    the held sample: exactly the first stage of the next step, so it is not evaluated twice (bitwise the
    same numbers, half the ``tanh`` calls at one step per sample).
    """
    m1, k1, m2, k2 = p[0], p[1], p[2], p[3]
    for j in range(state.shape[1]):
        x1 = state[0, j]
        x2 = state[1, j]
        a = state[2, j]
        c = held[j]
        dc = (sample[j] - c) / n_sub if (method & 2 and n_sub > 0) else 0.0
        for i in range(n_sub):
            c0 = c + i * dc
            if i > 0:
                a = _accel(x1, x2, c0, m1, k1, m2, k2)
            x1, x2 = _step(x1, x2, a, c0 + 0.5 * dc, c0 + dc, p, h, method)
        a = _accel(x1, x2, sample[j], m1, k1, m2, k2)
        state[0, j] = x1
        state[1, j] = x2
        state[2, j] = a
        out[0, j] = x1
        out[1, j] = x2
        out[2, j] = a
        held[j] = sample[j]


@njit(cache=True)
def _run(state, chi, p, n_sub, h, method: int, out) -> None:
    """Batch face: ``_update`` over every row of ``chi`` (n, n_axes); ``out`` is (n, 3, n_axes)."""
    _loop(state, chi[0].copy(), chi, p, n_sub, h, method, out)


@njit(cache=True, _nrt=False)
def _loop(state, held, chi, p, n_sub, h, method: int, out) -> None:
    """The sample loop of :func:`_run`, without reference counting (``_nrt=False``: it allocates nothing),
    so that taking the rows ``chi[k]``, ``out[k]`` costs no atomic operations per sample."""
    for k in range(chi.shape[0]):
        _update(state, held, chi[k], p, n_sub[k], h[k], method, out[k])


@njit(cache=True, _nrt=False)
def _stream(buf, sample, out) -> bool:
    """Streaming entry: one :func:`_update` at the nominal sample period, on the packed buffer of a :class:`Generator`.

    ``buf`` is ``state`` (3 n_axes), ``held`` (n_axes), the gains (4), then ``n_sub, h, method`` of the
    nominal period, in one array: a call from Python unboxes three arrays and nothing else. Returns
    False, touching nothing, if ``sample`` is not finite (the caller then applies its ``nan_policy``).
    """
    n = sample.shape[0]
    for j in range(n):
        if not math.isfinite(sample[j]):
            return False
    m = 4 * n + 4
    _update(buf[:3 * n].reshape((3, n)), buf[3 * n:4 * n], sample, buf[4 * n:m], int(buf[m]), buf[m + 1],
            int(buf[m + 2]), out)
    return True


# ----------------------------------------------------------------------------------------------------
# helpers shared by both faces
# ----------------------------------------------------------------------------------------------------
def linearised_eigenvalues(gains: Gains) -> np.ndarray:
    """Eigenvalues of (30) linearised at ``e1 = e2 = x2 = 0`` (steepest sigmoids): used for the step check.

    With ``s = sigma'(0) = 1/2``: ``dx2/dt ~ -a e1 - b x2``, ``a = m2 k2 m1 k1 / 4``, ``b = (m2 k2 + m1 k1) / 2``.

    Examples
    --------
    >>> sorted(np.round(linearised_eigenvalues(Gains(4, 4, 22, 10)).real, 9).tolist())  # s^2 + 118 s + 880
    [-110.0, -8.0]
    """
    a = 0.25 * gains.m2 * gains.k2 * gains.m1 * gains.k1
    b = 0.5 * (gains.m2 * gains.k2 + gains.m1 * gains.k1)
    return np.linalg.eigvals(np.array([[0.0, 1.0], [-a, -b]]))


def _initial_state(gains: Gains, x1_0: np.ndarray, x2_0, n_axes: int) -> np.ndarray:
    x2 = vector("x2_0", DEFAULT_X2_0 if x2_0 is None else x2_0, n_axes)
    state = np.full((3, n_axes), np.nan)  # row 2 (cached dx2) is set by the first update, which has no step
    state[0] = x1_0
    state[1] = x2
    return state


def _resolve_step(gains: Gains, method: str, step: float | None, dt: float | None) -> float:
    method_code(method)
    if step is None:
        step = default_step(method) if dt is None else min(default_step(method), dt)
    step = positive_finite("step", step)
    check_stable(step if dt is None else substeps(dt, step)[1], linearised_eigenvalues(gains), method,
                 what=f"the generator with {gains}")
    return step


# ----------------------------------------------------------------------------------------------------
# batch face
# ----------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class GeneratorResult:
    """Output of :func:`generate`: arrays of shape (n_samples, n_axes), row k at time ``t[k]``.

    Attributes
    ----------
    t : numpy.ndarray
        Sample times (n_samples,).
    chi : numpy.ndarray
        The input the generator saw (noisy or filtered as it was given).
    x1, x2, dx2 : numpy.ndarray
        Smoothed reference and its first and second derivatives, eq. (30).
    gains : Gains
    method : str
    step : float
        Largest integration step used.
    """

    t: np.ndarray
    chi: np.ndarray
    x1: np.ndarray
    x2: np.ndarray
    dx2: np.ndarray
    gains: Gains
    method: str
    step: float
    info: dict = field(default_factory=dict)

    @property
    def e1(self) -> np.ndarray:
        """Tracking error ``e1 = x1 - chi`` against the input, eq. (20)."""
        return self.x1 - self.chi

    def as_series(self) -> EstimateSeries:
        """The result in the estimator contract's form."""
        return EstimateSeries(self.t, self.x1, self.x2, self.dx2, method=SigmoidGenerator.name,
                              info={"gains": self.gains, "method": self.method, "step": self.step})


def plan_intervals(intervals: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray]:
    """Per-sample substep counts and lengths for sample intervals (``intervals[0]`` is ignored: no step).

    Uses the same arithmetic as :func:`refshaper.integrators.substeps`, so the batch and streaming faces
    integrate with identical steps.
    """
    n = intervals.shape[0]
    n_sub = np.zeros(n, dtype=np.int64)
    h = np.zeros(n)
    if n > 1:
        counts = np.maximum(1, np.ceil(intervals[1:] / step * (1.0 - 1e-12))).astype(np.int64)
        n_sub[1:] = counts
        h[1:] = intervals[1:] / counts
    return n_sub, h


#: Input holds between samples and their bit in the kernel's ``method`` code (see :func:`_update`).
HOLDS = {"zoh": 0, "linear": 2}


def kernel_code(method: str, hold: str) -> int:
    """The ``method`` integer of :func:`_update`: scheme (Euler 0, RK4 1) plus input hold (zoh 0, linear 2)."""
    if hold not in HOLDS:
        raise InputError(f"unknown input hold {hold!r}: choose 'linear' (first-order hold) or 'zoh' (zero-order hold)")
    return method_code(method) + HOLDS[hold]


def _batch(gains: Gains, t: np.ndarray, intervals: np.ndarray, chi: np.ndarray, x1_0, x2_0, method: str,
           step: float, hold: str = "linear") -> GeneratorResult:
    n, n_axes = chi.shape
    x1 = chi[0].copy() if x1_0 is None else vector("x1_0", x1_0, n_axes)
    state = _initial_state(gains, x1, x2_0, n_axes)
    n_sub, h = plan_intervals(intervals, step)
    if n > 1:
        check_stable(float(h.max()), linearised_eigenvalues(gains), method, what=f"the generator with {gains}")
    out = np.empty((n, 3, n_axes))
    _run(state, chi, gains.as_array(), n_sub, h, kernel_code(method, hold), out)
    x1, x2, dx2 = (np.ascontiguousarray(out[:, i, :]) for i in range(3))
    return GeneratorResult(t=t, chi=chi, x1=x1, x2=x2, dx2=dx2, gains=gains, method=method, step=step,
                           info={"hold": hold})


def generate(
    gains: Gains,
    chi,
    dt: float,
    *,
    x1_0=None,
    x2_0=None,
    method: str = "euler",
    step: float | None = None,
    hold: str = "linear",
    t0: float = 0.0,
) -> GeneratorResult:
    """Run the generator (30)/(40) over a whole signal sampled every ``dt``.

    Parameters
    ----------
    gains : Gains
        Generator gains, e.g. from :func:`refshaper.synthesize` or the paper's (39), (43).
    chi : array_like, shape (n_samples, n_axes) or (n_samples,)
        Reference samples, every ``dt``; between samples the input follows ``hold``.
    dt : float
        Sample period of ``chi``, s.
    x1_0 : array_like, optional
        Initial ``x1``; by (28) the default is ``chi[0]`` so that ``e1(0) = 0``.
    x2_0 : array_like, optional
        Initial ``x2``; default 0.01 per axis as in the paper (28) requires ``||x2(0)|| < 2.2/k2``).
    method : {"euler", "rk4"}
        Explicit integration scheme.
    step : float, optional
        Largest integration step; each sample interval is split into equal steps no longer than this.
        Default 1e-4 s for Euler (the paper's), 1e-3 s for RK4, never longer than ``dt``.
    hold : {"linear", "zoh"}
        How the input moves between samples while an interval is integrated (when it closes, i.e. causally):
        ``"linear"`` (first-order hold, the default) or ``"zoh"`` (the previous sample held, as a Simulink
        source). With one integration step per sample and Euler both are identical. With several steps per
        sample a zero-order hold makes the generator chase a staircase: on a ramp of speed ``v`` its ``dx2``
        at the sample times is biased (measured: 4.7 m/s^2 for gains (39), v = 2 m/s, dt = 0.01 s), where the
        linear hold gives the exact ramp.
    t0 : float
        Time of the first sample.

    Returns
    -------
    GeneratorResult

    Raises
    ------
    InputError
        Wrong shapes, non-finite samples, ``dt <= 0``.
    StabilityError
        The integration step is too large for the scheme to be stable with these gains.

    Examples
    --------
    >>> import numpy as np
    >>> from refshaper import Gains, generate
    >>> t = np.arange(0, 10, 1e-3)
    >>> res = generate(Gains(4, 4, 22, 10), 2.0 * t, dt=1e-3)   # a 2 m/s ramp
    >>> round(float(res.x2[-1, 0]), 3)                            # the speed is recovered
    2.0
    """
    if not isinstance(gains, Gains):
        raise InputError(f"gains must be a refshaper.Gains, got {type(gains).__name__}")
    dt = positive_finite("dt", dt)
    chi = signal_2d("chi", chi)
    step = _resolve_step(gains, method, step, dt)
    t = finite("t0", t0) + dt * np.arange(chi.shape[0])
    return _batch(gains, t, np.full(chi.shape[0], dt), chi, x1_0, x2_0, method, step, hold)


# ----------------------------------------------------------------------------------------------------
# streaming face
# ----------------------------------------------------------------------------------------------------
class Generator:
    """Streaming generator: one :meth:`update` per incoming sample, same kernel as :func:`generate`.

    Parameters
    ----------
    gains : Gains
    x1_0 : array_like
        Initial ``x1`` (by (28), the first reference sample); its length sets the number of axes.
    x2_0 : array_like, optional
        Initial ``x2`` (default 0.01 per axis).
    dt : float, optional
        Nominal sample period. Required unless every update after the first passes its time ``t``.
    method : {"euler", "rk4"}
    step : float, optional
        Largest integration step (see :func:`generate`).
    hold : {"linear", "zoh"}
        Input between samples (see :func:`generate`).
    nan_policy : {"raise", "hold"}
        What a non-finite sample does: raise :class:`InputError`, or hold the last valid value of that
        axis (the update is then flagged in :attr:`last_held` and counted in :attr:`held_count`).

    Examples
    --------
    >>> from refshaper import Gains, Generator
    >>> gen = Generator(Gains(4, 4, 22, 10), x1_0=[0.0, 100.0, 0.0], dt=0.01)
    >>> x1, x2, dx2 = gen.update([0.0, 100.0, 0.0])
    >>> x1.tolist()
    [0.0, 100.0, 0.0]
    >>> x1, x2, dx2 = gen.update([0.0, 100.02, 0.02])   # next sample, 0.01 s later
    """

    def __init__(self, gains: Gains, x1_0, *, x2_0=None, dt: float | None = None, method: str = "euler",
                 step: float | None = None, hold: str = "linear", nan_policy: str = "raise") -> None:
        if not isinstance(gains, Gains):
            raise InputError(f"gains must be a refshaper.Gains, got {type(gains).__name__}")
        if nan_policy not in ("raise", "hold"):
            raise InputError(f"nan_policy must be 'raise' or 'hold', got {nan_policy!r}")
        x1 = sample_vector("x1_0", x1_0)
        x1 = vector("x1_0", x1, x1.size)
        self.gains = gains
        self.dt = None if dt is None else positive_finite("dt", dt)
        self.method = method
        self.step = _resolve_step(gains, method, step, self.dt)
        self.nan_policy = nan_policy
        n = x1.size
        # state (3, n), held (n), gains (4) and the nominal (n_sub, h, method) are views of one buffer:
        # one array for the kernel call of the fast path (see _stream)
        self._buf = np.zeros(4 * n + 7)
        self._state = self._buf[:3 * n].reshape(3, n)
        self._state[...] = _initial_state(gains, x1, x2_0, n)
        self._held = self._buf[3 * n:4 * n]
        self._p = self._buf[4 * n:4 * n + 4]
        self._p[:] = gains.as_array()
        self.hold = hold
        self._code = kernel_code(method, hold)
        self._out_shape = (3, n)
        #: (buffer, sample shape, output shape) once the fast path is open (dt given, first sample taken).
        self._fast: tuple | None = None
        self._t: float | None = None
        self._n = 0
        #: Largest integration step already checked for stability by _resolve_step.
        self._h_checked = self.step
        if self.dt is not None:
            self._nominal = substeps(self.dt, self.step)
            self._h_checked = self._nominal[1]
            self._buf[4 * n + 4:] = (self._nominal[0], self._nominal[1], self._code)
        #: Whether the last update held an axis because its sample was not finite.
        self.last_held = False
        #: Number of updates in which at least one axis was held.
        self.held_count = 0

    @property
    def n_axes(self) -> int:
        return self._state.shape[1]

    @property
    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of the current ``(x1, x2)``."""
        return self._state[0].copy(), self._state[1].copy()

    def _clean(self, sample) -> np.ndarray:
        s = sample_vector("sample", sample, self.n_axes)
        bad = ~np.isfinite(s)
        self.last_held = bool(bad.any())
        if self.last_held:
            if self.nan_policy == "raise":
                raise InputError(f"sample {self._n} is not finite ({s.tolist()}): use nan_policy='hold' to hold the last valid value")
            if self._n == 0:
                raise InputError("the first sample is not finite: there is no valid value to hold")
            s[bad] = self._held[bad]
            self.held_count += 1
        return s

    def update(self, sample, *, t: float | None = None) -> Estimate:
        """Take the next sample and return ``(x1, x2, dx2)`` at its time.

        Parameters
        ----------
        sample : array_like, shape (n_axes,)
        t : float, optional
            Time of this sample. When given (after the first), the state is integrated over the actual
            interval since the previous sample, so irregular sampling and dropouts are handled; when
            omitted, the nominal ``dt`` is used.
        """
        fast = self._fast
        if fast is not None and t is None:
            # fast path (a finite float sample of the right shape at the nominal period): one kernel call
            try:
                s = np.asarray(sample, dtype=np.float64)
            except (TypeError, ValueError):
                s = None
            if s is not None and s.shape == fast[1]:
                o = np.empty(fast[2])
                if _stream(fast[0], s, o):
                    self._n += 1
                    if self.last_held:
                        self.last_held = False
                    return _tuple_new(Estimate, (o[0], o[1], o[2]))  # Estimate(...) without its Python __new__
        s = self._clean(sample)
        interval = elapsed(t, self._t, self._n, self.dt, what="Generator")
        if interval is None:
            n_sub, h = 0, 0.0
        elif t is None:
            n_sub, h = self._nominal
        else:
            n_sub, h = substeps(interval, self.step)
            if h > self._h_checked:  # with dt given, only substeps(dt, step) was checked at construction
                check_stable(h, linearised_eigenvalues(self.gains), self.method, what=f"the generator with {self.gains}")
                self._h_checked = h
        if t is not None:
            self._t = float(t)
        o = np.empty(self._out_shape)
        _update(self._state, self._held, s, self._p, n_sub, h, self._code, o)
        self._n += 1
        if self._fast is None and self.dt is not None and self._t is None:  # an untimed stream at the nominal dt
            self._fast = (self._buf, (self.n_axes,), self._out_shape)
        return Estimate(o[0], o[1], o[2])


# ----------------------------------------------------------------------------------------------------
# the estimator contract
# ----------------------------------------------------------------------------------------------------
def _hold_non_finite(signal):
    """Batch form of ``nan_policy='hold'``: forward-fill non-finite values per axis (shape errors left to signal_2d)."""
    try:
        a = np.array(signal, dtype=np.float64)
    except (TypeError, ValueError):
        return signal
    if a.ndim not in (1, 2) or a.shape[0] == 0:
        return a
    a = a if a.ndim == 2 else a[:, None]
    bad = ~np.isfinite(a)
    if bad[0].any():
        raise InputError("the first sample is not finite: there is no valid value to hold")
    for k in np.flatnonzero(bad.any(axis=1)):
        a[k, bad[k]] = a[k - 1, bad[k]]
    return a


class _GeneratorStream(Stream):
    def __init__(self, owner: "SigmoidGenerator") -> None:
        self._owner = owner
        self._gen: Generator | None = None
        self._filter = None
        self._last: np.ndarray | None = None

    def update(self, t: float, sample) -> Estimate:
        o = self._owner
        s = sample_vector("sample", sample, None if self._gen is None else self._gen.n_axes)
        if self._gen is None:
            if not np.all(np.isfinite(s)):
                raise InputError("the first sample is not finite: there is no valid value to start from")
            if o.prefilter is not None:
                from .filters import LowPass

                self._filter = LowPass(s.size, time_constant=o.prefilter.time_constant, method="exact")
            self._gen = Generator(o.gains, s, x2_0=o.x2_0, method=o.method, step=o.step, hold=o.hold,
                                  nan_policy=o.nan_policy)
        if self._filter is None:
            return self._gen.update(s, t=t)
        # with the pre-filter (44) the nan_policy acts before the filter (which checks the shape)
        bad = ~np.isfinite(s)
        if bad.any() and self._last is not None and s.size == self._last.size:
            if o.nan_policy == "raise":
                raise InputError(f"sample at t = {t!r} is not finite: use nan_policy='hold'")
            s[bad] = self._last[bad]
        self._last = s
        return self._gen.update(self._filter.update(s, t=t), t=t)


class SigmoidGenerator(Estimator):
    """The generator (30) under the common estimator contract (:mod:`refshaper.estimator`).

    The first sample initialises ``x1`` per (28); sample times may be irregular. With ``prefilter``, the
    samples first pass the low-pass filter (44) (exact discretisation, started on the first sample) and
    the generator is driven by its output, as in the paper's Experiment 2 (the generator (45)).

    Examples
    --------
    >>> import numpy as np
    >>> from refshaper import PAPER_GAINS_39, SigmoidGenerator
    >>> t = np.arange(0, 1, 0.01)
    >>> est = SigmoidGenerator(PAPER_GAINS_39)
    >>> batch = est.run(t, np.sin(t))
    >>> stream = est.stream()
    >>> last = [stream.update(tk, np.sin([tk])) for tk in t][-1]
    >>> bool(np.allclose(last.dx, batch.dx[-1], rtol=0, atol=1e-12))
    True
    """

    name = "generator"

    def __init__(self, gains: Gains, *, x2_0=None, method: str = "euler", step: float | None = None,
                 hold: str = "linear", prefilter=None, nan_policy: str = "raise") -> None:
        from .filters import FilterConstant

        if not isinstance(gains, Gains):
            raise InputError(f"gains must be a refshaper.Gains, got {type(gains).__name__}")
        if prefilter is not None and not isinstance(prefilter, FilterConstant):
            raise InputError("prefilter must be a refshaper.FilterConstant (time constant or cutoff) or None")
        if nan_policy not in ("raise", "hold"):
            raise InputError(f"nan_policy must be 'raise' or 'hold', got {nan_policy!r}")
        kernel_code(method, hold)
        self.hold = hold
        self.gains = gains
        self.x2_0 = x2_0
        self.method = method
        self.step = _resolve_step(gains, method, step, None)
        self.prefilter = prefilter
        self.nan_policy = nan_policy

    def stream(self) -> Stream:
        return _GeneratorStream(self)

    def run(self, t, signal) -> EstimateSeries:
        if self.nan_policy == "hold":  # as the stream does: each bad value takes its axis' last valid one
            signal = _hold_non_finite(signal)
        s = signal_2d("signal", signal)
        t = time_vector("t", t, s.shape[0])
        intervals = np.concatenate(([0.0], np.diff(t)))
        if self.prefilter is not None:
            from .filters import _run as _lowpass_run

            n_sub = np.ones(s.shape[0], dtype=np.int64)
            n_sub[0] = 0
            T = self.prefilter.time_constant
            decay = np.array([math.exp(-d / T) for d in intervals])  # as LowPass.update computes it
            filtered = np.empty_like(s)
            _lowpass_run(s[0].copy(), s, decay, n_sub, filtered)
            res = _batch(self.gains, t, intervals, filtered, s[0], self.x2_0, self.method, self.step, self.hold)
            return EstimateSeries(t, res.x1, res.x2, res.dx2, method=self.name,
                                  info={"gains": self.gains, "method": self.method, "step": self.step,
                                        "hold": self.hold, "prefilter_time_constant": self.prefilter.time_constant})
        return _batch(self.gains, t, intervals, s, None, self.x2_0, self.method, self.step, self.hold).as_series()
