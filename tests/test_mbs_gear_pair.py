"""Two rigid spur gears on four bearings (rigid housing): kinematics, static balance, energy, step.

The force laws here are TEST FIXTURES (linear springs), not the gearbox laws of gears/ and bearings/.
References: rigid-body statics and kinematics (z1/z2 speed ratio, F_n = T/r_b2, symmetric bearing
split), energy conservation of the trapezoidal rule for linear systems (generalized-alpha with
ρ∞ = 1 is the trapezoidal rule: Chung & Hulbert, J. Appl. Mech. 60 (1993) 371, Sec. 3).
"""

import numpy as np
import pytest

from mbs_gearbox.mbs.drive import SpeedProfile, add_load_torque, add_speed_drive
from mbs_gearbox.mbs.examples import SpurPairGeometry, gear_pair_example
from mbs_gearbox.mbs.nodes import kinetic_energy
from mbs_gearbox.mbs.sensors import SensorSet, add_bearing_sensor, add_drive_sensor, add_mesh_sensor, add_shaft_sensor
from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation

K_MESH, C_MESH = 2e8, 2000.0  # fixture: typical spur mesh stiffness, ζ ≈ 6 %
K_BRG = np.array([1e8, 1e8, 1e8, 1e4, 1e4, 0.0])  # fixture bearing, spin entry free
D_BRG = np.array([1e3, 1e3, 1e3, 0.0, 0.0, 0.0])
T_LOAD = 50.0
OMEGA1 = 100.0


class MemorySink:
    """In-memory Sink (test double of the MCAP recorder)."""

    def __init__(self):
        self.meta, self.chunks, self.flushes = {}, {}, 0

    def add_group(self, topic, channel_names, units, description):
        self.meta[topic] = (list(channel_names), list(units), description)
        self.chunks[topic] = []

    def append(self, topic, t, values):
        assert values.shape == (len(t), len(self.meta[topic][0]))
        self.chunks[topic].append((np.array(t), np.array(values)))

    def flush(self):
        self.flushes += 1

    def get(self, topic):
        return (np.concatenate([c[0] for c in self.chunks[topic]]), np.concatenate([c[1] for c in self.chunks[topic]]))


def linear_mesh(k=K_MESH, c=C_MESH):
    return lambda t, d, tau, d_t, tau_t, th: (k * d + c * d_t, 0.0)


def linear_bearing(K=K_BRG, D=D_BRG):
    return lambda d, r, v, w: np.concatenate((K[:3] * d + D[:3] * v, K[3:] * r + D[3:] * w))


def loaded_pair(variant, step=2e-5, duration=0.08, mesh_law=None, sample_period=1e-4):
    if variant == "python":
        m = gear_pair_example(mesh_law or linear_mesh(), linear_bearing(), speed1=OMEGA1)
    else:
        m = gear_pair_example((K_MESH, C_MESH), (K_BRG, D_BRG), speed1=OMEGA1, mesh_variant="builtin")
    drive = add_speed_drive(m.mbs, m.gear1, SpeedProfile(OMEGA1))
    add_load_torque(m.mbs, m.gear2, T_LOAD)  # gear 2 turns −z: +T_LOAD resists it
    bank = SensorSet(sample_period=sample_period)
    add_shaft_sensor(bank, m.mbs, {"g1": m.gear1, "g2": m.gear2})
    if variant == "python":
        add_mesh_sensor(bank, m.mesh)
    for b in m.bearings:
        add_bearing_sensor(bank, m.mbs, b)
    add_drive_sensor(bank, drive)
    m.mbs.Assemble()
    sink = MemorySink()
    sim = Simulation(m.mbs, IntegratorSettings(step=step, chunk=0.01, progress=False), bank, sink)
    sim.run(duration)
    summary = sim.finalize()
    return m, sink, summary


@pytest.mark.parametrize("variant", ["python", "builtin"])
def test_loaded_pair_kinematics_and_statics(variant):
    m, sink, summary = loaded_pair(variant)
    g = m.geometry
    t, v = sink.get("shafts")
    late = t > 0.04  # transients (ζ ≈ 4–6 %, slowest mode ~1 kHz) decayed to < 1e-6
    ratio = v[late, 3].mean() / v[late, 1].mean()
    assert ratio == pytest.approx(-g.z1 / g.z2, rel=1e-6)  # rigid kinematics; residual = decayed transient
    assert v[late, 1].mean() == pytest.approx(OMEGA1, rel=1e-12)  # constraint drive tracks exactly
    fn_ref = T_LOAD / g.rb2
    if variant == "python":
        t, mesh = sink.get("mesh/mesh")
        assert mesh[late, 1].mean() == pytest.approx(fn_ref, rel=0.01)  # brief: 1 %
        assert mesh[late, 0].mean() == pytest.approx(fn_ref / K_MESH, rel=0.01)
    n = np.array([np.sin(g.pressure_angle), np.cos(g.pressure_angle)])
    for b in m.bearings:
        t, f = sink.get(f"bearing/{b.name}")
        # each shaft: mesh force at mid-span, two symmetric bearings carry half each; gear 1 gets −F n
        sign = -1.0 if b.name.startswith("bearing1") else 1.0
        np.testing.assert_allclose(f[late, :2].mean(0), sign * 0.5 * fn_ref * n, rtol=0.01)
        assert np.abs(f[late, 2:].mean(0)).max() < 1e-6 * fn_ref
    t, T = sink.get("drive")
    assert T[late, 0].mean() == pytest.approx(T_LOAD * g.z1 / g.z2, rel=0.01)  # power balance
    assert summary["newton_iterations_per_step"] == pytest.approx(1.0, abs=0.05)


