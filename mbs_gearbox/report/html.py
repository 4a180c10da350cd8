"""The interactive report: one self-contained HTML page with plotly (its JavaScript inlined, so the page
opens offline).

Each ``*_view`` function turns the arrays of one report figure into a :class:`View` (a plotly figure):
zoomable spectra, waterfalls whose cursor reads rpm, frequency and level, order cuts whose legend selects
the orders shown (click to hide, double-click to show one alone), the Campbell diagram with the recorded
modes, the ERP density on the housing as a 3-D mesh coloured by level, and the time histories.
:func:`write_page` writes them with the summary tables. Levels follow :mod:`.figures` (dB re 1 N,
1e-9 m/s, 1e-6 m/s², 1 pW).

Examples
--------
>>> import numpy as np
>>> from mbs_gearbox.analysis import amplitude_spectrum
>>> spec = amplitude_spectrum(np.cos(np.arange(1000) * 0.5)[:, None], 1000.0)
>>> v = spectra_view({"run": spec}, ("Fx",), "Bearing B1", [], 400.0, "N", True)
>>> v.title, len(v.figure.data)
('Bearing B1', 1)
"""

from __future__ import annotations

import html as _html
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import plotly.graph_objects as go
from plotly.offline import get_plotlyjs
from plotly.subplots import make_subplots

from ..analysis import Spectrum, Waterfall, power_level
from ..analysis.orders import OrderCuts
from ..record import RecordedModes
from .figures import DB_RANGE, envelope, level, level_label
from .quantities import ErpOrderCuts, ErpSpectrum
from .summary import operating_point_text

_TYPE_COLOUR = {
    "torsional": "#d62728",
    "lateral": "#1f77b4",
    "axial": "#2ca02c",
    "housing panel": "#ff7f0e",
    "housing rigid": "#8c564b",
    "shaft elastic": "#9467bd",
}
_LAYOUT = dict(template="plotly_white", margin=dict(l=70, r=30, t=60, b=50), hovermode="closest")


@dataclass(frozen=True)
class View:
    """One interactive figure of the page."""

    title: str
    figure: go.Figure


def _y(a: np.ndarray, unit: str, db: bool) -> np.ndarray:
    return level(a, unit) if db else np.abs(a)


def _yaxis(fig: go.Figure, what: str, unit: str, db: bool, row: int | None = None) -> None:
    kw = {} if row is None else {"row": row, "col": 1}
    fig.update_yaxes(title_text=level_label(what, unit, db), type="linear" if db else "log", **kw)


def _marks(fig: go.Figure, marks: list[tuple[str, float]], f_max: float) -> None:
    for label, f in marks:
        if 0 < f <= f_max:
            fig.add_vline(
                x=f,
                line=dict(color="grey", dash="dash", width=1),
                annotation_text=label,
                annotation_textangle=-90,
                annotation_font_size=9,
            )


def _db_range(fig: go.Figure, arrays: list[np.ndarray], unit: str, db: bool, row: int | None = None) -> None:
    if not db:
        return
    vals = [level(a, unit) for a in arrays if a.size]
    tops = [float(np.nanmax(v[np.isfinite(v)])) for v in vals if np.isfinite(v).any()]
    if tops:
        kw = {} if row is None else {"row": row, "col": 1}
        fig.update_yaxes(range=[max(tops) - DB_RANGE, max(tops) + 8.0], **kw)


