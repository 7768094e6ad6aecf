"""The player's commands end to end: ``player fit``, ``--player`` on ``predict``, ``sweep`` and
``validate``, ``validate --leave-racket-out``, and what they refuse.

One player is fitted once for the module (``player fit`` on the sample sessions of TSL and
EOS120A), each racket known by a beam model of its Tables 2 and 3 modes (``predict.beam_model``,
with the grip accelerometer off the axis so that the torsion modes have a driving point): the
figures depend on the sample recordings, which are regenerated from time to time, so the
tests assert that they are finite and that the files have the keys of docs/guide/files.md, not
values.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from predict import Racket, beam_model
from predict.player import FORMAT, Player, PlayerError
from wristshock import cli

SAMPLES = Path(__file__).resolve().parents[2] / "recordings" / "samples"
RACKETS = ("IS-10", "TSL", "EOS120A")
TRAIN = ("TSL", "EOS120A")


def _strokes(racket: str) -> str:
    return str(SAMPLES / f"{racket}_strokes.mcap")


def _finite(value) -> bool:
    return value is not None and math.isfinite(float(value))


def _main(argv) -> int:
    """``wristshock ARGV`` in this process, its warnings printed as the command line prints
    them (one line each on stderr), not raised by the suite's filter."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("always")
        return cli.main(argv)


def _one_error(capsys, command: str) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    errors = [line for line in err if line.startswith(f"wristshock {command}: error: ")]
    assert len(errors) == 1, err
    return errors[0]


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    """Beam models of the three rackets (MODEL.json) and a face-only one without handle
    points."""
    d = tmp_path_factory.mktemp("player_cli")
    for racket in RACKETS:
        beam_model(Racket.from_catalog(racket), grip_y_mm=8.0).save(d / f"{racket}.json")
    model = beam_model(Racket.from_catalog("TSL"), grip_y_mm=8.0)
    face = {p: v for p, v in model.points.items() if p == "G" or v["x_mm"] > 200.0}
    constants = model.modal_constants[model.modal_constants["point"].isin(face)]
    from dataclasses import replace

    replace(model, points=face, modal_constants=constants).save(d / "face_only.json")
    return d


@pytest.fixture(scope="module")
def fitted(folder):
    """``wristshock player fit`` on TSL and EOS120A: the file, its JSON and the summary."""
    import subprocess
    import sys

    out = folder / "player.json"
    done = subprocess.run([sys.executable, "-m", "wristshock", "player", "fit",
                           *(_strokes(r) for r in TRAIN), "--model",
                           *(str(folder / f"{r}.json") for r in TRAIN), "-o", str(out),
                           "--name", "test player"], capture_output=True, text=True,
                          timeout=1200)
    assert done.returncode == 0, done.stderr[-3000:]
    return out, json.loads(out.read_text(encoding="utf-8")), done.stdout, done.stderr


def _player_file(folder: Path, fitted, name: str, change) -> Path:
    data = json.loads(json.dumps(fitted[1]))
    change(data)
    path = folder / name
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


# ------------------------------------------------------------------ player fit, PLAYER.json
@pytest.mark.slow
def test_player_fit_writes_player_json(fitted):
    path, data, stdout, stderr = fitted
    assert data["format"] == FORMAT and data["name"] == "test player", data.get("format")
    parameters = data["model"]["parameters"]
    for name, entry in parameters.items():
        assert _finite(entry["value"]) and entry["value"] > 0, (name, entry)
        lo, hi = entry["ci95"]
        assert lo <= entry["value"] <= hi, (name, entry)
    fitted_on = data["fitted_on"]
    assert [s["racket"] for s in fitted_on["sessions"]] == list(TRAIN), fitted_on["sessions"]
    assert set(fitted_on["ranges"]) >= {"speed_m_s", "x_from_face_centre_mm", "racket_mass_kg",
                                        "racket_I_GY_kg_m2", "racket_length_mm"}
    assert set(fitted_on["timing"]) == {"onset_offset_s", "onset_sd_s"}
    # the in-sample figures travel with the player: what a later scoring is compared with
    for racket in TRAIN:
        figures = fitted_on["nrmse_in_sample"][racket]
        assert set(figures) == {"grip", "wrist", "elbow"}, figures
        assert all(_finite(v) for v in figures.values()), figures
    sessions = data["provenance"]["sessions"]
    assert all(len(s["strokes"]["sha256"]) == 64 and len(s["model"]["sha256"]) == 64
               for s in sessions), sessions
    for words in ("hand-held multiplier", "(Kawazoe 2.5)", "wrist multiplier 3.0",
                  "in-sample median NRMSE", f"wrote {path}"):
        assert words in stdout, (words, stdout)
    assert "fitting the player" in stderr, stderr  # progress on stderr


