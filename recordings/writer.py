"""The streaming writer of ``wristshock-daq/1`` recordings."""

from __future__ import annotations

import json
import os
from datetime import datetime, timezone
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter

from recordings import rules
from recordings.errors import RecordingError, Violation
from recordings.files import OUTPUT_MODE, refuse_directory
from recordings.schema import (
    EVENT_SCHEMAS,
    EVENT_TOPICS,
    KINDS,
    MAX_BLOCK_SAMPLES,
    PROFILE,
    SCHEMA_NAME,
    SENSOR_TOPIC_PREFIX,
    encode_block,
    event_schema_bytes,
    sample_block_descriptor_set,
)

_COMPRESSIONS = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4,
                 "none": CompressionType.NONE, None: CompressionType.NONE}
# The mcap writer also closes a chunk when its uncompressed size passes this; the time rule
# (chunk_seconds) normally closes it first (4 channels at 51.2 kHz make 0.8 MB a second).
_MAX_CHUNK_BYTES = 16 * 1024 * 1024


def _text(value) -> str:
    """Metadata text of a value: floats (numpy's too) as their shortest round-trip repr."""
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, np.integer):
        return str(int(value))
    return str(value)


def _library_name() -> str:
    # The distribution's version, read without importing the wristshock application package
    # (recordings must not import it).
    try:
        return f"wristshock {version('wristshock')}"
    except PackageNotFoundError:
        return "wristshock"


def _partial_path(path: Path) -> Path:
    return path.with_name(path.name + ".partial")


