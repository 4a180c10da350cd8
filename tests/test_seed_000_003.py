"""The seed-paper scripts 000 (test gearbox, TE excitation) and 003 (window-lift worm gear motor) in
quick mode, and the physics conclusions of the papers they reproduce.

* Zeman/Hajzman, 'Vibration and noise analysis of the gearbox' (seed 000), Table 1 and sect. 5: the table
  of paper against project with its verdicts; the 104 Hz mode is the torsional mode of the gear train on
  the test rig's drive couplings; a locating bearing per shaft leaves no axial rigid-body mode; the
  coupled gearbox's eigenfrequencies lie below those of the shafts on a rigid frame (Rayleigh).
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
import tomllib
from pathlib import Path

import numpy as np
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


def test_seed_000_results_table_and_constraint_theorem(tmp_path):
    """The script's results.md opens with paper | project | tolerance | pass/fail for all 31 numbers of paper 000
    it reproduces, and each verdict follows from the printed values (catches a table that says 'pass' for a
    miss, or a tolerance other than the goal's). Rayleigh's constraint theorem on the full spectra catches a
    rigid-frame model that is not the coupled model with the housing held."""
    text, data = _run("seed_000_test_gearbox.py", tmp_path)
    t = data["table"]
    assert data["coupled_below_shafts"] and data["coupled_first_below_housing"]
    assert t["coupled"][0] < t["housing"][0]
    assert data["flexible_shafts"]
    for png in ("acoustic_power_vs_speed.png", "power_density_upper.png", "power_density_h1.png"):
        assert (tmp_path / png).stat().st_size > 10_000
    rows = data["paper_rows"]
    assert len(rows) == 31 and text.index("## Paper against project") < text.index("## Table 1")
    assert text.splitlines()[2].startswith("## Paper against project")
    for row in rows:
        assert row["pass"] == (abs(row["project"] / row["paper"] - 1) <= row["tolerance"]), row
        assert row["tolerance"] == (0.05 if "rpm" in row["quantity"] else 0.10), row
    assert rows[-1]["paper"] == 2350.0 and rows[0]["paper"] == 104.0
    # the resonance is the largest peak, and every rival within 1 dB is named
    assert data["rivals_rpm"][0] == data["resonance_rpm"]


def _rigid_frame_modes(edit) -> tuple[np.ndarray, tuple[str, ...]]:
    """Undamped rigid-frame modes (frequency, type) of the seed-000 model after ``edit`` of its parsed TOML,
    without the test rig's machine modes (> 50 % kinetic energy in the motor and load-machine rotors)."""
    from dataclasses import replace

    from mbs_gearbox.frequency.linear_model import linear_model
    from mbs_gearbox.frequency.modes import gearbox_modes
    from mbs_gearbox.model import from_dict

    path = ROOT / "models" / "test_gearbox_te.toml"
    data = tomllib.loads(path.read_text())
    edit(data)
    lm = linear_model(from_dict(data, str(path)), rigid_housing=True)
    m = gearbox_modes(replace(lm, D=0 * lm.D, G1=0 * lm.G1), 0.0, 14)
    cols = [i for i, s in enumerate(m.subsystems) if s in ("motor", "load_machine")]
    keep = m.energy[:, cols].sum(axis=1) <= 0.5 if cols else np.ones(m.frequency_hz.size, bool)
    return m.frequency_hz[keep][:10], tuple(t for t, k in zip(m.types, keep) if k)[:10]


def test_seed_000_driveline_gives_the_104_hz_torsional_mode():
    """Paper 000's 104 Hz (shafts on a rigid frame and whole gearbox alike) is the torsional mode of the gear
    train on the test rig's drive couplings: with them it is the first gearbox mode and torsional, and its
    frequency goes as the square root of the couplings' stiffness; with a kinematic drive and a plain load
    torque (no couplings) no torsional mode is left within 30 % of 104 Hz. Catches a linear model that ignores
    the driveline keys, or a 104 Hz made by another part of the model."""
    f, types = _rigid_frame_modes(lambda d: None)
    assert types[0] == "torsional" and abs(f[0] / 104.0 - 1) < 0.02, (f[:3], types[:3])

    def stiffer_couplings(d):
        for side in ("drive", "load"):
            d[side]["coupling_stiffness"] *= 4.0

    # the couplings are the mode's springs: four times as stiff, twice the frequency (the mesh and the shafts'
    # torsion, 2-3 orders stiffer, take a few per cent)
    f4, _ = _rigid_frame_modes(stiffer_couplings)
    assert f4[0] / f[0] == pytest.approx(2.0, rel=0.05), (f[0], f4[0])

    def no_couplings(d):
        d["drive"] = {"shaft": "drive", "speed_rpm": d["drive"]["speed_rpm"]}
        d["load"] = {"shaft": "driven", "torque": d["load"]["torque"]}

    f, types = _rigid_frame_modes(no_couplings)
    near = [x for x, ty in zip(f, types) if ty == "torsional" and abs(x / 104.0 - 1) < 0.3]
    assert not near, (f, types)


def test_seed_000_locating_bearings_remove_the_axial_rigid_body_modes():
    """The locating angular-contact pairs hold the shafts axially: no axial mode below 300 Hz in the first ten.
    With the front bearings back to plain deep-groove bearings (unloaded axially, the model before issue 21)
    axial modes below 200 Hz come back. Catches a bearing model whose axial stiffness ignores the contact angle
    and preload, or a test that would pass for any model."""
    f, types = _rigid_frame_modes(lambda d: None)
    assert not [x for x, ty in zip(f, types) if ty == "axial" and x < 300.0], (f, types)

    def deep_groove(d):
        for b in d["bearings"]:
            b.pop("clearance", None)  # a loose shaft with radial play finds no static equilibrium
            if b["type"] == "angular_contact_pair":
                for k in ("arrangement", "contact_angle_deg", "preload"):
                    b.pop(k)
                b.update(type="deep_groove_ball", width=b["width"] / 2, element_count=9)

    f, types = _rigid_frame_modes(deep_groove)
    assert len([x for x, ty in zip(f, types) if ty == "axial" and x < 200.0]) == 2, (f, types)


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
