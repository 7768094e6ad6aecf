"""The result's tables and chosen strokes, built from what the numerical packages return.

Pure functions on pandas tables and arrays; the pipeline calls them to assemble a
:class:`wristshock.results.RacketResult`.

Conventions
-----------
- A rejected row keeps its place with a non-empty ``drop_reason``; a used row has ``""``.
- ``predictions`` map ``(method, variant)`` (variant ``"default"`` or ``"fitted"``) to the pair
  ``(grip_m_s2, wrist_m_s2)`` of arrays, one row a used stroke of ``aligned`` in its order
  (``predict.validation.compare.predict_for``); ``aligned`` is the ``StrokeSet`` of the used
  strokes with the fit's impact times.
- Metric names follow ``predict.validation.compare``: the long table has ``stroke``,
  ``method``, ``multipliers``, ``signal`` and ``nrmse``, ``corr``, ``pp_error_rel``,
  ``t_peak_error_s``; the wide one has a column a metric and a signal
  (``nrmse_wrist``, ``pp_err_grip``, ``t_peak_err_wrist_s``...).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from wristshock.results import StrokeWaves

HIT_COLUMNS = ("hit", "t_s", "point", "peak_force_n", "pulse_width_s", "second_peak_n",
               "decay_ratio", "drop_reason", "reasons")
STROKE_COLUMNS = ("stroke", "t_annotated_s", "t_impact_s", "shift_s", "speed_m_s", "x_mm",
                  "y_mm", "grip_pp_m_s2", "wrist_pp_m_s2", "wrist_pp_pred_m_s2", "drop_reason",
                  "drop_detail")
_METRICS = ("nrmse", "corr", "pp_error_rel", "t_peak_error_s")
_WIDE_NAMES = {"pp_error_rel_grip": "pp_err_grip", "pp_error_rel_wrist": "pp_err_wrist",
               "t_peak_error_s_grip": "t_peak_err_grip_s",
               "t_peak_error_s_wrist": "t_peak_err_wrist_s"}


def hit_table(hits: pd.DataFrame | None) -> pd.DataFrame | None:
    """One row a hammer hit with its drop reason: ident's hit table, the columns a reader
    needs (:data:`HIT_COLUMNS`), the ``reasons`` lists as text.

    Parameters
    ----------
    hits : pandas.DataFrame or None
        ident's hit table (``accepted``, ``drop_reason``, ``reasons`` ...); None: no hits.

    Returns
    -------
    pandas.DataFrame or None
        A copy; an accepted hit's ``drop_reason`` is ``""``; None without ``hits``.
    """
    if hits is None:
        return None
    table = hits.copy()
    if "accepted" in table:
        table["drop_reason"] = np.where(table["accepted"].astype(bool), "",
                                        table["drop_reason"].fillna("").astype(str))
    if "reasons" in table:
        table["reasons"] = [", ".join(r) if isinstance(r, (list, tuple))
                            else ("" if r is None else str(r)) for r in table["reasons"]]
    return table[[c for c in HIT_COLUMNS if c in table.columns]].reset_index(drop=True)


def metrics_wide(long: pd.DataFrame) -> pd.DataFrame:
    """One row a stroke, method and multipliers (default before fitted); a metric column a
    signal.

    Parameters
    ----------
    long : pandas.DataFrame
        The long table of the metrics (module notes), one row a stroke, method, multipliers
        and signal.

    Returns
    -------
    pandas.DataFrame
        ``stroke``, ``method``, ``multipliers`` and a column a metric and signal under the
        wide names (``nrmse_wrist``, ``pp_err_grip``, ``t_peak_err_wrist_s`` ...); sorted by
        method, the default multipliers first.
    """
    wide = long.pivot_table(index=["stroke", "method", "multipliers"], columns="signal",
                            values=list(_METRICS), aggfunc="first")
    wide.columns = [f"{metric}_{signal}" for metric, signal in wide.columns]
    wide = wide.reset_index()
    order = {"default": 0, "fitted": 1}
    wide = wide.sort_values(["method", "multipliers"],
                            key=lambda s: s.map(order) if s.name == "multipliers" else s,
                            kind="stable")
    return wide.rename(columns=_WIDE_NAMES).reset_index(drop=True)


def choose_strokes(table: pd.DataFrame, centre_mm: float, n: int) -> list:
    """Up to ``n`` strokes (index labels of ``table``) to draw: the one nearest the face
    centre, then the farthest towards the tip and towards the throat (Kawazoe's Fig. 3
    shows one stroke; several show the spread).

    Parameters
    ----------
    table : pandas.DataFrame
        The candidate strokes, with ``x_mm`` and ``y_mm``.
    centre_mm : float
        The face centre, mm from the butt.
    n : int
        The most strokes to choose.

    Returns
    -------
    list
        Index labels, each once; nearest to the centre by ``|x - centre_mm| + |y|`` (mm).
    """
    if table.empty or n <= 0:
        return []
    d = table["x_mm"] - centre_mm
    chosen = [(d.abs() + table["y_mm"].abs()).idxmin()]
    for candidate in (d.idxmax(), d.idxmin()):
        if candidate not in chosen:
            chosen.append(candidate)
    return chosen[:n]


def stroke_waves(aligned, predictions: Mapping[tuple[str, str], tuple], chosen: list,
                 primary: str) -> tuple[StrokeWaves, ...]:
    """The ``chosen`` strokes of ``aligned``, measured, with every prediction of the
    ``primary`` method and the fitted prediction of every other.

    Parameters
    ----------
    aligned : predict.validation.StrokeSet
        The used strokes with the fit's impact times (module notes).
    predictions : mapping
        ``(method, variant)`` -> ``(grip_m_s2, wrist_m_s2)``, one row a stroke of ``aligned``.
    chosen : list
        Index labels of ``aligned.table`` (:func:`choose_strokes`).
    primary : str
        The primary method.

    Returns
    -------
    tuple of StrokeWaves
        One a chosen stroke, its predictions labelled ``"<method>, <variant>"`` on the
        measured time axis (s).
    """
    index = list(aligned.table.index)
    out = []
    for stroke in chosen:
        i = index.index(stroke)
        row = aligned.table.loc[stroke]
        predicted = {f"{method}, {variant}": (aligned.t_s, grip[i], wrist[i])
                     for (method, variant), (grip, wrist) in predictions.items()
                     if variant == "fitted" or method == primary}
        out.append(StrokeWaves(
            label=f"stroke {stroke}", t_s=aligned.t_s, grip_m_s2=aligned.grip_m_s2[i],
            wrist_m_s2=aligned.wrist_m_s2[i], predicted=predicted,
            speed_m_s=float(row["speed_m_s"]), x_mm=float(row["x_mm"]), y_mm=float(row["y_mm"]),
            stroke=stroke))
    return tuple(out)


def stroke_table(fit_strokes: pd.DataFrame, fitted_wrist_m_s2: np.ndarray | None,
                 aligned_index) -> pd.DataFrame:
    """The fit's stroke table (every annotated stroke, ``used``, ``drop_reason``) with the
    predicted wrist peak-to-peak of each used stroke (``fitted_wrist_m_s2``: one row a stroke
    of ``aligned_index``), the columns of :data:`STROKE_COLUMNS` that exist.

    Parameters
    ----------
    fit_strokes : pandas.DataFrame
        The fit's stroke table, indexed by stroke label.
    fitted_wrist_m_s2 : numpy.ndarray (n_used, n_samples) or None
        The fitted predictor's wrist acceleration of each used stroke, m/s^2; None: no
        ``wrist_pp_pred_m_s2`` column.
    aligned_index : sequence
        The stroke labels of its rows.

    Returns
    -------
    pandas.DataFrame
        One row an annotated stroke; a used stroke's ``drop_reason`` is ``""``, a rejected
        one's ``wrist_pp_pred_m_s2`` NaN.
    """
    table = fit_strokes.reset_index()
    if "stroke" not in table.columns:
        table = table.rename(columns={"index": "stroke"})
    table["drop_reason"] = np.where(table["used"].astype(bool), "",
                                    table["drop_reason"].astype(str))
    if fitted_wrist_m_s2 is not None:
        pp = pd.Series(np.ptp(fitted_wrist_m_s2, axis=1), index=aligned_index)
        table["wrist_pp_pred_m_s2"] = table["stroke"].map(pp)
    return table[[c for c in STROKE_COLUMNS if c in table.columns]]


__all__ = ["HIT_COLUMNS", "STROKE_COLUMNS", "choose_strokes", "hit_table", "metrics_wide",
           "stroke_table", "stroke_waves"]
