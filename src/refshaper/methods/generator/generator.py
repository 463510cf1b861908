"""The sigmoid dynamic admissible path generator (30), noisy-input form (40).

Each axis ``j`` of the generator is the block integrator

    dx1/dt = x2,
    dx2/dt = -m2 sigma(k2 e2) - 0.5 m1 k1 (1 - sigma^2(k1 e1)) x2,   (30), (40)
    e1 = x1 - chi,  e2 = x2 + m1 sigma(k1 e1),                        (20)

driven by the reference ``chi`` (noisy ``chi_bar`` in (40), pre-filtered ``tau1`` in (45)). Its outputs are ``x1``
(smoothed reference), ``x2`` (its first derivative) and ``dx2`` = the right side of the second block (its second
derivative). The axes are decoupled.

Three faces, one kernel (:mod:`refshaper.methods.generator._generator_kernel`): :func:`generate` (batch),
:class:`Generator` (streaming, one sample at a time) and :class:`SigmoidGenerator` (the estimator contract, with
an optional pre-filter (44) and NaN policy). Row ``k`` of a batch result is what the ``k``-th streaming update
returns: the state at ``t_k`` and ``dx2`` evaluated with ``chi(t_k)``.
"""

from __future__ import annotations

import math

from types import ModuleType
from typing import ClassVar, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _generator_kernel as _kernel
from ..._kernels.stepping import LINEAR, ZOH
from ..._validation import finite, positive_finite, sample_vector, signal_2d, vector
from ...errors import InputError
from ...contract import Estimator, KernelEstimator, KernelStream, NanPolicy, check_nan_policy
from ..lowpass.filters import FilterConstant
from .gains import Gains
from ...contract.integrators import check_stable, default_step, max_stable_step, method_code, substeps
from ...contract.series import Series
from ...contract.wrappers import NanHold
from ..lowpass.prefiltered import Prefiltered

__all__ = ["generate", "GeneratorStream", "Generator", "SigmoidGenerator", "linearised_eigenvalues", "DEFAULT_X2_0", "HOLDS",
           "kernel_code", "Method", "Hold"]

#: Default initial speed per axis, x2(0) = 0.01 as in the paper's simulations after (39).
DEFAULT_X2_0 = 0.01

Method = Literal["euler", "rk4"]
Hold = Literal["linear", "zoh"]
#: Input holds between samples and their bit in the kernel's method code (:mod:`refshaper._kernels.stepping`).
HOLDS = {"zoh": ZOH, "linear": LINEAR}


def kernel_code(method: str, hold: str) -> int:
    """The kernel's method code: scheme (Euler 0, RK4 1) plus input hold (zoh 0, linear 2)."""
    if hold not in HOLDS:
        raise InputError(f"unknown input hold {hold!r}: choose 'linear' (first-order hold) or 'zoh' (zero-order hold)")
    return method_code(method) + HOLDS[hold]


def linearised_eigenvalues(gains: Gains) -> NDArray[np.complex128]:
    """Eigenvalues of (30) linearised at ``e1 = e2 = x2 = 0`` (steepest sigmoids): used for the step check.

    With ``s = sigma'(0) = 1/2``: ``dx2/dt ~ -a e1 - b x2``, ``a = m2 k2 m1 k1 / 4``, ``b = (m2 k2 + m1 k1) / 2``.

    Examples
    --------
    >>> sorted(np.round(linearised_eigenvalues(Gains(4, 4, 22, 10)).real, 9).tolist())  # s^2 + 118 s + 880
    [-110.0, -8.0]
    """
    a = 0.25 * gains.m2 * gains.k2 * gains.m1 * gains.k1
    b = 0.5 * (gains.m2 * gains.k2 + gains.m1 * gains.k1)
    if not (math.isfinite(a) and math.isfinite(b)):
        raise InputError(f"{gains}: the linearised generator's coefficients overflow (m2 k2 m1 k1 / 4 = {a:g}): no "
                         "integration step could be stable; use gains whose products stay below about 1e300")
    return np.linalg.eigvals(np.array([[0.0, 1.0], [-a, -b]]))


def _check_gains(gains) -> Gains:
    if not isinstance(gains, Gains):
        raise InputError(f"gains must be a refshaper.Gains, got {type(gains).__name__}")
    return gains


