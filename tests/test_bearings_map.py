"""Stiffness maps: smoothness, symmetry, accuracy vs the direct model, convergence, I/O."""

import numpy as np
import pytest

from mbs_gearbox.bearings import (
    RollingBearing,
    StiffnessMap,
    b71907_e_pair,
    load_csv,
    load_npz,
    pass_frequencies,
    save_csv,
    save_npz,
)

G = b71907_e_pair()
U = 2.5e-3 * G.D  # default map half-range in u_r and u_z
T = U / (0.5 * G.d_m)  # default tilt half-range


@pytest.fixture(scope="module")
def smap():
    return StiffnessMap.from_bearing(G)


def _cage_avg(b, q, n_cage=4):
    out = [b.forces_and_stiffness(q, psi) for psi in 2 * np.pi / G.Z * np.arange(n_cage) / n_cage]
    return sum(o[0] for o in out) / n_cage, sum(o[1] for o in out) / n_cage


def test_value_and_derivative_continuous_across_cells(smap):
    h = (smap.upper - smap.lower) / (np.array(smap.values.shape[:4]) - 1)
    base = np.array([3.2e-6, 1.1e-6, 0.7e-4, -1.3e-4])
    for ax in range(4):
        p = base.copy()
        p[ax] = smap.lower[ax] + 7 * h[ax]  # a cell boundary
        lo, hi = p.copy(), p.copy()
        lo[ax] -= 1e-9 * h[ax]
        hi[ax] += 1e-9 * h[ax]
        f0, g0 = smap._spline(list(lo))
        f1, g1 = smap._spline(list(hi))
        # C2 spline: across the knot the jump is O(1e-9 h * second derivative)
        assert np.allclose(f0, f1, rtol=0, atol=1e-7 * np.abs(f0).max())
        assert np.allclose(g0, g1, rtol=0, atol=1e-6 * np.abs(g0).max())


def test_stiffness_is_derivative_of_map_force(smap):
    q = np.array([4e-6, -3e-6, 2e-6, 1e-4, 2e-4])
    _, K, _ = smap.evaluate(q)
    h = np.array([1e-10, 1e-10, 1e-10, 1e-8, 1e-8])
    Kfd = np.array(
        [-(smap.evaluate(q + hi * e)[0] - smap.evaluate(q - hi * e)[0]) / (2 * hi) for hi, e in zip(h, np.eye(5))]
    ).T
    assert np.allclose(K, Kfd, rtol=1e-5, atol=1e-5 * np.abs(K).max())


def test_axisymmetry_and_mirror(smap):
    q = np.array([5e-6, 0.0, 1e-6, 1e-4, -0.5e-4])
    F = smap.evaluate(q)[0]
    for beta in (0.3, 2.0):
        c, s = np.cos(beta), np.sin(beta)
        R = np.array([[c, -s, 0, 0, 0], [s, c, 0, 0, 0], [0, 0, 1, 0, 0], [0, 0, 0, c, -s], [0, 0, 0, s, c]])
        assert np.allclose(smap.evaluate(R @ q)[0], R @ F, atol=1e-9 * np.abs(F).max())
    Fp = smap.evaluate([6e-6, 0, 0, 0, 0])[0]
    Fn = smap.evaluate([-6e-6, 0, 0, 0, 0])[0]
    assert Fp[0] == pytest.approx(-Fn[0], rel=1e-12)


