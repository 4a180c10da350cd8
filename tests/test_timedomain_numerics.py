"""Numerical checks of the assembled gearbox: step convergence and energy conservation."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.mbs import build_gearbox
from mbs_gearbox.mbs.nodes import kinetic_energy
from mbs_gearbox.mbs.sensors import NullSink
from mbs_gearbox.model import from_dict
from mbs_gearbox.parts import derive, prepare
from mbs_gearbox.record import read_mcap
from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation
from mbs_gearbox.simulate.operating_point import run_operating_point

MODEL = Path(__file__).resolve().parents[1] / "models" / "quickstart.toml"


def _mesh_line(path, f_mesh):
    g = read_mcap(path)["/mesh/mesh/dte"]
    wraps = np.flatnonzero(np.diff(g.channel("position")) < -0.5) + 1  # whole mesh periods only
    f = g.channel("force")[wraps[0] : wraps[-1]]
    t = g.time[wraps[0] : wraps[-1]] - g.time[0]
    # amplitude of the mesh-frequency line by projection on sin/cos over the record (a least-squares fit,
    # independent of the step size as long as the record spans the same time)
    A = np.column_stack([np.ones_like(t), np.cos(2 * np.pi * f_mesh * t), np.sin(2 * np.pi * f_mesh * t)])
    c = np.linalg.lstsq(A, f, rcond=None)[0]
    return float(np.hypot(c[1], c[2]))


@pytest.mark.slow
@pytest.mark.parametrize("bearings", ["ball", "linear"])
def test_halving_the_step_changes_the_mesh_line_by_less_than_one_percent(tmp_path, bearings):
    """Quick-start, rigid housing, with its deep-groove ball bearings and with stiff linear bearings.

    The line is fitted over whole mesh periods of a 0.02 s record after the settling phase (load ramp
    and settle). Measured: ball 0.85 %, linear 0.1 %; before the load ramp was introduced the ball model
    still rang from the sudden load and changed by 13 %: the step there mostly changed the numerical
    damping of the transient.
    """
    data = tomllib.loads(MODEL.read_text())
    if bearings == "linear":
        for b in data["bearings"]:
            b.update(type="linear", radial_stiffness=2e9, axial_stiffness=2e9, tilt_stiffness=0.0)
    data["housing"] = {"kind": "rigid"}
    model = from_dict(data, text="")
    h = model.solver.step
    f_mesh = 2000.0 / 60 * 28
    amp = []
    for k, step in enumerate((h, h / 2)):
        r = run_operating_point(model, duration=0.02, output=tmp_path / f"{k}.mcap", time_step=step, progress=False)
        amp.append(_mesh_line(r.output, f_mesh))
    print(
        f"{bearings}: mesh line amplitude h: {amp[0]:.4f} N, h/2: {amp[1]:.4f} N, "
        f"change {abs(amp[1] - amp[0]) / amp[1]:.2e}"
    )
    assert abs(amp[1] - amp[0]) < 0.01 * amp[1], amp


def test_free_spinning_undamped_gearbox_conserves_energy():
    data = tomllib.loads(MODEL.read_text())
    k_b = 5e8
    for b in data["bearings"]:
        b.update(type="linear", radial_stiffness=k_b, axial_stiffness=k_b, tilt_stiffness=0.0, damping_factor=0.0)
    # zero backlash: drive and back flank then form one linear spring F = k delta across delta = 0, so the
    # free mesh vibration (about delta = 0, no load) has no contact kinks, at which an implicit step is
    # not energy-exact (measured: +3 % of the vibration energy at each loss of contact with backlash)
    data["gear_pairs"][0].update(mesh_stiffness=3e8, damping_ratio=0.0, backlash=0.0)
    data["housing"] = {"kind": "rigid"}
    model = from_dict(data, text="")
    parts = derive(model)
    gb = build_gearbox(prepare(model, parts=parts), drive=False)
    me = gb.meshes["mesh"]
    mbs = gb.mbs

    def energy():
        bodies = list(gb.shafts.values())
        T = kinetic_energy(mbs, [s.body for s in bodies], [s.mass for s in bodies], [s.inertia for s in bodies])
        d, F, _ = me.evaluate(mbs, 0.0)
        # the sliced mesh is linear across delta = 0 in every slice: V = sum k_g delta_g^2 / 2
        # = (F delta + M tau) / 2 with the tilting moment M about the face centre and the relative tilt tau
        # (misalignment / face width); a moment that does not do the work of its slices breaks the balance
        states = [
            np.asarray(mbs.GetNodeOutput(g.node, var), float)[None]
            for g in (me.gear1, me.gear2)
            for var in (exu_ovt().Coordinates, exu_ovt().Coordinates_t)
        ]
        face, _ = me.face_series(np.array([0.0]), *states)
        b = me.slice_positions()[1].sum()
        assert me.n_slices > 1
        V = 0.5 * (F * d + face[0, 1] * face[0, 0] / b)
        for b in gb.bearings.values():
            L = gb.bearing_load(b.name)[:3]  # isotropic stiffness k_b: the energy L.L / 2 k_b in any axes
            V += 0.5 * float(L @ L) / k_b
        return T, V

    T0, V0 = energy()
    sim = Simulation(
        mbs, IntegratorSettings(step=model.solver.step, spectral_radius=1.0, progress=False), gb.sensors, NullSink()
    )
    E = []
    for _ in range(20):
        sim.run(0.0005)
        E.append(sum(energy()))
    sim.finalize()
    E = np.array(E)
    # the trapezoidal rule (generalized-alpha with rho = 1) conserves the energy of a linear system
    # exactly; the remaining nonlinearity is the Rxyz kinematics of the spinning shafts (tilts ~1e-5 rad)
    # and the Newton tolerance (relative 1e-8 of the residual). The exchanged (vibration) energy V0, the
    # initial mesh compression, is the scale: the drift must stay below 1e-4 V0 (measured 5e-6 V0).
    assert V0 > 0
    print(f"energy drift max {np.abs(E - (T0 + V0)).max() / V0:.2e} V0 (V0 = {V0:.3e} J, total {T0 + V0:.4f} J)")
    assert np.abs(E - (T0 + V0)).max() < 1e-4 * V0, (T0, V0, E - (T0 + V0))


def exu_ovt():
    import exudyn as exu

    return exu.OutputVariableType
