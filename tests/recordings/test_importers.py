"""Importers: real files of other labs (tests/data, see its PROVENANCE.md) and made-up CSV/UFF
files into wristshock-daq/1 recordings, checked with the numbers they must give."""

from __future__ import annotations

import argparse
import json
import warnings
from pathlib import Path

import numpy as np
import pytest
import pyuff

import recordings
from recordings.importers import (
    ChannelSpec,
    ImportFileError,
    ImportNoteWarning,
    detect_format,
    import_file,
    parse_hit_point,
    parse_point,
    read_source,
)
from recordings.importers._rate import rate_from_period
from recordings.importers._time import parse_iso
from wristshock import commands_import

DATA = Path(__file__).parent.parent / "data"
LVM = DATA / "lvm" / "long_single_header_multi_ch.lvm"
UFF_ASCII = DATA / "pyuff" / "Sample_UFF58_ascii.uff"
UFF_BIN = DATA / "pyuff" / "Sample_UFF58b_bin.uff"

LVM_CHANNELS = {"F": "hammer:force::roving", "m_1": "A1:acceleration::A1",
                "m_2": "A2:acceleration::A2"}
LVM_POINTS = {"A1": {"x_mm": 0.0, "y_mm": 0.0, "label": "driving point"},
              "A2": (300.0, 20.0)}


