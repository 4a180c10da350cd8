"""Flexible shaft: full FE model against beam theory, and the HCB-reduced shaft against its full model.

References
- Blevins, R. D., Formulas for Natural Frequency and Mode Shape, Van Nostrand Reinhold 1979,
  Table 8-1 (free-free Euler-Bernoulli beam, beta_n L = 4.730, 7.853, 10.996,
  f = (beta_n L)^2 / (2 pi L^2) sqrt(E I / (rho A))).
- Timoshenko, S., Young, D. H., Weaver, W., Vibration Problems in Engineering, 4th ed., Wiley 1974,
  sect. 5.12: shear and rotary inertia lower the n-th bending frequency by the factor
  1 - 1/2 (beta_n r)^2 (1 + E / (kappa G)), r = radius of gyration of the section.
- Cowper, G. R., The shear coefficient in Timoshenko's beam theory, J. Appl. Mech. 33, 1966:
  solid circle kappa = 6 (1 + nu) / (7 + 6 nu).
- Rayleigh-Ritz: a reduction (a subspace of the full model's displacements with the same
  interface constraints) never has a natural frequency below the full model's (Courant-Fischer).
"""

import numpy as np
import pytest
from scipy.sparse.linalg import eigsh

from mbs_gearbox.flex import build, checks, mesh
from mbs_gearbox.flex.geometry import Material, Seat, ShaftGeometry, ShaftSegment
from mbs_gearbox.flex.reduced_body import build_reduced_body

STEEL = Material(2.1e11, 0.3, 7850.0)
LENGTH, DIAMETER = 0.5, 0.02  # L/d = 25: slender, the Timoshenko correction is 0.4-2.4 %


@pytest.fixture(scope="module")
def shaft():
    geom = ShaftGeometry(
        (ShaftSegment(LENGTH, DIAMETER),),
        STEEL,
        (Seat("a", 0.0, 0.02), Seat("b", 0.24, 0.02), Seat("c", 0.48, 0.02)),
        max_element_size=0.01,
        mesh_order=2,
    )
    fe = mesh.mesh_shaft(geom)
    interfaces = build.shaft_interfaces(geom)
    body, _ = build_reduced_body(fe, interfaces, n_modes=12)
    return geom, fe, interfaces, body


def test_full_fe_free_free_bending_vs_timoshenko(shaft):
    _, fe, _, _ = shaft
    k, m = fe.fem.GetStiffnessMatrix().tocsc(), fe.fem.GetMassMatrix().tocsc()
    w2 = np.sort(eigsh(k, k=14, M=m, sigma=-((2 * np.pi * 100.0) ** 2), which="LM")[0])
    hz = np.sqrt(np.abs(w2[6:])) / (2 * np.pi)
    e, nu, rho = STEEL.youngs_modulus, STEEL.poissons_ratio, STEEL.density
    r = DIAMETER / 4  # radius of gyration of a solid circle
    beta = np.array([4.730, 7.853, 10.996]) / LENGTH
    f_eb = beta**2 * r * np.sqrt(e / rho) / (2 * np.pi)
    kappa = 6 * (1 + nu) / (7 + 6 * nu)
    f_t = f_eb * (1 - 0.5 * (beta * r) ** 2 * (1 + 2 * (1 + nu) / kappa))
    # round section: bending pairs; the torsion (c_t / 2L = 3.2 kHz) and axial modes lie higher
    bending = hz[:6].reshape(3, 2)
    np.testing.assert_allclose(bending[:, 0], bending[:, 1], rtol=5e-3)
    # 2 %: quadratic tetrahedra at 2 elements per diameter (discretisation stiffens by < 1 % here)
    np.testing.assert_allclose(bending.mean(axis=1), f_t, rtol=0.02)


