"""Model-file loading and validation: every class of bad input gives a clear, complete message."""

from __future__ import annotations

import copy
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import pytest

from mbs_gearbox.model import ModelError, from_dict, load
from mbs_gearbox.model.docs import render
from mbs_gearbox.model.keys import key as model_key
from mbs_gearbox.model.schema import table_of

MODELS = sorted(Path(__file__).resolve().parents[1].joinpath("models").glob("*.toml"))
QUICK = Path(__file__).resolve().parents[1] / "models" / "quickstart.toml"


def quick() -> dict:
    return tomllib.loads(QUICK.read_text())


def errors_of(data: dict) -> str:
    with pytest.raises(ModelError) as exc:
        from_dict(data, "bad.toml")
    text = str(exc.value)
    assert text.startswith("bad.toml:"), "the message must name the file"
    return text


@pytest.mark.parametrize("path", MODELS, ids=[p.stem for p in MODELS])
def test_every_shipped_model_loads(path: Path) -> None:
    m = load(path)
    assert m.shafts and m.bearings
    assert len(m.sha256) == 64 and m.text


def test_model_is_immutable() -> None:
    m = load(QUICK)
    with pytest.raises(AttributeError):
        m.gears[0].teeth = 3  # type: ignore[misc]


def test_unknown_key_names_path_and_allowed_keys() -> None:
    d = quick()
    d["gears"][0]["teeths"] = 28
    text = errors_of(d)
    assert "gears[0].teeths: unknown key" in text and "teeth" in text


def test_missing_key() -> None:
    d = quick()
    del d["gears"][1]["teeth"]
    assert "gears[1].teeth: missing required key" in errors_of(d)


def test_wrong_type() -> None:
    d = quick()
    d["gears"][0]["face_width"] = "22 mm"
    assert "gears[0].face_width: must be a number (m)" in errors_of(d)


def test_out_of_range_names_the_range() -> None:
    d = quick()
    d["gears"][0]["teeth"] = 0
    text = errors_of(d)
    assert "gears[0].teeth: must be >= 1 and <= 1000" in text and "got 0" in text


def test_bad_choice() -> None:
    d = quick()
    d["bearings"][0]["type"] = "magnetic"
    text = errors_of(d)
    assert "bearings[0].type: must be one of" in text and "'deep_groove_ball'" in text


def test_gear_on_missing_shaft() -> None:
    d = quick()
    d["gears"][0]["shaft"] = "layshaft"
    text = errors_of(d)
    assert "gears[0].shaft: no shaft named 'layshaft'" in text and "'input'" in text


def test_station_off_the_shaft() -> None:
    d = quick()
    d["bearings"][3]["axial_position"] = 0.5
    assert "bearings[3].axial_position: must lie on shaft 'output'" in errors_of(d)


def test_bearing_that_does_not_fit_its_seat() -> None:
    d = quick()
    d["bearings"][0]["bore"] = 0.030
    assert "bearings[0].bore: the bearing does not fit its shaft" in errors_of(d)


def test_duplicate_names() -> None:
    d = quick()
    d["bearings"][1]["name"] = d["bearings"][0]["name"]
    assert "bearings[1].name: duplicate name 'in_front'" in errors_of(d)


def test_same_hand_helical_pair() -> None:
    d = quick()
    d["gears"][1]["hand"] = "right"
    assert "opposite hands" in errors_of(d)


def test_several_errors_reported_together() -> None:
    d = quick()
    d["gears"][0]["teeth"] = -2
    d["bearings"][0]["clearance"] = 1.0
    d["drive"]["speed_rpm"] = -5.0
    d["shafts"][0]["colour"] = "red"
    text = errors_of(d)
    assert "4 errors" in text
    for key in ("gears[0].teeth", "bearings[0].clearance", "drive.speed_rpm", "shafts[0].colour"):
        assert key in text


def test_several_reference_errors_reported_together() -> None:
    d = quick()
    d["gears"][0]["shaft"] = "nowhere"
    d["bearings"][0]["element_count"] = 1
    d["load"]["shaft"] = "nowhere"
    text = errors_of(d)
    assert "3 errors" in text
    for key in ("gears[0].shaft", "bearings[0].element_count", "load.shaft"):
        assert key in text


def test_invalid_toml_names_file_and_line(tmp_path: Path) -> None:
    p = tmp_path / "broken.toml"
    p.write_text("[meta]\nname = = 'x'\n")
    with pytest.raises(ModelError) as exc:
        load(p)
    assert "broken.toml" in str(exc.value) and "not valid TOML" in str(exc.value) and "line" in str(exc.value)


def test_missing_file() -> None:
    with pytest.raises(ModelError, match="cannot read the model file"):
        load("does/not/exist.toml")


