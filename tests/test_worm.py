"""Worm gear pair: geometry, line-of-action vectors, kinematics, and the worm spin in the time domain.

References: DIN 3975-1 (2017) / ISO/TR 10828 worm geometry (d2 = z2 m_x, tan(gamma) = z1 m_x / d1);
Shigley's Mechanical Engineering Design, 9th ed. (2011), eq. (13-43): frictionless worm forces
W_x = W cos(phi_n) sin(lambda) (worm tangential), W_y = W sin(phi_n) (separating),
W_z = W cos(phi_n) cos(lambda) (worm axial = wheel tangential).
"""

from __future__ import annotations

import math
from pathlib import Path

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np
import pytest

from mbs_gearbox.gears.worm import worm_geometry, worm_line_of_action_vectors, worm_speed_sign
from mbs_gearbox.mbs.sensors import SensorSet
from mbs_gearbox.mbs.worm import WORM_REFERENCE, add_worm_bearing, add_worm_body
from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation

MODELS = Path(__file__).resolve().parents[1] / "models"
AN = math.radians(20.0)


def _geo():
    # window-lift worm of seed paper 003: z1 = 1, z2 = 73, m_x = 1 mm (assumed), a = 41.5 mm
    return worm_geometry(1, 73, 1e-3, 0.0415, AN)


def test_geometry_closed_form():
    g = _geo()
    assert g.d2 == pytest.approx(0.073, rel=1e-12)
    assert g.d1 == pytest.approx(2 * 0.0415 - 0.073, rel=1e-12)  # d1 = 2a - d2 = 10 mm
    assert math.tan(g.lead_angle) == pytest.approx(1e-3 / 0.010, rel=1e-12)
    assert g.lead == pytest.approx(math.pi * 1e-3, rel=1e-12)
    assert g.ratio == pytest.approx(1 / 73)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(z1=0), "z1"),
        (dict(z2=0), "z2"),
        (dict(m_x=0.0), "m_x"),
        (dict(alpha_n=0.0), "alpha_n"),
        (dict(a=0.03), "centre distance"),
    ],
)
def test_geometry_rejects_bad_arguments(kwargs, match):
    args = dict(z1=1, z2=73, m_x=1e-3, a=0.0415, alpha_n=AN) | kwargs
    with pytest.raises(ValueError, match=match):
        worm_geometry(**args)


CASES = [(hand, drive) for hand in ("right", "left") for drive in (1, -1)]
C1, E1 = np.array([0.02, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])  # worm centre and axis
C2, E2 = np.array([0.07, 0.0415, 0.002]), np.array([0.0, 0.0, 1.0])  # wheel (offset along its axis)
EC = np.array([0.0, 1.0, 0.0])  # worm axis -> wheel axis


@pytest.mark.parametrize("hand, drive", CASES)
def test_kinematics_leave_the_mesh_uncompressed(hand, drive):
    """Rigid rotations with omega_2 = sign z1/z2 omega_1 give delta = 0 (the thread drives the wheel
    like a screw in a nut); turning the worm alone compresses the mesh when it turns in the drive sense."""
    g = _geo()
    di, dj = worm_line_of_action_vectors(g, C1, E1, C2, E2, hand, drive)
    s = worm_speed_sign(E1, E2, C1, C2, hand)
    phi1 = 1e-3
    q1 = np.r_[0, 0, 0, phi1 * E1]
    q2 = np.r_[0, 0, 0, s * phi1 / 73 * E2]
    assert abs(di @ q1 - dj @ q2) < 1e-15
    # compression per worm rotation = r1 cos(a_n) sin(gamma) (the worm-tangential part of the normal)
    assert drive * (di @ q1) == pytest.approx(phi1 * 0.5 * g.d1 * math.cos(AN) * math.sin(g.lead_angle), rel=1e-12)
    # a translation of the wheel along the common perpendicular (away from the worm) relieves the mesh
    assert dj[:3] @ EC > 0


def test_speed_sign_follows_hand_and_axes():
    assert worm_speed_sign(E1, E2, C1, C2, "right") == -worm_speed_sign(E1, E2, C1, C2, "left")
    assert worm_speed_sign(E1, -E2, C1, C2, "right") == -worm_speed_sign(E1, E2, C1, C2, "right")


