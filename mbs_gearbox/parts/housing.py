"""The model's flexible housing as a reduced body, before any engine: geometry, interfaces, surface.

Every flexible kind becomes a :class:`HousingSource` (what the housing is meshed or read from, in the flex
frame) whose interfaces are named alike (``bore_<bearing>``, ``mount_<mount>``; bores first, the first
carrying the floating frame), so everything downstream treats the kinds alike:

``kind = 'box'``: ``flex`` builds its box centred at the origin with axis-aligned walls; the model gives
the box by its minimum corner in gearbox coordinates. The housing geometry is therefore built in the
simulation frame (rotated, see :mod:`mbs_gearbox.parts.frame`) and translated by the box centre ``c``:
flex coordinates ``= x_sim - c``; the body is placed at ``c`` with identity rotation.

``kind = 'shell'``: the same box (``[housing.box]``) as a two-part shell split by ``[housing.shell]``
(:class:`~mbs_gearbox.flex.shell.SplitShellGeometry`), in the same frame.

``kind = 'fe'`` and ``kind = 'step'``: a model in gearbox coordinates (Abaqus or ANSYS files,
``[housing.fe]``; a STEP solid, ``[housing.step]``) is turned into the simulation frame and shifted by
``c`` = the mean of the housing bearing centres (flex coordinates ``= R x_gearbox - c``).

Bad input of the flex layer (:class:`~mbs_gearbox.flex.errors.InputError`) reaches the user as a
:class:`~mbs_gearbox.model.ModelError` naming the model file, the key path and the file involved.
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import Callable, Iterator

import numpy as np

from ..flex.build import housing_interfaces, reduce_housing, reduce_imported, reduce_shell, reduce_step
from ..flex.errors import InputError
from ..flex.fe_import import FILE_KEYS, fe_files, import_fe, node_sets_in_file
from ..flex.geometry import AddedMass, Bore, HousingGeometry, Material, MeasurementPoint, Mount
from ..flex.hcb import Interface
from ..flex.mesh import FEModel, mesh_housing, snap_points, transform
from ..flex.reduced_body import ReducedBody
from ..flex.selection import FaceSelector
from ..flex.shell import Bolt, BoltJoint, SplitShellGeometry, bolt_positions, mesh_split_shell
from ..flex.step import BoreSpec, StepHousing
from ..model import GearboxModel
from ..model.errors import Issue, IssueList, ModelError
from ..model.paths import referenced_path
from .frame import Frame

#: side of the square foot pad of a mount, as a fraction of the smallest box size
FOOT_FRACTION = 0.25
#: diameter of the spot face under a mount of a shell on a base flange, as a fraction of the flange width
SPOT_FACE_FRACTION = 0.5
#: a box mount may lie at most this fraction of the smallest box size outside the box (its foot pad's length)
MOUNT_REACH = 0.5


@dataclass(frozen=True)
class HousingPart:
    """The model's reduced housing and where it sits.

    Attributes
    ----------
    geometry : HousingGeometry, SplitShellGeometry or StepHousing (flex frame, centred), None for an
        imported FE housing
    body : ReducedBody (flex frame)
    centre : (3,) body-frame origin in the simulation frame [m] (box centre, or mean bearing centre)
    cache_hit : bool
        The reduced body came from the on-disk cache.
    """

    geometry: HousingGeometry | SplitShellGeometry | StepHousing | None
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
    masses = tuple(AddedMass(m.name, *region_sim(frame, m.region_min, m.region_max, centre), m.mass) for m in h.masses)
    geom = HousingGeometry(
        tuple(size),
        t,
        _material(model),
        tuple(bores),
        mounts,
        points=points,
        max_element_size=h.box.element_size or None,
        f_max=model.solver.max_frequency,
        mesh_order=h.box.element_order,
        masses=masses,
    )
    return geom, centre


def region_sim(frame: Frame, low, high, centre: np.ndarray) -> tuple[tuple, tuple]:
    """An axis-aligned region of the gearbox frame as ``(low, high)`` corners in the simulation frame relative
    to ``centre`` (the housing body frame)."""
    corners = np.array([[x, y, z] for x in (low[0], high[0]) for y in (low[1], high[1]) for z in (low[2], high[2])])
    c = corners @ frame.rotation.T - centre
    return tuple(c.min(axis=0).tolist()), tuple(c.max(axis=0).tolist())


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


def _material(model: GearboxModel) -> Material:
    mat = model.material(model.housing.material)
    return Material(mat.youngs_modulus, mat.poisson_ratio, mat.density)


def _frame_note(frame: Frame, centre: np.ndarray) -> str:
    """How the flex frame of a flex error message relates to the gearbox frame."""
    axes = (
        "gearbox axes"
        if np.array_equal(frame.rotation, np.eye(3))
        else f"simulation axes x_sim = R x_gearbox, R = {frame.rotation.round(6).tolist()}"
    )
    return f" (coordinates about the box centre {frame.to_gearbox(centre).round(6).tolist()} m, {axes})"


def shell_geometry(model: GearboxModel, frame: Frame) -> tuple[SplitShellGeometry, np.ndarray]:
    """:class:`SplitShellGeometry` (flex frame) of ``[housing.shell]`` on the walls, bores, feet and points of
    ``[housing.box]``, and the box centre (simulation frame); ``ModelError`` naming the key for a bolt hole that
    misses the flange or a mount pad off the base flange."""
    box, centre = housing_geometry(model, frame)
    sh = model.housing.shell
    e = np.eye(3)["xyz".index(sh.split_axis)]
    a = int(np.argmax(np.abs(frame.to_sim(e))))
    level = float(frame.to_sim(e * sh.split_position)[a] - centre[a])
    if sh.foundation == "flange" and frame.to_sim(e)[a] < 0:
        issues = IssueList(model.path or "<model>")
        issues.add(
            "housing.shell.foundation",
            f"the base flange lies on the lower half, below the split plane along the simulation axis {'xyz'[a]}; "
            f"for this shaft direction that is the side of the larger gearbox {sh.split_axis}: use feet",
        )
        issues.raise_if_any()
    with _model_errors(model.path, partial(_shell_key, model), _frame_note(frame, centre)):
        joint = BoltJoint(sh.joint, sh.joint_normal_stiffness, sh.joint_shear_stiffness)
        mounts = box.mounts
        base = None
        if sh.foundation == "flange":
            base = (sh.base_flange_width, sh.base_flange_thickness)
            spot = SPOT_FACE_FRACTION * sh.base_flange_width
            mounts = tuple(Mount(m.name, m.position, "bolt", spot) for m in box.mounts)

        def shell(bolts: tuple[Bolt, ...]) -> SplitShellGeometry:
            return SplitShellGeometry(
                box.size,
                box.wall_thickness,
                box.material,
                sh.flange_width,
                sh.flange_thickness,
                bolts,
                joint,
                split_axis=a,
                split_position=level,
                bores=box.bores,
                mounts=mounts,
                points=box.points,
                base_flange=base,
                max_element_size=box.max_element_size,
                f_max=box.f_max,
                mesh_order=box.mesh_order,
            )

        if sh.bolts:
            bolts = tuple(
                Bolt(b.name, tuple(frame.to_sim(b.position) - centre), b.hole_diameter, b.clamp_diameter or None)
                for b in sh.bolts
            )
        else:  # one bolt in the middle of a side of the flange places the others
            p = np.zeros(3)
            p[a], p[(a + 1) % 3] = level, 0.5 * box.size[(a + 1) % 3] + 0.5 * sh.flange_width
            probe = shell((Bolt("probe", tuple(p), sh.bolt_hole_diameter),))
            bolts = tuple(
                Bolt(f"b{i}", q, sh.bolt_hole_diameter, sh.bolt_clamp_diameter or None)
                for i, q in enumerate(bolt_positions(probe, sh.bolt_pitch))
            )
        return shell(bolts), centre


def _shell_key(model: GearboxModel, key: str) -> str:
    """Model key of a flex key of the split shell (``bolts[i].position``, ``bolts.<name>.hole_diameter``,
    ``mounts[i].position``, ``joint.normal_stiffness``, ``bore_<name>`` ...)."""
    listed = bool(model.housing.shell.bolts)
    head, _, rest = key.partition(".")
    if head == "bolts" and rest:  # bolts.<name>.<key> of one Bolt
        name, _, attr = rest.partition(".")
        if not listed:
            return f"housing.shell.bolt_{attr}"
        return f"housing.shell.bolts[{[b.name for b in model.housing.shell.bolts].index(name)}].{attr}"
    if head.startswith("bolts["):  # a hole off the flange, or a clamp disc without mating nodes
        if not listed:
            return "housing.shell.bolt_hole_diameter" if rest else "housing.shell.bolt_clamp_diameter"
        return f"housing.shell.{head}.{rest or 'clamp_diameter'}"
    if head.startswith("mounts["):
        return f"housing.{key}"
    if head.startswith(("bore_", "mount_")):  # an interface face cut away by the flange or a hole
        return "housing.shell"
    if head == "joint":
        return "housing.shell.joint" if rest == "kind" else f"housing.shell.joint_{rest}"
    return {"base_flange": "housing.shell.base_flange_width", "shell": "housing.box"}.get(key, f"housing.shell.{key}")


def _step_key(key: str) -> str:
    """Model key of a flex key of the STEP import: a bore the file lacks is the file's (or its unit's) fault."""
    return "housing.step.file" if key.startswith("bores.") else f"housing.step.{key}"


def _fe_key(key: str) -> str:
    return f"housing.fe.{key}"


@contextlib.contextmanager
def _model_errors(path: str, to_key: Callable[[str], str], note: str = "") -> Iterator[None]:
    """Turn an :class:`InputError` of the flex layer into a ``ModelError`` of the model file ``path``: the key
    ``to_key(flex key)``, the reason, the file involved and, for a position, ``note`` (its frame)."""
    try:
        yield
    except InputError as err:
        issues = IssueList(path or "<model>")
        key = to_key(err.key)
        # the flex key, when the model key does not say it (the bore of which bearing, which bolt)
        what = f"{err.key}: " if not key.endswith(err.key) else ""
        where = f"{err.file!r}: " if err.file else ""
        issues.add(key, f"{where}{what}{err.reason}{note if err.key.endswith('position') else ''}")
        issues.raise_if_any()


def step_housing(model: GearboxModel, frame: Frame) -> tuple[StepHousing, np.ndarray]:
    """:class:`StepHousing` of ``[housing.step]`` placed in the flex frame (file = gearbox coordinates: x_flex =
    R x_gearbox - c) and ``c``, the mean of the housing bearing centres (simulation frame)."""
    h = model.housing
    st = h.step
    bearings = [b for b in model.bearings if b.in_housing]
    stations = [frame.to_sim(model.shaft(b.shaft).point(b.axial_position)) for b in bearings]
    centre = np.mean(stations or [frame.to_sim(m.position) for m in h.mounts], axis=0)
    file = referenced_path(model, "housing.step.file", st.file)

    def selector(name: str, position, sel) -> FaceSelector:
        if sel.radius > 0:
            n = np.asarray(sel.normal, float)
            normal = tuple(frame.to_sim(n / np.linalg.norm(n))) if np.any(n) else None
            return FaceSelector(name, point=tuple(frame.to_sim(position) - centre), normal=normal, radius=sel.radius)
        return FaceSelector(name, faces=tuple(sel.faces) + tuple(sel.face_indices))

    mounts = {s.name: s for s in st.mounts}
    selected = {s.name: s for s in st.points}
    with _model_errors(model.path, _step_key):
        bores = tuple(
            BoreSpec(
                b.name,
                tuple(p - centre),
                tuple(frame.to_sim(model.shaft(b.shaft).direction)),
                b.outer_diameter if st.match_diameter else None,
            )
            for b, p in zip(bearings, stations)
        )
        points = tuple(
            selector(p.name, p.position, selected[p.name])
            if p.name in selected
            else MeasurementPoint(p.name, tuple(frame.to_sim(p.position) - centre))
            for p in h.points
        )
        housing = StepHousing(
            str(file),
            _material(model),
            bores,
            tuple(selector(m.name, m.position, mounts[m.name]) for m in h.mounts),
            points,
            length_unit=st.length_unit or None,
            tolerance=st.position_tolerance,
            plane_tolerance=st.plane_tolerance,
            angle_tolerance_deg=st.angle_tolerance_deg,
            element_size=st.element_size or None,
            bore_element_size=st.bore_element_size or None,
            f_max=model.solver.max_frequency,
            mesh_order=st.element_order,
            rotation=tuple(map(tuple, np.asarray(frame.rotation, float))),
            translation=tuple(-centre),
        )
    return housing, centre


@dataclass(frozen=True)
class FEHousing:
    """The imported FE housing of a model (``housing.kind = 'fe'``), checked but not yet read.

    Attributes
    ----------
    format : 'abaqus' or 'ansys'
    files : dict file key of the format (:data:`~mbs_gearbox.flex.fe_import.FILE_KEYS`) -> existing path
    sets : dict interface name -> node-set name in the files
    interfaces : list of Interface (flex frame: bores then mounts)
    centre : (3,) body-frame origin in the simulation frame, m
    rotation : (3, 3) simulation = R gearbox
    settings : everything besides the file contents that the reduced body depends on (cache key)
    """

    model_path: str
    format: str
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
        file and key: a missing file, a bearing or mount without a node set, a set the files lack)."""
        h = model.housing
        fe = h.fe
        issues = IssueList(model.path or "<model>")
        files = {}
        for key, name in fe.files.items():
            if not name:
                issues.add(f"housing.fe.{key}", f"format = {fe.format!r} needs this file")
                continue
            try:
                files[key] = referenced_path(model, f"housing.fe.{key}", name)
            except ModelError as exc:
                issues.issues.extend(exc.issues)
        issues.raise_if_any()
        with _model_errors(model.path, _fe_key):
            files = fe_files(fe.format, files)
            in_file = node_sets_in_file(fe.format, files)
        mesh_file = files[FILE_KEYS[fe.format][0]].name
        given = dict(fe.node_sets)
        sets, owners = {}, {}
        available = ", ".join(repr(k) for k in sorted(in_file)) or "none"
        source = mesh_file if fe.format == "abaqus" else files["components"].name
        bearings = [b for b in model.bearings if b.in_housing]
        for kind, name in [("bearing", b.name) for b in bearings] + [("mount", m.name) for m in h.mounts]:
            prefix = "bore" if kind == "bearing" else "mount"
            nset = given.get(name)
            if nset is None:
                issues.add(
                    "housing.fe.node_sets",
                    f'{kind} {name!r} has no node set; give {name} = "<set>", the node sets of {source}: {available}',
                )
            elif nset not in in_file:
                issues.add(
                    f"housing.fe.node_sets.{name}", f"node set {nset!r} is not in {source}; its node sets: {available}"
                )
            elif len(in_file[nset]) == 0:
                issues.add(f"housing.fe.node_sets.{name}", f"node set {nset!r} of {source} has no nodes")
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
            fe.format,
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
            "reader": self.format,
        }

    def load(self) -> FEModel:
        """Read, convert to SI, place in the flex frame and check each node set against its interface
        centre (``ModelError`` for a centroid farther than ``position_tolerance``)."""
        try:
            with _model_errors(self.model_path, _fe_key):
                fe = import_fe(self.format, self.files, list(self.sets.values()), length_unit=self.length_unit)
        except ModelError:  # a flex InputError, already named by its key
            raise
        except (OSError, ValueError, RuntimeError) as exc:
            # the files are read together; the message names the one at fault but never quotes it
            names = ", ".join(p.name for p in self.files.values())
            reason = exc.strerror if isinstance(exc, OSError) else "not in the expected format"
            raise ModelError(
                self.model_path or "<model>",
                [Issue("housing.fe", f"the FE housing ({names}) cannot be imported: {reason}")],
            ) from exc
        fe.node_sets = {k: fe.node_sets[v] for k, v in self.sets.items()}
        transform(fe, self.rotation, -self.centre)
        issues = IssueList(self.model_path or "<model>")
        pos = fe.positions
        mesh_file = self.files[FILE_KEYS[self.format][0]].name
        for itf in self.interfaces:
            c = pos[fe.node_sets[itf.name]].mean(axis=0)
            d = float(np.linalg.norm(c - np.asarray(itf.centre)))
            if d > self.tolerance:
                where = "bearing centre" if itf.name.startswith("bore_") else "mount position"
                issues.add(
                    self.owners[itf.name],
                    f"the centroid of node set {self.sets[itf.name]!r} of "
                    f"{mesh_file} lies {d:.4g} m from its {where} (allowed: housing.fe."
                    f"position_tolerance = {self.tolerance:g} m); centroid "
                    f"{(self.rotation.T @ (c + self.centre)).round(6).tolist()} m, {where} "
                    f"{(self.rotation.T @ (np.asarray(itf.centre) + self.centre)).round(6).tolist()} m "
                    "(gearbox frame); check the node set and housing.fe.length_unit",
                )
        issues.raise_if_any()
        fe.points = snap_points(fe, self.points)
        return fe


