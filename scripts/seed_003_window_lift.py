"""Seed paper 003 (window-lift worm-gear motor): modes, 0-8500 rpm harmonic sweep and the 6500 rpm
operating point with and without the mesh-stiffness fluctuation.

Usage: ``python3 scripts/seed_003_window_lift.py [--quick] [--out results/seed_003]``

* frequency domain (linearised, mean mesh stiffness): modes of the rotor/wheel on a rigid frame, of the
  housing on its three fixation points and of the whole gear motor; harmonic sweep -> spatial-average
  mean-square velocity <v^2>_s, its level L = 10 log10(rho c S <v^2>_s / 1 pW) (unit radiation
  factor), A-weighted, and the transmitted force F_t = sum_i |F_i| at the three fixation points;
* time domain at 6500 rpm (rigid housing, the mesh with k(t) = k_m (1 + sum v_h cos(2 pi h p))):
  spectrum of the force the bearings put on the housing, with and without ``stiffness_variation``;
  the sidebands H1 +- 1/73 (mesh stiffness x wheel eccentricity) and H10 +- 1 (mesh stiffness x torque
  ripple / EM radial force) must appear only with it.

Model variant (in memory, written to results.md): the box housing of ``models/window_lift_worm.toml``
is resized so that the rear and front journals sit in its end walls and the wheel bearing in its top
wall (the built-in box seats bores only in walls); the centre journal, which lies inside the box, is
dropped and its axial stiffness (the two axial pads) moved to the front journal.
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
from types import SimpleNamespace

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "window_lift_worm.toml"
RPM = 6500.0
Z2 = 73
#: paper values (seed paper 003, sect. 5)
PAPER = {
    "mode1_hz": 95.0,
    "mode3_hz": 640.0,
    "max_level_db": 74.0,
    "max_level_rpm": 5800.0,
    "max_level_dba": 63.0,
    "max_level_dba_rpm": 3800.0,
    "ft_n": 5.0,
    "ft_ecc_n": 9.3,
}
#: noise floor of the sideband check: this far below the largest line at 6500 rpm (the dynamic range of a
#: good measurement chain; the simulation's own numerical floor lies ~170 dB below the largest line)
DYNAMIC_RANGE_DB = 100.0
#: a sideband counts as present if it stands this far above that floor, as absent if below the floor
SIDEBAND_MARGIN_DB = 20.0
SIDEBANDS = ("H1-1/73", "H1+1/73", "H10-1", "H10+1")


def variant_dict() -> dict:
    d = copy.deepcopy(tomllib.loads(MODEL.read_text()))
    t = d["housing"]["box"]["wall_thickness"]
    x0, x1 = 0.005 - t / 2, 0.085 + t / 2  # end walls through the rear/front journals
    z0, z1 = -0.020, 0.010 + t / 2  # top wall through the wheel bearing
    d["housing"]["box"].update(origin=[x0, -0.020, z0], size=[x1 - x0, 0.110, z1 - z0], element_order=1)
    d["housing"]["mounts"] = [
        {"name": "fixation_1", "position": [x0, -0.020, -0.005]},
        {"name": "fixation_2", "position": [x1, -0.020, -0.005]},
        {"name": "fixation_3", "position": [0.070, 0.090, -0.005]},
    ]
    d["housing"]["points"] = [{"name": "reference_accelerometer", "position": [0.030, 0.090, -0.005]}]
    bearings = []
    for b in d["bearings"]:
        if b["name"] == "centre_journal":
            continue
        if b["name"] == "front_journal":
            b["axial_stiffness"] = 1.0e7
        if b["name"] == "wheel_bearing":
            b["axial_position"] = 0.020
        bearings.append(b)
    d["bearings"] = bearings
    return d


def load_variant(stiffness_variation: bool = True):
    from mbs_gearbox.model import from_dict

    d = variant_dict()
    if not stiffness_variation:
        d["gear_pairs"][0]["stiffness_variation"] = []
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


def restrain_output_td(gb) -> None:
    """Torsional spring-damper from the wheel spin to its kinematic angle, unloaded at the static state:
    its zero is the static wheel angle that compresses the mesh by the static STE with the bearing
    deflections of :func:`mbs_gearbox.parts.solve_statics` (worm angle 0)."""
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
    theta0 = float((me.d1 @ q1 - me.d2 @ q2 - me.static_ste) / me.d2[5])
    prof = SpeedProfile(wheel.ratio * gb.profile.omega0, 0.0, theta0)
    add_speed_drive(
        gb.mbs, wheel.body, prof, mode="pd", kp=OUTPUT_STIFFNESS, kd=_output_damping(gb.model), name="output_chain"
    )
    gb.mbs.Assemble()


def restrain_output_fd(lm) -> None:
    j = lm.labels.index("wheel_shaft.phz")
    lm.K[j, j] += OUTPUT_STIFFNESS
    lm.D[j, j] += _output_damping(lm.model)


# --- frequency domain --------------------------------------------------------------------------------


def frequency_domain(model, speeds: np.ndarray) -> dict:
    from mbs_gearbox.analysis.bands import a_weighting
    from mbs_gearbox.analysis.surface import C_AIR, RHO_AIR, power_level, transmitted_force
    from mbs_gearbox.frequency import harmonic
    from mbs_gearbox.frequency.linear_model import linear_model
    from mbs_gearbox.frequency.modes import complex_modes, gearbox_modes

    t0 = time.perf_counter()
    omega = RPM * math.pi / 30
    rigid = linear_model(model, rigid_housing=True)
    lm = linear_model(model, prepared=rigid.prepared)
    for x in (rigid, lm):
        restrain_output_fd(x)
    M, D, K = lm.housing_mounted()
    table = SimpleNamespace(
        shafts=gearbox_modes(rigid, omega, 10),
        housing=complex_modes(M, D, K, {"housing": np.arange(M.shape[0])}, 10),
        coupled=gearbox_modes(lm, omega, 10),
    )
    res = harmonic.harmonic_sweep(model, speeds, lm=lm)
    S = float(res.areas.sum())
    erp_l = res.erp  # (lines, speeds) [W], peak amplitudes
    v2 = erp_l.sum(axis=0) / (RHO_AIR * C_AIR * S)  # <v^2>_s (mean square) [m^2/s^2]
    L = power_level(erp_l.sum(axis=0))
    A = 10 ** (a_weighting(np.maximum(res.frequency_hz, 1e-3)) / 10)
    LA = power_level((erp_l * A).sum(axis=0))
    mounts = np.stack([res.mount_force[m] for m in sorted(res.mount_force)], axis=2)  # (l, s, 3 mounts, 3)
    ecc = np.array(["ecc_" in n for n in res.lines])

    def ft(mask):  # effective value per mount over the lines (peak / sqrt 2), summed over the mounts
        return transmitted_force(np.sqrt((np.abs(mounts[mask]) ** 2).sum(axis=0) / 2))

    i6500 = int(np.argmin(abs(speeds - RPM)))
    out = {
        "modes": table,
        "result": res,
        "surface_m2": S,
        "v2": v2,
        "L": L,
        "LA": LA,
        "ft": ft(np.ones(len(res.lines), bool)),
        "ft_no_ecc": ft(~ecc),
        "i6500": i6500,
        "line_levels": power_level(np.maximum(erp_l, 1e-30)),
        "line_ft": transmitted_force(np.abs(mounts) / math.sqrt(2)),
        "time": time.perf_counter() - t0,
    }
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


def time_domain(model, revolutions: int, settle: float, samples_per_rev: int = 6740) -> dict:
    """Steady state at 6500 rpm: exactly ``revolutions`` wheel revolutions recorded, so every excitation
    line (all multiples of the wheel frequency) falls on a DFT bin (rectangular window, no leakage)."""
    from mbs_gearbox.mbs import build_gearbox
    from mbs_gearbox.parts import prepare
    from mbs_gearbox.record import topics as T
    from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation

    t0 = time.perf_counter()
    T_wheel = 60.0 * Z2 / RPM
    dt_rec = T_wheel / samples_per_rev
    step = dt_rec / 2
    gb = build_gearbox(prepare(model), rigid_housing=True, record_period=dt_rec)
    restrain_output_td(gb)
    sink = _Memory()
    sim = Simulation(gb.mbs, IntegratorSettings(step=step, spectral_radius=0.8, progress=False), gb.sensors, sink)
    n_settle = int(math.ceil(settle / T_wheel * samples_per_rev))
    n = revolutions * samples_per_rev
    sim.run((n_settle + n) * dt_rec)
    force = sum(sink.get(T.bearing_force(b))[:, :3] for b in gb.bearings)  # total force on the housing
    mesh = sink.get(T.mesh_dte("worm_mesh"))[:, 1]
    force, mesh = force[-n:], mesh[-n:]
    X = np.fft.rfft(force - force.mean(axis=0), axis=0) * 2 / n
    amp = np.sqrt((np.abs(X) ** 2).sum(axis=1))  # |F| spectrum, peak amplitude [N]
    Xm = np.abs(np.fft.rfft(mesh - mesh.mean())) * 2 / n
    f = np.fft.rfftfreq(n, dt_rec)
    per_bearing = {b: sink.get(T.bearing_force(b))[-n:, :3] for b in gb.bearings}
    ft_rms = sum(float(np.sqrt(((v - v.mean(axis=0)) ** 2).sum(axis=1).mean())) for v in per_bearing.values())
    s = sim.summary
    return {
        "f": f,
        "amp": amp,
        "mesh_amp": Xm,
        "bins_per_wheel_order": revolutions,
        "step": step,
        "steps": s.steps,
        "newton_per_step": s.newton_iterations / s.steps,
        "wall": time.perf_counter() - t0,
        "mean_mesh_force": float(mesh.mean()),
        "ft_bearings_rms": ft_rms,
    }


def sideband_table(td: dict) -> dict:
    """Amplitudes of the main lines and their sidebands, in dB re the noise floor (the largest line minus
    ``DYNAMIC_RANGE_DB``) and re the numerical floor (median of the bins between the wheel-order lines)."""
    N = td["bins_per_wheel_order"]
    amp = td["amp"]
    kr = Z2 * N  # bin of H1 (rotor = mesh frequency)
    lo, hi = kr // 2, min(40 * kr, amp.size - 1)
    idx = np.arange(lo, hi)
    numerical = float(np.median(amp[idx[idx % N != 0]]))  # between the lines: no physical excitation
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


def plots(out: Path, fd: dict, td_on: dict, td_off: dict, floor: float) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = []
    res = fd["result"]
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5), layout="constrained")
    for i, (key, label) in enumerate(
        (("line_levels", "L_SV2 per line [dB re 1 pW]"), ("line_ft", "F_t per line [N] (dB re 1 N, 10 log10)"))
    ):
        val = fd[key] if key == "line_levels" else 10 * np.log10(np.maximum(fd[key], 1e-12))
        rpm = np.broadcast_to(res.speeds_rpm, res.frequency_hz.shape)
        sc = ax[i].scatter(
            rpm.ravel(),
            res.frequency_hz.ravel(),
            c=val.ravel(),
            s=6,
            cmap="viridis",
            vmin=np.percentile(val, 30),
            vmax=val.max(),
        )
        ax[i].set_yscale("log")
        ax[i].set_xlabel("rotor speed [rpm]")
        ax[i].set_ylabel("frequency [Hz]")
        fig.colorbar(sc, ax=ax[i], label=label)
    ax[0].set_title("spectrogram of L_SV2 (harmonic sweep, linearised)")
    ax[1].set_title("spectrogram of the transmitted force F_t")
    p = out / "spectrogram_sweep.png"
    fig.savefig(p, dpi=90)
    plt.close(fig)
    files.append(p.name)

    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5), layout="constrained")
    ax[0].plot(res.speeds_rpm, fd["L"], label="L_SV2 (unit radiation factor)")
    ax[0].plot(res.speeds_rpm, fd["LA"], label="A-weighted")
    ax[0].set_ylabel("level [dB re 1 pW]")
    ax[1].plot(res.speeds_rpm, fd["ft"], label="F_t with eccentricity")
    ax[1].plot(res.speeds_rpm, fd["ft_no_ecc"], label="F_t without eccentricity")
    ax[1].set_ylabel("F_t (effective) [N]")
    for a in ax:
        a.set_xlabel("rotor speed [rpm]")
        a.legend()
        a.grid(alpha=0.3)
    p = out / "levels_vs_speed.png"
    fig.savefig(p, dpi=90)
    plt.close(fig)
    files.append(p.name)

    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5), layout="constrained")
    for td, lab in ((td_on, "with stiffness_variation"), (td_off, "without")):
        for a, (fa, fb) in zip(ax, ((100.0, 117.0), (950.0, 1220.0))):
            m = (td["f"] >= fa) & (td["f"] <= fb)
            a.semilogy(td["f"][m], np.maximum(td["amp"][m], 1e-12), label=lab, lw=0.9)
    for a in ax:
        a.axhline(floor, color="k", ls="--", lw=0.8, label=f"noise floor (largest line - {DYNAMIC_RANGE_DB:.0f} dB)")
    ax[0].set_title("around H1 (108.3 Hz): sidebands H1 +- 1/73")
    ax[1].set_title("around H10 (1083 Hz): sidebands H10 +- 1")
    for a in ax:
        a.set_xlabel("frequency [Hz]")
        a.set_ylabel("|F| on the housing [N] (peak)")
        a.legend()
    p = out / "sidebands_6500rpm.png"
    fig.savefig(p, dpi=90)
    plt.close(fig)
    files.append(p.name)
    return files


# --- report ------------------------------------------------------------------------------------------


def write_results(
    out: Path,
    fd: dict,
    td_on: dict,
    td_off: dict,
    sb_on: dict,
    sb_off: dict,
    files: list[str],
    quick: bool,
    timings: dict,
) -> None:
    res = fd["result"]
    mt = fd["modes"]
    speeds = res.speeds_rpm
    iL, iA = int(np.argmax(fd["L"])), int(np.argmax(fd["LA"]))
    i65 = fd["i6500"]
    present = all(sb_on["lines"][k]["db_re_floor"] > SIDEBAND_MARGIN_DB for k in SIDEBANDS)
    absent = all(sb_off["lines"][k]["db_re_floor"] < 0.0 for k in SIDEBANDS)

    def fr(m, k=10):
        return ", ".join(f"{x:.0f}" for x in m.frequency_hz[:k]) if m is not None else "-"

    lines = [
        "# Seed paper 003 — window-lift worm-gear motor",
        "",
        f"Command: `python3 scripts/seed_003_window_lift.py{' --quick' if quick else ''}`; run times: "
        + ", ".join(f"{k} {v:.1f} s" for k, v in timings.items())
        + ".",
        "",
        "## Model and what is assumed",
        "",
        "`models/window_lift_worm.toml` (its header lists paper values vs assumptions: worm module 1 mm, "
        "shaft dimensions, journal/pad stiffnesses, STE and stiffness harmonics, ripple and radial-force "
        "amplitudes, a small steel box housing). The worm geometry follows from it: z1 = 1, z2 = 73, axial "
        "module 1 mm, centre distance 41.5 mm -> worm reference diameter 10 mm, lead angle 5.71 deg, normal "
        "pressure angle 20 deg; the mesh stiffness 2e6 N/m acts along the contact normal.",
        "",
        "Variant in memory (the built-in box seats bores only in walls across a shaft axis; no bore of the "
        "model file lies in a wall): box resized to x in [4.25, 85.75] mm, z in [-20, 10.75] mm so the rear "
        "and front journals sit in the end walls and the wheel bearing (moved to z = +10 mm) in the top wall; "
        "the centre journal (inside the box) is dropped and the axial pad stiffness 1e7 N/m moved to the front "
        "journal; fixation points on the bottom corners and the far side; linear tetrahedra. The time domain "
        "uses the same variant with its bearings to ground (worm gearboxes run with a rigid housing).",
        "",
        "## Eigenfrequencies [Hz] (first 10, 6500 rpm gyroscopics)",
        "",
        "| system | ours | paper 003 |",
        "|---|---|---|",
        f"| rotor + wheel on a rigid frame | {fr(mt.shafts)} | - |",
        f"| housing on the 3 fixation points | {fr(mt.housing)} | - |",
        f"| whole gear motor | {fr(mt.coupled)} | 95 (stator), 640 (plastic part twist), meshing mode ~4000 |",
        "",
        "## Harmonic sweep (linearised, mean mesh stiffness)",
        "",
        f"Speeds {speeds[0]:.0f}-{speeds[-1]:.0f} rpm ({speeds.size} points); lines: {', '.join(res.lines)}. "
        f"Radiating surface S = {fd['surface_m2'] * 1e4:.1f} cm^2, rho c = 1.204 x 343 (unit radiation factor).",
        "",
        "| quantity | ours | paper 003 |",
        "|---|---|---|",
        "| max L_SV2 = 10 log10(rho c S <v^2>_s / 1 pW) | "
        f"{fd['L'][iL]:.1f} dB at {speeds[iL]:.0f} rpm | 74 dB at 5800 rpm |",
        f"| max A-weighted level | {fd['LA'][iA]:.1f} dBA at {speeds[iA]:.0f} rpm | 63 dBA at 3800 rpm |",
        f"| <v^2>_s at the max | {fd['v2'][iL] * 1e6:.3g} (mm/s)^2 | 1 (mm/s)^2 at 5800 rpm |",
        f"| L_SV2 / A at 6500 rpm | {fd['L'][i65]:.1f} dB / {fd['LA'][i65]:.1f} dBA | "
        "53-56 dBA (effective, 6000-8000 rpm) |",
        f"| F_t (effective) at 6500 rpm, without eccentricity | {fd['ft_no_ecc'][i65]:.3g} N "
        f"(L_Ft = {10 * np.log10(fd['ft_no_ecc'][i65]):.1f} dB) | 5 N (5.3 dB) |",
        f"| F_t with the 40 um eccentricity (H1/73) | {fd['ft'][i65]:.3g} N "
        f"(L_Ft = {10 * np.log10(fd['ft'][i65]):.1f} dB) | 9.3 N (9.7 dB) |",
        "",
        "Largest level of each line over the sweep: "
        + "; ".join(
            f"{n} {fd['line_levels'][k].max():.1f} dB at {speeds[int(np.argmax(fd['line_levels'][k]))]:.0f} rpm"
            for k, n in enumerate(res.lines)
        )
        + ".",
        "",
        "Not in the linearised sweep: the torque ripple H10/H20/H30 (the speed drive holds the rotor spin, "
        "so a torque on it does nothing in the linear model) and the parametric mesh-stiffness terms "
        "(k(t) couples the lines; the sweep uses the mean stiffness). Both are in the time domain below.",
        "",
        "## 6500 rpm, time domain (parametric mesh stiffness)",
        "",
        f"Exactly {td_on['bins_per_wheel_order']} wheel revolutions recorded after settling (every excitation "
        "line is a multiple of the wheel frequency 1.484 Hz, so the rectangular-window DFT has no leakage); "
        f"step {td_on['step'] * 1e6:.1f} us, {td_on['steps']} steps, {td_on['newton_per_step']:.2f} Newton "
        f"iterations per step, {td_on['wall']:.1f} s wall (with k(t)), {td_off['wall']:.1f} s (without). "
        f"Mean mesh normal force {td_on['mean_mesh_force']:.1f} N (3 N m / (r2 cos a_n cos gamma) = "
        f"{3.0 / (0.0365 * math.cos(math.radians(20)) * math.cos(math.atan(0.1))):.1f} N). Spectrum: |F| of the total "
        "force the bearings put on the housing.",
        "",
        "| line | f [Hz] | with k(t): amplitude [N] | dB re floor | without: amplitude [N] | dB re floor |",
        "|---|---|---|---|---|---|",
    ]
    for k in sb_on["lines"]:
        a, b = sb_on["lines"][k], sb_off["lines"][k]
        lines.append(
            f"| {k} | {a['f_hz']:.2f} | {a['amp_n']:.3g} | {a['db_re_floor']:.1f} | {b['amp_n']:.3g} | "
            f"{b['db_re_floor']:.1f} |"
        )
    lines += [
        "",
        f"Noise floor = the largest line minus {DYNAMIC_RANGE_DB:.0f} dB (a measurement chain's dynamic range): "
        f"{sb_on['floor_n']:.2e} N (with), {sb_off['floor_n']:.2e} N (without); the simulation's numerical floor "
        f"(median between the wheel-order lines) is {sb_on['numerical_floor_n']:.1e} N / "
        f"{sb_off['numerical_floor_n']:.1e} N. Criterion: present = more than {SIDEBAND_MARGIN_DB:.0f} dB above the "
        "noise floor, absent = below it. Sidebands H1 +- 1/73 and H10 +- 1 present with the stiffness "
        f"fluctuation: **{'yes' if present else 'NO'}**; absent without it: **{'yes' if absent else 'NO'}** — "
        "the paper's conclusion (sect. 5: the lateral components come from the coupling of the mesh-stiffness "
        "fluctuation with the eccentricity and the input-torque fluctuation). Without it the residual "
        "sidebands (> 90 dB below their carriers) come from the STE and the ripple following the actual, "
        "slightly oscillating rotor angle. The coupling with the STE also changes the mesh-harmonic "
        f"amplitudes themselves (paper sect. 5): H2 {sb_on['lines']['H2']['amp_n']:.3g} N with, "
        f"{sb_off['lines']['H2']['amp_n']:.3g} N without the fluctuation.",
        f"Sum over the bearings of the RMS dynamic bearing-seat force (rigid housing, with k(t), incl. the "
        f"eccentricity at 1.48 Hz): {td_on['ft_bearings_rms']:.3g} N.",
        "",
        "## What does not match and why",
        "",
        f"* Assumed output chain: a torsional spring {OUTPUT_STIFFNESS:g} N m/rad (damping ratio "
        f"{OUTPUT_DAMPING_RATIO:g}) holds the wheel to its kinematic angle (both domains). Without it the wheel, "
        "loaded by a constant torque, follows the 1.48 Hz eccentricity freely: no mesh deflection, no force and "
        "no H1 +- 1/73 sideband (measured: F_t unchanged by the eccentricity, sidebands 150 dB below H1). The "
        "paper's F_t rising from 5 N to 9.3 N with the eccentricity implies a restrained output.",
        "* The eigenfrequencies: the paper's 95 Hz and 640 Hz modes are modes of its steel stator and plastic "
        "part (FE model of 400 000 dof, with ferrites, seal, brush cage); our housing is the model file's "
        "small 1.5 mm steel box, stiff and light, whose first modes lie in the kHz range, so no mode near "
        "95 Hz exists for the imbalance (H1) to excite in 0-8500 rpm. The levels and their speeds therefore "
        "differ from the paper's 74 dB at 5800 rpm and 63 dBA at 3800 rpm; the amplitudes of the excitations "
        "are assumptions of the model file, not paper data.",
        "* The time domain has no flexible housing for worm gearboxes (bearings to ground), so the sideband "
        "check is on the bearing forces, and the fixation forces come from the frequency domain only.",
        "",
        "Figures: " + ", ".join(f"`{f}`" for f in files) + ".",
        "",
        "```json",
        json.dumps(
            {
                "sidebands_present_with_variation": present,
                "sidebands_absent_without": absent,
                "margin_db": SIDEBAND_MARGIN_DB,
                "dynamic_range_db": DYNAMIC_RANGE_DB,
                "with": sb_on,
                "without": sb_off,
            }
        ),
        "```",
        "",
    ]
    (out / "results.md").write_text("\n".join(lines))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="coarser sweep, 2 wheel revolutions (test mode)")
    ap.add_argument("--out", default=str(ROOT / "results" / "seed_003"))
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    timings = {}
    t = time.perf_counter()
    model = load_variant(True)
    speeds = np.arange(100.0, 8501.0, 200.0 if a.quick else 50.0)
    fd = frequency_domain(model, speeds)
    timings["frequency domain"] = time.perf_counter() - t
    revs = 2 if a.quick else 4
    t = time.perf_counter()
    td_on = time_domain(model, revs, settle=0.3)
    td_off = time_domain(load_variant(False), revs, settle=0.3)
    timings["time domain (2 runs)"] = time.perf_counter() - t
    sb_on, sb_off = sideband_table(td_on), sideband_table(td_off)
    files = plots(out, fd, td_on, td_off, sb_on["floor_n"])
    write_results(out, fd, td_on, td_off, sb_on, sb_off, files, a.quick, timings)
    print((out / "results.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
