"""Sensor compensation, calibration, resampling and data checks of measured runs.

The chain applied by :func:`condition`:

1. checks on the raw channels used: NaNs (refused unless ``fill_nan`` is set), clipping
   (many samples exactly at the channel's extreme value: flagged);
2. crosstalk compensation per sensor group, ``F = K u`` (:func:`apply_compensation`);
3. the channel map: unit check, ``sign * calibration`` factor;
4. optional offset (mean) removal and resampling (``scipy.signal.resample_poly``);
5. shaft angle from tacho pulses (``analysis.orders.angle_from_tacho``) after a check for
   missing pulses, or from a speed channel (integrated).

Every problem found is returned as a :class:`DataIssue` so the report can show it.

Example compensation matrix: the strain-gauge force ring of Wegerer et al., "Validation of
the sound calculation of gearboxes with a full multibody approach", ISMA 2018, eq. (1):
``K = [[1.3303, 0.0095, -0.0109], [-0.0054, 1.3087, -0.0079], [0.0056, 0.0374, 1.6275]]``
kN per mV/V (see :data:`EXAMPLE_RING_MATRIX` and ``docs/measured-data.md``).
"""

from __future__ import annotations

import csv
import os
import tomllib
from dataclasses import dataclass, field, replace
from fractions import Fraction

import numpy as np
from scipy.ndimage import median_filter
from scipy.signal import resample_poly

from ..analysis.orders import angle_from_tacho
from .channels import Channel, ChannelMap, MapEntry, MeasuredRun
from .units import SI_UNIT, UnitError, canonical_unit, unit_info

#: Crosstalk compensation matrix of the strain-gauge bearing-force ring, kN per mV/V
#: (Wegerer et al., ISMA 2018, eq. (1)).
EXAMPLE_RING_MATRIX = np.array([[1.3303, 0.0095, -0.0109], [-0.0054, 1.3087, -0.0079], [0.0056, 0.0374, 1.6275]])

#: A pulse interval longer than this times the local median interval is a missing pulse.
GAP_FACTOR = 1.5


@dataclass(frozen=True)
class DataIssue:
    """A problem found in the measured data.

    Attributes
    ----------
    kind : {"missing_pulses", "nan", "clipping"}
    channel : str
    message : str
        One line for the report.
    times : tuple of (float, float)
        Affected time intervals [s].
    """

    kind: str
    channel: str
    message: str
    times: tuple[tuple[float, float], ...] = ()


@dataclass(frozen=True)
class CompensationGroup:
    """Crosstalk compensation of one sensor: ``outputs = matrix @ inputs`` in SI.

    Attributes
    ----------
    name : str
    inputs, outputs : tuple of str
        Raw channel names, corrected channel names.
    matrix : ndarray, shape (n_out, n_in)
        In the file units (e.g. kN per mV/V).
    input_unit, output_unit : str
    """

    name: str
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    matrix: np.ndarray
    input_unit: str
    output_unit: str

    @property
    def matrix_si(self) -> np.ndarray:
        """Matrix from SI inputs to SI outputs."""
        where = f"compensation group {self.name!r}"
        fi = unit_info(self.input_unit, where)[2]
        fo = unit_info(self.output_unit, where)[2]
        return self.matrix * fo / fi


def _group(
    name: str, inputs: list, outputs: list, matrix: list, input_unit: str, output_unit: str, where: str
) -> CompensationGroup:
    k = np.asarray(matrix, dtype=float)
    if k.ndim != 2 or k.shape != (len(outputs), len(inputs)):
        raise ValueError(
            f"{where}: matrix must be {len(outputs)} x {len(inputs)} (outputs x inputs), got shape {k.shape}"
        )
    if not np.all(np.isfinite(k)):
        raise ValueError(f"{where}: matrix has non-finite entries")
    for u in (input_unit, output_unit):
        unit_info(u, where)
    return CompensationGroup(
        name, tuple(inputs), tuple(outputs), k, canonical_unit(input_unit), canonical_unit(output_unit)
    )


