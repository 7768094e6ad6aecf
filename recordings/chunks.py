"""The chunk loader: a recording's chunks, read, decompressed and CRC-checked on demand.

A :class:`ChunkReader` is the open file of one :class:`~recordings.index.Container`,
memory-mapped read-only (the chunk bytes are decompressed straight from the page cache, with
no read calls and no copy of compressed data). It hands out a chunk's decompressed data
(:meth:`ChunkReader.data`), the messages of a channel in it (:meth:`ChunkReader.entries`,
from the message index or, for a file without one, by walking the chunk), and the payloads
of those messages, checked against the index (:meth:`ChunkReader.payloads`).
:func:`channel_entries` lists a channel's messages over all chunks in log-time order.

The decompressed chunks are kept in a :class:`ChunkCache` that the caller owns and may
share between readers of the same file: a recording keeps the few most recent chunks, so
that reading the same span of several channels of a file whose chunks hold all channels
decompresses each chunk once. The cache holds a bounded number of chunks: memory does not
grow with the length of the recording.
"""

from __future__ import annotations

import mmap
import os
import struct
from collections import OrderedDict

import numpy as np

from recordings import rules
from recordings._container import (
    MESSAGE_HEADER_SIZE,
    OP_CHUNK,
    OP_MESSAGE,
    OP_MESSAGE_INDEX,
    Malformed,
    check_crc,
    decompress,
    iter_records,
    parse_chunk_header,
    parse_message,
)
from recordings.errors import RecordingError
from recordings.index import ChunkRef, Container

#: the message entries of a chunk without the channel: ``(log_time, offset)`` pairs, none
NO_ENTRIES = np.empty((0, 2), dtype=np.uint64)
_NO_ENTRIES3 = np.empty((0, 3), dtype=np.uint64)
# opcode, record length, then the Message fields before the payload
_MESSAGE_RECORD = struct.Struct("<BQHIQQ")
_MESSAGE_RECORD_SIZE = 9 + MESSAGE_HEADER_SIZE


class ChunkCache:
    """The most recently used decompressed chunks of one file, keyed by file offset.

    Parameters
    ----------
    max_chunks : int
        How many chunks are kept (least recently used first out).
    """

    def __init__(self, max_chunks: int = 4):
        if max_chunks < 1:
            raise ValueError(f"max_chunks must be >= 1, got {max_chunks}")
        self.max_chunks = max_chunks
        self._data: OrderedDict[int, bytes] = OrderedDict()

    def get(self, offset: int) -> bytes | None:
        """The kept data of the chunk at ``offset``, marked as the most recently used.

        Parameters
        ----------
        offset : int
            File offset of the chunk record, in bytes.

        Returns
        -------
        bytes or None
            The chunk's decompressed data; None when it is not kept.
        """
        data = self._data.get(offset)
        if data is not None:
            self._data.move_to_end(offset)
        return data

    def put(self, offset: int, data: bytes) -> None:
        """Keep ``data`` as the chunk at ``offset``, the most recently used.

        The least recently used chunks go once more than ``max_chunks`` are kept.

        Parameters
        ----------
        offset : int
            File offset of the chunk record, in bytes.
        data : bytes
            The chunk's decompressed data.
        """
        self._data[offset] = data
        self._data.move_to_end(offset)
        while len(self._data) > self.max_chunks:
            self._data.popitem(last=False)

    def clear(self) -> None:
        """Let every kept chunk go."""
        self._data.clear()


