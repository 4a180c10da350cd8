"""Seed papers 002 and 004: tracked-vehicle gearbox in 6th gear, flexible vs rigid housing.

Simulates ``models/tracked_vehicle_6th.toml`` at 2000 rpm (engine ripple at the firing order 4 of
the V8, road load at the output) twice, with the flexible (reduced FE) housing and with the housing
rigid, and puts side by side: output speed, mesh force mean and peak, bearing support forces, the
response of the countershaft at the centre of gear b (the 26-tooth wheel driven by pair 1), the
housing point displacement spectrum against the mesh frequencies, RMS normal accelerations at the
housing points, and the housing's free-free modes against paper 004 Table 1. ``results.md`` opens
with one verdict table, quantity | paper | project | tolerance | verdict, for every number of the papers
the model can produce (the housing updating of ``results/seed_002/housing_update.json``, written by
``mbs-gearbox update --json``, is shown where it is there). Writes ``results.md``, ``results.json`` and a
few PNGs.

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
#: the bearing of the paper's support force: paper 004 names bearing 6 on the output shaft
PAPER_BEARING = "bearing_6"
#: paper 002 sect. 7.1.1: both output speeds deviate at most 4.61 % from the theoretical value
PAPER_SPEED_DEV_PCT = 4.61
#: paper 002 sect. 7.2 / Fig. 18: largest housing displacement 0.016 mm, peaks at ~1100 Hz and 1564.4 Hz
PAPER_DISP_MAX_MM = 0.016
PAPER_DISP_PEAKS_HZ = (1100.0, 1564.4)
#: tolerances of the verdict table. Modes: paper 004's own FE-vs-EMA largest error (< 6 %). Responses (RMS
#: acceleration, displacement): paper 004's own simulation-vs-road-test largest error (32.6 %, Table 4).
#: Loads: 10 %, a third of the response tolerance (the paper's flexible-vs-rigid mesh-force changes are
#: 0.84 % / 2.89 % and it calls them small). Mean mesh force: 2 %, it sets the load torque (an input).
TOL_MODE = 0.06
TOL_RESPONSE = 0.33
TOL_LOAD = 0.10
TOL_INPUT = 0.02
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


#: ``mbs-gearbox update`` of the housing to the EMA modes, written with --json (see results.md)
UPDATE_JSON = Path(__file__).resolve().parents[1] / "results" / "seed_002" / "housing_update.json"


def verdict(paper: str, project: str, tolerance: str) -> str:
    """'pass' / 'FAIL' of printed numbers: |project - paper| within '±x %' of the paper or '±x abs'.

    >>> verdict("367.2", "372", "±6 %"), verdict("0.84", "3.1", "±1 abs")
    ('pass', 'FAIL')
    """
    p, q = float(paper), float(project)
    x = float(tolerance.strip("±").split()[0])
    limit = x / 100 * abs(p) if tolerance.endswith("%") else x
    return "pass" if abs(q - p) <= limit + 1e-12 else "FAIL"


def _row(quantity: str, paper: float, project: float, tolerance: str, digits: int) -> list[str]:
    """A verdict row, judged on the numbers as printed (``digits`` decimals)."""
    ps, qs = f"{paper:.{digits}f}", f"{project:.{digits}f}"
    return [quantity, ps, qs, tolerance, verdict(ps, qs, tolerance)]


def _na(quantity: str, paper: str, why: str) -> list[str]:
    return [quantity, paper, f"not produced: {why}", "-", "n/a"]


def verdict_rows(res, ff, speed, dspeed, mesh, dmean, dpeak, b6, b6_rise, rms, hot) -> list[list[str]]:
    """One row per number of papers 002/004: quantity, paper, project, tolerance, verdict."""
    rel = lambda x: f"±{100 * x:.0f} %"  # noqa: E731
    m1 = mesh["pair_1"]
    rows = [
        _row(f"housing mode {i + 1}, free-free [Hz] (004 Table 1 EMA)", PAPER_MODES_EXP[i], ff[i], rel(TOL_MODE), 1)
        for i in range(min(20, len(ff)))
    ]
    rows += [
        _row(
            "output speed max deviation from theory, rigid [%] (002 sect. 7.1.1)",
            PAPER_SPEED_DEV_PCT,
            speed["rigid"]["max_dev_pct"],
            "±1 abs",
            2,
        ),
        _row(
            "output speed max deviation from theory, flexible [%]",
            PAPER_SPEED_DEV_PCT,
            speed["flexible"]["max_dev_pct"],
            "±1 abs",
            2,
        ),
        _row("output speed mean, flexible vs rigid [%] (002: curves consistent)", 0.0, dspeed, "±1 abs", 2),
        _row(
            "mesh force pair 1 mean, rigid [N] (002 sect. 7.1.2)",
            abs(PAPER_MESH_MEAN[0]),
            m1["rigid"]["mean"],
            rel(TOL_INPUT),
            0,
        ),
        _row(
            "mesh force pair 1 mean, flexible [N]", abs(PAPER_MESH_MEAN[1]), m1["flexible"]["mean"], rel(TOL_INPUT), 0
        ),
        _row("mesh force pair 1 mean, flexible vs rigid [%]", 0.84, dmean, "±1 abs", 2),
        _row("mesh force pair 1 peak, rigid [N]", PAPER_MESH_PEAK[0], m1["rigid"]["peak"], rel(TOL_LOAD), 0),
        _row("mesh force pair 1 peak, flexible [N]", PAPER_MESH_PEAK[1], m1["flexible"]["peak"], rel(TOL_LOAD), 0),
        _row("mesh force pair 1 peak, flexible vs rigid [%]", 2.89, dpeak, "±3 abs", 2),
        _row(
            "bearing 6 support force mean, rigid [N] (002 sect. 7.1.2, 004)",
            abs(PAPER_BEARING_MEAN[0]),
            abs(b6["rigid"]["Fy_mean"]),
            rel(TOL_LOAD),
            0,
        ),
        _row(
            "bearing 6 support force mean, flexible [N]",
            abs(PAPER_BEARING_MEAN[1]),
            abs(b6["flexible"]["Fy_mean"]),
            rel(TOL_LOAD),
            0,
        ),
        _row(
            "bearing 6 support force mean, flexible vs rigid [%]",
            100 * (PAPER_BEARING_MEAN[1] / PAPER_BEARING_MEAN[0] - 1),
            b6_rise,
            "±10 abs",
            1,
        ),
    ]
    hp = res["housing_disp_peaks_hz"]
    rows += [
        _row(
            f"housing displacement: largest peak in 1000-1300 Hz [Hz] (002 Fig. 18; our {hp['point']})",
            PAPER_DISP_PEAKS_HZ[0],
            hp["largest_1000_1300_hz"],
            "±2 %",
            0,
        ),
        _na(
            "housing displacement peak [Hz] (002 Fig. 18)",
            f"{PAPER_DISP_PEAKS_HZ[1]}",
            "no mesh line or harmonic of pairs 1/2 there",
        ),
        _row(
            f"housing displacement, largest [mm] (002 Fig. 18, node 23451; our {hot})",
            PAPER_DISP_MAX_MM,
            res["housing_disp_max_mm"][hot],
            rel(TOL_RESPONSE),
            4,
        ),
    ]
    for n in PAPER_RMS_TEST:
        q = f"RMS normal acceleration {n.replace('_', ' ')} [m/s^2] (004 Table 4, road test)"
        if n in rms:
            rows.append(_row(q, PAPER_RMS_TEST[n], rms[n], rel(TOL_RESPONSE), 1))
        else:
            rows.append(_na(q, f"{PAPER_RMS_TEST[n]}", "the papers give no position of this point"))
    rows += [
        _na(
            "RMS normal acceleration, points 2-8 (002 Table 3)",
            "35.2-98.6",
            "4th gear, whose gear pairs the papers do not give",
        ),
        _na("mesh, bearing and clutch parameters (004 Tables 2, 3; 002 eq. 10)", "-", "inputs of the model file"),
    ]
    return rows


def mode_summary(ff) -> str:
    """Errors of the model's housing modes against paper 004 Table 1 (EMA)."""
    n = min(20, len(ff))
    e = 100 * (np.asarray(ff[:n]) / np.asarray(PAPER_MODES_EXP[:n]) - 1)
    ok = int(np.sum(np.abs(e) <= 100 * TOL_MODE))
    return (
        f"{ok} of {n} within ±{100 * TOL_MODE:.0f} %, errors {e.min():+.1f} to {e.max():+.1f} % (rms "
        f"{np.sqrt(np.mean(e**2)):.1f} %); the mode spread f_20 / f_1 is {ff[n - 1] / ff[0]:.2f} against the "
        f"paper's {PAPER_MODES_EXP[n - 1] / PAPER_MODES_EXP[0]:.2f}"
    )


