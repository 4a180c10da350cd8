"""Issue 18: model files mutated at random (drop, duplicate, retype, scale, unknown keys) either load or are
refused with exit code 2 and the key named, never a traceback, never bad input accepted in silence.

A seeded generator makes 240 mutations of the shipped models (40 per model), each checked through the command
line's ``check`` command in-process (load only: schema, references and the files the model names; no physics).
The oracle is the key declarations of the model (:mod:`mbs_gearbox.model.gearbox`, read through
``model.schema``), not the loader's code: a required key dropped, a value of the wrong type, a number outside
its declared range or not finite, a duplicated named entry and an unknown key must be refused naming the key;
any other mutation may load, and then the loaded model must hold the mutated value (a value the loader
replaced or ignored would be a silent acceptance).

What it would catch: an exception escaping ``main`` (a traceback), an internal error (exit 1), exit 0 for a
value outside its range, a message that does not name the key, a loader that drops a key it accepted.
"""

from __future__ import annotations

import contextlib
import copy
import io
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.cli import main
from mbs_gearbox.model import load
from mbs_gearbox.model.schema import ROOT, Field, Table
from mbs_gearbox.studies.variation import dumps_toml

ROOT_DIR = Path(__file__).resolve().parents[1]
MODELS = sorted((ROOT_DIR / "models").glob("*.toml"))
CASES_PER_MODEL = 40
SEED = 18


@dataclass(frozen=True)
class Leaf:
    path: tuple  # keys and indices into the parsed TOML
    field: Field
    read: bool  # the table holding it is read (not a table used only for another value of a sibling key)


def _walk(data: dict, table: Table, path: tuple = (), read: bool = True):
    """Every key of ``data`` with its schema field (tables too, then their keys)."""
    for k, v in data.items():
        f = table.field(k)
        if f is None:
            continue
        here = path + (k,)
        yield Leaf(here, f, read)
        used = read
        if f.used_when is not None:
            sibling, *values = f.used_when
            used = read and data.get(sibling, table.field(sibling).default) in values
        if f.kind == "table" and isinstance(v, dict):
            yield from _walk(v, f.table, here, used)
        elif f.kind == "tables" and isinstance(v, list):
            for i, x in enumerate(v):
                yield from _walk(x, f.table, here + (i,), used)
        elif f.kind == "named_tables" and isinstance(v, dict):
            for name, x in v.items():
                yield from _walk(x, f.table, here + (name,), used)


def key_text(path: tuple) -> str:
    """The key path as the loader writes it: ``shafts[0].segments[1].length``, ``materials.steel.density``."""
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else p)
    return out


def _get(data, path):
    for p in path:
        data = data[p]
    return data


def _set(data, path, value):
    _get(data, path[:-1])[path[-1]] = value


def _in_range(f: Field, v: float) -> bool:
    if not math.isfinite(v):
        return False
    if f.minimum is not None and (v <= f.minimum if f.exclusive_minimum else v < f.minimum):
        return False
    return f.maximum is None or v <= f.maximum


def mutate(data: dict, rng: np.random.Generator) -> tuple[dict, str, str, bool, object]:
    """One random mutation: (data, kind, key path, whether the declarations say it must be refused, the value
    the loaded model must hold if accepted, or None)."""
    d = copy.deepcopy(data)
    leaves = list(_walk(d, ROOT))
    kind = rng.choice(["drop", "retype", "scale", "scale", "duplicate", "unknown"])
    if kind == "duplicate":
        arrays = [lf for lf in leaves if lf.field.kind == "tables" and _get(d, lf.path)]
        lf = arrays[rng.integers(len(arrays))]
        items = _get(d, lf.path)
        items.append(copy.deepcopy(items[rng.integers(len(items))]))
        named = any(f.name == "name" for f in lf.field.table.fields)
        return d, kind, key_text(lf.path), named, None
    if kind == "unknown":
        tables = [lf for lf in leaves if lf.field.kind == "table" and isinstance(_get(d, lf.path), dict)]
        lf = tables[rng.integers(len(tables))]
        _get(d, lf.path)["colour"] = "red"
        return d, kind, key_text(lf.path + ("colour",)), True, None
    if kind == "drop":
        lf = leaves[rng.integers(len(leaves))]
        del _get(d, lf.path[:-1])[lf.path[-1]]
        # a required key of a table that is read (used_when tables are asked for only where they are used)
        return d, kind, key_text(lf.path), lf.field.required and lf.read, None
    numbers = [lf for lf in leaves if lf.field.kind in ("float", "int", "vec3", "floats")]
    if kind == "retype":
        lf = leaves[rng.integers(len(leaves))]
        wrong = {"str": 3.5, "bool": "yes", "float": "fast", "int": 2.5, "vec3": "x", "floats": "x", "strs": 1.0}
        if lf.field.kind not in wrong:
            wrong_value = [1, 2]  # a table or map given as a list
        else:
            wrong_value = wrong[lf.field.kind]
        _set(d, lf.path, wrong_value)
        return d, kind, key_text(lf.path), True, None
    lf = numbers[rng.integers(len(numbers))]
    f = lf.field
    factor = float(rng.choice([-1.0, 0.0, 1e-6, 0.5, 2.0, 1e6, 1e12, math.inf, math.nan]))
    value = _get(d, lf.path)
    path = lf.path
    if isinstance(value, list):  # one entry of a list of numbers
        if not value:
            return d, "none", key_text(path), False, None
        path = path + (int(rng.integers(len(value))),)
        value = value[path[-1]]
    new = value * factor
    if f.kind == "int":
        new = int(round(new)) if math.isfinite(new) else new
    _set(d, path, new)
    must_refuse = lf.read and not _in_range(f, float(new))
    if f.normalise:  # a direction is stored as a unit vector: refused if zero, else not comparable
        return d, kind, key_text(lf.path), lf.read and all(x == 0 for x in _get(d, lf.path)) or must_refuse, None
    return d, kind, key_text(lf.path), must_refuse, (lf.path, path, new)


