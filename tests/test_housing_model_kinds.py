"""Issue 23 through the model file: a housing from a STEP file, from ANSYS files and as a two-part shell.

The models are ``tests/data/housings/*.toml``: the quick-start gearbox with a coarse housing (40 mm linear
tetrahedra, 8 fixed-interface modes). ``box.toml`` holds the built-in box; ``scripts/write_fe_models.py
--model box.toml`` writes that box, as the simulation meshes it, as Abaqus and ANSYS files (the same mesh)
and its solid as a STEP file, which ``abaqus.toml``, ``ansys.toml`` and ``step.toml`` read; ``shell.toml``
splits the box's walls at the shaft plane into two halves on a bolted flange.

References
- STEP: the built-in box itself. The STEP path finds the bores from the bearing stations and meshes the
  solid again, so the two meshes differ (717 and 720 nodes): the mounted frequencies agree to the
  difference of two such meshes, measured 0.04 to 0.44 % on the first four modes (0.5 % allowed). A bore or a
  foot taken at the wrong face, or the file placed or scaled wrongly, moves them by percents (a foot pad's
  side walls clamped with its face: +2 % on mode 2, tests/test_housing_step_import.py).
- ANSYS: the Abaqus files of the same mesh (written by the same script, the ANSYS matrices in a shuffled
  equation order): the same reduced body to the solver's precision.
- Shell: its outer skin (the ERP surface recorded in the MCAP) against the skin of the single-piece casting
  of the same outer shape, meshed as one solid without mating faces: the same area to the difference of
  two meshes; the mating faces (2 x 0.02 m^2 against a skin of 0.16 m^2) must not count.
"""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.model import ModelError, load
from mbs_gearbox.part_modes import part_modes_report
from mbs_gearbox.parts.frame import model_frame
from mbs_gearbox.parts.housing import housing_source, reduced_housing

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "housings"


