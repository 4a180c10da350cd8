"""Quick-start gearbox with its flexible box housing against the rigid housing, and the CLI main command.

Seed papers 002 and 004 (rigid vs flexible housing in coupled gearbox models) report that the housing
flexibility leaves the mean mesh force practically unchanged (the torque flow is fixed by the load) while
it changes the dynamic bearing forces; here the flexible housing adds compliance and modes between the
bearings and the ground, so the bearing-force fluctuation must grow.
"""

from __future__ import annotations

import io
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.model import load
from mbs_gearbox.record import read_attachments, read_mcap, read_metadata
from mbs_gearbox.simulate.operating_point import run_operating_point

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "quickstart.toml"
BEARINGS = ("in_front", "in_rear", "out_front", "out_rear")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("fvr")
    out = {}
    for rigid in (False, True):
        res = run_operating_point(
            load(MODEL), duration=0.01, output=d / f"{rigid}.mcap", rigid_housing=rigid, progress=False
        )
        out["rigid" if rigid else "flex"] = (res, read_mcap(res.output))
    return out


def test_flexible_housing_mean_mesh_force_and_bearing_fluctuation(runs):
    (_, fl), (_, rg) = runs["flex"], runs["rigid"]
    F_f = fl["/mesh/mesh/dte"].channel("force").mean()
    F_r = rg["/mesh/mesh/dte"].channel("force").mean()
    assert F_f == pytest.approx(F_r, rel=0.05)
    grow = 0
    for b in BEARINGS:
        v_f = fl[f"/bearing/{b}/force"].values[:, :3]
        v_r = rg[f"/bearing/{b}/force"].values[:, :3]
        rms_f = np.linalg.norm(v_f - v_f.mean(0), axis=1).mean()
        rms_r = np.linalg.norm(v_r - v_r.mean(0), axis=1).mean()
        grow += rms_f > rms_r
        print(f"bearing {b}: mean |dF| flexible {rms_f:.2f} N, rigid {rms_r:.2f} N")
    print(f"mean mesh force flexible {F_f:.2f} N, rigid {F_r:.2f} N")
    assert grow >= 3, "bearing-force fluctuation should be larger with the flexible housing"


def test_housing_statics_mounts_carry_the_bearing_loads(runs):
    res, d = runs["flex"]
    # no gravity: the housing is in equilibrium under bearing loads and mount forces, so the mean mount
    # forces on the ground add up to the mean bearing loads on the housing (the housing's inertia force
    # averages out over the record). The bearing loads nearly cancel (the gear forces are internal and
    # drive and load act as pure torques), so the tolerance refers to the size of the single bearing
    # loads: 0.1 % of their sum, for the residual transient of the lightly damped housing on its mounts
    means = [d[f"/bearing/{b}/force"].values[:, :3].mean(0) for b in BEARINGS]
    Fb = sum(means)
    Fm = sum(d[f"/mount/{m}/force"].values.mean(0) for m in ("foot_1", "foot_2", "foot_3", "foot_4"))
    print("sum bearing loads on housing", Fb.round(3), "sum mount forces", Fm.round(3))
    np.testing.assert_allclose(Fm, Fb, atol=1e-3 * sum(np.linalg.norm(m) for m in means))


def test_flexible_recording_layout(runs):
    res, d = runs["flex"]
    assert {
        "/housing/modal_coordinates",
        "/housing/modal_velocities",
        "/housing/frame_velocity",
        "/housing/point/top_centre/velocity",
        "/housing/point/side_centre/velocity",
    } <= set(d)
    npz = np.load(io.BytesIO(read_attachments(res.output)["housing_surface.npz"]))
    m = d["/housing/modal_velocities"].values.shape[1]
    assert npz["face_modes"].shape == (len(npz["faces"]), m)
    np.testing.assert_allclose(np.linalg.norm(npz["normals"], axis=1), 1.0, rtol=1e-9)
    # point velocity reconstructed from the attachment (rigid + modal, small rotations) equals the sensor
    i = list(npz["point_names"]).index("top_centre")
    v_rec = (
        d["/housing/frame_velocity"].values @ npz["point_rigid"][i].T
        + d["/housing/modal_velocities"].values @ npz["point_modes"][i].T
    )
    v = d["/housing/point/top_centre/velocity"].values
    np.testing.assert_allclose(v_rec, v, atol=1e-3 * np.abs(v).max())
    assert read_metadata(res.output)["run"]["status"] == "completed"


def test_cli_main_command(tmp_path):
    out = tmp_path / "cli.mcap"
    t0 = time.perf_counter()
    p = subprocess.run(
        [sys.executable, "-m", "mbs_gearbox.cli", "run", str(MODEL), "--output", str(out), "--duration", "0.02"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=600,
    )
    wall = time.perf_counter() - t0
    print(f"CLI run --duration 0.02 (flexible housing): {wall:.1f} s wall")
    assert p.returncode == 0, p.stderr[-2000:]
    d = read_mcap(out)
    assert d["/mesh/mesh/dte"].time[-1] - d["/mesh/mesh/dte"].time[0] == pytest.approx(0.02, abs=2e-4)


def test_report_of_a_real_run_with_comparison(runs, tmp_path):
    """On a real recorded run of the default model the report writes every figure and the summary
    (flexible vs rigid housing overlaid). Its run time is measured by scripts/bench, not here."""
    from mbs_gearbox.report import write_report

    (flex, _), (rigid, _) = runs["flex"], runs["rigid"]
    res = write_report(flex.output, tmp_path, compare_with=rigid.output)
    names = {Path(f).name for f in res.files}
    for b in BEARINGS:
        assert f"bearing_{b}_spectrum.png" in names and f"compare_bearing_{b}_spectrum.png" in names
    for p in ("top_centre", "side_centre"):
        assert f"point_{p}_velocity_spectrum.png" in names
    assert {"erp_spectrum.png", "erp_surface_mesh_harmonics.png", "summary.json", "summary.md"} <= names
    s = res.summary
    # mean mesh force along the transverse line of action = T2 / r_b2, r_b2 = z2 m_t cos(alpha_t) / 2
    beta, alpha_n = np.radians(20.0), np.radians(20.0)
    alpha_t = np.arctan(np.tan(alpha_n) / np.cos(beta))
    r_b2 = 43 * 2.5e-3 / np.cos(beta) * np.cos(alpha_t) / 2
    assert s["meshes"]["mesh"]["force_mean_N"] == pytest.approx(100.0 / r_b2, rel=0.01)
    assert np.isfinite(s["erp"]["total_dB_re_1pW"])
