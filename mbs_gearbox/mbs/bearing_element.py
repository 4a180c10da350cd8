"""Bearing elements between a housing marker (marker 0) and a shaft marker (marker 1).

Both use ``ObjectConnectorRigidBodySpringDamper``; all quantities are in the bearing frame J0
(the housing marker's frame; z = bearing axis = global z for the shafts of this layer).

What Exudyn hands over (probed on 1.13.6 with ``NodeRigidBodyRxyz`` shafts): ``rotation`` holds the
Tait–Bryan Rxyz angles of the relative rotation, ``[θx, θy, θz]``: θx, θy are the tilts about the
housing x, y axes, θz is the spin **wrapped into (−π, π]** (it jumps every half revolution), and
``angularVelocity`` is the relative angular velocity in J0, whose z entry is the spin speed and whose
x, y entries contain spin × tilt (a tilted spinning shaft shows ω_y = −Ω θx with no tilt motion).
The user-function variant therefore gives the law the tilts and the true tilt *rates*
(``d/dt [θx, θy]``, solved from ω) with the spin entries zeroed, so the shaft's spin never loads the
bearing and a tilt damper does not brake a statically tilted spinning shaft.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np

from ..bearings import BearingForceLaw, StiffnessMap, map_kernel

BearingLaw = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]
"""``law(disp, rot, vel, angvel) -> [Fx, Fy, Fz, Mx, My, Mz]`` in the bearing frame J0.

