"""Two-part cast shell (:mod:`mbs_gearbox.flex.shell`): halves split at the shaft plane, a bolted flange.

References
- Hand check of the joint, independent of the FE model: with bolts much softer than the walls, the upper
  half moves as a rigid body on the bolts. Its mass, centre of mass and inertia come in closed form from
  boxes and cylinders (the half shell, the flange ring, less the cavity and the bolt holes); each bolt is a
  point spring at its axis (normal and shear stiffness); the 6 x 6 eigenproblem K phi = w^2 M phi gives the
  six joint modes. By the Rayleigh (Courant-Fischer) principle the FE model, whose halves are flexible and
  whose lower half is held at its feet, has every frequency at or below the rigid-halves value.
- Constraints and stiffer springs cannot lower an eigenvalue: on one mesh, compliant bolts <= stiffer
  bolts <= rigid bolts, mode by mode.
- A split shell whose rigid bolts tie the whole mating faces is the single-piece casting of the same
  outer shape meshed in two halves: the same frequencies to the discretisation difference of two meshes.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import eigh

from mbs_gearbox.flex.build import reduce_shell
from mbs_gearbox.flex.checks import clamped_modes, compare_frequencies
from mbs_gearbox.flex.errors import InputError
from mbs_gearbox.flex.geometry import Bore, Material, Mount
from mbs_gearbox.flex.shell import (
    Bolt,
    BoltJoint,
    SplitShellGeometry,
    bolt_positions,
    join_halves,
    mesh_halves,
    mesh_single_piece,
)

RHO = 7850.0
STEEL = Material(2.1e11, 0.3, RHO)
LX, LY, LZ, T = 0.24, 0.18, 0.16, 0.012  # walls
W, TF, HOLE = 0.024, 0.010, 0.012  # flange width, thickness per half, bolt hole diameter
FEET = tuple(
    Mount(f"f{i}", (sx * 0.09, sy * 0.06, -LZ / 2 - 0.01), "foot", 0.04)
    for i, (sx, sy) in enumerate(((-1, -1), (1, -1), (-1, 1), (1, 1)))
)


def shell(pitch: float, clamp: float, joint: BoltJoint, h: float = 0.04, **kw) -> SplitShellGeometry:
    """The shell split at z = 0, bolts round the flange middle at about ``pitch``, held at four feet."""
    probe = SplitShellGeometry((LX, LY, LZ), T, STEEL, W, TF, (Bolt("p", (LX / 2 + W / 2, 0, 0), HOLE),), mounts=FEET)
    bolts = tuple(Bolt(f"b{i}", p, HOLE, clamp) for i, p in enumerate(bolt_positions(probe, pitch)))
    kw = {"mounts": FEET, "max_element_size": h, "mesh_order": 1} | kw
    return SplitShellGeometry((LX, LY, LZ), T, STEEL, W, TF, bolts, joint, **kw)


def mounted(fe, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (Hz) and mode shapes of the full FE model with every mount node held (RBE2 mounts clamped)."""
    return clamped_modes(fe, [k for k in fe.node_sets if k.startswith("mount_")], n)


def _skew(r):
    return np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])


