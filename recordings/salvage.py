"""Salvage: read what is intact in a truncated, unfinished or damaged recording.

The scan walks the file record by record (opcode byte, uint64 length, body) from the
start, without trusting the summary, and recovers every chunk whose data decompresses and
matches its CRC, in file order, plus the complete messages that decode from a cut last
chunk. A chunk that fails is skipped with its reason; after a record whose length field
is garbage, the scan looks for the next plausible chunk header and goes on from there.
The input is opened read-only (``mmap.ACCESS_READ``) and never written.
"""

from __future__ import annotations

import heapq
import mmap
import os
import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from google.protobuf.message import DecodeError

from recordings._container import (
    FOOTER_RECORD_SIZE,
    KNOWN_OPCODES,
    MAGIC,
    OP_CHANNEL,
    OP_CHUNK,
    OP_DATA_END,
    OP_FOOTER,
    OP_HEADER,
    OP_MESSAGE,
    OP_METADATA,
    OP_SCHEMA,
    Malformed,
    check_crc,
    crc32,
    decompress,
    iter_records,
    parse_channel,
    parse_chunk_header,
    parse_header,
    parse_message,
    parse_metadata,
    parse_schema,
)
from recordings.errors import RecordingError
from recordings.index import ChunkRef, Container
from recordings.rules import clock_ns
from recordings.schema import SENSOR_TOPIC_PREFIX, decode_block
from recordings.writer import Writer

_COMPRESSIONS = ("", "zstd", "lz4")


@dataclass(frozen=True)
class SalvageReport:
    """What a salvage read recovered and what it lost.

    Attributes
    ----------
    path : str
        The input file.
    bytes_total : int
        Size of the input.
    bytes_lost : int
        Bytes of the input that belong to no intact record: skipped chunks, garbage, a cut
        record at the end (a cut chunk counts whole, even when messages were recovered
        from it).
    chunks_recovered : int
        Intact chunks (CRC checked) recovered.
    chunks_skipped : tuple of (int, str)
        Byte offset and reason of every chunk or byte range that was skipped.
    span_lost_s : dict
        Sensor topic -> tuple of ``(start_s, end_s)`` spans with no recovered samples where
        data was lost; ``end_s`` is None when the end is unknown (the file was cut and
        nothing says how much more was recorded).
    messages_from_cut_chunk : int
        Messages recovered from a cut last chunk (their CRC cannot be checked).
    had_summary : bool
        Whether the file ended with an intact footer and summary (it was finished).
    notes : tuple of str
        Other findings (data section CRC mismatch, missing magic ...).
    """

    path: str
    bytes_total: int
    bytes_lost: int
    chunks_recovered: int
    chunks_skipped: tuple = ()
    span_lost_s: dict = field(default_factory=dict)
    messages_from_cut_chunk: int = 0
    had_summary: bool = False
    notes: tuple = ()

    @property
    def lost_anything(self) -> bool:
        """True if any byte, chunk or time span was lost."""
        return bool(self.bytes_lost or self.chunks_skipped or self.span_lost_s)

    def describe(self) -> list[str]:
        """Human-readable lines for the command line."""
        lines = [f"{self.path}: {self.bytes_total} bytes, {self.bytes_lost} lost; "
                 f"{self.chunks_recovered} intact chunks recovered, "
                 f"{len(self.chunks_skipped)} skipped"]
        if not self.had_summary:
            lines.append("the file had no summary (it was truncated or never finished)")
        if self.messages_from_cut_chunk:
            lines.append(f"{self.messages_from_cut_chunk} messages recovered from the cut "
                         "last chunk (not CRC-checked: the chunk is incomplete)")
        for offset, reason in self.chunks_skipped:
            lines.append(f"skipped at byte {offset}: {reason}")
        for topic, spans in self.span_lost_s.items():
            text = ", ".join(f"{a:.6f} s to " + (f"{b:.6f} s" if b is not None else
                                                 "the end (unknown)") for a, b in spans)
            lines.append(f"lost on {topic}: {text}")
        lines.extend(self.notes)
        if not self.lost_anything:
            lines.append("nothing was lost")
        return lines


