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
the other groups and scores the held-out one. Held-out strokes are not aligned on the
prediction, since that would fit a parameter to the data scored: each is cut at its grip's
onset (the AIC picker near the annotation) plus the median offset between the onset and the
fitted alignment of the training strokes (``FoldFit.onset_offset_s``: the predictor's time zero,
the start of its half-sine force, lies a fraction of a millisecond from where the picker
finds the first motion, and that lag is a property of the session learnt on the training folds).

Metrics per held-out stroke and signal (``compare.waveform_metrics``): ``nrmse``, ``corr``
and the peak-to-peak of prediction and measurement. Per method and signal: the medians of
``nrmse`` and ``corr`` over strokes, ``pp_ratio`` the median of predicted over measured
peak-to-peak, ``pp_spearman`` the rank correlation of the two over strokes, and
``nrmse_in_sample`` (the same method fitted on all strokes and scored on them) beside it.

The floor, estimated without the truth: the predictor (the best method, fitted on all strokes)
at the annotated speed and place and the validation's impact time against itself at those
perturbed by their uncertainties (normal, independent): ``annotation_sd``'s place and speed,
and for the time the scatter of the onset about the fitted alignment (1.4826 times the median
absolute deviation over the strokes, ``FoldFit.onset_sd_s``), since the held-out windows are
placed at the onset, not at the annotated time (whose 1 ms would set a floor near 1 for the
grip); NRMSE median over strokes and draws, combined in quadrature with the sensor noise (its
level before the impact over the window's RMS). A model cannot be expected to come closer to a
measurement than that.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace

import numpy as np
import pandas as pd
from scipy.stats import spearmanr
from tqdm import tqdm

from predict.jobs import run_jobs
from predict.methods import Method
from predict.validation.compare import reject_uncovered, signals_for, waveform_metrics
from predict.validation.fit import MultiplierFit
from predict.validation.handarm import HandArm
from predict.validation.options import FitError, FitOptions, ValidationOptions
from predict.validation.strokes import StrokeSet

FORMAT = "wristshock-validation/1"
METHODS = (Method.KAWAZOE.value, Method.CONVOLUTION.value, Method.HANDARM.value)
#: the ablation's steps, each one change on the step before it (``ablation_scores``), scored
#: held out with the same folds as the methods
ABLATION = (
    ("paper", "the paper's method as published: equation 2 at the default multipliers, each "
              "window cut at the grip's onset"),
    ("timing", "the windows moved by the training folds' lag between the onset picker and the "
               "predictor's time zero"),
    ("convolution", "each mode driven by the force pulse exactly instead of equation 2 (still "
                    "the default multipliers: the method without a fit)"),
    ("fitted", "the multipliers, frequency scale, wrist gain and phase fitted on the training "
               "folds"),
    ("arm_mass", "the rigid-body term with the hand and arm's published apparent mass at the "
                 "contact's frequency (0.2 kg) instead of 1 kg, other knobs as fitted"),
    ("handarm", "the grip, wrist and elbow through the hand-arm transmissions identified on "
                "the training folds"),
)
#: the arm mass of the ``arm_mass`` step (kg): a hand and arm holding a handle move like about
#: 0.2 kg rigidly at its end at the contact's frequency, 1/(2 T_c) (Cross, Sports Technology
#: 3(2):102-111, 2010), where the paper's 1 kg is the arm's mass at low frequencies
ABLATION_ARM_MASS_KG = 0.2


def fold_of(n: int, folds: int, seed: int) -> np.ndarray:
    """The fold (0 .. folds-1) of each of ``n`` strokes, at random but balanced.

    Parameters
    ----------
    n : int
        The number of strokes.
    folds : int
        The number of folds.
    seed : int
        The seed of numpy's generator (the same seed, the same folds).

    Returns
    -------
    numpy.ndarray of int, shape (n,)
        Each stroke's fold; the folds' sizes differ by one at most.
    """
    order = np.random.default_rng(seed).permutation(n)
    out = np.empty(n, int)
    for k, part in enumerate(np.array_split(order, folds)):
        out[part] = k
    return out


@dataclass(frozen=True)
class FoldFit:
    """What a fit on training strokes carries to the held-out ones: the fitted (modal)
    predictor, the hand-arm models (``handarm``; else None), and the offset and scatter of the
    fitted alignment about the grip's onset (s; module notes)."""

    predictor: object
    hand_arm: HandArm | None
    onset_offset_s: float
    onset_sd_s: float

    def place(self, strokes: StrokeSet) -> StrokeSet:
        """Held-out ``strokes`` (cut at their onsets) cut at onset + ``onset_offset_s``.

        Parameters
        ----------
        strokes : StrokeSet
            Strokes cut at their onsets (``t_impact_s`` the onset, s).

        Returns
        -------
        StrokeSet
            The strokes with every impact time moved by ``onset_offset_s`` and their windows
            cut again (``StrokeSet.with_impact_times``); ``strokes`` itself when the offset
            is 0.
        """
        if self.onset_offset_s == 0.0:
            return strokes
        return strokes.with_impact_times(strokes.table["t_impact_s"].to_numpy(float)
                                         + self.onset_offset_s)


def fit_method(strokes: StrokeSet, predictor, method: str, n_boot: int) -> FoldFit:
    """The fit of ``method`` on ``strokes`` (cut at their onsets): the fitted predictor, for
    ``handarm`` the hand-arm models identified on the strokes as the multiplier fit aligned
    them, and the alignment's offset and scatter about the onsets.

    Parameters
    ----------
    strokes : StrokeSet
        The training strokes, cut at their onsets.
    predictor : predict.Predictor
        The racket's predictor; the fit is made for it without hand-arm models and with the
        modal method (``convolution`` for ``handarm``).
    method : str
        ``kawazoe``, ``convolution`` or ``handarm`` (the convolution fit with hand-arm
        models).
    n_boot : int
        Bootstrap replicates of the fit (>= 20); the fit's other options are
        ``FitOptions``' defaults, without the settings variants and the second pass of the
        cost curves (its intervals are not scored).

    Returns
    -------
    FoldFit
        The fitted modal predictor, the hand-arm models (``handarm``; else None) and the
        fit's onset offset and scatter (s, ``FitResult.onset_alignment``).

    Raises
    ------
    FitError
        The strokes cannot be fitted (fewer than 3 usable ones, for one).
    """
    modal = Method.CONVOLUTION.value if method == Method.HANDARM else method
    base = predictor.with_hand_arm(None, modal)
    # a fold's intervals are never scored: its bootstrap resamples the strokes only (the
    # fifteen settings variants' curves, a third of the fit's time, are not computed) on the
    # cost curves at the start values (the second pass at the fitted frequency scale, a
    # quarter, is skipped); the point estimates depend on neither
    options = FitOptions(n_boot=n_boot, fit_hand_arm=method == Method.HANDARM,
                         vary_settings=False, refit_curves=False)
    fit = MultiplierFit(options).fit(strokes, base)
    return FoldFit(fit.predictor(hand_arm=False), fit.hand_arm, *fit.onset_alignment())


def predictions(strokes: StrokeSet, predictor, hand_arm: HandArm | None) -> dict:
    """Signal name -> predicted windows for every stroke of ``strokes``: the predictor's
    signals, with the ``handarm`` method where ``hand_arm`` is given.

    Parameters
    ----------
    strokes : StrokeSet
        The strokes: their speeds (m/s), places (mm) and clock (``t_s``, ``fs_hz``).
    predictor : predict.Predictor
        The predictor.
    hand_arm : predict.handarm.HandArm or None
        Hand-arm models to predict with (the ``handarm`` method); None: ``predictor`` as it
        is.

    Returns
    -------
    dict of str to numpy.ndarray
        ``grip``, ``wrist`` and, where the predictor has it, ``elbow`` -> the predicted
        accelerations, m/s^2, shape (strokes, samples) on ``strokes.t_s``.
    """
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
    """Per signal: median nrmse and corr, pp_ratio, pp_spearman, n_strokes.

    Parameters
    ----------
    scores : pandas.DataFrame
        One row a stroke and signal, with ``signal``, ``nrmse``, ``corr``,
        ``pp_measured_m_s2`` and ``pp_predicted_m_s2`` (m/s^2), as the held-out scores.

    Returns
    -------
    dict
        Signal -> ``{"nrmse", "corr"}`` (medians over the rows), ``pp_ratio`` (the median of
        predicted over measured peak-to-peak), ``pp_spearman`` (their rank correlation, NaN
        with 2 rows or fewer) and ``n_strokes`` (the rows), in the order the signals come.
    """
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
class HeldOutWaves:
    """The held-out windows of one method: each used stroke as its fold's fit placed it
    (``strokes``: the stroke labels, in the order of the rows), measured and predicted by the
    fit that never saw it; ``measured`` and ``predicted`` map a signal to an array (strokes,
    samples) on ``t_s`` (s, from the window's cut), ``t_cut_s`` the cut of each stroke on the
    recording's clock (methods' folds place a stroke a fraction of a millisecond apart). What
    the report draws of the validated method; not written to VALIDATION.json."""

    strokes: tuple
    t_s: np.ndarray
    t_cut_s: np.ndarray
    measured: dict
    predicted: dict

    def of(self, stroke) -> tuple[float, dict, dict] | None:
        """``(t_cut_s, measured, predicted)`` of one stroke, signal -> 1-D window; None if the
        stroke was not held out.

        Parameters
        ----------
        stroke : int
            The stroke's label (its number, as in ``strokes``).

        Returns
        -------
        tuple (float, dict, dict) or None
            The stroke's cut on the recording's clock (s), and signal -> its measured and
            its predicted window (m/s^2, on ``t_s``).
        """
        if stroke not in self.strokes:
            return None
        i = self.strokes.index(stroke)
        return (float(self.t_cut_s[i]), {k: v[i] for k, v in self.measured.items()},
                {k: v[i] for k, v in self.predicted.items()})

    @staticmethod
    def joined(parts) -> HeldOutWaves | None:
        """The folds' waves of one method as one (the strokes in the folds' order).

        Parameters
        ----------
        parts : iterable of HeldOutWaves or None
            Each fold's waves (None entries are skipped); they share ``t_s``.

        Returns
        -------
        HeldOutWaves or None
            The signals predicted in every part (measured: those also measured in every
            part), on the first part's ``t_s``; None without a part.
        """
        parts = [p for p in parts if p is not None]
        if not parts:
            return None
        signals = [k for k in parts[0].predicted if all(k in p.predicted for p in parts)]
        return HeldOutWaves(
            strokes=tuple(s for p in parts for s in p.strokes), t_s=parts[0].t_s,
            t_cut_s=np.concatenate([p.t_cut_s for p in parts]),
            measured={k: np.concatenate([p.measured[k] for p in parts]) for k in signals
                      if all(k in p.measured for p in parts)},
            predicted={k: np.concatenate([p.predicted[k] for p in parts]) for k in signals})


def _waves(placed: StrokeSet, predicted: dict) -> HeldOutWaves:
    measured = {k: np.asarray(v, float) for k, v in placed.signals.items() if k in predicted}
    return HeldOutWaves(strokes=tuple(placed.table.index), t_s=np.asarray(placed.t_s, float),
                        t_cut_s=placed.table["t_impact_s"].to_numpy(float), measured=measured,
                        predicted={k: np.asarray(predicted[k], float) for k in measured})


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
    ablation: list = field(default_factory=list)  # ``ablation_table`` rows
    #: method -> its ``HeldOutWaves`` (every used stroke, held out); not in ``to_dict``
    waves: dict = field(default_factory=dict, repr=False)

    def to_dict(self) -> dict:
        """VALIDATION.json (``wristshock-validation/1``): everything but ``scores`` and
        ``waves``, with the options."""
        from recordings.files import jsonable

        return jsonable({
            "format": FORMAT, "racket": self.racket, "source": self.source,
            "folds": self.folds, "n_strokes_used": self.n_strokes_used,
            "default_method": self.default_method, "methods": self.methods,
            "floor": self.floor, "annotation_sd": dict(self.options.annotation_sd),
            "options": asdict(self.options), "ablation": self.ablation,
            "provenance": self.provenance,
        })


def best_method(methods: dict) -> str:
    """The method with the least held-out NRMSE summed over the signals every method has
    (grip and wrist); the elbow is not counted.

    Parameters
    ----------
    methods : dict
        Method -> signal -> figures with ``nrmse`` (``ValidationResult.methods``).

    Returns
    -------
    str
        The method (of a tie, the first in ``methods``).
    """
    def total(name):
        figures = methods[name]
        return sum(figures[s]["nrmse"] for s in ("grip", "wrist") if s in figures)
    return min(methods, key=total)


def ablation_scores(test: StrokeSet, predictor, fitted: dict, fold: int) -> pd.DataFrame:
    """The held-out scores of each ``ABLATION`` step on one fold's ``test`` strokes (cut at
    their onsets), from the fold's fits of ``kawazoe`` and ``convolution`` (the latter with
    its hand-arm models): one row a step, stroke and signal.

    Parameters
    ----------
    test : StrokeSet
        The fold's held-out strokes, cut at their onsets.
    predictor : predict.Predictor
        The racket's predictor: at its own knobs (the defaults in :func:`cross_validate`),
        with the ``kawazoe`` and ``convolution`` methods, it is the unfitted steps'.
    fitted : dict
        ``kawazoe`` and ``convolution`` -> the fold's :class:`FoldFit`; without hand-arm
        models in the convolution's, the ``handarm`` step is left out.
    fold : int
        The fold, written in the ``fold`` column.

    Returns
    -------
    pandas.DataFrame
        Columns ``step``, ``fold``, ``stroke``, ``signal`` and the metrics of
        ``compare.waveform_metrics`` (``nrmse``, ``corr``, ``pp_measured_m_s2``,
        ``pp_predicted_m_s2``, ...), the steps in the order of ``ABLATION``.
    """
    paper = fitted["kawazoe"]
    conv = fitted["convolution"]
    defaults_of = {"kawazoe": predictor.with_hand_arm(None, "kawazoe"),
                   "convolution": predictor.with_hand_arm(None, "convolution")}
    fitted_conv = replace(conv, hand_arm=None)
    steps = {
        "paper": replace(paper, predictor=defaults_of["kawazoe"], onset_offset_s=0.0,
                         hand_arm=None),
        "timing": replace(paper, predictor=defaults_of["kawazoe"], hand_arm=None),
        "convolution": replace(fitted_conv, predictor=defaults_of["convolution"]),
        "fitted": fitted_conv,
        "arm_mass": replace(fitted_conv, predictor=fitted_conv.predictor.with_knobs(
            arm_mass_kg=ABLATION_ARM_MASS_KG)),
        "handarm": conv,
    }
    frames = []
    for name, _ in ABLATION:
        step = steps[name]
        if name == Method.HANDARM and step.hand_arm is None:
            continue
        placed = step.place(test)
        frame = _scores(placed, predictions(placed, step.predictor, step.hand_arm))
        frame.insert(0, "step", name)
        frame.insert(1, "fold", fold)
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)


