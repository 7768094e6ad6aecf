"""The end-to-end pipeline of one racket: recordings -> ident -> fit -> predict -> report data.

:func:`analyse` runs every step for one hammer test (and optionally one stroke session) and
returns an :class:`Analysis`: the modal model, the fit, the sweep, the
:class:`~wristshock.results.RacketResult` that the report lays out and the racket's report
sections, rendered. :func:`analyse_many` runs several rackets, in parallel processes when
there are cores for it; :func:`write_outputs` writes ``model.json``, ``fit.json`` and
``sweep.csv`` (and ``validation.json``); :func:`build_report` makes the report. ``wristshock report`` and
``wristshock demo`` are thin wrappers around these.

Steps, each a call into the package that owns it:

1. read the recordings (``recordings.read``), with their checksums for the provenance;
2. identify the hammer test (``ident.identify.identify_detailed``);
3. with strokes: fit the damping multipliers for each method of ``Settings.methods``
   (``predict.validation``), compare the default and the fitted predictor with the measured
   strokes as aligned by the primary fit (``Settings.fit_method``), choose strokes to draw;
4. sweep the face with the primary fitted predictor (``predict.grid_sweep``, sweet spots)
   and predict the long axis with each method's (the Figure 5 analogue);
5. with strokes (and ``Settings.validate``): the held-out validation of every method
   (``predict.validation.crossval.cross_validate``, K-fold over the strokes, the options of
   ``Settings.validation_options``), and with the validated (default) method, fitted on all
   the strokes, the peak-to-peak along the long axis and over the swept face (the rackets'
   comparison);
6. assemble the result (its tables: :mod:`wristshock.tables`) and render the racket's report
   sections (in the worker process).

Nothing numerical is done here; this module chooses what to show (which strokes to draw,
where along the face to predict) and records every parameter. Warnings of the steps are
kept in the result's ``notes`` (the report shows them) and, with progress on, printed.
"""

from __future__ import annotations

import concurrent.futures
import os
import sys
import time
import warnings
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from predict import defaults
from predict.validation.options import FitError, FitOptions, ValidationOptions
from recordings.files import sha256_file, write_json_atomic, write_text_atomic
from wristshock import __version__, report_validation, tables
from wristshock.outputs import write_csv
from wristshock.results import (
    AxisPeaks,
    FitSummary,
    Profile,
    RacketResult,
    RecordingInfo,
    ValidationSummary,
)

if TYPE_CHECKING:
    from ident import ModalModel
    from predict import Racket
    from predict.validation import FitResult, StrokeSet
    from predict.validation.crossval import ValidationResult
    from wristshock.report_sections import RacketSections

RACKETS = ("IS-10", "TSL", "EOS120A")
_FIT = FitOptions()  # the multiplier fit's defaults, read from their one home
_VALIDATION = ValidationOptions()  # and the cross-validation's
#: the note of a run whose strokes could not be validated held out (too few for the folds)
VALIDATION_NOT_RUN = report_validation.NOT_RUN


class PipelineError(ValueError):
    """Inputs the pipeline cannot use (a missing recording, a racket it cannot name...)."""


