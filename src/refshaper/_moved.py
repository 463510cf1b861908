"""Old import paths of modules that moved in 0.3.0, kept for one release with a :class:`DeprecationWarning`.

``import refshaper.tracker`` (a module of 0.2) still works: a finder on :data:`sys.meta_path`, installed by
``refshaper/__init__.py``, answers the old name with the module now at the new path (the same module object, so
every name and every patch of it is shared) and warns once, naming the new path. :data:`MOVED` is the one list of
moves (CHANGELOG 0.3.0 lists them too); nothing else in the package uses the old paths. The shims go in 0.4.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import warnings
from types import ModuleType

__all__ = ["MOVED", "install"]

#: Old module path -> the module that holds its public names now.
MOVED: dict[str, str] = {
    "refshaper.tracker": "refshaper.methods.tracker",
}


class _Alias(importlib.abc.Loader):
    """Loads an old path as the module at its new path."""

    def __init__(self, old: str, new: str) -> None:
        self.old, self.new = old, new

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        warnings.warn(f"{self.old} is deprecated since 0.3.0 and goes in 0.4: import {self.new}", DeprecationWarning,
                      stacklevel=2)  # warnings skips importlib's frames: the import statement
        return importlib.import_module(self.new)

    def exec_module(self, module: ModuleType) -> None:
        """Nothing to run: the module is the one already imported at its new path."""


class _MovedFinder(importlib.abc.MetaPathFinder):
    """Finds the old paths of :data:`MOVED` (and nothing else)."""

    def find_spec(self, fullname: str, path=None, target=None) -> importlib.machinery.ModuleSpec | None:
        new = MOVED.get(fullname)
        return None if new is None else importlib.util.spec_from_loader(fullname, _Alias(fullname, new))


def install() -> None:
    """Put the finder on :data:`sys.meta_path` (once)."""
    if not any(isinstance(f, _MovedFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, _MovedFinder())
