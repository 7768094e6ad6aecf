"""The hand-held damping multiplier and the wrist multiplier fitted to measured strokes.

Model (PHYSICS.md section 2): the grip signal is the predictor's with every mode's damping
``zeta' = a zeta`` (``a`` the hand-held multiplier), the wrist signal the same model with
``zeta'' = b zeta'`` (``b`` the wrist multiplier), optionally scaled by a wrist gain ``g``
and turned by a transmission phase ``phi``: the wrist prediction is
``g (cos(phi) y + sin(phi) H[y])``, y the paper's wrist waveform and H[y] its quadrature
(``compare.quadrature``: the imaginary part of the analytic signal of y band-passed to the
fit's band), and with the arm's equivalent mass ``M_H`` free.

The phase is there because a wrist accelerometer does not sit on the handle: the virtual
lab's rides over the wrist joint on the hand, through the grip's springs, the hand and the
skin and strap (a mounting resonance at 0.6 f1), and in the first mode's band it carries
that mode some 60 to 90 degrees out of phase with the grip. A signed gain alone cannot fit a
signal in quadrature (it answers with a gain of about 0 and a meaningless multiplier).
The quadrature is a Hilbert transform rather than a time delay (the same thing for one
narrow band, a delay of phi / (2 pi f1)): it keeps the wrist prediction linear in
``(g cos(phi), g sin(phi))``, so that both solve in closed form (per stroke, or per
session) like the gain did, and a constant phase over the band is what a transmission
through resonances well away from the mode looks like.

Notes
-----
Least squares (``scipy.optimize.least_squares``, parameters in log space) over all used
strokes of a session of the residuals ``(p - m) / ||m||`` of every stroke's grip and wrist
windows, with two objectives:

- ``decay`` (the default): what the paper's multipliers are about, the decay of the first
  mode. Grip and wrist are band-passed around it (0.6 to 1.5 times its frequency), only the
  free decay enters (grip from 10 ms, wrist from 40 ms after the impact), every stroke has
  its own amplitude factors (solved for in closed form: variable projection) and weighs by
  its signal energy, and one scale on the modal frequencies is fitted too (the hand shifts
  the first mode by 2 to 4 % in the virtual lab; a fit with the frequency off by 1 % loses
  phase within ten cycles and answers with too much damping).
- ``waveform``: the whole windows with the model's amplitudes, each stroke weighing the
  same: the sum of squared NRMSE of ``compare``.

With the arm mass fixed the problem separates: the grip depends on ``a`` only, the wrist on
``c = a b`` (and linearly on the gain). The fit first evaluates the predictor on a log grid
of the total multiplier (one batch call gives the grip at ``a`` and the wrist at ``c``),
which gives every stroke's cost curve; the least-squares fit starts from the grid's
minimum. The 95 % intervals are a percentile bootstrap over strokes (strokes resampled
with replacement, the multipliers re-estimated on the cost curves), shifted by the
difference between the least-squares and the grid estimate of the full sample; with the
decay objective every replicate also draws its analysis settings (window start -4 to +4 ms,
band narrower or wider), so that the interval holds the estimate's dependence on them
besides the scatter of the strokes. With the arm mass free, each replicate is a
warm-started least-squares refit.

With the phase (``fit_wrist_phase``, on with the wrist gain), the phase reported is the
session's two-column least squares on the signals of the fit (in the band and the wrist
window) at the fitted multipliers: the first mode's transmission, which the rest of the
whole windows (the rigid-body pulse, the mounting resonance's own ringing, the other modes)
would pull. The wrist gain reported is the session's least-squares gain over the whole,
unfiltered windows at the fitted multipliers and phase (it may be negative without the
phase: the sensor can move against the handle).

Where the wrist window starts (``WRIST_START_S``, 40 ms): in a linear system a mode decays
at the same rate wherever it is measured, so the wrist multiplier of the first mode's late
decay is about 1 (the virtual lab's truth ``wrist_decay_ratio``: 1.05, 1.02, 1.04 for
IS-10, TSL, EOS120A; fitted from 40 ms with the phase: 1.03, 1.01, 1.08, with intervals of
about +-0.1). Kawazoe's factor of about 3 describes the visible waveform, 1 to 15 ms after
contact (truth ``wrist_decay_ratio_early`` 2.4, 2.6, 3.9), where the mounting resonance's
own heavily damped ringing (at the band's lower edge) beats against the first mode. A wrist
window from 5 ms was tried: the first-mode model absorbs that ringing as damping, the
estimate (2.1, 1.6, 1.4) depends on the window start (its interval over the bootstrap's
start range runs from 1 to 27, the phase's is 55 to 110 degrees wide) and does not follow
the early truth, and the whole-window wrist NRMSE is no better (0.962, 0.959, 0.934 against
0.951, 0.956, 0.935 from 40 ms). So the default stays at
40 ms, where the wrist multiplier is well defined; an early-window multiplier is a
description of the visible envelope, not of the first mode's damping.

With the waveform objective, strokes whose NRMSE at the first estimate is far out of line
(robust z-score above ``outlier_z``, e.g. an unannotated second ball) are rejected with
reason ``outlier_residual`` and the fit is repeated without them.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import least_squares
from scipy.signal import butter, sosfiltfilt

from predict.validation.compare import (
    align_to_prediction,
    compare_strokes,
    predict_for,
    quadrature,
    reject_uncovered,
)
from predict.validation.strokes import StrokeError, StrokeSet, free_decay

FORMAT = "wristshock-fit/1"
#: where the wrist's cost window starts by default (seconds after the impact): see
#: ``fit_multipliers`` (``wrist_window_s``)
WRIST_START_S = 0.040
DEFAULTS = {"hand_held_multiplier": 2.5, "wrist_multiplier": 3.0, "arm_mass_kg": 1.0,
            "wrist_gain": 1.0, "frequency_scale": 1.0, "wrist_phase_deg": 0.0}
_BOUNDS = {"hand_held_multiplier": (0.05, 200.0), "wrist_multiplier": (0.05, 200.0),
           "arm_mass_kg": (0.05, 10.0), "wrist_gain": (1e-3, 1e3),
           "frequency_scale": (0.8, 1.25), "wrist_phase_deg": (-180.0, 180.0)}
#: solved in closed form (variable projection), never searched by the least squares
_LINEAR = ("wrist_gain", "wrist_phase_deg")
_METRICS = ("nrmse", "corr", "pp_error_rel", "t_peak_error_s")


class FitError(ValueError):
    """The multipliers cannot be fitted (no usable strokes, a bad option)."""


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    return value


@dataclass(frozen=True)
class FitResult:
    """The fitted multipliers of one strokes session, with intervals, metrics and residuals.

    Attributes ending in ``_ci95`` are (low, high) 95 % intervals, or None for a parameter
    that was held fixed (or, for the frequency scale, fitted but not bootstrapped: see
    ``fit_multipliers``). ``strokes`` is the stroke table (every annotated stroke, with
    ``used`` and ``drop_reason``) with per-stroke metrics of the fitted predictor
    (``grip_nrmse``, ``wrist_corr``, ...) and of the default one (``..._default``);
    ``metrics`` the long table of ``compare.compare_strokes`` for both; ``nrmse`` the mean
    per-stroke NRMSE of both (``{"fitted": {"grip", "wrist", "all", "wrist_band"},
    "default": {...}}``, ``wrist_band`` the wrist's as the fit sees it: in the fit's band and
    wrist window); ``wrist_phase_deg`` the wrist's transmission phase (0 when not fitted;
    the wrist prediction is ``wrist_gain (cos(phi) y + sin(phi) H[y])``, see the module notes);
    ``grip_residual_m_s2`` and ``wrist_residual_m_s2`` (predicted - measured, one row a used
    stroke, on ``t_s``); ``bootstrap`` the replicates; ``profile`` the cost against the total
    damping multiplier on the grid (for plots).
    """

    racket: str
    source: str
    method: str
    hand_held_multiplier: float
    hand_held_multiplier_ci95: tuple
    wrist_multiplier: float
    wrist_multiplier_ci95: tuple
    arm_mass_kg: float
    arm_mass_kg_ci95: tuple | None
    wrist_gain: float
    wrist_gain_ci95: tuple | None
    frequency_scale: float
    frequency_scale_ci95: tuple | None
    strokes: pd.DataFrame
    metrics: pd.DataFrame
    nrmse: dict
    t_s: np.ndarray
    grip_residual_m_s2: np.ndarray
    wrist_residual_m_s2: np.ndarray
    bootstrap: pd.DataFrame
    profile: pd.DataFrame
    optimizer: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)
    wrist_phase_deg: float = 0.0
    wrist_phase_deg_ci95: tuple | None = None

    def __post_init__(self) -> None:
        for name in ("hand_held_multiplier", "wrist_multiplier"):
            value = getattr(self, name)
            lo, hi = getattr(self, name + "_ci95")
            if not (value > 0 and math.isfinite(value)):
                raise FitError(f"FitResult.{name} must be finite and > 0, got {value}")
            if not lo <= hi:
                raise FitError(f"FitResult.{name}_ci95 must have low <= high, got {(lo, hi)}")
        n_used = int(self.strokes["used"].sum())
        for name in ("grip_residual_m_s2", "wrist_residual_m_s2"):
            shape = getattr(self, name).shape
            if shape != (n_used, self.t_s.size):
                raise FitError(f"FitResult.{name} must have shape {(n_used, self.t_s.size)}, "
                               f"got {shape}")

    # --------------------------------------------------------------- derived values
    @property
    def n_used(self) -> int:
        return int(self.strokes["used"].sum())

    @property
    def n_rejected(self) -> int:
        return int((~self.strokes["used"].astype(bool)).sum())

    @property
    def rejected_by_reason(self) -> dict:
        reasons = self.strokes.loc[~self.strokes["used"].astype(bool), "drop_reason"]
        return {str(k): int(v) for k, v in reasons.value_counts().sort_index().items()}

    def predictor_knobs(self) -> dict:
        """The fitted knobs as keyword arguments of ``predict.predict_stroke``.

        The wrist gain and the frequency scale are not knobs of ``predict``: see
        ``compare_knobs`` for the whole fitted predictor."""
        return {"hand_multiplier": self.hand_held_multiplier,
                "wrist_multiplier": self.wrist_multiplier, "arm_mass_kg": self.arm_mass_kg}

    def compare_knobs(self) -> dict:
        """Every fitted knob, as keyword arguments of ``compare.predict_for`` (the predictor
        that was fitted: multipliers, arm mass, wrist gain and phase (with the band the
        phase applies to), frequency scale)."""
        band = self.settings.get("band_hz")
        return {**self.predictor_knobs(), "wrist_gain": self.wrist_gain,
                "frequency_scale": self.frequency_scale,
                "wrist_phase_deg": self.wrist_phase_deg,
                "wrist_phase_band_hz": None if band is None else tuple(band)}

    # --------------------------------------------------------------- file form
    def to_dict(self) -> dict:
        free = set(self.settings.get("free", ()))

        def estimate(value, ci, name):
            return {"value": value, "ci95": None if ci is None else [ci[0], ci[1]],
                    "fitted": name in free}

        table = self.strokes.reset_index()
        used = table["used"].astype(bool)
        rejected = [
            {"stroke": int(r["stroke"]), "t_s": float(r["t_annotated_s"]),
             "reason": str(r["drop_reason"]), "detail": str(r["drop_detail"])}
            for _, r in table.loc[~used].iterrows()
        ]
        per_stroke = table.loc[used].drop(columns=["used", "drop_reason", "drop_detail"])
        return _jsonable({
            "format": FORMAT,
            "racket": self.racket,
            "source": self.source,
            "method": self.method,
            "hand_held_multiplier": estimate(self.hand_held_multiplier,
                                             self.hand_held_multiplier_ci95,
                                             "hand_held_multiplier"),
            "wrist_multiplier": estimate(self.wrist_multiplier, self.wrist_multiplier_ci95,
                                         "wrist_multiplier"),
            "arm_mass_kg": estimate(self.arm_mass_kg, self.arm_mass_kg_ci95, "arm_mass_kg"),
            "wrist_gain": estimate(self.wrist_gain, self.wrist_gain_ci95, "wrist_gain"),
            "frequency_scale": estimate(self.frequency_scale, self.frequency_scale_ci95,
                                        "frequency_scale"),
            "wrist_phase_deg": estimate(self.wrist_phase_deg, self.wrist_phase_deg_ci95,
                                        "wrist_phase_deg"),
            "ci95_method": self.settings.get("ci_method", ""),
            "default": dict(DEFAULTS),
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
            "settings": self.settings,
            "provenance": self.provenance,
        })

    def to_json(self, path: str | os.PathLike | None = None) -> str:
        """FIT.json text; with ``path``, also written there atomically (temporary + rename)."""
        text = json.dumps(self.to_dict(), indent=1, allow_nan=False)
        if path is not None:
            path = Path(path)
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".partial", dir=path.parent)
            try:
                with os.fdopen(fd, "w", encoding="utf-8") as handle:
                    handle.write(text)
                os.replace(tmp, path)
            except BaseException:
                Path(tmp).unlink(missing_ok=True)
                raise
        return text


# ------------------------------------------------------------------ helpers
def _parabolic_min(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Minimum of each row of y (on the common abscissa x) refined by a parabola through the
    best grid point and its neighbours; returns (x_min, at_edge)."""
    y = np.atleast_2d(y)
    j = np.argmin(y, axis=1)
    at_edge = (j == 0) | (j == x.size - 1)
    jc = np.clip(j, 1, x.size - 2)
    rows = np.arange(y.shape[0])
    y0, y1, y2 = y[rows, jc - 1], y[rows, jc], y[rows, jc + 1]
    h = x[1] - x[0]
    den = y0 - 2 * y1 + y2
    with np.errstate(invalid="ignore", divide="ignore"):
        step = np.where(den > 0, 0.5 * h * (y0 - y2) / den, 0.0)
    step = np.clip(step, -h, h)
    x_min = np.where(at_edge, x[j], x[jc] + step)
    return x_min, at_edge