@dataclass(frozen=True)
class Settings:
    """Every parameter of the pipeline, with the defaults of PHYSICS.md and DESIGN.md.

    The predictor's defaults are those of ``predict.defaults``, the fit's those of
    ``predict.validation.FitOptions``.
    ``band_hz``/``max_order`` go to ``ident.identify`` (None: its defaults). The multipliers
    are fitted for each predictor method of ``methods``; ``fit_method`` is the one whose fit
    is written to ``fit.json`` and used for the sweep; the defaults are those of ``wristshock
    fit-damping`` (``convolution``, with a wrist gain and a frequency scale). ``speed_m_s`` is
    the speed of the sweep and of the Figure 4/5 analogues (the paper's 30 m/s);
    ``n_waveforms`` strokes are drawn against their predictions. ``jobs``: worker processes
    of :func:`analyse_many` (None: one a racket, at most one a core).

    ``validate``: run the held-out validation when there are strokes (``wristshock
    validate``'s K-fold, written to ``validation.json``); ``validation_folds``,
    ``validation_n_boot`` (the bootstrap replicates of each fold's multiplier fit: its
    intervals are not scored, so the minimum the fit accepts does) and
    ``validation_floor_draws`` (perturbed draws a stroke for the annotation floor) are
    ``ValidationOptions``' ``folds``, ``n_boot`` and ``floor_draws``, with its defaults, and
    ``seed`` is its seed too: the pipeline's validation.json is ``wristshock validate``'s.
    """

    band_hz: tuple | None = None
    max_order: int | None = None
    fit_method: str = defaults.FIT_METHOD
    methods: tuple = defaults.MODAL_METHODS
    arm_mass_kg: float = defaults.ARM_MASS_KG
    hand_multiplier: float = defaults.HAND_MULTIPLIER
    wrist_multiplier: float = defaults.WRIST_MULTIPLIER
    fit_arm_mass: bool = _FIT.fit_arm_mass
    fit_wrist_gain: bool = _FIT.fit_wrist_gain
    fit_frequency: bool = _FIT.fit_frequency
    n_boot: int = _FIT.n_boot
    seed: int = _FIT.seed
    speed_m_s: float = 30.0
    sweep_nx: int = 61
    sweep_ny: int = 31
    profile_step_mm: float = 20.0
    n_waveforms: int = 3
    jobs: int | None = None
    validate: bool = True
    validation_folds: int = _VALIDATION.folds
    validation_n_boot: int = _VALIDATION.n_boot
    validation_floor_draws: int = _VALIDATION.floor_draws

    def to_dict(self) -> dict:
        data = asdict(self)
        data["band_hz"] = None if self.band_hz is None else [float(v) for v in self.band_hz]
        data["methods"] = list(self.methods)
        data["predictor_defaults"] = _predictor_defaults()
        return data

    def validation_options(self) -> ValidationOptions:
        """The cross-validation's options (``predict.validation.ValidationOptions``)."""
        return ValidationOptions(folds=self.validation_folds, seed=self.seed,
                                 n_boot=self.validation_n_boot,
                                 floor_draws=self.validation_floor_draws)

    @property
    def default_knobs(self):
        """The predictor's knobs before any fit (``predict.Knobs``)."""
        import predict

        return predict.Knobs(hand_multiplier=self.hand_multiplier,
                             wrist_multiplier=self.wrist_multiplier,
                             arm_mass_kg=self.arm_mass_kg)


def _predictor_defaults() -> dict:
    """The predictor's physical defaults (ball, string stiffness), read from ``predict``."""
    from predict.impact import Ball

    return asdict(Ball())


@dataclass(frozen=True)
class Analysis:
    """The outputs of one racket: what is written to disk and what the report shows.

    ``fit`` is the primary method's fit (None without strokes); ``validation``: the held-out
    validation (None without strokes or with ``Settings.validate`` off); ``inputs``: file name ->
    ``path``, ``bytes``, ``sha256``, ``generator``; ``sections``: the racket's report
    sections, rendered where the racket was analysed.
    """

    racket: str
    model: ModalModel
    fit: FitResult | None
    sweep: pd.DataFrame | None
    result: RacketResult
    inputs: dict = field(default_factory=dict)
    sections: RacketSections | None = None
    validation: ValidationResult | None = None


# ------------------------------------------------------------------------------ inputs
def file_info(path: str | os.PathLike) -> dict:
    """Path, size and SHA-256 of an input file, for the provenance."""
    path = Path(path)
    return {"path": str(path), "bytes": path.stat().st_size, "sha256": sha256_file(path)}


def sample_recordings(directory: str | os.PathLike | None = None,
                      rackets: Sequence[str] = RACKETS) -> list[tuple[str, Path, Path]]:
    """``(racket, hammer.mcap, strokes.mcap)`` of the sample recordings shipped in ``recordings``."""
    if directory is None:
        import recordings

        directory = Path(recordings.__file__).parent / "samples"
    directory = Path(directory)
    found = []
    for racket in rackets:
        hammer = directory / f"{racket}_hammer.mcap"
        strokes = directory / f"{racket}_strokes.mcap"
        for p in (hammer, strokes):
            if not p.is_file():
                raise PipelineError(f"sample recording {p} is missing (the package's "
                                    "recordings/samples/ holds them)")
        found.append((racket, hammer, strokes))
    return found


