"""The demo end to end on the sample recordings, and the `report` and `demo` subcommands.

The demo runs once per session (``conftest.demo_run``); these tests read what it wrote.
Ground truth for the physics checks: the sample recordings' ``*.truth.json`` files, which
only tests read.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ident import ModalModel
from wristshock import cli, pipeline

RACKETS = ("IS-10", "TSL", "EOS120A")
SWEEP_COLUMNS = ["x_mm", "y_mm", "speed_m_s", "reduced_mass_kg", "contact_time_s", "cor",
                 "rebound_power", "grip_pp_m_s2", "wrist_pp_m_s2", "wrist_wh_rms_m_s2"]


def _truth(racket: str, kind: str) -> dict:
    import recordings

    path = Path(recordings.__file__).parent / "samples" / f"{racket}_{kind}.truth.json"
    return json.loads(path.read_text(encoding="utf-8"))


@pytest.mark.slow
def test_demo_writes_every_output(demo_run):
    out = demo_run.report.parent
    assert demo_run.report == out / "report.html"
    for racket in RACKETS:
        names = sorted(p.name for p in (out / racket).iterdir())
        assert names == ["fit.json", "model.json", "sweep.csv", "validation.json"], (racket, names)
    # for all the rackets: the leave-one-racket-out and the player fitted on every racket
    names = sorted(p.name for p in out.iterdir() if p.is_file())
    assert names == ["player.json", "report.html", "validation_racket_out.json"], names
    assert demo_run.run_outputs == {"validation_racket_out": out / "validation_racket_out.json",
                                    "player": out / "player.json"}, demo_run.run_outputs
    leftovers = [p for p in out.rglob("*") if p.name.endswith(".partial")]
    assert leftovers == [], leftovers


def _finite(value) -> bool:
    return value is not None and np.isfinite(float(value))


@pytest.mark.slow
def test_demo_leaves_each_racket_out(demo_outputs):
    """VALIDATION.json version 2 of the demo: every racket scored by the player fitted on the
    others, beside the paper's method, the convolution and its own per-session handarm."""
    data = json.loads((demo_outputs / "validation_racket_out.json").read_text(encoding="utf-8"))
    assert data["format"] == "wristshock-validation/2", data.get("format")
    assert list(data["rackets"]) == list(RACKETS), list(data["rackets"])
    for racket, entry in data["rackets"].items():
        assert entry["default_method"] == "player"
        assert sorted(entry["trained_on"]) == sorted(r for r in RACKETS if r != racket)
        assert set(entry["methods"]) == {"player", "kawazoe", "convolution",
                                         "handarm_per_session"}, entry["methods"].keys()
        for signal in ("grip", "wrist", "elbow"):
            figures = entry["methods"]["player"][signal]
            assert _finite(figures["nrmse"]) and _finite(figures["pp_ratio"]), (racket, signal)
        assert set(entry["floor"]) >= {"grip", "wrist"}, entry["floor"]
        first = entry["hand_held"]["mode 1"]
        assert _finite(first["f_hz"]) and _finite(first["zeta"]), first
        assert isinstance(entry["warnings"], list), entry
    ranking = data["ranking"]
    assert sorted(ranking["measured"]) == sorted(ranking["predicted"]) == sorted(RACKETS)
    assert data["provenance"]["sessions"], data["provenance"]


@pytest.mark.slow
@pytest.mark.parametrize("racket", RACKETS)
def test_demo_held_out_first_mode_meets_the_labs_truth(demo_outputs, racket):
    """The held-out racket's predicted hand-held first mode against the virtual lab's coupled
    system (issue 20: within 2 % in frequency and 20 % in damping), where the truth file
    records it."""
    truth = _truth(racket, "strokes").get("hand_held_modes")
    if not truth:
        pytest.skip("the sample strokes' truth has no hand_held_modes (samples made before "
                    "the lab's players)")
    data = json.loads((demo_outputs / "validation_racket_out.json").read_text(encoding="utf-8"))
    first = data["rackets"][racket]["hand_held"]["mode 1"]
    true_first = min(truth.values(), key=lambda m: m["f_hz"])
    np.testing.assert_allclose(first["f_hz"], true_first["f_hz"], rtol=0.02,
                               err_msg=f"{racket}: held first mode {first}, truth {true_first}")
    np.testing.assert_allclose(first["zeta"], true_first["zeta"], rtol=0.20,
                               err_msg=f"{racket}: held first mode {first}, truth {true_first}")


