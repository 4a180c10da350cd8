"""MCAP recording of simulation signals: the recording vocabulary, writer, reader, protobuf schemas.

What it offers: :mod:`.topics` (every topic kind with its name function, parser, channels, units and
meaning; ``docs/recording.md`` is generated from it), :class:`Recorder` (streaming writer of
``SampleBlock`` topics, each with a decimated preview topic ``/preview<topic>``) and
:func:`read_mcap` / :func:`read_metadata` / :func:`read_attachments` (the reader, also of files whose
writer was killed). It knows nothing of physics: channels are arrays with units.
"""

from . import topics
from .reader import RecordedGroup, read_attachments, read_mcap, read_metadata
from .recorder import Recorder, encode_block, run_metadata
from .schema import SAMPLE_BLOCK_NAME, SAMPLE_BLOCK_SCHEMA, SampleBlock, preview_message
from .topics import PREVIEW_PREFIX

__all__ = [
    "topics",
    "Recorder",
    "run_metadata",
    "encode_block",
    "read_mcap",
    "read_metadata",
    "read_attachments",
    "RecordedGroup",
    "SampleBlock",
    "SAMPLE_BLOCK_NAME",
    "SAMPLE_BLOCK_SCHEMA",
    "PREVIEW_PREFIX",
    "preview_message",
]