def _loaded_value(model, file_path: tuple):
    """The value the loaded model holds at a file key path (dataclass fields carry the keys' names)."""
    obj = model
    for p in file_path:
        if isinstance(p, int):
            obj = obj[p]
        elif isinstance(obj, tuple) and obj and hasattr(obj[0], "name"):
            obj = next(x for x in obj if x.name == p)  # a named table
        else:
            obj = getattr(obj, p)
    return obj


def run_check(path: Path) -> tuple[int | None, str, BaseException | None]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            return main(["check", str(path)]), err.getvalue(), None
        except BaseException as exc:  # anything escaping main is a traceback for the user
            return None, err.getvalue(), exc


def test_mutated_models_load_or_name_the_key(tmp_path):
    rng = np.random.default_rng(SEED)
    counts = dict(cases=0, loaded=0, refused_with_key=0, tracebacks=0, internal_errors=0, silent=0, unnamed=0)
    problems = []
    for model_file in MODELS:
        data = tomllib.loads(model_file.read_text())
        for i in range(CASES_PER_MODEL):
            d, kind, key, must_refuse, expect = mutate(data, rng)
            if kind == "none":
                continue
            path = tmp_path / model_file.name  # beside nothing: referenced files are resolved from here
            path.write_text(dumps_toml(d))
            counts["cases"] += 1
            code, err, exc = run_check(path)
            what = f"{model_file.name} #{i} {kind} {key}"
            if exc is not None:
                counts["tracebacks"] += 1
                problems.append(f"{what}: {type(exc).__name__}: {exc}")
            elif code == 0:
                counts["loaded"] += 1
                if must_refuse:
                    counts["silent"] += 1
                    problems.append(f"{what}: accepted although the declarations refuse it")
                elif expect is not None:
                    _, value_path, new = expect
                    got = _loaded_value(load(path), value_path)
                    if got != new:
                        counts["silent"] += 1
                        problems.append(f"{what}: accepted {new!r} but the model holds {got!r}")
            elif code == 2:
                keys = [ln.strip().split(": ", 1)[0] for ln in err.splitlines()[1:] if ": " in ln]
                if not keys or "<file>" in keys:
                    counts["unnamed"] += 1
                    problems.append(f"{what}: refused without a key: {err.strip()}")
                elif must_refuse and not any(k.startswith(key) or key.startswith(k) for k in keys):
                    counts["unnamed"] += 1
                    problems.append(f"{what}: refused without naming {key}: {err.strip()}")
                else:
                    counts["refused_with_key"] += 1
            else:
                counts["internal_errors"] += 1
                problems.append(f"{what}: exit {code}: {err.strip()}")
    print(f"fuzz counts: {counts}")
    assert counts["cases"] >= 200
    assert not problems, "\n".join(problems[:20])
    assert counts["loaded"] + counts["refused_with_key"] == counts["cases"]


@pytest.mark.parametrize("kind", ["retype", "scale", "drop", "duplicate", "unknown"])
def test_every_mutation_kind_is_drawn(kind):
    """The generator reaches every kind of mutation within the first cases (else the fuzz test would
    silently test less)."""
    rng = np.random.default_rng(SEED)
    data = tomllib.loads(MODELS[0].read_text())
    assert kind in {mutate(data, rng)[1] for _ in range(60)}


def _named_arrays(table: Table = ROOT, prefix: tuple = ()):
    for f in table.fields:
        here = prefix + (f.name,)
        if f.kind == "tables" and f.table.field("name") is not None:
            yield here
        if f.kind in ("table", "tables") and f.table is not None:
            yield from _named_arrays(f.table, here)


def test_every_named_array_refuses_a_duplicate_name(tmp_path):
    """Every array of tables whose entries have a ``name`` (found from the declarations) refuses two entries of
    the same name, naming the second (found by the fuzz test: housing points and harmonic forces were not
    checked, and a duplicate silently replaced the first where names are looked up)."""
    checked = set()
    for model_file in MODELS:
        data = tomllib.loads(model_file.read_text())
        for path in _named_arrays():
            try:
                items = _get(data, path)
            except KeyError:
                continue
            if not items or "[" in key_text(path):
                continue
            d = copy.deepcopy(data)
            _get(d, path).append(copy.deepcopy(items[0]))
            f = tmp_path / model_file.name
            f.write_text(dumps_toml(d))
            code, err, exc = run_check(f)
            n = len(items)
            assert exc is None and code == 2, (model_file.name, path, err)
            assert f"{key_text(path)}[{n}].name: duplicate name {items[0]['name']!r} (also {key_text(path)}[0])" in err
            checked.add(key_text(path))
    assert {"housing.points", "excitations.harmonic_force", "bearings", "shafts"} <= checked
