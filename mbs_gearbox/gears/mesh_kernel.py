"""Compiled (numba) mesh normal force from an STE table, for the time-domain element, one-point or sliced.

The one-point law (:func:`normal_force`) is that of :func:`mbs_gearbox.gears.line_of_action_force` for one
mesh and one state: periodic linear interpolation of the STE rows over the mesh position, inversion by linear
interpolation over load (secant from zero below the first load, last tangent above the last), damping
``c = 2 zeta sqrt(k m_eq)`` with the secant stiffness, no tensile flank force, back flank = the table mirrored
in position, gap ``backlash``. ``tests/test_assembly_build.py`` checks it against the vectorised function.

The sliced law (:func:`sliced_force`) splits the face width into N slices at ``z_g`` from the face centre.
Slice g is compressed by ``delta_g = delta + z_g tau`` (``tau`` the relative tilt of the gears about the normal
of the plane of action) and carries ``F_g(p, delta_g)``: its column ``S[g]`` of the table, the force that slice
carries when the aligned mesh carries ``loads[k]`` at the approach ``rows[., k]``, interpolated linearly in the
approach on that same grid. The slices of an aligned mesh therefore add up to the one-point law exactly (same
bracket, same weight), and each slice loses contact on its own (``delta_g`` below the mesh's no-load
approach). The damping ``2 zeta sqrt(k m_eq)`` takes the mesh stiffness ``k = F_el / d_eff`` (elastic force
over the force-weighted compression ``d_eff = sum F_g delta_g / F_el``) and is shared by the slices' elastic
forces, ``c_g = c F_g / F_el``: for an aligned mesh that is the one-point law, and it stays continuous where a
slice comes into contact. As in the one-point law, only the flank's total force is kept from pulling. The
back flank is the table mirrored in position and across the face. The law returns the normal force
``F = sum F_g`` and the tilting moment ``M = sum z_g F_g``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def elastic_force(grid: np.ndarray, rows: np.ndarray, loads: np.ndarray, p: float, d: float) -> float:
    """Elastic flank force [N] at mesh position ``p`` (cycles, any real) and compression ``d`` [m].

    ``grid`` (P + 1,) positions in [0, 1] closed periodically, ``rows`` (P + 1, L) STE per load,
    ``loads`` (L,) ascending, starting at 0.
    """
    p = p % 1.0
    n = grid.shape[0]
    i = np.searchsorted(grid, p, side="right") - 1
    i = min(max(i, 0), n - 2)
    w = (p - grid[i]) / (grid[i + 1] - grid[i])
    L = loads.shape[0]
    r0 = (1.0 - w) * rows[i, 0] + w * rows[i + 1, 0]
    if d <= r0:
        return 0.0
    k = -1
    for j in range(L):
        if (1.0 - w) * rows[i, j] + w * rows[i + 1, j] <= d:
            k += 1
    k = min(max(k, 0), L - 2)
    a = (1.0 - w) * rows[i, k] + w * rows[i + 1, k]
    b = (1.0 - w) * rows[i, k + 1] + w * rows[i + 1, k + 1]
    F = loads[k] + (d - a) * (loads[k + 1] - loads[k]) / (b - a)
    return F if F > 0.0 else 0.0


@njit(cache=True)
def _flank(grid, rows, loads, m_eq, zeta, p, d, d_t) -> float:
    F = elastic_force(grid, rows, loads, p, d)
    if F <= 0.0:
        return 0.0
    k = F / d if d > 0 else 0.0
    F = F + 2.0 * zeta * math.sqrt(k * m_eq) * d_t
    return F if F > 0.0 else 0.0


@njit(cache=True)
def normal_force(
    grid: np.ndarray,
    rows: np.ndarray,
    loads: np.ndarray,
    m_eq: float,
    zeta: float,
    backlash: float,
    p: float,
    delta: float,
    delta_t: float,
) -> float:
    """Normal force [N] (> 0 on the drive flank, < 0 on the back flank) at position ``p`` [cycles],
    compression ``delta`` [m] and its rate ``delta_t`` [m/s]."""
    return _flank(grid, rows, loads, m_eq, zeta, p, delta, delta_t) - _flank(
        grid, rows, loads, m_eq, zeta, -p, -delta - backlash, -delta_t
    )


@njit(cache=True)
def _sliced_flank(
    grid: np.ndarray,
    rows: np.ndarray,
    loads: np.ndarray,
    S: np.ndarray,
    z: np.ndarray,
    m_eq: float,
    zeta: float,
    p: float,
    d0: float,
    tau: float,
    d0_t: float,
    tau_t: float,
    out: np.ndarray,
    sign: float,
) -> tuple[float, float]:
    """One flank of the sliced law: ``(sum F_g, sum z_g F_g)``; adds ``sign F_g`` to ``out`` (slice g, or slice
    N-1-g when ``sign`` < 0: the back flank's slices lie mirrored across the face)."""
    p = p % 1.0
    n = grid.shape[0]
    i = np.searchsorted(grid, p, side="right") - 1
    i = min(max(i, 0), n - 2)
    w = (p - grid[i]) / (grid[i + 1] - grid[i])
    L, N = loads.shape[0], z.shape[0]
    a = np.empty(L + N)  # the approach grid at p, then the slices' elastic forces
    for k in range(L):
        a[k] = (1.0 - w) * rows[i, k] + w * rows[i + 1, k]
    F_el, W = 0.0, 0.0
    for g in range(N):
        d = d0 + z[g] * tau
        f = 0.0
        if d > a[0]:
            k = 0
            while k < L - 2 and a[k + 1] <= d:
                k += 1
            s0 = (1.0 - w) * S[g, i, k] + w * S[g, i + 1, k]
            s1 = (1.0 - w) * S[g, i, k + 1] + w * S[g, i + 1, k + 1]
            f = s0 + (d - a[k]) * (s1 - s0) / (a[k + 1] - a[k])
            if f < 0.0:
                f = 0.0
            if d > 0.0:
                W += f * d
        a[L + g] = f
        F_el += f
    if F_el <= 0.0:
        return 0.0, 0.0
    # The mesh stiffness k = F_el / d_eff with the force-weighted compression d_eff = W / F_el, and the damping
    # 2 zeta sqrt(k m_eq) shared by force, c F_g with c = 2 zeta sqrt(m_eq / W): both are the one-point law's
    # for an aligned mesh, and both stay continuous when a slice comes into contact (the sum of the slices'
    # secant stiffnesses jumps there, and with it a damping force: Newton then cycled on the tracked-vehicle
    # seed at 2e-5 s steps).
    c = 2.0 * zeta * math.sqrt(m_eq / W) if W > 0.0 else 0.0
    F = 0.0
    for g in range(N):
        f = a[L + g]
        if f > 0.0:
            f += c * f * (d0_t + z[g] * tau_t)
            a[L + g] = f
            F += f
    # Only the flank's total is kept from pulling, as in the one-point law (a slice's damping may pull
    # while the flank pushes): a clip per slice is a kink at every separating end slice.
    if F <= 0.0:
        return 0.0, 0.0
    M = 0.0
    for g in range(N):
        f = a[L + g]
        if f != 0.0:
            M += z[g] * f
            out[g if sign > 0 else N - 1 - g] += sign * f
    return F, M


@njit(cache=True)
def sliced_force(
    grid: np.ndarray,
    rows: np.ndarray,
    loads: np.ndarray,
    S: np.ndarray,
    z: np.ndarray,
    m_eq: float,
    zeta: float,
    backlash: float,
    p: float,
    delta: float,
    tau: float,
    delta_t: float,
    tau_t: float,
    out: np.ndarray,
) -> tuple[float, float]:
    """Normal force [N] and tilting moment [N m] of the sliced law (module docstring) at position ``p``
    [cycles], compression ``delta`` [m] of the face centre, relative tilt ``tau`` [rad] and their rates;
    ``out`` (N,) += the net force of each slice [N] (drive flank positive).

    ``grid`` (P + 1,), ``rows`` (P + 1, L) and ``loads`` (L,) as in :func:`elastic_force`; ``S`` (N, P + 1, L)
    the slice forces on that grid [N], ``z`` (N,) the slice centres [m], ascending and symmetric about 0.
    """
    F1, M1 = _sliced_flank(grid, rows, loads, S, z, m_eq, zeta, p, delta, tau, delta_t, tau_t, out, 1.0)
    F2, M2 = _sliced_flank(grid, rows, loads, S, z, m_eq, zeta, -p, -delta - backlash, tau, -delta_t, tau_t, out, -1.0)
    return F1 - F2, M1 + M2


# entries of a mesh law's parameter vector (:class:`mbs_gearbox.mbs.mesh_law.MeshLaw`)
M_EQ, ZETA, BACKLASH, POSITION, TE_RATE, RATIO, OMEGA0, ALPHA, HOLD = range(9)
N_PAR = 9


@njit(cache=True)
def shaft_speed(par: np.ndarray, ratio: float, t: float) -> float:
    """Speed [rad/s] of a shaft turning ``ratio`` times the input along the drive profile of ``par``."""
    return ratio * (par[OMEGA0] + par[ALPHA] * max(t - par[HOLD], 0.0))


@njit(cache=True)
def mesh_force(
    grid: np.ndarray,
    rows: np.ndarray,
    loads: np.ndarray,
    S: np.ndarray,
    z: np.ndarray,
    par: np.ndarray,
    series: np.ndarray,
    ecc: np.ndarray,
    t: float,
    delta: float,
    tau: float,
    delta_t: float,
    tau_t: float,
    theta1: float,
    out: np.ndarray,
) -> tuple[float, float]:
    """Normal force [N] and tilting moment [N m] of a mesh at time ``t``, compression ``delta`` [m], relative
    tilt ``tau`` [rad], their rates and driving-gear spin angle ``theta1`` [rad]: :func:`sliced_force` at the
    mesh position ``frac(par[POSITION] theta1)`` with the kinematic transmission error subtracted from the
    compression; ``out`` (N,) += the slice forces.

    The kinematic error is the Fourier series ``Σ C_j cos(2π j p) + S_j sin(2π j p)`` over the mesh
    position (``series`` (n, 2) rows ``C_j, S_j``, j = 1..n; its rate uses the mesh frequency of the drive
    profile) plus each eccentric gear's ``e sin(k theta1 + phase)`` (``ecc`` (m, 4) rows amplitude,
    phase, angle ratio k to the driving gear, speed ratio to the input).
    """
    p = (par[POSITION] * theta1) % 1.0
    n = series.shape[0]
    if n > 0:
        p_t = par[TE_RATE] * abs(shaft_speed(par, par[RATIO], t))
        for j in range(n):
            k = 2.0 * math.pi * (j + 1)
            s, c = math.sin(k * p), math.cos(k * p)
            delta -= series[j, 0] * c + series[j, 1] * s
            delta_t -= k * (series[j, 1] * c - series[j, 0] * s) * p_t
    for i in range(ecc.shape[0]):
        a = ecc[i, 2] * theta1 + ecc[i, 1]
        delta -= ecc[i, 0] * math.sin(a)
        delta_t -= ecc[i, 0] * math.cos(a) * shaft_speed(par, ecc[i, 3], t)
    return sliced_force(
        grid, rows, loads, S, z, par[M_EQ], par[ZETA], par[BACKLASH], p, delta, tau, delta_t, tau_t, out
    )


@njit(cache=True)
def mesh_forces(
    grid: np.ndarray,
    rows: np.ndarray,
    loads: np.ndarray,
    S: np.ndarray,
    z: np.ndarray,
    par: np.ndarray,
    series: np.ndarray,
    ecc: np.ndarray,
    t: np.ndarray,
    delta: np.ndarray,
    tau: np.ndarray,
    delta_t: np.ndarray,
    tau_t: np.ndarray,
    theta1: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`mesh_force` at many states (recorded samples): forces (n,), moments (n,), slice forces (n, N)."""
    F, M = np.empty(t.shape[0]), np.empty(t.shape[0])
    out = np.zeros((t.shape[0], z.shape[0]))
    for k in range(t.shape[0]):
        F[k], M[k] = mesh_force(
            grid, rows, loads, S, z, par, series, ecc, t[k], delta[k], tau[k], delta_t[k], tau_t[k], theta1[k], out[k]
        )
    return F, M, out
