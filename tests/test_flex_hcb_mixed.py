"""Hurty-Craig-Bampton reduction with the coupling kind (RBE2 / RBE3) chosen per interface.

References
- Craig, R. R. & Bampton, M. C. C., Coupling of substructures for dynamic analyses, AIAA J. 6(7),
  1968: the static (constraint) modes make the response to interface loads exact (static
  completeness); the fixed-interface modes are the eigenmodes of the part with its interfaces held.
- The full-model references below carry the same interface idealisation, built independently of
  the reduction code: an RBE2 face slaved to a 6-DOF master at its centre (u = t + theta x (p - c)),
  an RBE3 face loaded with the forces dual to its weighted mean motion and, when clamped, with that
  mean motion eliminated (6 DOFs per face expressed by the others).
- Courant-Fischer (Rayleigh) min-max principle: more constraints cannot lower an eigenvalue, so
  holding a whole face (RBE2) gives natural frequencies >= holding its mean motion (RBE3).
"""

from __future__ import annotations

import copy
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.linalg import eigh, null_space, qr
from scipy.sparse.linalg import eigsh, spsolve

from mbs_gearbox.flex.build import housing_interfaces
from mbs_gearbox.flex.checks import compare_frequencies, interface_motion_map, reduced_system
from mbs_gearbox.flex.geometry import Bore, HousingGeometry, Material, Mount
from mbs_gearbox.flex.hcb import compute_hcb_modes, compute_hcb_modes_sparse
from mbs_gearbox.flex.mesh import mesh_housing
from mbs_gearbox.flex.reduced_body import build_reduced_body
from mbs_gearbox.model import ModelError, from_dict

F_CUTOFF = 12000.0
# bores first (bore_a carries the floating frame), kinds alternate so that each kind is loaded,
# clamped and free somewhere
MIXED = {
    "bore_a": "RBE2",
    "bore_b": "RBE3",
    "mount_f0": "RBE2",
    "mount_f1": "RBE3",
    "mount_f2": "RBE2",
    "mount_f3": "RBE3",
}
FEET = ["mount_f0", "mount_f1", "mount_f2", "mount_f3"]


def small_housing() -> HousingGeometry:
    lx, ly, lz, t = 0.30, 0.22, 0.20, 0.008
    bores = [
        Bore(lab, (x, -(ly / 2 - t / 2), 0.03), (0, -1.0, 0), 0.055, 0.085, 0.03)
        for x, lab in ((-0.0475, "a"), (0.0475, "b"))
    ]
    feet = [
        Mount(f"f{i}", (sx * 0.12, sy * 0.08, -lz / 2 - 0.01), "foot", 0.04)
        for i, (sx, sy) in enumerate(((-1, -1), (1, -1), (-1, 1), (1, 1)))
    ]
    return HousingGeometry(
        (lx, ly, lz), t, Material(2.1e11, 0.3, 7850.0), tuple(bores), tuple(feet), max_element_size=0.03
    )


@pytest.fixture(scope="module")
def housing():
    geom = small_housing()
    return geom, mesh_housing(geom)


@pytest.fixture(scope="module")
def mixed(housing):
    geom, model = housing
    itfs = housing_interfaces(geom, kinds=MIXED)
    body, hcb = build_reduced_body(model, itfs, f_cutoff=F_CUTOFF)
    return geom, model, itfs, body, hcb


