"""Read recordings written by :class:`~mbs_gearbox.record.recorder.Recorder`.

Complete files are read through their index (summary section). A file whose writer was
killed has no summary and no footer; it is then read front to back with
``mcap.stream_reader.StreamReader`` up to the last complete record, which returns
everything that was flushed.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from typing import Iterator

import numpy as np
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Attachment, Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap_protobuf.decoder import DecoderFactory

from .restart import is_restart_name
from .schema import SAMPLE_BLOCK_NAME

_MAGIC = b"\x89MCAP0\r\n"


@dataclass(frozen=True)
class RecordedGroup:
    """One signal group read back from a recording.

    Attributes
    ----------
    topic : str
    time : ndarray, shape (n,)
        Sample times [s].
    values : ndarray, shape (n, n_channels)
    channels, units : tuple of str
    description : str
    """

    topic: str
    time: np.ndarray
    values: np.ndarray
    channels: tuple[str, ...]
    units: tuple[str, ...]
    description: str

    def channel(self, name: str) -> np.ndarray:
        """Values of one channel by name, shape (n,)."""
        if name not in self.channels:
            raise ValueError(f"topic {self.topic!r} has no channel {name!r}; channels: {', '.join(self.channels)}")
        return self.values[:, self.channels.index(name)]

    @property
    def sample_rate(self) -> float:
        """Mean sampling rate [Hz]."""
        t = self.time
        if t.size < 2 or t[-1] <= t[0]:
            raise ValueError(f"topic {self.topic!r} needs >= 2 increasing samples")
        return (t.size - 1) / (t[-1] - t[0])


@dataclass(frozen=True)
class TopicInfo:
    """A recorded topic as the file declares it, without its samples.

    Attributes
    ----------
    topic : str
    channels, units : tuple of str
    description : str
    messages : int
        Number of messages written to it.
    """

    topic: str
    channels: tuple[str, ...]
    units: tuple[str, ...]
    description: str
    messages: int


def _is_complete(path: str | os.PathLike) -> bool:
    with open(path, "rb") as f:
        f.seek(0, os.SEEK_END)
        if f.tell() < 2 * len(_MAGIC):
            return False
        f.seek(-len(_MAGIC), os.SEEK_END)
        return f.read() == _MAGIC


def _stream_records(path: str | os.PathLike) -> Iterator[object]:
    """All complete records of a possibly truncated file, in file order."""
    with open(path, "rb") as f:
        try:
            yield from StreamReader(f).records
        except (McapError, EOFError, ValueError):
            # A killed writer leaves a partial record at the end; stop before it.
            return


def _iter_messages(
    path: str | os.PathLike, topics: list[str] | None, ending_before: int | None
) -> Iterator[tuple[Schema | None, Channel, Message]]:
    if _is_complete(path):
        with open(path, "rb") as f:
            reader = make_reader(f)
            yield from reader.iter_messages(topics=topics, ending_before=ending_before)
        return
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    for rec in _stream_records(path):
        if isinstance(rec, Schema):
            schemas[rec.id] = rec
        elif isinstance(rec, Channel):
            channels[rec.id] = rec
        elif isinstance(rec, Message):
            ch = channels[rec.channel_id]
            if topics is not None and ch.topic not in topics:
                continue
            if ending_before is not None and rec.log_time >= ending_before:
                continue
            yield schemas.get(ch.schema_id), ch, rec


def read_mcap(
    path: str | os.PathLike, topics: list[str] | None = None, start: float | None = None, end: float | None = None
) -> dict[str, RecordedGroup]:
    """Read signal groups (block topics and preview topics) of a recording.

    Parameters
    ----------
    path : path-like
    topics : list of str, optional
        Topics to read; all when ``None``.
    start, end : float, optional
        Keep samples with ``start <= t < end`` [s].

    Returns
    -------
    dict of str to RecordedGroup
        Topics with at least one sample in range.
    """
    if start is not None and end is not None and end < start:
        raise ValueError(f"end ({end}) must be >= start ({start})")
    # Blocks are stamped with their first sample time; a block starting before `start`
    # may still hold samples in range, so only the upper bound filters messages.
    ending_before = None if end is None else math.ceil(end * 1e9) + 1
    factory = DecoderFactory()
    decoders: dict[int, object] = {}
    parts: dict[str, tuple[Channel, list[np.ndarray], list[np.ndarray], list[str]]] = {}
    for schema, channel, message in _iter_messages(path, topics, ending_before):
        if schema is None:
            continue
        dec = decoders.get(channel.id)
        if dec is None:
            dec = decoders[channel.id] = factory.decoder_for(channel.message_encoding, schema)
        msg = dec(message.data)
        if schema.name == SAMPLE_BLOCK_NAME:
            n, nc = msg.n_samples, msg.n_channels
            t = np.array(msg.times) if len(msg.times) else msg.t0 + msg.dt * np.arange(n)
            v = np.array(msg.values, dtype=float).reshape(n, nc)
            names = list(msg.channel_names)
        else:
            names = json.loads(channel.metadata.get("channel_names", "[]"))
            fields = [f.name for f in msg.DESCRIPTOR.fields if f.name != "t"]
            t = np.array([msg.t])
            v = np.array([[getattr(msg, f) for f in fields]])
            names = names if len(names) == len(fields) else fields
        if start is not None or end is not None:
            keep = np.ones(t.shape, bool)
            if start is not None:
                keep &= t >= start
            if end is not None:
                keep &= t < end
            t, v = t[keep], v[keep]
        if t.size == 0:
            continue
        entry = parts.setdefault(channel.topic, (channel, [], [], names))
        entry[1].append(t)
        entry[2].append(v)
    out = {}
    for topic, (channel, ts, vs, names) in parts.items():
        units = json.loads(channel.metadata.get("units", "[]")) or [""] * len(names)
        out[topic] = RecordedGroup(
            topic,
            np.concatenate(ts),
            np.concatenate(vs),
            tuple(names),
            tuple(units),
            channel.metadata.get("description", ""),
        )
    return out


def _topic_info(channel: Channel, messages: int) -> TopicInfo:
    names = tuple(json.loads(channel.metadata.get("channel_names", "[]")))
    units = tuple(json.loads(channel.metadata.get("units", "[]"))) or ("",) * len(names)
    return TopicInfo(channel.topic, names, units, channel.metadata.get("description", ""), messages)


def read_topics(path: str | os.PathLike) -> dict[str, TopicInfo]:
    """Every topic of a recording (block and preview topics) with channels, units and message count,
    from the file's index without decoding samples (a truncated file is scanned up to its last
    complete record)."""
    if _is_complete(path):
        with open(path, "rb") as f:
            summary = make_reader(f).get_summary()
        if summary is not None:
            counts = summary.statistics.channel_message_counts if summary.statistics else {}
            return {c.topic: _topic_info(c, counts.get(c.id, 0)) for c in summary.channels.values()}
    channels: dict[int, Channel] = {}
    counts: dict[int, int] = {}
    for rec in _stream_records(path):
        if isinstance(rec, Channel):
            channels[rec.id] = rec
        elif isinstance(rec, Message):
            counts[rec.channel_id] = counts.get(rec.channel_id, 0) + 1
    return {c.topic: _topic_info(c, counts.get(i, 0)) for i, c in channels.items()}


def channel_metadata(path: str | os.PathLike) -> dict[str, dict[str, str]]:
    """The metadata of every channel (block and preview topics) by topic, as the recorder registered it
    (description, channel names and units, block size, a preview's source topic and rate); a truncated file is
    scanned up to its last complete record."""
    if _is_complete(path):
        with open(path, "rb") as f:
            summary = make_reader(f).get_summary()
        if summary is not None:
            return {c.topic: dict(c.metadata) for c in summary.channels.values()}
    return {r.topic: dict(r.metadata) for r in _stream_records(path) if isinstance(r, Channel)}


def is_finished(path: str | os.PathLike) -> bool:
    """True if the writer closed the file (summary and footer written)."""
    return _is_complete(path)


def read_metadata(path: str | os.PathLike) -> dict[str, dict[str, str]]:
    """Metadata records by name (e.g. ``"run"``)."""
    if _is_complete(path):
        with open(path, "rb") as f:
            return {m.name: dict(m.metadata) for m in make_reader(f).iter_metadata()}
    return {r.name: dict(r.metadata) for r in _stream_records(path) if isinstance(r, Metadata)}


def read_attachments(path: str | os.PathLike, restart_states: bool = False) -> dict[str, bytes]:
    """Attachment payloads by name; the restart states of a run (``restart/...``, :mod:`.restart`) only with
    ``restart_states=True``."""
    if _is_complete(path):
        with open(path, "rb") as f:
            found = {a.name: bytes(a.data) for a in make_reader(f).iter_attachments()}
    else:
        found = {r.name: bytes(r.data) for r in _stream_records(path) if isinstance(r, Attachment)}
    return {k: v for k, v in found.items() if restart_states or not is_restart_name(k)}