def _plausible_chunk(buf, pos: int, size: int) -> bool:
    if pos + 9 + 40 > size or buf[pos] != OP_CHUNK:
        return False
    length = struct.unpack_from("<Q", buf, pos + 1)[0]
    if length > size - pos - 9:
        return False
    try:
        head = parse_chunk_header(memoryview(buf)[pos + 9:pos + 9 + min(length, 64)])
    except Malformed:
        return False
    return head.compression in _COMPRESSIONS and head.data_pos + head.data_length == length \
        and head.message_start_time <= head.message_end_time


def _resync(buf, pos: int, size: int) -> int | None:
    """Offset of the next plausible chunk record after ``pos``, or None."""
    q = pos + 1
    while True:
        q = buf.find(b"\x06", q)
        if q < 0:
            return None
        if _plausible_chunk(buf, q, size):
            return q
        q += 1


class _Scan:
    """State of one salvage scan."""

    def __init__(self, path: Path, buf, size: int):
        self.path = path
        self.buf = buf
        self.size = size
        self.con = Container(path, size, os.stat(path).st_mtime_ns)
        self.skipped: list[tuple[int, str]] = []
        self.lost_regions: list[tuple[int, int, int | None]] = []  # file start, stop, end_ns
        self.bytes_lost = 0
        self.recovered = 0
        self.from_cut = 0
        self.had_summary = False
        self.notes: list[str] = []
        self.ends_finished = False
        # per recovered chunk: channel id -> (min first_sample, max end sample)
        self.extent: dict[int, dict[int, tuple[int, int]]] = {}

    def lose(self, start: int, stop: int, reason: str, end_ns=None) -> None:
        self.skipped.append((start, reason))
        self.bytes_lost += stop - start
        self.lost_regions.append((start, stop, end_ns))

    def add_schema(self, body) -> None:
        sid, schema = parse_schema(body)
        self.con.schemas.setdefault(sid, schema)

    def add_channel(self, body) -> None:
        cid, channel = parse_channel(body)
        self.con.channels.setdefault(cid, channel)

    def chunk_records(self, ref: ChunkRef, data: bytes, complete: bool) -> int:
        """Index the records of decompressed chunk data; returns the messages found."""
        entries: dict[int, list] = {}
        extent: dict[int, tuple[int, int]] = {}
        count = 0
        try:
            for opcode, start, stop in iter_records(data):
                body = memoryview(data)[start:stop]
                if opcode == OP_SCHEMA:
                    self.add_schema(body)
                elif opcode == OP_CHANNEL:
                    self.add_channel(body)
                elif opcode == OP_MESSAGE:
                    cid, _, log_time, _, payload = parse_message(data, start, stop)
                    entries.setdefault(cid, []).append((log_time, start - 9))
                    count += 1
                    span = self._block_span(cid, payload)
                    if span is not None:
                        lo, hi = extent.get(cid, span)
                        extent[cid] = (min(lo, span[0]), max(hi, span[1]))
        except Malformed:
            if complete:
                raise
            # a cut chunk ends inside a record: keep the complete ones before it
        ref.entries = {cid: np.array(e, dtype=np.uint64).reshape(-1, 2)
                       for cid, e in entries.items()}
        self.extent[ref.offset] = extent
        return count

    @staticmethod
    def _block_span(cid: int, payload) -> tuple[int, int] | None:
        # The channel may not be known yet (a finished file repeats its Channel records in
        # the summary, after the chunks): try every message as a SampleBlock and keep the
        # spans of sensor channels only, once the scan is over.
        try:
            first, samples = decode_block(payload)
        except DecodeError:
            return None   # an event, or a bad block that the reader reports when read
        return first, first + len(samples)

    def chunk(self, pos: int, length: int, cut: bool) -> None:
        body_end = min(pos + 9 + length, self.size)
        body = memoryview(self.buf)[pos + 9:body_end]
        try:
            head = parse_chunk_header(body)
        except Malformed as exc:
            self.lose(pos, body_end, f"chunk header does not parse ({exc})")
            return
        ref = ChunkRef(pos, 9 + length, head.message_start_time, head.message_end_time,
                       head.compression)
        if not cut:
            if head.data_pos + head.data_length != length:
                self.lose(pos, body_end, "chunk data length does not match its record",
                          head.message_end_time)
                return
            try:
                data, _ = decompress(head.compression, body[head.data_pos:],
                                     head.uncompressed_size)
                problem = check_crc(data, head.uncompressed_crc)
                if problem:
                    raise Malformed(problem)
                self.chunk_records(ref, data, complete=True)
            except Malformed as exc:
                self.lose(pos, body_end, f"damaged chunk: {exc}", head.message_end_time)
                return
            self.con.chunks.append(ref)
            self.recovered += 1
            return
        # A cut last chunk: keep what decodes.
        reason = (f"cut chunk ({body_end - pos} of {9 + length} bytes in the file, "
                  f"compression {head.compression or 'none'!r})")
        if head.compression not in _COMPRESSIONS:
            self.lose(pos, body_end, reason, head.message_end_time)
            return
        data_bytes = body[head.data_pos:] if head.data_pos <= len(body) else b""
        data, _ = decompress(head.compression, data_bytes, head.uncompressed_size,
                             partial=True)
        ref.data = data
        n = self.chunk_records(ref, data, complete=False)
        self.lose(pos, body_end, reason + f": {n} complete messages recovered",
                  head.message_end_time)
        if n:
            self.con.chunks.append(ref)
            self.from_cut = n

    def run(self) -> None:
        buf, size = self.buf, self.size
        # A file that ends with a footer and the magic was finished: a chunk that runs past
        # its end has a damaged length field, it was not cut, and its bytes are not to be
        # trusted as a cut chunk's would be.
        tail = bytes(buf[max(0, size - len(MAGIC) - FOOTER_RECORD_SIZE):])
        self.ends_finished = len(tail) == len(MAGIC) + FOOTER_RECORD_SIZE and tail.endswith(MAGIC) and \
            tail[0] == OP_FOOTER
        if size < len(MAGIC) or bytes(buf[:len(MAGIC)]) != MAGIC:
            self.notes.append("the file does not start with the MCAP magic bytes")
        pos = len(MAGIC)
        while pos < size:
            if pos + 9 > size:
                self.lose(pos, size, "cut record header at the end of the file")
                return
            opcode = buf[pos]
            length = struct.unpack_from("<Q", buf, pos + 1)[0]
            fits = length <= size - pos - 9
            nxt = None
            if opcode not in KNOWN_OPCODES or not fits:
                nxt = _resync(buf, pos, size)
            if opcode == OP_CHUNK and not fits and nxt is None and not self.ends_finished \
                    and _plausible_cut_chunk(buf, pos, size):
                # nothing intact follows: the file was cut inside this chunk
                self.chunk(pos, length, cut=True)
                return
            if opcode not in KNOWN_OPCODES or not fits:
                what = f"unknown record (opcode {opcode:#04x})" if opcode not in \
                    KNOWN_OPCODES else f"record (opcode {opcode:#04x}) longer than the file"
                if nxt is None:
                    self.lose(pos, size, f"{what}: the rest of the file is unreadable")
                    return
                self.lose(pos, nxt, f"{what}: skipped to the next chunk at byte {nxt}")
                pos = nxt
                continue
            body = memoryview(buf)[pos + 9:pos + 9 + length]
            try:
                if opcode == OP_HEADER:
                    self.con.header_profile = parse_header(body)
                elif opcode == OP_METADATA:
                    name, meta = parse_metadata(body)
                    if name in self.con.metadata:
                        self.con.duplicate_metadata.append(name)
                    else:
                        self.con.metadata[name] = meta
                elif opcode == OP_SCHEMA:
                    self.add_schema(body)
                elif opcode == OP_CHANNEL:
                    self.add_channel(body)
                elif opcode == OP_CHUNK:
                    self.chunk(pos, length, cut=False)
                elif opcode == OP_DATA_END:
                    self.data_end(pos, body)
                elif opcode == OP_FOOTER:
                    end = pos + 9 + length + len(MAGIC)
                    self.had_summary = end <= size and bytes(buf[end - len(MAGIC):end]) == MAGIC
                    if self.had_summary and end < size:
                        self.notes.append(
                            f"{size - end} stray byte{'s' if size - end != 1 else ''} after "
                            f"the closing magic at byte {end} were not read: the recording "
                            "itself was complete, something was appended after it")
                    return
            except Malformed as exc:
                self.lose(pos, pos + 9 + length, f"record (opcode {opcode:#04x}) does not "
                          f"parse ({exc})")
            pos += 9 + length

    def data_end(self, pos: int, body) -> None:
        if len(body) >= 4:
            stored = struct.unpack_from("<I", body, 0)[0]
            with memoryview(self.buf) as view:
                actual = crc32(view[:pos])
            if stored and stored != actual:
                self.notes.append("the data section CRC does not match: records outside "
                                  "chunks (metadata, indexes) may be damaged; chunks were "
                                  "checked one by one")

    def spans_lost(self, fs_by_cid: dict, start_time_ns: int) -> dict:
        """Sensor topic -> lost spans, from the extents of the chunks around each loss."""
        out: dict[str, list] = {}
        offsets = [ref.offset for ref in self.con.chunks]
        for cid, fs_hz in fs_by_cid.items():
            topic = self.con.channels[cid][0]
            spans = []
            for start, stop, end_ns in self.lost_regions:
                before = [self.extent[o][cid][1] for o in offsets
                          if o < start and cid in self.extent.get(o, {})]
                after = [self.extent[o][cid][0] for o in offsets
                         if o >= stop and cid in self.extent.get(o, {})]
                # a cut chunk's recovered messages sit in the lost region itself
                inside = [self.extent[o][cid][1] for o in offsets
                          if start <= o < stop and cid in self.extent.get(o, {})]
                prev_end = max(before + inside, default=0)
                if after:
                    next_start = min(after)
                    if next_start > prev_end:
                        spans.append((prev_end / fs_hz, next_start / fs_hz))
                elif end_ns is not None and stop < self.size:
                    end_s = (end_ns - start_time_ns) / 1e9
                    spans.append((prev_end / fs_hz, max(end_s, prev_end / fs_hz)))
                else:
                    spans.append((prev_end / fs_hz, None))
            if spans:
                out[topic] = tuple(_merge(spans))
        return out


