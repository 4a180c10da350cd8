"""Issue 3: a housing imported from an Abaqus model (``housing.kind = 'fe'``) works like the built-in box.

The reference is the box path itself, through a lossless round trip: the quick-start box housing is
meshed, written as an Abaqus model (``flex.abaqus.write_abaqus``: .inp + *MATRIX OUTPUT COORDINATE
files, in m and in mm) and imported again as ``kind = 'fe'``. The same mesh and matrices then have to
give the same reduced body (fixed-interface frequencies, free-free FE frequencies, mounted modes of
``modes --part housing``) and the same bearing forces in the time domain. Physical checks that do not
rely on the box path: the imported mass equals density x mesh volume in both unit systems (a wrong
unit conversion of M is a factor 1000), and frequencies in Hz do not depend on the length unit.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.flex.abaqus import write_abaqus
from mbs_gearbox.flex.checks import compare_frequencies
from mbs_gearbox.flex.mesh import mesh_housing, transform
from mbs_gearbox.model import ModelError, load
from mbs_gearbox.parts.frame import model_frame
from mbs_gearbox.parts.housing import FEHousing, housing_geometry, reduced_housing

ROOT = Path(__file__).resolve().parents[1]
BEARINGS = ("in_front", "in_rear", "out_front", "out_rear")
MOUNTS = ("foot_1", "foot_2", "foot_3", "foot_4")


def _box_text() -> str:
    # coarser than the quick start (C3D4, 40 mm elements, 8 modes) and a short settling, for speed;
    # the quadratic C3D10 path is checked alone in test_c3d10_export_import_is_exact
    text = (ROOT / "models" / "quickstart.toml").read_text()
    return (
        text.replace("modes = 24", "modes = 8")
        .replace("element_size = 0.03", "element_size = 0.04, element_order = 1")
        .replace("settle_time = 0.02", "settle_time = 0.004")
    )


def _fe_text(box: str, sub: str, unit: float, sets: dict[str, str], extra: str = "") -> str:
    fe = (
        f'fe = {{ file = "{sub}/housing.inp", mass_matrix = "{sub}/housing_MASS1.mtx", stiffness_matrix = '
        f'"{sub}/housing_STIF1.mtx", length_unit = {unit!r}, node_sets = {{ '
        + ", ".join(f'{k} = "{v}"' for k, v in sets.items())
        + f" }}{extra} }}\n"
    )
    text = re.sub(r"box = \{.*\}\n", "", box).replace('kind = "box"', 'kind = "fe"')
    return text.replace("\nmounts = [", "\n" + fe + "mounts = [", 1)


SETS = {**{b: f"BORE_{b.upper()}" for b in BEARINGS}, **{m: f"MOUNT_{m.upper()}" for m in MOUNTS}}


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    d = tmp_path_factory.mktemp("fe_import")
    old = os.environ.get("MBS_GEARBOX_CACHE")
    os.environ["MBS_GEARBOX_CACHE"] = str(d / "cache")  # fresh cache: every body below is built here
    try:
        box_text = _box_text()
        (d / "box.toml").write_text(box_text)
        box = load(d / "box.toml")
        frame = model_frame(box)
        geom, centre = housing_geometry(box, frame)
        fe = mesh_housing(geom)
        sets = {SETS[n.split("_", 1)[1]]: v for n, v in fe.node_sets.items()}  # bore_in_front -> BORE_IN_FRONT
        transform(fe, frame.rotation.T, frame.to_gearbox(centre))  # flex frame -> gearbox coordinates
        models = {}
        for sub, unit in (("si", 1.0), ("mm", 1e-3)):
            write_abaqus(fe, d / sub, length_unit=unit, node_sets=sets)
            (d / f"fe_{sub}.toml").write_text(_fe_text(box_text, sub, unit, SETS))
            models[sub] = load(d / f"fe_{sub}.toml")
        transform(fe, frame.rotation, -centre)  # back to the flex frame
        yield {"dir": d, "box": box, "fe": models, "mesh": fe, "geom": geom, "box_text": box_text}
    finally:
        if old is None:
            os.environ.pop("MBS_GEARBOX_CACHE")
        else:
            os.environ["MBS_GEARBOX_CACHE"] = old


def _tet_volume(p: np.ndarray, el: np.ndarray) -> float:
    a, b, c, e = (p[el[:, i]] for i in range(4))
    return float(np.einsum("ij,ij->i", np.cross(b - a, c - a), e - a).sum() / 6.0)


def test_round_trip_gives_the_box_frequencies_in_m_and_mm(case):
    box = case["box"]
    frame = model_frame(box)
    _, c_box, b_box, _ = reduced_housing(box, frame)
    itfs = [i for i in FEHousing.of(case["fe"]["si"], frame).interfaces]
    ff_box = compare_frequencies(case["mesh"], b_box, itfs, n_compare=8).full_hz
    for sub, model in case["fe"].items():
        _, c_fe, b_fe, hit = reduced_housing(model, frame)
        assert not hit
        print(
            f"{sub}: fixed-interface Hz box {np.round(b_box.fixed_interface_hz, 3)}, "
            f"fe {np.round(b_fe.fixed_interface_hz, 3)}"
        )
        # same mesh, same matrices up to the 17 significant digits written (and x L, / L in mm): the
        # eigenvalues agree to round-off; 1e-9 leaves room for the iterative eigensolver
        np.testing.assert_allclose(b_fe.fixed_interface_hz, b_box.fixed_interface_hz, rtol=1e-9)
        np.testing.assert_allclose(c_fe, c_box, atol=1e-12)
        assert sorted(b_fe.interfaces) == sorted(b_box.interfaces)
        fe = FEHousing.of(model, frame).load()
        ff = compare_frequencies(fe, b_fe, itfs, n_compare=8).full_hz
        print(f"{sub}: free-free FE Hz box {np.round(ff_box, 3)}, fe {np.round(ff, 3)}")
        np.testing.assert_allclose(ff, ff_box, rtol=1e-9)
        # mass: density x volume of the (straight-sided C3D4) mesh, in both unit systems; 1e-9 for the
        # sums over ~3000 elements in another order
        rho = box.material(box.housing.material).density
        volume = _tet_volume(fe.positions, fe.elements)
        assert b_fe.total_mass == pytest.approx(rho * volume, rel=1e-9)

        # the outer skin: about the box path's radiating area (the feet contact faces count here,
        # faces that look at another foot do not), every triangle outward
        def area(m):
            p = m.positions[m.radiating_trigs]
            return 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()

        assert area(fe) == pytest.approx(area(case["mesh"]), rel=0.02)
        tri = fe.positions[fe.radiating_trigs]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        outward = np.einsum("ij,ij->i", n, tri.mean(1) - fe.positions.mean(0)) > 0
        assert outward.mean() > 0.9  # a convex-ish box: nearly all outer normals point away from its centre
        # measurement points snapped to outer-surface nodes, as for the box
        assert set(b_fe.points) == {"top_centre", "side_centre"}


def test_c3d10_export_import_is_exact(case, tmp_path):
    """Quadratic tetrahedra: the written C3D10 model reads back with the same nodes, matrices and node
    sets, and the boundary split into 4 triangles per face gives the interface weights (surface areas) of
    Exudyn's own NGsolve import, so the HCB reduction sees the same input."""
    from dataclasses import replace

    from mbs_gearbox.flex.mesh import import_abaqus_inp

    fe2 = mesh_housing(replace(case["geom"], mesh_order=2))
    assert fe2.elements.shape[1] == 10
    p = fe2.positions
    mids = ((0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3))
    # C3D10 node order: mid nodes 5..10 on the edges 1-2, 2-3, 3-1, 1-4, 2-4, 3-4 (straight interior edges)
    d = [
        np.median(
            np.linalg.norm(p[fe2.elements[:, 4 + k]] - 0.5 * (p[fe2.elements[:, i]] + p[fe2.elements[:, j]]), axis=1)
        )
        for k, (i, j) in enumerate(mids)
    ]
    assert max(d) < 1e-12
    assert _tet_volume(p, fe2.elements) > 0 and np.all(
        np.einsum(
            "ij,ij->i",
            np.cross(p[fe2.elements[:, 1]] - p[fe2.elements[:, 0]], p[fe2.elements[:, 2]] - p[fe2.elements[:, 0]]),
            p[fe2.elements[:, 3]] - p[fe2.elements[:, 0]],
        )
        > 0
    )
    files = write_abaqus(fe2, tmp_path, length_unit=1e-3)
    back = import_abaqus_inp(
        files["inp"], list(fe2.node_sets), files["mass_matrix"], files["stiffness_matrix"], length_unit=1e-3
    )
    np.testing.assert_allclose(back.positions, p, rtol=0, atol=1e-15)
    for get in ("GetMassMatrix", "GetStiffnessMatrix"):
        a, b = getattr(fe2.fem, get)(), getattr(back.fem, get)()
        assert abs(a - b).max() <= 1e-14 * abs(a).max()
    for name, nodes in fe2.node_sets.items():
        np.testing.assert_array_equal(back.node_sets[name], nodes)
        np.testing.assert_allclose(
            back.fem.GetNodeWeightsFromSurfaceAreas(nodes), fe2.fem.GetNodeWeightsFromSurfaceAreas(nodes), rtol=1e-12
        )


