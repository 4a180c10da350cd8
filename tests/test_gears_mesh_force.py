"""Mesh force law: directions, signs, contact loss, backlash, virtual work."""

import numpy as np
import pytest
from scipy.integrate import quad

from mbs_gearbox.gears.involute import pair_geometry
from mbs_gearbox.gears.ltca import build_mesh_table
from mbs_gearbox.gears.mesh_force import (
    GearPose,
    elastic_force,
    equivalent_mass,
    force_components,
    generalized_forces,
    line_of_action_force,
    line_of_action_vectors,
    mesh_position,
    mesh_stiffness_matrix,
)

DEG = np.pi / 180
EZ = np.array([0.0, 0.0, 1.0])


def helical():
    return pair_geometry(28, 43, 2.5e-3, 20 * DEG, 20 * DEG, -0.0054, 0.2314, 22e-3, 20e-3)


def poses(g, centre_shift=np.zeros(3)):
    return GearPose(np.zeros(3), EZ), GearPose(np.array([g.a_w, 0.0, 0.0]) + centre_shift, EZ)


@pytest.fixture(scope="module")
def table():
    return build_mesh_table(helical(), np.linspace(250.0, 4000.0, 6), 32, 21)


@pytest.mark.parametrize("drive", [1, -1])
@pytest.mark.parametrize("hand", ["right", "left"])
def test_directions_torques_and_balance(drive, hand):
    g = helical()
    pp, wp = poses(g)
    di, dj = line_of_action_vectors(g, pp, wp, hand, drive)
    F = 1000.0
    Qi, Qj = generalized_forces(F, di, dj)
    # pinion: moment opposes its driving rotation; wheel: moment in the wheel's
    # rotation sense (external gear turns opposite: -drive)
    assert np.sign(Qi[5]) == -drive and np.sign(Qj[5]) == -drive
    assert Qi[5] == pytest.approx(-drive * F * g.r_b1, rel=1e-12)
    assert Qj[5] / Qi[5] == pytest.approx(g.r_b2 / g.r_b1, rel=1e-12)  # torque ratio = base radius ratio
    np.testing.assert_allclose(Qi[:3], -Qj[:3], rtol=1e-14)  # action = reaction
    # moment balance of the pair about the pinion centre
    M_total = Qi[3:] + Qj[3:] + np.cross(wp.centre - pp.centre, Qj[:3])
    np.testing.assert_allclose(M_total, 0.0, atol=1e-12 * F)
    # the radial component separates the gears (wheel pushed away from pinion, +x)
    assert Qj[0] > 0
    # axial force on the wheel: -hand*drive direction (right-hand pinion driving +z rotation pushes wheel to -z)
    h = 1 if hand == "right" else -1
    assert np.sign(Qj[2]) == -h * drive


def test_components_reduce_to_seed_paper_001_eq3():
    # x1 = x2 = 0 -> standard centre distance; eq. (3) of seed paper 001:
    # {F_r, F_t, F_a} = F_t {tan(a_n)/cos(beta), 1, -tan(beta)}
    g = pair_geometry(28, 43, 2.5e-3, 20 * DEG, 20 * DEG, 0.0, 0.0, 22e-3, 20e-3)
    F_t, F_r, F_a = force_components(1000.0, g)
    assert F_r / F_t == pytest.approx(np.tan(20 * DEG) / np.cos(20 * DEG), rel=1e-12)
    assert F_a / F_t == pytest.approx(np.tan(20 * DEG), rel=1e-12)
    pp, wp = poses(g)
    di, dj = line_of_action_vectors(g, pp, wp, "right", 1)
    _, Qj = generalized_forces(1000.0, di, dj)
    assert Qj[1] == pytest.approx(F_t, rel=1e-12)  # tangential (+y = e_t)
    assert Qj[0] == pytest.approx(F_r, rel=1e-12)  # radial
    assert Qj[2] == pytest.approx(-F_a, rel=1e-12)  # axial, sign of eq. (3) for this hand/drive


def test_rigid_rolling_gives_zero_compression_and_translation_projection():
    g = helical()
    pp, wp = poses(g)
    di, dj = line_of_action_vectors(g, pp, wp, "right", 1)
    th1 = 1e-3
    qi = np.array([0, 0, 0, 0, 0, th1])
    qj = np.array([0, 0, 0, 0, 0, -th1 * g.r_b1 / g.r_b2])
    assert di @ qi - dj @ qj == pytest.approx(0.0, abs=1e-15)
    # pinion rotation alone: delta = r_b1 theta1 (transmission error definition)
    assert di @ qi == pytest.approx(g.r_b1 * th1, rel=1e-12)
    # moving the wheel towards the pinion along the centre line: compression = dx sin(a_w)
    qj = np.array([-1e-6, 0, 0, 0, 0, 0])
    assert -dj @ qj == pytest.approx(1e-6 * np.sin(g.alpha_wt), rel=1e-9)


