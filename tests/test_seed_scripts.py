"""The seed-paper reproduction scripts run end to end (``--quick``) and show the papers' physics.

Each script runs in a subprocess into a temporary folder; the checks read its ``results.json`` and
``results.md``. References are the seed papers' stated findings:

* seed 001 (ISMA 2018, "validation of a full multibody model for gearbox sound"), sect. 6.1 / Fig. 10:
  the bearing force of the bearing test rig shows peaks at the shaker frequencies (350 Hz x k);
  sect. 6.2.2, eq. (6): with complete transfer paths the loads identified from indicator responses equal
  the direct ones and sum_i H_ki F_i equals the response y_k;
  sect. 6.2.1: the orders to track are set by the tooth numbers; Table 1 and sect. 3: ratio 1.768, centre
  distance 95 mm, sensor ranges, operating range, run-up rate (each results.md opens with a paper table whose
  verdicts the tests recompute from the printed cells).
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


#: a number as the seed-001 tables print it
NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
PAPER_TABLE_HEADER = "| quantity | paper | project | tolerance | pass/fail |"


def paper_table(md: str) -> dict[str, dict[str, str]]:
    """The table results.md opens with: quantity -> its cells. It must be the file's first table."""
    lines = md.splitlines()
    i = lines.index(PAPER_TABLE_HEADER)
    assert not any(line.startswith("|") for line in lines[:i]), "results.md must open with the paper table"
    rows = {}
    for line in lines[i + 2 :]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        assert len(cells) == 5, line
        rows[cells[0]] = dict(zip(("paper", "project", "tolerance", "verdict"), cells[1:]))
    return rows


def recomputed_verdict(row: dict[str, str]) -> str:
    """The verdict from the printed paper, project and tolerance cells: ``± t`` bounds the difference of the
    cells' first numbers, ``<= x`` / ``>= x`` the project number; ``-`` is a row the model cannot produce."""

    def num(cell: str) -> float:
        return float(NUMBER.search(cell).group())

    tol = row["tolerance"]
    if tol == "-":
        return "not produced"
    if tol.startswith("±"):
        ok = abs(num(row["project"]) - num(row["paper"])) <= num(tol)
    elif tol.startswith("<="):
        ok = num(row["project"]) <= num(tol)
    elif tol.startswith(">="):
        ok = num(row["project"]) >= num(tol)
    else:
        raise AssertionError(f"unknown criterion {tol!r}")
    return "pass" if ok else "fail"


def check_paper_table(md: str, must_pass: tuple[str, ...]) -> dict[str, dict[str, str]]:
    """Every printed verdict equals the one recomputed from the printed values; a row that is not produced
    says why; the rows whose quantity starts with one of ``must_pass`` pass."""
    rows = paper_table(md)
    for q, row in rows.items():
        v = recomputed_verdict(row)
        if v == "not produced":
            assert row["verdict"].startswith("not produced: ") and len(row["verdict"]) > 20, (q, row)
        else:
            assert row["verdict"] == v, (q, row)
    for prefix in must_pass:
        hits = [q for q in rows if q.startswith(prefix)]
        assert hits, f"no row {prefix!r}"
        assert all(rows[q]["verdict"] == "pass" for q in hits), [(q, rows[q]) for q in hits]
    return rows


#: seed 001 two-stage rows that hold in every mode (design data, kinematics, power balance, loads, run-up rate)
TWO_STAGE_MUST_PASS = (
    "overall ratio",
    "centre distance",
    "mesh order",
    "output torque",
    "largest radial force",
    "largest axial force",
    "run-up acceleration",
)
#: seed 001 Fig. 10 findings the rig model reproduces (the 2100 Hz row is weak and not required)
RIG_MUST_PASS = ("shaft speed", "peaks at the shaker frequencies", "no significant peak at 1750 Hz", "largest")


def test_seed_001_committed_tables_verdicts():
    """The committed seed-001 results open with the paper table and its verdicts follow from the printed values.
    Catches a verdict printed from unrounded numbers that the table contradicts, a criterion the reader cannot
    apply, a table that is not the file's first, and committed results where a required row fails."""
    check_paper_table((ROOT / "results/seed_001/two_stage/results.md").read_text(), TWO_STAGE_MUST_PASS)
    check_paper_table((ROOT / "results/seed_001/bearing_rig/results.md").read_text(), RIG_MUST_PASS)


