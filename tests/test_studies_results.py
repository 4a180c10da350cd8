"""Key results of a recorded run against closed-form signals, and the surrogate's equilibrium."""

from __future__ import annotations

import io
import json
import math
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.analysis import C_AIR, RHO_AIR
from mbs_gearbox.model import load
from mbs_gearbox.record import Recorder, read_mcap
from mbs_gearbox.studies.results import is_complete, key_results
from mbs_gearbox.studies.spec import StudyPoint
from mbs_gearbox.studies.surrogate import surrogate_point

ROOT = Path(__file__).resolve().parents[1]
Z = 28  # mesh order of the synthetic single stage
RPM = 1500.0
FS = 20_000.0
DURATION = 0.2  # 5 input revolutions: every mesh harmonic falls on an FFT line
A1, A2, PHI2 = 40.0, 12.0, 0.7  # mesh-force tone amplitudes [N] at 1x and 2x mesh order
V_FRAME = 2e-3  # housing frame velocity amplitude [m/s] at the mesh order
AREA = 0.3  # m^2


def _write(path: Path, with_surface: bool = False, settle: float = 0.05) -> None:
    w = RPM * math.pi / 30.0
    wm = Z * w
    t = np.arange(0.0, settle + DURATION, 1.0 / FS)
    # A start-up transient before `settle` that the analysis must leave out (last `duration` s).
    transient = np.where(t < settle, 500.0, 0.0)
    force = 1000.0 + A1 * np.cos(wm * t) + A2 * np.cos(2 * wm * t + PHI2) + transient
    gearbox = {
        "input_shaft": "in",
        "shafts": {"in": {"ratio": 1.0}},
        "meshes": {
            "m": {"driving_shaft": "in", "driven_shaft": "out", "z_driving": Z, "z_driven": 40, "order": float(Z)}
        },
        "bearings": {"b": {"shaft": "in", "orders": {}}},
    }
    att = {}
    if with_surface:
        buf = io.BytesIO()
        # one face whose normal velocity is the frame's vx; two modes that do not move it
        np.savez(
            buf,
            nodes=np.zeros((3, 3)),
            faces=np.array([[0, 1, 2]]),
            normals=np.array([[1.0, 0, 0]]),
            areas=np.array([AREA]),
            face_modes=np.zeros((1, 2)),
            face_rigid=np.array([[1.0, 0, 0, 0, 0, 0]]),
        )
        att["housing_surface.npz"] = buf.getvalue()
    op = {"kind": "operating_point", "speed_rpm": RPM, "torque": 100.0, "duration": DURATION}
    with Recorder(block_size=1000).open(path, attachments=att) as rec:
        rec.add_group("/shaft/in/speed", ["angle", "speed"], ["rad", "rad/s"])
        rec.append("/shaft/in/speed", t, np.column_stack([w * t, np.full_like(t, w)]))
        rec.add_group("/mesh/m/dte", ["dte", "force", "position"], ["m", "N", "-"])
        rec.append("/mesh/m/dte", t, np.column_stack([force / 4e8, force, np.mod(Z * w * t / 2 / np.pi, 1)]))
        rec.add_group("/bearing/b/force", ["Fx", "Fy", "Fz", "Mx", "My", "Mz"], ["N"] * 3 + ["N m"] * 3)
        f3 = np.column_stack([0.6 * force, 0.8 * force, 0 * force])
        rec.append("/bearing/b/force", t, np.hstack([f3, np.zeros_like(f3)]))
        if with_surface:
            rec.add_group("/housing/frame_velocity", ["vx", "vy", "vz", "wx", "wy", "wz"], ["m/s"] * 3 + ["rad/s"] * 3)
            fv = np.zeros((t.size, 6))
            fv[:, 0] = V_FRAME * np.sin(wm * t)
            rec.append("/housing/frame_velocity", t, fv)
            rec.add_group("/housing/modal_velocities", ["qd0", "qd1"], ["1/s", "1/s"])
            rec.append("/housing/modal_velocities", t, np.ones((t.size, 2)))
        rec.add_metadata("gearbox", {"json": json.dumps(gearbox)})
        rec.add_metadata("run", {"operating_point": json.dumps(op), "status": "completed"})


def test_mesh_and_bearing_results_match_the_signal(tmp_path):
    path = tmp_path / "run.mcap"
    _write(path)
    r = key_results(path)
    # Integer number of periods of every tone on exact FFT lines: amplitudes are exact up to
    # floating point; 1e-6 relative leaves room for the Hann window's coherent-gain sum.
    assert r["mesh.m.force.h1"] == pytest.approx(A1, rel=1e-6)
    assert r["mesh.m.force.h2"] == pytest.approx(A2, rel=1e-6)
    assert r["mesh.m.force.h3"] == pytest.approx(0.0, abs=1e-6 * A1)
    assert r["mesh.m.dte.h1"] == pytest.approx(A1 / 4e8, rel=1e-6)
    # RMS of a sum of two sinusoids over whole periods: sqrt(A1^2/2 + A2^2/2) (the transient is cut off)
    rms = math.sqrt(A1**2 / 2 + A2**2 / 2)
    assert r["mesh.m.force_rms"] == pytest.approx(rms, rel=1e-9)
    # Bearing force = (0.6, 0.8, 0) x mesh force: |direction| = 1, so the same RMS and amplitude
    assert r["bearing.b.force_rms"] == pytest.approx(rms, rel=1e-9)
    assert r["bearing.b.force.h1"] == pytest.approx(A1, rel=1e-6)
    assert r["bearing_force_rms_max"] == r["bearing.b.force_rms"]
    assert r["mesh.m.periods"] == pytest.approx(Z * RPM / 60 * DURATION, rel=1e-12)  # 140 mesh periods
    assert not any(k.startswith("erp.") for k in r)


