"""Load a TOML model file into an immutable :class:`GearboxModel`, validating every key.

Validation happens in two passes that both collect every issue before raising one
:class:`ModelError`: the schema pass (unknown keys, missing keys, types, ranges), which walks the
:class:`~.schema.Table` view of the dataclasses, and the reference pass (names that must exist,
unique names, stations on the shaft, a bearing that fits its seat, the ranges one key's value sets
for another). The build then fills the dataclasses from the checked values, walking the same view.
Geometric consistency that needs gear and bearing physics (centre distance, contact ratio,
undercut) is checked by :func:`mbs_gearbox.parts.derive`.
"""

from __future__ import annotations

import copy
import hashlib
import math
import tomllib
from pathlib import Path
from typing import Any

from . import gearbox as gb
from .errors import IssueList
from .gearbox import DISK_HUB
from .schema import ROOT, Field, Table

_TYPE_NAMES = {
    "float": "a number",
    "int": "an integer",
    "bool": "true or false",
    "str": "a string",
    "vec3": "a list of three numbers",
    "floats": "a list of numbers",
    "ints": "a list of integers",
    "strs": "a list of strings",
    "table": "a table",
    "tables": "an array of tables ([[...]])",
    "named_tables": "a table of named tables",
    "map": "an inline table of names to strings",
}


