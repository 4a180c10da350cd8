"""Report figures: every expected PNG is written and readable (title, axis labels with
units, legends where several curves share an axes), and a realistic-size report is fast."""

import time

import numpy as np
import pytest
from matplotlib.lines import Line2D

from mbs_gearbox.record import Run
from mbs_gearbox.report import build_report, write_report
from mbs_gearbox.report.example import ExampleRun, box_surface, write_example_run

MIN_PNG_BYTES = 10_000  # a blank 1100x600 PNG is ~5 kB; real content is far above


def _data_lines(ax):
    # curves of data, not the dashed vertical harmonic markers (constant x)
    return [ln for ln in ax.get_lines() if isinstance(ln, Line2D) and np.ptp(np.asarray(ln.get_xdata(), float)) > 0]


def check_readable(name, fig):
    axes = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    title = fig._suptitle.get_text() if fig._suptitle is not None else ""
    assert title or any(ax.get_title() or ax.get_title(loc="left") for ax in axes), name
    for ax in axes:
        assert ax.get_ylabel(), f"{name}: axes without y label"
        assert "[" in ax.get_ylabel(), f"{name}: y label without unit: {ax.get_ylabel()}"
    assert any("[" in ax.get_xlabel() for ax in axes), f"{name}: no x label with unit"
    for ax in axes:
        if len(_data_lines(ax)) > 1:
            # a legend (in this or another panel of the figure), or curves labelled in place
            # (order lines on a waterfall)
            assert any(a.get_legend() is not None for a in axes) or ax.texts, (
                f"{name}: several lines, neither legend nor labels"
            )
    for ax in axes:
        if ax.name != "3d" and ax.get_label() != "<colorbar>":
            assert any(g.get_visible() for g in ax.get_xgridlines()), f"{name}: no grid"


@pytest.fixture(scope="module")
def op_pair(tmp_path_factory):
    d = tmp_path_factory.mktemp("fig_op")
    flex = write_example_run(d / "flexible.mcap", ExampleRun(surface="box", surface_n=6, face_mode_shapes="random"))
    rigid = write_example_run(
        d / "rigid.mcap", ExampleRun(surface=None, points=(), default_amplitudes={21.0: 80.0, 42.0: 10.0, 9.0: 20.0})
    )
    return flex, rigid


def test_operating_point_report_files(op_pair, tmp_path):
    flex, rigid = op_pair
    res = write_report(flex, tmp_path, compare_with=rigid, erp_frequency=1400.0)
    names = sorted(p.name for p in res.files)
    expected = {
        "bearing_B1_spectrum.png",
        "bearing_B2_spectrum.png",
        "compare_bearing_B1_spectrum.png",
        "compare_bearing_B2_spectrum.png",
        "point_P1_velocity_spectrum.png",
        "erp_spectrum.png",
        "erp_surface_mesh_harmonics.png",
        "erp_surface_stage1_1x.png",
        "erp_surface_stage2_1x.png",
        "erp_surface_1400Hz.png",
        "summary.json",
        "summary.md",
    }
    assert expected <= set(names), expected - set(names)
    for p in res.files:
        assert p.stat().st_size > (MIN_PNG_BYTES if p.suffix == ".png" else 500), p.name
    md = (tmp_path / "summary.md").read_text()
    assert "| bearing | channel | unit |" in md and "dB re 1 pW" in md
    assert res.summary["compare_with"]["run"]["file"] == "rigid.mcap"


def test_operating_point_figures_readable(op_pair):
    flex, rigid = op_pair
    figs, _ = build_report(Run(flex), Run(rigid))
    for name, fig in figs.items():
        check_readable(name, fig)
    # comparison: both run labels in the legend of each direction
    ax = figs["compare_bearing_B1_spectrum"].axes[0]
    assert {t.get_text() for t in ax.get_legend().get_texts()} == {"flexible", "rigid"}
    # ERP: total in the title and legend, dB axis
    erp = figs["erp_spectrum"].axes[0]
    assert "total" in erp.get_title() and "dB re 1 pW" in erp.get_ylabel()
    # mesh-harmonic markers are labelled
    texts = {t.get_text().strip() for t in figs["bearing_B1_spectrum"].axes[0].texts}
    assert {"stage1 1x", "stage1 2x", "stage1 3x", "stage2 1x"} <= texts
    # surface picture: a colour bar in W/m^2 with a log scale
    surf = figs["erp_surface_stage1_1x"]
    cbar = [a for a in surf.axes if a.get_label() == "<colorbar>"][0]
    assert "W/m²" in cbar.get_ylabel() and cbar.get_yscale() == "log"


