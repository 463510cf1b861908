"""Sub-commands of the ``refshaper`` CLI, one module ``cmd_<name>`` each, registered by
:func:`refshaper.cli.build_parser`; and the output options they share (``--format``, ``--html`` / ``--no-html``).

``report.html`` (:mod:`refshaper.output.html`) is written by default (plotly is a dependency); in an environment
where plotly is missing all the same (a ``--no-deps`` install), the command says so once on stderr and writes
everything else. ``--html`` asks for it explicitly: then a missing plotly is refused at once (one line, exit 2,
nothing written). ``--format parquet`` writes the tables as Parquet files
(:mod:`refshaper.output.tables`); missing pandas or pyarrow is refused at once too.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path
from collections.abc import Callable

from ..output import html as html_page
from .._optional import MissingDependencyError
from ..output.tables import FORMATS, check_format, convert_tables


def nonnegative_int(text: str) -> int:
    """argparse type for seeds and counts: a whole number >= 0 (numpy seeds are non-negative)."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {v}")
    return v


def add_output_options(parser: argparse.ArgumentParser, *, html: bool = True) -> None:
    """``--format csv|parquet`` and (with ``html``) ``--html`` / ``--no-html`` on a command's parser."""
    parser.add_argument("--format", choices=FORMATS, default="csv",
                        help="table files as CSV (default) or Parquet (needs pandas and pyarrow: pip install "
                             "\"refshaper[data]\"); same columns either way (docs/data.md)")
    if html:
        g = parser.add_mutually_exclusive_group()
        g.add_argument("--html", dest="html", action="store_const", const="require", default="auto",
                       help="require report.html, the interactive self-contained report (written by default): "
                            "refused at once when plotly is missing from the environment, where by default the "
                            "page is skipped with a warning")
        g.add_argument("--no-html", dest="html", action="store_const", const="off", help="do not write report.html")


@dataclass(frozen=True)
class Outputs:
    """The output options of one command run, checked (:func:`output_options`)."""

    command: str
    format: str = "csv"
    html: str = "off"  # "auto", "require" or "off"

    @property
    def html_wanted(self) -> bool:
        """Whether ``report.html`` will be written."""
        return self.html == "require" or (self.html == "auto" and html_page.available())

    def wants_html(self) -> bool:
        """Whether to write ``report.html``; says so once on stderr when it is skipped for want of plotly."""
        if self.html_wanted:
            return True
        if self.html == "auto":
            print(f"refshaper {self.command}: warning: report.html not written: {html_page.MISSING}", file=sys.stderr)
        return False

    def finish(self, folder: Path, write_html: Callable[[Path], object] | None = None) -> None:
        """In the command's temporary output folder, after its own files: ``report.html`` (through
        ``write_html(path)``), then the tables in the chosen format."""
        if write_html is not None and self.wants_html():
            write_html(Path(folder) / "report.html")
        convert_tables(folder, self.format)


def output_options(args: argparse.Namespace, command: str) -> Outputs:
    """The checked output options of ``args``: refuses, before any work, what cannot be written."""
    fmt = getattr(args, "format", "csv")
    check_format(fmt)
    html = getattr(args, "html", "off")
    if html == "require" and not html_page.available():
        raise MissingDependencyError(f"--html: {html_page.MISSING}")
    return Outputs(command, fmt, html)