def load(path: str | Path, allowed_paths: tuple[str, ...] = ()) -> gb.GearboxModel:
    """Load and validate a model file.

    Parameters
    ----------
    path : str or Path
        The TOML model file (UTF-8, as TOML requires).
    allowed_paths : tuple of str
        Folders besides the model file's folder tree where the files it names may lie
        (:mod:`mbs_gearbox.model.paths`).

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
    try:
        text = raw_bytes.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw_bytes.count(b"\n", 0, exc.start) + 1
        column = exc.start - raw_bytes.rfind(b"\n", 0, exc.start)
        issues.add(
            "",
            f"not valid UTF-8 at line {line}, byte {column} of the line (0x{raw_bytes[exc.start]:02x}): "
            "a TOML file must be UTF-8; save it with UTF-8 encoding",
        )
        issues.raise_if_any()
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        issues.add("", f"not valid TOML: {exc}")
        issues.raise_if_any()
    sha256 = hashlib.sha256(raw_bytes).hexdigest()
    return from_dict(data, str(path), issues, text=text, sha256=sha256, allowed_paths=tuple(map(str, allowed_paths)))


def from_dict(
    data: dict[str, Any],
    path: str = "<dict>",
    issues: IssueList | None = None,
    text: str = "",
    sha256: str = "",
    allowed_paths: tuple[str, ...] = (),
) -> gb.GearboxModel:
    """Validate a parsed model (the dict a TOML parser returns) and build the model object."""
    issues = IssueList(path) if issues is None else issues
    values = _check_table(data, ROOT, "", issues)
    issues.raise_if_any()
    _check_references(values, issues)
    issues.raise_if_any()
    return _build(ROOT, values, path=path, text=text, sha256=sha256, allowed_paths=allowed_paths)


# --- schema pass -------------------------------------------------------------------------------


def _key(prefix: str, name: str) -> str:
    return f"{prefix}.{name}" if prefix else name


def _and(names: list[str]) -> str:
    return names[0] if len(names) == 1 else f"{', '.join(names[:-1])} and {names[-1]}"


def _default(f: Field) -> Any:
    """The value of an absent optional key; an absent table takes the defaults of its keys, and its required
    keys stay unset (None): a table read only under a condition (``used_when``) asks for them in the reference
    pass, where the condition holds."""
    if f.kind == "table":
        return {g.name: None if g.required else _default(g) for g in f.table.fields}
    return copy.deepcopy(f.default)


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
        if f.name in data:
            out[f.name] = _check_value(data[f.name], f, key, issues)
        elif f.required:
            issues.add(key, f"missing required key ({_TYPE_NAMES[f.kind]}, unit {f.unit}, {f.doc})")
        else:
            out[f.name] = _default(f)
    return out


def _check_value(v: Any, f: Field, key: str, issues: IssueList) -> Any:
    kind = f.kind
    if kind == "table":
        return _check_table(v, f.table, key, issues)
    if kind == "tables":
        if not isinstance(v, list) or not all(isinstance(x, dict) for x in v):
            issues.add(key, f"must be {_TYPE_NAMES[kind]}, got {type(v).__name__}")
            return []
        return [_check_table(x, f.table, f"{key}[{i}]", issues) for i, x in enumerate(v)]
    if kind == "named_tables":
        out = _default(f)
        if not isinstance(v, dict):
            issues.add(key, f"must be a table of [{key}.<{f.keyed_by}>] tables")
            return out
        out.update({name: _check_table(t, f.table, f"{key}.{name}", issues) for name, t in v.items()})
        return out
    if kind == "map":
        if not isinstance(v, dict):
            allowed = f" ({f.range_text()})" if f.choices else ""
            issues.add(key, f"must be an inline table of name = string entries{allowed}, got {v!r}")
            return {}
        for name, x in v.items():
            if not isinstance(x, str):
                issues.add(f"{key}.{name}", f"must be a string, got {x!r}")
        return dict(v)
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
    if kind in ("vec3", "floats", "ints"):
        if not isinstance(v, list):
            issues.add(key, f"must be {_TYPE_NAMES[kind]}, got {v!r}")
            return v
        if kind == "vec3" and len(v) != 3:
            issues.add(key, f"must have exactly three entries, got {len(v)}")
            return v
        n = len(issues.issues)
        out = [_check_number(x, f, f"{key}[{i}]", issues) for i, x in enumerate(v)]
        if f.normalise and len(issues.issues) == n and math.hypot(*out) < 1e-12:
            issues.add(key, "must not be the zero vector")
        return out
    if kind == "strs":
        if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
            issues.add(key, f"must be a list of strings, got {v!r}")
        return v
    raise AssertionError(f"schema kind {kind!r} not handled")  # a schema bug, not a user error


def _check_number(v: Any, f: Field, key: str, issues: IssueList) -> Any:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        issues.add(key, f"must be a number ({f.unit}), got {v!r}")
        return v
    if f.kind in ("int", "ints") and not isinstance(v, int):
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


def _unset(table_values: dict[str, Any]) -> list[str]:
    """Required keys of a table that the file left out (see :func:`_default`)."""
    return [k for k, x in table_values.items() if x is None]


def _check_used_tables(values: dict[str, Any], table: Table, prefix: str, issues: IssueList) -> None:
    """Tables read only under a condition (``used_when``) that the file leaves out although it holds."""
    for f in table.fields:
        key = _key(prefix, f.name)
        if f.kind == "tables":
            for i, x in enumerate(values[f.name]):
                _check_used_tables(x, f.table, f"{key}[{i}]", issues)
        if f.kind != "table" or not f.used(values):
            continue
        unset = _unset(values[f.name])
        if unset and f.used_when is not None:
            cond = f"{f.used_when[0]} = {values[f.used_when[0]]!r}"
            issues.add(key, f"{cond} needs [{key}] with {_and(unset)}")
        elif not unset:
            _check_used_tables(values[f.name], f.table, key, issues)


def _check_rack(key: str, rack: dict[str, Any], gears: list[dict], driving: int | None, issues: IssueList) -> None:
    """The bottom clearance c = h_fP - h_aP > 0 and a root radius that fits it: rho_fP <= c / (1 - sin alpha_n)."""
    c = rack["dedendum"] - rack["addendum"]
    if c <= 0:
        issues.add(
            f"{key}.dedendum",
            f"must exceed the addendum ({rack['addendum']:g}) by the bottom clearance, got {rack['dedendum']:g}",
        )
        return
    if driving is None:
        return
    alpha = math.radians(gears[driving]["normal_pressure_angle_deg"])
    full = c / (1.0 - math.sin(alpha))
    if rack["root_radius"] > full * (1 + 1e-3):  # ISO 53 gives the full radius rounded: 0.38 for 0.37998
        issues.add(
            f"{key}.root_radius",
            f"must be at most the full radius (dedendum - addendum) / (1 - sin alpha_n) = {full:.4g} for this rack, "
            f"got {rack['root_radius']:g}",
        )


def _check_linear_bearing(key: str, b: dict[str, Any], issues: IssueList) -> None:
    """Coefficients of a 'linear' bearing: a positive-definite radial stiffness (its symmetric part), matrices of
    36 values with no spin stiffness, speed tables of one value per speed over ascending speeds."""
    import numpy as np

    for name in ("stiffness_matrix", "damping_matrix"):
        m = b[name]
        if not m:
            continue
        if len(m) != 36:
            issues.add(f"{key}.{name}", f"must hold 36 values (6x6, row by row), got {len(m)}")
            continue
        M = np.asarray(m, float).reshape(6, 6)
        if np.any(M[5] != 0) or np.any(M[:, 5] != 0):
            issues.add(f"{key}.{name}", "row and column 6 (the spin about the bearing axis) must be 0")
        sym = np.linalg.eigvalsh(0.5 * (M[:5, :5] + M[:5, :5].T))
        if name == "stiffness_matrix" and (sym.min() < -1e-9 * abs(sym).max() or min(M[0, 0], M[1, 1]) <= 0):
            issues.add(
                f"{key}.{name}",
                f"must be positive definite in its radial block and positive semi-definite overall (the symmetric "
                f"part's eigenvalues are {', '.join(f'{x:.3g}' for x in sym)})",
            )
    table = b["coefficients"]
    if not b["stiffness_matrix"]:
        n = len(table["speed_rpm"]) or 1
        for j in range(n):
            k = {
                c: (
                    table[c][j]
                    if j < len(table[c])
                    else b[c] or (b["radial_stiffness"] if c in ("kxx", "kyy") else 0.0)
                )
                for c in ("kxx", "kyy", "kxy", "kyx")
            }
            where = f" at {table['speed_rpm'][j]:g} rpm (coefficients)" if table["speed_rpm"] else ""
            if not (k["kxx"] > 0 and k["kyy"] > 0):
                issues.add(
                    f"{key}.radial_stiffness",
                    f"a 'linear' bearing needs radial_stiffness (or kxx and kyy, or their speed tables) > 0{where}",
                )
                break
            if k["kxx"] * k["kyy"] <= (0.5 * (k["kxy"] + k["kyx"])) ** 2:
                issues.add(
                    f"{key}.coefficients.kxy" if where else f"{key}.kxy",
                    f"the radial stiffness is not positive definite{where}: kxx kyy = {k['kxx'] * k['kyy']:.4g} "
                    f"must exceed ((kxy + kyx) / 2)^2 = {(0.5 * (k['kxy'] + k['kyx'])) ** 2:.4g}",
                )
                break
    speeds = table["speed_rpm"]
    listed = [k for k in ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy") if table[k]]
    if listed and not speeds:
        issues.add(f"{key}.coefficients.speed_rpm", f"the coefficient table ({', '.join(listed)}) needs its speeds")
    for k in listed:
        if len(table[k]) != len(speeds):
            issues.add(f"{key}.coefficients.{k}", f"needs one value per speed ({len(speeds)}), got {len(table[k])}")
    if speeds and any(b_ <= a for a, b_ in zip(speeds, speeds[1:])):
        issues.add(f"{key}.coefficients.speed_rpm", "must be ascending")
    if speeds and not listed:
        issues.add(f"{key}.coefficients", "lists speeds but no coefficient over them")


def _check_driveline(d: dict[str, Any], ld: dict[str, Any], issues: IssueList) -> None:
    """Keys of the drive and load that only make sense together."""
    if d["kind"] == "kinematic":
        for k in ("motor_inertia", "coupling_stiffness", "coupling_damping", "controller_kp", "controller_ki"):
            if d[k]:
                issues.add(f"drive.{k}", "is used only by a motor drive (drive.kind = 'motor'); the drive is kinematic")
    elif d["coupling_stiffness"] > 0 and not d["motor_inertia"] > 0:
        issues.add(
            "drive.motor_inertia", "a motor on a coupling (coupling_stiffness > 0) needs its rotor inertia (> 0)"
        )
    if d["coupling_damping"] and not d["coupling_stiffness"]:
        issues.add("drive.coupling_damping", "needs a coupling (coupling_stiffness > 0)")
    if ld["coupling_stiffness"] > 0 and not ld["machine_inertia"] > 0:
        issues.add(
            "load.machine_inertia", "a load machine on a coupling (coupling_stiffness > 0) needs its inertia (> 0)"
        )
    if ld["coupling_damping"] and not ld["coupling_stiffness"]:
        issues.add("load.coupling_damping", "needs a coupling (coupling_stiffness > 0)")


def _check_references(v: dict[str, Any], issues: IssueList) -> None:
    _check_used_tables(v, ROOT, "", issues)
    materials = v["materials"]
    shafts = _names(v["shafts"], "shafts", issues)
    gears = _names(v["gears"], "gears", issues)
    _names(v["gear_pairs"], "gear_pairs", issues)
    _names(v["bearings"], "bearings", issues)
    _names(v["housing"]["mounts"], "housing.mounts", issues)
    _names(v["housing"]["points"], "housing.points", issues)
    _names(v["clutches"], "clutches", issues)
    _names(v["operating_points"], "operating_points", issues)
    _names(v["runups"], "runups", issues)
    _names(v["excitations"]["harmonic_force"], "excitations.harmonic_force", issues)
    _names(v["excitations"]["maxwell_pressure"], "excitations.maxwell_pressure", issues)
    _names(v["housing"]["masses"], "housing.masses", issues)

    length = {}
    for i, s in enumerate(v["shafts"]):
        _ref(s["material"], materials, f"shafts[{i}].material", "material", issues)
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
        _check_pair(i, p, v, shafts, gears, issues)
        _check_rack(f"gear_pairs[{i}].rack", p["rack"], v["gears"], gears.get(p["driving"]), issues)
    _names(v["disks"], "disks", issues)
    for i, d in enumerate(v["disks"]):
        key = f"disks[{i}]"
        if _ref(d["shaft"], shafts, f"{key}.shaft", "shaft", issues):
            station(d, key)
            half = 0.5 * (d["hub_length"] or d["thickness"] or DISK_HUB)
            sh = d["shaft"]
            if d["axial_position"] - half < -1e-12 or d["axial_position"] + half > length[sh] + 1e-12:
                issues.add(
                    f"{key}.axial_position",
                    f"the disk's seat ({2 * half:g} m long) must lie on shaft {sh!r}: its centre between {half:g} and "
                    f"{length[sh] - half:g} m, got {d['axial_position']:g} m",
                )
        _ref(d["material"], materials, f"{key}.material", "material", issues)
        if d["mass"] > 0:
            for k in ("polar_inertia", "diametral_inertia"):
                if not d[k] > 0:
                    issues.add(f"{key}.{k}", "a disk given by its mass needs both inertias (> 0)")
        elif not (d["outer_diameter"] > 0 and d["thickness"] > 0):
            issues.add(key, "give the disk's mass and inertias, or its outer_diameter and thickness (> 0)")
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
        if b["preload"] > 0.0 and b["type"] != "angular_contact_pair":
            issues.add(
                f"{key}.preload",
                f"applies only to type 'angular_contact_pair', got {b['preload']:g} N on type {b['type']!r} (a single "
                "bearing's preload needs its counterpart, which a model cannot name): remove it or use a pair",
            )
        if b["type"] == "linear":
            _check_linear_bearing(key, b, issues)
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
        elif 0.0 < b["pitch_diameter"] <= b["element_diameter"]:
            issues.add(
                f"{key}.element_diameter",
                f"must be smaller than the pitch diameter {b['pitch_diameter']:g} m, got {b['element_diameter']:g} m",
            )
        if b["element_diameter"] > 0.0 and abs(b["clearance"]) >= 0.1 * b["element_diameter"]:
            issues.add(
                f"{key}.clearance",
                f"must be smaller in magnitude than a tenth of the element diameter "
                f"({0.1 * b['element_diameter']:g} m), got {b['clearance']:g} m",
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
        if b["type"] == "cylindrical_roller" and b["contact_angle_deg"] != 0:
            issues.add(
                f"{key}.contact_angle_deg",
                f"must be 0 for type 'cylindrical_roller', got {b['contact_angle_deg']:g} deg",
            )

    h = v["housing"]
    _ref(h["material"], materials, "housing.material", "material", issues)
    box = h["box"]
    walls = h["kind"] in ("box", "shell") and not _unset(box)
    if walls and 2 * box["wall_thickness"] >= min(box["size"]):
        issues.add("housing.box.wall_thickness", "two walls must be thinner than the smallest box size")
    if h["kind"] == "fe" and not _unset(h["fe"]):
        _check_fe_import(h, v["bearings"], issues)
    if h["kind"] == "step" and not _unset(h["step"]):
        _check_step_import(h, issues)
    if h["kind"] == "shell" and walls and not _unset(h["shell"]):
        _check_shell(h, issues)
    _check_interface_kinds(h, v["bearings"], issues)
    if h["kind"] != "rigid" and not h["mounts"]:
        issues.add("housing.mounts", "a flexible housing needs at least one mount to ground")
    if h["masses"] and h["kind"] != "box":
        issues.add("housing.masses", f"distributed masses need kind = 'box', got kind = {h['kind']!r}")
    for i, m in enumerate(h["masses"]):
        _check_region(m, f"housing.masses[{i}]", issues)

    for i, c in enumerate(v["clutches"]):
        if _ref(c["shaft"], shafts, f"clutches[{i}].shaft", "shaft", issues):
            station(c, f"clutches[{i}]")
        if c["shaft_b"]:
            _ref(c["shaft_b"], shafts, f"clutches[{i}].shaft_b", "shaft", issues)
        elif c["pack_inertia"] <= 0.0:
            issues.add(f"clutches[{i}].pack_inertia", "a clutch without shaft_b needs the inertia of its pack (> 0)")
    _ref(v["drive"]["shaft"], shafts, "drive.shaft", "shaft", issues)
    _ref(v["load"]["shaft"], shafts, "load.shaft", "shaft", issues)
    _check_driveline(v["drive"], v["load"], issues)
    ex = v["excitations"]
    for i, r in enumerate(ex["torque_ripple"]):
        _ref(r["shaft"], shafts, f"excitations.torque_ripple[{i}].shaft", "shaft", issues)
        if r["shaft"] == v["drive"]["shaft"] and v["drive"]["kind"] == "kinematic":
            issues.add(
                f"excitations.torque_ripple[{i}].shaft",
                f"the kinematic drive holds shaft {r['shaft']!r} on its speed profile exactly and would absorb the "
                "ripple; give the drive a motor (drive.kind = 'motor')",
            )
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
    for i, mp in enumerate(ex["maxwell_pressure"]):
        key = f"excitations.maxwell_pressure[{i}]"
        if _ref(mp["shaft"], shafts, f"{key}.shaft", "shaft", issues):
            axis = v["shafts"][shafts[mp["shaft"]]]["direction"]
            ref = mp["reference_direction"]
            along = sum(a * r for a, r in zip(axis, ref)) / sum(a * a for a in axis)
            if math.dist(ref, [along * a for a in axis]) < 1e-6:
                issues.add(f"{key}.reference_direction", "must not be parallel to the shaft axis")
        _check_region(mp, key, issues)
        if len(mp["pressures"]) != len(mp["orders"]):
            issues.add(f"{key}.pressures", "needs one pressure per order")
        if mp["phases_deg"] and len(mp["phases_deg"]) != len(mp["orders"]):
            issues.add(f"{key}.phases_deg", "needs one phase per order or none")
    for i, r in enumerate(v["runups"]):
        if r["from_rpm"] == r["to_rpm"]:
            issues.add(f"runups[{i}].to_rpm", "a run-up needs different start and end speeds")


def _check_region(d: dict, key: str, issues: IssueList) -> None:
    """An axis-aligned region ``region_min`` .. ``region_max``: the maximum corner above the minimum in x, y, z."""
    lo, hi = list(d["region_min"]), list(d["region_max"])
    if not all(b > a for a, b in zip(lo, hi)):
        issues.add(f"{key}.region_max", f"must be > region_min in x, y and z, got region_min {lo} m, region_max {hi} m")


def _check_pair(
    i: int, p: dict, v: dict[str, Any], shafts: dict[str, int], gears: dict[str, int], issues: IssueList
) -> None:
    """A gear pair: its gears exist, sit on different shafts whose axes suit the pair's kind, agree in
    module and pressure angle, and have as many teeth as the pair's kind accepts."""
    key = f"gear_pairs[{i}]"
    ok = _ref(p["driving"], gears, f"{key}.driving", "gear", issues)
    ok &= _ref(p["driven"], gears, f"{key}.driven", "gear", issues)
    if not ok:
        return
    i1, i2 = gears[p["driving"]], gears[p["driven"]]
    g1, g2 = v["gears"][i1], v["gears"][i2]
    if p["driving"] == p["driven"] or g1["shaft"] == g2["shaft"]:
        issues.add(key, "the two gears of a pair must sit on different shafts")
    if abs(g1["normal_module"] - g2["normal_module"]) > 1e-9:
        issues.add(key, f"gears {g1['name']!r} and {g2['name']!r} have different normal modules")
    if abs(g1["normal_pressure_angle_deg"] - g2["normal_pressure_angle_deg"]) > 1e-9:
        issues.add(key, "the two gears have different normal pressure angles")
    worm = p["kind"] == "worm"
    if worm:
        if p["mesh_stiffness"] <= 0 and not p["table"]["file"]:
            issues.add(f"{key}.mesh_stiffness", "a worm pair needs mesh_stiffness > 0 or table.file")
        if g2["teeth"] < g1["teeth"]:
            issues.add(
                f"gears[{i2}].teeth",
                f"the wheel of the worm pair {key} ({p['name']!r}) needs at least as many teeth as the worm "
                f"{g1['name']!r} has starts ({g1['teeth']}), got {g2['teeth']}",
            )
    else:
        for j, g in ((i1, g1), (i2, g2)):
            if g["teeth"] < gb.INVOLUTE_MIN_TEETH:
                issues.add(
                    f"gears[{j}].teeth",
                    f"must be >= {gb.INVOLUTE_MIN_TEETH} for an involute gear (it meshes in the cylindrical pair "
                    f"{key}, {p['name']!r}), got {g['teeth']}",
                )
        if abs(g1["helix_angle_deg"] - g2["helix_angle_deg"]) > 1e-9:
            issues.add(key, "the two gears have different helix angles")
        elif g1["helix_angle_deg"] > 0 and g1["hand"] == g2["hand"]:
            issues.add(key, "external helical gears in mesh must have opposite hands")
    if g1["shaft"] not in shafts or g2["shaft"] not in shafts or g1["shaft"] == g2["shaft"]:
        return
    s1, s2 = v["shafts"][shafts[g1["shaft"]]], v["shafts"][shafts[g2["shaft"]]]
    cos = abs(sum(a * b for a, b in zip(_unit(s1["direction"]), _unit(s2["direction"]))))
    if worm and cos > 1e-6:
        issues.add(key, f"shafts {s1['name']!r} and {s2['name']!r} must be perpendicular for a worm pair")
    if not worm and abs(cos - 1) > 1e-6:
        issues.add(key, f"shafts {s1['name']!r} and {s2['name']!r} must be parallel for a cylindrical gear pair")


