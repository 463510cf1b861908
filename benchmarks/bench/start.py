"""Section ``start``: ``import refshaper`` and each command in a fresh process, cold and warm numba cache."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path


from .common import HEAVY, MISSIONS, MUST_NOT_LOAD, SRC, fastest, judged, run_cli


IMPORT_PROBE = f"""
import sys, time, json
t0 = time.perf_counter()
import refshaper
t = time.perf_counter() - t0
print(json.dumps({{"import": t, "loaded": [m for m in {HEAVY!r} if m in sys.modules]}}))
"""


def commands() -> dict:
    """Label -> the arguments after ``refshaper`` (``{out}`` the output directory)."""
    mission = MISSIONS / "qgc_MissionPlanner.waypoints"
    cmds = {
        "run deterministic --no-figures": ["run", "deterministic", "--no-figures"],
        "sweep exp2 --seeds 4": ["sweep", "exp2", "--seeds", "4", "--no-progress"],
        f"smooth {mission.name} --no-plots": ["smooth", str(mission), "--no-plots"],
        "compare --scenario paper_clean --budget 1 --seeds 1 --no-plots --methods generator,tracker,kalman":
            ["compare", "--scenario", "paper_clean", "--budget", "1", "--seeds", "1", "--no-plots", "--methods",
             "generator,tracker,kalman"],
        # reproduce refuses --seeds 1 (a noisy experiment's spread needs two seeds): the smallest it takes
        "reproduce --seeds 2 --no-studies --no-figures": ["reproduce", "--seeds", "2", "--no-studies", "--no-figures"],
    }
    if not mission.exists():
        cmds = {k: v for k, v in cmds.items() if v[0] != "smooth"}
    return cmds


def previous_cold(text: str) -> dict:
    """The cold times of the start-up table of a previous docs/benchmarks.md (label -> (wall, CPU) s), if any."""
    out = {}
    for m in re.finditer(r"^\| `refshaper ([^`]+)` \| ([\d.]+) \| ([\d.]+) \|", text, re.MULTILINE):
        out[m.group(1)] = (float(m.group(2)), float(m.group(3)))
    return out


def bench_start(quick):
    """``import refshaper`` (fresh interpreter) and every command with an empty numba cache, then warm."""
    env = dict(os.environ, PYTHONPATH=str(SRC))
    rep = 3 if quick else 7
    # the bytecode compiled first: "cold" is an empty numba cache, not Python compiling the package's modules
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(SRC)], check=True, capture_output=True)
    imports, loaded, bare, whole = [], set(), [], []
    for _ in range(rep):  # alternated: the interpreter alone, then the interpreter importing refshaper
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", "pass"], env=env, check=True)
        bare.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        p = subprocess.run([sys.executable, "-c", IMPORT_PROBE], env=env, check=True, capture_output=True, text=True)
        whole.append(time.perf_counter() - t0)
        d = json.loads(p.stdout.strip().splitlines()[-1])
        imports.append(d["import"])
        loaded |= set(d["loaded"])
    res = {"import": min(imports), "process": min(whole), "bare": min(bare), "loaded": sorted(loaded), "cmds": {}}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for i, (label, args) in enumerate(commands().items()):
            cache = tmp / f"cache{i}"  # a fresh numba cache for each command
            try:
                cold = run_cli([*args, "--out", str(tmp / f"out{i}-cold")], cache=cache, cwd=tmp)
                warm = fastest(run_cli([*args, "--out", str(tmp / f"out{i}-warm{k}")], cache=cache, cwd=tmp)
                               for k in range(1 if quick else 2))
            except RuntimeError as e:  # one failing command does not lose the others' figures
                print(e, file=sys.stderr)
                res["cmds"][label] = {"error": str(e).splitlines()[-1]}
                continue
            print(f"  {label}: cold {cold['wall']:.1f} s (CPU {cold['cpu']:.1f}), warm {warm['wall']:.1f} s "
                  f"(CPU {warm['cpu']:.1f})", file=sys.stderr)
            res["cmds"][label] = {"cold": cold, "warm": warm}
    return res


def report_start(start, prev) -> list[str]:
    loaded = start["loaded"]
    bad = [m for m in MUST_NOT_LOAD if m in loaded]
    L = ["## Start-up: `import refshaper` and each command, cold and warm", "",
         f"- `import refshaper` in a fresh interpreter: {judged(start['import'], 'import_s', '.3f', ' s')} (timed inside "
         f"the process; the whole `python -c \"import refshaper\"` {start['process']:.3f} s against "
         f"{start['bare']:.3f} s for `python -c pass`; best of several).",
         f"- heavy modules it loads, of {', '.join(HEAVY)}: {', '.join(loaded) if loaded else 'none'}"
         + (f" (**missed**: {', '.join(bad)} must not be loaded)" if bad else
            f" (met: none of {', '.join(MUST_NOT_LOAD)})") + ".", "",
         "Each command as `python -m refshaper ... --out DIR` in a fresh process: cold with an empty numba cache (a "
         "fresh `NUMBA_CACHE_DIR` per command: every kernel it uses compiled), then warm (the same cache). CPU: the "
         "process and the processes it waited for. Cold - warm CPU is the compile time, to keep from growing"
         + ("; the last columns are the cold times in the file this run replaced." if prev else "."), "",
         "| command | cold wall (s) | cold CPU (s) | warm wall (s) | warm CPU (s) | compile: cold - warm CPU (s) |"
         + (" cold wall before (s) | cold CPU before (s) |" if prev else ""),
         "|---|---:|---:|---:|---:|---:|" + ("---:|---:|" if prev else "")]
    for label, d in start["cmds"].items():
        if "error" in d:
            L.append(f"| `refshaper {label}` | failed: {d['error']} | | | | |" + (" | |" if prev else ""))
            continue
        c, w = d["cold"], d["warm"]
        row = (f"| `refshaper {label}` | {c['wall']:.1f} | {c['cpu']:.1f} | {w['wall']:.1f} | {w['cpu']:.1f} | "
               f"{c['cpu'] - w['cpu']:.1f} |")
        if prev:
            row += " {:.1f} | {:.1f} |".format(*prev[label]) if label in prev else " - | - |"
        L.append(row)
    return L + [""]
