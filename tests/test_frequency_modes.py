"""Coupled modes of the linearised gearbox (mbs_gearbox.frequency) against closed forms and Exudyn.

References
----------
* Rigid rotor on isotropic flexible supports with gyroscopic effects: M. I. Friswell, J. E. T. Penny,
  S. D. Garvey, A. W. Lees, *Dynamics of Rotating Machines*, Cambridge University Press 2010, ch. 3
  (rigid rotor on flexible bearings): bounce ``w^2 = 2k/m``, conical
  ``J_d w^2 -+ J_p Omega w - 2 k a^2 = 0`` (forward / backward whirl), axial ``w^2 = 2 k_z / m``.
* Exudyn 1.13.6 ``MainSystem.ComputeODE2Eigenvalues`` of the time-domain assembly
  (``mbs_gearbox.mbs.assembly.build_gearbox``) with linear bearings and a constant mesh stiffness:
  the same system linearised numerically by an independent code path (C++ Jacobians, constraint
  projection of the speed drive, the FFRF housing object and its markers).
"""

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import eigh

from mbs_gearbox.frequency import campbell_diagram, complex_modes, gearbox_modes, linear_model, modal_table
from mbs_gearbox.model import from_dict, load

ROOT = Path(__file__).resolve().parents[1]
QUICKSTART = ROOT / "models" / "quickstart.toml"
RHO_STEEL = 7850.0  # the loader's default "steel"


def rotor_model(k=2e7, kz=5e7, length=0.3, d=0.05, a=0.12, beta=0.0, imbalance=None):
    """A uniform rigid steel cylinder (one shaft, no gears) on two linear bearings at +-a from its
    centre; the drive holds its spin."""
    data = {
        "meta": {"name": "rotor"},
        "shafts": [
            {
                "name": "rotor",
                "position": [0.0, 0.0, 0.0],
                "direction": [0.0, 0.0, 1.0],
                "segments": [{"length": length, "diameter": d}],
            }
        ],
        "bearings": [
            {
                "name": n,
                "shaft": "rotor",
                "axial_position": length / 2 + s * a,
                "type": "linear",
                "radial_stiffness": k,
                "axial_stiffness": kz,
                "tilt_stiffness": 0.0,
                "damping_factor": beta,
                "bore": d,
                "outer_diameter": 2 * d,
                "width": 0.02,
            }
            for n, s in (("left", -1), ("right", 1))
        ],
        "drive": {"shaft": "rotor", "speed_rpm": 1000.0},
        "load": {"shaft": "rotor", "torque": 0.0},
    }
    if imbalance is not None:
        data["excitations"] = {
            "imbalance": [{"shaft": "rotor", "axial_position": length / 2 + imbalance[1], "mass_radius": imbalance[0]}]
        }
    return from_dict(data)


def cylinder(length=0.3, d=0.05):
    m = RHO_STEEL * math.pi * d**2 / 4 * length
    return m, m * (3 * (d / 2) ** 2 + length**2) / 12, m * (d / 2) ** 2 / 2


@pytest.mark.parametrize("rpm", [0.0, 6000.0, 30000.0])
def test_rigid_rotor_whirl_frequencies(rpm):
    k, kz, a = 2e7, 5e7, 0.12
    m, Jd, Jp = cylinder()
    W = rpm * math.pi / 30
    lm = linear_model(rotor_model(k=k, kz=kz, a=a))
    modes = gearbox_modes(lm, W)
    bounce = math.sqrt(2 * k / m)
    axial = math.sqrt(2 * kz / m)
    root = math.sqrt((Jp * W) ** 2 + 8 * Jd * k * a * a)
    forward, backward = (Jp * W + root) / (2 * Jd), (-Jp * W + root) / (2 * Jd)
    expected = np.sort([bounce, bounce, axial, forward, backward]) / (2 * math.pi)
    # 5 DOF (spin held by the drive); closed form is exact for this model: 1e-9 relative
    assert modes.frequency_hz.size == 5
    np.testing.assert_allclose(modes.frequency_hz, expected, rtol=1e-9)
    np.testing.assert_allclose(modes.damping_ratio, 0.0, atol=1e-9)
    assert np.all(modes.energy[:, 0] == pytest.approx(1.0))


def test_complex_modes_damping_ratio_single_dof():
    # m x'' + c x' + k x = 0: lambda = -zeta w +- i w sqrt(1 - zeta^2), |lambda| = w
    m, k, zeta = 2.0, 8e4, 0.07
    w = math.sqrt(k / m)
    md = complex_modes(np.array([[m]]), np.array([[2 * zeta * w * m]]), np.array([[k]]))
    assert md.frequency_hz[0] == pytest.approx(w / (2 * math.pi), rel=1e-12)
    assert md.damping_ratio[0] == pytest.approx(zeta, rel=1e-12)


