"""MCAP recording of simulation signals: the recording vocabulary, the writer and the reader of a run.

What it offers: :mod:`.topics` (every topic kind with its name function, parser, channels, units and
meaning; ``docs/recording.md`` is generated from it), :class:`Recorder` (streaming writer of
``SampleBlock`` topics, each with a decimated preview topic ``/preview<topic>``), :class:`Run` (the
reader of one recorded run for everything above ``record/``: metadata, topics by kind, signal groups
with units read on demand, input angle and speed, attachments, with :class:`Kinematics` of the
``gearbox`` record and the :class:`Surface` attachment) and the file-level functions under it
(:func:`read_mcap`, :func:`read_topics`, :func:`read_metadata`, :func:`read_attachments`, which also
read files whose writer was killed). A run also attaches a restart state per recorded chunk
(``restart/<ns>``, :mod:`.restart`); :mod:`.partial` tells, recovers and resumes recordings that did not
complete.

It knows nothing of physics, the model or the engine: channels are arrays with units.
"""

from . import topics
from .kinematics import BearingInfo, Kinematics, MeshInfo
from .modes import RecordedModes
from .partial import RecordingState, iter_messages_in_file_order, last_restart, partial_note, recording_state, recover
from .reader import (
    RecordedGroup,
    TopicInfo,
    channel_metadata,
    read_attachments,
    read_mcap,
    read_metadata,
    read_topics,
)
from .recorder import Recorder, encode_block, open_output, run_metadata
from .restart import RestartState, decode_restart, encode_restart
from .run import Run
from .schema import SAMPLE_BLOCK_NAME, SAMPLE_BLOCK_SCHEMA, SampleBlock, preview_message
from .surface import Surface
from .topics import PREVIEW_PREFIX

__all__ = [
    "topics",
    "Run",
    "Kinematics",
    "MeshInfo",
    "BearingInfo",
    "Surface",
    "RecordedModes",
    "Recorder",
    "run_metadata",
    "encode_block",
    "read_mcap",
    "read_topics",
    "channel_metadata",
    "read_metadata",
    "read_attachments",
    "RecordedGroup",
    "TopicInfo",
    "SampleBlock",
    "SAMPLE_BLOCK_NAME",
    "SAMPLE_BLOCK_SCHEMA",
    "PREVIEW_PREFIX",
    "preview_message",
    "open_output",
    "RestartState",
    "encode_restart",
    "decode_restart",
    "RecordingState",
    "recording_state",
    "partial_note",
    "recover",
    "last_restart",
    "iter_messages_in_file_order",
]