# ---- independent full-model references -----------------------------------------------------------


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def rbe3_map(positions: np.ndarray, nodes: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """(6, 3k) mean motion of a face (RBE3 definition, Exudyn's MarkerSuperElementRigid): translation
    sum w u at the weighted centroid, rotation W^-1 sum w p x u, W = -sum w [p]x [p]x."""
    w = np.asarray(weights, float) / np.sum(weights)
    p = positions[nodes] - w @ positions[nodes]
    W = -sum(wi * _skew(pi) @ _skew(pi) for wi, pi in zip(w, p))
    g = np.zeros((6, 3 * len(nodes)))
    for j, (wi, pi) in enumerate(zip(w, p)):
        g[:3, 3 * j : 3 * j + 3] = wi * np.eye(3)
        g[3:, 3 * j : 3 * j + 3] = wi * _skew(pi)
    g[3:] = np.linalg.solve(W, g[3:])
    return g


def _dofs(nodes: np.ndarray) -> np.ndarray:
    return (3 * np.asarray(nodes)[:, None] + np.arange(3)).ravel()


def full_transform(model, itfs, weights, clamped=()) -> tuple[sp.csr_matrix, dict[str, int]]:
    """u_full = P x. x = the node DOFs off RBE2 faces (less 6 per clamped RBE3 face, which follow from
    the other DOFs of the face through 'mean motion = 0'), then 6 master DOFs per unclamped RBE2 face."""
    pos = model.positions
    n = 3 * len(pos)
    slaved, dependent, rules = set(), [], []
    for itf, w in zip(itfs, weights):
        d = _dofs(model.node_sets[itf.name])
        if itf.kind == "RBE2":
            slaved.update(d.tolist())
        elif itf.name in clamped:
            g = rbe3_map(pos, model.node_sets[itf.name], w)
            piv = qr(g, pivoting=True, mode="r")[1][:6]  # 6 well-conditioned DOFs to eliminate
            rest = np.setdiff1d(np.arange(len(d)), piv)
            dependent.extend(d[piv].tolist())
            rules.append((d[piv], d[rest], -np.linalg.solve(g[:, piv], g[:, rest])))
    keep = np.setdiff1d(np.arange(n), np.array(sorted(slaved | set(dependent)), dtype=int))
    col = -np.ones(n, dtype=int)
    col[keep] = np.arange(len(keep))
    rows, cols, vals = list(keep), list(col[keep]), [1.0] * len(keep)
    for dep, rest, a in rules:
        r, c = np.nonzero(a)
        rows += dep[r].tolist()
        cols += col[rest[c]].tolist()
        vals += a[r, c].tolist()
    masters, nxt = {}, len(keep)
    for itf in itfs:
        if itf.kind != "RBE2" or itf.name in clamped:
            continue
        masters[itf.name] = nxt
        for node in model.node_sets[itf.name]:
            block = np.hstack([np.eye(3), -_skew(pos[node] - np.asarray(itf.centre))])
            for a in range(3):
                for b in range(6):
                    if block[a, b] != 0:
                        rows.append(3 * node + a)
                        cols.append(nxt + b)
                        vals.append(block[a, b])
        nxt += 6
    return sp.csr_matrix((vals, (rows, cols)), shape=(n, nxt)), masters


def reduced_interface_map(body, itf, b: np.ndarray) -> np.ndarray:
    """(6, 6+m) motion of an interface of the reduced body: rigid-face fit (RBE2) or mean motion (RBE3)."""
    if itf.kind == "RBE2":
        return interface_motion_map(body, itf.name, b)
    data = body.interfaces[itf.name]
    rows = np.vstack([b[3 * j : 3 * j + 3] for j in data.marker_nodes])
    return rbe3_map(body.positions, data.marker_nodes, data.weights) @ rows


def reduced_mounted_hz(body, itfs, clamped, n: int) -> np.ndarray:
    mass, stiff, b = reduced_system(body)
    z = null_space(np.vstack([reduced_interface_map(body, i, b) for i in itfs if i.name in clamped]))
    w2 = eigh(z.T @ stiff @ z, z.T @ mass @ z, eigvals_only=True)
    return np.sqrt(np.abs(w2[:n])) / (2 * np.pi)


def full_mounted_hz(model, itfs, weights, clamped, n: int) -> np.ndarray:
    p, _ = full_transform(model, itfs, weights, clamped)
    k = (p.T @ model.fem.GetStiffnessMatrix() @ p).tocsc()
    m = (p.T @ model.fem.GetMassMatrix() @ p).tocsc()
    return np.sort(np.sqrt(np.abs(eigsh(k, k=n, M=m, sigma=0, which="LM")[0]))) / (2 * np.pi)


def free_free_hz(model, basis: np.ndarray, n: int = 10) -> np.ndarray:
    """Elastic frequencies of the body spanned by the 6 rigid motions and an HCB basis (full mesh)."""
    pos = model.positions
    rigid = np.zeros((3 * len(pos), 6))
    for a in range(3):
        rigid[a::3, a] = 1.0
    for i, r in enumerate(pos):
        rigid[3 * i : 3 * i + 3, 3:] = -_skew(r)
    t = np.hstack([rigid, basis])
    k = t.T @ (model.fem.GetStiffnessMatrix() @ t)
    m = t.T @ (model.fem.GetMassMatrix() @ t)
    w2 = eigh(0.5 * (k + k.T), 0.5 * (m + m.T), eigvals_only=True)
    return np.sqrt(np.abs(w2[6 : 6 + n])) / (2 * np.pi)


# ---- (a) the sparse implementation reproduces Exudyn for one kind ---------------------------------


@pytest.mark.parametrize("kind", ["RBE2", "RBE3"])
def test_single_kind_reproduces_exudyn(housing, kind):
    geom, model = housing
    itfs = housing_interfaces(geom, kind)
    t0 = time.perf_counter()
    ref = compute_hcb_modes(model, itfs, n_modes=20)  # Exudyn's ComputeHurtyCraigBamptonModes
    t1 = time.perf_counter()
    own = compute_hcb_modes_sparse(model, itfs, n_modes=20)
    t2 = time.perf_counter()
    print(f"{kind}: Exudyn {t1 - t0:.2f} s, sparse {t2 - t1:.2f} s, {3 * model.n_nodes} DOFs")
    assert own.n_static == ref.n_static == 6 * (len(itfs) - 1)
    # same constrained eigenproblem, both solved to ARPACK's tolerance (~1e-12 relative)
    np.testing.assert_allclose(own.fixed_interface_hz, ref.fixed_interface_hz, rtol=1e-6)
    # the static modes are the same vectors (same construction and normalisation); 1e-6 of the
    # largest entry covers the round-off of two sparse LU factorisations
    s = slice(0, ref.n_static)
    assert np.abs(own.mode_basis[:, s] - ref.mode_basis[:, s]).max() < 1e-6 * np.abs(ref.mode_basis[:, s]).max()
    # reduced free-free frequencies: the spans agree
    np.testing.assert_allclose(free_free_hz(model, own.mode_basis), free_free_hz(model, ref.mode_basis), rtol=1e-6)


# ---- mixed kinds ------------------------------------------------------------------------------------


def test_mixed_fixed_interface_modes_vs_full_constrained_problem(mixed):
    geom, model, itfs, body, hcb = mixed
    assert {i.kind for i in itfs} == {"RBE2", "RBE3"}
    assert body.n_static == hcb.n_static == 6 * (len(itfs) - 1)
    assert hcb.fixed_interface_hz.max() <= F_CUTOFF and len(hcb.fixed_interface_hz) >= 10
    # fixed-interface modes = eigenmodes with every RBE2 face held and every RBE3 mean motion held
    # (here by elimination, not Lagrange multipliers): equal to eigensolver precision
    full = full_mounted_hz(model, itfs, hcb.weights, [i.name for i in itfs], 10)
    np.testing.assert_allclose(hcb.fixed_interface_hz[:10], full, rtol=1e-6)
    # RBE2 faces move rigidly in every mode; RBE3 faces have zero mean motion in the eigenmodes
    pos = model.positions
    for itf, nodes, w in zip(itfs, hcb.node_sets, hcb.weights):
        u = hcb.mode_basis[_dofs(nodes)]
        if itf.kind == "RBE2":
            a = np.vstack([np.hstack([np.eye(3), -_skew(pos[j] - pos[nodes].mean(0))]) for j in nodes])
            fit = a @ np.linalg.lstsq(a, u, rcond=None)[0]
            assert np.abs(u - fit).max() < 1e-9 * np.abs(hcb.mode_basis).max()
        else:
            g = rbe3_map(pos, nodes, w) @ u[:, hcb.n_static :]
            assert np.abs(g).max() < 1e-9 * np.abs(hcb.mode_basis).max()


@pytest.mark.parametrize("loaded", ["bore_b", "mount_f2"])
def test_mixed_static_interface_response(mixed, loaded):
    """(b) Unit force and unit moment at an RBE3 (bore_b) and an RBE2 (mount_f2) interface, feet
    f0 (RBE2), f1 (RBE3) clamped: the reduced body gives the full FE interface motion."""
    geom, model, itfs, body, hcb = mixed
    clamped = ["mount_f0", "mount_f1"]
    itf = next(i for i in itfs if i.name == loaded)
    p, masters = full_transform(model, itfs, hcb.weights, clamped)
    kf = (p.T @ model.fem.GetStiffnessMatrix() @ p).tocsc()
    _, stiff, b = reduced_system(body)
    z = null_space(np.vstack([reduced_interface_map(body, i, b) for i in itfs if i.name in clamped]))
    red_map = reduced_interface_map(body, itf, b)
    if itf.kind == "RBE3":
        nodes = model.node_sets[loaded]
        full_map = rbe3_map(model.positions, nodes, hcb.weights[itfs.index(itf)]) @ p[_dofs(nodes)].toarray()
    else:
        full_map = np.zeros((6, kf.shape[0]))
        full_map[:, masters[loaded] : masters[loaded] + 6] = np.eye(6)
    worst = 0.0
    for j in range(6):  # F_x, F_y, F_z (N), M_x, M_y, M_z (N m) at the interface
        load = np.eye(6)[j]
        u_full = full_map @ spsolve(kf, full_map.T @ load)  # loads dual to the measured motion
        u_red = red_map @ z @ np.linalg.solve(z.T @ stiff @ z, z.T @ red_map.T @ load)
        part = slice(0, 3) if j < 3 else slice(3, 6)
        err = np.linalg.norm(u_red[part] - u_full[part]) / np.linalg.norm(u_full[part])
        worst = max(worst, err)
    print(f"static {loaded} ({itf.kind}): worst relative error {worst:.2e}")
    # the brief's budget is 1 %; static completeness (Craig & Bampton 1968) makes it exact up to
    # round-off, measured ~1e-9, so a regression shows long before 1 %
    assert worst < 1e-6


def test_mixed_free_free_frequencies(mixed):
    """(c) Free-free: the full model with only the RBE2 faces rigid (RBE3 adds no stiffness)."""
    geom, model, itfs, body, hcb = mixed
    rbe2 = [i for i in itfs if i.kind == "RBE2"]
    cmp = compare_frequencies(model, body, rbe2, fixed=(), n_compare=8)
    print(cmp.table())
    band = cmp.full_hz < 0.4 * hcb.fixed_interface_hz.max()
    assert band.sum() >= 3
    # HCB converges from above (a Rayleigh-Ritz subspace of the full model)
    assert np.all(cmp.relative_error > -1e-6)
    # within 1 % below 0.4 x the highest kept fixed-interface mode, as for all-RBE2 bodies
    # (tests/test_flex_reduction.py)
    assert np.all(np.abs(cmp.relative_error[band]) < 0.01)
    assert np.all(cmp.mac[band][:, band].max(axis=1) > 0.95)


def test_mixed_mounted_frequencies(mixed):
    """Feet clamped through their markers (f0, f2 rigid; f1, f3 mean motion): reduced vs full model."""
    geom, model, itfs, body, hcb = mixed
    red = reduced_mounted_hz(body, itfs, FEET, 6)
    full = full_mounted_hz(model, itfs, hcb.weights, FEET, 6)
    print("mounted mixed", red, full)
    band = full < 0.4 * hcb.fixed_interface_hz.max()
    assert band.sum() >= 3
    assert np.all(red > full * (1 - 1e-6))
    assert np.all(np.abs(red[band] / full[band] - 1) < 0.01)  # as the free-free budget above


def test_mixed_exudyn_object_mounted(mixed):
    """End to end: the ObjectFFRFreducedOrder of the mixed body, its feet clamped through their
    MarkerSuperElementRigid markers (RBE2: 6 spread nodes, RBE3: all face nodes with area weights),
    has the full model's mounted frequencies."""
    import exudyn as exu
    import exudyn.itemInterface as eii

    from mbs_gearbox.flex.reduced_body import add_to_mbs

    geom, model, itfs, body, hcb = mixed
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    handle = add_to_mbs(mbs, body, modal_damping=0.0)
    ground = mbs.AddObject(eii.ObjectGround())
    for name in FEET:
        mg = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=ground, localPosition=list(body.interfaces[name].centre)))
        mbs.AddObject(eii.GenericJoint(markerNumbers=[mg, handle.markers[name]], constrainedAxes=[1] * 6))
    mbs.Assemble()
    values, _ = mbs.ComputeODE2Eigenvalues()
    hz = np.sqrt(np.abs(np.asarray(values))) / (2 * np.pi)
    hz = np.sort(hz[hz > 1.0])[:3]
    full = full_mounted_hz(model, itfs, hcb.weights, FEET, 3)
    print("exudyn object mounted", hz, full)
    np.testing.assert_allclose(hz, full, rtol=0.01)  # the budget of the reduced-vs-full tests above


