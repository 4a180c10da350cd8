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
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .ltca import MeshTable

COLUMNS = ("position", "load_N", "ste_m", "stiffness_N_per_m")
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
    )


def load_npz(path: str | Path) -> MeshTable:
    """Read and validate a table written by :func:`save_npz`."""
    with np.load(path, allow_pickle=False) as f:
        for key in ("position", "load", "ste", "stiffness"):
            if key not in f:
                raise ValueError(f"{path}: missing array '{key}'")
        prov = json.loads(str(f["provenance"])) if "provenance" in f else {}
        table = MeshTable(
            position=f["position"].astype(float),
            load=f["load"].astype(float),
            ste=f["ste"].astype(float),
            stiffness=f["stiffness"].astype(float),
            provenance=prov,
        )
    return validate_table(table, str(path))


def save_csv(table: MeshTable, path: str | Path) -> None:
    """Write ``table`` to the documented CSV format."""
    P, L = table.ste.shape
    pos = np.repeat(table.position, L)
    load = np.tile(table.load, P)
    data = np.column_stack((pos, load, table.ste.ravel(), table.stiffness.ravel()))
    header = [f"format: {_FORMAT}"] + [f"{k}: {v}" for k, v in _UNITS.items()]
    header.append("provenance: " + json.dumps(table.provenance))
    with open(path, "w") as fh:
        for line in header:
            fh.write(f"# {line}\n")
        fh.write(",".join(COLUMNS) + "\n")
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
    table = MeshTable(position=pos_u, load=load_u, ste=ste, stiffness=k, provenance=prov)
    return validate_table(table, str(path))
