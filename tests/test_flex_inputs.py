"""Bad inputs to the flex package give clear ValueErrors; geometry rules against formulas."""

import math

import numpy as np
import pytest

from mbs_gearbox.flex.geometry import (
    Bore,
    HousingGeometry,
    Material,
    Mount,
    Seat,
    ShaftGeometry,
    ShaftSegment,
    plate_bending_wavelength,
)
from mbs_gearbox.flex.hcb import Interface, compute_hcb_modes
from mbs_gearbox.flex.mesh import fe_model_from_occ, import_abaqus_inp, mesh_shaft

STEEL = Material(2.1e11, 0.3, 7850.0)


@pytest.mark.parametrize(
    "e, nu, rho, word",
    [
        (0.0, 0.3, 7850, "youngs_modulus"),
        (-1e9, 0.3, 7850, "youngs_modulus"),
        (2e11, 0.5, 7850, "poissons_ratio"),
        (2e11, -1.0, 7850, "poissons_ratio"),
        (2e11, 0.3, 0.0, "density"),
    ],
)
def test_nonphysical_material(e, nu, rho, word):
    with pytest.raises(ValueError, match=word):
        Material(e, nu, rho)


def test_bending_wavelength_formula():
    # lambda = 2 pi (D / (rho t))^(1/4) / sqrt(omega), D = E t^3 / (12 (1 - nu^2)) (Cremer & Heckl)
    t, f = 0.008, 3000.0
    d = STEEL.youngs_modulus * t**3 / (12 * (1 - STEEL.poissons_ratio**2))
    lam = 2 * math.pi / math.sqrt(2 * math.pi * f) * (d / (STEEL.density * t)) ** 0.25
    assert plate_bending_wavelength(STEEL, t, f) == pytest.approx(lam, rel=1e-12)
    geom = HousingGeometry((0.3, 0.22, 0.2), t, STEEL, f_max=f)
    assert geom.element_size == pytest.approx(lam / 6, rel=1e-12)
    assert HousingGeometry((0.3, 0.22, 0.2), t, STEEL, f_max=1e6).element_size == t  # capped


def test_bad_geometry_values():
    with pytest.raises(ValueError, match="wall_thickness"):
        HousingGeometry((0.3, 0.2, 0.2), 0.15, STEEL)
    with pytest.raises(ValueError, match="axis"):
        Bore("a", (0, 0, 0), (0, 2, 0), 0.05, 0.08, 0.03)
    with pytest.raises(ValueError, match="boss_diameter"):
        Bore("a", (0, 0, 0), (0, 1, 0), 0.05, 0.04, 0.03)
    with pytest.raises(ValueError, match="kind"):
        Mount("m", (0, 0, -0.1), "glue", 0.04)
    with pytest.raises(ValueError, match="within one segment"):
        ShaftGeometry((ShaftSegment(0.1, 0.04), ShaftSegment(0.1, 0.03)), STEEL, seats=(Seat("g", 0.08, 0.04),))
    with pytest.raises(ValueError, match="inner_diameter"):
        ShaftSegment(0.1, 0.04, 0.05)


def _box_model():
    import netgen.occ as occ

    box = occ.Box(occ.Pnt(0, 0, 0), occ.Pnt(0.1, 0.02, 0.02))
    box.faces.name = "outer"
    box.faces.Min(occ.X).name = "left"
    box.faces.Max(occ.X).name = "right"
    return box


def test_missing_named_face_is_an_error():
    with pytest.raises(ValueError, match="'middle' has no faces"):
        fe_model_from_occ(_box_model(), STEEL, 0.02, interface_names=["left", "middle", "right"])


def test_interface_errors():
    model = fe_model_from_occ(_box_model(), STEEL, 0.02, interface_names=["left", "right"])
    with pytest.raises(ValueError, match="not a node set"):
        compute_hcb_modes(model, [Interface("left"), Interface("nowhere")], n_modes=2)
    model.node_sets["empty"] = np.array([], dtype=int)
    with pytest.raises(ValueError, match="'empty' has 0 nodes"):
        compute_hcb_modes(model, [Interface("left"), Interface("empty")], n_modes=2)
    with pytest.raises(ValueError, match="exactly one"):
        compute_hcb_modes(model, [Interface("left")])
    with pytest.raises(ValueError, match="kind"):
        Interface("left", "RBE9")


def test_shaft_seats_are_named_faces():
    geom = ShaftGeometry(
        (ShaftSegment(0.06, 0.04, 0.01), ShaftSegment(0.1, 0.03)),
        STEEL,
        seats=(Seat("brg", 0.0, 0.02), Seat("gear", 0.08, 0.04)),
        max_element_size=0.01,
    )
    model = mesh_shaft(geom)
    pos = model.positions
    for name, lo, hi, r in (("seat_brg", 0.0, 0.02, 0.02), ("seat_gear", 0.08, 0.12, 0.015)):
        p = pos[model.node_sets[name]]
        assert p[:, 0].min() >= lo - 1e-9 and p[:, 0].max() <= hi + 1e-9
        np.testing.assert_allclose(np.hypot(p[:, 1], p[:, 2]), r, rtol=1e-6)


