"""ISO 6336-1:2019 method B tooth stiffness.

No published worked example with c' / c_gamma values could be retrieved in
this workspace (ISO/TR 6336-30 is not available here). The tests therefore
check (1) the standard's coefficient formula against values computed by hand
in the comments from the standard's table of C1..C9, and (2) the guide values
c' ~ 14 and c_gamma ~ 20 N/(mm um) that ISO 6336-1 / DIN 3990 quote for solid
steel spur gears with the standard basic rack.
"""

import numpy as np
import pytest

from mbs_gearbox.gears.involute import pair_geometry
from mbs_gearbox.gears.iso6336 import iso6336_stiffness, theoretical_single_stiffness

DEG = np.pi / 180
NMMUM = 1e9  # N/(mm um) in N/m^2


def test_q_prime_hand_calculation_spur():
    # z = 30/60, x = 0: q' = 0.04723 + 0.15551/30 + 0.25791/60
    #                      = 0.04723 + 0.0051837 + 0.0042985 = 0.0567122 mm um/N
    # c'_th = 17.6329 N/(mm um); C_B = [1 + 0.5(1.2 - 1.25)] [1 - 0] = 0.975
    # c' = 17.6329 * 0.8 * 1 * 0.975 * cos 0 = 13.754 N/(mm um)
    g = pair_geometry(30, 60, 4e-3, 20 * DEG, 0.0, b1=0.04, b2=0.04)
    s = iso6336_stiffness(g)
    assert s.c_th_prime / NMMUM == pytest.approx(17.6329, rel=1e-4)
    assert s.c_prime / NMMUM == pytest.approx(13.754, rel=1e-4)
    # c_gamma_alpha = c' (0.75 eps_alpha + 0.25), c_gamma_beta = 0.85 c_gamma_alpha
    assert s.c_gamma_alpha == pytest.approx(s.c_prime * (0.75 * g.eps_alpha + 0.25), rel=1e-12)
    assert s.c_gamma_beta == pytest.approx(0.85 * s.c_gamma_alpha, rel=1e-12)
    assert s.mesh_total == pytest.approx(s.c_gamma_alpha * 0.04, rel=1e-12)


def test_guide_values_of_the_standard():
    # ISO 6336-1 (and DIN 3990-1) guide values for solid steel spur gears of
    # the standard rack: c' ~ 14 N/(mm um), c_gamma ~ 20 N/(mm um). They are
    # rounded single-figure guide values; 10 % tolerance.
    g = pair_geometry(30, 60, 4e-3, 20 * DEG, 0.0, b1=0.04, b2=0.04)
    s = iso6336_stiffness(g)
    assert s.c_prime / NMMUM == pytest.approx(14.0, rel=0.1)
    assert s.c_gamma_alpha / NMMUM == pytest.approx(20.0, rel=0.1)


def test_profile_shift_terms_hand_calculation():
    # z_n = z / cos^3(beta); stage 1 of seed paper 001: z = 28/43, beta = 20 deg,
    # x = -0.0054/0.2314. cos^3(20 deg) = 0.829785 -> z_n1 = 33.7437, z_n2 = 51.8209
    # q' = 0.04723 + 0.15551/33.7437 + 0.25791/51.8209 - 0.00635(-0.0054)
    #      - 0.11654(-0.0054)/33.7437 - 0.00193(0.2314) - 0.24188(0.2314)/51.8209
    #      + 0.00529(0.0054^2) + 0.00182(0.2314^2)
    #    = 0.04723 + 0.0046085 + 0.0049770 + 0.0000343 + 0.0000186 - 0.0004466
    #      - 0.0010801 + 0.0000002 + 0.0000975 = 0.0554394 mm um/N
    c = theoretical_single_stiffness(28 / np.cos(20 * DEG) ** 3, 43 / np.cos(20 * DEG) ** 3, -0.0054, 0.2314)
    assert 1e9 / c == pytest.approx(0.0554394, rel=2e-5)
    g = pair_geometry(28, 43, 2.5e-3, 20 * DEG, 20 * DEG, -0.0054, 0.2314, 22e-3, 20e-3)
    s = iso6336_stiffness(g)

    # the standard's virtual teeth z_n = z / (cos^2 beta_b cos beta) (ISO/TR 6336-30 example 1 prints
    # z_n1 = 18.905, see test_published_references.py); c' = c_th 0.8 * 0.975 * cos(20 deg)
    def zn(z):
        return z / (np.cos(g.beta_b) ** 2 * np.cos(g.beta))

    c_v = theoretical_single_stiffness(zn(28), zn(43), -0.0054, 0.2314)
    assert s.c_prime == pytest.approx(c_v * 0.8 * 0.975 * np.cos(20 * DEG), rel=1e-12)


def test_small_line_load_correction():
    # ISO 6336-1: for F_t K_A / b < 100 N/mm, c' is multiplied by (F_t K_A / b / 100)^0.25
    g = pair_geometry(30, 60, 4e-3, 20 * DEG, 0.0, b1=0.04, b2=0.04)
    full = iso6336_stiffness(g)
    low = iso6336_stiffness(g, line_load=50e3)  # 50 N/mm
    assert low.c_prime / full.c_prime == pytest.approx(0.5**0.25, rel=1e-12)
    assert iso6336_stiffness(g, line_load=150e3).c_prime == pytest.approx(full.c_prime)
    with pytest.raises(ValueError, match="line_load"):
        iso6336_stiffness(g, line_load=-1.0)
