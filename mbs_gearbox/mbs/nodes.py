"""Rigid gear and shaft bodies on Tait–Bryan (``NodeRigidBodyRxyz``) nodes.

Convention of the whole ``mbs`` layer: every shaft spins about the **global z axis**. A
``NodeRigidBodyRxyz`` node has the rotation ``A = Rx(φx) Ry(φy) Rz(φz)``; with the spin as the last
(body-fixed) factor, φz accumulates the spin angle without a singularity while the tilts φx, φy stay
small. (Euler-parameter nodes at speed needed ~7 Newton iterations per step, Rxyz 1.0.) A model whose
shafts run along another axis is rotated as a whole before it reaches this layer.

Coordinate order of a node: ``[ux, uy, uz, φx, φy, φz]``; the spin coordinate has local index 5.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np

SPIN_COORDINATE = 5


@dataclass(frozen=True)
class RigidBody:
    """Handles of one rigid body in an Exudyn ``MainSystem``.

    Attributes
    ----------
    node : int
        ``NodeRigidBodyRxyz`` node number.
    body : int
        ``ObjectRigidBody`` object number.
    marker : int
        ``MarkerBodyRigid`` at the body reference point (centre of mass).
    spin_marker : int
        ``MarkerNodeCoordinate`` on the spin coordinate φz (for drives and coordinate constraints).
    position : tuple of float
        Reference position of the centre of mass [m].
    """

    node: int
    body: int
    marker: int
    spin_marker: int
    position: tuple[float, float, float]


def _check_inertia(mass: float, inertia: np.ndarray) -> np.ndarray:
    if not mass > 0:
        raise ValueError(f"mass must be > 0 kg, got {mass}")
    J = np.asarray(inertia, dtype=float)
    if J.shape == (3,):
        J = np.diag(J)
    if J.shape != (3, 3):
        raise ValueError(f"inertia must be a 3x3 tensor or 3 principal values, got shape {J.shape}")
    if not np.allclose(J, J.T, rtol=1e-12, atol=1e-14 * np.abs(J).max()):
        raise ValueError("inertia must be symmetric")
    if np.linalg.eigvalsh(J).min() <= 0:
        raise ValueError("inertia must be positive definite (all principal moments > 0 kg m^2)")
    return J


def add_rigid_body(
    mbs: exu.MainSystem,
    position: tuple[float, float, float],
    mass: float,
    inertia: np.ndarray,
    spin_speed: float = 0.0,
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0),
    name: str = "",
) -> RigidBody:
    """Add a rigid gear or shaft body spinning about global z.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        System to add to.
    position : (3,) float
        Centre of mass [m]; also the node reference point.
    mass : float
        Mass [kg], > 0.
    inertia : (3, 3) or (3,) float
        Inertia tensor about the centre of mass in body axes [kg m^2] (z = spin axis).
    spin_speed : float
        Initial spin speed about z [rad/s].
    velocity : (3,) float
        Initial translational velocity [m/s].
    name : str
        Item name prefix.

    Returns
    -------
    RigidBody

    Examples
    --------
    >>> import exudyn as exu
    >>> mbs = exu.SystemContainer().AddSystem()
    >>> b = add_rigid_body(mbs, (0, 0, 0), 2.0, (1e-3, 1e-3, 2e-3), spin_speed=100.0)
    >>> b.node
    0
    """
    J = _check_inertia(mass, inertia)
    node = mbs.AddNode(
        ei.NodeRigidBodyRxyz(
            name=f"{name}node" if name else "",
            referenceCoordinates=[*map(float, position), 0.0, 0.0, 0.0],
            # at zero tilt the Rxyz angle rates equal the global angular velocity
            initialVelocities=[*map(float, velocity), 0.0, 0.0, float(spin_speed)],
        )
    )
    body = mbs.AddObject(
        ei.ObjectRigidBody(
            name=name, mass=float(mass), inertia=[J[0, 0], J[1, 1], J[2, 2], J[1, 2], J[0, 2], J[0, 1]], nodeNumber=node
        )
    )
    marker = mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=body, localPosition=[0.0, 0.0, 0.0]))
    spin_marker = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=SPIN_COORDINATE))
    return RigidBody(int(node), int(body), int(marker), int(spin_marker), tuple(map(float, position)))


def add_body_marker(mbs: exu.MainSystem, body: RigidBody, local_position: tuple[float, float, float]) -> int:
    """Rigid marker on ``body`` at ``local_position`` [m] (body axes); returns the marker number."""
    return int(mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=body.body, localPosition=list(map(float, local_position)))))


def join_rigid(
    mbs: exu.MainSystem,
    marker_shaft: int,
    marker_gear: int,
    stiffness: tuple[float, float] | None = None,
    damping: tuple[float, float] = (0.0, 0.0),
) -> int:
    """Join a gear body to a shaft marker (e.g. a gear seat of a flexible shaft).

    Parameters
    ----------
    marker_shaft, marker_gear : int
        Rigid (position + orientation) markers; the gear's spin axis must coincide with the shaft's.
    stiffness : (k_trans [N/m], k_rot [N m/rad]) or None
        None gives a rigid ``GenericJoint`` (an index-3 constraint: use a spectral radius < 1).
        A pair gives a stiff ``RigidBodySpringDamper`` with equal stiffness on all three axes, which
        keeps the system an ODE (spectral radius 1 allowed) at the cost of one more high frequency.
    damping : (d_trans [N s/m], d_rot [N m s/rad])
        Damping of the stiff variant.

    Returns
    -------
    int
        Object number of the joint or connector.
    """
    if stiffness is None:
        return int(
            mbs.AddObject(
                ei.GenericJoint(markerNumbers=[marker_shaft, marker_gear], constrainedAxes=[1, 1, 1, 1, 1, 1])
            )
        )
    kt, kr = map(float, stiffness)
    if kt <= 0 or kr <= 0:
        raise ValueError(f"stiffness must be positive (N/m, N m/rad), got {stiffness}")
    dt, dr = map(float, damping)
    # both markers spin together, so the relative Tait–Bryan angles stay small and a diagonal
    # stiffness on all rotations is valid at any spin angle
    K = np.diag([kt, kt, kt, kr, kr, kr])
    D = np.diag([dt, dt, dt, dr, dr, dr])
    return int(
        mbs.AddObject(ei.RigidBodySpringDamper(markerNumbers=[marker_shaft, marker_gear], stiffness=K, damping=D))
    )


def kinetic_energy(
    mbs: exu.MainSystem, bodies: list[RigidBody], masses: list[float], inertias: list[np.ndarray]
) -> float:
    """Kinetic energy [J] of rigid bodies from the current state (translation + rotation)."""
    e = 0.0
    for b, m, J in zip(bodies, masses, inertias):
        J = np.diag(J) if np.ndim(J) == 1 else np.asarray(J, dtype=float)
        v = np.asarray(mbs.GetNodeOutput(b.node, exu.OutputVariableType.Velocity))
        w = np.asarray(mbs.GetNodeOutput(b.node, exu.OutputVariableType.AngularVelocityLocal))
        e += 0.5 * m * v @ v + 0.5 * w @ J @ w
    return float(e)
