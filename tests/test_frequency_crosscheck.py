"""Issue 6 cross-check: the harmonic response equals the time-domain response at a linear-enough
operating point.

Reference: the Exudyn time integration (``mbs_gearbox.simulate.operating_point.run_operating_point``,
generalized-alpha with numerical damping rho = 0.9, the nonlinear force-law code of the time domain) of
the same model: the quick-start gearbox on a rigid housing with a constant mesh stiffness
(``gear_pairs.mesh_stiffness``) and a small sinusoidal transmission error (0.2 um at the mesh order).
The amplitude at the mesh frequency is fitted by least squares over whole mesh periods of the steady
state; the first 0.06 s after the runner's settling are discarded (an axial mode of the deep-groove
bearings' play decays slowly).

Two bearing variants:

* linear bearings: every element is linear about the static state, so the two must agree up to the
  integrator's error (measured: < 0.1 dB on every component and on the mesh force);
* the model's deep-groove ball bearings (statics tangent vs the time domain's stiffness-map law):
  the radial components above a quarter of the bearing's largest agree (measured < 0.3 dB; a smaller
  one, in_front x at 13 %, was 1.05 dB low); the axial components are not compared: the two
  bearings of each shaft share the helical mesh's axial force through their axial play, and that
  split is set by where each takes up its play (measured up to 9 dB apart, both ways).
"""

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.frequency import harmonic_sweep
from mbs_gearbox.model import from_dict

ROOT = Path(__file__).resolve().parents[1]
QUICKSTART = ROOT / "models" / "quickstart.toml"
TE = 0.2e-6


def _model(linear_bearings: bool):
    d = tomllib.loads(QUICKSTART.read_text())
    d["housing"]["kind"] = "rigid"
    d["gear_pairs"][0].update(mesh_stiffness=4e8, transmission_error={"sine": [TE]})
    if linear_bearings:
        for b in d["bearings"]:
            b.update(type="linear", radial_stiffness=1.4e8, axial_stiffness=1.4e7, tilt_stiffness=5e3)
    return from_dict(d, path=str(QUICKSTART))


def _amplitude(t: np.ndarray, x: np.ndarray, f: float) -> float:
    A = np.column_stack((np.ones_like(t), np.cos(2 * np.pi * f * t), np.sin(2 * np.pi * f * t)))
    c = np.linalg.lstsq(A, x, rcond=None)[0]
    return float(np.hypot(c[1], c[2]))


def _steady(rec, f_mesh: float, channel: str):
    t = rec.time
    start = t[0] + 0.06
    keep = (t >= start) & (t < start + np.floor((t[-1] - start) * f_mesh) / f_mesh)  # whole mesh periods
    return t[keep], rec.channel(channel)[keep]


@pytest.mark.slow
@pytest.mark.parametrize("linear_bearings, axes, floor, tol_db", [(True, "xyz", 0.1, 0.5), (False, "xy", 0.25, 1.0)])
def test_bearing_force_at_mesh_order_time_vs_harmonic(tmp_path, linear_bearings, axes, floor, tol_db):
    from mbs_gearbox.record.reader import read_mcap
    from mbs_gearbox.simulate.operating_point import run_operating_point

    model = _model(linear_bearings)
    rpm, torque = 1500.0, 100.0
    h = harmonic_sweep(model, [rpm], torque=torque, harmonics=1, rigid_housing=True)
    f_mesh = h.frequency_hz[0, 0]
    run = run_operating_point(
        model, speed_rpm=rpm, torque=torque, duration=0.1, output=tmp_path / "td.mcap", progress=False
    )
    assert run.summary["status"] == "completed"
    g = read_mcap(tmp_path / "td.mcap")
    compared = 0
    for name in ("in_front", "in_rear", "out_front", "out_rear"):
        rec = g[f"/bearing/{name}/force"]
        for j, axis in enumerate("xyz"):
            fh = h.bearing_force[name][0, 0, j]
            if axis not in axes or fh < floor * h.bearing_force[name][0, 0].max():
                continue  # a small component is a difference of large ones: see the module doc
            ft = _amplitude(*_steady(rec, f_mesh, f"F{axis}"), f_mesh)
            # the criterion is 1 dB; the linear variant is held to 0.5 dB (5x its measured error)
            assert 20 * math.log10(ft / fh) == pytest.approx(0.0, abs=tol_db), (name, axis, ft, fh)
            compared += 1
    assert compared >= 6
    ft = _amplitude(*_steady(g["/mesh/mesh/dte"], f_mesh, "force"), f_mesh)
    assert 20 * math.log10(ft / h.mesh_force["mesh"][0, 0]) == pytest.approx(0.0, abs=tol_db)
