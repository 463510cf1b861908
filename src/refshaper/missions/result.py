"""The one result of the mission pipeline, :class:`SmoothResult`: the smoothed reference, its limits check, the plan
and the flight, as data (the writers of :mod:`refshaper.missions.outputs` write it; nothing here writes a file)."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..methods.generator.bounds import Bounds
from ..methods.generator.gains import Gains
from ..limits import Limits
from ..output.dataframes import axis_columns, frame
from ..vehicles.vehicle import Vehicle
from .limits_check import LimitsCheck
from .model import Mission
from .plan import TimedPath
from .plan.heading import HEADING_COLUMNS, ShapedHeading

__all__ = ["SmoothResult", "REFERENCE_COLUMNS", "AXIS_NAMES"]

#: Short axis names of the columns: (L, H, Z) = (North, Up, East).
AXIS_NAMES = ("L", "H", "Z")
#: Columns of ``reference.csv``: time, the reference chi, the smoothed reference x and its first three derivatives
#: (dx, ddx, and the jerk dddx), each in (L, H, Z) = (North, Up, East), SI units, and the held flag.
REFERENCE_COLUMNS = (
    ["t"] + [f"chi_{a}" for a in AXIS_NAMES] + [f"x_{a}" for a in AXIS_NAMES] + [f"dx_{a}" for a in AXIS_NAMES]
    + [f"ddx_{a}" for a in AXIS_NAMES] + [f"dddx_{a}" for a in AXIS_NAMES] + ["held"]
)

#: The 0.2 names of the reference's rows (the paper's x1, x2, dx2) -> their names now.
_PAPER_NAMES = {"x1": "position", "x2": "velocity", "dx2": "acceleration", "report": "limits_check"}


@dataclass(frozen=True)
class SmoothResult:
    """Everything the pipeline computed (:func:`refshaper.missions.pipeline.smooth_input`).

    Attributes
    ----------
    source : str
    vehicle : Vehicle
    shaper : {"tracker", "paper"}
    limits : Limits
        The vehicle's limits the result is measured against.
    bounds : Bounds or None
        The paper's bounds the gains were synthesised for (``shaper="paper"``).
    gains : Gains or None
        The paper generator's gains (``shaper="paper"``).
    t, chi, position, velocity, acceleration, jerk : numpy.ndarray
        Time (n,), the planned reference ``chi``, the smoothed reference and its first three derivatives (n, 3) in
        (L, H, Z). The paper's names of 0.2, ``x1``, ``x2``, ``dx2``, still read these, with a DeprecationWarning.
    held : numpy.ndarray
        (n,) bool: the input sample at this time was not finite and the last valid one was used.
    limits_check : LimitsCheck
        The reference measured against the limits (``report`` in 0.2).
    mission : Mission or None
        The waypoint mission (None for a stream).
    path : TimedPath or None
        The plan within the limits (``chi``).
    polyline : TimedPath or None
        The same mission flown as the constant-speed polyline (for its duration).
    closed_loop : object or None
        :class:`refshaper.vehicles.multicopter.MulticopterResult` or
        :class:`refshaper.vehicles.closed_loop.ClosedLoopResult`.
    heading : ShapedHeading or None
        The heading reference of a mission that gives a heading (:mod:`refshaper.missions.plan.heading`); its
        columns (:data:`~refshaper.missions.plan.heading.HEADING_COLUMNS`) follow :data:`REFERENCE_COLUMNS`.
    """

    source: str
    vehicle: Vehicle
    shaper: str
    limits: Limits
    bounds: Bounds | None
    gains: Gains | None
    t: np.ndarray
    chi: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    held: np.ndarray
    limits_check: LimitsCheck
    mission: Mission | None = None
    path: TimedPath | None = None
    polyline: TimedPath | None = None
    closed_loop: Any = None
    info: dict[str, Any] = field(default_factory=dict)
    heading: ShapedHeading | None = None

    @property
    def columns(self) -> list[str]:
        """The columns of ``reference.csv`` and :meth:`to_dataframe`: :data:`REFERENCE_COLUMNS`, then the heading's
        when the mission gives one."""
        return REFERENCE_COLUMNS + (HEADING_COLUMNS if self.heading is not None else [])

    # --- the names of 0.2, for one release ---------------------------------------------------------------
    @property
    def x1(self) -> np.ndarray:
        """Deprecated since 0.3.0: :attr:`position`."""
        return _renamed(self, "x1")

    @property
    def x2(self) -> np.ndarray:
        """Deprecated since 0.3.0: :attr:`velocity`."""
        return _renamed(self, "x2")

    @property
    def dx2(self) -> np.ndarray:
        """Deprecated since 0.3.0: :attr:`acceleration`."""
        return _renamed(self, "dx2")

    @property
    def report(self) -> LimitsCheck:
        """Deprecated since 0.3.0: :attr:`limits_check` (a *report* is what a command writes)."""
        return _renamed(self, "report")

    def to_dataframe(self) -> Any:
        """The reference as a :class:`pandas.DataFrame` with the columns of ``reference.csv``
        (:data:`REFERENCE_COLUMNS`, ``docs/data.md``). Needs pandas: ``pip install "refshaper[data]"``."""
        cols: dict[str, Any] = {"t": self.t}
        for name, values in (("chi", self.chi), ("x", self.position), ("dx", self.velocity),
                             ("ddx", self.acceleration), ("dddx", self.jerk)):
            cols.update(axis_columns(name, values, AXIS_NAMES))
        cols["held"] = self.held
        if self.heading is not None:
            cols.update(zip(HEADING_COLUMNS, self.heading.columns().T))
        return frame(cols)


def _renamed(result: SmoothResult, old: str) -> Any:
    new = _PAPER_NAMES[old]
    warnings.warn(f"SmoothResult.{old} is deprecated since 0.3.0: use SmoothResult.{new}", DeprecationWarning,
                  stacklevel=3)
    return getattr(result, new)
