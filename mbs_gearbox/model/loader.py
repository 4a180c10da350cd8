"""Load a TOML model file into an immutable :class:`GearboxModel`, validating every key.

Validation happens in two passes that both collect every issue before raising one
:class:`ModelError`: the schema pass (unknown keys, missing keys, types, ranges) and the reference
pass (names that must exist, unique names, stations on the shaft, a bearing that fits its seat).
Geometric consistency that needs gear and bearing physics (centre distance, contact ratio,
undercut) is checked by :func:`mbs_gearbox.parts.derive`.
"""

from __future__ import annotations

import hashlib
import math
import tomllib
from pathlib import Path
from typing import Any

from . import gearbox as gb
from .errors import IssueList
from .schema import MATERIAL, PREDEFINED_MATERIALS, ROOT, Field, Table

_TYPE_NAMES = {
    "float": "a number",
    "int": "an integer",
    "bool": "true or false",
    "str": "a string",
    "vec3": "a list of three numbers",
    "floats": "a list of numbers",
    "strs": "a list of strings",
    "table": "a table",
    "tables": "an array of tables ([[...]])",
    "any": "a value",
}


def load(path: str | Path) -> gb.GearboxModel:
    """Load and validate a model file.

    Parameters
    ----------
    path : str or Path
        The TOML model file.

    Returns
    -------
    GearboxModel
        The immutable model.

    Raises
    ------
    ModelError
        Listing every problem found, each with its key path and the allowed values.
    """
    path = Path(path)
    issues = IssueList(str(path))
    try:
        raw_bytes = path.read_bytes()
    except OSError as exc:
        issues.add("", f"cannot read the model file: {exc.strerror or exc}")
        issues.raise_if_any()
    text = raw_bytes.decode("utf-8", errors="replace")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        issues.add("", f"not valid TOML: {exc}")
        issues.raise_if_any()
    return from_dict(data, str(path), issues, text=text, sha256=hashlib.sha256(raw_bytes).hexdigest())


def from_dict(
    data: dict[str, Any], path: str = "<dict>", issues: IssueList | None = None, text: str = "", sha256: str = ""
) -> gb.GearboxModel:
    """Validate a parsed model (the dict a TOML parser returns) and build the model object."""
    issues = issues or IssueList(path)
    values = _check_table(data, ROOT, "", issues)
    materials = _check_materials(data.get("materials", {}), issues)
    issues.raise_if_any()
    _check_references(values, materials, issues)
    issues.raise_if_any()
    return _build(values, materials, path, text, sha256)


# --- schema pass -------------------------------------------------------------------------------


def _key(prefix: str, name: str) -> str:
    return f"{prefix}.{name}" if prefix else name


def _check_table(data: Any, table: Table, prefix: str, issues: IssueList) -> dict[str, Any]:
    """Check one table against its layout; returns the values with defaults filled in."""
    out: dict[str, Any] = {}
    if not isinstance(data, dict):
        issues.add(prefix, f"must be a table, got {type(data).__name__}")
        return out
    known = {f.name for f in table.fields}
    for k in data:
        if k not in known:
            issues.add(_key(prefix, k), f"unknown key; allowed keys here: {', '.join(sorted(known))}")
    for f in table.fields:
        key = _key(prefix, f.name)
        if f.name not in data:
            if f.required:
                issues.add(key, f"missing required key ({_TYPE_NAMES[f.kind]}, unit {f.unit}, {f.doc})")
                continue
            value = f.default
            if f.kind == "table" and f.table is not None:
                # An absent optional table takes its defaults; its required keys stay unset (None)
                # and are asked for by the reference pass only where the table is needed.
                value = {g.name: None if g.required else g.default for g in f.table.fields}
            out[f.name] = value
            continue
        out[f.name] = _check_value(data[f.name], f, key, issues)
    return out


