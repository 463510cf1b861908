"""The paper's experiments (Sections 3.2.2 and 3.3.2) as data, and what runs them.

:mod:`.spec` reads an experiment's TOML, :mod:`.execute` runs one (:func:`run_experiment`), :mod:`.table2` computes
the paper's Table 2 indicators, :mod:`.run_files` and :mod:`.figures` write a run; :mod:`.reproduce` (every
experiment and the studies, with :mod:`.reproduction_report`) and :mod:`.sweep` (seeds and parameter grids) share
the task engine and the seed aggregation of :mod:`.tasks`; :mod:`.lanes` runs many seeds of one experiment in one
compiled kernel (:mod:`._lanes_kernel`). :mod:`.reliability` is the stress study of the guarantees (random limits
and adversarial inputs, on :mod:`._reliability_kernel`).
"""

import warnings

from .execute import REPRODUCTION_BOUNDS, ExperimentResult, check_fits, reference_signal, run_experiment
from .spec import ExperimentSpec, FilterSpec, NoiseSpec, builtin_names, load_experiment, parse_experiment
from .table2 import table2_indicators

__all__ = [
    "ExperimentSpec",
    "NoiseSpec",
    "FilterSpec",
    "ExperimentResult",
    "load_experiment",
    "parse_experiment",
    "builtin_names",
    "run_experiment",
    "check_fits",
    "reference_signal",
    "table2_indicators",
    "REPRODUCTION_BOUNDS",
]


def __getattr__(name: str):
    if name == "PAPER_BOUNDS":  # the 0.1 name, shared with a different constant of refshaper.compare.scenarios
        warnings.warn("refshaper.experiments.PAPER_BOUNDS is deprecated since 0.2.0: use "
                      "refshaper.experiments.REPRODUCTION_BOUNDS",
                      DeprecationWarning, stacklevel=2)
        return REPRODUCTION_BOUNDS
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
