"""One recorded run, read on demand (layout: ``docs/recording.md``).

:class:`Run` is the one reader of a recording for every package above ``record/``: its metadata
(status, operating point, the ``gearbox`` kinematics, solver statistics), its topics listed by kind
from the file's index, the signal groups with their units read only when asked for (several in one
pass with :meth:`Run.read`), the input-shaft angle and speed, and its attachments (the housing
surface). It knows nothing of physics: what a channel means is in :mod:`.topics`.

Examples
--------
>>> import os, tempfile
>>> import numpy as np
>>> from mbs_gearbox.record import Recorder, topics as T
>>> path = os.path.join(tempfile.mkdtemp(), "run.mcap")
>>> with Recorder().open(path, {"status": "completed", "operating_point": '{"kind": "runup"}'}) as rec:
...     k = T.BEARING_FORCE
...     rec.add_group(k.topic("B1"), list(k.channel_names()), list(k.channel_units()))
...     rec.append(k.topic("B1"), np.arange(4) * 1e-3, np.ones((4, 6)))
>>> run = Run(path)
>>> run.is_runup, run.items(T.BEARING_FORCE), run.group("/bearing/B1/force").units[:4]
(True, ['B1'], ('N', 'N', 'N', 'N m'))
"""

from __future__ import annotations

import json
import os
from functools import cached_property
from pathlib import Path
from typing import Sequence

import numpy as np

from . import topics as T
from .kinematics import Kinematics
from .modes import RecordedModes
from .reader import RecordedGroup, TopicInfo, is_finished, read_attachments, read_mcap, read_metadata, read_topics
from .surface import Surface

_KINDS = ("runup", "operating_point")


def _parse(value: str) -> object:
    try:
        return json.loads(value)
    except (json.JSONDecodeError, TypeError):
        return value


