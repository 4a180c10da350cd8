"""Assembly of a prepared gearbox into one Exudyn ``MainSystem``, in small steps over one context.

:func:`build_gearbox` takes a :class:`~mbs_gearbox.parts.PreparedGearbox` (parts, simulation frame, static
state) and runs the steps in order: :func:`add_shafts` (rigid ``Rxyz`` bodies at the centres of mass
spinning about the simulation z axis, worm shafts about y, flexible shafts as reduced bodies, engaged
clutches), :func:`add_meshes` (line-of-action gear meshes driven by the STE tables), :func:`add_housing`
(the reduced flexible housing on its mounts), :func:`add_bearings` (stiffness-map or linear bearings to
the ground, to the housing or to another shaft), :func:`add_drive_load` (the speed drive and the road
load), :func:`add_excitations` (torque ripple, imbalance, harmonic forces) and
:func:`~mbs_gearbox.mbs.gearbox_sensors.add_sensors`. Worm pairs (crossed shafts) differ only inside the
steps that see them. The meshes, the map bearings whose markers sit on rigid nodes and the road load are
collected in one :class:`~mbs_gearbox.mbs.force_bank.ForceBank`, added as one item once all its nodes exist.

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

from .. import gears
from ..parts import PairPart, PreparedGearbox, constant_stiffness_table, static_ste
from ..parts.bearings import linear_coefficients, map_mirror, time_domain_map
from ..parts.drivetrain import CLUTCH_DAMPING_RATIO, controller_gains
from ..parts.gearing import mesh_tilt_vectors, mesh_vectors, worm_normal_force
from ..parts.housing import pressure_load
from .bearing_element import LinearLaw, MapLaw, add_linear_bearing, add_state_bearing
from .drive import (
    Drive,
    Motor,
    RoadLoad,
    Rotor,
    SpeedProfile,
    add_coupling,
    add_road_load,
    add_rotor,
    add_speed_controller,
    add_speed_drive,
    add_torque_ripple,
)
from .excitations import add_harmonic_force, add_station_imbalance, harmonic_force
from .flex_shaft import add_flexible_shaft
from .force_bank import ForceBank, marker_point
from .gearbox import Gearbox, GearboxBearing, GearMesh, ShaftBody
from .gearbox_sensors import add_sensors
from .housing import FlexHousing, add_flexible_housing
from .mesh_element import add_loa_mesh
from .mesh_law import MeshLaw
from .nodes import add_rigid_body
from .sensors import SensorSet
from .worm import WORM_REFERENCE, add_worm_body, is_worm_shaft, to_node


@dataclass
class Assembly:
    """What the steps of :func:`build_gearbox` share: the prepared gearbox, the options, the system and the
    items added so far."""

    prepared: PreparedGearbox
    profile: SpeedProfile
    rigid_housing: bool
    load_ramp: float
    fuse_elements: bool
    modal_housing: bool
    system: exu.SystemContainer
    mbs: exu.MainSystem
    ground: int
    force_bank: ForceBank | None
    shafts: dict[str, ShaftBody] = field(default_factory=dict)
    meshes: dict[str, GearMesh] = field(default_factory=dict)
    laws: dict[str, MapLaw | LinearLaw] = field(default_factory=dict)
    housing: FlexHousing | None = None
    bearings: dict[str, GearboxBearing] = field(default_factory=dict)
    drive: Drive | Motor | None = None
    load_machine: Rotor | None = None
    notes: list[str] = field(default_factory=list)

    @property
    def model(self):
        return self.prepared.model

    @property
    def parts(self):
        return self.prepared.parts

    @property
    def frame(self):
        return self.prepared.frame

    def station(self, shaft: str, axial_position: float) -> np.ndarray:
        """A point on a shaft's axis in the simulation frame."""
        return self.frame.to_sim(self.model.shaft(shaft).point(axial_position))


