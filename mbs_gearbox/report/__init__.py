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
import sys
import types
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..analysis import power_level
from ..record import Run, partial_note
from ..record import topics as T
from . import figures as F
from . import quantities as Q
from .summary import build_summary, summary_markdown

__all__ = ["write_report", "build_report", "default_output", "ReportResult"]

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

    def describe(self) -> str:
        """The warnings of the report, then the files it wrote, one a line.

        Examples
        --------
        >>> print(ReportResult([Path("r/summary.md")], {"warnings": ["run not settled"]}).describe())
        warning: run not settled
        r/summary.md
        """
        return "\n".join([f"warning: {w}" for w in self.summary.get("warnings", [])] + [str(f) for f in self.files])


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


def _marks(run: Run, f_max: float) -> list[tuple[str, float]]:
    return Q.harmonic_marks(run, run.input_speed(), f_max)


def _force_spectrum(run: Run, bearing: str):
    g = run.group(T.bearing_force(bearing))
    cols = [g.channels.index(c) for c in _FORCES]
    return Q.fluctuation_spectrum(g.values[:, cols], g.sample_rate), g.sample_rate


class _Figures(dict):
    """Figures by file stem, in creation order; every figure of a run that is not shown steady carries
    that warning. With ``html`` the interactive views are collected beside them (:mod:`.html`)."""

    def __init__(self, warning: str = "", db: bool = True, html: bool = False) -> None:
        super().__init__()
        self.warning = warning
        self.db = db
        self.views: list | None = [] if html else None

    def figure(self, fig, name: str) -> None:
        if self.warning:
            F.warn(fig, self.warning)
        self[_safe(name)] = fig

    def view(self, make, *args, **kwargs) -> None:
        """Add an interactive view ``make(*args, **kwargs)`` (only when the HTML page is asked for)."""
        if self.views is not None:
            self.views.append(make(*args, **kwargs))


def _settle_warning(run: Run) -> str:
    settle = run.solver.get("settle")
    if isinstance(settle, dict) and settle.get("settled") is False:
        res = settle.get("residual")
        return (
            "the run was not shown steady (non-periodic residual "
            + (f"{100 * res:.2g} %" if isinstance(res, (int, float)) else "?")
            + f" of the fluctuation RMS > tolerance {100 * settle.get('tolerance', float('nan')):.2g} %)"
        )
    return ""


def _mesh_tables(run: Run, w: _Figures, H) -> None:
    """Each mesh's static transmission error and stiffness at its static force, with the run's DTE over the
    mesh cycle."""
    for p, d in run.mesh_ste.items():
        curve = {f"static force {d['static_force_N']:.0f} N": (d["position"], d["ste_m"], d["stiffness_N_per_m"])}
        dte = None
        if run.has(T.mesh_dte(p)):
            g = run.group(T.mesh_dte(p))
            dte = (g.channel("position"), g.channel("dte"))
        title = f"Gear pair {p}: static transmission error and mesh stiffness over one mesh cycle"
        w.figure(F.ste_figure(curve, title, dte), f"mesh_{p}_ste")
        w.view(H.ste_view, curve, title, dte)


def _face_loads(run: Run, w: _Figures) -> None:
    """The load distribution over the face and the mesh cycle of every sliced mesh."""
    meshes = run.kinematics.meshes if run.kinematics is not None else {}
    for p in run.items(T.MESH_SLICE_LOAD):
        info = meshes.get(p)
        if info is None or len(info.slice_centres) < 2 or not run.has(T.mesh_dte(p)):
            continue
        lines, dte = run.group(T.mesh_slice_load(p)), run.group(T.mesh_dte(p))
        n = min(lines.time.size, dte.time.size)
        title = f"Gear pair {p}: load distribution across the face ({len(info.slice_centres)} slices)"
        face = run.solver.get("face_load")
        k_h_beta = face.get(p, {}).get("K_Hbeta") if isinstance(face, dict) else None
        if isinstance(k_h_beta, (int, float)):  # the run summary's: one definition of K_Hbeta
            title += f"; K_Hbeta of the mean distribution {k_h_beta:.3f}"
        if run.has(T.mesh_face_load(p)):
            k = run.group(T.mesh_face_load(p)).channel("peak_to_mean")
            title += f", instantaneous peak-to-mean up to {np.max(k):.3f}"
        fig = F.face_load_figure(np.array(info.slice_centres), dte.channel("position")[:n], lines.values[:n], title)
        w.figure(fig, f"mesh_{p}_face_load")


