"""The one input of the mission pipeline, :class:`MissionInput`: waypoints to plan, or a timed stream to resample.

Every reader's result becomes one (:func:`refshaper.missions.readers.read_input` reads any file into one;
:mod:`refshaper.missions.readers` turns each reader's own result into one), so the pipeline after the reader
(:func:`refshaper.missions.pipeline.smooth_input`) never asks which reader ran. A :class:`TimedStream` is checked
when it is made: numeric positions ``(n, 3)``, strictly increasing finite times, at least two finite samples; the
samples before the first finite one are dropped (a log starts in velocity control).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import cast

import numpy as np

from .._validation import time_vector
from ..errors import InputError
from .model import Mission

__all__ = ["MissionInput", "TimedStream"]


@dataclass(frozen=True)
class TimedStream:
    """Timed positions in (L, H, Z): a log's stream, a timed CSV, a recording (checked by :meth:`checked`).

    Attributes
    ----------
    source : str
    t : numpy.ndarray
        Strictly increasing sample times (n,), s.
    position : numpy.ndarray
        Positions (n, 3), m; NaN allowed after the first sample (held by the pipeline).
    finite : numpy.ndarray
        (n,) bool: the sample is finite on every axis.
    truth_velocity : (t, v) or None
        A logged velocity to compare the generated one with (``vehicle_local_position``).
    notes : tuple of str
    yaw : numpy.ndarray or None
        The heading per sample (n,), rad from North towards East, NaN where unknown (held by the pipeline), when
        the input has one (a log's setpoint yaw, a bag's orientation): the reference then has a heading channel.
    info : dict
        What a writer of the result needs from the input (a log's clock ``stamp0_ns``, a bag's ``rosbag``: its first
        stamp, frame and yaw); the result's ``info`` holds it.
    """

    source: str
    t: np.ndarray
    position: np.ndarray
    finite: np.ndarray
    truth_velocity: tuple[np.ndarray, np.ndarray] | None = None
    notes: tuple[str, ...] = field(default_factory=tuple)
    info: dict = field(default_factory=dict)
    yaw: np.ndarray | None = None

    @classmethod
    def checked(cls, t, samples, *, source: str = "<stream>",
                truth_velocity: tuple[np.ndarray, np.ndarray] | None = None,
                notes: tuple[str, ...] = (), info: dict | None = None, yaw=None) -> TimedStream:
        """The stream of ``(t, samples)``, refused in one line when it is not one (module docstring)."""
        try:
            s = np.array(samples, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError(f"{source}: samples must be numeric") from None
        if s.ndim != 2 or s.shape[0] < 2 or s.shape[1] != 3:
            raise InputError(f"{source}: need a (n >= 2, 3) array of positions, got shape {s.shape}")
        tt = time_vector(f"{source}: t", t, s.shape[0])
        finite = cast(np.ndarray, np.isfinite(s).all(axis=1))  # all() over an axis: an array, not a numpy bool
        if finite.sum() < 2:
            raise InputError(f"{source}: fewer than two finite samples: nothing to smooth")
        first = int(np.argmax(finite))
        heading = None
        if yaw is not None:
            try:
                heading = np.array(yaw, dtype=np.float64).reshape(-1)
            except (TypeError, ValueError):
                raise InputError(f"{source}: yaw must be numeric") from None
            if heading.shape != (s.shape[0],):
                raise InputError(f"{source}: yaw needs one value per sample ({s.shape[0]}), got {heading.size}")
            if np.isinf(heading).any() or (np.abs(heading[np.isfinite(heading)]) > 1e3).any():
                raise InputError(f"{source}: yaw must be finite angles in radians (NaN where unknown)")
            heading = heading[first:]
            heading = heading if np.isfinite(heading).any() else None
        return cls(source, tt[first:], s[first:], finite[first:], truth_velocity, tuple(notes), dict(info or {}),
                   heading)


@dataclass(frozen=True)
class MissionInput:
    """What the pipeline smooths: exactly one of a waypoint ``mission`` (planned within the limits) and a timed
    ``stream`` (resampled as a real-time loop sees it)."""

    source: str
    mission: Mission | None = None
    stream: TimedStream | None = None

    def __post_init__(self) -> None:
        if (self.mission is None) == (self.stream is None):
            raise InputError("a MissionInput holds a mission or a timed stream, exactly one of them")

    @property
    def kind(self) -> str:
        """``"waypoints"`` or ``"stream"``."""
        return "waypoints" if self.mission is not None else "stream"

    @classmethod
    def from_mission(cls, mission: Mission) -> MissionInput:
        """A waypoint mission (any reader of :mod:`refshaper.missions.readers`)."""
        if not isinstance(mission, Mission):
            raise InputError(f"smooth_mission needs a Mission, got {type(mission).__name__}")
        return cls(mission.source, mission=mission)

    @classmethod
    def from_samples(cls, t, samples, *, source: str = "<stream>",
                     truth_velocity: tuple[np.ndarray, np.ndarray] | None = None,
                     notes: tuple[str, ...] = (), info: dict | None = None, yaw=None) -> MissionInput:
        """Timed positions, and optionally headings (:meth:`TimedStream.checked`)."""
        stream = TimedStream.checked(t, samples, source=source, truth_velocity=truth_velocity, notes=notes, info=info,
                                     yaw=yaw)
        return cls(stream.source, stream=stream)