def spectra_view(
    spectra: dict[str, Spectrum],
    channels: tuple[str, ...],
    title: str,
    marks: list[tuple[str, float]],
    f_max: float,
    unit: str,
    db: bool,
) -> View:
    """Spectra of several channels (one panel each), one trace per run."""
    fig = make_subplots(rows=len(channels), cols=1, shared_xaxes=True, subplot_titles=channels, vertical_spacing=0.06)
    for j, ch in enumerate(channels):
        shown = []
        for label, spec in spectra.items():
            keep = spec.frequency <= f_max
            a = np.abs(spec.values[keep, j])
            fig.add_trace(
                go.Scatter(
                    x=spec.frequency[keep], y=_y(a, unit, db), name=f"{label} {ch}", mode="lines", line=dict(width=1)
                ),
                row=j + 1,
                col=1,
            )
            shown.append(a[1:])
        _yaxis(fig, ch, unit, db, j + 1)
        _db_range(fig, shown, unit, db, j + 1)
    _marks(fig, marks, f_max)
    fig.update_xaxes(title_text="frequency [Hz]", row=len(channels), col=1, range=[0, f_max])
    fig.update_layout(title=title + " (peak, Hann)", height=260 * len(channels) + 120, **_LAYOUT)
    return View(title, fig)


def point_view(
    spec: Spectrum, channels: tuple[str, ...], point: str, marks: list[tuple[str, float]], f_max: float, db: bool
) -> View:
    """Velocity and acceleration spectra of a housing point."""
    fig = make_subplots(rows=2, cols=1, shared_xaxes=True, subplot_titles=("velocity", "acceleration"))
    keep = spec.frequency <= f_max
    f = spec.frequency[keep]
    for row, (unit, gain) in enumerate((("m/s", np.ones_like(f)), ("m/s²", 2 * np.pi * f)), start=1):
        shown = []
        for j, ch in enumerate(channels):
            a = np.abs(spec.values[keep, j]) * gain
            name = ch if row == 1 else ch.replace("v", "a")
            fig.add_trace(
                go.Scatter(x=f, y=_y(a, unit, db), name=name, mode="lines", line=dict(width=1)), row=row, col=1
            )
            shown.append(a[1:])
        _yaxis(fig, "velocity" if row == 1 else "acceleration", unit, db, row)
        _db_range(fig, shown, unit, db, row)
    _marks(fig, marks, f_max)
    fig.update_xaxes(title_text="frequency [Hz]", row=2, col=1, range=[0, f_max])
    title = f"Housing point {point}: velocity and acceleration"
    fig.update_layout(title=title + " (peak, Hann)", height=700, **_LAYOUT)
    return View(title, fig)


def erp_spectrum_view(spectra: dict[str, ErpSpectrum], marks: list[tuple[str, float]], f_max: float) -> View:
    """ERP per line, dB re 1 pW."""
    fig = go.Figure()
    tops = []
    for label, es in spectra.items():
        keep = es.frequency <= f_max
        lw = power_level(np.maximum(es.erp[keep], 1e-300))
        fig.add_trace(
            go.Scatter(
                x=es.frequency[keep],
                y=lw,
                mode="lines",
                line=dict(width=1),
                name=f"{label}: total {float(power_level(es.total)):.1f} dB",
            )
        )
        tops.append(float(lw[1:].max()))
    _marks(fig, marks, f_max)
    fig.update_xaxes(title_text="frequency [Hz]", range=[0, f_max])
    fig.update_yaxes(title_text="ERP per line [dB re 1 pW]", range=[max(tops) - DB_RANGE, max(tops) + 8])
    title = "Equivalent radiated power (sigma = 1)"
    fig.update_layout(title=title, height=450, **_LAYOUT)
    return View(title, fig)


def surface_view(nodes: np.ndarray, faces: np.ndarray, density: np.ndarray, title: str) -> View:
    """The housing surface as a 3-D mesh coloured by the ERP density level [dB re 1 pW/m²] of each face."""
    top = float(density.max())
    lv = 10.0 * np.log10(np.maximum(density, top * 1e-4) / 1e-12)
    fig = go.Figure(
        go.Mesh3d(
            x=nodes[:, 0],
            y=nodes[:, 1],
            z=nodes[:, 2],
            i=faces[:, 0],
            j=faces[:, 1],
            k=faces[:, 2],
            intensity=lv,
            intensitymode="cell",
            colorscale="Inferno",
            colorbar=dict(title="ERP density<br>[dB re 1 pW/m²]"),
            flatshading=True,
            hovertemplate="x %{x:.3f} m<br>y %{y:.3f} m<br>z %{z:.3f} m<extra></extra>",
        )
    )
    fig.update_layout(
        title=title,
        height=600,
        scene=dict(aspectmode="data", xaxis_title="x [m]", yaxis_title="y [m]", zaxis_title="z [m]"),
        **_LAYOUT,
    )
    return View(title, fig)