def load_compensation(path: str | os.PathLike) -> tuple[CompensationGroup, ...]:
    """Read sensor compensation matrices from TOML or CSV (``docs/measured-data.md``).

    TOML: one ``[groups.<name>]`` table per sensor with ``inputs``, ``outputs``,
    ``input_unit``, ``output_unit`` and ``matrix`` (rows = outputs). CSV: one sensor per
    file, ``# group:``, ``# input_unit:``, ``# output_unit:`` header lines, a row
    ``output,<input 1>,<input 2>,...`` and one row per output.
    """
    path = str(path)
    if path.lower().endswith(".toml"):
        with open(path, "rb") as f:
            data = tomllib.load(f)
        groups = data.get("groups")
        if not groups:
            raise ValueError(f"{path}: needs at least one [groups.<name>] table")
        out = []
        for name, g in groups.items():
            where = f"{path}, [groups.{name}]"
            missing = {"inputs", "outputs", "matrix", "input_unit", "output_unit"} - set(g)
            if missing:
                raise ValueError(f"{where}: missing keys {sorted(missing)}")
            out.append(_group(name, g["inputs"], g["outputs"], g["matrix"], g["input_unit"], g["output_unit"], where))
        return tuple(out)
    if path.lower().endswith(".csv"):
        meta, rows = {}, []
        with open(path, encoding="utf-8") as f:
            for line in f:
                s = line.strip()
                if s.startswith("#"):
                    k, _, v = s[1:].partition(":")
                    meta[k.strip()] = v.strip()
                elif s:
                    rows.append(next(csv.reader([s])))
        for key in ("input_unit", "output_unit"):
            if key not in meta:
                raise ValueError(f"{path}: missing header line '# {key}: <unit>'")
        if len(rows) < 2:
            raise ValueError(f"{path}: needs a header row and at least one matrix row")
        inputs = [c.strip() for c in rows[0][1:]]
        outputs = [r[0].strip() for r in rows[1:]]
        try:
            matrix = [[float(v) for v in r[1:]] for r in rows[1:]]
        except ValueError as err:
            raise ValueError(f"{path}: matrix entry is not a number: {err}") from None
        return (
            _group(
                meta.get("group", os.path.basename(path)),
                inputs,
                outputs,
                matrix,
                meta["input_unit"],
                meta["output_unit"],
                path,
            ),
        )
    raise ValueError(f"{path}: compensation file must be .toml or .csv")


def apply_compensation(run: MeasuredRun, groups: tuple[CompensationGroup, ...]) -> MeasuredRun:
    """Add the corrected channels ``outputs = K @ inputs`` of every group to the run."""
    channels = dict(run.channels)
    for g in groups:
        where = f"{run.source}, compensation group {g.name!r}"
        raw = [run.channel(c) for c in g.inputs]
        _, q_in, _ = unit_info(g.input_unit, where)
        for c in raw:
            if c.quantity != q_in:
                raise UnitError(
                    f"{where}: input channel {c.name!r} is in {c.source_unit!r} "
                    f"({c.quantity}), the matrix expects {g.input_unit!r}"
                )
            if c.values.size != raw[0].values.size or c.sample_rate != raw[0].sample_rate:
                raise ValueError(f"{where}: input channels must share one time base")
        u = np.vstack([c.values for c in raw])
        f = g.matrix_si @ u
        _, q_out, _ = unit_info(g.output_unit, where)
        for name, values in zip(g.outputs, f):
            if name in run.channels:
                raise ValueError(f"{where}: output {name!r} already is a channel of the run")
            channels[name] = replace(
                raw[0], name=name, values=values, unit=SI_UNIT[q_out], quantity=q_out, source_unit=g.output_unit
            )
    return replace(run, channels=channels)


def _intervals(mask: np.ndarray, t: np.ndarray) -> list[tuple[float, float]]:
    """Time intervals of the runs of True in ``mask``."""
    d = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    return [(float(t[a]), float(t[b])) for a, b in zip(starts, ends)]


def _fmt(times: list[tuple[float, float]], n: int = 5) -> str:
    s = ", ".join(f"{a:.4f}-{b:.4f} s" for a, b in times[:n])
    return s + (f" (+{len(times) - n} more)" if len(times) > n else "")


