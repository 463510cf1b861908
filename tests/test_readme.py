"""The README's Python examples run as printed (in order, in one namespace), and its quick start names the two
commands `.ci/run` and a new user run."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def test_python_examples_run(capsys):
    blocks = re.findall(r"```python\n(.*?)```", README, flags=re.S)
    assert len(blocks) >= 2
    namespace: dict = {}
    for code in blocks:
        exec(compile(code, "README.md", "exec"), namespace)  # noqa: S102 - the README's own examples
    printed = capsys.readouterr().out
    assert "[True, True, True]" in printed  # the tracker's limits hold on the noisy target
    assert "FAIL overload (18)" in printed  # the finding the README explains after the example


def test_quick_start_commands_are_what_ci_runs():
    bash = re.findall(r"```bash\n(.*?)```", README, flags=re.S)
    assert bash[0].strip() == "pip install . && refshaper reproduce --out report"
    assert bash[1].strip() == 'pip install ".[test]" && python -m pytest'
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert ci.strip().splitlines()[-1] == bash[1].strip()


def test_the_docs_build_command_is_the_one_the_suite_runs():
    bash = re.findall(r"```bash\n(.*?)```", README, flags=re.S)
    assert 'pip install ".[docs]" && sphinx-build -W -b html docs docs/_build/html' in [b.strip() for b in bash]
    site_test = (ROOT / "tests" / "test_docs_site.py").read_text(encoding="utf-8")
    assert '"-W"' in site_test and '"-b", "html"' in site_test


def test_package_version_is_the_changelogs():
    import tomllib

    import refshaper

    meta = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]["version"]
    assert meta == refshaper.__version__
    assert f"## {meta}" in (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
