"""Simulation-vs-measurement comparison of one run: alignment, order tracking, metrics.

:func:`compare_runs` returns the comparison as a :class:`ComparisonResult`; writing it is a separate
step (:func:`mbs_gearbox.compare.report.write_report`, called by ``mbs-gearbox compare``). Both runs are order
tracked the same way (``analysis.orders``, angle of the same shaft: the measured one from
its tacho, the simulated one from ``/shaft/<shaft>/speed``) and compared per mapped
signal (bearing force direction or housing point direction) and per order:

* run-ups: order cuts vs rpm on the common speed range; peak level and mean-square level
  per order, their dB differences, Pearson correlation of the dB curves, FRAC of the
  magnitudes, resonance peaks picked on the order cuts (parabolic sub-block interpolation)
  and their frequency shift;
* operating points (the mean speeds must agree within ``speed_tolerance``): order
  amplitudes from the order spectrum over whole revolutions, amplitude spectra overlays
  with tonal peaks interpolated between lines (``analysis.interpolate_peak``) and their
  frequency shift;
* both: one-third-octave band levels (spectral synthesis, ``analysis.bands``; bands more
  than :data:`FLOOR_DB` below a signal's strongest band are not compared) and RMS.

Levels are dB re 1 N for forces, re 1e-6 m/s^2 for accelerations and re 1e-9 m/s for
velocities (ISO 1683:2015); differences are measured minus simulated.
"""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass, field

import numpy as np

from ..analysis import (
    amplitude_spectrum,
    band_power,
    fractional_octave_bands,
    interpolate_peak,
    order_cuts,
    order_spectrum,
    psd,
    resample_to_angle,
    waterfall,
)
from ..analysis.orders import OrderCuts
from ..measured.channels import load_channel_map
from ..measured.conditioning import ConditionedRun, condition, load_compensation
from ..measured.importers import load_measured
from ..record import Run, partial_note
from .metrics import db, frac, interpolated_peaks, pair_peaks, pearson
from .simulation import SimulatedSignals, simulated_signals

#: dB reference per quantity (ISO 1683:2015 for vibration; 1 N for forces)
REFERENCE = {"force": 1.0, "acceleration": 1e-6, "velocity": 1e-9}
#: band levels this far below the strongest band of a signal are not compared [dB]
FLOOR_DB = 60.0
UNIT = {"force": "N", "acceleration": "m/s^2", "velocity": "m/s"}


@dataclass(frozen=True)
class PeakShift:
    """A resonance (run-up) or tonal (operating point) peak found in both runs.

    ``frequency_*`` [Hz]; for run-ups also the speed [rpm] at which the order crosses it.
    ``shift`` is ``f_meas / f_sim - 1``.
    """

    frequency_sim: float
    frequency_meas: float
    shift: float
    level_sim_db: float
    level_meas_db: float
    rpm_sim: float | None = None
    rpm_meas: float | None = None


@dataclass(frozen=True)
class OrderComparison:
    """One order of one signal.

    ``level_*_db``: peak level over the common speed range (run-up) or the order amplitude
    (operating point); ``mean_level_*_db``: mean-square level over the range (run-up only).
    ``pearson_db`` and ``frac`` compare the order cuts (run-up only).
    """

    order: float
    level_sim_db: float
    level_meas_db: float
    diff_db: float
    mean_level_sim_db: float | None = None
    mean_level_meas_db: float | None = None
    mean_diff_db: float | None = None
    pearson_db: float | None = None
    frac: float | None = None
    peaks: list[PeakShift] = field(default_factory=list)


@dataclass(frozen=True)
class SignalComparison:
    """All metrics of one mapped signal (e.g. ``"bearing B1 Fx"``)."""

    label: str
    quantity: str
    unit: str
    reference: float
    rms_sim: float
    rms_meas: float
    rms_diff_db: float
    orders: list[OrderComparison]
    band_nominal_hz: list[float]
    band_sim_db: list[float]
    band_meas_db: list[float]
    band_diff_db: list[float]
    spectral_peaks: list[PeakShift] = field(default_factory=list)


