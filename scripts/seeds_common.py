"""Shared helpers of the seed-paper reproduction scripts (``scripts/seed_*.py``).

Command line, timing, markdown tables, tone amplitudes of recorded signals, the operational
transfer path synthesis (OTPA, seed paper 001 eq. (6)) from the linearised housing, and the
free-free modes of the reduced housing.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mbs_gearbox.record import Run
from mbs_gearbox.record import topics as T

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "models"


def parse_args(description: str, default_output: str) -> argparse.Namespace:
    """``--quick`` (short runs for tests) and ``--output DIR``."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--quick", action="store_true", help="short runs (minutes), for tests and development")
    ap.add_argument("--output", default=str(ROOT / default_output), help="folder for results.md and the figures")
    return ap.parse_args()


@dataclass
class Timer:
    """Wall-clock time of named steps, for the run-time table of results.md."""

    steps: list[tuple[str, float]] = field(default_factory=list)
    _t0: float = field(default_factory=time.perf_counter)
    _last: float = field(default_factory=time.perf_counter)

    def lap(self, name: str) -> float:
        now = time.perf_counter()
        dt = now - self._last
        self._last = now
        self.steps.append((name, dt))
        print(f"[{now - self._t0:7.1f} s] {name}: {dt:.1f} s", file=sys.stderr, flush=True)
        return dt

    @property
    def total(self) -> float:
        return time.perf_counter() - self._t0

    def table(self) -> list[str]:
        return md_table(
            ["step", "wall time [s]"], [[n, f"{t:.1f}"] for n, t in self.steps] + [["total", f"{self.total:.1f}"]]
        )


def md_table(headers: list[str], rows: list[list[object]]) -> list[str]:
    """Markdown table lines."""
    out = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return out + [""]


def with_settle_time(model, settle_time: float):
    """Copy of ``model`` whose operating points settle for at most ``settle_time`` [s] (quick runs)."""
    import dataclasses

    ops = tuple(dataclasses.replace(op, settle_time=settle_time) for op in model.operating_points)
    return dataclasses.replace(model, operating_points=ops)


def tone_amplitude(x: np.ndarray, fs: float, frequency: float) -> float:
    """Peak amplitude of the tone near ``frequency`` [Hz] in the 1-D record ``x`` (Hann window, the
    tone read between lines by the window's own response)."""
    from mbs_gearbox.analysis import amplitude_spectrum, interpolate_peak

    x = np.asarray(x, float) - np.mean(x)
    spec = amplitude_spectrum(x, fs, "hann", "peak")
    return float(interpolate_peak(spec, frequency, len(x))[0])


def sample_rate(t: np.ndarray) -> float:
    return 1.0 / float(np.mean(np.diff(t)))


def housing_bearings(lm) -> list[str]:
    """Names of the bearings whose outer ring sits in the (flexible) housing: the transfer paths."""
    return [n for n, b in lm.bearings.items() if b.outer == "housing"]


@dataclass(frozen=True)
class PathSynthesis:
    """OTPA of one housing point: ``v_k(w) = sum_i H_ki(w) F_i(w)`` (seed paper 001 eq. (6)).

    Attributes
    ----------
    frequency : (n_f,) Hz
    direct : (n_f, 3) complex
        Windowed spectrum of the simulated point velocity [m/s] (gearbox axes).
    contributions : dict  bearing -> (n_f, 3) complex
        ``H_ki F_i`` of each bearing path (all 6 force and moment components of the bore).
    """

    frequency: np.ndarray
    direct: np.ndarray
    contributions: dict[str, np.ndarray]

    @property
    def synthesised(self) -> np.ndarray:
        return sum(self.contributions.values())