def test_cache_is_keyed_by_file_contents(case, tmp_path):
    model = case["fe"]["mm"]
    frame = model_frame(model)
    reduced_housing(model, frame)
    assert reduced_housing(model, frame)[3], "second reduction of the same files must be a cache hit"
    # same file names, one changed byte of content (a comment line) -> a new entry
    d = case["dir"]
    inp = d / "mm" / "housing.inp"
    text = inp.read_text()
    try:
        inp.write_text(text + "** edited\n")
        assert not reduced_housing(model, frame)[3]
    finally:
        inp.write_text(text)


def test_time_domain_bearing_forces_match_the_box(case):
    from mbs_gearbox.record import read_mcap
    from mbs_gearbox.simulate.operating_point import run_operating_point

    d = case["dir"]
    runs = {}
    for name, model in (("box", case["box"]), ("fe", case["fe"]["mm"])):
        res = run_operating_point(model, duration=0.004, output=d / f"{name}.mcap", progress=False)
        runs[name] = read_mcap(res.output)
    for b in BEARINGS:
        fb = runs["box"][f"/bearing/{b}/force"].values
        ff = runs["fe"][f"/bearing/{b}/force"].values
        swing = np.abs(fb - fb.mean(0)).max()
        err = np.abs(ff - fb).max()
        print(f"bearing {b}: max |F_fe - F_box| = {err:.3g} N, max |F| {np.abs(fb).max():.1f} N, swing {swing:.1f} N")
        # the same reduced dynamics up to round-off (mode signs may differ between eigensolver runs);
        # Newton tolerance and round-off stay far below 1e-6 of the force swing
        assert err <= 1e-6 * swing
    for m in MOUNTS:
        np.testing.assert_allclose(
            runs["fe"][f"/mount/{m}/force"].values,
            runs["box"][f"/mount/{m}/force"].values,
            atol=1e-6 * np.abs(runs["box"][f"/mount/{m}/force"].values).max(),
        )


