"""UFF 58 FRFs in and out, UFF 55 modes out (through pyuff)."""

import gc
import warnings
from pathlib import Path

import numpy as np
import pytest
import pyuff

from ident import identify_detailed
from ident.uff import UFFError, read_frfs, write_frfs, write_modes

DATA = Path(__file__).parent.parent / "data" / "ident"


def test_pyuff_file_reads_as_accelerance_row():
    frfs, points = read_frfs(DATA / "pyuff_frf.uff")
    assert frfs.kind == "accelerance"
    assert frfs.responses == ("1", "1", "1") and frfs.points == ("1", "2", "3")
    assert frfs.freq_hz[0] == 1.0 and frfs.freq_hz[-1] == 1000.0, frfs.freq_hz[[0, -1]]
    ref = np.genfromtxt(DATA / "meas_point_2.txt", dtype=complex)[1:]
    np.testing.assert_allclose(frfs.frf[1], ref, rtol=1e-5, atol=1e-9)
    assert set(points) == {"1", "2", "3"}


def test_frf_round_trip_keeps_names_kind_and_window(hammer_recording, tmp_path):
    result = identify_detailed(hammer_recording[0], max_order=20, n_boot=0)
    out = write_frfs(tmp_path / "frfs.uff", result.frfs, points=result.model.points)
    back, points = read_frfs(out)
    assert back.responses == result.frfs.responses and back.points == result.frfs.points
    assert back.kind == result.frfs.kind
    np.testing.assert_allclose(back.decay_rate_1_s, result.frfs.decay_rate_1_s, rtol=1e-12)
    np.testing.assert_allclose(back.frf, result.frfs.frf, rtol=1e-4,
                               atol=1e-4 * np.abs(result.frfs.frf).max())
    assert points["P02"]["x_mm"] == pytest.approx(300.0)
    modes = write_modes(tmp_path / "modes.uff", result.model)
    sets = pyuff.UFF(str(modes)).read_sets()
    shapes = [s for s in sets if s["type"] == 55]
    assert len(shapes) == result.model.n_modes, len(shapes)
    np.testing.assert_allclose([s["freq"] for s in shapes], result.model.f_hz, rtol=1e-5)


def test_file_without_frfs_is_an_error(tmp_path):
    path = tmp_path / "nodes.uff"
    pyuff.UFF(str(path)).write_sets([pyuff.prepare_15(node_nums=[1], def_cs=[0], disp_cs=[0],
                                                      color=[1], x=[0.0], y=[0.0], z=[0.0])],
                                    mode="add")
    with pytest.raises(UFFError, match="no dataset 58 with func_type 4"):
        read_frfs(path)


def test_uff_without_driving_point_is_an_error(tmp_path):
    from ident import IdentError, identify

    frfs, _ = read_frfs(DATA / "pyuff_frf.uff")
    cross = frfs.select([1, 2])  # response 1, hammer at 2 and 3: no 1/1
    path = write_frfs(tmp_path / "cross.uff", cross)
    with pytest.raises(IdentError, match="no driving point"):
        identify(path)


def test_pyuff_model_fits_the_measured_frfs():
    from ident import identify

    model = identify(DATA / "pyuff_frf.uff", band_hz=(10, 1000))
    corr = [c["frac"] for c in model.quality["frf_correlation"]]
    assert min(corr) > 0.98, model.quality["frf_correlation"]
    assert np.all(model.modes["mpc_1"] > 0.98), model.modes
    # Measured data: the "driving point" 1/1 has modal constants of alternating sign (a real
    # collocated driving point has A = phi^2 > 0), so its mode shapes are NaN where A < 0.
    a_driving = model.constants("1").loc["1"].to_numpy()
    shapes = model.mode_shapes("1").loc["1"].to_numpy()
    np.testing.assert_allclose(shapes[a_driving > 0] ** 2, a_driving[a_driving > 0], rtol=1e-12)
    assert np.all(np.isnan(shapes[a_driving <= 0])), shapes


# --- damaged files -------------------------------------------------------------------------
# A small good file (dataset 15, then FRFs G/G, G/P01, G/P02 on 0, 2, ..., 126 Hz) is written
# by write_frfs and damaged in place; 58b copies are rewritten through pyuff.

