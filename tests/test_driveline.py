"""The driveline: a motor rotor on a torsional coupling, held by a PI speed controller.

References: the two-inertia torsional system (J1, J2 joined by a spring k) has one elastic mode at
``f = sqrt(k (J1 + J2) / (J1 J2)) / (2 pi)`` (den Hartog, Mechanical Vibrations, 1956, sect. 5.2); a torque
``T e^{i w t}`` on J1 reaches J2 through the coupling as the closed-form solution of the two equations of
motion. Both domains are built from model files as a user writes them.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.model import from_dict

ROOT = Path(__file__).resolve().parents[1]
J1 = 5.0e-3  # motor rotor [kg m^2]
K_COUPLING = 2.0e3  # [N m/rad]


def _shaft_model(bandwidth: float = 1e-4) -> dict:
    """One steel shaft on two stiff linear bearings, driven by a motor on a coupling; a controller so slow that
    the driveline is free-free in torsion at the coupling mode."""
    return {
        "meta": {"name": "two_inertia"},
        "shafts": [
            {
                "name": "shaft",
                "position": [0.0, 0.0, 0.0],
                "segments": [{"length": 0.2, "diameter": 0.06}],
            }
        ],
        "bearings": [
            {
                "name": f"b{i}",
                "shaft": "shaft",
                "axial_position": x,
                "type": "linear",
                "bore": 0.06,
                "outer_diameter": 0.09,
                "width": 0.01,
                "radial_stiffness": 1e9,
                "axial_stiffness": 1e9 if i == 0 else 0.0,
                "tilt_stiffness": 0.0,
            }
            for i, x in enumerate((0.01, 0.19))
        ],
        "drive": {
            "shaft": "shaft",
            "speed_rpm": 1000.0,
            "kind": "motor",
            "motor_inertia": J1,
            "coupling_stiffness": K_COUPLING,
            "controller_bandwidth": bandwidth,
        },
        "load": {"shaft": "shaft", "torque": 0.0},
        "solver": {"max_frequency": 2000.0},
    }


def _shaft_polar() -> float:
    m = 7850.0 * math.pi / 4 * 0.06**2 * 0.2
    return 0.5 * m * 0.03**2


def _two_inertia_hz(J2: float) -> float:
    return math.sqrt(K_COUPLING * (J1 + J2) / (J1 * J2)) / (2 * math.pi)


def test_two_inertia_mode_in_the_frequency_domain():
    """``modes`` of a motor on a coupling to a shaft: the coupling mode at the closed form within 0.5 %. A
    kinematic drive (no rotor) or a coupling entered on the wrong coordinates would not show it; a rotor inertia
    lost or counted twice moves it by 10-40 %."""
    from mbs_gearbox.frequency import modal_table

    J2 = _shaft_polar()
    f_ref = _two_inertia_hz(J2)
    table = modal_table(from_dict(_shaft_model()), n=12)
    f = np.asarray(table.coupled.frequency_hz)
    assert np.min(np.abs(f - f_ref)) / f_ref < 5e-3, (f_ref, f)


def test_two_inertia_free_decay_in_the_time_domain():
    """A twisted coupling released: the coupling torque swings at the closed-form frequency (within 0.5 %); the
    time-domain rotor, coupling and shaft spin are the same physics as the frequency domain's."""
    import exudyn as exu

    from mbs_gearbox.mbs import build_gearbox
    from mbs_gearbox.mbs.drive import SpeedProfile
    from mbs_gearbox.parts import prepare
    from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation

    model = from_dict(_shaft_model())
    gb = build_gearbox(prepare(model), profile=SpeedProfile(0.0), record_period=2e-5)
    rotor = gb.rotors["motor"]
    i = np.asarray(gb.mbs.systemData.GetNodeLTGODE2(rotor.node))[0]
    q = np.asarray(gb.mbs.systemData.GetODE2Coordinates(exu.ConfigurationType.Initial)).copy()
    q[i] = 1e-3  # twist the coupling by 1 mrad
    gb.mbs.systemData.SetODE2Coordinates(q.tolist(), configuration=exu.ConfigurationType.Initial)

    class Memory:
        def __init__(self):
            self.t, self.v = [], []

        def add_group(self, *a):
            pass

        def append(self, topic, t, v):
            if topic == "/drive/torque":
                self.t.append(np.asarray(t))
                self.v.append(np.asarray(v)[:, 0])

        def flush(self):
            pass

    sink = Memory()
    sim = Simulation(gb.mbs, IntegratorSettings(step=1e-5, spectral_radius=0.95, progress=False), gb.sensors, sink)
    sim.run(0.05)
    t, tq = np.concatenate(sink.t), np.concatenate(sink.v)
    # zero crossings of the coupling torque (linear interpolation): half periods
    s = np.sign(tq)
    k = np.nonzero(s[1:] * s[:-1] < 0)[0]
    tz = t[k] - tq[k] * (t[k + 1] - t[k]) / (tq[k + 1] - tq[k])
    f = 0.5 / np.mean(np.diff(tz))
    f_ref = _two_inertia_hz(_shaft_polar())
    assert len(tz) > 10
    assert f == pytest.approx(f_ref, rel=5e-3)


