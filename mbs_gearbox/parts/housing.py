"""The model's flexible housing as a reduced body, before any engine: geometry, interfaces, surface.

``kind = 'box'``: ``flex`` builds its box centred at the origin with axis-aligned walls; the model gives
the box by its minimum corner in gearbox coordinates. The housing geometry is therefore built in the
simulation frame (rotated, see :mod:`mbs_gearbox.parts.frame`) and translated by the box centre ``c``:
flex coordinates ``= x_sim - c``; the body is placed at ``c`` with identity rotation.

``kind = 'fe'``: an Abaqus model in gearbox coordinates (``[housing.fe]``) is imported, turned into the
simulation frame and shifted by ``c`` = the mean of the housing bearing centres (flex coordinates
``= R x_gearbox - c``). Its interfaces are named as the box's (``bore_<bearing>``, ``mount_<mount>``),
so everything downstream treats both kinds alike.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..flex.build import reduce_housing, reduce_imported
from ..flex.geometry import Bore, HousingGeometry, Material, MeasurementPoint, Mount
from ..flex.hcb import Interface
from ..flex.mesh import FEModel, import_abaqus_inp, read_abaqus_node_sets, snap_points, transform
from ..flex.reduced_body import ReducedBody
from ..model import GearboxModel
from ..model.errors import Issue, IssueList, ModelError
from ..model.paths import read_referenced, referenced_path
from .frame import Frame

#: side of the square foot pad of a mount, as a fraction of the smallest box size
FOOT_FRACTION = 0.25
#: a box mount may lie at most this fraction of the smallest box size outside the box (its foot pad's length)
MOUNT_REACH = 0.5


@dataclass(frozen=True)
class HousingPart:
    """The model's reduced housing and where it sits.

    Attributes
    ----------
    geometry : HousingGeometry (flex frame, centred), None for an imported FE housing
    body : ReducedBody (flex frame)
    centre : (3,) body-frame origin in the simulation frame [m] (box centre, or mean bearing centre)
    cache_hit : bool
        The reduced body came from the on-disk cache.
    """

    geometry: HousingGeometry | None
    body: ReducedBody
    centre: np.ndarray
    cache_hit: bool


def housing_part(model: GearboxModel, frame: Frame) -> HousingPart:
    """:func:`reduced_housing` as a :class:`HousingPart`."""
    geometry, centre, body, hit = reduced_housing(model, frame)
    return HousingPart(geometry, body, centre, hit)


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
    _check_mount_positions(model, frame, centre, size)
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


def _check_mount_positions(model: GearboxModel, frame: Frame, centre: np.ndarray, size: np.ndarray) -> None:
    """A mount of the box housing grows a foot pad from the nearest box face to its position: refuse a position
    farther out than ``MOUNT_REACH`` x the smallest box size (the pad would be a long beam that changes the mount
    forces) or deeper inside than the wall (in the cavity)."""
    h = model.housing
    half = 0.5 * np.asarray(size, float)
    reach = MOUNT_REACH * float(min(size))
    issues = IssueList(model.path or "<model>")
    for i, m in enumerate(h.mounts):
        p = np.abs(frame.to_sim(m.position) - centre)
        outside = float(np.linalg.norm(np.maximum(p - half, 0.0)))
        depth = float(np.min(half - p))
        if outside > reach:
            issues.add(
                f"housing.mounts[{i}].position",
                f"lies {outside:.4g} m outside housing.box; allowed: at most {reach:.4g} m ({MOUNT_REACH} x the "
                "smallest box size, the longest foot pad): place the mount on or near the box",
            )
        elif depth > h.box.wall_thickness:
            issues.add(
                f"housing.mounts[{i}].position",
                f"lies {depth:.4g} m inside the box outline, in the cavity; allowed: on the outline, at most the "
                f"wall thickness {h.box.wall_thickness:g} m inside, or outside it",
            )
    issues.raise_if_any()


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
        files = {}
        for key in ("file", "mass_matrix", "stiffness_matrix"):
            name = getattr(fe, key)
            if not name:
                issues.add(f"housing.fe.{key}", "kind = 'fe' needs this file")
                continue
            try:
                files[key] = referenced_path(model, f"housing.fe.{key}", name)
            except ModelError as exc:
                issues.issues.extend(exc.issues)
        issues.raise_if_any()
        in_file = read_referenced(
            model, "housing.fe.file", fe.file, read_abaqus_node_sets, "an Abaqus input file with *Nset blocks"
        )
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
        try:
            fe = import_abaqus_inp(
                f["file"],
                list(self.sets.values()),
                f["mass_matrix"],
                f["stiffness_matrix"],
                length_unit=self.length_unit,
            )
        except (OSError, ValueError, RuntimeError) as exc:
            # the three files are read together; the message names the one at fault but never quotes it
            names = ", ".join(p.name for p in f.values())
            own = str(exc).startswith("import_abaqus_inp")
            reason = exc.strerror if isinstance(exc, OSError) else str(exc) if own else "not in the expected format"
            raise ModelError(
                self.model_path or "<model>",
                [Issue("housing.fe", f"the FE housing ({names}) cannot be imported: {reason}")],
            ) from exc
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


def surface_arrays(housing: HousingPart, frame: Frame) -> dict[str, np.ndarray]:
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