def time_history_view(t: np.ndarray, series: dict[str, tuple[np.ndarray, str]], title: str) -> View:
    """Time histories (min/max envelope of long records), one panel per series, shared time axis."""
    fig = make_subplots(rows=len(series), cols=1, shared_xaxes=True, vertical_spacing=0.02)
    for row, (label, (v, unit)) in enumerate(series.items(), start=1):
        x, y = envelope(t, np.asarray(v, float), 2000)
        fig.add_trace(go.Scatter(x=x, y=y, mode="lines", name=label, line=dict(width=1)), row=row, col=1)
        fig.update_yaxes(title_text=f"{label} [{unit}]", row=row, col=1, title_font_size=10)
    fig.update_xaxes(title_text="time [s]", row=len(series), col=1)
    fig.update_layout(title=title, height=170 * len(series) + 120, showlegend=False, **_LAYOUT)
    return View(title, fig)


def ste_view(
    curves: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]], title: str, dte: tuple[np.ndarray, np.ndarray] | None
) -> View:
    """Static transmission error (and the run's DTE) and mesh stiffness over one mesh cycle."""
    fig = make_subplots(
        rows=2, cols=1, shared_xaxes=True, subplot_titles=("transmission error about its mean", "mesh stiffness")
    )
    if dte is not None:
        pos, d = dte
        k = np.linspace(0, pos.size - 1, min(pos.size, 5000)).astype(int)
        fig.add_trace(
            go.Scattergl(
                x=pos[k],
                y=(d[k] - d.mean()) * 1e6,
                mode="markers",
                name="DTE of the run",
                marker=dict(size=2, color="grey"),
            ),
            row=1,
            col=1,
        )
    for label, (p, ste, stiff) in curves.items():
        fig.add_trace(
            go.Scatter(x=p, y=(ste - ste.mean()) * 1e6, mode="lines+markers", name=f"STE, {label}"), row=1, col=1
        )
        fig.add_trace(go.Scatter(x=p, y=stiff, mode="lines+markers", name=f"stiffness, {label}"), row=2, col=1)
    fig.update_yaxes(title_text="transmission error [µm]", row=1, col=1)
    fig.update_yaxes(title_text="stiffness [N/m]", row=2, col=1)
    fig.update_xaxes(title_text="mesh position [mesh cycles]", range=[0, 1], row=2, col=1)
    fig.update_layout(title=title, height=600, **_LAYOUT)
    return View(title, fig)


