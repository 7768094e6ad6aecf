"""Round trips through recordings.Writer and recordings.read, and interoperability with the
protobuf library and the mcap library."""

from __future__ import annotations

import json
import tracemalloc

import numpy as np
import pytest
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from mcap.reader import make_reader
from mcap.writer import Writer as McapWriter

import recordings
from recordings.index import open_container
from recordings.layout import read_layout
from recordings.schema import (
    SCHEMA_NAME,
    decode_block,
    encode_block,
    sample_block_class,
    sample_block_descriptor_set,
)
from recordings.testing import (
    EXAMPLE_POINTS,
    EXAMPLE_RACKET,
    start_foreign_grip_session,
    write_example,
)


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_round_trip_every_field(tmp_path, compression):
    path = tmp_path / "rt.mcap"
    truth = write_example(path, compression=compression, duration_s=3.0, fs_hz=2048.0)
    rec = recordings.read(path)
    kw = truth.writer_kwargs
    assert rec.path == path
    assert rec.kind == "hammer_test"
    assert rec.racket_id == "IS-10"
    assert rec.synthetic is True
    assert rec.start_time_ns == kw["start_time_ns"]
    assert rec.session == {
        "profile": "wristshock-daq/1", "kind": "hammer_test", "racket": "IS-10",
        "start_time_ns": str(kw["start_time_ns"]), "created": kw["created"],
        "synthetic": "true", "generator": kw["generator"], "operator": "test",
        "description": "example ünïcode"}
    assert rec.points == EXAMPLE_POINTS
    assert rec.racket_properties == EXAMPLE_RACKET
    assert rec.sensor_topics == ["/daq/hammer", "/daq/G", "/daq/T"]
    assert rec.channels["/daq/hammer"] == {
        "quantity": "force", "unit": "N", "sample_rate_hz": "2048.0", "full_scale": "2224.0",
        "point": "roving", "direction": "+z", "sensor": "PCB 086C03 #1234",
        "sensitivity": "2.25 mV/N"}
    assert rec.channels["/daq/T"]["direction"] == "-z"
    assert rec.fs_hz == 2048.0
    assert rec.full_scale("G") == 4905.0
    np.testing.assert_allclose(rec.duration_s, 3.0, rtol=0, atol=0)
    for name in truth.sensors:
        n, expected = truth.samples(name)
        t_s, values = rec.samples(name)
        assert values.dtype == np.float32 and t_s.dtype == np.float64
        np.testing.assert_array_equal(values, expected)
        np.testing.assert_array_equal(t_s, n / 2048.0)
        assert rec.n_samples(f"/daq/{name}") == len(expected)
        got = list(rec.iter_blocks(name))
        assert [f for f, _ in got] == [f for f, _ in truth.blocks[name]]
        for (_, a), (_, b) in zip(got, truth.blocks[name], strict=True):
            np.testing.assert_array_equal(a, b)
    events = rec.events("point")
    assert [p for _, p in events] == [p for _, p in truth.events["/events/point"]]
    np.testing.assert_allclose([t for t, _ in events],
                               [t for t, _ in truth.events["/events/point"]], atol=1e-9)
    assert rec.events("/events/stroke") == []
    assert rec.salvage_report is None
    assert recordings.check(path) == []


def test_strokes_round_trip(tmp_path):
    path = tmp_path / "strokes.mcap"
    truth = write_example(path, kind="strokes", duration_s=2.0, fs_hz=25600.0,
                          block_lengths={"grip": 8192, "wrist": 3000})
    rec = recordings.read(path)
    assert rec.kind == "strokes" and rec.points == {}
    strokes = rec.events("stroke")
    assert len(strokes) == len(truth.events["/events/stroke"]) == 6
    assert strokes[0][1] == {"relative_speed_m_s": 20.1, "impact_x_mm": 520.0,
                             "impact_y_mm": -10.0, "label": "flat forehand"}
    for name in ("grip", "wrist"):
        np.testing.assert_array_equal(rec.samples(name)[1], truth.samples(name)[1])