def _check_fe_import(h: dict[str, Any], bearings: list[dict], issues: IssueList) -> None:
    """Keys of ``[housing.fe]`` that need no file: the files of the format are named (and no file of another
    format), the node-set table maps names of housing bearings and mounts to distinct set names (whether the
    sets exist is checked on import)."""
    fe = h["fe"]
    fmt = fe["format"]
    used = gb.FE_FILE_KEYS[fmt]
    for k in used:
        if not fe[k]:
            issues.add(f"housing.fe.{k}", f"format = {fmt!r} needs this file (it reads {_and(list(used))})")
    for k in sorted({k for keys in gb.FE_FILE_KEYS.values() for k in keys} - set(used)):
        if fe[k]:
            issues.add(f"housing.fe.{k}", f"is not a file of format = {fmt!r}, which reads {_and(list(used))}")
    sets = fe["node_sets"]
    for name, nset in sets.items():
        if not nset:
            issues.add(f"housing.fe.node_sets.{name}", "must name a node set, got an empty string")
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


def _check_step_import(h: dict[str, Any], issues: IssueList) -> None:
    """``[housing.step]``: a surface selection per mount (faces, or a radius about its position), selections
    only for mounts and points that exist (whether the faces exist is checked when the file is read)."""
    st = h["step"]
    for what, table, names in (("mount", "mounts", h["mounts"]), ("point", "points", h["points"])):
        known = [x["name"] for x in names]
        for name, sel in st[table].items():
            key = f"housing.step.{table}.{name}"
            if name not in known:
                issues.add(
                    key,
                    f"no {what} named {name!r} in housing.{table}; defined: {', '.join(map(repr, known)) or 'none'}",
                )
                continue
            by_faces = bool(sel["faces"] or sel["face_indices"])
            if by_faces == (sel["radius"] > 0):
                issues.add(key, "give faces (or face_indices) or a radius > 0 about the position, not both")
            elif by_faces and any(sel["normal"]):
                issues.add(f"{key}.normal", "a plane goes with a radius about the position, not with faces")
    missing = [m["name"] for m in h["mounts"] if m["name"] not in st["mounts"]]
    if missing:
        issues.add(
            "housing.step.mounts",
            f"every mount needs its surface, [housing.step.mounts.<mount>] with faces or a radius; missing: "
            f"{', '.join(map(repr, missing))}",
        )


