"""The radiating housing surface a run with a flexible housing attaches (``housing_surface.npz``).

Layout in ``docs/recording.md``: surface nodes, triangular faces, outward normals and areas, and the
maps from the modal velocities and the housing's frame velocity to the face normal velocities.
"""

from __future__ import annotations

import io
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Surface:
    """Radiating housing surface of attachment ``housing_surface.npz``.

    ``face_rigid`` (n_f, 6) and ``face_modes`` (n_f, m) map the frame velocity
    ``[vx, vy, vz, wx, wy, wz]`` and the modal velocities to the face normal velocities.

    Examples
    --------
    >>> buf = io.BytesIO()
    >>> np.savez(buf, nodes=np.eye(3), faces=np.array([[0, 1, 2]]), normals=np.ones((1, 3)) / 3**0.5,
    ...          areas=np.array([0.866]), face_modes=np.ones((1, 2)))
    >>> s = Surface.from_npz(buf.getvalue())
    >>> s.face_matrix.shape, s.total_area  # no face_rigid stored: the frame does not move the faces
    ((1, 8), 0.866)
    """

    nodes: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    areas: np.ndarray
    face_modes: np.ndarray
    face_rigid: np.ndarray
    point_names: tuple[str, ...] = ()

    @classmethod
    def from_npz(cls, data: bytes) -> "Surface":
        """Parse the attachment bytes."""
        z = np.load(io.BytesIO(data), allow_pickle=False)
        n_f = z["faces"].shape[0]
        rigid = z["face_rigid"] if "face_rigid" in z.files else np.zeros((n_f, 6))
        names = tuple(str(s) for s in z["point_names"]) if "point_names" in z.files else ()
        return cls(z["nodes"], z["faces"].astype(np.intp), z["normals"], z["areas"], z["face_modes"], rigid, names)

    @property
    def face_matrix(self) -> np.ndarray:
        """``[face_rigid, face_modes]`` (n_f, 6 + m): normal velocity per unit
        ``[frame_velocity, qd]``."""
        return np.hstack([self.face_rigid, self.face_modes])

    @property
    def total_area(self) -> float:
        """Radiating area [m^2]."""
        return float(self.areas.sum())
