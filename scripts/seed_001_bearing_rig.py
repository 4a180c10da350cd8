"""Seed paper 001, sect. 6.1 / Fig. 10: bearing force of the bearing test rig under a shaker.

A shaft on a B71907 angular-contact pair (in the strain-gauge force sensor) and a support bearing
turns at 1000 rpm while a shaker pushes at 350 Hz and its six first multiples (the mesh of a
21-tooth gear, 21 x 1000/60 Hz). The script simulates ``models/bearing_test_rig.toml``, takes the
spectrum of the sensor-bearing force along the shaker and writes ``results.md`` (opening with the table of
the paper's findings the model can produce, as numbers with criteria; ``seed_001_table``; then our tone
amplitudes beside the shaker amplitudes) and ``bearing_force_spectrum.png``.

Run: ``python scripts/seed_001_bearing_rig.py [--quick] [--output DIR]``
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import seed_001_table as st  # noqa: E402
import seeds_common as sc  # noqa: E402

SENSOR, SUPPORT = "sensor_B71907", "support"
#: the first part of the record is the start transient (the shaker switches on at t = 0 from rest)
SKIP = 0.02
#: ranges of the strain-gauge sensor (sect. 3.1): radial, axial [N]
SENSOR_RADIAL_N, SENSOR_AXIAL_N = 2000.0, 1000.0


def main() -> None:
    args = sc.parse_args(__doc__.splitlines()[0], "results/seed_001/bearing_rig")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mbs_gearbox.analysis import amplitude_spectrum
    from mbs_gearbox.frequency import modal_table
    from mbs_gearbox.model import load
    from mbs_gearbox.record import Run
    from mbs_gearbox.record import topics as T
    from mbs_gearbox.simulate.operating_point import run_operating_point

    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    timer = sc.Timer()
    model = load(sc.MODELS / "bearing_test_rig.toml")
    shaker = model.excitations.harmonic_force[0]
    f_sh = np.asarray(shaker.frequencies)
    a_sh = np.asarray(shaker.amplitudes)
    duration = 0.1 if args.quick else model.operating_points[0].duration
    res = run_operating_point(model, duration=duration, output=out / "rig.mcap", progress=False)
    t_run = timer.lap(f"time integration, {duration} s at 1000 rpm")
    modes = modal_table(model, speed_rpm=1000.0, n=6)
    timer.lap("linearised rotor modes")

    d = Run(res.output)
    axis = int(np.argmax(np.abs(shaker.direction)))
    ch = "xyz"[axis]
    spectra, tones = {}, {}
    for b in (SENSOR, SUPPORT):
        g = d.group(T.bearing_force(b))
        keep = g.time >= g.time[0] + SKIP
        x = g.values[keep, axis]
        fs = sc.sample_rate(g.time)
        spectra[b] = amplitude_spectrum(x - x.mean(), fs, "hann", "peak")
        tones[b] = np.array([sc.tone_amplitude(x, fs, f) for f in f_sh])
    sens = spectra[SENSOR]
    df = sens.resolution
    # largest local maxima of the sensor spectrum between 200 Hz and 2600 Hz
    a = np.abs(sens.values)
    band = (sens.frequency > 200.0) & (sens.frequency < 2600.0)
    peaks = [i for i in np.flatnonzero(band)[1:-1] if a[i] >= a[i - 1] and a[i] >= a[i + 1]]
    top = sorted(sorted(peaks, key=lambda i: -a[i])[: len(f_sh)], key=lambda i: sens.frequency[i])
    top_f = sens.frequency[top]
    matched = sum(bool(np.min(np.abs(f_sh - f)) <= 1.5 * df) for f in top_f)
    floor = float(np.median(a[band]))
    ratio = tones[SENSOR] / a_sh
    k_small = int(np.argmin(ratio))
    top5 = sorted(peaks, key=lambda i: -a[i])[:5]
    n5 = sum(bool(np.min(np.abs(f_sh - sens.frequency[i])) <= 1.5 * df) for i in top5)
    top5_at_shaker = n5 == 5
    i1750, i2100 = list(f_sh).index(1750.0), list(f_sh).index(2100.0)
    db_1750 = 20 * np.log10(ratio[i1750] / np.median(np.delete(ratio, i1750)))
    db_2100 = 20 * np.log10(ratio[i2100] / np.median(ratio))
    g = d.group(T.bearing_force(SENSOR))
    keep = g.time >= g.time[0] + SKIP
    f_radial = float(np.hypot(g.values[keep, 0], g.values[keep, 1]).max())
    f_axial = float(np.abs(g.values[keep, 2]).max())
    rpm = float(np.abs(d.group(T.shaft_speed("rotor")).channel("speed")).mean()) * 30 / np.pi
    paper_rows = [
        st.Row(
            "shaft speed (measured mean) [rpm]",
            "1000",
            f"{rpm:.1f}",
            "± 1",
            catches="a drive that does not hold the test speed",
        ),
        st.Row(
            "peaks at the shaker frequencies: of the 5 largest peaks of the sensor force (200-2600 Hz), those at "
            "shaker lines (within 1.5 lines)",
            "yes (Fig. 10)",
            f"{n5} of 5",
            ">= 5",
            catches="a force path that makes lines of its own (rattling in a clearance, impacts, numerical noise), "
            "or the spectrum of the wrong channel",
        ),
        st.Row(
            "no significant peak at 1750 Hz (simulation): sensor/shaker at 1750 Hz vs the median of the other "
            "lines [dB]",
            "no peak (Fig. 10)",
            f"{db_1750:.1f}",
            "<= -20",
            catches="a rotor without the sensor-bearing anti-resonance near 1750 Hz (other dimensions or bearing "
            "stiffness); our reason differs from the paper's (see below)",
        ),
        st.Row(
            "small response at 2100 Hz despite the excitation: sensor/shaker at 2100 Hz vs the median of all lines "
            "[dB]",
            "small (Fig. 10)",
            f"{db_2100:.1f}",
            "<= 0",
            catches="a transmissibility that rises at 2100 Hz (a rotor mode there); weak: below the median only",
        ),
        st.Row(
            "largest radial force on the sensor bearing [N]",
            "±2000 (sensor range, sect. 3.1)",
            f"{f_radial:.0f}",
            f"<= {SENSOR_RADIAL_N:.0f}",
            catches="a shaker force or lever ratio wrong by a factor",
        ),
        st.Row(
            "largest axial force on the sensor bearing [N]",
            "±1000 (sensor range, sect. 3.1)",
            f"{f_axial:.0f}",
            f"<= {SENSOR_AXIAL_N:.0f}",
            catches="the pair's internal preload leaking into the force on the housing",
        ),
        st.Row(
            "simulated peaks higher than measured",
            "yes (default damping, Fig. 10)",
            why="no measurement; the shaker force the paper applied is not given (ours is assumed)",
        ),
        st.Row(
            "compensation matrix K of the strain-gauge sensor, noise ±2 N above 3000 Hz",
            "eq. (1), sect. 3.1",
            why="sensor calibration and amplifier: the model records the bearing force itself",
        ),
    ]

    fig, ax = plt.subplots(figsize=(9, 4.5))
    for b in (SENSOR, SUPPORT):
        s = spectra[b]
        m = s.frequency <= 3000.0
        ax.semilogy(s.frequency[m], np.abs(s.values[m]) + 1e-3, label=f"bearing force F{ch}, {b}")
    ax.semilogy(f_sh, a_sh, "kv", label="shaker force (model input)")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("amplitude [N]")
    ax.set_title("Bearing test rig at 1000 rpm, shaker 350 Hz x k (cf. seed 001 Fig. 10)")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    sc.save_fig(fig, out / "bearing_force_spectrum.png")
    (out / "rig.mcap").unlink(missing_ok=True)  # keep the results folder small
    timer.lap("analysis and figure")

    lines = [
        "# Seed 001 (ISMA 2018), sect. 6.1: bearing test rig under a shaker",
        "",
        "The paper's findings for the rig (Fig. 10 is a picture; the criteria turn its statements into numbers: "
        "`± t` on the difference, `<=`/`>=` on the project value; the verdicts follow from the printed cells):",
        "",
        *st.paper_table(paper_rows),
        "What each check would catch:",
        "",
        *st.catches_list(paper_rows),
        f"Mode: {'quick' if args.quick else 'full'}; command: `python scripts/seed_001_bearing_rig.py"
        f"{' --quick' if args.quick else ''}`; model `models/bearing_test_rig.toml` "
        f"(sha256 {model.sha256[:12]}).",
        "",
        "## What is compared",
        "",
        "The paper (Fig. 10) gives no numbers, only the picture: the simulated bearing force shows peaks at "
        "the shaker frequencies (350 Hz and the six first multiples) with the correct tendency, higher "
        "than measured (default damping), no peak at 1750 Hz (a rig eigenfrequency not modelled), and a "
        "small bearing response at 2100 Hz despite the high excitation there.",
        "",
        "## Assumed (not in the paper)",
        "",
        "- shaker amplitudes 100 N at 350 Hz falling as 1/k (the measured shaker force is not given);",
        "- shaft dimensions, the support bearing (6007-like deep-groove, zero operating clearance), rigid brackets;",
        "- B71907 internal geometry (17 balls 6.35 mm, 25 deg, preload 170 N).",
        "",
        "## Results",
        "",
        f"Record {duration} s (first {SKIP} s skipped as start transient), resolution {df:.1f} Hz, "
        f"force along the shaker ({ch}).",
        "",
    ]
    rows = [
        [f"{f:.0f}", f"{a0:.1f}", f"{ts:.2f}", f"{tp:.2f}", f"{r:.3f}"]
        for f, a0, ts, tp, r in zip(f_sh, a_sh, tones[SENSOR], tones[SUPPORT], ratio)
    ]
    lines += sc.md_table(
        ["frequency [Hz]", "shaker [N]", f"sensor bearing F{ch} [N]", f"support F{ch} [N]", "sensor / shaker"], rows
    )
    lines += [
        f"- largest {len(f_sh)} spectral peaks of the sensor force (200-2600 Hz) at "
        f"{', '.join(f'{f:.0f}' for f in top_f)} Hz: **{matched} of {len(f_sh)}** lie at shaker "
        "frequencies (within 1.5 lines).",
        f"- the five largest peaks all at shaker frequencies: **{top5_at_shaker}**; spectral floor "
        f"(median 200-2600 Hz) {floor:.3g} N = {floor / tones[SENSOR][0]:.2e} of the 350 Hz line.",
        f"- smallest sensor/shaker ratio at {f_sh[k_small]:.0f} Hz ({ratio[k_small]:.3f}); at 2100 Hz the "
        f"ratio is {ratio[list(f_sh).index(2100.0)]:.3f}."
        if 2100.0 in list(f_sh)
        else "",
        f"- linearised rotor modes at 1000 rpm (static state): "
        f"{', '.join(f'{f:.0f}' for f in modes.coupled.frequency_hz)} Hz.",
        "",
        "",
    ]
    lines += [
        "## Physics conclusion",
        "",
        f"The bearing force repeats the shaker's line spectrum: {matched} of the {len(f_sh)} largest peaks "
        "sit at the shaker frequencies (paper: peaks at the shaker frequencies, correct tendency). "
        "How much of each shaker line reaches the sensor bearing is set by the rotor's dynamics on its two "
        "bearings (lever ratio and the rotor modes listed above), not by the shaker amplitude alone.",
        "",
        "## Did not match / why",
        "",
        "- Absolute levels cannot be compared: the paper shows only a figure and its measured shaker force "
        "is not given (our shaker amplitudes are assumed).",
        "- The paper explains its missing 1750 Hz peak by a rig mode not modelled and its small 2100 Hz "
        "response by the rig's dynamics (condensed FE brackets); our rigid-bracket rig shows a small response "
        "at both through the rotor's own dynamics on its two bearings (an anti-resonance of the sensor "
        "bearing near 1750 Hz), with assumed dimensions: a qualitative agreement, not a validation.",
        "- The support bearing carries no static load (no gravity in the model): its linearised Hertz "
        "stiffness at rest is zero, hence the low rocking mode of the linear model above; the time domain "
        "loads it with the shaker force (non-linear contact). With the original 10 um clearance the unloaded "
        "rotor rattled in the gap and buried the lines in a broadband impact floor, so the model now has zero "
        "operating clearance (model change, stated in the file).",
        "",
        "## Run time",
        "",
    ]
    lines += timer.table()
    lines += [
        f"Time integration: {res.summary.get('us_per_step', float('nan')):.0f} us/step, "
        f"{t_run / duration:.0f} s wall per simulated second.",
        "",
    ]
    (out / "results.md").write_text("\n".join(lines))
    sc.write_json(
        out / "results.json",
        {
            "quick": args.quick,
            "duration_s": duration,
            "shaker_hz": f_sh,
            "shaker_n": a_sh,
            "sensor_tone_n": tones[SENSOR],
            "support_tone_n": tones[SUPPORT],
            "top_peaks_hz": top_f,
            "matched_of_top": matched,
            "top5_at_shaker": bool(top5_at_shaker),
            "paper_table": [{"quantity": x.quantity, "verdict": x.verdict} for x in paper_rows],
            "floor_n": floor,
            "wall_s": timer.total,
        },
    )
    print(f"wrote {out / 'results.md'}")


if __name__ == "__main__":
    main()
