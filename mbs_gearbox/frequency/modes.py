"""Natural frequencies of the shafts on a rigid frame, of the mounted housing and of the whole gearbox
(the layout of seed paper 000, Table 1), with damping ratios, energy shares, mode types, whirl,
crossings with the mesh harmonics and Campbell data.

Eigenvalues ``lambda`` of the state-space form of ``M q'' + (D + Omega G1) q' + K q = 0``
(:mod:`.linear_model`): natural frequency ``|lambda| / 2 pi``, damping ratio ``-Re(lambda) / |lambda|``;
without damping and speed these are the eigenfrequencies of paper 000, eq. (11).

* Kinetic-energy share of subsystem ``s`` in mode ``phi``: ``phi_s^H M_ss phi_s / phi^H M phi`` (the
  subsystems share no mass terms).
* Strain-energy share of a stiffness part ``K_p``: ``Re(phi^H K_p phi) / Re(phi^H K phi)``, the parts being
  every mesh ``k D D^T``, every bearing ``B^T K_B B``, the mounts, the housing's and each flexible shaft's
  own elastic stiffness, and the rest (couplings, clutches, speed controllers: ``driveline``).
* Mode type: the coordinate class that holds the largest share of the kinetic energy, each coordinate's
  share being ``Re(conj(phi_i) (M phi)_i)``: ``torsional`` (spins of shafts and rotors), ``axial``
  (translation along a shaft), ``lateral`` (translation across it and tilt), ``housing panel`` (the
  housing's elastic coordinates), ``housing rigid`` (its frame on the mounts), ``shaft elastic`` (the
  elastic coordinates of flexible shafts).
* Whirl of a lateral mode at a speed: the sense of the orbit ``Im(u x conj(u)) . e`` of the shafts'
  translations and tilts (mass- and inertia-weighted, each shaft's spin direction taken as forward):
  ``forward`` or ``backward`` (Friswell et al., *Dynamics of Rotating Machines*, 2010, ch. 3).

Example
-------
>>> from mbs_gearbox.model import load
>>> print(modal_table(load("models/quickstart.toml"), n=5).describe())   # doctest: +SKIP
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from scipy.linalg import eig

from mbs_gearbox.analysis.orders import CampbellData, campbell
from mbs_gearbox.frequency.linear_model import LinearModel, linear_model, spin_axis
from mbs_gearbox.model import GearboxModel
from mbs_gearbox.record import topics as T
from mbs_gearbox.record.modes import RecordedModes

#: modes below this natural frequency [Hz] are rigid-body (free spin) modes and are dropped
RIGID_MODE_HZ = 1e-3
#: mode types (see the module docstring)
MODE_TYPES = ("torsional", "lateral", "axial", "housing panel", "housing rigid", "shaft elastic")
#: a lateral mode whose orbit-sense measure (in [-1, 1]) is smaller in magnitude is planar: no whirl sense
WHIRL_THRESHOLD = 0.1
#: a mode within this relative distance of a mesh harmonic at the operating speed is flagged
NEAR_HARMONIC = 0.05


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
    strain: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    strain_parts: tuple[str, ...] = ()
    types: tuple[str, ...] = ()
    whirl: tuple[str, ...] = ()

    def dominant(self) -> list[str]:
        """Name of the subsystem with the largest kinetic energy in each mode."""
        return [self.subsystems[i] for i in np.argmax(self.energy, axis=1)] if self.energy.size else []

    def dominant_strain(self) -> list[str]:
        """Name of the stiffness part with the largest strain energy in each mode (empty if not computed)."""
        return [self.strain_parts[i] for i in np.argmax(self.strain, axis=1)] if self.strain.size else []

    def select(self, count: int | None = None, fmax: float | None = None, keep: np.ndarray | None = None) -> "Modes":
        """The first ``count`` modes at or below ``fmax`` [Hz] among those where the mask ``keep`` is true."""
        keep = np.ones(self.frequency_hz.size, bool) if keep is None else np.asarray(keep, bool)
        if fmax is not None:
            keep = keep & (self.frequency_hz <= fmax)
        idx = np.flatnonzero(keep)[:count]

        def pick(t: tuple) -> tuple:
            return tuple(t[i] for i in idx) if t else t

        return replace(
            self,
            frequency_hz=self.frequency_hz[idx],
            damping_ratio=self.damping_ratio[idx],
            shapes=self.shapes[:, idx],
            energy=self.energy[idx],
            strain=self.strain[idx] if self.strain.size else self.strain,
            types=pick(self.types),
            whirl=pick(self.whirl),
        )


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


def stiffness_parts(lm: LinearModel, speed_rpm: float | None = None) -> dict[str, np.ndarray]:
    """The stiffness matrix split into parts whose sum is ``lm.K`` (module docstring): ``mesh <pair>``,
    ``bearing <name>``, ``mounts``, ``housing``, ``shaft <name>`` (flexible shafts) and ``driveline``; with
    ``speed_rpm`` the parts of ``lm.at_speed(speed_rpm)``'s stiffness (speed-dependent bearings at that speed)."""
    K = lm.K if speed_rpm is None else lm.at_speed(speed_rpm)[0]
    parts: dict[str, np.ndarray] = {}
    for name, m in lm.meshes.items():
        parts[f"mesh {name}"] = m.k * m.matrix()  # with the tilt terms of a sliced mesh
    for name, b in lm.bearings.items():
        Kb = b.K if speed_rpm is None else b.at_speed(speed_rpm)[0]
        parts[f"bearing {name}"] = b.B.T @ Kb @ b.B
    if lm.mounts:
        parts["mounts"] = sum(mt.H.T @ np.diag(mt.k) @ mt.H for mt in lm.mounts.values())
    driveline = lm.driveline if lm.driveline is not None else np.zeros_like(lm.K)
    rest = K - sum(parts.values(), driveline)
    elastic = {"housing": lm.blocks["housing"]} if "housing" in lm.blocks else {}
    elastic.update({f"shaft {s}": lm.blocks[s] for s in lm.shaft_bodies})
    for name, i in elastic.items():
        P = np.zeros_like(lm.K)
        P[np.ix_(i, i)] = rest[np.ix_(i, i)]
        parts[name] = P
        rest = rest - P
    # what is left outside the elastic bodies is round-off: every element of K is one of the parts above
    parts["driveline"] = driveline + rest
    return parts


