"""predict: the wrist shock predictor (Kawazoe), sweeps over the face and sweet spots.

One module a step: ``catalog`` (rackets) -> ``arm`` (racket-arm system) -> ``impact``
(reduced mass, contact time, force pulse, COR) -> ``shock`` (grip and wrist waveforms) ->
``stroke`` (the two put together) -> ``comfort`` (metrics) -> ``sweep`` (the face, sweet
spots); figures in ``plot``.
"""

from predict.arm import RacketArm, racket_arm
from predict.beam import beam_model
from predict.catalog import CATALOG, ConsistencyFinding, Racket, RacketError
from predict.comfort import peak_to_peak, wh_filter, wh_rms, wh_sos, wh_weight
from predict.impact import Ball, ImpactResult, half_sine_force, half_sine_spectrum, impact
from predict.shock import FaceModes, MeasuredAreaError, shock_waveforms
from predict.stroke import (ImpactPointError, Stroke, StrokeBatch, predict_stroke,
                            predict_strokes, time_axis)
from predict.sweep import (SWEEP_COLUMNS, SweetSpots, centreline_sweep, first_mode_node_mm,
                           grid_sweep, sweep_points, sweet_spots)

__all__ = [
    "CATALOG", "Ball", "ConsistencyFinding", "FaceModes", "ImpactPointError", "ImpactResult",
    "MeasuredAreaError", "Racket", "RacketArm", "RacketError", "SWEEP_COLUMNS", "Stroke",
    "StrokeBatch", "SweetSpots", "beam_model", "centreline_sweep", "first_mode_node_mm",
    "grid_sweep", "half_sine_force", "half_sine_spectrum", "impact", "peak_to_peak",
    "predict_stroke", "predict_strokes", "racket_arm", "shock_waveforms", "sweep_points",
    "sweet_spots", "time_axis", "wh_filter", "wh_rms", "wh_sos", "wh_weight",
]
