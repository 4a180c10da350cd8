"""Solid tetrahedral meshes with named faces (Netgen OCC) and import of external FE models.

The result of every path is an :class:`FEModel`: Exudyn's ``FEMinterface`` (nodes, sparse M, K)
plus named node sets built and checked here. Node sets are NOT taken from Exudyn's
``CreateNGsolveBoundaryNodeSets``: a name without faces silently drops that set and all later
ones there, so the sets are collected from the Netgen surface elements and every requested name
is asserted to exist and to own nodes.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Mapping, Sequence

import numpy as np

from .errors import InputError
from .geometry import AddedMass, HousingGeometry, Material, Mount, ShaftGeometry

RADIATING = "outer"


@dataclass
class FEModel:
    """Full finite-element model of one part.

    Attributes
    ----------
    fem : exudyn.FEM.FEMinterface
        Nodes ('Position'), sparse mass and stiffness matrices (3 DOF per node, xyz interleaved).
    material : Material or None
    node_sets : dict name -> int array
        Interface node sets (boundary faces by name, or imported sets).
    radiating_trigs : (k, 3) int array
        Corner-node triangles of the outer radiating surface, outward ordered.
    points : dict name -> node index
        Measurement points snapped to the nearest radiating-surface node.
    mesh_order : 1 or 2
    elements : (e, 4) or (e, 10) int array or None
        Tetrahedra in Abaqus C3D4/C3D10 node order (positive volume), 0-based; what
        :func:`mbs_gearbox.flex.abaqus.write_abaqus` writes.
    """

    fem: object
    material: Material | None
    node_sets: dict[str, np.ndarray]
    radiating_trigs: np.ndarray
    points: dict[str, int] = field(default_factory=dict)
    mesh_order: int = 1
    elements: np.ndarray | None = None

    @property
    def positions(self) -> np.ndarray:
        return np.asarray(self.fem.GetNodePositionsAsArray())

    @property
    def n_nodes(self) -> int:
        return int(self.positions.shape[0])


def _require_sets(node_sets: Mapping[str, np.ndarray], names: Iterable[str], where: str) -> None:
    for name in names:
        if name not in node_sets:
            raise ValueError(
                f"{where}: requested interface {name!r} has no faces/node set; available: {sorted(node_sets)}"
            )
        if len(node_sets[name]) == 0:
            raise ValueError(f"{where}: interface {name!r} has no nodes")


def _surface_from_ngmesh(ngmesh, order: int) -> tuple[dict[str, set], dict[str, list]]:
    """Nodes per boundary name and corner triangles (outward), boundary faces only."""
    nodes: dict[str, set] = {}
    trigs: dict[str, list] = {}
    for el in ngmesh.Elements2D():
        fd = ngmesh.FaceDescriptor(el.index)
        if fd.domin > 0 and fd.domout > 0:
            continue  # interior face between glued solids
        name = fd.bcname
        pts = [p.nr - 1 for p in el.points]
        nodes.setdefault(name, set()).update(pts)
        if order == 1:
            tri = [[pts[0], pts[1], pts[2]]]
        else:  # netgen order: corners, then mids of 1-2, 2-0, 0-1
            w = pts
            tri = [[w[0], w[5], w[4]], [w[5], w[1], w[3]], [w[5], w[3], w[4]], [w[4], w[3], w[2]]]
        if fd.domin == 0:  # solid on the outside of the element normal: flip to outward
            tri = [[a, c, b] for a, b, c in tri]
        trigs.setdefault(name, []).extend(tri)
    return nodes, trigs


def fe_model_from_occ(
    shape,
    material: Material,
    max_element_size: float,
    interface_names: Sequence[str],
    mesh_order: int = 1,
    radiating_filter=None,
    points: Mapping[str, Sequence[float]] | None = None,
) -> FEModel:
    """Mesh a Netgen OCC shape whose faces are named and build the :class:`FEModel`.

    Parameters
    ----------
    shape : netgen.occ shape
        Faces named; the radiating surface is the faces named ``'outer'``.
    material : Material
    max_element_size : float
        Netgen ``maxh``, m.
    interface_names : sequence of str
        Face names that must exist and own nodes (ValueError otherwise).
    mesh_order : 1 or 2
    radiating_filter : callable((k,3) centroids) -> bool mask, optional
        Keeps only part of the 'outer' triangles (e.g. drop those inside a cavity).
    points : dict name -> position, optional
    """
    import netgen.occ as occ
    import ngsolve as ngs

    if mesh_order not in (1, 2):
        raise ValueError(f"mesh_order must be 1 or 2, got {mesh_order!r}")
    ngmesh = occ.OCCGeometry(shape).GenerateMesh(maxh=float(max_element_size))
    mesh = ngs.Mesh(ngmesh)
    fem = ngsolve_fem(mesh, material, mesh_order)[0]
    nodes, trigs = _surface_from_ngmesh(mesh.ngmesh, mesh_order)
    node_sets = {k: np.array(sorted(v), dtype=int) for k, v in nodes.items()}
    _require_sets(node_sets, interface_names, "fe_model_from_occ")
    rad = np.array(trigs.get(RADIATING, []), dtype=int).reshape(-1, 3)
    pos = np.asarray(fem.GetNodePositionsAsArray())
    if radiating_filter is not None and len(rad):
        rad = rad[radiating_filter(pos[rad].mean(axis=1))]
    model = FEModel(
        fem=fem,
        material=material,
        node_sets={k: node_sets[k] for k in interface_names},
        radiating_trigs=rad,
        mesh_order=mesh_order,
        elements=_abaqus_tets(mesh.ngmesh, pos),
    )
    model.points = snap_points(model, points or {})
    return model


#: Netgen tetrahedron point order (corners, then mids of 01, 02, 03, 12, 13, 23) -> Abaqus C3D10
#: (corners, then mids of 01, 12, 20, 03, 13, 23)
_NETGEN_TO_C3D10 = [0, 1, 2, 3, 4, 7, 5, 6, 8, 9]
#: swapping corners 1 and 2 of a C3D10 (turns the volume sign) and the mid nodes with them
_C3D10_SWAP12 = [0, 2, 1, 3, 6, 5, 4, 7, 9, 8]


def _abaqus_tets(ngmesh, positions: np.ndarray) -> np.ndarray:
    """Netgen volume elements as C3D4/C3D10 connectivity with positive volume (0-based)."""
    el = np.array([[p.nr - 1 for p in e.points] for e in ngmesh.Elements3D()], dtype=int)
    if el.shape[1] == 10:
        el = el[:, _NETGEN_TO_C3D10]
    p = positions
    vol = np.einsum(
        "ij,ij->i", np.cross(p[el[:, 1]] - p[el[:, 0]], p[el[:, 2]] - p[el[:, 0]]), p[el[:, 3]] - p[el[:, 0]]
    )
    swap = _C3D10_SWAP12 if el.shape[1] == 10 else [0, 2, 1, 3]
    el[vol < 0] = el[vol < 0][:, swap]
    return el


def export_checks(
    model: FEModel, length_unit: float, node_sets: Mapping[str, Sequence[int]] | None, where: str
) -> tuple[np.ndarray, dict, float]:
    """(elements, node sets, length unit) of a model to write, checked (ValueError naming ``where``):
    tetrahedra present, length unit > 0, set names without ',', spaces or newlines."""
    if model.elements is None:
        raise ValueError(f"{where}: model has no element connectivity (FEModel.elements is None)")
    length_unit = float(length_unit)
    if not length_unit > 0:
        raise ValueError(f"{where}: length_unit must be > 0 m, got {length_unit!r}")
    el = np.asarray(model.elements, dtype=int)
    if el.ndim != 2 or el.shape[1] not in (4, 10):
        raise ValueError(f"{where}: elements must be (e, 4) or (e, 10) tetrahedra, got shape {el.shape}")
    sets = dict(model.node_sets if node_sets is None else node_sets)
    for k in sets:
        if not k or any(ch in k for ch in ", \n"):
            raise ValueError(f"{where}: node-set name {k!r} must be non-empty without ',', spaces or newlines")
    return el, sets, length_unit


def snap_points(model: FEModel, points: Mapping[str, Sequence[float]]) -> dict[str, int]:
    """Nearest radiating-surface node (all nodes if there is no such surface) per named point.

    A point on the surface lies within one element edge of a corner of its triangle; a point farther from its
    nearest node than the longest edge of the surface triangles (of the elements, without a surface) is not on
    the part, and is refused (``ValueError`` naming the point, the distance and the limit).
    """
    pos = model.positions
    trigs = np.asarray(model.radiating_trigs, int)
    cand = np.unique(trigs) if len(trigs) else np.arange(len(pos))
    cells = trigs if len(trigs) else model.elements[:, :4] if model.elements is not None else None
    limit = None
    if cells is not None and len(cells):
        corners = pos[cells]
        i, j = np.triu_indices(cells.shape[1], 1)
        limit = float(np.linalg.norm(corners[:, i] - corners[:, j], axis=2).max())
    out = {}
    for name, p in points.items():
        d = np.linalg.norm(pos[cand] - np.asarray(p, float), axis=1)
        k = int(np.argmin(d))
        if limit is not None and d[k] > limit:
            raise ValueError(
                f"housing.points: point {name!r} lies {d[k]:.4g} m from the nearest surface node of the housing; "
                f"allowed: {limit:.4g} m (the longest surface element edge): place it on the housing surface"
            )
        out[name] = int(cand[k])
    return out


def mount_pad(mount: Mount, base: np.ndarray, normal: np.ndarray, length: float):
    """OCC pad of a mount from ``base`` along the axis-aligned unit ``normal`` for ``length``: round of
    diameter ``size`` ('bolt') or square of side ``size`` ('foot'); its end face named ``mount_<name>``,
    the rest 'outer'."""
    import netgen.occ as occ

    if mount.kind == "bolt":
        pad = occ.Cylinder(occ.Pnt(*base), occ.gp_Dir(*normal), r=mount.size / 2, h=length)
    else:
        across = (1 - np.abs(normal)) * mount.size / 2
        lo, hi = base - across, base + across + normal * length
        pad = occ.Box(occ.Pnt(*np.minimum(lo, hi)), occ.Pnt(*np.maximum(lo, hi)))
    pad.faces.name = RADIATING
    pad.faces.Max(occ.gp_Vec(*normal)).name = mount.face_name
    return pad


def ngsolve_fem(mesh, material: Material, mesh_order: int):
    """Exudyn ``FEMinterface`` of an NGSolve mesh (nodes, M, K; no node sets) and the NGSolve space."""
    from exudyn.FEM import FEMinterface

    fem = FEMinterface()
    _, _, fes = fem.ImportMeshFromNGsolve(
        mesh,
        density=material.density,
        youngsModulus=material.youngs_modulus,
        poissonsRatio=material.poissons_ratio,
        meshOrder=mesh_order,
        createBoundaryNodeSets=False,
    )
    return fem, fes


def housing_shape(geom: HousingGeometry):
    """Netgen OCC solid of the housing with faces named 'outer', 'inner', 'bore_<n>', 'mount_<n>'."""
    import netgen.occ as occ

    lx, ly, lz = geom.size
    t = geom.wall_thickness
    outer = occ.Box(occ.Pnt(-lx / 2, -ly / 2, -lz / 2), occ.Pnt(lx / 2, ly / 2, lz / 2))
    outer.faces.name = RADIATING
    inner = occ.Box(occ.Pnt(-lx / 2 + t, -ly / 2 + t, -lz / 2 + t), occ.Pnt(lx / 2 - t, ly / 2 - t, lz / 2 - t))
    inner.faces.name = "inner"
    shape = outer - inner
    half = np.array(geom.size) / 2
    for rib in geom.ribs:
        d = np.subtract(rib.end, rib.start)
        wp = occ.WorkPlane(
            occ.Axes(
                p=tuple(np.add(rib.start, -0.5 * t * np.asarray(rib.normal))),
                n=rib.normal,
                h=tuple(d / np.linalg.norm(d)),
            )
        )
        body = (
            wp.MoveTo(0, -rib.thickness / 2)
            .Rectangle(np.linalg.norm(d), rib.thickness)
            .Face()
            .Extrude(rib.height + 0.5 * t)
        )
        body.faces.name = RADIATING
        shape = shape + body
    for m in geom.mounts:
        p = np.asarray(m.position)
        axis = int(np.argmax(np.abs(p) / half))  # nearest box face
        sign = 1.0 if p[axis] >= 0 else -1.0
        normal = np.zeros(3)
        normal[axis] = sign
        height = max(abs(p[axis]) - half[axis], 0.25 * m.size)
        face_pt = p.copy()
        face_pt[axis] = sign * half[axis]
        base = face_pt - normal * 0.5 * t  # overlap the wall so the union is one solid
        shape = shape + mount_pad(m, base, normal, height + 0.5 * t)
    for b in geom.bores:
        ax = np.asarray(b.axis)
        p0 = np.asarray(b.centre) - ax * b.boss_length / 2
        boss = occ.Cylinder(occ.Pnt(*p0), occ.gp_Dir(*ax), r=b.boss_diameter / 2, h=b.boss_length)
        boss.faces.name = RADIATING
        shape = shape + boss
    for b in geom.bores:  # holes after all bosses so no boss refills a bore
        ax = np.asarray(b.axis)
        p0 = np.asarray(b.centre) - ax * b.boss_length / 2
        hole = occ.Cylinder(occ.Pnt(*p0), occ.gp_Dir(*ax), r=b.bore_diameter / 2, h=b.boss_length)
        hole.faces.name = b.face_name
        shape = shape - hole
    return shape


def mesh_housing(geom: HousingGeometry) -> FEModel:
    """Tetrahedral FE model of a :class:`HousingGeometry`.

    The radiating surface is the 'outer' faces outside the cavity (boss parts inside the box are
    dropped).
    """
    lx, ly, lz = geom.size
    cav = np.array([lx, ly, lz]) / 2 - geom.wall_thickness

    def outside_cavity(c: np.ndarray) -> np.ndarray:
        return ~np.all(np.abs(c) < cav - 1e-9, axis=1)

    model = fe_model_from_occ(
        housing_shape(geom),
        geom.material,
        geom.element_size,
        geom.interface_names,
        mesh_order=geom.mesh_order,
        radiating_filter=outside_cavity,
        points={p.name: p.position for p in geom.points},
    )
    for m in geom.masses:
        add_region_mass(model, m)
    return model


def add_region_mass(model: FEModel, part: AddedMass) -> np.ndarray:
    """Add ``part.mass`` to the mass matrix of ``model``, spread evenly as lumped translational masses over the
    nodes inside its box (in place); returns those nodes.

    Raises
    ------
    ValueError
        No mesh node lies inside the box (names the part and the box).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> import scipy.sparse as sp
    >>> fem = SimpleNamespace(massMatrix=sp.csr_matrix((6, 6)))
    >>> model = SimpleNamespace(fem=fem, positions=np.array([[0.0, 0, 0], [1, 0, 0]]))
    >>> nodes = add_region_mass(model, AddedMass("stator", (0.5, -1, -1), (2, 1, 1), 3.0))
    >>> nodes.tolist(), fem.massMatrix.diagonal().tolist()
    ([1], [0.0, 0.0, 0.0, 3.0, 3.0, 3.0])
    """
    import scipy.sparse as sp

    pos = np.asarray(model.positions, float)
    inside = np.all((pos >= np.asarray(part.low)) & (pos <= np.asarray(part.high)), axis=1)
    nodes = np.flatnonzero(inside)
    if nodes.size == 0:
        raise ValueError(
            f"housing mass {part.name!r}: no mesh node inside its region {list(part.low)} .. {list(part.high)} m "
            "(housing frame); the region must overlap the housing walls"
        )
    diag = np.zeros(3 * len(pos))
    diag[(3 * nodes[:, None] + np.arange(3)).ravel()] = part.mass / nodes.size
    model.fem.massMatrix = (sp.csr_matrix(model.fem.massMatrix) + sp.diags(diag, format="csr")).tocsr()
    return nodes


def shaft_shape(geom: ShaftGeometry):
    """OCC solid of a stepped shaft along +x; seat faces named 'seat_<n>', bore 'inner'."""
    import netgen.occ as occ

    cuts = set(geom.stations.tolist())
    for s in geom.seats:
        cuts.update([s.start, s.start + s.width])
    cuts = np.array(sorted(cuts))
    edges = geom.stations
    parts = []
    for x0, x1 in zip(cuts[:-1], cuts[1:]):
        if x1 - x0 < 1e-12:
            continue
        seg = geom.segments[min(int(np.searchsorted(edges, 0.5 * (x0 + x1))) - 1, len(geom.segments) - 1)]
        piece = occ.Cylinder(occ.Pnt(x0, 0, 0), occ.X, r=seg.outer_diameter / 2, h=x1 - x0)
        piece.faces.name = RADIATING
        lateral = piece.faces[0]  # the cylindrical face
        for s in geom.seats:
            if s.start - 1e-12 <= x0 and x1 <= s.start + s.width + 1e-12:
                lateral.name = s.face_name
        if seg.inner_diameter > 0:
            hole = occ.Cylinder(occ.Pnt(x0, 0, 0), occ.X, r=seg.inner_diameter / 2, h=x1 - x0)
            hole.faces.name = "inner"
            piece = piece - hole
        parts.append(piece)
    # Glue, not fuse: fusing merges the coaxial faces and loses the seat names
    return occ.Glue(parts) if len(parts) > 1 else parts[0]


def mesh_shaft(geom: ShaftGeometry) -> FEModel:
    """Tetrahedral FE model of a :class:`ShaftGeometry` (seat faces count as radiating too)."""
    shape = shaft_shape(geom)
    model = fe_model_from_occ(
        shape,
        geom.material,
        geom.element_size,
        geom.interface_names,
        mesh_order=geom.mesh_order,
        points={p.name: p.position for p in geom.points},
    )
    return model


def read_abaqus_node_sets(path: Path) -> dict[str, np.ndarray]:
    """``*Nset, nset=NAME [, generate]`` blocks of an Abaqus input file as 0-based node arrays."""
    sets: dict[str, list[int]] = {}
    current = None
    generate = False
    for number, raw in enumerate(path.read_text().splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("**"):
            continue
        if line.startswith("*"):
            current = None
            m = re.match(r"\*nset\s*,(.*)", line, re.IGNORECASE)
            if m:
                opts = [o.strip() for o in m.group(1).split(",")]
                name = next((o.split("=", 1)[1].strip() for o in opts if o.lower().startswith("nset=")), None)
                generate = any(o.lower() == "generate" for o in opts)
                current = sets.setdefault(name, [])
            continue
        if current is not None:
            try:
                vals = [int(v) for v in line.replace(",", " ").split()]
            except ValueError:
                raise ValueError(f"{path}: line {number}: the nodes of *Nset {name} must be integers") from None
            if generate:
                a, b, step = (vals + [1])[:3]
                current.extend(range(a, b + 1, step))
            else:
                current.extend(vals)
    return {k: np.array(sorted(set(v)), dtype=int) - 1 for k, v in sets.items()}


def import_abaqus_inp(
    path: str | Path,
    node_sets: Sequence[str],
    mass_matrix_file: str | Path,
    stiffness_matrix_file: str | Path,
    part_type: str = "Part",
    part_name: str = "Part-1",
    material: Material | None = None,
    length_unit: float = 1.0,
    points: Mapping[str, Sequence[float]] | None = None,
) -> FEModel:
    """Import an Abaqus model: mesh from ``.inp``, M and K from ``*MATRIX OUTPUT, FORMAT=COORDINATE``.

    Abaqus has no units: the coordinates, M and K are read as one consistent unit system of
    length unit ``length_unit`` (m), force N and time s, whose mass unit is N s^2 / length_unit
    = kg / length_unit (the tonne for mm). Converted to SI by :func:`finish_import`.

    Parameters
    ----------
    path : .inp file with nodes, tetrahedra (C3D4/C3D10) and ``*Nset`` blocks
    node_sets : names of the interface node sets (must exist and be non-empty)
    mass_matrix_file, stiffness_matrix_file : Abaqus matrix files (row col value, 1-based)
    length_unit : float
        Length of one file unit in m (0.001 for mm), > 0.
    points : dict name -> position (m, SI file coordinates), snapped to the outer surface

    Bad input raises :class:`~mbs_gearbox.flex.errors.InputError` whose key is ``file``,
    ``mass_matrix``, ``stiffness_matrix``, ``node_sets`` or ``length_unit``.
    """
    from exudyn.FEM import FEMinterface

    path = Path(path)
    files = {"file": path, "mass_matrix": Path(mass_matrix_file), "stiffness_matrix": Path(stiffness_matrix_file)}
    require_files(files)
    fem = FEMinterface()
    fem.ImportFromAbaqusInputFile(str(path), typeName=part_type, name=part_name, createSurfaceTrigs=False)
    for key, read in (
        ("mass_matrix", fem.ReadMassMatrixFromAbaqus),
        ("stiffness_matrix", fem.ReadStiffnessMatrixFromAbaqus),
    ):
        try:
            read(str(files[key]))
        except (ValueError, IndexError) as err:
            raise InputError(key, f"not an Abaqus COORDINATE matrix file ({err})", files[key]) from err
    return finish_import(
        fem, files, read_abaqus_node_sets(path), node_sets, material=material, length_unit=length_unit, points=points
    )


def require_files(files: Mapping[str, Path]) -> None:
    """InputError for the first of ``files`` (key -> path) that is not an existing file."""
    for key, f in files.items():
        if not Path(f).is_file():
            raise InputError(key, "file does not exist", f)


def finish_import(
    fem,
    files: Mapping[str, Path],
    sets_in_file: Mapping[str, np.ndarray],
    node_sets: Sequence[str],
    material: Material | None = None,
    length_unit: float = 1.0,
    points: Mapping[str, Sequence[float]] | None = None,
) -> FEModel:
    """The common end of every FE-model import (Abaqus, ANSYS): checks, SI units, surfaces, points.

    ``fem`` holds the file's nodes, tetrahedra and matrices as read. Checked: M and K are
    3 n x 3 n for the n nodes, every name of ``node_sets`` is a non-empty set of ``sets_in_file``
    with nodes in range, the elements are one tetrahedron type. The file is one consistent unit
    system of length unit L = ``length_unit`` m, force N, time s (mass unit kg / L): converted to SI
    by x *= L, M /= L, K /= L (N per length unit -> N/m); natural frequencies do not change.

    The interface weights (surface areas, ``GetNodeWeightsFromSurfaceAreas``) come from the whole
    boundary; the radiating surface is the outer skin (:func:`skin`).

    Parameters
    ----------
    fem : exudyn.FEM.FEMinterface
    files : key -> path of the files read (named in errors: 'file', 'mass_matrix', ...)
    sets_in_file : node sets of the file, name -> 0-based node indices
    node_sets : names of the interface sets to keep
    material, length_unit, points : as :func:`import_abaqus_inp`
    """
    length_unit = float(length_unit)
    if not (length_unit > 0 and np.isfinite(length_unit)):
        raise InputError("length_unit", f"must be a finite length > 0 m, got {length_unit!r}")
    main = next(iter(files.values()))
    n = fem.NumberOfNodes()
    for key, mat in (("mass_matrix", fem.GetMassMatrix()), ("stiffness_matrix", fem.GetStiffnessMatrix())):
        if mat.shape != (3 * n, 3 * n):
            raise InputError(
                key,
                f"matrix has shape {mat.shape}, expected 3 x {n} nodes = ({3 * n}, {3 * n}) of {Path(main).name} "
                "(a matrix file of another model, or unused nodes?)",
                files[key],
            )
    try:
        _require_sets(sets_in_file, node_sets, Path(main).name)
    except ValueError as err:
        raise InputError("node_sets", str(err)) from err
    for k in node_sets:
        if sets_in_file[k].min() < 0 or sets_in_file[k].max() >= n:
            raise InputError("node_sets", f"node set {k!r} of {Path(main).name} refers to nodes outside 1..{n}")
    try:
        elements = tetrahedra(fem)
    except ValueError as err:
        key = "elements" if "elements" in files else "file"
        raise InputError(key, str(err), files[key]) from err
    fem.nodes["Position"] = np.asarray(fem.nodes["Position"], float) * length_unit
    fem.massMatrix = fem.massMatrix / length_unit
    fem.stiffnessMatrix = fem.stiffnessMatrix / length_unit
    model = FEModel(
        fem=fem,
        material=material,
        node_sets={k: np.asarray(sets_in_file[k], dtype=int) for k in node_sets},
        radiating_trigs=np.zeros((0, 3), int),
        mesh_order=2 if elements.shape[1] == 10 else 1,
        elements=elements,
    )
    boundary, model.radiating_trigs = skin(model.positions, elements)
    fem.surface = [{"Name": "meshSurface", "Trigs": boundary}]
    model.points = snap_points(model, points or {})
    return model


def skin(positions: np.ndarray, elements: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(whole boundary, outer skin) of a tetrahedral mesh as outward triangles on all nodes (a C3D10
    face split in 4, as Exudyn's NGsolve import splits it). The outer skin is the boundary seen from
    outside (:func:`outer_triangles`): cavity walls, bore faces and faces that touch another part drop out."""
    corner, sub = boundary_triangles(positions, elements)
    return sub.reshape(-1, 3), sub[outer_triangles(positions, corner)].reshape(-1, 3)


