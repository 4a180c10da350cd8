"""FE model updating of the housing (issue 21): measured modes readers, the updated model file, recovery of
known keys of a synthetic housing from its own noisy frequencies, and the report of keys that frequencies
cannot separate.

The synthetic housing is ``tests/data/housings/coarse_box.toml`` (a small box with two bores, order-2
tetrahedra, about 5000 nodes); its reduced bodies land in the shared reduced-body cache, so a second run
only re-reads them.
"""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.cli import main
from mbs_gearbox.measured.modes import read_modes
from mbs_gearbox.model import from_dict, load
from mbs_gearbox.studies.updating import housing_modes, pair_modes, update_housing, updated_model_text
from mbs_gearbox.studies.variation import set_value

BOX = Path(__file__).resolve().parent / "data" / "housings" / "coarse_box.toml"
T_TRUE, E_TRUE, RHO_TRUE = 0.005, 70e9, 2700.0
POINTS = ("point_1", "point_2", "point_3", "point_4", "point_5", "point_6")
DOFS = [(p, d) for p in POINTS for d in "xyz"]
N_MEASURED = 8


@pytest.fixture(scope="module")
def truth():
    """Modes of the box at its true keys: the 'measurement' (shapes at the six points)."""
    return housing_modes(load(BOX), "free", N_MEASURED + 2, DOFS)


def _start_model(tmp_path: Path, values: dict[str, float]) -> Path:
    p = tmp_path / "start.toml"
    p.write_text(updated_model_text(BOX.read_text(), values))
    return p


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mbs_gearbox.cli", *args], capture_output=True, text=True)


def _main(capsys, *args: str) -> tuple[int, str]:
    """The command line in this process (what ``python -m mbs_gearbox.cli`` runs): exit code and stderr."""
    code = main(list(args))
    return code, capsys.readouterr().err


@pytest.mark.slow
def test_update_recovers_wall_thickness_and_youngs_modulus(tmp_path: Path, truth) -> None:
    """From its own first eight free-free frequencies with 0.5 % seeded noise (and the shapes at six
    points for the pairing), starting 17 % thin and 18 % stiff, the update finds the wall thickness and
    Young's modulus within 2 %. A wrong sign or scale of a Jacobian column, a pairing that swaps modes,
    or parameters that the solver does not move would leave an error of the start's size (15-20 %)."""
    rng = np.random.default_rng(21)
    measured = truth.frequency_hz[:N_MEASURED] * (1 + 0.005 * rng.standard_normal(N_MEASURED))
    start = _start_model(
        tmp_path, {"housing.box.wall_thickness": 0.83 * T_TRUE, "materials.aluminium.youngs_modulus": 1.18 * E_TRUE}
    )
    r = update_housing(
        start,
        measured,
        ["housing.box.wall_thickness=0.003:0.008", "materials.aluminium.youngs_modulus=4e10:1.2e11"],
        shapes=truth.shapes[:, :N_MEASURED].T,
        dofs=DOFS,
    )
    t, e = r.values
    assert abs(t / T_TRUE - 1) < 0.02, r.describe()
    assert abs(e / E_TRUE - 1) < 0.02, r.describe()
    assert r.identifiable
    assert np.sqrt(np.mean(r.after.error**2)) < 0.01 < np.sqrt(np.mean(r.before.error**2))
    assert "housing.box.wall_thickness" in r.describe()


def test_youngs_modulus_and_density_together_are_not_identifiable(tmp_path: Path, truth) -> None:
    """Frequencies of a homogeneous body depend on E/rho only: varied together from E 20 % high and rho 15 %
    low, the update must say so (rank-deficient Jacobian, infinite deviation, correlation +1) and still
    find the ratio E/rho within 0.5 %. A solver report that trusted the Jacobian as it is would show two
    finite deviations and call the keys determined."""
    start = _start_model(
        tmp_path, {"materials.aluminium.youngs_modulus": 1.2 * E_TRUE, "materials.aluminium.density": 0.85 * RHO_TRUE}
    )
    r = update_housing(
        start,
        truth.frequency_hz[:N_MEASURED],
        ["materials.aluminium.youngs_modulus", "materials.aluminium.density"],
    )
    assert not r.identifiable
    assert np.all(np.isinf(r.std_relative))
    assert r.correlation[0, 1] > 0.99
    e, rho = r.values
    assert e / rho == pytest.approx(E_TRUE / RHO_TRUE, rel=0.005)
    assert "NOT IDENTIFIABLE" in r.describe()


def test_cli_update_writes_the_model_with_comments_and_the_fitted_modulus(tmp_path: Path, capsys, truth) -> None:
    """A housing 10 % stiffer than the model rings sqrt(1.1) higher in every mode (f ~ sqrt(E) for one
    homogeneous material): the command fits E = 1.1 E0 to 0.1 %, prints the table and writes a model file
    that keeps the comments and loads with the new E. A wrong exponent of the material scaling would fit
    1.21 E0 or 1.05 E0."""
    csv = tmp_path / "ema.csv"
    f = truth.frequency_hz[:N_MEASURED] * np.sqrt(1.1)
    csv.write_text("# synthetic\nfrequency_hz\n" + "\n".join(f"{x:.6f}" for x in f) + "\n")
    out = tmp_path / "updated.toml"
    assert (
        main(["update", str(BOX), "--modes", str(csv), "--vary", "materials.aluminium.youngs_modulus", "-o", str(out)])
        == 0
    )
    printed = capsys.readouterr().out
    assert "error [%]" in printed and "materials.aluminium.youngs_modulus" in printed
    text = out.read_text()
    assert "# Synthetic housing for model-updating tests" in text
    assert load(out).material("aluminium").youngs_modulus == pytest.approx(1.1 * E_TRUE, rel=1e-3)


