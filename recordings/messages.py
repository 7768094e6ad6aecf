"""Decoding and checking the messages of a recording: sensor blocks and events.

:func:`sensor_pieces` streams the ``SampleBlock`` messages of one or more sensor channels,
chunk by chunk, checking the format's block rules (log_time on the shared clock, no
overlap, no NaN) on each chunk's blocks at once; :func:`sensor_channels` decodes whole
channels into one array each and checks them once; :func:`channel_events` decodes and
checks an event channel. Both report a broken rule through an ``on_violation`` callback, so that
:class:`~recordings.Recording` raises the first (:func:`raise_violation`) and
:func:`recordings.check` lists them all.

Notes
-----
Several channels are read in one pass: the runs of messages of each channel in each chunk
are visited in file order of the chunks (each channel's own runs keep their log-time
order), so a file whose chunks hold all channels is decompressed once, not once a channel.
:func:`sensor_channels` may also decode, in the same pass, spare channels whose messages
are all in the chunks it reads anyway (another writer's interleaved layout), for a reader
that keeps them until they are asked for.
"""

from __future__ import annotations

import heapq
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from google.protobuf.message import DecodeError

from recordings import rules
from recordings.chunks import ChunkReader, channel_entries, chunk_runs
from recordings.errors import RecordingError, Violation
from recordings.layout import Layout
from recordings.schema import SCHEMA_NAME, decode_block_at

OnViolation = Callable[[Violation], None]
_EMPTY_VALUES = np.empty(0, dtype=np.float32)


def raise_violation(path) -> OnViolation:
    """An ``on_violation`` that raises the violation as a :class:`RecordingError`.

    Parameters
    ----------
    path : str or os.PathLike
        The file that the errors name.

    Returns
    -------
    callable
        Takes a :class:`~recordings.errors.Violation` and raises it as a
        :class:`~recordings.errors.RecordingError` about file ``path``.
    """
    def on_violation(v: Violation) -> None:
        raise v.error(path)
    return on_violation


@dataclass(frozen=True)
class Piece:
    """Consecutive checked blocks of one sensor channel, from one chunk.

    Attributes
    ----------
    topic : str
    firsts : numpy.ndarray of int64
        ``first_sample`` of each block (after cutting to the asked span).
    lengths : numpy.ndarray of int64
        Samples of each block (none is empty).
    values : numpy.ndarray of float32
        The blocks' samples one after the other, a new array (not a view of the file).
    """

    topic: str
    firsts: np.ndarray
    lengths: np.ndarray
    values: np.ndarray

    def blocks(self) -> list[tuple[int, np.ndarray]]:
        """``(first_sample, samples)`` of each block (views of :attr:`values`)."""
        out, pos, values = [], 0, self.values
        for first, n in zip(self.firsts.tolist(), self.lengths.tolist()):
            out.append((first, values[pos:pos + n]))
            pos += n
        return out


def _topic_entries(chunks: ChunkReader, layout: Layout, topic: str, lo, hi) -> np.ndarray:
    """``channel_entries`` of a sensor topic for the sample-clock span ``[lo, hi)``."""
    fs_text = layout.sensor_meta[topic]["sample_rate_hz"]
    start = layout.start_time_ns
    lo_ns = rules.clock_ns(start, lo, fs_text) if lo is not None else None
    hi_ns = rules.clock_ns(start, hi, fs_text) if hi is not None else None
    return channel_entries(chunks, layout.sensors[topic], lo_ns, hi_ns)