def test_long_arrays_are_split_into_blocks_of_8192(tmp_path):
    path = tmp_path / "split.mcap"
    x = np.arange(20000, dtype=np.float32)
    with recordings.Writer(path, kind="strokes", racket="TSL") as w:
        w.add_sensor("grip", quantity="acceleration", unit="m/s^2", sample_rate_hz=51200,
                     full_scale=5000, point="G")
        w.write_samples("grip", 100, x)
    rec = recordings.read(path)
    blocks = list(rec.iter_blocks("grip"))
    assert [(f, len(b)) for f, b in blocks] == [(100, 8192), (8292, 8192), (16484, 3616)]
    np.testing.assert_array_equal(np.concatenate([b for _, b in blocks]), x)
    assert rec.channels["/daq/grip"]["sample_rate_hz"] == "51200"


def test_gap_shows_in_t_s_and_is_not_counted(tmp_path):
    path = tmp_path / "gap.mcap"
    truth = write_example(path, duration_s=3.0, fs_hz=1000.0, gap_s=(1.0, 1.5))
    rec = recordings.read(path)
    t_s, values = rec.samples("G")
    assert rec.n_samples("G") == 2500 == len(values)
    np.testing.assert_array_equal(values, truth.samples("G")[1])
    jumps = np.flatnonzero(np.diff(t_s) > 1.5e-3)
    assert len(jumps) == 1
    np.testing.assert_allclose([t_s[jumps[0]], t_s[jumps[0] + 1]], [0.999, 1.5])
    # a span that lies inside the gap is empty, one that straddles it is cut
    assert len(rec.samples("G", 1.1, 1.4)[1]) == 0
    t2, v2 = rec.samples("G", 0.9, 1.6)
    assert len(v2) == 200
    np.testing.assert_allclose([t2[0], t2[-1]], [0.9, 1.599])


@pytest.mark.parametrize("span", [(0.0, 0.5), (0.3337, 2.71), (2.5, None), (None, 0.001),
                                  (1.999, 2.0001), (5.0, 6.0)])
def test_time_span_matches_the_slice(tmp_path, span):
    path = tmp_path / "span.mcap"
    truth = write_example(path, duration_s=3.0, fs_hz=2000.0)
    rec = recordings.read(path)
    n, x = truth.samples("T")
    t_all = n / 2000.0
    lo, hi = span
    keep = np.ones(len(n), bool)
    if lo is not None:
        keep &= t_all >= lo
    if hi is not None:
        keep &= t_all < hi
    t_s, values = rec.samples("/daq/T", start_s=lo, end_s=hi)
    np.testing.assert_array_equal(values, x[keep])
    np.testing.assert_array_equal(t_s, t_all[keep])
    blocks = list(rec.iter_blocks("T", lo, hi))
    np.testing.assert_array_equal(np.concatenate([b for _, b in blocks]) if blocks
                                  else np.empty(0, np.float32), x[keep])


def test_span_decodes_only_the_chunks_it_needs(tmp_path, count_decompressions):
    path = tmp_path / "ten.mcap"
    write_example(path, duration_s=10.0, fs_hz=4096.0, chunk_seconds=1.0)
    rec = recordings.read(path)
    con = open_container(path)
    layout, _ = read_layout(con)
    g_id = layout.sensors["/daq/G"]
    g_chunks = [c for c in con.chunks if g_id in c.mi_offsets]
    # one channel per chunk: G's chunks hold nothing else
    assert all(list(c.mi_offsets) == [g_id] for c in g_chunks)
    assert len(g_chunks) >= 9 and len(con.chunks) >= 3 * len(g_chunks)
    calls = count_decompressions
    t_s, _ = rec.samples("G", 4.2, 4.6)
    np.testing.assert_allclose([t_s[0], t_s[-1]], [4.2, 4.6 - 1 / 4096], atol=1 / 4096)
    assert len(calls) <= 2, f"{len(calls)} of {len(g_chunks)} chunks decompressed for 0.4 s"
    calls.clear()
    recordings.read(path).samples("G")    # a new recording: nothing decompressed yet
    assert len(calls) == len(g_chunks)
    calls.clear()
    assert len(recordings.read(path).events("point")) == 27
    event_chunks = [c for c in con.chunks if layout.events["/events/point"] in c.mi_offsets]
    assert len(calls) == len(event_chunks) <= 10