def _read(path: Path, role: str, inputs: dict):
    """The recording at ``path``; its checksum and generator go into ``inputs``."""
    import recordings

    inputs[path.name] = file_info(path)
    rec = recordings.read(path)
    inputs[path.name]["generator"] = (rec.session or {}).get("generator", "")
    return rec, RecordingInfo.of(rec, role)


def _racket(racket_id: str, hammer_rec, strokes_rec=None) -> Racket:
    """The catalogue racket, else the one either recording of the pair describes (its
    ``racket`` record); the error names the files looked in."""
    from predict.catalog import racket_of_recordings

    return racket_of_recordings(racket_id, [hammer_rec, strokes_rec])


# ------------------------------------------------------------------------------ identification
def _identify(hammer_rec, settings: Settings):
    """``ident.identify_detailed``: the model and the intermediate results the report plots."""
    from ident.identify import identify_detailed

    kwargs = {}
    if settings.band_hz is not None:
        kwargs["band_hz"] = tuple(settings.band_hz)
    if settings.max_order is not None:
        kwargs["max_order"] = settings.max_order
    return identify_detailed(hammer_rec, **kwargs)


# ------------------------------------------------------------------------------ the predictor
# The calls into predict and predict.validation: the predictor of each method, the fits, the
# predictions compared with the strokes, the sweep and the axis profile.
def _predictor(racket, model, fits: dict | None, method: str, settings: Settings):
    """The predictor of ``method``: fitted when there is a fit, else at the default knobs."""
    import predict

    fit = (fits or {}).get(method)
    if fit is not None:
        return fit.predictor(hand_arm=False)
    return predict.Predictor(racket, model, method=method, knobs=settings.default_knobs)


def _fit(strokes, strokes_rec, racket, model, settings: Settings) -> dict:
    """The fit of each method (``{method: FitResult}``), the primary one first; a method
    compared on the side whose fit fails is left out with a warning."""
    fits = {}
    for method in dict.fromkeys((settings.fit_method, *settings.methods)):
        try:
            fits[method] = _fit_one(strokes, strokes_rec, racket, model, method, settings)
        except ValueError as exc:
            if method == settings.fit_method:
                raise
            # A method compared on the side must not sink the report: say why it is missing.
            warnings.warn(f"the fit for the {method} method failed and is left out: {exc}",
                          UserWarning, stacklevel=2)
    return fits


def _fit_one(strokes, strokes_rec, racket, model, method: str, settings: Settings):
    import predict
    from predict.validation import FitOptions, MultiplierFit

    options = FitOptions(fit_arm_mass=settings.fit_arm_mass,
                         fit_wrist_gain=settings.fit_wrist_gain,
                         fit_frequency=settings.fit_frequency,
                         hand_multiplier=settings.hand_multiplier,
                         wrist_multiplier=settings.wrist_multiplier,
                         arm_mass_kg=settings.arm_mass_kg, n_boot=settings.n_boot,
                         seed=settings.seed,
                         # the hand-arm transmissions go with the fit that is written out
                         fit_hand_arm=method == settings.fit_method)
    return MultiplierFit(options).fit(strokes, predict.Predictor(racket, model, method=method),
                                      provenance={"source": str(strokes_rec.path)})


def _comparison(strokes, fits: dict, racket, model, settings: Settings):
    """Metrics of every method at the default and at its fitted knobs, on the strokes as
    aligned by the fit of ``settings.fit_method``; the aligned strokes and the predictions
    (for the waveform figures)."""
    from predict.validation import compare

    primary = fits[settings.fit_method]
    index = strokes.table.index
    aligned = strokes.with_impact_times(primary.strokes["t_impact_s"].reindex(index).to_numpy(float))
    aligned = aligned.select(primary.strokes["used"].reindex(index).fillna(False).to_numpy(bool))
    predictions = {}
    frames = []
    for method in [m for m in settings.methods if m in fits]:
        fitted = fits[method].predictor(hand_arm=False)
        variants = {"default": fitted.with_knobs(**vars(settings.default_knobs)),
                    "fitted": fitted}
        for variant, predictor in variants.items():
            pred = compare.predict_for(aligned, predictor)
            predictions[(method, variant)] = pred
            m = compare.compare_strokes(aligned, {method: pred})
            m["multipliers"] = variant
            frames.append(m)
    long = pd.concat(frames, ignore_index=True)
    return aligned, predictions, long