def bearing_potential(mbs, bearings, K=K_BRG):
    import exudyn as exu

    e = 0.0
    for b in bearings:
        d = mbs.GetObjectOutput(b.object_number, exu.OutputVariableType.DisplacementLocal)
        r = mbs.GetObjectOutput(b.object_number, exu.OutputVariableType.Rotation)
        x = np.concatenate((d, [r[0], r[1], 0.0]))
        e += 0.5 * x @ (K * x)
    return e


def test_energy_conserved_without_damping_and_drive():
    """Free spinning pair with an initial mesh and bearing vibration, no damping, ρ∞ = 1."""
    m = gear_pair_example(linear_mesh(c=0.0), linear_bearing(D=np.zeros(6)), speed1=OMEGA1)
    mbs = m.mbs
    mbs.Assemble()
    import exudyn as exu

    q0 = np.array(mbs.systemData.GetODE2Coordinates())
    q0[1] = 2e-6  # gear 1 pushed 2 µm along y: mesh and bearings pre-deflected
    q0[3] = 1e-4  # and tilted
    mbs.systemData.SetODE2Coordinates(q0, configuration=exu.ConfigurationType.Initial)
    d1, d2 = m.geometry.loa_vectors()

    def energy_parts():
        q = np.array(mbs.systemData.GetODE2Coordinates())
        delta = d1 @ q[:6] - d2 @ q[6:12]
        return [
            kinetic_energy(mbs, [m.gear1, m.gear2], m.masses, m.inertias),
            0.5 * K_MESH * delta**2 + bearing_potential(mbs, m.bearings),
        ]

    bank = SensorSet(sample_period=5e-4)
    bank.add("energy", ["kinetic", "elastic"], ["J", "J"], lambda mbs_, t: energy_parts())
    sink = MemorySink()
    sim = Simulation(mbs, IntegratorSettings(step=1e-5, spectral_radius=1.0, chunk=0.01, progress=False), bank, sink)
    sim.run(0.03)
    sim.finalize()
    t, E = sink.get("energy")
    total = E.sum(axis=1)
    elastic0 = E[0, 1]  # 4.5e-3 J of vibration energy, 15.4 J in total
    assert E[:, 1].min() < 0.5 * elastic0  # energy really is exchanged (vibration happens)
    # the linear part (mesh, bearings) is conserved exactly by the trapezoidal rule; the gyroscopic
    # rigid-body terms and the Rxyz-angle bearing moments are nonlinear, so allow 0.1 % of the
    # vibration energy over 3000 steps (measured 2.9e-7 J = 6.6e-5 of it, 2e-8 of the total)
    assert np.abs(total - total[0]).max() < 1e-3 * elastic0


def test_halving_step_changes_mesh_force_amplitude_below_1_percent():
    """Mesh force at the mesh frequency with k(θ1) and a transmission error, both periodic at z1/rev."""
    g = SpurPairGeometry()
    eps, e0 = 0.2, 2e-6

    def varying_mesh(t, d, tau, d_t, tau_t, th):  # fixture: sinusoidal stiffness and error
        return K_MESH * (1 + eps * np.cos(g.z1 * th)) * (d - e0 * np.sin(g.z1 * th)) + C_MESH * d_t, 0.0

    amps = []
    fm = g.z1 * OMEGA1  # rad/s
    for h in (2e-5, 1e-5):
        m, sink, _ = loaded_pair("python", step=h, duration=0.06, mesh_law=varying_mesh)
        t, v = sink.get("mesh/mesh")
        late = t > 0.03
        A = np.column_stack((np.cos(fm * t[late]), np.sin(fm * t[late]), np.ones(late.sum())))
        c = np.linalg.lstsq(A, v[late, 1], rcond=None)[0]
        amps.append(np.hypot(c[0], c[1]))
    # sanity that the excitation acts: below the mesh resonance the free gear 2 follows the error,
    # F ≈ m_eq ω_m² e0 with m_eq = J2 / r_b2² (single-dof estimate; bearings and k(θ) modulation
    # change it by tens of %, hence the loose factor 2)
    m_eq = g.disc(g.r2)[1][2] / g.rb2**2
    assert 0.5 < amps[0] / (m_eq * fm**2 * e0) < 2.0
    assert abs(amps[0] - amps[1]) / amps[1] < 0.01
