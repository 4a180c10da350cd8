"""Immutable dataclasses of a gearbox model, as loaded from a model file.

Every field that is a key of the model file is declared here once, with :func:`~.keys.key`: its
unit, documentation, default and allowed range. The loader and ``docs/model-format.md`` are derived
from these declarations (see :mod:`mbs_gearbox.model`). Field names equal the keys of the model file;
angles are stored as given (degrees, keys ending in ``_deg``) and offered in radians by properties.
Everything else is SI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .keys import key

Vec3 = tuple[float, float, float]
NameMap = tuple[tuple[str, str], ...]
"""An inline table of names to strings, stored as ``(name, value)`` pairs sorted by name."""

MATERIAL_DOC = "Name of a material in [materials]."


@dataclass(frozen=True, kw_only=True)
class Material:
    """An isotropic linear-elastic material, referred to by name from shafts, gears and the housing."""

    name: str  # the <name> of its [materials.<name>] table, not a key inside it
    youngs_modulus: float = key(unit="Pa", doc="Young's modulus.", minimum=1e6, maximum=1e13)
    poisson_ratio: float = key(unit="-", doc="Poisson's ratio.", minimum=-0.99, maximum=0.499)
    density: float = key(unit="kg/m^3", doc="Mass density.", minimum=1.0, maximum=1e5)

    @property
    def shear_modulus(self) -> float:
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))


PREDEFINED_MATERIALS = (
    Material(name="steel", youngs_modulus=210e9, poisson_ratio=0.3, density=7850.0),
    Material(name="aluminium", youngs_modulus=70e9, poisson_ratio=0.33, density=2700.0),
    Material(name="cast_iron", youngs_modulus=110e9, poisson_ratio=0.28, density=7200.0),
)


@dataclass(frozen=True, kw_only=True)
class Segment:
    """One cylindrical step of a stepped shaft, listed from the shaft start along its axis."""

    length: float = key(unit="m", doc="Axial length of the step.", greater_than=0.0, maximum=10.0)
    diameter: float = key(unit="m", doc="Outer diameter of the step.", greater_than=0.0, maximum=5.0)
    bore: float = key(0.0, "m", "Inner diameter (0 for a solid shaft).", minimum=0.0, maximum=5.0)


@dataclass(frozen=True, kw_only=True)
class Shaft:
    """A shaft: a stepped cylinder along a straight axis. Gears and bearings sit at axial stations
    measured from the shaft start."""

    name: str = key(doc="Unique name of the shaft.")
    position: Vec3 = key(unit="m", doc="Start point of the shaft axis in the gearbox frame.")
    direction: Vec3 = key((0.0, 0.0, 1.0), "-", "Axis direction (normalised on load).", normalise=True)
    material: str = key("steel", doc=MATERIAL_DOC)
    flexible: bool = key(False, doc="Enter the shaft as a reduced flexible body (else rigid).")
    modes: int = key(12, doc="Fixed-interface normal modes of a flexible shaft.", minimum=0, maximum=500)
    modal_damping: float = key(
        0.01,
        doc="Modal damping ratio of a flexible shaft: of each mode of the free reduced shaft ('ffrf'), of each "
        "Craig-Bampton component mode ('linear').",
        minimum=0.0,
        maximum=1.0,
    )
    formulation: str = key(
        "ffrf",
        doc="Flexible shaft: 'ffrf' (Exudyn's floating-frame body spinning with the shaft: exact, incl. the "
        "gyroscopic moments of the shaft's own mass) or 'linear' (Craig-Bampton superelement in the fixed frame "
        "with a rigid node per seat, the rotordynamics description of an axisymmetric shaft: same stiffness and "
        "mass, no gyroscopic moments of the shaft's own polar inertia (the gears keep theirs); several times "
        "cheaper per step).",
        choices=("ffrf", "linear"),
    )
    element_order: int = key(
        2,
        doc="Order of the tetrahedra of a flexible shaft: 2 (quadratic; bending frequencies within 0.05 % of a "
        "three times finer mesh at the default size) or 1 (linear tetrahedra lock in bending: 13-17 % too stiff).",
        minimum=1,
        maximum=2,
    )
    element_size: float = key(
        0.0,
        "m",
        "Largest element of a flexible shaft's mesh (0: six elements per bending wavelength at "
        "solver.max_frequency, between half the thinnest wall and half the thinnest diameter).",
        minimum=0.0,
        maximum=1.0,
    )
    segments: tuple[Segment, ...] = key(doc="Stepped segments, from the start of the shaft.")

    @property
    def length(self) -> float:
        return sum(s.length for s in self.segments)

    def point(self, station: float) -> np.ndarray:
        """Position in the gearbox frame of the axis point at ``station`` [m] from the shaft start."""
        return np.asarray(self.position) + station * np.asarray(self.direction)

    def segment_at(self, station: float) -> Segment:
        """The segment that contains ``station`` (the later one at a step)."""
        s = 0.0
        for seg in self.segments:
            if station < s + seg.length:
                return seg
            s += seg.length
        return self.segments[-1]

    def diameter_at(self, station: float) -> float:
        return self.segment_at(station).diameter


@dataclass(frozen=True, kw_only=True)
class Microgeometry:
    """Flank modifications of a gear."""

    tip_relief: float = key(0.0, "m", "Linear tip relief amount at the tip.", minimum=0.0, maximum=1e-3)
    tip_relief_length: float = key(
        0.0,
        "m",
        "Profile length (along the line of action) of the tip relief; 0 = long relief to the single-contact point.",
        minimum=0.0,
        maximum=0.1,
    )
    crowning: float = key(0.0, "m", "Parabolic lead crowning height at the face ends.", minimum=0.0, maximum=1e-3)
    lead_slope: float = key(
        0.0,
        "m",
        "Lead slope (helix slope deviation f_Hbeta or a helix correction) across the face width: material removed "
        "growing linearly from 0 at one face end; positive = more removed towards the end in the direction of the "
        "gearbox's first shaft. "
        "The pair's slopes add to its misalignment in the plane of action, seen by the sliced mesh.",
        minimum=-1e-3,
        maximum=1e-3,
    )


INVOLUTE_MIN_TEETH = 5
"""Fewest teeth of a gear of a cylindrical (involute) pair that the gear geometry accepts."""


@dataclass(frozen=True, kw_only=True)
class Gear:
    """A cylindrical involute gear (spur or helical) on a shaft, or the worm or wheel of a worm pair."""

    name: str = key(doc="Unique name of the gear.")
    shaft: str = key(doc="Name of the shaft the gear sits on.")
    axial_position: float = key(unit="m", doc="Station of the face-width centre from the shaft start.", minimum=0.0)
    teeth: int = key(
        doc=f"Number of teeth (>= {INVOLUTE_MIN_TEETH} in a cylindrical pair); number of starts for the worm of a "
        "worm pair.",
        minimum=1,
        maximum=1000,
    )
    normal_module: float = key(unit="m", doc="Normal module m_n.", minimum=1e-4, maximum=0.1)
    normal_pressure_angle_deg: float = key(20.0, "deg", "Normal pressure angle alpha_n.", minimum=10.0, maximum=35.0)
    helix_angle_deg: float = key(
        0.0, "deg", "Helix angle beta at the reference circle (0 = spur).", minimum=0.0, maximum=45.0
    )
    hand: str = key("right", doc="Hand of the helix (ignored for spur gears).", choices=("right", "left"))
    face_width: float = key(unit="m", doc="Face width b.", greater_than=0.0, maximum=1.0)
    profile_shift: float = key(0.0, "-", "Profile shift coefficient x.", minimum=-1.5, maximum=1.5)
    bore: float = key(0.0, "m", "Bore diameter of the gear body (0 = the shaft diameter at the seat).", minimum=0.0)
    tip_diameter: float = key(0.0, "m", "Tip diameter d_a if it differs from the standard (0 = standard).", minimum=0.0)
    root_diameter: float = key(
        0.0, "m", "Root diameter d_f if it differs from the standard (0 = standard).", minimum=0.0
    )
    material: str = key("steel", doc=MATERIAL_DOC)
    microgeometry: Microgeometry = key(Microgeometry(), doc="Flank modifications.")
    hub_length: float = key(
        0.0,
        "m",
        "Axial length of the gear's seat on a flexible shaft, centred on axial_position (0: the face width).",
        minimum=0.0,
        maximum=1.0,
    )
    seat_coupling: str = key(
        "RBE2",
        doc="How the gear body holds a flexible shaft's seat: 'RBE2' (rigid over the hub: the seat cannot bend) "
        "or 'RBE3' (the gear follows the seat's mean motion; the shaft bends freely under the hub).",
        choices=("RBE2", "RBE3"),
    )

    @property
    def normal_pressure_angle(self) -> float:
        return math.radians(self.normal_pressure_angle_deg)

    @property
    def helix_angle(self) -> float:
        return math.radians(self.helix_angle_deg)

    @property
    def reference_diameter(self) -> float:
        return self.teeth * self.normal_module / math.cos(self.helix_angle)


@dataclass(frozen=True, kw_only=True)
class MeshTableSpec:
    """How the static-transmission-error / mesh-stiffness table is made or where it is read from."""

    file: str = key(
        "",
        doc="Import the table from this CSV/NPZ file (relative to the model file); empty = compute it from the "
        "gear geometry.",
    )
    slices: int = key(
        21, doc="Slices across the face width for the loaded-tooth-contact model.", minimum=1, maximum=400
    )
    positions: int = key(48, doc="Mesh positions per mesh cycle.", minimum=8, maximum=4096)
    loads: int = key(8, doc="Load levels from 0 to max_load_factor x nominal load.", minimum=2, maximum=200)
    max_load_factor: float = key(
        2.5, doc="Highest tabulated load as a multiple of the nominal mesh load.", minimum=1.0, maximum=20.0
    )


@dataclass(frozen=True, kw_only=True)
class TransmissionErrorSeries:
    """A kinematic transmission error given as a Fourier series over the mesh period (test-gearbox paper,
    eq. 12): Delta(t) = sum_k (C_k cos(k w_z t) + S_k sin(k w_z t)). Used instead of, or on top of, the
    STE of the table."""

    sine: tuple[float, ...] = key((), "m", "Sine amplitudes S_k, k = 1, 2, ...", minimum=-1e-3, maximum=1e-3)
    cosine: tuple[float, ...] = key((), "m", "Cosine amplitudes C_k, k = 1, 2, ...", minimum=-1e-3, maximum=1e-3)
    mode: str = key(
        "add",
        doc="'add' adds the series to the tabulated STE; 'replace' uses the series with the mean mesh stiffness "
        "of the table.",
        choices=("add", "replace"),
    )

    @property
    def active(self) -> bool:
        return any(v != 0.0 for v in self.sine + self.cosine)


@dataclass(frozen=True, kw_only=True)
class Disk:
    """A rigid disk on a shaft (a rotor's impeller, flywheel or coupling hub): its mass and inertias, or the
    geometry they follow from (an annulus of outer_diameter, bore and thickness of a material)."""

    name: str = key(doc="Unique name of the disk.")
    shaft: str = key(doc="Name of the shaft the disk sits on.")
    axial_position: float = key(unit="m", doc="Station of the disk's centre from the shaft start.", minimum=0.0)
    mass: float = key(0.0, "kg", "Mass (0: from the geometry).", minimum=0.0, maximum=1e6)
    polar_inertia: float = key(
        0.0, "kg m^2", "Moment of inertia about the shaft axis (0: from the geometry).", minimum=0.0, maximum=1e6
    )
    diametral_inertia: float = key(
        0.0,
        "kg m^2",
        "Moment of inertia about a diameter through the disk's centre (0: from the geometry).",
        minimum=0.0,
        maximum=1e6,
    )
    outer_diameter: float = key(0.0, "m", "Outer diameter of the disk's annulus.", minimum=0.0, maximum=10.0)
    bore: float = key(
        0.0, "m", "Bore of the annulus (0: the shaft diameter at the station).", minimum=0.0, maximum=10.0
    )
    thickness: float = key(0.0, "m", "Axial thickness of the annulus.", minimum=0.0, maximum=10.0)
    material: str = key("steel", doc=MATERIAL_DOC)
    hub_length: float = key(
        0.0,
        "m",
        "Axial length of the disk's seat on a flexible shaft, centred on axial_position (0: the thickness, or 5 mm "
        "for a disk given by its mass).",
        minimum=0.0,
        maximum=1.0,
    )
    seat_coupling: str = key(
        "RBE2",
        doc="How the disk holds a flexible shaft's seat: 'RBE2' (rigid over the hub) or 'RBE3' (the disk follows "
        "the seat's mean motion).",
        choices=("RBE2", "RBE3"),
    )

    @property
    def seat_width(self) -> float:
        """Width of the seat on a flexible shaft [m]."""
        return self.hub_length or self.thickness or DISK_HUB


#: seat width of a disk given by its mass and inertias only [m]
DISK_HUB = 0.005


@dataclass(frozen=True, kw_only=True)
class BasicRack:
    """The basic rack the gears of a pair are cut with (ISO 53), in multiples of the normal module; it sets the
    root geometry (ISO 21771), the basic-rack factor C_B of the ISO 6336-1 stiffness and the root of the
    loaded-tooth-contact teeth."""

    addendum: float = key(1.0, doc="Addendum h_aP / m_n of the rack.", minimum=0.5, maximum=1.5)
    dedendum: float = key(
        1.25, doc="Dedendum h_fP / m_n of the rack (> addendum: the bottom clearance).", minimum=0.75, maximum=2.0
    )
    root_radius: float = key(
        0.38,
        doc="Root radius rho_fP / m_n of the rack; at most (dedendum - addendum) / (1 - sin alpha_n), the full radius.",
        minimum=0.0,
        maximum=1.0,
    )


@dataclass(frozen=True, kw_only=True)
class GearPair:
    """Two meshing gears on parallel shafts (a cylindrical pair) or on crossed shafts (a worm pair)."""

    name: str = key(doc="Unique name of the mesh.")
    kind: str = key(
        "cylindrical",
        doc="'cylindrical': involute spur/helical pair on parallel shafts; 'worm': worm and wheel on crossed "
        "shafts (needs a table file or mesh_stiffness).",
        choices=("cylindrical", "worm"),
    )
    driving: str = key(doc="Name of the driving gear.")
    driven: str = key(doc="Name of the driven gear.")
    backlash: float = key(
        50e-6, "m", "Circumferential backlash measured on the line of action.", minimum=0.0, maximum=5e-3
    )
    damping_ratio: float = key(
        0.05, doc="Mesh damping ratio zeta_g (0.03 to 0.17 after Kasuba and Wang).", minimum=0.0, maximum=1.0
    )
    mesh_stiffness: float = key(
        0.0,
        "N/m",
        "Mean mesh stiffness to use instead of the loaded-tooth-contact table (0 = from the table).",
        minimum=0.0,
        maximum=1e12,
    )
    stiffness_variation: tuple[float, ...] = key(
        (),
        doc="Relative mesh-stiffness fluctuation amplitudes per mesh harmonic (used with mesh_stiffness).",
        minimum=0.0,
        maximum=0.99,
    )
    centre_distance_tolerance: float = key(
        1e-4,
        "m",
        "Allowed difference between the shaft distance and the working centre distance from the profile shifts.",
        greater_than=0.0,
        maximum=0.01,
    )
    table: MeshTableSpec = key(MeshTableSpec(), doc="STE / mesh-stiffness table.")
    transmission_error: TransmissionErrorSeries = key(
        TransmissionErrorSeries(), doc="Kinematic transmission error Fourier series."
    )
    rack: BasicRack = key(BasicRack(), doc="Basic rack profile of both gears (ISO 53).")
    slices: int = key(
        0,
        doc="Slices of the mesh across the face width, in the time and the frequency domain: each slice is "
        "compressed by the mesh's compression plus the relative tilt of the gears about the normal of the plane of "
        "action times its distance from the face centre, carries its own load from the loaded-tooth-contact table "
        "and loses contact on its own, so the mesh resists tilt and its load moves across the face with shaft, "
        "bearing and housing deflections. 1 = one-point mesh at the face centre; 0 = automatic: "
        "11 (at most the table's slices), one point for a worm pair or a table without slices. At most "
        "the table's slices (table.slices).",
        minimum=0,
        maximum=400,
    )


BEARING_TYPES = (
    "deep_groove_ball",
    "angular_contact_ball",
    "angular_contact_pair",
    "cylindrical_roller",
    "tapered_roller",
    "linear",
)


@dataclass(frozen=True, kw_only=True)
class BearingCoefficients:
    """Radial stiffness and damping of a 'linear' bearing over shaft speed, as fluid-film bearing tables come:
    lists of one value per speed, interpolated linearly in speed; a coefficient not listed keeps its constant
    value. A run whose speed leaves the table's range is refused."""

    speed_rpm: tuple[float, ...] = key((), "rpm", "Shaft speeds of the table, ascending.", minimum=0.0)
    kxx: tuple[float, ...] = key((), "N/m", "kxx at each speed.")
    kxy: tuple[float, ...] = key((), "N/m", "kxy at each speed.")
    kyx: tuple[float, ...] = key((), "N/m", "kyx at each speed.")
    kyy: tuple[float, ...] = key((), "N/m", "kyy at each speed.")
    cxx: tuple[float, ...] = key((), "N s/m", "cxx at each speed.")
    cxy: tuple[float, ...] = key((), "N s/m", "cxy at each speed.")
    cyx: tuple[float, ...] = key((), "N s/m", "cyx at each speed.")
    cyy: tuple[float, ...] = key((), "N s/m", "cyy at each speed.")


@dataclass(frozen=True, kw_only=True)
class Bearing:
    """A rolling bearing between a shaft seat (inner ring) and a housing bore (outer ring)."""

    name: str = key(doc="Unique name of the bearing.")
    shaft: str = key(doc="Name of the shaft carried.")
    axial_position: float = key(unit="m", doc="Station of the bearing centre from the shaft start.", minimum=0.0)
    outer_shaft: str = key("", doc="Shaft that carries the outer ring (pilot/spigot bearing); empty = the housing.")
    outer_axial_position: float = key(0.0, "m", "Station of the bearing centre on outer_shaft.", minimum=0.0)
    type: str = key(doc="Bearing type.", choices=BEARING_TYPES)
    arrangement: str = key(
        "O", doc="Arrangement of an angular-contact pair: 'O' (back-to-back) or 'X' (face-to-face).", choices=("O", "X")
    )
    thrust_direction: str = key(
        "positive",
        doc="Axial direction (along the shaft axis) in which a single angular-contact or tapered bearing carries "
        "the shaft's thrust.",
        choices=("positive", "negative"),
    )
    radial_stiffness: float = key(
        0.0,
        "N/m",
        "Radial stiffness of a 'linear' bearing (journal, bushing): kxx and kyy where not given.",
        minimum=0.0,
    )
    kxx: float = key(
        0.0,
        "N/m",
        "Direct stiffness along the bearing frame's x of a 'linear' bearing (0: radial_stiffness).",
        minimum=0.0,
    )
    kyy: float = key(0.0, "N/m", "Direct stiffness along y (0: radial_stiffness).", minimum=0.0)
    kxy: float = key(
        0.0, "N/m", "Cross-coupled stiffness: force along x per displacement along y (fluid-film bearings)."
    )
    kyx: float = key(0.0, "N/m", "Cross-coupled stiffness: force along y per displacement along x.")
    cxx: float = key(
        0.0, "N s/m", "Direct damping along x of a 'linear' bearing (added to damping_factor K).", minimum=0.0
    )
    cyy: float = key(0.0, "N s/m", "Direct damping along y.", minimum=0.0)
    cxy: float = key(0.0, "N s/m", "Cross-coupled damping: force along x per velocity along y.")
    cyx: float = key(0.0, "N s/m", "Cross-coupled damping: force along y per velocity along x.")
    axial_stiffness: float = key(0.0, "N/m", "Axial stiffness of a 'linear' bearing.", minimum=0.0)
    axial_damping: float = key(0.0, "N s/m", "Axial damping of a 'linear' bearing.", minimum=0.0)
    tilt_stiffness: float = key(0.0, "N m/rad", "Tilt stiffness of a 'linear' bearing.", minimum=0.0)
    tilt_damping: float = key(0.0, "N m s/rad", "Tilt damping of a 'linear' bearing.", minimum=0.0)
    stiffness_matrix: tuple[float, ...] = key(
        (),
        "SI",
        "Full 6x6 stiffness of a 'linear' bearing in the bearing frame, 36 values row by row over (dx, dy, dz, "
        "rx, ry, rz) [N/m, N/rad, N m/m, N m/rad] (a manufacturer's matrix); replaces the coefficients above. "
        "The spin row and column (rz) must be 0.",
    )
    damping_matrix: tuple[float, ...] = key(
        (),
        "SI",
        "Full 6x6 damping of a 'linear' bearing, as stiffness_matrix [N s/m, ...]; replaces cxx...tilt_damping.",
    )
    coefficients: BearingCoefficients = key(
        BearingCoefficients(),
        doc="Speed-dependent radial coefficients of a 'linear' bearing (fluid-film bearing data).",
    )
    bore: float = key(unit="m", doc="Bore diameter d of the inner ring.", greater_than=0.0, maximum=2.0)
    outer_diameter: float = key(unit="m", doc="Outside diameter D of the outer ring.", greater_than=0.0, maximum=3.0)
    width: float = key(unit="m", doc="Width of the bearing (of the pair for a pair).", greater_than=0.0, maximum=1.0)
    pitch_diameter: float = key(
        0.0, "m", "Pitch diameter d_m of the rolling-element set (rolling bearings).", minimum=0.0, maximum=3.0
    )
    element_diameter: float = key(
        0.0, "m", "Ball diameter, or mean roller diameter (rolling bearings).", minimum=0.0, maximum=0.5
    )
    element_count: int = key(
        0, doc="Number of rolling elements per row (rolling bearings, >= 3).", minimum=0, maximum=200
    )
    element_length: float = key(0.0, "m", "Effective roller length (rollers only).", minimum=0.0, maximum=0.5)
    contact_angle_deg: float = key(
        0.0,
        "deg",
        "Nominal (free) contact angle: > 0 for angular-contact and tapered bearings, 0 for cylindrical rollers.",
        minimum=0.0,
        maximum=60.0,
    )
    inner_groove_curvature: float = key(
        0.52, doc="Inner groove radius / ball diameter (balls only).", greater_than=0.5, maximum=0.6
    )
    outer_groove_curvature: float = key(
        0.53, doc="Outer groove radius / ball diameter (balls only).", greater_than=0.5, maximum=0.6
    )
    clearance: float = key(
        0.0,
        "m",
        "Diametral operating clearance (negative = interference); its magnitude must stay below a tenth of the "
        "element diameter.",
        minimum=-1e-4,
        maximum=1e-3,
    )
    preload: float = key(
        0.0,
        "N",
        "Axial preload of the two rows of an 'angular_contact_pair' (only that type: a single bearing's preload "
        "needs its counterpart).",
        minimum=0.0,
        maximum=1e6,
    )
    damping_factor: float = key(
        2e-5, "s", "Stiffness-proportional damping beta_B (B_B = beta_B K_B).", minimum=0.0, maximum=1e-2
    )
    stiffness_map: str = key(
        "",
        doc="Import a stiffness map (CSV/NPZ, relative to the model file) instead of generating it from the geometry.",
    )

    @property
    def contact_angle(self) -> float:
        return math.radians(self.contact_angle_deg)

    @property
    def in_housing(self) -> bool:
        """Whether the outer ring sits in the housing (else in ``outer_shaft``)."""
        return not self.outer_shaft


@dataclass(frozen=True, kw_only=True)
class Box:
    """Built-in parametric cast housing: a closed box with bearing bosses at the bearing stations."""

    origin: Vec3 = key((0.0, 0.0, 0.0), "m", "Minimum corner of the outer box in the gearbox frame.", required=True)
    size: Vec3 = key(
        (0.0, 0.0, 0.0), "m", "Outer size of the box along x, y, z.", minimum=0.01, maximum=10.0, required=True
    )
    wall_thickness: float = key(0.0, "m", "Wall thickness.", greater_than=0.0, maximum=0.5, required=True)
    boss_diameter_factor: float = key(
        1.5, doc="Boss outer diameter as a multiple of the bearing outside diameter.", minimum=1.05, maximum=4.0
    )
    element_size: float = key(
        0.0,
        "m",
        "Maximum element size of the mesh (0 = from max_frequency: 6 elements per bending wavelength, capped for "
        "speed).",
        minimum=0.0,
        maximum=1.0,
    )
    element_order: int = key(
        2,
        doc="Order of the tetrahedral elements: 2 (quadratic, default) or 1 (linear; linear tetrahedra lock in "
        "the bending of thin walls and overestimate the wall modes by 10-30 %).",
        minimum=1,
        maximum=2,
    )
    ribs: bool = key(False, doc="Add stiffening ribs around the bearing bosses.")


#: the file keys of [housing.fe] each format reads, the first the one holding the mesh
FE_FILE_KEYS: dict[str, tuple[str, ...]] = {
    "abaqus": ("file", "mass_matrix", "stiffness_matrix"),
    "ansys": ("nodes", "elements", "mass_matrix", "stiffness_matrix", "dof_mapping", "components"),
}


@dataclass(frozen=True, kw_only=True)
class FEImport:
    """A housing FE model imported from Abaqus or ANSYS files. Abaqus: the mesh and node sets from the input
    file, the mass and stiffness matrices from the files Abaqus writes with *MATRIX GENERATE, STIFFNESS, MASS and
    *MATRIX OUTPUT, STIFFNESS, MASS, FORMAT=COORDINATE. ANSYS: nodes, elements, the Matrix Market mass and
    stiffness matrices of *SMAT/*EXPORT with their DOF mapping file, and the node components (CMBLOCK) of the
    interfaces (mbs_gearbox.flex.abaqus.write_abaqus and mbs_gearbox.flex.ansys.write_ansys write either from
    any FE model). The file coordinates are gearbox coordinates times 1/length_unit. Every bearing whose outer
    ring sits in the housing and every mount couples to the housing at a node set (the bore face, the mount
    face), reduced as the built-in box (interfaces: bores, then mounts; the first carries the floating frame).
    The radiating surface is the outer skin: boundary faces whose outward normal leaves the part. File names
    are kept as written, relative to the model file."""

    format: str = key(
        "abaqus", doc="File format: 'abaqus' or 'ansys' (which file keys it reads).", choices=tuple(FE_FILE_KEYS)
    )
    file: str = key(
        "",
        doc="format 'abaqus': input file (.inp) with *Node, one *Element block of C3D4 or C3D10 tetrahedra and "
        "*Nset blocks (relative to the model file).",
    )
    mass_matrix: str = key(
        "",
        doc="Mass matrix file. 'abaqus': *MATRIX OUTPUT, FORMAT=COORDINATE, one 'row col value' per line, 1-based "
        "DOFs, 3 per node (Abaqus names it JOB_MASS1.mtx); 'ansys': Matrix Market, one triangle (*EXPORT,,MMF). "
        "Relative to the model file.",
        required=True,
    )
    stiffness_matrix: str = key(
        "",
        doc="Stiffness matrix file in the same format (JOB_STIF1.mtx), relative to the model file.",
        required=True,
    )
    nodes: str = key(
        "", doc="format 'ansys': node list (a header line, then 'node x y z'), relative to the model file."
    )
    elements: str = key(
        "",
        doc="format 'ansys': element list (a header line, then 'element Tet4|Tet10 n1 n2 ...'), relative to the "
        "model file.",
    )
    dof_mapping: str = key(
        "",
        doc="format 'ansys': DOF mapping file of the matrices (equation block -> node number, as *SMAT writes it), "
        "relative to the model file.",
    )
    components: str = key(
        "",
        doc="format 'ansys': file with the interface node components as CMBLOCK blocks (as in a .cdb file), "
        "relative to the model file.",
    )
    length_unit: float = key(
        1.0,
        "m",
        "Length of one file unit in metres (0.001 for a model in mm). The file is read as one consistent unit "
        "system of this length, N and s (mass unit N s^2 per length unit: the tonne for mm, as Abaqus models in "
        "mm-t-s use): coordinates x L, mass and stiffness matrices / L; the natural frequencies in Hz do not "
        "change.",
        greater_than=0.0,
        maximum=1.0,
    )
    node_sets: NameMap = key(
        (),
        doc="Inline table: bearing or mount name -> name of its node set in the files (Abaqus *Nset, ANSYS node "
        "component); every bearing in the housing and every mount needs one.",
    )
    position_tolerance: float = key(
        0.01,
        "m",
        "Largest distance between the centroid of a node set and the bearing centre (shaft station) or mount "
        "position it couples to.",
        greater_than=0.0,
        maximum=1.0,
    )

    @property
    def files(self) -> dict[str, str]:
        """The file keys of the format -> the file names as written (empty when not given)."""
        return {k: getattr(self, k) for k in FE_FILE_KEYS[self.format]}


@dataclass(frozen=True, kw_only=True)
class SurfaceSelection:
    """Which surface nodes of a STEP housing a mount couples to, or a measurement point sits at, named by the
    mount or point: whole faces of the solid (CAD face names or face indices, as the import report lists
    them), or the nodes near its position: on the plane through it with normal 'normal' within 'radius' (a
    foot's contact face), or, without a normal, within the ball of 'radius'."""

    name: str  # the <name> of its [housing.step.mounts.<name>] table, not a key inside it
    faces: tuple[str, ...] = key((), doc="CAD names of the faces (STEP faces that carry a name).")
    face_indices: tuple[int, ...] = key((), doc="Indices of the faces (0-based, in the order of the solid).", minimum=0)
    radius: float = key(
        0.0, "m", "Radius of the disc (with normal) or ball about the position (0 = faces are given).", minimum=0.0
    )
    normal: Vec3 = key(
        (0.0, 0.0, 0.0), "-", "Normal of the contact plane through the position, gearbox frame (zero: a ball)."
    )


@dataclass(frozen=True, kw_only=True)
class StepImport:
    """A housing from a STEP file (one closed solid). The file coordinates are gearbox coordinates in the
    length unit the file declares (or length_unit). The bore of each bearing in the housing is found from the
    geometry alone: the concave cylinder coaxial with its shaft at the bearing station (and of its outer
    diameter). The solid is meshed with tetrahedra of a size from solver.max_frequency (finer at the bores);
    mounts couple to the faces or the surface patch [housing.step.mounts.<mount>] selects; the radiating
    surface is the outer skin. The reduced body is cached by the file's contents and these keys."""

    file: str = key("", doc="STEP file (AP203/AP214) holding one solid, relative to the model file.", required=True)
    length_unit: float = key(
        0.0,
        "m",
        "Metres per unit of the file's numbers (0 = the unit the file declares in its LENGTH_UNIT entity).",
        minimum=0.0,
        maximum=1.0,
    )
    position_tolerance: float = key(
        0.005,
        "m",
        "Bore search: largest distance of the bore axis from the bearing centre, of the bearing station beyond the "
        "bore's axial extent and (match_diameter) of the bore diameter from the bearing outer diameter.",
        greater_than=0.0,
        maximum=0.1,
    )
    angle_tolerance_deg: float = key(
        1.0,
        "deg",
        "Bore search: largest angle between the bore axis and the shaft axis.",
        greater_than=0.0,
        maximum=45.0,
    )
    match_diameter: bool = key(True, doc="Bore search: the bore diameter must equal the bearing outer diameter.")
    element_size: float = key(
        0.0,
        "m",
        "Element size (0 = 6 elements per plate bending wavelength at solver.max_frequency of the mean wall "
        "thickness 2 V / A, clipped to [that thickness, smallest outer size / 4]).",
        minimum=0.0,
        maximum=1.0,
    )
    bore_element_size: float = key(
        0.0, "m", "Element size on the bore faces (0 = 12 elements round the bore).", minimum=0.0, maximum=1.0
    )
    element_order: int = key(
        2, doc="Order of the tetrahedral elements: 2 (quadratic) or 1 (linear).", minimum=1, maximum=2
    )
    plane_tolerance: float = key(
        1e-4,
        "m",
        "Distance from a selection's plane within which a surface node lies on it (small: the side walls of a pad "
        "stay out of its contact face).",
        greater_than=0.0,
        maximum=0.01,
    )
    mounts: tuple[SurfaceSelection, ...] = key(
        (), doc="[housing.step.mounts.<mount>]: the surface of each mount (every mount needs one).", keyed_by="name"
    )
    points: tuple[SurfaceSelection, ...] = key(
        (),
        doc="[housing.step.points.<point>]: a measurement point at the centroid of a surface selection; a point "
        "without one sits at the outer-skin node nearest its position.",
        keyed_by="name",
    )


@dataclass(frozen=True, kw_only=True)
class FlangeBolt:
    """A bolt of the split flange of a two-part shell."""

    name: str = key(doc="Unique name of the bolt.")
    position: Vec3 = key(unit="m", doc="A point of the bolt axis on the split plane, gearbox frame.")
    hole_diameter: float = key(unit="m", doc="Diameter of the bolt hole.", greater_than=0.0, maximum=0.2)
    clamp_diameter: float = key(
        0.0,
        "m",
        "Diameter of the disc about the bolt that the bolt clamps (washer face and pressure cone; 0 = 3 x "
        "hole_diameter): the mating nodes the joint ties.",
        minimum=0.0,
        maximum=0.5,
    )


@dataclass(frozen=True, kw_only=True)
class Shell:
    """A two-part cast shell: the walls, bosses and bores of [housing.box] split by a plane normal to a gearbox
    axis into a lower and an upper half (the lower half on the side of smaller coordinates carries the feet or
    the base flange), joined by a bolted flange round the split; each half is meshed alone, the two meet on the
    mating faces and are tied only at the bolts' clamp discs."""

    split_axis: str = key("y", doc="Gearbox axis normal to the split plane.", choices=("x", "y", "z"))
    split_position: float = key(
        0.0,
        "m",
        "Coordinate of the split plane along split_axis, gearbox frame (e.g. the plane of the shaft axes); inside "
        "the walls with the flange clear of the end walls.",
        required=True,
    )
    flange_width: float = key(
        0.0, "m", "Width of the flange outside the walls.", greater_than=0.0, maximum=0.5, required=True
    )
    flange_thickness: float = key(
        0.0,
        "m",
        "Thickness of the flange on each side of the split plane.",
        greater_than=0.0,
        maximum=0.2,
        required=True,
    )
    bolts: tuple[FlangeBolt, ...] = key((), doc="The flange bolts, [[housing.shell.bolts]] (or bolt_pitch).")
    bolt_pitch: float = key(
        0.0,
        "m",
        "Bolts round the middle of the flange at about this pitch, one at each corner, instead of bolts (0 = bolts "
        "are listed).",
        minimum=0.0,
        maximum=2.0,
    )
    bolt_hole_diameter: float = key(
        0.0, "m", "Hole diameter of the bolts placed by bolt_pitch.", minimum=0.0, maximum=0.2
    )
    bolt_clamp_diameter: float = key(
        0.0,
        "m",
        "Clamp diameter of the bolts placed by bolt_pitch (0 = 3 x bolt_hole_diameter).",
        minimum=0.0,
        maximum=0.5,
    )
    joint: str = key(
        "rigid",
        doc="'rigid': the halves are one at every node of each bolt's clamp disc; 'spring': a spring per clamp-disc "
        "node between the halves, the bolt's stiffness shared by area.",
        choices=("rigid", "spring"),
    )
    joint_normal_stiffness: float = key(
        0.0, "N/m", "joint = 'spring': stiffness of one bolted joint normal to the split plane.", minimum=0.0
    )
    joint_shear_stiffness: float = key(
        0.0, "N/m", "joint = 'spring': stiffness of one bolted joint in the split plane.", minimum=0.0
    )
    foundation: str = key(
        "feet",
        doc="'feet': a square pad under each mount, as the box; 'flange': a base flange round the lower half's far "
        "face with a round spot face (half the flange width across) under each mount, whose position is the "
        "centre of its contact face.",
        choices=("feet", "flange"),
    )
    base_flange_width: float = key(
        0.0, "m", "foundation = 'flange': width of the base flange outside the walls.", minimum=0.0, maximum=0.5
    )
    base_flange_thickness: float = key(
        0.0, "m", "foundation = 'flange': thickness of the base flange.", minimum=0.0, maximum=0.2
    )


@dataclass(frozen=True, kw_only=True)
class Mount:
    """A support of the housing to the ground (foot, bolt or elastic mount)."""

    name: str = key(doc="Unique name of the mount.")
    position: Vec3 = key(unit="m", doc="Position of the mount point in the gearbox frame.")
    stiffness: Vec3 = key((1e9, 1e9, 1e9), "N/m", "Translational stiffness to ground along x, y, z.", minimum=0.0)
    damping: Vec3 = key((1e3, 1e3, 1e3), "N s/m", "Viscous damping to ground along x, y, z.", minimum=0.0)


@dataclass(frozen=True, kw_only=True)
class Point:
    """A named measurement point on the housing surface (surface velocity / acceleration output)."""

    name: str = key(doc="Unique name of the point.")
    position: Vec3 = key(unit="m", doc="Position in the gearbox frame (snapped to the nearest surface node).")


@dataclass(frozen=True, kw_only=True)
class HousingMass:
    """A heavy part the housing carries without the mesh holding its geometry (a steel motor stator with its
    magnets bolted to a plastic housing, a cover): its mass spread evenly over the housing mesh nodes inside an
    axis-aligned box region, as lumped translational masses (it adds inertia, no stiffness). Box housings only."""

    name: str = key(doc="Unique name of the part.")
    region_min: Vec3 = key(unit="m", doc="Minimum corner of the region (gearbox frame) whose mesh nodes carry it.")
    region_max: Vec3 = key(unit="m", doc="Maximum corner of the region (gearbox frame), > region_min in x, y and z.")
    mass: float = key(unit="kg", doc="Mass of the part.", greater_than=0.0, maximum=1e4)


INTERFACE_KINDS = ("RBE2", "RBE3")


@dataclass(frozen=True, kw_only=True)
class Housing:
    """The housing that carries the outer rings of the bearings."""

    kind: str = key(
        "rigid",
        doc="'rigid' (bearing outer rings fixed to ground), 'box' (built-in parametric mesh), 'shell' (the box as a "
        "two-part cast shell with a bolted flange), 'fe' (imported FE model) or 'step' (meshed from a STEP file).",
        choices=("rigid", "box", "shell", "fe", "step"),
    )
    material: str = key("aluminium", doc=MATERIAL_DOC)
    modes: int = key(40, doc="Fixed-interface normal modes of the reduced housing.", minimum=0, maximum=2000)
    cutoff_frequency: float = key(
        0.0, "Hz", "Keep the normal modes below this frequency (0 = use 'modes').", minimum=0.0
    )
    modal_damping: float = key(
        0.02,
        doc="Modal damping ratio of every housing mode: of each Craig-Bampton component mode (fixed-interface "
        "modes, modes of the interface block) for formulation = 'linear', of each mode of the free reduced body "
        "for 'ffrf'.",
        minimum=0.0,
        maximum=1.0,
    )
    interface: str = key(
        "RBE2",
        doc="Coupling of the bore nodes at a bearing interface: RBE2 (rigid) or RBE3 (weighted average).",
        choices=INTERFACE_KINDS,
    )
    interfaces: NameMap = key(
        (),
        doc="Inline table: bearing or mount name -> 'RBE2' or 'RBE3', the coupling of that interface (bore of a "
        "bearing in the housing, face of a mount) instead of 'interface'; kinds may be mixed in one housing, "
        'e.g. { foot_1 = "RBE3" }.',
        choices=INTERFACE_KINDS,
    )
    formulation: str = key(
        "linear",
        doc="'linear': Craig-Bampton superelement with a rigid node per interface (small motion about the "
        "reference: a mounted housing moves micrometres); 'ffrf': Exudyn's floating-frame body with "
        "superelement markers (large rigid motion), slower per step (measured by "
        "scripts/bench/bench_housing_modes.py).",
        choices=("linear", "ffrf"),
    )
    box: Box = key(Box(), doc="Parametric box geometry (the walls of a shell).", used_when=("kind", "box", "shell"))
    shell: Shell = key(Shell(), doc="Split and flange of a two-part shell.", used_when=("kind", "shell"))
    fe: FEImport = key(FEImport(), doc="Imported FE model.", used_when=("kind", "fe"))
    step: StepImport = key(StepImport(), doc="Housing from a STEP file.", used_when=("kind", "step"))
    mounts: tuple[Mount, ...] = key((), doc="Supports to ground.")
    points: tuple[Point, ...] = key((), doc="Named measurement points.")
    masses: tuple[HousingMass, ...] = key(
        (), doc="Heavy parts carried by the housing as distributed masses (kind = 'box' only)."
    )

    @property
    def flexible(self) -> bool:
        return self.kind != "rigid"

    def interface_kind(self, name: str) -> str:
        """Coupling ('RBE2' or 'RBE3') of the interface of the bearing or mount ``name``:
        its ``interfaces`` entry, else ``interface``."""
        return dict(self.interfaces).get(name, self.interface)


@dataclass(frozen=True, kw_only=True)
class Clutch:
    """A clutch between two coaxial shafts: engaged = rigid torsional coupling, disengaged = free."""

    name: str = key(doc="Unique name of the clutch.")
    shaft: str = key(doc="Shaft that carries the clutch (its drive side).")
    axial_position: float = key(unit="m", doc="Station of the clutch pack from the shaft start.", minimum=0.0)
    shaft_b: str = key(
        "",
        doc="Coaxial shaft on the other side of the clutch; empty = the clutch's driven side is a pack (gear, "
        "drum) that rides on 'shaft'.",
    )
    engaged: bool = key(True, doc="Locked (rigid torsional coupling) or open (the driven side spins freely).")
    torsional_stiffness: float = key(1e7, "N m/rad", "Torsional stiffness of an engaged clutch.", greater_than=0.0)
    pack_mass: float = key(0.0, "kg", "Mass of the driven-side pack that rides on 'shaft'.", minimum=0.0)
    pack_inertia: float = key(0.0, "kg m^2", "Polar inertia of the driven-side pack.", minimum=0.0)


@dataclass(frozen=True, kw_only=True)
class Drive:
    """The drive on the input shaft: a kinematic speed source, or a motor with its rotor, coupling and speed
    controller as on a test rig or in a vehicle."""

    shaft: str = key(doc="Input shaft.")
    speed_rpm: float = key(unit="rpm", doc="Nominal input speed.", greater_than=0.0, maximum=1e5)
    kind: str = key(
        "kinematic",
        doc="'kinematic': the input shaft's spin follows the speed profile exactly (a constraint: an infinitely "
        "stiff drive that filters out all drive torsion and absorbs any torque ripple of the input); 'motor': a "
        "motor rotor (motor_inertia) joined to the input shaft by a torsional coupling (coupling_stiffness, "
        "coupling_damping), its speed held by a PI controller (controller_*) acting on the rotor.",
        choices=("kinematic", "motor"),
    )
    motor_inertia: float = key(
        0.0,
        "kg m^2",
        "Polar moment of inertia of the motor rotor (kind 'motor'). With coupling_stiffness 0 the rotor sits on "
        "the input shaft and its inertia is added to it (0: the controller acts on the input shaft alone).",
        minimum=0.0,
        maximum=1e6,
    )
    coupling_stiffness: float = key(
        0.0,
        "N m/rad",
        "Torsional stiffness of the coupling between the motor rotor and the input shaft (kind 'motor'; 0: a rigid "
        "connection, the rotor on the input shaft).",
        minimum=0.0,
        maximum=1e12,
    )
    coupling_damping: float = key(
        0.0, "N m s/rad", "Viscous damping of the motor coupling (kind 'motor').", minimum=0.0, maximum=1e9
    )
    controller_bandwidth: float = key(
        10.0,
        "Hz",
        "Crossover frequency f_c of the PI speed loop (kind 'motor'), used where controller_kp or controller_ki "
        "is 0: kp = 2 pi f_c J, ki = kp 2 pi f_c / 4, with J the inertia of the whole driveline referred to the "
        "motor (a speed loop with its integral corner a quarter of its crossover).",
        greater_than=0.0,
        maximum=1e5,
    )
    controller_kp: float = key(
        0.0,
        "N m s/rad",
        "Proportional gain of the PI speed controller: torque per speed error of the rotor (0: from "
        "controller_bandwidth).",
        minimum=0.0,
    )
    controller_ki: float = key(
        0.0,
        "N m/rad",
        "Integral gain of the PI speed controller: torque per integrated speed error, i.e. per angle error of the "
        "rotor against the speed profile (0: from controller_bandwidth). A loaded start begins with the integral at "
        "the steady motor torque (the load's power at the start speed through the gear ratio), the rotor on its "
        "reference angle.",
        minimum=0.0,
    )


@dataclass(frozen=True, kw_only=True)
class Load:
    """The load on the output shaft: T = torque + c1 w + c2 w^2 (road load), opposing the rotation; optionally
    through a load machine (dynamometer, generator) with its own inertia and coupling."""

    shaft: str = key(doc="Output shaft.")
    torque: float = key(unit="N m", doc="Nominal load torque at the output.", minimum=0.0, maximum=1e7)
    linear_coefficient: float = key(0.0, "N m s/rad", "Speed-proportional part c1.", minimum=0.0)
    quadratic_coefficient: float = key(0.0, "N m s^2/rad^2", "Speed-squared part c2.", minimum=0.0)
    machine_inertia: float = key(
        0.0,
        "kg m^2",
        "Polar moment of inertia of a load machine joined to the output shaft by a torsional coupling "
        "(coupling_stiffness > 0); the load torque then acts on the machine (0: on the output shaft).",
        minimum=0.0,
        maximum=1e6,
    )
    coupling_stiffness: float = key(
        0.0,
        "N m/rad",
        "Torsional stiffness of the coupling between the output shaft and the load machine (0: no load machine).",
        minimum=0.0,
        maximum=1e12,
    )
    coupling_damping: float = key(0.0, "N m s/rad", "Viscous damping of the load coupling.", minimum=0.0, maximum=1e9)
    control: str = key(
        "torque",
        doc="'torque': the load machine (or the output shaft) is loaded by the road-load torque; 'speed': a PI "
        "controller holds the load machine at the output speed of the speed profile, with the road-load torque "
        "as its feed-forward (a dynamometer in speed mode; needs a load machine).",
        choices=("torque", "speed"),
    )
    controller_bandwidth: float = key(
        10.0,
        "Hz",
        "Crossover frequency of the load machine's PI speed loop (control 'speed'), as drive.controller_bandwidth "
        "with the machine's inertia.",
        greater_than=0.0,
        maximum=1e5,
    )


@dataclass(frozen=True, kw_only=True)
class TorqueRipple:
    """Engine torque ripple on a shaft: sum_k A_k sin(o_k theta + phi_k), theta the shaft angle."""

    shaft: str = key(doc="Shaft that receives the ripple.")
    orders: tuple[float, ...] = key(
        doc="Orders o_k of the shaft speed (e.g. 4 for an 8-cylinder four-stroke engine).", minimum=0.0
    )
    amplitudes: tuple[float, ...] = key(unit="N m", doc="Amplitudes A_k.", minimum=0.0)
    phases_deg: tuple[float, ...] = key((), "deg", "Phases phi_k (default 0).")


@dataclass(frozen=True, kw_only=True)
class Imbalance:
    """A rotor imbalance m r at an axial station: rotating force m r w^2."""

    shaft: str = key(doc="Shaft.")
    axial_position: float = key(unit="m", doc="Station from the shaft start.", minimum=0.0)
    mass_radius: float = key(unit="kg m", doc="Imbalance m r.", minimum=0.0, maximum=10.0)
    phase_deg: float = key(0.0, "deg", "Angular position at t = 0.")


@dataclass(frozen=True, kw_only=True)
class Eccentricity:
    """A gear eccentricity: a once-per-revolution transmission-error component e sin(theta + phi) on the line
    of action."""

    gear: str = key(doc="Gear with the eccentricity.")
    amplitude: float = key(unit="m", doc="Eccentricity e.", minimum=0.0, maximum=1e-2)
    phase_deg: float = key(0.0, "deg", "Phase.")


@dataclass(frozen=True, kw_only=True)
class HarmonicForce:
    """An external harmonic force (shaker, electromagnetic radial force): F(t) = d sum_k A_k sin(w_k t +
    phi_k), with w_k from orders of the drive shaft speed or from fixed frequencies; applied to a shaft
    station or a housing point."""

    name: str = key(doc="Name of the force.")
    shaft: str = key("", doc="Shaft that receives the force (empty = the housing point 'point').")
    axial_position: float = key(0.0, "m", "Station on the shaft.", minimum=0.0)
    point: str = key("", doc="Housing measurement point that receives the force (when 'shaft' is empty).")
    direction: Vec3 = key(
        (1.0, 0.0, 0.0), "-", "Direction of the force in the gearbox frame (normalised).", normalise=True
    )
    orders: tuple[float, ...] = key(
        (), doc="Orders of the drive shaft speed (give orders or frequencies).", minimum=0.0
    )
    frequencies: tuple[float, ...] = key((), "Hz", "Fixed frequencies (give orders or frequencies).", minimum=0.0)
    amplitudes: tuple[float, ...] = key(unit="N", doc="Amplitudes A_k.", minimum=0.0)
    phases_deg: tuple[float, ...] = key((), "deg", "Phases phi_k (default 0).")


@dataclass(frozen=True, kw_only=True)
class MaxwellPressure:
    """The radial electromagnetic (Maxwell) pressure of an electric motor on its stator, as a surface load on the
    flexible housing: every outer-skin face of the housing whose centroid lies in the region and whose normal is
    radial (less than 45 deg from the plane across the shaft axis: the stator's radial surface) carries
    ``p(t) cos(m (theta - theta_0)) A n_in`` with ``p(t) = sum_k P_k sin(o_k theta_drive + phi_k)``, ``A`` the
    face area, ``n_in`` its inward normal (a positive pressure pulls the wall toward the rotor), ``theta`` the
    face centroid's angle about the shaft axis from ``reference_direction`` and ``m`` the circumferential order
    (0: uniform, 2: the two-pole pattern of two ferrites). Ignored with a rigid housing."""

    name: str = key(doc="Name of the pressure load.")
    shaft: str = key(doc="The motor's rotor shaft: its axis is the axis of the pattern.")
    region_min: Vec3 = key(unit="m", doc="Minimum corner of the stator region (gearbox frame).")
    region_max: Vec3 = key(unit="m", doc="Maximum corner of the stator region (gearbox frame), > region_min.")
    orders: tuple[float, ...] = key(doc="Orders o_k of the drive shaft speed (H10, H20, H30: 10, 20, 30).", minimum=0.0)
    pressures: tuple[float, ...] = key(unit="Pa", doc="Pressure amplitudes P_k, one per order.", minimum=0.0)
    phases_deg: tuple[float, ...] = key((), "deg", "Phases phi_k (default 0).")
    circumferential_order: int = key(
        0, doc="Circumferential order m of the pattern (0 = uniform).", minimum=0, maximum=64
    )
    reference_direction: Vec3 = key(
        (0.0, 1.0, 0.0),
        "-",
        "Direction of theta = 0 (gearbox frame; its part across the shaft axis is used).",
        normalise=True,
    )
    angle_deg: float = key(0.0, "deg", "Angle theta_0 of the pattern's maximum.")


@dataclass(frozen=True, kw_only=True)
class Excitations:
    """Excitations beyond the mesh: torque ripple, imbalance, gear eccentricity, external harmonic forces, Maxwell
    pressure on a stator."""

    torque_ripple: tuple[TorqueRipple, ...] = key((), doc="Torque ripple entries.")
    imbalance: tuple[Imbalance, ...] = key((), doc="Imbalance entries.")
    eccentricity: tuple[Eccentricity, ...] = key((), doc="Gear eccentricity entries.")
    harmonic_force: tuple[HarmonicForce, ...] = key((), doc="External harmonic forces.")
    maxwell_pressure: tuple[MaxwellPressure, ...] = key(
        (), doc="Radial electromagnetic pressure on the stator region of the housing."
    )


@dataclass(frozen=True, kw_only=True)
class OperatingPoint:
    """A steady operating point: constant input speed and output torque."""

    name: str = key(doc="Unique name.")
    speed_rpm: float = key(unit="rpm", doc="Input speed.", greater_than=0.0, maximum=1e5)
    torque: float = key(unit="N m", doc="Output load torque.", minimum=0.0, maximum=1e7)
    duration: float = key(
        0.1,
        "s",
        "Recorded duration of the steady state (at least the two windows that show it steady, see "
        "solver.settle_tolerance).",
        greater_than=0.0,
        maximum=3600.0,
    )
    settle_time: float = key(
        0.05,
        "s",
        "Longest unrecorded settling before the recording starts; the run starts at its periodic steady state "
        "(static equilibrium plus the linear steady-state response), so it is mostly not needed.",
        minimum=0.0,
        maximum=3600.0,
    )


@dataclass(frozen=True, kw_only=True)
class Runup:
    """A speed ramp at constant output torque."""

    name: str = key(doc="Unique name.")
    from_rpm: float = key(unit="rpm", doc="Start speed.", minimum=0.0, maximum=1e5)
    to_rpm: float = key(unit="rpm", doc="End speed.", minimum=0.0, maximum=1e5)
    time: float = key(unit="s", doc="Ramp duration.", greater_than=0.0, maximum=3600.0)
    torque: float = key(unit="N m", doc="Output load torque.", minimum=0.0, maximum=1e7)
    settle_time: float = key(
        0.1,
        "s",
        "Longest unrecorded settling at the start speed before the ramp: at least two settling windows (whole "
        "periods of the excitation, solver.settle_tolerance), to show the start steady; it ends as soon as the "
        "start is steady (the sliced meshes' lightly damped tilt modes took 0.08 s on the quick start).",
        minimum=0.0,
        maximum=3600.0,
    )


@dataclass(frozen=True, kw_only=True)
class Solver:
    """Time-integration defaults (the command line can override them)."""

    max_frequency: float = key(
        5000.0, "Hz", "Highest frequency of interest; sets the step and the mesh size.", minimum=10.0, maximum=1e6
    )
    steps_per_period: float = key(20.0, doc="Time steps per period of max_frequency.", minimum=4.0, maximum=1000.0)
    time_step: float = key(
        0.0, "s", "Fixed time step (0 = from max_frequency and steps_per_period).", minimum=0.0, maximum=0.1
    )
    spectral_radius: float = key(
        0.9, doc="Generalized-alpha spectral radius at infinity (1 = no numerical damping).", minimum=0.0, maximum=1.0
    )
    record_rate: float = key(
        0.0,
        "Hz",
        "Sample rate of the recorded signals (0 = every step); a segmented run-up needs a whole number of steps per "
        "sample.",
        minimum=0.0,
    )
    newton_tolerance: float = key(
        1e-5,
        doc="Relative tolerance of the Newton iteration of each time step (reduction of the residual): smaller is "
        "more accurate and takes more iterations per step; scripts/bench/bench_newton_tolerance.py measures the "
        "force error and the cost of each setting.",
        minimum=1e-10,
        maximum=0.1,
    )
    settle_tolerance: float = key(
        0.01,
        doc="Largest non-periodic residual of a steady state: the change of any band level (one-third octaves up to "
        "max_frequency) of any bearing force or housing point velocity between two consecutive windows of whole "
        "excitation periods, relative to that signal's fluctuation RMS. The recording starts when it is below this.",
        greater_than=0.0,
        maximum=1.0,
    )

    @property
    def step(self) -> float:
        """The fixed time step [s]."""
        return self.time_step or 1.0 / (self.max_frequency * self.steps_per_period)


@dataclass(frozen=True, kw_only=True)
class Meta:
    """Name and description of the model."""

    name: str = key(doc="Short name of the gearbox model.")
    description: str = key("", doc="Free text: what the model represents and where its numbers come from.")
    source: str = key("", doc="Reference (paper, drawing) the numbers come from.")


@dataclass(frozen=True, kw_only=True)
class GearboxModel:
    """A whole gearbox model: the top level of a model file, and the single source of truth downstream of
    the loader.

    Attributes
    ----------
    path : str
        File the model was loaded from ("" when built in code).
    sha256 : str
        Hash of the file's bytes, carried into every result.
    text : str
        The model file's text, attached to recordings.
    allowed_paths : tuple of str
        Folders besides the model file's own folder tree where files the model names may lie (the
        command line's ``--allow-path``; see :mod:`mbs_gearbox.model.paths`).
    """

    meta: Meta = key(doc="Name and description.")
    materials: tuple[Material, ...] = key(
        PREDEFINED_MATERIALS,
        doc="Named materials, [materials.<name>] tables; they replace or add to the predefined ones.",
        keyed_by="name",
    )
    shafts: tuple[Shaft, ...] = key(doc="Shafts.")
    gears: tuple[Gear, ...] = key((), doc="Gears.")
    gear_pairs: tuple[GearPair, ...] = key((), doc="Gear meshes.")
    disks: tuple[Disk, ...] = key((), doc="Rigid disks on the shafts.")
    bearings: tuple[Bearing, ...] = key(doc="Bearings.")
    housing: Housing = key(Housing(), doc="Housing.")
    clutches: tuple[Clutch, ...] = key((), doc="Clutches.")
    drive: Drive = key(doc="Input drive.")
    load: Load = key(doc="Output load.")
    excitations: Excitations = key(Excitations(), doc="Additional excitations.")
    operating_points: tuple[OperatingPoint, ...] = key((), doc="Operating points.")
    runups: tuple[Runup, ...] = key((), doc="Run-ups.")
    solver: Solver = key(Solver(), doc="Solver defaults.")
    path: str = field(default="")
    sha256: str = field(default="")
    text: str = field(default="")
    allowed_paths: tuple[str, ...] = field(default=())

    def material(self, name: str) -> Material:
        return _by_name(self.materials, name, "material")

    def shaft(self, name: str) -> Shaft:
        return _by_name(self.shafts, name, "shaft")

    def gear(self, name: str) -> Gear:
        return _by_name(self.gears, name, "gear")

    def bearing(self, name: str) -> Bearing:
        return _by_name(self.bearings, name, "bearing")

    def gear_pair(self, name: str) -> GearPair:
        return _by_name(self.gear_pairs, name, "gear pair")

    def gears_on(self, shaft: str) -> tuple[Gear, ...]:
        return tuple(g for g in self.gears if g.shaft == shaft)

    def disks_on(self, shaft: str) -> tuple[Disk, ...]:
        return tuple(d for d in self.disks if d.shaft == shaft)

    def bearings_on(self, shaft: str) -> tuple[Bearing, ...]:
        return tuple(b for b in self.bearings if b.shaft == shaft)


def _by_name(items, name: str, what: str):
    for it in items:
        if it.name == name:
            return it
    raise KeyError(f"no {what} named {name!r}; known: {', '.join(i.name for i in items)}")
