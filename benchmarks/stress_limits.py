"""Stress test of the guarantees at scale: 10^6 random (limits, input) runs per generator; writes docs/reliability.md.

    python benchmarks/stress_limits.py [--runs 1000000] [--samples 400] [--chunks DIR] [--merge-only]

For each generator with a guarantee (the tracking generator; the paper's generator with any-input gains) the runs
draw random limits and a random adversarial input (refshaper.experiments.reliability) and count the violations of each
guaranteed bound beyond rounding (relative 1e-9), checked at every integration sub-step through the kernels'
checking path (the velocity's extremum inside it included), per input kind, per limit mode and per class of
initial state. The wall time is this machine's (numba threads on all cores).

The runs are split into chunks of ``--chunk`` runs (50,000: the gain pool of each, 1000 syntheses, costs 6 s), chunk ``c`` drawn from the seed ``c`` (so a chunk's runs do not
depend on how the work is split). With ``--chunks DIR`` every finished chunk is saved as ``DIR/chunk-c.json`` (its
figures, its seconds, its load average, and a fingerprint of the sources the stress runs: the kernels, the
tracker's and the generator's modules, the limits), and a later call with the same ``DIR`` skips the chunks already
there: a long run can be stopped and resumed, or run in pieces (``--first-chunk``). The block is written from the
chunks of ``DIR`` whose fingerprint is the current sources' (``--merge-only``: write it from them without running
any); chunks of other sources are counted and left out. Profile (2 idle cores, 10^4 runs of 400 samples): of 20 s,
the tracker's kernel 13 s (1.8e8 sub-steps: ~70 ns each on 2 threads; the sub-steps are what is checked, so they
are not cut), the generator's 2.4 s, the draws and the gain syntheses 4 s.
"""

from __future__ import annotations

import argparse
import datetime
import hashlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from refshaper import __version__
from refshaper.experiments.progress import advance
from refshaper.experiments.progress import bar as progress_bar
from refshaper.experiments.reliability import INPUT_KINDS, stress
from refshaper.limits import LIMIT_RTOL
from refshaper.output.markdown import replace_block

ROOT = Path(__file__).resolve().parents[1]
#: The sources whose behaviour the stress figures describe (a chunk run on other sources is not merged).
SOURCES = ("src/refshaper/methods/tracker", "src/refshaper/methods/generator", "src/refshaper/_kernels",
           "src/refshaper/experiments/reliability.py", "src/refshaper/experiments/_reliability_kernel.py",
           "src/refshaper/limits.py")


