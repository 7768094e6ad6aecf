"""The pipeline's results for one racket: what the report, the comparison and scripts read.

:class:`RacketResult` is everything known about one racket after ``wristshock.pipeline``
has run its hammer test and its stroke session: the modal model, the hit and stroke tables
(rejected rows kept, with ``drop_reason``), the fits of the damping multipliers, the
per-stroke metrics, the drawn waveforms, the axis profile and the face sweep.

Conventions
-----------
- A row is rejected when its ``drop_reason`` is a non-empty string (:func:`is_rejected`);
  an empty string, None or NaN means used. Tables keep rejected rows.
- A fit is read by the report only as a :class:`FitSummary`, built in one place,
  :meth:`FitSummary.from_fit`, from the FIT.json form of the fit (``FitResult.to_dict()``)
  and its cost profile. Each fitted quantity is a ``predict.validation.Estimate``: value,
  95 % interval (None when not bootstrapped) and whether it was fitted or held at its start
  value.
- Units in the names (``x_mm``, ``speed_m_s``, ``wrist_pp_m_s2``); millimetres from the butt
  along the long axis (x) and from the axis across the face (y).

Nothing here computes physics; derived values (the face centre, the used strokes, the
primary fit) are properties.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

if TYPE_CHECKING:  # the types only; importing them here would load ident and predict early
    from ident import ModalModel
    from predict import Predictor, Racket, SweetSpots
    from predict.validation import Estimate

def fit_parameters() -> tuple[str, ...]:
    """The fitted quantities under their FIT.json keys (``predict.validation.result``'s, the
    knobs' order); imported on first use, so that importing this module loads no predictor."""
    from predict.validation.result import FIT_KEY_OF

    return tuple(FIT_KEY_OF.values())


def is_rejected(reason: object) -> bool:
    """True when ``reason`` (a ``drop_reason`` cell) says the row was rejected.

    Parameters
    ----------
    reason : object
        The cell: a non-empty string rejects; an empty string, None or NaN does not.

    Returns
    -------
    bool
    """
    if reason is None or (isinstance(reason, float) and math.isnan(reason)):
        return False
    return str(reason) != ""


def rejected_mask(frame: pd.DataFrame, column: str = "drop_reason") -> np.ndarray:
    """One bool a row of ``frame``: rejected (all False when there is no ``column``).

    Parameters
    ----------
    frame : pandas.DataFrame
        A hit or stroke table.
    column : str, optional
        The column of the reasons (default ``drop_reason``).

    Returns
    -------
    numpy.ndarray of bool (n_rows,)
        True where :func:`is_rejected`.
    """
    if column not in frame.columns:
        return np.zeros(len(frame), bool)
    return np.array([is_rejected(r) for r in frame[column]], bool)


def reason_counts(frame: pd.DataFrame | None, column: str = "drop_reason") -> dict[str, int]:
    """How many rows of ``frame`` were rejected for each reason, most frequent first.

    Parameters
    ----------
    frame : pandas.DataFrame or None
        A hit or stroke table; None: no table.
    column : str, optional
        The column of the reasons (default ``drop_reason``).

    Returns
    -------
    dict of str to int
        Reason -> number of rows; empty when nothing was rejected, or without a table or the
        column.
    """
    if frame is None or column not in frame.columns:
        return {}
    reasons = [str(r) for r in frame[column] if is_rejected(r)]
    if not reasons:
        return {}
    return {str(k): int(v) for k, v in pd.Series(reasons, dtype=object).value_counts().items()}


# ------------------------------------------------------------------------------ fits
def estimate(entry: object) -> Estimate | None:
    """A FIT.json entry ``{"value", "ci95", "fitted"}`` as a ``predict.validation.Estimate``
    (a bare number: fitted, no interval); None when it holds no finite value.

    Parameters
    ----------
    entry : mapping or float or None
        The entry of one parameter; a mapping without ``fitted`` counts as fitted.

    Returns
    -------
    predict.validation.Estimate or None
    """
    from predict.validation import Estimate

    if isinstance(entry, Mapping):
        value, ci, fitted = entry.get("value"), entry.get("ci95"), bool(entry.get("fitted", True))
    else:
        value, ci, fitted = entry, None, True
    if value is None or not math.isfinite(float(value)):
        return None
    return Estimate(float(value), None if ci is None else (float(ci[0]), float(ci[1])), fitted)


def ci95_or_nan(est: Estimate) -> tuple[float, float]:
    """The interval of ``est``, NaN at both ends when it has none.

    Parameters
    ----------
    est : predict.validation.Estimate

    Returns
    -------
    tuple of (float, float)
        The 95 % interval (low, high), in the estimate's unit.
    """
    return est.ci95 if est.ci95 is not None else (math.nan, math.nan)


@dataclass(frozen=True)
class FitSummary:
    """What the report shows of one fit of the damping multipliers (one predictor method).

    ``estimates``: parameter name (of :func:`fit_parameters`) -> ``Estimate``, only
    those the fit reports. ``defaults``: the predictor's defaults of the same names.
    ``nrmse``: ``{"fitted": {"grip", "wrist", ...}, "default": {...}}``, mean per-stroke NRMSE.
    ``profile``: the cost against the total damping multiplier (``total_multiplier``,
    ``grip_cost``, ``wrist_cost``), None when not kept. ``settings`` and ``provenance``:
    the fit's own records (None when absent), shown under Provenance.
    """

    method: str
    estimates: Mapping[str, Estimate]
    defaults: Mapping[str, float] = field(default_factory=dict)
    ci95_method: str = ""
    nrmse: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    n_used: int | None = None
    n_annotated: int | None = None
    profile: pd.DataFrame | None = None
    settings: Mapping | None = None
    provenance: Mapping | None = None

    def __post_init__(self) -> None:
        unknown = sorted(set(self.estimates) - set(fit_parameters()))
        if unknown:
            raise ValueError(f"FitSummary.estimates: unknown parameters {unknown}; "
                             f"known are {list(fit_parameters())}")

    @classmethod
    def from_dict(cls, data: Mapping, profile: pd.DataFrame | None = None) -> FitSummary:
        """From the FIT.json form of a fit (``FitResult.to_dict()`` or a FIT.json file).

        Parameters
        ----------
        data : mapping
            The FIT.json form; keys it lacks leave their fields at the defaults, an
            entry without a finite value is left out of ``estimates``.
        profile : pandas.DataFrame, optional
            The fit's cost profile (FIT.json does not hold it); None: not kept.

        Returns
        -------
        FitSummary
        """
        strokes = data.get("strokes") or {}
        return cls(
            method=str(data.get("method", "")),
            estimates={k: e for k in fit_parameters() if k in data
                       and (e := estimate(data[k])) is not None},
            defaults=dict(data.get("default") or {}),
            ci95_method=str(data.get("ci95_method") or ""),
            nrmse=data.get("nrmse") or {},
            n_used=strokes.get("n_used"), n_annotated=strokes.get("n_annotated"),
            profile=profile, settings=data.get("settings"), provenance=data.get("provenance"))

    @classmethod
    def from_fit(cls, fit) -> FitSummary:
        """From a ``predict.validation.FitResult``: the one place where the application
        reads a fit object (through its FIT.json form, whose format is stable).

        Parameters
        ----------
        fit : predict.validation.FitResult
            The fit; its ``profile``, when it has one, is kept.

        Returns
        -------
        FitSummary
        """
        return cls.from_dict(fit.to_dict(), profile=getattr(fit, "profile", None))

    @property
    def hand_held_multiplier(self) -> Estimate | None:
        return self.estimates.get("hand_held_multiplier")

    @property
    def wrist_multiplier(self) -> Estimate | None:
        return self.estimates.get("wrist_multiplier")


# ------------------------------------------------------------------------------ figures' data
@dataclass(frozen=True)
class StrokeWaves:
    """Measured and predicted waveforms of one stroke, for the Figure-3 analogue.

    ``predicted`` maps a label (``"kawazoe, fitted"``, ``"convolution, default"`` ...) to
    ``(t_s, grip_m_s2, wrist_m_s2)`` arrays; the measured arrays share ``t_s``. Times are
    from the (refined) impact.
    """

    label: str
    t_s: np.ndarray
    grip_m_s2: np.ndarray
    wrist_m_s2: np.ndarray
    predicted: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray]]
    speed_m_s: float = math.nan
    x_mm: float = math.nan
    y_mm: float = 0.0
    stroke: object = None  # the stroke's label in the stroke table