def _spare_entries(chunks: ChunkReader, layout: Layout, spare, lo, hi,
                   read: set[int]) -> dict[str, np.ndarray]:
    """The entries of the ``spare`` topics whose messages in the span are all in the chunks
    ``read`` (chunk numbers), as the chunk index says; the others are left out."""
    refs = [chunks.con.chunks[i] for i in read]
    if not refs or not all(ref.mi_offsets or ref.entries is not None for ref in refs):
        return {}   # without message indexes, listing a spare's messages walks every chunk
    out = {}
    for topic in spare:
        cid = layout.sensors[topic]
        if not any(ref.may_hold(cid) for ref in refs):
            continue    # another chunk's channel (this package's own layout)
        try:
            entries = _topic_entries(chunks, layout, topic, lo, hi)
        except RecordingError:
            continue    # a damaged index of the spare: its own read reports it
        if len(entries) and read.issuperset(np.unique(entries[:, 1]).tolist()):
            out[topic] = entries
    return out


def _runs(chunks: ChunkReader, layout: Layout, topics, lo, hi, spare=()):
    """Per topic, the number of its messages in the span; and the runs of all topics in
    the order they are decoded: ``(chunk number, topic, (n, 2) log_time/offset)``.

    Topics of ``spare`` are among them when :func:`_spare_entries` keeps them; within a
    chunk, the runs of ``topics`` come first (heapq.merge keeps ties in input order)."""
    entries = {topic: _topic_entries(chunks, layout, topic, lo, hi) for topic in topics}
    if spare:
        read = {int(i) for e in entries.values() for i in np.unique(e[:, 1])}
        entries.update(_spare_entries(chunks, layout, spare, lo, hi, read))
    counts = {topic: len(e) for topic, e in entries.items()}
    runs = [[(chunk_i, topic, run) for chunk_i, run in chunk_runs(e)]
            for topic, e in entries.items()]
    return counts, heapq.merge(*runs, key=lambda r: r[0])


def sensor_pieces(chunks: ChunkReader, layout: Layout, topics, lo: int | None = None,
                  hi: int | None = None, *, on_violation: OnViolation) -> Iterator[Piece]:
    """The checked blocks of sensor ``topics`` with samples in ``[lo, hi)``, streamed.

    One :class:`Piece` a channel and chunk, in file order (memory stays flat). A block that
    cannot be decoded is reported and skipped; the block rules are checked on every block
    decoded, before cutting to the span.

    Parameters
    ----------
    chunks : ChunkReader
        The open file.
    layout : Layout
        The file's layout (channel ids, ``sample_rate_hz``, ``start_time_ns``).
    topics : list of str
        Full sensor topics (``/daq/grip``), keys of ``layout.sensors``.
    lo, hi : int, optional
        The span as sample-clock indices; None: unbounded.
    on_violation : callable
        Called with each :class:`~recordings.errors.Violation` found
        (:func:`raise_violation` raises the first).

    Yields
    ------
    Piece
        The blocks of one channel from one chunk, cut to the span; a chunk with nothing of
        the channel in the span yields none.

    Raises
    ------
    RecordingError
        When a chunk or a message index is damaged (this is raised, not reported).
    """
    _, runs = _runs(chunks, layout, topics, lo, hi)
    previous_end: dict[str, int | None] = dict.fromkeys(topics)
    for chunk_i, topic, run in runs:
        log_times, firsts, blocks = _decode_run(chunks, layout, chunk_i, topic, run,
                                                on_violation)
        lengths = _lengths(blocks)
        values = np.concatenate(blocks) if len(blocks) > 1 else (
            blocks[0].copy() if blocks else _EMPTY_VALUES)
        del blocks
        previous_end[topic] = _check(layout, topic, log_times, firsts, lengths, values,
                                     previous_end[topic], on_violation)
        piece = _cut(topic, firsts, lengths, values, lo, hi)
        if piece is not None:
            yield piece