def _coordinate_classes(lm: LinearModel) -> np.ndarray:
    """Index into :data:`MODE_TYPES` of every coordinate of ``lm``."""
    cls = np.full(lm.n, MODE_TYPES.index("torsional"))
    model, frame = lm.model, lm.frame
    for s in model.shafts:
        i = lm.blocks[s.name]
        axis = int(np.argmax(np.abs(spin_axis(model, frame, s.name))))
        for j, label in zip(i, (lm.labels[k] for k in i)):
            dof = label.split(".", 1)[1]
            if dof.startswith("q"):
                cls[j] = MODE_TYPES.index("shaft elastic")
            elif dof in ("ux", "uy", "uz"):
                cls[j] = MODE_TYPES.index("axial" if "xyz".index(dof[1]) == axis else "lateral")
            else:
                cls[j] = MODE_TYPES.index("torsional" if "xyz".index(dof[2]) == axis else "lateral")
    if "housing" in lm.blocks:
        for j in lm.blocks["housing"]:
            cls[j] = MODE_TYPES.index("housing rigid" if ".frame." in lm.labels[j] else "housing panel")
    return cls


def _whirl(lm: LinearModel, phi: np.ndarray) -> np.ndarray:
    """Orbit-sense measure in [-1, 1] of each mode (columns of ``phi``): +1 a circular forward whirl of
    every shaft, -1 backward, 0 planar motion (module docstring)."""
    model, frame = lm.model, lm.frame
    num = np.zeros(phi.shape[1])
    den = np.zeros(phi.shape[1])
    for s in model.shafts:
        ratio = lm.parts.ratios[s.name]
        e = spin_axis(model, frame, s.name)
        idx = {lm.labels[k].split(".", 1)[1]: k for k in lm.blocks[s.name]}
        for names in (("ux", "uy", "uz"), ("phx", "phy", "phz")):
            # a coordinate held by the drive (the input spin) is zero in every mode
            u = np.array([phi[idx[n]] if n in idx else np.zeros(phi.shape[1]) for n in names])
            weight = np.mean([lm.M[idx[n], idx[n]] for n in names if n in idx and lm.M[idx[n], idx[n]] > 0] or [0.0])
            u_perp = u - np.outer(e, e @ u)
            sense = np.imag(np.cross(u_perp.T, u_perp.conj().T)) @ e
            num += weight * np.sign(ratio) * sense
            den += weight * np.sum(np.abs(u_perp) ** 2, axis=0)
    return np.divide(num, den, out=np.zeros_like(num), where=den > 0)


