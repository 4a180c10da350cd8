"""Conditioning of measured runs: crosstalk compensation, map, tacho, data checks."""

import numpy as np
import pytest

from mbs_gearbox.analysis import amplitude_spectrum
from mbs_gearbox.measured import (
    EXAMPLE_RING_MATRIX,
    Channel,
    MeasuredRun,
    UnitError,
    apply_compensation,
    check_pulses,
    condition,
    detect_pulses,
    find_clipping,
    load_compensation,
    parse_channel_map,
)

FS = 10_000.0


def _run(signals, fs=FS, source="test.csv"):
    """MeasuredRun from {name: (values in file unit, unit)}."""
    return MeasuredRun(
        {k: Channel.from_file_unit(k, v, u, source, sample_rate=fs) for k, (v, u) in signals.items()}, source
    )


def _runup(duration=4.0, rpm0=1000.0, rpm1=3500.0):
    t = np.arange(int(duration * FS)) / FS
    w0 = rpm0 * np.pi / 30
    a = (rpm1 - rpm0) * np.pi / 30 / duration
    return t, w0 * t + 0.5 * a * t**2


RING_TOML = f"""
[groups.ring_B1]
inputs = ["SG1", "SG2", "SG3"]
outputs = ["B1_Fx", "B1_Fy", "B1_Fz"]
input_unit = "mV/V"
output_unit = "kN"
matrix = {EXAMPLE_RING_MATRIX.tolist()}
"""

RING_CSV = """# group: ring_B1
# input_unit: mV/V
# output_unit: kN
output,SG1,SG2,SG3
B1_Fx,1.3303,0.0095,-0.0109
B1_Fy,-0.0054,1.3087,-0.0079
B1_Fz,0.0056,0.0374,1.6275
"""

MAP = {
    "tacho": {"channel": "tacho", "pulses_per_rev": 21, "shaft": "input"},
    "channels": {d: {"bearing": "B1", "direction": d[-2:], "unit": "kN"} for d in ("B1_Fx", "B1_Fy", "B1_Fz")},
}


@pytest.fixture
def ring_files(tmp_path):
    (tmp_path / "ring.toml").write_text(RING_TOML)
    (tmp_path / "ring.csv").write_text(RING_CSV)
    return tmp_path


def test_paper_matrix_units_and_files(ring_files):
    """Wegerer et al., ISMA 2018, eq. (1): K in kN per mV/V; in SI N per V/V."""
    (g_toml,) = load_compensation(ring_files / "ring.toml")
    (g_csv,) = load_compensation(ring_files / "ring.csv")
    np.testing.assert_array_equal(g_toml.matrix, g_csv.matrix)
    assert g_csv.inputs == ("SG1", "SG2", "SG3") and g_csv.name == "ring_B1"
    assert g_toml.matrix_si[0, 0] == pytest.approx(1.3303e6, rel=1e-12)
    assert g_toml.matrix_si[2, 1] == pytest.approx(0.0374e6, rel=1e-12)


def test_compensation_recovers_forces(ring_files):
    rng = np.random.default_rng(0)
    f_kn = rng.normal(0.0, 1.0, (3, 500))  # +-2 kN range of the ring (ibid., sec. 3.1)
    raw = np.linalg.solve(EXAMPLE_RING_MATRIX, f_kn)
    run = _run({f"SG{i + 1}": (raw[i], "mV/V") for i in range(3)})
    out = apply_compensation(run, load_compensation(ring_files / "ring.toml"))
    for i, d in enumerate(("B1_Fx", "B1_Fy", "B1_Fz")):
        ch = out.channel(d)
        assert (ch.unit, ch.source_unit) == ("N", "kN")
        np.testing.assert_allclose(ch.values, 1e3 * f_kn[i], rtol=1e-12, atol=1e-9)
    # without compensation the crosstalk is visible: SG1 * 1.3303 differs from Fx
    assert np.max(np.abs(1.3303 * raw[0] - f_kn[0])) > 1e-3


