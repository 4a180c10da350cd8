"""Single elements against closed-form references. Force laws are TEST FIXTURES (linear)."""

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from test_mbs_gear_pair import MemorySink

from mbs_gearbox.mbs.bearing_element import add_bearing, add_linear_bearing, inner_ring_law, tilt_rates
from mbs_gearbox.mbs.drive import (
    RoadLoad,
    SpeedProfile,
    add_imbalance,
    add_load_torque,
    add_road_load,
    add_speed_drive,
    add_torque_ripple,
)
from mbs_gearbox.mbs.nodes import add_rigid_body, join_rigid
from mbs_gearbox.mbs.sensors import (
    SensorSet,
    add_bearing_sensor,
    add_drive_sensor,
    add_modal_sensor,
    add_point_sensor,
    add_shaft_sensor,
)
from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation

OVT = exu.OutputVariableType
M, J = 3.0, np.array([0.004, 0.004, 0.006])
K = np.array([1e7, 1e7, 1e7, 1e4, 1e4, 0.0])


def shaft_on_bearings(law=None, spin=0.0, D=np.zeros(6)):
    """One rigid shaft on one bearing at its centre (fixture: linear law)."""
    mbs = exu.SystemContainer().AddSystem()
    ground = mbs.AddObject(ei.ObjectGround())
    s = add_rigid_body(mbs, (0, 0, 0), M, J, spin_speed=spin)
    mh = mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=ground))
    if law is None:
        b = add_linear_bearing(mbs, mh, s.marker, K, D)
    else:
        b = add_bearing(mbs, mh, s.marker, law)
    return mbs, s, b


def run(mbs, bank, duration, step=1e-4, rho=0.9):
    mbs.Assemble()
    sink = MemorySink()
    sim = Simulation(mbs, IntegratorSettings(step=step, spectral_radius=rho, chunk=0.05, progress=False), bank, sink)
    sim.run(duration)
    sim.finalize()
    return sink


