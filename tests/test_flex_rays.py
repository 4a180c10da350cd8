"""Ray casting on a grid (:mod:`mbs_gearbox.flex.rays`) and the outer skin built on it.

References: an all-pairs Moller-Trumbore test written here (every ray against every triangle, no grid),
and the closed form of a hollow box, whose outer skin is its six outer faces, 2 (ab + bc + ca).
"""

from __future__ import annotations

import numpy as np
import pytest

from mbs_gearbox.flex.mesh import fe_model_from_occ, skin
from mbs_gearbox.flex.rays import any_hit


def all_pairs(origins: np.ndarray, dirs: np.ndarray, tri: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    v0, e1, e2 = tri[:, 0], tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    h = np.cross(dirs[:, None], e2[None])
    det = np.einsum("rtk,tk->rt", h, e1)
    ok = np.abs(det) > 1e-14 * np.ptp(tri.reshape(-1, 3), axis=0).max() ** 2
    inv = np.where(ok, 1 / np.where(ok, det, 1), 0)
    s = origins[:, None] - v0[None]
    u = np.einsum("rtk,rtk->rt", s, h) * inv
    q = np.cross(s, e1[None])
    v = np.einsum("rtk,rtk->rt", dirs[:, None], q) * inv
    t = np.einsum("rtk,tk->rt", q, e2) * inv
    return (ok & (u >= -tol) & (v >= -tol) & (u + v <= 1 + tol) & (t > 0)).any(axis=1)


def test_grid_walk_finds_what_all_pairs_find():
    """500 random triangles of all sizes and 2000 rays from points spread over and around them: the grid
    walk answers as the all-pairs test, ray by ray (a cell the walk skips, a triangle missing from a cell
    it overlaps, or a wrong step direction would each lose hits). Rays without a direction hit nothing."""
    rng = np.random.default_rng(3)
    centres = rng.uniform(-1, 1, (500, 3))
    tri = centres[:, None] + rng.normal(scale=rng.uniform(0.01, 0.3, (500, 1, 1)), size=(500, 3, 3))
    origins = rng.uniform(-1.5, 1.5, (2000, 3))
    dirs = rng.normal(size=(2000, 3))
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    dirs[:5] = 0.0
    dirs[5:10] = np.eye(3)[[0, 1, 2, 0, 1]]  # along the grid axes
    ref = all_pairs(origins, dirs, tri)
    got = any_hit(origins, dirs, tri)
    assert 0.2 < ref.mean() < 0.9  # a mix of hits and misses
    np.testing.assert_array_equal(got, ref)
    assert not got[:5].any()


def test_outer_skin_of_a_hollow_box_is_its_outer_faces():
    """Closed box 0.3 x 0.2 x 0.1 m with a 10 mm wall: the skin is the outer boundary, area 2 (ab + bc + ca)
    = 0.22 m^2 exactly (flat faces), every skin triangle on the outer box and none on the cavity."""
    import netgen.occ as occ

    from mbs_gearbox.flex.geometry import Material

    a, b, c, t = 0.3, 0.2, 0.1, 0.01
    outer = occ.Box(occ.Pnt(0, 0, 0), occ.Pnt(a, b, c))
    shape = outer - occ.Box(occ.Pnt(t, t, t), occ.Pnt(a - t, b - t, c - t))
    shape.faces.name = "outer"
    model = fe_model_from_occ(shape, Material(2.1e11, 0.3, 7850.0), 0.03, [])
    boundary, outer_skin = skin(model.positions, model.elements)
    p = model.positions[outer_skin]
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()
    assert area == pytest.approx(2 * (a * b + b * c + c * a), rel=1e-9)
    on_outer = np.any(np.isclose(p, 0.0, atol=1e-9) | np.isclose(p, (a, b, c), atol=1e-9), axis=2).all(axis=1)
    assert on_outer.all()
    assert len(boundary) > len(outer_skin)  # the cavity walls are boundary, not skin
