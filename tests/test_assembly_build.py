"""Assembly building blocks: fast mesh law, frame rotation, model checks."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox import gears
from mbs_gearbox.bearings import BearingGeometry, axial_play
from mbs_gearbox.mbs import build_gearbox
from mbs_gearbox.mbs.mesh_law import FastMeshForce
from mbs_gearbox.model import from_dict, load
from mbs_gearbox.parts import derive, prepare
from mbs_gearbox.parts.frame import rotation_to_z

ROOT = Path(__file__).resolve().parents[1]


def test_fast_mesh_force_equals_vectorised_law():
    tab = derive(load(ROOT / "models" / "quickstart.toml")).pairs[0].table
    fast = FastMeshForce(tab, 0.36, 0.05, 60e-6)
    rng = np.random.default_rng(1)
    p, d, dt = rng.uniform(-2, 2, 3000), rng.uniform(-8e-5, 2e-5, 3000), rng.normal(0, 1e-3, 3000)
    ref = gears.line_of_action_force(tab, p, d, dt, 0.36, 0.05, 60e-6)
    mine = np.array([fast(*x) for x in zip(p, d, dt)])
    assert (ref > 0).sum() > 100 and (ref < 0).sum() > 100  # both flanks and the gap are exercised
    np.testing.assert_allclose(mine, ref, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("e", [(1, 0, 0), (0, 1, 0), (0, 0, -1), (-1, 0, 0), (1, 2, 3)])
def test_rotation_to_z_is_proper(e):
    R = rotation_to_z(np.array(e, float))
    np.testing.assert_allclose(R @ np.array(e) / np.linalg.norm(e), [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)


def test_axial_play_of_deep_groove_ball_bearing():
    # Harris & Kotzalas (2007) sec. 2.3: free contact angle cos a0 = 1 - Pd / (2 B D), axial play
    # 2 B D sin a0; for Pd = 10 um, D = 11.11 mm, B = 0.05: a0 = 7.69 deg, play = 148.7 um
    g = BearingGeometry("deep_groove_ball", 9, 0.01111, 0.0535, 0.0, 0.52, 0.53, 10e-6)
    assert axial_play(g) == pytest.approx(2 * 0.05 * 0.01111 * np.sin(np.arccos(1 - 10e-6 / (2 * 0.05 * 0.01111))))
    assert axial_play(g) == pytest.approx(148.7e-6, rel=2e-3)


def test_bore_outside_the_walls_is_named(tmp_path):
    data = tomllib.loads((ROOT / "models" / "quickstart.toml").read_text())
    data["housing"]["box"]["size"] = [0.225, 0.130, 0.300]  # far wall 0.3 m away from the rear bearings
    m = from_dict(data)
    with pytest.raises(ValueError, match="in_rear"):
        build_gearbox(prepare(m))


def test_rotated_model_records_rotated_vectors(tmp_path):
    """The same gearbox turned by Q (z -> x, x -> y, y -> z) records Q times the bearing loads."""
    from mbs_gearbox.record import read_mcap
    from mbs_gearbox.simulate.operating_point import run_operating_point

    Q = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    base = tomllib.loads((ROOT / "models" / "quickstart.toml").read_text())
    base["housing"] = {"kind": "rigid"}
    for b in base["bearings"]:
        b.update(type="linear", radial_stiffness=2e9, axial_stiffness=2e9, tilt_stiffness=0.0)
    turned = tomllib.loads((ROOT / "models" / "quickstart.toml").read_text())
    turned["housing"] = base["housing"]
    turned["bearings"] = base["bearings"]
    for s in turned["shafts"]:
        s["position"] = (Q @ np.array(s["position"])).tolist()
        s["direction"] = (Q @ np.array(s["direction"])).tolist()
    loads = []
    for k, data in enumerate((base, turned)):
        r = run_operating_point(from_dict(data), duration=0.005, output=tmp_path / f"{k}.mcap", progress=False)
        d = read_mcap(r.output)
        loads.append(np.array([d[f"/bearing/{n}/force"].values.mean(0) for n in ("in_front", "out_rear")]))
    f0, f1 = loads
    # the simulation frame of both is the same, so the match is to round-off
    np.testing.assert_allclose(f1[:, :3], f0[:, :3] @ Q.T, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(f1[:, 3:], f0[:, 3:] @ Q.T, rtol=1e-9, atol=1e-6)


def test_compiled_bearing_state_law_equals_the_python_chain():
    """The fused compiled law (``MapLaw.housing_load``, used by the time-domain element) against the
    Python chain it replaces: ``tilt_rates`` + ``MapLaw.__call__`` (BearingForceLaw.force_and_flag with
    the map's ``evaluate``-based tangent) + ``inner_ring_law`` sign, for ball, roller and mirrored
    (negative-thrust) bearings of the two-stage and tracked-vehicle models."""
    from mbs_gearbox.mbs.bearing_element import MapLaw, tilt_rates
    from mbs_gearbox.parts.bearings import map_mirror, mirrored, time_domain_map

    two = load(ROOT / "models" / "two_stage_helical.toml")
    tv = load(ROOT / "models" / "tracked_vehicle_6th.toml")
    chosen = [(two, b) for b in two.bearings[:2]]  # a ball pair and a roller bearing
    chosen += [(tv, b) for b in tv.bearings if b.thrust_direction == "negative"][:1]
    assert any(mirrored(b) for _, b in chosen) and not all(mirrored(b) for _, b in chosen)
    laws = [MapLaw(time_domain_map(m, b), b.damping_factor, map_mirror(b)) for m, b in chosen]
    rng = np.random.default_rng(7)
    for law in laws:
        m = law.law.stiffness_map
        for _ in range(40):
            # inside and outside the map box, with spin angle and spin speed in the raw rotation state
            ur = rng.uniform(0, 1.3) * m.upper[0]
            phi = rng.uniform(0, 2 * np.pi)
            state = np.concatenate(
                (
                    [ur * np.cos(phi), ur * np.sin(phi), rng.uniform(1.3 * m.lower[1], 1.3 * m.upper[1])],
                    rng.uniform(-1.2, 1.2, 2) * m.upper[2],
                    [rng.uniform(-np.pi, np.pi)],
                    rng.normal(0, 1e-3, 3),
                    rng.normal(0, 1e-2, 2),
                    [rng.uniform(100, 400)],
                )
            )
            rx_t, ry_t = tilt_rates(state[3:6], state[9:12])
            q = np.array([*state[:3], state[3], state[4], 0.0])
            v = np.array([*state[6:9], rx_t, ry_t, 0.0])
            ref = -np.asarray(law(q, v))
            got = np.asarray(law.housing_load(state))
            scale = np.abs(m.values).max()
            np.testing.assert_allclose(got, ref, rtol=1e-11, atol=1e-11 * scale)