def test_flexible_housing_needs_mounts() -> None:
    d = quick()
    d["housing"]["mounts"] = []
    assert "housing.mounts: a flexible housing needs at least one mount" in errors_of(d)


def test_docs_are_generated_from_the_schema() -> None:
    doc = Path(__file__).resolve().parents[1] / "docs" / "model-format.md"
    assert doc.read_text() == render(), "docs/model-format.md is stale: run python -m mbs_gearbox.model.docs"


def test_defaults_and_units() -> None:
    m = load(QUICK)
    g = m.gear("pinion")
    assert g.normal_pressure_angle == pytest.approx(0.3490658503988659)  # 20 deg in rad
    assert m.shaft("input").length == pytest.approx(0.12)
    assert m.material("aluminium").youngs_modulus == 70e9
    assert m.solver.step == pytest.approx(1.0 / (4000.0 * 20.0))
    d = copy.deepcopy(quick())
    d["materials"] = {"steel": {"youngs_modulus": 200e9, "poisson_ratio": 0.29, "density": 7800.0}}
    assert from_dict(d).material("steel").youngs_modulus == 200e9


WORM = Path(__file__).resolve().parents[1] / "models" / "window_lift_worm.toml"
TWO_STAGE = Path(__file__).resolve().parents[1] / "models" / "two_stage_helical.toml"


def test_non_utf8_bytes_are_refused_with_file_and_line(tmp_path: Path) -> None:
    """TOML must be UTF-8. A Latin-1 'ü' (byte 0xfc) on line 3 must be refused naming the file and line 3,
    not decoded into a replacement character (that would load, and the test would fail)."""
    p = tmp_path / "latin1.toml"
    lines = QUICK.read_bytes().split(b"\n")
    lines[2] = lines[2] + b" # Gr\xfc\xdfe"
    p.write_bytes(b"\n".join(lines))
    with pytest.raises(ModelError) as exc:
        load(p)
    msg = str(exc.value)
    assert msg.startswith(f"{p}: 1 error") and "not valid UTF-8 at line 3," in msg and "0xfc" in msg


def test_teeth_of_a_cylindrical_pair_follow_the_involute_geometry() -> None:
    """The loader's bound on the teeth of a cylindrical pair is the one the involute geometry applies
    (:func:`mbs_gearbox.gears.pair_geometry` refuses z = 4 for its count, z = 5 only for its form), so a
    gear with 4 teeth is a model error naming ``gears[0].teeth`` and its range, and 5 teeth pass the
    loader; the schema range >= 1 alone (as before) lets 4 teeth through to a later failure of the pair."""
    from mbs_gearbox.gears import pair_geometry

    for z, refused in ((4, True), (5, False)):
        try:
            pair_geometry(z, 43, 2.5e-3, math.radians(20), 0.0, x1=0.8)
            message = ""
        except ValueError as exc:  # z = 5 fails later, on its tooth form, not on the count
            message = str(exc)
        assert ("must be an integer >= 5" in message) == refused
    d = quick()
    d["gears"][0]["teeth"] = 4
    text = errors_of(d)
    assert "gears[0].teeth: must be >= 5 for an involute gear" in text and "gear_pairs[0]" in text
    assert "got 4" in text
    d["gears"][0]["teeth"] = 5
    assert from_dict(d).gear("pinion").teeth == 5


def test_worm_pair_teeth_and_crossed_shafts() -> None:
    """A worm with one start is valid (the shipped model); its wheel needs at least as many teeth as the
    worm has starts (:func:`mbs_gearbox.gears.worm_geometry` refuses z2 < z1), and the shafts of a worm
    pair must be perpendicular (the worm mesh geometry refuses anything else)."""
    from mbs_gearbox.gears import worm_geometry

    d = tomllib.loads(WORM.read_text())
    assert from_dict(d).gear("worm").teeth == 1
    with pytest.raises(ValueError, match="z2"):
        worm_geometry(3, 2, 1e-3, 0.0415, math.radians(20))
    d["gears"][0]["teeth"] = 3
    d["gears"][1]["teeth"] = 2
    text = errors_of(d)
    assert "gears[1].teeth: the wheel of the worm pair gear_pairs[0]" in text and "starts (3), got 2" in text
    d = tomllib.loads(WORM.read_text())
    d["shafts"][1]["direction"] = [1.0, 0.0, 0.0]
    assert "gear_pairs[0]: shafts 'rotor' and 'wheel_shaft' must be perpendicular for a worm pair" in errors_of(d)