def gearbox_modes(lm: LinearModel, speed: float = 0.0, n: int | None = None) -> Modes:
    """Modes of a linear model at the input speed ``speed`` [rad/s] (speed-dependent bearings at that speed):
    kinetic energy per shaft and housing, strain energy per mesh, bearing, mounts, housing and flexible shaft,
    mode type and whirl."""
    speed_rpm = speed * 30.0 / np.pi
    K, D = lm.at_speed(speed_rpm)
    md = complex_modes(lm.M, D, K, lm.blocks, n)
    phi = md.shapes
    parts = stiffness_parts(lm, speed_rpm)
    total = np.real(np.einsum("ik,ij,jk->k", phi.conj(), K, phi))
    strain = np.array([np.real(np.einsum("ik,ij,jk->k", phi.conj(), Kp, phi)) for Kp in parts.values()]).T
    strain = strain / np.maximum(total, 1e-300)[:, None]
    kinetic = np.real(phi.conj() * (lm.M @ phi))  # (n, k): each coordinate's share, summing to 1
    cls = _coordinate_classes(lm)
    per_class = np.array([kinetic[cls == c].sum(axis=0) for c in range(len(MODE_TYPES))])
    types = tuple(MODE_TYPES[c] for c in np.argmax(per_class, axis=0))
    w = _whirl(lm, phi)
    whirl = tuple(
        ("forward" if x > 0 else "backward") if t == "lateral" and speed != 0 and abs(x) >= WHIRL_THRESHOLD else ""
        for t, x in zip(types, w)
    )
    return replace(
        md, strain=strain.reshape(phi.shape[1], len(parts)), strain_parts=tuple(parts), types=types, whirl=whirl
    )


@dataclass(frozen=True)
class Crossing:
    """A mode met by a mesh harmonic: ``harmonic`` x the mesh order of ``mesh`` reaches the mode's
    frequency at ``rpm``."""

    mode: int
    frequency_hz: float
    mesh: str
    harmonic: int
    rpm: float


def mesh_crossings(
    lm: LinearModel, frequencies_hz: np.ndarray, rpm_range: tuple[float, float], harmonics: int = 3
) -> list[Crossing]:
    """Where the mesh harmonics ``h = 1 .. harmonics`` meet the natural frequencies inside ``rpm_range``
    (input speed): ``rpm = 60 f / (h order)``.

    Examples
    --------
    >>> from types import SimpleNamespace as NS
    >>> lm = NS(meshes={"m": NS(order=20.0)})
    >>> [round(c.rpm, 6) for c in mesh_crossings(lm, np.array([500.0]), (1000.0, 2000.0), 2)]
    [1500.0]
    """
    lo, hi = sorted(rpm_range)
    out = []
    for i, f in enumerate(np.asarray(frequencies_hz, float)):
        for name, m in lm.meshes.items():
            for h in range(1, harmonics + 1):
                rpm = 60.0 * f / (h * m.order)
                if lo <= rpm <= hi:
                    out.append(Crossing(i, float(f), name, h, float(rpm)))
    return out


def operating_range(model: GearboxModel, speed_rpm: float) -> tuple[float, float]:
    """Input-speed range [rpm] of the model's operating points, run-ups and drive, and ``speed_rpm``."""
    rpm = [speed_rpm, model.drive.speed_rpm] + [op.speed_rpm for op in model.operating_points]
    for ru in model.runups:
        rpm += [ru.from_rpm, ru.to_rpm]
    return float(min(rpm)), float(max(rpm))


