"""Time-domain runs of the quick-start gearbox (rigid housing): kinematics, statics, spectra, MCAP, failure.

References are independent of the code under test: the gear ratio -z1/z2, rigid-body statics of a
shaft on two moment-free supports, the mesh frequency z1 n / 60, the standard ``mcap`` reader.
"""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from mbs_gearbox.analysis.spectra import amplitude_spectrum
from mbs_gearbox.model import from_dict, load
from mbs_gearbox.parts import derive
from mbs_gearbox.record import read_attachments, read_mcap, read_metadata
from mbs_gearbox.simulate.integrator import SimulationFailure
from mbs_gearbox.simulate.operating_point import run_operating_point

MODEL = Path(__file__).resolve().parents[1] / "models" / "quickstart.toml"
SPEED_RPM, TORQUE = 2000.0, 100.0


def _data() -> dict:
    return tomllib.loads(MODEL.read_text())


@pytest.fixture(scope="module")
def rigid_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("rigid") / "q.mcap"
    res = run_operating_point(
        load(MODEL), speed_rpm=SPEED_RPM, torque=TORQUE, duration=0.02, output=out, rigid_housing=True, progress=False
    )
    return res, read_mcap(out)


def _linear_model():
    """Quick-start with stiff linear bearings without tilt stiffness on a rigid housing: no axial play,
    and each shaft a beam on two moment-free supports (statically determinate)."""
    data = _data()
    for b in data["bearings"]:
        b.update(type="linear", radial_stiffness=2e9, axial_stiffness=2e9, tilt_stiffness=0.0)
    data["housing"] = {"kind": "rigid"}
    return from_dict(data, text=MODEL.read_text())


@pytest.fixture(scope="module")
def linear_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("linear") / "lin.mcap"
    model = _linear_model()
    res = run_operating_point(model, speed_rpm=SPEED_RPM, torque=TORQUE, duration=0.1, output=out, progress=False)
    return model, res, read_mcap(out)


def _whole_mesh_periods(d):
    pos = d["/mesh/mesh/dte"].channel("position")
    cyc = np.flatnonzero(np.diff(pos) < -0.5)  # mesh-cycle wraps
    return cyc[0] + 1, cyc[-1] + 1


def test_output_speed_is_input_speed_times_ratio(linear_run):
    model, res, d = linear_run
    inp, out = d["/shaft/input/speed"], d["/shaft/output/speed"]
    # mean speeds as angle advance over whole mesh periods of the 0.1 s record (13.6 rad of output
    # rotation): the vibration part of the output angle (DTE / r_b2, ~1e-5 rad) is bounded and nearly
    # periodic over a mesh period, so it changes the mean ratio by < 1e-6
    i0, i1 = _whole_mesh_periods(d)
    t = inp.time
    w_in = (inp.channel("angle")[i1] - inp.channel("angle")[i0]) / (t[i1] - t[i0])
    w_out = (out.channel("angle")[i1] - out.channel("angle")[i0]) / (t[i1] - t[i0])
    assert w_in == pytest.approx(SPEED_RPM * math.pi / 30, rel=1e-9)
    print(f"speed ratio error (linear bearings, 0.1 s): {abs(w_out / w_in / (-28 / 43) - 1):.2e}")
    assert w_out / w_in == pytest.approx(-28 / 43, rel=1e-6)


def test_output_speed_ratio_with_ball_bearings(rigid_run):
    res, d = rigid_run
    inp, out = d["/shaft/input/speed"], d["/shaft/output/speed"]
    # mean speeds as angle advance over whole mesh periods of the record. The angle of the output also
    # contains the change of the DTE and of the shaft's axial position over the record (the helix turns an
    # axial shift dz into a rotation tan(beta_b) dz / r_b2): in a 0.02 s record after a 0.02 s settle the
    # deep-groove bearings (axial play ~0.15 mm with 10 um clearance) still let the shafts creep axially
    # (measured 3e-6 relative, 8e-5 before the load ramp); the 1e-6 check is the linear-bearing test above
    pos = d["/mesh/mesh/dte"].channel("position")
    t = inp.time
    cyc = np.flatnonzero(np.diff(pos) < -0.5)  # mesh-cycle wraps
    i0, i1 = cyc[0] + 1, cyc[-1] + 1
    w_in = (inp.channel("angle")[i1] - inp.channel("angle")[i0]) / (t[i1] - t[i0])
    w_out = (out.channel("angle")[i1] - out.channel("angle")[i0]) / (t[i1] - t[i0])
    assert w_in == pytest.approx(SPEED_RPM * math.pi / 30, rel=1e-9)
    print(f"speed ratio error (ball bearings, 0.02 s): {abs(w_out / w_in / (-28 / 43) - 1):.2e}")
    assert w_out / w_in == pytest.approx(-28 / 43, rel=1e-5)