def find_nans(ch: Channel) -> DataIssue | None:
    """A ``"nan"`` issue listing where ``ch`` holds NaN (or inf), else ``None``."""
    bad = ~np.isfinite(ch.values)
    if not bad.any():
        return None
    times = _intervals(bad, ch.time)
    return DataIssue(
        "nan", ch.name, f"channel {ch.name!r}: {int(bad.sum())} NaN/inf samples at {_fmt(times)}", tuple(times)
    )


def fill_nans(ch: Channel) -> Channel:
    """Replace non-finite samples by linear interpolation in time."""
    bad = ~np.isfinite(ch.values)
    if bad.all():
        raise ValueError(f"channel {ch.name!r} holds no finite sample")
    t = ch.time
    v = ch.values.copy()
    v[bad] = np.interp(t[bad], t[~bad], v[~bad])
    return replace(ch, values=v)


def find_clipping(ch: Channel, min_fraction: float = 1e-4, min_count: int = 4) -> DataIssue | None:
    """Clipping: many samples sitting exactly at the channel's max or min value.

    A continuous signal reaches its extreme value once (noise makes ties improbable); an
    amplifier or ADC at its limit holds it for many samples (flat tops, single samples at
    high frequencies). Flagged when at least ``max(min_count, min_fraction * n)`` samples
    equal the max or the min (quantized data reach the extreme code a few times only).
    A constant channel is flagged too.
    """
    x = ch.values
    finite = np.isfinite(x)
    if finite.sum() < min_count:
        return None
    lo, hi = float(np.min(x[finite])), float(np.max(x[finite]))
    t = ch.time
    if hi == lo:
        return DataIssue(
            "clipping", ch.name, f"channel {ch.name!r} is constant ({lo:g} {ch.unit})", ((float(t[0]), float(t[-1])),)
        )
    at_hi, at_lo = x == hi, x == lo
    need = max(min_count, int(np.ceil(min_fraction * x.size)))
    sides = [(name, m) for name, m in (("max", at_hi), ("min", at_lo)) if m.sum() >= need]
    if not sides:
        return None
    mask = np.zeros(x.size, bool)
    for _, m in sides:
        mask |= m
    # merge clipped samples closer than 0.01 s into one interval for the message
    idx = np.flatnonzero(mask)
    breaks = np.flatnonzero(np.diff(t[idx]) > 0.01)
    first = np.concatenate(([0], breaks + 1))
    last = np.concatenate((breaks, [idx.size - 1]))
    times = [(float(t[idx[a]]), float(t[idx[b]])) for a, b in zip(first, last)]
    n = int(mask.sum())
    where = " and ".join(f"{name} {hi if name == 'max' else lo:g} {ch.unit}" for name, _ in sides)
    return DataIssue(
        "clipping",
        ch.name,
        f"channel {ch.name!r} clipped: {n} samples ({100 * n / x.size:.2f} %) at its {where}, at {_fmt(times)}",
        tuple(times),
    )


def detect_pulses(ch: Channel, hysteresis: float = 0.2) -> np.ndarray:
    """Pulse times [s] of a tacho signal: rising crossings of the mid level.

    The mid level is halfway between the 1st and 99th percentiles; a crossing counts only
    after the signal fell below ``mid - hysteresis * range / 2`` (so noise on an edge does
    not double-count). The crossing time is interpolated linearly between the two samples.
    """
    x = ch.values
    lo, hi = np.percentile(x, [1, 99])
    mid, h = 0.5 * (lo + hi), 0.5 * hysteresis * (hi - lo)
    cand = np.flatnonzero((x[:-1] < mid) & (x[1:] >= mid))
    if cand.size == 0:
        return np.empty(0)
    # armed: the signal went below mid - h since the previous candidate
    seg_min = np.minimum.reduceat(x, np.concatenate(([0], cand[:-1] + 1)))
    cand = cand[seg_min < mid - h]
    t = ch.time
    frac = (mid - x[cand]) / (x[cand + 1] - x[cand])
    return t[cand] + frac * (t[cand + 1] - t[cand])


