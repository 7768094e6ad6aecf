"""The held-out validation as a step of the pipeline: the demo's validation.json, the report
leading with the verdict, and ``wristshock report --validation`` (a VALIDATION.json given
instead of running it).

The demo runs once per session (``conftest.demo_run``); these tests read what it wrote, or
reuse its analyses with the pipeline replaced.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd
import pytest

from wristshock import cli, pipeline

RACKETS = ("IS-10", "TSL", "EOS120A")


@pytest.mark.slow
@pytest.mark.parametrize("racket", RACKETS)
def test_demo_writes_validation_json(demo_outputs, racket):
    data = json.loads((demo_outputs / racket / "validation.json").read_text(encoding="utf-8"))
    assert data["format"] == "wristshock-validation/1", data.get("format")
    assert data["racket"] == racket and data["folds"] == pipeline.Settings().validation.folds
    assert set(data["methods"]) == {"kawazoe", "convolution", "handarm"}, data["methods"].keys()
    assert data["default_method"] in data["methods"], data["default_method"]
    for method, signals in data["methods"].items():
        assert {"grip", "wrist", "elbow"} & set(signals), (method, signals)
        for signal, figures in signals.items():
            for key in ("nrmse", "corr", "pp_ratio", "pp_spearman", "nrmse_in_sample"):
                assert figures[key] is None or math.isfinite(figures[key]), (method, signal, key)
    # the sample strokes carry an elbow: the hand-arm method predicts it
    assert "elbow" in data["methods"]["handarm"], data["methods"]["handarm"].keys()
    assert data["provenance"]["strokes"]["sha256"], data["provenance"]


@pytest.mark.slow
def test_the_report_leads_with_the_verdict(demo_run):
    html = demo_run.report.read_text(encoding="utf-8")
    verdict = html.index("The verdict: held-out validation")
    assert verdict < html.index("Recordings, hits and strokes"), "the verdict comes first"
    assert "wrist NRMSE &lt;= 0.35" in html and "pass" in html, "the targets are stated"
    assert "analogue of Kawazoe&#x27;s Fig. 5 with measured strokes" in html
    # the first screen: the verdict at a glance, before the contents
    assert html.index('id="at-a-glance"') < html.index('<nav class="toc">'), "glance first"
    # the validated method's held-out waveforms drawn, with the elbow
    assert ("Measured (black) against the validated method handarm, predicted by the fit of "
            "the folds that did not hold this stroke") in html
    # the comparison names the validated method it used: with the leave-one-racket-out, the
    # player that did not see the racket
    assert ("Predicted wrist figures by the method: the player method, each racket by the "
            "player fitted on the other rackets&#x27; strokes") in html
    for analysis in demo_run.analyses:
        summary = analysis.result.validation
        held = summary.strokes
        assert held is not None and {"x_mm", "pp_measured_m_s2"} <= set(held.columns)
        assert held["x_mm"].notna().all(), analysis.racket
        line = summary.axis.pp["wrist"][summary.default_method]
        assert (line > 0).all(), (analysis.racket, line)


def test_report_passes_a_validation_file_with_each_pair(monkeypatch, tmp_path):
    calls = []

    def fake_analyse_many(jobs, settings, progress=True):
        calls.append((jobs, settings))
        raise SystemExit(0)

    files = [tmp_path / n for n in ("h.mcap", "s.mcap", "v.json")]
    for f in files:
        f.write_bytes(b"")
    monkeypatch.setattr(pipeline, "analyse_many", fake_analyse_many)
    with pytest.raises(SystemExit):
        cli.main(["report", "--hammer", str(files[0]), "--strokes", str(files[1]),
                  "--racket", "TSL", "--validation", str(files[2]), "-o", str(tmp_path / "r.html")])
    jobs, settings = calls[0]
    # the racket's properties: None for the catalogue's
    assert jobs == [pipeline.RacketJob("TSL", files[0], files[1], None, files[2])], jobs
    with pytest.raises(SystemExit):
        cli.main(["report", "--hammer", str(files[0]), "--strokes", str(files[1]),
                  "--racket", "TSL", "--no-validation", "-o", str(tmp_path / "r.html")])
    assert calls[1][1].validate is False, calls[1][1]


@pytest.mark.parametrize("extra, message", [
    (["--validation", "v.json", "--validation", "v.json"], "give one --validation per --strokes"),
    (["--validation", "missing.json"], "--validation missing.json does not exist"),
    (["--validation", "v.json", "--no-validation"], "exclude each other"),
])
def test_report_refuses_bad_validation_options(extra, message, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    for name in ("H.mcap", "S.mcap", "v.json"):
        (tmp_path / name).write_bytes(b"")
    argv = ["report", "--hammer", "H.mcap", "--strokes", "S.mcap", *extra, "-o", "r.html"]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert message in err, err


@pytest.mark.parametrize("content, message", [
    ("{", "cannot read a VALIDATION.json"),
    (json.dumps({"format": "wristshock-fit/2"}), "format must be 'wristshock-validation/1', "
                                                 "got 'wristshock-fit/2'"),
    (json.dumps({"format": "wristshock-validation/1", "methods": {}}), "needs ['floor', "
                                                                        "'default_method']"),
    (json.dumps({"format": "wristshock-validation/1", "racket": "IS-10", "methods": {},
                 "floor": {}, "default_method": "handarm"}),
     "the validation is of racket 'IS-10', the report's recordings of 'TSL'"),
])
def test_a_given_validation_file_is_checked(tmp_path, content, message):
    path = tmp_path / "v.json"
    path.write_text(content, encoding="utf-8")
    with pytest.raises(pipeline.PipelineError, match=None) as info:
        pipeline.read_validation(path, "TSL")
    assert message in str(info.value) and str(path) in str(info.value), str(info.value)


@pytest.mark.slow
def test_a_given_validation_json_is_reported_without_running_it(demo_run, demo_outputs,
                                                                 tmp_path):
    """The validation step given the demo's own validation.json of TSL (as ``analyse(...,
    validation=FILE)`` passes it): the file's figures reported, no cross-validation run,
    the validated method's peak-to-peak still drawn along the face."""
    import recordings
    from predict.validation import extract_strokes

    tsl = next(a for a in demo_run.analyses if a.racket == "TSL")
    strokes = Path(next(i["path"] for n, i in tsl.inputs.items() if "strokes" in n))
    given = demo_outputs / "TSL" / "validation.json"
    settings = pipeline.Settings()
    result, summary, view = pipeline._validate(
        extract_strokes(recordings.read(strokes)), {settings.fit_method: tsl.fit},
        tsl.result.racket_spec, tsl.model, tsl.sweep.iloc[::25], tsl.result.profile, settings,
        strokes, False, given)
    assert result is None and summary.strokes is None, "nothing was re-run"
    assert view is None, "no player was given"
    assert summary.data == json.loads(given.read_text(encoding="utf-8"))
    assert summary.source == str(given)
    assert (summary.axis.pp["wrist"][summary.default_method] > 0).all(), summary.axis
    from wristshock import report_validation

    figure = report_validation.measured_along_face("TSL", summary, tsl.result.used_strokes)
    assert "no per-stroke predictions" in figure.caption, figure.caption


