"""Hurty-Craig-Bampton reduction with RBE2 or RBE3 coupling chosen per interface.

One interface per bearing seat, gear seat, mount or coupling. The first interface defines the
floating frame (its 6 static modes are dropped, ``excludeRigidBodyMotion=True``), so the body has
(interfaces - 1) x 6 static modes + the fixed-interface eigenmodes.

Interfaces all of one kind go through Exudyn's ``FEMinterface.ComputeHurtyCraigBamptonModes`` (one
computation mode for all). A mix of kinds goes through :func:`compute_hcb_modes_sparse`, which builds
each interface's static modes and the fixed-interface modes as Exudyn does for its kind, in one
constrained problem: RBE2 faces have prescribed rigid motion, RBE3 faces 6 Lagrange-multiplier
constraints on their area-weighted mean motion.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from .mesh import FEModel

KINDS = ("RBE2", "RBE3")


@dataclass(frozen=True)
class Interface:
    """Coupling interface of a flexible body.

    Parameters
    ----------
    name : str
        Node-set name in the :class:`FEModel` (e.g. 'bore_in', 'mount_f1', 'seat_gear1').
    kind : 'RBE2' or 'RBE3'
        RBE2: the face moves rigidly (static modes of a rigid face); RBE3: the face moves with its
        area-weighted average (no added stiffness).
    centre : (3,) floats or None
        Interface point (bearing centre, mount point), m; None -> area-weighted node centroid.
    """

    name: str
    kind: str = "RBE2"
    centre: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"Interface.kind must be one of {KINDS}, got {self.kind!r}")
        if self.centre is not None:
            c = np.asarray(self.centre, float)
            if c.shape != (3,) or not np.all(np.isfinite(c)):
                raise ValueError(f"Interface.centre must be 3 finite numbers in m, got {self.centre!r}")
            object.__setattr__(self, "centre", tuple(float(v) for v in c))


@dataclass
class HCBModes:
    """Result of a reduction on the full mesh (full-size mode matrix)."""

    mode_basis: np.ndarray  # (3 n_nodes, n_modes), xyz interleaved
    n_static: int
    fixed_interface_hz: np.ndarray  # eigenfrequencies of the kept fixed-interface modes
    node_sets: list[np.ndarray]  # per interface, in order
    weights: list[np.ndarray]


def marker_subset(positions: np.ndarray, nodes: np.ndarray, count: int = 6) -> np.ndarray:
    """``count`` well-spread nodes of a node set (farthest-point sampling from the centroid).

    A rigid (RBE2) face moves as a rigid body in every HCB mode, so any non-collinear subset
    gives the same marker motion; a marker's cost grows with nodes x modes (ENGINE-NOTES: 26 ->
    6 nodes per bore cut the step cost ~10x).
    """
    nodes = np.asarray(nodes, dtype=int)
    if len(nodes) <= count:
        return nodes
    p = positions[nodes]
    chosen = [int(np.argmax(np.linalg.norm(p - p.mean(axis=0), axis=1)))]
    dist = np.linalg.norm(p - p[chosen[0]], axis=1)
    while len(chosen) < count:
        nxt = int(np.argmax(dist))
        chosen.append(nxt)
        dist = np.minimum(dist, np.linalg.norm(p - p[nxt], axis=1))
    return nodes[np.array(chosen)]


def centred_weights(points: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """Weights ``w`` closest to uniform with ``sum w = 1`` and the weighted mean ``sum w_i x_i`` nearest ``centre``.

    A ``MarkerSuperElementRigid`` moves with the weighted mean of its nodes plus an offset to the
    interface centre that turns with the floating frame only, so its translation is off by the face's
    elastic rotation x (node mean - centre). A spread subset of a seat's nodes has its mean millimetres
    off the axis, which couples the seat's torsion into its lateral translation (a pinned stocky shaft:
    the second bending mode in one plane 3.4 % low, pulled down by the torsion mode). With the weighted
    mean on the centre the marker moves as the rigid face's centre. A centre off the nodes' plane (a
    mount point beside a flat face) is met as far as it can be: the mean goes to its projection. Some
    weights are negative when the centre lies outside the points' convex hull.

    Examples
    --------
    Three points on a line, centre 0.5 instead of their mean 1: the change is along ``x - mean`` (the
    least-norm one), ``1/3 + (-1, 0, 1) c`` with ``2 c = -0.5``; a centre off the line is met at its
    projection:

    >>> points = np.array([[0.0, 0, 0], [1.0, 0, 0], [2.0, 0, 0]])
    >>> np.round(centred_weights(points, np.array([0.5, 0, 0])), 4).tolist()
    [0.5833, 0.3333, 0.0833]
    >>> np.round(centred_weights(points, np.array([0.5, 0.3, 0])), 4).tolist()
    [0.5833, 0.3333, 0.0833]
    """
    x = np.asarray(points, float)
    mean = x.mean(axis=0)
    spread = x - mean
    # the least-norm change lies in the span of the centred positions' columns, each summing to zero, so the
    # weights keep their sum 1 exactly
    change = np.linalg.lstsq(spread.T, np.asarray(centre, float) - mean, rcond=1e-10)[0]
    return 1.0 / len(x) + change


def _interface_sets(model: FEModel, interfaces: Sequence[Interface]) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Node set and normalised surface-area weights of every interface (checked: known, >= 3 nodes,
    disjoint, unique names)."""
    if not interfaces:
        raise ValueError("interfaces must hold at least one Interface")
    names = [i.name for i in interfaces]
    if len(set(names)) != len(names):
        raise ValueError(f"interface names must be unique, got {names}")
    sets, weights = [], []
    seen: set[int] = set()
    for itf in interfaces:
        nodes = model.node_sets.get(itf.name)
        if nodes is None:
            raise ValueError(
                f"interface {itf.name!r} is not a node set of the model; available: {sorted(model.node_sets)}"
            )
        if len(nodes) < 3:
            raise ValueError(f"interface {itf.name!r} has {len(nodes)} nodes; needs >= 3 non-collinear")
        if seen.intersection(nodes.tolist()):
            raise ValueError(f"interface {itf.name!r} shares nodes with an earlier interface")
        seen.update(nodes.tolist())
        sets.append(np.asarray(nodes, dtype=int))
        weights.append(np.asarray(model.fem.GetNodeWeightsFromSurfaceAreas(nodes)))
    return sets, weights