def import_quietly(*args, **kwargs):
    """import_file, collecting its ImportNoteWarnings -> (result, list of warning texts)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ImportNoteWarning)
        result = import_file(*args, **kwargs)
    other = [w for w in caught if not issubclass(w.category, ImportNoteWarning)]
    assert not other, [str(w.message) for w in other]
    return result, [str(w.message) for w in caught]


def level_trigger_hits(force: np.ndarray, fs_hz: float, *, fraction: float = 0.25,
                       dead_time_s: float = 0.5) -> np.ndarray:
    """Sample indices where |force - baseline| first passes ``fraction`` of its peak, at
    least ``dead_time_s`` apart (one index a hit)."""
    x = np.abs(force - np.median(force))
    above = np.flatnonzero(x > fraction * x.max())
    hits = [above[0]]
    for i in above[1:]:
        if i - hits[-1] > dead_time_s * fs_hz:
            hits.append(i)
    return np.asarray(hits)


# -- the LabVIEW hammer test --------------------------------------------------------------

def test_lvm_source_is_read_as_the_file_says():
    source = read_source(LVM)
    assert source.format == "lvm"
    assert [c.name for c in source.columns] == ["F", "m_1", "m_2"]
    assert [c.unit_label for c in source.columns] == ["g", "m/s^2", "m/s^2"]
    assert source.fs_hz == 1024.0, source.rate_note
    assert "0.000977" in source.rate_note and "1024 Hz" in source.rate_note
    assert source.n_samples == 16384
    assert any("8192" in n and "16384" in n for n in source.notes), source.notes
    # the segment's time, with its decimal comma, to the microsecond
    assert source.start_time[0] == "2013-08-30T09:18:17.725441"
    assert source.metadata["operator"] == "Korisnik"
    # first and last data rows as written in the file
    first = [c.values[0] for c in source.columns]
    last = [c.values[-1] for c in source.columns]
    np.testing.assert_array_equal(first, [0.052530, 0.234571, 0.244440])
    np.testing.assert_array_equal(last, [0.052073, 0.235689, 0.263686])


def test_lvm_import_gives_1024_hz_three_channels_and_two_hits(tmp_path):
    out = tmp_path / "hammer.mcap"
    result, warned = import_quietly(LVM, out, kind="hammer_test", racket="LAB-1",
                                    channels=LVM_CHANNELS, units={"F": "N"},
                                    points=LVM_POINTS, hit_points=["A1"])
    assert recordings.check(out) == []
    rec = recordings.read(out)
    assert rec.fs_hz == 1024.0
    assert sorted(rec.sensor_topics) == ["/daq/A1", "/daq/A2", "/daq/hammer"]
    assert [rec.n_samples(t) for t in sorted(rec.sensor_topics)] == [16384] * 3
    assert rec.kind == "hammer_test" and rec.racket_id == "LAB-1"
    assert rec.channels["/daq/hammer"]["unit"] == "N"
    assert rec.channels["/daq/hammer"]["point"] == "roving"
    assert rec.events("point") == [(0.0, {"point": "A1"})]
    assert rec.points["A2"] == {"x_mm": 300.0, "y_mm": 20.0, "label": ""}

    t_s, force_n = rec.samples("hammer")
    np.testing.assert_array_equal(force_n, read_source(LVM).column("F").values
                                  .astype(np.float32))
    hits = level_trigger_hits(force_n.astype(np.float64), rec.fs_hz)
    assert len(hits) == 2, f"hits at samples {hits.tolist()}"
    assert 0.05 <= t_s[hits[0]] <= 0.12, f"weak hit at {t_s[hits[0]]:.4f} s"
    assert abs(hits[1] - 8275) <= 3, f"strong hit at sample {hits[1]}"
    np.testing.assert_allclose(t_s[hits[1]] - t_s[hits[0]], 8.0, atol=0.1)

    # what the importer decided is warned and kept in the recording
    assert any("taken as 1024 Hz" in w for w in warned), warned
    assert any("16384" in w for w in warned), warned
    assert any("full scale not given for 3" in w for w in warned), warned
    assert any("the force's largest excursions are negative (-18.09 N" in w and
               "--scale F=-1" in w for w in warned), warned
    notes = json.loads(rec.session["import_notes"])
    assert any("labels it 'g', taken as 'N' as --unit F=N says" in n for n in notes), notes
    assert set(warned) <= {f"{LVM.name}: {n}" for n in notes}
    mapping = json.loads(rec.session["import_channels"])
    assert mapping["F"]["unit_label_in_file"] == "g"
    assert mapping["F"]["full_scale_from"] == "estimated"
    assert rec.session["import_source_sha256"] == (
        "ab5674430fbd20e46f34cf1217defc98cd2e05558b8c7d785a435a2e5b3ddd76")
    # no full scale given: 1.5 x the peak, rounded up to 3 digits
    peak = float(np.max(np.abs(force_n)))
    assert peak * 1.5 <= rec.full_scale("hammer") <= peak * 1.5 * 1.01
    assert rec.session["created"] == "2013-08-30T09:18:17.725441"
    assert rec.start_time_ns == 1377854297725441000


def test_lvm_force_labelled_g_is_refused_without_override(tmp_path):
    out = tmp_path / "hammer.mcap"
    with pytest.raises(ImportFileError, match=(
            r"long_single_header_multi_ch\.lvm: column 'F': mapped to a force sensor, but its "
            r"unit is 'g' \(the file's Y_Unit_Label\).*--unit F=N")) as info:
        import_file(LVM, out, channels=LVM_CHANNELS, points=LVM_POINTS)
    assert (info.value.column, info.value.found) == ("F", "g")
    assert list(tmp_path.iterdir()) == []  # nothing written, not even a .partial


def test_lvm_without_mapping_does_not_guess_what_g_is(tmp_path):
    with pytest.raises(ImportFileError, match=r"column 'F': cannot tell whether it is a force "
                                              r"or an acceleration: unit 'g'"):
        import_file(LVM, tmp_path / "x.mcap", points=LVM_POINTS)


def test_lvm_unit_override_through_channel_spec_and_units(tmp_path):
    # the UNIT field of --channel is an override too; kN is converted to N
    channels = dict(LVM_CHANNELS, F="hammer:force:kN:roving")
    result, _ = import_quietly(LVM, tmp_path / "kn.mcap", channels=channels,
                               points=LVM_POINTS, full_scales={"F": 0.5, "m_1": 50,
                                                               "m_2": 50})
    rec = recordings.read(result.path)
    _, force_n = rec.samples("hammer")
    raw = read_source(LVM).column("F").values
    np.testing.assert_allclose(force_n, (raw * 1000).astype(np.float32), rtol=1e-7)
    assert rec.full_scale("hammer") == 500.0
    assert result.channels.set_index("column").loc["F", "full_scale_from"] == "given"
    # --unit and --channel that contradict each other
    with pytest.raises(ImportFileError, match=r"column 'F': --unit says 'N' but --channel "
                                              r"says 'kN'"):
        import_file(LVM, tmp_path / "y.mcap", channels=channels, units={"F": "N"},
                    points=LVM_POINTS)


def test_lvm_scale_flips_and_scales(tmp_path):
    result, _ = import_quietly(LVM, tmp_path / "s.mcap", channels=LVM_CHANNELS,
                               units=["F=N"], scales=["F=-2.5"], points=LVM_POINTS)
    _, force_n = recordings.read(result.path).samples("hammer")
    raw = read_source(LVM).column("F").values
    np.testing.assert_allclose(force_n, (raw * -2.5).astype(np.float32), rtol=1e-7)


def test_lvm_accelerometer_in_g_is_converted(tmp_path):
    # a column the user declares an acceleration in g is converted with standard gravity
    channels = {"F": "A1:acceleration::A1"}
    result, _ = import_quietly(LVM, tmp_path / "g.mcap", kind="strokes", channels=channels)
    _, accel = recordings.read(result.path).samples("A1")
    raw = read_source(LVM).column("F").values
    np.testing.assert_allclose(accel, (raw * 9.80665).astype(np.float32), rtol=1e-7)
    assert any("g converted to m/s^2 (x 9.80665)" in n for n in result.notes), result.notes


def _comma_lvm(delta_x: str = "0,0005") -> str:
    """A small LabVIEW file of the other common shape: decimal comma, an X column, a
    comment on one row (made up here, after the layout of the real file)."""
    header = (
        "LabVIEW Measurement\t\nWriter_Version\t2\nReader_Version\t2\nSeparator\tTab\n"
        "Decimal_Separator\t,\nMulti_Headings\tNo\nX_Columns\tOne\nTime_Pref\tAbsolute\n"
        "Operator\tlab\nDate\t2024/03/05\nTime\t14:02:03,5\n***End_of_Header***\t\n\t\n")
    segment = (
        "Channels\t2\t\t\nSamples\t6\t6\t\nDate\t2024/03/05\t2024/03/05\t\n"
        "Time\t14:02:03,5\t14:02:03,5\t\nY_Unit_Label\tN\tg\t\nX_Dimension\tTime\tTime\t\n"
        "X0\t0,0000000000000000E+0\t0,0000000000000000E+0\t\n"
        f"Delta_X\t{delta_x}\t{delta_x}\t\n***End_of_Header***\t\t\t\n"
        "X_Value\thammer\tgrip\tComment\n")
    rows = [f"{i * 0.0005:.4f}\t{i * 1.5:.2f}\t{-i * 0.25:.3f}".replace(".", ",")
            + ("\tfirst hit" if i == 2 else "") for i in range(6)]
    return header, segment + "\n".join(rows) + "\n"


def test_lvm_with_decimal_comma_x_column_and_comment(tmp_path):
    header, segment = _comma_lvm()
    path = tmp_path / "comma.lvm"
    path.write_text(header + segment)
    source = read_source(path)
    assert source.fs_hz == 2000.0 and source.rate_note is None
    assert [(c.name, c.unit_label) for c in source.columns] == [("hammer", "N"),
                                                                ("grip", "g")]
    np.testing.assert_array_equal(source.column("hammer").values,
                                  [0.0, 1.5, 3.0, 4.5, 6.0, 7.5])
    np.testing.assert_array_equal(source.column("grip").values,
                                  [0.0, -0.25, -0.5, -0.75, -1.0, -1.25])
    assert any("carry a comment" in n and "first hit" in n for n in source.notes)
    assert source.start_time == ("2024-03-05T14:02:03.5", 1709647323500000000)


def test_lvm_with_two_segments_needs_a_choice(tmp_path):
    header, first = _comma_lvm()
    _, second = _comma_lvm("0,001")
    path = tmp_path / "two.lvm"
    path.write_text(header + first + "\n" + second)
    with pytest.raises(ImportFileError, match=r"two\.lvm: the file has 2 data segments\. "
                                              r"Choose one with --segment N \(1 to 2\)"):
        read_source(path)
    assert read_source(path, segment=1).fs_hz == 2000.0
    assert read_source(path, segment=2).fs_hz == 1000.0


# -- UFF 58 -------------------------------------------------------------------------------

MIC = {"1": "mic:acceleration:m/s^2:mic"}


def test_uff58_ascii_and_binary_give_the_same_samples(tmp_path):
    results = {}
    for name, path in (("ascii", UFF_ASCII), ("bin", UFF_BIN)):
        result, warned = import_quietly(path, tmp_path / f"{name}.mcap", kind="strokes",
                                        racket="R", channels=MIC)
        assert recordings.check(result.path) == []
        assert any("taken as 65536 Hz" in w for w in warned), warned
        rec = recordings.read(result.path)
        assert rec.fs_hz == 65536.0
        assert rec.n_samples("mic") == 79292
        _, values = rec.samples("mic")
        # the same numbers as pyuff reads, as float32
        expected = pyuff.UFF(str(path)).read_sets(0)["data"]
        np.testing.assert_array_equal(values, np.asarray(expected).astype(np.float32))
        results[name] = values
        assert rec.session["created"] == "2016-04-18T13:49:58"
    # ASCII is written with six significant digits (E13.5) of the binary's float32 values
    np.testing.assert_allclose(results["ascii"], results["bin"], rtol=5.1e-6, atol=1e-12)
    np.testing.assert_allclose(np.max(np.abs(results["bin"])), 0.14130394, rtol=1e-6)


def test_uff58_record_named_by_response_name(tmp_path):
    result, _ = import_quietly(UFF_BIN, tmp_path / "m.mcap",
                               channels={"Mic 01": "mic:acceleration:m/s^2:mic"})
    assert result.channels["column"].tolist() == ["1"]
    assert result.kind == "strokes"


def test_uff58_sound_pressure_is_refused_unless_mapped(tmp_path):
    with pytest.raises(ImportFileError, match=r"Sample_UFF58b_bin\.uff: column '1': the file "
                                              r"says it is sound pressure.*--channel '1="):
        import_file(UFF_BIN, tmp_path / "m.mcap")
    # declared an acceleration but the unit label is still Pa
    with pytest.raises(ImportFileError, match=r"column '1': mapped to an acceleration sensor, "
                                              r"but its unit is 'Pa'"):
        import_file(UFF_BIN, tmp_path / "m.mcap", channels={"1": "mic:acceleration::mic"})


def _write_uff58(path: Path, records: list[dict]) -> None:
    uff = pyuff.UFF(str(path))
    uff.write_sets(records, mode="overwrite")


def _record(data, *, func_type=1, ordinate=12, unit="m/s^2", inc=1 / 2048, name="acc",
            node=1):
    """A dataset 58 record: the real sample's header with these fields changed."""
    record = dict(pyuff.UFF(str(UFF_ASCII)).read_sets(0))
    data = np.asarray(data, dtype=np.float64)
    record.update(binary=0, id1=name, func_type=func_type, rsp_ent_name=name, rsp_node=node,
                  rsp_dir=3, ord_data_type=4, num_pts=data.size, abscissa_inc=inc,
                  ordinate_spec_data_type=ordinate, ordinate_axis_units_lab=unit,
                  ordinate_axis_lab=name, data=data, x=np.arange(data.size) * inc)
    return record