def housing_interface_kinds(model: GearboxModel, geom: HousingGeometry | SplitShellGeometry) -> dict[str, str]:
    """Coupling kind (RBE2/RBE3) of every interface of a box or shell housing: ``housing.interfaces`` per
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
class HousingSource:
    """What the model's flexible housing is meshed or read from (flex frame), before its reduction.

    Attributes
    ----------
    geometry : HousingGeometry ('box'), SplitShellGeometry ('shell'), StepHousing ('step') or FEHousing ('fe')
    centre : (3,) body-frame origin in the simulation frame, m
    interfaces : the interfaces of the reduction with their coupling kinds (bores, then mounts)
    model : the model (its file is named in errors)
    """

    geometry: HousingGeometry | SplitShellGeometry | StepHousing | FEHousing
    centre: np.ndarray
    interfaces: tuple[Interface, ...]
    model: GearboxModel

    @property
    def kinds(self) -> dict[str, str]:
        return {i.name: i.kind for i in self.interfaces}

    @property
    def remeshable(self) -> bool:
        """False for an imported FE model, whose mesh is the file's."""
        return not isinstance(self.geometry, FEHousing)

    def load(self) -> FEModel:
        """The full FE model as the reduction sees it (meshed or read)."""
        g = self.geometry
        if isinstance(g, HousingGeometry):
            return mesh_housing(g)
        if isinstance(g, SplitShellGeometry):
            with _model_errors(self.model.path, partial(_shell_key, self.model)):
                return mesh_split_shell(g).model
        if isinstance(g, StepHousing):
            with _model_errors(self.model.path, _step_key):
                return g.load()
        return g.load()

    def reduce(
        self, n_modes: int | None, f_cutoff: float | None, model: FEModel | None = None
    ) -> tuple[ReducedBody, bool]:
        """Reduced body (from the on-disk cache when there) and whether it was a cache hit; ``model``: the FE
        model of :meth:`load` when already at hand (reduced on a cache miss instead of meshing or reading again)."""
        g, kinds = self.geometry, self.kinds
        if isinstance(g, HousingGeometry):
            return reduce_housing(g, n_modes=n_modes, f_cutoff=f_cutoff, kinds=kinds, model=model)
        if isinstance(g, SplitShellGeometry):
            with _model_errors(self.model.path, partial(_shell_key, self.model)):
                return reduce_shell(g, n_modes=n_modes, f_cutoff=f_cutoff, kinds=kinds, model=model)
        if isinstance(g, StepHousing):
            with _model_errors(self.model.path, _step_key):
                return reduce_step(g, n_modes=n_modes, f_cutoff=f_cutoff, kinds=kinds, model=model)
        load = g.load if model is None else lambda: model
        files = list(g.files.values())
        return reduce_imported(load, files, self.interfaces, n_modes=n_modes, f_cutoff=f_cutoff, settings=g.settings)

    @property
    def element_size(self) -> float:
        """Element size of the mesh, m (of a STEP housing: as the file's solid sets it)."""
        g = self.geometry
        if isinstance(g, FEHousing):
            raise ValueError("an imported FE housing keeps the mesh of its files")
        if isinstance(g, StepHousing):
            with _model_errors(self.model.path, _step_key):
                return g.inspect().element_size
        return g.element_size

    def resized(self, factor: float) -> "HousingSource":
        """The same housing meshed with ``factor`` x the element size (a convergence check)."""
        g = self.geometry
        if isinstance(g, StepHousing):
            h = self.element_size * factor
            return replace(
                self, geometry=replace(g, element_size=h, bore_element_size=min(h, g.inspect().bore_element_size))
            )
        if isinstance(g, FEHousing):
            raise ValueError("an imported FE housing keeps the mesh of its files")
        return replace(self, geometry=replace(g, max_element_size=g.element_size * factor))


