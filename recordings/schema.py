"""The schemas of ``wristshock-daq/1``: the ``SampleBlock`` protobuf message and the JSON events.

The protobuf schema is built in code with ``descriptor_pb2`` (there is no ``protoc`` in the
tool chain) and stored in the file as a serialized ``FileDescriptorSet``, which is what
Foxglove and other generic protobuf consumers expect for schema encoding ``protobuf``.

Blocks are encoded and decoded by hand with numpy (:func:`encode_block`,
:func:`decode_block`) because the protobuf library materializes one Python float per
sample, which is two orders of magnitude too slow for 51.2 kHz data; the library's class
(:func:`sample_block_class`) is the reference the tests compare against and the fallback for
encodings the fast path does not take (unpacked floats, fields out of order, unknown fields).
"""

from __future__ import annotations

import json
from functools import lru_cache

import numpy as np
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from google.protobuf.message import DecodeError

PROFILE = "wristshock-daq/1"
SCHEMA_NAME = "wristshock.SampleBlock"
PROTO_FILE_NAME = "wristshock/sample_block.proto"

SENSOR_TOPIC_PREFIX = "/daq/"
EVENT_TOPICS = ("/events/point", "/events/stroke")
KINDS = ("hammer_test", "strokes")
QUANTITY_UNITS = {"force": "N", "acceleration": "m/s^2"}
MAX_BLOCK_SAMPLES = 8192

# JSON schemas of the event channels (schema encoding ``jsonschema``): the writer stores them
# in the file and the reader checks every event against them (rules.parse_event).
POINT_EVENT_SCHEMA = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "wristshock point event",
    "description": "From this message's log_time on, the roving hammer strikes this point.",
    "type": "object",
    "properties": {"point": {"type": "string", "minLength": 1}},
    "required": ["point"],
}
STROKE_EVENT_SCHEMA = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "wristshock stroke event",
    "description": "One stroke; log_time is the impact instant as annotated.",
    "type": "object",
    "properties": {
        "relative_speed_m_s": {"type": "number"},
        "impact_x_mm": {"type": "number"},
        "impact_y_mm": {"type": "number"},
        "ball_speed_m_s": {"type": "number"},
        "racket_speed_m_s": {"type": "number"},
        "label": {"type": "string"},
        "notes": {"type": "string"},
    },
    "required": ["relative_speed_m_s", "impact_x_mm", "impact_y_mm"],
}
EVENT_SCHEMAS = {
    "/events/point": ("wristshock.PointEvent", POINT_EVENT_SCHEMA),
    "/events/stroke": ("wristshock.StrokeEvent", STROKE_EVENT_SCHEMA),
}


def event_schema_bytes(topic: str) -> bytes:
    """The JSON schema of event topic ``topic``, as stored in the file (UTF-8 JSON).

    Parameters
    ----------
    topic : str
        ``/events/point`` or ``/events/stroke`` (a key of :data:`EVENT_SCHEMAS`).

    Returns
    -------
    bytes
        The schema record's data: the schema as JSON with an indent of 1, UTF-8.
    """
    return json.dumps(EVENT_SCHEMAS[topic][1], indent=1).encode()


def _file_descriptor_proto() -> descriptor_pb2.FileDescriptorProto:
    fdp = descriptor_pb2.FileDescriptorProto(
        name=PROTO_FILE_NAME, package="wristshock", syntax="proto3"
    )
    msg = fdp.message_type.add(name="SampleBlock")
    F = descriptor_pb2.FieldDescriptorProto
    msg.field.add(name="first_sample", number=1, type=F.TYPE_UINT64, label=F.LABEL_OPTIONAL,
                  json_name="firstSample")
    # proto3 packs repeated scalars by default; the option is stated for readers that look.
    samples = msg.field.add(name="samples", number=2, type=F.TYPE_FLOAT,
                            label=F.LABEL_REPEATED, json_name="samples")
    samples.options.packed = True
    return fdp


@lru_cache(maxsize=1)
def sample_block_descriptor_set() -> bytes:
    """The serialized ``FileDescriptorSet`` of ``wristshock.SampleBlock`` (the schema data)."""
    fds = descriptor_pb2.FileDescriptorSet()
    fds.file.append(_file_descriptor_proto())
    return fds.SerializeToString(deterministic=True)


@lru_cache(maxsize=1)
def sample_block_class():
    """The protobuf library's message class for ``wristshock.SampleBlock``.

    Built from the descriptor in a private pool, so that it cannot clash with another
    definition of the same name in the default pool.
    """
    pool = descriptor_pool.DescriptorPool()
    pool.Add(_file_descriptor_proto())
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(SCHEMA_NAME))


