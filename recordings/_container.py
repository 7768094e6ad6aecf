"""Low-level MCAP record handling for the index, the chunk reader and the salvage scan.

The mcap library parses records through ``ReadDataStream`` with a copy per field and, for a
chunk, materializes every record inside it; for sample data that is the bottleneck and it
gives no control over bounds. These helpers parse records straight from ``bytes`` /
``memoryview`` with ``struct.unpack_from``, bounds-checked, and raise :class:`Malformed`
(turned into a :class:`~recordings.errors.RecordingError` by the caller, who knows the
file) instead of ``struct.error``/``IndexError`` on damaged input.

Notes
-----
Layouts follow the MCAP specification (https://mcap.dev/spec): every record is an opcode
byte, a uint64 little-endian length and that many bytes; strings and byte arrays are
prefixed with a uint32 length, maps with a uint32 byte length.
"""

from __future__ import annotations

import io
import mmap
import struct
import threading
from dataclasses import dataclass
from typing import NamedTuple

import lz4.frame
import zstandard
from isal import isal_zlib

# CRC-32 (the zlib/ISO-HDLC polynomial MCAP uses) by ISA-L: the same function as
# ``zlib.crc32`` (a test compares them), about four times as fast, and the CRCs of every
# chunk and of the data section are on the reading path of every sample.
crc32 = isal_zlib.crc32

MAGIC = b"\x89MCAP0\r\n"
OP_HEADER, OP_FOOTER, OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06
OP_MESSAGE_INDEX, OP_CHUNK_INDEX, OP_ATTACHMENT, OP_ATTACHMENT_INDEX = 0x07, 0x08, 0x09, 0x0A
OP_STATISTICS, OP_METADATA, OP_METADATA_INDEX, OP_SUMMARY_OFFSET = 0x0B, 0x0C, 0x0D, 0x0E
OP_DATA_END = 0x0F
KNOWN_OPCODES = frozenset(range(0x01, 0x10))
FOOTER_RECORD_SIZE = 1 + 8 + 8 + 8 + 4
DATA_END_RECORD_SIZE = 1 + 8 + 4
MESSAGE_HEADER_SIZE = 2 + 4 + 8 + 8
# Decompressed chunks are read in pieces of at most this size, so that a damaged size field
# cannot make the reader allocate more than the data really expands to.
_PIECE = 16 * 1024 * 1024
_ONE_SHOT_LIMIT = 256 * 1024 * 1024
_THREAD = threading.local()


class Malformed(Exception):
    """A record does not parse: ``str()`` says what is wrong."""


class Cursor:
    """Bounds-checked little-endian reads from a buffer, starting at ``pos``."""

    __slots__ = ("buf", "pos", "end")

    def __init__(self, buf, pos: int = 0, end: int | None = None):
        self.buf = buf
        self.pos = pos
        self.end = len(buf) if end is None else end

    def _take(self, n: int) -> int:
        if n < 0 or self.pos + n > self.end:
            raise Malformed(f"field of {n} bytes runs past the end of its record")
        pos = self.pos
        self.pos += n
        return pos

    def u16(self) -> int:
        return struct.unpack_from("<H", self.buf, self._take(2))[0]

    def u32(self) -> int:
        return struct.unpack_from("<I", self.buf, self._take(4))[0]

    def u64(self) -> int:
        return struct.unpack_from("<Q", self.buf, self._take(8))[0]

    def raw(self, n: int):
        pos = self._take(n)
        return self.buf[pos:pos + n]

    def string(self) -> str:
        try:
            return bytes(self.raw(self.u32())).decode("utf-8")
        except UnicodeDecodeError as exc:
            raise Malformed(f"string is not UTF-8 ({exc})") from None

    def blob(self):
        return self.raw(self.u32())

    def string_map(self) -> dict:
        n = self.u32()
        stop = self._take(n) + n
        sub = Cursor(self.buf, stop - n, stop)
        out = {}
        while sub.pos < stop:
            key = sub.string()
            out[key] = sub.string()
        return out


@dataclass(frozen=True)
class ChunkHeader:
    """The fields of a Chunk record before its data; ``data_pos`` is relative to the body."""

    message_start_time: int
    message_end_time: int
    uncompressed_size: int
    uncompressed_crc: int
    compression: str
    data_length: int
    data_pos: int