def load_update() -> dict | None:
    """The saved ``mbs-gearbox update --json`` result, if the updating was run."""
    import json

    return json.loads(UPDATE_JSON.read_text()) if UPDATE_JSON.is_file() else None


def update_text(update: dict | None) -> str:
    """What the saved housing updating did, and whether the model file took its result."""
    if update is None:
        return "The housing updating was not run (no results/seed_002/housing_update.json)."
    e0 = 100 * np.array([m["before"]["error"] for m in update["modes"]])
    e1 = 100 * np.array([m["after"]["error"] for m in update["modes"]])
    keys = ", ".join(f"{p['key']} {p['start']:.4g} -> {p['updated']:.4g}" for p in update["parameters"])
    text = (
        f"`{update['command']}`: {keys}; rms error {np.sqrt(np.mean(e0**2)):.1f} % before, "
        f"{np.sqrt(np.mean(e1**2)):.1f} % after, largest {np.abs(e0).max():.1f} % / {np.abs(e1).max():.1f} %"
        + "".join(f"; {n}" for n in update["notes"])
        + "."
    )
    mc = update.get("mesh_check")
    if mc is not None:
        f0, f1 = np.array(mc["element_size_m"]["default"]), np.array(mc["element_size_m"]["0.04"])
        e = 100 * (f1 / f0 - 1)
        text += (
            f" Mesh: element size 0.04 m moves modes 1-20 by {e.min():+.1f} to {e.max():+.1f} % against the "
            f"default (0.019 m, 6 elements per bending wavelength at 6 kHz), so no coarser mesh keeps them within a "
            f"few %; one default reduction took {mc['reduction_wall_s']['default']} s here "
            f"({mc['reduction_note']})."
        )
    if all(p["key"].startswith("materials.") for p in update["parameters"]):
        text += (
            " A material key scales every housing frequency by the same factor (exact), so it cannot change the "
            "spread of the modes: the optimum only trades the error of mode 1 against that of modes 12-20, and "
            "wants a modulus far below the paper's ~70 GPa aluminium. The wall thickness scales the wall-bending "
            "modes nearly alike (mode 1: 551 Hz at 12 mm, 372 Hz at 8 mm, the ratio of the thicknesses) and each "
            "of its evaluations re-meshes; the box size (a vector) is no updatable key. The model file keeps E = "
            "70 GPa and the 8 mm wall matched to mode 1. " + shell_text() + " The 6 % goal needs a "
            "housing with more, and more elongated, wall panels (ribs, covers, compartments) than a box of six "
            "walls: the count of a panel's modes between f_1 and 2.31 f_1 depends on its shape, not on its size "
            "or thickness."
        )
    return text


