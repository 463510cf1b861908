"""The Monte Carlo lanes (refshaper.experiments._lanes_kernel, refshaper.experiments.lanes) and the Philox noise.

Tiers: the generator's known answers and its (seed, draw, axis) reproducibility; the exact variant against the
per-run path on the same Philox noise; the fast variant against the exact one within docs/lanes.md's bounds; a
run's numbers independent of blocks and threads; the lanes' means over seeds against the per-run path's with
numpy's noise (within standard errors); the sweep's engine choice, Dask, and bad input. One short spec (10.5 s at
1 ms, one Euler step per sample) and a module-scoped set of runs, so that each kernel compiles once.
"""

from dataclasses import replace
from importlib import resources

import numpy as np
import pytest

from refshaper._kernels import philox
from refshaper.experiments import _lanes_kernel as mc_lanes
from refshaper.cli import main
from refshaper.errors import InputError
from refshaper.experiments import load_experiment, parse_experiment, run_experiment
from refshaper.experiments import lanes
from refshaper.experiments.noise import PhiloxNormals
from refshaper.experiments.sweep import INDICATORS, run_sweep

_EXP2 = load_experiment("exp2")
SHORT = _EXP2.with_changes(duration=10.5, dt=1e-3, step=1e-3, noise=replace(_EXP2.noise, sample_period=1e-3))
SEEDS = list(range(40))
MAXIMA = ("e11_max", "zeta11_max", "zeta11_max_abs", "u1_max")
CHECK_OF = {"speed": "x2_max", "acceleration": "dx2_max", "jerk": "jerk_max", "overload": "w_max",
            "overload rate": "w_rate_max", "control": "u_abs_max", "control rate": "u_rate_max"}


def short_toml(tmp_path):
    text = (resources.files("refshaper.experiments") / "exp2.toml").read_text()
    out = []
    for line in text.splitlines():
        if line.startswith("duration"):
            line = "duration = 10.5\nstep = 1e-3"
        elif line.startswith("dt "):
            line = "dt = 1e-3"
        elif line.startswith("sample_period"):
            line = "sample_period = 1e-3"
        out.append(line)
    path = tmp_path / "short.toml"
    path.write_text("\n".join(out) + "\n")
    return path


@pytest.fixture(scope="module")
def setup():
    return lanes.LanesSetup.from_spec(SHORT)


@pytest.fixture(scope="module")
def fast(setup):
    return lanes.lane_results(setup, lanes.run_lanes(setup, SEEDS, threads=2))


@pytest.fixture(scope="module")
def exact(setup):
    return lanes.lane_results(setup, lanes.run_lanes(setup, SEEDS[:8], threads=1, exact=True))


# --- the generator ---------------------------------------------------------------------------------------------
KAT = [  # Random123's published known-answer vectors of Philox4x32-10: counter, key, output
    ((0, 0, 0, 0), (0, 0), (0x6627E8D5, 0xE169C58D, 0xBC57AC4C, 0x9B00DBD8)),
    ((0xFFFFFFFF,) * 4, (0xFFFFFFFF,) * 2, (0x408F276D, 0x41C83B0E, 0xA20BC7C6, 0x6D5451FD)),
    ((0x243F6A88, 0x85A308D3, 0x13198A2E, 0x03707344), (0xA4093822, 0x299F31D0),
     (0xD16CFE09, 0x94FDCCEB, 0x5001E420, 0x24126EA1)),
]


@pytest.mark.parametrize("counter,key,want", KAT)
def test_philox_known_answers(counter, key, want):
    out = np.zeros(4, np.uint64)
    philox.kat(np.array(counter, np.uint64), np.array(key, np.uint64), out)
    assert [int(w) for w in out] == list(want)


def test_philox_normals_are_a_function_of_seed_draw_and_axis():
    z = PhiloxNormals(0).standard_normal((4, 3))
    # golden values: the definition of [noise] generator = "philox" (docs/lanes.md)
    assert z[0].tolist() == pytest.approx([-0.12151798, -1.35003266, -0.08187421], abs=1e-8)
    assert np.array_equal(z, PhiloxNormals(0).standard_normal((9, 3))[:4])  # no stream order
    assert np.array_equal(z.ravel()[:10], PhiloxNormals(0).standard_normal(10))  # (i, j) is normal 3 i + j
    assert not np.array_equal(z, PhiloxNormals(1).standard_normal((4, 3)))
    big = PhiloxNormals(2 ** 64 - 1).standard_normal(200_000)
    assert abs(big.mean()) < 5 / np.sqrt(big.size) and abs(big.var() - 1) < 0.02 and np.abs(big).max() < 8.7
    with pytest.raises(InputError, match="2\\^64"):
        PhiloxNormals(2 ** 64)


