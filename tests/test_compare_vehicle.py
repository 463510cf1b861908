"""`refshaper compare --input FILE.csv --vehicle FILE.toml`: the user's limits for the user's record."""

from __future__ import annotations

import numpy as np

from refshaper.cli import main
from refshaper.compare.scenarios import build
from refshaper.vehicle import Vehicle


def _record(tmp_path):
    t = np.arange(0.0, 12.0, 0.01)
    p = tmp_path / "u.csv"
    np.savetxt(p, np.column_stack([t, t, np.sin(t), np.full_like(t, 5.0)]), delimiter=",", header="t,x,y,z",
               comments="")
    return p


def test_vehicle_limits_replace_the_derived_ones(tmp_path):
    path = _record(tmp_path)
    derived, _ = build("input", input_path=path)
    mine, _ = build("input", input_path=path, vehicle=Vehicle(name="slow", v_max=3.0, overload_max=1.5,
                                                               overload_rate_max=300.0, ref_speed_max=2.0))
    b = mine[0].bounds
    assert (b.v_max, b.overload_max, b.overload_rate_max) == (3.0, 1.5, 300.0)
    assert abs(b.ref_speed_max - 1.0) < 1e-3  # the record's own largest speed component (dx/dt = 1 m/s)
    assert derived[0].bounds.v_max != 3.0


def test_cli(tmp_path, capsys):
    path = _record(tmp_path)
    veh = tmp_path / "v.toml"
    veh.write_text('name = "tiny"\nv_max = 0.5\nref_speed_max = 0.4\n')
    assert main(["compare", "--input", str(path), "--vehicle", str(veh), "--out", str(tmp_path / "o"), "--budget", "1"]) == 2
    assert "does not fit vehicle 'tiny'" in capsys.readouterr().err
    assert main(["compare", "--scenario", "paper_clean", "--vehicle", str(veh), "--out", str(tmp_path / "o2")]) == 2
    assert not (tmp_path / "o").exists() and not (tmp_path / "o2").exists()
