"""Bearing and gear physics against worked examples with published numbers.

Sources (all numbers below are copied from these texts; none comes from the code under test):

[AMES]  AMES Web (amesweb.info), "Example - Contact Stresses in a Steel Ball Bearing",
        http://www.amesweb.info/HertzianContact/ContactStressesSteelBallBearing.aspx
        (textbook problem with 12 balls, P = 5 P0 / n = 1500 N on the topmost ball, solved with
        their "Contact Calculations of Sphere in Circular Race" calculator). Quoted:
        "Material properties of balls and race E=210 GPa, v=0.29" ... "Radius of ball R1 4.90 mm",
        "Inner race radius R2 5 mm", "Inner race radius R3 25 mm", "Maximum load on a bearing
        ball P 1500 N"; results: "Maximum Hertzian contact pressure p_max 2193.6 MPa",
        "Rigid distance of approach of contacting bodies d 0.012 mm", "Semimajor axis of contact
        ellipse a 2.101", "Semiminor axis of contact ellipse b 0.156" (mm).

[TR22]  ISO/TR 6336-30:2022, Annex A "Example 1 detailed calculation", Table A.1 "Gear geometry"
        (p. 43) and A.6 "Supplementary calculations" (p. 45-46), as transcribed value by value in
        github.com/tkuhn39/semesterthesis, file
        20_code/10_gearcore/src/gearcore/data/worked_examples/iso_tr_6336_30_2022_annex_a_example_1.yaml
        (commit 6ec7e2aec7228c7a8fd636a284fc9849042a9c82). Inputs quoted: "z_1 = 17", "z_2 = 103",
        "m_n = 8", "alpha_n = 20,00°", "beta = 15,8°", "b = 100 mm", "a = 500 mm",
        "x_1 = (0,145 22)" (derived from a), "x_2 = 0", "d_a1 = 159,66 mm", "d_a2 = 872,35 mm",
        "h_fP2 = 1,4 m_n = 11,2 mm", "rho_fP2 = 0,39 m_n = 3,12 mm". Results quoted in the tests.

[TR17]  ISO/TR 6336-30:2017, calculation example 1 (same gear pair), reference column of the
        method ``example_01`` in github.com/gfsReboucas/Drivetrain, file ISO_6336.m ("EXAMPLE_01
        runs the first calculation example from" ISO/TR 6336-30:2017). Inputs there:
        ``'x', [0.145 0.0]``, ``'a_w', 500.0``, ``T_1 = 9.0e3`` N m, ``K_A = 1``. Quoted reference
        values: "'Nominal tangential load, [N]' 'F_t' ... 127352.0", "'Virtual number of teeth for
        pinion' 'z_n1' ... 18.905", "... wheel 'z_n2' ... 114.543", "'Single stiffness,
        [N/(mm-um)]' 'c''' ... 12.37047", "'Theoretical single stiffness, [N/(mm-um)]' ...
        17.85584", "'Mesh stiffness, [N/(mm-um)]' 'c_gamma_alpha' ... 17.46485",
        "'c_gamma_beta' ... 14.84512".

Not found in a citable text in this workspace (therefore not tested here): a full-bearing
load-distribution worked example (Harris & Kotzalas 209/218 bearing, Hamrock & Anderson
NASA RP-1105, Ricci 2009 218 bearing: only the first page of each was retrievable), tabulated
Brewe & Hamrock (1977) values, and a published potential-energy / LTCA mesh-stiffness curve
(Yang & Lin, Tian, Chaari, Kiekbusch) with numbers -- so the LTCA peak-to-peak stiffness has
no published reference here.
"""

import numpy as np
import pytest

from mbs_gearbox.bearings.hertz import ball_race_curvatures, elliptic_contact, reduced_modulus
from mbs_gearbox.gears.involute import pair_geometry
from mbs_gearbox.gears.iso6336 import iso6336_stiffness
from mbs_gearbox.gears.ltca import build_mesh_table

DEG = np.pi / 180
NMMUM = 1e9  # 1 N/(mm um) in N/m^2


# --------------------------------------------------------------------------------------------
# (1) Ball-raceway Hertz contact [AMES]
# --------------------------------------------------------------------------------------------
def ames_inner_contact():
    # Ball radius 4.90 mm -> D = 9.8 mm; groove radius 5 mm -> f = 5 / 9.8; the inner race
    # radius at the contact, 25 mm, is d_m/2 - D/2 (alpha = 0) -> d_m = 2 (25 + 4.9) mm.
    D = 9.8e-3
    s, F = ball_race_curvatures(D, 2 * (25e-3 + 4.9e-3), 0.0, 5.0 / 9.8, "inner")
    return elliptic_contact(s, F, reduced_modulus(210e9, 0.29))


def test_ball_inner_race_contact_ellipse_and_pressure_ames():
    Q = 1500.0
    c = ames_inner_contact()
    a = c.a1 * Q ** (1 / 3)
    b = c.b1 * Q ** (1 / 3)
    p_max = 1.5 * Q / (np.pi * a * b)
    # Our values: a = 2.0929 mm, b = 0.15585 mm, p_max = 2195.7 MPa. 1 % (brief); the
    # reference prints 4 resp. 3 significant digits, finer than the tolerance.
    assert a == pytest.approx(2.101e-3, rel=0.01)
    assert b == pytest.approx(0.156e-3, rel=0.01)
    assert p_max == pytest.approx(2193.6e6, rel=0.01)


