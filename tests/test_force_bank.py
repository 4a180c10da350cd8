"""The force bank (all map bearings and meshes in one Exudyn item) against the separate elements.

Reference: Exudyn's own ``ObjectConnectorRigidBodySpringDamper`` (one per bearing, the relative
kinematics computed by the engine) and one ``ObjectGenericODE2`` per mesh: the same model built both
ways must follow the same trajectory. The bank recomputes the connector kinematics from the Rxyz node
coordinates, so any slip in a rotation, an arm or a sign shows up as a force difference.
"""

from __future__ import annotations

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np
import pytest

from mbs_gearbox.mbs import assembly
from mbs_gearbox.mbs.force_bank import marker_point
from mbs_gearbox.mbs.sensors import NullSink
from mbs_gearbox.model import load
from mbs_gearbox.parts import prepare
from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation


def _run(model, rigid: bool, fuse: bool, duration: float):
    gb = assembly.build_gearbox(prepare(model), rigid_housing=rigid, load_ramp=0.004, fuse_elements=fuse)
    # tight Newton tolerances: the flexible housing has other coordinates in the bank (mounted
    # eigen-coordinates), where the production tolerance stops Newton at other iterates (1e-6 apart)
    sim = Simulation(
        gb.mbs,
        IntegratorSettings(
            step=model.solver.step,
            spectral_radius=0.9,
            progress=False,
            relative_tolerance=1e-8,
            absolute_tolerance=1e-7,
        ),
        gb.sensors,
        NullSink(),
        gb.load_probes,
    )
    sim.run(duration)
    h = gb.housing
    out = (
        {n: gb.bearing_load(n) for n in gb.bearings},
        {n: np.array(m.evaluate(gb.mbs, sim.time)) for n, m in gb.meshes.items()},
        sim.summary.newton_iterations,
        {} if h is None else {n: h.mount_force(gb.mbs, n) for n in h.mount_names()},
        None if h is None else np.concatenate(h.state(gb.mbs, sim.time)),
    )
    sim.finalize()
    return gb, out


@pytest.mark.parametrize("rigid", [True, False], ids=["rigid_housing", "linear_housing"])
def test_bank_follows_the_separate_elements(rigid):
    """Rigid housing: the same coordinates. Flexible housing: the bank's run has the housing in mounted
    eigen-coordinates with the mounts folded in (``ModalHandle``), the separate run the interface-node
    superelement with mount connectors: a change of coordinates."""
    model = load("models/quickstart.toml")
    gb_sep, (loads_sep, mesh_sep, it_sep, mounts_sep, state_sep) = _run(model, rigid, False, 0.008)
    gb, (loads, mesh, it, mounts, state) = _run(model, rigid, True, 0.008)
    assert gb_sep.force_bank is None
    assert gb.force_bank is not None
    assert rigid or (gb.housing.modal and not gb_sep.housing.modal)
    # every map bearing and the mesh went into the bank
    assert all(b.bank_index is not None for b in gb.bearings.values())
    assert len(gb.force_bank.meshes) == len(gb.meshes)
    for name, L in loads_sep.items():
        # loaded bearings (hundreds of N): equal to round-off over 640 steps
        assert np.abs(L[:3]).max() > 100.0
        np.testing.assert_allclose(loads[name], L, rtol=0, atol=1e-8 * np.abs(L).max())
    for name, m in mesh_sep.items():
        np.testing.assert_allclose(mesh[name], m, rtol=1e-9)
    # the bank brings its own Jacobian (central differences), the separate elements Exudyn's numerical
    # one (forward differences): the iterates differ below the tolerance, the iteration counts a little
    assert abs(it - it_sep) < 0.05 * it_sep
    if not rigid:
        for name, F in mounts_sep.items():
            assert np.abs(F).max() > 10.0
            np.testing.assert_allclose(mounts[name], F, rtol=0, atol=1e-7 * np.abs(F).max())
        # the housing's recorded coordinates [u_f, phi_f, q] and rates
        np.testing.assert_allclose(state, state_sep, rtol=0, atol=1e-6 * np.abs(state_sep).max())
    # the bank counts the solver's evaluations in the laws' counters (out-of-map notes)
    assert all(b.law.calls > 0 for b in gb.bearings.values())


