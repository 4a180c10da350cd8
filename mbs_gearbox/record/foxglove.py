"""A Foxglove scene of a recorded run: the housing surface as a ``foxglove.SceneUpdate`` and the signals to plot
beside it, in one MCAP file that Foxglove opens with the layout ``docs/foxglove-layout.json``.

:func:`write_scene` reads a run (:class:`Run`) and writes, with the published Foxglove schemas
(``foxglove-schemas-protobuf``, protobuf encoding, decoded by any standard MCAP reader):

* ``/housing/scene`` (``foxglove.SceneUpdate``, frame ``gearbox``): the radiating surface of the housing as
  one indexed triangle list (the recording's ``housing_surface.npz`` nodes and faces), deformed by its modal
  coordinates and coloured by the surface normal velocity, one message per frame. The deformation is the
  elastic vibration: the modal coordinates about their mean over the frames (the static deflection under
  load and the floating frame's rigid motion are left out), magnified by the scale in the entity's metadata
  ``scale`` (the largest node displacement of the frames then is ``SCENE_SIZE_SHARE`` of the housing's
  size). A node moves along the mean of its faces' normals times their normal displacement
  ``face_modes @ q``, and takes the mean normal velocity of its faces ``face_rigid @ v_frame + face_modes @
  qd`` as its colour: ``SCENE_COLOURMAP`` over ``SCENE_RANGE_DB`` dB below the largest level re 1e-9 m/s.
* ``/bearing/<bearing>/force``, ``/housing/point/<point>/velocity``, ``/shaft/<input>/speed``: the run's signals
  low-pass filtered (zero phase) at the highest frequency of interest and decimated to 2.5 times it, one message
  per sample with a field per channel (plus ``rpm`` on the speed), for Foxglove's plot panel.

Frames: ``frame_rate`` (default ``FRAMES_PER_MESH_PERIOD`` per period of the fastest first mesh harmonic, so
that the whine's vibration is resolved) from the start of the analysed record, at most ``max_frames`` (the
first ``max_frames / frame_rate`` seconds; Foxglove plays them back slowed down).

Examples
--------
>>> import os, tempfile
>>> from mbs_gearbox.report.example import ExampleRun, write_example_run
>>> d = tempfile.mkdtemp()
>>> run = write_example_run(os.path.join(d, "op.mcap"), ExampleRun(duration=0.05, surface="box", surface_n=3))
>>> out = write_scene(run, os.path.join(d, "scene.mcap"), max_frames=20)
>>> out.name
'scene.mcap'
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from foxglove_schemas_protobuf.KeyValuePair_pb2 import KeyValuePair
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.TriangleListPrimitive_pb2 import TriangleListPrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf.timestamp_pb2 import Timestamp
from mcap_protobuf.writer import Writer
from scipy import signal

from . import topics as T
from .run import Run
from .schema import field_name, preview_message
from .surface import Surface

#: Topic of the housing scene.
SCENE_TOPIC = "/housing/scene"
#: Coordinate frame of the scene (the recording's gearbox coordinates).
SCENE_FRAME = "gearbox"
#: Largest displayed node displacement as a share of the housing size.
SCENE_SIZE_SHARE = 0.05
SCENE_COLOURMAP = "viridis"
SCENE_RANGE_DB = 40.0
FRAMES_PER_MESH_PERIOD = 8
_V_REF = 1e-9
_POINTS_FIELD = TriangleListPrimitive.DESCRIPTOR.fields_by_name["points"].number
_COLORS_FIELD = TriangleListPrimitive.DESCRIPTOR.fields_by_name["colors"].number
_TWO_PI = 2.0 * np.pi


def node_average(surface: Surface) -> np.ndarray:
    """(n_nodes, n_faces) matrix of the mean over each node's faces (zero rows for nodes on no face)."""
    n_nodes, faces = surface.nodes.shape[0], surface.faces
    count = np.bincount(faces.ravel(), minlength=n_nodes).astype(float)
    A = np.zeros((n_nodes, faces.shape[0]))
    for k in range(faces.shape[1]):
        A[faces[:, k], np.arange(faces.shape[0])] += 1.0
    return A / np.maximum(count, 1.0)[:, None]


