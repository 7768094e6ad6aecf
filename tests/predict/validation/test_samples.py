"""The sample stroke sessions of the virtual lab (recordings/samples, with their truth):
the fitted hand-held multiplier's interval must meet the lab's true hand-held damping of the
first mode, and the fitted predictor must beat the default one on NRMSE.

The whole chain runs: ident on the hammer test, strokes, fit. The truth files are read here
only, to check.
"""

import json
from pathlib import Path

import numpy as np
import pytest

import ident
import predict
import recordings
from predict.validation import extract_strokes, fit_multipliers, package_predictor

SAMPLES = Path(__file__).resolve().parents[3] / "recordings" / "samples"
RACKETS = ("IS-10", "TSL", "EOS120A")


@pytest.fixture(scope="module", params=RACKETS)
def sample_fit(request):
    racket = request.param
    model = ident.identify(SAMPLES / f"{racket}_hammer.mcap")
    strokes = extract_strokes(recordings.read(SAMPLES / f"{racket}_strokes.mcap"))
    predictor = package_predictor(predict.Racket.from_catalog(racket), model,
                                  method="convolution")
    fit = fit_multipliers(strokes, predictor, method="convolution", fit_wrist_gain=True,
                          n_boot=200)
    truth = json.loads((SAMPLES / f"{racket}_strokes.truth.json").read_text())
    return racket, fit, truth


@pytest.mark.slow
def test_interval_meets_the_true_hand_held_damping(sample_fit):
    racket, fit, truth = sample_fit
    mode1 = truth["modes"][0]
    true_ratio = mode1["zeta_hand_held"] / mode1["zeta"]
    lo, hi = fit.hand_held_multiplier_ci95
    assert lo <= true_ratio <= hi, (racket, lo, fit.hand_held_multiplier, hi, true_ratio)
    # and a useful interval, not an uninformative one
    assert hi - lo < 0.15 * fit.hand_held_multiplier, (racket, lo, hi)
    np.testing.assert_allclose(fit.frequency_scale * truth["modes"][0]["f_hz"],
                               mode1["f_hand_held_hz"], rtol=0.005,
                               err_msg=f"{racket}: hand-held first-mode frequency")


@pytest.mark.slow
def test_fitted_predictor_beats_the_default_on_nrmse(sample_fit):
    racket, fit, _ = sample_fit
    fitted, default = fit.nrmse["fitted"], fit.nrmse["default"]
    assert fitted["grip"] < default["grip"], (racket, fitted, default)
    assert fitted["wrist"] < default["wrist"], (racket, fitted, default)
    assert fit.n_used >= 20, (racket, fit.rejected_by_reason)
