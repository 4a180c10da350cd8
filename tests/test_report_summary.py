"""Summary numbers of the NVH report against the known content of synthetic recordings.

The recordings are written with ``Recorder`` in the layout of ``docs/recording.md`` by
``mbs_gearbox.report.example`` from sums of cosines at mesh orders of a known input speed;
the expected values below come from that construction (amplitudes, means) and from closed
forms (RMS of a sum of sines, ERP of a uniformly vibrating surface), not from the report.
"""

import json

import numpy as np
import pytest

from mbs_gearbox.analysis import C_AIR, RHO_AIR
from mbs_gearbox.record import Run
from mbs_gearbox.record import topics as T
from mbs_gearbox.report import build_report, write_report
from mbs_gearbox.report.example import ExampleRun, write_example_run
from mbs_gearbox.report.quantities import MIN_POINTS, RPM_STEP, erp_spectrum, surface_spectrum

TWO_PI = 2 * np.pi
PLATE_AREA = 0.4 * 0.3  # plate_surface default size [m^2]


@pytest.fixture(scope="module")
def op_path(tmp_path_factory):
    # 2000 rpm for 0.2 s: 20/3 revolutions, so every order divisible by 3 (all mesh
    # harmonics of 21 and 9) falls exactly on a spectral line.
    return write_example_run(tmp_path_factory.mktemp("op") / "op.mcap", ExampleRun())


@pytest.fixture(scope="module")
def op_summary(op_path, tmp_path_factory):
    return write_report(op_path, tmp_path_factory.mktemp("op_out")).summary


def test_load_reads_layout(op_path):
    run = Run(op_path)
    assert run.kind == "operating_point" and not run.is_runup
    assert run.items(T.BEARING_FORCE) == ["B1", "B2"] and run.items(T.MESH_DTE) == ["stage1", "stage2"]
    assert run.items(T.HOUSING_POINT_VELOCITY) == ["P1"]
    k = run.kinematics
    assert k.input_shaft == "in" and k.meshes["stage1"].order == 21.0
    assert k.bearing_orders()["B1 BPFO"] == pytest.approx(3.1)
    assert run.surface.faces.shape == (200, 3)
    assert run.surface.total_area == pytest.approx(PLATE_AREA, rel=1e-12)
    assert run.input_speed() == pytest.approx(2000 * TWO_PI / 60, rel=1e-12)


def test_bearing_mean_rms_peak_to_peak_and_mesh_order_amplitudes(op_summary):
    spec = ExampleRun()
    amps = spec.default_amplitudes  # {21: 50, 42: 20, 63: 5, 9: 30} N on Fx, Fy, Fz
    for b in spec.bearings:
        for ch, mean in spec.force_mean.items():
            d = op_summary["bearings"][b][ch]
            # integer numbers of cycles of every tone: the mean is exact (round-off only)
            assert d["mean_N"] == pytest.approx(mean, abs=1e-9)
            # RMS of a sum of sines of distinct frequencies: sqrt(sum A^2 / 2)
            rms = np.sqrt(sum(a**2 for a in amps.values()) / 2)
            assert d["rms_fluctuation_N"] == pytest.approx(rms, rel=1e-9)
            # on-line tones with Hann: exact line, and the Hann transform of an on-line tone
            # vanishes at every other line, so nothing leaks: round-off tolerance
            assert d["amplitude_stage1_1x_N"] == pytest.approx(50.0, rel=1e-9)
            assert d["amplitude_stage1_2x_N"] == pytest.approx(20.0, rel=1e-9)
            assert d["amplitude_stage1_3x_N"] == pytest.approx(5.0, rel=1e-9)
            assert d["amplitude_stage2_1x_N"] == pytest.approx(30.0, rel=1e-9)
            assert d["amplitude_stage2_2x_N"] == pytest.approx(0.0, abs=1e-9)
            assert d["peak_to_peak_N"] <= 2 * sum(amps.values()) + 1e-9
        assert op_summary["bearings"][b]["Mx"]["mean_Nm"] == 0.0


def test_off_line_tone_amplitude_within_half_percent(tmp_path):
    # 0.21 s at 2000 rpm = 7 revolutions: order 21 is on line 147 but order 9 (line 63)
    # too; use 2010 rpm so that no order lands on a line (window-response interpolation).
    spec = ExampleRun(speed_rpm=2010.0, duration=0.21, surface=None, points=())
    s = build_report(Run(write_example_run(tmp_path / "o.mcap", spec)))[1]
    d = s["bearings"]["B1"]["Fy"]
    # interpolate_peak solves the Hann response exactly for an isolated tone; neighbours
    # >= 9 orders away leak < 0.1 % (Hann sidelobes fall 18 dB/octave)
    assert d["amplitude_stage1_1x_N"] == pytest.approx(50.0, rel=5e-3)
    assert d["amplitude_stage2_1x_N"] == pytest.approx(30.0, rel=5e-3)


