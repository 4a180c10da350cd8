"""Tooth stiffness of spur and helical gear pairs by ISO 6336-1:2019, method B.

The standard works in N/(mm um); this module returns SI values: stiffness per
unit face width in N/m per m (= N/m^2, 1 N/(mm um) = 1e9 N/m^2) and total
stiffness in N/m (per-width value times the face width).

Example
-------
>>> import numpy as np
>>> from mbs_gearbox.gears.involute import pair_geometry
>>> g = pair_geometry(30, 60, 4e-3, np.radians(20), 0.0, b1=0.04, b2=0.04)
>>> s = iso6336_stiffness(g)
>>> round(float(s.c_prime) / 1e9, 2)   # N/(mm um)
13.75
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .involute import PairGeometry

#: Coefficients C1..C9 of ISO 6336-1 eq. for q' (Table "Constants for eq. q'"), mm um/N.
C_Q = (0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182)

N_PER_MM_UM = 1e9  # 1 N/(mm um) in N/m^2


@dataclass(frozen=True)
class Iso6336Stiffness:
    """Tooth stiffness values of ISO 6336-1 method B (SI).

    Attributes
    ----------
    q_prime : float
        Minimum flexibility of a tooth pair [m^2/N] (per unit width).
    c_th_prime : float
        Theoretical single stiffness c'_th [N/m^2].
    c_prime : float
        Single (maximum) stiffness of a tooth pair c' [N/m^2].
    c_gamma_alpha, c_gamma_beta : float
        Mean mesh stiffness per unit width for K_v/K_Halpha and K_Hbeta [N/m^2].
    b : float
        Face width used for the totals [m].
    """

    q_prime: float
    c_th_prime: float
    c_prime: float
    c_gamma_alpha: float
    c_gamma_beta: float
    b: float

    @property
    def single_total(self) -> float:
        """Single-pair stiffness over the face width ``c' b`` [N/m]."""
        return self.c_prime * self.b

    @property
    def mesh_total(self) -> float:
        """Mean mesh stiffness over the face width ``c_gamma_alpha b`` [N/m]."""
        return self.c_gamma_alpha * self.b


def theoretical_single_stiffness(z_n1: float, z_n2: float, x1: float, x2: float) -> float:
    """c'_th = 1/q' of ISO 6336-1 method B for solid steel spur gears [N/m^2].

    ``q' = C1 + C2/zn1 + C3/zn2 + C4 x1 + C5 x1/zn1 + C6 x2 + C7 x2/zn2 + C8 x1^2 + C9 x2^2``
    in mm um/N; ``z_n2 = inf`` gives a rack.
    """
    if z_n1 <= 0 or z_n2 <= 0:
        raise ValueError(f"z_n1, z_n2 must be > 0 (external gears), got {z_n1}, {z_n2}")
    c = C_Q
    q = (
        c[0]
        + c[1] / z_n1
        + c[2] / z_n2
        + c[3] * x1
        + c[4] * x1 / z_n1
        + c[5] * x2
        + c[6] * x2 / z_n2
        + c[7] * x1**2
        + c[8] * x2**2
    )
    return N_PER_MM_UM / q


def iso6336_stiffness(
    geometry: PairGeometry,
    line_load: float | None = None,
    C_M: float = 0.8,
    C_R: float = 1.0,
    K_A: float = 1.0,
    E_ratio: float = 1.0,
) -> Iso6336Stiffness:
    """Single and mesh stiffness of ISO 6336-1:2019 method B.

    Parameters
    ----------
    geometry : PairGeometry
        Gear pair; the basic rack (h_fP, alpha_n) enters C_B.
    line_load : float, optional
        Transverse tangential line load ``F_t K_A / b`` [N/m]; below 100 N/mm
        (1e5 N/m) c' is reduced by ``(F_t K_A / b / 100 N/mm)^0.25``.
        ``None`` means no reduction (line load >= 100 N/mm).
    C_M : float
        Correction factor for the theoretical model (0.8 for solid discs).
    C_R : float
        Gear blank factor (1 for solid discs).
    K_A : float
        Application factor multiplying the line load.
    E_ratio : float
        ``E / E_steel`` for non-steel pairs (ISO: c' scales with E/E_st).

    Returns
    -------
    Iso6336Stiffness
    """
    g = geometry
    # Virtual numbers of teeth of ISO 6336 z_n = z / (cos^2(beta_b) cos(beta)), not the
    # approximation z / cos^3(beta): ISO/TR 6336-30 example 1 (z1 = 17, beta = 15.8 deg) prints
    # z_n1 = 18.905 (z / cos^3(beta) would give 19.08) and its c'_th follows only from the former.
    zn1 = g.z1 / (np.cos(g.beta_b) ** 2 * np.cos(g.beta))
    zn2 = g.z2 / (np.cos(g.beta_b) ** 2 * np.cos(g.beta))
    c_th = theoretical_single_stiffness(zn1, zn2, g.x1, g.x2)
    # Basic-rack factor C_B, identical basic racks on both gears.
    C_B = (1.0 + 0.5 * (1.2 - g.h_fP / g.m_n)) * (1.0 - 0.02 * (20.0 - np.degrees(g.alpha_n)))
    c_p = c_th * C_M * C_R * C_B * np.cos(g.beta) * E_ratio
    if line_load is not None:
        if line_load <= 0:
            raise ValueError(f"line_load must be > 0 [N/m], got {line_load}")
        w = line_load * K_A
        if w < 1e5:
            c_p *= (w / 1e5) ** 0.25
    c_ga = c_p * (0.75 * g.eps_alpha + 0.25)
    return Iso6336Stiffness(
        q_prime=1.0 / c_th, c_th_prime=c_th, c_prime=c_p, c_gamma_alpha=c_ga, c_gamma_beta=0.85 * c_ga, b=g.b
    )