def _check_value(v: Any, f: Field, key: str, issues: IssueList) -> Any:
    kind = f.kind
    if kind == "any":
        return v
    if kind == "table":
        return _check_table(v, f.table, key, issues)
    if kind == "tables":
        if not isinstance(v, list) or not all(isinstance(x, dict) for x in v):
            issues.add(key, f"must be {_TYPE_NAMES[kind]}, got {type(v).__name__}")
            return []
        return [_check_table(x, f.table, f"{key}[{i}]", issues) for i, x in enumerate(v)]
    if kind == "bool":
        if not isinstance(v, bool):
            issues.add(key, f"must be true or false, got {v!r}")
        return v
    if kind == "str":
        if not isinstance(v, str):
            issues.add(key, f"must be a string, got {v!r}")
            return v
        if f.choices and v not in f.choices:
            issues.add(key, f"must be {f.range_text()}, got {v!r}")
        return v
    if kind in ("float", "int"):
        return _check_number(v, f, key, issues)
    if kind in ("vec3", "floats"):
        if not isinstance(v, list):
            issues.add(key, f"must be {_TYPE_NAMES[kind]}, got {v!r}")
            return v
        if kind == "vec3" and len(v) != 3:
            issues.add(key, f"must have exactly three entries, got {len(v)}")
            return v
        return [_check_number(x, f, f"{key}[{i}]", issues) for i, x in enumerate(v)]
    if kind == "strs":
        if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
            issues.add(key, f"must be a list of strings, got {v!r}")
        return v
    raise AssertionError(f"schema kind {kind!r} not handled")  # a schema bug, not a user error


def _check_number(v: Any, f: Field, key: str, issues: IssueList) -> Any:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        issues.add(key, f"must be a number ({f.unit}), got {v!r}")
        return v
    if f.kind == "int" and not isinstance(v, int):
        issues.add(key, f"must be an integer, got {v!r}")
        return v
    if not math.isfinite(v):
        issues.add(key, f"must be finite, got {v!r}")
        return v
    low_bad = f.minimum is not None and (v <= f.minimum if f.exclusive_minimum else v < f.minimum)
    high_bad = f.maximum is not None and v > f.maximum
    if low_bad or high_bad:
        issues.add(key, f"must be {f.range_text()} ({f.unit}), got {v!r}")
    return float(v) if f.kind in ("float", "vec3", "floats") else v


def _check_materials(data: Any, issues: IssueList) -> dict[str, dict[str, float]]:
    materials = {k: dict(v) for k, v in PREDEFINED_MATERIALS.items()}
    if not isinstance(data, dict):
        issues.add("materials", "must be a table of [materials.<name>] tables")
        return materials
    for name, table in data.items():
        materials[name] = _check_table(table, MATERIAL, f"materials.{name}", issues)
    return materials


# --- reference pass ----------------------------------------------------------------------------


def _names(items: list[dict], key: str, issues: IssueList) -> dict[str, int]:
    seen: dict[str, int] = {}
    for i, it in enumerate(items):
        n = it.get("name")
        if n in seen:
            issues.add(f"{key}[{i}].name", f"duplicate name {n!r} (also {key}[{seen[n]}])")
        else:
            seen[n] = i
    return seen


def _ref(name: Any, known: dict[str, Any], key: str, what: str, issues: IssueList) -> bool:
    if name not in known:
        allowed = ", ".join(repr(k) for k in known) or "none defined"
        issues.add(key, f"no {what} named {name!r}; defined: {allowed}")
        return False
    return True


