"""numba's on-disk caches kept in step with every source file a kernel depends on, not only its own.

numba keys a function's cache (``__pycache__/<module>.<function>-<line>.py311.nbi`` and ``.nbc``) by the content of
the file that defines it. A kernel compiles into itself the functions it inlines or calls from other files and the
module-level constants it reads (layouts, design constants), so when one of those files changes and the kernel's
own file does not, numba serves the old machine code: wrong numbers, no warning. It bit this project twice (a
persistent ``site-packages`` reinstalled with ``pip install .`` kept the previous install's caches; a kernel that
inlines a changed one was served stale: ``docs/architecture.md``, "numba's cache").

The guard closes it at ``import refshaper``, before any kernel is compiled or loaded: it keeps a manifest of the
package's source files (size, modification time, content digest, the package modules each imports) in the cache
location numba uses, and for every file whose *closure* (the file and everything it imports from the package,
transitively) changed since the manifest was written, it deletes that file's cache entries. A location without a
manifest (caches of unknown provenance) is purged whole. numba recompiles what was deleted on first use.

The fast path (nothing changed) stats the package's files and reads one small JSON file: about a millisecond.
``REFSHAPER_CACHE_GUARD=0`` turns the guard off (a read-only or shared cache someone else maintains).

Which location numba uses (``numba.core.caching``): ``$NUMBA_CACHE_DIR/<dir>_<sha1 of the dir>`` when that variable
is set; otherwise the source's own ``__pycache__`` if writable; otherwise the user-wide cache directory, mirrored the
same way as ``NUMBA_CACHE_DIR``. The guard follows the same order for the package as a whole.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import sys
from pathlib import Path

__all__ = ["guard", "cache_dir_for", "MANIFEST", "ENV_SWITCH"]

#: The manifest's file name (in-tree: the package's top ``__pycache__``).
MANIFEST = "refshaper-kernels.json"
#: Set to ``0`` to turn the guard off.
ENV_SWITCH = "REFSHAPER_CACHE_GUARD"
_VERSION = 1

_FROM = re.compile(r"^[ \t]*from[ \t]+(\.*[\w.]*)[ \t]+import[ \t]+(\([^)]*\)|[^\n]*)", re.MULTILINE)
_IMPORT = re.compile(r"^[ \t]*import[ \t]+([\w.]+(?:[ \t]+as[ \t]+\w+)?(?:[ \t]*,[ \t]*[\w.]+(?:[ \t]+as[ \t]+\w+)?)*)",
                     re.MULTILINE)


def _mirrored(base: str, source_dir: Path) -> Path:
    # numba's _CacheLocator.get_suitable_cache_subpath
    path = os.path.abspath(source_dir)
    return Path(base) / "_".join([os.path.split(path)[-1], hashlib.sha1(path.encode()).hexdigest()])


def _user_wide_base() -> str:
    # numba's AppDirs(appname="numba", appauthor=False).user_cache_dir
    if sys.platform == "darwin":
        return os.path.expanduser("~/Library/Caches/numba")
    if sys.platform.startswith("win"):
        return os.path.join(os.environ.get("LOCALAPPDATA", os.path.expanduser("~")), "numba", "Cache")
    return os.path.join(os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "numba")


def _writable(directory: Path) -> bool:
    probe = directory
    while not probe.exists():
        probe = probe.parent
    return os.access(probe, os.W_OK)


def _location(root: Path, environ) -> tuple[str, Path]:
    """The location kind numba uses for the package under ``root`` and the manifest's path there."""
    provided = environ.get("NUMBA_CACHE_DIR")
    key = hashlib.sha1(os.path.abspath(root).encode()).hexdigest()
    if provided:
        return "provided", Path(provided) / f"refshaper-kernels-{key}.json"
    if _writable(root / "__pycache__"):
        return "tree", root / "__pycache__" / MANIFEST
    return "user", Path(_user_wide_base()) / f"refshaper-kernels-{key}.json"


def cache_dir_for(source_dir: Path, kind: str, environ=os.environ) -> Path:
    """The directory numba caches the functions of files in ``source_dir`` into, for a location ``kind``."""
    if kind == "provided":
        return _mirrored(environ["NUMBA_CACHE_DIR"], source_dir)
    if kind == "tree":
        return Path(source_dir) / "__pycache__"
    return _mirrored(_user_wide_base(), source_dir)


def _sources(root: Path) -> dict[str, tuple[int, int]]:
    found: dict[str, tuple[int, int]] = {}
    stack = [(str(root), "")]
    while stack:
        directory, prefix = stack.pop()
        with os.scandir(directory) as entries:
            for entry in entries:
                name = entry.name
                if name.endswith(".py"):
                    st = entry.stat()
                    found[prefix + name] = (st.st_size, st.st_mtime_ns)
                elif name != "__pycache__" and name[0] != "." and entry.is_dir(follow_symlinks=False):
                    stack.append((entry.path, prefix + name + "/"))
    return found