def check_pulses(pulse_times: np.ndarray, pulses_per_rev: int, channel: str) -> tuple[np.ndarray, DataIssue | None]:
    """Find and bridge missing tacho pulses.

    An interval longer than :data:`GAP_FACTOR` times the median of the intervals within one
    revolution around it (a local median, because a run-up changes the interval several
    times over) is a gap; ``round(gap / median) - 1`` pulses are inserted at equal spacing,
    so the pulse count and thus the angle stay right.

    Returns
    -------
    pulse_times : ndarray
        With the bridged pulses.
    issue : DataIssue or None
    """
    p = np.asarray(pulse_times, dtype=float)
    if p.size < 4:
        raise ValueError(f"tacho channel {channel!r}: {p.size} pulses found; need >= 4")
    d = np.diff(p)
    med = median_filter(d, size=2 * pulses_per_rev + 1, mode="nearest")
    gaps = np.flatnonzero(d > GAP_FACTOR * med)
    if gaps.size == 0:
        return p, None
    pieces, last, times, n_missing = [], 0, [], 0
    for i in gaps:
        m = max(int(round(d[i] / med[i])) - 1, 1)
        pieces.append(p[last : i + 1])
        pieces.append(p[i] + d[i] * np.arange(1, m + 1) / (m + 1))
        last = i + 1
        times.append((float(p[i]), float(p[i + 1])))
        n_missing += m
    pieces.append(p[last:])
    issue = DataIssue(
        "missing_pulses",
        channel,
        f"tacho {channel!r}: about {n_missing} missing pulses in {len(times)} "
        f"gaps (interval > {GAP_FACTOR} x local median) at {_fmt(times)}; "
        "bridged by equal spacing",
        tuple(times),
    )
    return np.concatenate(pieces), issue


@dataclass(frozen=True)
class ConditionedRun:
    """Measured signals ready for comparison: SI, compensated, on one uniform time base.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Uniform sample times [s].
    sample_rate : float
        [Hz].
    signals : dict of str to ndarray
        By :attr:`MapEntry.label` (e.g. ``"bearing B1 Fx"``), SI values in gearbox axes.
    entries : dict of str to MapEntry
    quantities : dict of str to str
        "force", "acceleration" or "velocity" per label.
    angle : ndarray, shape (n,)
        Angle of the tacho shaft [rad].
    shaft : str
    issues : list of DataIssue
    source : str
    """

    time: np.ndarray
    sample_rate: float
    signals: dict[str, np.ndarray]
    entries: dict[str, MapEntry]
    quantities: dict[str, str]
    angle: np.ndarray
    shaft: str
    issues: list[DataIssue] = field(default_factory=list)
    source: str = ""

    @property
    def speed(self) -> np.ndarray:
        """Shaft speed [rad/s] (derivative of the angle)."""
        return np.gradient(self.angle, self.time)


def _resample(x: np.ndarray, fs: float, target: float) -> np.ndarray:
    r = Fraction(target / fs).limit_denominator(1000)
    if abs(float(r) - target / fs) > 1e-9 * target / fs:
        raise ValueError(f"resample_to {target} Hz is not a ratio p/q (q <= 1000) of the sample rate {fs} Hz")
    return resample_poly(x, r.numerator, r.denominator)