def ablation_table(scores: pd.DataFrame) -> list:
    """The ablation's rows: per step its change and the held-out median NRMSE per signal.

    Parameters
    ----------
    scores : pandas.DataFrame
        The folds' :func:`ablation_scores`, concatenated.

    Returns
    -------
    list of dict
        One a step, in the order the steps come: ``step``, ``change`` (its words in
        ``ABLATION``) and signal -> the median NRMSE over the rows.
    """
    rows = []
    changes = dict(ABLATION)
    for name, part in scores.groupby("step", sort=False):
        row = {"step": name, "change": changes[name]}
        for signal, values in part.groupby("signal", sort=False):
            row[signal] = float(values["nrmse"].median())
        rows.append(row)
    return rows


def _fold_fit(job: tuple) -> FoldFit:
    """``fit_method`` of a job ``(strokes, predictor, method, n_boot)`` (picklable for a
    worker process)."""
    return fit_method(*job)


def _method_fit(fitted: dict, fits_for: dict, method: str) -> FoldFit:
    """The fold's fit that ``method`` is scored with (``handarm`` keeps the hand-arm models
    of the convolution's fit, the others drop them)."""
    fold_fit = fitted[fits_for[method]]
    return fold_fit if method == Method.HANDARM else replace(fold_fit, hand_arm=None)