def parse_chunk_header(body) -> ChunkHeader:
    """Parse a Chunk record body up to its data (the data may be cut)."""
    c = Cursor(body)
    start, end, usize, crc = c.u64(), c.u64(), c.u64(), c.u32()
    compression = c.string()
    data_length = c.u64()
    return ChunkHeader(start, end, usize, crc, compression, data_length, c.pos)


def parse_schema(body) -> tuple[int, tuple]:
    """Schema record body -> ``(id, (name, encoding, data bytes))``."""
    c = Cursor(body)
    sid = c.u16()
    name, encoding = c.string(), c.string()
    return sid, (name, encoding, bytes(c.blob()))


def parse_channel(body) -> tuple[int, tuple]:
    """Channel record body -> ``(id, (topic, message_encoding, schema_id, metadata))``."""
    c = Cursor(body)
    cid, sid = c.u16(), c.u16()
    topic, encoding = c.string(), c.string()
    return cid, (topic, encoding, sid, c.string_map())


def parse_metadata(body) -> tuple[str, dict]:
    """Metadata record body -> ``(name, dict of str)``."""
    c = Cursor(body)
    return c.string(), c.string_map()


def parse_header(body) -> str:
    """Header record body -> its profile."""
    return Cursor(body).string()


@dataclass(frozen=True)
class ChunkIndexRecord:
    """The fields of a ChunkIndex record that the reader uses."""

    message_start_time: int
    message_end_time: int
    chunk_start_offset: int
    chunk_length: int
    message_index_offsets: dict   # channel id -> file offset of its MessageIndex record
    compression: str


