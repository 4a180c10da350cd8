"""A reduced body as a linear Craig-Bampton superelement with one rigid node per interface.

A mounted housing moves micrometres about its reference. For such a body the floating-frame terms
of ``ObjectFFRFreducedOrder`` are second order, yet they and its ``MarkerSuperElementRigid`` markers
cost most of a flexible-housing step: measured on the two-stage housing at 242 modes, 8 interface
markers on linear springs cost ~8 ms per step, the same body without markers 0.7 ms
(``scripts/bench/bench_housing_modes.py`` has the model-level figures).

The superelement uses the linear (small-motion) form of the same body with other coordinates:

* ``q = [u_f, φ_f, ζ]``: frame translation, small frame rotation, HCB modal coordinates (the
  ``ReducedBody``'s own coordinates, :func:`mbs_gearbox.flex.checks.reduced_system`);
* ``p = [p_1 … p_N, η]``: the 6 displacements/rotations of every interface (``p_i = A_i q``, the
  linearised ``MarkerSuperElementRigid`` of :func:`interface_motion_map`) and the fixed-interface
  modal coordinates ``η``. With ``N`` interfaces and ``6(N-1)`` static modes ``p = A q`` is square;
  ``q = T p`` with ``T = A⁻¹``.

Each ``p_i`` is the coordinate vector of a ``NodeRigidBodyRxyz`` at the interface centre (small
angles = rotation vector to first order), so a bearing or mount attaches with a plain
``MarkerNodeRigid``. One ``ObjectGenericODE2`` carries ``Tᵀ M T``, ``Tᵀ K T``, ``Tᵀ D T``: the same
linearised dynamics as the FFRF body, at a step cost that grows with the matrix entries only.

:func:`add_modal_superelement` enters the same superelement in the eigen-coordinates ``x`` of the
body on its (linear) mount springs, ``p = V x`` with ``Vᵀ M V = I`` and ``Vᵀ K V`` diagonal: no
interface nodes, a diagonal mass matrix (Exudyn re-adds every mass matrix at each residual unless
the whole system's is constant, and the dense ``Tᵀ M T`` of the two-stage housing was a quarter of its
step), the mounts folded into ``K`` and ``D`` (exactly: a change of coordinates). Bearings attach
through the force bank, which maps ``x`` to each bore's motion ``V_i x``
(:class:`mbs_gearbox.mbs.force_bank.MarkerPoint`) and applies the dense damping ``Vᵀ D V``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from .checks import reduced_system
from .reduced_body import ReducedBody


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def interface_motion_map(body: ReducedBody, name: str) -> np.ndarray:
    """(6, 6 + m): ``[u, φ]`` of an interface marker from the body's ``[u_f, φ_f, q]``.

    The linearisation of Exudyn's ``MarkerSuperElementRigid`` as ``flex.reduced_body.add_to_mbs`` sets it
    up (weights ``w_i``, offset to the interface centre ``c``): translation
    ``u_f + φ_f x c + Σ w_i u_i`` (the offset turns with the frame only), rotation
    ``φ_f + W⁻¹ Σ w_i p_i x u_i`` with ``p_i`` the node positions about their weighted mean and
    ``W = -Σ w_i [p_i]x [p_i]x`` (the 'alternative approach', Exudyn's default).
    """
    itf = body.interfaces[name]
    w = np.asarray(itf.weights, float) / np.sum(itf.weights)
    nodes = np.asarray(itf.marker_nodes, int)
    pos = body.positions[nodes]
    p = pos - w @ pos
    psi = np.array([body.node_modes(j) for j in nodes])  # (k, 3, m)
    W = -sum(wi * _skew(pi) @ _skew(pi) for wi, pi in zip(w, p))
    A = np.zeros((6, 6 + body.n_modes))
    A[:3, :3] = np.eye(3)
    A[:3, 3:6] = -_skew(np.asarray(itf.centre, float))
    A[:3, 6:] = np.einsum("k,kim->im", w, psi)
    A[3:, 3:6] = np.eye(3)
    A[3:, 6:] = np.linalg.solve(W, np.einsum("k,kij,kjm->im", w, np.array([_skew(pi) for pi in p]), psi))
    return A


@dataclass(frozen=True)
class Superelement:
    """Matrices of the superelement in interface coordinates ``p`` (see module docstring).

    Attributes
    ----------
    interfaces : interface names in the order of ``p``
    T : (6 + m, 6N + n_f) ``q = T p``
    mass, stiffness, damping : (6N + n_f,) square, ``Tᵀ X T``
    """

    interfaces: tuple[str, ...]
    T: np.ndarray
    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray

    @property
    def n_fixed(self) -> int:
        return self.T.shape[1] - 6 * len(self.interfaces)


def _container(mat: np.ndarray):
    """A sparse Exudyn ``MatrixContainer`` of ``mat``."""
    import exudyn as exu

    mc = exu.MatrixContainer()
    mc.SetWithDenseMatrix(mat, useDenseMatrix=False)
    return mc


def _clean(a: np.ndarray) -> np.ndarray:
    """Zero round-off entries so the sparse containers keep the block structure (η block diagonal)."""
    a = 0.5 * (a + a.T)
    out = a.copy()
    out[np.abs(a) < 1e-12 * np.abs(a).max()] = 0.0
    return out


def superelement(
    body: ReducedBody, modal_damping=0.0, damping_basis: str = "component", max_condition: float = 1e10
) -> Superelement:
    """The body's linear superelement matrices in interface coordinates.

    Parameters
    ----------
    body : ReducedBody
        HCB body whose first interface carries the floating frame (its static modes excluded), so
        there are ``6 (N - 1)`` static modes for ``N`` interfaces.
    modal_damping, damping_basis : as :meth:`ReducedBody.damping_matrix` ('component' keeps the
        damping matrix sparse; 'free' damps the modes of the whole body, a dense matrix)
    max_condition : float
        Refuse a transformation ``A`` worse conditioned than this (ValueError).
    """
    names = tuple(body.interfaces)
    n_s, m = body.n_static, body.n_modes
    if n_s != 6 * (len(names) - 1):
        raise ValueError(
            f"superelement: {len(names)} interfaces need {6 * (len(names) - 1)} static modes, the "
            f"body has {n_s} (first interface = floating frame expected)"
        )
    A = np.zeros((6 + m, 6 + m))
    for i, n in enumerate(names):
        A[6 * i : 6 * i + 6] = interface_motion_map(body, n)
    A[6 * len(names) :, 6 + n_s :] = np.eye(m - n_s)
    cond = np.linalg.cond(A)
    if not np.isfinite(cond) or cond > max_condition:
        raise ValueError(
            f"superelement: interface coordinates are not independent (condition {cond:.3g}); use formulation = 'ffrf'"
        )
    T = np.linalg.inv(A)
    M, K, _ = reduced_system(body)
    D = np.zeros_like(M)
    D[6:, 6:] = body.damping_matrix(modal_damping, damping_basis)
    return Superelement(names, T, _clean(T.T @ M @ T), _clean(T.T @ K @ T), _clean(T.T @ D @ T))


@dataclass
class SuperelementHandle:
    """Exudyn items of a superelement.

    ``markers``: interface name -> ``MarkerNodeRigid``; ``nodes``: interface name -> its Rxyz node;
    ``modal_node``: ``NodeGenericODE2`` of η. :meth:`coordinates` returns the body's ``[u_f, φ_f, q]``
    and their rates, so sensors and recordings stay those of the FFRF body.
    """

    object_number: int
    nodes: dict[str, int]
    modal_node: int
    markers: dict[str, int]
    T: np.ndarray

    def _p(self, mbs, kind) -> np.ndarray:
        parts = [mbs.GetNodeOutput(n, kind) for n in self.nodes.values()]
        if self.T.shape[1] > 6 * len(self.nodes):
            parts.append(mbs.GetNodeOutput(self.modal_node, kind))
        return np.concatenate(parts)

    def coordinates(self, mbs) -> tuple[np.ndarray, np.ndarray]:
        """``[u_f, φ_f, q]`` and their time derivatives."""
        import exudyn as exu

        ovt = exu.OutputVariableType
        return self.T @ self._p(mbs, ovt.Coordinates), self.T @ self._p(mbs, ovt.Coordinates_t)

    def state_map(self, mbs) -> tuple[np.ndarray, np.ndarray]:
        """``(columns, M)``: ``[u_f, φ_f, q] = M @ (system ODE2 vector)[columns]`` (after ``Assemble``)."""
        nodes = list(self.nodes.values()) + ([self.modal_node] if self.T.shape[1] > 6 * len(self.nodes) else [])
        return np.concatenate([np.asarray(mbs.systemData.GetNodeLTGODE2(n), np.int64) for n in nodes]), self.T


def add_superelement(
    mbs,
    body: ReducedBody,
    position: Sequence[float] = (0, 0, 0),
    modal_damping=0.0,
    damping_basis: str = "component",
    name: str = "",
) -> SuperelementHandle:
    """Add ``body`` (frame at ``position``, identity rotation) as a linear superelement.

    Examples
    --------
    >>> import exudyn as exu                                         # doctest: +SKIP
    >>> h = add_superelement(exu.SystemContainer().AddSystem(), body)  # doctest: +SKIP
    >>> h.markers["bore_B1"]                                          # doctest: +SKIP
    """
    import exudyn.itemInterface as eii

    se = superelement(body, modal_damping, damping_basis)
    c = np.asarray(position, float)
    nodes = {}
    for n in se.interfaces:
        ref = c + np.asarray(body.interfaces[n].centre, float)
        nodes[n] = mbs.AddNode(
            eii.NodeRigidBodyRxyz(
                referenceCoordinates=ref.tolist() + [0.0] * 3, visualization=eii.VNodeRigidBodyRxyz(show=False)
            )
        )
    node_list = list(nodes.values())
    modal = -1
    if se.n_fixed:
        modal = mbs.AddNode(
            eii.NodeGenericODE2(
                numberOfODE2Coordinates=se.n_fixed,
                referenceCoordinates=[0.0] * se.n_fixed,
                initialCoordinates=[0.0] * se.n_fixed,
                initialCoordinates_t=[0.0] * se.n_fixed,
            )
        )
        node_list.append(modal)

    obj = mbs.AddObject(
        eii.ObjectGenericODE2(
            name=name,
            nodeNumbers=node_list,
            massMatrix=_container(se.mass),
            stiffnessMatrix=_container(se.stiffness),
            dampingMatrix=_container(se.damping),
            visualization=eii.VObjectGenericODE2(show=False),
        )
    )
    markers = {n: mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=k)) for n, k in nodes.items()}
    return SuperelementHandle(int(obj), nodes, int(modal), markers, se.T)


@dataclass
class ModalHandle:
    """A superelement in mounted eigen-coordinates ``x`` (``p = V x``, see :func:`add_modal_superelement`).

    ``modal_node``: the ``NodeGenericODE2`` of ``x``; ``rows``: interface name -> its 6 rows of ``p``;
    ``springs``: interface name -> (k, d) of the folded mount springs (3 each, simulation axes);
    ``damping``: the dense damping matrix in ``x``, which the Exudyn object does not carry.
    :meth:`coordinates` returns the body's ``[u_f, φ_f, q]`` and rates like
    :meth:`SuperelementHandle.coordinates`.
    """

    object_number: int
    modal_node: int
    V: np.ndarray
    T: np.ndarray
    rows: dict[str, slice]
    springs: dict[str, tuple[np.ndarray, np.ndarray]]
    TV: np.ndarray  # q = T V x
    damping: np.ndarray  # Vᵀ D V: not in the Exudyn object, applied by the caller (force bank)

    def interface_map(self, name: str) -> np.ndarray:
        """``(6, n)``: the interface's displacement and small rotation from ``x``."""
        return self.V[self.rows[name]]

    def x(self, mbs) -> tuple[np.ndarray, np.ndarray]:
        import exudyn as exu

        ovt = exu.OutputVariableType
        return (
            np.asarray(mbs.GetNodeOutput(self.modal_node, ovt.Coordinates)),
            np.asarray(mbs.GetNodeOutput(self.modal_node, ovt.Coordinates_t)),
        )

    def coordinates(self, mbs) -> tuple[np.ndarray, np.ndarray]:
        """``[u_f, φ_f, q]`` and their time derivatives."""
        x, x_t = self.x(mbs)
        return self.TV @ x, self.TV @ x_t

    def state_map(self, mbs) -> tuple[np.ndarray, np.ndarray]:
        """``(columns, M)``: ``[u_f, φ_f, q] = M @ (system ODE2 vector)[columns]`` (after ``Assemble``)."""
        return np.asarray(mbs.systemData.GetNodeLTGODE2(self.modal_node), np.int64), self.TV

    def spring_force(self, mbs, name: str, x: tuple | None = None) -> np.ndarray:
        """Force of the body on the ground at a folded spring, ``k u + d u_t`` (3); ``x`` = (x, x_t) if read."""
        k, d = self.springs[name]
        x, x_t = self.x(mbs) if x is None else x
        B = self.interface_map(name)[:3]
        return k * (B @ x) + d * (B @ x_t)


def add_modal_superelement(
    mbs,
    body: ReducedBody,
    position: Sequence[float] = (0, 0, 0),
    modal_damping=0.0,
    damping_basis: str = "component",
    springs: dict | None = None,
    name: str = "",
) -> ModalHandle:
    """Add ``body`` on translational springs to ground in its mounted eigen-coordinates.

    Parameters
    ----------
    modal_damping, damping_basis : as :func:`superelement`
    springs : dict interface name -> (k (3), d (3))
        Linear springs and dampers between the interface's translation and the ground [N/m, N s/m],
        simulation axes (the mounts), folded into the stiffness and the damping.

    The Exudyn object carries ``M = I`` and the diagonal ``K``; the damping ``Vᵀ D V`` (``D`` the
    superelement's plus the spring dampers) is dense in these coordinates and is returned in
    :attr:`ModalHandle.damping` for the caller to apply (the force bank: one dense product per
    residual, where Exudyn's sparse container cost more than the mass matrix it saves). The model is
    the one of :func:`add_superelement` with mount connectors, in other coordinates.
    """
    import exudyn.itemInterface as eii
    from scipy.linalg import eigh

    se = superelement(body, modal_damping, damping_basis)
    rows = {n: slice(6 * i, 6 * i + 6) for i, n in enumerate(se.interfaces)}
    K, D = se.stiffness.copy(), se.damping.copy()
    springs = {n: (np.asarray(k, float), np.asarray(d, float)) for n, (k, d) in (springs or {}).items()}
    for n, (k, d) in springs.items():
        r = np.arange(rows[n].start, rows[n].start + 3)
        K[r, r] += k
        D[r, r] += d
    lam, V = eigh(K, se.mass)
    lam = np.where(lam < 1e-12 * lam.max(), 0.0, lam)  # an unmounted body: rigid modes at round-off
    n = len(lam)

    node = mbs.AddNode(
        eii.NodeGenericODE2(
            numberOfODE2Coordinates=n,
            referenceCoordinates=[0.0] * n,
            initialCoordinates=[0.0] * n,
            initialCoordinates_t=[0.0] * n,
        )
    )
    obj = mbs.AddObject(
        eii.ObjectGenericODE2(
            name=name,
            nodeNumbers=[node],
            massMatrix=_container(np.eye(n)),
            stiffnessMatrix=_container(np.diag(lam)),
            visualization=eii.VObjectGenericODE2(show=False),
        )
    )
    return ModalHandle(int(obj), int(node), V, se.T, rows, springs, se.T @ V, np.ascontiguousarray(V.T @ D @ V))


def point_force_object(
    mbs,
    handle: SuperelementHandle | ModalHandle,
    body: ReducedBody,
    point: str,
    force: Callable[[float], np.ndarray],
    name: str = "",
) -> int:
    """A force ``force(t)`` (3, global = body axes) at a measurement point of the superelement.

    The point moves with ``[I, -[x]x, Φ_x] q`` (``x`` its position in the body frame), so the force
    acts on ``p`` through ``Tᵀ [I, -[x]x, Φ_x]ᵀ`` (:func:`generalised_force_object`).
    """
    i = body.points[point]
    x = body.positions[i]
    B = np.hstack((np.eye(3), -_skew(x), body.node_modes(i)))
    return generalised_force_object(mbs, handle, B.T, force, name)


def generalised_force_object(
    mbs,
    handle: SuperelementHandle | ModalHandle,
    G: np.ndarray,
    value: Callable[[float], np.ndarray],
    name: str = "",
) -> int:
    """A load ``G value(t)`` on the body coordinates ``[frame translation, frame rotation, modal]`` of
    :func:`mbs_gearbox.flex.checks.reduced_system` (``G`` (6 + m, k), ``value(t)`` (k,)): a point force, a
    distributed surface load. Mapped to the superelement's nodes by ``Tᵀ`` (and ``Vᵀ`` for a modal one),
    applied by an ``ObjectGenericODE2`` user function (one Python call per residual) with a zero Jacobian.
    """
    import exudyn.itemInterface as eii

    G = handle.T.T @ np.asarray(G, float)
    if isinstance(handle, ModalHandle):
        G, nodes = handle.V.T @ G, [handle.modal_node]
    else:
        nodes = list(handle.nodes.values()) + ([handle.modal_node] if handle.T.shape[1] > 6 * len(handle.nodes) else [])

    def uf(mbs_, t, item, q, q_t):
        return G @ np.asarray(value(t), float)

    # the load does not depend on the state: a zero Jacobian spares Exudyn the numerical one (a user-function call
    # per coordinate of the superelement in every Jacobian)
    zero = np.zeros((G.shape[0], G.shape[0]))

    def jac(mbs_, t, item, q, q_t, fq, fv):
        return zero

    return int(
        mbs.AddObject(
            eii.ObjectGenericODE2(
                name=name,
                nodeNumbers=nodes,
                forceUserFunction=uf,
                jacobianUserFunction=jac,
                visualization=eii.VObjectGenericODE2(show=False),
            )
        )
    )
