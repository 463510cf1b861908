"""The NaN policy of every estimator: ``"raise"`` (refuse a non-finite sample, the default) or ``"hold"`` (each
non-finite value takes its axis' last valid value), for one sample of a stream or a whole signal.

The streaming faces (:mod:`.stream`) apply it to each update, the batch faces forward-fill the signal
(:func:`forward_fill`); :class:`refshaper.contract.wrappers.NanHold` gives the rule to any estimator.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError

__all__ = ["NanPolicy", "check_nan_policy", "fill_nonfinite", "check_finite", "forward_fill"]

NanPolicy = Literal["raise", "hold"]


def fill_nonfinite(sample: NDArray[np.float64], last: NDArray[np.float64] | None) -> bool:
    """``nan_policy="hold"`` for one sample: replace its non-finite values by ``last``'s, in place.

    Returns whether any value was replaced. Raises :class:`InputError` when there is no ``last`` (the first
    sample has no valid value to hold).
    """
    bad = ~np.isfinite(sample)
    if not bad.any():
        return False
    if last is None:
        raise InputError("the first sample is not finite: there is no valid value to hold")
    sample[bad] = last[bad]
    return True


def check_finite(sample: NDArray[np.float64], n_seen: int, nan_policy: str, *, hint: str = "use nan_policy='hold'") -> None:
    """Refuse a sample with a non-finite value unless it can be held: the streaming rule of every method.

    ``n_seen`` is the number of samples taken before (the first must be finite under any policy); ``hint`` says how
    to hold values with this stream.
    """
    if np.all(np.isfinite(sample)):
        return
    if n_seen == 0:
        raise InputError(f"sample 0 is not finite ({sample.tolist()}): the first sample is not finite, so there is no "
                         "valid value to start from or to hold")
    if nan_policy != "hold":
        raise InputError(f"sample {n_seen} is not finite ({sample.tolist()}): {hint} to hold the last valid value")


def forward_fill(signal: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """``nan_policy="hold"`` for a whole signal (n, n_axes): each non-finite value takes its axis' last valid one.

    Returns the filled copy and the per-sample flag of rows that held something.
    """
    a = np.array(signal, dtype=np.float64)
    bad = ~np.isfinite(a)
    rows: NDArray[np.bool_] = np.any(bad, axis=1)
    if rows.size and rows[0]:
        raise InputError("the first sample is not finite: there is no valid value to hold")
    for k in np.flatnonzero(rows):
        a[k, bad[k]] = a[k - 1, bad[k]]
    return a, rows


def check_nan_policy(nan_policy: str) -> str:
    if nan_policy not in ("raise", "hold"):
        raise InputError(f"nan_policy must be 'raise' or 'hold', got {nan_policy!r}")
    return nan_policy
