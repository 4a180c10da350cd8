"""Two-part cast housing: a lower and an upper half split at the shaft plane, joined by a bolted flange.

Geometry (:class:`SplitShellGeometry`, SI, housing frame): a closed box with walls, ribs and bearing
bosses as the built-in box (:func:`mbs_gearbox.flex.mesh.housing_shape`), a flange ring of width
``flange_width`` outside the walls and ``flange_thickness`` on each side of the split plane, the bolt
holes through it, and feet or a base flange to the foundation. The split plane is normal to the
coordinate axis ``split_axis`` at ``split_position``; the half on its negative side is the lower one and
carries the feet or the base flange (on its far face).

Mesh: the single-piece solid is cut at the plane and both halves are glued, so Netgen meshes them with one
conforming mesh on the mating faces. The mating nodes are then doubled, the upper half's elements taking
the copies: the halves are two bodies that touch. Their mass and stiffness are assembled per half (NGSolve,
``definedon`` the half), so the split model is exact, not a cut of the glued matrices. :func:`mesh_halves`
does this once; :func:`join_halves` joins the halves by any clamp discs and joint without meshing again.

Bolts: each bolt joins the mating nodes of its clamp disc (``clamp_diameter`` about its axis, outside the
hole; a node shared by two discs goes to the nearer bolt):

* ``BoltJoint('rigid')``: the two copies of every node in the disc are one node again (a stiff connection
  at the bolt hole);
* ``BoltJoint('spring', normal_stiffness, shear_stiffness)``: a spring between the two copies of each node
  with the bolt's stiffness (N/m, normal to the plane and in it) times the node's share of the disc area,
  so a uniform relative translation of the disc meets exactly the bolt's stiffness: the joint compliance
  is the parameter.

Mounts: feet (``Mount`` pads as on the box) on the lower half, or with ``base_flange`` pads under the base
flange (a round spot face of diameter ``Mount.size`` for 'bolt', a square one for 'foot') whose contact face
is at the mount position.

Example
-------
>>> from mbs_gearbox.flex.shell import Bolt, BoltJoint
>>> Bolt("b1", (0.132, 0.0, 0.0), hole_diameter=0.009).clamp
0.027
>>> BoltJoint("spring", normal_stiffness=2e8, shear_stiffness=5e7).kind
'spring'
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np
import scipy.sparse as sp

from .errors import InputError
from .geometry import (
    DEFAULT_F_MAX,
    Bore,
    HousingGeometry,
    Material,
    MeasurementPoint,
    Mount,
    Rib,
    element_size_for_wavelength,
    plate_bending_wavelength,
)
from .hcb import Interface
from .mesh import (
    RADIATING,
    FEModel,
    _abaqus_tets,
    fe_model_from_occ,
    housing_shape,
    mount_pad,
    ngsolve_fem,
    skin,
    snap_points,
)

#: default clamp diameter of a bolt: three hole diameters (washer face and pressure cone in the flange)
CLAMP_PER_HOLE = 3.0


@dataclass(frozen=True)
class Bolt:
    """A flange bolt: ``position`` on the split plane (m), hole diameter, clamp diameter (default 3 x hole)."""

    name: str
    position: tuple[float, float, float]
    hole_diameter: float
    clamp_diameter: float | None = None

    def __post_init__(self) -> None:
        p = np.asarray(self.position, float)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise InputError(f"bolts.{self.name}.position", f"must be 3 finite numbers in m, got {self.position!r}")
        object.__setattr__(self, "position", tuple(float(v) for v in p))
        if not self.hole_diameter > 0:
            raise InputError(f"bolts.{self.name}.hole_diameter", f"must be > 0 m, got {self.hole_diameter!r}")
        if self.clamp_diameter is not None and not self.clamp_diameter > self.hole_diameter:
            raise InputError(
                f"bolts.{self.name}.clamp_diameter",
                f"must be > hole_diameter ({self.hole_diameter} m), got {self.clamp_diameter!r}",
            )

    @property
    def clamp(self) -> float:
        return (
            self.clamp_diameter if self.clamp_diameter is not None else round(CLAMP_PER_HOLE * self.hole_diameter, 12)
        )


@dataclass(frozen=True)
class BoltJoint:
    """Joint model of the flange bolts: 'rigid', or 'spring' with N/m per bolt normal to and in the plane."""

    kind: str = "rigid"
    normal_stiffness: float = 0.0
    shear_stiffness: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in ("rigid", "spring"):
            raise InputError("joint.kind", f"must be 'rigid' or 'spring', got {self.kind!r}")
        if self.kind == "spring":
            for key in ("normal_stiffness", "shear_stiffness"):
                v = getattr(self, key)
                if not (v > 0 and math.isfinite(v)):
                    raise InputError(f"joint.{key}", f"a spring joint needs a finite stiffness > 0 N/m, got {v!r}")


@dataclass(frozen=True)
class SplitShellGeometry:
    """Two-part cast shell (see the module doc).

    Parameters
    ----------
    size : (Lx, Ly, Lz) outer size of the walls, m (centred at the origin)
    wall_thickness : m
    material : Material
    flange_width : m, outside the walls
    flange_thickness : m, on each side of the split plane
    bolts : Bolt per flange bolt (holes within the flange ring)
    joint : BoltJoint
    split_axis : 0, 1 or 2, the normal of the split plane
    split_position : m, along ``split_axis``; inside the walls
    bores, ribs, points : as :class:`~mbs_gearbox.flex.geometry.HousingGeometry`
    mounts : Mount per foot (pads on the lower half) or, with ``base_flange``, per pad under the base flange
    base_flange : (width, thickness) of a flange round the lower half's far face, m, or None (feet)
    max_element_size, f_max, mesh_order : as HousingGeometry
    """

    size: tuple[float, float, float]
    wall_thickness: float
    material: Material
    flange_width: float
    flange_thickness: float
    bolts: tuple[Bolt, ...]
    joint: BoltJoint = BoltJoint()
    split_axis: int = 2
    split_position: float = 0.0
    bores: tuple[Bore, ...] = ()
    mounts: tuple[Mount, ...] = ()
    ribs: tuple[Rib, ...] = ()
    points: tuple[MeasurementPoint, ...] = ()
    base_flange: tuple[float, float] | None = None
    max_element_size: float | None = None
    f_max: float = DEFAULT_F_MAX
    mesh_order: int = 1

    def __post_init__(self) -> None:
        for attr in ("bolts", "bores", "mounts", "ribs", "points"):
            object.__setattr__(self, attr, tuple(getattr(self, attr)))
        box = self.box  # checks size, wall, material, names, element size, order
        a = self.split_axis
        if a not in (0, 1, 2):
            raise InputError("split_axis", f"must be 0, 1 or 2 (x, y, z), got {a!r}")
        for key in ("flange_width", "flange_thickness"):
            v = getattr(self, key)
            if not (v > 0 and math.isfinite(v)):
                raise InputError(key, f"must be a finite length > 0 m, got {v!r}")
        half = 0.5 * box.size[a]
        lim = half - self.wall_thickness - self.flange_thickness
        if not abs(self.split_position) < lim:
            raise InputError(
                "split_position",
                f"must lie within +-{lim:g} m (inside the walls, the flange clear of the end walls), "
                f"got {self.split_position!r}",
            )
        if self.base_flange is not None:
            w, t = self.base_flange
            if not (w > 0 and t > 0):
                raise InputError("base_flange", f"(width, thickness) must be > 0 m, got {self.base_flange!r}")
        if not self.bolts:
            raise InputError("bolts", "a split shell needs at least one flange bolt")
        names = [b.name for b in self.bolts]
        if len(set(names)) != len(names):
            raise InputError("bolts", f"bolt names must be unique, got {names}")
        for i, b in enumerate(self.bolts):
            self._check_in_flange(f"bolts[{i}]", b.position, 0.5 * b.hole_diameter, "bolt hole", self.split_position)
        if self.base_flange is not None:
            for i, m in enumerate(self.mounts):
                if m.position[a] > -half + 1e-12:
                    raise InputError(
                        f"mounts[{i}].position",
                        f"a pad under the base flange has its contact face at x[{a}] <= {-half:g} m, "
                        f"got {m.position[a]:g}",
                    )
                self._check_in_flange(f"mounts[{i}]", m.position, 0.5 * m.size, "mount pad", None, base=True)

    @property
    def box(self) -> HousingGeometry:
        """The walls, bosses, bores, ribs and feet as the built-in box (the flange and bolts come on top)."""
        mounts = () if self.base_flange is not None else self.mounts
        try:
            return HousingGeometry(
                self.size,
                self.wall_thickness,
                self.material,
                self.bores,
                mounts,
                self.ribs,
                self.points,
                self.max_element_size,
                self.f_max,
                self.mesh_order,
            )
        except ValueError as err:
            raise InputError("shell", str(err)) from err

    def _check_in_flange(self, key: str, p, r: float, what: str, level: float | None, base: bool = False) -> None:
        """The disc of radius r at p (on the plane at ``level`` along the split axis, if given) must lie in
        the flange ring."""
        a = self.split_axis
        p = np.asarray(p, float)
        if level is not None and abs(p[a] - level) > 1e-9:
            raise InputError(f"{key}.position", f"the {what} must lie on the plane x[{a}] = {level:g} m, got {p[a]:g}")
        width = self.base_flange[0] if base else self.flange_width
        across = [i for i in range(3) if i != a]
        wall = np.array([0.5 * self.size[i] for i in across])
        uv = np.abs(p[across])
        inside_outer = np.all(uv + r <= wall + width + 1e-12)
        outside_wall = np.any(uv - r >= wall - 1e-12)
        if not (inside_outer and outside_wall):
            ax = "xyz"
            ring = " or ".join(f"{wall[k] + r:g} <= |{ax[i]}|" for k, i in enumerate(across))
            outer = " and ".join(f"|{ax[i]}| <= {wall[k] + width - r:g}" for k, i in enumerate(across))
            raise InputError(
                f"{key}.position",
                f"the {what} (diameter {2 * r:g} m) at {p.tolist()} m misses the {'base ' if base else ''}flange: its "
                f"centre must lie outside the walls ({ring}) and inside the flange edge ({outer}) m",
            )

    def default_element_size(self) -> float:
        """As the box: 6 elements per plate bending wavelength of the wall at ``f_max``, clipped to
        [the thinner of wall and flange, smallest size / 4]."""
        t = min(self.wall_thickness, self.flange_thickness)
        lam = plate_bending_wavelength(self.material, self.wall_thickness, self.f_max)
        return element_size_for_wavelength(lam, t, 0.25 * min(self.size))

    @property
    def element_size(self) -> float:
        return self.max_element_size if self.max_element_size is not None else self.default_element_size()

    @property
    def interface_names(self) -> tuple[str, ...]:
        return tuple(b.face_name for b in self.bores) + tuple(m.face_name for m in self.mounts)

    def interfaces(self, kind: str = "RBE2", kinds: Mapping[str, str] | None = None) -> list[Interface]:
        """Bores first (the first carries the floating frame), then mounts, centred on their positions."""
        kinds = dict(kinds or {})
        return [Interface(b.face_name, kinds.get(b.face_name, kind), b.centre) for b in self.bores] + [
            Interface(m.face_name, kinds.get(m.face_name, kind), m.position) for m in self.mounts
        ]


def _slab(geom: SplitShellGeometry, lo: float, hi: float, half_width: np.ndarray):
    """Axis-aligned box spanning ``lo..hi`` along the split axis and +-half_width across it."""
    import netgen.occ as occ

    a = geom.split_axis
    p0, p1 = -np.asarray(half_width, float), np.asarray(half_width, float)
    p0[a], p1[a] = lo, hi
    return occ.Box(occ.Pnt(*p0), occ.Pnt(*p1))


def shell_shape(geom: SplitShellGeometry):
    """Single-piece OCC solid of the shell: the box (walls, ribs, bosses, bores, feet), the flange ring
    (notched round the bearing bosses it meets), the bolt holes (faces 'hole_<bolt>') and the base
    flange; every other face 'outer'."""
    import netgen.occ as occ

    a = geom.split_axis
    size = np.asarray(geom.size, float)
    out = size / 2 + geom.flange_width
    s, tf = geom.split_position, geom.flange_thickness
    flange = _slab(geom, s - tf, s + tf, out) - _slab(geom, s - tf, s + tf, size / 2)
    for bore in geom.bores:  # the boss runs through the flange: a notch of the boss diameter, outward
        c, ax = np.asarray(bore.centre), np.asarray(bore.axis)
        outward = ax if c @ ax >= 0 else -ax
        reach = bore.boss_length + geom.flange_width + geom.wall_thickness
        flange = flange - occ.Cylinder(occ.Pnt(*c), occ.gp_Dir(*outward), r=bore.boss_diameter / 2, h=reach)
    flange.faces.name = RADIATING
    parts = [flange]
    if geom.base_flange is not None:
        w, t = geom.base_flange
        floor = -size[a] / 2
        ring = _slab(geom, floor, floor + t, size / 2 + w) - _slab(geom, floor, floor + t, size / 2)
        ring.faces.name = RADIATING
        parts.append(ring)
        for m in geom.mounts:  # pads from the base flange's underside down to the contact face
            height = max(floor - m.position[a], 0.25 * m.size)
            normal = -np.eye(3)[a]
            base = np.asarray(m.position, float)
            base[a] = floor + 0.5 * t  # from inside the flange, so the union is one solid
            parts.append(mount_pad(m, base, normal, height + 0.5 * t))
    shape = housing_shape(geom.box)
    for p in parts:
        shape = shape + p
    for b in geom.bolts:
        axis = np.eye(3)[a]
        base = np.asarray(b.position) - axis * (tf + 1e-3)
        hole = occ.Cylinder(occ.Pnt(*base), occ.gp_Dir(*axis), r=b.hole_diameter / 2, h=2 * tf + 2e-3)
        hole.faces.name = f"hole_{b.name}"
        shape = shape - hole
    return shape


def _halves(geom: SplitShellGeometry, shape):
    """The lower and upper half of ``shape`` (materials 'lower', 'upper'), glued: one conforming mesh."""
    import netgen.occ as occ

    big = np.full(3, 10.0 * max(geom.size) + geom.flange_width)
    s = geom.split_position
    lower = shape * _slab(geom, -big[0], s, big)
    upper = shape * _slab(geom, s, big[0], big)
    if not (len(lower.solids) and len(upper.solids)):
        raise InputError("split_position", f"the plane at {s:g} m leaves a half without material")
    lower.mat("lower")
    upper.mat("upper")
    return occ.Glue([lower, upper])


def _interleave(n: int) -> np.ndarray:
    """NGSolve's vector DOF order (x0..x(n-1), y.., z..) -> Exudyn's (x0 y0 z0 x1 ...): index array."""
    return (np.arange(3)[None, :] * n + np.arange(n)[:, None]).ravel()


def _half_matrices(mesh, fes, material: Material, domain: str) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """M and K of one half (``definedon`` its material), in Exudyn's interleaved node order."""
    import ngsolve as ngs

    e, nu, rho = material.youngs_modulus, material.poissons_ratio, material.density
    mu, lam = e / 2 / (1 + nu), e * nu / ((1 + nu) * (1 - 2 * nu))
    u, v = fes.TnT()
    dx = ngs.dx(definedon=mesh.Materials(domain))
    eps_u, eps_v = ngs.Sym(ngs.Grad(u)), ngs.Sym(ngs.Grad(v))
    k = ngs.BilinearForm(fes)
    k += ngs.InnerProduct(2 * mu * eps_u + lam * ngs.Trace(eps_u) * ngs.Id(3), eps_v) * dx
    m = ngs.BilinearForm(fes)
    m += rho * u * v * dx
    k.Assemble()
    m.Assemble()
    n = fes.ndof
    idx = _interleave(n // 3)
    # the shape given: rows of the other half are empty and would shorten an inferred one
    return tuple(sp.csr_matrix(f.mat.CSR(), shape=(n, n))[idx][:, idx].tocsr() for f in (m, k))


@dataclass
class Halves:
    """The two halves meshed once (conforming mating faces, each half assembled alone), before any joint;
    :func:`join_halves` makes FE models with any bolt joint from them."""

    geometry: SplitShellGeometry
    positions: np.ndarray  # (n0, 3) nodes of the glued mesh
    mass: tuple[sp.csr_matrix, sp.csr_matrix]  # lower, upper half on the n0 nodes
    stiffness: tuple[sp.csr_matrix, sp.csr_matrix]
    elements: np.ndarray  # (e, 4|10) C3D10-order tetrahedra on the n0 nodes
    upper_elements: np.ndarray  # bool per element
    faces: np.ndarray  # (f, 3|6) boundary and mating surface elements (Netgen node order)
    face_names: list[str]  # name of each surface element's face
    upper_faces: np.ndarray  # bool: the element is a boundary face of the upper half
    mating_faces: np.ndarray  # bool: the element lies on the mating faces

    @property
    def mating(self) -> np.ndarray:
        """Nodes on the mating faces (shared by both halves in the glued mesh)."""
        return np.unique(self.faces[self.mating_faces])


@dataclass
class SplitMesh:
    """The split FE model and what the joint acts on (node indices of the final model)."""

    model: FEModel
    mating: np.ndarray  # lower-side mating nodes
    partner: np.ndarray  # the upper-side node of each (the same node where a rigid bolt joins them)
    bolt_of: np.ndarray  # bolt index of each mating node, -1 outside every clamp disc
    upper_nodes: np.ndarray  # nodes of the upper half


def _mating_weights(pos: np.ndarray, trigs: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """Area share of each of ``nodes`` on the mating triangles (a third of each triangle to its corners)."""
    p = pos[trigs]
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    w = np.zeros(len(pos))
    np.add.at(w, trigs.ravel(), np.repeat(area / 3.0, 3))
    return w[nodes]


def mesh_halves(geom: SplitShellGeometry) -> Halves:
    """Mesh the glued halves (one conforming mesh) and assemble M and K of each half alone."""
    import netgen.occ as occ
    import ngsolve as ngs

    mesh = ngs.Mesh(occ.OCCGeometry(_halves(geom, shell_shape(geom))).GenerateMesh(maxh=geom.element_size))
    mat = geom.material
    fes = ngsolve_fem(mesh, mat, geom.mesh_order)[1]  # its node numbering (and second-order nodes) is ours
    ngmesh = mesh.ngmesh
    # a copy: the array of Coordinates() is a view of the mesh, freed with it
    pos = np.array(ngmesh.Coordinates(), dtype=float)  # Exudyn's node order: the Netgen points
    up = {ngmesh.GetMaterial(d): d for d in range(1, ngmesh.GetNDomains() + 1)}["upper"]
    el2 = ngmesh.Elements2D().NumPy()
    fds = {i: ngmesh.FaceDescriptor(i) for i in range(1, ngmesh.GetNFaceDescriptors() + 1)}
    index = np.asarray(el2["index"])
    mating = np.array([fds[int(i)].domin > 0 and fds[int(i)].domout > 0 for i in index], dtype=bool)
    upper = np.array([(fds[int(i)].domin or fds[int(i)].domout) == up for i in index], dtype=bool) & ~mating
    m_lo, k_lo = _half_matrices(mesh, fes, mat, "lower")
    m_up, k_up = _half_matrices(mesh, fes, mat, "upper")
    return Halves(
        geometry=geom,
        positions=pos,
        mass=(m_lo, m_up),
        stiffness=(k_lo, k_up),
        elements=_abaqus_tets(ngmesh, pos),
        upper_elements=np.asarray(ngmesh.Elements3D().NumPy()["index"]) == up,
        faces=np.asarray(el2["nodes"])[:, : 3 * geom.mesh_order] - 1,
        face_names=[fds[int(i)].bcname for i in index],
        upper_faces=upper,
        mating_faces=mating,
    )


def join_halves(halves: Halves, bolts: Sequence[Bolt] | None = None, joint: BoltJoint | None = None) -> SplitMesh:
    """The FE model of the meshed halves joined by ``bolts`` (their clamp discs; the holes are the
    mesh's) with ``joint`` (default: the geometry's)."""
    from exudyn.FEM import FEMinterface

    geom = halves.geometry
    bolts = geom.bolts if bolts is None else tuple(bolts)
    joint = geom.joint if joint is None else joint
    if [b.position for b in bolts] != [b.position for b in geom.bolts]:
        raise InputError(
            "bolts", "the bolts must be those the halves were meshed with (their holes); the clamp may change"
        )
    pos0 = halves.positions
    n0 = len(pos0)
    mating = halves.mating
    a = geom.split_axis
    across = [i for i in range(3) if i != a]
    centres = np.array([np.asarray(b.position)[across] for b in bolts])
    d = np.linalg.norm(pos0[mating][:, None, across] - centres[None], axis=2)
    radius = np.array([0.5 * b.clamp for b in bolts])
    d_in = np.where(d <= radius[None] + 1e-12, d, np.inf)
    bolt_of = np.where(np.isfinite(d_in.min(1)), d_in.argmin(1), -1)  # a node shared by two discs: the nearer
    doubled = mating if joint.kind == "spring" else mating[bolt_of < 0]
    up_map = np.arange(n0)
    up_map[doubled] = n0 + np.arange(len(doubled))
    n = n0 + len(doubled)
    # the lower half on the original nodes, the upper half on its copies
    dof_up = (3 * up_map[:, None] + np.arange(3)).ravel()
    s_lo = sp.eye(3 * n0, 3 * n, format="csr")
    s_up = sp.csr_matrix((np.ones(3 * n0), (np.arange(3 * n0), dof_up)), shape=(3 * n0, 3 * n))
    (m_lo, m_up), (k_lo, k_up) = halves.mass, halves.stiffness
    mass = (s_lo.T @ m_lo @ s_lo + s_up.T @ m_up @ s_up).tocsr()
    stiff = (s_lo.T @ k_lo @ s_lo + s_up.T @ k_up @ s_up).tocsr()
    partner = up_map[mating]
    if joint.kind == "spring":
        mating_trigs = halves.faces[halves.mating_faces]
        stiff = stiff + _joint_springs(geom, joint, len(bolts), pos0, mating, partner, bolt_of, mating_trigs, n)
    pos = np.vstack([pos0, pos0[doubled]])
    el3 = halves.elements.copy()
    el3[halves.upper_elements] = up_map[el3[halves.upper_elements]]
    faces = halves.faces.copy()
    faces[halves.upper_faces] = up_map[faces[halves.upper_faces]]
    fem = FEMinterface()
    fem.nodes = {"Position": pos}
    fem.massMatrix, fem.stiffnessMatrix = mass, stiff
    fem.elements = [{"Name": "split shell", "Tet10" if el3.shape[1] == 10 else "Tet4": el3}]
    boundary, radiating = skin(pos, el3)
    fem.surface = [{"Name": "meshSurface", "Trigs": boundary}]
    face_nodes: dict[str, set] = {}
    for row, name, on in zip(faces, halves.face_names, halves.mating_faces):
        if not on:
            face_nodes.setdefault(name, set()).update(row.tolist())
    sets = {b.face_name: np.array(sorted(face_nodes.get(b.face_name, ())), dtype=int) for b in geom.bores}
    for m in geom.mounts:
        sets[m.face_name] = np.array(sorted(face_nodes.get(m.face_name, ())), dtype=int)
    for k, v in sets.items():
        if len(v) == 0:
            raise InputError(k, "the face has no mesh nodes (a bore or pad cut away by the flange or a hole?)")
    model = FEModel(fem, geom.material, sets, radiating, mesh_order=geom.mesh_order, elements=el3)
    model.points = snap_points(model, {p.name: p.position for p in geom.points})
    return SplitMesh(model, mating, partner, bolt_of, np.unique(el3[halves.upper_elements]))


def mesh_split_shell(geom: SplitShellGeometry) -> SplitMesh:
    """Mesh the two halves and join them by the geometry's bolts and joint."""
    return join_halves(mesh_halves(geom))


def _joint_springs(geom, joint, n_bolts, pos, mating, partner, bolt_of, mating_trigs, n) -> sp.csr_matrix:
    """Springs between the copies of the clamp-disc nodes: bolt stiffness x the node's area share of its disc."""
    a = geom.split_axis
    corner = mating_trigs[:, :3] if geom.mesh_order == 1 else _split_quadratic(mating_trigs)
    w = _mating_weights(pos, corner, mating)
    k_dir = np.full(3, joint.shear_stiffness)
    k_dir[a] = joint.normal_stiffness
    rows, cols, vals = [], [], []
    for b in range(n_bolts):
        sel = bolt_of == b
        if not sel.any():
            raise InputError(f"bolts[{b}]", "its clamp disc holds no mating node (a clamp smaller than the mesh?)")
        share = w[sel] / w[sel].sum()
        for i, p, s in zip(mating[sel], partner[sel], share):
            for c in range(3):
                kk = k_dir[c] * s
                di, dp = 3 * i + c, 3 * p + c
                rows += [di, dp, di, dp]
                cols += [di, dp, dp, di]
                vals += [kk, kk, -kk, -kk]
    return sp.csr_matrix((vals, (rows, cols)), shape=(3 * n, 3 * n))


def _split_quadratic(trigs6: np.ndarray) -> np.ndarray:
    """Netgen 6-node triangles (corners, then mids of 1-2, 2-0, 0-1) as 4 flat triangles each."""
    w = trigs6
    return np.vstack(
        [
            np.c_[w[:, 0], w[:, 5], w[:, 4]],
            np.c_[w[:, 5], w[:, 1], w[:, 3]],
            np.c_[w[:, 5], w[:, 3], w[:, 4]],
            np.c_[w[:, 4], w[:, 3], w[:, 2]],
        ]
    )


def mesh_single_piece(geom: SplitShellGeometry) -> FEModel:
    """The same outer shape as one casting (no split, no joint): the reference of a densely bolted shell."""
    shape = shell_shape(geom)
    model = fe_model_from_occ(
        shape,
        geom.material,
        geom.element_size,
        list(geom.interface_names),
        mesh_order=geom.mesh_order,
        points={p.name: p.position for p in geom.points},
    )
    model.radiating_trigs = skin(model.positions, model.elements)[1]
    return model


def bolt_positions(
    geom: SplitShellGeometry, pitch: float, offset: float | None = None
) -> list[tuple[float, float, float]]:
    """Bolt positions round the flange at about ``pitch`` (m), on the line ``offset`` outside the walls
    (default: the flange middle), a bolt at every corner."""
    a = geom.split_axis
    across = [i for i in range(3) if i != a]
    off = 0.5 * geom.flange_width if offset is None else offset
    hu, hv = (0.5 * geom.size[i] + off for i in across)
    corners = [(hu, hv), (-hu, hv), (-hu, -hv), (hu, -hv)]
    out = []
    for (u0, v0), (u1, v1) in zip(corners, corners[1:] + corners[:1]):
        n = max(1, int(math.ceil(math.hypot(u1 - u0, v1 - v0) / pitch)))
        for k in range(n):
            t = k / n
            p = np.zeros(3)
            p[a] = geom.split_position
            p[across[0]], p[across[1]] = u0 + t * (u1 - u0), v0 + t * (v1 - v0)
            out.append(tuple(float(x) for x in p))
    return out
