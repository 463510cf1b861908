"""Exception types of refshaper.

Every error that bad input can cause is a :class:`RefshaperError` (a ``ValueError``) whose message is one
line saying what is wrong and what to do. The command-line interface turns these into a one-line message
and exit code 2.
"""

from __future__ import annotations

__all__ = [
    "RefshaperError",
    "InputError",
    "BoundsError",
    "StabilityError",
    "FlightModeError",
    "OutputError",
]


class RefshaperError(ValueError):
    """Base class of all errors raised for bad input or impossible requests."""


class InputError(RefshaperError):
    """A signal, array, file or option is malformed (wrong shape, NaN, non-monotonic time, ...)."""


class BoundsError(RefshaperError):
    """A set of limits is inconsistent, or the synthesis inequalities (32)-(35) have no solution."""


class StabilityError(RefshaperError):
    """The fixed integration step is too large for the explicit scheme to be stable."""


class FlightModeError(RefshaperError):
    """The UAV left the flight mode (``V <= 0`` or ``|theta| >= pi/2``), where model (1) is singular."""


class OutputError(RefshaperError):
    """An output could not be written (the disk full, a file-size limit, permissions): nothing was written, and an
    existing output is unchanged (:func:`refshaper.output.atomic.output_directory`)."""