class _SigmoidCore(KernelEstimator):
    """The generator (30) on its kernel: the piece every face of this module is built on."""

    name = "generator"
    kernel: ClassVar[ModuleType] = _kernel

    def __init__(self, gains: Gains, *, x2_0: ArrayLike | None = None, method: Method = "euler",
                 step: float | None = None, hold: Hold = "linear", dt: float | None = None) -> None:
        self.gains = _check_gains(gains)
        self.code = kernel_code(method, hold)
        self.method = method
        self.hold = hold
        if step is None:
            step = default_step(method) if dt is None else min(default_step(method), dt)
        self.step = positive_finite("step", step)
        self.x2_0 = x2_0
        self._hmax = max_stable_step(linearised_eigenvalues(gains), method)
        self.check_interval(self.step if dt is None else dt)

    def params(self) -> NDArray[np.float64]:
        g = self.gains
        return _kernel.PARAMS.pack(m1=g.m1, k1=g.k1, m2=g.m2, k2=g.k2, step=self.step, code=float(self.code))

    def initial_state(self, first: NDArray[np.float64], x1_0: ArrayLike | None = None) -> NDArray[np.float64]:
        n = first.shape[0]
        state = np.full((_kernel.N_STATE, n), np.nan)  # DX2 and HELD are set by init
        state[_kernel.X1] = first if x1_0 is None else vector("x1_0", x1_0, n)
        state[_kernel.X2] = vector("x2_0", DEFAULT_X2_0 if self.x2_0 is None else self.x2_0, n)
        return state

    def check_interval(self, interval: float) -> None:
        h = substeps(interval, self.step)[1] if interval > 0 else self.step
        if h > self._hmax:
            check_stable(h, linearised_eigenvalues(self.gains), self.method, what=f"the generator with {self.gains}")

    def describe(self) -> dict:
        return {"gains": self.gains, "integration": self.method, "step": self.step, "hold": self.hold}


# ----------------------------------------------------------------------------------------------------
# batch face
# ----------------------------------------------------------------------------------------------------
def generate(
    gains: Gains,
    chi: ArrayLike,
    dt: float,
    *,
    x1_0: ArrayLike | None = None,
    x2_0: ArrayLike | None = None,
    method: Method = "euler",
    step: float | None = None,
    hold: Hold = "linear",
    t0: float = 0.0,
) -> Series:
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
        Initial ``x2``; default 0.01 per axis as in the paper ((28) requires ``||x2(0)|| < 2.2/k2``).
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
    Series
        ``x1``, ``x2``, ``dx2`` (= ``x``, ``dx``, ``ddx``) of shape (n_samples, n_axes), the input ``chi``, and
        ``info`` with the gains, the integration scheme, the step and the hold.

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
    _check_gains(gains)
    dt = positive_finite("dt", dt)
    chi = signal_2d("chi", chi)
    core = _SigmoidCore(gains, x2_0=x2_0, method=method, step=step, hold=hold, dt=dt)
    n = chi.shape[0]
    t = np.arange(n, dtype=np.float64)  # t0 + dt k, computed in place (the same numbers, one array)
    t *= dt
    t += finite("t0", t0)
    intervals = np.full(n, dt)
    intervals[0] = 0.0
    return core.run_checked(t, chi, intervals, core.initial_state(chi[0], x1_0), keep_input=True)


# ----------------------------------------------------------------------------------------------------
# streaming face
# ----------------------------------------------------------------------------------------------------
class GeneratorStream(KernelStream):
    """Streaming generator: one :meth:`update` per incoming sample, same kernel as :func:`generate`.

    ``update(sample, *, t=None)`` returns ``(x1, x2, dx2)`` at the sample; ``update_into(sample, out)`` writes them
    into the rows of ``out`` ((3, n_axes) float64) without allocating. Bad input, gaps (an hour's is refused at the
    default Euler step: start a new stream) and changes of ``dt``: the streaming rules of
    :class:`refshaper.estimator.KernelStream`.

    Parameters
    ----------
    gains : Gains
    x1_0 : array_like
        Initial ``x1`` (by (28), the first reference sample); its length sets the number of axes.
    x2_0 : array_like, optional
        Initial ``x2`` (default 0.01 per axis).
    dt : float, optional
        Nominal sample period. Required unless every update passes its time ``t``.
    method : {"euler", "rk4"}
    step : float, optional
        Largest integration step (see :func:`generate`).
    hold : {"linear", "zoh"}
        Input between samples (see :func:`generate`).
    nan_policy : {"raise", "hold"}
        What a non-finite sample does: raise :class:`InputError`, or hold the last valid value of that axis
        (the update is then flagged in :attr:`last_held` and counted in :attr:`held_count`).

    Examples
    --------
    >>> from refshaper import Gains, Generator
    >>> gen = Generator(Gains(4, 4, 22, 10), x1_0=[0.0, 100.0, 0.0], dt=0.01)
    >>> x1, x2, dx2 = gen.update([0.0, 100.0, 0.0])
    >>> x1.tolist()
    [0.0, 100.0, 0.0]
    >>> x1, x2, dx2 = gen.update([0.0, 100.02, 0.02])   # next sample, 0.01 s later
    """

    def __init__(self, gains: Gains, x1_0: ArrayLike, *, x2_0: ArrayLike | None = None, dt: float | None = None,
                 method: Method = "euler", step: float | None = None, hold: Hold = "linear",
                 nan_policy: NanPolicy = "raise") -> None:
        _check_gains(gains)
        check_nan_policy(nan_policy)
        x1 = sample_vector("x1_0", x1_0)
        x1 = vector("x1_0", x1, x1.size)
        dt = None if dt is None else positive_finite("dt", dt)
        core = _SigmoidCore(gains, x2_0=x2_0, method=method, step=step, hold=hold, dt=dt)
        super().__init__(core, dt=dt, nan_policy=nan_policy, state=core.initial_state(x1))
        self.gains = gains
        self.method = method
        self.step = core.step
        self.hold = hold

    @property
    def state(self) -> tuple[np.ndarray, np.ndarray]:  # type: ignore[override]
        """Copies of the current ``(x1, x2)``."""
        s = self._state if self._state is not None else self._preset
        assert s is not None  # a generator stream is built with its preset state
        return s[_kernel.X1].copy(), s[_kernel.X2].copy()


