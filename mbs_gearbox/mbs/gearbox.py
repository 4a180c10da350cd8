"""An assembled gearbox: the Exudyn system and the handles of its shafts, meshes, bearings and housing.

:func:`mbs_gearbox.mbs.assembly.build_gearbox` returns a :class:`Gearbox`; the simulation, the sensors and
the tests read the state through it. Vectors it returns are in gearbox coordinates (the model file's
frame); the system itself runs in the simulation frame of :mod:`mbs_gearbox.parts.frame`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import exudyn as exu
import numpy as np

from .. import gears
from ..gears.face_load import peak_line_load
from ..model import GearboxModel
from ..parts import GearboxParts, PairPart, StaticSolution
from ..parts.frame import Frame
from .bearing_element import BearingElement, LinearLaw, MapLaw
from .drive import Drive, Motor, Rotor, SpeedProfile
from .flex_shaft import FlexShaft
from .force_bank import ForceBank
from .housing import FlexHousing
from .mesh_law import MeshLaw
from .nodes import RigidBody, add_body_marker
from .sensors import SensorSet
from .worm import WORM_REFERENCE

OVT = exu.OutputVariableType


@dataclass
class ShaftBody:
    """A shaft: body handles, mass properties (simulation frame) and speed ratio to the input.

    A flexible shaft (``flex`` set) has ``body`` = its floating frame (spin coordinate, loads) and
    ``centre`` = its frame origin (the shaft start); mass properties are those of the rigid shaft with
    its gears. A worm shaft (``worm``) spins about global y: its body axes are the simulation axes turned by
    :data:`~mbs_gearbox.mbs.worm.WORM_REFERENCE`. Use :meth:`gear_body` and :meth:`marker_at` rather than
    ``body`` for gears and stations.
    """

    name: str
    body: RigidBody
    mass: float
    centre: np.ndarray
    inertia: np.ndarray
    polar: float
    ratio: float
    flex: FlexShaft | None = None
    worm: bool = False

    def gear_body(self, gear: str) -> tuple[RigidBody, np.ndarray]:
        """Body the mesh of ``gear`` acts on and its node reference point (simulation frame)."""
        if self.flex is None:
            return self.body, self.centre
        return self.flex.gears[gear], self.flex.gear_centres[gear]

    def local(self, point: np.ndarray) -> np.ndarray:
        """``point`` (simulation frame) in the body axes of a rigid shaft, about its centre of mass."""
        r = np.asarray(point, float) - self.centre
        return WORM_REFERENCE.T @ r if self.worm else r

    def marker_at(self, mbs: exu.MainSystem, point: np.ndarray, seat: str | None = None) -> int:
        """Rigid marker at ``point`` (simulation frame): a body marker on a rigid shaft; the marker of
        seat ``seat`` (a gear or bearing on the shaft) on a flexible one."""
        if self.flex is None:
            return add_body_marker(mbs, self.body, tuple(self.local(point)))
        if seat is None or f"seat_{seat}" not in self.flex.handle.markers:
            raise NotImplementedError(
                f"shaft {self.name!r} is flexible: loads and rings attach at its gear and "
                f"bearing seats only, not at {seat or 'a free station'!r}"
            )
        return self.flex.seat_marker(seat)


@dataclass
class GearMesh:
    """A gear mesh: the two gear bodies, its line-of-action vectors (node coordinates), tilt vector ``dz`` (the
    slice at ``zeta`` across the face is compressed by ``(d1 + zeta dz) . q1 - (d2 + zeta dz) . q2``) and force
    law.

    ``object_number`` is the mesh's own Exudyn item, or None when the force bank evaluates it.
    """

    name: str
    part: PairPart
    gear1: RigidBody
    gear2: RigidBody
    d1: np.ndarray
    d2: np.ndarray
    drive_sign: int
    law: MeshLaw
    table: gears.MeshTable
    m_eq: float
    static_force: float
    static_ste: float
    object_number: int | None = None
    dz: np.ndarray = field(default_factory=lambda: np.zeros(6))

    @property
    def n_slices(self) -> int:
        """Slices across the face (1: one point)."""
        return self.law.fast.n_slices

    def slice_positions(self) -> tuple[np.ndarray, np.ndarray]:
        """Centres and widths of the slices along the common shaft axis from the face centre [m],
        ascending (the order of :meth:`face_series`)."""
        s = face_sign_of(self.dz, self.d1)
        order = np.argsort(s * self.law.fast.z)
        return s * self.law.fast.z[order], self.law.fast.width[order]

    def evaluate(self, mbs: exu.MainSystem, t: float) -> tuple[float, float, float]:
        """``(dte [m], force [N], mesh position [-])`` at the current state."""
        q1, q1t = _node_state(mbs, self.gear1.node)
        q2, q2t = _node_state(mbs, self.gear2.node)
        return self.evaluate_at(t, q1, q1t, q2, q2t)

    def evaluate_series(
        self, t: np.ndarray, q1: np.ndarray, q1t: np.ndarray, q2: np.ndarray, q2t: np.ndarray
    ) -> np.ndarray:
        """:meth:`evaluate_at` at n samples of the two gear nodes' coordinates and velocities (n, 6); (n, 3)."""
        delta, force, _, _, _ = self._law_series(t, q1, q1t, q2, q2t)
        position = gears.mesh_position(self.drive_sign * q1[:, 5], self.part.z_driving)
        return np.column_stack((delta, force, position))

    def _law_series(self, t, q1, q1t, q2, q2t):
        delta = q1 @ self.d1 - q2 @ self.d2
        delta_t = q1t @ self.d1 - q2t @ self.d2
        tau, tau_t = q1 @ self.dz - q2 @ self.dz, q1t @ self.dz - q2t @ self.dz
        force, moment, slices = self.law.forces(t, delta, tau, delta_t, tau_t, q1[:, 5])
        return delta, force, tau, moment, slices

    def face_series(
        self, t: np.ndarray, q1: np.ndarray, q1t: np.ndarray, q2: np.ndarray, q2t: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Load across the face at n samples: ``(face (n, 4), line loads (n, N))``.

        ``face`` columns: misalignment [m] (the extra compression across the face width from the gears' relative
        tilt, positive growing along the gearbox's common shaft axis, the simulation frame's z), tilting moment
        about the face centre [N m],
        load centre from the face centre along that axis [m] and the peak-to-mean line load ``w_max / w_m``
        (the face load factor K_Hbeta of the drive flank; 1 without load); line loads [N/m] per slice in the
        order of :meth:`slice_positions`.
        """
        _, force, tau, moment, slices = self._law_series(t, q1, q1t, q2, q2t)
        s = face_sign_of(self.dz, self.d1)
        z, width = self.slice_positions()
        order = np.argsort(s * self.law.fast.z)
        w = slices[:, order] / width
        b = float(width.sum())
        with np.errstate(invalid="ignore", divide="ignore"):
            centre = np.where(force != 0.0, s * moment / force, 0.0)
            peak = np.where(force > 0.0, peak_line_load(np.clip(w, 0.0, None)) * b / force, 1.0)
        return np.column_stack((s * tau * b, s * moment, centre, peak)), w

    def evaluate_at(self, t: float, q1, q1t, q2, q2t) -> tuple[float, float, float]:
        """:meth:`evaluate` from the two gear nodes' coordinates and velocities."""
        row = self.evaluate_series(np.array([t], float), *(np.asarray(x, float)[None] for x in (q1, q1t, q2, q2t)))[0]
        return float(row[0]), float(row[1]), float(row[2])


def face_sign_of(dz: np.ndarray, d1: np.ndarray) -> float:
    """+1 when the table's slice positions run along the common shaft axis (``dz = +[0, z x f]``),
    -1 against it (see :func:`mbs_gearbox.parts.gearing.mesh_tilt_vectors`)."""
    return -1.0 if float(np.dot(dz[3:], np.cross([0.0, 0.0, 1.0], d1[:3]))) < 0 else 1.0


@dataclass
class GearboxBearing:
    """A bearing: its connector (None when the force bank evaluates it, ``bank_index`` its row there), its
    centre (simulation frame), what carries the outer ring, and how its frame J0 is oriented.

    J0 in simulation axes is ``A(frame_node) @ axes``: ``frame_node`` the node whose rotation turns the
    outer marker's axes (None: fixed), ``axes`` J0 in those axes (identity, or the worm reference rotation
    for a worm shaft's bearing).
    """

    name: str
    centre: np.ndarray
    outer: str  # 'ground', 'housing' or the outer shaft's name
    element: BearingElement | None = None
    frame_node: int | None = None
    law: MapLaw | LinearLaw | None = None
    bank_index: int | None = None
    axes: np.ndarray = field(default_factory=lambda: np.eye(3))


@dataclass
class Gearbox:
    """An assembled gearbox (``mbs.Assemble()`` done).

    Attributes
    ----------
    sensors : SensorSet
        What a run records (one group per topic of ``docs/recording.md``).
    load_probes : dict
        Element name -> ``probe(mbs) -> |load|``, for failure reports.
    torque : float
        Load torque T0 at the output [N m].
    force_bank : ForceBank or None
        The one Exudyn item that evaluates the map bearings, meshes, modal damping and road load.
    statics : StaticSolution or None
        The quasi-static equilibrium of the shafts the model was prepared with.
    rotors : dict of str -> Rotor
        The drive motor's rotor (``"motor"``) and the load machine (``"load_machine"``) on their couplings.
    """

    system: exu.SystemContainer
    mbs: exu.MainSystem
    model: GearboxModel
    parts: GearboxParts
    frame: Frame
    shafts: dict[str, ShaftBody]
    meshes: dict[str, GearMesh]
    bearings: dict[str, GearboxBearing]
    drive: Drive | Motor | None
    profile: SpeedProfile
    housing: FlexHousing | None
    sensors: SensorSet
    load_probes: dict
    torque: float
    notes: list[str] = field(default_factory=list)
    force_bank: ForceBank | None = None
    statics: StaticSolution | None = None
    rotors: dict[str, Rotor] = field(default_factory=dict)

    @property
    def has_constraints(self) -> bool:
        return self.drive is not None and self.drive.mode == "constraint"

    def bearing_load(self, name: str) -> np.ndarray:
        """``[Fx, Fy, Fz, Mx, My, Mz]`` the shaft puts on the outer ring, gearbox coordinates."""
        b = self.bearings[name]
        if b.bank_index is not None:  # the bank's loads are in simulation axes
            L = self.force_bank.bearing_load(self.mbs, b.bank_index)
            return np.concatenate((self.frame.to_gearbox(L[:3]), self.frame.to_gearbox(L[3:])))
        f = np.asarray(self.mbs.GetObjectOutput(b.element.object_number, OVT.ForceLocal))
        m = np.asarray(self.mbs.GetObjectOutput(b.element.object_number, OVT.TorqueLocal))
        A = b.axes
        if b.frame_node is not None:
            A = np.asarray(self.mbs.GetNodeOutput(b.frame_node, OVT.RotationMatrix)).reshape(3, 3) @ A
        return np.concatenate((self.frame.to_gearbox(A @ f), self.frame.to_gearbox(A @ m)))


def _node_state(mbs: exu.MainSystem, node: int) -> tuple[np.ndarray, np.ndarray]:
    return (
        np.asarray(mbs.GetNodeOutput(node, OVT.Coordinates)),
        np.asarray(mbs.GetNodeOutput(node, OVT.Coordinates_t)),
    )
