"""Cylindrical worm gear pair (crossed, perpendicular shafts): geometry and mesh line of action.

Geometry (DIN 3975 / ISO/TR 10828 nomenclature, axial module ``m_x`` of the worm = transverse
module of the wheel): wheel reference diameter ``d2 = z2 m_x``, worm reference diameter from the
centre distance ``d1 = 2 a - d2``, lead angle ``tan(gamma) = z1 m_x / d1``, lead ``p_z = pi z1 m_x``.

Contact and force (frictionless, at the pitch point ``P`` on the common perpendicular of the axes,
``r1 = d1 / 2`` from the worm axis): the unit normal ``n`` along which the worm pushes the wheel is

    n = cos(a_n) cos(gamma) u + sin(a_n) e_c + cos(a_n) sin(gamma) w

with ``e_c`` the unit vector from the worm axis to the wheel axis, ``u = -hand drive e_1`` the wheel's
tangential direction at ``P`` (worm axial), ``w = drive (e_1 x e_c)`` the worm's tangential direction at
``P``; ``e_1`` the worm axis, ``hand`` = +1 right / -1 left, ``drive`` = +1 when the worm drives while
turning positively about ``e_1``. Components on the wheel: tangential ``F_t2 = F cos(a_n) cos(gamma)``,
separating ``F_r = F sin(a_n)``, axial ``F_a2 = F_t1 = F cos(a_n) sin(gamma)`` (Shigley's Mechanical
Engineering Design, 9th ed., 2011, eq. (13-43) with friction coefficient 0).

Sign conventions (as :mod:`.mesh_force`): 6-dof coordinates ``q = [u, phi]`` (translation of the
reference point, small rotation vector, global); compression ``delta = delta_i . q_i - delta_j . q_j``
with ``delta_i = [n, (P - c_i) x n]`` (worm), ``delta_j = [n, (P - c_j) x n]`` (wheel); generalized
forces ``-F delta_i`` on the worm and ``+F delta_j`` on the wheel. ``delta`` stays zero for rigid
rotations that obey the kinematics ``omega_2 = sign z1 / z2 omega_1`` with ``sign =
hand e_1 . (e_2 x e_c)`` (:func:`worm_speed_sign`): a right-hand worm turned positively moves its thread
along ``-e_1`` at the contact, like a screw in a fixed nut.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class WormGeometry:
    """A worm / wheel pair.

    Attributes
    ----------
    z1, z2 : int
        Number of worm starts and of wheel teeth.
    m_x : float
        Axial module of the worm [m].
    a : float
        Centre distance [m].
    alpha_n : float
        Normal pressure angle [rad].
    """

    z1: int
    z2: int
    m_x: float
    a: float
    alpha_n: float

    @property
    def d2(self) -> float:
        """Wheel reference diameter [m]."""
        return self.z2 * self.m_x

    @property
    def d1(self) -> float:
        """Worm reference diameter [m] from the centre distance."""
        return 2.0 * self.a - self.d2

    @property
    def lead_angle(self) -> float:
        """Lead angle gamma at the worm reference diameter [rad]."""
        return math.atan(self.z1 * self.m_x / self.d1)

    @property
    def lead(self) -> float:
        """Axial advance of the thread per worm revolution [m]."""
        return math.pi * self.z1 * self.m_x

    @property
    def ratio(self) -> float:
        """Speed ratio ``|omega_2 / omega_1| = z1 / z2``."""
        return self.z1 / self.z2

    @property
    def diameter_factor(self) -> float:
        """``q = d1 / m_x``."""
        return self.d1 / self.m_x

    def force_components(self, F) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(F_t2, F_r, F_t1)`` of the normal force ``F`` [N]: wheel tangential (= worm axial),
        separating, worm tangential (= wheel axial)."""
        F = np.asarray(F, float)
        c = math.cos(self.alpha_n)
        return F * c * math.cos(self.lead_angle), F * math.sin(self.alpha_n), F * c * math.sin(self.lead_angle)

    def normal_force(self, wheel_torque: float) -> float:
        """Normal tooth force [N] for the torque on the wheel ``wheel_torque`` [N m] (frictionless)."""
        return wheel_torque / (0.5 * self.d2 * math.cos(self.alpha_n) * math.cos(self.lead_angle))


