"""A finished recording with bytes appended after its closing magic is reported as such.

Nothing of the recording is missing, so it is not 'truncated': the reader and the check name
the stray bytes, where the recording ends and how to cut them off; salvage keeps every chunk
and says the stray bytes were not read; cutting them off gives back the recording.
"""

from __future__ import annotations

import numpy as np
import pytest

import recordings
from recordings.testing import write_example
from wristshock.cli import main


@pytest.fixture(scope="module")
def example(tmp_path_factory):
    path = tmp_path_factory.mktemp("trailing") / "ok.mcap"
    write_example(path, duration_s=2.0, fs_hz=2048.0, chunk_seconds=0.5)
    return path


@pytest.fixture(params=[b"\0" * 100, b"appended by a sync tool\n", b"\x89MCAP0\r\n"])
def appended(request, example, tmp_path):
    path = tmp_path / "appended.mcap"
    path.write_bytes(example.read_bytes() + request.param)
    return path, example.stat().st_size, len(request.param)


def test_read_names_the_stray_bytes_not_a_truncation(appended):
    path, end, n = appended
    with pytest.raises(recordings.RecordingError) as info:
        recordings.read(path)
    text = str(info.value)
    assert f"{n} stray bytes follow the recording's closing magic at byte {end}" in text, text
    assert f"truncate -s {end} {path}" in text, text
    assert "truncated or unfinished" not in text, text


def test_check_reports_the_stray_bytes(appended, capsys):
    path, end, n = appended
    assert main(["recordings", "check", str(path)]) == 1
    out = capsys.readouterr().out
    assert f"{n} stray bytes follow the recording's closing magic at byte {end}" in out, out


def test_salvage_keeps_every_chunk_and_says_what_followed(appended, example):
    path, end, n = appended
    rec = recordings.read(path, salvage=True)
    report = rec.salvage_report
    assert report.had_summary and not report.lost_anything, report.describe()
    assert any(f"{n} stray bytes after the closing magic at byte {end}" in line
               for line in report.describe()), report.describe()
    whole = recordings.read(example)
    for topic in whole.sensor_topics:
        np.testing.assert_array_equal(rec.samples(topic)[1], whole.samples(topic)[1])


def test_cut_at_the_named_byte_reads_again(appended, tmp_path):
    path, end, _ = appended
    fixed = tmp_path / "fixed.mcap"
    fixed.write_bytes(path.read_bytes()[:end])
    assert recordings.check(fixed) == []


def test_a_truncated_file_is_still_called_truncated(example, tmp_path):
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(example.read_bytes()[:-40])
    with pytest.raises(recordings.RecordingError, match="truncated or unfinished"):
        recordings.read(cut)
