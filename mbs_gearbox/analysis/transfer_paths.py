"""Operational transfer-path analysis (OTPA): path loads from indicator responses, path contributions.

Per frequency line the passive side (the receiver, e.g. the housing) responds linearly to the path
loads (e.g. the bearing forces on the housing), ``y = H F`` (seed paper 001, eq. (6)). Given the
operational responses ``y_ind`` at indicator points and the FRFs ``H_ind`` from the path loads to
them, the loads are identified by the pseudo-inverse ``F = H_ind^+ y_ind`` with singular-value
truncation (matrix-inversion TPA); the contribution of path ``i`` to a target ``k`` is then
``y_ki = H_ki F_i`` and their sum is the synthesised target response.

Truncation rule (per line): of the singular values ``s_1 >= s_2 >= ...`` of ``H_ind``, keep those with
``s_j > rcond * s_1`` and, if ``rank`` is given, at most the first ``rank`` of them. The discarded
directions carry the noise that a small ``s_j`` would amplify by ``1 / s_j``; the price is that the
load components along them are set to zero (a bias). The singular values depend on the units of the
columns: with loads of mixed units (forces in N, moments in N m) scale the columns to comparable sizes
before truncating (or truncate by ``rank``). Indicators must be at least as many as the paths
for a unique solution; 1.5-2x over-determination is the usual practice, so that the least-squares fit
averages the noise.

All arrays are plain numpy arrays, one frequency line per leading index:
``H`` (n_f, n_out, n_paths), ``y`` (n_f, n_out), ``F`` (n_f, n_paths), complex.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def _check_lines(H: np.ndarray, name: str) -> np.ndarray:
    H = np.asarray(H)
    if H.ndim == 2:
        H = H[None]
    if H.ndim != 3 or 0 in H.shape:
        raise ValueError(f"{name} must have shape (n_lines, n_outputs, n_paths), got {np.shape(H)}")
    return H


def truncated_pinv(
    H: np.ndarray, rcond: float = 1e-10, rank: int | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pseudo-inverse of each line's FRF matrix with the truncation rule of the module docstring.

    Parameters
    ----------
    H : ndarray, shape (n_f, n_out, n_paths) or (n_out, n_paths)
    rcond : float
        Relative threshold, ``0 <= rcond < 1``: singular values ``<= rcond * s_max`` are dropped.
    rank : int, optional
        Keep at most this many singular values (``1 <= rank``).

    Returns
    -------
    pinv : ndarray, shape (n_f, n_paths, n_out)
    singular_values : ndarray, shape (n_f, min(n_out, n_paths))
        All singular values, largest first.
    kept : ndarray of int, shape (n_f,)
        Number of singular values used per line.

    Examples
    --------
    >>> H = np.array([[1.0, 0.0], [0.0, 1e-6], [0.0, 0.0]])
    >>> P, s, kept = truncated_pinv(H, rcond=1e-3)
    >>> kept.tolist(), np.round(P[0] @ np.array([2.0, 5e-6, 0.0]), 12).tolist()
    ([1], [2.0, 0.0])
    """
    H = _check_lines(H, "H")
    if not 0.0 <= rcond < 1.0:
        raise ValueError(f"rcond must be in [0, 1), got {rcond}")
    if rank is not None and rank < 1:
        raise ValueError(f"rank must be >= 1, got {rank}")
    U, s, Vh = np.linalg.svd(H, full_matrices=False)
    keep = s > rcond * s[:, :1]
    if rank is not None:
        keep[:, rank:] = False
    inv_s = np.where(keep, 1.0 / np.where(keep, s, 1.0), 0.0)
    P = np.conj(np.swapaxes(Vh, 1, 2)) @ (inv_s[:, :, None] * np.conj(np.swapaxes(U, 1, 2)))
    return P, s, keep.sum(axis=1)


