"""MCAP recording of simulation signals: writer, reader, protobuf schemas.

Topic conventions: ``/bearing/<name>/force`` (Fx, Fy, Fz, Mx, My, Mz),
``/mesh/<name>/dte``, ``/shaft/<name>/speed``, ``/housing/modal_coordinates``; each
carries ``SampleBlock`` messages and has a decimated preview topic ``/preview<topic>``. A run also
attaches a restart state per completed chunk (``restart/<ns>``, :mod:`.restart`); :mod:`.partial`
reads, recovers and resumes recordings that did not complete.
"""

from .partial import RecordingState, iter_messages_in_file_order, last_restart, partial_note, recording_state, recover
from .reader import RecordedGroup, read_attachments, read_mcap, read_metadata
from .recorder import PREVIEW_PREFIX, Recorder, encode_block, open_output, run_metadata
from .restart import RestartState, decode_restart, encode_restart
from .schema import SAMPLE_BLOCK_NAME, SAMPLE_BLOCK_SCHEMA, SampleBlock, preview_message

__all__ = [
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
