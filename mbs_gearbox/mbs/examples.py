"""Small example models built from the ``mbs`` blocks (used by tests, benchmarks and docs).

The force laws are arguments, so the same topology runs with test fixtures, built-in connectors or the
real laws of ``gears/`` and ``bearings/``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np

from mbs_gearbox.mbs.bearing_element import BearingElement, BearingLaw, add_bearing, add_linear_bearing
from mbs_gearbox.mbs.mesh_element import FullMeshLaw, MeshElement, NormalForceLaw, add_loa_mesh, add_mesh
from mbs_gearbox.mbs.nodes import RigidBody, add_rigid_body


@dataclass(frozen=True)
class SpurPairGeometry:
    """Two spur gears on parallel z shafts; gear 2 sits at +x of gear 1 (SI units)."""

    z1: int = 20
    z2: int = 30
    module: float = 4e-3
    pressure_angle: float = np.radians(20.0)
    face_width: float = 0.03
    bearing_span: float = 0.12
    density: float = 7850.0

    @property
    def r1(self) -> float:
        return 0.5 * self.module * self.z1

    @property
    def r2(self) -> float:
        return 0.5 * self.module * self.z2

    @property
    def rb1(self) -> float:
        return self.r1 * np.cos(self.pressure_angle)

    @property
    def rb2(self) -> float:
        return self.r2 * np.cos(self.pressure_angle)

    def disc(self, r: float) -> tuple[float, np.ndarray]:
        """Mass [kg] and principal inertia [kg m^2] of a solid disc gear of pitch radius r."""
        m = self.density * np.pi * r * r * self.face_width
        jt = m * (3 * r * r + self.face_width**2) / 12.0
        return m, np.array([jt, jt, 0.5 * m * r * r])

    def loa_vectors(self) -> tuple[np.ndarray, np.ndarray]:
        """``d1, d2`` with contact at the pitch point; gear 1 turning +z drives gear 2.

        n = (sin α, cos α, 0) separates the gears; d = [n, r_c × n] gives ±r_b on the spin entries.
        """
        a = self.pressure_angle
        n = np.array([np.sin(a), np.cos(a), 0.0])
        d1 = np.concatenate((n, np.cross([self.r1, 0.0, 0.0], n)))
        d2 = np.concatenate((n, np.cross([-self.r2, 0.0, 0.0], n)))
        return d1, d2


@dataclass
class GearPairModel:
    """Handles of :func:`gear_pair_example`."""

    mbs: exu.MainSystem
    geometry: SpurPairGeometry
    gear1: RigidBody
    gear2: RigidBody
    mesh: MeshElement | int
    bearings: list[BearingElement]
    masses: list[float]
    inertias: list[np.ndarray]


def gear_pair_example(
    mesh_law: NormalForceLaw | FullMeshLaw | tuple[float, float],
    bearing: BearingLaw | tuple[np.ndarray, np.ndarray],
    geometry: SpurPairGeometry = SpurPairGeometry(),
    speed1: float = 100.0,
    mesh_variant: Literal["loa", "full", "builtin"] = "loa",
) -> GearPairModel:
    """Two rigid gear shafts on four bearings to ground (rigid housing), one mesh; not assembled.

    Parameters
    ----------
    mesh_law : NormalForceLaw, FullMeshLaw or (k, c)
        Law for :func:`~mbs_gearbox.mbs.mesh_element.add_loa_mesh` (``mesh_variant="loa"``), for
        :func:`~mbs_gearbox.mbs.mesh_element.add_mesh` (``"full"``), or (k [N/m], c [N s/m]) with
        ``mesh_variant="builtin"``: then the mesh is a linear ``ObjectGenericODE2`` stiffness/damping
        matrix (k d dᵀ, no user function), the built-in reference for benchmarks.
    bearing : BearingLaw or (K (6,), D (6,))
        A law for :func:`add_bearing`, or diagonal stiffness/damping for :func:`add_linear_bearing`.
    speed1 : float
        Initial spin of gear 1 [rad/s]; gear 2 starts at the kinematic speed −speed1·z1/z2.
    """
    g = geometry
    mbs = exu.SystemContainer().AddSystem()
    ground = mbs.AddObject(ei.ObjectGround())
    m1, J1 = g.disc(g.r1)
    m2, J2 = g.disc(g.r2)
    a = g.r1 + g.r2
    gear1 = add_rigid_body(mbs, (0.0, 0.0, 0.0), m1, J1, spin_speed=speed1, name="gear1")
    gear2 = add_rigid_body(mbs, (a, 0.0, 0.0), m2, J2, spin_speed=-speed1 * g.r1 / g.r2, name="gear2")
    d1, d2 = g.loa_vectors()
    if mesh_variant == "loa":
        mesh = add_loa_mesh(mbs, gear1, gear2, d1, d2, mesh_law)
    elif mesh_variant == "full":
        mesh = add_mesh(mbs, gear1, gear2, mesh_law)
    elif mesh_variant == "builtin":
        k, c = mesh_law
        D = np.concatenate((-d1, d2))
        mesh = int(
            mbs.AddObject(
                ei.ObjectGenericODE2(
                    nodeNumbers=[gear1.node, gear2.node],
                    massMatrix=np.zeros((12, 12)),
                    stiffnessMatrix=k * np.outer(D, D),
                    dampingMatrix=c * np.outer(D, D),
                    visualization=ei.VObjectGenericODE2(show=False),
                )
            )
        )
    else:
        raise ValueError(f"mesh_variant must be 'loa', 'full' or 'builtin', got {mesh_variant!r}")
    bearings = []
    for gear, x, tag in ((gear1, 0.0, "1"), (gear2, a, "2")):
        for side, z in (("A", -0.5 * g.bearing_span), ("B", 0.5 * g.bearing_span)):
            mh = mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=ground, localPosition=[x, 0.0, z]))
            ms = mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=gear.body, localPosition=[0.0, 0.0, z]))
            name = f"bearing{tag}{side}"
            if callable(bearing):
                bearings.append(add_bearing(mbs, mh, ms, bearing, name=name))
            else:
                bearings.append(add_linear_bearing(mbs, mh, ms, bearing[0], bearing[1], name=name))
    return GearPairModel(mbs, g, gear1, gear2, mesh, bearings, [m1, m2], [J1, J2])