def _script():
    spec = importlib.util.spec_from_file_location("write_fe_models", ROOT / "scripts" / "write_fe_models.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """The model files and the files they read, in a temporary directory with a fresh cache of reduced bodies."""
    d = tmp_path_factory.mktemp("housings")
    for p in DATA.glob("*.toml"):
        shutil.copy(p, d / p.name)
    _script().write_model_housing(d / "box.toml", d)
    old = os.environ.get("MBS_GEARBOX_CACHE")
    os.environ["MBS_GEARBOX_CACHE"] = str(d / "cache")
    try:
        yield d
    finally:
        if old is None:
            os.environ.pop("MBS_GEARBOX_CACHE")
        else:
            os.environ["MBS_GEARBOX_CACHE"] = old


@pytest.fixture(scope="module")
def box_modes(files):
    return part_modes_report(load(files / "box.toml"), "housing", n_compare=6)


def _area(p: np.ndarray, trigs: np.ndarray) -> float:
    q = p[trigs]
    return 0.5 * float(np.linalg.norm(np.cross(q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]), axis=1).sum())


def test_step_housing_gives_the_box_frequencies(files, box_modes, tmp_path):
    """``modes --part housing`` of the STEP model against the box model: the first four mounted modes of the
    full FE model and of the reduced body within 0.5 %, the interfaces at the same places of the gearbox,
    the same mass, and the mode-shape figure drawn on the outer skin. Catches a bore or mount on the wrong
    face, the file placed with the wrong sign or scaled by its unit, feet selected by disc and by face
    name that differ from the box's pads."""
    step_model = load(files / "step.toml")
    frame = model_frame(step_model)
    src = housing_source(step_model, frame)
    report = src.geometry.inspect()
    print(report.text())
    # found from the bearing stations alone: the faces the box named bore_<bearing>
    assert [b.cad_names for b in report.bores] == [(f"bore_{b.name}",) for b in step_model.bearings]
    r = part_modes_report(step_model, "housing", n_compare=6, output_dir=tmp_path)
    print(box_modes.describe(), "\n", r.describe())
    full = r.full_hz / box_modes.full_hz - 1
    reduced = r.reduced_hz / box_modes.reduced_hz - 1
    print("STEP / box - 1 [%]: full FE", np.round(100 * full, 3), "reduced", np.round(100 * reduced, 3))
    assert np.abs(full[:4]).max() < 0.005 and np.abs(reduced[:4]).max() < 0.005
    assert {Path(f).name for f in r.files} == {"housing_mode_shapes.png", "housing_modes.json"}
    assert (tmp_path / "housing_mode_shapes.png").stat().st_size > 10_000

    box_model = load(files / "box.toml")
    _, c_box, b_box, _ = reduced_housing(box_model, model_frame(box_model))
    _, c_step, b_step, _ = reduced_housing(step_model, frame)
    for name, itf in b_box.interfaces.items():  # bearing centres and the feet's contact-face centres
        np.testing.assert_allclose(b_step.interfaces[name].centre + c_step, itf.centre + c_box, atol=1e-9)
    # the same solid: the mass to the faceting of the bores, the same outline in gearbox coordinates
    assert b_step.total_mass == pytest.approx(b_box.total_mass, rel=2e-3)
    for b, c in ((b_box, c_box), (b_step, c_step)):
        print("outline", np.round(b.positions.min(0) + c, 6), np.round(b.positions.max(0) + c, 6))
    np.testing.assert_allclose(b_step.positions.min(0) + c_step, b_box.positions.min(0) + c_box, atol=1e-9)
    np.testing.assert_allclose(b_step.positions.max(0) + c_step, b_box.positions.max(0) + c_box, atol=1e-9)
    # the radiating surface: the box's outer faces plus the four foot contact faces (there mount faces)
    foot = 0.25 * 0.12
    box_area, step_area = _area(b_box.positions, b_box.surface_trigs), _area(b_step.positions, b_step.surface_trigs)
    assert step_area == pytest.approx(box_area + 4 * foot**2, rel=0.02)


def test_step_housing_is_cached_by_the_file_contents(files):
    """A second reduction of the STEP model is a cache hit; the same file with one comment line more is a miss
    (the key holds the file's bytes, not its name)."""
    step = files / "step.toml"
    model = load(step)
    frame = model_frame(model)
    assert reduced_housing(model, frame)[3]  # built by the test above, or now
    assert reduced_housing(model, frame)[3]
    path = files / "housing.step"
    text = path.read_text()
    try:
        path.write_text(text.replace("ENDSEC;", "/* edited */\nENDSEC;", 1))
        assert not reduced_housing(model, frame)[3]
    finally:
        path.write_text(text)


def test_ansys_housing_gives_the_abaqus_housing(files):
    """The ANSYS files of the box mesh (shuffled equations, DOF mapping) against its Abaqus files: the same
    fixed-interface frequencies and mounted part modes to the solver's precision (1e-9). Catches a DOF
    mapping applied the wrong way, a component read as another's, a unit conversion of one format only."""
    models = {fmt: load(files / f"{fmt}.toml") for fmt in ("abaqus", "ansys")}
    bodies = {fmt: reduced_housing(m, model_frame(m))[2] for fmt, m in models.items()}
    print({fmt: np.round(b.fixed_interface_hz, 3) for fmt, b in bodies.items()})
    np.testing.assert_allclose(bodies["ansys"].fixed_interface_hz, bodies["abaqus"].fixed_interface_hz, rtol=1e-9)
    assert bodies["ansys"].total_mass == pytest.approx(bodies["abaqus"].total_mass, rel=1e-12)
    r = {fmt: part_modes_report(m, "housing", n_compare=6) for fmt, m in models.items()}
    np.testing.assert_allclose(r["ansys"].full_hz, r["abaqus"].full_hz, rtol=1e-9)
    np.testing.assert_allclose(r["ansys"].reduced_hz, r["abaqus"].reduced_hz, rtol=1e-9)


def test_shell_housing_runs_and_records_its_outer_skin(files, tmp_path):
    """The two-part shell model: ``modes --part housing`` (the reduced body against its full FE model below 0.4 x
    the highest fixed-interface mode, where a Craig-Bampton basis is converged: within 1 %, MAC > 0.95, as for
    the box), a short operating point (3 ms recorded) whose MCAP carries the ERP surface: the shell's outer skin,
    with the area of the skin of the single-piece casting of the same outer shape within 2 %, no face on the
    mating plane and finite nonzero face normal velocities. Catches the mating faces counted as radiating (+1/4
    of the area), a half without its skin, a body without its surface maps, the split or bolts off the model."""
    from mbs_gearbox.flex.shell import mesh_single_piece
    from mbs_gearbox.record import Run
    from mbs_gearbox.simulate.operating_point import run_operating_point

    model = load(files / "shell.toml")
    geom = housing_source(model, model_frame(model)).geometry
    assert geom.split_axis == 1 and len(geom.bolts) == 12 and geom.joint.kind == "spring"
    r = part_modes_report(model, "housing", n_compare=4, output_dir=tmp_path)
    print(r.describe())
    band = r.full_hz < 0.4 * r.cutoff_hz
    assert r.condition.startswith("mounted") and band.sum() >= 2
    assert np.abs(r.relative_error[band]).max() < 0.01 and np.diag(r.mac)[band].min() > 0.95
    assert (tmp_path / "housing_mode_shapes.png").stat().st_size > 10_000

    res = run_operating_point(model, duration=0.003, output=tmp_path / "shell.mcap", progress=False)
    print(res.describe())
    run = Run(res.output)
    surface = run.surface
    single = mesh_single_piece(geom)
    area = _area(single.positions, single.radiating_trigs)
    print(f"ERP surface {surface.total_area:.5f} m^2, single piece skin {area:.5f} m^2, {len(surface.faces)} faces")
    assert surface.total_area == pytest.approx(area, rel=0.02)
    y = surface.nodes[surface.faces][:, :, 1]  # gearbox frame: the split plane is y = 0
    assert not np.any(np.all(np.abs(y) < 1e-9, axis=1)), "no ERP face on the mating plane"
    _, x = run.surface_velocity_inputs()
    vn = x @ surface.face_matrix.T
    assert np.all(np.isfinite(vn)) and np.abs(vn).max() > 0


def _variant(files: Path, name: str, source: str, edits: dict[str, str]) -> Path:
    text = (files / source).read_text()
    for old, new in edits.items():
        assert old in text, old
        text = text.replace(old, new)
    path = files / name
    path.write_text(text)
    return path


def _reduce_error(path: Path) -> str:
    model = load(path)
    with pytest.raises(ModelError) as e:
        reduced_housing(model, model_frame(model))
    print(e.value)
    return str(e.value)


def test_step_file_that_does_not_open_is_not_a_solid_or_has_other_units(files):
    """Each error names the model file, the key housing.step.file (or length_unit's effect) and the STEP file."""
    import netgen.occ as occ

    (files / "notes.step").write_text("this is not STEP\n")
    msg = _reduce_error(_variant(files, "bad_step.toml", "step.toml", {'"housing.step"': '"notes.step"'}))
    assert "bad_step.toml" in msg and re.search(r"housing.step.file: '.*notes.step': does not open as a STEP", msg)
    occ.Box(occ.Pnt(0, 0, 0), occ.Pnt(0.1, 0.1, 0.1)).shells[0].WriteStep(str(files / "open.step"))
    msg = _reduce_error(_variant(files, "open_step.toml", "step.toml", {'"housing.step"': '"open.step"'}))
    assert re.search(r"housing.step.file: '.*open.step': holds no solid \(1 shells, 6 faces\)", msg)
    msg = _reduce_error(
        _variant(files, "metres.toml", "step.toml", {"element_order = 1": "element_order = 1\nlength_unit = 1.0"})
    )
    # read as metres, the box is 1000 x too large: no bore where the bearings are
    assert "metres.toml" in msg and "housing.step.file: bores.in_front: no cylindrical bore" in msg
    assert "housing.step declares 0.001 m per unit, read with length_unit = 1 m" in msg


def test_ansys_model_with_a_missing_matrix(files):
    msg = _reduce_error(_variant(files, "no_mass.toml", "ansys.toml", {"ansys/housing_MASS.mmf": "ansys/gone.mmf"}))
    assert "no_mass.toml" in msg and re.search(r"housing.fe.mass_matrix: file '.*ansys/gone.mmf' does not exist", msg)
    with pytest.raises(ModelError, match=r"housing.fe.file: is not a file of format = 'ansys'"):
        load(_variant(files, "mixed.toml", "ansys.toml", {'format = "ansys", ': 'format = "ansys", file = "a.inp", '}))
    with pytest.raises(ModelError, match=r"housing.fe.dof_mapping: format = 'ansys' needs this file"):
        load(_variant(files, "nomap.toml", "ansys.toml", {'dof_mapping = "ansys/housing_dof_mapping.txt", ': ""}))


def test_bolt_hole_that_misses_the_flange(files):
    """A listed bolt inside the wall: the error names the model file, the bolt's key and the allowed range, in
    coordinates about the box centre; the loader checks of the shell keys name theirs."""
    listed = '''bolts = [
  { name = "b1", position = [0.030, 0.0, 0.0], hole_diameter = 0.008 },
  { name = "b2", position = [-0.075, 0.0, 0.060], hole_diameter = 0.008 },
]
joint = "spring"'''
    path = _variant(
        files,
        "bolts.toml",
        "shell.toml",
        {"bolt_pitch = 0.080": "", "bolt_hole_diameter = 0.008\n": "", 'joint = "spring"': listed},
    )
    path.write_text(re.sub(r"bolt_clamp_diameter = .*\n", "", path.read_text()))
    model = load(path)
    with pytest.raises(ModelError) as e:
        housing_source(model, model_frame(model))
    msg = str(e.value)
    print(msg)
    # b1 at z = 0 lies in the front wall (z from 0 to 8 mm); b2 is fine (x = -0.075: in the flange, 10 mm out)
    assert "bolts.toml" in msg and "housing.shell.bolts[0].position: the bolt hole (diameter 0.008 m)" in msg
    assert "misses the flange" in msg and "coordinates about the box centre [0.0475, 0.0, 0.06] m, gearbox axes" in msg
    assert "bolts[1]" not in msg
    bolt = '{ name = "b", position = [0.0, 0.0, 0.0], hole_diameter = 0.008 }'
    both = _variant(files, "both.toml", "shell.toml", {"bolt_pitch = 0.080": f"bolt_pitch = 0.08\nbolts = [{bolt}]"})
    with pytest.raises(ModelError, match=r"housing.shell.bolts: list the bolts .* or give bolt_pitch > 0, not both"):
        load(both)
    soft = _variant(files, "soft.toml", "shell.toml", {"joint_shear_stiffness = 1e8": ""})
    with pytest.raises(ModelError, match=r"housing.shell.joint_shear_stiffness: joint = 'spring' needs the stiffness"):
        load(soft)
    box = re.search(r"box = \{.*\}\n", (files / "shell.toml").read_text()).group(0)
    with pytest.raises(ModelError, match=r"housing.box: kind = 'shell' needs \[housing.box\] with origin, size and"):
        load(_variant(files, "no_walls.toml", "shell.toml", {box: ""}))
    high = _variant(files, "high.toml", "shell.toml", {"split_position = 0.0 ": "split_position = 0.06 "})
    with pytest.raises(
        ModelError, match=r"housing.shell.split_position: .* between -0.051 and 0.051 m along y, got 0.06"
    ):
        load(high)


def test_step_mount_selections_are_checked_on_load(files):
    foot_4 = '[housing.step.mounts.foot_4]\nfaces = ["mount_foot_4"]'
    three = _variant(files, "three_feet.toml", "step.toml", {foot_4: "[housing.step.mounts.foot_9]\nradius = 0.02"})
    with pytest.raises(ModelError) as e:
        load(three)
    msg = str(e.value)
    print(msg)
    assert "housing.step.mounts.foot_9: no mount named 'foot_9'" in msg
    assert "housing.step.mounts: every mount needs its surface" in msg and "'foot_4'" in msg
    both = _variant(
        files, "both_sel.toml", "step.toml", {'faces = ["mount_foot_3"]': 'faces = ["mount_foot_3"]\nradius = 0.02'}
    )
    with pytest.raises(
        ModelError, match=r"housing.step.mounts.foot_3: give faces .* or a radius > 0 about the position, not both"
    ):
        load(both)
    ints = _variant(files, "ints.toml", "step.toml", {'faces = ["mount_foot_3"]': "face_indices = [3.5]"})
    with pytest.raises(ModelError, match=r"housing.step.mounts.foot_3.face_indices\[0\]: must be an integer"):
        load(ints)


def test_shell_on_a_base_flange(files):
    """foundation = 'flange': a base flange round the floor and a round spot face (half the flange width across)
    under each mount, whose contact face is the mount position; a mount inside the footprint misses the flange,
    an error naming the mount's key. Catches the flange or the pads not reaching the geometry, a key mapped to
    the wrong table."""
    feet = re.search(r"mounts = \[\n(.*\n)*?\]\n", (files / "shell.toml").read_text()).group(0)
    ring = """mounts = [
  { name = "foot_1", position = [-0.075, -0.070, 0.025] },
  { name = "foot_2", position = [0.170, -0.070, 0.025] },
  { name = "foot_3", position = [-0.075, -0.070, 0.095] },
  { name = "foot_4", position = [0.170, -0.070, 0.095] },
]
"""
    base = 'joint = "spring"\nfoundation = "flange"\nbase_flange_width = 0.020\nbase_flange_thickness = 0.008'
    path = _variant(files, "flange.toml", "shell.toml", {feet: ring, 'joint = "spring"': base})
    model = load(path)
    geom = housing_source(model, model_frame(model)).geometry
    assert geom.base_flange == (0.02, 0.008)
    assert [(m.kind, m.size) for m in geom.mounts] == [("bolt", 0.01)] * 4
    inside = _variant(files, "inside.toml", "flange.toml", {"[-0.075, -0.070, 0.025]": "[0.0, -0.070, 0.025]"})
    model = load(inside)
    with pytest.raises(ModelError, match=r"housing.mounts\[0\].position: the mount pad .* misses the base flange"):
        housing_source(model, model_frame(model))
    with pytest.raises(ModelError, match=r"housing.shell.base_flange_thickness: foundation = 'flange' needs it"):
        load(_variant(files, "thin.toml", "flange.toml", {"base_flange_thickness = 0.008": ""}))
