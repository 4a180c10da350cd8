"""Worm shafts (crossed, perpendicular to the wheel shafts): rigid bodies spinning about global y.

Frame (:func:`mbs_gearbox.parts.frame.worm_frame`): wheel shafts along global z, worm shafts along
global y. A worm body sits on a ``NodeRigidBodyRxyz`` node whose reference rotation is
``A0 = Rx(-90 deg)``, so its local z (the spin axis of the whole ``mbs`` layer) is global y and the
Tait–Bryan middle angle stays small (``Ry(+-90 deg)`` would be the singular case). Node coordinates
``[u, dphi_x, dphi_y, phi_z]``: with ``A = Rx(-pi/2 + dphi_x) Ry(dphi_y) Rz(phi_z)`` the small global
rotation is ``dphi_x e_x - dphi_y e_z + phi_z e_y``, i.e. ``phi_global = T [dphi_x, dphi_y, phi_z]``
with ``T = [e_x, -e_z, e_y]`` (columns) — the rotational parts of the mesh vectors are mapped with
``T^T`` (:func:`to_node`). Spin, drive, imbalance, torque ripple and load act on coordinate 5 or about
the body's local z as for parallel shafts; a bearing of a worm shaft has its frame J0 turned by ``A0``.
"""

from __future__ import annotations

import math

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np

from ..model import GearboxModel
from .nodes import SPIN_COORDINATE, RigidBody, _check_inertia

OVT = exu.OutputVariableType


#: reference rotation of a worm node: local z (spin axis) -> global y
WORM_REFERENCE = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


#: node rotation coordinates [dphi_x, dphi_y, phi_z] of a worm -> small global rotation vector
WORM_ROTATION_MAP = np.column_stack(([1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]))


def is_worm_shaft(model: GearboxModel, shaft: str) -> bool:
    """True for a shaft that carries the driving gear (worm) of a worm pair."""
    return any(p.kind == "worm" and model.gear(p.driving).shaft == shaft for p in model.gear_pairs)


def to_node(d: np.ndarray, worm: bool) -> np.ndarray:
    """Turn a 6-vector ``[force dir, moment arm x dir]`` (global) into node coordinates of a body."""
    d = np.asarray(d, float)
    return np.concatenate((d[:3], WORM_ROTATION_MAP.T @ d[3:])) if worm else d


def add_worm_body(
    mbs: exu.MainSystem, position, mass: float, inertia_sim: np.ndarray, spin_speed: float = 0.0, name: str = ""
) -> RigidBody:
    """Rigid body spinning about global y (reference rotation ``Rx(-90 deg)``).

    ``inertia_sim``: 3x3 tensor about the centre of mass in simulation axes [kg m^2].

    Examples
    --------
    >>> import exudyn as exu
    >>> mbs = exu.SystemContainer().AddSystem()
    >>> b = add_worm_body(mbs, (0, 0, 0), 0.1, np.diag([1e-5, 2e-6, 1e-5]), spin_speed=100.0)
    >>> b.node
    0
    """
    J = WORM_REFERENCE.T @ _check_inertia(mass, inertia_sim) @ WORM_REFERENCE  # body axes
    node = mbs.AddNode(
        ei.NodeRigidBodyRxyz(
            name=f"{name}node" if name else "",
            referenceCoordinates=[*map(float, position), -0.5 * math.pi, 0.0, 0.0],
            # at zero tilt the rate of the last angle is the spin speed about the body's (rotated) z
            initialVelocities=[0.0, 0.0, 0.0, 0.0, 0.0, float(spin_speed)],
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


def add_worm_bearing(
    mbs: exu.MainSystem,
    ground: int,
    position,
    shaft_marker: int,
    stiffness: np.ndarray,
    damping: np.ndarray,
    name: str = "bearing",
) -> int:
    """Linear bearing of a worm shaft to ``ground`` at ``position`` (simulation frame) [m].

    J0 = a ground marker turned by ``A0`` (z = global y); the worm marker's own frame already has z along
    the spin axis, so the relative rotation is tilts + spin as for a z shaft. ``stiffness``,
    ``damping``: 6 diagonal values in J0 (entry 5, the spin, must be zero).
    """
    K, D = np.diag(stiffness), np.diag(damping)
    if K[5, 5] != 0 or D[5, 5] != 0:
        raise ValueError("stiffness/damping entry 5 (spin about the bearing axis) must be zero")
    m0 = mbs.AddMarker(
        ei.MarkerBodyRigid(
            bodyNumber=ground, localHT=exu.HT(rotation=WORM_REFERENCE, translation=np.asarray(position, float))
        )
    )
    return int(
        mbs.AddObject(
            ei.RigidBodySpringDamper(
                name=name,
                markerNumbers=[int(m0), shaft_marker],
                stiffness=K,
                damping=D,
                visualization=ei.VRigidBodySpringDamper(show=False),
            )
        )
    )
