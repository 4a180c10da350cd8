"""MCAP recording of simulation signals: the recording vocabulary, the writer and the reader of a run.

What it offers: :mod:`.topics` (every topic kind with its name function, parser, channels, units and
meaning; ``docs/recording.md`` is generated from it), :class:`Recorder` (streaming writer of
``SampleBlock`` topics, each with a decimated preview topic ``/preview<topic>``), :class:`Run` (the
reader of one recorded run for everything above ``record/``: metadata, topics by kind, signal groups
with units read on demand, input angle and speed, attachments, with :class:`Kinematics` of the
``gearbox`` record and the :class:`Surface` attachment) and the file-level functions under it
(:func:`read_mcap`, :func:`read_topics`, :func:`read_metadata`, :func:`read_attachments`, which also
read files whose writer was killed).

It knows nothing of physics, the model or the engine: channels are arrays with units.
"""

from . import topics
from .kinematics import BearingInfo, Kinematics, MeshInfo
from .modes import RecordedModes
from .reader import RecordedGroup, TopicInfo, read_attachments, read_mcap, read_metadata, read_topics
from .recorder import Recorder, encode_block, run_metadata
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
    "read_metadata",
    "read_attachments",
    "RecordedGroup",
    "TopicInfo",
    "SampleBlock",
    "SAMPLE_BLOCK_NAME",
    "SAMPLE_BLOCK_SCHEMA",
    "PREVIEW_PREFIX",
    "preview_message",
]