def identify_loads(
    H_ind: np.ndarray,
    y_ind: np.ndarray,
    rcond: float = 1e-10,
    rank: int | None = None,
    paths: tuple[str, ...] | list[str] | None = None,
    frequency: np.ndarray | None = None,
    direct: np.ndarray | None = None,
) -> LoadIdentification:
    """Path loads per frequency line from indicator responses, ``F = H_ind^+ y_ind`` (truncated SVD).

    Parameters
    ----------
    H_ind : ndarray, shape (n_f, n_ind, n_paths)
        FRFs from each path load to each indicator response.
    y_ind : ndarray, shape (n_f, n_ind)
        Operational indicator responses (spectra, same unit as ``H_ind @ F``).
    rcond, rank
        Truncation rule (:func:`truncated_pinv`).
    paths : sequence of str, optional
        Path names (default ``"p0", "p1", ...``).
    frequency : ndarray, shape (n_f,), optional
        Line frequencies [Hz], for :meth:`LoadIdentification.describe`.
    direct : ndarray, shape (n_f, n_paths), optional
        Directly measured (or simulated) loads to compare with.

    Returns
    -------
    LoadIdentification

    Examples
    --------
    Two loads seen by three indicators, recovered exactly without noise:

    >>> H = np.array([[[1.0, 0.2], [0.3, 1.0], [0.5, 0.5]]])
    >>> F = np.array([[2.0, -1.0 + 1.0j]])
    >>> r = identify_loads(H, np.einsum("fip,fp->fi", H, F), direct=F)
    >>> bool(np.allclose(r.loads, F)), r.overdetermination
    (True, 1.5)
    """
    H = _check_lines(H_ind, "H_ind")
    y = np.asarray(y_ind)
    y = y[None] if y.ndim == 1 else y
    n_f, n_i, n_p = H.shape
    if y.shape != (n_f, n_i):
        raise ValueError(f"y_ind must have shape (n_lines, n_indicators) = {(n_f, n_i)}, got {np.shape(y_ind)}")
    names = tuple(paths) if paths is not None else tuple(f"p{i}" for i in range(n_p))
    if len(names) != n_p:
        raise ValueError(f"paths: {len(names)} names for {n_p} paths")
    if direct is not None:
        direct = np.asarray(direct)
        direct = direct[None] if direct.ndim == 1 else direct
        if direct.shape != (n_f, n_p):
            raise ValueError(f"direct must have shape (n_lines, n_paths) = {(n_f, n_p)}, got {np.shape(direct)}")
    f = np.arange(n_f, dtype=float) if frequency is None else np.asarray(frequency, float)
    if f.shape != (n_f,):
        raise ValueError(f"frequency must have shape ({n_f},), got {f.shape}")
    P, s, kept = truncated_pinv(H, rcond, rank)
    F = np.einsum("fpi,fi->fp", P, y)
    with np.errstate(divide="ignore"):
        cond = s[:, 0] / s[:, -1] if n_i >= n_p else np.full(n_f, np.inf)
    return LoadIdentification(f, names, F, s, kept, cond, n_i, direct)


