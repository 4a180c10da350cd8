"""Seed paper 000 (Zeman/Hajzman test gearbox, TE excitation): Table 1 eigenfrequencies, acoustic power
over speed (upper effective estimate and the three TE harmonics), acoustic power density on the housing
at a resonant speed (Figs. 3-6).

Usage: ``python3 scripts/seed_000_test_gearbox.py [--quick] [--out results/seed_000]``

Model: ``models/test_gearbox_te.toml`` as it is (flexible shafts on a locating/non-locating bearing arrangement,
a box housing updated to the paper's housing column with ``mbs-gearbox update``, the test rig's drive motor and load
machine on torsional couplings, kinematic TE ``Delta(t) = sum_k S_k sin(k w_z t)``, S = 5, 2.5, 1.67 um,
``mode = 'replace'``).

Mode pairing: paper 000 holds the driving and driven parts at constant speed ("It is supposed constant angular
speeds of the driving and driven parts of the system"), so its model has no modes of the drive motor and the load
machine themselves. Our test rig has them (the machines' rotors on their couplings and speed loops, below 20 Hz);
a mode whose kinetic energy lies mostly (> 50 %) in the motor and load-machine rotors is a test-rig machine mode,
listed apart, and the remaining modes pair with the paper's by order.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "test_gearbox_te.toml"
#: seed paper 000, Table 1 [Hz]
PAPER_TABLE = {
    "shafts": [104, 395, 426, 429, 455, 456, 463, 1689, 1737, 1821],
    "housing": [335, 463, 482, 518, 583, 671, 741, 819, 861, 996],
    "coupled": [104, 193, 310, 382, 402, 454, 455, 462, 483, 515],
}
PAPER_RESONANCE_RPM = 2350.0
#: issue 21's goals: Table 1 within 10 % for the first 10 modes of each column, the resonance within 5 %
FREQUENCY_TOLERANCE, RESONANCE_TOLERANCE = 0.10, 0.05
#: the driveline's rotors outside the gearbox (``linear_model`` blocks): the test rig's machines
MACHINES = ("motor", "load_machine")
#: a mode with more than this kinetic-energy share in the machines' rotors is a test-rig machine mode
MACHINE_SHARE = 0.5
#: peaks of the acoustic power within this many dB of the largest are reported as rivals for the resonance
RIVAL_DB = 1.0
#: the output of ``mbs-gearbox update`` that produced the housing of the model (before/after table)
HOUSING_UPDATE = "housing_update.txt"


def paper_rows(tab: dict, resonance_rpm: float) -> list[tuple[str, float, float, float, bool]]:
    """(quantity, paper, project, tolerance, pass) for every number of paper 000 the model produces: Table 1's
    three columns (modes 1-10) and the resonant speed.

    >>> rows = paper_rows({k: type("M", (), {"frequency_hz": [1.05 * f for f in v]}) for k, v in PAPER_TABLE.items()},
    ...                   2400.0)
    >>> len(rows), all(ok for *_, ok in rows)
    (31, True)
    """
    names = {"shafts": "shafts on a rigid frame", "housing": "housing", "coupled": "whole gearbox"}
    rows = []
    for key, label in names.items():
        for i, f_paper in enumerate(PAPER_TABLE[key]):
            f = float(tab[key].frequency_hz[i])
            rows.append(
                (
                    f"{label}, mode {i + 1} [Hz]",
                    float(f_paper),
                    f,
                    FREQUENCY_TOLERANCE,
                    abs(f / f_paper - 1.0) <= FREQUENCY_TOLERANCE,
                )
            )
    ok = abs(resonance_rpm / PAPER_RESONANCE_RPM - 1.0) <= RESONANCE_TOLERANCE
    rows.append(("resonance of the acoustic power [rpm]", PAPER_RESONANCE_RPM, resonance_rpm, RESONANCE_TOLERANCE, ok))
    return rows


def machine_modes(modes) -> np.ndarray:
    """Mask of the test-rig machine modes: kinetic-energy share of the machines' rotors > :data:`MACHINE_SHARE`.

    >>> m = type("M", (), {"subsystems": ("drive", "motor"), "energy": np.array([[0.9, 0.1], [0.2, 0.8]])})
    >>> machine_modes(m).tolist()
    [False, True]
    """
    cols = [i for i, s in enumerate(modes.subsystems) if s in MACHINES]
    return modes.energy[:, cols].sum(axis=1) > MACHINE_SHARE


def undamped_modes(lm, n: int):
    """The ``n`` lowest modes of ``lm`` at standstill without damping (paper 000, eq. (11)), with their types."""
    from dataclasses import replace

    from mbs_gearbox.frequency.modes import gearbox_modes

    return gearbox_modes(replace(lm, D=np.zeros_like(lm.D), G1=np.zeros_like(lm.G1)), 0.0, n)


def resonance_peaks(speeds: np.ndarray, level_db: np.ndarray, within_db: float = RIVAL_DB) -> list[int]:
    """Indices of the local maxima of ``level_db`` within ``within_db`` of the largest value, the largest first.

    >>> resonance_peaks(np.arange(7.0), np.array([0.0, 5.0, 1.0, 4.5, 0.0, 2.0, 1.0]))
    [1, 3]
    """
    L = np.asarray(level_db, float)
    inner = [j for j in range(1, L.size - 1) if L[j] >= L[j - 1] and L[j] > L[j + 1]]
    edges = [j for j in (0, L.size - 1) if L[j] == L.max()]
    peaks = sorted(set(inner + edges), key=lambda j: -L[j])
    return [j for j in peaks if L[j] >= L.max() - within_db]


def run(quick: bool, out: Path) -> dict:
    from mbs_gearbox.analysis.surface import power_level
    from mbs_gearbox.frequency import harmonic
    from mbs_gearbox.frequency.linear_model import linear_model
    from mbs_gearbox.frequency.modes import complex_modes
    from mbs_gearbox.model import load

    timings = {}
    t0 = time.perf_counter()
    model = load(MODEL)
    flexible = [s.name for s in model.shafts if s.flexible]
    # Table 1 at standstill without damping: eigenfrequencies of paper 000, eq. (11)
    rigid = linear_model(model, rigid_housing=True)
    lm = linear_model(model, prepared=rigid.prepared)
    timings["linear models"] = time.perf_counter() - t0

    M, D, K = lm.housing_mounted()
    full = {
        "shafts": undamped_modes(rigid, 16),
        "housing": complex_modes(M, 0 * D, K, {"housing": np.arange(M.shape[0])}, 10),
        "coupled": undamped_modes(lm, 16),
    }
    # the gearbox's own modes (paper 000's model) and the test rig's machine modes
    table, machines = {}, {}
    for key, m in full.items():
        rig = machine_modes(m) if key != "housing" else np.zeros(m.frequency_hz.size, bool)
        table[key] = m.select(keep=~rig)
        machines[key] = m.frequency_hz[rig]
    t1 = time.perf_counter()
    speeds = np.arange(200.0, 5001.0, 40.0 if quick else 10.0)
    res = harmonic.harmonic_sweep(model, speeds, lm=lm)
    timings["harmonic sweep"] = time.perf_counter() - t1
    P = res.erp  # (3 lines, speeds) [W]
    P_up = res.erp_upper
    i_res = int(np.argmax(P_up))
    n_res = float(res.speeds_rpm[i_res])
    files = figures(out, res, i_res)
    return {
        "model": model,
        "table": table,
        "full": full,
        "machines": machines,
        "res": res,
        "P": P,
        "P_up": P_up,
        "i_res": i_res,
        "n_res": n_res,
        "L_up": power_level(P_up),
        "files": files,
        "timings": timings,
        "flexible": flexible,
        "n_coordinates": lm.n,
    }


def figures(out: Path, res, i_res: int) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mbs_gearbox.analysis.surface import power_level
    from mbs_gearbox.report.figures import surface_erp_figure

    files = []
    fig, ax = plt.subplots(figsize=(9, 4.5), layout="constrained")
    ax.plot(res.speeds_rpm, power_level(res.erp_upper), "k", lw=1.6, label="upper effective estimate (eq. 19)")
    for k, name in enumerate(res.lines):
        ax.plot(res.speeds_rpm, power_level(np.maximum(res.erp[k], 1e-30)), lw=0.9, label=f"harmonic {k + 1} ({name})")
    ax.axvline(res.speeds_rpm[i_res], color="r", ls=":", lw=0.8)
    ax.set_xlabel("input speed n [rpm]")
    ax.set_ylabel("acoustic power P [dB re 1 pW], sigma = 1")
    ax.set_ylim(power_level(res.erp_upper).max() - 60, power_level(res.erp_upper).max() + 5)
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("overall acoustic power vs speed (cf. paper 000, Fig. 3)")
    p = out / "acoustic_power_vs_speed.png"
    fig.savefig(p, dpi=90)
    plt.close(fig)
    files.append(p.name)
    s = res.surface
    n = res.speeds_rpm[i_res]
    for line, tag, title in (
        (None, "upper", "upper effective estimates"),
        (0, "h1", "1st harmonic"),
        (2, "h3", "3rd harmonic"),
    ):
        w = res.power_density(i_res, line)
        f = surface_erp_figure(s["nodes"], s["faces"], w, f"acoustic power density at n = {n:.0f} rpm, {title}")
        p = out / f"power_density_{tag}.png"
        f.savefig(p, dpi=70)
        files.append(p.name)
    return files


def write_results(out: Path, r: dict, quick: bool, wall: float) -> None:
    res, tab, full, model = r["res"], r["table"], r["full"], r["model"]
    rows = paper_rows(tab, float(r["n_res"]))
    passed = sum(ok for *_, ok in rows)
    L = r["L_up"]
    i = r["i_res"]
    rivals = resonance_peaks(res.speeds_rpm, L)
    drv, ld = model.drive, model.load
    first = {k: (tab[k].frequency_hz[0], tab[k].types[0]) for k in ("shafts", "coupled")}
    lines = [
        "# Seed paper 000 — test gearbox excited by the kinematic transmission error",
        "",
        f"## Paper against project: {passed} of {len(rows)} within tolerance",
        "",
        "| quantity | paper | project | tolerance | pass/fail |",
        "|---|---|---|---|---|",
        *[
            f"| {q} | {a:.0f} | {b:.0f} | {100 * tol:.0f} % | {'pass' if ok else 'FAIL'} ({100 * (b / a - 1):+.0f} %) |"
            for q, a, b, tol, ok in rows
        ],
        "",
        "Pairing: by order within each column, after the test rig's machine modes are set apart (a mode with more "
        f"than {100 * MACHINE_SHARE:.0f} % of its kinetic energy in the drive motor's and the load machine's rotors; "
        "paper 000 holds the driving and driven parts at constant speed, so its model has no such modes). "
        f"Machine modes set apart: shafts column {_hz(r['machines']['shafts'])}, whole gearbox "
        f"{_hz(r['machines']['coupled'])}. The resonance is the speed of the largest upper-estimate acoustic power "
        f"of the sweep; peaks within {RIVAL_DB:g} dB of it: "
        + ", ".join(f"{res.speeds_rpm[j]:.0f} rpm ({L[j]:.1f} dB)" for j in rivals)
        + ("" if len(rivals) > 1 else " (no rival)")
        + ".",
        "",
        *WHY_LINES,
        "",
        f"Command: `PYTHONPATH=. python3 scripts/seed_000_test_gearbox.py{' --quick' if quick else ''}`; wall time "
        f"{wall:.1f} s (" + ", ".join(f"{k} {v:.1f} s" for k, v in r["timings"].items()) + ").",
        "",
        "## The model: assumed, calibrated, updated",
        "",
        "Model `models/test_gearbox_te.toml` (its header says the same). The paper gives no dimensions: spur pair "
        "30/60, module 3 mm, shafts 30/40 mm and the box are assumptions. Shafts flexible ("
        + ", ".join(r["flexible"])
        + f"; reduced shaft bodies); {r['n_coordinates']} coordinates in the coupled linear model (paper: 580).",
        "",
        f"* Driveline (paper 000: 'The shaft system is included by means of flexible torsional couplings into a drive "
        f"system. It is supposed constant angular speeds of the driving and driven parts'): drive motor "
        f"{drv.motor_inertia:g} kg m^2 on a coupling of {drv.coupling_stiffness:g} N m/rad, {drv.coupling_damping:g} "
        f"N m s/rad; load machine {ld.machine_inertia:g} kg m^2 on a coupling of {ld.coupling_stiffness:g} N m/rad, "
        f"{ld.coupling_damping:g} N m s/rad, both speed-controlled (PI, {drv.controller_bandwidth:g} Hz and "
        f"{ld.controller_bandwidth:g} Hz crossover). The paper gives no coupling numbers: the coupling stiffness is "
        "**calibrated** so that the torsional mode of the gear train between the two couplings lies at the paper's "
        "104 Hz, a calibration, not a prediction; the machine inertias are round test-rig values (they only move "
        "the machine modes). The linear model and `mbs-gearbox modes` contain the couplings, the rotors and the "
        "speed loops.",
        "* Bearings: locating/non-locating. Each shaft is located at its front station by a preloaded angular-contact "
        "ball pair (O arrangement, 25 deg, 50 N preload: axial stiffness from the Hertz contacts of the preloaded "
        "balls) and floats at the rear on a deep-groove ball bearing with C3 clearance (20 um). Without the locating "
        "pairs the shafts are axially held only by the unloaded deep-groove bearings' Hertz contacts (axial "
        "stiffness ~1e6 N/m) and the two lowest modes are axial (60, 111 Hz).",
        "* Housing: a steel box of the model's size (0.275 x 0.210 x 0.240 m, the wheel's tip circle inside), its "
        "wall thickness updated to the paper's housing column (mounted) with the project's updating command; "
        f"before/after below ({HOUSING_UPDATE}).",
        "",
        "## Table 1: eigenfrequencies [Hz] (undamped, at standstill; paper 000 eq. (11)) and mode types",
        "",
        "| nu | shafts on rigid frame: ours | type | paper | housing: ours | paper | whole gearbox: ours | type "
        "| paper |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for k in range(10):
        s, h, c = tab["shafts"], tab["housing"], tab["coupled"]
        lines.append(
            f"| {k + 1} | {s.frequency_hz[k]:.0f} | {s.types[k]} | {PAPER_TABLE['shafts'][k]} | {h.frequency_hz[k]:.0f}"
            f" | {PAPER_TABLE['housing'][k]} | {c.frequency_hz[k]:.0f} | {c.types[k]} | {PAPER_TABLE['coupled'][k]} |"
        )
    # Rayleigh's constraint theorem on the full spectra (machine modes included): the rigid frame is the coupled
    # system with the housing coordinates held
    fs, fc = full["shafts"].frequency_hz[:10], full["coupled"].frequency_hz[:10]
    below_shafts = bool(np.all(fc <= fs * (1 + 1e-9)))
    below_housing = bool(tab["coupled"].frequency_hz[0] < tab["housing"].frequency_hz[0])
    update = ROOT / "results" / "seed_000" / HOUSING_UPDATE
    lines += [
        "",
        "Housing column: the housing alone on its mounts (4 feet, 1e9 N/m each direction). Whole gearbox: shafts, "
        "driveline and housing coupled through the bearings.",
        "",
        "## Checks and what each would catch",
        "",
        f"* Mode 1 of the shafts column and of the whole gearbox is the driveline's torsional mode: "
        f"{first['shafts'][0]:.1f} Hz ({first['shafts'][1]}) and {first['coupled'][0]:.1f} Hz "
        f"({first['coupled'][1]}). The seed-000 test requires that its frequency doubles with four times the "
        "coupling stiffness and that no torsional mode stays near 104 Hz without the couplings (a kinematic drive "
        "and a load torque on the output shaft): it would catch a linear model that drops the driveline or a "
        "104 Hz that comes from elsewhere.",
        "* The seed-000 test replaces the locating pairs by the original deep-groove bearings and requires axial modes "
        "below 200 Hz to come back, and none in our model: it would catch a bearing model whose axial stiffness "
        "does not depend on the arrangement (no contact angle, no preload).",
        f"* Rayleigh's constraint theorem: every coupled eigenfrequency nu = 1..10 at or below the rigid-frame one "
        f"(**{below_shafts}**); the first coupled one below the first housing one (**{below_housing}**). This only "
        "catches a rigid-frame model that is not the coupled model with the housing held (another bearing or mesh "
        "stiffness in one of them), never a wrong gearbox.",
        "* The 31 verdicts of the opening table are recomputed by the test from the printed paper and project values "
        "and tolerances: a table that says 'pass' for a miss fails.",
        "",
        "## Housing update (`mbs-gearbox update`, before/after)",
        "",
        "```",
        update.read_text().rstrip() if update.exists() else f"({HOUSING_UPDATE} missing: run the update command)",
        "```",
        "",
        "## Acoustic power over speed (harmonic sweep, upper effective estimate, eq. 19/22, sigma = 1)",
        "",
        f"Speeds {res.speeds_rpm[0]:.0f}-{res.speeds_rpm[-1]:.0f} rpm, {res.speeds_rpm.size} points; lines "
        f"{', '.join(res.lines)} (TE 5, 2.5, 1.67 um). Largest upper-estimate acoustic power {L[i]:.1f} dB re 1 pW "
        f"({r['P_up'][i]:.3g} W) at **{r['n_res']:.0f} rpm** (paper: resonance at 2350 rpm; it gives no power "
        f"values in the text). Excitation frequencies there: "
        + ", ".join(f"{res.frequency_hz[k, i]:.0f} Hz" for k in range(len(res.lines)))
        + ".",
        "",
        "The six highest resonance peaks (local maxima) of the upper estimate:",
        "",
        "| n [rpm] | P [dB re 1 pW] | dominant harmonic |",
        "|---|---|---|",
    ]
    peaks = [j for j in range(1, L.size - 1) if L[j] > L[j - 1] and L[j] > L[j + 1]]
    peaks = sorted(peaks, key=lambda j: -L[j])[:6]
    for j in sorted(peaks):
        k = int(np.argmax(r["P"][:, j]))
        lines.append(f"| {res.speeds_rpm[j]:.0f} | {L[j]:.1f} | {k + 1} ({res.frequency_hz[k, j]:.0f} Hz) |")
    lines += [
        "",
        f"The power-density figures are at our resonant speed {r['n_res']:.0f} rpm (paper: 2350 rpm).",
        "Figures: " + ", ".join(f"`{f}`" for f in r["files"]) + " (cf. paper 000, Figs. 3-6).",
        "",
        "```json",
        json.dumps(
            {
                "coupled_below_shafts": below_shafts,
                "coupled_first_below_housing": below_housing,
                "resonance_rpm": r["n_res"],
                "rivals_rpm": [float(res.speeds_rpm[j]) for j in rivals],
                "paper_rows": [
                    {"quantity": q, "paper": a, "project": b, "tolerance": t, "pass": ok} for q, a, b, t, ok in rows
                ],
                "flexible_shafts": bool(r["flexible"]),
                "table": {k: [round(float(x), 2) for x in v.frequency_hz[:10]] for k, v in tab.items()},
                "types": {k: list(tab[k].types[:10]) for k in ("shafts", "coupled")},
                "machine_modes": {k: [round(float(x), 2) for x in v] for k, v in r["machines"].items()},
            }
        ),
        "```",
        "",
    ]
    (out / "results.md").write_text("\n".join(lines))


def _hz(f: np.ndarray) -> str:
    return ", ".join(f"{x:.1f} Hz" for x in f) or "none"


#: why the misses of the opening table miss (physics), for the model as committed (numbers from its run)
WHY_LINES = [
    "Why the misses miss (the model as committed):",
    "",
    "* Shafts on a rigid frame, modes 4-9 (+31 to +80 %, then -27 and -16 %): the paper's shaft system has seven "
    "modes packed into 395-463 Hz and then nothing up to 1689 Hz, i.e. the lateral and axial modes of both shafts on "
    "their bearings are nearly degenerate, which needs both shafts to have about the same bearing stiffness per "
    "mass. Our assumed shafts do not: the wheel shaft is about three times as heavy as the pinion shaft and the "
    "preloaded locating pairs are 3-7 times stiffer radially than the floating deep-groove bearings, so the same "
    "modes spread over 382-833 Hz, and the shafts' bending modes on the bearings fall at 1233 and 1463 Hz, below "
    "the paper's 1689 and 1737 Hz (our shafts are more slender or longer than the paper's). Matching this needs "
    "the paper's shaft and bearing dimensions, which it does not give; we did not fit the bearings to these six "
    "numbers.",
    "* Housing, mode 5 (-11 %): one free parameter (the wall thickness of a box of fixed outer size) sets the "
    "level of all ten modes; the spacing of the box's own panel modes differs from the paper's ANSYS housing "
    "(its shape is not given). The update (mounts clamped) has every mode within 10 % (mode 5 at -9.8 %); the "
    "table's housing stands on the model's 1e9 N/m mounts, as in the whole gearbox, and moves modes by a few per "
    "cent (mode 1 351 Hz against 340 Hz clamped: the two conditions do not bracket each other as a softer support "
    "would; reported to the lead).",
    "* Whole gearbox, modes 2-3 (+37 %, +17 %) and 7-10 (+11 to +14 %): our mode 2 (265 Hz) is the wheel shaft moving "
    "axially on its locating pair against the end wall's bending, mode 3 a lateral shaft mode on the compliant "
    "housing. The paper's coupled modes lie lower: its shafts couple more strongly into the housing (the six "
    "shaft modes near 400-460 Hz meet the housing modes at 335-583 Hz and split further down); ours start higher "
    "(see the shafts column) and split less.",
    "* Resonance (4350 rpm against 2350 rpm): our largest upper-estimate peaks (4180 and 4350 rpm, within 1 dB of "
    "each other) are the second mesh harmonic at 4.2-4.4 kHz, where the coupled model has a dense set of housing "
    "panel modes and the drive shaft's bending modes (4265 and 4409 Hz). That is at the top of the housing's "
    "reduction (60 fixed-interface modes; the 60th mode of the reduced housing with its mounts clamped is at "
    "3.8 kHz), the least converged part of the model; below 3.8 kHz the largest peak is 3630 rpm (first harmonic, "
    "1815 Hz). The paper's resonance at 2350 rpm would need a strong mode at 1175, 2350 or 3525 Hz, which follows "
    "from the unknown shaft, gear and housing dimensions.",
]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="coarser speed grid (test mode)")
    ap.add_argument("--out", default=str(ROOT / "results" / "seed_000"))
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    r = run(a.quick, out)
    write_results(out, r, a.quick, time.perf_counter() - t0)
    print((out / "results.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