def housing_source(model: GearboxModel, frame: Frame) -> HousingSource:
    """The :class:`HousingSource` of the model's flexible housing (``ModelError``/``ValueError`` for bad input)."""
    h = model.housing
    if h.kind == "fe":
        imp = FEHousing.of(model, frame)
        return HousingSource(imp, imp.centre, tuple(imp.interfaces), model)
    if h.kind == "step":
        step, centre = step_housing(model, frame)
        kinds = {i.name: h.interface_kind(i.name.split("_", 1)[1]) for i in step.interfaces()}
        return HousingSource(step, centre, tuple(step.interfaces(h.interface, kinds)), model)
    if h.kind == "box":
        geom, centre = housing_geometry(model, frame)
        itfs = housing_interfaces(geom, h.interface, housing_interface_kinds(model, geom))
    elif h.kind == "shell":
        geom, centre = shell_geometry(model, frame)
        itfs = geom.interfaces(h.interface, housing_interface_kinds(model, geom))
    else:
        raise ValueError(f"housing.kind = {h.kind!r} is not a flexible housing")
    return HousingSource(geom, centre, tuple(itfs), model)


def reduced_housing(
    model: GearboxModel, frame: Frame
) -> tuple[HousingGeometry | SplitShellGeometry | StepHousing | None, np.ndarray, ReducedBody, bool]:
    """Geometry (None for ``kind = 'fe'``), body-frame origin (simulation frame), reduced body (from the
    on-disk cache when there) and whether it was a cache hit, for the model's flexible housing."""
    h = model.housing
    src = housing_source(model, frame)
    body, hit = src.reduce(None if h.cutoff_frequency > 0 else h.modes, h.cutoff_frequency or None)
    missing = [n for n in housing_interface_names(model) if n not in body.interfaces]
    if missing:
        raise ValueError(f"housing reduction lost the interfaces {missing} (a face without mesh nodes)")
    geometry = None if isinstance(src.geometry, FEHousing) else src.geometry
    return geometry, src.centre, body, hit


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


