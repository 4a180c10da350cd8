"""Report figures as :class:`matplotlib.figure.Figure` objects (no pyplot state, Agg).

Every function returns the Figure so that callers (and tests) can inspect titles, labels
and legends; :func:`save` writes a PNG and releases it. Amplitudes are peak amplitudes of
the Hann-windowed fluctuation (see :mod:`.quantities`), in dB re :data:`REFERENCES` (forces
re 1 N, velocities re 1e-9 m/s, accelerations re 1e-6 m/s²) or, with ``db=False``, linear on a
logarithmic axis; powers are in dB re 1 pW.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure
from matplotlib.transforms import blended_transform_factory
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from ..analysis import Spectrum, Waterfall, campbell, power_level
from ..analysis.orders import OrderCuts
from ..record import RecordedModes
from .quantities import ErpOrderCuts, ErpSpectrum

DPI = 110
#: Dynamic range shown on logarithmic amplitude axes and dB axes.
AMPLITUDE_RANGE = 1e-5
DB_RANGE = 80.0
#: Reference of the amplitude levels by unit (ISO 1683: 1e-9 m/s, 1e-6 m/s²).
REFERENCES = {"N": 1.0, "N m": 1.0, "m/s": 1e-9, "m/s²": 1e-6, "m": 1e-12}
#: Line styles of the mode types in the Campbell diagram.
_TYPE_STYLE = {
    "torsional": "C3",
    "lateral": "C0",
    "axial": "C2",
    "housing panel": "C1",
    "housing rigid": "C5",
    "shaft elastic": "C4",
}
_FORCE_DIRECTIONS = ("Fx", "Fy", "Fz")
_TWO_PI = 2.0 * np.pi
#: 20 distinguishable colours (tab10 then the dark/light pairs of tab20).
_COLOURS = [f"C{i}" for i in range(10)] + [
    "#393b79",
    "#637939",
    "#8c6d31",
    "#843c39",
    "#7b4173",
    "#3182bd",
    "#e6550d",
    "#31a354",
    "#756bb1",
    "#636363",
]


def save(fig: Figure, path: str | Path) -> Path:
    """Write ``fig`` as PNG and return the path."""
    path = Path(path)
    fig.savefig(path, dpi=DPI)
    return path


def _figure(
    nrows: int = 1, ncols: int = 1, size: tuple[float, float] = (10.0, 5.5), sharex: bool = True
) -> tuple[Figure, np.ndarray]:
    fig = Figure(figsize=size, layout="constrained")
    axes = np.atleast_1d(fig.subplots(nrows, ncols, sharex=sharex, squeeze=False).ravel())
    return fig, axes


def _mark(ax, marks: list[tuple[str, float]], x_max: float, labels: bool = True) -> None:
    """Vertical dashed lines at ``(label, x)`` marks inside (0, x_max], labelled at the top."""
    tr = blended_transform_factory(ax.transData, ax.transAxes)
    for label, x in marks:
        if 0 < x <= x_max:
            ax.axvline(x, color="0.45", ls="--", lw=0.8, zorder=1)
            if labels:
                ax.text(x, 0.98, f" {label}", transform=tr, rotation=90, va="top", ha="right", fontsize=7, color="0.25")


def _log_limits(ax, arrays: list[np.ndarray]) -> None:
    top = max((float(np.nanmax(a)) for a in arrays if a.size and np.isfinite(a).any()), default=0.0)
    if top > 0:
        ax.set_ylim(top * AMPLITUDE_RANGE, top * 3.0)


def level(a: np.ndarray, unit: str) -> np.ndarray:
    """Amplitude level ``20 log10(|a| / ref)`` [dB re :data:`REFERENCES` ``[unit]``]; -inf for 0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return 20.0 * np.log10(np.abs(a) / REFERENCES[unit])


def level_label(what: str, unit: str, db: bool) -> str:
    """Axis label of an amplitude: ``"Fx level [dB re 1 N]"`` or ``"Fx amplitude [N]"``."""
    ref = REFERENCES[unit]
    return f"{what} level [dB re {ref:g} {unit}]" if db else f"{what} amplitude [{unit}]"


