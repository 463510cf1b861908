"""Marked blocks of a Markdown file, ``<!-- NAME:begin --> ... <!-- NAME:end -->``, that a command or a benchmark
rewrites while the text around them stays as written (``refshaper compare --docs``, ``benchmarks/*.py``)."""

from __future__ import annotations

import os
import re
from pathlib import Path

from ..errors import InputError

__all__ = ["replace_block"]


def replace_block(path: str | os.PathLike, marker: str, text: str, *, append: bool = True,
                  heading: str | None = None) -> None:
    """Replace the text between ``<!-- marker:begin -->`` and ``<!-- marker:end -->`` of the file at ``path``.

    Parameters
    ----------
    path : path-like
        The Markdown file (created when ``append`` and it does not exist).
    marker : str
        The block's name.
    text : str
        The new content of the block (without the markers).
    append : bool
        Where the file has no such block: append one at its end (``True``), else raise :class:`InputError`.
    heading : str, optional
        A heading written before an appended block.
    """
    p = Path(path)
    doc = p.read_text(encoding="utf-8") if p.exists() or not append else ""
    block = f"<!-- {marker}:begin -->\n{text}\n<!-- {marker}:end -->"
    pattern = rf"<!-- {re.escape(marker)}:begin -->.*?<!-- {re.escape(marker)}:end -->"
    if re.search(pattern, doc, flags=re.S):
        doc = re.sub(pattern, lambda m: block, doc, flags=re.S)
    elif append:
        doc = doc.rstrip() + "\n\n" + (f"{heading}\n\n" if heading else "") + block + "\n"
    else:
        raise InputError(f"{p} has no <!-- {marker}:begin --> ... <!-- {marker}:end --> block to rewrite")
    p.write_text(doc, encoding="utf-8")
