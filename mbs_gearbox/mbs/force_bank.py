"""The Python-law force elements of a gearbox as one Exudyn item with compiled forces and Jacobian.

Exudyn calls a Python user function about 9 µs a time (``ENGINE-NOTES.md``) plus the conversion of its
coordinate lists: with one connector per bearing and one item per mesh, the calls themselves were the
larger part of the force elements' cost. The bank is one ``ObjectGenericODE2`` over every node the
elements touch (no mass matrix). Its ``forceUserFunction`` makes one compiled call per residual
(:func:`bank_forces`) for all stiffness-map bearings, all meshes (:func:`mesh_kernel.mesh_force`: STE
table, transmission-error series, eccentricities), a modal housing's dense damping and the road-load
torque. Its ``jacobianUserFunction`` (:func:`bank_jacobian`) differentiates each element over its own
few inputs, where Exudyn's numerical Jacobian called the user function twice per bank coordinate
(20-60 ms per update on a flexible housing, ~0.5 ms now).

Bearings reproduce ``ObjectConnectorRigidBodySpringDamper`` (non-intrinsic, as in
:mod:`mbs_gearbox.mbs.bearing_element`) from the node coordinates: each marker is a point ``r`` (body
axes) on a ``NodeRigidBodyRxyz`` node (``MarkerBodyRigid`` on an ``ObjectRigidBody``,
``MarkerNodeRigid``), a modal interface ``phi x`` or fixed on the ground; the housing marker's axes are
the bearing frame J0; the state handed to :func:`mbs_gearbox.bearings.map_kernel.housing_load` is J0's
displacement, Rxyz angles of ``A0ᵀ A1``, velocity and angular velocity; the load ``L`` (on the
housing, J0) acts as ``+A0 L`` at the housing marker and ``−A0 L`` at the shaft marker, turned into
generalized forces by the Rxyz angular-velocity matrix ``G`` (``ω = G φ̇``). Meshes are the
line-of-action element of :func:`mbs_gearbox.mbs.mesh_element.add_loa_mesh` with the same law.
``tests/test_force_bank.py`` checks the bank against the separate elements,
``tests/test_force_bank_jacobian.py`` its Jacobian against finite differences and Exudyn's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np
from numba import njit, typeof

from ..bearings import map_kernel
from ..gears import mesh_kernel
from .bearing_element import LinearLaw, MapLaw
from .drive import RoadLoad, ramped_road_torque
from .mesh_law import MeshLaw

#: one record per bearing. Slots are the first bank coordinate of a side's node (-1: the ground); a
#: housing side with ``n_phi`` > 0 is a modal interface (its motion ``phi[:, :n_phi] x``); ``geo`` per side the
#: node reference (6) and marker offset (3). ``kind`` 0, a map bearing: the spline coefficients of all maps lie
#: in one flat array, this bearing's at ``coef_offset`` with ``coef_shape`` (n0, n1, n2, n3; 5 values each);
#: ``kind`` 1, a linear bearing: its ``n_speeds`` speeds [rad/s], then the 6x6 stiffness and damping at each,
#: at ``lin_offset`` in the flat linear store (load ``K x + C x'``, interpolated in the shaft's spin speed).
BEARING = np.dtype(
    [
        ("kind", np.int64),
        ("lin_offset", np.int64),
        ("n_speeds", np.int64),
        ("housing_slot", np.int64),
        ("shaft_slot", np.int64),
        ("n_phi", np.int64),
        ("coef_offset", np.int64),
        ("coef_shape", np.int64, (4,)),
        ("geo", np.float64, (2, 9)),
        ("box", np.float64, (4, 4)),
        ("mirror", np.float64, (6,)),
        ("beta", np.float64),
    ]
)
#: one record per mesh: the bank coordinates of its two nodes (6 each), their line-of-action vector
#: ``D = [-d1, d2]`` and tilt vector ``Dz`` (compression of the slice at ``z``: ``-(D + z Dz)·q``), the law's
#: parameters (``mesh_kernel`` indices) and where its arrays lie in the flat mesh store (grid, STE rows, loads,
#: slice forces and centres, transmission-error series, eccentricities).
MESH = np.dtype(
    [
        ("coords", np.int64, (12,)),
        ("D", np.float64, (12,)),
        ("Dz", np.float64, (12,)),
        ("par", np.float64, (mesh_kernel.N_PAR,)),
        ("grid_offset", np.int64),
        ("n_grid", np.int64),
        ("rows_offset", np.int64),
        ("n_loads", np.int64),
        ("loads_offset", np.int64),
        ("slices_offset", np.int64),
        ("n_slices", np.int64),
        ("z_offset", np.int64),
        ("series_offset", np.int64),
        ("n_series", np.int64),
        ("ecc_offset", np.int64),
        ("n_ecc", np.int64),
    ]
)
#: one record per dense damper ``-D v`` on ``size`` coordinates from ``slot`` (its matrix at ``offset`` in
#: the flat damper store)
DAMPER = np.dtype([("slot", np.int64), ("size", np.int64), ("offset", np.int64)])
#: one record per road-load torque on the bank coordinate ``spin``: the spin angle of an Rxyz node, where a
#: body-fixed torque also acts on its angle phi_x (``moment``) as ``T sin(phi_y)`` (``tilt``: the phi_y
#: coordinate, ``phi_y`` its reference value), or the coordinate of a 1-D rotor (``moment`` = ``tilt`` = -1)
TORQUE = np.dtype(
    [
        ("spin", np.int64),
        ("moment", np.int64),
        ("tilt", np.int64),
        ("phi_y", np.float64),
        ("T0", np.float64),
        ("k1", np.float64),
        ("k2", np.float64),
        ("ramp", np.float64),
    ]
)
#: one record per PI speed controller on the bank coordinate ``coord`` (a spin angle): the torque
#: ``feed + ki (theta_ref - q) + kp (omega_ref - v)`` with the reference ``theta_ref = theta0 + ratio (omega0 t +
#: alpha tau^2 / 2)``, ``omega_ref = ratio (omega0 + alpha tau)``, ``tau = max(t - hold, 0)`` (the speed profile)
CONTROLLER = np.dtype(
    [
        ("coord", np.int64),
        ("kp", np.float64),
        ("ki", np.float64),
        ("feed", np.float64),
        ("ratio", np.float64),
        ("theta0", np.float64),
        ("omega0", np.float64),
        ("alpha", np.float64),
        ("hold", np.float64),
    ]
)


@dataclass(frozen=True)
class MarkerPoint:
    """A rigid marker as a point on a node: ``node`` None = fixed point ``reference`` (ground).

    ``phi`` (6, n): the point is an interface of a modal superelement (``node`` its ``NodeGenericODE2``):
    displacement and small Rxyz rotation ``phi x`` about ``reference`` (6: position, zero rotation).
    """

    node: int | None
    offset: np.ndarray  # body axes [m]
    reference: np.ndarray  # node reference coordinates (6) or the ground point (3)
    phi: np.ndarray | None = None

    @property
    def size(self) -> int:
        """Coordinates of the node."""
        return 6 if self.phi is None else self.phi.shape[1]


def marker_point(mbs: exu.MainSystem, marker: int) -> MarkerPoint | None:
    """The marker as a node point, or None if the bank cannot evaluate it (e.g. a superelement marker)."""
    mk = mbs.GetMarker(marker)
    if not np.allclose(np.asarray(mk.get("localHT", np.eye(4)))[:3, :3], np.eye(3)):
        return None
    if mk["markerType"] == "NodeRigid":
        node, offset = int(mk["nodeNumber"]), np.zeros(3)
    elif mk["markerType"] == "BodyRigid":
        obj = mbs.GetObject(mk["bodyNumber"])
        offset = np.asarray(mk["localPosition"], float)
        if obj["objectType"] == "Ground":
            return MarkerPoint(None, np.zeros(3), np.asarray(obj["referencePosition"], float) + offset)
        if obj["objectType"] != "RigidBody":
            return None
        node = int(obj["nodeNumber"])
    else:
        return None
    nd = mbs.GetNode(node)
    if nd["nodeType"] != "RigidBodyRxyz":
        return None
    return MarkerPoint(node, offset, np.asarray(nd["referenceCoordinates"], float))


@njit(cache=True)
def _rxyz(phi: np.ndarray, A: np.ndarray, G: np.ndarray) -> None:
    """Rotation ``A = Rx Ry Rz`` and angular-velocity matrix ``G`` (global ω = G φ̇) of Rxyz angles."""
    c0, s0 = math.cos(phi[0]), math.sin(phi[0])
    c1, s1 = math.cos(phi[1]), math.sin(phi[1])
    c2, s2 = math.cos(phi[2]), math.sin(phi[2])
    A[0, 0], A[0, 1], A[0, 2] = c1 * c2, -c1 * s2, s1
    A[1, 0], A[1, 1], A[1, 2] = c0 * s2 + s0 * s1 * c2, c0 * c2 - s0 * s1 * s2, -s0 * c1
    A[2, 0], A[2, 1], A[2, 2] = s0 * s2 - c0 * s1 * c2, s0 * c2 + c0 * s1 * s2, c0 * c1
    G[0, 0], G[0, 1], G[0, 2] = 1.0, 0.0, s1
    G[1, 0], G[1, 1], G[1, 2] = 0.0, c0, -s0 * c1
    G[2, 0], G[2, 1], G[2, 2] = 0.0, s0, c0 * c1


@njit(cache=True)
def _kinematics(
    ref: np.ndarray, off: np.ndarray, u: np.ndarray, u_t: np.ndarray, A: np.ndarray, G: np.ndarray, x: np.ndarray
) -> None:
    """Rotation ``A``, angular-velocity matrix ``G`` and ``x`` (5, 3) = (position, arm ``A off``, velocity,
    angular velocity, Rxyz angles), global, of a marker at offset ``off`` on a node with reference ``ref``
    (6) moved by ``u`` (6: displacement, Rxyz angles) at rates ``u_t``."""
    p, r, vel, w, ang = x[0], x[1], x[2], x[3], x[4]
    for i in range(3):
        ang[i] = ref[3 + i] + u[3 + i]
    _rxyz(ang, A, G)
    for i in range(3):
        r[i] = A[i, 0] * off[0] + A[i, 1] * off[1] + A[i, 2] * off[2]
        w[i] = G[i, 0] * u_t[3] + G[i, 1] * u_t[4] + G[i, 2] * u_t[5]
    for i in range(3):
        p[i] = ref[i] + u[i] + r[i]
    vel[0] = u_t[0] + w[1] * r[2] - w[2] * r[1]
    vel[1] = u_t[1] + w[2] * r[0] - w[0] * r[2]
    vel[2] = u_t[2] + w[0] * r[1] - w[1] * r[0]


@njit(cache=True)
def _generalized(sign: float, G: np.ndarray, r: np.ndarray, F: np.ndarray, M: np.ndarray, g: np.ndarray) -> None:
    """Generalized force (6, on displacement and Rxyz angles) of ``sign (F at arm r, M)`` on a node."""
    t0 = sign * (r[1] * F[2] - r[2] * F[1] + M[0])
    t1 = sign * (r[2] * F[0] - r[0] * F[2] + M[1])
    t2 = sign * (r[0] * F[1] - r[1] * F[0] + M[2])
    for i in range(3):
        g[i] = sign * F[i]
        g[3 + i] = G[0, i] * t0 + G[1, i] * t1 + G[2, i] * t2


@njit(cache=True)
def _relative(A: np.ndarray, a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """``out = Aᵀ (a − b)``."""
    for i in range(3):
        out[i] = A[0, i] * (a[0] - b[0]) + A[1, i] * (a[1] - b[1]) + A[2, i] * (a[2] - b[2])


@njit(cache=True)
def _bearing(rec, coef: np.ndarray, lin: np.ndarray, u: np.ndarray, g: np.ndarray, load: np.ndarray) -> bool:
    """One bearing (its :data:`BEARING` record; ``coef`` its map's spline coefficients, ``lin`` the flat linear
    store) from the motion of its two sides; returns the out-of-map flag of a map bearing.

    ``u`` (24): housing-side node motion (6), shaft side (6), their rates (6, 6). Writes the generalized forces
    on the two nodes' coordinates into ``g`` (12) and the load on the housing (global axes) into ``load`` (6).
    """
    geo = rec.geo
    # a few blocks instead of one array per quantity: each allocation costs ~20 ns, the whole bearing ~3 µs
    m33 = np.empty((5, 3, 3))
    x0, x1 = np.empty((5, 3)), np.empty((5, 3))
    buf = np.empty(18)
    A0, G0, A1, G1, R = m33[0], m33[1], m33[2], m33[3], m33[4]
    _kinematics(geo[0, :6], geo[0, 6:], u[0:6], u[12:18], A0, G0, x0)
    _kinematics(geo[1, :6], geo[1, 6:], u[6:12], u[18:24], A1, G1, x1)
    state, out = buf[:12], buf[12:]
    # J0 components of the relative position, velocity and angular velocity
    _relative(A0, x1[0], x0[0], state[0:3])
    _relative(A0, x1[2], x0[2], state[6:9])
    _relative(A0, x1[3], x0[3], state[9:12])
    for i in range(3):
        for j in range(3):
            R[i, j] = A0[0, i] * A1[0, j] + A0[1, i] * A1[1, j] + A0[2, i] * A1[2, j]
    # Exudyn's RotationMatrix2RotXYZ
    state[3] = math.atan2(-R[1, 2], R[2, 2])
    state[4] = math.atan2(R[0, 2], math.sqrt(abs(1.0 - R[0, 2] * R[0, 2])))
    state[5] = math.atan2(-R[0, 1], R[0, 0])
    if rec.kind == 0:
        outside = map_kernel.housing_load(coef, rec.box, rec.mirror, rec.beta, state, out)
    else:
        outside = False
        _linear_load(rec, lin, state, out)
    F, M = load[:3], load[3:]
    for i in range(3):
        F[i] = A0[i, 0] * out[0] + A0[i, 1] * out[1] + A0[i, 2] * out[2]
        M[i] = A0[i, 0] * out[3] + A0[i, 1] * out[4] + A0[i, 2] * out[5]
    _generalized(1.0, G0, x0[1], F, M, g[0:6])
    _generalized(-1.0, G1, x1[1], F, M, g[6:12])
    return outside


@njit(cache=True)
def _linear_load(rec, lin: np.ndarray, state: np.ndarray, out: np.ndarray) -> None:
    """Load ``K x + C x'`` (6, J0) of a linear bearing from the connector state (as
    :func:`~mbs_gearbox.bearings.map_kernel.housing_load`: the spin dropped, the tilt rates solved from the angular
    velocity), ``K`` and ``C`` interpolated linearly at the shaft's spin speed (held at the table's ends)."""
    a0, a1 = state[3], state[4]
    w0, w1, w2 = state[9], state[10], state[11]
    s0, c0 = math.sin(a0), math.cos(a0)
    spin_t = (-s0 * w1 + c0 * w2) / math.cos(a1)
    x = np.empty(6)
    xt = np.empty(6)
    x[0], x[1], x[2], x[3], x[4], x[5] = state[0], state[1], state[2], a0, a1, 0.0
    xt[0], xt[1], xt[2] = state[6], state[7], state[8]
    xt[3], xt[4], xt[5] = w0 - math.sin(a1) * spin_t, c0 * w1 + s0 * w2, 0.0
    o, n = rec.lin_offset, rec.n_speeds
    speeds = lin[o : o + n]
    i, w = 0, 0.0
    if n > 1:
        sp = min(max(abs(spin_t), speeds[0]), speeds[n - 1])
        while i < n - 2 and speeds[i + 1] < sp:
            i += 1
        w = (sp - speeds[i]) / (speeds[i + 1] - speeds[i])
    K0, C0 = o + n + 36 * i, o + n + 36 * n + 36 * i
    for r in range(6):
        acc = 0.0
        for c in range(6):
            k = lin[K0 + 6 * r + c]
            d = lin[C0 + 6 * r + c]
            if w > 0.0:
                k += w * (lin[K0 + 36 + 6 * r + c] - k)
                d += w * (lin[C0 + 36 + 6 * r + c] - d)
            acc += k * x[c] + d * xt[c]
        out[r] = acc


@njit(cache=True)
def _gather(slot: int, nphi: int, phi: np.ndarray, q: np.ndarray, v: np.ndarray, u: np.ndarray, side: int) -> None:
    """Motion of one bearing side into ``u`` (see :func:`_bearing`): a node's coordinates at ``slot``,
    a modal interface ``phi[:, :nphi] x`` (x at ``slot``), or none (ground, ``slot`` < 0)."""
    for i in range(6):
        a, b = 0.0, 0.0
        if slot >= 0 and nphi > 0:
            for k in range(nphi):
                a += phi[i, k] * q[slot + k]
                b += phi[i, k] * v[slot + k]
        elif slot >= 0:
            a, b = q[slot + i], v[slot + i]
        u[6 * side + i], u[12 + 6 * side + i] = a, b


@njit(cache=True)
def _scatter(slot: int, nphi: int, phi: np.ndarray, g: np.ndarray, f: np.ndarray) -> None:
    """Add a side's generalized force ``g`` (6) to ``f`` (the transpose of :func:`_gather`)."""
    if slot < 0:
        return
    if nphi > 0:
        for k in range(nphi):
            f[slot + k] += (
                phi[0, k] * g[0]
                + phi[1, k] * g[1]
                + phi[2, k] * g[2]
                + phi[3, k] * g[3]
                + phi[4, k] * g[4]
                + phi[5, k] * g[5]
            )
    else:
        for i in range(6):
            f[slot + i] += g[i]


