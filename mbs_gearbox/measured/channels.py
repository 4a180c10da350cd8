"""Measured runs (channels in SI units) and the channel map that ties them to the model.

A :class:`MeasuredRun` holds what an importer read: channels already converted to SI with
their original unit kept for the record. A :class:`ChannelMap` (a TOML file, format in
``docs/measured-data.md``) says which measured channel is which model item: a bearing force
direction (``Fx``/``Fy``/``Fz`` in gearbox coordinates, as in ``/bearing/<name>/force``) or a
housing point direction (``x``/``y``/``z``), with a sign, a calibration factor and the unit
the file must carry; and where the shaft angle comes from (tacho pulses or a speed channel).
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass, field

import numpy as np

from .units import SI_UNIT, UnitError, require_quantity, unit_info


@dataclass(frozen=True)
class Channel:
    """One measured signal in SI units.

    Attributes
    ----------
    name : str
    values : ndarray, shape (n,)
        Values in ``unit`` (SI).
    unit : str
        SI unit of ``values`` (e.g. "N", "m/s^2", "V").
    quantity : str
        "force", "acceleration", "velocity", "voltage", "bridge", "speed", ...
    source_unit : str
        Unit the file gave (e.g. "kN"), kept to document the import.
    sample_rate : float or None
        Uniform rate [Hz]; ``None`` when ``time_s`` holds explicit times.
    t0 : float
        Time of the first sample [s] (uniform case).
    time_s : ndarray or None
        Explicit sample times [s].
    """

    name: str
    values: np.ndarray
    unit: str
    quantity: str
    source_unit: str
    sample_rate: float | None = None
    t0: float = 0.0
    time_s: np.ndarray | None = None

    def __post_init__(self) -> None:
        if (self.sample_rate is None) == (self.time_s is None):
            raise ValueError(f"channel {self.name!r}: give exactly one of sample_rate and time_s")
        if self.sample_rate is not None and not self.sample_rate > 0:
            raise ValueError(f"channel {self.name!r}: sample_rate must be > 0 Hz, got {self.sample_rate}")
        if self.time_s is not None and self.time_s.shape != self.values.shape:
            raise ValueError(
                f"channel {self.name!r}: time_s {self.time_s.shape} and values {self.values.shape} differ in shape"
            )

    @property
    def time(self) -> np.ndarray:
        """Sample times [s]."""
        if self.time_s is not None:
            return self.time_s
        return self.t0 + np.arange(self.values.size) / self.sample_rate

    @classmethod
    def from_file_unit(cls, name: str, values: np.ndarray, unit: str, where: str, **timing: object) -> "Channel":
        """Build a channel from values in a file unit, converting them to SI."""
        u, quantity, factor = unit_info(unit, f"{where}, channel {name!r}")
        return cls(name, np.asarray(values, dtype=float) * factor, SI_UNIT[quantity], quantity, u, **timing)


@dataclass(frozen=True)
class MeasuredRun:
    """Channels read from one measurement file.

    Attributes
    ----------
    channels : dict of str to Channel
    source : str
        File the run was read from (for messages).
    metadata : dict of str to str
        Header keys of the file (CSV ``# key: value`` lines, UFF ID lines, MCAP metadata).
    pulse_times : dict of str to ndarray
        Tacho pulse times [s] given directly by the file, by channel name (optional; a
        tacho *signal* is an ordinary channel and is turned into pulses by conditioning).
    """

    channels: dict[str, Channel]
    source: str
    metadata: dict[str, str] = field(default_factory=dict)
    pulse_times: dict[str, np.ndarray] = field(default_factory=dict)

    def channel(self, name: str) -> Channel:
        """Channel by name; the error lists the channels present."""
        try:
            return self.channels[name]
        except KeyError:
            raise ValueError(
                f"{self.source}: no channel {name!r}; channels present: {', '.join(self.channels) or 'none'}"
            ) from None


BEARING_DIRECTIONS = ("Fx", "Fy", "Fz")
POINT_DIRECTIONS = ("x", "y", "z")


@dataclass(frozen=True)
class MapEntry:
    """A measured channel and the model item it measures.

    Attributes
    ----------
    channel : str
        Channel name in the measured file (or a compensation output).
    kind : {"bearing", "point"}
    item : str
        Bearing name or housing point name of the model.
    direction : str
        "Fx"/"Fy"/"Fz" for bearings, "x"/"y"/"z" for points (gearbox coordinates).
    sign : float
        +1 or -1: sensor axis to gearbox axis.
    calibration : float
        Factor applied to the SI values (corrects the sensor sensitivity).
    unit : str
        Unit the file must give this channel (checked at import).
    """

    channel: str
    kind: str
    item: str
    direction: str
    sign: float = 1.0
    calibration: float = 1.0
    unit: str = ""

    @property
    def label(self) -> str:
        """E.g. ``"bearing B1 Fx"``."""
        return f"{self.kind} {self.item} {self.direction}"


@dataclass(frozen=True)
class TachoSpec:
    """Where the shaft angle of a measurement comes from.

    Exactly one of ``pulse_channel`` (tacho signal or pulse times, ``pulses_per_rev``
    pulses per revolution) and ``speed_channel`` (a speed signal in rpm, rad/s or Hz) is set.
    ``shaft`` names the model shaft it sits on.
    """

    shaft: str
    pulse_channel: str | None = None
    pulses_per_rev: int = 1
    speed_channel: str | None = None


@dataclass(frozen=True)
class ChannelMap:
    """Channel map: entries, tacho and the orders to compare.

    Attributes
    ----------
    entries : tuple of MapEntry
    tacho : TachoSpec
    orders : tuple of float
        Orders of the tacho shaft to compare; empty -> the mesh orders of the simulation's
        gearbox record and their second harmonics.
    source : str
    """

    entries: tuple[MapEntry, ...]
    tacho: TachoSpec
    orders: tuple[float, ...] = ()
    source: str = ""


def _req(table: dict, key: str, where: str, kind: type | tuple[type, ...]) -> object:
    if key not in table:
        raise ValueError(f"{where}: missing key {key!r}")
    v = table[key]
    if not isinstance(v, kind) or isinstance(v, bool):
        raise ValueError(f"{where}: key {key!r} must be {kind}, got {v!r}")
    return v


def parse_channel_map(data: dict, source: str = "<map>") -> ChannelMap:
    """Channel map from a parsed TOML table (see :func:`load_channel_map`)."""
    known = {"channels", "tacho", "speed", "compare"}
    extra = set(data) - known
    if extra:
        raise ValueError(f"{source}: unknown top-level keys {sorted(extra)}; allowed: {sorted(known)}")
    chans = data.get("channels", {})
    if not chans:
        raise ValueError(f"{source}: [channels] must map at least one measured channel")
    entries = []
    for name, t in chans.items():
        where = f"{source}, [channels.{name}]"
        has_b, has_p = "bearing" in t, "point" in t
        if has_b == has_p:
            raise ValueError(f"{where}: give exactly one of 'bearing' and 'point'")
        kind = "bearing" if has_b else "point"
        direction = _req(t, "direction", where, str)
        allowed = BEARING_DIRECTIONS if has_b else POINT_DIRECTIONS
        if direction not in allowed:
            raise ValueError(f"{where}: direction must be one of {allowed}, got {direction!r}")
        sign = float(t.get("sign", 1))
        if sign not in (1.0, -1.0):
            raise ValueError(f"{where}: sign must be +1 or -1, got {sign}")
        cal = float(t.get("calibration", 1.0))
        if not np.isfinite(cal) or cal == 0:
            raise ValueError(f"{where}: calibration must be a finite non-zero factor, got {cal}")
        unit = _req(t, "unit", where, str)
        need = ("force",) if has_b else ("acceleration", "velocity")
        try:
            require_quantity(unit, need, where)
        except UnitError as err:
            raise UnitError(str(err)) from None
        bad = set(t) - {"bearing", "point", "direction", "sign", "calibration", "unit"}
        if bad:
            raise ValueError(f"{where}: unknown keys {sorted(bad)}")
        entries.append(MapEntry(name, kind, str(t[kind]), direction, sign, cal, unit))
    if ("tacho" in data) == ("speed" in data):
        raise ValueError(f"{source}: give exactly one of [tacho] and [speed]")
    if "tacho" in data:
        t = data["tacho"]
        where = f"{source}, [tacho]"
        ppr = _req(t, "pulses_per_rev", where, int)
        if ppr < 1:
            raise ValueError(f"{where}: pulses_per_rev must be >= 1, got {ppr}")
        tacho = TachoSpec(_req(t, "shaft", where, str), _req(t, "channel", where, str), ppr)
    else:
        t = data["speed"]
        where = f"{source}, [speed]"
        tacho = TachoSpec(_req(t, "shaft", where, str), speed_channel=_req(t, "channel", where, str))
    orders = tuple(float(k) for k in data.get("compare", {}).get("orders", ()))
    if any(k <= 0 for k in orders):
        raise ValueError(f"{source}, [compare]: orders must be > 0, got {orders}")
    return ChannelMap(tuple(entries), tacho, orders, source)


def load_channel_map(path: str | os.PathLike) -> ChannelMap:
    """Read a channel map TOML file (format: ``docs/measured-data.md``).

    Examples
    --------
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "map.toml")
    >>> _ = open(p, "w").write('''
    ... [tacho]
    ... channel = "tacho"
    ... pulses_per_rev = 21
    ... shaft = "input"
    ... [channels.B1_Fx]
    ... bearing = "B1"
    ... direction = "Fx"
    ... unit = "kN"
    ... ''')
    >>> m = load_channel_map(p)
    >>> m.entries[0].label, m.tacho.pulses_per_rev
    ('bearing B1 Fx', 21)
    """
    with open(path, "rb") as f:
        try:
            data = tomllib.load(f)
        except tomllib.TOMLDecodeError as err:
            raise ValueError(f"{path}: not valid TOML: {err}") from None
    return parse_channel_map(data, str(path))