def node_displacements(surface: Surface, q: np.ndarray, average: np.ndarray | None = None) -> np.ndarray:
    """Node displacements (n_frames, n_nodes, 3) [m] of modal coordinates ``q`` (n_frames, m): each node moves
    along its faces' normals by their mean normal displacement ``face_modes @ q``."""
    A = node_average(surface) if average is None else average
    un = np.atleast_2d(q) @ surface.face_modes.T  # (frames, faces)
    return np.stack([(un * surface.normals[:, d]) @ A.T for d in range(3)], axis=-1)


def _colours(levels: np.ndarray, top: float) -> np.ndarray:
    from matplotlib import colormaps

    x = np.clip((levels - (top - SCENE_RANGE_DB)) / SCENE_RANGE_DB, 0.0, 1.0)
    return colormaps[SCENE_COLOURMAP](x)


def _timestamp(t: float) -> Timestamp:
    ts = Timestamp()
    ts.FromNanoseconds(int(round(t * 1e9)))
    return ts


def _repeated_doubles(field: int, values: np.ndarray) -> bytes:
    """Wire bytes of a repeated message field whose elements hold doubles in fields 1..k (``Point3``: x, y, z;
    ``Color``: r, g, b, a), written with numpy instead of one Python object per element."""
    n, k = values.shape
    rec = np.zeros((n, 2 + 9 * k), np.uint8)
    rec[:, 0] = (field << 3) | 2  # length-delimited element
    rec[:, 1] = 9 * k
    doubles = np.ascontiguousarray(values, dtype="<f8").view(np.uint8).reshape(n, k, 8)
    for j in range(k):
        rec[:, 2 + 9 * j] = ((j + 1) << 3) | 1  # fixed64
        rec[:, 3 + 9 * j : 11 + 9 * j] = doubles[:, j]
    return rec.tobytes()


def scene_update(
    t: float, points: np.ndarray, colours: np.ndarray, faces: np.ndarray, scale: float, entity_id: str = "housing"
) -> SceneUpdate:
    """One ``foxglove.SceneUpdate``: an indexed triangle list of ``points`` (n, 3) with RGBA ``colours`` (n, 4).

    >>> m = scene_update(0.5, np.eye(3), np.ones((3, 4)), np.array([[0, 1, 2]]), 1.0)
    >>> tri = m.entities[0].triangles[0]
    >>> [(p.x, p.y, p.z) for p in tri.points][1], list(tri.indices), m.entities[0].frame_id
    ((0.0, 1.0, 0.0), [0, 1, 2], 'gearbox')
    """
    head = TriangleListPrimitive(
        pose=Pose(position=Vector3(x=0.0, y=0.0, z=0.0), orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)),
        indices=np.asarray(faces).ravel().tolist(),
    ).SerializeToString()
    ent = SceneEntity(
        timestamp=_timestamp(t),
        frame_id=SCENE_FRAME,
        id=entity_id,
        frame_locked=True,
        metadata=[KeyValuePair(key="scale", value=f"{scale:.6g}")],
    )
    # repeated fields concatenate on the wire: the points (field 2) and colours (field 4) are appended as bytes
    ent.triangles.add().MergeFromString(
        head + _repeated_doubles(_POINTS_FIELD, points) + _repeated_doubles(_COLORS_FIELD, colours)
    )
    return SceneUpdate(entities=[ent])


def _fastest_mesh_hz(run: Run) -> float:
    kin = run.kinematics
    if kin is None or not kin.meshes:
        return 0.0
    g = run.group(run.input_topic)
    return max(m.order for m in kin.meshes.values()) * float(np.max(np.abs(g.channel("speed")))) / _TWO_PI


