"""Spectra against closed forms: sine amplitudes, Parseval, window ENBW (Harris 1978)."""

import numpy as np
import pytest

from mbs_gearbox.analysis import amplitude_spectrum, enbw, harmonic_amplitudes, interpolate_peak, psd

FS = 8192.0
N = 8192  # 1 s record -> 1 Hz lines
T = np.arange(N) / FS
# (frequency on a line [Hz], peak amplitude, phase); tones >= 20 lines apart so that the
# widest window used (flattop, main lobe +-5 lines) sees no neighbour leakage
TONES = [(100.0, 1.0, 0.3), (437.0, 0.25, -1.0), (1200.0, 0.05, 2.0)]
WINDOWS = ["boxcar", "hann", "flattop", "blackmanharris", "hamming"]


def _sines(tones, t=T):
    return sum(a * np.cos(2 * np.pi * f * t + p) for f, a, p in tones)


@pytest.mark.parametrize("window", WINDOWS)
@pytest.mark.parametrize("scaling", ["peak", "rms"])
def test_sum_of_sines_on_lines(window, scaling):
    s = amplitude_spectrum(_sines(TONES), FS, window, scaling)
    assert s.resolution == 1.0
    factor = 1.0 if scaling == "peak" else 1.0 / np.sqrt(2.0)
    for f, a, p in TONES:
        k = int(f)
        # tolerance 0.5 % (brief); for line-centred tones the only error is leakage of
        # the other tones' side lobes
        assert abs(s.amplitude[k] - a * factor) <= 5e-3 * a * factor
    if window == "boxcar":  # phase of cos at t=0 is recovered exactly on a line
        assert np.angle(s.values[100]) == pytest.approx(0.3, abs=1e-9)


@pytest.mark.parametrize("window", WINDOWS)
@pytest.mark.parametrize("scaling", ["peak", "rms"])
def test_sum_of_sines_between_lines_interpolated(window, scaling):
    tones = [(100.37, 1.0, 0.3), (437.81, 0.25, -1.0), (1200.5, 0.05, 2.0)]
    s = amplitude_spectrum(_sines(tones), FS, window, scaling)
    factor = 1.0 if scaling == "peak" else 1.0 / np.sqrt(2.0)
    for f, a, _ in tones:
        amp, f_est = interpolate_peak(s, f, N)
        assert abs(amp - a * factor) <= 5e-3 * a * factor, (f, amp)
        assert abs(f_est - f) < 0.05  # 5 % of a line


def test_flattop_reads_off_line_tones_without_interpolation():
    # flattop scalloping loss is ~0.01 dB (0.1 %) at half a line offset, its worst case
    s = amplitude_spectrum(np.cos(2 * np.pi * 300.5 * T), FS, "flattop", "peak")
    assert abs(s.amplitude[300] - 1.0) < 5e-3


def test_parseval_rectangular_exact():
    x = np.random.default_rng(0).standard_normal(2**16) + 0.3
    p = psd(x, FS, "boxcar", nperseg=4096, overlap=0.0)
    # with a rectangular window and no overlap the Welch sum is exactly the mean of the
    # segment mean squares, i.e. the mean square of x (round-off only)
    assert np.sum(p.values) * p.resolution == pytest.approx(np.mean(x**2), rel=1e-12)
    assert p.n_averages == 16


def test_parseval_hann_overlap_variance():
    rng = np.random.default_rng(1)
    n = 2**20
    t = np.arange(n) / FS
    x = 2.0 + 0.7 * rng.standard_normal(n) + 1.5 * np.cos(2 * np.pi * 333.3 * t)
    p = psd(x, FS, "hann", nperseg=8192, overlap=0.5, detrend="constant")
    # detrended PSD integrates to the variance 0.49 + 1.5^2/2; the windowed-segment
    # estimate scatters by ~sqrt(2/n_eff) ~ 0.2 % for ~250 segments: 1 % tolerance
    assert np.sum(p.values) * p.resolution == pytest.approx(np.var(x), rel=1e-2)
    assert np.var(x) == pytest.approx(0.49 + 1.125, rel=1e-2)


@pytest.mark.parametrize(
    "window,bins", [("boxcar", 1.00), ("hann", 1.50), ("hamming", 1.36), ("blackman", 1.73), ("blackmanharris", 2.00)]
)
def test_enbw_harris_table(window, bins):
    # F. J. Harris, "On the use of windows for harmonic analysis with the discrete
    # Fourier transform", Proc. IEEE 66(1), 1978, Table 1 (ENBW in bins, 2 decimals)
    assert enbw(window, 4096, fs=4096.0) == pytest.approx(bins, abs=0.006)
    s = amplitude_spectrum(np.ones(4096), 4096.0, window)
    assert s.enbw_lines == pytest.approx(bins, abs=0.006)


def test_line_power_conserves_tone_power():
    # a windowed tone leaks over several lines; line_power must still sum to A^2/2
    x = 0.8 * np.cos(2 * np.pi * 211.3 * T)
    for window in ["hann", "flattop", "boxcar"]:
        s = amplitude_spectrum(x, FS, window, "rms")
        # 1e-3: the slowly decaying rectangular leakage partly folds at DC/Nyquist
        assert np.sum(s.line_power()) == pytest.approx(0.32, rel=1e-3)


def test_harmonic_amplitudes_exact_and_interpolated():
    speed = 2 * np.pi * 25.0  # 25 rev/s: a 1 s record holds 25 whole revolutions
    x = 1.0 * np.cos(37 * speed * T) + 0.3 * np.cos(74 * speed * T + 1.0)
    a = harmonic_amplitudes(x, FS, speed, [37, 74], window="boxcar", method="exact")
    assert a == pytest.approx([1.0, 0.3], rel=1e-9)
    speed2 = 2 * np.pi * 25.37  # not whole revolutions -> interpolation
    x2 = 1.0 * np.cos(37 * speed2 * T) + 0.3 * np.cos(74 * speed2 * T + 1.0)
    a2 = harmonic_amplitudes(x2, FS, speed2, [37, 74], window="hann", scaling="rms")
    assert a2 == pytest.approx(np.array([1.0, 0.3]) / np.sqrt(2), rel=5e-3)
    with pytest.raises(ValueError, match="exact"):
        harmonic_amplitudes(x2, FS, speed2, [37], method="exact")


def test_bad_arguments():
    with pytest.raises(ValueError, match="scaling"):
        amplitude_spectrum(T, FS, "hann", "dB")
    with pytest.raises(ValueError, match="fs"):
        psd(T, -1.0)
