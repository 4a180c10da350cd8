"""Shared helpers of the seed-paper reproduction scripts (``scripts/seed_*.py``).

Command line, timing, markdown tables, tone amplitudes of recorded signals, indicator points of the
operational transfer-path analysis (OTPA, seed paper 001 sect. 6.2.2) and their velocities from the
recorded housing state, and the free-free modes of the reduced housing.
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


def indicator_nodes(lm, bearings: list[str], radius: float, per_bore: int = 4) -> dict[str, list[int]]:
    """OTPA indicator points near each bore: ``per_bore`` surface nodes of the housing's reduced body on the
    outer face of the bore's wall, at ``radius`` [m] from the bore axis, evenly spread from 45 deg."""
    body = lm.housing
    pos, surf = body.positions, body.surface_nodes
    out = {}
    for name in bearings:
        c = np.asarray(body.interfaces[f"bore_{name}"].centre, float)
        face = np.sign(c[2]) * np.abs(pos[:, 2]).max()  # bores sit in the walls across the shaft axis (z)
        nodes = []
        for th in np.pi / 4 + 2 * np.pi * np.arange(per_bore) / per_bore:
            target = np.array([c[0] + radius * np.cos(th), c[1] + radius * np.sin(th), face])
            nodes.append(int(surf[np.argmin(np.linalg.norm(pos[surf] - target, axis=1))]))
        out[name] = nodes
    flat = [i for v in out.values() for i in v]
    if len(set(flat)) != len(flat):
        raise ValueError(f"indicator nodes coincide (radius {radius} m too large for the bore spacing)")
    return out


def housing_node_velocity(lm, data: Run, nodes: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """Velocities (n, 3 len(nodes)) [m/s, gearbox axes] of housing nodes recovered from the recorded frame
    velocity and modal velocities (mode rows x q', the recorded points' own kinematics) and their times."""
    from mbs_gearbox.frequency import housing_node_outputs

    R = lm.frame.rotation
    fv = data.group(T.HOUSING_FRAME_VELOCITY.topic())
    qd = data.group(T.HOUSING_MODAL_VELOCITIES.topic()).values
    x_t = np.hstack([fv.values[:, :3] @ R.T, fv.values[:, 3:] @ R.T, qd])
    return fv.time, x_t @ housing_node_outputs(lm, nodes).T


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
