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
import re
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


def tracked_vehicle_verdicts(md: str) -> list[tuple[str, str]]:
    """(printed verdict, verdict recomputed from the row's paper, project and tolerance) of every row of the
    first table of a seed-002 results.md. Tolerance '±x %' is relative to the paper value, '±x abs' absolute."""
    lines = md.split("\n\n|", 1)[1].split("\n\n", 1)[0].splitlines()
    assert lines[0].strip("| ").startswith("quantity | paper | project | tolerance | verdict")
    out = []
    for line in lines[2:]:
        _, paper, project, tol, printed = [c.strip() for c in line.strip().strip("|").split("|")]
        if printed == "n/a":
            assert tol == "-" and project.startswith("not produced:")
            out.append((printed, "n/a"))
            continue
        p, q = float(paper), float(project)
        m = re.fullmatch(r"±([0-9.]+) (%|abs)", tol)
        assert m, tol
        limit = float(m.group(1)) * (abs(p) / 100 if m.group(2) == "%" else 1.0)
        out.append((printed, "pass" if abs(q - p) <= limit + 1e-12 else "FAIL"))
    return out


@pytest.mark.slow
def test_tracked_vehicle_flexible_vs_rigid(tmp_path):
    """Seed papers 002/004 in quick mode. Each check says what it would catch:

    * the verdict table (here and the committed full-mode results.md) recomputed from its printed
      numbers: a hand-written verdict or a tolerance applied to other numbers than those printed;
    * output speed flexible vs rigid within 1 % (002 sect. 7.1.1): a housing coupling that slips;
    * mesh force mean within 5 %, peak within 10 % between the housings (002 sect. 7.1.2: -0.84 %,
      -2.89 %): bore motion entering the mesh as a transmission error;
    * bearing-force fluctuation larger with the flexible housing on >= 4 of 6 bearings (002/004): an
      uncoupled housing gives ratios of exactly 1;
    * gear b displacement fluctuation larger with the flexible housing (002 Fig. 16);
    * no loss of tooth contact with the ripple of the model file (the former 35 % ripple lost contact);
    * housing mode 1 within 10 % of 367.2 Hz (004 Table 1): a boss that does not reach its wall leaves
      zero-frequency free-free modes.
    """
    r = run_script("seed_002_tracked_vehicle.py", tmp_path, timeout=900)
    md = (tmp_path / "results.md").read_text()
    for printed, recomputed in tracked_vehicle_verdicts(md):
        assert printed == recomputed
    committed = (ROOT / "results" / "seed_002" / "results.md").read_text()
    v = tracked_vehicle_verdicts(committed)
    assert len(v) >= 40 and all(p == q for p, q in v)
    sp = r["output_speed_rpm"]
    assert abs(sp["flexible"]["mean"] / sp["rigid"]["mean"] - 1) < 0.01
    m = r["mesh_force_n"]["pair_1"]
    assert abs(m["flexible"]["mean"] / m["rigid"]["mean"] - 1) < 0.05
    assert abs(r["mesh_peak_change_pct"]) < 10.0
    assert len(r["bearings_amplified"]) >= 4
    g = r["gear_b_response"]
    assert g["flexible"]["disp_std_um"] > g["rigid"]["disp_std_um"]
    assert r["loss_of_contact_pct"] == 0.0
    assert abs(r["housing_free_modes_hz"][0] / 367.2 - 1) < 0.10
