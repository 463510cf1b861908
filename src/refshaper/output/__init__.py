"""What the library and its commands write, apart from what they compute.

One concept a module: :mod:`.atomic` (all-or-nothing output directories), :mod:`.html` (the self-contained HTML
page, :class:`~refshaper.output.html.HtmlPage`), :mod:`.plots` (matplotlib figures of a result, imported lazily),
:mod:`.tables` (the ``--format`` of table files), :mod:`.dataframes` (pandas frames of results, imported lazily) and
:mod:`.markdown` (the marked blocks of the docs that commands and benchmarks rewrite).

Nothing here computes a result: the rooms that do (``methods``, ``vehicles``, ``missions``, ``compare``,
``experiments``) hand data to these writers. A *report* is what a command writes for a reader about its results
(``report.html``, ``results.md``); these modules are its tools.
"""
