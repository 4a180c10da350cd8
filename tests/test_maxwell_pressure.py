"""Maxwell pressure on a stator region of the housing (``excitations.maxwell_pressure``) and heavy parts
carried by a box housing (``housing.masses``).

References (independent of the code under test)
-----------------------------------------------
* The resultant of a uniform pressure ``P`` on a plane face of area ``A`` with outward normal ``n`` is
  ``-P A n``; on a closed prism's lateral surface it is zero (divergence theorem: ``oint n dA = 0``).
* Quasi-static equilibrium: far below the first mode, the forces the mounts put on the ground add up to the
  external load on the housing (the shafts and bearings are internal; the drive and the load act as torques).
* Conservation of mass: a part of mass ``m`` added to the housing raises its total mass by ``m``.
"""

import copy
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.frequency import linear_model
from mbs_gearbox.frequency.harmonic import excitation_lines, solve_lines
from mbs_gearbox.model import ModelError, from_dict
from mbs_gearbox.parts import prepare
from mbs_gearbox.parts.housing import housing_part, pressure_load

ROOT = Path(__file__).resolve().parents[1]
QUICKSTART = ROOT / "models" / "quickstart.toml"
# quickstart's box: x -0.065..0.160, y -0.065..0.065, z 0..0.120; shafts along z; the feet grow from the -y side
# and the +-x walls, so the +y wall is a plain rectangle
Y_WALL = 0.065
X0, X1 = -0.065, 0.160
LX, LZ = X1 - X0, 0.120
WALL = {"region_min": [-1, Y_WALL - 1e-6, -1], "region_max": [1, Y_WALL + 1e-6, 1]}


def _model(pressure: dict | None = None, masses: list | None = None, **housing):
    d = copy.deepcopy(tomllib.loads(QUICKSTART.read_text()))
    if pressure is not None:
        mp = {"name": "em", "shaft": "input", "orders": [1.0], "pressures": [100.0]}
        mp.update(pressure)
        d.setdefault("excitations", {})["maxwell_pressure"] = [mp]
    if masses is not None:
        d["housing"]["masses"] = masses
    d["housing"].update(housing)
    return from_dict(d, str(QUICKSTART))


def _issues(**kw) -> str:
    with pytest.raises(ModelError) as e:
        _model(**kw)
    return str(e.value)


def test_bad_keys_are_named_with_their_range():
    """A swapped region, a missing pressure, a reference direction along the axis and masses on a non-box
    housing each name the key (a loader that accepted them would fail later without saying where)."""
    msg = _issues(pressure={"region_min": [0, 0, 0], "region_max": [0.1, -0.1, 0.1]})
    assert "excitations.maxwell_pressure[0].region_max" in msg and "must be > region_min" in msg
    msg = _issues(pressure={"region_min": [0, 0, 0], "region_max": [1, 1, 1], "pressures": [1.0, 2.0]})
    assert "excitations.maxwell_pressure[0].pressures" in msg and "one pressure per order" in msg
    msg = _issues(pressure={"region_min": [0, 0, 0], "region_max": [1, 1, 1], "reference_direction": [0, 0, 2]})
    assert "excitations.maxwell_pressure[0].reference_direction" in msg and "parallel" in msg
    msg = _issues(pressure={"region_min": [0, 0, 0], "region_max": [1, 1, 1], "pressures": [-5.0]})
    assert "excitations.maxwell_pressure[0].pressures" in msg
    msg = _issues(masses=[{"name": "s", "region_min": [0, 0, 0], "region_max": [1, 1, 1], "mass": 1.0}], kind="rigid")
    assert "housing.masses" in msg and "kind = 'box'" in msg


def _load(model):
    prepared = prepare(model)
    part = housing_part(model, prepared.frame)
    return part, prepared.frame


def test_resultant_of_a_uniform_pressure_is_pressure_times_area():
    """Uniform pressure on the +y wall: the resultant is ``-P Lx Lz y`` (a wrong face area, the outward instead
    of the inward normal, faces lost or counted twice would change it); on all four lateral walls it vanishes
    (a pattern that loads one side more than the opposite one, or end walls counted as radial, would not)."""
    one = _model(pressure=WALL)
    part, frame = _load(one)
    g = pressure_load(part, frame, one, one.excitations.maxwell_pressure[0])
    resultant = frame.to_gearbox(g[:3])  # per 1 Pa
    np.testing.assert_allclose(resultant, [0.0, -LX * LZ, 0.0], atol=1e-9)
    ring = _model(pressure={"region_min": [-1, -1, -1], "region_max": [1, 1, 1]})
    g = pressure_load(part, frame, ring, ring.excitations.maxwell_pressure[0])
    assert np.linalg.norm(g[:3]) < 1e-9 * LX * LZ


