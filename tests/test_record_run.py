"""``mbs_gearbox.record.Run``, the one reader of a recorded run, against the data written into the file.

Each recording is written here with :class:`~mbs_gearbox.record.Recorder` from known arrays, so the
reference of every check is what was put in (and, for the tacho, a closed-form angle).
"""

import io
import json

import numpy as np
import pytest

from mbs_gearbox.record import Recorder, Run, run_metadata
from mbs_gearbox.record import run as run_module
from mbs_gearbox.record import topics as T

FS = 1000.0
W = 100.0  # rad/s input speed

GEARBOX = {
    "input_shaft": "in",
    "shafts": {"in": {"ratio": 1.0}, "out": {"ratio": 0.25}},
    "meshes": {"m1": {"driving_shaft": "in", "driven_shaft": "out", "z_driving": 20, "z_driven": 80, "order": 20.0}},
    "bearings": {"B1": {"shaft": "out", "orders": {"BPFO": 4.0}}},
}


def _group(rec, kind, item, t, values, count=None):
    topic = kind.topic(item)
    rec.add_group(topic, list(kind.channel_names(count)), list(kind.channel_units(count)), kind.meaning)
    rec.append(topic, t, values)


def _write(path, *, status="completed", surface=True, frame=True, n=400):
    t = np.arange(n) / FS
    op = {"kind": "operating_point", "speed_rpm": W * 30 / np.pi, "torque": 10.0, "duration": n / FS}
    md = run_metadata("abc", 1 / FS, op, status=status, **{"solver.steps": json.dumps(n)})
    att = {T.MODEL_ATTACHMENT: b"x = 1"}
    if surface:
        buf = io.BytesIO()
        np.savez(
            buf,
            nodes=np.eye(3),
            faces=np.array([[0, 1, 2]]),
            normals=np.ones((1, 3)) / 3**0.5,
            areas=np.array([0.5]),
            face_modes=np.array([[1.0, 2.0]]),
            face_rigid=np.array([[0.0, 0.0, 1.0, 0.0, 0.0, 0.0]]),
        )
        att[T.HOUSING_SURFACE_ATTACHMENT] = buf.getvalue()
    rng = np.random.default_rng(0)
    data = {
        T.shaft_speed("in"): np.column_stack([W * t, np.full(n, W)]),
        T.bearing_force("B2"): rng.standard_normal((n, 6)),
        T.bearing_force("B1"): rng.standard_normal((n, 6)),
        T.mesh_dte("m1"): rng.standard_normal((n, 3)),
        T.HOUSING_MODAL_VELOCITIES.topic(): rng.standard_normal((n, 2)),
    }
    with Recorder(block_size=64).open(path, md, att) as rec:
        rec.add_metadata(T.GEARBOX_RECORD, {T.GEARBOX_KEY: json.dumps(GEARBOX)})
        for topic, v in data.items():
            kind, item = T.parse(topic)
            _group(rec, kind, item, t, v, 2 if kind.layout == "numbered" else None)
        if frame:
            # the frame velocity at half the rate: the reader interpolates it onto the modal times
            data["fv"] = np.column_stack([np.zeros((n // 2, 2)), 3.0 * t[::2], np.zeros((n // 2, 3))])
            _group(rec, T.HOUSING_FRAME_VELOCITY, None, t[::2], data["fv"])
        rec.add_group(T.mount_force("never"), ["Fx", "Fy", "Fz"], ["N"] * 3)  # registered, no samples
    return t, data


def test_metadata_kinematics_and_topics_by_kind(tmp_path):
    """Wrong record parsing (status, operating point, solver statistics, kinematics) or a topic listing
    that keeps preview copies or empty topics would show here."""
    _write(tmp_path / "r.mcap")
    run = Run(tmp_path / "r.mcap")
    assert run.status == "completed" and run.is_complete and run.model_hash == "abc"
    assert run.kind == "operating_point" and not run.is_runup
    assert run.operating_point["duration"] == pytest.approx(0.4)
    assert run.solver == {"steps": 400}
    assert run.kinematics.input_shaft == "in" and run.kinematics.bearing_orders() == {"B1 BPFO": 1.0}
    assert run.items(T.BEARING_FORCE) == ["B1", "B2"] and run.items(T.MOUNT_FORCE) == []
    assert run.topics_of(T.MESH_DTE) == ["/mesh/m1/dte"]
    assert not any(T.is_preview(t) for t in run.topics) and len(run.topics) == 6
    info = run.topic_info(T.bearing_force("B1"))
    assert info.channels == T.BEARING_FORCE.channels and info.units == T.BEARING_FORCE.units
    assert run.attachment_names == (T.MODEL_ATTACHMENT, T.HOUSING_SURFACE_ATTACHMENT)
    assert run.attachment(T.MODEL_ATTACHMENT) == b"x = 1"


def test_groups_are_the_written_arrays_and_only_asked_topics_are_read(tmp_path, monkeypatch):
    """A reader that decodes every topic for one request, reads a topic twice, or mixes up groups."""
    t, data = _write(tmp_path / "r.mcap")
    calls = []
    real = run_module.read_mcap
    monkeypatch.setattr(
        run_module, "read_mcap", lambda path, topics, start: calls.append(topics) or real(path, topics, start=start)
    )
    run = Run(tmp_path / "r.mcap")
    g = run.group(T.bearing_force("B1"))
    np.testing.assert_array_equal(g.values, data[T.bearing_force("B1")])
    np.testing.assert_array_equal(g.time, t)
    assert g.units == ("N", "N", "N", "N m", "N m", "N m") and g.sample_rate == pytest.approx(FS)
    both = run.read([T.bearing_force("B1"), T.mesh_dte("m1")])
    np.testing.assert_array_equal(both[T.mesh_dte("m1")].values, data[T.mesh_dte("m1")])
    assert calls == [["/bearing/B1/force"], ["/mesh/m1/dte"]]  # B1 was kept, not read again


def test_start_and_input_angle(tmp_path):
    """The tacho angle is W t: its interpolation to other times and the mean speed are exact; samples
    before ``start`` are dropped from every group."""
    t, _ = _write(tmp_path / "r.mcap")
    run = Run(tmp_path / "r.mcap", start=0.1)
    assert run.start == 0.1 and run.group(T.bearing_force("B2")).time[0] == pytest.approx(0.1)
    tq = np.array([0.1234, 0.25, 0.3333])
    _, ang = run.input_angle(tq)
    np.testing.assert_allclose(ang, W * tq, rtol=1e-12)
    assert run.input_speed() == pytest.approx(W, rel=1e-12)
    assert run.duration == pytest.approx(t[-1] - t[100], rel=1e-12)  # the full-rate topics, from t = 0.1 s on


def test_surface_velocity_inputs(tmp_path):
    """``[frame_velocity, qd]`` on the modal times: the half-rate frame velocity (linear in t, so the
    interpolation is exact) and zero when the frame topic is missing."""
    t, data = _write(tmp_path / "r.mcap")
    run = Run(tmp_path / "r.mcap")
    tt, z = run.surface_velocity_inputs()
    np.testing.assert_array_equal(tt, t)
    np.testing.assert_array_equal(z[:, 6:], data[T.HOUSING_MODAL_VELOCITIES.topic()])
    inside = t <= t[::2][-1]
    np.testing.assert_allclose(z[inside, 2], 3.0 * t[inside], rtol=1e-12, atol=1e-15)
    assert run.surface.face_matrix.shape == (1, 8) and run.surface.total_area == 0.5
    _write(tmp_path / "nf.mcap", frame=False)
    _, z = Run(tmp_path / "nf.mcap").surface_velocity_inputs()
    assert np.all(z[:, :6] == 0.0)
    _write(tmp_path / "rigid.mcap", surface=False)
    assert Run(tmp_path / "rigid.mcap").surface_velocity_inputs() is None


def test_truncated_and_failed_runs(tmp_path):
    """A file whose writer was killed lists and reads what was flushed; a failed status is not complete."""
    path = tmp_path / "cut.mcap"
    n = 300
    t = np.arange(n) / FS
    rec = Recorder(block_size=50).open(path, {"status": "completed"})
    _group(rec, T.SHAFT_SPEED, "in", t, np.column_stack([W * t, np.full(n, W)]))
    rec.flush()
    rec._stream.close()  # killed: no summary, no footer
    run = Run(path)
    assert run.topics == ["/shaft/in/speed"] and not run.is_complete
    np.testing.assert_array_equal(run.group("/shaft/in/speed").time, t)
    _write(tmp_path / "f.mcap", status="failed: diverged")
    assert not Run(tmp_path / "f.mcap").is_complete


def test_errors_name_what_is_missing(tmp_path):
    """Each error says which file, topic or record is missing and what the file has instead."""
    with pytest.raises(ValueError, match="is not a file"):
        Run(tmp_path / "missing.mcap")
    _write(tmp_path / "r.mcap")
    run = Run(tmp_path / "r.mcap")
    with pytest.raises(ValueError, match=r"'/bearing/B9/force' not in r.mcap; recorded topics: \['/bearing/B1"):
        run.group(T.bearing_force("B9"))
    with pytest.raises(ValueError, match="no attachment 'x.npz'"):
        run.attachment("x.npz")
    with pytest.raises(ValueError, match="has no channel 'Fq'"):
        run.group(T.bearing_force("B1")).channel("Fq")
    path = tmp_path / "bare.mcap"
    with Recorder().open(path, {"operating_point": json.dumps({"kind": "sweep"})}) as rec:
        _group(rec, T.SHAFT_SPEED, "in", np.arange(3) / FS, np.zeros((3, 2)))
    bare = Run(path)
    with pytest.raises(ValueError, match="no 'gearbox' metadata record"):
        bare.input_angle()
    with pytest.raises(ValueError, match="kind must be 'runup' or 'operating_point', got 'sweep'"):
        bare.kind