def _check_references(v: dict[str, Any], materials: dict[str, Any], issues: IssueList) -> None:
    shafts = _names(v["shafts"], "shafts", issues)
    gears = _names(v["gears"], "gears", issues)
    _names(v["gear_pairs"], "gear_pairs", issues)
    _names(v["bearings"], "bearings", issues)
    _names(v["housing"]["mounts"], "housing.mounts", issues)
    _names(v["clutches"], "clutches", issues)
    _names(v["operating_points"], "operating_points", issues)
    _names(v["runups"], "runups", issues)

    length = {}
    for i, s in enumerate(v["shafts"]):
        _ref(s["material"], materials, f"shafts[{i}].material", "material", issues)
        d = s["direction"]
        if math.hypot(*d) < 1e-12:
            issues.add(f"shafts[{i}].direction", "must not be the zero vector")
        if not s["segments"]:
            issues.add(f"shafts[{i}].segments", "a shaft needs at least one segment")
        for j, seg in enumerate(s["segments"]):
            if seg["bore"] >= seg["diameter"]:
                issues.add(
                    f"shafts[{i}].segments[{j}].bore",
                    f"must be smaller than the diameter {seg['diameter']:g} m, got {seg['bore']:g} m",
                )
        length[s["name"]] = sum(seg["length"] for seg in s["segments"])

    def station(item: dict, key: str) -> None:
        sh = item["shaft"]
        if sh in length and not 0.0 <= item["axial_position"] <= length[sh]:
            issues.add(
                f"{key}.axial_position",
                f"must lie on shaft {sh!r}: between 0 and {length[sh]:g} m, got {item['axial_position']:g} m",
            )

    for i, g in enumerate(v["gears"]):
        key = f"gears[{i}]"
        if _ref(g["shaft"], shafts, f"{key}.shaft", "shaft", issues):
            station(g, key)
        _ref(g["material"], materials, f"{key}.material", "material", issues)
    for i, p in enumerate(v["gear_pairs"]):
        key = f"gear_pairs[{i}]"
        ok = _ref(p["driving"], gears, f"{key}.driving", "gear", issues)
        ok &= _ref(p["driven"], gears, f"{key}.driven", "gear", issues)
        if ok:
            g1, g2 = v["gears"][gears[p["driving"]]], v["gears"][gears[p["driven"]]]
            if p["driving"] == p["driven"] or g1["shaft"] == g2["shaft"]:
                issues.add(key, "the two gears of a pair must sit on different shafts")
            if abs(g1["normal_module"] - g2["normal_module"]) > 1e-9:
                issues.add(f"{key}", f"gears {g1['name']!r} and {g2['name']!r} have different normal modules")
            if abs(g1["normal_pressure_angle_deg"] - g2["normal_pressure_angle_deg"]) > 1e-9:
                issues.add(f"{key}", "the two gears have different normal pressure angles")
            if p["kind"] == "worm":
                if p["mesh_stiffness"] <= 0 and not p["table"]["file"]:
                    issues.add(f"{key}.mesh_stiffness", "a worm pair needs mesh_stiffness > 0 or table.file")
                continue
            if abs(g1["helix_angle_deg"] - g2["helix_angle_deg"]) > 1e-9:
                issues.add(f"{key}", "the two gears have different helix angles")
            elif g1["helix_angle_deg"] > 0 and g1["hand"] == g2["hand"]:
                issues.add(f"{key}", "external helical gears in mesh must have opposite hands")
            if g1["shaft"] not in shafts or g2["shaft"] not in shafts:
                continue
            s1, s2 = v["shafts"][shafts[g1["shaft"]]], v["shafts"][shafts[g2["shaft"]]]
            d1, d2 = _unit(s1["direction"]), _unit(s2["direction"])
            if d1 is not None and d2 is not None and abs(abs(sum(a * b for a, b in zip(d1, d2))) - 1) > 1e-6:
                issues.add(
                    key, f"shafts {s1['name']!r} and {s2['name']!r} must be parallel for a cylindrical gear pair"
                )
    for i, b in enumerate(v["bearings"]):
        key = f"bearings[{i}]"
        if _ref(b["shaft"], shafts, f"{key}.shaft", "shaft", issues):
            station(b, key)
            sh = v["shafts"][shafts[b["shaft"]]]
            seat = _diameter_at(sh, b["axial_position"])
            if seat is not None and abs(seat - b["bore"]) > 1e-6:
                issues.add(
                    f"{key}.bore",
                    f"the bearing does not fit its shaft: bore {b['bore']:g} m but the "
                    f"shaft {sh['name']!r} has diameter {seat:g} m at station {b['axial_position']:g} m",
                )
        if b["outer_shaft"]:
            if b["outer_shaft"] == b["shaft"]:
                issues.add(f"{key}.outer_shaft", "must differ from the inner-ring shaft")
            elif _ref(b["outer_shaft"], shafts, f"{key}.outer_shaft", "shaft", issues):
                osh = b["outer_shaft"]
                if not 0.0 <= b["outer_axial_position"] <= length.get(osh, 0.0):
                    issues.add(
                        f"{key}.outer_axial_position",
                        f"must lie on shaft {osh!r}: between 0 and "
                        f"{length.get(osh, 0.0):g} m, got {b['outer_axial_position']:g} m",
                    )
        if b["type"] == "linear":
            if b["radial_stiffness"] <= 0.0:
                issues.add(f"{key}.radial_stiffness", "must be > 0 for a 'linear' bearing")
            continue
        for k in ("pitch_diameter", "element_diameter"):
            if b[k] <= 0:
                issues.add(f"{key}.{k}", f"must be > 0 for a rolling bearing of type {b['type']!r}")
        if b["element_count"] < 3:
            issues.add(f"{key}.element_count", f"must be >= 3 for a rolling bearing, got {b['element_count']}")
            continue
        if not b["bore"] < b["pitch_diameter"] < b["outer_diameter"]:
            issues.add(
                f"{key}.pitch_diameter",
                f"must lie between bore {b['bore']:g} m and outer diameter "
                f"{b['outer_diameter']:g} m, got {b['pitch_diameter']:g} m",
            )
        radial_room = (b["outer_diameter"] - b["bore"]) / 2.0
        if b["element_diameter"] >= radial_room:
            issues.add(
                f"{key}.element_diameter",
                f"must be smaller than the ring section {radial_room:g} m, got {b['element_diameter']:g} m",
            )
        if math.pi * b["pitch_diameter"] < b["element_count"] * b["element_diameter"]:
            issues.add(
                f"{key}.element_count",
                f"{b['element_count']} elements of {b['element_diameter']:g} m do "
                f"not fit on the pitch circle of {b['pitch_diameter']:g} m",
            )
        if b["type"] in ("cylindrical_roller", "tapered_roller") and b["element_length"] <= 0.0:
            issues.add(f"{key}.element_length", "must be > 0 for a roller bearing")
        if (
            b["type"] in ("angular_contact_ball", "angular_contact_pair", "tapered_roller")
            and b["contact_angle_deg"] <= 0
        ):
            issues.add(f"{key}.contact_angle_deg", f"must be > 0 for type {b['type']!r}")

    h = v["housing"]
    _ref(h["material"], materials, "housing.material", "material", issues)
    if h["kind"] == "box":
        if None in (h["box"].get("size"), h["box"].get("origin"), h["box"].get("wall_thickness")):
            issues.add("housing.box", "kind = 'box' needs [housing.box] with origin, size and wall_thickness")
        elif 2 * h["box"]["wall_thickness"] >= min(h["box"]["size"]):
            issues.add("housing.box.wall_thickness", "two walls must be thinner than the smallest box size")
    if h["kind"] == "fe":
        _check_fe_import(h, v["bearings"], issues)
    _check_interface_kinds(h, v["bearings"], issues)
    if h["kind"] != "rigid" and not h["mounts"]:
        issues.add("housing.mounts", "a flexible housing needs at least one mount to ground")

    for i, c in enumerate(v["clutches"]):
        if _ref(c["shaft"], shafts, f"clutches[{i}].shaft", "shaft", issues):
            station(c, f"clutches[{i}]")
        if c["shaft_b"]:
            _ref(c["shaft_b"], shafts, f"clutches[{i}].shaft_b", "shaft", issues)
        elif c["pack_inertia"] <= 0.0:
            issues.add(f"clutches[{i}].pack_inertia", "a clutch without shaft_b needs the inertia of its pack (> 0)")
    _ref(v["drive"]["shaft"], shafts, "drive.shaft", "shaft", issues)
    _ref(v["load"]["shaft"], shafts, "load.shaft", "shaft", issues)
    ex = v["excitations"]
    for i, r in enumerate(ex["torque_ripple"]):
        _ref(r["shaft"], shafts, f"excitations.torque_ripple[{i}].shaft", "shaft", issues)
        if len(r["orders"]) != len(r["amplitudes"]):
            issues.add(f"excitations.torque_ripple[{i}].amplitudes", "needs one amplitude per order")
        if r["phases_deg"] and len(r["phases_deg"]) != len(r["orders"]):
            issues.add(f"excitations.torque_ripple[{i}].phases_deg", "needs one phase per order or none")
    for i, m in enumerate(ex["imbalance"]):
        if _ref(m["shaft"], shafts, f"excitations.imbalance[{i}].shaft", "shaft", issues):
            station(m, f"excitations.imbalance[{i}]")
    for i, e in enumerate(ex["eccentricity"]):
        _ref(e["gear"], gears, f"excitations.eccentricity[{i}].gear", "gear", issues)
    points = {p["name"]: p for p in h["points"]}
    for i, f in enumerate(ex["harmonic_force"]):
        key = f"excitations.harmonic_force[{i}]"
        if f["shaft"]:
            if _ref(f["shaft"], shafts, f"{key}.shaft", "shaft", issues):
                station(f, key)
        elif not f["point"]:
            issues.add(key, "give a shaft (and axial_position) or a housing point")
        else:
            _ref(f["point"], points, f"{key}.point", "housing point", issues)
        if bool(f["orders"]) == bool(f["frequencies"]):
            issues.add(f"{key}.orders", "give either orders or frequencies")
        elif len(f["amplitudes"]) != len(f["orders"] or f["frequencies"]):
            issues.add(f"{key}.amplitudes", "needs one amplitude per order or frequency")
        if _unit(f["direction"]) is None:
            issues.add(f"{key}.direction", "must not be the zero vector")
    for i, r in enumerate(v["runups"]):
        if r["from_rpm"] == r["to_rpm"]:
            issues.add(f"runups[{i}].to_rpm", "a run-up needs different start and end speeds")


