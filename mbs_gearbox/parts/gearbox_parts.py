"""Everything the simulation derives from a model before any engine: :func:`derive` -> :class:`GearboxParts`.

Per gear pair the ISO 21771 geometry, ISO 6336 stiffness and the STE / mesh-stiffness table; per shaft its
speed ratio and rigid mass properties; the static mesh forces that the load torque causes. Geometric
inconsistencies (centre distance vs shaft positions, undercut, contact ratio < 1, interference) are
reported as one :class:`~mbs_gearbox.model.ModelError` with the key path of every pair.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .. import gears
from ..model import GearboxModel
from ..model.errors import IssueList
from .drivetrain import mesh_forces, output_torque, shaft_speed_ratios
from .gearing import PairPart, _mesh_table, _pair_geometry, iso_line_load, pair_slices
from .mass import MassProperties, shaft_mass_properties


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


def _check_speed_tables(model: GearboxModel, ratios: dict[str, float], issues: IssueList) -> None:
    """Every speed table of a linear bearing covers the speeds its shaft turns at: the drive's, the operating
    points' and the run-ups' (input speeds times the shaft's speed ratio)."""
    inputs = {"drive.speed_rpm": model.drive.speed_rpm}
    inputs |= {f"operating point {o.name!r}": o.speed_rpm for o in model.operating_points}
    for r in model.runups:
        inputs |= {f"run-up {r.name!r} (from_rpm)": r.from_rpm, f"run-up {r.name!r} (to_rpm)": r.to_rpm}
    for i, b in enumerate(model.bearings):
        table = b.coefficients.speed_rpm
        if b.type != "linear" or not table:
            continue
        for what, rpm in inputs.items():
            n = abs(ratios[b.shaft]) * rpm
            if not table[0] - 1e-9 <= n <= table[-1] + 1e-9:
                issues.add(
                    f"bearings[{i}].coefficients.speed_rpm",
                    f"the table covers {table[0]:g} to {table[-1]:g} rpm but shaft {b.shaft!r} turns at {n:g} rpm at "
                    f"{what}; extend the table over every speed the model runs",
                )
                break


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
    _check_speed_tables(model, ratios, issues)
    issues.raise_if_any()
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
        table = _mesh_table(model, p, geo, max(f_max[p.name], forces[p.name], 1.0), ratios)
        slices = pair_slices(p, table, f"gear_pairs[{i}].slices", issues)
        iso = None
        if geo is not None:
            iso = gears.iso6336_stiffness(geo, line_load=iso_line_load(geo, forces[p.name]))
        rb1 = geo.r_b1 if geo is not None else g1.reference_diameter / 2
        rb2 = geo.r_b2 if geo is not None else g2.reference_diameter / 2
        pairs.append(
            PairPart(p, i, geo, table, iso, forces[p.name], g1.shaft, g2.shaft, g1.teeth, g2.teeth, rb1, rb2, slices)
        )
    issues.raise_if_any()
    mass = {s.name: shaft_mass_properties(model, s) for s in model.shafts}
    return GearboxParts(model, tuple(pairs), ratios, mass, t_in, t_out, tuple(notes))
