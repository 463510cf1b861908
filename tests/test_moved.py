"""The 0.2 import paths of moved modules (``refshaper._moved.MOVED``): each still imports, warns once with a
DeprecationWarning naming the new path, and is the new module itself (not a copy)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

import refshaper
from refshaper._moved import MOVED, SPLIT

PACKAGE_DIR = Path(refshaper.__file__).resolve().parent


@pytest.mark.parametrize("old", sorted(MOVED))
def test_an_old_path_warns_and_is_the_new_module(old):
    code = (
        "import importlib, warnings\n"
        "with warnings.catch_warnings(record=True) as caught:\n"
        "    warnings.simplefilter('always')\n"
        f"    old = importlib.import_module('refshaper.{old}')\n"
        f"new = importlib.import_module('refshaper.{MOVED[old]}')\n"
        f"dep = [str(w.message) for w in caught if w.category is DeprecationWarning\n"
        f"       and str(w.message).startswith('refshaper.{old} ')]\n"
        "assert old is new, (old, new)\n"
        "assert new.__spec__.name == new.__name__, new.__spec__\n"
        f"assert len(dep) == 1 and 'refshaper.{MOVED[old]}' in dep[-1], dep\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_no_file_is_left_at_an_old_path():
    # a file or package there would be imported instead of the alias, silently
    left = [old for old in MOVED
            if (PACKAGE_DIR / (old.replace(".", "/") + ".py")).exists() or (PACKAGE_DIR / old.replace(".", "/")).is_dir()]
    assert not left


def _imported_modules(path: Path) -> list[tuple[int, str]]:
    """Every ``refshaper.*`` module (or name) an import statement of ``path`` reaches, relative imports resolved."""
    package = list(path.relative_to(PACKAGE_DIR.parent).with_suffix("").parts)[:-1]
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            base = ".".join(package[:len(package) - node.level + 1] + [node.module or ""]) if node.level else node.module
            found += [(node.lineno, f"{base}.{alias.name}".rstrip(".")) for alias in node.names] + [(node.lineno, base)]
        elif isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
    return found


def test_the_package_itself_never_imports_an_old_path():
    # an internal import of an old path warns on every user's first import (missions/ did, until 0.3.0's last fix)
    old = set(MOVED) | set(SPLIT)
    hits = [f"{path.relative_to(PACKAGE_DIR)}:{line}: {name}" for path in sorted(PACKAGE_DIR.rglob("*.py"))
            if path.name != "_moved.py" for line, name in _imported_modules(path)
            if (name or "").startswith("refshaper.")
            and any(name[10:] == o or name[10:].startswith(o + ".") for o in old)]
    assert not hits, hits


def test_a_name_that_never_existed_is_still_an_import_error():
    with pytest.raises(ModuleNotFoundError):
        __import__("refshaper.no_such_module")


@pytest.mark.parametrize("module,old,new", [("refshaper.vehicles.multicopter", "simulate", "fly"),
                                            ("refshaper.output.html", "HtmlReport", "HtmlPage")])
def test_a_renamed_name_warns_and_is_the_new_one(module, old, new):
    import importlib

    m = importlib.import_module(module)
    with pytest.warns(DeprecationWarning, match=new):
        got = getattr(m, old)
    assert got is getattr(m, new)


def test_smooth_result_s_names_of_0_2_read_the_new_ones():
    from refshaper.missions import Mission, Waypoint, smooth_mission

    r = smooth_mission(Mission((Waypoint((0, 0, 0)), Waypoint((0, 5, 0)))), dt=0.05)
    for old, new in (("x1", "position"), ("x2", "velocity"), ("dx2", "acceleration"), ("report", "limits_check")):
        with pytest.warns(DeprecationWarning, match=f"SmoothResult.{new}"):
            assert getattr(r, old) is getattr(r, new)


def test_load_input_warns_and_reads_as_read_file():
    from refshaper.missions import load_input, read_file

    path = Path(__file__).resolve().parent / "data" / "missions" / "px4_MC_mission_box.plan"
    with pytest.warns(DeprecationWarning, match="read_input"):
        old = load_input(path)
    assert old == read_file(path)