def campbell_view(
    rpm_range: tuple[float, float],
    orders: list[tuple[str, float]],
    natural_frequencies: tuple[float, ...],
    f_max: float,
    modes: RecordedModes | None,
    speed_rpm: float | None,
) -> View:
    """Campbell diagram: order lines and the recorded modes (hover: type, whirl, damping)."""
    fig = go.Figure()
    rpm = np.array([max(rpm_range[0], 1e-3), rpm_range[1]])
    for label, k in orders:
        fig.add_trace(go.Scatter(x=rpm, y=k * rpm / 60, mode="lines", name=label, line=dict(color="grey", width=1)))
    if modes is not None and modes.frequency_hz and any(modes.frequency_hz):
        fm = modes.frequency_matrix()
        s = np.asarray(modes.speeds_rpm)
        for i in range(fm.shape[0]):
            types = [t[i] for t in modes.types if i < len(t)]
            whirl = [w[i] for w in modes.whirl if i < len(w)]
            kind = max(set(types), key=types.count)
            x, y = (rpm, np.repeat(fm[i, 0], 2)) if s.size == 1 else (s, fm[i])
            text = [f"{kind} {w}".strip() for w in (whirl * 2 if s.size == 1 else whirl)]
            back = whirl.count("backward") > whirl.count("forward")
            fig.add_trace(
                go.Scatter(
                    x=x,
                    y=y,
                    mode="lines+markers",
                    name=f"mode {i + 1} ({kind})",
                    text=text,
                    line=dict(color=_TYPE_COLOUR.get(kind, "black"), dash="dash" if back else "solid", width=1.5),
                    hovertemplate="%{x:.0f} rpm<br>%{y:.1f} Hz<br>%{text}<extra>mode " + str(i + 1) + "</extra>",
                )
            )
    else:
        for f in natural_frequencies:
            fig.add_hline(y=f, line=dict(color="black", dash="dash", width=1))
    if speed_rpm is not None:
        fig.add_vline(x=speed_rpm, line=dict(color="black", dash="dot", width=1), annotation_text="operating speed")
    fig.update_xaxes(title_text="input speed [rpm]", range=list(rpm))
    fig.update_yaxes(title_text="frequency [Hz]", range=[0, f_max])
    title = "Campbell diagram: mesh orders and coupled modes"
    fig.update_layout(title=title, height=600, **_LAYOUT)
    return View(title, fig)


def waterfall_view(
    waterfalls: dict[str, Waterfall], name: str, orders: list[tuple[str, float]], f_max: float, unit: str, db: bool
) -> View:
    """Waterfalls as heat maps whose cursor reads rpm, frequency and level; order lines dashed."""
    fig = make_subplots(rows=1, cols=len(waterfalls), subplot_titles=tuple(waterfalls), horizontal_spacing=0.08)
    for c, (ch, wf) in enumerate(waterfalls.items(), start=1):
        keep = wf.axis <= f_max
        z = _y(np.maximum(wf.amplitude[:, keep], 1e-300), unit, True)
        top = float(z.max()) if z.size else 0.0
        fig.add_trace(
            go.Heatmap(
                x=wf.axis[keep],
                y=wf.rpm,
                z=z if db else np.abs(wf.amplitude[:, keep]),
                zmin=top - 60 if db else None,
                zmax=top if db else None,
                colorscale="Viridis",
                showscale=c == len(waterfalls),
                colorbar=dict(title=level_label("", unit, db).strip()),
                hovertemplate="%{y:.0f} rpm<br>%{x:.1f} Hz<br>%{z:.1f}<extra>" + ch + "</extra>",
            ),
            row=1,
            col=c,
        )
        rpm = np.array([wf.rpm.min(), wf.rpm.max()]) if wf.rpm.size else np.zeros(2)
        for label, k in orders:
            if k * rpm[0] / 60 <= f_max:
                fig.add_trace(
                    go.Scatter(
                        x=k * rpm / 60,
                        y=rpm,
                        mode="lines",
                        name=label,
                        showlegend=c == 1,
                        line=dict(color="white", dash="dash", width=1),
                        hoverinfo="name",
                    ),
                    row=1,
                    col=c,
                )
        fig.update_xaxes(title_text="frequency [Hz]", range=[0, f_max], row=1, col=c)
        fig.update_yaxes(title_text="input speed [rpm]", range=list(rpm), row=1, col=c)
    title = f"{name}: waterfall"
    fig.update_layout(
        title=title + (f" [dB re 1 {unit}]" if db else f" [{unit}]"),
        height=550,
        template="plotly_white",
        margin=dict(l=70, r=30, t=60, b=50),
        showlegend=False,
    )
    return View(title, fig)


