"""Compiled (numba) evaluation of a stiffness map's force and its derivative along a direction.

The time-domain bearing element evaluates its map once per Newton iteration per bearing; in Python
that evaluation was half of a two-stage-gearbox step (``scripts/bench/bench_force_floor.py``). This
kernel is :meth:`StiffnessMap.evaluate`'s arithmetic contracted with a direction (no K formed),
compiled with numba; ``tests/test_bearings_force_rate.py`` checks it against ``evaluate`` (the
Python reference, still used where K is needed: statics, frequency domain) and finite differences.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def _basis(u: float, d: float, w: np.ndarray, dw: np.ndarray) -> None:
    v = 1.0 - u
    u2 = u * u
    u3 = u2 * u
    w[0] = v * v * v / 6.0
    w[1] = (3.0 * u3 - 6.0 * u2 + 4.0) / 6.0
    w[2] = (-3.0 * u3 + 3.0 * u2 + 3.0 * u + 1.0) / 6.0
    w[3] = u3 / 6.0
    dw[0] = -0.5 * v * v * d
    dw[1] = (1.5 * u2 - 2.0 * u) * d
    dw[2] = (-1.5 * u2 + u + 0.5) * d
    dw[3] = 0.5 * u2 * d


@njit(cache=True)
def _spline(
    coef: np.ndarray, lo: np.ndarray, hl: np.ndarray, ih: np.ndarray, p: np.ndarray, f: np.ndarray, g: np.ndarray
) -> None:
    """Value f (5) and gradient g (4, 5) of the tensor-product spline at p (inside the box)."""
    W = np.empty((4, 4))
    D = np.empty((4, 4))
    idx = np.empty(4, np.int64)
    for a in range(4):
        sa = (p[a] - lo[a]) / hl[a]
        i = int(math.floor(sa))
        # the last interval of n grid nodes starts at node n - 2, and its four coefficients are i .. i + 3 of
        # the n + 2 per axis: clamp to shape - 4 (shape - 2 read one coefficient past the array at the box's
        # upper edge, where every point clamped from outside lands: garbage, at times NaN)
        i = min(max(i, 0), coef.shape[a] - 4)
        idx[a] = i
        _basis(sa - i, ih[a], W[a], D[a])
    f[:] = 0.0
    g[:, :] = 0.0
    i0, i1, i2, i3 = idx[0], idx[1], idx[2], idx[3]
    # sum factorisation: contract the last axis (its four rows written out, so the compiler keeps the
    # weights in registers), then the third, then the first two: 1.4 µs against 2.4 µs for the loop
    # over all four axes, 6 µs for the full 256-term product
    w30, w31, w32, w33 = W[3, 0], W[3, 1], W[3, 2], W[3, 3]
    d30, d31, d32, d33 = D[3, 0], D[3, 1], D[3, 2], D[3, 3]
    sv = np.empty(5)
    s2 = np.empty(5)
    s3 = np.empty(5)
    for a0 in range(4):
        for a1 in range(4):
            sv[:] = 0.0
            s2[:] = 0.0
            s3[:] = 0.0
            for a2 in range(4):
                blk = coef[i0 + a0, i1 + a1, i2 + a2]
                r0, r1, r2, r3 = blk[i3], blk[i3 + 1], blk[i3 + 2], blk[i3 + 3]
                w2, d2 = W[2, a2], D[2, a2]
                for o in range(5):
                    tw = w30 * r0[o] + w31 * r1[o] + w32 * r2[o] + w33 * r3[o]
                    td = d30 * r0[o] + d31 * r1[o] + d32 * r2[o] + d33 * r3[o]
                    sv[o] += w2 * tw
                    s2[o] += d2 * tw
                    s3[o] += w2 * td
            w01 = W[0, a0] * W[1, a1]
            x0 = D[0, a0] * W[1, a1]
            x1 = W[0, a0] * D[1, a1]
            for o in range(5):
                f[o] += w01 * sv[o]
                g[0, o] += x0 * sv[o]
                g[1, o] += x1 * sv[o]
                g[2, o] += w01 * s2[o]
                g[3, o] += w01 * s3[o]


def map_point(q: np.ndarray, p: np.ndarray) -> None:
    """Map coordinates of ``q = (dx, dy, dz, rx, ry)`` into ``p[:4] = (u_r, u_z, t1, t2)``, and the polar
    frame of the radial displacement into ``p[4:6] = (cos, sin)`` (``(1, 0)`` on the axis).

    The map of an axisymmetric bearing is tabulated in the frame that turns with the radial displacement:
    ``u_r`` its length, ``t1``/``t2`` the tilts about the axes along and across it. Both the compiled
    kernel and :meth:`StiffnessMap.evaluate` take their coordinates from here.

    Examples
    --------
    >>> p = np.empty(6)
    >>> map_point(np.array([3e-6, 4e-6, 1e-6, 1e-4, 0.0]), p)
    >>> [round(float(x), 12) for x in p]
    [5e-06, 1e-06, 6e-05, -8e-05, 0.6, 0.8]
    """
    dx, dy = q[0], q[1]
    ur = math.hypot(dx, dy)
    if ur > 0.0:
        c, s = dx / ur, dy / ur
    else:
        c, s = 1.0, 0.0
    p[0], p[1] = ur, q[2]
    p[2] = c * q[3] + s * q[4]
    p[3] = -s * q[3] + c * q[4]
    p[4], p[5] = c, s


#: the compiled twin of :func:`map_point`, for the kernels only: one source, and the Python path calls the
#: plain function. (It was split off when ``force_and_rate`` returned NaN after a callee had been called from
#: Python; that NaN was most likely the read past the coefficients that :func:`_spline` had at the box's upper
#: edge, which depends on the memory after the array.)
_map_point = njit(cache=True)(map_point)
_map_point.__doc__ = None  # not a doctest: see above


@njit(cache=True)
def force_and_rate(coef: np.ndarray, box: np.ndarray, q: np.ndarray, dq: np.ndarray, out: np.ndarray) -> bool:
    """Force (5) into ``out[:5]``, its derivative along ``dq`` (``-K dq``) into ``out[5:]``.

    The arithmetic of :meth:`StiffnessMap.evaluate` (polar map frame of the radial displacement,
    linear extrapolation with the boundary gradient outside the box, the polar chain-rule terms
    evaluated at ``u_r = 0.1 h_r`` near the axis), contracted with ``dq`` instead of forming K.

    Parameters
    ----------
    coef : (n0, n1, n2, n3, 5) B-spline coefficients of the map
    box : (4, 4) rows lower, upper, grid step, inverse grid step per map axis (u_r, u_z, t1, t2)
    q, dq : (5,) (dx, dy, dz, rx, ry) and a direction in the same coordinates
    out : (10,) result buffer

    Returns
    -------
    bool
        True when q lies outside the box (the force is extrapolated).
    """
    lo, up, hl, ih = box[0], box[1], box[2], box[3]
    p = np.empty(6)
    _map_point(q, p)
    ur, t1, t2, c, s = p[0], p[2], p[3], p[4], p[5]
    pc = np.empty(4)
    outside = False
    for a in range(4):
        pc[a] = min(max(p[a], lo[a]), up[a])
        outside = outside or pc[a] != p[a]
    f = np.empty(5)
    g = np.empty((4, 5))
    _spline(coef, lo, hl, ih, pc, f, g)
    if outside:
        for a in range(4):
            for o in range(5):
                f[o] += (p[a] - pc[a]) * g[a, o]
    eps = 0.1 * hl[0]
    if ur >= eps:
        fe, ge, ure = f, g, ur
    else:
        pe = pc.copy()
        pe[0] = eps
        fe = np.empty(5)
        ge = np.empty((4, 5))
        _spline(coef, lo, hl, ih, pe, fe, ge)
        ure = eps
    # map-frame direction q' = T^T dq, then dF' = Jp q' with Jp = [g0, tangential, g1, g2, g3]
    w0, w1 = c * dq[0] + s * dq[1], -s * dq[0] + c * dq[1]
    w3, w4 = c * dq[3] + s * dq[4], -s * dq[3] + c * dq[4]
    # d/dphi of the frame applied to f: (f0, f1, f2, f3, f4) -> (-f1, f0, 0, -f4, f3)
    rot = np.empty(5)
    rot[0], rot[1], rot[2], rot[3], rot[4] = -fe[1], fe[0], 0.0, -fe[4], fe[3]
    d = np.empty(5)
    for o in range(5):
        tang = (ge[2, o] * t2 - ge[3, o] * t1 + rot[o]) / ure
        d[o] = g[0, o] * w0 + tang * w1 + g[1, o] * dq[2] + g[2, o] * w3 + g[3, o] * w4
    out[0] = c * f[0] - s * f[1]
    out[1] = s * f[0] + c * f[1]
    out[2] = f[2]
    out[3] = c * f[3] - s * f[4]
    out[4] = s * f[3] + c * f[4]
    out[5] = c * d[0] - s * d[1]
    out[6] = s * d[0] + c * d[1]
    out[7] = d[2]
    out[8] = c * d[3] - s * d[4]
    out[9] = s * d[3] + c * d[4]
    return outside


@njit(cache=True)
def housing_load(
    coef: np.ndarray, box: np.ndarray, mirror: np.ndarray, beta: float, state: np.ndarray, out: np.ndarray
) -> bool:
    """Load of the shaft on the housing (6) of a map bearing from Exudyn's connector state.

    ``state`` = (displacement 3, Rxyz rotation 3, velocity 3, angular velocity 3) of the shaft marker
    relative to the housing marker in the bearing frame, as ``RigidBodySpringDamper`` hands them over
    (see :mod:`mbs_gearbox.mbs.bearing_element`: the spin entry is dropped, the tilt rates are solved
    from ω). ``mirror`` (6) flips a bearing that carries negative thrust; ``beta`` the damping factor
    (damping force ``-beta K v``). Fuses ``tilt_rates``, ``inner_ring_law``, the model's map law and
    :meth:`BearingForceLaw.force_and_flag` into one call. Returns the out-of-map flag.
    """
    a0, a1 = state[3], state[4]
    w0, w1, w2 = state[9], state[10], state[11]
    s0, c0 = math.sin(a0), math.cos(a0)
    spin_t = (-s0 * w1 + c0 * w2) / math.cos(a1)
    q = np.empty(5)
    v = np.empty(5)
    q[0], q[1], q[2], q[3], q[4] = state[0], state[1], state[2], a0, a1
    v[0], v[1], v[2] = state[6], state[7], state[8]
    v[3], v[4] = w0 - math.sin(a1) * spin_t, c0 * w1 + s0 * w2
    for i in range(5):
        q[i] *= mirror[i]
        v[i] *= mirror[i]
    buf = np.empty(10)
    outside = force_and_rate(coef, box, q, v, buf)
    for i in range(5):
        out[i] = -mirror[i] * (buf[i] + beta * buf[5 + i])
    out[5] = 0.0
    return outside
