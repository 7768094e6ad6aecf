"""Reading another writer's interleaved chunks channel by channel: each chunk is decoded
once whichever channel asks first (the channels decoded alongside wait in the recording's
channel cache), the samples are exactly those written and those of ``read_channels()``, the
cache stays within its bound, and damaged files fail as they did."""

from __future__ import annotations

import re

import numpy as np
import pytest
from mcap.reader import make_reader

import recordings
from recordings.index import open_container
from recordings.messages import Piece
from recordings.reader import ChannelCache
from recordings.testing import write_example, write_interleaved

FS_HZ = 8192.0


def _foreign(path, compression, duration_s=3.0, **kwargs) -> dict:
    return write_interleaved(path, duration_s=duration_s, fs_hz=FS_HZ, block_samples=1000,
                             chunk_bytes=64 * 1024, compression=compression, **kwargs)


@pytest.mark.parametrize("compression", ["lz4", "zstd", "none"])
def test_samples_channel_by_channel_decodes_each_chunk_once(tmp_path, compression,
                                                            count_decompressions):
    path = tmp_path / "foreign.mcap"
    truth = _foreign(path, compression)
    n_chunks = len(open_container(path).chunks)
    assert n_chunks >= 5, n_chunks
    expected = recordings.read(path).read_channels()
    count_decompressions.clear()
    rec = recordings.read(path)
    for topic, x in truth.items():
        t_s, values = rec.samples(topic)
        np.testing.assert_array_equal(values, x)
        np.testing.assert_array_equal(values, expected[topic].values)
        np.testing.assert_array_equal(t_s, expected[topic].t_s)
    assert len(count_decompressions) == n_chunks, (len(count_decompressions), n_chunks)
    # every kept channel was handed out: nothing is left behind
    assert rec.channel_cache.cached_bytes == 0, rec.channel_cache.cached_bytes


@pytest.mark.parametrize("compression", ["lz4", "zstd", "none"])
def test_windows_channel_by_channel_equal_read_channels(tmp_path, compression,
                                                        count_decompressions):
    path = tmp_path / "foreign.mcap"
    truth = _foreign(path, compression)
    rec = recordings.read(path)
    for start_s, end_s in [(None, 1.3), (0.7, 2.1), (2.9, None), (1.0, 1.0001), (4.0, 5.0)]:
        count_decompressions.clear()
        expected = recordings.read(path).read_channels(None, start_s, end_s)
        in_one_pass = len(count_decompressions)
        count_decompressions.clear()
        for topic in truth:
            t_s, values = rec.samples(topic, start_s, end_s)
            np.testing.assert_array_equal(values, expected[topic].values)
            np.testing.assert_array_equal(t_s, expected[topic].t_s)
        # the window's chunks once for all channels, as read_channels reads them
        assert len(count_decompressions) <= in_one_pass, (start_s, end_s,
                                                          len(count_decompressions),
                                                          in_one_pass)
    # iter_blocks streams as before: the same samples
    for topic, x in truth.items():
        np.testing.assert_array_equal(np.concatenate([b for _, b in rec.iter_blocks(topic)]),
                                      x)


def test_a_recording_larger_than_the_cache_is_read_right_within_the_bound(tmp_path,
                                                                           monkeypatch):
    path = tmp_path / "foreign.mcap"
    truth = _foreign(path, "zstd", duration_s=4.0)
    bound = 200 * 1024
    decoded_bytes = sum(x.nbytes for x in truth.values())
    assert decoded_bytes > 2 * bound, (decoded_bytes, bound)   # one channel is 128 KiB
    held = []
    real_put = ChannelCache.put

    def put(self, key, piece):
        real_put(self, key, piece)
        held.append(self.cached_bytes)

    monkeypatch.setattr(ChannelCache, "put", put)
    rec = recordings.read(path, cache_bytes=bound)
    assert rec.channel_cache.max_bytes == bound
    for _ in range(2):
        for topic, x in truth.items():
            t_s, values = rec.samples(topic)
            np.testing.assert_array_equal(values, x)
            np.testing.assert_array_equal(t_s, np.arange(len(x)) / FS_HZ)
            assert rec.channel_cache.cached_bytes <= bound, (rec.channel_cache.cached_bytes,
                                                             bound)
        for topic, x in truth.items():
            t_s, values = rec.samples(topic, 1.0, 3.5)
            np.testing.assert_array_equal(values, x[8192:28672])
    assert held and max(held) <= bound, (max(held, default=None), bound)
    # the cache was used (something fitted), but never all three other channels at once
    assert max(held) >= x.nbytes, (held, x.nbytes)


