"""Hertz contact laws for rolling elements.

Point contact (balls) follows the classical Hertz solution with the exact complete elliptic
integrals (Harris & Kotzalas, *Rolling Bearing Analysis*, 5th ed., 2007, ch. 6; Hamrock &
Dowson, *Ball Bearing Lubrication*, 1981, ch. 3).  Line contact (rollers) uses Palmgren's
load-deflection law ``delta = 3.84e-5 Q^0.9 / l^0.8`` (mm, N; Palmgren, *Ball and Roller
Bearing Engineering*, 1959; quoted in Harris & Kotzalas eq. 6.46).

Examples
--------
>>> k = ball_race_constant(0.0127, 0.065, 0.0, 0.52, "inner")
>>> 1e9 < k < 1e11
True
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

STEEL_E = 206e9
STEEL_NU = 0.3


def reduced_modulus(
    E1: float = STEEL_E, nu1: float = STEEL_NU, E2: float | None = None, nu2: float | None = None
) -> float:
    """Hamrock's effective modulus ``E' = 2 / ((1-nu1^2)/E1 + (1-nu2^2)/E2)`` [Pa]."""
    E2 = E1 if E2 is None else E2
    nu2 = nu1 if nu2 is None else nu2
    if E1 <= 0 or E2 <= 0:
        raise ValueError("E must be > 0 Pa")
    if not (-1.0 < nu1 < 0.5 and -1.0 < nu2 < 0.5):
        raise ValueError("nu must lie in (-1, 0.5)")
    return 2.0 / ((1 - nu1**2) / E1 + (1 - nu2**2) / E2)


def ball_race_curvatures(D: float, d_m: float, alpha: float, f: float, race: str) -> tuple[float, float]:
    """Curvature sum and difference of a ball on a raceway.

    Parameters
    ----------
    D, d_m : float
        Ball and pitch diameter [m].
    alpha : float
        Contact angle [rad].
    f : float
        Groove curvature factor r/D (> 0.5).
    race : {"inner", "outer"}

    Returns
    -------
    sum_rho : float
        Curvature sum [1/m].
    F_rho : float
        Curvature difference F(rho) [-].
    """
    if f <= 0.5:
        raise ValueError(f"groove curvature factor f={f} must be > 0.5")
    gamma = D * np.cos(alpha) / d_m
    rho_ball = 2.0 / D
    if race == "inner":
        rho_race1 = 2.0 / D * gamma / (1.0 - gamma)
    elif race == "outer":
        rho_race1 = -2.0 / D * gamma / (1.0 + gamma)
    else:
        raise ValueError(f"race must be 'inner' or 'outer', got {race!r}")
    rho_race2 = -1.0 / (f * D)
    sum_rho = 2 * rho_ball + rho_race1 + rho_race2
    F_rho = (rho_race1 - rho_race2) / sum_rho
    return float(sum_rho), float(F_rho)


@dataclass(frozen=True)
class EllipticContact:
    """Hertz elliptical contact quantities for a unit load (Q = 1 N).

    ``kappa`` = a/b ellipticity, ``K_e``/``E_e`` the complete elliptic integrals of the first
    and second kind, ``a1``, ``b1`` semi-axes [m] and ``delta1`` approach [m] at Q = 1 N; at
    load Q they scale with Q^(1/3), Q^(1/3) and Q^(2/3).
    """

    kappa: float
    K_e: float
    E_e: float
    a1: float
    b1: float
    delta1: float

    @property
    def stiffness(self) -> float:
        """Load-deflection constant K in Q = K delta^1.5 [N/m^1.5]."""
        return self.delta1**-1.5


def ellipticity(F_rho: float) -> float:
    """Solve F(rho) = ((k^2+1) E - 2 K) / ((k^2-1) E) for the ellipticity k = a/b >= 1.

    Uses the exact complete elliptic integrals with modulus e^2 = 1 - 1/k^2 (SciPy's
    parameter m).
    """
    if not 0.0 <= F_rho < 1.0:
        raise ValueError(f"curvature difference F(rho)={F_rho} must lie in [0, 1)")
    if F_rho < 1e-12:
        return 1.0

    def residual(k: float) -> float:
        m = 1.0 - 1.0 / k**2
        Ee = ellipe(m)
        return ((k**2 + 1) * Ee - 2 * ellipk(m)) / ((k**2 - 1) * Ee) - F_rho

    return brentq(residual, 1.0 + 1e-9, 1e4, xtol=1e-13, rtol=1e-14)


def elliptic_contact(sum_rho: float, F_rho: float, E_prime: float) -> EllipticContact:
    """Hertz point contact for given curvature sum/difference and effective modulus E'.

    Formulas of Hamrock & Dowson (1981) eqs. 3.35-3.40 with R = 1/sum_rho:
    ``a = (6 k^2 E W R / (pi E'))^(1/3)``, ``b = (6 E W R / (pi k E'))^(1/3)``,
    ``delta = K (9/(2 E R) (W/(pi k E'))^2)^(1/3)``.
    """
    if sum_rho <= 0:
        raise ValueError("curvature sum must be > 0 (conforming contact)")
    kappa = ellipticity(F_rho)
    m = 1.0 - 1.0 / kappa**2
    K_e = float(ellipk(m))
    E_e = float(ellipe(m))
    R = 1.0 / sum_rho
    a1 = (6 * kappa**2 * E_e * R / (np.pi * E_prime)) ** (1 / 3)
    b1 = (6 * E_e * R / (np.pi * kappa * E_prime)) ** (1 / 3)
    delta1 = K_e * (9 / (2 * E_e * R) * (1 / (np.pi * kappa * E_prime)) ** 2) ** (1 / 3)
    return EllipticContact(float(kappa), K_e, E_e, float(a1), float(b1), float(delta1))


def ball_race_constant(
    D: float, d_m: float, alpha: float, f: float, race: str, E: float = STEEL_E, nu: float = STEEL_NU
) -> float:
    """Load-deflection constant K [N/m^1.5] of one ball-raceway contact, Q = K delta^1.5."""
    s, F = ball_race_curvatures(D, d_m, alpha, f, race)
    return elliptic_contact(s, F, reduced_modulus(E, nu)).stiffness


def series_constant(K_a: float, K_b: float, exponent: float) -> float:
    """Constant of two contacts in series that share the load: Q = K delta^n."""
    return (K_a ** (-1 / exponent) + K_b ** (-1 / exponent)) ** (-exponent)


def ball_constant(
    D: float, d_m: float, alpha: float, f_i: float, f_o: float, E: float = STEEL_E, nu: float = STEEL_NU
) -> float:
    """Total ball constant K_n (inner + outer contact in series) [N/m^1.5]."""
    K_i = ball_race_constant(D, d_m, alpha, f_i, "inner", E, nu)
    K_o = ball_race_constant(D, d_m, alpha, f_o, "outer", E, nu)
    return series_constant(K_i, K_o, 1.5)


_PALMGREN_C = 3.84e-5  # mm^1.7 / N^0.9, steel on steel


def line_contact_constant(length: float, E: float = STEEL_E, nu: float = STEEL_NU) -> float:
    """Palmgren line-contact constant K_line [N/m^(10/9)] of one roller-raceway contact.

    Palmgren's law is empirical for steel; other materials are scaled with the compliance
    ratio ``(E'_steel / E')^0.9`` (assumption: approach proportional to (Q/E')^0.9).

    Parameters
    ----------
    length : float
        Effective contact length [m].
    """
    if length <= 0:
        raise ValueError(f"roller effective length={length} must be > 0 m")
    ratio = reduced_modulus(STEEL_E, STEEL_NU) / reduced_modulus(E, nu)
    # delta[mm] = C ratio^0.9 Q^0.9 / l[mm]^0.8  ->  Q = (delta/(C ratio^0.9) l^0.8)^(10/9)
    K_mm = (length * 1e3) ** (0.8 * 10 / 9) / (_PALMGREN_C * ratio**0.9) ** (10 / 9)
    return K_mm * 1e3 ** (10 / 9)  # N/mm^(10/9) -> N/m^(10/9)


def roller_constant(length: float, E: float = STEEL_E, nu: float = STEEL_NU) -> float:
    """Total roller constant (inner + outer line contact in series) [N/m^(10/9)]."""
    K = line_contact_constant(length, E, nu)
    return series_constant(K, K, 10 / 9)
