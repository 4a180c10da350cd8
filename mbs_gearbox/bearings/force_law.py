"""Bearing force law: stiffness map plus stiffness-proportional damping.

Damping follows seed paper 000 (Zeman/Hajzman gearbox model, ``B_B = beta_B K_B``): the
damping force is ``-beta * K_t(q) v`` with the tangent stiffness at the current state.  A
damping ratio ``zeta`` at a reference frequency ``f_ref`` maps to ``beta = zeta / (pi f_ref)``
(a stiffness-proportional term gives ``zeta = beta omega / 2``).

All quantities are in the bearing frame (z = shaft axis) and act on the inner ring; the six
DOFs are (dx, dy, dz, rx, ry, rz); rotation about the axis carries no load.

Example
-------
>>> import numpy as np
>>> from mbs_gearbox.bearings.geometry import b71907_e_pair
>>> from mbs_gearbox.bearings.stiffness_map import StiffnessMap
>>> law = BearingForceLaw(StiffnessMap.from_bearing(b71907_e_pair(), n=(9, 7, 5, 5)), beta=1e-5)
>>> f = law.force(np.zeros(6), np.array([1e-3, 0, 0, 0, 0, 0]))
>>> bool(f[0] < 0)
True
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import root

from .geometry import BearingGeometry
from .rolling import RollingBearing
from .stiffness_map import StiffnessMap


def beta_from_damping_ratio(zeta: float, f_ref: float) -> float:
    """Stiffness-proportional coefficient beta [s] giving damping ratio zeta at f_ref [Hz]."""
    if zeta < 0 or f_ref <= 0:
        raise ValueError("need zeta >= 0 and f_ref > 0 Hz")
    return zeta / (np.pi * f_ref)


@dataclass(frozen=True)
class BearingForceLaw:
    """Bearing force law: elastic part from a stiffness map or the direct model, plus damping.

    Parameters
    ----------
    stiffness_map : StiffnessMap or RollingBearing
        A map (fast, cage-averaged) or the quasi-static model itself (slower, resolves the
        cage angle and hence the varying-compliance / ball-pass excitation).
    beta : float
        Stiffness-proportional damping coefficient [s], ``C = beta K_t``.
    """

    stiffness_map: StiffnessMap | RollingBearing
    beta: float = 0.0

    def __post_init__(self) -> None:
        if self.beta < 0:
            raise ValueError(f"beta={self.beta} s must be >= 0")
        if not isinstance(self.stiffness_map, (StiffnessMap, RollingBearing)):
            raise ValueError("stiffness_map must be a StiffnessMap or a RollingBearing")

    def force_and_jacobians(self, disp, vel, psi_cage: float = 0.0):
        """Force (6,), stiffness dF/dq and damping dF/dv matrices (6, 6), out-of-map flag.

        The returned matrices are the linearisation ``dF = -K dq - C dv`` (K, C positive);
        the derivative of the damping force with respect to q is neglected in K.
        ``psi_cage`` [rad] is used only with a RollingBearing (a map is cage-averaged).
        """
        disp = np.asarray(disp, float)
        vel = np.asarray(vel, float)
        if disp.shape != (6,) or vel.shape != (6,):
            raise ValueError("disp and vel must have shape (6,): dx, dy, dz, rx, ry, rz")
        if isinstance(self.stiffness_map, StiffnessMap):
            F5, K5, outside = self.stiffness_map.evaluate(disp[:5])
        else:
            F5, K5 = self.stiffness_map.forces_and_stiffness(disp[:5], psi_cage)
            outside = False
        F = np.zeros(6)
        F[:5] = F5 - self.beta * (K5 @ vel[:5])
        K = np.zeros((6, 6))
        K[:5, :5] = K5
        return F, K, self.beta * K, outside

    def force(self, disp, vel, psi_cage: float = 0.0) -> np.ndarray:
        """Forces/moments (Fx, Fy, Fz, Mx, My, Mz=0) on the inner ring [N, N m]."""
        return np.array(self.force_and_flag(disp, vel, psi_cage)[0])

    def force_and_flag(self, disp, vel, psi_cage: float = 0.0) -> tuple[list[float], bool]:
        """Forces/moments (6 floats, as :meth:`force`) and the out-of-map flag, without the matrices.

        The time-domain fast path: with a map the damping force ``-beta K v`` is taken as the
        derivative of the map force along v (:meth:`StiffnessMap.force_and_rate`), so K is not
        formed (about half the cost of :meth:`force_and_jacobians`).
        """
        if not isinstance(self.stiffness_map, StiffnessMap):
            F, _, _, out = self.force_and_jacobians(disp, vel, psi_cage)
            return F.tolist(), out
        if len(disp) != 6 or len(vel) != 6:
            raise ValueError("disp and vel must have 6 entries: dx, dy, dz, rx, ry, rz")
        F5, dF5, outside = self.stiffness_map.force_and_rate(disp[:5], vel[:5])
        b = self.beta
        return [f + b * d for f, d in zip(F5, dF5)] + [0.0], outside

    def linearised(self, disp_static, psi_cage: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """6x6 stiffness and damping matrices at a static state for the frequency domain."""
        _, K, C, _ = self.force_and_jacobians(disp_static, np.zeros(6), psi_cage)
        return K, C


def _cage_averaged(bearing: RollingBearing, q, n_cage: int):
    Z = bearing.geometry.Z
    F, K = 0.0, 0.0
    for psi in 2 * np.pi / Z * np.arange(n_cage) / n_cage:
        f, k = bearing.forces_and_stiffness(q, psi)
        F, K = F + f, K + k
    return F / n_cage, K / n_cage


def static_stiffness(
    bearing: BearingGeometry | RollingBearing, radial_load: float, axial_load: float = 0.0, n_cage: int = 4
) -> dict:
    """Displacement and stiffness of the inner ring under a static radial + axial load.

    The inner ring is held square (rx = ry = 0, as by a stiff shaft); the radial load acts
    along +x, the axial along +z.  The quasi-static model is averaged over ``n_cage`` cage
    positions within one ball pass.

    Returns
    -------
    dict
        ``q`` (5,) displacement, ``K`` (5, 5) tangent stiffness, ``k_radial`` = K_xx and
        ``k_axial`` = K_zz [N/m].
    """
    b = bearing if isinstance(bearing, RollingBearing) else RollingBearing(bearing)
    load = np.array([radial_load, axial_load])

    def residual(x):
        q = np.array([x[0], 0.0, x[1], 0.0, 0.0])
        F, K = _cage_averaged(b, q, n_cage)
        return F[[0, 2]] + load, -K[np.ix_([0, 2], [0, 2])]

    if np.allclose(load, 0.0):
        x = np.zeros(2)
    else:
        # start on the load line with a deflection of the order of the Hertz approach
        scale = 1e-3 * b.geometry.D
        n = np.hypot(*load)
        x0 = scale * load / n
        sol = root(residual, x0, jac=True, method="hybr", options={"xtol": 1e-12})
        res = np.abs(residual(sol.x)[0]).max()
        if not sol.success or res > 1e-6 * max(n, 1.0):
            raise ValueError(
                f"no static equilibrium for radial_load={radial_load} N, "
                f"axial_load={axial_load} N (residual {res:.3g} N)"
            )
        x = sol.x
    q = np.array([x[0], 0.0, x[1], 0.0, 0.0])
    _, K = _cage_averaged(b, q, n_cage)
    return {"q": q, "K": K, "k_radial": float(K[0, 0]), "k_axial": float(K[2, 2])}