@dataclass(frozen=True)
class Profile:
    """Predicted wrist peak-to-peak along the face's long axis (y = 0), the Figure-5 analogue.

    ``pp[label]``: one value (m/s^2) per impact location of ``x_mm``, the label e.g.
    ``"kawazoe, fitted"`` (the predictor with the fitted knobs and, with a fit, the wrist's
    transmission phase); ``gains[label]``: the fitted wrist gain (the scale between the
    predictor's wrist and the measured wrist sensor; 1 when not fitted).
    """

    speed_m_s: float
    x_mm: np.ndarray
    pp: Mapping[str, np.ndarray]
    gains: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class RecordingInfo:
    """What a reader of the report wants to know about one input recording."""

    recording: str          # its role: "hammer test" or "strokes"
    file: str
    kind: str
    racket: str
    fs_hz: float
    duration_s: float
    channels: str
    points: int
    synthetic: bool
    created: str = ""

    @classmethod
    def of(cls, rec, role: str) -> RecordingInfo:
        """From a ``recordings.Recording``.

        Parameters
        ----------
        rec : recordings.Recording
            The recording read.
        role : str
            What it is in the run: ``"hammer test"`` or ``"strokes"``.

        Returns
        -------
        RecordingInfo
            Its file's name, kind, racket, rate (Hz), duration (s), the sensors (topics
            without ``/daq/``), the number of points, whether synthetic, when created.
        """
        session = getattr(rec, "session", {}) or {}
        return cls(recording=role, file=Path(rec.path).name, kind=rec.kind,
                   racket=rec.racket_id, fs_hz=float(rec.fs_hz),
                   duration_s=float(rec.duration_s),
                   channels=", ".join(t.removeprefix("/daq/") for t in rec.sensor_topics),
                   points=len(rec.points or {}), synthetic=bool(rec.synthetic),
                   created=str(session.get("created", "")))


