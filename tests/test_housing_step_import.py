"""A housing from a STEP file (``housing.kind = 'step'``, :mod:`mbs_gearbox.flex.step`).

The reference is the built-in box: its OCC solid is written to STEP by the project (``write_step``, in mm
as the file declares) and read back through the STEP path, which finds the bores from the geometry alone
(the bearing centres and shaft axes; the file's face names are not used for them) and meshes the solid
again with its own mesh (other element sizes at the bores). The two independent meshes must give the same
mounted natural frequencies to their discretisation error: the walls are 1.5 elements thick with quadratic
tetrahedra, where the two meshes agree to ~0.3 % (0.5 % allowed) over the first 20 modes.
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from mbs_gearbox.flex.build import reduce_step
from mbs_gearbox.flex.checks import clamped_modes, compare_frequencies
from mbs_gearbox.flex.errors import InputError
from mbs_gearbox.flex.geometry import Bore, HousingGeometry, Material, MeasurementPoint, Mount
from mbs_gearbox.flex.mesh import housing_shape, mesh_housing
from mbs_gearbox.flex.selection import FaceSelector
from mbs_gearbox.flex.step import BoreSpec, StepHousing, declared_length_unit, write_step

STEEL = Material(2.1e11, 0.3, 7850.0)
LX, LY, LZ, T, H = 0.20, 0.15, 0.13, 0.012, 0.03


def box(order: int = 2, h: float = H) -> HousingGeometry:
    bores = [
        Bore(lab, (x, -(LY / 2 - T / 2), 0.0), (0, -1.0, 0), 0.04, 0.06, 0.03)
        for x, lab in ((-0.045, "a"), (0.045, "b"))
    ]
    feet = [
        Mount(f"f{i}", (sx * (LX / 2 - 0.03), sy * (LY / 2 - 0.03), -LZ / 2 - 0.01), "foot", 0.04)
        for i, (sx, sy) in enumerate(((-1, -1), (1, -1), (-1, 1), (1, 1)))
    ]
    points = (MeasurementPoint("top", (0.01, 0.0, LZ / 2)),)
    return HousingGeometry(
        (LX, LY, LZ), T, STEEL, tuple(bores), tuple(feet), points=points, max_element_size=h, mesh_order=order
    )


def step_housing(geom: HousingGeometry, path: Path, **kw) -> StepHousing:
    """Bores from the bearing stations only; feet f0, f1 by the CAD face names, f2, f3 by a disc on their plane."""
    bores = tuple(BoreSpec(b.name, b.centre, b.axis) for b in geom.bores)
    m = geom.mounts
    mounts = tuple(FaceSelector(x.name, faces=(x.face_name,)) for x in m[:2]) + tuple(
        FaceSelector(x.name, point=x.position, normal=(0, 0, -1), radius=0.03) for x in m[2:]
    )
    side = FaceSelector("side", point=(0.0, LY / 2, 0.0), radius=0.03)
    kw = {"element_size": geom.element_size, "mesh_order": geom.mesh_order} | kw
    return StepHousing(str(path), geom.material, bores, mounts, points=geom.points + (side,), **kw)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("step")
    geom = box()
    return {"dir": d, "geom": geom, "step": write_step(housing_shape(geom), d / "box.step")}


def mounted_modes(fe, n: int = 20) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (Hz) and mode shapes of the full FE model with every mount node held (RBE2 mounts clamped)."""
    return clamped_modes(fe, [k for k in fe.node_sets if k.startswith("mount_")], n)


