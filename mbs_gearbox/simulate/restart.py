"""Restart states written while a run records, and resuming an interrupted or killed run from its file.

After every recorded chunk the run attaches one restart state to its MCAP (:mod:`mbs_gearbox.record.restart`):
the integrator's :class:`~.integrator.SolverState` as arrays, and as ``info`` the run's identity (model hash,
operating point, step size, housing, settling options), the recording's phase values (start of the recorded
part, the steady start's and the settling's outcome), the recorder's per-topic state and the running statistics
of the summary. The first restart state is written where the recording starts (an operating point's two steady
windows handed to the recorder, a run-up's start shown steady): while the run settles its samples are held
back, not recorded, so a run stopped then has no restart state and starts over.

Resuming (``--resume FILE``): the last restart state of ``FILE`` is checked against the run asked for (the
same model file and options, else an error naming what differs), the system is built as before and the
integrator starts from the state; the messages of ``FILE`` up to that state are copied as they are into the
new recording, which then continues. The joined recording equals an uninterrupted one: the same messages,
bit for bit (the resumed chunks are the uninterrupted run's chunks).
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Protocol

from mbs_gearbox.record import (
    Recorder,
    RestartState,
    encode_restart,
    iter_messages_in_file_order,
    last_restart,
    recording_state,
)
from mbs_gearbox.simulate.integrator import STATE_COORDINATES, Simulation, SolverState

#: version of the restart ``info`` layout
FORMAT = 2
#: the keys of ``info`` that must match between the file and the resumed run
IDENTITY = ("model_hash", "operating_point", "step_size", "housing", "settling")
#: the phase values of ``info`` a resumed run takes over (``t_record_start`` None: a run-up still in its hold)
PHASE = ("t_record_start", "steady_start", "settle", "steady_state", "start_notes")


class StatsSink(Protocol):
    """A sink whose running statistics go into the restart state (``operating_point.RunningStats``)."""

    def state(self) -> dict: ...

    def restore(self, state: dict) -> None: ...


def checkpoint_writer(rec: Recorder, sink: StatsSink, run: dict) -> Callable[[Simulation], None]:
    """``Simulation.on_chunk`` that writes a restart state into ``rec``; ``run`` holds the identity and phase
    values (the caller updates it when the recorded phase starts)."""

    def write(sim: Simulation) -> None:
        st = sim.state()
        info = {
            "format": FORMAT,
            **run,
            "sensor_clock": st.sensor_clock,
            "solver": st.summary,
            "recorder": rec.group_state(),
            "stats": sink.state(),
        }
        rec.add_restart(st.time, encode_restart(RestartState(st.time, st.coordinates, info)))

    return write


@dataclass(frozen=True)
class Resume:
    """Where a resumed run starts: the file, its last restart state and how many of its messages to take."""

    source: Path
    state: SolverState
    info: dict
    messages: int
    status: str

    @property
    def note(self) -> str:
        return f"resumed from t = {self.state.time:.6g} s of {self.source.name} (it was: {self.status or 'partial'})"


def resume_from(path: str | os.PathLike, identity: dict) -> Resume | None:
    """The last restart state of ``path`` for a run of ``identity`` (None: the file has none, the run starts
    over).

    Raises
    ------
    ValueError
        ``path`` is no recording, is a completed run, or was recorded with another model or other options
        (the message names each key that differs).
    """
    path = Path(path)
    st = recording_state(path)
    if st.complete and st.status == "completed":
        raise ValueError(f"--resume {path}: the run completed; there is nothing to resume")
    found = last_restart(path)
    if found is None:
        return None
    restart, messages = found
    info = restart.info
    if info.get("format") != FORMAT:
        raise ValueError(f"--resume {path}: restart state format {info.get('format')!r}, this version reads {FORMAT}")
    differ = [f"{k} (file: {info.get(k)!r}, now: {identity[k]!r})" for k in IDENTITY if info.get(k) != identity[k]]
    if differ:
        raise ValueError(
            f"--resume {path}: the file was recorded with another model or other options; differing: "
            + "; ".join(differ)
            + ". Resume with the model file and options of the interrupted run"
        )
    missing = [k for k in STATE_COORDINATES if k not in restart.arrays]
    if missing:
        raise ValueError(f"--resume {path}: the restart state lacks {missing}")
    state = SolverState(
        restart.time, {k: restart.arrays[k] for k in STATE_COORDINATES}, float(info["sensor_clock"]), info["solver"]
    )
    return Resume(path, state, info, messages, st.status)


def take_over(resume: Resume, rec: Recorder, sink: StatsSink) -> dict:
    """Copy the recorded part of ``resume.source`` into ``rec`` and restore the recorder's and the sink's state;
    returns the run's phase values (:data:`PHASE`)."""
    copied = 0
    for topic, item in iter_messages_in_file_order(resume.source):
        if topic:
            rec.copy_message(topic, item.log_time, item.publish_time, item.data)
            copied += 1
            continue
        rec.add_restart(item.time, encode_restart(item))
        if copied == resume.messages:
            break  # the state resumed from: everything recorded up to it is copied
    rec.restore_group_state(resume.info["recorder"])
    sink.restore(resume.info["stats"])
    return {k: resume.info[k] for k in PHASE if k in resume.info}


def writable_beside(target: Path, source: Path | None) -> Path:
    """Where to write a run whose result goes to ``target``: ``target`` itself, or a new temporary file next to
    it when the run resumes from that very file (it is read while the new one is written)."""
    if source is None or not target.exists() or not os.path.samefile(target, source):
        return target
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".resume")
    os.close(fd)
    os.unlink(tmp)  # the recorder creates it again (refusing a link placed there meanwhile)
    return Path(tmp)
