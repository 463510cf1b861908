"""The documentation site (``docs/``, Sphinx): built with warnings as errors, complete, and opened offline in Chromium.

The site is built once per run, as a user builds it (``python -m sphinx -W -b html docs OUT``, in a subprocess, with
the refshaper under test first on the path), into a temporary folder: the build starts with the session and runs on
the other core while the other tests run (tests/background.py); the tests below wait for it. Then: every public name
has its page; the guides' names link to the API; each marked block that a benchmark writes into a guide is on its
page as written (every table row, cell by cell); each example of the gallery ran and shows its output and figures;
the index, an API page and a search open in headless Chromium with no console error and no request for anything
outside the built site. The checks the build itself makes (a broken reference or a stale name in a guide fails it)
are shown failing on a small project of their own.

Needs the ``docs`` extra (in the test extra); outside CI the test skips without Sphinx, in CI (``CI=true``) a
missing Sphinx or Chromium is a failure (``tests/browser.py`` drives the browser).
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
import time
from html.parser import HTMLParser
from pathlib import Path

import pytest

import background
import refshaper
from browser import Browser, find_chromium

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
IN_CI = bool(os.environ.get("CI"))
#: Subpackages documented by their own path (docs/_ext/api_pages.py: SUBPACKAGES holds them all).
SUBPACKAGES = ("refshaper.missions", "refshaper.compare", "refshaper.interop", "refshaper.limits",
               "refshaper.references", "refshaper.methods")


def _need(what: str, reason: str) -> None:
    if IN_CI:
        pytest.fail(f"CI=true but {reason}: .ci/run must install {what}")
    pytest.skip(reason)


def _env(base: dict | None = None) -> dict:
    base = dict(os.environ if base is None else base)
    here = str(Path(refshaper.__file__).resolve().parents[1])  # the refshaper under test first on the path
    path = os.pathsep.join([here] + [p for p in base.get("PYTHONPATH", "").split(os.pathsep) if p])
    return {**base, "PYTHONPATH": path, "MPLBACKEND": "Agg"}


def _sphinx(src: Path, out: Path, *extra: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return background.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html", *extra,
                           "-d", str(out / ".doctrees"), str(src), str(out)], env=_env(env), capture_output=True,
                          text=True, timeout=1200)


_DOCS_EXTRA = ("sphinx", "numpydoc", "myst_parser", "sphinx_gallery", "pydata_sphinx_theme")


@background.job("docs-site", needed_by=("site",))
def _build_site(workdir: Path, env: dict):
    """The site's build (in the background from the start of the session: tests/background.py)."""
    if any(importlib.util.find_spec(m) is None for m in _DOCS_EXTRA):
        return None
    t0 = time.perf_counter()
    proc = _sphinx(DOCS, workdir, env=env)
    return workdir, proc, time.perf_counter() - t0


@pytest.fixture(scope="module")
def site():
    for module in _DOCS_EXTRA:
        if importlib.util.find_spec(module) is None:
            _need('the docs extra (pip install ".[docs]")', f"{module} is not installed")
    out, proc, seconds = background.result("docs-site")
    print(f"\nsphinx-build -W: {seconds:.1f} s")
    return out, proc, seconds


@pytest.fixture(scope="module")
def html(site):
    out, proc, _ = site
    assert proc.returncode == 0, f"sphinx-build -W failed:\n{proc.stderr[-6000:]}"
    return out


def test_the_site_builds_with_warnings_as_errors(site):
    out, proc, seconds = site
    assert proc.returncode == 0, f"sphinx-build -W failed:\n{proc.stderr[-6000:]}"
    assert "WARNING" not in proc.stderr and "ERROR" not in proc.stderr, proc.stderr
    assert (out / "index.html").exists() and (out / "search.html").exists()


def _api_page(out: Path, name: str) -> Path:
    return out / "api" / "generated" / f"{name}.html"


def test_every_public_name_has_its_page(html):
    names = [n for n in refshaper.__all__ if not n.startswith("__") and n != "references"]
    missing = [n for n in names if not _api_page(html, f"refshaper.{n}").exists()]
    assert not missing, f"public names without an API page: {missing}"
    for path in SUBPACKAGES:
        module = importlib.import_module(path)
        page = html / "api" / f"{path}.html"
        assert page.exists(), path
        text = page.read_text(encoding="utf-8")
        for n in module.__all__:
            # its own page, or (re-exported from the top level) a link to refshaper.<n>'s
            assert (_api_page(html, f"{path}.{n}").exists() or f"refshaper.{n}.html" in text), f"{path}.{n}"


