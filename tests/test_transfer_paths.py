"""Operational transfer-path analysis (``analysis.transfer_paths``) on a synthetic linear system.

The reference system is a chain of ``n`` unit masses, neighbours joined by springs ``k``, every mass
also on a spring ``k_g`` to ground (a receiver that is locally stiff where the loads enter, like a
bearing seat in a housing wall), modal damping 2 %. Its FRFs are the receptance
``(K - w^2 M + i w C)^-1`` solved here with numpy, independently of the code under test. Known loads
(seeded complex Gaussian per line) act at three masses; the indicator responses are ``H F`` plus
seeded complex Gaussian noise at a given signal-to-noise ratio per line (noise power summed over the
indicators = signal power / 10^(SNR/10)).

Error measure: ``||F_id - F|| / ||F||`` over all lines and paths (the RMS error relative to the RMS
load). For independent noise of relative size ``e = 10^(-SNR/20)`` and well-conditioned, equally
strong columns, the least-squares estimate has the error ``e sqrt(n_paths / n_indicators)``: 3.5 % for
3 paths and 24 indicators at 20 dB.
"""

from __future__ import annotations

import numpy as np
import pytest

from mbs_gearbox.analysis.transfer_paths import identify_loads, path_contributions, truncated_pinv

PATHS = [3, 11, 19]


def chain_frf(n: int, f: np.ndarray, k: float = 2e4, k_g: float = 1e5, zeta: float = 0.02) -> np.ndarray:
    """Receptance (n_f, n, n) of the grounded mass-spring chain (unit masses)."""
    K = np.diag(np.full(n, 2 * k + k_g)) - np.diag(np.full(n - 1, k), 1) - np.diag(np.full(n - 1, k), -1)
    w2, phi = np.linalg.eigh(K)
    C = phi @ np.diag(2 * zeta * np.sqrt(w2)) @ phi.T  # unit masses: M = I, mass-normalised phi
    w = 2 * np.pi * f[:, None, None]
    return np.linalg.inv(K[None] - w**2 * np.eye(n)[None] + 1j * w * C[None])


