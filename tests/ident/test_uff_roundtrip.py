"""UFF interchange that round-trips: ``ident --uff`` writes files that ``ident`` and pyuff read.

The FRFs written by ``wristshock ident --uff`` go back into ``wristshock ident`` and give the
modes of the recording they came from; pyuff, the reference reader, reads the exported
datasets 55 and 58 with their numbers.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
import pyuff

from ident import ModalModel
from ident.uff import UFFError, read_frfs, write_frfs
from wristshock.cli import main


@pytest.fixture(scope="module")
def exported(hammer_recording, tmp_path_factory):
    """``wristshock ident REC -o model.json --uff out/test`` on the small hammer test."""
    out = tmp_path_factory.mktemp("uff")
    status = main(["ident", str(hammer_recording[0]), "-o", str(out / "model.json"),
                   "--uff", str(out / "test"), "--no-progress", "--max-order", "24"])
    assert status == 0
    return out


def test_id_lines_hold_plain_numbers(exported):
    text = (exported / "test_frfs.uff").read_text()
    assert "np.float64" not in text and "np." not in text, re.findall(r".*np\..*", text)[:2]
    decays = re.findall(r"exp_window_decay_1_s=(\S+)", text)
    assert decays and all(float(d) >= 0 for d in decays), decays[:3]


def test_ident_of_the_exported_frfs_gives_the_same_modes(exported):
    status = main(["ident", str(exported / "test_frfs.uff"), "-o", str(exported / "back.json"),
                   "--no-progress", "--max-order", "24"])
    assert status == 0
    first = ModalModel.load(exported / "model.json")
    back = ModalModel.load(exported / "back.json")
    assert back.n_modes == first.n_modes, (first.f_hz, back.f_hz)
    np.testing.assert_allclose(back.f_hz, first.f_hz, rtol=1e-4)
    np.testing.assert_allclose(back.zeta, first.zeta, rtol=1e-2)
    assert back.provenance["band_hz"] == pytest.approx(first.provenance["band_hz"]), \
        (back.provenance["band_hz"], first.provenance["band_hz"])
    keys = ["response", "point", "mode"]
    a = first.modal_constants.sort_values(keys).reset_index(drop=True)
    b = back.modal_constants.sort_values(keys).reset_index(drop=True)
    assert a[keys].equals(b[keys]), (a[keys], b[keys])
    scale = np.abs(a["A_per_kg"]).max()
    np.testing.assert_allclose(b["A_per_kg"], a["A_per_kg"], rtol=2e-2, atol=2e-3 * scale)


def test_pyuff_reads_the_exported_58_and_55(exported):
    model = ModalModel.load(exported / "model.json")
    sets58 = pyuff.UFF(str(exported / "test_frfs.uff")).read_sets()
    frfs = [s for s in sets58 if s["type"] == 58]
    back, _ = read_frfs(exported / "test_frfs.uff")
    assert len(frfs) == back.n_frf, (len(frfs), back.n_frf)
    for s, values in zip(frfs, back.frf):
        np.testing.assert_allclose(np.asarray(s["data"])[-values.size:], values, rtol=1e-12)
    assert all(s["func_type"] == 4 and s["ordinate_spec_data_type"] == 12 for s in frfs)
    sets55 = pyuff.UFF(str(exported / "test_modes.uff")).read_sets()
    shapes = [s for s in sets55 if s["type"] == 55]
    assert len(shapes) == model.n_modes
    np.testing.assert_allclose([s["freq"] for s in shapes], model.f_hz, rtol=1e-5)
    np.testing.assert_allclose([s["modal_damp_vis"] for s in shapes], model.zeta, rtol=1e-5)
    nodes = [s for s in sets55 if s["type"] == 15]
    assert len(nodes) == 1 and len(nodes[0]["node_nums"]) == len(model.points)


def test_old_numpy_repr_in_an_id_line_is_still_read(exported, tmp_path):
    """Files written before the fix carry 'np.float64(5.9)': they are read, not refused."""
    text = (exported / "test_frfs.uff").read_text()
    old = re.sub(r"exp_window_decay_1_s=(\S+)", r"exp_window_decay_1_s=np.float64(\1)", text)
    path = tmp_path / "old.uff"
    path.write_text(old)
    frfs_old, _ = read_frfs(path)
    frfs_new, _ = read_frfs(exported / "test_frfs.uff")
    assert frfs_old.decay_rate_1_s == frfs_new.decay_rate_1_s


def test_malformed_number_in_an_id_line_names_file_and_key(exported, tmp_path):
    text = (exported / "test_frfs.uff").read_text()
    path = tmp_path / "bad.uff"
    path.write_text(re.sub(r"averages=\d+", "averages=many", text, count=1))
    with pytest.raises(UFFError, match=r"bad\.uff: the 2nd dataset .*averages=many is not a number"):
        read_frfs(path)


def test_band_recorded_in_the_file_is_the_default_band(exported):
    frfs, _ = read_frfs(exported / "test_frfs.uff")
    model = ModalModel.load(exported / "model.json")
    assert frfs.meta.get("band_hz") == pytest.approx(model.provenance["band_hz"]), frfs.meta
    plain = write_frfs(exported / "plain.uff", frfs)  # written without a band: all lines
    again, _ = read_frfs(plain)
    assert again.meta.get("band_hz") is None, again.meta