def test_vector_maths_against_numpy():
    from numba import njit

    from refshaper._kernels import vector_math as vm

    @njit
    def apply(x, out):
        for i in range(x.size):
            out[0, i] = vm.vexp(x[i])
            out[1, i] = vm.vlog(abs(x[i]) + 1e-300)
            out[2, i], out[3, i] = vm.vsincos2pi(abs(x[i]) % 1.0)
            out[4, i] = vm.tanh_vexp(x[i] / 10.0)

    x = np.random.default_rng(0).uniform(-30, 30, 20_000)
    out = np.empty((5, x.size))
    apply(x, out)
    v = np.abs(x) % 1.0
    assert np.max(np.abs(out[0] / np.exp(x) - 1)) < 4.5e-16
    assert np.max(np.abs(out[1] - np.log(np.abs(x) + 1e-300)) / np.abs(np.log(np.abs(x) + 1e-300))) < 4.5e-16
    assert np.max(np.abs(out[2] - np.sin(2 * np.pi * v))) < 1e-15
    assert np.max(np.abs(out[3] - np.cos(2 * np.pi * v))) < 1e-15
    assert np.max(np.abs(out[4] - np.tanh(x / 10.0))) < 3e-16


# --- exact variant = per-run path, fast variant = exact within bounds -----------------------------------------------
def _per_run(seed, generator="philox"):
    m = run_experiment(SHORT, seed, noise_generator=generator).metrics
    row = {k: m[k.partition("_")[0]][k.partition("_")[2]] for k in INDICATORS}
    worst = {}
    for c in m["constraints"]["checks"]:
        worst.setdefault(c["name"], c["worst"])
    return row, worst, m["constraints"]["all_hold"]


def test_exact_variant_is_the_per_run_path_on_the_same_noise(exact):
    for i, s in enumerate(SEEDS[:3]):
        row, worst, hold = _per_run(s)
        for k in MAXIMA:  # the maxima of bitwise equal series
            assert exact[k][i] == row[k], k
        for k in INDICATORS:  # means and stds: one-pass shifted sums against numpy's two-pass
            assert exact[k][i] == pytest.approx(row[k], rel=1e-12, abs=1e-30), k
        for name, acc in CHECK_OF.items():
            if name.startswith("overload"):  # numpy's own SIMD trig in implied_overload: ~1 ulp
                assert exact[acc][i] == pytest.approx(worst[name], rel=1e-13), name
            else:
                assert exact[acc][i] == worst[name], name
        assert bool(exact["constraints_hold"][i]) == hold


def test_fast_variant_within_the_documented_bounds_of_the_exact(fast, exact):
    n = len(exact["ok"])
    for k in INDICATORS:
        if k.startswith("zeta11"):  # rounding noise of y1 - x1 (~1e-18 m): only its absolute size is meaningful
            assert np.max(np.abs(fast[k][:n] - exact[k])) < 1e-16, k
        else:
            assert np.allclose(fast[k][:n], exact[k], rtol=1e-11, atol=0), k
    for acc in set(CHECK_OF.values()):
        assert np.allclose(fast[acc][:n], exact[acc], rtol=1e-11, atol=0), acc
    assert np.array_equal(fast["constraints_hold"][:n], exact["constraints_hold"])
    assert fast["ok"].all()


def test_a_runs_numbers_do_not_depend_on_blocks_or_threads(setup):
    ref = lanes.run_lanes(setup, SEEDS, threads=2)  # 2 blocks, one per thread
    order = SEEDS[::-1]
    one = lanes.run_lanes(setup, order[:25], threads=1)  # other blocks, lane positions and padding, 1 thread
    two = lanes.run_lanes(setup, order[25:], threads=1)
    alone = lanes.run_lanes(setup, [SEEDS[7]], threads=1)
    for name in mc_lanes.ACC_NAMES:
        again = np.concatenate([one[name], two[name]])[::-1]
        assert np.array_equal(again, ref[name]), name
        assert alone[name][0] == ref[name][7], name