def worm_geometry(z1: int, z2: int, m_x: float, a: float, alpha_n: float) -> WormGeometry:
    """Checked :class:`WormGeometry`.

    Raises
    ------
    ValueError
        For z1 < 1, z2 < z1, m_x <= 0, alpha_n outside (0, 45 deg) or a centre distance that leaves no
        positive worm diameter (``a <= d2 / 2``).

    Examples
    --------
    >>> g = worm_geometry(1, 73, 1e-3, 0.0415, np.radians(20))
    >>> round(g.d1 * 1e3, 3), round(float(np.degrees(g.lead_angle)), 3)
    (10.0, 5.711)
    """
    if int(z1) != z1 or z1 < 1:
        raise ValueError(f"z1 (worm starts) must be an integer >= 1, got {z1}")
    if int(z2) != z2 or z2 < z1:
        raise ValueError(f"z2 (wheel teeth) must be an integer >= z1 = {z1}, got {z2}")
    if not m_x > 0:
        raise ValueError(f"m_x (axial module) must be > 0 m, got {m_x}")
    if not 0 < alpha_n < math.radians(45):
        raise ValueError(f"alpha_n (normal pressure angle) must lie in (0, 45 deg), got {math.degrees(alpha_n)} deg")
    if not a > 0.5 * z2 * m_x:
        raise ValueError(f"a (centre distance) must exceed d2/2 = {0.5 * z2 * m_x:.6g} m, got {a}")
    return WormGeometry(int(z1), int(z2), float(m_x), float(a), float(alpha_n))


def _unit(v, name: str) -> np.ndarray:
    v = np.asarray(v, float)
    n = np.linalg.norm(v)
    if v.shape != (3,) or not n > 0:
        raise ValueError(f"{name} must be a non-zero 3-vector, got {v}")
    return v / n


def _axes(worm_centre, worm_axis, wheel_centre, wheel_axis) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    e1 = _unit(worm_axis, "worm_axis")
    e2 = _unit(wheel_axis, "wheel_axis")
    if abs(e1 @ e2) > 1e-6:
        raise ValueError(f"worm_axis and wheel_axis must be perpendicular, got cos = {e1 @ e2:.3g}")
    ec = np.cross(e1, e2)
    d = np.asarray(wheel_centre, float) - np.asarray(worm_centre, float)
    a = float(d @ ec)
    if a < 0:
        ec, a = -ec, -a
    return e1, e2, ec, a


def worm_speed_sign(worm_axis, wheel_axis, worm_centre, wheel_centre, hand: str = "right") -> int:
    """Sign of ``omega_2 / omega_1`` (spins about the given axes) that keeps the mesh uncompressed."""
    h = {"right": 1, "left": -1}.get(hand)
    if h is None:
        raise ValueError(f"hand must be 'right' or 'left', got {hand!r}")
    e1, e2, ec, _ = _axes(worm_centre, worm_axis, wheel_centre, wheel_axis)
    return int(h * np.sign(e1 @ np.cross(e2, ec)))


def worm_line_of_action_vectors(
    geometry: WormGeometry,
    worm_centre,
    worm_axis,
    wheel_centre,
    wheel_axis,
    hand: str = "right",
    drive: int = 1,
    tolerance: float = 1e-4,
) -> tuple[np.ndarray, np.ndarray]:
    """Generalized direction vectors ``delta_i`` (worm), ``delta_j`` (wheel) about the gear centres.

    Parameters
    ----------
    geometry : WormGeometry
    worm_centre, wheel_centre : (3,) float
        Centres of the worm thread and of the wheel face width [m]; their offset along the common
        perpendicular of the axes must equal ``geometry.a`` within ``tolerance`` [m].
    worm_axis, wheel_axis : (3,) float
        Perpendicular spin axes.
    hand : {"right", "left"}
        Hand of the worm thread (the wheel has the same hand).
    drive : {+1, -1}
        +1 if the worm drives while turning positively about ``worm_axis``.

    Returns
    -------
    delta_i, delta_j : ndarray (6,)

    Examples
    --------
    >>> g = worm_geometry(1, 73, 1e-3, 0.0415, np.radians(20))
    >>> di, dj = worm_line_of_action_vectors(g, [0, 0, 0], [1, 0, 0], [0, 0.0415, 0], [0, 0, 1])
    >>> round(float(np.linalg.norm(di[:3])), 12)
    1.0
    """
    if drive not in (1, -1):
        raise ValueError(f"drive must be +1 or -1, got {drive!r}")
    h = {"right": 1, "left": -1}.get(hand)
    if h is None:
        raise ValueError(f"hand must be 'right' or 'left', got {hand!r}")
    c1 = np.asarray(worm_centre, float)
    c2 = np.asarray(wheel_centre, float)
    e1, e2, ec, a = _axes(c1, worm_axis, c2, wheel_axis)
    if abs(a - geometry.a) > tolerance:
        raise ValueError(
            f"the shafts are {a * 1e3:.4f} mm apart along their common perpendicular but the worm "
            f"geometry needs a = {geometry.a * 1e3:.4f} mm (tolerance {tolerance * 1e3:g} mm)"
        )
    gam, an = geometry.lead_angle, geometry.alpha_n
    u = -h * drive * e1
    w = drive * np.cross(e1, ec)
    n = math.cos(an) * math.cos(gam) * u + math.sin(an) * ec + math.cos(an) * math.sin(gam) * w
    # pitch point on the common perpendicular, in the plane of the wheel and of the worm centre
    foot1 = c1 + ((c2 - c1) @ e1) * e1  # worm axis point facing the wheel centre
    P = foot1 + 0.5 * geometry.d1 * ec
    return np.concatenate((n, np.cross(P - c1, n))), np.concatenate((n, np.cross(P - c2, n)))
