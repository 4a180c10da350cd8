"""The recording vocabulary: every topic a recording holds, with its channels, units and meaning.

A :class:`TopicKind` names one kind of topic (``/bearing/<bearing>/force`` is one kind, with the
bearing name as its *item*). Writers build topic names with the functions of this module
(:func:`bearing_force` and friends, :meth:`TopicKind.topic`), readers list and parse them with
:func:`parse`; the topic tables of ``docs/recording.md`` are generated from :data:`RUN_TOPICS` and
:data:`HARMONIC_TOPICS` (``python -m mbs_gearbox.record.docs``), so that the file format, its
documentation and its readers cannot drift apart.

Two recordings use this vocabulary: a time-domain run (operating point or run-up,
:data:`RUN_TOPICS`, sample times in seconds) and a harmonic sweep (:data:`HARMONIC_TOPICS`, whose
log time is the input speed in rpm read as seconds). Every block topic of either has a decimated
preview copy ``/preview<topic>`` (:func:`preview`) for viewers; readers skip those.

Examples
--------
>>> bearing_force("B1")
'/bearing/B1/force'
>>> kind, item = parse("/housing/point/top/velocity")
>>> kind.key, item, kind.channels, kind.units
('housing_point_velocity', 'top', ('vx', 'vy', 'vz'), ('m/s', 'm/s', 'm/s'))
>>> HOUSING_MODAL_VELOCITIES.channel_names(3)
('qd0', 'qd1', 'qd2')
>>> parse(preview(mesh_dte("stage1"))) is None  # a preview is a copy, not a kind of its own
True
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Sequence

#: Prefix of the decimated preview copy of every block topic.
PREVIEW_PREFIX = "/preview"

#: Metadata record of the run: model hash, step size, operating point, versions, status, solver statistics.
RUN_RECORD = "run"
#: Metadata record with the kinematics for order analysis (JSON under :data:`GEARBOX_KEY`).
GEARBOX_RECORD = "gearbox"
#: Key of the kinematics JSON in :data:`GEARBOX_RECORD`.
GEARBOX_KEY = "json"
#: Metadata record of a harmonic sweep (speed axis, lines and their orders).
HARMONIC_RECORD = "harmonic"
#: Metadata record of the coupled natural frequencies at the result's speeds (JSON under :data:`MODES_KEY`).
MODES_RECORD = "modes"
#: Key of the modes JSON in :data:`MODES_RECORD`.
MODES_KEY = "json"
#: Metadata record of every mesh's static transmission error and stiffness over one mesh cycle at its static
#: force (JSON under :data:`MESH_STE_KEY`).
MESH_STE_RECORD = "mesh_ste"
#: Key of the STE JSON in :data:`MESH_STE_RECORD`.
MESH_STE_KEY = "json"

#: Attachment: the model file as loaded.
MODEL_ATTACHMENT = "model.toml"
#: Attachment: the solver settings used (JSON).
SOLVER_SETTINGS_ATTACHMENT = "solver_settings.json"
#: Attachment (flexible housing only): the radiating surface and its velocity maps (``.npz``).
HOUSING_SURFACE_ATTACHMENT = "housing_surface.npz"
#: Attachments ``restart/<time in ns, 20 digits>``: the restart state after each recorded chunk (:mod:`.restart`).
RESTART_ATTACHMENT_PREFIX = "restart/"

_LAYOUTS = ("fixed", "numbered", "lines", "lines+upper")
#: Channel of a harmonic topic that holds the upper effective estimate over all lines.
UPPER = "upper"


@dataclass(frozen=True)
class TopicKind:
    """One kind of recorded topic.

    Attributes
    ----------
    key : str
        Identifier of the kind, e.g. ``"bearing_force"``.
    pattern : str
        The topic with ``{}`` where the item name goes (``"/bearing/{}/force"``); a kind without
        ``{}`` is a single topic (``"/drive/torque"``).
    item : str
        What the item names (``"shaft"``, ``"pair"``, ``"bearing"``, ``"mount"``, ``"point"``);
        ``""`` for a single topic.
    channels : tuple of str
        Channel names for ``layout="fixed"``; the prefix of the numbered channels for
        ``"numbered"``; the per-line components for ``"lines"``/``"lines+upper"`` (``""`` for a
        scalar per line).
    units : tuple of str
        One unit per entry of ``channels``.
    meaning : str
        One line: what the topic holds (as in ``docs/recording.md``).
    condition : str
        When it is recorded (``"flexible housing only"``); ``""`` for always.
    layout : {"fixed", "numbered", "lines", "lines+upper"}
        ``"numbered"``: one channel per housing mode, ``q0 ... q<m-1>``; ``"lines"``: one channel
        per excitation line of a harmonic sweep (``<line>`` or ``<line>.<component>``);
        ``"lines+upper"``: those and the upper effective estimate :data:`UPPER` after them.
    """

    key: str
    pattern: str
    item: str
    channels: tuple[str, ...]
    units: tuple[str, ...]
    meaning: str
    condition: str = ""
    layout: str = "fixed"
    _regex: re.Pattern = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.layout not in _LAYOUTS:
            raise ValueError(f"TopicKind {self.key}: layout must be one of {_LAYOUTS}, got {self.layout!r}")
        if len(self.units) != len(self.channels):
            raise ValueError(f"TopicKind {self.key}: {len(self.channels)} channels but {len(self.units)} units")
        if ("{}" in self.pattern) != bool(self.item):
            raise ValueError(f"TopicKind {self.key}: pattern {self.pattern!r} and item {self.item!r} disagree")
        head, _, tail = self.pattern.partition("{}")
        rx = re.escape(head) + ("([^/]+)" + re.escape(tail) if self.item else "")
        object.__setattr__(self, "_regex", re.compile(rx + r"\Z"))

    def topic(self, item: str | None = None) -> str:
        """The topic of one item (no argument for a single topic).

        >>> SHAFT_SPEED.topic("input"), DRIVE_TORQUE.topic()
        ('/shaft/input/speed', '/drive/torque')
        """
        if not self.item:
            if item is not None:
                raise ValueError(f"topic {self.pattern!r} is a single topic; it takes no {self.key} item name")
            return self.pattern
        if not item or "/" in item:
            raise ValueError(f"{self.item} name for topic {self.pattern!r} must be non-empty without '/', got {item!r}")
        return self.pattern.format(item)

    def item_of(self, topic: str) -> str | None:
        """The item name if ``topic`` is of this kind (``""`` for a single topic), else ``None``.

        >>> BEARING_FORCE.item_of("/bearing/B1/force"), BEARING_FORCE.item_of("/mesh/m/dte")
        ('B1', None)
        """
        m = self._regex.match(topic)
        if m is None:
            return None
        return m.group(1) if self.item else ""

    def channel_names(self, count: int | Sequence[str] | None = None) -> tuple[str, ...]:
        """Channel names as recorded.

        Parameters
        ----------
        count : int or sequence of str, optional
            Number of housing modes (``layout="numbered"``) or the names of the excitation lines
            (``"lines"``, ``"lines+upper"``); nothing for ``"fixed"``.

        >>> HARMONIC_BEARING_FORCE.channel_names(["mesh 1x"])[:4]
        ('mesh 1x.Fx', 'mesh 1x.Fy', 'mesh 1x.Fz', 'upper.Fx')
        """
        return tuple(c for c, _ in self._expand(count))

    def channel_units(self, count: int | Sequence[str] | None = None) -> tuple[str, ...]:
        """One unit per channel of :meth:`channel_names` (same argument)."""
        return tuple(u for _, u in self._expand(count))

    def _expand(self, count: int | Sequence[str] | None) -> list[tuple[str, str]]:
        if self.layout == "fixed":
            if count is not None:
                raise ValueError(f"topic kind {self.key} has fixed channels; got {count!r}")
            return list(zip(self.channels, self.units))
        if self.layout == "numbered":
            if not isinstance(count, int) or count < 0:
                raise ValueError(f"topic kind {self.key} needs the number of modes (int >= 0), got {count!r}")
            return [(f"{self.channels[0]}{i}", self.units[0]) for i in range(count)]
        if count is None or isinstance(count, (int, str)):
            raise ValueError(f"topic kind {self.key} needs the names of the excitation lines, got {count!r}")
        lines = list(count) + ([UPPER] if self.layout == "lines+upper" else [])
        return [(f"{ln}.{c}" if c else ln, u) for ln in lines for c, u in zip(self.channels, self.units)]


_FORCE = ("Fx", "Fy", "Fz")
_VELOCITY = ("vx", "vy", "vz")
_FLEX = "flexible housing only"

SHAFT_SPEED = TopicKind(
    "shaft_speed",
    "/shaft/{}/speed",
    "shaft",
    ("angle", "speed"),
    ("rad", "rad/s"),
    "spin angle (the tacho) and speed of every shaft",
)
MESH_DTE = TopicKind(
    "mesh_dte",
    "/mesh/{}/dte",
    "pair",
    ("dte", "force", "position"),
    ("m", "N", "-"),
    "dynamic transmission error (compression along the transverse line of action), mesh force along it, "
    "mesh-cycle position in [0, 1)",
)
MESH_FACE_LOAD = TopicKind(
    "mesh_face_load",
    "/mesh/{}/face_load",
    "pair",
    ("misalignment", "moment", "load_centre", "peak_to_mean"),
    ("m", "N m", "m", "-"),
    "load across the face width: dynamic misalignment (extra compression across the face from the gears' relative "
    "tilt in the plane of action, growing along the common shaft axis), mesh tilting moment about the face centre, "
    "load centre from the face centre along that axis, and the instantaneous peak-to-mean line load w_max / w_m of "
    "the drive flank (K_Hbeta is that of the distribution averaged over mesh cycles: the run summary)",
    "sliced meshes only",
)
MESH_SLICE_LOAD = TopicKind(
    "mesh_slice_load",
    "/mesh/{}/slice_load",
    "pair",
    ("w",),
    ("N/m",),
    "line load of each slice across the face width (drive flank positive), in the order of the slice centres along "
    "the common shaft axis (run metadata 'meshes')",
    "sliced meshes only",
    "numbered",
)
BEARING_FORCE = TopicKind(
    "bearing_force",
    "/bearing/{}/force",
    "bearing",
    _FORCE + ("Mx", "My", "Mz"),
    ("N",) * 3 + ("N m",) * 3,
    "force and moment that the shaft exerts on the outer ring (housing side), in gearbox coordinates, "
    "about the bearing centre",
)
MOUNT_FORCE = TopicKind(
    "mount_force",
    "/mount/{}/force",
    "mount",
    _FORCE,
    ("N",) * 3,
    "force the housing exerts on the ground at a mount",
    _FLEX,
)
HOUSING_MODAL_COORDINATES = TopicKind(
    "housing_modal_coordinates",
    "/housing/modal_coordinates",
    "",
    ("q",),
    ("-",),
    "modal coordinates of the reduced housing",
    _FLEX,
    "numbered",
)
HOUSING_MODAL_VELOCITIES = TopicKind(
    "housing_modal_velocities",
    "/housing/modal_velocities",
    "",
    ("qd",),
    ("1/s",),
    "their time derivatives",
    _FLEX,
    "numbered",
)
HOUSING_FRAME_VELOCITY = TopicKind(
    "housing_frame_velocity",
    "/housing/frame_velocity",
    "",
    _VELOCITY + ("wx", "wy", "wz"),
    ("m/s",) * 3 + ("rad/s",) * 3,
    "velocity and angular velocity of the housing's floating frame (its rigid-body motion on the mounts), "
    "gearbox coordinates",
    _FLEX,
)
HOUSING_POINT_VELOCITY = TopicKind(
    "housing_point_velocity",
    "/housing/point/{}/velocity",
    "point",
    _VELOCITY,
    ("m/s",) * 3,
    "velocity of a named housing point relative to the ground, gearbox coordinates",
    _FLEX,
)
ROTOR_SPEED = TopicKind(
    "rotor_speed",
    "/rotor/{}/speed",
    "rotor",
    ("angle", "speed"),
    ("rad", "rad/s"),
    "spin angle and speed of a drive motor's rotor or a load machine, on their couplings",
    "a driveline with couplings only",
)
DRIVE_TORQUE = TopicKind(
    "drive_torque",
    "/drive/torque",
    "",
    ("torque",),
    ("N m",),
    "torque the drive applies to the input shaft (the coupling's, for a motor on a coupling)",
)

HARMONIC_FREQUENCY = TopicKind(
    "harmonic_frequency",
    "/harmonic/frequency",
    "",
    ("",),
    ("Hz",),
    "excitation frequency of each line",
    layout="lines",
)
HARMONIC_ERP = TopicKind(
    "harmonic_erp",
    "/harmonic/erp",
    "",
    ("",),
    ("W",),
    "equivalent radiated power of the housing surface per line and of the upper effective estimate "
    "(radiation efficiency 1)",
    _FLEX,
    "lines+upper",
)
HARMONIC_ERP_LEVEL = TopicKind(
    "harmonic_erp_level",
    "/harmonic/erp_level",
    "",
    ("",),
    ("dB re 1 pW",),
    "the same as a sound power level",
    _FLEX,
    "lines+upper",
)
HARMONIC_MESH_FORCE = TopicKind(
    "harmonic_mesh_force",
    "/harmonic/mesh/{}/force_amplitude",
    "pair",
    ("",),
    ("N",),
    "peak amplitude of the dynamic mesh force per line and of the upper effective estimate",
    layout="lines+upper",
)
HARMONIC_BEARING_FORCE = TopicKind(
    "harmonic_bearing_force",
    "/harmonic/bearing/{}/force_amplitude",
    "bearing",
    _FORCE,
    ("N",) * 3,
    "peak amplitude of the load on the outer ring per line and direction, gearbox coordinates",
    layout="lines+upper",
)
HARMONIC_MOUNT_FORCE = TopicKind(
    "harmonic_mount_force",
    "/harmonic/mount/{}/force_amplitude",
    "mount",
    _FORCE,
    ("N",) * 3,
    "peak amplitude of the mount force per line and direction, gearbox coordinates",
    _FLEX,
    "lines+upper",
)

#: Topic kinds of a time-domain run (operating point or run-up), in the order of ``docs/recording.md``.
RUN_TOPICS: tuple[TopicKind, ...] = (
    SHAFT_SPEED,
    MESH_DTE,
    MESH_FACE_LOAD,
    MESH_SLICE_LOAD,
    BEARING_FORCE,
    MOUNT_FORCE,
    HOUSING_MODAL_COORDINATES,
    HOUSING_MODAL_VELOCITIES,
    HOUSING_FRAME_VELOCITY,
    HOUSING_POINT_VELOCITY,
    ROTOR_SPEED,
    DRIVE_TORQUE,
)
#: Topic kinds of a harmonic sweep (log time = input speed in rpm read as seconds).
HARMONIC_TOPICS: tuple[TopicKind, ...] = (
    HARMONIC_FREQUENCY,
    HARMONIC_ERP,
    HARMONIC_ERP_LEVEL,
    HARMONIC_MESH_FORCE,
    HARMONIC_BEARING_FORCE,
    HARMONIC_MOUNT_FORCE,
)
#: Every topic kind by key.
KINDS: dict[str, TopicKind] = {k.key: k for k in RUN_TOPICS + HARMONIC_TOPICS}


def shaft_speed(shaft: str) -> str:
    """``/shaft/<shaft>/speed``: spin angle [rad] and speed [rad/s] of a shaft."""
    return SHAFT_SPEED.topic(shaft)


def rotor_speed(rotor: str) -> str:
    """``/rotor/<rotor>/speed``: spin angle [rad] and speed [rad/s] of a motor rotor or load machine."""
    return ROTOR_SPEED.topic(rotor)


def mesh_dte(pair: str) -> str:
    """``/mesh/<pair>/dte``: DTE [m], mesh force [N] and mesh-cycle position [-] of a gear pair."""
    return MESH_DTE.topic(pair)


def mesh_face_load(pair: str) -> str:
    """``/mesh/<pair>/face_load``: misalignment, tilting moment, load centre and K_Hbeta of a sliced mesh."""
    return MESH_FACE_LOAD.topic(pair)


def mesh_slice_load(pair: str) -> str:
    """``/mesh/<pair>/slice_load``: line load of each slice of a sliced mesh [N/m]."""
    return MESH_SLICE_LOAD.topic(pair)


def bearing_force(bearing: str) -> str:
    """``/bearing/<bearing>/force``: force [N] and moment [N m] of the shaft on the outer ring."""
    return BEARING_FORCE.topic(bearing)


def mount_force(mount: str) -> str:
    """``/mount/<mount>/force``: force [N] of the housing on the ground at a mount."""
    return MOUNT_FORCE.topic(mount)


def housing_point_velocity(point: str) -> str:
    """``/housing/point/<point>/velocity``: velocity [m/s] of a named housing point."""
    return HOUSING_POINT_VELOCITY.topic(point)


def harmonic_mesh_force(pair: str) -> str:
    """``/harmonic/mesh/<pair>/force_amplitude`` of a harmonic sweep."""
    return HARMONIC_MESH_FORCE.topic(pair)


def harmonic_bearing_force(bearing: str) -> str:
    """``/harmonic/bearing/<bearing>/force_amplitude`` of a harmonic sweep."""
    return HARMONIC_BEARING_FORCE.topic(bearing)


def harmonic_mount_force(mount: str) -> str:
    """``/harmonic/mount/<mount>/force_amplitude`` of a harmonic sweep."""
    return HARMONIC_MOUNT_FORCE.topic(mount)


def preview(topic: str) -> str:
    """The decimated preview copy of a block topic.

    >>> preview("/drive/torque")
    '/preview/drive/torque'
    """
    return PREVIEW_PREFIX + topic


def is_preview(topic: str) -> bool:
    """True for a preview copy (``/preview/...``)."""
    return topic.startswith(PREVIEW_PREFIX + "/")


def parse(topic: str) -> tuple[TopicKind, str | None] | None:
    """Kind and item name of a topic (``None`` as item for a single topic); ``None`` for a preview
    copy or a topic outside the vocabulary.

    >>> kind, item = parse("/mesh/stage1/dte")
    >>> kind is MESH_DTE, item
    (True, 'stage1')
    >>> parse("/drive/torque")[1] is None, parse("/my/own/topic")
    (True, None)
    """
    if is_preview(topic):
        return None
    for kind in KINDS.values():
        item = kind.item_of(topic)
        if item is not None:
            return kind, (item if kind.item else None)
    return None


def items(topics: Sequence[str], kind: TopicKind) -> list[str]:
    """Sorted item names of the topics of one kind among ``topics``.

    >>> items(["/bearing/B2/force", "/mesh/m/dte", "/bearing/B1/force"], BEARING_FORCE)
    ['B1', 'B2']
    """
    if not kind.item:
        raise ValueError(f"topic kind {kind.key} is a single topic; it has no item names")
    return sorted(i for i in (kind.item_of(t) for t in topics) if i is not None)