def test_motor_ripple_reaches_the_mesh_through_the_coupling(tmp_path):
    """The quick start with a motor on a coupling and an order-4 ripple on the rotor: the mesh-force line at the
    ripple frequency equals the closed-form two-inertia response (the gear train rigid against the mesh at 133 Hz:
    mesh modes above 4 kHz) within 1 dB. A kinematic drive absorbs the ripple entirely (the line vanishes); ripple
    put on the input shaft instead of the rotor skips the coupling (2 dB off here: 15.3 N against 19.2 N); a
    coupling or rotor inertia lost moves the line by more."""
    from mbs_gearbox.parts import derive
    from mbs_gearbox.record import Run
    from mbs_gearbox.simulate.operating_point import run_operating_point

    data = tomllib.loads((ROOT / "models" / "quickstart.toml").read_text())
    data["housing"] = {"kind": "rigid"}
    T, order, speed = 2.0, 4.0, 2000.0
    data["drive"].update(kind="motor", motor_inertia=J1, coupling_stiffness=K_COUPLING, coupling_damping=0.2)
    data["excitations"] = {"torque_ripple": [{"shaft": "input", "orders": [order], "amplitudes": [T]}]}
    model = from_dict(data)
    parts = derive(model)
    g = parts.pair("mesh")
    ratio = g.z_driving / g.z_driven
    J_in, J_out = parts.mass["input"].polar, parts.mass["output"].polar
    J2 = J_in + J_out * ratio**2
    w = order * speed * math.pi / 30
    from mbs_gearbox.parts.drivetrain import controller_gains

    kp, ki = controller_gains(model, {s: parts.mass[s].polar for s in parts.mass}, parts.ratios)["drive"]
    Kc = K_COUPLING + 1j * w * 0.2
    # J1 th1'' = T - Kc (th1 - th2) - (ki + i w kp) th1 ;  J2 th2'' = Kc (th1 - th2)
    A = np.array([[-(w**2) * J1 + Kc + ki + 1j * w * kp, -Kc], [-Kc, -(w**2) * J2 + Kc]])
    th1, th2 = np.linalg.solve(A, [T, 0.0])
    # the wheel's reaction: F r_b2 = J_out (ratio th2)'' along the transverse line of action
    F_ref = abs(J_out * ratio * w**2 * th2) / g.r_b_driven
    r = run_operating_point(
        model, speed_rpm=speed, torque=100.0, duration=0.06, output=tmp_path / "r.mcap", progress=False
    )
    run = Run(r.output)
    grp = run.group("/mesh/mesh/dte")
    t, F = grp.time, grp.channel("force")
    basis = np.column_stack((np.ones_like(t), np.cos(w * t), np.sin(w * t)))
    c, *_ = np.linalg.lstsq(basis, F, rcond=None)
    amp = math.hypot(c[1], c[2])
    print(f"mesh-force line at {w / 2 / math.pi:.1f} Hz: {amp:.3f} N, closed form {F_ref:.3f} N")
    assert 20 * math.log10(amp / F_ref) == pytest.approx(0.0, abs=1.0), (amp, F_ref)
    # the frequency domain has the same driveline: its ripple line gives the same mesh force
    from mbs_gearbox.frequency.harmonic import harmonic_sweep

    h = harmonic_sweep(model, [speed], torque=100.0)
    k = next(i for i, name in enumerate(h.lines) if name.startswith("ripple_input"))
    amp_h = float(h.mesh_force["mesh"][k, 0])
    print(f"harmonic sweep: {amp_h:.3f} N")
    assert 20 * math.log10(amp_h / F_ref) == pytest.approx(0.0, abs=1.0), (amp_h, F_ref)