def test_map_matches_direct_model_off_grid(smap):
    b = RollingBearing(G)
    rng = np.random.default_rng(11)
    Q = rng.uniform(-1, 1, (40, 5)) * [0.7 * U, 0.7 * U, 0.9 * U, 0.7 * T, 0.7 * T]
    ref = [_cage_avg(b, q) for q in Q]
    Fs = max(np.abs(r[0]).max() for r in ref)
    errF = max(np.abs(smap.evaluate(q)[0] - r[0]).max() for q, r in zip(Q, ref)) / Fs
    # measured 0.2 % on the default grid (25, 17, 9, 9); the contact-loss kinks of the
    # preloaded rows (Q ~ delta^1.5 -> second derivative unbounded) limit the accuracy
    assert errF < 5e-3
    for q, (Fr, Kr) in zip(Q, ref):
        K = smap.evaluate(q)[1]
        d = np.sqrt(np.outer(np.abs(np.diag(Kr)), np.abs(np.diag(Kr))))
        # stiffness: derivative of the interpolant, measured <= 9 % (tangential term near
        # the axis), typically 2 %
        assert np.all(np.abs(K - Kr) <= 0.12 * d)


def test_map_error_converges_with_grid_refinement():
    # one cage position and points in the map plane (dy = 0) isolate interpolation error
    b = RollingBearing(G)
    rng = np.random.default_rng(2)
    u, t = 6e-6, 3e-4
    P = rng.uniform(-0.9, 0.9, (30, 4)) * [u, u, t, t]
    P[:, 0] = np.abs(P[:, 0])
    q = np.stack([P[:, 0], 0 * P[:, 0], P[:, 1], P[:, 2], P[:, 3]], -1)
    ref = b.forces(q, 0.0)
    errs = []
    for n in ((9, 5, 5, 5), (17, 9, 9, 9), (33, 17, 17, 17)):
        m = StiffnessMap.from_bearing(G, n=n, u_max=u, uz_range=(-u, u), t_max=t, n_cage=1)
        F = np.array([m.evaluate(qi)[0] for qi in q])
        errs.append(np.abs(F - ref).max() / np.abs(ref).max())
    # halving h must cut the error clearly; O(h^4) for smooth data, ~O(h^2.5) with the
    # contact-loss kinks; require a factor 3 per halving and a small final error
    assert errs[1] < errs[0] / 3 and errs[2] < errs[1] / 3
    assert errs[2] < 1e-3


def test_outside_grid_linear_extrapolation_and_flag(smap):
    edge = np.array([U, 0, 0, 0, 0])
    F_e, K_e, out_e = smap.evaluate(edge)
    F_o, K_o, out_o = smap.evaluate(edge + [2e-6, 0, 0, 0, 0])
    assert not out_e and out_o
    assert np.allclose(F_o, F_e - K_e @ [2e-6, 0, 0, 0, 0], rtol=1e-9, atol=1e-9)
    # boundary tangent stiffness is kept; only the tangential column (dy) follows the
    # extrapolated field through the polar chain rule (-F_x'/u_r)
    cols = [0, 2, 3, 4]
    assert np.allclose(K_o[:, cols], K_e[:, cols], rtol=1e-9, atol=1e-6)
    assert K_o[1, 1] == pytest.approx(-F_o[0] / (U + 2e-6), rel=1e-3)


def test_batch_evaluator_equals_scalar(smap):
    rng = np.random.default_rng(4)
    q = rng.uniform(-1.2, 1.2, (25, 5)) * [U, U, U, T, T]
    q[0] = 0.0
    F, K, out = smap.evaluate_batch(q)
    for i in range(len(q)):
        f, k, o = smap.evaluate(q[i])
        assert np.allclose(F[i], f, rtol=1e-10, atol=1e-8)
        assert np.allclose(K[i], k, rtol=1e-9, atol=1e-3)
        assert out[i] == o


def test_pass_frequencies_cwru_6205():
    # Case Western Reserve University Bearing Data Center, drive-end bearing SKF 6205-2RS:
    # Z = 9, ball 0.3126 in, pitch 1.537 in; defect frequencies as multiples of shaft speed:
    # inner 5.4152, outer 3.5848, cage 0.39828, rolling element 4.7135 (= 2 x BSF).
    f = pass_frequencies(9, 0.3126, 1.537, 0.0, 1.0)
    assert f["BPFI"] == pytest.approx(5.4152, abs=1e-4)  # 5 significant digits published
    assert f["BPFO"] == pytest.approx(3.5848, abs=1e-4)
    assert f["FTF"] == pytest.approx(0.39828, abs=5e-5)
    assert 2 * f["BSF"] == pytest.approx(4.7135, abs=1e-4)


