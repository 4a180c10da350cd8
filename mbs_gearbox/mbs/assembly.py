"""Assembly of a whole gearbox model into one Exudyn ``MainSystem``.

:func:`build_gearbox` turns a model and its derived parts into rigid shaft bodies (``Rxyz`` nodes at
the centres of mass, spinning about the simulation z axis), line-of-action gear meshes driven by the
STE tables, stiffness-map or linear bearings to the ground, to a reduced flexible box housing or to
another shaft (pilot bearings), the speed drive, the road load, the excitations and one sensor group
per topic of ``docs/recording.md``. Every recorded vector is turned back to gearbox coordinates.
The meshes and the map bearings on rigid nodes are evaluated together by one Exudyn item
(:mod:`mbs_gearbox.mbs.force_bank`); bearings on FFRF markers keep a connector each.

Initial state: every shaft spins at its ratio of the start speed. With ``load_ramp > 0`` (operating
points) everything starts unloaded, which is an equilibrium, and the load torque rises smoothly, so the
bearings take their static deflection quasi-statically (a static solve of shafts spinning under a speed
constraint is not available in Exudyn, and a sudden full load on unloaded ball bearings, whose stiffness
is zero at zero load, destabilised the tracked-vehicle model). Without a ramp (run-ups, which record
from t = 0) the load acts from the start and the driven shaft of each pair starts turned by the static
STE at the run's nominal mesh force, so the meshes start near their static compression.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np

from mbs_gearbox import gears
from mbs_gearbox.bearings import BearingForceLaw, StiffnessMap, map_kernel
from mbs_gearbox.mbs.bearing_element import (
    BearingElement,
    add_bearing,
    add_linear_bearing,
    add_state_bearing,
    inner_ring_law,
)
from mbs_gearbox.mbs.drive import (
    Drive,
    RoadLoad,
    SpeedProfile,
    add_load_torque,
    add_speed_drive,
    add_torque_ripple,
    ramped_road_torque,
)
from mbs_gearbox.mbs.excitations import add_harmonic_force, add_station_imbalance, harmonic_force
from mbs_gearbox.mbs.flex_shaft import FlexShaft, add_flexible_shaft
from mbs_gearbox.mbs.force_bank import ForceBank, marker_point
from mbs_gearbox.mbs.frame import Frame, model_frame
from mbs_gearbox.mbs.housing import FlexHousing, add_housing
from mbs_gearbox.mbs.mesh_element import MeshElement, add_loa_mesh
from mbs_gearbox.mbs.mesh_law import MeshLaw
from mbs_gearbox.mbs.nodes import RigidBody, add_body_marker, add_rigid_body
from mbs_gearbox.mbs.sensors import SensorBank
from mbs_gearbox.model import GearboxModel
from mbs_gearbox.parts import GearboxParts, PairPart, constant_stiffness_table, mesh_forces, output_torque
from mbs_gearbox.statics import solve_statics, time_domain_map

OVT = exu.OutputVariableType
Z_AXIS = np.array([0.0, 0.0, 1.0])
#: PI speed controller: integral corner frequency [Hz] (kp = kd 2 pi f)
CONTROLLER_CORNER_HZ = 10.0
#: damping ratio of an engaged clutch's torsional coupling
CLUTCH_DAMPING_RATIO = 0.02


@dataclass
class ShaftBody:
    """A shaft: body handles, mass properties (simulation frame) and speed ratio to the input.

    A flexible shaft (``flex`` set) has ``body`` = its floating frame (spin coordinate, loads) and
    ``centre`` = its frame origin (the shaft start); mass properties are those of the rigid shaft with
    its gears. Use :meth:`gear_body` and :meth:`marker_at` rather than ``body`` for gears and stations.
    """

    name: str
    body: RigidBody
    mass: float
    centre: np.ndarray
    inertia: np.ndarray
    polar: float
    ratio: float
    flex: FlexShaft | None = None

    def gear_body(self, gear: str) -> tuple[RigidBody, np.ndarray]:
        """Body the mesh of ``gear`` acts on and its node reference point (simulation frame)."""
        if self.flex is None:
            return self.body, self.centre
        return self.flex.gears[gear], self.flex.gear_centres[gear]

    def marker_at(self, mbs: exu.MainSystem, point: np.ndarray, seat: str | None = None) -> int:
        """Rigid marker at ``point`` (simulation frame): a body marker on a rigid shaft; the marker of
        seat ``seat`` (a gear or bearing on the shaft) on a flexible one."""
        if self.flex is None:
            return add_body_marker(mbs, self.body, tuple(np.asarray(point) - self.centre))
        if seat is None or f"seat_{seat}" not in self.flex.handle.markers:
            raise NotImplementedError(
                f"shaft {self.name!r} is flexible: loads and rings attach at its gear and "
                f"bearing seats only, not at {seat or 'a free station'!r}"
            )
        return self.flex.seat_marker(seat)


@dataclass
class GearMesh:
    """A mesh element with its line-of-action vectors and force law (``force(t, q1, q1_t, q2, q2_t)``)."""

    name: str
    element: MeshElement
    part: PairPart
    d1: np.ndarray
    d2: np.ndarray
    drive_sign: int
    law: object
    table: gears.MeshTable
    m_eq: float
    static_force: float
    static_ste: float

    def evaluate(self, mbs: exu.MainSystem, t: float) -> tuple[float, float, float]:
        """``(dte [m], force [N], mesh position [-])`` at the current state."""
        q1, q1t = _node_state(mbs, self.element.gear1.node)
        q2, q2t = _node_state(mbs, self.element.gear2.node)
        return self.evaluate_at(t, q1, q1t, q2, q2t)

    def evaluate_series(
        self, t: np.ndarray, q1: np.ndarray, q1t: np.ndarray, q2: np.ndarray, q2t: np.ndarray
    ) -> np.ndarray:
        """:meth:`evaluate_at` at n samples of the two gear nodes' coordinates and velocities (n, 6); (n, 3)."""
        delta = q1 @ self.d1 - q2 @ self.d2
        delta_t = q1t @ self.d1 - q2t @ self.d2
        force = self.law.forces(t, delta, delta_t, q1[:, 5])
        position = gears.mesh_position(self.drive_sign * q1[:, 5], self.part.z_driving)
        return np.column_stack((delta, force, position))

    def evaluate_at(self, t: float, q1, q1t, q2, q2t) -> tuple[float, float, float]:
        """:meth:`evaluate` from the two gear nodes' coordinates and velocities."""
        row = self.evaluate_series(np.array([t], float), *(np.asarray(x, float)[None] for x in (q1, q1t, q2, q2t)))[0]
        return float(row[0]), float(row[1]), float(row[2])