def _sweep(racket, model, knobs: dict, settings: Settings, method: str) -> pd.DataFrame:
    """The face swept at ``settings.speed_m_s`` on a grid (SWEEP.csv, ``predict.grid_sweep``)."""
    import predict

    return predict.grid_sweep(racket, model, settings.speed_m_s, nx=settings.sweep_nx,
                              ny=settings.sweep_ny, method=method, **knobs)


def _profile(racket, model, fits: dict | None, settings: Settings) -> Profile:
    """Predicted wrist peak-to-peak along the long axis (the Figure 5 analogue), with each
    method's fitted knobs and frequency scale, and its fitted wrist gain beside it."""
    import predict

    pp, gains, x_mm = {}, {}, None
    for method in [m for m in settings.methods if not fits or m in fits]:
        predictor = _predictor(racket, model, fits, method, settings)
        line = predict.centreline_sweep(racket, predictor.held_model, settings.speed_m_s,
                                        step_mm=settings.profile_step_mm, method=method,
                                        **predictor.knobs.stroke_options())
        x_mm = line["x_mm"].to_numpy(float)
        label = f"{method}, {'fitted' if fits else 'default'}"
        pp[label] = line["wrist_pp_m_s2"].to_numpy(float)
        if predictor.knobs.wrist_phase_deg != 0.0:
            # the phase changes the wrist waveform's shape, so its peak-to-peak, which the
            # gain only scales (the gain is drawn beside it)
            pp[label] = predictor.with_knobs(wrist_gain=1.0).wrist_pp_m_s2(settings.speed_m_s,
                                                                           x_mm)
        gains[label] = predictor.knobs.wrist_gain
    return Profile(speed_m_s=settings.speed_m_s, x_mm=x_mm, pp=pp, gains=gains)


# ------------------------------------------------------------------------------ validation
#: impact points predicted at once by the hand-arm models (their regressors take
#: inputs x poles x points x samples complex numbers)
_CHUNK = 128
#: points along the long axis for the Figure 5 analogue of the validated methods
_AXIS_POINTS = 49


def read_validation(path: str | os.PathLike, racket_id: str) -> dict:
    """A VALIDATION.json file (``wristshock-validation/1``) of racket ``racket_id``."""
    import json

    from predict.validation.crossval import FORMAT

    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise PipelineError(f"{path}: cannot read a VALIDATION.json: {exc}") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        found = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise PipelineError(f"{path}: format must be {FORMAT!r}, got {found!r}")
    missing = [k for k in ("methods", "floor", "default_method") if k not in data]
    if missing:
        raise PipelineError(f"{path}: a {FORMAT} file needs {missing}")
    if str(data.get("racket", racket_id)).upper() != racket_id.upper():
        raise PipelineError(f"{path}: the validation is of racket {data.get('racket')!r}, "
                            f"the report's recordings of {racket_id!r}")
    return data