def _check_selection(n_modes: int | None, f_cutoff: float | None) -> None:
    if (n_modes is None) == (f_cutoff is None):
        raise ValueError("give exactly one of n_modes (int >= 1) or f_cutoff (Hz > 0)")
    if n_modes is not None and int(n_modes) < 1:
        raise ValueError(f"n_modes must be an int >= 1, got {n_modes!r}")
    if f_cutoff is not None and not f_cutoff > 0:
        raise ValueError(f"f_cutoff must be > 0 Hz, got {f_cutoff!r}")


def _select(
    run: Callable[[int], tuple[np.ndarray, np.ndarray]],
    n_static: int,
    n_modes: int | None,
    f_cutoff: float | None,
    max_modes: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Mode basis (static modes, then the kept eigenmodes by frequency) and the kept frequencies (Hz).

    ``run(n_eig)`` returns (frequencies in Hz, full basis with the static modes first); n_eig doubles
    from 12 until a mode above ``f_cutoff`` is found or ``max_modes`` is reached."""
    if n_modes is not None:
        hz, basis = run(int(n_modes))
        keep = np.arange(len(hz))
    else:
        n_eig = 12
        while True:
            hz, basis = run(n_eig)
            if hz.max() > f_cutoff or n_eig >= max_modes:
                break
            n_eig = min(2 * n_eig, max_modes)
        keep = np.flatnonzero(hz <= f_cutoff)
        if len(keep) == 0:
            raise ValueError(f"no fixed-interface mode below f_cutoff={f_cutoff} Hz (lowest {hz.min():.1f} Hz)")
    order = np.argsort(hz)
    keep = order[np.isin(order, keep)]
    return np.hstack([basis[:, :n_static], basis[:, n_static + keep]]), hz[keep]


def compute_hcb_modes(
    model: FEModel,
    interfaces: Sequence[Interface],
    n_modes: int | None = None,
    f_cutoff: float | None = None,
    max_modes: int = 200,
) -> HCBModes:
    """Hurty-Craig-Bampton modes of ``model`` for ``interfaces``.

    Parameters
    ----------
    model : FEModel
    interfaces : sequence of Interface
        RBE2 or RBE3 each. All of one kind: Exudyn's ``ComputeHurtyCraigBamptonModes``; mixed kinds:
        :func:`compute_hcb_modes_sparse`.
    n_modes : int, optional
        Number of fixed-interface eigenmodes.
    f_cutoff : float, optional
        Keep all fixed-interface modes below this frequency (Hz) instead of a count.
    max_modes : int
        Upper bound of eigenmodes searched for ``f_cutoff``.
    """
    _check_selection(n_modes, f_cutoff)
    kinds = {i.kind for i in interfaces}
    if len(kinds) > 1:
        return compute_hcb_modes_sparse(model, interfaces, n_modes=n_modes, f_cutoff=f_cutoff, max_modes=max_modes)
    from exudyn.FEM import HCBstaticModeSelection

    sets, weights = _interface_sets(model, interfaces)
    mode = HCBstaticModeSelection.RBE2 if kinds == {"RBE2"} else HCBstaticModeSelection.RBE3
    n_static = 6 * (len(interfaces) - 1)

    def run(n_eig: int) -> tuple[np.ndarray, np.ndarray]:
        model.fem.ComputeHurtyCraigBamptonModes(
            boundaryNodesList=sets,
            nEigenModes=n_eig,
            useSparseSolver=True,
            boundaryNodesWeights=weights,
            excludeRigidBodyMotion=True,
            computationMode=mode,
        )
        return np.asarray(model.fem.GetEigenFrequenciesHz()), np.asarray(model.fem.modeBasis["matrix"])

    basis, hz = _select(run, n_static, n_modes, f_cutoff, max_modes)
    return HCBModes(mode_basis=basis, n_static=n_static, fixed_interface_hz=hz, node_sets=sets, weights=weights)


def _skews(p: np.ndarray) -> np.ndarray:
    """(k, 3, 3) cross-product matrices [p]x of the rows of ``p``: [p]x v = p x v."""
    s = np.zeros((len(p), 3, 3))
    s[:, 0, 1], s[:, 0, 2], s[:, 1, 2] = -p[:, 2], p[:, 1], -p[:, 0]
    return s - s.transpose(0, 2, 1)


def _dofs(nodes: np.ndarray) -> np.ndarray:
    return (3 * np.asarray(nodes)[:, None] + np.arange(3)).ravel()


def compute_hcb_modes_sparse(
    model: FEModel,
    interfaces: Sequence[Interface],
    n_modes: int | None = None,
    f_cutoff: float | None = None,
    max_modes: int = 200,
) -> HCBModes:
    """Hurty-Craig-Bampton modes with the coupling kind of each interface, any mix (scipy sparse).

    Each kind as Exudyn 1.13.6 ``ComputeHurtyCraigBamptonModes`` builds it (p = node position about the
    face's area-weighted centroid, w = normalised area weights, [p]x the cross-product matrix):

    * RBE2: every node of the face is a boundary DOF; static mode j prescribes the face motion
      ``u = [I, [p]x] e_j`` (no scaling; Exudyn's sign: rotation column j turns the face by -e_j), all
      other RBE2 faces held at zero.
    * RBE3: the face nodes stay free; 6 constraints ``C u = [sum w u; sum w [p]x u]`` per face.
      Static mode j prescribes ``C u = diag(I, W) e_j`` on this face (unit mean translation / rotation,
      ``W = -sum w [p]x [p]x``) and 0 on every other RBE3 face, then the 6 modes of the face are divided
      by their largest entry.
    * The first interface carries the floating frame: its static modes are dropped, it stays fixed
      (RBE2: held, RBE3: constrained to zero mean motion) in all modes.
    * Fixed-interface modes: ``K x = lambda M x`` with RBE2 faces held and ``C x = 0`` on RBE3 faces,
      M-normalised.

    One factorisation of the KKT matrix ``[[K_ff, C^T], [C, 0]]`` (f = all DOFs off RBE2 faces) serves
    the static modes and, as the shift-invert operator at sigma = 0 restricted to ``C x = 0``, the
    eigenproblem (ARPACK mode 3 in the M inner product; the constraint directions map to the
    infinite eigenvalue and are never returned). Exudyn's RBE3 path instead takes a dense SVD null
    space per face; both solve the same constrained problem.

    Parameters and returns as :func:`compute_hcb_modes`; ``tests/test_flex_hcb_mixed.py`` checks that
    one kind reproduces Exudyn's modes and a mix the full FE model.
    """
    import scipy.sparse as sp
    from scipy.sparse.linalg import LinearOperator, eigsh, splu

    _check_selection(n_modes, f_cutoff)
    sets, weights = _interface_sets(model, interfaces)
    pos = model.positions
    K = model.fem.GetStiffnessMatrix().tocsr()
    M = model.fem.GetMassMatrix().tocsr()
    n = K.shape[0]
    rigid = [i for i, itf in enumerate(interfaces) if itf.kind == "RBE2"]
    mean = [i for i, itf in enumerate(interfaces) if itf.kind == "RBE3"]
    held = np.concatenate([_dofs(sets[i]) for i in rigid]) if rigid else np.zeros(0, dtype=int)
    free = np.setdiff1d(np.arange(n), held)
    index = -np.ones(n, dtype=int)
    index[free] = np.arange(len(free))
    nf, nc = len(free), 6 * len(mean)

    face_motion: dict[int, np.ndarray] = {}  # RBE2: (3k, 6) face DOFs of the 6 rigid motions
    rows_c: dict[int, np.ndarray] = {}  # RBE3: (6, 3k) mean-motion constraint rows C
    moment_w: dict[int, np.ndarray] = {}  # RBE3: W
    for i in rigid + mean:
        p = pos[sets[i]] - weights[i] @ pos[sets[i]]
        s = _skews(p)
        if interfaces[i].kind == "RBE2":
            face_motion[i] = np.hstack([np.tile(np.eye(3), (len(p), 1)), s.reshape(-1, 3)])
        else:
            w = weights[i]
            c = np.zeros((6, 3 * len(p)))
            for a in range(3):
                c[a, a::3] = w
            c[3:] = (w[:, None, None] * s).transpose(1, 0, 2).reshape(3, -1)
            rows_c[i] = c
            moment_w[i] = -np.einsum("k,kij,kjl->il", w, s, s)
    rows, cols, vals = [], [], []
    for r, i in enumerate(mean):
        c = rows_c[i]
        rr, cc = np.nonzero(c)
        rows.append(6 * r + rr)
        cols.append(index[_dofs(sets[i])][cc])
        vals.append(c[rr, cc])
    C = (
        sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(nc, nf))
        if mean
        else sp.csr_matrix((0, nf))
    )
    Kf = K[free]
    Kff, Kfh = Kf[:, free], Kf[:, held]
    Mff = M[free][:, free]
    # constraint rows scaled to the stiffness entries so that the pivots of both blocks compare
    scale = float(np.abs(Kff.diagonal()).mean() / abs(C).max()) if nc else 1.0
    kkt = sp.bmat([[Kff, scale * C.T], [scale * C, None]], format="csc") if nc else Kff.tocsc()
    # symmetric pattern: minimum degree on A + A^T with diagonal pivots preferred (SuperLU's symmetric
    # mode; off-diagonal pivots only where the diagonal is small, i.e. in the zero constraint block)
    lu = splu(kkt, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.1, options={"SymmetricMode": True})

    # static modes: all right-hand sides in one solve
    static = list(range(1, len(interfaces)))
    n_static = 6 * len(static)
    u_held = np.zeros((len(held), n_static))
    rhs_c = np.zeros((nc, n_static))
    hpos = -np.ones(n, dtype=int)
    hpos[held] = np.arange(len(held))
    for j, i in enumerate(static):
        if interfaces[i].kind == "RBE2":
            u_held[hpos[_dofs(sets[i])], 6 * j : 6 * j + 6] = face_motion[i]
        else:
            r = 6 * mean.index(i)
            rhs_c[r : r + 3, 6 * j : 6 * j + 3] = np.eye(3)
            rhs_c[r + 3 : r + 6, 6 * j + 3 : 6 * j + 6] = moment_w[i]
    basis_static = np.zeros((n, n_static))
    if n_static:
        sol = lu.solve(np.vstack([-(Kfh @ u_held), scale * rhs_c]))
        basis_static[held] = u_held
        basis_static[free] = sol[:nf]
        for j, i in enumerate(static):
            if interfaces[i].kind == "RBE3":
                block = basis_static[:, 6 * j : 6 * j + 6]
                top = float(np.amax(block))
                block /= top if top != 0 else 1.0

    op = LinearOperator(
        (nf, nf), dtype=float, matvec=lambda b: lu.solve(np.concatenate([np.ravel(b), np.zeros(nc)]))[:nf]
    )

    def run(n_eig: int) -> tuple[np.ndarray, np.ndarray]:
        w2, vec = eigsh(Kff, k=n_eig, M=Mff, sigma=0.0, which="LM", OPinv=op)
        basis = np.zeros((n, n_static + n_eig))
        basis[:, :n_static] = basis_static
        basis[free, n_static:] = vec
        return np.sqrt(np.abs(w2)) / (2 * np.pi), basis

    basis, hz = _select(run, n_static, n_modes, f_cutoff, max_modes)
    return HCBModes(mode_basis=basis, n_static=n_static, fixed_interface_hz=hz, node_sets=sets, weights=weights)
