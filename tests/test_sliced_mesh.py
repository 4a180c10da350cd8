"""The sliced gear mesh: its tilt stiffness, its misalignment against the loaded-tooth-contact model, the face
load factor against ISO 6336-1 through the model file, and the bad-input rules of its keys.

References: the closed form of a uniform face (slice stiffness k/N at band centres z_g: tilt stiffness
sum k_g z_g^2 = k b^2 / 12 (1 - 1/N^2)); the thin-slice LTCA solved directly with a lead slope (the same
misalignment as a separation instead of a tilt); ISO 6336-1:2019 eq. (41)/(42) for the face load factor of a
linear load distribution, K_Hbeta = 1 + F_by c_gb / (2 F_m / b) when the whole face carries load and
K_Hbeta = sqrt(2 F_by c_gb / (F_m / b)) when only part of it does.
"""

from __future__ import annotations

import copy
import json
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox import gears
from mbs_gearbox.gears.mesh_kernel import sliced_force
from mbs_gearbox.mbs.mesh_law import FastMeshForce
from mbs_gearbox.model import ModelError, from_dict
from mbs_gearbox.parts import constant_stiffness_table, derive

ROOT = Path(__file__).resolve().parents[1]
QUICK = ROOT / "models" / "quickstart.toml"


def _quick_pair() -> gears.PairGeometry:
    # the quick start's 28/43 helical pair (its model file), 20 mm common face
    return gears.pair_geometry(28, 43, 2.5e-3, np.radians(20), np.radians(20), -0.0054, 0.2314, 22e-3, 20e-3)


def _law(fast: FastMeshForce, p: float, delta: float, tau: float) -> tuple[float, float, np.ndarray]:
    out = np.zeros(fast.n_slices)
    F, M = sliced_force(
        fast.grid, fast.rows, fast.loads, fast.slice_forces, fast.z, fast.m_eq, 0.0, 1.0, p, delta, tau, 0.0, 0.0, out
    )
    return F, M, out


@pytest.mark.parametrize("n", [1, 5, 11])
def test_a_prescribed_tilt_gives_the_moment_of_the_slice_stiffnesses(n):
    """Uniform face (k = 4e8 N/m over b = 20 mm, 22 table slices gathered into n bands), compressed by 10 um and
    tilted by 0.2 mrad (every band stays in contact): the moment is sum k_g z_g^2 tau with k_g = k/n at the band
    centres, i.e. k b^2/12 (1 - 1/n^2) tau, and the force stays k delta. Catches a tilt acting with the wrong lever
    (z instead of z^2), bands not centred in their width, or a moment that is not linear in the tilt."""
    k, b = 4e8, 0.02
    table = constant_stiffness_table(k, (), np.linspace(0.0, 2e4, 9), 8, face_width=b, n_slices=22)
    fast = FastMeshForce(table, 1.0, 0.0, 1.0, n)
    tau = 2e-4
    F, M, _ = _law(fast, 0.3, 1e-5, tau)
    assert F == pytest.approx(k * 1e-5, rel=1e-9)
    assert M == pytest.approx(k * b**2 / 12 * (1 - 1 / n**2) * tau, rel=1e-9)


def test_tilted_mesh_load_centre_matches_the_ltca_with_the_same_lead_slope():
    """The quick start's helical pair at 2000 N: the sliced law (21 slices, its table without modification) with a
    relative tilt tau against the LTCA solved directly with the lead slope -tau b (a separation growing towards
    -zeta is a compression growing towards +zeta). Load centre and K_Hbeta over the mesh cycle within 1 %. Catches
    a tilt with the wrong sign or lever, slices interpolated between loads wrongly, and slices that do not lose
    contact on their own (this misalignment unloads a third of the face)."""
    g = _quick_pair()
    loads = np.linspace(0.0, 8000.0, 41)
    table = gears.build_mesh_table(g, loads, n_positions=16, n_slices=21)
    F0, tau = 2000.0, 8e-4  # 16 um over the face
    mine = gears.face_load(table, 21, F0, tau)
    _, _, w_ref, z = gears.sliced_transmission_error(
        g, table.position, [F0], 21, gears.Modifications(lead_slope=-tau * g.b)
    )
    w_ref = w_ref[:, 0, :]  # (positions, slices) [N]
    centre_ref = (w_ref @ z) / w_ref.sum(axis=1)
    np.testing.assert_allclose(mine.load_centre, centre_ref, rtol=0.01, atol=1e-3 * g.b)
    k_ref = gears.peak_line_load(w_ref.mean(axis=0)) / w_ref.mean()
    k_mine = gears.peak_line_load(mine.line_load.mean(axis=0)) / mine.line_load.mean()
    assert (w_ref[:, 0] == 0).all()  # the separated end carries nothing
    assert k_mine == pytest.approx(k_ref, rel=0.01)


def _iso_k_h_beta(f_by: float, c_gb: float, w_m: float) -> float:
    x = f_by * c_gb / (2.0 * w_m)
    return 1.0 + x if x <= 1.0 else float(np.sqrt(4.0 * x))


