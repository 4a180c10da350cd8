"""Derived parts, static bearing loads and the ``info`` command against independent references."""

from __future__ import annotations

import copy
import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.model import ModelError, from_dict, load
from mbs_gearbox.parts import derive, shaft_speed_ratios, solve_statics

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "models"


def test_two_stage_centre_distance_and_ratio_from_the_paper() -> None:
    """Seed paper 001 (ISMA 2018), Table 1 and sect. 3.2: centre distance 95 mm for both stages from
    the given profile shifts; overall ratio 43/28 x 38/33 = 1.768."""
    parts = derive(load(MODELS / "two_stage_helical.toml"))
    for p in parts.pairs:
        assert p.geometry.a_w == pytest.approx(0.095, abs=1e-4)
    overall = 1.0 / abs(parts.ratios["output"])
    assert overall == pytest.approx(43 / 28 * 38 / 33, rel=1e-12)
    assert round(overall, 3) == 1.768


def test_tracked_vehicle_mean_mesh_force_matches_paper() -> None:
    """Seed paper 002, sect. 7.1.2: mean mesh force about 17.76 kN (rigid housing) at the 6th-gear
    load; the model's load torque was chosen from it, so the torque flow must give it back."""
    parts = derive(load(MODELS / "tracked_vehicle_6th.toml"))
    assert parts.pair("pair_1").nominal_force == pytest.approx(17757.9, rel=0.01)


def test_speed_ratios_follow_tooth_counts() -> None:
    m = load(MODELS / "two_stage_helical.toml")
    r = shaft_speed_ratios(m)
    assert r["countershaft"] == pytest.approx(-28 / 43)
    assert r["output"] == pytest.approx(28 / 43 * 33 / 38)


def test_centre_distance_mismatch_is_reported_with_the_key() -> None:
    d = tomllib.loads((MODELS / "quickstart.toml").read_text())
    d["shafts"][1]["position"] = [0.0945, 0.0, 0.0]
    with pytest.raises(ModelError) as exc:
        derive(from_dict(d, "bad.toml"))
    text = str(exc.value)
    assert "gear_pairs[0]" in text and "working centre distance" in text and "95.0001 mm" in text


@pytest.mark.parametrize(
    "change, expected",
    [
        ({"teeth": 8, "profile_shift": -0.5}, "undercut"),
        ({"profile_shift": 1.4}, "interferes"),
    ],
)
def test_geometry_errors_name_the_pair(change: dict, expected: str) -> None:
    d = tomllib.loads((MODELS / "quickstart.toml").read_text())
    d["gears"][0].update(change)
    with pytest.raises(ModelError) as exc:
        derive(from_dict(d, "bad.toml"))
    assert "gear_pairs[0]" in str(exc.value) and expected in str(exc.value)


def test_gear_body_without_rim_names_the_gear() -> None:
    """A gear bore at least as large as the root diameter leaves no gear body: the tooth-stiffness model
    (:mod:`mbs_gearbox.gears.ltca`) needs bore < d_f. The pinion of the quick start has d_f = 28 x 2.5 /
    cos 20 deg - 2 x 1.25 x 2.5 = 68.24 mm (ISO 21771, x = 0), so a 70 mm bore is refused with its key and a
    60 mm bore is not."""
    d = tomllib.loads((MODELS / "quickstart.toml").read_text())
    d["gears"][0]["bore"] = 0.070
    with pytest.raises(ModelError) as exc:
        derive(from_dict(d, "bad.toml"))
    text = str(exc.value)
    assert "gears[0].bore: the gear body has no rim: its bore 70 mm" in text
    d_f = 28 * 2.5 / math.cos(math.radians(20)) - 2 * 1.25 * 2.5 + 2 * 2.5 * d["gears"][0].get("profile_shift", 0.0)
    assert f"root diameter {d_f:.4g} mm" in text
    d["gears"][0]["bore"] = 0.060
    derive(from_dict(d, "ok.toml"))


