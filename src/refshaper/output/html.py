"""Self-contained HTML pages: one file with tables, captions and interactive plots that opens offline.

The commands' reports (``report.html``) are pages built here; the builder itself is a page, not a report.

:class:`HtmlPage` collects sections, paragraphs, tables and figures and :meth:`HtmlPage.write` writes them as one
HTML file: plotly.js is inlined once in the page's head, every style is inlined, the page's Content-Security-Policy
forbids any network request (``default-src 'none'``), and no MathJax is loaded. Each figure is a plotly figure
(zoom, pan, hover, click a legend entry to hide or show a curve) with a caption.

Large series are decimated for the page by one stated rule, :data:`DECIMATION_RULE`: a curve of more than
:data:`MAX_POINTS` samples shows every ``k``-th sample, ``k = ceil(n / MAX_POINTS)``, and the last one; the
caption of each decimated figure says ``k`` and ``n``. Tables are always computed by the caller on every sample.

The writers of the commands (``refshaper reproduce``, ``compare``, ``smooth``, ``sweep``) build their pages
with this module. plotly, a dependency, is imported when a page is written (not when refshaper is imported).

Examples
--------
>>> import numpy as np
>>> page = HtmlPage("demo")
>>> page.table(["quantity", "value"], [["speed", "1.0"]], caption="a table")
>>> t = np.linspace(0.0, 1.0, 11)
>>> page.plot(t, [Panel("x (m)", [Trace("x", t ** 2)])], caption="a curve")
>>> decimation(10_001).every, decimation(10).every
(3, 1)
"""

from __future__ import annotations

import html
import importlib
import importlib.util
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from collections.abc import Sequence
from typing import Any

import numpy as np

from .._optional import MissingDependencyError

__all__ = ["HtmlPage", "Panel", "Trace", "Trace3D", "Decimation", "decimation", "available", "MAX_POINTS",
           "DECIMATION_RULE", "PLOTLY_CONFIG", "EXTRA", "MISSING"]

#: The extra that once installed plotly; since 0.3 plotly is a dependency and the extra is empty (kept for old
#: install commands).
EXTRA = "report"
#: What a page needs and is missing from an environment where plotly was not installed with refshaper (a
#: ``--no-deps`` install): the one line that says so.
MISSING = ('plotly, a dependency of refshaper, is not installed in this environment: pip install "plotly>=6.0" '
           '(or reinstall refshaper)')
#: Most samples one curve of a page shows.
MAX_POINTS = 4000
#: The rule, as the page states it.
DECIMATION_RULE = (f"a curve of more than {MAX_POINTS} samples shows every k-th sample, k = ceil(n / {MAX_POINTS}), "
                   "and the last one; the caption says k and n. Every number in the tables is computed on every sample; the "
                   "figures store their values with 7 significant digits")
#: The plotly configuration of every figure: no link to an online service, no logo.
PLOTLY_CONFIG = {"displaylogo": False, "showSendToCloud": False, "responsive": True,
                 "toImageButtonOptions": {"format": "png", "scale": 2}}
_CSP = ("default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
        "img-src data: blob:; font-src data:")
_STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, Helvetica, Arial, sans-serif; margin: 0;
       color: #1d232b; background: #fff; line-height: 1.45; }