def test_mesh_force_and_dte(op_summary):
    spec = ExampleRun()
    for pair, (mean, amp) in spec.mesh_dte.items():
        d = op_summary["meshes"][pair]
        k = spec.mesh_stiffness
        assert d["dte_mean_m"] == pytest.approx(mean, rel=1e-9)
        # the cosine is sampled at its maximum (t = 0) and at its minimum (28.6 samples per
        # cycle, 140 cycles: sample 100 hits the trough exactly for stage1, likewise stage2)
        assert d["dte_peak_to_peak_m"] == pytest.approx(2 * amp, rel=1e-9)
        assert d["force_mean_N"] == pytest.approx(k * mean, rel=1e-9)
        assert d["force_rms_fluctuation_N"] == pytest.approx(k * amp / np.sqrt(2), rel=1e-9)
        assert d["force_peak_N"] == pytest.approx(k * (mean + amp), rel=1e-9)


def test_erp_of_uniformly_vibrating_plate_closed_form(tmp_path):
    """Piston plate: v_n = V cos(w t) on every face, split half into the frame velocity vz
    and half into modal velocity qd0 (in phase), so the report must add them coherently.
    ERP = 1/2 rho c S V^2 (sigma = 1; seed paper 001, Zimmermann et al., eq. 5)."""
    v = 4e-3
    spec = ExampleRun(modal_amplitudes={0: {21.0: v / 2}}, frame_amplitudes={2: {21.0: v / 2}})
    path = write_example_run(tmp_path / "p.mcap", spec)
    s = write_report(path, tmp_path / "out").summary
    expected = 0.5 * RHO_AIR * C_AIR * PLATE_AREA * v**2
    # on-line tone: the 3 Hann lines hold exactly 1.5 x the tone power (= ENBW): round-off
    assert s["erp"]["total_W"] == pytest.approx(expected, rel=1e-9)
    h = s["erp"]["harmonics"]["stage1 1x"]
    assert h["erp_W"] == pytest.approx(expected, rel=1e-9)
    assert h["erp_dB_re_1pW"] == pytest.approx(10 * np.log10(expected / 1e-12), abs=1e-8)
    assert s["erp"]["harmonics"]["stage1 2x"]["erp_W"] == pytest.approx(0.0, abs=1e-12 * expected)
    # an independent time-domain check of the same number: rho c sum(A_i mean(v_i^2))
    run = Run(path)
    t, z = run.surface_velocity_inputs()
    vn = z @ run.surface.face_matrix.T
    assert RHO_AIR * C_AIR * np.mean(vn**2, axis=0) @ run.surface.areas == pytest.approx(expected, rel=1e-9)


def test_erp_total_off_line_tone(tmp_path):
    # 2010 rpm, 0.21 s: order 21 between lines. Parseval: the window's lines hold ENBW x
    # the tone power whatever the offset, up to the far sidelobes outside the summed
    # range (< 0.1 % for Hann); the tone sum uses +-2 lines (>= 99.5 % of the main lobe).
    v = 2e-3
    spec = ExampleRun(speed_rpm=2010.0, duration=0.21, modal_amplitudes={0: {21.0: v}})
    run = Run(write_example_run(tmp_path / "q.mcap", spec))
    es = erp_spectrum(surface_spectrum(run))
    expected = 0.5 * RHO_AIR * C_AIR * PLATE_AREA * v**2
    assert es.total == pytest.approx(expected, rel=1e-3)
    assert es.tone(21 * 2010 / 60) == pytest.approx(expected, rel=5e-3)


def test_band_table_rms(op_summary):
    bt = op_summary["bands"]["bearing_force"]
    sig = bt["signals"]["B1 Fx [N]"]
    nominal = bt["nominal_Hz"]
    # stage2 2x is absent; 600 Hz (none) and 700 Hz (stage1 1x, 50 N) are in the 630 Hz band
    # (562..708 Hz); all three Hann lines of each tone lie inside: exact band power
    assert sig["band_rms"][nominal.index(630.0)] == pytest.approx(50 / np.sqrt(2), rel=1e-9)
    assert sig["band_rms"][nominal.index(315.0)] == pytest.approx(30 / np.sqrt(2), rel=1e-9)
    # 1400 Hz (stage1 2x, 20 N) in the 1250 Hz band (1122..1413 Hz), its lines 1395..1405
    assert sig["band_rms"][nominal.index(1250.0)] == pytest.approx(20 / np.sqrt(2), rel=1e-9)
    assert sig["band_rms"][nominal.index(500.0)] == pytest.approx(0.0, abs=1e-9)
    total = np.sqrt(sum(np.square(sig["band_rms"])))
    assert total == pytest.approx(sig["rms_fluctuation"], rel=1e-9)


