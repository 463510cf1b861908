"""The ``refshaper`` command line.

Each sub-command lives in :mod:`refshaper.commands` as a module ``cmd_<name>`` with ``register(subparsers)``
(:data:`COMMANDS` maps the command names to them); it sets ``func`` on its parser, a callable taking the parsed
arguments and returning an exit code. Bad input is a :class:`refshaper.errors.RefshaperError`, printed here as
one line with exit code 2; an output that could not be written (:class:`refshaper.errors.OutputError`: the disk
full, a file-size limit) is one line with exit code 1. Figures are drawn with matplotlib's non-interactive Agg
backend unless ``MPLBACKEND`` says otherwise: :func:`main` chooses it, once, before any command runs (the library
never switches backends).

Interruptions: SIGINT (Ctrl-C, ``KeyboardInterrupt``), and SIGTERM and SIGHUP, which :func:`main` turns into an
exception for the time of the command, unwind the command like an error, so that its all-or-nothing output
(:func:`refshaper.output.atomic.output_directory`) removes what it had written and its worker processes are
stopped; the command then prints one line and exits with 128 + the signal number (130, 143, 129).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
import threading
import warnings
from types import ModuleType

from . import __version__
from .commands import cmd_compare, cmd_list, cmd_replay, cmd_reproduce, cmd_run, cmd_smooth, cmd_sweep
from .errors import OutputError, RefshaperError

#: Sub-command name -> its module in :mod:`refshaper.commands`, in the order ``--help`` lists them.
COMMANDS: dict[str, ModuleType] = {
    "list": cmd_list,
    "run": cmd_run,
    "reproduce": cmd_reproduce,
    "compare": cmd_compare,
    "smooth": cmd_smooth,
    "replay": cmd_replay,
    "sweep": cmd_sweep,
}


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # argparse's own errors: one line, exit 2
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every sub-command of :data:`COMMANDS` registered."""
    parser = _Parser(
        prog="refshaper",
        description="Smooth, filter and differentiate reference signals within a vehicle's limits.",
    )
    parser.add_argument("--version", action="version", version=f"refshaper {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for module in COMMANDS.values():
        module.register(sub)
    return parser


class _Terminated(BaseException):
    """SIGTERM or SIGHUP, raised where the command is (a ``BaseException``, like ``KeyboardInterrupt``: no
    ``except Exception`` of the library swallows it)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _terminate(signum, frame):
    raise _Terminated(signum)


@contextlib.contextmanager
def _termination_as_exception():
    """SIGTERM and SIGHUP raise :class:`_Terminated` in the body (main thread only; the handlers are restored)."""
    names = [n for n in ("SIGTERM", "SIGHUP") if hasattr(signal, n)]
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {n: signal.signal(getattr(signal, n), _terminate) for n in names}
    try:
        yield
    finally:
        for n, handler in previous.items():
            signal.signal(getattr(signal, n), handler)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the exit code."""
    os.environ.setdefault("MPLBACKEND", "Agg")  # commands write figures to files; read when matplotlib is imported
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return 2

    def one_line(message, category, filename, lineno, file=None, line=None):  # no source path or code line
        print(f"refshaper {args.command}: warning: {message}", file=sys.stderr)

    shown = warnings.showwarning
    warnings.showwarning = one_line
    try:
        with _termination_as_exception():
            return int(args.func(args) or 0)
    except OutputError as exc:
        print(f"refshaper {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except RefshaperError as exc:
        print(f"refshaper {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"refshaper {args.command}: interrupted (SIGINT): no partial output is left", file=sys.stderr)
        return 128 + int(signal.SIGINT)
    except _Terminated as exc:
        name = signal.Signals(exc.signum).name
        print(f"refshaper {args.command}: terminated ({name}): no partial output is left", file=sys.stderr)
        return 128 + exc.signum
    finally:
        warnings.showwarning = shown


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
