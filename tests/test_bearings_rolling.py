"""Quasi-static rolling-bearing model against classical load-distribution results."""

import dataclasses

import numpy as np
import pytest
from scipy.optimize import brentq

from mbs_gearbox.bearings.geometry import BearingGeometry, b71907_e_pair, bearing_209
from mbs_gearbox.bearings.rolling import RollingBearing


def _radial_case(geometry, dr, psi_cage):
    b = RollingBearing(geometry)
    q = np.array([dr, 0, 0, 0, 0])
    F = b.forces(q, psi_cage)
    el = b.element_loads(q, psi_cage)
    # Q_max of the theory is the load on the load line psi = 0 (delta_max = delta_r), which
    # a ball carries only if one sits there; use the contact law at delta_r.
    n_sl = 1 if geometry.is_ball else geometry.n_slices
    Qmax = n_sl * b.K_contact * dr**b.exponent
    if psi_cage == 0.0:
        Q0 = el["Q"][0].reshape(geometry.Z, n_sl).sum(1)[0]
        assert Q0 == pytest.approx(Qmax, rel=1e-12)
    return -F[0], Qmax


@pytest.mark.parametrize("psi_cage", [0.0, np.pi / 9])
def test_radial_load_sjovall_integral_and_stribeck(psi_cage):
    # Harris & Kotzalas, Rolling Bearing Analysis (2007), sec. 7.3 and table 7.1 (Sjovall
    # integral): zero clearance, eps = 0.5 -> J_r(0.5) = 0.2288 for point contact and
    # F_r = Z Q_max J_r cos(alpha); Stribeck: Q_max = 4.37 F_r / (Z cos alpha).
    g = bearing_209()
    Fr, Qmax = _radial_case(g, 20e-6, psi_cage)
    # the integral assumes a continuum of balls; with Z = 9 the discrete sum deviates < 1 %
    assert Fr == pytest.approx(g.Z * Qmax * 0.2288, rel=0.01)
    assert Qmax == pytest.approx(4.37 * Fr / g.Z, rel=0.01)


def test_radial_load_converges_to_sjovall_integral_for_many_balls():
    g = dataclasses.replace(bearing_209(), Z=40, D=4e-3)
    Fr, Qmax = _radial_case(g, 10e-6, 0.0)
    # for Z = 40 the discrete sum is within the 4-digit rounding of J_r = 0.2288
    assert Fr / (g.Z * Qmax) == pytest.approx(0.2288, rel=5e-4)


def test_radial_load_line_contact_stribeck_4_08():
    # NSK Technical Report CAT. E728g, sec. 5.1 eq. (5) / Harris table 7.1: line contact,
    # zero clearance: Q_max = 4.08 F_r / (Z cos alpha) (J_r(0.5) = 0.2453)
    g = BearingGeometry(kind="cylindrical_roller", Z=40, D=8e-3, d_m=70e-3, roller_length=8e-3, n_slices=4)
    Fr, Qmax = _radial_case(g, 10e-6, 0.0)
    assert Qmax == pytest.approx(4.08 * Fr / g.Z, rel=0.01)  # J_r given to 4 digits; Z finite


def test_contact_angle_under_axial_load_follows_jones_equation():
    # Harris & Kotzalas (2007) eq. 7.22 (Jones): F_a / (Z K_n (BD)^1.5)
    #   = sin(alpha) (cos(alpha0)/cos(alpha) - 1)^1.5, solved here independently for alpha.
    g = BearingGeometry(
        kind="angular_contact_ball", Z=16, D=22.225e-3, d_m=125.26e-3, alpha0=np.deg2rad(40.0), f_i=0.5232, f_o=0.5232
    )
    b = RollingBearing(g)
    BD = (g.f_i + g.f_o - 1) * g.D
    previous = g.alpha0
    for dz in (10e-6, 40e-6, 100e-6):
        Fa = -b.forces(np.array([0, 0, dz, 0, 0]))[2]
        rhs = Fa / (g.Z * b.K_contact * BD**1.5)
        alpha = brentq(
            lambda a: np.sin(a) * (np.cos(g.alpha0) / np.cos(a) - 1) ** 1.5 - rhs,
            g.alpha0 + 1e-12,
            np.deg2rad(89.0),
            xtol=1e-14,
        )
        model_alpha = b.element_loads(np.array([0, 0, dz, 0, 0]))["alpha"]
        assert np.allclose(model_alpha, alpha, rtol=0, atol=1e-9)  # same closed form
        assert alpha > previous  # contact angle increases with axial load
        previous = alpha


