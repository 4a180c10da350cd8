"""Surface selections on a meshed part without named interface faces: mounts and measurement points.

A :class:`FaceSelector` picks boundary nodes of a mesh by one of three rules:

* ``faces``: whole faces of the geometry, by their CAD name (str) or their index (int, as listed by
  the import report);
* ``point`` + ``normal`` + ``radius``: the boundary nodes on the plane through ``point`` with unit
  normal ``normal`` (within the distance tolerance) inside the disc of ``radius`` about ``point``,
  e.g. the contact face of a foot or the seat of a foundation bolt;
* ``point`` + ``radius``: the boundary nodes inside the ball of ``radius`` about ``point``.

Example
-------
>>> import numpy as np
>>> from mbs_gearbox.flex.selection import FaceSelector, select_nodes
>>> pos = np.array([[0, 0, 0], [0.01, 0, 0], [0.05, 0, 0], [0, 0, 0.002]], float)
>>> foot = FaceSelector("f1", point=(0, 0, 0), normal=(0, 0, 1), radius=0.02)
>>> select_nodes(foot, pos, np.arange(4), {}, [], tolerance=1e-3).tolist()
[0, 1]
>>> select_nodes(FaceSelector("f1", point=(0, 0, 0), radius=0.02), pos, np.arange(4), {}, [], 1e-3).tolist()
[0, 1, 3]
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from .errors import InputError


@dataclass(frozen=True)
class FaceSelector:
    """Named selection of surface nodes (see the module doc for the rules).

    Parameters
    ----------
    name : str
        Interface or point name (used in errors as ``<key>.<name>``).
    faces : tuple of str (CAD face name) or int (face index)
    point : (3,) m, optional
    normal : (3,) unit vector, optional (only with ``point``)
    radius : float, m (with ``point``)
    """

    name: str
    faces: tuple[str | int, ...] = ()
    point: tuple[float, float, float] | None = None
    normal: tuple[float, float, float] | None = None
    radius: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "faces", tuple(self.faces))
        by_point = self.point is not None
        if bool(self.faces) == by_point:
            raise InputError(self.name, "give either faces (CAD names or face indices) or a point with a radius")
        if by_point:
            p = np.asarray(self.point, float)
            if p.shape != (3,) or not np.all(np.isfinite(p)):
                raise InputError(f"{self.name}.point", f"must be 3 finite numbers in m, got {self.point!r}")
            object.__setattr__(self, "point", tuple(float(v) for v in p))
            if self.radius is None or not (float(self.radius) > 0 and np.isfinite(self.radius)):
                raise InputError(f"{self.name}.radius", f"must be a length > 0 m with a point, got {self.radius!r}")
            object.__setattr__(self, "radius", float(self.radius))
        if self.normal is not None:
            if not by_point:
                raise InputError(f"{self.name}.normal", "a plane needs a point and a radius as well")
            n = np.asarray(self.normal, float)
            if n.shape != (3,) or abs(np.linalg.norm(n) - 1.0) > 1e-6:
                raise InputError(f"{self.name}.normal", f"must be a unit vector (|n| = 1 +- 1e-6), got {self.normal!r}")
            object.__setattr__(self, "normal", tuple(float(v) for v in n))
        for f in self.faces:
            if not isinstance(f, (str, int)) or isinstance(f, bool):
                raise InputError(f"{self.name}.faces", f"entries must be CAD face names or face indices, got {f!r}")


def select_nodes(
    sel: FaceSelector,
    positions: np.ndarray,
    boundary_nodes: np.ndarray,
    face_nodes: Mapping[int, np.ndarray],
    face_names: Sequence[str],
    tolerance: float,
    key: str = "mounts",
) -> np.ndarray:
    """Sorted node indices selected by ``sel``; :class:`InputError` (key ``<key>.<name>``) if none.

    Parameters
    ----------
    sel : FaceSelector
    positions : (n, 3) node positions, m
    boundary_nodes : indices of the nodes on the boundary
    face_nodes : face index -> its nodes
    face_names : CAD name of each face ('' for none)
    tolerance : distance from the plane counted as on it, m
    key : model key of the selections (for the error)
    """
    where = f"{key}.{sel.name}"
    if sel.faces:
        chosen: set[int] = set()
        for f in sel.faces:
            ids = [f] if isinstance(f, int) else [i for i, n in enumerate(face_names) if n == f]
            if not ids or any(i not in face_nodes for i in ids):
                named = sorted({n for n in face_names if n})
                raise InputError(
                    f"{where}.faces",
                    f"no face {f!r}; the faces are indices 0..{len(face_names) - 1}"
                    + (f", CAD names {named}" if named else " (the file names none)"),
                )
            for i in ids:
                chosen.update(np.asarray(face_nodes[i]).tolist())
        return np.array(sorted(chosen), dtype=int)
    b = np.asarray(boundary_nodes, dtype=int)
    d = positions[b] - np.asarray(sel.point)
    if sel.normal is None:
        dist = np.linalg.norm(d, axis=1)
        mask = dist <= sel.radius
        rule = f"within {sel.radius:g} m of the point {list(sel.point)}"
    else:
        n = np.asarray(sel.normal)
        off = d @ n
        dist = np.linalg.norm(d - off[:, None] * n, axis=1)
        mask = (np.abs(off) <= tolerance) & (dist <= sel.radius)
        plane = f"the plane through {list(sel.point)} normal {list(sel.normal)} (+- {tolerance:g} m)"
        rule = f"on {plane} within {sel.radius:g} m"
    if not mask.any():
        nearest = float(np.min(np.linalg.norm(d, axis=1)))
        raise InputError(where, f"no surface node {rule}; the nearest surface node is {nearest:.4g} m from the point")
    return np.sort(b[mask])