@pytest.mark.parametrize(
    "change, geometry, key",
    [
        # cylindrical roller with a contact angle: the bearing model requires alpha0 = 0
        ({"contact_angle_deg": 10.0}, {"alpha0": math.radians(10.0)}, "contact_angle_deg"),
        # clearance of a tenth of the roller diameter: the bearing model requires |P_d| < 0.1 D
        ({"clearance": 0.25e-3}, {"clearance": 0.25e-3}, "clearance"),
    ],
)
def test_bearing_ranges_are_those_of_the_bearing_model(change: dict, geometry: dict, key: str) -> None:
    """Values inside the schema range that the rolling-bearing model refuses are model errors with the key,
    checked against :class:`mbs_gearbox.bearings.BearingGeometry` itself (it raises for the same values and
    accepts the shipped ones)."""
    from mbs_gearbox.bearings import BearingGeometry

    d = tomllib.loads(TWO_STAGE.read_text())
    i, b = next((i, b) for i, b in enumerate(d["bearings"]) if b["type"] == "cylindrical_roller")
    shipped = {"kind": "cylindrical_roller", "Z": b["element_count"], "D": b["element_diameter"]}
    shipped.update(d_m=b["pitch_diameter"], roller_length=b["element_length"], clearance=b.get("clearance", 0.0))
    BearingGeometry(**shipped)
    with pytest.raises(ValueError):
        BearingGeometry(**{**shipped, **geometry})
    b.update(change)
    with pytest.raises(ModelError) as exc:
        from_dict(d, "bad.toml")
    assert f"bearings[{i}].{key}: must be" in str(exc.value)


def test_element_larger_than_the_pitch_circle() -> None:
    """Balls of 40 mm fit the 50 mm ring section of a 35/135 mm bearing, but not on a 36 mm pitch circle: the
    bearing model (:class:`mbs_gearbox.bearings.BearingGeometry`) needs D < d_m, so the loader names the key
    instead of the bearing model raising later."""
    from mbs_gearbox.bearings import BearingGeometry

    with pytest.raises(ValueError, match="d_m"):
        BearingGeometry(kind="deep_groove_ball", Z=3, D=0.040, d_m=0.036)
    d = quick()
    d["bearings"][0].update(outer_diameter=0.135, pitch_diameter=0.036, element_diameter=0.040, element_count=3)
    text = errors_of(d)
    assert "bearings[0].element_diameter: must be smaller than the pitch diameter 0.036 m, got 0.04 m" in text


def test_left_out_housing_table_is_reported_with_the_reference_errors() -> None:
    """kind = 'box' without [housing.box] names the table and its required keys, in the same report as a
    reference error elsewhere (a schema-pass error would hide the reference errors)."""
    d = quick()
    del d["housing"]["box"]
    d["gears"][0]["shaft"] = "nowhere"
    text = errors_of(d)
    assert "2 errors" in text
    assert "housing.box: kind = 'box' needs [housing.box] with origin, size and wall_thickness" in text
    assert "gears[0].shaft: no shaft named 'nowhere'" in text
    d["housing"]["kind"] = "rigid"
    d["gears"][0]["shaft"] = "input"
    assert from_dict(d).housing.box.wall_thickness == 0.0  # an unused table holds its placeholder


def test_zero_direction_is_refused() -> None:
    d = quick()
    d["shafts"][0]["direction"] = [0.0, 0.0, 0.0]
    assert "shafts[0].direction: must not be the zero vector" in errors_of(d)


def test_model_round_trips_through_its_keys() -> None:
    """Writing every key of a loaded model back into a dict (by walking the dataclasses, not the loader)
    and loading that gives the same model: a key the build dropped, renamed or converted (e.g. degrees)
    would break the equality."""
    import dataclasses

    from mbs_gearbox.model.keys import METADATA

    def dump(obj):
        out = {}
        for f in dataclasses.fields(obj):
            spec = f.metadata.get(METADATA)
            if spec is None or (spec.used_when and getattr(obj, spec.used_when[0]) != spec.used_when[1]):
                continue
            v = getattr(obj, f.name)
            if dataclasses.is_dataclass(v):
                out[f.name] = dump(v)
            elif spec.keyed_by:
                out[f.name] = {getattr(x, spec.keyed_by): dump(x) for x in v}
            elif f.name in ("interfaces", "node_sets"):
                out[f.name] = dict(v)
            elif isinstance(v, tuple):
                out[f.name] = [dump(x) if dataclasses.is_dataclass(x) else x for x in v]
            else:
                out[f.name] = v
        return out

    for path in MODELS:
        m = load(path)
        assert from_dict(dump(m), m.path, text=m.text, sha256=m.sha256) == m, path.name


@dataclass(frozen=True, kw_only=True)
class _Good:
    """A table."""

    rate: float = model_key(1.0, "Hz", "A rate.", greater_than=0.0)


@dataclass(frozen=True, kw_only=True)
class _IntDefault:
    """A float key with an int default would load as an int."""

    rate: float = model_key(1, "Hz", "A rate.")