def _share_groups(m: Modes) -> dict[str, np.ndarray]:
    """Strain-energy shares (k, ) summed over the meshes, the bearings, and each other part."""
    out: dict[str, np.ndarray] = {}
    for j, name in enumerate(m.strain_parts):
        key = "meshes" if name.startswith("mesh ") else "bearings" if name.startswith("bearing ") else name
        out[key] = out.get(key, 0.0) + m.strain[:, j]
    return out


@dataclass
class ModalResult:
    """Paper 000 Table 1: shafts on a rigid frame, mounted housing, whole gearbox; and for the whole
    gearbox the mode types, whirl, energy shares and the crossings with the mesh harmonics.

    ``housing`` is None for a rigid housing; ``coupled`` is then the same system as ``shafts``.
    ``mesh_harmonics`` are ``(label, frequency [Hz])`` at ``speed_rpm``; ``crossings`` those of the
    coupled modes with the mesh harmonics inside ``rpm_range``.
    """

    model_name: str
    speed_rpm: float
    torque: float
    shafts: Modes
    housing: Modes | None
    coupled: Modes
    notes: list[str] = field(default_factory=list)
    rpm_range: tuple[float, float] = (0.0, 0.0)
    mesh_harmonics: list[tuple[str, float]] = field(default_factory=list)
    crossings: list[Crossing] = field(default_factory=list)

    def near_harmonic(self) -> list[str]:
        """Per coupled mode: the mesh harmonic within :data:`NEAR_HARMONIC` of it at the speed, or ``""``."""
        out = []
        for f in self.coupled.frequency_hz:
            near = [(abs(fh - f) / f, lab) for lab, fh in self.mesh_harmonics if abs(fh - f) <= NEAR_HARMONIC * f]
            out.append(min(near)[1] if near else "")
        return out

    def describe(self) -> str:
        """The side-by-side table with damping ratios and each coupled mode's dominant subsystem, then the
        coupled modes' types, energy shares and crossings."""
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
        c = self.coupled
        if c.strain.size:
            groups = _share_groups(c)
            names = list(groups)
            width = {n: max(len(n), 9) + 2 for n in names}  # whole names: 'shaft drive' and 'shaft driven' differ late
            lines += [
                "",
                "Whole gearbox: mode type (largest kinetic-energy share), whirl, strain-energy shares [%], "
                f"mesh harmonic within {100 * NEAR_HARMONIC:g} % at {self.speed_rpm:g} rpm",
                f"{'nu':>3} {'f [Hz]':>9}  {'type':<14}{'whirl':<9}"
                + "".join(f"{n:>{width[n]}}" for n in names)
                + "  near",
            ]
            near = self.near_harmonic()
            for i in range(k):
                # a share that rounds to zero is printed as 0.0, also when round-off made it slightly negative
                pct = [100 * groups[n][i] for n in names]
                shares = "".join(f"{p if abs(p) >= 0.05 else 0.0:>{width[n]}.1f}" for n, p in zip(names, pct))
                lines.append(
                    f"{i + 1:>3} {c.frequency_hz[i]:>9.1f}  {c.types[i]:<14}{c.whirl[i] or '-':<9}{shares}  "
                    f"{near[i] or '-'}"
                )
            lo, hi = self.rpm_range
            lines += ["", f"Crossings of these modes with the mesh harmonics between {lo:g} and {hi:g} rpm:"]
            lines += [
                f"  mode {x.mode + 1} ({x.frequency_hz:.1f} Hz, {c.types[x.mode]}) x {x.mesh} {x.harmonic}x "
                f"at {x.rpm:.0f} rpm"
                for x in self.crossings
            ] or ["  none"]
        lines += self.notes
        return "\n".join(lines)

    def as_dict(self) -> dict:
        def d(m: Modes | None):
            if m is None:
                return None
            out = {
                "frequency_hz": m.frequency_hz.tolist(),
                "damping_ratio": m.damping_ratio.tolist(),
                "energy_fraction": {s: m.energy[:, j].tolist() for j, s in enumerate(m.subsystems)},
            }
            if m.strain.size:
                out["strain_energy_fraction"] = {s: m.strain[:, j].tolist() for j, s in enumerate(m.strain_parts)}
                out["type"] = list(m.types)
                out["whirl"] = list(m.whirl)
            return out

        whole = d(self.coupled)
        whole["near_mesh_harmonic"] = self.near_harmonic()
        return {
            "model": self.model_name,
            "speed_rpm": self.speed_rpm,
            "torque_Nm": self.torque,
            "shafts_rigid_frame": d(self.shafts),
            "housing_mounted": d(self.housing),
            "whole_gearbox": whole,
            "operating_range_rpm": list(self.rpm_range),
            "crossings": [
                {
                    "mode": x.mode + 1,
                    "frequency_Hz": x.frequency_hz,
                    "mesh": x.mesh,
                    "harmonic": x.harmonic,
                    "rpm": x.rpm,
                }
                for x in self.crossings
            ],
            "notes": self.notes,
        }