def otpa(lm, data: Run, point: str, f_max: float) -> PathSynthesis:
    """Path contributions of every housing-bearing force to the velocity of housing point ``point``.

    ``H_ki`` is the receptance of the passive side alone, the linearised housing on its mounts
    (``LinearModel.housing_mounted``): a unit force or moment on the outer ring of bearing ``i``
    (generalised load ``A_i^T``, ``A_i`` = bore marker motion, ``-B_i`` restricted to the housing
    coordinates) to the velocity ``i w (P_rigid x_frame + P_modes q)`` of the point. The path loads
    ``F_i`` are the recorded bearing forces and moments on the housing. All spectra use the same Hann
    window, so the synthesis is exact up to the window's smearing of ``H`` and the housing's
    non-linear (FFRF) terms, if the bearings are all the paths into the housing.
    """
    from mbs_gearbox.analysis import amplitude_spectrum

    names = housing_bearings(lm)
    ih = lm.blocks["housing"]
    Mh, Dh, Kh = lm.housing_mounted()
    arr = lm.surface.arrays
    k = list(arr["point_names"]).index(point)
    R = lm.frame.rotation
    # gearbox axes -> simulation axes for the loads, and back for the velocity
    P = (
        R.T @ np.hstack([arr["point_rigid"][k] @ np.kron(np.eye(2), R), arr["point_modes"][k]])
        if not np.allclose(R, np.eye(3))
        else np.hstack([arr["point_rigid"][k], arr["point_modes"][k]])
    )
    A = np.hstack([-lm.bearings[n].B[:, ih].T for n in names])  # (n_h, 6 n_paths)
    vel = data.group(T.housing_point_velocity(point))
    fs = sample_rate(vel.time)
    direct = amplitude_spectrum(vel.values - vel.values.mean(0), fs, "hann", "peak")
    loads = {}
    for n in names:
        g = data.group(T.bearing_force(n)).values
        g = g - g.mean(0)
        g = np.hstack([g[:, :3] @ R.T, g[:, 3:] @ R.T])  # simulation axes
        loads[n] = amplitude_spectrum(g, fs, "hann", "peak").values
    keep = (direct.frequency > 0) & (direct.frequency <= f_max)
    freq = direct.frequency[keep]
    contrib = {n: np.zeros((keep.sum(), 3), complex) for n in names}
    for j, (fj, row) in enumerate(zip(freq, np.flatnonzero(keep))):
        om = 2.0 * np.pi * fj
        X = np.linalg.solve(-om * om * Mh + 1j * om * Dh + Kh, A)
        H = 1j * om * (P @ X)  # (3, 6 n_paths)
        for i, n in enumerate(names):
            contrib[n][j] = H[:, 6 * i : 6 * i + 6] @ loads[n][row]
    return PathSynthesis(freq, direct.values[keep], contrib)


@dataclass(frozen=True)
class TimePathSynthesis:
    """Exact path synthesis in the time domain for one housing point.

    The housing on its mounts is linear (``LinearModel.housing_mounted``), so its point velocity is the
    sum of the responses to each bearing's load history plus the free response from the state at the
    start of the record: ``v_k(t) = sum_i (h_ki * F_i)(t) + v_k,free(t)``. In the steady state the free
    part has decayed and this is seed paper 001 eq. (6) in the time domain.

    Attributes
    ----------
    time : (n,) s
    direct : (n, 3)
        Simulated point velocity [m/s] (gearbox axes).
    paths : dict  bearing -> (n, 3)
        Response to the fluctuation of that bearing's load alone (from rest).
    free : (n, 3)
        Response to the initial state alone (relative to the static deflection under the mean loads;
        it decays with the housing's damping).
    """

    time: np.ndarray
    direct: np.ndarray
    paths: dict[str, np.ndarray]
    free: np.ndarray

    @property
    def synthesised(self) -> np.ndarray:
        return sum(self.paths.values()) + self.free

    def relative_error(self, skip: float = 0.0) -> float:
        """RMS of (direct - synthesised) / RMS of the direct fluctuation, from ``skip`` [s] on."""
        k = self.time >= self.time[0] + skip
        e = self.direct[k] - self.synthesised[k]
        d = self.direct[k] - self.direct[k].mean(0)
        return float(np.sqrt(np.sum(e**2) / np.sum(d**2)))


