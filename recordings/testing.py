"""Small recordings with known content, for tests and benchmarks (of this project and others).

:func:`write_example` writes a recording through :class:`recordings.Writer` and returns
what it wrote, so that a test can compare what it reads back with the truth.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from recordings.writer import Writer

EXAMPLE_POINTS = {
    "G": {"x_mm": 70.0, "y_mm": 0.0, "label": "grip"},
    "P01": {"x_mm": 300.0, "y_mm": 0.0, "label": "throat"},
    "P02": {"x_mm": 550.0, "y_mm": 40.0, "label": "face, off axis"},
}
EXAMPLE_RACKET = {"length_mm": 686.0, "mass_g": 310.5, "cg_from_butt_mm": 330.0}


@dataclass(frozen=True)
class ExampleTruth:
    """What :func:`write_example` wrote.

    Attributes
    ----------
    blocks : dict
        Sensor name -> list of (first_sample, samples) blocks as passed to
        ``write_samples`` (float32 arrays).
    events : dict
        Events per topic (``/events/point``, ``/events/stroke``) as (t_s, payload), ``t_s``
        in seconds from ``start_time_ns``.
    writer_kwargs : dict
        The writer's keyword arguments.
    sensors : dict
        Sensor name -> the keyword arguments of its ``add_sensor`` call (without
        ``sample_rate_hz``).
    """

    blocks: dict
    events: dict
    writer_kwargs: dict
    sensors: dict

    def samples(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """All samples of a sensor in order, with their sample indices.

        Parameters
        ----------
        name : str
            The sensor (``hammer``, ``G``, ``grip`` ...).

        Returns
        -------
        n : numpy.ndarray of int64, shape (k,)
            Sample-clock index of each sample (gaps show as jumps).
        values : numpy.ndarray of float32, shape (k,)
            The samples, in the sensor's unit.
        """
        blocks = self.blocks[name]
        n = np.concatenate([first + np.arange(len(x)) for first, x in blocks])
        return n, np.concatenate([x for _, x in blocks]).astype(np.float32)


def write_example(path, *, kind="hammer_test", duration_s=2.0, fs_hz=1024.0,
                  compression="zstd", seed=0, gap_s=None, chunk_seconds=1.0,
                  block_lengths=None, start_time_ns=1_700_000_000_000_000_000,
                  sensors=None) -> ExampleTruth:
    """Write a small recording with random float32 samples and a few events.

    Events are written every 0.37 s from 0.1 s: point events cycling through ``P01``,
    ``P02`` and ``G`` for a hammer test, stroke events for strokes.

    Parameters
    ----------
    path : path-like
        The recording to write.
    kind : {"hammer_test", "strokes"}, optional
        The session's kind, ``hammer_test`` by default (with :data:`EXAMPLE_POINTS`).
    duration_s, fs_hz : float, optional
        The length in seconds (2.0 by default) and the sample rate in Hz (1024.0 by
        default); every channel gets ``round(duration_s * fs_hz)`` samples but those of
        the gap.
    compression : {"zstd", "lz4", "none"}, optional
        The chunks' compression, ``zstd`` by default.
    seed : int, optional
        Seed of the random samples (standard normal times 10), 0 by default.
    gap_s : (float, float), optional
        A span with no samples in every channel (a gap in the recording), ``(start_s,
        end_s)`` in seconds from ``start_time_ns``; none by default.
    chunk_seconds : float, optional
        The writer's ``chunk_seconds``, in seconds (1.0 by default).
    block_lengths : dict, optional
        Sensor name -> samples per ``write_samples`` call (default: different per sensor).
    start_time_ns : int, optional
        Log time of sample 0, in ns (``1_700_000_000_000_000_000`` by default).
    sensors : dict, optional
        Sensor name -> add_sensor keyword arguments (default: the hammer test's hammer, G
        and T or the strokes' grip and wrist).

    Returns
    -------
    ExampleTruth
        What was written, to compare with what is read back.
    """
    rng = np.random.default_rng(seed)
    if sensors is None:
        accel = {"quantity": "acceleration", "unit": "m/s^2", "full_scale": 4905.0}
        if kind == "hammer_test":
            sensors = {
                "hammer": {"quantity": "force", "unit": "N", "full_scale": 2224.0,
                           "point": "roving", "sensor": "PCB 086C03 #1234",
                           "sensitivity": "2.25 mV/N"},
                "G": {**accel, "point": "G", "direction": "+z"},
                "T": {**accel, "point": "P02", "direction": "-z"},
            }
        else:
            sensors = {"grip": {**accel, "point": "G"}, "wrist": {**accel, "point": "G"}}
    if block_lengths is None:
        block_lengths = {name: 1000 + 777 * i for i, name in enumerate(sensors)}
    kwargs = dict(kind=kind, racket="IS-10", start_time_ns=start_time_ns,
                  created="2026-12-13T04:00:00+00:00", synthetic=True,
                  generator=f"recordings.testing.write_example(seed={seed})",
                  extra_session={"operator": "test", "description": "example ünïcode"},
                  points=EXAMPLE_POINTS if kind == "hammer_test" else None,
                  racket_properties=EXAMPLE_RACKET, compression=compression,
                  chunk_seconds=chunk_seconds)
    n_total = int(round(duration_s * fs_hz))
    gap = None if gap_s is None else (int(gap_s[0] * fs_hz), int(gap_s[1] * fs_hz))
    blocks = {name: [] for name in sensors}
    events = {"/events/point": [], "/events/stroke": []}
    with Writer(path, **kwargs) as w:
        for name, kw in sensors.items():
            w.add_sensor(name, sample_rate_hz=fs_hz, **kw)
        cursors = {name: 0 for name in sensors}
        next_event_s = 0.1
        while any(c < n_total for c in cursors.values()):
            # interleave channels in time order, as a DAQ would
            name = min(cursors, key=cursors.get)
            first = cursors[name]
            stop = min(first + block_lengths[name], n_total)
            if gap and first < gap[1] and stop > gap[0]:
                stop = min(stop, gap[0]) if first < gap[0] else gap[1]
                if first >= gap[0]:
                    cursors[name] = gap[1]
                    continue
            x = (rng.standard_normal(stop - first) * 10).astype(np.float32)
            w.write_samples(name, first, x)
            blocks[name].append((first, x))
            cursors[name] = stop
            while next_event_s * fs_hz < min(cursors.values()):
                if kind == "hammer_test":
                    payload = {"point": ["P01", "P02", "G"][len(events["/events/point"]) % 3]}
                    w.write_event("point", next_event_s, payload)
                    events["/events/point"].append((next_event_s, payload))
                else:
                    payload = {"relative_speed_m_s": 20.0 + next_event_s,
                               "impact_x_mm": 520.0, "impact_y_mm": -10.0,
                               "label": "flat forehand"}
                    w.write_event("stroke", next_event_s, payload)
                    events["/events/stroke"].append((next_event_s, payload))
                next_event_s += 0.37
    return ExampleTruth(blocks, events, kwargs, sensors)


def start_foreign_grip_session(mcap_writer, *, racket="R", start_time_ns=0,
                               created="2026-01-01", full_scale="10") -> int:
    """Begin a strokes recording on a bare ``mcap.writer.Writer``, as another program would.

    On the writer (already started): the ``session`` metadata of a strokes recording and
    one ``/daq/grip`` channel at 1000 Hz, as another program that follows the format would
    write them. For tests of what the reader makes of files this package did not write.

    Parameters
    ----------
    mcap_writer : mcap.writer.Writer
        A started writer; the messages and ``finish()`` are the caller's.
    racket : str, optional
        The session's ``racket``, ``"R"`` by default.
    start_time_ns : int, optional
        The session's ``start_time_ns``, in ns (0 by default).
    created : str, optional
        The session's ``created``, ``"2026-01-01"`` by default.
    full_scale : str, optional
        The channel's ``full_scale`` as written, in m/s^2 (``"10"`` by default).

    Returns
    -------
    int
        The channel id for ``add_message``.
    """
    from recordings.schema import SCHEMA_NAME, sample_block_descriptor_set

    mcap_writer.add_metadata("session", {
        "profile": "wristshock-daq/1", "kind": "strokes", "racket": racket,
        "start_time_ns": str(start_time_ns), "created": created, "synthetic": "false"})
    schema_id = mcap_writer.register_schema(SCHEMA_NAME, "protobuf",
                                            sample_block_descriptor_set())
    return mcap_writer.register_channel("/daq/grip", "protobuf", schema_id, {
        "quantity": "acceleration", "unit": "m/s^2", "sample_rate_hz": "1000",
        "full_scale": full_scale, "point": "G"})


def write_interleaved(path, *, duration_s: float, fs_hz: float = 51200.0,
                      sensors=("grip", "wrist", "elbow", "forearm"), compression="lz4",
                      block_samples: int = 4096, chunk_bytes: int = 1 << 20, seed: int = 0,
                      start_time_ns: int = 0, values: dict | None = None) -> dict:
    """Write a strokes recording the way another MCAP writer following the format may.

    That is: the plain mcap library, the protobuf library's ``SampleBlock`` class for the
    payloads, every channel's blocks interleaved in chunks of about ``chunk_bytes`` (the
    mcap writer's own chunking), ``block_samples`` samples a block.

    Parameters
    ----------
    path : path-like
        The recording to write.
    duration_s : float
        The length, in seconds.
    fs_hz : float, optional
        The sample rate in Hz, 51200.0 by default (written as ``repr(float(fs_hz))``).
    sensors : iterable of str, optional
        The sensor names (acceleration channels, each at the point of its name);
        ``grip``, ``wrist``, ``elbow`` and ``forearm`` by default.
    compression : {"lz4", "zstd", "none"}, optional
        The chunks' compression, ``lz4`` by default.
    block_samples : int, optional
        Samples a block (the last may be shorter), 4096 by default.
    chunk_bytes : int, optional
        The mcap writer's chunk size, in bytes of uncompressed data (1 MiB by default).
    seed : int, optional
        Seed of the noise, 0 by default.
    start_time_ns : int, optional
        Log time of sample 0, in ns (0 by default).
    values : dict, optional
        Sensor name -> the samples to write (``round(duration_s * fs_hz)`` of each); by
        default standard normal noise.

    Returns
    -------
    dict
        Sensor topic -> the float32 samples written.

    Notes
    -----
    As the mcap library writes by default, the chunks have their CRCs and the data section
    has none: a damaged chunk is found when it is read, not when the file is opened.
    """
    from mcap.writer import CompressionType
    from mcap.writer import Writer as McapWriter

    from recordings.rules import clock_ns
    from recordings.schema import SCHEMA_NAME, sample_block_class, sample_block_descriptor_set

    kinds = {"lz4": CompressionType.LZ4, "zstd": CompressionType.ZSTD,
             "none": CompressionType.NONE}
    cls = sample_block_class()
    rng = np.random.default_rng(seed)
    n_total = int(round(duration_s * fs_hz))
    truth = {f"/daq/{name}": rng.standard_normal(n_total).astype(np.float32)
             for name in sensors}
    for name, x in (values or {}).items():
        truth[f"/daq/{name}"] = np.asarray(x, dtype=np.float32)
        if len(truth[f"/daq/{name}"]) != n_total:
            raise ValueError(f"values of {name}: {len(x)} samples, not {n_total}")
    fs_text = repr(float(fs_hz))
    with open(path, "wb") as f:
        w = McapWriter(f, chunk_size=chunk_bytes, compression=kinds[compression])
        w.start(profile="wristshock-daq/1", library="another writer")
        w.add_metadata("session", {
            "profile": "wristshock-daq/1", "kind": "strokes", "racket": "R",
            "start_time_ns": str(start_time_ns), "created": "2026-01-01T00:00:00",
            "synthetic": "false"})
        schema_id = w.register_schema(SCHEMA_NAME, "protobuf", sample_block_descriptor_set())
        ids = {topic: w.register_channel(topic, "protobuf", schema_id, {
            "quantity": "acceleration", "unit": "m/s^2", "sample_rate_hz": fs_text,
            "full_scale": "5000", "point": topic.rsplit("/", 1)[1]}) for topic in truth}
        for first in range(0, n_total, block_samples):
            t = clock_ns(start_time_ns, first, fs_text)
            for topic, x in truth.items():
                msg = cls(first_sample=first, samples=x[first:first + block_samples])
                w.add_message(ids[topic], log_time=t, data=msg.SerializeToString(),
                              publish_time=t)
        w.finish()
    return truth
