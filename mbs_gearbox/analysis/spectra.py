"""Amplitude spectra, power spectral density and shaft-harmonic amplitudes.

Conventions (one-sided spectra of real signals, ``n`` samples at rate ``fs``):

* ``scaling="peak"``: ``|X_k|`` is the peak amplitude ``A`` of a sinusoid
  ``A cos(2 pi f_k t + phi)`` centred on line ``k``; ``X = 2 fft(x w) / sum(w)``
  (the DC line and the Nyquist line of an even ``n`` are not doubled).
* ``scaling="rms"``: the same divided by ``sqrt(2)`` (DC line unchanged), i.e. the RMS of
  that sinusoid.
* ``scaling="psd"``: Welch-averaged power spectral density [unit^2/Hz] from
  :func:`scipy.signal.welch`; ``sum(psd) * resolution`` is the mean square of the signal.

Windows are any name accepted by :func:`scipy.signal.get_window` (periodic/DFT-even form):
``"boxcar"`` (rectangular), ``"hann"``, ``"flattop"``, ``"blackmanharris"``, ...
Amplitude scaling corrects the coherent gain ``sum(w)/n``; the equivalent noise
bandwidth ``ENBW = fs sum(w^2) / sum(w)^2`` [Hz] is returned so that noise-like content
can be converted (power in a band = sum of ``|X_rms|^2`` over its lines / ENBW in lines).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from scipy import optimize, signal

_SCALINGS = ("peak", "rms", "psd")


@dataclass(frozen=True)
class Spectrum:
    """One-sided spectrum.

    Attributes
    ----------
    frequency : ndarray, shape (n_f,)
        Line frequencies [Hz] (for order spectra: orders [-], see ``orders.py``).
    values : ndarray, shape (n_f, ...)
        Complex amplitudes (``scaling`` "peak" or "rms") or real PSD ("psd").
    scaling : str
    window : str or tuple
    resolution : float
        Line spacing [Hz].
    enbw : float
        Equivalent noise bandwidth of the window [Hz].
    n_averages : int
        Number of averaged segments (1 for a single FFT).
    """

    frequency: np.ndarray
    values: np.ndarray
    scaling: str
    window: str | tuple
    resolution: float
    enbw: float
    n_averages: int = 1

    @property
    def amplitude(self) -> np.ndarray:
        """``|values|`` (peak or RMS amplitude per line, or the PSD)."""
        return np.abs(self.values)

    @property
    def enbw_lines(self) -> float:
        """ENBW in lines (1.0 rectangular, 1.5 Hann)."""
        return self.enbw / self.resolution

    def line_power(self) -> np.ndarray:
        """Mean-square contribution per line [unit^2], the same for tones and noise.

        For amplitude spectra ``|X_rms|^2 / ENBW_lines`` (a windowed tone spreads its
        power over ``ENBW_lines`` lines on average), for a PSD ``psd * resolution``.
        """
        if self.scaling == "psd":
            return self.values * self.resolution
        factor = 0.5 if self.scaling == "peak" else 1.0
        p = factor * np.abs(self.values) ** 2
        p[self.frequency == 0] *= 1.0 / factor  # DC line is not a sinusoid
        return p / self.enbw_lines


def get_window(window: str | tuple, n: int) -> np.ndarray:
    """Periodic window of length ``n`` (``scipy.signal.get_window``), a fresh copy of a cached one (the rpm-step
    blocks of a run-up ask for the same few lengths thousands of times)."""
    if n < 1:
        raise ValueError(f"window length n must be >= 1, got {n}")
    return _window(window, n).copy()


@functools.lru_cache(maxsize=256)
def _window(window: str | tuple, n: int) -> np.ndarray:
    return signal.get_window(window, n, fftbins=True)


def enbw(window: str | tuple, n: int, fs: float = 1.0) -> float:
    """Equivalent noise bandwidth ``fs * n * sum(w^2) / sum(w)^2 / n`` [Hz].

    >>> round(enbw("hann", 1024, fs=1024.0), 6)   # Harris (1978) Table 1: 1.50 bins
    1.5
    """
    w = get_window(window, n)
    return float(fs * np.sum(w**2) / np.sum(w) ** 2)


def _check(x: np.ndarray, fs: float, scaling: str) -> np.ndarray:
    if fs <= 0:
        raise ValueError(f"sampling rate fs must be > 0 Hz, got {fs}")
    if scaling not in _SCALINGS:
        raise ValueError(f"scaling must be one of {_SCALINGS}, got {scaling!r}")
    x = np.asarray(x, dtype=float)
    if x.shape[0] < 2:
        raise ValueError(f"x needs at least 2 samples along axis 0, got {x.shape[0]}")
    return x


def amplitude_spectrum(x: np.ndarray, fs: float, window: str | tuple = "hann", scaling: str = "peak") -> Spectrum:
    """Single-FFT amplitude spectrum along axis 0.

    Parameters
    ----------
    x : ndarray, shape (n, ...)
    fs : float
        Sampling rate [Hz].
    window : str or tuple
        Window for ``scipy.signal.get_window``.
    scaling : {"peak", "rms"}

    Returns
    -------
    Spectrum
        Complex amplitudes; the phase is that of ``cos`` at the first sample.

    Examples
    --------
    >>> fs, n = 1000.0, 1000
    >>> t = np.arange(n) / fs
    >>> s = amplitude_spectrum(2.0 * np.cos(2 * np.pi * 50 * t), fs, "hann", "peak")
    >>> round(float(s.amplitude[50]), 12), s.resolution
    (2.0, 1.0)
    """
    x = _check(x, fs, scaling)
    if scaling == "psd":
        raise ValueError("scaling 'psd' is for psd(); use 'peak' or 'rms' here")
    n = x.shape[0]
    w = get_window(window, n).reshape((n,) + (1,) * (x.ndim - 1))
    spec = np.fft.rfft(x * w, axis=0) / np.sum(w)
    spec[1:] *= 2.0
    if n % 2 == 0:
        spec[-1] /= 2.0  # Nyquist line has no negative-frequency twin
    if scaling == "rms":
        spec[1:] /= np.sqrt(2.0)
    return Spectrum(np.fft.rfftfreq(n, 1.0 / fs), spec, scaling, window, fs / n, enbw(window, n, fs))


def psd(
    x: np.ndarray,
    fs: float,
    window: str | tuple = "hann",
    nperseg: int | None = None,
    overlap: float = 0.5,
    detrend: str | bool = False,
) -> Spectrum:
    """Welch-averaged power spectral density along axis 0.

    Parameters
    ----------
    x : ndarray, shape (n, ...)
    fs : float
        Sampling rate [Hz].
    window : str or tuple
    nperseg : int, optional
        Segment length (default: ``min(n, 4096)``); resolution is ``fs / nperseg``.
    overlap : float
        Overlap fraction of segments, 0 <= overlap < 1.
    detrend : {False, "constant", "linear"}
        With ``False`` the PSD integrates to the mean square, with "constant" to the
        variance.

    Returns
    -------
    Spectrum
        ``values`` in unit^2/Hz.
    """
    x = _check(x, fs, "psd")
    n = x.shape[0]
    nperseg = min(n, 4096) if nperseg is None else int(nperseg)
    if not 2 <= nperseg <= n:
        raise ValueError(f"nperseg must be in 2..{n}, got {nperseg}")
    if not 0.0 <= overlap < 1.0:
        raise ValueError(f"overlap must be in [0, 1), got {overlap}")
    noverlap = int(round(overlap * nperseg))
    f, p = signal.welch(
        x, fs=fs, window=window, nperseg=nperseg, noverlap=noverlap, detrend=detrend, scaling="density", axis=0
    )
    n_avg = 1 + (n - nperseg) // (nperseg - noverlap)
    return Spectrum(f, p, "psd", window, fs / nperseg, enbw(window, nperseg, fs), n_avg)


def _window_kernel(w: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """|W(delta)| / W(0): window response at ``delta`` lines from a tone."""
    k = np.arange(w.size)
    d = np.atleast_1d(delta)[:, None]
    return np.abs(np.exp(-2j * np.pi * d * k / w.size) @ w) / np.sum(w)


def interpolate_peak(spectrum: Spectrum, frequency: float, n: int) -> tuple[float, float]:
    """Amplitude and frequency of a tone between lines, for any window.

    The tone near ``frequency`` falls between lines ``k`` and ``k+1`` at offset
    ``delta`` in [0, 1]; the ratio ``|X_{k+1}| / |X_k|`` equals
    ``|W(1-delta)| / |W(delta)|`` for the window's own transform ``W``, which is solved
    for ``delta``; the amplitude is ``|X_k| / |W(delta)|``. Assumes the tone's two lines
    are not disturbed by other components (well separated tones).

    Parameters
    ----------
    spectrum : Spectrum
        Amplitude spectrum ("peak" or "rms") of a 1-D signal.
    frequency : float
        Approximate tone frequency [Hz]; the largest line within +-1 line is used.
    n : int
        Number of samples the spectrum was computed from.

    Returns
    -------
    amplitude, frequency : float
    """
    a = np.abs(spectrum.values)
    if a.ndim != 1:
        raise ValueError("interpolate_peak needs the spectrum of a 1-D signal")
    k0 = int(round(frequency / spectrum.resolution))
    if not 1 <= k0 < a.size - 1:
        raise ValueError(f"frequency {frequency} Hz must lie inside (0, {spectrum.frequency[-1]}) Hz")
    lo, hi = max(k0 - 1, 1), min(k0 + 2, a.size - 1)
    k = lo + int(np.argmax(a[lo:hi]))
    k = k if a[k + 1] >= a[k - 1] else k - 1  # tone lies between k and k+1
    w = get_window(spectrum.window, n)
    ratio = a[k + 1] / a[k]
    f = lambda d: _window_kernel(w, d)[0] * ratio - _window_kernel(w, 1.0 - d)[0]  # noqa: E731
    if f(0.0) <= 0.0:
        delta = 0.0
    elif f(1.0) >= 0.0:
        delta = 1.0
    else:
        delta = optimize.brentq(f, 0.0, 1.0, xtol=1e-12)
    amp = a[k] / _window_kernel(w, delta)[0]
    return float(amp), float((k + delta) * spectrum.resolution)


def harmonic_amplitudes(
    x: np.ndarray,
    fs: float,
    speed: float,
    orders: np.ndarray,
    window: str | tuple = "hann",
    scaling: str = "peak",
    method: str = "auto",
) -> np.ndarray:
    """Amplitudes of shaft orders in a steady-speed record.

    Parameters
    ----------
    x : ndarray, shape (n,)
    fs : float
        Sampling rate [Hz].
    speed : float
        Shaft speed [rad/s]; order ``k`` is at ``k * speed / (2 pi)`` Hz.
    orders : array_like
        Orders (harmonics of the shaft rotation frequency).
    window : str or tuple
    scaling : {"peak", "rms"}
    method : {"auto", "exact", "interpolate"}
        "exact" takes the line at ``k * n_rev`` and needs an integer number of
        revolutions in the record and integer ``k * n_rev``; "interpolate" uses
        :func:`interpolate_peak`; "auto" picks "exact" when possible.

    Returns
    -------
    ndarray, shape (n_orders,)
        Amplitudes (peak or RMS).
    """
    x = _check(x, fs, scaling)
    if x.ndim != 1:
        raise ValueError(f"x must be 1-D, got shape {x.shape}")
    if speed <= 0:
        raise ValueError(f"speed must be > 0 rad/s, got {speed}")
    if method not in ("auto", "exact", "interpolate"):
        raise ValueError(f"method must be 'auto', 'exact' or 'interpolate', got {method!r}")
    orders = np.atleast_1d(np.asarray(orders, dtype=float))
    n = x.shape[0]
    n_rev = speed / (2 * np.pi) * n / fs
    lines = orders * n_rev
    exact_ok = bool(np.all(np.abs(lines - np.round(lines)) < 1e-6))
    if method == "exact" and not exact_ok:
        raise ValueError(f"method 'exact' needs integer order*revolutions; record holds {n_rev:.6g} revolutions")
    spec = amplitude_spectrum(x, fs, window, scaling)
    if method == "exact" or (method == "auto" and exact_ok):
        return np.abs(spec.values[np.round(lines).astype(int)])
    return np.array([interpolate_peak(spec, k * speed / (2 * np.pi), n)[0] for k in orders])