def test_pure_axial_load_shares_equally():
    # Harris & Kotzalas (2007) eq. 7.18: pure thrust, Q = F_a / (Z sin alpha)
    g = BearingGeometry(kind="angular_contact_ball", Z=12, D=8e-3, d_m=45e-3, alpha0=np.deg2rad(25.0))
    b = RollingBearing(g)
    q = np.array([0, 0, 20e-6, 0, 0])
    el = b.element_loads(q)
    Fa = -b.forces(q)[2]
    assert np.allclose(el["Q"], Fa / (g.Z * np.sin(el["alpha"])), rtol=1e-12)


GEOMETRIES = {
    "deep_groove": dataclasses.replace(bearing_209(), clearance=10e-6),
    "acbb_O": b71907_e_pair(),
    "cylindrical": BearingGeometry(
        kind="cylindrical_roller", Z=14, D=10e-3, d_m=60e-3, roller_length=10e-3, clearance=-2e-6, n_slices=8
    ),
    "tapered_X": BearingGeometry(
        kind="tapered_roller",
        Z=17,
        D=8e-3,
        d_m=55e-3,
        alpha0=np.deg2rad(15),
        roller_length=12e-3,
        preload=500.0,
        arrangement="X",
        row_spacing=20e-3,
        n_slices=6,
    ),
}


@pytest.mark.parametrize("name", GEOMETRIES)
def test_symmetry_and_tangent_stiffness(name):
    b = RollingBearing(GEOMETRIES[name])
    q = np.array([12e-6, -4e-6, 3e-6, 2e-4, -1e-4])
    # mirror x -> -x with rotation about y flipped: Fx and My change sign, others unchanged
    qm = q * np.array([-1, 1, 1, 1, -1])
    # the mirror maps azimuth psi to pi - psi; the element set {pi + 2 pi j / Z} is closed
    # under it, so cage angle 0 mirrors to cage angle pi
    F = b.forces(q, 0.0)
    Fm = b.forces(qm, np.pi)
    Fm_expected = F * np.array([-1, 1, 1, 1, -1])
    scale = np.abs(F).max()
    assert np.allclose(Fm, Fm_expected, atol=1e-9 * scale)
    # pure radial +x / -x give opposite Fx (cage positions mirrored accordingly)
    Fp = b.forces(np.array([8e-6, 0, 0, 0, 0]), 0.0)
    Fn = b.forces(np.array([-8e-6, 0, 0, 0, 0]), np.pi)
    assert Fp[0] == pytest.approx(-Fn[0], rel=1e-12)
    # analytic tangent stiffness vs central differences (h chosen for ~1e-6 truncation)
    _, K = b.forces_and_stiffness(q, 0.1)
    h = np.array([1e-9, 1e-9, 1e-9, 1e-8, 1e-8])
    Kfd = np.array(
        [-(b.forces(q + hi * e, 0.1) - b.forces(q - hi * e, 0.1)) / (2 * hi) for hi, e in zip(h, np.eye(5))]
    ).T
    assert np.allclose(K, Kfd, rtol=1e-5, atol=1e-6 * np.abs(K).max())
    assert np.allclose(K, K.T, rtol=1e-10, atol=1e-10 * np.abs(K).max())  # potential force


def test_O_and_X_same_radial_but_O_stiffer_in_tilt():
    # Classic: back-to-back (O) pairs have a wider pressure-centre spread than face-to-face
    # (X) pairs, hence higher tilting stiffness at equal radial/axial stiffness
    # (Harris & Kotzalas 2007, sec. 1.2 "duplex bearings"; SKF Rolling bearings catalogue
    # 2018, "Bearing arrangements - back-to-back / face-to-face").
    KO = RollingBearing(b71907_e_pair(arrangement="O")).forces_and_stiffness(np.zeros(5))[1]
    KX = RollingBearing(b71907_e_pair(arrangement="X")).forces_and_stiffness(np.zeros(5))[1]
    assert KO[0, 0] == pytest.approx(KX[0, 0], rel=1e-12)
    assert KO[2, 2] == pytest.approx(KX[2, 2], rel=1e-12)
    assert KO[3, 3] > 2 * KX[3, 3]
    # Pressure-centre argument: the normal approach of a ball under tilt theta is
    # theta sin(psi) cos(alpha) z_c with z_c where the line of action meets the axis, so
    # K_tilt,O / K_tilt,X = (z_c,O / z_c,X)^2, up to the geometric stiffness Q/A of the
    # turning contact line; that term acts on an arm ~ d_m/2 and adds ~10 % to the small X
    # tilt stiffness (Q/A ~ 0.5 % of dQ/ddelta here), hence the 20 % band.
    g = b71907_e_pair()
    b = RollingBearing(g)
    off = (g.f_i - 0.5) * g.D
    r = 0.5 * g.d_m + off * np.cos(g.alpha0)
    zc_O = 0.5 * g.row_spacing - off * np.sin(g.alpha0) + r * np.tan(g.alpha0)
    zc_X = 0.5 * g.row_spacing + off * np.sin(g.alpha0) - r * np.tan(g.alpha0)
    assert KO[3, 3] / KX[3, 3] == pytest.approx((zc_O / zc_X) ** 2, rel=0.2)
    assert b.preload_displacement > 0