def test_no_cache_reads_each_channel_on_its_own(tmp_path, count_decompressions):
    path = tmp_path / "foreign.mcap"
    truth = _foreign(path, "lz4")
    n_chunks = len(open_container(path).chunks)
    count_decompressions.clear()
    rec = recordings.read(path, cache_bytes=0)
    for topic, x in truth.items():
        np.testing.assert_array_equal(rec.samples(topic)[1], x)
    assert len(rec.channel_cache) == 0
    assert len(count_decompressions) == len(truth) * n_chunks, (len(count_decompressions),
                                                                n_chunks)


def test_own_layout_keeps_nothing(tmp_path, count_decompressions):
    # one channel a chunk: no other channel is decoded with it
    path = tmp_path / "own.mcap"
    truth = write_example(path, duration_s=3.0, kind="strokes")
    counts = []
    for cache_bytes in (0, 1 << 20):
        count_decompressions.clear()
        rec = recordings.read(path, cache_bytes=cache_bytes)
        for name in truth.sensors:
            np.testing.assert_array_equal(rec.samples(name)[1], truth.samples(name)[1])
            assert rec.channel_cache.cached_bytes == 0, (name, rec.channel_cache.cached_bytes)
        counts.append(len(count_decompressions))
    # the sensors' chunks, once each, as without a cache
    assert counts[0] == counts[1] > 0, counts


def test_a_kept_channel_is_handed_out_once(tmp_path):
    path = tmp_path / "foreign.mcap"
    truth = _foreign(path, "none")
    rec = recordings.read(path)
    rec.samples("grip")
    wrist = rec.samples("wrist")[1]
    wrist[:] = 0.0                  # the caller owns what it was given
    np.testing.assert_array_equal(rec.samples("wrist")[1], truth["/daq/wrist"])
    # a file changed since it was opened is refused, kept channels or not
    rec.samples("grip")
    assert ("/daq/elbow", None, None) in rec.channel_cache
    path.write_bytes(path.read_bytes() + b"\0")
    with pytest.raises(recordings.RecordingError, match="the file changed since it was opened"):
        rec.samples("elbow")


def test_channel_cache_bound_and_eviction():
    def piece(n):
        return Piece("/daq/x", np.zeros(1, np.int64), np.full(1, n, np.int64),
                     np.zeros(n, np.float32))

    cache = ChannelCache(1000)
    cache.put(("a", None, None), piece(100))          # 416 bytes
    cache.put(("b", None, None), piece(100))
    assert cache.cached_bytes == 832, cache.cached_bytes
    cache.put(("c", None, None), piece(100))          # the least recently used goes
    assert ("a", None, None) not in cache and cache.cached_bytes == 832, cache.cached_bytes
    cache.put(("d", None, None), piece(1000))         # larger than the bound: not kept
    assert ("d", None, None) not in cache and cache.cached_bytes == 832
    assert cache.take(("b", None, None)).values.nbytes == 400
    assert cache.take(("b", None, None)) is None and cache.cached_bytes == 416
    with pytest.raises(ValueError, match="max_bytes must be >= 0"):
        ChannelCache(-1)


def _chunk_offsets(path) -> list[tuple[int, int]]:
    with open(path, "rb") as f:
        return [(ci.chunk_start_offset, ci.chunk_start_offset + ci.chunk_length)
                for ci in make_reader(f).get_summary().chunk_indexes]