@pytest.mark.parametrize("hand, drive", CASES)
def test_force_components_and_torque_ratio(hand, drive):
    """Shigley eq. (13-43) with f = 0, and |T_wheel / T_worm| = z2 / z1 (efficiency 1 frictionless);
    the contact power on worm and wheel cancels (virtual work) for the kinematic speeds."""
    g = _geo()
    di, dj = worm_line_of_action_vectors(g, C1, E1, C2, E2, hand, drive)
    n = di[:3]
    assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-14)
    assert abs(n @ E1) == pytest.approx(math.cos(AN) * math.cos(g.lead_angle), rel=1e-12)  # wheel tangential
    assert n @ EC == pytest.approx(math.sin(AN), rel=1e-12)  # separating
    assert abs(n @ E2) == pytest.approx(math.cos(AN) * math.sin(g.lead_angle), rel=1e-12)  # wheel axial
    F = 100.0
    T1 = -F * di[3:] @ E1  # generalized force -F delta_i on the worm, about its axis
    T2 = F * dj[3:] @ E2
    assert abs(T2 / T1) == pytest.approx(73.0, rel=1e-12)
    assert drive * T1 < 0  # the driven wheel resists the worm
    s = worm_speed_sign(E1, E2, C1, C2, hand)
    w1 = drive * 100.0
    assert T1 * w1 + T2 * s * w1 / 73 == pytest.approx(0.0, abs=1e-9 * abs(T1 * w1))
    # F_t2 of the geometry helper from the wheel torque
    assert g.normal_force(abs(T2)) == pytest.approx(F, rel=1e-12)


def test_rejects_wrong_centre_distance_and_parallel_axes():
    g = _geo()
    with pytest.raises(ValueError, match="apart"):
        worm_line_of_action_vectors(g, C1, E1, C2 + [0, 0.001, 0], E2)
    with pytest.raises(ValueError, match="perpendicular"):
        worm_line_of_action_vectors(g, C1, E1, C2, E1)


class _Sink:
    def add_group(self, *a):
        pass

    def append(self, *a):
        pass

    def flush(self):
        pass


def test_worm_node_spins_about_global_y_with_one_newton_iteration():
    """A worm body (reference rotation Rx(-90 deg)) spinning at 6500 rpm on two bearings: the spin
    stays about global y, the Tait-Bryan tilts stay zero, the spin angle grows linearly, and Newton needs
    one iteration per step (a singular or badly conditioned parametrisation would need more)."""
    mbs = exu.SystemContainer().AddSystem()
    ground = mbs.AddObject(ei.ObjectGround())
    w = 6500 * math.pi / 30
    J = np.diag([2e-6, 4e-7, 2e-6])  # simulation axes: polar about y
    b = add_worm_body(mbs, (0.0, 0.0, 0.0), 0.05, J, spin_speed=w)
    for i, y in enumerate((-0.03, 0.03)):
        # body-local position of global (0, y, 0): A0^T (0, y, 0)
        ms = mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=b.body, localPosition=(WORM_REFERENCE.T @ [0, y, 0]).tolist()))
        add_worm_bearing(
            mbs,
            ground,
            [0.0, y, 0.0],
            ms,
            np.array([2e7, 2e7, 1e7, 0, 0, 0.0]),
            np.array([40.0, 40.0, 20.0, 0, 0, 0]),
            name=f"b{i}",
        )
    # a constant radial (global x) and axial (global y) load checks the bearing frame J0 = A0
    mbs.AddLoad(ei.LoadForceVector(markerNumber=b.marker, loadVector=[10.0, 10.0, 0.0]))
    bank = SensorSet(None)
    mbs.Assemble()
    sim = Simulation(mbs, IntegratorSettings(step=2e-5, spectral_radius=0.9, progress=False), bank, _Sink())
    T = 0.03
    sim.run(T)
    q = np.asarray(mbs.GetNodeOutput(b.node, exu.OutputVariableType.Coordinates))
    omega = np.asarray(mbs.GetNodeOutput(b.node, exu.OutputVariableType.AngularVelocity))
    A = np.asarray(mbs.GetNodeOutput(b.node, exu.OutputVariableType.RotationMatrix)).reshape(3, 3)
    assert q[5] == pytest.approx(w * T, rel=1e-9)  # free spin: angle = omega t
    # static deflection F / (2 k): radial 2.5e-7 m, axial 5e-7 m; 1 % covers the decayed start
    # oscillation (axial: 3.2 kHz, damping ratio 0.02, 95 periods in 0.03 s: amplitude x 6e-6)
    assert q[0] == pytest.approx(10.0 / 4e7, rel=0.01)
    assert q[1] == pytest.approx(10.0 / 2e7, rel=0.01)
    assert np.allclose(q[2:5], 0.0, atol=1e-12)  # no lateral z motion, no tilt
    assert np.allclose(omega, [0.0, w, 0.0], rtol=0, atol=1e-9 * w)
    assert np.allclose(A[:, 2], [0.0, 1.0, 0.0], atol=1e-12)  # body z = global y at any spin angle
    s = sim.summary
    assert s.newton_iterations / s.steps == pytest.approx(1.0, abs=0.02)


