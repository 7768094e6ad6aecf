"""Reading ``wristshock-daq/1`` recordings: :func:`read`, :class:`Recording`, :func:`check`."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from google.protobuf.message import DecodeError

from recordings import rules
from recordings._container import (
    DATA_END_RECORD_SIZE,
    FOOTER_RECORD_SIZE,
    MAGIC,
    OP_CHANNEL,
    OP_CHUNK,
    OP_CHUNK_INDEX,
    OP_DATA_END,
    OP_FOOTER,
    OP_HEADER,
    OP_MESSAGE,
    OP_MESSAGE_INDEX,
    OP_METADATA,
    OP_METADATA_INDEX,
    OP_SCHEMA,
    Cursor,
    Malformed,
    check_crc,
    decompress,
    file_crc,
    iter_records,
    parse_chunk_header,
    parse_message,
)
from recordings.errors import SALVAGE_HINT, RecordingError, Violation
from recordings.schema import (
    EVENT_TOPICS,
    SCHEMA_NAME,
    SENSOR_TOPIC_PREFIX,
    decode_block,
    schema_defines_sample_block,
)

_NO_ENTRIES = np.empty((0, 2), dtype=np.uint64)


# ---------------------------------------------------------------------------------------
# The container: what the summary (or the salvage scan) says is in the file
# ---------------------------------------------------------------------------------------
@dataclass
class ChunkRef:
    """Where a chunk is and what it holds.

    ``mi_offsets`` (channel id -> file offset of its MessageIndex record) comes from the
    chunk index of an intact file; ``entries`` (channel id -> array of (log_time, offset in
    the decompressed chunk)) from a salvage scan; ``data`` keeps the decompressed prefix of
    a cut chunk, which cannot be read again from the file.
    """

    offset: int
    length: int
    start_ns: int
    end_ns: int
    compression: str = ""
    mi_offsets: dict | None = None
    entries: dict | None = None
    data: bytes | None = None


@dataclass
class Container:
    """The records of one file that the reader keeps (everything but the chunk contents)."""

    path: Path
    size: int
    mtime_ns: int
    header_profile: str = ""
    schemas: dict = field(default_factory=dict)    # id -> (name, encoding, data)
    channels: dict = field(default_factory=dict)   # id -> (topic, msg_enc, schema_id, meta)
    metadata: dict = field(default_factory=dict)   # name -> dict
    duplicate_metadata: list = field(default_factory=list)
    chunks: list = field(default_factory=list)     # ChunkRef, file order
    metadata_index: list = field(default_factory=list)  # (offset, length, name)
    unchunked_messages: int = 0   # Message records outside chunks (not supported)

    def error(self, record: str, rule: str, value=None, hint=None) -> RecordingError:
        return RecordingError(self.path, record, rule, value, hint)


def _unfinished_hint(path: Path) -> str:
    return SALVAGE_HINT.format(path=path)


def _read_at(f, offset: int, n: int) -> bytes:
    # Check against the file size first: a damaged length must not make read() allocate it.
    if offset < 0 or n < 0 or offset + n > os.fstat(f.fileno()).st_size:
        raise Malformed(f"{n} bytes at byte {offset} run past the end of the file")
    f.seek(offset)
    data = f.read(n)
    if len(data) != n:
        raise Malformed(f"file ends at byte {offset + len(data)}, before {offset + n}")
    return data


def _parse_schema(body) -> tuple[int, tuple]:
    c = Cursor(body)
    sid = c.u16()
    name, encoding = c.string(), c.string()
    return sid, (name, encoding, bytes(c.blob()))


def _parse_channel(body) -> tuple[int, tuple]:
    c = Cursor(body)
    cid, sid = c.u16(), c.u16()
    topic, encoding = c.string(), c.string()
    return cid, (topic, encoding, sid, c.string_map())


def _parse_metadata(body) -> tuple[str, dict]:
    c = Cursor(body)
    return c.string(), c.string_map()


def _parse_header(body) -> str:
    return Cursor(body).string()


def _parse_chunk_index(body) -> ChunkRef:
    c = Cursor(body)
    start, end, offset, length = c.u64(), c.u64(), c.u64(), c.u64()
    n = c.u32()
    if n % 10:
        raise Malformed(f"chunk index message_index_offsets length {n} is not a multiple of 10")
    mi = {}
    for _ in range(n // 10):
        cid = c.u16()
        mi[cid] = c.u64()
        # message_index_length, compression, compressed and uncompressed size follow
    c.u64()
    compression = c.string()
    return ChunkRef(offset, length, start, end, compression, mi_offsets=mi)


def open_container(path) -> Container:
    """Open an intact (finished) recording: footer, summary, header and metadata.

    Raises
    ------
    RecordingError
        When the file is not an MCAP file, is truncated or unfinished (no footer or no
        summary: the message says how to salvage it), or its summary or data section
        fails its CRC.

    Notes
    -----
    The data section CRC (DataEnd) is checked over the whole data section in one
    sequential pass (zlib, about 4 GB/s), because it is the only check that covers the
    records outside chunks (header, metadata, message indexes); chunk contents are
    checked again against their own CRC whenever they are decompressed.
    """
    path = Path(path)
    hint = _unfinished_hint(path)
    with open(path, "rb") as f:
        st = os.fstat(f.fileno())
        con = Container(path, st.st_size, st.st_mtime_ns)
        size = st.st_size
        if f.read(len(MAGIC)) != MAGIC:
            raise con.error("file start", "not an MCAP file (the magic bytes are missing)")
        if path.name.endswith(".partial"):
            hint = "a .partial file is what a writer leaves when it does not finish; " + hint
        tail_len = FOOTER_RECORD_SIZE + len(MAGIC)
        if size < len(MAGIC) + tail_len:
            raise con.error("end of file", "the file is truncated: no footer", size, hint)
        tail = _read_at(f, size - tail_len, tail_len)
        if tail[-len(MAGIC):] != MAGIC or tail[0] != OP_FOOTER or \
                int.from_bytes(tail[1:9], "little") != FOOTER_RECORD_SIZE - 9:
            raise con.error("end of file", "the file is truncated or unfinished: no footer "
                            "record and closing magic", hint=hint)
        fc = Cursor(tail, 9)
        summary_start, _summary_offset_start, summary_crc = fc.u64(), fc.u64(), fc.u32()
        footer_pos = size - tail_len
        if summary_start == 0:
            raise con.error("footer", "the file has no summary section (chunk indexes)",
                            hint=hint)
        if not len(MAGIC) + DATA_END_RECORD_SIZE <= summary_start <= footer_pos:
            raise con.error("footer", "summary_start points outside the file", summary_start,
                            hint)
        summary = _read_at(f, summary_start, footer_pos + FOOTER_RECORD_SIZE - 4 -
                           summary_start)
        problem = check_crc(summary, summary_crc)
        if problem:
            raise con.error("summary section", problem, hint=hint)
        # DataEnd is the last record of the data section, right before the summary.
        data_end = _read_at(f, summary_start - DATA_END_RECORD_SIZE, DATA_END_RECORD_SIZE)
        if data_end[0] != OP_DATA_END or int.from_bytes(data_end[1:9], "little") != 4:
            raise con.error("data end", "no DataEnd record before the summary", hint=hint)
        data_crc = int.from_bytes(data_end[9:13], "little")
        if data_crc:
            actual = file_crc(f, 0, summary_start - DATA_END_RECORD_SIZE)
            if actual != data_crc:
                raise con.error("data section", f"CRC mismatch: stored {data_crc:#010x}, "
                                f"computed {actual:#010x}: the file is damaged", hint=hint)
        try:
            _read_summary(con, summary, len(summary) - (FOOTER_RECORD_SIZE - 4))
            _read_header_and_metadata(con, f, summary_start - DATA_END_RECORD_SIZE)
            if not con.chunks:
                _find_chunks(con, f, summary_start - DATA_END_RECORD_SIZE)
        except Malformed as exc:
            raise con.error("summary section", f"malformed record: {exc}", hint=hint) from None
    return con


def _read_summary(con: Container, buf: bytes, end: int) -> None:
    for opcode, start, stop in iter_records(buf, 0, end):
        body = memoryview(buf)[start:stop]
        if opcode == OP_SCHEMA:
            sid, schema = _parse_schema(body)
            con.schemas[sid] = schema
        elif opcode == OP_CHANNEL:
            cid, channel = _parse_channel(body)
            con.channels[cid] = channel
        elif opcode == OP_CHUNK_INDEX:
            con.chunks.append(_parse_chunk_index(body))
        elif opcode == OP_METADATA_INDEX:
            c = Cursor(body)
            offset, length = c.u64(), c.u64()
            con.metadata_index.append((offset, length, c.string()))
    con.chunks.sort(key=lambda ref: ref.offset)


def _find_chunks(con: Container, f, data_end_pos: int) -> None:
    """Locate the chunks of a file whose summary has no chunk index (another writer's):
    walk the top-level records of the data section, reading only the chunk headers."""
    pos = len(MAGIC)
    while pos < data_end_pos:
        head = _read_at(f, pos, 9)
        length = int.from_bytes(head[1:9], "little")
        if head[0] == OP_CHUNK:
            chunk = parse_chunk_header(_read_at(f, pos + 9, min(length, 64)))
            con.chunks.append(ChunkRef(pos, 9 + length, chunk.message_start_time,
                                       chunk.message_end_time, chunk.compression,
                                       mi_offsets={}))
        elif head[0] == OP_MESSAGE:
            con.unchunked_messages += 1
        pos += 9 + length


def _read_header_and_metadata(con: Container, f, data_end_pos: int) -> None:
    head = _read_at(f, len(MAGIC), 9)
    if head[0] != OP_HEADER:
        raise Malformed("the first record is not a Header")
    length = int.from_bytes(head[1:9], "little")
    con.header_profile = _parse_header(_read_at(f, len(MAGIC) + 9, length))
    if con.metadata_index:
        locations = [(offset, length) for offset, length, _ in con.metadata_index]
    else:
        # No metadata index (another writer): walk the top-level records, seeking over
        # chunk bodies.
        locations, pos = [], len(MAGIC)
        while pos < data_end_pos:
            head = _read_at(f, pos, 9)
            length = int.from_bytes(head[1:9], "little")
            if head[0] == OP_METADATA:
                locations.append((pos, 9 + length))
            pos += 9 + length
    for offset, length in locations:
        rec = _read_at(f, offset, length)
        if rec[0] != OP_METADATA:
            raise Malformed(f"metadata index points at byte {offset}, which is no Metadata")
        name, meta = _parse_metadata(memoryview(rec)[9:])
        if name in con.metadata:
            con.duplicate_metadata.append(name)
        else:
            con.metadata[name] = meta


# ---------------------------------------------------------------------------------------
# Static rules: what can be checked without decoding chunks
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Layout:
    session: dict | None
    points: dict | None
    racket: dict | None
    sensors: dict          # topic -> channel id
    events: dict           # topic -> channel id
    sensor_meta: dict      # topic -> metadata
    fs_text: str | None
    start_time_ns: int


def static_violations(con: Container) -> tuple[_Layout, list[Violation]]:
    """Check the metadata, channel and schema rules; return the parsed layout and the
    violations found."""
    out = rules.check_header_profile(con.header_profile)
    if con.unchunked_messages:
        out.append(Violation("data section", "messages must be in chunks (this reader does "
                             "not read messages outside chunks)", con.unchunked_messages))
    for name in con.duplicate_metadata:
        out.append(Violation(f"metadata {name!r}", "metadata records must not be repeated"))
    session = con.metadata.get("session")
    out += rules.check_session(session)
    points = None
    if "points" in con.metadata:
        points, problems = rules.parse_points(con.metadata["points"])
        out += problems
    racket = None
    if "racket" in con.metadata:
        racket, problems = rules.parse_racket(con.metadata["racket"])
        out += problems
    sensors, events, sensor_meta, encodings = {}, {}, {}, {}
    topics_seen = set()
    for cid, (topic, msg_enc, sid, meta) in sorted(con.channels.items()):
        if topic in topics_seen:
            out.append(Violation(f"channel {topic}", "topics must be unique"))
            continue
        topics_seen.add(topic)
        schema = con.schemas.get(sid)
        if schema is None:
            out.append(Violation(f"channel {topic}", "unknown schema: no schema record with "
                                 "the channel's schema id", sid))
            continue
        encodings[topic] = (msg_enc, schema[0], schema[1])
        if topic.startswith(SENSOR_TOPIC_PREFIX):
            if schema[0] != SCHEMA_NAME:
                out.append(Violation(f"channel {topic}", f"unknown schema: sensor channels "
                                     f"use {SCHEMA_NAME}", schema[0]))
                continue
            if schema[1] == "protobuf":
                problem = schema_defines_sample_block(schema[2])
                if problem:
                    out.append(Violation(f"schema {schema[0]}", f"unknown schema: {problem}"))
                    continue
            sensors[topic] = cid
            sensor_meta[topic] = dict(meta)
            out += rules.check_sensor_channel(topic, meta)
        elif topic in EVENT_TOPICS:
            events[topic] = cid
    out += rules.check_topics(encodings)
    out += rules.check_common_rate(sensor_meta)
    kind = session.get("kind") if session else None
    out += rules.check_hammer_points(kind, points, sensor_meta)
    rates = [m.get("sample_rate_hz", "") for m in sensor_meta.values()]
    fs_text = next((r for r in rates if (rules.parse_decimal(r) or 0) > 0), None)
    start = session.get("start_time_ns", "0") if session else "0"
    start_time_ns = int(start) if start.isascii() and start.isdigit() else 0
    layout = _Layout(session, points, racket, sensors, events, sensor_meta, fs_text,
                     start_time_ns)
    return layout, out


# ---------------------------------------------------------------------------------------
# Chunk access
# ---------------------------------------------------------------------------------------
class _ChunkLoader:
    """Decompresses chunks on demand, checks their CRC and keeps the last two."""

    def __init__(self, con: Container, f):
        self.con = con
        self.f = f
        self.cache: dict[int, bytes] = {}

    def record(self, ref: ChunkRef) -> str:
        return f"chunk at byte {ref.offset}"

    def data(self, ref: ChunkRef) -> bytes:
        if ref.data is not None:
            return ref.data
        if ref.offset in self.cache:
            return self.cache[ref.offset]
        try:
            raw = _read_at(self.f, ref.offset, ref.length)
            if raw[0] != OP_CHUNK or int.from_bytes(raw[1:9], "little") != ref.length - 9:
                raise Malformed("the chunk index does not point at a chunk record")
            body = memoryview(raw)[9:]
            head = parse_chunk_header(body)
            if head.data_pos + head.data_length != len(body):
                raise Malformed("chunk data length does not match the record length")
            data, _ = decompress(head.compression, body[head.data_pos:],
                                 head.uncompressed_size)
        except Malformed as exc:
            raise self.con.error(self.record(ref), f"damaged chunk: {exc}",
                                 hint=_unfinished_hint(self.con.path)) from None
        problem = check_crc(data, head.uncompressed_crc)
        if problem:
            raise self.con.error(self.record(ref), f"damaged chunk: {problem}",
                                 hint=_unfinished_hint(self.con.path))
        if len(self.cache) >= 2:
            self.cache.pop(next(iter(self.cache)))
        self.cache[ref.offset] = data
        return data

    def entries(self, ref: ChunkRef, channel_id: int) -> np.ndarray:
        """(log_time, offset) of the channel's messages in the chunk, as uint64 (n, 2)."""
        if ref.entries is not None:
            return ref.entries.get(channel_id, _NO_ENTRIES)
        if ref.mi_offsets:
            offset = ref.mi_offsets.get(channel_id)
            if offset is None:
                return _NO_ENTRIES
            try:
                head = _read_at(self.f, offset, 9)
                length = int.from_bytes(head[1:9], "little")
                if head[0] != OP_MESSAGE_INDEX or length > ref.length + 64 * 1024 * 1024:
                    raise Malformed("the chunk index does not point at a message index")
                c = Cursor(_read_at(self.f, offset + 9, length))
                if c.u16() != channel_id:
                    raise Malformed("the message index is for another channel")
                n = c.u32()
                if n % 16:
                    raise Malformed(f"message index length {n} is not a multiple of 16")
                raw = c.raw(n)
            except Malformed as exc:
                raise self.con.error(f"message index at byte {offset}", str(exc)) from None
            return np.frombuffer(raw, dtype="<u8").reshape(-1, 2)
        # No message indexes (another writer): find the channel's messages by walking the
        # decompressed chunk.
        data = self.data(ref)
        found = []
        try:
            for opcode, start, stop in iter_records(data):
                if opcode == OP_MESSAGE:
                    cid, _, log_time, _, _ = parse_message(data, start, stop)
                    if cid == channel_id:
                        found.append((log_time, start - 9))
        except Malformed as exc:
            raise self.con.error(self.record(ref), f"damaged chunk: {exc}") from None
        return np.array(found, dtype=np.uint64).reshape(-1, 2)

    def message(self, ref: ChunkRef, offset: int, channel_id: int, log_time: int):
        """The payload of the message at ``offset`` of the chunk, checked against its index."""
        data = self.data(ref)
        try:
            if offset + 9 > len(data) or data[offset] != OP_MESSAGE:
                raise Malformed(f"no message record at offset {offset}")
            length = int.from_bytes(data[offset + 1:offset + 9], "little")
            if offset + 9 + length > len(data):
                raise Malformed(f"message at offset {offset} runs past the chunk")
            cid, _, t, _, payload = parse_message(data, offset + 9, offset + 9 + length)
        except Malformed as exc:
            raise self.con.error(self.record(ref), f"damaged chunk: {exc}") from None
        if cid != channel_id or t != log_time:
            raise self.con.error(self.record(ref), "the message index does not match the "
                                 f"message at offset {offset}", (cid, t))
        return payload


# ---------------------------------------------------------------------------------------
# The Recording
# ---------------------------------------------------------------------------------------
class Recording:
    """One recording, opened by :func:`read`; the samples stay in the file until asked for.

    Attributes
    ----------
    path : pathlib.Path
    session : dict of str
        The ``session`` metadata record as stored.
    kind, racket_id : str
    synthetic : bool
    start_time_ns : int
    points : dict
        Point id -> ``{"x_mm": float, "y_mm": float, "label": str}`` (empty if no record).
    racket_properties : dict of float or None
    channels : dict
        Sensor topic -> channel metadata (dict of str).
    sensor_topics, event_topics : list of str
    fs_hz : float
        The common sample rate of the sensor channels (NaN if there are none).
    salvage_report : SalvageReport or None

    Notes
    -----
    Times are in seconds from ``start_time_ns``: sample ``n`` is at ``t_s = n / fs_hz``.
    Rules about the samples (log_time on the shared clock, no overlapping blocks, no NaN)
    and about the events are checked as the data is decoded: a query raises
    :class:`RecordingError` at the first block that breaks one. :func:`check` decodes
    everything and lists every violation.
    """

    def __init__(self, con: Container, layout: _Layout, salvage_report=None):
        self._con = con
        self._layout = layout
        self.path = con.path
        self.session = dict(layout.session)
        self.kind = self.session["kind"]
        self.racket_id = self.session["racket"]
        self.synthetic = self.session["synthetic"] == "true"
        self.start_time_ns = layout.start_time_ns
        self.points = {k: dict(v) for k, v in (layout.points or {}).items()}
        self.racket_properties = dict(layout.racket) if layout.racket is not None else None
        self.channels = {t: dict(m) for t, m in layout.sensor_meta.items()}
        self.sensor_topics = list(layout.sensors)
        self.event_topics = list(layout.events)
        self.fs_hz = float(layout.fs_text) if layout.fs_text else math.nan
        self.salvage_report = salvage_report
        self._n_samples: dict[str, int] = {}
        self._events: dict[str, list] = {}
        self._duration_s = None

    def __repr__(self) -> str:
        return (f"Recording({str(self.path)!r}, kind={self.kind!r}, racket={self.racket_id!r}, "
                f"sensors={self.sensor_topics}, fs_hz={self.fs_hz})")

    # -- names ---------------------------------------------------------------------------
    def _sensor(self, topic: str) -> tuple[str, int]:
        full = topic if topic.startswith("/") else SENSOR_TOPIC_PREFIX + topic
        if full not in self._layout.sensors:
            raise ValueError(f"{self.path}: no sensor channel {topic!r}; the sensors are "
                             f"{self.sensor_topics}")
        return full, self._layout.sensors[full]

    def _event(self, topic: str) -> tuple[str, int | None]:
        full = topic if topic.startswith("/") else f"/events/{topic}"
        if full not in EVENT_TOPICS:
            raise ValueError(f"{self.path}: event topic must be one of {list(EVENT_TOPICS)}, "
                             f"got {topic!r}")
        return full, self._layout.events.get(full)

    def full_scale(self, topic: str) -> float:
        """The channel's full scale, in its unit."""
        full, _ = self._sensor(topic)
        return float(self.channels[full]["full_scale"])

    # -- access --------------------------------------------------------------------------
    def _open(self):
        f = open(self.path, "rb")
        st = os.fstat(f.fileno())
        if (st.st_size, st.st_mtime_ns) != (self._con.size, self._con.mtime_ns):
            f.close()
            raise RecordingError(self.path, "file", "the file changed since it was opened")
        return f

    def _entries(self, loader: _ChunkLoader, channel_id: int, lo_ns, hi_ns):
        """Chunk refs and entries (log_time, chunk number, offset) of a channel's messages
        that may hold samples in [lo_ns, hi_ns), in log-time order."""
        parts = []
        for i, ref in enumerate(self._con.chunks):
            if hi_ns is not None and ref.start_ns >= hi_ns:
                continue
            if ref.mi_offsets and channel_id not in ref.mi_offsets:
                continue   # the chunk index says the chunk holds nothing of this channel
            if ref.entries is not None and channel_id not in ref.entries:
                continue
            e = loader.entries(ref, channel_id)
            if len(e):
                parts.append(np.column_stack([e[:, 0], np.full(len(e), i, np.uint64),
                                              e[:, 1]]))
        if not parts:
            return np.empty((0, 3), dtype=np.uint64)
        allv = np.concatenate(parts)
        allv = allv[np.lexsort((allv[:, 2], allv[:, 1], allv[:, 0]))]
        if lo_ns is not None:
            # Keep the last block that starts at or before lo_ns: it may reach into the span.
            i0 = max(int(np.searchsorted(allv[:, 0], lo_ns + rules.LOG_TIME_TOLERANCE_NS,
                                         side="right")) - 1, 0)
            allv = allv[i0:]
        if hi_ns is not None:
            allv = allv[allv[:, 0] < hi_ns + rules.LOG_TIME_TOLERANCE_NS]
        return allv

    def _sample_bounds(self, start_s, end_s) -> tuple[int | None, int | None]:
        """First sample index with t_s >= start_s and first with t_s >= end_s."""
        def first_at_or_after(t):
            n = max(int(math.ceil(t * self.fs_hz)), 0)
            while n > 0 and (n - 1) / self.fs_hz >= t:
                n -= 1
            while n / self.fs_hz < t:
                n += 1
            return n
        lo = first_at_or_after(start_s) if start_s is not None else None
        hi = first_at_or_after(end_s) if end_s is not None else None
        return lo, hi

    def _blocks(self, topic: str, start_s=None, end_s=None):
        """Yield (first_sample, samples view) of the channel within the span, checked."""
        full, cid = self._sensor(topic)
        fs_text = self._layout.sensor_meta[full]["sample_rate_hz"]
        lo, hi = self._sample_bounds(start_s, end_s)
        start = self.start_time_ns
        lo_ns = rules.clock_ns(start, lo, fs_text) if lo is not None else None
        hi_ns = rules.clock_ns(start, hi, fs_text) if hi is not None else None
        if lo is not None and hi is not None and hi <= lo:
            return
        with self._open() as f:
            loader = _ChunkLoader(self._con, f)
            entries = self._entries(loader, cid, lo_ns, hi_ns)
            previous_end = None
            for log_time, chunk_i, offset in entries.tolist():
                ref = self._con.chunks[chunk_i]
                payload = loader.message(ref, offset, cid, log_time)
                try:
                    first, samples = decode_block(payload)
                except DecodeError as exc:
                    raise self._con.error(f"message on {full} at log_time {log_time}",
                                          f"not a valid {SCHEMA_NAME} ({exc})") from None
                problems = rules.check_block(full, log_time, first, samples,
                                             rules.clock_ns(start, first, fs_text),
                                             previous_end)
                if problems:
                    raise problems[0].error(self.path)
                previous_end = first + len(samples)
                if lo is not None and first < lo:
                    samples = samples[lo - first:]
                    first = lo
                if hi is not None and first + len(samples) > hi:
                    samples = samples[:max(hi - first, 0)]
                if len(samples):
                    yield first, samples

    def iter_blocks(self, topic: str, start_s=None, end_s=None):
        """Iterate over a channel block by block (memory stays flat).

        Parameters
        ----------
        topic : str
            ``"/daq/grip"`` or ``"grip"``.
        start_s, end_s : float, optional
            Only samples with ``start_s <= t_s < end_s`` (blocks are cut to the span).

        Yields
        ------
        (int, numpy.ndarray)
            ``first_sample`` and the block's float32 samples (a new array).
        """
        for first, samples in self._blocks(topic, start_s, end_s):
            yield first, samples.copy()

    def samples(self, topic: str, start_s=None, end_s=None) -> tuple[np.ndarray, np.ndarray]:
        """A channel's samples and their times, whole or for ``start_s <= t_s < end_s``.

        Returns
        -------
        (t_s, values)
            float64 seconds from ``start_time_ns`` (``n / fs_hz``; gaps in the recording
            show as jumps in ``t_s``) and float32 values in the channel's unit.
        """
        firsts, blocks = [], []
        for first, samples in self._blocks(topic, start_s, end_s):
            firsts.append(first)
            blocks.append(samples)
        if not blocks:
            return np.empty(0), np.empty(0, dtype=np.float32)
        values = np.concatenate(blocks)
        lengths = np.array([len(b) for b in blocks])
        starts = np.array(firsts)
        if np.all(starts[1:] == starts[:-1] + lengths[:-1]):
            # contiguous: one float64 ramp, divided in place (exactly n / fs_hz)
            t_s = np.arange(starts[0], starts[0] + len(values), dtype=np.float64)
        else:
            # n = first of the sample's block + position within the block
            block_of = np.repeat(np.arange(len(blocks)), lengths)
            offsets = np.concatenate([[0], np.cumsum(lengths)[:-1]])
            t_s = (starts[block_of] + (np.arange(len(values)) - offsets[block_of])).astype(
                np.float64)
        t_s /= self.fs_hz
        return t_s, values

    def n_samples(self, topic: str) -> int:
        """How many samples the channel holds (gaps not counted)."""
        full, _ = self._sensor(topic)
        if self._n_samples.get(full) is None:
            self._n_samples[full] = sum(len(b) for _, b in self._blocks(full))
        return self._n_samples[full]

    @property
    def duration_s(self) -> float:
        """Time from sample 0 to the end of the last block of any sensor channel."""
        if self._duration_s is None:
            end = 0
            with self._open() as f:
                loader = _ChunkLoader(self._con, f)
                for topic, cid in self._layout.sensors.items():
                    entries = self._entries(loader, cid, None, None)
                    if len(entries):
                        lo_ns = int(entries[-1, 0]) - self.start_time_ns
                        last_s = max(lo_ns / 1e9, 0.0)
                        for first, samples in self._blocks(topic, start_s=last_s):
                            end = max(end, first + len(samples))
            self._duration_s = end / self.fs_hz if end else 0.0
        return self._duration_s

    def events(self, topic: str) -> list[tuple[float, dict]]:
        """The events of ``topic`` ("/events/point" or "point"...) as (t_s, payload)."""
        full, cid = self._event(topic)
        if cid is None:
            return []
        if full not in self._events:
            out = []
            with self._open() as f:
                loader = _ChunkLoader(self._con, f)
                for log_time, chunk_i, offset in self._entries(loader, cid, None,
                                                               None).tolist():
                    payload = loader.message(self._con.chunks[chunk_i], offset, cid, log_time)
                    obj, problems = rules.parse_event(full, payload, self._layout.points)
                    if problems:
                        v = problems[0]
                        raise RecordingError(self.path, f"{v.record} at log_time {log_time}",
                                             v.rule, v.value)
                    out.append(((log_time - self.start_time_ns) / 1e9, obj))
            self._events[full] = out
        return [(t, dict(obj)) for t, obj in self._events[full]]


def read(path, *, salvage: bool = False) -> Recording:
    """Open a recording of format ``wristshock-daq/1``.

    Parameters
    ----------
    path : str or os.PathLike
    salvage : bool
        Read a truncated, unfinished or damaged file: every intact chunk is recovered in
        order (and what decodes of a cut last chunk); ``salvage_report`` says what was lost.

    Raises
    ------
    RecordingError
        The file breaks a rule of the format (the message names the file, the record and
        the rule), or is truncated/unfinished/damaged and ``salvage`` is False.

    Notes
    -----
    Opening reads the footer, the summary (CRC-checked), the header and the metadata
    records, and checks the data section CRC; it decodes no chunk. Samples are decoded on
    demand, only from the chunks whose index says they hold the channel and time span.
    """
    if salvage:
        from recordings.salvage import salvage_container

        con, report = salvage_container(path)
        if not con.chunks:
            raise RecordingError(con.path, "file", "nothing to salvage: no intact chunk "
                                 "was found", "; ".join(report.describe()))
    else:
        con, report = open_container(path), None
    layout, problems = static_violations(con)
    if problems:
        raise problems[0].error(con.path)
    return Recording(con, layout, report)


def _blocks_violations(rec: Recording, limit: int) -> list[Violation]:
    out = []
    for topic in rec.sensor_topics:
        full, cid = rec._sensor(topic)
        fs_text = rec._layout.sensor_meta[full].get("sample_rate_hz", "")
        if not (rules.parse_decimal(fs_text) or 0) > 0:
            continue    # already reported; without a rate there is no clock to check
        try:
            with rec._open() as f:
                loader = _ChunkLoader(rec._con, f)
                previous_end = None
                for log_time, chunk_i, offset in rec._entries(loader, cid, None,
                                                              None).tolist():
                    payload = loader.message(rec._con.chunks[chunk_i], offset, cid, log_time)
                    try:
                        first, samples = decode_block(payload)
                    except DecodeError as exc:
                        out.append(Violation(f"message on {full} at log_time {log_time}",
                                             f"not a valid {SCHEMA_NAME} ({exc})"))
                        continue
                    out += rules.check_block(full, log_time, first, samples,
                                             rules.clock_ns(rec.start_time_ns, first, fs_text),
                                             previous_end)
                    previous_end = max(previous_end or 0, first + len(samples))
                    if len(out) >= limit:
                        return out
        except RecordingError as exc:
            out.append(Violation(exc.record, exc.rule, exc.value))
    for topic in rec.event_topics:
        try:
            rec.events(topic)
        except RecordingError as exc:
            out.append(Violation(exc.record, exc.rule, exc.value))
    return out


def check(path, *, limit: int = 100) -> list[str]:
    """Check a file against ``wristshock-daq/1`` and list every broken rule.

    Parameters
    ----------
    path : str or os.PathLike
    limit : int
        Stop looking for sample-block violations after this many (they are listed once per
        channel and rule, with a count).

    Returns
    -------
    list of str
        One line per broken rule (``record: rule (got value)``); empty if the file conforms.

    Notes
    -----
    Unlike :func:`read`, which raises at the first broken rule, this decodes every block
    and event. A file that cannot be opened at all (truncated, damaged) gives one line.
    """
    try:
        con = open_container(path)
    except RecordingError as exc:
        return [Violation(exc.record, exc.rule if not exc.hint else f"{exc.rule}; {exc.hint}",
                          exc.value).describe()]
    layout, problems = static_violations(con)
    lines = [p.describe() for p in problems]
    if layout.session is not None and {"kind", "racket", "synthetic"} <= set(layout.session):
        rec = Recording(con, layout)
        # One line per channel and rule: the first message that breaks it, and a count.
        grouped: dict[tuple, list] = {}
        for v in _blocks_violations(rec, limit):
            key = (v.record.split(" at log_time")[0], v.rule)
            grouped.setdefault(key, []).append(v)
        for found in grouped.values():
            line = found[0].describe()
            if len(found) > 1:
                line += f" (and {len(found) - 1} more messages)"
            lines.append(line)
    return lines
