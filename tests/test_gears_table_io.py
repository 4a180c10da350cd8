"""Mesh-table NPZ/CSV round trip and validation."""

import numpy as np
import pytest

from mbs_gearbox.gears.involute import pair_geometry
from mbs_gearbox.gears.ltca import MeshTable, Modifications, build_mesh_table
from mbs_gearbox.gears.table_io import load_csv, load_npz, save_csv, save_npz

DEG = np.pi / 180


@pytest.fixture(scope="module")
def table():
    g = pair_geometry(28, 43, 2.5e-3, 20 * DEG, 20 * DEG, -0.0054, 0.2314, 22e-3, 20e-3)
    return build_mesh_table(
        g, [200.0, 1000.0, 4000.0], 16, 11, Modifications(tip_relief1=4e-6, tip_length1=1e-3, crowning=3e-6)
    )


def _assert_same(a: MeshTable, b: MeshTable, rtol):
    np.testing.assert_allclose(a.position, b.position, rtol=rtol, atol=1e-15)
    np.testing.assert_allclose(a.load, b.load, rtol=rtol)
    np.testing.assert_allclose(a.ste, b.ste, rtol=rtol)
    np.testing.assert_allclose(a.stiffness, b.stiffness, rtol=rtol)


def test_npz_round_trip(table, tmp_path):
    f = tmp_path / "t.npz"
    save_npz(table, f)
    back = load_npz(f)
    _assert_same(table, back, 0.0)
    assert back.provenance == table.provenance


def test_csv_round_trip_and_header(table, tmp_path):
    f = tmp_path / "t.csv"
    save_csv(table, f)
    text = f.read_text()
    assert "# load_N: force along the transverse line of action [N]" in text
    assert "position,load_N,ste_m,stiffness_N_per_m" in text
    back = load_csv(f)
    _assert_same(table, back, 1e-11)  # 12 significant digits written
    assert back.provenance["n_slices"] == 11


def test_csv_from_other_software_any_row_order(tmp_path):
    # A hand-written export (e.g. from FE): rows shuffled, extra metadata.
    rows = []
    for p in (0.0, 0.5):
        for F, d in ((100.0, 1e-6), (300.0, 2.5e-6)):
            rows.append(f"{p},{F},{d + p * 1e-7},{2e8}")
    rows = rows[::-1]
    f = tmp_path / "fe.csv"
    f.write_text("# source: FE export\n# units: SI\nposition,load_N,ste_m,stiffness_N_per_m\n" + "\n".join(rows) + "\n")
    t = load_csv(f)
    assert t.ste.shape == (2, 2)
    assert t.ste[1, 1] == pytest.approx(2.5e-6 + 0.5e-7)
    assert t.provenance["source_file"] == str(f)


@pytest.mark.parametrize(
    "body, match",
    [
        ("0.0,100,1e-6,2e8\n0.0,200,2e-6,-1e8\n0.5,100,1e-6,2e8\n0.5,200,2e-6,2e8\n", "stiffness_N_per_m"),
        ("0.0,100,1e-6,2e8\n0.0,200,nan,2e8\n0.5,100,1e-6,2e8\n0.5,200,2e-6,2e8\n", "ste_m"),
        ("0.0,100,1e-6,2e8\n0.0,200,2e-6,2e8\n0.5,100,1e-6,2e8\n", "full grid"),
        ("0.0,100,1e-6,2e8\n0.0,200,2e-6,2e8\n1.5,100,1e-6,2e8\n1.5,200,2e-6,2e8\n", "position"),
        ("0.0,100,2e-6,2e8\n0.0,200,1e-6,2e8\n0.5,100,1e-6,2e8\n0.5,200,2e-6,2e8\n", "ste_m"),
    ],
)
def test_csv_validation_names_file_and_column(tmp_path, body, match):
    f = tmp_path / "bad.csv"
    f.write_text("position,load_N,ste_m,stiffness_N_per_m\n" + body)
    with pytest.raises(ValueError, match=match) as exc:
        load_csv(f)
    assert "bad.csv" in str(exc.value)


def test_csv_missing_column(tmp_path):
    f = tmp_path / "bad.csv"
    f.write_text("position,load_N,ste_m\n0,1,1e-6\n")
    with pytest.raises(ValueError, match="stiffness_N_per_m"):
        load_csv(f)