def test_chunks_span_less_than_chunk_seconds(tmp_path):
    path = tmp_path / "chunks.mcap"
    write_example(path, duration_s=4.0, fs_hz=51200.0, chunk_seconds=0.5)
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    spans_s = [(c.message_end_time - c.message_start_time) / 1e9
               for c in summary.chunk_indexes]
    assert len(spans_s) >= 8 and max(spans_s) < 0.5, spans_s
    assert summary.statistics.message_count == sum(summary.statistics.channel_message_counts
                                                   .values())
    assert summary.statistics.chunk_count == len(spans_s)
    assert {c.topic for c in summary.channels.values()} == {
        "/daq/hammer", "/daq/G", "/daq/T", "/events/point"}


def test_partial_file_while_writing_and_after_an_exception(tmp_path):
    path = tmp_path / "w.mcap"
    partial = tmp_path / "w.mcap.partial"
    with pytest.raises(RuntimeError, match="DAQ died"):
        with recordings.Writer(path, kind="strokes", racket="TSL", chunk_seconds=0.25) as w:
            w.add_sensor("grip", quantity="acceleration", unit="m/s^2", sample_rate_hz=1000,
                         full_scale=5000, point="G")
            for i in range(10):
                w.write_samples("grip", i * 100, np.full(100, i, np.float32))
                assert partial.exists() and not path.exists()
            raise RuntimeError("DAQ died")
    assert partial.exists() and not path.exists()
    with pytest.raises(recordings.RecordingError, match=r"unfinished.*recordings salvage"):
        recordings.read(partial)
    rec = recordings.read(partial, salvage=True)
    t_s, values = rec.samples("grip")
    np.testing.assert_array_equal(values, np.repeat(np.arange(10, dtype=np.float32), 100))
    assert rec.salvage_report.chunks_recovered >= 4
    assert rec.salvage_report.had_summary is False


def test_the_protobuf_library_decodes_our_blocks(tmp_path):
    path = tmp_path / "pb.mcap"
    truth = write_example(path, duration_s=1.0, fs_hz=4096.0)
    # A generic consumer builds the message class from the schema record alone.
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        classes, decoded = {}, {}
        for schema, channel, message in reader.iter_messages(topics=["/daq/G", "/daq/T"]):
            assert schema.name == SCHEMA_NAME and schema.encoding == "protobuf"
            if schema.id not in classes:
                fds = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
                pool = descriptor_pool.DescriptorPool()
                for fdp in fds.file:
                    pool.Add(fdp)
                classes[schema.id] = message_factory.GetMessageClass(
                    pool.FindMessageTypeByName(schema.name))
            msg = classes[schema.id].FromString(message.data)
            decoded.setdefault(channel.topic, []).append(
                (msg.first_sample, np.array(msg.samples, dtype=np.float32)))
    for name in ("G", "T"):
        got = decoded[f"/daq/{name}"]
        assert [f for f, _ in got] == [f for f, _ in truth.blocks[name]]
        for (_, a), (_, b) in zip(got, truth.blocks[name], strict=True):
            np.testing.assert_array_equal(a, b)


def test_encode_block_is_the_protobuf_wire_format():
    cls = sample_block_class()
    rng = np.random.default_rng(1)
    for first, n in [(0, 0), (0, 5), (1, 1), (127, 3), (128, 8192), (2**40 + 3, 17)]:
        x = rng.standard_normal(n).astype(np.float32)
        msg = cls(first_sample=first, samples=x.tolist())
        assert encode_block(first, x) == msg.SerializeToString()
        f, y = decode_block(msg.SerializeToString())
        assert f == first
        np.testing.assert_array_equal(y, x)


def _unpacked_class():
    """A SampleBlock class whose samples are NOT packed: one tag 0x15 per float."""
    fds = descriptor_pb2.FileDescriptorSet.FromString(sample_block_descriptor_set())
    fdp = fds.file[0]
    fdp.message_type[0].field[1].options.packed = False
    pool = descriptor_pool.DescriptorPool()
    pool.Add(fdp)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(SCHEMA_NAME))