@dataclass
class GearboxBearing:
    """A bearing element; ``frame_node`` is the node whose rotation turns J0 into simulation axes."""

    name: str
    element: BearingElement
    centre: np.ndarray
    outer: str  # 'ground', 'housing' or the outer shaft's name
    frame_node: int | None
    law: object | None
    linear_stiffness: np.ndarray | None = None
    bank_index: int | None = None  # row in Gearbox.force_bank (None: a connector of its own)


@dataclass
class Gearbox:
    """An assembled gearbox (``mbs.Assemble()`` done)."""

    system: exu.SystemContainer
    mbs: exu.MainSystem
    model: GearboxModel
    parts: GearboxParts
    frame: Frame
    shafts: dict[str, ShaftBody]
    meshes: dict[str, GearMesh]
    bearings: dict[str, GearboxBearing]
    drive: Drive | None
    profile: SpeedProfile
    housing: FlexHousing | None
    bank: SensorBank
    load_probes: dict
    torque: float
    notes: list[str] = field(default_factory=list)
    force_bank: ForceBank | None = None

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
        if b.frame_node is not None:
            A = np.asarray(self.mbs.GetNodeOutput(b.frame_node, OVT.RotationMatrix)).reshape(3, 3)
            f, m = A @ f, A @ m
        return np.concatenate((self.frame.to_gearbox(f), self.frame.to_gearbox(m)))


def _node_state(mbs: exu.MainSystem, node: int) -> tuple[np.ndarray, np.ndarray]:
    return (
        np.asarray(mbs.GetNodeOutput(node, OVT.Coordinates)),
        np.asarray(mbs.GetNodeOutput(node, OVT.Coordinates_t)),
    )


def static_ste(table: gears.MeshTable, force: float) -> float:
    """Mean STE over the mesh cycle at the mesh force ``force`` [m] (load interpolation)."""
    f = float(np.clip(force, table.load[0], table.load[-1]))
    return float(np.mean([np.interp(f, table.load, row) for row in table.ste]))


