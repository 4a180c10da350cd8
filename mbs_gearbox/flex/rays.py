"""Which rays hit a triangle set: a uniform grid walked cell by cell (Amanatides & Woo, 1987) with the
Moller-Trumbore (1997) ray-triangle test, compiled with numba.

The outer skin of a mesh (:func:`mbs_gearbox.flex.mesh.outer_triangles`) casts one ray per boundary
triangle; testing every ray against every triangle costs T^2 (16 s for 19 000 triangles), the grid
walk about T x (cells crossed) x (triangles per cell).

Example
-------
>>> import numpy as np
>>> from mbs_gearbox.flex.rays import any_hit
>>> tri = np.array([[[0, 0, 1], [1, 0, 1], [0, 1, 1]]], float)   # one triangle in the plane z = 1
>>> origins = np.array([[0.2, 0.2, 0.0], [0.2, 0.2, 0.0], [2.0, 2.0, 0.0]])
>>> dirs = np.array([[0, 0, 1.0], [0, 0, -1.0], [0, 0, 1.0]])
>>> any_hit(origins, dirs, tri).tolist()
[True, False, False]
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: relative tolerance of the barycentric coordinates (a ray through an edge hits both triangles)
EDGE_TOLERANCE = 1e-9


def _grid(tri: np.ndarray, cells_per_triangle: float = 2.0) -> tuple:
    """Grid over the triangles' box: (lower corner, cell size, cells per axis, CSR start, triangle ids)."""
    lo = tri.min(axis=(0, 1))
    hi = tri.max(axis=(0, 1))
    span = np.maximum(hi - lo, 1e-12 * max(float(np.max(hi - lo)), 1e-300))
    # about one cell per triangle edge length, at most 2^21 cells
    n_cells = min(cells_per_triangle * len(tri), 2.0**21)
    size = float((np.prod(span) / max(n_cells, 1.0)) ** (1.0 / 3.0))
    n = np.maximum(np.ceil(span / size).astype(np.int64), 1)
    size_v = span / n
    tmin = np.floor((tri.min(axis=1) - lo) / size_v).astype(np.int64)
    tmax = np.floor((tri.max(axis=1) - lo) / size_v).astype(np.int64)
    tmin, tmax = np.clip(tmin, 0, n - 1), np.clip(tmax, 0, n - 1)
    counts = np.prod(tmax - tmin + 1, axis=1)
    start, items = _fill(tmin, tmax, counts, n)
    return lo, size_v, n, start, items


@njit(cache=True)
def _fill(tmin, tmax, counts, n):
    cell_ids = np.empty(counts.sum(), np.int64)
    tri_ids = np.empty(counts.sum(), np.int64)
    k = 0
    for t in range(len(tmin)):
        for i in range(tmin[t, 0], tmax[t, 0] + 1):
            for j in range(tmin[t, 1], tmax[t, 1] + 1):
                for m in range(tmin[t, 2], tmax[t, 2] + 1):
                    cell_ids[k] = (i * n[1] + j) * n[2] + m
                    tri_ids[k] = t
                    k += 1
    order = np.argsort(cell_ids, kind="mergesort")
    cell_ids, tri_ids = cell_ids[order], tri_ids[order]
    start = np.zeros(n[0] * n[1] * n[2] + 1, np.int64)
    for c in cell_ids:
        start[c + 1] += 1
    for c in range(1, len(start)):
        start[c] += start[c - 1]
    return start, tri_ids


@njit(cache=True)
def _hits(origins, dirs, v0, e1, e2, lo, size, n, start, items, det_min, tol):
    out = np.zeros(len(origins), np.bool_)
    for r in range(len(origins)):
        o, d = origins[r], dirs[r]
        cell = np.empty(3, np.int64)
        step = np.empty(3, np.int64)
        t_next = np.empty(3)
        t_delta = np.empty(3)
        for a in range(3):
            # origins lie just off a triangle of the set: inside its box, but for round-off
            c = min(max(int(np.floor((o[a] - lo[a]) / size[a])), 0), n[a] - 1)
            cell[a] = c
            if d[a] > 0:
                step[a] = 1
                t_next[a] = (lo[a] + (c + 1) * size[a] - o[a]) / d[a]
                t_delta[a] = size[a] / d[a]
            elif d[a] < 0:
                step[a] = -1
                t_next[a] = (lo[a] + c * size[a] - o[a]) / d[a]
                t_delta[a] = -size[a] / d[a]
            else:
                step[a] = 0
                t_next[a] = np.inf
                t_delta[a] = np.inf
        for _ in range(n[0] + n[1] + n[2] + 3):  # a straight ray crosses at most this many cells
            c = (cell[0] * n[1] + cell[1]) * n[2] + cell[2]
            for k in range(start[c], start[c + 1]):
                t = items[k]
                hx = d[1] * e2[t, 2] - d[2] * e2[t, 1]
                hy = d[2] * e2[t, 0] - d[0] * e2[t, 2]
                hz = d[0] * e2[t, 1] - d[1] * e2[t, 0]
                det = hx * e1[t, 0] + hy * e1[t, 1] + hz * e1[t, 2]
                if abs(det) <= det_min:
                    continue
                inv = 1.0 / det
                sx, sy, sz = o[0] - v0[t, 0], o[1] - v0[t, 1], o[2] - v0[t, 2]
                u = (sx * hx + sy * hy + sz * hz) * inv
                if u < -tol or u > 1 + tol:
                    continue
                qx = sy * e1[t, 2] - sz * e1[t, 1]
                qy = sz * e1[t, 0] - sx * e1[t, 2]
                qz = sx * e1[t, 1] - sy * e1[t, 0]
                v = (d[0] * qx + d[1] * qy + d[2] * qz) * inv
                if v < -tol or u + v > 1 + tol:
                    continue
                if (qx * e2[t, 0] + qy * e2[t, 1] + qz * e2[t, 2]) * inv > 0:
                    out[r] = True
                    break
            if out[r]:
                break
            a = 0
            if t_next[1] < t_next[a]:
                a = 1
            if t_next[2] < t_next[a]:
                a = 2
            cell[a] += step[a]
            if cell[a] < 0 or cell[a] >= n[a]:
                break
            t_next[a] += t_delta[a]
    return out


def any_hit(origins: np.ndarray, dirs: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """For each ray (origin, direction) whether it hits one of the triangles ``tri`` (t, 3, 3) at a
    parameter > 0 (barycentric tolerance :data:`EDGE_TOLERANCE`; triangles seen edge-on are skipped; a
    ray without a finite, nonzero direction hits nothing)."""
    tri = np.ascontiguousarray(tri, float)
    origins, dirs = np.asarray(origins, float), np.asarray(dirs, float)
    ok = np.all(np.isfinite(origins), axis=1) & np.all(np.isfinite(dirs), axis=1) & np.any(dirs != 0, axis=1)
    out = np.zeros(len(origins), bool)
    if len(tri) == 0 or not ok.any():
        return out
    scale = float(np.ptp(tri.reshape(-1, 3), axis=0).max())
    lo, size, n, start, items = _grid(tri)
    v0 = np.ascontiguousarray(tri[:, 0])
    e1 = np.ascontiguousarray(tri[:, 1] - tri[:, 0])
    e2 = np.ascontiguousarray(tri[:, 2] - tri[:, 0])
    out[ok] = _hits(
        np.ascontiguousarray(origins[ok]),
        np.ascontiguousarray(dirs[ok]),
        v0,
        e1,
        e2,
        lo,
        size,
        n,
        start,
        items,
        1e-14 * scale**2,
        EDGE_TOLERANCE,
    )
    return out