def schema_defines_sample_block(data: bytes) -> str | None:
    """Check that schema data (a ``FileDescriptorSet``) defines a compatible ``SampleBlock``.

    Parameters
    ----------
    data : bytes-like
        The schema record's data: a serialized ``FileDescriptorSet``.

    Returns
    -------
    str or None
        None if it does; else what is wrong, in words.

    Notes
    -----
    Compatible means: message ``wristshock.SampleBlock`` with field 1 a scalar ``uint64``
    and field 2 a repeated ``float``; names of files, field names and options may differ
    (another writer may generate its descriptor differently).
    """
    fds = descriptor_pb2.FileDescriptorSet()
    try:
        fds.ParseFromString(bytes(data))
    except DecodeError as exc:
        return f"schema data is not a serialized FileDescriptorSet ({exc})"
    F = descriptor_pb2.FieldDescriptorProto
    for fdp in fds.file:
        for msg in fdp.message_type:
            full = f"{fdp.package}.{msg.name}" if fdp.package else msg.name
            if full != SCHEMA_NAME:
                continue
            fields = {f.number: f for f in msg.field}
            f1, f2 = fields.get(1), fields.get(2)
            if f1 is None or f1.type != F.TYPE_UINT64 or f1.label == F.LABEL_REPEATED:
                return "SampleBlock field 1 must be uint64 first_sample"
            if f2 is None or f2.type != F.TYPE_FLOAT or f2.label != F.LABEL_REPEATED:
                return "SampleBlock field 2 must be repeated float samples"
            return None
    return f"FileDescriptorSet does not define message {SCHEMA_NAME}"


def _varint(value: int) -> bytes:
    out = bytearray()
    while True:
        byte = value & 0x7F
        value >>= 7
        if value:
            out.append(byte | 0x80)
        else:
            out.append(byte)
            return bytes(out)


def encode_block(first_sample: int, samples: np.ndarray) -> bytes:
    """Serialize one ``SampleBlock`` (wire format identical to the protobuf library's).

    Parameters
    ----------
    first_sample : int
        Sample-clock index of ``samples[0]``, >= 0.
    samples : numpy.ndarray
        1-D, converted to little-endian float32.

    Returns
    -------
    bytes
        The serialized message (the MCAP message payload).

    Notes
    -----
    Field 1 is omitted when 0 and field 2 when empty, as proto3 serializers do; field 2 is
    packed (tag 0x12, byte length, raw little-endian float32).
    """
    data = np.ascontiguousarray(samples, dtype="<f4").tobytes()
    parts = []
    if first_sample:
        parts.append(b"\x08" + _varint(int(first_sample)))
    if data:
        parts.append(b"\x12" + _varint(len(data)) + data)
    return b"".join(parts)


def _read_varint(buf, pos: int, end: int) -> tuple[int, int]:
    result = 0
    shift = 0
    while True:
        if pos >= end or shift > 63:
            raise DecodeError("truncated or overlong varint")
        byte = buf[pos]
        pos += 1
        result |= (byte & 0x7F) << shift
        if not byte & 0x80:
            return result, pos
        shift += 7


def decode_block(data) -> tuple[int, np.ndarray]:
    """Decode one serialized ``SampleBlock`` into ``(first_sample, float32 samples)``.

    Parameters
    ----------
    data : bytes or memoryview
        The message payload.

    Returns
    -------
    (int, numpy.ndarray)
        The samples are a read-only view of ``data`` when the fast path applies.

    Raises
    ------
    google.protobuf.message.DecodeError
        If the payload is not a valid ``SampleBlock``.

    Notes
    -----
    Fast path, by hand with numpy: an optional tag 0x08 varint (first_sample) followed by
    one tag 0x12 length-delimited packed float32 field that ends the message, read with
    ``np.frombuffer`` (no copy, no Python object per sample). Any other layout (unpacked
    floats with tag 0x15, fields out of order or repeated, unknown fields) is valid protobuf
    that a generic writer may produce; it goes to the protobuf library's class.
    """
    mv = memoryview(data)
    return decode_block_at(mv, 0, len(mv))


def decode_block_at(buf, start: int, end: int) -> tuple[int, np.ndarray]:
    """:func:`decode_block` of the payload ``buf[start:end]``, without slicing ``buf``.

    ``buf`` is ``bytes`` or a ``memoryview`` of bytes; the samples of the fast path are a
    read-only view of it.

    Parameters
    ----------
    buf : bytes or memoryview
        Holds the payload (a decompressed chunk, for instance).
    start, end : int
        The payload's byte positions in ``buf``: ``buf[start:end]``.

    Returns
    -------
    first_sample : int
        Sample-clock index of the first sample (0 when the field is omitted).
    samples : numpy.ndarray of float32, shape (n,)
        The samples, in the channel's unit; a read-only view of ``buf`` on the fast path,
        else a new array.

    Raises
    ------
    google.protobuf.message.DecodeError
        If the payload is not a valid ``SampleBlock``.
    """
    pos = start
    first = 0
    if end == start:
        return 0, np.empty(0, dtype=np.float32)
    if buf[pos] == 0x08:
        first, pos = _read_varint(buf, pos + 1, end)
    if pos == end:
        return first, np.empty(0, dtype=np.float32)
    if buf[pos] == 0x12:
        n_bytes, data_start = _read_varint(buf, pos + 1, end)
        if data_start + n_bytes == end and n_bytes % 4 == 0:
            return first, np.frombuffer(buf, dtype="<f4", count=n_bytes // 4,
                                        offset=data_start)
    return _decode_block_protobuf(bytes(buf[start:end]))


def _decode_block_protobuf(data: bytes) -> tuple[int, np.ndarray]:
    msg = sample_block_class()()
    msg.ParseFromString(data)
    return int(msg.first_sample), np.array(msg.samples, dtype=np.float32)
