"""Steady-state harmonic response (mbs_gearbox.frequency.harmonic) against closed forms.

References
----------
* Synchronous imbalance response of a rigid rotor on isotropic flexible supports (bounce and conical
  whirl, gyroscopic stiffening of the forward conical mode by ``J_d - J_p``): M. I. Friswell et al.,
  *Dynamics of Rotating Machines*, Cambridge University Press 2010, ch. 3 (rigid rotor on flexible
  supports, response to out-of-balance forces).
* Single-degree-of-freedom gear-pair dynamics under transmission-error excitation (one gear held,
  the other a torsional oscillator on the mesh spring): dynamic mesh force
  ``F = (k + i w c) m w^2 Delta / (k + i w c - m w^2)``, ``m = J / r_b^2``; e.g. A. Kahraman,
  R. Singh, "Non-linear dynamics of a spur gear pair", J. Sound Vib. 142 (1990) 49-75, the SDOF model
  of sect. 2 without backlash (linear).
* ERP of a baffled/unbaffled rigid piston with radiation efficiency 1 and peak velocity ``v``:
  ``P = 1/2 rho c S v^2`` (seed paper 001, eq. 5; seed paper 000, eqs. 21-22).
"""

import math
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox import gears
from mbs_gearbox.analysis.surface import C_AIR, RHO_AIR, erp
from mbs_gearbox.frequency import harmonic_sweep, linear_model
from mbs_gearbox.frequency.harmonic import HarmonicResult, face_velocity, fourier_coefficients
from mbs_gearbox.model import from_dict, load

sys.path.insert(0, str(Path(__file__).parent))
from test_frequency_modes import cylinder, rotor_model  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
QUICKSTART = ROOT / "models" / "quickstart.toml"


def test_imbalance_response_of_rigid_rotor():
    k, kz, a, beta = 2e7, 5e7, 0.12, 3e-5
    U, a_u = 2e-4, 0.1  # 0.2 kg mm at 100 mm from the centre
    model = rotor_model(k=k, kz=kz, a=a, beta=beta, imbalance=(U, a_u))
    m, Jd, Jp = cylinder()
    rpm = np.linspace(500, 60000, 120)
    r = harmonic_sweep(model, rpm)
    assert r.lines == ["imbalance_rotor"]
    W = rpm * math.pi / 30
    kc = k * (1 + 1j * W * beta)
    X = U * W**2 / (2 * kc - m * W**2)
    Th = U * W**2 * a_u / (2 * kc * a * a - (Jd - Jp) * W**2)
    for name, aj in (("left", -a), ("right", a)):
        expected = np.abs(kc * (X + aj * Th))
        f = r.bearing_force[name][0]
        # exact for this model (rigid body, linear springs): 1e-9 relative
        np.testing.assert_allclose(f[:, 0], expected, rtol=1e-9)
        np.testing.assert_allclose(f[:, 1], expected, rtol=1e-9)  # circular whirl
        np.testing.assert_allclose(f[:, 2], 0.0, atol=1e-9 * expected.max())


def _torsional_gear_model():
    d = tomllib.loads(QUICKSTART.read_text())
    d["housing"]["kind"] = "rigid"
    for b in d["bearings"]:
        b.update(type="linear", radial_stiffness=1e14, axial_stiffness=1e14, tilt_stiffness=1e12)
    d["gear_pairs"][0].update(mesh_stiffness=4e8, transmission_error={"sine": [1e-6], "mode": "replace"})
    d["excitations"] = {"eccentricity": [{"gear": "wheel", "amplitude": 5e-6, "phase_deg": 30.0}]}
    return from_dict(d, path=str(QUICKSTART))


def test_transmission_error_response_single_dof():
    model = _torsional_gear_model()
    lm = linear_model(model)
    pp = lm.parts.pairs[0]
    J1, J2 = lm.parts.mass["input"].polar, lm.parts.mass["output"].polar
    k, zeta = 4e8, model.gear_pairs[0].damping_ratio
    c = 2 * zeta * math.sqrt(k * gears.equivalent_mass(J1, J2, pp.r_b_driving, pp.r_b_driven))
    m = J2 / pp.r_b_driven**2  # input spin held by the drive
    fn = math.sqrt(k / m) / (2 * math.pi)
    rpm = np.linspace(0.3, 2.0, 80) * fn * 60 / pp.z_driving
    r = harmonic_sweep(model, rpm, harmonics=1, lm=lm)
    assert r.lines == ["mesh.h1", "ecc_wheel"]

    def force(w, te):
        return np.abs((k + 1j * w * c) * m * w**2 * te / (k + 1j * w * c - m * w**2))

    # the (near-rigid, 1e14 N/m) bearings leave the torsional mode coupled to the translations and
    # tilts by ~ k / k_bearing ~ 4e-6, amplified ~1/zeta near resonance: 1e-4 tolerance
    w = 2 * math.pi * pp.z_driving * rpm / 60
    np.testing.assert_allclose(r.mesh_force["mesh"][0], force(w, 1e-6), rtol=1e-4)
    np.testing.assert_allclose(r.frequency_hz[0], w / (2 * math.pi), rtol=1e-12)
    # the wheel's eccentricity: a TE of amplitude e at the wheel's shaft order z1 / z2
    w = 2 * math.pi * rpm / 60 * pp.z_driving / pp.z_driven
    np.testing.assert_allclose(r.mesh_force["mesh"][1], force(w, 5e-6), rtol=1e-4)