def test_worm_centre_distance_below_the_wheel_radius_names_the_pair() -> None:
    """The worm mesh needs a centre distance above the wheel's reference radius (73 teeth x 1 mm / 2 =
    36.5 mm); a wheel shaft 30 mm from the worm axis is a model error of the pair, not a ValueError from the
    worm geometry when the system is built."""
    d = tomllib.loads((MODELS / "window_lift_worm.toml").read_text())
    d["shafts"][1]["position"][1] = 0.030
    with pytest.raises(ModelError) as exc:
        derive(from_dict(d, "bad.toml"))
    assert "gear_pairs[0]: worm pair 'worm_mesh'" in str(exc.value) and "d2/2 = 0.0365 m" in str(exc.value)


def _simply_supported_quickstart() -> dict:
    """The quickstart with bearings that carry forces but no moments (simple supports)."""
    d = tomllib.loads((MODELS / "quickstart.toml").read_text())
    for b in d["bearings"]:
        for k in ("pitch_diameter", "element_diameter", "element_count", "clearance"):
            b.pop(k)
        b.update(type="linear", radial_stiffness=2e8, axial_stiffness=1e8, tilt_stiffness=0.0)
    return d


def _pinion_mesh_force() -> tuple[np.ndarray, np.ndarray]:
    """Force of the wheel on the right-hand pinion (turning +z, driving) and its point, by hand.

    (The shifts -0.0054/+0.2314 put the working centre distance 0.1 um from the 95 mm shaft
    distance; the operating pressure angle follows the shaft distance.) Tangential force F_t = T1 / r_w1 at the
    working pitch point, radial F_r = F_t tan(alpha_wt),
    axial F_a = F_t tan(beta_w) with tan(beta_w) = tan(beta_b)/cos(alpha_wt) (ISO 21771 relations
    written out here); the tooth normal of a right-hand helix in the pitch plane is
    (cos b e_t - sin b e_z), so the wheel pushes the pinion with -F_t e_t + F_a e_z.
    """
    z1, z2 = 28, 43
    beta, alpha_n = math.radians(20), math.radians(20)
    alpha_t = math.atan(math.tan(alpha_n) / math.cos(beta))
    a = 0.095  # shaft distance in the model
    r_w1 = a * z1 / (z1 + z2)
    m_t = 2.5e-3 / math.cos(beta)
    # operating pressure angle at the actual shaft distance: cos(alpha_wt) = (r_b1 + r_b2) / a
    alpha_wt = math.acos((z1 + z2) * m_t * math.cos(alpha_t) / 2 / a)
    beta_b = math.atan(math.tan(beta) * math.cos(alpha_t))
    Ft = 100.0 * z1 / z2 / r_w1
    Fr = Ft * math.tan(alpha_wt)
    Fa = Ft * math.tan(beta_b) / math.cos(alpha_wt)
    # pinion at the origin, wheel at +x: pitch point (r_w1, 0, 0.060); the pinion surface moves +y there
    return np.array([-Fr, -Ft, Fa]), np.array([r_w1, 0.0, 0.060])


def test_static_bearing_loads_equal_lever_rule_of_a_simply_supported_pinion_shaft() -> None:
    """Moments about one support give the other support's reaction (exact for simple supports)."""
    st = solve_statics(derive(from_dict(_simply_supported_quickstart())))
    F, P = _pinion_mesh_force()
    A = np.array([0.0, 0.0, 0.0125])
    L = 0.1075 - 0.0125
    M_A = np.cross(P - A, F)
    F_B = np.array([-M_A[1] / L, M_A[0] / L])  # reaction on the shaft at B (x, y)
    F_A = -F[:2] - F_B
    # the bearing load on the housing is minus the reaction on the shaft
    np.testing.assert_allclose(st.bearings["in_front"].force[:2], -F_A, rtol=1e-6, atol=1e-6 * abs(F[1]))
    np.testing.assert_allclose(st.bearings["in_rear"].force[:2], -F_B, rtol=1e-6, atol=1e-6 * abs(F[1]))
    axial = st.bearings["in_front"].force[2] + st.bearings["in_rear"].force[2]
    assert axial == pytest.approx(F[2], rel=1e-6)