def operational(H: np.ndarray, snr_db: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Known loads and noisy indicator responses for the FRFs ``H`` (n_f, n_ind, n_paths)."""
    rng = np.random.default_rng(seed)
    n_f, n_i, n_p = H.shape
    F = rng.normal(size=(n_f, n_p)) + 1j * rng.normal(size=(n_f, n_p))
    y = np.einsum("fip,fp->fi", H, F)
    scale = 10 ** (-snr_db / 20) * np.linalg.norm(y, axis=1, keepdims=True) / np.sqrt(2 * n_i)
    return F, y + scale * (rng.normal(size=y.shape) + 1j * rng.normal(size=y.shape))


def band(k_g: float = 1e5) -> np.ndarray:
    """300 lines from 0.5 Hz to 1.3x the chain's highest natural frequency (all its resonances)."""
    f_top = np.sqrt(k_g + 4 * 2e4) / (2 * np.pi)
    return np.linspace(0.5, 1.3 * f_top, 300)


def test_identified_loads_within_5_percent_at_20_db():
    """24 indicators (all masses) for 3 paths at 20 dB SNR: the loads within 5 % (RMS over 300 lines,
    resonances included), and close to the least-squares noise floor ``0.1 sqrt(3/24) = 3.5 %``.

    Catches: a wrong pseudo-inverse (transposed, not conjugated, wrong singular-value order), an
    estimator that uses only some indicators (the square 3x3 solve gives ~10 %, below), loads
    returned per indicator instead of per path."""
    f = band()
    H = chain_frf(24, f)[:, :, PATHS]
    F, y = operational(H, 20.0, seed=1)
    r = identify_loads(H, y, frequency=f, direct=F)
    assert r.overdetermination == 8.0
    err = r.total_error()
    assert err < 0.05
    assert 0.7 * 0.1 * np.sqrt(3 / 24) < err < 1.3 * 0.1 * np.sqrt(3 / 24)
    # the per-line errors in dB say the same: the median line is better than -20 dB (10 %) on every path
    assert np.all(np.median(r.error_db(), axis=0) < -20.0)


def test_too_few_indicators_give_large_errors():
    """The check can fail: with as many indicators as paths the same noise is no longer averaged out
    (error ~ 0.1 at 20 dB, twice the 5 % bound), and with fewer indicators than paths (2 for 3) the
    minimum-norm solution cannot find the loads even without noise (error > 30 %).

    Catches: a claim of accuracy that does not depend on over-determination, an under-determined
    solve that silently returns the right answer (impossible: it would mean a hidden model)."""
    f = band()
    H_all = chain_frf(24, f)
    H = H_all[:, PATHS][:, :, PATHS]
    F, y = operational(H, 20.0, seed=2)
    assert identify_loads(H, y, direct=F).total_error() > 0.07
    H2 = H_all[:, PATHS[:2]][:, :, PATHS]
    F2, y2 = operational(H2, 200.0, seed=3)  # 200 dB: noise-free in double precision
    r = identify_loads(H2, y2, direct=F2)
    assert np.all(np.isinf(r.condition)) and r.overdetermination < 1
    assert r.total_error() > 0.3


def test_truncation_limits_noise_amplification():
    """A chain without ground springs: near its resonances one mode dominates and ``H`` at the three
    load points is nearly rank one (condition numbers in the hundreds). At 10 dB SNR the untruncated
    inverse amplifies the noise to an error above 100 %; dropping the singular values below 10 % of
    the largest at least halves it (at the price of a bias: the error stays large).

    Catches: a truncation rule that does not act (``rcond`` ignored), a threshold taken absolute
    instead of relative to ``s_max``, the rank cap ignored."""
    f = band(k_g=0.0)
    H = chain_frf(24, f, k_g=0.0)[:, PATHS][:, :, PATHS]
    F, y = operational(H, 10.0, seed=4)
    full = identify_loads(H, y, direct=F)
    cut = identify_loads(H, y, rcond=0.1, direct=F)
    assert full.condition.max() > 100
    assert full.total_error() > 1.0
    assert cut.total_error() < 0.5 * full.total_error()
    assert cut.kept.min() < 3 and full.kept.min() == 3
    # the same rule scaled: multiplying H by 1e-9 (other units) keeps the same singular values
    assert np.array_equal(identify_loads(1e-9 * H, y, rcond=0.1).kept, cut.kept)
    assert np.all(identify_loads(H, y, rank=1).kept == 1)
    _, s, kept = truncated_pinv(H, rcond=0.1)
    assert np.array_equal(kept, np.sum(s > 0.1 * s[:, :1], axis=1))


def test_contributions_add_up_and_a_path_switched_off_drops_out():
    """Consistency check (an identity, not physics): the contributions ``H_ki F_i`` sum to ``H F``.
    Physics check: with one load switched off, the sum of the remaining contributions equals the
    chain's response to the remaining loads alone, solved directly from ``(K - w^2 M + i w C) x = f``
    (superposition of the linear receiver).

    Catches: contributions formed with the wrong path's load (broadcast along the wrong axis), a total
    that is not the sum, a path that stays in the sum when its load is zero."""
    f = band()
    H_full = chain_frf(24, f)
    targets = [0, 7, 23]
    H = H_full[:, targets][:, :, PATHS]
    rng = np.random.default_rng(5)
    F = rng.normal(size=(len(f), 3)) + 1j * rng.normal(size=(len(f), 3))
    c = path_contributions(H, F, paths=["a", "b", "c"])
    assert c.contributions.shape == (len(f), 3, 3)
    np.testing.assert_allclose(c.total, np.einsum("ftp,fp->ft", H, F), rtol=1e-12)
    F_off = F.copy()
    F_off[:, 1] = 0.0
    c_off = path_contributions(H, F_off)
    assert np.all(c_off.contributions[:, :, 1] == 0)
    # direct response of the chain to loads at masses 3 and 19 only
    load = np.zeros((len(f), 24), complex)
    load[:, PATHS[0]], load[:, PATHS[2]] = F[:, 0], F[:, 2]
    x = np.einsum("fij,fj->fi", H_full, load)[:, targets]
    np.testing.assert_allclose(c_off.total, x, rtol=1e-9)
    np.testing.assert_allclose(c_off.total, c.total - c.contributions[:, :, 1], rtol=1e-9)


def test_bad_shapes_are_named():
    """Clear errors for mismatched arrays (the argument, the expected and the given shape)."""
    H = np.ones((4, 6, 2))
    with pytest.raises(ValueError, match=r"y_ind must have shape .* \(4, 6\)"):
        identify_loads(H, np.ones((4, 5)))
    with pytest.raises(ValueError, match="rcond must be in"):
        identify_loads(H, np.ones((4, 6)), rcond=1.5)
    with pytest.raises(ValueError, match=r"F must have shape .* \(4, 2\)"):
        path_contributions(H, np.ones((4, 3)))
    with pytest.raises(ValueError, match="paths: 3 names for 2 paths"):
        identify_loads(H, np.ones((4, 6)), paths=["a", "b", "c"])
