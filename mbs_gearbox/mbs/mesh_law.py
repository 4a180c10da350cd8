"""The time-domain normal-force law of a gear mesh: STE table, slices across the face, kinematic transmission
error, damping.

:class:`FastMeshForce` holds an STE table as the arrays of the compiled law
(:func:`mbs_gearbox.gears.mesh_kernel.sliced_force`): the approach grid, the loads and the forces of N slices
across the face width (:func:`face_slices`; one slice at the face centre is the one-point mesh). :class:`MeshLaw`
adds the mesh position of the driving gear's spin angle, the transmission-error series of the model and the
gears' eccentricities (:func:`mbs_gearbox.gears.mesh_kernel.mesh_force`). The same arrays serve the mesh's own
Exudyn item and the force bank's kernel (:mod:`mbs_gearbox.mbs.force_bank`), so both paths evaluate one
implementation.
"""

from __future__ import annotations

import math

import numpy as np

from mbs_gearbox.gears import mesh_kernel as mk
from mbs_gearbox.gears.face_load import face_slices
from mbs_gearbox.gears.mesh_kernel import normal_force as mesh_normal_force

from .. import gears


class FastMeshForce:
    """Mesh normal force from an STE table (compiled: :func:`gears.mesh_kernel.sliced_force` over ``slices``
    bands of :func:`face_slices`).

    Same law as :func:`gears.line_of_action_force` for an aligned mesh: periodic linear interpolation of the STE
    rows over the mesh position, inversion by linear interpolation over load (secant from zero below the first
    load, last tangent above the last), damping ``c = 2 zeta sqrt(k m_eq)`` with the secant stiffness, no
    tensile flank force, back flank = the table mirrored in position, gap ``backlash``. Checked against the
    vectorised function in ``tests/test_assembly_build.py``.
    """

    def __init__(self, table: gears.MeshTable, m_eq: float, zeta: float, backlash: float, slices: int = 1):
        if backlash < 0 or m_eq <= 0 or zeta < 0:
            raise ValueError("need backlash >= 0, m_eq > 0 and zeta >= 0")
        loads = np.asarray(table.load, float)
        ste = np.asarray(table.ste, float)
        S, z, width = face_slices(table, slices)
        if loads[0] > 0:
            loads = np.concatenate(([0.0], loads))
            ste = np.hstack((np.zeros((len(ste), 1)), ste))
            S = np.concatenate((np.zeros(S.shape[:2] + (1,)), S), axis=2)
        self.loads = np.ascontiguousarray(loads)
        self.rows = np.ascontiguousarray(np.vstack((ste, ste[:1])))
        self.grid = np.concatenate((np.asarray(table.position, float), [float(table.position[0]) + 1.0]))
        self.slice_forces = np.ascontiguousarray(np.concatenate((S, S[:, :1]), axis=1))
        self.z, self.width = np.ascontiguousarray(z), width
        self.m_eq, self.zeta, self.backlash = float(m_eq), float(zeta), float(backlash)

    @property
    def n_slices(self) -> int:
        return int(self.z.size)

    def __call__(self, p: float, delta: float, delta_t: float) -> float:
        """One-point normal force [N] at position ``p``, compression ``delta`` [m] and its rate [m/s]."""
        return mesh_normal_force(
            self.grid,
            self.rows,
            self.loads,
            self.m_eq,
            self.zeta,
            self.backlash,
            float(p),
            float(delta),
            float(delta_t),
        )

    def sliced(self, p: float, delta: float, tau: float, delta_t: float, tau_t: float) -> tuple[float, float]:
        """Normal force [N] and tilting moment [N m] of the sliced law with a relative tilt ``tau`` [rad]."""
        return mk.sliced_force(
            self.grid,
            self.rows,
            self.loads,
            self.slice_forces,
            self.z,
            self.m_eq,
            self.zeta,
            self.backlash,
            float(p),
            float(delta),
            float(tau),
            float(delta_t),
            float(tau_t),
            np.zeros(self.n_slices),
        )


class MeshLaw:
    """``law(t, delta, tau, delta_t, tau_t, theta1) -> (F_n, M)`` of one mesh (see
    :func:`gears.mesh_kernel.mesh_force`).

    Parameters
    ----------
    table : gears.MeshTable
    m_eq, zeta, backlash : float
        Equivalent mass [kg], damping ratio [-] and backlash [m] of :class:`FastMeshForce`.
    z1 : int
        Teeth of the driving gear.
    sign : int
        Drive sign: the mesh position is ``frac(sign z1 theta1 / 2 pi)``.
    profile : SpeedProfile
        Input speed profile (``omega0``, ``alpha``, ``hold``): the rate of the kinematic error.
    ratio1 : float
        Speed of the driving gear's shaft per input speed.
    series : (n, 2) array, optional
        Cosine and sine amplitudes [m] of the transmission-error harmonics 1..n of the mesh cycle.
    eccentricities : (m, 4) array, optional
        Rows (amplitude [m], phase [rad], angle ratio to the driving gear, speed ratio to the input).
    slices : int
        Slices across the face width (1: the one-point mesh at the face centre).
    """

    def __init__(
        self,
        table: gears.MeshTable,
        m_eq: float,
        zeta: float,
        backlash: float,
        *,
        z1: int,
        sign: int,
        profile,
        ratio1: float,
        series: np.ndarray | None = None,
        eccentricities: np.ndarray | None = None,
        slices: int = 1,
    ):
        self.fast = FastMeshForce(table, m_eq, zeta, backlash, slices)
        par = np.zeros(mk.N_PAR)
        par[[mk.M_EQ, mk.ZETA, mk.BACKLASH]] = self.fast.m_eq, self.fast.zeta, self.fast.backlash
        par[mk.POSITION] = sign * z1 / (2 * math.pi)
        par[mk.TE_RATE] = z1 / (2 * math.pi)
        par[mk.RATIO] = ratio1
        par[[mk.OMEGA0, mk.ALPHA, mk.HOLD]] = profile.omega0, profile.alpha, profile.hold
        self.par = par
        self.series = np.ascontiguousarray(np.zeros((0, 2)) if series is None else series, dtype=float).reshape(-1, 2)
        self.ecc = np.ascontiguousarray(
            np.zeros((0, 4)) if eccentricities is None else eccentricities, dtype=float
        ).reshape(-1, 4)

    @property
    def arrays(self) -> tuple[np.ndarray, ...]:
        """``(grid, rows, loads, S, z, par, series, ecc)``: the compiled law's arrays."""
        f = self.fast
        return f.grid, f.rows, f.loads, f.slice_forces, f.z, self.par, self.series, self.ecc

    def __call__(
        self, t: float, delta: float, tau: float, delta_t: float, tau_t: float, theta1: float
    ) -> tuple[float, float]:
        return mk.mesh_force(
            *self.arrays,
            float(t),
            float(delta),
            float(tau),
            float(delta_t),
            float(tau_t),
            float(theta1),
            np.zeros(self.fast.n_slices),
        )

    def forces(
        self,
        t: np.ndarray,
        delta: np.ndarray,
        tau: np.ndarray,
        delta_t: np.ndarray,
        tau_t: np.ndarray,
        theta1: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The law at many states (arrays of one length), for recorded samples: forces, moments and the slices'
        net forces (n, N)."""
        a = [np.ascontiguousarray(x, dtype=float) for x in (t, delta, tau, delta_t, tau_t, theta1)]
        return mk.mesh_forces(*self.arrays, *a)