# ------------------------------------------------------------------------------ validation
@dataclass(frozen=True)
class AxisPeaks:
    """Predicted peak-to-peak along the face's long axis (y = 0), per signal and method.

    ``pp[signal][label]``: one value (m/s^2) per impact location of ``x_mm``, at
    ``speed_m_s``; the label names the method (``"handarm"``, ``"kawazoe"``), each with the
    knobs (and hand-arm models) fitted on all the strokes.
    """

    speed_m_s: float
    x_mm: np.ndarray
    pp: Mapping[str, Mapping[str, np.ndarray]]


@dataclass(frozen=True)
class ValidationSummary:
    """The held-out validation of one racket as the report reads it.

    ``data``: the VALIDATION.json form (``wristshock-validation/1``: ``methods`` -> signal ->
    ``nrmse``, ``corr``, ``pp_ratio``, ``pp_spearman``, ``nrmse_in_sample``; ``floor``;
    ``default_method``), built from a ``ValidationResult`` or read from a file, so that the
    report reads one form. ``strokes``: the held-out scores, one row a method, stroke and
    signal (``method``, ``fold``, ``stroke``, ``signal``, ``nrmse``, ``corr``,
    ``pp_predicted_m_s2``, ``pp_measured_m_s2``) with the stroke's ``x_mm``, ``y_mm`` and
    ``speed_m_s``; None when only the file was given (it holds no per-stroke rows).
    ``axis``: the fitted methods' peak-to-peak along the long axis; ``sweep``: the face sweep
    (SWEEP.csv columns) with ``wrist_pp_m_s2`` (and ``elbow_pp_m_s2``) of the default
    method, for the rackets' comparison; ``source``: where ``data`` came from.
    """

    data: Mapping
    strokes: pd.DataFrame | None = None
    axis: AxisPeaks | None = None
    sweep: pd.DataFrame | None = None
    source: str = ""
    #: method -> ``predict.validation.crossval.HeldOutWaves`` of the default method and the
    #: paper's (every used stroke held out); empty when only the file was given
    waves: Mapping = field(default_factory=dict)

    def __post_init__(self) -> None:
        missing = [k for k in ("methods", "floor", "default_method") if k not in self.data]
        if missing:
            raise ValueError(f"ValidationSummary.data ({self.source or 'VALIDATION.json'}) "
                             f"lacks {missing}; a wristshock-validation/1 file has them")

    @property
    def default_method(self) -> str:
        return str(self.data["default_method"])

    @property
    def methods(self) -> Mapping[str, Mapping[str, Mapping[str, float]]]:
        return self.data["methods"]

    @property
    def floor(self) -> Mapping[str, Mapping[str, float]]:
        return self.data["floor"]

    @property
    def folds(self) -> int:
        return int(self.data.get("folds") or 0)


