"""The Foxglove scene of a run (mbs_gearbox.record.foxglove): decoded with the standard MCAP protobuf decoder
(``mcap_protobuf.decoder.DecoderFactory``, the published ``foxglove.SceneUpdate`` schema), its geometry against
the surface it was made from and against the reduced housing body itself.

References: a flat plate whose only mode is a uniform unit normal displacement ("piston") moves every node by
exactly ``q0`` along its normal; the quick-start housing's reduced body (``parts.housing.housing_part``) gives
the surface nodes (``body.positions`` + the box centre, in gearbox coordinates) and its triangles
(``body.surface_trigs``) without going through the recording.
"""

from __future__ import annotations

import io
import json

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from mbs_gearbox.record import Recorder, Run, run_metadata
from mbs_gearbox.record import topics as T
from mbs_gearbox.record.foxglove import SCENE_TOPIC, write_scene
from mbs_gearbox.report.example import ExampleRun, write_example_run


def _decoded(path, topics=None):
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        return [(s.name, c.topic, m) for s, c, _, m in reader.iter_decoded_messages(topics=topics)]


def test_piston_plate_scene_moves_every_node_by_q0(tmp_path):
    """Each node of a flat plate in a uniform normal mode moves by ``scale * (q0(t) - mean)`` along z (the
    vibration about the mean over the frames) and keeps x, y;
    the triangles are the surface's faces; all nodes take one colour, the brightest where |qd0| is largest.
    Catches a wrong sign or axis of the displacement, faces out of order, a scale not the one stated, and
    frames out of step with the modal coordinates."""
    spec = ExampleRun(duration=0.05, surface="plate", surface_n=4, n_modes=2, modal_amplitudes={0: {21.0: 2e-3}})
    path = write_example_run(tmp_path / "plate.mcap", spec)
    out = write_scene(path, tmp_path / "scene.mcap", max_frames=30)
    msgs = _decoded(out, [SCENE_TOPIC])
    assert len(msgs) == 30 and all(name == "foxglove.SceneUpdate" for name, _, _ in msgs)
    run = Run(path)
    s = run.surface
    q = run.group(T.HOUSING_MODAL_COORDINATES.topic())
    qd = run.group(T.HOUSING_MODAL_VELOCITIES.topic())
    times = [m.entities[0].timestamp.ToNanoseconds() * 1e-9 for _, _, m in msgs]
    frames = [int(np.argmin(np.abs(q.time - t))) for t in times]
    q_mean = q.values[frames, 0].mean()
    brightest = []
    for _, _, m in msgs:
        (ent,) = m.entities
        assert ent.frame_id == "gearbox"
        scale = float({kv.key: kv.value for kv in ent.metadata}["scale"])
        (tri,) = ent.triangles
        p = np.array([(a.x, a.y, a.z) for a in tri.points])
        t = ent.timestamp.ToNanoseconds() * 1e-9
        k = int(np.argmin(np.abs(q.time - t)))
        np.testing.assert_array_equal(np.array(tri.indices), s.faces.ravel())
        np.testing.assert_allclose(p[:, :2], s.nodes[:, :2], atol=1e-15)
        np.testing.assert_allclose(p[:, 2], scale * (q.values[k, 0] - q_mean), rtol=1e-6, atol=1e-12 * scale)
        c = np.array([(a.r, a.g, a.b) for a in tri.colors])
        assert np.ptp(c, axis=0).max() < 1e-12  # one colour on a piston plate
        brightest.append((abs(qd.values[k, 0]), c[0].sum(), abs(q.values[k, 0] - q_mean)))
    # the largest normal velocity of the frames takes the top of the colour map (viridis: yellow, brightest)
    v, bright, q0 = np.array(brightest).T
    assert bright[np.argmax(v)] == pytest.approx(bright.max())
    # the largest displayed displacement of the frames is 5 % of the plate size (0.4 m)
    assert scale * q0.max() == pytest.approx(0.05 * 0.4, rel=1e-5)  # the scale is stated to 6 digits


