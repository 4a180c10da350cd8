"""Synthetic recordings with known content, written exactly as ``docs/recording.md`` says.

For demonstrations and tests of the report before (and independently of) the simulator:
bearing forces, mesh signals, housing modal and frame velocities and point velocities are
sums of cosines at mesh orders of a known input speed (constant, or a linear ramp), and
the housing surface is a flat plate or a box of triangles whose normals, areas and
rigid-body map are constructed here.

Examples
--------
>>> import tempfile, os
>>> spec = ExampleRun(duration=0.05, fs=10_000.0, n_modes=2)
>>> path = os.path.join(tempfile.mkdtemp(), "op.mcap")
>>> write_example_run(path, spec).name
'op.mcap'
"""

from __future__ import annotations

import io
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..record import RecordedModes, Recorder, run_metadata
from ..record import topics as T

_TWO_PI = 2.0 * np.pi

#: Two-stage kinematics: stage1 21:42 (order 21), stage2 18:54 on the intermediate shaft
#: (half input speed, order 9).
GEARBOX = {
    "input_shaft": "in",
    "shafts": {"in": {"ratio": 1.0}, "mid": {"ratio": 0.5}, "out": {"ratio": 1.0 / 6.0}},
    "meshes": {
        "stage1": {"driving_shaft": "in", "driven_shaft": "mid", "z_driving": 21, "z_driven": 42, "order": 21.0},
        "stage2": {"driving_shaft": "mid", "driven_shaft": "out", "z_driving": 18, "z_driven": 54, "order": 9.0},
    },
}


def plate_surface(nx: int, ny: int, lx: float = 0.4, ly: float = 0.3) -> tuple[np.ndarray, np.ndarray]:
    """Flat rectangular plate in z = 0, ``2 nx ny`` triangles counter-clockwise from +z."""
    x, y = np.meshgrid(np.linspace(0, lx, nx + 1), np.linspace(0, ly, ny + 1), indexing="ij")
    nodes = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    idx = np.arange(nodes.shape[0]).reshape(nx + 1, ny + 1)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    faces = np.vstack(
        [np.column_stack([a.ravel(), b.ravel(), c.ravel()]), np.column_stack([a.ravel(), c.ravel(), d.ravel()])]
    )
    return nodes, faces


