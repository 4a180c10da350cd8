"""Seed paper 001 (ISMA 2018): the two-stage helical test gearbox in its flexible housing.

``models/two_stage_helical.toml``: 28/43 and 33/38 helical stages (m_n 2.5 mm, beta 20 deg) with assumed
lead corrections, B71907 angular-contact pairs and roller bearings as stiffness maps, sliced DTE-table
meshes, the reduced FE box housing on four feet. The script

1. opens results.md with the table of every number of the paper the model can produce (paper, project,
   tolerance, verdict; ``seed_001_table``);
2. simulates operating points between 800 and 3500 rpm at 120 N m and writes the NVH report of each
   (bearing forces, surface velocities, ERP; ``report`` package);
3. simulates the 2000 rpm point once more without the lead corrections and compares K_Hbeta and the
   mesh-order levels (mesh force, bearing force and housing velocity at the mesh tones);
4. does the operational transfer-path analysis of paper sect. 6.2.2 at 2000 rpm: the loads of the four
   housing bearings (forces and moments) identified from 48 velocity channels at housing nodes near the
   bores with the FRFs of the housing alone on its mounts (``frequency.housing_frf``,
   ``analysis.identify_loads``), compared with the recorded bearing loads (direct vs indirect) at the
   mesh tones, and the path contributions to the housing point 'top' (paper eq. (6));
5. simulates a run-up from 1000 rpm at the paper's 125 rpm/s (1000 -> 3500 rpm in 20 s) and order-tracks
   it from a 21-pulse tacho on the input shaft (the paper's tacho gear had 21 teeth) at the mesh orders
   28 (stage 1) and 21.49 (stage 2, 33 x 28/43) and their second harmonics.

Run: ``python scripts/seed_001_two_stage.py [--quick] [--runup-time S] [--output DIR]``; the full mode's
run-up is the paper's 20 s (1000 -> 3500 rpm, about 20 min on one core); ``--runup-time 2`` runs its
first 2 s (1000 -> 1250 rpm) at the same acceleration.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import seed_001_table as st  # noqa: E402
import seeds_common as sc  # noqa: E402

TACHO_PULSES = 21
#: the paper's run-up: 1000 -> 3500 rpm in 20 s
RUNUP_FROM, RUNUP_TO, RUNUP_TIME = 1000.0, 3500.0, 20.0
RUNUP_RATE = (RUNUP_TO - RUNUP_FROM) / RUNUP_TIME
#: bearings of the paper's type B71907 (all its force sensors carry one) and the sensors' ranges (sect. 3.1)
SENSOR_BEARINGS = ("B1_input_front", "B3_counter_front", "B5_output_rear")
SENSOR_RADIAL_N, SENSOR_AXIAL_N = 2000.0, 1000.0
#: gears whose lead corrections the comparison run removes
CORRECTED = ("pinion_1", "pinion_2")
#: report figures kept for the 2000 rpm point (the others are summarised in results.md only)
KEEP_FIGURES = ("erp_spectrum.png", "bearing_B3_counter_front_spectrum.png", "point_top_velocity_spectrum.png")


def parse_args() -> argparse.Namespace:
    """``--quick`` (short runs for the tests), ``--runup-time`` and ``--output DIR``."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="short runs (minutes), for tests and development")
    ap.add_argument(
        "--runup-time",
        type=float,
        default=None,
        help=f"run-up length [s] at {RUNUP_RATE:g} rpm/s from {RUNUP_FROM:g} rpm (default: the paper's "
        f"{RUNUP_TIME:g} s, 0.08 s with --quick)",
    )
    ap.add_argument("--output", default=str(sc.ROOT / "results/seed_001/two_stage"), help="folder for results.md")
    a = ap.parse_args()
    if a.runup_time is not None and not 0.0 < a.runup_time <= RUNUP_TIME:
        ap.error(f"--runup-time must lie in (0, {RUNUP_TIME:g}] s, got {a.runup_time}")
    return a


def tacho_angle(t: np.ndarray, angle: np.ndarray, pulses: int) -> tuple[np.ndarray, np.ndarray]:
    """Angle of the input shaft rebuilt from a ``pulses``-per-revolution tacho (as measured): pulse
    times where the simulated spin angle passes ``2 pi j / pulses``, then ``angle_from_tacho``.
    Returns the times inside the pulse train and the angle there."""
    from mbs_gearbox.analysis import angle_from_tacho

    a = np.abs(angle - angle[0])
    marks = np.arange(np.ceil(a[0] * pulses / (2 * np.pi)), np.floor(a[-1] * pulses / (2 * np.pi)) + 1)
    pulse_t = np.interp(marks * 2 * np.pi / pulses, a, t)
    inside = (t >= pulse_t[0]) & (t <= pulse_t[-1])
    return inside, angle_from_tacho(pulse_t, pulses, t[inside])


def mean_speed_hz(data, shaft: str) -> float:
    """Mean spin speed of ``shaft`` over the record [rev/s] (absolute value)."""
    from mbs_gearbox.record import topics as T

    return float(abs(np.mean(data.group(T.shaft_speed(shaft)).channel("speed")))) / (2 * np.pi)


def mesh_order(data, pair: str, shaft: str = "input") -> float:
    """Mesh cycles of ``pair`` per revolution of ``shaft`` over the record: the recorded mesh-cycle position
    (the one the transmission-error table is read at) unwrapped, against the shaft's spin angle."""
    from mbs_gearbox.record import topics as T

    g = data.group(T.mesh_dte(pair))
    cycles = np.unwrap(2 * np.pi * g.channel("position")) / (2 * np.pi)
    sp = data.group(T.shaft_speed(shaft))
    angle = np.interp(g.time, sp.time, sp.channel("angle"))
    return float(abs((cycles[-1] - cycles[0]) / ((angle[-1] - angle[0]) / (2 * np.pi))))


