"""Measured natural frequencies and mode shapes (experimental modal analysis): CSV and UFF 55.

CSV (``docs/measured-data.md``): one row per mode, a ``frequency_hz`` column, an optional ``weight``
column (of the mode's frequency error in model updating, default 1) and optional shape columns
``<point>_<x|y|z>`` (the real mode shape at a housing point, in gearbox coordinates; any scale and
sign). Lines starting with ``#`` are comments::

    # housing, free hanging, hammer test
    frequency_hz,weight,point_1_x,point_1_y,point_1_z
    367.2,1,0.12,-0.80,0.05
    391.4,1,0.91,0.10,-0.22

UFF: one dataset 55 (data at nodes) per mode, analysis type 2 (normal mode: its frequency) or 3
(complex mode: the undamped frequency from the eigenvalue, the shape's real part after turning it to
its dominant phase); node ``N`` is the housing point named ``point_N``.
"""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

DIRECTIONS = ("x", "y", "z")


@dataclass(frozen=True)
class MeasuredModes:
    """Measured modes: frequencies and, where given, real shapes at points.

    Attributes
    ----------
    frequency_hz : (n,) natural frequencies, Hz, as listed
    weights : (n,) weight of each mode's frequency error
    dofs : ((point, direction), ...) of the shape columns (empty without shapes)
    shapes : (n, len(dofs)) real mode shapes, or None
    source : the file read
    """

    frequency_hz: np.ndarray
    weights: np.ndarray
    dofs: tuple[tuple[str, str], ...]
    shapes: np.ndarray | None
    source: str

    @property
    def has_shapes(self) -> bool:
        return self.shapes is not None and len(self.dofs) > 0


def _check(path: str, f: np.ndarray, w: np.ndarray, dofs, shapes) -> MeasuredModes:
    if len(f) == 0:
        raise ValueError(f"{path}: no modes (need at least one frequency_hz)")
    if not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise ValueError(f"{path}: frequency_hz must be finite and > 0, got {f.tolist()}")
    if not np.all(np.isfinite(w)) or np.any(w < 0):
        raise ValueError(f"{path}: weight must be finite and >= 0, got {w.tolist()}")
    if shapes is not None:
        if not np.all(np.isfinite(shapes)):
            raise ValueError(f"{path}: mode shapes must be finite numbers (no empty or nan entries)")
        zero = np.flatnonzero(np.linalg.norm(shapes, axis=1) == 0)
        if len(zero):
            raise ValueError(f"{path}: the shapes of modes {(zero + 1).tolist()} are zero at every point")
    return MeasuredModes(f, w, tuple(dofs), shapes, path)


def read_modes_csv(path: str | os.PathLike) -> MeasuredModes:
    """Read measured modes from CSV (format in the module docstring).

    Examples
    --------
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "ema.csv")
    >>> _ = open(p, "w").write("# free hanging\\nfrequency_hz,point_1_z\\n367.2,1.0\\n391.4,-0.5\\n")
    >>> m = read_modes_csv(p)
    >>> m.frequency_hz.tolist(), m.dofs
    ([367.2, 391.4], (('point_1', 'z'),))
    """
    path = str(path)
    with open(path, encoding="utf-8", newline="") as fh:
        rows = [r for r in csv.reader(line for line in fh if line.strip() and not line.lstrip().startswith("#"))]
    if not rows:
        raise ValueError(f"{path}: empty file; need a header with frequency_hz")
    header = [h.strip() for h in rows[0]]
    if "frequency_hz" not in header:
        raise ValueError(f"{path}: no column frequency_hz in the header {header}")
    dofs, cols = [], []
    for j, h in enumerate(header):
        if h in ("frequency_hz", "weight"):
            continue
        point, _, d = h.rpartition("_")
        if not point or d not in DIRECTIONS:
            raise ValueError(
                f"{path}: column {h!r}: allowed columns are frequency_hz, weight and shape columns "
                "<point>_x, <point>_y, <point>_z"
            )
        dofs.append((point, d))
        cols.append(j)
    try:
        values = np.array([[float(x) if x.strip() else np.nan for x in r] for r in rows[1:]], dtype=float)
    except ValueError as exc:
        raise ValueError(f"{path}: every entry must be a number ({exc})") from None
    if values.ndim != 2 or values.shape[1] != len(header):
        raise ValueError(f"{path}: every row must have the {len(header)} columns of the header")
    f = values[:, header.index("frequency_hz")]
    w = values[:, header.index("weight")] if "weight" in header else np.ones(len(f))
    return _check(path, f, w, dofs, values[:, cols] if cols else None)


def read_modes_uff(path: str | os.PathLike) -> MeasuredModes:
    """Read measured modes from UFF datasets 55 (format in the module docstring)."""
    import pyuff

    path = str(path)
    sets = [s for s in pyuff.UFF(path).read_sets() if s.get("type") == 55]
    if not sets:
        raise ValueError(f"{path}: no UFF dataset 55 (modes at nodes)")
    freqs, shapes, dofs = [], [], None
    for s in sets:
        nodes = [f"point_{int(n)}" for n in s["node_nums"]]
        these = [(p, d) for p in nodes for d in DIRECTIONS]
        if dofs is None:
            dofs = these
        elif these != dofs:
            raise ValueError(f"{path}: mode {s.get('mode_n')} lists other nodes than the first mode")
        r = np.column_stack([s["r1"], s["r2"], s["r3"]])
        if s["analysis_type"] == 2:
            freqs.append(float(s["freq"]))
        elif s["analysis_type"] == 3:
            freqs.append(abs(complex(s["eig"])) / (2 * np.pi))
            flat = r.ravel()
            r = np.real(flat * np.exp(-1j * np.angle(flat[np.argmax(np.abs(flat))]))).reshape(r.shape)
        else:
            raise ValueError(
                f"{path}: dataset 55 of mode {s.get('mode_n')} has analysis type {s['analysis_type']}; "
                "allowed: 2 (normal mode) or 3 (complex mode)"
            )
        shapes.append(np.real(r).ravel())
    f = np.array(freqs)
    return _check(path, f, np.ones(len(f)), dofs, np.array(shapes))


def read_modes(path: str | os.PathLike) -> MeasuredModes:
    """Measured modes from ``.csv`` or UFF (``.uff``, ``.unv``), by the file's suffix."""
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"measured modes file {str(p)!r} does not exist")
    suffix = p.suffix.lower()
    if suffix == ".csv":
        return read_modes_csv(p)
    if suffix in (".uff", ".unv"):
        return read_modes_uff(p)
    raise ValueError(f"{p}: measured modes must be a .csv or UFF (.uff, .unv) file, got suffix {suffix!r}")