@pytest.mark.slow
def test_player_json_round_trip(fitted):
    path, data, _, _ = fitted
    player = Player.load(path)
    assert player.to_dict() == data
    again = Player.from_dict(player.to_dict())
    assert again.parameters == player.parameters and again.ci95 == player.ci95
    np.testing.assert_allclose(again.covariance_log, player.covariance_log)
    assert again.fitted_on == player.fitted_on and again.has_elbow is True


# ------------------------------------------------------------------ --player on the others
@pytest.mark.slow
def test_validate_with_the_player_scores_another_racket(folder, fitted, capsys):
    out = folder / "validation_is10.json"
    status = _main(["validate", _strokes("IS-10"), "--model", str(folder / "IS-10.json"),
                       "--player", str(fitted[0]), "-o", str(out), "--no-progress"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    data = json.loads(out.read_text(encoding="utf-8"))
    assert data["format"] == "wristshock-validation/1" and data["folds"] == 0
    assert data["default_method"] == "player" and list(data["methods"]) == ["player"]
    for signal in ("grip", "wrist", "elbow"):
        figures = data["methods"]["player"][signal]
        for key in ("nrmse", "corr", "pp_ratio", "pp_spearman"):
            assert _finite(figures[key]), (signal, key, figures)
    first = data["hand_held"]["mode 1"]
    for key in ("f_hz", "zeta", "f_free_hz", "zeta_free", "multiplier"):
        assert _finite(first[key]), first
    assert first["f_ci95_hz"][0] <= first["f_hz"] <= first["f_ci95_hz"][1], first
    assert isinstance(data["warnings"], list) and data["player"]["fitted_on"] == list(TRAIN)
    assert data["provenance"]["player"]["sha256"], data["provenance"]
    assert "held by the player: IS-10 mode 1" in captured.out, captured.out
    # every warning is one line of its own on stderr, and is in the JSON
    lines = [l for l in captured.err.splitlines() if "warning:" in l]
    assert all(l.startswith("wristshock validate: warning: ") for l in lines), lines
    for text in data["warnings"]:
        assert any(text in line for line in lines), (text, lines)


@pytest.mark.slow
def test_strokes_unlike_the_players_are_flagged(folder, fitted, capsys):
    """A player whose own strokes it explained far better than these: warned, and written."""
    def sharpen(data):
        for figures in data["fitted_on"]["nrmse_in_sample"].values():
            for signal in figures:
                figures[signal] = 0.01
    path = _player_file(folder, fitted, "sharp_player.json", sharpen)
    out = folder / "validation_sharp.json"
    assert _main(["validate", _strokes("TSL"), "--model", str(folder / "TSL.json"),
                     "--player", str(path), "-o", str(out), "--no-progress"]) == 0
    err = capsys.readouterr().err
    assert "wristshock validate: warning: these strokes do not look like this player's" in err
    data = json.loads(out.read_text(encoding="utf-8"))
    assert any("do not look like this player's" in w for w in data["warnings"]), data["warnings"]


@pytest.mark.slow
def test_predict_and_sweep_with_the_player(folder, fitted, tmp_path, capsys):
    wave = tmp_path / "wave.csv"
    assert _main(["predict", "--racket", "IS-10", "--model", str(folder / "IS-10.json"),
                     "--speed", "30", "--x-mm", "500", "--player", str(fitted[0]),
                     "-o", str(wave)]) == 0
    assert "(player)" in capsys.readouterr().out
    frame = pd.read_csv(wave)
    assert list(frame.columns) == ["t_s", "force_n", "grip_m_s2", "wrist_m_s2", "elbow_m_s2"]
    assert np.all(np.isfinite(frame.to_numpy())) and np.ptp(frame["wrist_m_s2"]) > 0
    # a player without an elbow model writes no elbow
    no_elbow = _player_file(folder, fitted, "no_elbow.json",
                            lambda d: d["model"].update(has_elbow=False))
    assert _main(["predict", "--racket", "IS-10", "--model", str(folder / "IS-10.json"),
                     "--speed", "30", "--x-mm", "500", "--player", str(no_elbow),
                     "-o", str(wave)]) == 0
    assert list(pd.read_csv(wave).columns) == ["t_s", "force_n", "grip_m_s2", "wrist_m_s2"]
    # --method keeps choosing
    assert _main(["predict", "--racket", "IS-10", "--model", str(folder / "IS-10.json"),
                     "--speed", "30", "--x-mm", "500", "--player", str(fitted[0]),
                     "--method", "convolution", "-o", str(wave)]) == 0
    assert "(convolution)" in capsys.readouterr().out
    sweep = tmp_path / "sweep.csv"
    assert _main(["sweep", "--racket", "TSL", "--model", str(folder / "TSL.json"),
                     "--speed", "30", "--nx", "9", "--ny", "5", "--player", str(fitted[0]),
                     "-o", str(sweep)]) == 0
    assert "TSL at 30 m/s (player): feel x" in capsys.readouterr().out
    frame = pd.read_csv(sweep)
    assert {"wrist_pp_m_s2", "elbow_pp_m_s2", "cor"} <= set(frame.columns)
    assert np.all(np.isfinite(frame[["wrist_pp_m_s2", "elbow_pp_m_s2"]].to_numpy()))


@pytest.mark.slow
def test_validate_without_elbow_model_says_the_elbow_is_not_scored(folder, fitted, capsys):
    no_elbow = _player_file(folder, fitted, "no_elbow_v.json",
                            lambda d: d["model"].update(has_elbow=False))
    out = folder / "validation_no_elbow.json"
    assert _main(["validate", _strokes("TSL"), "--model", str(folder / "TSL.json"),
                     "--player", str(no_elbow), "-o", str(out), "--no-progress"]) == 0
    err = capsys.readouterr().err
    assert f"{no_elbow}: model.has_elbow is false" in err, err
    data = json.loads(out.read_text(encoding="utf-8"))
    assert set(data["methods"]["player"]) == {"grip", "wrist"}, data["methods"]["player"]


# ------------------------------------------------------------------ leave one racket out
@pytest.mark.slow
def test_validate_leave_racket_out_writes_version_2(folder, tmp_path, capsys):
    out = tmp_path / "lro.json"
    status = _main(["validate", "--leave-racket-out", *(_strokes(r) for r in TRAIN),
                       "--model", *(str(folder / f"{r}.json") for r in TRAIN), "-o", str(out),
                       "--no-progress"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    data = json.loads(out.read_text(encoding="utf-8"))
    assert data["format"] == "wristshock-validation/2"
    assert set(data["rackets"]) == set(TRAIN)
    for racket, entry in data["rackets"].items():
        assert set(entry) >= {"methods", "default_method", "floor", "hand_held"}, entry.keys()
        assert entry["default_method"] == "player"
        assert entry["trained_on"] == [r for r in TRAIN if r != racket]
        assert set(entry["methods"]) == {"player", "kawazoe", "convolution"}
        for signal, figures in entry["methods"]["player"].items():
            assert _finite(figures["nrmse"]) and _finite(figures["pp_ratio"]), (racket, signal)
        assert _finite(entry["hand_held"]["mode 1"]["f_hz"]), entry["hand_held"]
    ranking = data["ranking"]
    assert sorted(ranking["measured"]) == sorted(ranking["predicted"]) == sorted(TRAIN)
    assert set(data["players"]) == set(TRAIN)
    for words in ("leave one racket out", "held first mode", "ranking by mean wrist "
                  "peak-to-peak", "measured ", "predicted "):
        assert words in captured.out, (words, captured.out)
    lines = [l for l in captured.err.splitlines() if l.strip()]
    assert all(l.startswith("wristshock validate: warning: ") for l in lines), lines


# ------------------------------------------------------------------ what is refused
@pytest.fixture(scope="module")
def player_file(folder) -> Path:
    """A PLAYER.json of the default parameters (no fitting), for the refusals."""
    path = folder / "default_player.json"
    Player(name="default").save(path)
    return path


def _bad_player(folder: Path, name: str, change) -> Path:
    data = Player(name="bad").to_dict()
    change(data)
    path = folder / name
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


@pytest.mark.parametrize("command", ["predict", "validate", "report"])
def test_a_player_json_of_another_format_is_refused(folder, command, tmp_path, capsys):
    bad = _bad_player(folder, "v2_player.json", lambda d: d.update(format="wristshock-player/2"))
    argv = {
        "predict": ["predict", "--racket", "TSL", "--model", str(folder / "TSL.json"),
                    "--speed", "30", "--x-mm", "500", "-o", str(tmp_path / "w.csv")],
        "validate": ["validate", _strokes("TSL"), "--model", str(folder / "TSL.json"),
                     "-o", str(tmp_path / "v.json")],
        "report": ["report", "--hammer", str(SAMPLES / "TSL_hammer.mcap"),
                   "-o", str(tmp_path / "r.html")],
    }[command] + ["--player", str(bad)]
    assert cli.main(argv) == 2
    line = _one_error(capsys, command)
    assert f"{bad}: format must be 'wristshock-player/1', got 'wristshock-player/2'" in line


def test_a_player_json_without_a_parameter_names_the_field(folder, tmp_path, capsys):
    bad = _bad_player(folder, "no_hand.json",
                      lambda d: d["model"]["parameters"].pop("hand_kg"))
    assert cli.main(["predict", "--racket", "TSL", "--model", str(folder / "TSL.json"),
                     "--speed", "30", "--x-mm", "500", "--player", str(bad),
                     "-o", str(tmp_path / "w.csv")]) == 2
    line = _one_error(capsys, "predict")
    assert f"{bad}: model.parameters lacks ['hand_kg']" in line, line
    with pytest.raises(PlayerError, match="model.parameters.grip_k_n_m.value must be a number"):
        Player.from_dict(_bad_record(), where="x.json")


def _bad_record() -> dict:
    data = Player().to_dict()
    data["model"]["parameters"]["grip_k_n_m"]["value"] = "stiff"
    return data


def test_a_model_without_handle_points_is_refused(folder, player_file, tmp_path, capsys):
    face_only = folder / "face_only.json"
    assert cli.main(["predict", "--racket", "TSL", "--model", str(face_only), "--speed", "30",
                     "--x-mm", "500", "--player", str(player_file),
                     "-o", str(tmp_path / "w.csv")]) == 2
    line = _one_error(capsys, "predict")
    assert f"{face_only}: the coupling to a player needs the mode shapes at three or more " \
           "points on the handle's axis" in line, line
    assert cli.main(["player", "fit", _strokes("TSL"), "--model", str(face_only),
                     "-o", str(tmp_path / "p.json"), "--no-progress"]) == 2
    line = _one_error(capsys, "player fit")
    assert f"{face_only}: the coupling to a player needs" in line, line
    assert not (tmp_path / "p.json").exists()


def test_a_racket_file_without_the_couplings_fields_is_refused(folder, tmp_path, capsys):
    toml = tmp_path / "no_inertia.toml"
    toml.write_text('racket_id = "TSL"\nlength_mm = 685.0\nmass_g = 300.0\n'
                    'cg_from_butt_mm = 320.0\nI_GY_g_m2 = 15.0\nface_area_cm2 = 645.0\n'
                    'reduced_mass_centre_g = 220.0\n', encoding="utf-8")
    assert cli.main(["player", "fit", _strokes("TSL"), "--model", str(folder / "TSL.json"),
                     "--racket-file", str(toml), "-o", str(tmp_path / "p.json"),
                     "--no-progress"]) == 2
    line = _one_error(capsys, "player fit")
    assert f"{toml}" in line and "I_GX_g_m2" in line, line


@pytest.mark.parametrize("argv, message", [
    (["player", "fit", "S1", "S2", "--model", "M1"],
     "give one --model per strokes recording, in their order: got 2 STROKES.mcap and 1 --model"),
    (["player", "fit", "S1", "--model", "M1", "--racket-file", "a.toml", "b.toml"],
     "give one --racket-file per strokes recording"),
    (["validate", "--leave-racket-out", "S1", "S2", "--model", "M1"],
     "give one --model per strokes recording"),
    (["validate", "S1", "S2", "--model", "M1", "M2"], "validate scores one STROKES.mcap"),
    (["validate", "S1", "--model", "M1", "--fit", "F.json", "--player", "P.json"],
     "exclude each other"),
    (["validate", "--leave-racket-out", "S1", "S2", "--model", "M1", "M2", "--player", "P.json"],
     "--player P.json and --leave-racket-out exclude each other"),
])
def test_bad_counts_and_combinations_are_refused(argv, message, tmp_path, monkeypatch, capsys):
    """Refused before any file is read (none of these exists)."""
    monkeypatch.chdir(tmp_path)
    assert cli.main(argv + ["-o", "out.json"]) == 2
    line = _one_error(capsys, " ".join(argv[:2]) if argv[0] == "player" else argv[0])
    assert message in line, line


def test_the_player_method_needs_a_player(folder, tmp_path, capsys):
    assert cli.main(["predict", "--racket", "TSL", "--model", str(folder / "TSL.json"),
                     "--speed", "30", "--x-mm", "500", "--method", "player",
                     "-o", str(tmp_path / "w.csv")]) == 2
    assert "--method player needs --player PLAYER.json" in _one_error(capsys, "predict")


def test_leave_racket_out_needs_two_rackets(folder, tmp_path, capsys):
    model = str(folder / "TSL.json")
    assert cli.main(["validate", "--leave-racket-out", _strokes("TSL"), "--model", model,
                     "-o", str(tmp_path / "v.json"), "--no-progress"]) == 2
    assert "--leave-racket-out needs the strokes of two rackets or more, got 1 recording(s) " \
           "of ['TSL']" in _one_error(capsys, "validate")
    assert cli.main(["validate", "--leave-racket-out", _strokes("TSL"), _strokes("TSL"),
                     "--model", model, model, "-o", str(tmp_path / "v.json"),
                     "--no-progress"]) == 2
    assert "needs the strokes of two rackets or more" in _one_error(capsys, "validate")


def test_models_in_another_order_than_the_strokes_are_refused(folder, tmp_path, capsys):
    assert cli.main(["player", "fit", _strokes("TSL"), _strokes("EOS120A"), "--model",
                     str(folder / "EOS120A.json"), str(folder / "TSL.json"),
                     "-o", str(tmp_path / "p.json"), "--no-progress"]) == 2
    line = _one_error(capsys, "player fit")
    assert "the modal model is of racket 'EOS120A'" in line and "in the order of the strokes" \
        in line, line


def test_an_output_over_the_player_file_is_refused(player_file, folder, capsys):
    assert cli.main(["validate", _strokes("TSL"), "--model", str(folder / "TSL.json"),
                     "--player", str(player_file), "-o", str(player_file)]) == 2
    line = _one_error(capsys, "validate")
    assert f"-o {player_file} is the input --player {player_file}" in line, line


def test_the_players_help_works(capsys):
    for argv in (["player", "--help"], ["player", "fit", "--help"]):
        with pytest.raises(SystemExit) as info:
            cli.main(argv)
        assert info.value.code == 0
    assert "usage: wristshock player fit" in capsys.readouterr().out