def _interp_rows(x: np.ndarray, xp: np.ndarray, fp: np.ndarray) -> np.ndarray:
    return np.array([np.interp(xi, xp, row) for xi, row in zip(np.atleast_1d(x), fp)])


# ------------------------------------------------------------------ the fit
def _free_params(fit_arm_mass, fit_wrist_gain, fit_frequency, fit_wrist_phase=False) -> list:
    free = ["hand_held_multiplier", "wrist_multiplier"]
    if fit_arm_mass:
        free.append("arm_mass_kg")
    if fit_wrist_gain:
        free.append("wrist_gain")
    if fit_wrist_phase:
        free.append("wrist_phase_deg")
    if fit_frequency:
        free.append("frequency_scale")
    return free


def _frequency_start(strokes: StrokeSet, predictor) -> float:
    """Hand-held over model frequency of the first mode, from the strokes' free decay."""
    f_model = getattr(predictor, "f_hz", None)
    if f_model is None or len(f_model) == 0:
        return 1.0
    decay = free_decay(strokes, float(f_model[0]))
    good = decay["f_hz"][np.isfinite(decay["f_hz"]) & (decay["r2"] > 0.9)]
    if len(good) < 3:
        return 1.0
    lo, hi = _BOUNDS["frequency_scale"]
    return float(np.clip(np.median(good) / float(f_model[0]), lo * 1.01, hi / 1.01))


