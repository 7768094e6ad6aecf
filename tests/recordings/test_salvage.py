"""Truncated, unfinished and damaged recordings: refusal with a salvage hint, the salvage
read, its report, and `salvage` output."""

from __future__ import annotations

import os

import numpy as np
import pytest
from mcap.reader import make_reader

import recordings
from recordings.salvage import SalvageReport, write_recording
from recordings.testing import start_foreign_grip_session, write_example


def chunk_layout(path):
    """(offset, end offset, topic, set of log_times) of every chunk of an intact file."""
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        out = []
        for ci in summary.chunk_indexes:
            topics = {summary.channels[cid].topic for cid in ci.message_index_offsets}
            assert len(topics) == 1      # the writer puts one channel in a chunk
            out.append((ci.chunk_start_offset, ci.chunk_start_offset + ci.chunk_length,
                        topics.pop(), ci.message_start_time, ci.message_end_time))
    return out


def assert_blocks_are_original(rec, truth, start_time_ns):
    """Every recovered block equals the original block with the same first_sample; returns
    the set of (sensor, first_sample) recovered."""
    got = set()
    for name in truth.sensors:
        original = dict((first, x) for first, x in truth.blocks[name])
        if f"/daq/{name}" not in rec.sensor_topics:
            continue
        for first, x in rec.iter_blocks(name):
            assert first in original, (name, first)
            np.testing.assert_array_equal(x, original[first])
            got.add((name, first))
    return got


@pytest.fixture(scope="module")
def example(tmp_path_factory):
    path = tmp_path_factory.mktemp("salvage") / "ex.mcap"
    truth = write_example(path, duration_s=4.0, fs_hz=4096.0, chunk_seconds=0.5)
    return path, truth, path.read_bytes()


def test_intact_file_salvages_to_the_same_content(example, tmp_path):
    path, truth, raw = example
    rec = recordings.read(path, salvage=True)
    report = rec.salvage_report
    assert isinstance(report, SalvageReport)
    assert (report.bytes_total, report.bytes_lost, report.chunks_skipped) == (len(raw), 0, ())
    assert report.chunks_recovered == len(chunk_layout(path))
    assert report.had_summary and not report.lost_anything and report.span_lost_s == {}
    assert report.describe()[-1] == "nothing was lost"
    out = tmp_path / "copy.mcap"
    write_recording(rec, out)
    a, b = recordings.read(path), recordings.read(out)
    assert (a.session, a.points, a.racket_properties, a.channels) == \
        (b.session, b.points, b.racket_properties, b.channels)
    for topic in a.sensor_topics:
        blocks_a, blocks_b = list(a.iter_blocks(topic)), list(b.iter_blocks(topic))
        assert [f for f, _ in blocks_a] == [f for f, _ in blocks_b]
        for (_, x), (_, y) in zip(blocks_a, blocks_b, strict=True):
            np.testing.assert_array_equal(x, y)
    for topic in ("point", "stroke"):
        assert a.events(topic) == b.events(topic)
    assert path.read_bytes() == raw


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_truncation_loses_nothing_of_a_complete_chunk(tmp_path, compression):
    path = tmp_path / "t.mcap"
    truth = write_example(path, duration_s=3.0, fs_hz=4096.0, chunk_seconds=0.5,
                          compression=compression)
    raw = path.read_bytes()
    layout = chunk_layout(path)
    first_chunk = layout[0][0]
    cuts = sorted({c for _, end, *_ in layout for c in (end - 1, end, end + 5)} |
                  set(range(first_chunk, len(raw), 997)))
    start_ns = truth.writer_kwargs["start_time_ns"]
    for cut in cuts:
        cut_path = tmp_path / f"cut{cut}.mcap"
        cut_path.write_bytes(raw[:cut])
        with pytest.raises(recordings.RecordingError,
                           match=r"truncated or unfinished.*wristshock recordings salvage "
                           rf".*cut{cut}\.mcap -o OUT.*read\(path, salvage=True\)"):
            recordings.read(cut_path)
        complete = [c for c in layout if c[1] <= cut]
        try:
            rec = recordings.read(cut_path, salvage=True)
        except recordings.RecordingError as exc:
            assert not complete and "nothing to salvage" in str(exc), (cut, str(exc))
            continue
        got = assert_blocks_are_original(rec, truth, start_ns)
        for _, _, topic, t0, t1 in complete:
            name = topic.removeprefix("/daq/")
            if name not in truth.sensors:
                continue
            for first, _ in truth.blocks[name]:
                t = start_ns + round(first * 1e9 / 4096.0)
                if t0 <= t <= t1:
                    assert (name, first) in got, (cut, name, first)
        report = rec.salvage_report
        assert report.bytes_total == cut and not report.had_summary
        if compression == "none" and report.messages_from_cut_chunk:
            assert "complete messages recovered" in report.chunks_skipped[-1][1]
        cut_path.unlink()


