"""Loaded tooth contact analysis: STE and mesh-stiffness tables."""

import time

import numpy as np
import pytest

from mbs_gearbox.gears.involute import pair_geometry
from mbs_gearbox.gears.iso6336 import iso6336_stiffness
from mbs_gearbox.gears.ltca import (
    Modifications,
    beam_section_integrals,
    build_mesh_table,
    cantilever_compliance,
    static_transmission_error,
)

DEG = np.pi / 180


def stage1():
    # Seed paper 001, Table 1, stage 1 (alpha_n = 20 deg assumed)
    return pair_geometry(28, 43, 2.5e-3, 20 * DEG, 20 * DEG, -0.0054, 0.2314, 22e-3, 20e-3)


def spur_1p65():
    # Standard spur pair with eps_alpha = 1.647
    return pair_geometry(24, 36, 3e-3, 20 * DEG, 0.0, b1=0.02, b2=0.02)


# --- (a) potential-energy integrals against a closed form ---------------------------
@pytest.mark.parametrize("angle", [0.0, 0.3, np.pi / 2])
def test_cantilever_energy_matches_timoshenko_closed_form(angle):
    # Uniform cantilever (length L, thickness t, unit width), load at the tip,
    # offset y from the axis, inclined by `angle` to the normal of the axis:
    # M(u) = F[(L - u) cos a - y sin a]; Timoshenko beam with shear factor 1/1.2
    # (rectangle, Cowper) and axial compression:
    # 2U/F^2 = [c^2 L^3/3 - c s y L^2 + s^2 y^2 L]/(E I) + 1.2 c^2 L/(G A) + s^2 L/(E A)
    E, nu, L, t, y = 2.1e11, 0.3, 6e-3, 4e-3, 1.5e-3
    u = np.linspace(0.0, L, 20001)
    beam = beam_section_integrals(u, np.full_like(u, t / 2), E, nu)
    c, s = np.cos(angle), np.sin(angle)
    EI, A, G = E * t**3 / 12, t, E / (2 * (1 + nu))
    ref = (c**2 * L**3 / 3 - c * s * y * L**2 + s**2 * y**2 * L) / EI + 1.2 * c**2 * L / (G * A) + s**2 * L / (E * A)
    # trapezoidal rule on a constant integrand is exact; the moment-polynomial
    # terms are integrated exactly by the cumulative moments -> 1e-9
    assert cantilever_compliance(beam, L, y, angle) == pytest.approx(ref, rel=1e-9)


def test_tapered_cantilever_bending_closed_form():
    # Linearly tapered beam of unit width, t(u) = t0 w with w = 1 - u/(2L),
    # tip load normal to the axis; bending part
    # delta_b = int_0^L 12 (L-u)^2 / (E t^3) du. With L - u = L(2w - 1), du = -2L dw:
    # delta_b = 24 L^3/(E t0^3) int_{1/2}^{1} (2w-1)^2 / w^3 dw
    #         = 24 L^3/(E t0^3) [4 ln w + 4/w - 1/(2w^2)]_{1/2}^{1} = 24 L^3 (4 ln 2 - 2.5)/(E t0^3)
    E, L, t0 = 2.0e11, 5e-3, 4e-3
    ref = 24 * L**3 * (4 * np.log(2) - 2.5) / (E * t0**3)
    u = np.linspace(0, L, 40001)
    beam = beam_section_integrals(u, 0.5 * t0 * (1 - u / (2 * L)), E, 0.3)
    bending = cantilever_compliance(beam, L, 0.0, 0.0) - 1.2 * np.trapezoid(1 / ((E / 2.6) * t0 * (1 - u / (2 * L))), u)
    assert bending == pytest.approx(ref, rel=1e-6)


# --- (b) mean LTCA stiffness against ISO 6336-1 (independent empirical reference) ----
@pytest.mark.parametrize(
    "geom", [spur_1p65, stage1, lambda: pair_geometry(30, 60, 4e-3, 20 * DEG, 0.0, b1=0.04, b2=0.04)]
)
def test_mean_stiffness_vs_iso6336(geom):
    g = geom()
    iso = iso6336_stiffness(g)
    F = 200e3 * g.b / np.cos(g.alpha_wt)  # 200 N/mm tangential line load (>= 100 N/mm: no ISO reduction)
    t = build_mesh_table(g, [F], n_positions=128, n_slices=41)
    # ISO 6336-1 c_gamma_alpha is an empirical fit (C_M = 0.8 calibrates the
    # theory to measurements); potential-energy models are reported to differ
    # from it by up to ~20 % (Cooley et al. 2016, Mech. Mach. Theory 105:540,
    # comparison of mesh-stiffness approaches). Tolerance 20 %.
    assert t.mean_stiffness(F) == pytest.approx(iso.mesh_total, rel=0.20)
    if g.beta == 0:
        # single-pair zone of a spur pair vs ISO c' (maximum single stiffness)
        k_single = t.stiffness_at_load(F).min()
        assert k_single == pytest.approx(iso.single_total, rel=0.20)


