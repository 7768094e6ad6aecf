"""`wristshock predict` and `wristshock sweep`: the files docs/guide/files.md fixes, and the
errors."""

from __future__ import annotations

import pandas as pd
import pytest

from predict import Racket, beam_model
from wristshock import cli

WAVE_COLUMNS = ["t_s", "force_n", "grip_m_s2", "wrist_m_s2"]
SWEEP_COLUMNS = ["x_mm", "y_mm", "speed_m_s", "reduced_mass_kg", "contact_time_s", "cor",
                 "rebound_power", "grip_pp_m_s2", "wrist_pp_m_s2", "wrist_wh_rms_m_s2"]


@pytest.fixture
def model_path(tmp_path):
    return beam_model(Racket.from_catalog("IS-10")).save(tmp_path / "model.json")


def test_predict_writes_wave_csv(tmp_path, model_path, capsys):
    out = tmp_path / "wave.csv"
    status = cli.main(["predict", "--racket", "IS-10", "--model", str(model_path), "--speed", "30",
                       "--x-mm", "509", "-o", str(out), "--method", "convolution",
                       "--hand-multiplier", "2.0", "--wrist-multiplier", "3.5",
                       "--arm-mass-kg", "0.8"])
    assert status == 0
    wave = pd.read_csv(out)
    assert list(wave.columns) == WAVE_COLUMNS and len(wave) == 2048
    assert wave["t_s"].iloc[0] == 0.0 and wave["force_n"].max() > 1000.0
    assert "contact 2." in capsys.readouterr().out


@pytest.mark.filterwarnings("ignore:vibration energy reached:RuntimeWarning")
def test_sweep_writes_sweep_csv_and_plots(tmp_path, model_path, capsys):
    out = tmp_path / "sweep.csv"
    status = cli.main(["sweep", "--racket", "IS-10", "--model", str(model_path), "--speed", "30",
                       "--nx", "15", "--ny", "7", "-o", str(out), "--plots", str(tmp_path / "p")])
    assert status == 0
    sweep = pd.read_csv(out)
    assert list(sweep.columns) == [*SWEEP_COLUMNS, "energy_capped"] and len(sweep) > 40
    for name in ("figure4.png", "figure5.png", "face_map.png"):
        assert (tmp_path / "p" / name).stat().st_size > 1000, name
    text = capsys.readouterr().out
    assert "centre of percussion" in text and "first-mode node" in text


# IS-10's row breaks the parallel-axis rule: a --racket-file of it is warned (RacketWarning)
@pytest.mark.filterwarnings("default::predict.catalog.RacketWarning")
def test_racket_file(tmp_path, model_path):
    racket = Racket.from_catalog("IS-10")
    fields = racket.to_properties()
    text = "\n".join(f"{k} = {v!r}" if not isinstance(v, str) else f'{k} = "{v}"'
                     for k, v in fields.items() if k not in ("name", "source"))
    (tmp_path / "r.toml").write_text(text)
    out = tmp_path / "wave.csv"
    assert cli.main(["predict", "--racket-file", str(tmp_path / "r.toml"), "--model",
                     str(model_path), "--speed", "25", "--x-mm", "500", "-o", str(out)]) == 0
    (tmp_path / "bad.toml").write_text(text.replace("mass_g", "mass_kg"))
    assert cli.main(["predict", "--racket-file", str(tmp_path / "bad.toml"), "--model",
                     str(model_path), "--speed", "25", "--x-mm", "500", "-o", str(out)]) == 2


@pytest.mark.parametrize("args, message", [
    (["--speed", "30", "--x-mm", "200"], "(x_mm=200, y_mm=0) is outside the face of IS-10"),
    (["--speed", "0", "--x-mm", "500"], "--speed must be a finite number > 0 and <= 80 m/s "
     "(the ball model's range), got 0"),
    (["--speed", "30", "--x-mm", "500", "--racket", "NOPE"], "racket 'NOPE' is not in the catalogue"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, model_path, capsys, args, message):
    base = ["predict", "--model", str(model_path), "-o", str(tmp_path / "w.csv")]
    if "--racket" not in args:
        base += ["--racket", "IS-10"]
    assert cli.main(base + args) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1, err
    assert not (tmp_path / "w.csv").exists()


@pytest.mark.parametrize("command", ["predict", "sweep"])
def test_help(command, capsys):
    with pytest.raises(SystemExit) as exit_info:
        cli.main([command, "--help"])
    assert exit_info.value.code == 0
    assert "--hand-multiplier" in capsys.readouterr().out
