"""The API reference's pages, written at each build from the package's own ``__all__`` lists.

Nothing here names a module that defines a public name: every name of ``refshaper.__all__`` is documented as
``refshaper.<Name>`` (how a user imports it), and each public subpackage by its package path
(``refshaper.missions.<Name>``), so moving a module inside the package moves nothing in the reference. A public
module of a subpackage (no leading underscore, found by walking the package) gets its own section with the names of
its ``__all__`` that the package does not already export.

The pages go to ``docs/api/`` (generated, not committed); autosummary writes one stub per name beside them.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
from pathlib import Path

#: The top-level names, grouped as a user looks for them; a name of ``refshaper.__all__`` in no group is listed
#: under "More" (so a new public name is documented at once, and placed here by hand when convenient).
TOP_LEVEL_GROUPS = {
    "The tracking generator": ["track", "Tracker", "TrackingGenerator", "Limits"],
    "The paper's generator": ["generate", "Generator", "SigmoidGenerator", "Bounds", "Gains", "synthesize",
                              "k2_bar", "check_gains", "check_run", "ConstraintReport", "ConstraintCheck",
                              "PAPER_GAINS_39", "PAPER_GAINS_43", "sigmoid", "sigmoid_derivative"],
    "Filters and wrappers": ["lowpass", "LowPass", "FirstOrderLowPass", "FilterConstant", "Prefiltered", "NanHold"],
    "Results and the estimator contract": ["Series", "Estimate", "Estimator", "Stream"],
    "Closed loop": ["simulate", "simulate_reference", "ClosedLoopResult"],
    "Errors": ["RefshaperError", "InputError", "BoundsError", "StabilityError", "FlightModeError"],
}

#: The public subpackages and modules documented by their own path, with a one-line title.
SUBPACKAGES = {
    "refshaper.limits": "Limits and their checks",
    "refshaper.references": "Reference signals of the paper",
    "refshaper.methods": "The registry of methods",
    "refshaper.baselines": "The baselines (the opponents)",
    "refshaper.missions": "Missions",
    "refshaper.compare": "The comparison",
    "refshaper.interop": "python-control",
    "refshaper.errors": "Errors",
}


def _all(module) -> list[str]:
    return [n for n in getattr(module, "__all__", []) if not n.startswith("__")]


#: The full names the pages list (each gets an autosummary stub in ``generated/``).
_LISTED: set[str] = set()


def _summary(prefix: str, names: list[str]) -> list[str]:
    if not names:
        return []
    _LISTED.update(f"{prefix}.{n}" for n in names)
    return [f".. currentmodule:: {prefix}", "", ".. autosummary::", "   :toctree: generated/", "",
            *[f"   {n}" for n in names], ""]


def _title(text: str, char: str) -> list[str]:
    return [text, char * len(text), ""]


def top_level_page() -> str:
    import refshaper

    names = _all(refshaper)
    lines = [".. _api-refshaper:", "", *_title("refshaper", "="),
             "Every public name of the package, as you import it (``import refshaper as rs``; ``rs.track``). "
             "Each page is generated from the docstring; the equation numbers are the paper's.", ""]
    placed: set[str] = set()
    for group, members in TOP_LEVEL_GROUPS.items():
        present = [n for n in members if n in names]
        placed.update(present)
        if present:
            lines += _title(group, "-") + _summary("refshaper", present)
    rest = [n for n in names if n not in placed and not inspect.ismodule(getattr(refshaper, n))]
    if rest:
        lines += _title("More", "-") + _summary("refshaper", rest)
    modules = [n for n in names if n not in placed and inspect.ismodule(getattr(refshaper, n))]
    if modules:
        lines += _title("Modules", "-") + [f"- :mod:`refshaper.{n}`" for n in modules] + [""]
    return "\n".join(lines)


def _public_modules(package) -> list[str]:
    if not hasattr(package, "__path__"):
        return []
    out = []
    for info in pkgutil.walk_packages(package.__path__, package.__name__ + "."):
        if any(part.startswith("_") for part in info.name.split(".")[1:]):
            continue
        out.append(info.name)
    return sorted(out)


def _ident(module, name: str):
    """What makes ``module.name`` the same entry as another: the object for a function, class or module; for data,
    the object and its name (two constants equal to 4 are the same int object, not the same entry)."""
    obj = getattr(module, name)
    return id(obj) if callable(obj) or inspect.ismodule(obj) else (name, id(obj))


def _top_level() -> dict:
    """Entry identity -> its name in ``refshaper.__all__``."""
    import refshaper

    return {_ident(refshaper, n): n for n in _all(refshaper)}


def package_page(path: str, title: str) -> str:
    package = importlib.import_module(path)
    top = _top_level()
    names = [n for n in _all(package) if hasattr(package, n)]
    own = [n for n in names if _ident(package, n) not in top]
    also = [top[_ident(package, n)] for n in names if _ident(package, n) in top]
    lines = [*_title(f"``{path}``: {title}", "="), f".. automodule:: {path}", "   :no-members:", "",
             *_summary(path, own)]
    if also:  # one page per object: a top-level name is documented there
        lines += [f"Also exported here (documented at the top level): "
                  f"{', '.join(f':obj:`refshaper.{n}`' for n in also)}.", ""]
    exported = {_ident(package, n) for n in names} | set(top)
    for name in _public_modules(package):
        try:
            module = importlib.import_module(name)
        except ImportError:  # a module needing an optional extra the build does not have
            continue
        own = [n for n in _all(module) if hasattr(module, n) and _ident(module, n) not in exported
               and not inspect.ismodule(getattr(module, n))]
        exported |= {_ident(module, n) for n in own}  # each object once: where it is listed first
        parent, _, last = name.rpartition(".")
        shadowed = getattr(importlib.import_module(parent), last, module) is not module  # function design, module design
        lines += [*_title(f"``{name}``", "-"),
                  *([] if shadowed else [f".. automodule:: {name}", "   :no-members:", ""]),
                  *_summary(name, own)]
    return "\n".join(lines)


#: The C core's public header (issue 23), shown in the reference where the repository has it.
C_HEADER = Path(__file__).resolve().parents[2] / "c" / "refshaper.h"


def c_page(header: Path, outdir: Path) -> str:
    rel = Path("..", "..", header.relative_to(header.parents[1]))  # from docs/api/ to the repository's c/
    guide = " (the guide: :doc:`../c`)" if (header.parents[1] / "docs" / "c.md").exists() else ""
    return "\n".join([*_title("C core: ``c/refshaper.h``", "="),
                      f"The public header of the C core{guide}, as it is in the repository.", "",
                      f".. literalinclude:: {rel.as_posix()}", "   :language: c", ""])


def write_pages(outdir: Path) -> list[Path]:
    """Write ``index.rst`` and one page per entry of :data:`SUBPACKAGES` into ``outdir``; return what changed."""
    outdir.mkdir(parents=True, exist_ok=True)
    _LISTED.clear()
    pages = {"refshaper": top_level_page()}
    for path, title in SUBPACKAGES.items():
        if importlib.import_module(path).__name__ != path:
            continue  # an old path aliasing a moved package (_moved.py): documented where it lives now
        pages[path] = package_page(path, title)
    if C_HEADER.exists():
        pages["c"] = c_page(C_HEADER, outdir)
    index = [*_title("API reference", "="),
             "Generated from the numpydoc docstrings of the installed package.", "",
             ".. toctree::", "   :maxdepth: 1", "", *[f"   {p}" for p in pages], ""]
    pages["index"] = "\n".join(index)
    stale = [p for p in (outdir / "generated").glob("*.rst") if p.stem not in _LISTED]
    stale += [p for p in outdir.glob("*.rst") if p.stem not in pages]
    for p in stale:  # a name no longer listed (moved, removed): its old stub would be an orphan page
        p.unlink()
    changed = []
    for name, text in pages.items():
        p = outdir / f"{name}.rst"
        if not p.exists() or p.read_text(encoding="utf-8") != text:  # unchanged pages keep Sphinx's cache valid
            p.write_text(text, encoding="utf-8")
            changed.append(p)
    return changed