@pytest.mark.parametrize("lead_slope", [4e-6, 20e-6], ids=["whole face", "part of the face"])
def test_face_load_factor_of_a_uniform_mesh_through_the_model_file(tmp_path, lead_slope):
    """K_Hbeta from ``info --json`` of a model whose pair has a uniform mesh stiffness and a lead slope f_sh on the
    pinion, against ISO 6336-1's linear distribution: F_by = f_sh, c_gb = k / b, w_m = F_m / b with F_m the
    nominal force along the line of action (its own direction as the stiffness). 4 um: the whole face carries
    (K = 1.43); 20 um: a part (K = 2.92). 2 %. Catches a lead slope that does not reach the table, a K_Hbeta taken
    half a slice inside the face end, or a partial-contact distribution that does not redistribute the load."""
    text = (ROOT / "tests" / "data" / "gears" / "uniform_mesh.toml").read_text()
    path = tmp_path / "uniform.toml"
    path.write_text(text.replace("LEAD_SLOPE", repr(lead_slope)))
    out = subprocess.run(
        [sys.executable, "-m", "mbs_gearbox", "info", "--json", str(path)], capture_output=True, text=True, check=True
    )
    e = json.loads(out.stdout)["gear_pairs"]["mesh"]
    F_m, b = e["nominal_line_of_action_force_N"], 0.02
    ref = _iso_k_h_beta(lead_slope, 4e8 / b, F_m / b)
    assert e["static_K_Hbeta"] == pytest.approx(ref, rel=0.02)
    assert abs(e["static_misalignment_m"]) < 1e-8  # rigid bearings: the slope is the only misalignment


def test_crowning_lowers_the_face_load_factor_as_the_ltca_says():
    """The quick start's pair tilted by 1 mrad (20 um over the face) with lead crowning C_b = 0, 5, 10 um: the
    sliced law (11 bands of the crowned table, tilted) against the LTCA solved directly with the crowning and the
    lead slope -tau b (21 thin slices). Up to the optimum (about half the misalignment, as in ISO 6336-1's helix
    crowning, which halves the effective misalignment) K_Hbeta falls with crowning on both (2.86, 2.11, 1.82 here),
    and they agree within 2 %. Catches a crowning not in the slice table, or bands that average away the crowned
    ends."""
    g = _quick_pair()
    loads = np.linspace(0.0, 8000.0, 41)
    F0, tau = 2000.0, 1e-3
    mine, ref = [], []
    for c in (0.0, 5e-6, 10e-6):
        table = gears.build_mesh_table(
            g, loads, n_positions=16, n_slices=21, modifications=gears.Modifications(crowning=c)
        )
        fl = gears.face_load(table, 11, F0, tau)
        mine.append(gears.peak_line_load(fl.line_load.mean(axis=0)) / fl.line_load.mean())
        _, _, w, _ = gears.sliced_transmission_error(
            g, table.position, [F0], 21, gears.Modifications(crowning=c, lead_slope=-tau * g.b)
        )
        w = w[:, 0, :].mean(axis=0)
        ref.append(float(gears.peak_line_load(w) / w.mean()))
    assert mine[0] > mine[1] > mine[2] and ref[0] > ref[1] > ref[2]
    np.testing.assert_allclose(mine, ref, rtol=0.02)


def test_slice_count_rules():
    """slices below 0 (0 = automatic), above the table's slices, or > 1 on a table without slices: a clear error
    naming the key."""
    d = tomllib.loads(QUICK.read_text())
    bad = copy.deepcopy(d)
    bad["gear_pairs"][0]["slices"] = -1
    with pytest.raises(ModelError, match=r"gear_pairs\[0\]\.slices: must be >= 0"):
        from_dict(bad, "bad.toml")
    bad = copy.deepcopy(d)
    bad["gear_pairs"][0]["slices"] = 12  # the table has 11
    with pytest.raises(ModelError, match=r"gear_pairs\[0\]\.slices: must be at most the table's slices \(11"):
        derive(from_dict(bad, "bad.toml"))


def test_imported_table_without_slices(tmp_path):
    d = tomllib.loads(QUICK.read_text())
    table = derive(from_dict(d, str(QUICK))).pairs[0].table
    plain = gears.MeshTable(table.position, table.load, table.ste, table.stiffness, table.provenance)
    gears.save_csv(plain, tmp_path / "plain.csv")
    d["gear_pairs"][0]["table"] = {"file": "plain.csv"}
    one = derive(from_dict(copy.deepcopy(d), str(tmp_path / "m.toml")))
    assert one.pairs[0].slices == 1  # automatic: one point
    d["gear_pairs"][0]["slices"] = 5
    with pytest.raises(ModelError, match=r"gear_pairs\[0\]\.slices: 5 slices asked for, but the mesh table has no"):
        derive(from_dict(d, str(tmp_path / "m.toml")))


def test_sliced_table_round_trips_through_csv(tmp_path):
    table = derive(from_dict(tomllib.loads(QUICK.read_text()), str(QUICK))).pairs[0].table
    gears.save_csv(table, tmp_path / "t.csv")
    back = gears.load_csv(tmp_path / "t.csv")
    np.testing.assert_allclose(back.slice_load, table.slice_load, rtol=1e-11, atol=1e-9)
    np.testing.assert_allclose(back.slice_position, table.slice_position, rtol=1e-12)