@pytest.mark.slow
def test_a_given_player_scores_the_strokes_and_is_the_default(demo_run, demo_outputs):
    """``report --player``'s validation step: the given player scores the strokes (no fitting)
    beside the per-session methods and becomes the default; fitted on these very strokes (the
    demo's player of every racket), it says its figures are in-sample."""
    from dataclasses import replace

    import predict
    import recordings
    from predict.player import Player
    from predict.validation import extract_strokes

    tsl = next(a for a in demo_run.analyses if a.racket == "TSL")
    strokes = Path(next(i["path"] for n, i in tsl.inputs.items() if "strokes" in n))
    path = demo_outputs / "player.json"
    settings = replace(pipeline.Settings(), player=str(path))
    shown = predict.Predictor(tsl.result.racket_spec, tsl.model, player=Player.load(path))
    sweep = predict.grid_sweep_of(shown, 30.0, nx=9, ny=5)
    with pytest.warns(UserWarning) as caught:
        result, summary, view = pipeline._validate(
            extract_strokes(recordings.read(strokes)), {settings.fit_method: tsl.fit},
            tsl.result.racket_spec, tsl.model, sweep, tsl.result.profile, settings, strokes,
            False, demo_outputs / "TSL" / "validation.json", shown=shown)
    assert any("was fitted on these strokes" in str(w.message) for w in caught), \
        [str(w.message) for w in caught]
    assert summary.default_method == "player", summary.default_method
    assert {"player", "handarm", "kawazoe"} <= set(summary.methods), summary.methods.keys()
    assert math.isfinite(summary.methods["player"]["wrist"]["nrmse"])
    assert math.isfinite(summary.data["hand_held"]["mode 1"]["f_hz"])
    assert any("in-sample" in w for w in summary.data["warnings"]), summary.data["warnings"]
    assert view is not None and not view.held_out and view.source == str(path)
    assert set(view.strokes["signal"]) >= {"grip", "wrist"}, view.strokes
    # the validated sweep is the face's own: the player swept it
    assert summary.sweep["wrist_pp_m_s2"].equals(sweep["wrist_pp_m_s2"])


@pytest.mark.slow
def test_report_with_a_player_for_a_racket_nobody_has_swung(demo_outputs, tmp_path, capsys):
    """``wristshock report --hammer H.mcap --player PLAYER.json``: a racket known by its
    hammer test alone, its face swept by the player."""
    import recordings

    hammer = Path(recordings.__file__).parent / "samples" / "EOS120A_hammer.mcap"
    out = tmp_path / "r.html"
    assert cli.main(["report", "--hammer", str(hammer), "--player",
                     str(demo_outputs / "player.json"), "-o", str(out), "--no-progress",
                     "--outputs", str(tmp_path / "outs")]) == 0, capsys.readouterr().err
    html = out.read_text(encoding="utf-8").replace("&#x27;", "'")
    assert "One player, every racket" in html
    assert "over the face swept at 30 m/s by the method player ('fitted on every racket'" \
        in html
    sweep = pd.read_csv(tmp_path / "outs" / "EOS120A" / "sweep.csv")
    assert "elbow_pp_m_s2" in sweep.columns and sweep["wrist_pp_m_s2"].notna().all()