def add_shafts(asm: Assembly) -> None:
    """One body per shaft spinning at its ratio of the start speed; engaged clutches as torsional springs.

    Raises
    ------
    ValueError
        A shaft not connected to the input by gears or engaged clutches.
    NotImplementedError
        A flexible shaft in a gearbox with worm pairs.
    """
    model, frame, mbs = asm.model, asm.frame, asm.mbs
    ratios = asm.parts.ratios
    for name, r in ratios.items():
        if not np.isfinite(r):
            raise ValueError(f"shafts: shaft {name!r} is not connected to the input by gears or engaged clutches")
    w0 = asm.profile.speed(0.0)
    R = frame.rotation
    for s in model.shafts:
        mp = asm.parts.mass[s.name]
        centre = frame.to_sim(mp.centre)
        J = R @ mp.inertia @ R.T
        if s.flexible:
            if frame.worm_axis is not None:
                raise NotImplementedError(
                    f"shafts: shaft {s.name!r}: flexible shafts in a gearbox with worm pairs are not supported"
                )
            fs = add_flexible_shaft(mbs, model, frame, s.name, ratios[s.name] * w0)
            asm.notes.append(
                f"shaft {s.name}: flexible, {fs.body.n_modes} modal coordinates "
                f"({'cache hit' if fs.cache_hit else 'reduced'})"
            )
            asm.shafts[s.name] = ShaftBody(s.name, fs.frame, mp.mass, fs.origin, J, mp.polar, ratios[s.name], fs)
            continue
        worm = is_worm_shaft(model, s.name)
        add = add_worm_body if worm else add_rigid_body
        body = add(mbs, tuple(centre), mp.mass, J, spin_speed=ratios[s.name] * w0, name=s.name)
        asm.shafts[s.name] = ShaftBody(s.name, body, mp.mass, centre, J, mp.polar, ratios[s.name], worm=worm)
    for c in model.clutches:
        if c.engaged and c.shaft_b:
            a, b = asm.shafts[c.shaft], asm.shafts[c.shaft_b]
            j_eq = a.polar * b.polar / (a.polar + b.polar)
            mbs.AddObject(
                ei.CoordinateSpringDamper(
                    name=f"clutch_{c.name}",
                    markerNumbers=[a.body.spin_marker, b.body.spin_marker],
                    stiffness=c.torsional_stiffness,
                    damping=2 * CLUTCH_DAMPING_RATIO * math.sqrt(c.torsional_stiffness * j_eq),
                    visualization=ei.VCoordinateSpringDamper(show=False),
                )
            )


def mesh_table_and_law(
    pp: PairPart,
    gear1: tuple,
    gear2: tuple,
    ecc: dict,
    profile: SpeedProfile,
    sign: int,
    m_eq: float,
) -> tuple[gears.MeshTable, MeshLaw]:
    """The table and the normal-force law of one mesh: the STE table (or, for a transmission-error
    series in 'replace' mode, the constant mean-stiffness table), the kinematic transmission error of
    the series and of the gears' eccentricities, damping from ``m_eq``. ``gear1``/``gear2`` are
    ``(model gear, ShaftBody)`` of the driving and the driven gear."""
    pair = pp.pair
    (g1, s1), (g2, s2) = gear1, gear2
    series = pair.transmission_error
    if series.mode == "replace":
        width = float(np.sum(pp.table.slice_width))
        table = constant_stiffness_table(
            pp.mesh_stiffness(), (), pp.table.load, len(pp.table.position), width, pp.table.n_slices
        )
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
        slices=pp.slices,
    )
    return table, law