def test_ball_inner_race_approach_ames():
    # Load-deflection: the reference prints the approach with two significant digits,
    # "d 0.012 mm", i.e. 0.0115 <= d < 0.0125 mm (half a unit of the last digit, +-4 %; the
    # 1 % of the brief cannot be resolved from this print). Ours: 0.011904 mm.
    Q = 1500.0
    delta = ames_inner_contact().delta1 * Q ** (2 / 3)
    assert 0.0115e-3 <= delta < 0.0125e-3
    # Hertz scaling delta ~ Q^(2/3) of the same constant (load-deflection law Q = K delta^1.5)
    assert ames_inner_contact().stiffness * delta**1.5 == pytest.approx(Q, rel=1e-12)


# --------------------------------------------------------------------------------------------
# (3) ISO/TR 6336-30 example 1: geometry [TR22] and ISO 6336-1 stiffness [TR17]
# --------------------------------------------------------------------------------------------
def tr_example_1(x1=0.14522):
    return pair_geometry(
        17,
        103,
        8e-3,
        20 * DEG,
        15.8 * DEG,
        x1=x1,
        x2=0.0,
        b1=0.1,
        b2=0.1,
        d_a1=159.66e-3,
        d_a2=872.35e-3,
        h_f_coef=1.4,
        rho_f_coef=0.39,
    )


MM, DEGREE = 1e3, 1 / DEG
# (attribute, scale to the printed unit, printed value [TR22 A.6], printed decimals)
TR22_RESULTS = [
    ("u", 1.0, 6.05882, 5),  # "Gear ratio u 6,058 82"
    ("m_t", MM, 8.31412, 5),  # "Transverse module m_t 8,314 12 mm"
    ("d1", MM, 141.340, 3),  # "Reference diameter d 141,340 mm"
    ("d2", MM, 856.355, 3),  #   "856,355 mm"
    ("alpha_t", DEGREE, 20.720, 3),  # "Transverse pressure angle alpha_t 20,720°"
    ("alpha_wt", DEGREE, 21.066, 3),  # "Transverse working pressure angle alpha_wt 21,066°"
    ("d_b1", MM, 132.199, 3),  # "Base diameter d_b 132,199 mm"
    ("d_b2", MM, 800.968, 3),  #   "800,968 mm"
    ("beta_b", DEGREE, 14.825, 3),  # "Base helix angle beta_b 14,825°"
    ("d_w1", MM, 141.667, 3),  # "Working pitch diameter d_w 141,667 mm"
    ("d_w2", MM, 858.333, 3),  #   "858,333 mm"
    ("p_bt", MM, 24.430, 3),  # "Transverse base pitch p_bt 24,430 mm"
    ("g_alpha", MM, 37.845, 3),  # "Length of line of contact g_alpha 37,845 mm"
    ("eps_alpha", 1.0, 1.54909, 5),  # "Transverse contact ratio epsilon_alpha 1,549 09"
    ("eps_beta", 1.0, 1.08337, 5),  # "Overlap ratio epsilon_beta 1,083 37"
    ("eps_gamma", 1.0, 2.63246, 5),  # "Total contact ratio epsilon_gamma 2,632 46"
]


@pytest.mark.parametrize("name, scale, printed, decimals", TR22_RESULTS, ids=[r[0] for r in TR22_RESULTS])
def test_iso_tr_6336_30_example_1_geometry(name, scale, printed, decimals):
    # Tolerance: half a unit of the last printed digit (the example's precision). All our
    # values lie within 0.93 of that half unit.
    g = tr_example_1()
    assert getattr(g, name) * scale == pytest.approx(printed, abs=0.5 * 10.0**-decimals)


def test_iso_tr_6336_30_example_1_centre_distance():
    # Table A.1: "a = 500 mm" given, x_1 = (0,145 22) printed as derived from it; our
    # centre distance from x_1 + x_2 must return it. x_1 is printed to 5 decimals, which
    # moves a_w by < 4e-5 mm; tolerance 1e-3 mm (the print of "500 mm").
    assert tr_example_1().a_w * MM == pytest.approx(500.0, abs=1e-3)


def test_iso_6336_1_stiffness_of_example_1():
    # [TR17] evaluates q' with x_1 = 0.145 (input 'x', [0.145 0.0]); the line load
    # F_t K_A / b = 127352 N / 100 mm = 1273.5 N/mm >= 100 N/mm, so c' is not reduced.
    line_load = 127352.0 / 0.1  # N/m
    s = iso6336_stiffness(tr_example_1(x1=0.145), line_load=line_load)
    # Published values carry 5 decimals: tolerance half a unit of the last digit.
    # (Before the virtual-number fix in iso6336.py, z_n = z/cos^3(beta) gave c'_th = 17.8842,
    # 1.6e-3 too high: the example prints z_n1 = 18.905, z_n2 = 114.543 = z/(cos^2 beta_b cos beta).)
    assert s.c_th_prime / NMMUM == pytest.approx(17.85584, abs=5e-6)
    assert s.c_prime / NMMUM == pytest.approx(12.37047, abs=5e-6)