class MapLaw:
    """Stiffness-map force law of a model bearing (on the inner ring, bearing frame), counting calls
    outside the map (``outside / calls``: the extrapolated share, reported after a run)."""

    def __init__(self, model: GearboxModel, b, state=None):
        try:
            smap = time_domain_map(model, b, state)
        except ValueError as exc:
            raise ValueError(f"bearing {b.name!r}: {exc}") from exc
        self.law = BearingForceLaw(smap, beta=b.damping_factor)
        # the mirror image z -> -z of a bearing carrying +z thrust: polar vectors flip z,
        # axial vectors (rotations, moments) flip x and y
        mirror = b.thrust_direction == "negative" and b.type in ("angular_contact_ball", "tapered_roller")
        self.S = np.array([1.0, 1.0, -1.0, -1.0, -1.0, 1.0]) if mirror else None
        self.counts = np.zeros(2, np.int64)  # evaluations, out-of-map evaluations
        self._key = None
        self._last = None
        self._mirror = np.ascontiguousarray(self.S if mirror else np.ones(6))
        self._state_key = None
        self._state_last = None

    @property
    def calls(self) -> int:
        return int(self.counts[0])

    @property
    def outside(self) -> int:
        return int(self.counts[1])

    def housing_load(self, state: np.ndarray) -> list[float]:
        """The law as a :data:`bearing_element.StateLaw` (compiled: ``map_kernel.housing_load``), with the
        same one-entry cache as :meth:`__call__` (the sensors read ForceLocal and TorqueLocal)."""
        key = state.tobytes()
        if key == self._state_key:
            return self._state_last
        m = self.law.stiffness_map
        out = np.empty(6)
        outside = map_kernel.housing_load(m._coef, m._box, self._mirror, self.law.beta, state, out)
        self.counts += (1, bool(outside))
        self._state_key, self._state_last = key, out.tolist()
        return self._state_last

    def __call__(self, q, v) -> np.ndarray:
        # one-entry cache: the sensors read ForceLocal and then TorqueLocal of the converged state and each
        # read calls the user function; the second one (about a third of all calls in the quick start) is served here
        key = (np.asarray(q, float).tobytes(), np.asarray(v, float).tobytes())
        if key == self._key:
            return self._last.copy()
        S = self.S
        if S is not None:
            q, v = S * q, S * v
        F, out = self.law.force_and_flag(q, v)
        F = np.array(F)
        if S is not None:
            F *= S
        self.counts += (1, bool(out))
        self._key, self._last = key, F
        return F.copy()


def mesh_table_and_law(
    pp: PairPart, gear1: tuple, gear2: tuple, ecc: dict, profile: SpeedProfile, sign: int, m_eq: float
) -> tuple[gears.MeshTable, MeshLaw]:
    """The table and the normal-force law of one mesh: the STE table (or, for a transmission-error
    series in 'replace' mode, the constant mean-stiffness table), the kinematic transmission error of
    the series and of the gears' eccentricities, damping from ``m_eq``. ``gear1``/``gear2`` are
    ``(model gear, ShaftBody)`` of the driving and the driven gear."""
    pair = pp.pair
    (g1, s1), (g2, s2) = gear1, gear2
    series = pair.transmission_error
    if series.mode == "replace":
        table = constant_stiffness_table(pp.mesh_stiffness(), (), pp.table.load, len(pp.table.position))
    else:
        table = pp.table
    harmonics = None
    if series.active:
        S, C = np.asarray(series.sine, float), np.asarray(series.cosine, float)
        n = max(len(S), len(C))
        harmonics = np.column_stack((np.pad(C, (0, n - len(C))), np.pad(S, (0, n - len(S)))))
    # eccentric gears: (amplitude, phase, angle per driving-gear angle, speed per input speed)
    e_rows = [
        (ecc[g.name].amplitude, math.radians(ecc[g.name].phase_deg), shaft.ratio / s1.ratio, shaft.ratio)
        for g, shaft in ((g1, s1), (g2, s2))
        if g.name in ecc
    ]
    law = MeshLaw(
        table,
        m_eq,
        pair.damping_ratio,
        pair.backlash,
        z1=pp.z_driving,
        sign=sign,
        profile=profile,
        ratio1=s1.ratio,
        series=harmonics,
        eccentricities=np.array(e_rows, float).reshape(-1, 4),
    )
    return table, law


