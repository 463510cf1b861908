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

__all__ = ["MOVED", "MovedFinder", "install"]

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
    # vehicles/: the models a reference is flown by
    "plant": "vehicles.plant",
    "controller": "vehicles.controller",
    "closed_loop": "vehicles.closed_loop",
    "multicopter": "vehicles.multicopter",
    # methods/: the tracker's room
    "tracker": "methods.tracker",
}

_ROOT = __name__.rpartition(".")[0]


class MovedFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds an old module path of :data:`MOVED` and loads it as the new module (with a DeprecationWarning)."""

    def find_spec(self, fullname: str, path=None, target=None) -> importlib.machinery.ModuleSpec | None:
        root, _, rest = fullname.partition(".")
        if root != _ROOT or rest not in MOVED:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        new = f"{_ROOT}.{MOVED[spec.name.partition('.')[2]]}"
        # stacklevel 2 is the importing line: the warnings module skips the import system's own frames
        warnings.warn(f"{spec.name} is deprecated since 0.3.0 and will be removed in 0.4.0: import {new}",
                      DeprecationWarning, stacklevel=2)
        module = importlib.import_module(new)
        spec.loader_state = module.__spec__  # the import system sets this alias spec on the module: keep its own
        return module

    def exec_module(self, module: ModuleType) -> None:
        alias = module.__spec__
        if alias is not None and alias.loader_state is not None:
            module.__spec__ = alias.loader_state


def install() -> None:
    """Put one :class:`MovedFinder` on ``sys.meta_path`` (idempotent)."""
    if not any(isinstance(f, MovedFinder) for f in sys.meta_path):
        sys.meta_path.append(MovedFinder())
