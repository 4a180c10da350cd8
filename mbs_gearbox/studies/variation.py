"""Parameter variations of a model file: set a value by key path in the parsed TOML dict.

A key path names one value of the model file the way the loader's error messages do:
``housing.box.wall_thickness``, ``gear_pairs[stage_1].damping_ratio`` (an array entry by its
``name``) or ``gear_pairs[0].damping_ratio`` (by index), ``bearings[B1_input_front].preload``,
``gears[pinion].microgeometry.tip_relief``, ``materials.aluminium.youngs_modulus`` (a named table
such as a material by its name; a predefined material the file does not define is copied into it).
The path is checked against the model schema, so a key that the file leaves at its default can be
varied too, and a wrong path is an error naming the path and what exists there. The varied dict is
validated by :func:`mbs_gearbox.model.from_dict` like a file, so a value out of range is the
loader's :class:`~mbs_gearbox.model.ModelError`.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..model import GearboxModel, from_dict
from ..model.schema import ROOT, Table

_SEGMENT = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?:\[([^\]]+)\])?$")
_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


@dataclass(frozen=True)
class PathStep:
    """One step of a key path: a key, and for an array of tables the entry (index or name)."""

    key: str
    entry: int | str | None = None


def parse_key_path(path: str) -> tuple[PathStep, ...]:
    """Split ``"gear_pairs[stage_1].damping_ratio"`` into steps.

    Examples
    --------
    >>> parse_key_path("gear_pairs[0].damping_ratio")
    (PathStep(key='gear_pairs', entry=0), PathStep(key='damping_ratio', entry=None))
    """
    if not isinstance(path, str) or not path.strip():
        raise ValueError(f"key path must be a non-empty string like 'housing.box.wall_thickness', got {path!r}")
    steps = []
    for part in path.strip().split("."):
        m = _SEGMENT.match(part)
        if m is None:
            raise ValueError(
                f"key path {path!r}: cannot read segment {part!r}; write keys separated by '.', "
                "array entries as key[index] or key[name]"
            )
        entry: int | str | None = m.group(2)
        if entry is not None:
            entry = entry.strip().strip("'\"")
            entry = int(entry) if entry.lstrip("-").isdigit() else entry
        steps.append(PathStep(m.group(1), entry))
    return tuple(steps)


def _field(table: Table, key: str, done: str, path: str):
    for f in table.fields:
        if f.name == key:
            return f
    allowed = ", ".join(sorted(f.name for f in table.fields))
    where = f"under {done!r}" if done else "at the top level"
    raise ValueError(f"key path {path!r}: no key {key!r} {where}; allowed keys: {allowed}")


def _entry_index(items: list, entry: int | str, done: str, path: str) -> int:
    names = [it.get("name") for it in items]
    if isinstance(entry, int):
        if not -len(items) <= entry < len(items):
            raise ValueError(
                f"key path {path!r}: {done} has {len(items)} entries (indices 0..{len(items) - 1}, "
                f"names {names}), got index {entry}"
            )
        return entry % len(items)
    if entry not in names:
        raise ValueError(
            f"key path {path!r}: no entry named {entry!r} in {done}; defined: "
            f"{', '.join(repr(n) for n in names) or 'none'}"
        )
    return names.index(entry)


def schema_field(path: str):
    """The schema :class:`~mbs_gearbox.model.schema.Field` a key path ends at (for its unit and doc).

    Examples
    --------
    >>> schema_field("housing.box.wall_thickness").unit
    'm'
    """
    table, done, f = ROOT, "", None
    named = False
    for step in parse_key_path(path):
        if table is None:
            raise ValueError(f"key path {path!r}: {done} is a value, not a table")
        if named:  # the name of an entry of a named table: its layout is the named table's
            done, named = f"{done}.{step.key}", False
            continue
        f = _field(table, step.key, done, path)
        done = f"{done}.{step.key}" if done else step.key
        table = f.table
        named = f.kind == "named_tables"
    if named:
        raise ValueError(f"key path {path!r} ends at the named tables {done}; name an entry and a key inside it")
    return f


def get_value(data: dict[str, Any], path: str) -> Any:
    """The value at ``path`` in a parsed model, the schema default where the file omits it.

    Examples
    --------
    >>> get_value({"gear_pairs": [{"name": "mesh"}]}, "gear_pairs[mesh].damping_ratio")
    0.05
    >>> get_value({}, "materials.aluminium.youngs_modulus")
    70000000000.0
    """
    field = schema_field(path)
    node: Any = data
    done = ""
    table, predefined = ROOT, None
    steps = parse_key_path(path)
    for i, step in enumerate(steps):
        done = f"{done}.{step.key}" if done else step.key
        f = table.field(step.key) if table is not None else None
        table = f.table if f is not None else None
        if predefined is not None:
            predefined = predefined.get(step.key) if isinstance(predefined, dict) else None
        elif f is not None and f.kind == "named_tables":
            predefined = f.default  # the predefined entries (materials) hold the defaults of their keys
        node = node.get(step.key) if isinstance(node, dict) else None
        if node is None:
            for rest in steps[i + 1 :]:
                predefined = predefined.get(rest.key) if isinstance(predefined, dict) else None
            return field.default if predefined is None or isinstance(predefined, dict) else predefined
        if step.entry is not None:
            node = node[_entry_index(node, step.entry, done, path)]
    return node


def set_value(data: dict[str, Any], path: str, value: Any) -> dict[str, Any]:
    """Copy of the parsed model ``data`` with the value at key path ``path`` replaced.

    Parameters
    ----------
    data : dict
        The model file as :func:`tomllib.load` returns it.
    path : str
        Key path, e.g. ``"bearings[in_front].clearance"``.
    value
        New value (number, string, bool or list, as in the file).

    Returns
    -------
    dict
        A deep copy; ``data`` is unchanged. Missing optional tables on the way (e.g. a gear
        without ``microgeometry``) are created.

    Raises
    ------
    ValueError
        The path does not name a value of the model schema or an array entry does not exist.

    Examples
    --------
    >>> d = {"gear_pairs": [{"name": "mesh", "damping_ratio": 0.05}]}
    >>> set_value(d, "gear_pairs[mesh].damping_ratio", 0.1)["gear_pairs"][0]["damping_ratio"]
    0.1
    >>> set_value({}, "materials.aluminium.density", 2650.0)
    {'materials': {'aluminium': {'youngs_modulus': 70000000000.0, 'poisson_ratio': 0.33, 'density': 2650.0}}}
    """
    steps = parse_key_path(path)
    out = copy.deepcopy(data)
    node: dict[str, Any] = out
    table = ROOT
    done = ""
    named = None
    for i, step in enumerate(steps):
        last = i == len(steps) - 1
        if named is not None:  # the entry's name; a predefined entry the file lacks starts as its copy
            done = f"{done}.{step.key}"
            if last:
                raise ValueError(f"key path {path!r} ends at the table {done}; name a key inside it")
            node = node.setdefault(step.key, copy.deepcopy(named.default.get(step.key, {})))
            table, named = named.table, None
            continue
        f = _field(table, step.key, done, path)
        done = f"{done}.{step.key}" if done else step.key
        if f.kind == "named_tables":
            if last or step.entry is not None:
                raise ValueError(f"key path {path!r}: name an entry of {done} as {done}.<name>.<key>")
            node, named = node.setdefault(step.key, {}), f
            continue
        if f.kind == "tables":
            if step.entry is None:
                raise ValueError(
                    f"key path {path!r}: {done} is an array of tables; name the entry as "
                    f"{step.key}[index] or {step.key}[name]"
                )
            items = node.get(step.key, [])
            k = _entry_index(items, step.entry, done, path)
            done = f"{done}[{step.entry}]"
            if last:
                raise ValueError(
                    f"key path {path!r} ends at the table {done}; name a key inside it "
                    f"(one of {', '.join(sorted(g.name for g in f.table.fields))})"
                )
            node, table = items[k], f.table
        elif step.entry is not None:
            raise ValueError(f"key path {path!r}: {done} is not an array of tables, it cannot take [{step.entry}]")
        elif f.kind == "table":
            if last:
                raise ValueError(
                    f"key path {path!r} ends at the table {done}; name a key inside it "
                    f"(one of {', '.join(sorted(g.name for g in f.table.fields))})"
                )
            node = node.setdefault(step.key, {})
            table = f.table
        elif not last:
            raise ValueError(f"key path {path!r}: {done} is a value ({f.kind}), not a table")
        else:
            node[step.key] = value
    return out


def variant_dict(data: dict[str, Any], variation: tuple[tuple[str, Any], ...]) -> dict[str, Any]:
    """``data`` with every ``(key_path, value)`` of ``variation`` applied in order."""
    for path, value in variation:
        data = set_value(data, path, value)
    return data


def variant_model(model_path: str | Path, variation: tuple[tuple[str, Any], ...] = ()) -> GearboxModel:
    """Load a model file with a variation applied and validated.

    The model's ``text`` is the varied file written back as TOML (what an MCAP attaches) and its
    ``sha256`` the hash of that text, so every result names the variant that made it. Without a
    variation the model is loaded as the file is.

    Raises
    ------
    ModelError
        The varied model is not valid (e.g. a value out of its allowed range).
    ValueError
        A key path does not exist.
    """
    from ..model import load

    path = Path(model_path)
    if not variation:
        return load(path)
    data = tomllib.loads(path.read_text())
    varied = variant_dict(data, variation)
    header = "# Variant of {} by the study: {}\n".format(
        path.name, ", ".join(f"{k} = {json.dumps(v)}" for k, v in variation)
    )
    text = header + dumps_toml(varied)
    # The path stays the file's: relative paths inside the model (mesh-table files) resolve from it.
    return from_dict(varied, str(path), text=text, sha256=hashlib.sha256(text.encode()).hexdigest())


# --- a TOML writer for model dicts (tomllib only reads) -----------------------------------------


def _key_text(k: str) -> str:
    return k if _BARE_KEY.match(k) else json.dumps(k)


def _value_text(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value_text(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key_text(k)} = {_value_text(x)}" for k, x in v.items()) + " }"
    raise ValueError(f"cannot write a value of type {type(v).__name__} as TOML: {v!r}")


def _is_table_array(v: Any) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def _dump_table(d: dict[str, Any], prefix: str, lines: list[str]) -> None:
    for k, v in d.items():
        if not isinstance(v, dict) and not _is_table_array(v):
            lines.append(f"{_key_text(k)} = {_value_text(v)}")
    for k, v in d.items():
        name = f"{prefix}.{_key_text(k)}" if prefix else _key_text(k)
        if isinstance(v, dict):
            lines += ["", f"[{name}]"]
            _dump_table(v, name, lines)
        elif _is_table_array(v):
            for item in v:
                lines += ["", f"[[{name}]]"]
                _dump_table(item, name, lines)


def dumps_toml(data: dict[str, Any]) -> str:
    """TOML text of a parsed TOML dict (``tomllib.loads(dumps_toml(d)) == d``).

    Examples
    --------
    >>> dumps_toml({"a": 1.5, "t": {"b": "x"}, "arr": [{"n": 1}, {"n": 2}]})
    'a = 1.5\\n\\n[t]\\nb = "x"\\n\\n[[arr]]\\nn = 1\\n\\n[[arr]]\\nn = 2\\n'
    """
    lines: list[str] = []
    _dump_table(data, "", lines)
    return "\n".join(lines).lstrip("\n") + "\n"