def test_preload_conversion_each_row_carries_preload():
    g = b71907_e_pair(preload=250.0)
    b = RollingBearing(g)
    el = b.element_loads(np.zeros(5))
    Q, alpha, side = el["Q"][0], el["alpha"][0], el["row_sign"][0]
    Fz_rows = [np.sum(Q[side == s] * np.sin(alpha[side == s])) for s in (1, -1)]
    assert Fz_rows == pytest.approx([250.0, 250.0], rel=1e-9)
    assert np.allclose(b.forces(np.zeros(5)), 0, atol=1e-9)


def test_vectorised_over_states_and_cage_angles():
    b = RollingBearing(b71907_e_pair())
    rng = np.random.default_rng(3)
    q = rng.uniform(-1, 1, (7, 5)) * [5e-6, 5e-6, 5e-6, 1e-4, 1e-4]
    psi = rng.uniform(0, 1, 7)
    F = b.forces(q, psi)
    for i in range(7):
        assert np.allclose(F[i], b.forces(q[i], psi[i]), rtol=1e-13, atol=1e-9)


def test_geometry_validation_names_parameter():
    with pytest.raises(ValueError, match="f_i"):
        BearingGeometry(kind="deep_groove_ball", Z=9, D=0.0127, d_m=0.065, f_i=0.5)
    with pytest.raises(ValueError, match="kind"):
        BearingGeometry(kind="plain", Z=9, D=0.0127, d_m=0.065)
    with pytest.raises(ValueError, match="roller_length"):
        BearingGeometry(kind="cylindrical_roller", Z=9, D=0.01, d_m=0.065)
    with pytest.raises(ValueError, match="row_spacing"):
        BearingGeometry(kind="angular_contact_ball", Z=9, D=0.01, d_m=0.065, alpha0=0.4, arrangement="O")


def test_cylindrical_roller_slicing_tilt_stiffness_closed_form():
    # Slicing technique (Harris & Kotzalas 2007, sec. 7.7): with a uniform interference
    # delta0 every slice has stiffness k' = (10/9) K_s delta0^(1/9); a tilt ry changes the
    # slice approach by z_k ry cos(psi), so K_tilt = k' sum_j cos^2(psi_j) sum_k z_k^2
    # = k' (Z/2) l^2 (n^2 - 1) / (12 n) for n equal slices (midpoints) and Z >= 3.
    g = BearingGeometry(
        kind="cylindrical_roller", Z=14, D=10e-3, d_m=60e-3, roller_length=10e-3, clearance=-4e-6, n_slices=8
    )
    b = RollingBearing(g)
    K = b.forces_and_stiffness(np.zeros(5))[1]
    delta0 = 2e-6
    kp = 10 / 9 * b.K_contact * delta0 ** (1 / 9)
    n, length = g.n_slices, g.roller_length
    K_tilt = kp * g.Z / 2 * length**2 * (n**2 - 1) / (12 * n)
    assert K[4, 4] == pytest.approx(K_tilt, rel=1e-10)
    assert K[3, 3] == pytest.approx(K_tilt, rel=1e-10)
    assert K[0, 0] == pytest.approx(kp * n * g.Z / 2, rel=1e-10)


def test_deep_groove_clearance_free_contact_angle_and_end_play():
    # Harris & Kotzalas (2007) eqs. 2.9-2.10: free contact angle
    # alpha_f = arccos(1 - P_d / (2 A)), end play P_e = 2 A sin(alpha_f), A = (f_i+f_o-1) D.
    g = dataclasses.replace(bearing_209(), clearance=15e-6)
    b = RollingBearing(g)
    A = (g.f_i + g.f_o - 1) * g.D
    alpha_f = np.arccos(1 - g.clearance / (2 * A))
    half_play = A * np.sin(alpha_f)  # inner ring moves P_e / 2 before axial contact
    assert b.forces(np.array([0, 0, 0.999 * half_play, 0, 0]))[2] == 0.0
    assert b.forces(np.array([0, 0, 1.001 * half_play, 0, 0]))[2] < 0.0
    # radially, the clearance is taken up at P_d / 2
    assert b.forces(np.array([0.999 * g.clearance / 2, 0, 0, 0, 0]))[0] == 0.0
    assert b.forces(np.array([1.001 * g.clearance / 2, 0, 0, 0, 0]))[0] < 0.0
    # loaded just beyond the play, the contact angle is the free contact angle
    el = b.element_loads(np.array([0, 0, 1.0001 * half_play, 0, 0]))
    assert np.allclose(el["alpha"], alpha_f, atol=1e-3)