N_LINES = 64
HEADER_58 = 13  # start marker, type line, 5 id lines, 6 records


def _good_uff(tmp_path, *, binary=False, uneven=False, n_frf=3, name="good.uff"):
    from ident.frf import FRFSet

    freq = np.arange(N_LINES) * 2.0
    if uneven:
        freq = freq + 0.5 * (np.arange(N_LINES) % 2)
    frf = np.vstack([1.0 / (1.0 - (freq / (40.0 + 10 * k)) ** 2 + 0.02j * freq)
                     for k in range(n_frf)])
    frfs = FRFSet(freq_hz=freq, frf=frf, responses=("G",) * n_frf,
                  points=("G", "P01", "P02")[:n_frf])
    path = write_frfs(tmp_path / name, frfs, points={"G": {"x_mm": 70.0, "y_mm": 0.0}})
    if binary:
        sets = pyuff.UFF(str(path)).read_sets()
        for s in sets:
            if s["type"] == 58:
                s["binary"] = 1
        path.unlink()
        # pyuff's 58b writer reopens the file and leaves that handle to the garbage collector:
        # its ResourceWarning (an error under filterwarnings=error) is pyuff's, not ours.
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ResourceWarning)
            pyuff.UFF(str(path)).write_sets(sets, mode="add")
            gc.collect()
    return path


def _last_dataset(raw: bytes) -> int:
    """Offset of the start marker of the last dataset 58."""
    return raw.rfind(b"    -1\n    58")


def _cut(path, offset_in_last: int, name="cut.uff"):
    raw = path.read_bytes()
    out = path.with_name(name)
    out.write_bytes(raw[:_last_dataset(raw) + offset_in_last])
    return out


def _header_bytes(raw: bytes) -> int:
    """Bytes of the header of the last dataset 58 (start marker included)."""
    start = _last_dataset(raw)
    return len(b"".join(raw[start:].splitlines(True)[:HEADER_58]))


def _edit(path, n_frf: int, row: int, col: slice, text: str, name="edited.uff"):
    """Replace columns ``col`` of line ``row`` of FRF ``n_frf`` (from 1), counting rows from
    the type line ``    58`` (7 = the counts record, 12 = the first data line)."""
    lines = path.read_text().splitlines(True)
    starts = [i for i, line in enumerate(lines) if line.startswith("    58")]
    i = starts[n_frf - 1] + row
    width = col.stop - col.start
    lines[i] = lines[i][:col.start] + text.rjust(width) + lines[i][col.stop:]
    out = path.with_name(name)
    out.write_text("".join(lines))
    return out


def _error(path) -> str:
    with pytest.raises(UFFError) as info:
        read_frfs(path)
    message = str(info.value)
    assert message.startswith(f"{path}: "), message
    return message


@pytest.mark.parametrize("binary", [False, True], ids=["ascii", "58b"])
def test_file_cut_in_the_data_names_the_dataset_and_the_counts(tmp_path, binary):
    good = _good_uff(tmp_path, binary=binary)
    raw = good.read_bytes()
    # 10 whole ASCII lines hold 20 lines of frequency; in 58b 20 values of 16 bytes and a bit
    keep = _header_bytes(raw) + (10 * 81 + 30 if not binary else 20 * 16 + 5)
    path = _cut(good, keep)
    got = "20 are there" + (" \\(325 of 1024 bytes\\)" if binary else "")
    with pytest.raises(UFFError, match=(
            r"the file looks truncated: the 4th dataset of the file \(FRF 3, response G, "
            rf"reference P02\) is incomplete: its header announces 64 frequency lines, only "
            rf"{got} and its end marker '    -1' is missing\. Read intact before it: 2 "
            r"complete FRF datasets \(58, func_type 4\) and 1 other dataset\. The whole file "
            r"is refused")):
        read_frfs(path)
    assert str(path) in _error(path)


