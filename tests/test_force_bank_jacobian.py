"""The force bank's own Jacobian (``jacobianUserFunction``) against finite differences and Exudyn's.

References: (1) central differences of the bank's forces over every bank coordinate, done here by brute
force at a loaded state (the kernel differentiates each element over its own few inputs and chains a
modal interface through its map, so this checks the chain and the assembly); (2) the system Jacobian
Exudyn builds by its own numerical differentiation once the function is removed, at the same state and
with the integrator's factors (checks sign convention, factors and the local-to-global placement).
"""

from __future__ import annotations

import numpy as np
import pytest

from mbs_gearbox.mbs import assembly
from mbs_gearbox.mbs.force_bank import bank_forces, bank_jacobian
from mbs_gearbox.mbs.sensors import NullSink
from mbs_gearbox.model import load
from mbs_gearbox.parts import prepare
from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation


@pytest.fixture(scope="module")
def loaded():
    """The quick-start gearbox with its modal housing, loaded (after the 4 ms load ramp)."""
    model = load("models/quickstart.toml")
    gb = assembly.build_gearbox(prepare(model), load_ramp=0.004)
    sim = Simulation(
        gb.mbs,
        IntegratorSettings(step=model.solver.step, spectral_radius=0.9, progress=False),
        gb.sensors,
        NullSink(),
        gb.load_probes,
    )
    sim.run(0.006)
    yield gb, sim
    sim.finalize()


def test_bank_jacobian_equals_central_differences_of_its_forces(loaded):
    gb, sim = loaded
    fb = gb.force_bank
    assert gb.housing.modal and fb.dampers and fb.torques and fb.meshes
    sd = gb.mbs.systemData
    q = np.asarray(sd.GetODE2Coordinates())[fb._ltg]
    v = np.asarray(sd.GetODE2Coordinates_t())[fb._ltg]
    t, n = sim.time, fb._n

    def forces(q_, v_):
        f = np.zeros(n)
        bank_forces(t, q_, v_, *fb._layout, f, np.zeros((len(fb.bearings), 6)), np.zeros_like(fb._counts))
        return f

    for fq, fv in ((1.0, 0.0), (0.0, 1.0)):
        J = np.zeros((n, n))
        bank_jacobian(t, q, v, fq, fv, *fb._layout, J)
        ref = np.zeros((n, n))
        x = q if fq else v
        for j in range(n):
            e = np.zeros(n)
            e[j] = (1e-9 if fq else 1e-6) * (1 + abs(x[j]))
            if fq:
                ref[:, j] = -(forces(q + e, v) - forces(q - e, v)) / (2 * e[j])
            else:
                ref[:, j] = -(forces(q, v + e) - forces(q, v - e)) / (2 * e[j])
        assert np.abs(ref).max() > (1e8 if fq else 1e3)  # bearing and mesh stiffness / damping
        np.testing.assert_allclose(J, ref, rtol=0, atol=1e-6 * np.abs(ref).max())


def test_exudyn_builds_the_same_system_jacobian_with_and_without_the_bank_function(loaded):
    gb, sim = loaded
    solver = sim._solver
    obj = gb.force_bank.object_number
    fq, fv = 1.0, 1e4  # the ratio of the integrator's factors at this step size (1/h scale)
    solver.ComputeJacobianODE2RHS(gb.mbs, scalarFactor_ODE2=fq, scalarFactor_ODE2_t=fv)
    mine = np.array(solver.GetSystemJacobian())
    function = gb.mbs.GetObjectParameter(obj, "jacobianUserFunction")
    gb.mbs.SetObjectParameter(obj, "jacobianUserFunction", 0)  # Exudyn differentiates the bank itself
    try:
        solver.ComputeJacobianODE2RHS(gb.mbs, scalarFactor_ODE2=fq, scalarFactor_ODE2_t=fv)
        numerical = np.array(solver.GetSystemJacobian())
    finally:
        gb.mbs.SetObjectParameter(obj, "jacobianUserFunction", function)
    n2 = len(gb.mbs.systemData.GetODE2Coordinates())  # the ODE2 block (the drive constraint's row is empty)
    mine, numerical = mine[:n2, :n2], numerical[:n2, :n2]
    rows = np.abs(numerical).max(axis=1)
    assert rows.min() > 0
    # per row: Exudyn's forward differences are the coarser of the two: a step of ~1e-9 m on a Hertzian
    # contact compressed by ~1e-5 m is off by ~h / (2 delta) ~ 1e-4 of the stiffness
    err = np.abs(mine - numerical).max(axis=1) / rows
    assert err.max() < 1e-4
    assert np.median(err) < 1e-5