def fit_multipliers(strokes: StrokeSet, predictor, *, method: str = "",
                    fit_arm_mass: bool = False, fit_wrist_gain: bool = False,
                    fit_wrist_phase: bool | None = None,
                    fit_frequency: bool = True, objective: str = "decay",
                    stroke_amplitude: bool | None = None, arm_mass_kg: float = 1.0,
                    initial: dict | None = None, align: bool = True,
                    reject_outliers: bool | None = None, outlier_z: float = 6.0,
                    n_boot: int = 400,
                    seed: int = 0, grid=(0.3, 80.0, 72), fit_rate_hz: float | None = 12000.0,
                    band_hz=None, cost_window_s=None, wrist_window_s=None,
                    vary_settings: bool = True, energy_weights: bool | None = None,
                    provenance: dict | None = None, progress=None) -> FitResult:
    """Fit the hand-held and wrist multipliers (and optionally the arm mass, a wrist gain,
    a scale of the modal frequencies).

    Parameters
    ----------
    strokes : StrokeSet
        From ``strokes.extract_strokes``; only its used strokes enter.
    predictor : callable
        See ``compare`` (``compare.package_predictor(racket, model, method=...)``).
    method : str
        Label of the predictor's method, recorded in the result.
    fit_arm_mass, fit_wrist_gain : bool
        Free the arm's equivalent mass (kg, starting at ``arm_mass_kg``) and a gain on the
        wrist signal.
    fit_wrist_phase : bool or None
        Free a transmission phase on the wrist signal too (module notes; None: with
        ``fit_wrist_gain``). Gain and phase are the two linear coefficients of the wrist
        prediction, solved in closed form, per stroke with ``stroke_amplitude`` (the
        per-stroke phases go to the stroke table's ``wrist_phase_deg``), else per session.
    objective : {"decay", "waveform"}
        ``decay`` (default): the multipliers are fitted to the decay of the first mode,
        the damping the paper's multiplier is about: grip and wrist band-passed around the
        first mode (0.6 to 1.5 times its frequency, unless ``band_hz``), only the samples
        from 10 ms after the impact on (after the contact; unless ``cost_window_s``) at the
        grip and from 40 ms on at the wrist (``WRIST_START_S``, unless ``wrist_window_s``:
        the wrist sensor's own transient, its mounting resonance rung by the shock just
        below the first mode, lasts some 30 ms; after it the wrist signal in the band is
        the first mode coming through; see the module notes for a window from 5 ms), each
        stroke with its own amplitudes (and wrist phase; unless ``stroke_amplitude``).
        The hand damps each mode by its own factor (the virtual lab's: 2.5 for the first,
        1.05 to 1.5 for the next ones) and the contact model's errors show during the
        contact; both would bias one multiplier fitted to the whole waveform. ``waveform``:
        the whole windows with the model's amplitudes, i.e. the multipliers that minimise
        the NRMSE of ``compare``.
    fit_frequency : bool
        Free one scale factor on every modal frequency (the predictor must take a
        ``frequency_scale`` keyword, as ``package_predictor``'s does). The hand shifts the
        modes of a held racket a little, and an identified frequency is never exact; a
        waveform fit whose frequencies are off by 1 % drifts out of phase within ten cycles
        and answers with too much damping. The start value is the first mode's frequency in
        the strokes' free decay (``strokes.free_decay``) over the model's.
    stroke_amplitude : bool
        Give every stroke its own amplitude factors on the predicted grip and wrist signals,
        solved for in closed form (variable projection), so that the damping is fitted to
        the *shape* of the decay: the predicted amplitude of a mode rests on the contact
        model's force spectrum, the modal constant at the (annotated) impact point and the
        arm model, and a waveform fit trades an amplitude error for damping. The factors
        are kept in the stroke table (``grip_amplitude``, ``wrist_amplitude``); the wrist
        gain is then their session-wide least-squares value.
    initial : dict
        Start values (keys of ``DEFAULTS``); the defaults of PHYSICS.md otherwise. They are
        also the knobs of the "default" predictor the fitted one is compared with.
    align : bool
        Refine each impact time by cross-correlation with the initial prediction first.
    reject_outliers, outlier_z : bool or None, float
        Reject strokes whose grip cost at the first estimate is far out of line (robust
        z-score above ``outlier_z``) and fit again; None: only with the waveform objective.
    n_boot, seed : int
        Bootstrap replicates over strokes, and the seed of their generator.
    grid : (low, high, n)
        Log grid of the total damping multiplier for the cost curves.
    fit_rate_hz : float or None
        The cost is evaluated on every k-th sample so that the rate is at least this
        (None: every sample); metrics are always on every sample.
    band_hz : (low, high) or None
        Fit measured and predicted signals filtered to this band (zero-phase 4th-order
        Butterworth; low 0 for a low-pass), e.g. around the first mode to fit its damping
        alone; None fits the whole signal. Metrics are always on the unfiltered signals.
    cost_window_s, wrist_window_s : (start, end) or None
        Only the samples of this part of the window (seconds from the impact, after the
        filtering) enter the cost, e.g. from the end of the contact on, where the signal is
        the free decay of the modes and the contact model's errors no longer show;
        ``wrist_window_s`` for the wrist signal (default: as ``cost_window_s``).
    energy_weights : bool or None
        Weigh each stroke's cost by its share of the signal energy in the cost window
        (relative to the median stroke) instead of equally; None: with the decay objective.
        Where an impact hardly excites the first mode (near its node line) its band holds
        little of it and much else; equal weights would let such strokes pull the estimate.
    vary_settings : bool
        With the decay objective, let every bootstrap replicate also draw its analysis
        settings (the cost window's start moved by -4 to +4 ms, the band narrowed or
        widened), so that the interval includes how much the estimate depends on them.
    progress : callable(str) or None
        Called with a short message at each stage (the CLI prints them on stderr).

    Notes
    -----
    The bootstrap re-estimates the multipliers (and the wrist gain) on cost curves computed
    at the fitted arm mass and frequency scale; with ``fit_arm_mass`` every replicate is a
    full (warm-started, at most 30 evaluations) least-squares refit instead.
    """
    say = progress or (lambda message: None)
    start = dict(DEFAULTS)
    start["arm_mass_kg"] = float(arm_mass_kg)
    if initial:
        unknown = set(initial) - set(DEFAULTS)
        if unknown:
            raise FitError(f"initial has unknown keys {sorted(unknown)}; known: {sorted(DEFAULTS)}")
        start.update({k: float(v) for k, v in initial.items()})
    for key, value in start.items():
        lo, hi = _BOUNDS[key]
        if not (lo < value < hi):
            raise FitError(f"{key} must lie in ({lo}, {hi}), got {value}")
    g_lo, g_hi, g_n = grid
    if not (0 < g_lo < g_hi and int(g_n) >= 8):
        raise FitError(f"grid must be (low, high, n) with 0 < low < high and n >= 8, got {grid}")
    zeta = np.asarray(getattr(predictor, "zeta", ()), float)
    # the largest total multiplier (hand-held x wrist) that keeps every damping ratio < 1
    top = 0.95 / float(np.max(zeta)) if zeta.size and np.max(zeta) > 0 else np.inf
    if g_hi > top:
        g_hi = top
        if not g_lo < g_hi:
            raise FitError(f"the model's largest damping ratio {np.max(zeta):.3g} leaves no "
                           f"room for multipliers above {g_lo}")
    if n_boot < 20:
        raise FitError(f"n_boot must be >= 20 for a 95 % interval, got {n_boot}")
    if fit_wrist_phase is None:
        fit_wrist_phase = bool(fit_wrist_gain)
    fit_wrist_phase = bool(fit_wrist_phase)
    if fit_wrist_phase and not fit_wrist_gain:
        raise FitError("fit_wrist_phase needs fit_wrist_gain: the phase and the gain are the "
                       "two linear coefficients of the wrist prediction, solved together")

    if strokes.n_used < 3:
        raise FitError(
            f"{strokes.path}: {strokes.n_used} usable strokes, at least 3 are needed to fit "
            f"(rejected: {strokes.rejected_by_reason()})"
        )
    work = reject_uncovered(strokes, predictor)
    if work.n_used < 3:
        raise FitError(
            f"{strokes.path}: {work.n_used} usable strokes, at least 3 are needed to fit "
            f"(rejected: {work.rejected_by_reason()})"
        )
    x_start = dict(start)
    if fit_frequency:
        x_start["frequency_scale"] = _frequency_start(work, predictor)
        say(f"frequency scale from the free decay: {x_start['frequency_scale']:.4f}")
    if objective not in ("decay", "waveform"):
        raise FitError(f"objective must be 'decay' or 'waveform', got {objective!r}")
    if objective == "decay":
        if band_hz is None:
            f_model = getattr(predictor, "f_hz", None)
            if f_model is None or len(f_model) == 0:
                raise FitError("objective 'decay' needs band_hz, or a predictor with the "
                               "model's frequencies (attribute f_hz, as package_predictor's)")
            f1 = float(f_model[0]) * x_start["frequency_scale"]
            band_hz = (0.6 * f1, 1.5 * f1)
        if cost_window_s is None:
            cost_window_s = (0.010, np.inf)
        if wrist_window_s is None:
            wrist_window_s = (WRIST_START_S, np.inf)
        if stroke_amplitude is None:
            stroke_amplitude = True
    stroke_amplitude = bool(stroke_amplitude)
    if energy_weights is None:
        energy_weights = objective == "decay"
    if reject_outliers is None:
        # with the decay objective a stroke's cost is 1 - its squared correlation in the
        # band, which is high wherever the impact hardly excites the first mode: no outliers
        reject_outliers = objective == "waveform"
    if align:
        say(f"aligning {work.n_used} strokes on the predicted grip pulse")
        used_set = work.select(work.used)
        grip0, _ = predict_for(used_set, predictor,
                               hand_multiplier=x_start["hand_held_multiplier"],
                               wrist_multiplier=x_start["wrist_multiplier"],
                               arm_mass_kg=x_start["arm_mass_kg"],
                               frequency_scale=x_start["frequency_scale"])
        aligned = align_to_prediction(used_set, grip0)
        t_new = work.table["t_impact_s"].to_numpy(float).copy()
        t_new[work.used] = aligned.table["t_impact_s"].to_numpy(float)
        work = work.with_impact_times(t_new)
    bad = work.used & ~(np.all(np.isfinite(work.grip_m_s2), axis=1)
                        & np.all(np.isfinite(work.wrist_m_s2), axis=1))
    if bad.any():
        work = work.with_rejections({s: "gap" for s in work.table.index[bad]},
                                    "window incomplete after alignment")

    step = 1
    if fit_rate_hz is not None:
        step = max(1, int(work.fs_hz // float(fit_rate_hz)))
    ln_grid = np.linspace(np.log(g_lo), np.log(g_hi), int(g_n))
    free = _free_params(fit_arm_mass, fit_wrist_gain, fit_frequency, fit_wrist_phase)
    settings = {
        "method": method, "objective": objective, "free": free,
        "energy_weights": bool(energy_weights),
        "stroke_amplitude": stroke_amplitude,
        "wrist_phase": ("gain x (cos(phi) y + sin(phi) H[y]), H the quadrature of the "
                        "predicted wrist y in band_hz (whole signal if none)"
                        if fit_wrist_phase else None),
        "initial": start, "align": align,
        "reject_outliers": reject_outliers, "outlier_z": outlier_z, "n_boot": int(n_boot),
        "seed": int(seed), "grid": [float(g_lo), float(g_hi), int(g_n)],
        "fit_rate_hz": fit_rate_hz,
        "band_hz": None if band_hz is None else [float(band_hz[0]), float(band_hz[1])],
        "cost_window_s": None if cost_window_s is None else [float(v) for v in cost_window_s],
        "wrist_window_s": None if wrist_window_s is None else [float(v) for v in wrist_window_s],
        "decimation": step,
        "ci_method": ("percentile bootstrap over strokes"
                      + (" (refits)" if fit_arm_mass else " (on the cost curves)")
                      + (" and analysis settings" if (vary_settings and objective == "decay"
                                                      and not fit_arm_mass) else "")),
        "window_s": [float(work.t_s[0]), float(work.t_s[-1])],
        "strokes": dict(work.settings),
    }

    for attempt in range(2):
        used_set = work.select(work.used)
        if used_set.n_used < 3:
            raise FitError(f"{strokes.path}: fewer than 3 strokes left after rejections "
                           f"({work.rejected_by_reason()})")
        core = _Core(used_set, predictor, step, fit_wrist_gain, band_hz, fit_frequency, top,
                     stroke_amplitude, cost_window_s, wrist_window_s, energy_weights,
                     fit_wrist_phase)
        say(f"cost curves of {used_set.n_used} strokes on {ln_grid.size} damping multipliers")
        curves = core.curves(ln_grid, x_start["arm_mass_kg"], x_start["frequency_scale"])
        est = core.grid_estimates(ln_grid, curves, np.ones((1, used_set.n_used)))
        x0 = dict(x_start)
        x0.update(hand_held_multiplier=float(np.exp(est["ln_a"][0])),
                  wrist_multiplier=float(np.exp(est["ln_c"][0] - est["ln_a"][0])),
                  wrist_gain=float(est["gain"][0]) if fit_wrist_gain else 1.0,
                  wrist_phase_deg=float(est["phase"][0]) if fit_wrist_phase else 0.0)
        if fit_frequency:
            # a new frequency is a new modal model for the predictor, which is slow to set
            # up, so the scale gets its own bounded 1-D search (grip cost, the damping at
            # its current estimate), then stays fixed in the least squares
            x0["frequency_scale"] = core.frequency_search(x0)
            say(f"frequency scale {x0['frequency_scale']:.4f}")
        free_ls = [k for k in free if k != "frequency_scale" and k not in _LINEAR]
        say(f"least squares over {', '.join(free_ls)}")
        solution = core.least_squares(free_ls, x0)
        theta = solution["params"]
        if not reject_outliers or attempt == 1:
            break
        # robust z-score of each stroke's grip NRMSE at the estimate
        nrmse = core.stroke_nrmse(theta)
        med = np.median(nrmse)
        mad = 1.4826 * np.median(np.abs(nrmse - med))
        z = (nrmse - med) / max(mad, 1e-12)
        # far out of line, and clearly worse in absolute terms (an exact model has tiny
        # NRMSEs whose spread is only the noise)
        out = (z > outlier_z) & (nrmse > 2.0 * med) & (nrmse > med + 0.1)
        if not out.any():
            break
        ids = used_set.table.index[out]
        say(f"rejecting {out.sum()} outlier strokes {list(map(int, ids))}")
        work = work.with_rejections(
            {s: "outlier_residual" for s in ids},
            f"grip NRMSE more than {outlier_z} robust standard deviations above the median")
        x_start.update({k: theta[k] for k in ("arm_mass_kg", "frequency_scale")})

    if fit_arm_mass or fit_frequency:
        # the curves again, at the fitted arm mass and frequencies, for the bootstrap
        curves = core.curves(ln_grid, theta["arm_mass_kg"], theta["frequency_scale"])
        est = core.grid_estimates(ln_grid, curves, np.ones((1, used_set.n_used)))
    if est["edge_a"][0] or est["edge_c"][0]:
        warnings.warn(
            f"{strokes.path}: the best damping multiplier lies at the edge of the grid "
            f"{grid}; the interval is not reliable", stacklevel=2)

    # the cost is flat beyond the largest total multiplier (core.predict clips there)
    theta["hand_held_multiplier"] = min(theta["hand_held_multiplier"], top)
    theta["wrist_multiplier"] = min(theta["wrist_multiplier"],
                                    top / theta["hand_held_multiplier"])
    pg_fit, pw_fit, hw_fit = core.predict(theta["hand_held_multiplier"],
                                          theta["wrist_multiplier"], theta["arm_mass_kg"],
                                          theta["frequency_scale"])
    amp_grip, amp_wrist, phase_wrist = core.amplitudes(pg_fit, pw_fit, hw_fit)
    theta["wrist_phase_deg"] = 0.0
    if fit_wrist_phase:
        # the session's transmission phase: the two-column least squares on the signals of
        # the fit (in the band, in the wrist window) at the fitted multipliers. It is the
        # first mode's (the band's): over the whole windows the rigid-body pulse and the
        # other modes, which the first-mode transmission does not describe, would pull it.
        _, theta["wrist_phase_deg"] = core.session_wrist(pw_fit, hw_fit)
    if fit_wrist_gain:
        # the session's wrist gain for the predictor as it is used: least squares of the
        # normalised residuals over the whole, unfiltered windows at the fitted multipliers
        # (and phase; the gain fitted on the late window alone would carry the multiplier's
        # error, extrapolated over 40 ms of decay)
        _, pw_all = predict_for(used_set, predictor,
                                hand_multiplier=theta["hand_held_multiplier"],
                                wrist_multiplier=theta["wrist_multiplier"],
                                arm_mass_kg=theta["arm_mass_kg"],
                                frequency_scale=theta["frequency_scale"],
                                wrist_phase_deg=theta["wrist_phase_deg"],
                                wrist_phase_band_hz=band_hz)
        norm2 = np.sum(used_set.wrist_m_s2 ** 2, axis=1)
        theta["wrist_gain"] = float(np.sum(np.sum(pw_all * used_set.wrist_m_s2, axis=1) / norm2)
                                    / np.sum(np.sum(pw_all ** 2, axis=1) / norm2))

    # ---- bootstrap over strokes
    rng = np.random.default_rng(seed)
    n = used_set.n_used
    weights = rng.multinomial(n, np.full(n, 1.0 / n), size=int(n_boot)).astype(float)
    spec = None
    if vary_settings and objective == "decay" and not fit_arm_mass:
        # the analysis settings vary too: the cost window starts 4 ms earlier to 4 ms later,
        # and the band is narrower or wider, so that the interval holds the estimate's
        # sensitivity to those choices and not only the scatter of the strokes
        lo_b, hi_b = band_hz
        start0 = cost_window_s[0]
        start_w0 = (wrist_window_s or cost_window_s)[0]
        bands = [(lo_b, hi_b), (lo_b * 7 / 6, hi_b * 0.9), (lo_b * 5 / 6, hi_b * 17 / 15)]
        deltas = (-0.004, -0.002, 0.0, 0.002, 0.004)
        spec = [(b_, max(0.004, start0 + d), max(0.004, start_w0 + d))
                for b_ in bands for d in deltas]
        spec = [sp for sp in spec if sp[0][1] < 0.45 * core.fs_fit]
        say(f"cost curves for {len(spec)} analysis settings (bootstrap)")
        spec_curves = core.settings_curves(ln_grid, theta["arm_mass_kg"],
                                           theta["frequency_scale"], spec)
    if not fit_arm_mass:
        say(f"bootstrap: {n_boot} replicates on the cost curves")
        if spec is None:
            boot = core.grid_estimates(ln_grid, curves, weights)
        else:
            which = rng.integers(len(spec), size=int(n_boot))
            boot = {"ln_a": np.empty(n_boot), "ln_c": np.empty(n_boot),
                    "gain": np.empty(n_boot), "phase": np.empty(n_boot)}
            for k in range(len(spec)):
                rows = which == k
                if rows.any():
                    part = core.grid_estimates(ln_grid, spec_curves[k], weights[rows])
                    for key in boot:
                        boot[key][rows] = part[key]
        ln_a_b, ln_c_b = boot["ln_a"], boot["ln_c"]
        shift_a = np.log(theta["hand_held_multiplier"]) - est["ln_a"][0]
        shift_c = (np.log(theta["hand_held_multiplier"] * theta["wrist_multiplier"])
                   - est["ln_c"][0])
        a_b = np.exp(ln_a_b + shift_a)
        b_b = np.exp(ln_c_b + shift_c - ln_a_b - shift_a)
        boot_table = pd.DataFrame({"hand_held_multiplier": a_b, "wrist_multiplier": b_b})
        if fit_wrist_gain:
            # the replicates' gains on the fit's signals, rescaled to the whole-window gain
            boot_table["wrist_gain"] = boot["gain"] * (theta["wrist_gain"] / est["gain"][0])
        if fit_wrist_phase:
            # shifted like the multipliers, and unwrapped around the estimate
            boot_table["wrist_phase_deg"] = theta["wrist_phase_deg"] + _wrap_deg(
                boot["phase"] - est["phase"][0])
    else:
        say(f"bootstrap: {n_boot} warm-started refits")
        rows = []
        for w in weights:
            rows.append(core.least_squares(free_ls, theta, weights=w, max_nfev=30)["params"])
        linear = [k for k in _LINEAR if k in free and not stroke_amplitude]
        boot_table = pd.DataFrame(rows)[free_ls + linear]
        if "wrist_phase_deg" in boot_table:
            boot_table["wrist_phase_deg"] = theta["wrist_phase_deg"] + _wrap_deg(
                boot_table["wrist_phase_deg"].to_numpy(float) - theta["wrist_phase_deg"])
    ci = {key: (float(np.percentile(boot_table[key], 2.5)),
                float(np.percentile(boot_table[key], 97.5))) for key in boot_table.columns}

    # ---- metrics of the fitted and the default predictor on every sample
    say("metrics of the fitted and the default predictor")
    fitted_pred = predict_for(used_set, predictor,
                              hand_multiplier=theta["hand_held_multiplier"],
                              wrist_multiplier=theta["wrist_multiplier"],
                              arm_mass_kg=theta["arm_mass_kg"], wrist_gain=theta["wrist_gain"],
                              frequency_scale=theta["frequency_scale"],
                              wrist_phase_deg=theta["wrist_phase_deg"],
                              wrist_phase_band_hz=band_hz)
    default_pred = predict_for(used_set, predictor,
                               hand_multiplier=start["hand_held_multiplier"],
                               wrist_multiplier=start["wrist_multiplier"],
                               arm_mass_kg=start["arm_mass_kg"], wrist_gain=start["wrist_gain"],
                               frequency_scale=start["frequency_scale"])
    metrics = compare_strokes(used_set, {"fitted": fitted_pred, "default": default_pred})
    table = work.table.copy()
    table["grip_amplitude"] = np.nan
    table["wrist_amplitude"] = np.nan
    table.loc[used_set.table.index, "grip_amplitude"] = amp_grip
    table.loc[used_set.table.index, "wrist_amplitude"] = amp_wrist
    if fit_wrist_phase:
        table["wrist_phase_deg"] = np.nan
        table.loc[used_set.table.index, "wrist_phase_deg"] = phase_wrist
    for label, suffix in (("fitted", ""), ("default", "_default")):
        for signal in ("grip", "wrist"):
            rows = metrics[(metrics["method"] == label) & (metrics["signal"] == signal)]
            for metric in _METRICS:
                column = f"{signal}_{metric}{suffix}"
                table[column] = np.nan
                table.loc[rows["stroke"].to_numpy(), column] = rows[metric].to_numpy(float)
    nrmse = {}
    _, pw_default, hw_default = core.predict(start["hand_held_multiplier"],
                                             start["wrist_multiplier"], start["arm_mass_kg"],
                                             start["frequency_scale"])
    band_wrist = {"fitted": (pw_fit, hw_fit, theta["wrist_gain"], theta["wrist_phase_deg"]),
                  "default": (pw_default, hw_default, start["wrist_gain"], 0.0)}
    for label in ("fitted", "default"):
        rows = metrics[metrics["method"] == label]
        grip_n = float(rows.loc[rows["signal"] == "grip", "nrmse"].mean())
        wrist_n = float(rows.loc[rows["signal"] == "wrist", "nrmse"].mean())
        pw_l, hw_l, gain_l, phase_l = band_wrist[label]
        phi = np.deg2rad(phase_l)
        p_l = gain_l * (np.cos(phi) * pw_l + (0.0 if hw_l is None else np.sin(phi) * hw_l))
        band_n = float(np.mean(np.sqrt(np.sum((p_l - core.mw) ** 2, axis=1)) / core.nw))
        nrmse[label] = {"grip": grip_n, "wrist": wrist_n, "all": 0.5 * (grip_n + wrist_n),
                        "wrist_band": band_n}
    nrmse["statistic"] = "mean over used strokes of ||p - m|| / ||m||"
    nrmse["wrist_band_statistic"] = ("the same for the wrist as the fit sees it: in band_hz "
                                     "and wrist_window_s (the first mode's band)")

    profile = pd.DataFrame({
        "total_multiplier": np.exp(ln_grid),
        "grip_cost": curves["grip"].sum(axis=0),
        "wrist_cost": core.wrist_cost(curves, np.ones((1, n)))[0],
    })
    optimizer = {"success": bool(solution["success"]), "message": solution["message"],
                 "nfev": int(solution["nfev"]), "cost": float(solution["cost"]),
                 "predictor_calls": core.calls}
    return FitResult(
        racket=strokes.racket, source=strokes.path, method=method,
        hand_held_multiplier=theta["hand_held_multiplier"],
        hand_held_multiplier_ci95=ci["hand_held_multiplier"],
        wrist_multiplier=theta["wrist_multiplier"],
        wrist_multiplier_ci95=ci["wrist_multiplier"],
        arm_mass_kg=theta["arm_mass_kg"], arm_mass_kg_ci95=ci.get("arm_mass_kg"),
        wrist_gain=theta["wrist_gain"], wrist_gain_ci95=ci.get("wrist_gain"),
        frequency_scale=theta["frequency_scale"],
        frequency_scale_ci95=ci.get("frequency_scale"),
        strokes=table, metrics=metrics, nrmse=nrmse, t_s=used_set.t_s.copy(),
        grip_residual_m_s2=fitted_pred[0] - used_set.grip_m_s2,
        wrist_residual_m_s2=fitted_pred[1] - used_set.wrist_m_s2,
        bootstrap=boot_table, profile=profile, optimizer=optimizer, settings=settings,
        provenance=dict(provenance or {}),
        wrist_phase_deg=theta["wrist_phase_deg"], wrist_phase_deg_ci95=ci.get("wrist_phase_deg"),
    )


def _wrap_deg(x):
    """Angles in degrees wrapped to [-180, 180)."""
    return (np.asarray(x, float) + 180.0) % 360.0 - 180.0


def _solve2(pp, ph, hh, pm, hm):
    """The two-column least squares ``m ~ a p + b h`` from the sums <p,p>, <p,h>, <h,h>,
    <p,m>, <h,m> (arrays, elementwise): returns (a, b, explained), ``explained`` the part
    of <m,m> the fit takes away (a <p,m> + b <h,m>). With h None (no phase), one column."""
    pp = np.asarray(pp, float)
    if ph is None:
        with np.errstate(invalid="ignore", divide="ignore"):
            a = np.where(pp > 0, pm / np.where(pp > 0, pp, 1.0), 0.0)
        return a, np.zeros_like(a), a * pm
    det = pp * hh - ph * ph
    ok = (pp > 0) & (det > 1e-9 * pp * hh)
    safe = np.where(ok, det, 1.0)
    a = np.where(ok, (hh * pm - ph * hm) / safe, np.where(pp > 0, pm / np.where(pp > 0, pp, 1.0),
                                                           0.0))
    b = np.where(ok, (pp * hm - ph * pm) / safe, 0.0)
    return a, b, a * pm + b * hm


def _gain_phase(a, b, phase: bool):
    """(gain, phase_deg) from the linear coefficients a = g cos(phi), b = g sin(phi): the
    gain >= 0 with the phase in [-180, 180), or without a phase the signed gain a."""
    if not phase:
        return np.asarray(a, float), np.zeros_like(np.asarray(a, float))
    return np.hypot(a, b), np.degrees(np.arctan2(b, a))


class _Core:
    """The numerics shared by the grid, the least squares and the bootstrap (one session).

    With ``fit_wrist_phase`` the wrist prediction is ``a y + b H[y]`` (y the predicted wrist
    signal as filtered for the cost, H[y] its quadrature, ``compare.quadrature``), the
    coefficients solved in closed form (per stroke with ``stroke_amplitude``, else per
    session), so every sum over the wrist window comes in five: <y,y>, <y,m>, <H,H>, <y,H>,
    <H,m> (and <m,m>)."""

    _WRIST_KEYS = ("wrist_pp", "wrist_pm", "wrist_hh", "wrist_ph", "wrist_hm")

    def __init__(self, used: StrokeSet, predictor, step: int, fit_wrist_gain: bool,
                 band_hz=None, fit_frequency: bool = False, top: float = np.inf,
                 stroke_amplitude: bool = False, cost_window_s=None, wrist_window_s=None,
                 energy_weights: bool = False, fit_wrist_phase: bool = False):
        self.predictor = predictor
        self.top = top
        self.stroke_amplitude = stroke_amplitude
        self.phase = bool(fit_wrist_phase)
        self.table = used.table
        self.t_s = used.t_s[::step]
        self.fs_fit = used.fs_hz / step
        self.sos = None
        mg, mw = used.grip_m_s2, used.wrist_m_s2
        self.mg_raw, self.mw_raw = mg[:, ::step], mw[:, ::step]
        if band_hz is not None:
            lo, hi = float(band_hz[0]), float(band_hz[1])
            fs_fit = used.fs_hz / step
            if not (0 <= lo < hi < 0.45 * fs_fit):
                raise FitError(f"band_hz must satisfy 0 <= low < high < 0.45 x the fit rate "
                               f"{fs_fit:g} Hz, got {band_hz}")
            kind, edges = ("lowpass", hi) if lo == 0 else ("bandpass", (lo, hi))
            # measured and predicted go through the same steps: taken at the fit rate, then
            # filtered there (the same filter, the same edge handling). What the subsampling
            # folds down lies above the fit rate's Nyquist frequency, so it lands outside the
            # band (which is below 0.45 x the fit rate) and the filter removes it.
            self.sos = butter(4, edges, btype=kind, fs=fs_fit, output="sos")
            mg = sosfiltfilt(self.sos, mg[:, ::step], axis=1)
            mw = sosfiltfilt(self.sos, mw[:, ::step], axis=1)
        else:
            mg, mw = mg[:, ::step], mw[:, ::step]
        masks = []
        for window in (cost_window_s, wrist_window_s if wrist_window_s is not None
                       else cost_window_s):
            keep = np.ones(self.t_s.size, bool)
            if window is not None:
                keep = (self.t_s >= window[0]) & (self.t_s <= window[1])
                if keep.sum() < 16:
                    raise FitError(f"cost window {window} keeps {keep.sum()} samples of the "
                                   f"window {self.t_s[0]:g} to {self.t_s[-1]:g} s")
            masks.append(keep)
        self.keep, self.keep_w = masks
        self.mg = mg[:, self.keep]
        self.mw = mw[:, self.keep_w]
        self.ng = np.sqrt(np.sum(self.mg ** 2, axis=1))
        self.nw = np.sqrt(np.sum(self.mw ** 2, axis=1))
        self.energy_weights = energy_weights
        # per-stroke weights of the cost: 1 (each stroke counts the same), or its share of
        # the signal energy in the cost window (relative to the median stroke)
        self.wg = self._weights(self.ng ** 2)
        self.ww = self._weights(self.nw ** 2)
        if np.any(self.ng == 0) or np.any(self.nw == 0):
            raise StrokeError("a used stroke has an all-zero grip or wrist window")
        self.fit_wrist_gain = fit_wrist_gain
        self.fit_frequency = fit_frequency
        self.calls = 0

    def _weights(self, energy):
        if not self.energy_weights:
            return np.ones_like(energy)
        return energy / np.median(energy)

    def _quadrature(self, x):
        # x is already filtered as the cost wants it: the quadrature of x itself
        return quadrature(x, self.fs_fit, None)

    def predict(self, hand, wrist, arm, fscale=1.0):
        """Grip and wrist predictions as the cost sees them (filtered, in their windows),
        and the wrist's quadrature (None without a wrist phase)."""
        self.calls += 1
        hand = min(hand, self.top)
        wrist = min(wrist, self.top / hand)  # keeps every damping ratio below 1
        extra = {"frequency_scale": fscale} if (self.fit_frequency or fscale != 1.0) else {}
        grip, wr = self.predictor(
            self.table["speed_m_s"].to_numpy(float), self.table["x_mm"].to_numpy(float),
            self.table["y_mm"].to_numpy(float), self.t_s, hand_multiplier=hand,
            wrist_multiplier=wrist, arm_mass_kg=arm, **extra)
        grip, wr = np.asarray(grip, float), np.asarray(wr, float)
        if self.sos is not None:
            grip = sosfiltfilt(self.sos, grip, axis=1)
            wr = sosfiltfilt(self.sos, wr, axis=1)
        hw = self._quadrature(wr)[:, self.keep_w] if self.phase else None
        return grip[:, self.keep], wr[:, self.keep_w], hw

    @staticmethod
    def _free_amplitude_cost(p, m, norm2):
        """Per row: the cost with the row's own best amplitude c = <p,m>/<p,p>:
        1 - <p,m>^2 / (|p|^2 |m|^2), i.e. one minus the squared (uncentred) correlation.

        c may take either sign: the wrist sensor sits behind the wrist joint and the soft
        tissue, whose resonances lie below the first mode, so in that band it may well move
        against the handle."""
        pm = np.sum(p * m, axis=1)
        pp = np.sum(p * p, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            explained = np.where(pp > 0, pm ** 2 / (pp * norm2), 0.0)
        return 1.0 - explained

    def _wrist_sums(self, pw, hw) -> dict:
        """Per stroke: the wrist sums of the module's class notes, over <m,m>."""
        n2 = self.nw ** 2
        out = {"wrist_pp": np.sum(pw * pw, axis=1) / n2,
               "wrist_pm": np.sum(pw * self.mw, axis=1) / n2}
        if hw is not None:
            out.update(wrist_hh=np.sum(hw * hw, axis=1) / n2,
                       wrist_ph=np.sum(pw * hw, axis=1) / n2,
                       wrist_hm=np.sum(hw * self.mw, axis=1) / n2)
        return out

    @staticmethod
    def _solve_sums(s: dict):
        if "wrist_hh" in s:
            return _solve2(s["wrist_pp"], s["wrist_ph"], s["wrist_hh"], s["wrist_pm"],
                           s["wrist_hm"])
        return _solve2(s["wrist_pp"], None, None, s["wrist_pm"], None)

    def wrist_free_cost(self, pw, hw) -> np.ndarray:
        """Per stroke: the normalised wrist cost with the stroke's own amplitude (and phase)."""
        if hw is None:
            return self.ww * self._free_amplitude_cost(pw, self.mw, self.nw ** 2)
        _, _, explained = self._solve_sums(self._wrist_sums(pw, hw))
        return self.ww * (1.0 - explained)

    def grip_cost(self, pg) -> np.ndarray:
        if self.stroke_amplitude:
            return self.wg * self._free_amplitude_cost(pg, self.mg, self.ng ** 2)
        return self.wg * np.sum((pg - self.mg) ** 2, axis=1) / self.ng ** 2

    def amplitudes(self, pg, pw, hw=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Each stroke's best amplitude factor on the prediction (grip, wrist; signed without
        a wrist phase, else the wrist's is >= 0) and its wrist phase (degrees; 0 without)."""
        pp = np.sum(pg * pg, axis=1)
        cg = np.sum(pg * self.mg, axis=1) / np.where(pp > 0, pp, 1.0)
        a, b, _ = self._solve_sums(self._wrist_sums(pw, hw))
        cw, phase = _gain_phase(a, b, hw is not None)
        return cg, cw, phase

    def session_wrist(self, pw, hw, weights=None) -> tuple[float, float]:
        """The session's wrist gain and phase (degrees): least squares over every stroke's
        wrist window, each stroke's residual normalised by its measured norm and weighted as
        in the cost."""
        s = self._wrist_sums(pw, hw)
        w = self.ww if weights is None else self.ww * weights
        total = {k: np.sum(w * v) for k, v in s.items()}
        a, b, _ = self._solve_sums(total)
        gain, phase = _gain_phase(a, b, hw is not None)
        return float(gain), float(phase)

    def curves(self, ln_grid, arm, fscale) -> dict:
        n = self.mg.shape[0]
        keys = self._WRIST_KEYS if self.phase else self._WRIST_KEYS[:2]
        out = {k: np.empty((n, ln_grid.size)) for k in ("grip", "wrist_free") + keys}
        for j, ln_g in enumerate(ln_grid):
            # wrist multiplier 1: the wrist is then damped by the same total multiplier
            pg, pw, hw = self.predict(float(np.exp(ln_g)), 1.0, arm, fscale)
            out["grip"][:, j] = self.grip_cost(pg)
            for k, v in self._wrist_sums(pw, hw).items():
                out[k][:, j] = self.ww * v
            out["wrist_free"][:, j] = self.wrist_free_cost(pw, hw)
        return out

    def frequency_search(self, params, *, span: float = 0.015, xatol: float = 2e-4) -> float:
        """The frequency scale that minimises the grip cost within ``span`` of the start."""
        from scipy.optimize import minimize_scalar

        s0 = float(params["frequency_scale"])
        lo = max(_BOUNDS["frequency_scale"][0], s0 * (1 - span))
        hi = min(_BOUNDS["frequency_scale"][1], s0 * (1 + span))

        def cost(scale):
            pg, _, _ = self.predict(params["hand_held_multiplier"], params["wrist_multiplier"],
                                    params["arm_mass_kg"], float(scale))
            return float(np.sum(self.grip_cost(pg)))

        result = minimize_scalar(cost, bounds=(lo, hi), method="bounded",
                                 options={"xatol": xatol * s0})
        return float(result.x)

    def settings_curves(self, ln_grid, arm, fscale, settings) -> list:
        """Cost curves (as ``curves``) for several analysis settings at once: ``settings`` is
        a list of (band_hz, start_s, wrist_start_s); the predictor runs once per grid point,
        the filtering (and the wrist's quadrature) and the window are applied afterwards for
        every setting."""
        raw_g, raw_w = [], []
        extra = {"frequency_scale": fscale} if (self.fit_frequency or fscale != 1.0) else {}
        table = self.table
        for ln_g in ln_grid:
            self.calls += 1
            hand = min(float(np.exp(ln_g)), self.top)
            pg, pw = self.predictor(
                table["speed_m_s"].to_numpy(float), table["x_mm"].to_numpy(float),
                table["y_mm"].to_numpy(float), self.t_s, hand_multiplier=hand,
                wrist_multiplier=1.0, arm_mass_kg=arm, **extra)
            raw_g.append(np.asarray(pg, float))
            raw_w.append(np.asarray(pw, float))
        raw = {"grip": np.stack(raw_g, axis=1), "wrist": np.stack(raw_w, axis=1)}  # (n, grid, t)
        measured = {"grip": self.mg_raw, "wrist": self.mw_raw}
        out = [None] * len(settings)
        by_band: dict = {}
        for i, (band, start, start_w) in enumerate(settings):
            by_band.setdefault(tuple(band), []).append((i, start, start_w))
        for band, items in by_band.items():
            sos = butter(4, band, btype="bandpass", fs=self.fs_fit, output="sos")
            sums = {}
            for name in ("grip", "wrist"):
                p = sosfiltfilt(sos, raw[name], axis=-1)
                m = sosfiltfilt(sos, measured[name], axis=-1)[:, None, :]
                products = [p * p, p * m, np.broadcast_to(m * m, p.shape)]
                if name == "wrist" and self.phase:
                    h = self._quadrature(p)
                    products += [h * h, p * h, h * m]
                # sums over t >= start, for every start at once: reversed cumulative sums
                sums[name] = [np.cumsum(x[..., ::-1], axis=-1)[..., ::-1] for x in products]
            for i, start, start_w in items:
                k = int(np.searchsorted(self.t_s, start))
                kw = int(np.searchsorted(self.t_s, start_w))
                if max(k, kw) >= self.t_s.size - 16:
                    raise FitError(f"a cost window from {max(start, start_w)} s leaves too few "
                                   "samples")
                pp, pm, mm = (x[..., k] for x in sums["grip"])
                if self.stroke_amplitude:
                    grip = 1.0 - np.where(pp > 0, pm ** 2 / (pp * mm), 0.0)
                else:
                    grip = (pp - 2 * pm + mm) / mm
                wsum = [x[..., kw] for x in sums["wrist"]]
                wmm = wsum[2]
                s = {"wrist_pp": wsum[0] / wmm, "wrist_pm": wsum[1] / wmm}
                if self.phase:
                    s.update(wrist_hh=wsum[3] / wmm, wrist_ph=wsum[4] / wmm,
                             wrist_hm=wsum[5] / wmm)
                _, _, explained = self._solve_sums(s)
                wg = self._weights(mm[:, 0])[:, None]
                ww = self._weights(wmm[:, 0])[:, None]
                out[i] = {"grip": wg * grip, "wrist_free": ww * (1.0 - explained),
                          **{key: ww * v for key, v in s.items()}}
        return out

    def stroke_nrmse(self, params) -> np.ndarray:
        pg, _, _ = self.predict(params["hand_held_multiplier"], params["wrist_multiplier"],
                                params["arm_mass_kg"], params["frequency_scale"])
        return np.sqrt(np.maximum(self.grip_cost(pg) / self.wg, 0.0))

    def _summed(self, curves, weights) -> dict:
        return {k: weights @ curves[k] for k in self._WRIST_KEYS if k in curves}

    def wrist_cost(self, curves, weights) -> np.ndarray:
        if self.stroke_amplitude:
            return weights @ curves["wrist_free"]
        s = self._summed(curves, weights)
        total = weights.sum(axis=1, keepdims=True)
        if self.fit_wrist_gain:
            if self.phase:
                # the best (a, b) of the session; the cost at it is total - explained
                _, _, explained = self._solve_sums(s)
                return total - explained
            # the best gain is b/a; the cost at it is total - b^2/a (only for b > 0)
            a_w, b_w = s["wrist_pp"], s["wrist_pm"]
            return total - np.where(b_w > 0, b_w ** 2 / a_w, 0.0)
        return s["wrist_pp"] - 2 * s["wrist_pm"] + total

    def grid_estimates(self, ln_grid, curves, weights) -> dict:
        ln_a, edge_a = _parabolic_min(ln_grid, weights @ curves["grip"])
        ln_c, edge_c = _parabolic_min(ln_grid, self.wrist_cost(curves, weights))
        s = {k: _interp_rows(ln_c, ln_grid, v) for k, v in self._summed(curves, weights).items()}
        a, b, _ = self._solve_sums(s)
        gain, phase = _gain_phase(a, b, self.phase)
        return {"ln_a": ln_a, "ln_c": ln_c, "edge_a": edge_a, "edge_c": edge_c, "gain": gain,
                "phase": phase}

    def least_squares(self, free, x0: dict, *, weights=None, max_nfev=None) -> dict:
        """Least squares over the nonlinear parameters ``free`` (log space); the wrist's
        linear coefficients (per stroke with ``stroke_amplitude``, else the session's gain
        and phase when they are fitted) are solved for at every evaluation (variable
        projection) and returned in ``params`` (``wrist_gain``, ``wrist_phase_deg``)."""
        fixed = dict(x0)
        sw = None if weights is None else np.sqrt(np.asarray(weights, float))[:, None]
        bw = None if weights is None else np.asarray(weights, float)

        def unpack(z):
            params = dict(fixed)
            params.update({k: float(np.exp(v)) for k, v in zip(free, z)})
            return params

        def wrist_prediction(p, pw, hw):
            if self.stroke_amplitude:
                a, b, _ = self._solve_sums(self._wrist_sums(pw, hw))
                return a[:, None] * pw + (0.0 if hw is None else b[:, None] * hw), None
            if self.fit_wrist_gain:
                s = self._wrist_sums(pw, hw)
                w = self.ww if bw is None else self.ww * bw
                a, b, _ = self._solve_sums({k: np.sum(w * v) for k, v in s.items()})
                return a * pw + (0.0 if hw is None else b * hw), (a, b)
            return p["wrist_gain"] * pw, None

        def residuals(z):
            p = unpack(z)
            pg, pw, hw = self.predict(p["hand_held_multiplier"], p["wrist_multiplier"],
                                      p["arm_mass_kg"], p["frequency_scale"])
            if self.stroke_amplitude:
                # variable projection: each stroke's amplitudes are solved for, not searched
                cg, _, _ = self.amplitudes(pg, pw, None)
                rg = (cg[:, None] * pg - self.mg) / self.ng[:, None]
            else:
                rg = (pg - self.mg) / self.ng[:, None]
            rw = (wrist_prediction(p, pw, hw)[0] - self.mw) / self.nw[:, None]
            rg = rg * np.sqrt(self.wg)[:, None]
            rw = rw * np.sqrt(self.ww)[:, None]
            if sw is not None:
                rg, rw = rg * sw, rw * sw
            return np.concatenate([rg.ravel(), rw.ravel()])

        z0 = np.log([x0[k] for k in free])
        lo = np.log([_BOUNDS[k][0] for k in free])
        hi = np.log([_BOUNDS[k][1] for k in free])
        z0 = np.clip(z0, lo + 1e-9, hi - 1e-9)
        sol = least_squares(residuals, z0, bounds=(lo, hi), method="trf", x_scale=1.0,
                            diff_step=1e-4, xtol=1e-8, ftol=1e-10, max_nfev=max_nfev)
        params = unpack(sol.x)
        if self.fit_wrist_gain and not self.stroke_amplitude:
            _, pw, hw = self.predict(params["hand_held_multiplier"], params["wrist_multiplier"],
                                     params["arm_mass_kg"], params["frequency_scale"])
            a, b = wrist_prediction(params, pw, hw)[1]
            gain, phase = _gain_phase(a, b, self.phase)
            params["wrist_gain"] = float(gain)
            params["wrist_phase_deg"] = float(phase)
        return {"params": params, "success": sol.success, "message": str(sol.message),
                "nfev": sol.nfev, "cost": sol.cost}