@dataclass(frozen=True, kw_only=True)
class _NoForm:
    """A dict has no file form."""

    table: dict = model_key(doc="Free table.")


@dataclass(frozen=True, kw_only=True)
class _Inner:
    """A sub-table with a required key."""

    x: float = model_key(doc="x.")


@dataclass(frozen=True, kw_only=True)
class _Outer:
    """An optional sub-table that cannot be absent."""

    inner: _Inner = model_key(_Inner(x=0.0), doc="Inner.")


def test_key_declarations_that_the_file_cannot_express_are_refused() -> None:
    """A declaration error is a TypeError when the schema view is made, not a loader that misreads files."""
    assert table_of(_Good, "good").field("rate").range_text() == "> 0"
    for cls, match in ((_IntDefault, "must be a float"), (_NoForm, "no model-file form"), (_Outer, "required keys")):
        with pytest.raises(TypeError, match=match):
            table_of(cls)
    with pytest.raises(TypeError, match="needs a doc"):
        model_key(1.0)


# --- rotor, bearing and rack data (issue 17): each bad entry named by its key -------------------


def _linear(d: dict, i: int = 0, **keys) -> dict:
    b = d["bearings"][i]
    for k in ("pitch_diameter", "element_diameter", "element_count", "clearance"):
        b.pop(k, None)
    b.update(type="linear", **keys)
    return d


def test_disk_outside_its_shaft() -> None:
    d = quick()
    d["disks"] = [{"name": "flywheel", "shaft": "input", "axial_position": 0.5, "mass": 2.0,
                   "polar_inertia": 0.01, "diametral_inertia": 0.005}]  # fmt: skip
    text = errors_of(d)
    assert "disks[0]" in text and "must lie on shaft 'input'" in text


def test_disk_without_mass_or_geometry() -> None:
    d = quick()
    d["disks"] = [{"name": "flywheel", "shaft": "input", "axial_position": 0.06, "mass": 2.0}]
    assert "needs both inertias" in errors_of(d)


def test_bearing_stiffness_that_is_not_positive_definite() -> None:
    # kxx kyy = 1e16 < ((kxy + kyx) / 2)^2 = 4e16: the support would push the shaft away.
    d = _linear(quick(), radial_stiffness=1e8, kxy=2e8, kyx=2e8)
    text = errors_of(d)
    assert "bearings[0].kxy: the radial stiffness is not positive definite" in text


def test_bearing_matrix_that_is_not_positive_definite() -> None:
    K = [0.0] * 36
    K[0], K[7], K[14], K[21], K[28] = 1e8, -1e8, 1e8, 1e3, 1e3  # kyy < 0
    d = _linear(quick(), stiffness_matrix=K)
    text = errors_of(d)
    assert "bearings[0].stiffness_matrix: must be positive definite" in text


def test_bearing_matrix_with_a_spin_stiffness() -> None:
    K = [0.0] * 36
    K[0], K[7], K[35] = 1e8, 1e8, 1e3
    assert "row and column 6" in errors_of(_linear(quick(), stiffness_matrix=K))


def test_speed_table_that_does_not_cover_the_runs() -> None:
    # quick start: drive 2000 rpm, run-up 1000-3000 rpm; the table ends at 2500 rpm.
    from mbs_gearbox.parts import derive

    d = _linear(quick(), radial_stiffness=1e8, coefficients={"speed_rpm": [500.0, 2500.0], "kxx": [1e8, 2e8]})
    with pytest.raises(ModelError) as exc:
        derive(from_dict(d, "bad.toml"))
    text = str(exc.value)
    assert "bad.toml" in text and "bearings[0].coefficients.speed_rpm: the table covers 500 to 2500 rpm" in text
    assert "3000 rpm at run-up 'ramp' (to_rpm)" in text


def test_speed_table_lengths_and_order() -> None:
    d = _linear(quick(), radial_stiffness=1e8, coefficients={"speed_rpm": [3000.0, 1000.0], "kxx": [1e8]})
    text = errors_of(d)
    assert "bearings[0].coefficients.kxx: needs one value per speed (2), got 1" in text
    assert "bearings[0].coefficients.speed_rpm: must be ascending" in text


def test_rack_without_bottom_clearance() -> None:
    d = quick()
    d["gear_pairs"][0]["rack"] = {"addendum": 1.25, "dedendum": 1.2}
    assert "gear_pairs[0].rack.dedendum: must exceed the addendum" in errors_of(d)


def test_rack_root_radius_larger_than_the_full_radius() -> None:
    # full radius (1.25 - 1) / (1 - sin 20 deg) = 0.380
    d = quick()
    d["gear_pairs"][0]["rack"] = {"root_radius": 0.45}
    assert "gear_pairs[0].rack.root_radius: must be at most the full radius" in errors_of(d)
