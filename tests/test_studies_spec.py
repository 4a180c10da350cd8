"""Study files, command-line studies, point lists and model variations by key path."""

from __future__ import annotations

import math
import re
import tomllib
from pathlib import Path

import pytest

from mbs_gearbox.model import ModelError, load
from mbs_gearbox.studies.spec import load_study, parse_values, spec_from_args
from mbs_gearbox.studies.variation import dumps_toml, get_value, set_value, variant_model

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "quickstart.toml"


def _data() -> dict:
    return tomllib.loads(MODEL.read_text())


def test_ranges_are_inclusive_and_checked():
    assert parse_values("1000:3000:500", "speeds") == (1000.0, 1500.0, 2000.0, 2500.0, 3000.0)
    # 0.1 steps accumulate no drift into a missing end point
    assert len(parse_values("0:1:0.1", "x")) == 11
    assert parse_values([50, 100], "torques") == (50.0, 100.0)
    for bad in ("3000:1000:500", "1000:2000:0", "1000:2000", "a,b", ""):
        with pytest.raises(ValueError, match="speeds"):
            parse_values(bad, "speeds")


def test_factorial_and_one_at_a_time_point_counts():
    vary = ["gear_pairs[mesh].damping_ratio=0.03,0.05,0.1", "bearings[in_front].preload=0,500"]
    fact = spec_from_args(MODEL, speeds="1000:2000:500", torques="50,100", vary=vary, output="o")
    assert len(fact.points()) == 3 * 2 * 3 * 2
    oat = spec_from_args(MODEL, speeds="1000:2000:500", torques="50,100", vary=vary, output="o", design="one_at_a_time")
    assert len(oat.points()) == 3 * 2 * (1 + 3 + 2)  # the model as it is, then each parameter alone
    assert all(len(p.variation) <= 1 for p in oat.points())


def test_point_ids_are_deterministic_unique_and_file_safe():
    vary = ["gear_pairs[0].damping_ratio=0.03,0.05", "gears[pinion].microgeometry.tip_relief=0,1e-5"]
    a = [p.id for p in spec_from_args(MODEL, speeds="1000,2000", torques="50", vary=vary, output="o").points()]
    b = [p.id for p in spec_from_args(MODEL, speeds="1000,2000", torques="50", vary=vary, output="x").points()]
    assert a == b and len(set(a)) == len(a)
    assert all(re.fullmatch(r"[A-Za-z0-9._=+-]+", i) for i in a)
    assert a[0].startswith("op_1000rpm_50Nm__")


def test_study_file(tmp_path):
    (tmp_path / "s.toml").write_text(f"""
model = "{MODEL}"
output = "runs/grid"
speeds = "1000:2000:1000"
torques = [50, 100]
duration = 0.05
rigid_housing = true
design = "one_at_a_time"
[variations]
"housing.box.wall_thickness" = [0.006, 0.010]
[[runups]]
from_rpm = 500
to_rpm = 3000
ramp_time = 0.5
torques = [50, 100]
""")
    spec = load_study(tmp_path / "s.toml")
    assert spec.output == tmp_path / "runs" / "grid"  # relative to the study file
    assert spec.rigid_housing and spec.duration == 0.05
    points = spec.points()
    assert len(points) == (1 + 2) * (2 * 2 + 2)
    assert {p.kind for p in points} == {"operating_point", "runup"}
    (tmp_path / "bad.toml").write_text('model = "m.toml"\noutput = "o"\nspeed = [1]\n')
    with pytest.raises(ValueError, match=r"bad\.toml.*unknown keys \['speed'\]"):
        load_study(tmp_path / "bad.toml")
    (tmp_path / "bad2.toml").write_text('model = "m.toml"\noutput = "o"\nspeeds = [1]\ntorques = [1]\nduration = "1"\n')
    with pytest.raises(ValueError, match=r"'duration' must be a number of seconds"):
        load_study(tmp_path / "bad2.toml")


def test_set_value_by_name_and_index_and_nested_defaults():
    d = _data()
    by_name = set_value(d, "gear_pairs[mesh].damping_ratio", 0.1)
    by_index = set_value(d, "gear_pairs[0].damping_ratio", 0.1)
    assert by_name == by_index and by_name["gear_pairs"][0]["damping_ratio"] == 0.1
    assert d["gear_pairs"][0]["damping_ratio"] == 0.05  # the input is not changed
    m = variant_model(
        MODEL,
        (
            ("gears[pinion].microgeometry.tip_relief", 2e-5),
            ("bearings[in_front].clearance", 20e-6),
            ("housing.box.wall_thickness", 0.01),
        ),
    )
    assert m.gear("pinion").microgeometry.tip_relief == 2e-5
    assert next(b for b in m.bearings if b.name == "in_front").clearance == 20e-6
    assert m.housing.box.wall_thickness == 0.01
    assert m.sha256 != load(MODEL).sha256
    assert get_value(d, "bearings[in_rear].preload") == 0.0  # schema default of an omitted key


@pytest.mark.parametrize(
    "path, message",
    [
        ("housing.box.wal", r"no key 'wal' under 'housing.box'; allowed keys: .*wall_thickness"),
        ("gear_pairs[stage_9].damping_ratio", r"no entry named 'stage_9' in gear_pairs; defined: 'mesh'"),
        ("gear_pairs[3].damping_ratio", r"gear_pairs has 1 entries"),
        ("bearings.preload", r"name the entry as bearings\[index\] or bearings\[name\]"),
        ("housing.box", r"ends at the table housing.box"),
    ],
)
def test_bad_key_paths_name_the_path_and_what_exists(path, message):
    with pytest.raises(ValueError, match=message) as err:
        set_value(_data(), path, 1.0)
    assert repr(path) in str(err.value)


def test_out_of_range_value_is_the_loaders_error():
    with pytest.raises(ModelError, match=r"gear_pairs\[0\]\.damping_ratio: must be >= 0 and <= 1"):
        variant_model(MODEL, (("gear_pairs[mesh].damping_ratio", 1.5),))


@pytest.mark.parametrize("model", sorted((ROOT / "models").glob("*.toml")), ids=lambda p: p.stem)
def test_toml_writer_round_trips_every_model(model):
    data = tomllib.loads(model.read_text())
    assert tomllib.loads(dumps_toml(data)) == data


def test_variant_text_is_the_varied_model():
    m = variant_model(MODEL, (("housing.box.wall_thickness", 0.01),))
    again = tomllib.loads(m.text)
    assert again["housing"]["box"]["wall_thickness"] == 0.01
    assert math.isclose(again["gear_pairs"][0]["backlash"], 60e-6)
