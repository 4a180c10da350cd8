"""Linearised gearbox with flexible shafts (frame 6 DOF + HCB coordinates per shaft) against Exudyn.

References
----------
* Exudyn 1.13.6 ``MainSystem.ComputeODE2Eigenvalues`` of the time-domain assembly
  (``mbs_gearbox.mbs.assembly.build_gearbox``: ``ObjectFFRFreducedOrder`` shafts on ``Rxyz`` frame nodes,
  gear bodies on rigid ``GenericJoint`` seat joints, linear bearings, constant mesh stiffness), linearised
  numerically by Exudyn with the joints and the speed drive projected out: an independent code path
  for the same laws (the linear model eliminates the joints analytically and uses its own marker map).
* Strain energy: in a shaft bending mode most of the strain energy sits in the shaft's elastic (HCB)
  coordinates, not in the bearings and meshes.
"""

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import eigh

from mbs_gearbox.frequency import gearbox_modes, linear_model, modal_table
from mbs_gearbox.model import from_dict, load

ROOT = Path(__file__).resolve().parents[1]
QUICKSTART = ROOT / "models" / "quickstart.toml"
TE = ROOT / "models" / "test_gearbox_te.toml"


def _linearisable_flexible_quickstart(formulation: str = "ffrf"):
    """Quick-start with steel flexible shafts, linear bearings and a constant mesh stiffness (the force
    laws are then linear about the start state, so Exudyn's numerical linearisation is the reference)."""
    d = tomllib.loads(QUICKSTART.read_text())
    for b in d["bearings"]:
        b.update(type="linear", radial_stiffness=2e8, axial_stiffness=5e7, tilt_stiffness=2e4, damping_factor=0.0)
    d["gear_pairs"][0]["mesh_stiffness"] = 4e8
    for s in d["shafts"]:
        s["flexible"] = True
        s["formulation"] = formulation
    return from_dict(d, path=str(QUICKSTART))


@pytest.mark.parametrize("rigid_housing, formulation", [(True, "ffrf"), (False, "ffrf"), (True, "linear")])
def test_flexible_shaft_frequencies_match_exudyn_eigenvalues(rigid_housing, formulation):
    """Both shaft formulations (FFRF body; fixed-frame superelement with the gears on the seat nodes)
    at zero speed, where they describe the same linear system."""
    from mbs_gearbox.mbs import build_gearbox
    from mbs_gearbox.mbs.drive import SpeedProfile
    from mbs_gearbox.parts import prepare

    model = _linearisable_flexible_quickstart(formulation)
    prepared = prepare(model)
    gb = build_gearbox(prepared, rigid_housing=rigid_housing, profile=SpeedProfile(0.0))
    ev, _ = gb.mbs.ComputeODE2Eigenvalues()
    f_exu = np.sort(np.sqrt(np.abs(ev))) / (2 * np.pi)
    lm = linear_model(model, rigid_housing=rigid_housing, prepared=prepared)
    f = np.sqrt(np.abs(eigh(lm.K, lm.M, eigvals_only=True))) / (2 * np.pi)
    # per shaft 6 frame DOF + 6 static modes per seat beyond the first (1 gear + 2 bearings) + its modes;
    # minus the input spin held by the drive (the gear bodies' 6 DOF each are taken by their joints, or
    # they share their seat node)
    n_shafts = sum(6 + 6 * 2 + s.modes for s in model.shafts) - 1
    n_interfaces = sum(b.in_housing for b in model.bearings) + len(model.housing.mounts)
    n_housing = 0 if rigid_housing else 6 + 6 * (n_interfaces - 1) + model.housing.modes
    assert f.size == f_exu.size == n_shafts + n_housing
    print(
        f"first coupled modes [Hz]: {np.round(f[:8], 1)}; max rel. difference of the first 20: "
        f"{np.max(np.abs(f[:20] / f_exu[:20] - 1)):.1e}"
    )
    # the issue asks for 0.5 %; both linearise the same laws, so they agree to Exudyn's numerical
    # differentiation error
    np.testing.assert_allclose(f[:20], f_exu[:20], rtol=5e-3)
    np.testing.assert_allclose(f, f_exu, rtol=5e-3)


def _strain_fractions(lm, phi):
    total = np.real(phi.conj() @ lm.K @ phi)
    out = {}
    for s in lm.model.shafts:
        q = lm.blocks[s.name][6:]  # elastic (HCB) coordinates of the shaft
        out[s.name] = float(np.real(phi[q].conj() @ lm.K[np.ix_(q, q)] @ phi[q]) / total)
    return out


def test_test_gearbox_shafts_on_rigid_frame_have_bending_modes():
    model = load(TE)
    assert all(s.flexible for s in model.shafts)
    lm = linear_model(model, rigid_housing=True)
    modes = gearbox_modes(lm, model.drive.speed_rpm * math.pi / 30, 12)
    fractions = [_strain_fractions(lm, modes.shapes[:, k]) for k in range(12)]
    bending = [k for k, fr in enumerate(fractions) if sum(fr.values()) > 0.5]
    print(
        "rigid frame [Hz] / shaft strain-energy share:",
        [(round(float(modes.frequency_hz[k]), 1), round(sum(fractions[k].values()), 2)) for k in range(12)],
    )
    # at least two of the first 12 modes are mostly shaft bending (strain energy in the shafts' HCB
    # coordinates), and the shafts carry all the kinetic energy on the rigid frame
    assert len(bending) >= 2
    np.testing.assert_allclose(modes.energy.sum(axis=1), 1.0, rtol=1e-12)


@pytest.mark.slow
def test_test_gearbox_modal_table_runs():
    # the housing reduction (60 modes) takes ~80 s without the on-disk cache
    r = modal_table(load(TE), n=10)
    text = r.describe()
    assert "shafts on rigid frame" in text and r.housing is not None
    assert len(r.shafts.frequency_hz) == len(r.coupled.frequency_hz) == 10
    # a softer support can only lower the lowest frequency (Rayleigh quotient)
    assert r.coupled.frequency_hz[0] <= r.shafts.frequency_hz[0] * (1 + 1e-9)