@dataclass
class ComparisonResult:
    """Outcome of :func:`compare_runs`.

    Attributes
    ----------
    mode : {"runup", "operating_point"}
    shaft : str
    orders : list of float
    speed_range_rpm : (float, float)
        Common speed range (run-up) or (sim, measured) mean speeds (operating point).
    signals : list of SignalComparison
    warnings : list of str
        Data problems flagged by conditioning and comparison; never empty silently.
    sim_source, measured_source : str
    curves : dict
        Order cuts / spectra per label for figures (not serialized).
    """

    mode: str
    shaft: str
    orders: list[float]
    speed_range_rpm: tuple[float, float]
    signals: list[SignalComparison]
    warnings: list[str]
    sim_source: str
    measured_source: str
    curves: dict = field(default_factory=dict, repr=False)

    def signal(self, label: str) -> SignalComparison:
        """Comparison of one signal by label."""
        for s in self.signals:
            if s.label == label:
                return s
        raise ValueError(f"no signal {label!r}; signals: {[s.label for s in self.signals]}")

    def order(self, label: str, order: float) -> OrderComparison:
        """Comparison of one order of one signal."""
        for o in self.signal(label).orders:
            if abs(o.order - order) < 1e-9:
                return o
        raise ValueError(f"order {order} not compared; orders: {self.orders}")

    def as_dict(self) -> dict:
        """JSON-ready dict (no curves)."""
        d = {k: v for k, v in asdict(self).items() if k != "curves"}
        return _finite(d)


def _finite(x: object) -> object:
    """NaN/inf -> None so that the JSON is standard."""
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    if isinstance(x, (float, np.floating)):
        return float(x) if np.isfinite(x) else None
    return x


def derivative(x: np.ndarray, fs: float) -> np.ndarray:
    """Time derivative by the fourth-order central difference
    ``(-x[i+2] + 8 x[i+1] - 8 x[i-1] + x[i-2]) / (12 h)``; a tone's amplitude comes out
    low by ``(w h)^4 / 30`` (0.1 % at 10 samples per period); two samples at each end by
    ``np.gradient``."""
    d = np.gradient(x, 1.0 / fs, edge_order=2)
    if x.size >= 5:
        d[2:-2] = (-x[4:] + 8 * x[3:-1] - 8 * x[1:-3] + x[:-4]) * (fs / 12.0)
    return d


def _as_quantity(x: np.ndarray, fs: float, have: str, want: str, label: str) -> np.ndarray:
    """Simulated signal in the measured quantity (velocity -> acceleration by
    :func:`derivative`)."""
    if have == want:
        return x
    if have == "velocity" and want == "acceleration":
        return derivative(x, fs)
    raise ValueError(f"{label}: cannot compare a simulated {have} with a measured {want}")


def _ms_level(a: np.ndarray, ref: float) -> float:
    return float(10.0 * np.log10(np.mean(a**2) / ref**2)) if np.any(a) else -np.inf


def _sorted_cut(oc: OrderCuts) -> tuple[np.ndarray, np.ndarray]:
    order = np.argsort(oc.rpm)
    return oc.rpm[order], oc.amplitude[order]


def _bands(
    x_sim: np.ndarray, fs_sim: float, x_meas: np.ndarray, fs_meas: float, ref: float
) -> tuple[list[float], np.ndarray, np.ndarray]:
    seg = 1.0  # s: Welch segments of 1 s give 1 Hz lines, fine for bands from 20 Hz
    ns, nm = min(x_sim.size, int(seg * fs_sim)), min(x_meas.size, int(seg * fs_meas))
    ps, pm = psd(x_sim, fs_sim, nperseg=ns, detrend="constant"), psd(x_meas, fs_meas, nperseg=nm, detrend="constant")
    f_lo = max(20.0, 4.0 * max(ps.resolution, pm.resolution))
    f_hi = min(20_000.0, min(fs_sim, fs_meas) / 2.56)
    bands = fractional_octave_bands(f_lo, f_hi, 3)
    with np.errstate(divide="ignore"):
        ls = 10 * np.log10(band_power(ps, bands) / ref**2)
        lm = 10 * np.log10(band_power(pm, bands) / ref**2)
    # a band more than FLOOR_DB below the signal's strongest band holds only numerical or
    # measurement noise: its level is not compared (NaN, None in the JSON)
    for lv in (ls, lm):
        lv[lv < np.max(lv) - FLOOR_DB] = np.nan
    return bands.nominal.tolist(), ls, lm


