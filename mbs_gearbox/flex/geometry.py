"""Parametric solid geometry of flexible parts: housing box and stepped shaft (SI units).

All classes are frozen dataclasses validated on construction; bad values raise ``ValueError``
naming the parameter and its allowed range.

Example
-------
>>> from mbs_gearbox.flex.geometry import Material, plate_bending_wavelength
>>> steel = Material(2.1e11, 0.3, 7850.0)
>>> round(plate_bending_wavelength(steel, 0.008, 3000.0), 3)
0.162
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

#: default highest frequency of interest for the element-size rule (Hz)
DEFAULT_F_MAX = 3000.0
#: elements per bending wavelength of the default element size
ELEMENTS_PER_WAVELENGTH = 6


def _positive(name: str, value: float) -> float:
    value = float(value)
    if not (value > 0.0 and math.isfinite(value)):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return value


def _vector3(name: str, value: Sequence[float]) -> tuple[float, float, float]:
    v = np.asarray(value, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be 3 finite numbers (x, y, z) in m, got {value!r}")
    return (float(v[0]), float(v[1]), float(v[2]))


def _unit3(name: str, value: Sequence[float]) -> tuple[float, float, float]:
    v = np.asarray(_vector3(name, value))
    n = np.linalg.norm(v)
    if abs(n - 1.0) > 1e-6:
        raise ValueError(f"{name} must be a unit vector (|v| = 1 +- 1e-6), got |v| = {n:.6g}")
    return (float(v[0]), float(v[1]), float(v[2]))


def _name(param: str, value: str) -> str:
    if not isinstance(value, str) or not value or not value.replace("_", "").replace("-", "").isalnum():
        raise ValueError(f"{param} must be a non-empty string of letters, digits, '_' or '-', got {value!r}")
    return value


@dataclass(frozen=True)
class Material:
    """Linear elastic isotropic material.

    Parameters
    ----------
    youngs_modulus : float
        E in Pa, > 0.
    poissons_ratio : float
        nu, in the open interval (-1, 0.5).
    density : float
        rho in kg/m^3, > 0.
    """

    youngs_modulus: float
    poissons_ratio: float
    density: float

    def __post_init__(self) -> None:
        _positive("youngs_modulus", self.youngs_modulus)
        _positive("density", self.density)
        nu = float(self.poissons_ratio)
        if not (-1.0 < nu < 0.5):
            raise ValueError(f"poissons_ratio must lie in the open interval (-1, 0.5), got {nu!r}")


def plate_bending_wavelength(material: Material, thickness: float, frequency: float) -> float:
    """Bending wavelength of a thin plate (Kirchhoff), m.

    lambda = 2 pi (E t^2 / (12 rho (1 - nu^2)))^(1/4) / sqrt(omega)
    (Cremer, Heckl, Petersson, Structure-Borne Sound, 2005, ch. 3).
    """
    _positive("thickness", thickness)
    _positive("frequency", frequency)
    e, nu, rho = material.youngs_modulus, material.poissons_ratio, material.density
    omega = 2.0 * math.pi * frequency
    return 2.0 * math.pi * (e * thickness**2 / (12.0 * rho * (1.0 - nu**2))) ** 0.25 / math.sqrt(omega)


def beam_bending_wavelength(
    material: Material, outer_diameter: float, inner_diameter: float, frequency: float
) -> float:
    """Bending wavelength of an Euler-Bernoulli tube, m: 2 pi (E I / (rho A))^(1/4) / sqrt(omega)."""
    area = math.pi / 4 * (outer_diameter**2 - inner_diameter**2)
    inertia = math.pi / 64 * (outer_diameter**4 - inner_diameter**4)
    omega = 2.0 * math.pi * _positive("frequency", frequency)
    return 2.0 * math.pi * (material.youngs_modulus * inertia / (material.density * area)) ** 0.25 / math.sqrt(omega)


def element_size_for_wavelength(wavelength: float, h_min: float, h_max: float) -> float:
    """Element size giving ``ELEMENTS_PER_WAVELENGTH`` per wavelength, clipped to [h_min, h_max].

    h_min caps the cost (finer meshes cost more than the accuracy they add at the
    wall-thickness scale); h_max keeps the shape resolved.
    """
    return float(min(max(wavelength / ELEMENTS_PER_WAVELENGTH, h_min), h_max))


@dataclass(frozen=True)
class Bore:
    """Bearing bore with its boss.

    Parameters
    ----------
    name : str
        Interface name (the bore face is named ``bore_<name>``).
    centre : (3,) floats
        Centre of the bearing seat, m (housing frame, box centred at the origin).
    axis : (3,) floats
        Unit vector of the bore axis.
    bore_diameter, boss_diameter, boss_length : float
        m; boss_diameter > bore_diameter.
    """

    name: str
    centre: tuple[float, float, float]
    axis: tuple[float, float, float]
    bore_diameter: float
    boss_diameter: float
    boss_length: float

    def __post_init__(self) -> None:
        _name("Bore.name", self.name)
        object.__setattr__(self, "centre", _vector3("Bore.centre", self.centre))
        object.__setattr__(self, "axis", _unit3("Bore.axis", self.axis))
        _positive("Bore.bore_diameter", self.bore_diameter)
        _positive("Bore.boss_length", self.boss_length)
        if not self.boss_diameter > self.bore_diameter:
            raise ValueError(
                f"Bore.boss_diameter must be > bore_diameter ({self.bore_diameter} m), got {self.boss_diameter!r}"
            )

    @property
    def face_name(self) -> str:
        return f"bore_{self.name}"


@dataclass(frozen=True)
class Mount:
    """Mount pad on the housing: a 'foot' (square pad of side ``size``) or a 'bolt' (round boss of
    diameter ``size``). ``position`` is the centre of the contact face; the pad grows from the
    nearest box face out to that point (height >= size/4)."""

    name: str
    position: tuple[float, float, float]
    kind: str
    size: float

    def __post_init__(self) -> None:
        _name("Mount.name", self.name)
        object.__setattr__(self, "position", _vector3("Mount.position", self.position))
        if self.kind not in ("foot", "bolt"):
            raise ValueError(f"Mount.kind must be 'foot' or 'bolt', got {self.kind!r}")
        _positive("Mount.size", self.size)

    @property
    def face_name(self) -> str:
        return f"mount_{self.name}"


@dataclass(frozen=True)
class Rib:
    """Straight stiffening rib on an outer face: from ``start`` to ``end`` (on the face), growing
    ``height`` along the unit ``normal`` (outward normal of that face), ``thickness`` wide."""

    start: tuple[float, float, float]
    end: tuple[float, float, float]
    normal: tuple[float, float, float]
    height: float
    thickness: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _vector3("Rib.start", self.start))
        object.__setattr__(self, "end", _vector3("Rib.end", self.end))
        object.__setattr__(self, "normal", _unit3("Rib.normal", self.normal))
        _positive("Rib.height", self.height)
        _positive("Rib.thickness", self.thickness)
        d = np.subtract(self.end, self.start)
        if np.linalg.norm(d) <= 0:
            raise ValueError("Rib.end must differ from Rib.start")
        if abs(np.dot(d / np.linalg.norm(d), self.normal)) > 1e-6:
            raise ValueError("Rib.normal must be perpendicular to end - start")


@dataclass(frozen=True)
class MeasurementPoint:
    """Named point on the surface (the nearest surface node is used)."""

    name: str
    position: tuple[float, float, float]

    def __post_init__(self) -> None:
        _name("MeasurementPoint.name", self.name)
        object.__setattr__(self, "position", _vector3("MeasurementPoint.position", self.position))


@dataclass(frozen=True)
class AddedMass:
    """A mass spread evenly over the mesh nodes inside the box ``low`` .. ``high`` (body frame, m) as lumped
    translational masses: a heavy part the housing carries (a steel stator on a plastic housing)."""

    name: str
    low: tuple[float, float, float]
    high: tuple[float, float, float]
    mass: float

    def __post_init__(self) -> None:
        _name("AddedMass.name", self.name)
        lo, hi = _vector3("AddedMass.low", self.low), _vector3("AddedMass.high", self.high)
        if not all(b > a for a, b in zip(lo, hi)):
            raise ValueError(f"AddedMass {self.name!r}: high must be > low in x, y and z, got {lo} .. {hi}")
        object.__setattr__(self, "low", lo)
        object.__setattr__(self, "high", hi)
        _positive("AddedMass.mass", self.mass)


@dataclass(frozen=True)
class HousingGeometry:
    """Closed box housing, centred at the origin, with bosses, bores, mounts and ribs.

    Parameters
    ----------
    size : (Lx, Ly, Lz)
        Outer size, m.
    wall_thickness : float
        m, < half of the smallest outer size.
    material : Material
    bores, mounts, ribs, points : tuples
    masses : tuple of AddedMass
        Heavy parts carried by the walls (distributed lumped masses).
    max_element_size : float or None
        m; None -> :meth:`default_element_size` for ``f_max``.
    f_max : float
        Highest frequency of interest (Hz) for the default element size.
    mesh_order : int
        1 (default, fast) or 2.
    """

    size: tuple[float, float, float]
    wall_thickness: float
    material: Material
    bores: tuple[Bore, ...] = ()
    mounts: tuple[Mount, ...] = ()
    ribs: tuple[Rib, ...] = ()
    points: tuple[MeasurementPoint, ...] = ()
    max_element_size: float | None = None
    f_max: float = DEFAULT_F_MAX
    mesh_order: int = 1
    masses: tuple[AddedMass, ...] = ()

    def __post_init__(self) -> None:
        size = _vector3("HousingGeometry.size", self.size)
        for axis, v in zip("xyz", size):
            _positive(f"HousingGeometry.size L{axis}", v)
        object.__setattr__(self, "size", size)
        t = _positive("HousingGeometry.wall_thickness", self.wall_thickness)
        if not t < 0.5 * min(size):
            raise ValueError(
                f"HousingGeometry.wall_thickness must be < half the smallest outer size ({0.5 * min(size)} m), got {t}"
            )
        if not isinstance(self.material, Material):
            raise ValueError("HousingGeometry.material must be a Material")
        for attr in ("bores", "mounts", "ribs", "points", "masses"):
            object.__setattr__(self, attr, tuple(getattr(self, attr)))
        names = [b.face_name for b in self.bores] + [m.face_name for m in self.mounts]
        if len(set(names)) != len(names):
            raise ValueError(f"HousingGeometry: bore and mount names must be unique, got {names}")
        if self.max_element_size is not None:
            _positive("HousingGeometry.max_element_size", self.max_element_size)
        _positive("HousingGeometry.f_max", self.f_max)
        if self.mesh_order not in (1, 2):
            raise ValueError(f"HousingGeometry.mesh_order must be 1 or 2, got {self.mesh_order!r}")

    def default_element_size(self) -> float:
        """6 elements per plate bending wavelength of the wall at ``f_max``, clipped to
        [wall_thickness, smallest size / 4]."""
        lam = plate_bending_wavelength(self.material, self.wall_thickness, self.f_max)
        return element_size_for_wavelength(lam, self.wall_thickness, 0.25 * min(self.size))

    @property
    def element_size(self) -> float:
        return self.max_element_size if self.max_element_size is not None else self.default_element_size()

    @property
    def interface_names(self) -> tuple[str, ...]:
        return tuple(b.face_name for b in self.bores) + tuple(m.face_name for m in self.mounts)


@dataclass(frozen=True)
class ShaftSegment:
    """Cylinder segment of a stepped shaft: length, outer and inner diameter (0 = solid), m."""

    length: float
    outer_diameter: float
    inner_diameter: float = 0.0

    def __post_init__(self) -> None:
        _positive("ShaftSegment.length", self.length)
        _positive("ShaftSegment.outer_diameter", self.outer_diameter)
        if not (0.0 <= self.inner_diameter < self.outer_diameter):
            raise ValueError(
                f"ShaftSegment.inner_diameter must be in [0, outer_diameter="
                f"{self.outer_diameter}) m, got {self.inner_diameter!r}"
            )


@dataclass(frozen=True)
class Seat:
    """Named seat on the shaft's outer surface (gear, bearing, coupling): axial start and width, m."""

    name: str
    start: float
    width: float

    def __post_init__(self) -> None:
        _name("Seat.name", self.name)
        if not (self.start >= 0.0 and math.isfinite(self.start)):
            raise ValueError(f"Seat.start must be >= 0 m, got {self.start!r}")
        _positive("Seat.width", self.width)

    @property
    def face_name(self) -> str:
        return f"seat_{self.name}"