def build_gearbox(
    model: GearboxModel,
    parts: GearboxParts,
    *,
    rigid_housing: bool = False,
    profile: SpeedProfile | None = None,
    torque: float | None = None,
    drive: bool = True,
    record_period: float | None = None,
    load_ramp: float = 0.0,
    fuse_elements: bool = True,
    modal_housing: bool = True,
) -> Gearbox:
    """Assemble ``model`` into an Exudyn system.

    Parameters
    ----------
    model : GearboxModel
    parts : GearboxParts
        From :func:`mbs_gearbox.parts.derive` (tables covering ``torque``).
    rigid_housing : bool
        Bearings to ground even if the model has a flexible housing.
    profile : SpeedProfile, optional
        Input speed profile [rad, rad/s]; default the model's drive speed.
    torque : float, optional
        Output load torque [N m]; default the model's load torque.
    drive : bool
        False leaves the input shaft free (no drive, no load): energy checks, free spin-down.
    record_period : float, optional
        Sample period of the sensors [s]; default ``1 / model.solver.record_rate`` (every step if 0).
    load_ramp : float
        > 0: start unloaded (meshes uncompressed, bearings unloaded: an equilibrium) and raise the load
        torque smoothly (``3 x^2 - 2 x^3``, x = t / load_ramp) to its value at ``load_ramp`` [s], so the
        bearings pick up their load quasi-statically. 0: full load from t = 0 with each mesh
        pre-compressed by its static STE.
    fuse_elements : bool
        True: all meshes and every stiffness-map bearing whose markers sit on rigid nodes (rigid shafts,
        'linear' flexible shafts and housings, ground) in one Exudyn item with one user function
        (:mod:`mbs_gearbox.mbs.force_bank`, same forces); False: one item per element.
    modal_housing : bool
        With ``fuse_elements`` and every housing bearing in the bank: the linear housing in its mounted
        eigen-coordinates (:func:`mbs_gearbox.flex.superelement.add_modal_superelement`, the same model
        without interface nodes and with a diagonal mass matrix); False keeps the interface nodes.

    Raises
    ------
    ValueError
        Crossed shafts without a worm pair, bores outside the housing walls, bad bearing data.
    NotImplementedError
        Imported FE housings; on a flexible shaft: clutch packs, a pilot bearing's outer ring, excitations
        away from its seats.
    """
    if any(p.kind == "worm" for p in model.gear_pairs):
        from mbs_gearbox.mbs.worm import build_worm_gearbox  # crossed shafts: worm bodies spin about y

        return build_worm_gearbox(
            model,
            parts,
            rigid_housing=rigid_housing,
            profile=profile,
            torque=torque,
            drive=drive,
            record_period=record_period,
            load_ramp=load_ramp,
        )
    frame = model_frame(model)
    torque = model.load.torque if torque is None else float(torque)
    profile = profile or SpeedProfile(model.drive.speed_rpm * np.pi / 30.0)
    if record_period is None and model.solver.record_rate > 0:
        record_period = 1.0 / model.solver.record_rate
    notes: list[str] = []
    try:
        # the static state sizes the bearing maps (grid from unloaded to loaded plus a margin)
        statics = solve_statics(parts, output_torque(model, abs(profile.omega0) * 30 / np.pi, parts.ratios, torque))
    except ValueError as exc:
        statics = None
        notes.append(f"no static equilibrium for the bearing map ranges ({exc}); default ranges used")
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddObject(ei.ObjectGround(visualization=ei.VObjectGround(show=False)))
    ratios = parts.ratios
    for name, r in ratios.items():
        if not np.isfinite(r):
            raise ValueError(f"shafts: shaft {name!r} is not connected to the input by gears or engaged clutches")

    # --- shafts ------------------------------------------------------------------------------
    w0 = profile.speed(0.0)
    shafts: dict[str, ShaftBody] = {}
    for s in model.shafts:
        mp = parts.mass[s.name]
        R = frame.rotation
        centre = frame.to_sim(mp.centre)
        J = R @ mp.inertia @ R.T
        if s.flexible:
            fs = add_flexible_shaft(mbs, model, frame, s.name, ratios[s.name] * w0)
            notes.append(
                f"shaft {s.name}: flexible, {fs.body.n_modes} modal coordinates "
                f"({'cache hit' if fs.cache_hit else 'reduced'})"
            )
            shafts[s.name] = ShaftBody(s.name, fs.frame, mp.mass, fs.origin, J, mp.polar, ratios[s.name], fs)
            continue
        body = add_rigid_body(mbs, tuple(centre), mp.mass, J, spin_speed=ratios[s.name] * w0, name=s.name)
        shafts[s.name] = ShaftBody(s.name, body, mp.mass, centre, J, mp.polar, ratios[s.name])

    # --- meshes ------------------------------------------------------------------------------
    geometries = {p.name: p.geometry for p in parts.pairs}
    forces, _ = mesh_forces(model, geometries, torque)
    ecc = {e.gear: e for e in model.excitations.eccentricity}
    meshes: dict[str, GearMesh] = {}
    bank = ForceBank() if fuse_elements else None
    for pp in parts.pairs:
        pair = pp.pair
        g1, g2 = model.gear(pair.driving), model.gear(pair.driven)
        s1, s2 = shafts[g1.shaft], shafts[g2.shaft]
        sign = 1 if s1.ratio > 0 else -1
        c1 = frame.to_sim(model.shaft(g1.shaft).point(g1.axial_position))
        c2 = frame.to_sim(model.shaft(g2.shaft).point(g2.axial_position))
        di, dj = gears.line_of_action_vectors(
            pp.geometry, gears.GearPose(c1, Z_AXIS), gears.GearPose(c2, Z_AXIS), hand=g1.hand, drive=sign
        )
        f = di[:3]
        b1, r1 = s1.gear_body(g1.name)
        b2, r2 = s2.gear_body(g2.name)
        # node reference point (centre of mass of a rigid shaft, gear centre on a flexible one)
        d1 = np.concatenate((f, di[3:] + np.cross(c1 - r1, f)))
        d2 = np.concatenate((f, dj[3:] + np.cross(c2 - r2, f)))
        m_eq = gears.equivalent_mass(s1.polar, s2.polar, pp.r_b_driving, pp.r_b_driven)
        table, law = mesh_table_and_law(pp, (g1, s1), (g2, s2), ecc, profile, sign, m_eq)
        if bank is not None:
            bank.add_mesh(pair.name, b1.node, b2.node, d1, d2, law)
            element = MeshElement(pair.name, -1, b1, b2, None)  # object number: the bank's, below
        else:
            element = add_loa_mesh(mbs, b1, b2, d1, d2, law, name=pair.name)
        F0 = forces[pair.name]
        meshes[pair.name] = GearMesh(
            pair.name, element, pp, d1, d2, sign, law, table, m_eq, F0, static_ste(table, F0) if F0 > 0 else 0.0
        )
    if not load_ramp > 0:
        _initial_angles(mbs, model, shafts, meshes)

    # --- bearing laws -------------------------------------------------------------------------
    laws = {
        b.name: MapLaw(model, b, None if statics is None else statics.bearings.get(b.name))
        for b in model.bearings
        if b.type != "linear"
    }

    def compiled(b) -> bool:
        return b.name in laws and isinstance(laws[b.name].law.stiffness_map, StiffnessMap)

    # --- housing -----------------------------------------------------------------------------
    housing = None
    if model.housing.flexible and not rigid_housing:
        # every bore in the bank: the housing in mounted eigen-coordinates, without interface nodes
        # (a bearing on an FFRF shaft has a superelement marker, which the bank cannot evaluate)
        modal = (
            modal_housing
            and bank is not None
            and all(
                compiled(b) and (not model.shaft(b.shaft).flexible or model.shaft(b.shaft).formulation == "linear")
                for b in model.bearings
                if not b.outer_shaft
            )
        )
        housing = add_housing(mbs, model, frame, ground, modal=modal)
        if housing.modal:  # its damping (incl. the mount dampers) is applied by the bank
            bank.add_damping(housing.handle.modal_node, housing.handle.damping)

    # --- bearings ----------------------------------------------------------------------------
    bearings: dict[str, GearboxBearing] = {}
    for b in model.bearings:
        sh = shafts[b.shaft]
        p = frame.to_sim(model.shaft(b.shaft).point(b.axial_position))
        m_shaft = sh.marker_at(mbs, p, seat=b.name)
        if b.outer_shaft:
            o = shafts[b.outer_shaft]
            if o.flex is not None:
                raise NotImplementedError(
                    f"bearings: bearing {b.name!r} has its outer ring on flexible shaft "
                    f"{b.outer_shaft!r}; not supported yet (make that shaft rigid)"
                )
            po = frame.to_sim(model.shaft(b.outer_shaft).point(b.outer_axial_position))
            gap = float(np.linalg.norm(po - p))
            if gap > 1e-6:
                # both rings must start concentric and in one plane, else the law starts displaced by the gap
                notes.append(
                    f"bearing {b.name!r}: its centre on {b.outer_shaft!r} (outer_axial_position) is "
                    f"{gap * 1e3:.3g} mm from its centre on {b.shaft!r}; the outer ring is placed at the "
                    "inner ring's centre"
                )
                po = p
            m_h, outer, node = add_body_marker(mbs, o.body, tuple(po - o.centre)), b.outer_shaft, o.body.node
        elif housing is not None and housing.modal:
            m_h, outer, node = None, "housing", None
        elif housing is not None:
            m_h, outer, node = (
                housing.handle.markers[f"bore_{b.name}"],
                "housing",
                housing.marker_node(f"bore_{b.name}"),
            )
        else:
            m_h = int(mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=ground, localPosition=p.tolist())))
            outer, node = "ground", None
        if b.type == "linear":
            K = np.array(
                [b.radial_stiffness, b.radial_stiffness, b.axial_stiffness, b.tilt_stiffness, b.tilt_stiffness, 0.0]
            )
            # tilt damping stays zero: the built-in damper acts on omega, which holds spin x tilt
            D = b.damping_factor * np.array([K[0], K[1], K[2], 0.0, 0.0, 0.0])
            el = add_linear_bearing(mbs, m_h, m_shaft, K, D, name=b.name)
            bearings[b.name] = GearboxBearing(b.name, el, p, outer, node, None, K)
        else:
            force = laws[b.name]
            points = (None, None)
            if compiled(b) and bank is not None:
                points = (
                    housing.bank_point(f"bore_{b.name}") if m_h is None else marker_point(mbs, m_h),
                    marker_point(mbs, m_shaft),
                )
            index = None
            if None not in points:
                index = bank.add_bearing(b.name, points[0], points[1], force)
                el = BearingElement(b.name, -1, m_h, m_shaft)
            elif compiled(b):
                el = add_state_bearing(mbs, m_h, m_shaft, force.housing_load, name=b.name)
            else:
                el = add_bearing(mbs, m_h, m_shaft, inner_ring_law(force), name=b.name)
            bearings[b.name] = GearboxBearing(b.name, el, p, outer, node, force, bank_index=index)

    # --- clutches ----------------------------------------------------------------------------
    for c in model.clutches:
        if c.engaged and c.shaft_b:
            a, b_ = shafts[c.shaft], shafts[c.shaft_b]
            j_eq = a.polar * b_.polar / (a.polar + b_.polar)
            d = 2 * CLUTCH_DAMPING_RATIO * math.sqrt(c.torsional_stiffness * j_eq)
            mbs.AddObject(
                ei.CoordinateSpringDamper(
                    name=f"clutch_{c.name}",
                    markerNumbers=[a.body.spin_marker, b_.body.spin_marker],
                    stiffness=c.torsional_stiffness,
                    damping=d,
                    visualization=ei.VCoordinateSpringDamper(show=False),
                )
            )

    # --- drive, load, excitations --------------------------------------------------------------
    ripple = model.excitations.torque_ripple
    drv = None
    if drive:
        inp = shafts[model.drive.shaft]
        if model.drive.control == "controller" or any(r.shaft == model.drive.shaft for r in ripple):
            kd = model.drive.controller_gain
            # PD mode: a constraint would absorb the ripple in its reaction torque
            drv = add_speed_drive(mbs, inp.body, profile, mode="pd", kd=kd, kp=kd * 2 * np.pi * CONTROLLER_CORNER_HZ)
        else:
            drv = add_speed_drive(mbs, inp.body, profile, mode="constraint")
        ld = model.load
        road = RoadLoad(torque, ld.linear_coefficient, ld.quadratic_coefficient)
        if bank is not None:  # one Python call less per residual
            bank.add_spin_torque(shafts[ld.shaft].body.node, road, load_ramp)
        elif load_ramp > 0:
            _add_ramped_load(mbs, shafts[ld.shaft].body, road, load_ramp)
        else:
            add_load_torque(mbs, shafts[ld.shaft].body, road)
    for r in ripple:
        ph = [math.radians(x) for x in r.phases_deg] or [0.0] * len(r.orders)
        add_torque_ripple(mbs, shafts[r.shaft].body, r.orders, r.amplitudes, ph)
    for im in model.excitations.imbalance:
        sh = shafts[im.shaft]
        p = frame.to_sim(model.shaft(im.shaft).point(im.axial_position))
        add_station_imbalance(
            mbs,
            sh.marker_at(mbs, p, seat=_seat_at(model, im.shaft, im.axial_position)),
            sh.body.node,
            im.mass_radius,
            math.radians(im.phase_deg),
        )
    for hf in model.excitations.harmonic_force:
        ph = [math.radians(x) for x in hf.phases_deg] or [0.0] * len(hf.amplitudes)
        if hf.orders:
            o = np.asarray(hf.orders, float)
            arg = (lambda o_: lambda t: o_ * profile.angle(t))(o)
        else:
            fr = 2 * np.pi * np.asarray(hf.frequencies, float)
            arg = (lambda f_: lambda t: f_ * t)(fr)
        if hf.shaft:
            sh = shafts[hf.shaft]
            p = frame.to_sim(model.shaft(hf.shaft).point(hf.axial_position))
            marker = sh.marker_at(mbs, p, seat=_seat_at(model, hf.shaft, hf.axial_position))
        elif housing is not None:
            housing.add_point_force(
                mbs,
                hf.point,
                harmonic_force(frame.to_sim(hf.direction), hf.amplitudes, ph, arg),
                name=f"force_{hf.name}",
            )
            continue
        else:
            notes.append(f"harmonic force {hf.name!r} on housing point {hf.point!r} ignored: rigid housing")
            continue
        add_harmonic_force(mbs, marker, frame.to_sim(hf.direction), hf.amplitudes, ph, arg)

    if bank is not None and (bank.bearings or bank.meshes or bank.dampers or bank.torques):
        obj = bank.build(mbs)
        for gm in meshes.values():
            gm.element.object_number = obj
        for gb_ in bearings.values():
            if gb_.bank_index is not None:
                e = gb_.element
                gb_.element = BearingElement(e.name, obj, e.marker_housing, e.marker_shaft)
    else:
        bank = None

    gb = Gearbox(
        SC,
        mbs,
        model,
        parts,
        frame,
        shafts,
        meshes,
        bearings,
        drv,
        profile,
        housing,
        SensorBank(record_period),
        {},
        torque,
        notes,
        force_bank=bank,
    )
    _add_sensors(gb)
    mbs.Assemble()
    if bank is not None:
        bank.assembled(mbs)
    return gb


