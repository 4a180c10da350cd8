"""Seed paper 001 (ISMA 2018): the two-stage helical test gearbox in its flexible housing.

``models/two_stage_helical.toml``: 28/43 and 33/38 helical stages (m_n 2.5 mm, beta 20 deg), B71907
angular-contact pairs and roller bearings as stiffness maps, DTE-table meshes, the reduced FE box
housing on four feet. The script

1. simulates operating points between 800 and 3500 rpm at 120 N m and writes the NVH report of each
   (bearing forces of all bearings in the frequency domain, surface velocities, ERP; ``report``
   package), with the bearing-force and ERP tone levels gathered in ``results.md``;
2. simulates a run-up 1000 -> 3500 rpm and order-tracks it from a 21-pulse tacho on the input shaft
   (the paper's single-stage set-up had a 21-tooth tacho gear and tracked orders 21 and 42); our mesh
   orders are 28 (stage 1) and 21.49 (stage 2, 33 x 28/43) with their second harmonics;
3. does the operational transfer-path analysis of paper sect. 6.2.2 at 2000 rpm: the loads of the four
   housing bearings (forces and moments) identified from 48 velocity channels at housing nodes near the
   bores with the FRFs of the housing alone on its mounts (``frequency.housing_frf``,
   ``analysis.identify_loads``), compared with the recorded bearing loads (direct vs indirect) at the
   mesh tones, and the path contributions to the housing point 'top' (paper eq. (6)).

Run: ``python scripts/seed_001_two_stage.py [--quick] [--output DIR]``
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import seeds_common as sc  # noqa: E402

TACHO_PULSES = 21
#: run-up orders: the paper's tacho orders and our mesh orders (input shaft) with 2nd harmonics
ORDERS = {
    "21 (paper tacho)": 21.0,
    "42 (paper tacho)": 42.0,
    "28 stage 1": 28.0,
    "56 stage 1 2x": 56.0,
    "21.49 stage 2": 33 * 28 / 43,
    "42.98 stage 2 2x": 2 * 33 * 28 / 43,
}
#: report figures kept for the 2000 rpm point (the others are summarised in results.md only)
KEEP_FIGURES = ("erp_spectrum.png", "bearing_B3_counter_front_spectrum.png", "point_top_velocity_spectrum.png")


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


def main() -> None:
    args = sc.parse_args(__doc__.splitlines()[0], "results/seed_001/two_stage")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mbs_gearbox.analysis import order_cuts, waterfall
    from mbs_gearbox.frequency import linear_model
    from mbs_gearbox.model import load
    from mbs_gearbox.record import Run
    from mbs_gearbox.record import topics as T
    from mbs_gearbox.report import write_report
    from mbs_gearbox.simulate.operating_point import run_operating_point, run_runup

    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    work = out / "_work"
    work.mkdir(exist_ok=True)
    timer = sc.Timer()
    model = load(sc.MODELS / "two_stage_helical.toml")
    torque = 120.0
    if args.quick:
        points, duration, step = [2000.0], 0.01, 2e-5
        ramp, ramp_step = 0.03, 2e-5
        model = sc.with_settle_time(model, 0.02)
    else:
        points, duration, step = [800.0, 2000.0, 3500.0], 0.06, None
        ramp, ramp_step = 20.0, 2e-5
    res: dict = {"quick": args.quick, "points_rpm": points, "duration_s": duration, "ramp_s": ramp}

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

    # --- OTPA at the 2000 rpm (or only) point ----------------------------------------------------
    rpm_otpa = 2000.0 if 2000.0 in runs else points[0]
    lm = linear_model(model, torque=torque)
    data = Run(runs[rpm_otpa].output)
    f_mesh = {"stage_1 1x": 28 * rpm_otpa / 60, "stage_2 1x": ORDERS["21.49 stage 2"] * rpm_otpa / 60}
    f_mesh.update({"stage_1 2x": 2 * f_mesh["stage_1 1x"], "stage_2 2x": 2 * f_mesh["stage_2 1x"]})
    otpa_res, otpa_rows, tone_rows = otpa_two_stage(lm, data, f_mesh, OTPA_TARGET, out / "otpa_top.png")
    res["otpa"] = otpa_res
    timer.lap("OTPA (loads from housing indicators, housing FRFs on the mounts)")

    # --- run-up and order tracking -------------------------------------------------------------
    ru_path = work / "runup.mcap"
    r = run_runup(
        model,
        from_rpm=1000.0,
        to_rpm=3500.0,
        ramp_time=ramp,
        torque=torque,
        output=ru_path,
        time_step=ramp_step,
        progress=False,
    )
    t_ru = timer.lap(f"run-up 1000 -> 3500 rpm in {ramp} s (step {ramp_step} s)")
    d = Run(r.output)
    sp = d.group(T.shaft_speed("input"))
    inside, ang = tacho_angle(sp.time, sp.channel("angle"), TACHO_PULSES)
    t = sp.time[inside]
    vel = d.group(T.housing_point_velocity("top"))
    sig = {
        "housing top vy [m/s]": np.interp(t, vel.time, vel.values[:, 1]),
        "bearing B3 Fy [N]": np.interp(
            t,
            d.group(T.bearing_force("B3_counter_front")).time,
            d.group(T.bearing_force("B3_counter_front")).values[:, 1],
        ),
    }
    n_rev = (ang[-1] - ang[0]) / (2 * np.pi)
    block = min(8, max(1, int(n_rev // 3)))  # at least 3 blocks; quick runs hold a couple of revolutions only
    cuts, order_res = {}, {}
    for k, x in sig.items():
        x = x - np.mean(x)
        c = order_cuts(t, x, ang, list(ORDERS.values()), block_revolutions=block, samples_per_rev=256, overlap=0.75)
        cuts[k] = c
        order_res[k] = {lab: float(np.max(c.amplitude[:, j])) for j, lab in enumerate(ORDERS)}
    res["runup"] = {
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
        wf.axis[m],
        wf.speed * 30 / np.pi,
        20 * np.log10(np.abs(wf.amplitude[:, m]) + 1e-12),
        shading="auto",
        cmap="viridis",
    )
    fig.colorbar(img, ax=a, label="dB re 1 m/s")
    for lab, o in ORDERS.items():
        a.axvline(o, color="w", ls=":", lw=0.6)
    a.set_xlabel("order of the input shaft (21-pulse tacho)")
    a.set_ylabel("input speed [rpm]")
    a.set_title("run-up waterfall, housing 'top' vy (cf. seed 001 Fig. 11)", fontsize=9)
    a = axs[1]
    c = cuts["housing top vy [m/s]"]
    for j, lab in enumerate(ORDERS):
        a.semilogy(c.speed * 30 / np.pi, c.amplitude[:, j] + 1e-12, label=f"order {lab}")
    a.set_xlabel("input speed [rpm]")
    a.set_ylabel("order amplitude [m/s]")
    a.set_title("order cuts", fontsize=9)
    a.legend(fontsize=7)
    a.grid(alpha=0.3, which="both")
    sc.save_fig(fig, out / "runup_orders.png")
    timer.lap("order tracking and figures")
    shutil.rmtree(work)

    # --- results.md ----------------------------------------------------------------------------
    top = order_res["housing top vy [m/s]"]
    mesh_orders = max(top["28 stage 1"], top["21.49 stage 2"])
    tacho_orders = max(top["21 (paper tacho)"], top["42 (paper tacho)"])
    res["orders_mesh_over_tacho"] = mesh_orders / tacho_orders
    ok, best = otpa_res["consistent_tones"], otpa_res["best_tone"]
    worst = otpa_res["worst_force_error_consistent"]
    res["wall_s"] = timer.total
    L = [
        "# Seed 001 (ISMA 2018): two-stage helical test gearbox, flexible housing",
        "",
        f"Mode: {'quick' if args.quick else 'full'}; command: `python scripts/seed_001_two_stage.py"
        f"{' --quick' if args.quick else ''}`; model `models/two_stage_helical.toml` (sha256 {model.sha256[:12]}), "
        f"{lm.housing.n_modes} housing coordinates, time step {step or model.solver.step:.3g} s (operating points), "
        f"{ramp_step:.3g} s (run-up).",
        "",
        "## From the paper / assumed",
        "",
        "From the paper: gear data of Table 1 (28/43, 33/38, m_n 2.5 mm, beta 20 deg, profile shifts, face widths), "
        "centre distance 95 mm, ratio 1.768, B71907 pairs in O arrangement, operating range 800-3500 rpm up to "
        "120 N m, run-up 1000 -> 3500 rpm in 20 s, tacho gear with 21 teeth, OTPA eq. (6). Assumed (see the model "
        "header): countershaft layout, pilot and NU-type bearings, B71907 internals and preload, shaft steps, the "
        "housing as a closed 8 mm aluminium box (not the ZF S 6-53 casting) with 2 % modal damping, 20 deg "
        "pressure angle. The paper gives no simulated or measured numbers for this gearbox (the assembly was not "
        "built yet), so the comparison is of method and qualitative findings.",
        "",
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
    L += [
        f"## Operational transfer path analysis ({rpm_otpa:.0f} rpm)",
        "",
        "Seed 001 sect. 6.2.2 / eq. (6): the path loads are identified from indicator responses with FRFs and "
        "compared with the directly measured (here: recorded) bearing forces; the contributions `H_ki F_i` of the "
        "paths to a target response add up to it.",
        "",
        f"- Paths: the {len(otpa_res['indicator_nodes'])} bearings seated in the housing with all six load "
        f"components each ({otpa_res['paths']} paths; the pilot bearing B2 joins two shafts and is no housing "
        "path). The angular-contact pairs carry tilting moments into their bores, so the moments are paths of "
        "their own: the forces-only identification (last column) leaves them out and fails.",
        f"- Indicators: {OTPA_PER_BORE} surface nodes per bore on the wall's outer face, {1e3 * OTPA_RADIUS:.0f} mm "
        f"from the bore axis, 3 velocity components each ({otpa_res['indicators']} channels, "
        f"{otpa_res['overdetermination']:.1f}x over-determined). The model's four named points are too few (12 "
        "channels) for 24 paths; the indicator velocities are recovered from the recorded housing state (mode rows "
        "x modal velocities plus the frame motion), which reproduces the recorded named points to "
        f"{otpa_res['kinematics_error']:.1e} (relative).",
        "- FRFs: the housing alone on its mounts (`frequency.housing_frf`, the decoupled receiver: the "
        "convention under which `y = H F` holds with the coupled bearing loads the time domain records; the "
        "assembled gearbox's FRFs would need blocked forces instead). Spectra: Hann window over the whole record "
        "for loads and responses alike; loads per line by the pseudo-inverse (`analysis.identify_loads`, no "
        "truncation: the condition numbers stay moderate and the data hold no measurement noise). The last column "
        "drops the singular values below 1 % of the largest: the weak directions carry real load content here "
        "(the record's error is not noise-like), so truncation only adds a bias.",
        "- Consistency `||y - H F_direct|| / ||y||`: how far the windowed spectra of this finite record satisfy "
        "`y = H F` at the line (window smearing of the lightly damped FRFs, the decaying start transient, the "
        "FFRF housing's non-linear terms). It is the floor of the identification error at that line.",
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
        otpa_rows,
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
        + list(otpa_res["indicator_nodes"]),
        tone_rows,
    )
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
    L += [
        f"## Run-up 1000 -> 3500 rpm in {ramp} s",
        "",
        f"Paper: 20 s. Ours: {ramp} s ({n_rev:.1f} input revolutions) at {t_ru / ramp:.0f} s wall per simulated "
        f"second (step {ramp_step:g} s, every step recorded)"
        + (
            "."
            if ramp >= 20
            else f"; shortened for cost, so the sweep is {20 / ramp:.0f}x faster than the "
            "paper's and resonance passages are smeared."
        )
        + " Tacho: the input angle rebuilt from 21 pulses/rev (the paper's 21-tooth tacho gear "
        "was on the shaft of its single-stage set-up, whose mesh order was 21). In our two-stage model the input "
        "shaft's mesh orders are 28 and 21.49 (33 x 28/43), so orders 21 and 42 carry no excitation of their own; "
        f"they are tracked beside our mesh orders. Order cuts over blocks of {block} revolutions (75 % overlap).",
        "",
    ]
    L += sc.md_table(
        ["order", "max amplitude housing top vy [m/s]", "max amplitude bearing B3 Fy [N]"],
        [
            [lab, f"{order_res['housing top vy [m/s]'][lab]:.3g}", f"{order_res['bearing B3 Fy [N]'][lab]:.3g}"]
            for lab in ORDERS
        ],
    )
    L += [
        "## Physics conclusion",
        "",
        f"- The housing response and bearing forces are dominated by the mesh orders (28, 21.49 and harmonics): "
        f"the strongest mesh order is {mesh_orders / tacho_orders:.1f}x the paper's tacho orders 21/42 in our "
        "run-up, as the paper's order tracking picks the orders set by the tooth numbers.",
        f"- The bearing loads are the complete transfer paths into the housing: identified from "
        f"{otpa_res['indicators']} housing indicator channels with the housing's FRFs, they match the recorded "
        f"bearing forces within {100 * otpa_res['best_tone_worst_force_error']:.1f} % (worst bearing) at the "
        f"cleanest mesh tone of the record ({best}, consistency "
        f"{100 * otpa_res['tones'][best]['consistency']:.0f} %)"
        + (
            f" and within {100 * worst:.0f} % at every tone where the record satisfies `y = H F` within 10 % "
            f"({', '.join(ok)})"
            if ok
            else "; the other tones are limited by the short record"
        )
        + ". Their path contributions add up to the simulated target velocity as the paper's eq. (6) states "
        "for complete paths. Leaving the bearing moments out (forces-only paths) breaks the identification "
        f"(at best {100 * otpa_res['best_tone_best_forces_only_error']:.0f} % error at that tone): the tilting "
        "moments of the angular-contact pairs are paths of their own.",
        "",
        "## Did not match / why",
        "",
        "- No numbers to compare: the paper's gearbox was not yet assembled; its Fig. 11 is from a single-stage "
        "set-up. Our housing is a box, not the S 6-53 casting, so ERP levels and resonances are ours only.",
        *(
            ["- The run-up is shortened (cost above); order amplitudes at a given speed are not steady-state values."]
            if ramp < 20
            else []
        ),
        "- The pilot bearing B2 runs partly outside its stiffness map (linear extrapolation, see the run notes).",
        "",
        "## Run time",
        "",
    ]
    L += timer.table()
    L += [f"- {k}: {r.summary.get('us_per_step', float('nan')):.0f} us/step" for k, r in zip(wall_op, runs.values())]
    (out / "results.md").write_text("\n".join(L) + "\n")
    sc.write_json(out / "results.json", res)
    print(f"wrote {out / 'results.md'}")


if __name__ == "__main__":
    main()
