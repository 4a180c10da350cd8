"""Error metrics between simulated and measured curves (plain numpy functions)."""

from __future__ import annotations

import numpy as np
from scipy.signal import find_peaks


def db(amplitude: np.ndarray, reference: float = 1.0) -> np.ndarray:
    """``20 log10(|amplitude| / reference)`` [dB] (amplitude quantities).

    >>> float(db(10.0))
    20.0
    """
    with np.errstate(divide="ignore"):
        return 20.0 * np.log10(np.abs(np.asarray(amplitude)) / reference)


def pearson(a: np.ndarray, b: np.ndarray) -> float:
    """Pearson correlation coefficient of two equal-length curves (NaN if one is flat).

    >>> pearson([1, 2, 3], [2, 4, 6])
    1.0
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape or a.size < 2:
        raise ValueError(f"curves must share a shape of >= 2 points, got {a.shape}, {b.shape}")
    da, dbb = a - a.mean(), b - b.mean()
    den = np.sqrt(np.sum(da**2) * np.sum(dbb**2))
    return float(np.sum(da * dbb) / den) if den > 0 else float("nan")


def frac(a: np.ndarray, b: np.ndarray) -> float:
    """Frequency response assurance criterion ``|a^H b|^2 / ((a^H a)(b^H b))`` in [0, 1].

    Heylen & Lammens, "FRAC: a consistent way of comparing frequency response functions",
    Proc. Int. Conf. on Identification in Engineering Systems, Swansea, 1996. With real
    magnitudes (order cuts) it measures shape agreement independent of a level factor.

    >>> frac([1, 2, 3], [2, 4, 6])
    1.0
    """
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.size < 1:
        raise ValueError(f"curves must share a shape, got {a.shape}, {b.shape}")
    den = float(np.real(np.vdot(a, a)) * np.real(np.vdot(b, b)))
    return float(abs(np.vdot(a, b)) ** 2 / den) if den > 0 else float("nan")


def interpolated_peaks(x: np.ndarray, level_db: np.ndarray, prominence_db: float = 6.0) -> list[tuple[float, float]]:
    """Peaks of a curve in dB with sub-sample position from a parabola through 3 points.

    Parameters
    ----------
    x : ndarray, shape (n,)
        Strictly increasing abscissa (rpm, Hz); need not be uniform.
    level_db : ndarray, shape (n,)
    prominence_db : float
        Minimum prominence of a peak (``scipy.signal.find_peaks``).

    Returns
    -------
    list of (x_peak, level_peak)
        Sorted by decreasing level. A parabola in dB is exact for a Gaussian peak and
        close to a resonance peak near its top.

    Examples
    --------
    >>> x = np.linspace(0.0, 10.0, 11)
    >>> [round(v, 6) for v in interpolated_peaks(x, -(x - 4.3) ** 2)[0]]
    [4.3, 0.0]
    """
    x, y = np.asarray(x, dtype=float), np.asarray(level_db, dtype=float)
    if x.shape != y.shape or x.ndim != 1 or np.any(np.diff(x) <= 0):
        raise ValueError("x must be strictly increasing and match level_db in shape")
    finite = np.isfinite(y)
    y = np.where(finite, y, np.min(y[finite]) if finite.any() else 0.0)
    idx, _ = find_peaks(y, prominence=prominence_db)
    out = []
    for i in idx:
        c = np.polyfit(x[i - 1 : i + 2] - x[i], y[i - 1 : i + 2], 2)
        if c[0] >= 0:
            out.append((float(x[i]), float(y[i])))
            continue
        dx = -c[1] / (2 * c[0])
        out.append((float(x[i] + dx), float(np.polyval(c, dx))))
    return sorted(out, key=lambda p: -p[1])


def pair_peaks(
    sim: list[tuple[float, float]], meas: list[tuple[float, float]], max_rel: float = 0.2
) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """Pair each simulated peak with the nearest unused measured peak within ``max_rel``
    relative distance, strongest simulated peaks first."""
    used, pairs = set(), []
    for p in sim:
        cand = [(abs(q[0] / p[0] - 1.0), j) for j, q in enumerate(meas) if j not in used and p[0] != 0]
        cand = [c for c in cand if c[0] <= max_rel]
        if cand:
            j = min(cand)[1]
            used.add(j)
            pairs.append((p, meas[j]))
    return pairs