def modal_table(
    model: GearboxModel,
    speed_rpm: float | None = None,
    n: int | None = 10,
    torque: float | None = None,
    fmax: float | None = None,
    harmonics: int = 3,
) -> ModalResult:
    """Natural frequencies [Hz] and damping ratios of the three systems of paper 000, Table 1, with the
    coupled modes' types, whirl, energy shares and crossings with the mesh harmonics.

    Parameters
    ----------
    model : GearboxModel
    speed_rpm : float, optional
        Input speed for the gyroscopic terms [rpm]; default the model's drive speed.
    n : int, optional
        Modes per system (lowest natural frequencies), >= 1; None for all (at or below ``fmax``).
    torque : float, optional
        Output torque of the static state [N m]; default the model's load torque.
    fmax : float, optional
        Only modes at or below this natural frequency [Hz].
    harmonics : int
        Mesh harmonics for the crossings, >= 1.

    Examples
    --------
    >>> from mbs_gearbox.model import load
    >>> r = modal_table(load("models/quickstart.toml"), fmax=2000.0)   # doctest: +SKIP
    >>> print(r.describe())                                             # doctest: +SKIP
    """
    if n is not None and n < 1:
        raise ValueError(f"modes: the mode count must be >= 1, got {n}")
    if fmax is not None and not fmax > 0:
        raise ValueError(f"modes: fmax must be > 0 Hz, got {fmax}")
    if harmonics < 1:
        raise ValueError(f"modes: harmonics must be >= 1, got {harmonics}")
    speed_rpm = model.drive.speed_rpm if speed_rpm is None else float(speed_rpm)
    omega = speed_rpm * np.pi / 30.0
    rigid = linear_model(model, torque=torque, rigid_housing=True)
    shafts = gearbox_modes(rigid, omega).select(n, fmax)
    housing = None
    coupled = shafts
    notes = []
    lm = rigid
    if model.housing.flexible:
        lm = linear_model(model, torque=torque, prepared=rigid.prepared)
        M, D, K = lm.housing_mounted()
        housing = complex_modes(M, D, K, {"housing": np.arange(M.shape[0])}).select(n, fmax)
        coupled = gearbox_modes(lm, omega).select(n, fmax)
    else:
        notes.append("rigid housing: the whole gearbox is the shaft system on the rigid frame")
    rpm_range = operating_range(model, speed_rpm)
    mesh_h = [
        (f"{name} {h}x", h * m.order * speed_rpm / 60.0)
        for name, m in lm.meshes.items()
        for h in range(1, harmonics + 1)
    ]
    crossings = mesh_crossings(lm, coupled.frequency_hz, rpm_range, harmonics)
    return ModalResult(
        model.meta.name, speed_rpm, rigid.statics.torque, shafts, housing, coupled, notes, rpm_range, mesh_h, crossings
    )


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


#: most modes recorded per speed (the lowest, at or below the solver's maximum frequency)
RECORDED_MODES = 60
#: speeds at which a run-up or a harmonic sweep records its modes (evenly over its range)
RECORDED_SPEEDS = 9


