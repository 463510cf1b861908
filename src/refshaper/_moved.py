"""Modules moved in 0.3.0 (the concept rooms, ``docs/architecture.md``): their 0.2 import path keeps working for one
release, with a :class:`DeprecationWarning` naming the new one.

:data:`MOVED` is the one table of the moves (``CHANGELOG.md`` 0.3.0 lists the same). :class:`MovedFinder`, put on
``sys.meta_path`` by ``refshaper/__init__.py``, answers an import of an old path with the new module itself, so
``refshaper.html_report is refshaper.output.html`` and a monkeypatch on either name patches both. No file is left
at an old path (the package root keeps its handful of modules). Private modules (``_kernels.*``, ``_markdown``)
moved without an alias.

Examples
--------
>>> import importlib, warnings
>>> import refshaper.output.atomic
>>> with warnings.catch_warnings():
...     warnings.simplefilter("ignore", DeprecationWarning)
...     old = importlib.import_module("refshaper.atomic_output")
>>> old is refshaper.output.atomic
True
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import warnings
from types import ModuleType

__all__ = ["MOVED", "SPLIT", "MovedFinder", "install"]

#: Old module -> new module, both relative to ``refshaper``.
MOVED = {
    # output/: what the commands write
    "atomic_output": "output.atomic",
    "html_report": "output.html",
    "plotting": "output.plots",
    "table_files": "output.tables",
    "dataframes": "output.dataframes",
    # experiments/: the stress study of the guarantees
    "reliability": "experiments.reliability",
    # missions/: the pipeline one way (readers/, plan/, the pipeline's steps)
    "missions.smooth": "missions",
    "missions.timing": "missions.plan",
    "missions.limits_report": "missions.limits_check",
    "missions.csv_waypoints": "missions.readers.csv_waypoints",
    "missions.qgc_plan": "missions.readers.qgc_plan",
    "missions.wpl": "missions.readers.wpl",
    "missions.mavlink": "missions.readers.mavlink",
    "missions.ulog": "missions.readers.ulog",
    "missions.trajectory_csv": "missions.readers.trajectory_csv",
    "missions.geodetic": "missions.readers.geodetic",
    # vehicles/: the models a reference is flown by
    "plant": "vehicles.plant",
    "controller": "vehicles.controller",
    "closed_loop": "vehicles.closed_loop",
    "multicopter": "vehicles.multicopter",
    "vehicle": "vehicles.vehicle",
    # methods/: one room per method family
    "tracker": "methods.tracker",
    "generator": "methods.generator.generator",
    "gains": "methods.generator.gains",
    "synthesis": "methods.generator.synthesis",
    "sigmoid": "methods.generator.sigmoid",
    "steady_state": "methods.generator.steady_state",
    "bounds": "methods.generator.bounds",
    "constraints": "methods.generator.constraints",
    "filters": "methods.lowpass.filters",
    "baselines": "methods.baselines",
    "baselines.hgo": "methods.baselines.hgo",
    "baselines.levant": "methods.baselines.levant",
    "baselines.han_td": "methods.baselines.han_td",
    "baselines.kalman": "methods.baselines.kalman",
    "baselines.lowpass_fd": "methods.baselines.lowpass_fd",
    "baselines.sqrt_shaper": "methods.baselines.sqrt_shaper",
    "baselines.ruckig_online": "methods.baselines.ruckig_online",
    # contract/: what every method is and returns
    "estimator": "contract",
    "series": "contract.series",
    "integrators": "contract.integrators",
}

#: Old module -> the new modules its names are now spread over (the old path is a module that reads them there).
SPLIT = {
    "wrappers": ("contract.wrappers", "methods.lowpass.prefiltered"),
    "batch": ("methods.generator.generator_batch", "methods.lowpass.filters_batch", "vehicles.closed_loop", "contract.channels"),
}

_ROOT = __name__.rpartition(".")[0]


class MovedFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds an old module path of :data:`MOVED` and loads it as the new module (with a DeprecationWarning)."""

    def find_spec(self, fullname: str, path=None, target=None) -> importlib.machinery.ModuleSpec | None:
        root, _, rest = fullname.partition(".")
        if root != _ROOT or (rest not in MOVED and rest not in SPLIT):
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        old = spec.name.partition('.')[2]
        if old in SPLIT:
            parts = [f"{_ROOT}.{m}" for m in SPLIT[old]]
            warnings.warn(f"{spec.name} is deprecated since 0.3.0 and will be removed in 0.4.0: its names are in "
                          f"{', '.join(parts)}", DeprecationWarning, stacklevel=2)
            return _Split(spec.name, [importlib.import_module(m) for m in parts])
        new = f"{_ROOT}.{MOVED[old]}"
        # stacklevel 2 is the importing line: the warnings module skips the import system's own frames
        warnings.warn(f"{spec.name} is deprecated since 0.3.0 and will be removed in 0.4.0: import {new}",
                      DeprecationWarning, stacklevel=2)
        module = importlib.import_module(new)
        spec.loader_state = module.__spec__  # the import system sets this alias spec on the module: keep its own
        return module

    def exec_module(self, module: ModuleType) -> None:
        if isinstance(module, _Split):
            return
        alias = module.__spec__
        if alias is not None and alias.loader_state is not None:
            module.__spec__ = alias.loader_state


class _Split(ModuleType):
    """An old module whose names moved to several modules: each name is read from the first that has it."""

    def __init__(self, name: str, parts: list[ModuleType]) -> None:
        super().__init__(name)
        self._parts = parts
        self.__all__ = [n for m in parts for n in getattr(m, "__all__", ())]

    def __getattr__(self, name: str):
        for m in self.__dict__.get("_parts", ()):
            try:
                return getattr(m, name)
            except AttributeError:
                continue
        raise AttributeError(f"module {self.__name__!r} has no attribute {name!r}")


def install() -> None:
    """Put one :class:`MovedFinder` on ``sys.meta_path`` (idempotent)."""
    if not any(isinstance(f, MovedFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, MovedFinder())  # before the path finder: an aliased package's submodules too
