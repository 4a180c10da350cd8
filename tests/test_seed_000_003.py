"""The seed-paper scripts 000 (test gearbox, TE excitation) and 003 (window-lift worm gear motor) in
quick mode, and the physics conclusions of the papers they reproduce.

* Zeman/Hajzman, 'Vibration and noise analysis of the gearbox' (seed 000), Table 1 and sect. 5: the
  coupled gearbox's first eigenfrequencies lie below those of the shafts on a rigid frame and of the
  housing alone (a compliant housing). The rigid frame is the coupled system with the housing held,
  so by Rayleigh's constraint theorem each frequency of the same index may only rise.
* Seed 003 ('vibroacoustic behaviour of an electric window-lift gear motor', sects. 3.2 and 5, Fig. 7): the
  paper's numbers (modes 95 and 640 Hz, resonances at 5800 and 3860 rpm, levels, transmitted forces, the
  source ranking) against the project's in one table whose verdicts are recomputed here; the lateral
  components H10 +- 1 need the mesh-stiffness fluctuation and come from its cascade with the STE.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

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


def _verdict(kind: str, paper, project, tol):
    """The seed-003 verdict rule, written out here independently of the script."""
    if project is None:
        return None
    return {
        "rel": lambda: abs(project / paper - 1) <= tol,
        "db": lambda: abs(project - paper) <= tol,
        "ratio_db": lambda: abs(10 * math.log10(project / paper)) <= tol,
        "same": lambda: project == paper,
        "at_least": lambda: project >= tol,
    }[kind]()


def test_seed_003_paper_table_sources_and_sidebands(tmp_path):
    """Seed 003 in quick mode. Would catch: a verdict that disagrees with its printed paper/project/tolerance
    (recomputed here), a results.md that does not open with the table or leaves out a paper number, a sweep
    that merges excitations into one line (Fig. 7's sources could not be ranked), EM sources that do not act
    (the ripple or the Maxwell line missing),
    a time domain without the parametric coupling (H10 +- 1 not 10 dB stronger with k(t)) and an H10 +- 1 that
    is not the STE x k(t) cascade (absent once the ripple and the Maxwell pressure are removed)."""
    text, data = _run("seed_003_window_lift.py", tmp_path)
    assert text.splitlines()[2] == "## Paper against project" and text.index("| quantity | paper |") < 200
    rows = {r["quantity"]: r for r in data["paper_rows"]}
    for r in rows.values():
        assert r["pass"] == _verdict(r["kind"], r["paper"], r["project"], r["tolerance"]), r
    papers = sorted(r["paper"] for r in rows.values() if not isinstance(r["paper"], str))
    for value in (95.0, 640.0, 80.0, 4000.0, 5800.0, 3860.0, 74.0, 63.0, 3800.0, 5.0, 9.3):
        assert value in papers, value
    assert rows["first mode (steel stator) [Hz]"]["pass"]
    assert rows["imbalance (H1) resonance of the first mode [rpm]"]["pass"]
    for q, r in rows.items():  # every miss is explained under the table
        if r["pass"] is False:
            assert f"* {q}:" in text, q
    lines = data["lines"]
    assert not any("+" in n for n in lines)
    for n in ("imbalance_rotor", "worm_mesh.h1", "ecc_wheel", "ripple_rotor@10", "maxwell@10"):
        assert n in lines, n
    sb = data["sidebands"]
    margin = data["margin_db"]
    for line in ("H10-1", "H10+1"):
        on, off, no_em = (sb[k]["lines"][line] for k in ("with k(t)", "without k(t)", "k(t), no EM sources"))
        assert on["amp_n"] > math.sqrt(10) * off["amp_n"], line
        assert no_em["db_re_floor"] > margin, line
    for line in ("H1-1/73", "H1+1/73"):
        assert sb["with k(t)"]["lines"][line]["db_re_floor"] > margin, line
    for png in ("sidebands_6500rpm.png", "levels_vs_speed.png", "spectrogram_sweep.png"):
        assert (tmp_path / png).stat().st_size > 10_000
