"""Issue 18: a run stopped by SIGINT, SIGTERM or SIGKILL at a random moment loses nothing but its unfinished
chunk, the standard MCAP reader reads what it recorded (directly, or after ``recover`` for SIGKILL), and
``--resume`` completes it into a recording equal to an uninterrupted run.

The reference is the same run, uninterrupted (the quick start on the rigid housing, 0.06 s recorded: the two
steady settling windows of 10.7 ms, at whose end the first restart state is written, then chunks of 0.01 s;
the resumed run neither solves the steady start nor settles again). "Equal" is checked twice: the issue's
criterion (every bearing force within 1e-6 of the signal's scale) and the stronger one the restart state is
built for, the same messages bit for bit (a resume that restored the accelerations but not generalized-alpha's
algorithmic accelerations differs by ~3e-7 of the force scale: it would pass the first and fail the second).
The moment of the signal is drawn by a seeded generator: after 1 to 3 restart states are on disk, plus up to one
chunk's wall time.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from mbs_gearbox.record import read_attachments, read_mcap, read_metadata, recording_state
from mbs_gearbox.record.topics import SOLVER_SETTINGS_ATTACHMENT

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
# 0.3 s recorded (30 chunks, ~3 s of solver time on the rigid housing): the signal, sent after 1-3 restart
# states and up to 0.4 s more, must land inside the recorded part even on an idle machine
RUN = ["run", str(ROOT / "models" / "quickstart.toml"), "--rigid-housing", "--duration", "0.3", "--quiet"]
RNG = np.random.default_rng(1818)


def cli(*args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "mbs_gearbox.cli", *map(str, args)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def messages(path: Path) -> list[tuple[str, int, bytes]]:
    """Every message as the standard reader returns it (topic, log time, bytes), in file order."""
    with open(path, "rb") as f:
        return [(c.topic, m.log_time, bytes(m.data)) for _, c, m in make_reader(f).iter_messages(log_time_order=False)]


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("ref") / "ref.mcap"
    p = cli(*RUN, "-o", out)
    assert p.returncode == 0, p.stderr
    return out


def chunk(path: Path) -> float:
    """The recorded chunk [s] (time between restart states) of the run that wrote ``path``."""
    return float(json.loads(read_attachments(path)[SOLVER_SETTINGS_ATTACHMENT])["chunk"])


def interrupt(out: Path, sig: int) -> subprocess.CompletedProcess:
    """Start the run, send ``sig`` at a random moment of its recorded part, return the finished process."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "mbs_gearbox.cli", *RUN, "-o", str(out)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    wanted, extra = int(RNG.integers(1, 4)), float(RNG.uniform(0.0, 0.4))
    deadline = time.monotonic() + 300
    while proc.poll() is None and time.monotonic() < deadline:
        try:
            if recording_state(out).restarts >= wanted:
                break
        except ValueError:
            pass  # not written yet
        time.sleep(0.2)
    time.sleep(extra)
    assert proc.poll() is None, "the run ended before the signal: make it longer"
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=300)
    return subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)


def assert_prefix_of_reference(path: Path, reference: Path, end: float, exact_until: float) -> int:
    """Every sample of ``path`` up to ``end`` [s] is the reference's at the same time, and none of the
    reference's samples up to ``end`` is missing; returns the samples compared.

    Up to ``exact_until`` (the last restart state: completed chunks) bit for bit. After it, the unfinished chunk
    that a stop still writes was drained as a shorter batch, and the state groups' BLAS products round
    differently for another batch size: there within 1e-9 of each channel's scale (a sample of the wrong time
    or state differs by 1e-3 or more).
    """
    got, ref = read_mcap(path, end=end + 1e-9), read_mcap(reference, end=end + 1e-9)
    assert sorted(got) == sorted(ref)
    n = 0
    for topic, g in got.items():
        r = ref[topic]
        np.testing.assert_array_equal(g.time, r.time, err_msg=topic)
        done = g.time <= exact_until + 1e-12
        np.testing.assert_array_equal(g.values[done], r.values[done], err_msg=topic)
        scale = np.maximum(np.max(np.abs(r.values), axis=0), 1e-300)
        assert np.all(np.abs(g.values[~done] - r.values[~done]) <= 1e-9 * scale), topic
        n += g.time.size
    return n