@njit(cache=True)
def _coef(coef: np.ndarray, rec) -> np.ndarray:
    """A bearing's spline coefficients (n0, n1, n2, n3, 5) in the flat array of all maps."""
    o = rec.coef_offset
    n0, n1, n2, n3 = rec.coef_shape[0], rec.coef_shape[1], rec.coef_shape[2], rec.coef_shape[3]
    return coef[o : o + n0 * n1 * n2 * n3 * 5].reshape((n0, n1, n2, n3, 5))


@njit(cache=True)
def _bearing_at(
    rec,
    phi: np.ndarray,
    coef: np.ndarray,
    lin: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    u: np.ndarray,
    g: np.ndarray,
    load: np.ndarray,
) -> bool:
    """A bearing (its :data:`BEARING` record, interface map ``phi``) at the bank state ``q``, ``v``: its side
    motions into ``u``, then :func:`_bearing` (generalized forces ``g``, ``load``); returns the out-of-map flag."""
    _gather(rec.housing_slot, rec.n_phi, phi, q, v, u, 0)
    _gather(rec.shaft_slot, 0, phi, q, v, u, 1)
    return _bearing(rec, _coef(coef, rec), lin, u, g, load)


@njit(cache=True)
def _mesh_force(
    rec, flat: np.ndarray, t: float, delta: float, tau: float, delta_t: float, tau_t: float, theta1: float
) -> tuple[float, float]:
    """Normal force and tilting moment of a mesh (:func:`mesh_kernel.mesh_force` on its :data:`MESH` record's
    arrays)."""
    go, ng, ro, nl, lo = rec.grid_offset, rec.n_grid, rec.rows_offset, rec.n_loads, rec.loads_offset
    so, ns, eo, ne = rec.series_offset, rec.n_series, rec.ecc_offset, rec.n_ecc
    sl, nz, zo = rec.slices_offset, rec.n_slices, rec.z_offset
    return mesh_kernel.mesh_force(
        flat[go : go + ng],
        flat[ro : ro + ng * nl].reshape((ng, nl)),
        flat[lo : lo + nl],
        flat[sl : sl + nz * ng * nl].reshape((nz, ng, nl)),
        flat[zo : zo + nz],
        rec.par,
        flat[so : so + 2 * ns].reshape((ns, 2)),
        flat[eo : eo + 4 * ne].reshape((ne, 4)),
        t,
        delta,
        tau,
        delta_t,
        tau_t,
        theta1,
        np.zeros(nz),
    )