@pytest.mark.parametrize("compression", ["lz4", "zstd", "none"])
def test_a_damaged_chunk_fails_every_read_the_same_way(tmp_path, compression):
    path = tmp_path / "foreign.mcap"
    _foreign(path, compression)
    offset, end = _chunk_offsets(path)[3]
    raw = bytearray(path.read_bytes())
    raw[(offset + end) // 2] ^= 0x10
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(raw))
    pattern = rf"^{re.escape(str(bad))}: chunk at byte {offset}: damaged chunk: "
    if compression == "none":
        pattern += "CRC mismatch: stored"
    messages = set()
    rec = recordings.read(bad)       # the other writer wrote no data section CRC
    for topic in rec.sensor_topics:  # the first fails, and so do the others after it
        with pytest.raises(recordings.RecordingError, match=pattern) as err:
            rec.samples(topic)
        messages.add(str(err.value))
    assert len(rec.channel_cache) == 0
    for read in (lambda: recordings.read(bad).read_channels(),
                 lambda: recordings.read(bad, cache_bytes=0).samples("wrist"),
                 lambda: list(recordings.read(bad).iter_blocks("elbow"))):
        with pytest.raises(recordings.RecordingError, match=pattern) as err:
            read()
        messages.add(str(err.value))
    assert len(messages) == 1, messages


def test_a_kept_channel_that_breaks_a_rule_fails_its_own_read(tmp_path):
    path = tmp_path / "nan.mcap"
    n = int(3.0 * FS_HZ)
    wrist = np.random.default_rng(1).standard_normal(n).astype(np.float32)
    wrist[5500] = np.nan                                  # in the block at sample 5000
    truth = _foreign(path, "zstd", values={"wrist": wrist})
    rec = recordings.read(path)
    for topic in ("grip", "elbow"):                       # read alongside a broken wrist
        np.testing.assert_array_equal(rec.samples(topic)[1], truth[f"/daq/{topic}"])
    assert ("/daq/wrist", None, None) not in rec.channel_cache
    log_time = round(5000 * 1e9 / FS_HZ)
    pattern = (rf"{re.escape(str(path))}: message on /daq/wrist at log_time {log_time}: "
               r"samples must not be NaN \(got '1 NaN of 1000'\)")
    with pytest.raises(recordings.RecordingError, match=pattern):
        rec.samples("wrist")
    with pytest.raises(recordings.RecordingError, match=pattern):
        recordings.read(path).read_channels()
    np.testing.assert_array_equal(rec.samples("forearm")[1], truth["/daq/forearm"])


def test_a_kept_channel_that_does_not_decode_fails_its_own_read(tmp_path):
    from mcap.writer import Writer as McapWriter

    from recordings.rules import clock_ns
    from recordings.schema import SCHEMA_NAME, encode_block, sample_block_descriptor_set

    path = tmp_path / "bad_payload.mcap"
    x = np.arange(6000, dtype=np.float32)
    with open(path, "wb") as f:
        w = McapWriter(f, chunk_size=16 * 1024)
        w.start(profile="wristshock-daq/1", library="another writer")
        w.add_metadata("session", {
            "profile": "wristshock-daq/1", "kind": "strokes", "racket": "R",
            "start_time_ns": "0", "created": "2026-01-01T00:00:00", "synthetic": "false"})
        schema_id = w.register_schema(SCHEMA_NAME, "protobuf", sample_block_descriptor_set())
        ids = {topic: w.register_channel(topic, "protobuf", schema_id, {
            "quantity": "acceleration", "unit": "m/s^2", "sample_rate_hz": "1000",
            "full_scale": "10000", "point": "G"}) for topic in ("/daq/grip", "/daq/wrist")}
        for first in range(0, 6000, 500):
            t = clock_ns(0, first, "1000")
            for topic, cid in ids.items():
                payload = encode_block(first, x[first:first + 500])
                if topic == "/daq/wrist" and first == 2500:
                    payload = b"\x12\xff"       # a length that runs past the message
                w.add_message(cid, log_time=t, data=payload, publish_time=t)
        w.finish()
    rec = recordings.read(path)
    assert len(open_container(path).chunks) >= 3
    np.testing.assert_array_equal(rec.samples("grip")[1], x)
    assert len(rec.channel_cache) == 0
    with pytest.raises(recordings.RecordingError,
                       match=rf"{re.escape(str(path))}: message on /daq/wrist at log_time "
                             r"2500000000: not a valid wristshock\.SampleBlock"):
        rec.samples("wrist")
