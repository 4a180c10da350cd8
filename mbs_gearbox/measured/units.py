"""Explicit table of the measurement units accepted at import, and their SI factors.

Only the units listed here are accepted; anything else is an error naming the file, the
channel and the unit, so a channel never enters the comparison with a guessed scale.
``mV/V`` (bridge output per volt of excitation) is listed because strain-gauge force rings
are calibrated in it (their compensation matrix is in kN per mV/V).
"""

from __future__ import annotations

import numpy as np

G_STANDARD = 9.80665  # m/s^2, standard gravity (CGPM 1901), the meaning of "g" on accelerometers

#: unit -> (quantity, factor to the SI unit of that quantity)
UNITS: dict[str, tuple[str, float]] = {
    "N": ("force", 1.0),
    "kN": ("force", 1e3),
    "mN": ("force", 1e-3),
    "V": ("voltage", 1.0),
    "mV": ("voltage", 1e-3),
    "mV/V": ("bridge", 1e-3),
    "V/V": ("bridge", 1.0),
    "m/s^2": ("acceleration", 1.0),
    "g": ("acceleration", G_STANDARD),
    "m/s": ("velocity", 1.0),
    "mm/s": ("velocity", 1e-3),
    "rad/s": ("speed", 1.0),
    "rpm": ("speed", 2.0 * np.pi / 60.0),
    "Hz": ("speed", 2.0 * np.pi),
    "s": ("time", 1.0),
    "rad": ("angle", 1.0),
}

#: spellings seen in files -> the canonical name above
ALIASES = {
    "m/s2": "m/s^2",
    "m/s²": "m/s^2",
    "m/s**2": "m/s^2",
    "1/min": "rpm",
    "rev/min": "rpm",
    "mv": "mV",
    "mv/v": "mV/V",
    "kn": "kN",
    "n": "N",
    "v": "V",
}

#: SI unit of each quantity
SI_UNIT = {
    "force": "N",
    "voltage": "V",
    "bridge": "V/V",
    "acceleration": "m/s^2",
    "velocity": "m/s",
    "speed": "rad/s",
    "time": "s",
    "angle": "rad",
}


class UnitError(ValueError):
    """A unit that is unknown or does not fit the quantity of a channel."""


def canonical_unit(unit: str) -> str | None:
    """Canonical spelling of ``unit`` or ``None`` when it is not in :data:`UNITS`.

    >>> canonical_unit("m/s2"), canonical_unit("kN"), canonical_unit("furlong")
    ('m/s^2', 'kN', None)
    """
    u = unit.strip()
    if u in UNITS:
        return u
    return ALIASES.get(u, ALIASES.get(u.lower()))


def unit_info(unit: str, where: str) -> tuple[str, str, float]:
    """``(canonical unit, quantity, SI factor)``; ``where`` names file and channel for errors.

    >>> unit_info("g", "a.csv, channel A1")[1:]
    ('acceleration', 9.80665)
    """
    u = canonical_unit(unit)
    if u is None:
        raise UnitError(f"{where}: unknown unit {unit!r}; allowed units: {', '.join(UNITS)}")
    quantity, factor = UNITS[u]
    return u, quantity, factor


def require_quantity(unit: str, quantity: str | tuple[str, ...], where: str) -> None:
    """Raise :class:`UnitError` unless ``unit`` measures ``quantity``."""
    allowed = (quantity,) if isinstance(quantity, str) else quantity
    _, q, _ = unit_info(unit, where)
    if q not in allowed:
        raise UnitError(f"{where}: unit {unit!r} is a {q} unit, but a {' or '.join(allowed)} is needed here")
