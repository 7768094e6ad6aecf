"""The ModalModel and its file form MODEL.json."""

import json

import numpy as np
import pandas as pd
import pytest

from ident import ModalModel, ModelError


def _model(a_gg=(4.0, 1.0)):
    points = {"G": {"x_mm": 70.0, "y_mm": 0.0, "label": "grip"},
              "P01": {"x_mm": 500.0, "y_mm": 0.0, "label": "centre"}}
    modes = pd.DataFrame({"f_hz": [150.0, 400.0], "zeta": [0.01, 0.02]})
    rows = [("G", "G", 0, a_gg[0]), ("G", "G", 1, a_gg[1]),
            ("G", "P01", 0, -6.0), ("G", "P01", 1, 0.5)]
    constants = pd.DataFrame(rows, columns=["response", "point", "mode", "A_per_kg"])
    return ModalModel("X", points, ["G"], modes, constants, provenance={"band_hz": [50, 1000]})


def test_round_trip_keeps_every_field(tmp_path):
    model = _model()
    path = model.save(tmp_path / "model.json")
    back = ModalModel.load(path)
    assert back.racket == "X" and back.responses == ["G"] and back.points == model.points
    np.testing.assert_allclose(back.f_hz, model.f_hz)
    np.testing.assert_allclose(back.zeta, model.zeta)
    pd.testing.assert_frame_equal(back.constants("G"), model.constants("G"))
    assert back.provenance == {"band_hz": [50, 1000]}
    assert json.loads(path.read_text())["format"] == "wristshock-modal/1"


def test_mode_shapes_are_scaled_by_the_driving_point():
    shapes = _model().mode_shapes("G")
    # phi_G = sqrt(A_GG), phi_j = A_Gj / sqrt(A_GG)
    np.testing.assert_allclose(shapes.loc["G"].to_numpy(), [2.0, 1.0])
    np.testing.assert_allclose(shapes.loc["P01"].to_numpy(), [-3.0, 0.5])


def test_missing_driving_point_is_an_error():
    model = _model()
    without = model.modal_constants[model.modal_constants["point"] != "G"]
    model = ModalModel("X", model.points, ["G"], model.modes, without)
    with pytest.raises(ModelError, match="no driving point for response 'G'"):
        model.driving_point("G")


def test_bad_damping_is_refused():
    model = _model()
    with pytest.raises(ModelError, match=r"0 <= zeta < 1, got \[0.01, 1.5\]"):
        ModalModel("X", model.points, ["G"], pd.DataFrame({"f_hz": [150.0, 400.0], "zeta": [0.01, 1.5]}),
                   model.modal_constants)


def test_wrong_format_names_the_file(tmp_path):
    path = tmp_path / "m.json"
    path.write_text(json.dumps({"format": "other/2"}))
    with pytest.raises(ModelError, match=r"m.json: format must be 'wristshock-modal/1', got 'other/2'"):
        ModalModel.load(path)


def test_a_file_that_is_not_json_names_the_file(tmp_path):
    path = tmp_path / "model.json"
    path.write_bytes(b"\x89MCAP0\r\n\x00\xff")
    with pytest.raises(ModelError, match=r"model.json: not a MODEL.json file, it is not JSON"):
        ModalModel.load(path)


def test_a_mode_without_numbers_names_the_file(tmp_path):
    data = _model().to_dict()
    data["modes"][1]["zeta"] = "abc"
    path = tmp_path / "m.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ModelError, match=r"m.json: modes need numbers in f_hz and zeta"):
        ModalModel.load(path)