def fingerprint(root: Path = ROOT) -> str:
    """sha256 (first 16 hex digits) of the :data:`SOURCES` files' contents, in path order."""
    h = hashlib.sha256()
    for s in SOURCES:
        p = root / s
        for f in sorted(p.rglob("*.py")) if p.is_dir() else [p]:
            h.update(str(f.relative_to(root)).encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def commit(root: Path = ROOT) -> str:
    """The git commit of ``root`` (with ``+`` when its tracked files differ from it), or ``?``."""
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "--short=12", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "?"
    return head + ("+" if dirty else "")


def run_chunk(c: int, n: int, samples: int) -> dict:
    """The figures of chunk ``c`` (``n`` runs per generator, seed ``c``), as JSON-able data."""
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    res = stress(n, seed=c, n_samples=samples, on_method_done=lambda method, k: advance(k))
    return {"chunk": c, "runs": n, "samples": samples, "fingerprint": fingerprint(), "commit": commit(), "version": __version__,
            "wall": time.perf_counter() - t0, "load": [load, os.getloadavg()[0]],
            "finished": f"{datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M}", "seconds": res.seconds,
            "notes": list(res.notes), "steps": res.steps,
            "table": {f"{m}|{k}|{q}": vw for m, per in res.table.items() for k, qs in per.items()
                      for q, vw in qs.items()},
            "modes": {f"{m}|{r}|{q}": vw for m, per in res.by_mode.items() for r, qs in per.items()
                      for q, vw in qs.items()},
            "counts": {f"{m}|{r}": c for m, per in res.counts.items() for r, c in per.items()}}


def merge(chunks: list[dict]) -> dict:
    """The figures of several chunks together: violations added, worst ratios maxed, sub-steps and seconds added."""
    out: dict = {"commits": sorted({ch.get("commit", "?") for ch in chunks}), "runs": 0, "wall": 0.0, "seconds": {},
                 "table": {}, "modes": {}, "counts": {}, "steps": {}, "notes": [],
                 "load": [float("inf"), 0.0], "first": None, "last": None, "n": len(chunks)}
    for ch in sorted(chunks, key=lambda c: c["finished"]):
        out["runs"] += ch["runs"]
        out["wall"] += ch["wall"]
        out["notes"] = ch["notes"]
        out["load"] = [min(out["load"][0], *ch["load"]), max(out["load"][1], *ch["load"])]
        out["first"] = out["first"] or ch["finished"]
        out["last"] = ch["finished"]
        for m, s in ch["seconds"].items():
            out["seconds"][m] = out["seconds"].get(m, 0.0) + s
        for key in ("table", "modes"):
            for k, (v, w) in ch[key].items():
                old_v, old_w = out[key].get(k, (0, 0.0))
                out[key][k] = (old_v + v, max(old_w, w))
        for k, c in ch.get("counts", {}).items():
            out["counts"][k] = out["counts"].get(k, 0) + c
        for m, fig in ch["steps"].items():
            acc = out["steps"].setdefault(m, {})
            for k, x in fig.items():  # counts added, the largest step ratio maxed
                acc[k] = max(acc.get(k, 0.0), x) if k == "h_ratio" else acc.get(k, 0.0) + x
    return out


def block(agg: dict, samples: int, command: str, compile_s: float | None, sources: str) -> list[str]:
    """The lines of the ``stress`` block from merged figures (:func:`merge`)."""
    runs = agg["runs"]
    kernels = ", ".join(f"{m} {s:.0f} s" for m, s in agg["seconds"].items())
    how = (f"in one run of {agg['wall']:.0f} s wall (compilation {compile_s:.0f} s more)" if agg["n"] == 1 and
           compile_s is not None else f"in {agg['n']} chunks finished between {agg['first']} and {agg['last']} UTC, "
           f"{agg['wall']:.0f} s wall in all")
    lines = [f"Measured by `{command}` (refshaper {__version__}, {sources}, {os.cpu_count()} cores): "
             f"{runs:,} runs per generator of {samples} samples (one axis; three in the per_axis and euclid modes, four in "
             f"the angles mode) {how}, of "
             f"which the kernels {kernels}. Every integration sub-step is checked (the velocity's extremum inside it "
             f"too); a run violates a bound when its worst ratio exceeds 1 + {LIMIT_RTOL:g}; ratios to 17 digits. Load "
             f"average (1 min) "
             f"{agg['load'][0]:.2f} to {agg['load'][1]:.2f}.", ""]
    table, modes = agg["table"], agg["modes"]
    for method in agg["seconds"]:
        quantities = [k.split("|")[2] for k in table if k.startswith(f"{method}|{INPUT_KINDS[0]}|")]
        lines += [f"| {method}: input | " + " | ".join(f"{q}: violations / worst ratio" for q in quantities) + " |",
                  "|---|" + "---:|" * len(quantities)]
        for kind in INPUT_KINDS:
            cells = [f"{table[f'{method}|{kind}|{q}'][0]} / {table[f'{method}|{kind}|{q}'][1]:.17g}"
                     for q in quantities]
            lines.append(f"| {kind} | " + " | ".join(cells) + " |")
        rows = [k.split("|")[1] for k in modes if k.startswith(f"{method}|") and k.endswith(f"|{quantities[0]}")]
        counts = agg.get("counts", {})
        if rows:
            lines += ["", f"| {method}: limit mode / initial state / predictor / face / limits | runs | "
                      + " | ".join(f"{q}: violations / worst ratio" for q in quantities) + " |",
                      "|---|---:|" + "---:|" * len(quantities)]
            for r in rows:
                cells = [f"{modes[f'{method}|{r}|{q}'][0]} / {modes[f'{method}|{r}|{q}'][1]:.17g}"
                         for q in quantities]
                n_r = counts.get(f"{method}|{r}")
                lines.append(f"| {r} | {'' if n_r is None else f'{n_r:,}'} | " + " | ".join(cells) + " |")
        total_v = sum(table[f"{method}|{k}|{q}"][0] for k in INPUT_KINDS for q in quantities)
        fig = agg["steps"][method]
        lines += ["", f"{method}: **{total_v} violations** in {runs:,} runs, {fig['substeps']:,.0f} integration "
                  f"sub-steps checked ({fig['substeps'] / max(fig['runs'], 1.0):,.0f} a run); largest sub-step "
                  f"{fig['h_ratio']:.15f} of its largest step; in {fig['inside_worse']:,.0f} runs "
                  f"({100.0 * fig['inside_worse'] / max(fig['runs'], 1.0):.1f} %) the worst velocity lies between "
                  "samples, where a check of the samples alone does not see it."]
        if "changes" in fig:
            lines.append(f"Limits changed {fig['changes']:,.0f} times (`set_limits`; {fig['refused']:,.0f} more refused: "
                         f"the horizontal state outside the new `S_2`), {fig['landed']:,.0f} axes sent landing into the "
                         f"new limits, {fig['still_landing']:,.0f} still landing at the run's end (their landing steps "
                         f"not observed); the timed face: {fig['advances']:,.0f} advances between samples and "
                         f"{fig['held']:,.0f} held samples.")
        lines.append("")
    return lines + [f"- {n}" for n in agg["notes"]]


def _saved(folder: Path, samples: int, chunk: int, fp: str) -> tuple[list[dict], int]:
    """The chunks saved in ``folder`` for the sources ``fp`` (and these ``samples``, ``chunk``); how many others."""
    ok, other = [], 0
    for f in sorted(folder.glob("chunk-*.json")):
        ch = json.loads(f.read_text())
        if ch["fingerprint"] == fp and ch["samples"] == samples and ch["runs"] == chunk:
            ok.append(ch)
        else:
            other += 1
    return ok, other


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1_000_000)
    ap.add_argument("--samples", type=int, default=400)
    ap.add_argument("--chunk", type=int, default=50_000)
    ap.add_argument("--chunks", default=None, help="folder of the saved chunks (resumable; module docstring)")
    ap.add_argument("--first-chunk", type=int, default=0, help="run the chunks from this one on (pieces of a run)")
    ap.add_argument("--merge-only", action="store_true", help="write the block from the saved chunks, run none")
    ap.add_argument("--fingerprint", default=None,
                    help="merge the saved chunks of these sources (default: the current ones'; the block names them)")
    ap.add_argument("--out", default=str(ROOT / "docs" / "reliability.md"))
    ap.add_argument("--no-progress", action="store_true",
                    help="no progress bar on stderr (by default: runs done per generator, with an ETA)")
    args = ap.parse_args(argv)
    folder = Path(args.chunks) if args.chunks else None
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
    n_chunks = -(-args.runs // args.chunk)
    fp = args.fingerprint or fingerprint()
    if fp != fingerprint() and not args.merge_only:
        ap.error("--fingerprint of other sources than these: only with --merge-only")
    have = {ch["chunk"] for ch in _saved(folder, args.samples, args.chunk, fp)[0]} if folder else set()
    todo = [] if args.merge_only else [c for c in range(args.first_chunk, n_chunks) if c not in have]
    compile_s = None
    chunks = []
    if todo:
        started = time.perf_counter()
        stress(200, seed=999, n_samples=50, gain_pool=20)  # compile (numba caches it) before timing
        compile_s = time.perf_counter() - started
        bar = progress_bar(2 * args.chunk * len(todo), "stress", "run", not args.no_progress)
        bar.__enter__()
        for c in todo:
            ch = run_chunk(c, args.chunk, args.samples)
            chunks.append(ch)
            if folder is not None:
                tmp = folder / f".chunk-{c}.json"
                tmp.write_text(json.dumps(ch))
                tmp.replace(folder / f"chunk-{c}.json")
            print(f"chunk {c}: {ch['wall']:.0f} s, load {ch['load'][1]:.1f}", file=sys.stderr, flush=True)
        bar.__exit__(None, None, None)
    if folder is not None:
        chunks, other = _saved(folder, args.samples, args.chunk, fp)
        chunks = [ch for ch in chunks if ch["chunk"] < n_chunks]
        if other:
            print(f"{other} saved chunks of other sources or sizes left out", file=sys.stderr)
        missing = n_chunks - len(chunks)
        if missing:
            print(f"{missing} of {n_chunks} chunks not run yet: the block is not written", file=sys.stderr)
            return 1
    command = f"python benchmarks/stress_limits.py --runs {args.runs} --samples {args.samples}" + (
        f" --chunk {args.chunk} --chunks DIR" if folder is not None else "")
    agg = merge(chunks)
    current = "the current sources" if fp == fingerprint() else "NOT the current sources"
    sources = f"sources {fp} of commit {', '.join(agg['commits'])}: {current}"
    lines = block(agg, args.samples, command, compile_s if folder is None else None, sources)
    replace_block(args.out, "stress", "\n".join(lines), append=False)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
