"""Every figure the docs state comes from a script, and every path the sources and docs cite exists.

1. Every marked block ``<!-- NAME:begin --> ... <!-- NAME:end -->`` of ``docs/*.md`` and ``README.md`` (the blocks a
   script rewrites, :func:`refshaper.output.markdown.replace_block`) names the command that wrote it, and that command's
   source exists and writes a block of that name: a ``benchmarks/*.py`` script, or ``refshaper compare --docs``.
2. A page a script writes whole (``docs/benchmarks.md``) names it, and so does each section rerun alone.
3. Every path of this repository cited in ``src/``, ``docs/``, ``tests/``, ``benchmarks/``, ``c/``, ``examples/`` and
   the README (``tests/test_x.py``, ``docs/x.md``, ``src/refshaper/...``, ...) exists.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"<!-- ([\w-]+):begin -->(.*?)<!-- \1:end -->", re.S)
SCRIPT = re.compile(r"benchmarks/[\w]+\.py")
#: writers that are not benchmarks: the command whose ``--docs`` rewrites a block, and the source that does it
COMMANDS = {"refshaper compare": ROOT / "src" / "refshaper" / "compare" / "comparison_report.py"}

#: Paths of this repository a text may name without the file existing, each with the reason.
NOT_FILES = {
    "examples/NAME.py": "a pattern (any example script)",
    "tests/test_x.py": "a pattern (this module's docstring)",
    "docs/x.md": "a pattern (this module's docstring)",
    "src/refshaper/methods/baselines/_alpha_beta_kernel.py": "the worked example of adding a method "
                                                             "(docs/architecture.md): files "
                                                             "tests/test_architecture_example.py writes into a copy",
    "src/refshaper/methods/baselines/alpha_beta.py": "the same worked example",
}
CITED = re.compile(r"(?<![\w./-])((?:tests|benchmarks|docs|examples|c|src/refshaper|\.ci)/[\w./-]*\w"
                   r"\.(?:py|md|c|h|toml|json|csv|txt|sh))(?![\w])")


def _docs():
    return sorted(ROOT.glob("docs/**/*.md")) + [ROOT / "README.md"]


def _blocks():
    for doc in _docs():
        for m in BLOCK.finditer(doc.read_text(encoding="utf-8")):
            yield pytest.param(doc, m.group(1), m.group(2), id=f"{doc.name}:{m.group(1)}")


@pytest.mark.parametrize("doc, marker, body", list(_blocks()))
def test_every_marked_block_names_the_script_that_writes_it(doc, marker, body):
    scripts = SCRIPT.findall(body)
    commands = [c for c in COMMANDS if c in body]
    assert scripts or commands, f"{doc.name}: block {marker!r} does not name the script that writes it"
    writers = [ROOT / s for s in scripts] + [COMMANDS[c] for c in commands]
    for w in writers:
        assert w.is_file(), f"{doc.name}: block {marker!r} names {w.relative_to(ROOT)}, which does not exist"
    assert any(re.search(rf"""["']{re.escape(marker)}["']""", w.read_text(encoding="utf-8")) for w in writers), (
        f"{doc.name}: block {marker!r}: none of {[str(w.relative_to(ROOT)) for w in writers]} writes it")


def test_every_cited_path_exists():
    texts = (sorted(ROOT.glob("src/**/*.py")) + _docs() + [ROOT / "CHANGELOG.md"] + sorted(ROOT.glob("tests/*.py"))
             + sorted(ROOT.glob("benchmarks/*.py")) + sorted(ROOT.glob("c/**/*.[ch]")) + sorted(ROOT.glob("c/*.py"))
             + sorted(ROOT.glob("examples/**/*.py")))
    missing = {}
    for f in texts:
        for m in CITED.finditer(f.read_text(encoding="utf-8", errors="replace")):
            p = m.group(1)
            # a file of c/ may cite a path from c/ (its Makefile's directory)
            if p not in NOT_FILES and not (ROOT / p).exists() and not (ROOT / f.relative_to(ROOT).parts[0] / p).exists():
                missing.setdefault(p, []).append(str(f.relative_to(ROOT)))
    assert not missing, f"cited paths that do not exist (path: citing files): {missing}"


#: Pages a script writes whole (outside marked blocks): the page and its writer.
WHOLE_PAGES = {"docs/benchmarks.md": "benchmarks/run_all.py"}


@pytest.mark.parametrize("page, writer", sorted(WHOLE_PAGES.items()))
def test_a_page_written_whole_names_its_writer_and_each_rerun_section_too(page, writer):
    text = (ROOT / page).read_text(encoding="utf-8")
    first = text.split("\n## ", 1)[0]
    assert f"`python {writer}" in first, f"{page}: its first paragraph does not name {writer}"
    assert (ROOT / writer).is_file()
    reruns = re.findall(r"^Rerun alone by `([^`]+)`", text, re.M)
    assert all(r.startswith(f"python {writer} --only ") for r in reruns), reruns