def _plausible_cut_chunk(buf, pos: int, size: int) -> bool:
    # A chunk that runs past the end: its header must at least parse to a known compression.
    try:
        head = parse_chunk_header(memoryview(buf)[pos + 9:min(size, pos + 9 + 64)])
    except Malformed:
        return False
    return head.compression in _COMPRESSIONS


def _merge(spans):
    spans = sorted(spans, key=lambda s: s[0])
    out = [list(spans[0])]
    for a, b in spans[1:]:
        last = out[-1]
        if last[1] is None:
            continue
        if a <= last[1]:
            last[1] = None if b is None else max(last[1], b)
        else:
            out.append([a, b])
    return [tuple(s) for s in out]


def salvage_container(path) -> tuple[Container, SalvageReport]:
    """Scan a file for its intact content (see the module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        The damaged, truncated or unfinished recording; it is opened read-only.

    Returns
    -------
    container : Container
        What was recovered: the schemas, channels and metadata found, and the intact chunks
        in file order (with a cut last chunk's decoded prefix in its ``data``), their
        messages listed in each chunk's ``entries``.
    report : SalvageReport
        What was recovered and what was lost.

    Raises
    ------
    RecordingError
        If nothing usable can be found (an empty file, not an MCAP file).
    """
    path = Path(path)
    with open(path, "rb") as f:
        size = os.fstat(f.fileno()).st_size
        if size == 0:
            raise RecordingError(path, "file", "the file is empty: nothing to salvage")
        with mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as buf:
            scan = _Scan(path, buf, size)
            scan.run()
            # the mmap must not stay referenced by memoryviews when it closes
            for ref in scan.con.chunks:
                if ref.data is not None:
                    ref.data = bytes(ref.data)
    if scan.notes and not scan.con.metadata and not scan.con.chunks:
        raise RecordingError(path, "file", "not an MCAP recording: nothing to salvage")
    session = scan.con.metadata.get("session", {})
    start = session.get("start_time_ns", "0")
    start_time_ns = int(start) if start.isascii() and start.isdigit() else 0
    fs_by_cid = {}
    for cid, (topic, _, _, meta) in scan.con.channels.items():
        if topic.startswith(SENSOR_TOPIC_PREFIX):
            try:
                fs_by_cid[cid] = float(meta.get("sample_rate_hz", ""))
            except ValueError:
                continue
    report = SalvageReport(
        path=str(path), bytes_total=size, bytes_lost=scan.bytes_lost,
        chunks_recovered=scan.recovered, chunks_skipped=tuple(scan.skipped),
        span_lost_s=scan.spans_lost(fs_by_cid, start_time_ns),
        messages_from_cut_chunk=scan.from_cut, had_summary=scan.had_summary,
        notes=tuple(scan.notes))
    return scan.con, report