def _check_shell(h: dict[str, Any], issues: IssueList) -> None:
    """``[housing.shell]``: the split plane inside the walls, the bolts listed or placed by a pitch, the
    stiffnesses of a spring joint, the base flange of a flange foundation (the keys another choice would use
    left at 0). Whether each bolt hole lies in the flange is checked when the shell is built."""
    sh, box = h["shell"], h["box"]
    a = "xyz".index(sh["split_axis"])
    lo = box["origin"][a] + box["wall_thickness"] + sh["flange_thickness"]
    hi = box["origin"][a] + box["size"][a] - box["wall_thickness"] - sh["flange_thickness"]
    if not lo < sh["split_position"] < hi:
        issues.add(
            "housing.shell.split_position",
            f"the split plane must cut the walls with the flange clear of the end walls of housing.box: between "
            f"{lo:g} and {hi:g} m along {sh['split_axis']}, got {sh['split_position']:g} m",
        )
    if bool(sh["bolts"]) == (sh["bolt_pitch"] > 0):
        issues.add("housing.shell.bolts", "list the bolts ([[housing.shell.bolts]]) or give bolt_pitch > 0, not both")
    elif sh["bolts"]:
        _names(sh["bolts"], "housing.shell.bolts", issues)
        for k in ("bolt_hole_diameter", "bolt_clamp_diameter"):
            if sh[k]:
                issues.add(f"housing.shell.{k}", "is used only with bolt_pitch; the bolts are listed")
        for i, b in enumerate(sh["bolts"]):
            if b["clamp_diameter"] and not b["clamp_diameter"] > b["hole_diameter"]:
                issues.add(
                    f"housing.shell.bolts[{i}].clamp_diameter", f"must exceed hole_diameter ({b['hole_diameter']:g} m)"
                )
    elif not sh["bolt_hole_diameter"] > 0:
        issues.add("housing.shell.bolt_hole_diameter", "bolts placed by bolt_pitch need their hole diameter (> 0)")
    elif sh["bolt_clamp_diameter"] and not sh["bolt_clamp_diameter"] > sh["bolt_hole_diameter"]:
        issues.add(
            "housing.shell.bolt_clamp_diameter", f"must exceed bolt_hole_diameter ({sh['bolt_hole_diameter']:g} m)"
        )
    for k in ("joint_normal_stiffness", "joint_shear_stiffness"):
        if sh["joint"] == "spring" and not sh[k] > 0:
            issues.add(f"housing.shell.{k}", "joint = 'spring' needs the stiffness of one bolted joint (> 0 N/m)")
        elif sh["joint"] == "rigid" and sh[k]:
            issues.add(f"housing.shell.{k}", "is used only by joint = 'spring'; the joint is rigid")
    for k in ("base_flange_width", "base_flange_thickness"):
        if sh["foundation"] == "flange" and not sh[k] > 0:
            issues.add(f"housing.shell.{k}", "foundation = 'flange' needs it (> 0 m)")
        elif sh["foundation"] == "feet" and sh[k]:
            issues.add(f"housing.shell.{k}", "is used only by foundation = 'flange'; the shell stands on feet")