def _validate(stroke_set: StrokeSet, fits: dict, racket, model, sweep: pd.DataFrame,
              profile: Profile, settings: Settings, source: Path, progress: bool,
              given: Path | None = None) -> tuple[ValidationResult | None, ValidationSummary]:
    """The held-out validation (``cross_validate``, as ``wristshock validate`` runs it; or
    the VALIDATION.json ``given``, with no per-stroke rows), and with its default (validated)
    method and the paper's, each fitted on all the strokes, the peak-to-peak along the long
    axis at the strokes' median speed and, for the default method, over the swept face at
    the sweep's speed."""
    import predict
    from predict.validation.compare import reject_uncovered
    from predict.validation.crossval import cross_validate

    base = predict.Predictor(racket, model, method=defaults.FIT_METHOD)
    if given is None:
        result = cross_validate(stroke_set, base, settings.validation_options(),
                                progress=progress)
        result = replace(result, provenance={"tool": f"wristshock {__version__}",
                                             "command": "pipeline",
                                             "strokes": file_info(source),
                                             "model": dict(getattr(model, "provenance", None)
                                                           or {})})
        data = result.to_dict()
        table = stroke_set.table[["x_mm", "y_mm", "speed_m_s"]]
        scores = result.scores.join(table, on="stroke")
    else:
        result, scores = None, None
        data = read_validation(given, racket.racket_id)
    default = str(data["default_method"])
    work = reject_uncovered(stroke_set, base)
    used = work.select(work.used)
    shown = [m for m in dict.fromkeys((default, "kawazoe")) if m in data["methods"]]
    fitted = {m: _validated_predictor(m, fits, used, base, settings) for m in shown}
    x_mm = np.linspace(float(np.min(profile.x_mm)), float(np.max(profile.x_mm)), _AXIS_POINTS)
    speed = float(np.median(used.table["speed_m_s"].to_numpy(float)))
    pp: dict = {}
    for method, (predictor, hand_arm) in fitted.items():
        line = _peaks(used, predictor, hand_arm, x_mm, np.zeros_like(x_mm),
                      np.full_like(x_mm, speed))
        for signal, values in line.items():
            pp.setdefault(signal, {})[method] = values
    validated = sweep.copy()
    for signal, values in _peaks(used, *fitted[default], sweep["x_mm"].to_numpy(float),
                                 sweep["y_mm"].to_numpy(float),
                                 sweep["speed_m_s"].to_numpy(float)).items():
        validated[f"{signal}_pp_m_s2"] = values
    summary = ValidationSummary(data=data, strokes=scores,
                                axis=AxisPeaks(speed_m_s=speed, x_mm=x_mm, pp=pp),
                                sweep=validated, source=str(given or source))
    return result, summary


def _validated_predictor(method: str, fits: dict, used: StrokeSet, base, settings: Settings):
    """``(predictor, hand_arm)`` of ``method`` fitted on all the used strokes: the pipeline's
    own fit where it has one (``handarm``: a fit with hand-arm models), else the
    cross-validation's in-sample fit (``crossval.fit_method``)."""
    from predict.validation.crossval import fit_method

    if method == "handarm":
        fit = next((f for f in fits.values() if getattr(f, "hand_arm", None) is not None), None)
        if fit is not None:
            return fit.predictor(), fit.hand_arm
    elif method in fits:
        return fits[method].predictor(), None
    fold = fit_method(used, base, method, settings.validation_n_boot)
    # a (predictor, hand_arm) pair, or an object that carries them (``crossval.FoldFit``)
    return fold if isinstance(fold, tuple) else (fold.predictor, fold.hand_arm)


def _peaks(strokes: StrokeSet, predictor, hand_arm, x_mm, y_mm, speed_m_s) -> dict:
    """Signal -> predicted peak-to-peak (m/s^2) at each impact point, on the strokes' clock
    and window (as the held-out scores measure it); NaN where the predictor does not cover
    the point."""
    from predict.validation.crossval import predictions

    x_mm, y_mm, speed_m_s = (np.asarray(v, float) for v in (x_mm, y_mm, speed_m_s))
    covered = np.asarray(predictor.covers(x_mm, y_mm), bool)
    out: dict = {}
    where = np.flatnonzero(covered)
    for start in range(0, where.size, _CHUNK):
        rows = where[start:start + _CHUNK]
        points = _impacts(strokes, x_mm[rows], y_mm[rows], speed_m_s[rows])
        for signal, wave in predictions(points, predictor, hand_arm).items():
            wave = np.asarray(wave, float)
            out.setdefault(signal, np.full(x_mm.size, np.nan))[rows] = (
                wave.max(axis=1) - wave.min(axis=1))
    return out


