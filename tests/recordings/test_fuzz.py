"""Property tests (hypothesis): truncated and bit-flipped recordings give a RecordingError or
the right data, never another exception, never a hang, never silently wrong samples."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import recordings
from recordings.testing import write_example

FS_HZ = 2048.0
MAX_EXAMPLES = int(os.environ.get("WRISTSHOCK_FUZZ_EXAMPLES", "40"))
SETTINGS = settings(max_examples=MAX_EXAMPLES, deadline=2000,
                    derandomize=MAX_EXAMPLES <= 40,
                    suppress_health_check=[HealthCheck.too_slow])


@pytest.fixture(scope="module", params=["zstd", "lz4", "none"])
def original(request, tmp_path_factory):
    path = tmp_path_factory.mktemp(f"fuzz_{request.param}") / "orig.mcap"
    truth = write_example(path, duration_s=2.0, fs_hz=FS_HZ, chunk_seconds=0.5,
                          compression=request.param)
    return truth, path.read_bytes()


@pytest.fixture(scope="module")
def chunk_blocks(original, tmp_path_factory):
    """(end offset of the chunk, sensor name, first_sample) of every sensor block."""
    from mcap.reader import make_reader

    truth, raw = original
    path = tmp_path_factory.mktemp("layout") / "orig.mcap"
    path.write_bytes(raw)
    start_ns = truth.writer_kwargs["start_time_ns"]
    out = []
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    for ci in summary.chunk_indexes:
        for cid in ci.message_index_offsets:
            name = summary.channels[cid].topic.removeprefix("/daq/")
            for first, _ in truth.blocks.get(name, []):
                log_time = start_ns + round(first * 1e9 / FS_HZ)
                if ci.message_start_time <= log_time <= ci.message_end_time:
                    out.append((ci.chunk_start_offset + ci.chunk_length, name, first))
    return out


def everything(rec):
    """All content of a recording: metadata, blocks per sensor, events."""
    blocks = {t: [(f, x.tobytes()) for f, x in rec.iter_blocks(t)] for t in rec.sensor_topics}
    events = {t: rec.events(t) for t in ("/events/point", "/events/stroke")}
    return (rec.session, rec.points, rec.racket_properties, rec.channels, blocks, events,
            rec.start_time_ns)


def check_blocks_are_original(rec, truth):
    """Every block a (salvage) read returns is an original block, unchanged, and the sensor
    channels it knows have the original metadata."""
    for topic in rec.sensor_topics:
        name = topic.removeprefix("/daq/")
        assert name in truth.sensors, topic
        original = dict(truth.blocks[name])
        for first, x in rec.iter_blocks(topic):
            assert first in original, (topic, first)
            np.testing.assert_array_equal(x, original[first])
        assert rec.channels[topic]["sample_rate_hz"] == repr(FS_HZ)
        assert rec.channels[topic]["unit"] == truth.sensors[name]["unit"]
        assert rec.channels[topic]["full_scale"] == repr(truth.sensors[name]["full_scale"])


def try_read(path, salvage):
    """read and decode everything; None on RecordingError (the only error allowed)."""
    try:
        rec = recordings.read(path, salvage=salvage)
        content = everything(rec)
    except recordings.RecordingError:
        return None, None
    return rec, content


@SETTINGS
@given(data=st.data())
def test_truncation_at_any_offset(original, chunk_blocks, data):
    truth, raw = original
    cut = data.draw(st.integers(0, len(raw) - 1), label="cut")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "cut.mcap"
        path.write_bytes(raw[:cut])
        with pytest.raises(recordings.RecordingError):
            recordings.read(path)
        rec, _ = try_read(path, salvage=True)
        if rec is not None:
            check_blocks_are_original(rec, truth)
        # salvage loses nothing that was in a complete chunk
        must = {(name, first) for end, name, first in chunk_blocks if end <= cut}
        got = set() if rec is None else {
            (t.removeprefix("/daq/"), first) for t in rec.sensor_topics
            for first, _ in rec.iter_blocks(t)}
        assert must <= got, sorted(must - got)[:5]


@SETTINGS
@given(data=st.data())
def test_bit_flips(original, data):
    truth, raw = original
    n_flips = data.draw(st.integers(1, 3), label="n_flips")
    damaged = bytearray(raw)
    for _ in range(n_flips):
        offset = data.draw(st.integers(0, len(raw) - 1), label="offset")
        damaged[offset] ^= 1 << data.draw(st.integers(0, 7), label="bit")
    with tempfile.TemporaryDirectory() as tmp:
        orig_path, path = Path(tmp) / "orig.mcap", Path(tmp) / "flipped.mcap"
        orig_path.write_bytes(raw)
        path.write_bytes(bytes(damaged))
        reference = everything(recordings.read(orig_path))
        rec, content = try_read(path, salvage=False)
        if rec is not None:
            # accepted: then it must be exactly the original content
            assert content == reference
        rec, content = try_read(path, salvage=True)
        if rec is not None:
            check_blocks_are_original(rec, truth)
            if content[:4] != reference[:4] or content[6] != reference[6]:
                # metadata outside chunks has no CRC of its own: salvage must say so
                assert any("data section CRC" in n for n in rec.salvage_report.notes), \
                    rec.salvage_report.notes
        assert bytes(damaged) == path.read_bytes()   # never writes its input


@settings(max_examples=25, deadline=2000, derandomize=True)
@given(payload=st.binary(max_size=64))
def test_random_block_payloads_decode_or_raise(payload):
    """Any message payload either decodes like the protobuf library or raises DecodeError."""
    from google.protobuf.message import DecodeError

    from recordings.schema import decode_block, sample_block_class

    try:
        expected = sample_block_class().FromString(payload)
    except DecodeError:
        expected = None
    try:
        first, x = decode_block(payload)
    except DecodeError:
        assert expected is None
        return
    assert expected is not None
    assert first == expected.first_sample
    np.testing.assert_array_equal(x, np.array(expected.samples, dtype=np.float32))
