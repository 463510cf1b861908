"""The numba cache guard (refshaper._kernels.cache_guard): a kernel's cache goes when any file it imports changes.

Tier 1 on a made-up package with fake cache files (which entries go, in each of numba's locations); tier 2 the hazard
itself, end to end with numba in a subprocess: a cached kernel that inlines a function of another file, that file
edited, the next process gets the new number.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from refshaper._kernels import cache_guard
from refshaper._kernels.cache_guard import MANIFEST, cache_dir_for, guard


def _package(tmp_path: Path) -> Path:
    root = tmp_path / "pkg"
    (root / "sub").mkdir(parents=True)
    (root / "__init__.py").write_text("")
    (root / "sub" / "__init__.py").write_text("")
    (root / "layout.py").write_text("X = 1\n")
    (root / "sub" / "_a_kernel.py").write_text("from ..layout import X\nfrom . import _b_kernel\n")
    (root / "sub" / "_b_kernel.py").write_text("import pkg.sub._c_kernel as c\n")
    (root / "sub" / "_c_kernel.py").write_text("Y = 2\n")
    (root / "sub" / "_d_kernel.py").write_text("from .. import layout\n")
    (root / "_e_kernel.py").write_text("from math import pi\n")
    return root


def _caches(root: Path, kind: str, environ) -> dict[str, Path]:
    made = {}
    for rel in ("sub/_a_kernel.py", "sub/_b_kernel.py", "sub/_c_kernel.py", "sub/_d_kernel.py", "_e_kernel.py"):
        source = root / rel
        directory = cache_dir_for(source.parent, kind, environ)
        directory.mkdir(parents=True, exist_ok=True)
        for suffix in ("nbi", "1.nbc"):
            path = directory / f"{source.stem}.f-3.py311.{suffix}"
            path.write_bytes(b"x")
            made[f"{rel}:{suffix}"] = path
    return made


def _left(made: dict[str, Path]) -> set[str]:
    return {key.split(":")[0] for key, path in made.items() if path.exists()}


def _touch(path: Path, text: str) -> None:
    path.write_text(text)
    st = path.stat()
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000))  # a new stamp even on a coarse clock


@pytest.mark.parametrize("kind", ["tree", "provided"])
def test_a_change_purges_exactly_the_files_whose_import_closure_it_is_in(tmp_path, kind):
    root = _package(tmp_path)
    environ = {"NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")} if kind == "provided" else {}
    all_files = {"sub/_a_kernel.py", "sub/_b_kernel.py", "sub/_c_kernel.py", "sub/_d_kernel.py", "_e_kernel.py"}

    made = _caches(root, kind, environ)
    guard(root, environ)                      # no manifest yet: caches of unknown provenance all go
    assert _left(made) == set()

    made = _caches(root, kind, environ)
    assert guard(root, environ) == []         # nothing changed: the fast path deletes nothing
    assert _left(made) == all_files

    _touch(root / "sub" / "_c_kernel.py", "Y = 3\n")   # imported by b (absolute import), b by a (relative)
    guard(root, environ)
    assert _left(made) == {"sub/_d_kernel.py", "_e_kernel.py"}

    made = _caches(root, kind, environ)
    _touch(root / "layout.py", "X = 2\n")              # a module constant a and d read
    guard(root, environ)
    assert _left(made) == {"sub/_b_kernel.py", "sub/_c_kernel.py", "_e_kernel.py"}

    made = _caches(root, kind, environ)
    (root / "sub" / "_f_kernel.py").write_text("from ._c_kernel import Y\n")   # a new file purges only itself
    guard(root, environ)
    assert _left(made) == all_files

    made = _caches(root, kind, environ)
    os.utime(root / "sub" / "_c_kernel.py")            # touched, same content: the closures are the same
    guard(root, environ)
    assert _left(made) == all_files


def test_the_guard_can_be_turned_off_and_never_raises_on_a_file_system_error(tmp_path):
    root = _package(tmp_path)
    made = _caches(root, "tree", {})
    assert guard(root, {cache_guard.ENV_SWITCH: "0"}) == []
    assert _left(made) == {k.split(":")[0] for k in made}
    assert not (root / "__pycache__" / MANIFEST).exists()
    assert guard(tmp_path / "no-such-package", {}) == []


def test_import_refshaper_runs_the_guard_and_its_fast_path_is_cheap():
    root = Path(cache_guard.__file__).resolve().parents[1]
    kind, manifest = cache_guard._location(root, os.environ)
    assert manifest.exists()                  # written by this process's `import refshaper`
    start = time.perf_counter()
    assert guard() == []
    assert time.perf_counter() - start < 1.0  # a loose bound: the fast path is ~2 ms (no timing claim here)


KERNEL_A = """
from numba import njit
from .kb import inner

@njit(cache=True)
def outer():
    return inner() * 10
"""


def test_a_cached_kernel_that_inlines_an_edited_file_gives_the_new_number(tmp_path):
    numba = pytest.importorskip("numba")
    del numba
    root = tmp_path / "demo"
    root.mkdir()
    (root / "__init__.py").write_text("")
    (root / "ka.py").write_text(KERNEL_A)
    (root / "kb.py").write_text("from numba import njit\n\n@njit(inline='always', cache=True)\ndef inner():\n"
                                "    return 1\n")
    script = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(tmp_path)!r})
        from refshaper._kernels.cache_guard import guard
        guard({str(root)!r}, {{}})
        from demo.ka import outer
        print(outer())
    """)
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}

    def run() -> str:
        done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, timeout=120)
        assert done.returncode == 0, done.stderr
        return done.stdout.strip()

    assert run() == "10"
    assert list((root / "__pycache__").glob("ka.outer-*.nbi"))   # cached on disk
    _touch(root / "kb.py", (root / "kb.py").read_text().replace("return 1", "return 2"))
    assert run() == "20"                                          # numba alone would serve 10 from ka's cache
