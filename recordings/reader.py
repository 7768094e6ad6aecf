"""Reading ``wristshock-daq/1`` recordings: :func:`read`, :class:`Recording`.

Opening reads the container index (:mod:`recordings.index`) and checks the layout rules
(:mod:`recordings.layout`); samples and events are decoded on demand by the chunk loader
(:mod:`recordings.chunks`) and checked as they are decoded (:mod:`recordings.messages`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from cachetools import LRUCache

from recordings.chunks import ChunkCache, ChunkReader, channel_entries
from recordings.errors import RecordingError
from recordings.index import Container, open_container
from recordings.layout import Layout, read_layout
from recordings.messages import (
    Piece,
    channel_events,
    raise_violation,
    sensor_channels,
    sensor_pieces,
)
from recordings.salvage import salvage_container
from recordings.schema import EVENT_TOPICS, SENSOR_TOPIC_PREFIX

# Decompressed chunks a recording keeps between calls: enough for the chunks of a few
# channels around one span (reading the same window of every channel decompresses each
# chunk once), and bounded, so memory does not grow with the recording.
_CACHED_CHUNKS = 4

# The decoded samples a recording keeps by default for the channels it decoded alongside
# another one (:class:`ChannelCache`): every channel of about five minutes at 51.2 kHz on 4
# channels (0.82 MB of float32 samples a second), a fraction of any machine's memory.
DEFAULT_CACHE_BYTES = 256 * 1024 * 1024


@dataclass(frozen=True)
class ChannelSamples:
    """The samples of one sensor channel, as :meth:`Recording.read_channels` returns them.

    Attributes
    ----------
    topic : str
    fs_hz : float
    values : numpy.ndarray of float32
        In the channel's unit.
    block_first : numpy.ndarray of int64
        Sample-clock index of the first value of each stretch of consecutive samples.
    block_start : numpy.ndarray of int64
        Position in ``values`` where each stretch begins.

    Notes
    -----
    The time axis is derived on demand (:attr:`t_s`, :attr:`sample_index`), so that a
    caller who needs only the values does not pay for it.
    """

    topic: str
    fs_hz: float
    values: np.ndarray
    block_first: np.ndarray
    block_start: np.ndarray

    @property
    def sample_index(self) -> np.ndarray:
        """Sample-clock index ``n`` of each value (int64)."""
        n = np.arange(len(self.values), dtype=np.int64)
        if len(self.block_first) == 1:
            n += self.block_first[0]
        elif len(self.block_first):
            lengths = np.diff(np.append(self.block_start, len(self.values)))
            n += np.repeat(self.block_first - self.block_start, lengths)
        return n

    @property
    def t_s(self) -> np.ndarray:
        """Seconds from ``start_time_ns`` of each value: exactly ``n / fs_hz`` (float64)."""
        if len(self.block_first) == 1:
            # one float64 ramp, divided in place
            t = np.arange(self.block_first[0], self.block_first[0] + len(self.values),
                          dtype=np.float64)
        else:
            t = self.sample_index.astype(np.float64)
        t /= self.fs_hz
        return t


def _channel_samples(path, fs_hz: float, piece: Piece) -> ChannelSamples:
    """One channel's checked samples; stretches of consecutive samples become one."""
    firsts, lengths = piece.firsts, piece.lengths
    if firsts.dtype == object:
        raise RecordingError(path, f"channel {piece.topic}", "sample indices beyond 2**62 "
                             "are not supported", int(max(firsts)))
    starts = np.cumsum(lengths) - lengths
    # a new stretch where a block does not continue the previous one (a gap)
    new = np.ones(len(firsts), dtype=bool)
    new[1:] = firsts[1:] != firsts[:-1] + lengths[:-1]
    return ChannelSamples(piece.topic, fs_hz, piece.values, firsts[new], starts[new])


