"""The hand-held damping multiplier and the wrist multiplier fitted to measured strokes.

Model (docs/physics.rst section 2): the grip signal is the predictor's with every mode's damping
``zeta' = a zeta`` (``a`` the hand-held multiplier), the wrist signal the same model with
``zeta'' = b zeta'`` (``b`` the wrist multiplier), optionally scaled by a wrist gain ``g``
and turned by a transmission phase ``phi``: the wrist prediction is
``g (cos(phi) y + sin(phi) H[y])``, y the paper's wrist waveform and H[y] its quadrature in
the fit's band (``predict.filters``), and with the arm's equivalent mass ``M_H`` free.

The phase is there because a wrist accelerometer does not sit on the handle: it rides over
the wrist joint on the hand, through the grip, the hand, the skin and the strap, and in the
first mode's band it may carry that mode far out of phase with the grip. A signed gain alone
cannot fit a signal in quadrature. A Hilbert transform rather than a time delay keeps the
wrist prediction linear in ``(g cos(phi), g sin(phi))``, so both solve in closed form.

Use::

    fit = MultiplierFit(FitOptions(n_boot=400)).fit(strokes, predictor)
    fit.hand_multiplier.value, fit.hand_multiplier.ci95
    fitted = fit.predictor()          # the predictor at the fitted knobs

Notes
-----
Least squares (``scipy.optimize.least_squares``, parameters in log space) over all used
strokes of a session of the residuals ``(p - m) / ||m||`` of every stroke's grip and wrist
windows (``cost.SessionCost``), with two objectives (``FitOptions.objective``):

- ``decay`` (the default): the decay of the first mode, what the paper's multipliers are
  about. Grip and wrist are band-passed around it (``options.DECAY_BAND``), only the free
  decay enters (``GRIP_START_S``, ``WRIST_START_S``), every stroke has its own amplitude
  factors (solved in closed form: variable projection) and weighs by its signal energy, and
  one scale on the modal frequencies is fitted first by a bounded 1-D search of the grip
  cost, starting from the strokes' free-decay frequency.
- ``waveform``: the whole windows with the model's amplitudes, each stroke weighing the same.

With the arm mass fixed the problem separates: the grip depends on ``a`` only, the wrist on
``c = a b`` (and linearly on the gain). The predictor is evaluated on a log grid of the total
multiplier (``options.GRID``), which gives every stroke's cost curve; the least squares
starts from the grid's minimum. The 95 % intervals are a percentile bootstrap over strokes
(resampled with replacement, the multipliers re-estimated on the cost curves), shifted by
the difference between the least-squares and the grid estimate of the full sample; with the
decay objective every replicate also draws its analysis settings (window start -4 to +4 ms,
band narrower or wider), and an interval reaches the estimate where the replicates of the
other settings leave it outside (``_interval``). With the arm mass free, each replicate is a
warm-started refit.

The wrist phase reported is the session's two-column least squares on the signals of the
fit (in the band and the wrist window) at the fitted multipliers; the wrist gain the
session's least squares over the whole, unfiltered windows at the fitted multipliers and
phase. Why the wrist window starts late: ``NOTES.md`` beside this module.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import pandas as pd
from tqdm import tqdm

from ident.frf import PASSBAND_FRACTION
from ident.robust import robust_sd
from predict.predictor import KNOB_NAMES
from predict.validation.compare import (
    align_to_prediction,
    compare_strokes,
    predict_for,
    reject_uncovered,
)
from predict.validation.cost import SessionCost, wrap_deg
from predict.validation.handarm import aligned_strokes, fit_hand_arm
from predict.validation.options import (
    BOUNDS,
    DECAY_BAND,
    FIT_RATE_HZ,
    GRID,
    GRIP_START_S,
    LINEAR,
    OUTLIER_Z,
    WRIST_START_S,
    FitError,
    FitOptions,
)
from predict.validation.result import Estimate, FitResult
from predict.validation.strokes import StrokeSet, free_decay

_METRICS = ("nrmse", "corr", "pp_error_rel", "t_peak_error_s")
#: the bootstrap's shifts of the cost windows' start with the decay objective (s)
_START_SHIFTS_S = (-0.004, -0.002, 0.0, 0.002, 0.004)


@dataclass(frozen=True)
class _Plan:
    """The fit's settings as resolved for one session and predictor (``_plan``)."""

    start: dict          # start values, FIT.json names (the default predictor)
    x_start: dict        # the same with the frequency scale from the free decay
    free: list           # fitted quantities, FIT.json names
    band_hz: tuple | None
    grip_window_s: tuple | None
    wrist_window_s: tuple | None
    stroke_amplitude: bool
    energy_weights: bool
    max_total: float     # the largest total multiplier that keeps every damping ratio < 1
    grid: tuple          # (low, high, n) of the total multiplier
    step: int            # every step-th sample enters the cost

    @property
    def ln_grid(self) -> np.ndarray:
        return np.linspace(np.log(self.grid[0]), np.log(self.grid[1]), int(self.grid[2]))


