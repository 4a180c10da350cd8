"""Housing from a STEP file (``housing.kind = 'step'``): read, find the bearing bores, mesh, select mounts.

Reading: Netgen's OCC kernel reads the file and converts it to millimetres from the length unit the
file declares. ``length_unit`` (m per file unit) says what the user takes the file's numbers to be;
by default the declared unit. A file written in other units than declared (or read with a wrong
``length_unit``) puts every bore away from its shaft, which the bore search reports with the distances.

Bores: every face of the solid is classified on a first surface mesh (whose nodes lie on the CAD
surface): a face is a cylinder if a least-squares cylinder fits its nodes to 1e-4 of the radius,
concave (a hole: the outward normals point to the axis) or convex (a boss). A bearing's bore is the
set of concave cylinders coaxial with its shaft (axis angle <= ``angle_tolerance_deg``, axis within
``tolerance`` of the bearing centre) whose axial extent holds the bearing's station (within
``tolerance``) and, if given, of the bearing's outer diameter (within ``tolerance``). Faces of one
cylinder (a bore split at a seam or a parting plane) count as one candidate; no candidate or two
different cylinders are an :class:`~mbs_gearbox.flex.errors.InputError` with the distances.

Mesh: quadratic tetrahedra (``mesh_order = 2``) of a size from the model: 6 elements per plate bending
wavelength at ``f_max`` of the mean wall thickness 2 V / A (volume V, surface area A: a thin-walled
solid has both sides of each wall in A), clipped to [thickness, smallest outer size / 4], as the
built-in box; finer on the bore faces (``bore_element_size``, default 12 elements round the bore).

Mounts and measurement points: :class:`~mbs_gearbox.flex.selection.FaceSelector` (CAD face names or
face indices, a disc on a plane, or a ball). The radiating surface is the outer skin
(:func:`~mbs_gearbox.flex.mesh.skin`), as for an imported FE model.

Example
-------
>>> from mbs_gearbox.flex.step import declared_length_unit, step_unit_factor
>>> step_unit_factor("SI_UNIT(.MILLI.,.METRE.)"), step_unit_factor("CONVERSION_BASED_UNIT('INCH',#5)")
(0.001, 0.0254)
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from .errors import InputError
from .geometry import DEFAULT_F_MAX, Material, MeasurementPoint, element_size_for_wavelength, plate_bending_wavelength
from .hcb import Interface
from .mesh import FEModel, _abaqus_tets, ngsolve_fem, require_files, skin, snap_points, transform
from .selection import FaceSelector, select_nodes

_SI_PREFIX = {"$": 1.0, "KILO": 1e3, "DECI": 0.1, "CENTI": 1e-2, "MILLI": 1e-3, "MICRO": 1e-6, "NANO": 1e-9}
_NAMED_UNITS = {"INCH": 0.0254, "FOOT": 0.3048, "MILLIMETRE": 1e-3, "METRE": 1.0, "CENTIMETRE": 1e-2}
#: OCC's internal length unit after reading a STEP file, m
OCC_UNIT = 1e-3
#: largest distance of a face's nodes from its fitted cylinder, relative to the radius, for a cylinder
CYLINDER_FIT = 1e-4
#: elements round a bore for the default bore element size
ELEMENTS_PER_BORE = 12
#: element size of the face classification mesh, at least this fraction of the solid's smallest size
MESH_CLASSIFY_FRACTION = 0.1
#: largest mesh :meth:`StepHousing.load` makes (a guard against a wrong length unit or element size)
MAX_ELEMENTS = 2_000_000


def step_unit_factor(entity: str) -> float | None:
    """Metres per unit of a STEP length-unit entity text (``SI_UNIT(prefix,.METRE.)`` or
    ``CONVERSION_BASED_UNIT('INCH',...)``), None if it names no known length unit."""
    si = re.search(r"SI_UNIT\s*\(\s*(\.(\w+)\.|\$)\s*,\s*\.METRE\.\s*\)", entity, re.IGNORECASE)
    if si:
        return _SI_PREFIX.get((si.group(2) or "$").upper())
    conv = re.search(r"CONVERSION_BASED_UNIT\s*\(\s*'([^']+)'", entity, re.IGNORECASE)
    return _NAMED_UNITS.get(conv.group(1).upper()) if conv else None


def declared_length_unit(path: str | Path) -> float | None:
    """Metres per length unit declared in a STEP file (its ``LENGTH_UNIT`` entity), None if none."""
    text = Path(path).read_text(errors="replace")
    for m in re.finditer(r"\(([^;]*?LENGTH_UNIT\s*\(\s*\)[^;]*)\)\s*;", text):
        f = step_unit_factor(m.group(1))
        if f is not None:
            return f
    return None


def extent(shape) -> np.ndarray:
    """Size of the bounding box of an OCC shape along x, y, z."""
    lo, hi = shape.bounding_box
    return np.array([hi.x - lo.x, hi.y - lo.y, hi.z - lo.z])


def write_step(shape, path: str | Path) -> Path:
    """Write a Netgen OCC shape given in metres as a STEP file in millimetres (as the file declares)."""
    import netgen.occ as occ

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    shape.Scale(occ.Pnt(0, 0, 0), 1.0 / OCC_UNIT).WriteStep(str(path))
    return path


@dataclass(frozen=True)
class BoreSpec:
    """What the model knows of a bearing seat in the housing.

    Parameters
    ----------
    name : str
        Bearing name; the interface is ``bore_<name>``.
    centre : (3,) bearing centre at its axial station, m (housing frame = the STEP frame in m)
    axis : (3,) unit vector of the shaft axis
    diameter : float, optional
        Bearing outer diameter, m: the bore must match it within the tolerance.
    """

    name: str
    centre: tuple[float, float, float]
    axis: tuple[float, float, float]
    diameter: float | None = None

    def __post_init__(self) -> None:
        c, a = np.asarray(self.centre, float), np.asarray(self.axis, float)
        if c.shape != (3,) or not np.all(np.isfinite(c)):
            raise InputError(f"bores.{self.name}.centre", f"must be 3 finite numbers in m, got {self.centre!r}")
        if a.shape != (3,) or abs(np.linalg.norm(a) - 1.0) > 1e-6:
            raise InputError(f"bores.{self.name}.axis", f"must be a unit vector, got {self.axis!r}")
        if self.diameter is not None and not self.diameter > 0:
            raise InputError(f"bores.{self.name}.diameter", f"must be > 0 m, got {self.diameter!r}")
        object.__setattr__(self, "centre", tuple(float(v) for v in c))
        object.__setattr__(self, "axis", tuple(float(v) for v in a))

    @property
    def face_name(self) -> str:
        return f"bore_{self.name}"


@dataclass(frozen=True)
class FaceGeometry:
    """A face of the solid as seen on its surface mesh (m); the cylinder fields are None for other faces."""

    index: int
    cad_name: str
    area: float
    centroid: np.ndarray
    axis_point: np.ndarray | None = None
    axis: np.ndarray | None = None
    radius: float | None = None
    extent: tuple[float, float] | None = None  # axial range of the face about axis_point
    concave: bool | None = None

    @property
    def cylinder(self) -> bool:
        return self.radius is not None


@dataclass(frozen=True)
class BoreMatch:
    """The faces taken for one bore and how well they fit (m)."""

    name: str
    faces: tuple[int, ...]
    cad_names: tuple[str, ...]
    radius: float
    axis_distance: float  # bearing centre from the face axis
    angle_deg: float  # between face axis and shaft axis
    station_offset: float  # bearing centre beyond the faces' axial extent (0: inside)
    extent: tuple[float, float]  # axial range of the faces about the bearing centre


@dataclass
class StepReport:
    """What the STEP import found: units, mesh sizes, the faces and the bores."""

    file: str
    declared_unit: float | None
    length_unit: float
    wall_thickness: float
    element_size: float
    bore_element_size: float
    faces: list[FaceGeometry]
    bores: list[BoreMatch] = field(default_factory=list)

    def text(self) -> str:
        unit = f"{self.declared_unit:g} m" if self.declared_unit else "none (OCC assumes mm)"
        cyl = sum(f.cylinder for f in self.faces)
        lines = [
            f"{Path(self.file).name}: declared length unit {unit}, read with {self.length_unit:g} m per unit; "
            f"{len(self.faces)} faces ({cyl} cylinders); mean wall {self.wall_thickness * 1e3:.2f} mm; "
            f"elements {self.element_size * 1e3:.1f} mm, at the bores {self.bore_element_size * 1e3:.1f} mm",
        ]
        for b in self.bores:
            names = ", ".join(f"{i} {n!r}" if n else str(i) for i, n in zip(b.faces, b.cad_names))
            lines.append(
                f"  bore {b.name}: faces [{names}], diameter {2e3 * b.radius:.3f} mm, axis "
                f"{b.axis_distance * 1e3:.3f} mm from the bearing centre at {b.angle_deg:.3f} deg, axial extent "
                f"[{b.extent[0] * 1e3:.2f}, {b.extent[1] * 1e3:.2f}] mm about it"
            )
        return "\n".join(lines)


def _fit_cylinder(p: np.ndarray, normals: np.ndarray, areas: np.ndarray) -> tuple | None:
    """(axis point, unit axis, radius, max residual) of the cylinder through points ``p`` whose
    triangle normals span a plane, or None when the normals do not (planes, narrow strips)."""
    from scipy.optimize import least_squares

    s = np.einsum("t,ti,tj->ij", areas, normals, normals) / areas.sum()
    w, v = np.linalg.eigh(s)
    if w[1] < 5e-3 or w[0] > 0.05:  # normals spread over < ~30 deg, or not perpendicular to one axis
        return None
    a0 = v[:, 0]
    e1, e2 = v[:, 1], v[:, 2]
    q = np.c_[p @ e1, p @ e2]
    # circle x^2 + y^2 + D x + E y + F = 0 (Kasa), the starting guess
    sol = np.linalg.lstsq(np.c_[q, np.ones(len(q))], -(q**2).sum(1), rcond=None)[0]
    c2 = -0.5 * sol[:2]
    r0 = math.sqrt(max(c2 @ c2 - sol[2], 1e-30))
    c0 = c2[0] * e1 + c2[1] * e2

    def resid(x: np.ndarray) -> np.ndarray:
        axis = a0 + x[0] * e1 + x[1] * e2
        axis = axis / np.linalg.norm(axis)
        c = c0 + x[2] * e1 + x[3] * e2
        return np.linalg.norm(np.cross(p - c, axis), axis=1) - x[4]

    fit = least_squares(resid, np.array([0.0, 0.0, 0.0, 0.0, r0]), x_scale=np.array([1, 1, r0, r0, r0]))
    x = fit.x
    axis = a0 + x[0] * e1 + x[1] * e2
    axis /= np.linalg.norm(axis)
    return c0 + x[2] * e1 + x[3] * e2, axis, float(x[4]), float(np.abs(resid(x)).max())


def face_geometry(ngmesh, cad_names: Sequence[str]) -> list[FaceGeometry]:
    """Classify every face of a Netgen mesh whose face descriptors are named ``f<index>``."""
    pos = np.array(ngmesh.Coordinates(), dtype=float)  # a copy: Coordinates() is a view of the mesh
    el = ngmesh.Elements2D().NumPy()
    nodes = np.asarray(el["nodes"])[:, :3] - 1
    out = []
    n_fd = ngmesh.GetNFaceDescriptors()
    flip = {i: ngmesh.FaceDescriptor(i).domin == 0 for i in range(1, n_fd + 1)}
    face_of = {i: int(ngmesh.FaceDescriptor(i).bcname[1:]) for i in range(1, n_fd + 1)}
    index = np.asarray(el["index"])
    scale = float(np.ptp(pos, axis=0).max())
    for fd in range(1, n_fd + 1):
        tri = nodes[index == fd]
        if not len(tri):
            continue
        if flip[fd]:
            tri = tri[:, [0, 2, 1]]
        a, b, c = pos[tri[:, 0]], pos[tri[:, 1]], pos[tri[:, 2]]
        cr = np.cross(b - a, c - a)
        area = 0.5 * np.linalg.norm(cr, axis=1)
        normals = cr / (2 * area[:, None])
        centroid = (area[:, None] * (a + b + c) / 3).sum(0) / area.sum()
        f = face_of[fd]
        info = dict(index=f, cad_name=cad_names[f], area=float(area.sum()), centroid=centroid)
        p = pos[np.unique(tri)]
        fit = _fit_cylinder(p, normals, area) if len(p) >= 6 else None
        if fit is not None and fit[3] <= CYLINDER_FIT * fit[2] + 1e-9 * scale:
            c0, axis, r, _ = fit
            c0 = c0 + ((centroid - c0) @ axis) * axis  # axis point level with the face centroid
            s = (p - c0) @ axis
            radial = (a + b + c) / 3 - c0
            radial -= np.outer(radial @ axis, axis)
            inward = float(np.einsum("ti,ti->t", normals, radial) @ area) < 0
            info.update(axis_point=c0, axis=axis, radius=r, extent=(float(s.min()), float(s.max())), concave=inward)
        out.append(FaceGeometry(**info))
    return out


def _bore_fit(face: FaceGeometry, bore: BoreSpec) -> tuple[float, float, float, tuple[float, float]]:
    """(axis distance, angle deg, station offset, extent about the centre) of a cylinder face vs a bearing."""
    c, a = np.asarray(bore.centre), np.asarray(bore.axis)
    d = c - face.axis_point
    along = d @ face.axis
    axis_distance = float(np.linalg.norm(d - along * face.axis))
    angle = math.degrees(math.acos(min(1.0, abs(float(face.axis @ a)))))
    sign = 1.0 if face.axis @ a >= 0 else -1.0  # extent along the shaft axis, whatever the fit's sign
    lo, hi = sorted(sign * (e - along) for e in face.extent)
    return axis_distance, angle, float(max(lo, -hi, 0.0)), (float(lo), float(hi))


def match_bores(
    faces: Sequence[FaceGeometry],
    bores: Sequence[BoreSpec],
    tolerance: float,
    angle_tolerance_deg: float = 1.0,
    unit_hint: str = "",
) -> list[BoreMatch]:
    """The faces of each bore (see the module doc); InputError ``bores.<name>`` if none or ambiguous."""
    holes = [f for f in faces if f.cylinder and f.concave]
    out, owner = [], {}
    for bore in bores:
        cand = []
        for f in holes:
            dist, ang, off, ext = _bore_fit(f, bore)
            size_ok = bore.diameter is None or abs(2 * f.radius - bore.diameter) <= tolerance
            if dist <= tolerance and ang <= angle_tolerance_deg and off <= tolerance and size_ok:
                cand.append((f, dist, ang, off, ext))
        groups: list[list] = []  # faces of one cylinder: the same radius and axis to the fit's precision
        for item in cand:
            for g in groups:
                f0, f1 = g[0][0], item[0]
                same = CYLINDER_FIT * f0.radius
                d = f1.axis_point - f0.axis_point
                off_axis = np.linalg.norm(d - (d @ f0.axis) * f0.axis)
                if abs(f1.radius - f0.radius) <= same and off_axis <= same:
                    g.append(item)
                    break
            else:
                groups.append([item])

        def describe(f: FaceGeometry) -> str:
            dist, ang, off, _ = _bore_fit(f, bore)
            name = f" {f.cad_name!r}" if f.cad_name else ""
            return (
                f"face {f.index}{name}: diameter {2 * f.radius:.6g} m, axis {dist:.4g} m from the bearing centre "
                f"at {ang:.3g} deg, bearing station {off:.4g} m beyond its axial extent"
            )

        where = f"bores.{bore.name}"
        want = f" of diameter {bore.diameter:g} m" if bore.diameter else ""
        if not groups:
            near = sorted(holes, key=lambda f: sum(_bore_fit(f, bore)[::2]))[:3]
            listing = "; ".join(describe(f) for f in near) or "the solid has no cylindrical hole"
            raise InputError(
                where,
                f"no cylindrical bore{want} coaxial with the shaft (axis {list(bore.axis)}) at the bearing centre "
                f"{list(bore.centre)} m within tolerance {tolerance:g} m; nearest holes: {listing}{unit_hint}",
            )
        if len(groups) > 1:
            listing = "; ".join(describe(g[0][0]) for g in groups)
            raise InputError(
                where,
                f"{len(groups)} candidate bores within tolerance {tolerance:g} m: {listing}; give the bearing "
                "outer diameter or a smaller tolerance",
            )
        g = groups[0]
        ids = tuple(item[0].index for item in g)
        for i in ids:
            if i in owner:
                raise InputError(where, f"face {i} is also the bore of bearing {owner[i]!r}")
            owner[i] = bore.name
        lo = min(item[4][0] for item in g)
        hi = max(item[4][1] for item in g)
        out.append(
            BoreMatch(
                bore.name,
                ids,
                tuple(item[0].cad_name for item in g),
                float(np.mean([item[0].radius for item in g])),
                max(item[1] for item in g),
                max(item[2] for item in g),
                float(max(lo, -hi, 0.0)),
                (lo, hi),
            )
        )
    return out


@dataclass(frozen=True)
class StepHousing:
    """A housing from a STEP file, with everything its reduced body depends on (plain values, SI).

    Parameters
    ----------
    file : path of the STEP file
    material : Material
    bores : BoreSpec per bearing seated in the housing
    mounts : FaceSelector per mount (interface ``mount_<name>``)
    points : MeasurementPoint (position, snapped to the outer skin) or FaceSelector (the outer-skin node
        nearest the centroid of its nodes) per measurement point
    length_unit : float, optional
        Metres per unit of the file's numbers; default the unit the file declares.
    tolerance : float
        Distance tolerance of the bore search, m (> 0).
    plane_tolerance : float
        Distance from a selector's plane within which a surface node lies on it, m (> 0); small, so that
        the side walls of a pad stay out of its contact face.
    angle_tolerance_deg : float
        Largest angle between a bore axis and its shaft axis, degrees.
    element_size, bore_element_size : float, optional
        m; default from the mean wall thickness and ``f_max`` / 12 elements round each bore.
    f_max : float
        Highest frequency of interest for the default element size, Hz.
    mesh_order : 1 or 2 (default 2, quadratic tetrahedra)
    rotation, translation : placement of the file in the housing frame, x = R x_file + t (m), optional
        Bores, mounts and points are given in the housing frame; the FE model is placed there (M and K
        turned exactly, :func:`~mbs_gearbox.flex.mesh.transform`).
    """

    file: str
    material: Material
    bores: tuple[BoreSpec, ...]
    mounts: tuple[FaceSelector, ...] = ()
    points: tuple[MeasurementPoint | FaceSelector, ...] = ()
    length_unit: float | None = None
    tolerance: float = 0.005
    plane_tolerance: float = 1e-4
    angle_tolerance_deg: float = 1.0
    element_size: float | None = None
    bore_element_size: float | None = None
    f_max: float = DEFAULT_F_MAX
    mesh_order: int = 2
    rotation: tuple[tuple[float, float, float], ...] | None = None
    translation: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "file", str(self.file))
        r = np.eye(3) if self.rotation is None else np.asarray(self.rotation, float)
        if r.shape != (3, 3) or not np.allclose(r @ r.T, np.eye(3), atol=1e-12) or np.linalg.det(r) < 0:
            raise InputError("rotation", "must be a proper 3 x 3 rotation matrix (R R^T = I, det R = +1)")
        t = np.asarray(self.translation, float)
        if t.shape != (3,) or not np.all(np.isfinite(t)):
            raise InputError("translation", f"must be 3 finite numbers in m, got {self.translation!r}")
        object.__setattr__(self, "rotation", None if self.rotation is None else tuple(map(tuple, r.tolist())))
        object.__setattr__(self, "translation", tuple(float(v) for v in t))
        for attr in ("bores", "mounts", "points"):
            object.__setattr__(self, attr, tuple(getattr(self, attr)))
        for key in ("length_unit", "element_size", "bore_element_size"):
            v = getattr(self, key)
            if v is not None and not (float(v) > 0 and math.isfinite(v)):
                raise InputError(key, f"must be a finite length > 0 m, got {v!r}")
        for key in ("tolerance", "plane_tolerance"):
            v = getattr(self, key)
            if not (v > 0 and math.isfinite(v)):
                raise InputError(key, f"must be a finite length > 0 m, got {v!r}")
        if not 0 < self.angle_tolerance_deg < 90:
            raise InputError("angle_tolerance_deg", f"must lie in (0, 90) degrees, got {self.angle_tolerance_deg!r}")
        if self.mesh_order not in (1, 2):
            raise InputError("mesh_order", f"must be 1 or 2, got {self.mesh_order!r}")
        names = [b.face_name for b in self.bores] + [f"mount_{m.name}" for m in self.mounts]
        if len(set(names)) != len(names):
            raise InputError("bores", f"bore and mount names must be unique, got {names}")

    @property
    def placement(self) -> tuple[np.ndarray, np.ndarray]:
        """(R, t): housing-frame position x = R x_file + t of a point of the file (in m)."""
        r = np.eye(3) if self.rotation is None else np.asarray(self.rotation, float)
        return r, np.asarray(self.translation, float)

    # ---- reading -------------------------------------------------------------------------------
    def read(self) -> tuple[object, float | None, float]:
        """(solid in m, declared unit, length unit used); InputError ``file`` if it does not open or is
        not one solid."""
        import netgen.occ as occ
        from netgen.libngpy._meshing import NgException

        require_files({"file": Path(self.file)})
        try:
            shape = occ.OCCGeometry(self.file).shape
        except NgException as err:
            raise InputError("file", f"does not open as a STEP file ({err})", self.file) from err
        n_solids = len(shape.solids)
        if n_solids != 1:
            what = "no solid" if n_solids == 0 else f"{n_solids} solids"
            raise InputError(
                "file",
                f"holds {what} ({len(shape.shells)} shells, {len(shape.faces)} faces); a housing must be one closed "
                "solid (sew open surfaces into a solid, unite the parts of an assembly)",
                self.file,
            )
        declared = declared_length_unit(self.file)
        unit = self.length_unit if self.length_unit is not None else (declared or OCC_UNIT)
        # OCC returns millimetres converted from the declared unit: back to file numbers, then x unit
        scale = OCC_UNIT * unit / (declared or OCC_UNIT)
        return shape.solids[0].Scale(occ.Pnt(0, 0, 0), scale), declared, unit

    def _sizes(self, solid) -> tuple[float, float]:
        """(mean wall thickness 2 V / A, element size) of the solid."""
        area = sum(f.mass for f in solid.faces)
        t = 2.0 * solid.mass / area
        if self.element_size is not None:
            return t, float(self.element_size)
        lam = plate_bending_wavelength(self.material, t, self.f_max)
        return t, element_size_for_wavelength(lam, t, 0.25 * float(np.min(extent(solid))))

    def _prepare(self):
        """Read, name the faces by index, classify them on a surface mesh and match the bores."""
        import netgen.occ as occ
        from netgen.libngpy._meshing import NgException
        from netgen.meshing import MeshingStep

        solid, declared, unit = self.read()
        cad = [f.name or "" for f in solid.faces]
        for i, f in enumerate(solid.faces):
            f.name = f"f{i}"
        t, h = self._sizes(solid)
        # the faces are classified on a coarse surface mesh (its nodes lie on the CAD surfaces whatever its
        # size; Netgen refines curved faces by their curvature), which stays small in wrong units too
        coarse = max(h, MESH_CLASSIFY_FRACTION * float(np.min(extent(solid))))
        hint = (
            f" (file {Path(self.file).name} declares "
            + (f"{declared:g} m" if declared else "no length unit")
            + f" per unit, read with length_unit = {unit:g} m: check length_unit)"
        )
        try:
            surface = occ.OCCGeometry(solid).GenerateMesh(maxh=coarse, perfstepsend=MeshingStep.MESHSURFACE)
        except NgException as err:
            size = " x ".join(f"{v:.3g}" for v in extent(solid))
            raise InputError("file", f"the solid ({size} m) could not be meshed: {err}{hint}", self.file) from err
        faces = face_geometry(surface, cad)
        rotation, translation = self.placement
        in_file = [  # the bearings in the file's frame: x_file = R^T (x - t)
            BoreSpec(b.name, rotation.T @ (np.asarray(b.centre) - translation), rotation.T @ b.axis, b.diameter)
            for b in self.bores
        ]
        bores = match_bores(faces, in_file, self.tolerance, self.angle_tolerance_deg, hint)
        radii = [b.radius for b in bores]
        hb = self.bore_element_size or min([h] + [2 * math.pi * r / ELEMENTS_PER_BORE for r in radii])
        report = StepReport(self.file, declared, unit, t, h, min(hb, h), faces, bores)
        return solid, cad, report

    def inspect(self) -> StepReport:
        """Read the file and find the bores without meshing the volume (cheap: the report on a cache hit)."""
        return self._prepare()[2]

    def load(self) -> FEModel:
        """Mesh the solid and build the :class:`FEModel` with node sets ``bore_<name>``, ``mount_<name>``."""
        import netgen.occ as occ
        import ngsolve as ngs

        solid, cad, report = self._prepare()
        estimate = solid.mass / (report.element_size**3 / 8.5)  # regular tetrahedra of edge h fill h^3 / 8.5
        if estimate > MAX_ELEMENTS:
            raise InputError(
                "element_size",
                f"{report.element_size:g} m gives ~{estimate:.2g} elements on a solid of {solid.mass:.3g} m^3 "
                f"(more than {MAX_ELEMENTS:.0e}): check element_size and length_unit ({report.length_unit:g} m)",
            )
        for b in report.bores:
            for i in b.faces:
                solid.faces[i].maxh = report.bore_element_size
        mesh = ngs.Mesh(occ.OCCGeometry(solid).GenerateMesh(maxh=report.element_size))
        m = self.material
        fem = ngsolve_fem(mesh, m, self.mesh_order)[0]
        ngmesh = mesh.ngmesh
        model = FEModel(fem, m, {}, np.zeros((0, 3), int), mesh_order=self.mesh_order)
        rotation, translation = self.placement
        if not (np.array_equal(rotation, np.eye(3)) and not np.any(translation)):
            transform(model, rotation, translation)  # into the housing frame: nodes, M and K
        pos = model.positions
        el = ngmesh.Elements2D().NumPy()
        pts = np.asarray(el["nodes"])[:, : 3 * self.mesh_order] - 1
        face_of = np.array([int(ngmesh.FaceDescriptor(int(i)).bcname[1:]) for i in el["index"]])
        face_nodes = {int(f): np.unique(pts[face_of == f]) for f in np.unique(face_of)}
        boundary = np.unique(pts)
        sets = {b.name: np.unique(np.concatenate([face_nodes[i] for i in b.faces])) for b in report.bores}
        sets = {f"bore_{k}": v for k, v in sets.items()}
        for sel in self.mounts:
            sets[f"mount_{sel.name}"] = select_nodes(
                sel, pos, boundary, face_nodes, cad, self.plane_tolerance, "mounts"
            )
        model.elements = _abaqus_tets(ngmesh, pos)
        model.node_sets = sets
        model.radiating_trigs = skin(pos, model.elements)[1]
        where = {}
        for p in self.points:
            if isinstance(p, FaceSelector):
                nodes = select_nodes(p, pos, boundary, face_nodes, cad, self.plane_tolerance, "points")
                where[p.name] = tuple(pos[nodes].mean(axis=0))
            else:
                where[p.name] = p.position
        model.points = snap_points(model, where)
        return model

    # ---- reduction inputs ----------------------------------------------------------------------
    def interfaces(self, kind: str = "RBE2", kinds: Mapping[str, str] | None = None) -> list[Interface]:
        """Bores (centred on the bearing centres; the first carries the floating frame), then mounts
        (centred on the selector's point, or the area centroid of a face selection)."""
        kinds = dict(kinds or {})
        return [Interface(b.face_name, kinds.get(b.face_name, kind), b.centre) for b in self.bores] + [
            Interface(f"mount_{m.name}", kinds.get(f"mount_{m.name}", kind), m.point) for m in self.mounts
        ]

    @property
    def settings(self) -> dict:
        """Everything besides the file's contents that the reduced body depends on (the cache key)."""
        from dataclasses import asdict

        return {k: v for k, v in asdict(self).items() if k != "file"} | {"reader": "step"}