def _piece_bytes(piece: Piece) -> int:
    return piece.values.nbytes + piece.firsts.nbytes + piece.lengths.nbytes


class ChannelCache:
    """Checked samples of sensor channels decoded alongside another one, kept until asked for.

    They were decoded while the chunks holding them were read for another channel. Keys are
    ``(topic, lo, hi)``: the full topic and the sample-clock span ``[lo, hi)`` (None:
    unbounded) the piece was cut to; values are :class:`~recordings.messages.Piece`.
    The least recently used go first once the pieces' arrays would take more than
    ``max_bytes``; a piece larger than that is not kept. A piece is handed out once
    (:meth:`take` removes it), so that the caller owns its arrays.

    Parameters
    ----------
    max_bytes : int
        The most bytes of samples (and their block tables) kept; 0 keeps nothing.

    Attributes
    ----------
    max_bytes : int
    cached_bytes : int
        The bytes held now, never more than ``max_bytes``.
    """

    def __init__(self, max_bytes: int = DEFAULT_CACHE_BYTES):
        if max_bytes < 0:
            raise ValueError(f"max_bytes must be >= 0, got {max_bytes}")
        self._lru = LRUCache(maxsize=max_bytes, getsizeof=_piece_bytes)

    @property
    def max_bytes(self) -> int:
        """The most bytes kept."""
        return int(self._lru.maxsize)

    @property
    def cached_bytes(self) -> int:
        """The bytes held now."""
        return int(self._lru.currsize)

    def __len__(self) -> int:
        return len(self._lru)

    def __contains__(self, key) -> bool:
        return key in self._lru

    def put(self, key: tuple, piece: Piece) -> None:
        """Keep ``piece`` under ``key``, letting the least recently used go to make room.

        A piece whose arrays take more than ``max_bytes`` is not kept.

        Parameters
        ----------
        key : tuple
            ``(topic, lo, hi)``: the full topic and the sample-clock span the piece was cut
            to (None: unbounded).
        piece : Piece
            The channel's checked samples in that span.
        """
        # one larger than the bound would evict everything and still not fit
        if _piece_bytes(piece) <= self.max_bytes:
            self._lru[key] = piece

    def take(self, key: tuple) -> Piece | None:
        """The piece kept under ``key``, removed from the cache.

        Parameters
        ----------
        key : tuple
            ``(topic, lo, hi)``, as given to :meth:`put`.

        Returns
        -------
        Piece or None
            The piece, now the caller's; None if none is kept under ``key``.
        """
        return self._lru.pop(key, None)

    def clear(self) -> None:
        """Let every kept piece go."""
        self._lru.clear()