def test_iso_6336_1_mesh_stiffness_of_example_1():
    # c_gamma_alpha = c' (0.75 eps_alpha + 0.25) with the eps_alpha of a = 500 mm. The ratio of
    # the two printed values isolates that factor: both print 7 significant digits, so the
    # ratio is known to 7e-7 relative -> tolerance 1e-6.
    g = tr_example_1()
    s = iso6336_stiffness(g, line_load=127352.0 / 0.1)
    assert s.c_gamma_alpha / s.c_prime == pytest.approx(17.46485 / 12.37047, rel=1e-6)
    # Absolute values at the centre-distance-consistent x_1 = 0.14522: the example evaluated
    # q' at x_1 = 0.145, which changes c' by 4.3e-5 relative; tolerance 1e-4.
    assert s.c_gamma_alpha / NMMUM == pytest.approx(17.46485, rel=1e-4)
    assert s.c_gamma_beta / NMMUM == pytest.approx(14.84512, rel=1e-4)


# --------------------------------------------------------------------------------------------
# (2) LTCA mean mesh stiffness against the published ISO c_gamma_alpha of example 1 [TR17]
# --------------------------------------------------------------------------------------------
def test_ltca_mean_mesh_stiffness_vs_iso_tr_example_1():
    g = tr_example_1()
    # F_t = 127352 N at the reference circle [TR17]; LTCA load is along the transverse line
    # of action, F_bt = T_1 / r_b1 = F_t d_1 / d_b1 = F_t / cos(alpha_t).
    F_bt = 127352.0 / np.cos(g.alpha_t)
    t = build_mesh_table(g, [F_bt], n_positions=64, n_slices=41)
    # Same definition on both sides: mean of dF_bt / d(approach along the transverse line of
    # action) per unit face width, N/(mm um) (ISO c_gamma_alpha is the mean mesh stiffness per
    # unit face width in the transverse plane). The example's tip relief C_a = 70 um is left
    # out: c_gamma_alpha of ISO 6336-1 does not depend on it.
    k_mean = t.mean_stiffness(F_bt) / g.b / NMMUM  # ours: 18.55
    # 20 % (brief): ISO's C_M = 0.8 calibrates the potential-energy-like theory to measured
    # stiffness, and potential-energy models scatter by up to ~20 % around it.
    assert k_mean == pytest.approx(17.46485, rel=0.20)


# --------------------------------------------------------------------------------------------
# (4) The same example through a model file and the `info --json` command
# --------------------------------------------------------------------------------------------
def test_iso_tr_6336_30_example_1_through_the_model_file():
    """ISO/TR 6336-30 example 1 as a user enters it (tests/data/gears/iso_tr_6336_30_example_1.toml: the
    example's gears, a = 500 mm, the basic rack h_fP = 1.4 m_n, rho_fP = 0.39 m_n and T_1 = 9000 N m through the
    load torque T_2 = T_1 z_2 / z_1), read back from ``mbs-gearbox info --json``.

    Catches a rack key that does not reach the ISO 21771 geometry or C_B (the default rack h_fP = 1.25 m_n gives
    c' and c_gamma_alpha 8.3 % high), a wrong line load from the model's torque (F_t at the reference circle,
    [TR17] 127352 N / 100 mm), and a centre distance or profile shift lost between file and geometry.
    Tolerances from the issue: c' 0.1 %, c_gamma_alpha 0.5 %; the ISO printed values [TR17] above."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    path = Path(__file__).parent / "data" / "gears" / "iso_tr_6336_30_example_1.toml"
    out = subprocess.run(
        [sys.executable, "-m", "mbs_gearbox", "info", "--json", str(path)], capture_output=True, text=True, check=True
    )
    e = json.loads(out.stdout)["gear_pairs"]["example_1"]
    assert e["basic_rack"]["dedendum_h_fP_m"] == pytest.approx(11.2e-3, rel=1e-12)  # "h_fP2 = 1,4 m_n = 11,2 mm"
    assert e["basic_rack"]["root_radius_rho_fP_m"] == pytest.approx(3.12e-3, rel=1e-12)  # "rho_fP2 = 3,12 mm"
    assert e["working_centre_distance_m"] * MM == pytest.approx(500.0, abs=1e-3)
    assert e["total_contact_ratio"] == pytest.approx(2.63246, abs=5e-6)  # [TR22] A.6
    assert e["iso6336_line_load_N_per_m"] == pytest.approx(127352.0 / 0.1, rel=1e-5)  # [TR17] F_t / b
    assert e["iso6336_single_stiffness_N_per_mm_um"] == pytest.approx(12.37047, rel=1e-3)
    assert e["iso6336_mesh_stiffness_c_gamma_alpha_N_per_mm_um"] == pytest.approx(17.46485, rel=5e-3)