def test_uff58_quantities_come_from_the_ordinate_type(tmp_path):
    rng = np.random.default_rng(1)
    force, accel = rng.normal(0, 10, 4096), rng.normal(0, 50, 4096)
    path = tmp_path / "hammer.uff"
    _write_uff58(path, [_record(force, ordinate=13, unit="N", name="hammer", node=7),
                        _record(accel, ordinate=12, unit="g", name="G", node=1)])
    assert detect_format(path) == "uff58"
    result, _ = import_quietly(path, tmp_path / "h.mcap", points={"G": (70, 0)},
                               channels={"hammer": "hammer", "G": "G::g:G"},
                               full_scales={"hammer": 500, "G": 500})
    rec = recordings.read(result.path)
    assert rec.kind == "hammer_test"
    assert rec.fs_hz == 2048.0
    assert rec.channels["/daq/hammer"]["quantity"] == "force"
    assert rec.channels["/daq/G"]["quantity"] == "acceleration"
    np.testing.assert_allclose(rec.samples("hammer")[1], force.astype(np.float32), rtol=1e-6)
    np.testing.assert_allclose(rec.samples("G")[1], (accel * 9.80665).astype(np.float32),
                               rtol=1e-6)
    assert rec.full_scale("G") == pytest.approx(500 * 9.80665)