def _impacts(strokes: StrokeSet, x_mm, y_mm, speed_m_s) -> StrokeSet:
    """Impact points as a StrokeSet without measurements (NaN windows) on the clock of
    ``strokes``: what the hand-arm models predict for (they take the stroke table's speed and
    place and the session's clock)."""
    n = len(x_mm)
    template = strokes.table.iloc[[0] * n].reset_index(drop=True)
    table = template.assign(x_mm=x_mm, y_mm=y_mm, speed_m_s=speed_m_s, used=True,
                            drop_reason="")
    blank = np.full((n, strokes.t_s.size), np.nan)
    raw = np.full((n, strokes.raw_t_s.size), np.nan)
    has_elbow = strokes.elbow_m_s2 is not None
    return replace(strokes, table=table, grip_m_s2=blank, wrist_m_s2=blank, raw_grip_m_s2=raw,
                   raw_wrist_m_s2=raw, elbow_m_s2=blank if has_elbow else None,
                   raw_elbow_m_s2=raw if has_elbow else None)


# ------------------------------------------------------------------------------ one racket
@dataclass(frozen=True)
class _Compared:
    """The strokes compared with the predictions: the stroke table, the per-stroke metrics
    and the strokes to draw."""

    table: pd.DataFrame
    metrics: pd.DataFrame
    waveforms: tuple


def _compare(stroke_set, fits: dict, racket, model, settings: Settings) -> _Compared:
    """Compare every fitted method with the strokes and choose the strokes to draw."""
    aligned, predictions, long = _comparison(stroke_set, fits, racket, model, settings)
    primary = settings.fit_method
    fitted = predictions.get((primary, "fitted"))
    chosen = tables.choose_strokes(aligned.table, racket.face_centre_mm, settings.n_waveforms)
    return _Compared(
        table=tables.stroke_table(fits[primary].strokes, None if fitted is None else fitted[1],
                                  aligned.table.index),
        metrics=tables.metrics_wide(long),
        waveforms=tables.stroke_waves(aligned, predictions, chosen, primary))


class _Steps:
    """The step bar of one racket (``tqdm`` on stderr, off unless ``progress``) and the time
    of each step (from the end of the previous timed step)."""

    NAMES = ("identifying", "fitting", "comparing", "sweeping", "validating", "drawing")

    def __init__(self, racket: str, progress: bool):
        from tqdm import tqdm

        self.bar = tqdm(total=len(self.NAMES), desc=racket, unit="step", file=sys.stderr,
                        leave=False, disable=not progress)
        self.timings_s: dict[str, float] = {}
        self._t0 = time.perf_counter()

    def start(self, name: str) -> None:
        self.bar.set_postfix_str(name)

    def done(self, timing: str | None = None) -> None:
        """One step done; ``timing``: the name its time is kept under (None: not timed)."""
        if timing is not None:
            now = time.perf_counter()
            self.timings_s[timing] = now - self._t0
            self._t0 = now
        self.bar.update()

    def close(self) -> None:
        self.bar.close()


def analyse(racket_id: str | None, hammer: str | os.PathLike, strokes: str | os.PathLike | None = None,
            *, settings: Settings | None = None, progress: bool = False,
            racket: Racket | None = None,
            validation: str | os.PathLike | None = None) -> Analysis:
    """Every step for one racket (``racket_id`` None: the hammer recording's racket).

    ``racket`` (a ``predict.Racket``, from ``--racket-file``) gives the racket's properties
    and id; without it they come from the catalogue, else from the ``racket`` record of the
    hammer test or of the strokes. ``validation``: a VALIDATION.json of these strokes to
    report instead of running the held-out validation (it has no per-stroke rows, so the
    Figure 5 analogue then shows the measured strokes without their held-out predictions);
    needs ``strokes``.

    Warnings of the steps (a fit at the edge of its grid, an implausible modal constant...)
    are not lost and not fatal: each distinct one is kept in the result's ``notes``, which
    the report shows under "Notes and warnings", and, with ``progress``, printed on stderr.
    """
    settings = settings or Settings()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        analysis = _analyse(racket_id, Path(hammer), None if strokes is None else Path(strokes),
                            settings, progress, racket,
                            None if validation is None else Path(validation))
    notes = tuple(dict.fromkeys(f"{analysis.racket}: {w.category.__name__}: {w.message}"
                                for w in caught))
    if progress:
        _print_notes(notes)
    result = replace(analysis.result, notes=analysis.result.notes + notes)
    return replace(analysis, result=result)


