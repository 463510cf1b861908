"""Layouts declared once: a kernel's state rows and parameter slots, named in one place.

A kernel works on a float64 state array of shape ``(N_STATE, n_axes)`` and a float64 parameter vector ``p``; both
are read by index. Those indices used to be numbered by hand in the kernel and the names typed again elsewhere; here
each row (or block of rows) and each parameter slot is declared once, on one line that binds the module constant
numba reads and records its offset, size, label and meaning::

    _s = Declaration("state")
    P = _s.add("P", doc="position output")              # 0
    PK = _s.add("PK", size=16, doc="covariance")        # 1 .. 16
    N_STATE = _s.size                                   # 17
    STATE = _s.done(globals())                          # the Layout, checked against the module's constants

or, for a short layout, in one statement (the names bound and declared side by side, checked by ``done``)::

    X, DX, HELD = _s.rows(X="position estimate", DX="velocity estimate", HELD="the last sample")

Offsets are never typed: each declaration takes the next free one. The kernel reads the plain ``int`` constants
(numba freezes module constants into the compiled code, so the on-disk cache keeps working); the Python side reads
the :class:`Layout`: :attr:`Layout.names` (one label a row, blocks as ``label0, label1, ...``), :meth:`Layout.offset`,
:meth:`Layout.pack` (a parameter vector from keyword values, every slot given exactly once) and :meth:`Layout.as_dict`
(plain data, for a generated C header or a table). :meth:`Declaration.done` refuses a module constant that does not
hold its declared offset, so the two spellings of a name cannot drift apart.

A layout lives in the kernel module that owns the rows, or in its own ``_<method>_layout.py`` beside the kernels of
a method split over several files. The numba cache caveat of ``docs/architecture.md`` applies: a kernel compiled
with a layout's constants is not recompiled when only the layout's file changes, so delete the caches after editing
one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["Field", "Layout", "Declaration"]


@dataclass(frozen=True)
class Field:
    """One declared row (or block of ``size`` consecutive rows) of a state, or one parameter slot.

    Attributes
    ----------
    name : str
        The module constant the kernel reads (upper case), bound to ``offset``.
    label : str
        The Python-side name (state labels, :meth:`Layout.pack` keywords).
    offset, size : int
        The first index and the number of consecutive indices.
    doc : str
        What it holds.
    """

    name: str
    label: str
    offset: int
    size: int
    doc: str

    def labels(self) -> tuple[str, ...]:
        """One label per index: the label itself, or ``label0 .. label<size-1>`` for a block."""
        return (self.label,) if self.size == 1 else tuple(f"{self.label}{i}" for i in range(self.size))


@dataclass(frozen=True)
class Layout:
    """The rows of a kernel's state or the slots of its parameter vector, in order, as plain data."""

    kind: str
    fields: tuple[Field, ...]

    @property
    def size(self) -> int:
        """The number of indices (``N_STATE`` or ``N_PARAMS``)."""
        return self.fields[-1].offset + self.fields[-1].size if self.fields else 0

    @property
    def names(self) -> tuple[str, ...]:
        """One label per index, in index order."""
        return tuple(label for f in self.fields for label in f.labels())

    def field(self, name: str) -> Field:
        """The field declared as ``name`` (its constant) or with that label."""
        for f in self.fields:
            if name in (f.name, f.label):
                return f
        raise KeyError(f"no {self.kind} field {name!r}: the {self.kind} has {', '.join(f.name for f in self.fields)}")

    def offset(self, name: str) -> int:
        """The first index of the field ``name``."""
        return self.field(name).offset

    def pack(self, **values) -> np.ndarray:
        """A float64 vector of :attr:`size` with each field set from ``values`` by label (a block field from a
        sequence of its size); every field is given exactly once (a missing or unknown label is a ``KeyError``)."""
        labels = [f.label for f in self.fields]
        unknown = sorted(set(values) - set(labels))
        missing = [k for k in labels if k not in values]
        if unknown or missing:
            raise KeyError(f"{self.kind}: unknown {unknown}, missing {missing}")
        out = np.zeros(self.size)
        for f in self.fields:
            if f.size == 1:
                out[f.offset] = values[f.label]
                continue
            block = np.asarray(values[f.label], dtype=np.float64).ravel()
            if block.size != f.size:
                raise KeyError(f"{self.kind}: {f.name} takes {f.size} values, got {block.size}")
            out[f.offset:f.offset + f.size] = block
        return out

    def as_dict(self) -> dict[str, Any]:
        """``{"kind", "size", "fields": [{"name", "label", "offset", "size", "doc"}, ...]}``, plain data."""
        return {"kind": self.kind, "size": self.size,
                "fields": [{"name": f.name, "label": f.label, "offset": f.offset, "size": f.size, "doc": f.doc}
                           for f in self.fields]}


class Declaration:
    """Declares a layout field by field, each at the next free offset (module docstring)."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self._fields: list[Field] = []

    @property
    def size(self) -> int:
        """The indices declared so far (the next free offset)."""
        return self._fields[-1].offset + self._fields[-1].size if self._fields else 0

    def add(self, name: str, *, size: int = 1, label: str | None = None, doc: str = "") -> int:
        """Declare ``name`` (``size`` consecutive indices) at the next free offset and return that offset.

        ``label`` (default ``name.lower()``) is its Python-side name."""
        if not name.isidentifier() or name != name.upper():
            raise ValueError(f"{self.kind} field name must be an upper-case identifier, got {name!r}")
        if any(f.name == name for f in self._fields):
            raise ValueError(f"{self.kind} field {name} declared twice")
        if not isinstance(size, int) or size < 1:
            raise ValueError(f"{self.kind} field {name}: size must be an int >= 1, got {size!r}")
        offset = self.size
        self._fields.append(Field(name, name.lower() if label is None else label, offset, size, doc))
        return offset

    def rows(self, **fields: str | tuple[Any, ...]) -> tuple[int, ...]:
        """Declare several fields at once, in order: ``NAME="doc"`` (one index), ``NAME=(size, "doc")`` or
        ``NAME=(size, "doc", "label")``; their offsets, to bind to the same names
        (``X, DX = rows(X="position", DX="velocity")``)."""
        out = []
        for name, spec in fields.items():
            if isinstance(spec, str):
                out.append(self.add(name, doc=spec))
            else:
                out.append(self.add(name, size=int(spec[0]), doc=str(spec[1]),
                                    label=str(spec[2]) if len(spec) > 2 else None))
        return tuple(out)

    def done(self, namespace: dict[str, Any] | None = None) -> Layout:
        """The :class:`Layout`; with the module's ``globals()``, refuse a constant that does not hold its offset."""
        layout = Layout(self.kind, tuple(self._fields))
        if namespace is not None:
            wrong = [f.name for f in layout.fields if namespace.get(f.name) != f.offset]
            if wrong:
                raise ValueError(f"{self.kind}: module constants {wrong} do not hold their declared offsets")
        return layout
