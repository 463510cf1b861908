"""docs/quickstart.md runs as printed: in a fresh folder holding the repository's ``tests`` (for its mission file),
each ``toml`` block whose first line names a file is written to it, each ``console`` command runs (``refshaper``
as this interpreter's ``python -m refshaper``, stderr with stdout) and its shown output is checked, and each
``python`` block runs and prints the ``text`` block that follows it.

Shown output: its lines must appear in that order in what the command prints (lines between may be left out; a
``...`` line stands for those), each line matched whole, with ``...`` inside a line standing for any text.

The page's one slow command (``refshaper reproduce --out report``, the whole reproduction) starts with the session and
runs on the other core while the other tests run (``EARLY``, tests/background.py).
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import background
import refshaper

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "quickstart.md"
BLOCK = re.compile(r"```(\w+)\n(.*?)```", re.S)


def _lines_match(shown: list[str], got: list[str]) -> str | None:
    """None when the ``shown`` lines appear in order in ``got``; else the first shown line not found."""
    k = 0
    for line in shown:
        if line.strip() == "...":
            continue
        pattern = re.compile(".*?".join(re.escape(part) for part in line.split("...")) + r"\Z")
        while k < len(got) and not pattern.match(got[k]):
            k += 1
        if k == len(got):
            return line
        k += 1
    return None


def _console(block: str) -> list[tuple[str, list[str]]]:
    steps: list[tuple[str, list[str]]] = []
    for line in block.splitlines():
        if line.startswith("$ "):
            steps.append((line[2:], []))
        else:
            steps[-1][1].append(line)
    return steps


def _run(command: str, cwd: Path, env: dict | None = None) -> str:
    if command.startswith("refshaper "):
        command = f"{sys.executable} -m {command}"
    env = {**(os.environ if env is None else env), "PYTHONPATH": str(Path(refshaper.__file__).resolve().parents[1])}
    done = background.run(command, shell=True, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          text=True, timeout=900)
    return done.stdout


#: The page's slow command, run in the background from the start of the session (tests/background.py) in a folder
#: of its own set up as the test's (the repository's ``tests`` in it): it reads nothing the page writes before it and
#: writes only its ``--out`` folder, which the test then moves into its own folder, where the page's next commands
#: read it. Its output is checked where the page shows it, as every other command's.
EARLY = {"refshaper reproduce --out report": "report"}


@background.job("quickstart-reproduce", needed_by=("test_the_quickstart_runs_as_printed",))
def _early(workdir: Path, env: dict) -> dict[str, tuple[str, Path]]:
    done = {}
    for command, out in EARLY.items():
        folder = workdir / str(len(done))
        folder.mkdir()
        (folder / "tests").symlink_to(ROOT / "tests")
        done[command] = (_run(command, folder, env), folder / out)
    return done


def test_the_quickstart_runs_as_printed(tmp_path):
    text = PAGE.read_text(encoding="utf-8")
    (tmp_path / "tests").symlink_to(ROOT / "tests")
    blocks = BLOCK.findall(text)
    commands = [c for k, body in blocks if k == "console" for c, _ in _console(body)]
    assert set(EARLY) <= set(commands), f"EARLY names commands the page no longer has: {set(EARLY) - set(commands)}"
    early = background.result("quickstart-reproduce")
    kinds = [k for k, _ in blocks]
    assert kinds.count("console") >= 5 and "python" in kinds and "toml" in kinds
    for i, (kind, body) in enumerate(blocks):
        if kind == "toml":
            name = body.splitlines()[0].removeprefix("#").strip()
            assert name.endswith(".toml"), f"a toml block names its file on its first line: {name!r}"
            (tmp_path / name).write_text(body, encoding="utf-8")
        elif kind == "console":
            for command, shown in _console(body):
                if command in early:
                    printed, written = early[command]
                    if written.exists():  # (else the command failed: its output says why, below)
                        shutil.move(written, tmp_path / EARLY[command])
                    got = printed.splitlines()
                else:
                    got = _run(command, tmp_path).splitlines()
                missing = _lines_match(shown, got)
                assert missing is None, f"$ {command}\nexpected the line {missing!r} in:\n" + "\n".join(got)
        elif kind == "python":
            assert blocks[i + 1][0] == "text", "a python block is followed by what it prints"
            printed = io.StringIO()
            cwd = os.getcwd()
            try:
                os.chdir(tmp_path)
                with contextlib.redirect_stdout(printed):
                    exec(compile(body, "docs/quickstart.md", "exec"), {})  # noqa: S102 - the page's own example
            finally:
                os.chdir(cwd)
            assert printed.getvalue().splitlines() == blocks[i + 1][1].splitlines()


@pytest.mark.parametrize("shown, got, ok", [
    (["a ... c"], ["x", "a b c"], True),
    (["a", "...", "c"], ["a", "b", "c"], True),
    (["c", "a"], ["a", "b", "c"], False),
    (["a b"], ["a b c"], False),
])
def test_the_matching_rule(shown, got, ok):
    assert (_lines_match(shown, got) is None) == ok
