"""Round trip, filtering, recovery and throughput of the MCAP recorder.

The reference decoder is the standard one: ``mcap.reader.make_reader`` with
``mcap_protobuf.decoder.DecoderFactory`` building the message class from the schema stored
in the file, not from our code.
"""

import json
import os
import subprocess
import sys
import textwrap
import time
import tracemalloc

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from mbs_gearbox.record import (
    Recorder,
    SampleBlock,
    encode_block,
    read_attachments,
    read_mcap,
    read_metadata,
    run_metadata,
)

H = 1e-5  # step of a typical run [s]


def _signals(rng):
    n = 23_457  # not a multiple of the block size: the last block is partial
    t_uniform = 2.0**-10 + np.arange(n) * 2.0**-14  # dyadic step: t0 + dt*k is exact
    t_sim = np.cumsum(np.full(n, H))  # accumulated steps: not bitwise uniform
    return {
        "/bearing/B1/force": (
            ["Fx", "Fy", "Fz", "Mx", "My", "Mz"],
            ["N", "N", "N", "N*m", "N*m", "N*m"],
            t_sim,
            rng.standard_normal((n, 6)) * 1e3,
        ),
        "/mesh/stage1/dte": (["dte"], ["m"], t_sim, rng.standard_normal((n, 1)) * 1e-6),
        "/shaft/in/speed": (["omega"], ["rad/s"], t_uniform, 200 + rng.random((n, 1))),
        "/housing/modal_coordinates": ([f"q{i}" for i in range(12)], ["1"] * 12, t_sim, rng.standard_normal((n, 12))),
    }


def _write(path, sig, block_size=4000):
    md = run_metadata("deadbeef", H, {"speed_rpm": 2000.0, "torque_Nm": 150.0})
    att = {"model.toml": b"[gearbox]\nname = 'x'\n", "solver.json": b'{"h": 1e-05}'}
    with Recorder(block_size=block_size).open(path, md, att) as rec:
        for topic, (ch, un, _, _) in sig.items():
            rec.add_group(topic, ch, un, f"test {topic}")
        rng = np.random.default_rng(1)
        n = len(next(iter(sig.values()))[2])
        pos = 0
        while pos < n:  # uneven batches and single samples, like a solver callback
            k = int(rng.integers(1, 3000))
            for topic, (_, _, t, v) in sig.items():
                if k == 1:
                    rec.append(topic, float(t[pos]), v[pos])
                else:
                    rec.append(topic, t[pos : pos + k], v[pos : pos + k])
            pos += k
    return md, att


def _standard_read(path):
    out = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, _, msg in reader.iter_decoded_messages():
            if schema.name != "mbs_gearbox.record.SampleBlock":
                continue
            n = msg.n_samples
            t = np.array(msg.times) if len(msg.times) else msg.t0 + msg.dt * np.arange(n)
            v = np.array(msg.values).reshape(n, msg.n_channels)
            ts, vs, meta = out.setdefault(channel.topic, ([], [], channel.metadata))
            ts.append(t)
            vs.append(v)
    return {k: (np.concatenate(a), np.concatenate(b), m) for k, (a, b, m) in out.items()}


def _bitwise_equal(a, b):
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


def test_round_trip_standard_decoder_bitwise(tmp_path):
    sig = _signals(np.random.default_rng(0))
    path = tmp_path / "run.mcap"
    md, att = _write(str(path), sig)
    std = _standard_read(str(path))
    ours = read_mcap(path)
    assert set(std) == set(sig)
    for topic, (ch, un, t, v) in sig.items():
        ts, vs, meta = std[topic]
        assert _bitwise_equal(ts, t) and _bitwise_equal(vs, v), topic
        assert meta["units"] == json.dumps(un)
        assert all(meta[f"unit.{c}"] == u for c, u in zip(ch, un))
        g = ours[topic]
        assert _bitwise_equal(g.time, t) and _bitwise_equal(g.values, v)
        assert g.channels == tuple(ch) and g.units == tuple(un)
    assert read_metadata(path)["run"] == md
    assert read_attachments(path) == att