class Recording:
    """One recording, opened by :func:`read`; the samples stay in the file until asked for.

    Parameters
    ----------
    con : Container
        The opened file (:func:`~recordings.index.open_container`, or a salvage scan).
    layout : Layout
        Its layout, free of violations, with a session that names ``kind``, ``racket``
        and ``synthetic``.
    salvage_report : SalvageReport, optional
        What a salvage read recovered and lost; None for an intact file.
    cache_bytes : int, optional
        The bound of :attr:`channel_cache`, in bytes (256 MiB by default; 0 keeps none).

    Attributes
    ----------
    path : pathlib.Path
    session : dict of str
        The ``session`` metadata record as stored.
    kind, racket_id : str
    synthetic : bool
    start_time_ns : int
        The session's clock origin, the log time of sample 0, in ns.
    points : dict
        Point id -> ``{"x_mm": float, "y_mm": float, "label": str}`` (empty if no record).
    points_record : bool
        Whether the file has a ``points`` record (it may be empty).
    racket_properties : dict of float or None
    channels : dict
        Sensor topic -> channel metadata (dict of str).
    sensor_topics, event_topics : list of str
    fs_hz : float
        The common sample rate of the sensor channels (NaN if there are none).
    salvage_report : SalvageReport or None
    channel_cache : ChannelCache
        The channels decoded alongside another one, kept for their own read (at most
        ``cache_bytes`` of :func:`read`; ``channel_cache.clear()`` lets them go).

    Notes
    -----
    Times are in seconds from ``start_time_ns``: sample ``n`` is at ``t_s = n / fs_hz``.
    Rules about the samples (log_time on the shared clock, no overlapping blocks, no NaN)
    and about the events are checked as the data is decoded: a query raises
    :class:`RecordingError` at the first block that breaks one. :func:`recordings.check`
    decodes everything and lists every violation. The few most recently decompressed chunks
    are kept, so that reading the same span of several channels decompresses each chunk
    once; :meth:`read_channels` reads several whole channels in one pass over the file.

    When the chunks read for a channel's span hold other channels too (another writer's
    layout, every channel's blocks interleaved in each chunk), :meth:`samples` and
    :meth:`read_channels` decode those channels' samples of the same span in the same pass
    and keep them in :attr:`channel_cache` (bounded in bytes) until they are asked for:
    reading such a file channel by channel decompresses, CRC-checks and decodes each chunk
    once, whichever channel asks first. A channel decoded alongside that breaks a rule is
    not kept: its own read raises as it would have. :meth:`iter_blocks` streams and keeps
    nothing.
    """

    def __init__(self, con: Container, layout: Layout, salvage_report=None, *,
                 cache_bytes: int = DEFAULT_CACHE_BYTES):
        self._con = con
        self._layout = layout
        self._cache = ChunkCache(_CACHED_CHUNKS)
        self.channel_cache = ChannelCache(cache_bytes)
        self.path = con.path
        self.session = dict(layout.session)
        self.kind = self.session["kind"]
        self.racket_id = self.session["racket"]
        self.synthetic = self.session["synthetic"] == "true"
        self.start_time_ns = layout.start_time_ns
        self.points = {k: dict(v) for k, v in (layout.points or {}).items()}
        self.points_record = layout.points is not None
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
    def _sensor(self, topic: str) -> str:
        full = topic if topic.startswith("/") else SENSOR_TOPIC_PREFIX + topic
        if full not in self._layout.sensors:
            raise ValueError(f"{self.path}: no sensor channel {topic!r}; the sensors are "
                             f"{self.sensor_topics}")
        return full

    def _event(self, topic: str) -> str:
        full = topic if topic.startswith("/") else f"/events/{topic}"
        if full not in EVENT_TOPICS:
            raise ValueError(f"{self.path}: event topic must be one of {list(EVENT_TOPICS)}, "
                             f"got {topic!r}")
        return full

    def full_scale(self, topic: str) -> float:
        """The channel's full scale, in its unit.

        Parameters
        ----------
        topic : str
            ``"/daq/grip"`` or ``"grip"``.

        Returns
        -------
        float
            The ``full_scale`` of the channel's metadata, in the channel's unit (N or
            m/s^2): the largest magnitude it records.

        Raises
        ------
        ValueError
            When the recording has no such sensor channel.
        """
        return float(self.channels[self._sensor(topic)]["full_scale"])

    # -- access --------------------------------------------------------------------------
    def _chunks(self) -> ChunkReader:
        return ChunkReader(self._con, self._cache)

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

    def _pieces(self, topics: list[str], start_s=None, end_s=None):
        """The checked pieces (one a channel and chunk) of ``topics`` within the span."""
        lo, hi = self._sample_bounds(start_s, end_s)
        if lo is not None and hi is not None and hi <= lo:
            return
        with self._chunks() as chunks:
            yield from sensor_pieces(chunks, self._layout, topics, lo, hi,
                                     on_violation=raise_violation(self.path))

    def _channels(self, topics: list[str], start_s=None, end_s=None) -> dict[str, Piece]:
        """All checked samples of each of ``topics`` within the span, in one pass; those
        kept in :attr:`channel_cache` are taken from it, and the other channels that the
        chunks read hold are decoded alongside and kept."""
        lo, hi = self._sample_bounds(start_s, end_s)
        if lo is not None and hi is not None and hi <= lo:
            return {t: Piece(t, np.empty(0, np.int64), np.empty(0, np.int64),
                             np.empty(0, np.float32)) for t in topics}
        cache = self.channel_cache
        # opened first, even when every piece is kept: a file that changed is refused
        with self._chunks() as chunks:
            kept = {t: cache.take((t, lo, hi)) for t in topics}
            pieces = {t: p for t, p in kept.items() if p is not None}
            rest = [t for t in topics if t not in pieces]
            if rest:
                spare = [t for t in self._layout.sensors
                         if t not in topics and (t, lo, hi) not in cache]
                found = sensor_channels(chunks, self._layout, rest, lo, hi,
                                        on_violation=raise_violation(self.path), spare=spare,
                                        spare_bytes=cache.max_bytes)
                for t, piece in found.items():
                    if t in rest:
                        pieces[t] = piece
                    else:
                        cache.put((t, lo, hi), piece)
        return {t: pieces[t] for t in topics}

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
            ``first_sample`` and the block's float32 samples (a new array, not a view of
            the file).
        """
        for piece in self._pieces([self._sensor(topic)], start_s, end_s):
            yield from piece.blocks()

    def read_channels(self, topics=None, start_s=None, end_s=None) -> dict[str,
                                                                            ChannelSamples]:
        """Several channels' samples in one pass over the file.

        Parameters
        ----------
        topics : list of str, optional
            Sensor topics (``"/daq/grip"`` or ``"grip"``); all sensors by default.
        start_s, end_s : float, optional
            Only samples with ``start_s <= t_s < end_s``.

        Returns
        -------
        dict
            Full topic -> :class:`ChannelSamples`, in the order asked.

        Notes
        -----
        Each chunk is decompressed and CRC-checked once however many of the channels it
        holds; so is it by :meth:`samples` of each channel in turn, while the channels
        decoded alongside the first fit in :attr:`channel_cache`.
        """
        full = [self._sensor(t) for t in (self.sensor_topics if topics is None else topics)]
        full = list(dict.fromkeys(full))
        return {t: _channel_samples(self.path, self.fs_hz, p)
                for t, p in self._channels(full, start_s, end_s).items()}

    def samples(self, topic: str, start_s=None, end_s=None) -> tuple[np.ndarray, np.ndarray]:
        """A channel's samples and their times, whole or for ``start_s <= t_s < end_s``.

        Parameters
        ----------
        topic : str
            ``"/daq/grip"`` or ``"grip"``.
        start_s, end_s : float, optional
            Bounds of the span, in seconds from ``start_time_ns``; None leaves that side
            unbounded.

        Returns
        -------
        t_s : numpy.ndarray of float64, shape (n,)
            Seconds from ``start_time_ns`` (``n / fs_hz``; gaps in the recording show as
            jumps in ``t_s``).
        values : numpy.ndarray of float32, shape (n,)
            The samples, in the channel's unit (N or m/s^2).

        Raises
        ------
        ValueError
            When the recording has no such sensor channel.
        RecordingError
            When a block of the span breaks a rule of the format or a chunk is damaged.
        """
        full = self._sensor(topic)
        channel = _channel_samples(self.path, self.fs_hz,
                                   self._channels([full], start_s, end_s)[full])
        if not len(channel.values):
            return np.empty(0), channel.values
        return channel.t_s, channel.values

    def n_samples(self, topic: str) -> int:
        """How many samples the channel holds (gaps not counted).

        The first call decodes and checks every block of the channel; the count is kept.

        Parameters
        ----------
        topic : str
            ``"/daq/grip"`` or ``"grip"``.

        Returns
        -------
        int
            The number of samples.

        Raises
        ------
        ValueError
            When the recording has no such sensor channel.
        RecordingError
            When a block breaks a rule of the format or a chunk is damaged.
        """
        full = self._sensor(topic)
        if self._n_samples.get(full) is None:
            self._n_samples[full] = sum(int(p.lengths.sum()) for p in self._pieces([full]))
        return self._n_samples[full]

    @property
    def duration_s(self) -> float:
        """Time from sample 0 to the end of the last block of any sensor channel."""
        if self._duration_s is None:
            end = 0
            for topic, cid in self._layout.sensors.items():
                with self._chunks() as chunks:
                    entries = channel_entries(chunks, cid)
                if len(entries):
                    last_s = max((int(entries[-1, 0]) - self.start_time_ns) / 1e9, 0.0)
                    for piece in self._pieces([topic], start_s=last_s):
                        end = max(end, int((piece.firsts + piece.lengths).max()))
            self._duration_s = end / self.fs_hz if end else 0.0
        return self._duration_s

    def events(self, topic: str) -> list[tuple[float, dict]]:
        """The events of ``topic`` ("/events/point" or "point"...) as (t_s, payload).

        The first call decodes and checks the channel's events; they are kept.

        Parameters
        ----------
        topic : str
            ``"/events/point"``, ``"point"``, ``"/events/stroke"`` or ``"stroke"``.

        Returns
        -------
        list of (float, dict)
            ``t_s``, the event's log time in seconds from ``start_time_ns``, and a copy of
            its payload, in log-time order; empty when the file has no such channel.

        Raises
        ------
        ValueError
            When ``topic`` is not one of the format's event topics.
        RecordingError
            When an event breaks its schema or a chunk is damaged.
        """
        full = self._event(topic)
        if full not in self._layout.events:
            return []
        if full not in self._events:
            with self._chunks() as chunks:
                found = channel_events(chunks, self._layout, full,
                                       on_violation=raise_violation(self.path))
            self._events[full] = [((t - self.start_time_ns) / 1e9, obj) for t, obj in found]
        return [(t, dict(obj)) for t, obj in self._events[full]]


def read(path, *, salvage: bool = False, cache_bytes: int = DEFAULT_CACHE_BYTES) -> Recording:
    """Open a recording of format ``wristshock-daq/1``.

    Parameters
    ----------
    path : str or os.PathLike
        The MCAP file; it is only read.
    salvage : bool, optional
        Read a truncated, unfinished or damaged file: every intact chunk is recovered in
        order (and what decodes of a cut last chunk); ``salvage_report`` says what was lost.
        False by default.
    cache_bytes : int, optional
        The most bytes of decoded samples the recording keeps for channels decoded
        alongside another one (:class:`ChannelCache`; 256 MiB by default, 0 keeps none and
        decodes only what is asked). Memory stays bounded whatever the size of the file:
        beyond the channels asked for, a read holds at most ``cache_bytes`` kept and as
        much again of channels being decoded alongside.

    Returns
    -------
    Recording
        The opened recording; no chunk is decoded yet.

    Raises
    ------
    RecordingError
        The file breaks a rule of the format (the message names the file, the record and
        the rule), or is truncated/unfinished/damaged and ``salvage`` is False; with
        ``salvage``, when no intact chunk is found.

    Notes
    -----
    Opening reads the footer, the summary (CRC-checked), the header and the metadata
    records, and checks the data section CRC; it decodes no chunk. Samples are decoded on
    demand, only from the chunks whose index says they hold the channel and time span.
    """
    if salvage:
        con, report = salvage_container(path)
        if not con.chunks:
            raise RecordingError(con.path, "file", "nothing to salvage: no intact chunk "
                                 "was found", "; ".join(report.describe()))
    else:
        con, report = open_container(path), None
    layout, problems = read_layout(con)
    if problems:
        raise problems[0].error(con.path)
    return Recording(con, layout, report, cache_bytes=cache_bytes)
