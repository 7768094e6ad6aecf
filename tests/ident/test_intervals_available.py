"""95 % intervals that do not overclaim: none from fewer than two usable hits a point (null in
MODEL.json, ``n/a`` in the ident table, a note saying why), and never one that excludes its
own estimate."""

import json
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ident import ModalModel, ModelError, identify
from ident.model import interval_text
from recordings.importers import ImportNoteWarning, import_file
from wristshock import cli

LVM = Path(__file__).parent.parent / "data" / "lvm" / "long_single_header_multi_ch.lvm"
CI_COLUMNS = ["f_ci95_lo_hz", "f_ci95_hi_hz", "zeta_ci95_lo", "zeta_ci95_hi"]
NO_CI = r"95 % intervals not available: 1 usable hit a point"


@pytest.fixture(scope="module")
def lvm_hammer(tmp_path_factory):
    """The real LabVIEW hammer test (one usable hit at the driving point G) as a recording."""
    out = tmp_path_factory.mktemp("lvm") / "hammer.mcap"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ImportNoteWarning)  # the importer's notes: not tested here
        import_file(LVM, out, kind="hammer_test", racket="LAB-1",
                    channels={"F": "hammer:force:N:roving", "m_1": "G:acceleration:m/s^2:G",
                              "m_2": "T:acceleration:m/s^2:T"},
                    scales={"F": -1.0}, points={"G": (70.0, 0.0), "T": (650.0, 0.0)},
                    full_scales={"F": 500.0, "m_1": 50.0, "m_2": 50.0}, hit_points=["G"])
    return out


def _identify_noting(path, **kwargs):
    """identify, expecting the note on the intervals; other warnings (the missing-mode check
    on this short, noisy test) are not the point here."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = identify(path, **kwargs)
    notes = [str(w.message) for w in caught if "95 % intervals" in str(w.message)]
    return model, notes


def test_one_hit_lvm_test_has_no_intervals_and_says_why(lvm_hammer, tmp_path):
    model, notes = _identify_noting(lvm_hammer)
    assert model.quality["hits"]["used"] == 1, model.quality["hits"]
    assert model.n_modes >= 3, model.modes
    values = model.modes[CI_COLUMNS].to_numpy(float)
    assert np.all(np.isnan(values)), model.modes[["f_hz", *CI_COLUMNS]]
    assert len(notes) == 1 and "needs at least 2" in notes[0], notes
    assert model.quality["intervals"]["available"] is False, model.quality["intervals"]
    assert "1 usable hit a point" in model.quality["intervals"]["note"]
    path = model.save(tmp_path / "model.json")
    modes = json.loads(path.read_text())["modes"]
    assert all(m[c] is None for m in modes for c in CI_COLUMNS), modes
    back = ModalModel.load(path)
    assert np.all(np.isnan(back.modes[CI_COLUMNS].to_numpy(float))), back.modes


def test_ident_command_prints_n_a_for_an_interval_it_does_not_have(lvm_hammer, tmp_path,
                                                                   capsys):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the CLI prints the warnings; the table is the test
        status = cli.main(["ident", str(lvm_hammer), "-o", str(tmp_path / "m.json"),
                           "--no-progress"])
    assert status == 0
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines() if line.split()[:1] in (["1"], ["2"])]
    assert len(rows) == 2 and all(r.count("n/a") == 2 for r in rows), out
    assert "95 % intervals not available" in out, out


def test_one_hit_a_point_gives_null_intervals(make_recording, tmp_path):
    path = tmp_path / "onehit.mcap"
    make_recording(path, hits_per_point=1, faults=False)
    model, notes = _identify_noting(path, max_order=30)
    assert model.n_modes == 4, model.modes
    assert np.all(np.isnan(model.modes[CI_COLUMNS].to_numpy(float))), model.modes
    assert len(notes) == 1, notes


def test_two_hits_a_point_give_intervals_that_hold_their_estimates(make_recording, tmp_path):
    path = tmp_path / "twohits.mcap"
    make_recording(path, hits_per_point=2, faults=False, noise_scale=10.0)
    model, notes = _identify_noting(path, max_order=30)
    assert notes == [] and model.quality["intervals"] == {"available": True}, notes
    for value, lo, hi in (("f_hz", "f_ci95_lo_hz", "f_ci95_hi_hz"),
                          ("zeta", "zeta_ci95_lo", "zeta_ci95_hi")):
        v, a, b = (model.modes[c].to_numpy(float) for c in (value, lo, hi))
        assert np.all((a < v) & (v < b)), model.modes[[value, lo, hi]]


def _modes(**extra):
    return pd.DataFrame({"f_hz": [150.0, 400.0], "zeta": [0.01, 0.02], **extra})


def _model_with(modes):
    points = {"G": {"x_mm": 70.0, "y_mm": 0.0, "label": "grip"}}
    constants = pd.DataFrame([("G", "G", 0, 1.0), ("G", "G", 1, 1.0)],
                             columns=["response", "point", "mode", "A_per_kg"])
    return ModalModel("X", points, ["G"], modes, constants)


def test_an_interval_that_excludes_its_estimate_is_refused(tmp_path):
    # the LabVIEW test's mode 4 before: 444.969-444.969 Hz around an estimate of 444.905 Hz
    model = _model_with(_modes(f_ci95_lo_hz=[149.0, 444.969], f_ci95_hi_hz=[151.0, 444.969]))
    rule = (r"mode 2: the 95 % interval of f_hz must hold its estimate, got 400 outside "
            r"444.969 to 444.969")
    with pytest.raises(ModelError, match=rule):
        model.save(tmp_path / "bad.json")
    assert not (tmp_path / "bad.json").exists()
    data = _model_with(_modes()).to_dict()
    data["modes"][1].update(f_ci95_lo_hz=444.969, f_ci95_hi_hz=444.969)
    data["modes"][0].update(f_ci95_lo_hz=149.0, f_ci95_hi_hz=151.0)
    with pytest.raises(ModelError, match=r"m.json: " + rule):
        ModalModel.from_dict(data, source="m.json")
    with pytest.raises(ModelError, match=r"mode 1: .* zeta must be known at both ends"):
        _model_with(_modes(zeta_ci95_lo=[np.nan, 0.01], zeta_ci95_hi=[0.02, 0.03])).to_dict()


def test_interval_text():
    assert interval_text(np.nan, np.nan) == "n/a"
    assert interval_text(None, None) == "n/a"
    assert interval_text(1.23456, 2.5, ".3f") == "1.235-2.500"
    assert interval_text(0.001, 0.002, ".4f", scale=100) == "0.1000-0.2000"