# ------------------------------------------------------------------------------ a player
#: the source of a player's view in a leave-one-racket-out
LEAVE_RACKET_OUT = "leave one racket out"

@dataclass(frozen=True, eq=False)
class PlayerView:
    """A racket predicted by a player's substructure (the ``player`` method), as the report
    shows it.

    ``player``: the player's label; ``trained_on``: the rackets whose strokes it was fitted
    on; ``held_out``: True when this racket's strokes were not among them (leave one racket
    out). ``sweep``: the face swept at ``speed_m_s`` (SWEEP.csv columns, ``elbow_pp_m_s2``
    where the player has an elbow); ``spots`` its sweet spots; ``axis``: the long axis
    (y = 0) swept likewise. ``strokes``: one row a measured stroke and signal (``stroke``,
    ``signal``, ``nrmse``, ``pp_measured_m_s2``, ``pp_predicted_m_s2`` at the stroke's own
    speed and place, ``x_mm``, ``y_mm``, ``speed_m_s``), None without strokes. ``figures``:
    method -> signal -> the scored figures (VALIDATION.json's ``methods``); ``hand_held``:
    mode label -> the held racket's ``f_hz``, ``zeta`` (intervals, free-free values,
    ``multiplier``); ``warnings``: what the scoring warned of; ``predictor``: the
    ``predict.Predictor`` of the player method the sweeps come from. ``source``:
    :data:`LEAVE_RACKET_OUT`, or the PLAYER.json the player came from.
    """

    racket: str
    player: str
    trained_on: tuple
    held_out: bool
    speed_m_s: float
    sweep: pd.DataFrame
    spots: SweetSpots
    axis: pd.DataFrame
    strokes: pd.DataFrame | None = None
    figures: Mapping = field(default_factory=dict)
    hand_held: Mapping = field(default_factory=dict)
    warnings: tuple = ()
    predictor: Predictor | None = None
    source: str = ""

    @property
    def left_out(self) -> bool:
        """Whether the view is one of a leave-one-racket-out (``source``), each racket by
        the player fitted on the others."""
        return self.source == LEAVE_RACKET_OUT

    @property
    def label(self) -> str:
        """The method in words: ``player (fitted on TSL, EOS120A)``."""
        on = ", ".join(self.trained_on) if self.trained_on else "its own strokes"
        return f"player ({self.player!r}, fitted on {on}" + (
            f"; {self.racket} held out)" if self.held_out else ")")


