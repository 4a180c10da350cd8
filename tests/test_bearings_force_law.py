"""Bearing force law (map + damping) and static stiffness helper."""

import numpy as np
import pytest

from mbs_gearbox.bearings import (
    BearingForceLaw,
    BearingGeometry,
    RollingBearing,
    StiffnessMap,
    b71907_e_pair,
    bearing_209,
    beta_from_damping_ratio,
    static_stiffness,
)


@pytest.fixture(scope="module")
def law():
    return BearingForceLaw(StiffnessMap.from_bearing(b71907_e_pair(), n=(13, 9, 5, 5)), beta=2e-5)


def test_damping_is_beta_times_tangent_stiffness(law):
    # seed paper 000 (Zeman/Hajzman): B_B = beta_B K_B
    q = np.array([2e-6, -1e-6, 1e-6, 5e-5, 0, 0.3])
    v = np.array([1e-3, 2e-3, -1e-3, 0.1, -0.2, 50.0])
    F0 = law.force(q, np.zeros(6))
    F1, K, C, _ = law.force_and_jacobians(q, v)
    assert np.allclose(F1 - F0, -C @ v, rtol=1e-12, atol=1e-9)
    assert np.allclose(C, 2e-5 * K)
    # rotation about the shaft axis carries no load and no stiffness
    assert F1[5] == 0.0 and not K[5].any() and not K[:, 5].any()


def test_linearised_matrices_equal_map_tangent(law):
    q = np.array([1e-6, 0, 2e-6, 0, 1e-5, 0])
    K, C = law.linearised(q)
    assert np.allclose(K[:5, :5], law.stiffness_map.evaluate(q[:5])[1])
    assert np.allclose(C, law.beta * K)


def test_beta_from_damping_ratio_one_dof_eigenvalue():
    # 1-DOF m x'' + beta k x' + k x = 0: damping ratio = -Re(lambda)/|lambda|
    m, k, zeta, f = 2.0, 3e7, 0.04, None
    f = np.sqrt(k / m) / (2 * np.pi)
    beta = beta_from_damping_ratio(zeta, f)
    lam = np.roots([m, beta * k, k])[0]
    assert -lam.real / abs(lam) == pytest.approx(zeta, rel=1e-12)


def test_static_stiffness_radial_ball_bearing_homogeneity_and_sjovall():
    g = bearing_209()
    Fr = 3000.0
    res = static_stiffness(g, Fr)
    dr = res["q"][0]
    # zero clearance: F_r(delta_r) is homogeneous of degree 1.5 (every ball load is
    # K (delta_r cos psi)^1.5), so by Euler's theorem k_r = 1.5 F_r / delta_r exactly
    assert res["k_radial"] == pytest.approx(1.5 * Fr / dr, rel=1e-9)
    # Sjovall integral (Harris & Kotzalas 2007, table 7.1): F_r = Z K_n delta_r^1.5 J_r(0.5)
    K_n = RollingBearing(g).K_contact
    assert dr == pytest.approx((Fr / (g.Z * K_n * 0.2288)) ** (2 / 3), rel=0.01)


def test_static_stiffness_preloaded_pair_equilibrium():
    g = b71907_e_pair()
    res = static_stiffness(g, 800.0, 300.0)
    b = RollingBearing(g)
    F = np.mean([b.forces(res["q"], psi) for psi in 2 * np.pi / g.Z * np.arange(4) / 4], 0)
    assert F[0] == pytest.approx(-800.0, rel=1e-8) and F[2] == pytest.approx(-300.0, rel=1e-8)
    zero = static_stiffness(g, 0.0)
    assert zero["k_radial"] > 0 and zero["k_axial"] > 0  # preload gives stiffness at rest


def test_static_stiffness_reports_impossible_equilibrium():
    g = BearingGeometry(kind="angular_contact_ball", Z=12, D=8e-3, d_m=45e-3, alpha0=np.deg2rad(25.0))
    with pytest.raises(ValueError, match="radial_load"):
        static_stiffness(g, 500.0, -300.0)  # a single row cannot take axial load this way


def test_direct_model_law_resolves_ball_pass_and_averages_to_map(law):
    g = b71907_e_pair()
    direct = BearingForceLaw(RollingBearing(g), beta=2e-5)
    q = np.array([4e-6, 0, 1e-6, 0, 0, 0])
    psi = 2 * np.pi / g.Z * np.arange(4) / 4
    F = np.array([direct.force(q, np.zeros(6), p) for p in psi])
    # varying compliance: the radial force ripples with the cage angle ...
    assert np.ptp(F[:, 0]) > 1e-4 * abs(F[:, 0].mean())
    # ... and its ball-pass average is what the (n_cage = 4) map tabulates; tolerance from
    # the coarse (13, 9, 5, 5) map of the fixture (interpolation error ~1 %)
    Fmap = law.force(q, np.zeros(6))
    assert np.allclose(F.mean(0)[:3], Fmap[:3], rtol=0, atol=0.01 * abs(Fmap[0]))
    # period of the ripple is one ball pass
    assert np.allclose(
        direct.force(q, np.zeros(6), 0.3), direct.force(q, np.zeros(6), 0.3 + 2 * np.pi / g.Z), rtol=1e-10
    )