def _plot_amplitude(ax, x: np.ndarray, a: np.ndarray, unit: str, db: bool, **kw):
    """One amplitude curve in dB (``db``) or linear on a log axis."""
    if db:
        return ax.plot(x, level(a, unit), **kw)
    return ax.semilogy(x, np.abs(a), **kw)


def _limits(ax, arrays: list[np.ndarray], unit: str, db: bool) -> None:
    if not db:
        _log_limits(ax, arrays)
        return
    finite = [level(a, unit) for a in arrays if a.size]
    top = max((float(np.nanmax(v[np.isfinite(v)])) for v in finite if np.isfinite(v).any()), default=None)
    if top is not None:
        ax.set_ylim(top - DB_RANGE, top + 8.0)


def warn(fig: Figure, text: str) -> None:
    """A warning in red at the foot of a figure (e.g. a run not settled, a run-up too short), in a strip the
    layout keeps free for it."""
    n = sum(1 for t in fig.texts if t.get_text().startswith("warning: ")) + 1
    strip = 0.012 + 0.03 * n * 8.0 / fig.get_figheight()
    fig.get_layout_engine().set(rect=(0.0, strip, 1.0, 1.0 - strip))  # (left, bottom, width, height)
    y = 0.004 + 0.03 * (n - 1) * 8.0 / fig.get_figheight()
    fig.text(0.005, y, "warning: " + text, color="firebrick", fontsize=8, va="bottom", ha="left", wrap=True)


def _finish(ax, xlabel: str | None, ylabel: str, legend: bool) -> None:
    if xlabel:
        ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, which="major", alpha=0.5)
    ax.grid(True, which="minor", alpha=0.15)
    if legend:
        # outside the axes: never hides a peak or a harmonic label
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)


def _cut(spec: Spectrum, f_max: float) -> np.ndarray:
    return spec.frequency <= f_max


def bearing_spectra_figure(
    spectra: dict[str, Spectrum],
    channels: tuple[str, ...],
    bearing: str,
    marks: list[tuple[str, float]],
    f_max: float,
    unit: str = "N",
    title_suffix: str = "",
    db: bool = True,
) -> Figure:
    """Force spectra of one bearing: one panel per direction, one line per run.

    Parameters
    ----------
    spectra : dict of str to Spectrum
        Run label -> spectrum with channels along axis 1 (``channels`` order).
    channels : tuple of str
        Names of the spectrum columns, one panel each (e.g. ``("Fx", "Fy", "Fz")``).
    bearing : str
    marks : list of (label, frequency [Hz])
        Mesh harmonics, drawn as labelled vertical lines.
    f_max : float
        Upper frequency shown [Hz].
    db : bool
        Levels in dB re 1 ``unit`` (else linear amplitudes on a log axis).
    """
    fig, axes = _figure(len(channels), 1, (10.0, 2.6 * len(channels) + 1.0))
    several = len(spectra) > 1
    for j, (ax, ch) in enumerate(zip(axes, channels)):
        shown = []
        for label, spec in spectra.items():
            keep = _cut(spec, f_max)
            a = np.abs(spec.values[keep, j])
            _plot_amplitude(ax, spec.frequency[keep], a, unit, db, lw=0.9, label=label)
            shown.append(a[1:])
        _limits(ax, shown, unit, db)
        _mark(ax, marks, f_max, labels=(j == 0))
        ax.set_title(f"{ch}", loc="left", fontsize=10)
        _finish(ax, "frequency [Hz]" if j == len(channels) - 1 else None, level_label(ch, unit, db), several)
        ax.set_xlim(0, f_max)
    fig.suptitle(f"Bearing {bearing}: force on the housing, amplitude spectrum (peak, Hann){title_suffix}")
    return fig


