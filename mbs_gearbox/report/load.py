"""Everything a report needs from one recorded run (layout: ``docs/recording.md``).

:meth:`RunData.from_mcap` reads the signal groups, the metadata records (values that are
JSON are parsed), the gearbox kinematics of record ``gearbox`` and, for a flexible housing,
the attachment ``housing_surface.npz``.
"""

from __future__ import annotations

import io
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..record import RecordedGroup, read_attachments, read_mcap, read_metadata

#: Preview topics are decimated copies for viewing; analysis uses the dense topics.
_PREVIEW = "/preview/"


@dataclass(frozen=True)
class MeshInfo:
    """One gear pair: shafts, tooth numbers and mesh order (per input revolution)."""

    name: str
    driving_shaft: str
    driven_shaft: str
    z_driving: int
    z_driven: int
    order: float


@dataclass(frozen=True)
class BearingInfo:
    """One bearing: its shaft and defect orders per revolution of that shaft."""

    name: str
    shaft: str
    orders: dict[str, float]


@dataclass(frozen=True)
class Kinematics:
    """Gearbox kinematics of metadata record ``gearbox`` (key ``json``).

    Attributes
    ----------
    input_shaft : str
    shaft_ratios : dict of str to float
        Shaft speed / input speed.
    meshes : dict of str to MeshInfo
    bearings : dict of str to BearingInfo
    natural_frequencies_hz : tuple of float
        From key ``natural_frequencies_hz`` of record ``gearbox`` (empty if absent).
    """

    input_shaft: str
    shaft_ratios: dict[str, float]
    meshes: dict[str, MeshInfo]
    bearings: dict[str, BearingInfo]
    natural_frequencies_hz: tuple[float, ...] = ()

    @classmethod
    def from_dict(cls, d: dict, natural_frequencies_hz=()) -> "Kinematics":
        """Build from the parsed ``gearbox`` JSON."""
        try:
            meshes = {
                p: MeshInfo(
                    p, m["driving_shaft"], m["driven_shaft"], int(m["z_driving"]), int(m["z_driven"]), float(m["order"])
                )
                for p, m in d.get("meshes", {}).items()
            }
            bearings = {
                b: BearingInfo(b, v["shaft"], {k: float(o) for k, o in v.get("orders", {}).items()})
                for b, v in d.get("bearings", {}).items()
            }
            ratios = {s: float(v["ratio"]) for s, v in d.get("shafts", {}).items()}
            return cls(str(d["input_shaft"]), ratios, meshes, bearings, tuple(float(f) for f in natural_frequencies_hz))
        except (KeyError, TypeError) as exc:
            raise ValueError(
                f"gearbox metadata lacks or mistypes {exc}; expected the layout of docs/recording.md"
            ) from exc

    def bearing_orders(self) -> dict[str, float]:
        """Bearing defect orders converted to orders of the input shaft, e.g. ``"B1 BPFO"``."""
        out = {}
        for b in self.bearings.values():
            ratio = self.shaft_ratios.get(b.shaft, 1.0)
            for k, o in b.orders.items():
                if o > 0:
                    out[f"{b.name} {k}"] = o * ratio
        return out


@dataclass(frozen=True)
class Surface:
    """Radiating housing surface of attachment ``housing_surface.npz``.

    ``face_rigid`` (n_f, 6) and ``face_modes`` (n_f, m) map the frame velocity
    ``[vx, vy, vz, wx, wy, wz]`` and the modal velocities to the face normal velocities.
    """

    nodes: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    areas: np.ndarray
    face_modes: np.ndarray
    face_rigid: np.ndarray
    point_names: tuple[str, ...] = ()

    @classmethod
    def from_npz(cls, data: bytes) -> "Surface":
        """Parse the attachment bytes."""
        z = np.load(io.BytesIO(data), allow_pickle=False)
        n_f = z["faces"].shape[0]
        rigid = z["face_rigid"] if "face_rigid" in z.files else np.zeros((n_f, 6))
        names = tuple(str(s) for s in z["point_names"]) if "point_names" in z.files else ()
        return cls(z["nodes"], z["faces"].astype(np.intp), z["normals"], z["areas"], z["face_modes"], rigid, names)

    @property
    def face_matrix(self) -> np.ndarray:
        """``[face_rigid, face_modes]`` (n_f, 6 + m): normal velocity per unit
        ``[frame_velocity, qd]``."""
        return np.hstack([self.face_rigid, self.face_modes])

    @property
    def total_area(self) -> float:
        """Radiating area [m^2]."""
        return float(self.areas.sum())


def _parse(value: str) -> object:
    try:
        return json.loads(value)
    except (json.JSONDecodeError, TypeError):
        return value