main { max-width: 1180px; margin: 0 auto; padding: 1.2rem 1.6rem 3rem; }
h1 { font-size: 1.6rem; margin: 0.4rem 0 0.6rem; }
h2 { font-size: 1.25rem; margin-top: 2.2rem; border-bottom: 1px solid #d8dde3; padding-bottom: 0.2rem; }
h3 { font-size: 1.05rem; margin-top: 1.6rem; }
p, li { max-width: 72rem; }
nav { font-size: 0.9rem; background: #f4f6f8; padding: 0.5rem 0.8rem; border-radius: 4px; }
nav a { margin-right: 0.9rem; color: #1f5fa8; text-decoration: none; }
.table-wrap { overflow-x: auto; margin: 0.6rem 0 1rem; }
table { border-collapse: collapse; font-size: 0.85rem; }
caption { caption-side: top; text-align: left; font-weight: 600; padding-bottom: 0.3rem; }
th, td { border: 1px solid #d0d6dd; padding: 0.2rem 0.5rem; text-align: right; white-space: nowrap; }
th { background: #eef1f4; }
td:first-child, th:first-child, td.text { text-align: left; }
td.ok { background: #e3f4e6; color: #185c26; font-weight: 600; }
td.bad { background: #fbe3e1; color: #8c1d13; font-weight: 600; }
figure { margin: 1rem 0 1.6rem; }
figcaption { font-size: 0.88rem; color: #414b57; margin-top: 0.2rem; }
.plot { width: 100%; }
.note { font-size: 0.85rem; color: #55606c; }
code { background: #f1f3f5; padding: 0 0.2rem; border-radius: 3px; }
"""
#: Table cells shown as a verdict.
_OK = {"ok", "holds", "yes", "pass", "all hold"}
_BAD = {"exceeded", "violated", "fails", "no", "fail"}
_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
            "#17becf", "#393b79", "#e7969c", "#637939", "#7b4173")


def _plotly(module: str):
    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingDependencyError(MISSING) from None


def __getattr__(name: str):
    if name == "HtmlReport":  # the name of 0.2: "report" now means what a command writes, not the page builder
        import warnings

        warnings.warn("refshaper.output.html.HtmlReport is deprecated since 0.3.0: use HtmlPage", DeprecationWarning,
                      stacklevel=2)
        return HtmlPage
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def available() -> bool:
    """Whether plotly is installed (a report can be written)."""
    return importlib.util.find_spec("plotly") is not None


@dataclass(frozen=True)
class Decimation:
    """How a curve was thinned for the page: every ``every``-th of ``n`` samples, and the last."""

    n: int
    every: int

    @property
    def index(self) -> np.ndarray:
        """The kept sample indices."""
        idx = np.arange(0, self.n, self.every)
        if self.n and idx[-1] != self.n - 1:
            idx = np.append(idx, self.n - 1)
        return idx

    def text(self) -> str:
        """The sentence a caption carries ('' when nothing was dropped)."""
        if self.every == 1:
            return ""
        return f"Shown: every {self.every}th of {self.n} samples, and the last ({len(self.index)} points per curve)."


def decimation(n: int, max_points: int = MAX_POINTS) -> Decimation:
    """The :data:`DECIMATION_RULE` for a curve of ``n`` samples."""
    n = int(n)
    return Decimation(n, max(1, math.ceil(n / max_points)))


@dataclass(frozen=True)
class Trace:
    """One curve of a :class:`Panel`: ``y`` against the figure's ``x``.

    ``group`` ties the curves of one quantity across panels (one legend entry toggles all of them); ``lo``/``hi``
    draw an error band as error bars; ``visible="legendonly"`` starts the curve hidden.
    """

    name: str
    y: np.ndarray
    group: str | None = None
    color: str | None = None
    dash: str | None = None
    width: float = 1.4
    markers: bool = False
    lo: np.ndarray | None = None
    hi: np.ndarray | None = None
    visible: bool | str = True


@dataclass(frozen=True)
class Panel:
    """One row of a figure: its y label, its curves and horizontal reference lines ``(label, value)``."""

    ylabel: str
    traces: Sequence[Trace]
    lines: Sequence[tuple[str, float]] = ()
    log_y: bool = False


@dataclass(frozen=True)
class Trace3D:
    """One curve (or a set of markers) of a 3-D path: ``xyz`` of shape (n, 3) in the figure's axes order."""

    name: str
    xyz: np.ndarray
    color: str | None = None
    dash: str | None = None
    markers: bool = False


@dataclass
class HtmlPage:
    """A page under construction (module docstring); :meth:`write` writes it."""

    title: str
    intro: str = ""
    _parts: list = field(default_factory=list)
    _toc: list = field(default_factory=list)
    _figures: int = 0

    # --- text -----------------------------------------------------------------------------------------
    def section(self, title: str, *, level: int = 2) -> None:
        """A heading; level 2 headings are listed in the page's navigation bar."""
        anchor = f"s{len(self._parts)}"
        if level == 2:
            self._toc.append((anchor, title))
        self._parts.append(f'<h{level} id="{anchor}">{html.escape(title)}</h{level}>')

    def text(self, text: str, *, note: bool = False) -> None:
        """A paragraph of plain text (escaped; ``backticks`` become code)."""
        self._parts.append(f'<p{" class=note" if note else ""}>{_inline(text)}</p>')

    def bullets(self, items: Sequence[str]) -> None:
        """A list of plain-text items."""
        if items:
            self._parts.append("<ul>" + "".join(f"<li>{_inline(i)}</li>" for i in items) + "</ul>")

    def table(self, header: Sequence[str], rows: Sequence[Sequence[object]], *, caption: str | None = None) -> None:
        """A table of text cells (numbers are formatted by the caller); verdict cells (``ok``, ``EXCEEDED``, ...)
        are coloured."""
        out = ['<div class="table-wrap"><table>']
        if caption:
            out.append(f"<caption>{_inline(caption)}</caption>")
        out.append("<thead><tr>" + "".join(f"<th>{html.escape(str(h))}</th>" for h in header) + "</tr></thead><tbody>")
        for row in rows:
            out.append("<tr>" + "".join(_cell(c) for c in row) + "</tr>")
        out.append("</tbody></table></div>")
        self._parts.append("".join(out))

    # --- figures --------------------------------------------------------------------------------------
    def plot(self, x, panels: Sequence[Panel], *, caption: str, xlabel: str = "t (s)", title: str | None = None,
             height_per_panel: int = 230, decimated: Decimation | None = None) -> None:
        """Panels stacked over one shared x axis (time series, or indicators against a swept parameter).

        ``x`` and every trace are decimated by :data:`DECIMATION_RULE`; ``decimated`` states a decimation the caller
        already applied (its sentence goes into the caption instead).
        """
        x = np.asarray(x, dtype=float)
        d = decimation(len(x))
        idx = d.index
        note = (decimated or d).text()
        if decimated is not None and d.every > 1:
            note = f"{note} Then every {d.every}th of these."
        self._parts.append(_FigureSpec("plot", dict(x=_page(x[idx]), panels=[_thin(p, idx) for p in panels], xlabel=xlabel,
                                                   title=title, height=height_per_panel), caption, note))
        self._figures += 1

    def path3d(self, traces: Sequence[Trace3D], *, caption: str, labels: Sequence[str] = ("x", "y", "z"),
               title: str | None = None, equal_axes: bool = True) -> None:
        """A 3-D path (rotate, zoom, hover); each trace decimated by :data:`DECIMATION_RULE`."""
        thinned, notes = [], []
        for tr in traces:
            xyz = np.asarray(tr.xyz, dtype=float)
            d = decimation(len(xyz))
            thinned.append(Trace3D(tr.name, _page(xyz[d.index]), tr.color, tr.dash, tr.markers))
            if d.every > 1:
                notes.append(f"{tr.name}: {d.text()[len('Shown: '):]}")
        note = ("Shown: " + "; ".join(notes)) if notes else ""
        self._parts.append(_FigureSpec("path3d", dict(traces=thinned, labels=tuple(labels), title=title,
                                                     equal_axes=equal_axes), caption, note))
        self._figures += 1

    @property
    def n_figures(self) -> int:
        """Number of interactive figures on the page (the browser test waits for as many)."""
        return self._figures

    # --- output ---------------------------------------------------------------------------------------
    def to_html(self) -> str:
        """The whole page as one string (imports plotly)."""
        pio = _plotly("plotly.io")
        offline = _plotly("plotly.offline")
        body, n = [], 0
        for part in self._parts:
            if isinstance(part, _FigureSpec):
                fig = _build(part)
                div = pio.to_html(fig, full_html=False, include_plotlyjs=False, config=PLOTLY_CONFIG,
                                  div_id=f"fig{n}", default_width="100%", validate=False,
                                  post_script="window.refshaperRendered = (window.refshaperRendered || 0) + 1;")
                note = f" {html.escape(part.note)}" if part.note else ""
                body.append(f'<figure><div class="plot">{div}</div><figcaption><b>Figure {n + 1}.</b> '
                            f"{_inline(part.caption)}{note}</figcaption></figure>")
                n += 1
            else:
                body.append(part)
        nav = ""
        if self._toc:
            nav = "<nav>" + "".join(f'<a href="#{a}">{html.escape(t)}</a>' for a, t in self._toc) + "</nav>"
        intro = f"<p>{_inline(self.intro)}</p>" if self.intro else ""
        rule = (f'<p class="note">Interactive figures: drag to zoom (double-click to reset), hover for values, click '
                f"a legend entry to hide or show a curve. Decimation: {html.escape(DECIMATION_RULE)}.</p>")
        js = offline.get_plotlyjs()
        return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
                f'<meta http-equiv="Content-Security-Policy" content="{_CSP}">\n'
                '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
                '<link rel="icon" href="data:,">\n'
                f"<title>{html.escape(self.title)}</title>\n<style>{_STYLE}</style>\n"
                f'<script type="text/javascript">window.refshaperFigures = {n};</script>\n'
                f'<script type="text/javascript">{js}</script>\n</head>\n<body>\n<main>\n'
                f"<h1>{html.escape(self.title)}</h1>\n{intro}\n{nav}\n{rule}\n" + "\n".join(body)
                + "\n</main>\n</body>\n</html>\n")

    def write(self, path: str | os.PathLike) -> Path:
        """Write the page to ``path`` (UTF-8); return the path."""
        text = self.to_html()
        p = Path(path)
        p.write_text(text, encoding="utf-8")
        return p


# ----------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _FigureSpec:
    kind: str
    data: dict
    caption: str
    note: str


def _inline(text: str) -> str:
    parts = html.escape(str(text)).split("`")
    return "".join(f"<code>{p}</code>" if i % 2 else p for i, p in enumerate(parts))


def _cell(c: object) -> str:
    s = str(c)
    key = s.strip().lower()
    cls = "ok" if key in _OK else "bad" if key in _BAD else "text" if not _numeric(s) else ""
    return f'<td class="{cls}">{html.escape(s)}</td>' if cls else f"<td>{html.escape(s)}</td>"


def _numeric(s: str) -> bool:
    s = s.strip().replace("±", " ").replace("−", "-")
    try:
        [float(w) for w in s.split()] or float("x")
    except ValueError:
        return s in ("-", "")
    return True


def _page(a) -> np.ndarray:
    """Values as the page stores them: float32 (7 significant digits, enough to draw and to hover; half the
    size of float64)."""
    return np.asarray(a, dtype=np.float64).astype(np.float32)


def _thin(panel: Panel, idx: np.ndarray) -> Panel:
    def cut(a):
        return None if a is None else _page(np.asarray(a, dtype=float)[idx])

    return Panel(panel.ylabel, [Trace(t.name, cut(t.y), t.group, t.color, t.dash, t.width, t.markers, cut(t.lo),
                                      cut(t.hi), t.visible) for t in panel.traces], panel.lines, panel.log_y)


def _build(spec: _FigureSpec):
    go = _plotly("plotly.graph_objects")
    if spec.kind == "plot":
        return _build_plot(go, **spec.data)
    return _build_path3d(go, **spec.data)


def _colour_of(name: str, colours: dict) -> str:
    if name not in colours:
        colours[name] = _COLOURS[len(colours) % len(_COLOURS)]
    return colours[name]


def _build_plot(go, *, x, panels, xlabel, title, height) -> Any:
    subplots = _plotly("plotly.subplots")
    n = len(panels)
    fig = subplots.make_subplots(rows=n, cols=1, shared_xaxes=True, vertical_spacing=min(0.08, 0.3 / max(n, 1)))
    colours: dict = {}
    shown: set = set()
    for i, panel in enumerate(panels, start=1):
        for tr in panel.traces:
            group = tr.group or tr.name
            colour = tr.color or _colour_of(group, colours)
            err = None
            if tr.lo is not None and tr.hi is not None:
                err = dict(type="data", symmetric=False, array=tr.hi - tr.y, arrayminus=tr.y - tr.lo, thickness=1)
            fig.add_trace(go.Scatter(x=x, y=tr.y, name=tr.name, legendgroup=group, showlegend=group not in shown,
                                     mode="lines+markers" if tr.markers else "lines", error_y=err,
                                     line=dict(color=colour, width=tr.width, dash=tr.dash), visible=tr.visible,
                                     hovertemplate=f"{tr.name}<br>{xlabel} = %{{x:.4g}}<br>{panel.ylabel} = "
                                                   "%{y:.5g}<extra></extra>"),
                          row=i, col=1)
            shown.add(group)
        for label, value in panel.lines:
            fig.add_hline(y=value, line=dict(color="#c0392b", width=1, dash="dot"), row=i, col=1,
                          annotation_text=label, annotation_position="top left", annotation_font_size=10)
        fig.update_yaxes(title_text=panel.ylabel, row=i, col=1, type="log" if panel.log_y else None)
    fig.update_xaxes(title_text=xlabel, row=n, col=1)
    fig.update_layout(template="plotly_white", height=height * n + 90, title=title,
                      margin=dict(l=70, r=20, t=40 if title else 20, b=50),
                      legend=dict(orientation="h", yanchor="bottom", y=1.0, x=0), hovermode="closest")
    return fig


def _build_path3d(go, *, traces, labels, title, equal_axes) -> Any:
    fig = go.Figure()
    colours: dict = {}
    for tr in traces:
        colour = tr.color or _colour_of(tr.name, colours)
        xyz = tr.xyz
        kw = dict(mode="markers", marker=dict(size=4, color=colour)) if tr.markers else \
            dict(mode="lines", line=dict(color=colour, width=4, dash=tr.dash))
        fig.add_trace(go.Scatter3d(x=xyz[:, 0], y=xyz[:, 1], z=xyz[:, 2], name=tr.name, **kw,
                                   hovertemplate=f"{tr.name}<br>{labels[0]} %{{x:.4g}}<br>{labels[1]} %{{y:.4g}}"
                                                 f"<br>{labels[2]} %{{z:.4g}}<extra></extra>"))
    scene = dict(xaxis_title=labels[0], yaxis_title=labels[1], zaxis_title=labels[2], aspectmode="auto",
                 camera=dict(eye=dict(x=1.5, y=-1.5, z=0.9)))
    if equal_axes and traces:
        # equal scales, unless one axis spans far less than the others (then at least 0.3 of the largest)
        pts = np.vstack([tr.xyz for tr in traces])
        span = np.ptp(pts, axis=0)
        if span.max() > 0:
            ratio = np.clip(span / span.max(), 0.3, 1.0)
            scene.update(aspectmode="manual", aspectratio=dict(x=ratio[0], y=ratio[1], z=ratio[2]))
    fig.update_layout(template="plotly_white", height=560, title=title, scene=scene,
                      margin=dict(l=0, r=0, t=40 if title else 10, b=0), legend=dict(x=0, y=1))
    return fig