def _linearisable_quickstart():
    """Quick-start model with linear bearings and a constant mesh stiffness: the time-domain force laws
    are then exactly linear about the start state, so Exudyn's numerical linearisation is the reference."""
    d = tomllib.loads(QUICKSTART.read_text())
    for b in d["bearings"]:
        b.update(type="linear", radial_stiffness=2e8, axial_stiffness=5e7, tilt_stiffness=2e4, damping_factor=0.0)
    d["gear_pairs"][0]["mesh_stiffness"] = 4e8
    return from_dict(d, path=str(QUICKSTART))


@pytest.mark.parametrize("rigid_housing", [True, False])
def test_coupled_frequencies_match_exudyn_eigenvalues(rigid_housing):
    from mbs_gearbox.mbs import build_gearbox
    from mbs_gearbox.mbs.drive import SpeedProfile
    from mbs_gearbox.parts import prepare

    model = _linearisable_quickstart()
    prepared = prepare(model)
    gb = build_gearbox(prepared, rigid_housing=rigid_housing, profile=SpeedProfile(0.0))
    ev, _ = gb.mbs.ComputeODE2Eigenvalues()
    f_exu = np.sort(np.sqrt(np.abs(ev))) / (2 * np.pi)
    lm = linear_model(model, rigid_housing=rigid_housing, prepared=prepared)
    f = np.sqrt(np.abs(eigh(lm.K, lm.M, eigvals_only=True))) / (2 * np.pi)
    # 2 rigid shafts x 6 DOF minus the input spin held by the drive; the housing adds its 6 frame
    # DOF, 6 static modes per interface beyond the first (4 bores + 4 feet) and its normal modes
    n_interfaces = sum(b.in_housing for b in model.bearings) + len(model.housing.mounts)
    n_housing = 6 + 6 * (n_interfaces - 1) + model.housing.modes
    assert f.size == f_exu.size == (11 if rigid_housing else 11 + n_housing)
    # the issue asks for 0.5 %; both are linearisations of the same laws (Exudyn's numerically), so
    # they agree to the differentiation error (measured 2e-7)
    np.testing.assert_allclose(f, f_exu, rtol=5e-3)
    np.testing.assert_allclose(f[:10], f_exu[:10], rtol=1e-5)


def test_modal_table_layout_and_energy():
    r = modal_table(load(QUICKSTART), n=6)
    d = r.as_dict()
    assert len(d["shafts_rigid_frame"]["frequency_hz"]) == 6
    assert d["housing_mounted"] is not None and len(d["whole_gearbox"]["frequency_hz"]) == 6
    e = np.array(list(d["whole_gearbox"]["energy_fraction"].values()))
    np.testing.assert_allclose(e.sum(axis=0), 1.0, rtol=1e-12)  # fractions of one mode's energy
    # a softer support can only lower the lowest frequency (Rayleigh quotient, coupled <= rigid frame)
    assert d["whole_gearbox"]["frequency_hz"][0] <= d["shafts_rigid_frame"]["frequency_hz"][0]
    assert "whole gearbox" in r.describe()


def test_campbell_critical_speeds_of_rigid_rotor():
    # synchronous (order 1) critical speeds: bounce sqrt(2k/m) (x and y), backward conical
    # sqrt(2ka^2/(Jd+Jp)), forward conical sqrt(2ka^2/(Jd-Jp)) (gyroscopic stiffening), axial
    # sqrt(2kz/m): Friswell et al. 2010, ch. 3
    k, kz, a = 2e7, 5e7, 0.12
    m, Jd, Jp = cylinder()
    lm = linear_model(rotor_model(k=k, kz=kz, a=a))
    c = campbell_diagram(lm, np.linspace(100.0, 50000.0, 500), n=5)
    assert c.orders.tolist() == [1.0]
    found = sorted(w for order, mode, w, f in c.crossings)
    bounce = math.sqrt(2 * k / m)
    expected = sorted(
        [
            bounce,
            bounce,
            math.sqrt(2 * k * a * a / (Jd + Jp)),
            math.sqrt(2 * k * a * a / (Jd - Jp)),
            math.sqrt(2 * kz / m),
        ]
    )
    # crossings are linear interpolations on a 100 rpm grid of smooth curves: 0.1 %
    np.testing.assert_allclose(found, expected, rtol=1e-3)
