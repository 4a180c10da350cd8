"""The seed-paper scripts 000 (test gearbox, TE excitation) and 003 (window-lift worm gear motor) in
quick mode, and the physics conclusions of the papers they reproduce.

* Zeman/Hajzman, 'Vibration and noise analysis of the gearbox' (seed 000), Table 1 and sect. 5: the table
  of paper against project with its verdicts; the 104 Hz mode is the torsional mode of the gear train on
  the test rig's drive couplings; a locating bearing per shaft leaves no axial rigid-body mode; the
  coupled gearbox's eigenfrequencies lie below those of the shafts on a rigid frame (Rayleigh).
* Seed 003 ('vibroacoustic behaviour of an electric window-lift gear motor', sect. 5): the lateral
  components H1 +- 1/73 and H10 +- 1 come from the coupling of the mesh-stiffness fluctuation with
  the eccentricity and the input-torque fluctuation, so they vanish without the fluctuation.
"""

from __future__ import annotations

import json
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