def test_tilt_rates_match_finite_difference_of_rxyz_angles():
    rng = np.random.default_rng(1)
    for _ in range(20):
        ang = np.array([*rng.uniform(-0.2, 0.2, 2), rng.uniform(-3, 3)])
        rate = rng.normal(size=3) * [1, 1, 100]
        h = 1e-7

        def A(a):
            return Rotation.from_euler("XYZ", a).as_matrix()  # intrinsic = Rx·Ry·Rz

        Adot = (A(ang + h * rate) - A(ang - h * rate)) / (2 * h)
        W = Adot @ A(ang).T
        omega = np.array([W[2, 1], W[0, 2], W[1, 0]])  # global angular velocity
        np.testing.assert_allclose(tilt_rates(ang, omega), rate[:2], rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("spin_angle", [0.3, 3.3, 100.0])
def test_bearing_law_sees_tilt_only_for_spinning_shaft(spin_angle):
    """Statically tilted shaft spinning at 50 rad/s: the law must see the tilt, zero rates, no spin."""
    seen = []

    def law(d, r, v, w):
        seen.append((d.copy(), r.copy(), w.copy()))
        return np.concatenate((K[:3] * d, K[3:] * r))

    mbs, s, b = shaft_on_bearings(law)
    mbs.Assemble()
    mbs.systemData.SetODE2Coordinates([1e-4, 0, 0, 0.01, -0.02, spin_angle], exu.ConfigurationType.Current)
    mbs.systemData.SetODE2Coordinates_t([0, 0, 0, 0, 0, 50.0], exu.ConfigurationType.Current)
    f = mbs.GetObjectOutput(b.object_number, OVT.TorqueLocal)
    d, r, w = seen[-1]
    np.testing.assert_allclose(d, [1e-4, 0, 0], atol=1e-15)
    np.testing.assert_allclose(r[:2], [0.01, -0.02], rtol=1e-12)
    assert r[2] == 0 and w[2] == 0
    np.testing.assert_allclose(w[:2], 0, atol=1e-12)  # spin × tilt removed
    assert f[2] == 0


def test_bearing_force_sign_is_load_on_housing_and_restores_shaft():
    mbs, s, b = shaft_on_bearings(D=np.array([2e3, 2e3, 2e3, 0, 0, 0]))  # ζ ≈ 0.18
    add_load_torque(mbs, s, 0.0)
    mbs.AddLoad(ei.LoadForceVector(markerNumber=s.marker, loadVector=[100.0, -50.0, 0.0]))
    bank = SensorSet()
    add_bearing_sensor(bank, mbs, b)
    sink = run(mbs, bank, 0.05, step=1e-4)  # step response decayed by e^{-16}
    t, f = sink.get(f"bearing/{b.name}")
    np.testing.assert_allclose(f[-1, :2], [100.0, -50.0], rtol=1e-3)  # housing carries the load
    q = mbs.systemData.GetODE2Coordinates()
    np.testing.assert_allclose(q[:2], np.array([100.0, -50.0]) / K[:2], rtol=1e-3)


def test_inner_ring_adapter_matches_builtin_bearing():
    """A linear inner-ring law F = −K x − D v through the adapter equals the built-in connector."""
    Dd = np.array([2e3, 2e3, 2e3, 0, 0, 0])
    res = []
    for law in (None, inner_ring_law(lambda x, v: -(K * x + Dd * v))):
        mbs, s, b = shaft_on_bearings(law, spin=80.0, D=Dd)
        mbs.AddLoad(ei.LoadForceVector(markerNumber=s.marker, loadVector=[30.0, 70.0, -20.0]))
        mbs.AddLoad(ei.LoadTorqueVector(markerNumber=s.marker, loadVector=[0.5, -0.2, 0.0]))
        bank = SensorSet()
        add_bearing_sensor(bank, mbs, b)
        res.append(run(mbs, bank, 0.05).get(f"bearing/{b.name}")[1])
    # same physics; the built-in damper sees ω (with spin × tilt), the adapter the tilt rates, but
    # the tilt damping is zero here, so both agree to the Newton tolerance
    np.testing.assert_allclose(res[1], res[0], rtol=0, atol=1e-6 * np.abs(res[0]).max())
    np.testing.assert_allclose(res[0][-1, :3], [30.0, 70.0, -20.0], rtol=1e-3)


def test_road_load_linear_and_quadratic_decay():
    """J ω̇ = −k1 ω → ω0 e^{−k1 t/J};  J ω̇ = −k2 ω² → ω0 / (1 + k2 ω0 t / J)."""
    w0, T = 200.0, 0.2
    for load, ref in (
        (RoadLoad(0.0, k1=0.01), lambda t: w0 * np.exp(-0.01 * t / J[2])),
        (RoadLoad(0.0, k2=5e-5), lambda t: w0 / (1 + 5e-5 * w0 * t / J[2])),
    ):
        mbs, s, b = shaft_on_bearings(spin=w0)
        add_road_load(mbs, s, load)
        bank = SensorSet()
        add_shaft_sensor(bank, mbs, {"s": s})
        sink = run(mbs, bank, T, step=1e-4)
        t, v = sink.get("shafts")
        # the load is evaluated from the current Newton iterate (not in the Jacobian): first-order
        # accurate in h; at h·k/J = 2.5e-4 per step the error stays < 1e-4 relative
        np.testing.assert_allclose(v[:, 1], ref(t), rtol=1e-4)
        assert v[-1, 1] < 0.9 * w0


def test_speed_ramp_constraint_tracks_exactly_and_pd_closely():
    prof = SpeedProfile(omega0=50.0, alpha=400.0)
    for mode, tol in (("constraint", 1e-9), ("pd", 2e-3)):
        mbs, s, b = shaft_on_bearings(spin=prof.omega0)
        drive = add_speed_drive(mbs, s, prof, mode=mode, kp=1e5, kd=1e3)
        bank = SensorSet()
        add_shaft_sensor(bank, mbs, {"s": s})
        add_drive_sensor(bank, drive)
        sink = run(mbs, bank, 0.2, step=1e-4)
        t, v = sink.get("shafts")
        late = t > 0.05
        np.testing.assert_allclose(v[late, 1], prof.speed(t[late]), rtol=tol)
        t, T = sink.get("drive")
        # the drive must supply J α (frictionless shaft)
        np.testing.assert_allclose(T[late, 0], J[2] * prof.alpha, rtol=max(tol, 1e-6) * 50)


def test_ripple_is_absorbed_by_constraint_drive():
    """Constant-speed free inertia: drive torque = −ripple torque Σ A sin(o θ)."""
    w = 100.0
    mbs, s, b = shaft_on_bearings(spin=w)
    drive = add_speed_drive(mbs, s, SpeedProfile(w))
    add_torque_ripple(mbs, s, orders=[2.0, 4.0], amplitudes=[5.0, 1.0], phases=[0.0, 0.5])
    bank = SensorSet()
    add_drive_sensor(bank, drive)
    sink = run(mbs, bank, 0.1, step=1e-4)
    t, T = sink.get("drive")
    th = w * t
    ripple = 5.0 * np.sin(2 * th) + 1.0 * np.sin(4 * th + 0.5)
    np.testing.assert_allclose(T[5:, 0], -ripple[5:], atol=0.01)  # 0.2 % of the 5 N m amplitude


def test_imbalance_orbit_radius_and_centripetal_point_acceleration():
    """Isotropic support k, rotating force m e ω²: orbit radius m e ω² / sqrt((k − M ω²)² + (c ω)²)."""
    w, me, c = 400.0, 1e-4, 200.0
    D = np.array([c, c, c, 0, 0, 0])
    mbs, s, b = shaft_on_bearings(spin=w, D=D)
    add_speed_drive(mbs, s, SpeedProfile(w))
    add_imbalance(mbs, s, me)
    bank = SensorSet()
    add_point_sensor(bank, mbs, s.body, (0.0, 0.0, 0.0), "centre", ("Displacement",))
    add_point_sensor(bank, mbs, s.body, (0.05, 0.0, 0.0), "rim", ("Velocity", "Acceleration"))
    sink = run(mbs, bank, 0.3, step=1e-4)
    t, x = sink.get("centre")
    late = t > 0.2  # free vibration decays with c/(2M) = 33 1/s: e^{-3.3} plus margin
    r = np.hypot(x[late, 0], x[late, 1])
    ref = me * w**2 / np.hypot(K[0] - M * w**2, c * w)
    np.testing.assert_allclose(r, ref, rtol=0.02)  # residual free vibration e^{-6.6} ≈ 0.1 %, + h²
    t, va = sink.get("rim")
    np.testing.assert_allclose(np.linalg.norm(va[late, :3], axis=1), w * 0.05, rtol=1e-3)
    np.testing.assert_allclose(np.linalg.norm(va[late, 3:], axis=1), w**2 * 0.05, rtol=1e-2)


def test_gear_joined_rigidly_and_elastically_turns_with_shaft():
    for stiffness in (None, (1e9, 1e7)):
        mbs, s, b = shaft_on_bearings(spin=100.0)
        g = add_rigid_body(mbs, (0, 0, 0), 1.0, (1e-3, 1e-3, 2e-3), spin_speed=100.0)
        # elastic variant: rotational ζ = 20 / (2 sqrt(1e7 · 2e-3)) ≈ 0.07 so the joint mode decays
        join_rigid(mbs, s.marker, g.marker, stiffness=stiffness, damping=(1e3, 20.0))
        drive = add_speed_drive(mbs, s, SpeedProfile(100.0, alpha=100.0))
        bank = SensorSet()
        add_shaft_sensor(bank, mbs, {"s": s, "g": g})
        add_drive_sensor(bank, drive)
        sink = run(mbs, bank, 0.1, step=1e-4)
        t, v = sink.get("shafts")
        # the sudden start of the ramp rings the 11 kHz joint mode: compare after 0.03 s
        # (physical decay e^{-ζ ω t} ≈ e^{-150}; the rigid joint is damped numerically by ρ∞ = 0.9)
        late = t > 0.03
        np.testing.assert_allclose(v[late, 3], v[late, 1], rtol=1e-6)
        t, T = sink.get("drive")
        np.testing.assert_allclose(T[late, 0], (J[2] + 2e-3) * 100.0, rtol=1e-4)  # both inertias accelerated


def test_modal_sensor_reads_generic_node_rates():
    """SDOF ODE2 (m q̈ + k q = 0, q(0)=0, q̇(0)=1): q̇ = cos(ω t)."""
    mbs = exu.SystemContainer().AddSystem()
    n = mbs.AddNode(
        ei.NodeGenericODE2(
            referenceCoordinates=[0.0], initialCoordinates=[0.0], initialCoordinates_t=[1.0], numberOfODE2Coordinates=1
        )
    )
    mbs.AddObject(ei.ObjectGenericODE2(nodeNumbers=[n], massMatrix=[[1.0]], stiffnessMatrix=[[100.0]]))
    bank = SensorSet()
    add_modal_sensor(bank, mbs, n, 1, "modal")
    sink = run(mbs, bank, 0.5, step=1e-4, rho=1.0)
    t, q = sink.get("modal")
    np.testing.assert_allclose(q[:, 0], np.cos(10 * t), atol=1e-5)  # trapezoidal phase error ω³h²t/12