def mesh_levels(data, tones: dict[str, float]) -> dict[str, float]:
    """Mesh-order levels of one operating point at the tones ``tones`` [Hz]: the line-of-action force of the
    tone's own mesh, the force vector of bearing B3 and the velocity vector of housing point 'top' (peak
    amplitudes, vector norm of the components' tone amplitudes)."""
    from mbs_gearbox.record import topics as T

    out = {}
    for label, f in tones.items():
        pair = label.split()[0]
        g = data.group(T.mesh_dte(pair))
        out[f"{label} mesh force [N]"] = sc.tone_amplitude(g.channel("force"), g.sample_rate, f)
        for what, topic, unit in (
            ("B3 |F|", T.bearing_force("B3_counter_front"), "N"),
            ("top |v|", T.housing_point_velocity("top"), "mm/s"),
        ):
            g = data.group(topic)
            a = [sc.tone_amplitude(g.values[:, j], g.sample_rate, f) for j in range(3)]
            out[f"{label} {what} [{unit}]"] = float(np.linalg.norm(a)) * (1e3 if unit == "mm/s" else 1.0)
    return out


def bearing_force_extremes(data) -> tuple[float, float]:
    """Largest radial and axial force [N] over the record of the B71907 bearings (shafts along z)."""
    from mbs_gearbox.record import topics as T

    radial = axial = 0.0
    for b in SENSOR_BEARINGS:
        F = data.group(T.bearing_force(b)).values
        radial = max(radial, float(np.hypot(F[:, 0], F[:, 1]).max()))
        axial = max(axial, float(np.abs(F[:, 2]).max()))
    return radial, axial


#: OTPA target point (paper eq. (6): contributions of the paths to one response)
OTPA_TARGET = "top"
#: OTPA indicators: surface nodes per housing bore on the wall's outer face, at this distance from its axis
OTPA_PER_BORE, OTPA_RADIUS = 4, 0.04
#: the truncated identification shown beside the full one (singular values below 1 % of the largest dropped)
OTPA_RCOND = 1e-2


