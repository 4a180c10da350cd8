"""Study figures drawn from index rows with known values (maps over speed x torque, sensitivities)."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.collections import QuadMesh

from mbs_gearbox.studies.figures import map_figure, sensitivity_figure, study_figures
from mbs_gearbox.studies.spec import spec_from_args

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "quickstart.toml"
KEY = "mesh.mesh.force.h1"
P = "gear_pairs[mesh].damping_ratio"


def _value(speed: float, torque: float, damping: float | None) -> float:
    # a known field: linear in speed and torque, and -300 % per unit damping from the model's 0.05
    d = 0.05 if damping is None else damping
    return speed * torque / 1e4 * (1.0 - 3.0 * (d - 0.05))


def _rows(design: str, fail: tuple[float, float] | None = None) -> list[dict]:
    spec = spec_from_args(
        MODEL, speeds="1000:3000:1000", torques="50,100", vary=[f"{P}=0.02,0.1,0.2"], output="o", design=design
    )
    rows = []
    for p in spec.points():
        d = dict(p.variation).get(P)
        failed = fail == (p.speed_rpm, p.torque) and not p.variation
        rows.append(
            {
                "id": p.id,
                "kind": p.kind,
                "variant": p.variant_id,
                "parameters": p.parameters,
                "status": "failed" if failed else "ok",
                "error": "boom" if failed else "",
                "results": {} if failed else {KEY: _value(p.speed_rpm, p.torque, d)},
            }
        )
    return rows


def test_map_cells_hold_the_values_with_labelled_axes():
    rows = _rows("one_at_a_time", fail=(2000.0, 100.0))
    fig = map_figure(rows, KEY)
    ax = fig.axes[0]
    mesh = next(c for c in ax.collections if isinstance(c, QuadMesh))
    z = np.ma.filled(mesh.get_array().reshape(2, 3), np.nan)
    expected = np.array([[_value(s, t, None) for s in (1000, 2000, 3000)] for t in (50, 100)])
    expected[1, 1] = np.nan  # the failed point is an empty cell ...
    np.testing.assert_allclose(z, expected)
    assert ax.get_xlabel() == "input speed [rpm]" and ax.get_ylabel() == "output torque [N m]"
    assert fig.axes[1].get_ylabel() == f"{KEY} [N]"  # the colour bar
    assert "[N]" in ax.get_title()
    cross = [ln for ln in ax.lines if ln.get_label() == "failed"][0]  # ... crossed out
    assert list(cross.get_xdata()) == [2000.0] and list(cross.get_ydata()) == [100.0]
    plt.close(fig)


@pytest.mark.parametrize("design", ["one_at_a_time", "factorial"])
def test_sensitivity_shows_the_relative_change(design):
    rows = _rows(design)
    fig = sensitivity_figure(rows, KEY, baseline={P: 0.05})
    ax = fig.axes[0]
    mean = next(ln for ln in ax.lines if ln.get_label().startswith("mean"))
    x = np.asarray(mean.get_xdata())
    ref = 0.05 if design == "one_at_a_time" else 0.02  # model as it is, else the smallest value
    # key = c(op) (1 - 3 (d - 0.05)): the change against the reference is the same at every point
    expected = 100.0 * ((1 - 3 * (x - 0.05)) / (1 - 3 * (ref - 0.05)) - 1)
    np.testing.assert_allclose(mean.get_ydata(), expected, rtol=1e-12, atol=1e-12)
    assert ax.get_xlabel() == f"{P} [-]" and ax.get_ylabel() == f"change of {KEY} [%]"
    plt.close(fig)


def test_study_figures_writes_pngs(tmp_path):
    rows = _rows("one_at_a_time")
    (tmp_path / "index.json").write_text(
        json.dumps({"study": {"model": str(MODEL), "variations": {P: [0.02, 0.1, 0.2]}}, "points": rows})
    )
    paths = study_figures(tmp_path)
    # a map per variant (4, the default limit) and one sensitivity figure for the one key
    assert len(paths) == 5 and all(p.suffix == ".png" and p.stat().st_size > 10_000 for p in paths)
    assert (plt.imread(paths[0]).shape[2]) in (3, 4)