@njit(cache=True)
def _mesh_state(rec, q: np.ndarray, v: np.ndarray):
    """Compression ``-D·q``, relative tilt ``-Dz·q``, their rates and the driving gear's spin angle of a mesh."""
    d, d_t, a, a_t = 0.0, 0.0, 0.0, 0.0
    for i in range(12):
        c = rec.coords[i]
        d -= rec.D[i] * q[c]
        d_t -= rec.D[i] * v[c]
        a -= rec.Dz[i] * q[c]
        a_t -= rec.Dz[i] * v[c]
    return d, a, d_t, a_t, q[rec.coords[5]]


@njit(cache=True)
def bank_forces(
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    bearings: np.ndarray,
    b_phi: np.ndarray,
    coef: np.ndarray,
    lin: np.ndarray,
    meshes: np.ndarray,
    m_flat: np.ndarray,
    dampers: np.ndarray,
    d_flat: np.ndarray,
    torques: np.ndarray,
    controllers: np.ndarray,
    f: np.ndarray,
    loads: np.ndarray,
    counts: np.ndarray,
) -> None:
    """Add the generalized forces of every bank element at ``(t, q, v)`` to ``f``; bearing loads on the
    housing (global axes) into ``loads`` (nb, 6); counts (nb, 2): evaluations and out-of-map
    evaluations, incremented. The layout is that of :meth:`ForceBank.build` (records :data:`BEARING`,
    :data:`MESH`, :data:`DAMPER`, :data:`TORQUE`, :data:`CONTROLLER` and their flat stores)."""
    u, g = np.empty(24), np.empty(12)
    for b in range(bearings.shape[0]):
        rec = bearings[b]
        outside = _bearing_at(rec, b_phi[b], coef, lin, q, v, u, g, loads[b])
        counts[b, 0] += 1
        counts[b, 1] += outside
        _scatter(rec.housing_slot, rec.n_phi, b_phi[b], g[0:6], f)
        _scatter(rec.shaft_slot, 0, b_phi[b], g[6:12], f)
    for m in range(meshes.shape[0]):
        rec = meshes[m]
        d, a, d_t, a_t, th = _mesh_state(rec, q, v)
        F, M = _mesh_force(rec, m_flat, t, d, a, d_t, a_t, th)
        for i in range(12):
            f[rec.coords[i]] += F * rec.D[i] + M * rec.Dz[i]
    for k in range(dampers.shape[0]):
        i0, n, o = dampers[k].slot, dampers[k].size, dampers[k].offset
        f[i0 : i0 + n] -= d_flat[o : o + n * n].reshape((n, n)) @ v[i0 : i0 + n]
    for k in range(torques.shape[0]):
        tr = torques[k]
        i = tr.spin
        tq = ramped_road_torque(tr.T0, tr.k1, tr.k2, tr.ramp, t, v[i])
        if tr.moment >= 0:
            f[tr.moment] += tq * math.sin(tr.phi_y + q[tr.tilt])
        f[i] += tq
    for k in range(controllers.shape[0]):
        c = controllers[k]
        theta, omega = _reference(c, t)
        f[c.coord] += c.feed + c.ki * (theta - q[c.coord]) + c.kp * (omega - v[c.coord])


