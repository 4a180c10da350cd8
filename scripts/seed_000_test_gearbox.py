"""Seed paper 000 (Zeman/Hajzman test gearbox, TE excitation): Table 1 eigenfrequencies, acoustic power
over speed (upper effective estimate and the three TE harmonics), acoustic power density on the housing
at a resonant speed (Figs. 3-6).

Usage: ``python3 scripts/seed_000_test_gearbox.py [--quick] [--out results/seed_000]``

Model: ``models/test_gearbox_te.toml`` as it is (flexible shafts, 60-mode box housing, kinematic TE
``Delta(t) = sum_k S_k sin(k w_z t)``, S = 5, 2.5, 1.67 um, ``mode = 'replace'``).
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
    table = {
        "shafts": complex_modes(rigid.M, 0 * rigid.D, rigid.K, rigid.blocks, 10),
        "housing": complex_modes(M, 0 * D, K, {"housing": np.arange(M.shape[0])}, 10),
        "coupled": complex_modes(lm.M, 0 * lm.D, lm.K, lm.blocks, 10),
    }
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
    res, tab = r["res"], r["table"]
    rows = paper_rows(tab, float(r["n_res"]))
    passed = sum(ok for *_, ok in rows)
    lines = [
        "# Seed paper 000 — test gearbox excited by the kinematic transmission error",
        "",
        f"## Paper against project: {passed} of {len(rows)} within tolerance",
        "",
        "| quantity | paper | project | tolerance | pass |",
        "|---|---|---|---|---|",
        *[
            f"| {q} | {a:.0f} | {b:.0f} | {100 * tol:.0f} % | {'pass' if ok else 'FAIL'} ({100 * (b / a - 1):+.0f} %) |"
            for q, a, b, tol, ok in rows
        ],
        "",
        "Why they miss: the paper gives no dimensions, so shafts, bearings and box are assumptions (the model "
        "header says which); the first two modes of our shafts column are axial rigid-body modes of spur gears on "
        "unloaded deep-groove bearings, and the paper's 104 Hz is most likely the torsional mode of the drive "
        "couplings, which this model does not have (issue 21: a driveline and a model update to the table).",
        "",
        f"Command: `python3 scripts/seed_000_test_gearbox.py{' --quick' if quick else ''}`; wall time {wall:.1f} s ("
        + ", ".join(f"{k} {v:.1f} s" for k, v in r["timings"].items())
        + ").",
        "",
        "Model `models/test_gearbox_te.toml` as is: its header states what is assumed (the paper gives no "
        "dimensions: spur pair 30/60, module 3 mm, shafts 30/40 mm, four deep-groove ball bearings, a "
        "5 mm steel box). Shafts flexible (" + ", ".join(r["flexible"]) + f"; reduced shaft bodies), "
        f"60 housing modes; {r['n_coordinates']} coordinates in the coupled linear model (paper: 580).",
        "",
        "## Table 1: eigenfrequencies [Hz] (undamped, at standstill; paper 000 eq. (11))",
        "",
        "| nu | shafts on rigid frame: ours | paper | housing: ours | paper | whole gearbox: ours | paper |",
        "|---|---|---|---|---|---|---|",
    ]
    for i in range(10):
        row = [f"{tab[k].frequency_hz[i]:.0f} | {PAPER_TABLE[k][i]}" for k in ("shafts", "housing", "coupled")]
        lines.append(f"| {i + 1} | " + " | ".join(row) + " |")
    below_shafts = bool(np.all(tab["coupled"].frequency_hz[:10] <= tab["shafts"].frequency_hz[:10] * (1 + 1e-9)))
    below_housing = bool(tab["coupled"].frequency_hz[0] < tab["housing"].frequency_hz[0])
    L = r["L_up"]
    i = r["i_res"]
    lines += [
        "",
        "Physics (paper 000: 'the housing is relatively compliant and due to this fact the first eigenfrequencies "
        f"of the whole gearbox are relatively low'): every coupled eigenfrequency nu = 1..10 lies at or below the "
        f"shafts-on-rigid-frame one: **{below_shafts}**; the first coupled one lies below the first housing one: "
        f"**{below_housing}**. This is a consistency check, not a validation: the rigid frame is the coupled "
        "system with the housing coordinates held, so by the Rayleigh constraint theorem each of its "
        "eigenfrequencies is >= the coupled one of the same index. It would catch a rigid-frame model that is not "
        "the coupled model constrained (other bearing or mesh stiffness), never a wrong gearbox.",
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
        "## What does not match and why",
        "",
        "* The eigenfrequencies and the resonant speed: the paper's gearbox dimensions are unknown, the model's "
        "shafts, bearings and box are assumptions, so the numbers differ; the comparison is of the pattern "
        "(coupled frequencies below the subsystems').",
        f"* The power-density figures are at our own resonant speed {r['n_res']:.0f} rpm instead of 2350 rpm.",
        "",
        "Figures: " + ", ".join(f"`{f}`" for f in r["files"]) + " (cf. paper 000, Figs. 3-6).",
        "",
        "```json",
        json.dumps(
            {
                "coupled_below_shafts": below_shafts,
                "coupled_first_below_housing": below_housing,
                "resonance_rpm": r["n_res"],
                "paper_rows": [
                    {"quantity": q, "paper": a, "project": b, "tolerance": t, "pass": ok} for q, a, b, t, ok in rows
                ],
                "flexible_shafts": bool(r["flexible"]),
                "table": {k: [round(float(x), 2) for x in v.frequency_hz[:10]] for k, v in tab.items()},
            }
        ),
        "```",
        "",
    ]
    (out / "results.md").write_text("\n".join(lines))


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
