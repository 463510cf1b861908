"""A docstring that numpydoc cannot parse is a Sphinx warning (``-W``: a failed build), not a line on stderr.

numpydoc reports an unknown section (a misspelt ``Retruns``) with Python's :func:`warnings.warn`, which Sphinx does
not count, and a malformed one (``See Also`` it cannot read) with an exception; a paragraph written after the
entries of ``Parameters`` (or ``Attributes``) it silently reads as more parameters, each line a bold "name".
Before numpydoc rewrites a docstring, this parses it the same way and logs each of those as a Sphinx warning at the
docstring's object (the paragraph belongs before ``Parameters``, or in ``Notes``).
"""

from __future__ import annotations

import re
import warnings

from numpydoc.docscrape_sphinx import get_doc_object
from sphinx.util import logging

logger = logging.getLogger(__name__)

#: One entry name of a Parameters-like section: ``x``, ``*args``, ``**kwargs`` (several separated by commas).
ENTRY = re.compile(r"^\*{0,2}[A-Za-z_]\w*$")
ENTRY_SECTIONS = ("Parameters", "Other Parameters", "Attributes")


def check(app, what, name, obj, options, lines) -> None:
    if what == "module" and not lines:
        return
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            doc = get_doc_object(obj, what, "\n".join(lines), builder=app.builder,
                                 config={"show_class_members": app.config.numpydoc_show_class_members})
        except Exception as exc:  # noqa: BLE001 - numpydoc's parse errors are ValueError, and it may raise others
            logger.warning(f"numpydoc cannot parse the docstring of {name}: {exc}", type="numpydoc",
                           subtype="parse")
            return
    for w in caught:
        logger.warning(f"numpydoc, docstring of {name}: {w.message}", type="numpydoc", subtype="parse")
    for section in ENTRY_SECTIONS:
        for entry in doc[section] if section in doc else ():
            if not all(ENTRY.match(part.strip()) for part in entry.name.split(",")):
                logger.warning(f"numpydoc, docstring of {name}: {entry.name[:60]!r} is read as an entry of "
                               f"{section}: a paragraph after the entries belongs before {section} or in Notes",
                               type="numpydoc", subtype="parse")


def setup(app):
    app.connect("autodoc-process-docstring", check, priority=400)  # before numpydoc's own handler (500)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