def test_window_lift_worm_runs_with_the_worm_ratio():
    """Seed paper 003 model (rigid housing): the wheel turns at z1/z2 of the rotor speed and the mean
    mesh normal force carries the 3 N m output torque: F_n = T / (r2 cos(a_n) cos(gamma))."""
    from mbs_gearbox.mbs import build_gearbox
    from mbs_gearbox.parts import prepare

    class Mem(_Sink):
        def __init__(self):
            self.d = {}

        def append(self, topic, t, v):
            self.d.setdefault(topic, []).append(np.atleast_2d(v))

    m = _window_lift()
    gb = build_gearbox(prepare(m), rigid_housing=True, record_period=1e-4)
    sink = Mem()
    sim = Simulation(gb.mbs, IntegratorSettings(step=5e-5, spectral_radius=0.8, progress=False), gb.sensors, sink)
    sim.run(0.15)
    w1 = 6500 * math.pi / 30
    wheel = np.vstack(sink.d["/shaft/wheel_shaft/speed"])[-1000:, 1]
    mesh = np.vstack(sink.d["/mesh/worm_mesh/dte"])[-1000:, 1]
    # the last 0.1 s span 10.8 worm revolutions (TE and stiffness ripple average out over whole cycles);
    # 1 % covers the residual start transient (mesh mode damping 5 %)
    assert np.mean(wheel) == pytest.approx(-w1 / 73, rel=0.01)
    g = _geo()
    assert np.mean(mesh) == pytest.approx(g.normal_force(3.0), rel=0.01)


def test_the_seed_models_slow_speed_loop_starts_steady_with_its_torque_as_feed_forward():
    """The seed 003 model as it is (its 10 Hz speed loop, ki ~ 8e-3 N m/rad on the rotor), rigid housing. The loop's
    feed-forward is the steady motor torque from the power balance of the lossless meshes, T_in = T_out z1 / z2 with
    the model file's load torque and tooth numbers. The static equilibrium of the steady start then converges with
    the rotor on its reference angle. Without the feed-forward the equilibrium is the rotor 5 rad behind, the static
    Newton step overshoots the worm mesh out of contact (a singular stiffness), and the run starts from the
    kinematic state under full load: on the flexible housing that start failed within 0.3 ms (`mbs-gearbox run`)."""
    from mbs_gearbox.mbs import build_gearbox
    from mbs_gearbox.mbs.drive import SpeedProfile
    from mbs_gearbox.model import load
    from mbs_gearbox.parts import prepare
    from mbs_gearbox.simulate.steady_state import steady_start

    m = load(MODELS / "window_lift_worm.toml")
    z1, z2 = (g.teeth for g in m.gears)
    w1 = m.drive.speed_rpm * math.pi / 30
    gb = build_gearbox(prepare(m), rigid_housing=True, profile=SpeedProfile(w1))
    assert gb.drive.feed == pytest.approx(m.load.torque * z1 / z2, rel=1e-9)
    start = steady_start(gb, m.solver.step, m.solver.max_frequency, harmonic=False)
    assert start.newton_iterations <= 5 and start.static_residual < 1e-6
    spin = gb.mbs.GetMarker(gb.shafts["rotor"].body.spin_marker)["coordinate"]
    q = gb.mbs.GetNodeOutput(
        gb.shafts["rotor"].body.node, exu.OutputVariableType.Coordinates, exu.ConfigurationType.Initial
    )
    assert abs(float(q[spin])) < 1e-3  # the rotor's spin from its reference angle 0 at t = 0 [rad]


