"""Gear pairs as their force elements need them: geometry, stiffness tables, static STE, mesh vectors.

Per cylindrical pair the ISO 21771 geometry (checked against the shaft positions), the ISO 6336-1
stiffness and the loaded-tooth-contact STE / mesh-stiffness table (or an imported or constant-stiffness
table); per worm pair its geometry from the shaft axes. :func:`mesh_vectors` gives the line-of-action
vectors ``d1, d2`` of a pair in the simulation frame, exactly as both the Exudyn assembly and the
linearised model use them, and :func:`mesh_tilt_vectors` their change across the face width for the
sliced mesh (:data:`MESH_SLICES` slices by default).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import gears
from ..model import GearboxModel, GearPair, Shaft
from ..model.errors import IssueList
from ..model.paths import read_referenced
from .frame import Frame

Z_AXIS = np.array([0.0, 0.0, 1.0])
MESH_SLICES = 11
"""Default slices of a mesh across the face width (``gear_pairs.slices = 0``)."""


def iso_line_load(geo: gears.PairGeometry, force: float) -> float | None:
    """ISO 6336-1 line load ``F_t K_A / b`` (``K_A = 1``) of a force ``force`` along the transverse line of action
    [N/m]: ``F_t`` is tangential at the reference circle, ``F_t = F_bt cos(alpha_t)``; None at no load.

    Examples
    --------
    >>> g = gears.pair_geometry(17, 103, 8e-3, np.radians(20), np.radians(15.8), x1=0.14522, b1=0.1, b2=0.1)
    >>> round(float(iso_line_load(g, 9000.0 / g.r_b1)) / 1e3, 1)   # T_1 = 9 kN m: F_t = 127352 N over 100 mm
    1273.5
    """
    return force * math.cos(geo.alpha_t) / geo.b if force > 0 else None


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
    slices : int
        Slices of the mesh across the face width (1: one point at the face centre).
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
    slices: int = 1

    @property
    def name(self) -> str:
        return self.pair.name

    @property
    def iso_line_load(self) -> float | None:
        """Line load ``F_t / b`` of ISO 6336-1 at the nominal load [N/m] (None: no load or a worm pair)."""
        return iso_line_load(self.geometry, self.nominal_force) if self.geometry is not None else None

    def mesh_stiffness(self, load: float | None = None) -> float:
        """Mean mesh stiffness at ``load`` (default: nominal) [N/m]."""
        load = self.nominal_force if load is None else load
        return self.table.mean_stiffness(float(np.clip(load, self.table.load[0], self.table.load[-1])))

    def ste_peak_to_peak(self, load: float | None = None) -> float:
        load = self.nominal_force if load is None else load
        return self.table.ste_peak_to_peak(float(np.clip(load, self.table.load[0], self.table.load[-1])))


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
                h_a_coef=p.rack.addendum,
                h_f_coef=p.rack.dedendum,
                rho_f_coef=p.rack.root_radius,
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


def face_sign(model: GearboxModel, p: GearPair, ratios: dict[str, float]) -> int:
    """Sign that turns the table's slice positions (``MeshTable.slice_position``: along the face in the direction
    in which the helix moves the contact along the line of action) into positions along the gearbox's common
    shaft axis (the simulation frame's z): the contact line of a helical pair of hand ``h`` driven in the sense
    ``drive`` advances along the line of action by ``h drive tan(beta_b)`` per unit length along the shaft (a spur
    pair: +1)."""
    g1 = model.gear(p.driving)
    if g1.helix_angle == 0.0:
        return 1
    return (1 if g1.hand == "right" else -1) * (1 if ratios[g1.shaft] > 0 else -1)


def pair_slices(p: GearPair, table: gears.MeshTable, key: str, issues: IssueList) -> int:
    """Slices of a mesh across the face: ``p.slices``, or the default (:data:`MESH_SLICES`, at most the table's;
    one point for a table without slices); a count the table cannot give is an issue at ``key``."""
    n = table.n_slices
    if p.slices == 0:
        return min(MESH_SLICES, n) if n else 1
    if p.slices > 1 and n == 0:
        issues.add(
            key,
            f"{p.slices} slices asked for, but the mesh table has no load distribution across the face width "
            "(a worm pair, or an imported table without the slice columns): use slices = 1",
        )
    elif n and p.slices > n:
        issues.add(key, f"must be at most the table's slices ({n}, table.slices or the imported table), got {p.slices}")
    return p.slices


def _modifications(
    model: GearboxModel, p: GearPair, geo: gears.PairGeometry, ratios: dict[str, float]
) -> gears.Modifications:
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
        lead_slope=face_sign(model, p, ratios)
        * sum(
            _axis_sign(model, model.gear(g).shaft) * model.gear(g).microgeometry.lead_slope
            for g in (p.driving, p.driven)
        ),
    )


def _axis_sign(model: GearboxModel, shaft: str) -> float:
    """+1 when ``shaft`` points along the gearbox's common shaft axis (the first shaft's direction, the
    simulation frame's z), -1 against it."""
    return 1.0 if float(np.dot(model.shaft(shaft).direction, model.shafts[0].direction)) > 0 else -1.0


def _mesh_table(
    model: GearboxModel, p: GearPair, geo: gears.PairGeometry | None, f_max: float, ratios: dict[str, float]
) -> gears.MeshTable:
    spec = p.table
    if spec.file:
        key = f"gear_pairs[{[q.name for q in model.gear_pairs].index(p.name)}].table.file"

        def read(path: Path) -> gears.MeshTable:
            return gears.load_npz(path) if path.suffix == ".npz" else gears.load_csv(path)

        return read_referenced(model, key, spec.file, read, "a mesh table (CSV or NPZ, docs/model-format.md)")
    loads = np.linspace(0.0, spec.max_load_factor * f_max, spec.loads)
    if geo is None:  # worm pair: constant-stiffness table from mesh_stiffness and its variation
        return constant_stiffness_table(p.mesh_stiffness, p.stiffness_variation, loads, spec.positions)
    if p.mesh_stiffness > 0:
        return constant_stiffness_table(
            p.mesh_stiffness,
            p.stiffness_variation,
            loads,
            spec.positions,
            face_width=geo.b,
            n_slices=spec.slices,
            modifications=_modifications(model, p, geo, ratios),
        )
    g1, g2 = model.gear(p.driving), model.gear(p.driven)
    m1, m2 = model.material(g1.material), model.material(g2.material)
    bores = tuple(g.bore or model.shaft(g.shaft).diameter_at(g.axial_position) for g in (g1, g2))
    return gears.build_mesh_table(
        geo,
        loads,
        n_positions=spec.positions,
        n_slices=spec.slices,
        modifications=_modifications(model, p, geo, ratios),
        E=(m1.youngs_modulus, m2.youngs_modulus),
        nu=(m1.poisson_ratio, m2.poisson_ratio),
        bore_diameters=bores,
    )


def constant_stiffness_table(
    k_mean: float,
    variation: tuple[float, ...],
    loads: np.ndarray,
    n_positions: int,
    face_width: float = 0.0,
    n_slices: int = 0,
    modifications: gears.Modifications | None = None,
) -> gears.MeshTable:
    """A table of a linear mesh whose stiffness varies over the mesh cycle.

    ``k(p) = k_mean (1 + sum_h v_h cos(2 pi h p))``, ``STE(p, F) = F / k(p)``: the form used for the
    worm mesh of seed paper 003 (H1-H5 stiffness fluctuation) and for linearised checks. With ``n_slices``
    and ``face_width`` the stiffness is uniform across the face: each slice has ``k(p) / n_slices`` and the lead
    modifications' separation (crowning, lead slope) at its centre, and carries ``k(p)/n max(STE - e, 0)``.

    Examples
    --------
    >>> t = constant_stiffness_table(4e8, (), np.array([0.0, 1000.0]), 8, face_width=0.02, n_slices=4)
    >>> t.slice_load[0, 1].round(9).tolist(), (t.slice_position * 1e3).round(9).tolist()
    ([250.0, 250.0, 250.0, 250.0], [-7.5, -2.5, 2.5, 7.5])
    >>> t = constant_stiffness_table(4e8, (), np.array([0.0, 1000.0]), 8, 0.02, 4, gears.Modifications(lead_slope=8e-6))
    >>> t.slice_load[0, 1].round(6).tolist(), round(float(t.ste[0, 1]) * 1e6, 3)  # separations 1, 3, 5, 7 um
    ([533.333333, 333.333333, 133.333333, 0.0], 6.333)
    """
    pos = np.arange(n_positions) / n_positions
    k = np.full(n_positions, float(k_mean))
    for h, v in enumerate(variation, start=1):
        k = k + k_mean * v * np.cos(2 * np.pi * h * pos)
    loads = np.asarray(loads, float)
    ste = loads[None, :] / k[:, None]
    sliced: dict = {}
    if n_slices > 0 and face_width > 0:
        w = face_width / n_slices
        z = -0.5 * face_width + w * (np.arange(n_slices) + 0.5)
        e = gears.lead_separation(modifications or gears.Modifications(), z, face_width)
        ste, slice_load = _uniform_contact(k / n_slices, e, loads)
        sliced = {"slice_load": slice_load, "slice_position": z, "slice_width": np.full(n_slices, w)}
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
        **sliced,
    )


