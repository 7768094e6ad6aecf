"""Held-out validation: folds, the methods' figures, the floor, and VALIDATION.json."""

import json

import numpy as np
import pytest

import predict
import recordings
from predict.validation import FitError, extract_strokes
from predict.validation.crossval import (FORMAT, ValidationOptions, cross_validate, fold_of,
                                         score_fit)


def test_folds_are_balanced_and_reproducible():
    fold = fold_of(23, 5, seed=3)
    assert sorted(np.bincount(fold)) == [4, 4, 5, 5, 5], np.bincount(fold)
    np.testing.assert_array_equal(fold, fold_of(23, 5, seed=3))
    assert not np.array_equal(fold, fold_of(23, 5, seed=4))


@pytest.fixture(scope="module")
def validation(tsl_session, tsl_model):
    strokes = extract_strokes(recordings.read(tsl_session.path))
    base = predict.Predictor("TSL", tsl_model, method="convolution")
    return cross_validate(strokes, base, ValidationOptions(folds=3, n_boot=20, floor_draws=4))


@pytest.mark.slow
def test_the_method_that_made_the_strokes_validates_best(validation):
    """The session was made by the convolution predictor itself (noise 3 m/s^2): held out,
    its grip comes back within a few per cent; the paper's equation 2 does much worse."""
    figures = validation.methods
    assert set(figures) == {"kawazoe", "convolution", "handarm"}
    conv, paper = figures["convolution"]["grip"], figures["kawazoe"]["grip"]
    assert conv["nrmse"] < 0.1 and conv["corr"] > 0.99, conv
    assert paper["nrmse"] > 3 * conv["nrmse"], (paper, conv)
    np.testing.assert_allclose(conv["pp_ratio"], 1.0, atol=0.05)
    assert conv["pp_spearman"] > 0.9, conv
    # the in-sample figure sits beside the held-out one and is no worse
    assert conv["nrmse_in_sample"] <= conv["nrmse"] + 0.02, conv
    assert validation.default_method in ("convolution", "handarm"), validation.default_method
    # every held-out stroke was scored once per method and signal
    counts = validation.scores.groupby(["method", "signal"]).size()
    assert (counts == validation.n_strokes_used).all(), counts


@pytest.mark.slow
def test_the_ablation_walks_from_the_paper_to_the_fitted_model(validation):
    """Each step one change on the same folds: the fitted convolution is the truth's own
    model, so its grip comes back within the noise, far closer than the paper's."""
    from predict.validation.crossval import ABLATION

    rows = {row["step"]: row for row in validation.ablation}
    assert list(rows) == [name for name, _ in ABLATION], list(rows)
    assert rows["fitted"]["grip"] < 0.1, rows["fitted"]
    assert rows["paper"]["grip"] > 3 * rows["fitted"]["grip"], rows
    # the fitted step is the convolution method's held-out figure
    np.testing.assert_allclose(rows["fitted"]["grip"],
                               validation.methods["convolution"]["grip"]["nrmse"], rtol=1e-12)


@pytest.mark.slow
def test_validation_json_follows_the_contract(validation, tsl_session, tsl_model):
    data = json.loads(json.dumps(validation.to_dict(), allow_nan=False))
    assert data["format"] == FORMAT and data["folds"] == 3 and data["racket"] == "TSL"
    assert data["annotation_sd"] == {"xy_mm": 5.0, "speed_m_s": 0.5, "time_s": 0.001}
    for signals in data["methods"].values():
        assert {"nrmse", "corr", "pp_ratio", "pp_spearman"} <= set(signals["grip"])
    assert "elbow" not in data["floor"]  # the recording has no elbow channel
    assert 0 < data["floor"]["grip"]["nrmse"] < 2, data["floor"]
    # a given fit, no fitting: the truth's own knobs score every stroke close to the noise
    strokes = extract_strokes(recordings.read(tsl_session.path))
    truth = predict.Predictor("TSL", tsl_model, method="convolution").with_knobs(
        hand_multiplier=2.8, wrist_multiplier=2.2, wrist_gain=0.7)
    given = score_fit(strokes, truth, None)
    assert given.folds == 0
    assert given.methods["convolution"]["grip"]["nrmse"] < 0.1, given.methods


def test_a_recording_without_a_wrist_channel_is_refused_with_the_reason(tsl_session, tsl_model):
    """Every stroke is rejected as missing_channel: the error names the file and says so."""
    import dataclasses

    strokes = extract_strokes(recordings.read(tsl_session.path))
    table = strokes.table.assign(used=False, drop_reason="missing_channel",
                                 drop_detail="no channel /daq/wrist in the recording")
    base = predict.Predictor("TSL", tsl_model, method="convolution")
    with pytest.raises(FitError, match=r"0 usable strokes for 5 folds \(rejected: "
                                       r"\{'missing_channel': \d+\}\)") as caught:
        cross_validate(dataclasses.replace(strokes, table=table), base)
    assert str(tsl_session.path) in str(caught.value), caught.value


def test_too_few_strokes_for_the_folds_is_refused(tsl_session, tsl_model):
    strokes = extract_strokes(recordings.read(tsl_session.path))
    base = predict.Predictor("TSL", tsl_model, method="convolution")
    with pytest.raises(FitError, match="usable strokes for 8 folds"):
        cross_validate(strokes, base, ValidationOptions(folds=8))
    with pytest.raises(FitError, match="folds must be an integer >= 2"):
        ValidationOptions(folds=1)


def test_held_out_windows_give_back_the_held_out_scores(validation):
    """Every used stroke's held-out window once per method, and the NRMSE recomputed from the
    windows is the score the cross-validation reported (what the report draws is what the
    verdict scored)."""
    from predict.validation.compare import waveform_metrics

    scores = validation.scores
    assert set(validation.waves) == set(scores["method"]), validation.waves.keys()
    for method, waves in validation.waves.items():
        assert sorted(waves.strokes) == sorted(set(scores["stroke"])), method
        assert len(set(waves.strokes)) == len(waves.strokes), method
        for signal in waves.predicted:
            m = waveform_metrics(waves.t_s, waves.measured[signal], waves.predicted[signal])
            rows = scores[(scores["method"] == method) & (scores["signal"] == signal)]
            expected = rows.set_index("stroke").loc[list(waves.strokes), "nrmse"].to_numpy()
            np.testing.assert_allclose(m["nrmse"].to_numpy(), expected, rtol=1e-12,
                                       err_msg=f"{method} {signal}")
        t_cut, measured, predicted = waves.of(waves.strokes[0])
        assert np.isfinite(t_cut) and set(measured) == set(predicted), (t_cut, measured.keys())
    assert validation.waves["handarm"].of("no such stroke") is None