def _fold_scores(job: tuple) -> tuple:
    """One fold's scores (a job ``(k, test, predictor, fitted, methods, fits_for,
    ablation)``, ``k`` None for every stroke in sample): the ablation's (None without), each
    method's per-stroke frame and, held out (``k`` given), each method's windows."""
    k, test, predictor, fitted, methods, fits_for, ablation = job
    ablated = None
    if k is not None and ablation and {Method.KAWAZOE, Method.CONVOLUTION} <= set(fitted):
        ablated = ablation_scores(test, predictor, fitted, k)
    frames, waves = {}, {}
    for method in methods:
        fold_fit = _method_fit(fitted, fits_for, method)
        placed = fold_fit.place(test)
        predicted = predictions(placed, fold_fit.predictor, fold_fit.hand_arm)
        frames[method] = _scores(placed, predicted)
        if k is not None:
            waves[method] = _waves(placed, predicted)
    return ablated, frames, waves


def cross_validate(strokes: StrokeSet, predictor, options: ValidationOptions | None = None, *,
                   methods=METHODS, ablation: bool = True, progress: bool = False,
                   workers: int = 1) -> ValidationResult:
    """K-fold held-out validation of ``methods`` on the used strokes (module notes).

    Parameters
    ----------
    strokes : StrokeSet
        One session's strokes (:func:`predict.validation.extract_strokes`).
    predictor : predict.Predictor
        The racket's modal predictor (its knobs are not used: every method is fitted).
    options : ValidationOptions, optional
        Folds, seed, bootstrap replicates, the annotation's uncertainties for the floor.
    methods : tuple of str
        The methods scored (``kawazoe``, ``convolution``, ``handarm``).
    ablation : bool
        Also score the ``ABLATION`` steps on the same folds (needs kawazoe and convolution).
    progress : bool
        Show the fits' progress on stderr.
    workers : int
        Processes sharing the folds' fits, which are independent (1: in this process, as
        inside a worker of a run that parallelizes over rackets); the figures do not depend
        on it.

    Returns
    -------
    ValidationResult
        Per method and signal the median held-out NRMSE and correlation, the peak-to-peak
        ratio and its rank correlation, the in-sample NRMSE beside them; the floor; the
        default method (the best held out); the per-stroke scores; the held-out windows
        (``waves``); ``to_dict()`` is VALIDATION.json.

    Raises
    ------
    FitError
        Too few usable strokes for the folds (the message says how many and why).
    """
    options = options or ValidationOptions()
    work = reject_uncovered(strokes, predictor)
    used = work.select(work.used)
    if used.n_used < 3 * options.folds:
        rejected = work.rejected_by_reason()
        why = f" (rejected: {rejected})" if rejected else ""
        raise FitError(f"{strokes.path}: {used.n_used} usable strokes for {options.folds} "
                       f"folds{why}; each fold's fit needs at least 3 strokes of its own and "
                       f"{options.folds - 1} folds to learn from: use fewer folds")
    fold = fold_of(used.n_used, options.folds, options.seed)
    held_out, in_sample, full, ablated, waves = [], {}, {}, [], {}
    # ``handarm`` is the convolution fit with the hand-arm models on top: one fit serves both
    fits_for = {m: (Method.CONVOLUTION.value if m == Method.HANDARM else m) for m in methods}
    modal = list(dict.fromkeys(fits_for.values()))
    folds = [*range(options.folds), None]
    # the fits with the hand-arm models take the longest: they go to the workers first, so
    # that the short ones fill in at the end
    keys = sorted(((k, name) for k in folds for name in modal),
                  key=lambda key: key[1] != Method.CONVOLUTION)
    jobs = [(used if k is None else used.select(fold != k), predictor,
             Method.HANDARM.value if name == Method.CONVOLUTION and Method.HANDARM in methods
             else name,
             options.n_boot) for k, name in keys]
    with tqdm(total=len(jobs), desc="validate", unit="fit", disable=not progress,
              leave=False) as bar:
        fits = run_jobs(_fold_fit, jobs, workers=workers, done=lambda i, _: bar.update())
    fitted_in = {key: fit for key, fit in zip(keys, fits)}
    # each fold scored (the ablation's steps and the methods) in the workers too
    score_jobs = [(k, used if k is None else used.select(fold == k), predictor,
                   {name: fitted_in[(k, name)] for name in modal}, methods, fits_for,
                   ablation) for k in folds]
    for (k, _, _, fitted, *_), (ablated_k, frames, fold_waves) in zip(
            score_jobs, run_jobs(_fold_scores, score_jobs, workers=workers)):
        if ablated_k is not None:
            ablated.append(ablated_k)
        for method, part in fold_waves.items():
            waves.setdefault(method, []).append(part)
        for method, frame in frames.items():
            if k is None:
                full[method] = _method_fit(fitted, fits_for, method)
                in_sample[method] = summary(frame)
                continue
            frame.insert(0, "method", method)
            frame.insert(1, "fold", k)
            held_out.append(frame)
    scores = pd.concat(held_out, ignore_index=True)
    figures = {}
    for method, rows in scores.groupby("method", sort=False):
        figures[method] = summary(rows)
        for name in figures[method]:
            figures[method][name]["nrmse_in_sample"] = in_sample[method][name]["nrmse"]
    default = best_method(figures)
    best = full[default]
    floor = annotation_floor(best.place(used), best.predictor, best.hand_arm, options,
                             time_sd_s=best.onset_sd_s)
    return ValidationResult(racket=strokes.racket, source=strokes.path, options=options,
                            folds=options.folds, n_strokes_used=used.n_used, methods=figures,
                            floor=floor, scores=scores, default_method=default,
                            ablation=ablation_table(pd.concat(ablated, ignore_index=True))
                            if ablated else [],
                            waves={m: HeldOutWaves.joined(parts) for m, parts in waves.items()})


