"""Sphinx configuration of refshaper's documentation site.

Build it with ``sphinx-build -W -b html docs docs/_build/html`` (warnings are errors) after
``pip install ".[docs]"``. The site works offline: the theme's fonts and scripts are bundled, no analytics, no
external links in the navigation bar, and no extension that loads anything from the network.
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

import refshaper  # noqa: E402

import api_pages  # noqa: E402

project = "refshaper"
author = "refshaper developers"
copyright = "refshaper developers"
release = version = refshaper.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
    "numpydoc_strict",
    "api_resolve",
    "api_links",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
smartquotes = False  # the text as written (the generated tables and code-like names keep their quotes)
exclude_patterns = ["_build", "_templates", "img", "**/*.ipynb", "**/*.zip", "**/*.py", "**/*.json",
                    "**/*.md5", "**/*.pickle"]
templates_path = ["_templates"]

# --- warnings as errors catch what matters --------------------------------------------------------------------------
nitpicky = True
suppress_warnings = [
    "myst.header",  # the generated blocks (compare) open at level 2 inside a level-2 section
    "misc.highlighting_failure",  # a transcript the console lexer cannot colour is shown plain (cosmetic only)
]

# --- the API reference ------------------------------------------------------------------------------------------------
api_pages.write_pages(HERE / "api")
autosummary_generate = True
autosummary_imported_members = True
autodoc_default_options = {"members": True, "undoc-members": False, "inherited-members": False}
autodoc_typehints = "none"  # the numpydoc Parameters section is the signature's documentation
autodoc_member_order = "bysource"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_validation_checks: set[str] = set()
numpydoc_xref_param_type = False

# --- the guides (Markdown) --------------------------------------------------------------------------------------------
myst_enable_extensions = ["colon_fence"]
myst_heading_anchors = 3

# --- the gallery: each example run on small data ----------------------------------------------------------------------
os.environ["REFSHAPER_EXAMPLE_SMALL"] = "1"
os.environ.setdefault("REFSHAPER_EXAMPLE_OUT", tempfile.mkdtemp(prefix="refshaper-gallery-"))
os.environ.setdefault("MPLBACKEND", "Agg")
sphinx_gallery_conf = {
    "examples_dirs": str(HERE.parent / "examples"),
    "gallery_dirs": "gallery",
    "filename_pattern": r".*\.py$",
    "ignore_pattern": r"(^|/)_[^/]*\.py$",
    "image_scrapers": ("matplotlib", "gallery_files.written_pngs"),
    "download_all_examples": False,
    "remove_config_comments": True,
    "show_memory": False,
    "line_numbers": False,
    "min_reported_time": 1e9,  # no per-example timing footer (it differs per machine)
    "write_computation_times": False,
    "abort_on_example_error": True,
    "run_stale_examples": True,  # every build runs every example on the library as it is (no stale output)
}

# --- the page --------------------------------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"refshaper {release}"
html_static_path: list[str] = []
html_show_sourcelink = False
html_copy_source = False
# the search lists its hits without fetching each page for a summary: a fetch of a file: page is refused by the
# browser (no CORS for file:), and the site must search offline from its folder
html_show_search_summary = False
html_context = {"default_mode": "auto"}  # light or dark as the reader's system prefers (unset, the theme logs an error)
html_theme_options = {
    "navigation_with_keys": False,
    "header_links_before_dropdown": 4,
    "show_toc_level": 2,
    "icon_links": [],
    "use_edit_page_button": False,
    "show_version_warning_banner": False,
    "navbar_end": ["theme-switcher", "navbar-icon-links"],
    "footer_start": ["copyright"],
    "footer_center": [],
    "footer_end": ["sphinx-version"],
}


# --- every guide in the site -----------------------------------------------------------------------------------------
def _list_every_guide(app, docname, source):
    """A guide of ``docs/`` that ``guides.md``'s toctree does not list yet (one just added) is appended to the
    toctree as the page is read, so it is in the site and its navigation at once."""
    if docname != "guides":
        return
    head, sep, tail = source[0].partition(":caption: Guides\n")
    body, fence, rest = tail.partition("```")
    listed = set(body.split())
    unlisted = sorted(p.stem for p in HERE.glob("*.md") if p.stem not in ("index", "guides") and p.stem not in listed)
    source[0] = head + sep + body + "".join(f"{n}\n" for n in unlisted) + fence + rest


def setup(app):
    app.connect("source-read", _list_every_guide)