def _print_notes(notes: Sequence[str]) -> None:
    from tqdm import tqdm

    for note in notes:
        tqdm.write(f"warning: {note}", file=sys.stderr)


def _analyse(racket_id: str | None, hammer: Path, strokes: Path | None, settings: Settings,
             progress: bool, racket: Racket | None = None,
             given: Path | None = None) -> Analysis:
    import predict
    from predict.validation import extract_strokes
    from wristshock import figures
    from wristshock.report_sections import racket_sections

    if racket is not None:
        racket_id = racket.racket_id
    if given is not None and strokes is None:
        raise PipelineError(f"{given}: a VALIDATION.json goes with the strokes it validated; "
                            "give the strokes recording too")
    steps = _Steps(racket_id or hammer.stem, progress)
    try:
        inputs: dict = {}
        steps.start("identifying")
        hammer_rec, hammer_info = _read(hammer, "hammer test", inputs)
        racket_id = racket_id or hammer_rec.racket_id
        infos, fits, compared = [hammer_info], None, None
        strokes_rec = None
        if strokes is not None:
            # read now (the index only): the racket may be described by the strokes alone
            strokes_rec, strokes_info = _read(strokes, "strokes", inputs)
            infos.append(strokes_info)
            if strokes_rec.racket_id and strokes_rec.racket_id != racket_id:
                raise PipelineError(f"{strokes}: strokes of racket {strokes_rec.racket_id!r}, "
                                    f"the hammer test {hammer} is of {racket_id!r}")
        racket = racket if racket is not None else _racket(racket_id, hammer_rec, strokes_rec)
        ident_result = _identify(hammer_rec, settings)
        model = ident_result.model
        steps.done("ident")
        if strokes is not None:
            steps.start("fitting")
            stroke_set = extract_strokes(strokes_rec)
            fits = _fit(stroke_set, strokes_rec, racket, model, settings)
            steps.done("fit")
            steps.start("comparing")
            compared = _compare(stroke_set, fits, racket, model, settings)
            steps.done("compare")
        else:
            steps.done()
            steps.done()
        steps.start("sweeping")
        predictor = _predictor(racket, model, fits, settings.fit_method, settings)
        knobs = predictor.knobs.stroke_options()
        held = predictor.held_model
        sweep = _sweep(racket, held, knobs, settings, settings.fit_method)
        spots = predict.sweet_spots(racket, held, sweep, arm_mass_kg=knobs.get("arm_mass_kg", 1.0))
        profile = _profile(racket, model, fits, settings)
        steps.done("sweep")
        validation, summary = None, None
        if strokes is not None and (settings.validate or given is not None):
            steps.start("validating")
            try:
                validation, summary = _validate(stroke_set, fits, racket, model, sweep,
                                                profile, settings, strokes, progress, given)
            except FitError as exc:
                # too few strokes for the folds: the report says so and shows the rest
                warnings.warn(f"{VALIDATION_NOT_RUN}: {exc}", UserWarning, stacklevel=2)
            steps.done("validate")
        else:
            steps.done()
        result = RacketResult(
            racket=racket_id, model=model, predictor=predictor, hammer_path=hammer,
            strokes_path=strokes, recordings=tuple(infos),
            hits=tables.hit_table(getattr(ident_result, "hits", None)),
            strokes=compared.table if compared else None,
            fits={m: FitSummary.from_fit(f) for m, f in (fits or {}).items()},
            metrics=compared.metrics if compared else None,
            waveforms=compared.waveforms if compared else (), profile=profile,
            sweep=sweep, spots=spots, validation=summary)
        steps.start("drawing")
        # the figures render here, in the worker process
        sections = racket_sections(result, figures.ident_figures(ident_result))
        steps.done("figures")
    finally:
        steps.close()
    return Analysis(racket=racket_id, model=model,
                    fit=fits[settings.fit_method] if fits else None, sweep=sweep,
                    result=replace(result, timings_s=dict(steps.timings_s)), inputs=inputs,
                    sections=sections, validation=validation)


