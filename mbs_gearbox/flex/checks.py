"""Checks of a reduced body against its full FE model: natural frequencies, MAC, static response.

The full-model reference carries the same interface idealisation as the reduction: every RBE2
face is slaved to a 6-DOF master at the interface centre (u_i = t + theta x (p_i - c)), mounted
interfaces have their master fixed. The reduced side uses only what the :class:`ReducedBody`
stores (reduced matrices, FFRF inertia integrals, mode rows at the kept nodes).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.sparse as sp
from scipy.linalg import eigh, null_space
from scipy.sparse.linalg import eigsh, spsolve

from .hcb import Interface
from .mesh import FEModel
from .reduced_body import ReducedBody


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def _full_transform(
    model: FEModel, interfaces: Sequence[Interface], body: ReducedBody, fixed: Sequence[str]
) -> tuple[sp.csr_matrix, dict[str, int]]:
    """P with u_full = P x; x = free node DOFs + 6 master DOFs per free RBE2 interface."""
    if any(i.kind != "RBE2" for i in interfaces):
        raise ValueError("full-model checks implement RBE2 interfaces only")
    pos = model.positions
    n = len(pos)
    slave = np.zeros(n, dtype=bool)
    for itf in interfaces:
        slave[model.node_sets[itf.name]] = True
    free_nodes = np.flatnonzero(~slave)
    rows, cols, vals = [], [], []
    col = 0
    for node in free_nodes:
        for a in range(3):
            rows.append(3 * node + a)
            cols.append(col)
            vals.append(1.0)
            col += 1
    masters = {}
    for itf in interfaces:
        if itf.name in fixed:
            continue
        c = body.interfaces[itf.name].centre
        masters[itf.name] = col
        for node in model.node_sets[itf.name]:
            block = np.hstack([np.eye(3), -_skew(pos[node] - c)])
            for a in range(3):
                for b in range(6):
                    if block[a, b] != 0:
                        rows.append(3 * node + a)
                        cols.append(col + b)
                        vals.append(block[a, b])
        col += 6
    return sp.csr_matrix((vals, (rows, cols)), shape=(3 * n, col)), masters


def reduced_system(body: ReducedBody) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, K of [frame translation, frame rotation, modal coordinates] at rest, and B mapping them
    to the displacements of the kept nodes (3k x (6 + m))."""
    m, f = body.total_mass, body.ffrf
    nm = body.n_modes
    mtr = -m * _skew(f["chiU"])
    mass = np.zeros((6 + nm, 6 + nm))
    mass[:3, :3] = m * np.eye(3)
    mass[:3, 3:6] = mtr
    mass[3:6, :3] = mtr.T
    mass[3:6, 3:6] = f["inertiaLocal"]
    mass[:3, 6:] = f["mPhitTPsi"]
    mass[3:6, 6:] = -f["mXRefTildePsi"]
    mass[6:, :3] = mass[:3, 6:].T
    mass[6:, 3:6] = mass[3:6, 6:].T
    mass[6:, 6:] = body.mass_matrix
    stiff = np.zeros_like(mass)
    stiff[6:, 6:] = body.stiffness_matrix
    k = len(body.positions)
    b = np.zeros((3 * k, 6 + nm))
    b[:, :3] = np.tile(np.eye(3), (k, 1))
    for i, p in enumerate(body.positions):
        b[3 * i : 3 * i + 3, 3:6] = -_skew(p)
    b[:, 6:] = body.modes
    return mass, stiff, b


def interface_motion_map(body: ReducedBody, name: str, b: np.ndarray) -> np.ndarray:
    """(6, 6+m): rigid motion (translation at the centre, rotation) of an interface, least squares
    over its marker nodes."""
    itf = body.interfaces[name]
    a = np.vstack([np.hstack([np.eye(3), -_skew(body.positions[j] - itf.centre)]) for j in itf.marker_nodes])
    rows = np.vstack([b[3 * j : 3 * j + 3] for j in itf.marker_nodes])
    return np.linalg.pinv(a) @ rows


@dataclass
class FrequencyComparison:
    full_hz: np.ndarray
    reduced_hz: np.ndarray
    mac: np.ndarray  # MAC[i, j] between full mode i and reduced mode j on the kept nodes
    reduced_shapes: np.ndarray | None = None  # (3k, n) kept-node displacements of the reduced modes

    @property
    def relative_error(self) -> np.ndarray:
        return (self.reduced_hz - self.full_hz) / self.full_hz

    @property
    def mac_diagonal(self) -> np.ndarray:
        return np.diag(self.mac)

    def table(self) -> str:
        lines = ["mode   full [Hz]  reduced [Hz]  error [%]   MAC"]
        for i, (a, r, e, c) in enumerate(
            zip(self.full_hz, self.reduced_hz, 100 * self.relative_error, self.mac_diagonal)
        ):
            lines.append(f"{i + 1:4d} {a:11.2f} {r:13.2f} {e:10.4f} {c:6.4f}")
        return "\n".join(lines)


def mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Modal assurance criterion ``MAC[i, j]`` between the columns ``a[:, i]`` and ``b[:, j]`` (real shapes).

    Examples
    --------
    >>> mac(np.array([[1.0, 0.0], [0.0, 1.0]]), np.array([[2.0], [2.0]])).round(2).tolist()
    [[0.5], [0.5]]
    """
    num = np.abs(a.T @ b) ** 2
    return num / np.outer(np.sum(a * a, axis=0), np.sum(b * b, axis=0))


def reduced_modes(body: ReducedBody, fixed: Sequence[str] = (), n: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """Natural frequencies (Hz) and kept-node displacements (3k, n) of the lowest ``n`` elastic modes of a
    reduced body, free-free (``fixed=()``, the six rigid-body modes dropped) or with the named interfaces
    clamped."""
    mass, stiff, b = reduced_system(body)
    if fixed:
        nsp = null_space(np.vstack([interface_motion_map(body, k, b) for k in fixed]))
    else:
        nsp = np.eye(mass.shape[0])
    n_rigid = 0 if fixed else 6
    w2, v = eigh(nsp.T @ stiff @ nsp, nsp.T @ mass @ nsp)
    idx = np.argsort(w2)[n_rigid : n_rigid + n]
    return np.sqrt(np.abs(w2[idx])) / (2 * np.pi), b @ nsp @ v[:, idx]


def compare_frequencies(
    model: FEModel, body: ReducedBody, interfaces: Sequence[Interface], fixed: Sequence[str] = (), n_compare: int = 10
) -> FrequencyComparison:
    """Natural frequencies (Hz) and MAC of full vs reduced model, free-free (``fixed=()``, rigid
    modes dropped) or mounted (the named interfaces clamped)."""
    red_hz, red_shapes = reduced_modes(body, fixed, n_compare)
    n_rigid = 0 if fixed else 6

    p, masters = _full_transform(model, interfaces, body, fixed)
    kf = (p.T @ model.fem.GetStiffnessMatrix() @ p).tocsc()
    mf = (p.T @ model.fem.GetMassMatrix() @ p).tocsc()
    # Shift-invert about sigma < 0 (the free-free stiffness is singular). The shift must be of the
    # order of the first elastic eigenvalue: with sigma = -1 a stiff part (shaft, omega^2 ~ 1e8)
    # leaves K - sigma M singular to round-off and ARPACK returned wrong free-free modes (an extra
    # zero mode, frequencies 10 % off, MAC < 0.3). The reduced model bounds omega_1^2 from above.
    sigma = -0.25 * max(float((2 * np.pi * red_hz[0]) ** 2), 1.0)
    w2, vec = eigsh(kf, k=n_compare + n_rigid, M=mf, sigma=sigma, which="LM")
    order = np.argsort(w2)[n_rigid:]
    full_hz = np.sqrt(np.abs(w2[order])) / (2 * np.pi)
    dofs = (3 * body.node_ids[:, None] + np.arange(3)).ravel()
    full_shapes = (p @ vec[:, order])[dofs]
    return FrequencyComparison(full_hz, red_hz, mac(full_shapes, red_shapes), red_shapes)


def static_interface_check(
    model: FEModel,
    body: ReducedBody,
    interfaces: Sequence[Interface],
    loaded: str,
    fixed: Sequence[str],
    force: Sequence[float] = (1.0, 0, 0),
) -> tuple[np.ndarray, np.ndarray]:
    """Displacement (m) of interface ``loaded`` under a force (N) at its centre, ``fixed`` clamped:
    (full FE, reduced body)."""
    if loaded in fixed:
        raise ValueError(f"loaded interface {loaded!r} must not be among the fixed ones")
    p, masters = _full_transform(model, interfaces, body, fixed)
    kf = (p.T @ model.fem.GetStiffnessMatrix() @ p).tocsc()
    rhs = np.zeros(kf.shape[0])
    j = masters[loaded]
    rhs[j : j + 3] = force
    u_full = spsolve(kf, rhs)[j : j + 3]

    _, stiff, b = reduced_system(body)
    g = np.vstack([interface_motion_map(body, k, b) for k in fixed])
    nsp = null_space(g)
    lmap = interface_motion_map(body, loaded, b)[:3]
    x = np.linalg.solve(nsp.T @ stiff @ nsp, nsp.T @ lmap.T @ np.asarray(force, float))
    return u_full, lmap @ nsp @ x


def clamped_modes(model: FEModel, held: Sequence[str], n: int) -> tuple[np.ndarray, np.ndarray]:
    """Natural frequencies (Hz) and full-size mode shapes (3 n_nodes, n) of the full FE model with every
    node of the node sets ``held`` fixed (RBE2 interfaces clamped), lowest first."""
    nodes = np.concatenate([model.node_sets[k] for k in held]) if held else np.zeros(0, dtype=int)
    free = np.setdiff1d(np.arange(3 * model.n_nodes), (3 * nodes[:, None] + np.arange(3)).ravel())
    k = model.fem.GetStiffnessMatrix()[free][:, free].tocsc()
    m = model.fem.GetMassMatrix()[free][:, free].tocsc()
    w2, v = eigsh(k, k=n, M=m, sigma=0, which="LM")
    order = np.argsort(w2)
    shapes = np.zeros((3 * model.n_nodes, n))
    shapes[free] = v[:, order]
    return np.sqrt(np.abs(w2[order])) / (2 * np.pi), shapes