def test_decode_accepts_other_encodings_of_the_same_message():
    x = np.array([1.5, -2.25, 3e-8, np.inf], dtype=np.float32)
    unpacked = _unpacked_class()(first_sample=42, samples=x.tolist()).SerializeToString()
    assert unpacked[2] == 0x15  # really unpacked
    reordered = encode_block(0, x) + b"\x08\x2a"   # samples first, then first_sample
    twice = encode_block(42, x[:2]) + b"\x12\x08" + x[2:].tobytes()  # packed field repeated
    unknown = encode_block(42, x) + b"\x18\x07"   # unknown field 3 after the samples
    for data in (unpacked, reordered, twice, unknown):
        first, y = decode_block(data)
        assert first == 42
        np.testing.assert_array_equal(y, x)


def test_reader_reads_blocks_the_protobuf_library_serialized(tmp_path):
    """A file written by the mcap library with blocks serialized by the protobuf class."""
    path = tmp_path / "generic.mcap"
    packed, unpacked = sample_block_class(), _unpacked_class()
    rng = np.random.default_rng(2)
    fs, start = 1000, 5_000_000_000
    expected = []
    with open(path, "wb") as f:
        w = McapWriter(f, enable_data_crcs=True)
        w.start(profile="", library="someone else")
        cid = start_foreign_grip_session(w, racket="mine", start_time_ns=start,
                                         created="2026-01-02T03:04:05", full_scale="500")
        first = 0
        for i, n in enumerate([10, 333, 1, 2048, 7]):
            x = rng.standard_normal(n).astype(np.float32)
            cls = packed if i % 2 == 0 else unpacked
            data = cls(first_sample=first, samples=x.tolist()).SerializeToString()
            log_time = start + round(first * 1e9 / fs)
            w.add_message(cid, log_time=log_time, data=data, publish_time=log_time)
            expected.append(x)
            first += n + 5      # gaps of 5 samples
        w.finish()
    rec = recordings.read(path)
    np.testing.assert_array_equal(rec.samples("grip")[1], np.concatenate(expected))
    assert [f for f, _ in rec.iter_blocks("grip")] == [0, 15, 353, 359, 2412]
    assert rec.synthetic is False and rec.racket_id == "mine"
    assert recordings.check(path) == []


def _peak_bytes_iterating(path) -> tuple[int, int]:
    rec = recordings.read(path)
    tracemalloc.start()
    n = 0
    for _, block in rec.iter_blocks("grip"):
        n += len(block)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak, n * 4


@pytest.mark.parametrize("index", ["CHUNK", "NONE", "no chunking"])
def test_files_without_indexes(tmp_path, index):
    """Another writer may write no message indexes, no chunk indexes or no chunks at all."""
    from mcap.writer import IndexType

    path = tmp_path / "noindex.mcap"
    x = np.arange(3000, dtype=np.float32)
    with open(path, "wb") as f:
        w = McapWriter(f, index_types=IndexType.CHUNK if index == "CHUNK" else IndexType.NONE,
                       use_chunking=index != "no chunking", chunk_size=4000)
        w.start()
        cid = start_foreign_grip_session(w)
        for first in range(0, 3000, 500):
            t = first * 1_000_000
            w.add_message(cid, log_time=t, data=encode_block(first, x[first:first + 500]),
                          publish_time=t)
        w.finish()
    if index == "no chunking":
        with pytest.raises(recordings.RecordingError,
                           match=r"data section: messages must be in chunks .* \(got 6\)"):
            recordings.read(path)
        return
    rec = recordings.read(path)
    assert len(open_container(path).chunks) >= 3
    np.testing.assert_array_equal(rec.samples("grip")[1], x)
    np.testing.assert_array_equal(rec.samples("grip", 1.2, 2.0)[1], x[1200:2000])


def test_iter_blocks_memory_stays_flat(tmp_path):
    peaks = {}
    for duration_s in (5.0, 40.0):
        path = tmp_path / f"long{duration_s}.mcap"
        write_example(path, duration_s=duration_s, fs_hz=25600.0, kind="strokes",
                      block_lengths={"grip": 4096, "wrist": 4096})
        peaks[duration_s] = _peak_bytes_iterating(path)
    (peak5, _), (peak40, bytes40) = peaks[5.0], peaks[40.0]
    assert peak40 < 1.3 * peak5 and peak40 < bytes40 / 3, (
        f"peak {peak40} B iterating 40 s ({bytes40} B of samples), {peak5} B for 5 s")


