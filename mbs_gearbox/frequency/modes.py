"""Natural frequencies of the shafts on a rigid frame, of the mounted housing and of the whole gearbox
(the layout of seed paper 000, Table 1), with damping ratios, kinetic-energy fractions per subsystem
and Campbell data.

Eigenvalues ``lambda`` of the state-space form of ``M q'' + (D + Omega G1) q' + K q = 0``
(:mod:`.linear_model`): natural frequency ``|lambda| / 2 pi``, damping ratio ``-Re(lambda) / |lambda|``;
without damping and speed these are the eigenfrequencies of paper 000, eq. (11). Kinetic-energy
fraction of subsystem ``s`` in mode ``phi``: ``phi_s^H M_ss phi_s / phi^H M phi`` (the subsystems
share no mass terms).

Example
-------
>>> from mbs_gearbox.model import load
>>> print(modal_table(load("models/quickstart.toml"), n=5).describe())   # doctest: +SKIP
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import eig

from mbs_gearbox.analysis.orders import CampbellData, campbell
from mbs_gearbox.frequency.linear_model import LinearModel, linear_model
from mbs_gearbox.model import GearboxModel

#: modes below this natural frequency [Hz] are rigid-body (free spin) modes and are dropped
RIGID_MODE_HZ = 1e-3


@dataclass(frozen=True)
class Modes:
    """Modes of one system, sorted by natural frequency.

    Attributes
    ----------
    frequency_hz, damping_ratio : ndarray (k,)
    shapes : ndarray (n, k) complex
        Displacement part of the eigenvectors (mass-normalised to ``phi^H M phi = 1``).
    energy : ndarray (k, n_subsystems)
        Kinetic-energy fraction of each subsystem.
    subsystems : tuple of str
    """

    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    shapes: np.ndarray
    energy: np.ndarray
    subsystems: tuple[str, ...]

    def dominant(self) -> list[str]:
        """Name of the subsystem with the largest kinetic energy in each mode."""
        return [self.subsystems[i] for i in np.argmax(self.energy, axis=1)] if self.energy.size else []


def complex_modes(
    M: np.ndarray, C: np.ndarray, K: np.ndarray, blocks: dict[str, np.ndarray] | None = None, n: int | None = None
) -> Modes:
    """Modes of ``M q'' + C q' + K q = 0`` from the state-space generalized eigenproblem.

    Parameters
    ----------
    M, C, K : ndarray (m, m)
    blocks : dict name -> coordinate indices, optional
        Subsystems for the energy fractions (default: one block ``"system"``).
    n : int, optional
        Number of modes to keep (lowest natural frequencies); default all.

    Examples
    --------
    >>> m = complex_modes(np.eye(1), np.array([[0.2]]), np.array([[4 * np.pi ** 2]]))
    >>> round(float(m.frequency_hz[0]), 6), round(float(m.damping_ratio[0]), 6)
    (1.0, 0.015915)
    """
    m = M.shape[0]
    blocks = blocks or {"system": np.arange(m)}
    A = np.block([[np.zeros((m, m)), np.eye(m)], [-K, -C]])
    B = np.block([[np.eye(m), np.zeros((m, m))], [np.zeros((m, m)), M]])
    lam, vec = eig(A, B)
    good = np.isfinite(lam) & (lam.imag > 0) & (np.abs(lam) > 2 * np.pi * RIGID_MODE_HZ)
    lam, vec = lam[good], vec[:m, good]
    order = np.argsort(np.abs(lam))[: n if n is not None else None]
    lam, phi = lam[order], vec[:, order]
    norms = np.sqrt(np.real(np.einsum("ik,ij,jk->k", phi.conj(), M, phi)))
    phi = phi / norms
    names = tuple(blocks)
    energy = np.array(
        [
            [np.real(phi[i, k].conj() @ M[np.ix_(i, i)] @ phi[i, k]) for i in blocks.values()]
            for k in range(phi.shape[1])
        ]
    ).reshape(phi.shape[1], len(names))
    energy = energy / np.maximum(energy.sum(axis=1, keepdims=True), 1e-300)
    return Modes(np.abs(lam) / (2 * np.pi), -lam.real / np.abs(lam), phi, energy, names)


def gearbox_modes(lm: LinearModel, speed: float = 0.0, n: int | None = None) -> Modes:
    """Modes of a linear model at the input speed ``speed`` [rad/s], energy per shaft and housing."""
    K, D = lm.at_speed(speed * 30.0 / np.pi)
    return complex_modes(lm.M, D, K, lm.blocks, n)


@dataclass
class ModalResult:
    """Paper 000 Table 1: shafts on a rigid frame, mounted housing, whole gearbox.

    ``housing`` is None for a rigid housing; ``coupled`` is then the same system as ``shafts``.
    """

    model_name: str
    speed_rpm: float
    torque: float
    shafts: Modes
    housing: Modes | None
    coupled: Modes
    notes: list[str] = field(default_factory=list)

    def describe(self) -> str:
        """The side-by-side table with damping ratios and each coupled mode's dominant subsystem."""
        k = len(self.coupled.frequency_hz)
        head = (
            f"Natural frequencies of {self.model_name!r} at {self.speed_rpm:g} rpm, output torque "
            f"{self.torque:g} N m (damping ratio in brackets)\n"
        )
        cols = (
            f"{'nu':>3}  {'shafts on rigid frame [Hz]':>27}  {'housing [Hz]':>19}  {'whole gearbox [Hz]':>21}  "
            f"dominant (kinetic energy)"
        )
        lines = [head + cols]
        dom = self.coupled.dominant()

        def cell(m: Modes | None, i: int, w: int) -> str:
            if m is None or i >= len(m.frequency_hz):
                return f"{'-':>{w}}"
            return f"{m.frequency_hz[i]:>{w - 9}.1f} ({m.damping_ratio[i]:.4f})"

        for i in range(k):
            e = self.coupled.energy[i]
            j = int(np.argmax(e))
            lines.append(
                f"{i + 1:>3}  {cell(self.shafts, i, 27)}  {cell(self.housing, i, 19)}  "
                f"{cell(self.coupled, i, 21)}  {dom[i]} {100 * e[j]:.0f} %"
            )
        lines += self.notes
        return "\n".join(lines)

    def as_dict(self) -> dict:
        def d(m: Modes | None):
            if m is None:
                return None
            return {
                "frequency_hz": m.frequency_hz.tolist(),
                "damping_ratio": m.damping_ratio.tolist(),
                "energy_fraction": {s: m.energy[:, j].tolist() for j, s in enumerate(m.subsystems)},
            }

        return {
            "model": self.model_name,
            "speed_rpm": self.speed_rpm,
            "torque_Nm": self.torque,
            "shafts_rigid_frame": d(self.shafts),
            "housing_mounted": d(self.housing),
            "whole_gearbox": d(self.coupled),
            "notes": self.notes,
        }