def _compare_runup(
    sim: SimulatedSignals, cond: ConditionedRun, orders: np.ndarray, block_revolutions: int, samples_per_rev: int
) -> tuple[list[SignalComparison], tuple[float, float], dict]:
    results, curves, rng = [], {}, None
    for label, x_meas in cond.signals.items():
        q = cond.quantities[label]
        ref = REFERENCE[q]
        x_sim = _as_quantity(sim.signals[label], sim.sample_rate, sim.quantities[label], q, label)
        kw = dict(block_revolutions=block_revolutions, samples_per_rev=samples_per_rev)
        oc_s = order_cuts(sim.time, x_sim, sim.angle, orders, **kw)
        oc_m = order_cuts(cond.time, x_meas, cond.angle, orders, **kw)
        rs, as_ = _sorted_cut(oc_s)
        rm, am = _sorted_cut(oc_m)
        lo, hi = max(rs[0], rm[0]), min(rs[-1], rm[-1])
        if hi <= lo:
            raise ValueError(
                f"{label}: no common speed range: simulation {rs[0]:.0f}-"
                f"{rs[-1]:.0f} rpm, measurement {rm[0]:.0f}-{rm[-1]:.0f} rpm"
            )
        rng = (float(lo), float(hi))
        grid = np.linspace(lo, hi, max(20, int(np.sum((rs >= lo) & (rs <= hi)))))
        per_order = []
        for j, k in enumerate(orders):
            gs, gm = np.interp(grid, rs, as_[:, j]), np.interp(grid, rm, am[:, j])
            ls, lm = db(gs, ref), db(gm, ref)
            ins, inm = (rs >= lo) & (rs <= hi), (rm >= lo) & (rm <= hi)
            pk_s = interpolated_peaks(rs[ins], db(as_[ins, j], ref))
            pk_m = interpolated_peaks(rm[inm], db(am[inm, j], ref))
            peaks = [
                PeakShift(k * ps[0] / 60, k * pm[0] / 60, pm[0] / ps[0] - 1.0, ps[1], pm[1], ps[0], pm[0])
                for ps, pm in pair_peaks(pk_s, pk_m)
            ]
            mls, mlm = _ms_level(gs, ref), _ms_level(gm, ref)
            per_order.append(
                OrderComparison(
                    float(k),
                    float(np.max(ls)),
                    float(np.max(lm)),
                    float(np.max(lm) - np.max(ls)),
                    mls,
                    mlm,
                    mlm - mls,
                    pearson(ls, lm) if np.all(np.isfinite(ls + lm)) else float("nan"),
                    frac(gs, gm),
                    peaks,
                )
            )
        ts = (sim.speed * 60 / (2 * np.pi) >= lo) & (sim.speed * 60 / (2 * np.pi) <= hi)
        tm = (cond.speed * 60 / (2 * np.pi) >= lo) & (cond.speed * 60 / (2 * np.pi) <= hi)
        nominal, bs, bm = _bands(x_sim[ts], sim.sample_rate, x_meas[tm], cond.sample_rate, ref)
        rms_s, rms_m = float(np.std(x_sim[ts])), float(np.std(x_meas[tm]))
        results.append(
            SignalComparison(
                label,
                q,
                UNIT[q],
                ref,
                rms_s,
                rms_m,
                float(db(rms_m / rms_s)),
                per_order,
                nominal,
                bs.tolist(),
                bm.tolist(),
                (bm - bs).tolist(),
            )
        )
        curves[label] = {
            "sim": oc_s,
            "meas": oc_m,
            "range": rng,
            "waterfall_sim": waterfall(sim.time, x_sim, sim.angle, **kw),
            "waterfall_meas": waterfall(cond.time, x_meas, cond.angle, **kw),
        }
    return results, rng, curves


