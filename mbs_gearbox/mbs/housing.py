"""The model's housing as a reduced flexible body in the simulation: geometry, reduction, mounts.

``kind = 'box'``: ``flex`` builds its box centred at the origin with axis-aligned walls; the model gives
the box by its minimum corner in gearbox coordinates. The housing geometry is therefore built in the
simulation frame (rotated, see :mod:`mbs_gearbox.mbs.frame`) and translated by the box centre ``c``:
flex coordinates ``= x_sim - c``; the body is placed at ``c`` with identity rotation.

``kind = 'fe'``: an Abaqus model in gearbox coordinates (``[housing.fe]``) is imported, turned into the
simulation frame and shifted by ``c`` = the mean of the housing bearing centres (flex coordinates
``= R x_gearbox - c``). Its interfaces are named as the box's (``bore_<bearing>``, ``mount_<mount>``),
so everything downstream treats both kinds alike.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np

from mbs_gearbox.flex.build import reduce_housing, reduce_imported
from mbs_gearbox.flex.geometry import Bore, HousingGeometry, Material, MeasurementPoint, Mount
from mbs_gearbox.flex.hcb import Interface
from mbs_gearbox.flex.mesh import FEModel, import_abaqus_inp, read_abaqus_node_sets, snap_points, transform
from mbs_gearbox.flex.reduced_body import BodyHandle, ReducedBody, add_to_mbs
from mbs_gearbox.flex.superelement import (
    ModalHandle,
    SuperelementHandle,
    add_modal_superelement,
    add_superelement,
    point_force_object,
)
from mbs_gearbox.mbs.force_bank import MarkerPoint
from mbs_gearbox.mbs.frame import Frame
from mbs_gearbox.model import GearboxModel
from mbs_gearbox.model.errors import IssueList

OVT = exu.OutputVariableType

#: side of the square foot pad of a mount, as a fraction of the smallest box size
FOOT_FRACTION = 0.25


@dataclass
class FlexHousing:
    """A reduced housing in a MainSystem.

    Attributes
    ----------
    geometry : HousingGeometry (flex frame, centred), None for an imported FE housing
    body : ReducedBody
    handle : BodyHandle (``formulation = 'ffrf'``), SuperelementHandle ('linear', rigid interface nodes) or
        ModalHandle ('linear' with the force bank: mounted eigen-coordinates, mounts folded in); None
        outside Exudyn
    centre : (3,) body-frame origin in the simulation frame [m] (box centre, or mean bearing centre)
    mounts : dict mount name -> CartesianSpringDamper object number (markers [ground, housing]); empty
        for a ModalHandle (see :meth:`mount_force`)
    cache_hit : bool
    """

    geometry: HousingGeometry | None
    body: ReducedBody
    handle: BodyHandle | SuperelementHandle | ModalHandle | None
    centre: np.ndarray
    mounts: dict[str, int]
    cache_hit: bool
    _state: tuple = (None, None, None)
    _series: tuple = (None, None, None)
    _map: tuple | None = None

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


def _box_sim(model: GearboxModel, frame: Frame) -> tuple[np.ndarray, np.ndarray]:
    """Centre and size of the box in the simulation frame."""
    box = model.housing.box
    lo = np.asarray(box.origin, float)
    hi = lo + np.asarray(box.size, float)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    c = corners @ frame.rotation.T
    return 0.5 * (c.min(0) + c.max(0)), c.max(0) - c.min(0)


def housing_geometry(model: GearboxModel, frame: Frame) -> tuple[HousingGeometry, np.ndarray]:
    """:class:`HousingGeometry` (flex frame) of the model's box and the box centre (simulation frame).

    One bore per bearing whose outer ring sits in the housing: centre at the shaft station, axis the
    shaft axis, bore = bearing outer diameter, boss = ``boss_diameter_factor`` x OD, boss length =
    bearing width. Raises ``ValueError`` for a bore centre farther than a boss length from every wall
    across the shaft axis, and for a box that is not axis-aligned in the simulation frame.
    """
    h = model.housing
    if not frame.axis_aligned:
        raise ValueError(
            "housing.box: the shaft axis must be a coordinate axis of the gearbox frame for the "
            f"built-in box housing, got direction {frame.axis.tolist()}"
        )
    centre, size = _box_sim(model, frame)
    t = h.box.wall_thickness
    mat = model.material(h.material)
    bores = []
    for b in model.bearings:
        if not b.in_housing:
            continue
        shaft = model.shaft(b.shaft)
        p = frame.to_sim(shaft.point(b.axial_position)) - centre
        # bore axis: z in the simulation frame; a worm shaft of a worm frame runs along y
        a = 2 if frame.worm_axis is None else int(np.argmax(np.abs(frame.to_sim(shaft.direction))))
        across = [i for i in range(3) if i != a]
        # the walls across the axis sit at +-(L_a/2 - t/2) (mid-plane)
        wall = 0.5 * size[a] - 0.5 * t
        gap = min(abs(p[a] - wall), abs(p[a] + wall)) - 0.5 * t
        inside = np.all(np.abs(p[across]) + 0.5 * b.outer_diameter * h.box.boss_diameter_factor <= 0.5 * size[across])
        # the boss is centred on the bearing and as long as its width: it reaches the wall only if the
        # wall face is within half a width (a floating boss leaves zero-stiffness modes in the housing)
        if gap > 0.5 * b.width or not inside:
            lo = np.asarray(h.box.origin)
            raise ValueError(
                f"bearings: the bore of bearing {b.name!r} (centre {frame.to_gearbox(p + centre).round(5).tolist()} m, "
                f"boss length {b.width} m) does not lie in a wall of housing.box (origin {lo.tolist()} m, size "
                f"{list(h.box.size)} m, wall {t} m): its centre must lie within half a boss length of a wall across "
                "the shaft axis, with the boss inside the box outline"
            )
        bores.append(
            Bore(
                b.name,
                tuple(p),
                tuple(np.eye(3)[a]),
                b.outer_diameter,
                h.box.boss_diameter_factor * b.outer_diameter,
                b.width,
            )
        )
    foot = FOOT_FRACTION * float(min(size))
    mounts = tuple(Mount(m.name, tuple(frame.to_sim(m.position) - centre), "foot", foot) for m in h.mounts)
    points = tuple(MeasurementPoint(p.name, tuple(frame.to_sim(p.position) - centre)) for p in h.points)
    geom = HousingGeometry(
        tuple(size),
        t,
        Material(mat.youngs_modulus, mat.poisson_ratio, mat.density),
        tuple(bores),
        mounts,
        points=points,
        max_element_size=h.box.element_size or None,
        f_max=model.solver.max_frequency,
        mesh_order=h.box.element_order,
    )
    return geom, centre


def reduced_housing(model: GearboxModel, frame: Frame) -> tuple[HousingGeometry | None, np.ndarray, ReducedBody, bool]:
    """Geometry (None for ``kind = 'fe'``), body-frame origin (simulation frame), reduced body (from the
    on-disk cache when there) and whether it was a cache hit, for the model's flexible housing."""
    h = model.housing
    n_modes = None if h.cutoff_frequency > 0 else h.modes
    f_cut = h.cutoff_frequency if h.cutoff_frequency > 0 else None
    if h.kind == "fe":
        imp = FEHousing.of(model, frame)
        body, hit = reduce_imported(
            imp.load, list(imp.files.values()), imp.interfaces, n_modes=n_modes, f_cutoff=f_cut, settings=imp.settings
        )
        geom, centre = None, imp.centre
    elif h.kind == "box":
        geom, centre = housing_geometry(model, frame)
        body, hit = reduce_housing(
            geom, n_modes=n_modes, f_cutoff=f_cut, kind=h.interface, kinds=housing_interface_kinds(model, geom)
        )
    else:
        raise ValueError(f"housing.kind = {h.kind!r} is not a flexible housing (use 'box' or 'fe')")
    missing = [n for n in housing_interface_names(model) if n not in body.interfaces]
    if missing:
        raise ValueError(f"housing reduction lost the interfaces {missing} (a face without mesh nodes)")
    return geom, centre, body, hit