def modal_table(
    model: GearboxModel, speed_rpm: float | None = None, n: int = 10, torque: float | None = None
) -> ModalResult:
    """Natural frequencies [Hz] and damping ratios of the three systems of paper 000, Table 1.

    Parameters
    ----------
    model : GearboxModel
    speed_rpm : float, optional
        Input speed for the gyroscopic terms [rpm]; default the model's drive speed.
    n : int
        Modes per system (lowest natural frequencies), >= 1.
    torque : float, optional
        Output torque of the static state [N m]; default the model's load torque.
    """
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    speed_rpm = model.drive.speed_rpm if speed_rpm is None else float(speed_rpm)
    omega = speed_rpm * np.pi / 30.0
    rigid = linear_model(model, torque=torque, rigid_housing=True)
    shafts = gearbox_modes(rigid, omega, n)
    housing = None
    coupled = shafts
    notes = []
    if model.housing.flexible:
        lm = linear_model(model, torque=torque, prepared=rigid.prepared)
        M, D, K = lm.housing_mounted()
        housing = complex_modes(M, D, K, {"housing": np.arange(M.shape[0])}, n)
        coupled = gearbox_modes(lm, omega, n)
    else:
        notes.append("rigid housing: the whole gearbox is the shaft system on the rigid frame")
    return ModalResult(model.meta.name, speed_rpm, rigid.statics.torque, shafts, housing, coupled, notes)


def campbell_diagram(lm: LinearModel, speeds_rpm: np.ndarray, n: int = 10, harmonics: int = 3) -> CampbellData:
    """Coupled natural frequencies over input speed and their crossings with the mesh-order lines.

    Frequencies are sorted per speed (no mode tracking). Orders: ``h x`` each mesh order for
    ``h = 1 .. harmonics``, and the shaft orders ``|ratio|``.

    Returns
    -------
    CampbellData
        ``speed`` in rad/s (the convention of :func:`mbs_gearbox.analysis.orders.campbell`),
        ``natural_frequencies`` (n, n_speeds) [Hz].
    """
    speeds_rpm = np.asarray(speeds_rpm, float)
    w = speeds_rpm * np.pi / 30.0
    fn = np.array([gearbox_modes(lm, s, n).frequency_hz for s in w]).T
    orders = sorted(
        {h * m.order for m in lm.meshes.values() for h in range(1, harmonics + 1)}
        | {abs(r) for r in lm.parts.ratios.values()}
    )
    return campbell(w, np.array(orders), fn)
