"""What a reference that Sphinx cannot find is: a real name documented under another path, a real name the site
does not document, or a broken one.

A docstring may name an object by the module that defines it (``:func:`refshaper.missions.ulog.read_ulog```),
relatively (``:func:`.comparison.compare```, ``:meth:`update```), or name something outside the reference
(``numpy.gradient``, a private module). Sphinx (``nitpicky``) would call each of them broken. Here each unresolved
``py`` reference is looked up in the installed package, in the context of the page (its module and class):

- the same object documented under another name (``refshaper.missions.read_ulog``): the reference links there,
  so moving a module inside the package moves no link;
- an existing object the site does not document (a private module, NumPy): plain code, no warning;
- a name the gallery page's own example script defines (its ``ReferenceLoop``): plain code;
- a bare member name (``:meth:`update``` in a summary table, where the class is not the context) that some
  documented class has: plain code;
- nothing by that name: left to Sphinx, which warns, and ``-W`` fails the build.
"""

from __future__ import annotations

import importlib
import inspect
import re
import sys
from functools import cache
from pathlib import Path

from docutils import nodes

_MISSING = object()


class Field(tuple):
    """A dataclass field without a default: (the class, the field's name)."""


@cache
def resolve(dotted: str):
    """The object ``dotted`` names (a module, or attributes of one), or ``_MISSING``."""
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except Exception:  # noqa: BLE001 - any failure to import means "not this prefix"
            continue
        for attr in parts[i:]:
            nxt = getattr(obj, attr, _MISSING)
            if nxt is _MISSING:  # a dataclass field without a default, or an instance attribute: no class attribute
                fields = getattr(obj, "__dataclass_fields__", {})
                if attr in fields or attr in getattr(obj, "__annotations__", {}) or _sets(obj, attr):
                    nxt = Field((obj, attr))
                else:
                    return _MISSING
            obj = nxt
        return obj
    return _MISSING


def _sets(cls, attr: str) -> bool:
    """Whether a class of ``cls``'s MRO assigns ``self.<attr>`` in its ``__init__``."""
    if not isinstance(cls, type):
        return False
    for k in cls.__mro__:
        init = k.__dict__.get("__init__")
        try:
            if init is not None and f"self.{attr} =" in inspect.getsource(init):
                return True
        except (OSError, TypeError):
            continue
    return False


def candidates(target: str, module: str | None, klass: str | None, page: str = "") -> list[str]:
    """The full names ``target`` may mean on a page of ``module`` (and ``klass``), most specific first; ``page``
    is the document's name (an API stub is named after the object it documents, whose defining module and class
    are the docstring's own context)."""
    rel = target.lstrip(".~")
    out = []
    subject = resolve(page.rsplit("/", 1)[-1]) if page.startswith("api/") else _MISSING
    if subject is not _MISSING and not isinstance(subject, Field):
        home = getattr(subject, "__module__", None) or getattr(subject, "__name__", None)
        if isinstance(subject, type):
            out.append(f"{home}.{subject.__qualname__}.{rel}")
        if home:
            out.append(f"{home}.{rel}")
    if module and klass:
        out.append(f"{module}.{klass}.{rel}")
    while module:  # the page's module, then its packages (a sibling module: ``_law_kernel``, ``.comparison``)
        out.append(f"{module}.{rel}")
        module = module.rpartition(".")[0]
    out += [rel, f"refshaper.{rel}"]
    return out


def _key(obj):
    return (id(obj[0]), obj[1]) if isinstance(obj, Field) else id(obj)


def documented(env) -> dict:
    """Object identity -> the full name of its entry in the reference (the shortest when there are several)."""
    objects = env.get_domain("py").objects
    cache = env.app.__dict__.setdefault("_refshaper_documented", {})
    if cache.get("n") != len(objects):
        table: dict = {}
        for name in sorted(objects, key=lambda n: (n.count("."), len(n))):
            obj = resolve(name)
            if obj is not _MISSING:
                table.setdefault(_key(obj), name)
        cache.update(n=len(objects), table=table)
    return cache["table"]


def link_for(app, fromdocname: str, fullname: str, contnode):
    entry = app.env.get_domain("py").objects[fullname]
    uri = app.builder.get_relative_uri(fromdocname, entry.docname) + "#" + entry.node_id
    ref = nodes.reference("", "", internal=True, refuri=uri, reftitle=fullname)
    ref += contnode
    return ref


def _defined_in_example(app, docname: str, name: str) -> bool:
    """Whether a gallery page's example script defines ``name`` at its top level (a class of the example itself)."""
    if not docname.startswith("gallery/"):
        return False
    examples = Path(app.config.sphinx_gallery_conf["examples_dirs"])
    script = examples / f"{docname.split('/', 1)[1]}.py"
    head = name.split(".")[0]
    return script.exists() and re.search(rf"^(class|def)\s+{re.escape(head)}\b|^{re.escape(head)}\s*=",
                                         script.read_text(encoding="utf-8"), flags=re.M) is not None


def missing_reference(app, env, node, contnode):
    if node.get("refdomain") != "py":
        return None
    target = node.get("reftarget", "")
    table = documented(env)
    for name in candidates(target, node.get("py:module"), node.get("py:class"), node.get("refdoc", "")):
        obj = resolve(name)
        if obj is _MISSING:
            continue
        alias = table.get(_key(obj))
        if alias is not None:
            return link_for(app, node["refdoc"], alias, contnode)
        return contnode  # real, not on the site: plain code
    if _defined_in_example(app, node.get("refdoc", ""), target.lstrip(".~")):
        return contnode
    if "." not in target.lstrip(".~"):
        bare = target.lstrip(".~")
        if any(name.endswith("." + bare) for name in env.get_domain("py").objects):
            return contnode
        if any(n.startswith("refshaper") and hasattr(m, bare) for n, m in list(sys.modules.items())):
            return contnode  # a summary table's row names its own module's function: real, context unknown
    return None


def setup(app):
    app.connect("missing-reference", missing_reference)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
