"""Mode types, whirl, energy shares, selection and crossings of the coupled modes (frequency/modes.py), and the
modes a result records.

References
----------
* Rigid rotor on two equal isotropic linear bearings at +-a from its centre (Friswell et al., *Dynamics of
  Rotating Machines*, 2010, ch. 3): bounce ``w^2 = 2k/m`` (two, x and y), axial ``w^2 = 2 k_z / m``, conical
  ``J_d w^2 -+ J_p Omega w - 2 k a^2 = 0``: the root with ``+J_p Omega`` (frequency rising with speed) whirls
  forward, the other backward. By symmetry each bearing holds half of every mode's strain energy.
* Energy conservation: the strain energies of the parts of ``K`` add up to ``phi^H K phi``.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from test_frequency_modes import QUICKSTART, cylinder, rotor_model

from mbs_gearbox.frequency import gearbox_modes, linear_model, modal_table
from mbs_gearbox.frequency.modes import mesh_crossings, modes_record, stiffness_parts
from mbs_gearbox.model import load
from mbs_gearbox.parts import prepare
from mbs_gearbox.record import RecordedModes


def _rotor(rpm: float):
    k, kz, a = 2e7, 5e7, 0.12
    m, Jd, Jp = cylinder()
    W = rpm * math.pi / 30
    lm = linear_model(rotor_model(k=k, kz=kz, a=a))
    root = math.sqrt((Jp * W) ** 2 + 8 * Jd * k * a * a)
    closed = {
        "bounce": math.sqrt(2 * k / m) / (2 * math.pi),
        "axial": math.sqrt(2 * kz / m) / (2 * math.pi),
        "forward": (Jp * W + root) / (2 * Jd) / (2 * math.pi),
        "backward": (-Jp * W + root) / (2 * Jd) / (2 * math.pi),
    }
    return lm, gearbox_modes(lm, W), closed


def _mode(modes, f):
    i = int(np.argmin(np.abs(modes.frequency_hz - f)))
    assert modes.frequency_hz[i] == pytest.approx(f, rel=1e-9)
    return i


def test_rigid_rotor_types_whirl_and_strain_shares():
    """A wrong axis convention (spin axis taken as lateral), a whirl sign error (the orbit sense of
    ``u x conj(u)`` or the spin direction) or a bearing's stiffness counted twice fails here."""
    lm, modes, closed = _rotor(30000.0)
    fwd, bwd, ax = (_mode(modes, closed[k]) for k in ("forward", "backward", "axial"))
    assert modes.types[ax] == "axial"
    assert modes.types[fwd] == modes.types[bwd] == "lateral"
    assert modes.whirl[fwd] == "forward" and modes.whirl[bwd] == "backward"
    assert modes.whirl[ax] == ""
    parts = list(modes.strain_parts)
    left, right = parts.index("bearing left"), parts.index("bearing right")
    for i in (fwd, bwd, ax):
        assert modes.strain[i, left] == pytest.approx(0.5, abs=1e-9)
        assert modes.strain[i, right] == pytest.approx(0.5, abs=1e-9)
    np.testing.assert_allclose(modes.strain.sum(axis=1), 1.0, rtol=1e-12)
    np.testing.assert_allclose(modes.energy[:, 0], 1.0, rtol=1e-12)  # the rotor holds all kinetic energy


def test_no_whirl_sense_at_rest():
    """At zero speed there is no gyroscopic coupling and no direction of spin: no mode is called forward or
    backward."""
    _, modes, _ = _rotor(0.0)
    assert set(modes.whirl) == {""}