def upper_half_rigid_body() -> tuple[float, np.ndarray, np.ndarray, list]:
    """Mass (kg), centre of mass and inertia about it of the upper half, in closed form: the half box
    0 <= z <= Lz/2 less the cavity (open at z = 0), plus the flange ring 0 <= z <= tf, less the bolt holes."""

    def box(lo, hi, sign=1.0):
        a = np.subtract(hi, lo)
        m = sign * RHO * np.prod(a)
        return (
            m,
            np.add(lo, hi) / 2,
            m / 12 * np.diag([a[1] ** 2 + a[2] ** 2, a[0] ** 2 + a[2] ** 2, a[0] ** 2 + a[1] ** 2]),
        )

    def hole(x, y):
        r, h = HOLE / 2, TF
        m = -RHO * np.pi * r * r * h
        return m, np.array([x, y, h / 2]), m * np.diag([(3 * r * r + h * h) / 12, (3 * r * r + h * h) / 12, r * r / 2])

    parts = [
        box((-LX / 2, -LY / 2, 0), (LX / 2, LY / 2, LZ / 2)),
        box((-LX / 2 + T, -LY / 2 + T, 0), (LX / 2 - T, LY / 2 - T, LZ / 2 - T), -1.0),
        box((-LX / 2 - W, -LY / 2 - W, 0), (LX / 2 + W, LY / 2 + W, TF)),
        box((-LX / 2, -LY / 2, 0), (LX / 2, LY / 2, TF), -1.0),
    ]
    geom = shell(0.15, 2 * W, BoltJoint("rigid"))
    parts += [hole(b.position[0], b.position[1]) for b in geom.bolts]
    m = sum(p[0] for p in parts)
    c = sum(p[0] * p[1] for p in parts) / m
    inertia = sum(p[2] + p[0] * ((p[1] - c) @ (p[1] - c) * np.eye(3) - np.outer(p[1] - c, p[1] - c)) for p in parts)
    return m, c, inertia, [b.position for b in geom.bolts]