def test_uff58_frf_is_not_a_recording(tmp_path):
    path = tmp_path / "frf.uff"
    _write_uff58(path, [_record(np.ones(16), func_type=4)])
    with pytest.raises(ImportFileError, match=r"frf\.uff: UFF record 1 is a frequency "
                                              r"response function \(function type 4\)"):
        import_file(path, tmp_path / "x.mcap")


def test_uff58_records_on_different_clocks_are_refused(tmp_path):
    path = tmp_path / "two.uff"
    _write_uff58(path, [_record(np.ones(16), name="a"), _record(np.ones(32), name="b")])
    with pytest.raises(ImportFileError, match=r"UFF record 2 has 32 samples.*one sample clock"):
        read_source(path)


# -- CSV ------------------------------------------------------------------------------------

def _write_csv(path: Path, fs_hz=51200.0, n=3000, t0_s=0.0, seed=3):
    rng = np.random.default_rng(seed)
    t_s = t0_s + np.arange(n) / fs_hz
    cols = {"hammer": rng.normal(0, 100, n), "grip": rng.normal(0, 500, n),
            "wrist": rng.normal(0, 5, n)}
    with open(path, "w") as fh:
        fh.write("t_s,hammer [N],grip (m/s^2),wrist [g]\n")
        for i in range(n):
            fh.write(f"{t_s[i]:.9f},{cols['hammer'][i]:.7g},{cols['grip'][i]:.7g},"
                     f"{cols['wrist'][i]:.7g}\n")
    return t_s, cols