def test_rolling_bearings_keep_the_pinion_shaft_in_equilibrium() -> None:
    """With real deep-groove bearings (which also carry moments once axially loaded) the bearing
    loads still balance the hand-computed mesh force and its moment about the shaft (Newton's third
    law on the free body of the shaft)."""
    st = solve_statics(derive(load(MODELS / "quickstart.toml")))
    F, P = _pinion_mesh_force()
    loads = [st.bearings[n] for n in ("in_front", "in_rear")]
    centres = [np.array([0.0, 0.0, 0.0125]), np.array([0.0, 0.0, 0.1075])]
    force_sum = sum(b.force for b in loads)
    np.testing.assert_allclose(force_sum, F, rtol=1e-6, atol=1e-6 * abs(F[1]))
    # moments about the origin; the axial component is the transmitted torque, carried by the drive
    moment = sum(b.moment + np.cross(c, b.force) for b, c in zip(loads, centres))
    np.testing.assert_allclose(moment[:2], np.cross(P, F)[:2], rtol=1e-6, atol=1e-6 * abs(F[1]) * 0.1)


def test_static_loads_of_a_symmetric_spur_shaft_split_in_half() -> None:
    """Spur pair, gear centred between two equal bearings: each carries F_bt / 2 with
    F_bt = T2 / r_b2 (r_b2 = z2 m cos(alpha) / 2)."""
    path = MODELS / "test_gearbox_te.toml"
    data = tomllib.loads(path.read_text())
    # the model locates each shaft with an angular-contact pair (tilt-stiff: the split would not be half);
    # every bearing as the shaft's floating deep-groove bearing makes the shafts symmetric
    for b in data["bearings"]:
        twin = next(x for x in data["bearings"] if x["shaft"] == b["shaft"] and x["type"] == "deep_groove_ball")
        b.update({k: v for k, v in twin.items() if k not in ("name", "axial_position")})
        for k in ("arrangement", "contact_angle_deg", "preload"):
            b.pop(k, None)
    parts = derive(from_dict(data, str(path)))
    st = solve_statics(parts)
    F_bt = 50.0 / (60 * 0.003 * math.cos(math.radians(20)) / 2)
    for name in ("driven_front", "driven_rear", "drive_front", "drive_rear"):
        assert st.bearings[name].radial_load == pytest.approx(F_bt / 2, rel=1e-6)


def test_bearing_stiffness_of_a_preloaded_pair_is_positive_in_every_direction() -> None:
    st = solve_statics(derive(load(MODELS / "two_stage_helical.toml")))
    b = st.bearings["B1_input_front"]
    assert b.radial_stiffness > 1e7 and b.axial_stiffness > 1e7 and b.tilt_stiffness > 1e3


def test_info_command_prints_every_pair_and_bearing() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "mbs_gearbox.cli", "info", str(MODELS / "two_stage_helical.toml"), "--json"],
        capture_output=True,
        text=True,
        check=True,
    )
    table = json.loads(out.stdout)
    assert set(table["gear_pairs"]) == {"stage_1", "stage_2"}
    assert len(table["bearings"]) == 5
    s1 = table["gear_pairs"]["stage_1"]
    for key in (
        "working_centre_distance_m",
        "working_transverse_pressure_angle_deg",
        "transverse_contact_ratio",
        "overlap_ratio",
        "iso6336_mesh_stiffness_c_gamma_alpha_N_per_mm_um",
        "table_mean_mesh_stiffness_N_per_m",
        "table_ste_peak_to_peak_m",
        "mesh_frequency_Hz",
    ):
        assert key in s1
    # 28 teeth at 2000 rpm
    assert s1["mesh_frequency_Hz"] == pytest.approx(28 * 2000 / 60)
    assert table["overall_ratio"] == pytest.approx(1.768, abs=5e-4)
    for b in table["bearings"].values():
        assert b["radial_stiffness_N_per_m"] > 0


def test_cli_bad_model_exits_with_message(tmp_path: Path) -> None:
    d = tomllib.loads((MODELS / "quickstart.toml").read_text())
    d2 = copy.deepcopy(d)
    d2["gears"][0]["teeth"] = 0
    bad = tmp_path / "bad.toml"
    bad.write_text((MODELS / "quickstart.toml").read_text().replace("teeth = 28", "teeth = 0"))
    out = subprocess.run([sys.executable, "-m", "mbs_gearbox.cli", "info", str(bad)], capture_output=True, text=True)
    assert out.returncode == 2
    assert "bad.toml" in out.stderr and "gears[0].teeth" in out.stderr and "Traceback" not in out.stderr