def recorded_modes(lm: LinearModel, speeds_rpm, fmax_hz: float, count: int = RECORDED_MODES) -> RecordedModes:
    """The coupled modes at ``speeds_rpm`` [rpm] up to ``fmax_hz``, as a result records them."""
    speeds = [float(s) for s in np.atleast_1d(np.asarray(speeds_rpm, float))]
    per = [gearbox_modes(lm, s * np.pi / 30.0).select(count, fmax_hz) for s in speeds]
    return RecordedModes(
        tuple(speeds),
        float(fmax_hz),
        tuple(tuple(m.frequency_hz.tolist()) for m in per),
        tuple(m.types for m in per),
        tuple(m.whirl for m in per),
        tuple(tuple(m.damping_ratio.tolist()) for m in per),
    )


def modes_record(prepared, op: dict, rigid_housing: bool) -> tuple[str, dict[str, str]]:
    """Name and content of the metadata record ``modes`` of a time-domain result (``docs/recording.md``):
    the coupled modes at the operating point's speed, or at :data:`RECORDED_SPEEDS` speeds over a run-up's
    range, at or below the solver's ``max_frequency``. Where the gearbox cannot be linearised (no static
    state, a part the linear model does not support, any error on the way) the record says why instead, so
    that the run it belongs to goes on.

    Parameters
    ----------
    prepared : PreparedGearbox
        The one the run simulates.
    op : dict
        The run's ``operating_point`` (``kind`` ``"operating_point"`` with ``speed_rpm``, or ``"runup"``
        with ``from_rpm`` and ``to_rpm``).
    rigid_housing : bool
        The run's housing is rigid.

    Examples
    --------
    >>> from mbs_gearbox.parts import prepare
    >>> from mbs_gearbox.model import load
    >>> op = {"kind": "operating_point", "speed_rpm": 2000.0}
    >>> name, record = modes_record(prepare(load("models/quickstart.toml")), op, rigid_housing=True)  # doctest: +SKIP
    >>> name, RecordedModes.from_record(record).types[0][:2]                                    # doctest: +SKIP
    ('modes', ('axial', 'axial'))
    """
    model = prepared.model
    fmax = float(model.solver.max_frequency)
    if op.get("kind") == "runup":
        speeds = np.linspace(float(op["from_rpm"]), float(op["to_rpm"]), RECORDED_SPEEDS)
    else:
        speeds = np.array([float(op["speed_rpm"])])
    try:
        if prepared.statics is None:
            raise ValueError("no static state to linearise about")
        lm = linear_model(model, rigid_housing=rigid_housing, prepared=prepared)
        rec = recorded_modes(lm, speeds, fmax)
    except Exception as exc:  # the run is the product; its record says why it has no modes
        rec = RecordedModes(tuple(speeds.tolist()), fmax, (), (), (), (), note=f"no modes: {type(exc).__name__}: {exc}")
    return T.MODES_RECORD, rec.to_record()


def mesh_ste_record(prepared) -> tuple[str, dict[str, str]]:
    """Name and content of the metadata record ``mesh_ste`` (``docs/recording.md``): every mesh's static
    transmission error and mesh stiffness over one mesh cycle at its static force, as the force law reads its
    table (empty without a static state)."""
    import json

    out = {}
    statics = prepared.statics
    for pp in prepared.parts.pairs if statics is not None else ():
        table = pp.table
        F0 = float(np.clip(statics.mesh_forces[pp.name], table.load[0], table.load[-1]))
        out[pp.name] = {
            "position": np.asarray(table.position, float).tolist(),
            "ste_m": table.ste_at_load(F0).tolist(),
            "stiffness_N_per_m": table.stiffness_at_load(F0).tolist(),
            "static_force_N": F0,
        }
    return T.MESH_STE_RECORD, {T.MESH_STE_KEY: json.dumps(out)}


def run_records(prepared, op: dict, rigid_housing: bool) -> dict[str, dict[str, str]]:
    """The metadata records a time-domain result adds for its report: ``modes`` (:func:`modes_record`) and
    ``mesh_ste`` (:func:`mesh_ste_record`), by name."""
    return dict([modes_record(prepared, op, rigid_housing), mesh_ste_record(prepared)])
