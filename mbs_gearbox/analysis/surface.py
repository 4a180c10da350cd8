"""Housing surface velocities, equivalent radiated power (ERP), spatial-average mean-square
velocity and transmitted mount force.

Surface normal velocity per face: each node's velocity (mode matrix x modal velocities) is
projected on the face's outward unit normal and the face value is the mean over its
nodes. For linear triangles and bilinear quadrilaterals this equals the value of the
interpolated field at the face centroid (all shape functions are 1/3 resp. 1/4 there), so
"nodal mean" and "centroid interpolation" are the same thing here. Because the map is
linear, it is folded into a face-normal modal matrix ``Psi`` (n_faces, m) once and
``v_n = q_dot @ Psi.T`` works on time histories and on complex spectra alike.

References
----------
ERP: Zimmermann/Brecher et al., seed paper 001, eq. (5):
``P_ERP = 1/2 sigma c rho sum_i A_i v_i^2`` (v_i peak amplitudes of harmonic velocity).
Spatial mean square velocity, transmitted force and their levels: Rigaud et al., seed
paper 003, sect. 3.4.
"""

from __future__ import annotations

import numpy as np

#: Default air density [kg/m^3] and speed of sound [m/s] (20 degC, 101.325 kPa).
RHO_AIR = 1.204
C_AIR = 343.2
#: Reference sound power [W].
P_REF = 1e-12
#: Reference force [N] (paper 003).
F_REF = 1.0


