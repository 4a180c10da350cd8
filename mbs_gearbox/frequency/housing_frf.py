"""FRFs of the housing alone on its mounts: bearing-seat loads -> housing node motion (the TPA receiver).

Transfer-path analysis splits the gearbox into the active side (shafts, gears, bearings) and the passive
side, the housing. The paths are the loads on the bearings' outer rings; their FRFs here are those of the
**decoupled receiver**: the housing's reduced body on its mounts with the shafts and bearings removed
(:meth:`~mbs_gearbox.frequency.linear_model.LinearModel.housing_mounted`). For that convention the
housing response is exactly ``y = H F`` with ``F`` the coupled (operational) bearing loads, the loads a
bearing-force sensor measures and the time domain records; the FRFs of the assembled gearbox would
instead go with blocked forces, which nothing measures or records here.

Conventions: loads and motions in gearbox coordinates (the model file's axes); a load is a force [N] or
moment [N m] on the outer ring at the bearing centre, components ``Fx Fy Fz Mx My Mz``; a node is a
kept node of the housing's reduced body (local index: surface nodes, interface nodes, measurement
points), its motion the rigid motion of the floating frame plus the elastic modes, to first order.

Example
-------
Velocity FRFs from the forces on the housing bearings to the named points of the quick-start housing
(needs the reduced housing, as ``linear_model`` does):

>>> from mbs_gearbox.frequency import linear_model
>>> from mbs_gearbox.model import load
>>> lm = linear_model(load("models/quickstart.toml"))                              # doctest: +SKIP
>>> A, paths = bearing_load_inputs(lm)                                             # doctest: +SKIP
>>> C = housing_node_outputs(lm, list(lm.housing.points.values()))                 # doctest: +SKIP
>>> housing_frf(lm, np.array([500.0, 1000.0]), C, A).shape, paths[0]               # doctest: +SKIP
((2, 6, 12), 'in_front.Fx')
"""

from __future__ import annotations

import numpy as np

from ..threads import one_blas_thread
from .linear_model import LinearModel, skew

LOAD_COMPONENTS = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
_QUANTITY_POWER = {"displacement": 0, "velocity": 1, "acceleration": 2}


def housing_bearings(lm: LinearModel) -> list[str]:
    """Names of the bearings whose outer ring sits in the flexible housing: the transfer paths."""
    return [n for n, b in lm.bearings.items() if b.outer == "housing"]


def bearing_load_inputs(
    lm: LinearModel, bearings: list[str] | None = None, components: tuple[str, ...] = ("Fx", "Fy", "Fz")
) -> tuple[np.ndarray, list[str]]:
    """Generalised housing loads of unit bearing loads: ``(n_h, n_paths)`` columns and path labels.

    Column ``(i, c)`` is the force on the housing coordinates of a unit load component ``c`` (gearbox
    axes) on the outer ring of bearing ``i``, ``-B_i^T`` of the linearised bearing restricted to the
    housing (its outer ring moves with the bore marker). Labels are ``"<bearing>.<component>"``.
    """
    names = housing_bearings(lm) if bearings is None else list(bearings)
    bad = [c for c in components if c not in LOAD_COMPONENTS]
    if bad:
        raise ValueError(f"components {bad} not in {LOAD_COMPONENTS}")
    outside = [n for n in names if n not in lm.bearings or lm.bearings[n].outer != "housing"]
    if outside:
        raise ValueError(f"bearings {outside} are not seated in the flexible housing ({housing_bearings(lm)})")
    ih = lm.blocks["housing"]
    R = np.kron(np.eye(2), lm.frame.rotation)  # gearbox -> simulation axes, forces and moments
    cols = [LOAD_COMPONENTS.index(c) for c in components]
    A = np.hstack([-lm.bearings[n].B[:, ih].T @ R[:, cols] for n in names])
    return A, [f"{n}.{c}" for n in names for c in components]


def housing_node_outputs(lm: LinearModel, nodes: list[int] | np.ndarray) -> np.ndarray:
    """Displacement map of housing nodes, ``(3 n_nodes, n_h)``: rows ``x, y, z`` (gearbox axes) per node.

    ``u = [I, -[r]_x] x_frame + Psi_node q`` with ``r`` the node's position from the frame origin (the
    same first-order kinematics as the recorded point velocities, ``mbs.housing``).
    """
    if lm.housing is None:
        raise ValueError("the model has no flexible housing (or rigid_housing=True)")
    body = lm.housing
    nodes = np.asarray(nodes, int)
    if nodes.size and (nodes.min() < 0 or nodes.max() >= len(body.positions)):
        raise ValueError(f"nodes must be kept-node indices in 0..{len(body.positions) - 1}")
    R = lm.frame.rotation
    rows = [R.T @ np.hstack([np.eye(3), -skew(body.positions[i]), body.node_modes(int(i))]) for i in nodes.tolist()]
    return np.vstack(rows) if rows else np.zeros((0, 6 + body.n_modes))


def housing_frf(
    lm: LinearModel,
    frequency: np.ndarray,
    outputs: np.ndarray,
    inputs: np.ndarray,
    quantity: str = "velocity",
) -> np.ndarray:
    """FRFs of the housing on its mounts: ``(i w)^k C (K - w^2 M + i w D)^-1 A`` per frequency line.

    Parameters
    ----------
    lm : LinearModel
        With a flexible housing.
    frequency : ndarray, shape (n_f,)
        Line frequencies [Hz].
    outputs : ndarray, shape (n_out, n_h)
        Output map, e.g. :func:`housing_node_outputs`.
    inputs : ndarray, shape (n_h, n_paths)
        Input map, e.g. :func:`bearing_load_inputs`.
    quantity : {"displacement", "velocity", "acceleration"}
        ``k = 0, 1, 2``.

    Returns
    -------
    ndarray, shape (n_f, n_out, n_paths), complex
    """
    if quantity not in _QUANTITY_POWER:
        raise ValueError(f"quantity must be one of {tuple(_QUANTITY_POWER)}, got {quantity!r}")
    M, D, K = lm.housing_mounted()
    n = M.shape[0]
    if outputs.shape[1] != n or inputs.shape[0] != n:
        raise ValueError(f"outputs must be (n_out, {n}) and inputs ({n}, n_paths)")
    w = 2.0 * np.pi * np.asarray(frequency, float)
    Z = K[None] - w[:, None, None] ** 2 * M[None] + 1j * w[:, None, None] * D[None]
    with one_blas_thread():
        X = np.linalg.solve(Z, np.broadcast_to(inputs, (len(w),) + inputs.shape))
    return (1j * w[:, None, None]) ** _QUANTITY_POWER[quantity] * (outputs[None] @ X)
