"""Rigid mass properties of the shafts and of the gears on them (gearbox frame, no engine).

A shaft's rigid body is its stepped cylinder plus every gear (an annular disc from its bore, or the shaft's
seat diameter, to the reference diameter over the face width) and every clutch pack on it. A gear on a
flexible shaft is its own rigid body with the same disc (:func:`gear_disc`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model import GearboxModel, Shaft


@dataclass(frozen=True)
class MassProperties:
    """Rigid mass properties of a shaft with everything on it, in the gearbox frame.

    Attributes
    ----------
    mass : float
        [kg]
    centre : ndarray (3,)
        Centre of mass [m].
    inertia : ndarray (3, 3)
        Inertia tensor about the centre of mass [kg m^2].
    polar : float
        Moment of inertia about the shaft axis [kg m^2].
    """

    mass: float
    centre: np.ndarray
    inertia: np.ndarray
    polar: float


def _cylinder(mass: float, r_out: float, r_in: float, length: float) -> tuple[float, float]:
    """Polar and transverse (about the centre) moments of inertia of a hollow cylinder."""
    polar = 0.5 * mass * (r_out**2 + r_in**2)
    transverse = mass * (3.0 * (r_out**2 + r_in**2) + length**2) / 12.0
    return polar, transverse


def shaft_mass_properties(model: GearboxModel, shaft: Shaft) -> MassProperties:
    """Mass properties of a shaft with its gears and clutch packs as rigid parts.

    Gears are annular discs from their bore (or the shaft's seat diameter) to the reference
    diameter over the face width; clutch packs are point masses with their polar inertia.
    """
    e = np.asarray(shaft.direction)
    pieces: list[tuple[float, float, float, float]] = []  # mass, station, polar, transverse
    rho = model.material(shaft.material).density
    s = 0.0
    for seg in shaft.segments:
        m = rho * math.pi / 4 * (seg.diameter**2 - seg.bore**2) * seg.length
        pieces.append((m, s + seg.length / 2, *_cylinder(m, seg.diameter / 2, seg.bore / 2, seg.length)))
        s += seg.length
    for g in model.gears_on(shaft.name):
        r_out = g.reference_diameter / 2
        r_in = (g.bore or shaft.diameter_at(g.axial_position)) / 2
        if r_out <= r_in:
            continue
        m = model.material(g.material).density * math.pi * (r_out**2 - r_in**2) * g.face_width
        pieces.append((m, g.axial_position, *_cylinder(m, r_out, r_in, g.face_width)))
    for c in model.clutches:
        if c.shaft == shaft.name and c.pack_mass > 0:
            pieces.append((c.pack_mass, c.axial_position, c.pack_inertia if c.engaged else 0.0, 0.5 * c.pack_inertia))
    mass = sum(p[0] for p in pieces)
    station = sum(p[0] * p[1] for p in pieces) / mass
    polar = sum(p[2] for p in pieces) + rigid_rotor_inertia(model, shaft.name)
    transverse = sum(p[3] + p[0] * (p[1] - station) ** 2 for p in pieces)
    inertia = transverse * (np.eye(3) - np.outer(e, e)) + polar * np.outer(e, e)
    return MassProperties(mass, shaft.point(station), inertia, polar)


def gear_disc(model: GearboxModel, gear) -> tuple[float, float, float]:
    """Mass [kg], polar and transverse inertia about the gear centre [kg m^2] of a gear as an annular
    disc from its bore (or the shaft's seat diameter) to the reference diameter over the face width."""
    shaft = model.shaft(gear.shaft)
    r_out = gear.reference_diameter / 2
    r_in = (gear.bore or shaft.diameter_at(gear.axial_position)) / 2
    if not r_out > r_in:
        raise ValueError(
            f"gears: gear {gear.name!r} on flexible shaft {shaft.name!r} has a reference diameter "
            f"({2 * r_out} m) not larger than its bore ({2 * r_in} m): no disc to model"
        )
    b = gear.face_width
    m = model.material(gear.material).density * math.pi * (r_out**2 - r_in**2) * b
    return m, 0.5 * m * (r_out**2 + r_in**2), m * (3 * (r_out**2 + r_in**2) + b**2) / 12


def rigid_rotor_inertia(model: GearboxModel, shaft: str) -> float:
    """Polar inertia of a motor rotor or load machine rigidly on ``shaft`` (coupling stiffness 0) [kg m^2]."""
    d, ld = model.drive, model.load
    j = 0.0
    if d.kind == "motor" and d.coupling_stiffness == 0.0 and d.shaft == shaft:
        j += d.motor_inertia
    if ld.coupling_stiffness == 0.0 and ld.shaft == shaft:
        j += ld.machine_inertia
    return j
