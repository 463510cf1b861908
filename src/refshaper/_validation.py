"""Input checks shared by every public function: one place, one wording."""

from __future__ import annotations

import math

import numpy as np

from .errors import InputError

#: Shortest and longest interval between two samples, s, that an estimator integrates (batch or streaming). Below
#: 1 ns the derivative estimates divide by nearly nothing (5e-324 s gave divisions by zero); above 1e9 s (32 years)
#: an interval is not a gap but a clock in other units, and the one-step methods overflow (at about 1e60 s).
MIN_INTERVAL = 1e-9
MAX_INTERVAL = 1e9


def positive_finite(name: str, value, *, error=InputError) -> float:
    """Return ``value`` as a float, or raise ``error`` if it is not a finite number > 0."""
    v = finite(name, value, error=error)
    if v <= 0.0:
        raise error(f"{name} must be > 0, got {v!r}")
    return v


def finite(name: str, value, *, error=InputError) -> float:
    """Return ``value`` as a float, or raise ``error`` if it is not a finite number."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise error(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise error(f"{name} must be finite, got {v!r}")
    return v


def choice(name: str, value, choices: tuple[str, ...], *, error=InputError) -> str:
    """Return ``value`` if it is one of the strings ``choices``, else raise ``error`` naming them (``'a' or 'b'``
    for two, ``one of 'a', 'b', 'c'`` for more)."""
    if isinstance(value, str) and value in choices:
        return choices[choices.index(value)]
    names = [repr(c) for c in choices]
    allowed = " or ".join(names) if len(names) == 2 else "one of " + ", ".join(names)
    raise error(f"{name} must be {allowed}, got {value!r}")


def axis_limit(name: str, value, *, negative: bool = False, error=InputError) -> float | tuple[float, ...]:
    """Return a limit given as one number (a float) or one number per axis (a tuple of floats).

    Parameters
    ----------
    name : str
        The parameter's name, for the message.
    value : float or sequence of float
        The limit.
    negative : bool
        Whether the limit is a lower bound (every value finite and < 0) rather than an upper one (finite and > 0).
    error : type
        The exception raised for a bad limit.

    Returns
    -------
    float or tuple of float
        A float for a scalar, a tuple of floats for a sequence (hashable, JSON-friendly in a description).
    """
    if not isinstance(value, (list, tuple, np.ndarray)) or (isinstance(value, np.ndarray) and value.ndim == 0):
        if not negative:
            return positive_finite(name, value, error=error)
        v = finite(name, value, error=error)
        if v >= 0.0:
            raise error(f"{name} must be < 0, got {v!r}")
        return v
    try:
        a = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise error(f"{name} must be a number or one number per axis, got {value!r}") from None
    if a.ndim > 1 or a.size == 0:
        raise error(f"{name} must be a number or one number per axis, got {value!r}")
    ok = np.isfinite(a) & ((a < 0.0) if negative else (a > 0.0))
    if not ok.all():
        raise error(f"{name} must be finite and {'< 0' if negative else '> 0'} on every axis, got {a.tolist()}")
    return tuple(float(v) for v in a)


def axis_limits_length(**limits) -> int | None:
    """The common number of axes of the limits given one value per axis (None when every one is a scalar).

    Raises :class:`~refshaper.errors.InputError` when two of them give different numbers of values.
    """
    sized = {k: len(v) for k, v in limits.items() if isinstance(v, tuple)}
    if len(set(sized.values())) > 1:
        raise InputError("the per-axis limits have different lengths: "
                         + ", ".join(f"{k} {n}" for k, n in sized.items()))
    return next(iter(sized.values()), None)


def limit_per_axis(name: str, value: float | tuple[float, ...], n_axes: int) -> np.ndarray:
    """A limit of :func:`axis_limit` as one float64 value per axis of a signal with ``n_axes`` axes."""
    if isinstance(value, tuple):
        if len(value) != n_axes:
            raise InputError(f"{name} has {len(value)} values for a signal with {n_axes} axes")
        return np.array(value, dtype=np.float64)
    return np.full(n_axes, float(value))

def signal_2d(name: str, values, *, n_axes: int | None = None, min_samples: int = 1) -> np.ndarray:
    """Return ``values`` as a C-contiguous float64 array of shape (n_samples, n_axes).

    A 1-D array is taken as one axis. NaN or inf anywhere is refused, naming the first bad sample.
    """
    try:
        a = np.array(values, dtype=np.float64, order="C")
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a numeric array of shape (n_samples, n_axes)") from None
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2:
        raise InputError(f"{name} must have shape (n_samples, n_axes), got an array with {a.ndim} dimensions")
    if a.shape[0] < min_samples:
        raise InputError(f"{name} needs at least {min_samples} sample(s), got {a.shape[0]}")
    if a.shape[1] < 1:
        raise InputError(f"{name} has no axes (shape {a.shape})")
    if n_axes is not None and a.shape[1] != n_axes:
        raise InputError(f"{name} has {a.shape[1]} axes, expected {n_axes}")
    # a sum is finite only if every value is (a NaN or inf propagates), and costs less than isfinite over the
    # array; when it is not (or overflowed), look for the first bad value
    if not np.isfinite(a.sum()) and not np.isfinite(a).all():
        row, col = np.argwhere(~np.isfinite(a))[0]
        raise InputError(
            f"{name} has a non-finite value ({a[row, col]}) at sample {row}, axis {col}: "
            "clean the signal, or pass nan_policy='hold' (the last valid sample is held)"
        )
    return a


def vector(name: str, values, n_axes: int) -> np.ndarray:
    """Return ``values`` as a finite float64 vector of length ``n_axes`` (a scalar is broadcast)."""
    try:
        a = np.array(values, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be numeric") from None
    if a.size == 1 and n_axes != 1:
        a = np.full(n_axes, a[0])
    if a.size != n_axes:
        raise InputError(f"{name} has {a.size} values, expected {n_axes} (one per axis)")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be finite, got {a.tolist()}")
    return np.ascontiguousarray(a)


def time_vector(name: str, t, n_samples: int) -> np.ndarray:
    """Return sample times as float64, strictly increasing and finite, of length ``n_samples``."""
    try:
        a = np.array(t, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a numeric vector of sample times") from None
    if a.size != n_samples:
        raise InputError(f"{name} has {a.size} times for {n_samples} samples")
    if not np.all(np.isfinite(a)):
        k = int(np.flatnonzero(~np.isfinite(a))[0])
        raise InputError(f"{name} has a non-finite time at sample {k}")
    d = np.diff(a)
    if np.any(d <= 0):
        k = int(np.flatnonzero(d <= 0)[0]) + 1
        raise InputError(
            f"{name} is not strictly increasing at sample {k} ({float(a[k - 1])!r} then {float(a[k])!r}): sort or de-duplicate the samples"
        )
    if np.any(d < MIN_INTERVAL) or np.any(d > MAX_INTERVAL):
        k = int(np.flatnonzero((d < MIN_INTERVAL) | (d > MAX_INTERVAL))[0]) + 1
        raise InputError(f"{name}: samples {k - 1} and {k} are {float(d[k - 1]):g} s apart, outside the "
                         f"[{MIN_INTERVAL:g}, {MAX_INTERVAL:g}] s an estimator integrates: resample or split the signal")
    return a


def bad_cell(source, line: int, column: str, text: str) -> InputError:
    """The one refusal of a table cell that is not a finite number, worded the same by every reader (a mission's CSV,
    a trajectory, a record of ``compare --input``): the file, its line (the header is line 1), the column."""
    shown = text.strip()[:20]
    try:
        float(shown)
    except ValueError:
        return InputError(f"{source}: line {line}: column {column} = {shown!r} is not a number")
    return InputError(f"{source}: line {line}: column {column} is not finite ({shown}): remove the sample or fill "
                      "it in")


def cells(source, line: int, header, row, columns) -> list[float]:
    """The finite numbers of ``row`` in the given column indices, or :func:`bad_cell`'s refusal of the first cell
    that is not one (``header[j]`` names column ``j``); every CSV reader reads its numbers through this."""
    values = []
    for j in columns:
        try:
            v = float(row[j])
        except ValueError:
            raise bad_cell(source, line, header[j], row[j]) from None
        if not math.isfinite(v):
            raise bad_cell(source, line, header[j], row[j])
        values.append(v)
    return values


def axis_count(name: str, value) -> int:
    """A number of axes: a whole number >= 1 (not a bool, not a float)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise InputError(f"{name} must be a whole number of axes >= 1 (or None: the first sample's length), "
                         f"got {value!r}")
    return int(value)


