"""Time domain with flexible shafts (ObjectFFRFreducedOrder on Rxyz frame nodes) against the rigid-shaft run.

Reference: a flexible body whose material is 1000x stiffer (same density) tends to the rigid body
(its elastic deflections scale with 1/E: ~0.1 % of the steel shaft's, far below the bearing and
mesh compliances), so the quick-start operating point must reproduce the rigid-shaft mean bearing
and mesh forces and the kinematic speed ratio -z1/z2 = -28/43 (independent of either model).
"""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.model import from_dict
from mbs_gearbox.record import read_mcap
from mbs_gearbox.simulate.operating_point import run_operating_point

MODEL = Path(__file__).resolve().parents[1] / "models" / "quickstart.toml"
SPEED_RPM, TORQUE, RECORD = 2000.0, 100.0, 0.005
BEARINGS = ("in_front", "in_rear", "out_front", "out_rear")


def _model(flexible: bool, stiffness_factor: float = 1000.0):
    data = tomllib.loads(MODEL.read_text())
    if flexible:
        data.setdefault("materials", {})["shaft_steel"] = {
            "youngs_modulus": 2.1e11,
            "poisson_ratio": 0.3,
            "density": 7850.0,
        }
        for s in data["shafts"]:
            s.update(flexible=True, material="shaft_steel")
    model = from_dict(data, text=MODEL.read_text())
    if flexible:
        # the loader caps E at 1e13 Pa (real materials); the limit test goes beyond it on purpose
        mats = tuple(
            dataclasses.replace(m, youngs_modulus=m.youngs_modulus * stiffness_factor) if m.name == "shaft_steel" else m
            for m in model.materials
        )
        model = dataclasses.replace(model, materials=mats)
    return model


def _run(model, path: Path):
    res = run_operating_point(
        model, speed_rpm=SPEED_RPM, torque=TORQUE, duration=RECORD, output=path, rigid_housing=True, progress=False
    )
    return res, read_mcap(path)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("flexshaft")
    return _run(_model(False), d / "rigid.mcap"), _run(_model(True), d / "stiff_flex.mcap")


def _mean_speed_ratio(d) -> float:
    inp, out = d["/shaft/input/speed"], d["/shaft/output/speed"]
    pos = d["/mesh/mesh/dte"].channel("position")
    cyc = np.flatnonzero(np.diff(pos) < -0.5)  # whole mesh periods
    i0, i1 = cyc[0] + 1, cyc[-1] + 1
    return float(
        (out.channel("angle")[i1] - out.channel("angle")[i0]) / (inp.channel("angle")[i1] - inp.channel("angle")[i0])
    )


def test_stiff_flexible_shafts_reproduce_rigid_forces(runs):
    (res_r, d_r), (res_f, d_f) = runs
    assert any("flexible" in n for n in res_f.summary["notes"])
    print(
        f"us/step rigid {res_r.summary['us_per_step']:.0f}, flexible {res_f.summary['us_per_step']:.0f}; "
        f"Newton/step {res_r.summary['newton_iterations_per_step']:.2f} / "
        f"{res_f.summary['newton_iterations_per_step']:.2f}"
    )
    for b in BEARINGS:
        fr = np.array([d_r[f"/bearing/{b}/force"].channel(c).mean() for c in ("Fx", "Fy", "Fz")])
        ff = np.array([d_f[f"/bearing/{b}/force"].channel(c).mean() for c in ("Fx", "Fy", "Fz")])
        err = np.linalg.norm(ff - fr) / np.linalg.norm(fr)
        print(f"bearing {b}: rigid {fr.round(2)} N, flexible {ff.round(2)} N, |dF|/|F| = {err:.2e}")
        # 1 % of the bearing load (the tolerance); the axial split between the two deep-groove
        # bearings creeps during the short record (see test_timedomain_quickstart), so the vector is compared
        assert err < 0.01
    fm_r = d_r["/mesh/mesh/dte"].channel("force").mean()
    fm_f = d_f["/mesh/mesh/dte"].channel("force").mean()
    print(f"mean mesh force rigid {fm_r:.2f} N, flexible {fm_f:.2f} N")
    assert fm_f == pytest.approx(fm_r, rel=0.01)


def test_stiff_flexible_shafts_speed_ratio(runs):
    (_, d_r), (_, d_f) = runs
    ratio_r, ratio_f = _mean_speed_ratio(d_r), _mean_speed_ratio(d_f)
    print(f"speed ratio: rigid {ratio_r:.7f}, flexible {ratio_f:.7f}, -z1/z2 {-28 / 43:.7f}")
    # over the 5 ms record the axial creep of the deep-groove bearings turns the helical gear by up
    # to ~1e-4 of the spin (test_timedomain_quickstart: 8e-5 before settling); both models see the same
    assert ratio_f == pytest.approx(-28 / 43, rel=2e-4)
    assert ratio_f == pytest.approx(ratio_r, rel=5e-5)