def test_csv_round_trip(tmp_path):
    csv_path = tmp_path / "strokes.csv"
    _, cols = _write_csv(csv_path)
    out = tmp_path / "strokes.mcap"
    result, warned = import_quietly(
        csv_path, out, kind="strokes", racket="TSL",
        channels=["hammer=ball:force:N:G", "grip=grip:acceleration::G:-z",
                  "wrist=wrist:acceleration::wrist"],
        full_scales={"hammer": 2000, "grip": 5000, "wrist": 50},
        points={"G": (70, 0, "grip"), "wrist": (-30, 0, "wrist")},
        start_time="2024-05-01T10:00:00+02:00", extra_session={"player": "P1"})
    # everything was stated but the rate, which the time column gives to 1e-9 s
    assert len(warned) == 1 and "taken as 51200 Hz" in warned[0], warned
    assert recordings.check(out) == []
    rec = recordings.read(out)
    assert rec.fs_hz == 51200.0
    assert rec.kind == "strokes" and rec.session["player"] == "P1"
    assert rec.start_time_ns == 1714550400 * 10**9
    assert rec.session["created"] == "2024-05-01T10:00:00+02:00"
    assert rec.channels["/daq/grip"]["direction"] == "-z"
    assert rec.channels["/daq/ball"]["point"] == "G"
    expected = {"ball": cols["hammer"], "grip": cols["grip"],
                "wrist": cols["wrist"] * 9.80665}
    for sensor, values in expected.items():
        t_s, got = rec.samples(sensor)
        assert got.size == 3000
        np.testing.assert_allclose(got, values.astype(np.float32), rtol=1e-6, atol=1e-6,
                                   err_msg=sensor)
    np.testing.assert_allclose(t_s[-1], 2999 / 51200.0, rtol=1e-12)
    assert rec.full_scale("wrist") == pytest.approx(50 * 9.80665)
    assert rec.points["G"]["label"] == "grip"


def test_csv_without_time_column_needs_a_rate(tmp_path):
    path = tmp_path / "norate.csv"
    path.write_text("hammer [N];G [m/s^2]\n0,5;1,25\n1,5;-2,5\n2;3\n")
    with pytest.raises(ImportFileError, match=r"norate\.csv: no time column and no sample "
                                              r"rate.*--rate HZ"):
        read_source(path)
    source = read_source(path, rate_hz=1000)
    assert source.fs_hz == 1000.0
    np.testing.assert_array_equal(source.column("hammer").values, [0.5, 1.5, 2.0])
    np.testing.assert_array_equal(source.column("G [m/s^2]").values, [1.25, -2.5, 3.0])


