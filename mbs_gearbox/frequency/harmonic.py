"""Steady-state harmonic response of the linearised gearbox over a speed sweep (seed paper 000,
eqs. (12)-(19), (21)-(22)).

Excitation lines, each an order of the input speed (or a fixed frequency):

* transmission error of every mesh ``z``, harmonics ``k = 1..K`` of the mesh order: the Fourier series
  ``Delta_z(t) = sum_k C_k cos(k w_z t) + S_k sin(k w_z t)`` of the mesh position, complex amplitude
  ``Delta_zk = C_k - i S_k`` (eq. 13). Which series: as in the time domain (``mbs.assembly``), the
  fluctuation of the STE table at the static mesh force about its mean (``transmission_error.mode =
  'add'``, with the model's ``gear_pairs.transmission_error`` series added when given) or the series
  alone (``mode = 'replace'``). Force ``f = (k_z + i w b_z) Delta_zk D_z`` (eq. 17);
* gear eccentricities (an added transmission error ``e sin(theta_gear + phi)`` at the order of the
  gear's shaft) and shaft imbalances (``m e Omega_s^2`` rotating with the shaft) at the shaft orders;
* harmonic forces of ``excitations.harmonic_force`` (orders of the input speed or fixed frequencies);
* Maxwell pressures of ``excitations.maxwell_pressure`` on the housing's stator region: the generalised
  force of the distributed surface load (:func:`mbs_gearbox.parts.housing.pressure_load`) per order.

Every excitation has its own line (its own label, so contributions can be ranked: imbalance, each TE harmonic,
eccentricity, ripple, harmonic forces, Maxwell pressure). A total (:attr:`HarmonicResult.erp_upper`) adds the
lines of one frequency coherently and different frequencies incoherently. Per line and speed
``x = Z^-1 f`` with ``Z = K - w^2 M + i w (D + Omega G1)`` (eqs. 15-16), solved densely (batched over
the speeds): the reduced system has a few hundred coordinates at most, so one batched LU per line is
faster than a modal projection and exact. Results per line: peak amplitudes of the dynamic mesh force
``(k + i w b)(D q - Delta)``, of the bearing loads on the outer rings and of the mount forces, the face
normal velocities ``v = i w S q`` of the housing surface and the ERP ``1/2 rho c sigma sum_e A_e |v_e|^2``
(paper 001, eq. 5; paper 000, eqs. 21-22 with peak amplitudes, ``sigma = 1``). The upper effective
estimate (eq. 19) of a quantity is ``sqrt(sum over lines |a|^2)``; its ERP is the sum of the lines' ERPs.

MCAP layout (:meth:`HarmonicResult.write_mcap`): the log time of every message is the **input speed in
rpm read as seconds** (1 s = 1 rpm; speeds must be > 0 and are sorted ascending). Topics, all
``SampleBlock`` groups of :mod:`mbs_gearbox.record`, peak amplitudes:

* ``/harmonic/erp`` channels ``<line>`` and ``upper`` [W];
  ``/harmonic/erp_level`` the same in dB re 1 pW;
* ``/harmonic/mesh/<pair>/force_amplitude`` channels ``<line>``, ``upper`` [N];
* ``/harmonic/bearing/<name>/force_amplitude`` channels ``<line>.Fx|Fy|Fz`` and ``upper.Fx|Fy|Fz`` [N]
  (load on the outer ring, gearbox coordinates);
* ``/harmonic/mount/<name>/force_amplitude`` channels like the bearings' [N];
* ``/harmonic/frequency`` channels ``<line>`` [Hz]: the excitation frequency of each line.

Metadata ``run`` (model hash, torque, lines with their orders) and ``harmonic`` (``speed_axis =
"log time [s] = input speed [rpm]"``); attachments ``model.toml`` and, with a flexible housing,
``housing_surface.npz`` (``parts.housing.surface_arrays``).
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mbs_gearbox.analysis.surface import C_AIR, RHO_AIR, erp, power_level
from mbs_gearbox.frequency.linear_model import LinearModel, linear_model, spin_axis
from mbs_gearbox.frequency.modes import RECORDED_SPEEDS, recorded_modes
from mbs_gearbox.gears import moment_harmonics
from mbs_gearbox.model import GearboxModel
from mbs_gearbox.parts import constant_stiffness_table
from mbs_gearbox.parts.housing import HousingPart, pressure_load
from mbs_gearbox.record.modes import RecordedModes
from mbs_gearbox.threads import one_blas_thread

#: default number of transmission-error harmonics per mesh (paper 000 uses three)
DEFAULT_HARMONICS = 3


@dataclass
class Line:
    """One excitation line: ``f(w) = f0 + i w f1 + w^2 f2`` (w = line frequency, Omega = input speed;
    the ``w^2`` term is ``Omega_s^2`` of an imbalance, stored per ``Omega^2``), the kinematic
    transmission error ``te[z]`` of each mesh at this line (complex amplitude, m) and the tilting-moment
    fluctuation ``tm[z]`` of a sliced mesh along its loaded path (complex amplitude, N m)."""

    name: str
    order: float = 0.0  # of the input speed; 0 for a fixed-frequency line
    frequency: float = 0.0  # [Hz] for a fixed-frequency line
    f0: np.ndarray | None = None
    f2: np.ndarray | None = None  # per input speed squared
    te: dict[str, complex] = field(default_factory=dict)
    tm: dict[str, complex] = field(default_factory=dict)

    def omega(self, speed: np.ndarray) -> np.ndarray:
        return self.order * speed if self.order else np.full_like(speed, 2 * np.pi * self.frequency)


def parse_speeds(text: str) -> np.ndarray:
    """Speeds [rpm] from the CLI form ``FROM:TO:STEP`` (``TO`` included when on the grid) or a comma list.

    Examples
    --------
    >>> parse_speeds("1000:2000:250").tolist()
    [1000.0, 1250.0, 1500.0, 1750.0, 2000.0]
    >>> parse_speeds("800, 2000,3500").tolist()
    [800.0, 2000.0, 3500.0]
    """
    if ":" not in text:
        try:
            v = np.array([float(x) for x in text.split(",") if x.strip()])
        except ValueError:
            raise ValueError(f"--speeds: give FROM:TO:STEP or a comma list of speeds in rpm, got {text!r}") from None
        if v.size == 0 or not np.all(np.isfinite(v) & (v > 0)):
            raise ValueError(f"--speeds: every speed must be a finite number > 0 rpm, got {text!r}")
        return v
    try:
        lo, hi, step = (float(v) for v in text.split(":"))
    except ValueError:
        raise ValueError(f"--speeds: a range is FROM:TO:STEP in rpm (three numbers), got {text!r}") from None
    if not (0 < lo <= hi and step > 0):
        raise ValueError(f"--speeds: a range needs 0 < FROM <= TO and STEP > 0 rpm, got {text!r}")
    n = int(math.floor((hi - lo) / step + 1e-9)) + 1
    return lo + step * np.arange(n)


def line_label(name: str) -> str:
    """The reader's label of an excitation line: ``"mesh.h2"`` -> ``"mesh 2x"``.

    Examples
    --------
    >>> [line_label(n) for n in ("mesh.h1", "ecc_pinion", "imbalance_input", "mesh.h2+ecc_pinion")]
    ['mesh 1x', 'eccentricity pinion', 'imbalance input', 'mesh 2x + eccentricity pinion']
    >>> line_label("ripple_input@6")
    'torque ripple input order 6'
    """
    out = []
    for part in name.split("+"):
        head, dot, tail = part.rpartition(".h")
        if dot and tail.isdigit():
            out.append(f"{head} {tail}x")
        elif part.startswith("ecc_"):
            out.append(f"eccentricity {part[4:]}")
        elif part.startswith("imbalance_"):
            out.append(f"imbalance {part[10:]}")
        elif part.startswith("ripple_"):
            shaft, _, order = part[7:].partition("@")
            out.append(f"torque ripple {shaft} order {order}")
        else:
            out.append(part.replace("@", " at "))
    return " + ".join(out)


def fourier_coefficients(values: np.ndarray, harmonics: int) -> tuple[np.ndarray, np.ndarray]:
    """``C_k, S_k`` (k = 1..harmonics) of a periodic signal sampled uniformly over one period.

    Examples
    --------
    >>> p = np.arange(32) / 32
    >>> C, S = fourier_coefficients(1 + 2 * np.cos(2 * np.pi * p) + 0.5 * np.sin(4 * np.pi * p), 2)
    >>> (np.round(C, 12) + 0.0).tolist(), (np.round(S, 12) + 0.0).tolist()
    ([2.0, 0.0], [0.0, 0.5])
    """
    v = np.asarray(values, float)
    n = v.size
    if harmonics >= n / 2:
        raise ValueError(f"harmonics must be < {n / 2} for {n} samples per period, got {harmonics}")
    c = np.fft.rfft(v) * 2 / n
    return c.real[1 : harmonics + 1].copy(), -c.imag[1 : harmonics + 1].copy()


def te_harmonics(lm: LinearModel, harmonics: int = DEFAULT_HARMONICS) -> dict[str, np.ndarray]:
    """Complex TE amplitudes ``Delta_zk`` (k = 1..harmonics) of every mesh [m], see the module doc."""
    out = {}
    for pp in lm.parts.pairs:
        series = pp.pair.transmission_error
        table = pp.table
        if series.mode == "replace":
            table = constant_stiffness_table(pp.mesh_stiffness(), (), pp.table.load, len(pp.table.position))
        F0 = lm.meshes[pp.name].static_force
        F0 = float(np.clip(F0, table.load[0], table.load[-1]))
        C, S = fourier_coefficients(table.ste_at_load(F0), harmonics)
        if series.active:
            for k, s in enumerate(series.sine[:harmonics]):
                S[k] += s
            for k, c in enumerate(series.cosine[:harmonics]):
                C[k] += c
        out[pp.name] = C - 1j * S
    return out


def moment_fluctuations(lm: LinearModel, harmonics: int = DEFAULT_HARMONICS) -> dict[str, np.ndarray]:
    """Complex amplitudes (k = 1..harmonics) of the tilting moment of every sliced mesh along its loaded path
    [N m] (:func:`mbs_gearbox.gears.moment_harmonics` at the static force): the moment a helical mesh's contact
    lines put on the gears as they sweep across the face."""
    out = {}
    for pp in lm.parts.pairs:
        m = lm.meshes[pp.name]
        if m.Dz is not None:
            out[pp.name] = moment_harmonics(pp.table, pp.slices, m.static_force, harmonics)
    return out


def _rotating(sign: float, axis: np.ndarray = np.array([0.0, 0.0, 1.0])) -> np.ndarray:
    """Complex amplitude per ``e^{i s phi}`` of the unit force ``e1 cos(s W t + phi) + e2 sin(s W t + phi)``
    rotating about ``axis`` (simulation frame): ``e1 - i s e2`` with ``e1 = x`` (the body x axis at zero
    spin, as the time domain's body-fixed imbalance) and ``e2 = axis x e1``; [1, -i s, 0] for z shafts."""
    e1 = np.array([1.0, 0.0, 0.0])
    return e1 - 1j * sign * np.cross(axis, e1)


def excitation_lines(lm: LinearModel, harmonics: int = DEFAULT_HARMONICS) -> list[Line]:
    """All excitation lines of the model, one per excitation and harmonic (lines of equal frequency stay apart;
    :func:`coherent_groups` says which to add for a total)."""
    model, frame = lm.model, lm.frame
    n = lm.n
    lines: list[Line] = []

    def line(name: str, order: float = 0.0, frequency: float = 0.0) -> Line:
        # one line per excitation (so contributions can be ranked); only the same excitation, e.g. an eccentric
        # gear in two meshes, adds into one line
        for ln in lines:
            if ln.name == name:
                return ln
        ln = Line(name, order, frequency, np.zeros(n, complex), np.zeros(n, complex))
        lines.append(ln)
        return ln

    moments = moment_fluctuations(lm, harmonics)
    for name, amp in te_harmonics(lm, harmonics).items():
        for k, a in enumerate(amp, start=1):
            m = moments[name][k - 1] if name in moments else 0.0
            if a != 0 or m != 0:
                ln = line(f"{name}.h{k}", order=k * lm.meshes[name].order)
                ln.te[name] = ln.te.get(name, 0) + a
                if m != 0:
                    ln.tm[name] = ln.tm.get(name, 0) + m
    ratios = lm.parts.ratios
    for e in model.excitations.eccentricity:
        g = model.gear(e.gear)
        r = ratios[g.shaft]
        s = 1.0 if r > 0 else -1.0
        for pp in lm.parts.pairs:
            if g.name in (pp.pair.driving, pp.pair.driven):
                ln = line(f"ecc_{g.name}", order=abs(r))
                # e sin(s W t + phi) = Re(-i s e^{i s phi} e^{i W t})
                ln.te[pp.name] = ln.te.get(pp.name, 0) - 1j * s * e.amplitude * np.exp(
                    1j * s * math.radians(e.phase_deg)
                )
    for im in model.excitations.imbalance:
        r = ratios[im.shaft]
        s = 1.0 if r > 0 else -1.0
        p = frame.to_sim(model.shaft(im.shaft).point(im.axial_position))
        T = lm.shaft_point(im.shaft, p)
        f = (
            im.mass_radius
            * r
            * r
            * _rotating(s, spin_axis(model, frame, im.shaft))
            * np.exp(1j * s * math.radians(im.phase_deg))
        )
        ln = line(f"imbalance_{im.shaft}", order=abs(r))
        ln.f2 = ln.f2 + T[:3].T @ f
    for rp in model.excitations.torque_ripple:
        # a motor's ripple acts on its rotor, where it has one; on a kinematic drive's shaft it is absorbed
        on_rotor = rp.shaft == model.drive.shaft and "motor" in lm.blocks
        if rp.shaft == model.drive.shaft and model.drive.kind == "kinematic":
            continue
        e = np.zeros(n)
        if on_rotor:
            e[lm.blocks["motor"][0]] = 1.0
        else:
            axis = int(np.argmax(np.abs(spin_axis(model, frame, rp.shaft))))
            e[lm.blocks[rp.shaft][3 + axis]] = 1.0
        phases = rp.phases_deg or (0.0,) * len(rp.orders)
        for o, a, ph in zip(rp.orders, rp.amplitudes, phases):
            # A sin(o theta + phi), theta = r W t, s = sign(r): Re(-i s A e^{i s phi} e^{i o |r| W t})
            r = ratios[rp.shaft]
            s = 1.0 if r > 0 else -1.0
            ln = line(f"ripple_{rp.shaft}@{o:g}", order=abs(o * r))
            ln.f0 = ln.f0 + e * (-1j * s * a * np.exp(1j * s * math.radians(ph)))
    for hf in model.excitations.harmonic_force:
        d = frame.to_sim(hf.direction)
        d = d / np.linalg.norm(d)
        if hf.shaft:
            T = lm.shaft_point(hf.shaft, frame.to_sim(model.shaft(hf.shaft).point(hf.axial_position)))[:3]
        elif lm.housing is not None:
            from mbs_gearbox.flex.checks import reduced_system

            b = reduced_system(lm.housing)[2]
            j = lm.housing.points[hf.point]
            T = np.zeros((3, n))
            T[:, lm.blocks["housing"]] = b[3 * j : 3 * j + 3]
        else:
            continue
        phases = hf.phases_deg or (0.0,) * len(hf.amplitudes)
        keys = hf.orders or hf.frequencies
        for key, a, ph in zip(keys, hf.amplitudes, phases):
            # A sin(w t + phi) = Re(-i A e^{i phi} e^{i w t})
            ln = line(f"{hf.name}@{key:g}", **({"order": key} if hf.orders else {"frequency": key}))
            ln.f0 = ln.f0 + T.T @ (d * (-1j * a * np.exp(1j * math.radians(ph))))
    if lm.housing is not None and model.excitations.maxwell_pressure:
        part = HousingPart(None, lm.housing, lm.housing_centre, False)
        for mp in model.excitations.maxwell_pressure:
            g = np.zeros(n)
            g[lm.blocks["housing"]] = pressure_load(part, frame, model, mp)
            phases = mp.phases_deg or (0.0,) * len(mp.orders)
            for o, a, ph in zip(mp.orders, mp.pressures, phases):
                # P sin(o theta + phi): Re(-i P e^{i phi} e^{i o W t})
                ln = line(f"{mp.name}@{o:g}", order=o)
                ln.f0 = ln.f0 + g * (-1j * a * np.exp(1j * math.radians(ph)))
    return lines


def coherent_groups(orders: np.ndarray, frequencies: np.ndarray) -> list[np.ndarray]:
    """Indices of the lines that share one excitation frequency at every speed (equal order of the input speed,
    or equal fixed frequency): their responses add coherently in a total.

    Examples
    --------
    >>> [g.tolist() for g in coherent_groups(np.array([1.0, 10.0, 1.0, 0.0]), np.array([0.0, 0.0, 0.0, 50.0]))]
    [[0, 2], [1], [3]]
    """
    groups: list[list[int]] = []
    keys: list[tuple[float, float]] = []
    for i, (o, f) in enumerate(zip(orders, frequencies)):
        for k, (ko, kf) in zip(groups, keys):
            if math.isclose(o, ko, rel_tol=1e-12, abs_tol=0.0) and math.isclose(f, kf, rel_tol=1e-12):
                k.append(i)
                break
        else:
            groups.append([i])
            keys.append((float(o), float(f)))
    return [np.array(g) for g in groups]


@dataclass
class HarmonicResult:
    """Peak amplitudes over the speed sweep (axis 0 = line, axis 1 = speed).

    Attributes
    ----------
    speeds_rpm : (s,)
    lines : list of str; orders : (l,) orders of the input speed (0 = fixed frequency)
    frequency_hz : (l, s) excitation frequency of each line
    mesh_force : dict pair -> (l, s) dynamic mesh force amplitude [N]
    bearing_force : dict bearing -> (l, s, 3) load on the outer ring, gearbox axes [N]
    mount_force : dict mount -> (l, s, 3) [N]
    face_velocity : (l, s, faces) normal-velocity amplitude [m/s] (empty with a rigid housing)
    erp : (l, s) [W]
    areas : (faces,) [m^2]
    erp_total : (s,) ERP of all lines, those of one frequency added coherently [W] (None: the sum of ``erp``)
    """

    model: GearboxModel
    torque: float
    speeds_rpm: np.ndarray
    lines: list[str]
    orders: np.ndarray
    frequency_hz: np.ndarray
    mesh_force: dict[str, np.ndarray]
    bearing_force: dict[str, np.ndarray]
    mount_force: dict[str, np.ndarray]
    face_velocity: np.ndarray
    erp: np.ndarray
    areas: np.ndarray
    surface: dict | None = None
    timing: dict = field(default_factory=dict)
    outputs: list[str] = field(default_factory=list)
    modes: RecordedModes | None = None
    erp_total: np.ndarray | None = None

    @staticmethod
    def upper(a: np.ndarray) -> np.ndarray:
        """Upper effective estimate over the lines (paper 000, eq. 19): ``sqrt(sum_lines |a|^2)``."""
        return np.sqrt(np.sum(np.abs(a) ** 2, axis=0))

    @property
    def erp_upper(self) -> np.ndarray:
        """ERP of all lines together [W]: lines at one frequency (:func:`coherent_groups`) add their face
        velocities coherently, different frequencies their ERPs (the upper effective estimate, eq. 19)."""
        return self.erp.sum(axis=0) if self.erp_total is None else self.erp_total

    def power_density(
        self, speed_index: int, line: int | None = None, rho: float = RHO_AIR, c: float = C_AIR
    ) -> np.ndarray:
        """Acoustic power density per face ``1/2 rho c |v|^2`` [W/m^2] (paper 000, eq. 21, sigma = 1)
        of one line, or of the upper estimate (``line=None``), at one speed."""
        v = self.face_velocity[:, speed_index]
        v2 = np.sum(v**2, axis=0) if line is None else v[line] ** 2
        return 0.5 * rho * c * v2

    def describe(self) -> str:
        i = int(np.argmax(self.erp_upper)) if self.erp.size else 0
        s = [
            f"harmonic sweep of {self.model.meta.name!r}: {len(self.speeds_rpm)} speeds "
            f"{self.speeds_rpm[0]:g}-{self.speeds_rpm[-1]:g} rpm, output torque {self.torque:g} N m, "
            f"{len(self.lines)} lines ({', '.join(line_label(ln) for ln in self.lines)})"
        ]
        if self.erp.size and self.face_velocity.size:
            s.append(
                f"largest ERP (upper estimate) {power_level(self.erp_upper[i]):.1f} dB re 1 pW at "
                f"{self.speeds_rpm[i]:g} rpm"
            )
        for name, f in self.bearing_force.items():
            u = np.linalg.norm(self.upper(f), axis=-1)
            j = int(np.argmax(u))
            s.append(
                f"bearing {name}: largest force amplitude (upper estimate) {u[j]:.2f} N at {self.speeds_rpm[j]:g} rpm"
            )
        if self.timing:
            s.append("timing: " + ", ".join(f"{k} {v:.3g} s" for k, v in self.timing.items()))
        s += [f"wrote {o}" for o in self.outputs]
        return "\n".join(s)

    def write_mcap(self, path: str | Path) -> Path:
        """Write the sweep to MCAP (layout in the module docstring)."""
        from mbs_gearbox.record import Recorder, run_metadata
        from mbs_gearbox.record import topics as T

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        t = self.speeds_rpm.astype(float)
        md = run_metadata(
            self.model.sha256,
            0.0,
            {
                "kind": "harmonic_sweep",
                "torque": self.torque,
                "from_rpm": float(t[0]),
                "to_rpm": float(t[-1]),
                "speeds": len(t),
            },
            status="completed",
            housing="flexible" if self.face_velocity.size else "rigid",
        )
        att = {"model.toml": (self.model.text or "").encode()}
        if self.surface is not None:
            import io

            buf = io.BytesIO()
            np.savez(buf, **self.surface)
            att["housing_surface.npz"] = buf.getvalue()
        rec = Recorder().open(path, md, att)
        if self.modes is not None:
            rec.add_metadata(T.MODES_RECORD, self.modes.to_record())
        rec.add_metadata(
            "harmonic",
            {
                "speed_axis": "log time [s] = input speed [rpm]",
                "lines": json.dumps(self.lines),
                "orders": json.dumps(self.orders.tolist()),
                "amplitudes": "peak",
            },
        )
        names = list(self.lines)

        def group(topic, channels, units, values, desc):
            rec.add_group(topic, channels, units, desc, preview_rate=None)
            rec.append(topic, t, np.asarray(values, float))

        group("/harmonic/frequency", names, ["Hz"] * len(names), self.frequency_hz.T, "excitation frequency per line")
        if self.face_velocity.size:
            e = np.vstack((self.erp, self.erp_upper)).T
            group(
                "/harmonic/erp",
                names + ["upper"],
                ["W"] * (len(names) + 1),
                e,
                "equivalent radiated power per line and of the upper effective estimate (sigma = 1)",
            )
            group(
                "/harmonic/erp_level",
                names + ["upper"],
                ["dB re 1 pW"] * (len(names) + 1),
                power_level(e),
                "ERP level per line and of the upper effective estimate",
            )
        for name, f in self.mesh_force.items():
            group(
                f"/harmonic/mesh/{name}/force_amplitude",
                names + ["upper"],
                ["N"] * (len(names) + 1),
                np.vstack((f, self.upper(f))).T,
                f"dynamic mesh force amplitude of {name}",
            )
        for kind, data in (("bearing", self.bearing_force), ("mount", self.mount_force)):
            for name, f in data.items():
                ch = [f"{ln}.F{a}" for ln in names + ["upper"] for a in "xyz"]
                v = np.concatenate((f, self.upper(f)[None]), axis=0)  # (l+1, s, 3)
                group(
                    f"/harmonic/{kind}/{name}/force_amplitude",
                    ch,
                    ["N"] * len(ch),
                    v.transpose(1, 0, 2).reshape(len(t), -1),
                    f"{kind} {name}: force amplitude per line and direction (gearbox axes)",
                )
        rec.close()
        self.outputs.append(str(path))
        return path

    def write_csv(self, path: str | Path) -> Path:
        """One row per speed: the upper-estimate ERP [W and dB re 1 pW], and per line the excitation
        frequency [Hz], the ERP [dB re 1 pW], every mesh force and bearing-force magnitude [N]."""
        import csv

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        labels = [line_label(ln) for ln in self.lines]
        head = ["speed [rpm]"]
        cols: list[np.ndarray] = [self.speeds_rpm]
        if self.face_velocity.size:
            head += ["ERP upper [W]", "ERP upper [dB re 1 pW]"]
            cols += [self.erp_upper, power_level(self.erp_upper)]
        for i, lab in enumerate(labels):
            head.append(f"{lab}: frequency [Hz]")
            cols.append(self.frequency_hz[i])
            if self.face_velocity.size:
                head.append(f"{lab}: ERP [dB re 1 pW]")
                cols.append(power_level(np.maximum(self.erp[i], 1e-300)))
            for name, f in self.mesh_force.items():
                head.append(f"{lab}: mesh {name} force [N]")
                cols.append(f[i])
            for name, f in self.bearing_force.items():
                head.append(f"{lab}: bearing {name} |F| [N]")
                cols.append(np.linalg.norm(f[i], axis=-1))
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(head)
            for row in np.column_stack(cols):
                w.writerow([f"{x:.6g}" for x in row])
        self.outputs.append(str(path))
        return path

    def plot(self, directory: str | Path) -> list[Path]:
        """PNG figures: ERP per line and upper estimate vs rpm; bearing-force amplitudes vs rpm."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        out = []
        if self.face_velocity.size:
            fig, ax = plt.subplots(figsize=(8, 4.5))
            for i, ln in enumerate(self.lines):
                ax.plot(self.speeds_rpm, power_level(self.erp[i]), lw=1, marker=".", label=line_label(ln))
            ax.plot(self.speeds_rpm, power_level(self.erp_upper), "k", lw=2, label="upper estimate")
            ax.set(
                xlabel="input speed [rpm]",
                ylabel="ERP [dB re 1 pW]",
                title=f"{self.model.meta.name}: ERP, {self.torque:g} N m",
            )
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
            p = directory / "harmonic_erp.png"
            fig.savefig(p, dpi=120, bbox_inches="tight")
            plt.close(fig)
            out.append(p)
        nb = len(self.bearing_force)
        if nb:
            fig, axes = plt.subplots(nb, 1, figsize=(8, 2.2 * nb), sharex=True, squeeze=False)
            for ax, (name, f) in zip(axes[:, 0], self.bearing_force.items()):
                for i, ln in enumerate(self.lines):
                    ax.semilogy(self.speeds_rpm, np.linalg.norm(f[i], axis=-1), lw=1, marker=".", label=line_label(ln))
                ax.semilogy(self.speeds_rpm, np.linalg.norm(self.upper(f), axis=-1), "k", lw=2, label="upper")
                ax.set_ylabel(f"{name}\n|F| [N]", fontsize=8)
                ax.grid(alpha=0.3)
            axes[0, 0].legend(fontsize=6, ncol=3)
            axes[-1, 0].set_xlabel("input speed [rpm]")
            p = directory / "harmonic_bearing_forces.png"
            fig.savefig(p, dpi=120, bbox_inches="tight")
            plt.close(fig)
            out.append(p)
        self.outputs += [str(p) for p in out]
        return out


def face_velocity(lm: LinearModel, x: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Complex normal-velocity amplitudes ``i w S x`` of the housing faces [m/s].

    ``x`` (..., n) coordinate amplitudes at the angular frequencies ``omega`` (...,) [rad/s]; returns
    (..., faces). Positive = outward (the normals of ``parts.housing.surface_arrays``).
    """
    if lm.surface is None:
        raise ValueError("the linear model has no flexible housing surface (rigid housing)")
    return 1j * np.asarray(omega)[..., None] * (np.asarray(x) @ lm.surface.S.T)


def solve_lines(lm: LinearModel, lines: list[Line], speeds: np.ndarray) -> list[np.ndarray]:
    """Complex coordinate amplitudes ``x`` (s, n) of every line at the input speeds [rad/s]."""
    with one_blas_thread():
        return _solve_lines(lm, lines, speeds)


def stiffness_damping(lm: LinearModel, speeds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``K`` and ``D + Omega G1`` (s, n, n) at the input speeds [rad/s]; speed-dependent bearings at each."""
    if not any(b.table is not None for b in lm.bearings.values()):
        return lm.K[None], lm.D[None] + speeds[:, None, None] * lm.G1[None]
    pairs = [lm.at_speed(s * 30.0 / np.pi) for s in speeds]
    return np.array([k for k, _ in pairs]), np.array([d for _, d in pairs])


def _solve_lines(lm: LinearModel, lines: list[Line], speeds: np.ndarray) -> list[np.ndarray]:
    out = []
    Dmesh = {k: m.D for k, m in lm.meshes.items()}
    Ks, Ds = stiffness_damping(lm, speeds)
    for ln in lines:
        w = ln.omega(speeds)
        f = ln.f0[None, :] + (speeds**2)[:, None] * ln.f2[None, :]
        for name, a in ln.te.items():
            m = lm.meshes[name]
            f = f + ((m.k + 1j * w * m.c) * a)[:, None] * Dmesh[name][None, :]
            if m.Dz is not None:  # f = -(F D + M Dz) with F, M of the slices along the loaded path
                r = m.c / m.k
                f = f + ((m.k1 * (1.0 + 1j * w * r)) * a - ln.tm.get(name, 0.0))[:, None] * m.Dz[None, :]
        Z = -(w**2)[:, None, None] * lm.M[None] + (Ks + 1j * w[:, None, None] * Ds)
        out.append(np.linalg.solve(Z, f[..., None])[..., 0])
    return out


def harmonic_sweep(
    model: GearboxModel,
    speeds_rpm,
    torque: float | None = None,
    output: str | Path | None = None,
    plot_dir: str | Path | None = None,
    harmonics: int = DEFAULT_HARMONICS,
    rigid_housing: bool = False,
    lm: LinearModel | None = None,
    rho: float = RHO_AIR,
    c: float = C_AIR,
) -> HarmonicResult:
    """Steady-state response to all excitation lines at every speed of a sweep.

    Parameters
    ----------
    model : GearboxModel
    speeds_rpm : array_like
        Input speeds [rpm], > 0 (sorted ascending in the result).
    torque : float, optional
        Output torque of the static state [N m]; default the model's load torque.
    output : path, optional
        MCAP file to write (layout in the module docstring).
    plot_dir : path, optional
        Directory for ``harmonic_erp.png`` and ``harmonic_bearing_forces.png``.
    harmonics : int
        TE harmonics per mesh, >= 1.
    rigid_housing : bool
    lm : LinearModel, optional
        A prebuilt linear model (then ``torque`` and ``rigid_housing`` are ignored).

    Examples
    --------
    >>> from mbs_gearbox.model import load
    >>> r = harmonic_sweep(load("models/quickstart.toml"), np.arange(500, 5001, 500))   # doctest: +SKIP
    >>> print(r.describe())                                                           # doctest: +SKIP
    """
    t0 = time.perf_counter()
    speeds_rpm = np.sort(np.atleast_1d(np.asarray(speeds_rpm, float)))
    if speeds_rpm.size == 0 or np.any(speeds_rpm <= 0):
        raise ValueError("speeds_rpm must hold at least one speed, all > 0 rpm")
    if harmonics < 1:
        raise ValueError(f"harmonics must be >= 1, got {harmonics}")
    lm = lm or linear_model(model, torque=torque, rigid_housing=rigid_housing)
    t1 = time.perf_counter()
    lines = excitation_lines(lm, harmonics)
    speeds = speeds_rpm * np.pi / 30.0
    xs = solve_lines(lm, lines, speeds)
    t2 = time.perf_counter()
    nl, ns = len(lines), len(speeds)
    w = np.array([ln.omega(speeds) for ln in lines]).reshape(nl, ns)
    mesh_force = {}
    for name, m in lm.meshes.items():
        a = np.array([ln.te.get(name, 0.0) for ln in lines])[:, None]
        F = (m.k + 1j * w * m.c) * (np.array([x @ m.D for x in xs]).reshape(nl, ns) - a)
        if m.Dz is not None:
            F = F + m.k1 * (1.0 + 1j * w * m.c / m.k) * np.array([x @ m.Dz for x in xs]).reshape(nl, ns)
        mesh_force[name] = np.abs(F)
    bearing_force = {}
    for name, b in lm.bearings.items():
        kc = [b.at_speed(s) for s in speeds_rpm]
        Kb, Cb = np.array([k for k, _ in kc]), np.array([c for _, c in kc])
        f = np.array(
            [((Kb + 1j * wl[:, None, None] * Cb) @ (x @ b.B.T)[..., None])[..., :3, 0] for x, wl in zip(xs, w)]
        ).reshape(nl, ns, 3)
        bearing_force[name] = np.abs(f @ b.to_gearbox.T)
    mount_force = {}
    R = lm.frame.rotation
    for name, mt in lm.mounts.items():
        u = np.array([x @ mt.H.T for x in xs]).reshape(nl, ns, 3)
        mount_force[name] = np.abs((mt.k + 1j * w[..., None] * mt.c) * u) @ np.abs(R)
    if lm.surface is not None:
        vc = np.array([face_velocity(lm, x, wl) for x, wl in zip(xs, w)]).reshape(nl, ns, -1)
        v = np.abs(vc)
        e = np.array([erp(v[i], lm.surface.areas, rho=rho, c=c) for i in range(nl)]).reshape(nl, ns)
        groups = coherent_groups(np.array([ln.order for ln in lines]), np.array([ln.frequency for ln in lines]))
        total = sum(erp(np.abs(vc[g].sum(axis=0)), lm.surface.areas, rho=rho, c=c) for g in groups)
        areas, surface = lm.surface.areas, lm.surface.arrays
    else:
        v, e, areas, surface = np.zeros((nl, ns, 0)), np.zeros((nl, ns)), np.zeros(0), None
        total = np.zeros(ns)
    t3 = time.perf_counter()
    res = HarmonicResult(
        model,
        lm.statics.torque,
        speeds_rpm,
        [ln.name for ln in lines],
        np.array([ln.order for ln in lines]),
        w / (2 * np.pi),
        mesh_force,
        bearing_force,
        mount_force,
        v,
        e,
        areas,
        surface,
        {"linear_model": t1 - t0, "solve": t2 - t1, "post": t3 - t2},
        erp_total=np.asarray(total, float).reshape(ns),
    )
    at = (
        speeds_rpm
        if speeds_rpm.size <= RECORDED_SPEEDS
        else np.linspace(speeds_rpm[0], speeds_rpm[-1], RECORDED_SPEEDS)
    )
    res.modes = recorded_modes(lm, at, float(model.solver.max_frequency))
    if output is not None:
        res.write_mcap(output)
    if plot_dir is not None:
        res.plot(plot_dir)
    res.timing["total"] = time.perf_counter() - t0
    return res