def point_velocity_figure(
    spec: Spectrum,
    channels: tuple[str, ...],
    point: str,
    marks: list[tuple[str, float]],
    f_max: float,
    db: bool = True,
) -> Figure:
    """Velocity and acceleration spectra of a named housing point (vx, vy, vz; ``a = 2 pi f v``)."""
    fig, axes = _figure(2, 1, (10.0, 7.5))
    keep = _cut(spec, f_max)
    f = spec.frequency[keep]
    for ax, unit, gain, what in (
        (axes[0], "m/s", np.ones_like(f), "velocity"),
        (axes[1], "m/s²", 2.0 * np.pi * f, "acceleration"),
    ):
        shown = []
        for j, ch in enumerate(channels):
            a = np.abs(spec.values[keep, j]) * gain
            _plot_amplitude(ax, f, a, unit, db, lw=0.9, label=ch.replace("v", "a" if what == "acceleration" else "v"))
            shown.append(a[1:])
        _limits(ax, shown, unit, db)
        _mark(ax, marks, f_max, labels=ax is axes[0])
        ax.set_xlim(0, f_max)
        ax.set_title(what, loc="left", fontsize=10)
        _finish(ax, "frequency [Hz]" if ax is axes[1] else None, level_label(what, unit, db), True)
    fig.suptitle(f"Housing point {point}: surface velocity and acceleration spectra (peak, Hann)")
    return fig


def erp_spectrum_figure(spectra: dict[str, ErpSpectrum], marks: list[tuple[str, float]], f_max: float) -> Figure:
    """ERP per spectral line in dB re 1 pW; totals in the legend and title."""
    fig, (ax,) = _figure(1, 1, (10.0, 5.0))
    tops = []
    for label, es in spectra.items():
        keep = es.frequency <= f_max
        lw = power_level(np.maximum(es.erp[keep], 1e-300))
        total = float(power_level(es.total))
        ax.plot(es.frequency[keep], lw, lw=0.9, label=f"{label}: total {total:.1f} dB ({es.total:.3g} W)")
        tops.append(lw[1:].max())
    top = max(tops)
    ax.set_ylim(top - DB_RANGE, top + 8.0)
    _mark(ax, marks, f_max)
    ax.set_xlim(0, f_max)
    _finish(ax, "frequency [Hz]", "ERP per line [dB re 1 pW]", True)
    first = next(iter(spectra.values()))
    ax.set_title(
        "Equivalent radiated power (sigma = 1, peak amplitudes, Hann), total "
        f"{float(power_level(first.total)):.1f} dB re 1 pW" + (f" ({next(iter(spectra))})" if len(spectra) > 1 else "")
    )
    return fig


