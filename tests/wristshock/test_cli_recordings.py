"""`wristshock recordings info | check | salvage`."""

from __future__ import annotations

import numpy as np
import pytest

import recordings
from recordings.testing import write_example
from wristshock.cli import main


@pytest.fixture(scope="module")
def hammer(tmp_path_factory):
    path = tmp_path_factory.mktemp("cli") / "IS-10_hammer.mcap"
    write_example(path, duration_s=2.0, fs_hz=2048.0, chunk_seconds=0.5)
    return path


def test_info(hammer, capsys):
    assert main(["recordings", "info", str(hammer)]) == 0
    out = capsys.readouterr().out
    for text in ["kind        hammer_test", "racket      IS-10",
                 "synthetic   yes (generator: recordings.testing.write_example(seed=0))",
                 "duration    2 s at 2048 Hz",
                 ("/daq/hammer      force in N, full scale 2224.0 N, point roving, "
                  "direction +z, 4096 samples, sensor PCB 086C03 #1234, sensitivity 2.25 mV/N"),
                 ("/daq/T           acceleration in m/s^2, full scale 4905.0 m/s^2, point P02, "
                  "direction -z, 4096 samples"),
                 "points      3", "G      x 70 mm, y 0 mm  grip",
                 "P02    x 550 mm, y 40 mm  face, off axis",
                 "racket      length_mm 686, mass_g 310.5, cg_from_butt_mm 330",
                 "/events/point    6", "/events/stroke   0"]:
        assert text in out, (text, out)


def test_check_conforming_file(hammer, capsys):
    assert main(["recordings", "check", str(hammer)]) == 0
    assert capsys.readouterr().out == f"{hammer}: conforms to wristshock-daq/1\n"


def test_check_lists_broken_rules_and_exits_1(tmp_path, capsys):
    path = tmp_path / "nan.mcap"
    with recordings.Writer(path, kind="strokes", racket="R") as w:
        w.add_sensor("grip", quantity="acceleration", unit="m/s^2", sample_rate_hz=1000,
                     full_scale=10, point="G")
        w.write_samples("grip", 0, np.zeros(10))
    raw = bytearray(path.read_bytes())
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(bytes(raw[:-40]))
    assert main(["recordings", "check", str(cut)]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out[0] == f"{cut}: 1 broken rule of wristshock-daq/1:"
    assert "truncated or unfinished" in out[1] and "recordings salvage" in out[1]


def test_salvage_writes_a_valid_file_and_says_what_was_lost(hammer, tmp_path, capsys):
    raw = hammer.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(raw[: len(raw) * 2 // 3])
    out_path = tmp_path / "fixed.mcap"
    assert main(["recordings", "salvage", str(cut), "-o", str(out_path)]) == 0
    out = capsys.readouterr().out
    assert f"{cut}: {len(raw) * 2 // 3} bytes," in out
    assert "the file had no summary (it was truncated or never finished)" in out
    assert "lost on /daq/G:" in out and "to the end (unknown)" in out
    assert out.rstrip().endswith(f"wrote {out_path}")
    assert recordings.check(out_path) == []
    fixed, damaged = recordings.read(out_path), recordings.read(cut, salvage=True)
    np.testing.assert_array_equal(fixed.samples("G")[1], damaged.samples("G")[1])
    assert cut.read_bytes() == raw[: len(raw) * 2 // 3]


def test_salvage_of_an_intact_file(hammer, tmp_path, capsys):
    out_path = tmp_path / "same.mcap"
    assert main(["recordings", "salvage", str(hammer), "-o", str(out_path),
                 "--compression", "lz4"]) == 0
    assert "nothing was lost" in capsys.readouterr().out
    a, b = recordings.read(hammer), recordings.read(out_path)
    assert a.session == b.session and a.channels == b.channels
    for topic in a.sensor_topics:
        np.testing.assert_array_equal(a.samples(topic)[1], b.samples(topic)[1])


def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    missing = tmp_path / "missing.mcap"
    assert main(["recordings", "info", str(missing)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("wristshock recordings info: error:") and err.count("\n") == 1
    cut = tmp_path / "c.mcap"
    cut.write_bytes(b"\x89MCAP0\r\n" + b"\0" * 50)
    assert main(["recordings", "info", str(cut)]) == 2
    err = capsys.readouterr().err
    assert "truncated" in err and "wristshock recordings salvage" in err


@pytest.mark.parametrize("argv", [["recordings", "--help"], ["recordings", "info", "--help"],
                                  ["recordings", "check", "--help"],
                                  ["recordings", "salvage", "--help"]])
def test_help(argv, capsys):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 0
    assert "usage: wristshock recordings" in capsys.readouterr().out


def test_salvage_requires_an_output(hammer, capsys):
    with pytest.raises(SystemExit) as info:
        main(["recordings", "salvage", str(hammer)])
    assert info.value.code == 2
    assert "-o/--output" in capsys.readouterr().err


def test_output_over_the_input_is_refused_and_the_input_kept(tmp_path, capsys):
    source = tmp_path / "in.mcap"
    write_example(source)
    before = source.read_bytes()
    assert main(["recordings", "salvage", str(source), "-o", str(source)]) == 2
    assert source.read_bytes() == before
    assert "error:" in capsys.readouterr().err


def test_an_output_that_is_a_directory_leaves_nothing_behind(tmp_path, capsys):
    source = tmp_path / "in.mcap"
    write_example(source)
    (tmp_path / "outdir").mkdir()
    assert main(["recordings", "salvage", str(source), "-o", str(tmp_path / "outdir")]) == 2
    err = capsys.readouterr().err
    assert "outdir: -o names an existing directory; give the name of the file to write" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.mcap", "outdir"]


def test_recording_errors_survive_a_worker_process():
    import pickle

    error = recordings.RecordingError("f.mcap", "chunk at byte 10", "CRC mismatch", 3, "salvage")
    back = pickle.loads(pickle.dumps(error))
    assert str(back) == str(error) == "f.mcap: chunk at byte 10: CRC mismatch (got 3); salvage"
