"""One comparison case (:class:`Scenario`: a sampled input, the truth, the limits, its training twin), the limits
and the noise the synthetic cases share, and where the data files live.

Noise sample period: the paper does not state the sample time of its Simulink "Random Number" block; we draw one
independent normal value per axis per 10 ms sample (power spectral density 0.1 m^2 x 0.01 s = 1e-3 m^2/Hz).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...methods.generator.bounds import Bounds
from ...constants import GRAVITY
from ...limits import Limits

__all__ = ["Scenario", "COMPARISON_BOUNDS", "NOISE_VARIANCE", "SAMPLE_PERIOD", "data_dir", "bounds_of"]

#: Noise variance of Section 3.3 ("normal random variable with zero mean and variance 0.1").
NOISE_VARIANCE = 0.1

#: Sample period of the synthetic scenarios and of the noise, s.
SAMPLE_PERIOD = 0.01

#: The limits of the comparison's synthetic scenarios (the polyline (38) and the sinusoids): V_bar = 4 m/s,
#: U = 0.65 g (3 g U = 19.1 m/s^2), U_bar = 110 g/s, X2 = 2 m/s. The paper's gains (43) satisfy (27), (32)-(35)
#: and the jerk bound for them (the paper does not give U or U_bar; these are the smallest round values that admit
#: (43)). Not the limits of the reproduction's design checks (:data:`refshaper.experiments.REPRODUCTION_BOUNDS`).
COMPARISON_BOUNDS = Bounds(v_max=4.0, overload_max=0.65, overload_rate_max=110.0, ref_speed_max=2.0)


@dataclass(frozen=True)
class Scenario:
    """One comparison case.

    Attributes
    ----------
    name, description : str
    t : numpy.ndarray
        Sample times (n,).
    signal : numpy.ndarray
        What every estimator is fed, (n, n_axes).
    x, dx, ddx : numpy.ndarray or None
        The truth: signal and first and second derivatives (n, n_axes).
    bounds : Bounds
        The paper's form of the limits (``V_bar``, ``U``, ``U_bar``, ``X2``), for the sigmoid generator's synthesis.
    limits : Limits
        The binding limits (velocity, acceleration, jerk, SI units): violations of every method are counted
        against them, and the shapers (tracker, Ruckig, the square-root shaper) are built on them.
    corners : tuple of float
        Times where the true velocity jumps (polylines), for the overshoot metric.
    stretch : (float, float) or None
        A constant-velocity interval, for the noise-amplification metric.
    score_from : float
        Metrics use samples with ``t >= score_from`` (the second half of real records).
    notes : tuple of str
        How the truth was built, its own error, anything skipped.
    training : Scenario or None
        The twin the tuning runs on.
    """

    name: str
    description: str
    t: np.ndarray
    signal: np.ndarray
    x: np.ndarray
    dx: np.ndarray | None
    ddx: np.ndarray | None
    bounds: Bounds
    corners: tuple[float, ...] = ()
    stretch: tuple[float, float] | None = None
    score_from: float = -math.inf
    notes: tuple[str, ...] = ()
    training: Scenario | None = field(default=None, repr=False)
    limits: Limits | None = None
    #: The noise seed (the evaluation and the training noise are drawn from it), 0 for a clean scenario.
    seed: int = 0
    #: What kind of case: ``"clean"``, ``"noisy"`` (synthetic noise), ``"real"`` (a real record).
    kind: str = "clean"
    #: Whether the limits are tight enough to bind (the truth itself breaks them somewhere).
    tight: bool = False
    #: When each sample was measured (n,), for a source heard late and held between messages (the ``follow_*``
    #: scenarios); None: every sample is measured at its own time. Methods that take timestamped samples get them
    #: (the tracker's ``measured_at``), the others the samples alone.
    stamps: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.limits is None:
            object.__setattr__(self, "limits", Limits.from_bounds(self.bounds))

    @property
    def mask(self) -> np.ndarray:
        """Samples that are scored."""
        return self.t >= self.score_from

    @property
    def n_samples(self) -> int:
        return int(self.t.size)


def data_dir(path: str | os.PathLike | None = None) -> Path:
    """The shared data folder: ``path``, else ``$REFSHAPER_DATA_DIR``, else the first that exists of
    ``<checkout>/../shared/data`` (when running from a source checkout), ``./shared/data`` and
    ``../shared/data`` (from the working directory); the first candidate when none does."""
    if path is not None:
        return Path(path)
    env = os.environ.get("REFSHAPER_DATA_DIR")
    if env:
        return Path(env)
    root = Path(__file__).resolve().parents[4]  # src/refshaper/compare/scenarios/scenario.py
    candidates = ([root.parent / "shared" / "data"] if (root / "pyproject.toml").exists() else []) + [
        Path.cwd() / "shared" / "data", Path.cwd().parent / "shared" / "data"]
    return next((c for c in candidates if c.is_dir()), candidates[0])


def bounds_of(limits: Limits, ref_speed_max: float) -> Bounds:
    """The paper's form of SI limits (for the sigmoid generator's synthesis): ``V_bar = v_max``,
    ``U = accel_max / (3 g)`` (15), ``U_bar = sqrt(3) jerk_max / g`` (the jerk of ``docs/k2_bar.md`` section 1),
    ``X2 = ref_speed_max``."""
    v, a, j = (float(np.min(np.atleast_1d(q))) for q in (limits.v_max, limits.accel_max, limits.jerk_max))
    return Bounds(v_max=v, overload_max=a / (3.0 * GRAVITY), overload_rate_max=math.sqrt(3.0) * j / GRAVITY,
                  ref_speed_max=ref_speed_max)


def _noise(rng: np.random.Generator, shape) -> np.ndarray:
    return math.sqrt(NOISE_VARIANCE) * rng.standard_normal(shape)


def _constant_velocity_stretch(t: np.ndarray, dx: np.ndarray, *, keep: float = 0.6) -> tuple[float, float] | None:
    """The last ``keep`` fraction of the longest interval on which ``dx`` is constant (and moving)."""
    same = np.all(np.abs(np.diff(dx, axis=0)) < 1e-9, axis=1)
    best, start, best_len = None, 0, 0.0
    for k in range(same.size + 1):
        if k == same.size or not same[k]:
            length = t[k] - t[start]
            if length > best_len and np.abs(dx[start]).max() > 0:
                best, best_len = (start, k), length
            start = k + 1
    if best is None or best_len <= 0:
        return None
    a, b = t[best[0]], t[best[1]]
    return (float(b - keep * (b - a)), float(b))


def _split_record(name: str, description: str, t, signal, x, dx, ddx, bounds, notes, *, corners=(), stretch=None,
                  kind: str = "real", limits: Limits | None = None, tight: bool = False):
    """Score on the second half; tune on the first half (run on its own)."""
    half = int(t.size // 2)
    train = Scenario(f"{name}/train", "first half", t[:half], signal[:half], x[:half],
                     None if dx is None else dx[:half], None if ddx is None else ddx[:half], bounds,
                     tuple(c for c in corners if c < t[half - 1]), kind=kind, limits=limits, tight=tight)
    return Scenario(name, description, t, signal, x, dx, ddx, bounds, tuple(corners), stretch,
                    score_from=float(t[half]), notes=tuple(notes) + ("tuned on the first half, scored on the second",),
                    training=train, kind=kind, limits=limits, tight=tight)