def test_uniform_blocks_use_step_and_stay_exact():
    t = 0.25 + np.arange(1000) * 2.0**-14
    v = np.arange(2000.0).reshape(1000, 2)
    msg = SampleBlock.FromString(encode_block(t, v, ["a", "b"]))
    assert len(msg.times) == 0 and msg.dt > 0
    assert _bitwise_equal(msg.t0 + msg.dt * np.arange(1000), t)
    t_sim = np.cumsum(np.full(1000, H))
    msg = SampleBlock.FromString(encode_block(t_sim, v, ["a", "b"]))
    assert _bitwise_equal(np.array(msg.times), t_sim)


def test_hand_packed_block_equals_protobuf_serializer():
    """The packed-double fast path must give the bytes the protobuf runtime gives."""
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.random(500))
    v = rng.standard_normal((500, 3))
    ref = SampleBlock(
        t0=t[0],
        dt=0.0,
        times=t.tolist(),
        n_channels=3,
        channel_names=["x", "y", "z"],
        n_samples=500,
        values=v.ravel().tolist(),
    ).SerializeToString()
    assert encode_block(t, v, ["x", "y", "z"]) == ref


def test_time_range_filter(tmp_path):
    sig = _signals(np.random.default_rng(4))
    path = tmp_path / "run.mcap"
    _write(str(path), sig, block_size=1000)
    start, end = 0.0612345, 0.1500001
    got = read_mcap(path, topics=["/bearing/B1/force", "/shaft/in/speed"], start=start, end=end)
    assert set(got) == {"/bearing/B1/force", "/shaft/in/speed"}
    for topic, g in got.items():
        _, _, t, v = sig[topic]
        keep = (t >= start) & (t < end)
        assert keep.any()
        assert _bitwise_equal(g.time, t[keep]) and _bitwise_equal(g.values, v[keep])


def test_preview_topic_decimated_with_named_fields(tmp_path):
    path = tmp_path / "p.mcap"
    t = np.arange(20_000) * 1e-5  # 0.2 s at 100 kHz
    v = np.column_stack([np.sin(t), np.cos(t)])
    with Recorder(block_size=3000).open(path) as rec:
        rec.add_group("/shaft/out/speed", ["omega", "theta"], ["rad/s", "rad"], "", preview_rate=250.0)
        rec.append("/shaft/out/speed", t, v)
    with open(path, "rb") as f:
        msgs = [
            (s.name, m)
            for s, _, _, m in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages(
                topics=["/preview/shaft/out/speed"]
            )
        ]
    # one sample per 4 ms interval: 0.2 s * 250 Hz = 50 messages
    assert len(msgs) == 50
    name, m = msgs[7]
    assert name.startswith("mbs_gearbox.record.preview.")
    i = int(round(m.t / 1e-5))
    # the slow signal passes the anti-alias filter (cut-off 50 Hz) delayed by its group delay (~12 ms)
    assert m.t == t[i] and abs(m.omega - v[i, 0]) < 0.02 and abs(m.theta - v[i, 1]) < 0.02
    assert 7 * 4e-3 <= m.t < 8 * 4e-3


def _preview_values(path, topic):
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        return np.array([(m.t, m.x) for _, _, _, m in reader.iter_decoded_messages(topics=[topic])])


@pytest.mark.parametrize("per_sample", [False, True])
def test_preview_is_low_pass_filtered_before_decimation(tmp_path, per_sample):
    """A tone just above the preview rate (275 Hz at 250 Hz) folds to 25 Hz at full amplitude under plain
    decimation; the anti-alias filter takes it down by more than 60 dB, while a 10 Hz tone passes within
    1 dB. Both the block path (arrays) and the one-sample path."""
    fs, rate = 20_000.0, 250.0
    t = np.arange(int(2.0 * fs)) / fs
    path = tmp_path / "aa.mcap"
    with Recorder(block_size=4000).open(path) as rec:
        for name, f in (("/hi", 275.0), ("/lo", 10.0)):
            rec.add_group(name, ["x"], ["N"], "", preview_rate=rate)
            x = np.cos(2 * np.pi * f * t)[:, None]
            if per_sample:
                for k in range(0, t.size, 7):  # every 7th sample one at a time, the rest as arrays
                    rec.append(name, float(t[k]), x[k])
                    rec.append(name, t[k + 1 : k + 7], x[k + 1 : k + 7])
            else:
                rec.append(name, t, x)
    for name, limit in (("/hi", 1e-3), ("/lo", None)):
        tv = _preview_values(path, f"/preview{name}")
        steady = tv[tv[:, 0] > 0.5, 1]  # after the filter's start
        amp = np.sqrt(2) * steady.std()
        if limit is not None:
            assert amp < limit, amp
        else:
            assert 20 * np.log10(amp) > -1.0, amp