def _tonal_peaks(x: np.ndarray, fs: float, n_peaks: int = 8) -> tuple[object, list]:
    from scipy.signal import find_peaks

    spec = amplitude_spectrum(x - np.mean(x), fs, "hann", "peak")
    a = np.abs(spec.values)
    with np.errstate(divide="ignore"):
        ldb = 20 * np.log10(np.maximum(a, 1e-300))
    idx, _ = find_peaks(ldb, prominence=10.0)
    idx = idx[np.argsort(-a[idx])][:n_peaks]
    peaks = []
    for i in idx:
        if 1 <= i < a.size - 2:
            amp, f = interpolate_peak(spec, spec.frequency[i], x.size)
            peaks.append((f, float(20 * np.log10(amp))))
    return spec, peaks


def _compare_operating_point(
    sim: SimulatedSignals, cond: ConditionedRun, orders: np.ndarray, samples_per_rev: int, tolerance: float
) -> tuple[list[SignalComparison], tuple[float, float], dict]:
    ws, wm = float(np.mean(sim.speed)), float(np.mean(cond.speed))
    if abs(wm / ws - 1.0) > tolerance:
        raise ValueError(
            f"operating points differ: simulation {ws * 30 / np.pi:.1f} rpm, "
            f"measurement {wm * 30 / np.pi:.1f} rpm (tolerance "
            f"{100 * tolerance:g} %)"
        )
    for what, source, ang, t in (
        ("simulated", sim.source, sim.angle, sim.time),
        ("measured", cond.source, cond.angle, cond.time),
    ):
        revolutions = float(ang[-1] - ang[0]) / (2 * np.pi) if len(ang) > 1 else 0.0
        if revolutions < 1.0:
            need = (t[-1] - t[0]) / max(revolutions, 1e-12) if len(t) > 1 else float("inf")
            raise ValueError(
                f"the {what} record {source} covers {revolutions:.3g} revolutions of the tacho shaft; the order "
                f"comparison needs at least 1 whole revolution (a record of at least {need:.3g} s at this speed)"
            )
    # equal durations -> equal spectral resolution for the overlays
    dur = min(sim.time[-1] - sim.time[0], cond.time[-1] - cond.time[0])
    results, curves = [], {}
    for label, x_meas in cond.signals.items():
        q = cond.quantities[label]
        ref = REFERENCE[q]
        x_sim = _as_quantity(sim.signals[label], sim.sample_rate, sim.quantities[label], q, label)
        amps = []
        for t, x, ang in ((sim.time, x_sim, sim.angle), (cond.time, x_meas, cond.angle)):
            sig = resample_to_angle(t, x, ang, samples_per_rev)
            spec = order_spectrum(sig)
            n = (sig.values.shape[0] // samples_per_rev) * samples_per_rev
            amps.append(
                [
                    abs(spec.values[int(round(k / spec.resolution))])
                    if abs(k / spec.resolution - round(k / spec.resolution)) < 1e-9
                    else interpolate_peak(spec, k, n)[0]
                    for k in orders
                ]
            )
        per_order = [
            OrderComparison(float(k), float(db(a_s, ref)), float(db(a_m, ref)), float(db(a_m / a_s)))
            for k, a_s, a_m in zip(orders, *amps)
        ]
        ns, nm = int(dur * sim.sample_rate), int(dur * cond.sample_rate)
        spec_s, pk_s = _tonal_peaks(x_sim[:ns], sim.sample_rate)
        spec_m, pk_m = _tonal_peaks(x_meas[:nm], cond.sample_rate)
        shifts = [
            PeakShift(ps[0], pm[0], pm[0] / ps[0] - 1.0, ps[1] - 20 * np.log10(ref), pm[1] - 20 * np.log10(ref))
            for ps, pm in pair_peaks(pk_s, pk_m, max_rel=0.05)
        ]
        nominal, bs, bm = _bands(x_sim, sim.sample_rate, x_meas, cond.sample_rate, ref)
        rms_s, rms_m = float(np.std(x_sim)), float(np.std(x_meas))
        results.append(
            SignalComparison(
                label,
                q,
                UNIT[q],
                ref,
                rms_s,
                rms_m,
                float(db(rms_m / rms_s)),
                per_order,
                nominal,
                bs.tolist(),
                bm.tolist(),
                (bm - bs).tolist(),
                shifts,
            )
        )
        curves[label] = {"sim": spec_s, "meas": spec_m}
    return results, (ws * 30 / np.pi, wm * 30 / np.pi), curves


def _is_runup(operating_point: dict, cond: ConditionedRun, tolerance: float) -> bool:
    if operating_point.get("kind") in ("runup", "operating_point"):
        return operating_point["kind"] == "runup"
    w = cond.speed
    lo, hi = np.percentile(w, [5, 95])
    return hi > lo * (1.0 + 2.0 * tolerance)


def compare_runs(
    sim_mcap: str | os.PathLike,
    measured_path: str | os.PathLike,
    map_path: str | os.PathLike,
    compensation_path: str | os.PathLike | None = None,
    orders: list[float] | None = None,
    speed_tolerance: float = 0.02,
    fill_nan: str | None = None,
    remove_offset: bool = False,
    resample_to: float | None = None,
    block_revolutions: int = 8,
    samples_per_rev: int = 256,
) -> ComparisonResult:
    """Compare a simulated run with a measured one.

    Parameters
    ----------
    sim_mcap : path
        Simulation recording (``docs/recording.md``).
    measured_path : path
        Measured run: ``.csv``, ``.uff``/``.unv`` (UFF 58/58b) or ``.mcap``.
    map_path : path
        Channel map TOML (``docs/measured-data.md``).
    compensation_path : path, optional
        Sensor compensation matrices (TOML or CSV).
    orders : list of float, optional
        Orders of the tacho shaft; default: the map's ``[compare] orders``, else the mesh
        orders of the simulation and their second harmonics.
    speed_tolerance : float
        Relative speed difference allowed between operating points.
    fill_nan, remove_offset, resample_to
        Conditioning options (:func:`mbs_gearbox.measured.conditioning.condition`).
    block_revolutions, samples_per_rev
        Order-tracking parameters used for both runs.

    Returns
    -------
    ComparisonResult
    """
    if not 0 < speed_tolerance < 1:
        raise ValueError(f"speed_tolerance must be in (0, 1), got {speed_tolerance}")
    cmap = load_channel_map(map_path)
    run = Run(sim_mcap)
    sim = simulated_signals(run, cmap)
    comp = load_compensation(compensation_path) if compensation_path else ()
    cond = condition(
        load_measured(measured_path),
        cmap,
        comp,
        fill_nan=fill_nan,
        remove_offset=remove_offset,
        resample_to=resample_to,
    )
    warnings = [i.message for i in cond.issues]
    note = partial_note(sim_mcap)
    if note:
        warnings.insert(0, f"{run.path.name}: {note}")
    if orders is None:
        orders = list(cmap.orders)
    if not orders:
        mesh = [] if run.kinematics is None else run.kinematics.mesh_orders(sim.shaft)
        if not mesh:
            raise ValueError(
                f"no orders to compare: the map {cmap.source} has no [compare] "
                f"orders and the simulation {sim_mcap} no gearbox meshes"
            )
        orders = sorted({k * h for k in mesh for h in (1, 2)})
    orders_arr = np.asarray(orders, dtype=float)
    if any(q == "acceleration" and sim.quantities[k] == "velocity" for k, q in cond.quantities.items()):
        w_max = np.max(sim.speed) * orders_arr.max()
        err = (w_max / sim.sample_rate) ** 4 / 30
        if err > 0.005:
            warnings.append(
                f"simulated velocity differentiated with a central difference: "
                f"amplitude error up to {100 * err:.1f} % at the highest order"
            )
    if _is_runup(run.operating_point, cond, speed_tolerance):
        signals, rng, curves = _compare_runup(sim, cond, orders_arr, block_revolutions, samples_per_rev)
        mode = "runup"
    else:
        signals, rng, curves = _compare_operating_point(sim, cond, orders_arr, samples_per_rev, speed_tolerance)
        mode = "operating_point"
    return ComparisonResult(
        mode,
        cmap.tacho.shaft,
        orders_arr.tolist(),
        rng,
        signals,
        warnings,
        str(sim_mcap),
        str(measured_path),
        curves=curves,
    )
