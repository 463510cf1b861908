"""Writing results safely: all or nothing, never over an existing output without ``force``.

:func:`output_directory` writes into a temporary directory beside the output and renames it into place only when
everything was written, so that

* an exception, a ``KeyboardInterrupt`` (SIGINT) or the command line's SIGTERM leaves no partial output directory
  and no half-written file: the temporary directory is removed;
* a failing write (the disk full, a file-size limit, a quota: ``OSError``) is an :class:`~refshaper.errors.OutputError`
  saying so, and leaves nothing either;
* an existing output replaced with ``force`` is never damaged: it stays as it was until the new one is complete,
  then the two are swapped by two renames with SIGINT, SIGTERM and SIGHUP held off (they act right after,
  :func:`signals_held`), and put back if the second rename fails. Only a crash of the machine between the two renames leaves the old output in
  ``.NAME.old-*`` and the new one in ``.NAME.partial-*`` beside it (both complete).

Files are not ``fsync``-ed: after a power loss the last files written may be shorter than they were.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import shutil
import signal
import threading
from pathlib import Path
from collections.abc import Iterator

from ..errors import InputError, OutputError

__all__ = ["output_directory", "check_output", "signals_held"]

#: Signals held off while the output is swapped into place or cleaned up.
_HELD = tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name))


def check_output(out: str | os.PathLike, *, force: bool = False) -> Path:
    """Refuse an output path :func:`output_directory` would refuse, before any work is done; return it resolved."""
    out = Path(out).resolve()
    cwd = Path.cwd().resolve()
    if out == cwd or out in cwd.parents or out.parent == out:
        raise InputError(f"output {out} is the current directory, one of its parents or the root: "
                         "name a new directory for --out")
    if out.exists() and not out.is_dir():
        raise InputError(f"output {out} exists and is not a directory: choose another --out")
    if out.is_dir() and any(out.iterdir()) and not force:
        raise InputError(f"output directory {out} is not empty: pass --force to overwrite it, or choose another --out")
    return out


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """Hold off SIGINT, SIGTERM and SIGHUP for the body: one that arrives meanwhile is recorded and raised again
    right after, where its own handler (``KeyboardInterrupt``, the command line's termination, or the default
    action) acts.

    Python runs signal handlers in the main thread only, so a body in another thread is not interrupted and nothing
    needs holding there. (Blocking the signals with ``pthread_sigmask`` would not do: it blocks them in one thread,
    and the kernel hands a signal sent to the process to any other, such as a BLAS worker.)
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = {}
    for s in _HELD:
        handler = signal.getsignal(s)
        if handler is None:  # installed outside Python: leave it
            continue
        previous[s] = signal.signal(s, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        for s in caught:
            signal.raise_signal(s)
def _new_dir(parent: Path, prefix: str) -> Path:
    """A new directory ``parent/prefixXXXXXXXX``, with the permissions of ``mkdir`` (the umask applies: ``mkdtemp``
    would make it private, and the output is the directory renamed into place)."""
    for _ in range(100):
        p = parent / f"{prefix}{secrets.token_hex(4)}"
        try:
            p.mkdir()
            return p
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name {prefix}* in {parent}")  # pragma: no cover


def _remove(path: Path) -> None:
    with signals_held():
        shutil.rmtree(path, ignore_errors=True)


@contextlib.contextmanager
def output_directory(out: str | os.PathLike, *, force: bool = False) -> Iterator[Path]:
    """Yield a temporary directory beside ``out``; on success it replaces ``out`` in one rename (module docstring).

    If the body raises (or is interrupted), nothing is left behind and an existing ``out`` is untouched. An existing,
    non-empty ``out`` is refused unless ``force`` is true.

    Raises
    ------
    InputError
        ``out`` is refused (:func:`check_output`), or its parent cannot be created.
    OutputError
        Writing failed (``OSError`` in the body or while swapping: the disk full, a file-size limit, permissions).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> root = pathlib.Path(tempfile.mkdtemp())
    >>> with output_directory(root / "res") as tmp:
    ...     _ = (tmp / "a.txt").write_text("hello")
    >>> sorted(p.name for p in (root / "res").iterdir())
    ['a.txt']
    """
    out = check_output(out, force=force)
    parent = out.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        tmp = _new_dir(parent, f".{out.name}.partial-")
    except OSError as exc:
        raise InputError(f"cannot create output directory beside {out}: {exc.strerror}") from None
    kept = " (the existing one is unchanged)" if out.exists() else ""
    try:
        yield tmp
    except OSError as exc:
        _remove(tmp)
        raise OutputError(f"writing {out} failed ({exc.strerror or exc}"
                          f"{': ' + os.path.basename(exc.filename) if getattr(exc, 'filename', None) else ''}): "
                          f"nothing was written{kept}; free some space or choose another --out") from None
    except BaseException:
        _remove(tmp)
        raise
    with signals_held():  # a signal now acts after the swap: the output is then complete, old or new
        _swap(tmp, out, kept)


def _swap(tmp: Path, out: Path, kept: str) -> None:
    """Move the complete ``tmp`` to ``out`` (replacing an existing ``out``); on failure remove ``tmp`` and leave
    ``out`` as it was."""
    def failed(exc: OSError, where: str = f"nothing was written{kept}") -> OutputError:
        return OutputError(f"moving the new output into {out} failed ({exc.strerror or exc}): {where}")

    if not out.exists():
        try:
            os.replace(tmp, out)
        except OSError as exc:
            shutil.rmtree(tmp, ignore_errors=True)
            raise failed(exc) from None
        return
    old = None
    try:
        old = _new_dir(out.parent, f".{out.name}.old-")
        os.replace(out, old / out.name)  # atomic: on failure out is where it was and old is empty
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        raise failed(exc) from None
    try:
        os.replace(tmp, out)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        try:
            os.replace(old / out.name, out)  # put the old output back
        except OSError:
            raise failed(exc, f"the old output is in {old / out.name}") from None
        shutil.rmtree(old, ignore_errors=True)
        raise failed(exc) from None
    shutil.rmtree(old, ignore_errors=True)
