"""Studies with the real Exudyn simulator: shared housing cache, a 2-point study on a local cluster."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.model import load
from mbs_gearbox.parts import derive, prepare
from mbs_gearbox.record import read_mcap
from mbs_gearbox.studies.results import is_complete
from mbs_gearbox.studies.runner import run_study, warm_caches
from mbs_gearbox.studies.spec import spec_from_args

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "quickstart.toml"


def test_prepare_builds_the_housing_body_the_simulator_then_loads(tmp_path, monkeypatch):
    from mbs_gearbox.mbs import build_gearbox
    from mbs_gearbox.mbs.drive import SpeedProfile

    monkeypatch.setenv("MBS_GEARBOX_CACHE", str(tmp_path / "cache"))
    model = load(MODEL)
    info = warm_caches(model, rigid_housing=False)
    assert info["housing_cache_hit"] is False
    entries = {p: p.stat().st_mtime_ns for p in (tmp_path / "cache").iterdir()}
    assert len(entries) == 2  # <key>.npz + <key>.json
    gb = build_gearbox(prepare(model, 100.0, 2000.0), rigid_housing=False, profile=SpeedProfile(2000 * math.pi / 30))
    assert gb.housing.part.cache_hit, "the simulator must load the body the prepare task built"
    assert all(p.stat().st_mtime_ns == t for p, t in entries.items())  # the body not rebuilt
    # what the build added are the bearings' stiffness maps (they depend on the static state of the load)
    added = [p for p in (tmp_path / "cache").glob("*.npz") if p not in entries]
    assert len(added) == len(model.bearings)
    for p in added:
        with np.load(p) as a:
            assert sorted(a.files) == ["lower", "provenance", "upper", "values"]


def test_two_point_study_with_the_simulator(tmp_path, monkeypatch):
    monkeypatch.setenv("MBS_GEARBOX_CACHE", str(tmp_path / "cache"))
    torque = 100.0
    spec = spec_from_args(
        MODEL, speeds="1500,2500", torques=str(torque), output=tmp_path / "study", duration=0.004, rigid_housing=True
    )
    res = run_study(spec, n_workers=2, progress=False)
    assert [r["status"] for r in res.rows] == ["ok", "ok"], [r["error"] for r in res.rows]
    rb2 = derive(load(MODEL)).pairs[0].r_b_driven
    for r in res.rows:
        path = spec.output / r["mcap"]
        assert is_complete(path)
        force = read_mcap(path)["/mesh/mesh/dte"].channel("force")
        # Static equilibrium of the driven gear: mean mesh force = T_out / r_b2 (no losses). Over the
        # ~3-5 mesh periods recorded, the mesh-stiffness ripple (about +-8 % here) leaves the mean
        # within a few percent; 5 % tolerance.
        assert np.mean(force) == pytest.approx(torque / rb2, rel=0.05)
        assert r["results"]["mesh.mesh.force.h1"] > 0
        assert r["results"]["bearing_force_rms_max"] > 0
