"""What the multiplier fit returns: fitted quantities with intervals, the strokes, FIT.json.

Every fitted quantity is an ``Estimate(value, ci95, fitted)``; ``FitResult.predictor()`` gives
back the fitted ``predict.Predictor``, and ``FitResult.to_dict()`` is FIT.json
(``wristshock-fit/2``, docs/guide/files.md): the hand-held multiplier under the key
``hand_held_multiplier``, each quantity as ``{"value", "ci95", "fitted"}``, and from version 2
the hand-arm transmissions under ``hand_arm`` (null when none was fitted). ``read_fit`` reads
versions 1 and 2; ``fitted_predictor`` makes the predictor a FIT.json describes.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ident.robust import robust_sd
from predict.predictor import KNOB_NAMES, Knobs
from predict.validation.options import MIN_N_BOOT, FitError, FitOptions
from recordings.files import jsonable, write_text_atomic

FORMAT = "wristshock-fit/2"
#: the versions ``read_fit`` accepts (version 1 has no hand-arm models)
FORMATS_READ = ("wristshock-fit/1", "wristshock-fit/2")
#: knob name (``predict.KNOB_NAMES``) -> its key in FIT.json: the one knob the file names
#: otherwise is the hand-held multiplier; only ``to_dict`` and ``from_dict`` use these keys
FIT_KEY_OF = {name: "hand_held_multiplier" if name == "hand_multiplier" else name
              for name in KNOB_NAMES}
#: FIT.json key -> knob name
KNOB_OF = {key: name for name, key in FIT_KEY_OF.items()}


def _renamed(values: dict, rename: dict) -> dict:
    """``values`` with its keys renamed by ``rename`` (``FIT_KEY_OF`` to FIT.json's names,
    ``KNOB_OF`` back to the knobs'); other keys kept."""
    return {rename.get(k, k): v for k, v in values.items()}


def onset_alignment(strokes: pd.DataFrame) -> tuple[float, float]:
    """The fitted alignment about the grip's onset over the used strokes of a stroke table
    (``t_impact_s`` - ``t_onset_s``, s): its median (the lag a held-out stroke cut at its onset
    is moved by) and its scatter (1.4826 times the median absolute deviation); (0, 0) when the
    table has no onsets (strokes cut at their annotations).

    Parameters
    ----------
    strokes : pandas.DataFrame
        A stroke table (``StrokeSet.table``, ``FitResult.strokes``): ``t_impact_s`` and
        ``t_onset_s`` in s, and ``used`` (without it every row counts); rows whose lag is
        not finite are left out.

    Returns
    -------
    offset_s : float
        The median of ``t_impact_s - t_onset_s``, s (0 without onsets or finite lags).
    scatter_s : float
        Its robust standard deviation, s (0 then too).
    """
    if not {"t_impact_s", "t_onset_s"} <= set(strokes.columns):
        return 0.0, 0.0
    rows = strokes if "used" not in strokes.columns else strokes[strokes["used"].astype(bool)]
    lag = (rows["t_impact_s"].to_numpy(float) - rows["t_onset_s"].to_numpy(float))
    lag = lag[np.isfinite(lag)]
    if lag.size == 0:
        return 0.0, 0.0
    offset = float(np.median(lag))
    return offset, robust_sd(lag)


@dataclass(frozen=True)
class Estimate:
    """A fitted (or fixed) quantity: its value, its 95 % interval (None when not available:
    a quantity held fixed, or fitted but not bootstrapped) and whether it was fitted. An
    interval holds its value (refused otherwise, as MODEL.json's intervals are)."""

    value: float
    ci95: tuple[float, float] | None = None
    fitted: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "value", float(self.value))
        if not math.isfinite(self.value):
            raise FitError(f"an estimate must be finite, got {self.value}")
        if self.ci95 is not None:
            lo, hi = float(self.ci95[0]), float(self.ci95[1])
            if not lo <= hi:
                raise FitError(f"an interval must have low <= high, got {(lo, hi)}")
            if not lo <= self.value <= hi:
                raise FitError(f"the 95 % interval must hold its estimate, got {self.value:.6g} "
                               f"outside {lo:.6g} to {hi:.6g}")
            object.__setattr__(self, "ci95", (lo, hi))

    def to_dict(self) -> dict:
        """FIT.json's form: ``{"value", "ci95" (a list, or None), "fitted"}``."""
        return {"value": self.value, "ci95": None if self.ci95 is None else list(self.ci95),
                "fitted": bool(self.fitted)}


