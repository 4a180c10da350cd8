"""Recorded state groups (evaluated over buffered samples at each drain) against live reads.

Reference: the per-item live reads at the run's final state — Exudyn node outputs for the housing
(:meth:`FlexHousing.state`, :meth:`point_velocity`), the mesh element's :meth:`GearMesh.evaluate`, the
bank's or connector's :meth:`Gearbox.bearing_load` and :meth:`FlexHousing.mount_force` — which read the
state item by item, where the state groups slice the buffered system vectors by the items' global indices.
The last recorded sample is the end state of the last chunk, i.e. the final state.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
import pytest
from test_mbs_gear_pair import MemorySink

from mbs_gearbox.mbs import assembly
from mbs_gearbox.mbs.sensors import StateGroup
from mbs_gearbox.model import load
from mbs_gearbox.parts import prepare
from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation


@pytest.mark.parametrize("fuse", [True, False], ids=["bank_modal_housing", "connectors_node_housing"])
def test_state_groups_record_what_the_live_reads_give(fuse):
    model = load("models/quickstart.toml")
    gb = assembly.build_gearbox(prepare(model), load_ramp=0.004, fuse_elements=fuse)
    assert gb.housing.linear and gb.housing.modal == fuse
    sink = MemorySink()
    sim = Simulation(
        gb.mbs,
        IntegratorSettings(step=model.solver.step, spectral_radius=0.9, progress=False, chunk=0.002),
        gb.sensors,
        sink,
        gb.load_probes,
    )
    sim.run(0.006)
    mbs, fr, h = gb.mbs, gb.frame, gb.housing
    state = [k for k, g in gb.sensors.groups.items() if isinstance(g, StateGroup)]
    assert "/housing/modal_velocities" in state and any(k.startswith("/mesh/") for k in state)
    assert any(k.startswith("/bearing/") for k in state) == fuse

    def last(topic):
        t, v = sink.get(topic)
        assert len(t) == 481 and t[-1] == pytest.approx(sim.time)  # every step, no gaps over 3 drains
        return v[-1]

    x, x_t = h.state(mbs, sim.time)
    expected = {
        "/housing/modal_coordinates": x[6:],
        "/housing/modal_velocities": x_t[6:],
        "/housing/frame_velocity": np.concatenate((fr.to_gearbox(x_t[:3]), fr.to_gearbox(x_t[3:6]))),
    }
    expected |= {
        f"/housing/point/{p}/velocity": fr.to_gearbox(h.point_velocity(mbs, sim.time, p)) for p in h.body.points
    }
    expected |= {f"/mount/{n}/force": fr.to_gearbox(h.mount_force(mbs, n)) for n in h.mount_names()}
    expected |= {f"/mesh/{n}/dte": np.array(m.evaluate(mbs, sim.time)) for n, m in gb.meshes.items()}
    expected |= {f"/bearing/{n}/force": gb.bearing_load(n) for n in gb.bearings}
    for n, m in gb.meshes.items():
        if m.n_slices > 1:
            states = [
                np.asarray(mbs.GetNodeOutput(g.node, var), float)[None]
                for g in (m.gear1, m.gear2)
                for var in (exu.OutputVariableType.Coordinates, exu.OutputVariableType.Coordinates_t)
            ]
            face, lines = m.face_series(np.array([sim.time]), *states)
            expected[f"/mesh/{n}/face_load"], expected[f"/mesh/{n}/slice_load"] = face[0], lines[0]
    for name, s in gb.shafts.items():
        q = mbs.GetNodeOutput(s.body.node, exu.OutputVariableType.Coordinates)
        v = mbs.GetNodeOutput(s.body.node, exu.OutputVariableType.Coordinates_t)
        expected[f"/shaft/{name}/speed"] = np.array([q[5], v[5]])
    assert set(state) <= set(expected)
    for topic, ref in expected.items():
        ref = np.asarray(ref, float)
        assert np.abs(ref).max() > 0, topic
        np.testing.assert_allclose(last(topic), ref, rtol=1e-10, atol=1e-12 * np.abs(ref).max(), err_msg=topic)
    sim.finalize()
