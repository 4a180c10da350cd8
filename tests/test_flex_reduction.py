"""Hurty-Craig-Bampton reduced bodies against their full FE model, Exudyn object, cache.

The HCB reference is the same FE mesh with the same rigid (RBE2) interface idealisation
(Craig & Bampton, AIAA J. 6(7), 1968: the static modes make the interface response exact; the
fixed-interface modes converge from above with the cut-off).
"""

import time

import numpy as np
import pytest

from mbs_gearbox.flex.build import housing_interfaces, reduce_housing
from mbs_gearbox.flex.cache import cache_key, cached_body
from mbs_gearbox.flex.checks import compare_frequencies, static_interface_check
from mbs_gearbox.flex.geometry import Bore, HousingGeometry, Material, MeasurementPoint, Mount
from mbs_gearbox.flex.mesh import mesh_housing
from mbs_gearbox.flex.reduced_body import add_to_mbs, build_reduced_body

F_CUTOFF = 6000.0


def small_housing(h=0.02):
    lx, ly, lz, t = 0.30, 0.22, 0.20, 0.008
    bores = [
        Bore(f"s{i}{lab}", (x, s * (ly / 2 - t / 2), 0.03), (0, s * 1.0, 0), 0.055, 0.085, 0.03)
        for i, x in enumerate((-0.0475, 0.0475))
        for s, lab in ((-1, "a"), (1, "b"))
    ]
    feet = [
        Mount(f"f{i}", (sx * 0.12, sy * 0.08, -lz / 2 - 0.01), "foot", 0.04)
        for i, (sx, sy) in enumerate(((-1, -1), (1, -1), (-1, 1), (1, 1)))
    ]
    return HousingGeometry(
        (lx, ly, lz),
        t,
        Material(2.1e11, 0.3, 7850.0),
        tuple(bores),
        tuple(feet),
        points=(MeasurementPoint("top", (0.0, 0.0, lz / 2)),),
        max_element_size=h,
    )


@pytest.fixture(scope="module")
def reduced():
    geom = small_housing()
    model = mesh_housing(geom)
    itfs = housing_interfaces(geom)
    body, _ = build_reduced_body(model, itfs, f_cutoff=F_CUTOFF)
    feet = [m.face_name for m in geom.mounts]
    return geom, model, itfs, body, feet


def test_mounted_frequencies_and_mac(reduced):
    geom, model, itfs, body, feet = reduced
    assert body.n_static == 6 * (len(itfs) - 1)
    assert body.fixed_interface_hz.max() <= F_CUTOFF
    cmp = compare_frequencies(model, body, itfs, fixed=feet, n_compare=12)
    # HCB converges from above: the reduced body may only be stiffer
    assert np.all(cmp.relative_error > -1e-6)
    # within 1 % below 0.4 x the fixed-interface cut-off (component mode synthesis keeps
    # fixed-interface modes to ~2-3x the band of interest; on this housing 0.5x gave up to 1.3 %)
    band = cmp.full_hz < 0.4 * F_CUTOFF
    assert band.sum() >= 3
    assert np.all(np.abs(cmp.relative_error[band]) < 0.01)
    # MAC on the kept nodes; closely spaced pairs (< 1 % apart) may mix, so compare the best match
    assert np.all(cmp.mac[band][:, band].max(axis=1) > 0.95)


def test_free_free_frequencies(reduced):
    geom, model, itfs, body, feet = reduced
    cmp = compare_frequencies(model, body, itfs, fixed=(), n_compare=6)
    band = cmp.full_hz < 0.4 * F_CUTOFF
    assert band.sum() >= 1
    assert np.all(np.abs(cmp.relative_error[band]) < 0.01)


def test_unit_force_at_bore(reduced):
    geom, model, itfs, body, feet = reduced
    for force in ((1.0, 0, 0), (0, 1.0, 0), (0, 0, 1.0)):
        u_full, u_red = static_interface_check(model, body, itfs, "bore_s1b", feet, force)
        j = int(np.argmax(force))
        assert abs(u_red[j] - u_full[j]) < 0.01 * abs(u_full[j])


def test_exudyn_object_matches_full_model(reduced):
    """End to end: the ObjectFFRFreducedOrder built from the kept nodes only, clamped at its feet
    markers, has the full FE model's mounted frequencies."""
    import exudyn as exu
    import exudyn.itemInterface as eii

    geom, model, itfs, body, feet = reduced
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    handle = add_to_mbs(mbs, body, modal_damping=0.0)
    ground = mbs.AddObject(eii.ObjectGround())
    for name in feet:
        centre = body.interfaces[name].centre
        mg = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=ground, localPosition=list(centre)))
        mbs.AddObject(eii.GenericJoint(markerNumbers=[mg, handle.markers[name]], constrainedAxes=[1] * 6))
    mbs.Assemble()
    values, _ = mbs.ComputeODE2Eigenvalues()
    hz = np.sqrt(np.abs(np.asarray(values))) / (2 * np.pi)
    hz = np.sort(hz[hz > 1.0])[:3]  # the modes below 0.4 x cut-off, as in the test above
    full = compare_frequencies(model, body, itfs, fixed=feet, n_compare=3).full_hz
    np.testing.assert_allclose(hz, full, rtol=0.01)


def test_cache_hit_fast_and_corrupt_entry_rebuilt(tmp_path):
    geom = small_housing(0.03)
    body, hit = reduce_housing(geom, n_modes=6, directory=tmp_path)
    assert not hit
    t0 = time.perf_counter()
    again, hit = reduce_housing(geom, n_modes=6, directory=tmp_path)
    assert hit and time.perf_counter() - t0 < 1.0
    np.testing.assert_array_equal(again.modes, body.modes)
    np.testing.assert_array_equal(again.stiffness_matrix, body.stiffness_matrix)
    # truncate the data file: must be detected, reported and rebuilt
    npz = next(tmp_path.glob("*.npz"))
    npz.write_bytes(npz.read_bytes()[:1000])
    with pytest.warns(RuntimeWarning, match="corrupt"):
        rebuilt, hit = reduce_housing(geom, n_modes=6, directory=tmp_path)
    assert not hit
    np.testing.assert_allclose(rebuilt.fixed_interface_hz, body.fixed_interface_hz, rtol=1e-6)
    # a changed input gives another key
    other = small_housing(0.031)
    assert cache_key(geometry=geom) != cache_key(geometry=other)


def test_stale_version_rebuilt(tmp_path, monkeypatch):
    import mbs_gearbox.flex.cache as cache

    calls = []

    def build():
        calls.append(1)
        return reduce_housing(small_housing(0.03), n_modes=4, use_cache=False)[0]

    cached_body("k1", build, tmp_path)
    monkeypatch.setattr(cache, "package_versions", lambda: {"exudyn": "0.0"})
    with pytest.warns(RuntimeWarning, match="stale"):
        _, hit = cached_body("k1", build, tmp_path)
    assert not hit and len(calls) == 2


def test_mode_shape_png(reduced, tmp_path):
    from mbs_gearbox.report.mode_shapes import plot_mode_shapes

    png = plot_mode_shapes(reduced[3], tmp_path / "modes.png", n_modes=3)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