def housing_interface_kinds(model: GearboxModel, geom: HousingGeometry) -> dict[str, str]:
    """Coupling kind (RBE2/RBE3) of every interface of the box housing: ``housing.interfaces`` per
    bearing or mount, else ``housing.interface``."""
    h = model.housing
    return {
        **{b.face_name: h.interface_kind(b.name) for b in geom.bores},
        **{m.face_name: h.interface_kind(m.name) for m in geom.mounts},
    }


def housing_interface_names(model: GearboxModel) -> list[str]:
    """Interface names of the flexible housing in reduction order: bores, then mounts."""
    return [f"bore_{b.name}" for b in model.bearings if b.in_housing] + [
        f"mount_{m.name}" for m in model.housing.mounts
    ]


@dataclass(frozen=True)
class FEHousing:
    """The imported FE housing of a model (``housing.kind = 'fe'``), checked but not yet read.

    Attributes
    ----------
    files : dict key ('file', 'mass_matrix', 'stiffness_matrix') -> existing path
    sets : dict interface name -> node-set name in the file
    interfaces : list of Interface (flex frame: bores then mounts)
    centre : (3,) body-frame origin in the simulation frame, m
    rotation : (3, 3) simulation = R gearbox
    settings : everything besides the file contents that the reduced body depends on (cache key)
    """

    model_path: str
    files: dict[str, Path]
    sets: dict[str, str]
    interfaces: list[Interface]
    centre: np.ndarray
    rotation: np.ndarray
    length_unit: float
    tolerance: float
    points: dict[str, tuple[float, float, float]]
    owners: dict[str, str]

    @classmethod
    def of(cls, model: GearboxModel, frame: Frame) -> "FEHousing":
        """Resolve and check the files and node-set names of ``[housing.fe]`` (``ModelError`` naming the model
        file and key: a missing file, a bearing or mount without a node set, a set the file lacks)."""
        h = model.housing
        fe = h.fe
        issues = IssueList(model.path or "<model>")
        base = Path(model.path).parent if model.path else Path.cwd()
        files = {}
        for key in ("file", "mass_matrix", "stiffness_matrix"):
            name = getattr(fe, key)
            f = Path(name) if Path(name).is_absolute() else base / name
            if not name:
                issues.add(f"housing.fe.{key}", "kind = 'fe' needs this file")
            elif not f.is_file():
                issues.add(f"housing.fe.{key}", f"file {str(f)!r} does not exist")
            files[key] = f
        issues.raise_if_any()
        in_file = read_abaqus_node_sets(files["file"])
        given = dict(fe.node_sets)
        sets, owners = {}, {}
        available = ", ".join(repr(k) for k in sorted(in_file)) or "none"
        bearings = [b for b in model.bearings if b.in_housing]
        for kind, name in [("bearing", b.name) for b in bearings] + [("mount", m.name) for m in h.mounts]:
            prefix = "bore" if kind == "bearing" else "mount"
            nset = given.get(name)
            if nset is None:
                issues.add(
                    "housing.fe.node_sets",
                    f'{kind} {name!r} has no node set; give {name} = "<set>", '
                    f"the node sets of {files['file'].name}: {available}",
                )
            elif nset not in in_file:
                issues.add(
                    f"housing.fe.node_sets.{name}",
                    f"node set {nset!r} is not in {files['file'].name}; its node sets: {available}",
                )
            elif len(in_file[nset]) == 0:
                issues.add(f"housing.fe.node_sets.{name}", f"node set {nset!r} of {files['file'].name} has no nodes")
            else:
                sets[f"{prefix}_{name}"] = nset
                owners[f"{prefix}_{name}"] = f"housing.fe.node_sets.{name}"
        issues.raise_if_any()
        stations = [frame.to_sim(model.shaft(b.shaft).point(b.axial_position)) for b in bearings]
        mounts = [frame.to_sim(m.position) for m in h.mounts]
        centre = np.mean(stations or mounts, axis=0)
        itfs = [
            Interface(f"bore_{b.name}", h.interface_kind(b.name), tuple(p - centre)) for b, p in zip(bearings, stations)
        ] + [
            Interface(f"mount_{m.name}", h.interface_kind(m.name), tuple(p - centre)) for m, p in zip(h.mounts, mounts)
        ]
        points = {p.name: tuple(frame.to_sim(p.position) - centre) for p in h.points}
        return cls(
            model.path,
            files,
            sets,
            itfs,
            centre,
            np.asarray(frame.rotation, float),
            fe.length_unit,
            fe.position_tolerance,
            points,
            owners,
        )

    @property
    def settings(self) -> dict:
        return {
            "sets": self.sets,
            "centre": self.centre,
            "rotation": self.rotation,
            "length_unit": self.length_unit,
            "tolerance": self.tolerance,
            "points": self.points,
            "reader": "abaqus",
        }

    def load(self) -> FEModel:
        """Read, convert to SI, place in the flex frame and check each node set against its interface
        centre (``ModelError`` for a centroid farther than ``position_tolerance``)."""
        f = self.files
        fe = import_abaqus_inp(
            f["file"], list(self.sets.values()), f["mass_matrix"], f["stiffness_matrix"], length_unit=self.length_unit
        )
        fe.node_sets = {k: fe.node_sets[v] for k, v in self.sets.items()}
        transform(fe, self.rotation, -self.centre)
        issues = IssueList(self.model_path or "<model>")
        pos = fe.positions
        for itf in self.interfaces:
            c = pos[fe.node_sets[itf.name]].mean(axis=0)
            d = float(np.linalg.norm(c - np.asarray(itf.centre)))
            if d > self.tolerance:
                where = "bearing centre" if itf.name.startswith("bore_") else "mount position"
                issues.add(
                    self.owners[itf.name],
                    f"the centroid of node set {self.sets[itf.name]!r} of "
                    f"{f['file'].name} lies {d:.4g} m from its {where} (allowed: housing.fe."
                    f"position_tolerance = {self.tolerance:g} m); centroid "
                    f"{(self.rotation.T @ (c + self.centre)).round(6).tolist()} m, {where} "
                    f"{(self.rotation.T @ (np.asarray(itf.centre) + self.centre)).round(6).tolist()} m "
                    "(gearbox frame); check the node set and housing.fe.length_unit",
                )
        issues.raise_if_any()
        fe.points = snap_points(fe, self.points)
        return fe