def test_erp_of_uniformly_vibrating_top_wall():
    model = load(QUICKSTART)
    lm = linear_model(model)
    X, w = 1e-7, 2 * math.pi * 800.0  # housing translating along y (top normal)
    x = np.zeros(lm.n)
    x[lm.labels.index("housing.frame.uy")] = X
    v = face_velocity(lm, x, np.array(w))
    n, A = lm.surface.arrays["normals"], lm.surface.areas
    cen = lm.surface.arrays["nodes"][lm.surface.arrays["faces"]].mean(axis=1)
    box = model.housing.box
    top = (n[:, 1] > 0.999) & np.isclose(cen[:, 1], box.origin[1] + box.size[1], atol=1e-9)
    # the top wall is one flat face of the box: area Lx Lz, velocity w X on every element
    assert A[top].sum() == pytest.approx(box.size[0] * box.size[2], rel=1e-9)
    np.testing.assert_allclose(np.abs(v[top]), w * X, rtol=1e-9)
    p_top = erp(v[top], A[top])
    assert p_top == pytest.approx(0.5 * RHO_AIR * C_AIR * (w * X) ** 2 * box.size[0] * box.size[2], rel=1e-9)
    # upper effective estimate (paper 000, eq. 19): ERP of sqrt(sum |v_k|^2) = sum of the lines' ERPs
    v2 = 0.3 * np.abs(v)
    up = HarmonicResult.upper(np.array([np.abs(v), v2]))
    assert erp(up, A) == pytest.approx(erp(np.abs(v), A) + erp(v2, A), rel=1e-12)


def test_fourier_coefficients_of_ste_shape():
    p = np.arange(48) / 48
    C, S = fourier_coefficients(3e-6 + 1e-6 * np.cos(2 * np.pi * p) - 4e-7 * np.sin(6 * np.pi * p + 0.3), 3)
    np.testing.assert_allclose(C, [1e-6, 0, -4e-7 * math.sin(0.3)], atol=1e-18)
    np.testing.assert_allclose(S, [0, 0, -4e-7 * math.cos(0.3)], atol=1e-18)


def test_sweep_writes_mcap_and_plots(tmp_path):
    from mbs_gearbox.record.reader import read_mcap

    model = load(QUICKSTART)
    rpm = np.linspace(500, 4000, 30)
    r = harmonic_sweep(model, rpm, output=tmp_path / "h.mcap", plot_dir=tmp_path)
    g = read_mcap(tmp_path / "h.mcap")
    b = g["/harmonic/bearing/in_front/force_amplitude"]
    np.testing.assert_allclose(b.time, rpm)  # the speed is the log-time axis
    np.testing.assert_allclose(b.channel("mesh.h1.Fx"), r.bearing_force["in_front"][0, :, 0])
    np.testing.assert_allclose(g["/harmonic/erp"].channel("upper"), r.erp_upper)
    assert (tmp_path / "harmonic_erp.png").stat().st_size > 0
    assert (tmp_path / "harmonic_bearing_forces.png").stat().st_size > 0
    with pytest.raises(ValueError, match="speeds_rpm"):
        harmonic_sweep(model, [0.0, 100.0])


def test_each_excitation_has_its_own_line_and_the_total_adds_them_coherently():
    """Two equal harmonic forces at the same order (same station, direction and phase) stay two lines with the
    same ERP, and the total is the ERP of the doubled force, 4 x one line, as superposition says (lines merged
    into one would leave one line; lines added as incoherent would give 2 x); a third force in antiphase cancels
    them to zero in the total."""
    d = tomllib.loads(QUICKSTART.read_text())
    force = {
        "shaft": "input",
        "axial_position": 0.06,
        "direction": [0.0, 1.0, 0.0],
        "orders": [1.0],
        "amplitudes": [5.0],
    }
    d["excitations"] = {"harmonic_force": [{"name": "a", **force}, {"name": "b", **force}]}
    rpm = np.array([1500.0, 3000.0])
    r = harmonic_sweep(from_dict(d, str(QUICKSTART)), rpm)
    assert r.lines[-2:] == ["a@1", "b@1"] and not any("+" in n for n in r.lines)
    other = r.erp[:-2].sum(axis=0)  # the mesh lines, at other frequencies: added as powers
    np.testing.assert_allclose(r.erp[-2], r.erp[-1], rtol=1e-12)
    np.testing.assert_allclose(r.erp_upper - other, 4 * r.erp[-1], rtol=1e-9)
    d["excitations"]["harmonic_force"].append({"name": "c", **force, "amplitudes": [10.0], "phases_deg": [180.0]})
    r = harmonic_sweep(from_dict(d, str(QUICKSTART)), rpm)
    assert np.all(np.abs(r.erp_upper - r.erp[:-3].sum(axis=0)) < 1e-9 * r.erp[-1])