def sensor_channels(chunks: ChunkReader, layout: Layout, topics, lo: int | None = None,
                    hi: int | None = None, *, on_violation: OnViolation, spare=(),
                    spare_bytes: int = 0) -> dict[str, Piece]:
    """All checked blocks of each of ``topics`` in ``[lo, hi)``, decoded in one pass.

    Each block's samples are copied once, into one array a channel (sized from the number
    of messages and the block length, so it rarely grows). The block rules are checked on
    the whole channel once it is decoded (the first violation in block order is reported
    first, as when streaming).

    ``spare`` topics are decoded too, for the same span, where all their messages in it are
    in the chunks read for ``topics`` and while their arrays take at most ``spare_bytes``
    in all: the dict then also holds each spare topic decoded whole and clean. A spare that
    would need another chunk, pass the bound, or that breaks a rule (including a damaged
    message index) is left out silently, so that its own read reports what it finds.

    Parameters
    ----------
    chunks : ChunkReader
        The open file.
    layout : Layout
        The file's layout (channel ids, ``sample_rate_hz``, ``start_time_ns``).
    topics : list of str
        Full sensor topics (``/daq/grip``), keys of ``layout.sensors``.
    lo, hi : int, optional
        The span as sample-clock indices; None: unbounded.
    on_violation : callable
        Called with each :class:`~recordings.errors.Violation` of ``topics`` found
        (:func:`raise_violation` raises the first); never for the spare topics.
    spare : iterable of str, optional
        Further full sensor topics that may be decoded alongside; none by default.
    spare_bytes : int, optional
        The most bytes the spare topics' sample arrays may take in all; 0 (the default)
        decodes no spare.

    Returns
    -------
    dict of str to Piece
        Topic -> its :class:`Piece`: one for each of ``topics``, in their order (empty
        arrays when the channel has nothing in the span), then one for each spare topic
        decoded whole and clean that has samples in the span.

    Raises
    ------
    RecordingError
        When a chunk or a message index of ``topics`` is damaged (this is raised, not
        reported).
    """
    spare = [topic for topic in spare if topic not in topics] if spare_bytes > 0 else []
    counts, runs = _runs(chunks, layout, topics, lo, hi, spare)
    out = {topic: _Collector(counts[topic]) for topic in topics}
    spares = {topic: _Collector(n) for topic, n in counts.items() if topic not in out}
    for chunk_i, topic, run in runs:
        if topic in out:
            out[topic].add(*_decode_run(chunks, layout, chunk_i, topic, run, on_violation))
        elif topic in spares and not _add_spare(chunks, layout, chunk_i, topic, run, spares,
                                                spare_bytes):
            del spares[topic]   # its arrays go now, not at the end of the pass
    pieces = {}
    for topic, collected in out.items():
        log_times, firsts, lengths, values = collected.finish()
        _check(layout, topic, log_times, firsts, lengths, values, None, on_violation)
        piece = _cut(topic, firsts, lengths, values, lo, hi)
        pieces[topic] = piece if piece is not None else Piece(
            topic, np.empty(0, np.int64), np.empty(0, np.int64), _EMPTY_VALUES)
    for topic, collected in spares.items():
        piece = _clean_piece(layout, topic, collected, lo, hi)
        if piece is not None:
            pieces[topic] = piece
    return pieces


def _add_spare(chunks: ChunkReader, layout: Layout, chunk_i: int, topic: str, run,
               spares: dict, spare_bytes: int) -> bool:
    """Decode one run of a spare topic into its collector; False (nothing added) when a
    message does not decode, the run does not match its index, or the spares' arrays would
    take more than ``spare_bytes``."""
    problems: list[Violation] = []
    try:
        decoded = _decode_run(chunks, layout, chunk_i, topic, run, problems.append)
    except RecordingError:
        return False
    if problems:
        return False
    collector = spares[topic]
    others = sum(c.nbytes for t, c in spares.items() if t != topic)
    if others + collector.nbytes_after(_lengths(decoded[2])) > spare_bytes:
        return False
    collector.add(*decoded)
    return True


def _clean_piece(layout: Layout, topic: str, collected, lo, hi) -> Piece | None:
    """A spare topic's checked piece, or None when it breaks a block rule or has nothing
    in the span."""
    log_times, firsts, lengths, values = collected.finish()
    problems: list[Violation] = []
    _check(layout, topic, log_times, firsts, lengths, values, None, problems.append)
    return None if problems else _cut(topic, firsts, lengths, values, lo, hi)