def test_the_c_header_is_in_the_reference(html):
    header = ROOT / "c" / "refshaper.h"
    if not header.exists():
        pytest.skip("no C core in this checkout")
    page = (html / "api" / "c.html").read_text(encoding="utf-8")
    functions = re.findall(r"^\w[\w ]*\b(rs_\w+)\s*\(", header.read_text(encoding="utf-8"), flags=re.M)
    assert functions and all(f in page for f in functions), functions


class _Text(HTMLParser):
    """The text of an HTML page's main article, and its tables as rows of cell texts."""

    def __init__(self):
        super().__init__()
        self.rows: list[list[str]] = []
        self._cell: list[str] | None = None
        self._row: list[str] | None = None
        self.text: list[str] = []

    def handle_starttag(self, tag, attrs):
        if tag == "tr":
            self._row = []
        elif tag in ("td", "th") and self._row is not None:
            self._cell = []

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None and self._row is not None:
            self._row.append(" ".join("".join(self._cell).split()))
            self._cell = None
        elif tag == "tr" and self._row is not None:
            self.rows.append(self._row)
            self._row = None

    def handle_data(self, data):
        self.text.append(data)
        if self._cell is not None:
            self._cell.append(data)


def _parse(path: Path) -> _Text:
    p = _Text()
    p.feed(path.read_text(encoding="utf-8"))
    return p


def _md_cells(line: str) -> list[str]:
    """A Markdown table row's cells as they read once rendered (no emphasis or code marks)."""
    cells = re.split(r"(?<!\\)\|", line.strip().strip("|"))  # an escaped \| is part of its cell
    return [" ".join(re.sub(r"\*\*|`", "", c.replace("\\|", "|")).split()) for c in cells]


def test_the_generated_blocks_are_shown_as_written(html):
    blocks = 0
    for md in sorted(DOCS.glob("*.md")):
        text = md.read_text(encoding="utf-8")
        for marker, body in re.findall(r"<!-- ([\w-]+):begin -->\n(.*?)<!-- \1:end -->", text, flags=re.S):
            blocks += 1
            page = _parse(html / f"{md.stem}.html")
            rows = [_md_cells(line) for line in body.splitlines()
                    if line.startswith("|") and not re.fullmatch(r"\|[\s:|-]+\|", line.strip())]
            assert rows, f"{md.name}: block {marker} has no table"
            missing = [r for r in rows if r not in page.rows]
            assert not missing, f"{md.name}: rows of block {marker} not on its page as written: {missing[:3]}"
            prose = [line for line in body.splitlines() if line.strip() and not line.startswith(("|", "#", "-"))]
            if prose:  # the block's first sentence (its command and date, mostly), as written
                words = " ".join(re.sub(r"\*\*|`", "", prose[0]).split())[:60]
                assert words in " ".join("".join(page.text).split()), f"{md.name}: {marker}: {words!r} not shown"
    assert blocks >= 5, f"only {blocks} marked blocks found in docs/*.md"


def test_the_guides_link_names_to_the_api(html):
    tracker = (html / "tracker.html").read_text(encoding="utf-8")
    for target in ("refshaper.track.html#refshaper.track", "refshaper.Tracker.html#refshaper.Tracker",
                   "refshaper.Limits.html#refshaper.Limits"):
        assert f'href="api/generated/{target}"' in tracker, target
    data = (html / "data.html").read_text(encoding="utf-8")
    assert 'href="api/generated/refshaper.missions.SmoothResult.html' in data  # a subpackage's name
    assert 'href="api/generated/refshaper.simulate.html' in data  # `refshaper.closed_loop.simulate`: its public page


def test_the_gallery_ran_every_example(html):
    from test_examples import CASES

    for name, (_needs, expected) in CASES.items():
        page = html / "gallery" / f"{Path(name).stem}.html"
        assert page.exists(), name
        text = page.read_text(encoding="utf-8")
        assert expected in text, f"{name}: its output ({expected!r}) is not on its gallery page"
        assert "Traceback" not in text, name
    smooth = (html / "gallery" / "smooth_mission.html").read_text(encoding="utf-8")
    images = re.findall(r'<img src="(\.\./_images/sphx_glr_smooth_mission_\d+\.png)"', smooth)
    assert len(images) == 2, images  # the 3-D path and the time series it writes
    assert all((html / "gallery" / src).resolve().stat().st_size > 10_000 for src in images)