def test_rbe2_clamp_stiffer_than_rbe3(housing):
    """(d) Same housing, feet clamped as RBE2 (whole face held) or RBE3 (mean motion held): the first
    mounted frequencies are ordered f_RBE2 >= f_RBE3 (min-max), in the reduced bodies and the full model."""
    geom, model = housing
    out = {}
    for kind in ("RBE2", "RBE3"):
        itfs = housing_interfaces(geom, "RBE2", kinds={f: kind for f in FEET})
        body, hcb = build_reduced_body(model, itfs, f_cutoff=F_CUTOFF)
        red = reduced_mounted_hz(body, itfs, FEET, 3)
        full = full_mounted_hz(model, itfs, hcb.weights, FEET, 3)
        np.testing.assert_allclose(red, full, rtol=0.01)  # budget of the tests above
        out[kind] = red
    print("mounted RBE2 feet", out["RBE2"], "RBE3 feet", out["RBE3"])
    assert np.all(out["RBE2"] >= out["RBE3"])
    # the feet are 40 mm faces on a thin wall: holding the whole face is measurably stiffer
    assert out["RBE2"][0] > 1.001 * out["RBE3"][0]


# ---- model file: housing.interfaces -----------------------------------------------------------------

QUICK = Path(__file__).resolve().parents[1] / "models" / "quickstart.toml"