def order_cuts_view(
    cuts: dict[str, dict[str, OrderCuts]], labels: tuple[str, ...], title: str, unit: str, db: bool
) -> View:
    """Order cuts with markers; a dropdown picks the direction, the legend the orders."""
    first = next(iter(cuts.values()))
    channels = tuple(first)
    fig = go.Figure()
    owner = []
    for ch in channels:
        for run_label, per in cuts.items():
            oc = per[ch]
            for i, lab in enumerate(labels):
                fig.add_trace(
                    go.Scatter(
                        x=oc.rpm,
                        y=_y(oc.amplitude[:, i], unit, db),
                        mode="lines+markers",
                        marker=dict(size=4),
                        name=lab if len(cuts) == 1 else f"{lab} ({run_label})",
                        visible=ch == channels[0],
                        hovertemplate="%{x:.0f} rpm<br>%{y:.2f}<extra>%{fullData.name}</extra>",
                    )
                )
                owner.append(ch)
    buttons = [
        dict(
            label=ch,
            method="update",
            args=[{"visible": [o == ch for o in owner]}, {"yaxis.title.text": level_label(ch, unit, db)}],
        )
        for ch in channels
    ]
    fig.update_layout(
        title=title,
        height=500,
        updatemenus=[dict(buttons=buttons, x=1.0, xanchor="right", y=1.12, yanchor="top")],
        **_LAYOUT,
    )
    fig.update_xaxes(title_text="input speed [rpm]")
    _yaxis(fig, channels[0], unit, db)
    return View(title, fig)


def erp_order_cuts_view(cuts: dict[str, ErpOrderCuts]) -> View:
    """ERP of the mesh harmonics and their sum vs rpm."""
    fig = go.Figure()
    for run_label, c in cuts.items():
        suffix = "" if len(cuts) == 1 else f" ({run_label})"
        total = power_level(np.maximum(np.nansum(c.erp, axis=1), 1e-300))
        fig.add_trace(
            go.Scatter(x=c.rpm, y=total, mode="lines+markers", name="sum" + suffix, line=dict(color="black", width=2))
        )
        for i, lab in enumerate(c.labels):
            with np.errstate(invalid="ignore"):
                y = power_level(np.maximum(c.erp[:, i], 1e-300))
            fig.add_trace(go.Scatter(x=c.rpm, y=y, mode="lines+markers", name=lab + suffix, marker=dict(size=4)))
    fig.update_xaxes(title_text="input speed [rpm]")
    fig.update_yaxes(title_text="ERP [dB re 1 pW]")
    title = "Equivalent radiated power of the mesh harmonics vs speed"
    fig.update_layout(title=title, height=480, **_LAYOUT)
    return View(title, fig)


def _cell(x: object) -> str:
    if isinstance(x, float):
        return f"{x:.4g}"
    return _html.escape("-" if x is None else str(x))


