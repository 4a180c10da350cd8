"""Seed paper 003 (window-lift worm-gear motor): modes, 0-8500 rpm harmonic sweep with one line per
excitation and the source ranking of the paper's Fig. 7, and the 6500 rpm operating point in the time domain
on the flexible plastic housing with and without the mesh-stiffness fluctuation.

Usage: ``python3 scripts/seed_003_window_lift.py [--quick] [--out results/seed_003]``

* modes of the whole gear motor (6500 rpm gyroscopics): the stator mode, the plastic part's modes, the
  meshing mode (the largest strain-energy fraction in the worm mesh), the count below 10 kHz (full run);
* frequency domain (linearised, mean mesh stiffness): spatial-average mean-square velocity <v^2>_s, its
  level L = 10 log10(rho c S <v^2>_s / 1 pW) (unit radiation factor), A-weighted, the transmitted force
  F_t = sum_i |F_i| at the three fixation points, per source (Maxwell pressure, torque ripple, imbalance,
  STE, eccentricity) for the paper's ranking;
* time domain at 6500 rpm (flexible housing, the mesh with k(t) = k_m (1 + sum v_h cos(2 pi h p))):
  spectrum of the force the fixation points transmit, with k(t), without ``stiffness_variation``, and with
  k(t) but without the EM excitations (ripple, Maxwell pressure): the H1 +- 1/73 sidebands need k(t) x
  eccentricity, the H10 +- 1 sidebands come from the STE x k(t) cascade (they stay without the EM sources).

The model is read as written; the only addition is an assumed restraint of the output chain (below).
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "window_lift_worm.toml"
RPM = 6500.0
Z2 = 73
#: the paper's five sources (Fig. 7) and the prefixes of their harmonic lines
SOURCES = {
    "EM radial (Maxwell)": ("maxwell@",),
    "EM torque ripple": ("ripple_",),
    "imbalance": ("imbalance_",),
    "STE": ("worm_mesh.h",),
    "eccentricity": ("ecc_",),
}
#: speed bands of the paper's ranking (sect. 5, Fig. 7a): EM radial forces dominate below 4500 rpm, the imbalance above
BANDS = ((100.0, 4500.0), (4500.0, 8500.0))
#: noise floor of the sideband check: this far below the largest line at 6500 rpm (a measurement chain's range)
DYNAMIC_RANGE_DB = 100.0
#: a sideband counts as present this far above that floor, as absent below the floor
SIDEBAND_MARGIN_DB = 20.0
SIDEBANDS = ("H1-1/73", "H1+1/73", "H10-1", "H10+1")


def load_model(stiffness_variation: bool = True, em: bool = True, cutoff_hz: float | None = None):
    """The model file; without ``stiffness_variation`` (k constant), without the EM sources (ripple and Maxwell
    pressure), or with another housing cut-off frequency."""
    from mbs_gearbox.model import from_dict

    d = copy.deepcopy(tomllib.loads(MODEL.read_text()))
    if not stiffness_variation:
        d["gear_pairs"][0]["stiffness_variation"] = []
    if not em:
        d["excitations"].pop("torque_ripple", None)
        d["excitations"].pop("maxwell_pressure", None)
    if cutoff_hz:
        d["housing"]["cutoff_frequency"] = cutoff_hz
    return from_dict(d, str(MODEL))


# --- output chain -------------------------------------------------------------------------------------
#: torsional stiffness [N m/rad] of the output chain (clutch, drum, cables, window) about the wheel's
#: kinematic angle, and its damping ratio on the wheel inertia -- assumed, not paper data. Without it the
#: wheel, loaded by a constant torque, follows the 1.48 Hz eccentricity freely and the mesh sees no
#: deflection at H1/73 (no force, no sideband); the paper's F_t rising from 5 N to 9.3 N with the
#: eccentricity implies a restrained output.
OUTPUT_STIFFNESS = 300.0
OUTPUT_DAMPING_RATIO = 0.1


def _output_damping(model) -> float:
    from mbs_gearbox.parts import derive

    J = derive(model).mass["wheel_shaft"].polar
    return 2 * OUTPUT_DAMPING_RATIO * math.sqrt(OUTPUT_STIFFNESS * J)


def restrain_output_td(gb, offset: float = 0.0) -> None:
    """Torsional spring-damper from the wheel spin to its kinematic angle, unloaded at the static state:
    its zero is the static wheel angle that compresses the mesh by the static STE with the bearing
    deflections of :func:`mbs_gearbox.parts.solve_statics` (worm angle 0, rigid housing; the plastic housing's
    static deflection leaves the restraint a few per cent of the load, the mean mesh force is reported), plus
    ``offset`` [rad]."""
    from mbs_gearbox.mbs.drive import SpeedProfile, add_speed_drive
    from mbs_gearbox.mbs.worm import to_node
    from mbs_gearbox.parts import solve_statics

    st = solve_statics(gb.parts, gb.torque)
    R = gb.frame.rotation

    def node_q(shaft: str, worm: bool) -> np.ndarray:
        q = st.shafts[shaft]
        return to_node(np.concatenate((R @ q[:3], R @ q[3:])), worm)  # spin entry stays 0

    me = gb.meshes["worm_mesh"]
    q1, q2 = node_q("rotor", True), node_q("wheel_shaft", False)
    wheel = gb.shafts["wheel_shaft"]
    theta0 = float((me.d1 @ q1 - me.d2 @ q2 - me.static_ste) / me.d2[5]) + offset
    prof = SpeedProfile(wheel.ratio * gb.profile.omega0, 0.0, theta0)
    add_speed_drive(
        gb.mbs, wheel.body, prof, mode="pd", kp=OUTPUT_STIFFNESS, kd=_output_damping(gb.model), name="output_chain"
    )
    # (the motor's mean air-gap torque is the feed-forward of its speed loop, mbs_gearbox.mbs.assembly)
    gb.mbs.Assemble()


def restrain_output_fd(lm) -> None:
    j = lm.labels.index("wheel_shaft.phz")
    lm.K[j, j] += OUTPUT_STIFFNESS
    lm.D[j, j] += _output_damping(lm.model)


# --- frequency domain --------------------------------------------------------------------------------


def structural_modes(modes) -> np.ndarray:
    """Indices of the modes whose kinetic energy sits mostly in the housing (the 12 Hz mode of the speed loop
    and output chain and the shaft modes left out)."""
    k = list(modes.subsystems).index("housing")
    return np.flatnonzero(modes.energy[:, k] > 0.5)


def meshing_mode(modes) -> int:
    """Index of the mode with the largest strain-energy fraction in the worm mesh."""
    k = [i for i, n in enumerate(modes.strain_parts) if "worm_mesh" in n][0]
    return int(np.argmax(modes.strain[:, k]))


def source_erp(res) -> dict[str, np.ndarray]:
    """ERP [W] per source of the paper (sum over its lines, at different frequencies or incoherent)."""
    out = {}
    for src, prefixes in SOURCES.items():
        mask = np.array([any(n.startswith(p) for p in prefixes) for n in res.lines])
        out[src] = res.erp[mask].sum(axis=0) if mask.any() else np.zeros(res.erp.shape[1])
    return out


def ranking(speeds: np.ndarray, erp_src: dict[str, np.ndarray], bands=BANDS) -> list[dict]:
    """Per band: each source's mean ERP level over the band's speeds [dB re 1 pW] and the dominant source."""
    from mbs_gearbox.analysis.surface import power_level

    rows = []
    for lo, hi in bands:
        m = (speeds >= lo) & (speeds <= hi)
        lev = {k: float(power_level(max(float(v[m].mean()), 1e-30))) for k, v in erp_src.items()}
        rows.append({"band_rpm": [lo, hi], "levels_db": lev, "dominant": max(lev, key=lev.get)})
    return rows


def local_peak(speeds: np.ndarray, level: np.ndarray, near: float, window: float) -> tuple[float, float]:
    """Speed [rpm] and prominence [dB over the band's median] of the highest level within +-window of ``near``."""
    m = np.abs(speeds - near) <= window
    j = int(np.argmax(np.where(m, level, -np.inf)))
    return float(speeds[j]), float(level[j] - np.median(level[m]))


def frequency_domain(model, speeds: np.ndarray, count_modes: bool) -> dict:
    from mbs_gearbox.analysis.bands import a_weighting
    from mbs_gearbox.analysis.surface import C_AIR, RHO_AIR, power_level, transmitted_force
    from mbs_gearbox.frequency import harmonic
    from mbs_gearbox.frequency.linear_model import linear_model
    from mbs_gearbox.frequency.modes import gearbox_modes

    t0 = time.perf_counter()
    omega = RPM * math.pi / 30
    lm = linear_model(model)
    restrain_output_fd(lm)
    modes = gearbox_modes(lm, omega)
    below_10k = None
    if count_modes:  # the housing reduced with all its modes below 10 kHz (the model keeps those below 6 kHz)
        lm10 = linear_model(load_model(cutoff_hz=10000.0))
        restrain_output_fd(lm10)
        f10 = gearbox_modes(lm10, omega).frequency_hz
        below_10k = int(np.sum((f10 > 20.0) & (f10 < 1e4)))
    res = harmonic.harmonic_sweep(model, speeds, lm=lm)
    S = float(res.areas.sum())
    total = res.erp_upper  # lines at one frequency coherent
    A = 10 ** (a_weighting(np.maximum(res.frequency_hz, 1e-3)) / 10)
    groups = harmonic.coherent_groups(res.orders, np.where(res.orders == 0, res.frequency_hz[:, 0], 0.0))
    # a coherent group shares one frequency, so one A-weight
    LA = power_level(sum(e * A[g[0]] for g, e in _group_erp(res, groups)))
    mounts = np.stack([res.mount_force[m] for m in sorted(res.mount_force)], axis=2)  # (l, s, 3 mounts, 3)
    ecc = np.array([n.startswith("ecc_") for n in res.lines])

    def ft(mask):  # effective value per mount over the lines (peak / sqrt 2), summed over the mounts
        return transmitted_force(np.sqrt((np.abs(mounts[mask]) ** 2).sum(axis=0) / 2))

    src = source_erp(res)
    weighted = source_erp(_weighted(res, A))
    return {
        "modes": modes,
        "structural": structural_modes(modes),
        "meshing": meshing_mode(modes),
        "below_10k": below_10k,
        "result": res,
        "surface_m2": S,
        "v2": total / (RHO_AIR * C_AIR * S),
        "L": power_level(total),
        "LA": LA,
        "ft": ft(np.ones(len(res.lines), bool)),
        "ft_no_ecc": ft(~ecc),
        "i6500": int(np.argmin(abs(speeds - RPM))),
        "line_levels": power_level(np.maximum(res.erp, 1e-30)),
        "sources": src,
        "ranking": ranking(speeds, src),
        "ranking_a": ranking(speeds, weighted, ((100.0, 5500.0), (5500.0, 8500.0))),
        "time": time.perf_counter() - t0,
    }


def _group_erp(res, groups):
    """(group, ERP of the group's coherent sum) over the coherent groups of a sweep [W]."""
    from mbs_gearbox.analysis.surface import erp

    return [(g, erp(np.abs(res.face_velocity[g].sum(axis=0)), res.areas)) for g in groups]


def _weighted(res, A):
    """A shallow copy of a sweep result whose line ERPs carry the A-weighting of their frequencies."""
    out = copy.copy(res)
    out.erp = res.erp * A
    return out


# --- time domain ------------------------------------------------------------------------------------


class _Memory:
    def __init__(self):
        self.data: dict[str, list] = {}

    def add_group(self, topic, *a):
        self.data[topic] = []

    def append(self, topic, t, v):
        self.data[topic].append(np.atleast_2d(v))

    def flush(self):
        pass

    def get(self, topic):
        return np.vstack(self.data[topic])


def time_domain(model, revolutions: int, settle: float, samples_per_rev: int = 6740, offset: float = 0.0) -> dict:
    """Steady state at 6500 rpm on the flexible housing: exactly ``revolutions`` wheel revolutions recorded, so
    every excitation line (all multiples of the wheel frequency) falls on a DFT bin (rectangular window).
    ``offset``: of the output restraint (:func:`restrain_output_td`)."""
    from mbs_gearbox.mbs import build_gearbox
    from mbs_gearbox.parts import prepare
    from mbs_gearbox.record import topics as T
    from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation

    t0 = time.perf_counter()
    T_wheel = 60.0 * Z2 / RPM
    dt_rec = T_wheel / samples_per_rev
    step = dt_rec / 2
    gb = build_gearbox(prepare(model), record_period=dt_rec)
    if gb.housing is None:
        raise RuntimeError("the window-lift model must run on its flexible housing")
    restrain_output_td(gb, offset)
    sink = _Memory()
    sim = Simulation(gb.mbs, IntegratorSettings(step=step, spectral_radius=0.8, progress=False), gb.sensors, sink)
    n_settle = int(math.ceil(settle / T_wheel * samples_per_rev))
    n = revolutions * samples_per_rev
    sim.run((n_settle + n) * dt_rec)
    mounts = {m: sink.get(T.mount_force(m))[-n:, :3] for m in gb.housing.mount_names()}
    force = sum(mounts.values())  # total force the housing puts on the door
    mesh = sink.get(T.mesh_dte("worm_mesh"))[-n:, 1]
    X = np.fft.rfft(force - force.mean(axis=0), axis=0) * 2 / n
    amp = np.sqrt((np.abs(X) ** 2).sum(axis=1))  # |F| spectrum, peak amplitude [N]
    f = np.fft.rfftfreq(n, dt_rec)
    ft_rms = sum(float(np.sqrt(((v - v.mean(axis=0)) ** 2).sum(axis=1).mean())) for v in mounts.values())
    s = sim.summary
    return {
        "f": f,
        "amp": amp,
        "bins_per_wheel_order": revolutions,
        "step": step,
        "steps": s.steps,
        "newton_per_step": s.newton_iterations / s.steps,
        "wall": time.perf_counter() - t0,
        "mean_mesh_force": float(mesh.mean()),
        "ft_rms": ft_rms,
    }


def sideband_table(td: dict) -> dict:
    """Amplitudes of the main lines and their sidebands, in dB re the noise floor (the largest line minus
    ``DYNAMIC_RANGE_DB``) and re the numerical floor (median of the bins between the wheel-order lines)."""
    N = td["bins_per_wheel_order"]
    amp = td["amp"]
    kr = Z2 * N  # bin of H1 (rotor = mesh frequency)
    lo, hi = kr // 2, min(40 * kr, amp.size - 1)
    idx = np.arange(lo, hi)
    between = idx[idx % N != 0]  # between the wheel-order lines: no physical excitation (none with N = 1)
    numerical = float(np.median(amp[between])) if between.size else float("nan")
    floor = float(amp[lo:hi].max()) * 10 ** (-DYNAMIC_RANGE_DB / 20)
    rows = {}
    for name, b in [
        ("H1", kr),
        ("H1-1/73", kr - N),
        ("H1+1/73", kr + N),
        ("H2", 2 * kr),
        ("H2-1/73", 2 * kr - N),
        ("H2+1/73", 2 * kr + N),
        ("H10", 10 * kr),
        ("H10-1", 9 * kr),
        ("H10+1", 11 * kr),
    ]:
        rows[name] = {
            "f_hz": float(td["f"][b]),
            "amp_n": float(amp[b]),
            "db_re_floor": float(20 * np.log10(amp[b] / floor)),
            "db_re_numerical": float(20 * np.log10(amp[b] / numerical)),
        }
    return {"floor_n": floor, "numerical_floor_n": numerical, "lines": rows}


# --- plots --------------------------------------------------------------------------------------------


def plots(out: Path, fd: dict, tds: dict, floor: float) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mbs_gearbox.analysis.surface import power_level

    files = []
    res = fd["result"]
    fig, ax = plt.subplots(figsize=(7, 4.5), layout="constrained")
    rpm = np.broadcast_to(res.speeds_rpm, res.frequency_hz.shape)
    val = fd["line_levels"]
    sc = ax.scatter(
        rpm.ravel(), res.frequency_hz.ravel(), c=val.ravel(), s=6, cmap="viridis", vmin=val.max() - 60, vmax=val.max()
    )
    ax.set(yscale="log", xlabel="rotor speed [rpm]", ylabel="frequency [Hz]", title="L_SV2 per line (harmonic sweep)")
    fig.colorbar(sc, ax=ax, label="L_SV2 [dB re 1 pW]")
    p = out / "spectrogram_sweep.png"
    fig.savefig(p, dpi=90)
    plt.close(fig)
    files.append(p.name)

    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5), layout="constrained")
    for k, v in fd["sources"].items():
        ax[0].plot(res.speeds_rpm, power_level(np.maximum(v, 1e-30)), label=k)
    ax[0].plot(res.speeds_rpm, fd["L"], "k", lw=2, label="total")
    ax[0].plot(res.speeds_rpm, fd["LA"], "k--", lw=1.5, label="total, A-weighted")
    ax[0].set(ylabel="L_SV2 [dB re 1 pW]", title="per source (paper Fig. 7a)")
    ax[0].set_ylim(fd["L"].max() - 80, fd["L"].max() + 5)
    ax[1].plot(res.speeds_rpm, fd["ft"], label="F_t with eccentricity")
    ax[1].plot(res.speeds_rpm, fd["ft_no_ecc"], label="F_t without eccentricity")
    ax[1].set(ylabel="F_t (effective) [N]", title="transmitted force")
    for a in ax:
        a.set_xlabel("rotor speed [rpm]")
        a.legend(fontsize=7)
        a.grid(alpha=0.3)
    p = out / "levels_vs_speed.png"
    fig.savefig(p, dpi=90)
    plt.close(fig)
    files.append(p.name)

    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5), layout="constrained")
    for lab, td in tds.items():
        for a, (fa, fb) in zip(ax, ((100.0, 117.0), (950.0, 1220.0))):
            m = (td["f"] >= fa) & (td["f"] <= fb)
            a.semilogy(td["f"][m], np.maximum(td["amp"][m], 1e-12), label=lab, lw=0.9)
    for a in ax:
        a.axhline(floor, color="k", ls="--", lw=0.8, label=f"noise floor (largest line - {DYNAMIC_RANGE_DB:.0f} dB)")
        a.set(xlabel="frequency [Hz]", ylabel="|F| at the fixation points [N] (peak)")
        a.legend(fontsize=7)
    ax[0].set_title("around H1 (108.3 Hz): sidebands H1 +- 1/73")
    ax[1].set_title("around H10 (1083 Hz): sidebands H10 +- 1")
    p = out / "sidebands_6500rpm.png"
    fig.savefig(p, dpi=90)
    plt.close(fig)
    files.append(p.name)
    return files