@dataclass(frozen=True, eq=False)  # holds arrays and tables
class FitResult:
    """The fitted multipliers of one strokes session, with intervals, metrics and residuals.

    ``strokes`` is the stroke table (every annotated stroke, with ``used`` and
    ``drop_reason``) with per-stroke metrics of the fitted predictor (``grip_nrmse``,
    ``wrist_corr``, ...) and of the default one (``..._default``); ``metrics`` the long table
    of ``compare.compare_strokes`` for both; ``nrmse`` the mean per-stroke NRMSE of both
    (``{"fitted": {"grip", "wrist", "all", "wrist_band"}, "default": {...}}``, ``wrist_band``
    the wrist's as the fit sees it: in the fit's band and wrist window);
    ``grip_residual_m_s2`` and ``wrist_residual_m_s2`` (predicted - measured, one row a used
    stroke, on ``t_s``); ``bootstrap`` the replicates; ``profile`` the cost against the total
    damping multiplier on the grid (for plots); ``band_hz`` the first mode's band of the
    fit, where the wrist phase applies; ``base`` the predictor the fit was made for.
    """

    racket: str
    source: str
    base: object  # predict.Predictor (or a stand-in with its interface)
    options: FitOptions
    hand_multiplier: Estimate
    wrist_multiplier: Estimate
    arm_mass_kg: Estimate
    wrist_gain: Estimate
    frequency_scale: Estimate
    wrist_phase_deg: Estimate
    band_hz: tuple | None
    strokes: pd.DataFrame
    metrics: pd.DataFrame
    nrmse: dict
    t_s: np.ndarray
    grip_residual_m_s2: np.ndarray
    wrist_residual_m_s2: np.ndarray
    bootstrap: pd.DataFrame
    profile: pd.DataFrame
    optimizer: dict
    settings: dict
    provenance: dict
    hand_arm: object | None = None  # predict.validation.handarm.HandArm

    def __post_init__(self) -> None:
        for name in ("hand_multiplier", "wrist_multiplier"):
            value = getattr(self, name).value
            if not value > 0:
                raise FitError(f"FitResult.{name} must be > 0, got {value}")
        n_used = self.n_used
        for name in ("grip_residual_m_s2", "wrist_residual_m_s2"):
            shape = getattr(self, name).shape
            if shape != (n_used, self.t_s.size):
                raise FitError(f"FitResult.{name} must have shape {(n_used, self.t_s.size)}, "
                               f"got {shape}")

    # --------------------------------------------------------------- derived values
    @property
    def method(self) -> str:
        """The modal method the multipliers were fitted for (FIT.json ``method``)."""
        return str(getattr(self.base, "method", ""))

    @property
    def n_used(self) -> int:
        """The strokes the fit used."""
        return int(self.strokes["used"].sum())

    @property
    def n_rejected(self) -> int:
        """The annotated strokes the fit did not use."""
        return int((~self.strokes["used"].astype(bool)).sum())

    @property
    def rejected_by_reason(self) -> dict:
        """Drop reason -> the number of strokes rejected for it, sorted by reason."""
        reasons = self.strokes.loc[~self.strokes["used"].astype(bool), "drop_reason"]
        return {str(k): int(v) for k, v in reasons.value_counts().sort_index().items()}

    def onset_alignment(self) -> tuple[float, float]:
        """``onset_alignment`` of the fit's strokes: (offset, scatter) in s."""
        return onset_alignment(self.strokes)

    def estimates(self) -> dict:
        """Knob name -> Estimate."""
        return {name: getattr(self, name) for name in KNOB_NAMES}

    def knobs(self) -> Knobs:
        """The fitted predictor's knobs (the wrist phase applied in the fit's band)."""
        values = {name: getattr(self, name).value for name in KNOB_NAMES}
        return Knobs(**values, wrist_phase_band_hz=self.band_hz)

    def predictor(self, hand_arm: bool = True):
        """The fitted predictor: the one the fit was made for, at the fitted knobs, and with
        the ``handarm`` method when the fit has hand-arm models (``hand_arm`` False: the modal
        predictor the multipliers were fitted for).

        Parameters
        ----------
        hand_arm : bool, optional
            Use the fit's hand-arm models when it has them (True by default).

        Returns
        -------
        predict.Predictor
            ``base`` at :meth:`knobs`, with the fit's hand-arm models (the ``handarm``
            method) when ``hand_arm`` and the fit has them.
        """
        modal = self.base.with_knobs(**vars(self.knobs()))
        if hand_arm and self.hand_arm is not None:
            return modal.with_hand_arm(self.hand_arm)
        return modal

    def with_hand_arm(self, hand_arm) -> FitResult:
        """The same fit with the hand-arm transmissions identified on its strokes.

        Parameters
        ----------
        hand_arm : predict.handarm.HandArm or None
            The hand-arm models (``predict.validation.handarm.fit_hand_arm``); None: none.

        Returns
        -------
        FitResult
            A copy with ``hand_arm`` replaced; this one is unchanged.
        """
        return dataclasses.replace(self, hand_arm=hand_arm)

    # --------------------------------------------------------------- file form
    @classmethod
    def from_dict(cls, data: dict, base, *, where: str = "FIT.json") -> FitResult:
        """A fit read back from its FIT.json form (``to_dict()``, :func:`read_fit`).

        Parameters
        ----------
        data : dict
            The FIT.json form (version 1 or 2).
        base : predict.Predictor
            The predictor the fit was made for: the file's racket and modal method (a
            handarm predictor's modal method counts).
        where : str
            The file's name in messages.

        Returns
        -------
        FitResult
            The estimates, the stroke table (used strokes with their per-stroke metrics, the
            rejected ones with their reasons), the fit's records and its hand-arm models;
            ``to_dict()`` gives ``data`` back. What FIT.json does not hold is empty: the
            residuals (no samples), the long metrics table, the bootstrap replicates and the
            cost profile.

        Raises
        ------
        FitError
            A fit of another racket or method, or an entry that breaks the format (named
            with ``where``).
        """
        try:
            return cls._from_dict(data, base, where)
        except FitError:
            raise
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            raise FitError(f"{where}: not a FIT.json this version reads ({type(exc).__name__}: "
                           f"{exc})") from None

    @classmethod
    def _from_dict(cls, data: dict, base, where: str) -> FitResult:
        from predict.handarm import HandArm

        racket = str(data.get("racket", ""))
        own = getattr(getattr(base, "racket", None), "racket_id", None)
        if racket and own and racket.upper() != own.upper():
            raise FitError(f"{where}: the fit is of racket {racket!r}, the predictor's is {own!r}")
        # a handarm predictor's fit is its modal method's
        modal = getattr(base, "modal_method", None) or getattr(base, "method", "")
        if data.get("method") and data["method"] != str(modal):
            raise FitError(f"{where}: the fit is for the {data['method']!r} method, the "
                           f"predictor uses {getattr(base, 'method', None)!r}")
        estimates = {}
        for name, key in FIT_KEY_OF.items():
            entry = data.get(key)
            if not isinstance(entry, dict) or "value" not in entry:
                raise FitError(f"{where}: {key} must be an object with a 'value'")
            estimates[name] = Estimate(entry["value"], entry.get("ci95"),
                                       bool(entry.get("fitted")))
        settings = _renamed_settings(dict(data.get("settings") or {}), KNOB_OF)
        start = _renamed(dict(data.get("default") or {}), KNOB_OF)
        options = FitOptions(
            fit_arm_mass=estimates["arm_mass_kg"].fitted,
            fit_wrist_gain=estimates["wrist_gain"].fitted,
            fit_wrist_phase=estimates["wrist_phase_deg"].fitted,
            fit_frequency=estimates["frequency_scale"].fitted,
            objective=str(settings.get("objective", "decay")),
            start=Knobs(**{name: float(start[name]) for name in KNOB_NAMES if name in start}),
            n_boot=max(int(settings.get("n_boot", MIN_N_BOOT)), MIN_N_BOOT),
            seed=int(settings.get("seed", 0)), fit_hand_arm=bool(data.get("hand_arm")))
        strokes = data.get("strokes") or {}
        used = pd.DataFrame(data.get("per_stroke") or [])
        used = used.assign(used=True, drop_reason="", drop_detail="")
        rejected = pd.DataFrame([{"stroke": r["stroke"], "t_annotated_s": r["t_s"],
                                  "used": False, "drop_reason": r["reason"],
                                  "drop_detail": r["detail"]}
                                 for r in strokes.get("rejected") or []])
        table = pd.concat([t for t in (used, rejected) if len(t)], ignore_index=True) \
            if len(used) or len(rejected) else pd.DataFrame(
                {"stroke": [], "t_annotated_s": [], "used": [], "drop_reason": [],
                 "drop_detail": []})
        table = table.sort_values("stroke", kind="stable").set_index("stroke")
        table["used"] = table["used"].astype(bool)
        n_used = int(table["used"].sum())
        band = settings.get("band_hz")
        hand_arm = data.get("hand_arm")
        return cls(
            racket=str(data.get("racket", "")), source=str(data.get("source", "")), base=base,
            options=options, **estimates,
            band_hz=None if band is None else tuple(band), strokes=table,
            metrics=pd.DataFrame(), nrmse=dict(data.get("nrmse") or {}), t_s=np.empty(0),
            grip_residual_m_s2=np.empty((n_used, 0)), wrist_residual_m_s2=np.empty((n_used, 0)),
            bootstrap=pd.DataFrame(), profile=pd.DataFrame(),
            optimizer=dict(data.get("optimizer") or {}), settings=settings,
            provenance=dict(data.get("provenance") or {}),
            hand_arm=None if not hand_arm else HandArm.from_dict(hand_arm, where=where))

    def to_dict(self) -> dict:
        """FIT.json (``wristshock-fit/2``)."""
        table = self.strokes.reset_index()
        used = table["used"].astype(bool)
        rejected = [
            {"stroke": int(r["stroke"]), "t_s": float(r["t_annotated_s"]),
             "reason": str(r["drop_reason"]), "detail": str(r["drop_detail"])}
            for _, r in table.loc[~used].iterrows()
        ]
        per_stroke = table.loc[used].drop(columns=["used", "drop_reason", "drop_detail"])
        return jsonable({
            "format": FORMAT,
            "racket": self.racket,
            "source": self.source,
            "method": self.method,
            **{FIT_KEY_OF[name]: estimate.to_dict()
               for name, estimate in self.estimates().items()},
            "ci95_method": self.settings.get("ci_method", ""),
            "default": _renamed(self.options.start.values(), FIT_KEY_OF),
            "nrmse": self.nrmse,
            "strokes": {
                "n_annotated": len(table), "n_used": int(used.sum()),
                "n_rejected": int((~used).sum()),
                "rejected_by_reason": self.rejected_by_reason,
                "used": [int(s) for s in table.loc[used, "stroke"]],
                "rejected": rejected,
            },
            "per_stroke": per_stroke.to_dict(orient="records"),
            "optimizer": self.optimizer,
            "settings": _renamed_settings(self.settings, FIT_KEY_OF),
            "hand_arm": None if self.hand_arm is None else self.hand_arm.to_dict(),
            "provenance": self.provenance,
        })

    def to_json(self, path: str | os.PathLike | None = None) -> str:
        """FIT.json text; with ``path``, also written there (``recordings.files``: a temporary
        file renamed when complete, mode 0644).

        Parameters
        ----------
        path : str, os.PathLike or None, optional
            Where to write the file (None: not written).

        Returns
        -------
        str
            :meth:`to_dict` as strict JSON, indented by one space.
        """
        text = json.dumps(self.to_dict(), indent=1, allow_nan=False)
        if path is not None:
            write_text_atomic(path, text)
        return text


