"""The sections of ``benchmarks/run_all.py``, one module each: what a section measures beside how it reports it
(``bench_<section>`` and ``report_<section>``), on the shared timing rules of :mod:`.common`."""
