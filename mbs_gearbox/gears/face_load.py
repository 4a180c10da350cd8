"""The load across the face width of a sliced mesh: slices of a table, their stiffness, the tilting-moment
fluctuation and the face load factor K_Hbeta at a misalignment.

A table with a load distribution (``MeshTable.slice_load``, from the loaded-tooth-contact model or imported)
is gathered into N equal bands across the face (:func:`face_slices`); the compiled law of the time domain
(:func:`mbs_gearbox.gears.mesh_kernel.sliced_force`) evaluates them, :func:`slice_stiffness` and
:func:`moment_harmonics` linearise them for the frequency domain and :func:`face_load` solves the static load
distribution at a relative tilt (``info``'s K_Hbeta).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .ltca import MeshTable
from .mesh_kernel import sliced_force


def face_slices(table: MeshTable, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The table's slice forces gathered into ``n`` equal bands across the face: ``(S, z, width)``.

    ``S`` (n, P, L) [N], band centres ``z`` (n,) and widths (n,) [m] (the table's slice positions). Each of the
    table's slices gives each band the part of its force that its width shares with the band, so the bands add
    up to the table's load and lie symmetric about the face centre when the table's slices do. ``n = 1`` on a
    table without slices is the one-point mesh (``S`` = the loads, ``z = 0``, width 0).

    Examples
    --------
    >>> t = MeshTable(np.array([0.0, 0.5]), np.array([0.0, 30.0]), np.array([[0.0, 1e-6], [0.0, 2e-6]]),
    ...               np.full((2, 2), 3e7), slice_load=np.full((2, 2, 3), [[0.0], [10.0]]),
    ...               slice_position=np.array([-0.01, 0.0, 0.01]), slice_width=np.full(3, 0.01))
    >>> S, z, w = face_slices(t, 2)
    >>> S[:, 0, 1].round(9).tolist(), z.tolist(), w.tolist()
    ([15.0, 15.0], [-0.0075, 0.0075], [0.015, 0.015])
    """
    P, L = np.shape(table.ste)
    if n < 1:
        raise ValueError(f"the mesh needs at least 1 slice, got {n}")
    if table.n_slices == 0:
        if n > 1:
            raise ValueError(f"{n} slices asked for, but the mesh table has no load distribution across the face")
        return np.broadcast_to(np.asarray(table.load, float), (1, P, L)).copy(), np.zeros(1), np.zeros(1)
    if n > table.n_slices:
        raise ValueError(f"{n} slices asked for, but the mesh table has {table.n_slices}")
    zt, wt = np.asarray(table.slice_position, float), np.asarray(table.slice_width, float)
    lo, hi = zt - 0.5 * wt, zt + 0.5 * wt
    edges = np.linspace(lo[0], hi[-1], n + 1)
    share = np.clip(np.minimum(hi[None], edges[1:, None]) - np.maximum(lo[None], edges[:-1, None]), 0.0, None) / wt
    S = np.einsum("gj,plj->gpl", share, np.asarray(table.slice_load, float))
    return S, 0.5 * (edges[1:] + edges[:-1]), np.diff(edges)


def _bracket(loads: np.ndarray, load: float) -> tuple[int, float]:
    k = int(np.clip(np.searchsorted(loads, load, side="right") - 1, 0, len(loads) - 2))
    return k, float(np.clip(load, loads[0], loads[-1]))


def slice_shares(table: MeshTable, n: int, load: float) -> np.ndarray:
    """Each band's share (n, P) of a small load increment at ``load`` [N]: ``dF_g / dF`` at fixed mesh position,
    from the table's load bracket around ``load``. The shares add up to 1 at every position."""
    S, _, _ = face_slices(table, n)
    loads = np.asarray(table.load, float)
    if loads.size < 2:
        return S[:, :, 0] / max(float(loads[0]), 1e-300)
    k, _ = _bracket(loads, load)
    return (S[:, :, k + 1] - S[:, :, k]) / (loads[k + 1] - loads[k])


def slice_stiffness(table: MeshTable, n: int, load: float) -> tuple[np.ndarray, np.ndarray]:
    """Mean stiffness of each band over the mesh cycle at ``load`` [N/m] and the band centres [m].

    ``k_g = mean_p(share_g(p) k(p))`` with ``k(p)`` the table's stiffness at ``load``: the bands add up to the
    mean mesh stiffness, and a uniform face gives ``k / n`` each. Their moments ``sum k_g z_g`` and
    ``sum k_g z_g^2`` are the mesh's tilt coupling and tilt stiffness.

    Examples
    --------
    >>> loads = np.array([0.0, 1000.0])
    >>> t = MeshTable(np.array([0.0, 0.5]), loads, np.array([[0.0, 2.5e-6]] * 2), np.full((2, 2), 4e8),
    ...               slice_load=np.repeat((loads / 4)[None, :, None], 2, 0).repeat(4, 2),
    ...               slice_position=np.array([-7.5e-3, -2.5e-3, 2.5e-3, 7.5e-3]), slice_width=np.full(4, 5e-3))
    >>> k, z = slice_stiffness(t, 4, 500.0)
    >>> (k / 1e6).round(6).tolist(), round(float(k @ z**2), 3)   # 4e8 (b^2/12)(1 - 1/n^2) for b = 20 mm
    ([100.0, 100.0, 100.0, 100.0], 12500.0)
    """
    _, z, _ = face_slices(table, n)
    k_p = table.stiffness_at_load(_bracket(np.asarray(table.load, float), load)[1])
    return (slice_shares(table, n, load) * k_p[None, :]).mean(axis=1), z


