"""Save and load bearing stiffness maps (NPZ and a documented CSV table).

CSV format (``mbs_gearbox bearing map v1``)
-------------------------------------------
Lines starting with ``#`` form the header; the first must be ``# mbs_gearbox bearing map v1``.
A header line ``# provenance: {json}`` carries free-form provenance.  The first non-comment
line names the nine columns with their units in brackets, in this order::

    u_r [m], u_z [m], t1 [rad], t2 [rad], Fx [N], Fy [N], Fz [N], Mx [N m], My [N m]

Coordinates are those of :class:`~mbs_gearbox.bearings.stiffness_map.StiffnessMap`: inner
ring relative to outer ring, x' along the radial displacement, t1/t2 the tilts about x'/y',
forces and moments on the inner ring in that frame.  Accepted units per column (converted
to SI on import): lengths ``m, mm, um``; angles ``rad, mrad, deg``; forces ``N, kN``;
moments ``N m, N mm, kN m``.  The rows must cover a full regular grid (uniform spacing per
axis, every combination present once, any order); u_r must span a range symmetric about 0
or start at 0, in which case the negative half is filled from the axisymmetry
``F'(-u_r, u_z, t) = S F'(u_r, u_z, -t)`` with S = diag(-1, -1, 1, -1, -1).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .stiffness_map import StiffnessMap

HEADER = "# mbs_gearbox bearing map v1"
COLUMNS = ("u_r", "u_z", "t1", "t2", "Fx", "Fy", "Fz", "Mx", "My")
_KIND = ("length", "length", "angle", "angle", "force", "force", "force", "moment", "moment")
_UNITS = {
    "length": {"m": 1.0, "mm": 1e-3, "um": 1e-6},
    "angle": {"rad": 1.0, "mrad": 1e-3, "deg": np.pi / 180},
    "force": {"N": 1.0, "kN": 1e3},
    "moment": {"N m": 1.0, "N mm": 1e-3, "kN m": 1e3},
}
_SI = ("m", "m", "rad", "rad", "N", "N", "N", "N m", "N m")
_MIRROR = np.array([-1.0, -1.0, 1.0, -1.0, -1.0])


def save_npz(stiffness_map: StiffnessMap, path: str | Path) -> None:
    """Write a map to ``path`` (NPZ: lower, upper, values, provenance JSON)."""
    np.savez(
        path,
        format=np.array("mbs_gearbox bearing map v1"),
        lower=stiffness_map.lower,
        upper=stiffness_map.upper,
        values=stiffness_map.values,
        provenance=np.array(json.dumps(stiffness_map.provenance)),
    )


def load_npz(path: str | Path) -> StiffnessMap:
    """Read a map written by :func:`save_npz`."""
    with np.load(path, allow_pickle=False) as data:
        missing = {"lower", "upper", "values", "provenance"} - set(data.files)
        if missing:
            raise ValueError(f"{path}: missing arrays {sorted(missing)}")
        try:
            return StiffnessMap(data["lower"], data["upper"], data["values"], json.loads(str(data["provenance"])))
        except ValueError as err:
            raise ValueError(f"{path}: {err}") from err


def save_csv(stiffness_map: StiffnessMap, path: str | Path) -> None:
    """Write a map as a CSV table in SI units (format in the module docstring)."""
    grids = np.meshgrid(*stiffness_map.axes, indexing="ij")
    coords = np.stack([g.ravel() for g in grids], -1)
    table = np.hstack([coords, stiffness_map.values.reshape(-1, 5)])
    names = ",".join(f"{c} [{u}]" for c, u in zip(COLUMNS, _SI))
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(HEADER + "\n")
        fh.write("# frame: x' along the radial displacement; inner ring relative to outer ring\n")
        fh.write(f"# provenance: {json.dumps(stiffness_map.provenance)}\n")
        fh.write(names + "\n")
        np.savetxt(fh, table, delimiter=",", fmt="%.12e")


def _parse_columns(line: str, path) -> np.ndarray:
    parts = [p.strip() for p in line.split(",")]
    if len(parts) != len(COLUMNS):
        raise ValueError(f"{path}: expected {len(COLUMNS)} columns {COLUMNS}, got {len(parts)}")
    scale = np.empty(len(COLUMNS))
    for k, (part, name, kind) in enumerate(zip(parts, COLUMNS, _KIND)):
        if "[" not in part or not part.endswith("]"):
            raise ValueError(f"{path}: column {k + 1} needs the form '{name} [unit]'")
        label, unit = part[:-1].split("[", 1)
        label, unit = label.strip(), unit.strip()
        if label != name:
            raise ValueError(f"{path}: column {k + 1} must be '{name} [unit]'")
        if unit not in _UNITS[kind]:
            raise ValueError(f"{path}: column '{name}' must have one of the units {sorted(_UNITS[kind])}")
        scale[k] = _UNITS[kind][unit]
    return scale


def load_csv(path: str | Path) -> StiffnessMap:
    """Read a CSV map (own export or a manufacturer table converted to this layout)."""
    with open(path, encoding="utf-8") as fh:
        lines = fh.read().splitlines()
    if not lines or lines[0].strip() != HEADER:
        raise ValueError(f"{path}: first line must be '{HEADER}'")
    provenance: dict = {}
    body = []
    columns = None
    for line in lines[1:]:
        if line.startswith("#"):
            if line.startswith("# provenance:"):
                try:
                    provenance = json.loads(line.split(":", 1)[1])
                except json.JSONDecodeError as err:
                    raise ValueError(f"{path}: provenance is not valid JSON ({err})") from err
            continue
        if not line.strip():
            continue
        if columns is None:
            columns = _parse_columns(line, path)
        else:
            body.append(line)
    if columns is None or not body:
        raise ValueError(f"{path}: no column line or no data rows")
    try:
        data = np.loadtxt(body, delimiter=",", ndmin=2)
    except ValueError:
        raise ValueError(f"{path}: data rows must be numbers separated by ','") from None
    if data.shape[1] != len(COLUMNS):
        raise ValueError(f"{path}: data rows must have {len(COLUMNS)} values")
    data = data * columns
    for k, name in enumerate(COLUMNS):
        if not np.all(np.isfinite(data[:, k])):
            raise ValueError(f"{path}: column '{name}' has non-finite values")
    axes, index = [], []
    for k in range(4):
        u, inv = np.unique(np.round(data[:, k], 15), return_inverse=True)
        if len(u) < 4:
            raise ValueError(f"{path}: column '{COLUMNS[k]}' needs >= 4 distinct grid values")
        d = np.diff(u)
        if np.ptp(d) > 1e-6 * d.mean():
            raise ValueError(f"{path}: column '{COLUMNS[k]}' grid is not uniformly spaced")
        axes.append(u)
        index.append(inv)
    shape = tuple(len(a) for a in axes)
    if data.shape[0] != np.prod(shape):
        raise ValueError(f"{path}: {data.shape[0]} rows do not form the full grid {shape}")
    values = np.full(shape + (5,), np.nan)
    values[tuple(index)] = data[:, 4:]
    if np.isnan(values).any():
        raise ValueError(f"{path}: grid has duplicate or missing points")
    ur = axes[0]
    if abs(ur[0]) < 1e-6 * (ur[-1] - ur[0]):
        for k in (2, 3):
            if not np.allclose(axes[k], -axes[k][::-1]):
                raise ValueError(f"{path}: column '{COLUMNS[k]}' must be symmetric about 0 to mirror a half map in u_r")
        mirrored = values[:0:-1, :, ::-1, ::-1] * _MIRROR
        values = np.concatenate([mirrored, values], 0)
        ur = np.concatenate([-ur[:0:-1], ur])
    elif not np.isclose(ur[0], -ur[-1], rtol=0, atol=1e-9 * ur[-1]):
        raise ValueError(f"{path}: column 'u_r' must start at 0 or be symmetric about 0")
    lower = np.array([ur[0]] + [a[0] for a in axes[1:]])
    upper = np.array([ur[-1]] + [a[-1] for a in axes[1:]])
    provenance.setdefault("imported_from", str(path))
    return StiffnessMap(lower, upper, values, provenance)
