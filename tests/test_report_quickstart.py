"""The report of the quick start's run-up, simulated (rigid housing, to keep it short): its Campbell diagram
shows the coupled modes below the solver's maximum frequency, its order cuts have at least 50 points each;
a 0.3 s run-up (6667 rpm/s) is too fast for the stated resolution and says so, in the figures and in
``summary.md``, instead of leaving them empty.

Reference for the modes: the undamped eigenvalues of the linearised gearbox at rest (``scipy.linalg.eigh``
of ``K, M``; ``tests/test_frequency_modes.py`` holds those against Exudyn's own eigenvalues of the
time-domain assembly). The modes the run recorded (at speed, with damping) lie within a few per cent of them;
the count below the maximum frequency is the same but for a mode that damping or speed moves across it.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import eigh

import mbs_gearbox as mg
from mbs_gearbox.frequency import linear_model
from mbs_gearbox.record import Run
from mbs_gearbox.report import build_report

pytestmark = pytest.mark.slow  # two short run-ups of the quick start (rigid housing): ~40 s


@pytest.fixture(scope="module")
def runups(tmp_path_factory):
    d = tmp_path_factory.mktemp("qs_runup")
    model = mg.load("models/quickstart.toml")
    normal = mg.runup(model, rigid_housing=True, output=d / "runup.mcap").output  # the model's 1000 -> 3000 rpm, 0.5 s
    fast = mg.runup(model, time=0.3, rigid_housing=True, output=d / "runup_03.mcap").output
    return model, normal, fast


def _mode_curves(ax):
    # the mode lines of the Campbell diagram: coloured by type, with one point per recorded speed
    return [ln for ln in ax.get_lines() if ln.get_marker() == "." and np.ptp(np.asarray(ln.get_xdata(), float)) > 0]


def test_quickstart_runup_campbell_has_the_coupled_modes(runups):
    model, path, _ = runups
    fmax = model.solver.max_frequency
    figs, summary = build_report(Run(path))
    ax = figs["campbell"].axes[0]
    curves = _mode_curves(ax)
    lm = linear_model(model, rigid_housing=True)
    f_ref = np.sqrt(np.abs(eigh(lm.K, lm.M, eigvals_only=True))) / (2 * np.pi)
    below = f_ref[(f_ref > 1.0) & (f_ref <= fmax)]
    near = np.sum(np.abs(f_ref - fmax) < 0.05 * fmax)
    assert abs(len(curves) - below.size) <= near, (len(curves), below)
    assert below.size >= 5
    # each mode curve at the lowest speed lies near a reference frequency (gyroscopic and damping shifts < 5 %)
    f0 = np.array([np.asarray(c.get_ydata(), float)[0] for c in curves])
    assert np.all(np.min(np.abs(f0[:, None] / below[None, :] - 1.0), axis=1) < 0.05), (f0, below)
    assert ax.get_ylim()[1] == pytest.approx(fmax)
    # the crossings are drawn and listed
    assert any(ln.get_label() == "crossings" for ln in ax.get_lines())
    assert summary["modes"]["crossings"]
    assert not summary.get("warnings"), summary.get("warnings")


def test_quickstart_runup_order_cuts_have_50_points(runups):
    _, path, _ = runups
    figs, summary = build_report(Run(path))
    for sig, per in summary["order_cuts"].items():
        for order in ("mesh 1x", "mesh 2x", "mesh 3x"):
            assert per[order]["points"] >= 50, (sig, order, per[order])
    ax = figs["order_cuts_bearing_in_front"].axes[0]
    line = next(ln for ln in ax.get_lines() if ln.get_label() == "mesh 1x")
    assert line.get_marker() not in ("", "None") and np.isfinite(np.asarray(line.get_ydata(), float)).sum() >= 50
    assert "dB re 1 N" in ax.get_ylabel()


def test_short_runup_warns_instead_of_empty_figures(runups, tmp_path):
    _, _, path = runups
    res = mg.report(path, tmp_path)
    md = (tmp_path / "summary.md").read_text()
    assert "**warning**" in md and "too fast for the stated resolution" in md
    figs, summary = build_report(Run(path))
    fig = figs["order_cuts_bearing_in_front"]
    assert any("warning" in t.get_text() for t in fig.texts)
    # not empty: the mesh orders are still tracked where the blocks resolve them
    ax = fig.axes[0]
    line = next(ln for ln in ax.get_lines() if ln.get_label() == "mesh 1x")
    assert np.isfinite(np.asarray(line.get_ydata(), float)).sum() >= 25
    assert any(p.name == "order_cuts_bearing_in_front.png" for p in res.files)
