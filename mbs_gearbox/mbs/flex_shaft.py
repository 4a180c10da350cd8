"""A model shaft as a reduced flexible body (``ObjectFFRFreducedOrder``) in the simulation.

``flex`` meshes a shaft along +x from its start. The simulation spins every shaft about global z on a
``NodeRigidBodyRxyz`` node, ``A = Rx(φx) Ry(φy) Rz(φz)``, whose last (body-fixed) angle φz is the spin
only if the body's own z axis is the shaft axis: a node reference rotation that maps +x to z would
make φz a spin about the body x axis. The reduced body is therefore re-expressed in axes with the
shaft along z (:meth:`ReducedBody.rotated`, ``C`` with ``C e_x = ±z``) and its frame node placed at the
shaft start with zero reference angles. The first interface (the first gear seat, see
:func:`mbs_gearbox.parts.shaft.shaft_geometry`) carries the floating frame: every HCB mode vanishes
there, so the frame node's spin coordinate is the rotation of that seat, on which the speed drive and
the load act (no shaft torsion between the first gear and the drive or load point).

Each gear is its own rigid body (annular disc from the seat to the reference diameter over the face
width, as :func:`mbs_gearbox.parts.mass.shaft_mass_properties` counts it) on an ``Rxyz`` node, joined by a
rigid ``GenericJoint`` to its seat's marker; the mesh element acts on the gear nodes. Bearings attach
to the bearing seat markers.

``shafts.formulation = 'linear'`` enters the same reduced body as a Craig-Bampton superelement in the
fixed frame (:mod:`mbs_gearbox.flex.superelement`): one spinning ``Rxyz`` node per seat (tilts small,
spin large). For an axisymmetric shaft mass and stiffness in fixed-frame coordinates do not change as it
turns (a uniform spin is a rigid motion, so the elastic forces see only differences of the seat angles);
what the fixed-frame description leaves out are the gyroscopic moments of the shaft's own polar inertia
(the Rxyz rates are used as angular velocities), while each gear body keeps its exact rigid-body
dynamics. The spin coordinate of the first gear seat carries the drive and the load.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np

from ..flex.geometry import ShaftGeometry
from ..flex.reduced_body import BodyHandle, ReducedBody, add_to_mbs
from ..flex.superelement import SuperelementHandle, add_superelement
from ..model import GearboxModel
from ..parts.frame import Frame
from ..parts.mass import disk_properties, gear_disc
from ..parts.shaft import reduced_shaft
from .nodes import SPIN_COORDINATE, RigidBody, add_rigid_body


@dataclass
class FlexShaft:
    """A reduced shaft in a MainSystem.

    Attributes
    ----------
    geometry : ShaftGeometry (flex frame: along +x from the shaft start)
    body : ReducedBody in simulation axes (spin axis z), frame origin at the shaft start
    handle : BodyHandle ('ffrf') or SuperelementHandle ('linear', see ``shafts.formulation``)
    frame : RigidBody
        Handles of the node the drive and the load act on: ``node`` the Rxyz frame node ('ffrf') or the
        first gear seat's node ('linear'), ``body`` the FFRF object or the superelement, ``marker`` a
        ``MarkerNodeRigid`` on that node (loads), ``spin_marker`` its φz.
    origin : (3,) shaft start in the simulation frame [m]
    gears : dict gear or disk name -> RigidBody of that part on its seat
    gear_centres : dict gear or disk name -> (3,) its centre (simulation frame) [m]
    joints : dict gear name -> GenericJoint object number ('ffrf'; a 'linear' shaft's gears sit on their seat
        nodes)
    rotation : (3, 3) C, flex axes -> simulation axes
    cache_hit : bool
    """

    geometry: ShaftGeometry
    body: ReducedBody
    handle: BodyHandle | SuperelementHandle
    frame: RigidBody
    origin: np.ndarray
    gears: dict[str, RigidBody]
    gear_centres: dict[str, np.ndarray]
    joints: dict[str, int]
    rotation: np.ndarray
    cache_hit: bool

    def seat_marker(self, name: str) -> int:
        """``MarkerSuperElementRigid`` of the seat of gear or bearing ``name``."""
        return self.handle.markers[f"seat_{name}"]


def add_flexible_shaft(
    mbs: exu.MainSystem, model: GearboxModel, frame: Frame, name: str, spin_speed: float
) -> FlexShaft:
    """Reduce (cached) shaft ``name`` and add it with the rigid bodies of its gears and disks on their seats,
    spinning at ``spin_speed`` [rad/s].

    Raises
    ------
    NotImplementedError
        Clutch packs with mass on the shaft (no seat for them yet).
    """
    s = model.shaft(name)
    for c in model.clutches:
        if c.shaft == name and c.pack_mass > 0:
            raise NotImplementedError(
                f"clutches: clutch {c.name!r} has a pack mass on flexible shaft {name!r}; "
                "clutch packs on flexible shafts are not supported yet"
            )
    # the rigid parts on the shaft's seats: gears (annular discs) and disks
    seated = [(g.name, g.axial_position, *gear_disc(model, g)) for g in model.gears_on(name)]
    seated += [(d.name, d.axial_position, *disk_properties(model, d)) for d in model.disks_on(name)]
    geom, body, origin, C, hit = reduced_shaft(model, frame, name)
    # at zero tilt the Rxyz angle rates equal the angular velocity; the nodes lie on the spin axis
    spinning = [0.0, 0.0, 0.0, 0.0, 0.0, float(spin_speed)]
    if s.formulation == "linear":
        handle = add_superelement(
            mbs, body, position=tuple(origin), modal_damping=s.modal_damping, name=f"shaft_{name}"
        )
        for node in handle.nodes.values():
            mbs.SetNodeParameter(node, "initialVelocities", spinning)
        first = next(iter(handle.nodes))  # the first seat (a gear's, if any): the drive and load act there
        n = handle.nodes[first]
        marker = handle.markers[first]
        node_origin = origin + np.asarray(body.interfaces[first].centre, float)
    else:
        handle = add_to_mbs(
            mbs,
            body,
            position=tuple(origin),
            modal_damping=s.modal_damping,
            node_type="NodeType.RotationRxyz",
            name=f"shaft_{name}",
            show=False,
        )
        n = handle.rigid_node
        mbs.SetNodeParameter(n, "initialVelocities", spinning)
        marker = int(mbs.AddMarker(ei.MarkerNodeRigid(nodeNumber=n)))
        node_origin = origin
    spin = int(mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=n, coordinate=SPIN_COORDINATE)))
    frame_body = RigidBody(int(n), int(handle.object_number), int(marker), spin, tuple(map(float, node_origin)))

    gear_bodies, centres, joints = {}, {}, {}
    for part, station, m, polar, transverse in seated:
        c = frame.to_sim(s.point(station))
        if s.formulation == "linear":
            # the body shares its seat's node: no joint (a spinning joint's Jacobian goes stale within
            # a chunk and costs Newton iterations); its centre may sit off the seat centre along the axis
            seat = f"seat_{part}"
            node = handle.nodes[seat]
            offset = c - (origin + np.asarray(body.interfaces[seat].centre, float))
            # Exudyn takes the inertia about the node (the reference point): parallel-axis shift
            J = np.diag([transverse, transverse, polar]) + m * (offset @ offset * np.eye(3) - np.outer(offset, offset))
            obj = int(
                mbs.AddObject(
                    ei.ObjectRigidBody(
                        name=part,
                        mass=float(m),
                        inertia=[J[0, 0], J[1, 1], J[2, 2], J[1, 2], J[0, 2], J[0, 1]],
                        centerOfMass=offset.tolist(),
                        nodeNumber=node,
                    )
                )
            )
            mk = int(mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=obj, localPosition=offset.tolist())))
            sp = int(mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=SPIN_COORDINATE)))
            gear_bodies[part], centres[part] = RigidBody(int(node), obj, mk, sp, tuple(map(float, c))), c
            continue
        gb = add_rigid_body(mbs, tuple(c), m, (transverse, transverse, polar), spin_speed=spin_speed, name=part)
        seat_centre = origin + body.interfaces[f"seat_{part}"].centre
        mg = int(mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=gb.body, localPosition=(seat_centre - c).tolist())))
        joints[part] = int(
            mbs.AddObject(
                ei.GenericJoint(
                    name=f"seat_{part}",
                    markerNumbers=[handle.markers[f"seat_{part}"], mg],
                    constrainedAxes=[1, 1, 1, 1, 1, 1],
                    visualization=ei.VGenericJoint(show=False),
                )
            )
        )
        gear_bodies[part], centres[part] = gb, c
    return FlexShaft(geom, body, handle, frame_body, origin, gear_bodies, centres, joints, C, hit)