def test_recomputed_verdict_can_fail():
    """The verdict rule itself: a value outside its tolerance fails, one inside passes (else the table check
    above could not catch anything)."""
    assert recomputed_verdict({"paper": "95", "project": "94.446", "tolerance": "± 0.5"}) == "fail"
    assert recomputed_verdict({"paper": "95", "project": "95.000", "tolerance": "± 0.5"}) == "pass"
    assert recomputed_verdict({"paper": "yes", "project": "4 of 5", "tolerance": ">= 5"}) == "fail"
    assert recomputed_verdict({"paper": "±2000", "project": "2001", "tolerance": "<= 2000"}) == "fail"


@pytest.mark.slow
def test_bearing_rig_peaks_at_shaker_frequencies(tmp_path):
    """Seed 001 sect. 6.1 / Fig. 10 (quick: 0.1 s at 1000 rpm). Catches: a bearing-force spectrum with lines of
    its own (rattling in a clearance, impacts, numerical noise) instead of the shaker's; a rotor without the
    sensor-bearing dip at 1750 Hz; forces outside the sensor range; verdicts that do not follow from the table."""
    r = run_script("seed_001_bearing_rig.py", tmp_path, timeout=300)
    md = (tmp_path / "results.md").read_text()
    check_paper_table(md, RIG_MUST_PASS)
    assert (tmp_path / "bearing_force_spectrum.png").is_file()
    # With a linear(ised) path the force holds no other lines than the shaker's, so the five largest peaks must
    # all be shaker lines; the floor between the lines is far below the strongest line (numerical noise and
    # leakage of a Hann window are < 1e-3 of a line; 1 % leaves room for the start transient)
    assert r["top5_at_shaker"]
    assert r["floor_n"] < 0.01 * max(r["sensor_tone_n"])


@pytest.mark.slow
def test_two_stage_otpa_and_orders(tmp_path):
    """Seed 001 two-stage gearbox (quick: 0.01 s at 2000 rpm with and without lead corrections, a 0.08 s run-up
    at the paper's 125 rpm/s). Catches: gear data, kinematics or torques that contradict Table 1 / sect. 3.2
    (ratio 1.768, centre distance 95 mm only with the profile shifts, mesh orders 28 and 21.49, the power
    balance at 120 N m, loads inside the sensor ranges, the run-up rate); OTPA that cannot tell complete paths
    from incomplete ones; lead corrections that do not lower K_Hbeta; verdicts that do not follow from the
    table."""
    r = run_script("seed_001_two_stage.py", tmp_path, timeout=600)
    md = (tmp_path / "results.md").read_text()
    for section in ("Lead corrections", "Operating points", "Operational transfer path analysis", "Run-up"):
        assert f"## {section}" in md
    check_paper_table(md, TWO_STAGE_MUST_PASS)
    # seed 001 sect. 6.2.2: the bearing loads identified from housing indicators with the housing's FRFs
    # equal the directly recorded ones when the paths are complete. The quick record is 0.01 s (100 Hz
    # lines): the Hann window smears the lightly damped FRFs and the start transient leaks in, so only its
    # cleanest mesh tone (smallest ||y - H F_direct|| / ||y||) is held to 15 % per bearing. Leaving the bearing
    # moments out of the paths must fail (> 50 %): the check can tell complete paths from incomplete ones.
    o = r["otpa"]
    assert o["paths"] == 24 and o["overdetermination"] >= 1.5
    assert o["kinematics_error"] < 1e-9
    assert o["best_tone_worst_force_error"] < 0.15
    assert o["best_tone_best_forces_only_error"] > 0.5
    # lead slopes matched to the static misalignment bring the face-load factor near 1 (crowning 3 um keeps it
    # above): without them the sliced mesh loads one end of the face (K_Hbeta 1.5-1.7 statically)
    k = r["lead_corrections"]["static_K_Hbeta"]
    for p in ("stage_1", "stage_2"):
        assert k["without"][p] > 1.4 and k["with"][p] < 1.25
        assert (
            r["lead_corrections"]["face_load"]["with"][p]["K_Hbeta"]
            < r["lead_corrections"]["face_load"]["without"][p]["K_Hbeta"]
        )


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
