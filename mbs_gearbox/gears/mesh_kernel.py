"""Compiled (numba) scalar mesh normal force from an STE table, for the time-domain element.

The law of :func:`mbs_gearbox.gears.line_of_action_force` for one mesh and one state: periodic linear
interpolation of the STE rows over the mesh position, inversion by linear interpolation over load
(secant from zero below the first load, last tangent above the last), damping ``c = 2 zeta sqrt(k m_eq)``
with the secant stiffness, no tensile flank force, back flank = the table mirrored in position, gap
``backlash``. ``tests/test_assembly_build.py`` checks it against the vectorised function.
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
    par: np.ndarray,
    series: np.ndarray,
    ecc: np.ndarray,
    t: float,
    delta: float,
    delta_t: float,
    theta1: float,
) -> float:
    """Normal force [N] of a mesh at time ``t``, compression ``delta`` [m], its rate [m/s] and driving-gear
    spin angle ``theta1`` [rad]: :func:`normal_force` at the mesh position ``frac(par[POSITION] theta1)``
    with the kinematic transmission error subtracted from the compression.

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
    return normal_force(grid, rows, loads, par[M_EQ], par[ZETA], par[BACKLASH], p, delta, delta_t)


@njit(cache=True)
def mesh_forces(
    grid: np.ndarray,
    rows: np.ndarray,
    loads: np.ndarray,
    par: np.ndarray,
    series: np.ndarray,
    ecc: np.ndarray,
    t: np.ndarray,
    delta: np.ndarray,
    delta_t: np.ndarray,
    theta1: np.ndarray,
) -> np.ndarray:
    """:func:`mesh_force` at many states (recorded samples)."""
    out = np.empty(t.shape[0])
    for k in range(t.shape[0]):
        out[k] = mesh_force(grid, rows, loads, par, series, ecc, t[k], delta[k], delta_t[k], theta1[k])
    return out