@pytest.mark.parametrize("binary", [False, True], ids=["ascii", "58b"])
def test_file_cut_anywhere_in_the_last_dataset_is_refused(tmp_path, binary):
    good = _good_uff(tmp_path, binary=binary)
    raw = good.read_bytes()
    size = len(raw) - _last_dataset(raw)
    header = _header_bytes(raw)
    # cut inside the start marker, the type line, the id lines, the records, the data and
    # the end marker (a cut before byte 5 leaves blanks only: no sign of damage is left)
    for offset in (5, 6, 9, 40, 300, header - 1, header, header + 1, header + 100,
                   size // 2, size - 7, size - 3, size - 2):
        message = _error(_cut(good, offset))
        assert "the file looks truncated" in message, (offset, message)
        assert "2 complete FRF datasets (58, func_type 4)" in message, (offset, message)
        assert "The whole file is refused" in message, (offset, message)


def test_file_cut_in_a_header_says_its_size_is_unknown(tmp_path):
    good = _good_uff(tmp_path)
    raw = good.read_bytes()
    start = _last_dataset(raw)
    four_lines = len(b"".join(raw[start:].splitlines(True)[:4]))
    with pytest.raises(UFFError, match=r"the 4th dataset of the file \(dataset 58\) ends "
                                       r"inside its header \(4 of 13 header lines\), so its "
                                       r"size cannot be known"):
        read_frfs(_cut(good, four_lines + 10))
    with pytest.raises(UFFError, match=r"the 4th dataset of the file is cut before its type "
                                       r"line is complete"):
        read_frfs(_cut(good, 9))


def test_file_cut_in_its_only_frf_is_not_called_frf_free(tmp_path):
    good = _good_uff(tmp_path, n_frf=1)
    raw = good.read_bytes()
    path = _cut(good, _header_bytes(raw) + 81 * 3)
    with pytest.raises(UFFError, match=r"the 2nd dataset of the file \(FRF 1, response G, "
                                       r"reference G\) is incomplete: its header announces 64 "
                                       r"frequency lines, only 6 are there.*Read intact before "
                                       r"it: no complete FRF dataset and 1 other dataset\."):
        read_frfs(path)


@pytest.mark.parametrize("binary", [False, True], ids=["ascii", "58b"])
def test_file_cut_in_the_end_marker_is_refused(tmp_path, binary):
    good = _good_uff(tmp_path, binary=binary)
    raw = good.read_bytes()
    path = _cut(good, len(raw) - _last_dataset(raw) - 3)
    with pytest.raises(UFFError, match=r"\(FRF 3, response G, reference P02\) is incomplete: "
                                       r"all its 64 frequency lines are there and its end "
                                       r"marker '    -1' is missing"):
        read_frfs(path)


def test_stray_bytes_after_the_last_dataset_are_refused(tmp_path):
    good = _good_uff(tmp_path)
    with pytest.raises(UFFError, match=r"the file looks truncated: it ends with 1 stray byte "
                                       r"after its last complete dataset \(b'-'\), such as a "
                                       r"cut start marker\. Read intact before it: 2 complete "
                                       r"FRF datasets"):
        read_frfs(_cut(good, 5))
    blank = good.with_name("blank.uff")  # blank lines after the last dataset are harmless
    blank.write_bytes(good.read_bytes() + b"\n  \n")
    assert read_frfs(blank)[0].frf.shape == (3, N_LINES - 1)


def test_header_count_that_disagrees_with_the_data_is_an_error(tmp_path):
    good = _good_uff(tmp_path)
    path = _edit(good, 2, 7, slice(10, 20), "65")  # num_pts of FRF 2
    with pytest.raises(UFFError, match=r"the 3rd dataset of the file \(FRF 2, response G, "
                                       r"reference P01\) holds 64 frequency lines but its "
                                       r"header announces 65 \(num_pts\); a dataset 58 must "
                                       r"hold exactly the lines its header announces"):
        read_frfs(path)
    lines = good.read_text().splitlines(True)
    first_data = next(i for i, line in enumerate(lines) if line.startswith("    58")) + 12
    lost = good.with_name("lost.uff")  # a data line lost in the middle of FRF 1
    lost.write_text("".join(lines[:first_data + 5] + lines[first_data + 6:]))
    with pytest.raises(UFFError, match=r"the 2nd dataset of the file \(FRF 1, response G, "
                                       r"reference G\) holds 62 frequency lines but its "
                                       r"header announces 64"):
        read_frfs(lost)


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_non_finite_frf_value_is_an_error(tmp_path, value):
    # data line 3 of FRF 3 starts with the real part of the 5th line of frequency (8 Hz)
    path = _edit(_good_uff(tmp_path), 3, 12 + 2, slice(0, 20), value)
    with pytest.raises(UFFError, match=r"the 4th dataset of the file \(FRF 3, response G, "
                                       r"reference P02\): 1 FRF value is not finite, the "
                                       r"first .*(nan|inf).* at 8 Hz \(line 5\); an FRF must "
                                       r"hold finite numbers"):
        read_frfs(path)


def test_non_finite_value_at_0_hz_is_dropped_with_its_line(tmp_path):
    path = _edit(_good_uff(tmp_path), 1, 12, slice(0, 20), "nan")
    frfs, _ = read_frfs(path)
    assert frfs.freq_hz[0] == 2.0 and np.all(np.isfinite(frfs.frf)), frfs.freq_hz[:2]


def test_frequency_axis_that_does_not_increase_is_an_error(tmp_path):
    good = _good_uff(tmp_path)
    path = _edit(good, 2, 7, slice(43, 56), "0.00000e+00")  # abscissa_inc of FRF 2
    with pytest.raises(UFFError, match=r"the 3rd dataset of the file \(FRF 2, response G, "
                                       r"reference P01\): the frequency axis does not "
                                       r"increase: line 2 is 0 Hz after 0 Hz on line 1 \(the "
                                       r"header's frequency increment abscissa_inc is 0 Hz\); "
                                       r"frequencies must increase strictly"):
        read_frfs(path)
    uneven = _good_uff(tmp_path, uneven=True, name="uneven.uff")
    # uneven axis: one line per frequency, x in columns 0-13; line 11 (20 Hz) -> 17 Hz
    path = _edit(uneven, 1, 12 + 10, slice(0, 13), "1.70000e+01")
    with pytest.raises(UFFError, match=r"the 2nd dataset of the file \(FRF 1, response G, "
                                       r"reference G\): the frequency axis does not increase: "
                                       r"line 11 is 17 Hz after 18.5 Hz on line 10; "
                                       r"frequencies must increase strictly"):
        read_frfs(path)


def test_negative_first_frequency_is_an_error(tmp_path):
    path = _edit(_good_uff(tmp_path), 1, 7, slice(30, 43), "-2.00000e+00")  # abscissa_min
    with pytest.raises(UFFError, match=r"the 2nd dataset of the file \(FRF 1, response G, "
                                       r"reference G\): the first frequency is -2 Hz; an FRF's "
                                       r"frequency axis cannot start below 0 Hz"):
        read_frfs(path)


def test_non_finite_frequency_is_an_error(tmp_path):
    uneven = _good_uff(tmp_path, uneven=True)
    path = _edit(uneven, 3, 12 + 6, slice(0, 13), "nan")
    with pytest.raises(UFFError, match=r"the 4th dataset of the file \(FRF 3, response G, "
                                       r"reference P02\): frequency line 7 is nan Hz \(1 "
                                       r"non-finite in all\); frequencies must be finite"):
        read_frfs(path)


def test_uneven_frequency_axis_is_read(tmp_path):
    # valid UFF (abscissa_spacing 0), written by write_frfs; the fit takes any increasing lines
    frfs, _ = read_frfs(_good_uff(tmp_path, uneven=True))
    assert frfs.freq_hz.size == N_LINES - 1 and frfs.freq_hz[:3].tolist() == [2.5, 4.0, 6.5]


def test_malformed_number_names_the_dataset(tmp_path):
    path = _edit(_good_uff(tmp_path), 2, 12 + 4, slice(0, 20), "1.2.3e+00")
    with pytest.raises(UFFError, match=r"not a readable UFF file: the 3rd dataset \(type 58\) "
                                       r"cannot be parsed, a number or a record is malformed"):
        read_frfs(path)
