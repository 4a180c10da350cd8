"""The gearbox model: immutable dataclasses and the validating TOML loader.

>>> from mbs_gearbox.model import load
>>> m = load("models/quickstart.toml")   # doctest: +SKIP

Every key of the model file is declared once, as a field of a dataclass of :mod:`.gearbox` made with
:func:`.keys.key`, which carries its default, unit, documentation and allowed range. The field's type
gives the key's form in the file. :mod:`.schema` reads the declarations back into a read-only
:class:`~.schema.Table` / :class:`~.schema.Field` view (``schema.ROOT``). The loader checks a file
against that view and fills the dataclasses from it, ``docs/model-format.md`` is rendered from it, and
parameter studies look key paths up in it.

Adding a key
------------
Add one line to the dataclass of its table in :mod:`.gearbox`, e.g. on ``GearPair``::

    backlash: float = key(50e-6, "m", "Circumferential backlash.", minimum=0.0, maximum=5e-3)

The first argument is the default; leave it out and the key is required. The type gives the key's
form in the file: ``float``, ``int``, ``bool``, ``str``; ``Vec3`` (three numbers, ``normalise=True``
for a direction); ``tuple[float, ...]`` or ``tuple[str, ...]`` (a list); ``NameMap`` (an inline table of
names to strings). Then run ``python -m mbs_gearbox.model.docs > docs/model-format.md``. The loader
checks the key's type and range, reports it when it is missing or unknown, and passes it to the
dataclass with no more code. A rule that involves other keys (a name that must exist, a range that
depends on another key's value) goes into the reference pass of :mod:`.loader`, with the key path in
its message.

Adding a table
--------------
Write a ``@dataclass(frozen=True, kw_only=True)`` class whose docstring describes the table (the docs
print it) and whose fields are keys. Then add one key of that type to the parent table:

- ``disk: Disk = key(Disk(), doc=...)``: a sub-table ``[disk]``. Every key of an optional sub-table
  needs a default, unless the table is read only for one value of a sibling key, e.g.
  ``used_when=("kind", "disk")``; then ``required=True`` marks the keys the file must give, and the
  default is only what the unused table holds.
- ``disks: tuple[Disk, ...] = key((), doc=...)``: an array of tables ``[[disks]]``.
- ``key(..., keyed_by="name")`` on a tuple of dataclasses: named tables ``[disks.<name>]``, the table
  name going into the field ``name``.

>>> from dataclasses import dataclass
>>> from mbs_gearbox.model.keys import key
>>> from mbs_gearbox.model.schema import table_of
>>> @dataclass(frozen=True, kw_only=True)
... class Disk:
...     '''A rigid disk on a shaft.'''
...     shaft: str = key(doc="Shaft that carries the disk.")
...     mass: float = key(unit="kg", doc="Mass of the disk.", greater_than=0.0)
...     polar_inertia: float = key(0.0, "kg m^2", "Polar moment of inertia.", minimum=0.0)
>>> for f in table_of(Disk, "disks").fields:
...     print(f.name, f.kind, f.unit, "required" if f.required else f.default, f.range_text())
shaft str - required any
mass float kg required > 0
polar_inertia float kg m^2 0.0 >= 0
>>> Disk(shaft="input", mass=2.0)
Disk(shaft='input', mass=2.0, polar_inertia=0.0)
"""

from .errors import Issue, ModelError
from .gearbox import (
    BasicRack,
    Bearing,
    BearingCoefficients,
    Box,
    Clutch,
    Disk,
    Drive,
    Eccentricity,
    Excitations,
    FEImport,
    Gear,
    GearboxModel,
    GearPair,
    HarmonicForce,
    Housing,
    Imbalance,
    Load,
    Material,
    MeshTableSpec,
    Meta,
    Microgeometry,
    Mount,
    OperatingPoint,
    Point,
    Runup,
    Segment,
    Shaft,
    Solver,
    TorqueRipple,
    TransmissionErrorSeries,
)
from .loader import from_dict, load

__all__ = [
    "BasicRack",
    "Bearing",
    "BearingCoefficients",
    "Box",
    "Clutch",
    "Disk",
    "Drive",
    "Eccentricity",
    "Excitations",
    "FEImport",
    "Gear",
    "GearboxModel",
    "GearPair",
    "HarmonicForce",
    "Housing",
    "Imbalance",
    "Issue",
    "Load",
    "Material",
    "Meta",
    "MeshTableSpec",
    "Microgeometry",
    "ModelError",
    "Mount",
    "OperatingPoint",
    "Point",
    "Runup",
    "Segment",
    "Shaft",
    "Solver",
    "TorqueRipple",
    "TransmissionErrorSeries",
    "from_dict",
    "load",
]
