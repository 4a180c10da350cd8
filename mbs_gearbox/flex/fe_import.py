"""One entry to the import of external FE models, whatever their format (``housing.fe.format``).

Every format gives the same :class:`~mbs_gearbox.flex.mesh.FEModel` through
:func:`~mbs_gearbox.flex.mesh.finish_import`, so interfaces, surfaces and the cache
(:func:`~mbs_gearbox.flex.build.reduce_imported`, keyed by the contents of :func:`fe_files`)
behave alike.

Example
-------
>>> from mbs_gearbox.flex.fe_import import FILE_KEYS
>>> FILE_KEYS["abaqus"]
('file', 'mass_matrix', 'stiffness_matrix')
>>> FILE_KEYS["ansys"]
('nodes', 'elements', 'mass_matrix', 'stiffness_matrix', 'dof_mapping', 'components')
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from . import ansys
from .errors import InputError
from .geometry import Material
from .mesh import FEModel, import_abaqus_inp, read_abaqus_node_sets, require_files

#: file keys of each format (the model keys below ``housing.fe``), the first the one holding the mesh
FILE_KEYS: dict[str, tuple[str, ...]] = {
    "abaqus": ("file", "mass_matrix", "stiffness_matrix"),
    "ansys": ansys.FILE_KEYS,
}


def _check_format(fmt: str) -> None:
    if fmt not in FILE_KEYS:
        raise InputError("format", f"unknown FE format {fmt!r}; allowed: {', '.join(repr(k) for k in FILE_KEYS)}")


def fe_files(fmt: str, files: Mapping[str, str | Path]) -> dict[str, Path]:
    """The files of a model of format ``fmt`` in key order, checked: every key given, every file there."""
    _check_format(fmt)
    missing = [k for k in FILE_KEYS[fmt] if not files.get(k)]
    if missing:
        raise InputError(
            missing[0], f"format {fmt!r} needs the files {', '.join(FILE_KEYS[fmt])}; this one is not given"
        )
    out = {k: Path(files[k]) for k in FILE_KEYS[fmt]}
    require_files(out)
    return out


def node_sets_in_file(fmt: str, files: Mapping[str, str | Path]) -> dict[str, np.ndarray]:
    """The named node sets a model offers (Abaqus ``*Nset``, ANSYS node components), 0-based."""
    f = fe_files(fmt, files)
    return read_abaqus_node_sets(f["file"]) if fmt == "abaqus" else ansys.read_components(f["components"])


def import_fe(
    fmt: str,
    files: Mapping[str, str | Path],
    node_sets: Sequence[str],
    material: Material | None = None,
    length_unit: float = 1.0,
    points: Mapping[str, Sequence[float]] | None = None,
) -> FEModel:
    """Import a model of format ``fmt`` ('abaqus' or 'ansys') from ``files`` (keys :data:`FILE_KEYS`)."""
    f = fe_files(fmt, files)
    if fmt == "abaqus":
        return import_abaqus_inp(
            f["file"],
            node_sets,
            f["mass_matrix"],
            f["stiffness_matrix"],
            material=material,
            length_unit=length_unit,
            points=points,
        )
    return ansys.import_ansys(
        *f.values(), node_sets=node_sets, material=material, length_unit=length_unit, points=points
    )