def add_meshes(asm: Assembly) -> None:
    """One line-of-action mesh per gear pair (in the force bank, or its own item without one); without a
    load ramp the driven shafts start turned by the static STE (:func:`_initial_angles`)."""
    model, mbs = asm.model, asm.mbs
    forces = asm.prepared.static_mesh_forces
    ecc = {e.gear: e for e in model.excitations.eccentricity}
    for pp in asm.parts.pairs:
        pair = pp.pair
        g1, g2 = model.gear(pair.driving), model.gear(pair.driven)
        s1, s2 = asm.shafts[g1.shaft], asm.shafts[g2.shaft]
        b1, r1 = s1.gear_body(g1.name)
        b2, r2 = s2.gear_body(g2.name)
        # about the node reference point (centre of mass of a rigid shaft, gear centre on a flexible one)
        d1, d2, sign = mesh_vectors(model, asm.parts.ratios, asm.frame, pp, r1, r2)
        dz = mesh_tilt_vectors(model, asm.parts.ratios, pp, d1)
        F0 = forces[pair.name]
        if pp.geometry is None:  # worm pair: node coordinates of a worm body, normal force along the contact normal
            d1, d2 = to_node(d1, s1.worm), to_node(d2, s2.worm)
            F0 = worm_normal_force(model, pair.name, F0)
            # effective radii of the spin coordinates along the line of action
            m_eq = gears.equivalent_mass(s1.polar, s2.polar, abs(d1[5]), abs(d2[5]))
        else:
            m_eq = gears.equivalent_mass(s1.polar, s2.polar, pp.r_b_driving, pp.r_b_driven)
        table, law = mesh_table_and_law(pp, (g1, s1), (g2, s2), ecc, asm.profile, sign, m_eq)
        obj = None
        if asm.force_bank is not None:
            asm.force_bank.add_mesh(pair.name, b1.node, b2.node, d1, d2, law, dz, dz)
        else:
            obj = add_loa_mesh(mbs, b1, b2, d1, d2, law, name=pair.name, dz1=dz, dz2=dz).object_number
        asm.meshes[pair.name] = GearMesh(
            pair.name, pp, b1, b2, d1, d2, sign, law, table, m_eq, F0, static_ste(table, F0) if F0 > 0 else 0.0, obj, dz
        )
    if not asm.load_ramp > 0:
        _initial_angles(asm)


def _initial_angles(asm: Assembly) -> None:
    """Turn each driven shaft so that its mesh starts compressed by the static STE (spin coordinates only).

    ``delta = d1[5] theta1 - d2[5] theta2`` with zero translations, so ``theta2 = (d1[5] theta1 - ste) / d2[5]``;
    shafts joined by engaged clutches take the angle of their partner. The input shaft starts at the speed
    profile's ``theta0`` (a segment of a run-up starts where the whole run-up is at that time).
    """
    model, mbs = asm.model, asm.mbs
    theta = {model.drive.shaft: float(asm.profile.theta0)}
    links = [(c.shaft, c.shaft_b) for c in model.clutches if c.engaged and c.shaft_b]
    for _ in range(len(asm.shafts) + 1):
        for m in asm.meshes.values():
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
            sh = asm.shafts[name]
            # the gear bodies of a flexible shaft turn with it (their seat joints start closed)
            nodes = [sh.body.node] + ([g.node for g in sh.flex.gears.values()] if sh.flex else [])
            for n in nodes:
                mbs.SetNodeParameter(n, "initialCoordinates", [0.0, 0.0, 0.0, 0.0, 0.0, float(th)])


def _bearing_laws(asm: Assembly) -> None:
    """The law of every bearing: a rolling bearing's stiffness map (its grid covering the static state), a linear
    bearing's stiffness and damping over the speeds of its table."""
    statics = asm.prepared.statics
    for i, b in enumerate(asm.model.bearings):
        if b.type == "linear":
            asm.laws[b.name] = linear_law(b, f"bearings[{i}]")
            continue
        try:
            smap = time_domain_map(asm.model, b, None if statics is None else statics.bearings.get(b.name))
        except ValueError as exc:
            raise ValueError(f"bearing {b.name!r}: {exc}") from exc
        asm.laws[b.name] = MapLaw(smap, b.damping_factor, map_mirror(b))