def transform(model: FEModel, rotation: np.ndarray, translation) -> FEModel:
    """Move ``model`` in place to x' = R x + t: node positions, and M, K as T M T^T with T = I_n (x) R
    (exact for any FE matrices; identity R leaves them untouched)."""
    import scipy.sparse as sp

    r = np.asarray(rotation, float)
    if r.shape != (3, 3) or not np.allclose(r @ r.T, np.eye(3), atol=1e-12) or np.linalg.det(r) < 0:
        raise ValueError("rotation must be a proper 3x3 rotation matrix (R R^T = I, det R = +1)")
    fem = model.fem
    fem.nodes["Position"] = model.positions @ r.T + np.asarray(translation, float)
    if not np.array_equal(r, np.eye(3)):
        t = sp.kron(sp.identity(model.n_nodes, format="csr"), sp.csr_matrix(r), format="csr")
        fem.massMatrix = (t @ fem.massMatrix @ t.T).tocsr()
        fem.stiffnessMatrix = (t @ fem.stiffnessMatrix @ t.T).tocsr()
    return model


def tetrahedra(fem) -> np.ndarray:
    """(e, 4) or (e, 10) node indices of the tetrahedra of an ``FEMinterface`` (Abaqus C3D4/C3D10
    node order, 0-based); ValueError for other or mixed element types."""
    kinds = {k for e in fem.elements for k in e if k != "Name"}
    if len(kinds) != 1 or not kinds <= {"Tet4", "Tet10"}:
        raise ValueError(f"only meshes of one tetrahedron type (C3D4 or C3D10) are supported, got {sorted(kinds)}")
    kind = kinds.pop()
    return np.vstack([np.asarray(e[kind], dtype=int) for e in fem.elements if kind in e])