def test_csv_time_in_ms_and_offset_start(tmp_path):
    path = tmp_path / "ms.csv"
    path.write_text("time [ms],G [m/s^2]\n" +
                    "".join(f"{10 + i * 0.5:.1f},{i}\n" for i in range(8)))
    source = read_source(path)
    assert source.fs_hz == 2000.0
    assert source.t0_s == pytest.approx(0.010)
    result, _ = import_quietly(path, tmp_path / "ms.mcap", kind="strokes",
                               start_time="2024-01-01T00:00:00Z", full_scales={"G": 100})
    rec = recordings.read(result.path)
    assert rec.start_time_ns == 1704067200 * 10**9 + 10_000_000


@pytest.mark.parametrize("text, match", [
    ("t_s,G [m/s^2]\n0,1\n0.001,x\n0.002,3\n",
     r"bad\.csv: column 'G \[m/s\^2\]': 1 cell\(s\) are empty or not numbers, the first in "
     r"data row 2: 'x'"),
    ("t_s,G [m/s^2]\n0,1\n0.001,\n0.002,3\n", r"empty or not numbers, the first in data row 2"),
    ("t_s,G [m/s^2]\n0,1\n0.001,2\n0.0035,3\n0.004,4\n", r"column 't_s': time is not "
                                                         r"uniformly sampled: data row 3 is "
                                                         r"at 0.0035, 0.0025 s after"),
    ("t_s,G [m/s^2]\n0,1\n0.001,2\n0.001,3\n", r"column 't_s': time does not increase at "
                                               r"data row 3"),
    ("1,2\n3,4\n", r"the first row \['1', '2'\] is numbers, not a header"),
    ("", r"the file is empty"),
    ("t_s,G [m/s^2]\n", r"a header but no data rows"),
    ("t_s,G [parsec]\n0,1\n0.001,2\n", r"column 'G': cannot tell whether it is a force or an "
                                       r"acceleration: unit 'parsec'"),
])
def test_csv_bad_input_is_refused(tmp_path, text, match):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ImportFileError, match=match):
        import_file(path, tmp_path / "bad.mcap", kind="strokes")
    assert not (tmp_path / "bad.mcap").exists()


def test_csv_rate_disagreeing_with_time_column(tmp_path):
    path = tmp_path / "r.csv"
    path.write_text("t,G [m/s^2]\n0,1\n0.001,2\n0.002,3\n")
    with pytest.raises(ImportFileError, match=r"--rate 500 Hz disagrees with the time column, "
                                              r"which gives 1000 Hz"):
        read_source(path, rate_hz=500)


# -- mapping and option errors --------------------------------------------------------------

@pytest.mark.parametrize("kwargs, match", [
    (dict(units={"X": "N"}), r"--unit names column 'X', which the file does not have.*"
                             r"'F' \[g\], 'm_1' \[m/s\^2\], 'm_2' \[m/s\^2\]"),
    (dict(channels={"F": "A1:force:N:roving", "m_1": "A1:acceleration::A1"}),
     r"column 'm_1': sensor 'A1' is already column 'F'"),
    (dict(channels={"F": "hammer:weight:N"}), r"quantity must be one of \['force', "
                                              r"'acceleration'\], got 'weight'"),
    (dict(channels={"F": "hammer:force:N:roving", "m_1": "G:acceleration::G"}, points=None),
     r"a hammer_test recording needs its measurement points.*--point ID=X_MM,Y_MM"),
    (dict(channels={"F": "hammer:force:N:roving", "m_1": "G:acceleration::G"}),
     r"a hammer_test needs a driving point: the point of an accelerometer \(\['G'\]\)"),
    (dict(channels={"F": "hammer:force:N:roving", "m_1": "A1:acceleration::A1",
                    "m_2": "T:acceleration::T"}),
     r"column 'm_2': sensor 'T' sits at point 'T', which is not among the points"),
    (dict(channels={"m_1": "A1:acceleration::A1"}, scales={"F": "2"}),
     r"--scale is given for column\(s\) \['F'\], which no --channel imports"),
    (dict(channels={"m_1": "A1:acceleration::A1"}, full_scales={"m_1": "-3"}),
     r"column 'm_1': --full-scale must be a positive number, got '-3'"),
    (dict(channels=LVM_CHANNELS, units={"F": "N"}, hit_points=["P9"]),
     r"--hit-point 'P9' is not one of the points \['A1', 'A2'\]"),
    (dict(channels=LVM_CHANNELS, units={"F": "N"}, hit_points=["A1@20"]),
     r"--hit-point A1@20: the recording is only 16 s long"),
    (dict(channels=LVM_CHANNELS, units={"F": "N"}, segment=2),
     r"segment 2 does not exist.*segments 1 to 1"),
    (dict(channels=LVM_CHANNELS, units={"F": "N"}, time_column="t"),
     r"time_column applies to csv files; this one is lvm"),
    (dict(channels=LVM_CHANNELS, units={"F": "N"}, kind="free"),
     r"--kind must be 'hammer_test' or 'strokes', got 'free'"),
])
def test_mapping_errors_name_the_problem(tmp_path, kwargs, match):
    kwargs = {"points": LVM_POINTS, **kwargs}
    with pytest.raises(ValueError, match=match):
        import_file(LVM, tmp_path / "x.mcap", **kwargs)
    assert list(tmp_path.iterdir()) == []


