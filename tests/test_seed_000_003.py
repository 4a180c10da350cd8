"""The seed-paper scripts 000 (test gearbox, TE excitation) and 003 (window-lift worm gear motor) in
quick mode, and the physics conclusions of the papers they reproduce.

* Zeman/Hajzman, 'Vibration and noise analysis of the gearbox' (seed 000), Table 1 and sect. 5: the
  coupled gearbox's first eigenfrequencies lie below those of the shafts on a rigid frame and of the
  housing alone (a compliant housing). The rigid frame is the coupled system with the housing held,
  so by Rayleigh's constraint theorem each frequency of the same index may only rise.
* Seed 003 ('vibroacoustic behaviour of an electric window-lift gear motor', sect. 5): the lateral
  components H1 +- 1/73 and H10 +- 1 come from the coupling of the mesh-stiffness fluctuation with
  the eccentricity and the input-torque fluctuation, so they vanish without the fluctuation.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _run(script: str, out: Path) -> tuple[str, dict]:
    proc = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / script), "--quick", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=240,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    text = (out / "results.md").read_text()
    data = json.loads(re.search(r"```json\n(.*?)\n```", text, re.S).group(1))
    return text, data


def test_seed_000_coupled_frequencies_fall_below_the_subsystems(tmp_path):
    text, data = _run("seed_000_test_gearbox.py", tmp_path)
    t = data["table"]
    # constraint theorem: index by index (1e-6 relative: eigen-solver round-off)
    assert all(c <= s * (1 + 1e-6) for c, s in zip(t["coupled"], t["shafts"]))
    assert t["coupled"][0] < t["housing"][0]
    assert data["coupled_below_shafts"] and data["coupled_first_below_housing"]
    assert data["flexible_shafts"]
    # the paper's columns are printed beside ours
    assert "| 1 | " in text and "| 104 |" in text and "| 335 |" in text
    for png in ("acoustic_power_vs_speed.png", "power_density_upper.png", "power_density_h1.png"):
        assert (tmp_path / png).stat().st_size > 10_000
    assert 200.0 < data["resonance_rpm"] < 5000.0
    # issue 21: results.md opens with paper | project | tolerance | pass for every number of Table 1 and the
    # resonance; each verdict recomputed here from the printed values (a table that says "pass" for a miss fails)
    rows = data["paper_rows"]
    assert len(rows) == 31 and text.index("## Paper against project") < text.index("## Table 1")
    for row in rows:
        assert row["pass"] == (abs(row["project"] / row["paper"] - 1) <= row["tolerance"]), row
    assert rows[-1]["paper"] == 2350.0 and rows[0]["paper"] == 104.0


def test_seed_003_sidebands_need_the_mesh_stiffness_fluctuation(tmp_path):
    text, data = _run("seed_003_window_lift.py", tmp_path)
    margin = data["margin_db"]
    for line in ("H1-1/73", "H1+1/73", "H10-1", "H10+1"):
        assert data["with"]["lines"][line]["db_re_floor"] > margin, line
        assert data["without"]["lines"][line]["db_re_floor"] < 0.0, line
        # and independent of the floor's definition: with k(t) the line is > 40 dB stronger
        assert data["with"]["lines"][line]["amp_n"] > 100 * data["without"]["lines"][line]["amp_n"], line
    # the carriers themselves do not depend on the fluctuation (same excitation, < 1 dB)
    for line in ("H1", "H10"):
        a, b = data["with"]["lines"][line]["amp_n"], data["without"]["lines"][line]["amp_n"]
        assert a == pytest.approx(b, rel=0.12)
    assert data["sidebands_present_with_variation"] and data["sidebands_absent_without"]
    for key in ("95", "640", "74 dB at 5800 rpm", "63 dBA at 3800 rpm", "5 N", "9.3 N"):
        assert key in text, key
    assert (tmp_path / "sidebands_6500rpm.png").stat().st_size > 10_000
