"""How far a recorded signal is from a periodic steady state: band levels compared over consecutive windows.

A steady operating point repeats: the level of every signal in every frequency band is the same in any two
windows that each span whole periods of its excitation. A start-up transient (a lightly damped mode ringing
down) shows as a band whose level falls from one window to the next. :func:`band_residual` measures that
change, for every channel and every band, relative to the channel's fluctuation RMS, so a band that holds
little of the signal is not held to a share of itself.

The windows must be long against the modulation of the steady signal: two windows of a fraction of a shaft
revolution differ by the shaft-order modulation alone. Choose them as whole multiples of the slowest
excitation period (see :func:`mbs_gearbox.simulate.steady_state.settle_window`).
"""

from __future__ import annotations

import numpy as np

from .bands import Bands, band_power, fractional_octave_bands
from .spectra import amplitude_spectrum


def band_rms(x: np.ndarray, fs: float, bands: Bands) -> np.ndarray:
    """RMS of the fluctuation of each channel of ``x`` (n, channels) per band (Hann window, line power).

    Examples
    --------
    >>> fs = 10_000.0
    >>> t = np.arange(4000) / fs
    >>> x = 2.0 * np.sin(2 * np.pi * 1000.0 * t)[:, None]
    >>> b = fractional_octave_bands(500.0, 2000.0)
    >>> r = band_rms(x, fs, b)[:, 0]
    >>> round(float(r[b.nominal.tolist().index(1000.0)]), 3), round(float(np.sqrt(2.0)), 3)
    (1.414, 1.414)
    """
    x = np.asarray(x, float)
    if x.ndim != 2 or x.shape[0] < 16:
        raise ValueError(f"x must be (n >= 16, channels), got shape {x.shape}")
    s = amplitude_spectrum(x - x.mean(axis=0), fs, window="hann", scaling="peak")
    return np.sqrt(band_power(s, bands))


def residual_bands(duration: float, f_max: float) -> Bands:
    """The one-third-octave bands two windows of ``duration`` [s] resolve, up to ``f_max`` [Hz]: from the
    band whose centre holds at least four lines of the window's resolution."""
    f_low = max(4.0 / duration, 10.0)
    return fractional_octave_bands(f_low, max(f_max, 1.26 * f_low))


def band_residual(first: np.ndarray, second: np.ndarray, fs: float, f_max: float) -> tuple[float, float]:
    """Largest change of a band level between two windows, relative to the channel's fluctuation RMS.

    Parameters
    ----------
    first, second : ndarray (n, channels)
        The same channels over two consecutive windows of equal length.
    fs : float
        Sample rate [Hz].
    f_max : float
        Highest frequency of interest [Hz] (the solver's resolved maximum).

    Returns
    -------
    residual : float
        ``max_c max_b |L_b,c(second) - L_b,c(first)| / RMS_c``, with ``L`` the band RMS and ``RMS_c`` the
        fluctuation RMS of channel c over both windows; 0 for channels that do not fluctuate.
    frequency : float
        Centre [Hz] of the band where the residual occurs.

    Examples
    --------
    A steady tone gives no residual; a decaying one does:

    >>> fs = 20_000.0
    >>> t = np.arange(8000) / fs
    >>> steady = np.sin(2 * np.pi * 900.0 * t)[:, None]
    >>> r, f = band_residual(steady[:4000], steady[4000:], fs, 4000.0)
    >>> r < 1e-3
    True
    >>> ring = steady + (np.exp(-t / 0.05) * np.sin(2 * np.pi * 420.0 * t))[:, None]
    >>> r, f = band_residual(ring[:4000], ring[4000:], fs, 4000.0)
    >>> r > 0.1, f
    (True, 400.0)
    """
    a, b = np.asarray(first, float), np.asarray(second, float)
    if a.shape != b.shape:
        raise ValueError(f"the two windows must have the same shape, got {a.shape} and {b.shape}")
    bands = residual_bands(a.shape[0] / fs, f_max)
    la, lb = band_rms(a, fs, bands), band_rms(b, fs, bands)
    both = np.vstack((a, b))
    scale = both.std(axis=0)
    keep = scale > 1e-12 * np.maximum(np.abs(both).max(axis=0), 1e-300)
    if not np.any(keep):
        return 0.0, float("nan")
    rel = np.abs(lb[:, keep] - la[:, keep]) / scale[keep]
    i, _ = np.unravel_index(int(np.argmax(rel)), rel.shape)
    return float(rel.max()), float(bands.nominal[i])
