"""A-weighting (IEC 61672-1) and octave / one-third-octave bands (IEC 61260-1).

Both come from pyfar (``pyfar.constants``): the A-weighting curve is the closed form of
IEC 61672-1:2013 Annex E (eq. E.6, pole frequencies f1..f4, A1000 = -2.000 dB); band
centres are the exact base-10 centres ``1000 * G^(x/b)``, ``G = 10^(3/10)`` (IEC
61260-1:2014 eq. 1-3) with the standard's nominal labels.

Band levels are formed from spectra ("spectral synthesis"): a line belongs to the band
with ``f_lower <= f < f_upper`` of the exact edges; its mean-square contribution is
``Spectrum.line_power()``, so tones and noise both come out right. This is not a
time-domain filter bank (no filter skirts): tones close to an edge are not split.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import pyfar.constants as pfc

from .spectra import Spectrum, amplitude_spectrum


def a_weighting(frequency: np.ndarray) -> np.ndarray:
    """A-weighting [dB] at ``frequency`` [Hz] (IEC 61672-1:2013, Annex E, eq. E.6).

    >>> [round(float(a), 1) for a in a_weighting([100.0, 1000.0])]
    [-19.1, 0.0]
    """
    f = np.asarray(frequency, dtype=float)
    if np.any(f < 0):
        raise ValueError("frequency must be >= 0 Hz")
    with np.errstate(divide="ignore"):
        return pfc.frequency_weighting_curve("A", f)


@dataclass(frozen=True)
class Bands:
    """Fractional-octave bands.

    Attributes
    ----------
    nominal : ndarray
        Nominal mid-band frequencies [Hz] (labels), IEC 61260-1 Annex E.
    center : ndarray
        Exact mid-band frequencies [Hz].
    lower, upper : ndarray
        Exact band-edge frequencies [Hz].
    fraction : int
        1 (octave) or 3 (one-third octave).
    """

    nominal: np.ndarray
    center: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    fraction: int


def fractional_octave_bands(f_min: float = 20.0, f_max: float = 20_000.0, fraction: int = 3) -> Bands:
    """Octave (``fraction=1``) or one-third-octave (``fraction=3``) bands in a range.

    Bands whose nominal centre lies in ``[f_min, f_max]`` (10 Hz .. 20 kHz for nominal
    labels).

    >>> fractional_octave_bands(90.0, 1100.0).nominal.tolist()
    [100.0, 125.0, 160.0, 200.0, 250.0, 315.0, 400.0, 500.0, 630.0, 800.0, 1000.0]
    """
    if fraction not in (1, 3):
        raise ValueError(f"fraction must be 1 or 3, got {fraction}")
    if not 0 < f_min < f_max:
        raise ValueError(f"need 0 < f_min < f_max, got {f_min}, {f_max}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # pyfar warns outside 10 Hz..20 kHz
        nominal = pfc.fractional_octave_frequencies_nominal(fraction, (f_min, f_max))
        center, lower, upper = pfc.fractional_octave_frequencies_exact(fraction, (f_min, f_max))
    keep_n = (nominal >= f_min) & (nominal <= f_max)
    # exact and nominal lists cover the same bands; match each nominal to its exact centre
    idx = np.array([int(np.argmin(np.abs(np.log(center / f)))) for f in nominal[keep_n]], dtype=int)
    return Bands(nominal[keep_n], center[idx], lower[idx], upper[idx], fraction)


def band_power(spectrum: Spectrum, bands: Bands, weighting: str | None = None) -> np.ndarray:
    """Mean-square value per band [unit^2] from a spectrum (spectral synthesis).

    Parameters
    ----------
    spectrum : Spectrum
        Amplitude ("peak"/"rms") or PSD spectrum, values shape (n_f, ...).
    bands : Bands
    weighting : {None, "A"}
        Apply A-weighting to each line before summing.

    Returns
    -------
    ndarray, shape (n_bands, ...)
    """
    p = spectrum.line_power()
    if weighting == "A":
        gain = 10.0 ** (a_weighting(spectrum.frequency) / 10.0)
        p = p * gain.reshape((-1,) + (1,) * (p.ndim - 1))
    elif weighting is not None:
        raise ValueError(f"weighting must be None or 'A', got {weighting!r}")
    f = spectrum.frequency
    return np.stack([p[(f >= lo) & (f < hi)].sum(axis=0) for lo, hi in zip(bands.lower, bands.upper)])


def level(mean_square: np.ndarray, reference: float) -> np.ndarray:
    """``10 log10(mean_square / reference^2)`` [dB] (reference in the signal's unit)."""
    with np.errstate(divide="ignore"):
        return 10.0 * np.log10(np.asarray(mean_square, dtype=float) / reference**2)


@dataclass(frozen=True)
class BandTable:
    """RMS and peak per signal, overall and per band.

    Attributes
    ----------
    names : tuple of str
    rms, peak : ndarray, shape (n_signals,)
        Overall RMS and maximum absolute value of the time signals.
    bands : Bands
    band_rms : ndarray, shape (n_bands, n_signals)
        RMS in each band (square root of :func:`band_power`).
    band_peak : ndarray, shape (n_bands, n_signals)
        Largest line peak amplitude in each band (the amplitude of the dominant tone).
    weighting : str or None
    """

    names: tuple[str, ...]
    rms: np.ndarray
    peak: np.ndarray
    bands: Bands
    band_rms: np.ndarray
    band_peak: np.ndarray
    weighting: str | None


def band_table(
    signals: dict[str, np.ndarray], fs: float, bands: Bands, window: str | tuple = "hann", weighting: str | None = None
) -> BandTable:
    """RMS and peak tables per signal and per band.

    Parameters
    ----------
    signals : dict of str to ndarray, each shape (n,)
        Equal-length time signals.
    fs : float
        Sampling rate [Hz].
    bands : Bands
    window : str or tuple
        Window of the single FFT over the whole record.
    weighting : {None, "A"}
        Weighting of the band values (overall RMS/peak are unweighted).
    """
    names = tuple(signals)
    x = np.column_stack([np.asarray(signals[k], dtype=float) for k in names])
    spec = amplitude_spectrum(x, fs, window, "peak")
    amp = np.abs(spec.values)
    if weighting == "A":
        amp = amp * (10.0 ** (a_weighting(spec.frequency) / 20.0))[:, None]
    f = spec.frequency
    band_peak = np.stack(
        [amp[(f >= lo) & (f < hi)].max(axis=0, initial=0.0) for lo, hi in zip(bands.lower, bands.upper)]
    )
    return BandTable(
        names,
        np.sqrt(np.mean(x**2, axis=0)),
        np.max(np.abs(x), axis=0),
        bands,
        np.sqrt(band_power(spec, bands, weighting)),
        band_peak,
        weighting,
    )