def _check_fe_import(h: dict[str, Any], bearings: list[dict], issues: IssueList) -> None:
    """Keys of ``[housing.fe]`` that need no file: the files are named, the node-set table maps names of
    housing bearings and mounts to distinct set names (whether the sets exist is checked on import)."""
    fe = h["fe"]
    for k, what in (
        ("file", "the Abaqus input file"),
        ("mass_matrix", "the mass matrix file"),
        ("stiffness_matrix", "the stiffness matrix file"),
    ):
        if not fe.get(k):
            issues.add(f"housing.fe.{k}", f"kind = 'fe' needs {what}")
    sets = fe.get("node_sets")
    if not isinstance(sets, dict) or not all(isinstance(x, str) and x for x in sets.values()):
        issues.add(
            "housing.fe.node_sets",
            f"must be an inline table of bearing or mount name -> node-set name (non-empty strings), got {sets!r}",
        )
        return
    known = [b["name"] for b in bearings if not b["outer_shaft"]] + [m["name"] for m in h["mounts"]]
    for name in sets:
        if name not in known:
            issues.add(
                f"housing.fe.node_sets.{name}",
                f"no bearing in the housing or mount named {name!r}; "
                f"defined: {', '.join(repr(k) for k in known) or 'none'}",
            )
    seen: dict[str, str] = {}
    for name, nset in sets.items():
        if nset in seen:
            issues.add(
                f"housing.fe.node_sets.{name}",
                f"node set {nset!r} is also the set of {seen[nset]!r}; each bearing and mount needs its own",
            )
        seen.setdefault(nset, name)


