"""Quasi-static rolling-bearing model with the real number of rolling elements.

Bearing frame: z is the shaft axis.  The state ``q = (dx, dy, dz, rx, ry)`` is the inner-ring
displacement and small rotation relative to the outer ring.  Element j of every row sits at
azimuth ``psi_j = psi_cage + 2 pi j / Z``.

Balls follow Jones' / Harris' raceway-groove-curvature-centre formulation: the inner groove
centre moves with the inner ring, the loaded distance ``s`` between the two groove centres
gives the contact deformation ``delta = s - A`` with ``A = (f_i + f_o - 1) D``, and the
direction of ``s`` is the loaded contact angle (so the contact angle grows under axial load;
Harris & Kotzalas, *Rolling Bearing Analysis*, 5th ed., 2007, sec. 7.4 and ch. 1 of
*Advanced Concepts*).  Rollers use a fixed contact normal at the contact angle and are sliced
along their length so that tilt produces a non-uniform line load (slicing technique, Harris &
Kotzalas, sec. 7.7).  Forces are the negative gradient of the Hertz elastic energy, so the
analytic tangent stiffness is symmetric.

Simplifications: quasi-static (no centrifugal or gyroscopic ball loads, no friction); rigid
rings; the ball constant K_n is evaluated at the nominal contact angle (its change with the
loaded angle is < 0.02 % for 15..45 deg, B71907 geometry); rollers keep the contact normal at
the nominal angle; small rotations.

Example
-------
>>> import numpy as np
>>> from mbs_gearbox.bearings.geometry import bearing_209
>>> b = RollingBearing(bearing_209())
>>> F = b.forces(np.array([10e-6, 0, 0, 0, 0]))
>>> bool(F[0] < 0)     # restoring
True
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from .geometry import BearingGeometry
from .hertz import ball_constant, roller_constant

N_DOF = 5


class RollingBearing:
    """Quasi-static model of one bearing (one or two rows).

    Parameters
    ----------
    geometry : BearingGeometry

    Attributes
    ----------
    K_contact : float
        Ball constant K_n [N/m^1.5] or per-slice roller constant [N/m^(10/9)].
    exponent : float
        1.5 for balls, 10/9 for rollers.
    preload_displacement : float
        Axial pre-displacement delta_p [m] of the pair (each row is compressed by delta_p/2
        along the axis) that produces ``geometry.preload``.
    """

    def __init__(self, geometry: BearingGeometry) -> None:
        g = geometry
        self.geometry = g
        self.is_ball = g.is_ball
        if g.is_ball:
            self.exponent = 1.5
            self.K_contact = ball_constant(g.D, g.d_m, g.alpha0, g.f_i, g.f_o, g.E, g.nu)
            self.A = (g.f_i + g.f_o - 1.0) * g.D
            n_sl = 1
        else:
            self.exponent = 10.0 / 9.0
            n_sl = g.n_slices
            self.K_contact = roller_constant(g.roller_length, g.E, g.nu) / n_sl
            self.A = 0.0
        if g.arrangement == "single":
            rows = [(0.0, 1.0)]
        else:
            # O: the row at +z carries inner-ring motion towards -z, so the lines of action
            # meet the axis outside the pair (wide pressure-centre spread); X the opposite.
            side = -1.0 if g.arrangement == "O" else 1.0
            rows = [(0.5 * g.row_spacing, side), (-0.5 * g.row_spacing, -side)]
        ca, sa = np.cos(g.alpha0), np.sin(g.alpha0)
        psi0, s_ax, p_r, p_z = [], [], [], []
        t = (np.arange(n_sl) + 0.5) / n_sl - 0.5
        for z_row, sgn in rows:
            for j in range(g.Z):
                for tk in t * g.roller_length if not g.is_ball else [0.0]:
                    psi0.append(2 * np.pi * j / g.Z)
                    s_ax.append(sgn)
                    if g.is_ball:
                        off = (g.f_i - 0.5) * g.D
                        p_r.append(0.5 * g.d_m + off * ca)
                        p_z.append(z_row + off * sgn * sa)
                    else:
                        # slice centre along the roller generatrix, perpendicular to the normal
                        p_r.append(0.5 * g.d_m - tk * sgn * sa)
                        p_z.append(z_row + tk * ca)
        self.psi0 = np.array(psi0)
        self.s_ax = np.array(s_ax)
        self.p_r = np.array(p_r)
        self.p_z = np.array(p_z)
        self.n_elements = len(psi0)
        self.preload_displacement = self._preload_to_displacement(g.preload)
        half = 0.5 * self.preload_displacement
        if g.is_ball:
            self._s0r = np.full(self.n_elements, self.A * ca - 0.5 * g.clearance)
            self._s0z = self.s_ax * (self.A * sa + half)
        else:
            self._delta0 = -0.5 * g.clearance * ca + half * sa

    # ------------------------------------------------------------------ geometry helpers
    def _row_axial_force(self, half: float) -> float:
        """Axial force of one row compressed axially by ``half`` (no other load)."""
        g = self.geometry
        ca, sa = np.cos(g.alpha0), np.sin(g.alpha0)
        if self.is_ball:
            sr, sz = self.A * ca - 0.5 * g.clearance, self.A * sa + half
            s = np.hypot(sr, sz)
            delta = max(s - self.A, 0.0)
            return g.Z * self.K_contact * delta**1.5 * sz / s
        delta = max(-0.5 * g.clearance * ca + half * sa, 0.0)
        return g.Z * g.n_slices * self.K_contact * delta**self.exponent * sa

    def _preload_to_displacement(self, preload: float) -> float:
        if preload <= 0:
            return 0.0
        hi = 0.05 * self.geometry.D
        if self._row_axial_force(hi) < preload:
            raise ValueError(f"preload={preload} N is beyond the elastic range of this bearing")
        half = brentq(lambda h: self._row_axial_force(h) - preload, 0.0, hi, xtol=1e-15)
        return 2.0 * half

    # ------------------------------------------------------------------ evaluation
    def _kinematics(self, q: np.ndarray, psi_cage):
        q = np.asarray(q, dtype=float)
        if q.shape[-1] != N_DOF:
            raise ValueError(f"q must have last dimension {N_DOF} (dx, dy, dz, rx, ry)")
        batch = q.shape[:-1]
        qq = q.reshape(-1, N_DOF)
        psi = np.asarray(psi_cage, dtype=float).reshape(-1, 1) + self.psi0
        c, s = np.cos(psi), np.sin(psi)
        dx, dy, dz, rx, ry = (qq[:, i : i + 1] for i in range(N_DOF))
        dr = c * dx + s * dy + self.p_z * (ry * c - rx * s)
        dzz = dz + self.p_r * (rx * s - ry * c)
        return batch, c, s, dr, dzz

    def _contact(self, dr, dz):
        """Contact load Q, its derivative, unit normal (nr, nz) and |s| per element."""
        n = self.exponent
        if self.is_ball:
            sr = self._s0r + dr
            sz = self._s0z + dz
            s = np.hypot(sr, sz)
            delta = s - self.A
            if self.geometry.kind == "angular_contact_ball":
                # no shoulder on the other side: contact only while s points to the row side
                delta = np.where(self.s_ax * sz > 0, delta, 0.0)
            nr, nz = sr / s, sz / s
        else:
            ca, sa = np.cos(self.geometry.alpha0), np.sin(self.geometry.alpha0)
            nr = np.full_like(dr, ca)
            nz = self.s_ax * sa * np.ones_like(dr)
            delta = self._delta0 + nr * dr + nz * dz
            s = None
        dpos = np.maximum(delta, 0.0)
        Q = self.K_contact * dpos**n
        dQ = n * self.K_contact * dpos ** (n - 1)
        return Q, dQ, nr, nz, s, delta

    def forces(self, q: np.ndarray, psi_cage=0.0) -> np.ndarray:
        """Restoring forces/moments (Fx, Fy, Fz, Mx, My) on the inner ring [N, N m].

        Parameters
        ----------
        q : array_like, shape (..., 5)
            Inner-ring displacement (dx, dy, dz) [m] and rotation (rx, ry) [rad].
        psi_cage : float or array_like broadcastable to q.shape[:-1]
            Cage angle [rad].
        """
        return self.forces_and_stiffness(q, psi_cage, stiffness=False)[0]

    def forces_and_stiffness(self, q: np.ndarray, psi_cage=0.0, stiffness: bool = True):
        """Forces (..., 5) and tangent stiffness ``K = -dF/dq`` (..., 5, 5)."""
        batch, c, s, dr, dz = self._kinematics(q, psi_cage)
        Q, dQ, nr, nz, dist, _ = self._contact(dr, dz)
        Fr, Fz = -Q * nr, -Q * nz
        pr, pz = self.p_r, self.p_z
        F = np.stack(
            [
                np.sum(Fr * c, -1),
                np.sum(Fr * s, -1),
                np.sum(Fz, -1),
                np.sum(-pz * s * Fr + pr * s * Fz, -1),
                np.sum(pz * c * Fr - pr * c * Fz, -1),
            ],
            -1,
        )
        if not stiffness:
            return F.reshape(batch + (N_DOF,)), None
        zero = np.zeros_like(c)
        one = np.ones_like(c)
        G = np.stack(
            [np.stack([c, s, zero, -pz * s, pz * c], -1), np.stack([zero, zero, one, pr * s, -pr * c], -1)], -2
        )  # (N, M, 2, 5)
        nn = np.stack([np.stack([nr * nr, nr * nz], -1), np.stack([nr * nz, nz * nz], -1)], -2)
        S = dQ[..., None, None] * nn
        if dist is not None:
            # geometric stiffness of the rotating contact line (balls)
            eye = np.eye(2)
            S = S + (Q / dist)[..., None, None] * (eye - nn)
        K = np.einsum("nmai,nmab,nmbj->nij", G, S, G)
        return F.reshape(batch + (N_DOF,)), K.reshape(batch + (N_DOF, N_DOF))

    def element_loads(self, q: np.ndarray, psi_cage=0.0) -> dict[str, np.ndarray]:
        """Per-element azimuth, deformation, load and contact angle, shape (N, M)."""
        _, c, s, dr, dz = self._kinematics(q, psi_cage)
        Q, _, nr, nz, _, delta = self._contact(dr, dz)
        return {
            "psi": np.arctan2(s, c),
            "delta": delta,
            "Q": Q,
            "alpha": np.arctan2(np.abs(nz), nr),
            "row_sign": np.broadcast_to(self.s_ax, Q.shape),
        }