class Collected(NamedTuple):
    """The blocks of one channel, collected in order."""

    log_times: list      # each block's log time, ns
    firsts: list         # each block's first sample index
    lengths: np.ndarray  # each block's number of samples
    values: np.ndarray   # every block's samples, end to end (float32)


class _Collector:
    """The decoded blocks of one channel, copied into one growing array."""

    def __init__(self, n_messages: int):
        self.n_messages = n_messages
        self.log_times: list[int] = []
        self.firsts: list[int] = []
        self.lengths: list[np.ndarray] = []
        self.values = _EMPTY_VALUES
        self.used = 0

    @property
    def nbytes(self) -> int:
        """Bytes of the values array (as allocated, not only as used)."""
        return self.values.nbytes

    def _size_after(self, lengths: np.ndarray) -> int:
        """Length of the values array once blocks of ``lengths`` are added."""
        need = self.used + int(lengths.sum())
        if need <= len(self.values):
            return len(self.values)
        # room for the messages still to come at the longest block length seen
        left = max(self.n_messages - len(self.firsts) - len(lengths), 0)
        return max(need + left * int(lengths.max(initial=0)), 2 * len(self.values))

    def nbytes_after(self, lengths: np.ndarray) -> int:
        """:attr:`nbytes` once blocks of ``lengths`` are added."""
        return self._size_after(lengths) * self.values.itemsize

    def add(self, log_times: list, firsts: list, blocks: list) -> None:
        lengths = _lengths(blocks)
        need = self.used + int(lengths.sum())
        size = self._size_after(lengths)
        if size > len(self.values):
            grown = np.empty(size, dtype=np.float32)
            grown[:self.used] = self.values[:self.used]
            self.values = grown
        if blocks:
            np.concatenate(blocks, out=self.values[self.used:need])
        self.used = need
        self.log_times += log_times
        self.firsts += firsts
        self.lengths.append(lengths)

    def finish(self) -> Collected:
        """What was collected (:class:`Collected`), the values trimmed to their length."""
        values = self.values[:self.used]
        if len(self.values) - self.used > self.used // 16:
            values = values.copy()   # do not keep a much larger array alive
        lengths = np.concatenate(self.lengths) if self.lengths else np.empty(0, np.int64)
        return Collected(self.log_times, self.firsts, lengths, values)


def _lengths(blocks: list) -> np.ndarray:
    return np.fromiter(map(len, blocks), dtype=np.int64, count=len(blocks))


def _decode_run(chunks: ChunkReader, layout: Layout, chunk_i: int, topic: str, run,
                on_violation) -> tuple[list, list, list]:
    """Decode one channel's messages in one chunk: their log times, first samples and
    samples (read-only views of the decompressed chunk)."""
    cid = layout.sensors[topic]
    ref = chunks.con.chunks[chunk_i]
    data, spans = chunks.payloads(ref, cid, run)
    log_times, firsts, blocks = [], [], []
    for log_time, (start, end) in zip(run[:, 0].tolist(), spans):
        try:
            first, samples = decode_block_at(data, start, end)
        except DecodeError as exc:
            on_violation(Violation(f"message on {topic} at log_time {log_time}",
                                   f"not a valid {SCHEMA_NAME} ({exc})"))
            continue
        log_times.append(log_time)
        firsts.append(first)
        blocks.append(samples)
    return log_times, firsts, blocks