def test_stiffness_parts_add_up_and_a_mesh_mode_exists():
    """The parts of K add up to K (nothing missed, nothing counted twice). In the quick start (rigid housing)
    the mesh (4.2e8 N/m) is about three times stiffer than any bearing: the gear-mesh mode, the two shafts
    moving against each other along the line of action, is the highest mode and stores most of its strain
    energy in the mesh; a mesh part without its stiffness or with the wrong line of action would not."""
    lm = linear_model(load(QUICKSTART), rigid_housing=True)
    np.testing.assert_allclose(sum(stiffness_parts(lm).values()), lm.K, rtol=0, atol=1e-6 * np.abs(lm.K).max())
    modes = gearbox_modes(lm, 2000 * math.pi / 30)
    np.testing.assert_allclose(modes.strain.sum(axis=1), 1.0, rtol=1e-9)
    assert "torsional" in modes.types  # the output shaft's spin, held by the mesh alone
    mesh = list(modes.strain_parts).index("mesh mesh")
    top = int(np.argmax(modes.strain[:, mesh]))
    assert modes.strain[top, mesh] > 0.5 and top == len(modes.frequency_hz) - 1


def test_couplings_on_flexible_shafts_count_as_driveline_not_as_shaft_strain():
    """The test gearbox with TE excitation (seed 002, ``models/test_gearbox_te.toml``): flexible drive and driven
    shafts, each on a 2700 N m/rad coupling to its motor or load machine. Independent of how the parts of ``K`` are
    split: a shaft's strain energy is that of its own reduced stiffness on its coordinates, and the couplings' is
    ``k |phi_rotor - phi_spin|^2`` from the model file's stiffness. The gear pair's torsional mode on the couplings
    (~104 Hz) stores ~98 % of its strain energy in them. Putting a coupling's diagonal term at a flexible shaft's
    spin coordinate into that shaft's part (as the remainder of a block does) gave 74 % to the drive shaft and 5 %
    to the driveline there, and fails both checks."""
    from mbs_gearbox.flex.checks import reduced_system

    model = load(QUICKSTART.parent / "test_gearbox_te.toml")
    lm = linear_model(model, rigid_housing=True)
    modes = gearbox_modes(lm, model.drive.speed_rpm * math.pi / 30, n=8)
    phi, parts = modes.shapes, list(modes.strain_parts)
    K, _ = lm.at_speed(model.drive.speed_rpm)
    total = np.real(np.einsum("ik,ij,jk->k", phi.conj(), K, phi))
    for s, body in lm.shaft_bodies.items():
        i = lm.blocks[s]
        own = np.real(np.einsum("ik,ij,jk->k", phi[i].conj(), reduced_system(body)[1], phi[i])) / total
        np.testing.assert_allclose(modes.strain[:, parts.index(f"shaft {s}")], own, rtol=0, atol=1e-9)
    at = {lab: k for k, lab in enumerate(lm.labels)}
    d = phi[at["motor.phz"]] - phi[at["drive.phz"]]
    b = phi[at["driven.phz"]] - phi[at["load_machine.phz"]]
    kd, kl = model.drive.coupling_stiffness, model.load.coupling_stiffness
    coupling = (kd * np.abs(d) ** 2 + kl * np.abs(b) ** 2) / total
    gear_pair = int(np.argmin(np.abs(modes.frequency_hz - 104.0)))
    assert modes.types[gear_pair] == "torsional" and coupling[gear_pair] > 0.95
    # the rest of the driveline part is the speed loops' angle gains, which act on the rotors, not on the gears
    assert modes.strain[gear_pair, parts.index("driveline")] == pytest.approx(coupling[gear_pair], abs=5e-3)
    assert np.all(modes.strain > -1e-9)


def test_count_and_fmax_select_the_lowest_modes():
    """fmax between the closed-form conical and axial frequencies keeps exactly the modes below it; count
    keeps the lowest."""
    k, kz, a = 2e7, 5e7, 0.12
    model = rotor_model(k=k, kz=kz, a=a)
    _, _, closed = _rotor(model.drive.speed_rpm)
    f_all = sorted([closed["bounce"], closed["bounce"], closed["axial"], closed["forward"], closed["backward"]])
    fmax = 0.5 * (f_all[2] + f_all[3])
    r = modal_table(model, n=None, fmax=fmax)
    np.testing.assert_allclose(r.coupled.frequency_hz, f_all[:3], rtol=1e-9)
    assert len(modal_table(model, n=2).coupled.frequency_hz) == 2
    with pytest.raises(ValueError, match="fmax"):
        modal_table(model, fmax=-1.0)