def test_file_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"nope\.lvm: no such file"):
        import_file(tmp_path / "nope.lvm", tmp_path / "x.mcap")
    with pytest.raises(ValueError, match=r"the output must not be the input file"):
        import_file(LVM, LVM)
    mcap = tmp_path / "already.mcap"
    import_quietly(LVM, mcap, channels={"m_1": "A1:acceleration::A1"}, kind="strokes")
    with pytest.raises(ImportFileError, match=r"already\.mcap: is an MCAP file, a recording "
                                              r"already"):
        import_file(mcap, tmp_path / "y.mcap")
    fake = tmp_path / "fake.lvm"
    fake.write_text("LabVIEW Measurement\t\nWriter_Version\t2\n")
    with pytest.raises(ImportFileError, match=r"fake\.lvm: (no data segment|LabVIEW "
                                              r"measurement file not understood)"):
        read_source(fake)
    not_lvm = tmp_path / "table.lvm"
    not_lvm.write_text("x,y\n1,2\n")
    assert detect_format(not_lvm) == "csv"  # the content decides, not the name
    with pytest.raises(ImportFileError, match=r"table\.lvm: not a LabVIEW measurement file"):
        read_source(not_lvm, format="lvm")


def test_lvm_with_non_numeric_field_is_refused(tmp_path):
    lines = LVM.read_text().splitlines(keepends=True)
    header_end = next(i for i, ln in enumerate(lines) if ln.startswith("X_Value"))
    lines[header_end + 5] = "\t0.05\tabc\t0.24\n"
    bad = tmp_path / "bad.lvm"
    bad.write_text("".join(lines))
    with pytest.raises(ImportFileError, match=r"bad\.lvm: column 'm_1': 1 data row\(s\) are "
                                              r"empty or not numbers, the first is data row 5"):
        read_source(bad)


# -- the small parsers ----------------------------------------------------------------------

def test_rate_from_period():
    assert rate_from_period(0.000977, 5e-7)[0] == 1024.0
    assert rate_from_period(1.52588e-05, 5e-11)[0] == 65536.0
    assert rate_from_period(0.001, 5e-7) == (1000.0, None)
    assert rate_from_period(1 / 51200, 0.0) == (51200.0, None)
    fs, note = rate_from_period(0.3, 0.05)  # too coarse to round: kept, and said
    np.testing.assert_allclose(fs, 1 / 0.3)
    assert "kept unrounded" in note
    with pytest.raises(ValueError, match=r"sampling period must be positive and finite, "
                                         r"got -1.0 s"):
        rate_from_period(-1.0, 0.0)


