"""Protobuf message types of the recording, built at import time without ``protoc``.

Two kinds of messages are written:

``mbs_gearbox.record.SampleBlock``
    Many samples of one signal group per message (dense, for analysis)::

        message SampleBlock {
          double t0 = 1;                  // time of the first sample [s]
          double dt = 2;                  // uniform step [s]; 0 when `times` is given
          repeated double times = 3;      // explicit sample times [s] (packed), empty if uniform
          uint32 n_channels = 4;
          repeated string channel_names = 5;
          uint32 n_samples = 6;
          repeated double values = 7;     // row-major (n_samples, n_channels), packed
        }

    ``values`` has the highest field number so that a serializer writes it last; the
    recorder appends the packed bytes of the numpy array directly, which gives the same
    bytes as ``SerializeToString`` without copying into a Python list.

``mbs_gearbox.record.preview.<Name>``
    One decimated sample per message with one named ``double`` field per channel, so that
    Foxglove's plot panel can address e.g. ``/preview/bearing/B1/force.Fx`` directly.

The schema stored in the MCAP is the serialized ``FileDescriptorSet`` (schema encoding
``protobuf``), which any standard reader with the protobuf decoder understands.
"""

from __future__ import annotations

import re

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

PACKAGE = "mbs_gearbox.record"
SAMPLE_BLOCK_NAME = f"{PACKAGE}.SampleBlock"
#: Field number of ``SampleBlock.values`` (written by hand as a packed field).
VALUES_FIELD_NUMBER = 7

_F = descriptor_pb2.FieldDescriptorProto


def _add_field(msg: descriptor_pb2.DescriptorProto, name: str, number: int, ftype: int, repeated: bool = False) -> None:
    msg.field.add(name=name, number=number, type=ftype, label=_F.LABEL_REPEATED if repeated else _F.LABEL_OPTIONAL)


def _sample_block_file() -> descriptor_pb2.FileDescriptorProto:
    fd = descriptor_pb2.FileDescriptorProto(
        name="mbs_gearbox/record/sample_block.proto", package=PACKAGE, syntax="proto3"
    )
    msg = fd.message_type.add(name="SampleBlock")
    _add_field(msg, "t0", 1, _F.TYPE_DOUBLE)
    _add_field(msg, "dt", 2, _F.TYPE_DOUBLE)
    _add_field(msg, "times", 3, _F.TYPE_DOUBLE, repeated=True)  # proto3: packed by default
    _add_field(msg, "n_channels", 4, _F.TYPE_UINT32)
    _add_field(msg, "channel_names", 5, _F.TYPE_STRING, repeated=True)
    _add_field(msg, "n_samples", 6, _F.TYPE_UINT32)
    _add_field(msg, "values", VALUES_FIELD_NUMBER, _F.TYPE_DOUBLE, repeated=True)
    return fd


def _message_class(fd: descriptor_pb2.FileDescriptorProto, full_name: str) -> type:
    # A private pool per file keeps dynamically named preview types from clashing
    # with each other or with the default pool.
    pool = descriptor_pool.DescriptorPool()
    pool.Add(fd)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(full_name))


def file_descriptor_set(fd: descriptor_pb2.FileDescriptorProto) -> bytes:
    """Serialized ``FileDescriptorSet`` holding ``fd`` (it has no dependencies)."""
    fds = descriptor_pb2.FileDescriptorSet()
    fds.file.append(fd)
    return fds.SerializeToString()


_SAMPLE_BLOCK_FILE = _sample_block_file()
#: Message class of ``SampleBlock``.
SampleBlock = _message_class(_SAMPLE_BLOCK_FILE, SAMPLE_BLOCK_NAME)
#: Schema bytes of ``SampleBlock`` for ``Writer.register_schema``.
SAMPLE_BLOCK_SCHEMA = file_descriptor_set(_SAMPLE_BLOCK_FILE)

_IDENT = re.compile(r"[^A-Za-z0-9_]")


def field_name(channel: str) -> str:
    """Protobuf-safe field name of a channel (``"Fx"`` stays, ``"q 1"`` becomes ``"q_1"``)."""
    name = _IDENT.sub("_", channel)
    return name if name and not name[0].isdigit() else f"c_{name}"


def preview_message(topic: str, channels: list[str]) -> tuple[type, str, bytes]:
    """Build the preview message type of one signal group.

    Parameters
    ----------
    topic : str
        Topic of the group, e.g. ``"/bearing/B1/force"``; names the message type.
    channels : list of str
        Channel names; each becomes a ``double`` field (see :func:`field_name`), after a
        ``double t = 1`` field holding the sample time in seconds.

    Returns
    -------
    cls, full_name, schema_bytes
    """
    fields = [field_name(c) for c in channels]
    if len(set(fields)) != len(fields) or "t" in fields:
        raise ValueError(f"channel_names {channels!r} must map to distinct protobuf field names other than 't'")
    name = "P" + "_".join(field_name(p) for p in topic.strip("/").split("/"))
    fd = descriptor_pb2.FileDescriptorProto(
        name=f"mbs_gearbox/record/preview/{name}.proto", package=f"{PACKAGE}.preview", syntax="proto3"
    )
    msg = fd.message_type.add(name=name)
    _add_field(msg, "t", 1, _F.TYPE_DOUBLE)
    for k, f in enumerate(fields):
        _add_field(msg, f, k + 2, _F.TYPE_DOUBLE)
    full_name = f"{PACKAGE}.preview.{name}"
    return _message_class(fd, full_name), full_name, file_descriptor_set(fd)
