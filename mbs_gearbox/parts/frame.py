"""The rotation between gearbox coordinates (model file) and the simulation frame (shafts along z).

The ``mbs`` layer spins every shaft about global z. A model whose (parallel) shafts run along another
direction ``e`` is rotated as a whole by ``R`` with ``R e = z``: simulation coordinates are
``x_sim = R x_gearbox``; recorded vectors are turned back with ``R.T``.

A model with a worm pair (crossed, perpendicular shafts) is rotated so that the wheel shafts run along
z and the worm shafts along y (``Frame.worm_axis`` = the worm direction in gearbox coordinates); the
worm bodies of :mod:`mbs_gearbox.mbs.worm` carry a reference rotation that turns their spin axis onto y.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import GearboxModel


@dataclass(frozen=True)
class Frame:
    """``rotation`` R (3, 3): simulation = R @ gearbox; ``axis``: the common shaft direction (gearbox)."""

    rotation: np.ndarray
    axis: np.ndarray
    worm_axis: np.ndarray | None = None

    def to_sim(self, v) -> np.ndarray:
        return self.rotation @ np.asarray(v, float)

    def to_gearbox(self, v) -> np.ndarray:
        """Turn vector(s) back to gearbox coordinates; ``v`` has shape (3,) or (..., 3)."""
        return np.asarray(v, float) @ self.rotation

    @property
    def axis_aligned(self) -> bool:
        """True if R maps the coordinate axes onto coordinate axes (a signed permutation)."""
        return bool(np.allclose(np.abs(self.rotation).max(axis=1), 1.0))


def rotation_to_z(e: np.ndarray) -> np.ndarray:
    """Proper rotation R with R e = z; a signed permutation when e is a coordinate axis."""
    e = np.asarray(e, float) / np.linalg.norm(e)
    z = np.array([0.0, 0.0, 1.0])
    for i in range(3):
        if abs(abs(e[i]) - 1.0) < 1e-12:
            s = np.sign(e[i])
            if i == 2:
                return np.diag([1.0, s, s])  # z -> z, or -z -> z by a half turn about x
            # cyclic permutation brings axis i to z; the sign flip of a second row keeps det = +1
            rows = [(i + 1) % 3, (i + 2) % 3, i]
            R = np.eye(3)[rows]
            R[2] *= s
            R[1] *= s
            return R
    v = np.cross(e, z)
    c = float(e @ z)
    K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + K + K @ K / (1.0 + c)


def model_frame(model: GearboxModel) -> Frame:
    """The simulation frame of ``model``.

    Raises
    ------
    ValueError
        For a shaft not parallel to the first one (crossed shafts) in a model without worm pairs.
    """
    if any(p.kind == "worm" for p in model.gear_pairs):
        return worm_frame(model)
    e = np.asarray(model.shafts[0].direction, float)
    for s in model.shafts[1:]:
        if abs(abs(float(np.dot(e, s.direction))) - 1.0) > 1e-9:
            raise ValueError(
                f"worm pairs are not supported in the time domain yet: shaft {s.name!r} is not "
                f"parallel to shaft {model.shafts[0].name!r} (crossed shafts)"
            )
    R = rotation_to_z(e)
    assert np.allclose(R @ e, [0, 0, 1]) and np.isclose(np.linalg.det(R), 1.0)
    return Frame(R, e / np.linalg.norm(e))


def worm_frame(model: GearboxModel) -> Frame:
    """The simulation frame of a model with worm pairs: wheel shafts along z, worm shafts along y.

    Raises
    ------
    ValueError
        If the worm and wheel shafts of the first worm pair are not perpendicular, or another shaft is
        parallel to neither.
    """
    pair = next(p for p in model.gear_pairs if p.kind == "worm")
    e_worm = np.asarray(model.shaft(model.gear(pair.driving).shaft).direction, float)
    e_wheel = np.asarray(model.shaft(model.gear(pair.driven).shaft).direction, float)
    e_worm, e_wheel = e_worm / np.linalg.norm(e_worm), e_wheel / np.linalg.norm(e_wheel)
    if abs(e_worm @ e_wheel) > 1e-9:
        raise ValueError(
            f"gear_pairs: worm pair {pair.name!r}: the worm and wheel shafts must be perpendicular "
            f"(cos = {e_worm @ e_wheel:.3g})"
        )
    for s in model.shafts:
        d = np.asarray(s.direction, float) / np.linalg.norm(s.direction)
        if min(abs(abs(d @ e_worm) - 1.0), abs(abs(d @ e_wheel) - 1.0)) > 1e-9:
            raise ValueError(
                f"shafts: shaft {s.name!r} is parallel to neither the worm nor the wheel shaft of "
                f"worm pair {pair.name!r}"
            )
    R = np.vstack((np.cross(e_worm, e_wheel), e_worm, e_wheel))
    assert np.allclose(R @ e_worm, [0, 1, 0]) and np.isclose(np.linalg.det(R), 1.0)
    return Frame(R, e_wheel, e_worm)