class Run:
    """A recorded run.

    Parameters
    ----------
    path : path-like
        MCAP file written by :class:`mbs_gearbox.record.Recorder`; a file whose writer was killed is
        read up to its last complete record.
    label : str, optional
        Name used in legends (default: file stem).
    start : float, optional
        Ignore samples before this time [s] (to skip a start-up transient; default: keep all).

    Attributes
    ----------
    path : Path
    label : str
    start : float
        First time analysed [s].

    Nothing is read until asked for: metadata, the topic index, signal groups and attachments are
    each read on first use and kept.
    """

    def __init__(self, path: str | os.PathLike, label: str | None = None, start: float | None = None) -> None:
        self.path = Path(path)
        if not self.path.is_file():
            raise ValueError(f"mcap_path {str(path)!r} is not a file")
        self.label = label or self.path.stem
        self.start = float(start or 0.0)
        self._from = start
        self._groups: dict[str, RecordedGroup] = {}
        self._read: set[str] = set()

    def __repr__(self) -> str:
        return f"Run({str(self.path)!r}, label={self.label!r}, start={self.start})"

    # -- metadata -----------------------------------------------------------------------
    @cached_property
    def records(self) -> dict[str, dict[str, str]]:
        """Metadata records as stored (MCAP metadata values are strings); :attr:`metadata` parses them."""
        return read_metadata(self.path)

    @cached_property
    def metadata(self) -> dict[str, dict[str, object]]:
        """Metadata records by name; values that are JSON are parsed."""
        return {name: {k: _parse(v) for k, v in rec.items()} for name, rec in self.records.items()}

    @property
    def status(self) -> str | None:
        """``run.status`` (``"completed"``, ``"failed: <message>"``, ``"interrupted at t = ..."``, ``"recovered
        (...)"``, ``"running"`` in a killed run's file), ``None`` if not recorded."""
        return self.records.get(T.RUN_RECORD, {}).get("status")

    @property
    def is_complete(self) -> bool:
        """The writer closed the file and the run did not fail (a missing status counts as completed)."""
        return is_finished(self.path) and (self.status or "completed").startswith("completed")

    @property
    def model_hash(self) -> str | None:
        """Content hash of the model that made the run."""
        return self.records.get(T.RUN_RECORD, {}).get("model_hash")

    @property
    def operating_point(self) -> dict[str, object]:
        """``run.operating_point`` (parsed JSON), empty if absent."""
        op = self.metadata.get(T.RUN_RECORD, {}).get("operating_point", {})
        return op if isinstance(op, dict) else {}

    @property
    def kind(self) -> str:
        """``"runup"`` or ``"operating_point"`` (from ``run.operating_point.kind``; a missing kind
        counts as an operating point)."""
        kind = self.operating_point.get("kind", "operating_point")
        if kind not in _KINDS:
            raise ValueError(f"run.operating_point.kind must be 'runup' or 'operating_point', got {kind!r}")
        return kind

    @property
    def is_runup(self) -> bool:
        return self.kind == "runup"

    @property
    def solver(self) -> dict[str, object]:
        """Solver statistics of record ``run`` (keys ``solver.<name>`` without the prefix, parsed)."""
        run = self.metadata.get(T.RUN_RECORD, {})
        return {k[len("solver.") :]: v for k, v in run.items() if k.startswith("solver.")}

    @cached_property
    def kinematics(self) -> Kinematics | None:
        """The ``gearbox`` record, ``None`` if the run has none."""
        gb = self.metadata.get(T.GEARBOX_RECORD, {})
        kin = gb.get(T.GEARBOX_KEY)
        if not isinstance(kin, dict):
            return None
        nf = gb.get("natural_frequencies_hz", kin.get("natural_frequencies_hz", ()))
        return Kinematics.from_dict(kin, nf if isinstance(nf, list) else ())

    @cached_property
    def modes(self) -> RecordedModes | None:
        """The coupled modes the result recorded (record ``modes``), ``None`` if it has none."""
        rec = self.metadata.get(T.MODES_RECORD)
        return None if rec is None else RecordedModes.from_record(rec)

    @cached_property
    def mesh_ste(self) -> dict[str, dict[str, np.ndarray | float]]:
        """Per gear pair the static transmission error and mesh stiffness over one mesh cycle at its static
        force (record ``mesh_ste``: ``position``, ``ste_m``, ``stiffness_N_per_m`` arrays, ``static_force_N``);
        empty if the run has none."""
        raw = self.metadata.get(T.MESH_STE_RECORD, {}).get(T.MESH_STE_KEY)
        if not isinstance(raw, dict):
            return {}
        return {
            pair: {k: (np.asarray(v, float) if isinstance(v, list) else float(v)) for k, v in d.items()}
            for pair, d in raw.items()
        }

    def require_kinematics(self) -> Kinematics:
        """:attr:`kinematics`, with a clear error when the run has no ``gearbox`` record."""
        if self.kinematics is None:
            raise ValueError(
                f"{self.path.name}: no '{T.GEARBOX_RECORD}' metadata record; order analysis needs the input shaft "
                "name (docs/recording.md)"
            )
        return self.kinematics

    # -- topics -------------------------------------------------------------------------
    @cached_property
    def _index(self) -> dict[str, TopicInfo]:
        return read_topics(self.path)

    @property
    def topics(self) -> list[str]:
        """Signal topics with samples (preview copies left out), sorted; from the index, nothing read."""
        return sorted(t for t, i in self._index.items() if i.messages and not T.is_preview(t))

    def topic_info(self, topic: str) -> TopicInfo:
        """Channels and units of a topic as declared, without reading samples."""
        self._require(topic)
        return self._index[topic]

    def topics_of(self, kind: T.TopicKind) -> list[str]:
        """Recorded topics of one kind, sorted."""
        return [t for t in self.topics if kind.item_of(t) is not None]

    def items(self, kind: T.TopicKind) -> list[str]:
        """Item names (bearings, pairs, points, ...) recorded for one kind, sorted."""
        return T.items(self.topics, kind)

    def has(self, topic: str) -> bool:
        """True if the run recorded samples on ``topic``."""
        return topic in self._index and bool(self._index[topic].messages) and not T.is_preview(topic)

    def _require(self, topic: str) -> None:
        if not self.has(topic):
            raise ValueError(f"topic {topic!r} not in {self.path.name}; recorded topics: {self.topics}")

    def read(self, topics: Sequence[str] | None = None) -> dict[str, RecordedGroup]:
        """Signal groups of ``topics`` (every signal topic when ``None``), cut to ``t >= start``; topics
        not read before are read together in one pass over the file. Topics without samples in range are
        left out."""
        wanted = self.topics if topics is None else list(topics)
        for t in wanted:
            self._require(t)
        todo = sorted(set(wanted) - self._read)
        if todo:
            self._groups.update(read_mcap(self.path, topics=todo, start=self._from))
            self._read.update(todo)
        return {t: self._groups[t] for t in wanted if t in self._groups}

    def group(self, topic: str) -> RecordedGroup:
        """One signal group, with a clear error when the run has no samples on it."""
        got = self.read([topic])
        if topic not in got:
            raise ValueError(f"topic {topic!r} of {self.path.name} has no samples at t >= {self.start} s")
        return got[topic]

    @property
    def duration(self) -> float:
        """Longest recorded span [s] (reads every signal topic)."""
        return max(float(g.time[-1] - g.time[0]) for g in self.read().values())

    # -- the input shaft ----------------------------------------------------------------
    @property
    def input_topic(self) -> str:
        """Topic of the input shaft (the tacho)."""
        return T.shaft_speed(self.require_kinematics().input_shaft)

    def input_angle(self, t: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Input-shaft angle [rad] (the tacho), at its own times or interpolated to ``t``."""
        g = self.group(self.input_topic)
        ang = g.channel("angle")
        if t is None or (t.shape == g.time.shape and np.array_equal(t, g.time)):
            return g.time, ang
        return t, np.interp(t, g.time, ang)

    def input_speed(self) -> float:
        """Mean input speed over the analysed record [rad/s] (angle travelled / time)."""
        t, ang = self.input_angle()
        return float((ang[-1] - ang[0]) / (t[-1] - t[0]))

    # -- attachments --------------------------------------------------------------------
    @cached_property
    def _attachments(self) -> dict[str, bytes]:
        return read_attachments(self.path)

    @property
    def attachment_names(self) -> tuple[str, ...]:
        return tuple(self._attachments)

    def attachment(self, name: str) -> bytes:
        """Payload of one attachment."""
        if name not in self._attachments:
            raise ValueError(f"{self.path.name} has no attachment {name!r}; attachments: {list(self._attachments)}")
        return self._attachments[name]

    @cached_property
    def surface(self) -> Surface | None:
        """The radiating housing surface (flexible housing only), else ``None``."""
        if T.HOUSING_SURFACE_ATTACHMENT not in self._attachments:
            return None
        return Surface.from_npz(self._attachments[T.HOUSING_SURFACE_ATTACHMENT])

    def surface_velocity_inputs(self) -> tuple[np.ndarray, np.ndarray] | None:
        """Times and ``[frame_velocity, qd]`` (n, 6 + m) for the face normal velocities, ``None``
        without a surface. A missing frame-velocity topic counts as zero."""
        qd_topic, fv_topic = T.HOUSING_MODAL_VELOCITIES.topic(), T.HOUSING_FRAME_VELOCITY.topic()
        if self.surface is None or not self.has(qd_topic):
            return None
        groups = self.read([qd_topic] + ([fv_topic] if self.has(fv_topic) else []))
        qd = groups[qd_topic]
        m = self.surface.face_modes.shape[1]
        if qd.values.shape[1] != m:
            raise ValueError(
                f"{T.HOUSING_SURFACE_ATTACHMENT} has {m} modes but {qd_topic} {qd.values.shape[1]} channels"
            )
        fv = groups.get(fv_topic)
        if fv is None:
            frame = np.zeros((qd.time.size, 6))
        elif fv.time.shape == qd.time.shape and np.allclose(fv.time, qd.time):
            frame = fv.values
        else:
            frame = np.column_stack([np.interp(qd.time, fv.time, fv.values[:, j]) for j in range(6)])
        return qd.time, np.hstack([frame, qd.values])
