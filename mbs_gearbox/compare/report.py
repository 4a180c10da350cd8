"""Comparison report: ``comparison.json``, ``comparison.md`` and PNG figures of a
:class:`~.runs.ComparisonResult` (the comparison itself knows nothing of files)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from .metrics import db
from .runs import ComparisonResult


def _f(x: float | None, fmt: str = ".2f") -> str:
    return "-" if x is None or not np.isfinite(x) else format(x, fmt)


def _slug(label: str) -> str:
    return label.replace(" ", "_").replace("/", "_")


def markdown(result: ComparisonResult) -> str:
    """The report as Markdown text."""
    lines = [
        f"# Simulation vs measurement ({result.mode.replace('_', ' ')})",
        "",
        f"- simulation: `{result.sim_source}`",
        f"- measurement: `{result.measured_source}`",
        f"- orders of shaft `{result.shaft}`: {', '.join(f'{k:g}' for k in result.orders)}",
        (
            "- common speed range: {:.0f}-{:.0f} rpm"
            if result.mode == "runup"
            else "- mean speeds: simulation {:.1f} rpm, measurement {:.1f} rpm"
        ).format(*result.speed_range_rpm),
        "- differences are measured minus simulated",
        "",
    ]
    lines += ["## Warnings", ""]
    lines += [f"- **{w}**" for w in result.warnings] or ["- none"]
    for s in result.signals:
        lines += [
            "",
            f"## {s.label} ({s.quantity}, dB re {s.reference:g} {s.unit})",
            "",
            f"RMS (AC): simulation {s.rms_sim:.4g} {s.unit}, measurement "
            f"{s.rms_meas:.4g} {s.unit}, difference {_f(s.rms_diff_db)} dB",
            "",
        ]
        if result.mode == "runup":
            lines += [
                "| order | peak sim [dB] | peak meas [dB] | diff [dB] | mean diff [dB] | Pearson (dB) | FRAC |",
                "|---|---|---|---|---|---|---|",
            ]
            lines += [
                f"| {o.order:g} | {_f(o.level_sim_db)} | {_f(o.level_meas_db)} | "
                f"{_f(o.diff_db)} | {_f(o.mean_diff_db)} | {_f(o.pearson_db, '.3f')} | "
                f"{_f(o.frac, '.3f')} |"
                for o in s.orders
            ]
            peaks = [(o.order, p) for o in s.orders for p in o.peaks]
        else:
            lines += ["| order | sim [dB] | meas [dB] | diff [dB] |", "|---|---|---|---|"]
            lines += [
                f"| {o.order:g} | {_f(o.level_sim_db)} | {_f(o.level_meas_db)} | {_f(o.diff_db)} |" for o in s.orders
            ]
            peaks = [(None, p) for p in s.spectral_peaks]
        lines += ["", "Peaks (resonances on order cuts / tones in spectra):", ""]
        if peaks:
            lines += [
                "| order | f sim [Hz] | f meas [Hz] | shift [%] | level sim [dB] | level meas [dB] |",
                "|---|---|---|---|---|---|",
            ]
            lines += [
                f"| {'-' if k is None else f'{k:g}'} | {p.frequency_sim:.2f} | "
                f"{p.frequency_meas:.2f} | {100 * p.shift:+.2f} | "
                f"{_f(p.level_sim_db)} | {_f(p.level_meas_db)} |"
                for k, p in peaks
            ]
        else:
            lines += ["none paired"]
        lines += ["", "| 1/3-octave band [Hz] | sim [dB] | meas [dB] | diff [dB] |", "|---|---|---|---|"]
        lines += [
            f"| {f:g} | {_f(a)} | {_f(b)} | {_f(d)} |"
            for f, a, b, d in zip(s.band_nominal_hz, s.band_sim_db, s.band_meas_db, s.band_diff_db)
        ]
    return "\n".join(lines) + "\n"


WATERFALL_RANGE_DB = 50.0  # colour range below the highest level of a waterfall
WATERFALL_HOLD_ORDERS = 0.5  # half-width of the display hold: an order line 1/8 order wide is a hairline


def _legible(axis: np.ndarray, level_db: np.ndarray, half_width: float) -> np.ndarray:
    """Each line's level replaced by the maximum within ``half_width`` of it along ``axis``, so that a line
    of one bin shows a few pixels wide; the peak levels are kept.

    Examples
    --------
    >>> _legible(np.arange(5.0), np.array([[0.0, 0.0, 9.0, 0.0, 0.0]]), 1.0)
    array([[0., 9., 9., 9., 0.]])
    """
    from scipy.ndimage import maximum_filter1d

    step = float(np.median(np.diff(axis))) if axis.size > 1 else 1.0
    size = 2 * int(round(half_width / step)) + 1
    return maximum_filter1d(level_db, size=size, axis=-1, mode="nearest")


def _figures(result: ComparisonResult, out: Path) -> dict[str, str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = {}
    for s in result.signals:
        c = result.curves[s.label]
        unit = f"dB re {s.reference:g} {s.unit}"
        if result.mode == "runup":
            n = len(s.orders)
            fig, axes = plt.subplots(n, 1, figsize=(8, 2.6 * n + 0.6), sharex=True, squeeze=False)
            for j, (ax, o) in enumerate(zip(axes[:, 0], s.orders)):
                for key, style, name in (("sim", "-", "simulation"), ("meas", "--", "measurement")):
                    oc = c[key]
                    idx = np.argsort(oc.rpm)
                    ax.plot(oc.rpm[idx], db(oc.amplitude[idx, j], s.reference), style, label=name)
                ax.axvspan(*c["range"], color="0.9", zorder=0)
                ax.set_title(
                    f"order {o.order:g}: peak diff {_f(o.diff_db)} dB, Pearson {_f(o.pearson_db, '.3f')}", fontsize=9
                )
                ax.set_ylabel(f"level [{unit}]")
                ax.grid(True, alpha=0.3)
                ax.legend(fontsize=8)
            axes[-1, 0].set_xlabel(f"speed of shaft {result.shaft} [rpm]")
            fig.suptitle(f"Order cuts, {s.label}")
            name = f"order_cuts_{_slug(s.label)}.png"
        else:
            fig, ax = plt.subplots(figsize=(8, 4))
            top = -np.inf
            for key, name, color in (("meas", "measurement", "C1"), ("sim", "simulation", "C0")):
                sp = c[key]
                lv = db(sp.values, s.reference)
                top = max(top, float(np.max(lv)))
                ax.plot(sp.frequency, lv, lw=0.8, color=color, label=name)
            ax.set_ylim(top - 100.0, top + 10.0)  # 100 dB of dynamic range
            ax.set_xlabel("frequency [Hz]")
            ax.set_ylabel(f"peak amplitude [{unit}]")
            ax.set_title(f"Amplitude spectrum, {s.label}")
            ax.grid(True, alpha=0.3)
            ax.legend()
            name = f"spectrum_{_slug(s.label)}.png"
        fig.tight_layout()
        fig.savefig(out / name, dpi=110)
        plt.close(fig)
        files[name] = str(out / name)

        if result.mode == "runup":
            wf = [c["waterfall_sim"], c["waterfall_meas"]]
            x_max = 1.5 * max(result.orders)
            lv = [_legible(w.axis, db(w.amplitude, s.reference), WATERFALL_HOLD_ORDERS) for w in wf]
            top = max(float(np.nanmax(v[:, w.axis <= x_max])) for w, v in zip(wf, lv))
            fig, axes = plt.subplots(1, 2, figsize=(12, 5), sharey=True)
            for ax, w, v, name in zip(axes, wf, lv, ("simulation", "measurement")):
                # light floor: the order lines and resonances stand out dark on white, not as hairlines on black
                m = ax.pcolormesh(
                    w.axis, w.rpm, v, vmin=top - WATERFALL_RANGE_DB, vmax=top, cmap="magma_r", shading="nearest"
                )
                ax.set_xlim(0, x_max)
                ax.set_xlabel(f"order of shaft {result.shaft} [-]")
                ax.set_title(f"{name}")
                ax.grid(True, alpha=0.3)
            axes[0].set_ylabel(f"speed of shaft {result.shaft} [rpm]")
            fig.colorbar(m, ax=axes, label=f"peak amplitude [{unit}]")
            fig.suptitle(f"Waterfall, {s.label} (levels held over ±{WATERFALL_HOLD_ORDERS:g} order for legibility)")
            name = f"waterfall_{_slug(s.label)}.png"
            fig.savefig(out / name, dpi=110)
            plt.close(fig)
            files[name] = str(out / name)

        fig, ax = plt.subplots(figsize=(8, 3.5))
        x = np.arange(len(s.band_nominal_hz))
        ax.plot(x, s.band_sim_db, "o-", label="simulation")
        ax.plot(x, s.band_meas_db, "s--", label="measurement")
        ax.set_xticks(x, [f"{f:g}" for f in s.band_nominal_hz], rotation=90, fontsize=7)
        ax.set_xlabel("one-third-octave band, nominal centre [Hz]")
        ax.set_ylabel(f"band level [{unit}]")
        ax.set_title(f"One-third-octave band levels, {s.label}")
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend()
        fig.tight_layout()
        name = f"bands_{_slug(s.label)}.png"
        fig.savefig(out / name, dpi=110)
        plt.close(fig)
        files[name] = str(out / name)
    return files


def write_report(result: ComparisonResult, output_dir: str | os.PathLike, figures: bool = True) -> dict[str, str]:
    """Write ``comparison.json``, ``comparison.md`` (and the PNG figures) into ``output_dir``
    (created if missing).

    Returns
    -------
    dict of str to str
        Paths of the written files by file name; ``comparison.json`` lists them under ``files``.
    """
    out = Path(output_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = _figures(result, out) if figures else {}
    files["comparison.md"] = str(out / "comparison.md")
    files["comparison.json"] = str(out / "comparison.json")
    (out / "comparison.md").write_text(markdown(result), encoding="utf-8")
    (out / "comparison.json").write_text(json.dumps({**result.as_dict(), "files": files}, indent=2), encoding="utf-8")
    return files
