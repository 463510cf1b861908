"""Each kind of ``report.html`` (reproduce, compare, smooth, sweep) opened in a real headless Chromium.

For each report: the commands write it on small inputs; the browser loads it from the file with the DevTools
protocol's Runtime, Log, Network and Page domains enabled before navigation; the test waits until every plotly
figure of the page has rendered (``window.refshaperRendered == window.refshaperFigures``, set by the figures'
post-scripts), then fails on any console error, uncaught exception, failed request or request for anything but the
page's own file; finally it takes a screenshot of each figure and checks its pixels are not blank (enough
non-background pixels, several colours), the 3-D (WebGL) ones included.

The browser is Debian's ``chromium`` (``.ci/run`` installs it); ``$CHROMIUM`` names another. Outside CI the test
skips when no browser is found; in CI (``CI=true``) a missing browser or plotly is a failure. Screenshots go to
pytest's temporary folder, or to ``$REFSHAPER_SCREENSHOTS`` (``REFSHAPER_SCREENSHOTS=docs/img`` refreshes the
README's pictures, ``docs/img/report_<kind>.png``).
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pytest

from browser import Browser, find_chromium
from conftest import REPRODUCE_SMALL, SHARED_DATA
from refshaper.cli import main

IN_CI = bool(os.environ.get("CI"))
READY = "window.refshaperFigures > 0 && window.refshaperRendered === window.refshaperFigures"
BOX = SHARED_DATA / "missions" / "px4_MC_mission_box.plan"

#: Each kind of report: the command that writes it on small inputs (``{out}`` is its folder).
COMMANDS = {
    "reproduce": REPRODUCE_SMALL,  # run once per session (tests/conftest.py's ``reproduced``)
    "compare": ["compare", "--scenario", "paper_clean", "--budget", "1", "--quiet", "--no-plots"],
    "smooth": ["smooth", str(BOX), "--no-plots"],
    "sweep": ["sweep", "deterministic", "--param", "gains.k1=1.0,1.5,2.0", "--no-plot", "--no-progress",
              "--workers", "2"],
}


def _need(what: str, reason: str) -> None:
    if IN_CI:
        pytest.fail(f"CI=true but {reason}: .ci/run must install {what}")
    pytest.skip(reason)


@pytest.fixture(scope="module")
def browser():
    exe = find_chromium()
    if exe is None:
        _need("Debian's chromium (apt-get install chromium)", "no Chromium found (chromium, chromium-browser, "
              "google-chrome on the PATH, or $CHROMIUM)")
    with Browser(exe) as b:
        yield b


@pytest.fixture(scope="module")
def reports(tmp_path_factory, reproduced):
    from refshaper.output import html as html_report

    if not html_report.available():
        _need("the test extra (plotly)", "plotly is not installed")
    root = tmp_path_factory.mktemp("reports")
    folder, rc, seconds = reproduced
    assert rc == 0, "reproduce"
    out = {"reproduce": (folder / "report.html", seconds)}
    for kind, argv in COMMANDS.items():
        if kind in out or kind == "smooth" and not BOX.exists():
            continue
        t0 = time.perf_counter()
        assert main([*argv, "--out", str(root / kind), "--html"]) == 0, kind
        out[kind] = (root / kind / "report.html", time.perf_counter() - t0)
    return out


def _shots_dir(tmp_path: Path) -> Path:
    d = os.environ.get("REFSHAPER_SCREENSHOTS")
    p = Path(d) if d else tmp_path
    p.mkdir(parents=True, exist_ok=True)
    return p


def _shrink(png: Path, width: int) -> None:
    from PIL import Image

    im = Image.open(png)
    im.convert("RGB").resize((width, round(im.height * width / im.width)), Image.LANCZOS).save(png, optimize=True)


def _not_blank(png: Path) -> tuple[float, int]:
    """Share of pixels that differ from the most common (background) colour, and the number of colours."""
    from PIL import Image

    a = np.asarray(Image.open(png).convert("RGB")).reshape(-1, 3).astype(np.int32)
    # each colour as one integer (r, g, b its base-256 digits): a 1-D unique, the same colours as np.unique(axis=0)
    # (its lexicographic order of rows is the order of these integers) and many times faster on a page-sized image
    packed = (a[:, 0] << 16) | (a[:, 1] << 8) | a[:, 2]
    colours, counts = np.unique(packed, return_counts=True)
    top = colours[np.argmax(counts)]
    background = np.array([top >> 16, (top >> 8) & 255, top & 255], dtype=np.int32)
    differ = np.any(np.abs(a - background) > 24, axis=1).mean()
    return float(differ), int(len(colours))


@pytest.mark.parametrize("kind", list(COMMANDS))
def test_report_renders_offline_without_errors(kind, browser, reports, tmp_path):
    if kind not in reports:
        pytest.skip(f"no input for the {kind} report (shared data missing: {BOX})")
    path, write_s = reports[kind]
    text = path.read_text(encoding="utf-8")
    assert "<script src" not in text and "cdn.plot.ly" not in text.replace("cdn.plot.ly/un/", "")

    run, session = browser.open(path, ready=READY)
    assert run.errors == [], f"{kind}: the page reported errors: {run.errors}"
    assert run.external_requests == [], f"{kind}: the page requested {run.external_requests}"
    n = browser.evaluate(session, "window.refshaperFigures")
    assert n >= 1 and browser.evaluate(session, "document.querySelectorAll('.js-plotly-plot').length") == n

    # the page from its top to the end of its first figure (at most 2800 px), 900 px wide: the README's pictures
    first = browser.element_box(session, "#fig0")
    page_png = browser.screenshot(session, _shots_dir(tmp_path) / f"report_{kind}.png",
                                  clip={"x": 0, "y": 0, "width": 1280,
                                        "height": min(first["y"] + first["height"] + 70, 2800)})
    _shrink(page_png, 900)
    for i in range(n):
        box = browser.element_box(session, f"#fig{i}")
        assert box["width"] > 300 and box["height"] > 200, f"{kind}: figure {i} has no size: {box}"
        png = browser.screenshot(session, tmp_path / f"{kind}_fig{i}.png", clip=box)
        drawn, colours = _not_blank(png)
        webgl = browser.evaluate(session, f"!!document.querySelector('#fig{i} .gl-container canvas')")
        assert drawn > 0.01 and colours >= 8, (
            f"{kind}: figure {i}{' (WebGL)' if webgl else ''} looks blank: {drawn:.1%} drawn, {colours} colours")
    print(f"\n{kind}: written in {write_s:.1f} s, {path.stat().st_size / 1e6:.1f} MB, {n} figures rendered in "
          f"{run.seconds:.1f} s ({browser.version})")


def test_the_check_sees_console_errors_exceptions_and_requests(browser, tmp_path):
    """The harness itself: a page that logs an error, throws, breaks its security policy and asks for another file
    is reported on every count (no network: the other file is a missing local one)."""
    page = tmp_path / "bad.html"
    page.write_text("<!DOCTYPE html><html><head><meta http-equiv=\"Content-Security-Policy\" content=\"default-src "
                    "'none'; script-src 'unsafe-inline'; img-src file:\"></head><body>"
                    f"<img src=\"{(tmp_path / 'missing.png').as_uri()}\">"
                    "<script>console.error('logged'); setTimeout(() => { eval('1'); }, 0);"
                    "window.done = true; throw new Error('thrown');</script></body></html>")
    run, _ = browser.open(page, ready="window.done === true")
    text = "\n".join(run.errors)
    assert "console.error: logged" in text and "thrown" in text, text
    assert "unsafe-eval" in text or "eval" in text, text  # the policy's violation
    assert "request failed" in text and run.external_requests == [(tmp_path / "missing.png").as_uri()], text
