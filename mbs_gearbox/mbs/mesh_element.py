"""Gear mesh force elements between two rigid gear nodes.

A two-marker spring-damper does not see the absolute gear rotations a mesh needs (the DTE contains
r_b1·θ1 + r_b2·θ2), so the mesh is an ``ObjectGenericODE2`` over both gear nodes (12 coordinates,
zero mass matrix) whose ``forceUserFunction`` returns generalized forces. Node coordinates are
``[ux, uy, uz, φx, φy, φz]`` of ``NodeRigidBodyRxyz`` nodes (see :mod:`mbs_gearbox.mbs.nodes`);
the reference rotation is zero, so φz is the absolute spin angle.

Two variants:

* :func:`add_mesh` takes a full law ``law(t, q1, q1_t, q2, q2_t) -> (f1, f2)``.
* :func:`add_loa_mesh` takes constant 6-dof line-of-action vectors ``d1, d2`` (deflection
  ``δ = d1·q1 − d2·q2``), tilt vectors ``dz1, dz2`` (relative tilt ``τ = dz1·q1 − dz2·q2``: the slice at ``z``
  across the face is compressed by ``δ + z τ``) and a law ``law(t, δ, τ, δ_t, τ_t, θ1) -> (F_n, M)`` (normal
  force and tilting moment); it returns ``f1 = −F_n d1 − M dz1``, ``f2 = F_n d2 + M dz2``, the exact gradient
  of the mesh potential in these coordinates, so the element is conservative whenever the law is.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np

from mbs_gearbox.mbs.nodes import RigidBody

FullMeshLaw = Callable[[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
"""``law(t, q1, q1_t, q2, q2_t) -> (f1, f2)``: q's are the 6 node coordinates [m, rad] of each gear
(translations global, Rxyz angles), returns generalized forces (6 each) [N, N m]."""

MeshObserver = Callable[[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray], tuple[float, float]]
"""``observe(t, q1, q1_t, q2, q2_t) -> (dte [m], normal_force [N])`` for sensors of a full law."""

NormalForceLaw = Callable[[float, float, float, float, float, float], tuple[float, float]]
"""``law(t, delta, tau, delta_t, tau_t, theta1) -> (F_n, M)``: delta [m] mesh deflection along the line of
action at the face centre (positive = teeth pressed together), tau [rad] relative tilt about the normal of the
plane of action, their rates, theta1 [rad] absolute spin angle of gear 1 (mesh cycle position for the DTE
table); F_n [N] > 0 in compression, M = sum z_g F_g [N m] of the slices across the face."""


def _coordinates(mbs: exu.MainSystem, node: int) -> tuple[np.ndarray, np.ndarray]:
    q = np.asarray(mbs.GetNodeOutput(node, exu.OutputVariableType.Coordinates))
    q_t = np.asarray(mbs.GetNodeOutput(node, exu.OutputVariableType.Coordinates_t))
    return q, q_t


@dataclass
class MeshElement:
    """An Exudyn gear mesh element; ``state`` evaluates DTE and normal force at the converged state.

    Values are recomputed from the node coordinates instead of kept from the last user-function call,
    because the solver also calls the user function with perturbed coordinates for its Jacobian.
    """

    name: str
    object_number: int
    gear1: RigidBody
    gear2: RigidBody
    observe: MeshObserver | None
    last: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))

    def state(self, mbs: exu.MainSystem, t: float) -> np.ndarray:
        """``[dte (m), normal force (N)]`` at the current state (NaN if no observer was given)."""
        if self.observe is None:
            return self.last
        q1, q1_t = _coordinates(mbs, self.gear1.node)
        q2, q2_t = _coordinates(mbs, self.gear2.node)
        self.last[:] = self.observe(t, q1, q1_t, q2, q2_t)
        return self.last


def _add_generic(mbs: exu.MainSystem, gear1: RigidBody, gear2: RigidBody, uf, name: str) -> int:
    return int(
        mbs.AddObject(
            ei.ObjectGenericODE2(
                name=name,
                nodeNumbers=[gear1.node, gear2.node],
                massMatrix=np.zeros((12, 12)),
                forceUserFunction=uf,
                visualization=ei.VObjectGenericODE2(show=False),
            )
        )
    )


def add_mesh(
    mbs: exu.MainSystem,
    gear1: RigidBody,
    gear2: RigidBody,
    law: FullMeshLaw,
    observe: MeshObserver | None = None,
    name: str = "mesh",
) -> MeshElement:
    """Add a mesh element with a full 12-coordinate force law.

    Parameters
    ----------
    gear1, gear2 : RigidBody
        The meshing gears.
    law : FullMeshLaw
        ``law(t, q1, q1_t, q2, q2_t) -> (f1, f2)`` generalized forces on gear 1 and gear 2.
    observe : MeshObserver, optional
        ``observe(t, q1, q1_t, q2, q2_t) -> (dte, normal_force)`` used by sensors.
    """

    def uf(mbs_, t, item, q, q_t):
        q = np.asarray(q)
        q_t = np.asarray(q_t)
        f1, f2 = law(t, q[:6], q_t[:6], q[6:], q_t[6:])
        return np.concatenate((f1, f2))

    return MeshElement(name, _add_generic(mbs, gear1, gear2, uf, name), gear1, gear2, observe)


def add_loa_mesh(
    mbs: exu.MainSystem,
    gear1: RigidBody,
    gear2: RigidBody,
    d1: np.ndarray,
    d2: np.ndarray,
    law: NormalForceLaw,
    name: str = "mesh",
    dz1: np.ndarray | None = None,
    dz2: np.ndarray | None = None,
) -> MeshElement:
    """Add a mesh element with constant line-of-action vectors (cheap user function).

    Parameters
    ----------
    d1, d2 : (6,) float
        ``[n, r_c × n]`` of each gear: n the unit line-of-action direction in which gear 1 pushes
        gear 2 (global), r_c the vector from the gear centre to the contact point [m]. Deflection
        ``δ = d1·q1 − d2·q2``. For spur gears on z shafts the last entries are ±r_b.
    law : NormalForceLaw
        ``law(t, delta, tau, delta_t, tau_t, theta1) -> (F_n, M)``.
    dz1, dz2 : (6,) float, optional
        ``[0, w]`` of each gear per unit ``z`` across the face (``w`` the normal of the plane of action);
        default zero (a one-point mesh).

    Examples
    --------
    >>> import exudyn as exu
    >>> from mbs_gearbox.mbs.nodes import add_rigid_body
    >>> mbs = exu.SystemContainer().AddSystem()
    >>> g1 = add_rigid_body(mbs, (0, 0, 0), 1.0, (1e-3, 1e-3, 1e-3))
    >>> g2 = add_rigid_body(mbs, (0.1, 0, 0), 1.0, (1e-3, 1e-3, 1e-3))
    >>> m = add_loa_mesh(mbs, g1, g2, [0, 1, 0, 0, 0, 0.04], [0, 1, 0, 0, 0, -0.05],
    ...                  lambda t, d, tau, d_t, tau_t, th: (1e8 * d, 0.0))
    """
    d1 = np.asarray(d1, dtype=float)
    d2 = np.asarray(d2, dtype=float)
    dz1 = np.zeros(6) if dz1 is None else np.asarray(dz1, dtype=float)
    dz2 = np.zeros(6) if dz2 is None else np.asarray(dz2, dtype=float)
    if any(v.shape != (6,) for v in (d1, d2, dz1, dz2)):
        raise ValueError(
            f"d1, d2, dz1 and dz2 must have 6 entries, got {d1.shape}, {d2.shape}, {dz1.shape}, {dz2.shape}"
        )
    D = np.concatenate((-d1, d2))  # f = F_n·D + M Dz, δ = −D·q and τ = −Dz·q
    Dz = np.concatenate((-dz1, dz2))

    def uf(mbs_, t, item, q, q_t):
        q, q_t = np.asarray(q), np.asarray(q_t)
        F, M = law(t, -D @ q, -Dz @ q, -D @ q_t, -Dz @ q_t, q[5])
        return F * D + M * Dz

    def observe(t, q1, q1_t, q2, q2_t):
        delta = d1 @ q1 - d2 @ q2
        F, _ = law(t, delta, dz1 @ q1 - dz2 @ q2, d1 @ q1_t - d2 @ q2_t, dz1 @ q1_t - dz2 @ q2_t, q1[5])
        return delta, F

    return MeshElement(name, _add_generic(mbs, gear1, gear2, uf, name), gear1, gear2, observe)
