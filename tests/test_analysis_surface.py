"""Surface velocity, ERP, spatial-average mean-square velocity and transmitted force.

References: ERP closed form from seed paper 001 eq. (5), P = 1/2 sigma c rho sum A_i v_i^2;
<v^2>_s, L_SV2 and F_t, L_Ft from seed paper 003 (Rigaud et al.), sect. 3.4.
"""

import numpy as np
import pytest

from mbs_gearbox.analysis import (
    amplitude_spectrum,
    erp,
    erp_density,
    face_geometry,
    face_normal_modes,
    face_normal_velocity,
    power_level,
    spatial_mean_square_velocity,
    transmitted_force,
    transmitted_force_level,
    velocity_level,
)

RHO, C = 1.2, 340.0


def _plate(nx=4, ny=3, lx=0.4, ly=0.3, quads=True):
    """Flat plate in the x-y plane, faces counter-clockwise seen from +z."""
    xs, ys = np.linspace(0, lx, nx + 1), np.linspace(0, ly, ny + 1)
    nodes = np.array([[x, y, 0.0] for y in ys for x in xs])
    idx = lambda i, j: j * (nx + 1) + i  # noqa: E731
    faces = []
    for j in range(ny):
        for i in range(nx):
            a, b, c, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
            faces += [[a, b, c, d]] if quads else [[a, b, c], [a, c, d]]
    return nodes, np.array(faces)


def _rotation(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def test_face_geometry_cube_outward():
    nodes = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], float)
    # 0:(000) 1:(100) 2:(010) 3:(110) 4:(001) 5:(101) 6:(011) 7:(111), CCW from outside
    faces = np.array([[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]])
    n, a = face_geometry(2.0 * nodes, faces)
    assert a == pytest.approx(np.full(6, 4.0))
    centroids = (2.0 * nodes)[faces].mean(axis=1) - 1.0
    assert np.all(np.einsum("ij,ij->i", n, centroids) > 0)  # outward
    assert np.abs(n).sum(axis=1) == pytest.approx(np.ones(6))


@pytest.mark.parametrize("quads", [True, False])
def test_erp_uniform_face_closed_form(quads):
    """All nodes move with the same velocity u cos(w t): v_n = n.u on every face and
    ERP = 1/2 rho c sigma S (n.u)^2 (paper 001, eq. 5), for a tilted plate."""
    nodes, faces = _plate(quads=quads)
    rot = _rotation([1.0, 2.0, 0.5], 0.7)
    nodes = nodes @ rot.T
    normals, areas = face_geometry(nodes, faces)
    n_plate = rot @ [0, 0, 1.0]
    assert normals == pytest.approx(np.tile(n_plate, (len(faces), 1)))
    u = np.array([0.3, -0.2, 0.9]) * 1e-3  # [m/s] velocity amplitude vector
    n_nodes = nodes.shape[0]
    # mode 0: rigid translation along u / |u|; mode 1: in-plane translation (no v_n)
    in_plane = np.cross(n_plate, [1.0, 0, 0])
    modes = np.column_stack([np.tile(u / np.linalg.norm(u), n_nodes), np.tile(in_plane, n_nodes)])
    psi = face_normal_modes(modes, faces, normals)
    fs, n = 4096.0, 4096
    t = np.arange(n) / fs
    q_dot = np.column_stack([np.linalg.norm(u) * np.cos(2 * np.pi * 200 * t + 0.5), 5e-3 * np.cos(2 * np.pi * 200 * t)])
    vn = face_normal_velocity(q_dot, psi)
    s_total = areas.sum()
    assert s_total == pytest.approx(0.12)
    vn0 = float(n_plate @ u)
    for scaling in ("peak", "rms"):
        spec = amplitude_spectrum(vn, fs, "hann", scaling)
        p = erp(spec.values, areas, scaling, rho=RHO, c=C, sigma=1.0)
        closed = 0.5 * RHO * C * 1.0 * s_total * vn0**2
        assert p[200] == pytest.approx(closed, rel=1e-9)  # line-centred: exact
        dens = erp_density(spec.values[200], scaling, RHO, C)
        assert dens == pytest.approx(np.full(len(faces), closed / s_total), rel=1e-9)
    # time domain: <v^2>_s = vn0^2 / 2 and L_SV2 equals the ERP level for sigma = 1
    msv = spatial_mean_square_velocity(vn, areas)
    assert msv == pytest.approx(0.5 * vn0**2, rel=1e-12)
    assert velocity_level(msv, s_total, RHO, C) == pytest.approx(
        10 * np.log10(0.5 * RHO * C * s_total * vn0**2 / 1e-12), abs=1e-9
    )
    assert power_level(closed) == pytest.approx(velocity_level(msv, s_total, RHO, C))


def test_erp_radiation_efficiency_per_line_and_sum():
    vn = np.array([[1e-3, 2e-3], [0.0, 1e-3]])  # 2 lines x 2 faces, peak amplitudes
    areas = np.array([0.1, 0.3])
    p = erp(vn, areas, "peak", RHO, C, sigma=np.array([1.0, 0.5]))
    expected = 0.5 * RHO * C * np.array([1.0 * (0.1 * 1e-6 + 0.3 * 4e-6), 0.5 * 0.3 * 1e-6])
    assert p == pytest.approx(expected, rel=1e-12)


def test_face_value_is_nodal_mean_of_normal_component():
    nodes, faces = _plate(nx=1, ny=1, quads=False)  # two triangles
    normals, _ = face_geometry(nodes, faces)
    vz = np.array([1.0, 2.0, 3.0, 4.0])  # z-velocity per node (unit modal velocity)
    modes = np.zeros((12, 1))
    modes[2::3, 0] = vz
    psi = face_normal_modes(modes, faces, normals)
    assert psi[:, 0] == pytest.approx([vz[faces[0]].mean(), vz[faces[1]].mean()])


def test_transmitted_force_known_vectors():
    f = np.array([[3.0, 4.0, 0.0], [0.0, 0.0, -2.0], [1.0, 2.0, 2.0]])
    assert transmitted_force(f) == pytest.approx(10.0)  # 5 + 2 + 3
    assert transmitted_force_level(10.0) == pytest.approx(10.0)  # 10 log10(10 N / 1 N)
    # complex line amplitudes with different phases: |F| = sqrt(sum |F_j|^2)
    fc = np.array([[3.0 * np.exp(1j), 4.0j, 0.0]])
    assert transmitted_force(fc) == pytest.approx(5.0)
    # time histories: shape (n_t, n_mounts, 3) -> (n_t,)
    assert transmitted_force(np.stack([f, 2 * f])) == pytest.approx([10.0, 20.0])


def test_bad_arguments():
    nodes, faces = _plate()
    with pytest.raises(ValueError, match="faces"):
        face_geometry(nodes, faces[:, :2])
    with pytest.raises(ValueError, match="unit"):
        face_normal_modes(np.zeros((3 * len(nodes), 1)), faces, np.ones((len(faces), 3)))
    with pytest.raises(ValueError, match="scaling"):
        erp(np.ones(2), np.ones(2), "psd")
