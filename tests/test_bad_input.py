"""Bad input of the public API, the experiment files and the command line: each gets a one-line InputError (exit 2
from the CLI, with nothing written)."""

from __future__ import annotations

import subprocess
import sys
import tomllib

import numpy as np
import pytest

from refshaper import PAPER_GAINS_39, Gains, Generator, LowPass, SigmoidGenerator, generate
from refshaper.errors import InputError
from refshaper.experiments import parse_experiment

BASE = 'name = "x"\nduration = 10.5\ndt = 1e-3\nstep = 1e-3\n[gains]\nm1 = 4.0\nk1 = 4.0\nm2 = 22.0\nk2 = 10.0\n'


@pytest.mark.parametrize("make", [
    lambda: Generator(PAPER_GAINS_39, [0.0], dt=0.01),
    lambda: LowPass(1, dt=0.01, cutoff=10.0, tau0=0.0),
], ids=["Generator", "LowPass"])
def test_a_stream_does_not_mix_timed_and_untimed_updates(make):
    # mixing integrated the wrong interval (0.02 s instead of 0.01 s) before: refused now, both ways
    s = make()
    s.update([0.0], t=0.0)
    with pytest.raises(InputError, match="started with sample times"):
        s.update([0.02])
    s = make()
    s.update([0.0])
    with pytest.raises(InputError, match="started without sample times"):
        s.update([0.04], t=0.02)


@pytest.mark.parametrize("call, match", [
    (lambda: SigmoidGenerator(PAPER_GAINS_39).stream().update(["a"], t=0.0), "numeric vector"),
    (lambda: SigmoidGenerator(PAPER_GAINS_39).stream().update([1.0], t="x"), "sample time t must be a number"),
    (lambda: Generator(PAPER_GAINS_39, "abc", dt=0.01), "x1_0 must be a numeric vector"),
    (lambda: Generator(PAPER_GAINS_39, [], dt=0.01), "no values"),
    (lambda: LowPass(2, dt=0.01, cutoff=10.0).update([[1, 2], [3]]), "numeric vector"),
    (lambda: generate(PAPER_GAINS_39, np.zeros((3, 2)), 0.01, t0=float("nan")), "t0 must be finite"),
    # finite gains whose product overflows: numpy's LinAlgError (a traceback from `refshaper run`) before
    (lambda: generate(Gains(1e300, 1e300, 1e300, 1e300), np.zeros((3, 2)), 0.01), "coefficients overflow"),
])
def test_public_api_bad_values(call, match):
    with pytest.raises(InputError, match=match):
        call()


def test_filter_tau0_defaults_to_zero_and_tables_must_be_tables():
    spec = parse_experiment(tomllib.loads(BASE + "[prefilter]\ncutoff = 10.0\n"))
    assert spec.prefilter.tau0 == 0.0
    for extra, match in (("controller = 5\n", "must be a table"), ("[noise]\nvariance = 0.1\nsample_period = 0.1\nseeds = inf\n", "seeds"),
                         ("[noise]\nvariance = 0.1\nsample_period = 0.1\nseed = -1\n", "seed must be >= 0")):
        text = BASE.replace("[gains]", extra + "[gains]") if not extra.startswith("[") else BASE + extra
        with pytest.raises(InputError, match=match):
            parse_experiment(tomllib.loads(text))
    with pytest.raises(InputError, match="longer than 10"):
        parse_experiment(tomllib.loads(BASE.replace("duration = 10.5", "duration = 5")))


@pytest.mark.parametrize("args", [["run", "exp2", "--out", ".", "--no-figures"], ["run", "exp1b", "--seed", "-1", "--out", "o"],
                                  ["sweep", "exp1b", "--seed-start", "-3", "--seeds", "1", "--out", "o"]])
def test_cli_refuses_before_running(tmp_path, args):
    p = subprocess.run([sys.executable, "-m", "refshaper", *args], capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert sorted(x.name for x in tmp_path.iterdir()) == [] and not any(tmp_path.parent.glob(".*partial*"))
