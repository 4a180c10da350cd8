"""Worm gear pairs (crossed, perpendicular shafts) in the time domain and their mesh vectors.

Frame (:func:`mbs_gearbox.mbs.frame.worm_frame`): wheel shafts along global z, worm shafts along
global y. A worm body sits on a ``NodeRigidBodyRxyz`` node whose reference rotation is
``A0 = Rx(-90 deg)``, so its local z (the spin axis of the whole ``mbs`` layer) is global y and the
Tait–Bryan middle angle stays small (``Ry(+-90 deg)`` would be the singular case). Node coordinates
``[u, dphi_x, dphi_y, phi_z]``: with ``A = Rx(-pi/2 + dphi_x) Ry(dphi_y) Rz(phi_z)`` the small global
rotation is ``dphi_x e_x - dphi_y e_z + phi_z e_y``, i.e. ``phi_global = T [dphi_x, dphi_y, phi_z]``
with ``T = [e_x, -e_z, e_y]`` (columns) — the rotational parts of the mesh vectors are mapped with
``T^T``. Spin, drive, imbalance, torque ripple and load act on coordinate 5 or about the body's local
z as for parallel shafts.

Worm gearboxes are assembled with their bearings to ground (rigid housing): the box housing of
:mod:`mbs_gearbox.mbs.housing` seats bores only in walls across the shaft axis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np

from mbs_gearbox import gears
from mbs_gearbox.mbs import assembly as asm  # shared helpers; build_gearbox imports this module lazily
from mbs_gearbox.mbs.frame import Frame
from mbs_gearbox.mbs.nodes import SPIN_COORDINATE, RigidBody, _check_inertia
from mbs_gearbox.model import GearboxModel
from mbs_gearbox.parts import GearboxParts, worm_normal_force, worm_pair_geometry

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


def worm_mesh_vectors(
    model: GearboxModel, parts: GearboxParts, frame: Frame, pair_name: str, centres: dict[str, np.ndarray]
) -> tuple[np.ndarray, np.ndarray, int, gears.WormGeometry]:
    """``d1, d2`` of a worm pair about the shafts' centres of mass (simulation frame, global small
    rotations), the drive sign and the geometry."""
    pp = parts.pair(pair_name)
    g1, g2 = model.gear(pp.pair.driving), model.gear(pp.pair.driven)
    s1, s2 = model.shaft(g1.shaft), model.shaft(g2.shaft)
    sign = 1 if parts.ratios[g1.shaft] > 0 else -1
    geo = worm_pair_geometry(model, pair_name)
    c1 = frame.to_sim(s1.point(g1.axial_position))
    c2 = frame.to_sim(s2.point(g2.axial_position))
    di, dj = gears.worm_line_of_action_vectors(
        geo, c1, frame.to_sim(s1.direction), c2, frame.to_sim(s2.direction), hand=g1.hand, drive=sign
    )
    f = di[:3]
    d1 = np.concatenate((f, di[3:] + np.cross(c1 - centres[g1.shaft], f)))
    d2 = np.concatenate((f, dj[3:] + np.cross(c2 - centres[g2.shaft], f)))
    return d1, d2, sign, geo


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


def build_worm_gearbox(
    model: GearboxModel,
    parts: GearboxParts,
    *,
    rigid_housing: bool = False,
    profile=None,
    torque: float | None = None,
    drive: bool = True,
    record_period: float | None = None,
    load_ramp: float = 0.0,
):
    """Assemble a gearbox with worm pairs (see :func:`mbs_gearbox.mbs.assembly.build_gearbox`).

    Supported: rigid shafts, 'linear' bearings to ground, worm and parallel-axis pairs, the speed
    drive, road load, torque ripple, imbalance, harmonic forces on shafts, gear eccentricity, the
    STE table with its stiffness variation and the transmission-error series.

    Raises
    ------
    NotImplementedError
        A flexible housing without ``rigid_housing=True``, flexible shafts, rolling-bearing maps or
        pilot bearings.
    """
    from mbs_gearbox.mbs.bearing_element import BearingElement, add_linear_bearing
    from mbs_gearbox.mbs.drive import RoadLoad, SpeedProfile, add_load_torque, add_speed_drive, add_torque_ripple
    from mbs_gearbox.mbs.excitations import add_harmonic_force, add_station_imbalance
    from mbs_gearbox.mbs.frame import model_frame
    from mbs_gearbox.mbs.mesh_element import add_loa_mesh
    from mbs_gearbox.mbs.nodes import add_body_marker, add_rigid_body
    from mbs_gearbox.mbs.sensors import SensorBank

    if model.housing.flexible and not rigid_housing:
        raise NotImplementedError(
            "housing: a gearbox with worm pairs runs with its bearings to ground in the time "
            "domain (rigid_housing=True); the box housing seats bores only across the z axis"
        )
    for s in model.shafts:
        if s.flexible:
            raise NotImplementedError(f"shafts: shaft {s.name!r}: flexible shafts with worm pairs are not supported")
    for p in model.gear_pairs:
        if p.kind != "worm":
            raise NotImplementedError(
                f"gear_pairs: pair {p.name!r}: a gearbox with worm pairs supports worm pairs only in the time domain"
            )
    for b in model.bearings:
        if b.type != "linear" or b.outer_shaft:
            raise NotImplementedError(
                f"bearings: bearing {b.name!r}: worm gearboxes support 'linear' bearings to the housing only"
            )
    frame = model_frame(model)
    torque = model.load.torque if torque is None else float(torque)
    profile = profile or SpeedProfile(model.drive.speed_rpm * np.pi / 30.0)
    if record_period is None and model.solver.record_rate > 0:
        record_period = 1.0 / model.solver.record_rate
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddObject(ei.ObjectGround(visualization=ei.VObjectGround(show=False)))
    ratios = parts.ratios
    w0 = profile.speed(0.0)
    R = frame.rotation
    worm = {s.name: is_worm_shaft(model, s.name) for s in model.shafts}

    def local(shaft: str, p_sim: np.ndarray) -> np.ndarray:
        r = p_sim - shafts[shaft].centre
        return WORM_REFERENCE.T @ r if worm[shaft] else r

    shafts: dict[str, asm.ShaftBody] = {}
    for s in model.shafts:
        mp = parts.mass[s.name]
        centre = frame.to_sim(mp.centre)
        J = R @ mp.inertia @ R.T
        add = add_worm_body if worm[s.name] else add_rigid_body
        body = add(mbs, tuple(centre), mp.mass, J, spin_speed=ratios[s.name] * w0, name=s.name)
        shafts[s.name] = asm.ShaftBody(s.name, body, mp.mass, centre, J, mp.polar, ratios[s.name])

    centres = {k: v.centre for k, v in shafts.items()}
    geometries = {p.name: p.geometry for p in parts.pairs}
    forces, _ = asm.mesh_forces(model, geometries, torque)
    ecc = {e.gear: e for e in model.excitations.eccentricity}
    meshes: dict[str, asm.GearMesh] = {}
    for pp in parts.pairs:
        pair = pp.pair
        g1, g2 = model.gear(pair.driving), model.gear(pair.driven)
        s1, s2 = shafts[g1.shaft], shafts[g2.shaft]
        d1, d2, sign, _ = worm_mesh_vectors(model, parts, frame, pair.name, centres)
        F0 = worm_normal_force(model, pair.name, forces[pair.name])
        d1, d2 = to_node(d1, worm[g1.shaft]), to_node(d2, worm[g2.shaft])
        # effective radii of the spin coordinates along the line of action (r_b for spur gears)
        m_eq = gears.equivalent_mass(s1.polar, s2.polar, abs(d1[5]), abs(d2[5]))
        table, law = asm.mesh_table_and_law(pp, (g1, s1), (g2, s2), ecc, profile, sign, m_eq)
        element = add_loa_mesh(mbs, s1.body, s2.body, d1, d2, law, name=pair.name)
        meshes[pair.name] = asm.GearMesh(
            pair.name, element, pp, d1, d2, sign, law, table, m_eq, F0, asm.static_ste(table, F0) if F0 > 0 else 0.0
        )
    if not load_ramp > 0:
        asm._initial_angles(mbs, model, shafts, meshes)

    bearings: dict[str, asm.GearboxBearing] = {}
    axes: dict[str, np.ndarray] = {}
    for b in model.bearings:
        sh = shafts[b.shaft]
        p = frame.to_sim(model.shaft(b.shaft).point(b.axial_position))
        m_shaft = add_body_marker(mbs, sh.body, tuple(local(b.shaft, p)))
        K = np.array(
            [b.radial_stiffness, b.radial_stiffness, b.axial_stiffness, b.tilt_stiffness, b.tilt_stiffness, 0.0]
        )
        D = b.damping_factor * np.array([K[0], K[1], K[2], 0.0, 0.0, 0.0])
        if worm[b.shaft]:
            obj = add_worm_bearing(mbs, ground, p, m_shaft, K, D, name=b.name)
            el = BearingElement(b.name, obj, -1, m_shaft)
            axes[b.name] = WORM_REFERENCE
        else:
            m_g = int(mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=ground, localPosition=p.tolist())))
            el = add_linear_bearing(mbs, m_g, m_shaft, K, D, name=b.name)
        bearings[b.name] = asm.GearboxBearing(b.name, el, p, "ground", None, None, K)

    ripple = model.excitations.torque_ripple
    drv = None
    if drive:
        inp = shafts[model.drive.shaft]
        if model.drive.control == "controller" or any(r.shaft == model.drive.shaft for r in ripple):
            kd = model.drive.controller_gain
            drv = add_speed_drive(
                mbs, inp.body, profile, mode="pd", kd=kd, kp=kd * 2 * np.pi * asm.CONTROLLER_CORNER_HZ
            )
        else:
            drv = add_speed_drive(mbs, inp.body, profile, mode="constraint")
        ld = model.load
        road = RoadLoad(torque, ld.linear_coefficient, ld.quadratic_coefficient)
        if load_ramp > 0:
            asm._add_ramped_load(mbs, shafts[ld.shaft].body, road, load_ramp)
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
            add_body_marker(mbs, sh.body, tuple(local(im.shaft, p))),
            sh.body.node,
            im.mass_radius,
            math.radians(im.phase_deg),
        )
    notes: list[str] = ["worm gearbox: bearings to ground (rigid housing)"]
    for hf in model.excitations.harmonic_force:
        if not hf.shaft:
            notes.append(f"harmonic force {hf.name!r} on housing point {hf.point!r} ignored: rigid housing")
            continue
        ph = [math.radians(x) for x in hf.phases_deg] or [0.0] * len(hf.amplitudes)
        if hf.orders:
            arg = (lambda o_: lambda t: o_ * profile.angle(t))(np.asarray(hf.orders, float))
        else:
            arg = (lambda f_: lambda t: f_ * t)(2 * np.pi * np.asarray(hf.frequencies, float))
        sh = shafts[hf.shaft]
        p = frame.to_sim(model.shaft(hf.shaft).point(hf.axial_position))
        marker = add_body_marker(mbs, sh.body, tuple(local(hf.shaft, p)))
        add_harmonic_force(mbs, marker, frame.to_sim(hf.direction), hf.amplitudes, ph, arg)

    gb = WormGearbox(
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
        None,
        SensorBank(record_period),
        {},
        torque,
        notes,
        bearing_axes=axes,
    )
    asm._add_sensors(gb)
    mbs.Assemble()
    return gb


@dataclass
class WormGearbox(asm.Gearbox):
    """A :class:`~mbs_gearbox.mbs.assembly.Gearbox` whose worm bearings have a turned frame J0."""

    bearing_axes: dict = field(default_factory=dict)

    def bearing_load(self, name: str) -> np.ndarray:
        A = self.bearing_axes.get(name)
        if A is None:
            return super().bearing_load(name)
        # J0 = A0 in simulation axes (bearings to ground): local force/moment -> simulation -> gearbox axes
        obj = self.bearings[name].element.object_number
        f = np.asarray(self.mbs.GetObjectOutput(obj, OVT.ForceLocal))
        m = np.asarray(self.mbs.GetObjectOutput(obj, OVT.TorqueLocal))
        return np.concatenate((self.frame.to_gearbox(A @ f), self.frame.to_gearbox(A @ m)))