# --- agreement in distribution with the per-run path (numpy noise) --------------------------------------------------
def test_means_over_seeds_agree_with_the_per_run_path_within_standard_errors(fast):
    per_run = run_sweep(SHORT, seeds=SEEDS, engine="per-run", workers=2)
    assert per_run.info["engine"] == "per-run" and per_run.info["noise_generator"] == "numpy"
    for k in ("e11_mean", "e11_std", "e11_max", "u1_mean", "u1_std", "u1_max"):
        a = fast[k]
        b = np.array([r[k] for r in per_run.runs])
        se = np.sqrt(a.var(ddof=1) / a.size + b.var(ddof=1) / b.size)
        assert abs(a.mean() - b.mean()) < 4 * se, (k, a.mean(), b.mean(), se)


# --- the sweep -------------------------------------------------------------------------------------------------------
def test_sweep_takes_the_lanes_in_their_class_and_says_so(fast):
    res = run_sweep(SHORT, seeds=SEEDS[:5], workers=2)
    assert res.info["engine"] == "lanes" and res.info["noise_generator"] == "philox"
    assert [r["seed"] for r in res.runs] == SEEDS[:5]
    for k in INDICATORS:
        assert [r[k] for r in res.runs] == fast[k][:5].tolist()
    post = SHORT.with_changes(postfilter=load_experiment("exp3").postfilter)
    assert "post-filter" in lanes.unsupported(post)
    fell = run_sweep(post, seeds=[0], workers=1)
    assert fell.info["engine"] == "per-run" and "post-filter" in fell.info["engine_note"]
    with pytest.raises(InputError, match="lanes engine"):
        run_sweep(post, seeds=[0], engine="lanes")
    assert "step" in lanes.unsupported(_EXP2.with_changes(dt=1e-3))  # 10 Euler steps per sample


def test_sweep_grid_point_that_cannot_run_gives_error_rows():
    res = run_sweep(SHORT, seeds=[0, 1], grid={"gains.k2": [10.0, 1e6]}, workers=1)
    assert res.info["engine"] == "lanes"
    assert [bool(r["error"]) for r in res.runs] == [False, False, True, True]
    assert "StabilityError" in res.runs[-1]["error"]


def test_lanes_on_dask_equal_local(fast):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as c:
        res = run_sweep(SHORT, seeds=SEEDS[:6], scheduler=c.scheduler_address)
    assert res.info["engine"] == "lanes" and res.info["runner"] == "dask"
    for k in INDICATORS:
        assert [r[k] for r in res.runs] == fast[k][:6].tolist()


def test_run_reproduces_a_lanes_row_with_noise_generator_philox(tmp_path, capsys, fast):
    import json

    path = short_toml(tmp_path)
    assert main(["run", str(path), "--seed", "3", "--noise-generator", "philox", "--no-figures",
                 "--out", str(tmp_path / "r")]) == 0
    m = json.loads((tmp_path / "r" / "metrics.json").read_text())
    assert m["noise_generator"] == "philox"
    assert m["e11"]["max"] == pytest.approx(fast["e11_max"][3], rel=1e-11)


def test_spec_noise_generator_key():
    data = {"name": "x", "gains": {"m1": 4, "k1": 1.5, "m2": 8, "k2": 10},
            "noise": {"variance": 0.1, "sample_period": 1e-4}}
    assert parse_experiment(data).noise.generator == "numpy"
    data["noise"]["generator"] = "philox"
    assert parse_experiment(data).noise.generator == "philox"
    data["noise"]["generator"] = "mt19937"
    with pytest.raises(InputError, match="generator must be one of"):
        parse_experiment(data)


def test_sweep_seeds_too_many_is_a_one_line_error(tmp_path, capsys):
    assert main(["sweep", "exp2", "--seeds", str(10 ** 9), "--out", str(tmp_path / "s")]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "too many" in err and " h on " in err and "GB" in err
    assert not (tmp_path / "s").exists() or not any((tmp_path / "s").iterdir())