def linear_law(b, key: str) -> LinearLaw:
    """The :class:`LinearLaw` of a 'linear' bearing: its coefficients at every speed of its table (or constant)."""
    rpm = list(b.coefficients.speed_rpm) or [0.0]
    mats = [linear_coefficients(b, r, key) for r in rpm]
    return LinearLaw(np.asarray(rpm) * math.pi / 30, [K for K, _ in mats], [C for _, C in mats])


def _in_bank(asm: Assembly, b) -> bool:
    """Whether the force bank can evaluate bearing ``b``: its shaft side is a node (rigid or 'linear' flexible
    shaft), not on a worm shaft (its frame is turned)."""
    shaft = asm.model.shaft(b.shaft)
    return (
        asm.force_bank is not None
        and not is_worm_shaft(asm.model, b.shaft)
        and (not shaft.flexible or shaft.formulation == "linear")
    )


def add_housing(asm: Assembly) -> None:
    """The flexible housing with its mounts (unless rigid): in mounted eigen-coordinates when every bore is
    in the force bank, which then applies its damping; else with a rigid node per interface."""
    model = asm.model
    if not model.housing.flexible or asm.rigid_housing:
        return
    modal = asm.modal_housing and all(_in_bank(asm, b) for b in model.bearings if not b.outer_shaft)
    asm.housing = add_flexible_housing(asm.mbs, model, asm.frame, asm.ground, modal=modal)
    if asm.housing.modal:  # its damping (incl. the mount dampers) is applied by the bank
        asm.force_bank.add_damping(asm.housing.handle.modal_node, asm.housing.handle.damping)


def add_bearings(asm: Assembly) -> None:
    """Every bearing between its shaft's seat and its outer ring's carrier (ground, housing bore, outer
    shaft): map bearings in the force bank where it can evaluate them, else a connector each.

    Raises
    ------
    NotImplementedError
        An outer ring on a flexible shaft.
    """
    model, mbs, housing, bank = asm.model, asm.mbs, asm.housing, asm.force_bank
    for b in model.bearings:
        sh = asm.shafts[b.shaft]
        p = asm.station(b.shaft, b.axial_position)
        m_shaft = sh.marker_at(mbs, p, seat=b.name)
        if b.outer_shaft:
            o = asm.shafts[b.outer_shaft]
            if o.flex is not None:
                raise NotImplementedError(
                    f"bearings: bearing {b.name!r} has its outer ring on flexible shaft "
                    f"{b.outer_shaft!r}; not supported yet (make that shaft rigid)"
                )
            po = asm.station(b.outer_shaft, b.outer_axial_position)
            gap = float(np.linalg.norm(po - p))
            if gap > 1e-6:
                # both rings must start concentric and in one plane, else the law starts displaced by the gap
                asm.notes.append(
                    f"bearing {b.name!r}: its centre on {b.outer_shaft!r} (outer_axial_position) is "
                    f"{gap * 1e3:.3g} mm from its centre on {b.shaft!r}; the outer ring is placed at the "
                    "inner ring's centre"
                )
                po = p
            m_h, outer, node = o.marker_at(mbs, po), b.outer_shaft, o.body.node
        elif housing is not None and housing.modal:
            m_h, outer, node = None, "housing", None
        elif housing is not None:
            m_h, outer, node = (
                housing.handle.markers[f"bore_{b.name}"],
                "housing",
                housing.marker_node(f"bore_{b.name}"),
            )
        else:
            m_h = int(mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=asm.ground, localPosition=p.tolist())))
            outer, node = "ground", None
        # a worm shaft's bearing: J0 has z along global y; the worm marker's own axes already have z along its spin
        axes, shaft_axes = (WORM_REFERENCE, np.eye(3)) if sh.worm else (np.eye(3), None)
        law = asm.laws[b.name]
        if _in_bank(asm, b):
            h = housing.bank_point(f"bore_{b.name}") if m_h is None else marker_point(mbs, m_h)
            s = marker_point(mbs, m_shaft)
            if h is not None and s is not None:
                index = bank.add_bearing(b.name, h, s, law)
                asm.bearings[b.name] = GearboxBearing(b.name, p, outer, None, node, law, index)
                continue
        if isinstance(law, LinearLaw):
            if len(law.speeds) > 1:
                raise NotImplementedError(
                    f"bearings: bearing {b.name!r} has speed-dependent coefficients on a shaft whose bearings the "
                    "force bank cannot evaluate (a worm shaft or an 'ffrf' flexible shaft)"
                )
            # the built-in damper acts on omega, which holds spin x tilt: its tilt damping stays zero
            K, C = law.stiffness[0], law.damping[0].copy()
            C[3:5, :] = C[:, 3:5] = 0.0
            el = add_linear_bearing(mbs, m_h, m_shaft, K, C, axis_rotation=axes, name=b.name, shaft_rotation=shaft_axes)
        else:
            el = add_state_bearing(
                mbs, m_h, m_shaft, law.housing_load, axis_rotation=axes, name=b.name, shaft_rotation=shaft_axes
            )
        asm.bearings[b.name] = GearboxBearing(b.name, p, outer, el, node, law, axes=axes)