def _plot_topics(run: Run, writer: Writer, f_show: float) -> None:
    """The signals to plot, filtered at ``f_show`` and decimated to 2.5 ``f_show``, one message per sample."""
    topics = [run.input_topic] + run.topics_of(T.BEARING_FORCE) + run.topics_of(T.HOUSING_POINT_VELOCITY)
    for topic in topics:
        g = run.group(topic)
        fs = g.sample_rate
        values, channels = g.values, list(g.channels)
        if topic == run.input_topic:
            values = np.column_stack([values, g.channel("speed") * 60.0 / _TWO_PI])
            channels = channels + ["rpm"]
        step = max(1, int(fs // (2.5 * f_show))) if f_show > 0 else 1
        if step > 1 and values.shape[0] > 30:
            sos = signal.butter(6, min(f_show, 0.4 * fs / step), fs=fs, output="sos")
            values = signal.sosfiltfilt(sos, values, axis=0)
        cls, _, _ = preview_message(topic, channels)
        fields = [field_name(c) for c in channels]
        for t, row in zip(g.time[::step].tolist(), values[::step].tolist()):
            ns = int(round(t * 1e9))
            writer.write_message(topic, cls(t=t, **dict(zip(fields, row))), log_time=ns, publish_time=ns)


def write_scene(
    run: Run | str | os.PathLike,
    path: str | os.PathLike,
    frame_rate: float | None = None,
    max_frames: int = 400,
    f_show: float | None = None,
) -> Path:
    """Write the Foxglove scene of a run (module docstring) to ``path`` and return it.

    Parameters
    ----------
    run : Run or path
        A recording with a flexible housing (modal coordinates and the surface attachment).
    path : path-like
        The MCAP file to write.
    frame_rate : float, optional
        Scene frames per second of run time [Hz]; default ``FRAMES_PER_MESH_PERIOD`` x the fastest first mesh
        harmonic, at most the recording's sample rate.
    max_frames : int
        Most frames written (>= 1).
    f_show : float, optional
        Highest frequency of interest of the plotted signals [Hz]; default 3.5 x the fastest first mesh harmonic,
        at most the solver's resolved maximum.
    """
    run = run if isinstance(run, Run) else Run(run)
    if max_frames < 1:
        raise ValueError(f"max_frames must be >= 1, got {max_frames}")
    surface = run.surface
    qt = T.HOUSING_MODAL_COORDINATES.topic()
    if surface is None or not run.has(qt):
        raise ValueError(f"{run.path.name}: no flexible housing recorded (surface attachment and {qt}); no scene")
    f_mesh = _fastest_mesh_hz(run)
    q = run.group(qt)
    fs = q.sample_rate
    rate = frame_rate or (FRAMES_PER_MESH_PERIOD * f_mesh if f_mesh > 0 else fs / 10)
    step = max(1, int(round(fs / min(rate, fs))))
    idx = np.arange(0, q.time.size, step)[:max_frames]
    t = q.time[idx]
    inputs = run.surface_velocity_inputs()
    _, z = inputs
    z = z[np.clip(np.searchsorted(inputs[0], t), 0, inputs[0].size - 1)]
    A = node_average(surface)
    qv = q.values[idx]
    disp = node_displacements(surface, qv - qv.mean(axis=0), A)
    vn = np.abs(z @ surface.face_matrix.T) @ A.T  # (frames, nodes): mean |normal velocity| of the faces
    with np.errstate(divide="ignore"):
        lv = 20.0 * np.log10(np.maximum(vn, 1e-300) / _V_REF)
    top = float(lv.max())
    size = float(np.ptp(surface.nodes, axis=0).max())
    biggest = float(np.linalg.norm(disp, axis=2).max())
    scale = SCENE_SIZE_SHARE * size / biggest if biggest > 0 else 0.0
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if f_show is None:
        m = run.modes
        f_show = min(3.5 * f_mesh, m.fmax_hz if m is not None and m.fmax_hz > 0 else np.inf) if f_mesh > 0 else 0.0
    with open(path, "wb") as fh:
        writer = Writer(fh)
        for k, tk in enumerate(t.tolist()):
            msg = scene_update(tk, surface.nodes + scale * disp[k], _colours(lv[k], top), surface.faces, scale)
            ns = int(round(tk * 1e9))
            writer.write_message(SCENE_TOPIC, msg, log_time=ns, publish_time=ns)
        _plot_topics(run, writer, float(f_show))
        writer.finish()
    return path