@dataclass(frozen=True)
class ShaftGeometry:
    """Stepped shaft along +x starting at x = 0, with named seats.

    A seat must lie within one segment (it is a cylindrical face of one diameter).
    """

    segments: tuple[ShaftSegment, ...]
    material: Material
    seats: tuple[Seat, ...] = ()
    points: tuple[MeasurementPoint, ...] = ()
    max_element_size: float | None = None
    f_max: float = DEFAULT_F_MAX
    mesh_order: int = 1

    def __post_init__(self) -> None:
        segs = tuple(self.segments)
        if not segs:
            raise ValueError("ShaftGeometry.segments must hold at least one ShaftSegment")
        object.__setattr__(self, "segments", segs)
        object.__setattr__(self, "seats", tuple(self.seats))
        object.__setattr__(self, "points", tuple(self.points))
        if not isinstance(self.material, Material):
            raise ValueError("ShaftGeometry.material must be a Material")
        edges = self.stations
        for s in self.seats:
            lo, hi = s.start, s.start + s.width
            inside = [i for i in range(len(segs)) if edges[i] - 1e-12 <= lo and hi <= edges[i + 1] + 1e-12]
            if not inside:
                raise ValueError(
                    f"Seat {s.name!r}: [{lo}, {hi}] m must lie within one segment; segment edges are {list(edges)}"
                )
        names = [s.face_name for s in self.seats]
        if len(set(names)) != len(names):
            raise ValueError(f"ShaftGeometry: seat names must be unique, got {names}")
        if self.max_element_size is not None:
            _positive("ShaftGeometry.max_element_size", self.max_element_size)
        _positive("ShaftGeometry.f_max", self.f_max)
        if self.mesh_order not in (1, 2):
            raise ValueError(f"ShaftGeometry.mesh_order must be 1 or 2, got {self.mesh_order!r}")

    @property
    def stations(self) -> np.ndarray:
        return np.concatenate([[0.0], np.cumsum([s.length for s in self.segments])])

    @property
    def length(self) -> float:
        return float(self.stations[-1])

    def default_element_size(self) -> float:
        """6 elements per beam bending wavelength of the thinnest segment at ``f_max``, clipped to
        [smallest wall / 2, smallest outer diameter / 2]."""
        thin = min(self.segments, key=lambda s: s.outer_diameter)
        lam = beam_bending_wavelength(self.material, thin.outer_diameter, thin.inner_diameter, self.f_max)
        wall = min((s.outer_diameter - s.inner_diameter) / 2 for s in self.segments)
        d_min = min(s.outer_diameter for s in self.segments)
        return element_size_for_wavelength(lam, 0.5 * wall, 0.5 * d_min)

    @property
    def element_size(self) -> float:
        return self.max_element_size if self.max_element_size is not None else self.default_element_size()

    @property
    def interface_names(self) -> tuple[str, ...]:
        return tuple(s.face_name for s in self.seats)
