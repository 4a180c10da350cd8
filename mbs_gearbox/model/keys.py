"""Declaring a key of the model file once: :func:`key` is a dataclass field that carries the key's unit,
documentation, default and allowed range.

The dataclasses of :mod:`mbs_gearbox.model.gearbox` declare every key with it; the schema view
(:mod:`mbs_gearbox.model.schema`), the loader and ``docs/model-format.md`` read these declarations back
with :func:`dataclasses.fields`, so a key exists in exactly one place.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

REQUIRED: Any = object()
"""Sentinel default: the key must be given in the file."""

METADATA = "mbs_gearbox.key"
"""Name of the dataclass-field metadata entry that holds a :class:`KeySpec`."""


@dataclass(frozen=True)
class KeySpec:
    """What the model file says about one key, beyond its Python type (see :func:`key`)."""

    unit: str
    doc: str
    minimum: float | None = None
    maximum: float | None = None
    exclusive_minimum: bool = False
    choices: tuple[str, ...] | None = None
    required: bool = False
    used_when: tuple[str, ...] | None = None
    keyed_by: str | None = None
    normalise: bool = False


def key(
    default: Any = REQUIRED,
    unit: str = "-",
    doc: str = "",
    *,
    minimum: float | None = None,
    maximum: float | None = None,
    greater_than: float | None = None,
    choices: tuple[str, ...] | None = None,
    required: bool = False,
    used_when: tuple[str, ...] | None = None,
    keyed_by: str | None = None,
    normalise: bool = False,
) -> Any:
    """A dataclass field that is a key of the model file.

    The key's name is the field's name and its form in the file follows the field's type: ``float``,
    ``int``, ``bool``, ``str``; ``tuple[float, float, float]`` (three numbers); ``tuple[float, ...]``,
    ``tuple[int, ...]`` and ``tuple[str, ...]`` (lists); a dataclass (a sub-table); ``tuple[<dataclass>,
    ...]`` (an array of tables, ``[[...]]``, or with ``keyed_by`` a table of named tables);
    ``tuple[tuple[str, str], ...]`` (an inline table of names to strings, stored sorted by name).

    Parameters
    ----------
    default
        Value when the file omits the key, in the field's Python form (tuples for lists, an instance
        for a sub-table); :data:`REQUIRED` (the default) makes the key required.
    unit : str
        SI unit (``"-"`` for dimensionless or text).
    doc : str
        What the key means, in a sentence or two (rendered into ``docs/model-format.md``).
    minimum, maximum : float, optional
        Inclusive bounds of a number (of every entry of a list of numbers).
    greater_than : float, optional
        Exclusive lower bound, instead of ``minimum``.
    choices : tuple of str, optional
        Allowed values of a string (of every value of an inline table of names).
    required : bool
        The file must give the key although the field has a default: the default is then only what an
        unused table (see ``used_when``) holds.
    used_when : (str, str, ...), optional
        For a sub-table: it is read only when the sibling key ``used_when[0]`` has one of the values
        ``used_when[1:]`` (then its required keys must be given); otherwise the field holds ``default``.
    keyed_by : str, optional
        For a tuple of dataclasses: the file writes it as ``[<key>.<name>]`` tables, and the field named
        ``keyed_by`` of each entry is its table name. File entries replace default entries of the same
        name and add the others after them.
    normalise : bool
        For three numbers: a direction, which must not be zero and is stored as a unit vector.

    Returns
    -------
    dataclasses.Field
        A field with the :class:`KeySpec` in its metadata.

    Examples
    --------
    >>> from dataclasses import dataclass, fields
    >>> @dataclass(frozen=True, kw_only=True)
    ... class Spring:
    ...     '''A linear spring.'''
    ...     stiffness: float = key(1e6, "N/m", "Spring rate.", greater_than=0.0)
    >>> spec = fields(Spring)[0].metadata[METADATA]
    >>> Spring().stiffness, spec.unit, spec.minimum, spec.exclusive_minimum
    (1000000.0, 'N/m', 0.0, True)
    """
    if not doc:
        raise TypeError("key(): every key needs a doc")
    if minimum is not None and greater_than is not None:
        raise TypeError("key(): give minimum or greater_than, not both")
    if required and default is REQUIRED:
        raise TypeError("key(): required=True is for a key with a placeholder default; omit the default instead")
    spec = KeySpec(
        unit=unit,
        doc=doc,
        minimum=greater_than if greater_than is not None else minimum,
        maximum=maximum,
        exclusive_minimum=greater_than is not None,
        choices=choices,
        required=required or default is REQUIRED,
        used_when=used_when,
        keyed_by=keyed_by,
        normalise=normalise,
    )
    if default is REQUIRED:
        return dataclasses.field(metadata={METADATA: spec})
    return dataclasses.field(default=default, metadata={METADATA: spec})
