"""Flexible shafts in the time domain: the fixed-frame superelement (``shafts.formulation = 'linear'``)
against Exudyn's spinning FFRF body (``'ffrf'``).

References
----------
* The FFRF body is the exact floating-frame description of the same reduced shaft; the fixed-frame
  superelement (rotordynamics description of an axisymmetric shaft) differs from it only by the
  gyroscopic moments of the shaft's own polar inertia and by second-order floating-frame terms, both
  small next to the gears' own inertia at the quick-start speed. So mean loads must agree to the
  accuracy of the statics and the dynamic bearing forces closely (tolerances below).
* Kinematics: with both shafts flexible the mean speed ratio stays the tooth ratio -z1/z2.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.model import from_dict
from mbs_gearbox.record import read_mcap
from mbs_gearbox.simulate.operating_point import run_operating_point

MODEL = Path(__file__).resolve().parents[1] / "models" / "quickstart.toml"
BEARINGS = ("in_front", "in_rear", "out_front", "out_rear")


def _run(tmp_path: Path, formulation: str):
    data = tomllib.loads(MODEL.read_text())
    for s in data["shafts"]:
        s.update(flexible=True, formulation=formulation)
    res = run_operating_point(
        from_dict(data, path=str(MODEL)),
        speed_rpm=2000.0,
        torque=100.0,
        duration=0.005,
        output=tmp_path / f"{formulation}.mcap",
        rigid_housing=True,
        progress=False,
    )
    return res, read_mcap(res.output)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("shaft_formulations")
    return {f: _run(d, f) for f in ("ffrf", "linear")}


def test_linear_shafts_reproduce_the_ffrf_shafts(runs):
    (rf, df), (rl, dl) = runs["ffrf"], runs["linear"]
    print(
        f"us/step ffrf {rf.summary['us_per_step']:.0f} ({rf.summary['newton_iterations_per_step']:.2f} it/step), "
        f"linear {rl.summary['us_per_step']:.0f} ({rl.summary['newton_iterations_per_step']:.2f} it/step)"
    )
    for b in BEARINGS:
        vf, vl = df[f"/bearing/{b}/force"].values[:, :3], dl[f"/bearing/{b}/force"].values[:, :3]
        mean_err = np.linalg.norm(vl.mean(0) - vf.mean(0)) / np.linalg.norm(vf.mean(0))
        rms_f = np.sqrt(np.mean(np.sum((vf - vf.mean(0)) ** 2, axis=1)))
        rms_l = np.sqrt(np.mean(np.sum((vl - vl.mean(0)) ** 2, axis=1)))
        print(
            f"bearing {b}: mean |F| {np.linalg.norm(vf.mean(0)):.1f} N, mean diff {mean_err:.1e}; "
            f"RMS fluctuation ffrf {rms_f:.2f} N, linear {rms_l:.2f} N"
        )
        assert mean_err < 2e-3
        assert rms_l == pytest.approx(rms_f, rel=0.05)
    ff, fl = df["/mesh/mesh/dte"].channel("force"), dl["/mesh/mesh/dte"].channel("force")
    assert fl.mean() == pytest.approx(ff.mean(), rel=1e-3)
    assert fl.std() == pytest.approx(ff.std(), rel=0.05)


def test_linear_shafts_keep_the_tooth_ratio(runs):
    _, d = runs["linear"]
    inp, out = d["/shaft/input/speed"], d["/shaft/output/speed"]
    ratio = (out.channel("angle")[-1] - out.channel("angle")[0]) / (inp.channel("angle")[-1] - inp.channel("angle")[0])
    assert ratio == pytest.approx(-28 / 43, rel=1e-4)