def interpolate(fe, shapes: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Displacements (3 p, m) at ``points`` by the quadratic (C3D10) shape functions of the element of
    ``fe`` that holds each point (the most-inside of the 12 nearest by centroid)."""
    p, el = fe.positions, fe.elements
    _, cand = cKDTree(p[el[:, :4]].mean(1)).query(points, k=12)
    best, score, which = np.zeros((len(points), 4)), np.full(len(points), -np.inf), np.zeros(len(points), int)
    for j in range(cand.shape[1]):
        e = el[cand[:, j]]
        x0 = p[e[:, 0]]
        lam = np.linalg.solve(np.stack([p[e[:, i]] - x0 for i in (1, 2, 3)], axis=2), (points - x0)[:, :, None])[..., 0]
        bary = np.c_[1 - lam.sum(1), lam]
        better = bary.min(1) > score
        best[better], score[better], which[better] = bary[better], bary.min(1)[better], cand[better, j]
    L = best
    n = np.c_[L * (2 * L - 1), 4 * L[:, [0, 1, 0, 0, 1, 2]] * L[:, [1, 2, 2, 3, 3, 3]]]  # C3D10 edge order
    u = shapes.reshape(fe.n_nodes, 3, -1)[el[which]]
    return np.einsum("pk,pkcm->pcm", n, u).reshape(3 * len(points), -1)


def subspace_mac(a: np.ndarray, b: np.ndarray, hz: np.ndarray, close: float = 0.015) -> np.ndarray:
    """MAC of each reference shape a_i with the shapes b_j of modes within ``close`` of f_i (their span):
    |P a_i|^2 / |a_i|^2. A single mode gives the plain MAC; a near-degenerate pair (here 5376/5426 Hz)
    may turn within its span from one mesh to the other, which the pair's span does not."""
    out = []
    for i, f in enumerate(hz):
        group = b[:, np.abs(hz / f - 1) <= close]
        proj = group @ np.linalg.lstsq(group, a[:, i], rcond=None)[0]
        out.append(proj @ proj / (a[:, i] @ a[:, i]))
    return np.array(out)


def test_step_of_the_box_gives_the_box_frequencies(files):
    """Mounted frequencies of the box read back from STEP vs the built-in box: 20 modes within 0.5 %,
    MAC > 0.95 on 600 points. Catches a wrong bore or mount face (a bore face missing from the interface,
    a foot pad's side walls clamped with its face: +2 % on mode 2 when tried), a scale error of the STEP
    read (all frequencies x 1000^-1), a lost face. The bores are found from the bearing stations only;
    the report shows that the faces taken are those the box named bore_a and bore_b."""
    geom = files["geom"]
    sh = step_housing(geom, files["step"])
    report = sh.inspect()
    print(report.text())
    assert [b.cad_names for b in report.bores] == [("bore_a",), ("bore_b",)]
    for b in report.bores:
        assert b.radius == pytest.approx(0.02, rel=1e-6) and b.axis_distance < 1e-9 and b.angle_deg < 1e-6
        assert b.extent == pytest.approx((-0.015, 0.015), abs=1e-9)  # the boss length about the bearing centre
    assert report.bore_element_size == pytest.approx(2 * np.pi * 0.02 / 12) and report.element_size == H
    # mean wall 2 V / A: for the bare closed box (closed form) 11.95 mm for its 12 mm walls (the inner skin is
    # smaller than the outer one); pads and bosses barely change it
    inner = (LX - 2 * T, LY - 2 * T, LZ - 2 * T)
    volume = LX * LY * LZ - np.prod(inner)
    area = 2 * (LX * LY + LX * LZ + LY * LZ) + 2 * (inner[0] * inner[1] + inner[0] * inner[2] + inner[1] * inner[2])
    assert report.wall_thickness == pytest.approx(2 * volume / area, rel=0.01)
    fe_step = sh.load()
    fe_box = mesh_housing(geom)
    hz_box, u_box = mounted_modes(fe_box)
    hz_step, u_step = mounted_modes(fe_step)
    err = hz_step / hz_box - 1
    print("box  Hz", np.round(hz_box, 1), "\nSTEP Hz", np.round(hz_step, 1), "\nerror %", np.round(100 * err, 3))
    assert np.abs(err).max() < 0.005
    sample = np.random.default_rng(0).choice(fe_box.n_nodes, 600, replace=False)
    a = u_box.reshape(fe_box.n_nodes, 3, -1)[sample].reshape(-1, u_box.shape[1])
    mac = subspace_mac(a, interpolate(fe_step, u_step, fe_box.positions[sample]), hz_step)
    print("MAC", np.round(mac, 4))
    assert mac.min() > 0.95

    # the disc selection of f2, f3 is their pad face: every boundary node on the pad plane inside the pad
    z0 = -LZ / 2 - 0.01
    bnd = np.unique(fe_step.radiating_trigs)
    for m in geom.mounts[2:]:
        p = fe_step.positions
        on_pad = bnd[
            (np.abs(p[bnd, 2] - z0) < 1e-9) & np.all(np.abs(p[bnd, :2] - m.position[:2]) <= 0.02 + 1e-9, axis=1)
        ]
        np.testing.assert_array_equal(fe_step.node_sets[m.face_name], on_pad)

    # outer skin: the box's radiating faces plus the four foot contact faces (there mount faces, here outside)
    def area(fe):
        q = fe.positions[fe.radiating_trigs]
        return 0.5 * np.linalg.norm(np.cross(q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]), axis=1).sum()

    assert area(fe_step) == pytest.approx(area(fe_box) + 4 * 0.04**2, rel=0.02)
    # points: on the outer skin at the top, and the centroid of the side-face ball at y = +LY/2
    assert fe_step.positions[fe_step.points["top"], 2] == pytest.approx(LZ / 2, abs=1e-9)
    assert fe_step.positions[fe_step.points["side"], 1] == pytest.approx(LY / 2, abs=1e-9)