def _add_ramped_load(mbs: exu.MainSystem, shaft: RigidBody, road: RoadLoad, ramp: float) -> int:
    """The ramped road load (:func:`drive.ramped_road_torque`) as a body-fixed ``LoadTorqueVector`` (without
    the bank)."""
    node = shaft.node

    def torque(t: float, w: float) -> float:
        return ramped_road_torque(road.T0, road.k1, road.k2, ramp, t, w)

    def uf(mbs_, t, vec):
        return [0.0, 0.0, torque(t, float(mbs_.GetNodeOutput(node, OVT.Coordinates_t)[5]))]

    return int(
        mbs.AddLoad(
            ei.LoadTorqueVector(
                markerNumber=shaft.marker, bodyFixed=True, loadVector=[0, 0, 0], loadVectorUserFunction=uf
            )
        )
    )


def _seat_at(model: GearboxModel, shaft: str, station: float) -> str | None:
    """Name of the gear or bearing on ``shaft`` whose seat (face width / width) holds ``station``."""
    items = [(g.name, g.axial_position, g.face_width) for g in model.gears_on(shaft)]
    items += [(b.name, b.axial_position, b.width) for b in model.bearings if b.shaft == shaft]
    for name, x, w in items:
        if abs(station - x) <= w / 2 + 1e-12:
            return name
    return None


