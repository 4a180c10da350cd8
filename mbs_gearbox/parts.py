"""The gearbox's parts derived from the model with the physics packages.

:func:`derive` turns a :class:`~mbs_gearbox.model.GearboxModel` into what the assembly and the
reports need: per gear pair the ISO 21771 geometry, ISO 6336 stiffness and the STE / mesh-stiffness
table; per bearing its geometry for the rolling-bearing model; per shaft its speed ratio and rigid
mass properties; the static mesh forces that the load torque causes. Geometric inconsistencies
(centre distance vs shaft positions, undercut, contact ratio < 1, interference) are reported as a
:class:`~mbs_gearbox.model.ModelError` with the key path of the pair, all at once.

This layer sits between ``model/`` (which knows no physics) and ``gears/``/``bearings/`` (which know
no model file).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import bearings, gears
from .model import Bearing, GearboxModel, GearPair, Shaft
from .model.errors import IssueList


@dataclass(frozen=True)
class PairPart:
    """A gear pair with everything its force element needs.

    Attributes
    ----------
    pair : GearPair
        The model entry.
    index : int
        Position in ``model.gear_pairs`` (for key paths).
    geometry : gears.PairGeometry or None
        Involute geometry (None for a worm pair).
    table : gears.MeshTable
        STE / mesh-stiffness table over mesh position and load.
    iso : gears.Iso6336Stiffness or None
        ISO 6336-1 stiffness at the nominal load.
    nominal_force : float
        Force along the transverse line of action at the model's load torque [N].
    driving_shaft, driven_shaft : str
        Shafts of the two gears.
    """

    pair: GearPair
    index: int
    geometry: gears.PairGeometry | None
    table: gears.MeshTable
    iso: gears.Iso6336Stiffness | None
    nominal_force: float
    driving_shaft: str
    driven_shaft: str
    z_driving: int
    z_driven: int
    r_b_driving: float
    r_b_driven: float

    @property
    def name(self) -> str:
        return self.pair.name

    def mesh_stiffness(self, load: float | None = None) -> float:
        """Mean mesh stiffness at ``load`` (default: nominal) [N/m]."""
        load = self.nominal_force if load is None else load
        return self.table.mean_stiffness(float(np.clip(load, self.table.load[0], self.table.load[-1])))

    def ste_peak_to_peak(self, load: float | None = None) -> float:
        load = self.nominal_force if load is None else load
        return self.table.ste_peak_to_peak(float(np.clip(load, self.table.load[0], self.table.load[-1])))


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


@dataclass(frozen=True)
class GearboxParts:
    """Everything derived from a model; see :func:`derive`."""

    model: GearboxModel
    pairs: tuple[PairPart, ...]
    ratios: dict[str, float]
    mass: dict[str, MassProperties]
    input_torque: float
    output_torque: float
    warnings: tuple[str, ...] = field(default_factory=tuple)

    def pair(self, name: str) -> PairPart:
        for p in self.pairs:
            if p.name == name:
                return p
        raise KeyError(name)

    def mesh_frequency(self, pair: str, input_rpm: float) -> float:
        """Mesh frequency of ``pair`` at the input speed ``input_rpm`` [Hz]."""
        p = self.pair(pair)
        return abs(self.ratios[p.driving_shaft]) * input_rpm / 60.0 * p.z_driving

    def mesh_order(self, pair: str) -> float:
        """Mesh order of ``pair`` relative to the input shaft."""
        p = self.pair(pair)
        return abs(self.ratios[p.driving_shaft]) * p.z_driving


def derive(model: GearboxModel, torque: float | None = None) -> GearboxParts:
    """Derive the parts of a gearbox and check its geometric consistency.

    Parameters
    ----------
    model : GearboxModel
    torque : float, optional
        Output torque the tables must cover beyond the model's own load, operating points and
        run-ups [N m].

    Raises
    ------
    ModelError
        For every pair whose geometry is inconsistent (all reported together).

    Examples
    --------
    >>> from mbs_gearbox.model import load
    >>> parts = derive(load("models/quickstart.toml"))   # doctest: +SKIP
    >>> round(parts.pairs[0].geometry.a_w * 1e3, 2)       # doctest: +SKIP
    95.0
    """
    issues = IssueList(model.path or "<model>")
    notes: list[str] = []
    geometries: dict[str, gears.PairGeometry | None] = {}
    for i, p in enumerate(model.gear_pairs):
        geometries[p.name] = _pair_geometry(model, p, i, issues, notes)
    issues.raise_if_any()

    ratios = shaft_speed_ratios(model)
    t_out = output_torque(model, model.drive.speed_rpm, ratios)
    forces, t_in = mesh_forces(model, geometries, t_out)
    t_max = max(
        [output_torque(model, model.drive.speed_rpm, ratios), torque or 0.0]
        + [output_torque(model, o.speed_rpm, ratios, o.torque) for o in model.operating_points]
        + [output_torque(model, max(r.from_rpm, r.to_rpm), ratios, r.torque) for r in model.runups]
    )
    f_max, _ = mesh_forces(model, geometries, t_max) if t_max > 0 else (forces, t_in)

    pairs = []
    for i, p in enumerate(model.gear_pairs):
        g1, g2 = model.gear(p.driving), model.gear(p.driven)
        geo = geometries[p.name]
        table = _mesh_table(model, p, geo, max(f_max[p.name], forces[p.name], 1.0))
        iso = None
        if geo is not None:
            line_load = forces[p.name] * math.cos(geo.alpha_wt) / geo.b if forces[p.name] > 0 else None
            iso = gears.iso6336_stiffness(geo, line_load=line_load)
        rb1 = geo.r_b1 if geo is not None else g1.reference_diameter / 2
        rb2 = geo.r_b2 if geo is not None else g2.reference_diameter / 2
        pairs.append(PairPart(p, i, geo, table, iso, forces[p.name], g1.shaft, g2.shaft, g1.teeth, g2.teeth, rb1, rb2))
    mass = {s.name: shaft_mass_properties(model, s) for s in model.shafts}
    return GearboxParts(model, tuple(pairs), ratios, mass, t_in, t_out, tuple(notes))


# --- geometry ------------------------------------------------------------------------------------


def _pair_geometry(
    model: GearboxModel, p: GearPair, i: int, issues: IssueList, notes: list[str]
) -> gears.PairGeometry | None:
    key = f"gear_pairs[{i}]"
    if p.kind == "worm":
        try:
            worm_pair_geometry(model, p.name)
        except ValueError as exc:
            issues.add(key, f"worm pair {p.name!r}: {exc}")
        return None
    g1, g2 = model.gear(p.driving), model.gear(p.driven)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            geo = gears.pair_geometry(
                g1.teeth,
                g2.teeth,
                g1.normal_module,
                g1.normal_pressure_angle,
                g1.helix_angle,
                x1=g1.profile_shift,
                x2=g2.profile_shift,
                b1=g1.face_width,
                b2=g2.face_width,
                d_a1=g1.tip_diameter or None,
                d_a2=g2.tip_diameter or None,
                d_f1=g1.root_diameter or None,
                d_f2=g2.root_diameter or None,
            )
        notes.extend(f"{key} ({p.name}): {w.message}" for w in caught)
    except ValueError as exc:
        issues.add(key, f"gears {g1.name!r}/{g2.name!r}: {exc}")
        return None
    s1, s2 = model.shaft(g1.shaft), model.shaft(g2.shaft)
    distance = axis_distance(s1, s2)
    if abs(distance - geo.a_w) > p.centre_distance_tolerance:
        issues.add(
            key,
            f"the shafts {s1.name!r} and {s2.name!r} are {distance * 1e3:.4f} mm apart but the "
            f"working centre distance from the profile shifts (x = {g1.profile_shift:g}, "
            f"{g2.profile_shift:g}) is {geo.a_w * 1e3:.4f} mm; allowed difference "
            f"{p.centre_distance_tolerance * 1e3:g} mm (centre_distance_tolerance)",
        )
    for g, s, d_f in ((g1, s1, geo.d_f1), (g2, s2, geo.d_f2)):
        bore = g.bore or s.diameter_at(g.axial_position)
        if bore >= d_f:
            what = "bore" if g.bore else f"shaft {s.name!r} diameter at the seat (bore = 0)"
            issues.add(
                f"gears[{model.gears.index(g)}].bore",
                f"the gear body has no rim: its {what} {bore * 1e3:.4g} mm is not smaller than its root "
                f"diameter {d_f * 1e3:.4g} mm",
            )
    c1 = s1.point(g1.axial_position)
    c2 = s2.point(g2.axial_position)
    axial = abs(float(np.dot(c2 - c1, s1.direction)))
    if axial > 0.5 * max(g1.face_width, g2.face_width):
        issues.add(
            key,
            f"the gears {g1.name!r} and {g2.name!r} are {axial * 1e3:.2f} mm apart along the axis; "
            "their face-width centres must lie within half a face width",
        )
    return geo


def worm_pair_geometry(model: GearboxModel, pair_name: str) -> gears.WormGeometry:
    """:class:`~mbs_gearbox.gears.worm.WormGeometry` of a model worm pair.

    Worm starts = teeth of the driving gear, wheel teeth = teeth of the driven gear, axial module =
    the wheel's ``normal_module`` (read as the transverse module of the wheel = axial module of the
    worm), normal pressure angle of the worm gear, centre distance from the shaft axes.
    """
    pair = next(p for p in model.gear_pairs if p.name == pair_name)
    g1, g2 = model.gear(pair.driving), model.gear(pair.driven)
    s1, s2 = model.shaft(g1.shaft), model.shaft(g2.shaft)
    e1 = np.asarray(s1.direction, float) / np.linalg.norm(s1.direction)
    e2 = np.asarray(s2.direction, float) / np.linalg.norm(s2.direction)
    ec = np.cross(e1, e2)
    a = abs(float((s2.point(g2.axial_position) - s1.point(g1.axial_position)) @ ec))
    return gears.worm_geometry(g1.teeth, g2.teeth, g2.normal_module, a, g1.normal_pressure_angle)


def worm_normal_force(model: GearboxModel, pair_name: str, tangential_force: float) -> float:
    """Normal tooth force [N] from the wheel tangential force of :func:`mbs_gearbox.parts.mesh_forces`."""
    geo = worm_pair_geometry(model, pair_name)
    return float(tangential_force) / (math.cos(geo.alpha_n) * math.cos(geo.lead_angle))


def axis_distance(a: Shaft, b: Shaft) -> float:
    """Distance between two parallel shaft axes [m]."""
    d = np.asarray(b.position) - np.asarray(a.position)
    e = np.asarray(a.direction)
    return float(np.linalg.norm(d - np.dot(d, e) * e))


def _modifications(model: GearboxModel, p: GearPair, geo: gears.PairGeometry) -> gears.Modifications:
    m1 = model.gear(p.driving).microgeometry
    m2 = model.gear(p.driven).microgeometry
    long_relief = max(geo.g_alpha - geo.p_bt, 0.1 * geo.g_alpha)  # tip to the single-contact point

    def length(m) -> float:
        return m.tip_relief_length or long_relief if m.tip_relief > 0 else 0.0

    return gears.Modifications(
        tip_relief1=m1.tip_relief,
        tip_length1=length(m1),
        tip_relief2=m2.tip_relief,
        tip_length2=length(m2),
        crowning=m1.crowning + m2.crowning,
    )


def _mesh_table(model: GearboxModel, p: GearPair, geo: gears.PairGeometry | None, f_max: float) -> gears.MeshTable:
    spec = p.table
    if spec.file:
        path = Path(spec.file)
        if not path.is_absolute() and model.path:
            path = Path(model.path).parent / path
        return gears.load_npz(path) if path.suffix == ".npz" else gears.load_csv(path)
    loads = np.linspace(0.0, spec.max_load_factor * f_max, spec.loads)
    if geo is None:  # worm pair: constant-stiffness table from mesh_stiffness and its variation
        return constant_stiffness_table(p.mesh_stiffness, p.stiffness_variation, loads, spec.positions)
    if p.mesh_stiffness > 0:
        return constant_stiffness_table(p.mesh_stiffness, p.stiffness_variation, loads, spec.positions)
    g1, g2 = model.gear(p.driving), model.gear(p.driven)
    m1, m2 = model.material(g1.material), model.material(g2.material)
    bores = tuple(g.bore or model.shaft(g.shaft).diameter_at(g.axial_position) for g in (g1, g2))
    return gears.build_mesh_table(
        geo,
        loads,
        n_positions=spec.positions,
        n_slices=spec.slices,
        modifications=_modifications(model, p, geo),
        E=(m1.youngs_modulus, m2.youngs_modulus),
        nu=(m1.poisson_ratio, m2.poisson_ratio),
        bore_diameters=bores,
    )


def constant_stiffness_table(
    k_mean: float, variation: tuple[float, ...], loads: np.ndarray, n_positions: int
) -> gears.MeshTable:
    """A table of a linear mesh whose stiffness varies over the mesh cycle.

    ``k(p) = k_mean (1 + sum_h v_h cos(2 pi h p))``, ``STE(p, F) = F / k(p)``: the form used for the
    worm mesh of seed paper 003 (H1-H5 stiffness fluctuation) and for linearised checks.
    """
    pos = np.arange(n_positions) / n_positions
    k = np.full(n_positions, float(k_mean))
    for h, v in enumerate(variation, start=1):
        k = k + k_mean * v * np.cos(2 * np.pi * h * pos)
    loads = np.asarray(loads, float)
    ste = loads[None, :] / k[:, None]
    return gears.MeshTable(
        position=pos,
        load=loads,
        ste=ste,
        stiffness=np.repeat(k[:, None], loads.size, axis=1),
        provenance={
            "method": "linear mesh k(p) = k_mean (1 + sum v_h cos(2 pi h p))",
            "k_mean_N_per_m": k_mean,
            "variation": list(variation),
        },
    )


# --- bearings ------------------------------------------------------------------------------------

_KINDS = {
    "deep_groove_ball": ("deep_groove_ball", False),
    "angular_contact_ball": ("angular_contact_ball", False),
    "angular_contact_pair": ("angular_contact_ball", True),
    "cylindrical_roller": ("cylindrical_roller", False),
    "tapered_roller": ("tapered_roller", False),
}


def bearing_geometry(model: GearboxModel, b: Bearing) -> bearings.BearingGeometry | None:
    """The rolling-bearing geometry of a model bearing (None for a 'linear' bearing).

    A pair's two rows sit half the pair width apart; a single angular-contact bearing whose
    ``thrust_direction`` is negative is the same geometry in a frame turned about x (the assembly
    turns the frame, see :func:`bearing_frame`).
    """
    if b.type == "linear":
        return None
    kind, pair = _KINDS[b.type]
    return bearings.BearingGeometry(
        kind=kind,
        Z=b.element_count,
        D=b.element_diameter,
        d_m=b.pitch_diameter,
        alpha0=b.contact_angle,
        f_i=b.inner_groove_curvature,
        f_o=b.outer_groove_curvature,
        clearance=b.clearance,
        preload=b.preload if pair else 0.0,
        arrangement=b.arrangement if pair else "single",
        roller_length=b.element_length,
        row_spacing=b.width / 2 if pair else 0.0,
    )


def bearing_frame(model: GearboxModel, b: Bearing) -> np.ndarray:
    """Rotation matrix whose columns are the bearing frame axes in gearbox coordinates.

    z is the shaft axis (reversed for a single bearing whose thrust direction is negative, by a
    half turn about x), x and y are perpendicular to it.
    """
    e = np.asarray(model.shaft(b.shaft).direction)
    helper = np.array([1.0, 0.0, 0.0]) if abs(e[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    ex = helper - np.dot(helper, e) * e
    ex /= np.linalg.norm(ex)
    ey = np.cross(e, ex)
    R = np.column_stack((ex, ey, e))
    if b.thrust_direction == "negative" and b.type in ("angular_contact_ball", "tapered_roller"):
        R = R @ np.diag([1.0, -1.0, -1.0])
    return R


# --- kinematics and statics ----------------------------------------------------------------------


def output_torque(
    model: GearboxModel, input_rpm: float, ratios: dict[str, float] | None = None, torque: float | None = None
) -> float:
    """Total load torque at the output at an input speed: ``T0 + c1 w + c2 w^2`` (road load) [N m].

    ``torque`` is T0 (default the model's ``load.torque``); ``w`` the output speed [rad/s].
    """
    ratios = ratios or shaft_speed_ratios(model)
    t0 = model.load.torque if torque is None else torque
    w = abs(ratios[model.load.shaft] * input_rpm * math.pi / 30.0)
    return t0 + model.load.linear_coefficient * w + model.load.quadratic_coefficient * w * w


def shaft_speed_ratios(model: GearboxModel) -> dict[str, float]:
    """Speed of every shaft relative to the input shaft (signed: an external mesh reverses; a worm
    pair's sign follows from its hand and axes, :func:`mbs_gearbox.gears.worm.worm_speed_sign`).

    Shafts that no engaged clutch or gear pair connects to the input get ``nan``.
    """
    ratio = {model.drive.shaft: 1.0}
    links: list[tuple[str, str, float]] = []
    for p in model.gear_pairs:
        g1, g2 = model.gear(p.driving), model.gear(p.driven)
        if p.kind == "worm":
            s1, s2 = model.shaft(g1.shaft), model.shaft(g2.shaft)
            r = (
                g1.teeth
                / g2.teeth
                * gears.worm_speed_sign(
                    s1.direction, s2.direction, s1.point(g1.axial_position), s2.point(g2.axial_position), g1.hand
                )
            )
        else:
            r = -g1.teeth / g2.teeth
        links.append((g1.shaft, g2.shaft, r))
    for c in model.clutches:
        if c.engaged and c.shaft_b:
            links.append((c.shaft, c.shaft_b, 1.0))
    changed = True
    while changed:
        changed = False
        for a, b, r in links:
            if a in ratio and b not in ratio:
                ratio[b] = ratio[a] * r
                changed = True
            elif b in ratio and a not in ratio:
                ratio[a] = ratio[b] / r
                changed = True
    return {s.name: ratio.get(s.name, math.nan) for s in model.shafts}


def mesh_forces(model: GearboxModel, geometries: dict, output_torque: float) -> tuple[dict[str, float], float]:
    """Static mesh forces along the transverse line of action for an output torque (no losses).

    Each shaft other than the input takes its torque from the pair whose driven gear it carries and
    passes it on through the pairs it drives and its load: ``F_p r_b,driven = sum_q F_q r_b,driving,q
    + T_load``. Returns the forces by pair name and the input torque [N m].
    """
    pairs = list(model.gear_pairs)
    n = len(pairs)
    if n == 0:
        return {}, output_torque if model.load.shaft == model.drive.shaft else 0.0

    def rb(p: GearPair, which: str) -> float:
        geo = geometries.get(p.name)
        g = model.gear(p.driving if which == "driving" else p.driven)
        if geo is None:
            return g.reference_diameter / 2
        return geo.r_b1 if which == "driving" else geo.r_b2

    groups = _rigid_groups(model)
    A = np.zeros((n, n))
    b = np.zeros(n)
    for i, p in enumerate(pairs):
        driven_group = groups[model.gear(p.driven).shaft]
        A[i, i] = rb(p, "driven")
        for j, q in enumerate(pairs):
            if groups[model.gear(q.driving).shaft] == driven_group:
                A[i, j] -= rb(q, "driving")
        if groups[model.load.shaft] == driven_group:
            b[i] = output_torque
    try:
        F = np.linalg.solve(A, b)
    except np.linalg.LinAlgError as exc:
        raise ValueError(
            "the gear train's torque flow is statically indeterminate (several pairs drive one "
            "shaft); mesh forces cannot be derived from the load torque"
        ) from exc
    forces = {p.name: float(f) for p, f in zip(pairs, F)}
    input_group = groups[model.drive.shaft]
    t_in = sum(forces[p.name] * rb(p, "driving") for p in pairs if groups[model.gear(p.driving).shaft] == input_group)
    if groups[model.load.shaft] == input_group:
        t_in += output_torque
    return forces, float(t_in)


def _rigid_groups(model: GearboxModel) -> dict[str, str]:
    """Shafts joined by engaged clutches share one rotation; maps shaft -> group representative."""
    group = {s.name: s.name for s in model.shafts}

    def find(x: str) -> str:
        while group[x] != x:
            x = group[x]
        return x

    for c in model.clutches:
        if c.engaged and c.shaft_b:
            group[find(c.shaft_b)] = find(c.shaft)
    return {s: find(s) for s in group}


# --- mass properties -----------------------------------------------------------------------------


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
    polar = sum(p[2] for p in pieces)
    transverse = sum(p[3] + p[0] * (p[1] - station) ** 2 for p in pieces)
    inertia = transverse * (np.eye(3) - np.outer(e, e)) + polar * np.outer(e, e)
    return MassProperties(mass, shaft.point(station), inertia, polar)