def _summary_tables(summary: dict) -> str:
    """The key numbers of ``summary.json`` as HTML tables (the same content as ``summary.md``)."""
    out = []
    run = summary["run"]
    items = [("operating point", operating_point_text(run.get("operating_point"))), ("status", run.get("status"))]
    items += [(k, run[k]) for k in ("steady_state", "file", "duration_s") if k in run]
    items += [("warning", w) for w in summary.get("warnings", [])]
    out.append("<table>" + "".join(f"<tr><th>{_cell(k)}</th><td>{_cell(v)}</td></tr>" for k, v in items) + "</table>")
    m = summary.get("modes") or {}
    if m.get("modes"):
        rows = "".join(
            f"<tr><td>{i + 1}</td><td>{_cell(d['frequency_Hz'])}</td><td>{_cell(d['type'])}</td>"
            f"<td>{_cell(d['whirl'] or '-')}</td><td>{_cell(d['damping_ratio'])}</td></tr>"
            for i, d in enumerate(m["modes"])
        )
        out.append(
            f"<h3>Coupled modes at {m['at_rpm']:.0f} rpm</h3><table><tr><th>mode</th><th>frequency [Hz]</th>"
            f"<th>type</th><th>whirl</th><th>damping ratio [-]</th></tr>{rows}</table>"
        )
    if summary.get("bearings"):
        rows = []
        for b, per in summary["bearings"].items():
            for ch, d in per.items():
                rows.append(
                    f"<tr><td>{_cell(b)}</td><td>{_cell(ch)}</td>"
                    + "".join(f"<td>{_cell(v)}</td>" for v in d.values())
                    + "</tr>"
                )
        head = next(iter(next(iter(summary["bearings"].values())).values()))
        out.append(
            "<h3>Bearing forces and moments</h3><table><tr><th>bearing</th><th>channel</th>"
            + "".join(f"<th>{_cell(k)}</th>" for k in head)
            + "</tr>"
            + "".join(rows)
            + "</table>"
        )
    if summary.get("order_cuts"):
        rows = "".join(
            f"<tr><td>{_cell(sig)}</td><td>{_cell(lab)}</td>"
            + "".join(f"<td>{_cell(v)}</td>" for v in d.values())
            + "</tr>"
            for sig, per in summary["order_cuts"].items()
            for lab, d in per.items()
        )
        out.append(
            "<h3>Order cut maxima</h3><table><tr><th>signal</th><th>order</th><th>max [N]</th><th>at [rpm]</th>"
            f"<th>points</th></tr>{rows}</table>"
        )
    return "\n".join(out)


_STYLE = """
body { font-family: sans-serif; margin: 1.5em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em 0; font-size: 0.85em; }
th, td { border: 1px solid #ccc; padding: 2px 6px; text-align: right; }
th { background: #f3f3f3; }
nav a { margin-right: 1em; }
.plot { margin-bottom: 2em; }
"""


def page(views: list[View], summary: dict) -> str:
    """The HTML text of the report page: navigation, summary tables, then every view."""
    run = summary["run"]
    title = f"NVH report: {run['label']}"
    nav = " ".join(f'<a href="#v{i}">{_html.escape(v.title)}</a>' for i, v in enumerate(views))
    body = []
    for i, v in enumerate(views):
        spec = v.figure.to_plotly_json()
        data = json.dumps({"data": spec["data"], "layout": spec["layout"]}, cls=_Encoder)
        body.append(
            f'<div class="plot" id="v{i}"></div>\n<script>(function(){{var s={data};'
            f'Plotly.newPlot("v{i}", s.data, s.layout, {{responsive: true}});}})();</script>'
        )
    return (
        f'<!DOCTYPE html>\n<html><head><meta charset="utf-8"><title>{_html.escape(title)}</title>'
        f"<style>{_STYLE}</style>\n<script>{get_plotlyjs()}</script></head>\n<body>\n<h1>{_html.escape(title)}</h1>\n"
        f"<nav>{nav}</nav>\n<h2>Summary</h2>\n{_summary_tables(summary)}\n<h2>Figures</h2>\n"
        + "\n".join(body)
        + "\n</body></html>\n"
    )


class _Encoder(json.JSONEncoder):
    """numpy arrays and numbers as JSON lists and numbers (NaN as null, which plotly draws as a gap)."""

    def default(self, o):
        if isinstance(o, np.ndarray):
            return [None if isinstance(x, float) and not np.isfinite(x) else x for x in o.tolist()]
        if isinstance(o, np.generic):
            return o.item()
        return super().default(o)

    def iterencode(self, o, _one_shot=False):
        return super().iterencode(_finite(o), _one_shot)


def _finite(o):
    if isinstance(o, float):
        return o if np.isfinite(o) else None
    if isinstance(o, dict):
        return {k: _finite(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_finite(v) for v in o]
    if isinstance(o, np.ndarray):
        return _finite(o.tolist())
    return o


def write_page(path: str | Path, views: list[View], summary: dict) -> Path:
    """Write the report page to ``path`` and return it."""
    path = Path(path)
    path.write_text(page(views, summary), encoding="utf-8")
    return path
