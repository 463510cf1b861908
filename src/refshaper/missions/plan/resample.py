"""The plan of a timed stream: resampled every ``dt`` with a zero-order hold, what a real-time loop sees (the last
sample received), and the reference speed bound ``X2`` the paper's generator takes from it."""

from __future__ import annotations

import numpy as np

from ...errors import InputError
from ..inputs import TimedStream

__all__ = ["resample", "stream_ref_speed", "check_samples", "MAX_SAMPLES"]

#: Most samples a smoothing run builds (about 1.2 GB of float64 arrays for the reference and its outputs).
MAX_SAMPLES = 10_000_000


def check_samples(n: float, dt: float, source: str | None = None) -> None:
    """Refuse a run of more than :data:`MAX_SAMPLES` samples of ``dt`` (before building any array); ``source``, the
    input's name, begins the message when given."""
    if not n <= MAX_SAMPLES:
        where = f"{source}: " if source else ""
        raise InputError(f"{where}the run needs {n:.3g} samples of {dt:g} s (more than {MAX_SAMPLES:.0e}): the mission or "
                         "stream is too long for --dt (check its speeds and times, or use a larger --dt)")


def resample(stream: TimedStream, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The grid ``t0, t0 + dt, ...`` over the stream and the last sample received at each time ``(grid, chi_raw)``
    (NaN where that sample is not finite)."""
    tt, s = stream.t, stream.position
    if not (tt[-1] - tt[0]) >= dt:
        raise InputError(f"{stream.source}: the stream lasts {tt[-1] - tt[0]:.3g} s, less than one sample period "
                         f"({dt:g} s): nothing to smooth")
    check_samples((tt[-1] - tt[0]) / dt, dt, stream.source)
    grid = np.arange(tt[0], tt[-1] + 0.5 * dt, dt)
    idx = np.searchsorted(tt, grid, side="right") - 1  # zero-order hold: last sample received
    return grid, s[idx]


def held_at(t: np.ndarray, values: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """``values`` sampled at the times ``t`` as a real-time loop sees them at the times ``grid``: the last sample
    received (zero-order hold, as :func:`resample` holds the positions)."""
    return np.asarray(values)[np.clip(np.searchsorted(t, grid, side="right") - 1, 0, len(t) - 1)]


def stream_ref_speed(stream: TimedStream, cap: float) -> float:
    """``X2`` of a stream: its largest per-axis speed between finite samples, at least 1 mm/s, at most ``cap``."""
    ft, fs = stream.t[stream.finite], stream.position[stream.finite]
    v = np.abs(np.diff(fs, axis=0)) / np.diff(ft)[:, None]
    x2 = float(v.max()) if v.size else 0.0
    return min(max(x2, 1e-3), cap)