def test_reduced_step_body_is_cached_by_file_contents_and_checks_out(files, tmp_path):
    """The reduced STEP housing (coarse, linear) is cached by the STEP file's bytes: a second reduction hits,
    a changed file (a comment line added) misses. ``modes --part housing`` on it: the reduced body's mounted
    frequencies match the full FE model (HCB with 12 fixed-interface modes: < 1 % on the first 4), and the
    mode-shape figure draws its outer skin."""
    from mbs_gearbox.report.mode_shapes import plot_mode_shapes

    geom = replace(files["geom"], max_element_size=0.045, mesh_order=1)
    step = tmp_path / "box.step"
    step.write_bytes(files["step"].read_bytes())
    sh = step_housing(geom, step)
    body, hit = reduce_step(sh, n_modes=12, directory=tmp_path / "cache")
    assert not hit
    assert reduce_step(sh, n_modes=12, directory=tmp_path / "cache")[1]
    text = step.read_text()
    step.write_text(text.replace("ENDSEC;", "/* edited */\nENDSEC;", 1))
    assert not reduce_step(sh, n_modes=12, directory=tmp_path / "cache")[1]
    fe = sh.load()
    feet = [f"mount_{m.name}" for m in sh.mounts]
    cmp = compare_frequencies(fe, body, sh.interfaces(), fixed=feet, n_compare=4)
    print(cmp.table())
    assert np.abs(cmp.relative_error).max() < 0.01 and cmp.mac_diagonal.min() > 0.95
    assert len(body.surface_trigs) == len(fe.radiating_trigs)
    png = plot_mode_shapes(
        body, tmp_path / "housing.png", n_modes=4, shapes=cmp.reduced_shapes, frequencies=cmp.reduced_hz
    )
    assert Path(png).stat().st_size > 10_000