def test_crossings_with_the_mesh_harmonics():
    """Mode f meets harmonic h of a mesh of order z at rpm = 60 f / (h z), and only inside the range."""
    lm = linear_model(load(QUICKSTART), rigid_housing=True)
    order = lm.meshes["mesh"].order
    assert order == pytest.approx(28.0)  # 28 pinion teeth on the input shaft
    # 933.33 Hz: 1x at 2000 rpm, 2x at 1000 rpm less a hair (outside); 2500 Hz: 1x at 5357 rpm (outside), 2x inside
    got = mesh_crossings(lm, np.array([933.3333333, 2500.0]), (1000.0, 3000.0), harmonics=2)
    assert [(c.mode, c.harmonic, round(c.rpm, 3)) for c in got] == [(0, 1, 2000.0), (1, 2, round(60 * 2500 / 56, 3))]


def test_modes_record_of_a_run_and_without_static_state():
    """What a run records: the modes at its speed up to the solver's maximum frequency, in the documented
    JSON; a run-up records several speeds; a gearbox that cannot be linearised records why."""
    model = load(QUICKSTART)
    prepared = prepare(model)
    name, rec = modes_record(prepared, {"kind": "operating_point", "speed_rpm": 2000.0}, rigid_housing=True)
    assert name == "modes" and set(json.loads(rec["json"])) >= {"speeds_rpm", "fmax_hz", "modes"}
    m = RecordedModes.from_record(rec)
    assert m.speeds_rpm == (2000.0,) and m.fmax_hz == model.solver.max_frequency
    f = np.array(m.frequency_hz[0])
    assert f.size > 0 and np.all(f <= m.fmax_hz) and np.all(np.diff(f) >= 0)
    ref = modal_table(model, n=None, fmax=m.fmax_hz, torque=None)
    # the rigid-housing system of the modal table at the same speed
    np.testing.assert_allclose(f, ref.shafts.frequency_hz, rtol=1e-9)
    _, rec = modes_record(prepared, {"kind": "runup", "from_rpm": 1000.0, "to_rpm": 3000.0}, rigid_housing=True)
    assert len(RecordedModes.from_record(rec).speeds_rpm) == 9
    from dataclasses import replace

    _, rec = modes_record(replace(prepared, statics=None), {"kind": "operating_point", "speed_rpm": 2000.0}, True)
    m = RecordedModes.from_record(rec)
    assert m.frequency_hz == () and "no static state" in m.note


def test_harmonic_sweep_records_modes_and_writes_csv(tmp_path):
    """A harmonic sweep records the coupled modes at its speeds (here both) in its MCAP, and its CSV has one
    row per speed with the labelled lines (``mesh 1x``, not ``mesh.h1``)."""
    import csv

    from mbs_gearbox.frequency import harmonic_sweep
    from mbs_gearbox.record import Run

    model = load(QUICKSTART)
    r = harmonic_sweep(model, [1000.0, 2000.0], rigid_housing=True, output=tmp_path / "h.mcap")
    m = Run(tmp_path / "h.mcap").modes
    assert m.speeds_rpm == (1000.0, 2000.0)
    ref = modal_table(model, speed_rpm=2000.0, n=None, fmax=model.solver.max_frequency)
    np.testing.assert_allclose(m.frequency_hz[1], ref.shafts.frequency_hz, rtol=1e-9)
    rows = list(csv.reader(open(r.write_csv(tmp_path / "h.csv"))))
    assert len(rows) == 3 and rows[0][0] == "speed [rpm]"
    assert any(h.startswith("mesh 1x: ") for h in rows[0]) and not any(".h1" in h for h in rows[0])
    assert float(rows[2][0]) == 2000.0
