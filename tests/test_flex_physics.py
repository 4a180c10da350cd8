"""Solid FE meshes of the flex package against closed-form and published natural frequencies.

References
- Blevins, R. D., Formulas for Natural Frequency and Mode Shape, Van Nostrand Reinhold 1979,
  Table 8-1: Euler-Bernoulli beam, beta_n L = 4.730, 7.853, 10.996 (free-free) and
  1.875, 4.694, 7.855 (clamped-free); f = (beta_n L)^2 / (2 pi L^2) sqrt(E I / (rho A)).
- Leissa, A. W., Vibration of Plates, NASA SP-160, 1969, Table 4.43 (cantilever square plate,
  C-F-F-F, nu = 0.3): lambda = omega a^2 sqrt(rho h / D) = 3.4917, 8.5246, 21.429.
"""

import numpy as np
import pytest
from scipy.sparse.linalg import eigsh

from mbs_gearbox.flex.geometry import Material
from mbs_gearbox.flex.mesh import fe_model_from_occ

STEEL = Material(2.1e11, 0.3, 7850.0)


def _box(p0, p1, clamp_min_x=True):
    import netgen.occ as occ

    box = occ.Box(occ.Pnt(*p0), occ.Pnt(*p1))
    box.faces.name = "outer"
    box.faces.Min(occ.X).name = "clamp"
    return box


def _clamped_frequencies(model, n):
    """Natural frequencies (Hz) with every node of the 'clamp' face fixed."""
    k = model.fem.GetStiffnessMatrix()
    m = model.fem.GetMassMatrix()
    fixed = (3 * model.node_sets["clamp"][:, None] + np.arange(3)).ravel()
    free = np.setdiff1d(np.arange(k.shape[0]), fixed)
    w2 = eigsh(k[free][:, free].tocsc(), k=n, M=m[free][:, free].tocsc(), sigma=0, which="LM")[0]
    return np.sort(np.sqrt(w2)) / (2 * np.pi)


@pytest.fixture(scope="module")
def bar():
    # slenderness L/h = 60: Timoshenko (shear + rotary inertia) lowers mode 3 by ~0.6 %
    # (1/2 (beta r)^2 (1 + E/(kappa G)), Blevins 1979 Table 8-9 discussion), inside the 2 % budget
    length, h = 0.6, 0.01
    model = fe_model_from_occ(
        _box((0, 0, 0), (length, h, h)), STEEL, max_element_size=h, interface_names=["clamp"], mesh_order=2
    )
    f0 = np.sqrt(STEEL.youngs_modulus * h**2 / (12 * STEEL.density)) / (2 * np.pi * length**2)
    return model, f0


def test_bar_free_free_bending_vs_euler_bernoulli(bar):
    model, f0 = bar
    k = model.fem.GetStiffnessMatrix()
    m = model.fem.GetMassMatrix()
    # a fixed start vector: with ARPACK's random one this failed once in a full suite run (not reproduced)
    w2 = np.sort(eigsh(k.tocsc(), k=12, M=m.tocsc(), sigma=-1.0, which="LM", v0=np.ones(k.shape[0]))[0])
    hz = np.sqrt(np.abs(w2[6:])) / (2 * np.pi)  # drop the 6 rigid-body modes
    # square section: bending in y and z coincide -> modes come in pairs (torsion is > 2 kHz)
    pairs = hz[:6].reshape(3, 2)
    # the unstructured mesh splits each pair slightly (0.15 % seen)
    assert np.allclose(pairs[:, 0], pairs[:, 1], rtol=5e-3)
    ref = f0 * np.array([4.730, 7.853, 10.996]) ** 2
    np.testing.assert_allclose(pairs.mean(axis=1), ref, rtol=0.02)


def test_bar_cantilever_bending_vs_euler_bernoulli(bar):
    model, f0 = bar
    hz = _clamped_frequencies(model, 8)
    bending = np.sort(hz)[[0, 2, 4]]  # pairs of y/z bending; torsion and axial are higher
    ref = f0 * np.array([1.875, 4.694, 7.855]) ** 2
    # the fully clamped face also blocks the Poisson contraction: slight stiffening, within 2 %
    np.testing.assert_allclose(bending, ref, rtol=0.02)


@pytest.mark.slow
def test_cantilever_square_plate_vs_leissa():
    a, h = 0.2, 0.004  # a/h = 50: transverse shear changes the first modes by < 0.5 %
    model = fe_model_from_occ(
        _box((0, 0, 0), (a, a, h)), STEEL, max_element_size=0.02, interface_names=["clamp"], mesh_order=2
    )
    hz = _clamped_frequencies(model, 3)
    d = STEEL.youngs_modulus * h**3 / (12 * (1 - STEEL.poissons_ratio**2))
    ref = np.array([3.4917, 8.5246, 21.429]) / (2 * np.pi * a**2) * np.sqrt(d / (STEEL.density * h))
    # 3 % budget: the clamped solid face also fixes the in-plane (Poisson) strain at the root,
    # and a single quadratic element layer is slightly stiff in twisting (mode 2)
    np.testing.assert_allclose(hz, ref, rtol=0.03)