disp [m], vel [m/s]: shaft (inner ring) relative to housing (outer ring); rot = [θx, θy, 0] [rad] tilts,
angvel = [θx_t, θy_t, 0] [rad/s] tilt rates. Returns the load the shaft puts on the housing
[N, N m] (for a linear bearing ``+K·x + D·x_t``); the shaft receives the opposite. Mz is a drag torque
about the axis (0 for a frictionless bearing)."""


@dataclass(frozen=True)
class BearingElement:
    """Handles of a bearing connector; outputs ``ForceLocal``/``TorqueLocal`` are in J0."""

    name: str
    object_number: int
    marker_housing: int
    marker_shaft: int


def tilt_rates(rot: np.ndarray, angvel: np.ndarray) -> tuple[float, float]:
    """Rates of the relative Rxyz angles θx, θy from the relative angular velocity in J0.

    ω = e_x θx_t + Rx(θx) e_y θy_t + a θz_t with a the tilted axis, solved in closed form.
    """
    # scalar math: called once per connector evaluation, where numpy's per-call overhead dominates
    a0, a1 = float(rot[0]), float(rot[1])
    w0, w1, w2 = float(angvel[0]), float(angvel[1]), float(angvel[2])
    s0, c0 = math.sin(a0), math.cos(a0)
    spin_t = (-s0 * w1 + c0 * w2) / math.cos(a1)
    return w0 - math.sin(a1) * spin_t, c0 * w1 + s0 * w2


def _frame(axis_rotation: np.ndarray | None) -> np.ndarray:
    R = np.eye(3) if axis_rotation is None else np.asarray(axis_rotation, dtype=float)
    if R.shape != (3, 3) or not np.allclose(R.T @ R, np.eye(3), atol=1e-10):
        raise ValueError("axis_rotation must be a 3x3 rotation matrix (marker frame -> bearing frame)")
    return R


def _turned(mbs: exu.MainSystem, marker: int, R: np.ndarray) -> int:
    """``marker`` itself, or for a rotation ``R`` (columns: the bearing axes in the marker's axes) a copy of it
    whose axes are the bearing's: its ``localHT`` rotation times ``R``. Exudyn 1.13 deprecates the connector's
    own ``rotationMarker0/1`` for this."""
    if np.array_equal(R, np.eye(3)):
        return marker
    d = dict(mbs.GetMarker(marker))
    d.pop("name", None)
    H = np.array(d["localHT"], dtype=float)
    H[:3, :3] = H[:3, :3] @ R
    d["localHT"] = H
    d.pop("localPosition", None)  # the translation of localHT (a MarkerBodyRigid reports both)
    return int(mbs.AddMarker(d))


def _bearing_markers(
    mbs: exu.MainSystem,
    marker_housing: int,
    marker_shaft: int,
    axis_rotation: np.ndarray | None,
    shaft_rotation: np.ndarray | None,
) -> list[int]:
    """The connector's markers 0 and 1 with the bearing axes: ``axis_rotation`` in the housing marker's axes,
    ``shaft_rotation`` in the shaft marker's (default: the housing marker's)."""
    R0 = _frame(axis_rotation)
    R1 = R0 if shaft_rotation is None else _frame(shaft_rotation)
    return [_turned(mbs, marker_housing, R0), _turned(mbs, marker_shaft, R1)]


def _add_user_bearing(
    mbs: exu.MainSystem,
    marker_housing: int,
    marker_shaft: int,
    uf,
    axis_rotation: np.ndarray | None,
    name: str,
    shaft_rotation: np.ndarray | None = None,
) -> BearingElement:
    obj = mbs.AddObject(
        ei.RigidBodySpringDamper(
            name=name,
            markerNumbers=_bearing_markers(mbs, marker_housing, marker_shaft, axis_rotation, shaft_rotation),
            stiffness=np.zeros((6, 6)),
            damping=np.zeros((6, 6)),
            springForceTorqueUserFunction=uf,
            visualization=ei.VRigidBodySpringDamper(show=False),
        )
    )
    return BearingElement(name, int(obj), marker_housing, marker_shaft)


def add_bearing(
    mbs: exu.MainSystem,
    marker_housing: int,
    marker_shaft: int,
    law: BearingLaw,
    axis_rotation: np.ndarray | None = None,
    name: str = "bearing",
) -> BearingElement:
    """Bearing with a Python force law (e.g. a 6-dof stiffness-map law).

    Parameters
    ----------
    marker_housing, marker_shaft : int
        Rigid markers at the bearing centre on the housing (J0 side) and on the shaft.
    law : BearingLaw
        ``law(disp, rot, vel, angvel) -> 6 values`` in the bearing frame, see :data:`BearingLaw`.
    axis_rotation : (3, 3), optional
        Columns = bearing axes in marker axes; z must be the spin axis.
    """

    def uf(mbs_, t, item, disp, rot, vel, angvel, stiffness, damping, rotJ0, rotJ1, offset):
        rx_t, ry_t = tilt_rates(rot, angvel)
        return law(disp, np.array([rot[0], rot[1], 0.0]), vel, np.array([rx_t, ry_t, 0.0]))

    return _add_user_bearing(mbs, marker_housing, marker_shaft, uf, axis_rotation, name)


StateLaw = Callable[[np.ndarray], Sequence[float]]
"""``law(state) -> [Fx, Fy, Fz, Mx, My, Mz]``: the load on the housing in J0 from the raw connector state
``(displacement 3, Rxyz rotation 3, velocity 3, angular velocity 3)`` as Exudyn hands it over (spin
wrapped, ω with spin x tilt, see the module docstring): the law itself drops the spin and solves the
tilt rates (e.g. the compiled map law :func:`mbs_gearbox.bearings.map_kernel.housing_load`)."""


def add_state_bearing(
    mbs: exu.MainSystem,
    marker_housing: int,
    marker_shaft: int,
    law: StateLaw,
    axis_rotation: np.ndarray | None = None,
    name: str = "bearing",
    shaft_rotation: np.ndarray | None = None,
) -> BearingElement:
    """Bearing whose law takes the raw connector state in one array (one call, no per-call adapters).

    Same element as :func:`add_bearing`; the law receives what :func:`add_bearing`'s adapter would
    convert (``tilt_rates``, spin zeroed), see :data:`StateLaw`.
    """

    def uf(mbs_, t, item, disp, rot, vel, angvel, stiffness, damping, rotJ0, rotJ1, offset):
        return law(np.concatenate((disp, rot, vel, angvel)))

    return _add_user_bearing(mbs, marker_housing, marker_shaft, uf, axis_rotation, name, shaft_rotation)


def add_linear_bearing(
    mbs: exu.MainSystem,
    marker_housing: int,
    marker_shaft: int,
    stiffness: np.ndarray,
    damping: np.ndarray | None = None,
    axis_rotation: np.ndarray | None = None,
    name: str = "bearing",
    shaft_rotation: np.ndarray | None = None,
) -> BearingElement:
    """Constant-stiffness bearing without user function.

    Parameters
    ----------
    stiffness, damping : (6, 6) or (6,) float
        In J0 [N/m, N m/rad; N s/m, N m s/rad]. Row/column 5 (spin) must be zero, since the spin
        angle Exudyn uses wraps at ±π. Keep the tilt damping (entries 3, 4) zero for a spinning
        shaft: the built-in damper acts on ω, whose x/y parts contain spin × tilt.
    """
    K = np.diag(stiffness) if np.ndim(stiffness) == 1 else np.asarray(stiffness, dtype=float)
    D = (
        np.zeros((6, 6))
        if damping is None
        else (np.diag(damping) if np.ndim(damping) == 1 else np.asarray(damping, dtype=float))
    )
    if K.shape != (6, 6) or D.shape != (6, 6):
        raise ValueError("stiffness and damping must be 6x6 or 6 diagonal values")
    if np.any(K[5, :] != 0) or np.any(K[:, 5] != 0) or np.any(D[5, :] != 0) or np.any(D[:, 5] != 0):
        raise ValueError("stiffness/damping row and column 5 (spin about the bearing axis) must be zero")
    obj = mbs.AddObject(
        ei.RigidBodySpringDamper(
            name=name,
            markerNumbers=_bearing_markers(mbs, marker_housing, marker_shaft, axis_rotation, shaft_rotation),
            stiffness=K,
            damping=D,
            visualization=ei.VRigidBodySpringDamper(show=False),
        )
    )
    return BearingElement(name, int(obj), marker_housing, marker_shaft)


def bearing_load(mbs: exu.MainSystem, bearing: BearingElement) -> np.ndarray:
    """Current ``[Fx, Fy, Fz, Mx, My, Mz]`` in J0 (load on the housing) [N, N m]."""
    f = mbs.GetObjectOutput(bearing.object_number, exu.OutputVariableType.ForceLocal)
    m = mbs.GetObjectOutput(bearing.object_number, exu.OutputVariableType.TorqueLocal)
    return np.concatenate((f, m))


def inner_ring_law(force: Callable[[np.ndarray, np.ndarray], np.ndarray]) -> BearingLaw:
    """Adapt ``force(disp6, vel6) -> load on the inner ring`` (e.g. ``BearingForceLaw.force`` of
    ``bearings/``, 6-vectors (dx, dy, dz, rx, ry, rz)) to a :data:`BearingLaw` (load on the housing)."""

    def law(disp, rot, vel, angvel):
        return -np.asarray(force(np.concatenate((disp, rot)), np.concatenate((vel, angvel))))

    return law


class MapLaw:
    """Stiffness-map force law of one bearing (on the inner ring, bearing frame), counting the evaluations
    outside the map (``outside / calls``: the extrapolated share, reported after a run).

    Parameters
    ----------
    stiffness_map : StiffnessMap
        The map of the bearing as if it carried +z thrust.
    beta : float
        Stiffness-proportional damping factor [s].
    mirror : (6,) array
        Sign vector that turns the +z map into the bearing (``parts.bearings.map_mirror``).

    Attributes
    ----------
    law : BearingForceLaw
    mirror : (6,) array
    counts : (2,) int64 array
        Evaluations, out-of-map evaluations (the force bank makes it a row of its own counter array).
    """

    def __init__(self, stiffness_map: StiffnessMap, beta: float, mirror: np.ndarray):
        self.law = BearingForceLaw(stiffness_map, beta=beta)
        self.mirror = np.ascontiguousarray(mirror, dtype=float)
        self.counts = np.zeros(2, np.int64)
        self._key = None
        self._last = None
        self._state_key = None
        self._state_last = None

    @property
    def stiffness_map(self) -> StiffnessMap:
        return self.law.stiffness_map

    @property
    def beta(self) -> float:
        return self.law.beta

    @property
    def calls(self) -> int:
        return int(self.counts[0])

    @property
    def outside(self) -> int:
        return int(self.counts[1])

    def housing_load(self, state: np.ndarray) -> list[float]:
        """The law as a :data:`StateLaw` (compiled: ``map_kernel.housing_load``), with the same one-entry
        cache as :meth:`__call__` (the sensors read ForceLocal and TorqueLocal)."""
        key = state.tobytes()
        if key == self._state_key:
            return self._state_last
        m = self.stiffness_map
        out = np.empty(6)
        outside = map_kernel.housing_load(m.coef, m.box, self.mirror, self.beta, state, out)
        self.counts += (1, bool(outside))
        self._state_key, self._state_last = key, out.tolist()
        return self._state_last

    def __call__(self, q, v) -> np.ndarray:
        """Load on the inner ring ``(6,)`` at the relative motion ``q``, ``v`` (bearing frame)."""
        # one-entry cache: the sensors read ForceLocal and then TorqueLocal of the converged state and each
        # read calls the user function; the second one (about a third of all calls in the quick start) is served here
        key = (np.asarray(q, float).tobytes(), np.asarray(v, float).tobytes())
        if key == self._key:
            return self._last.copy()
        S = self.mirror
        F, out = self.law.force_and_flag(S * q, S * v)
        F = np.array(F) * S
        self.counts += (1, bool(out))
        self._key, self._last = key, F
        return F.copy()


class LinearLaw:
    """The law of a linear bearing for the force bank: 6x6 stiffness and damping (bearing frame, load on the
    housing ``K x + C x'``) at each of ``speeds`` [rad/s] of the shaft, interpolated linearly between them.

    Attributes
    ----------
    speeds : (n,) array
    stiffness, damping : (n, 6, 6) arrays
    """

    def __init__(self, speeds: np.ndarray, stiffness: np.ndarray, damping: np.ndarray):
        self.speeds = np.ascontiguousarray(speeds, dtype=float).reshape(-1)
        self.stiffness = np.ascontiguousarray(stiffness, dtype=float).reshape(-1, 6, 6)
        self.damping = np.ascontiguousarray(damping, dtype=float).reshape(-1, 6, 6)
        if not (len(self.speeds) == len(self.stiffness) == len(self.damping) >= 1):
            raise ValueError("LinearLaw needs one 6x6 stiffness and damping per speed")
