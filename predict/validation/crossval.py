"""Held-out validation of the predictor's methods: k-fold over strokes, and the floor that the
annotation errors set.

Methods scored:

- ``kawazoe``: the paper's equation 2 as written, with the multipliers (and the frequency
  scale, the wrist's gain and phase) fitted by ``MultiplierFit``;
- ``convolution``: the exact modal response, fitted the same way;
- ``handarm``: the convolution predictor as fitted for the grip's modes, and the wrist and
  elbow (and a grip correction) through the hand-arm transmission identified from the
  strokes (``handarm``).

K-fold: the used strokes are split into ``folds`` groups at random (``seed``); everything
fitted from strokes (multipliers, frequency scale, gains, the hand-arm models) is fitted on
the other groups and scores the held-out one. Held-out strokes keep their extracted impact
times (the grip's onset near the annotation): they are not aligned on the prediction, since
that would fit a parameter to the data scored.

Metrics per held-out stroke and signal (``compare.waveform_metrics``): ``nrmse``, ``corr``
and the peak-to-peak of prediction and measurement. Per method and signal: the medians of
``nrmse`` and ``corr`` over strokes, ``pp_ratio`` the median of predicted over measured
peak-to-peak, ``pp_spearman`` the rank correlation of the two over strokes, and
``nrmse_in_sample`` (the same method fitted on all strokes and scored on them) beside it.

The floor, estimated without the truth: the predictor (the best method, fitted on all strokes)
at the annotated speed, place and time against itself at those perturbed by the annotation
uncertainties (``annotation_sd``: normal, independent), NRMSE median over strokes and draws;
combined in quadrature with the sensor noise (its level before the impact over the window's
RMS). A model cannot be expected to come closer to a measurement than that.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace

import numpy as np
import pandas as pd
from scipy.stats import spearmanr
from tqdm import tqdm

from predict.validation.compare import reject_uncovered, signals_for, waveform_metrics
from predict.validation.fit import MultiplierFit
from predict.validation.handarm import HandArm
from predict.validation.options import FitError, FitOptions, ValidationOptions
from predict.validation.strokes import StrokeSet

FORMAT = "wristshock-validation/1"
METHODS = ("kawazoe", "convolution", "handarm")
SIGNALS = ("grip", "wrist", "elbow")


def fold_of(n: int, folds: int, seed: int) -> np.ndarray:
    """The fold (0 .. folds-1) of each of ``n`` strokes, at random but balanced."""
    order = np.random.default_rng(seed).permutation(n)
    out = np.empty(n, int)
    for k, part in enumerate(np.array_split(order, folds)):
        out[part] = k
    return out


def fit_method(strokes: StrokeSet, predictor, method: str, n_boot: int):
    """The fitted predictor of ``method`` on ``strokes`` and, for ``handarm``, the hand-arm
    models identified on the strokes as the multiplier fit aligned them (else None)."""
    base = predictor.with_method("convolution" if method == "handarm" else method)
    options = FitOptions(n_boot=n_boot, fit_hand_arm=method == "handarm")
    fit = MultiplierFit(options).fit(strokes, base)
    return fit.predictor(hand_arm=False), fit.hand_arm


def predictions(strokes: StrokeSet, predictor, hand_arm: HandArm | None) -> dict:
    """Signal name -> predicted windows for every stroke of ``strokes``: the predictor's
    signals, with the ``handarm`` method where ``hand_arm`` is given."""
    if hand_arm is not None:
        predictor = predictor.with_hand_arm(hand_arm)
    return signals_for(strokes, predictor)


def _scores(strokes: StrokeSet, predicted: dict) -> pd.DataFrame:
    """One row a stroke and signal: nrmse, corr, pp of both."""
    frames = []
    for name, measured in strokes.signals.items():
        if name not in predicted:
            continue
        ok = np.all(np.isfinite(measured), axis=1)
        if not ok.any():
            continue
        m = waveform_metrics(strokes.t_s, measured[ok], np.asarray(predicted[name])[ok])
        m.insert(0, "stroke", strokes.table.index.to_numpy()[ok])
        m.insert(1, "signal", name)
        frames.append(m)
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def summary(scores: pd.DataFrame) -> dict:
    """Per signal: median nrmse and corr, pp_ratio, pp_spearman, n."""
    out = {}
    for name, rows in scores.groupby("signal", sort=False):
        ratio = rows["pp_predicted_m_s2"] / rows["pp_measured_m_s2"]
        rho = spearmanr(rows["pp_predicted_m_s2"], rows["pp_measured_m_s2"]).statistic \
            if len(rows) > 2 else float("nan")
        out[name] = {"nrmse": float(rows["nrmse"].median()), "corr": float(rows["corr"].median()),
                     "pp_ratio": float(ratio.median()), "pp_spearman": float(rho),
                     "n_strokes": int(len(rows))}
    return out


@dataclass(frozen=True, eq=False)
class ValidationResult:
    """Held-out figures per method and signal, the floor, and the per-stroke table."""

    racket: str
    source: str
    options: ValidationOptions
    folds: int             # 0: a given fit scored every stroke (``score_fit``)
    n_strokes_used: int
    methods: dict          # method -> signal -> figures
    floor: dict            # signal -> {"nrmse": ...}
    scores: pd.DataFrame   # held-out, one row a method, stroke and signal
    default_method: str
    provenance: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        from recordings.files import jsonable

        return jsonable({
            "format": FORMAT, "racket": self.racket, "source": self.source,
            "folds": self.folds, "n_strokes_used": self.n_strokes_used,
            "default_method": self.default_method, "methods": self.methods,
            "floor": self.floor, "annotation_sd": dict(self.options.annotation_sd),
            "options": asdict(self.options), "provenance": self.provenance,
        })


def best_method(methods: dict) -> str:
    """The method with the least held-out NRMSE summed over the signals every method has
    (grip and wrist), the elbow counted where a method has it."""
    def total(name):
        figures = methods[name]
        return sum(figures[s]["nrmse"] for s in ("grip", "wrist") if s in figures)
    return min(methods, key=total)


def cross_validate(strokes: StrokeSet, predictor, options: ValidationOptions | None = None, *,
                   methods=METHODS, progress: bool = False) -> ValidationResult:
    """K-fold held-out validation of ``methods`` on the used strokes (module notes)."""
    options = options or ValidationOptions()
    work = reject_uncovered(strokes, predictor)
    used = work.select(work.used)
    if used.n_used < 3 * options.folds:
        raise FitError(f"{strokes.path}: {used.n_used} usable strokes for {options.folds} "
                       f"folds; each fold's fit needs at least 3 strokes of its own and "
                       f"{options.folds - 1} folds to learn from: use fewer folds")
    fold = fold_of(used.n_used, options.folds, options.seed)
    held_out, in_sample, full = [], {}, {}
    steps = len(methods) * (options.folds + 1)
    with tqdm(total=steps, desc="validate", unit="fit", disable=not progress,
              leave=False) as bar:
        for method in methods:
            for k in range(options.folds):
                train, test = used.select(fold != k), used.select(fold == k)
                fitted, hand_arm = fit_method(train, predictor, method, options.n_boot)
                frame = _scores(test, predictions(test, fitted, hand_arm))
                frame.insert(0, "method", method)
                frame.insert(1, "fold", k)
                held_out.append(frame)
                bar.update()
            full[method] = fit_method(used, predictor, method, options.n_boot)
            in_sample[method] = summary(_scores(used, predictions(used, *full[method])))
            bar.update()
    scores = pd.concat(held_out, ignore_index=True)
    figures = {}
    for method, rows in scores.groupby("method", sort=False):
        figures[method] = summary(rows)
        for name in figures[method]:
            figures[method][name]["nrmse_in_sample"] = in_sample[method][name]["nrmse"]
    default = best_method(figures)
    floor = annotation_floor(used, *full[default], options)
    return ValidationResult(racket=strokes.racket, source=strokes.path, options=options,
                            folds=options.folds, n_strokes_used=used.n_used, methods=figures,
                            floor=floor,
                            scores=scores, default_method=default)


def annotation_floor(strokes: StrokeSet, predictor, hand_arm,
                     options: ValidationOptions) -> dict:
    """The floor per signal (module notes): the prediction's own NRMSE under the annotation
    uncertainties, with the sensor noise, median over strokes and draws."""
    rng = np.random.default_rng(options.seed + 1)
    sd = options.annotation_sd
    nominal = predictions(strokes, predictor, hand_arm)
    table = strokes.table
    n = strokes.n_strokes
    ratios = {name: [] for name in nominal}
    for _ in range(int(options.floor_draws)):
        shaken = table.assign(
            x_mm=table["x_mm"] + rng.normal(0.0, sd["xy_mm"], n),
            y_mm=table["y_mm"] + rng.normal(0.0, sd["xy_mm"], n),
            speed_m_s=np.maximum(table["speed_m_s"] + rng.normal(0.0, sd["speed_m_s"], n), 1.0))
        covered = np.asarray(predictor.covers(shaken["x_mm"].to_numpy(float),
                                                    shaken["y_mm"].to_numpy(float)), bool)
        # a point pushed off the measured area cannot be predicted: keep it where it was
        shaken.loc[~covered, ["x_mm", "y_mm"]] = table.loc[~covered, ["x_mm", "y_mm"]]
        delay_s = rng.normal(0.0, sd["time_s"], n)
        perturbed = predictions(replace(strokes, table=shaken), predictor, hand_arm)
        for name, p in perturbed.items():
            # the time error: the prediction slides on the measurement's clock
            p = np.array([np.interp(strokes.t_s - d, strokes.t_s, row, left=0.0, right=row[-1])
                          for d, row in zip(delay_s, p)])
            q = nominal[name]
            den = np.sum(q ** 2, axis=1)
            ratios[name].append(np.sum((p - q) ** 2, axis=1) / np.where(den > 0, den, np.nan))
    floor = {}
    measured = strokes.signals
    for name, parts in ratios.items():
        if name not in measured:
            continue
        model_part = float(np.nanmedian(np.concatenate(parts)))
        m = measured[name]
        before = m[:, strokes.t_s < 0]
        noise = float(np.nanmedian(np.nanvar(before, axis=1) * m.shape[1]
                                   / np.nansum(m ** 2, axis=1)))
        floor[name] = {"nrmse": float(np.sqrt(model_part + noise)),
                       "annotation_nrmse": float(np.sqrt(model_part)),
                       "noise_nrmse": float(np.sqrt(noise))}
    return floor


def score_fit(strokes: StrokeSet, predictor, hand_arm: HandArm | None,
              options: ValidationOptions | None = None) -> ValidationResult:
    """No fitting: a given fitted predictor (and its hand-arm models) scores every used
    stroke of ``strokes``, e.g. a new session of the player it was fitted on."""
    options = options or ValidationOptions()
    work = reject_uncovered(strokes, predictor)
    used = work.select(work.used)
    if used.n_used < 1:
        raise FitError(f"{strokes.path}: no usable stroke to score "
                       f"(rejected: {work.rejected_by_reason()})")
    method = "handarm" if hand_arm is not None else predictor.method
    scores = _scores(used, predictions(used, predictor, hand_arm))
    scores.insert(0, "method", method)
    scores.insert(1, "fold", -1)
    return ValidationResult(racket=strokes.racket, source=strokes.path, options=options,
                            folds=0, n_strokes_used=used.n_used, methods={method: summary(scores)},
                            floor=annotation_floor(used, predictor, hand_arm, options),
                            scores=scores, default_method=method)
