"""Section ``base``: the same small timing script on the pre-change tree and on this one, old and new alternated."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path


from .common import SRC, run_cli


BEFORE_AFTER_PROBE = """
import json, sys, time
import numpy as np
K, M = int(sys.argv[1]), int(sys.argv[2])
import refshaper
from refshaper.experiments import load_experiment, reference_signal, run_experiment
spec = load_experiment("exp2")
t, chi_true = reference_signal(spec)
chi = np.ascontiguousarray(chi_true + np.random.default_rng(0).normal(0.0, 0.1 ** 0.5, chi_true.shape))
rows = [np.ascontiguousarray(r) for r in chi[:M]]


def best(fn, k):
    cpu = wall = float("inf")
    for _ in range(k):
        c0, t0 = time.process_time(), time.perf_counter()
        fn()
        wall, cpu = min(wall, time.perf_counter() - t0), min(cpu, time.process_time() - c0)
    return {"cpu": cpu, "wall": wall}


def updates():
    upd = refshaper.Generator(spec.gains, chi[0], dt=spec.dt).update
    for s in rows:
        upd(s)


out = {}
for name, fn, k in (("generate", lambda: refshaper.generate(spec.gains, chi, spec.dt), K),
                    ("run_experiment", lambda: run_experiment(spec, 0), max(1, K // 2)),
                    ("update", updates, K)):
    fn()  # compiled, or loaded from the cache
    out[name] = best(fn, k)
out["update"] = {k: v / M * 1e6 for k, v in out["update"].items()}
print(json.dumps({"version": refshaper.__version__, **out}))
"""


def bench_base(base: Path, quick):
    """The same timings on the pre-change tree ``base`` and on this one, in subprocesses, old and new alternated."""
    trees = {"old": base / "src", "new": SRC}  # the old one run from a copy: nothing is written into the base tree
    rounds = 2 if quick else 5
    k, m = (3, 20_000) if quick else (5, 100_000)
    res = {"base": str(base), "rounds": rounds, "k": k, "m": m, "t": {v: {} for v in trees}, "version": {}}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        trees["old"] = shutil.copytree(trees["old"], tmp / "old-src",
                                       ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc"))

        def probe(v):
            env = dict(os.environ, PYTHONPATH=str(trees[v]), NUMBA_CACHE_DIR=str(tmp / f"cache-{v}"))
            p = subprocess.run([sys.executable, "-c", BEFORE_AFTER_PROBE, str(k), str(m)], env=env, capture_output=True,
                               text=True, cwd=tmp)
            if p.returncode != 0:
                raise RuntimeError(f"before/after probe on {trees[v]} failed:\n{p.stderr[-2000:]}")
            return json.loads(p.stdout.strip().splitlines()[-1])

        def cli(v, i):
            return run_cli(["run", "deterministic", "--no-figures", "--out", str(tmp / f"run-{v}-{i}")], src=trees[v],
                           cache=tmp / f"cache-{v}", cwd=tmp)

        # the first command on each tree fills its numba cache: timed, the cold start (the bytecode compiled first)
        for v in trees:
            subprocess.run([sys.executable, "-m", "compileall", "-q", str(trees[v])], check=True, capture_output=True)
            res["t"][v]["cli_cold"] = cli(v, "cold")
            probe(v)
        for i in range(rounds):
            for v in (("old", "new") if i % 2 == 0 else ("new", "old")):
                d = probe(v)
                res["version"][v] = d.pop("version")
                d["cli"] = cli(v, i)
                for name, val in d.items():
                    cur = res["t"][v].setdefault(name, {"cpu": float("inf"), "wall": float("inf")})
                    for q in ("cpu", "wall"):
                        cur[q] = min(cur[q], val[q])
    return res


def report_base(b) -> list[str]:
    o, n = b["t"]["old"], b["t"]["new"]
    labels = {"generate": "`refshaper.generate(gains, chi, dt)` on exp2's polyline (s)",
              "run_experiment": "one exp2 run, `run_experiment(spec, 0)` (simulate, checks, indicators) (s)",
              "update": "`Generator(gains, x0, dt=1e-4).update(ndarray)` (us per update)",
              "cli": "`refshaper run deterministic --no-figures`, warm cache, whole process (s)",
              "cli_cold": "the same, cold (empty numba cache, once each) (s)"}
    L = ["## Before / after: the pre-change tree against this one", "",
         f"The same timing script on `{b['base']}/src` (refshaper {b['version'].get('old', '?')}, \"old\"; run from "
         f"a copy) and on this tree (refshaper {b['version'].get('new', '?')}, \"new\"), each in its own subprocesses "
         "with its own numba cache (filled first by the cold run of the last row), old and new alternated, "
         f"{b['rounds']} rounds; best over the rounds of the best of {b['k']} calls in each (`update`: {b['m']:,} "
         "updates). CPU: process CPU time inside the script; for the commands, of the process.", "",
         "| what | old CPU | new CPU | new / old CPU | old wall | new wall | new / old wall |",
         "|---|---:|---:|---:|---:|---:|---:|"]
    for k, label in labels.items():
        if k not in o:
            continue
        f = ".2f" if k == "update" else ".3f"
        L.append(f"| {label} | {o[k]['cpu']:{f}} | {n[k]['cpu']:{f}} | {n[k]['cpu'] / o[k]['cpu']:.2f} | "
                 f"{o[k]['wall']:{f}} | {n[k]['wall']:{f}} | {n[k]['wall'] / o[k]['wall']:.2f} |")
    return L + ["", "Below 1 the new code is faster. Differences within a few per cent are the machine's noise "
                "(compare the spread of the figures above between runs).", ""]