@njit(cache=True)
def _reference(c, t: float) -> tuple[float, float]:
    """Reference angle and speed of a :data:`CONTROLLER` at time ``t``."""
    tau = max(t - c.hold, 0.0)
    return c.theta0 + c.ratio * (c.omega0 * t + 0.5 * c.alpha * tau * tau), c.ratio * (c.omega0 + c.alpha * tau)


@njit(cache=True)
def _step(x: float, scale: float) -> float:
    """Finite-difference step for a coordinate of magnitude ``x`` on the scale ``scale``."""
    return scale * (1.0 + abs(x))


@njit(cache=True)
def bank_jacobian(
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    fq: float,
    fv: float,
    bearings: np.ndarray,
    b_phi: np.ndarray,
    coef: np.ndarray,
    lin: np.ndarray,
    meshes: np.ndarray,
    m_flat: np.ndarray,
    dampers: np.ndarray,
    d_flat: np.ndarray,
    torques: np.ndarray,
    controllers: np.ndarray,
    J: np.ndarray,
) -> None:
    """``J`` (n, n) += ``-(fq ∂f/∂q + fv ∂f/∂v)`` of :func:`bank_forces` (Exudyn's left-hand-side
    Jacobian with the integrator's factors).

    Each bearing is differentiated over the motions of its non-ground sides (central differences in
    the positions, forward differences in the rates, to which its load is linear) and chained with its
    sides' maps (a node: identity; a modal interface: ``phi``); each mesh by central differences over
    its compression, rate and spin angle; the dampers enter exactly. Steps: 1e-9 m, 1e-8 rad and 1e-6
    per unit rate, scaled by ``1 + |x|``: the maps are cubic splines, so the truncation error stays
    below the round-off.
    """
    u, up, g0, gp, gm, load = np.empty(24), np.empty(24), np.empty(12), np.empty(12), np.empty(12), np.empty(6)
    K = np.zeros((12, 24))
    W = np.empty((12, 12))
    slots = np.empty(2, np.int64)
    sizes = np.empty(2, np.int64)
    for b in range(bearings.shape[0]):
        rec = bearings[b]
        c = _coef(coef, rec)
        _bearing_at(rec, b_phi[b], coef, lin, q, v, u, g0, load)
        slots[0], slots[1] = rec.housing_slot, rec.shaft_slot
        sizes[0], sizes[1] = rec.n_phi, 0
        K[:, :] = 0.0
        for j in range(24):
            side = (j % 12) // 6
            if slots[side] < 0:  # the ground has no coordinates
                continue
            up[:] = u
            if j < 12:  # positions: central differences
                h = _step(u[j], 1e-9 if j % 6 < 3 else 1e-8)
                up[j] = u[j] + h
                _bearing(rec, c, lin, up, gp, load)
                up[j] = u[j] - h
                _bearing(rec, c, lin, up, gm, load)
                for i in range(12):
                    K[i, j] = (gp[i] - gm[i]) / (2.0 * h)
            else:  # rates: the damping load is linear in them
                h = _step(u[j], 1e-6)
                up[j] = u[j] + h
                _bearing(rec, c, lin, up, gp, load)
                for i in range(12):
                    K[i, j] = (gp[i] - g0[i]) / h
        for i in range(12):
            for j in range(12):
                W[i, j] = -(fq * K[i, j] + fv * K[i, 12 + j])
        for a in range(2):
            if slots[a] < 0:
                continue
            for cc in range(2):
                if slots[cc] < 0:
                    continue
                _add_block(
                    J, W[6 * a : 6 * a + 6, 6 * cc : 6 * cc + 6], slots[a], sizes[a], slots[cc], sizes[cc], b_phi[b]
                )
    x, xp, xm = np.empty(5), np.empty(5), np.empty(5)
    dF, dM = np.empty(5), np.empty(5)
    for m in range(meshes.shape[0]):
        rec = meshes[m]
        x[0], x[1], x[2], x[3], x[4] = _mesh_state(rec, q, v)
        for j in range(5):  # compression, tilt (positions), their rates, spin angle
            h = _step(x[j], (1e-9, 1e-8, 1e-6, 1e-6, 1e-8)[j])
            xp[:] = x
            xm[:] = x
            xp[j] += h
            xm[j] -= h
            Fp, Mp = _mesh_force(rec, m_flat, t, xp[0], xp[1], xp[2], xp[3], xp[4])
            Fm, Mm = _mesh_force(rec, m_flat, t, xm[0], xm[1], xm[2], xm[3], xm[4])
            dF[j], dM[j] = (Fp - Fm) / (2.0 * h), (Mp - Mm) / (2.0 * h)
        i5 = rec.coords[5]
        # f = F D + M Dz with d(delta, tau)/dq = d(delta_t, tau_t)/dv = -(D, Dz)
        for i in range(12):
            Di, Zi = rec.D[i], rec.Dz[i]
            a0 = Di * (fq * dF[0] + fv * dF[2]) + Zi * (fq * dM[0] + fv * dM[2])
            a1 = Di * (fq * dF[1] + fv * dF[3]) + Zi * (fq * dM[1] + fv * dM[3])
            for j in range(12):
                J[rec.coords[i], rec.coords[j]] += a0 * rec.D[j] + a1 * rec.Dz[j]
            J[rec.coords[i], i5] -= fq * (Di * dF[4] + Zi * dM[4])
    for k in range(dampers.shape[0]):
        i0, n, o = dampers[k].slot, dampers[k].size, dampers[k].offset
        for i in range(n):
            for j in range(n):
                J[i0 + i, i0 + j] += fv * d_flat[o + i * n + j]
    for k in range(torques.shape[0]):
        tr = torques[k]
        i = tr.spin
        w = v[i]
        h = _step(w, 1e-6)
        tq = ramped_road_torque(tr.T0, tr.k1, tr.k2, tr.ramp, t, w)
        dtq = (
            ramped_road_torque(tr.T0, tr.k1, tr.k2, tr.ramp, t, w + h)
            - ramped_road_torque(tr.T0, tr.k1, tr.k2, tr.ramp, t, w - h)
        ) / (2 * h)
        if tr.moment >= 0:
            a = tr.phi_y + q[tr.tilt]
            J[tr.moment, tr.tilt] -= fq * tq * math.cos(a)
            J[tr.moment, i] -= fv * dtq * math.sin(a)
        J[i, i] -= fv * dtq
    for k in range(controllers.shape[0]):
        c = controllers[k]
        J[c.coord, c.coord] += fq * c.ki + fv * c.kp


