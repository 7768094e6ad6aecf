"""``wristshock fit-damping``: the command line of the fit (FIT.json, summary, errors)."""

import json
from pathlib import Path

import numpy as np
import pytest

from wristshock import cli


def test_fit_damping_writes_fit_json(tsl_session, tsl_model, tmp_path, capsys):
    model_path = tsl_model.save(tmp_path / "model.json")
    out = tmp_path / "out" / "fit.json"
    status = cli.main(["fit-damping", str(tsl_session.path), "--model", str(model_path),
                       "-o", str(out), "--n-boot", "50"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    assert "hand-held multiplier" in captured.out and f"wrote {out}" in captured.out
    data = json.loads(out.read_text())
    np.testing.assert_allclose([data["hand_held_multiplier"]["value"],
                                data["wrist_multiplier"]["value"], data["wrist_gain"]["value"]],
                               [2.8, 2.2, 0.7], rtol=0.01)
    assert data["method"] == "convolution" and data["wrist_gain"]["fitted"] is True
    assert data["provenance"]["strokes"]["sha256"] and data["provenance"]["racket"] == "TSL"
    assert data["strokes"]["n_used"] == 16


def test_fit_damping_bad_input_is_one_line(tmp_path, tsl_session, capsys):
    status = cli.main(["fit-damping", str(tsl_session.path), "--model",
                       str(tmp_path / "missing.json"), "-o", str(tmp_path / "fit.json")])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and err[-1].startswith("wristshock fit-damping: error:"), err
    assert not (tmp_path / "fit.json").exists()


def test_fit_damping_help(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["fit-damping", "--help"])
    assert exc.value.code == 0
    assert "--arm-mass-kg" in capsys.readouterr().out


def test_a_model_of_another_racket_is_refused(tmp_path, capsys):
    """Multipliers fitted through another racket's modes would mean nothing."""

    from wristshock.cli import main

    root = Path(__file__).resolve().parents[3] / "recordings" / "samples"
    model = tmp_path / "model.json"
    # the smallest valid model of racket IS-10: one mode, the driving point only
    model.write_text(json.dumps({
        "format": "wristshock-modal/1", "racket": "IS-10",
        "points": {"G": {"x_mm": 70.0, "y_mm": 0.0}}, "responses": ["G"],
        "modes": [{"f_hz": 205.0, "zeta": 0.014}], "modal_constants": {"G": {"G": [1.0]}}}))
    out = tmp_path / "fit.json"
    assert main(["fit-damping", str(root / "TSL_strokes.mcap"), "--model", str(model),
                 "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "the modal model is of racket 'IS-10', the strokes are fitted for racket 'TSL'" in err
    assert not out.exists()
