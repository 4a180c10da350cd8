"""Involute pair geometry (ISO 21771) against published data and closed forms."""

import numpy as np
import pytest

from mbs_gearbox.gears.involute import inv, inv_inverse, pair_geometry

DEG = np.pi / 180


@pytest.mark.parametrize("z1, z2, x1, x2", [(28, 43, -0.0054, 0.2314), (33, 38, 0.0, 0.2259)])
def test_two_stage_gearbox_centre_distance_is_95_mm(z1, z2, x1, x2):
    # Seed paper 001 (ISMA 2018 two-stage test gearbox), Table 1 and text:
    # m_n = 2.5 mm, beta = 20 deg, "the center distance between the wheels is
    # 95 mm"; alpha_n = 20 deg assumed (standard rack). Tolerance 0.1 mm: the
    # paper's shift coefficients are given to 4 decimals (dx = 1e-4 moves a_w
    # by ~0.3 um), so 0.1 mm is a loose bound that still rejects a = 94.44 mm.
    g = pair_geometry(z1, z2, 2.5e-3, 20 * DEG, 20 * DEG, x1, x2, 22e-3, 20e-3)
    assert abs(g.a_w - 0.095) < 1e-4
    # a_w > a for positive x1 + x2 (ISO 21771 centre distance modification)
    assert g.a_w > g.a


def test_involute_function_table_value():
    # inv(20 deg) = 0.014904 (standard involute function tables, e.g. Dudley,
    # Handbook of Practical Gear Design, table of inv(phi)); 6 digits given.
    assert inv(20 * DEG) == pytest.approx(0.014904, abs=1e-6)
    assert inv_inverse(0.014904) == pytest.approx(20 * DEG, abs=1e-5)


def test_zero_sum_shift_gives_reference_centre_distance():
    # Closed form: x1 + x2 = 0 -> alpha_wt = alpha_t and a_w = m_t (z1 + z2) / 2.
    g = pair_geometry(21, 50, 3e-3, 20 * DEG, 15 * DEG, 0.3, -0.3, 30e-3, 30e-3)
    m_t = 3e-3 / np.cos(15 * DEG)
    assert g.a_w == pytest.approx(m_t * 71 / 2, rel=1e-12)
    assert g.alpha_wt == pytest.approx(np.arctan(np.tan(20 * DEG) / np.cos(15 * DEG)), rel=1e-10)


def test_helical_identities_and_contact_ratios():
    g = pair_geometry(28, 43, 2.5e-3, 20 * DEG, 20 * DEG, -0.0054, 0.2314, 22e-3, 20e-3)
    # ISO 21771: tan(beta_b) = tan(beta) cos(alpha_t); p_bt = pi m_t cos(alpha_t)
    assert np.tan(g.beta_b) == pytest.approx(np.tan(g.beta) * np.cos(g.alpha_t), rel=1e-12)
    assert g.p_bt == pytest.approx(np.pi * g.m_t * np.cos(g.alpha_t), rel=1e-12)
    # overlap ratio with the common width 20 mm: 20 sin(20 deg) / (pi 2.5) = 0.8709
    assert g.eps_beta == pytest.approx(0.020 * np.sin(20 * DEG) / (np.pi * 2.5e-3), rel=1e-12)
    assert g.eps_gamma == pytest.approx(g.eps_alpha + g.eps_beta)
    assert g.mesh_frequency_per_rpm == pytest.approx(28 / 60)
    assert g.u == pytest.approx(43 / 28)
    # Path of contact from the tip circles (ISO 21771 eq. for g_alpha)
    g_a = 0.5 * (np.sqrt(g.d_a1**2 - g.d_b1**2) + np.sqrt(g.d_a2**2 - g.d_b2**2)) - g.a_w * np.sin(g.alpha_wt)
    assert g.g_alpha == pytest.approx(g_a, rel=1e-12)


def test_standard_spur_contact_ratio_closed_form():
    # Standard spur pair z = 20/40, alpha = 20 deg, x = 0, h_a = m:
    # eps = [sqrt(22^2 - (20 cos20)^2) + sqrt(42^2 - (40 cos20)^2) - 60 sin20] / (2 pi cos20)
    # (radii in units of m/2) = 1.6352 (hand evaluation of the textbook formula).
    g = pair_geometry(20, 40, 1e-3, 20 * DEG, 0.0)
    c, s = np.cos(20 * DEG), np.sin(20 * DEG)
    ref = (np.sqrt(22**2 - (20 * c) ** 2) + np.sqrt(42**2 - (40 * c) ** 2) - 60 * s) / (2 * np.pi * c)
    assert ref == pytest.approx(1.6352, abs=1e-4)
    assert g.eps_alpha == pytest.approx(ref, rel=1e-10)


def test_undercut_limit():
    # x_min = 1 - z sin^2(alpha)/2 for the ISO 53 rack (straight flank height
    # 1.25 - 0.38 (1 - sin 20) = 1.0 m): z = 14 needs x >= 0.1814.
    with pytest.raises(ValueError, match="x1"):
        pair_geometry(14, 40, 2e-3, 20 * DEG, 0.0, x1=0.0)
    pair_geometry(14, 40, 2e-3, 20 * DEG, 0.0, x1=0.19, x2=0.0)


def test_pointed_tooth_raises():
    with pytest.raises(ValueError, match="pointed"):
        pair_geometry(12, 40, 2e-3, 20 * DEG, 0.0, x1=1.0, tip_reduction=False)


def test_contact_ratio_below_one_raises():
    g = pair_geometry(20, 40, 2e-3, 20 * DEG, 0.0)
    with pytest.raises(ValueError, match="eps_alpha"):
        pair_geometry(20, 40, 2e-3, 20 * DEG, 0.0, d_a1=g.d1 + 0.6e-3, d_a2=g.d2 + 0.6e-3)


def test_interference_raises():
    # A wheel tip far beyond standard reaches below the pinion's involute form circle.
    with pytest.raises(ValueError, match="d_a2.*interferes"):
        pair_geometry(18, 60, 2e-3, 20 * DEG, 0.0, d_a2=60 * 2e-3 + 2 * 2e-3 * 1.6)


def test_bad_arguments_name_parameter():
    with pytest.raises(ValueError, match="m_n"):
        pair_geometry(20, 40, -1.0, 20 * DEG, 0.0)
    with pytest.raises(ValueError, match="z2"):
        pair_geometry(20, 3, 1e-3, 20 * DEG, 0.0)