def test_units(files, tmp_path):
    """The declared unit is read from the file; a wrong length_unit, or a file whose numbers are in other
    units than it declares, leaves every bore away from its shaft: an error naming the bore, the distances
    and the unit."""
    geom = files["geom"]
    assert declared_length_unit(files["step"]) == 1e-3
    with pytest.raises(InputError) as e:
        step_housing(geom, files["step"], length_unit=1.0).inspect()
    msg = str(e.value)
    print(msg)
    assert e.value.key == "bores.a" and "declares 0.001 m per unit, read with length_unit = 1 m" in msg
    # the nearest hole (bore a, 1000 x too far out): its axis lies ~1000 x 0.0487 m from the bearing centre
    assert re.search(r"axis 4\d\.\d+ m from the bearing centre", msg)
    # metres written as millimetres (Netgen's WriteStep of a shape in m declares mm): a 0.2 mm solid
    raw = tmp_path / "metres_as_mm.step"
    housing_shape(geom).WriteStep(str(raw))
    with pytest.raises(
        InputError, match=r"solid \(0.000201 x 0.00016 x 0.000141 m\) could not be meshed.* declares 0.001 m per unit"
    ):
        step_housing(geom, raw).inspect()
    assert len(step_housing(geom, raw, length_unit=1.0).inspect().bores) == 2  # told the truth, it reads


def test_file_that_does_not_open_or_is_not_a_solid(files, tmp_path):
    import netgen.occ as occ

    bad = tmp_path / "notes.step"
    bad.write_text("this is not STEP\n")
    with pytest.raises(InputError, match=r"file = '.*notes.step': does not open as a STEP file"):
        step_housing(files["geom"], bad).inspect()
    shell = tmp_path / "shell.step"
    occ.Box(occ.Pnt(0, 0, 0), occ.Pnt(0.1, 0.1, 0.1)).shells[0].WriteStep(str(shell))
    with pytest.raises(InputError, match=r"file = '.*shell.step': holds no solid \(1 shells, 6 faces\)"):
        step_housing(files["geom"], shell).inspect()
    with pytest.raises(InputError, match=r"file = '.*nowhere.step': file does not exist"):
        step_housing(files["geom"], tmp_path / "nowhere.step").inspect()


def test_stepped_bore_is_ambiguous_until_the_diameter_is_given(tmp_path):
    """A block with a stepped hole (d = 40 mm for y < 0, 30 mm beyond) and the bearing centre 2 mm from the
    step: both cylinders hold the station within 5 mm, so the search names both; the bearing's outer
    diameter picks the 40 mm seat. A bearing away from every hole lists the nearest holes."""
    import netgen.occ as occ

    block = occ.Box(occ.Pnt(-0.05, -0.03, -0.05), occ.Pnt(0.05, 0.03, 0.05))
    seat = occ.Cylinder(occ.Pnt(0, -0.04, 0), occ.Y, r=0.02, h=0.04)
    seal = occ.Cylinder(occ.Pnt(0, 0, 0), occ.Y, r=0.015, h=0.04)
    path = write_step(block - seat - seal, tmp_path / "stepped.step")

    def housing(**bore):
        spec = BoreSpec("in", (0.0, -0.002, 0.0), (0.0, 1.0, 0.0), **bore)
        return StepHousing(str(path), STEEL, (spec,), element_size=0.01)

    two = r"bores.in: 2 candidate bores within tolerance 0.005 m: face \d+: diameter 0.04 m.*face \d+: diameter 0.03 m"
    with pytest.raises(InputError, match=two + ".*give the bearing outer diameter"):
        housing().inspect()
    (match,) = housing(diameter=0.04).inspect().bores
    assert match.radius == pytest.approx(0.02, rel=1e-6) and match.extent == pytest.approx((-0.028, 0.002), abs=1e-9)
    far = BoreSpec("out", (0.03, 0.0, 0.0), (0.0, 1.0, 0.0))
    with pytest.raises(
        InputError, match=r"bores.out: no cylindrical bore .* nearest holes: face \d+: diameter 0.0[34] m, axis 0.03 m"
    ):
        StepHousing(str(path), STEEL, (far,), element_size=0.01).inspect()