def test_two_pole_pattern_weights_the_walls_by_cos_2_theta():
    """Pattern ``cos 2 theta`` from +x about the input shaft's axis (z at x = y = 0): a face of the +y wall at
    ``x`` has ``cos 2 theta = (x^2 - Y^2) / (x^2 + Y^2)``, so the wall's resultant is ``-mean(cos 2 theta) P Lx Lz
    y`` (a pattern measured from the wrong direction, of order 1 or taken at the nodes instead of the face
    centroids' angle would not match to 2 %)."""
    m = _model(pressure={**WALL, "circumferential_order": 2, "reference_direction": [1.0, 0.0, 0.0]})
    part, frame = _load(m)
    g = pressure_load(part, frame, m, m.excitations.maxwell_pressure[0])
    xs = np.linspace(X0, X1, 20001)
    mean_w = np.mean((xs**2 - Y_WALL**2) / (xs**2 + Y_WALL**2))
    np.testing.assert_allclose(frame.to_gearbox(g[:3])[1], -mean_w * LX * LZ, rtol=0.02)


def test_low_frequency_response_is_carried_by_the_mounts():
    """Order 1 at 30 rpm (0.5 Hz, far below the first mode): the mount forces of the harmonic line add up to
    the pressure's resultant ``P Lx Lz`` (a load put on the wrong housing coordinates, the rigid-frame part left
    out or a factor lost in the line would break the balance)."""
    m = _model(pressure=WALL)
    lm = linear_model(m)
    lines = [ln for ln in excitation_lines(lm) if ln.name == "em@1"]
    assert len(lines) == 1
    W = np.array([30.0 * math.pi / 30])
    x = solve_lines(lm, lines, W)[0][0]
    total = sum((mt.k + 1j * W[0] * mt.c) * (mt.H @ x) for mt in lm.mounts.values())
    # P sin(theta) = Re(-i P e^{i W t}): the applied load amplitude is -i P (resultant per Pa)
    part = housing_part(m, lm.frame)
    expected = -1j * 100.0 * pressure_load(part, lm.frame, m, m.excitations.maxwell_pressure[0])[:3]
    np.testing.assert_allclose(total, expected, rtol=1e-3, atol=1e-6 * np.abs(expected).max())


def test_housing_mass_adds_its_mass_to_the_reduced_housing():
    """A 2 kg part on the nodes of the +y wall raises the reduced housing's total mass by 2 kg (mass
    conservation: a mass spread with the wrong weights or over the wrong nodes would not add up); a region
    without nodes is refused by name."""
    base = _model()
    heavy = _model(masses=[{"name": "stator", "region_min": [-1, 0.05, -1], "region_max": [1, 1, 1], "mass": 2.0}])
    m0 = _load(base)[0].body.total_mass
    m1 = _load(heavy)[0].body.total_mass
    assert m1 - m0 == pytest.approx(2.0, rel=1e-9)
    empty = _model(
        masses=[{"name": "stator", "region_min": [0.5, 0.5, 0.5], "region_max": [0.6, 0.6, 0.6], "mass": 2.0}]
    )
    with pytest.raises(ValueError, match="housing mass 'stator': no mesh node inside its region"):
        _load(empty)


def test_time_domain_pressure_is_carried_by_the_mounts(tmp_path):
    """Time domain, order 1.2 of 2000 rpm (40 Hz, far below the housing's modes): the 40 Hz line of the summed
    mount forces along y equals the wall's resultant ``P Lx Lz`` (quasi-static equilibrium; a load missing from
    the time domain, on the wrong coordinates or with another amplitude would not match to 3 %)."""
    from mbs_gearbox.record import read_mcap
    from mbs_gearbox.simulate.operating_point import run_operating_point

    P, order, rpm = 2000.0, 1.2, 2000.0
    m = _model(pressure={**WALL, "orders": [order], "pressures": [P]})
    r = run_operating_point(m, speed_rpm=rpm, torque=50.0, duration=0.05, output=tmp_path / "p.mcap", progress=False)
    d = read_mcap(r.output)
    f = order * rpm / 60.0
    t = d["/mount/foot_1/force"].time
    fy = sum(d[f"/mount/{n}/force"].channel("Fy") for n in ("foot_1", "foot_2", "foot_3", "foot_4"))
    A = np.column_stack([np.ones_like(t), np.cos(2 * np.pi * f * t), np.sin(2 * np.pi * f * t), t - t.mean()])
    c = np.linalg.lstsq(A, fy, rcond=None)[0]
    assert math.hypot(c[1], c[2]) == pytest.approx(P * LX * LZ, rel=0.03)
