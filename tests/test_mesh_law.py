"""The time-domain mesh law (table + kinematic transmission error + eccentricity) against its formula.

Reference: the vectorised table law :func:`gears.line_of_action_force` at the mesh position
``frac(sign z1 theta / 2 pi)``, with the compression reduced by the kinematic error written out here in
NumPy: the Fourier series over the mesh position ``Σ C_j cos(2 pi j p) + S_j sin(2 pi j p)`` (its rate
at the mesh frequency of the prescribed speed) plus each eccentric gear's ``e sin(k theta + phase)``
(rate ``e cos(.) ratio omega(t)``).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox import gears
from mbs_gearbox.mbs.drive import SpeedProfile
from mbs_gearbox.mbs.mesh_law import MeshLaw
from mbs_gearbox.model import load
from mbs_gearbox.parts import derive

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("slices", [1, 11])
def test_mesh_law_with_transmission_error_and_eccentricities_follows_the_formula(slices):
    """Also the sliced law of an aligned mesh (11 slices, no tilt): the slices add up to the one-point law (the
    issue's 1e-6; here to round-off). Catches a slice table that does not add up to the load, slices interpolated
    on another approach grid than the table's, or damping not shared in proportion to the slice stiffness."""
    tab = derive(load(ROOT / "models" / "quickstart.toml")).pairs[0].table
    z1, sign, ratio1 = 23, -1, 1.0
    profile = SpeedProfile(omega0=300.0, alpha=2000.0, hold=0.01)
    C = np.array([1.5e-6, -0.4e-6, 0.2e-6])
    S = np.array([2.0e-6, 0.7e-6, 0.0])
    ecc = np.array([[8e-6, 0.3, 1.0, 1.0], [5e-6, -1.1, -23 / 41, -23 / 41]])
    m_eq, zeta, backlash = 0.36, 0.05, 60e-6
    law = MeshLaw(
        tab,
        m_eq,
        zeta,
        backlash,
        z1=z1,
        sign=sign,
        profile=profile,
        ratio1=ratio1,
        series=np.column_stack((C, S)),
        eccentricities=ecc,
        slices=slices,
    )
    rng = np.random.default_rng(3)
    n = 2000
    t = rng.uniform(0.0, 0.05, n)
    theta = rng.uniform(-40.0, 40.0, n)
    d = rng.uniform(-8e-5, 3e-5, n)
    dt = rng.normal(0.0, 2e-3, n)

    p = np.mod(sign * z1 * theta / (2 * math.pi), 1.0)
    omega = profile.omega0 + profile.alpha * np.maximum(t - profile.hold, 0.0)
    j = np.arange(1, len(C) + 1)
    arg = 2 * math.pi * np.outer(p, j)
    te = np.cos(arg) @ C + np.sin(arg) @ S
    te_t = (
        ((2 * math.pi * j) * (np.cos(arg) * S - np.sin(arg) * C)).sum(axis=1)
        * z1
        * np.abs(ratio1 * omega)
        / (2 * math.pi)
    )
    for a, phase, k, r in ecc:
        te += a * np.sin(k * theta + phase)
        te_t += a * np.cos(k * theta + phase) * r * omega
    ref = gears.line_of_action_force(tab, p, d - te, dt - te_t, m_eq, zeta, backlash)
    mine = np.array([law(ti, di, 0.0, dti, 0.0, th)[0] for ti, di, dti, th in zip(t, d, dt, theta)])
    assert (ref > 0).sum() > 100 and (ref < 0).sum() > 100 and (ref == 0).sum() > 100
    np.testing.assert_allclose(mine, ref, rtol=1e-10, atol=1e-6)


def test_mesh_law_without_excitation_is_the_table_law():
    tab = derive(load(ROOT / "models" / "quickstart.toml")).pairs[0].table
    law = MeshLaw(tab, 0.36, 0.05, 60e-6, z1=23, sign=1, profile=SpeedProfile(300.0), ratio1=1.0)
    assert law.series.shape == (0, 2) and law.ecc.shape == (0, 4)
    theta, d = 0.37, 2e-5
    p = np.mod(23 * theta / (2 * math.pi), 1.0)
    ref = gears.line_of_action_force(tab, np.array([p]), np.array([d]), np.array([0.0]), 0.36, 0.05, 60e-6)[0]
    assert ref > 0
    assert law(0.0, d, 0.0, 0.0, 0.0, theta)[0] == pytest.approx(ref, rel=1e-12)
