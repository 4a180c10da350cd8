"""Axisymmetric 5-DOF bearing stiffness maps with C2 tensor-product cubic B-splines.

The map exploits the axisymmetry of the cage-averaged bearing: forces are tabulated in the
frame whose x' axis points along the radial displacement, over the four coordinates

    p = (u_r, u_z, t1, t2)

(radial displacement magnitude, axial displacement, and the tilts about x' and y').  The
u_r axis is tabulated over [-u_max, u_max] (the Cartesian model evaluated at dx = u_r,
dy = 0), which keeps u_r = 0 an interior, smooth line of the spline.  Forces are averaged
over ``n_cage`` cage positions inside one ball pass.  The ball-pass ripple (varying
compliance) is not tabulated: its Fourier coefficients are too rough in p (elements entering
and leaving contact) for a useful spline on such grids; use the direct model
:class:`~mbs_gearbox.bearings.rolling.RollingBearing` (e.g. through
:class:`~mbs_gearbox.bearings.force_law.BearingForceLaw`) when it is needed.

The interpolant is a uniform cubic B-spline with not-a-knot end conditions along each axis
(C2 inside the box, O(h^4) for smooth data).  Outside the box the value is extrapolated
linearly with the spline gradient at the nearest box point and the result is flagged.

Example
-------
>>> from mbs_gearbox.bearings.geometry import b71907_e_pair
>>> m = StiffnessMap.from_bearing(b71907_e_pair(), n=(9, 7, 5, 5), n_cage=2)
>>> F, K, outside = m.evaluate([1e-6, 0, 0, 0, 0])
>>> bool(F[0] < 0 and not outside)
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import map_kernel
from .geometry import BearingGeometry
from .rolling import N_DOF, RollingBearing


def _not_a_knot_operator(n: int) -> np.ndarray:
    """Matrix (n+2, n) mapping node values to uniform cubic B-spline coefficients."""
    if n < 4:
        raise ValueError(f"each map axis needs >= 4 nodes, got {n}")
    A = np.zeros((n + 2, n + 2))
    for i in range(n):  # value at node i: (c_{i-1} + 4 c_i + c_{i+1}) / 6, stored shifted by 1
        A[i, i : i + 3] = (1 / 6, 4 / 6, 1 / 6)
    A[n, 0:5] = (1, -4, 6, -4, 1)  # no third-derivative jump at the 2nd knot
    A[n + 1, n - 3 : n + 2] = (1, -4, 6, -4, 1)
    rhs = np.zeros((n + 2, n))
    rhs[:n] = np.eye(n)
    return np.linalg.solve(A, rhs)


_PICK = [0, 8, 4, 2, 1]  # rows of the 2x2x2x2 (value, derivative) tensor
# d/dphi of the frame: (f0, f1, f2, f3, f4) -> (-f1, f0, 0, -f4, f3)
_ROT = [1, 0, 2, 4, 3]
_ROT_SIGN = np.array([-1.0, 1.0, 0.0, -1.0, 1.0])


def _weights(u: float) -> tuple[list[float], list[float]]:
    """Uniform cubic B-spline basis and derivative (per unit cell) at local u in [0, 1]."""
    v = 1.0 - u
    u2 = u * u
    w = [v * v * v / 6, (3 * u2 * u - 6 * u2 + 4) / 6, (-3 * u2 * u + 3 * u2 + 3 * u + 1) / 6, u2 * u / 6]
    dw = [-0.5 * v * v, 1.5 * u2 - 2 * u, -1.5 * u2 + u + 0.5, 0.5 * u2]
    return w, dw


@dataclass(frozen=True, eq=False)
class StiffnessMap:
    """Cage-averaged bearing force map on a uniform grid in p = (u_r, u_z, t1, t2).

    Parameters
    ----------
    lower, upper : ndarray, shape (4,)
        Box of the grid [m, m, rad, rad].
    values : ndarray, shape (n0, n1, n2, n3, 5)
        Forces/moments (Fx', Fy', Fz, Mx', My') on the inner ring in the radial frame [N, N m].
    provenance : dict
        Free-form description (source, geometry, units), stored with the map.
    """

    lower: np.ndarray
    upper: np.ndarray
    values: np.ndarray
    provenance: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        vals = np.asarray(self.values, dtype=float)
        if vals.ndim != 5 or vals.shape[-1] != N_DOF:
            raise ValueError("values must have shape (n_ur, n_uz, n_t1, n_t2, 5)")
        lo, up = np.asarray(self.lower, float), np.asarray(self.upper, float)
        if lo.shape != (4,) or up.shape != (4,) or np.any(up <= lo):
            raise ValueError("lower/upper must be 4 values with upper > lower")
        if not np.all(np.isfinite(vals)):
            raise ValueError("values contain non-finite entries")
        coef = vals
        for ax in range(4):
            op = _not_a_knot_operator(vals.shape[ax])
            coef = np.moveaxis(np.tensordot(op, coef, axes=(1, ax)), 0, ax)
        n = np.array(vals.shape[:4])
        set_ = object.__setattr__
        set_(self, "values", vals)
        set_(self, "lower", lo)
        set_(self, "upper", up)
        set_(self, "coef", np.ascontiguousarray(coef))
        set_(self, "_n", n)
        set_(self, "_lo", lo.tolist())
        set_(self, "_up", up.tolist())
        set_(self, "_hl", ((up - lo) / (n - 1)).tolist())
        set_(self, "_ih", ((n - 1) / (up - lo)).tolist())
        set_(self, "_nl", [int(k) for k in n])
        # the same box data as arrays for the compiled kernel
        set_(self, "box", np.ascontiguousarray(np.stack((lo, up, (up - lo) / (n - 1), (n - 1) / (up - lo)))))

    # ---------------------------------------------------------------- construction
    @classmethod
    def from_bearing(
        cls,
        geometry: BearingGeometry,
        n=(25, 17, 9, 9),
        u_max: float | None = None,
        uz_range: tuple[float, float] | None = None,
        t_max: float | None = None,
        n_cage: int = 4,
    ) -> "StiffnessMap":
        """Tabulate the cage-averaged quasi-static model over a grid generated from geometry.

        Defaults: ``u_max = 2.5e-3 D`` (elastic approach at a heavy load), axial range
        ``[-u_max, u_max]``, tilt range ``t_max = u_max / (d_m / 2)`` (same edge displacement).
        ``n_cage`` equally spaced cage positions within one ball pass are averaged.
        """
        if n_cage < 1:
            raise ValueError(f"n_cage={n_cage} must be >= 1")
        bearing = RollingBearing(geometry)
        u_max = 2.5e-3 * geometry.D if u_max is None else u_max
        uz_range = (-u_max, u_max) if uz_range is None else uz_range
        t_max = u_max / (0.5 * geometry.d_m) if t_max is None else t_max
        lower = np.array([-u_max, uz_range[0], -t_max, -t_max])
        upper = np.array([u_max, uz_range[1], t_max, t_max])
        axes = [np.linspace(lower[i], upper[i], n[i]) for i in range(4)]
        P = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 4)
        q = np.zeros((P.shape[0], N_DOF))
        q[:, 0], q[:, 2], q[:, 3], q[:, 4] = P[:, 0], P[:, 1], P[:, 2], P[:, 3]
        F = np.zeros((P.shape[0], N_DOF))
        for k in range(n_cage):
            F += bearing.forces(q, 2 * np.pi / geometry.Z * k / n_cage)
        F /= n_cage
        prov = {
            "source": "mbs_gearbox.bearings.rolling quasi-static model",
            "geometry": repr(geometry),
            "n_cage": int(n_cage),
        }
        return cls(lower, upper, F.reshape(tuple(n) + (N_DOF,)), prov)

    @property
    def axes(self) -> list[np.ndarray]:
        """Grid node coordinates per axis."""
        return [np.linspace(self.lower[i], self.upper[i], self._n[i]) for i in range(4)]

    # ---------------------------------------------------------------- evaluation
    def _spline(self, p: list[float]):
        """Value (5,) and gradient (4, 5) in map coordinates at p inside the box."""
        idx, W = [], []
        for a in range(4):
            s = (p[a] - self._lo[a]) / self._hl[a]
            i = min(max(int(math.floor(s)), 0), self._nl[a] - 2)
            w, dw = _weights(s - i)
            idx.append(i)
            hi = self._ih[a]
            W += w
            W += [x * hi for x in dw]
        i0, i1, i2, i3 = idx
        blk = self.coef[i0 : i0 + 4, i1 : i1 + 4, i2 : i2 + 4, i3 : i3 + 4].reshape(4, 64 * N_DOF)
        W = np.array(W).reshape(4, 2, 4)  # (axis, value/derivative, 4)
        # successive contraction; each step keeps (value, derivative) of the contracted axis
        E = W[0] @ blk
        E = W[1] @ E.reshape(2, 4, 16 * N_DOF)
        E = W[2] @ E.reshape(4, 4, 4 * N_DOF)
        E = (W[3] @ E.reshape(8, 4, N_DOF)).reshape(16, N_DOF)
        V = E[_PICK]  # value, d/du_r, d/du_z, d/dt1, d/dt2
        return V[0], V[1:]

    def evaluate(self, q) -> tuple[np.ndarray, np.ndarray, bool]:
        """Forces (5,), tangent stiffness K = -dF/dq (5, 5) and an out-of-box flag.

        Parameters
        ----------
        q : array_like, shape (5,)
            (dx, dy, dz, rx, ry) of the inner ring relative to the outer ring [m, rad].

        Notes
        -----
        The stiffness is the exact derivative of the returned force, except within
        ``0.1 h_r`` of the bearing axis, where the terms ``(.)/u_r`` of the polar chain
        rule are evaluated at ``u_r = 0.1 h_r`` (their limit for an axisymmetric map).
        """
        pa = np.empty(6)
        map_kernel.map_point(np.asarray(q, dtype=float), pa)
        p = pa[:4].tolist()
        ur, t1, t2, c, s = p[0], p[2], p[3], float(pa[4]), float(pa[5])
        pc = [min(max(p[a], self._lo[a]), self._up[a]) for a in range(4)]
        outside = pc != p
        f, g = self._spline(pc)
        if outside:
            f = f + (np.array(p) - np.array(pc)) @ g
        eps = 0.1 * self._hl[0]
        if ur >= eps:
            fe, ge, ure = f, g, ur
        else:
            fe, ge = self._spline([eps, pc[1], pc[2], pc[3]])
            ure = eps
        # J' = dF'/dq' in the map frame (q' = T^T q), then J = T J' T^T
        tang = (ge[2] * t2 - ge[3] * t1 + fe[_ROT] * _ROT_SIGN) / ure
        Jp = np.empty((N_DOF, N_DOF))
        Jp[:, 0] = g[0]
        Jp[:, 1] = tang
        Jp[:, 2:] = g[1:].T
        T = np.array([[c, -s, 0, 0, 0], [s, c, 0, 0, 0], [0, 0, 1, 0, 0], [0, 0, 0, c, -s], [0, 0, 0, s, c]])
        return T @ f, -(T @ Jp @ T.T), outside

    def force_and_rate(self, q, dq) -> tuple[list[float], list[float], bool]:
        """Force (5,) and its directional derivative ``dF/dq · dq`` (5,) without forming K.

        Same values as ``F, K, out = evaluate(q)`` and ``-K @ dq`` (to round-off), from the compiled
        kernel :func:`mbs_gearbox.bearings.map_kernel.force_and_rate` (~4 us a call against ~30 us for
        ``evaluate``, ``scripts/bench/bench_bearing_law.py``). This is what a time-domain force
        law needs (the damping force ``-beta K v`` is a derivative along v); Exudyn differentiates
        the connector numerically for its Jacobian, so K itself is never used there.

        Parameters
        ----------
        q, dq : sequence of 5 floats
            (dx, dy, dz, rx, ry) [m, rad] and a direction in the same coordinates (e.g. velocities).

        Returns
        -------
        F, dF : list of 5 floats
        outside : bool

        Examples
        --------
        >>> from mbs_gearbox.bearings.geometry import b71907_e_pair
        >>> m = StiffnessMap.from_bearing(b71907_e_pair(), n=(9, 7, 5, 5), n_cage=1)
        >>> q, v = [4e-6, -3e-6, 2e-6, 1e-4, 2e-4], [1e-3, 0, 0, 0, 0]
        >>> F, dF, out = m.force_and_rate(q, v)
        >>> F0, K, _ = m.evaluate(q)
        >>> bool(np.allclose(F, F0) and np.allclose(dF, -K @ v))
        True
        """
        qa = np.asarray(q, dtype=float)
        da = np.asarray(dq, dtype=float)
        if qa.shape != (5,) or da.shape != (5,):
            raise ValueError(f"q and dq must have 5 entries (dx, dy, dz, rx, ry), got {qa.shape} and {da.shape}")
        buf = np.empty(10)
        out = map_kernel.force_and_rate(self.coef, self.box, qa, da, buf)
        return buf[:5].tolist(), buf[5:].tolist(), bool(out)

    def evaluate_batch(self, q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Vectorised :meth:`evaluate` for q of shape (N, 5): F (N, 5), K (N, 5, 5), flags (N,)."""
        q = np.atleast_2d(np.asarray(q, float))
        dx, dy, dz, rx, ry = q.T
        ur = np.hypot(dx, dy)
        safe = ur > 0
        c = np.where(safe, dx / np.where(safe, ur, 1.0), 1.0)
        s = np.where(safe, dy / np.where(safe, ur, 1.0), 0.0)
        t1, t2 = c * rx + s * ry, -s * rx + c * ry
        p = np.stack([ur, dz, t1, t2], -1)
        pc = np.clip(p, self.lower, self.upper)
        outside = np.any(pc != p, -1)
        f, g = self._spline_batch(pc)
        f = f + np.einsum("na,nao->no", p - pc, g)
        eps = 0.1 * self._hl[0]
        near = ur < eps
        fe, ge, ure = f.copy(), g.copy(), ur.copy()
        if np.any(near):
            pe = pc[near].copy()
            pe[:, 0] = eps
            fe[near], ge[near] = self._spline_batch(pe)
            ure[near] = eps
        zero, one = np.zeros_like(c), np.ones_like(c)

        def rows(*r):
            return np.stack([np.stack(x, -1) for x in r], -2)

        T = rows(
            [c, -s, zero, zero, zero],
            [s, c, zero, zero, zero],
            [zero, zero, one, zero, zero],
            [zero, zero, zero, c, -s],
            [zero, zero, zero, s, c],
        )
        P = rows(
            [c, s, zero, zero, zero], [zero, zero, one, zero, zero], [zero, zero, zero, c, s], [zero, zero, zero, -s, c]
        )
        tang = (ge[:, 2] * t2[:, None] - ge[:, 3] * t1[:, None] + fe[:, _ROT] * _ROT_SIGN) / ure[:, None]
        dphi = np.stack([-s, c, zero, zero, zero], -1)
        J = T @ (np.swapaxes(g, 1, 2) @ P + tang[:, :, None] * dphi[:, None, :])
        F = np.einsum("nij,nj->ni", T, f)
        return F, -J, outside

    def _spline_batch(self, pc: np.ndarray):
        """Value (N, 5) and gradient (N, 4, 5) for points inside the box, shape (N, 4)."""
        h = np.asarray(self._hl)
        sc = (pc - self.lower) / h
        i = np.clip(np.floor(sc).astype(int), 0, self._n - 2)
        u = sc - i
        v = 1.0 - u
        w = np.stack(
            [v**3 / 6, (3 * u**3 - 6 * u**2 + 4) / 6, (-3 * u**3 + 3 * u**2 + 3 * u + 1) / 6, u**3 / 6], -1
        )  # (N, 4, 4)
        dw = np.stack([-0.5 * v**2, 1.5 * u**2 - 2 * u, -1.5 * u**2 + u + 0.5, 0.5 * u**2], -1) / h[None, :, None]
        r = np.arange(4)
        blk = self.coef[
            (i[:, 0, None] + r)[:, :, None, None, None],
            (i[:, 1, None] + r)[:, None, :, None, None],
            (i[:, 2, None] + r)[:, None, None, :, None],
            (i[:, 3, None] + r)[:, None, None, None, :],
        ]  # (N, 4, 4, 4, 4, 5)
        W = [np.stack([w[:, a], dw[:, a]], 1) for a in range(4)]  # (N, 2, 4)
        E = np.einsum("nai,nijklo->najklo", W[0], blk)
        E = np.einsum("nbj,najklo->nabklo", W[1], E)
        E = np.einsum("nck,nabklo->nabclo", W[2], E)
        E = np.einsum("ndl,nabclo->nabcdo", W[3], E)
        grad = np.stack([E[:, 1, 0, 0, 0], E[:, 0, 1, 0, 0], E[:, 0, 0, 1, 0], E[:, 0, 0, 0, 1]], 1)
        return E[:, 0, 0, 0, 0], grad