def test_reduced_shaft_free_free_matches_full_model(shaft):
    _, fe, interfaces, body = shaft
    cmp = checks.compare_frequencies(fe, body, interfaces, n_compare=12)
    # Rayleigh-Ritz bound: the reduction is never softer (round-off margin 1e-6); this failed before the
    # shift fix in compare_frequencies (full side 10 % high, an extra zero mode)
    assert np.all(cmp.reduced_hz >= cmp.full_hz * (1 - 1e-6))
    below = cmp.full_hz < 0.4 * body.fixed_interface_hz.max()
    assert below.sum() >= 6
    # HCB with 12 fixed-interface modes: < 1 % well below the highest kept mode
    np.testing.assert_allclose(cmp.reduced_hz[below], cmp.full_hz[below], rtol=0.01)
    # the first bending pair is degenerate, so compare the MAC of the pair subspace: the sum over the pair
    assert np.all(cmp.mac[:2, :2].sum(axis=1) > 0.99)


def test_rotated_body_matches_exudyn_integrals_of_the_rotated_mesh():
    # reference: Exudyn's ObjectFFRFreducedOrderInterface recomputing every FFRF inertia integral from
    # the mesh and mode basis turned by C (flex +x -> simulation z, as the time domain uses it)
    from exudyn.FEM import FEMinterface, ObjectFFRFreducedOrderInterface

    from mbs_gearbox.flex.reduced_body import FFRF_TERMS
    from mbs_gearbox.parts.shaft import flex_to_sim_rotation

    geom = ShaftGeometry(
        (ShaftSegment(0.12, 0.03),), STEEL, (Seat("a", 0.0, 0.02), Seat("b", 0.1, 0.02)), max_element_size=0.015
    )
    fe = mesh.mesh_shaft(geom)
    body, hcb = build_reduced_body(fe, build.shaft_interfaces(geom), n_modes=4)
    for axis in (1.0, -1.0):
        c = flex_to_sim_rotation(np.array([0.0, 0.0, axis]))
        assert np.allclose(c @ [1.0, 0.0, 0.0], [0.0, 0.0, axis])
        rb = body.rotated(c)
        fem = FEMinterface()
        fem.nodes = {"Position": fe.positions @ c.T}
        fem.massMatrix = fe.fem.massMatrix
        fem.stiffnessMatrix = fe.fem.stiffnessMatrix
        fem.modeBasis = {"matrix": np.kron(np.eye(len(fe.positions)), c) @ hcb.mode_basis, "type": "HCBmodes"}
        cms = ObjectFFRFreducedOrderInterface(fem, roundMassMatrix=0.0, roundStiffnessMatrix=0.0)
        for k in FFRF_TERMS:
            ref = np.asarray(getattr(cms, k))
            # round-off of sums over ~1e3 nodes
            np.testing.assert_allclose(rb.ffrf[k], ref, atol=1e-12 * np.abs(ref).max(), err_msg=k)
        np.testing.assert_allclose(rb.positions, (fe.positions @ c.T)[body.node_ids], atol=1e-15)
        # the kept nodes' mode rows turned node by node: kron(I, C) @ rows
        np.testing.assert_allclose(rb.modes, np.kron(np.eye(len(body.positions)), c) @ body.modes, atol=1e-15)


def test_rigid_seat_marker_moves_with_the_seat_centre(shaft):
    """The linearised ``MarkerSuperElementRigid`` of every RBE2 seat (:func:`interface_motion_map`, also what
    the time domain's marker does) moves as the rigid seat face does at the seat centre, in every HCB mode:
    the reference is the least-squares rigid motion of the marker nodes about the centre (exact for a rigid
    face).

    Catches marker weights whose mean lies off the seat centre: the marker's offset then turns with the
    frame only, so the seat's elastic rotation (torsion about the axis above all) leaks into its
    translation (uniform weights on 6 spread nodes: means 0.3-5 mm off the axis of a 50 mm shaft, which
    pulled one plane's second bending mode of a pinned shaft down by 3.4 %).
    """
    from mbs_gearbox.flex.superelement import interface_motion_map

    _, _, interfaces, body = shaft
    _, _, b = checks.reduced_system(body)
    for itf in interfaces:
        data = body.interfaces[itf.name]
        mean = data.weights @ body.positions[data.marker_nodes]
        np.testing.assert_allclose(mean, data.centre, atol=1e-12)
        assert np.all(data.weights > 0)
        rigid = checks.interface_motion_map(body, itf.name, b)
        marker = interface_motion_map(body, itf.name)
        scale = np.abs(rigid[:3]).max()
        np.testing.assert_allclose(marker[:3], rigid[:3], atol=1e-9 * scale, err_msg=itf.name)
