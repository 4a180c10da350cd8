"""Fast time-domain path of the bearing law: force and its derivative along a direction without K.

References: the directional derivative is checked against a central finite difference of the map force
(definition of the derivative, independent of either implementation), and the force law against
``F - beta K v`` with K from finite differences.
"""

import numpy as np
import pytest

from mbs_gearbox.bearings import BearingForceLaw, StiffnessMap, b71907_e_pair

G = b71907_e_pair()
U = 2.5e-3 * G.D
T = U / (0.5 * G.d_m)


@pytest.fixture(scope="module")
def smap():
    return StiffnessMap.from_bearing(G, n=(13, 9, 7, 7), n_cage=1)


def _fd_rate(smap, q, v, eps):
    q, v = np.asarray(q, float), np.asarray(v, float)
    return (smap.evaluate(q + eps * v)[0] - smap.evaluate(q - eps * v)[0]) / (2 * eps)


def _inside_off_axis(smap, q):
    ur = np.hypot(q[0], q[1])
    c, s = q[0] / ur, q[1] / ur
    p = np.array([ur, q[2], c * q[3] + s * q[4], -s * q[3] + c * q[4]])
    return ur >= 0.1 * smap._hl[0] and np.all(p >= smap.lower) and np.all(p <= smap.upper)


def test_rate_is_directional_derivative_of_force_inside_the_map(smap):
    rng = np.random.default_rng(3)
    n = 0
    while n < 40:
        q = rng.uniform(-0.7, 0.7, 5) * [U, U, U, T, T]
        if not _inside_off_axis(smap, q):
            continue
        n += 1
        v = rng.normal(size=5) * [U, U, U, T, T]
        F, dF, out = smap.force_and_rate(q, v)
        F0, _, out0 = smap.evaluate(q)
        assert not out and not out0
        # same spline, other contraction order: equal to round-off
        np.testing.assert_allclose(F, F0, rtol=0, atol=1e-12 * np.abs(F0).max())
        ref = _fd_rate(smap, q, v, 1e-6)
        # central difference, step 1e-6 of the map scale: truncation ~1e-12 relative, round-off
        # ~1e-16 / 1e-6 = 1e-10 of |F|; 1e-6 of the rate scale covers both with margin
        np.testing.assert_allclose(dF, ref, rtol=0, atol=1e-6 * max(np.abs(ref).max(), 1e-4 * np.abs(F0).max()))


def test_rate_outside_the_map_and_near_the_axis_equals_the_documented_tangent(smap):
    """There the tangent of ``evaluate`` is by definition not the exact derivative (gradient frozen at the
    box edge; polar terms regularised within 0.1 h_r of the axis), and the fast path must return it."""
    # q = 0: the radial direction is undefined, both take the x axis
    rng = np.random.default_rng(5)
    for q in (
        [1.4 * U, 0.1 * U, 0.0, 0.1 * T, 0.0],
        [0.2 * U, 0.1 * U, 1.2 * U, 0.0, 0.0],
        [1e-3 * U, -1e-3 * U, 0.1 * U, 0.1 * T, 0.2 * T],
        [0.0, 0.0, 0.0, 0.0, 0.0],
    ):
        v = rng.normal(size=5) * [U, U, U, T, T]
        F, dF, out = smap.force_and_rate(q, v)
        F0, K, out0 = smap.evaluate(q)
        assert out == out0
        # compiled kernel against the Python reference: the same arithmetic, summed in another order
        # (absolute floor: round-off of the map's force scale, e.g. at q = 0 where the force is ~0)
        scale = np.abs(smap.values).max()
        np.testing.assert_allclose(F, F0, rtol=1e-12, atol=1e-12 * scale)
        np.testing.assert_allclose(dF, -(K @ v), rtol=1e-11, atol=1e-11 * max(np.abs(K @ v).max(), scale))


def test_force_and_flag_is_elastic_force_minus_beta_k_v(smap):
    beta = 2e-5
    law = BearingForceLaw(smap, beta=beta)
    q = np.array([0.3 * U, -0.2 * U, 0.1 * U, 0.2 * T, -0.1 * T, 0.0])
    v = np.array([1e-3, 2e-3, -1e-3, 1e-2, 3e-2, 50.0])  # spin rate (entry 5) carries no load
    F, out = law.force_and_flag(q, v)
    h = np.array([1e-10, 1e-10, 1e-10, 1e-8, 1e-8])
    K = np.array(
        [
            -(smap.evaluate(q[:5] + hi * e)[0] - smap.evaluate(q[:5] - hi * e)[0]) / (2 * hi)
            for hi, e in zip(h, np.eye(5))
        ]
    ).T
    ref = smap.evaluate(q[:5])[0] - beta * K @ v[:5]
    assert not out and F[5] == 0.0
    # finite-difference K: relative error ~1e-6 (as in test_bearings_map); the damping part is small
    np.testing.assert_allclose(F[:5], ref, rtol=0, atol=1e-6 * np.abs(ref).max())
    np.testing.assert_allclose(law.force(q, v), F, rtol=0, atol=0)


def test_kernel_reads_no_coefficient_past_the_array_at_the_upper_edge(smap):
    """A point clamped onto the box's upper edge uses the last interval's four coefficients, n - 2 .. n + 1 of
    n + 2. The coefficients are passed as a view whose memory is followed by NaN: a kernel that reads one past
    the array (the clamp at shape - 2 did) returns NaN here instead of the Python reference's force."""
    from mbs_gearbox.bearings import map_kernel

    big = np.full((smap.coef.shape[0] + 1,) + smap.coef.shape[1:], np.nan)
    big[:-1] = smap.coef
    coef = big[:-1]
    assert coef.flags.c_contiguous and np.isfinite(coef).all()
    for q in (
        [1.4 * U, 0.0, 0.0, 0.0, 0.0],
        [0.0, 1.4 * U, 1.4 * U, 1.4 * T, 1.4 * T],
        [2 * U, 2 * U, 2 * U, 2 * T, 2 * T],
    ):
        q = np.asarray(q, float)
        out = np.empty(10)
        assert map_kernel.force_and_rate(coef, smap.box, q, np.zeros(5), out)
        F0, _, _ = smap.evaluate(q)
        np.testing.assert_allclose(out[:5], F0, rtol=1e-12, atol=1e-12 * np.abs(smap.values).max())
