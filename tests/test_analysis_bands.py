"""A-weighting against IEC 61672-1 and bands against IEC 61260-1."""

import numpy as np
import pytest

from mbs_gearbox.analysis import (
    a_weighting,
    amplitude_spectrum,
    band_power,
    band_table,
    fractional_octave_bands,
    level,
    psd,
)

# IEC 61672-1:2013, Table 3: A-weighting (design goal, dB) at the nominal frequencies;
# the table is computed at the exact base-10 frequencies 1000 * 10^(n/10) and rounded
# to 0.1 dB.
IEC61672_TABLE3_A = {
    10: -70.4,
    20: -50.5,
    31.5: -39.4,
    50: -30.2,
    63: -26.2,
    100: -19.1,
    125: -16.1,
    250: -8.6,
    500: -3.2,
    1000: 0.0,
    2000: 1.2,
    2500: 1.3,
    4000: 1.0,
    8000: -1.1,
    10000: -2.5,
    16000: -6.6,
    20000: -9.3,
}
# IEC 61260-1:2014 Annex E: nominal one-third-octave mid-band frequencies, 25 Hz-20 kHz
IEC61260_NOMINAL_THIRDS = [
    25,
    31.5,
    40,
    50,
    63,
    80,
    100,
    125,
    160,
    200,
    250,
    315,
    400,
    500,
    630,
    800,
    1000,
    1250,
    1600,
    2000,
    2500,
    3150,
    4000,
    5000,
    6300,
    8000,
    10000,
    12500,
    16000,
    20000,
]


def test_a_weighting_iec61672_table3():
    nominal = np.array(list(IEC61672_TABLE3_A), float)
    exact = 1000.0 * 10 ** (np.round(10 * np.log10(nominal / 1000.0)) / 10)
    got = a_weighting(exact)
    # 0.05 dB: the table rounds to 0.1 dB
    assert got == pytest.approx(list(IEC61672_TABLE3_A.values()), abs=0.05 + 1e-9)
    # brief: 100 Hz -19.1 dB and 1 kHz 0.0 dB within 0.1 dB at the plain frequencies
    assert a_weighting([100.0, 1000.0]) == pytest.approx([-19.1, 0.0], abs=0.1)


def test_third_octave_centres_iec61260():
    b = fractional_octave_bands(25.0, 20000.0, 3)
    assert b.nominal.tolist() == IEC61260_NOMINAL_THIRDS
    # base-10 system: exact mid-band f_m = 1000 * G^(x/3), G = 10^(3/10) (eq. 1-2);
    # band edges f_m * G^(-+1/6) (eq. 3-4)
    x = np.arange(-16, 14)
    g = 10**0.3
    assert b.center == pytest.approx(1000.0 * g ** (x / 3), rel=1e-12)
    assert b.lower == pytest.approx(b.center * g ** (-1 / 6), rel=1e-12)
    assert b.upper == pytest.approx(b.center * g ** (1 / 6), rel=1e-12)
    # nominal values are the exact ones rounded (within 1.8 % here, e.g. 31.5 vs 31.62)
    assert np.max(np.abs(b.nominal / b.center - 1)) < 0.02
    octave = fractional_octave_bands(25.0, 20000.0, 1)
    assert octave.nominal.tolist() == [31.5, 63, 125, 250, 500, 1000, 2000, 4000, 8000, 16000]


def test_band_level_of_tones_and_a_weighting():
    fs, n = 32768.0, 32768
    t = np.arange(n) / fs
    x = 2.0 * np.cos(2 * np.pi * 1000 * t) + 0.5 * np.cos(2 * np.pi * 100 * t)
    b = fractional_octave_bands(20.0, 10000.0)
    s = amplitude_spectrum(x, fs, "hann", "peak")
    p = band_power(s, b)
    i1k, i100 = list(b.nominal).index(1000), list(b.nominal).index(100)
    # a tone's mean square A^2/2 ends up in its band; exact for a line-centred Hann tone
    assert p[i1k] == pytest.approx(2.0, rel=1e-9)
    assert p[i100] == pytest.approx(0.125, rel=1e-9)
    assert np.sum(p) == pytest.approx(2.125, rel=1e-9)
    pa = band_power(s, b, weighting="A")
    assert level(pa[i100], 1.0) - level(p[i100], 1.0) == pytest.approx(-19.1, abs=0.1)
    assert level(pa[i1k], 1.0) - level(p[i1k], 1.0) == pytest.approx(0.0, abs=0.1)


def test_band_power_of_noise_matches_variance():
    rng = np.random.default_rng(2)
    fs, n = 48000.0, 2**18
    x = rng.standard_normal(n)
    b = fractional_octave_bands(20.0, 20000.0)
    in_range = (b.lower[0], b.upper[-1])
    # white noise: share of the variance in [f_lo, f_hi) is (f_hi - f_lo) / (fs / 2)
    share = (in_range[1] - in_range[0]) / (fs / 2)
    for spec in (amplitude_spectrum(x, fs, "hann", "rms"), psd(x, fs, "hann", 4096)):
        total = np.sum(band_power(spec, b))
        # ~1e5 lines of chi^2(2) scatter: < 1 % (3 sigma), 2 % tolerance
        assert total == pytest.approx(share * np.var(x), rel=2e-2)


def test_band_table_rms_and_peak():
    fs, n = 8192.0, 8192
    t = np.arange(n) / fs
    sig = {"a": 3.0 * np.cos(2 * np.pi * 500 * t), "b": 0.1 * np.cos(2 * np.pi * 2000 * t)}
    b = fractional_octave_bands(100.0, 4000.0)
    tab = band_table(sig, fs, b)
    assert tab.rms == pytest.approx([3.0 / np.sqrt(2), 0.1 / np.sqrt(2)], rel=1e-12)
    assert tab.peak == pytest.approx([3.0, 0.1], rel=1e-12)
    i500, i2k = list(b.nominal).index(500), list(b.nominal).index(2000)
    assert tab.band_rms[i500] == pytest.approx([3.0 / np.sqrt(2), 0.0], abs=1e-9)
    assert tab.band_peak[i2k] == pytest.approx([0.0, 0.1], abs=1e-9)


def test_bad_arguments():
    with pytest.raises(ValueError, match="fraction"):
        fractional_octave_bands(20, 20000, 6)
    with pytest.raises(ValueError, match="frequency"):
        a_weighting([-1.0])