#: The 0.2 name of :class:`GeneratorStream` (a streaming face: the name now says so).
Generator = GeneratorStream


# ----------------------------------------------------------------------------------------------------
# the estimator contract
# ----------------------------------------------------------------------------------------------------
class SigmoidGenerator(Estimator):
    """The generator (30) under the common estimator contract (:mod:`refshaper.contract`).

    The first sample initialises ``x1`` per (28); sample times may be irregular. With ``prefilter``, the samples
    first pass the low-pass filter (44) (exact discretisation, started on the first sample) and the generator is
    driven by its output, as in the paper's Experiment 2 (the generator (45)); with ``nan_policy="hold"`` a
    non-finite value takes its axis' last valid value before the filter. Both are the composable wrappers of
    :mod:`refshaper.contract.wrappers` around the plain generator.

    Examples
    --------
    >>> import numpy as np
    >>> from refshaper import PAPER_GAINS_39, SigmoidGenerator
    >>> t = np.arange(0, 1, 0.01)
    >>> est = SigmoidGenerator(PAPER_GAINS_39)
    >>> batch = est.run(t, np.sin(t))
    >>> stream = est.stream()
    >>> last = [stream.update(np.sin([tk]), t=tk) for tk in t][-1]
    >>> bool(np.allclose(last.dx, batch.dx[-1], rtol=0, atol=1e-12))
    True
    """

    name = "generator"

    def __init__(self, gains: Gains, *, x2_0: ArrayLike | None = None, method: Method = "euler",
                 step: float | None = None, hold: Hold = "linear", prefilter: FilterConstant | None = None,
                 nan_policy: NanPolicy = "raise") -> None:
        _check_gains(gains)
        if prefilter is not None and not isinstance(prefilter, FilterConstant):
            raise InputError("prefilter must be a refshaper.FilterConstant (time constant or cutoff) or None")
        check_nan_policy(nan_policy)
        core = _SigmoidCore(gains, x2_0=x2_0, method=method, step=step, hold=hold)
        pipeline: Estimator = core if prefilter is None else Prefiltered(core, prefilter)
        self._pipeline = NanHold(pipeline) if nan_policy == "hold" else pipeline
        self.gains = gains
        self.x2_0 = x2_0
        self.method = method
        self.step = core.step
        self.hold = hold
        self.prefilter = prefilter
        self.nan_policy = nan_policy

    @classmethod
    def example(cls) -> SigmoidGenerator:
        from .gains import PAPER_GAINS_39

        return cls(PAPER_GAINS_39)

    def describe(self) -> dict:
        return self._pipeline.describe()

    def stream(self, *, dt: float | None = None):
        return self._pipeline.stream(dt=dt)

    def run(self, t: ArrayLike, signal: ArrayLike) -> Series:
        return self._pipeline.run(t, signal)



def __getattr__(name: str):
    if name == "GeneratorResult":  # the 0.1 name of the batch result
        import warnings

        warnings.warn("refshaper.methods.generator.generator.GeneratorResult is deprecated since 0.2.0: use refshaper.Series",
                      DeprecationWarning, stacklevel=2)
        return Series
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