def _time_histories(run: Run, w: _Figures, H) -> None:
    """Mesh force and DTE of every pair, and the bearing forces, over time."""
    for p in run.items(T.MESH_DTE):
        g = run.group(T.mesh_dte(p))
        series = {f"{p} mesh force": (g.channel("force"), "N"), f"{p} DTE": (g.channel("dte") * 1e6, "µm")}
        w.figure(
            F.time_history_figure(g.time, series, f"Gear pair {p}: mesh force and DTE over time"), f"mesh_{p}_time"
        )
        w.view(H.time_history_view, g.time, series, f"Gear pair {p}: mesh force and DTE")
    bearings = run.items(T.BEARING_FORCE)
    if bearings:
        series = {}
        t = None
        for b in bearings:
            g = run.group(T.bearing_force(b))
            t = g.time if t is None else t
            if g.time.size != t.size:
                continue
            for c in _FORCES:
                series[f"{b} {c}"] = (g.channel(c), "N")
        w.figure(F.time_history_figure(t, series, "Bearing forces on the housing over time"), "bearing_forces_time")
        w.view(H.time_history_view, t, series, "Bearing forces on the housing")


def _campbell(run: Run, w: _Figures, H, rpm_range, f_max: float, speed_rpm: float | None) -> None:
    """Campbell diagram over ``rpm_range`` up to ``f_max``: the mesh harmonics that reach ``f_max`` inside
    the range (an operating point: those at or below ``f_max`` at its speed) and the recorded modes."""
    harm = Q.mesh_harmonics(run, tuple(range(1, 13)))
    top = rpm_range[0] if speed_rpm is None else speed_rpm
    orders = [(h.label, h.order) for h in harm if h.order * top / 60.0 <= f_max]
    nf = run.kinematics.natural_frequencies_hz
    w.figure(F.campbell_figure(rpm_range, orders, nf, f_max, run.modes, speed_rpm), "campbell")
    w.view(H.campbell_view, rpm_range, orders, nf, f_max, run.modes, speed_rpm)


def _operating_point(run: Run, other: Run | None, w: _Figures, erp_frequency: float | None) -> dict:
    H = _html_module(w)
    erp_spec = None
    db = w.db
    for b in run.items(T.BEARING_FORCE):
        spec, fs = _force_spectrum(run, b)
        f_max = Q.useful_fmax(run, fs)
        marks = _marks(run, f_max)
        w.figure(F.bearing_spectra_figure({run.label: spec}, _FORCES, b, marks, f_max, db=db), f"bearing_{b}_spectrum")
        w.view(H.spectra_view, {run.label: spec}, _FORCES, f"Bearing {b}: force on the housing", marks, f_max, "N", db)
        if other is not None and b in other.items(T.BEARING_FORCE):
            spec_o, _ = _force_spectrum(other, b)
            both = {run.label: spec, other.label: spec_o}
            w.figure(
                F.bearing_spectra_figure(both, _FORCES, b, marks, f_max, title_suffix=", comparison", db=db),
                f"compare_bearing_{b}_spectrum",
            )
            w.view(H.spectra_view, both, _FORCES, f"Bearing {b}: comparison", marks, f_max, "N", db)
    for p in run.items(T.HOUSING_POINT_VELOCITY):
        g = run.group(T.housing_point_velocity(p))
        fs = g.sample_rate
        f_max = Q.useful_fmax(run, fs)
        spec = Q.fluctuation_spectrum(g.values, fs)
        marks = _marks(run, f_max)
        w.figure(F.point_velocity_figure(spec, g.channels, p, marks, f_max, db=db), f"point_{p}_velocity_spectrum")
        w.view(H.point_view, spec, g.channels, p, marks, f_max, db)
    t_fs = run.surface_velocity_inputs()
    rpm = run.input_speed() * 60 / _TWO_PI
    if t_fs is not None:
        t = t_fs[0]
        fs = (t.size - 1) / (t[-1] - t[0])
        f_max = Q.useful_fmax(run, fs)
        marks = _marks(run, f_max)
        ss = Q.surface_spectrum(run, fs / 2)
        erp_spec = Q.erp_spectrum(ss)
        spectra = {run.label: erp_spec}
        if other is not None and other.surface_velocity_inputs() is not None:
            spectra[other.label] = Q.erp_spectrum(Q.surface_spectrum(other, fs / 2))
        w.figure(F.erp_spectrum_figure(spectra, marks, f_max), "erp_spectrum")
        w.view(H.erp_spectrum_view, spectra, marks, f_max)
        pictures = []
        ones = [(lab, f) for lab, f in marks if lab.endswith(" 1x")]
        if marks:
            pictures.append(("all mesh harmonics", [f for _, f in marks], "erp_surface_mesh_harmonics"))
            pictures += [(lab, [f], f"erp_surface_{lab}") for lab, f in ones]
        if erp_frequency is not None:
            if not 0 < erp_frequency < ss.frequency[-1]:
                raise ValueError(f"erp_frequency must be in (0, {ss.frequency[-1]:.6g}) Hz, got {erp_frequency}")
            pictures.append((f"{erp_frequency:g} Hz", [erp_frequency], f"erp_surface_{erp_frequency:g}Hz"))
        for what, freqs, name in pictures:
            dens = Q.erp_density_of_tones(ss, freqs)
            if dens.max() <= 0:
                continue
            total = float(dens @ run.surface.areas)
            title = f"ERP density, {what}, {rpm:.0f} rpm: {power_level(total):.1f} dB re 1 pW"
            w.figure(F.surface_erp_figure(run.surface.nodes, run.surface.faces, dens, title), name)
            w.view(H.surface_view, run.surface.nodes, run.surface.faces, dens, title)
    _time_histories(run, w, H)
    _mesh_tables(run, w, H)
    _face_loads(run, w)
    if run.modes is not None:
        fs = run.group(run.input_topic).sample_rate
        f_top = min(Q.resolved_fmax(run), fs / 2)
        _campbell(run, w, H, (0.5 * rpm, 1.5 * rpm), f_top, rpm)
    return build_summary(run, erp_spec)