def shell_text() -> str:
    """The two-part shell housing's mode spread, from the housing-shell comparison (scripts/seed_housing_shells.py)."""
    import json

    path = Path(__file__).resolve().parents[1] / "results" / "housing_shells" / "results.json"
    if not path.is_file():
        return "The two-part shell was not compared (no results/housing_shells/results.json)."
    d = json.loads(path.read_text())
    lo, hi = d["band_hz"]
    parts = []
    for name in ("tracked_vehicle_6th", "tracked_vehicle_shell"):
        f = d[name]["free_free_hz"]
        parts.append(
            f"{name}: f_20 / f_1 = {f[19] / f[0]:.2f}, {sum(lo <= x <= hi for x in f)} modes in {lo:.0f}-{hi:.0f} Hz"
        )
    return (
        "The two-part shell is no denser than the box (results/housing_shells/results.json: "
        + "; ".join(parts)
        + f"; paper {PAPER_MODES_EXP[19] / PAPER_MODES_EXP[0]:.2f} and {d['paper_004_in_band']['experiment']} modes)."
    )


def update_table(update: dict | None) -> list[str]:
    if update is None:
        return []
    lines = ["", f"Updating, before and after (`{update['command']}`; no EMA shapes: MAC not available):", ""]
    lines += sc.md_table(
        ["mode", "EMA [Hz]", "before [Hz]", "error [%]", "after [Hz]", "error [%]"],
        [
            [
                i + 1,
                f"{m['measured_Hz']:.1f}",
                f"{m['before']['Hz']:.1f}",
                f"{100 * m['before']['error']:+.1f}",
                f"{m['after']['Hz']:.1f}",
                f"{100 * m['after']['error']:+.1f}",
            ]
            for i, m in enumerate(update["modes"])
        ],
    )
    return lines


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
    rms, disp_spec, disp_max = {}, {}, {}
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
        # displacement = v / (i w) below the same low-pass: its largest excursion (paper 002 Fig. 18)
        X = np.where((fv > 0) & (fv <= LOW_PASS), V / (2j * np.pi * np.where(fv > 0, fv, 1.0)), 0.0)
        disp_max[name] = float(np.max(np.abs(np.fft.irfft(X, len(vn)))))
        s = amplitude_spectrum(vn, fs, "hann", "peak")
        with np.errstate(divide="ignore", invalid="ignore"):
            disp_spec[name] = (s.frequency, np.where(s.frequency > 0, np.abs(s.values) / (2 * np.pi * s.frequency), 0))
    res["rms_normal_acc"] = rms
    res["housing_disp_max_mm"] = {n: 1e3 * v for n, v in disp_max.items()}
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
    lines_hz.update({f"engine order {o:g}": o * f_in for o in model.excitations.torque_ripple[0].orders})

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
        # paper 002 Fig. 18: the largest peak near its 1100 Hz one
        "largest_1000_1300_hz": float(
            f_d[(f_d >= 1000.0) & (f_d <= 1300.0)][np.argmax(x_d[(f_d >= 1000.0) & (f_d <= 1300.0)])]
        ),
        # paper 002 sect. 7.2: the engine's peaks are apparently lower than the mesh peaks
        "engine_to_mesh_line": max(v for n, v in x_at.items() if n.startswith("engine"))
        / min(x_at[f"{n} mesh"] for n in mesh_hz),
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
        g = d.group(T.bearing_force(PAPER_BEARING))
        axs[1, 0].plot(g.time, g.values[:, 1] / 1e3, color=col[k], label=k, lw=0.6)
        g = d.group(PROBE)
        axs[1, 1].plot(g.time, 1e6 * (g.values[:, 1] - g.values[:, 1].mean()), color=col[k], label=k, lw=0.6)
    axs[0, 0].axhline(n_out_theory, color="k", ls="--", lw=0.8, label="theory")
    for ax, yl, ttl in zip(
        axs.flat,
        ["output speed [rpm]", "mesh force pair 1 [kN]", "bearing 6 Fy [kN]", "gear b displacement y [um]"],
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
    b6 = bear[PAPER_BEARING]
    b6_rise = 100 * (abs(b6["flexible"]["Fy_mean"]) / abs(b6["rigid"]["Fy_mean"]) - 1)
    amplified = [b for b, v in bear.items() if v["std_ratio"] > 1.0]
    amplified_band = [b for b, v in bear.items() if v["high_ratio"] > 1.0]
    ratios = ", ".join(f"{b} {v['std_ratio']:.2f}" for b, v in bear.items())
    ratios_band = ", ".join(f"{b} {v['high_ratio']:.2f}" for b, v in bear.items())
    loss = max(m[k]["loss_of_contact_pct"] for m in mesh.values() for k in m)
    dspeed = 100 * (speed["flexible"]["mean"] / speed["rigid"]["mean"] - 1)
    update = load_update()
    acc_ratio = [rms[n] / PAPER_RMS_TEST[n] for n in rms if n in PAPER_RMS_TEST]
    hp = res["housing_disp_peaks_hz"]
    verdicts = verdict_rows(res, ff, speed, dspeed, mesh, dmean, dpeak, b6, b6_rise, rms, hot)
    n_pass = sum(r[-1] == "pass" for r in verdicts)
    n_fail = sum(r[-1] == "FAIL" for r in verdicts)
    res.update(
        mesh_mean_change_pct=dmean,
        mesh_peak_change_pct=dpeak,
        bearing_6_mean_rise_pct=b6_rise,
        output_speed_change_pct=dspeed,
        loss_of_contact_pct=loss,
        bearings_amplified=amplified,
        bearings_amplified_band=amplified_band,
        verdicts={"pass": n_pass, "fail": n_fail, "na": len(verdicts) - n_pass - n_fail},
        wall_s=timer.total,
    )
    ripple = model.excitations.torque_ripple[0]
    L = [
        "# Seed papers 002 / 004: tracked-vehicle gearbox in 6th gear, flexible vs rigid housing",
        "",
        "Every number of papers 002 and 004 that the model can produce. Verdict: pass if |project - paper| <= "
        "tolerance (relative '±x %' of the paper value, or absolute '±x abs'), judged on the printed numbers; "
        "n/a where the model cannot produce the quantity (the project column says why). Tolerances: housing modes "
        f"±{100 * TOL_MODE:.0f} % (paper 004's own FE-vs-EMA largest error); responses ±{100 * TOL_RESPONSE:.0f} % "
        "(paper 004's own simulation-vs-road-test largest error, Table 4); loads "
        f"±{100 * TOL_LOAD:.0f} %; the mean mesh force ±{100 * TOL_INPUT:.0f} % (it sets the load torque, "
        "an input: the row checks the load path and the ratios). Paper bearing forces and their changes are "
        "compared as magnitudes.",
        "",
    ]
    L += sc.md_table(["quantity", "paper", "project", "tolerance", "verdict"], verdicts)
    L += [
        f"{n_pass} pass, {n_fail} fail, {len(verdicts) - n_pass - n_fail} n/a. Mode: "
        f"{'quick' if args.quick else 'full'}; command: `python scripts/seed_002_tracked_vehicle.py"
        f"{' --quick' if args.quick else ''}`; model `models/tracked_vehicle_6th.toml` (sha256 "
        f"{model.sha256[:12]}). {op.speed_rpm:.0f} rpm input, road load T0 = {op.torque:.0f} N m + "
        f"{model.load.quadratic_coefficient} w^2, engine ripple orders {ripple.orders} with {ripple.amplitudes} "
        f"N m; {duration} s recorded after settling (paper: steady state, step 0.01 ms; our step "
        f"{runs['flexible'].summary['step_size']:.3g} s).",
        "",
        "## Where the goals are missed, and why",
        "",
        f"- **Housing modes** (rows 'housing mode'): {mode_summary(ff)}. {update_text(update)}",
        f"- **Bearing 6 mean support force rise** (paper +42.8 %, ours {b6_rise:+.1f} %): each shaft of the "
        "model sits on two bearings, so its mean bearing reactions follow from the mean mesh forces by statics "
        "whatever the housing's stiffness; the housing can only change them through the mesh-force mean "
        f"(pair 1 {dmean:+.2f} %) and the bearings' radial-axial coupling. The paper's rise needs a statically "
        "indeterminate support (e.g. the paper's nine bearings with shafts on three supports) or a non-linear "
        "bearing whose mean force follows the fluctuation; neither is in the papers' data for this gearbox.",
        f"- **Peak mesh force** (rigid {m1['rigid']['peak']:.0f} N against 40461 N): our spur meshes have a large "
        f"static transmission error; pair 1 loses contact {m1['rigid']['loss_of_contact_pct']:.2f} % (rigid) / "
        f"{m1['flexible']['loss_of_contact_pct']:.2f} % (flexible) of the time with the ripple of the model file "
        "(it was 2.3 % with the earlier 35 % ripple). The papers do not give the micro-geometry or say spur or "
        "helical.",
        f"- **RMS accelerations** (Table 4): ours are {min(acc_ratio):.1f}-{max(acc_ratio):.1f} x the road test at "
        "the four points the model has. Our housing is a plain closed box, not the ribbed casting with covers, "
        "its modes 12-20 lie above the paper's, near the mesh lines (888.5, 1100 Hz), and our points sit at wall "
        "centres, where the wall modes have their largest amplitudes (the papers give no positions); which of "
        "these dominates was not tested.",
        f"- **Output speed deviation** (paper 4.61 %, ours {speed['rigid']['max_dev_pct']:.2f} %): the model holds "
        "the input speed with a PI speed controller (a stand-in for the engine and its governor); the paper's "
        "engine model with crankshaft and flexible supports lets the speed swing more. The flexible-vs-rigid "
        "equality the paper reports is reproduced.",
        "- **Housing peak at 1564.4 Hz** (paper 002 Fig. 18): not a mesh frequency or harmonic of the 33/26 and "
        f"21/37 pairs at 2000 rpm ({', '.join(f'{f:.1f}' for f in mesh_hz.values())} Hz); paper 002 has more "
        "gear pairs in its power flow than paper 004 tabulates.",
        "",
        "## Flexible vs rigid housing, side by side",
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
    ]
    for p in model.gear_pairs:
        m = mesh[p.name]
        rows += [
            [f"mesh force {p.name} {q} [N]", "-", "-", f"{m['rigid'][q]:.0f}", f"{m['flexible'][q]:.0f}"]
            for q in ("mean", "peak", "std", "min")
        ]
        rows.append(
            [
                f"mesh {p.name} contact lost [% of time]",
                "-",
                "-",
                f"{m['rigid']['loss_of_contact_pct']:.2f}",
                f"{m['flexible']['loss_of_contact_pct']:.2f}",
            ]
        )
    for b, v in bear.items():
        pb = [f"{PAPER_BEARING_MEAN[0]:.1f}", f"{PAPER_BEARING_MEAN[1]:.1f}"] if b == PAPER_BEARING else ["-", "-"]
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
        f"Housing flexibility leaves the mesh force nearly unchanged (pair 1 mean {dmean:+.2f} %, peak "
        f"{dpeak:+.2f} %) while the radial bearing-force fluctuation (RMS) grows on {len(amplified)} of "
        f"{len(bear)} bearings (flexible/rigid: {ratios}); in {HOUSING_BAND[0]:.0f}-{HOUSING_BAND[1]:.0f} Hz, the "
        f"band of the housing modes, on {len(amplified_band)} of {len(bear)} ({ratios_band}). Papers 002/004: "
        "mesh force unchanged, bearing-force fluctuation much larger with the flexible housing.",
        "",
        "### Housing response (flexible run)",
        "",
        f"Mesh frequencies at {op.speed_rpm:.0f} rpm: "
        + ", ".join(f"{n} {f:.1f} Hz" for n, f in mesh_hz.items())
        + f"; engine firing order 4: {4 * f_in:.1f} Hz. Point {hot} (largest RMS), five largest displacement "
        "peaks: "
        + ", ".join(f"{f:.0f} Hz ({tg})" for f, tg in zip(peaks, peak_tags))
        + f" (resolution {df_sp:.0f} Hz); amplitude at the lines: "
        + ", ".join(f"{n} {1e6 * v:.2f} um" for n, v in x_at.items())
        + f". Engine line / smaller mesh line = {hp['engine_to_mesh_line']:.2f} (paper 002 sect. 7.2: the engine "
        "peaks are 'apparently lower' than the mesh peaks).",
        "",
        "### Housing free-free modes",
        "",
        f"Reduced housing of the model ({body.n_modes} HCB coordinates, interfaces free), against paper 004 Table 1:",
        "",
    ]
    L += sc.md_table(
        ["mode", "ours [Hz]", "paper EMA [Hz]", "error vs EMA [%]", "paper FEM [Hz]"],
        [
            [i + 1, f"{ff[i]:.0f}", PAPER_MODES_EXP[i], f"{100 * (ff[i] / PAPER_MODES_EXP[i] - 1):+.1f}"]
            + [PAPER_MODES_FEM[i]]
            for i in range(min(20, len(ff)))
        ],
    )
    L += update_table(update)
    L += [
        "## What the checks catch",
        "",
        "`tests/test_seed_scripts.py::test_tracked_vehicle_flexible_vs_rigid` runs the quick mode and checks:",
        "",
        "- the verdict column of the table above follows from its paper, project and tolerance columns (the "
        "same recomputation on the committed full-mode results.md): catches a verdict written by hand or a "
        "tolerance applied to other numbers than those printed;",
        "- output speed flexible/rigid within 1 % (paper 002 sect. 7.1.1): catches a housing coupling that "
        "slips or adds compliance in the drive path;",
        "- mean mesh force flexible/rigid within 5 % and peak within 10 % (paper 002 sect. 7.1.2): catches a "
        "housing whose bore motion enters the mesh as a transmission error;",
        "- the radial bearing-force fluctuation larger with the flexible housing on at least 4 of 6 bearings "
        "(papers 002/004): a housing that is not coupled (rigid in both runs) gives ratios of exactly 1;",
        "- the countershaft displacement at gear b larger with the flexible housing (paper 002 Fig. 16);",
        "- no loss of tooth contact with the ripple of the model file: catches a ripple or a load that lifts "
        "the teeth off (the former 35 % ripple did, 2.3 % of the time);",
        "- housing mode 1 within 10 % of 367.2 Hz (paper 004 Table 1): a boss that does not reach its wall "
        "leaves zero-frequency free-free modes.",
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
