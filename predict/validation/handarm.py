"""Identifying the hand-arm transmission from the strokes of a session.

The model and its inputs are ``predict.handarm``'s (``HandArm``, ``INPUTS``): the predicted
contact force, its two moments about the racket's centre of gravity and the modal predictor's
grip acceleration, mapped to each measured signal (grip, wrist, elbow) by a low-order rational
model (``predict.transmission``) identified here from the strokes a multiplier fit used.

Notes
-----
Signals are resampled to ``rate_hz`` (zero-phase low-pass, then every k-th sample) before
identification: the hand-arm dynamics lie well below it, and the cost of the nonlinear fit of
the poles grows with the samples. The model is continuous-time, so it applies at any clock.
"""

from __future__ import annotations

import warnings

import numpy as np

from predict import handarm as _model
from predict.filters import bandpass
from predict.handarm import INPUTS, HandArm
from predict.transmission import identify_transmission
from predict.validation.strokes import StrokeSet

__all__ = ["INPUTS", "N_POLES", "BAND_HZ", "RATE_HZ", "HandArm", "stroke_inputs", "aligned_strokes",
           "fit_hand_arm"]

#: poles per signal: the wrist's two hand-arm resonances (the soft tissue and the forearm)
#: and the elbow's, as complex pairs; see the module notes of ``crossval`` for the choice
N_POLES = {"wrist": 4, "elbow": 4, "grip": 4}
#: the band of the poles per signal (Hz)
BAND_HZ = {"wrist": (5.0, 600.0), "elbow": (5.0, 600.0), "grip": (5.0, 1200.0)}
#: the rate the signals are identified at, per signal (Hz)
RATE_HZ = {"wrist": 1600.0, "elbow": 1600.0, "grip": 3200.0}
#: below this median multiple coherence in the band the inputs explain too little of a signal
#: for its model to be trusted (the sample sessions: 0.9 and above)
MIN_COHERENCE = 0.5


def stroke_inputs(strokes: StrokeSet, predictor) -> dict:
    """The model's inputs (``INPUTS``) for every stroke of ``strokes``, on its clock, from the
    modal ``predictor`` (its grip as it predicts it).

    Parameters
    ----------
    strokes : StrokeSet
        The strokes: speeds (m/s), points (mm) and ``t_s`` (s); every stroke is predicted.
    predictor : predict.Predictor
        A predictor of a modal method (its :meth:`~predict.Predictor.batch`).

    Returns
    -------
    dict
        ``INPUTS`` name -> array (n_strokes, n_t): force (N), moments (N m), grip (m/s^2)
        (``predict.handarm.batch_inputs``).
    """
    table = strokes.table
    batch = predictor.batch(table["speed_m_s"].to_numpy(float), table["x_mm"].to_numpy(float),
                            table["y_mm"].to_numpy(float), strokes.t_s)
    return _model.batch_inputs(batch, predictor.racket.cg_from_butt_mm)


def _decimated(x: np.ndarray, fs_hz: float, rate_hz: float) -> tuple[np.ndarray, float]:
    step = max(1, int(fs_hz // rate_hz))
    if step == 1:
        return x, fs_hz
    fs_out = fs_hz / step
    return bandpass(x, fs_hz, (0.0, 0.4 * fs_out))[..., ::step], fs_out


def aligned_strokes(strokes: StrokeSet, fit) -> StrokeSet:
    """The strokes a multiplier fit used, at the impact times it aligned them to.

    Parameters
    ----------
    strokes : StrokeSet
        The session's strokes, as the fit was given them.
    fit : FitResult
        The fit: its ``strokes`` table (``t_impact_s``, ``used``) by stroke number.

    Returns
    -------
    StrokeSet
        The strokes the fit used, re-cut at its impact times; strokes the fit's table lacks
        are left out.
    """
    index = strokes.table.index
    aligned = strokes.with_impact_times(fit.strokes["t_impact_s"].reindex(index).to_numpy(float))
    return aligned.select(fit.strokes["used"].reindex(index).fillna(False).to_numpy(bool))


def fit_hand_arm(strokes: StrokeSet, predictor, *,
                 signals=("grip", "wrist", "elbow")) -> HandArm:
    """A ``HandArm`` from the used strokes of ``strokes`` (their impact times as they are:
    align them first, e.g. as the multiplier fit does) for the predictor's excitation; the
    ``signals`` the recording lacks are left out.

    Parameters
    ----------
    strokes : StrokeSet
        The session's strokes; only the used ones, and of those the ones whose window of a
        signal is complete, identify its model.
    predictor : predict.Predictor
        The modal predictor whose excitation the models map (:func:`stroke_inputs`).
    signals : sequence of str, optional
        The signals modelled (default grip, wrist and elbow), each with ``N_POLES`` poles in
        ``BAND_HZ`` at ``RATE_HZ``.

    Returns
    -------
    HandArm
        One transmission a signal modelled.

    Raises
    ------
    predict.transmission.TransmissionError
        A signal's model cannot be identified (too few strokes, say).

    Warns
    -----
    UserWarning
        A model's median multiple coherence is below ``MIN_COHERENCE``
        (:func:`check_coherence`).
    """
    used = strokes.select(strokes.used)
    measured = used.signals
    inputs = stroke_inputs(used, predictor)
    models = {}
    for name in signals:
        if name not in measured:
            continue
        y = measured[name]
        ok = np.all(np.isfinite(y), axis=1)
        y_d, fs_d = _decimated(y[ok], used.fs_hz, RATE_HZ[name])
        u_d = {k: _decimated(v[ok], used.fs_hz, RATE_HZ[name])[0] for k, v in inputs.items()}
        models[name] = identify_transmission(u_d, y_d, fs_d, output_name=f"{name}_m_s2",
                                             n_poles=N_POLES[name], band_hz=BAND_HZ[name])
        check_coherence(models[name], name, strokes.path)
    return HandArm(models)


def check_coherence(model, name: str, path: str) -> None:
    """A ``UserWarning`` naming the file and the signal when the model's median multiple
    coherence in its band is below ``MIN_COHERENCE``: the predicted excitation explains little
    of what was measured (a loose sensor, another player, strokes the annotation misplaces).

    Parameters
    ----------
    model : predict.transmission.Transmission
        The identified model (its ``quality["coherence_median"]``; none counts as 1).
    name : str
        The signal's name, in the message.
    path : str
        The recording's file, in the message.
    """
    coherence = float(model.quality.get("coherence_median", 1.0))
    if coherence < MIN_COHERENCE:
        warnings.warn(
            f"{path}: the hand-arm model of the {name} has a median multiple coherence of "
            f"{coherence:.2f} in {model.band_hz[0]:g}-{model.band_hz[1]:g} Hz (below "
            f"{MIN_COHERENCE}): the predicted excitation explains little of the measured "
            f"{name}; do not trust its predictions", UserWarning, stacklevel=3)