def _runup(run: Run, other: Run | None, w: _Figures) -> dict:
    H = _html_module(w)
    db = w.db
    harm = Q.mesh_harmonics(run)
    cuts, labels, warnings = {}, {}, []
    g0 = run.group(run.input_topic)
    w_in = g0.channel("speed")
    rpm_range = (float(w_in.min()) * 60 / _TWO_PI, float(w_in.max()) * 60 / _TWO_PI)
    f_max = Q.useful_fmax(run, g0.sample_rate)
    order_marks = [(h.label, h.order) for h in Q.mesh_harmonics(run, tuple(range(1, 13)))]
    for b in run.items(T.BEARING_FORCE):
        topic = T.bearing_force(b)
        g = run.group(topic)
        blocks = Q.runup_blocks(run, g.time)
        warnings += [x for x in blocks.warnings if x not in warnings]
        wf = {c: Q.force_waterfall(run, topic, c, f_max) for c in _FORCES}
        if len(blocks):
            w.figure(F.waterfall_figure(wf, f"Bearing {b} force", order_marks, f_max, db=db), f"waterfall_bearing_{b}")
            w.view(H.waterfall_view, wf, f"Bearing {b} force", order_marks, f_max, "N", db)
        tracked = Q.tracked_orders(run, b)
        per = Q.force_order_cuts(run, topic, _FORCES, tracked, f_max)
        # an order is kept where it rises above the noise floor in some direction
        keep = np.zeros(len(tracked), bool)
        for cc in per.values():
            keep |= cc.shown()
        names = [k for k, ok in zip(tracked, keep) if ok or not k.startswith(f"{b} ")]
        idx = [list(tracked).index(k) for k in names]
        labels[b] = tuple(names)
        cuts[b] = {c: _select(cc.cuts, idx) for c, cc in per.items()}
        resolution = _resolution(blocks)
        fig = F.order_cuts_figure({run.label: cuts[b]}, labels[b], f"Bearing {b} force", db=db, resolution=resolution)
        for x in blocks.warnings:
            F.warn(fig, x)
        w.figure(fig, f"order_cuts_bearing_{b}")
        w.view(H.order_cuts_view, {run.label: cuts[b]}, labels[b], f"Bearing {b} force: order cuts", "N", db)
        if other is not None and other.is_runup and b in other.items(T.BEARING_FORCE):
            mesh_only = {h.label: h.order for h in harm if h.multiple == 1}
            both = {
                lab: {c: cc.cuts for c, cc in Q.force_order_cuts(r, topic, _FORCES, mesh_only, f_max).items()}
                for lab, r in ((run.label, run), (other.label, other))
            }
            w.figure(
                F.order_cuts_figure(both, tuple(mesh_only), f"Bearing {b} force, comparison", db=db),
                f"compare_order_cuts_bearing_{b}",
            )
            w.view(H.order_cuts_view, both, tuple(mesh_only), f"Bearing {b} force: comparison", "N", db)
    _campbell(run, w, H, rpm_range, min(f_max, Q.resolved_fmax(run)), None)
    erp_cuts = Q.erp_order_cuts(run, harm)
    if erp_cuts is not None and erp_cuts.speed.size:
        all_cuts = {run.label: erp_cuts}
        if other is not None and other.is_runup:
            oc = Q.erp_order_cuts(other, Q.mesh_harmonics(other))
            if oc is not None and oc.speed.size:
                all_cuts[other.label] = oc
        w.figure(F.erp_order_cuts_figure(all_cuts), "erp_order_cuts")
        w.view(H.erp_order_cuts_view, all_cuts)
        # Surface picture at the "resonant state": the block of largest summed mesh ERP
        k = int(np.nanargmax(np.nansum(erp_cuts.erp, axis=1)))
        dens, speed = Q.erp_density_at_speed(run, [h.order for h in harm], erp_cuts.speed[k])
        if dens.max() > 0:
            total = float(dens @ run.surface.areas)
            title = (
                f"ERP density, all mesh harmonics, {speed * 60 / _TWO_PI:.0f} rpm "
                f"(maximum of the run-up): {power_level(total):.1f} dB re 1 pW"
            )
            w.figure(
                F.surface_erp_figure(run.surface.nodes, run.surface.faces, dens, title), "erp_surface_mesh_harmonics"
            )
            w.view(H.surface_view, run.surface.nodes, run.surface.faces, dens, title)
    _time_histories(run, w, H)
    _mesh_tables(run, w, H)
    _face_loads(run, w)
    s = build_summary(run, None, cuts, labels, erp_cuts)
    s["order_cut_resolution"] = _resolution(Q.runup_blocks(run, g0.time)) if len(g0.time) >= 8 else ""
    s["warnings"] = s.get("warnings", []) + warnings
    return s


