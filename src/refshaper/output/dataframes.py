"""Results as pandas DataFrames: the one place that builds them (pandas imported when a frame is made).

Every result with time series has a ``to_dataframe()`` that calls :func:`frame` with its columns; the column names
and units are documented once, in ``docs/data.md``. Needs the ``data`` extra: ``pip install "refshaper[data]"``.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import numpy as np

from .._optional import import_optional

__all__ = ["frame", "axis_columns", "pandas"]


def pandas():
    """The pandas module, or a one-line error naming the extra that installs it."""
    return import_optional("pandas", extra="data")


def axis_columns(name: str, values, axes: Iterable) -> dict[str, np.ndarray]:
    """``{f"{name}_{a}": values[:, j]}`` for the axes ``a`` of a (n, n_axes) array; nothing for None."""
    if values is None:
        return {}
    v = np.asarray(values)
    return {f"{name}_{a}": v[:, j] for j, a in enumerate(axes)}


def frame(columns: Mapping[str, object]):
    """A :class:`pandas.DataFrame` with ``columns`` in their order (name -> 1-D array or scalar)."""
    return pandas().DataFrame(dict(columns))
