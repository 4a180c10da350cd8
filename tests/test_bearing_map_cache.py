"""The on-disk cache of generated bearing stiffness maps (:func:`mbs_gearbox.parts.bearings.generated_map`).

A cached map must be the map the quasi-static model tabulates for that bearing and box, bit for bit; a key that
missed the geometry, the box or the model's source would hand one bearing's map to another (or an edited model's
stale map): the checks below compare against a fresh tabulation and against a second bearing.
"""

from __future__ import annotations

import numpy as np

from mbs_gearbox.bearings import StiffnessMap
from mbs_gearbox.bearings.geometry import b71907_e_pair, bearing_209
from mbs_gearbox.parts import bearings as pb


def test_cached_map_is_the_tabulated_map(tmp_path, monkeypatch):
    """The first call tabulates (miss), the second reads the cache (hit); both equal ``from_bearing`` exactly,
    and the cached map evaluates like the fresh one (its spline coefficients are rebuilt from the values)."""
    monkeypatch.setenv("MBS_GEARBOX_CACHE", str(tmp_path))
    g = bearing_209()
    box = (2e-5, (-3e-5, 3e-5), 1e-3)
    fresh = StiffnessMap.from_bearing(g, u_max=box[0], uz_range=box[1], t_max=box[2])
    first = pb.generated_map(g, *box)
    assert len(list(tmp_path.glob("*.npz"))) == 1
    second = pb.generated_map(g, *box)
    for m in (first, second):
        np.testing.assert_array_equal(m.values, fresh.values)
        np.testing.assert_array_equal(m.lower, fresh.lower)
        np.testing.assert_array_equal(m.upper, fresh.upper)
        assert m.provenance == fresh.provenance
    q = np.array([1e-5, -4e-6, 5e-6, 2e-4, -1e-4])
    F0, K0, _ = fresh.evaluate(q)
    F1, K1, _ = second.evaluate(q)
    np.testing.assert_array_equal(F1, F0)
    np.testing.assert_array_equal(K1, K0)


def test_cache_key_holds_geometry_box_and_source(tmp_path, monkeypatch):
    """Another bearing, another box or an edited bearing model each make a new entry, not a hit on the old one."""
    monkeypatch.setenv("MBS_GEARBOX_CACHE", str(tmp_path))
    box = (2e-5, (-3e-5, 3e-5), 1e-3)
    a = pb.generated_map(bearing_209(), *box)
    b = pb.generated_map(b71907_e_pair(), *box)
    assert not np.allclose(a.values, b.values)
    pb.generated_map(bearing_209(), 3e-5, box[1], box[2])
    monkeypatch.setattr(pb, "_map_source", lambda: "an edited bearing model")
    pb.generated_map(bearing_209(), *box)
    assert len(list(tmp_path.glob("*.npz"))) == 4