def _module_file(parts: list[str], files) -> list[str]:
    stem = "/".join(parts)
    return [c for c in ((stem + ".py") if stem else "", (stem + "/__init__.py") if stem else "__init__.py")
            if c and c in files]


def _imports(rel: str, text: str, files, package: str) -> list[str]:
    """The package files ``rel`` imports (a name imported from a package may be a submodule: both are kept)."""
    here = rel.split("/")[:-1]  # the package a relative import starts from (a module's, or an __init__'s own)
    deps: set[str] = set()

    def resolve(module: str, names: list[str]) -> None:
        level = len(module) - len(module.lstrip("."))
        dotted = module.lstrip(".")
        if level:
            base = here[: len(here) - (level - 1)] if level - 1 <= len(here) else None
            if base is None:
                return
            parts = base + (dotted.split(".") if dotted else [])
        else:
            top = dotted.split(".")
            if top[0] != package:
                return
            parts = top[1:]
        deps.update(_module_file(parts, files))
        for name in names:
            deps.update(_module_file(parts + [name], files))

    for module, names in _FROM.findall(text):
        listed = [n.split(" as ")[0].strip() for n in names.strip("()").replace("\n", ",").split(",")]
        resolve(module, [n for n in listed if n.isidentifier()])
    for group in _IMPORT.findall(text):
        for item in group.split(","):
            resolve(item.split(" as ")[0].strip(), [])
    deps.discard(rel)
    return sorted(deps)


def _closures(graph: dict[str, dict]) -> dict[str, str]:
    out = {}
    for rel in graph:
        seen, stack = {rel}, [rel]
        while stack:
            for dep in graph[stack.pop()]["deps"]:
                if dep in graph and dep not in seen:
                    seen.add(dep)
                    stack.append(dep)
        h = hashlib.sha256()
        for member in sorted(seen):
            h.update(member.encode() + b"\0" + graph[member]["sha"].encode() + b"\0")
        out[rel] = h.hexdigest()
    return out


def _purge(root: Path, rel: str, kind: str, environ) -> list[str]:
    source = root / rel
    directory = cache_dir_for(source.parent, kind, environ)
    if not directory.is_dir():
        return []
    removed = []
    for pattern in (f"{source.stem}.*.nbi", f"{source.stem}.*.nbc"):
        for path in directory.glob(pattern):
            try:
                path.unlink()
                removed.append(str(path))
            except FileNotFoundError:
                pass
    return removed


def guard(root: Path | str | None = None, environ=None) -> list[str]:
    """Delete the numba cache entries of every package file whose import closure changed; return what was deleted.

    Parameters
    ----------
    root : path, optional
        The package directory (default: refshaper's own).
    environ : mapping, optional
        The environment read for ``NUMBA_CACHE_DIR`` and :data:`ENV_SWITCH` (default: ``os.environ``).

    Returns
    -------
    list of str
        The cache files deleted (empty on the fast path). Never raises on a file-system error: a guard that cannot
        read or write its manifest leaves the caches as numba has them.
    """
    environ = os.environ if environ is None else environ
    if environ.get(ENV_SWITCH, "1") == "0":
        return []
    root = Path(__file__).resolve().parents[1] if root is None else Path(root)
    try:
        return _guard(root, environ)
    except OSError:
        return []


def _guard(root: Path, environ) -> list[str]:
    kind, manifest_path = _location(root, environ)
    stats = _sources(root)
    try:
        old = json.loads(manifest_path.read_text())
        if old.get("version") != _VERSION:
            old = None
    except (OSError, ValueError):
        old = None
    old_files = old["files"] if old else {}
    if old and set(old_files) == set(stats) and all(old_files[r]["stat"] == list(s) for r, s in stats.items()):
        return []
    graph = {}
    for rel, stat in stats.items():
        entry = old_files.get(rel)
        if entry and entry["stat"] == list(stat):
            graph[rel] = dict(entry)
            continue
        raw = (root / rel).read_bytes()
        graph[rel] = {"stat": list(stat), "sha": hashlib.sha256(raw).hexdigest(),
                      "deps": _imports(rel, raw.decode("utf-8", "replace"), stats, root.name)}
    closures = _closures(graph)
    removed: list[str] = []
    for rel, closure in closures.items():
        graph[rel]["closure"] = closure
        if old is None or old_files.get(rel, {}).get("closure") != closure:
            removed += _purge(root, rel, kind, environ)
    manifest_path.parent.mkdir(parents=True, exist_ok=True)
    tmp = manifest_path.with_name(f"{manifest_path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps({"version": _VERSION, "files": graph}, sort_keys=True))
    os.replace(tmp, manifest_path)
    return removed
