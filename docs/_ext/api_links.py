"""Names in the guides' inline code become links to the API reference.

The guides (and the examples of the gallery) are text that reads well on its own (``docs/*.md``, where benchmarks rewrite marked blocks), so they
name the API as inline code (`` `refshaper.track` ``, `` `Tracker` ``, `` `Limits(v_max, ...)` ``) rather than
with Sphinx roles. After the references are resolved, each such literal that names a documented Python object
(as written, or under ``refshaper.``) is wrapped in a link to its entry; a literal that starts with ``refshaper.``
and names nothing the installed package has (a module moved or a name removed) is a warning, which ``-W`` makes a
failed build: a guide cannot silently go stale.
"""

from __future__ import annotations

import re

from docutils import nodes
from sphinx.addnodes import pending_xref
from sphinx.util import logging

from api_resolve import _MISSING, _key, documented, link_for, resolve

logger = logging.getLogger(__name__)

#: ``refshaper.h``, ``refshaper.toml``: a file's name, not a Python name.
FILE_SUFFIXES = {"h", "c", "py", "toml", "md", "json", "csv", "html", "txt", "so", "a", "ulg", "plan", "png"}

NAME = re.compile(r"^(?P<name>[A-Za-z_]\w*(?:\.[A-Za-z_]\w*)*)(?:\(.*\))?$", re.S)


def link_literals(app, doctree, docname) -> None:
    if not (str(app.env.doc2path(docname)).endswith(".md") or docname.startswith("gallery/")):
        return  # the guides and the gallery (the examples' text); the API pages' docstrings use roles
    objects = app.env.get_domain("py").objects
    for node in list(doctree.findall(nodes.literal)):
        if any(isinstance(a, (nodes.reference, pending_xref)) for a in _ancestors(node)):
            continue
        m = NAME.match(node.astext().strip())
        if not m:
            continue
        name = m["name"]
        target = next((c for c in (name, f"refshaper.{name}") if c in objects), None)
        if target is None and name.startswith("refshaper.") and name.rsplit(".", 1)[-1] not in FILE_SUFFIXES:
            obj = resolve(name)
            if obj is _MISSING:
                logger.warning(f"`{node.astext()}` names nothing in the installed refshaper", location=node,
                               type="refshaper", subtype="stale-name")
                continue
            target = documented(app.env).get(_key(obj))  # documented under another path (a re-export)
        if target is not None:
            node.replace_self(link_for(app, docname, target, node.deepcopy()))


def _ancestors(node):
    while node.parent is not None:
        node = node.parent
        yield node


def setup(app):
    app.connect("doctree-resolved", link_literals)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