def test_mount_selection_errors(files):
    geom = files["geom"]
    sh = step_housing(geom, files["step"])
    bad_name = replace(sh, mounts=(FaceSelector("f0", faces=("foot_left",)),))
    with pytest.raises(InputError, match=r"mounts.f0.faces: no face 'foot_left'; .*CAD names \[.*'mount_f0'"):
        replace(bad_name, element_size=0.06, mesh_order=1).load()
    missed = replace(sh, mounts=(FaceSelector("f0", point=(0, 0, -0.5), normal=(0, 0, -1), radius=0.01),))
    with pytest.raises(
        InputError, match=r"mounts.f0: no surface node on the plane .* nearest surface node is 0.4\d+ m"
    ):
        replace(missed, element_size=0.06, mesh_order=1).load()
    with pytest.raises(InputError, match="either faces"):
        FaceSelector("f0", faces=("a",), point=(0, 0, 0), radius=0.1)


def test_bore_in_two_faces_is_one_bore():
    """Faces of one cylinder (a bore split at a seam or a parting plane) are one candidate with both faces;
    a coaxial hole 1 mm larger in radius at the same station is a second candidate (the search names both)."""
    from mbs_gearbox.flex.step import FaceGeometry, match_bores

    def hole(i: int, r: float, lo: float, hi: float, x: float = 0.0) -> FaceGeometry:
        return FaceGeometry(
            i, "", 1.0, np.zeros(3), np.array([x, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]), r, (lo, hi), True
        )

    spec = BoreSpec("in", (0.0, 0.001, 0.0), (0.0, -1.0, 0.0))
    (m,) = match_bores([hole(3, 0.02, -0.01, 0.01), hole(7, 0.02, -0.01, 0.01, x=1e-9)], [spec], tolerance=0.005)
    assert m.faces == (3, 7) and m.extent == pytest.approx((-0.009, 0.011))  # y from -0.011 to 0.009, along -y
    with pytest.raises(InputError, match="2 candidate bores"):
        match_bores([hole(3, 0.02, -0.01, 0.01), hole(4, 0.021, -0.01, 0.01)], [spec], tolerance=0.005)


def test_placement_of_the_file_in_the_housing_frame(files):
    """The file turned (90 deg about x) and shifted into the housing frame: bores, mounts and points given
    there are found as in the file's own frame, and the FE model lies at x = R x_file + t with the same mass
    and the same bore faces. Catches a placement applied one way to the specs and the other way to the mesh."""
    geom = replace(files["geom"], max_element_size=0.06, mesh_order=1)
    r = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])
    t = np.array([0.5, -0.2, 0.1])
    plain = step_housing(geom, files["step"], bore_element_size=0.06)  # coarse: two meshes

    def place(x):
        return tuple(r @ np.asarray(x) + t)

    placed = replace(
        plain,
        bores=tuple(replace(b, centre=place(b.centre), axis=tuple(r @ b.axis)) for b in plain.bores),
        mounts=tuple(
            replace(m, point=place(m.point), normal=tuple(r @ m.normal)) if m.point is not None else m
            for m in plain.mounts
        ),
        points=tuple(
            replace(p, position=place(p.position)) if isinstance(p, MeasurementPoint) else p for p in plain.points[:1]
        ),
        rotation=tuple(map(tuple, r)),
        translation=tuple(t),
    )
    assert [b.faces for b in placed.inspect().bores] == [b.faces for b in plain.inspect().bores]
    a, b = plain.load(), placed.load()
    np.testing.assert_allclose(b.positions, a.positions @ r.T + t, atol=1e-12)
    for name, nodes in a.node_sets.items():
        np.testing.assert_array_equal(b.node_sets[name], nodes)
    assert b.points["top"] == a.points["top"]
    mass = [m.fem.GetMassMatrix()[0::3, 0::3].sum() for m in (a, b)]
    assert mass[1] == pytest.approx(mass[0], rel=1e-12)
