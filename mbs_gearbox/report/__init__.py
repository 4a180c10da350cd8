"""NVH reports of recorded runs: figures (PNG) and key numbers (``summary.json``/``.md``).

What it offers: :func:`write_report` (the report of a recording, optionally against a second one)
and :func:`build_report` (the same without writing, from :class:`mbs_gearbox.record.Run` objects);
the pieces are :mod:`.quantities` (spectra, ERP, order cuts via :mod:`mbs_gearbox.analysis`),
:mod:`.figures` (matplotlib Figures) and :mod:`.summary`; :mod:`.example` writes synthetic
recordings with known content for its tests.

It knows nothing of the physics or the engine that made a run: it reads what ``record/`` recorded.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..analysis import power_level
from ..record import Run, partial_note
from ..record import topics as T
from . import figures as F
from . import quantities as Q
from .summary import build_summary, summary_markdown

__all__ = ["write_report", "build_report", "ReportResult"]

_TWO_PI = 2.0 * np.pi
_FORCES = ("Fx", "Fy", "Fz")


@dataclass(frozen=True)
class ReportResult:
    """What :func:`write_report` wrote.

    Attributes
    ----------
    files : list of Path
        PNG figures, ``summary.json`` and ``summary.md``, in writing order.
    summary : dict
        Content of ``summary.json``.
    """

    files: list[Path]
    summary: dict


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


def _marks(run: Run) -> list[tuple[str, float]]:
    speed = run.input_speed()
    return [(h.label, h.order * speed / _TWO_PI) for h in Q.mesh_harmonics(run)]


def _force_spectrum(run: Run, bearing: str):
    g = run.group(T.bearing_force(bearing))
    cols = [g.channels.index(c) for c in _FORCES]
    return Q.fluctuation_spectrum(g.values[:, cols], g.sample_rate), g.sample_rate


class _Figures(dict):
    """Figures by file stem, in creation order."""

    def figure(self, fig, name: str) -> None:
        self[_safe(name)] = fig


def _operating_point(run: Run, other: Run | None, w: _Figures, erp_frequency: float | None) -> dict:
    marks = _marks(run)
    erp_spec = None
    for b in run.items(T.BEARING_FORCE):
        spec, fs = _force_spectrum(run, b)
        f_max = Q.useful_fmax(run, fs)
        w.figure(F.bearing_spectra_figure({run.label: spec}, _FORCES, b, marks, f_max), f"bearing_{b}_spectrum")
        if other is not None and b in other.items(T.BEARING_FORCE):
            spec_o, _ = _force_spectrum(other, b)
            w.figure(
                F.bearing_spectra_figure(
                    {run.label: spec, other.label: spec_o}, _FORCES, b, marks, f_max, title_suffix=", comparison"
                ),
                f"compare_bearing_{b}_spectrum",
            )
    for p in run.items(T.HOUSING_POINT_VELOCITY):
        g = run.group(T.housing_point_velocity(p))
        fs = g.sample_rate
        w.figure(
            F.point_velocity_figure(Q.fluctuation_spectrum(g.values, fs), g.channels, p, marks, Q.useful_fmax(run, fs)),
            f"point_{p}_velocity_spectrum",
        )
    t_fs = run.surface_velocity_inputs()
    if t_fs is not None:
        t = t_fs[0]
        fs = (t.size - 1) / (t[-1] - t[0])
        f_max = Q.useful_fmax(run, fs)
        ss = Q.surface_spectrum(run, fs / 2)
        erp_spec = Q.erp_spectrum(ss)
        spectra = {run.label: erp_spec}
        if other is not None and other.surface_velocity_inputs() is not None:
            spectra[other.label] = Q.erp_spectrum(Q.surface_spectrum(other, fs / 2))
        w.figure(F.erp_spectrum_figure(spectra, marks, f_max), "erp_spectrum")
        rpm = run.input_speed() * 60 / _TWO_PI
        pictures = []
        if marks:
            pictures.append(("all mesh harmonics", [f for _, f in marks], "erp_surface_mesh_harmonics"))
            pictures += [(lab, [f], f"erp_surface_{lab}") for lab, f in marks if lab.endswith(" 1x")]
        if erp_frequency is not None:
            if not 0 < erp_frequency < ss.frequency[-1]:
                raise ValueError(f"erp_frequency must be in (0, {ss.frequency[-1]:.6g}) Hz, got {erp_frequency}")
            pictures.append((f"{erp_frequency:g} Hz", [erp_frequency], f"erp_surface_{erp_frequency:g}Hz"))
        for what, freqs, name in pictures:
            dens = Q.erp_density_of_tones(ss, freqs)
            if dens.max() <= 0:
                continue
            total = float(dens @ run.surface.areas)
            w.figure(
                F.surface_erp_figure(
                    run.surface.nodes,
                    run.surface.faces,
                    dens,
                    f"ERP density, {what}, {rpm:.0f} rpm: {power_level(total):.1f} dB re 1 pW",
                ),
                name,
            )
    return build_summary(run, erp_spec)


def _runup(run: Run, other: Run | None, w: _Figures) -> dict:
    harm = Q.mesh_harmonics(run)
    cuts, labels = {}, {}
    g0 = run.group(run.input_topic)
    w_in = g0.channel("speed")
    rpm_range = (float(w_in.min()) * 60 / _TWO_PI, float(w_in.max()) * 60 / _TWO_PI)
    f_max = Q.useful_fmax(run, g0.sample_rate)
    order_marks = [(h.label, h.order) for h in harm]
    for b in run.items(T.BEARING_FORCE):
        topic = T.bearing_force(b)
        wf = {c: Q.force_waterfall(run, topic, c) for c in _FORCES}
        w.figure(F.waterfall_figure(wf, f"Bearing {b} force", order_marks, f_max), f"waterfall_bearing_{b}")
        tracked = Q.tracked_orders(run, b)
        labels[b] = tuple(tracked)
        cuts[b] = Q.force_order_cuts(run, topic, _FORCES, tracked)
        w.figure(F.order_cuts_figure({run.label: cuts[b]}, labels[b], f"Bearing {b} force"), f"order_cuts_bearing_{b}")
        if other is not None and other.is_runup and b in other.items(T.BEARING_FORCE):
            mesh_only = {h.label: h.order for h in harm if h.multiple == 1}
            both = {
                lab: Q.force_order_cuts(r, topic, _FORCES, mesh_only)
                for lab, r in ((run.label, run), (other.label, other))
            }
            w.figure(
                F.order_cuts_figure(both, tuple(mesh_only), f"Bearing {b} force, comparison"),
                f"compare_order_cuts_bearing_{b}",
            )
    nf = run.kinematics.natural_frequencies_hz
    w.figure(F.campbell_figure(rpm_range, order_marks, nf, f_max), "campbell")
    erp_cuts = Q.erp_order_cuts(run, harm)
    if erp_cuts is not None:
        all_cuts = {run.label: erp_cuts}
        if other is not None and other.is_runup:
            oc = Q.erp_order_cuts(other, Q.mesh_harmonics(other))
            if oc is not None:
                all_cuts[other.label] = oc
        w.figure(F.erp_order_cuts_figure(all_cuts), "erp_order_cuts")
        # Surface picture at the "resonant state": the block of largest summed mesh ERP
        k = int(np.argmax(erp_cuts.erp.sum(axis=1)))
        dens, speed = Q.erp_density_at_speed(run, [h.order for h in harm], erp_cuts.speed[k])
        if dens.max() > 0:
            total = float(dens @ run.surface.areas)
            w.figure(
                F.surface_erp_figure(
                    run.surface.nodes,
                    run.surface.faces,
                    dens,
                    f"ERP density, all mesh harmonics, {speed * 60 / _TWO_PI:.0f} rpm "
                    f"(maximum of the run-up): {power_level(total):.1f} dB re 1 pW",
                ),
                "erp_surface_mesh_harmonics",
            )
    return build_summary(run, None, cuts, labels, erp_cuts)


def build_report(
    run: Run, other: Run | None = None, erp_frequency: float | None = None
) -> tuple[dict[str, object], dict]:
    """Figures and summary of a run without writing anything.

    Parameters
    ----------
    run, other : Run
        The run and an optional run to compare with.
    erp_frequency : float, optional
        See :func:`write_report`.

    Returns
    -------
    figures : dict of str to matplotlib.figure.Figure
        By file stem (e.g. ``"bearing_B1_spectrum"``).
    summary : dict
    """
    if run.kinematics is None:
        raise ValueError(
            f"{run.path.name} has no 'gearbox' metadata record; the report needs the kinematics (docs/recording.md)"
        )
    for r in (run, other):
        if r is not None:
            r.read()  # the report uses every topic: one pass over the file instead of one per topic
    figs = _Figures()
    summary = _runup(run, other, figs) if run.is_runup else _operating_point(run, other, figs, erp_frequency)
    if other is not None:
        summary["compare_with"] = build_summary(other) if other.kinematics is not None else {"file": other.path.name}
    return dict(figs), summary


def write_report(
    mcap_path: str | os.PathLike,
    output_dir: str | os.PathLike,
    compare_with: str | os.PathLike | None = None,
    erp_frequency: float | None = None,
    *,
    start: float | None = None,
) -> ReportResult:
    """Write the NVH report of one recorded run.

    Parameters
    ----------
    mcap_path : path-like
        Recording (``docs/recording.md`` layout). Operating point or run-up is taken from
        metadata ``run.operating_point.kind``.
    output_dir : path-like
        Directory for the PNGs, ``summary.json`` and ``summary.md`` (created if missing).
    compare_with : path-like, optional
        A second recording (e.g. the rigid-housing run) overlaid in the comparison figures
        (``compare_*.png``, ERP curves) and summarised under ``summary["compare_with"]``.
    erp_frequency : float, optional
        Operating points: also draw the surface ERP density of the tone at this frequency
        [Hz] (in (0, Nyquist)). Ignored for run-ups, whose surface picture is taken at the
        speed of maximum mesh-harmonic ERP.
    start : float, optional
        Analyse both runs from this time [s] on (skip a start-up transient).

    Returns
    -------
    ReportResult
        A recording that is not a completed run (killed, interrupted, failed, recovered:
        :func:`mbs_gearbox.record.partial_note`) gets that note at the top of ``summary.md``, under
        ``warning`` in ``summary.json`` and in front of every figure title.
    """
    out = Path(output_dir)
    run = Run(mcap_path, start=start)
    other = None
    if compare_with is not None:
        other = Run(compare_with, start=start)
        if other.label == run.label:
            other = Run(compare_with, label=f"{other.label} (compare)", start=start)
    figs, summary = build_report(run, other, erp_frequency)
    note = partial_note(mcap_path)
    if note:  # an interrupted, failed, killed or recovered run: say so wherever the report is looked at
        summary["warning"] = note
        for fig in figs.values():
            _mark_partial(fig, note)
    out.mkdir(parents=True, exist_ok=True)  # only now: a run that cannot be reported leaves no empty folder
    files = [F.save(fig, out / f"{name}.png") for name, fig in figs.items()]
    summary["files"] = [p.name for p in files] + ["summary.json", "summary.md"]
    js, md = out / "summary.json", out / "summary.md"
    js.write_text(json.dumps(summary, indent=2, allow_nan=False, default=str))
    md.write_text((f"> **Warning: {note}.**\n\n" if note else "") + summary_markdown(summary))
    return ReportResult(files + [js, md], summary)


def _mark_partial(fig, note: str) -> None:
    """Put ``note`` in front of the figure's title (its suptitle, else its first axes' title)."""
    if fig.get_suptitle():
        fig.suptitle(f"[{note}]\n{fig.get_suptitle()}")
    elif fig.axes:
        ax = fig.axes[0]
        ax.set_title(f"[{note}]\n{ax.get_title()}")