def surface_erp_figure(
    nodes: np.ndarray, faces: np.ndarray, density: np.ndarray, title: str, view: tuple[float, float] = (25.0, -60.0)
) -> Figure:
    """ERP density per face on the housing surface (log colour scale, W/m^2).

    As seed paper 000 (Zeman/Hajzman, Figs. 4-6): the acoustic power density of each face.
    Faces below ``1e-4`` of the maximum take the lowest colour.
    """
    fig = Figure(figsize=(9.0, 7.0), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    top = float(density.max())
    if top <= 0:
        raise ValueError("density is zero on every face; nothing to show")
    norm = LogNorm(vmin=top * 1e-4, vmax=top)
    poly = Poly3DCollection(nodes[faces], cmap="inferno", norm=norm, edgecolor="none")
    poly.set_array(np.clip(density, top * 1e-4, None))
    ax.add_collection3d(poly)
    lo, hi = nodes.min(axis=0), nodes.max(axis=0)
    mid, span = 0.5 * (lo + hi), np.maximum(hi - lo, 0.05 * (hi - lo).max())
    ax.set_xlim(mid[0] - span[0] / 2, mid[0] + span[0] / 2)
    ax.set_ylim(mid[1] - span[1] / 2, mid[1] + span[1] / 2)
    ax.set_zlim(mid[2] - span[2] / 2, mid[2] + span[2] / 2)
    ax.set_box_aspect(span)
    if (hi - lo)[2] < 0.05 * (hi - lo).max():
        ax.set_zticks([mid[2]])  # flat surface: one tick instead of an unreadable stack
    ax.view_init(*view)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    fig.colorbar(poly, ax=ax, shrink=0.7, label="ERP density [W/m²]")
    ax.set_title(title)
    return fig


def waterfall_figure(
    waterfalls: dict[str, Waterfall],
    name: str,
    orders: list[tuple[str, float]],
    f_max: float,
    unit: str = "N",
    db: bool = True,
) -> Figure:
    """Colour-map waterfalls (frequency vs rpm, dB re 1 ``unit``), one panel per channel,
    with the order lines ``f = order * rpm / 60`` labelled where they leave the panel."""
    n = len(waterfalls)
    fig, axes = _figure(1, n, (5.2 * n + 1.0, 5.5), sharex=False)
    for ax, (ch, wf) in zip(axes, waterfalls.items()):
        keep = wf.axis <= f_max
        vals = level(np.maximum(wf.amplitude[:, keep], 1e-300), unit)
        top = float(vals.max()) if vals.size else 0.0
        if db:
            mesh = ax.pcolormesh(
                wf.axis[keep], wf.rpm, vals, shading="nearest", cmap="viridis", vmin=top - 60.0, vmax=top
            )
        else:
            a = np.maximum(wf.amplitude[:, keep], 1e-300)
            mesh = ax.pcolormesh(
                wf.axis[keep], wf.rpm, a, shading="nearest", cmap="viridis", norm=LogNorm(a.max() * 1e-3, a.max())
            )
        fig.colorbar(mesh, ax=ax, label=level_label(ch, unit, db))
        rpm = np.array([wf.rpm.min(), wf.rpm.max()])
        for label, k in orders:
            f = k * rpm / 60.0
            if f[0] > f_max:
                continue
            ax.plot(f, rpm, color="w", lw=0.8, ls="--")
            # label where the line leaves the panel: at the top, or at the right edge
            y = rpm[1] if f[1] <= f_max else rpm[0] + (rpm[1] - rpm[0]) * (f_max - f[0]) / (f[1] - f[0])
            x = min(f[1], f_max)
            ax.text(x, y, label, color="w", fontsize=7, rotation=60, ha="right", va="top")
        ax.set_xlim(0, f_max)
        ax.set_ylim(rpm[0], rpm[1])
        ax.grid(True, color="w", alpha=0.25, lw=0.5)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("input speed [rpm]")
        ax.set_title(ch)
    fig.suptitle(f"{name}: waterfall of the amplitude spectrum (peak, Hann, rpm-step blocks), dashed: orders")
    return fig


def campbell_figure(
    rpm_range: tuple[float, float],
    orders: list[tuple[str, float]],
    natural_frequencies: tuple[float, ...],
    f_max: float,
    modes: RecordedModes | None = None,
    speed_rpm: float | None = None,
) -> Figure:
    """Campbell diagram: order lines vs input rpm, the recorded coupled natural frequencies coloured by
    mode type (dashed: backward whirl), crossings marked.

    Parameters
    ----------
    rpm_range : (float, float)
    orders : list of (label, order)
    natural_frequencies : tuple of float
        Speed-independent frequencies [Hz] (used when ``modes`` is None).
    f_max : float
        Upper frequency [Hz], the solver's resolved maximum.
    modes : RecordedModes, optional
        Modes at one or several speeds; at one speed they are drawn as horizontal lines.
    speed_rpm : float, optional
        The operating speed, marked by a vertical line.
    """
    fig, (ax,) = _figure(1, 1, (10.0, 6.0))
    rpm = np.linspace(max(rpm_range[0], 1e-3), rpm_range[1], 200)
    speed = rpm * _TWO_PI / 60.0
    for label, k in orders:
        ax.plot(rpm, k * rpm / 60.0, lw=1.2, color="0.35", label=None)
        f_end = k * rpm[-1] / 60.0
        at = (rpm[-1], f_end) if f_end <= f_max else (60.0 * f_max / k, f_max)
        ax.text(*at, f" {label}", fontsize=7, color="0.25", va="top", ha="right", rotation=30)
    tr = blended_transform_factory(ax.transAxes, ax.transData)
    n_modes = 0
    if modes is not None and modes.frequency_hz and any(modes.frequency_hz):
        fm = modes.frequency_matrix()
        s_rpm = np.asarray(modes.speeds_rpm)
        one = s_rpm.size == 1
        seen: set[str] = set()
        for i in range(fm.shape[0]):
            types = [t[i] for t in modes.types if i < len(t)]
            whirl = [w[i] for w in modes.whirl if i < len(w)]
            kind = max(set(types), key=types.count)
            back = whirl.count("backward") > whirl.count("forward")
            x, y = (rpm[[0, -1]], np.repeat(fm[i, 0], 2)) if one else (s_rpm, fm[i])
            if not np.any(y <= f_max):
                continue
            n_modes += 1
            label = kind if kind not in seen else None
            seen.add(kind)
            ax.plot(
                x,
                y,
                color=_TYPE_STYLE.get(kind, "k"),
                ls="--" if back else "-",
                lw=1.0,
                marker=None if one else ".",
                ms=4,
                label=label,
            )
        fn = fm if not one else fm[:, 0]
        if one:
            c = campbell(speed, [k for _, k in orders], fn[np.isfinite(fn)])
        else:
            w = s_rpm * _TWO_PI / 60.0
            rows = fm[np.all(np.isfinite(fm), axis=1)]
            c = campbell(w, [k for _, k in orders], rows) if rows.size and w.size > 1 else None
        if c is not None and c.crossings:
            wx = np.array([x[2] for x in c.crossings]) * 60.0 / _TWO_PI
            fx = np.array([x[3] for x in c.crossings])
            ok = (fx <= f_max) & (wx >= rpm[0]) & (wx <= rpm[-1])
            ax.plot(wx[ok], fx[ok], "ko", ms=5, mfc="none", label="crossings")
        if any("backward" in w for w in modes.whirl):
            ax.plot([], [], color="0.3", ls="--", label="backward whirl")
    else:
        fn = [f for f in natural_frequencies if f <= f_max]
        for i, f in enumerate(fn):
            ax.axhline(f, color="0.3", ls="--", lw=1.0, label="natural frequencies" if i == 0 else None)
            ax.text(0.005, f, f"{f:.0f} Hz", transform=tr, va="bottom", fontsize=8, color="0.2")
        n_modes = len(fn)
        if fn:
            c = campbell(speed, [k for _, k in orders], np.array(fn))
            if c.crossings:
                w = np.array([x[2] for x in c.crossings]) * 60.0 / _TWO_PI
                ax.plot(w, [x[3] for x in c.crossings], "ko", ms=4, mfc="none", label="crossings")
    if speed_rpm is not None:
        ax.axvline(speed_rpm, color="k", lw=0.8, ls=":", label=f"operating speed {speed_rpm:.0f} rpm")
    ax.set_xlim(rpm[0], rpm[-1])
    ax.set_ylim(0, f_max)
    _finish(ax, "input speed [rpm]", "frequency [Hz]", bool(ax.get_legend_handles_labels()[0]))
    note = "" if modes is None or not modes.note else f" ({modes.note})"
    what = f"mesh orders and {n_modes} coupled modes" if n_modes else "mesh orders"
    ax.set_title(f"Campbell diagram: {what} up to {f_max:.0f} Hz{note}")
    return fig


def order_cuts_figure(
    cuts: dict[str, dict[str, OrderCuts]],
    labels: tuple[str, ...],
    name: str,
    unit: str = "N",
    db: bool = True,
    resolution: str = "",
) -> Figure:
    """Order cuts (peak amplitude vs rpm, one marker per rpm-step block): one panel per channel, one line
    per order and run. ``cuts`` maps run label -> channel -> OrderCuts (orders in ``labels`` order)."""
    first = next(iter(cuts.values()))
    channels = tuple(first)
    fig, axes = _figure(len(channels), 1, (11.0, 2.8 * len(channels) + 1.2))
    styles = ("-", "--", ":", "-.")
    markers = ("o", "s", "^", "D")
    for j, (ax, ch) in enumerate(zip(axes, channels)):
        shown = []
        for r, (run_label, per_channel) in enumerate(cuts.items()):
            oc = per_channel[ch]
            for i, lab in enumerate(labels):
                name_i = lab if len(cuts) == 1 else f"{lab} ({run_label})"
                # one colour per order; several runs differ by line style and marker
                _plot_amplitude(
                    ax,
                    oc.rpm,
                    oc.amplitude[:, i],
                    unit,
                    db,
                    ls=styles[r % 4],
                    marker=markers[r % 4],
                    ms=2.5,
                    lw=0.9,
                    color=_COLOURS[i % len(_COLOURS)],
                    label=name_i,
                )
                shown.append(oc.amplitude[:, i])
        _limits(ax, shown, unit, db)
        ax.set_title(ch, loc="left", fontsize=10)
        _finish(ax, "input speed [rpm]" if j == len(channels) - 1 else None, level_label(ch, unit, db), False)
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    oc0 = first[channels[0]]
    fig.suptitle(
        f"{name}: order cuts (peak amplitude, {len(labels)} orders of the input shaft, {oc0.rpm.size} rpm steps)"
        + (f"\n{resolution}" if resolution else "")
    )
    return fig


def erp_order_cuts_figure(cuts: dict[str, ErpOrderCuts]) -> Figure:
    """ERP of each mesh harmonic and their sum vs input rpm, dB re 1 pW (cf. seed paper
    000, Zeman/Hajzman, Fig. 3: power vs operating speed, overall and per harmonic)."""
    fig, (ax,) = _figure(1, 1, (10.0, 5.5))
    styles = ("-", "--", ":", "-.")
    tops = []
    for r, (run_label, c) in enumerate(cuts.items()):
        total = power_level(np.maximum(np.nansum(c.erp, axis=1), 1e-300))
        ax.plot(
            c.rpm,
            total,
            ls=styles[r % 4],
            color="k",
            lw=2.0,
            marker=".",
            ms=3,
            label="sum of mesh harmonics" + ("" if len(cuts) == 1 else f" ({run_label})"),
        )
        tops.append(total.max())
        for i, lab in enumerate(c.labels):
            with np.errstate(invalid="ignore"):
                lw = power_level(np.maximum(c.erp[:, i], 1e-300))
            ax.plot(
                c.rpm,
                lw,
                ls=styles[r % 4],
                color=f"C{i % 10}",
                lw=1.0,
                marker=".",
                ms=3,
                label=lab if len(cuts) == 1 else f"{lab} ({run_label})",
            )
            tops.append(np.nanmax(lw) if np.isfinite(lw).any() else -np.inf)
    top = max(tops)
    ax.set_ylim(top - DB_RANGE, top + 5.0)
    _finish(ax, "input speed [rpm]", "ERP [dB re 1 pW]", True)
    ax.set_title("Equivalent radiated power of the mesh harmonics vs speed (sigma = 1)")
    return fig


def time_history_figure(
    t: np.ndarray, series: dict[str, tuple[np.ndarray, str]], title: str, x_label: str = "time [s]"
) -> Figure:
    """Time histories, one panel per entry of ``series`` (label -> (values, unit)); long records are
    drawn as their min/max envelope over at most 4000 columns, so that peaks stay visible."""
    fig, axes = _figure(len(series), 1, (11.0, 2.1 * len(series) + 1.0))
    for ax, (label, (v, unit)) in zip(axes, series.items()):
        x, y = envelope(t, np.asarray(v, float))
        ax.plot(x, y, lw=0.6, color="C0")
        _finish(ax, None, f"{label} [{unit}]", False)
    axes[-1].set_xlabel(x_label)
    fig.suptitle(title)
    return fig


def envelope(t: np.ndarray, v: np.ndarray, columns: int = 4000) -> tuple[np.ndarray, np.ndarray]:
    """Min/max envelope of a long record: 2 points per column (the record itself when short)."""
    if v.size <= 2 * columns:
        return t, v
    k = v.size // columns
    n = k * columns
    vv = v[:n].reshape(columns, k)
    tt = t[:n].reshape(columns, k)
    lo, hi = vv.argmin(axis=1), vv.argmax(axis=1)
    first = np.minimum(lo, hi)
    second = np.maximum(lo, hi)
    rows = np.arange(columns)
    x = np.column_stack([tt[rows, first], tt[rows, second]]).ravel()
    y = np.column_stack([vv[rows, first], vv[rows, second]]).ravel()
    return x, y


def face_load_figure(z: np.ndarray, position: np.ndarray, lines: np.ndarray, title: str, bins: int = 40) -> Figure:
    """Load distribution across the face width: the line load over the face and the mesh cycle (mean of the
    samples in each of ``bins`` mesh-position bins), and its mean, minimum and maximum over the record.

    Parameters
    ----------
    z : ndarray, shape (N,)
        Slice centres across the face from its centre [m].
    position : ndarray, shape (n,)
        Mesh position of each sample [mesh cycles].
    lines : ndarray, shape (n, N)
        Line load of each slice at each sample [N/m].
    title : str
    bins : int
    """
    fig, (a1, a2) = _figure(1, 2, (12.0, 4.8))
    zz = np.asarray(z, float) * 1e3
    w = np.asarray(lines, float) / 1e3
    p = np.mod(np.asarray(position, float), 1.0)
    k = np.minimum((p * bins).astype(int), bins - 1)
    counts = np.bincount(k, minlength=bins)
    grid = np.full((bins, zz.size), np.nan)
    for j in range(zz.size):
        sums = np.bincount(k, weights=w[:, j], minlength=bins)
        grid[:, j] = np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)
    edges = np.linspace(0.0, 1.0, bins + 1)
    dz = np.diff(zz)
    z_edges = np.concatenate(([zz[0] - dz[0] / 2], zz[:-1] + dz / 2, [zz[-1] + dz[-1] / 2])) if zz.size > 1 else zz
    mesh = a1.pcolormesh(z_edges, edges, grid, cmap="viridis", shading="flat")
    fig.colorbar(mesh, ax=a1, label="line load [N/mm]")
    a1.set_xlabel("position across the face [mm]")
    a1.set_ylabel("mesh position [mesh cycles]")
    a1.set_title("line load over the face and the mesh cycle", loc="left", fontsize=10)
    a1.grid(True, color="w", alpha=0.3, lw=0.5)
    a2.fill_between(zz, w.min(axis=0), w.max(axis=0), color="C0", alpha=0.25, label="min-max over the record")
    a2.plot(zz, w.mean(axis=0), color="C0", marker=".", lw=1.5, label="mean")
    a2.set_title("line load across the face", loc="left", fontsize=10)
    _finish(a2, "position across the face [mm]", "line load [N/mm]", True)
    a2.set_ylim(bottom=min(0.0, float(np.nanmin(w))))
    fig.suptitle(title)
    return fig