class MultiplierFit:
    """The damping multipliers of a predictor fitted to one session's strokes.

    ``MultiplierFit(options).fit(strokes, predictor)`` returns a ``FitResult``. The
    predictor is a ``predict.Predictor`` (or an object with its ``method``, ``f_hz``,
    ``zeta``, ``with_knobs``, ``predict`` and ``covers``); its own knobs are not used: the
    fit sets every one of them, starting from ``options``.

    Parameters
    ----------
    options : FitOptions, optional
        What the fit frees and how it estimates (None: ``FitOptions()``).
    """

    def __init__(self, options: FitOptions | None = None):
        self.options = FitOptions() if options is None else options

    def fit(self, strokes: StrokeSet, predictor, *, provenance: dict | None = None,
            progress: bool = False) -> FitResult:
        """Fit the multipliers (and what ``options`` frees) to the used strokes.

        Parameters
        ----------
        strokes : StrokeSet
            The strokes of one session (:func:`predict.validation.extract_strokes`); the
            rejected ones stay rejected, with their reasons.
        predictor : predict.Predictor
            The modal predictor to fit (``kawazoe`` or ``convolution``; its racket and model);
            its own knobs are not used, the fit starts from ``options``.
        provenance : dict, optional
            Written into FIT.json's ``provenance`` (the strokes' and the model's files).
        progress : bool
            Show the fit's stages on stderr.

        Returns
        -------
        FitResult
            Each fitted quantity as an ``Estimate`` (value, 95 % interval, fitted or held),
            the strokes used and rejected with reasons, per-stroke metrics, the residuals and
            the hand-arm models (``options.fit_hand_arm``); ``to_dict()`` is FIT.json.

        Raises
        ------
        FitError
            Too few usable strokes, or an option the strokes cannot support (the message
            names the recording)."""
        options = self.options
        with tqdm(desc="fit", bar_format="{desc} [{elapsed}]", disable=not progress,
                  leave=False) as bar:
            def stage(message: str) -> None:
                bar.set_description_str(f"fit: {message}", refresh=False)
                bar.update(1)

            work = _covered(strokes, predictor)
            plan = _plan(options, work, predictor)
            if options.fit_frequency:
                stage(f"frequency scale from the free decay: {plan.x_start['frequency_scale']:.4f}")
            stage(f"aligning {work.n_used} strokes on the predicted grip pulse")
            work = _aligned(work, predictor, plan.x_start)
            fitted = _estimate(options, plan, work, predictor, strokes.path, stage)
            used, cost, curves, est, theta = (fitted.used, fitted.cost, fitted.curves,
                                              fitted.grid, fitted.theta)
            theta = _clipped(theta, plan)
            # the fitted multipliers' signals as the cost sees them (the gain and the phase
            # do not change them): for the phase, the amplitudes and the band's NRMSE
            signals = cost.predict(theta["hand_multiplier"], theta["wrist_multiplier"],
                                   theta["arm_mass_kg"], theta["frequency_scale"])
            theta = _linear_terms(options, plan, used, cost, theta, signals, predictor)
            stage(f"bootstrap: {options.n_boot} replicates")
            boot = _bootstrap(options, plan, cost, curves, est, theta, used.n_used)
            stage("metrics of the fitted and the default predictor")
            result = _result(fitted, theta=theta, signals=signals, boot=boot, options=options,
                             plan=plan, strokes=strokes, predictor=predictor,
                             provenance=provenance)
            if options.fit_hand_arm:
                stage("the hand-arm transmissions")
                result = result.with_hand_arm(
                    fit_hand_arm(aligned_strokes(strokes, result), result.predictor()))
            return result