def _resolution(blocks) -> str:
    if not len(blocks):
        return "no block fits the record"
    return (
        f"blocks every {blocks.rpm_step:.3g} rpm, order resolution {blocks.resolution.min():.3g}-"
        f"{blocks.resolution.max():.3g}, speed change per block <= {100 * blocks.speed_change.max():.2g} %"
    )


def _select(cuts, idx: list[int]):
    from dataclasses import replace

    return replace(cuts, orders=cuts.orders[idx], amplitude=cuts.amplitude[:, idx])


def _html_module(w: _Figures):
    if w.views is None:
        return _NO_VIEWS
    from . import html

    return html


class _NoViews:
    """Stands in for :mod:`.html` when no page is asked for: its view makers are never called."""

    def __getattr__(self, name: str):
        return None


_NO_VIEWS = _NoViews()


def build_report(
    run: Run,
    other: Run | None = None,
    erp_frequency: float | None = None,
    *,
    db: bool = True,
    html: bool = False,
) -> tuple[dict[str, object], dict]:
    """Figures and summary of a run without writing anything.

    Parameters
    ----------
    run, other : Run
        The run and an optional run to compare with.
    erp_frequency : float, optional
        See :func:`write_report`.
    db : bool
        Amplitudes as levels in dB (re 1 N, 1e-9 m/s, 1e-6 m/s²), else linear.
    html : bool
        Also build the interactive views; they are returned under ``summary["_views"]`` (not JSON).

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
    figs = _Figures(_settle_warning(run), db, html)
    summary = _runup(run, other, figs) if run.is_runup else _operating_point(run, other, figs, erp_frequency)
    if other is not None:
        summary["compare_with"] = build_summary(other) if other.kinematics is not None else {"file": other.path.name}
    if html:
        summary["_views"] = figs.views
    return dict(figs), summary


def write_report(
    mcap_path: str | os.PathLike,
    output_dir: str | os.PathLike | None = None,
    compare_with: str | os.PathLike | None = None,
    erp_frequency: float | None = None,
    *,
    start: float | None = None,
    db: bool = True,
    html: bool = False,
    foxglove: bool = False,
) -> ReportResult:
    """Write the NVH report of one recorded run.

    Parameters
    ----------
    mcap_path : path-like
        Recording (``docs/recording.md`` layout). Operating point or run-up is taken from
        metadata ``run.operating_point.kind``.
    output_dir : path-like, optional
        Directory for the PNGs, ``summary.json`` and ``summary.md`` (created if missing); default
        ``<mcap stem>_report`` beside the recording.
    compare_with : path-like, optional
        A second recording (e.g. the rigid-housing run) overlaid in the comparison figures
        (``compare_*.png``, ERP curves) and summarised under ``summary["compare_with"]``.
    erp_frequency : float, optional
        Operating points: also draw the surface ERP density of the tone at this frequency
        [Hz] (in (0, Nyquist)). Ignored for run-ups, whose surface picture is taken at the
        speed of maximum mesh-harmonic ERP.
    start : float, optional
        Analyse both runs from this time [s] on (skip a start-up transient).
    db : bool
        Amplitude levels in dB (re 1 N, 1e-9 m/s, 1e-6 m/s²); ``False`` for linear amplitudes.
    html : bool
        Also write ``report.html``: one self-contained interactive page (:mod:`.html`).
    foxglove : bool
        Also write ``scene.mcap`` (a flexible housing only): the housing as a Foxglove 3-D scene and the
        signals to plot beside it, for ``docs/foxglove-layout.json`` (:mod:`mbs_gearbox.record.foxglove`).

    Returns
    -------
    ReportResult
        A recording that is not a completed run (killed, interrupted, failed, recovered:
        :func:`mbs_gearbox.record.partial_note`) gets that note at the top of ``summary.md``, under
        ``warning`` in ``summary.json`` and in front of every figure title.
    """
    out = Path(output_dir) if output_dir is not None else default_output(mcap_path)
    run = Run(mcap_path, start=start)
    other = None
    if compare_with is not None:
        other = Run(compare_with, start=start)
        if other.label == run.label:
            other = Run(compare_with, label=f"{other.label} (compare)", start=start)
    figs, summary = build_report(run, other, erp_frequency, db=db, html=html)
    views = summary.pop("_views", None)
    note = partial_note(mcap_path)
    if note:  # an interrupted, failed, killed or recovered run: say so wherever the report is looked at
        summary["warning"] = note
        for fig in figs.values():
            _mark_partial(fig, note)
    out.mkdir(parents=True, exist_ok=True)  # only now: a run that cannot be reported leaves no empty folder
    files = [F.save(fig, out / f"{name}.png") for name, fig in figs.items()]
    extra = (["report.html"] if html else []) + (["scene.mcap"] if foxglove else [])
    summary["files"] = [p.name for p in files] + ["summary.json", "summary.md"] + extra
    js, md = out / "summary.json", out / "summary.md"
    js.write_text(json.dumps(summary, indent=2, allow_nan=False, default=str))
    md.write_text((f"> **Warning: {note}.**\n\n" if note else "") + summary_markdown(summary))
    written = files + [js, md]
    if html:
        from .html import write_page

        written.append(write_page(out / "report.html", views, summary))
    if foxglove:
        if run.surface is None:
            raise ValueError(f"{run.path.name} has no flexible housing: no Foxglove scene to write")
        from ..record.foxglove import write_scene

        written.append(write_scene(run, out / "scene.mcap"))
    return ReportResult(written, summary)


def _mark_partial(fig, note: str) -> None:
    """Put ``note`` in front of the figure's title (its suptitle, else its first axes' title)."""
    if fig.get_suptitle():
        fig.suptitle(f"[{note}]\n{fig.get_suptitle()}")
    elif fig.axes:
        ax = fig.axes[0]
        ax.set_title(f"[{note}]\n{ax.get_title()}")


def default_output(mcap_path: str | os.PathLike) -> Path:
    """The report folder when none is given: ``<stem>_report`` beside the recording."""
    p = Path(mcap_path)
    return p.with_name(f"{p.stem}_report")


def report(
    path: str | os.PathLike,
    output_dir: str | os.PathLike | None = None,
    *,
    compare_with: str | os.PathLike | None = None,
    html: bool = False,
    foxglove: bool = False,
    db: bool = True,
    start: float | None = None,
) -> ReportResult:
    """The NVH report of a recording (``mbs-gearbox report``), :func:`mbs_gearbox.report`: PNG figures,
    ``summary.json``/``.md`` and, with ``html``, ``report.html``, with ``foxglove`` the 3-D scene
    ``scene.mcap``; into ``output_dir`` (default ``<stem>_report`` beside the recording)."""
    return write_report(path, output_dir, compare_with, start=start, db=db, html=html, foxglove=foxglove)


class _CallableModule(types.ModuleType):
    """This package is bound to the name ``mbs_gearbox.report`` once imported, where the API function of that
    name was: calling the package is calling :func:`report`, so ``mbs_gearbox.report(...)`` works either way."""

    def __call__(self, *args, **kwargs) -> ReportResult:
        return report(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