def write_recording(rec, path, *, compression: str = "zstd", chunk_seconds: float = 1.0):
    """Write the content of a :class:`~recordings.Recording` to a new, finished file.

    Used by ``wristshock recordings salvage`` to turn what a salvage read recovered into a
    valid recording. Metadata, channel metadata, blocks (with their boundaries) and events
    are copied as they are; blocks and events are merged in log-time order and streamed,
    so memory stays flat.

    Parameters
    ----------
    rec : Recording
        The recording to copy, typically one read with ``salvage=True``.
    path : path-like
        The output; it must not be the recording's own file.
    compression : {"zstd", "lz4", "none"}, optional
        The chunks' compression, ``zstd`` by default.
    chunk_seconds : float, optional
        The most data time a chunk spans, in seconds (1.0 by default; see
        :class:`~recordings.Writer`).

    Raises
    ------
    ValueError
        When ``path`` is the recording's own file, or when the writer refuses what ``rec``
        holds that the reader reads (a point off the racket, an impossible stroke).
    RecordingError
        When a block or an event of ``rec`` breaks a rule as it is read.
    """
    out = Path(path)
    if out.resolve() == Path(rec.path).resolve():
        raise ValueError(f"output {out} is the input file: salvage never writes its input")
    session = dict(rec.session)
    base = {k: session.pop(k) for k in ("profile", "kind", "racket", "start_time_ns",
                                        "created", "synthetic")}
    generator = session.pop("generator", None)
    with Writer(out, kind=base["kind"], racket=base["racket"],
                start_time_ns=rec.start_time_ns, created=base["created"],
                synthetic=base["synthetic"] == "true", generator=generator,
                extra_session=session, points=rec.points if rec.points_record else None,
                racket_properties=rec.racket_properties,
                compression=compression, chunk_seconds=chunk_seconds) as w:
        known = ("quantity", "unit", "sample_rate_hz", "full_scale", "point", "direction",
                 "sensor", "sensitivity")
        streams = []
        for topic, meta in rec.channels.items():
            name = topic[len(SENSOR_TOPIC_PREFIX):]
            w.add_sensor(name, quantity=meta["quantity"], unit=meta["unit"],
                         sample_rate_hz=meta["sample_rate_hz"], full_scale=meta["full_scale"],
                         point=meta["point"], direction=meta.get("direction"),
                         sensor=meta.get("sensor"), sensitivity=meta.get("sensitivity"),
                         extra_metadata={k: v for k, v in meta.items() if k not in known})
            streams.append(_block_stream(rec, topic, name, meta["sample_rate_hz"]))
        for topic in rec.event_topics:
            streams.append(_event_stream(rec, topic))
        for _, what, name, a, b in heapq.merge(*streams, key=lambda item: item[:2]):
            if what == 0:
                w.write_samples(name, a, b)
            else:
                w.write_event(name, a, b)


def _block_stream(rec, topic: str, name: str, fs_text: str):
    """(log_time, 0, sensor name, first_sample, samples) of a channel's blocks."""
    for first, block in rec.iter_blocks(topic):
        yield clock_ns(rec.start_time_ns, first, fs_text), 0, name, first, block


def _event_stream(rec, topic: str):
    """(log_time, 1, event kind, t_s, payload) of an event topic."""
    kind = topic.rsplit("/", 1)[1]
    for t_s, payload in rec.events(topic):
        yield rec.start_time_ns + round(t_s * 1e9), 1, kind, t_s, payload