def otpa_two_stage(lm, data, tones: dict[str, float], target: str, fig_path: Path) -> tuple[dict, list, list]:
    """Operational TPA of one operating point (seed 001 sect. 6.2.2): the bearing loads on the housing
    identified from housing indicator velocities with the housing's FRFs, against the recorded loads;
    the contributions of each bearing to the target point's velocity. Returns the numbers for
    results.json and the rows of the two results.md tables."""
    import matplotlib.pyplot as plt

    from mbs_gearbox.analysis import amplitude_spectrum, identify_loads, path_contributions
    from mbs_gearbox.frequency import bearing_load_inputs, housing_bearings, housing_frf, housing_node_outputs
    from mbs_gearbox.record import topics as T

    names = housing_bearings(lm)
    body = lm.housing
    nodes = sc.indicator_nodes(lm, names, OTPA_RADIUS, OTPA_PER_BORE)
    t, v_ind = sc.housing_node_velocity(lm, data, [i for n in names for i in nodes[n]])
    # the node-velocity recovery at the named points against their recorded velocities (same kinematics)
    pts = sorted(body.points)
    _, v_pts = sc.housing_node_velocity(lm, data, [body.points[p] for p in pts])
    rec = np.hstack([data.group(T.housing_point_velocity(p)).values for p in pts])
    kin_err = float(np.abs(v_pts - rec).max() / np.abs(rec).max())
    groups = [data.group(T.bearing_force(n)) for n in names]
    if not all(np.array_equal(g.time, t) for g in groups):
        raise ValueError("bearing forces and housing state are not sampled at the same times")
    fs = sc.sample_rate(t)

    def spectrum(x: np.ndarray):
        return amplitude_spectrum(x - x.mean(0), fs, "hann", "peak")

    Y = spectrum(v_ind)
    F_all = spectrum(np.hstack([g.values for g in groups])).values  # 6 load components per bearing
    V = spectrum(data.group(T.housing_point_velocity(target)).values).values
    keep = (Y.frequency > 0) & (Y.frequency <= 3000.0)
    freq = Y.frequency[keep]
    A, labels = bearing_load_inputs(lm, names, ("Fx", "Fy", "Fz", "Mx", "My", "Mz"))
    H_ind = housing_frf(lm, freq, housing_node_outputs(lm, [i for n in names for i in nodes[n]]), A)
    H_tgt = housing_frf(lm, freq, housing_node_outputs(lm, [body.points[target]]), A)
    y, F, v = Y.values[keep], F_all[keep], V[keep]
    full = identify_loads(H_ind, y, paths=labels, frequency=freq, direct=F)
    force_cols = [k for k, lab in enumerate(labels) if lab.rsplit(".", 1)[1].startswith("F")]
    forces_only = identify_loads(
        H_ind[:, :, force_cols], y, paths=[labels[k] for k in force_cols], frequency=freq, direct=F[:, force_cols]
    )
    truncated = identify_loads(H_ind, y, rcond=OTPA_RCOND, paths=labels, frequency=freq, direct=F)
    c_id = path_contributions(H_tgt, full.loads, labels)
    c_dir = path_contributions(H_tgt, F, labels)

    def per_bearing(x: np.ndarray, comps: slice) -> np.ndarray:
        """(n_lines, n_bearings) vector norm of the components ``comps`` of each bearing."""
        return np.linalg.norm(x.reshape(len(x), len(names), 6)[:, :, comps], axis=2)

    f_err = per_bearing(full.loads - F, slice(0, 3)) / per_bearing(F, slice(0, 3))
    m_err = per_bearing(full.loads - F, slice(3, 6)) / per_bearing(F, slice(3, 6))
    tr_err = per_bearing(truncated.loads - F, slice(0, 3)) / per_bearing(F, slice(0, 3))
    fo = forces_only.loads.reshape(len(freq), len(names), 3)
    fo_err = np.linalg.norm(fo - F.reshape(len(freq), len(names), 6)[:, :, :3], axis=2) / per_bearing(F, slice(0, 3))
    consistency = np.linalg.norm(y - np.einsum("fip,fp->fi", H_ind, F), axis=1) / np.linalg.norm(y, axis=1)

    def by_bearing(c) -> np.ndarray:  # (n_lines, n_bearings) |sum of a bearing's six contributions|
        return np.linalg.norm(c.contributions.reshape(len(freq), 3, len(names), 6).sum(axis=3), axis=1)

    tone_res, rows, tone_rows = {}, [], []
    for h, ft in tones.items():
        j = int(np.argmin(np.abs(freq - ft)))  # the line nearest to the tone
        tgt_err = float(np.linalg.norm(c_id.total[j] - v[j]) / np.linalg.norm(v[j]))
        tgt_err_dir = float(np.linalg.norm(c_dir.total[j] - v[j]) / np.linalg.norm(v[j]))
        tone_res[h] = {
            "f_hz": float(freq[j]),
            "condition": float(full.condition[j]),
            "consistency": float(consistency[j]),
            "force_error": dict(zip(names, f_err[j].tolist())),
            "moment_error": dict(zip(names, m_err[j].tolist())),
            "force_error_forces_only": dict(zip(names, fo_err[j].tolist())),
            "force_error_truncated": dict(zip(names, tr_err[j].tolist())),
            "kept_truncated": int(truncated.kept[j]),
            "target_sum_error": tgt_err,
            "target_sum_error_direct_loads": tgt_err_dir,
            "contribution_identified": dict(zip(names, by_bearing(c_id)[j].tolist())),
            "contribution_direct": dict(zip(names, by_bearing(c_dir)[j].tolist())),
            "target": float(np.linalg.norm(v[j])),
        }
        tone_rows.append(
            [
                f"{h} ({freq[j]:.0f} Hz)",
                f"{full.condition[j]:.3g}",
                f"{100 * consistency[j]:.1f}",
                f"{100 * tgt_err_dir:.1f}",
                f"{100 * tgt_err:.1f}",
                f"{np.linalg.norm(v[j]) * 1e3:.4f}",
            ]
            + [f"{1e3 * by_bearing(c_id)[j, i]:.4f} ({1e3 * by_bearing(c_dir)[j, i]:.4f})" for i in range(len(names))]
        )
        for i, n in enumerate(names):
            d = np.linalg.norm(F[j].reshape(len(names), 6)[i, :3])
            e = np.linalg.norm(full.loads[j].reshape(len(names), 6)[i, :3])
            rows.append(
                [
                    f"{h} ({freq[j]:.0f} Hz)",
                    n,
                    f"{d:.3g}",
                    f"{e:.3g}",
                    f"{100 * f_err[j, i]:.1f}",
                    f"{20 * np.log10(f_err[j, i]):.1f}",
                    f"{np.linalg.norm(F[j].reshape(len(names), 6)[i, 3:]):.3g}",
                    f"{100 * m_err[j, i]:.1f}",
                    f"{100 * fo_err[j, i]:.0f}",
                    f"{100 * tr_err[j, i]:.0f} ({truncated.kept[j]} of {len(labels)})",
                ]
            )
    ok = [h for h, r in tone_res.items() if r["consistency"] < 0.1]
    best = min(tone_res, key=lambda h: tone_res[h]["consistency"])
    res = {
        "paths": len(labels),
        "indicators": full.n_indicators,
        "overdetermination": full.overdetermination,
        "indicator_nodes": nodes,
        "kinematics_error": kin_err,
        "tones": tone_res,
        "consistent_tones": ok,
        "worst_force_error_consistent": max((max(tone_res[h]["force_error"].values()) for h in ok), default=None),
        "best_tone": best,
        "best_tone_worst_force_error": max(tone_res[best]["force_error"].values()),
        "best_tone_best_forces_only_error": min(tone_res[best]["force_error_forces_only"].values()),
    }

    fig, axs = plt.subplots(1, 2, figsize=(12, 4.5))
    for i, n in enumerate(names):
        (ln,) = axs[0].semilogy(freq, per_bearing(F, slice(0, 3))[:, i], lw=1, label=f"{n} direct")
        axs[0].semilogy(freq, per_bearing(full.loads, slice(0, 3))[:, i], "o", ms=3, color=ln.get_color())
    for ft in tones.values():
        axs[0].axvline(ft, color="0.7", ls=":", lw=0.8)
    axs[0].set_xlabel("frequency [Hz]")
    axs[0].set_ylabel("|F| bearing force on the housing [N]")
    axs[0].set_title("direct (lines) vs identified from 48 housing indicators (dots)", fontsize=9)
    axs[0].legend(fontsize=7)
    axs[0].grid(alpha=0.3, which="both")
    x = np.arange(len(tones))
    for i, n in enumerate(names):
        axs[1].bar(x + (i - 2) * 0.16, [1e3 * tone_res[h]["contribution_identified"][n] for h in tones], 0.16, label=n)
    axs[1].plot(x - 0.08, [1e3 * tone_res[h]["target"] for h in tones], "k_", ms=30, mew=2, label="simulated |v|")
    axs[1].set_xticks(x, [f"{h}\n{tone_res[h]['f_hz']:.0f} Hz" for h in tones], fontsize=8)
    axs[1].set_ylabel(f"|v| at '{target}' [mm/s]")
    axs[1].set_title("path contributions (identified loads x FRF), seed 001 eq. (6)", fontsize=9)
    axs[1].legend(fontsize=7)
    sc.save_fig(fig, fig_path)
    return res, rows, tone_rows