def moment_harmonics(table: MeshTable, n: int, load: float, harmonics: int) -> np.ndarray:
    """Complex amplitudes ``C_k - i S_k`` (k = 1..harmonics) of the tilting moment ``M(p) = sum z_g F_g(p)``
    [N m] of the bands along the aligned loaded path (each position at its STE under ``load``): the moment a
    helical mesh puts on its gears as its contact lines sweep across the face, at constant total load."""
    S, z, _ = face_slices(table, n)
    loads = np.asarray(table.load, float)
    k, f = _bracket(loads, load)
    w = (f - loads[k]) / (loads[k + 1] - loads[k]) if loads.size > 1 else 0.0
    M = z @ ((1.0 - w) * S[:, :, k] + w * S[:, :, min(k + 1, loads.size - 1)])
    c = np.fft.rfft(M) * 2 / M.size
    return (c.real[1 : harmonics + 1] + 1j * c.imag[1 : harmonics + 1]).astype(complex)


def peak_line_load(w: np.ndarray) -> np.ndarray:
    """Largest line load of equal bands ``w`` (..., n) [N/m], the face ends included: the end values are the first
    and last band's extrapolated linearly by half a band (the line load at the face edge), so a linear
    distribution gives its true peak and not the value half a band inside.

    Examples
    --------
    >>> peak_line_load(np.array([[1.0, 2.0, 3.0, 4.0], [0.0, 0.0, 1.0, 3.0]])).tolist()
    [4.5, 4.0]
    """
    w = np.asarray(w, float)
    if w.shape[-1] < 2:
        return w[..., 0]
    ends = np.stack((w[..., 0] - 0.5 * (w[..., 1] - w[..., 0]), w[..., -1] + 0.5 * (w[..., -1] - w[..., -2])), -1)
    return np.maximum(w.max(axis=-1), ends.max(axis=-1))


@dataclass(frozen=True)
class FaceLoad:
    """Static load distribution across the face at each mesh position of a table.

    Attributes
    ----------
    z, width : ndarray (n,)
        Band centres and widths [m].
    line_load : ndarray (P, n)
        Line load of each band [N/m].
    approach : ndarray (P,)
        Compression of the face centre that carries the load [m].
    """

    z: np.ndarray
    width: np.ndarray
    line_load: np.ndarray
    approach: np.ndarray

    @property
    def k_h_beta(self) -> np.ndarray:
        """Face load factor ``w_max / w_m`` at each position (ISO 6336-1 K_Hbeta of the distribution)."""
        w = self.line_load
        return peak_line_load(w) / (np.sum(w * self.width, axis=1) / self.width.sum())

    @property
    def load_centre(self) -> np.ndarray:
        """Centre of the load from the face centre at each position [m]."""
        F = self.line_load * self.width
        return (F @ self.z) / F.sum(axis=1)


def face_load(table: MeshTable, n: int, load: float, tilt: float) -> FaceLoad:
    """The load distribution of ``n`` bands at the total ``load`` [N] and the relative tilt ``tilt`` [rad] (the
    compression of the band at ``z`` grows by ``z tilt``), at each position of the table: the compiled sliced law
    solved for the compression that carries ``load`` (bisection).

    Examples
    --------
    A uniform face 20 mm wide, 4e8 N/m, tilted by 1 mrad under 1000 N: the compression across the face changes by
    20 um, more than the mean 2.5 um, so only part of the face carries (ISO 6336-1: K_Hbeta = sqrt(2 F_by c / w_m)
    = sqrt(2 x 20e-6 x 2e10 / 5e4) = 4.0 for a continuous face).

    >>> loads = np.linspace(0.0, 20000.0, 9)
    >>> t = MeshTable(np.array([0.0, 0.5]), loads, np.array([loads / 4e8] * 2), np.full((2, 9), 4e8),
    ...               slice_load=np.repeat((loads / 40)[None, :, None], 2, 0).repeat(40, 2),
    ...               slice_position=-0.01 + 5e-4 * (np.arange(40) + 0.5), slice_width=np.full(40, 5e-4))
    >>> round(float(face_load(t, 40, 1000.0, 1e-3).k_h_beta[0]), 2)
    4.0
    """
    S, z, width = face_slices(table, n)
    loads = np.asarray(table.load, float)
    ste = np.asarray(table.ste, float)
    if loads[0] > 0:
        loads = np.concatenate(([0.0], loads))
        ste = np.hstack((np.zeros((len(ste), 1)), ste))
        S = np.concatenate((np.zeros(S.shape[:2] + (1,)), S), axis=2)
    P = ste.shape[0]
    grid = np.asarray(table.position, float)
    line, approach = np.zeros((P, z.size)), np.zeros(P)
    span = float(abs(tilt) * (np.max(np.abs(z)) if z.size else 0.0))
    for i in range(P):
        # this position only (a grid of one period), drive flank only (a backlash of 1 m)
        args = (grid[i : i + 1].repeat(2) + np.array([0.0, 1.0]), ste[[i, i]], loads, S[:, [i, i]], z, 1.0, 0.0, 1.0)
        out = np.zeros(z.size)

        def carried(d: float) -> float:
            out[:] = 0.0
            return sliced_force(*args, float(grid[i]), d, tilt, 0.0, 0.0, out)[0]

        lo, hi = float(ste[i, 0]) - span, float(ste[i, -1]) + span + 1e-9
        while carried(hi) < load:
            hi += 2.0 * (hi - lo)
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if carried(mid) < load else (lo, mid)
        carried(hi)
        line[i], approach[i] = out / width if width.any() else out, hi
    return FaceLoad(z, width, line, approach)