# ------------------------------------------------------------------------------ one racket
@dataclass(frozen=True)
class RacketResult:
    """Everything the report shows about one racket (a hammer test and a stroke session).

    ``predictor``: the primary method's predictor (``predict.Predictor``: the racket, the
    model, the method and its knobs), fitted when there were strokes; the sweep, the profile
    and the Figure-4 analogue are its predictions. ``hits``: one row a hammer hit, with
    ``point``, ``t_s``, ``peak_force_n`` and ``drop_reason``. ``strokes``: one row an annotated
    stroke with ``stroke``, ``x_mm``, ``y_mm``, ``speed_m_s``, ``drop_reason``, the measured
    ``grip_pp_m_s2`` and ``wrist_pp_m_s2`` and the predicted ``wrist_pp_pred_m_s2`` where
    known. ``fits``: method -> :class:`FitSummary`, the predictor's method the primary one
    (written to fit.json). ``metrics``: one row a stroke and a predictor variant (``method``,
    ``multipliers`` = default or fitted) with ``nrmse_grip``, ``nrmse_wrist``, ``corr_wrist``,
    ``pp_err_wrist``, ``t_peak_err_wrist_s``... ``sweep``: the SWEEP.csv table; ``spots`` the
    sweet spots on it. ``validation``: the held-out validation (:class:`ValidationSummary`),
    None when it was not run. ``notes``: the warnings of the run. ``timings_s``: step -> seconds.
    ``sweep_method``: the method the sweep, the face maps and the sweet spots come from, in
    words (the one the verdict validates: ``player`` where a player is available, else
    ``handarm`` with a per-session fit, else the fitted modal method); ``sweep_predictor``:
    its ``predict.Predictor`` (the Figure 4 analogue's waveforms). ``player_view``: the racket
    predicted by a player (:class:`PlayerView`), None without one.
    """

    racket: str
    model: ModalModel
    predictor: Predictor | None = None
    hammer_path: Path | None = None
    strokes_path: Path | None = None
    recordings: tuple[RecordingInfo, ...] = ()
    hits: pd.DataFrame | None = None
    strokes: pd.DataFrame | None = None
    fits: Mapping[str, FitSummary] = field(default_factory=dict)
    metrics: pd.DataFrame | None = None
    waveforms: tuple[StrokeWaves, ...] = ()
    profile: Profile | None = None
    sweep: pd.DataFrame | None = None
    spots: SweetSpots | None = None
    validation: ValidationSummary | None = None
    notes: tuple[str, ...] = ()
    timings_s: Mapping[str, float] = field(default_factory=dict)
    sweep_method: str = ""
    sweep_predictor: Predictor | None = None
    player_view: PlayerView | None = None

    @property
    def method(self) -> str:
        """The primary predictor method ("" without a predictor)."""
        return self.predictor.method if self.predictor is not None else ""

    @property
    def racket_spec(self) -> Racket | None:
        """The racket (``predict.Racket``) the predictor is of."""
        return self.predictor.racket if self.predictor is not None else None

    @property
    def fit(self) -> FitSummary | None:
        """The primary method's fit (None without strokes)."""
        if self.method in self.fits:
            return self.fits[self.method]
        return next(iter(self.fits.values()), None)

    @property
    def face_centre_mm(self) -> float | None:
        return None if self.racket_spec is None else float(self.racket_spec.face_centre_mm)

    @property
    def used_strokes(self) -> pd.DataFrame | None:
        """The strokes that were not rejected (None without a stroke table)."""
        if self.strokes is None:
            return None
        return self.strokes[~rejected_mask(self.strokes)]

    @property
    def primary_fitted_metrics(self) -> pd.DataFrame:
        """The per-stroke metrics of the primary method with its fitted multipliers (all
        variants of it when none is fitted)."""
        m = self.metrics if self.metrics is not None else pd.DataFrame()
        method = self.method or (m["method"].iloc[0] if "method" in m and len(m) else None)
        if "method" in m.columns and method:
            m = m[m["method"] == method]
        if "multipliers" in m.columns and (m["multipliers"] == "fitted").any():
            m = m[m["multipliers"] == "fitted"]
        return m


__all__ = ["AxisPeaks", "FitSummary", "PlayerView", "Profile", "RacketResult", "RecordingInfo",
           "StrokeWaves", "ValidationSummary", "ci95_or_nan", "estimate", "fit_parameters",
           "is_rejected", "reason_counts", "rejected_mask"]
