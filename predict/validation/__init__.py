"""Validation of the predictor against measured strokes, and the fit of the damping multipliers.

Three steps, one module each: ``strokes`` (cut a strokes recording into per-stroke grip and
wrist windows, refine the impact times, reject bad strokes with a reason) -> ``compare``
(measured against predicted waveforms: NRMSE, correlation, peak-to-peak and first-peak
errors, aggregated per racket and over the face) -> ``fit`` (the hand-held and wrist damping
multipliers by nonlinear least squares, bootstrap intervals, FIT.json).

>>> import recordings, ident, predict
>>> from predict.validation import extract_strokes, fit_multipliers, package_predictor
>>> strokes = extract_strokes(recordings.read("TSL_strokes.mcap"))          # doctest: +SKIP
>>> model = ident.ModalModel.load("model.json")                             # doctest: +SKIP
>>> fit = fit_multipliers(strokes, package_predictor("TSL", model))         # doctest: +SKIP
>>> fit.hand_held_multiplier, fit.hand_held_multiplier_ci95                 # doctest: +SKIP
"""

from predict.validation.compare import (
    METHODS,
    aggregate,
    align_to_prediction,
    compare_methods,
    compare_strokes,
    face_map,
    package_predictor,
    predict_for,
    waveform_metrics,
)
from predict.validation.fit import DEFAULTS, FORMAT, FitError, FitResult, fit_multipliers
from predict.validation.strokes import (
    DROP_REASONS,
    StrokeError,
    StrokeSet,
    aic_onset,
    extract_strokes,
    free_decay,
)

__all__ = [
    "DEFAULTS", "DROP_REASONS", "FORMAT", "METHODS", "FitError", "FitResult", "StrokeError",
    "StrokeSet", "aggregate", "aic_onset", "align_to_prediction", "compare_methods",
    "compare_strokes", "extract_strokes", "face_map", "free_decay", "fit_multipliers",
    "package_predictor",
    "predict_for", "waveform_metrics",
]