#: a stiff PI speed loop on the rotor (the seed model's 10 Hz loop stands for the DC motor's torque-speed slope and
#: lets the rotor lag while it spins up from the kinematic start): these tests check the worm mechanism at 6500 rpm
STIFF_DRIVE = {
    "shaft": "rotor",
    "speed_rpm": 6500.0,
    "kind": "motor",
    "controller_kp": 1000.0,
    "controller_ki": 62831.9,
}


def _window_lift_dict(stiffness_variation: bool = True, imbalance: bool = True) -> dict:
    import tomllib

    d = tomllib.loads((MODELS / "window_lift_worm.toml").read_text())
    d["drive"] = dict(STIFF_DRIVE)
    if not stiffness_variation:
        d["gear_pairs"][0]["stiffness_variation"] = []
    if not imbalance:
        d["excitations"].pop("imbalance", None)
    return d


def _window_lift(stiffness_variation: bool = True, imbalance: bool = True):
    from mbs_gearbox.model import from_dict

    return from_dict(_window_lift_dict(stiffness_variation, imbalance), str(MODELS / "window_lift_worm.toml"))


def test_statics_wheel_bearing_carries_the_worm_force_components():
    """Equilibrium of the wheel shaft (one bearing): its bearing carries the tooth force of Shigley eq.
    (13-43): tangential T / r2, separating F_t2 tan(a_n) / cos(gamma), axial F_t2 tan(gamma)."""
    from mbs_gearbox.parts import derive, solve_statics

    m = _window_lift()
    st = solve_statics(derive(m))
    f = np.abs(st.bearings["wheel_bearing"].force)
    g = _geo()
    Ft2 = 3.0 / 0.0365
    # gearbox axes: worm along x (wheel tangential), centre line along y (separating), wheel axis z;
    # the Newton tolerance 1e-9 of solve_statics bounds the error far below 1e-6
    assert f[0] == pytest.approx(Ft2, rel=1e-6)
    assert f[1] == pytest.approx(Ft2 * math.tan(AN) / math.cos(g.lead_angle), rel=1e-6)
    assert f[2] == pytest.approx(Ft2 * math.tan(g.lead_angle), rel=1e-6)
    assert st.mesh_forces["worm_mesh"] == pytest.approx(g.normal_force(3.0), rel=1e-12)


def test_time_domain_matches_the_harmonic_sweep_on_the_worm_model():
    """Two independent solvers of the same linear dynamics: the Exudyn run (worm node turned by
    Rx(-90 deg), bearing frames J0 = A0) and the linearised harmonic solution (crossed axes, no turned nodes).
    Without the stiffness fluctuation the system is linear and time invariant, so the H1 and H2 lines of the STE
    (the imbalance left out: the sweep keeps it on a line of its own, without its phase to the STE's, while
    the time domain adds the two) of every bearing force must
    agree. Exactly 2 wheel revolutions after 0.3 s settling: every line falls on a DFT bin (no leakage).
    1 % covers the generalized-alpha amplitude error (92 steps per H2 period, rho_inf 0.8: < 0.1 %) and
    the decayed start transient; measured agreement 0.1 %."""
    from mbs_gearbox.frequency.harmonic import harmonic_sweep
    from mbs_gearbox.mbs import build_gearbox
    from mbs_gearbox.parts import prepare

    class Mem(_Sink):
        def __init__(self):
            self.d = {}

        def append(self, topic, t, v):
            self.d.setdefault(topic, []).append(np.atleast_2d(v))

    m = _window_lift(stiffness_variation=False, imbalance=False)
    T_w = 60 * 73 / 6500
    per_rev = 6740
    dt = T_w / per_rev
    gb = build_gearbox(prepare(m), rigid_housing=True, record_period=dt)
    sink = Mem()
    sim = Simulation(gb.mbs, IntegratorSettings(step=dt / 2, spectral_radius=0.8, progress=False), gb.sensors, sink)
    n = 2 * per_rev
    sim.run((n + int(0.3 / dt)) * dt)
    res = harmonic_sweep(m, [6500.0], rigid_housing=True)
    assert res.lines[0].startswith("worm_mesh.h1") and res.lines[1] == "worm_mesh.h2"
    checked = 0
    for b in gb.bearings:
        F = np.vstack(sink.d[f"/bearing/{b}/force"])[-n:, :3]
        X = np.abs(np.fft.rfft(F - F.mean(axis=0), axis=0)) * 2 / n
        for k in (1, 2):
            ref = res.bearing_force[b][k - 1, 0]
            big = ref > 1e-3  # components that carry the line (others are ~0)
            assert np.allclose(X[2 * 73 * k][big], ref[big], rtol=0.01)
            checked += int(big.sum())
    assert checked >= 10