def add_housing(
    mbs: exu.MainSystem, model: GearboxModel, frame: Frame, ground_body: int, modal: bool = False
) -> FlexHousing:
    """Reduce (cached) and add the flexible housing (box or imported FE), every mount a spring-damper to ground.

    The mount spring is ``ObjectConnectorCartesianSpringDamper`` between a ground marker (marker 0) and
    the mount interface marker (marker 1); its ``Force`` output ``k (u_h - u_g) + d (v_h - v_g)`` is the
    force the housing exerts on the ground (simulation axes). ``modal`` (``formulation = 'linear'``
    only): the superelement in its mounted eigen-coordinates with the mount springs folded in
    (:func:`add_modal_superelement`); its bores are then reached through :meth:`bank_point` only.
    """
    h = model.housing
    geom, centre, body, hit = reduced_housing(model, frame)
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
        return FlexHousing(geom, body, handle, centre, {}, hit)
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
    return FlexHousing(geom, body, handle, centre, mounts, hit)


def surface_arrays(housing: FlexHousing, frame: Frame) -> dict[str, np.ndarray]:
    """``housing_surface.npz`` content (docs/recording.md), gearbox coordinates.

    ``face_modes`` = outward normal . (mean of the three nodes' mode rows); ``face_rigid`` =
    ``[n, r x n]`` with r from the floating-frame origin (the box centre) to the face centroid, so that
    ``n . (v + w x r) = face_rigid @ [v, w]``.
    """
    body = housing.body
    R = frame.rotation
    nodes_sim = body.positions + housing.centre
    origin = frame.to_gearbox(housing.centre)
    nodes = frame.to_gearbox(nodes_sim)
    faces = np.asarray(body.surface_trigs, int)
    normals_sim, areas = body.surface_normals_areas()
    normals = frame.to_gearbox(normals_sim)
    modes = body.modes.reshape(len(body.positions), 3, -1)
    face_modes = np.einsum("fj,fjm->fm", normals_sim, modes[faces].mean(axis=1))
    r = nodes[faces].mean(axis=1) - origin
    face_rigid = np.hstack((normals, np.cross(r, normals)))
    names = sorted(body.points)
    pm, pr = [], []
    for n in names:
        i = body.points[n]
        pm.append(R.T @ body.node_modes(i))
        rp = nodes[i] - origin
        skew = np.array([[0, -rp[2], rp[1]], [rp[2], 0, -rp[0]], [-rp[1], rp[0], 0]])
        pr.append(np.hstack((np.eye(3), -skew)))
    m = body.n_modes
    return {
        "nodes": nodes,
        "faces": faces,
        "normals": normals,
        "areas": areas,
        "face_modes": face_modes,
        "face_rigid": face_rigid,
        "point_names": np.array(names, dtype=str),
        "point_modes": np.array(pm).reshape(len(names), 3, m),
        "point_rigid": np.array(pr).reshape(len(names), 3, 6),
    }
