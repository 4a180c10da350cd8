"""ANSYS models: import through Exudyn's ``FEMinterface`` ANSYS readers, and a writer of the same files.

The files are the ones Exudyn's readers take (``exudyn.FEM``, Exudyn 1.13):

* nodes (``ReadNodalCoordinatesFromAnsys``): a header line, then ``node x y z`` per line (the
  Workbench named-selection export of mesh nodes); node numbers 1..n in any order.
* elements (``ReadElementsFromAnsysTxt``, the reader of ``ReadElementsFromAnsys``): a header line, then
  ``element type n1 n2 ...`` with element numbers 1, 2, ... in order and type ``Tet4`` or ``Tet10``
  (10-node order of SOLID187 = Abaqus C3D10: corners, then the mid nodes of 1-2, 2-3, 3-1, 1-4, 2-4, 3-4).
* mass and stiffness matrices (``ReadMassMatrixFromAnsys``, ``ReadStiffnessMatrixFromAnsys``): the
  Matrix Market files of APDL ``*SMAT,...,IMPORT,FULL,file.full,STIFF`` / ``*EXPORT,...,MMF``:
  ``%`` comment lines, a size line, then ``row col value`` (1-based equation numbers) of one
  triangle (the reader mirrors every off-diagonal entry).
* DOF mapping (the ``dofMappingVectorFile`` of both matrix readers): ``%`` comment lines, ``N 1``,
  then N node numbers: equation block j (DOFs 3j..3j+2, x y z) belongs to that node.
* components: the node components of the interfaces as APDL ``CMBLOCK`` blocks (as in a ``.cdb``
  file; ``a, -b`` is the range a..b), read by :func:`read_components`.

:func:`import_ansys` then joins the Abaqus import in :func:`mbs_gearbox.flex.mesh.finish_import`
(checks, SI units, outer skin, measurement points), so both formats give the same
:class:`~mbs_gearbox.flex.mesh.FEModel`.

Example
-------
>>> import numpy as np
>>> from mbs_gearbox.flex.ansys import parse_cmblock
>>> text = "CMBLOCK,BORE_A,NODE,        3\\n(8i10)\\n         4         7        -9\\n"
>>> {k: v.tolist() for k, v in parse_cmblock(text).items()}   # 0-based: nodes 4 and 7..9
{'BORE_A': [3, 6, 7, 8]}
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import scipy.sparse as sp

from .errors import InputError
from .geometry import Material
from .mesh import FEModel, export_checks, finish_import, require_files

#: model keys of the files of an ANSYS model, in reading order
FILE_KEYS = ("nodes", "elements", "mass_matrix", "stiffness_matrix", "dof_mapping", "components")
_TYPES = {4: "Tet4", 10: "Tet10"}


def parse_cmblock(text: str, where: str = "components") -> dict[str, np.ndarray]:
    """Node components (``CMBLOCK,NAME,NODE,count`` + a Fortran format line + the numbers) as 0-based
    sorted node arrays; element components are skipped. A negative entry -b after a means a..b."""
    lines = text.splitlines()
    out: dict[str, np.ndarray] = {}
    i = 0
    while i < len(lines):
        head = lines[i].strip()
        i += 1
        if not head.upper().startswith("CMBLOCK"):
            continue
        parts = [p.strip() for p in head.split(",")]
        if len(parts) < 4:
            raise InputError("components", f"{where}: line {i}: expected 'CMBLOCK,NAME,NODE,count', got {head!r}")
        name, entity, count = parts[1], parts[2].upper(), int(parts[3])
        fmt = re.match(r"\(\s*(\d+)\s*i\s*(\d+)\s*\)", lines[i].strip(), re.IGNORECASE) if i < len(lines) else None
        if fmt is None:
            raise InputError("components", f"{where}: line {i + 1}: expected a format line such as '(8i10)'")
        width = int(fmt.group(2))
        i += 1
        values: list[int] = []
        while len(values) < count and i < len(lines):
            row = lines[i].rstrip("\n")
            values += [int(row[k : k + width]) for k in range(0, len(row), width) if row[k : k + width].strip()]
            i += 1
        if len(values) != count:
            raise InputError(
                "components", f"{where}: component {name!r} announces {count} entries, holds {len(values)}"
            )
        if entity != "NODE":
            continue
        nodes: list[int] = []
        for v in values:
            if v < 0:
                nodes.extend(range(nodes[-1] + 1, -v + 1))
            else:
                nodes.append(v)
        out[name] = np.array(sorted(set(nodes)), dtype=int) - 1
    return out


def read_components(path: str | Path) -> dict[str, np.ndarray]:
    """The node components (``CMBLOCK``) of a file, name -> 0-based node indices."""
    path = Path(path)
    require_files({"components": path})
    return parse_cmblock(path.read_text(), path.name)


def _node_numbers(path: Path) -> np.ndarray:
    """First column of the nodes file (the node numbers), checked to be 1..n."""
    rows = [line.split() for line in path.read_text().splitlines()[1:] if line.strip()]
    try:
        numbers = np.array([int(r[0]) for r in rows], dtype=int)
        if any(len(r) != 4 for r in rows):
            raise ValueError("expected 4 columns 'node x y z'")
    except (ValueError, IndexError) as err:
        raise InputError("nodes", f"not an ANSYS node list (header line, then 'node x y z'): {err}", path) from err
    if len(numbers) == 0 or not np.array_equal(np.sort(numbers), np.arange(1, len(numbers) + 1)):
        raise InputError("nodes", f"node numbers must be 1..n without gaps ({len(numbers)} nodes read)", path)
    return numbers


def _check_one_triangle(path: Path, key: str) -> None:
    """The MMF holds one triangle (the reader mirrors off-diagonals: both triangles would double them)."""
    with path.open() as f:
        head = f.readline().lower()
    if head.startswith("%%matrixmarket") and "general" in head:
        raise InputError(key, "a 'general' Matrix Market file; the ANSYS reader takes one triangle ('symmetric')", path)
    try:
        with warnings.catch_warnings():  # an empty file is reported below, not as a numpy warning
            warnings.simplefilter("ignore", UserWarning)
            data = np.loadtxt(path, comments="%", ndmin=2)[1:]
    except ValueError as err:
        raise InputError(key, f"not a Matrix Market coordinate file: {err}", path) from err
    if len(data) == 0:
        raise InputError(key, "holds no matrix entries", path)
    off = data[data[:, 0] != data[:, 1]]
    if np.any(off[:, 0] > off[:, 1]) and np.any(off[:, 0] < off[:, 1]):
        raise InputError(key, "holds entries of both triangles; the ANSYS reader takes one and mirrors it", path)


def import_ansys(
    nodes: str | Path,
    elements: str | Path,
    mass_matrix: str | Path,
    stiffness_matrix: str | Path,
    dof_mapping: str | Path,
    components: str | Path,
    node_sets: Sequence[str],
    material: Material | None = None,
    length_unit: float = 1.0,
    points: Mapping[str, Sequence[float]] | None = None,
) -> FEModel:
    """Import an ANSYS model through Exudyn's ``FEMinterface`` readers (files: see the module doc).

    Parameters
    ----------
    nodes, elements, mass_matrix, stiffness_matrix, dof_mapping, components : paths
    node_sets : names of the interface node components (must exist in ``components``, non-empty)
    material : Material, optional
    length_unit : float
        Length of one file unit in m; the files are one consistent unit system (for mm: mm, N, s, t),
        converted to SI as the Abaqus import does.
    points : dict name -> position (m), snapped to the outer skin

    Returns
    -------
    FEModel, the same as :func:`mbs_gearbox.flex.mesh.import_abaqus_inp` gives for the same mesh.

    Bad input raises :class:`~mbs_gearbox.flex.errors.InputError` naming the key and the file.
    """
    from exudyn.FEM import FEMinterface, ReadElementsFromAnsysTxt

    files = {
        k: Path(v) for k, v in zip(FILE_KEYS, (nodes, elements, mass_matrix, stiffness_matrix, dof_mapping, components))
    }
    require_files(files)
    sets = read_components(files["components"])
    numbers = _node_numbers(files["nodes"])
    for key in ("mass_matrix", "stiffness_matrix"):
        _check_one_triangle(files[key], key)
    fem = FEMinterface()
    fem.ReadNodalCoordinatesFromAnsys(str(files["nodes"]))
    try:
        # the reader behind FEMinterface.ReadElementsFromAnsys, without its VolumeToSurfaceElements: the
        # surface is rebuilt vectorised by finish_import (the Python loop took ~1 ms per element)
        fem.elements.append(ReadElementsFromAnsysTxt(str(files["elements"])))
    except (ValueError, IndexError, KeyError) as err:
        raise InputError("elements", f"not an ANSYS element list ({err})", files["elements"]) from err
    el = [e for k, e in fem.elements[0].items() if k != "Name"]
    if any(np.asarray(e).size and (np.min(e) < 0 or np.max(e) >= len(numbers)) for e in el):
        raise InputError(
            "elements", f"elements refer to nodes outside 1..{len(numbers)} of the nodes file", files["elements"]
        )
    for key, read in (
        ("mass_matrix", fem.ReadMassMatrixFromAnsys),
        ("stiffness_matrix", fem.ReadStiffnessMatrixFromAnsys),
    ):
        try:
            read(str(files[key]), str(files["dof_mapping"]))
        except (ValueError, IndexError) as err:
            raise InputError("dof_mapping", f"does not fit {files[key].name} ({err})", files["dof_mapping"]) from err
    return finish_import(fem, files, sets, node_sets, material=material, length_unit=length_unit, points=points)


def _write_mmf(matrix, order: np.ndarray, path: Path) -> Path:
    """Lower triangle of P A P^T (P: equation j <- node order[j], 3 DOFs each) as symmetric MMF."""
    dofs = (3 * order[:, None] + np.arange(3)).ravel()
    m = sp.tril(sp.csr_matrix(matrix)[dofs][:, dofs]).tocoo()
    lines = ["%%MatrixMarket matrix coordinate real symmetric", f"{m.shape[0]} {m.shape[1]} {m.nnz}"]
    lines += [f"{r} {c} {v:.17e}" for r, c, v in zip(m.row + 1, m.col + 1, m.data)]
    path.write_text("\n".join(lines) + "\n")
    return path


def write_ansys(
    model: FEModel,
    directory: str | Path,
    name: str = "housing",
    length_unit: float = 1.0,
    node_sets: Mapping[str, Sequence[int]] | None = None,
    equation_order: Sequence[int] | None = None,
) -> dict[str, Path]:
    """Write ``model`` as the ANSYS files that :func:`import_ansys` (Exudyn's readers) takes.

    Parameters
    ----------
    model : FEModel with ``elements``
    directory : output folder (created)
    name : file stem
    length_unit : float
        Length of one file unit in m: x / L, M * L, K * L (the inverse of the import).
    node_sets : dict name -> 0-based node indices, optional (default ``model.node_sets``)
    equation_order : node order of the matrix equations (a permutation of the nodes), optional
        An ANSYS solver numbers its equations in its own order; the DOF mapping file undoes it.

    Returns
    -------
    dict key (:data:`FILE_KEYS`) -> path
    """
    el, sets, length_unit = export_checks(model, length_unit, node_sets, "write_ansys")
    n = model.n_nodes
    order = np.arange(n) if equation_order is None else np.asarray(equation_order, dtype=int)
    if not np.array_equal(np.sort(order), np.arange(n)):
        raise ValueError(f"write_ansys: equation_order must be a permutation of the {n} nodes")
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    files = {k: directory / f"{name}_{k}.{'cdb' if k == 'components' else 'txt'}" for k in FILE_KEYS}
    files["mass_matrix"] = directory / f"{name}_MASS.mmf"
    files["stiffness_matrix"] = directory / f"{name}_STIFF.mmf"
    pos = model.positions / length_unit
    rows = ["Node Number\tX Location\tY Location\tZ Location"]
    rows += [f"{i + 1}\t{x:.17g}\t{y:.17g}\t{z:.17g}" for i, (x, y, z) in enumerate(pos)]
    files["nodes"].write_text("\n".join(rows) + "\n")
    kind = _TYPES[el.shape[1]]
    rows = ["Element Number\tElement Type\tNodes"]
    rows += [f"{i + 1}\t{kind}\t" + " ".join(str(v + 1) for v in e) for i, e in enumerate(el)]
    files["elements"].write_text("\n".join(rows) + "\n")
    _write_mmf(model.fem.GetMassMatrix() * length_unit, order, files["mass_matrix"])
    _write_mmf(model.fem.GetStiffnessMatrix() * length_unit, order, files["stiffness_matrix"])
    rows = ["%%MatrixMarket matrix array integer general", f"{n} 1"] + [str(v + 1) for v in order]
    files["dof_mapping"].write_text("\n".join(rows) + "\n")
    blocks = []
    for k, nodes in sets.items():
        ids = np.asarray(nodes, dtype=int) + 1
        blocks += [f"CMBLOCK,{k},NODE,{len(ids):9d}", "(8i10)"]
        blocks += ["".join(f"{v:10d}" for v in ids[j : j + 8]) for j in range(0, len(ids), 8)]
    files["components"].write_text("\n".join(blocks) + "\n")
    return files
