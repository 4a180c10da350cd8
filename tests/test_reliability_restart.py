"""Issue 18: the pieces a resumed run is made of, each against an independent reference.

- The integrator's restart state: a run continued from the state at the end of its second chunk, on a system
  built again, reproduces the uninterrupted run bit for bit; the same state with generalized-alpha's
  algorithmic accelerations replaced by the accelerations (what a restart from ``q, v, a`` alone would do)
  does not, which shows the check resolves what the state must carry.
- The recording: restart states are attachments written after their samples, left out of
  ``read_attachments``; a file cut anywhere is recovered to a complete file with the standard reader; outputs
  never follow a symbolic link.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from mbs_gearbox.mbs import build_gearbox
from mbs_gearbox.mbs.drive import SpeedProfile
from mbs_gearbox.model import load
from mbs_gearbox.parts import prepare
from mbs_gearbox.record import (
    Recorder,
    RestartState,
    decode_restart,
    encode_restart,
    last_restart,
    read_attachments,
    recording_state,
    recover,
)
from mbs_gearbox.simulate.integrator import IntegratorSettings, Simulation

ROOT = Path(__file__).resolve().parents[1]


class ListSink:
    def __init__(self):
        self.data: dict[str, tuple[list, list]] = {}

    def add_group(self, topic, *args, **kw):
        self.data[topic] = ([], [])

    def append(self, topic, t, v):
        self.data[topic][0].append(np.asarray(t))
        self.data[topic][1].append(np.asarray(v))

    def flush(self):
        pass

    def series(self, topic):
        t, v = self.data[topic]
        return np.concatenate(t), np.concatenate(v)


@pytest.fixture(scope="module")
def quick():
    model = load(ROOT / "models" / "quickstart.toml")
    settings = IntegratorSettings(step=1.25e-5, chunk=0.005, progress=False, max_modified_newton_iterations=3)

    def build():
        profile = SpeedProfile(2000.0 * math.pi / 30.0)
        return build_gearbox(
            prepare(model, 100.0, 2000.0, strict=False), rigid_housing=True, profile=profile, load_ramp=0.003
        )

    gb, sink, saved = build(), ListSink(), {}

    def keep(sim):
        if sim.summary.chunks == 2:
            saved["state"] = sim.state()

    sim = Simulation(gb.mbs, settings, gb.sensors, sink, gb.load_probes, on_chunk=keep)
    sim.run(0.02)
    sim.finalize()
    return build, settings, sink, saved["state"]


def _continue(build, settings, state) -> ListSink:
    gb, sink = build(), ListSink()
    sim = Simulation(gb.mbs, settings, gb.sensors, sink, gb.load_probes, start=state)
    sim.run(0.02 - state.time)
    sim.finalize()
    return sink


def test_resumed_simulation_is_the_uninterrupted_one_bit_for_bit(quick):
    build, settings, ref, state = quick
    assert state.time == pytest.approx(0.01) and set(state.coordinates) >= {"ode2", "a_algorithmic"}
    got = _continue(build, settings, state)
    for topic in ref.data:
        t, v = ref.series(topic)
        keep = t > state.time  # the state's own sample belongs to the part before it
        t2, v2 = got.series(topic)
        np.testing.assert_array_equal(t2, t[keep], err_msg=topic)
        np.testing.assert_array_equal(v2, v[keep], err_msg=topic)


def test_the_algorithmic_accelerations_are_part_of_the_state(quick):
    build, settings, ref, state = quick
    c = dict(state.coordinates, a_algorithmic=state.coordinates["ode2_tt"])
    got = _continue(build, settings, dataclasses.replace(state, coordinates=c))
    topic = "/bearing/in_front/force"
    t, v = ref.series(topic)
    diff = np.max(np.abs(got.series(topic)[1] - v[t > state.time])) / np.max(np.abs(v))
    print(f"restart without the algorithmic accelerations: {diff:.3g} of the force scale")
    assert diff > 1e-12


def _recording(path: Path, chunks: int = 6) -> Path:
    """A small recording with a restart state after each of ``chunks`` chunks (no simulation)."""
    with Recorder(block_size=64).open(path, {"status": "running"}, {"model.toml": b"x = 1"}) as rec:
        rec.add_group("/shaft/in/speed", ["angle", "speed"], ["rad", "rad/s"])
        for k in range(chunks):
            t = (np.arange(100) + 100 * k) * 1e-4
            rec.append("/shaft/in/speed", t, np.column_stack([t, np.ones_like(t)]))
            rec.add_restart(float(t[-1]), encode_restart(RestartState(float(t[-1]), {"q": t[-3:]}, {"k": k})))
    return path


def test_restart_states_follow_their_samples_and_stay_out_of_the_attachments(tmp_path):
    path = _recording(tmp_path / "r.mcap")
    assert read_attachments(path) == {"model.toml": b"x = 1"}
    assert len(read_attachments(path, restart_states=True)) == 7
    state, n_before = last_restart(path)
    assert state.info == {"k": 5} and state.time == pytest.approx(0.0599)
    np.testing.assert_array_equal(state.arrays["q"], (np.arange(597, 600)) * 1e-4)
    # 600 samples in blocks of 64: the messages before the last state hold every sample up to its time
    assert n_before == recording_state(path).messages
    back = decode_restart(encode_restart(state))
    assert back.time == state.time and back.info == state.info
    np.testing.assert_array_equal(back.arrays["q"], state.arrays["q"])
    with pytest.raises(ValueError, match="not a restart state"):
        decode_restart(b"garbage")


@pytest.mark.parametrize("fraction", [0.3, 0.55, 0.8, 0.97])
def test_a_file_cut_anywhere_is_recovered_with_every_complete_chunk(tmp_path, fraction):
    full = _recording(tmp_path / "full.mcap")
    data = full.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int(len(data) * fraction)])
    before = recording_state(cut)
    assert not before.complete
    with pytest.raises(Exception):
        list(make_reader(open(cut, "rb")).iter_messages())
    res = recover(cut)
    after = recording_state(cut)
    assert after.complete and after.messages == before.messages and after.restarts == before.restarts
    with open(cut, "rb") as f:
        times = [m.log_time for _, _, m in make_reader(f).iter_messages()]
    assert len(times) == before.messages
    # the chunks kept are the first ones of the full file, unchanged
    with open(full, "rb") as f:
        first = [m.log_time for _, _, m in make_reader(f).iter_messages()][: len(times)]
    assert times == first
    assert res.status == f"recovered (process ended at t = {before.end_time:.6g} s)"


def test_recorder_refuses_links_and_folders(tmp_path):
    target = tmp_path / "target"
    target.write_text("keep")
    (tmp_path / "link.mcap").symlink_to(target)
    with pytest.raises(ValueError, match="is a symbolic link; refusing to write through it"):
        Recorder().open(tmp_path / "link.mcap")
    with pytest.raises(ValueError, match="is a directory"):
        Recorder().open(tmp_path)
    assert target.read_text() == "keep"
