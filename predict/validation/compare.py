"""Measured strokes against predicted ones: waveform metrics, alignment, aggregates.

A *predictor* is a ``predict.Predictor`` (tests make stand-ins with its interface:
``method``, ``f_hz``, ``zeta``, ``knobs``, ``with_knobs``, ``predict`` and ``covers``); its
``predict(speed_m_s, x_mm, y_mm, t_s, fs_hz=...)`` gives the grip and wrist windows, each of
shape (n_strokes, t_s.size), on one time axis ``t_s`` relative to the start of contact, in
the direction of the force on the racket.

Notes
-----
Metrics, per stroke and signal, over the whole window (``StrokeSet.t_s``):

- ``nrmse`` = ||p - m|| / ||m||: the RMS error relative to the RMS of the measured signal
  (0 is perfect, 1 is as good as predicting nothing);
- ``corr``: Pearson correlation of p and m;
- ``pp_error_m_s2`` = pp(p) - pp(m), and ``pp_error_rel`` = that / pp(m), pp the
  peak-to-peak value (the paper's comfort measure);
- ``t_peak_*_s``: the time of the first peak, the first local extremum after t = 0 whose
  magnitude reaches half the largest magnitude of the window; ``t_peak_error_s`` = predicted
  minus measured.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np
import pandas as pd

from predict.defaults import MODAL_METHODS as METHODS
from predict.validation.strokes import StrokeError, StrokeSet



# ------------------------------------------------------------------ predictions
def reject_uncovered(strokes: StrokeSet, predictor) -> StrokeSet:
    """Strokes outside what the predictor covers (``predictor.covers``: off the face, or
    outside the area the hammer test measured; a speed outside the ball model's, 0 to
    ``predict.impact.MAX_SPEED_M_S``) rejected as ``outside_model``.

    Parameters
    ----------
    strokes : StrokeSet
        The session's strokes.
    predictor : predict.Predictor
        Or a stand-in with ``covers(x_mm, y_mm)`` (module notes).

    Returns
    -------
    StrokeSet
        A new set with those of the used strokes rejected (``drop_detail`` says which rule);
        ``strokes`` itself when none is.
    """
    from predict.impact import MAX_SPEED_M_S

    table = strokes.table
    ok = np.asarray(predictor.covers(table["x_mm"].to_numpy(float),
                                     table["y_mm"].to_numpy(float)), bool)
    out = strokes.used & ~ok
    if out.any():
        strokes = strokes.with_rejections(
            {s: "outside_model" for s in table.index[out]},
            "impact point off the face or outside the area the modal model measured")
    speed = strokes.table["speed_m_s"].to_numpy(float)
    fast = strokes.used & ~((speed > 0) & (speed <= MAX_SPEED_M_S))
    if fast.any():
        strokes = strokes.with_rejections(
            {s: "outside_model" for s in strokes.table.index[fast]},
            f"relative speed outside the ball model's 0 to {MAX_SPEED_M_S:g} m/s")
    return strokes


def predict_for(strokes: StrokeSet, predictor) -> tuple[np.ndarray, np.ndarray]:
    """Predicted grip and wrist windows for every stroke of ``strokes`` (its ``t_s`` axis),
    at the predictor's knobs (``predictor.with_knobs(...)`` for others).

    Every stroke is predicted, used or not: select the used ones first
    (``strokes.select(strokes.used)``) when some may lie where the predictor cannot answer.

    Parameters
    ----------
    strokes : StrokeSet
        The strokes: their speeds (m/s), points (mm), ``t_s`` (s) and ``fs_hz`` (Hz).
    predictor : predict.Predictor
        Or a stand-in with its ``predict`` (module notes).

    Returns
    -------
    grip_m_s2 : numpy.ndarray, shape (n_strokes, n_t)
        The predicted grip, m/s^2, in the direction of the force on the racket.
    wrist_m_s2 : numpy.ndarray, shape (n_strokes, n_t)
        The predicted wrist, m/s^2.

    Raises
    ------
    StrokeError
        The predictor's arrays are not of that shape.
    """
    table = strokes.table
    grip, wrist = predictor.predict(table["speed_m_s"].to_numpy(float),
                                    table["x_mm"].to_numpy(float),
                                    table["y_mm"].to_numpy(float), strokes.t_s,
                                    fs_hz=strokes.fs_hz)
    grip = np.asarray(grip, float)
    expected = (strokes.n_strokes, strokes.t_s.size)
    if grip.shape != expected or np.shape(wrist) != expected:
        raise StrokeError(
            f"the predictor returned shapes {grip.shape} and {np.shape(wrist)}, expected "
            f"{expected}"
        )
    return grip, np.asarray(wrist, float)


# ------------------------------------------------------------------ alignment
def signals_for(strokes: StrokeSet, predictor) -> dict:
    """Every predicted signal (``predictor.signals``: grip, wrist and, where the predictor has
    one, elbow) for every stroke of ``strokes``, on its ``t_s`` axis.

    Parameters
    ----------
    strokes : StrokeSet
        The strokes (every one is predicted, as in :func:`predict_for`).
    predictor : predict.Predictor
        The predictor.

    Returns
    -------
    dict
        Signal name -> acceleration (n_strokes, n_t), m/s^2.

    Raises
    ------
    StrokeError
        A signal is not of that shape.
    """
    table = strokes.table
    out = predictor.signals(table["speed_m_s"].to_numpy(float), table["x_mm"].to_numpy(float),
                            table["y_mm"].to_numpy(float), strokes.t_s, fs_hz=strokes.fs_hz)
    expected = (strokes.n_strokes, strokes.t_s.size)
    for name, value in out.items():
        if np.shape(value) != expected:
            raise StrokeError(f"the predictor's {name} must have shape {expected}, got "
                              f"{np.shape(value)}")
    return {name: np.asarray(value, float) for name, value in out.items()}


def align_to_prediction(strokes: StrokeSet, predicted_grip_m_s2: np.ndarray, *,
                        max_shift_s: float | None = None) -> StrokeSet:
    """Impact times refined by cross-correlating the measured grip with the predicted one.

    For each stroke, the shift within ``max_shift_s`` (default: the search margin the
    strokes were cut with) that maximises the normalised cross-correlation, refined to a
    fraction of a sample by a parabola through the three best lags. Returns a new StrokeSet.

    Parameters
    ----------
    strokes : StrokeSet
        The strokes, with their raw windows (``raw_grip_m_s2``) to shift in.
    predicted_grip_m_s2 : numpy.ndarray (n_strokes, n_t)
        The predicted grip of each stroke on ``strokes.t_s`` (:func:`predict_for`), m/s^2.
    max_shift_s : float, optional
        The largest shift either way, s; None: ``strokes.settings["search_s"]`` (0.002 when
        it is not recorded).

    Returns
    -------
    StrokeSet
        The windows re-cut at the refined ``t_impact_s`` (:meth:`StrokeSet.with_impact_times`);
        a stroke without raw data, with a zero prediction or without a valid lag keeps its
        time.
    """
    if max_shift_s is None:
        max_shift_s = float(strokes.settings.get("search_s", 0.002))
    fs = strokes.fs_hz
    n_lag = int(np.floor(max_shift_s * fs))
    t_s = strokes.t_s
    table = strokes.table
    t_new = table["t_impact_s"].to_numpy(float).copy()
    offsets = table["shift_s"].to_numpy(float)
    ext_t = np.arange(-n_lag, t_s.size + n_lag) / fs + t_s[0]
    for i in range(strokes.n_strokes):
        p = np.asarray(predicted_grip_m_s2[i], float)
        raw = strokes.raw_grip_m_s2[i]
        if n_lag == 0 or np.all(np.isnan(raw)) or not np.any(p):
            continue
        e = np.interp(offsets[i] + ext_t, strokes.raw_t_s, raw, left=np.nan, right=np.nan)
        missing = np.isnan(e)
        e = np.where(missing, 0.0, e)
        num = np.correlate(e, p, mode="valid")            # lag -n_lag .. +n_lag
        ones = np.ones(t_s.size)
        e2 = np.convolve(e * e, ones, mode="valid")
        # lags whose window leaves what was read around the annotation are not candidates
        holes = np.convolve(missing.astype(float), ones, mode="valid") > 0.5
        score = np.where(holes, -np.inf, num / np.sqrt(np.maximum(e2, 1e-300)))
        if not np.any(np.isfinite(score)):
            continue
        k = int(np.argmax(score))
        frac = 0.0
        if 0 < k < score.size - 1 and np.isfinite(score[k - 1]) and np.isfinite(score[k + 1]):
            y0, y1, y2 = score[k - 1], score[k], score[k + 1]
            den = y0 - 2 * y1 + y2
            if den < 0:
                frac = float(np.clip(0.5 * (y0 - y2) / den, -0.5, 0.5))
        t_new[i] = t_new[i] + (k - n_lag + frac) / fs
    return strokes.with_impact_times(t_new)


# ------------------------------------------------------------------ metrics
def _first_peak_times(t_s: np.ndarray, x: np.ndarray) -> np.ndarray:
    out = np.full(x.shape[0], np.nan)
    after = t_s >= 0
    t_after = t_s[after]
    for i, row in enumerate(x[:, after]):
        a = np.abs(row)
        if not np.all(np.isfinite(a)) or a.max() == 0:
            continue
        k = int(np.argmax(a >= 0.5 * a.max()))
        while k + 1 < a.size and a[k + 1] >= a[k] and np.sign(row[k + 1]) == np.sign(row[k]):
            k += 1
        out[i] = t_after[k]
    return out


def waveform_metrics(t_s: np.ndarray, measured: np.ndarray, predicted: np.ndarray) -> pd.DataFrame:
    """Per row of ``measured`` and ``predicted`` (same shape): the metrics of the module notes.

    Parameters
    ----------
    t_s : numpy.ndarray (n_t,)
        The window's time axis, s (0 at the start of contact).
    measured, predicted : numpy.ndarray (n, n_t)
        The signals, one row a stroke (a 1-D array is one row), in one unit (m/s^2).

    Returns
    -------
    pandas.DataFrame
        One row a stroke: ``nrmse``, ``corr``, ``pp_measured_m_s2``, ``pp_predicted_m_s2``,
        ``pp_error_m_s2``, ``pp_error_rel``, ``t_peak_measured_s``, ``t_peak_predicted_s`` and
        ``t_peak_error_s`` (s); NaN where a metric is undefined (a zero signal).

    Raises
    ------
    StrokeError
        The shapes differ, or the rows are not as long as ``t_s``.
    """
    m = np.atleast_2d(np.asarray(measured, float))
    p = np.atleast_2d(np.asarray(predicted, float))
    if m.shape != p.shape or m.shape[1] != np.asarray(t_s).size:
        raise StrokeError(f"measured {m.shape}, predicted {p.shape} and t_s {np.shape(t_s)} differ")
    with np.errstate(invalid="ignore", divide="ignore"):
        nrmse = np.sqrt(np.sum((p - m) ** 2, axis=1) / np.sum(m * m, axis=1))
        mc = m - m.mean(axis=1, keepdims=True)
        pc = p - p.mean(axis=1, keepdims=True)
        corr = np.sum(mc * pc, axis=1) / np.sqrt(np.sum(mc * mc, axis=1) * np.sum(pc * pc, axis=1))
        pp_m = m.max(axis=1) - m.min(axis=1)
        pp_p = p.max(axis=1) - p.min(axis=1)
        t_m = _first_peak_times(t_s, m)
        t_p = _first_peak_times(t_s, p)
        return pd.DataFrame({
            "nrmse": nrmse, "corr": corr, "pp_measured_m_s2": pp_m, "pp_predicted_m_s2": pp_p,
            "pp_error_m_s2": pp_p - pp_m, "pp_error_rel": (pp_p - pp_m) / pp_m,
            "t_peak_measured_s": t_m, "t_peak_predicted_s": t_p, "t_peak_error_s": t_p - t_m,
        })


def compare_strokes(strokes: StrokeSet, predictions: Mapping[str, tuple]) -> pd.DataFrame:
    """Metrics of every used stroke against each prediction, in long form.

    ``predictions`` maps a label (a method, or "fitted" / "default") to the pair
    ``(grip_m_s2, wrist_m_s2)`` on the strokes' axis (``predict_for``). One row per
    stroke, label and signal, with the stroke's racket, location and speed.

    Parameters
    ----------
    strokes : StrokeSet
        The strokes; only the used ones are compared.
    predictions : mapping
        Label -> ``(grip_m_s2, wrist_m_s2)``, each (n_strokes, n_t) in m/s^2, one row for
        every stroke of ``strokes``.

    Returns
    -------
    pandas.DataFrame
        Columns ``stroke``, ``racket``, ``method`` (the label), ``signal``, the metrics of
        :func:`waveform_metrics`, and ``x_mm``, ``y_mm`` (mm) and ``speed_m_s`` (m/s); empty
        without predictions.
    """
    used = strokes.used
    table = strokes.table.loc[used]
    frames = []
    for label, (grip, wrist) in predictions.items():
        for signal, measured, predicted in (("grip", strokes.grip_m_s2, grip),
                                            ("wrist", strokes.wrist_m_s2, wrist)):
            metrics = waveform_metrics(strokes.t_s, measured[used], np.asarray(predicted)[used])
            metrics.insert(0, "stroke", table.index.to_numpy())
            metrics.insert(1, "racket", strokes.racket)
            metrics.insert(2, "method", label)
            metrics.insert(3, "signal", signal)
            for column in ("x_mm", "y_mm", "speed_m_s"):
                metrics[column] = table[column].to_numpy(float)
            frames.append(metrics)
    if not frames:
        return pd.DataFrame()
    return pd.concat(frames, ignore_index=True)


def compare_methods(strokes: StrokeSet, predictor, *, methods=METHODS,
                    align: bool = True) -> pd.DataFrame:
    """``compare_strokes`` for the predictor at its knobs with each of ``methods`` (kawazoe
    and convolution).

    Strokes the predictor cannot answer are rejected first (``outside_model``); with
    ``align``, each impact time is refined on the predicted grip pulse of the *last* method
    (``convolution`` by default, the exact modal response), once for all methods, so that
    the methods are compared on the same windows.

    Parameters
    ----------
    strokes : StrokeSet
        The session's strokes.
    predictor : predict.Predictor
        The predictor, at its knobs.
    methods : sequence of str, optional
        The methods compared (default the modal methods, ``("kawazoe", "convolution")``).
    align : bool, optional
        Refine the impact times first (default True).

    Returns
    -------
    pandas.DataFrame
        As :func:`compare_strokes`, the method's name as the label.
    """
    predictors = {m: predictor.with_method(m) for m in methods}
    strokes = reject_uncovered(strokes, predictor)
    if align and strokes.n_used:
        used = strokes.select(strokes.used)
        grip, _ = predict_for(used, predictors[methods[-1]])
        t_new = strokes.table["t_impact_s"].to_numpy(float).copy()
        t_new[strokes.used] = align_to_prediction(used, grip).table["t_impact_s"].to_numpy()
        strokes = strokes.with_impact_times(t_new)
    return compare_strokes(strokes, {m: predict_for(strokes, p) for m, p in predictors.items()})


def aggregate(metrics: pd.DataFrame, by=("racket", "method", "signal")) -> pd.DataFrame:
    """Per group: number of strokes, median and mean NRMSE, median correlation, median and
    median absolute peak-to-peak error (relative), median and median absolute first-peak
    timing error.

    Parameters
    ----------
    metrics : pandas.DataFrame
        Long-form metrics (:func:`compare_strokes`).
    by : sequence of str, optional
        The columns grouped by (default racket, method and signal).

    Returns
    -------
    pandas.DataFrame
        One row a group: the ``by`` columns, ``n_strokes``, ``nrmse_median``, ``nrmse_mean``,
        ``corr_median``, ``pp_error_rel_median``, ``abs_pp_error_rel_median``,
        ``t_peak_error_median_s`` and ``abs_t_peak_error_median_s`` (s); empty for empty
        metrics.
    """
    if metrics.empty:
        return pd.DataFrame()
    work = metrics.assign(abs_pp_error_rel=metrics["pp_error_rel"].abs(),
                          abs_t_peak_error_s=metrics["t_peak_error_s"].abs())
    grouped = work.groupby(list(by), sort=True)
    out = grouped.agg(
        n_strokes=("stroke", "size"),
        nrmse_median=("nrmse", "median"), nrmse_mean=("nrmse", "mean"),
        corr_median=("corr", "median"),
        pp_error_rel_median=("pp_error_rel", "median"),
        abs_pp_error_rel_median=("abs_pp_error_rel", "median"),
        t_peak_error_median_s=("t_peak_error_s", "median"),
        abs_t_peak_error_median_s=("abs_t_peak_error_s", "median"),
    )
    return out.reset_index()


def face_map(metrics: pd.DataFrame, *, x_edges_mm=None, y_edges_mm=None,
             by=("racket", "method", "signal")) -> pd.DataFrame:
    """``aggregate`` over cells of the face: bins along x and across y (millimetres).

    Default bins: 40 mm along the face between the extreme impacts, and three across
    (y < -30, -30 to 30, > 30 mm). Adds the cell centres ``x_mm`` and ``y_mm``.

    Parameters
    ----------
    metrics : pandas.DataFrame
        Long-form metrics (:func:`compare_strokes`), with ``x_mm`` and ``y_mm``.
    x_edges_mm, y_edges_mm : array_like, optional
        The cells' edges along x (mm from the butt) and across y (mm), increasing; impacts
        beyond the outer edges count in the outer cells. None: the default bins.
    by : sequence of str, optional
        The columns grouped by besides the cell.

    Returns
    -------
    pandas.DataFrame
        As :func:`aggregate`, one row a group and cell; a cell open on one side (an infinite
        edge) is placed at its finite edge.
    """
    if metrics.empty:
        return pd.DataFrame()
    if x_edges_mm is None:
        lo = np.floor(metrics["x_mm"].min() / 40.0) * 40.0
        hi = np.ceil(metrics["x_mm"].max() / 40.0) * 40.0
        x_edges_mm = np.arange(lo, max(hi, lo + 40.0) + 1e-9, 40.0)
    if y_edges_mm is None:
        y_edges_mm = [-np.inf, -30.0, 30.0, np.inf]
    x_edges_mm = np.asarray(x_edges_mm, float)
    y_edges_mm = np.asarray(y_edges_mm, float)
    xi = np.clip(np.searchsorted(x_edges_mm, metrics["x_mm"], side="right") - 1, 0,
                 x_edges_mm.size - 2)
    yi = np.clip(np.searchsorted(y_edges_mm, metrics["y_mm"], side="right") - 1, 0,
                 y_edges_mm.size - 2)
    x_c = 0.5 * (x_edges_mm[:-1] + x_edges_mm[1:])
    y_lo, y_hi = y_edges_mm[:-1], y_edges_mm[1:]
    y_c = np.where(np.isfinite(y_lo) & np.isfinite(y_hi), 0.5 * (y_lo + y_hi),
                   np.where(np.isfinite(y_lo), y_lo, y_hi))
    work = metrics.assign(x_cell_mm=x_c[xi], y_cell_mm=y_c[yi])
    out = aggregate(work, by=tuple(by) + ("x_cell_mm", "y_cell_mm"))
    return out.rename(columns={"x_cell_mm": "x_mm", "y_cell_mm": "y_mm"})