def _uniform_contact(k: np.ndarray, e: np.ndarray, loads: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Approach (P, L) and slice loads (P, L, S) of S equal springs ``k`` (P,) with separations ``e`` (S,) under
    ``loads``: the springs close in the order of their separation (the LTCA's contact problem on a uniform face)."""
    order = np.sort(e)
    closing = k[:, None] * (
        np.arange(order.size)[None, :] * order[None, :] - np.concatenate(([0.0], np.cumsum(order)[:-1]))[None, :]
    )
    m = (closing[:, None, :] <= loads[None, :, None]).sum(axis=2)  # springs closed at each load
    ste = (loads[None, :] / k[:, None] + np.concatenate(([0.0], np.cumsum(order)))[m]) / m
    return ste, k[:, None, None] * np.maximum(ste[:, :, None] - e[None, None, :], 0.0)


def static_ste(table: gears.MeshTable, force: float) -> float:
    """Mean STE over the mesh cycle at the mesh force ``force`` [m] (load interpolation)."""
    f = float(np.clip(force, table.load[0], table.load[-1]))
    return float(np.mean([np.interp(f, table.load, row) for row in table.ste]))


def mesh_vectors(
    model: GearboxModel, ratios: dict[str, float], frame: Frame, pair: PairPart, r1: np.ndarray, r2: np.ndarray
) -> tuple[np.ndarray, np.ndarray, int]:
    """Line-of-action vectors of a pair about the reference points ``r1``, ``r2`` of its two gears' bodies.

    ``d1, d2`` (6 each, simulation frame, force direction and moment arm for global small rotations) give
    the compression ``delta = d1 . q1 - d2 . q2`` of the driving and the driven body's ``[u, phi]`` at
    ``r1``, ``r2`` (a rigid shaft's centre of mass, or a gear centre); the drive sign is +1 when the
    driving gear turns positively about its axis.
    """
    g1, g2 = model.gear(pair.pair.driving), model.gear(pair.pair.driven)
    s1, s2 = model.shaft(g1.shaft), model.shaft(g2.shaft)
    sign = 1 if ratios[g1.shaft] > 0 else -1
    c1 = frame.to_sim(s1.point(g1.axial_position))
    c2 = frame.to_sim(s2.point(g2.axial_position))
    if pair.geometry is None:
        di, dj = gears.worm_line_of_action_vectors(
            worm_pair_geometry(model, pair.name),
            c1,
            frame.to_sim(s1.direction),
            c2,
            frame.to_sim(s2.direction),
            hand=g1.hand,
            drive=sign,
        )
    else:
        di, dj = gears.line_of_action_vectors(
            pair.geometry, gears.GearPose(c1, Z_AXIS), gears.GearPose(c2, Z_AXIS), hand=g1.hand, drive=sign
        )
    f = di[:3]
    d1 = np.concatenate((f, di[3:] + np.cross(c1 - r1, f)))
    d2 = np.concatenate((f, dj[3:] + np.cross(c2 - r2, f)))
    return d1, d2, sign


def mesh_tilt_vectors(model: GearboxModel, ratios: dict[str, float], pair: PairPart, d1: np.ndarray) -> np.ndarray:
    """Change of the line-of-action vectors per metre of the table's slice position (``dz``, 6, simulation frame,
    the same for both gears): the slice at ``zeta`` is compressed by ``(d1 + zeta dz) . q1 - (d2 + zeta dz) . q2``.

    Its contact point lies ``face_sign zeta`` along the shaft axis from the face centre (:func:`face_sign`), so
    ``dz = face_sign [0, e x f]`` with ``f = d1[:3]`` the line-of-action direction and ``e`` the axis; ``e x f``
    is the normal of the plane of action. Zero for a worm pair (one point).
    """
    if pair.geometry is None:
        return np.zeros(6)
    return face_sign(model, pair.pair, ratios) * np.concatenate((np.zeros(3), np.cross(Z_AXIS, d1[:3])))


@dataclass(frozen=True)
class StaticFaceLoad:
    """The load across the face of a sliced mesh in a static state.

    Attributes
    ----------
    misalignment : float
        Extra compression across the face width from the gears' relative tilt [m], growing along the gearbox's
        common shaft axis (the lead slopes of the gears are in the table, not in this number).
    k_h_beta : float
        Face load factor ``w_max / w_m`` of the line load averaged over the mesh cycle.
    load_centre : float
        Centre of that load from the face centre along the common shaft axis [m].
    distribution : gears.FaceLoad
        The solved distribution at each mesh position (slice positions of the table's convention).
    """

    misalignment: float
    k_h_beta: float
    load_centre: float
    distribution: gears.FaceLoad


def static_face_load(
    model: GearboxModel, ratios: dict[str, float], frame: Frame, pair: PairPart, rotations: tuple
) -> StaticFaceLoad:
    """The load across the face of ``pair`` at its nominal force when its two gears are turned by the small
    rotations ``rotations`` (driving, driven gear; gearbox coordinates), e.g. a static solution's shaft tilts.

    The relative tilt in the plane of action adds ``zeta tau`` to the compression of the slice at ``zeta``; the
    sliced law (:func:`mbs_gearbox.gears.face_load`) is solved for the compression that carries the load at every
    mesh position, and the mean line load over the mesh cycle gives K_Hbeta.
    """
    d1, _, _ = mesh_vectors(model, ratios, frame, pair, np.zeros(3), np.zeros(3))
    dz = mesh_tilt_vectors(model, ratios, pair, d1)
    phi1, phi2 = (frame.to_sim(np.asarray(r, float)) for r in rotations)
    tau = float(dz[3:] @ phi1 - dz[3:] @ phi2)
    dist = gears.face_load(pair.table, pair.slices, pair.nominal_force, tau)
    sign = float(face_sign(model, pair.pair, ratios))
    mean = dist.line_load.mean(axis=0)
    F = mean * dist.width
    k = float(gears.peak_line_load(mean) / (F.sum() / dist.width.sum()))
    return StaticFaceLoad(sign * tau * float(dist.width.sum()), k, sign * float(F @ dist.z / F.sum()), dist)
