"""``wristshock racket check R.toml [--model MODEL.json]``: what follows from a racket's
properties (I_GR by the parallel-axis rule, centre of percussion, first-mode node), the
impossible refused and the inconsistent warned, the same wherever ``--racket-file`` is read."""

from __future__ import annotations

import re

import numpy as np
import pytest

from ident import ModalModel
from predict import Racket, beam_model, first_mode_node_mm
from wristshock import cli


def _impossible(own_racket_toml: str) -> str:
    """The issue's file: the centre of mass at 600 mm, beyond the 500 mm face centre."""
    return own_racket_toml.replace("cg_from_butt_mm = 320.0", "cg_from_butt_mm = 600.0")


def _number(pattern: str, text: str) -> float:
    match = re.search(pattern, text)
    assert match, (pattern, text)
    return float(match.group(1))


def test_racket_check_prints_what_follows(own_racket_toml, tmp_path, capsys):
    path = tmp_path / "r.toml"
    path.write_text(own_racket_toml)
    racket = Racket.from_toml(path)
    model_path = beam_model(racket, f_hz=[150.0, 380.0], zeta=[0.01, 0.01],
                            kinds=["bending", "torsion"]).save(tmp_path / "model.json")
    assert cli.main(["racket", "check", str(path), "--model", str(model_path)]) == 0
    captured = capsys.readouterr()
    out = captured.out
    assert captured.err == "", captured.err
    # I_GY + M d^2 = 15 + 0.300 kg x (0.250 m)^2 = 33.75 g m^2 against 33.8 stated
    np.testing.assert_allclose(_number(r"I_GY \+ M d\^2 = .* = ([\d.]+) g m\^2", out),
                               15.0 + 300.0 * 0.250**2, atol=0.005)
    assert "stated 33.8 g m^2 (+0.1 %, consistent within 2 %)" in out, out
    # x_G + I_GY / (M (x_G - x_grip)) = 0.32 + 0.015 / (0.3 x 0.25) = 520 mm
    np.testing.assert_allclose(
        _number(r"centre of percussion for the grip axis \(arm 1 kg at 70 mm\): ([\d.]+) mm", out),
        (0.320 + 0.015 / (0.300 * 0.250)) * 1e3, atol=0.05)
    model = ModalModel.load(model_path)
    node_mm = _number(r"first-mode node on the face \(150\.0 Hz\): ([\d.]+) mm", out)
    np.testing.assert_allclose(node_mm, first_mode_node_mm(racket, model), atol=0.05)
    assert out.rstrip().endswith(f"{path}: possible; consistent"), out


@pytest.mark.filterwarnings("default::predict.catalog.RacketWarning")
def test_racket_check_warns_of_is10s_i_gr(tmp_path, capsys):
    racket = Racket.from_catalog("IS-10")
    text = 'racket_id = "IS-10-COPY"\n' + "".join(
        f"{k} = {v!r}\n" for k, v in racket.recording_properties().items())
    path = tmp_path / "is10.toml"
    path.write_text(text)
    assert cli.main(["racket", "check", str(path)]) == 0
    captured = capsys.readouterr()
    assert "stated 36.7 g m^2 (+5.9 %, inconsistent: beyond 2 %)" in captured.out, captured.out
    warning = captured.err.strip().splitlines()
    assert len(warning) == 1 and warning[0].startswith(
        f"wristshock racket check: warning: {path}: racket 'IS-10-COPY' is inconsistent: "
        "parallel-axis rule"), warning
    assert "expected 34.66 g m^2, found 36.7 g m^2 (+5.9 %)" in warning[0]
    assert "first-mode node" not in captured.out  # no --model


@pytest.mark.filterwarnings("default::predict.catalog.RacketWarning")
def test_a_face_centre_and_a_reduced_mass_that_disagree_are_said(own_racket_toml, tmp_path, capsys):
    """Issue 24: both given, they disagree: by how much, against which tolerance, which one is
    used. 1/M_r = 1/0.300 + 0.180^2 / 0.015 -> M_r = 182.0 g at the 500 mm face centre."""
    expected_g = 1e3 / (1 / 0.300 + 0.180**2 / 0.015)
    path = tmp_path / "both.toml"
    path.write_text(own_racket_toml + "reduced_mass_centre_g = 210.0\n")
    assert cli.main(["racket", "check", str(path)]) == 0
    captured = capsys.readouterr()
    assert (f"face centre 500.0 mm from the butt (as given; the stated reduced mass there, 210 "
            f"g, against {expected_g:.1f} g from it (+{210 - expected_g:.1f} g, inconsistent: "
            f"beyond 5 g); the face centre is used)") in captured.out, captured.out
    last = captured.out.strip().splitlines()[-1]
    assert last == (f"{path}: possible; 1 inconsistency (warned): face_centre_from_butt_mm = "
                    "500 and reduced_mass_centre_g = 210 disagree"), last
    assert "consistent\n" not in captured.out
    (warning,) = captured.err.strip().splitlines()
    assert warning.startswith(f"wristshock racket check: warning: {path}: racket 'MY-FRAME' is "
                              "inconsistent: face_centre_from_butt_mm = 500 and "
                              "reduced_mass_centre_g = 210 disagree"), warning
    assert (f"the stated reduced mass is {210 - expected_g:.1f} g above it, beyond the 5 g "
            "tolerance; the predictor uses face_centre_from_butt_mm") in warning, warning


def test_a_reduced_mass_within_5_g_of_the_face_centre_s_is_consistent(
        own_racket_toml, tmp_path, capsys):
    path = tmp_path / "close.toml"
    path.write_text(own_racket_toml + "reduced_mass_centre_g = 185.0\n")   # 182.0 g from the centre
    assert cli.main(["racket", "check", str(path)]) == 0
    captured = capsys.readouterr()
    assert "(+3.0 g, consistent within 5 g); the face centre is used" in captured.out
    assert captured.out.strip().endswith("possible; consistent") and captured.err == ""


def test_racket_check_refuses_the_impossible_in_one_line(own_racket_toml, tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(_impossible(own_racket_toml))
    assert cli.main(["racket", "check", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(
        f"wristshock racket check: error: {path}: racket 'MY-FRAME' is physically impossible: "
        "cg_from_butt_mm = 600.0 is not below face_centre_from_butt_mm = 500.0"), err
    assert "is 694 mm from the butt, beyond the tip: length_mm = 685.0" in err[0]


def test_every_racket_file_option_applies_the_same_checks(own_racket_toml, tmp_path, capsys):
    """``predict --racket-file`` refuses the impossible racket as ``racket check`` does."""
    path = tmp_path / "bad.toml"
    path.write_text(_impossible(own_racket_toml))
    model_path = beam_model(Racket.from_catalog("IS-10")).save(tmp_path / "model.json")
    out = tmp_path / "wave.csv"
    assert cli.main(["predict", "--racket-file", str(path), "--model", str(model_path),
                     "--speed", "25", "--x-mm", "500", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{path}: racket 'MY-FRAME' is physically impossible" in err and not out.exists()


def test_racket_check_refuses_a_model_of_another_racket(own_racket_toml, tmp_path, capsys):
    path = tmp_path / "r.toml"
    path.write_text(own_racket_toml)
    model_path = beam_model(Racket.from_catalog("TSL")).save(tmp_path / "tsl.json")
    assert cli.main(["racket", "check", str(path), "--model", str(model_path)]) == 2
    assert "the modal model is of racket 'TSL', " in capsys.readouterr().err
