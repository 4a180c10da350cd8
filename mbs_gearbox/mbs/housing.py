"""The model's flexible housing in the simulation: the reduced body of :mod:`mbs_gearbox.parts.housing`
entered as an Exudyn item, its mounts to ground, and what the sensors read of it.

``formulation = 'linear'`` enters the body as a Craig-Bampton superelement with a rigid node per interface
(:func:`~mbs_gearbox.flex.superelement.add_superelement`), or, when every bore is evaluated by the force
bank, in its mounted eigen-coordinates (:func:`~mbs_gearbox.flex.superelement.add_modal_superelement`);
``'ffrf'`` as Exudyn's floating-frame body.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np

from ..flex.reduced_body import BodyHandle, ReducedBody, add_to_mbs
from ..flex.superelement import (
    ModalHandle,
    SuperelementHandle,
    add_modal_superelement,
    add_superelement,
    generalised_force_object,
    point_force_object,
)
from ..model import GearboxModel
from ..parts.frame import Frame
from ..parts.housing import HousingPart, housing_part
from .force_bank import MarkerPoint

OVT = exu.OutputVariableType


@dataclass
class FlexHousing:
    """The reduced housing of a model in a MainSystem.

    Attributes
    ----------
    part : HousingPart
        Geometry, reduced body, placement (simulation frame) and cache state.
    handle : BodyHandle (``formulation = 'ffrf'``), SuperelementHandle ('linear', rigid interface nodes) or
        ModalHandle ('linear' with the force bank: mounted eigen-coordinates, mounts folded in)
    mounts : dict mount name -> CartesianSpringDamper object number (markers [ground, housing]); empty
        for a ModalHandle (see :meth:`mount_force`)
    """

    part: HousingPart
    handle: BodyHandle | SuperelementHandle | ModalHandle
    mounts: dict[str, int]
    _state: tuple = (None, None, None)
    _series: tuple = (None, None, None)
    _map: tuple | None = None

    @property
    def body(self) -> ReducedBody:
        return self.part.body

    @property
    def centre(self) -> np.ndarray:
        return self.part.centre

    @property
    def linear(self) -> bool:
        return isinstance(self.handle, (SuperelementHandle, ModalHandle))

    @property
    def modal(self) -> bool:
        """Mounted eigen-coordinates: no interface markers, bearings only through the force bank."""
        return isinstance(self.handle, ModalHandle)

    def marker_node(self, interface: str) -> int:
        """The node whose rotation turns the interface marker's axes into simulation axes."""
        return self.handle.nodes[interface] if self.linear else self.handle.rigid_node

    def mount_names(self) -> list[str]:
        return list(self.mounts) if not self.modal else [n[len("mount_") :] for n in self.handle.springs]

    def mount_force(self, mbs: exu.MainSystem, name: str, x: tuple | None = None) -> np.ndarray:
        """Force of the housing on the ground at mount ``name`` (simulation axes) [N]; ``x``: the modal
        coordinates and rates of a modal housing if already read."""
        if self.modal:
            return self.handle.spring_force(mbs, f"mount_{name}", x)
        return np.asarray(mbs.GetObjectOutput(self.mounts[name], OVT.Force))

    def state(self, mbs: exu.MainSystem, t: float) -> tuple[np.ndarray, np.ndarray]:
        """``[u_f, φ_f, q]`` and rates (frame translation/rotation rates in simulation axes, modal
        coordinates), the same for both formulations; memoised per time (several sensors read it)."""
        if self._state[0] != t:
            if self.linear:
                x, x_t = self.handle.coordinates(mbs)
            else:
                rn, mn = self.handle.rigid_node, self.handle.modal_node
                q = np.asarray(mbs.GetNodeOutput(mn, OVT.Coordinates))
                x = np.concatenate((mbs.GetNodeOutput(rn, OVT.Coordinates), q))
                x_t = np.concatenate(
                    (
                        mbs.GetNodeOutput(rn, OVT.Velocity),
                        mbs.GetNodeOutput(rn, OVT.AngularVelocity),
                        mbs.GetNodeOutput(mn, OVT.Coordinates_t),
                    )
                )
            self._state = (t, x, x_t)
        return self._state[1], self._state[2]

    def state_series(self, mbs: exu.MainSystem, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`state` at n samples from the system ODE2 coordinates and velocities ``q``, ``v`` (n, N) of a
        linear housing; memoised for the last ``q`` (the recorded groups of one drain share it)."""
        if self._series[0] is not q:
            cols, M = self._state_map(mbs)
            self._series = (q, q[:, cols] @ M.T, v[:, cols] @ M.T)
        return self._series[1], self._series[2]

    def _state_map(self, mbs: exu.MainSystem) -> tuple[np.ndarray, np.ndarray]:
        if self._map is None:  # the global indices exist after Assemble()
            self._map = self.handle.state_map(mbs)
        return self._map

    def point_velocity_series(self, x_t: np.ndarray, point: str) -> np.ndarray:
        """:meth:`point_velocity` from the rates ``x_t`` (n, 6 + modes) of :meth:`state_series`; (n, 3)."""
        i = self.body.points[point]
        return x_t[:, :3] + np.cross(x_t[:, 3:6], self.body.positions[i]) + x_t[:, 6:] @ self.body.node_modes(i).T

    def mount_force_series(self, mbs: exu.MainSystem, name: str, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """:meth:`mount_force` of a modal housing at n samples of the system state; (n, 3)."""
        k, d = self.handle.springs[f"mount_{name}"]
        cols = self._state_map(mbs)[0]  # a modal housing's state map reads its modal node
        B = self.handle.interface_map(f"mount_{name}")[:3]
        return k * (q[:, cols] @ B.T) + d * (v[:, cols] @ B.T)

    def point_velocity(self, mbs: exu.MainSystem, t: float, point: str) -> np.ndarray:
        """Velocity of a measurement point, simulation axes (first order in the frame rotation)."""
        if not self.linear:
            return np.asarray(mbs.GetMarkerOutput(self.handle.point_markers[point], OVT.Velocity))
        i = self.body.points[point]
        x = self.body.positions[i]
        x_t = self.state(mbs, t)[1]
        w = x_t[3:6]
        # w x x written out: np.cross costs ~15 us a call (axis handling), this runs at every sample
        wx = np.array([w[1] * x[2] - w[2] * x[1], w[2] * x[0] - w[0] * x[2], w[0] * x[1] - w[1] * x[0]])
        return x_t[:3] + wx + self.body.node_modes(i) @ x_t[6:]

    def bank_point(self, interface: str) -> MarkerPoint:
        """The interface of a modal housing as a force-bank point (its motion ``V_i x``)."""
        ref = np.concatenate((self.centre + np.asarray(self.body.interfaces[interface].centre, float), np.zeros(3)))
        return MarkerPoint(self.handle.modal_node, np.zeros(3), ref, self.handle.interface_map(interface))

    def add_generalised_force(self, mbs: exu.MainSystem, G: np.ndarray, value, name: str = "") -> int:
        """Apply ``G value(t)`` on the body coordinates of :func:`mbs_gearbox.flex.checks.reduced_system` (a
        distributed surface load; ``G`` (6 + m, k)) to a 'linear' housing.

        Raises
        ------
        NotImplementedError
            For ``housing.formulation = 'ffrf'``.
        """
        if not self.linear:
            raise NotImplementedError(
                f"{name or 'a surface load'}: distributed loads on the housing need housing.formulation = 'linear'"
            )
        return generalised_force_object(mbs, self.handle, G, value, name)

    def add_point_force(self, mbs: exu.MainSystem, point: str, force, name: str = "") -> int:
        """Apply ``force(t) -> (3,)`` [N, simulation axes] at a measurement point."""
        if self.linear:
            return point_force_object(mbs, self.handle, self.body, point, force, name)
        return int(
            mbs.AddLoad(
                ei.LoadForceVector(
                    markerNumber=self.handle.point_markers[point],
                    bodyFixed=False,
                    loadVector=[0, 0, 0],
                    loadVectorUserFunction=lambda mbs_, t, vec: list(force(t)),
                )
            )
        )


def add_flexible_housing(
    mbs: exu.MainSystem, model: GearboxModel, frame: Frame, ground_body: int, modal: bool = False
) -> FlexHousing:
    """Reduce (cached) and add the flexible housing (any kind), every mount a spring-damper to ground.

    The mount spring is ``ObjectConnectorCartesianSpringDamper`` between a ground marker (marker 0) and
    the mount interface marker (marker 1); its ``Force`` output ``k (u_h - u_g) + d (v_h - v_g)`` is the
    force the housing exerts on the ground (simulation axes). ``modal`` (``formulation = 'linear'``
    only): the superelement in its mounted eigen-coordinates with the mount springs folded in
    (:func:`add_modal_superelement`); its bores are then reached through :meth:`bank_point` only.
    """
    h = model.housing
    part = housing_part(model, frame)
    body, centre = part.body, part.centre
    # axis-aligned frame: the mount stiffness axes are permuted
    springs = {
        f"mount_{m.name}": (
            np.abs(frame.rotation) @ np.asarray(m.stiffness, float),
            np.abs(frame.rotation) @ np.asarray(m.damping, float),
        )
        for m in h.mounts
    }
    if h.formulation == "linear" and modal:
        handle = add_modal_superelement(
            mbs, body, position=tuple(centre), modal_damping=h.modal_damping, springs=springs, name="housing"
        )
        return FlexHousing(part, handle, {})
    if h.formulation == "linear":
        handle = add_superelement(mbs, body, position=tuple(centre), modal_damping=h.modal_damping, name="housing")
    else:
        handle = add_to_mbs(
            mbs, body, position=tuple(centre), modal_damping=h.modal_damping, name="housing", show=False
        )
    mounts = {}
    for m in h.mounts:
        itf = body.interfaces[f"mount_{m.name}"]
        pos = np.asarray(itf.centre) + centre
        mg = mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=ground_body, localPosition=pos.tolist()))
        k, d = springs[itf.name]
        mounts[m.name] = int(
            mbs.AddObject(
                ei.CartesianSpringDamper(
                    name=f"mount_{m.name}",
                    markerNumbers=[mg, handle.markers[itf.name]],
                    stiffness=k.tolist(),
                    damping=d.tolist(),
                    visualization=ei.VCartesianSpringDamper(show=False),
                )
            )
        )
    return FlexHousing(part, handle, mounts)
