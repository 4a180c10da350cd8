"""Key numbers of a run as a JSON-ready dict and as Markdown tables.

Every key or column carries its unit (``mean_N``, ``erp_dB_re_1pW``, ``rpm_at_max``).
Conventions of the amplitudes and powers: :mod:`.quantities` (Hann window, peak
amplitudes of the fluctuation, ERP with sigma = 1).
"""

from __future__ import annotations

import math

import numpy as np

from ..analysis import C_AIR, RHO_AIR, band_table, fractional_octave_bands, power_level
from ..analysis.orders import MAX_SPEED_CHANGE, OrderCuts
from ..record import Run
from ..record import topics as T
from .quantities import (
    MAX_REVOLUTIONS,
    MIN_POINTS,
    NOISE_MARGIN_DB,
    RPM_STEP,
    TONE_HALF_WIDTH,
    WINDOW,
    ErpOrderCuts,
    ErpSpectrum,
    mesh_harmonics,
    order_amplitudes,
    useful_fmax,
)

_TWO_PI = 2.0 * np.pi
_RPM = 60.0 / _TWO_PI


def unit_key(unit: str) -> str:
    """Unit as a key suffix: ``"N m"`` -> ``"Nm"``, ``"m/s"`` -> ``"m_per_s"``."""
    u = unit.replace("*", "").replace(" ", "").replace("/", "_per_")
    return u or "1"


