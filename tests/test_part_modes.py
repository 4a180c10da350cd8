"""``modes --part``: the model's housing and shafts, full FE vs reduced body (issue 3 checks)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.model import load
from mbs_gearbox.part_modes import part_modes_report, shaft_geometry

MODELS = Path(__file__).resolve().parents[1] / "models"


def test_quickstart_housing_reduced_matches_full_fe_below_cutoff(tmp_path: Path) -> None:
    """The reduced housing reproduces the mounted frequencies of its own full FE model: within 1 %
    and MAC > 0.95 for the modes below 0.4 x the highest fixed-interface mode (the band where a
    Craig-Bampton basis is converged; flex tests show the same bound)."""
    r = part_modes_report(load(MODELS / "quickstart.toml"), "housing", output_dir=tmp_path, n_compare=12)
    band = r.full_hz < 0.4 * r.cutoff_hz
    assert band.sum() >= 3
    assert np.all(np.abs(r.relative_error[band]) < 0.01)
    assert np.all(np.diag(r.mac)[band] > 0.95)
    assert (tmp_path / "housing_mode_shapes.png").stat().st_size > 10_000
    saved = json.loads((tmp_path / "housing_modes.json").read_text())
    assert saved["full_Hz"] == pytest.approx(r.full_hz.tolist())


def test_shaft_seats_follow_the_model() -> None:
    g = shaft_geometry(load(MODELS / "two_stage_helical.toml"), "countershaft")
    names = {s.name for s in g.seats}
    assert {"wheel_1", "pinion_2", "B3_counter_front", "B4_counter_rear"} <= names
    assert g.length == pytest.approx(0.30)


def test_modes_cli_part_unknown_shaft_is_a_clear_error() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "mbs_gearbox.cli", "modes", str(MODELS / "quickstart.toml"), "--part", "layshaft"],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 2 and "layshaft" in out.stderr and "Traceback" not in out.stderr


def test_mac_pairing_of_a_swapped_pair() -> None:
    """Two close modes that swap order between the full and the reduced model: the diagonal MAC reads ~0,
    the pairing finds each mode's partner (MAC 1) and compares the right frequencies. Shapes built so that
    the swap is known: reduced modes 1 and 2 are full modes 2 and 1."""
    from mbs_gearbox.flex.checks import mac
    from mbs_gearbox.part_modes import PartModes

    rng = np.random.default_rng(3)
    full = np.linalg.qr(rng.normal(size=(30, 4)))[0]
    reduced = full[:, [1, 0, 2, 3]] * np.array([1.0, -2.0, 0.5, 1.0])  # swapped, rescaled, one sign flipped
    mac_matrix = mac(full, reduced)
    r = PartModes(
        "housing",
        "test",
        np.array([100.0, 101.0, 200.0, 300.0]),
        np.array([100.5, 100.8, 201.0, 301.0]),
        mac_matrix,
        10,
        100,
        {},
        500.0,
    )
    assert np.diag(mac_matrix)[:2] == pytest.approx([0.0, 0.0], abs=1e-12)
    assert r.pairs.tolist() == [1, 0, 2, 3]
    np.testing.assert_allclose(r.paired_mac, 1.0, rtol=1e-12)
    np.testing.assert_allclose(r.paired_hz, [100.8, 100.5, 201.0, 301.0])
    assert "paired" in r.describe()