def _check_interface_kinds(h: dict[str, Any], bearings: list[dict], issues: IssueList) -> None:
    """``housing.interfaces``: names of housing bearings or mounts -> 'RBE2' or 'RBE3'."""
    kinds = h["interfaces"]
    if not isinstance(kinds, dict):
        issues.add(
            "housing.interfaces", f"must be an inline table of bearing or mount name -> 'RBE2' or 'RBE3', got {kinds!r}"
        )
        return
    known = [b["name"] for b in bearings if not b["outer_shaft"]] + [m["name"] for m in h["mounts"]]
    allowed = ("RBE2", "RBE3")
    for name, kind in kinds.items():
        if name not in known:
            issues.add(
                f"housing.interfaces.{name}",
                f"no bearing in the housing or mount named {name!r}; "
                f"defined: {', '.join(repr(k) for k in known) or 'none'}",
            )
        if kind not in allowed:
            issues.add(
                f"housing.interfaces.{name}", f"must be one of {', '.join(repr(k) for k in allowed)}, got {kind!r}"
            )


def _unit(d: list[float]) -> tuple[float, ...] | None:
    n = math.hypot(*d)
    return tuple(x / n for x in d) if n > 1e-12 else None


def _diameter_at(shaft: dict, station: float) -> float | None:
    s = 0.0
    segs = shaft["segments"]
    for seg in segs:
        if station < s + seg["length"]:
            return seg["diameter"]
        s += seg["length"]
    return segs[-1]["diameter"] if segs else None


