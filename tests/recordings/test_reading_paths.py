"""The reader's paths to the samples: several channels in one pass, the chunk cache, the
CRC implementation, the event schemas, and the structure of the package (no import cycle)."""

from __future__ import annotations

import ast
import json
import re
import zlib
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

import recordings
from recordings._container import crc32
from recordings.index import open_container
from recordings.schema import EVENT_SCHEMAS
from recordings.testing import write_example, write_interleaved


@pytest.mark.parametrize("compression", ["lz4", "zstd", "none"])
def test_read_channels_of_interleaved_chunks_decompresses_each_once(
        tmp_path, compression, count_decompressions):
    path = tmp_path / "foreign.mcap"
    truth = write_interleaved(path, duration_s=3.0, fs_hz=8192.0, block_samples=1000,
                              chunk_bytes=64 * 1024, compression=compression)
    n_chunks = len(open_container(path).chunks)
    assert n_chunks >= 5
    rec = recordings.read(path)
    got = rec.read_channels()
    assert len(count_decompressions) == n_chunks, (len(count_decompressions), n_chunks)
    assert list(got) == list(truth)
    for topic, x in truth.items():
        np.testing.assert_array_equal(got[topic].values, x)
        np.testing.assert_array_equal(got[topic].t_s, np.arange(len(x)) / 8192.0)
        np.testing.assert_array_equal(got[topic].sample_index, np.arange(len(x)))
    # samples() of each channel in turn gives the same, decompressing once a channel
    count_decompressions.clear()
    for topic, x in truth.items():
        t_s, values = recordings.read(path).samples(topic)
        np.testing.assert_array_equal(values, x)
        np.testing.assert_array_equal(t_s, got[topic].t_s)
    assert len(count_decompressions) == len(truth) * n_chunks


def test_the_same_window_of_every_channel_decompresses_each_chunk_once(
        tmp_path, count_decompressions):
    path = tmp_path / "foreign.mcap"
    truth = write_interleaved(path, duration_s=3.0, fs_hz=8192.0, block_samples=1000,
                              chunk_bytes=64 * 1024)
    rec = recordings.read(path)
    for topic, x in truth.items():
        t_s, values = rec.samples(topic, 1.0, 1.2)
        lo, hi = 8192, int(np.ceil(1.2 * 8192))
        np.testing.assert_array_equal(values, x[lo:hi])
        np.testing.assert_array_equal(t_s, np.arange(lo, hi) / 8192.0)
    assert 1 <= len(count_decompressions) <= 3, count_decompressions


def test_read_channels_windows_gaps_and_topics(tmp_path):
    path = tmp_path / "gap.mcap"
    truth = write_example(path, duration_s=4.0, fs_hz=2048.0, gap_s=(1.5, 2.0),
                          kind="strokes")
    rec = recordings.read(path)
    for start_s, end_s in [(None, None), (0.3, 3.1), (1.6, 1.9), (1.4, 2.2), (3.5, None)]:
        got = rec.read_channels(["grip", "/daq/wrist"], start_s, end_s)
        assert list(got) == ["/daq/grip", "/daq/wrist"]
        for topic, channel in got.items():
            t_s, values = rec.samples(topic, start_s, end_s)
            np.testing.assert_array_equal(channel.values, values)
            np.testing.assert_array_equal(channel.t_s, t_s)
    n, x = truth.samples("grip")
    whole = rec.read_channels(["grip"])["/daq/grip"]
    np.testing.assert_array_equal(whole.sample_index, n)
    assert len(whole.block_first) == 2, whole.block_first   # one stretch each side of the gap
    with pytest.raises(ValueError, match="no sensor channel 'nope'"):
        rec.read_channels(["nope"])


def test_read_channels_reports_the_first_broken_block(tmp_path):
    # NaN in a block of another writer's file: read_channels raises like samples()
    path = tmp_path / "nan.mcap"
    write_interleaved(path, duration_s=1.0, fs_hz=4096.0, block_samples=512,
                      chunk_bytes=16 * 1024)
    rec = recordings.read(path)
    x = rec.samples("grip")[1].copy()
    assert np.isfinite(x).all()
    # rewrite with a NaN at sample 1500 (the 3rd block)
    from mcap.writer import Writer as McapWriter

    from recordings.schema import encode_block
    from recordings.testing import start_foreign_grip_session
    bad = tmp_path / "bad.mcap"
    x[1500] = np.nan
    with open(bad, "wb") as f:
        w = McapWriter(f)
        w.start(profile="wristshock-daq/1", library="another")
        cid = start_foreign_grip_session(w)
        for first in range(0, 3000, 500):
            t = first * 1_000_000
            w.add_message(cid, log_time=t, data=encode_block(first, x[first:first + 500]),
                          publish_time=t)
        w.finish()
    rec = recordings.read(bad)
    for read in (lambda: rec.read_channels(), lambda: rec.samples("grip"),
                 lambda: list(rec.iter_blocks("grip"))):
        with pytest.raises(recordings.RecordingError,
                           match=r"message on /daq/grip at log_time 1500000000: samples must "
                           r"not be NaN \(got '1 NaN of 500'\)"):
            read()