def ste_figure(
    curves: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]],
    title: str,
    dte: tuple[np.ndarray, np.ndarray] | None = None,
) -> Figure:
    """Static transmission error and mesh stiffness over one mesh cycle.

    Parameters
    ----------
    curves : dict of str to (position, ste [m], stiffness [N/m])
        One curve per label (e.g. per table load, or the static force of a run).
    title : str
    dte : (position, dte [m]), optional
        The dynamic transmission error a run recorded, drawn about its mean over the STE about its mean.
    """
    fig, (a1, a2) = _figure(2, 1, (10.0, 6.5))
    for i, (label, (pos, ste, k)) in enumerate(curves.items()):
        c = _COLOURS[i % len(_COLOURS)]
        a1.plot(pos, (ste - ste.mean()) * 1e6, color=c, lw=1.2, marker=".", ms=3, label=f"STE, {label}")
        a2.plot(pos, k, color=c, lw=1.2, marker=".", ms=3, label=label)
    if dte is not None:
        pos, d = dte
        a1.plot(pos, (d - d.mean()) * 1e6, ".", ms=1.0, color="0.3", alpha=0.5, label="DTE of the run (about its mean)")
    a1.set_title("transmission error about its mean", loc="left", fontsize=10)
    a2.set_title("mesh stiffness", loc="left", fontsize=10)
    _finish(a1, None, "transmission error [µm]", True)
    _finish(a2, "mesh position [mesh cycles]", "stiffness [N/m]", len(curves) > 1)
    a2.set_xlim(0.0, 1.0)
    fig.suptitle(title)
    return fig