def parse_chunk_index(body) -> ChunkIndexRecord:
    """ChunkIndex record body (``message_index_length`` and the sizes are not kept)."""
    c = Cursor(body)
    start, end, offset, length = c.u64(), c.u64(), c.u64(), c.u64()
    n = c.u32()
    if n % 10:
        raise Malformed(f"chunk index message_index_offsets length {n} is not a multiple of 10")
    mi = {}
    for _ in range(n // 10):
        cid = c.u16()
        mi[cid] = c.u64()
    c.u64()
    compression = c.string()
    return ChunkIndexRecord(start, end, offset, length, mi, compression)


class Message(NamedTuple):
    """A Message record's fields; ``data`` a memoryview of the buffer, not a copy."""

    channel_id: int
    sequence: int
    log_time: int       # ns
    publish_time: int   # ns
    data: memoryview


def parse_message(buf, pos: int, end: int) -> Message:
    """Parse the Message record body ``buf[pos:end]`` (:class:`Message`)."""
    if end - pos < MESSAGE_HEADER_SIZE:
        raise Malformed(f"message record of {end - pos} bytes is shorter than its header")
    cid, seq, log_time, pub = struct.unpack_from("<HIQQ", buf, pos)
    return Message(cid, seq, log_time, pub, memoryview(buf)[pos + MESSAGE_HEADER_SIZE:end])


def iter_records(buf, pos: int = 0, end: int | None = None):
    """Yield ``(opcode, body_start, body_end)`` of consecutive records in ``buf[pos:end]``.

    Raises :class:`Malformed` at a record that runs past ``end``.
    """
    end = len(buf) if end is None else end
    while pos < end:
        if pos + 9 > end:
            raise Malformed(f"record header at offset {pos} is cut")
        opcode = buf[pos]
        length = struct.unpack_from("<Q", buf, pos + 1)[0]
        body = pos + 9
        if length > end - body:
            raise Malformed(f"record at offset {pos} (opcode {opcode:#04x}, length {length}) "
                            f"runs past the end ({end})")
        yield opcode, body, body + length
        pos = body + length


def _zstd_decompressor() -> zstandard.ZstdDecompressor:
    """This thread's zstd decompressor: one a thread (an instance is not thread-safe), kept
    because making one for every chunk costs more than a small chunk's decompression."""
    dctx = getattr(_THREAD, "zstd", None)
    if dctx is None:
        dctx = _THREAD.zstd = zstandard.ZstdDecompressor()
    return dctx


def _zstd_content_size(data) -> int:
    try:
        return zstandard.frame_content_size(data)
    except zstandard.ZstdError:
        return -1


def decompress(compression: str, data, uncompressed_size: int, *, partial: bool = False,
               _stream: bool = False):
    """Decompress chunk data.

    Parameters
    ----------
    compression : {"", "zstd", "lz4"}
    data : bytes-like
    uncompressed_size : int
        The size the chunk says it has.
    partial : bool
        Return what decodes of a cut stream instead of raising (salvage).

    Returns
    -------
    (bytes, complete)
        ``complete`` is False when ``partial`` and the stream stopped early.

    Raises
    ------
    Malformed
        Unknown compression, a stream that does not decode, or a size that differs from
        ``uncompressed_size`` (unless ``partial``).
    """
    complete = True
    if compression == "":
        # no copy for bytes-backed data (the reader's); a copy of anything else (the
        # salvage scan's memory map must not stay exported)
        out = data if isinstance(data, bytes) or (
            isinstance(data, memoryview) and isinstance(data.obj, bytes)) else bytes(data)
    elif compression == "zstd" and not _stream and 0 <= _zstd_content_size(data) == uncompressed_size \
            and uncompressed_size <= _ONE_SHOT_LIMIT:
        # The frame states the size the chunk header says: decode in one call, about twice
        # as fast as the streaming reader below.
        try:
            out = _zstd_decompressor().decompress(data)
        except zstandard.ZstdError as exc:
            if not partial:
                raise Malformed(f"zstd data does not decode ({exc})") from None
            return decompress(compression, data, uncompressed_size, partial=True,
                              _stream=True)
    elif compression == "zstd":
        pieces, total = [], 0
        reader = zstandard.ZstdDecompressor().stream_reader(io.BytesIO(data),
                                                            read_across_frames=True)
        try:
            while total <= uncompressed_size:
                piece = reader.read(min(_PIECE, uncompressed_size - total + 1))
                if not piece:
                    break
                pieces.append(piece)
                total += len(piece)
        except zstandard.ZstdError as exc:
            if not partial:
                raise Malformed(f"zstd data does not decode ({exc})") from None
            complete = False
        out = b"".join(pieces)
    elif compression == "lz4":
        # In pieces: lz4 allocates max_length up front, so a damaged size must not be it.
        dec = lz4.frame.LZ4FrameDecompressor()
        pieces, total, feed = [], 0, data
        try:
            while total <= uncompressed_size and not dec.eof:
                piece = dec.decompress(feed, max_length=min(_PIECE,
                                                            uncompressed_size - total + 1))
                feed = b""
                pieces.append(piece)
                total += len(piece)
                if not piece and dec.needs_input:
                    break
        except RuntimeError as exc:
            if not partial:
                raise Malformed(f"lz4 data does not decode ({exc})") from None
            complete = False
        out = b"".join(pieces)
        if not dec.eof:
            complete = False
            if not partial:
                raise Malformed("lz4 frame is incomplete")
    else:
        raise Malformed(f"unknown chunk compression {compression!r}")
    if len(out) != uncompressed_size:
        complete = False
        if not partial:
            raise Malformed(f"chunk decompresses to {len(out)} bytes, its header says "
                            f"{uncompressed_size}")
        out = out[:uncompressed_size]
    return out, complete


def check_crc(data, expected: int) -> str | None:
    """None if CRC-32 of ``data`` is ``expected`` (or ``expected`` is 0: no CRC written)."""
    if expected == 0:
        return None
    actual = crc32(data)
    if actual != expected:
        return f"CRC mismatch: stored {expected:#010x}, computed {actual:#010x}"
    return None


def file_crc(f, start: int, stop: int) -> int:
    """CRC-32 of bytes ``[start, stop)`` of open file ``f``.

    Through a read-only memory map: no copy into Python memory, and the pages are the
    kernel's page cache (memory does not grow with the file).
    """
    if stop <= start:
        return 0
    with mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as mm, memoryview(mm) as view:
        if len(view) < stop:
            raise Malformed(f"file ends before byte {stop}")
        part = view[start:stop]
        try:
            return crc32(part)
        finally:
            part.release()