def _check(layout: Layout, topic: str, log_times, firsts, lengths, values, previous_end,
           on_violation) -> int | None:
    """Report the block rules' violations; return the end of the blocks checked so far."""
    fs_text = layout.sensor_meta[topic]["sample_rate_hz"]
    n = lengths.tolist()
    for v in rules.check_blocks(topic, log_times, firsts, n, layout.start_time_ns,
                                fs_text, previous_end, rules.nan_blocks(values, lengths)):
        on_violation(v)
    if firsts:
        end = max(f + k for f, k in zip(firsts, n))
        previous_end = end if previous_end is None else max(previous_end, end)
    return previous_end


def _cut(topic: str, firsts: list, lengths: np.ndarray, values: np.ndarray,
         lo: int | None, hi: int | None) -> Piece | None:
    """The blocks cut to ``[lo, hi)``, empty ones dropped; None if nothing is left.

    The values of a contiguous range of blocks trimmed at its ends are a view of
    ``values``; anything else is copied.
    """
    if not firsts:
        return None
    if lo is None and hi is None and all(lengths):
        return Piece(topic, np.array(firsts, dtype=np.int64 if max(firsts) < 2 ** 62
                                     else object), lengths, values)
    big = max(firsts) >= 2 ** 62
    f = np.array(firsts, dtype=object if big else np.int64)
    ends = f + lengths
    new_f = f if lo is None else np.maximum(f, lo)
    new_e = ends if hi is None else np.minimum(ends, hi)
    keep = new_e > new_f
    if keep.all() and (new_f == f).all() and (new_e == ends).all():
        return Piece(topic, f, lengths, values)
    kept = np.flatnonzero(keep)
    if not len(kept):
        return None
    starts = np.cumsum(lengths) - lengths
    new_lengths = (new_e - new_f)[kept].astype(np.int64)
    i0, i1 = int(kept[0]), int(kept[-1])
    inner_whole = (new_f[i0 + 1:i1 + 1] == f[i0 + 1:i1 + 1]).all() and \
        (new_e[i0:i1] == ends[i0:i1]).all()
    if len(kept) == i1 - i0 + 1 and inner_whole and (lengths[i0:i1 + 1] > 0).all():
        a = int(starts[i0]) + int(new_f[i0] - f[i0])
        b = int(starts[i1]) + int(new_e[i1] - f[i1])
        return Piece(topic, new_f[kept], new_lengths, values[a:b])
    parts = [values[s + a - b:s + c - b] for s, a, b, c in
             zip(starts[kept].tolist(), new_f[kept].tolist(), f[kept].tolist(),
                 new_e[kept].tolist())]
    return Piece(topic, new_f[kept], new_lengths, np.concatenate(parts))


def channel_events(chunks: ChunkReader, layout: Layout, topic: str, *,
                   on_violation: OnViolation) -> list[tuple[int, dict]]:
    """The events of event channel ``topic``, checked against the event's schema.

    Events that break it are reported and left out.

    Parameters
    ----------
    chunks : ChunkReader
        The open file.
    layout : Layout
        The file's layout (event channel ids, and the ``points`` record a point event must
        name a point of).
    topic : str
        ``/events/point`` or ``/events/stroke``.
    on_violation : callable
        Called with each :class:`~recordings.errors.Violation` found, its record naming the
        message's log time (:func:`raise_violation` raises the first).

    Returns
    -------
    list of (int, dict)
        ``(log_time in ns, payload)`` of each event that conforms, in log-time order; empty
        when the file has no such channel.

    Raises
    ------
    RecordingError
        When a chunk or a message index is damaged (this is raised, not reported).
    """
    cid = layout.events.get(topic)
    if cid is None:
        return []
    out = []
    for chunk_i, run in chunk_runs(channel_entries(chunks, cid)):
        data, spans = chunks.payloads(chunks.con.chunks[chunk_i], cid, run)
        for log_time, (start, end) in zip(run[:, 0].tolist(), spans):
            obj, problems = rules.parse_event(topic, data[start:end], layout.points)
            for v in problems:
                on_violation(Violation(f"{v.record} at log_time {log_time}", v.rule, v.value))
            if not problems:
                out.append((log_time, obj))
    return out