def test_summary_keys_carry_units(op_summary, tmp_path):
    def walk(d, path=""):
        for k, v in d.items():
            if isinstance(v, dict):
                yield from walk(v, f"{path}/{k}")
            elif isinstance(v, float) and not path.startswith("/run/operating_point"):
                yield f"{path}/{k}"

    unitless = [
        k
        for k in walk(op_summary)
        if not any(
            k.endswith(u)
            for u in (
                "_N",
                "_Nm",
                "_m",
                "_m_per_s",
                "_W",
                "_dB_re_1pW",
                "_Hz",
                "_rpm",
                "_s",
                "_m2",
                "/order",
                "rms_fluctuation",
            )
        )
    ]
    # band tables: signal RMS carries its unit in the signal name and in "unit"
    assert [k for k in unitless if "/bands/" not in k] == []
    json.dumps(op_summary, allow_nan=False)


@pytest.fixture(scope="module")
def runup(tmp_path_factory):
    # 1500 -> 3000 rpm in 3 s (500 rpm/s); every amplitude follows
    # 0.1 + exp(-((rpm - 2350)/200)^2), maximum 1.1 at 2350 rpm.
    spec = ExampleRun(kind="runup", duration=3.0, resonance_rpm=2350.0, natural_frequencies_hz=(450.0, 820.0))
    path = write_example_run(tmp_path_factory.mktemp("ru") / "ru.mcap", spec)
    return spec, write_report(path, tmp_path_factory.mktemp("ru_out")).summary


def _gain(rpm):
    return 0.1 + np.exp(-(((rpm - 2350.0) / 200.0) ** 2))


def test_runup_detected_and_order_cut_maximum(runup):
    """The rpm-step tracker finds a resonance of known speed and height: a wrong block speed (e.g. the
    speed at the block start instead of its mean) shifts the maximum by up to half a block (23 rpm), a
    wrong amplitude reading (no window correction, wrong order frequency) misses the height by far more
    than 1 %."""
    spec, s = runup
    assert s["run"]["kind"] == "runup"
    # block centres every 25 rpm: the best block lies within half a step of the peak
    for b in spec.bearings:
        for ch in ("Fx", "Fy", "Fz"):
            d = s["order_cuts"][f"{b} {ch}"]["stage1 1x"]
            assert abs(d["rpm_at_max"] - 2350.0) <= 0.5 * RPM_STEP + 0.5
            # a block spans 2 % of its speed (47 rpm at 2350 rpm): the Hann-weighted mean of a
            # Gaussian of 200 rpm width over it lies 0.2 % below its centre value; 1 % tolerance
            assert d["max_N"] == pytest.approx(50.0 * _gain(d["rpm_at_max"]), rel=1e-2)
            # 1500 -> 3000 rpm every 25 rpm, less the half blocks at the ends: far more than 50 points
            assert d["points"] >= MIN_POINTS


def test_runup_erp_order_cut_maximum(runup):
    spec, s = runup
    d = s["erp_order_cuts"]["stage1 1x"]
    assert abs(d["rpm_at_max"] - 2350.0) <= 0.5 * RPM_STEP + 0.5
    v = 2e-3 * _gain(d["rpm_at_max"])  # piston mode 0, 2e-3 peak at order 21
    # power ~ amplitude^2: twice the 1 % amplitude tolerance of the force cut
    assert d["max_W"] == pytest.approx(0.5 * RHO_AIR * C_AIR * PLATE_AREA * v**2, rel=2e-2)


def test_rigid_housing_has_no_erp_and_bad_input(tmp_path):
    path = write_example_run(tmp_path / "r.mcap", ExampleRun(surface=None, points=()))
    figs, s = build_report(Run(path))
    assert "erp" not in s and not any(n.startswith("erp") for n in figs)
    with pytest.raises(ValueError, match="mcap_path"):
        Run(tmp_path / "missing.mcap")
    with pytest.raises(ValueError, match="erp_frequency"):
        build_report(Run(write_example_run(tmp_path / "f.mcap", ExampleRun())), erp_frequency=1e6)


def test_start_skips_the_beginning(op_path, tmp_path):
    # from 0.05 s on: 5 revolutions remain at 2000 rpm, every mesh order still on a line
    s = write_report(op_path, tmp_path, start=0.05).summary
    assert s["run"]["analysed_from_s"] == 0.05
    assert s["run"]["duration_s"] == pytest.approx(0.15 - 1 / 20_000.0, rel=1e-9)
    assert s["bearings"]["B1"]["Fy"]["amplitude_stage1_1x_N"] == pytest.approx(50.0, rel=1e-9)