def _f(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def _db(p: float) -> float | None:
    return _f(power_level(p)) if p > 0 else None


def _stats(x: np.ndarray, unit: str) -> dict[str, float]:
    u = unit_key(unit)
    return {
        f"mean_{u}": float(x.mean()),
        f"rms_fluctuation_{u}": float(np.std(x)),
        f"peak_to_peak_{u}": float(np.ptp(x)),
    }


def _run_info(run: Run) -> dict[str, object]:
    rec = run.metadata.get(T.RUN_RECORD, {})
    info: dict[str, object] = {
        "file": run.path.name,
        "label": run.label,
        "kind": run.kind,
        "operating_point": run.operating_point,
        "model_hash": rec.get("model_hash"),
        "status": rec.get("status"),
        "analysed_from_s": run.start,
        "duration_s": run.duration,
    }
    if rec.get("steady_state"):
        info["steady_state"] = rec["steady_state"]
    settle = run.solver.get("settle")
    if isinstance(settle, dict):
        info["settle"] = settle
    if isinstance(rec.get("joins"), list):  # a segmented run-up (mbs_gearbox.simulate.segments)
        info["segmented"] = {"segments": rec.get("segments"), "overlap": rec.get("overlap"), "joins": rec["joins"]}
    if run.kinematics is not None:
        g = run.group(run.input_topic)
        w = g.channel("speed")
        info.update(
            {
                "input_shaft": run.kinematics.input_shaft,
                "sample_rate_Hz": g.sample_rate,
                "input_speed_mean_rpm": run.input_speed() * _RPM,
                "input_speed_min_rpm": float(w.min()) * _RPM,
                "input_speed_max_rpm": float(w.max()) * _RPM,
            }
        )
    return info


def _bearings(run: Run) -> dict[str, dict[str, dict[str, float]]]:
    harm = [] if run.is_runup else mesh_harmonics(run)
    speed = run.input_speed() if harm else 0.0
    out = {}
    for b in run.items(T.BEARING_FORCE):
        g = run.group(T.bearing_force(b))
        fs = g.sample_rate
        amps = order_amplitudes(g.values, fs, speed, np.array([h.order for h in harm])) if harm else None
        out[b] = {}
        for j, (ch, unit) in enumerate(zip(g.channels, g.units)):
            d = _stats(g.values[:, j], unit)
            for i, h in enumerate(harm):
                d[f"amplitude_{h.mesh}_{h.multiple}x_{unit_key(unit)}"] = float(amps[i, j])
            out[b][ch] = d
    return out


def _meshes(run: Run) -> dict[str, dict[str, float]]:
    out = {}
    for p in run.items(T.MESH_DTE):
        g = run.group(T.mesh_dte(p))
        f, dte = g.channel("force"), g.channel("dte")
        out[p] = {
            "force_mean_N": float(f.mean()),
            "force_rms_fluctuation_N": float(np.std(f)),
            "force_rms_N": float(np.sqrt(np.mean(f**2))),
            "force_peak_N": float(np.max(np.abs(f))),
            "dte_mean_m": float(dte.mean()),
            "dte_peak_to_peak_m": float(np.ptp(dte)),
        }
    return out


def _points(run: Run) -> dict[str, dict[str, dict[str, float]]]:
    harm = [] if run.is_runup else mesh_harmonics(run)
    speed = run.input_speed() if harm else 0.0
    out = {}
    for p in run.items(T.HOUSING_POINT_VELOCITY):
        g = run.group(T.housing_point_velocity(p))
        amps = order_amplitudes(g.values, g.sample_rate, speed, np.array([h.order for h in harm])) if harm else None
        out[p] = {}
        for j, (ch, unit) in enumerate(zip(g.channels, g.units)):
            u = unit_key(unit)
            d = {f"rms_fluctuation_{u}": float(np.std(g.values[:, j]))}
            for i, h in enumerate(harm):
                d[f"amplitude_{h.mesh}_{h.multiple}x_{u}"] = float(amps[i, j])
            out[p][ch] = d
    return out


def _erp(run: Run, es: ErpSpectrum) -> dict[str, object]:
    d: dict[str, object] = {
        "total_W": es.total,
        "total_dB_re_1pW": _db(es.total),
        "radiating_area_m2": run.surface.total_area,
        "faces": int(run.surface.areas.size),
    }
    if not run.is_runup:
        speed = run.input_speed()
        d["harmonics"] = {}
        for h in mesh_harmonics(run):
            f = h.order * speed / _TWO_PI
            p = es.tone(f)
            d["harmonics"][h.label] = {"frequency_Hz": f, "erp_W": _f(p), "erp_dB_re_1pW": _db(p)}
    return d


def _order_cut_maxima(
    cuts: dict[str, dict[str, OrderCuts]], labels: dict[str, tuple[str, ...]], unit: str
) -> dict[str, dict[str, dict[str, float]]]:
    out = {}
    u = unit_key(unit)
    for name, per_ch in cuts.items():
        for ch, oc in per_ch.items():
            row = {}
            for i, lab in enumerate(labels[name]):
                a = oc.amplitude[:, i]
                if not np.isfinite(a).any():
                    continue  # no block resolves this order
                k = int(np.nanargmax(a))
                row[lab] = {
                    f"max_{u}": float(a[k]),
                    "rpm_at_max": float(oc.rpm[k]),
                    "points": int(np.isfinite(a).sum()),
                }
            out[f"{name} {ch}"] = row
    return out


def _erp_cut_maxima(c: ErpOrderCuts) -> dict[str, dict[str, float]]:
    out = {}
    for i, lab in enumerate(c.labels):
        a = c.erp[:, i]
        if not np.isfinite(a).any():
            continue
        k = int(np.nanargmax(a))
        out[lab] = {"max_W": float(a[k]), "max_dB_re_1pW": _db(a[k]), "rpm_at_max": float(c.rpm[k])}
    return out


def _modes(run: Run) -> dict[str, object] | None:
    """The recorded coupled modes (record ``modes``) and their crossings with the mesh harmonics."""
    m = run.modes
    if m is None:
        return None
    out: dict[str, object] = {"fmax_Hz": m.fmax_hz, "speeds_rpm": list(m.speeds_rpm), "note": m.note}
    if not m.frequency_hz:
        return out
    j = len(m.speeds_rpm) // 2  # the middle speed of a run-up, the speed of an operating point
    out["at_rpm"] = m.speeds_rpm[j]
    out["modes"] = [
        {"frequency_Hz": f, "type": t, "whirl": w, "damping_ratio": z}
        for f, t, w, z in zip(m.frequency_hz[j], m.types[j], m.whirl[j], m.damping_ratio[j])
    ]
    crossings = []
    lo, hi = min(m.speeds_rpm), max(m.speeds_rpm)
    if run.is_runup or lo == hi:
        rpm = run.input_speed() * _RPM
        lo, hi = (lo, hi) if run.is_runup else (0.5 * rpm, 1.5 * rpm)
        for h in mesh_harmonics(run):
            for i, f in enumerate(m.frequency_hz[j]):
                at = 60.0 * f / h.order
                if lo <= at <= hi:
                    crossings.append(
                        {"mode": i + 1, "frequency_Hz": f, "type": m.types[j][i], "harmonic": h.label, "rpm": at}
                    )
    out["crossings"] = sorted(crossings, key=lambda c: c["rpm"])
    return out


def _band_tables(run: Run) -> dict[str, object]:
    tables = {}
    kinds = [
        ("bearing_force", T.BEARING_FORCE, ("Fx", "Fy", "Fz")),
        ("mesh", T.MESH_DTE, ("force", "dte")),
        ("point_velocity", T.HOUSING_POINT_VELOCITY, ("vx", "vy", "vz")),
    ]
    for key, kind, channels in kinds:
        signals, units, fs = {}, {}, None
        n = None
        for name in run.items(kind):
            g = run.group(kind.topic(name))
            if n is not None and g.time.size != n:
                continue  # band_table needs equal lengths; differing groups are skipped
            n, fs = g.time.size, g.sample_rate
            for ch in channels:
                if ch in g.channels:
                    x = g.channel(ch)
                    label = f"{name} {ch} [{g.units[g.channels.index(ch)]}]"
                    signals[label] = x - x.mean()
                    units[label] = g.units[g.channels.index(ch)]
        if not signals:
            continue
        f_min = max(20.0, 10.0 * fs / n)  # >= 10 lines in the lowest band
        f_max = useful_fmax(run, fs)
        if f_min >= f_max / 1.3:
            continue
        bands = fractional_octave_bands(f_min, f_max, 3)
        bt = band_table(signals, fs, bands, WINDOW)
        tables[key] = {
            "fraction": 3,
            "weighting": None,
            "nominal_Hz": bands.nominal.tolist(),
            "lower_Hz": bands.lower.tolist(),
            "upper_Hz": bands.upper.tolist(),
            "signals": {
                k: {"unit": units[k], "rms_fluctuation": float(bt.rms[i]), "band_rms": bt.band_rms[:, i].tolist()}
                for i, k in enumerate(bt.names)
            },
        }
    return tables


def build_summary(
    run: Run,
    erp_spectrum: ErpSpectrum | None = None,
    force_cuts: dict[str, dict[str, OrderCuts]] | None = None,
    cut_labels: dict[str, tuple[str, ...]] | None = None,
    erp_cuts: ErpOrderCuts | None = None,
) -> dict[str, object]:
    """Summary of one run (JSON-serialisable).

    Parameters
    ----------
    run : Run
    erp_spectrum : ErpSpectrum, optional
        For the ERP section (flexible housing).
    force_cuts : dict, optional
        Run-ups: bearing name -> channel -> OrderCuts, whose orders are labelled by
        ``cut_labels[bearing]``.
    erp_cuts : ErpOrderCuts, optional
        Run-ups: ERP of mesh harmonics vs speed.
    """
    harm = mesh_harmonics(run)
    speed = run.input_speed() if run.kinematics is not None else 0.0
    s: dict[str, object] = {
        "run": _run_info(run),
        "conventions": {
            "amplitudes": f"peak amplitude of the fluctuation (mean removed), single FFT over "
            f"the analysed record, window '{WINDOW}' with coherent-gain "
            "correction; tone amplitudes read at the order's line "
            "(interpolated with the window response when between lines)",
            "erp": f"ERP = 1/2 rho c sigma sum(A |v_n|^2), sigma = 1, rho = {RHO_AIR} kg/m^3, "
            f"c = {C_AIR} m/s; tone ERP = sum of the lines within +-{TONE_HALF_WIDTH} "
            "of its frequency / ENBW (1.5 lines for Hann); total = all lines / ENBW",
            "order_cuts": f"rpm-step tracking: time blocks every {RPM_STEP:g} rpm (at least {MIN_POINTS} "
            f"per run-up), each at most {MAX_REVOLUTIONS:g} revolutions and {100 * MAX_SPEED_CHANGE:g} % of its "
            f"speed long, window '{WINDOW}', peak; bearing orders shown {NOISE_MARGIN_DB:g} dB above the "
            "median line of a block",
            "bands": "one-third-octave bands IEC 61260-1 from the FFT lines (spectral "
            "synthesis), unweighted RMS of the fluctuation",
        },
        "mesh_harmonics": [
            {
                "label": h.label,
                "order": h.order,
                **({} if run.is_runup else {"frequency_Hz": h.order * speed / _TWO_PI}),
            }
            for h in harm
        ],
        "bearings": _bearings(run),
        "meshes": _meshes(run),
        "points": _points(run),
    }
    if erp_spectrum is not None:
        s["erp"] = _erp(run, erp_spectrum)
    if force_cuts:
        s["order_cuts"] = _order_cut_maxima(force_cuts, cut_labels, "N")
    if erp_cuts is not None:
        s["erp_order_cuts"] = _erp_cut_maxima(erp_cuts)
    s["bands"] = _band_tables(run)
    modes = _modes(run)
    if modes is not None:
        s["modes"] = modes
    return s


def _g(x: object) -> str:
    return "-" if x is None else (f"{x:.4g}" if isinstance(x, float) else str(x))


def _table(header: list[str], rows: list[list[object]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(_g(c) for c in r) + " |" for r in rows]
    return out + [""]


def _segmented_lines(seg: dict | None) -> list[str]:
    """A segmented run-up's overlap and its joins' checks, a jump above the tolerance in bold."""
    if not seg:
        return []
    ov = seg.get("overlap") or {}
    mode = f" of mode {ov['mode'] + 1} ({_g(ov.get('frequency_hz'))} Hz, zeta {_g(ov.get('damping_ratio'))})"
    lines = [
        f"- segmented run-up: {len(seg.get('segments') or [])} segments joined, overlap {_g(ov.get('seconds'))} s "
        f"= {ov.get('rule', '?')}" + (mode if ov.get("mode", -1) >= 0 else " (given)")
    ]
    for j in seg["joins"]:
        what = "continuous" if j.get("continuous") else "**JUMP above the settling tolerance**"
        lines.append(
            f"  - join {j['join']} at {_g(j['time'])} s ({_g(j['speed_rpm'])} rpm): {what}; band levels differ by "
            f"{_g(100 * j['residual'])} % of the fluctuation RMS ({_g(j['band_hz'])} Hz band, tolerance "
            f"{_g(100 * j['tolerance'])} %), shaft angles by {_g(j['angle_jump_rad'])} rad (limit "
            f"{_g(j['angle_limit_rad'])} rad)"
        )
    return lines


def summary_markdown(s: dict[str, object]) -> str:
    """Markdown rendering of :func:`build_summary`'s dict."""
    run = s["run"]
    lines = [f"# NVH report: {run['label']}", ""]
    settle = run.get("settle") or {}
    if run.get("steady_state"):
        lines.append(f"- **steady state**: {run['steady_state']}")
    if settle:
        flag = "" if settle.get("settled", True) else " — **not settled: the figures carry a warning**"
        lines.append(
            f"- settling: residual {_g(settle.get('residual'))} (tolerance {_g(settle.get('tolerance'))}), "
            f"settled {settle.get('settled')}{flag}"
        )
    lines += _segmented_lines(run.get("segmented"))
    lines += [f"- **warning**: {w}" for w in s.get("warnings", [])]
    lines += [
        f"- file: `{run['file']}`, kind: **{run['kind']}**, status: {run.get('status')}",
        f"- operating point: {operating_point_text(run['operating_point'])}",
        f"- analysed from {run['analysed_from_s']:.4g} s, duration {run['duration_s']:.4g} s",
    ]
    if s.get("order_cut_resolution"):
        lines.append(f"- order cuts: {s['order_cut_resolution']}")
    if "input_speed_mean_rpm" in run:
        lines.append(
            f"- input shaft `{run['input_shaft']}`: mean "
            f"{run['input_speed_mean_rpm']:.1f} rpm (min "
            f"{run['input_speed_min_rpm']:.1f}, max {run['input_speed_max_rpm']:.1f}),"
            f" sample rate {run['sample_rate_Hz']:.6g} Hz"
        )
    lines += [""] + [f"- {k}: {v}" for k, v in s["conventions"].items()] + [""]
    if s["mesh_harmonics"]:
        lines += ["## Mesh harmonics", ""]
        keys = ["label", "order"] + (["frequency_Hz"] if "frequency_Hz" in s["mesh_harmonics"][0] else [])
        lines += _table(
            ["harmonic", "order [-]", "frequency [Hz]"][: len(keys)],
            [[h[k] for k in keys] for h in s["mesh_harmonics"]],
        )
    if s["bearings"]:
        lines += ["## Bearing forces and moments (on the housing)", ""]
        first = next(iter(next(iter(s["bearings"].values())).values()))
        cols = [k.rsplit("_", 1)[0] for k in first]
        rows = []
        for b, per in s["bearings"].items():
            for ch, d in per.items():
                unit = next(iter(d)).rsplit("_", 1)[1]
                rows.append([b, ch, unit] + list(d.values()))
        lines += _table(["bearing", "channel", "unit"] + [c.replace("_", " ") for c in cols], rows)
    if s["meshes"]:
        lines += ["## Gear meshes", ""]
        keys = list(next(iter(s["meshes"].values())))
        lines += _table(["pair"] + keys, [[p] + list(d.values()) for p, d in s["meshes"].items()])
    if s["points"]:
        lines += ["## Housing point velocities", ""]
        first = next(iter(next(iter(s["points"].values())).values()))
        keys = list(first)
        rows = [[p, ch] + list(d.values()) for p, per in s["points"].items() for ch, d in per.items()]
        lines += _table(["point", "channel"] + keys, rows)
    if "erp" in s:
        e = s["erp"]
        lines += [
            "## Equivalent radiated power",
            "",
            f"- total: {_g(e['total_W'])} W = {_g(e['total_dB_re_1pW'])} dB re 1 pW "
            f"({e['faces']} faces, {_g(e['radiating_area_m2'])} m²)",
            "",
        ]
        if e.get("harmonics"):
            lines += _table(
                ["harmonic", "frequency [Hz]", "ERP [W]", "ERP [dB re 1 pW]"],
                [[k, d["frequency_Hz"], d["erp_W"], d["erp_dB_re_1pW"]] for k, d in e["harmonics"].items()],
            )
    if "modes" in s:
        m = s["modes"]
        lines += ["## Coupled modes", ""]
        if m.get("note"):
            lines += [f"- {m['note']}", ""]
        if m.get("modes"):
            lines += [f"At {m['at_rpm']:.0f} rpm, up to the solver's maximum frequency {m['fmax_Hz']:g} Hz:", ""]
            lines += _table(
                ["mode", "frequency [Hz]", "type", "whirl", "damping ratio [-]"],
                [
                    [i + 1, d["frequency_Hz"], d["type"], d["whirl"] or "-", d["damping_ratio"]]
                    for i, d in enumerate(m["modes"])
                ],
            )
            if m.get("crossings"):
                lines += ["Crossings with the mesh harmonics:", ""]
                lines += _table(
                    ["mode", "frequency [Hz]", "type", "harmonic", "at [rpm]"],
                    [[c["mode"], c["frequency_Hz"], c["type"], c["harmonic"], c["rpm"]] for c in m["crossings"]],
                )
    if "order_cuts" in s:
        lines += ["## Order cut maxima (bearing forces)", ""]
        rows = []
        for sig, per in s["order_cuts"].items():
            for lab, d in per.items():
                vals = list(d.values())
                rows.append([sig, lab, vals[0], vals[1], vals[2]])
        lines += _table(["signal", "order", "max amplitude [N]", "at [rpm]", "points"], rows)
    if "erp_order_cuts" in s:
        lines += ["## ERP order cut maxima", ""]
        lines += _table(
            ["harmonic", "max ERP [W]", "max ERP [dB re 1 pW]", "at [rpm]"],
            [[k, d["max_W"], d["max_dB_re_1pW"], d["rpm_at_max"]] for k, d in s["erp_order_cuts"].items()],
        )
    for kind, t in s["bands"].items():
        lines += [f"## One-third-octave band RMS: {kind.replace('_', ' ')}", ""]
        names = list(t["signals"])
        rows = [[nom] + [t["signals"][k]["band_rms"][i] for k in names] for i, nom in enumerate(t["nominal_Hz"])]
        rows.append(["overall"] + [t["signals"][k]["rms_fluctuation"] for k in names])
        lines += _table(["band [Hz]"] + names, rows)
    return "\n".join(lines) + "\n"


def operating_point_text(op: object) -> str:
    """The operating point in words.

    >>> operating_point_text({"kind": "runup", "name": "ramp", "from_rpm": 1000.0, "to_rpm": 3000.0, "time": 0.5,
    ...                       "torque": 100.0})
    "run-up 'ramp' from 1000 to 3000 rpm in 0.5 s at 100 N m"
    >>> operating_point_text({"kind": "operating_point", "speed_rpm": 2000.0, "torque": 100.0, "duration": 0.05})
    'operating point at 2000 rpm, 100 N m, 0.05 s recorded'
    """
    if not isinstance(op, dict):
        return str(op)
    name = f" {op['name']!r}" if op.get("name") else ""
    if op.get("kind") == "runup":
        return (
            f"run-up{name} from {op.get('from_rpm', float('nan')):g} to {op.get('to_rpm', float('nan')):g} rpm "
            f"in {op.get('time', float('nan')):g} s at {op.get('torque', float('nan')):g} N m"
        )
    return (
        f"operating point{name} at {op.get('speed_rpm', float('nan')):g} rpm, {op.get('torque', float('nan')):g} N m, "
        f"{op.get('duration', float('nan')):g} s recorded"
    )
