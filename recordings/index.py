"""The container index of a recording: what its summary says is where in the file.

:func:`open_container` reads an intact (finished) file's footer, summary (CRC-checked),
header and metadata records, and checks the data section CRC; it decodes no chunk. The
result, a :class:`Container`, lists the schemas, channels, metadata and chunks
(:class:`ChunkRef`) that the chunk reader (:mod:`recordings.chunks`), the layout rules
(:mod:`recordings.layout`) and the salvage scan (:mod:`recordings.salvage`, which builds a
Container from a damaged file without trusting its summary) share.

Notes
-----
Files of other writers may lack the chunk index or the metadata index (both optional in
MCAP): the chunks and the metadata records are then found by walking the top-level records
of the data section, reading only their headers.
"""

from __future__ import annotations

import mmap
import os
from dataclasses import dataclass, field
from pathlib import Path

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
    OP_METADATA,
    OP_METADATA_INDEX,
    OP_SCHEMA,
    Cursor,
    Malformed,
    check_crc,
    file_crc,
    iter_records,
    parse_channel,
    parse_chunk_header,
    parse_chunk_index,
    parse_header,
    parse_metadata,
    parse_schema,
)
from recordings.errors import SALVAGE_HINT, RecordingError


@dataclass
class ChunkRef:
    """Where a chunk is and what it holds.

    ``mi_offsets`` (channel id -> file offset of its MessageIndex record) comes from the
    chunk index of an intact file (empty when the file has none); ``entries`` (channel id
    -> array of (log_time, offset in the decompressed chunk)) from a salvage scan; ``data``
    keeps the decompressed prefix of a cut chunk, which cannot be read again from the file.
    """

    offset: int
    length: int
    start_ns: int
    end_ns: int
    compression: str = ""
    mi_offsets: dict | None = None
    entries: dict | None = None
    data: bytes | None = None

    @property
    def record(self) -> str:
        """How errors name the chunk."""
        return f"chunk at byte {self.offset}"

    def may_hold(self, channel_id: int) -> bool:
        """False when the index says that the chunk holds no message of the channel.

        Parameters
        ----------
        channel_id : int
            The channel's MCAP id.

        Returns
        -------
        bool
            True when the chunk may hold messages of the channel: it is in ``mi_offsets``
            or ``entries``, or the chunk has neither (nothing says what it holds).
        """
        if self.mi_offsets:
            return channel_id in self.mi_offsets
        if self.entries is not None:
            return channel_id in self.entries
        return True


@dataclass
class Container:
    """The records of one file that the reader keeps (everything but the chunk contents).

    ``size`` and ``mtime_ns`` identify the file as it was opened: a reader refuses to
    decode chunks of a file that changed since.
    """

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
        """A :class:`RecordingError` about this file.

        Parameters
        ----------
        record : str
            The record that breaks the rule (``chunk at byte 1234`` ...).
        rule : str
            The rule, in words.
        value : object, optional
            The offending value.
        hint : str, optional
            What the user can do about it.

        Returns
        -------
        RecordingError
            The error (not raised) for ``path``.
        """
        return RecordingError(self.path, record, rule, value, hint)

    @property
    def salvage_hint(self) -> str:
        """What the user can do about a damaged file."""
        return SALVAGE_HINT.format(path=self.path)


def read_at(f, offset: int, n: int) -> bytes:
    """``n`` bytes at ``offset`` of open file ``f``; :class:`Malformed` past its end.

    Parameters
    ----------
    f : file object
        A file opened in binary mode (it is seeked).
    offset : int
        Where to read, in bytes from the start of the file.
    n : int
        How many bytes to read.

    Returns
    -------
    bytes
        Exactly ``n`` bytes.

    Raises
    ------
    Malformed
        When ``offset`` or ``n`` is negative or the bytes run past the end of the file
        (checked against the file's size before anything is read).
    """
    # Check against the file size first: a damaged length must not make read() allocate it.
    if offset < 0 or n < 0 or offset + n > os.fstat(f.fileno()).st_size:
        raise Malformed(f"{n} bytes at byte {offset} run past the end of the file")
    f.seek(offset)
    data = f.read(n)
    if len(data) != n:
        raise Malformed(f"file ends at byte {offset + len(data)}, before {offset + n}")
    return data


