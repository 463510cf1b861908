"""Section ``batch``: many channels through ``generate_many``, 1 and 2 threads, against the C loop."""

from __future__ import annotations

import inspect

import numpy as np

import numba
import refshaper
from refshaper.methods.generator.generator_batch import generate_many

from .c_loops import c_gen_state, c_plan, ptr
from .common import alternate, judged


def bench_batch(so, quick):
    """Batch: ns per channel-step, 1 and 2 threads, 10^3..10^5 channels, against the C loop (1 core)."""
    gains = refshaper.PAPER_GAINS_43
    p = gains.as_array()
    dt, step = 1e-2, 1e-4  # 100 Euler steps per sample
    total = 5e6 if quick else 2e7  # channel-steps per measurement
    rep = 2 if quick else 3
    rng = np.random.default_rng(1)
    rows = []
    threads = [1, 2] if numba.config.NUMBA_NUM_THREADS >= 2 else [1]
    # the input held between samples, as the C loop integrates it
    hold = {"hold": "zoh"} if "hold" in inspect.signature(generate_many).parameters else {}
    for n_ch in (1_000, 10_000, 100_000):
        n = max(3, int(round(total / (n_ch * 100))) + 1)
        chi = np.cumsum(rng.normal(0.0, 0.05, (1, n, n_ch)), axis=1)  # 1 signal x n_ch axes
        n_sub, h = c_plan(n, dt, step)
        steps = float(n_sub.sum()) * n_ch
        x = np.ascontiguousarray(chi[0])
        out_c = np.empty((n, 3, n_ch))

        def c_run():
            so.gen_run_sample_major(n, n_ch, ptr(c_gen_state(x[0])), ptr(x), ptr(p), ptr(n_sub), ptr(h), ptr(out_c))

        fns = {"c": c_run}
        for nt in threads:
            def nb(nt=nt):
                numba.set_num_threads(nt)
                generate_many(gains, chi, dt, step=step, **hold)
            fns[f"numba_{nt}"] = nb
        nb_out = generate_many(gains, chi, dt, step=step, **hold)
        c_run()
        diff = float(np.abs(out_c[:, 2, :].T - nb_out.dx2[0].T).max())
        tm = alternate(fns, rep)
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        rows.append({"channels": n_ch, "samples": n, "diff": diff,
                     **{k: v["wall"] / steps * 1e9 for k, v in tm.items()},
                     **{f"cpu_{k}": v["cpu"] / steps * 1e9 for k, v in tm.items()},
                     **{f"cores_{k}": v["cores"] for k, v in tm.items()}})
    return rows


def report_batch(batch, capacity) -> list[str]:
    L = ["## Batch: many independent channels (`refshaper.methods.generator.generator_batch.generate_many`)", "",
         "ns per channel-step (wall); 100 Euler steps of 1e-4 s per sample, the sample held over them (zero-order "
         "hold); the C loop is the same sample-major loop on one core.", "",
         "| channels | samples | C loop, 1 core | numba, 1 thread | numba, 2 threads | numba 1 thread / C | speed-up 1 -> 2 | cores the 2-thread run got (CPU/wall) |",
         "|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in batch:
        two = r.get("numba_2", float("nan"))
        L.append(f"| {r['channels']:,} | {r['samples']} | {r['c']:.2f} | {r['numba_1']:.2f} | {two:.2f} | "
                 f"{judged(r['numba_1'] / r['c'], 'batch_vs_c')} | {judged(r['numba_1'] / two, 'speedup')} | "
                 f"{r.get('cores_numba_2', float('nan')):.2f} |")
    L += ["", f"Max difference numba vs C over all channels: {max(r['diff'] for r in batch):.1e}.", ""]
    if capacity:
        L += [f"Cores the machine gave around these runs (see Machine): {', '.join(f'{c:.2f}' for c in capacity)} of 2; "
              "the speed-up 1 -> 2 threads cannot exceed this.", ""]
    return L