def otpa_markdown(o: dict, rows: list, tone_rows: list, rpm: float) -> list[str]:
    """The OTPA section of results.md from :func:`otpa_two_stage`'s results."""
    L = [
        f"## Operational transfer path analysis ({rpm:.0f} rpm)",
        "",
        "Seed 001 sect. 6.2.2 / eq. (6): the path loads are identified from indicator responses with FRFs and "
        "compared with the directly measured (here: recorded) bearing forces; the contributions `H_ki F_i` of the "
        "paths to a target response add up to it.",
        "",
        f"- Paths: the {len(o['indicator_nodes'])} bearings seated in the housing with all six load "
        f"components each ({o['paths']} paths; the pilot bearing B2 joins two shafts and is no housing "
        "path). The angular-contact pairs carry tilting moments into their bores, so the moments are paths of "
        "their own: the forces-only identification (last but one column) leaves them out and fails.",
        f"- Indicators: {OTPA_PER_BORE} surface nodes per bore on the wall's outer face, {1e3 * OTPA_RADIUS:.0f} mm "
        f"from the bore axis, 3 velocity components each ({o['indicators']} channels, "
        f"{o['overdetermination']:.1f}x over-determined). The model's four named points are too few (12 "
        "channels) for 24 paths; the indicator velocities are recovered from the recorded housing state (mode rows "
        "x modal velocities plus the frame motion), which reproduces the recorded named points to "
        f"{o['kinematics_error']:.1e} (relative).",
        "- FRFs: the housing alone on its mounts (`frequency.housing_frf`, the decoupled receiver: the "
        "convention under which `y = H F` holds with the coupled bearing loads the time domain records; the "
        "assembled gearbox's FRFs would need blocked forces instead). Spectra: Hann window over the whole record "
        "for loads and responses alike; loads per line by the pseudo-inverse (`analysis.identify_loads`, no "
        "truncation: the condition numbers stay moderate and the data hold no measurement noise). The last column "
        "drops the singular values below 1 % of the largest: the weak directions carry real load content here "
        "(the record's error is not noise-like), so truncation only adds a bias.",
        "- Consistency `||y - H F_direct|| / ||y||`: how far the windowed spectra of this finite record satisfy "
        "`y = H F` at the line (window smearing of the lightly damped FRFs, the decaying start transient, the "
        "FFRF housing's non-linear terms). It is the floor of the identification error at that line; the table "
        "at the top takes the line where it is smallest.",
        "",
        "Direct vs identified bearing forces (force vector of each bearing, peak amplitudes) at the mesh tones:",
        "",
    ]
    L += sc.md_table(
        [
            "tone",
            "bearing",
            "|F| direct [N]",
            "|F| identified [N]",
            "force error [%]",
            "[dB]",
            "|M| direct [N m]",
            "moment error [%]",
            "forces-only paths: force error [%]",
            f"truncated (rcond {OTPA_RCOND:g}): force error [%] (singular values kept)",
        ],
        rows,
    )
    L += [
        f"Contributions of each bearing (its six components) to the velocity of point '{OTPA_TARGET}' [mm/s, "
        "peak], from the identified loads (in brackets: from the direct loads); the contributions add as complex "
        "vectors, with phase:",
        "",
    ]
    L += sc.md_table(
        [
            "tone",
            "condition",
            "consistency [%]",
            "sum of contributions (direct loads) vs simulated [%]",
            "sum (identified loads) vs simulated [%]",
            f"simulated |v_{OTPA_TARGET}|",
        ]
        + list(o["indicator_nodes"]),
        tone_rows,
    )
    ok = o["consistent_tones"]
    L += [
        "Errors are relative to each bearing's own load: the cylindrical roller bearing B4 carries small tilting "
        "moments, so its relative moment error is large while its force is identified.",
        "",
        "What the check catches: wrong FRFs (input map, axes, mounts, damping), wrong indicator kinematics, a path "
        "left out (the forces-only column), a wrong pseudo-inverse, or recorded loads that are not the loads on the "
        "housing: each breaks the agreement of identified and recorded loads at the consistent lines "
        f"(consistency < 10 %: {', '.join(ok) if ok else 'none in this record'}).",
        "",
    ]
    return L