def assert_equals_reference(joined: Path, reference: Path) -> float:
    """The issue's criterion and the bit-for-bit one; returns the largest relative bearing-force difference."""
    a, b = read_mcap(joined), read_mcap(reference)
    worst = 0.0
    for topic in (t for t in b if t.startswith("/bearing/")):
        np.testing.assert_array_equal(a[topic].time, b[topic].time)
        scale = np.max(np.abs(b[topic].values), axis=0)
        rel = np.max(np.abs(a[topic].values - b[topic].values), axis=0) / np.where(scale > 0, scale, 1.0)
        worst = max(worst, float(rel.max()))
    assert worst <= 1e-6
    assert messages(joined) == messages(reference)
    return worst


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_closes_the_recording_and_resume_completes_it(tmp_path, reference, sig):
    out = tmp_path / "run.mcap"
    p = interrupt(out, sig)
    name = signal.Signals(sig).name
    assert "Traceback" not in p.stderr and p.returncode == 128 + sig, p.stderr
    line = next(ln for ln in p.stderr.splitlines() if ln.startswith("interrupted"))
    assert line.startswith(f"interrupted: {name}: run interrupted at t = ") and f"--resume {out}" in line
    st = recording_state(out)
    assert st.complete and st.status.startswith("interrupted at t = ") and st.restarts >= 1
    assert read_metadata(out)["run"]["status"] == st.status
    n = len(messages(out))  # the standard reader opens it as it is
    assert n == st.messages
    # nothing lost: every sample up to the last one recorded (the unfinished chunk included) is the reference's
    compared = assert_prefix_of_reference(out, reference, st.end_time, st.restart_time)
    print(f"{name}: stopped at {st.status}, {compared} samples up to t = {st.end_time:.6g} s kept, {n} messages")

    p = cli(*RUN, "--resume", out)  # the interrupted file itself becomes the joined recording
    assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr
    assert read_metadata(out)["run"]["status"] == "completed"
    worst = assert_equals_reference(out, reference)
    print(f"{name}: resumed; largest bearing-force difference {worst:.3g} of the signal scale")


def test_sigkill_leaves_a_file_recover_completes_and_resume_finishes(tmp_path, reference):
    out = tmp_path / "run.mcap"
    p = interrupt(out, signal.SIGKILL)
    assert p.returncode == -signal.SIGKILL
    st = recording_state(out)
    assert not st.complete and st.restarts >= 1 and st.end_time is not None
    with pytest.raises(Exception):  # the defect of the issue: the standard reader cannot open a killed file
        messages(out)
    # nothing lost but the unfinished chunk: all samples up to the last flushed chunk are the reference's. A kill
    # after a chunk's samples are flushed but before its restart state is written leaves that one chunk beyond the
    # last restart state (test_kill_between_a_chunk_and_its_restart_state_redoes_that_chunk makes this happen)
    assert st.restart_time - 1e-9 <= st.end_time <= st.restart_time + chunk(reference) + 1e-9
    compared = assert_prefix_of_reference(out, reference, st.end_time, st.restart_time)

    p = cli("recover", out)
    assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr
    rec = recording_state(out)
    assert rec.complete and rec.status == f"recovered (process ended at t = {st.end_time:.6g} s)"
    assert len(messages(out)) == st.messages == rec.messages
    print(f"SIGKILL: {st.messages} messages, {compared} samples up to t = {st.end_time:.6g} s recovered")

    joined = tmp_path / "joined.mcap"
    p = cli(*RUN, "--resume", out, "-o", joined)
    assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr
    assert recording_state(out).status == rec.status  # the source is left as it was
    worst = assert_equals_reference(joined, reference)
    print(f"SIGKILL: resumed from the recovered file; largest bearing-force difference {worst:.3g}")


