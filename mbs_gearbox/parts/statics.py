"""Static equilibrium of the shafts on their bearings under the load torque (no Exudyn).

Each rigid shaft has five static unknowns (three translations and the two tilts perpendicular to
its axis); the mesh forces follow from the output torque (:func:`mesh_forces`) and act at the
working pitch points along the lines of action; the bearings are the nonlinear force laws of
``bearings/`` (stiffness maps generated from the geometry, or linear springs). Solving the coupled
equilibrium gives every bearing's static load, displacement and tangent stiffness: what
``mbs-gearbox info`` prints and what the frequency domain linearises about.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import gears
from .bearings import BearingLaws, BearingState, bearing_frame
from .drivetrain import mesh_forces, output_torque
from .gearbox_parts import GearboxParts
from .gearing import worm_normal_force, worm_pair_geometry


@dataclass(frozen=True)
class StaticSolution:
    """Shaft displacements (gearbox coordinates, 6 per shaft about its centre of mass, spin 0),
    bearing states, mesh forces along the lines of action and the output torque."""

    shafts: dict[str, np.ndarray]
    bearings: dict[str, BearingState]
    mesh_forces: dict[str, float]
    torque: float
    residual: float


def _basis(direction) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    e = np.asarray(direction, float)
    helper = np.array([1.0, 0.0, 0.0]) if abs(e[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    ex = helper - helper @ e * e
    ex /= np.linalg.norm(ex)
    return ex, np.cross(e, ex), e


def _point_map(T: np.ndarray, x: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """6x5 map from a shaft's static unknowns (u, tilt_x, tilt_y) to (translation, rotation) of the
    point ``x`` in gearbox coordinates (small rotations: u_x = u + theta x (x - ref))."""
    r = x - ref
    skew = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
    G = np.zeros((6, 5))
    G[:3, :3] = np.eye(3)
    G[:3, 3:] = -skew @ T  # theta x r = -r x theta
    G[3:, 3:] = T
    return G


def solve_statics(
    parts: GearboxParts,
    torque: float | None = None,
    laws: BearingLaws | None = None,
    tol: float = 1e-9,
    max_iterations: int = 100,
    speed_rpm: float | None = None,
) -> StaticSolution:
    """Static equilibrium of all shafts under the output torque (Newton with the exact tangent).

    Parameters
    ----------
    parts : GearboxParts
    torque : float, optional
        Total output torque [N m]; default the model's load at its drive speed (road-load terms included).
    laws : BearingLaws, optional
        Prebuilt bearing laws (reuse between calls).
    speed_rpm : float, optional
        Input speed [rpm] at which speed-dependent bearing coefficients are taken (default: the drive's).
    tol : float
        Convergence limit of the largest force residual relative to the largest mesh force.

    Raises
    ------
    ValueError
        When no equilibrium is found (e.g. a shaft that is not supported in some direction).
    """
    model = parts.model
    torque = output_torque(model, model.drive.speed_rpm, parts.ratios) if torque is None else torque
    rpm = model.drive.speed_rpm if speed_rpm is None else speed_rpm
    laws = laws or BearingLaws(model, speeds_rpm={s: abs(r) * rpm for s, r in parts.ratios.items()})
    geometries = {p.name: p.geometry for p in parts.pairs}
    forces, _ = mesh_forces(model, geometries, torque)
    shafts = [s.name for s in model.shafts]
    index = {s: i for i, s in enumerate(shafts)}
    n = 5 * len(shafts)
    ref = {s: parts.mass[s].centre for s in shafts}
    tilt = {s.name: np.column_stack(_basis(s.direction)[:2]) for s in model.shafts}

    external = np.zeros(n)
    for p in parts.pairs:
        g1, g2 = model.gear(p.pair.driving), model.gear(p.pair.driven)
        s1, s2 = model.shaft(g1.shaft), model.shaft(g2.shaft)
        c1, c2 = s1.point(g1.axial_position), s2.point(g2.axial_position)
        drive = 1 if parts.ratios[s1.name] >= 0 else -1
        F = forces[p.name]
        if p.geometry is None:
            # worm pair: the normal force along the worm contact normal carries the wheel torque
            d_i, d_j = gears.worm_line_of_action_vectors(
                worm_pair_geometry(model, p.name), c1, s1.direction, c2, s2.direction, hand=g1.hand, drive=drive
            )
            F = worm_normal_force(model, p.name, F)
            forces[p.name] = F
        else:
            d_i, d_j = gears.line_of_action_vectors(
                p.geometry,
                gears.GearPose(c1, np.asarray(s1.direction)),
                gears.GearPose(c2, np.asarray(s2.direction)),
                hand=g1.hand,
                drive=drive,
            )
        for shaft, centre, d, sign in ((s1.name, c1, d_i, -1.0), (s2.name, c2, d_j, 1.0)):
            # generalized force about the gear centre -> shaft unknowns: G^T [f, m]
            G = _point_map(tilt[shaft], centre, ref[shaft])
            external[5 * index[shaft] : 5 * index[shaft] + 5] += G.T @ (sign * F * d)

    # Each bearing: disp (bearing frame, 6) = B x, with x all unknowns.
    Bs = []
    for b in model.bearings:
        R = bearing_frame(model, b)
        Rb = np.zeros((6, 6))
        Rb[:3, :3] = Rb[3:, 3:] = R.T
        x_b = model.shaft(b.shaft).point(b.axial_position)
        B = np.zeros((6, n))
        i = index[b.shaft]
        B[:, 5 * i : 5 * i + 5] = Rb @ _point_map(tilt[b.shaft], x_b, ref[b.shaft])
        if b.outer_shaft:
            o = index[b.outer_shaft]
            B[:, 5 * o : 5 * o + 5] -= Rb @ _point_map(tilt[b.outer_shaft], x_b, ref[b.outer_shaft])
        B[5] = 0.0  # the spin about the axis carries no load
        Bs.append((b, B, R))

    def assemble(x: np.ndarray):
        r = external.copy()
        J = np.zeros((n, n))
        states = []
        for b, B, R in Bs:
            disp = B @ x
            f, K = laws.evaluate(b, disp)
            r += B.T @ f
            J -= B.T @ K @ B
            states.append((b, disp, f, K, R))
        return r, J, states

    scale = max(1.0, float(np.abs(external).max()))
    x = np.zeros(n)
    r, J, states = assemble(x)
    for _ in range(max_iterations):
        if np.abs(r).max() < tol * scale:
            break
        # Regularised Newton: bearings with clearance have no stiffness until contact, so a small
        # diagonal term keeps the first steps defined; the line search keeps the residual falling.
        reg = 1e-9 * max(1.0, np.abs(np.diag(J)).max())
        dx = np.linalg.solve(J - reg * np.eye(n), -r)
        step, r0 = 1.0, np.abs(r).max()
        while step > 1e-4:
            r_new, J_new, states_new = assemble(x + step * dx)
            if np.abs(r_new).max() < r0:
                break
            step *= 0.5
        x, r, J, states = x + step * dx, r_new, J_new, states_new
    res = float(np.abs(r).max())
    if res > 1e-6 * scale:
        raise ValueError(
            f"no static equilibrium found for output torque {torque} N m (largest force residual "
            f"{res:.3g} N); is every shaft supported radially, axially and in tilt?"
        )
    qs = {}
    for s in shafts:
        v = x[5 * index[s] : 5 * index[s] + 5]
        qs[s] = np.concatenate((v[:3], tilt[s] @ v[3:]))
    bstates = {}
    for b, disp, f, K, R in states:
        bstates[b.name] = BearingState(b.name, -(R @ f[:3]), -(R @ f[3:]), disp, K, R)
    return StaticSolution(qs, bstates, forces, torque, res)