def main() -> None:
    args = parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mbs_gearbox.analysis import order_cuts, waterfall
    from mbs_gearbox.frequency import linear_model
    from mbs_gearbox.model import load
    from mbs_gearbox.parts import derive
    from mbs_gearbox.record import Run
    from mbs_gearbox.record import topics as T
    from mbs_gearbox.report import write_report
    from mbs_gearbox.simulate.operating_point import run_operating_point, run_runup
    from mbs_gearbox.studies.variation import variant_model
    from mbs_gearbox.summary import info_table

    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    work = out / "_work"
    work.mkdir(exist_ok=True)
    timer = sc.Timer()
    path = sc.MODELS / "two_stage_helical.toml"
    model = load(path)
    bare = variant_model(
        path, tuple((f"gears[{g}].microgeometry.{k}", 0.0) for g in CORRECTED for k in ("lead_slope", "crowning"))
    )
    torque = 120.0
    if args.quick:
        points, duration, step = [2000.0], 0.01, 2e-5
        ramp, ramp_step = args.runup_time or 0.08, 2e-5  # 1.3 revolutions: the shortest record the order cuts take
        model, bare = (sc.with_settle_time(m, 0.02) for m in (model, bare))
    else:
        points, duration, step = [800.0, 2000.0, 3500.0], 0.06, None
        ramp, ramp_step = args.runup_time or RUNUP_TIME, 2e-5
    ramp_to = RUNUP_FROM + RUNUP_RATE * ramp
    res: dict = {"quick": args.quick, "points_rpm": points, "duration_s": duration, "ramp_s": ramp}
    info = {k: info_table(derive(m)) for k, m in (("with", model), ("without", bare))}
    pairs = info["with"]["gear_pairs"]
    timer.lap("gear data and static face loads, with and without the lead corrections")

    # --- operating points + NVH report -----------------------------------------------------------
    op_rows, erp_rows, wall_op = [], [], {}
    runs = {}
    for rpm in points:
        name = f"op_{rpm:.0f}rpm_{torque:.0f}Nm"
        r = run_operating_point(
            model,
            speed_rpm=rpm,
            torque=torque,
            duration=duration,
            output=work / f"{name}.mcap",
            time_step=step,
            progress=False,
        )
        wall_op[name] = timer.lap(f"operating point {rpm:.0f} rpm / {torque:.0f} N m, {duration} s recorded")
        runs[rpm] = r
        rep = write_report(r.output, work / name)
        timer.lap(f"NVH report {name}")
        s = rep.summary
        keep = out / f"report_{rpm:.0f}rpm"
        if keep.exists():
            shutil.rmtree(keep)
        keep.mkdir()
        shutil.copy(work / name / "summary.md", keep / "summary.md")
        if rpm == 2000.0 or len(points) == 1:
            for f in KEEP_FIGURES:
                if (work / name / f).exists():
                    shutil.copy(work / name / f, keep / f)
        for b, per in s["bearings"].items():
            for ch in ("Fx", "Fy", "Fz"):
                d = per[ch]
                op_rows.append(
                    [
                        f"{rpm:.0f}",
                        b,
                        ch,
                        f"{d['mean_N']:.0f}",
                        f"{d['rms_fluctuation_N']:.2f}",
                        f"{d['amplitude_stage_1_1x_N']:.2f}",
                        f"{d['amplitude_stage_2_1x_N']:.2f}",
                    ]
                )
        e = s["erp"]
        erp_rows.append(
            [f"{rpm:.0f}", f"{e['total_dB_re_1pW']:.1f}"]
            + [
                f"{e['harmonics'][h]['erp_dB_re_1pW']:.1f}"
                for h in ("stage_1 1x", "stage_2 1x", "stage_1 2x", "stage_2 2x")
            ]
        )
        res.setdefault("erp_total_db", {})[f"{rpm:.0f}"] = e["total_dB_re_1pW"]
        res.setdefault("mesh_force", {})[f"{rpm:.0f}"] = s["meshes"]
    rpm_ref = 2000.0 if 2000.0 in runs else points[0]
    data = {rpm: Run(r.output) for rpm, r in runs.items()}
    d_ref = data[rpm_ref]

    # --- the same point without the lead corrections ----------------------------------------------
    r_bare = run_operating_point(
        bare,
        speed_rpm=rpm_ref,
        torque=torque,
        duration=duration,
        output=work / "op_without_lead_corrections.mcap",
        time_step=step,
        progress=False,
    )
    timer.lap(f"operating point {rpm_ref:.0f} rpm without the lead corrections")
    f_in = mean_speed_hz(d_ref, "input")
    orders = {p: pairs[p]["mesh_order_of_input"] for p in pairs}
    tones = {f"{p} {h}x": h * o * f_in for h in (1, 2) for p, o in orders.items()}
    levels = {"with": mesh_levels(d_ref, tones), "without": mesh_levels(Run(r_bare.output), tones)}
    k_dyn = {"with": runs[rpm_ref].summary["face_load"], "without": r_bare.summary["face_load"]}
    lead_rows = [
        [
            f"{p} K_Hbeta static (`mbs-gearbox info`)",
            f"{info['without']['gear_pairs'][p]['static_K_Hbeta']:.3f}",
            f"{info['with']['gear_pairs'][p]['static_K_Hbeta']:.3f}",
            "",
        ]
        for p in pairs
    ] + [
        [
            f"{p} K_Hbeta of the run (`solver.face_load`)",
            f"{k_dyn['without'][p]['K_Hbeta']:.3f}",
            f"{k_dyn['with'][p]['K_Hbeta']:.3f}",
            "",
        ]
        for p in pairs
    ]
    lead_rows += [
        [
            k,
            f"{levels['without'][k]:.4g}",
            f"{levels['with'][k]:.4g}",
            f"{20 * np.log10(v / levels['without'][k]):+.1f}",
        ]
        for k, v in levels["with"].items()
    ]
    res["lead_corrections"] = {"levels": levels, "face_load": k_dyn}
    res["lead_corrections"]["static_K_Hbeta"] = {
        w: {p: info[w]["gear_pairs"][p]["static_K_Hbeta"] for p in pairs} for w in info
    }

    # --- OTPA at the 2000 rpm (or only) point ----------------------------------------------------
    lm = linear_model(model, torque=torque)
    otpa_res, otpa_rows, tone_rows = otpa_two_stage(lm, d_ref, tones, OTPA_TARGET, out / "otpa_top.png")
    res["otpa"] = otpa_res
    timer.lap("OTPA (loads from housing indicators, housing FRFs on the mounts)")

    # --- run-up and order tracking -------------------------------------------------------------
    r = run_runup(
        model,
        from_rpm=RUNUP_FROM,
        to_rpm=ramp_to,
        ramp_time=ramp,
        torque=torque,
        output=work / "runup.mcap",
        time_step=ramp_step,
        progress=False,
        settle_time=0.02 if args.quick else None,
    )
    t_ru = timer.lap(f"run-up {RUNUP_FROM:.0f} -> {ramp_to:.0f} rpm in {ramp} s (step {ramp_step} s)")
    d = Run(r.output)
    sp = d.group(T.shaft_speed("input"))
    rpm_t = np.abs(sp.channel("speed")) * 30 / np.pi
    # the record may begin with the rest of the hold at the start speed: the slope is fitted on the ramp
    ramping = rpm_t > RUNUP_FROM + 0.1 * (ramp_to - RUNUP_FROM)
    rate = float(np.polyfit(sp.time[ramping], rpm_t[ramping], 1)[0]) if ramping.sum() > 10 else float("nan")
    inside, ang = tacho_angle(sp.time, sp.channel("angle"), TACHO_PULSES)
    t = sp.time[inside]
    vel = d.group(T.housing_point_velocity("top"))
    b3 = d.group(T.bearing_force("B3_counter_front"))
    sig = {
        "housing top vy [m/s]": np.interp(t, vel.time, vel.values[:, 1]),
        "bearing B3 Fy [N]": np.interp(t, b3.time, b3.values[:, 1]),
    }
    ru_orders = {f"{p} {h}x": h * o for h in (1, 2) for p, o in orders.items()}
    n_rev = (ang[-1] - ang[0]) / (2 * np.pi)
    block = min(8, max(1, int(n_rev // 3)))  # at least 3 blocks; quick runs hold a revolution only
    cuts, order_res = {}, {}
    for k, x in sig.items():
        c = order_cuts(
            t, x - x.mean(), ang, list(ru_orders.values()), block_revolutions=block, samples_per_rev=256, overlap=0.75
        )
        cuts[k] = c
        order_res[k] = {lab: float(np.max(c.amplitude[:, j])) for j, lab in enumerate(ru_orders)}
    res["runup"] = {
        "to_rpm": ramp_to,
        "rate_rpm_per_s": rate,
        "revolutions": n_rev,
        "block_revolutions": block,
        "max_order_amplitude": order_res,
        "wall_per_sim_s": t_ru / ramp,
    }
    wf = waterfall(
        t,
        sig["housing top vy [m/s]"] - sig["housing top vy [m/s]"].mean(),
        ang,
        axis="order",
        block_revolutions=block,
        samples_per_rev=256,
        overlap=0.75,
    )
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.5))
    a = axs[0]
    m = wf.axis <= 70
    img = a.pcolormesh(
        wf.axis[m], wf.speed * 30 / np.pi, 20 * np.log10(np.abs(wf.amplitude[:, m]) + 1e-12), shading="auto"
    )
    fig.colorbar(img, ax=a, label="dB re 1 m/s")
    for o in ru_orders.values():
        a.axvline(o, color="w", ls=":", lw=0.6)
    a.set_xlabel("order of the input shaft (21-pulse tacho)")
    a.set_ylabel("input speed [rpm]")
    a.set_title("run-up waterfall, housing 'top' vy (cf. seed 001 Fig. 11)", fontsize=9)
    a = axs[1]
    c = cuts["housing top vy [m/s]"]
    for j, lab in enumerate(ru_orders):
        a.semilogy(c.speed * 30 / np.pi, c.amplitude[:, j] + 1e-12, label=f"order {ru_orders[lab]:.2f} ({lab})")
    a.set_xlabel("input speed [rpm]")
    a.set_ylabel("order amplitude [m/s]")
    a.set_title("order cuts", fontsize=9)
    a.legend(fontsize=7)
    a.grid(alpha=0.3, which="both")
    sc.save_fig(fig, out / "runup_orders.png")
    timer.lap("order tracking and figures")

    # --- the paper's numbers ---------------------------------------------------------------------
    ratio = mean_speed_hz(d_ref, "input") / mean_speed_hz(d_ref, "output")
    t_out = runs[rpm_ref].summary["drive_torque_mean"] * ratio
    meas_order = {p: mesh_order(d_ref, p) for p in pairs}
    extremes = [bearing_force_extremes(x) for x in data.values()]
    radial, axial = max(e[0] for e in extremes), max(e[1] for e in extremes)
    best = otpa_res["best_tone"]
    bt = otpa_res["tones"][best]
    speeds = {rpm: 60 * mean_speed_hz(x, "input") for rpm, x in data.items()}
    quick_why = "quick mode runs the 2000 rpm point only"
    rows = [
        st.Row(
            "overall ratio (measured mean input / output speed, 2000 rpm)",
            "1.768 (43/28 x 38/33)",
            f"{ratio:.4f}",
            "± 0.0005",
            catches="wrong tooth numbers, gears on the wrong shafts, a kinematic chain that slips",
        ),
        *(
            st.Row(
                f"centre distance {p} [mm] (working, from the profile shifts)",
                "95",
                f"{1e3 * pairs[p]['working_centre_distance_m']:.3f}",
                "± 0.5",
                catches=f"profile shifts ignored (reference {1e3 * pairs[p]['reference_centre_distance_m']:.3f} mm) "
                "or a wrong module or helix angle",
            )
            for p in pairs
        ),
        *(
            st.Row(
                f"mesh order {p} (simulated mesh cycles per input revolution, 2000 rpm)",
                f"{orders[p]:.4f} (Table 1 teeth)",
                f"{meas_order[p]:.4f}",
                "± 0.01",
                catches="a mesh law that reads its transmission-error table at a wrong tooth count or ratio "
                "(orders 27/29, 20.84/22.0 for a tooth off by one)",
            )
            for p in pairs
        ),
        st.Row(
            "output torque from the mean drive torque x measured ratio, 2000 rpm [N m]",
            "120 (max. torque)",
            f"{t_out:.2f}",
            "± 0.6",
            catches="load torque on the wrong shaft or scaled by a ratio, power created or lost in meshes or "
            "bearings (the model has no friction losses, so the power balance is exact up to the vibration)",
        ),
        *(
            st.Row(
                f"operating range {lab} end: measured mean input speed [rpm]",
                f"{rpm:.0f}",
                f"{speeds[rpm]:.1f}" if rpm in speeds else "-",
                "± 1" if rpm in speeds else None,
                why=quick_why,
                catches="a drive that does not hold the point's speed (controller, start)",
            )
            for lab, rpm in (("lower", 800.0), ("upper", 3500.0))
        ),
        st.Row(
            "largest radial force on a B71907 bearing (B1, B3, B5; all points) [N]",
            "±2000 (sensor range, sect. 3.1)",
            f"{radial:.0f}",
            f"<= {SENSOR_RADIAL_N:.0f}",
            catches="bearing loads wrong by a lever or unit factor (the sensors were sized for these loads)",
        ),
        st.Row(
            "largest axial force on a B71907 bearing [N]",
            "±1000 (sensor range, sect. 3.1)",
            f"{axial:.0f}",
            f"<= {SENSOR_AXIAL_N:.0f}",
            catches="helix hands that add the axial forces on a shaft instead of cancelling them, a wrong preload",
        ),
        st.Row(
            "run-up acceleration (slope of the measured input speed) [rpm/s]",
            f"{RUNUP_RATE:g} (1000 -> 3500 rpm in 20 s)",
            f"{rate:.2f}",
            f"± {0.01 * RUNUP_RATE:g}",
            catches="a drive that lags the ramp or a ramp set up with the wrong time",
        ),
        st.Row(
            "run-up end speed [rpm]",
            f"{RUNUP_TO:.0f}",
            f"{rpm_t[-1]:.0f}",
            "± 10" if ramp >= RUNUP_TIME else None,
            why=f"shortened run-up: {ramp:g} s, {RUNUP_FROM:.0f} -> {ramp_to:.0f} rpm (see Run-up)",
            catches="a ramp that stops short",
        ),
        st.Row(
            f"identified vs direct bearing forces, worst bearing, cleanest mesh tone ({best}) [%]",
            "similar (sect. 6.2.2)",
            f"{100 * otpa_res['best_tone_worst_force_error']:.1f}",
            "<= 10",
            catches="wrong housing FRFs, indicator kinematics or pseudo-inverse, a missing path",
        ),
        st.Row(
            f"sum of path contributions vs response, direct loads ({best}) [%]",
            "small (sect. 6.2.2, eq. (6))",
            f"{100 * bt['target_sum_error_direct_loads']:.1f}",
            "<= 10",
            catches="paths that are not complete (a bearing or its moments left out), wrong target FRFs",
        ),
        st.Row(
            f"sum of path contributions vs response, identified loads ({best}) [%]",
            "small (sect. 6.2.2, eq. (6))",
            f"{100 * bt['target_sum_error']:.1f}",
            "<= 10",
            catches="as above, through the identified loads",
        ),
        st.Row(
            "tracked orders 21 and 42",
            "21-tooth tacho gear (Fig. 11)",
            why="the paper's single-stage set-up; this gearbox's mesh orders are 28 and 21.49 (tracked below)",
        ),
        st.Row(
            "modal damping of the assembled gearbox vs the empty housing",
            "about 10x (OBMA, sect. 6.2.1)",
            why="the housing's modal damping is a model input (2 %); no measured run-up to identify it from",
        ),
        st.Row(
            "housing: mean MAC, highest ERP peak",
            "82.8 % (D30), 950 Hz (Table 2, Fig. 8)",
            why="the housing is a closed box, not the ZF S 6-53 casting",
        ),
        st.Row(
            "simulated vs measured bearing forces and surface velocities",
            "planned (sect. 2)",
            why="the paper's two-stage gearbox was not yet assembled: no measurement",
        ),
    ]
    res["paper_table"] = [{"quantity": x.quantity, "verdict": x.verdict} for x in rows]
    res["measured_mesh_order"] = meas_order
    res["ratio"], res["output_torque"] = ratio, t_out
    res["bearing_force_max"] = {"radial_N": radial, "axial_N": axial}
    shutil.rmtree(work)

    # --- results.md ----------------------------------------------------------------------------
    mode = "quick" if args.quick else ("full" if ramp >= RUNUP_TIME else f"full with a {ramp:g} s run-up")
    cmd = "--quick" if args.quick else ("" if ramp >= RUNUP_TIME else f"--runup-time {ramp:g}")
    L = [
        "# Seed 001 (ISMA 2018): two-stage helical test gearbox, flexible housing",
        "",
        "Every number the paper gives for this gearbox that the model can produce (criteria: `± t` on the "
        "difference, `<=`/`>=` on the project value; the verdicts follow from the printed cells):",
        "",
    ]
    L += st.paper_table(rows)
    L += ["What each check would catch:", ""]
    L += st.catches_list(rows)
    L += [
        f"Mode: {mode}; command: `python scripts/seed_001_two_stage.py{' ' + cmd if cmd else ''}` (full: no "
        f"option); model `models/two_stage_helical.toml` (sha256 {model.sha256[:12]}), {lm.housing.n_modes} "
        f"housing coordinates, time step {step or model.solver.step:.3g} s (operating points), {ramp_step:.3g} s "
        "(run-up).",
        "",
        "## From the paper / assumed",
        "",
        "From the paper: gear data of Table 1 (28/43, 33/38, m_n 2.5 mm, beta 20 deg, profile shifts, face widths), "
        "centre distance 95 mm, ratio 1.768, B71907 pairs in O arrangement, sensor ranges (sect. 3.1), operating "
        "range 800-3500 rpm up to 120 N m, run-up 1000 -> 3500 rpm in 20 s, tacho gear with 21 teeth, OTPA eq. (6). "
        "Assumed (see the model header): countershaft layout, pilot and NU-type bearings, B71907 internals and "
        "preload, shaft steps, the housing as a closed 8 mm aluminium box (not the ZF S 6-53 casting) with 2 % "
        "modal damping, 20 deg pressure angle, and the lead corrections below. The paper gives no simulated or "
        "measured response of this gearbox (it was not yet assembled): the table holds its design data and "
        "stated findings.",
        "",
        "Derived gear data the paper does not give: "
        + "; ".join(
            f"{p}: eps_alpha {pairs[p]['transverse_contact_ratio']:.3f}, eps_beta {pairs[p]['overlap_ratio']:.3f}, "
            f"working pressure angle {pairs[p]['working_transverse_pressure_angle_deg']:.2f} deg (transverse)"
            for p in pairs
        )
        + ".",
        "",
        "## Lead corrections (assumed)",
        "",
        "The paper gives no microgeometry. Ground helical pinions of this kind carry a helix angle correction "
        "matched to the deflection at the design load and a light crowning; the model's pinions get a lead slope "
        "equal and opposite to the static misalignment of their mesh at 120 N m (`mbs-gearbox info` without "
        "corrections: "
        + ", ".join(f"{p} {1e6 * info['without']['gear_pairs'][p]['static_misalignment_m']:+.2f} um" for p in pairs)
        + " over the face) and 3 um crowning: "
        + ", ".join(
            f"{g} lead_slope {1e6 * model.gear(g).microgeometry.lead_slope:+.0f} um, crowning "
            f"{1e6 * model.gear(g).microgeometry.crowning:.0f} um"
            for g in CORRECTED
        )
        + f". The {rpm_ref:.0f} rpm point is run once more without them (same start, record and step); the "
        "mesh-order levels are peak tone amplitudes (Hann, read between lines), the bearing and point levels the "
        "vector norm of the three components:",
        "",
    ]
    L += sc.md_table(["quantity", "without corrections", "with corrections", "change [dB]"], lead_rows)
    L += [
        f"## Operating points ({torque:.0f} N m, {duration} s recorded each)",
        "",
        "Bearing forces on the housing (mean, RMS of the fluctuation, amplitude at the 1x mesh tones); the full "
        "tables (moments, 2x/3x tones, points, bands) are in `report_<rpm>rpm/summary.md`.",
        "",
    ]
    L += sc.md_table(
        ["rpm", "bearing", "ch", "mean [N]", "RMS fluct. [N]", "stage 1 1x [N]", "stage 2 1x [N]"], op_rows
    )
    L += ["Equivalent radiated power (ERP, sigma = 1) of the housing surface:", ""]
    L += sc.md_table(["rpm", "total [dB re 1 pW]", "stage 1 1x", "stage 2 1x", "stage 1 2x", "stage 2 2x"], erp_rows)
    L += otpa_markdown(otpa_res, otpa_rows, tone_rows, rpm_ref)
    L += [
        f"## Run-up {RUNUP_FROM:.0f} -> {ramp_to:.0f} rpm in {ramp:g} s",
        "",
        f"Paper: 1000 -> 3500 rpm in 20 s ({RUNUP_RATE:g} rpm/s). Ours: {ramp:g} s at the same acceleration "
        f"({n_rev:.1f} input revolutions) at {t_ru / ramp:.0f} s wall per simulated second (step {ramp_step:g} s, "
        "every step recorded)"
        + (
            "."
            if ramp >= RUNUP_TIME
            else f": {RUNUP_FROM:.0f} -> {ramp_to:.0f} rpm of the paper's {RUNUP_FROM:.0f} -> {RUNUP_TO:.0f} "
            "rpm, shortened for the session's time (the full 20 s run-up is the script's default)."
        )
        + " Tacho: the input angle rebuilt from 21 pulses/rev (the paper's 21-tooth tacho gear), order cuts of the "
        f"mesh orders of the input shaft over blocks of {block} revolutions (75 % overlap).",
        "",
    ]
    L += sc.md_table(
        ["order", "max amplitude housing top vy [m/s]", "max amplitude bearing B3 Fy [N]"],
        [
            [
                f"{o:.2f} ({lab})",
                f"{order_res['housing top vy [m/s]'][lab]:.3g}",
                f"{order_res['bearing B3 Fy [N]'][lab]:.3g}",
            ]
            for lab, o in ru_orders.items()
        ],
    )
    db_of = {k: 20 * np.log10(v / levels["without"][k]) for k, v in levels["with"].items()}
    db = list(db_of.values())
    L += [
        "## Physics conclusion",
        "",
        f"- The gear data of Table 1 give the paper's ratio and centre distance (the latter only with the profile "
        f"shifts), and the simulated meshes run at the orders the tooth numbers set ({meas_order['stage_1']:.4f} "
        f"and {meas_order['stage_2']:.4f} mesh cycles per input revolution). The largest B71907 loads "
        f"({radial:.0f} N radial, {axial:.0f} N axial) stay "
        + ("inside" if radial <= SENSOR_RADIAL_N and axial <= SENSOR_AXIAL_N else "outside")
        + " the ranges the paper's sensors were built for.",
        "- Lead corrections matched to the deflection take K_Hbeta of the run from "
        + ", ".join(f"{k_dyn['without'][p]['K_Hbeta']:.2f} to {k_dyn['with'][p]['K_Hbeta']:.2f} ({p})" for p in pairs)
        + f" and change the {len(db)} mesh-order levels of the table by {min(db):+.1f} to {max(db):+.1f} dB "
        f"(median {np.median(db):+.1f} dB; 1x mesh force "
        + ", ".join(f"{db_of[f'{p} 1x mesh force [N]']:+.1f} dB ({p})" for p in pairs)
        + ").",
        f"- OTPA: the bearing loads identified from {otpa_res['indicators']} housing indicator channels with the "
        f"housing's FRFs match the recorded ones within {100 * otpa_res['best_tone_worst_force_error']:.1f} % "
        f"(worst bearing) at the cleanest mesh tone ({best}, consistency {100 * bt['consistency']:.0f} %); leaving "
        f"the bearing moments out breaks the identification ({100 * otpa_res['best_tone_best_forces_only_error']:.0f}"
        " % at best): the tilting moments of the angular-contact pairs are paths of their own.",
        "",
        "## Did not match / why",
        "",
        "- The paper's gearbox was not yet assembled: no measured response to compare; its Fig. 11 is from a "
        "single-stage set-up. Our housing is a box, not the S 6-53 casting, so ERP levels and resonances are ours.",
        *(
            [
                f"- The run-up is shortened to {ramp:g} s (cost above); order amplitudes cover {RUNUP_FROM:.0f}-"
                f"{ramp_to:.0f} rpm only."
            ]
            if ramp < RUNUP_TIME
            else []
        ),
        "- The pilot bearing B2 runs partly outside its stiffness map (linear extrapolation, see the run notes).",
        "",
        "## Run time",
        "",
    ]
    L += timer.table()
    L += [f"- {k}: {r.summary.get('us_per_step', float('nan')):.0f} us/step" for k, r in zip(wall_op, runs.values())]
    res["wall_s"] = timer.total
    (out / "results.md").write_text("\n".join(L) + "\n")
    sc.write_json(out / "results.json", res)
    print(f"wrote {out / 'results.md'}")


if __name__ == "__main__":
    main()
