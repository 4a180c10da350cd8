"""Save and load :class:`~mbs_gearbox.gears.ltca.MeshTable` as NPZ or CSV.

CSV format (importable from FE or other gear software)::

    # format: mbs_gearbox mesh table 1
    # position: fraction of one mesh cycle [-], periodic, in [0, 1)
    # load_N: force along the transverse line of action [N]
    # ste_m: static transmission error along the transverse line of action [m]
    # stiffness_N_per_m: mesh stiffness dF/dSTE [N/m]
    # provenance: {"method": "...", ...}          (JSON, optional)
    position,load_N,ste_m,stiffness_N_per_m
    0.0,500.0,3.1e-06,2.9e8
    ...

One row per (position, load) pair; the rows must fill the full grid (any
order). Lines starting with ``#`` before the column header are ``key: value``
metadata.

Load distribution across the face width (optional, for the sliced mesh): the metadata lines
``slice_position_m: [z_0, ..., z_{S-1}]`` (slice centres from the face centre, increasing in the
direction in which the helix moves the contact along the line of action) and ``slice_width_m: [...]``
(JSON lists), and one column ``slice_load_N_<j>`` per slice j = 0..S-1: the force that slice carries
at that position and load [N]; the slice loads of a row add up to its ``load_N``::

    # slice_position_m: [-0.005, 0.0, 0.005]
    # slice_width_m: [0.005, 0.005, 0.005]
    position,load_N,ste_m,stiffness_N_per_m,slice_load_N_0,slice_load_N_1,slice_load_N_2
    0.0,500.0,3.1e-06,2.9e8,160.0,170.0,170.0
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .ltca import MeshTable

COLUMNS = ("position", "load_N", "ste_m", "stiffness_N_per_m")
SLICE_COLUMN = "slice_load_N_"
_FORMAT = "mbs_gearbox mesh table 1"
_UNITS = {
    "position": "fraction of one mesh cycle [-], periodic, in [0, 1)",
    "load_N": "force along the transverse line of action [N]",
    "ste_m": "static transmission error along the transverse line of action [m]",
    "stiffness_N_per_m": "mesh stiffness dF/dSTE [N/m]",
}


def validate_table(table: MeshTable, source: str = "table") -> MeshTable:
    """Check grids and values; raise ``ValueError`` naming ``source`` and the column."""
    pos, load = np.asarray(table.position), np.asarray(table.load)
    P, L = pos.size, load.size
    if P < 2 or np.any(np.diff(pos) <= 0) or pos[0] < 0 or pos[-1] >= 1:
        raise ValueError(f"{source}: column 'position' must be strictly increasing in [0, 1) with >= 2 values")
    if L < 1 or np.any(np.diff(load) <= 0) or load[0] < 0:
        raise ValueError(f"{source}: column 'load_N' must be strictly increasing and >= 0")
    for name, arr in (("ste_m", table.ste), ("stiffness_N_per_m", table.stiffness)):
        if np.shape(arr) != (P, L):
            raise ValueError(f"{source}: column '{name}' has shape {np.shape(arr)}, expected {(P, L)}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{source}: column '{name}' has non-finite values")
    if np.any(table.stiffness <= 0):
        raise ValueError(f"{source}: column 'stiffness_N_per_m' must be > 0")
    if L > 1 and np.any(np.diff(table.ste, axis=1) <= 0):
        raise ValueError(f"{source}: column 'ste_m' must increase with load_N at every position")
    S = table.n_slices
    if S:
        z, w, sl = np.asarray(table.slice_position), np.asarray(table.slice_width), np.asarray(table.slice_load)
        if z.shape != (S,) or w.shape != (S,):
            raise ValueError(f"{source}: slice_position_m and slice_width_m need one value per slice ({S})")
        if np.any(np.diff(z) <= 0) or np.any(w <= 0):
            raise ValueError(f"{source}: slice_position_m must increase and slice_width_m be > 0")
        if not np.all(np.isfinite(sl)) or np.any(sl < 0):
            raise ValueError(f"{source}: columns 'slice_load_N_<j>' must be finite and >= 0")
        err = np.abs(sl.sum(axis=2) - load[None, :])
        if np.any(err > 1e-6 * max(float(load[-1]), 1.0)):
            raise ValueError(
                f"{source}: the slice loads (columns 'slice_load_N_<j>') must add up to load_N in every row; "
                f"largest difference {err.max():.4g} N"
            )
    return table


def save_npz(table: MeshTable, path: str | Path) -> None:
    """Write ``table`` to a compressed NPZ file (provenance as JSON)."""
    np.savez_compressed(
        path,
        position=table.position,
        load=table.load,
        ste=table.ste,
        stiffness=table.stiffness,
        provenance=json.dumps(table.provenance),
        format=_FORMAT,
        slice_load=table.slice_load,
        slice_position=table.slice_position,
        slice_width=table.slice_width,
    )


def load_npz(path: str | Path) -> MeshTable:
    """Read and validate a table written by :func:`save_npz`."""
    with np.load(path, allow_pickle=False) as f:
        for key in ("position", "load", "ste", "stiffness"):
            if key not in f:
                raise ValueError(f"{path}: missing array '{key}'")
        prov = json.loads(str(f["provenance"])) if "provenance" in f else {}
        sliced = {k: f[k].astype(float) for k in ("slice_load", "slice_position", "slice_width") if k in f}
        table = MeshTable(
            position=f["position"].astype(float),
            load=f["load"].astype(float),
            ste=f["ste"].astype(float),
            stiffness=f["stiffness"].astype(float),
            provenance=prov,
            **sliced,
        )
    return validate_table(table, str(path))


def save_csv(table: MeshTable, path: str | Path) -> None:
    """Write ``table`` to the documented CSV format."""
    P, L = table.ste.shape
    pos = np.repeat(table.position, L)
    load = np.tile(table.load, P)
    S = table.n_slices
    data = np.column_stack((pos, load, table.ste.ravel(), table.stiffness.ravel(), table.slice_load.reshape(P * L, S)))
    header = [f"format: {_FORMAT}"] + [f"{k}: {v}" for k, v in _UNITS.items()]
    header.append("provenance: " + json.dumps(table.provenance))
    if S:
        header.append("slice_position_m: " + json.dumps(np.asarray(table.slice_position).tolist()))
        header.append("slice_width_m: " + json.dumps(np.asarray(table.slice_width).tolist()))
    with open(path, "w") as fh:
        for line in header:
            fh.write(f"# {line}\n")
        fh.write(",".join(COLUMNS + tuple(f"{SLICE_COLUMN}{j}" for j in range(S))) + "\n")
        np.savetxt(fh, data, delimiter=",", fmt="%.12g")


def load_csv(path: str | Path) -> MeshTable:
    """Read and validate a CSV mesh table (see module docstring for the format)."""
    meta: dict[str, str] = {}
    with open(path) as fh:
        lines = fh.readlines()
    i = 0
    while i < len(lines) and lines[i].startswith("#"):
        key, _, value = lines[i][1:].partition(":")
        meta[key.strip()] = value.strip()
        i += 1
    if i >= len(lines):
        raise ValueError(f"{path}: no column header line")
    cols = [c.strip() for c in lines[i].split(",")]
    missing = [c for c in COLUMNS if c not in cols]
    if missing:
        raise ValueError(f"{path}: missing column(s) {missing}; the column line must hold {', '.join(COLUMNS)}")
    try:
        data = np.loadtxt(lines[i + 1 :], delimiter=",", ndmin=2)
    except ValueError:
        raise ValueError(f"{path}: the data rows after the column line must be numbers separated by ','") from None
    if data.shape[1] != len(cols):
        raise ValueError(f"{path}: rows have {data.shape[1]} values, header has {len(cols)} columns")
    c = {name: data[:, cols.index(name)] for name in COLUMNS}
    for name in COLUMNS:
        if not np.all(np.isfinite(c[name])):
            raise ValueError(f"{path}: column '{name}' has non-finite values")
    pos_u, ip = np.unique(c["position"], return_inverse=True)
    load_u, il = np.unique(c["load_N"], return_inverse=True)
    P, L = pos_u.size, load_u.size
    if data.shape[0] != P * L or np.unique(ip * L + il).size != P * L:
        raise ValueError(
            f"{path}: rows do not fill the full grid of {P} positions x {L} loads (columns 'position', 'load_N')"
        )
    ste = np.empty((P, L))
    k = np.empty((P, L))
    ste[ip, il] = c["ste_m"]
    k[ip, il] = c["stiffness_N_per_m"]
    prov = {}
    if "provenance" in meta:
        try:
            prov = json.loads(meta["provenance"])
        except json.JSONDecodeError:
            prov = {"text": meta["provenance"]}
    prov.setdefault("source_file", str(path))
    sliced = _slice_columns(path, cols, data, meta, ip, il, (P, L))
    table = MeshTable(position=pos_u, load=load_u, ste=ste, stiffness=k, provenance=prov, **sliced)
    return validate_table(table, str(path))


def _slice_columns(path, cols: list[str], data: np.ndarray, meta: dict, ip, il, shape: tuple[int, int]) -> dict:
    """The optional load distribution of a CSV table: the columns ``slice_load_N_<j>`` and their metadata."""
    names = [c for c in cols if c.startswith(SLICE_COLUMN)]
    if not names:
        return {}
    S = len(names)
    if names != [f"{SLICE_COLUMN}{j}" for j in range(S)]:
        raise ValueError(f"{path}: slice columns must be {SLICE_COLUMN}0 ... {SLICE_COLUMN}{S - 1} in order")
    out: dict = {}
    for key in ("slice_position_m", "slice_width_m"):
        try:
            v = np.asarray(json.loads(meta[key]), float)
        except (KeyError, json.JSONDecodeError, TypeError, ValueError) as exc:
            raise ValueError(f"{path}: the slice columns need the header line '# {key}: [...]' (JSON list)") from exc
        out[key[:-2]] = v
    sl = np.empty(shape + (S,))
    for j, name in enumerate(names):
        sl[ip, il, j] = data[:, cols.index(name)]
    return {"slice_load": sl, "slice_position": out["slice_position"], "slice_width": out["slice_width"]}
