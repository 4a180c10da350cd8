"""The housing as a linear Craig-Bampton superelement (``flex/superelement.py``) against the FFRF body.

References
----------
* Exudyn 1.13.6 ``ObjectFFRFreducedOrder`` with ``MarkerSuperElementRigid`` markers (the ``'ffrf'``
  formulation): an independent implementation of the same reduced body. Linearised about the
  reference state both must have the same natural frequencies (invariance of eigenvalues under the
  coordinate change ``q = T p``), and in the time domain, where the housing moves micrometres, the
  same responses up to the second-order floating-frame terms.
* Free-free reduced body: 6 rigid-body modes at 0 Hz and the eigenvalues of ``(K_r, M_r)``.
* Component modal damping: each fixed-interface mode, uncoupled in ``M`` and ``K``, gets exactly
  ``d_ii = 2 zeta omega_i m_i`` (single-degree-of-freedom oscillator).
"""

from __future__ import annotations

import copy
import tomllib
from pathlib import Path

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
import pytest
from scipy.linalg import eigh

from mbs_gearbox.flex.checks import reduced_system
from mbs_gearbox.flex.reduced_body import add_to_mbs
from mbs_gearbox.flex.superelement import add_superelement, superelement
from mbs_gearbox.model import from_dict, load
from mbs_gearbox.parts.frame import model_frame
from mbs_gearbox.parts.housing import reduced_housing
from mbs_gearbox.record import read_mcap
from mbs_gearbox.simulate.operating_point import run_operating_point

MODEL = Path(__file__).resolve().parents[1] / "models" / "quickstart.toml"


@pytest.fixture(scope="module")
def housing():
    m = load(MODEL)
    _, centre, body, _ = reduced_housing(m, model_frame(m))
    return body, centre


def _mounted_hz(body, centre, formulation: str, free: bool = False) -> np.ndarray:
    mbs = exu.SystemContainer().AddSystem()
    ground = mbs.AddObject(eii.ObjectGround())
    if formulation == "linear":
        markers = add_superelement(mbs, body, position=tuple(centre)).markers
    else:
        markers = add_to_mbs(mbs, body, position=tuple(centre), show=False).markers
    if not free:
        for name, mk in markers.items():
            if name.startswith("mount_"):
                mg = mbs.AddMarker(
                    eii.MarkerBodyRigid(bodyNumber=ground, localPosition=list(centre + body.interfaces[name].centre))
                )
                mbs.AddObject(eii.CartesianSpringDamper(markerNumbers=[mg, mk], stiffness=[2e8, 3e8, 4e8]))
    mbs.Assemble()
    values, _ = mbs.ComputeODE2Eigenvalues()
    return np.sort(np.sqrt(np.abs(np.asarray(values))) / (2 * np.pi))


def test_mounted_frequencies_equal_the_ffrf_body(housing):
    body, centre = housing
    lin = _mounted_hz(body, centre, "linear")
    ffrf = _mounted_hz(body, centre, "ffrf")
    print("mounted housing, first 8 [Hz]: linear", lin[:8].round(2), "ffrf", ffrf[:8].round(2))
    # Exudyn linearises the FFRF body by numerical differentiation: ~1e-7 relative noise
    np.testing.assert_allclose(lin[:30], ffrf[:30], rtol=1e-6)


def test_free_superelement_has_six_rigid_modes_and_the_reduced_frequencies(housing):
    body, centre = housing
    hz = _mounted_hz(body, centre, "linear", free=True)
    M, K, _ = reduced_system(body)
    w2 = eigh(K, M, eigvals_only=True)
    ref = np.sort(np.sqrt(np.abs(w2))) / (2 * np.pi)
    assert np.all(hz[:6] < 1e-3 * hz[6])
    np.testing.assert_allclose(hz[6:30], ref[6:30], rtol=1e-7)


def test_component_damping_of_the_fixed_interface_modes(housing):
    body, _ = housing
    zeta = 0.03
    D = body.damping_matrix(zeta, basis="component")
    ns = body.n_static
    m = np.diag(body.mass_matrix)[ns:]
    w = np.sqrt(np.diag(body.stiffness_matrix)[ns:] / m)
    np.testing.assert_allclose(np.diag(D)[ns:], 2 * zeta * w * m, rtol=1e-10)
    assert np.count_nonzero(D[ns:, ns:] - np.diag(np.diag(D)[ns:])) == 0
    se = superelement(body, zeta)
    nf = se.n_fixed
    assert np.count_nonzero(se.damping[-nf:, -nf:]) == nf, "the eta block of the damping stays diagonal"


def _run(tmp_path, formulation: str, damping_basis_free: bool = False):
    d = tomllib.loads(MODEL.read_text())
    d = copy.deepcopy(d)
    d["housing"]["formulation"] = formulation
    d.setdefault("excitations", {})["harmonic_force"] = [
        {
            "name": "shaker",
            "point": "top_centre",
            "direction": [0.0, 0.0, 1.0],
            "frequencies": [1500.0],
            "amplitudes": [20.0],
        }
    ]
    res = run_operating_point(
        from_dict(d, path=str(MODEL)), duration=0.006, output=tmp_path / f"{formulation}.mcap", progress=False
    )
    return read_mcap(res.output)


def test_time_domain_matches_the_ffrf_body(tmp_path):
    lin, ffrf = _run(tmp_path, "linear"), _run(tmp_path, "ffrf")
    worst = 0.0
    for topic in (
        "/bearing/in_front/force",
        "/bearing/out_rear/force",
        "/mount/foot_1/force",
        "/housing/point/top_centre/velocity",
        "/housing/modal_velocities",
        "/mesh/mesh/dte",
    ):
        a, b = lin[topic].values, ffrf[topic].values
        assert a.shape == b.shape
        swing = np.abs(b - b.mean(0)).max()
        rel = np.abs(a - b).max() / swing
        worst = max(worst, rel)
        print(f"{topic}: max |linear - ffrf| / swing = {rel:.2e}")
    # the two differ by the damping basis (component vs free modes) and second-order frame terms
    assert worst < 1e-2