WRITER = textwrap.dedent("""
    import os, sys, numpy as np
    from mbs_gearbox.record import Recorder
    rec = Recorder(block_size=1000).open(sys.argv[1], {"model_hash": "abc"},
                                         {"model.toml": b"x = 1"})
    rec.add_group("/mesh/m1/dte", ["dte"], ["m"], "dte")
    t = np.arange(30_000) * 1e-5
    v = np.sin(t * 1e3)[:, None]
    rec.append("/mesh/m1/dte", t[:12_345], v[:12_345])
    rec.flush()
    rec.append("/mesh/m1/dte", t[12_345:], v[12_345:])  # buffered, never flushed
    os._exit(0)  # killed: no close, no summary, no footer
""")


def test_truncated_file_recovered_up_to_flush(tmp_path):
    path = tmp_path / "killed.mcap"
    subprocess.run([sys.executable, "-c", WRITER, str(path)], check=True, timeout=60)
    with open(path, "rb") as f:
        assert f.read()[-8:] != b"\x89MCAP0\r\n"  # really no footer
    got = read_mcap(path)["/mesh/m1/dte"]
    t = np.arange(30_000) * 1e-5
    n = got.time.shape[0]
    assert n >= 12_345  # everything flushed is back ...
    assert _bitwise_equal(got.time, t[:n])  # ... and nothing corrupted
    assert _bitwise_equal(got.values[:, 0], np.sin(t[:n] * 1e3))
    assert got.units == ("m",)
    part = read_mcap(path, start=0.05, end=0.1)["/mesh/m1/dte"]  # filter on this path too
    keep = (t >= 0.05) & (t < 0.1)
    assert _bitwise_equal(part.time, t[keep])
    assert read_metadata(path)["run"] == {"model_hash": "abc"}
    assert read_attachments(path) == {"model.toml": b"x = 1"}


def test_memory_flat_and_throughput(tmp_path):
    path = tmp_path / "big.mcap"
    n, nch, batch = 400_000, 12, 1000  # 38.4 MB of float64
    v = np.random.default_rng(5).standard_normal((batch, nch))
    tracemalloc.start()
    t0 = time.perf_counter()
    with Recorder(block_size=5000, chunk_size=1 << 20).open(path) as rec:
        rec.add_group("/housing/modal_coordinates", [f"q{i}" for i in range(nch)], ["1"] * nch, "", preview_rate=None)
        for k in range(n // batch):
            rec.append("/housing/modal_coordinates", (k * batch + np.arange(batch)) * H, v)
    t_write = time.perf_counter() - t0
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    mb = n * nch * 8 / 1e6
    # Only one block (0.5 MB) and one chunk (1 MB, plus its serialized copy) may be
    # buffered; 8 MB leaves room for Python overhead but is far below the 38 MB written.
    assert peak < 8e6, peak
    t0 = time.perf_counter()
    g = read_mcap(path)["/housing/modal_coordinates"]
    t_read = time.perf_counter() - t0
    assert g.values.shape == (n, nch)
    print(
        f"\nMCAP write {mb / t_write:.0f} MB/s, read {mb / t_read:.0f} MB/s "
        f"({mb:.1f} MB float64, file {os.path.getsize(path) / 1e6:.1f} MB)"
    )


def test_bad_arguments_raise():
    rec = Recorder()
    with pytest.raises(ValueError, match="not open"):
        rec.add_group("/a", ["x"], ["m"])
    with pytest.raises(ValueError, match="block_size"):
        Recorder(block_size=0)