def _renamed_settings(settings: dict, rename: dict) -> dict:
    """The fit's settings with the fitted quantities (``free``) and the start values
    (``initial``) renamed (``FIT_KEY_OF``: as FIT.json writes them; ``KNOB_OF``: back)."""
    out = dict(settings)
    if "free" in out:
        out["free"] = [rename.get(k, k) for k in out["free"]]
    if isinstance(out.get("initial"), dict):
        out["initial"] = _renamed(out["initial"], rename)
    return out


def read_fit(path) -> dict:
    """FIT.json (version 1 or 2) as a dict; an error names the file and what is wrong.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    dict
        The file's JSON; its format is one of ``FORMATS_READ`` and each knob's entry
        (``KNOB_OF``) holds a number ``value`` and a valid interval.

    Raises
    ------
    FitError
        The file cannot be read or is not JSON, is of another format, or a knob's entry is
        missing or not a valid ``Estimate``.
    """
    from pathlib import Path

    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise FitError(f"{path}: not a readable FIT.json ({exc})") from None
    if not isinstance(data, dict) or data.get("format") not in FORMATS_READ:
        found = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise FitError(f"{path}: format must be one of {FORMATS_READ}, got {found!r}")
    for key in KNOB_OF:
        entry = data.get(key)
        if not (isinstance(entry, dict) and isinstance(entry.get("value"), (int, float))):
            raise FitError(f"{path}: {key} must be an object with a number 'value', got {entry!r}")
        try:
            Estimate(entry["value"], entry.get("ci95"), bool(entry.get("fitted")))
        except (FitError, TypeError, IndexError, ValueError) as exc:
            raise FitError(f"{path}: {key}: {exc}") from None
    return data


def fitted_predictor(data: dict, base, *, where: str = "FIT.json"):
    """The modal predictor a FIT.json describes, for ``base`` (a ``predict.Predictor`` of the
    same racket and modal method), and its hand-arm models (None in version 1 or when none were
    fitted; ``predictor.with_hand_arm(models)`` is then the ``handarm`` predictor). A fit of
    another racket or method is refused: its knobs mean nothing for this one.

    Parameters
    ----------
    data : dict
        The FIT.json (:func:`read_fit`).
    base : predict.Predictor
        A predictor of the fit's racket and modal method; its hand-arm models are dropped.
    where : str, optional
        The file's name in messages.

    Returns
    -------
    predictor : predict.Predictor
        ``base`` at the fitted knobs (the wrist phase applied in the fit's band).
    hand_arm : predict.handarm.HandArm or None
        The fit's hand-arm models.
    """
    fit = FitResult.from_dict(data, base.with_hand_arm(None), where=where)
    return fit.predictor(hand_arm=False), fit.hand_arm