def test_loader_per_interface_kinds():
    d = tomllib.loads(QUICK.read_text())
    bearing = next(b["name"] for b in d["bearings"] if not b.get("outer_shaft"))
    foot = d["housing"]["mounts"][0]["name"]
    d["housing"]["interfaces"] = {bearing: "RBE3", foot: "RBE3"}
    h = from_dict(d, "ok.toml").housing
    assert h.interface == "RBE2"
    assert h.interface_kind(bearing) == "RBE3" and h.interface_kind(foot) == "RBE3"
    assert h.interface_kind(d["housing"]["mounts"][1]["name"]) == "RBE2"

    bad = copy.deepcopy(d)
    bad["housing"]["interfaces"] = {"nosuch": "RBE3", foot: "RBE4"}
    with pytest.raises(ModelError) as exc:
        from_dict(bad, "bad.toml")
    text = str(exc.value)
    assert text.startswith("bad.toml:")
    assert "housing.interfaces.nosuch: no bearing in the housing or mount named 'nosuch'" in text
    assert repr(foot) in text and repr(bearing) in text  # the allowed names
    assert f"housing.interfaces.{foot}: must be one of 'RBE2', 'RBE3', got 'RBE4'" in text
    bad["housing"]["interfaces"] = "RBE3"
    with pytest.raises(ModelError, match="housing.interfaces: must be an inline table"):
        from_dict(bad, "bad.toml")


