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
    """Mass properties of a shaft with its gears, disks and clutch packs as rigid parts.

    Gears are annular discs from their bore (or the shaft's seat diameter) to the reference
    diameter over the face width; disks are their given mass and inertias (or their annulus); clutch
    packs are point masses with their polar inertia.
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
    for d in model.disks_on(shaft.name):
        m, polar, diametral = disk_properties(model, d)
        pieces.append((m, d.axial_position, polar, diametral))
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


def disk_properties(model: GearboxModel, disk) -> tuple[float, float, float]:
    """Mass [kg], polar and diametral inertia about its centre [kg m^2] of a model disk: as given, or of its
    annulus (outer_diameter, bore or the shaft's diameter, thickness, material).

    Examples
    --------
    A 200 mm steel disk, 20 mm thick on a 40 mm shaft: m = rho pi (R^2 - r^2) t, J_p = m (R^2 + r^2) / 2,
    J_d = m (3 (R^2 + r^2) + t^2) / 12:

    >>> from mbs_gearbox.model import from_dict
    >>> m = from_dict({"meta": {"name": "r"}, "shafts": [{"name": "s", "position": [0, 0, 0],
    ...     "segments": [{"length": 0.5, "diameter": 0.04}]}],
    ...     "disks": [{"name": "d", "shaft": "s", "axial_position": 0.25, "outer_diameter": 0.2, "thickness": 0.02}],
    ...     "bearings": [{"name": "b", "shaft": "s", "axial_position": 0.01, "type": "linear", "bore": 0.04,
    ...                   "outer_diameter": 0.06, "width": 0.01, "radial_stiffness": 1e8}],
    ...     "drive": {"shaft": "s", "speed_rpm": 1000.0}, "load": {"shaft": "s", "torque": 0.0}})
    >>> [round(x, 6) for x in disk_properties(m, m.disks[0])]
    [4.735008, 0.024622, 0.012469]
    """
    if disk.mass > 0:
        return disk.mass, disk.polar_inertia, disk.diametral_inertia
    r_out = disk.outer_diameter / 2
    r_in = (disk.bore or model.shaft(disk.shaft).diameter_at(disk.axial_position)) / 2
    if not r_out > r_in:
        raise ValueError(
            f"disks: disk {disk.name!r} has an outer diameter ({2 * r_out} m) not larger than its bore ({2 * r_in} m)"
        )
    t = disk.thickness
    m = model.material(disk.material).density * math.pi * (r_out**2 - r_in**2) * t
    polar, diametral = _cylinder(m, r_out, r_in, t)
    return m, polar, diametral
