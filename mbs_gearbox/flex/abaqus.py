"""Write an :class:`~mbs_gearbox.flex.mesh.FEModel` as an Abaqus model: ``.inp`` plus M and K matrix files.

The files are what Abaqus itself writes and what :func:`mbs_gearbox.flex.mesh.import_abaqus_inp`
(Exudyn's ``ImportFromAbaqusInputFile``, ``ReadMassMatrixFromAbaqus``, ``ReadStiffnessMatrixFromAbaqus``)
reads back: a ``*Part`` with ``*Node``, one ``*Element`` block (C3D4 or C3D10) and an ``*Nset`` per
named node set; the matrices in the ``*MATRIX OUTPUT, FORMAT=COORDINATE`` layout, one nonzero per line
``row col  value`` (1-based global DOF numbers, xyz per node, both triangles), as in the ``*_MASS1.mtx``
/ ``*_STIF1.mtx`` files of Abaqus 2021. The input file also carries the material, a solid section and
the matrix-generation step, so Abaqus can rebuild the same matrices from it.

Example
-------
>>> from mbs_gearbox.flex.abaqus import write_abaqus            # doctest: +SKIP
>>> files = write_abaqus(fe_model, "export", name="housing", length_unit=1e-3)   # doctest: +SKIP
>>> sorted(files)                                                # doctest: +SKIP
['inp', 'mass_matrix', 'stiffness_matrix']
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import scipy.sparse as sp

from .mesh import FEModel, export_checks

_TYPES = {4: "C3D4", 10: "C3D10"}


def _nset_lines(nodes: Sequence[int]) -> list[str]:
    ids = np.asarray(nodes, dtype=int) + 1
    return [", ".join(str(i) for i in ids[k : k + 16]) for k in range(0, len(ids), 16)]


def write_matrix(matrix, path: str | Path) -> Path:
    """Write a sparse matrix in the Abaqus ``FORMAT=COORDINATE`` text layout (1-based ``row col  value``)."""
    m = sp.coo_matrix(matrix)
    order = np.lexsort((m.row, m.col))  # column by column, as Abaqus writes them
    path = Path(path)
    with path.open("w") as f:
        for r, c, v in zip(m.row[order] + 1, m.col[order] + 1, m.data[order]):
            f.write(f"{r} {c}  {v:.17e}\n")
    return path


def write_abaqus(
    model: FEModel,
    directory: str | Path,
    name: str = "housing",
    length_unit: float = 1.0,
    node_sets: Mapping[str, Sequence[int]] | None = None,
) -> dict[str, Path]:
    """Write ``model`` as ``<name>.inp``, ``<name>_MASS1.mtx`` and ``<name>_STIF1.mtx`` in ``directory``.

    Parameters
    ----------
    model : FEModel
        With ``elements`` (the Netgen meshes of :mod:`mbs_gearbox.flex.mesh` carry them).
    directory : output folder (created)
    name : file stem
    length_unit : float
        Length of one file unit in m (1e-3 writes mm). The files use the consistent unit system
        (length unit L, N, s; mass unit kg / L): x / L, M * L, K * L, density * L^4, E * L^2, the
        inverse of what :func:`~mbs_gearbox.flex.mesh.import_abaqus_inp` does.
    node_sets : dict name -> 0-based node indices, optional
        Default: ``model.node_sets``.

    Returns
    -------
    dict with the paths under 'inp', 'mass_matrix', 'stiffness_matrix'.
    """
    el, sets, length_unit = export_checks(model, length_unit, node_sets, "write_abaqus")
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    pos = model.positions / length_unit
    lines = [
        "*Heading",
        f"** {name}: written by mbs_gearbox.flex.abaqus (length unit {length_unit:g} m, N, s)",
        "*Part, name=Part-1",
        "*Node",
    ]
    lines += [f"{i + 1}, {x:.17g}, {y:.17g}, {z:.17g}" for i, (x, y, z) in enumerate(pos)]
    lines.append(f"*Element, type={_TYPES[el.shape[1]]}")
    lines += [f"{i + 1}, " + ", ".join(str(n + 1) for n in e) for i, e in enumerate(el)]
    for k, nodes in sets.items():
        lines.append(f"*Nset, nset={k}")
        lines += _nset_lines(nodes)
    lines += ["*Elset, elset=ALL, generate", f"1, {len(el)}, 1", "*Solid Section, elset=ALL, material=MAT", ","]
    lines.append("*End Part")
    mat = model.material
    if mat is not None:
        lines += [
            "*Material, name=MAT",
            "*Density",
            f"{mat.density * length_unit**4:.17g},",
            "*Elastic",
            f"{mat.youngs_modulus * length_unit**2:.17g}, {mat.poissons_ratio:.17g}",
        ]
    lines += [
        "*Step, name=matrices",
        "*Matrix Generate, stiffness, mass",
        "*Matrix Output, stiffness, mass, format=COORDINATE",
        "*End Step",
    ]
    inp = directory / f"{name}.inp"
    inp.write_text("\n".join(lines) + "\n")
    return {
        "inp": inp,
        "mass_matrix": write_matrix(model.fem.GetMassMatrix() * length_unit, directory / f"{name}_MASS1.mtx"),
        "stiffness_matrix": write_matrix(model.fem.GetStiffnessMatrix() * length_unit, directory / f"{name}_STIF1.mtx"),
    }