def test_bank_meshes_with_transmission_error_and_eccentricity_follow_the_separate_elements():
    """The bank packs each mesh's TE series and eccentricities into flat arrays: the same run as with one
    mesh item calling the law directly (two eccentric gears, three TE harmonics, a held speed ramp)."""
    import tomllib
    from pathlib import Path

    from mbs_gearbox.model import from_dict

    path = Path(__file__).resolve().parents[1] / "models" / "quickstart.toml"
    data = tomllib.loads(path.read_text())
    data["gear_pairs"][0]["transmission_error"] = {"sine": [2e-6, 0.5e-6, 0.2e-6], "cosine": [1e-6]}
    data["excitations"] = {
        "eccentricity": [{"gear": "pinion", "amplitude": 6e-6, "phase_deg": 30.0}, {"gear": "wheel", "amplitude": 9e-6}]
    }
    model = from_dict(data, path=str(path))
    _, (loads_sep, mesh_sep, _, _, _) = _run(model, True, False, 0.006)
    gb, (loads, mesh, _, _, _) = _run(model, True, True, 0.006)
    law = gb.meshes["mesh"].law
    assert law.series.shape == (3, 2) and law.ecc.shape == (2, 4)
    for name, L in loads_sep.items():
        np.testing.assert_allclose(loads[name], L, rtol=0, atol=1e-8 * np.abs(L).max())
    for name, m in mesh_sep.items():
        np.testing.assert_allclose(mesh[name], m, rtol=1e-9)


def test_marker_points_of_rigid_markers_and_refusal_of_others():
    mbs = exu.SystemContainer().AddSystem()
    ground = mbs.AddObject(ei.ObjectGround(referencePosition=[0.0, 0.0, 0.5]))
    node = int(mbs.AddNode(ei.NodeRigidBodyRxyz(referenceCoordinates=[1.0, 2.0, 3.0, 0.0, 0.0, 0.0])))
    body = mbs.AddObject(ei.ObjectRigidBody(mass=1.0, inertia=[1, 1, 1, 0, 0, 0], nodeNumber=node))
    p = marker_point(mbs, mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=body, localPosition=[0, 0, 0.1])))
    assert p.node == node and np.allclose(p.offset, [0, 0, 0.1]) and np.allclose(p.reference[:3], [1, 2, 3])
    g = marker_point(mbs, mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=ground, localPosition=[0.2, 0, 0])))
    assert g.node is None and np.allclose(g.reference, [0.2, 0.0, 0.5])
    n = marker_point(mbs, mbs.AddMarker(ei.MarkerNodeRigid(nodeNumber=node)))
    assert n.node == node and np.allclose(n.offset, 0.0)
    # a position-only marker cannot carry a bearing moment: not a bank point
    assert marker_point(mbs, mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=body, localPosition=[0, 0, 0]))) is None


def test_ffrf_shafts_keep_their_bearing_connectors_and_the_node_housing():
    # an FFRF shaft's seats are superelement markers, which the bank cannot evaluate: those bearings
    # keep a connector each, so the housing keeps its interface nodes (regression: the housing went
    # modal and the connectors had no housing marker)
    import tomllib
    from pathlib import Path

    from mbs_gearbox.model import from_dict

    path = Path(__file__).resolve().parents[1] / "models" / "quickstart.toml"
    data = tomllib.loads(path.read_text())
    for s in data["shafts"]:
        s.update(flexible=True, formulation="ffrf", modes=4)
    model = from_dict(data, path=str(path))
    gb = assembly.build_gearbox(prepare(model), load_ramp=0.004)
    assert gb.housing is not None and not gb.housing.modal
    assert all(b.bank_index is None for b in gb.bearings.values())
    assert len(gb.force_bank.meshes) == len(gb.meshes)
    loads = [gb.bearing_load(n) for n in gb.bearings]  # the connectors report (unloaded at t = 0)
    assert all(np.all(np.isfinite(L)) for L in loads)