def annotation_floor(strokes: StrokeSet, predictor, hand_arm, options: ValidationOptions, *,
                     time_sd_s: float | None = None) -> dict:
    """The floor per signal (module notes): the prediction's own NRMSE under the annotation
    uncertainties, with the sensor noise, median over strokes and draws; ``time_sd_s`` the
    uncertainty of the impact times the strokes are cut at (None: the annotation's).

    Parameters
    ----------
    strokes : StrokeSet
        The strokes, cut where they are scored.
    predictor : predict.Predictor
        The predictor scored (the best method, fitted).
    hand_arm : predict.handarm.HandArm or None
        Its hand-arm models, for the ``handarm`` method (None: ``predictor`` as it is).
    options : ValidationOptions
        ``annotation_sd`` (place, mm; speed, m/s; time, s), ``floor_draws`` and ``seed``
        (the draws use ``seed + 1``).
    time_sd_s : float or None, optional
        The standard deviation of the impact times, s.

    Returns
    -------
    dict
        Signal (those measured and predicted) -> ``nrmse`` (the floor), ``annotation_nrmse``
        and ``noise_nrmse`` (its two parts, combined in quadrature) and ``time_sd_s`` (the
        time uncertainty used, s). A place drawn off the measured area keeps the annotated
        one; a speed drawn is at least 1 m/s.
    """
    rng = np.random.default_rng(options.seed + 1)
    sd = dict(options.annotation_sd)
    if time_sd_s is not None:
        sd["time_s"] = float(time_sd_s)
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
                       "noise_nrmse": float(np.sqrt(noise)), "time_sd_s": sd["time_s"]}
    return floor