def face_geometry(nodes: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals and areas of planar triangles/quadrilaterals (Newell's method).

    The normal follows the right-hand rule of the node order, so faces listed
    counter-clockwise seen from outside get outward normals.

    Parameters
    ----------
    nodes : ndarray, shape (n_nodes, 3)
        Node coordinates [m].
    faces : ndarray of int, shape (n_faces, 3 or 4)

    Returns
    -------
    normals : ndarray, shape (n_faces, 3)
    areas : ndarray, shape (n_faces,)
        [m^2]

    Examples
    --------
    >>> n, a = face_geometry(np.array([[0, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0.]]),
    ...                      np.array([[0, 1, 2, 3]]))
    >>> n[0].tolist(), float(a[0])
    ([0.0, 0.0, 1.0], 2.0)
    """
    nodes = np.asarray(nodes, dtype=float)
    faces = _check_faces(faces, nodes.shape[0])
    p = nodes[faces]  # (n_faces, k, 3)
    q = np.roll(p, -1, axis=1)
    area_vec = 0.5 * np.cross(p, q).sum(axis=1)
    areas = np.linalg.norm(area_vec, axis=1)
    if np.any(areas <= 0):
        raise ValueError("faces must have non-zero area")
    return area_vec / areas[:, None], areas


def _check_faces(faces: np.ndarray, n_nodes: int) -> np.ndarray:
    faces = np.asarray(faces)
    if faces.ndim != 2 or faces.shape[1] not in (3, 4):
        raise ValueError(f"faces must have shape (n_faces, 3 or 4), got {faces.shape}")
    if faces.min() < 0 or faces.max() >= n_nodes:
        raise ValueError(f"faces must index nodes 0..{n_nodes - 1}")
    return faces.astype(np.intp)


def face_normal_modes(modes: np.ndarray, faces: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Face-normal modal matrix ``Psi``: normal velocity of each face per unit modal velocity.

    Parameters
    ----------
    modes : ndarray, shape (3 * n_nodes, m)
        Mode matrix at the surface nodes, rows ordered x0, y0, z0, x1, ...
    faces : ndarray of int, shape (n_faces, 3 or 4)
        Node indices (into the rows of ``modes`` / 3).
    normals : ndarray, shape (n_faces, 3)
        Outward unit normals.

    Returns
    -------
    ndarray, shape (n_faces, m)
    """
    modes = np.asarray(modes, dtype=float)
    if modes.ndim != 2 or modes.shape[0] % 3:
        raise ValueError(f"modes must have shape (3*n_nodes, m), got {modes.shape}")
    phi = modes.reshape(modes.shape[0] // 3, 3, modes.shape[1])
    faces = _check_faces(faces, phi.shape[0])
    normals = np.asarray(normals, dtype=float)
    if normals.shape != (faces.shape[0], 3):
        raise ValueError(f"normals must have shape ({faces.shape[0]}, 3), got {normals.shape}")
    if not np.allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-9):
        raise ValueError("normals must be unit vectors")
    mean_phi = phi[faces].mean(axis=1)  # (n_faces, 3, m)
    return np.einsum("fd,fdm->fm", normals, mean_phi)


def face_normal_velocity(q_dot: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """Face normal velocities ``q_dot @ Psi.T`` [m/s].

    Parameters
    ----------
    q_dot : ndarray, shape (n, m)
        Modal velocities over time, or their (complex) spectra over frequency lines.
    psi : ndarray, shape (n_faces, m)
        From :func:`face_normal_modes`.

    Returns
    -------
    ndarray, shape (n, n_faces)
    """
    q_dot = np.asarray(q_dot)
    if q_dot.ndim != 2 or q_dot.shape[1] != psi.shape[1]:
        raise ValueError(f"q_dot must have shape (n, {psi.shape[1]}), got {q_dot.shape}")
    return q_dot @ psi.T


def _amp_factor(scaling: str) -> float:
    # mean square of a harmonic: peak amplitude -> A^2 / 2, RMS amplitude -> A^2
    if scaling == "peak":
        return 0.5
    if scaling == "rms":
        return 1.0
    raise ValueError(f"scaling must be 'peak' or 'rms', got {scaling!r}")


def erp_density(
    vn: np.ndarray, scaling: str = "peak", rho: float = RHO_AIR, c: float = C_AIR, sigma: float | np.ndarray = 1.0
) -> np.ndarray:
    """ERP per unit area ``f rho c sigma |v_n|^2`` [W/m^2] for each face and line.

    ``f`` is 1/2 for peak amplitudes (paper 001, eq. 5) and 1 for RMS amplitudes.

    Parameters
    ----------
    vn : ndarray, shape (..., n_faces)
        Complex or real normal-velocity amplitudes [m/s] (e.g. one frequency or order
        line of the spectrum of :func:`face_normal_velocity`).
    scaling : {"peak", "rms"}
    rho, c : float
        Fluid density [kg/m^3] and speed of sound [m/s].
    sigma : float or ndarray
        Radiation efficiency, broadcast against ``vn[..., 0]`` (e.g. per line).
    """
    if rho <= 0 or c <= 0:
        raise ValueError(f"rho and c must be > 0, got {rho}, {c}")
    sigma = np.asarray(sigma, dtype=float)
    return _amp_factor(scaling) * rho * c * sigma[..., None] * np.abs(vn) ** 2


def erp(
    vn: np.ndarray,
    areas: np.ndarray,
    scaling: str = "peak",
    rho: float = RHO_AIR,
    c: float = C_AIR,
    sigma: float | np.ndarray = 1.0,
) -> np.ndarray:
    """Equivalent radiated power per line ``f rho c sigma sum_i A_i |v_n,i|^2`` [W].

    Sum over lines for the total of a multi-line spectrum.

    Parameters
    ----------
    vn : ndarray, shape (n_lines, n_faces) or (n_faces,)
        Normal-velocity amplitude spectra (peak or RMS amplitudes) [m/s].
    areas : ndarray, shape (n_faces,)
        [m^2]
    scaling, rho, c, sigma
        See :func:`erp_density`.

    Examples
    --------
    >>> float(erp(np.array([1e-3, 1e-3]), np.array([0.5, 0.5]), rho=1.2, c=340.0))
    0.000204
    """
    areas = np.asarray(areas, dtype=float)
    if np.any(areas <= 0):
        raise ValueError("areas must be > 0 m^2")
    vn = np.asarray(vn)
    if vn.shape[-1] != areas.size:
        raise ValueError(f"vn has {vn.shape[-1]} faces, areas {areas.size}")
    return erp_density(vn, scaling, rho, c, sigma) @ areas


def power_level(power: np.ndarray, reference: float = P_REF) -> np.ndarray:
    """Sound power level ``10 log10(P / 1 pW)`` [dB]."""
    with np.errstate(divide="ignore"):
        return 10.0 * np.log10(np.asarray(power, dtype=float) / reference)


def spatial_mean_square_velocity(vn: np.ndarray, areas: np.ndarray) -> float:
    """``<v^2>_s = (1/S) sum_i A_i mean_t(v_n,i(t)^2)`` [m^2/s^2] (paper 003, sect. 3.4).

    Parameters
    ----------
    vn : ndarray, shape (n_t, n_faces)
        Normal velocity time histories [m/s].
    areas : ndarray, shape (n_faces,)
    """
    areas = np.asarray(areas, dtype=float)
    vn = np.asarray(vn, dtype=float)
    if vn.ndim != 2 or vn.shape[1] != areas.size:
        raise ValueError(f"vn must have shape (n_t, {areas.size}), got {vn.shape}")
    return float(np.mean(vn**2, axis=0) @ areas / areas.sum())


def velocity_level(
    mean_square_velocity: float | np.ndarray, surface: float, rho: float = RHO_AIR, c: float = C_AIR
) -> np.ndarray:
    """``L_SV2 = 10 log10(rho c S <v^2>_s / 1e-12 W)`` [dB] (paper 003, sect. 3.4).

    The sound power level of the surface for a radiation factor of 1.
    """
    if surface <= 0:
        raise ValueError(f"surface must be > 0 m^2, got {surface}")
    return power_level(rho * c * surface * np.asarray(mean_square_velocity, dtype=float))


def transmitted_force(forces: np.ndarray) -> np.ndarray:
    """Equivalent global transmitted force ``F_t = sum_i |F_i|`` [N] (paper 003, eq. in 3.4).

    Parameters
    ----------
    forces : ndarray, shape (..., n_mounts, 3)
        Reaction force vectors (Fx, Fy, Fz) at the mounts, real (time samples) or complex
        (spectrum lines: ``|F_i| = sqrt(|Fx|^2 + |Fy|^2 + |Fz|^2)``).

    Returns
    -------
    ndarray, shape (...)

    Examples
    --------
    >>> float(transmitted_force(np.array([[3.0, 4.0, 0.0], [0.0, 0.0, -2.0]])))
    7.0
    """
    forces = np.asarray(forces)
    if forces.ndim < 2 or forces.shape[-1] != 3:
        raise ValueError(f"forces must have shape (..., n_mounts, 3), got {forces.shape}")
    return np.sqrt((np.abs(forces) ** 2).sum(axis=-1)).sum(axis=-1)


def transmitted_force_level(f_t: float | np.ndarray) -> np.ndarray:
    """``L_Ft = 10 log10(F_t / 1 N)`` [dB] exactly as written in paper 003, sect. 3.4.

    Note: this is the paper's definition, a 10 log10 of a force ratio; the common force
    level is 20 log10(F / F_ref). Use ``2 * transmitted_force_level(f)`` for that.
    """
    with np.errstate(divide="ignore"):
        return 10.0 * np.log10(np.asarray(f_t, dtype=float) / F_REF)
