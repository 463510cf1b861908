"""Every TOML example of the docs (a fenced ``toml`` block of a Markdown page, a vehicle file in a docstring) is
read by the code that reads such files, and a vehicle file is flown by ``smooth`` and ``compare --input``."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

import refshaper.vehicles.vehicle
from refshaper.cli import main
from refshaper.vehicles.vehicle import DEFAULT_VEHICLE, load_vehicle

ROOT = Path(__file__).resolve().parents[1]
PAGES = sorted([ROOT / "README.md", *(ROOT / "docs").glob("*.md")])
MISSION = ROOT / "tests" / "data" / "missions" / "px4_MC_mission_box.plan"


TEXTS = {p.name: p.read_text(encoding="utf-8") for p in PAGES}


def _examples() -> list[tuple[str, str]]:
    found = []
    for page in PAGES:
        for k, block in enumerate(re.findall(r"```toml\n(.*?)```", TEXTS[page.name], flags=re.S)):
            found.append((f"{page.name}[{k}]", block))
    doc = refshaper.vehicles.vehicle.__doc__ or ""
    literal = re.search(r"overrides keys::\n\n((?:    .*\n)+)", doc)
    assert literal, "the vehicle module's docstring shows a vehicle file"
    found.append(("refshaper.vehicles.vehicle", "\n".join(line[4:] for line in literal.group(1).splitlines())))
    return found


EXAMPLES = _examples()


def test_the_docs_show_vehicle_files():
    assert any(name.startswith("missions.md") for name, _ in EXAMPLES)


@pytest.mark.parametrize("name, text", EXAMPLES, ids=[n for n, _ in EXAMPLES])
def test_every_toml_example_loads(name, text, tmp_path):
    data = tomllib.loads(text)
    assert set(data) <= {f for f in refshaper.vehicles.vehicle._KEYS} | {"base"}, f"{name} is not a vehicle file"
    path = tmp_path / "vehicle.toml"
    path.write_text(text, encoding="utf-8")
    try:
        v = load_vehicle(path)
    except refshaper.errors.InputError as exc:  # an example of a refusal: the page shows the very message
        said = str(exc).split(": ", 1)[1]
        assert said in TEXTS.get(name.split("[")[0], ""), f"{name} is refused ({said}) and its page does not say so"
        return
    for key, value in data.items():
        if key != "base":
            assert getattr(v, key) == value  # what the file sets is what the vehicle has


@pytest.mark.parametrize("name, text", [e for e in EXAMPLES if e[0].startswith("missions.md")], ids=lambda e: str(e)[:20])
def test_the_documented_vehicle_file_smooths_a_mission_and_a_record(name, text, tmp_path, capsys):
    path = tmp_path / "vehicle.toml"
    path.write_text(text, encoding="utf-8")
    assert main(["smooth", str(MISSION), "--vehicle", str(path), "--out", str(tmp_path / "m"), "--no-html"]) == 0
    assert (tmp_path / "m" / "reference.csv").exists()
    t = np.arange(0.0, 6.0, 0.01)
    rec = tmp_path / "r.csv"
    np.savetxt(rec, np.column_stack([t, 0.5 * t, np.sin(t), np.full_like(t, 5.0)]), delimiter=",",
               header="t,x,y,z", comments="")
    assert main(["compare", "--input", str(rec), "--vehicle", str(path), "--out", str(tmp_path / "c"), "--budget",
                 "1", "--no-html"]) == 0


def test_unset_keys_follow_the_files_limits(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text('name = "small quad"\nv_max = 3.0\naccel_max = 2.0\njerk_max = 3.0\n')
    v = load_vehicle(path)
    base = DEFAULT_VEHICLE
    assert v.ref_speed_max == pytest.approx(base.ref_speed_max * 3.0 / base.v_max) and v.ref_speed_max < v.v_max
    assert v.default_speed == pytest.approx(base.default_speed * 3.0 / base.v_max)
    assert v.corner_accel == pytest.approx(base.corner_accel * 2.0 / base.accel_max)
    assert (v.v_up_max, v.v_down_max, v.accel_vertical_max) == (base.v_up_max, base.v_down_max,
                                                                 base.accel_vertical_max)  # limits are not derived
    # a preset with its own overload bounds: they follow the acceleration and jerk limits
    path.write_text('base = "paper-aircraft"\naccel_max = 29.41995\njerk_max = 4529.0\n')
    p = load_vehicle(path)
    assert p.overload_max == pytest.approx(2.0 * 29.41995 / refshaper.vehicles.vehicle.PRESETS["paper-aircraft"].accel_max)
    # what the file sets stays as set
    path.write_text('v_max = 3.0\nref_speed_max = 2.9\ndefault_speed = 2.0\n')
    assert (load_vehicle(path).ref_speed_max, load_vehicle(path).default_speed) == (2.9, 2.0)


@pytest.mark.parametrize("text, says", [
    ('ref_speed_max = 15.0\n', "ref_speed_max = 15 must be below v_max = 12 (v_max comes from the base vehicle "
                               "'px4-multicopter': change ref_speed_max or set v_max)"),
    ('v_max = 3.0\nref_speed_max = 5.0\n', "ref_speed_max = 5 must be below v_max = 3"),
    ('v_max = 0.002\n', "default_speed = 0.000833333 m/s is not plausible (between 0.001 and 1000 m/s) "
                         "(default_speed is derived from v_max = 0.002 in proportion to the base vehicle "
                         "'px4-multicopter': set default_speed)"),
    ('v_max = 5e-324\n', "v_max = 4.94066e-324 m/s is not plausible"),
    ('thrust_min = 2.5\n', "thrust_min = 2.5 g and thrust_max = 2 g must bracket the weight"),
])
def test_a_refusal_names_the_key_the_file_sets(text, says, tmp_path, capsys):
    path = tmp_path / "v.toml"
    path.write_text(text)
    with pytest.raises(refshaper.errors.InputError) as err:
        load_vehicle(path)
    assert says in str(err.value) and "\n" not in str(err.value)
    assert main(["smooth", str(MISSION), "--vehicle", str(path), "--out", str(tmp_path / "o")]) == 2
    e = capsys.readouterr().err
    assert says in e and e.count("\n") == 1 and "Traceback" not in e and not (tmp_path / "o").exists()