def test_erp_of_a_face_in_rigid_motion(tmp_path):
    path = tmp_path / "run.mcap"
    _write(path, with_surface=True)
    r = key_results(path)
    # ERP = 1/2 rho c A v^2 for a peak normal-velocity amplitude v (paper 001, eq. 5, sigma = 1);
    # the Hann-weighted projection at the tone frequency is exact for whole periods (1e-6).
    expected = 0.5 * RHO_AIR * C_AIR * AREA * V_FRAME**2
    assert r["erp.m.h1"] == pytest.approx(expected, rel=1e-6)
    assert r["erp.m.h1_level"] == pytest.approx(10 * math.log10(expected / 1e-12), abs=1e-5)


def test_a_truncated_recording_is_not_complete(tmp_path):
    path = tmp_path / "run.mcap"
    _write(path)
    assert is_complete(path)
    data = path.read_bytes()
    (tmp_path / "cut.mcap").write_bytes(data[: len(data) // 2])
    assert not is_complete(tmp_path / "cut.mcap")


def test_surrogate_mean_mesh_force_balances_the_load(tmp_path):
    """In steady state the mean of m_e x'' and of c x' vanish, so the mean mesh force equals the static
    force T_out / r_b2 (Kahraman & Singh 1990, eq. 1, averaged over whole mesh cycles)."""
    from mbs_gearbox.parts import derive

    model = load(ROOT / "models" / "quickstart.toml")
    torque = 150.0
    res = surrogate_point(
        model, StudyPoint("operating_point", torque, speed_rpm=1200.0), tmp_path / "s.mcap", duration=0.05
    )
    g = read_mcap(res.output)["/mesh/mesh/dte"]
    force, pos = g.channel("force"), g.channel("position")
    whole = slice(np.flatnonzero(np.diff(pos) < 0)[0] + 1, np.flatnonzero(np.diff(pos) < 0)[-1] + 1)
    rb2 = derive(model).pairs[0].r_b_driven
    # whole mesh cycles at 16+ samples per cycle: the sampled mean is within 0.5 % (decaying
    # start transient and sampling of a ~4 % stiffness ripple)
    assert force[whole].mean() == pytest.approx(torque / rb2, rel=5e-3)


def test_runup_peak_mesh_order_amplitude(tmp_path):
    """Ramp 600 -> 1800 rpm in 1 s (20 input revolutions) with a mesh-order tone whose amplitude
    grows linearly with speed, A = a0 + a1 w. The largest order-cut amplitude is in the last block
    of 8 revolutions (revolutions 12..20, 50 % overlap); theta(t) = w0 t + alpha t^2 / 2 gives its
    times t_n = (-10 + sqrt(100 + 40 n)) / 20 s, so its mean speed is 16 pi / (t_20 - t_12) rad/s
    and its amplitude A at that speed (A is linear and the Hann weights are symmetric: 1 %)."""
    w0, alpha, a0, a1 = 20 * math.pi, 40 * math.pi, 5.0, 0.2
    t = np.arange(0.0, 1.0 + 0.5 / FS, 1.0 / FS)
    theta = w0 * t + 0.5 * alpha * t**2
    force = 1000.0 + (a0 + a1 * (w0 + alpha * t)) * np.cos(Z * theta)
    gearbox = {
        "input_shaft": "in",
        "shafts": {"in": {"ratio": 1.0}},
        "bearings": {},
        "meshes": {
            "m": {"driving_shaft": "in", "driven_shaft": "out", "z_driving": Z, "z_driven": 40, "order": float(Z)}
        },
    }
    path = tmp_path / "runup.mcap"
    with Recorder(block_size=2000).open(path) as rec:
        rec.add_group("/shaft/in/speed", ["angle", "speed"], ["rad", "rad/s"])
        rec.append("/shaft/in/speed", t, np.column_stack([theta, w0 + alpha * t]))
        rec.add_group("/mesh/m/dte", ["dte", "force", "position"], ["m", "N", "-"])
        rec.append("/mesh/m/dte", t, np.column_stack([force / 4e8, force, np.mod(Z * theta / 2 / np.pi, 1)]))
        rec.add_metadata("gearbox", {"json": json.dumps(gearbox)})
        rec.add_metadata(
            "run",
            {
                "operating_point": json.dumps(
                    {"kind": "runup", "from_rpm": 600.0, "to_rpm": 1800.0, "time": 1.0, "torque": 100.0}
                )
            },
        )
    r = key_results(path)
    t_n = lambda n: (-10 + math.sqrt(100 + 40 * n)) / 20  # noqa: E731
    w_block = 16 * math.pi / (t_n(20) - t_n(12))
    assert r["mesh.m.force.h1_max_rpm"] == pytest.approx(w_block * 30 / math.pi, rel=5e-3)
    assert r["mesh.m.force.h1_max"] == pytest.approx(a0 + a1 * w_block, rel=1e-2)
    assert "mesh.m.force.h1" not in r  # steady-speed amplitudes are not defined on a ramp