def _check_interface_kinds(h: dict[str, Any], bearings: list[dict], issues: IssueList) -> None:
    """``housing.interfaces``: names of housing bearings or mounts -> 'RBE2' or 'RBE3' (checked here with the
    names, so that both kinds of error are reported together)."""
    kinds = h["interfaces"]
    known = [b["name"] for b in bearings if not b["outer_shaft"]] + [m["name"] for m in h["mounts"]]
    allowed = gb.INTERFACE_KINDS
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


def _build(table: Table, values: dict[str, Any], **extra: Any) -> Any:
    """The dataclass of ``table`` from checked ``values``; ``extra`` fills fields that are not keys."""
    kw = dict(extra)
    for f in table.fields:
        v = values[f.name]
        if f.kind == "table":
            kw[f.name] = _build(f.table, v) if f.used(values) else f.table.cls()
        elif f.kind == "tables":
            kw[f.name] = tuple(_build(f.table, x) for x in v)
        elif f.kind == "named_tables":
            kw[f.name] = tuple(_build(f.table, x, **{f.keyed_by: name}) for name, x in v.items())
        elif f.kind == "map":
            kw[f.name] = tuple(sorted(v.items()))
        elif f.normalise:
            kw[f.name] = _unit(v)
        elif f.kind in ("vec3", "floats", "ints", "strs"):
            kw[f.name] = tuple(v)
        else:
            kw[f.name] = v
    return table.cls(**kw)