def otpa_time(lm, data: Run, point: str) -> TimePathSynthesis:
    """Time-domain path synthesis of housing point ``point`` from the recorded bearing loads.

    State of the housing at the start of the record: modal coordinates and velocities and the frame
    velocity as recorded; the frame displacement from the recorded mount forces (``k H x + d H v = F``,
    least squares over the mounts). The linear housing (``M, D, K`` on its mounts) is integrated exactly
    for inputs linear between samples (first-order hold); the recorded loads enter through each
    bore's generalised load ``A_i^T`` (see :func:`otpa`).
    """
    if not np.allclose(lm.frame.rotation, np.eye(3)):
        raise NotImplementedError("otpa_time: shafts along the gearbox z axis only")
    names = housing_bearings(lm)
    ih = lm.blocks["housing"]
    n = len(ih)
    Mh, Dh, Kh = lm.housing_mounted()
    arr = lm.surface.arrays
    k = list(arr["point_names"]).index(point)
    P = np.hstack([arr["point_rigid"][k], arr["point_modes"][k]])  # (3, n)
    vel = data.group(T.housing_point_velocity(point))
    t = vel.time
    dt = float(np.mean(np.diff(t)))
    q = data.group(T.HOUSING_MODAL_COORDINATES.topic()).values[0]
    qd = data.group(T.HOUSING_MODAL_VELOCITIES.topic()).values[0]
    fv = data.group(T.HOUSING_FRAME_VELOCITY.topic()).values[0]
    xd0 = np.concatenate([fv, qd])
    rows, rhs = [], []
    for name, m in lm.mounts.items():
        H = m.H[:, ih]
        F = data.group(T.mount_force(name)).values[0]
        rows.append(np.diag(m.k) @ H[:, :6])
        rhs.append(F - m.c * (H @ xd0) - m.k * (H[:, 6:] @ q))
    xf = np.linalg.lstsq(np.vstack(rows), np.concatenate(rhs), rcond=None)[0]
    z0 = np.concatenate([xf, q, xd0])
    Minv = np.linalg.inv(Mh)
    Ac = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ Kh, -Minv @ Dh]])
    Cc = np.hstack([np.zeros((3, n)), P])

    def simulate(B: np.ndarray | None, u: np.ndarray | None, z: np.ndarray) -> np.ndarray:
        Bc = np.zeros((2 * n, 1)) if B is None else np.vstack([np.zeros((n, B.shape[1])), Minv @ B])
        out = np.empty((len(t), 3))
        G0, G1 = _hold_gains(Ac, Bc, dt)
        E = _expm(Ac * dt)
        uu = np.zeros((len(t), Bc.shape[1])) if u is None else u
        for j in range(len(t)):
            out[j] = Cc @ z
            if j + 1 < len(t):
                z = E @ z + G0 @ uu[j] + G1 @ uu[j + 1]
        return out

    # split each load into its record mean and the fluctuation: the means hold the housing at the
    # static deflection x_s (zero velocity), the fluctuations drive the paths from rest, and the free
    # response starts from the recorded state relative to x_s
    paths, f_static = {}, np.zeros(n)
    for name in names:
        A = -lm.bearings[name].B[:, ih].T
        g = data.group(T.bearing_force(name)).values
        f_static += A @ g.mean(0)
        paths[name] = simulate(A, g - g.mean(0), np.zeros(2 * n))
    x_s = np.linalg.solve(Kh, f_static)
    free = simulate(None, None, z0 - np.concatenate([x_s, np.zeros(n)]))
    return TimePathSynthesis(t, vel.values, paths, free)


def _expm(A: np.ndarray) -> np.ndarray:
    from scipy.linalg import expm

    return expm(A)


def _hold_gains(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact discretisation for an input linear between samples: ``z1 = e^{A dt} z0 + G0 u0 + G1 u1``
    (augmented-matrix exponential, Van Loan)."""
    from scipy.linalg import expm

    n, m = B.shape
    big = np.zeros((n + 2 * m, n + 2 * m))
    big[:n, :n] = A * dt
    big[:n, n : n + m] = B * dt
    big[n : n + m, n + m :] = np.eye(m)
    E = expm(big)
    F1 = E[:n, n : n + m]  # int_0^dt e^{A s} ds B (constant part)
    F2 = E[:n, n + m :]  # ramp part / dt
    return F1 - F2, F2


def free_free_modes(body, n: int) -> np.ndarray:
    """First ``n`` elastic free-free natural frequencies [Hz] of a reduced (HCB) body with all its
    interfaces free: eigenvalues of its reduced stiffness and rest mass matrix, the six rigid-body
    modes dropped."""
    from scipy.linalg import eigh

    from mbs_gearbox.flex.checks import reduced_system

    M, K, _ = reduced_system(body)
    K = 0.5 * (K + K.T)
    M = 0.5 * (M + M.T)
    w2 = eigh(K, M, eigvals_only=True)
    f = np.sqrt(np.clip(w2, 0.0, None)) / (2.0 * np.pi)
    elastic = f[6:] if f.size > 6 else f
    return elastic[:n]


def write_json(path: Path, data: dict) -> Path:
    """Key numbers of a script for the tests (numpy arrays and scalars as plain JSON)."""
    import json

    def plain(v):
        if isinstance(v, dict):
            return {str(k): plain(x) for k, x in v.items()}
        if isinstance(v, (list, tuple, np.ndarray)):
            return (
                [plain(x) for x in np.asarray(v, dtype=object).tolist()] if np.ndim(v) else plain(np.asarray(v).item())
            )
        if isinstance(v, (np.floating, np.integer, np.bool_)):
            return v.item()
        return v

    path.write_text(json.dumps(plain(data), indent=1))
    return path


def save_fig(fig, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path