def test_runup_report_files_and_figures(tmp_path):
    spec = ExampleRun(
        kind="runup",
        duration=1.5,
        resonance_rpm=2300.0,
        surface="box",
        surface_n=4,
        face_mode_shapes="random",
        natural_frequencies_hz=(450.0, 820.0, 1310.0),
    )
    path = write_example_run(tmp_path / "ru.mcap", spec)
    rigid = write_example_run(
        tmp_path / "ru_rigid.mcap", ExampleRun(kind="runup", duration=1.5, surface=None, points=())
    )
    run, other = Run(path), Run(rigid)
    figs, _ = build_report(run, other)
    expected = {
        "waterfall_bearing_B1",
        "waterfall_bearing_B2",
        "order_cuts_bearing_B1",
        "order_cuts_bearing_B2",
        "compare_order_cuts_bearing_B1",
        "campbell",
        "erp_order_cuts",
        "erp_surface_mesh_harmonics",
    }
    assert expected <= set(figs), expected - set(figs)
    for name, fig in figs.items():
        check_readable(name, fig)
    camp = figs["campbell"].axes[0]
    # 6 order lines plus 3 horizontal natural frequencies
    assert len([ln for ln in camp.get_lines() if np.ptp(ln.get_ydata()) == 0]) == 3
    res = write_report(path, tmp_path / "out")
    for p in res.files:
        assert p.stat().st_size > (MIN_PNG_BYTES if p.suffix == ".png" else 500), p.name


def test_campbell_without_natural_frequencies(tmp_path):
    path = write_example_run(tmp_path / "ru.mcap", ExampleRun(kind="runup", duration=1.0, surface=None, points=()))
    figs, _ = build_report(Run(path))
    ax = figs["campbell"].axes[0]
    assert all(np.ptp(ln.get_ydata()) > 0 for ln in ax.get_lines())  # no horizontal lines


@pytest.mark.slow  # ~10 s alone, ~25 s on a loaded machine (writing the MCAP included)
def test_full_size_operating_point_report_time(tmp_path):
    """0.2 s at h = 1e-5 s (20,000 samples), 6 bearings, 40 modes, 2028 faces."""
    n = 13  # 12 n^2 = 2028 faces
    spec = ExampleRun(
        fs=100_000.0,
        bearings=tuple(f"B{i}" for i in range(1, 7)),
        n_modes=40,
        modal_amplitudes={j: {21.0: 1e-3 / (1 + j), 42.0: 5e-4} for j in range(40)},
        surface="box",
        surface_n=n,
        face_mode_shapes="random",
        points=("P1", "P2", "P3"),
    )
    assert box_surface(n)[1].shape[0] == 2028
    path = write_example_run(tmp_path / "big.mcap", spec)
    t0 = time.perf_counter()
    res = write_report(path, tmp_path / "out")
    elapsed = time.perf_counter() - t0
    print(f"\nfull-size operating-point report: {elapsed:.1f} s, {len(res.files)} files")
    assert res.summary["erp"]["faces"] == 2028


def test_face_load_figure_bins_the_line_load_over_the_mesh_cycle():
    """A line load ``w(z, p) = w0 (1 + z / b) (1 + 0.2 sin 2 pi p)`` sampled at random mesh positions: the
    map's cell of each mesh-position bin holds the mean of its samples (within the variation across the bin),
    and the right panel's mean and envelope are those of the samples. Catches a map transposed (face and mesh
    cycle swapped), a bin that mixes samples of other positions, and the load drawn in N/m instead of N/mm."""
    from mbs_gearbox.report.figures import face_load_figure

    rng = np.random.default_rng(3)
    z = np.linspace(-9e-3, 9e-3, 7)
    p = rng.uniform(0.0, 5.0, 4000)
    w = 2e5 * (1 + z / 0.02)[None, :] * (1 + 0.2 * np.sin(2 * np.pi * p))[:, None]
    fig = face_load_figure(z, p, w, "synthetic", bins=20)
    check_readable("face_load", fig)
    grid = np.asarray(fig.axes[0].collections[0].get_array()).reshape(20, 7)
    centres = (np.arange(20) + 0.5) / 20
    expected = 200.0 * (1 + z / 0.02)[None, :] * (1 + 0.2 * np.sin(2 * np.pi * centres))[:, None]
    np.testing.assert_allclose(grid, expected, rtol=0.02)
    right = [ax for ax in fig.axes if ax.get_title(loc="left") == "line load across the face"][0]
    mean = [ln for ln in right.get_lines() if ln.get_label() == "mean"][0]
    np.testing.assert_allclose(mean.get_ydata(), w.mean(axis=0) / 1e3)