def pressure_faces(housing: HousingPart, frame: Frame, model: GearboxModel, load) -> tuple[np.ndarray, np.ndarray]:
    """The outer-skin faces a :class:`~mbs_gearbox.model.gearbox.MaxwellPressure` loads and the force of each
    per unit pressure amplitude [N/Pa, simulation axes]: ``cos(m (theta - theta_0)) A n_in`` (see the key), on
    the radial surface (faces whose normal is less than 45 deg from the plane across the shaft axis).

    Raises
    ------
    ValueError
        No face centroid lies in the region (names the key and the region).
    """
    body = housing.body
    faces = np.asarray(body.surface_trigs, int)
    normals, areas = body.surface_normals_areas()
    centroids = frame.to_gearbox(body.positions[faces].mean(axis=1) + housing.centre)
    lo, hi = np.asarray(load.region_min), np.asarray(load.region_max)
    shaft = model.shaft(load.shaft)
    a = np.asarray(shaft.direction, float) / np.linalg.norm(shaft.direction)
    # the radial surface only: faces whose normal is closer to the radial plane than to the axis
    radial = np.abs(frame.to_gearbox(normals) @ a) < math.sqrt(0.5)
    sel = np.flatnonzero(np.all((centroids >= lo) & (centroids <= hi), axis=1) & radial)
    if sel.size == 0:
        raise ValueError(
            f"excitations.maxwell_pressure {load.name!r}: no outer-skin face of the housing with a radial normal "
            f"has its centroid in region_min {lo.tolist()} .. region_max {hi.tolist()} m (gearbox frame)"
        )
    e1 = np.asarray(load.reference_direction, float)
    e1 = e1 - (e1 @ a) * a
    e1 /= np.linalg.norm(e1)
    r = centroids[sel] - np.asarray(shaft.position, float)
    theta = np.arctan2(r @ np.cross(a, e1), r @ e1)
    w = np.cos(load.circumferential_order * (theta - math.radians(load.angle_deg)))
    return sel, -(w * areas[sel])[:, None] * normals[sel]


def pressure_load(housing: HousingPart, frame: Frame, model: GearboxModel, load) -> np.ndarray:
    """Generalised force per unit pressure amplitude of a Maxwell pressure load [N/Pa] on the housing
    coordinates ``[frame translation, frame rotation, modal]`` of
    :func:`mbs_gearbox.flex.checks.reduced_system` (simulation axes about the body origin): each face's force
    (:func:`pressure_faces`) shared equally by its three corner nodes (the consistent load of a constant
    traction on a linear triangle), ``sum_nodes B_node^T f_node``. Entries 0-2 are the resultant force."""
    body = housing.body
    sel, f = pressure_faces(housing, frame, model, load)
    nodal = np.zeros((len(body.positions), 3))
    for j in range(3):
        np.add.at(nodal, np.asarray(body.surface_trigs, int)[sel, j], f / 3.0)
    return np.concatenate(
        (nodal.sum(axis=0), np.cross(body.positions, nodal).sum(axis=0), body.modes.T @ nodal.ravel())
    )