def open_container(path) -> Container:
    """Open an intact (finished) recording: footer, summary, header and metadata.

    Parameters
    ----------
    path : str or os.PathLike
        The MCAP file.

    Returns
    -------
    Container
        The file's schemas, channels, metadata and chunk references; no chunk is decoded.

    Raises
    ------
    RecordingError
        When the file is not an MCAP file, is truncated or unfinished (no footer or no
        summary: the message says how to salvage it), or its summary or data section
        fails its CRC; also when bytes follow an otherwise complete recording (the
        message says how many and how to cut them off).

    Notes
    -----
    The data section CRC (DataEnd) is checked over the whole data section in one
    sequential pass through a memory map, because it is the only check that covers the
    records outside chunks (header, metadata, message indexes); chunk contents are
    checked again against their own CRC whenever they are decompressed.
    """
    path = Path(path)
    hint = SALVAGE_HINT.format(path=path)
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
        tail = read_at(f, size - tail_len, tail_len)
        stray = 0
        if not _is_footer_and_magic(tail):
            end = _closing_magic_end(f, size)
            if end is None:
                raise con.error("end of file", "the file is truncated or unfinished: no "
                                "footer record and closing magic", hint=hint)
            # A finished recording with bytes appended: read it up to its own end, checked
            # as any file, and then say what follows it (not 'truncated': nothing is missing).
            stray, size = size - end, end
            tail = read_at(f, size - tail_len, tail_len)
        fc = Cursor(tail, 9)
        summary_start, _summary_offset_start, summary_crc = fc.u64(), fc.u64(), fc.u32()
        footer_pos = size - tail_len
        if summary_start == 0:
            raise con.error("footer", "the file has no summary section (chunk indexes)",
                            hint=hint)
        if not len(MAGIC) + DATA_END_RECORD_SIZE <= summary_start <= footer_pos:
            raise con.error("footer", "summary_start points outside the file", summary_start,
                            hint)
        summary = read_at(f, summary_start, footer_pos + FOOTER_RECORD_SIZE - 4 -
                          summary_start)
        problem = check_crc(summary, summary_crc)
        if problem:
            raise con.error("summary section", problem, hint=hint)
        # DataEnd is the last record of the data section, right before the summary.
        data_end = read_at(f, summary_start - DATA_END_RECORD_SIZE, DATA_END_RECORD_SIZE)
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
    if stray:
        raise con.error(
            "end of file", f"{stray} stray byte{'s' if stray != 1 else ''} follow the "
            f"recording's closing magic at byte {size}: the recording itself is complete "
            "(footer, summary and CRCs check), something was appended after it",
            hint=f"remove them with `truncate -s {size} {path}` (or copy the first {size} "
                 f"bytes), or rewrite it with `wristshock recordings salvage {path} -o OUT`")
    return con


def _is_footer_and_magic(tail: bytes) -> bool:
    """``tail`` (a footer record's size plus the magic's) is a footer record and the magic."""
    return tail[-len(MAGIC):] == MAGIC and tail[0] == OP_FOOTER and \
        int.from_bytes(tail[1:9], "little") == FOOTER_RECORD_SIZE - 9


def _closing_magic_end(f, size: int) -> int | None:
    """The offset just after the last footer record and closing magic in the file (None when
    there is none): where a finished recording ends when other bytes follow it."""
    tail_len = FOOTER_RECORD_SIZE + len(MAGIC)
    with mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as view:
        pos = view.rfind(MAGIC)
        while pos >= len(MAGIC) + FOOTER_RECORD_SIZE:
            end = pos + len(MAGIC)
            if _is_footer_and_magic(view[end - tail_len:end]):
                return end
            pos = view.rfind(MAGIC, 0, pos)
    return None


def _read_summary(con: Container, buf: bytes, end: int) -> None:
    for opcode, start, stop in iter_records(buf, 0, end):
        body = memoryview(buf)[start:stop]
        if opcode == OP_SCHEMA:
            sid, schema = parse_schema(body)
            con.schemas[sid] = schema
        elif opcode == OP_CHANNEL:
            cid, channel = parse_channel(body)
            con.channels[cid] = channel
        elif opcode == OP_CHUNK_INDEX:
            ci = parse_chunk_index(body)
            con.chunks.append(ChunkRef(ci.chunk_start_offset, ci.chunk_length,
                                       ci.message_start_time, ci.message_end_time,
                                       ci.compression, mi_offsets=ci.message_index_offsets))
        elif opcode == OP_METADATA_INDEX:
            c = Cursor(body)
            offset, length = c.u64(), c.u64()
            con.metadata_index.append((offset, length, c.string()))
    con.chunks.sort(key=lambda ref: ref.offset)


def _top_level_records(f, data_end_pos: int):
    """``(opcode, offset, record length)`` of the top-level records of the data section,
    read header by header (chunk bodies are seeked over)."""
    pos = len(MAGIC)
    while pos < data_end_pos:
        head = read_at(f, pos, 9)
        length = int.from_bytes(head[1:9], "little")
        yield head[0], pos, 9 + length
        pos += 9 + length


def _find_chunks(con: Container, f, data_end_pos: int) -> None:
    """Locate the chunks of a file whose summary has no chunk index (another writer's)."""
    for opcode, pos, length in _top_level_records(f, data_end_pos):
        if opcode == OP_CHUNK:
            chunk = parse_chunk_header(read_at(f, pos + 9, min(length - 9, 64)))
            con.chunks.append(ChunkRef(pos, length, chunk.message_start_time,
                                       chunk.message_end_time, chunk.compression,
                                       mi_offsets={}))
        elif opcode == OP_MESSAGE:
            con.unchunked_messages += 1


def _read_header_and_metadata(con: Container, f, data_end_pos: int) -> None:
    head = read_at(f, len(MAGIC), 9)
    if head[0] != OP_HEADER:
        raise Malformed("the first record is not a Header")
    length = int.from_bytes(head[1:9], "little")
    con.header_profile = parse_header(read_at(f, len(MAGIC) + 9, length))
    if con.metadata_index:
        locations = [(offset, length) for offset, length, _ in con.metadata_index]
    else:
        # No metadata index (another writer): walk the top-level records.
        locations = [(pos, length) for opcode, pos, length in
                     _top_level_records(f, data_end_pos) if opcode == OP_METADATA]
    for offset, length in locations:
        rec = read_at(f, offset, length)
        if rec[0] != OP_METADATA:
            raise Malformed(f"metadata index points at byte {offset}, which is no Metadata")
        name, meta = parse_metadata(memoryview(rec)[9:])
        if name in con.metadata:
            con.duplicate_metadata.append(name)
        else:
            con.metadata[name] = meta