def test_mesh_force_spectrum_lines_at_mesh_harmonics(linear_run):
    model, res, d = linear_run
    g = d["/mesh/mesh/dte"]
    i0, i1 = _whole_mesh_periods(d)
    f = g.channel("force")[i0:i1]
    fs = 1.0 / np.median(np.diff(g.time))
    f_mesh = SPEED_RPM / 60 * 28  # z1 n / 60
    spec = amplitude_spectrum(f - f.mean(), fs)
    amp = np.abs(spec.values)
    top = np.argsort(amp)[::-1]
    # the three strongest lines that are local maxima (a Hann window spreads a line over 3 bins) lie
    # within one line spacing (~10 Hz for the 0.1 s record) of mesh harmonics
    peaks = [i for i in top if 0 < i < len(amp) - 1 and amp[i] >= amp[i - 1] and amp[i] >= amp[i + 1]][:3]
    for i in peaks:
        k = spec.frequency[i] / f_mesh
        assert round(k) >= 1 and abs(k - round(k)) * f_mesh <= spec.resolution, spec.frequency[i]
    # and the mesh harmonics (+-2 lines: Hann main lobe) carry most of the fluctuation power
    near = np.zeros(amp.shape, bool)
    for k in range(1, int(fs / 2 / f_mesh) + 1):
        near |= np.abs(spec.frequency - k * f_mesh) <= 2.01 * spec.resolution
    print(
        f"mesh-force power at mesh harmonics: {(amp[near] ** 2).sum() / (amp**2).sum():.4f}; top lines "
        f"{[round(spec.frequency[i], 1) for i in peaks]} Hz"
    )
    assert (amp[near] ** 2).sum() > 0.9 * (amp**2).sum()


def test_mean_drive_torque_is_output_torque_over_ratio(rigid_run):
    res, d = rigid_run
    # lossless gearbox at constant speed: power balance T_in = T_out z1 / z2 (mesh damping dissipates only
    # the vibration, << 0.1 % of the power here)
    T_in = d["/drive/torque"].channel("torque").mean()
    print(f"mean drive torque {T_in:.4f} N m, expected {TORQUE * 28 / 43:.4f}")
    assert T_in == pytest.approx(TORQUE * 28 / 43, rel=5e-3)


def test_mcap_round_trip_with_standard_reader(rigid_run):
    res, d = rigid_run
    path = res.output
    decoder = DecoderFactory()
    seen: dict[str, list] = {}
    with open(path, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[decoder])
        for schema, channel, message, msg in reader.iter_decoded_messages():
            if channel.topic.startswith("/preview"):
                continue
            n, nc = msg.n_samples, msg.n_channels
            t = np.array(msg.times) if len(msg.times) else msg.t0 + msg.dt * np.arange(n)
            seen.setdefault(channel.topic, []).append((t, np.array(msg.values).reshape(n, nc)))
    topics = {"/shaft/input/speed", "/shaft/output/speed", "/mesh/mesh/dte", "/drive/torque"} | {
        f"/bearing/{b}/force" for b in ("in_front", "in_rear", "out_front", "out_rear")
    }
    assert topics <= set(seen)
    for topic, blocks in seen.items():
        t = np.concatenate([b[0] for b in blocks])
        v = np.concatenate([b[1] for b in blocks])
        np.testing.assert_array_equal(t, d[topic].time)
        np.testing.assert_array_equal(v, d[topic].values)
    md = read_metadata(path)
    assert md["run"]["status"] == "completed"
    assert md["run"]["model_hash"] == load(MODEL).sha256
    assert "mesh" in md["gearbox"]["json"]
    att = read_attachments(path)
    assert att["model.toml"] == MODEL.read_bytes()
    assert "step" in att["solver_settings.json"].decode()


def test_static_bearing_reactions_match_hand_statics(linear_run):
    """Linear bearings without tilt stiffness make each shaft a beam on two moment-free supports."""
    model, res, d = linear_run
    geo = derive(model).pairs[0].geometry
    # hand statics: tangential force from the output torque at the working pitch radius of the wheel,
    # radial F_t tan(alpha_wt), axial F_t tan(beta_w) with tan(beta_w) = tan(beta_b) / cos(alpha_wt)
    r_w2 = geo.a_w * 43 / (28 + 43)
    Ft = TORQUE / r_w2
    Fr = Ft * math.tan(geo.alpha_wt)
    Fa = Ft * math.tan(geo.beta_b) / math.cos(geo.alpha_wt)
    # force on the wheel: the pinion (turning +z) pushes it along its own surface motion (+y) and apart (+x);
    # the axial sign follows the helix hand convention of gears.mesh_force (-hand * drive * tan beta_b on
    # the wheel, right-hand pinion): -z
    F_wheel = np.array([Fr, Ft, -Fa])
    z_g, z_a, z_b = 0.060, 0.0125, 0.1075
    for shaft, F, x_axis, x_pitch, names in (
        ("output", F_wheel, 0.095, 0.095 - r_w2, ("out_front", "out_rear")),
        ("input", -F_wheel, 0.0, 0.095 - r_w2, ("in_front", "in_rear")),
    ):
        arm = np.array([x_pitch - x_axis, 0.0, z_g - z_a])  # pitch point relative to bearing A
        M = np.cross(arm, F)
        L = z_b - z_a
        RB = np.array([M[1] / L, -M[0] / L])
        RA = F[:2] - RB
        mean = {n: d[f"/bearing/{n}/force"].values.mean(axis=0) for n in names}
        print(
            shaft,
            "A sim",
            mean[names[0]][:2].round(2),
            "hand",
            RA.round(2),
            "| B sim",
            mean[names[1]][:2].round(2),
            "hand",
            RB.round(2),
            "| axial sum sim",
            round(mean[names[0]][2] + mean[names[1]][2], 2),
            "hand",
            round(F[2], 2),
        )
        # 1 %: the bearings deflect ~1 um, changing the lever arms by < 1e-4 relative; the mesh-force
        # fluctuation averages out over ~9 mesh periods to well below 1 %
        np.testing.assert_allclose(mean[names[0]][:2], RA, rtol=0.01, atol=0.01 * np.linalg.norm(F))
        np.testing.assert_allclose(mean[names[1]][:2], RB, rtol=0.01, atol=0.01 * np.linalg.norm(F))
        assert mean[names[0]][2] + mean[names[1]][2] == pytest.approx(F[2], rel=0.01)


