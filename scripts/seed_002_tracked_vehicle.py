"""Seed papers 002 and 004: tracked-vehicle gearbox in 6th gear, flexible vs rigid housing.

Simulates ``models/tracked_vehicle_6th.toml`` at 2000 rpm (engine ripple at the firing order 4 of
the V8, road load at the output) twice, with the flexible (reduced FE) housing and with the housing
rigid, and puts side by side: output speed, mesh force mean and peak, bearing support forces, the
response of the countershaft at the centre of gear b (the 26-tooth wheel driven by pair 1), the
housing point displacement spectrum against the mesh frequencies, RMS normal accelerations at the
housing points, and the housing's free-free modes against paper 004 Table 1. Writes
``results.md``, ``results.json`` and a few PNGs.

The shaft probe at gear b is an extra Exudyn body sensor added by wrapping the assembly's sensor
set-up (the library records shaft spin only).

Run: ``python scripts/seed_002_tracked_vehicle.py [--quick] [--output DIR]``
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import seeds_common as sc  # noqa: E402

GEAR_B = "g26"  # driven gear of pair 1, on the countershaft
PROBE = "/shaft/gear_b"
#: band of the housing's elastic modes (first free mode ~370 Hz) up to the test low-pass of paper 004
HOUSING_BAND = (300.0, 2000.0)
#: paper 004: the road-test accelerations were low-pass filtered at 2000 Hz
LOW_PASS = 2000.0
#: paper 002 sect. 7.1.2 (rigid, flexible): mean and peak mesh force [N], mean bearing support force [N]
PAPER_MESH_MEAN = (-17757.90, -17907.41)
PAPER_MESH_PEAK = (40461.36, 41629.5)
PAPER_BEARING_MEAN = (-12951.94, -18497.61)
#: paper 004 Table 1: housing free-free modes 1-20, experimental and FEM [Hz]
PAPER_MODES_EXP = (
    367.2,
    391.4,
    419.1,
    434.5,
    458.6,
    498.9,
    531.1,
    563.3,
    578.6,
    609.6,
    619.7,
    659.3,
    693.3,
    711.9,
    739.1,
    755.0,
    782.9,
    793.3,
    829.2,
    848.9,
)
PAPER_MODES_FEM = (
    376.8,
    385.1,
    424.0,
    452.1,
    474.2,
    487.8,
    548.9,
    564.7,
    569.5,
    576.6,
    615.2,
    668.7,
    700.1,
    728.8,
    748.7,
    761.6,
    791.5,
    817.5,
    848.2,
    858.7,
)
#: paper 004 Table 4 (6th gear, 2000 rpm): RMS normal acceleration [m/s^2], simulation and road test
PAPER_RMS_SIM = {
    "point_2": 29.1,
    "point_3": 39.3,
    "point_4": 39.9,
    "point_5": 124.3,
    "point_6": 34.6,
    "point_7": 95.1,
    "point_8": 64.7,
}
PAPER_RMS_TEST = {
    "point_2": 35.3,
    "point_3": 51.5,
    "point_4": 51.1,
    "point_5": 83.8,
    "point_6": 48.3,
    "point_7": 132.2,
    "point_8": 90.5,
}


def install_gear_probe() -> None:
    """Add a displacement/acceleration sensor at the centre of gear b to every assembled gearbox."""
    from mbs_gearbox.mbs import assembly
    from mbs_gearbox.mbs.sensors import add_point_sensor

    original = assembly.add_sensors
    if getattr(original, "seed_probe", False):
        return

    def with_probe(gb):
        original(gb)
        gear = gb.model.gear(GEAR_B)
        body, centre = gb.shafts[gear.shaft].gear_body(GEAR_B)
        p = gb.frame.to_sim(gb.model.shaft(gear.shaft).point(gear.axial_position))
        # the gear centre lies on the spin axis, so its offset in the (spinning) body frame is fixed
        add_point_sensor(
            gb.sensors, gb.mbs, body.body, tuple(p - centre), PROBE, quantities=("Displacement", "Acceleration")
        )

    with_probe.seed_probe = True
    assembly.add_sensors = with_probe


def band_rms(x: np.ndarray, fs: float, band: tuple[float, float]) -> float:
    """RMS of the part of ``x`` (n, ...) in the frequency band [Hz] (FFT brick-wall filter, Parseval)."""
    X = np.fft.rfft(x - x.mean(0), axis=0)
    f = np.fft.rfftfreq(len(x), 1.0 / fs)
    keep = (f >= band[0]) & (f <= band[1])
    w = np.where((f > 0) & (f < fs / 2), 2.0, 1.0)[keep]
    p = np.sum(w[:, None] * np.abs(X[keep].reshape(keep.sum(), -1)) ** 2) / len(x) ** 2
    return float(np.sqrt(p))


def wall_normal(model, position) -> np.ndarray:
    """Outward normal (gearbox axes) of the box wall a housing point lies on."""
    box = model.housing.box
    lo = np.asarray(box.origin, float)
    hi = lo + np.asarray(box.size, float)
    p = np.asarray(position, float)
    d = np.concatenate([p - lo, hi - p])
    i = int(np.argmin(np.abs(d)))
    n = np.zeros(3)
    n[i % 3] = -1.0 if i < 3 else 1.0
    return n


def main() -> None:
    args = sc.parse_args(__doc__.splitlines()[0], "results/seed_002")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mbs_gearbox.analysis import amplitude_spectrum
    from mbs_gearbox.model import load
    from mbs_gearbox.parts import derive
    from mbs_gearbox.parts.frame import model_frame
    from mbs_gearbox.parts.housing import reduced_housing
    from mbs_gearbox.record import Run
    from mbs_gearbox.record import topics as T
    from mbs_gearbox.simulate.operating_point import run_operating_point

    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    timer = sc.Timer()
    model = load(sc.MODELS / "tracked_vehicle_6th.toml")
    op = model.operating_points[0]
    duration = 0.02 if args.quick else op.duration
    step = 2e-5 if args.quick else None
    if args.quick:
        model = sc.with_settle_time(model, 0.02)
    install_gear_probe()
    runs, data, wall = {}, {}, {}
    for label, rigid in (("rigid", True), ("flexible", False)):
        r = run_operating_point(
            model, duration=duration, output=out / f"{label}.mcap", rigid_housing=rigid, time_step=step, progress=False
        )
        wall[label] = timer.lap(f"{label} housing, {duration} s recorded at {op.speed_rpm:.0f} rpm")
        runs[label], data[label] = r, Run(r.output)

    parts = derive(model, torque=op.torque)
    f_in = op.speed_rpm / 60.0
    mesh_hz = {p.name: parts.mesh_frequency(p.name, op.speed_rpm) for p in parts.pairs}
    ratio_out = parts.ratios[model.load.shaft]
    n_out_theory = op.speed_rpm * abs(ratio_out)

    # --- kinematics and loads -------------------------------------------------------------------
    res: dict = {"quick": args.quick, "duration_s": duration, "mesh_hz": mesh_hz}
    speed = {}
    for k, d in data.items():
        w = d.group(T.shaft_speed(model.load.shaft)).channel("speed") * 30.0 / np.pi
        speed[k] = {
            "mean": float(np.mean(np.abs(w))),
            "max_dev_pct": float(100 * np.max(np.abs(np.abs(w) - n_out_theory)) / n_out_theory),
        }
    res["output_speed_rpm"] = speed
    mesh = {}
    for p in model.gear_pairs:
        mesh[p.name] = {}
        for k, d in data.items():
            f = d.group(T.mesh_dte(p.name)).channel("force")
            mesh[p.name][k] = {
                "mean": float(f.mean()),
                "peak": float(f.max()),
                "std": float(f.std()),
                "min": float(f.min()),
                "loss_of_contact_pct": float(100 * np.mean(f <= 0.0)),
            }
    res["mesh_force_n"] = mesh
    bear = {}
    for b in model.bearings:
        bear[b.name] = {}
        for k, d in data.items():
            g = d.group(T.bearing_force(b.name))
            v = g.values
            dyn = v[:, :2] - v[:, :2].mean(0)
            bear[b.name][k] = {
                "Fy_mean": float(v[:, 1].mean()),
                "Fy_std": float(v[:, 1].std()),
                "Fy_pp": float(np.ptp(v[:, 1])),
                "radial_rms": float(np.sqrt(np.mean(np.sum(dyn**2, 1)))),
                "radial_rms_above_hz": float(band_rms(dyn, sc.sample_rate(g.time), HOUSING_BAND)),
            }
        bb = bear[b.name]
        bb["std_ratio"] = bb["flexible"]["radial_rms"] / bb["rigid"]["radial_rms"]
        bb["high_ratio"] = bb["flexible"]["radial_rms_above_hz"] / bb["rigid"]["radial_rms_above_hz"]
    res["bearing_force_n"] = bear
    probe = {}
    for k, d in data.items():
        g = d.group(PROBE)
        disp = g.values[:, :3]
        acc = g.values[:, 3:]
        dd = disp - disp.mean(0)
        probe[k] = {
            "disp_std_um": float(1e6 * np.sqrt(np.mean(np.sum(dd[:, :2] ** 2, 1)))),
            "disp_pp_um": float(1e6 * np.max(np.ptp(disp[:, :2], axis=0))),
            "acc_rms": float(np.sqrt(np.mean(np.sum((acc[:, :2] - acc[:, :2].mean(0)) ** 2, 1)))),
        }
    res["gear_b_response"] = probe
    timer.lap("loads and shaft response")

    # --- housing response ---------------------------------------------------------------------
    fl = data["flexible"]
    pts = {p.name: p for p in model.housing.points}
    rms, disp_spec = {}, {}
    for name, p in pts.items():
        g = fl.group(T.housing_point_velocity(name))
        fs = sc.sample_rate(g.time)
        vn = g.values @ wall_normal(model, p.position)
        vn = vn - vn.mean()
        # acceleration = i w v, limited to the paper's 2 kHz low-pass (RMS by Parseval)
        V = np.fft.rfft(vn)
        fv = np.fft.rfftfreq(len(vn), 1.0 / fs)
        A = 2j * np.pi * fv * V
        A[fv > LOW_PASS] = 0.0
        rms[name] = float(np.sqrt(np.sum(np.where(fv > 0, 2.0, 1.0) * np.abs(A) ** 2)) / len(vn))
        s = amplitude_spectrum(vn, fs, "hann", "peak")
        with np.errstate(divide="ignore", invalid="ignore"):
            disp_spec[name] = (s.frequency, np.where(s.frequency > 0, np.abs(s.values) / (2 * np.pi * s.frequency), 0))
    res["rms_normal_acc"] = rms
    hot = max(rms, key=rms.get)
    f_d, x_d = disp_spec[hot]
    band = (f_d > 50.0) & (f_d < 3000.0)
    order = np.argsort(x_d[band])[::-1]
    fb = f_d[band][order]
    peaks = []
    for f in fb:  # the three largest, at least 60 Hz apart
        if all(abs(f - q) > 60.0 for q in peaks):
            peaks.append(float(f))
        if len(peaks) == 5:
            break
    df_sp = float(f_d[1] - f_d[0])
    lines_hz = {f"{n} mesh": f for n, f in mesh_hz.items()}
    lines_hz.update({f"{n} mesh 2x": 2 * f for n, f in mesh_hz.items()})
    lines_hz.update({"engine order 4": 4 * f_in, "engine order 8": 8 * f_in})

    def tag(f: float) -> str:
        near = [n for n, fl in lines_hz.items() if abs(fl - f) <= 2 * df_sp]
        return near[0] if near else "housing/system resonance"

    peak_tags = [tag(f) for f in peaks]
    x_at = {n: float(np.max(x_d[np.abs(f_d - fl) <= 2 * df_sp])) for n, fl in lines_hz.items()}
    res["housing_disp_peaks_hz"] = {
        "point": hot,
        "peaks": peaks,
        "tags": peak_tags,
        "resolution_hz": df_sp,
        "amplitude_at_lines_m": x_at,
    }
    timer.lap("housing response")

    geom, _, body, _ = reduced_housing(model, model_frame(model))
    ff = sc.free_free_modes(body, 20)
    res["housing_free_modes_hz"] = ff
    timer.lap("housing free-free modes (reduced body)")

    # --- figures ------------------------------------------------------------------------------
    col = {"rigid": "tab:blue", "flexible": "tab:red"}
    fig, axs = plt.subplots(2, 2, figsize=(11, 7))
    for k, d in data.items():
        g = d.group(T.shaft_speed(model.load.shaft))
        axs[0, 0].plot(g.time, np.abs(g.channel("speed")) * 30 / np.pi, color=col[k], label=k, lw=0.8)
        g = d.group(T.mesh_dte("pair_1"))
        axs[0, 1].plot(g.time, g.channel("force") / 1e3, color=col[k], label=k, lw=0.6)
        g = d.group(T.bearing_force("bearing_7"))
        axs[1, 0].plot(g.time, g.values[:, 1] / 1e3, color=col[k], label=k, lw=0.6)
        g = d.group(PROBE)
        axs[1, 1].plot(g.time, 1e6 * (g.values[:, 1] - g.values[:, 1].mean()), color=col[k], label=k, lw=0.6)
    axs[0, 0].axhline(n_out_theory, color="k", ls="--", lw=0.8, label="theory")
    for ax, yl, ttl in zip(
        axs.flat,
        ["output speed [rpm]", "mesh force pair 1 [kN]", "bearing 7 Fy [kN]", "gear b displacement y [um]"],
        [
            "output speed (cf. 002 Fig. 13)",
            "mesh force (cf. 002 Fig. 14)",
            "bearing support force, output shaft (cf. 002 Fig. 15)",
            "countershaft at gear b (cf. 002 Fig. 16)",
        ],
    ):
        ax.set_ylabel(yl)
        ax.set_xlabel("time [s]")
        ax.set_title(ttl, fontsize=9)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    sc.save_fig(fig, out / "flex_vs_rigid_time.png")

    fig, ax = plt.subplots(figsize=(9, 4))
    ax.semilogy(f_d[band], 1e6 * x_d[band] + 1e-9, lw=0.8)
    for name, f in mesh_hz.items():
        for h in (1, 2):
            ax.axvline(h * f, color="r" if h == 1 else "orange", ls="--", lw=0.7)
        ax.text(f, ax.get_ylim()[1] * 0.5, f" {name} mesh", color="r", fontsize=7, rotation=90, va="top")
    for f in (1100.0, 1564.4):
        ax.axvline(f, color="k", ls=":", lw=0.8)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("normal displacement amplitude [um]")
    ax.set_title(f"housing {hot} (normal): displacement spectrum (dotted: paper 002 peaks 1100, 1564.4 Hz)", fontsize=9)
    ax.grid(alpha=0.3, which="both")
    sc.save_fig(fig, out / "housing_displacement_spectrum.png")

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(range(1, 21), PAPER_MODES_EXP, "ko", label="paper 004 Table 1, EMA")
    ax.plot(range(1, 21), PAPER_MODES_FEM, "k+", label="paper 004 Table 1, FEM")
    ax.plot(range(1, len(ff) + 1), ff, "rs", mfc="none", label="ours: reduced box housing, free-free")
    ax.set_xlabel("mode number")
    ax.set_ylabel("frequency [Hz]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    sc.save_fig(fig, out / "housing_free_modes.png")
    for k in runs:
        (out / f"{k}.mcap").unlink(missing_ok=True)  # keep the results folder small
    timer.lap("figures")

    # --- results.md ---------------------------------------------------------------------------
    m1 = mesh["pair_1"]
    dmean = 100 * (m1["flexible"]["mean"] / m1["rigid"]["mean"] - 1)
    dpeak = 100 * (m1["flexible"]["peak"] / m1["rigid"]["peak"] - 1)
    amplified = [b for b, v in bear.items() if v["std_ratio"] > 1.0]
    amplified_band = [b for b, v in bear.items() if v["high_ratio"] > 1.0]
    ratios = ", ".join(f"{b} {v['std_ratio']:.2f}" for b, v in bear.items())
    ratios_band = ", ".join(f"{b} {v['high_ratio']:.2f}" for b, v in bear.items())
    res.update(
        mesh_mean_change_pct=dmean,
        mesh_peak_change_pct=dpeak,
        bearings_amplified=amplified,
        bearings_amplified_band=amplified_band,
        wall_s=timer.total,
    )
    L = [
        "# Seed papers 002 / 004: tracked-vehicle gearbox in 6th gear, flexible vs rigid housing",
        "",
        f"Mode: {'quick' if args.quick else 'full'}; command: `python scripts/seed_002_tracked_vehicle.py"
        f"{' --quick' if args.quick else ''}`; model `models/tracked_vehicle_6th.toml` (sha256 "
        f"{model.sha256[:12]}). {op.speed_rpm:.0f} rpm input, road load T0 = {op.torque:.0f} N m + "
        f"{model.load.quadratic_coefficient} w^2, engine ripple orders {model.excitations.torque_ripple[0].orders} "
        f"with {model.excitations.torque_ripple[0].amplitudes} N m; {duration} s recorded after settling "
        f"(paper: steady state, step 0.01 ms; our step {runs['flexible'].summary['step_size']:.3g} s).",
        "",
        "## Assumed (not in the papers)",
        "",
        "Spur gears; bearing-to-shaft assignment and bearing bores/ODs from the pitch and ball diameters; shaft "
        "steps; pair 2 placed 60 deg around the countershaft; the load torque from the paper's mean mesh force; "
        "engine ripple 35 % of the mean input torque at order 4 (+ order 8); the housing is a closed aluminium "
        f"box ({' x '.join(f'{1e3 * x:.0f}' for x in model.housing.box.size)} mm, "
        f"{1e3 * model.housing.box.wall_thickness:.0f} mm walls chosen to match the first free mode of paper 004 "
        f"Table 1, {len(model.housing.mounts)} stiff feet) instead of the paper's ribbed casting; modal damping "
        f"{100 * model.housing.modal_damping:.0f} %; "
        "profile shift of pair 2 as +0.3 on the 21-tooth pinion (-0.3 undercuts it).",
        "",
        "## Side by side",
        "",
    ]
    rows = [
        [
            "output speed mean [rpm] (theory " + f"{n_out_theory:.1f})",
            "-",
            "-",
            f"{speed['rigid']['mean']:.1f}",
            f"{speed['flexible']['mean']:.1f}",
        ],
        [
            "output speed max deviation from theory [%]",
            "4.61",
            "4.61",
            f"{speed['rigid']['max_dev_pct']:.2f}",
            f"{speed['flexible']['max_dev_pct']:.2f}",
        ],
    ]
    for p in model.gear_pairs:
        m = mesh[p.name]
        pm = [f"{abs(PAPER_MESH_MEAN[0]):.1f}", f"{abs(PAPER_MESH_MEAN[1]):.1f}"] if p.name == "pair_1" else ["-", "-"]
        pk = [f"{PAPER_MESH_PEAK[0]:.0f}", f"{PAPER_MESH_PEAK[1]:.0f}"] if p.name == "pair_1" else ["-", "-"]
        rows += [
            [f"mesh force {p.name} mean [N]"] + pm + [f"{m['rigid']['mean']:.1f}", f"{m['flexible']['mean']:.1f}"],
            [f"mesh force {p.name} peak [N]"] + pk + [f"{m['rigid']['peak']:.0f}", f"{m['flexible']['peak']:.0f}"],
            [f"mesh force {p.name} std [N]", "-", "-", f"{m['rigid']['std']:.0f}", f"{m['flexible']['std']:.0f}"],
        ]
    for b, v in bear.items():
        pb = [f"{PAPER_BEARING_MEAN[0]:.1f}", f"{PAPER_BEARING_MEAN[1]:.1f}"] if b == "bearing_7" else ["-", "-"]
        rows += [
            [f"{b} Fy mean [N]"] + pb + [f"{v['rigid']['Fy_mean']:.0f}", f"{v['flexible']['Fy_mean']:.0f}"],
            [
                f"{b} radial fluctuation RMS [N]",
                "-",
                "-",
                f"{v['rigid']['radial_rms']:.0f}",
                f"{v['flexible']['radial_rms']:.0f} (x{v['std_ratio']:.2f})",
            ],
            [
                f"{b} radial fluctuation {HOUSING_BAND[0]:.0f}-{HOUSING_BAND[1]:.0f} Hz RMS [N]",
                "-",
                "-",
                f"{v['rigid']['radial_rms_above_hz']:.0f}",
                f"{v['flexible']['radial_rms_above_hz']:.0f} (x{v['high_ratio']:.2f})",
            ],
        ]
    rows += [
        [
            "gear b radial displacement RMS fluctuation [um]",
            "-",
            "-",
            f"{probe['rigid']['disp_std_um']:.3f}",
            f"{probe['flexible']['disp_std_um']:.3f}",
        ],
        [
            "gear b radial acceleration RMS [m/s^2]",
            "-",
            "-",
            f"{probe['rigid']['acc_rms']:.1f}",
            f"{probe['flexible']['acc_rms']:.1f}",
        ],
    ]
    L += sc.md_table(["quantity", "paper rigid", "paper flexible", "ours rigid", "ours flexible"], rows)
    L += [
        f"Mesh force pair 1, flexible vs rigid: mean {dmean:+.2f} %, peak {dpeak:+.2f} % (paper 002: +0.84 %, "
        "+2.89 %). The paper's bearing means are quoted for its 'bearing support force' (bearing 6 on the "
        "output shaft in paper 004); we put them beside our output-shaft bearing 7.",
        "",
        "### Housing response (flexible run)",
        "",
        f"Mesh frequencies of the model at {op.speed_rpm:.0f} rpm: "
        + ", ".join(f"{n} {f:.1f} Hz" for n, f in mesh_hz.items())
        + f"; engine firing order 4: {4 * f_in:.1f} Hz. Paper 002 (Fig. 18): displacement peaks at ~1100 Hz "
        f"and 1564.4 Hz, lower peaks below 500 Hz from the engine. Ours, point {hot} (largest RMS): five largest "
        "peaks at "
        + ", ".join(f"{f:.0f} Hz ({t})" for f, t in zip(peaks, peak_tags))
        + f" (resolution {df_sp:.0f} Hz); displacement amplitude at the lines: "
        + ", ".join(f"{n} {1e6 * v:.2f} um" for n, v in x_at.items())
        + ".",
        "",
    ]
    rows = [
        [n, f"{rms[n]:.1f}", f"{PAPER_RMS_SIM.get(n, float('nan')):.1f}", f"{PAPER_RMS_TEST.get(n, float('nan')):.1f}"]
        for n in rms
    ]
    L += [
        f"RMS normal acceleration at the housing points (ours: flexible run, i w v of the recorded velocity "
        f"below {LOW_PASS:.0f} Hz, the paper's test low-pass; our points sit at wall centres, not at the "
        "paper's positions):",
        "",
    ]
    L += sc.md_table(["point", "ours [m/s^2]", "paper 004 Table 4 sim.", "paper 004 Table 4 road test"], rows)
    L += [
        "### Housing free-free modes",
        "",
        f"Reduced box housing ({body.n_modes} HCB coordinates, interfaces free): modes 1-{len(ff)} at "
        f"{ff[0]:.0f}-{ff[-1]:.0f} Hz; paper 004 Table 1: 367-849 Hz (EMA), 377-859 Hz (FEM).",
        "",
    ]
    L += sc.md_table(
        ["mode", "ours [Hz]", "paper EMA [Hz]", "paper FEM [Hz]"],
        [[i + 1, f"{ff[i]:.0f}" if i < len(ff) else "-", PAPER_MODES_EXP[i], PAPER_MODES_FEM[i]] for i in range(20)],
    )
    L += [
        "## Physics conclusion",
        "",
        f"Housing flexibility leaves the mesh force nearly unchanged (pair 1 mean {dmean:+.2f} %, peak "
        f"{dpeak:+.2f} %; pair 2 mean "
        f"{100 * (mesh['pair_2']['flexible']['mean'] / mesh['pair_2']['rigid']['mean'] - 1):+.2f} %) while the "
        f"radial bearing-force fluctuation (RMS) grows on {len(amplified)} of {len(bear)} bearings "
        f"(flexible/rigid: {ratios}); in the band of the housing modes, {HOUSING_BAND[0]:.0f}-"
        f"{HOUSING_BAND[1]:.0f} Hz, on {len(amplified_band)} of {len(bear)} ({ratios_band}). Papers 002/004: "
        "mesh force unchanged, bearing-force fluctuation much larger with the flexible housing. The mean bearing "
        "forces are fixed by statics (the shafts' load balance) and "
        "change little; the paper's 43 % change of the mean support force is not reproduced.",
        "",
        "## Did not match / why",
        "",
        "- Our housing is a plain box, not the ribbed casting, so its modes, the point responses and the RMS "
        "accelerations are only comparable in order of magnitude; our point names follow the paper but not its "
        "exact positions.",
        f"- Mesh force peaks are higher than the paper's ({m1['rigid']['peak']:.0f} N vs 40461 N rigid) and "
        f"the RMS accelerations several times the paper's: our spur meshes (the papers do not say spur or "
        f"helical) have a large static transmission error, and with the 35 % engine ripple the teeth of pair 1 "
        f"separate for {m1['rigid']['loss_of_contact_pct']:.1f} % (rigid) / "
        f"{m1['flexible']['loss_of_contact_pct']:.1f} % (flexible) of the time (minimum mesh force "
        f"{m1['rigid']['min']:.0f} N). Contact loss and re-impact raise the peaks and the broadband housing "
        "response; a helical or lower-ripple variant was not run, so this explanation is not tested here. The "
        "plain unribbed box is also softer locally than a ribbed casting.",
        "- Paper 002's second housing peak at 1564.4 Hz is not a mesh frequency of the 33/26 and 21/37 pairs of "
        "paper 004 at 2000 rpm (888.5 Hz for 21/37); the 1100 Hz peak is pair 1's mesh (33 x 33.3 Hz).",
        "- The paper's mean bearing support force changes by 43 % with housing flexibility; in a model whose "
        "shafts are statically determinate the mean reactions are set by the mean mesh force, so ours barely "
        "move.",
        "",
        "## Run time",
        "",
    ]
    L += timer.table()
    for k, r in runs.items():
        s = r.summary
        L.append(
            f"- {k}: {s.get('simulated_time', float('nan')):.4g} s simulated in {s.get('steps', 0)} steps, "
            f"{s.get('us_per_step', float('nan')):.0f} us/step, "
            f"{wall[k] / max(s.get('simulated_time', 1e-9), 1e-9):.0f} s "
            "wall per simulated second."
        )
    (out / "results.md").write_text("\n".join(L) + "\n")
    sc.write_json(out / "results.json", res)
    print(f"wrote {out / 'results.md'}")


if __name__ == "__main__":
    main()