# ---------------------------------------------------------------------- the steps
def _covered(strokes: StrokeSet, predictor) -> StrokeSet:
    """Strokes the predictor cannot answer rejected; at least 3 usable ones, or an error."""
    _require_three(strokes, strokes.path)
    work = reject_uncovered(strokes, predictor)
    _require_three(work, strokes.path)
    return work


def _require_three(strokes: StrokeSet, path) -> None:
    if strokes.n_used < 3:
        raise FitError(f"{path}: {strokes.n_used} usable strokes, at least 3 are needed to fit "
                       f"(rejected: {strokes.rejected_by_reason()})")


def _frequency_start(strokes: StrokeSet, predictor) -> float:
    """Hand-held over model frequency of the first mode, from the strokes' free decay."""
    f_model = np.asarray(predictor.f_hz, float)
    if f_model.size == 0:
        return 1.0
    decay = free_decay(strokes, float(f_model[0]))
    good = decay["f_hz"][np.isfinite(decay["f_hz"]) & (decay["r2"] > 0.9)]
    if len(good) < 3:
        return 1.0
    lo, hi = BOUNDS["frequency_scale"]
    return float(np.clip(np.median(good) / float(f_model[0]), lo * 1.01, hi / 1.01))


def _plan(options: FitOptions, work: StrokeSet, predictor) -> _Plan:
    """The settings of this session's fit: start values, band, windows, grid, decimation."""
    start = options.start.values()
    zeta = np.asarray(predictor.zeta, float)
    max_total = 0.95 / float(np.max(zeta)) if zeta.size and np.max(zeta) > 0 else np.inf
    g_lo, g_hi, g_n = GRID
    if g_hi > max_total:
        g_hi = max_total
        if not g_lo < g_hi:
            raise FitError(f"the model's largest damping ratio {np.max(zeta):.3g} leaves no "
                           f"room for multipliers above {g_lo}")
    x_start = dict(start)
    if options.fit_frequency:
        x_start["frequency_scale"] = _frequency_start(work, predictor)
    band_hz, grip_window_s, wrist_window_s = options.band_hz, None, None
    if options.decay:
        if band_hz is None:
            f_model = np.asarray(predictor.f_hz, float)
            if f_model.size == 0:
                raise FitError("objective 'decay' needs band_hz, or a predictor with the "
                               "model's frequencies (f_hz)")
            f1 = float(f_model[0]) * x_start["frequency_scale"]
            band_hz = (DECAY_BAND[0] * f1, DECAY_BAND[1] * f1)
        grip_window_s = (GRIP_START_S, np.inf)
        wrist_window_s = (WRIST_START_S, np.inf)
    return _Plan(start=start, x_start=x_start, free=options.free, band_hz=band_hz,
                 grip_window_s=grip_window_s, wrist_window_s=wrist_window_s,
                 stroke_amplitude=options.decay, energy_weights=options.decay,
                 max_total=max_total, grid=(float(g_lo), float(g_hi), int(g_n)),
                 step=max(1, int(work.fs_hz // FIT_RATE_HZ)))


def _knobs(params: dict, *, wrist_gain: float = 1.0, wrist_phase_deg: float = 0.0,
           wrist_phase_band_hz=None) -> dict:
    """Every knob of the predictor, from the fitted quantities (knob names) and the wrist's
    gain and phase: the predictor's own knobs never leak into the fit."""
    modal = [name for name in KNOB_NAMES if name not in LINEAR]  # the gain and phase: given
    return {**{name: params[name] for name in modal}, "wrist_gain": wrist_gain,
            "wrist_phase_deg": wrist_phase_deg, "wrist_phase_band_hz": wrist_phase_band_hz}


def _aligned(work: StrokeSet, predictor, x_start: dict) -> StrokeSet:
    """Each impact time refined by cross-correlation with the start prediction's grip;
    strokes whose window is then incomplete rejected as ``gap``."""
    used_set = work.select(work.used)
    grip0, _ = predict_for(used_set, predictor.with_knobs(**_knobs(x_start)))
    aligned = align_to_prediction(used_set, grip0)
    t_new = work.table["t_impact_s"].to_numpy(float).copy()
    t_new[work.used] = aligned.table["t_impact_s"].to_numpy(float)
    work = work.with_impact_times(t_new)
    bad = work.used & ~(np.all(np.isfinite(work.grip_m_s2), axis=1)
                        & np.all(np.isfinite(work.wrist_m_s2), axis=1))
    if bad.any():
        work = work.with_rejections({s: "gap" for s in work.table.index[bad]},
                                    "window incomplete after alignment")
    return work


@dataclass(frozen=True)
class _Estimate:
    """What :func:`_estimate` hands to the rest of the fit."""

    used: StrokeSet     # the strokes the fit used
    cost: SessionCost   # their cost
    curves: dict        # the cost curves at the fitted arm mass and frequency scale
    grid: dict          # the grid estimates on those curves
    theta: dict         # the estimate (FIT.json's names)
    solution: dict      # the optimizer's answer
    work: StrokeSet     # the stroke set with the rejections


def _estimate(options: FitOptions, plan: _Plan, work: StrokeSet, predictor, path,
              stage) -> _Estimate:
    """The grid, the frequency search and the least squares; with outlier rejection, once
    more without the outliers (:class:`_Estimate`)."""
    ln_grid = plan.ln_grid
    x_start = dict(plan.x_start)
    for attempt in range(2):
        used = work.select(work.used)
        if used.n_used < 3:
            raise FitError(f"{path}: fewer than 3 strokes left after rejections "
                           f"({work.rejected_by_reason()})")
        cost = SessionCost(used, predictor, step=plan.step, band_hz=plan.band_hz,
                           max_total=plan.max_total, stroke_amplitude=plan.stroke_amplitude,
                           grip_window_s=plan.grip_window_s, wrist_window_s=plan.wrist_window_s,
                           energy_weights=plan.energy_weights,
                           wrist_gain=options.fit_wrist_gain, wrist_phase=options.wrist_phase)
        stage(f"cost curves of {used.n_used} strokes on {ln_grid.size} damping multipliers")
        curves = cost.curves(ln_grid, x_start["arm_mass_kg"], x_start["frequency_scale"])
        est = cost.grid_estimates(ln_grid, curves, np.ones((1, used.n_used)))
        x0 = dict(x_start)
        x0.update(hand_multiplier=float(np.exp(est["ln_a"][0])),
                  wrist_multiplier=float(np.exp(est["ln_c"][0] - est["ln_a"][0])),
                  wrist_gain=float(est["gain"][0]) if options.fit_wrist_gain else 1.0,
                  wrist_phase_deg=float(est["phase"][0]) if options.wrist_phase else 0.0)
        if options.fit_frequency:
            # a new frequency is a new face interpolation for the predictor, slow to set up,
            # so the scale gets its own bounded 1-D search (grip cost, the damping at its
            # current estimate), then stays fixed in the least squares
            x0["frequency_scale"] = cost.frequency_search(x0)
            stage(f"frequency scale {x0['frequency_scale']:.4f}")
        free_ls = _least_squares_free(plan)
        stage(f"least squares over {', '.join(free_ls)}")
        solution = cost.least_squares(free_ls, x0)
        theta = solution["params"]
        if not options.outliers or attempt == 1:
            break
        out = _outliers(cost.stroke_nrmse(theta))
        if not out.any():
            break
        ids = used.table.index[out]
        stage(f"rejecting {out.sum()} outlier strokes {list(map(int, ids))}")
        work = work.with_rejections(
            {s: "outlier_residual" for s in ids},
            f"grip NRMSE more than {OUTLIER_Z} robust standard deviations above the median")
        x_start.update({k: theta[k] for k in ("arm_mass_kg", "frequency_scale")})
    if (options.fit_arm_mass or options.fit_frequency) and options.refit_curves:
        # the curves again, at the fitted arm mass and frequencies, for the bootstrap
        curves = cost.curves(ln_grid, theta["arm_mass_kg"], theta["frequency_scale"])
        est = cost.grid_estimates(ln_grid, curves, np.ones((1, used.n_used)))
    if est["edge_a"][0] or est["edge_c"][0]:
        warnings.warn(f"{path}: the best damping multiplier lies at the edge of the grid "
                      f"{plan.grid}; the interval is not reliable", stacklevel=3)
    return _Estimate(used, cost, curves, est, theta, solution, work)


def _least_squares_free(plan: _Plan) -> list:
    """The quantities the least squares searches: the frequency scale has its own search and
    the wrist's gain and phase are solved in closed form."""
    return [k for k in plan.free if k != "frequency_scale" and k not in LINEAR]


def _outliers(nrmse: np.ndarray) -> np.ndarray:
    """Strokes whose grip NRMSE is far out of line (robust z-score above ``OUTLIER_Z``) and
    clearly worse in absolute terms (an exact model has tiny NRMSEs whose spread is only the
    noise)."""
    med = np.median(nrmse)
    mad = robust_sd(nrmse)
    z = (nrmse - med) / max(mad, 1e-12)
    return (z > OUTLIER_Z) & (nrmse > 2.0 * med) & (nrmse > med + 0.1)


def _clipped(theta: dict, plan: _Plan) -> dict:
    """The estimate with the multipliers clipped to the damping's limit: the cost is flat
    beyond the largest total multiplier (``SessionCost.predict`` clips there)."""
    theta = dict(theta)
    theta["hand_multiplier"] = min(theta["hand_multiplier"], plan.max_total)
    theta["wrist_multiplier"] = min(theta["wrist_multiplier"],
                                    plan.max_total / theta["hand_multiplier"])
    return theta


def _linear_terms(options: FitOptions, plan: _Plan, used: StrokeSet, cost: SessionCost,
                  theta: dict, signals: tuple, predictor) -> dict:
    """The session's wrist phase and gain at the fitted multipliers."""
    theta = dict(theta)
    theta["wrist_phase_deg"] = 0.0
    if options.wrist_phase:
        # the first mode's transmission (the band's): over the whole windows the rigid-body
        # pulse and the other modes, which it does not describe, would pull it
        _, pred_wrist, quad_wrist = signals
        _, theta["wrist_phase_deg"] = cost.session_wrist(pred_wrist, quad_wrist)
    if options.fit_wrist_gain:
        # the gain for the predictor as it is used: least squares of the normalised residuals
        # over the whole, unfiltered windows at the fitted multipliers and phase (a gain
        # fitted on the late window alone would carry the multiplier's error, extrapolated
        # over 40 ms of decay)
        at = predictor.with_knobs(**_knobs(theta, wrist_phase_deg=theta["wrist_phase_deg"],
                                           wrist_phase_band_hz=plan.band_hz))
        _, wrist_all = predict_for(used, at)
        norm2 = np.sum(used.wrist_m_s2 ** 2, axis=1)
        theta["wrist_gain"] = float(np.sum(np.sum(wrist_all * used.wrist_m_s2, axis=1) / norm2)
                                    / np.sum(np.sum(wrist_all ** 2, axis=1) / norm2))
    return theta


def _setting_variants(plan: _Plan, fs_fit_hz: float) -> list:
    """The bootstrap's analysis settings: (band_hz, grip start, wrist start)."""
    lo_b, hi_b = plan.band_hz
    bands = [(lo_b, hi_b), (lo_b * 7 / 6, hi_b * 0.9), (lo_b * 5 / 6, hi_b * 17 / 15)]
    spec = [(band, max(0.004, plan.grip_window_s[0] + d), max(0.004, plan.wrist_window_s[0] + d))
            for band in bands for d in _START_SHIFTS_S]
    return [s for s in spec if s[0][1] < PASSBAND_FRACTION * fs_fit_hz]


def _bootstrap(options: FitOptions, plan: _Plan, cost: SessionCost, curves: dict, est: dict,
               theta: dict, n: int) -> pd.DataFrame:
    """Replicates of the fitted quantities over strokes resampled with replacement."""
    rng = np.random.default_rng(options.seed)
    n_boot = int(options.n_boot)
    weights = rng.multinomial(n, np.full(n, 1.0 / n), size=n_boot).astype(float)
    if options.fit_arm_mass:
        free_ls = _least_squares_free(plan)
        rows = [cost.least_squares(free_ls, theta, weights=w, max_nfev=30)["params"]
                for w in weights]
        linear = [k for k in LINEAR if k in plan.free and not plan.stroke_amplitude]
        table = pd.DataFrame(rows)[free_ls + linear]
        if "wrist_phase_deg" in table:
            table["wrist_phase_deg"] = theta["wrist_phase_deg"] + wrap_deg(
                table["wrist_phase_deg"].to_numpy(float) - theta["wrist_phase_deg"])
        return table
    ln_grid = plan.ln_grid
    if options.vary_settings and options.decay:
        # the interval holds the estimate's sensitivity to the analysis settings too
        spec = _setting_variants(plan, cost.fs_fit)
        spec_curves = cost.settings_curves(ln_grid, theta["arm_mass_kg"],
                                           theta["frequency_scale"], spec)
        which = rng.integers(len(spec), size=n_boot)
        boot = {"ln_a": np.empty(n_boot), "ln_c": np.empty(n_boot),
                "gain": np.empty(n_boot), "phase": np.empty(n_boot)}
        for k in range(len(spec)):
            rows = which == k
            if rows.any():
                part = cost.grid_estimates(ln_grid, spec_curves[k], weights[rows])
                for key in boot:
                    boot[key][rows] = part[key]
    else:
        boot = cost.grid_estimates(ln_grid, curves, weights)
    shift_a = np.log(theta["hand_multiplier"]) - est["ln_a"][0]
    shift_c = (np.log(theta["hand_multiplier"] * theta["wrist_multiplier"])
               - est["ln_c"][0])
    a_b = np.exp(boot["ln_a"] + shift_a)
    b_b = np.exp(boot["ln_c"] + shift_c - boot["ln_a"] - shift_a)
    table = pd.DataFrame({"hand_multiplier": a_b, "wrist_multiplier": b_b})
    if options.fit_wrist_gain:
        # the replicates' gains on the fit's signals, rescaled to the whole-window gain
        table["wrist_gain"] = boot["gain"] * (theta["wrist_gain"] / est["gain"][0])
    if options.wrist_phase:
        # shifted like the multipliers, and unwrapped around the estimate
        table["wrist_phase_deg"] = theta["wrist_phase_deg"] + wrap_deg(
            boot["phase"] - est["phase"][0])
    return table


def _interval(replicates: np.ndarray, estimate: float) -> tuple[float, float]:
    """The 95 % interval of a fitted quantity: the 2.5 and 97.5 % points of its bootstrap
    replicates, widened to the estimate where they do not hold it.

    Notes
    -----
    With the decay objective every replicate also draws its analysis settings (``vary_settings``:
    three bands, five window starts), so the replicates are a mixture of fifteen, each centred
    on its own setting's estimate, and the estimate is the nominal setting's. Where the nominal
    setting lies at an edge of the others (the sample IS-10's ``kawazoe`` wrist multiplier:
    1.088, the other fourteen 0.935 to 1.076), fewer than 2.5 % of the replicates lie beyond it
    and the percentile interval ended before it ([0.934, 1.088) for 1.0882). The nominal setting
    is one of those the interval spans, so the interval reaches its estimate: an interval always
    holds its estimate (``Estimate`` refuses one that does not), and one that already did is
    unchanged.
    """
    lo = float(np.percentile(replicates, 2.5))
    hi = float(np.percentile(replicates, 97.5))
    return min(lo, float(estimate)), max(hi, float(estimate))


def _stroke_table(work: StrokeSet, used: StrokeSet, cost: SessionCost, signals: tuple,
                  metrics: pd.DataFrame, wrist_phase: bool) -> pd.DataFrame:
    """Every annotated stroke with its amplitudes (and phase) and the metrics of the fitted
    and the default predictor (``..._default``)."""
    pred_grip, pred_wrist, quad_wrist = signals
    amp_grip, amp_wrist, phase_wrist = cost.amplitudes(pred_grip, pred_wrist, quad_wrist)
    table = work.table.copy()
    table["grip_amplitude"] = np.nan
    table["wrist_amplitude"] = np.nan
    table.loc[used.table.index, "grip_amplitude"] = amp_grip
    table.loc[used.table.index, "wrist_amplitude"] = amp_wrist
    if wrist_phase:
        table["wrist_phase_deg"] = np.nan
        table.loc[used.table.index, "wrist_phase_deg"] = phase_wrist
    for label, suffix in (("fitted", ""), ("default", "_default")):
        for signal in ("grip", "wrist"):
            rows = metrics[(metrics["method"] == label) & (metrics["signal"] == signal)]
            for metric in _METRICS:
                column = f"{signal}_{metric}{suffix}"
                table[column] = np.nan
                table.loc[rows["stroke"].to_numpy(), column] = rows[metric].to_numpy(float)
    return table


def _nrmse_summary(metrics: pd.DataFrame, cost: SessionCost, signals: tuple, theta: dict,
                   start: dict) -> dict:
    """Mean per-stroke NRMSE of the fitted and the default predictor, whole windows and (for
    the wrist) as the fit sees it: in the band and the wrist window."""
    in_band = {}
    default_signals = cost.predict(start["hand_multiplier"], start["wrist_multiplier"],
                                   start["arm_mass_kg"], start["frequency_scale"])
    for label, params, phase, (_, pred_wrist, quad_wrist) in (
            ("fitted", theta, theta["wrist_phase_deg"], signals),
            ("default", start, 0.0, default_signals)):
        phi = np.deg2rad(phase)
        turned = params["wrist_gain"] * (np.cos(phi) * pred_wrist + (
            0.0 if quad_wrist is None else np.sin(phi) * quad_wrist))
        in_band[label] = float(np.mean(np.sqrt(np.sum((turned - cost.measured_wrist) ** 2, axis=1))
                                       / cost.wrist_norm))
    nrmse = {}
    for label in ("fitted", "default"):
        rows = metrics[metrics["method"] == label]
        grip_n = float(rows.loc[rows["signal"] == "grip", "nrmse"].mean())
        wrist_n = float(rows.loc[rows["signal"] == "wrist", "nrmse"].mean())
        nrmse[label] = {"grip": grip_n, "wrist": wrist_n, "all": 0.5 * (grip_n + wrist_n),
                        "wrist_band": in_band[label]}
    nrmse["statistic"] = "mean over used strokes of ||p - m|| / ||m||"
    nrmse["wrist_band_statistic"] = ("the same for the wrist as the fit sees it: in band_hz "
                                     "and wrist_window_s (the first mode's band)")
    return nrmse


def _settings(options: FitOptions, plan: _Plan, work: StrokeSet, predictor) -> dict:
    """What FIT.json records of how the fit was made."""
    def listed(window):
        return None if window is None else [float(v) for v in window]

    return {
        "method": str(predictor.method), "objective": options.objective, "free": plan.free,
        "energy_weights": plan.energy_weights, "stroke_amplitude": plan.stroke_amplitude,
        "wrist_phase": ("gain x (cos(phi) y + sin(phi) H[y]), H the quadrature of the "
                        "predicted wrist y in band_hz (whole signal if none)"
                        if options.wrist_phase else None),
        "initial": plan.start, "align": True,
        "reject_outliers": options.outliers, "outlier_z": OUTLIER_Z,
        "n_boot": int(options.n_boot), "seed": int(options.seed), "grid": list(plan.grid),
        "fit_rate_hz": FIT_RATE_HZ, "band_hz": listed(plan.band_hz),
        "cost_window_s": listed(plan.grip_window_s),
        "wrist_window_s": listed(plan.wrist_window_s), "decimation": plan.step,
        "ci_method": ("percentile bootstrap over strokes"
                      + (" (refits)" if options.fit_arm_mass else " (on the cost curves)")
                      + (" and analysis settings" if (options.vary_settings and options.decay
                                                      and not options.fit_arm_mass) else "")),
        "window_s": [float(work.t_s[0]), float(work.t_s[-1])],
        "strokes": dict(work.settings),
    }


def _result(fitted: _Estimate, *, theta: dict, signals, boot: pd.DataFrame,
            options: FitOptions, plan: _Plan, strokes: StrokeSet, predictor,
            provenance) -> FitResult:
    """The metrics of the fitted and the default predictor, and the FitResult: ``fitted``
    the estimate's strokes, cost and curves, ``theta`` the final estimate (clipped, with the
    linear terms), ``signals`` the cost's prediction at it, ``boot`` the replicates."""
    used, cost, curves, solution, work = (fitted.used, fitted.cost, fitted.curves,
                                          fitted.solution, fitted.work)
    fitted = predictor.with_knobs(**_knobs(theta, wrist_gain=theta["wrist_gain"],
                                           wrist_phase_deg=theta["wrist_phase_deg"],
                                           wrist_phase_band_hz=plan.band_hz))
    default = predictor.with_knobs(**_knobs(plan.start, wrist_gain=plan.start["wrist_gain"],
                                            wrist_phase_deg=0.0, wrist_phase_band_hz=None))
    fitted_pred = predict_for(used, fitted)
    metrics = compare_strokes(used, {"fitted": fitted_pred, "default": predict_for(used, default)})
    ci = {key: _interval(boot[key].to_numpy(float), theta[key]) for key in boot.columns}
    free = set(plan.free)
    estimates = {key: Estimate(theta[key], ci.get(key), key in free) for key in BOUNDS}
    profile = pd.DataFrame({
        "total_multiplier": np.exp(plan.ln_grid),
        "grip_cost": curves["grip"].sum(axis=0),
        "wrist_cost": cost.wrist_cost(curves, np.ones((1, used.n_used)))[0],
    })
    optimizer = {"success": bool(solution["success"]), "message": solution["message"],
                 "nfev": int(solution["nfev"]), "cost": float(solution["cost"]),
                 "predictor_calls": cost.calls}
    return FitResult(
        racket=strokes.racket, source=strokes.path, base=predictor, options=options,
        hand_multiplier=estimates["hand_multiplier"],
        wrist_multiplier=estimates["wrist_multiplier"], arm_mass_kg=estimates["arm_mass_kg"],
        wrist_gain=estimates["wrist_gain"], frequency_scale=estimates["frequency_scale"],
        wrist_phase_deg=estimates["wrist_phase_deg"], band_hz=plan.band_hz,
        strokes=_stroke_table(work, used, cost, signals, metrics, options.wrist_phase),
        metrics=metrics, nrmse=_nrmse_summary(metrics, cost, signals, theta, plan.start),
        t_s=used.t_s.copy(), grip_residual_m_s2=fitted_pred[0] - used.grip_m_s2,
        wrist_residual_m_s2=fitted_pred[1] - used.wrist_m_s2, bootstrap=boot,
        profile=profile, optimizer=optimizer, settings=_settings(options, plan, work, predictor),
        provenance=dict(provenance or {}),
    )