@pytest.mark.slow
def test_demo_player_json_is_the_player_of_every_racket(demo_outputs):
    from predict.player import Player

    player = Player.load(demo_outputs / "player.json")
    rackets = [s["racket"] for s in player.fitted_on["sessions"]]
    assert rackets == list(RACKETS), rackets
    for racket in RACKETS:
        figures = player.fitted_on["nrmse_in_sample"][racket]
        assert all(_finite(v) for v in figures.values()), (racket, figures)
    assert player.provenance["sessions"], player.provenance


@pytest.mark.slow
def test_demo_sweeps_and_face_maps_come_from_the_validated_method(demo_run, demo_outputs):
    """Every racket's sweep.csv, face maps and sweet spots from the player fitted on the other
    rackets (the method the leave-one-racket-out verdict validates), and the report says so."""
    html = demo_run.report.read_text(encoding="utf-8")
    for analysis in demo_run.analyses:
        r = analysis.result
        assert r.player_view is not None and r.sweep_method.startswith("player"), r.sweep_method
        assert f"{analysis.racket} held out" in r.sweep_method, r.sweep_method
        sweep = pd.read_csv(demo_outputs / analysis.racket / "sweep.csv")
        np.testing.assert_allclose(sweep["wrist_pp_m_s2"],
                                   r.player_view.sweep["wrist_pp_m_s2"], rtol=1e-8)
        assert "elbow_pp_m_s2" in sweep.columns, list(sweep.columns)
    for text in ("One player, every racket: each racket held out", "Kawazoe's Figs. 4 and 5",
                 "by the method player (", "Kawazoe"):
        assert text in html.replace("&#x27;", "'"), text


@pytest.mark.slow
def test_every_fitted_estimate_of_the_demo_is_in_its_interval(demo_run, demo_outputs):
    """Issue 24: every method's fit (the report's table: IS-10's kawazoe wrist multiplier was
    1.0882 in [0.93377, 1.0879]) and every fit.json."""
    checked = 0
    for analysis in demo_run.analyses:
        for method, fit in analysis.result.fits.items():
            for name, estimate in fit.estimates.items():
                if estimate.ci95 is not None:
                    lo, hi = estimate.ci95
                    assert lo <= estimate.value <= hi, (analysis.racket, method, name, estimate)
                    checked += 1
    assert checked >= 3 * 2 * 4, checked     # three rackets, two methods, four fitted knobs
    for racket in RACKETS:
        fit = json.loads((demo_outputs / racket / "fit.json").read_text())
        for key, entry in fit.items():
            if isinstance(entry, dict) and entry.get("ci95") is not None:
                lo, hi = entry["ci95"]
                assert lo <= entry["value"] <= hi, (racket, key, entry)


@pytest.mark.slow
@pytest.mark.parametrize("racket", RACKETS)
def test_demo_model_matches_the_virtual_lab(demo_outputs, racket):
    model = ModalModel.load(demo_outputs / racket / "model.json")
    assert model.racket == racket
    truth = _truth(racket, "hammer")
    f_true = np.array([m["f_hz"] for m in truth["modes"]])
    # the first mode, the one the wrist feels, must come back within 2 %
    f_ident = model.f_hz
    nearest = f_ident[np.argmin(np.abs(f_ident - f_true[0]))]
    np.testing.assert_allclose(nearest, f_true[0], rtol=0.02,
                               err_msg=f"{racket}: identified {f_ident}, true {f_true}")


@pytest.mark.slow
@pytest.mark.parametrize("racket", RACKETS)
def test_demo_fit_json_contract_and_improvement(demo_outputs, racket):
    fit = json.loads((demo_outputs / racket / "fit.json").read_text(encoding="utf-8"))
    for key in ("hand_held_multiplier", "wrist_multiplier"):
        entry = fit[key]
        lo, hi = entry["ci95"]
        assert lo <= entry["value"] <= hi, (racket, key, entry)
    assert fit["strokes"]["n_used"] >= 3, fit["strokes"]
    # the fitted predictor must beat the default one on NRMSE (issue 6, item 3)
    fitted, default = fit["nrmse"]["fitted"]["all"], fit["nrmse"]["default"]["all"]
    assert fitted < default, (racket, fitted, default)


@pytest.mark.slow
@pytest.mark.parametrize("racket", RACKETS)
def test_demo_sweep_csv_contract(demo_outputs, racket):
    sweep = pd.read_csv(demo_outputs / racket / "sweep.csv")
    missing = [c for c in SWEEP_COLUMNS if c not in sweep.columns]
    assert missing == [], (racket, missing, list(sweep.columns))
    assert len(sweep) >= 50, len(sweep)
    np.testing.assert_allclose(sweep["speed_m_s"], 30.0)
    assert np.all(np.isfinite(sweep[["cor", "wrist_pp_m_s2"]].to_numpy())), racket