class Writer:
    """Write one recording, streaming, as a context manager.

    Parameters
    ----------
    path : str or os.PathLike
        The final file name. The writer writes ``PATH.partial`` and renames it to ``PATH``
        when the ``with`` block exits without an exception; after an exception the
        ``.partial`` file stays (with every complete chunk) for salvage. This is the
        format's own mechanism (a ``.partial`` that the salvage reader can open), not
        :func:`recordings.files.atomic_path`; both files have mode 0644 like every output.
    kind : {"hammer_test", "strokes"}
        The session's kind.
    racket : str
        Racket id.
    start_time_ns : int, optional
        Log time of sample 0, in integer ns (0 by default).
    created : str, optional
        ISO 8601 date-time of the session; now (UTC) by default.
    synthetic : bool, optional
        Whether the data was made by a simulator (False by default).
    generator : str, optional
        Command and seed that made synthetic data (required when ``synthetic``).
    extra_session : dict of str, optional
        Further session keys (``operator``, ``daq``, ``description``, ``player``, ``stroke``).
    points : dict, optional
        Point id -> ``{"x_mm", "y_mm", "label"}`` (mm; ``label`` optional); required for a
        hammer test. Every point must lie on the racket or, behind the butt, on the player
        (:func:`recordings.rules.check_point_places`).
    racket_properties : dict of numbers, optional
        The ``racket`` metadata record, each key naming its unit (``length_mm``, ``mass_g``
        ...).
    compression : {"zstd", "lz4", "none"}, optional
        The chunks' compression, ``zstd`` by default (None is taken as ``none``).
    chunk_seconds : float, optional
        A chunk is closed (compressed and written to disk) before it would span this much
        data time, so that a crash loses at most about this much; in seconds, 1.0 by
        default.

    Raises
    ------
    ValueError
        When an argument breaks a rule of the format (the message names the argument and
        the rule).
    IsADirectoryError
        When ``path`` is an existing directory.

    Notes
    -----
    Metadata records are written first, outside the chunks, so that a truncated file
    keeps them. Each chunk holds one channel's messages of at most ``chunk_seconds``, so
    that a reader that wants one channel (or one span) decompresses only its chunks. The
    mcap library writes Schema and Channel records into the chunk that is open when a
    channel is registered (the first chunk for sensors added before data).
    Samples are converted to float32; a block's ``log_time`` is
    ``start_time_ns + round(first_sample * 1e9 / sample_rate_hz)`` computed exactly.
    The data section CRC is enabled so that readers can detect damage outside chunks.
    """

    def __init__(self, path, *, kind, racket, start_time_ns=0, created=None, synthetic=False,
                 generator=None, extra_session=None, points=None, racket_properties=None,
                 compression="zstd", chunk_seconds=1.0):
        self.path = Path(path)
        refuse_directory(self.path)
        self.partial_path = _partial_path(self.path)
        if compression not in _COMPRESSIONS:
            raise ValueError(f"compression must be 'zstd', 'lz4' or 'none', got {compression!r}")
        if not chunk_seconds > 0:
            raise ValueError(f"chunk_seconds must be > 0, got {chunk_seconds!r}")
        if kind not in KINDS:
            raise ValueError(f"kind must be one of {list(KINDS)}, got {kind!r}")
        if isinstance(start_time_ns, bool) or not isinstance(start_time_ns, (int, np.integer)) \
                or start_time_ns < 0:
            raise ValueError(f"start_time_ns must be a non-negative integer, got "
                             f"{start_time_ns!r}")
        self.compression = compression
        self.chunk_seconds = float(chunk_seconds)
        self.start_time_ns = int(start_time_ns)
        session = {
            "profile": PROFILE,
            "kind": kind,
            "racket": str(racket),
            "start_time_ns": str(self.start_time_ns),
            "created": created if created is not None
            else datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "synthetic": "true" if synthetic else "false",
        }
        if generator is not None:
            session["generator"] = str(generator)
        for key, value in (extra_session or {}).items():
            if key in session:
                raise ValueError(f"extra_session must not redefine session key {key!r}")
            session[str(key)] = str(value)
        self._raise_first(rules.check_session(session), "session")
        self.session = session
        self.points_meta = None
        self.points = None
        if points is not None:
            self.points_meta = {}
            for pid, p in points.items():
                try:
                    obj = {"x_mm": float(p["x_mm"]), "y_mm": float(p["y_mm"]),
                           "label": str(p.get("label", ""))}
                except (KeyError, TypeError, ValueError):
                    raise ValueError(f"points[{pid!r}] must have numbers x_mm and y_mm, got "
                                     f"{p!r}") from None
                self.points_meta[str(pid)] = json.dumps(obj, separators=(",", ":"))
            self.points, problems = rules.parse_points(self.points_meta)
            self._raise_first(problems, "points")
        elif kind == "hammer_test":
            raise ValueError("points is required for a hammer_test")
        self.racket_meta = None
        if racket_properties is not None:
            self.racket_meta = {str(k): _text(v) for k, v in racket_properties.items()}
            self._raise_first(rules.parse_racket(self.racket_meta)[1], "racket_properties")
        # what check() reports, the writer does not write: a point off the racket
        self._racket = rules.parse_racket(self.racket_meta)[0] if self.racket_meta else None
        self._raise_first(rules.check_point_places(self.points, self._racket), "points")
        self._mcap = None
        self._stream = None
        self._sensors = {}      # name -> dict(channel_id, fs_text, end, sequence, meta)
        self._events = {}       # topic -> [channel_id, sequence]
        self._block_schema_id = None
        self._fs_text = None
        self._window_first_ns = None
        self._pending = {}          # channel id -> [(log_time, data, sequence)]
        self._pending_bytes = 0
        self._closed = False

    @staticmethod
    def _raise_first(problems: list[Violation], argument: str) -> None:
        if problems:
            raise ValueError(f"{argument}: {problems[0].describe()}")

    # -- context manager -----------------------------------------------------------------
    def __enter__(self) -> Writer:
        self.open()
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()

    def open(self) -> None:
        """Create ``PATH.partial`` and write the header and the metadata records."""
        if self._stream is not None:
            raise RuntimeError(f"{self.path}: writer is already open")
        # a missing folder is made, as for every other output of the toolkit
        self.partial_path.parent.mkdir(parents=True, exist_ok=True)
        self._stream = open(self.partial_path, "wb")
        # the mode of every output, whatever the umask (recordings are shared)
        os.fchmod(self._stream.fileno(), OUTPUT_MODE)
        self._mcap = McapWriter(self._stream, chunk_size=_MAX_CHUNK_BYTES,
                                compression=_COMPRESSIONS[self.compression],
                                enable_crcs=True, enable_data_crcs=True)
        self._mcap.start(profile=PROFILE, library=_library_name())
        self._mcap.add_metadata("session", self.session)
        if self.points_meta is not None:
            self._mcap.add_metadata("points", self.points_meta)
        if self.racket_meta is not None:
            self._mcap.add_metadata("racket", self.racket_meta)

    def _require_open(self) -> None:
        if self._stream is None or self._closed:
            raise RuntimeError(f"{self.path}: the writer is not open (use it in a with block)")

    # -- channels ------------------------------------------------------------------------
    def add_sensor(self, name, *, quantity, unit, sample_rate_hz, full_scale, point,
                   direction="+z", sensor=None, sensitivity=None,
                   extra_metadata=None) -> str:
        """Register sensor channel ``/daq/<name>``; returns the topic.

        Parameters
        ----------
        name : str
            The sensor; the topic is ``/daq/<name>``.
        quantity, unit : str
            ``force`` in ``N`` or ``acceleration`` in ``m/s^2``.
        sample_rate_hz : float or str
            The same for every sensor of the session. Stored as text: a str is kept as is,
            a float as its shortest repr.
        full_scale : float or str
            Largest magnitude the channel can record, in its unit.
        point : str
            Point id where the sensor sits (``roving`` for the hammer).
        direction : str or None
            Measuring direction, ``+z`` by default; None leaves the key out.
        sensor, sensitivity : str, optional
            Informational (model and serial; nominal sensitivity such as ``2.25 mV/N``).
        extra_metadata : dict of str, optional
            Further channel metadata keys, kept as they are.

        Returns
        -------
        str
            The topic, ``/daq/<name>``.

        Raises
        ------
        ValueError
            When the sensor is already registered, its metadata breaks a channel rule, or
            its ``sample_rate_hz`` differs from the first sensor's.
        RuntimeError
            When the writer is not open.
        """
        self._require_open()
        name = str(name)
        if name in self._sensors:
            raise ValueError(f"sensor {name!r} is already registered")
        topic = SENSOR_TOPIC_PREFIX + name
        fs_text = _text(sample_rate_hz)
        meta = {"quantity": str(quantity), "unit": str(unit), "sample_rate_hz": fs_text,
                "full_scale": _text(full_scale), "point": str(point)}
        if direction is not None:
            meta["direction"] = str(direction)
        if sensor is not None:
            meta["sensor"] = str(sensor)
        if sensitivity is not None:
            meta["sensitivity"] = str(sensitivity)
        for key, value in (extra_metadata or {}).items():
            if key in meta:
                raise ValueError(f"add_sensor({name!r}): extra_metadata must not redefine "
                                 f"{key!r}")
            meta[str(key)] = str(value)
        problems = rules.check_sensor_channel(topic, meta)
        if self._fs_text is not None and float(fs_text) != float(self._fs_text):
            problems.append(Violation(f"channel {topic}", "all sensor channels must have the "
                                      f"same sample_rate_hz ({self._fs_text})", fs_text))
        self._raise_first(problems, f"add_sensor({name!r})")
        if self._block_schema_id is None:
            self._block_schema_id = self._mcap.register_schema(
                SCHEMA_NAME, "protobuf", sample_block_descriptor_set())
        channel_id = self._mcap.register_channel(topic, "protobuf", self._block_schema_id,
                                                 meta)
        self._fs_text = self._fs_text or fs_text
        self._sensors[name] = {"channel_id": channel_id, "fs_text": fs_text, "end": 0,
                               "sequence": 0, "meta": meta}
        return topic

    # -- data ----------------------------------------------------------------------------
    def _add_message(self, channel_id: int, log_time: int, data: bytes, sequence: int) -> None:
        # Messages wait in per-channel queues and are written one channel per chunk, so that
        # reading one channel decompresses none of the others' data. The queues are
        # written out before they would span chunk_seconds of data time (at most about a
        # second is lost in a crash) or hold too many bytes.
        limit_ns = self.chunk_seconds * 1e9
        if self._window_first_ns is None:
            self._window_first_ns = log_time
        elif abs(log_time - self._window_first_ns) >= limit_ns or \
                self._pending_bytes + len(data) > _MAX_CHUNK_BYTES:
            self._write_pending()
            self._window_first_ns = log_time
        self._pending.setdefault(channel_id, []).append((log_time, data, sequence))
        self._pending_bytes += len(data)

    def _write_pending(self) -> None:
        """Write the queued messages, one chunk per channel, and flush them to disk."""
        for channel_id, messages in sorted(self._pending.items(), key=lambda kv: kv[1][0][0]):
            for log_time, data, sequence in messages:
                self._mcap.add_message(channel_id=channel_id, log_time=log_time, data=data,
                                       publish_time=log_time, sequence=sequence)
            self._mcap.flush()
        self._pending = {}
        self._pending_bytes = 0

    def write_samples(self, name, first_sample: int, samples) -> None:
        """Write consecutive samples of sensor ``name`` starting at sample ``first_sample``.

        Long arrays are split into blocks of at most 8192 samples. Blocks of one channel must
        come in order without overlap (``first_sample`` >= the end of the previous block);
        a gap is allowed and is a gap in the recording. NaN is refused.

        Parameters
        ----------
        name : str
            The sensor, as given to :meth:`add_sensor`.
        first_sample : int
            Sample-clock index of ``samples[0]``; sample ``n`` is at
            ``n / sample_rate_hz`` seconds from ``start_time_ns``.
        samples : array_like, shape (n,)
            The samples in the channel's unit (N or m/s^2), converted to float32; an empty
            array writes nothing.

        Raises
        ------
        ValueError
            When the sensor is unknown, ``samples`` is not 1-D, the block overlaps an
            earlier one or holds NaN.
        RuntimeError
            When the writer is not open.
        """
        self._require_open()
        if name not in self._sensors:
            raise ValueError(f"write_samples: unknown sensor {name!r}; add it with add_sensor")
        state = self._sensors[name]
        values = np.asarray(samples, dtype=np.float32)
        if values.ndim != 1:
            raise ValueError(f"write_samples({name!r}): samples must be 1-D, got shape "
                             f"{values.shape}")
        first_sample = int(first_sample)
        if first_sample < state["end"]:
            raise ValueError(f"write_samples({name!r}): blocks of a channel must not overlap: "
                             f"first_sample {first_sample} < end of previous block "
                             f"{state['end']}")
        if len(values) and np.isnan(np.min(values)):
            raise ValueError(f"write_samples({name!r}): samples must not be NaN, got "
                             f"{int(np.isnan(values).sum())} NaN")
        for offset in range(0, len(values), MAX_BLOCK_SAMPLES):
            block = values[offset:offset + MAX_BLOCK_SAMPLES]
            n = first_sample + offset
            log_time = rules.clock_ns(self.start_time_ns, n, state["fs_text"])
            self._add_message(state["channel_id"], log_time, encode_block(n, block),
                              state["sequence"])
            state["sequence"] += 1
        state["end"] = max(state["end"], first_sample + len(values))

    def write_event(self, topic_name: str, t_s: float, payload: dict) -> None:
        """Write one event (``topic_name`` "point" or "stroke") at ``t_s`` from start.

        Parameters
        ----------
        topic_name : str
            ``"point"`` (``/events/point``) or ``"stroke"`` (``/events/stroke``).
        t_s : float
            The event's time in seconds from ``start_time_ns``; its log time is
            ``start_time_ns + round(t_s * 1e9)`` ns.
        payload : dict
            The event's JSON object (``{"point": "P07"}``; a stroke's
            ``relative_speed_m_s`` in m/s and ``impact_x_mm``, ``impact_y_mm`` in mm ...),
            checked against its schema, the ``points`` record and, for a stroke, what a
            stroke can be (:func:`recordings.rules.stroke_problems`).

        Raises
        ------
        ValueError
            When ``topic_name`` is unknown, the payload breaks a rule, or ``t_s`` gives a
            negative log time.
        RuntimeError
            When the writer is not open.
        """
        self._require_open()
        topic = f"/events/{topic_name}"
        if topic not in EVENT_TOPICS:
            raise ValueError(f"write_event: topic_name must be 'point' or 'stroke', got "
                             f"{topic_name!r}")
        data = json.dumps(payload, separators=(",", ":")).encode()
        problems = rules.parse_event(topic, data, self.points)[1]
        self._raise_first(problems, f"write_event({topic_name!r})")
        log_time = self.start_time_ns + round(float(t_s) * 1e9)
        if log_time < 0:
            raise ValueError(f"write_event: t_s gives a negative log time, got t_s={t_s!r}")
        if topic == "/events/stroke":
            self._raise_first(rules.check_stroke_annotations([(log_time, payload)],
                                                             self._racket),
                              f"write_event({topic_name!r})")
        if topic not in self._events:
            schema_id = self._mcap.register_schema(EVENT_SCHEMAS[topic][0], "jsonschema",
                                                   event_schema_bytes(topic))
            self._events[topic] = [self._mcap.register_channel(topic, "json", schema_id), 0]
        channel_id, sequence = self._events[topic]
        self._add_message(channel_id, log_time, data, sequence)
        self._events[topic][1] += 1

    # -- end -----------------------------------------------------------------------------
    def close(self) -> None:
        """Finish the file (summary, indexes, statistics) and rename it to its final name."""
        if self._closed:
            return
        self._require_open()
        channels = {SENSOR_TOPIC_PREFIX + n: s["meta"] for n, s in self._sensors.items()}
        problems = rules.check_hammer_points(self.session["kind"], self.points, channels)
        if problems:
            self.abort()
            raise RecordingError(self.partial_path, problems[0].record, problems[0].rule,
                                 problems[0].value)
        self._write_pending()
        self._mcap.finish()
        self._stream.flush()
        os.fsync(self._stream.fileno())
        self._stream.close()
        self._closed = True
        os.replace(self.partial_path, self.path)

    def abort(self) -> None:
        """Write the open chunk and close ``PATH.partial`` without a summary (for salvage)."""
        if self._closed or self._stream is None:
            return
        try:
            self._write_pending()
        finally:
            self._stream.close()
            self._closed = True