def add_drive_load(asm: Assembly) -> None:
    """The drive on the input shaft and the load on the output shaft.

    The drive is kinematic (the input spin follows the speed profile: a constraint) or a motor: a PI speed
    controller on a rotor coupled to the input shaft (or on the input shaft, with the rotor's inertia in it). The
    load is the road-load torque on the output shaft, or on a load machine coupled to it, or a PI speed controller
    on that machine with the road load as feed-forward. Controllers and the road load are force-bank elements
    when there is a bank (one Python call less per residual).
    """
    model, mbs, bank, profile = asm.model, asm.mbs, asm.force_bank, asm.profile
    d, ld = model.drive, model.load
    inp = asm.shafts[d.shaft]
    gains = controller_gains(model, {n: s.polar for n, s in asm.shafts.items()}, asm.parts.ratios)

    def controller(node: int, size: int, marker: int, kp: float, ki: float, ratio: float, feed: float, name: str):
        if bank is not None:
            bank.add_controller(node, size, kp, ki, ratio, profile, theta0=ratio * profile.theta0, feed=feed)
        else:
            add_speed_controller(mbs, marker, kp, ki, ratio, profile, feed, name=name)

    out = asm.shafts[ld.shaft]
    ratio = asm.parts.ratios[ld.shaft]
    road = RoadLoad(asm.prepared.torque, ld.linear_coefficient, ld.quadratic_coefficient)
    if d.kind == "kinematic":
        asm.drive = add_speed_drive(mbs, inp.body, profile, mode="constraint")
    else:
        kp, ki = gains["drive"]
        # a loaded start holds the motor's steady torque in its speed loop's integral: the power the road load
        # takes at the start speed (lossless meshes), as feed-forward. Without it the steady state is the rotor
        # lagging T / ki behind its reference, radians for a slow loop: the driveline turned that far, which a
        # worm mesh's static Newton step overshoots. A load ramped in from rest leaves it to the loop.
        feed = -road.torque(ratio * profile.speed(0.0)) * ratio if asm.load_ramp == 0.0 else 0.0
        rotor = None
        if d.coupling_stiffness > 0.0:
            rotor = add_rotor(mbs, d.motor_inertia, profile.speed(0.0), name="motor", angle=profile.theta0)
            add_coupling(
                mbs, rotor.spin_marker, inp.body.spin_marker, d.coupling_stiffness, d.coupling_damping, "motor_coupling"
            )
            controller(rotor.node, 1, rotor.spin_marker, kp, ki, 1.0, feed, "motor_controller")
        else:
            controller(inp.body.node, 6, inp.body.spin_marker, kp, ki, 1.0, feed, "motor_controller")
        asm.drive = Motor(inp.body, profile, kp, ki, rotor, d.coupling_stiffness, d.coupling_damping, feed=feed)
    target, node, size, marker = out.body, out.body.node, 6, out.body.spin_marker
    if ld.coupling_stiffness > 0.0:
        asm.load_machine = target = add_rotor(
            mbs, ld.machine_inertia, ratio * profile.speed(0.0), name="load_machine", angle=ratio * profile.theta0
        )
        add_coupling(mbs, marker, target.spin_marker, ld.coupling_stiffness, ld.coupling_damping, "load_coupling")
        node, size, marker = target.node, 1, target.spin_marker
    if ld.control == "speed":
        kp, ki = gains["load"]
        feed = road.torque(ratio * profile.speed(0.0))
        controller(node, size, marker, kp, ki, ratio, feed, "load_controller")
    elif bank is not None:
        bank.add_spin_torque(node, road, asm.load_ramp, size=size)
    else:
        add_road_load(mbs, target, road, asm.load_ramp)


