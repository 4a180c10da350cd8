"""Chunked fixed-step integration: equivalence, accuracy order, settling, failure handling.

Laws are TEST FIXTURES (linear). References: closed-form SDOF solution; second-order accuracy of
generalized-alpha (Chung & Hulbert, J. Appl. Mech. 60 (1993) 371, Sec. 3: second order for any ρ∞).
"""

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np
import pytest
from test_mbs_gear_pair import D_BRG, K_BRG, MemorySink, linear_bearing, linear_mesh

from mbs_gearbox.mbs.drive import SpeedProfile, add_load_torque, add_speed_drive
from mbs_gearbox.mbs.examples import gear_pair_example
from mbs_gearbox.mbs.sensors import (
    SensorSet,
    add_bearing_sensor,
    add_mesh_sensor,
    add_shaft_sensor,
    bearing_load_probe,
    mesh_load_probe,
)
from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation, SimulationFailure, step_size_for


def pair(variant, mesh_law=None):
    if variant == "builtin":
        m = gear_pair_example((2e8, 2000.0), (K_BRG, D_BRG), mesh_variant="builtin")
    else:
        m = gear_pair_example(mesh_law or linear_mesh(), linear_bearing())
    add_speed_drive(m.mbs, m.gear1, SpeedProfile(100.0, alpha=200.0))
    add_load_torque(m.mbs, m.gear2, 50.0)
    bank = SensorSet(sample_period=None)  # every step
    add_shaft_sensor(bank, m.mbs, {"g1": m.gear1, "g2": m.gear2})
    for b in m.bearings:
        add_bearing_sensor(bank, m.mbs, b)
    if variant != "builtin":
        add_mesh_sensor(bank, m.mesh)
    m.mbs.Assemble()
    return m, bank