@dataclass(frozen=True)
class RunData:
    """One recorded run, ready for analysis.

    Attributes
    ----------
    path : Path
    label : str
        Name used in legends (default: file stem).
    groups : dict of str to RecordedGroup
        Dense topics only (no ``/preview`` copies), cut to ``t >= start``.
    metadata : dict of str to dict
        Metadata records; values that are JSON are parsed.
    kinematics : Kinematics or None
    surface : Surface or None
    start : float
        First time analysed [s] (to skip a start-up transient).
    """

    path: Path
    label: str
    groups: dict[str, RecordedGroup]
    metadata: dict[str, dict[str, object]]
    kinematics: Kinematics | None
    surface: Surface | None
    start: float = 0.0
    attachments: tuple[str, ...] = field(default=())

    @classmethod
    def from_mcap(cls, path: str | os.PathLike, label: str | None = None, start: float | None = None) -> "RunData":
        """Read a run.

        Parameters
        ----------
        path : path-like
            MCAP file written by :class:`mbs_gearbox.record.Recorder`.
        label : str, optional
            Legend label (default: file stem).
        start : float, optional
            Ignore samples before this time [s] (default: keep all).
        """
        path = Path(path)
        if not path.is_file():
            raise ValueError(f"mcap_path {str(path)!r} is not a file")
        groups = {k: g for k, g in read_mcap(path, start=start).items() if not k.startswith(_PREVIEW)}
        meta = {name: {k: _parse(v) for k, v in rec.items()} for name, rec in read_metadata(path).items()}
        gb = meta.get("gearbox", {})
        kin_json = gb.get("json")
        kin = None
        if isinstance(kin_json, dict):
            nf = gb.get("natural_frequencies_hz", kin_json.get("natural_frequencies_hz", ()))
            kin = Kinematics.from_dict(kin_json, nf if isinstance(nf, list) else ())
        att = read_attachments(path)
        surface = Surface.from_npz(att["housing_surface.npz"]) if "housing_surface.npz" in att else None
        return cls(path, label or path.stem, groups, meta, kin, surface, float(start or 0.0), tuple(att))

    # -- operating point --------------------------------------------------------------
    @property
    def operating_point(self) -> dict[str, object]:
        """``run.operating_point`` (parsed JSON), empty if absent."""
        op = self.metadata.get("run", {}).get("operating_point", {})
        return op if isinstance(op, dict) else {}

    @property
    def kind(self) -> str:
        """``"runup"`` or ``"operating_point"`` (from ``run.operating_point.kind``;
        a missing kind counts as an operating point)."""
        kind = self.operating_point.get("kind", "operating_point")
        if kind not in ("runup", "operating_point"):
            raise ValueError(f"run.operating_point.kind must be 'runup' or 'operating_point', got {kind!r}")
        return kind

    @property
    def is_runup(self) -> bool:
        return self.kind == "runup"

    # -- signals ----------------------------------------------------------------------
    def names(self, prefix: str, suffix: str) -> list[str]:
        """Names ``<n>`` of topics ``<prefix><n><suffix>``, sorted."""
        return sorted(k[len(prefix) : -len(suffix)] for k in self.groups if k.startswith(prefix) and k.endswith(suffix))

    @property
    def bearing_names(self) -> list[str]:
        return self.names("/bearing/", "/force")

    @property
    def mesh_names(self) -> list[str]:
        return self.names("/mesh/", "/dte")

    @property
    def point_names(self) -> list[str]:
        return self.names("/housing/point/", "/velocity")

    def group(self, topic: str) -> RecordedGroup:
        """Group of a topic, with a clear error when absent."""
        if topic not in self.groups:
            raise ValueError(f"topic {topic!r} not in {self.path.name}; recorded topics: {sorted(self.groups)}")
        return self.groups[topic]

    @staticmethod
    def sample_rate(group: RecordedGroup) -> float:
        """Mean sampling rate of a group [Hz]."""
        t = group.time
        if t.size < 2 or t[-1] <= t[0]:
            raise ValueError(f"topic {group.topic!r} needs >= 2 increasing samples")
        return (t.size - 1) / (t[-1] - t[0])

    def input_angle(self, t: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Input-shaft angle [rad] (the tacho), at its own times or interpolated to ``t``."""
        if self.kinematics is None:
            raise ValueError(f"{self.path.name} has no 'gearbox' metadata; order analysis needs the input shaft name")
        g = self.group(f"/shaft/{self.kinematics.input_shaft}/speed")
        ang = g.channel("angle")
        if t is None or (t.shape == g.time.shape and np.array_equal(t, g.time)):
            return g.time, ang
        return t, np.interp(t, g.time, ang)

    def input_speed(self) -> float:
        """Mean input speed over the analysed record [rad/s] (angle travelled / time)."""
        t, ang = self.input_angle()
        return float((ang[-1] - ang[0]) / (t[-1] - t[0]))

    @property
    def duration(self) -> float:
        """Longest recorded span [s]."""
        return max(float(g.time[-1] - g.time[0]) for g in self.groups.values())

    def surface_velocity_inputs(self) -> tuple[np.ndarray, np.ndarray] | None:
        """Times and ``[frame_velocity, qd]`` (n, 6 + m) for the face normal velocities,
        ``None`` without a surface. A missing frame-velocity topic counts as zero."""
        if self.surface is None or "/housing/modal_velocities" not in self.groups:
            return None
        qd = self.groups["/housing/modal_velocities"]
        m = self.surface.face_modes.shape[1]
        if qd.values.shape[1] != m:
            raise ValueError(
                f"housing_surface.npz has {m} modes but /housing/modal_velocities {qd.values.shape[1]} channels"
            )
        fv = self.groups.get("/housing/frame_velocity")
        if fv is None:
            frame = np.zeros((qd.time.size, 6))
        elif fv.time.shape == qd.time.shape and np.allclose(fv.time, qd.time):
            frame = fv.values
        else:
            frame = np.column_stack([np.interp(qd.time, fv.time, fv.values[:, j]) for j in range(6)])
        return qd.time, np.hstack([frame, qd.values])