def _initial_angles(
    mbs: exu.MainSystem, model: GearboxModel, shafts: dict[str, ShaftBody], meshes: dict[str, GearMesh]
) -> None:
    """Turn each driven shaft so that its mesh starts compressed by the static STE (spin coordinates only).

    ``delta = d1[5] theta1 - d2[5] theta2`` with zero translations, so ``theta2 = (d1[5] theta1 - ste) / d2[5]``;
    shafts joined by engaged clutches take the angle of their partner.
    """
    theta = {model.drive.shaft: 0.0}
    links = [(c.shaft, c.shaft_b) for c in model.clutches if c.engaged and c.shaft_b]
    for _ in range(len(shafts) + 1):
        for m in meshes.values():
            a, b = m.part.driving_shaft, m.part.driven_shaft
            if a in theta and b not in theta:
                theta[b] = (m.d1[5] * theta[a] - m.static_ste) / m.d2[5]
        for a, b in links:
            if a in theta and b not in theta:
                theta[b] = theta[a]
            elif b in theta and a not in theta:
                theta[a] = theta[b]
    for name, th in theta.items():
        if th != 0.0:
            sh = shafts[name]
            # the gear bodies of a flexible shaft turn with it (their seat joints start closed)
            nodes = [sh.body.node] + ([g.node for g in sh.flex.gears.values()] if sh.flex else [])
            for n in nodes:
                mbs.SetNodeParameter(n, "initialCoordinates", [0.0, 0.0, 0.0, 0.0, 0.0, float(th)])