def condition(
    run: MeasuredRun,
    cmap: ChannelMap,
    compensation: tuple[CompensationGroup, ...] = (),
    fill_nan: str | None = None,
    remove_offset: bool = False,
    resample_to: float | None = None,
) -> ConditionedRun:
    """Apply checks, compensation, map, offset removal, resampling and the tacho.

    Parameters
    ----------
    run : MeasuredRun
    cmap : ChannelMap
    compensation : tuple of CompensationGroup
    fill_nan : {None, "interpolate"}
        ``None`` refuses channels with NaNs (ValueError listing where), "interpolate"
        fills them linearly and reports a "nan" issue.
    remove_offset : bool
        Subtract each mapped signal's mean (e.g. the static preload of a force ring).
    resample_to : float, optional
        Target sample rate [Hz] (``scipy.signal.resample_poly``, anti-alias FIR).
    """
    if fill_nan not in (None, "interpolate"):
        raise ValueError(f"fill_nan must be None or 'interpolate', got {fill_nan!r}")
    issues: list[DataIssue] = []
    outputs = {o: g for g in compensation for o in g.outputs}
    raw_names = []
    for e in cmap.entries:
        raw_names += list(outputs[e.channel].inputs) if e.channel in outputs else [e.channel]
    tacho = cmap.tacho
    tacho_name = tacho.pulse_channel or tacho.speed_channel
    pulses_given = tacho_name in run.pulse_times
    if not pulses_given:
        raw_names.append(tacho_name)
    channels = dict(run.channels)
    for name in dict.fromkeys(raw_names):
        ch = run.channel(name)
        nan = find_nans(ch)
        if nan is not None:
            if fill_nan is None:
                raise ValueError(f"{run.source}: {nan.message}; refused (set fill_nan='interpolate' to fill them)")
            issues.append(replace(nan, message=nan.message + "; filled by linear interpolation"))
            channels[name] = ch = fill_nans(ch)
        if name != tacho_name:
            clip = find_clipping(ch)
            if clip is not None:
                issues.append(clip)
    run = apply_compensation(replace(run, channels=channels), compensation)

    signals, entries, quantities, ref = {}, {}, {}, None
    for e in cmap.entries:
        ch = run.channel(e.channel)
        where = f"{run.source}, channel {e.channel!r}"
        _, q_map, _ = unit_info(e.unit, f"{cmap.source}, [channels.{e.channel}]")
        if ch.quantity != q_map:
            raise UnitError(
                f"{where}: unit {ch.source_unit!r} is a {ch.quantity} unit, but "
                f"the map ({cmap.source}) maps it to {e.label} as "
                f"{e.unit!r} ({q_map})"
            )
        if ch.source_unit != canonical_unit(e.unit):
            raise UnitError(f"{where}: the file gives unit {ch.source_unit!r}, the map ({cmap.source}) says {e.unit!r}")
        if ch.sample_rate is None:
            raise ValueError(f"{where}: non-uniform sample times; measured channels must be uniformly sampled")
        if ref is None:
            ref = ch
        elif ch.sample_rate != ref.sample_rate or ch.values.size != ref.values.size or ch.t0 != ref.t0:
            raise ValueError(f"{where}: time base differs from channel {ref.name!r}")
        x = e.sign * e.calibration * ch.values
        if remove_offset:
            x = x - np.mean(x)
        signals[e.label], entries[e.label], quantities[e.label] = x, e, ch.quantity
    fs, t = float(ref.sample_rate), ref.time

    if tacho.pulse_channel:
        if pulses_given:
            pulses = np.asarray(run.pulse_times[tacho_name], dtype=float)
        else:
            pulses = detect_pulses(run.channel(tacho_name))
        pulses, gap = check_pulses(pulses, tacho.pulses_per_rev, tacho_name)
        if gap is not None:
            issues.append(gap)
    else:
        sp = run.channel(tacho.speed_channel)
        if sp.quantity != "speed":
            raise UnitError(
                f"{run.source}, channel {sp.name!r}: unit {sp.source_unit!r} is not a speed unit (rpm, rad/s, Hz)"
            )
    if resample_to is not None:
        signals = {k: _resample(v, fs, resample_to) for k, v in signals.items()}
        fs = float(resample_to)
        t = ref.t0 + np.arange(next(iter(signals.values())).size) / fs
    if tacho.pulse_channel:
        keep = (t >= pulses[0]) & (t <= pulses[-1])
        t = t[keep]
        signals = {k: v[keep] for k, v in signals.items()}
        angle = angle_from_tacho(pulses, tacho.pulses_per_rev, t)
    else:
        w = np.interp(t, sp.time, sp.values)
        angle = np.concatenate(([0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(t))))
        if np.any(np.diff(angle) <= 0):
            raise ValueError(f"{run.source}, channel {sp.name!r}: speed must stay > 0")
    return ConditionedRun(t, fs, signals, entries, quantities, angle, tacho.shaft, issues, run.source)