# --- report ------------------------------------------------------------------------------------------


def verdict(kind: str, paper, project, tolerance) -> bool | None:
    """Whether ``project`` meets ``paper``: 'rel' |project / paper - 1| <= tolerance; 'db' |project - paper| <=
    tolerance (levels in dB); 'ratio_db' |10 log10(project / paper)| <= tolerance; 'same' equal names; 'at_least'
    project >= tolerance. None when the project has no value."""
    if project is None:
        return None
    if kind == "rel":
        return abs(project / paper - 1) <= tolerance
    if kind == "db":
        return abs(project - paper) <= tolerance
    if kind == "ratio_db":
        return abs(10 * math.log10(project / paper)) <= tolerance
    if kind == "same":
        return project == paper
    if kind == "at_least":
        return project >= tolerance
    raise ValueError(f"unknown verdict kind {kind!r}")


def paper_rows(fd: dict) -> list[dict]:
    res, md = fd["result"], fd["modes"]
    speeds = res.speeds_rpm
    f = md.frequency_hz
    st = fd["structural"]
    iL, iA = int(np.argmax(fd["L"])), int(np.argmax(fd["LA"]))
    k_imb = res.lines.index("imbalance_rotor")
    k_mx = res.lines.index("maxwell@10")
    imb_rpm = float(speeds[int(np.argmax(fd["line_levels"][k_imb]))])
    mx_rpm, mx_prom = local_peak(speeds, fd["line_levels"][k_mx], 3860.0, 1000.0)
    i65 = fd["i6500"]
    rk, rka = fd["ranking"], fd["ranking_a"]

    def below(rows, src):  # how far a source's band level lies below the band's dominant source [dB]
        return min(r["levels_db"][r["dominant"]] - r["levels_db"][src] for r in rows)

    rows = [
        ("first mode (steel stator) [Hz]", 95.0, float(f[st[0]]), 0.10, "rel"),
        ("third mode (plastic part twist) [Hz]", 640.0, float(f[st[2]]), 0.10, "rel"),
        ("modes below 10 kHz [-]", 80.0, fd["below_10k"], 0.25, "rel"),
        ("meshing mode [Hz]", 4000.0, float(f[fd["meshing"]]), 0.25, "rel"),
        ("imbalance (H1) resonance of the first mode [rpm]", 5800.0, imb_rpm, 0.05, "rel"),
        ("Maxwell H10 resonance of the plastic part [rpm]", 3860.0, mx_rpm, 0.05, "rel"),
        ("max L_SV2 [dB re 1 pW]", 74.0, float(fd["L"][iL]), 3.0, "db"),
        ("speed of max L_SV2 [rpm]", 5800.0, float(speeds[iL]), 0.05, "rel"),
        ("<v^2>_s at the max [(mm/s)^2]", 1.0, float(fd["v2"][iL] * 1e6), 3.0, "ratio_db"),
        ("max A-weighted level [dBA]", 63.0, float(fd["LA"][iA]), 3.0, "db"),
        ("speed of max A-weighted level [rpm]", 3800.0, float(speeds[iA]), 0.05, "rel"),
        ("F_t at 6500 rpm without eccentricity [N]", 5.0, float(fd["ft_no_ecc"][i65]), 3.0, "ratio_db"),
        ("F_t at 6500 rpm with eccentricity [N]", 9.3, float(fd["ft"][i65]), 3.0, "ratio_db"),
        ("dominant source 100-4500 rpm (Fig. 7a)", "EM radial (Maxwell)", rk[0]["dominant"], None, "same"),
        ("dominant source 4500-8500 rpm (Fig. 7a)", "imbalance", rk[1]["dominant"], None, "same"),
        ("dominant source 100-5500 rpm, A-weighted (Fig. 7b)", "EM radial (Maxwell)", rka[0]["dominant"], None, "same"),
        (
            "torque ripple below the dominant source [dB] (paper ~30)",
            30.0,
            below(rk, "EM torque ripple"),
            20.0,
            "at_least",
        ),
        ("eccentricity below the dominant source [dB] (paper ~30)", 30.0, below(rk, "eccentricity"), 20.0, "at_least"),
    ]
    out = []
    for q, paper, project, tol, kind in rows:
        out.append(
            {
                "quantity": q,
                "paper": paper,
                "project": project,
                "tolerance": tol,
                "kind": kind,
                "pass": verdict(kind, paper, project, tol),
            }
        )
    out[5]["prominence_db"] = mx_prom
    return out