class _Columns:
    """Global ODE2 indices of nodes, read once ``Assemble()`` has made them."""

    def __init__(self, mbs: exu.MainSystem):
        self.mbs = mbs
        self._ltg: dict[int, np.ndarray] = {}

    def __call__(self, node: int) -> np.ndarray:
        i = self._ltg.get(node)
        if i is None:
            i = self._ltg[node] = np.asarray(self.mbs.systemData.GetNodeLTGODE2(node), np.int64)
        return i


def _add_sensors(gb: Gearbox) -> None:
    """One sensor group per topic of ``docs/recording.md``. Everything that is a function of the state
    (shafts, meshes, bank bearings, a linear housing and a modal housing's mounts) is a state group,
    evaluated over the buffered samples when the bank drains; connectors and the drive are read live."""
    bank, fr, mbs = gb.bank, gb.frame, gb.mbs
    col = _Columns(mbs)
    for name, s in gb.shafts.items():
        bank.add_state(
            f"/shaft/{name}/speed",
            ["angle", "speed"],
            ["rad", "rad/s"],
            (lambda n: lambda t, q, v: np.column_stack((q[:, col(n)[5]], v[:, col(n)[5]])))(s.body.node),
            f"spin angle and speed of shaft {name} about the common shaft axis",
        )
    for name, me in gb.meshes.items():
        bank.add_state(
            f"/mesh/{name}/dte",
            ["dte", "force", "position"],
            ["m", "N", "-"],
            (
                lambda me_, a, b: (
                    lambda t, q, v: me_.evaluate_series(t, q[:, col(a)], v[:, col(a)], q[:, col(b)], v[:, col(b)])
                )
            )(me, me.element.gear1.node, me.element.gear2.node),
            f"gear mesh {name}: compression along the transverse line of action, force, mesh position",
        )
        gb.load_probes[f"mesh {name}"] = (lambda me_: lambda m: abs(me_.evaluate(m, m.systemData.GetTime())[1]))(me)
    bank_loads: dict = {"q": None}

    def bank_bearing(i: int):
        def evaluate(t, q, v):
            if bank_loads["q"] is not q:  # all bank bearings at once, in gearbox axes
                L = gb.force_bank.loads_series(q, v)
                bank_loads.update(q=q, L=fr.to_gearbox(L.reshape(len(t), -1, 2, 3)).reshape(len(t), -1, 6))
            return bank_loads["L"][:, i]

        return evaluate

    for name, b in gb.bearings.items():
        args = (f"/bearing/{name}/force", ["Fx", "Fy", "Fz", "Mx", "My", "Mz"], ["N"] * 3 + ["N m"] * 3)
        what = f"force and moment of the shaft on the outer ring of bearing {name}, gearbox coordinates"
        if b.bank_index is not None:
            bank.add_state(*args, bank_bearing(b.bank_index), what)
        else:
            bank.add(*args, (lambda n: lambda m, t: gb.bearing_load(n))(name), what)
        gb.load_probes[f"bearing {name}"] = (lambda n: lambda m: float(np.linalg.norm(gb.bearing_load(n)[:3])))(name)
    h = gb.housing
    if h is not None:
        for name in h.mount_names():
            args = (f"/mount/{name}/force", ["Fx", "Fy", "Fz"], ["N"] * 3)
            what = f"force of the housing on the ground at mount {name}, gearbox coordinates"
            if h.modal:
                bank.add_state(
                    *args, (lambda n: lambda t, q, v: fr.to_gearbox(h.mount_force_series(mbs, n, q, v)))(name), what
                )
            else:
                bank.add(*args, (lambda n: lambda m, t: fr.to_gearbox(h.mount_force(m, n)))(name), what)
        _add_housing_sensors(bank, fr, mbs, h)
    if gb.drive is not None:
        d = gb.drive
        bank.add(
            "/drive/torque",
            ["torque"],
            ["N m"],
            lambda m, t: [d.torque(m, t)],
            f"torque of the input drive on shaft {gb.model.drive.shaft} ({d.mode})",
        )


