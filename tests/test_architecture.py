"""The package's layout, enforced: no import circle at any level, the rooms and the imports allowed between them,
unique file names, a light import.

The rooms (``docs/architecture.md``), lowest first: the kernels (``refshaper._kernels`` and every ``_<name>_kernel.py``
/ ``_<name>_layout.py`` beside the module it serves), the foundation (the modules at the package root, ``output/``),
the estimator contract (``contract/``), the methods (``methods/``), the vehicles, ``interop``, the applications
(``experiments``, ``compare``, ``missions``) and the command line (``commands``, ``cli``). A room imports only from
itself and the rooms below it; a method's room never reaches into another room's kernels. Every import counts, at
module level or inside a function, relative or absolute: a function-level import hides a circle, it does not
remove it.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

import refshaper

PACKAGE_DIR = Path(refshaper.__file__).resolve().parent
ROOT = "refshaper"
APPLICATIONS = ("experiments", "compare", "missions")
COMMAND_LINE = ("commands", "cli", "__main__")


def _module_name(path: Path) -> str:
    parts = [ROOT, *path.relative_to(PACKAGE_DIR).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


FILES = sorted(PACKAGE_DIR.rglob("*.py"))
MODULES = {_module_name(p): p for p in FILES}


@dataclass(frozen=True)
class Edge:
    """``source`` imports ``target`` (both refshaper modules) at ``line``, inside a function or not."""

    source: str
    target: str
    line: int
    in_function: bool


def _is_package(name: str) -> bool:
    return MODULES.get(name, Path()).name == "__init__.py"


def _resolve(source: str, node: ast.ImportFrom) -> str:
    """The absolute module name ``from <module> import ...`` reads from, in module ``source``."""
    if node.level == 0:
        return node.module or ""
    package = source if _is_package(source) else source.rpartition(".")[0]
    base = package.split(".")
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _targets(source: str, node: ast.AST) -> list[str]:
    """Refshaper modules an import statement is an edge to.

    ``import a.b.c`` is an edge to ``a.b.c``. ``from p import n`` is an edge to the module ``p.n`` when ``n`` is a
    submodule of the package ``p``, else to ``p`` itself (its ``__init__`` when it is a package): importing a name
    from a package's own namespace depends on its ``__init__``, importing one of its modules does not.
    """
    if isinstance(node, ast.Import):
        names = [a.name for a in node.names]
    elif isinstance(node, ast.ImportFrom):
        module = _resolve(source, node)
        names = [f"{module}.{a.name}" if f"{module}.{a.name}" in MODULES else module for a in node.names]
    else:
        return []
    return sorted({n for n in names if n == ROOT or n.startswith(ROOT + ".")})


def _edges(source: str, path: Path) -> list[Edge]:
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    out: list[Edge] = []

    def visit(node: ast.AST, in_function: bool) -> None:
        for child in ast.iter_child_nodes(node):
            inside = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
            for target in _targets(source, child):
                out.append(Edge(source, target, child.lineno, in_function))
            visit(child, inside)

    visit(tree, False)
    return out


EDGES = [e for name, path in MODULES.items() for e in _edges(name, path)]


def _graph() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {name: set() for name in MODULES}
    for e in EDGES:
        if e.target != e.source:
            graph[e.source].add(e.target)
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import circle of ``graph`` as ``[a, b, ..., a]``, or None (depth-first search, three colours)."""
    colour = dict.fromkeys(graph, 0)  # 0 unseen, 1 on the current path, 2 done
    path: list[str] = []

    def dfs(node: str) -> list[str] | None:
        colour[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if colour.get(nxt, 2) == 1:
                return path[path.index(nxt):] + [nxt]
            if colour.get(nxt) == 0:
                found = dfs(nxt)
                if found:
                    return found
        path.pop()
        colour[node] = 2
        return None

    for start in sorted(graph):
        if colour[start] == 0:
            found = dfs(start)
            if found:
                return found
    return None


def is_kernel(name: str) -> bool:
    """A kernel-layer module: in ``_kernels/``, or a kernel beside the module it serves (``_<name>_kernel.py``) or
    the layout its kernels share (``_<name>_layout.py``)."""
    parts = name.split(".")
    last = parts[-1]
    return (len(parts) > 1 and parts[1] == "_kernels") or (
        last.startswith("_") and (last.endswith("_kernel") or last.endswith("_layout")))


#: The vehicle models and the closed loop (22b moves them into vehicles/; until then they are root modules).
VEHICLES = ("vehicles", "vehicle", "plant", "controller", "closed_loop", "multicopter")


def _layer(name: str) -> str:
    """The room of module ``name`` (the rows of ``ALLOWED``)."""
    parts = name.split(".")
    if len(parts) == 1:
        return "namespace"  # refshaper/__init__.py, the lazy public namespace
    if is_kernel(name):
        return "kernels"
    top = parts[1]
    if top in ("contract", "methods", "interop"):
        return top
    if top in VEHICLES:
        return "vehicles"
    if top in APPLICATIONS or top == "reliability":
        return "application"
    if top in COMMAND_LINE:
        return "command line"
    return "foundation"  # the other modules at the root (errors, limits, ...) and output/


def _where(e: Edge) -> str:
    return f"{MODULES[e.source].relative_to(PACKAGE_DIR.parent)}:{e.line}: {e.source} imports {e.target}"


# --- (a) no import circle ------------------------------------------------------------------------------
def test_the_walk_sees_every_kind_of_import():
    edges = {(e.source, e.target, e.in_function) for e in EDGES}
    assert ("refshaper.experiments.reproduce", "refshaper.experiments.tasks", False) in edges  # relative
    assert ("refshaper.experiments.sweep", "refshaper.errors", False) in edges  # from ..errors import ...
    assert ("refshaper.compare.tuning", "refshaper.compare", False) in edges  # from . import METHODS (a name)
    assert ("refshaper.compare.tuning", "refshaper.compare.error_metrics", False) in edges  # (a module)
    assert ("refshaper.methods.generator.generator", "refshaper.methods.generator.gains", True) in edges  # in a function


def test_find_cycle_reports_the_circle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None


def test_no_import_circle_at_any_level():
    cycle = find_cycle(_graph())
    assert cycle is None, "import circle: " + " -> ".join(cycle or [])


# --- (b) layers -------------------------------------------------------------------------------------------
_ORDER = ("kernels", "foundation", "contract", "methods", "vehicles", "interop", "application", "command line")
ALLOWED = {room: set(_ORDER[: i + 1]) for i, room in enumerate(_ORDER)}
ALLOWED["namespace"] = set(_ORDER) - {"application", "command line"}  # refshaper/__init__.py names the core
ALLOWED["application"].add("namespace")  # ... which the applications and the command line may read
ALLOWED["command line"].add("namespace")


@pytest.mark.parametrize("layer", list(ALLOWED))
def test_each_layer_imports_only_from_the_layers_below(layer):
    bad = [_where(e) for e in EDGES if _layer(e.source) == layer and _layer(e.target) not in ALLOWED[layer]]
    assert not bad, f"the {layer} layer imports from a layer above it:\n" + "\n".join(bad)


def _method_room(name: str) -> str | None:
    parts = name.split(".")
    return parts[2] if len(parts) > 3 and parts[1] == "methods" else None


def test_a_method_room_reaches_into_no_other_rooms_kernel():
    bad = [_where(e) for e in EDGES if is_kernel(e.target) and _method_room(e.target)
           and _method_room(e.source) != _method_room(e.target) and _layer(e.source) in ("methods", "kernels")
           and _method_room(e.source) is not None]
    assert not bad, "imports of another method room's kernel:\n" + "\n".join(bad)


def test_every_kernel_beside_a_module_pairs_with_it():
    # _<name>_kernel.py serves <name>.py in the same folder (the tracker's _tracker_layout.py is its layout)
    lonely = [str(p.relative_to(PACKAGE_DIR)) for p in FILES if p.parent != PACKAGE_DIR / "_kernels"
              and p.stem.startswith("_") and p.stem.endswith("_kernel")
              and not (p.parent / (p.stem[1:-len("_kernel")] + ".py")).exists()]
    assert not lonely, f"kernels with no module of the paired name beside them: {lonely}"


def test_applications_import_refshaper_modules_at_module_level():
    # only optional or heavy third-party packages are imported inside functions there
    bad = [_where(e) for e in EDGES if e.in_function and _layer(e.source) in ("application", "command line")]
    assert not bad, "function-level imports of refshaper modules:\n" + "\n".join(bad)


# --- (c) file names ---------------------------------------------------------------------------------------
def test_no_two_modules_share_a_file_name():
    seen: dict[str, list[str]] = {}
    for p in FILES:
        if p.name != "__init__.py":
            seen.setdefault(p.name, []).append(str(p.relative_to(PACKAGE_DIR)))
    shared = {name: paths for name, paths in seen.items() if len(paths) > 1}
    assert not shared, f"modules sharing a file name: {shared}"


# --- (d) a light import -----------------------------------------------------------------------------------
HEAVY = ("matplotlib", "pyulog", "dask", "distributed", "tqdm", "pandas", "pyarrow", "plotly", "control", "ruckig")


def _loaded_after(statement: str) -> dict:
    code = (
        "import json, sys\n"
        "import numba\n"  # numba's own import loads the top-level scipy package to check its version
        "before = {m for m in sys.modules if m.split('.')[0] == 'scipy'}\n"
        f"{statement}\n"
        "print(json.dumps({'modules': sorted({m.split('.')[0] for m in sys.modules}),\n"
        "                  'scipy': sorted({m for m in sys.modules if m.split('.')[0] == 'scipy'} - before)}))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    import json

    return json.loads(out.stdout)


def test_import_refshaper_loads_no_optional_or_heavy_dependency():
    got = _loaded_after("import refshaper")
    assert not [m for m in HEAVY if m in got["modules"]]
    assert got["scipy"] == [], f"import refshaper loads scipy modules: {got['scipy']}"


def test_the_command_line_starts_without_matplotlib():
    got = _loaded_after("import refshaper.cli; refshaper.cli.build_parser()")
    assert not [m for m in ("matplotlib", "pyulog", "dask", "tqdm", "plotly", "pandas", "pyarrow", "control")
                if m in got["modules"]]


def test_no_library_module_switches_the_matplotlib_backend():
    calls = []
    for name, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "use"
                    and isinstance(node.func.value, ast.Name) and node.func.value.id in ("matplotlib", "mpl")):
                calls.append(f"{name}:{node.lineno}")
    assert not calls, f"matplotlib.use(...) in {calls}: the command line chooses the backend (MPLBACKEND)"


# --- (e) the rooms' size ------------------------------------------------------------------------------------------
#: The modules of the package root beside ``__init__`` and ``__main__``: the foundation, at most 12.
ROOT_MODULES = {"cli", "errors", "limits", "interop", "constants", "references", "_optional", "_validation", "_moved",
                "_memory"}
#: Files over 500 lines still to split (delete a name when it is): two that issue 22b splits, and the ROS bag
#: reader of issue 24 (511 lines when it landed, 13:00 UTC).
BEING_SPLIT = {"missions/timing.py", "missions/smooth.py", "missions/readers/rosbag.py"}


def test_the_root_holds_at_most_12_modules():
    root = {p.stem for p in PACKAGE_DIR.glob("*.py")} - {"__init__", "__main__"}
    assert len(ROOT_MODULES) <= 12 and root == ROOT_MODULES, sorted(root)


def test_no_source_file_is_over_500_lines():
    long = {str(p.relative_to(PACKAGE_DIR)): n for p in FILES
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > 500}
    assert set(long) <= BEING_SPLIT, f"files over 500 lines: {long}"
