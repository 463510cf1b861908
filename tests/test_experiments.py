"""Experiments: TOML specs, Table 2 indicators, noise, the runner and the run/list/reproduce commands."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from refshaper import PAPER_GAINS_39, PAPER_GAINS_43
from refshaper.cli import main
from refshaper.errors import InputError
from refshaper.experiments import builtin_names, load_experiment, parse_experiment, run_experiment, table2_indicators
from refshaper.experiments.noise import held_gaussian_noise, variance_at
from refshaper.methods.generator.steady_state import ramp_tracking_error

SHORT = """
name = "short"
duration = 10.5
dt = 1e-3
step = 1e-3   # one Euler step per sample, as the paper's runs (dt = step = 1e-4): no staircase inside a sample
[gains]
m1 = 4.0
k1 = 4.0
m2 = 22.0
k2 = 10.0
"""


def test_every_builtin_loads_with_the_papers_parameters():
    names = builtin_names()
    assert names == ["deterministic", "exp1a", "exp1b", "exp2", "exp3", "exp4", "exp5"]
    specs = {n: load_experiment(n) for n in names}
    # gains (39) and (43), the paper's C1, C2 (Section 3.2.2), and Table 2 columns for 1b-4
    assert specs["deterministic"].gains == PAPER_GAINS_39 and specs["exp1a"].gains == PAPER_GAINS_39
    assert all(specs[n].gains == PAPER_GAINS_43 for n in ("exp1b", "exp2", "exp3", "exp4", "exp5"))
    assert specs["exp2"].c1 == (14.0, 15.5, 14.5) and specs["exp2"].c2 == (167.0, 166.0, 165.0)
    assert specs["exp1b"].paper["u1"]["std"] == 0.99 and specs["exp4"].paper["zeta11"]["max"] == 4.34e-4
    assert specs["exp2"].prefilter is not None and specs["exp2"].postfilter is None
    assert specs["exp3"].prefilter is None and specs["exp3"].postfilter is not None
    assert specs["exp4"].prefilter is not None and specs["exp4"].postfilter is not None
    # Experiment 5's variance schedule, in the paper's order
    assert [v for _, v in specs["exp5"].noise.schedule] == [0.10, 0.05, 0.02, 0.04, 0.10]
    assert specs["deterministic"].noise is None and specs["exp1a"].noise.seeds == 20


@pytest.mark.parametrize(
    "extra, message",
    [
        ("typo = 1\n", "unknown key(s) typo"),
        ("[prefilter]\ncutoff = 10\ntime_constant = 0.1\n", "exactly one of time_constant"),
        ("[noise]\nvariance = 0.1\n", "missing key 'sample_period'"),
        ("[noise]\nvariance = -1\nsample_period = 0.1\n", "variances must be finite"),
        ("method = \"rk45\"\n", "method must be one of"),
        ("[plant]\nmodel = \"rigid\"\n", "model must be one of"),
    ],
)
def test_bad_specs_are_refused_with_the_key_named(extra, message):
    import tomllib

    text = SHORT.replace('name = "short"', 'name = "short"\n' + extra) if not extra.startswith("[") else SHORT + extra
    with pytest.raises(InputError, match=message.replace("(", r"\(").replace(")", r"\)")):
        parse_experiment(tomllib.loads(text))


def test_gains_must_be_valid():
    import tomllib

    with pytest.raises(InputError, match="Gains.k1 must be > 0"):
        parse_experiment(tomllib.loads(SHORT.replace("k1 = 4.0", "k1 = 0.0")))


def test_table2_windows_are_open_and_std_is_corrected():
    # e11 = 1 on (7;10) except at the window's ends, which are excluded: the mean must be exactly 1
    t = np.linspace(0.0, 10.0, 10001)
    e = np.ones_like(t)
    e[(t == 7.0) | (t == 10.0)] = 100.0
    u = np.where(t < 5, -2.0, 0.0)  # |u1| is taken
    ind = table2_indicators(t, e11=-e, zeta11=np.zeros_like(t), u1=u)
    assert ind["e11"]["mean"] == 1.0 and ind["e11"]["std"] == 0.0
    assert ind["u1"]["mean"] == 2.0 and ind["u1"]["max"] == 2.0
    # corrected (ddof = 1) sample std of a known sequence
    z = np.where((t > 2) & (t < 5), np.arange(t.size) % 2, 0.0)
    n = int(((t > 2) & (t < 5)).sum())
    ind = table2_indicators(t, e11=e, zeta11=z, u1=u)
    expected = np.std(z[(t > 2) & (t < 5)], ddof=1)
    assert math.isclose(ind["zeta11"]["std"], expected) and n > 2
    with pytest.raises(InputError, match="fewer than 2 samples"):
        table2_indicators(t[:3000], e[:3000], e[:3000], e[:3000])


def test_noise_is_held_seeded_and_follows_the_schedule():
    t = np.arange(0, 20, 1e-3)
    sched = [(0.0, 0.1), (10.0, 0.01)]
    a = held_gaussian_noise(t, 2, schedule=sched, sample_period=1e-2, rng=np.random.default_rng(7))
    b = held_gaussian_noise(t, 2, schedule=sched, sample_period=1e-2, rng=np.random.default_rng(7))
    assert np.array_equal(a, b)
    # held: 10 equal samples per draw
    assert np.all(a[:10] == a[0]) and not np.all(a[:11] == a[0])
    # variance per segment (1000 draws each: the sample variance is within 15 % with overwhelming probability)
    draws_1 = a[(t < 10)][::10]
    draws_2 = a[(t >= 10)][::10]
    assert abs(draws_1.var() / 0.1 - 1) < 0.15 and abs(draws_2.var() / 0.01 - 1) < 0.15
    assert np.array_equal(variance_at(np.array([0.0, 9.99, 10.0, 30.0]), sched), [0.1, 0.1, 0.01, 0.01])
    with pytest.raises(InputError, match="explicit numpy.random.Generator"):
        held_gaussian_noise(t, 1, schedule=sched, sample_period=0.1, rng=None)


def test_deterministic_run_reaches_the_ramp_steady_state_of_24():
    import tomllib

    spec = parse_experiment(tomllib.loads(SHORT))
    res = run_experiment(spec)
    m = res.metrics
    e_ss = abs(ramp_tracking_error(PAPER_GAINS_39, 2.0)[0])  # 0.2944 m, closed form of (24)
    # Euler at h = dt: on a ramp the discrete equilibrium has a(x_k, chi_k) = 0, i.e. e1 = e1_ss exactly
    assert abs(m["e11"]["mean"] - e_ss) < 1e-6
    # canonical plant started on the generator: zeta11 is at rounding level
    assert abs(m["zeta11"]["max_abs"]) < 1e-9
    # steady climb of (38)'s first segment: |u1| = sin(45 deg) on (2;5)
    assert abs(m["u1"]["mean"] - math.sqrt(0.5)) < 1e-3
    assert len(m["max_abs_x2"]) == 3 and max(m["max_abs_x2"]) <= PAPER_GAINS_39.speed_bound()
    assert {c["equation"] for c in m["constraints"]["checks"]} >= {"(29) ||x2|| <= 2.2/k2 + 0.8 m1"}


def test_noisy_run_depends_on_the_seed_only():
    import tomllib

    spec = parse_experiment(tomllib.loads(SHORT + "[noise]\nvariance = 0.1\nsample_period = 1e-3\n"))
    a, b, c = (run_experiment(spec, seed=s).metrics for s in (1, 1, 2))
    assert a["u1"] == b["u1"] and a["u1"] != c["u1"]


def test_cli_list_and_run(tmp_path, capsys):
    assert main(["list"]) == 0
    assert "exp5" in capsys.readouterr().out
    f = tmp_path / "short.toml"
    f.write_text(SHORT)
    out = tmp_path / "out"
    assert main(["run", str(f), "--out", str(out), "--every", "50"]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["metrics.json", "short_closed_loop.png", "short_derivatives.png", "short_tracking.png",
                     "timeseries.csv"]
    m = json.loads((out / "metrics.json").read_text())
    assert set(m) >= {"e11", "zeta11", "u1", "max_abs_e1", "max_abs_x2", "max_abs_dx2", "constraints"}
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "t" and len(header) == 25
    # a second run into the same, non-empty directory is refused without --force, and leaves it untouched
    before = (out / "metrics.json").read_bytes()
    assert main(["run", str(f), "--out", str(out)]) == 2
    assert "not empty" in capsys.readouterr().err
    assert (out / "metrics.json").read_bytes() == before
    assert main(["run", str(f), "--out", str(out), "--force", "--no-figures"]) == 0
    assert not (out / "short_tracking.png").exists()


def test_cli_bad_inputs_are_one_line_exit_2(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("name = [unclosed\n")
    for args in (["run", str(bad), "--out", str(tmp_path / "o")], ["run", "no-such-exp", "--out", str(tmp_path / "o")],
                 ["run", "exp2"], ["reproduce", "--out", str(tmp_path / "r"), "--seeds", "1"]):
        p = subprocess.run([sys.executable, "-m", "refshaper", *args], capture_output=True, text=True)
        assert p.returncode == 2, (args, p.stderr)
        assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr, p.stderr
        assert not (tmp_path / "o").exists() and not (tmp_path / "r").exists()


def test_reproduce_writes_table2_and_report(reproduced):
    out, rc, _ = reproduced  # tests/conftest.py: reproduce --seeds 2 --no-studies --no-figures --workers 2
    assert rc == 0
    md = (out / "table2.md").read_text()
    assert "| e11 | mean | 0.58 |" in md
    rows = (out / "table2.csv").read_text().splitlines()
    assert rows[0].startswith("variable,indicator,exp1b paper,exp1b ours,exp1b ratio") and len(rows) == 10
    summary = json.loads((out / "summary.json").read_text())
    assert summary["main"]["exp2"]["n"] == 2 and summary["main"]["deterministic"]["n"] == 1
    report = (out / "REPORT.md").read_text()
    assert "## Table 2" in report and "## Discussion" in report


def test_list_show_prints_a_toml_that_runs_as_a_user_file(tmp_path, capsys):
    assert main(["list", "--show", "exp2"]) == 0
    text = capsys.readouterr().out
    f = tmp_path / "mine.toml"
    f.write_text(text.replace('name = "exp2"', 'name = "mine"').replace("duration = 25.0", "duration = 10.5"))
    spec = load_experiment(f)
    assert spec.name == "mine" and spec.prefilter is not None and spec.gains == PAPER_GAINS_43
    assert main(["list", "--show", "nope"]) == 2


def test_paper_bounds_is_deprecated_for_reproduction_bounds():
    import refshaper.experiments as ex

    assert ex.REPRODUCTION_BOUNDS.overload_max == 2.0 and ex.REPRODUCTION_BOUNDS.overload_rate_max == 800.0
    with pytest.warns(DeprecationWarning, match="use refshaper.experiments.REPRODUCTION_BOUNDS"):
        assert ex.PAPER_BOUNDS is ex.REPRODUCTION_BOUNDS
