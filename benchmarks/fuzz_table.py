"""The fuzz corpus's table of docs/reliability.md (section 3): every command that reads a file, on every case.

    python benchmarks/fuzz_table.py [--out docs/reliability.md]

Runs the corpus of ``tests/fuzz_corpus.py`` in process (every case of every command, judged by
``fuzz_corpus.judge``: a complete output or one error line, never a traceback) and writes the table input class x
command -> verdicts (cases per cell in brackets) into the ``fuzz`` block. ``tests/test_fuzz_commands.py`` checks
every cell of that block against the verdicts it computes, so the table cannot drift from the code.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import fuzz_corpus  # noqa: E402  (the corpus lives beside the tests that use it)

from refshaper.output.markdown import replace_block  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "reliability.md"))
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="refshaper-fuzz-") as tmp:
        text = fuzz_corpus.table(Path(tmp))
    replace_block(args.out, "fuzz", "Written by `python benchmarks/fuzz_table.py`.\n\n" + text, append=False)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