@pytest.mark.parametrize(
    ("vary", "expected"),
    [
        ("housing.box.wall_thikness", "wall_thikness"),
        ("housing.box.wall_thickness=0.001:0.9", "> 0 and <= 0.5"),
        ("housing.modes", "only float keys"),
        ("housing.box.wall_thickness=0.006:0.008", "start value 0.005"),
    ],
)
def test_cli_update_bad_key_or_bounds_is_a_clear_error(tmp_path: Path, capsys, vary: str, expected: str) -> None:
    """Unknown key, bounds outside the key's range, a key that is not a float, bounds not around the start:
    exit code 2 with a message naming the model file, the key and the range."""
    csv = tmp_path / "ema.csv"
    csv.write_text("frequency_hz\n5000\n6000\n")
    code, err = _main(capsys, "update", str(BOX), "--modes", str(csv), "--vary", vary)
    assert code == 2 and expected in err, err
    assert "coarse_box.toml" in err


def test_cli_update_unreadable_measured_file_is_a_clear_error(tmp_path: Path, capsys) -> None:
    """A missing file (in a subprocess: no traceback) and a CSV with an unknown column name the file (and
    the column)."""
    res = _run("update", str(BOX), "--modes", str(tmp_path / "none.csv"), "--vary", "housing.box.wall_thickness")
    assert res.returncode == 2 and "none.csv" in res.stderr and "Traceback" not in res.stderr
    bad = tmp_path / "bad.csv"
    bad.write_text("frequency_hz,damping\n5000,0.01\n")
    code, err = _main(capsys, "update", str(BOX), "--modes", str(bad), "--vary", "housing.box.wall_thickness")
    assert code == 2 and "bad.csv" in err and "'damping'" in err


def test_uff55_modes_read_back_as_written_by_pyuff(tmp_path: Path) -> None:
    """Two normal modes written by pyuff (an independent writer) read back with their frequencies and
    shapes; node N is the point point_N."""
    import pyuff

    path = tmp_path / "ema.uff"
    uff = pyuff.UFF(str(path))
    sets = []
    for i, (f, z) in enumerate([(367.2, [1.0, -0.5]), (391.4, [0.2, 0.9])]):
        sets.append(
            pyuff.prepare_55(
                id1="housing EMA",
                model_type=1,
                analysis_type=2,
                data_ch=2,
                spec_data_type=8,
                load_case=1,
                mode_n=i + 1,
                freq=f,
                modal_m=1.0,
                modal_damp_vis=0.0,
                modal_damp_his=0.0,
                node_nums=np.array([2, 5]),
                r1=np.zeros(2),
                r2=np.zeros(2),
                r3=np.array(z),
            )
        )
    uff.write_sets(sets, mode="add")
    m = read_modes(path)
    assert m.frequency_hz.tolist() == pytest.approx([367.2, 391.4])
    assert m.dofs[2] == ("point_2", "z") and m.dofs[5] == ("point_5", "z")
    assert m.shapes[0, [2, 5]].tolist() == pytest.approx([1.0, -0.5], rel=1e-4)


def test_paper_002_ema_table_reads_as_ten_modes() -> None:
    """The tracked-vehicle housing EMA of seed paper 002 (Table 2, free hanging): ten modes 367.2-609.6 Hz."""
    m = read_modes(Path(__file__).resolve().parents[1] / "models" / "measured" / "tracked_vehicle_housing_ema.csv")
    assert len(m.frequency_hz) == 10 and m.frequency_hz[[0, -1]].tolist() == [367.2, 609.6]
    assert not m.has_shapes


def test_mac_pairing_undoes_a_swap_that_order_pairing_keeps() -> None:
    """Two model modes listed in the other order than the measured ones (a mode crossing): MAC pairing
    assigns each measured mode its own shape, pairing by order does not."""
    from mbs_gearbox.studies.updating import ModelModes

    shapes = np.array([[1.0, 0.0, 0.1], [0.0, 1.0, 0.1], [0.3, 0.2, 1.0]])
    model = ModelModes(np.array([100.0, 110.0, 200.0]), shapes[:, [1, 0, 2]])
    idx, macs = pair_modes(np.array([101.0, 108.0]), model, shapes[:, :2].T)
    assert idx.tolist() == [1, 0] and np.all(macs > 0.98)
    assert pair_modes(np.array([101.0, 108.0]), model)[0].tolist() == [0, 1]


def test_updated_model_text_replaces_values_in_place_and_keeps_comments() -> None:
    """The wall thickness (inside an inline table) and a bearing's width change where they stand, a
    predefined material is added as a table; the text parses to exactly the model with the new values
    and every comment line is still there."""
    text = BOX.read_text()
    values = {
        "housing.box.wall_thickness": 0.0061,
        "bearings[rear].width": 0.0115,
        "materials.aluminium.youngs_modulus": 71.5e9,
    }
    new = updated_model_text(text, values)
    expected = tomllib.loads(text)
    for k, v in values.items():
        expected = set_value(expected, k, v)
    assert tomllib.loads(new) == expected
    assert [ln for ln in text.splitlines() if ln.startswith("#")] == [
        ln for ln in new.splitlines() if ln.startswith("#")
    ]
    assert len(new.splitlines()) == len(text.splitlines()) + 5  # blank, header and three material keys
    from_dict(tomllib.loads(new), str(BOX))
