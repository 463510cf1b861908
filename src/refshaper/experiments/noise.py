"""Measurement noise of Section 3.3: normal, zero mean, given variance, held over a sample period.

The paper generates it with a Simulink "Random Number" block (variance 0.1; Experiment 5 a variance that
changes every 5 s) and does not give the block's sample time; it is a parameter here
(``sample_period``), studied in ``docs/reproduction.md``.
"""

from __future__ import annotations

import numpy as np

from .._validation import positive_finite
from ..errors import InputError

__all__ = ["held_gaussian_noise", "variance_at"]


def variance_at(t: np.ndarray, schedule: list[tuple[float, float]]) -> np.ndarray:
    """Piecewise-constant variance: ``schedule`` is a list of ``(start_time, variance)``, sorted by time."""
    starts = np.array([s for s, _ in schedule], dtype=float)
    values = np.array([v for _, v in schedule], dtype=float)
    if (starts.size == 0 or not np.all(np.isfinite(starts)) or np.any(np.diff(starts) <= 0) or np.any(values < 0)
            or not np.all(np.isfinite(values))):
        raise InputError("noise schedule must be (start_time, variance) pairs with increasing times and variances >= 0")
    k = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, starts.size - 1)
    return values[k]


def held_gaussian_noise(t: np.ndarray, n_axes: int, *, schedule: list[tuple[float, float]], sample_period: float,
                        rng: np.random.Generator) -> np.ndarray:
    """Noise ``eta(t)`` of shape (len(t), n_axes): a new N(0, var(t_i)) draw every ``sample_period``, held in between.

    Draw ``i`` is taken at ``t_i = i * sample_period`` (like a Simulink source block with that sample time)
    and scaled by the standard deviation in force at ``t_i``.

    Examples
    --------
    >>> t = np.arange(0, 1, 0.25)
    >>> eta = held_gaussian_noise(t, 1, schedule=[(0.0, 0.1)], sample_period=0.5, rng=np.random.default_rng(1))
    >>> bool(eta[0, 0] == eta[1, 0] and eta[1, 0] != eta[2, 0])
    True
    """
    if not isinstance(rng, np.random.Generator):
        raise InputError("noise needs an explicit numpy.random.Generator (np.random.default_rng(seed))")
    ts = positive_finite("noise sample_period", sample_period)
    t = np.asarray(t, dtype=float)
    if t.size and t.max() / ts > 10 * t.size + 1e6:
        raise InputError(f"noise sample_period {ts:g} s is far below the sample spacing of the run: "
                         f"{t.max() / ts:.3g} draws for {t.size} samples; use a period of at least the step")
    idx = np.floor(t / ts + 1e-9).astype(np.int64)
    n_draws = int(idx.max()) + 1 if idx.size else 0
    draws = rng.standard_normal((n_draws, n_axes))
    std = np.sqrt(variance_at(np.arange(n_draws) * ts, schedule))
    return draws[idx] * std[idx, None]