def score_fit(strokes: StrokeSet, predictor, hand_arm: HandArm | None,
              options: ValidationOptions | None = None, *,
              onset_alignment: tuple = (0.0, 0.0)) -> ValidationResult:
    """No fitting: a given fitted predictor (and its hand-arm models) scores every used
    stroke of ``strokes``, e.g. a new session of the player it was fitted on; the strokes are
    cut at their onsets moved by the fit's ``onset_alignment`` (offset, scatter; s).

    Parameters
    ----------
    strokes : StrokeSet
        The session's strokes, cut at their onsets; those ``predictor`` does not cover are
        rejected.
    predictor : predict.Predictor
        The fitted predictor.
    hand_arm : predict.handarm.HandArm or None
        Its hand-arm models (the method is then ``handarm``); None: ``predictor``'s method.
    options : ValidationOptions, optional
        The floor's options (None: ``ValidationOptions()``); there are no folds.
    onset_alignment : tuple of float, optional
        ``(offset, scatter)`` in s (``FitResult.onset_alignment``); the scatter is the
        floor's time uncertainty (0: the annotation's).

    Returns
    -------
    ValidationResult
        ``folds`` 0, one method's figures (which is the default method), the floor, and
        the scores (``fold`` -1); no in-sample NRMSE, ablation or waves.

    Raises
    ------
    FitError
        No usable stroke.
    """
    options = options or ValidationOptions()
    work = reject_uncovered(strokes, predictor)
    placement = FoldFit(predictor, hand_arm, *onset_alignment)
    used = placement.place(work.select(work.used))
    if used.n_used < 1:
        raise FitError(f"{strokes.path}: no usable stroke to score "
                       f"(rejected: {work.rejected_by_reason()})")
    method = "handarm" if hand_arm is not None else predictor.method
    scores = _scores(used, predictions(used, predictor, hand_arm))
    scores.insert(0, "method", method)
    scores.insert(1, "fold", -1)
    return ValidationResult(racket=strokes.racket, source=strokes.path, options=options,
                            folds=0, n_strokes_used=used.n_used, methods={method: summary(scores)},
                            floor=annotation_floor(used, predictor, hand_arm, options,
                                                   time_sd_s=placement.onset_sd_s or None),
                            scores=scores, default_method=method)