def sample_vector(name: str, values, n_axes: int | None = None) -> np.ndarray:
    """One sample as a float64 vector (non-finite values allowed: the caller's NaN policy decides).

    A sample is one real number per axis: a 1-D sequence or array of ints or floats (a scalar for one axis).
    Refuses anything else (strings, ``None``, booleans, complex numbers, ragged or nested sequences, arrays of
    more than one dimension), and a length other than ``n_axes`` (no broadcasting of a single value); with
    ``n_axes=None`` any length >= 1 is accepted.
    """
    try:
        a = np.asarray(values)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a numeric vector (one number per axis), got a ragged "
                         f"{type(values).__name__}") from None
    if a.dtype.kind not in "iuf":
        got = {"b": "booleans", "c": "complex numbers", "U": "text", "S": "bytes", "O": "objects"}.get(a.dtype.kind,
                                                                                                          str(a.dtype))
        raise InputError(f"{name} must be a numeric vector (one real number per axis), got {got} ({str(values)[:40]})")
    if a.ndim > 1:
        raise InputError(f"{name} must be a numeric vector (one value per axis, 1-D), got an array of shape {a.shape}")
    a = a.astype(np.float64).reshape(-1)
    if a.size == 0:
        raise InputError(f"{name} has no values: give one per axis")
    if n_axes is not None and a.size != n_axes:
        raise InputError(f"{name} has {a.size} values, expected {n_axes} (one per axis)")
    return a