def test_compensation_unit_mismatch(ring_files):
    run = _run({f"SG{i + 1}": (np.zeros(10), "mV") for i in range(3)})
    with pytest.raises(UnitError, match=r"input channel 'SG1' is in 'mV'.*expects 'mV/V'"):
        apply_compensation(run, load_compensation(ring_files / "ring.toml"))


def test_tacho_angle_from_sine_pulses():
    t, theta = _runup()
    ch = Channel.from_file_unit("tacho", 5.0 * np.sin(21 * theta), "V", "x", sample_rate=FS)
    pulses = detect_pulses(ch)
    # rising zero crossings of sin(21 theta): theta_j = 2 pi j / 21, j = 1, 2, ...
    assert pulses.size == int(21 * theta[-1] / (2 * np.pi))
    p, issue = check_pulses(pulses, 21, "tacho")
    assert issue is None and np.array_equal(p, pulses)
    run = _run(
        {
            "B1_Fx": (np.zeros_like(t), "kN"),
            "B1_Fy": (np.zeros_like(t), "kN"),
            "B1_Fz": (np.zeros_like(t), "kN"),
            "tacho": (5 * np.sin(21 * theta), "V"),
        }
    )
    cond = condition(run, parse_channel_map(MAP))
    ref = np.interp(cond.time, t, theta) - 2 * np.pi / 21  # first pulse at j = 1
    # linear interpolation of a zero crossing of a sine sampled >= 8 times per period:
    # crossing error ~ (w h)^3 / 24 of a period -> well below 1e-3 rad
    assert np.max(np.abs(cond.angle - ref)) < 1e-3
    # the all-zero force channels are flagged as constant, the tacho is clean
    assert {i.kind for i in cond.issues} == {"clipping"}


def test_missing_pulses_flagged_and_bridged():
    t, theta = _runup()
    sig = 5.0 * np.sin(21 * theta)
    teeth = 21 * theta / (2 * np.pi)
    k1 = int(teeth[int(2.0 * FS)])
    # the sensor signal collapses to 5 % (below the hysteresis) for 8 teeth at ~2560 rpm,
    # from one falling zero crossing to another (no edge artefacts at rising crossings)
    gap = (teeth >= k1 + 0.5) & (teeth < k1 + 8.5)
    sig[gap] *= 0.05
    t_gap = t[gap][0], t[gap][-1]
    z = np.zeros_like(t)
    run = _run({"B1_Fx": (z, "kN"), "B1_Fy": (z, "kN"), "B1_Fz": (z, "kN"), "tacho": (sig, "V")})
    cond = condition(run, parse_channel_map(MAP))
    (issue,) = [i for i in cond.issues if i.kind == "missing_pulses"]
    ((a, b),) = issue.times
    # the gap runs from the last pulse before the dropout to the first after it
    assert a < t_gap[0] and t_gap[1] < b and b - a < 1.2 * (t_gap[1] - t_gap[0])
    assert "about 8 missing pulses in 1 gaps" in issue.message and f"{a:.4f}" in issue.message
    ref = np.interp(cond.time, t, theta) - 2 * np.pi / 21
    # bridged by equal spacing over 10 ms: acceleration error ~ alpha dt^2 / 8 ~ 8e-4 rad
    assert np.max(np.abs(cond.angle - ref)) < 5e-3


def test_nan_refused_or_filled():
    t, theta = _runup(1.0)
    fx = np.cos(2 * np.pi * 50 * t)
    fx[1234:1240] = np.nan
    z = np.zeros_like(t)
    run = _run(
        {
            "B1_Fx": (fx, "kN"),
            "B1_Fy": (z + 0.1, "kN"),
            "B1_Fz": (z - 0.1, "kN"),
            "tacho": (5 * np.sin(21 * theta), "V"),
        }
    )
    cmap = parse_channel_map(MAP)
    with pytest.raises(ValueError, match=r"'B1_Fx': 6 NaN/inf samples at 0\.1234-0\.1239 s"):
        condition(run, cmap)
    cond = condition(run, cmap, fill_nan="interpolate")
    (issue,) = [i for i in cond.issues if i.kind == "nan"]
    assert issue.channel == "B1_Fx" and "filled" in issue.message
    i = np.searchsorted(cond.time, t[1236])
    assert np.isfinite(cond.signals["bearing B1 Fx"]).all()
    # linear fill of a 50 Hz cosine over 0.7 ms: error <= (w dt)^2 / 8 of 1 kN
    assert cond.signals["bearing B1 Fx"][i] == pytest.approx(
        1e3 * np.cos(2 * np.pi * 50 * t[1236]), abs=1e3 * (2 * np.pi * 50 * 7e-4) ** 2 / 8 + 1e-9
    )