def boundary_triangles(positions: np.ndarray, elements: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Boundary faces of a tetrahedral mesh, oriented outward.

    Returns
    -------
    corner : (f, 3) corner nodes of each boundary face
    sub : (f, k, 3) the face as triangles on all its nodes (k = 1 for C3D4, 4 for C3D10)
    """
    faces = np.array([[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]])  # face i lies opposite corner i
    tri = elements[:, faces].reshape(-1, 3)
    opposite = elements[:, :4].reshape(-1)
    key = np.sort(tri, axis=1)
    _, inverse, count = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    once = count[inverse.ravel()] == 1
    tri, opposite = tri[once], opposite[once]
    p = positions
    normal = np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]])
    inward = np.einsum("ij,ij->i", normal, p[opposite] - p[tri[:, 0]]) > 0
    tri[inward] = tri[inward][:, [0, 2, 1]]
    if elements.shape[1] == 4:
        return tri, tri[:, None, :]
    # C3D10 mid nodes: 4 on 0-1, 5 on 1-2, 6 on 2-0, 7 on 0-3, 8 on 1-3, 9 on 2-3
    edge_node = {}
    for k, (i, j) in zip(range(4, 10), ((0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3))):
        for u, v, m in zip(elements[:, i], elements[:, j], elements[:, k]):
            edge_node[(u, v)] = edge_node[(v, u)] = m
    a, b, c = tri.T
    ab = np.array([edge_node[(i, j)] for i, j in zip(a, b)])
    bc = np.array([edge_node[(i, j)] for i, j in zip(b, c)])
    ca = np.array([edge_node[(i, j)] for i, j in zip(c, a)])
    sub = np.stack([np.c_[a, ab, ca], np.c_[ab, b, bc], np.c_[ca, bc, c], np.c_[ab, bc, ca]], axis=1)
    return tri, sub


def outer_triangles(positions: np.ndarray, trigs: np.ndarray) -> np.ndarray:
    """Mask of the outward-oriented triangles from whose centroid a ray along the normal hits no
    other triangle (Moller-Trumbore, on a grid: :func:`mbs_gearbox.flex.rays.any_hit`), i.e. the skin
    seen from outside. Inner cavity walls and bore faces look at opposite surfaces and drop out."""
    from .rays import any_hit

    p = positions[trigs]
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    scale = float(np.ptp(positions, axis=0).max())
    return ~any_hit(p.mean(axis=1) + 1e-7 * scale * normal, normal, p)