def test_abaqus_missing_node_set(tmp_path):
    inp = tmp_path / "m.inp"
    inp.write_text(
        "*Part, name=Part-1\n*Node\n1, 0., 0., 0.\n2, 1., 0., 0.\n3, 0., 1., 0.\n4, 0., 0., 1.\n"
        "*Element, type=C3D4\n1, 1, 2, 3, 4\n*Nset, nset=BORE\n1, 2, 3\n*End Part\n"
    )
    mm = tmp_path / "M.mtx"
    kk = tmp_path / "K.mtx"
    for f in (mm, kk):
        f.write_text("".join(f"{i} {i} 1.0\n" for i in range(1, 13)))
    model = import_abaqus_inp(inp, ["BORE"], mm, kk)
    assert model.node_sets["BORE"].tolist() == [0, 1, 2]
    with pytest.raises(ValueError, match="'FOOT' has no faces/node set"):
        import_abaqus_inp(inp, ["BORE", "FOOT"], mm, kk)


def test_ribs_add_their_volume_and_stiffen_the_walls():
    """Ribs (``HousingGeometry.ribs``) and bolt mounts meshed: the mass rises by exactly density x rib volume
    outside the wall, the rib-carrying largest walls get stiffer so the lowest free-free mode rises, and a bolt
    mount's contact face is the disc of its diameter at its position."""
    from scipy.sparse.linalg import eigsh

    from mbs_gearbox.flex.geometry import Rib
    from mbs_gearbox.flex.mesh import mesh_housing

    alu = Material(70e9, 0.33, 2700.0)
    size, t, h, w = (0.3, 0.2, 0.15), 0.006, 0.02, 0.008
    # a cross of ribs on each of the two largest faces (z = +-Lz/2), each rib across the whole face
    ribs = []
    for s in (1.0, -1.0):
        z = s * size[2] / 2
        ribs += [
            Rib((-size[0] / 2, 0, z), (size[0] / 2, 0, z), (0, 0, s), h, w),
            Rib((0, -size[1] / 2, z), (0, size[1] / 2, z), (0, 0, s), h, w),
        ]
    bolts = tuple(
        Mount(f"b{i}", (x, -size[1] / 2 - 0.01, zz), "bolt", 0.03)
        for i, (x, zz) in enumerate([(-0.1, -0.04), (0.1, -0.04), (-0.1, 0.04), (0.1, 0.04)])
    )
    out = {}
    for key, rb in (("plain", ()), ("ribbed", tuple(ribs))):
        # quadratic tetrahedra: linear ones lock in the bending of the 6 mm walls (1 -> 4 x too stiff)
        geom = HousingGeometry(size, t, alu, mounts=bolts, ribs=rb, max_element_size=0.03, mesh_order=2)
        fe = mesh_housing(geom)
        m, k = fe.fem.GetMassMatrix(), fe.fem.GetStiffnessMatrix()
        w2 = np.sort(eigsh(k, k=8, M=m, sigma=-1e5, which="LM")[0])
        out[key] = (m[0::3, 0::3].sum(), np.sqrt(np.abs(w2[6:])) / (2 * np.pi), fe)  # u = e_x: u^T M u = mass
        print(f"{key}: mass {out[key][0]:.5f} kg, first elastic free-free modes {np.round(out[key][1], 1)} Hz")
    # rib volume outside the wall: 2 faces x (Lx + Ly) x w x h, minus the two crossings counted twice.
    # Box and ribs are plane-faced, so the mass matrix integrates them exactly; only the round bolt pads
    # (0.1 kg) are meshed differently in the two models (measured 3e-6 of the rib mass): 1e-4
    v_ribs = 2 * (size[0] + size[1]) * w * h - 2 * w * w * h
    assert out["ribbed"][0] - out["plain"][0] == pytest.approx(alu.density * v_ribs, rel=1e-4)
    # the lowest modes are bending modes of the two largest (ribbed) walls; a rib 3.3 x the wall thickness
    # high multiplies the bending stiffness along its line by ~(h/t)^3 for 10 % more mass: the first mode
    # must rise clearly (measured: +46 %), 20 % leaves room for mesh differences
    assert out["ribbed"][1][0] > 1.2 * out["plain"][1][0]
    fe = out["ribbed"][2]
    for b in bolts:
        p = fe.positions[fe.node_sets[b.face_name]]
        r = np.hypot(p[:, 0] - b.position[0], p[:, 2] - b.position[2])
        np.testing.assert_allclose(p[:, 1], b.position[1], atol=1e-9)  # the plane contact face
        assert r.max() == pytest.approx(b.size / 2, rel=1e-6)  # the rim nodes lie on the circle