def test_housing_interfaces_unknown_name_and_cache_key(housing):
    from mbs_gearbox.flex.cache import cache_key

    geom, _ = housing
    with pytest.raises(ValueError, match="no interface named"):
        housing_interfaces(geom, kinds={"mount_nosuch": "RBE3"})
    a = housing_interfaces(geom)
    b = housing_interfaces(geom, kinds={"mount_f1": "RBE3"})
    assert [i.kind for i in b] == ["RBE2", "RBE2", "RBE2", "RBE3", "RBE2", "RBE2"]
    assert cache_key(interfaces=a) != cache_key(interfaces=b)


def test_model_kinds_reach_the_reduced_housing(tmp_path, monkeypatch):
    """housing.interfaces of the quick-start model ends up in the reduced body's interfaces."""
    from mbs_gearbox.parts.frame import model_frame
    from mbs_gearbox.parts.housing import reduced_housing

    monkeypatch.setenv("MBS_GEARBOX_CACHE", str(tmp_path))
    d = tomllib.loads(QUICK.read_text())
    bearing = next(b["name"] for b in d["bearings"] if not b.get("outer_shaft"))
    foot = d["housing"]["mounts"][1]["name"]
    d["housing"]["interfaces"] = {bearing: "RBE3", foot: "RBE3"}
    d["housing"]["modes"] = 6
    model = from_dict(d, "ok.toml")
    _, _, body, hit = reduced_housing(model, model_frame(model))
    assert not hit
    kinds = {k: v.kind for k, v in body.interfaces.items()}
    assert kinds[f"bore_{bearing}"] == "RBE3" and kinds[f"mount_{foot}"] == "RBE3"
    assert sorted(k for k, v in kinds.items() if v == "RBE3") == sorted([f"bore_{bearing}", f"mount_{foot}"])
    assert body.n_static == 6 * (len(kinds) - 1)
