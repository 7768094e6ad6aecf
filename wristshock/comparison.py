"""The rackets compared with each other and with the paper (Kawazoe), from sweeps and fits.

The paper concludes that the racket with active piezoelectric fibres (IS-10) has a higher
coefficient of restitution and more rebound power over the whole string face, but is not
more effective against the shock at the handle and the wrist than the passive rackets. This
module tests those three claims on a set of rackets, each given as a :class:`RacketData`
(first mode, fitted hand-held multiplier, face sweep, used strokes), and states the
verdicts in words; it also matches identified modes to the paper's Tables 2 and 3 and says
how well each racket's prediction follows its measured strokes.

Conventions
-----------
- "Over the whole face" is tested along the long axis (y = 0), in millimetres from each
  racket's face centre (the faces differ in place and size), on the part of the axis that
  every sweep covers, on a 1 mm grid from -150 to +150 mm; the centreline of a sweep is
  linearly interpolated and NaN outside it.
- Wrist shock is ranked by the predicted wrist peak-to-peak averaged over the swept face
  and by the measured wrist peak-to-peak per unit impact speed (median over the used
  strokes, (m/s^2)/(m/s)); two rackets within :data:`TIE_TOLERANCE` of each other are on a par.
- A median wrist correlation below :data:`POOR_CORRELATION` means the predicted wrist
  waveform does not follow the measured one; the verdicts then warn that the predicted
  ranking rests on the paper's wrist model.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from wristshock.report import format_number as _fmt
from wristshock.results import RacketResult

#: the paper's Tables 2 and 3: free-free modes of the three rackets
PAPER_MODES = {
    "IS-10": {"f_hz": [205.0, 400.0, 493.0, 532.0], "zeta": [0.014, 0.012, 0.003, 0.013]},
    "TSL": {"f_hz": [200.0, 474.0, 557.0, 581.0], "zeta": [0.011, 0.011, 0.005, 0.004]},
    "EOS120A": {"f_hz": [137.0, 322.0, 391.0, 605.0], "zeta": [0.008, 0.013, 0.006, 0.002]},
}
PAPER_CONCLUSION = (
    "The paper concludes that the racket with active piezoelectric fibres (IS-10) gives a "
    "higher coefficient of restitution and more rebound power over the whole string face, but "
    "is not more effective against the shock vibrations at the handle and the wrist than the "
    "conventional passive rackets (TSL, EOS120A)."
)
ACTIVE_RACKET = "IS-10"
TIE_TOLERANCE = 0.05     # two rackets within 5 % on a comfort figure are called on a par
POOR_CORRELATION = 0.5   # a median wrist correlation below this: the prediction does not follow
PAPER_MATCH_RTOL = 0.10  # a paper mode is "the same" within 10 % in frequency
_SWEEP_QUANTITIES = ("cor", "rebound_power", "wrist_pp_m_s2")
_AXIS_DX_MM = np.linspace(-150, 150, 301)


@dataclass(frozen=True)
class RacketData:
    """The numbers of one racket that the comparison reads.

    ``sweep``: SWEEP.csv columns (at least ``x_mm``, ``y_mm`` and some of ``cor``,
    ``rebound_power``, ``wrist_pp_m_s2``), or None. ``used_strokes``: the used strokes with
    the measured ``wrist_pp_m_s2`` (and ``grip_pp_m_s2``) and ``speed_m_s``, or None.
    ``wrist_corr``: the median correlation of the fitted prediction with the measured wrist
    signal (NaN when unknown).
    """

    racket: str
    f1_hz: float = math.nan
    zeta1: float = math.nan
    hand_held_multiplier: float = math.nan
    sweep: pd.DataFrame | None = None
    face_centre_mm: float | None = None
    used_strokes: pd.DataFrame | None = None
    wrist_corr: float = math.nan

    @classmethod
    def of(cls, r: RacketResult) -> RacketData:
        """The comparison's view of a pipeline result.

        Parameters
        ----------
        r : RacketResult
            One racket's results.

        Returns
        -------
        RacketData
            The first mode of the model (NaN without modes), the fit's hand-held multiplier
            (NaN without a fit), the sweep, the face centre, the used strokes and the median
            wrist correlation of the primary fitted method (NaN without metrics).
        """
        fitted = r.primary_fitted_metrics
        corr = (float(np.nanmedian(fitted["corr_wrist"]))
                if len(fitted) and "corr_wrist" in fitted else math.nan)
        fit = r.fit
        return cls(racket=r.racket,
                   f1_hz=float(r.model.f_hz[0]) if r.model.n_modes else math.nan,
                   zeta1=float(r.model.zeta[0]) if r.model.n_modes else math.nan,
                   hand_held_multiplier=(fit.hand_held_multiplier.value
                                         if fit and fit.hand_held_multiplier else math.nan),
                   sweep=r.sweep, face_centre_mm=r.face_centre_mm,
                   used_strokes=r.used_strokes, wrist_corr=corr)

    def has_line(self, quantity: str) -> bool:
        """Whether the sweep gives ``quantity`` along the long axis.

        Parameters
        ----------
        quantity : str
            A sweep column, e.g. ``"cor"`` or ``"wrist_pp_m_s2"``.

        Returns
        -------
        bool
            True when there is a sweep that is not empty, has the column, and the face centre
            is known.
        """
        return (self.sweep is not None and not self.sweep.empty and quantity in self.sweep
                and self.face_centre_mm is not None)


def centreline(sweep: pd.DataFrame, centre_mm: float, quantity: str,
               dx_mm: np.ndarray) -> np.ndarray:
    """``quantity`` of ``sweep`` along its long axis (y = 0) at ``dx_mm`` from the face centre,
    linearly interpolated; NaN outside the swept line (or everywhere when it has < 2 points).

    Parameters
    ----------
    sweep : pandas.DataFrame
        SWEEP.csv columns: ``x_mm``, ``quantity`` and ``y_mm`` (without ``y_mm`` every row is
        taken as on the axis).
    centre_mm : float
        The face centre, mm from the butt.
    quantity : str
        The column to read.
    dx_mm : numpy.ndarray
        Places along the axis, mm from the face centre (towards the tip positive).

    Returns
    -------
    numpy.ndarray
        ``quantity`` at ``dx_mm``, of its shape; NaN everywhere when the column is missing.
    """
    line = sweep[np.isclose(sweep["y_mm"], 0.0)] if "y_mm" in sweep else sweep
    line = line.sort_values("x_mm")
    if len(line) < 2 or quantity not in line:
        return np.full(np.shape(dx_mm), math.nan)
    x = line["x_mm"].to_numpy(float) - centre_mm
    return np.interp(dx_mm, x, line[quantity].to_numpy(float), left=math.nan, right=math.nan)


def comparison_table(rackets: Sequence[RacketData]) -> pd.DataFrame:
    """One row a racket: the figures that the paper's conclusion is about.

    Columns: ``racket``, ``f1_hz``, ``zeta1``, ``alpha_hh`` (fitted hand-held multiplier),
    ``<q>_face_mean`` and ``<q>_centre`` for q in cor, rebound_power, wrist_pp_m_s2 (the
    swept face's mean and the value at the face centre), ``measured_wrist_pp_per_speed`` and
    ``measured_grip_pp_per_speed`` (medians over the used strokes).

    Parameters
    ----------
    rackets : sequence of RacketData
        The rackets, in the table's order.

    Returns
    -------
    pandas.DataFrame
        One row a racket; a figure its data cannot give is missing (NaN). The peak-to-peaks
        in m/s^2 (metres per second squared), per speed in (m/s^2)/(m/s), frequency in Hz.
    """
    rows = []
    for r in rackets:
        row: dict = {"racket": r.racket, "f1_hz": r.f1_hz, "zeta1": r.zeta1,
                     "alpha_hh": r.hand_held_multiplier}
        sw = r.sweep
        if sw is not None and not sw.empty:
            for q in _SWEEP_QUANTITIES:
                if q in sw:
                    row[f"{q}_face_mean"] = float(sw[q].mean())
                    if r.face_centre_mm is not None:
                        row[f"{q}_centre"] = float(
                            centreline(sw, r.face_centre_mm, q, np.array([0.0]))[0])
        s = r.used_strokes
        if s is not None and len(s) and {"wrist_pp_m_s2", "speed_m_s"} <= set(s.columns):
            speed = s["speed_m_s"].to_numpy(float)
            row["measured_wrist_pp_per_speed"] = float(
                np.median(s["wrist_pp_m_s2"].to_numpy(float) / speed))
            if "grip_pp_m_s2" in s:
                row["measured_grip_pp_per_speed"] = float(
                    np.median(s["grip_pp_m_s2"].to_numpy(float) / speed))
        rows.append(row)
    return pd.DataFrame(rows)


def fraction_above(first: RacketData, others: Sequence[RacketData],
                   quantity: str) -> float | None:
    """The fraction of the long axis (the part every sweep covers) where ``first`` has more
    ``quantity`` than every racket of ``others``; None when a sweep lacks it or fewer than
    three points of the axis are covered by all.

    Parameters
    ----------
    first : RacketData
        The racket tested (IS-10 in the comparison).
    others : sequence of RacketData
        The rackets it is compared with.
    quantity : str
        A sweep column, e.g. ``"cor"`` or ``"rebound_power"``.

    Returns
    -------
    float or None
        The fraction, 0 to 1, of the covered points of the 1 mm grid (module notes).
    """
    every = [first, *others]
    if not all(r.has_line(quantity) for r in every):
        return None
    lines = np.array([centreline(r.sweep, r.face_centre_mm, quantity, _AXIS_DX_MM)
                      for r in every])
    covered = np.all(np.isfinite(lines), axis=0)
    if covered.sum() < 3:
        return None
    lines = lines[:, covered]
    return float(np.mean(lines[0] > lines[1:].max(axis=0)))


def _face_claim(frac: float, words: str) -> str:
    if frac >= 0.999:
        verdict = f"supported: IS-10 has the highest {words} at every compared point of the long axis"
    elif frac >= 0.5:
        verdict = (f"partly supported: IS-10 has the highest {words} at {frac:.0%} of the compared "
                   "points of the long axis, not everywhere")
    else:
        verdict = (f"not supported: IS-10 has the highest {words} at only {frac:.0%} of the "
                   "compared points of the long axis")
    return f"Higher {words} over the face: {verdict} (predicted from the identified models)."


def _shock_claim(values: pd.Series, words: str, unit: str) -> str:
    """The claim on one shock measure, each value with its ``unit``."""
    active = values[ACTIVE_RACKET]
    passive = values.drop(ACTIVE_RACKET)
    rank = int((values < active).sum()) + 1
    best = values.idxmin()
    ratio = active / passive.min()
    if abs(ratio - 1.0) <= TIE_TOLERANCE:
        return (f"IS-10 is on a par with the best passive racket on {words} "
                f"({_fmt(active, 4)} against {_fmt(passive.min(), 4)} {unit}, "
                f"ratio {ratio:.2f}, within {TIE_TOLERANCE:.0%}): consistent with the paper, "
                "the active racket is not more effective against the wrist shock.")
    if rank == 1:
        return (f"IS-10 has the least {words} ({_fmt(active, 4)} {unit} against the best "
                f"passive racket's {_fmt(passive.min(), 4)} {unit}): on this measure these data "
                "do not support 'not so effective on the shock'.")
    return (f"IS-10 ranks {rank} of {len(values)} on {words} ({_fmt(active, 4)} {unit}; "
            f"{best} has the least, {_fmt(values[best], 4)} {unit}; ratio to the best passive "
            f"racket {ratio:.2f}): consistent with the paper, the active racket is not more "
            "effective against the wrist shock.")


def conclusion_statements(rackets: Sequence[RacketData],
                          table: pd.DataFrame | None = None) -> list[str]:
    """The paper's conclusion about IS-10 tested on these rackets, one sentence a claim.

    Three claims: higher COR over the whole face, more rebound power over the whole face
    (:func:`fraction_above` along the long axis), and no less wrist shock than the passive
    rackets (predicted over the face, measured per unit speed); then a caution for each
    racket whose predicted wrist waveform does not follow the measured one. ``table`` is
    :func:`comparison_table` of ``rackets`` (computed when not given).

    Parameters
    ----------
    rackets : sequence of RacketData
        The rackets compared; IS-10 and at least one other are needed.
    table : pandas.DataFrame, optional
        Their :func:`comparison_table`.

    Returns
    -------
    list of str
        The sentences; a claim the data cannot test is left out. Without IS-10 and another
        racket, one sentence that says so.
    """
    table = comparison_table(rackets) if table is None else table
    ids = [r.racket for r in rackets]
    if ACTIVE_RACKET not in ids or len(ids) < 2:
        return [("The comparison needs IS-10 and at least one other racket; these data do "
                 "not have them.")]
    active = next(r for r in rackets if r.racket == ACTIVE_RACKET)
    others = [r for r in rackets if r.racket != ACTIVE_RACKET]
    statements = []
    for q, words in (("cor", "coefficient of restitution"), ("rebound_power", "rebound power")):
        frac = fraction_above(active, others, q)
        if frac is not None:
            statements.append(_face_claim(frac, words))
    rows = table.set_index("racket")
    for column, words, unit in (
            ("wrist_pp_m_s2_face_mean", "predicted wrist peak-to-peak over the face", "m/s^2"),
            ("measured_wrist_pp_per_speed", "measured wrist peak-to-peak per unit speed",
             "(m/s^2)/(m/s)")):
        if column in rows and np.isfinite(rows[column]).all():
            statements.append(_shock_claim(rows[column], words, unit))
    poor = [r.racket for r in rackets if r.wrist_corr < POOR_CORRELATION]
    if poor:
        statements.append(
            f"Caution: for {', '.join(poor)} the predicted wrist waveform does not follow the "
            "measured one (median correlation below 0.5, see the metrics), so the predicted "
            "wrist ranking rests on the paper's wrist model rather than on these measurements; "
            "the measured ranking is what these data say.")
    return statements


def prediction_statements(r: RacketResult) -> str | None:
    """What the per-stroke metrics of the primary fitted method say about one racket, in
    words: the median NRMSE and correlation of the grip and the wrist, and whether the
    predicted waveform follows the measured one (correlation >= 0.8), roughly (>= 0.5) or not.
    None without metrics.

    Parameters
    ----------
    r : RacketResult
        One racket's results.

    Returns
    -------
    str or None
        One sentence, ``"<racket> (<method>, fitted): grip: ...; wrist: ...."``; None also
        when the metrics have neither signal's NRMSE and correlation.
    """
    if r.metrics is None or not len(r.metrics):
        return None
    m = r.primary_fitted_metrics
    parts = []
    for signal in ("grip", "wrist"):
        if f"nrmse_{signal}" not in m or f"corr_{signal}" not in m:
            continue
        nrmse = float(np.nanmedian(m[f"nrmse_{signal}"]))
        corr = float(np.nanmedian(m[f"corr_{signal}"]))
        verdict = ("follows the measurement" if corr >= 0.8 else
                   "follows it roughly" if corr >= POOR_CORRELATION
                   else "does not follow the measurement")
        parts.append(f"{signal}: median NRMSE {_fmt(nrmse)}, correlation {_fmt(corr)}, the "
                     f"predicted waveform {verdict}")
    if not parts:
        return None
    return f"{r.racket} ({r.method}, fitted): " + "; ".join(parts) + "."


def match_paper_modes(racket: str, f_hz: np.ndarray,
                      paper: Mapping[str, Mapping] = PAPER_MODES) -> tuple[list, list] | None:
    """For each identified frequency, the paper's mode nearest in frequency, if within
    :data:`PAPER_MATCH_RTOL`: ``(paper_f_hz, paper_zeta)`` lists (NaN where none is close),
    matched by frequency, not by shape. None when the paper has no such racket.

    Parameters
    ----------
    racket : str
        The racket's id, a key of ``paper``.
    f_hz : numpy.ndarray
        The identified natural frequencies, Hz.
    paper : mapping, optional
        Racket id -> ``{"f_hz": [...], "zeta": [...]}``; default :data:`PAPER_MODES`.

    Returns
    -------
    tuple of (list of float, list of float) or None
        The paper's frequencies (Hz) and damping ratios, one each a frequency of ``f_hz``;
        None also when ``f_hz`` is empty. Two identified modes may match the same paper mode.
    """
    modes = paper.get(racket)
    if not modes or not len(f_hz):
        return None
    f_paper = np.asarray(modes["f_hz"], float)
    out_f, out_z = [], []
    for f in np.asarray(f_hz, float):
        k = int(np.argmin(np.abs(f_paper - f)))
        close = abs(f_paper[k] - f) <= PAPER_MATCH_RTOL * f
        out_f.append(float(f_paper[k]) if close else math.nan)
        out_z.append(float(modes["zeta"][k]) if close else math.nan)
    return out_f, out_z


__all__ = ["ACTIVE_RACKET", "PAPER_CONCLUSION", "PAPER_MODES", "POOR_CORRELATION",
           "TIE_TOLERANCE", "RacketData", "centreline", "comparison_table",
           "conclusion_statements", "fraction_above", "match_paper_modes",
           "prediction_statements"]