def test_modes_part_housing_of_an_imported_housing(case, tmp_path):
    from mbs_gearbox.part_modes import part_modes_report

    r_box = part_modes_report(case["box"], "housing", n_compare=6)
    r_fe = part_modes_report(case["fe"]["mm"], "housing", n_compare=6, output_dir=tmp_path)
    print(r_fe.describe())
    assert {Path(f).name for f in r_fe.files} == {"housing_mode_shapes.png", "housing_modes.json"}
    assert r_fe.condition.startswith("mounted")
    np.testing.assert_allclose(r_fe.full_hz, r_box.full_hz, rtol=1e-9)
    np.testing.assert_allclose(r_fe.reduced_hz, r_box.reduced_hz, rtol=1e-9)
    assert np.all(np.diag(r_fe.mac) > 0.9)


def _write(case, tmp_path: Path, sets: dict[str, str], extra: str = "", sub: str = "mm", unit: float = 1e-3) -> Path:
    """A variant model in ``tmp_path`` whose FE files are links to the module's files (load it with
    :func:`_load`: the links point outside the model's folder, which the path rule refuses unless allowed)."""
    for s in ("si", "mm"):
        link = tmp_path / s
        if not link.exists():
            link.symlink_to(case["dir"] / s)
    p = tmp_path / "bad.toml"
    p.write_text(_fe_text(case["box_text"], sub, unit, sets, extra))
    return p


def _load(case, p: Path):
    return load(p, allowed_paths=(str(case["dir"]),))


def test_missing_file_names_key_and_file(case, tmp_path):
    p = _write(case, tmp_path, SETS)
    p.write_text(p.read_text().replace("mm/housing_MASS1.mtx", "mm/nowhere.mtx"))
    model = _load(case, p)
    with pytest.raises(ModelError) as e:
        reduced_housing(model, model_frame(model))
    msg = str(e.value)
    assert "bad.toml" in msg and "housing.fe.mass_matrix" in msg and "nowhere.mtx" in msg


def test_missing_node_set_lists_the_sets_of_the_file(case, tmp_path):
    sets = {k: v for k, v in SETS.items() if k != "in_rear"}
    model = _load(case, _write(case, tmp_path, sets))
    with pytest.raises(ModelError) as e:
        reduced_housing(model, model_frame(model))
    msg = str(e.value)
    assert "bad.toml" in msg and "housing.fe.node_sets" in msg and "'in_rear'" in msg
    assert "BORE_IN_REAR" in msg and "MOUNT_FOOT_1" in msg  # the available set names
    # a set name the file does not have
    model = _load(case, _write(case, tmp_path, {**SETS, "in_rear": "BORE_X"}))
    with pytest.raises(ModelError, match=r"housing.fe.node_sets.in_rear: node set 'BORE_X' is not in housing.inp"):
        reduced_housing(model, model_frame(model))


