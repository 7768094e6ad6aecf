"""The pipeline's result types: a fit read from its FIT.json form, rejected rows, derived values."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pandas as pd
import pytest

import predict
from predict.validation import Estimate
from wristshock import results as res

FIT_DICT = {
    "format": "wristshock-fit/2", "method": "convolution",
    "hand_held_multiplier": {"value": 2.7, "ci95": [2.4, 3.1], "fitted": True},
    "wrist_multiplier": {"value": 3.4, "ci95": [2.9, 4.0], "fitted": True},
    "arm_mass_kg": {"value": 1.0, "ci95": None, "fitted": False},
    "wrist_gain": {"value": 0.8, "ci95": [0.7, 0.9], "fitted": True},
    "frequency_scale": {"value": 0.99, "ci95": None, "fitted": True},
    "wrist_phase_deg": {"value": -12.0, "ci95": [-20.0, -4.0], "fitted": True},
    "ci95_method": "bootstrap over strokes (400)",
    "default": {"hand_held_multiplier": 2.5, "wrist_multiplier": 3.0, "arm_mass_kg": 1.0},
    "nrmse": {"fitted": {"grip": 0.3, "wrist": 0.5}, "default": {"grip": 0.6, "wrist": 0.9}},
    "strokes": {"n_annotated": 20, "n_used": 18},
    "settings": {"objective": "decay"}, "provenance": {"source": "TSL_strokes.mcap"},
}


def test_fit_summary_reads_every_estimate_of_the_fit_json_form():
    fit = res.FitSummary.from_dict(FIT_DICT)
    assert list(fit.estimates) == list(res.fit_parameters()), list(fit.estimates)
    assert fit.hand_held_multiplier == Estimate(2.7, (2.4, 3.1), True)
    assert fit.estimates["arm_mass_kg"] == Estimate(1.0, None, False)
    lo, hi = res.ci95_or_nan(fit.estimates["frequency_scale"])
    assert math.isnan(lo) and math.isnan(hi), (lo, hi)
    assert (fit.method, fit.n_used, fit.n_annotated) == ("convolution", 18, 20)
    assert fit.nrmse["default"]["wrist"] == 0.9 and fit.defaults["wrist_multiplier"] == 3.0
    assert fit.settings == {"objective": "decay"} and fit.profile is None
    # the file and the object read the same: from_fit goes through to_dict
    text = json.dumps(FIT_DICT)

    class FitLike:
        profile = pd.DataFrame({"total_multiplier": [1.0, 2.0], "grip_cost": [2.0, 1.0],
                                "wrist_cost": [3.0, 1.0]})

        def to_dict(self):
            return json.loads(text)

    from_object = res.FitSummary.from_fit(FitLike())
    assert from_object.estimates == fit.estimates
    assert from_object.profile is FitLike.profile


def test_fit_summary_refuses_an_unknown_parameter():
    with pytest.raises(ValueError, match=r"unknown parameters \['stiffness'\]"):
        res.FitSummary("kawazoe", {"stiffness": Estimate(1.0)})


def test_a_bare_number_is_an_estimate_without_interval():
    assert res.estimate(2.5) == Estimate(2.5, None, True)
    assert res.estimate(None) is None and res.estimate({"value": None, "ci95": None}) is None
    missing = res.FitSummary.from_dict({"method": "kawazoe"})
    assert missing.hand_held_multiplier is None and missing.estimates == {}


def test_rejected_rows_are_those_with_a_reason():
    frame = pd.DataFrame({"drop_reason": ["", None, np.nan, "overload", "low_force", "overload"]})
    np.testing.assert_array_equal(res.rejected_mask(frame), [0, 0, 0, 1, 1, 1])
    assert res.reason_counts(frame) == {"overload": 2, "low_force": 1}
    assert res.reason_counts(None) == {} and res.reason_counts(frame[:3]) == {}
    assert not res.rejected_mask(pd.DataFrame({"x": [1, 2]})).any()


def test_racket_result_derives_the_primary_fit_the_centre_and_the_used_strokes():
    # the primary method is the predictor's
    racket = predict.Racket.from_catalog("TSL")
    model = predict.beam_model(racket)
    kawazoe = dataclasses.replace(res.FitSummary.from_dict(FIT_DICT), method="kawazoe")
    convolution = res.FitSummary.from_dict(FIT_DICT)
    strokes = pd.DataFrame({"stroke": [0, 1, 2], "drop_reason": ["", "clipped", ""]})
    metrics = pd.DataFrame({"stroke": [0, 2, 0, 2], "method": "convolution",
                            "multipliers": ["default", "default", "fitted", "fitted"],
                            "corr_wrist": [0.1, 0.2, 0.8, 0.9]})
    predictor = predict.Predictor(racket, model, method="convolution")
    r = res.RacketResult(racket="TSL", model=model, predictor=predictor,
                         fits={"kawazoe": kawazoe, "convolution": convolution},
                         strokes=strokes, metrics=metrics)
    assert r.fit is convolution
    np.testing.assert_allclose(r.face_centre_mm, racket.face_centre_mm, rtol=1e-12)
    assert list(r.used_strokes["stroke"]) == [0, 2], r.used_strokes
    np.testing.assert_allclose(r.primary_fitted_metrics["corr_wrist"], [0.8, 0.9])
    assert (r.method, r.racket_spec) == ("convolution", racket), (r.method, r.racket_spec)
    bare = res.RacketResult(racket="TSL", model=model)
    assert bare.fit is None and bare.face_centre_mm is None and bare.used_strokes is None
    assert (bare.method, bare.racket_spec) == ("", None)
