"""Recordings that did not complete: what they hold, how to make them whole, where a resumed run starts.

A run that is stopped (SIGINT, SIGTERM, a solver failure) closes its file: it is a complete MCAP whose
``run`` metadata says ``interrupted at t = ...`` or ``failed: ...``. A process that is killed (SIGKILL, a
crash, a power cut) leaves a *partial* file: no summary section, no footer. The standard reader's
``make_reader(f).iter_messages()`` refuses it; the readers here stream it front to back and stop before
the record the process was writing, which loses nothing but the chunk of the run that was not yet flushed.

- :func:`recording_state` says which of these a file is, and :func:`partial_note` puts it in one line
  for a report or comparison (None for a completed run).
- :func:`recover` rewrites the readable part into a complete, indexed MCAP marked
  ``recovered (process ended at t = ... s)``.
- :func:`iter_messages_in_file_order` and :func:`last_restart` serve a resumed run: every message before
  the last restart state (an attachment, :mod:`.restart`), in file order, is the recording up to that
  state's time.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

from mcap.exceptions import McapError
from mcap.records import Attachment, Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import Writer

from .reader import _MAGIC, _is_complete
from .recorder import open_output
from .restart import RestartState, decode_restart, is_restart_name
from .schema import SAMPLE_BLOCK_NAME, SampleBlock

#: run statuses of a recording that holds less than the run asked for
PARTIAL_STATUSES = ("running", "interrupted", "failed", "recovered")


def _check_mcap(path: Path) -> None:
    """``ValueError`` naming the file for anything that is not the start of an MCAP file."""
    if not path.is_file():
        raise ValueError(f"{path}: no such file" if not path.exists() else f"{path}: not a regular file")
    with open(path, "rb") as f:
        head = f.read(len(_MAGIC))
    if not head:
        raise ValueError(f"{path}: the file is empty (expected an MCAP recording of run or runup)")
    if head != _MAGIC:
        raise ValueError(f"{path}: not an MCAP file (it does not start with the MCAP magic bytes)")


def _records(path: Path) -> Iterator[object]:
    with open(path, "rb") as f:
        try:
            yield from StreamReader(f, skip_magic=False).records
        except (McapError, EOFError, ValueError, IndexError, KeyError):
            return  # a partial record at the end: the process died while writing it


def _block_end(data: bytes) -> float | None:
    """Time of the last sample of a ``SampleBlock`` message [s]."""
    b = SampleBlock.FromString(data)
    if b.n_samples == 0:
        return None
    return float(b.times[-1]) if len(b.times) else float(b.t0 + b.dt * (b.n_samples - 1))


@dataclass(frozen=True)
class RecordingState:
    """What a recording holds.

    Attributes
    ----------
    complete : bool
        Closed by its writer (summary section and footer); False for a partial file.
    status : str
        ``status`` of the last ``run`` metadata record ("" if none): ``completed``, ``running`` (a partial
        file), ``interrupted at t = ...``, ``failed: ...``, ``recovered (...)``.
    end_time : float or None
        Time of the last recorded sample [s] (None: no samples).
    restart_time : float or None
        Time of the last restart state [s] (None: none, e.g. killed while settling).
    messages : int
        Messages in the readable part.
    restarts : int
        Restart states in the readable part.
    """

    complete: bool
    status: str
    end_time: float | None
    restart_time: float | None
    messages: int
    restarts: int = 0


def recording_state(path: str | os.PathLike) -> RecordingState:
    """Read the whole readable part of ``path`` once; ``ValueError`` if it is no MCAP file at all."""
    path = Path(path)
    _check_mcap(path)
    schemas: dict[int, str] = {}
    channels: dict[int, tuple[str, str]] = {}
    status, end, restart, n, restarts = "", None, None, 0, 0
    for rec in _records(path):
        if isinstance(rec, Schema):
            schemas[rec.id] = rec.name
        elif isinstance(rec, Channel):
            channels[rec.id] = (rec.topic, schemas.get(rec.schema_id, ""))
        elif isinstance(rec, Metadata) and rec.name == "run":
            status = rec.metadata.get("status", "")
        elif isinstance(rec, Attachment) and is_restart_name(rec.name):
            restart, restarts = rec.log_time * 1e-9, restarts + 1
        elif isinstance(rec, Message):
            n += 1
            if channels.get(rec.channel_id, ("", ""))[1] == SAMPLE_BLOCK_NAME:
                t = _block_end(rec.data)
                end = t if end is None or (t is not None and t > end) else end
    return RecordingState(_is_complete(path), status, end, restart, n, restarts)


def partial_note(path: str | os.PathLike) -> str | None:
    """One line saying why a recording is not a completed run, or None if it is one.

    Examples
    --------
    >>> partial_note("run.mcap")   # doctest: +SKIP
    'partial recording: the process ended at t = 0.0312 s without closing the file (run `mbs-gearbox recover run.mcap`)'
    """
    st = recording_state(path)
    if st.complete and not st.status.startswith(PARTIAL_STATUSES):
        return None  # a completed run, or a file of another writer that gives no status
    name = Path(path).name
    if not st.complete:
        at = f"t = {st.end_time:.6g} s" if st.end_time is not None else "t = 0 s (no samples)"
        return (
            f"partial recording: the process ended at {at} without closing the file (run `mbs-gearbox recover {name}`)"
        )
    if st.status.startswith("recovered"):
        return f"partial recording: {st.status}"
    return f"partial recording: run {st.status}"


def iter_messages_in_file_order(path: str | os.PathLike) -> Iterator[tuple[str, Message | RestartState]]:
    """``(topic, message)`` of the readable part of a complete or partial file in the order written, with the
    restart states in their place as ``("", RestartState)``."""
    channels: dict[int, str] = {}
    for rec in _records(Path(path)):
        if isinstance(rec, Channel):
            channels[rec.id] = rec.topic
        elif isinstance(rec, Message):
            yield channels[rec.channel_id], rec
        elif isinstance(rec, Attachment) and is_restart_name(rec.name):
            yield "", decode_restart(bytes(rec.data))


def last_restart(path: str | os.PathLike) -> tuple[RestartState, int] | None:
    """The last readable restart state and how many messages come before it in file order (None: none)."""
    path = Path(path)
    _check_mcap(path)
    found, n = None, 0
    for rec in _records(path):
        if isinstance(rec, Message):
            n += 1
        elif isinstance(rec, Attachment) and is_restart_name(rec.name):
            found = (bytes(rec.data), n)
    if found is None:
        return None
    return decode_restart(found[0]), found[1]


@dataclass(frozen=True)
class RecoverResult:
    """What :func:`recover` did: the file written, its state before and the new status."""

    output: Path
    before: RecordingState
    status: str

    def describe(self) -> str:
        return (
            f"wrote {self.output}: {self.before.messages} messages up to t = {self.before.end_time or 0.0:.6g} s, "
            f"status '{self.status}'"
        )


def recover(path: str | os.PathLike, output: str | os.PathLike | None = None) -> RecoverResult:
    """Rewrite the readable part of a partial recording as a complete, indexed MCAP.

    Every schema, channel, message, attachment and metadata record before the point where the writing
    process died is copied in order; a last ``run`` metadata record repeats the run's keys with
    ``status = "recovered (process ended at t = <last sample> s)"`` and the status it had before under
    ``status_before_recovery``.

    Parameters
    ----------
    path : path-like
        The partial file.
    output : path-like, optional
        Where to write (never through a symbolic link); default: replace ``path`` (written next to it under a
        temporary name, then renamed, so a failure leaves the original).

    Raises
    ------
    ValueError
        ``path`` is no MCAP file, is already complete (nothing to recover), or holds no readable record.
    """
    path = Path(path)
    before = recording_state(path)
    if before.complete:
        raise ValueError(f"{path}: the file is complete (status {before.status!r}); there is nothing to recover")
    target = Path(output) if output is not None else path
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".recover")
    os.close(fd)
    try:
        status = _rewrite(path, Path(tmp), before)
        if os.path.islink(target):
            raise ValueError(f"output {str(target)!r} is a symbolic link; refusing to write through it")
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return RecoverResult(target, before, status)


def _rewrite(path: Path, tmp: Path, before: RecordingState) -> str:
    end = before.end_time if before.end_time is not None else 0.0
    status = f"recovered (process ended at t = {end:.6g} s)"
    run_md: dict[str, str] = {}
    tmp.unlink()  # mkstemp made it; open_output creates it again, refusing a link put there meanwhile
    with open_output(tmp) as stream:
        writer = Writer(stream)
        writer.start(profile="", library="mbs_gearbox.record (recovered)")
        schema_ids: dict[int, int] = {}
        channel_ids: dict[int, int] = {}
        for rec in _records(path):
            if isinstance(rec, Schema):
                schema_ids[rec.id] = writer.register_schema(rec.name, rec.encoding, rec.data)
            elif isinstance(rec, Channel):
                sid = schema_ids.get(rec.schema_id, 0)
                channel_ids[rec.id] = writer.register_channel(rec.topic, rec.message_encoding, sid, dict(rec.metadata))
            elif isinstance(rec, Message):
                writer.add_message(channel_ids[rec.channel_id], rec.log_time, rec.data, rec.publish_time, rec.sequence)
            elif isinstance(rec, Metadata):
                writer.flush()  # metadata and attachments go straight to the file: first the messages before them
                writer.add_metadata(rec.name, dict(rec.metadata))
                if rec.name == "run":
                    run_md = dict(rec.metadata)
            elif isinstance(rec, Attachment):
                writer.flush()  # a restart state must stay after the samples it follows
                writer.add_attachment(rec.create_time, rec.log_time, rec.name, rec.media_type, bytes(rec.data))
        if not schema_ids and not channel_ids and not run_md:
            raise ValueError(f"{path}: no readable record after the MCAP magic; nothing to recover")
        writer.add_metadata("run", {**run_md, "status_before_recovery": run_md.get("status", ""), "status": status})
        writer.finish()
    return status