def _window_lift_in_a_box(housing: str):
    """The window-lift gear motor with the rotor on two journals in the end walls of a closed box and the
    wheel shaft's bearing in the box's bottom wall (the seed model's three journals do not all sit in
    walls of a plain box), ``housing`` = 'rigid' or 'box'."""
    from mbs_gearbox.model import from_dict

    d = _window_lift_dict()
    rear, front, wheel = d["bearings"]  # the rotor on two journals, the axial pads on the front one
    wheel["axial_position"] = 0.0
    d["excitations"] = {}
    box = {"origin": [0.001, -0.02, -0.0105], "size": [0.085, 0.11, 0.04], "wall_thickness": 0.0015}
    d["housing"] = {
        "kind": housing,
        "material": "steel",
        "modes": 12,
        "modal_damping": 0.05,
        "box": box | {"element_size": 0.012},
        "mounts": [
            {"name": "f1", "position": [0.001, -0.02, -0.0105]},
            {"name": "f2", "position": [0.086, -0.02, -0.0105]},
            {"name": "f3", "position": [0.001, -0.02, 0.0295]},
            {"name": "f4", "position": [0.086, -0.02, 0.0295]},
        ],
    }
    return from_dict(d, str(MODELS / "window_lift_worm.toml"))


def test_worm_gearbox_in_a_flexible_housing_carries_the_static_loads():
    """A worm gearbox with its bearings in a flexible box: the worm shaft's bearings act in a frame J0 turned
    onto global y at the housing's interface nodes. The mean bearing loads must equal the static equilibrium
    of the shafts (statically determinate supports, so the housing's compliance does not change them) and
    those of the same gearbox on a rigid housing. A J0 turned the wrong way (or not at all) puts the worm's
    axial journal stiffness across the shaft and changes the loads by its whole axial component; a bearing
    load read back without the turn swaps its axes."""
    from mbs_gearbox.mbs import build_gearbox
    from mbs_gearbox.parts import prepare

    class Mem(_Sink):
        def __init__(self):
            self.d = {}

        def append(self, topic, t, v):
            self.d.setdefault(topic, []).append(np.atleast_2d(v))

    means = {}
    for housing in ("rigid", "box"):
        m = _window_lift_in_a_box(housing)
        prepared = prepare(m)
        gb = build_gearbox(prepared, record_period=1e-4, load_ramp=0.02)
        assert all(b.outer == ("housing" if housing == "box" else "ground") for b in gb.bearings.values())
        sink = Mem()
        sim = Simulation(gb.mbs, IntegratorSettings(step=5e-5, spectral_radius=0.8, progress=False), gb.sensors, sink)
        sim.run(0.08)
        means[housing] = {
            n: np.vstack(sink.d[f"/bearing/{n}/force"])[-400:, :3].mean(0) for n in ("rear_journal", "front_journal")
        }
        for n, f in means[housing].items():
            static = prepared.statics.bearings[n].force
            scale = np.abs(static).max()
            # 2 % covers the worm's TE ripple averaged over 4.3 worm revolutions and the decaying ramp transient
            np.testing.assert_allclose(f, static, atol=0.02 * scale)
    for n in means["box"]:
        np.testing.assert_allclose(means["box"][n], means["rigid"][n], atol=0.02 * np.abs(means["rigid"][n]).max())
