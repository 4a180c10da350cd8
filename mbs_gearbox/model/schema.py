"""Key-by-key schema of the model file: the read-only view of the keys that :mod:`.gearbox` declares.

Each key is declared once, as a field of a dataclass of :mod:`mbs_gearbox.model.gearbox` made with
:func:`~mbs_gearbox.model.keys.key`. :func:`table_of` reads those declarations back into
:class:`Table` and :class:`Field` records (the key's form in the file follows from the field's type),
which the loader (:mod:`mbs_gearbox.model.loader`) validates against, the key reference
``docs/model-format.md`` is rendered from (:func:`mbs_gearbox.model.docs.render`) and key paths of
parameter studies are looked up in. So the documentation cannot drift from what the loader accepts.

Examples
--------
>>> ROOT.field("gears").table.field("teeth").range_text()
'>= 1 and <= 1000'
>>> ROOT.field("housing").table.field("box").used_when
('kind', 'box', 'shell')
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass, field
from typing import Any

from .gearbox import GearboxModel
from .keys import METADATA, REQUIRED, KeySpec

__all__ = ["MATERIAL", "REQUIRED", "ROOT", "Field", "Table", "table_of"]


@dataclass(frozen=True)
class Field:
    """One key of a table, as the model file sees it.

    Parameters
    ----------
    name : str
        Key as written in the TOML file.
    kind : str
        ``"float"``, ``"int"``, ``"bool"``, ``"str"``, ``"vec3"`` (three floats), ``"floats"`` (list of
        floats), ``"ints"`` (list of integers), ``"strs"`` (list of strings), ``"table"`` (a sub-table
        described by ``table``), ``"tables"`` (an array of sub-tables described by ``table``),
        ``"named_tables"`` (a table of sub-tables ``[<key>.<name>]`` described by ``table``) or ``"map"``
        (an inline table of names to strings).
    unit : str
        SI unit of the value (``"-"`` for dimensionless).
    doc : str
        One-sentence description.
    default : Any
        Default value as the file would write it (lists, ``{}`` for a sub-table), or :data:`REQUIRED`.
    minimum, maximum : float, optional
        Inclusive bounds for numbers (and for every entry of a list of numbers).
    exclusive_minimum : bool
        Whether ``minimum`` itself is excluded.
    choices : tuple of str, optional
        Allowed values of a string (of every value of a map).
    table : Table, optional
        Layout of a sub-table (for ``kind`` ``"table"``, ``"tables"`` and ``"named_tables"``).
    used_when : (str, str, ...), optional
        A sub-table read only when the sibling key ``used_when[0]`` has one of the values ``used_when[1:]``
        (see :meth:`used`).
    keyed_by : str, optional
        For ``"named_tables"``: the field of each entry that holds its table name.
    normalise : bool
        Three numbers that are a direction: not zero, stored as a unit vector.
    """

    name: str
    kind: str
    unit: str
    doc: str
    default: Any = REQUIRED
    minimum: float | None = None
    maximum: float | None = None
    exclusive_minimum: bool = False
    choices: tuple[str, ...] | None = None
    table: "Table | None" = None
    used_when: tuple[str, ...] | None = None
    keyed_by: str | None = None
    normalise: bool = False

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def used(self, siblings: dict[str, Any]) -> bool:
        """Whether the key is read, given the values of its table (``used_when``).

        >>> box = ROOT.field("housing").table.field("box")
        >>> box.used({"kind": "shell"}), box.used({"kind": "fe"})
        (True, False)
        """
        return self.used_when is None or siblings[self.used_when[0]] in self.used_when[1:]

    def used_when_text(self) -> str:
        """The condition of ``used_when`` in words, e.g. ``kind = 'box' or 'shell'``."""
        return f"{self.used_when[0]} = " + " or ".join(repr(v) for v in self.used_when[1:])

    def range_text(self) -> str:
        """Human-readable allowed range, used in error messages and the docs."""
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        lo = hi = None
        if self.minimum is not None:
            lo = f"{'>' if self.exclusive_minimum else '>='} {self.minimum:g}"
        if self.maximum is not None:
            hi = f"<= {self.maximum:g}"
        parts = [p for p in (lo, hi) if p]
        return " and ".join(parts) if parts else "any"


@dataclass(frozen=True)
class Table:
    """Layout of a TOML table: its key path, description, fields and the dataclass it builds."""

    name: str
    doc: str
    fields: tuple[Field, ...] = field(default_factory=tuple)
    cls: type | None = None

    def field(self, name: str) -> Field | None:
        for f in self.fields:
            if f.name == name:
                return f
        return None


_SCALARS = {float: "float", int: "int", bool: "bool", str: "str"}
_PYTHON_TYPES = {kind: tp for tp, kind in _SCALARS.items()}


def _kind(tp: Any, spec: KeySpec, where: str) -> tuple[str, type | None]:
    """Form in the file of a field of Python type ``tp``, and the dataclass of a sub-table."""
    if tp in _SCALARS:
        return _SCALARS[tp], None
    if dataclasses.is_dataclass(tp):
        return "table", tp
    args = typing.get_args(tp)
    if typing.get_origin(tp) is tuple:
        if args == (float, float, float):
            return "vec3", None
        if len(args) == 2 and args[1] is Ellipsis:
            inner = args[0]
            if inner is float:
                return "floats", None
            if inner is int:
                return "ints", None
            if inner is str:
                return "strs", None
            if inner == tuple[str, str]:
                return "map", None
            if dataclasses.is_dataclass(inner):
                return ("named_tables" if spec.keyed_by else "tables"), inner
    raise TypeError(f"{where}: type {tp} has no model-file form (see mbs_gearbox.model.keys.key)")


def _table_doc(cls: type) -> str:
    doc = cls.__doc__ or ""
    if not doc or doc.startswith(cls.__name__ + "("):
        raise TypeError(f"{cls.__name__}: a table's dataclass needs a docstring (its description in the docs)")
    return " ".join(doc.strip().split("\n\n")[0].split())


def _file_form(value: Any, kind: str, table: Table | None, keyed_by: str | None, where: str) -> Any:
    """A field's Python default as the file would write it, checked against the field's kind."""
    if value is REQUIRED:
        return REQUIRED
    if kind == "table":
        if value != table.cls():
            raise TypeError(f"{where}: the default of a sub-table must be its dataclass's defaults")
        return {}
    if kind == "tables":
        if value != ():
            raise TypeError(f"{where}: an array of tables defaults to ()")
        return []
    if kind == "named_tables":
        return {
            getattr(v, keyed_by): {
                f.name: _file_form(getattr(v, f.name), f.kind, f.table, None, where) for f in table.fields
            }
            for v in value
        }
    if kind == "map":
        return dict(value)
    if kind in ("vec3", "floats", "ints", "strs"):
        item = {"strs": str, "ints": int}.get(kind, float)
        if not isinstance(value, tuple) or not all(type(x) is item for x in value):
            raise TypeError(f"{where}: default {value!r} must be a tuple of {item.__name__}")
        return list(value)
    if type(value) is not _PYTHON_TYPES[kind]:
        raise TypeError(f"{where}: default {value!r} must be a {kind}")
    return value


def table_of(cls: type, name: str = "") -> Table:
    """The :class:`Table` of a dataclass whose fields are declared with :func:`~.keys.key`.

    Fields without a key declaration (e.g. ``GearboxModel.path``) are not keys of the file. Nested
    dataclasses become sub-tables named by their key path.

    Parameters
    ----------
    cls : type
        A dataclass of :mod:`mbs_gearbox.model.gearbox`.
    name : str
        Key path of the table ("" for the top level).

    Raises
    ------
    TypeError
        For a declaration the file cannot express (a type without a file form, a default of the wrong
        type, an optional sub-table with required keys, a ``used_when`` that names no sibling choice).

    Examples
    --------
    >>> from mbs_gearbox.model import Segment
    >>> t = table_of(Segment, "shafts.segments")
    >>> [(f.name, f.kind, f.unit, f.default) for f in t.fields][2]
    ('bore', 'float', 'm', 0.0)
    """
    hints = typing.get_type_hints(cls)
    fields = []
    for dc_field in dataclasses.fields(cls):
        spec = dc_field.metadata.get(METADATA)
        if spec is None:
            continue
        where = f"{cls.__name__}.{dc_field.name}"
        kind, sub_cls = _kind(hints[dc_field.name], spec, where)
        sub = None
        if sub_cls is not None:
            path = f"{name}.{dc_field.name}" if name else dc_field.name
            sub = table_of(sub_cls, f"{path}.<{spec.keyed_by}>" if spec.keyed_by else path)
            if kind == "named_tables" and spec.keyed_by not in {f.name for f in dataclasses.fields(sub_cls)}:
                raise TypeError(f"{where}: {sub_cls.__name__} has no field {spec.keyed_by!r} to hold the table name")
        has_default = dc_field.default is not dataclasses.MISSING
        if kind == "table" and has_default and spec.used_when is None and any(g.required for g in sub.fields):
            raise TypeError(f"{where}: an optional sub-table cannot have required keys without used_when")
        default = REQUIRED if spec.required or not has_default else dc_field.default
        fields.append(
            Field(
                name=dc_field.name,
                kind=kind,
                unit=spec.unit,
                doc=spec.doc,
                default=_file_form(default, kind, sub, spec.keyed_by, where),
                minimum=spec.minimum,
                maximum=spec.maximum,
                exclusive_minimum=spec.exclusive_minimum,
                choices=spec.choices,
                table=sub,
                used_when=spec.used_when,
                keyed_by=spec.keyed_by,
                normalise=spec.normalise,
            )
        )
    table = Table(name, _table_doc(cls), tuple(fields), cls)
    for f in table.fields:
        if f.used_when is not None:
            sibling = table.field(f.used_when[0])
            values = f.used_when[1:]
            if f.kind != "table" or sibling is None or not values or not set(values) <= set(sibling.choices or ()):
                raise TypeError(f"{cls.__name__}.{f.name}: used_when must name a sibling key and some of its choices")
    return table


ROOT = table_of(GearboxModel)
"""Top level of a model file."""

MATERIAL = ROOT.field("materials").table
"""Layout of a ``[materials.<name>]`` table."""
