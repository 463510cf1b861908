"""What the benchmarks' ``main()`` share: the parser with ``--no-docs``, the facts of a block's header line (date,
Python, refshaper, load average), and printing the text and writing it into its marked block of ``docs/``
(:func:`refshaper.output.markdown.replace_block`).

Each benchmark keeps its block's name as a literal in its own source (``tests/test_provenance.py`` looks for it) and
its own header's wording; only the parts written alike are here.
"""

from __future__ import annotations

import argparse
import datetime
import math
import os
import platform
from pathlib import Path

import refshaper as rs
from refshaper.output.markdown import replace_block

#: The repository's root (the benchmarks folder's parent).
ROOT = Path(__file__).resolve().parents[1]


def parser(doc: str) -> argparse.ArgumentParser:
    """A benchmark's parser, described by the first line of its module docstring ``doc``."""
    return argparse.ArgumentParser(description=doc.splitlines()[0])


def parse(ap: argparse.ArgumentParser, argv, doc: str = "docs/tracker.md") -> argparse.Namespace:
    """Add ``--no-docs`` (print only, ``doc`` left as it is) after the benchmark's own options, and parse ``argv``."""
    ap.add_argument("--no-docs", action="store_true", help=f"print only, do not rewrite {doc}")
    return ap.parse_args(argv)


def utc_now() -> str:
    """The date and time of a header, ``YYYY-MM-DD HH:MM UTC``."""
    return datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")


def load_average() -> float:
    """The one-minute load average (NaN where the system has none)."""
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan


def measured_by(command: str) -> str:
    """The header's start: ``Measured by `python COMMAND` on DATE (Python X, refshaper Y, load average Z)``."""
    return (f"Measured by `python {command}` on {utc_now()} (Python {platform.python_version()}, refshaper "
            f"{rs.__version__}, load average {load_average():.1f})")


def publish(text: str, block: str, no_docs: bool, doc: str = "docs/tracker.md", append: bool = False) -> None:
    """Print ``text`` and, unless ``no_docs``, write it into the block ``block`` of ``doc`` (relative to the root;
    ``append``: :func:`replace_block`'s, whether a missing block is appended rather than refused)."""
    print(text)
    if not no_docs:
        replace_block(ROOT / doc, block, text, append=append)
