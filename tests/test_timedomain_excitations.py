"""Excitations of the assembled gearbox: imbalance and harmonic force at shaft stations, TE and ripple paths.

Reference for the imbalance and the harmonic force: quasi-static rigid-shaft statics. The shafts sit on
2e9 N/m linear bearings (shaft-bearing modes above 5 kHz), so at 33 Hz and 500 Hz the bearing loads
follow the applied force with a dynamic factor 1 / (1 - (f / f_n)^2) < 1.01 and split by the lever rule.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.model import from_dict
from mbs_gearbox.record import read_mcap
from mbs_gearbox.simulate.operating_point import run_operating_point

MODEL = Path(__file__).resolve().parents[1] / "models" / "quickstart.toml"
SPEED_RPM = 2000.0


def _line(t, x, f):
    """Complex amplitude of the line at f [Hz] by least squares (with a constant and a linear trend, which
    takes up slow settling transients such as the mean-speed drift of the PD drive)."""
    A = np.column_stack([np.ones_like(t), np.cos(2 * np.pi * f * t), np.sin(2 * np.pi * f * t), t - t.mean()])
    c = np.linalg.lstsq(A, x, rcond=None)[0]
    return complex(c[1], -c[2])


def _linear(data):
    for b in data["bearings"]:
        b.update(type="linear", radial_stiffness=2e9, axial_stiffness=2e9, tilt_stiffness=0.0)
    data["housing"] = {"kind": "rigid"}
    return data


def test_imbalance_and_harmonic_force_reach_the_bearings_by_the_lever_rule(tmp_path):
    data = _linear(tomllib.loads(MODEL.read_text()))
    # the lever rule needs shafts that carry no moment from each other: a sliced mesh resists the shafts'
    # relative tilt (out_front then carried 37.6 N against the lever rule's 36.8 N), a one-point mesh does not
    data["gear_pairs"][0]["slices"] = 1
    me = 2e-3  # kg m
    data["drive"].update(kind="motor", controller_kp=1e3, controller_ki=1e3 * 2 * math.pi * 10.0)
    data["excitations"] = {
        "imbalance": [{"shaft": "input", "axial_position": 0.035, "mass_radius": me}],
        "harmonic_force": [
            {
                "name": "shaker",
                "shaft": "output",
                "axial_position": 0.090,
                "direction": [0, 1, 0],
                "frequencies": [500.0],
                "amplitudes": [200.0],
            }
        ],
    }
    model = from_dict(data, text="")
    r = run_operating_point(
        model, speed_rpm=SPEED_RPM, torque=100.0, duration=0.06, output=tmp_path / "e.mcap", progress=False
    )
    d = read_mcap(r.output)
    w = SPEED_RPM * math.pi / 30
    f_rot = w / (2 * math.pi)
    z_a, z_b = 0.0125, 0.1075
    L = z_b - z_a
    # imbalance: rotating force m e w^2 at z = 0.035 on the input shaft; its x component at f_rot splits
    # into (z_b - z)/L on the front and (z - z_a)/L on the rear bearing
    F = me * w * w
    t = d["/bearing/in_front/force"].time
    for name, share in (("in_front", (z_b - 0.035) / L), ("in_rear", (0.035 - z_a) / L)):
        a = abs(_line(t, d[f"/bearing/{name}/force"].channel("Fx"), f_rot))
        # 2 %: dynamic factor < 1 %, least-squares leakage of the mesh lines (933 Hz) over 2 revolutions
        assert a == pytest.approx(share * F, rel=0.02), name
    # harmonic force 200 N along y at z = 0.090 on the output shaft, 500 Hz
    for name, share in (("out_front", (z_b - 0.090) / L), ("out_rear", (0.090 - z_a) / L)):
        a = abs(_line(t, d[f"/bearing/{name}/force"].channel("Fy"), 500.0))
        assert a == pytest.approx(share * 200.0, rel=0.02), name


def test_kinematic_transmission_error_drives_the_free_output_inertia(tmp_path):
    """A TE S1 sin(2 pi p) between the speed-constrained pinion and the wheel on the free output shaft
    (constant load torque): one DOF along the line of action, mass m = J2 / r_b2^2, spring k_eff (mesh in
    series with the bearings): |F| = k_eff S1 r^2 / |1 - r^2| with r^2 = m w^2 / k_eff."""
    from mbs_gearbox.parts import derive

    data = _linear(tomllib.loads(MODEL.read_text()))
    S1 = 2e-6
    data["gear_pairs"][0]["transmission_error"] = {"sine": [S1], "mode": "replace"}
    model = from_dict(data, text="")
    parts = derive(model)
    pp = parts.pairs[0]
    k = pp.mesh_stiffness()
    # bearings along the line of action: two 2e9 N/m supports per shaft, both shafts in series
    k_eff = 1.0 / (1.0 / k + 2.0 / 4e9)
    m = parts.mass["output"].polar / pp.r_b_driven**2
    w = 2 * math.pi * SPEED_RPM / 60 * 28
    r2 = m * w * w / k_eff
    F_ref = k_eff * S1 * r2 / abs(1 - r2)
    r = run_operating_point(
        model, speed_rpm=SPEED_RPM, torque=100.0, duration=0.03, output=tmp_path / "te.mcap", progress=False
    )
    g = read_mcap(r.output)["/mesh/mesh/dte"]
    amp = abs(_line(g.time, g.channel("force"), w / (2 * math.pi)))
    # 15 %: the shaft masses on the bearings and the tilt of the helical mesh (not in the 1-DOF model)
    assert amp == pytest.approx(F_ref, rel=0.15), (amp, F_ref)


def test_torque_ripple_through_the_pi_drive_and_eccentricity(tmp_path):
    """Ripple T sin(4 theta) on the input with a PI speed controller on it (kp on the speed, ki on the angle
    error): at 133 Hz the geared inertia J = J1 + J2 (z1/z2)^2 is stiff against the mesh (mesh modes > 4 kHz),
    so the input speed line is T / |kp + ki / (i w) + i w J|."""
    from mbs_gearbox.parts import derive

    data = _linear(tomllib.loads(MODEL.read_text()))
    T = 5.0
    data["drive"].update(kind="motor", controller_kp=1e3, controller_ki=1e3 * 2 * math.pi * 10.0)
    data["excitations"] = {
        "eccentricity": [{"gear": "wheel", "amplitude": 10e-6}],
        "torque_ripple": [{"shaft": "input", "orders": [4.0], "amplitudes": [T]}],
    }
    model = from_dict(data, text="")
    parts = derive(model)
    J = parts.mass["input"].polar + parts.mass["output"].polar * (28 / 43) ** 2
    kd, kp = model.drive.controller_kp, model.drive.controller_ki
    w = 4 * SPEED_RPM * math.pi / 30
    ref = T / abs(kd + kp / (1j * w) + 1j * w * J)
    r = run_operating_point(
        model, speed_rpm=SPEED_RPM, torque=100.0, duration=0.03, output=tmp_path / "x.mcap", progress=False
    )
    g = read_mcap(r.output)["/shaft/input/speed"]
    amp = abs(_line(g.time, g.channel("speed"), w / (2 * math.pi)))
    # 5 %: least-squares leakage over 4 ripple periods of the remaining PD-loop transient (measured 1 %)
    assert amp == pytest.approx(ref, rel=0.05), (amp, ref)
    # the drive absorbs the ripple: kd >> w J, so its torque line is T kd-weighted, ~T
    tq = read_mcap(r.output)["/drive/torque"]
    assert abs(_line(tq.time, tq.channel("torque"), w / (2 * math.pi))) == pytest.approx(
        T * abs((kd + kp / (1j * w)) / (kd + kp / (1j * w) + 1j * w * J)), rel=0.05
    )
    assert r.summary["status"] == "completed"