def test_writer_refuses_what_the_format_forbids(tmp_path):
    points = {"G": {"x_mm": 70, "y_mm": 0}}
    with recordings.Writer(tmp_path / "x.mcap", kind="hammer_test", racket="R",
                           points=points) as w:
        w.add_sensor("G", quantity="acceleration", unit="m/s^2", sample_rate_hz=1000,
                     full_scale=10, point="G")
        with pytest.raises(ValueError, match="same sample_rate_hz"):
            w.add_sensor("T", quantity="acceleration", unit="m/s^2", sample_rate_hz=2000,
                         full_scale=10, point="G")
        with pytest.raises(ValueError, match="unit of acceleration must be 'm/s\\^2'"):
            w.add_sensor("T", quantity="acceleration", unit="g", sample_rate_hz=1000,
                         full_scale=10, point="G")
        with pytest.raises(ValueError, match="full_scale must be a positive decimal number"):
            w.add_sensor("T", quantity="acceleration", unit="m/s^2", sample_rate_hz=1000,
                         full_scale=-1, point="G")
        with pytest.raises(ValueError, match="sensor 'G' is already registered"):
            w.add_sensor("G", quantity="acceleration", unit="m/s^2", sample_rate_hz=1000,
                         full_scale=1, point="G")
        w.write_samples("G", 0, np.zeros(100))
        with pytest.raises(ValueError, match="must not overlap: first_sample 50 < end"):
            w.write_samples("G", 50, np.zeros(10))
        with pytest.raises(ValueError, match="must not be NaN, got 1 NaN"):
            w.write_samples("G", 100, np.array([1.0, np.nan]))
        with pytest.raises(ValueError, match="unknown sensor 'X'"):
            w.write_samples("X", 0, np.zeros(3))
        with pytest.raises(ValueError, match="missing required stroke keys"):
            w.write_event("stroke", 0.1, {"relative_speed_m_s": 3.0})
        with pytest.raises(ValueError, match="name a point of 'points'"):
            w.write_event("point", 0.1, {"point": "P99"})
    with pytest.raises(ValueError, match="points is required for a hammer_test"):
        recordings.Writer(tmp_path / "y.mcap", kind="hammer_test", racket="R")
    with pytest.raises(ValueError, match="kind must be one of"):
        recordings.Writer(tmp_path / "y.mcap", kind="hammer", racket="R")
    with pytest.raises(ValueError, match="synthetic data must name its generator"):
        recordings.Writer(tmp_path / "y.mcap", kind="strokes", racket="R", synthetic=True)
    with pytest.raises(ValueError, match="compression must be"):
        recordings.Writer(tmp_path / "y.mcap", kind="strokes", racket="R", compression="gz")


def test_writer_without_driving_point_leaves_only_the_partial(tmp_path):
    path = tmp_path / "nodrive.mcap"
    with pytest.raises(recordings.RecordingError, match="driving point"):
        with recordings.Writer(path, kind="hammer_test", racket="R",
                               points={"P01": {"x_mm": 1, "y_mm": 0}}) as w:
            w.add_sensor("hammer", quantity="force", unit="N", sample_rate_hz=1000,
                         full_scale=10, point="roving")
            w.write_samples("hammer", 0, np.zeros(10))
    assert not path.exists()


def test_points_are_stored_as_compact_json(tmp_path):
    path = tmp_path / "pts.mcap"
    write_example(path, duration_s=0.5)
    with open(path, "rb") as f:
        meta = {m.name: m.metadata for m in make_reader(f).iter_metadata()}
    assert meta["points"]["G"] == '{"x_mm":70.0,"y_mm":0.0,"label":"grip"}'
    assert json.loads(meta["points"]["P02"]) == EXAMPLE_POINTS["P02"]
    assert meta["racket"] == {"length_mm": "686.0", "mass_g": "310.5",
                              "cg_from_butt_mm": "330.0"}