def test_cut_uncompressed_chunk_gives_its_complete_messages(tmp_path):
    path = tmp_path / "u.mcap"
    x = np.arange(4000, dtype=np.float32)
    with recordings.Writer(path, kind="strokes", racket="R", compression="none") as w:
        w.add_sensor("grip", quantity="acceleration", unit="m/s^2", sample_rate_hz=1000,
                     full_scale=100, point="G")
        for first in range(0, 4000, 250):
            w.write_samples("grip", first, x[first:first + 250])
    raw = path.read_bytes()
    layout = chunk_layout(path)
    assert len(layout) == 4
    # cut in the middle of the last chunk (1 s of samples: blocks of 250)
    start, end = layout[-1][:2]
    cut = start + (end - start) // 2
    (tmp_path / "c.mcap").write_bytes(raw[:cut])
    rec = recordings.read(tmp_path / "c.mcap", salvage=True)
    t_s, values = rec.samples("grip")
    n = len(values)
    assert 3000 < n < 4000 and n % 250 == 0, n
    np.testing.assert_array_equal(values, x[:n])
    report = rec.salvage_report
    assert report.chunks_recovered == 3
    assert report.messages_from_cut_chunk == (n - 3000) // 250
    assert report.span_lost_s == {"/daq/grip": ((n / 1000, None),)}
    assert report.bytes_lost == cut - start


def _flip(raw: bytes, offset: int) -> bytes:
    data = bytearray(raw)
    data[offset] ^= 0x10
    return bytes(data)


