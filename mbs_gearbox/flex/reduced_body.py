"""Reduced flexible body (HCB) without the full mesh, and its Exudyn ``ObjectFFRFreducedOrder``.

The body keeps only the nodes later steps need (interface marker nodes, radiating-surface nodes,
measurement points) with their mode-matrix rows; the FFRF inertia integrals (mass, inertia,
mPsiTildePsi, ...) are computed once on the full mesh and stored, so the Exudyn object created
from a :class:`ReducedBody` has the same dynamics as one created from the full ``FEMinterface``
(checked in ``tests/test_flex_reduction.py``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from .hcb import HCBModes, Interface, centred_weights, compute_hcb_modes, marker_subset
from .mesh import FEModel

FFRF_TERMS = (
    "inertiaLocal",
    "chiU",
    "mPsiTildePsi",
    "mPsiTildePsiTilde",
    "mPhitTPsi",
    "mPhitTPsiTilde",
    "mXRefTildePsi",
    "mXRefTildePsiTilde",
)


@dataclass
class InterfaceData:
    """Interface of a reduced body: marker nodes (local indices) with weights, and its centre."""

    name: str
    kind: str
    marker_nodes: np.ndarray
    weights: np.ndarray
    centre: np.ndarray


@dataclass
class ReducedBody:
    """Hurty-Craig-Bampton reduced body (SI units, body frame = FE coordinates).

    Attributes
    ----------
    node_ids : (k,) int   full-mesh node index of each kept node
    positions : (k, 3)    reference positions of the kept nodes, m
    modes : (3k, m)       mode-matrix rows of the kept nodes (xyz interleaved)
    mass_matrix, stiffness_matrix : (m, m)  reduced (modal-coordinate) matrices
    n_static : int        number of static (interface) modes, first columns
    fixed_interface_hz : eigenfrequencies of the fixed-interface modes, Hz
    total_mass : float, kg
    ffrf : dict           FFRF inertia integrals from the full mesh
    interfaces : dict name -> InterfaceData
    surface_trigs : (t, 3) local node indices of the radiating surface (outward ordered)
    points : dict name -> local node index
    """

    node_ids: np.ndarray
    positions: np.ndarray
    modes: np.ndarray
    mass_matrix: np.ndarray
    stiffness_matrix: np.ndarray
    n_static: int
    fixed_interface_hz: np.ndarray
    total_mass: float
    ffrf: dict[str, np.ndarray]
    interfaces: dict[str, InterfaceData]
    surface_trigs: np.ndarray
    points: dict[str, int] = field(default_factory=dict)

    @property
    def n_modes(self) -> int:
        return int(self.modes.shape[1])

    @property
    def surface_nodes(self) -> np.ndarray:
        return np.unique(self.surface_trigs)

    def surface_normals_areas(self) -> tuple[np.ndarray, np.ndarray]:
        """Outward unit normals (t, 3) and areas (t,) of the surface triangles."""
        p = self.positions[self.surface_trigs]
        c = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        a = np.linalg.norm(c, axis=1)
        return c / a[:, None], 0.5 * a

    def node_modes(self, local_node: int) -> np.ndarray:
        """(3, m) mode rows of one kept node: its displacement = rows @ q."""
        return self.modes[3 * local_node : 3 * local_node + 3]

    def damping_matrix(
        self, modal_damping: float | Sequence[float] | Callable[[np.ndarray], np.ndarray], basis: str = "free"
    ) -> np.ndarray:
        """Reduced damping matrix with damping ratio zeta_i on each mode of a modal basis.

        ``basis='free'``: the modes of the whole reduced body (K_r, M_r),
        ``D = M Phi diag(2 zeta_i omega_i) Phi^T M`` with mass-normalised Phi (dense).
        ``basis='component'``: the Craig-Bampton component modes, i.e. the same construction on the
        static-mode block and on each fixed-interface mode separately (block diagonal, so the
        superelement's damping matrix stays sparse: its cost per step grows linearly with modes).
        ``modal_damping`` is one ratio, one per mode, or a function of the modal frequencies (Hz).
        """
        from scipy.linalg import eigh

        if basis not in ("free", "component"):
            raise ValueError(f"basis must be 'free' or 'component', got {basis!r}")
        blocks = [slice(0, self.n_modes)]
        if basis == "component":
            ns = self.n_static
            blocks = ([slice(0, ns)] if ns else []) + [slice(i, i + 1) for i in range(ns, self.n_modes)]
        D = np.zeros_like(self.mass_matrix)
        omegas, phis = [], []
        for b in blocks:
            w2, phi = eigh(self.stiffness_matrix[b, b], self.mass_matrix[b, b])
            omegas.append(np.sqrt(np.abs(w2)))
            phis.append(phi)
        omega = np.concatenate(omegas)
        if callable(modal_damping):
            zeta = np.asarray(modal_damping(omega / (2 * np.pi)), float)
        else:
            zeta = np.broadcast_to(np.asarray(modal_damping, float), omega.shape)
        if zeta.shape != omega.shape or np.any(zeta < 0) or np.any(zeta >= 1):
            raise ValueError(f"modal_damping must be ratios in [0, 1), one or {len(omega)} values")
        k = 0
        for b, w, phi in zip(blocks, omegas, phis):
            mphi = self.mass_matrix[b, b] @ phi
            D[b, b] = mphi @ np.diag(2 * zeta[k : k + len(w)] * w) @ mphi.T
            k += len(w)
        return D

    def rotated(self, rotation: np.ndarray) -> "ReducedBody":
        """The same body expressed in axes turned by the proper rotation ``C``: x_new = C x_old.

        Positions, mode rows, interface centres and the FFRF inertia integrals are turned (each
        3-vector by C; the skew-matrix blocks of ``...PsiTilde`` terms as C (.) C^T); the reduced
        mass and stiffness matrices are unchanged. Exact for FE mass matrices that act alike on the
        x, y, z components of a node (M = M_s kron I_3: Exudyn's NGsolve import, any isotropic
        consistent or lumped mass), the case of the built-in meshes. Used to give a shaft meshed along
        +x its spin axis along the last (z) Tait-Bryan angle of an ``Rxyz`` frame node.
        """
        c = np.asarray(rotation, float)
        if c.shape != (3, 3) or not np.allclose(c @ c.T, np.eye(3), atol=1e-12) or np.linalg.det(c) < 0:
            raise ValueError("rotation must be a proper 3x3 rotation matrix (C C^T = I, det C = +1)")

        def turn_rows(a: np.ndarray) -> np.ndarray:
            """``kron(I_n, C) @ a`` for ``a`` of 3n rows, without forming the (3n, 3n) block matrix (the mode
            rows of a shaft's kept surface nodes make n ~ 1e4: the dense product took seconds and gigabytes)."""
            a = np.asarray(a, float)
            return np.einsum("ij,kj...->ki...", c, a.reshape(a.shape[0] // 3, 3, *a.shape[1:])).reshape(a.shape)

        def turn_columns(a: np.ndarray) -> np.ndarray:
            """``a @ kron(I_n, C).T`` for ``a`` of 3n columns."""
            return turn_rows(np.asarray(a, float).T).T

        f = self.ffrf
        ffrf = {
            "inertiaLocal": c @ f["inertiaLocal"] @ c.T,
            "chiU": c @ f["chiU"],
            "mPsiTildePsi": turn_rows(f["mPsiTildePsi"]),
            "mPsiTildePsiTilde": turn_columns(turn_rows(f["mPsiTildePsiTilde"])),
            "mPhitTPsi": c @ f["mPhitTPsi"],
            "mPhitTPsiTilde": turn_columns(c @ f["mPhitTPsiTilde"]),
            "mXRefTildePsi": c @ f["mXRefTildePsi"],
            "mXRefTildePsiTilde": turn_columns(c @ f["mXRefTildePsiTilde"]),
        }
        itfs = {
            n: InterfaceData(i.name, i.kind, i.marker_nodes, i.weights, c @ np.asarray(i.centre, float))
            for n, i in self.interfaces.items()
        }
        return ReducedBody(
            node_ids=self.node_ids,
            positions=self.positions @ c.T,
            modes=turn_rows(self.modes),
            mass_matrix=self.mass_matrix,
            stiffness_matrix=self.stiffness_matrix,
            n_static=self.n_static,
            fixed_interface_hz=self.fixed_interface_hz,
            total_mass=self.total_mass,
            ffrf=ffrf,
            interfaces=itfs,
            surface_trigs=self.surface_trigs,
            points=dict(self.points),
        )

    # ---- storage (plain arrays; see cache.py for checksums) ----
    def to_arrays(self) -> dict[str, np.ndarray]:
        meta = {
            "n_static": self.n_static,
            "total_mass": self.total_mass,
            "points": self.points,
            "interfaces": {k: {"kind": v.kind} for k, v in self.interfaces.items()},
        }
        out = {
            "node_ids": self.node_ids,
            "positions": self.positions,
            "modes": self.modes,
            "mass_matrix": self.mass_matrix,
            "stiffness_matrix": self.stiffness_matrix,
            "fixed_interface_hz": self.fixed_interface_hz,
            "surface_trigs": self.surface_trigs,
            "meta": np.array(json.dumps(meta)),
        }
        for k, v in self.ffrf.items():
            out[f"ffrf_{k}"] = v
        for k, v in self.interfaces.items():
            out[f"itf_{k}_nodes"] = v.marker_nodes
            out[f"itf_{k}_weights"] = v.weights
            out[f"itf_{k}_centre"] = v.centre
        return out

    @classmethod
    def from_arrays(cls, a: dict[str, np.ndarray]) -> "ReducedBody":
        meta = json.loads(str(a["meta"]))
        itfs = {
            k: InterfaceData(k, v["kind"], a[f"itf_{k}_nodes"], a[f"itf_{k}_weights"], a[f"itf_{k}_centre"])
            for k, v in meta["interfaces"].items()
        }
        return cls(
            node_ids=a["node_ids"],
            positions=a["positions"],
            modes=a["modes"],
            mass_matrix=a["mass_matrix"],
            stiffness_matrix=a["stiffness_matrix"],
            n_static=int(meta["n_static"]),
            fixed_interface_hz=a["fixed_interface_hz"],
            total_mass=float(meta["total_mass"]),
            ffrf={k: a[f"ffrf_{k}"] for k in FFRF_TERMS},
            interfaces=itfs,
            surface_trigs=a["surface_trigs"],
            points={k: int(v) for k, v in meta["points"].items()},
        )


def rigid_marker(
    positions: np.ndarray, nodes: np.ndarray, centre: np.ndarray, count: int, name: str = ""
) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of an RBE2 marker: ``count`` spread nodes of the face (more if needed), weighted so
    that their weighted mean is the interface centre (:func:`~mbs_gearbox.flex.hcb.centred_weights`) with all
    weights positive.

    Raises
    ------
    ValueError
        The centre lies outside the face's convex hull (no positive weights with all its nodes).
    """
    while True:
        sub = marker_subset(positions, nodes, count)
        w = centred_weights(positions[sub], centre)
        if w.min() > 0.0:
            return sub, w
        if len(sub) == len(nodes):
            raise ValueError(
                f"interface {name!r}: its centre {np.round(centre, 6).tolist()} lies outside its face; "
                "an RBE2 marker needs the centre inside the face nodes' convex hull"
            )
        count *= 2


def build_reduced_body(
    model: FEModel,
    interfaces: Sequence[Interface],
    n_modes: int | None = None,
    f_cutoff: float | None = None,
    marker_nodes: int = 6,
    extra_nodes: Sequence[int] = (),
) -> tuple[ReducedBody, HCBModes]:
    """Reduce ``model`` (HCB) and keep only the needed nodes.

    Parameters
    ----------
    model : FEModel
    interfaces : sequence of Interface (first = floating-frame reference)
    n_modes, f_cutoff : fixed-interface mode count or cut-off (Hz), exactly one
    marker_nodes : int
        Nodes per RBE2 marker (a spread subset, weighted to have its mean at the interface centre, more nodes
        where that needs it; the HCB static modes still use the whole face).
        RBE3 markers use all face nodes with their area weights (the average is their definition).
    extra_nodes : full-mesh node indices to keep in addition

    Returns
    -------
    (ReducedBody, HCBModes) -- the second holds the full-size modes for checks.
    """
    from exudyn.FEM import ObjectFFRFreducedOrderInterface

    hcb = compute_hcb_modes(model, interfaces, n_modes=n_modes, f_cutoff=f_cutoff)
    fem = model.fem
    fem.modeBasis = {"matrix": hcb.mode_basis, "type": "HCBmodes"}
    cms = ObjectFFRFreducedOrderInterface(fem, roundMassMatrix=0.0, roundStiffnessMatrix=0.0)
    pos = model.positions

    chosen = {}
    for itf, nodes, w in zip(interfaces, hcb.node_sets, hcb.weights):
        centre = np.asarray(itf.centre) if itf.centre is not None else w @ pos[nodes]
        if itf.kind == "RBE2":
            chosen[itf.name] = (*rigid_marker(pos, nodes, centre, marker_nodes, itf.name), centre)
        else:
            chosen[itf.name] = (nodes, w / w.sum(), centre)
    keep = set(np.unique(model.radiating_trigs).tolist()) | set(model.points.values()) | set(map(int, extra_nodes))
    for sub, _, _ in chosen.values():
        keep.update(sub.tolist())
    node_ids = np.array(sorted(keep), dtype=int)
    local = -np.ones(len(pos), dtype=int)
    local[node_ids] = np.arange(len(node_ids))
    dofs = (3 * node_ids[:, None] + np.arange(3)).ravel()

    itf_data = {
        k: InterfaceData(k, next(i.kind for i in interfaces if i.name == k), local[sub], w, c)
        for k, (sub, w, c) in chosen.items()
    }
    body = ReducedBody(
        node_ids=node_ids,
        positions=pos[node_ids],
        modes=hcb.mode_basis[dofs],
        mass_matrix=np.asarray(cms.massMatrixReduced),
        stiffness_matrix=np.asarray(cms.stiffnessMatrixReduced),
        n_static=hcb.n_static,
        fixed_interface_hz=hcb.fixed_interface_hz,
        total_mass=float(cms.totalMass),
        ffrf={k: np.asarray(getattr(cms, k)) for k in FFRF_TERMS},
        interfaces=itf_data,
        surface_trigs=local[model.radiating_trigs] if len(model.radiating_trigs) else np.zeros((0, 3), int),
        points={k: int(local[v]) for k, v in model.points.items()},
    )
    return body, hcb


@dataclass
class BodyHandle:
    """Exudyn item numbers of a reduced body added to a MainSystem."""

    object_number: int
    rigid_node: int
    modal_node: int  # NodeGenericODE2 of the modal coordinates (SensorNode, Coordinates_t)
    markers: dict[str, int]  # MarkerSuperElementRigid per interface
    point_markers: dict[str, int]  # MarkerSuperElementPosition per measurement point
    gravity_load: int | None = None


def add_to_mbs(
    mbs,
    body: ReducedBody,
    position: Sequence[float] = (0, 0, 0),
    rotation_matrix: np.ndarray | None = None,
    modal_damping=0.0,
    gravity: Sequence[float] | None = None,
    node_type: str = "NodeType.RotationRxyz",
    name: str = "",
    show: bool = True,
) -> BodyHandle:
    """Add the body as an ``ObjectFFRFreducedOrder`` (C++ FFRF terms) to ``mbs``.

    Parameters
    ----------
    mbs : exudyn MainSystem
    body : ReducedBody
    position, rotation_matrix : reference placement of the body frame (m, 3x3)
    modal_damping : damping ratio(s), see :meth:`ReducedBody.damping_matrix`
        (set as ``dampingMatrixReduced``; the Exudyn helper only offers Rayleigh damping)
    gravity : (3,) m/s^2 or None
    node_type : rigid-body node of the frame; Tait-Bryan ('NodeType.RotationRxyz') needed fewer
        Newton iterations than Euler parameters (ENGINE-NOTES)

    Returns
    -------
    BodyHandle
    """
    import exudyn as exu
    import exudyn.itemInterface as eii
    from exudyn.rigidBodyUtilities import GetRigidBodyNode

    rot = np.eye(3) if rotation_matrix is None else np.asarray(rotation_matrix, float)
    node_item = GetRigidBodyNode(nodeType=node_type, position=list(position), rotationMatrix=rot)
    n_rigid = mbs.AddNode(node_item)
    m = body.n_modes
    n_modal = mbs.AddNode(
        eii.NodeGenericODE2(
            numberOfODE2Coordinates=m,
            referenceCoordinates=[0] * m,
            initialCoordinates=[0] * m,
            initialCoordinates_t=[0] * m,
        )
    )

    def container(mat: np.ndarray):
        mc = exu.MatrixContainer()
        mc.SetWithDenseMatrix(mat, useDenseMatrix=False)
        return mc

    damping = body.damping_matrix(modal_damping)
    f = body.ffrf
    obj = mbs.AddObject(
        eii.ObjectFFRFreducedOrder(
            name=name,
            nodeNumbers=[n_rigid, n_modal],
            stiffnessMatrixReduced=container(body.stiffness_matrix),
            massMatrixReduced=container(body.mass_matrix),
            dampingMatrixReduced=container(damping) if np.any(damping) else [],
            modeBasis=body.modes,
            referencePositions=body.positions.ravel(),
            mass=body.total_mass,
            inertia=f["inertiaLocal"],
            centerOfMass=f["chiU"],
            mPsiTildePsi=f["mPsiTildePsi"],
            mPsiTildePsiTilde=f["mPsiTildePsiTilde"],
            mPhitTPsi=f["mPhitTPsi"],
            mPhitTPsiTilde=f["mPhitTPsiTilde"],
            mXRefTildePsi=f["mXRefTildePsi"],
            mXRefTildePsiTilde=f["mXRefTildePsiTilde"],
            computeFFRFterms=True,
            visualization=eii.VObjectFFRFreducedOrder(show=show, triangleMesh=body.surface_trigs.tolist()),
        )
    )
    markers = {}
    for k, itf in body.interfaces.items():
        mean = itf.weights @ body.positions[itf.marker_nodes] / itf.weights.sum()
        markers[k] = mbs.AddMarker(
            eii.MarkerSuperElementRigid(
                bodyNumber=obj,
                meshNodeNumbers=itf.marker_nodes.tolist(),
                weightingFactors=itf.weights.tolist(),
                offset=list(itf.centre - mean),
            )
        )
    points = {
        k: mbs.AddMarker(eii.MarkerSuperElementPosition(bodyNumber=obj, meshNodeNumbers=[v], weightingFactors=[1.0]))
        for k, v in body.points.items()
    }
    load = None
    if gravity is not None and np.any(gravity):
        mass_marker = mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=obj))
        load = mbs.AddLoad(eii.LoadMassProportional(markerNumber=mass_marker, loadVector=list(gravity)))
    return BodyHandle(
        object_number=obj,
        rigid_node=n_rigid,
        modal_node=n_modal,
        markers=markers,
        point_markers=points,
        gravity_load=load,
    )
