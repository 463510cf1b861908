"""A sphinx-gallery image scraper for the figures the examples write to files.

The examples are scripts to copy: they save their figures (``fig.savefig(out / name)``) into the folder named by
``REFSHAPER_EXAMPLE_OUT`` and close them, so the stock matplotlib scraper sees nothing. After each code block this
scraper shows every PNG that appeared (or was rewritten) in that folder since the last block, in the order written.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from sphinx_gallery.scrapers import figure_rst

_seen: dict[Path, float] = {}


def written_pngs(block, block_vars, gallery_conf) -> str:
    out = Path(os.environ["REFSHAPER_EXAMPLE_OUT"])
    new = sorted((p for p in out.glob("*.png") if _seen.get(p) != p.stat().st_mtime), key=lambda p: p.stat().st_mtime)
    shown = []
    for png in new:
        _seen[png] = png.stat().st_mtime
        dest = next(block_vars["image_path_iterator"])
        shutil.copyfile(png, dest)
        shown.append(dest)
    return figure_rst(shown, gallery_conf["src_dir"])