def test_elastic_force_inverts_the_table(table):
    for k in range(table.load.size):
        F = elastic_force(table, table.position, table.ste[:, k])
        np.testing.assert_allclose(F, table.load[k], rtol=1e-10)
    # periodic in position
    d = table.ste[3, 2]
    assert elastic_force(table, table.position[3] + 2.0, d) == pytest.approx(table.load[2], rel=1e-10)


def test_loss_of_contact_backlash_and_no_tensile_damping(table):
    g = helical()
    m_eq = equivalent_mass(2e-3, 8e-3, g.r_b1, g.r_b2)
    pos = 0.3
    assert line_of_action_force(table, pos, -1e-7, 0.0, m_eq, backlash=50e-6) == 0.0  # in the gap
    assert line_of_action_force(table, pos, 0.0, 1.0, m_eq, backlash=50e-6) == 0.0  # touching, no penetration
    d = table.ste[10, 3]
    # strongly separating velocity: damping may not pull
    assert line_of_action_force(table, table.position[10], d, -1e3, m_eq, zeta=0.1) == 0.0
    # back flank beyond the backlash: negative force of the mirrored table
    F_back = line_of_action_force(table, pos, -50e-6 - d, 0.0, m_eq, backlash=50e-6)
    assert F_back == pytest.approx(-elastic_force(table, -pos, d), rel=1e-12)
    assert F_back < 0


def test_damping_law_and_equivalent_mass(table):
    # two equal discs: m_eq = J / (2 r_b^2) (closed form of J1 J2/(J1 r_b2^2 + J2 r_b1^2))
    assert equivalent_mass(3e-3, 3e-3, 0.04, 0.04) == pytest.approx(3e-3 / (2 * 0.04**2))
    m_eq = equivalent_mass(2e-3, 8e-3, 0.03, 0.05)
    i = 5
    d, p = table.ste[i, 2], table.position[i]
    F_el = table.load[2]
    zeta, v = 0.07, 0.01
    c = 2 * zeta * np.sqrt(F_el / d * m_eq)
    F = line_of_action_force(table, p, d, v, m_eq, zeta=zeta)
    assert F == pytest.approx(F_el + c * v, rel=1e-9)


def test_generalized_force_is_minus_gradient_of_potential(table):
    # Virtual work: with U(q) = int_0^delta(q) F_el(pos, s) ds, the elastic
    # generalized forces must equal -dU/dq (central differences, step 1e-9).
    g = helical()
    pp, wp = poses(g)
    di, dj = line_of_action_vectors(g, pp, wp, "left", 1)
    pos = 0.41
    rng = np.random.default_rng(1)
    q = np.concatenate((rng.normal(0, 1e-6, 6), rng.normal(0, 1e-6, 6)))
    q[5] += 2e-4  # loaded state: delta ~ r_b1 * 2e-4 = 8 um

    def delta(q):
        return di @ q[:6] - dj @ q[6:]

    def U(q):
        return quad(lambda s: float(elastic_force(table, pos, s)), 0.0, delta(q), limit=200, epsabs=1e-16)[0]

    F = float(elastic_force(table, pos, delta(q)))
    assert F > 0
    Qi, Qj = generalized_forces(F, di, dj)
    Q = np.concatenate((Qi, Qj))
    h = 1e-9
    grad = np.array([(U(q + h * e) - U(q - h * e)) / (2 * h) for e in np.eye(12)])
    np.testing.assert_allclose(Q, -grad, rtol=1e-4, atol=1e-6 * F)


def test_linearised_stiffness_matrix():
    g = helical()
    pp, wp = poses(g)
    di, dj = line_of_action_vectors(g, pp, wp, "right", 1)
    k = 4e8
    K = mesh_stiffness_matrix(k, di, dj)
    q = np.random.default_rng(2).normal(0, 1e-6, 12)
    d = di @ q[:6] - dj @ q[6:]
    Qi, Qj = generalized_forces(k * d, di, dj)
    np.testing.assert_allclose(-K @ q, np.concatenate((Qi, Qj)), rtol=1e-12, atol=1e-20)
    np.testing.assert_allclose(K, K.T)
    assert np.linalg.matrix_rank(K) == 1


def test_mesh_position_and_bad_arguments():
    g = helical()
    assert mesh_position(2 * np.pi / 28 * 2.25, 28) == pytest.approx(0.25)
    pp, wp = poses(g)
    with pytest.raises(ValueError, match="hand"):
        line_of_action_vectors(g, pp, wp, "up", 1)
    with pytest.raises(ValueError, match="drive"):
        line_of_action_vectors(g, pp, wp, "right", 0)
    with pytest.raises(ValueError, match="parallel"):
        line_of_action_vectors(g, pp, GearPose(wp.centre, np.array([1.0, 0, 0])), "right", 1)
