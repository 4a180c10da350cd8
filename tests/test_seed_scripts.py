"""The seed-paper reproduction scripts run end to end (``--quick``) and show the papers' physics.

Each script runs in a subprocess into a temporary folder; the checks read its ``results.json`` and
``results.md``. References are the seed papers' stated findings:

* seed 001 (ISMA 2018, "validation of a full multibody model for gearbox sound"), sect. 6.1 / Fig. 10:
  the bearing force of the bearing test rig shows peaks at the shaker frequencies (350 Hz x k);
  sect. 6.2.2, eq. (6): with complete transfer paths the loads identified from indicator responses equal
  the direct ones and sum_i H_ki F_i equals the response y_k;
  sect. 6.2.1: the orders to track are set by the tooth numbers.
* seed 002 (Research on Dynamic Coupled Characteristics of A Tracked Vehicle Gearbox), sect. 7.1 and
  seed 004 (coupling of gear shafts and housing): housing flexibility leaves the output speed and the
  mesh force nearly unchanged (mean -0.84 %, peak -2.89 %) but amplifies the bearing-force fluctuation.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def run_script(name: str, out: Path, timeout: float) -> dict:
    proc = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / name), "--quick", "--output", str(out)],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (out / "results.md").is_file()
    return json.loads((out / "results.json").read_text())


@pytest.mark.slow
def test_bearing_rig_peaks_at_shaker_frequencies(tmp_path):
    r = run_script("seed_001_bearing_rig.py", tmp_path, timeout=300)
    md = (tmp_path / "results.md").read_text()
    assert "Physics conclusion" in md and "sensor / shaker" in md
    assert (tmp_path / "bearing_force_spectrum.png").is_file()
    # Fig. 10 of seed 001: the bearing-force spectrum peaks at the shaker lines. With a linear(ised)
    # path the force holds no other lines, so the five largest peaks must all be shaker lines.
    assert r["top5_at_shaker"]
    assert r["matched_of_top"] >= 5
    # a clean line spectrum: the floor between the lines is far below the strongest line (numerical
    # noise and leakage of a Hann window are < 1e-3 of a line; 1 % leaves room for the start transient)
    assert r["floor_n"] < 0.01 * max(r["sensor_tone_n"])


@pytest.mark.slow
def test_two_stage_otpa_and_orders(tmp_path):
    r = run_script("seed_001_two_stage.py", tmp_path, timeout=600)
    md = (tmp_path / "results.md").read_text()
    for section in ("Operating points", "Operational transfer path analysis", "Run-up", "Physics conclusion"):
        assert section in md
    # seed 001 sect. 6.2.2: the bearing loads identified from housing indicators with the housing's FRFs
    # equal the directly recorded ones when the paths are complete. The quick record is 0.01 s (100 Hz
    # lines): the Hann window smears the lightly damped FRFs and the start transient leaks in, so only its
    # cleanest mesh tone (smallest ||y - H F_direct|| / ||y||, 15 % there) is held to 15 % per bearing; the
    # full mode's 0.06 s record reached < 8 % at all four tones when this check was written. Leaving the bearing
    # moments out of the paths must fail (> 50 %): the check can tell complete paths from incomplete ones.
    o = r["otpa"]
    assert o["paths"] == 24 and o["overdetermination"] >= 1.5
    assert o["kinematics_error"] < 1e-9
    assert o["best_tone_worst_force_error"] < 0.15
    assert o["best_tone_best_forces_only_error"] > 0.5
    # the operating point's ERP is finite and positive (report package ran)
    assert all(v > 0 for v in r["erp_total_db"].values())


@pytest.mark.slow
def test_tracked_vehicle_flexible_vs_rigid(tmp_path):
    r = run_script("seed_002_tracked_vehicle.py", tmp_path, timeout=900)
    md = (tmp_path / "results.md").read_text()
    assert "paper rigid" in md and "Physics conclusion" in md
    # seed 002 sect. 7.1.1: output speed unaffected by the housing; both within the papers' 4.61 %
    sp = r["output_speed_rpm"]
    assert abs(sp["flexible"]["mean"] / sp["rigid"]["mean"] - 1) < 0.01
    # seed 002 sect. 7.1.2: mesh force mean -0.84 %, peak -2.89 % between the housings; we allow 5 % / 10 %
    # (our short quick record holds few ripple periods, so the peak is a short-sample statistic)
    assert (
        abs(r["mesh_force_n"]["pair_1"]["flexible"]["mean"] / r["mesh_force_n"]["pair_1"]["rigid"]["mean"] - 1) < 0.05
    )
    assert abs(r["mesh_peak_change_pct"]) < 10.0
    # seed 002 sect. 7.1.2 / seed 004: the bearing-force fluctuation is larger with the flexible housing
    # (on the majority of the six bearings: the papers show one output-shaft bearing)
    assert len(r["bearings_amplified"]) >= 4
    # seed 002 sect. 7.1.3 / Fig. 16: the shaft's displacement fluctuation at gear b expands
    g = r["gear_b_response"]
    assert g["flexible"]["disp_std_um"] > g["rigid"]["disp_std_um"]
    # seed 004 Table 1: mode 1 of the housing at 367 Hz (EMA) / 377 Hz (FEM). The box's wall thickness was
    # chosen for it, so this is a consistency check (10 %) of the model file and of the reduced body: a boss
    # that does not reach its wall (found in this model before) leaves zero-frequency free-free modes
    assert abs(r["housing_free_modes_hz"][0] / 367.2 - 1) < 0.10
