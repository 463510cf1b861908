"""Scenarios of the comparison: a sampled input, the truth (signal and derivatives) and the limits.

Every scenario carries a *training twin*: a different signal of the same kind (another noise seed,
another polyline, other phases, or the first half of a real record) on which the tunable parameters
of every method are chosen (:mod:`.tuning`); the metrics are computed on the scenario itself.

=============== =================================================================================
name            what
=============== =================================================================================
``paper_clean`` the polyline (38), 0-25 s, sampled at 100 Hz
``paper_noisy`` (38) plus the paper's noise: normal, zero mean, variance 0.1, one draw per 10 ms sample
``sine_clean``  a sum of three sinusoids per axis (known derivatives), 0-30 s at 100 Hz
``sine_noisy``  the same plus the paper's noise
``tum``         TUM RGB-D freiburg1_xyz motion-capture positions (100 Hz), truth by a smoothing spline
``mission_*``   each readable mission of ``missions/``, flown at the plan's cruise speed (100 Hz)
``follow_*``    a leader on a 20 m circle heard at 4 Hz (``follow_circle``) or 0.2 s late (``follow_circle_late``),
                followed at 100 Hz: the held last message for every method, its stamp for those that take stamps
``input``       a user's CSV (``t,x,y,z`` and optional ``vx,vy,vz``) or a topic of a ROS bag, via ``--input``
=============== =================================================================================

By kind, one module each: :mod:`.scenario` (the case, the shared limits and noise), :mod:`.synthetic`,
:mod:`.literature`, :mod:`.recorded`, :mod:`.follow` and :mod:`.truth` (the spline truth of a record); this package is the catalogue
(:data:`SCENARIO_NAMES`, :func:`build`).
"""

from __future__ import annotations

import warnings
from pathlib import Path

from ...errors import InputError
from .follow import follow
from .literature import mojallizadeh, pynumdiff
from .recorded import (MAX_RECORD_BYTES, MAX_RECORD_MAGNITUDE, MAX_RECORD_SAMPLES, MIN_RECORD_INTERVAL, MIN_RECORD_SPEED,
                       BagInput, from_bag, from_csv, input_limits, missions, tum)
from .scenario import COMPARISON_BOUNDS, NOISE_VARIANCE, SAMPLE_PERIOD, Scenario, bounds_of, data_dir
from .synthetic import TIGHT_LIMITS, paper, random_polyline, sine
from .truth import derive_bounds, reference_derivatives

__all__ = [
    "Scenario",
    "COMPARISON_BOUNDS",
    "NOISE_VARIANCE",
    "SAMPLE_PERIOD",
    "SCENARIO_NAMES",
    "data_dir",
    "build",
    "build_all",
    "paper",
    "sine",
    "pynumdiff",
    "mojallizadeh",
    "bounds_of",
    "TIGHT_LIMITS",
    "NOISY_SCENARIOS",
    "tum",
    "missions",
    "from_csv",
    "from_bag",
    "BagInput",
    "reference_derivatives",
    "random_polyline",
    "derive_bounds",
    "follow",
    "input_limits",
    "MAX_RECORD_BYTES",
    "MAX_RECORD_SAMPLES",
    "MAX_RECORD_MAGNITUDE",
    "MIN_RECORD_INTERVAL",
    "MIN_RECORD_SPEED",
]

#: Scenario names accepted by :func:`build` ("missions" expands to one scenario per readable file).
SCENARIO_NAMES = ("paper_clean", "paper_noisy", "paper_tight_clean", "paper_tight_noisy", "sine_clean", "sine_noisy",
                  "pynumdiff_sine_clean", "pynumdiff_sine_noisy", "pynumdiff_triangle_clean",
                  "pynumdiff_triangle_noisy", "mojallizadeh_sin", "tum", "missions", "follow_circle",
                  "follow_circle_late")

#: Scenarios whose input carries synthetic noise: run over several seeds (noise redrawn).
NOISY_SCENARIOS = ("paper_noisy", "paper_tight_noisy", "sine_noisy", "pynumdiff_sine_noisy",
                   "pynumdiff_triangle_noisy", "mojallizadeh_sin")


def build(name: str, *, seed: int = 0, data: Path | None = None, input_path=None,
          vehicle=None) -> tuple[list[Scenario], list[str]]:
    """Scenarios for ``name`` (one of :data:`SCENARIO_NAMES`, ``input`` or ``all``) and notes on skipped ones.

    ``vehicle`` (a :class:`refshaper.vehicles.vehicle.Vehicle`) sets the limits of the ``input`` scenario; without
    it they are derived from the record (:func:`derive_bounds`).
    """
    if name == "all":
        return build_all(seed=seed, data=data, input_path=input_path, vehicle=vehicle)
    if name == "input":
        if input_path is None:
            raise InputError("--scenario input needs --input FILE.csv")
        if isinstance(input_path, BagInput):
            return [from_bag(input_path, seed=seed, vehicle=vehicle)], []
        return [from_csv(input_path, seed=seed, vehicle=vehicle)], []
    if name in ("paper_clean", "paper_noisy", "paper_tight_clean", "paper_tight_noisy"):
        return [paper(noisy=name.endswith("noisy"), seed=seed, tight="tight" in name)], []
    if name.startswith("pynumdiff_"):
        _, signal, kind = name.split("_")
        return [pynumdiff(signal, noisy=kind == "noisy", seed=seed)], []
    if name == "mojallizadeh_sin":
        return [mojallizadeh(seed=seed)], []
    if name in ("follow_circle", "follow_circle_late"):
        return [follow(latency=0.2 if name.endswith("late") else 0.0)], []
    if name == "sine_clean":
        return [sine(noisy=False, seed=seed)], []
    if name == "sine_noisy":
        return [sine(noisy=True, seed=seed)], []
    if name == "tum":
        try:
            return [tum(data=data, seed=seed)], []
        except FileNotFoundError as exc:
            return [], [f"tum: skipped, data file {exc} is absent (give the data folder with --data-dir or REFSHAPER_DATA_DIR)"]
    if name == "missions" or name.startswith("mission_"):
        try:
            found, skipped = missions(data=data)
        except FileNotFoundError as exc:
            return [], [f"missions: skipped, folder {exc} is absent (give the data folder with --data-dir or REFSHAPER_DATA_DIR)"]
        if name != "missions":
            names = [s.name for s in found]
            found = [s for s in found if s.name == name]
            if not found:
                raise InputError(f"no readable mission scenario named {name!r}: choose one of {', '.join(names)}")
        return found, skipped
    raise InputError(f"unknown scenario {name!r}: choose one of {', '.join(SCENARIO_NAMES + ('input', 'all'))}")


def build_all(*, seed: int = 0, data: Path | None = None, input_path=None,
              vehicle=None) -> tuple[list[Scenario], list[str]]:
    """Every scenario (plus ``input`` when a file is given)."""
    out, notes = [], []
    for name in SCENARIO_NAMES + (("input",) if input_path is not None else ()):
        s, n = build(name, seed=seed, data=data, input_path=input_path, vehicle=vehicle)
        out += s
        notes += n
    return out, notes


def __getattr__(name: str):
    if name == "PAPER_BOUNDS":  # the 0.1 name, shared with a different constant of refshaper.experiments
        warnings.warn("refshaper.compare.scenarios.PAPER_BOUNDS is deprecated since 0.2.0: use "
                      "refshaper.compare.scenarios.COMPARISON_BOUNDS",
                      DeprecationWarning, stacklevel=2)
        return COMPARISON_BOUNDS
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