@dataclass(frozen=True)
class LoadIdentification:
    """Identified path loads, with the direct (measured/simulated) loads to compare with.

    Attributes
    ----------
    frequency : (n_f,) Hz
    paths : tuple of str
    loads : (n_f, n_paths) complex
        Identified loads.
    singular_values : (n_f, min(n_ind, n_paths))
    kept : (n_f,) int
        Singular values used per line (the truncation).
    condition : (n_f,)
        ``s_max / s_min`` of the indicator FRF matrix per line (``inf`` when under-determined).
    n_indicators : int
    direct : (n_f, n_paths) complex or None
    """

    frequency: np.ndarray
    paths: tuple[str, ...]
    loads: np.ndarray
    singular_values: np.ndarray
    kept: np.ndarray
    condition: np.ndarray
    n_indicators: int
    direct: np.ndarray | None = None

    @property
    def overdetermination(self) -> float:
        """Indicators per path."""
        return self.n_indicators / len(self.paths)

    def _need_direct(self) -> np.ndarray:
        if self.direct is None:
            raise ValueError("no direct loads given to identify_loads(direct=...)")
        return self.direct

    def relative_error(self) -> np.ndarray:
        """``|F_identified - F_direct| / |F_direct|`` per line and path, shape (n_f, n_paths)."""
        d = self._need_direct()
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.abs(self.loads - d) / np.abs(d)

    def error_db(self) -> np.ndarray:
        """Relative error as a level, ``20 log10 |F_id - F_dir| / |F_dir|`` [dB]: -20 dB is 10 %."""
        with np.errstate(divide="ignore"):
            return 20.0 * np.log10(self.relative_error())

    def level_difference_db(self) -> np.ndarray:
        """``20 log10 |F_id| / |F_dir|`` [dB] per line and path (magnitude only, the phase left out)."""
        d = self._need_direct()
        with np.errstate(divide="ignore", invalid="ignore"):
            return 20.0 * np.log10(np.abs(self.loads) / np.abs(d))

    def total_error(self, lines: np.ndarray | None = None) -> float:
        """``||F_id - F_dir|| / ||F_dir||`` over the selected lines (index array or mask) and all paths."""
        d = self._need_direct()
        k = slice(None) if lines is None else lines
        return float(np.linalg.norm(self.loads[k] - d[k]) / np.linalg.norm(d[k]))

    def describe(self, lines: np.ndarray | None = None) -> str:
        """Text table of the selected lines (default all): condition, kept rank, and per path the
        direct and identified magnitudes with the relative error (when direct loads are given).

        Examples
        --------
        >>> H = np.array([[[1.0, 0.0], [0.0, 2.0], [1.0, 1.0]]])
        >>> r = identify_loads(H, np.array([[1.0, 2.0, 2.0]]), paths=["a", "b"], direct=np.array([[0.95, 1.1]]))
        >>> print(r.describe())
        OTPA: 2 paths, 3 indicators (1.5x), truncation keeps 2 of 2 singular values (min over lines)
        f [Hz]   cond  rank  path           |F_dir|    |F_id|  err [%] err [dB]
             0   1.77     2  a                 0.95         1      5.3    -25.6
             0   1.77     2  b                  1.1         1      9.1    -20.8
        """
        idx = np.arange(len(self.frequency)) if lines is None else np.arange(len(self.frequency))[lines]
        head = (
            f"OTPA: {len(self.paths)} paths, {self.n_indicators} indicators ({self.overdetermination:.3g}x), "
            f"truncation keeps {int(self.kept[idx].min())} of {self.singular_values.shape[1]} singular values "
            "(min over lines)"
        )
        out = [head]
        if self.direct is None:
            out.append(f"{'f [Hz]':>6} {'cond':>6} {'rank':>5}  {'path':<12} {'|F_id|':>9}")
        else:
            out.append(
                f"{'f [Hz]':>6} {'cond':>6} {'rank':>5}  {'path':<12} {'|F_dir|':>9} {'|F_id|':>9} "
                f"{'err [%]':>8} {'err [dB]':>8}"
            )
            err, edb = self.relative_error(), self.error_db()
        for j in idx:
            for i, p in enumerate(self.paths):
                row = f"{self.frequency[j]:6.0f} {self.condition[j]:6.3g} {int(self.kept[j]):5d}  {p:<12} "
                if self.direct is None:
                    row += f"{abs(self.loads[j, i]):9.3g}"
                else:
                    row += (
                        f"{abs(self.direct[j, i]):9.3g} {abs(self.loads[j, i]):9.3g} "
                        f"{100 * err[j, i]:8.1f} {edb[j, i]:8.1f}"
                    )
                out.append(row)
        return "\n".join(out)


@dataclass(frozen=True)
class PathContributions:
    """Contributions ``y_ki = H_ki F_i`` of each path to each target, per line.

    Attributes
    ----------
    paths : tuple of str
    contributions : (n_f, n_targets, n_paths) complex
    """

    paths: tuple[str, ...]
    contributions: np.ndarray

    @property
    def total(self) -> np.ndarray:
        """Synthesised target responses, the sum over paths ``sum_i H_ki F_i``: (n_f, n_targets)."""
        return self.contributions.sum(axis=2)

    def share(self) -> np.ndarray:
        """``|y_ki| / |sum_i y_ki|`` per line, target and path (they add as complex vectors, so the
        shares need not sum to one)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.abs(self.contributions) / np.abs(self.total)[:, :, None]


def path_contributions(
    H_target: np.ndarray, F: np.ndarray, paths: tuple[str, ...] | list[str] | None = None
) -> PathContributions:
    """Contribution of each path load to each target response, ``y_ki = H_ki F_i`` (seed 001, eq. (6)).

    Parameters
    ----------
    H_target : ndarray, shape (n_f, n_targets, n_paths)
        FRFs from the path loads to the targets.
    F : ndarray, shape (n_f, n_paths)
        Path loads (identified or direct).
    paths : sequence of str, optional

    Returns
    -------
    PathContributions

    Examples
    --------
    >>> H = np.array([[[1.0, 2.0]]])
    >>> c = path_contributions(H, np.array([[3.0, -1.0]]), paths=["a", "b"])
    >>> c.contributions[0, 0].tolist(), c.total.tolist()
    ([3.0, -2.0], [[1.0]])
    """
    H = _check_lines(H_target, "H_target")
    F = np.asarray(F)
    F = F[None] if F.ndim == 1 else F
    if F.shape != (H.shape[0], H.shape[2]):
        raise ValueError(f"F must have shape (n_lines, n_paths) = {(H.shape[0], H.shape[2])}, got {np.shape(F)}")
    names = tuple(paths) if paths is not None else tuple(f"p{i}" for i in range(H.shape[2]))
    if len(names) != H.shape[2]:
        raise ValueError(f"paths: {len(names)} names for {H.shape[2]} paths")
    return PathContributions(names, H * F[:, None, :])