# --- build -------------------------------------------------------------------------------------


def _t(x: Any) -> Any:
    return tuple(x) if isinstance(x, list) else x


def _make(cls: type, d: dict[str, Any], **nested: Any) -> Any:
    kw = {k: _t(val) for k, val in d.items() if k not in nested}
    kw.update(nested)
    return cls(**kw)


def _build(v: dict[str, Any], materials: dict[str, dict], path: str, text: str, sha: str) -> gb.GearboxModel:
    shafts = tuple(
        _make(
            gb.Shaft,
            s,
            direction=_unit(s["direction"]),
            segments=tuple(_make(gb.Segment, seg) for seg in s["segments"]),
        )
        for s in v["shafts"]
    )
    gears = tuple(_make(gb.Gear, g, microgeometry=_make(gb.Microgeometry, g["microgeometry"])) for g in v["gears"])
    pairs = tuple(
        _make(
            gb.GearPair,
            p,
            table=_make(gb.MeshTableSpec, p["table"]),
            transmission_error=_make(gb.TransmissionErrorSeries, p["transmission_error"]),
        )
        for p in v["gear_pairs"]
    )
    h = v["housing"]
    housing = _make(
        gb.Housing,
        h,
        interfaces=tuple(sorted(dict(h["interfaces"]).items())),
        box=_make(gb.Box, h["box"]) if h["kind"] == "box" else gb.Box(),
        fe=gb.FEImport(
            **{
                **{k: val for k, val in h["fe"].items() if k != "node_sets"},
                "node_sets": tuple(sorted(dict(h["fe"]["node_sets"]).items())),
            }
        )
        if h["kind"] == "fe"
        else gb.FEImport(),
        mounts=tuple(_make(gb.Mount, m) for m in h["mounts"]),
        points=tuple(_make(gb.Point, p) for p in h["points"]),
    )
    ex = v["excitations"]
    return gb.GearboxModel(
        meta=_make(gb.Meta, v["meta"]),
        materials=tuple(gb.Material(name=n, **m) for n, m in materials.items()),
        shafts=shafts,
        gears=gears,
        gear_pairs=pairs,
        bearings=tuple(_make(gb.Bearing, b) for b in v["bearings"]),
        housing=housing,
        clutches=tuple(_make(gb.Clutch, c) for c in v["clutches"]),
        drive=_make(gb.Drive, v["drive"]),
        load=_make(gb.Load, v["load"]),
        excitations=gb.Excitations(
            torque_ripple=tuple(_make(gb.TorqueRipple, r) for r in ex["torque_ripple"]),
            imbalance=tuple(_make(gb.Imbalance, m) for m in ex["imbalance"]),
            eccentricity=tuple(_make(gb.Eccentricity, e) for e in ex["eccentricity"]),
            harmonic_force=tuple(
                _make(gb.HarmonicForce, f, direction=_unit(f["direction"])) for f in ex["harmonic_force"]
            ),
        ),
        operating_points=tuple(_make(gb.OperatingPoint, o) for o in v["operating_points"]),
        runups=tuple(_make(gb.Runup, r) for r in v["runups"]),
        solver=_make(gb.Solver, v["solver"]),
        path=path,
        sha256=sha,
        text=text,
    )