#: why a goal is missed, per quantity (printed under the table for the rows that fail)
WHY = {
    "third mode (plastic part twist) [Hz]": "the stator is a mass on plastic walls, not a stiff steel pot: the walls "
    "round it carry its inertia with the plastic's bending stiffness, so the modes above the first one (stator "
    "rocking and twisting on the plastic part) crowd in at 300-700 Hz; with one modulus for the plastic part and one "
    "stator mass, the 95 Hz and the 640 Hz cannot both be met (by hand: 4 GPa put the first mode at 162 Hz; the "
    "modulus was set to 1.4 GPa for the 95 Hz mode, which sets the imbalance resonance)",
    "meshing mode [Hz]": "the mesh stiffness 2e6 N/m of the POM wheel is assumed (the paper gives k(t) only as a "
    "figure) and acts in series with the plastic housing's bores; the meshing mode rises with the square root of "
    "the mesh stiffness",
    "modes below 10 kHz [-]": "the thin plastic walls of the box have many panel modes the paper's compact, ribbed "
    "assembly (steel stator shell, ferrites, brush cage) does not have",
    "max L_SV2 [dB re 1 pW]": "the level at the stator resonance is set by the modal damping (assumed 3 %, the paper "
    "gives none) and the imbalance at its tolerance limit 8e-7 kg m; our stator mode moves light plastic walls",
    "<v^2>_s at the max [(mm/s)^2]": "as the maximum level (same quantity)",
    "max A-weighted level [dBA]": "the Maxwell pressure amplitudes are assumed (the paper gives the air-gap fields "
    "only as a figure) and the A-weighted total is dominated by the imbalance resonance, which is too high",
    "speed of max A-weighted level [rpm]": "the A-weighted maximum sits at the imbalance resonance (5800 rpm) because "
    "that resonance is too strong here (see the maximum level); the paper's 3800 rpm peak is the H10 Maxwell "
    "resonance of the 640 Hz mode",
    "Maxwell H10 resonance of the plastic part [rpm]": "it is the H10 resonance of our mode nearest 640 Hz, which is "
    "not the third mode here (see the third mode)",
}


