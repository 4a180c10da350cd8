"""Hertz point and line contact against closed forms and published tables."""

import numpy as np
import pytest

from mbs_gearbox.bearings.hertz import (
    ball_race_curvatures,
    elliptic_contact,
    ellipticity,
    line_contact_constant,
    reduced_modulus,
    roller_constant,
    series_constant,
)

E, NU = 206e9, 0.3


def test_sphere_contact_matches_closed_form_hertz():
    # Johnson, Contact Mechanics (1985), eq. 4.22-4.23: two spheres of radius R1, R2,
    # a = (3 P R / (4 E*))^(1/3), delta = a^2 / R with 1/R = 1/R1 + 1/R2.
    R1, R2, P = 6e-3, 20e-3, 1500.0
    Estar = reduced_modulus(E, NU) / 2
    R = 1 / (1 / R1 + 1 / R2)
    a = (3 * P * R / (4 * Estar)) ** (1 / 3)
    delta = a**2 / R
    c = elliptic_contact(2 / R1 + 2 / R2, 0.0, reduced_modulus(E, NU))
    # exact identity: only floating-point error expected
    assert c.kappa == 1.0
    assert c.a1 * P ** (1 / 3) == pytest.approx(a, rel=1e-12)
    assert c.delta1 * P ** (2 / 3) == pytest.approx(delta, rel=1e-12)
    assert c.stiffness * delta**1.5 == pytest.approx(P, rel=1e-12)


# Timoshenko & Goodier, Theory of Elasticity, 3rd ed. (1970), sec. 140, table of the Hertz
# coefficients m, n versus theta with cos(theta) = |B - A| / (A + B) = F(rho).
TG_TABLE = [
    (30, 2.731, 0.493),
    (40, 2.136, 0.567),
    (50, 1.754, 0.641),
    (60, 1.486, 0.717),
    (70, 1.284, 0.802),
    (80, 1.128, 0.893),
]


@pytest.mark.parametrize("theta, m, n", TG_TABLE)
def test_ellipse_semi_axes_match_timoshenko_goodier_table(theta, m, n):
    k1 = (1 - NU**2) / (np.pi * E)
    sum_rho, P = 150.0, 800.0
    base = (3 * np.pi / 4 * P * 2 * k1 / (sum_rho / 2)) ** (1 / 3)  # a = m * base, b = n * base
    c = elliptic_contact(sum_rho, np.cos(np.deg2rad(theta)), reduced_modulus(E, NU))
    # the table has 3-4 significant digits and was hand computed; 0.5 % covers its rounding
    assert c.a1 * P ** (1 / 3) == pytest.approx(m * base, rel=5e-3)
    assert c.b1 * P ** (1 / 3) == pytest.approx(n * base, rel=5e-3)
    assert c.kappa == pytest.approx(m / n, rel=5e-3)


def test_ellipticity_solves_the_defining_equation_with_exact_integrals():
    from scipy.special import ellipe, ellipk

    for F in (0.1, 0.5, 0.9, 0.95):
        k = ellipticity(F)
        mm = 1 - 1 / k**2
        lhs = ((k**2 + 1) * ellipe(mm) - 2 * ellipk(mm)) / ((k**2 - 1) * ellipe(mm))
        assert lhs == pytest.approx(F, abs=1e-12)


def test_ball_raceway_curvatures_harris_definition():
    # Harris & Kotzalas (2007) eqs. 2.27-2.32 written out by hand for the inner raceway
    D, dm, f = 12.7e-3, 65e-3, 0.52
    g = D / dm
    rho = [2 / D, 2 / D, 2 / D * g / (1 - g), -1 / (f * D)]
    s, F = ball_race_curvatures(D, dm, 0.0, f, "inner")
    assert s == pytest.approx(sum(rho), rel=1e-14)
    assert F == pytest.approx((rho[2] - rho[3]) / sum(rho), rel=1e-14)


def test_palmgren_line_contact_law():
    # Palmgren (1959), Harris & Kotzalas eq. 6.46: delta[mm] = 3.84e-5 Q^0.9 / l^0.8 (steel)
    l_mm, Q = 12.0, 5000.0
    delta = 3.84e-5 * Q**0.9 / l_mm**0.8 * 1e-3
    K = line_contact_constant(l_mm * 1e-3)
    assert K * delta ** (10 / 9) == pytest.approx(Q, rel=1e-12)
    # two equal contacts in series share the load: approach doubles
    assert roller_constant(l_mm * 1e-3) * (2 * delta) ** (10 / 9) == pytest.approx(Q, rel=1e-12)


def test_series_constant_adds_approaches():
    Ka, Kb, Q = 3e10, 5e10, 700.0
    d = (Q / Ka) ** (2 / 3) + (Q / Kb) ** (2 / 3)
    assert series_constant(Ka, Kb, 1.5) * d**1.5 == pytest.approx(Q, rel=1e-12)


def test_bad_arguments_name_the_parameter():
    with pytest.raises(ValueError, match="f="):
        ball_race_curvatures(0.01, 0.05, 0.0, 0.49, "inner")
    with pytest.raises(ValueError, match="race"):
        ball_race_curvatures(0.01, 0.05, 0.0, 0.52, "middle")
    with pytest.raises(ValueError, match="length"):
        line_contact_constant(0.0)
    with pytest.raises(ValueError, match="nu"):
        reduced_modulus(206e9, 0.7)