# --- (c) convergence -----------------------------------------------------------------
def test_convergence_slices_and_positions():
    g = stage1()
    F = 3000.0
    ptp = {n: build_mesh_table(g, [F], 128, n).ste_peak_to_peak(F) for n in (41, 81, 161)}
    assert abs(ptp[161] - ptp[81]) / ptp[161] < 0.01
    ptp_p = {n: build_mesh_table(g, [F], n, 81).ste_peak_to_peak(F) for n in (64, 128, 256)}
    assert abs(ptp_p[256] - ptp_p[128]) / ptp_p[256] < 0.01
    # the mean stiffness converges too
    k = [build_mesh_table(g, [F], 128, n).mean_stiffness(F) for n in (81, 161)]
    assert abs(k[1] - k[0]) / k[1] < 0.01


# --- (d) physical checks -------------------------------------------------------------
def test_tip_relief_lowers_ste_peak_to_peak_at_design_load():
    # Classic result (Harris 1958, Proc. IMechE 172:87, "Harris map"; Tavakoli &
    # Houser 1986, J. Mech. Transm. Autom. Des. 108:86): tip relief about equal
    # to the mean tooth-pair deflection at the design load reduces the STE
    # fluctuation of a spur pair with eps_alpha ~ 1.6 strongly, while at light
    # load the relief itself becomes the dominant STE.
    g = spur_1p65()
    F = 200e3 * g.b / np.cos(g.alpha_wt)
    loads = [0.02 * F, F]
    plain = build_mesh_table(g, loads, 256, 1)
    delta_mean = plain.ste_at_load(F).mean()
    mods = Modifications(
        tip_relief1=delta_mean, tip_length1=0.3 * g.g_alpha, tip_relief2=delta_mean, tip_length2=0.3 * g.g_alpha
    )
    relieved = build_mesh_table(g, loads, 256, 1, mods)
    assert relieved.ste_peak_to_peak(F) < 0.7 * plain.ste_peak_to_peak(F)
    assert relieved.ste_peak_to_peak(loads[0]) > plain.ste_peak_to_peak(loads[0])


def test_ste_periodic_monotone_and_stiffness_positive():
    g = stage1()
    loads = np.array([0.0, 500.0, 1500.0, 4000.0])
    mods = Modifications(tip_relief1=5e-6, tip_length1=1e-3, crowning=4e-6)
    p = np.linspace(0.0, 1.0, 9)
    a, ka = static_transmission_error(g, p, loads, 21, mods)
    b, kb = static_transmission_error(g, p + 3.0, loads, 21, mods)
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(a[0], a[-1], rtol=1e-12)
    assert np.all(ka > 0)
    assert np.all(np.diff(a, axis=1) > 0)  # STE grows with load
    # no-load STE equals the smallest initial separation (crowning + relief >= 0)
    assert np.all(a[:, 0] >= 0)


def test_linear_model_consistency_without_modifications():
    # Without modifications the contact set does not depend on the load, so the
    # STE is exactly F / k(position) (linear compliances).
    g = spur_1p65()
    t = build_mesh_table(g, [1000.0, 4000.0], 64, 1)
    np.testing.assert_allclose(t.ste * t.stiffness, np.broadcast_to(t.load, t.ste.shape), rtol=1e-10)


def test_table_build_is_fast():
    g = stage1()
    t0 = time.perf_counter()
    t = build_mesh_table(
        g,
        np.linspace(200, 4000, 8),
        n_positions=64,
        n_slices=21,
        modifications=Modifications(tip_relief1=5e-6, tip_length1=1e-3, crowning=5e-6),
    )
    assert time.perf_counter() - t0 < 3.0
    assert t.ste.shape == (64, 8) and t.provenance["n_slices"] == 21


def test_bad_arguments():
    g = stage1()
    with pytest.raises(ValueError, match="loads"):
        build_mesh_table(g, [100.0, 50.0])
    with pytest.raises(ValueError, match="tip_length1"):
        Modifications(tip_relief1=1e-6)
    with pytest.raises(ValueError, match="relief_shape"):
        Modifications(relief_shape="cubic")
    t = build_mesh_table(g, [100.0, 200.0], 8, 3)
    with pytest.raises(ValueError, match="load"):
        t.mean_stiffness(1e6)
