"""`predict` and `sweep` do not overclaim: another racket's model, speeds outside the ball
model, a window shorter than the contact."""

from __future__ import annotations

import pytest

from predict import Racket, beam_model
from wristshock.cli import main


@pytest.fixture
def models(tmp_path):
    return {r: beam_model(Racket.from_catalog(r)).save(tmp_path / f"{r}.json")
            for r in ("IS-10", "TSL")}


def _err(capsys) -> str:
    return capsys.readouterr().err


def test_predict_refuses_another_rackets_model_like_fit_damping(models, tmp_path, capsys):
    out = tmp_path / "w.csv"
    assert main(["predict", "--racket", "TSL", "--model", str(models["IS-10"]), "--speed",
                 "30", "--x-mm", "530", "-o", str(out)]) == 2
    err = _err(capsys)
    assert (f"{models['IS-10']}: the modal model is of racket 'IS-10', the prediction is for "
            "racket 'TSL'; give the model of that racket, or --other-racket-model") in err, err
    assert not out.exists()


def test_sweep_refuses_another_rackets_model(models, tmp_path, capsys):
    assert main(["sweep", "--racket", "TSL", "--model", str(models["IS-10"]), "--speed", "30",
                 "--nx", "5", "--ny", "3", "-o", str(tmp_path / "s.csv"), "--no-progress"]) == 2
    assert "--other-racket-model" in _err(capsys)


@pytest.mark.filterwarnings("default::UserWarning")
def test_other_racket_model_is_an_explicit_override_said_once(models, tmp_path, capsys):
    out = tmp_path / "w.csv"
    assert main(["predict", "--racket", "TSL", "--model", str(models["IS-10"]), "--speed",
                 "30", "--x-mm", "530", "-o", str(out), "--other-racket-model"]) == 0
    err = _err(capsys)
    assert err.count("warning:") == 1, err
    assert "a modal model of racket 'IS-10' used for racket 'TSL' (--other-racket-model)" in err
    assert out.exists()


def test_a_window_shorter_than_the_contact_is_refused(models, tmp_path, capsys):
    out = tmp_path / "w.csv"
    assert main(["predict", "--racket", "IS-10", "--model", str(models["IS-10"]), "--speed",
                 "30", "--x-mm", "500", "--fs-hz", "1e12", "--n-samples", "2048",
                 "-o", str(out)]) == 2
    err = _err(capsys)
    assert "the waveform window (2048 samples at --fs-hz 1e+12: 2.05e-09 s) is shorter than " \
           "the contact" in err, err
    assert not out.exists()


@pytest.mark.filterwarnings("default::UserWarning")
def test_a_crawling_ball_is_warned_and_its_contact_refused(models, tmp_path, capsys):
    # 0.001 m/s: the stiffness law gives a contact of seconds, longer than the 80 ms window
    assert main(["predict", "--racket", "IS-10", "--model", str(models["IS-10"]), "--speed",
                 "0.001", "--x-mm", "500", "-o", str(tmp_path / "w.csv")]) == 2
    err = _err(capsys)
    assert "--speed 0.001 m/s is outside 10 to 50 m/s, where the ball model holds" in err, err
    assert "is shorter than the contact" in err, err


@pytest.mark.filterwarnings("default::UserWarning")
def test_a_speed_inside_the_range_is_not_warned(models, tmp_path, capsys):
    assert main(["predict", "--racket", "IS-10", "--model", str(models["IS-10"]), "--speed",
                 "30", "--x-mm", "500", "-o", str(tmp_path / "w.csv")]) == 0
    assert "outside" not in _err(capsys)