def _add_housing_sensors(bank: SensorBank, fr: Frame, mbs: exu.MainSystem, h: FlexHousing) -> None:
    """Modal coordinates and rates, frame velocity and point velocities of the housing: state groups for
    a linear housing (its ``[u_f, φ_f, q]`` is a linear map of the system state), live for an FFRF body."""
    nm = h.body.n_modes
    groups = [
        (
            "/housing/modal_coordinates",
            [f"q{i}" for i in range(nm)],
            ["-"] * nm,
            lambda x, x_t: x[..., 6:],
            "modal coordinates of the reduced housing",
        ),
        (
            "/housing/modal_velocities",
            [f"qd{i}" for i in range(nm)],
            ["1/s"] * nm,
            lambda x, x_t: x_t[..., 6:],
            "modal velocities of the reduced housing",
        ),
        (
            "/housing/frame_velocity",
            ["vx", "vy", "vz", "wx", "wy", "wz"],
            ["m/s"] * 3 + ["rad/s"] * 3,
            lambda x, x_t: np.concatenate((fr.to_gearbox(x_t[..., :3]), fr.to_gearbox(x_t[..., 3:6])), axis=-1),
            "velocity and angular velocity of the housing floating frame, gearbox coordinates",
        ),
    ]
    for topic, names, units, of_state, what in groups:
        if h.linear:
            bank.add_state(
                topic, names, units, (lambda f: lambda t, q, v: f(*h.state_series(mbs, q, v)))(of_state), what
            )
        else:
            bank.add(topic, names, units, (lambda f: lambda m, t: f(*h.state(m, t)))(of_state), what)
    for name in h.body.points:
        args = (f"/housing/point/{name}/velocity", ["vx", "vy", "vz"], ["m/s"] * 3)
        what = f"velocity of housing point {name}, gearbox coordinates"
        if h.linear:
            bank.add_state(
                *args,
                (lambda k: lambda t, q, v: fr.to_gearbox(h.point_velocity_series(h.state_series(mbs, q, v)[1], k)))(
                    name
                ),
                what,
            )
        else:
            bank.add(*args, (lambda k: lambda m, t: fr.to_gearbox(h.point_velocity(m, t, k)))(name), what)
