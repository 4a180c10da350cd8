"""Involute geometry of external cylindrical (spur and helical) gear pairs.

Formulae follow ISO 21771:2007 (cylindrical involute gears and gear pairs,
concepts and geometry). All lengths in metres, angles in radians.

Example
-------
>>> import numpy as np
>>> g = pair_geometry(28, 43, 2.5e-3, np.radians(20), np.radians(20),
...                   x1=-0.0054, x2=0.2314, b1=22e-3, b2=20e-3)
>>> round(float(g.a_w) * 1e3, 1)
95.0
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq


def inv(alpha: np.ndarray | float) -> np.ndarray | float:
    """Involute function ``inv(a) = tan(a) - a``."""
    return np.tan(alpha) - alpha


def inv_inverse(value: float) -> float:
    """Pressure angle ``a`` in [0, pi/2) with ``inv(a) = value`` (``value >= 0``)."""
    if value < 0.0:
        raise ValueError(f"inv_inverse: value must be >= 0, got {value}")
    if value == 0.0:
        return 0.0
    # inv is monotone on [0, pi/2); the bracket upper end makes inv huge.
    return brentq(lambda a: inv(a) - value, 0.0, np.pi / 2 - 1e-9, xtol=1e-15)


@dataclass(frozen=True)
class PairGeometry:
    """Geometry of an external involute gear pair (index 1 pinion, 2 wheel).

    Attributes are SI (m, rad). ``rho_*`` are roll lengths along the
    transverse line of action measured from the tangency point T1 on the
    pinion base circle (ISO 21771 points A, E and the form points).
    """

    z1: int
    z2: int
    m_n: float
    alpha_n: float
    beta: float
    x1: float
    x2: float
    b1: float
    b2: float
    m_t: float
    alpha_t: float
    beta_b: float
    d1: float
    d2: float
    d_b1: float
    d_b2: float
    d_a1: float
    d_a2: float
    d_f1: float
    d_f2: float
    d_Ff1: float
    d_Ff2: float
    alpha_wt: float
    a: float
    a_w: float
    beta_w: float
    p_bt: float
    g_alpha: float
    eps_alpha: float
    eps_beta: float
    eps_gamma: float
    u: float
    mesh_frequency_per_rpm: float
    rho_A: float
    rho_E: float
    T1T2: float
    h_fP: float
    rho_fP: float

    @property
    def b(self) -> float:
        """Common (effective) face width ``min(b1, b2)`` [m]."""
        return min(self.b1, self.b2)

    @property
    def r_b1(self) -> float:
        return 0.5 * self.d_b1

    @property
    def r_b2(self) -> float:
        return 0.5 * self.d_b2

    @property
    def d_w1(self) -> float:
        """Working pitch diameter of the pinion [m]."""
        return 2.0 * self.a_w / (1.0 + self.u)

    @property
    def d_w2(self) -> float:
        return 2.0 * self.a_w * self.u / (1.0 + self.u)


def _tooth_half_angle(
    d: float, d_b: float, m_t: float, x: float, alpha_n: float, alpha_t: float, r: np.ndarray | float
) -> np.ndarray | float:
    """Half tooth-thickness angle at radius ``r`` on the involute (transverse)."""
    s_t = m_t * (0.5 * np.pi + 2.0 * x * np.tan(alpha_n))
    alpha_r = np.arccos(np.clip(0.5 * d_b / r, -1.0, 1.0))
    return s_t / d + inv(alpha_t) - inv(alpha_r)


def pair_geometry(
    z1: int,
    z2: int,
    m_n: float,
    alpha_n: float,
    beta: float,
    x1: float = 0.0,
    x2: float = 0.0,
    b1: float = 0.02,
    b2: float = 0.02,
    d_a1: float | None = None,
    d_a2: float | None = None,
    d_f1: float | None = None,
    d_f2: float | None = None,
    h_a_coef: float = 1.0,
    h_f_coef: float = 1.25,
    rho_f_coef: float = 0.38,
    tip_reduction: bool = True,
) -> PairGeometry:
    """Compute the geometry of an external involute gear pair (ISO 21771).

    Parameters
    ----------
    z1, z2 : int
        Numbers of teeth of pinion and wheel (``z1 <= z2`` not required).
    m_n : float
        Normal module [m].
    alpha_n : float
        Normal pressure angle of the basic rack [rad].
    beta : float
        Reference helix angle magnitude [rad], ``0 <= beta < pi/2``; the hand is
        handled by the mesh-force functions.
    x1, x2 : float
        Profile shift coefficients [-].
    b1, b2 : float
        Face widths [m].
    d_a1, d_a2, d_f1, d_f2 : float, optional
        Tip and root diameters [m]; default from the basic rack.
    h_a_coef, h_f_coef : float
        Addendum and dedendum coefficients of the basic rack (default 1.0/1.25).
    rho_f_coef : float
        Root fillet radius coefficient of the basic rack (ISO 53 profile A: 0.38).
    tip_reduction : bool
        Apply the ISO 21771 tip-diameter reduction ``k m_n`` that keeps the
        standard bottom clearance at the working centre distance.

    Returns
    -------
    PairGeometry

    Raises
    ------
    ValueError
        For undercut, pointed teeth, contact ratio < 1 or involute interference,
        naming the offending parameter.
    """
    for name, val in (("z1", z1), ("z2", z2)):
        if int(val) != val or val < 5:
            raise ValueError(f"{name} must be an integer >= 5, got {val}")
    if not m_n > 0:
        raise ValueError(f"m_n must be > 0 [m], got {m_n}")
    if not 0 < alpha_n < np.radians(45):
        raise ValueError(f"alpha_n must be in (0, 45 deg) [rad], got {alpha_n}")
    if not 0 <= beta < np.radians(60):
        raise ValueError(f"beta must be in [0, 60 deg) [rad] (magnitude), got {beta}")
    for name, val in (("b1", b1), ("b2", b2)):
        if not val > 0:
            raise ValueError(f"{name} must be > 0 [m], got {val}")

    m_t = m_n / np.cos(beta)
    alpha_t = np.arctan(np.tan(alpha_n) / np.cos(beta))
    beta_b = np.arcsin(np.sin(beta) * np.cos(alpha_n))
    d1, d2 = z1 * m_t, z2 * m_t
    d_b1, d_b2 = d1 * np.cos(alpha_t), d2 * np.cos(alpha_t)
    a = 0.5 * (d1 + d2)
    inv_wt = inv(alpha_t) + 2.0 * np.tan(alpha_n) * (x1 + x2) / (z1 + z2)
    alpha_wt = inv_inverse(float(inv_wt))
    a_w = a * np.cos(alpha_t) / np.cos(alpha_wt)
    # ISO 21771: centre-distance modification y and tip shortening k (>= 0 only)
    y = (a_w - a) / m_n
    k = max(x1 + x2 - y, 0.0) if tip_reduction else 0.0
    d_a1 = d1 + 2 * m_n * (h_a_coef + x1 - k) if d_a1 is None else d_a1
    d_a2 = d2 + 2 * m_n * (h_a_coef + x2 - k) if d_a2 is None else d_a2
    d_f1 = d1 - 2 * m_n * (h_f_coef - x1) if d_f1 is None else d_f1
    d_f2 = d2 - 2 * m_n * (h_f_coef - x2) if d_f2 is None else d_f2

    # Undercut: the straight flank of the rack (height h_fP - rho_fP(1 - sin a_n))
    # must not pass the interference point of the generating pitch line.
    h_lin = h_f_coef - rho_f_coef * (1.0 - np.sin(alpha_n))
    for name, z, x in (("x1", z1, x1), ("x2", z2, x2)):
        x_min = h_lin - z * np.sin(alpha_t) ** 2 / (2.0 * np.cos(beta))
        if x < x_min - 1e-12:
            raise ValueError(f"{name} = {x:.4f} gives undercut for z = {z}: need {name} >= {x_min:.4f}")

    # Form (start of involute) diameters from the generating rack.
    d_Ff = []
    for z, x, d, d_b in ((z1, x1, d1, d_b1), (z2, x2, d2, d_b2)):
        rho_F = 0.5 * d * np.sin(alpha_t) - (h_lin - x) * m_n / np.sin(alpha_t)
        d_Ff.append(np.sqrt(d_b**2 + (2 * max(rho_F, 0.0)) ** 2))
    d_Ff1, d_Ff2 = d_Ff

    for name, d_a, d_b, d, x in (("d_a1", d_a1, d_b1, d1, x1), ("d_a2", d_a2, d_b2, d2, x2)):
        if d_a <= d_b:
            raise ValueError(f"{name} = {d_a:.6g} m must exceed the base diameter {d_b:.6g} m")
        psi_a = _tooth_half_angle(d, d_b, m_t, x, alpha_n, alpha_t, 0.5 * d_a)
        beta_a = np.arctan(np.tan(beta) * d_a / d)
        s_an = d_a * psi_a * np.cos(beta_a)
        if s_an <= 0.0:
            raise ValueError(
                f"{name} = {d_a:.6g} m: pointed tooth (normal tip thickness {s_an:.3g} m <= 0); reduce {name} or x"
            )
        if s_an < 0.2 * m_n:
            warnings.warn(f"{name}: normal tip thickness {s_an * 1e3:.3f} mm < 0.2 m_n", stacklevel=2)

    T1T2 = a_w * np.sin(alpha_wt)
    rho_E = np.sqrt((0.5 * d_a1) ** 2 - (0.5 * d_b1) ** 2)
    rho_A = T1T2 - np.sqrt((0.5 * d_a2) ** 2 - (0.5 * d_b2) ** 2)
    # Interference: contact must start above the base circle and above the form
    # circle of the generated involute on each gear.
    rho_Ff1 = np.sqrt(max((0.5 * d_Ff1) ** 2 - (0.5 * d_b1) ** 2, 0.0))
    rho_Ff2 = np.sqrt(max((0.5 * d_Ff2) ** 2 - (0.5 * d_b2) ** 2, 0.0))
    if rho_A < rho_Ff1 - 1e-12:
        raise ValueError(
            f"d_a2 = {d_a2:.6g} m: wheel tip interferes below the pinion involute form circle "
            f"(start of contact roll {rho_A:.4g} m < form roll {rho_Ff1:.4g} m)"
        )
    if T1T2 - rho_E < rho_Ff2 - 1e-12:
        raise ValueError(f"d_a1 = {d_a1:.6g} m: pinion tip interferes below the wheel involute form circle")

    g_alpha = rho_E - rho_A
    p_bt = np.pi * m_t * np.cos(alpha_t)
    eps_alpha = g_alpha / p_bt
    if eps_alpha < 1.0:
        raise ValueError(f"transverse contact ratio eps_alpha = {eps_alpha:.3f} < 1: increase d_a1/d_a2 or z")
    b = min(b1, b2)
    eps_beta = b * np.sin(beta) / (np.pi * m_n)
    beta_w = np.arctan(np.tan(beta_b) / np.cos(alpha_wt))
    return PairGeometry(
        z1=int(z1),
        z2=int(z2),
        m_n=m_n,
        alpha_n=alpha_n,
        beta=beta,
        x1=x1,
        x2=x2,
        b1=b1,
        b2=b2,
        m_t=m_t,
        alpha_t=alpha_t,
        beta_b=beta_b,
        d1=d1,
        d2=d2,
        d_b1=d_b1,
        d_b2=d_b2,
        d_a1=float(d_a1),
        d_a2=float(d_a2),
        d_f1=float(d_f1),
        d_f2=float(d_f2),
        d_Ff1=float(d_Ff1),
        d_Ff2=float(d_Ff2),
        alpha_wt=alpha_wt,
        a=a,
        a_w=a_w,
        beta_w=beta_w,
        p_bt=p_bt,
        g_alpha=g_alpha,
        eps_alpha=eps_alpha,
        eps_beta=eps_beta,
        eps_gamma=eps_alpha + eps_beta,
        u=z2 / z1,
        mesh_frequency_per_rpm=z1 / 60.0,
        rho_A=rho_A,
        rho_E=rho_E,
        T1T2=T1T2,
        h_fP=h_f_coef * m_n,
        rho_fP=rho_f_coef * m_n,
    )