def box_surface(n: int, size: tuple[float, float, float] = (0.4, 0.3, 0.25)) -> tuple[np.ndarray, np.ndarray]:
    """Closed box centred at the origin, each side ``n x n`` quads split into triangles
    (``12 n^2`` faces), node order giving outward right-hand-rule normals."""
    half = np.asarray(size, dtype=float) / 2.0
    u = np.linspace(-1.0, 1.0, n + 1)
    a, b = np.meshgrid(u, u, indexing="ij")
    nodes_all, faces_all, off = [], [], 0
    for axis in range(3):
        i, j = [k for k in range(3) if k != axis]
        for sign in (-1.0, 1.0):
            p = np.zeros((a.size, 3))
            p[:, axis] = sign * half[axis]
            p[:, i] = a.ravel() * half[i]
            p[:, j] = b.ravel() * half[j]
            idx = off + np.arange(a.size).reshape(n + 1, n + 1)
            q0, q1, q2, q3 = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
            faces_all += [
                np.column_stack([q0.ravel(), q1.ravel(), q2.ravel()]),
                np.column_stack([q0.ravel(), q2.ravel(), q3.ravel()]),
            ]
            nodes_all.append(p)
            off += a.size
    nodes, faces = np.vstack(nodes_all), np.vstack(faces_all)
    tri = nodes[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    inward = np.einsum("fd,fd->f", normal, tri.mean(axis=1)) < 0  # convex, centred box
    faces[inward] = faces[inward][:, [0, 2, 1]]
    return nodes, faces


def rigid_normal_map(centres: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """``face_rigid`` (n_f, 6): ``n . (v + w x r) = [n, r x n] . [v, w]`` at the centres."""
    return np.hstack([normals, np.cross(centres, normals)])


@dataclass(frozen=True)
class ExampleRun:
    """Content of a synthetic run (all amplitudes are peak amplitudes).

    Attributes
    ----------
    kind : {"operating_point", "runup"}
    speed_rpm : float
        Operating-point input speed.
    from_rpm, to_rpm : float
        Run-up input speed ramp (linear in time over ``duration``).
    duration : float
        [s]
    fs : float
        Sample rate [Hz].
    bearings : tuple of str
    force_mean : dict of str to float
        Mean of each force channel [N] (same for every bearing).
    force_amplitudes : dict of (str, str) to dict of float to float
        ``(bearing, channel) -> {order: amplitude [N]}``; bearings not listed get
        ``default_amplitudes`` on Fx, Fy, Fz.
    default_amplitudes : dict of float to float
    mesh_dte : dict of str to (mean [m], amplitude [m] at 1x mesh order)
    mesh_stiffness : float
        Mesh force = stiffness x dte [N/m].
    n_modes : int
    modal_amplitudes : dict of int to dict of float to float
        ``mode -> {order: amplitude of qd [1/s]}``.
    frame_amplitudes : dict of int to dict of float to float
        ``frame channel (0..5: vx..wz) -> {order: amplitude}``.
    surface : {"plate", "box", None}
        ``None``: rigid housing (no housing topics, no surface attachment).
    surface_n : int
        Plate ``n x n`` quads (2 n^2 triangles) or box sides ``n x n`` (12 n^2 triangles).
    face_mode_shapes : {"piston", "random"}
        "piston": mode 0 is a uniform unit normal displacement of all faces, the others
        vanish; "random": smooth random shapes (for size and speed tests).
    resonance_rpm, resonance_width_rpm : float or None
        Run-ups: every amplitude is multiplied by
        ``0.1 + exp(-((rpm - resonance_rpm) / width)^2)`` (maximum 1.1 at resonance_rpm).
    natural_frequencies_hz : tuple of float
    points : tuple of str
    modes : RecordedModes, optional
        Written as the ``modes`` metadata record (the coupled modes a simulated run records).
    """

    kind: str = "operating_point"
    speed_rpm: float = 2000.0
    from_rpm: float = 1500.0
    to_rpm: float = 3000.0
    duration: float = 0.2
    fs: float = 20_000.0
    bearings: tuple[str, ...] = ("B1", "B2")
    force_mean: dict = field(default_factory=lambda: {"Fx": 100.0, "Fy": -1500.0, "Fz": 20.0})
    force_amplitudes: dict = field(default_factory=dict)
    default_amplitudes: dict = field(default_factory=lambda: {21.0: 50.0, 42.0: 20.0, 63.0: 5.0, 9.0: 30.0})
    mesh_dte: dict = field(default_factory=lambda: {"stage1": (10e-6, 1e-6), "stage2": (15e-6, 2e-6)})
    mesh_stiffness: float = 3e8
    n_modes: int = 4
    modal_amplitudes: dict = field(default_factory=lambda: {0: {21.0: 2e-3, 42.0: 1e-3}})
    frame_amplitudes: dict = field(default_factory=dict)
    surface: str | None = "plate"
    surface_n: int = 10
    face_mode_shapes: str = "piston"
    resonance_rpm: float | None = None
    resonance_width_rpm: float = 200.0
    natural_frequencies_hz: tuple[float, ...] = ()
    points: tuple[str, ...] = ("P1",)
    modes: RecordedModes | None = None


def _angle_speed(spec: ExampleRun, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    if spec.kind == "runup":
        w0 = spec.from_rpm * _TWO_PI / 60.0
        alpha = (spec.to_rpm - spec.from_rpm) * _TWO_PI / 60.0 / spec.duration
        return w0 * t + 0.5 * alpha * t**2, w0 + alpha * t
    w = spec.speed_rpm * _TWO_PI / 60.0
    return w * t, np.full(t.shape, w)


def _tones(angle: np.ndarray, gain: np.ndarray, amplitudes: dict, phase: float = 0.0) -> np.ndarray:
    x = np.zeros(angle.shape)
    for i, (k, a) in enumerate(sorted(amplitudes.items())):
        x += a * np.cos(k * angle + phase + 0.7 * i)
    return gain * x


def _surface(spec: ExampleRun, rng: np.random.Generator) -> dict[str, np.ndarray]:
    if spec.surface == "plate":
        nodes, faces = plate_surface(spec.surface_n, spec.surface_n)
    elif spec.surface == "box":
        nodes, faces = box_surface(spec.surface_n)
    else:
        raise ValueError(f"surface must be 'plate', 'box' or None, got {spec.surface!r}")
    p = nodes[faces]
    area_vec = 0.5 * np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    areas = np.linalg.norm(area_vec, axis=1)
    normals = area_vec / areas[:, None]
    centres = p.mean(axis=1)
    m = spec.n_modes
    if spec.face_mode_shapes == "piston":
        face_modes = np.zeros((faces.shape[0], m))
        face_modes[:, 0] = 1.0
    else:
        k = rng.normal(size=(m, 3)) * 10.0
        face_modes = np.cos(centres @ k.T + rng.uniform(0, _TWO_PI, m))
    return {
        "nodes": nodes,
        "faces": faces,
        "normals": normals,
        "areas": areas,
        "face_modes": face_modes,
        "face_rigid": rigid_normal_map(centres, normals),
        "centres": centres,
    }


def write_example_run(path: str | os.PathLike, spec: ExampleRun = ExampleRun(), seed: int = 0) -> Path:
    """Write the synthetic run ``spec`` to ``path`` (MCAP) and return the path."""
    if spec.kind not in ("operating_point", "runup"):
        raise ValueError(f"kind must be 'operating_point' or 'runup', got {spec.kind!r}")
    rng = np.random.default_rng(seed)
    n = int(round(spec.duration * spec.fs))
    t = np.arange(n) / spec.fs
    angle, speed = _angle_speed(spec, t)
    rpm = speed * 60.0 / _TWO_PI
    gain = (
        np.ones(n)
        if spec.resonance_rpm is None
        else 0.1 + np.exp(-(((rpm - spec.resonance_rpm) / spec.resonance_width_rpm) ** 2))
    )
    if spec.kind == "runup":
        op = {"kind": "runup", "from_rpm": spec.from_rpm, "to_rpm": spec.to_rpm, "time": spec.duration, "torque": 100.0}
    else:
        op = {"kind": "operating_point", "speed_rpm": spec.speed_rpm, "torque": 100.0, "duration": spec.duration}
    md = run_metadata("synthetic", 1.0 / spec.fs, op, status="completed")
    gearbox = dict(GEARBOX)
    gearbox["bearings"] = {
        b: {"shaft": "in", "orders": {"BPFO": 3.1, "BPFI": 4.9, "BSF": 2.0, "FTF": 0.39}} for b in spec.bearings
    }
    att = {T.MODEL_ATTACHMENT: b"# synthetic run\n", T.SOLVER_SETTINGS_ATTACHMENT: b"{}"}
    surf = None
    if spec.surface is not None:
        surf = _surface(spec, rng)
        pts = surf["centres"][np.linspace(0, len(surf["areas"]) - 1, max(len(spec.points), 1)).astype(int)]
        point_modes = (
            np.repeat(surf["face_modes"][: len(pts), None, :], 3, axis=1) * np.array([0.2, 0.3, 1.0])[None, :, None]
        )
        point_rigid = np.zeros((len(pts), 3, 6))
        for i, r in enumerate(pts):
            point_rigid[i, :, :3] = np.eye(3)
            point_rigid[i, :, 3:] = -np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])  # w x r = -[r]x w
        buf = io.BytesIO()
        np.savez(
            buf,
            **{k: v for k, v in surf.items() if k != "centres"},
            point_names=np.array(spec.points),
            point_modes=point_modes,
            point_rigid=point_rigid,
        )
        att[T.HOUSING_SURFACE_ATTACHMENT] = buf.getvalue()
    with Recorder(block_size=5000).open(path, md, att) as rec:

        def group(kind: T.TopicKind, item: str | None, values: np.ndarray, count: int | None = None) -> None:
            topic = kind.topic(item)
            rec.add_group(topic, list(kind.channel_names(count)), list(kind.channel_units(count)), kind.meaning)
            rec.append(topic, t, values)

        gb = {T.GEARBOX_KEY: json.dumps(gearbox)}
        if spec.natural_frequencies_hz:
            gb["natural_frequencies_hz"] = json.dumps(list(spec.natural_frequencies_hz))
        rec.add_metadata(T.GEARBOX_RECORD, gb)
        if spec.modes is not None:
            rec.add_metadata(T.MODES_RECORD, spec.modes.to_record())
        for s, d in gearbox["shafts"].items():
            group(T.SHAFT_SPEED, s, np.column_stack([d["ratio"] * angle, d["ratio"] * speed]))
        for name, (mean, amp) in spec.mesh_dte.items():
            order = gearbox["meshes"][name]["order"]
            dte = mean + gain * amp * np.cos(order * angle)
            pos = np.mod(order * angle / _TWO_PI, 1.0)
            group(T.MESH_DTE, name, np.column_stack([dte, spec.mesh_stiffness * dte, pos]))
        chans = T.BEARING_FORCE.channel_names()
        for b in spec.bearings:
            cols = []
            for c in chans:
                amps = spec.force_amplitudes.get((b, c), spec.default_amplitudes if c in ("Fx", "Fy", "Fz") else {})
                mean = spec.force_mean.get(c, 0.0) if c.startswith("F") else 0.0
                cols.append(mean + _tones(angle, gain, amps, phase=0.3 * chans.index(c)))
            group(T.BEARING_FORCE, b, np.column_stack(cols))
        group(T.DRIVE_TORQUE, None, np.full((n, 1), 100.0))
        if surf is not None:
            qd = np.column_stack(
                [_tones(angle, gain, spec.modal_amplitudes.get(j, {}), 0.1 * j) for j in range(spec.n_modes)]
            )
            fv = np.column_stack([_tones(angle, gain, spec.frame_amplitudes.get(j, {})) for j in range(6)])
            q = np.cumsum(qd, axis=0) / spec.fs  # displayed only; not used by the report
            group(T.HOUSING_MODAL_COORDINATES, None, q, spec.n_modes)
            group(T.HOUSING_MODAL_VELOCITIES, None, qd, spec.n_modes)
            group(T.HOUSING_FRAME_VELOCITY, None, fv)
            for i, p in enumerate(spec.points):
                group(T.HOUSING_POINT_VELOCITY, p, fv @ point_rigid[i].T + qd @ point_modes[i].T)
    return Path(path)
