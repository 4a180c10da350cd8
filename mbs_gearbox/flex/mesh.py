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

from .geometry import HousingGeometry, Material, ShaftGeometry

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
    from exudyn.FEM import FEMinterface

    if mesh_order not in (1, 2):
        raise ValueError(f"mesh_order must be 1 or 2, got {mesh_order!r}")
    ngmesh = occ.OCCGeometry(shape).GenerateMesh(maxh=float(max_element_size))
    mesh = ngs.Mesh(ngmesh)
    fem = FEMinterface()
    fem.ImportMeshFromNGsolve(
        mesh,
        density=material.density,
        youngsModulus=material.youngs_modulus,
        poissonsRatio=material.poissons_ratio,
        meshOrder=mesh_order,
        createBoundaryNodeSets=False,
    )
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
        length = height + 0.5 * t
        if m.kind == "bolt":
            pad = occ.Cylinder(occ.Pnt(*base), occ.gp_Dir(*normal), r=m.size / 2, h=length)
        else:
            lo = base - (1 - np.abs(normal)) * m.size / 2
            hi = base + (1 - np.abs(normal)) * m.size / 2 + normal * length
            pad = occ.Box(occ.Pnt(*np.minimum(lo, hi)), occ.Pnt(*np.maximum(lo, hi)))
        pad.faces.name = RADIATING
        (pad.faces.Max(occ.gp_Vec(*normal))).name = m.face_name
        shape = shape + pad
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

    return fe_model_from_occ(
        housing_shape(geom),
        geom.material,
        geom.element_size,
        geom.interface_names,
        mesh_order=geom.mesh_order,
        radiating_filter=outside_cavity,
        points={p.name: p.position for p in geom.points},
    )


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
    = kg / length_unit (the tonne for mm). Converted to SI: x *= L, M /= L, K /= L (N per length
    unit -> N/m); the natural frequencies do not change.

    Parameters
    ----------
    path : .inp file with nodes, tetrahedra (C3D4/C3D10) and ``*Nset`` blocks
    node_sets : names of the interface node sets (must exist and be non-empty)
    mass_matrix_file, stiffness_matrix_file : Abaqus matrix files (row col value, 1-based)
    length_unit : float
        Length of one file unit in m (0.001 for mm), > 0.
    points : dict name -> position (m, SI file coordinates), snapped to the outer surface

    The radiating surface is the outer skin: boundary triangles from which a ray along the outward
    normal leaves the part (:func:`outer_triangles`), so cavity walls and bore faces drop out.
    """
    from exudyn.FEM import FEMinterface

    path = Path(path)
    for f in (path, Path(mass_matrix_file), Path(stiffness_matrix_file)):
        if not f.is_file():
            raise ValueError(f"import_abaqus_inp: file {str(f)!r} does not exist")
    length_unit = float(length_unit)
    if not length_unit > 0:
        raise ValueError(f"import_abaqus_inp: length_unit must be > 0 m, got {length_unit!r}")
    fem = FEMinterface()
    fem.ImportFromAbaqusInputFile(str(path), typeName=part_type, name=part_name, createSurfaceTrigs=False)
    fem.ReadMassMatrixFromAbaqus(str(mass_matrix_file))
    fem.ReadStiffnessMatrixFromAbaqus(str(stiffness_matrix_file))
    sets = read_abaqus_node_sets(path)
    _require_sets(sets, node_sets, f"import_abaqus_inp({path.name})")
    n = fem.NumberOfNodes()
    for what, mat in (("mass", fem.GetMassMatrix()), ("stiffness", fem.GetStiffnessMatrix())):
        if mat.shape != (3 * n, 3 * n):
            raise ValueError(
                f"import_abaqus_inp: {what} matrix has shape {mat.shape}, expected 3 x {n} nodes "
                f"= ({3 * n}, {3 * n}) (a matrix file of another model, or unused nodes?)"
            )
    for k in node_sets:
        if sets[k].min() < 0 or sets[k].max() >= n:
            raise ValueError(f"import_abaqus_inp({path.name}): node set {k!r} refers to nodes outside 1..{n}")
    fem.nodes["Position"] = np.asarray(fem.nodes["Position"], float) * length_unit
    fem.massMatrix = fem.massMatrix / length_unit
    fem.stiffnessMatrix = fem.stiffnessMatrix / length_unit
    elements = tetrahedra(fem)
    model = FEModel(
        fem=fem,
        material=material,
        node_sets={k: sets[k] for k in node_sets},
        radiating_trigs=np.zeros((0, 3), int),
        mesh_order=2 if elements.shape[1] == 10 else 1,
        elements=elements,
    )
    corner, sub = boundary_triangles(model.positions, elements)
    # the whole boundary, split as Exudyn's NGsolve import does: the interface node weights (surface
    # areas, GetNodeWeightsFromSurfaceAreas) come from it
    fem.surface = [{"Name": "meshSurface", "Trigs": sub.reshape(-1, 3)}]
    model.radiating_trigs = sub[outer_triangles(model.positions, corner)].reshape(-1, 3)
    model.points = snap_points(model, points or {})
    return model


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


def outer_triangles(positions: np.ndarray, trigs: np.ndarray, chunk: int = 256) -> np.ndarray:
    """Mask of the outward-oriented triangles from whose centroid a ray along the normal hits no
    other triangle (Moller-Trumbore), i.e. the skin seen from outside. Inner cavity walls and bore
    faces look at opposite surfaces and drop out."""
    p = positions[trigs]
    v0, e1, e2 = p[:, 0], p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    normal = np.cross(e1, e2)
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    scale = float(np.ptp(positions, axis=0).max())
    origin = p.mean(axis=1) + 1e-7 * scale * normal
    visible = np.ones(len(trigs), dtype=bool)
    for s in range(0, len(trigs), chunk):
        o, d = origin[s : s + chunk, None, :], normal[s : s + chunk, None, :]
        h = np.cross(d, e2[None])
        det = np.einsum("rtk,tk->rt", h, e1)
        ok = np.abs(det) > 1e-14 * scale**2
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        sv = o - v0[None]
        u = np.einsum("rtk,rtk->rt", sv, h) * inv
        q = np.cross(sv, e1[None])
        v = np.einsum("rtk,rtk->rt", d, q) * inv
        t = np.einsum("rtk,tk->rt", q, e2) * inv
        tol = 1e-9
        hit = ok & (u >= -tol) & (v >= -tol) & (u + v <= 1 + tol) & (t > 0)
        visible[s : s + chunk] = ~hit.any(axis=1)
    return visible


def import_ansys(
    nodes_file: str | Path,
    elements_file: str | Path,
    mass_matrix_file: str | Path,
    stiffness_matrix_file: str | Path,
    dof_mapping_file: str | Path,
    node_sets: Mapping[str, Sequence[int]],
    material: Material | None = None,
) -> FEModel:
    """Import an ANSYS model through Exudyn's readers (``ReadNodalCoordinatesFromAnsys``,
    ``ReadElementsFromAnsys``, ``ReadMassMatrixFromAnsys``, ``ReadStiffnessMatrixFromAnsys``).

    ``node_sets`` maps interface names to 0-based node indices given by the caller (ANSYS text
    exports carry no named sets); an empty or out-of-range set is a ValueError.
    """
    from exudyn.FEM import FEMinterface

    for f in (nodes_file, elements_file, mass_matrix_file, stiffness_matrix_file, dof_mapping_file):
        if not Path(f).is_file():
            raise ValueError(f"import_ansys: file {str(f)!r} does not exist")
    fem = FEMinterface()
    fem.ReadNodalCoordinatesFromAnsys(str(nodes_file))
    fem.ReadElementsFromAnsys(str(elements_file))
    fem.ReadMassMatrixFromAnsys(str(mass_matrix_file), str(dof_mapping_file))
    fem.ReadStiffnessMatrixFromAnsys(str(stiffness_matrix_file), str(dof_mapping_file))
    n = fem.NumberOfNodes()
    sets = {k: np.asarray(v, dtype=int) for k, v in node_sets.items()}
    _require_sets(sets, list(node_sets), "import_ansys")
    for k, v in sets.items():
        if v.min() < 0 or v.max() >= n:
            raise ValueError(f"import_ansys: node set {k!r} indices must be in [0, {n - 1}]")
    trigs = np.asarray(fem.GetSurfaceTriangles(), dtype=int).reshape(-1, 3)
    return FEModel(fem=fem, material=material, node_sets=sets, radiating_trigs=trigs)
