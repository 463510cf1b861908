"""Reading input files safely: size limit, decoding, one-line errors naming the file."""

from __future__ import annotations

import os
from pathlib import Path

from ...errors import InputError

#: Largest mission file accepted (bytes). A QGC plan of a 1000-waypoint survey is ~1 MB.
MAX_MISSION_BYTES = 16 * 1024 * 1024
#: Largest log file accepted (bytes).
MAX_LOG_BYTES = 2 * 1024 * 1024 * 1024


def read_bytes(path: str | os.PathLike, *, max_bytes: int = MAX_MISSION_BYTES, what: str = "mission") -> bytes:
    """The bytes of ``path``, refusing missing files, directories and files larger than ``max_bytes``."""
    p = Path(path)
    try:
        size = p.stat().st_size
    except OSError as exc:
        raise InputError(f"{p}: cannot read the {what} file: {exc.strerror or exc}") from None
    if p.is_dir():
        raise InputError(f"{p}: is a directory, not a {what} file")
    if size > max_bytes:
        raise InputError(f"{p}: {size} bytes is too large to be a {what} file (limit {max_bytes} bytes)")
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise InputError(f"{p}: cannot read the {what} file: {exc.strerror or exc}") from None
    if len(data) > max_bytes:
        raise InputError(f"{p}: too large to be a {what} file (limit {max_bytes} bytes)")
    return data


def read_text(path: str | os.PathLike, *, max_bytes: int = MAX_MISSION_BYTES, what: str = "mission") -> str:
    """The text of ``path`` decoded as UTF-8 (a BOM is accepted), with the checks of :func:`read_bytes`."""
    data = read_bytes(path, max_bytes=max_bytes, what=what)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not a text {what} file (invalid UTF-8 at byte {exc.start})") from None
    if "\x00" in text:
        raise InputError(f"{path}: not a text {what} file (contains NUL bytes)")
    return text