def joint_modes(kn: float, kt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hand check: (Hz, eigenvectors [translation of the centre of mass, rotation], centre of mass) of the
    rigid upper half on point springs at the bolt axes (kn along z, kt in the plane, N/m per bolt)."""
    m, c, inertia, bolts = upper_half_rigid_body()
    mass = np.zeros((6, 6))
    mass[:3, :3], mass[3:, 3:] = m * np.eye(3), inertia
    stiff = np.zeros((6, 6))
    for p in bolts:
        t = np.hstack([np.eye(3), -_skew(np.asarray(p) - c)])
        stiff += t.T @ np.diag([kt, kt, kn]) @ t
    w2, phi = eigh(stiff, mass)
    return np.sqrt(w2) / (2 * np.pi), phi, c


@pytest.fixture(scope="module")
def halves():
    return mesh_halves(shell(0.15, 2 * W, BoltJoint("spring", 2e6, 2e6)))


def test_compliant_bolts_move_the_first_modes_as_the_hand_check_says(halves):
    """8 bolts (12 mm holes, 24 mm clamp discs) of 2e6 N/m normal and shear each. Hand check (closed form, see
    the module doc): upper half 10.835 kg, centre of mass 44.5 mm above the split plane, inertia (0.0582,
    0.0875, 0.1281) kg m^2 about it; the six joint modes at 159.2, 170.2, 193.4, 257.0, 279.5, 283.3 Hz
    (bounce alone: sqrt(8 x 2e6 / 10.835) / 2 pi = 193.4 Hz). The FE model must have these six as its first
    modes, each at or below the hand value (Rayleigh) and within 5 % of it, with the hand mode shape on the
    upper half (MAC > 0.95). The 5 %: the shells' own compliance acts in series with the bolts; their first
    mode with rigid bolts is 1.64 kHz, 5.8 x the highest joint mode, so a two-spring estimate takes
    ~(1/5.8)^2 = 3 % off the stiffness, 1.5 % off the frequency (measured: 0.4 to 4 %).
    Rigid bolts on the same mesh are stiffer mode by mode, stiffer springs lie in between. Catches: springs on
    the wrong node pairs or with the wrong area shares, shear and normal swapped, the upper half's copies
    not carrying its elements, a lost half of the mass."""
    m, c, inertia, _ = upper_half_rigid_body()
    hand, phi, com = joint_modes(2e6, 2e6)
    print(f"upper half {m:.3f} kg, centre {np.round(c * 1e3, 2)} mm, inertia {np.round(np.diag(inertia), 4)}")
    print("hand Hz", np.round(hand, 1))
    split = join_halves(halves)
    fe = split.model
    up = split.upper_nodes
    e = np.zeros(3 * fe.n_nodes)
    e[3 * up] = 1.0
    assert e @ fe.fem.GetMassMatrix() @ e == pytest.approx(m, rel=2e-3)  # faceted holes
    hz, shapes = mounted(fe, 8)
    print("FE Hz  ", np.round(hz, 1), "\nratio", np.round(hz[:6] / hand, 4))
    assert np.all(hz[:6] <= hand * 1.002) and np.all(hz[:6] >= 0.95 * hand)
    assert hz[6] > 5 * hand[-1]  # then the shell's own modes
    p = fe.positions[up]
    fields = np.array([(v[:3] + np.cross(v[3:], p - com)).ravel() for v in phi.T]).T
    fe_up = shapes.reshape(fe.n_nodes, 3, -1)[up].reshape(-1, shapes.shape[1])[:, :6]
    mac = np.abs(fe_up.T @ fields) ** 2 / np.outer((fe_up**2).sum(0), (fields**2).sum(0))
    print("MAC", np.round(np.diag(mac), 4))
    assert np.diag(mac).min() > 0.95

    stiffer = mounted(join_halves(halves, joint=BoltJoint("spring", 2e8, 2e8)).model, 8)[0]
    rigid = mounted(join_halves(halves, joint=BoltJoint("rigid")).model, 8)[0]
    print("stiffer springs Hz", np.round(stiffer, 1), "\nrigid Hz", np.round(rigid, 1))
    assert np.all(hz <= stiffer * (1 + 1e-9)) and np.all(stiffer <= rigid * (1 + 1e-9))
    assert rigid[0] > 5 * hz[0]


def test_dense_rigid_bolts_reproduce_the_single_piece(halves):
    """Rigid bolts whose clamp discs (150 mm about each of the 8 bolts) cover the whole mating faces: the first
    10 mounted modes of the single-piece casting of the same outer shape (holes included) within 2 % (two
    meshes of linear tetrahedra). The same halves with the 24 mm clamps (a washer face) leave most of the
    mating faces free and lose > 5 % on the first mode, so the agreement is the bolts' doing. Catches: halves
    assembled on the wrong nodes, a flange or hole missing from one model, the mass of one half counted twice."""
    geom = halves.geometry
    wide = [replace(bolt, clamp_diameter=0.15) for bolt in geom.bolts]
    dense = join_halves(halves, bolts=wide, joint=BoltJoint("rigid"))
    assert np.all(dense.bolt_of >= 0), "the wide clamps must cover every mating node"
    single = mesh_single_piece(replace(geom, joint=BoltJoint("rigid")))
    a, b = mounted(dense.model, 10)[0], mounted(single, 10)[0]
    print("split, dense rigid bolts Hz", np.round(a, 1), "\nsingle piece Hz", np.round(b, 1))
    print("difference %", np.round(100 * (a / b - 1), 2))
    assert np.abs(a / b - 1).max() < 0.02
    mass = [fe.fem.GetMassMatrix()[0::3, 0::3].sum() for fe in (dense.model, single)]
    assert mass[0] == pytest.approx(mass[1], rel=1e-3)
    first = mounted(join_halves(halves, joint=BoltJoint("rigid")).model, 1)[0][0]
    print(f"24 mm clamps: first mode {first:.1f} Hz")
    assert first < 0.95 * a[0]


def test_reduced_shell_with_bores_and_base_flange(tmp_path):
    """A shell with two bores on the split plane (half a boss on each half) standing on a base flange with
    four round 4 mm spot-face pads: the bore interfaces span both halves, the mating faces are no part of the
    outer skin, the mount faces are the pads' contact faces, the reduced body (cached) matches its full FE
    model on the mounts, and the mode-shape figure is drawn on its skin."""
    from mbs_gearbox.report.mode_shapes import plot_mode_shapes

    bores = tuple(
        Bore(n, (x, -(LY / 2 - T / 2), 0.0), (0, -1.0, 0), 0.04, 0.06, 0.03) for x, n in ((-0.05, "a"), (0.05, "b"))
    )
    contact = -LZ / 2 - 0.004
    mounts = tuple(
        Mount(f"m{i}", (sx * (LX / 2 + 0.012), sy * (LY / 2 + 0.012), contact), "bolt", 0.016)
        for i, (sx, sy) in enumerate(((-1, -1), (1, -1), (-1, 1), (1, 1)))
    )
    corner_bolts = 0.3  # a pitch that leaves one bolt at each corner: a small mesh
    joint = BoltJoint("spring", 5e7, 5e7)
    geom = shell(corner_bolts, 2 * W, joint, h=0.05, bores=bores, mounts=mounts, base_flange=(0.024, 0.01))
    body, hit = reduce_shell(geom, n_modes=8, directory=tmp_path)
    assert not hit and reduce_shell(geom, n_modes=8, directory=tmp_path)[1]
    split = join_halves(mesh_halves(geom))
    fe = split.model
    for b in bores:
        nodes = fe.node_sets[b.face_name]
        upper = np.isin(nodes, split.upper_nodes)
        assert upper.any() and (~upper).any(), "a bore on the split plane lies in both halves"
    z = fe.positions[fe.radiating_trigs][:, :, 2]
    assert not np.any(np.all(np.abs(z) < 1e-9, axis=1)), "no skin triangle on the mating plane"
    for m in mounts:
        p = fe.positions[fe.node_sets[m.face_name]]
        assert np.allclose(p[:, 2], contact) and np.all(
            np.linalg.norm(p[:, :2] - m.position[:2], axis=1) <= 0.008 + 1e-9
        )
    feet = [m.face_name for m in mounts]
    cmp = compare_frequencies(fe, body, geom.interfaces(), fixed=feet, n_compare=3)
    print(cmp.table())
    assert np.abs(cmp.relative_error).max() < 0.01 and cmp.mac_diagonal.min() > 0.95
    png = plot_mode_shapes(
        body, tmp_path / "shell.png", n_modes=4, shapes=cmp.reduced_shapes, frequencies=cmp.reduced_hz
    )
    assert Path(png).stat().st_size > 10_000


def test_bolt_hole_that_misses_the_flange():
    """A hole through the wall, one beyond the flange edge, one off the split plane, a foundation disc off
    the base flange: each an InputError naming the bolt (or mount) and the allowed range."""
    ok = shell(0.15, 2 * W, BoltJoint("rigid"))
    bolts = list(ok.bolts)
    wall = (
        r"bolts\[0\].position: the bolt hole \(diameter 0.012 m\) at \[0.1, 0.0, 0.0\] m misses the flange: its "
        r"centre must lie outside the walls \(0.126 <= \|x\| or 0.096 <= \|y\|\) and inside the flange edge "
        r"\(\|x\| <= 0.138 and \|y\| <= 0.108\) m"
    )
    with pytest.raises(InputError, match=wall):
        replace(ok, bolts=[Bolt("in_wall", (0.1, 0.0, 0.0), HOLE)] + bolts[1:])
    with pytest.raises(InputError, match=r"bolts\[2\].position: the bolt hole .* misses the flange"):
        replace(ok, bolts=bolts[:2] + [Bolt("out", (0.14, 0.0, 0.0), HOLE)] + bolts[3:])
    with pytest.raises(InputError, match=r"bolts\[1\].position: the bolt hole must lie on the plane x\[2\] = 0 m"):
        replace(ok, bolts=bolts[:1] + [Bolt("up", (0.132, 0.0, 0.01), HOLE)])
    with pytest.raises(InputError, match=r"mounts\[0\].position: the mount pad .* misses the base flange"):
        replace(ok, mounts=(Mount("m0", (0.0, 0.0, -LZ / 2 - 0.004), "bolt", 0.016),), base_flange=(0.024, 0.01))
    with pytest.raises(InputError, match=r"mounts\[0\].position: a pad under the base flange has its contact face at"):
        replace(ok, mounts=(Mount("m0", (0.132, 0.0, 0.0), "bolt", 0.016),), base_flange=(0.024, 0.01))
    with pytest.raises(InputError, match=r"joint.normal_stiffness: a spring joint needs a finite stiffness > 0 N/m"):
        BoltJoint("spring", 0.0, 1e6)
    with pytest.raises(InputError, match=r"split_position: must lie within"):
        replace(ok, split_position=0.07)
