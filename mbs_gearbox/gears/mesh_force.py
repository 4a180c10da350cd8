"""Gear mesh force law driven by a static-transmission-error table.

Conventions
-----------
* Each gear has 6 generalized coordinates ``q = [u_x, u_y, u_z, phi_x,
  phi_y, phi_z]``: translation of its centre and small rotation vector, both in
  global coordinates (the mbs/ layer maps its node coordinates to these).
* ``delta_i`` (pinion) and ``delta_j`` (wheel) are the 6-vectors of the seed
  paper 000 (eq. (4)-(5)): the compression along the transverse line of action
  is ``delta = delta_i . q_i - delta_j . q_j`` and the mesh force ``F`` (along
  the transverse line of action, the quantity tabulated by the LTCA) gives the
  generalized forces ``-F delta_i`` on the pinion and ``+F delta_j`` on the
  wheel. The linearised stiffness matrix is ``k [[d_i d_i^T, -d_i d_j^T],
  [-d_j d_i^T, d_j d_j^T]]``.
* ``drive`` = +1 when the pinion drives while turning positively about its
  axis (right-hand rule), -1 for the opposite direction; ``hand`` is the hand
  of the pinion helix (the wheel has the opposite hand). The force on the
  wheel is ``F f`` with
  ``f = drive cos(a_w) e_t + sin(a_w) e_c - hand drive tan(beta_b) e_z``,
  ``e_c`` the unit vector from the pinion to the wheel centre, ``e_z`` the
  axis, ``e_t = e_z x e_c``, ``hand`` = +1 right / -1 left. Its components are
  tangential ``F_t = F cos(a_w)``, radial ``F_r = F_t tan(a_w)`` (separating)
  and axial ``F_a = F_t tan(beta_w)``: at the standard centre distance this is
  eq. (3) of seed paper 001, ``F_t {tan(a_n)/cos(beta), 1, -tan(beta)}``.
* The force acts at the working pitch point in the pinion's mid-plane.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .involute import PairGeometry
from .ltca import MeshTable


@dataclass(frozen=True)
class GearPose:
    """Position of a gear centre and its rotation axis (global frame).

    Attributes
    ----------
    centre : ndarray, shape (3,)
        Gear centre [m].
    axis : ndarray, shape (3,)
        Rotation axis (normalised on use).
    """

    centre: np.ndarray
    axis: np.ndarray


def _sign(value, name: str, allowed: dict) -> int:
    if value in allowed:
        return allowed[value]
    raise ValueError(f"{name} must be one of {sorted(map(str, allowed))}, got {value!r}")


def line_of_action_vectors(
    geometry: PairGeometry, pinion_pose: GearPose, wheel_pose: GearPose, hand: str = "right", drive: int = 1
) -> tuple[np.ndarray, np.ndarray]:
    """Generalized direction vectors ``delta_i``, ``delta_j`` of the mesh.

    Parameters
    ----------
    geometry : PairGeometry
        Supplies base radii and base helix angle.
    pinion_pose, wheel_pose : GearPose
        Centres and (parallel) axes; the working pressure angle is computed
        from their actual centre distance.
    hand : {"right", "left"}
        Hand of the pinion helix (ignored for spur gears).
    drive : {+1, -1}
        +1 if the pinion drives while rotating positively about its axis.

    Returns
    -------
    delta_i, delta_j : ndarray, shape (6,)
        ``[f, r_P x f]`` for the pinion and the wheel, ``r_P`` the pitch point
        relative to each centre.

    Examples
    --------
    >>> import numpy as np
    >>> from mbs_gearbox.gears.involute import pair_geometry
    >>> g = pair_geometry(20, 40, 3e-3, np.radians(20), 0.0)
    >>> di, dj = line_of_action_vectors(g, GearPose(np.zeros(3), np.array([0, 0, 1.])),
    ...                                 GearPose(np.array([g.a_w, 0, 0]), np.array([0, 0, 1.])))
    >>> bool(np.isclose(di[5], g.r_b1) and np.isclose(dj[5], -g.r_b2))
    True
    """
    h = _sign(hand, "hand", {"right": 1, "left": -1})
    s = _sign(drive, "drive", {1: 1, -1: -1})
    c1 = np.asarray(pinion_pose.centre, float)
    c2 = np.asarray(wheel_pose.centre, float)
    ez = np.asarray(pinion_pose.axis, float)
    ez = ez / np.linalg.norm(ez)
    ez2 = np.asarray(wheel_pose.axis, float)
    if abs(abs(np.dot(ez, ez2 / np.linalg.norm(ez2))) - 1.0) > 1e-6:
        raise ValueError("pinion_pose.axis and wheel_pose.axis must be parallel")
    d = c2 - c1
    d_perp = d - np.dot(d, ez) * ez
    a = np.linalg.norm(d_perp)
    r_b1, r_b2 = geometry.r_b1, geometry.r_b2
    if a <= r_b1 + r_b2:
        raise ValueError(f"centre distance {a:.6g} m must exceed r_b1 + r_b2 = {r_b1 + r_b2:.6g} m")
    ec = d_perp / a
    et = np.cross(ez, ec)
    alpha_w = np.arccos((r_b1 + r_b2) / a)
    f = s * np.cos(alpha_w) * et + np.sin(alpha_w) * ec - h * s * np.tan(geometry.beta_b) * ez
    P = c1 + a * r_b1 / (r_b1 + r_b2) * ec
    delta_i = np.concatenate((f, np.cross(P - c1, f)))
    delta_j = np.concatenate((f, np.cross(P - c2, f)))
    return delta_i, delta_j


def mesh_position(theta_pinion, z1: int, phase: float = 0.0):
    """Mesh position (fraction of one mesh cycle) from the pinion rotation [rad].

    ``frac(z1 theta / 2 pi + phase)``; use ``drive * theta`` for ``drive = -1``.
    """
    return np.mod(z1 * np.asarray(theta_pinion) / (2.0 * np.pi) + phase, 1.0)


def equivalent_mass(J1: float, J2: float, r_b1: float, r_b2: float) -> float:
    """Equivalent mass of the torsional mesh mode along the line of action [kg].

    ``m_eq = J1 J2 / (J1 r_b2^2 + J2 r_b1^2)``, the translational form of the
    mesh damping of seed paper 002, eq. (10) (there written with torsional
    stiffness ``K R^2``): ``c = 2 zeta sqrt(k m_eq)``.
    """
    if J1 <= 0 or J2 <= 0:
        raise ValueError(f"J1, J2 must be > 0 [kg m^2], got {J1}, {J2}")
    return J1 * J2 / (J1 * r_b2**2 + J2 * r_b1**2)


def _ste_rows(table: MeshTable, position) -> np.ndarray:
    """STE(load) curves at ``position`` (periodic linear interpolation), shape (N, L)."""
    p = np.mod(np.atleast_1d(np.asarray(position, float)), 1.0)
    grid = np.append(table.position, table.position[0] + 1.0)
    ste = np.vstack((table.ste, table.ste[:1]))
    i = np.clip(np.searchsorted(grid, p, side="right") - 1, 0, len(grid) - 2)
    t = (p - grid[i]) / (grid[i + 1] - grid[i])
    return (1 - t)[:, None] * ste[i] + t[:, None] * ste[i + 1]


def elastic_force(table: MeshTable, position, delta) -> np.ndarray:
    """Elastic mesh force from the inverted STE table [N].

    Parameters
    ----------
    table : MeshTable
    position : array_like
        Mesh position(s) (fraction of the mesh cycle, any real, periodic).
    delta : array_like
        Compression along the transverse line of action [m] (broadcast with
        ``position``).

    Returns
    -------
    ndarray
        ``F_el >= 0``: zero for ``delta`` at or below the no-load STE; between
        0 and the smallest tabulated load the secant through the origin is
        used when the table does not start at zero load; above the largest
        load the last tangent is extended.
    """
    position, delta = np.broadcast_arrays(np.asarray(position, float), np.asarray(delta, float))
    shape = delta.shape
    rows = _ste_rows(table, position.ravel())
    loads = np.asarray(table.load, float)
    if loads[0] > 0:
        rows = np.hstack((np.zeros((rows.shape[0], 1)), rows))
        loads = np.concatenate(([0.0], loads))
    d = delta.ravel()
    k = np.clip((rows <= d[:, None]).sum(axis=1) - 1, 0, loads.size - 2)
    n = np.arange(d.size)
    s0, s1 = rows[n, k], rows[n, k + 1]
    F = loads[k] + (d - s0) * (loads[k + 1] - loads[k]) / (s1 - s0)
    F = np.where(d <= rows[:, 0], 0.0, np.maximum(F, 0.0))
    return F.reshape(shape)


def line_of_action_force(
    table: MeshTable,
    position,
    delta,
    delta_dot,
    m_eq: float,
    zeta: float = 0.05,
    backlash: float = 0.0,
    back_table: MeshTable | None = None,
) -> np.ndarray:
    """Mesh force along the transverse line of action, drive and back flank [N].

    Parameters
    ----------
    table : MeshTable
        Drive-flank table.
    position : array_like
        Mesh position(s).
    delta, delta_dot : array_like
        Compression along the line of action [m] and its rate [m/s]
        (``delta = delta_i . q_i - delta_j . q_j``).
    m_eq : float
        Equivalent mass [kg], see :func:`equivalent_mass`.
    zeta : float
        Mesh damping ratio (seed paper 002: 0.03 ... 0.17).
    backlash : float
        Total backlash along the transverse line of action [m] (>= 0); the back
        flank is in contact when ``delta < -backlash``.
    back_table : MeshTable, optional
        Back-flank table; default is ``table`` mirrored in position
        (``p -> -p``), i.e. a symmetric tooth.

    Returns
    -------
    ndarray
        ``F > 0`` drive-flank contact, ``F < 0`` back-flank contact, 0 in the
        gap. Damping never makes a flank force tensile:
        ``F = max(F_el + c delta_dot, 0)`` with ``c = 2 zeta sqrt(k m_eq)``,
        ``k = F_el / delta`` (seed paper 001, sect. 4.3).
    """
    if backlash < 0:
        raise ValueError(f"backlash must be >= 0 [m], got {backlash}")
    if m_eq <= 0 or zeta < 0:
        raise ValueError(f"m_eq must be > 0 and zeta >= 0, got {m_eq}, {zeta}")
    position, delta, delta_dot = np.broadcast_arrays(*(np.asarray(v, float) for v in (position, delta, delta_dot)))

    def flank(tab, pos, dlt, dlt_dot):
        F_el = elastic_force(tab, pos, dlt)
        k = np.where(dlt > 0, F_el / np.where(dlt > 0, dlt, 1.0), 0.0)
        c = 2.0 * zeta * np.sqrt(k * m_eq)
        return np.where(F_el > 0, np.maximum(F_el + c * dlt_dot, 0.0), 0.0)

    F_drive = flank(table, position, delta, delta_dot)
    back = back_table if back_table is not None else table
    F_back = flank(back, -position, -delta - backlash, -delta_dot)
    return F_drive - F_back


def force_components(F, geometry: PairGeometry, alpha_w: float | None = None):
    """Tangential, radial (separating) and axial force magnitudes [N].

    ``F_t = F cos(a_w)``, ``F_r = F_t tan(a_w)``, ``F_a = F_t tan(beta_w)``
    with ``tan(beta_w) = tan(beta_b) / cos(a_w)``; ``a_w`` defaults to the
    working transverse pressure angle of ``geometry``.
    """
    aw = geometry.alpha_wt if alpha_w is None else alpha_w
    F_t = np.asarray(F) * np.cos(aw)
    return F_t, F_t * np.tan(aw), F_t * np.tan(geometry.beta_b) / np.cos(aw)


def generalized_forces(F, delta_i: np.ndarray, delta_j: np.ndarray):
    """Generalized 6-dof forces on pinion and wheel, ``(-F delta_i, +F delta_j)``.

    ``F`` may be an array of shape (N,); results then have shape (N, 6).
    """
    F = np.asarray(F, float)
    return -F[..., None] * delta_i, F[..., None] * delta_j


def mesh_stiffness_matrix(k: float, delta_i: np.ndarray, delta_j: np.ndarray) -> np.ndarray:
    """Linearised 12x12 mesh stiffness (or damping) matrix, seed paper 000 eq. (4)."""
    d = np.concatenate((delta_i, -delta_j))
    return k * np.outer(d, d)