@njit(cache=True)
def _add_block(J: np.ndarray, W: np.ndarray, sa: int, na: int, sc: int, nc: int, phi: np.ndarray) -> None:
    """``J[rows a, cols c] += P_aᵀ W P_c`` with P the side map of :func:`_gather` (``n`` 0: identity)."""
    ra = na if na > 0 else 6
    rc = nc if nc > 0 else 6
    WP = np.zeros((6, rc))
    for i in range(6):
        for k in range(rc):
            if nc > 0:
                s = 0.0
                for j in range(6):
                    s += W[i, j] * phi[j, k]
                WP[i, k] = s
            else:
                WP[i, k] = W[i, k]
    for r in range(ra):
        for k in range(rc):
            if na > 0:
                s = 0.0
                for j in range(6):
                    s += phi[j, r] * WP[j, k]
            else:
                s = WP[r, k]
            J[sa + r, sc + k] += s


class ForceBank:
    """Map bearings, line-of-action meshes, dampers, road-load torques and speed controllers collected for one
    ``ObjectGenericODE2`` with compiled forces (:func:`bank_forces`) and Jacobian (:func:`bank_jacobian`).

    Add elements with the ``add_*`` methods, then :meth:`build` once all nodes exist.
    Bearing laws are :class:`~mbs_gearbox.mbs.bearing_element.MapLaw` (their map's compiled arrays
    ``coef`` and ``box``, ``mirror``, ``beta``); their ``counts`` become rows of the bank's counter array.
    """

    def __init__(self) -> None:
        self.bearings: list[tuple[str, MarkerPoint, MarkerPoint, MapLaw | LinearLaw]] = []
        self.meshes: list[tuple[str, int, int, np.ndarray, MeshLaw]] = []  # D and Dz stacked (2, 12)
        self.dampers: list[tuple[int, np.ndarray]] = []
        self.torques: list[tuple[int, int, RoadLoad, float]] = []
        self.controllers: list[tuple[int, int, tuple]] = []
        self.object_number: int | None = None

    @property
    def empty(self) -> bool:
        """No element queued."""
        return not (self.bearings or self.meshes or self.dampers or self.torques or self.controllers)

    def add_bearing(self, name: str, housing: MarkerPoint, shaft: MarkerPoint, law: MapLaw | LinearLaw) -> int:
        """Queue a bearing; returns its index (for :meth:`bearing_load`)."""
        if shaft.phi is not None:
            raise ValueError(f"bearing {name!r}: a modal interface must be the housing side")
        self.bearings.append((name, housing, shaft, law))
        return len(self.bearings) - 1

    def add_mesh(
        self,
        name: str,
        node1: int,
        node2: int,
        d1: np.ndarray,
        d2: np.ndarray,
        law: MeshLaw,
        dz1: np.ndarray | None = None,
        dz2: np.ndarray | None = None,
    ) -> None:
        """Queue a mesh of :func:`~mbs_gearbox.mbs.mesh_element.add_loa_mesh` (same ``d1, d2``, ``dz1, dz2``,
        law)."""
        D = np.concatenate((-np.asarray(d1, float), np.asarray(d2, float)))
        Dz = np.zeros(12) if dz1 is None else np.concatenate((-np.asarray(dz1, float), np.asarray(dz2, float)))
        self.meshes.append((name, node1, node2, np.stack((D, Dz)), law))

    def add_damping(self, node: int, damping: np.ndarray) -> None:
        """Queue the force ``-D ẋ`` on all coordinates ``x`` of ``node`` (a modal housing's dense damping)."""
        self.dampers.append((int(node), np.ascontiguousarray(damping, dtype=float)))

    def add_spin_torque(self, node: int, road: RoadLoad, ramp: float, size: int = 6) -> None:
        """Queue the road load ``road`` ramped in over ``ramp`` [s] (:func:`drive.ramped_road_torque` of the
        spin speed): about the body z axis of Rxyz node ``node`` (``size`` 6), as a body-fixed
        ``LoadTorqueVector``: generalized force ``T (sin φy, 0, 1)`` on the angles; or on the coordinate of a 1-D
        rotor node (``size`` 1)."""
        self.torques.append((int(node), int(size), road, float(ramp)))

    def add_controller(
        self, node: int, size: int, kp: float, ki: float, ratio: float, profile, theta0: float = 0.0, feed: float = 0.0
    ) -> None:
        """Queue a PI speed controller on the spin coordinate of ``node`` (an Rxyz node, ``size`` 6, or a 1-D rotor,
        ``size`` 1): the torque ``feed + ki (θ_ref - θ) + kp (ω_ref - ω)`` [N m] that holds it on ``ratio`` times the
        speed profile ``profile`` (``omega0``, ``alpha``, ``hold``), from the angle ``theta0`` at t = 0."""
        par = (kp, ki, feed, ratio, theta0, profile.omega0, profile.alpha, profile.hold)
        self.controllers.append((int(node), int(size), tuple(float(x) for x in par)))

    def build(self, mbs: exu.MainSystem) -> int:
        """Pack the elements into the kernels' layout and add the ``ObjectGenericODE2``; returns its number."""
        size: dict[int, int] = {}
        for _, h, sh, _ in self.bearings:
            size.update({p.node: p.size for p in (h, sh) if p.node is not None})
        for _, n1, n2, _, _ in self.meshes:
            size.update({n1: 6, n2: 6})
        size.update({n: len(D) for n, D in self.dampers})
        size.update({n: sz for n, sz, _, _ in self.torques})
        size.update({n: sz for n, sz, _ in self.controllers})
        nodes = list(size)
        slot = dict(zip(nodes, np.cumsum([0] + [size[n] for n in nodes[:-1]]).tolist()))
        self._n = int(sum(size.values()))
        torques = np.zeros(len(self.torques), TORQUE)
        for k, (n, sz, r, ramp) in enumerate(self.torques):
            i = slot[n]
            if sz == 6:
                phi_y = float(mbs.GetNode(n)["referenceCoordinates"][4])
                torques[k] = (i + 5, i + 3, i + 4, phi_y, r.T0, r.k1, r.k2, ramp)
            else:
                torques[k] = (i, -1, -1, 0.0, r.T0, r.k1, r.k2, ramp)
        controllers = np.zeros(len(self.controllers), CONTROLLER)
        for k, (n, sz, par) in enumerate(self.controllers):
            controllers[k] = (slot[n] + (5 if sz == 6 else 0), *par)
        self._layout = (
            self._bearing_layout(slot) + self._mesh_layout(slot) + self._damper_layout(slot) + (torques, controllers)
        )
        self._loads = np.zeros((len(self.bearings), 6))
        self._ltg = None  # global coordinate indices, after Assemble(): see :meth:`assembled`
        z = np.zeros(self._n)
        # the compiled kernel for these argument types: calling it skips the dispatcher's typing of all 16
        # arguments on every residual (five record arrays among them; 1.9 against 0.7 µs a call, measured)
        self._forces = bank_forces.compile(
            tuple(typeof(a) for a in (0.0, z, z, *self._layout, z, self._loads, self._counts))
        )
        self.object_number = int(
            mbs.AddObject(
                ei.ObjectGenericODE2(
                    name="force_bank",
                    nodeNumbers=nodes,
                    forceUserFunction=self._uf,
                    jacobianUserFunction=self._jac,
                    visualization=ei.VObjectGenericODE2(show=False),
                )
            )
        )
        return self.object_number

    def _bearing_layout(self, slot: dict[int, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """:data:`BEARING` records, the interface maps (nb, 6, n_phi), the flat spline coefficients of the map
        bearings and the flat store of the linear bearings' speed tables."""
        nb = len(self.bearings)
        n_phi = max([h.size for _, h, _, _ in self.bearings if h.phi is not None], default=1)
        recs = np.zeros(nb, BEARING)
        phi = np.zeros((nb, 6, n_phi))
        coefs, lins = [], []
        self._counts = np.zeros((nb, 2), np.int64)
        offset, lin_offset = 0, 0
        for b, (_, h, sh, law) in enumerate(self.bearings):
            r = recs[b]
            r["housing_slot"] = -1 if h.node is None else slot[h.node]
            r["shaft_slot"] = -1 if sh.node is None else slot[sh.node]
            for k, point in enumerate((h, sh)):
                r["geo"][k, : len(point.reference)] = point.reference
                r["geo"][k, 6:] = point.offset
            if h.phi is not None:
                phi[b, :, : h.size] = h.phi
                r["n_phi"] = h.size
            if isinstance(law, LinearLaw):
                r["kind"], r["lin_offset"], r["n_speeds"] = 1, lin_offset, len(law.speeds)
                block = np.concatenate((law.speeds, law.stiffness.ravel(), law.damping.ravel()))
                lins.append(block)
                lin_offset += block.size
                continue
            c = np.ascontiguousarray(law.stiffness_map.coef, dtype=float)
            r["coef_offset"] = offset
            r["coef_shape"] = c.shape[:4]
            offset += c.size
            coefs.append(c.ravel())
            r["box"] = law.stiffness_map.box
            r["mirror"] = law.mirror
            r["beta"] = law.beta
            self._counts[b] = law.counts
            law.counts = self._counts[b]  # the law's counters now count the bank's evaluations
        flat = np.concatenate(coefs) if coefs else np.zeros(0)
        return recs, phi, flat, np.concatenate(lins) if lins else np.zeros(0)

    def _mesh_layout(self, slot: dict[int, int]) -> tuple[np.ndarray, np.ndarray]:
        """:data:`MESH` records and the flat store of their tables, series and eccentricities."""
        recs = np.zeros(len(self.meshes), MESH)
        flat: list[np.ndarray] = []
        offset = 0
        for m, (_, n1, n2, D, law) in enumerate(self.meshes):
            r = recs[m]
            r["coords"] = np.r_[slot[n1] : slot[n1] + 6, slot[n2] : slot[n2] + 6]
            r["D"], r["Dz"] = D
            r["par"] = law.par
            f = law.fast
            arrays = (f.grid, f.rows, f.loads, f.slice_forces, f.z, law.series, law.ecc)
            starts = offset + np.cumsum([0] + [a.size for a in arrays[:-1]])
            r["grid_offset"], r["n_grid"] = starts[0], len(f.grid)
            r["rows_offset"], r["n_loads"], r["loads_offset"] = starts[1], len(f.loads), starts[2]
            r["slices_offset"], r["n_slices"], r["z_offset"] = starts[3], f.n_slices, starts[4]
            r["series_offset"], r["n_series"] = starts[5], len(law.series)
            r["ecc_offset"], r["n_ecc"] = starts[6], len(law.ecc)
            offset += sum(a.size for a in arrays)
            flat += [a.ravel() for a in arrays]
        return recs, np.concatenate(flat) if flat else np.zeros(0)

    def _damper_layout(self, slot: dict[int, int]) -> tuple[np.ndarray, np.ndarray]:
        """:data:`DAMPER` records and the flat store of their matrices."""
        recs = np.zeros(len(self.dampers), DAMPER)
        offset = 0
        for k, (n, D) in enumerate(self.dampers):
            recs[k] = slot[n], len(D), offset
            offset += D.size
        return recs, np.concatenate([D.ravel() for _, D in self.dampers]) if self.dampers else np.zeros(0)

    def assembled(self, mbs: exu.MainSystem) -> None:
        """Read the bank's global coordinate indices (call after ``mbs.Assemble()``)."""
        self._ltg = np.asarray(mbs.systemData.GetObjectLTGODE2(self.object_number), np.int64)

    def _uf(self, mbs, t, item, q, q_t):
        n = self._n
        f = np.zeros(n)
        self._forces(
            t, np.fromiter(q, float, n), np.fromiter(q_t, float, n), *self._layout, f, self._loads, self._counts
        )
        # a list crosses into Exudyn's vector faster than an array (measured 1.7 µs less a call at 12 coordinates)
        return f.tolist()

    def _jac(self, mbs, t, item, q, q_t, fq, fv):
        J = np.zeros((self._n, self._n))
        bank_jacobian(t, np.asarray(q, float), np.asarray(q_t, float), fq, fv, *self._layout, J)
        return J

    def loads_series(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Loads on the housing (global axes) of all bearings at n states: ``q``, ``v`` (n, N) coordinates and
        velocities of the assembled system; (n, nb, 6). Sensor reads, not solver evaluations: not counted."""
        return bearing_load_series(
            np.ascontiguousarray(q[:, self._ltg]),
            np.ascontiguousarray(v[:, self._ltg]),
            *self._layout[:4],
        )

    def bearing_load(self, mbs: exu.MainSystem, index: int) -> np.ndarray:
        """``[Fx, Fy, Fz, Mx, My, Mz]`` on the housing (global axes) of bearing ``index`` at the current
        state (the recording reads all bearings over its samples through :meth:`loads_series`)."""
        sd = mbs.systemData
        return self.loads_series(
            np.asarray(sd.GetODE2Coordinates())[None], np.asarray(sd.GetODE2Coordinates_t())[None]
        )[0, index]


@njit(cache=True)
def bearing_load_series(
    q: np.ndarray, v: np.ndarray, bearings: np.ndarray, b_phi: np.ndarray, coef: np.ndarray, lin: np.ndarray
) -> np.ndarray:
    """Bearing loads on the housing (global axes), (n, nb, 6), at n states ``q``, ``v`` (n, bank size)."""
    nb = bearings.shape[0]
    out = np.zeros((q.shape[0], nb, 6))
    u, g = np.empty(24), np.empty(12)
    for k in range(q.shape[0]):
        for b in range(nb):
            _bearing_at(bearings[b], b_phi[b], coef, lin, q[k], v[k], u, g, out[k, b])
    return out