# the run, killed by SIGKILL from inside the process right before its third restart state is written: the third
# chunk's samples are flushed, its restart state is not
KILL_BEFORE_THIRD_RESTART = """
import os, signal, sys
from mbs_gearbox.cli import main
from mbs_gearbox.record.recorder import Recorder
add, calls = Recorder.add_restart, []
def add_or_die(self, t, data):
    calls.append(t)
    if len(calls) == 3:
        self.flush()
        os.kill(os.getpid(), signal.SIGKILL)
    add(self, t, data)
Recorder.add_restart = add_or_die
sys.exit(main(sys.argv[1:]))
"""


def test_kill_between_a_chunk_and_its_restart_state_redoes_that_chunk(tmp_path, reference):
    """The narrow window a random SIGKILL rarely hits, made certain: the file holds one completed chunk beyond its
    last restart state. Recover keeps it (nothing on disk is lost); resume continues from the restart state before
    it, takes none of the orphan chunk's samples, and redoes the chunk into the uninterrupted run's messages. A
    resume that copied the messages after the last restart state would duplicate that chunk's samples and fail."""
    out = tmp_path / "run.mcap"
    p = subprocess.run(
        [sys.executable, "-c", KILL_BEFORE_THIRD_RESTART, *RUN, "-o", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert p.returncode == -signal.SIGKILL, p.stderr
    st = recording_state(out)
    assert st.restarts == 2 and not st.complete
    assert st.end_time == pytest.approx(st.restart_time + chunk(reference), abs=1e-9)
    # the orphan chunk is a completed chunk: bit for bit the reference's, as is everything before it
    assert_prefix_of_reference(out, reference, st.end_time, st.end_time)
    assert cli("recover", out).returncode == 0
    assert recording_state(out).end_time == st.end_time
    joined = tmp_path / "joined.mcap"
    p = cli(*RUN, "--resume", out, "-o", joined)
    assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr
    assert_equals_reference(joined, reference)


def test_resume_refuses_other_options_and_a_completed_run(tmp_path, reference):
    p = cli(*RUN, "--speed", "1500", "--resume", reference, "-o", tmp_path / "x.mcap")
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert "the run completed; there is nothing to resume" in p.stderr
    partial = tmp_path / "partial.mcap"
    data = reference.read_bytes()
    partial.write_bytes(data[: len(data) // 2])
    p = cli(*RUN, "--speed", "1500", "--resume", partial, "-o", tmp_path / "x.mcap")
    assert p.returncode == 2 and "Traceback" not in p.stderr, p.stderr
    assert "the file was recorded with another model or other options; differing: operating_point" in p.stderr
    assert not (tmp_path / "x.mcap").exists()


def test_interrupt_while_the_housing_is_reduced_stops_at_once_and_leaves_no_cache_entry(tmp_path):
    """SIGINT during the housing reduction (a cold cache: meshing and Craig-Bampton take a minute here):
    one line, exit 130, no recording, no half-written cache entry."""
    cache = tmp_path / "cache"
    env = {**os.environ, "MBS_GEARBOX_CACHE": str(cache)}
    out = tmp_path / "flex.mcap"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "mbs_gearbox.cli",
            "run",
            str(ROOT / "models" / "two_stage_helical.toml"),
            "-o",
            str(out),
        ],
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    # loading and deriving take ~5-10 s; the cold reduction of the two-stage housing takes over a minute (the
    # quick start's, ~15 s on an idle machine, could end before the signal)
    time.sleep(15.0)
    assert proc.poll() is None
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=120)
    print(f"stopped {time.monotonic() - t0:.2f} s after SIGINT")
    assert proc.returncode == 130 and "Traceback" not in stderr, stderr
    assert "interrupted: interrupted by SIGINT; the run had not started recording" in stderr
    assert not out.exists()
    entries = sorted(p.name for p in cache.rglob("*")) if cache.exists() else []
    assert not [e for e in entries if e.endswith(".tmp")]
    npz = {e[:-4] for e in entries if e.endswith(".npz")}
    assert npz <= {e[:-5] for e in entries if e.endswith(".json")}  # no body without its completing JSON