def test_damaged_chunk_is_refused_then_skipped(example, tmp_path):
    path, truth, raw = example
    layout = chunk_layout(path)
    offset, end, topic, t0, t1 = layout[5]
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(_flip(raw, (offset + end) // 2))
    with pytest.raises(recordings.RecordingError,
                       match=r"bad\.mcap: data section: CRC mismatch.*damaged.*salvage"):
        recordings.read(bad)
    problems = recordings.check(bad)
    assert len(problems) == 1 and "CRC mismatch" in problems[0], problems
    rec = recordings.read(bad, salvage=True)
    report = rec.salvage_report
    assert report.chunks_recovered == len(layout) - 1
    assert len(report.chunks_skipped) == 1
    skipped_at, reason = report.chunks_skipped[0]
    assert skipped_at == offset and "damaged chunk" in reason, reason
    assert report.bytes_lost == end - offset
    assert any("data section CRC" in note for note in report.notes)
    got = assert_blocks_are_original(rec, truth, truth.writer_kwargs["start_time_ns"])
    name = topic.removeprefix("/daq/")
    start_ns = truth.writer_kwargs["start_time_ns"]
    lost = [first for first, _ in truth.blocks[name]
            if t0 <= start_ns + round(first * 1e9 / 4096.0) <= t1]
    assert lost and not any((name, f) in got for f in lost)
    expected = sum(len(truth.blocks[n]) for n in truth.sensors) - len(lost)
    assert len(got) == expected
    # the lost span of that channel is exactly the gap its blocks leave
    blocks = dict(truth.blocks[name])
    span = report.span_lost_s[topic]
    np.testing.assert_allclose(span, [(lost[0] / 4096.0, (lost[-1] + len(blocks[lost[-1]]))
                                       / 4096.0)])
    assert list(report.span_lost_s) == [topic]


def test_damaged_first_chunk_keeps_the_channels_of_the_summary(example, tmp_path):
    """The first chunk holds the Schema and Channel records; a finished file repeats them in
    its summary, so the other chunks are still recovered."""
    path, truth, raw = example
    layout = chunk_layout(path)
    offset, end, topic, _, _ = layout[0]
    bad = tmp_path / "first.mcap"
    bad.write_bytes(_flip(raw, end - 100))
    rec = recordings.read(bad, salvage=True)
    report = rec.salvage_report
    assert report.chunks_recovered == len(layout) - 1
    assert [o for o, _ in report.chunks_skipped] == [offset]
    assert rec.sensor_topics == ["/daq/hammer", "/daq/G", "/daq/T"]
    got = assert_blocks_are_original(rec, truth, truth.writer_kwargs["start_time_ns"])
    assert len(got) == sum(len(truth.blocks[n]) for n in truth.sensors) - \
        sum(1 for f, _ in truth.blocks[topic.removeprefix("/daq/")]
            if f / 4096.0 < 0.5)
    assert report.span_lost_s[topic][0][0] == 0.0


def test_chunk_crc_is_checked_without_a_data_crc(tmp_path):
    """A file of another writer without the data section CRC: the chunk CRC still catches it."""
    from mcap.writer import CompressionType
    from mcap.writer import Writer as McapWriter

    from recordings.schema import encode_block

    path = tmp_path / "nodatacrc.mcap"
    with open(path, "wb") as f:
        w = McapWriter(f, enable_data_crcs=False, compression=CompressionType.NONE)
        w.start()
        cid = start_foreign_grip_session(w)
        w.add_message(cid, log_time=0, data=encode_block(0, np.arange(3000, dtype=np.float32)),
                      publish_time=0)
        w.finish()
    raw = path.read_bytes()
    at = raw.index(np.float32(1500).tobytes())
    path.write_bytes(_flip(raw, at))
    rec = recordings.read(path)        # the summary and metadata are intact
    with pytest.raises(recordings.RecordingError,
                       match=r"chunk at byte \d+: damaged chunk: CRC mismatch: stored"):
        rec.samples("grip")


def test_garbage_length_field_resyncs_to_the_next_chunk(example, tmp_path):
    path, truth, raw = example
    layout = chunk_layout(path)
    offset = layout[3][0]
    data = bytearray(raw)
    data[offset + 8] ^= 0x40     # the top byte of the chunk's uint64 length
    bad = tmp_path / "len.mcap"
    bad.write_bytes(bytes(data))
    rec = recordings.read(bad, salvage=True)
    report = rec.salvage_report
    assert report.chunks_recovered == len(layout) - 1
    assert report.chunks_skipped[0][0] == offset
    assert "skipped to the next chunk" in report.chunks_skipped[0][1]
    assert_blocks_are_original(rec, truth, truth.writer_kwargs["start_time_ns"])


def test_salvage_never_writes_its_input(example, tmp_path):
    path, _, raw = example
    cut = tmp_path / "in.mcap"
    cut.write_bytes(raw[: len(raw) // 2])
    before = os.stat(cut)
    rec = recordings.read(cut, salvage=True)
    with pytest.raises(ValueError, match="is the input file: salvage never writes its input"):
        write_recording(rec, cut)
    write_recording(rec, tmp_path / "salvaged" / "out.mcap")  # a missing folder is made
    (tmp_path / "salvaged" / "out.mcap").rename(tmp_path / "out.mcap")
    after = os.stat(cut)
    assert cut.read_bytes() == raw[: len(raw) // 2]
    assert (before.st_mtime_ns, before.st_size) == (after.st_mtime_ns, after.st_size)
    out = recordings.read(tmp_path / "out.mcap")
    assert recordings.check(tmp_path / "out.mcap") == []
    assert out.salvage_report is None
    np.testing.assert_array_equal(out.samples("G")[1], rec.samples("G")[1])


def test_not_an_mcap_file(tmp_path):
    path = tmp_path / "x.mcap"
    path.write_bytes(b"hello, this is not a recording" * 10)
    with pytest.raises(recordings.RecordingError, match="not an MCAP file"):
        recordings.read(path)
    with pytest.raises(recordings.RecordingError, match="nothing to salvage"):
        recordings.read(path, salvage=True)
    path.write_bytes(b"")
    with pytest.raises(recordings.RecordingError, match="the file is empty"):
        recordings.read(path, salvage=True)


def test_summary_damage_is_refused(example, tmp_path):
    path, truth, raw = example
    bad = tmp_path / "sum.mcap"
    bad.write_bytes(_flip(raw, len(raw) - 200))
    with pytest.raises(recordings.RecordingError, match="summary section: CRC mismatch"):
        recordings.read(bad)
    rec = recordings.read(bad, salvage=True)
    assert rec.salvage_report.chunks_recovered == len(chunk_layout(path))
    assert_blocks_are_original(rec, truth, truth.writer_kwargs["start_time_ns"])