def add_excitations(asm: Assembly) -> None:
    """Torque ripple, imbalance at shaft stations, harmonic forces on shafts or housing points, and Maxwell
    pressures as distributed loads on the stator region of a flexible housing."""
    model, mbs, profile = asm.model, asm.mbs, asm.profile
    for r in model.excitations.torque_ripple:
        ph = [math.radians(x) for x in r.phases_deg] or [0.0] * len(r.orders)
        # a motor's torque ripple acts on its rotor, where the air-gap torque acts
        rotor = asm.drive.rotor if isinstance(asm.drive, Motor) and r.shaft == model.drive.shaft else None
        add_torque_ripple(mbs, rotor or asm.shafts[r.shaft].body, r.orders, r.amplitudes, ph)
    for im in model.excitations.imbalance:
        sh = asm.shafts[im.shaft]
        p = asm.station(im.shaft, im.axial_position)
        marker = sh.marker_at(mbs, p, seat=_seat_at(model, im.shaft, im.axial_position))
        add_station_imbalance(mbs, marker, sh.body.node, im.mass_radius, math.radians(im.phase_deg))
    for hf in model.excitations.harmonic_force:
        ph = [math.radians(x) for x in hf.phases_deg] or [0.0] * len(hf.amplitudes)
        if hf.orders:
            o = np.asarray(hf.orders, float)
            arg = (lambda o_: lambda t: o_ * profile.angle(t))(o)
        else:
            fr = 2 * np.pi * np.asarray(hf.frequencies, float)
            arg = (lambda f_: lambda t: f_ * t)(fr)
        if hf.shaft:
            sh = asm.shafts[hf.shaft]
            p = asm.station(hf.shaft, hf.axial_position)
            marker = sh.marker_at(mbs, p, seat=_seat_at(model, hf.shaft, hf.axial_position))
            add_harmonic_force(mbs, marker, asm.frame.to_sim(hf.direction), hf.amplitudes, ph, arg)
        elif asm.housing is not None:
            force = harmonic_force(asm.frame.to_sim(hf.direction), hf.amplitudes, ph, arg)
            asm.housing.add_point_force(mbs, hf.point, force, name=f"force_{hf.name}")
        else:
            asm.notes.append(f"harmonic force {hf.name!r} on housing point {hf.point!r} ignored: rigid housing")
    for mp in model.excitations.maxwell_pressure:
        if asm.housing is None:
            asm.notes.append(f"Maxwell pressure {mp.name!r} on the stator ignored: rigid housing")
            continue
        g = pressure_load(asm.housing.part, asm.frame, model, mp)
        o = np.asarray(mp.orders, float)
        a = np.asarray(mp.pressures, float)
        ph = np.radians(mp.phases_deg) if mp.phases_deg else np.zeros(len(o))
        # p(t) = sum_k P_k sin(o_k theta_drive + phi_k), theta_drive follows a run-up
        p = (lambda o_, a_, ph_: lambda t: [float(a_ @ np.sin(o_ * profile.angle(t) + ph_))])(o, a, ph)
        asm.housing.add_generalised_force(mbs, g[:, None], p, name=f"maxwell_{mp.name}")