def test_npz_and_csv_round_trip(tmp_path):
    m = StiffnessMap.from_bearing(G, n=(7, 5, 5, 5), n_cage=1)
    save_npz(m, tmp_path / "m.npz")
    m2 = load_npz(tmp_path / "m.npz")
    assert np.array_equal(m2.values, m.values) and m2.provenance == m.provenance
    save_csv(m, tmp_path / "m.csv")
    m3 = load_csv(tmp_path / "m.csv")
    assert np.allclose(m3.values, m.values, rtol=1e-11, atol=1e-9)  # 13 digits in CSV
    assert np.allclose(m3.lower, m.lower, rtol=1e-11) and m3.provenance["n_cage"] == 1
    q = [1e-6, 2e-6, 1e-6, 1e-4, 0]
    assert np.allclose(m3.evaluate(q)[0], m.evaluate(q)[0], rtol=1e-9)


def _write_table(path, header, rows):
    with open(path, "w") as fh:
        fh.write('# mbs_gearbox bearing map v1\n# provenance: {"source": "vendor export"}\n')
        fh.write(header + "\n")
        for r in rows:
            fh.write(",".join(f"{v:.12e}" for v in r) + "\n")


def test_csv_import_half_map_with_units(tmp_path):
    # a vendor-style half map (u_r >= 0) in mm, mrad, kN and N mm
    m = StiffnessMap.from_bearing(G, n=(9, 5, 5, 5), n_cage=1)
    ax = m.axes
    grids = np.meshgrid(ax[0][4:], ax[1], ax[2], ax[3], indexing="ij")
    vals = m.values[4:].reshape(-1, 5)
    coords = np.stack([g.ravel() for g in grids], -1)
    rows = np.hstack([coords[:, :2] * 1e3, coords[:, 2:] * 1e3, vals[:, :3] * 1e-3, vals[:, 3:] * 1e3])
    header = "u_r [mm],u_z [mm],t1 [mrad],t2 [mrad],Fx [kN],Fy [kN],Fz [kN],Mx [N mm],My [N mm]"
    _write_table(tmp_path / "v.csv", header, rows)
    mi = load_csv(tmp_path / "v.csv")
    # the mirrored half reproduces the model's own negative-u_r half (axisymmetry)
    assert np.allclose(mi.values, m.values, rtol=1e-9, atol=1e-6 * np.abs(m.values).max())
    assert mi.provenance["source"] == "vendor export"


def test_csv_validation_names_file_and_column(tmp_path):
    p = tmp_path / "bad.csv"
    good = "u_r [m],u_z [m],t1 [rad],t2 [rad],Fx [N],Fy [N],Fz [N],Mx [N m],My [N m]"
    _write_table(p, good.replace("Fz [N]", "Fz [lbf]"), [[0] * 9])
    with pytest.raises(ValueError, match=r"bad\.csv.*'Fz'.*units \['N', 'kN'\]") as err:
        load_csv(p)
    assert "lbf" not in str(err.value)  # the message says what is allowed, never what the file holds
    _write_table(p, good.replace("t1", "tilt"), [[0] * 9])
    with pytest.raises(ValueError, match=r"bad\.csv.*column 3"):
        load_csv(p)
    rows = [
        [a, b, c, d, 0, 0, 0, 0, 0] for a in range(4) for b in range(4) for c in (-1, 0, 1, 2) for d in (-1, 0, 1, 3)
    ]
    _write_table(p, good, rows)
    with pytest.raises(ValueError, match=r"bad\.csv.*'t2'.*uniformly"):
        load_csv(p)
    _write_table(p, good, rows[:-1])
    with pytest.raises(ValueError, match=r"bad\.csv"):
        load_csv(p)