def test_small_parsers():
    assert ChannelSpec.parse("hammer:force::roving") == ChannelSpec("hammer", "force", None,
                                                                    "roving")
    assert ChannelSpec.parse("G:accel") == ChannelSpec("G", "acceleration")
    assert str(ChannelSpec.parse("G::g:G")) == "G::g:G"
    with pytest.raises(ValueError, match=r"SENSOR:QUANTITY:UNIT:POINT\[:DIRECTION\], got "
                                         r"'a:b:c:d:e:f'"):
        ChannelSpec.parse("a:b:c:d:e:f")
    assert parse_point("G=70,0,grip") == ("G", {"x_mm": 70.0, "y_mm": 0.0, "label": "grip"})
    with pytest.raises(ValueError, match=r"--point takes ID=X_MM,Y_MM\[,LABEL\], got 'G=70'"):
        parse_point("G=70")
    assert parse_hit_point("P07@2.5") == ("P07", 2.5)
    assert parse_hit_point("P07") == ("P07", 0.0)
    assert parse_iso("2013-08-30T09:18:17,725441") == (
        "2013-08-30T09:18:17.725441", 1377854297725441000, False)
    assert parse_iso("2013-08-30 09:18:17.1234567+02:00")[1] == \
        1377854297123456700 - 2 * 3600 * 10**9
    with pytest.raises(ValueError, match=r"--start-time must be an ISO 8601 date-time"):
        parse_iso("yesterday")


# -- the command line -----------------------------------------------------------------------

def _parser():
    parser = argparse.ArgumentParser(prog="wristshock recordings")
    commands_import.register(parser.add_subparsers(dest="command"))
    return parser


def test_cli_import_and_list(tmp_path, capsys):
    parser = _parser()
    points = tmp_path / "points.json"
    points.write_text(json.dumps({"A1": {"x_mm": 0, "y_mm": 0, "label": "drive"}}))
    out = tmp_path / "cli.mcap"
    args = parser.parse_args([
        "import", str(LVM), "-o", str(out), "--racket", "LAB", "--kind", "hammer_test",
        "--channel", "F=hammer:force::roving", "--channel", "m_1=A1:acceleration::A1",
        "--unit", "F=N", "--full-scale", "F=100", "--full-scale", "m_1=50",
        "--points", str(points), "--point", "A2=300,20", "--hit-point", "A1",
        "--hit-point", "A2@8", "--operator", "me"])
    assert args.func(args) == 0
    captured = capsys.readouterr()
    assert "2 channel(s) at 1024 Hz, 16384 samples (16 s)" in captured.out
    assert "'F' -> /daq/hammer: force in N (numbers in N, from --unit F=N; label in file: g)" \
        in captured.out
    assert "note: long_single_header_multi_ch.lvm: Delta_X" in captured.err
    rec = recordings.read(out)
    assert rec.events("point") == [(0.0, {"point": "A1"}), (8.0, {"point": "A2"})]
    assert rec.session["operator"] == "me"
    assert rec.full_scale("hammer") == 100.0

    args = parser.parse_args(["import", str(UFF_ASCII), "--list"])
    assert args.func(args) == 0
    listed = capsys.readouterr().out
    assert "79292 samples a column at 65536 Hz" in listed
    assert "'1' (or 'Mic 01'): [Pa], the file says sound pressure" in listed

    args = parser.parse_args(["import", str(LVM)])
    with pytest.raises(ValueError, match=r"-o OUT\.mcap is required"):
        args.func(args)


def test_cli_help_documents_the_mapping(capsys):
    with pytest.raises(SystemExit) as info:
        _parser().parse_args(["import", "--help"])
    assert info.value.code == 0
    text = capsys.readouterr().out
    for needle in ("COLUMN=SENSOR:QUANTITY:UNIT:POINT", "--unit COLUMN=UNIT", "--full-scale",
                   "--points FILE.json", "--start-time ISO", "--rate HZ", "refused until"):
        assert needle in text, needle


def test_wristshock_command_line_refuses_then_accepts_the_force_unit(tmp_path, capsys):
    from wristshock import cli

    out = tmp_path / "cli.mcap"
    base = ["recordings", "import", str(LVM), "-o", str(out), "--racket", "LAB",
            "--channel", "F=hammer:force::roving", "--channel", "m_1=A1:acceleration::A1",
            "--point", "A1=0,0"]
    assert cli.main(base) == 2
    err = capsys.readouterr().err
    assert "error: " in err and "column 'F'" in err and "'g'" in err and "--unit F=N" in err
    assert not out.exists()
    assert cli.main([*base, "--unit", "F=N"]) == 0
    assert recordings.check(out) == []
    assert recordings.read(out).channels["/daq/hammer"]["unit"] == "N"