# ------------------------------------------------------------------------------ several rackets
def _run_one(job: tuple) -> Analysis:
    racket_id, hammer, strokes, settings, progress, racket, validation = job
    return analyse(racket_id, hammer, strokes, settings=settings, progress=progress,
                   racket=racket, validation=validation)


def analyse_many(jobs: Sequence[tuple], settings: Settings | None = None,
                 progress: bool = False) -> list[Analysis]:
    """``analyse`` for each ``(racket_id, hammer, strokes)``, ``(racket_id, hammer, strokes,
    racket)`` or ``(racket_id, hammer, strokes, racket, validation)`` (``racket`` a
    ``predict.Racket`` or None; ``validation`` a VALIDATION.json to report, or None), in
    parallel when cores allow.

    Results come back in the order of ``jobs``. With ``settings.jobs`` None the number of
    worker processes is min(len(jobs), cores); 1 runs in this process. ``progress``: a bar
    of the rackets on stderr (and, in this process, of each racket's steps); the warnings of
    each racket are printed when it is done.
    """
    from tqdm import tqdm

    settings = settings or Settings()
    n_workers = settings.jobs or min(len(jobs), os.cpu_count() or 1)
    serial = n_workers <= 1 or len(jobs) <= 1
    # In worker processes a step bar would interleave with the others': the rackets' bar
    # (here) says how far the run is, and the notes are printed here as each racket ends.
    work = [(r, h, s, settings, progress and serial, rest[0] if rest else None,
             rest[1] if len(rest) > 1 else None)
            for r, h, s, *rest in jobs]
    bar = tqdm(total=len(work), desc="rackets", unit="racket", file=sys.stderr,
               disable=not progress)
    try:
        if serial:
            out = []
            for job in work:
                out.append(_run_one(job))
                bar.update()
            return out
        results: dict[int, Analysis] = {}
        with concurrent.futures.ProcessPoolExecutor(max_workers=n_workers) as pool:
            futures = {pool.submit(_run_one, job): i for i, job in enumerate(work)}
            for future in concurrent.futures.as_completed(futures):
                analysis = future.result()
                results[futures[future]] = analysis
                if progress:
                    _print_notes(analysis.result.notes)
                bar.update()
        return [results[i] for i in range(len(work))]
    finally:
        bar.close()


# ------------------------------------------------------------------------------ outputs
def write_outputs(analysis: Analysis, directory: str | os.PathLike) -> dict[str, Path]:
    """``model.json``, ``fit.json`` (when strokes were fitted), ``validation.json`` (when they
    were validated: VALIDATION.json, ``wristshock-validation/1``) and ``sweep.csv`` in
    ``directory``."""
    directory = Path(directory)
    written = {"model": analysis.model.save(directory / "model.json")}
    if analysis.fit is not None:
        written["fit"] = write_text_atomic(directory / "fit.json", analysis.fit.to_json())
    if analysis.result.validation is not None:
        # the VALIDATION.json form the report read: the run's, or the file it was given
        written["validation"] = write_json_atomic(directory / "validation.json",
                                                  analysis.result.validation.data)
    if analysis.sweep is not None:
        written["sweep"] = write_csv(analysis.sweep, directory / "sweep.csv")
    return written


def build_report(analyses: Sequence[Analysis], settings: Settings, *, command: str | None = None,
                 timings_s: dict | None = None, title: str = "wristshock validation report"):
    """The validation report (``wristshock.report.Report``) of the analysed rackets."""
    from wristshock import report_sections

    inputs = {}
    for a in analyses:
        inputs.update(a.inputs)
    return report_sections.build_report(
        [a.result for a in analyses], settings=settings.to_dict(), inputs=inputs, title=title,
        command=command, timings_s=timings_s,
        sections={a.racket: a.sections for a in analyses if a.sections is not None})


__all__ = [
    "RACKETS",
    "VALIDATION_NOT_RUN",
    "Analysis",
    "PipelineError",
    "Settings",
    "analyse",
    "analyse_many",
    "build_report",
    "file_info",
    "read_validation",
    "sample_recordings",
    "sha256_file",
    "write_outputs",
]
