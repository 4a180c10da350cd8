"""MCAP recording of simulation signals: writer, reader, protobuf schemas.

Topic conventions: ``/bearing/<name>/force`` (Fx, Fy, Fz, Mx, My, Mz),
``/mesh/<name>/dte``, ``/shaft/<name>/speed``, ``/housing/modal_coordinates``; each
carries ``SampleBlock`` messages and has a decimated preview topic ``/preview<topic>``.
"""

from .reader import RecordedGroup, read_attachments, read_mcap, read_metadata
from .recorder import PREVIEW_PREFIX, Recorder, encode_block, run_metadata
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
]