@pytest.fixture(scope="module")
def browser():
    exe = find_chromium()
    if exe is None:
        _need("Debian's chromium (apt-get install chromium)", "no Chromium found")
    with Browser(exe) as b:
        yield b


PAGES = {
    "index.html": ("", "document.readyState === 'complete' && !!document.querySelector('.bd-sidebar-primary')"),
    "api/generated/refshaper.track.html": ("", "document.readyState === 'complete' && "
                                               "!!document.getElementById('refshaper.track')"),
    "search.html": ("q=Tracker", "document.querySelectorAll('#search-results li').length > 0"),
}


@pytest.mark.parametrize("page", list(PAGES))
def test_pages_open_offline_without_errors(page, html, browser):
    query, ready = PAGES[page]
    run, session = browser.open(html / page, ready=ready, query=query)
    assert run.errors == [], f"{page}: {run.errors}"
    root = html.resolve().as_uri() + "/"
    outside = [u for u in run.external_requests if not u.startswith(root)]
    assert outside == [], f"{page} requested files outside the site: {outside}"
    if page == "search.html":
        hits = browser.evaluate(session, "Array.from(document.querySelectorAll('#search-results li a'))"
                                         ".map(a => a.getAttribute('href'))")
        assert any("refshaper.Tracker.html" in h for h in hits), hits


def test_the_build_fails_on_a_broken_reference_a_stale_name_and_a_bad_docstring(tmp_path):
    """The checks of docs/_ext on a project of their own: a docstring-style reference to nothing, a guide naming
    ``refshaper.<nothing>``, a docstring with a misspelt section and one with a paragraph inside Parameters each fail
    ``-W``; the real names resolve (one linked, one plain)."""
    if importlib.util.find_spec("myst_parser") is None:
        _need('the docs extra (pip install ".[docs]")', "myst-parser is not installed")
    src = tmp_path / "src"
    src.mkdir()
    (src / "conf.py").write_text(
        f"import sys\nsys.path.insert(0, {str(DOCS / '_ext')!r})\n"
        f"sys.path.insert(0, {str(tmp_path)!r})\n"
        "extensions = ['sphinx.ext.autodoc', 'numpydoc', 'myst_parser', 'numpydoc_strict', 'api_resolve', 'api_links']\n"
        "nitpicky = True\nnumpydoc_show_class_members = False\n"
        "source_suffix = {'.rst': 'restructuredtext', '.md': 'markdown'}\n", encoding="utf-8")
    (tmp_path / "badly_documented.py").write_text(
        'def f(x):\n    """One line.\n\n    Parameters\n    ----------\n    x : float\n        A number.\n\n'
        '    Retruns\n    -------\n    float\n    """\n    return x\n\n\n'
        'def g(x):\n    """One line.\n\n    Parameters\n    ----------\n    x : float\n        A number.\n\n'
        '    A paragraph that belongs before the section.\n    """\n    return x\n', encoding="utf-8")
    (src / "index.rst").write_text(".. toctree::\n\n   guide\n\n.. autofunction:: refshaper.track\n\n"
                                   ".. autofunction:: badly_documented.f\n\n.. autofunction:: badly_documented.g\n\n"
                                   "See :func:`refshaper.no_such_function` and :class:`refshaper.tracker.Tracker`.\n",
                                   encoding="utf-8")
    (src / "guide.md").write_text("# Guide\n\n`refshaper.track` and `refshaper.no_such_name` and `numpy.diff`.\n",
                                  encoding="utf-8")
    proc = _sphinx(src, tmp_path / "out")
    assert proc.returncode != 0
    assert "refshaper.no_such_function" in proc.stderr, proc.stderr
    assert "`refshaper.no_such_name` names nothing" in proc.stderr, proc.stderr
    assert "numpydoc, docstring of badly_documented.f: Unknown section Retruns" in proc.stderr, proc.stderr
    assert "badly_documented.g: 'A paragraph that belongs before the section.' is read as an entry" in proc.stderr
    assert "Tracker" not in proc.stderr and "numpy.diff" not in proc.stderr, proc.stderr
    guide = (tmp_path / "out" / "guide.html").read_text(encoding="utf-8")
    assert 'href="index.html#refshaper.track"' in guide