class ChunkReader:
    """The chunks of one container's file, as a context manager (opens and maps the file).

    Parameters
    ----------
    con : Container
        The index of the file, from :func:`~recordings.index.open_container` or a salvage
        scan.
    cache : ChunkCache, optional
        Where decompressed chunks are kept; a private cache of two chunks by default.

    Raises
    ------
    RecordingError
        On entry, when the file changed since ``con`` was read (size or modification time).
    """

    def __init__(self, con: Container, cache: ChunkCache | None = None):
        self.con = con
        self.cache = cache if cache is not None else ChunkCache(2)
        self._file = None
        self._map = None

    def __enter__(self) -> ChunkReader:
        f = open(self.con.path, "rb")
        try:
            st = os.fstat(f.fileno())
            if (st.st_size, st.st_mtime_ns) != (self.con.size, self.con.mtime_ns):
                raise RecordingError(self.con.path, "file",
                                     "the file changed since it was opened")
            self._map = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) if st.st_size \
                else None
        except BaseException:
            f.close()
            raise
        self._file = f
        return self

    def __exit__(self, *exc) -> None:
        if self._map is not None:
            self._map.close()
            self._map = None
        self._file.close()

    def _bytes(self, offset: int, n: int) -> bytes:
        """A copy of ``n`` bytes at ``offset`` of the file."""
        if offset < 0 or n < 0 or self._map is None or offset + n > len(self._map):
            raise Malformed(f"{n} bytes at byte {offset} run past the end of the file")
        return self._map[offset:offset + n]

    # -- chunks ----------------------------------------------------------------------------
    def data(self, ref: ChunkRef) -> bytes:
        """The decompressed, CRC-checked data of chunk ``ref``.

        Parameters
        ----------
        ref : ChunkRef
            One of ``con.chunks``.

        Returns
        -------
        bytes
            ``ref.data`` for a salvaged cut chunk; else the cached copy, or the chunk read
            from the map, decompressed, CRC-checked and put in the cache.

        Raises
        ------
        RecordingError
            When the chunk record is damaged or its data fails the CRC.
        """
        if ref.data is not None:
            return ref.data
        data = self.cache.get(ref.offset)
        if data is not None:
            return data
        try:
            data, crc = self._decompress(ref)
        except Malformed as exc:
            raise self.con.error(ref.record, f"damaged chunk: {exc}",
                                 hint=self.con.salvage_hint) from None
        problem = check_crc(data, crc)
        if problem:
            raise self.con.error(ref.record, f"damaged chunk: {problem}",
                                 hint=self.con.salvage_hint)
        self.cache.put(ref.offset, data)
        return data

    def _decompress(self, ref: ChunkRef) -> tuple[bytes, int]:
        if self._map is None or ref.offset < 0 or ref.offset + ref.length > len(self._map):
            raise Malformed(f"{ref.length} bytes at byte {ref.offset} run past the end of "
                            "the file")
        # every view of the map is released before this returns (the map must be closable)
        with memoryview(self._map) as whole, whole[ref.offset:ref.offset + ref.length] as raw:
            if raw[0] != OP_CHUNK or int.from_bytes(raw[1:9], "little") != ref.length - 9:
                raise Malformed("the chunk index does not point at a chunk record")
            with raw[9:] as body:
                head = parse_chunk_header(body)
                if head.data_pos + head.data_length != len(body):
                    raise Malformed("chunk data length does not match the record length")
                with body[head.data_pos:] as compressed:
                    data, _ = decompress(head.compression, compressed, head.uncompressed_size)
        return data, head.uncompressed_crc

    # -- messages --------------------------------------------------------------------------
    def entries(self, ref: ChunkRef, channel_id: int) -> np.ndarray:
        """The channel's messages in chunk ``ref``: their log times and offsets.

        They come from the chunk's message index, from ``ref.entries`` after a salvage scan,
        or, for a file without message indexes, from walking the decompressed chunk.

        Parameters
        ----------
        ref : ChunkRef
            One of ``con.chunks``.
        channel_id : int
            The channel's MCAP id.

        Returns
        -------
        numpy.ndarray of uint64, shape (n, 2)
            ``(log_time in ns, offset in bytes of the message record in the decompressed
            chunk)`` of each message, in the order of the message index (file order when
            the chunk is walked); empty when the chunk holds none of the channel.

        Raises
        ------
        RecordingError
            When the message index or the chunk is damaged.
        """
        if ref.entries is not None:
            return ref.entries.get(channel_id, NO_ENTRIES)
        if ref.mi_offsets:
            offset = ref.mi_offsets.get(channel_id)
            if offset is None:
                return NO_ENTRIES
            try:
                head = self._bytes(offset, 9)
                length = int.from_bytes(head[1:9], "little")
                if head[0] != OP_MESSAGE_INDEX or length > ref.length + 64 * 1024 * 1024:
                    raise Malformed("the chunk index does not point at a message index")
                body = self._bytes(offset + 9, length)
                if len(body) < 6 or int.from_bytes(body[:2], "little") != channel_id:
                    raise Malformed("the message index is for another channel")
                n = int.from_bytes(body[2:6], "little")
                if n % 16:
                    raise Malformed(f"message index length {n} is not a multiple of 16")
                if 6 + n > len(body):
                    raise Malformed(f"field of {n} bytes runs past the end of its record")
            except Malformed as exc:
                raise self.con.error(f"message index at byte {offset}", str(exc)) from None
            return np.frombuffer(body, dtype="<u8", count=n // 8, offset=6).reshape(-1, 2)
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
            raise self.con.error(ref.record, f"damaged chunk: {exc}") from None
        return np.array(found, dtype=np.uint64).reshape(-1, 2)

    def payloads(self, ref: ChunkRef, channel_id: int, entries) -> tuple[bytes, list]:
        """Where the payloads of the messages at ``entries`` lie in chunk ``ref``'s data.

        Each entry is checked to be a message record of the channel with that log time.

        Parameters
        ----------
        ref : ChunkRef
            One of ``con.chunks``.
        channel_id : int
            The channel's MCAP id.
        entries : array_like of int, shape (n, 2)
            ``(log_time in ns, offset in bytes in the decompressed chunk)`` pairs, as
            :meth:`entries` gives them.

        Returns
        -------
        data : bytes
            The decompressed data of the chunk (:meth:`data`).
        spans : list of (int, int)
            ``(start, end)`` byte positions in ``data`` of each payload, in the order of
            ``entries``.

        Raises
        ------
        RecordingError
            When an entry does not point at a message of the channel with its log time, or a
            message runs past the chunk.
        """
        data = self.data(ref)
        n_data = len(data)
        out = []
        unpack = _MESSAGE_RECORD.unpack_from
        for log_time, offset in np.asarray(entries).tolist():
            if offset + _MESSAGE_RECORD_SIZE > n_data:
                raise self._damaged(ref, f"no message record at offset {offset}")
            opcode, length, cid, _, t, _ = unpack(data, offset)
            end = offset + 9 + length
            if opcode != OP_MESSAGE:
                raise self._damaged(ref, f"no message record at offset {offset}")
            if end > n_data or length < MESSAGE_HEADER_SIZE:
                raise self._damaged(ref, f"message at offset {offset} runs past the chunk")
            if cid != channel_id or t != log_time:
                raise self.con.error(ref.record, "the message index does not match the "
                                     f"message at offset {offset}", (cid, t))
            out.append((offset + _MESSAGE_RECORD_SIZE, end))
        return data, out

    def _damaged(self, ref: ChunkRef, what: str) -> RecordingError:
        return self.con.error(ref.record, f"damaged chunk: {what}")


def channel_entries(chunks: ChunkReader, channel_id: int, lo_ns=None, hi_ns=None) -> np.ndarray:
    """The channel's messages that may hold data in ``[lo_ns, hi_ns)``, in log-time order.

    Chunks whose index says they hold no message of the channel, or that start at or after
    ``hi_ns``, are not looked into.

    Parameters
    ----------
    chunks : ChunkReader
        The open file.
    channel_id : int
        The channel's MCAP id.
    lo_ns, hi_ns : int, optional
        Bounds of the span as log times, in ns; None leaves that side unbounded. Both are
        widened by ``rules.LOG_TIME_TOLERANCE_NS`` (1 ns).

    Returns
    -------
    numpy.ndarray of uint64, shape (n, 3)
        ``(log_time in ns, chunk number in con.chunks, offset in bytes in the decompressed
        chunk)`` of each message. With ``lo_ns``, the last message that starts at or before
        it is kept (it may reach into the span).
    """
    parts = []
    for i, ref in enumerate(chunks.con.chunks):
        if hi_ns is not None and ref.start_ns >= hi_ns:
            continue
        if not ref.may_hold(channel_id):
            continue
        e = chunks.entries(ref, channel_id)
        if len(e):
            parts.append(np.column_stack([e[:, 0], np.full(len(e), i, np.uint64), e[:, 1]]))
    if not parts:
        return _NO_ENTRIES3
    allv = np.concatenate(parts)
    order = np.lexsort((allv[:, 2], allv[:, 1], allv[:, 0]))
    if np.any(order[1:] < order[:-1]):   # most files are in order already
        allv = allv[order]
    if lo_ns is not None:
        i0 = max(int(np.searchsorted(allv[:, 0], lo_ns + rules.LOG_TIME_TOLERANCE_NS,
                                     side="right")) - 1, 0)
        allv = allv[i0:]
    if hi_ns is not None:
        allv = allv[allv[:, 0] < hi_ns + rules.LOG_TIME_TOLERANCE_NS]
    return allv


def chunk_runs(entries: np.ndarray) -> list[tuple[int, np.ndarray]]:
    """Split :func:`channel_entries` output into runs of consecutive messages of one chunk.

    Parameters
    ----------
    entries : numpy.ndarray of uint64, shape (n, 3)
        ``(log_time, chunk number, offset)`` rows, as :func:`channel_entries` returns them.

    Returns
    -------
    list of (int, numpy.ndarray)
        ``(chunk number in con.chunks, (m, 2) array of (log_time in ns, offset in bytes))``
        of each run, in the order of ``entries``; empty for no entries.
    """
    if not len(entries):
        return []
    chunk_i = entries[:, 1]
    cuts = np.flatnonzero(chunk_i[1:] != chunk_i[:-1]) + 1
    bounds = np.concatenate([[0], cuts, [len(entries)]])
    pairs = entries[:, [0, 2]]
    return [(int(chunk_i[a]), pairs[a:b]) for a, b in zip(bounds[:-1], bounds[1:])]