@pytest.mark.parametrize("variant", ["builtin", "python"])
def test_chunked_equals_single_run(variant):
    out = []
    for chunk in (0.04, 0.0037):  # one chunk vs 11 chunks (a non-divisor: last is short)
        m, bank = pair(variant)
        sink = MemorySink()
        sim = Simulation(m.mbs, IntegratorSettings(step=2e-5, chunk=chunk, progress=False), bank, sink)
        sim.run(0.04)
        s = sim.finalize()
        out.append((sink.get("shafts"), sink.get("bearing/bearing2A"), s))
    (t0, v0), (_, f0), s0 = out[0]
    (t1, v1), (_, f1), s1 = out[1]
    assert s0["steps"] == s1["steps"] == 2000
    np.testing.assert_allclose(t1, t0, rtol=0, atol=1e-15)  # 1-ulp time differences only
    # At a chunk start SolveSteps refreshes the Jacobian (modified Newton: the one iterate moves
    # within the Newton tolerance 1e-8) and the state differs by 1 ulp; speeds of the index-3 drive
    # are angles/(γh), so 1 ulp shows as ~1e-11. Measured max deviations / signal scale: speeds 8e-11,
    # bearing forces 4e-9 (no growth over the run = no state jump); bound: the Newton tolerance 1e-8.
    np.testing.assert_allclose(v1, v0, rtol=0, atol=1e-8 * np.abs(v0).max())
    np.testing.assert_allclose(f1, f0, rtol=0, atol=1e-8 * np.abs(f0).max())
    late = slice(len(t0) // 2, None)  # the deviation does not grow with more boundaries
    assert np.abs(f1 - f0)[late].max() <= 3 * np.abs(f1 - f0)[: len(t0) // 2].max() + 1e-300


def sdof(step, rho, duration=0.5):
    mbs = exu.SystemContainer().AddSystem()
    n = mbs.AddNode(
        ei.NodeGenericODE2(
            referenceCoordinates=[0.0], initialCoordinates=[0.0], initialCoordinates_t=[1.0], numberOfODE2Coordinates=1
        )
    )
    mbs.AddObject(ei.ObjectGenericODE2(nodeNumbers=[n], massMatrix=[[1.0]], stiffnessMatrix=[[400.0]]))
    bank = SensorSet()
    bank.add("q", ["q"], ["m"], lambda mbs_, t: np.ravel(mbs_.GetNodeOutput(n, exu.OutputVariableType.Coordinates)))
    mbs.Assemble()
    sink = MemorySink()
    sim = Simulation(mbs, IntegratorSettings(step=step, spectral_radius=rho, chunk=0.1, progress=False), bank, sink)
    sim.run(duration)
    sim.finalize()
    return sink.get("q")


@pytest.mark.parametrize("rho", [1.0, 0.9])
def test_second_order_convergence_and_sample_times(rho):
    errs = []
    for h in (1e-3, 5e-4):
        t, q = sdof(h, rho)
        np.testing.assert_allclose(np.diff(t), h, rtol=1e-9)  # one sample per step, no duplicates
        errs.append(np.abs(q[:, 0] - np.sin(20 * t) / 20).max())  # closed form
    order = np.log2(errs[0] / errs[1])
    assert 1.8 < order < 2.2


def test_buffers_are_drained_every_chunk_and_all_samples_reach_the_sink():
    m, bank = pair("builtin")
    bank.sample_period = 1e-4
    sink = MemorySink()
    sim = Simulation(m.mbs, IntegratorSettings(step=2e-5, chunk=0.005, progress=False), bank, sink)
    sim.run(0.02)
    sim.finalize()
    assert bank.buffered == 0
    t, _ = sink.get("shafts")
    assert len(sink.chunks["shafts"]) == 4 and sink.flushes == 4
    np.testing.assert_allclose(t, np.arange(201) * 1e-4, atol=1e-12)


def test_settle_then_record():
    m, bank = pair("python")
    sink = MemorySink()
    sim = Simulation(m.mbs, IntegratorSettings(step=2e-5, chunk=0.005, progress=False), bank, sink)
    f = mesh_load_probe(m.mesh)
    settled = sim.settle(f, window=0.005, rel_tol=1e-3, max_time=0.1)
    t_rec = sim.time
    sim.run(0.005)
    s = sim.finalize()
    assert settled and 0.01 <= t_rec < 0.1
    rms = [r for _, r in s["settling"]]
    assert abs(rms[-1] - rms[-2]) <= 1e-3 * rms[-2]
    t, _ = sink.get("shafts")
    assert t[0] == pytest.approx(t_rec) and t[-1] == pytest.approx(t_rec + 0.005)


def test_unstable_setting_fails_clearly_after_flushing():
    """Negative mesh stiffness (a deliberately unstable fixture) makes the torsional mode diverge."""
    m, bank = pair("python", mesh_law=linear_mesh(k=-2e8, c=0.0))
    sink = MemorySink()
    probes = {"mesh": mesh_load_probe(m.mesh)} | {b.name: bearing_load_probe(b) for b in m.bearings}
    sim = Simulation(
        m.mbs,
        IntegratorSettings(step=2e-5, chunk=0.002, max_velocity=1e3, progress=False),
        bank,
        sink,
        load_probes=probes,
    )
    with pytest.raises(SimulationFailure) as e:
        sim.run(0.05)
    msg = str(e.value)
    assert "simulation failed at t = " in msg and "last step size 2e-05 s" in msg
    assert "exploding state" in msg and "most loaded element: mesh" in msg
    assert e.value.element == "mesh" and 0 < e.value.time < 0.05
    t, v = sink.get("shafts")
    # data of the unfinished chunk reached the sink: last sample one step before the failure
    assert t[-1] == pytest.approx(e.value.time - 2e-5, abs=1e-12)
    assert t[-1] > 0.002 * int(e.value.time / 0.002) - 1e-12


def test_step_size_for_and_argument_checks():
    assert step_size_for(2500.0, 20) == pytest.approx(2e-5)
    with pytest.raises(ValueError, match="f_max"):
        step_size_for(0.0)
    with pytest.raises(ValueError, match="spectral_radius"):
        IntegratorSettings(step=1e-5, spectral_radius=1.5)


def test_newton_failure_is_reported_with_time_and_element():
    """Reproducer found while building: a 1e7 N m/rad joint between two spinning bodies needs an
    absolute Newton tolerance above its round-off floor k·eps·|θ| ≈ 1e7·2e-16·2 ≈ 4e-9 N m; with
    Exudyn's default 1e-10 Newton cannot converge after ~2 rad of spin."""
    from mbs_gearbox.mbs.bearing_element import add_linear_bearing
    from mbs_gearbox.mbs.nodes import add_rigid_body, join_rigid

    mbs = exu.SystemContainer().AddSystem()
    ground = mbs.AddObject(ei.ObjectGround())
    s = add_rigid_body(mbs, (0, 0, 0), 3.0, (4e-3, 4e-3, 6e-3), spin_speed=100.0)
    g = add_rigid_body(mbs, (0, 0, 0), 1.0, (1e-3, 1e-3, 2e-3), spin_speed=100.0)
    b = add_linear_bearing(
        mbs, mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=ground)), s.marker, [1e7, 1e7, 1e7, 1e4, 1e4, 0.0]
    )
    join_rigid(mbs, s.marker, g.marker, stiffness=(1e9, 1e7))
    add_speed_drive(mbs, s, SpeedProfile(100.0, alpha=100.0))
    bank = SensorSet()
    add_shaft_sensor(bank, mbs, {"s": s})
    mbs.Assemble()
    sink = MemorySink()
    sim = Simulation(
        mbs,
        IntegratorSettings(step=1e-4, chunk=0.01, absolute_tolerance=1e-10, progress=False),
        bank,
        sink,
        load_probes={"bearing": bearing_load_probe(b)},
    )
    with pytest.raises(SimulationFailure, match="Newton did not converge") as e:
        sim.run(0.1)
    assert "most loaded element: bearing" in str(e.value)
    t, _ = sink.get("shafts")
    assert e.value.time - 2e-4 <= t[-1] < e.value.time
