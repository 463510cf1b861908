"""Table files of the commands in another format: ``--format parquet`` turns every CSV table of an output folder
into a Parquet file of the same name, with the same columns and values (``docs/data.md``).

pandas and pyarrow are imported when a table is converted: ``pip install "refshaper[data]"``.
"""

from __future__ import annotations

import os
from pathlib import Path

from .._optional import import_optional

__all__ = ["FORMATS", "check_format", "convert_tables"]

#: The table formats of the commands' ``--format``.
FORMATS = ("csv", "parquet")


def check_format(fmt: str) -> None:
    """Refuse, before any work, a format whose packages are missing (one line naming the extra)."""
    if fmt == "parquet":
        import_optional("pandas", extra="data")
        import_optional("pyarrow", extra="data")


def convert_tables(folder: str | os.PathLike, fmt: str) -> list[Path]:
    """Rewrite every ``*.csv`` under ``folder`` as ``fmt`` (``"csv"``: nothing to do); return the files written.

    The CSV is read back with pandas (numbers as float64 or int64, text as strings, empty cells as missing) and
    written with pyarrow, so a Parquet file holds the values the CSV held, to the digits the CSV was written with.
    """
    if fmt == "csv":
        return []
    if fmt != "parquet":
        raise ValueError(f"unknown table format {fmt!r}")
    pd = import_optional("pandas", extra="data")
    import_optional("pyarrow", extra="data")
    written = []
    for path in sorted(Path(folder).rglob("*.csv")):
        target = path.with_suffix(".parquet")
        pd.read_csv(path).to_parquet(target, index=False, engine="pyarrow")
        path.unlink()
        written.append(target)
    return written