def test_scene_geometry_is_the_reduced_housing_surface(tmp_path):
    """The scene of a recording of the quick-start housing (modal coordinates at rest) is the reduced body's
    own surface: its nodes and triangles."""
    from mbs_gearbox.model import load
    from mbs_gearbox.parts.frame import model_frame
    from mbs_gearbox.parts.housing import housing_part, surface_arrays

    model = load("models/quickstart.toml")
    frame = model_frame(model)
    housing = housing_part(model, frame)
    body = housing.body
    buf = io.BytesIO()
    np.savez(buf, **surface_arrays(housing, frame))
    path = tmp_path / "rest.mcap"
    kin = {"input_shaft": "input", "shafts": {"input": {"ratio": 1.0}}, "meshes": {}, "bearings": {}}
    n, m = 50, body.n_modes
    t = np.arange(n) * 1e-4
    with Recorder().open(
        path, run_metadata("x", 1e-4, {"kind": "operating_point"}), {T.HOUSING_SURFACE_ATTACHMENT: buf.getvalue()}
    ) as rec:
        rec.add_metadata(T.GEARBOX_RECORD, {T.GEARBOX_KEY: json.dumps(kin)})
        for kind, values in (
            (T.SHAFT_SPEED, np.column_stack([200.0 * t, np.full(n, 200.0)])),
            (T.HOUSING_MODAL_COORDINATES, np.zeros((n, m))),
            (T.HOUSING_MODAL_VELOCITIES, np.zeros((n, m))),
        ):
            topic = kind.topic("input") if kind.item else kind.topic()
            count = m if kind.layout == "numbered" else None
            rec.add_group(topic, list(kind.channel_names(count)), list(kind.channel_units(count)), kind.meaning)
            rec.append(topic, t, values)
    out = write_scene(path, tmp_path / "scene.mcap", max_frames=3)
    msgs = _decoded(out, [SCENE_TOPIC])
    assert len(msgs) == 3
    tri = msgs[0][2].entities[0].triangles[0]
    p = np.array([(a.x, a.y, a.z) for a in tri.points])
    np.testing.assert_allclose(p, frame.to_gearbox(body.positions + housing.centre), atol=1e-12)
    np.testing.assert_array_equal(np.array(tri.indices), np.asarray(body.surface_trigs).ravel())


def test_plot_topics_filtered_and_decimated(tmp_path):
    """The bearing forces and the speed come as one message per sample at 2.5 x the highest frequency of
    interest, with named fields; a tone below it passes with its amplitude (zero-phase filter), one far above
    (aliased by plain decimation) is removed."""
    spec = ExampleRun(
        duration=0.2, fs=20_000.0, surface="plate", surface_n=3, default_amplitudes={21.0: 50.0, 150.0: 40.0}
    )  # 700 Hz and 5 kHz at 2000 rpm
    path = write_example_run(tmp_path / "op.mcap", spec)
    out = write_scene(path, tmp_path / "scene.mcap", max_frames=5, f_show=1000.0)
    msgs = _decoded(out, ["/bearing/B1/force", "/shaft/in/speed"])
    force = np.array([(m.t, m.Fx) for _, topic, m in msgs if topic == "/bearing/B1/force"])
    speed = [m.rpm for _, topic, m in msgs if topic == "/shaft/in/speed"]
    assert speed and np.allclose(speed, 2000.0)
    rate = (force.shape[0] - 1) / (force[-1, 0] - force[0, 0])
    assert 2.5 * 1000.0 <= rate <= 2.5 * 1000.0 * 1.1
    x = force[20:-20, 1] - force[20:-20, 1].mean()
    # only the 700 Hz tone (50 N) is left: RMS 50 / sqrt(2)
    assert np.sqrt(np.mean(x**2)) == pytest.approx(50.0 / np.sqrt(2), rel=0.03)


def test_layout_names_topics_the_scene_writes(tmp_path):
    """docs/foxglove-layout.json shows the scene topic in its 3-D panel and plots fields that a quick-start
    scene has (the quick start's bearing and input-shaft names); a renamed topic or field breaks it."""
    from pathlib import Path

    from mbs_gearbox.record.schema import field_name

    layout = json.loads((Path(__file__).resolve().parents[1] / "docs" / "foxglove-layout.json").read_text())
    panels = layout["configById"]
    assert SCENE_TOPIC in panels["3D!housing"]["topics"]
    assert panels["3D!housing"]["followTf"] == "gearbox"
    paths = [p["value"] for k, v in panels.items() if k.startswith("Plot!") for p in v["paths"]]
    bearings = {"in_front", "in_rear", "out_front", "out_rear"}
    for p in paths:
        topic, _, fld = p.rpartition(".")
        kind, item = T.parse(topic)
        channels = list(kind.channels) + (["rpm"] if kind is T.SHAFT_SPEED else [])
        assert fld in [field_name(c) for c in channels], p
        assert item in bearings | {"input"}, p