@pytest.mark.slow
def test_demo_report_has_the_sections_and_checksums(demo_run):
    html = demo_run.report.read_text(encoding="utf-8")
    for text in ("Recordings, hits and strokes", "Modal identification", "The damping-multiplier fit",
                 "Measured against predicted strokes", "Prediction against measurement: metrics",
                 "Wrist shock over the face", "The rackets compared", "One player, every racket",
                 "Provenance"):
        assert text in html, text
    for analysis in demo_run.analyses:
        for name, info in analysis.inputs.items():
            assert info["sha256"] == pipeline.sha256_file(info["path"]), name
            assert info["sha256"] in html, name
    assert 'class="verdict"' in html  # the paper's conclusion, tested on these data


def test_report_command_pairs_hammers_and_strokes(monkeypatch, tmp_path, capsys):
    """The CLI wiring, with the pipeline replaced by a recorder (the demo tests the pipeline)."""
    calls = []

    def fake_analyse_many(jobs, settings, progress=True):
        calls.append((jobs, settings))
        raise SystemExit(0)

    files = []
    for name in ("a_hammer.mcap", "a_strokes.mcap", "b_hammer.mcap", "b_strokes.mcap"):
        files.append(tmp_path / name)
        files[-1].write_bytes(b"")
    monkeypatch.setattr(pipeline, "analyse_many", fake_analyse_many)
    with pytest.raises(SystemExit):
        cli.main(["report", "--hammer", str(files[0]), "--strokes", str(files[1]),
                  "--hammer", str(files[2]), "--strokes", str(files[3]),
                  "--racket", "TSL", "--racket", "IS-10", "--speed", "25", "-o", str(tmp_path / "r.html")])
    jobs, settings = calls[0]
    assert jobs == [pipeline.RacketJob("TSL", files[0], files[1]),
                    pipeline.RacketJob("IS-10", files[2], files[3])], jobs
    assert settings.speed_m_s == 25.0, settings


@pytest.mark.parametrize("argv, message", [
    (["report", "--hammer", "H.mcap", "--strokes", "S1.mcap", "--strokes", "S2.mcap", "-o", "r.html"],
     "give one --strokes per --hammer"),
    (["report", "--hammer", "missing.mcap", "-o", "r.html"], "missing.mcap does not exist"),
    (["report", "--hammer", "H.mcap", "--speed", "-3", "-o", "r.html"],
     "--speed must be a finite number > 0 and <= 80 m/s (the ball model's range), got -3"),
    (["demo", "--jobs", "0"], "--jobs must be an integer >= 1, got 0"),
])
def test_commands_reject_bad_input(argv, message, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "H.mcap").write_bytes(b"")
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert message in err, err
    assert err.startswith(f"wristshock {argv[0]}: error: "), err


def test_demo_refuses_missing_samples(tmp_path):
    with pytest.raises(pipeline.PipelineError, match="IS-10_hammer.mcap is missing"):
        pipeline.sample_recordings(tmp_path)


@pytest.mark.parametrize("command", ["report", "demo"])
def test_help_works(command, capsys):
    with pytest.raises(SystemExit) as exit_info:
        cli.main([command, "--help"])
    assert exit_info.value.code == 0
    assert "usage: wristshock" in capsys.readouterr().out


@pytest.mark.slow
def test_report_command_writes_the_report(demo_run, monkeypatch, tmp_path, capsys):
    """``wristshock report`` after the analysis: outputs, report file, message (the analysis
    itself is the demo's, reused)."""
    eos = [a for a in demo_run.analyses if a.racket == "EOS120A"]
    monkeypatch.setattr(pipeline, "analyse_many", lambda jobs, settings, progress=True: eos)
    hammer, strokes = (Path(eos[0].inputs[name]["path"]) for name in eos[0].inputs)
    out = tmp_path / "r.html"
    status = cli.main(["report", "--hammer", str(hammer), "--strokes", str(strokes), "-o", str(out),
                       "--outputs", str(tmp_path / "outs")])
    assert status == 0
    assert f"wrote {out}" in capsys.readouterr().out
    html = out.read_text(encoding="utf-8")
    assert "EOS120A: modal parameters" in html and "IS-10: modal parameters" not in html
    assert sorted(p.name for p in (tmp_path / "outs" / "EOS120A").iterdir()) == [
        "fit.json", "model.json", "sweep.csv", "validation.json"]