def test_clipping_detection():
    t = np.arange(20_000) / FS
    rng = np.random.default_rng(2)
    clean = np.sin(2 * np.pi * 1900 * t) + 0.01 * rng.standard_normal(t.size)
    ch = Channel.from_file_unit("SG3", clean, "mV/V", "x", sample_rate=FS)
    assert find_clipping(ch) is None  # no false alarm on a noisy tone at 5 samples/period
    clipped = Channel.from_file_unit("SG3", np.clip(clean, -2, 0.8), "mV/V", "x", sample_rate=FS)
    issue = find_clipping(clipped)
    assert issue.kind == "clipping" and "max 0.0008 V/V" in issue.message
    flat = Channel.from_file_unit("SG3", np.zeros(100), "mV/V", "x", sample_rate=FS)
    assert "constant" in find_clipping(flat).message


def test_map_unit_mismatch_names_file_channel_unit():
    t, theta = _runup(0.5)
    z = np.zeros_like(t)
    run = _run(
        {"B1_Fx": (z, "m/s^2"), "B1_Fy": (z, "kN"), "B1_Fz": (z, "kN"), "tacho": (5 * np.sin(21 * theta), "V")},
        source="rig/run7.csv",
    )
    with pytest.raises(
        UnitError,
        match=r"rig/run7\.csv, channel 'B1_Fx': unit 'm/s\^2' is "
        r"a acceleration unit.*bearing B1 Fx as 'kN'",
    ):
        condition(run, parse_channel_map(MAP))
    run = _run(
        {"B1_Fx": (z, "N"), "B1_Fy": (z, "kN"), "B1_Fz": (z, "kN"), "tacho": (5 * np.sin(21 * theta), "V")},
        source="rig/run7.csv",
    )
    with pytest.raises(UnitError, match=r"'B1_Fx': the file gives unit 'N', the map"):
        condition(run, parse_channel_map(MAP))


def test_sign_calibration_offset_resampling_speed_channel():
    t = np.arange(int(2.0 * FS)) / FS
    f = 300.0 + 50.0 * np.cos(2 * np.pi * 730.0 * t)  # N, static preload + a tone
    cmap = parse_channel_map(
        {
            "speed": {"channel": "n", "shaft": "input"},
            "channels": {"F": {"bearing": "B1", "direction": "Fz", "unit": "N", "sign": -1, "calibration": 1.25}},
        }
    )
    run = _run({"F": (-f / 1.25, "N"), "n": (np.full(t.size, 1200.0), "rpm")})
    cond = condition(run, cmap, remove_offset=True, resample_to=25_600.0)
    x = cond.signals["bearing B1 Fz"]
    assert cond.sample_rate == 25_600.0 and x.size == 2 * 25_600
    # preload of 300 N removed before resampling; what is left is the FIR's edge
    # transient on the tone (a few samples at both ends)
    assert abs(np.mean(x)) < 1e-3
    spec = amplitude_spectrum(x, cond.sample_rate, "hann")
    # 730 Hz sits on a line of the 2 s record; resample_poly's FIR passband ripple is
    # far below 0.1 % at 730 Hz
    assert abs(spec.values[1460]) == pytest.approx(50.0, rel=1e-3)
    np.testing.assert_allclose(cond.angle, 1200 * np.pi / 30 * (cond.time - cond.time[0]), rtol=1e-9, atol=1e-9)