@pytest.mark.parametrize("n", [0, 1, 3, 64, 1000, 65536 + 7, 1 << 20])
def test_crc_is_zlibs(n):
    data = np.random.default_rng(n).integers(0, 256, n, dtype=np.uint8).tobytes()
    assert crc32(data) == zlib.crc32(data), n
    assert crc32(memoryview(data)[1:]) == zlib.crc32(data[1:]), n


def test_the_event_schemas_stored_are_the_ones_checked(tmp_path):
    path = tmp_path / "ev.mcap"
    write_example(path, duration_s=1.0, kind="strokes")
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    stored = {ch.topic: json.loads(summary.schemas[ch.schema_id].data)
              for ch in summary.channels.values() if ch.topic.startswith("/events/")}
    assert stored, "no event channel written"
    for topic, schema in stored.items():
        assert schema == EVENT_SCHEMAS[topic][1], topic


@pytest.mark.parametrize("payload, rule", [
    ({"point": ""}, r"point event breaks its schema: key 'point' must satisfy minLength 1 "
                    r"\(got ''\)"),
    ({"point": 7}, r"point keys must be strings \(got \{'point': 7\}\)"),
    ({}, r"missing required point keys \(got \['point'\]\)"),
])
def test_point_events_are_checked_against_their_schema(payload, rule):
    from recordings.rules import parse_event

    obj, problems = parse_event("/events/point", json.dumps(payload).encode(), None)
    assert obj is None and len(problems) == 1, problems
    assert re.search(rule, problems[0].describe()), problems[0].describe()


@pytest.mark.parametrize("text, rule", [
    (b'{"relative_speed_m_s": NaN, "impact_x_mm": 1, "impact_y_mm": 0}',
     r"stroke keys must be numbers \(got \{'relative_speed_m_s': 'NaN'\}\)"),
    (b'{"relative_speed_m_s": true, "impact_x_mm": 1, "impact_y_mm": 0}',
     r"stroke keys must be numbers \(got \{'relative_speed_m_s': True\}\)"),
    (b'{"relative_speed_m_s": 1, "impact_x_mm": 1, "impact_y_mm": 0, "label": 3}',
     r"stroke keys must be strings \(got \{'label': 3\}\)"),
    (b'{"impact_x_mm": 1}',
     r"missing required stroke keys \(got \['relative_speed_m_s', 'impact_y_mm'\]\)"),
])
def test_stroke_events_are_checked_against_their_schema(text, rule):
    from recordings.rules import parse_event

    obj, problems = parse_event("/events/stroke", text, None)
    assert obj is None and len(problems) == 1, problems
    assert re.search(rule, problems[0].describe()), problems[0].describe()


def _imports(path: Path, package: str) -> set[str]:
    """Modules of ``package`` that a module imports, at any level of the file."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module == package:
                out |= {f"{package}.{a.name}" for a in node.names}
            elif node.module.startswith(package + "."):
                out.add(node.module)
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith(package + ".")}
    return out


def test_no_import_cycle_in_the_format_modules():
    root = Path(recordings.__file__).parent
    modules = {f"recordings.{p.stem}": p for p in root.glob("*.py") if p.stem != "__init__"}
    graph = {m: {i for i in _imports(p, "recordings") if i in modules} for m, p in
             modules.items()}
    # depth-first search for a cycle
    state: dict[str, int] = {}

    def visit(m, stack):
        state[m] = 1
        for n in graph[m]:
            if state.get(n) == 1:
                raise AssertionError(f"import cycle: {' -> '.join(stack + [m, n])}")
            if n not in state:
                visit(n, stack + [m])
        state[m] = 2

    for m in graph:
        if m not in state:
            visit(m, [])
    assert "recordings.reader" not in graph["recordings.salvage"]