def test_diverging_run_fails_clearly_and_leaves_readable_mcap(tmp_path):
    data = _data()
    data["housing"] = {"kind": "rigid"}
    for b in data["bearings"]:
        b.update(type="linear", radial_stiffness=1e3, axial_stiffness=1e3, tilt_stiffness=0.0, damping_factor=0.0)
    data["operating_points"][0]["settle_time"] = 0.0  # record from t = 0 (no unrecorded settling)
    model = from_dict(data, text=MODEL.read_text())
    out = tmp_path / "fail.mcap"
    # bearings 1e6 times too soft: the mesh force throws the shafts out of their seats (the state
    # explodes past max_velocity) within a few ms
    with pytest.raises(SimulationFailure) as info:
        run_operating_point(model, speed_rpm=SPEED_RPM, torque=TORQUE, duration=0.2, output=out, progress=False)
    msg = str(info.value)
    print(msg)
    assert "simulation failed at t =" in msg and "most loaded element" in msg and "step size" in msg
    assert "steps of the run" in msg
    md = read_metadata(out)
    assert md["run"]["status"].startswith("failed: simulation failed at t =")
    d = read_mcap(out)
    assert d["/mesh/mesh/dte"].time.size > 0
    assert d["/mesh/mesh/dte"].time[-1] <= info.value.time + 1e-12


def test_runup_follows_the_ramp_and_records_throughout(tmp_path):
    from mbs_gearbox.simulate.operating_point import run_runup

    res = run_runup(
        load(MODEL),
        from_rpm=1000.0,
        to_rpm=1500.0,
        ramp_time=0.01,
        torque=TORQUE,
        output=tmp_path / "r.mcap",
        rigid_housing=True,
        progress=False,
    )
    g = read_mcap(res.output)["/shaft/input/speed"]
    op = json.loads(read_metadata(res.output)["run"]["operating_point"])
    assert op["kind"] == "runup"
    hold = op["hold"]  # the start speed held while the start is shown steady (at most settle_time)
    assert hold >= op["settle_time"] > 0
    # the speed constraint prescribes theta(t) = w0 t + alpha max(t - hold, 0)^2 / 2 (tracked to the Newton
    # tolerance); generalized-alpha gives the velocity of an index-3 constraint with an O(h) error
    # (measured 6e-6 relative at h = 12.5 us, alpha = 5236 rad/s^2), hence 2e-5 on the speed
    w0, alpha = 1000.0 * math.pi / 30, 500.0 * math.pi / 30 / 0.01
    tau = np.maximum(g.time - hold, 0.0)
    np.testing.assert_allclose(g.channel("angle"), w0 * g.time + 0.5 * alpha * tau**2, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(g.channel("speed"), w0 + alpha * tau, rtol=2e-5)
    # recorded from the moment the start is shown steady (the rest of the hold, then the whole ramp)
    assert g.time[0] <= hold + 2e-5 and g.time[-1] - hold == pytest.approx(0.01)
    assert g.time[0] >= hold - op["settle_time"]


def test_newton_tolerance_key_reaches_the_solver_and_changes_the_iterations(tmp_path, rigid_run):
    # a looser tolerance: fewer Newton iterations per step, recorded in the run's solver settings
    data = _data()
    data.setdefault("solver", {})["newton_tolerance"] = 1e-2
    out = tmp_path / "loose.mcap"
    res = run_operating_point(
        from_dict(data, text=""),
        speed_rpm=SPEED_RPM,
        torque=TORQUE,
        duration=0.02,
        output=out,
        rigid_housing=True,
        progress=False,
    )
    settings = json.loads(read_attachments(out)["solver_settings.json"])
    assert settings["relative_tolerance"] == 1e-2
    default = json.loads(read_attachments(rigid_run[0].output)["solver_settings.json"])
    assert default["relative_tolerance"] == 1e-5
    assert res.summary["newton_iterations_per_step"] < 0.8 * rigid_run[0].summary["newton_iterations_per_step"]
