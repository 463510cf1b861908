"""The source stays clean: ``ruff check src`` and ``mypy`` (configured in pyproject.toml) report nothing.

Both tools come with the test extra; a missing one is a failure, not a skip, since the README's test command
installs the extra. mypy keeps its incremental cache in ``.mypy_cache/`` at the repository's root (ignored by git):
a cold run takes a while, later runs a second or so.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]


def _run(module: str, *args: str, timeout: float) -> None:
    if importlib.util.find_spec(module) is None:
        pytest.fail(f"{module} is not installed: install the test extra: pip install -e '.[test]'")
    cmd = [sys.executable, "-m", module, *args]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, (f"python -m {' '.join([module, *args])} failed (exit {proc.returncode}):\n"
                                  f"{proc.stdout}{proc.stderr}")


def test_ruff_check_src_is_clean():
    _run("ruff", "check", "src", timeout=300)


@pytest.mark.slow
def test_mypy_is_clean():
    _run("mypy", timeout=900)