def write_results(out: Path, fd: dict, tds: dict, sbs: dict, files: list[str], quick: bool, timings: dict) -> list:
    from mbs_gearbox.frequency.harmonic import line_label

    res, md = fd["result"], fd["modes"]
    speeds = res.speeds_rpm
    rows = paper_rows(fd)
    present = all(sbs["with k(t)"]["lines"][k]["db_re_floor"] > SIDEBAND_MARGIN_DB for k in SIDEBANDS)
    absent = all(sbs["without k(t)"]["lines"][k]["db_re_floor"] < 0.0 for k in SIDEBANDS)
    cascade = all(
        sbs["k(t), no EM sources"]["lines"][k]["db_re_floor"] > SIDEBAND_MARGIN_DB for k in ("H10-1", "H10+1")
    )

    def fmt(v):
        return "-" if v is None else (v if isinstance(v, str) else f"{v:.4g}")

    def tol(r):
        t, k = r["tolerance"], r["kind"]
        if k == "rel":
            return f"{t:.0%}"
        if k in ("db", "ratio_db"):
            return f"{t:g} dB"
        return "same" if k == "same" else f">= {t:g} dB"

    L = [
        "# Seed paper 003 — window-lift worm-gear motor",
        "",
        "## Paper against project",
        "",
        "| quantity | paper | project | tolerance | pass/fail |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        v = {True: "pass", False: "**fail**", None: "not computed (--quick)"}[r["pass"]]
        L.append(f"| {r['quantity']} | {fmt(r['paper'])} | {fmt(r['project'])} | {tol(r)} | {v} |")
    L += ["", "Missed goals, by how much and why:", ""]
    for r in rows:
        if r["pass"] is False:
            if r["kind"] == "rel":
                by = f"{r['project'] / r['paper'] - 1:+.0%}"
            elif r["kind"] == "db":
                by = f"{r['project'] - r['paper']:+.1f} dB"
            elif r["kind"] == "ratio_db":
                by = f"{10 * math.log10(r['project'] / r['paper']):+.1f} dB"
            else:
                by = f"project {fmt(r['project'])}"
            L.append(f"* {r['quantity']}: {by} — {WHY.get(r['quantity'], 'see the sections below')}.")
    L += [
        "",
        f"Command: `python3 scripts/seed_003_window_lift.py{' --quick' if quick else ''}`; run times: "
        + ", ".join(f"{k} {v:.1f} s" for k, v in timings.items())
        + ".",
        "",
        "## Model and what is assumed",
        "",
        "`models/window_lift_worm.toml` as written (its header lists paper values and assumptions). Housing: a "
        "plastic box (walls through the journal and wheel-bearing bores, 2.5 mm) fixed at three points on its gear "
        "end, with the steel stator and its ferrites as a 0.2 kg mass spread over the walls round the armature "
        "(`[[housing.masses]]`: inertia, no stiffness); the plastic's modulus (1.4 GPa) calibrated by hand to the "
        "95 Hz stator mode (`mbs-gearbox update` was not used: one linear-model build of this housing costs 1.5-3.5 "
        "min on the shared machine). Maxwell pressure (`[[excitations.maxwell_pressure]]`): a two-pole pattern "
        "cos 2(theta) on the radial outer-skin faces of the stator region, H10/H20/H30 amplitudes assumed. The "
        "rotor is the motor's armature (a disk on the worm shaft) under a 10 Hz PI speed loop (the constant-voltage "
        "motor's torque-speed slope), so the torque ripple acts on it. Assumed output chain: a torsional spring "
        "300 N m/rad (damping ratio 0.1) holds the wheel to its kinematic angle; without it the wheel follows the "
        "1.48 Hz eccentricity freely and the eccentricity loads nothing.",
        "",
        "## Modes of the gear motor [Hz] (6500 rpm gyroscopics)",
        "",
        "First 12: " + ", ".join(f"{x:.0f} ({t})" for x, t in zip(md.frequency_hz[:12], md.types[:12])) + ".",
        "Housing-dominated (structural) modes: "
        + ", ".join(f"{md.frequency_hz[i]:.0f}" for i in fd["structural"][:8])
        + ". "
        + f"Meshing mode (largest worm-mesh strain-energy fraction): {md.frequency_hz[fd['meshing']]:.0f} Hz.",
        "",
        "## Harmonic sweep (linearised, mean mesh stiffness), one line per excitation",
        "",
        f"Speeds {speeds[0]:.0f}-{speeds[-1]:.0f} rpm ({speeds.size} points); lines: "
        + ", ".join(line_label(n) for n in res.lines)
        + f". Radiating surface S = {fd['surface_m2'] * 1e4:.1f} cm^2, rho c = 1.204 x 343 (unit radiation factor). "
        "The total adds lines of one frequency (STE H1 and imbalance; ripple and Maxwell H10/H20/H30) coherently.",
        "",
        "Source ranking (mean ERP level over each band, dB re 1 pW):",
        "",
        "| band [rpm] | " + " | ".join(SOURCES) + " | dominant |",
        "|---|" + "---|" * (len(SOURCES) + 1),
    ]
    for lab, rk in (("", fd["ranking"]), (" (A)", fd["ranking_a"])):
        for r in rk:
            L.append(
                f"| {r['band_rpm'][0]:.0f}-{r['band_rpm'][1]:.0f}{lab} | "
                + " | ".join(f"{r['levels_db'][k]:.1f}" for k in SOURCES)
                + f" | {r['dominant']} |"
            )
    on = tds["with k(t)"]
    L += [
        "",
        "## 6500 rpm, time domain on the flexible housing (parametric mesh stiffness)",
        "",
        f"Exactly {on['bins_per_wheel_order']} wheel revolution(s) recorded after settling (every line is a multiple "
        "of the wheel frequency 1.484 Hz: no leakage); step "
        f"{on['step'] * 1e6:.1f} us, {on['steps']} steps, {on['newton_per_step']:.2f} Newton iterations per step; "
        + ", ".join(f"{k} {td['wall']:.1f} s" for k, td in tds.items())
        + f". Mean mesh normal force {on['mean_mesh_force']:.1f} N (3 N m / (r2 cos a_n cos gamma) = "
        f"{3.0 / (0.0365 * math.cos(math.radians(20)) * math.cos(math.atan(0.1))):.1f} N). Spectrum: |F| of the sum "
        "of the forces at the three fixation points.",
        "",
        "| line | f [Hz] | " + " | ".join(f"{k}: [N] | dB re floor" for k in sbs) + " |",
        "|---|---|" + "---|---|" * len(sbs),
    ]
    for k in sbs["with k(t)"]["lines"]:
        a = sbs["with k(t)"]["lines"][k]
        L.append(
            f"| {k} | {a['f_hz']:.2f} | "
            + " | ".join(f"{sb['lines'][k]['amp_n']:.3g} | {sb['lines'][k]['db_re_floor']:.1f}" for sb in sbs.values())
            + " |"
        )
    L += [
        "",
        f"Noise floor = the largest line minus {DYNAMIC_RANGE_DB:.0f} dB. Present = more than "
        f"{SIDEBAND_MARGIN_DB:.0f} dB above it, absent = below it. Sidebands H1 +- 1/73 and H10 +- 1 present with "
        f"k(t): **{'yes' if present else 'NO'}**; absent without it: **{'yes' if absent else 'NO'}**; H10 +- 1 "
        f"still present with k(t) but without the ripple and the Maxwell pressure: **{'yes' if cascade else 'NO'}**. "
        "H10 +- 1 is not, in this model, the coupling of k(t) with the input torque: it is 10-20 dB weaker without "
        "k(t) and stays when the ripple and the Maxwell pressure are removed, so it comes from the STE x k(t) "
        "cascade (k(t) H1-H5 times the STE H1-H5 and the response they produce, iterated by the parametric term, "
        "fills the orders up to and past H10); the EM sources at H10 add to it. H1 +- 1/73 (paper sect. 5: k(t) x "
        "eccentricity) is here as strong without k(t): the restrained wheel makes the eccentricity turn the rotor "
        "back and forth at 1.48 Hz through the worm's small lead (40 um over about 0.16 mm/rad: some 0.25 rad), "
        "which the soft 10 Hz motor loop allows, and that phase-modulates every rotor-order line (imbalance and "
        "STE at H1); the paper's kinematic model holds the rotor angle and has no such path.",
        f"Sum over the mounts of the RMS dynamic fixation force (with k(t), incl. the eccentricity at 1.48 Hz): "
        f"{on['ft_rms']:.3g} N.",
        "",
        "Figures: " + ", ".join(f"`{f}`" for f in files) + ".",
        "",
        "```json",
        json.dumps(
            {
                "paper_rows": rows,
                "sidebands_present_with_variation": present,
                "sidebands_absent_without": absent,
                "h10_sidebands_without_em": cascade,
                "margin_db": SIDEBAND_MARGIN_DB,
                "dynamic_range_db": DYNAMIC_RANGE_DB,
                "lines": res.lines,
                "ranking": fd["ranking"],
                "sidebands": sbs,
            }
        ),
        "```",
        "",
    ]
    (out / "results.md").write_text("\n".join(L))
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="coarser sweep, shorter settling, no 10 kHz mode count")
    ap.add_argument("--out", default=str(ROOT / "results" / "seed_003"))
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    timings = {}
    t = time.perf_counter()
    model = load_model()
    speeds = np.arange(100.0, 8501.0, 200.0 if a.quick else 50.0)
    fd = frequency_domain(model, speeds, count_modes=not a.quick)
    timings["frequency domain"] = time.perf_counter() - t
    revs = 1
    t = time.perf_counter()
    # 2000 samples per wheel revolution, the step half the sample period: 169 us (H10 at 1083 Hz: 5.5 steps a
    # period); 100 us and 225 us steps failed to converge in the first steps of the start
    spr, settle = 2000, (0.15 if a.quick else 0.3)
    tds = {
        "with k(t)": time_domain(model, revs, settle, spr),
        "without k(t)": time_domain(load_model(stiffness_variation=False), revs, settle, spr),
        "k(t), no EM sources": time_domain(load_model(em=False), revs, settle, spr),
    }
    timings["time domain (3 runs)"] = time.perf_counter() - t
    sbs = {k: sideband_table(v) for k, v in tds.items()}
    files = plots(out, fd, tds, sbs["with k(t)"]["floor_n"])
    write_results(out, fd, tds, sbs, files, a.quick, timings)
    print((out / "results.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