def _seat_at(model, shaft: str, station: float) -> str | None:
    """Name of the gear, disk or bearing on ``shaft`` whose seat holds ``station``."""
    items = [(g.name, g.axial_position, g.hub_length or g.face_width) for g in model.gears_on(shaft)]
    items += [(d.name, d.axial_position, d.seat_width) for d in model.disks_on(shaft)]
    items += [(b.name, b.axial_position, b.width) for b in model.bearings if b.shaft == shaft]
    for name, x, w in items:
        if abs(station - x) <= w / 2 + 1e-12:
            return name
    return None


def build_gearbox(
    prepared: PreparedGearbox,
    *,
    rigid_housing: bool = False,
    profile: SpeedProfile | None = None,
    drive: bool = True,
    record_period: float | None = None,
    load_ramp: float = 0.0,
    fuse_elements: bool = True,
    modal_housing: bool = True,
) -> Gearbox:
    """Assemble a prepared gearbox into an Exudyn system.

    Parameters
    ----------
    prepared : PreparedGearbox
        From :func:`mbs_gearbox.parts.prepare` (tables covering its load torque, which the road load uses).
    rigid_housing : bool
        Bearings to ground even if the model has a flexible housing.
    profile : SpeedProfile, optional
        Input speed profile [rad, rad/s]; default the model's drive speed.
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
        A shaft not connected to the input, bores outside the housing walls, bad bearing data.
    NotImplementedError
        On a flexible shaft: clutch packs, a pilot bearing's outer ring, excitations away from its seats;
        flexible shafts in a worm gearbox.

    Examples
    --------
    >>> from mbs_gearbox.model import load
    >>> from mbs_gearbox.parts import prepare
    >>> gb = build_gearbox(prepare(load("models/quickstart.toml")), rigid_housing=True)
    >>> sorted(gb.bearings), gb.force_bank is not None
    (['in_front', 'in_rear', 'out_front', 'out_rear'], True)
    """
    model = prepared.model
    profile = profile or SpeedProfile(model.drive.speed_rpm * np.pi / 30.0)
    if record_period is None and model.solver.record_rate > 0:
        record_period = 1.0 / model.solver.record_rate
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = int(mbs.AddObject(ei.ObjectGround(visualization=ei.VObjectGround(show=False))))
    asm = Assembly(
        prepared,
        profile,
        rigid_housing,
        load_ramp,
        fuse_elements,
        modal_housing,
        SC,
        mbs,
        ground,
        ForceBank() if fuse_elements else None,
        notes=list(prepared.notes),
    )
    add_shafts(asm)
    add_meshes(asm)
    _bearing_laws(asm)
    add_housing(asm)
    add_bearings(asm)
    if drive:
        add_drive_load(asm)
    add_excitations(asm)
    bank = asm.force_bank
    if bank is not None and not bank.empty:
        bank.build(mbs)
    else:
        bank = None
    gb = Gearbox(
        SC,
        mbs,
        model,
        prepared.parts,
        prepared.frame,
        asm.shafts,
        asm.meshes,
        asm.bearings,
        asm.drive,
        profile,
        asm.housing,
        SensorSet(record_period),
        {},
        prepared.torque,
        asm.notes,
        force_bank=bank,
        statics=prepared.statics,
        rotors={
            k: r
            for k, r in (("motor", getattr(asm.drive, "rotor", None)), ("load_machine", asm.load_machine))
            if r is not None
        },
    )
    add_sensors(gb)
    mbs.Assemble()
    if bank is not None:
        bank.assembled(mbs)
    return gb
