"""`refshaper compare --input FILE.csv --vehicle FILE.toml`: the user's limits for the user's record."""

from __future__ import annotations

import numpy as np

from refshaper.cli import main
from refshaper.compare.scenarios import build
from refshaper.vehicles.vehicle import Vehicle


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
    # the binding limits are the vehicle's velocity, acceleration and jerk, its vertical ones on z
    lim = mine[0].limits
    v = Vehicle(name="slow", v_max=3.0, overload_max=1.5, overload_rate_max=300.0, ref_speed_max=2.0)
    assert (lim.v_max, lim.accel_max, lim.jerk_max) == (3.0, v.accel_max, v.jerk_max)
    assert lim.vertical_axis == 2 and (lim.v_up_max, lim.v_down_max) == (v.v_up_max, v.v_down_max)
    assert mine[0].training.limits == lim


def test_cli(tmp_path, capsys):
    path = _record(tmp_path)
    veh = tmp_path / "v.toml"
    veh.write_text('name = "tiny"\nv_max = 0.5\naccel_max = 1.0\njerk_max = 2.0\nref_speed_max = 0.4\n')
    assert main(["compare", "--input", str(path), "--vehicle", str(veh), "--out", str(tmp_path / "o"), "--budget", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert "does not fit vehicle 'tiny'" in err and err.count("\n") == 0
    assert path.name in err and veh.name in err  # either file may be at fault: both named (a fuzz case found it)
    assert main(["compare", "--scenario", "paper_clean", "--vehicle", str(veh), "--out", str(tmp_path / "o2")]) == 2
    assert not (tmp_path / "o").exists() and not (tmp_path / "o2").exists()


def test_cli_refuses_a_vehicle_file_without_the_binding_limits(tmp_path, capsys):
    path = _record(tmp_path)
    veh = tmp_path / "v.toml"
    veh.write_text('name = "half"\nv_max = 4.0\n')  # no accel_max, jerk_max, no base preset named
    assert main(["compare", "--input", str(path), "--vehicle", str(veh), "--out", str(tmp_path / "o"), "--budget", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "gives no accel_max, jerk_max" in err and not (tmp_path / "o").exists()
    veh.write_text('name = "half"\nbase = "px4-multicopter"\nv_max = 4.0\nref_speed_max = 3.0\n')  # a named base supplies them
    from refshaper.vehicles.vehicle import load_vehicle

    assert load_vehicle(veh, require=("v_max", "accel_max", "jerk_max")).accel_max == 3.0
