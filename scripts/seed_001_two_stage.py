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
3. does the operational transfer path synthesis of paper eq. (6), ``v_k = sum_i H_ki F_i``, with
   ``H`` from the linearised housing on its mounts (unit force/moment at each bore -> point velocity)
   and ``F_i`` the simulated bearing forces, and compares it with the simulated point velocity.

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
    otpa_rows, otpa_res, syn = [], {}, {}
    for p in model.housing.points:
        tp = sc.otpa_time(lm, data, p.name)  # exact superposition, time domain
        ps = sc.otpa(lm, data, p.name, f_max=3000.0)  # paper style: windowed spectra x FRF
        syn[p.name] = tp
        fs = sc.sample_rate(tp.time)
        direct_tone = {
            h: np.linalg.norm([sc.tone_amplitude(tp.direct[:, c], fs, f) for c in range(3)]) for h, f in f_mesh.items()
        }
        share = {
            b: float(
                np.linalg.norm([sc.tone_amplitude(y[:, c], fs, f_mesh["stage_1 1x"]) for c in range(3)])
                / direct_tone["stage_1 1x"]
            )
            for b, y in tp.paths.items()
        }
        mag_d = np.linalg.norm(ps.direct, axis=1)
        mag_e = np.linalg.norm(ps.direct - ps.synthesised, axis=1)
        freq_err = {}
        for h, f in f_mesh.items():  # at the largest line within +-1 line of each mesh tone
            j = int(np.argmin(np.abs(ps.frequency - f)))
            j = j - 1 + int(np.argmax(mag_d[max(j - 1, 0) : j + 2]))
            freq_err[h] = float(mag_e[j] / mag_d[j])
        err_all = tp.relative_error()
        err_late = tp.relative_error(skip=0.5 * (tp.time[-1] - tp.time[0]))
        free_share = float(np.sqrt(np.sum(tp.free**2) / np.sum((tp.direct - tp.direct.mean(0)) ** 2)))
        otpa_res[p.name] = {
            "time_rel_error": err_all,
            "time_rel_error_2nd_half": err_late,
            "free_response_share": free_share,
            "freq_tone_rel_error": freq_err,
            "share_stage_1": share,
        }
        otpa_rows.append(
            [p.name, f"{100 * err_all:.2f}", f"{100 * err_late:.2f}", f"{100 * free_share:.0f}"]
            + [f"{100 * freq_err[h]:.0f}" for h in f_mesh]
        )
    res["otpa"] = otpa_res
    timer.lap("OTPA (linearised housing x simulated bearing forces)")

    pt = "top"
    tp = syn[pt]
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.5))
    axs[0].plot(tp.time, tp.direct[:, 1], "k", lw=1.5, label="simulated vy (direct)")
    axs[0].plot(tp.time, tp.synthesised[:, 1], "r--", lw=1, label="sum of paths + free response")
    axs[0].plot(tp.time, tp.free[:, 1], color="0.6", lw=0.8, label="free response (initial state)")
    axs[0].set_xlabel("time [s]")
    axs[0].set_ylabel("velocity [m/s]")
    axs[0].legend(fontsize=7)
    axs[0].set_title(f"housing point '{pt}', {rpm_otpa:.0f} rpm / {torque:.0f} N m", fontsize=9)
    from mbs_gearbox.analysis import amplitude_spectrum

    fs = sc.sample_rate(tp.time)
    for lab, y, sty in [
        ("direct", tp.direct, dict(color="k", lw=1.5)),
        ("sum of paths + free", tp.synthesised, dict(color="r", ls="--", lw=1)),
    ] + [(f"path {b}", y, dict(lw=0.6)) for b, y in tp.paths.items()]:
        sp = amplitude_spectrum(y - y.mean(0), fs, "hann", "peak")
        m = sp.frequency <= 3000
        axs[1].semilogy(sp.frequency[m], np.linalg.norm(sp.values[m], axis=1) + 1e-12, label=lab, **sty)
    axs[1].set_xlabel("frequency [Hz]")
    axs[1].set_ylabel("|v| amplitude [m/s]")
    axs[1].set_title("path contributions (seed 001 eq. 6)", fontsize=9)
    axs[1].legend(fontsize=7, ncol=2)
    axs[1].grid(alpha=0.3, which="both")
    sc.save_fig(fig, out / "otpa_top.png")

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
    worst = max(v["time_rel_error"] for v in otpa_res.values())
    res["otpa_worst_time_error"] = worst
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
        f"## Operational transfer path synthesis ({rpm_otpa:.0f} rpm)",
        "",
        "Paths: the four housing bearings (6 force/moment components each; the pilot bearing B2 joins two "
        "shafts and is no housing path). Transfer model: the linearised housing on its mounts. (a) exact "
        "superposition in the time domain, `v_k(t) = sum_i (h_ki * F_i)(t) + v_free(t)`, with the recorded load "
        "fluctuations and the recorded housing state at the start of the record (free response); (b) the "
        "paper's frequency-domain form `sum_i H_ki(w) F_i(w)` with Hann-windowed spectra of a finite record "
        "(error grows where the window smears the lightly damped FRF and where the free response is still "
        "present).",
        "",
    ]
    L += sc.md_table(
        ["point", "(a) RMS error [%]", "(a) 2nd half [%]", "free response / direct [%]"]
        + [f"(b) {h} ({f:.0f} Hz) [%]" for h, f in f_mesh.items()],
        otpa_rows,
    )
    sh = otpa_res["top"]["share_stage_1"]
    L += [
        "Path contributions |y_ki| / |y_k| at the stage-1 mesh tone, point 'top' (they add as vectors, "
        "with phase): " + ", ".join(f"{b} {v:.2f}" for b, v in sh.items()) + ".",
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
        f"- The bearing forces are the complete transfer paths into the housing: the sum of the path "
        f"contributions (plus the decaying free response) reproduces the simulated point velocities within "
        f"{100 * worst:.1f} % RMS (worst point), as the paper's eq. (6) states for complete paths; the "
        "remainder is the time integration (generalized-alpha numerical damping and period error against the "
        "continuous impulse responses of the paths): the housing is the same linear superelement in both.",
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