def test_node_set_far_from_its_bearing_and_wrong_unit(case, tmp_path):
    swapped = {**SETS, "in_front": SETS["out_front"], "out_front": SETS["in_front"]}
    model = _load(case, _write(case, tmp_path, swapped))
    with pytest.raises(ModelError) as e:
        reduced_housing(model, model_frame(model))
    msg = str(e.value)
    # the two bores are 0.095 m apart (the centre distance)
    assert "housing.fe.node_sets.in_front" in msg and "housing.fe.node_sets.out_front" in msg
    assert re.search(r"lies 0\.09\d* m from its bearing centre", msg) and "position_tolerance" in msg
    # the mm files read as metres put every set 1000x too far out
    model = _load(case, _write(case, tmp_path, SETS, unit=1.0))
    with pytest.raises(ModelError, match="length_unit"):
        reduced_housing(model, model_frame(model))


def test_empty_node_set(case, tmp_path):
    inp = tmp_path / "mm_empty" / "housing.inp"
    inp.parent.mkdir()
    inp.write_text((case["dir"] / "mm" / "housing.inp").read_text() + "*Nset, nset=EMPTY\n")
    for f in ("housing_MASS1.mtx", "housing_STIF1.mtx"):
        (inp.parent / f).symlink_to(case["dir"] / "mm" / f)
    model = _load(case, _write(case, tmp_path, {**SETS, "foot_2": "EMPTY"}, sub="mm_empty"))
    with pytest.raises(ModelError, match=r"housing.fe.node_sets.foot_2: node set 'EMPTY' of housing.inp has no nodes"):
        reduced_housing(model, model_frame(model))


def test_loader_checks_of_housing_fe(case, tmp_path):
    p = _write(case, tmp_path, {**SETS, "in_middle": "BORE_IN_FRONT"})
    with pytest.raises(ModelError, match=r"housing.fe.node_sets.in_middle: no bearing in the housing or mount"):
        load(p)
    p.write_text(
        p.read_text().replace('in_middle = "BORE_IN_FRONT", ', "").replace('mass_matrix = "mm/housing_MASS1.mtx", ', "")
    )
    with pytest.raises(ModelError, match=r"housing.fe.mass_matrix: missing required key"):
        load(p)
    p = _write(case, tmp_path, {**SETS, "in_rear": SETS["in_front"]})
    with pytest.raises(ModelError, match=r"node set 'BORE_IN_FRONT' is also the set of 'in_front'"):
        load(p)


def test_transform_turns_nodes_and_matrices(case, tmp_path):
    """A model whose shafts are not along z is imported turned (x' = R x + t, M' = T M T^T): the
    natural frequencies are invariant, and a rigid translation along x becomes one along R e_x."""
    from scipy.sparse.linalg import eigsh

    from mbs_gearbox.flex.mesh import import_abaqus_inp
    from mbs_gearbox.parts.frame import rotation_to_z

    d = case["dir"] / "si"
    args = (d / "housing.inp", ["BORE_IN_FRONT"], d / "housing_MASS1.mtx", d / "housing_STIF1.mtx")
    a, b = import_abaqus_inp(*args), import_abaqus_inp(*args)
    r = rotation_to_z(np.array([1.0, 2.0, 2.0]) / 3.0)  # not a coordinate permutation
    transform(b, r, (0.1, -0.2, 0.3))
    np.testing.assert_allclose(b.positions, a.positions @ r.T + (0.1, -0.2, 0.3), atol=1e-15)

    def hz(m):
        w2 = eigsh(m.fem.GetStiffnessMatrix(), k=10, M=m.fem.GetMassMatrix(), sigma=-1e5, which="LM")[0]
        return np.sqrt(np.abs(np.sort(w2)[6:])) / (2 * np.pi)

    np.testing.assert_allclose(hz(b), hz(a), rtol=1e-8)  # iterative eigensolver on equal spectra
    u = np.tile(r @ [1.0, 0.0, 0.0], b.n_nodes)
    assert u @ b.fem.GetMassMatrix() @ u == pytest.approx(a.fem.GetMassMatrix()[0::3, 0::3].sum(), rel=1e-12)
    assert np.abs(b.fem.GetStiffnessMatrix() @ u).max() < 1e-6 * abs(b.fem.GetStiffnessMatrix()).max()
