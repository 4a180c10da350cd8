"""An ANSYS model (``housing.fe.format = 'ansys'``) is read through Exudyn's ``FEMinterface`` ANSYS readers
and gives what the same mesh gives through the Abaqus path.

The reference is the Abaqus import of the same known mesh: ``scripts/write_fe_models.py`` meshes the
reference box housing once and writes it in both formats (mm, N, s, t), the ANSYS matrices in a shuffled
equation order with the DOF mapping file that undoes it. Both imports share
:func:`mbs_gearbox.flex.mesh.finish_import`, but not the readers: the ANSYS side goes through Exudyn's
Matrix Market, DOF-mapping, node and element readers and the project's ``CMBLOCK`` component parser.
The physical check independent of both: the imported mass equals density x mesh volume (a matrix read
with one triangle twice or a wrong unit conversion changes it).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.flex.build import housing_interfaces
from mbs_gearbox.flex.checks import compare_frequencies
from mbs_gearbox.flex.errors import InputError
from mbs_gearbox.flex.fe_import import import_fe, node_sets_in_file
from mbs_gearbox.flex.reduced_body import build_reduced_body

ROOT = Path(__file__).resolve().parents[1]


def _script():
    spec = importlib.util.spec_from_file_location("write_fe_models", ROOT / "scripts" / "write_fe_models.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    d = tmp_path_factory.mktemp("ansys")
    script = _script()
    files = script.write_models(d, element_size=0.05, order=1, length_unit=1e-3, seed=7)
    geom = script.reference_housing(0.05, 1)
    abaqus = {"file": files["abaqus"]["inp"], **{k: files["abaqus"][k] for k in ("mass_matrix", "stiffness_matrix")}}
    return {"dir": d, "geom": geom, "abaqus": abaqus, "ansys": files["ansys"]}


def _import(models, fmt, files=None):
    sets = [n.upper() for n in models["geom"].interface_names]
    fe = import_fe(fmt, files or models[fmt], sets, material=models["geom"].material, length_unit=1e-3)
    fe.node_sets = {k.lower(): v for k, v in fe.node_sets.items()}  # BORE_A -> bore_a, as the interfaces
    return fe


def _tet_volume(p: np.ndarray, el: np.ndarray) -> float:
    a, b, c, e = (p[el[:, i]] for i in range(4))
    return float(np.einsum("ij,ij->i", np.cross(b - a, c - a), e - a).sum() / 6.0)


def test_ansys_model_gives_the_abaqus_frequencies(models):
    """Same nodes, node sets, matrices, surfaces; the same fixed-interface and mounted frequencies (full FE
    and reduced) to solver precision. Catches: the DOF mapping not applied (the equations are shuffled),
    an MMF triangle mirrored twice, a lost unit conversion (mass x 1000), node components misread."""
    abq, ans = _import(models, "abaqus"), _import(models, "ansys")
    np.testing.assert_array_equal(ans.positions, abq.positions)
    np.testing.assert_array_equal(ans.elements, abq.elements)
    for name, nodes in abq.node_sets.items():
        np.testing.assert_array_equal(ans.node_sets[name], nodes)
    for get in ("GetMassMatrix", "GetStiffnessMatrix"):
        a, b = getattr(abq.fem, get)(), getattr(ans.fem, get)()
        assert abs(a - b).max() <= 1e-14 * abs(a).max()
    np.testing.assert_array_equal(ans.radiating_trigs, abq.radiating_trigs)
    rho = models["geom"].material.density
    total = ans.fem.GetMassMatrix()[0::3, 0::3].sum()  # x-translation mass
    assert total == pytest.approx(rho * _tet_volume(ans.positions, ans.elements), rel=1e-9)

    itfs = housing_interfaces(models["geom"])
    feet = [m.face_name for m in models["geom"].mounts]
    result = {}
    for name, fe in (("abaqus", abq), ("ansys", ans)):
        body, _ = build_reduced_body(fe, itfs, n_modes=10)
        result[name] = (body, compare_frequencies(fe, body, itfs, fixed=feet, n_compare=8))
    (b_abq, c_abq), (b_ans, c_ans) = result["abaqus"], result["ansys"]
    print("mounted Hz, ANSYS path:", np.round(c_ans.full_hz, 3))
    # same matrices up to the 17 digits written: equal spectra to the eigensolver's tolerance
    np.testing.assert_allclose(b_ans.fixed_interface_hz, b_abq.fixed_interface_hz, rtol=1e-9)
    np.testing.assert_allclose(c_ans.full_hz, c_abq.full_hz, rtol=1e-9)
    np.testing.assert_allclose(c_ans.reduced_hz, c_abq.reduced_hz, rtol=1e-9)
    assert b_ans.total_mass == pytest.approx(b_abq.total_mass, rel=1e-12)


def test_node_sets_of_the_file_are_the_components(models):
    sets = node_sets_in_file("ansys", models["ansys"])
    assert sorted(sets) == sorted(n.upper() for n in models["geom"].interface_names)
    abq = node_sets_in_file("abaqus", models["abaqus"])
    for k, v in abq.items():
        np.testing.assert_array_equal(sets[k], v)


def _broken(models, tmp_path: Path, key: str, text: str | None) -> dict:
    files = dict(models["ansys"])
    bad = tmp_path / Path(files[key]).name
    if text is None:
        files[key] = str(tmp_path / "nowhere.mmf")
    else:
        bad.write_text(text)
        files[key] = str(bad)
    return files


def test_missing_or_broken_matrix_names_file_and_key(models, tmp_path):
    with pytest.raises(InputError) as e:
        _import(models, "ansys", _broken(models, tmp_path, "mass_matrix", None))
    assert e.value.key == "mass_matrix" and "nowhere.mmf" in str(e.value) and "does not exist" in str(e.value)
    files = dict(models["ansys"])
    files.pop("stiffness_matrix")
    with pytest.raises(InputError, match="stiffness_matrix: format 'ansys' needs the files"):
        _import(models, "ansys", files)
    with pytest.raises(InputError, match="holds no matrix entries") as e:
        _import(models, "ansys", _broken(models, tmp_path, "stiffness_matrix", "%%MatrixMarket matrix coordinate\n"))
    assert e.value.key == "stiffness_matrix" and "housing_STIFF.mmf" in str(e.value)
    # both triangles written: the reader would double every off-diagonal entry
    both = "%%MatrixMarket matrix coordinate real symmetric\n3 3 3\n1 1 2.0\n1 2 -1.0\n2 1 -1.0\n"
    with pytest.raises(InputError, match="both triangles"):
        _import(models, "ansys", _broken(models, tmp_path, "mass_matrix", both))


def test_bad_mapping_nodes_and_components(models, tmp_path):
    mapping = Path(models["ansys"]["dof_mapping"]).read_text().splitlines()
    short = "\n".join([mapping[0], f"{len(mapping) - 3} 1"] + mapping[2:-1]) + "\n"  # one node less
    with pytest.raises(InputError) as e:
        _import(models, "ansys", _broken(models, tmp_path, "dof_mapping", short))
    assert e.value.key == "dof_mapping" and "housing_dof_mapping.txt" in str(e.value) and "do not fit" in str(e.value)
    nodes = Path(models["ansys"]["nodes"]).read_text().splitlines()
    gap = "\n".join(nodes[:-1] + ["99999 0 0 0"]) + "\n"
    with pytest.raises(InputError, match="node numbers must be 1..n without gaps") as e:
        _import(models, "ansys", _broken(models, tmp_path, "nodes", gap))
    assert e.value.key == "nodes"
    comps = Path(models["ansys"]["components"]).read_text().replace("BORE_B", "BORE_X")
    with pytest.raises(InputError, match=r"'BORE_B' has no faces/node set; available: .*'BORE_X'") as e:
        _import(models, "ansys", _broken(models, tmp_path, "components", comps))
    assert e.value.key == "node_sets"
