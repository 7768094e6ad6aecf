"""The end-to-end pipeline of one racket: recordings -> ident -> fit -> predict -> report data.

:func:`analyse` runs every step for one hammer test (and optionally one stroke session) and
returns an :class:`Analysis`: the modal model, the fit, the sweep, the
:class:`~wristshock.results.RacketResult` that the report lays out and the racket's report
sections, rendered. :func:`analyse_many` runs several rackets, in parallel processes when
there are cores for it; :func:`write_outputs` writes ``model.json``, ``fit.json`` and
``sweep.csv`` (and ``validation.json``); :func:`build_report` makes the report.
``wristshock report`` and ``wristshock demo`` are thin wrappers around these.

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
   ``Settings.validation``), and with the validated (default) method, fitted on all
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
import multiprocessing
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
from predict.methods import Method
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
#: the note of a run whose strokes could not be validated held out (too few for the folds)
VALIDATION_NOT_RUN = report_validation.NOT_RUN


class PipelineError(ValueError):
    """Inputs the pipeline cannot use (a missing recording, a racket it cannot name...)."""


@dataclass(frozen=True)
class Settings:
    """Every parameter of the pipeline, with the defaults of docs/physics.rst and docs/design.rst.

    The multiplier fit's options are a ``predict.validation.FitOptions`` (``fit``: what it
    frees, its bootstrap and seed, and in ``fit.start`` the predictor's knobs before any fit,
    those of ``predict.defaults``), the held-out validation's a
    ``predict.validation.ValidationOptions`` (``validation``: its folds, the bootstrap of each
    fold's fit, whose intervals are not scored, and the floor's draws); the pipeline's
    validation.json is then ``wristshock validate``'s.

    ``band_hz``/``max_order`` go to ``ident.identify`` (None: its defaults). The multipliers
    are fitted for each predictor method of ``methods``; ``fit_method`` is the one whose fit
    is written to ``fit.json`` (with the hand-arm models) and used for the sweep; the defaults
    are those of ``wristshock fit-damping`` (``convolution``, with a wrist gain and a frequency
    scale). ``speed_m_s`` is the speed of the sweep and of the Figure 4/5 analogues (the
    paper's 30 m/s); ``n_waveforms`` strokes are drawn against their predictions. ``jobs``:
    worker processes of :func:`analyse_many` (None: one a racket, at most one a core).

    ``validate``: run the held-out validation when there are strokes (``wristshock
    validate``'s K-fold, written to ``validation.json``). ``leave_racket_out``: with two
    rackets or more with strokes (and ``validate``), each racket scored by the player fitted
    on the others' strokes (``wristshock validate --leave-racket-out``), and the player fitted
    on every racket's; the sweeps, face maps and sweet spots then come from the player that
    did not see the racket. ``player``: a PLAYER.json for every racket instead (``wristshock
    report --player``): the sweeps come from it, and with strokes it scores them (no fitting;
    it becomes the default method).
    """

    band_hz: tuple | None = None
    max_order: int | None = None
    fit_method: str = defaults.FIT_METHOD
    methods: tuple = defaults.MODAL_METHODS
    fit: FitOptions = field(default_factory=FitOptions)
    validation: ValidationOptions = field(default_factory=ValidationOptions)
    speed_m_s: float = 30.0
    sweep_nx: int = 61
    sweep_ny: int = 31
    profile_step_mm: float = 20.0
    n_waveforms: int = 3
    jobs: int | None = None
    validate: bool = True
    leave_racket_out: bool = True
    player: str | None = None

    def to_dict(self) -> dict:
        """The settings as the report's provenance records them (JSON types)."""
        data = asdict(self)
        data["band_hz"] = None if self.band_hz is None else [float(v) for v in self.band_hz]
        data["methods"] = list(self.methods)
        data["predictor_defaults"] = _predictor_defaults()
        return data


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
    sections, rendered where the racket was analysed; ``players``: the run's players
    (``wristshock.players.PlayersRun``: the leave-one-racket-out, the player fitted on every
    racket, each racket's view), the same for every racket of the run, None without.
    """

    racket: str
    model: ModalModel
    fit: FitResult | None
    sweep: pd.DataFrame | None
    result: RacketResult
    inputs: dict = field(default_factory=dict)
    sections: RacketSections | None = None
    validation: ValidationResult | None = None
    players: object = None   # wristshock.players.PlayersRun: the run's players, when any


# ------------------------------------------------------------------------------ inputs
def file_info(path: str | os.PathLike) -> dict:
    """Path, size and SHA-256 of an input file, for the provenance.

    Parameters
    ----------
    path : str or os.PathLike
        An existing file.

    Returns
    -------
    dict
        ``path`` (str, as given), ``bytes`` (int, the size) and ``sha256`` (str, hex).
    """
    path = Path(path)
    return {"path": str(path), "bytes": path.stat().st_size, "sha256": sha256_file(path)}


def sample_recordings(directory: str | os.PathLike | None = None,
                      rackets: Sequence[str] = RACKETS) -> list[tuple[str, Path, Path]]:
    """``(racket, hammer.mcap, strokes.mcap)`` of the sample recordings shipped in ``recordings``.

    Parameters
    ----------
    directory : str, os.PathLike or None, optional
        The folder of the recordings, named ``<racket>_hammer.mcap`` and
        ``<racket>_strokes.mcap``; None: the ``samples`` folder of the ``recordings`` package.
    rackets : sequence of str, optional
        The rackets' ids, by default ``RACKETS`` (the three sample rackets: IS-10, TSL,
        EOS120A).

    Returns
    -------
    list of tuple (str, pathlib.Path, pathlib.Path)
        One ``(racket, hammer test, strokes)`` a racket, in the order of ``rackets``: jobs
        for :func:`analyse_many`.

    Raises
    ------
    PipelineError
        A recording is missing.
    """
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
    return predict.Predictor(racket, model, method=method, knobs=settings.fit.start)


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
    from predict.validation import MultiplierFit

    # the hand-arm transmissions go with the fit that is written out
    options = replace(settings.fit, fit_hand_arm=method == settings.fit_method)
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
        variants = {"default": fitted.with_knobs(**vars(settings.fit.start)),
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


#: points predicted at once in a sweep of the ``handarm`` method (its regressors take about
#: 2.5 MB a point)
_SWEEP_BLOCK = 128


def _given_player(settings: Settings, racket, model):
    """The predictor of the ``player`` method with ``settings.player`` (None without one);
    a model without what the coupling needs is refused naming the player's file."""
    if settings.player is None:
        return None
    import predict
    from predict.player import Player

    predictor = predict.Predictor(racket, model, player=Player.load(settings.player))
    predictor.held_modes(where=f"the modal model of {racket.racket_id}")
    return predictor


def _shown(predictor, fits: dict | None, settings: Settings, player=None) -> tuple:
    """The predictor whose sweep, face maps and sweet spots the report shows, and its method
    in words: the given player's; else with a fit that has hand-arm models ``handarm`` (the
    method the per-session verdict validates), fitted on all the strokes; else the primary
    method, fitted or at the default knobs."""
    if player is not None:
        return player, f"player ({player.player.name!r}, the PLAYER.json {settings.player})"
    fit = (fits or {}).get(settings.fit_method)
    if fit is not None and getattr(fit, "hand_arm", None) is not None:
        return (fit.predictor().with_hand_arm(fit.hand_arm),
                "handarm, fitted on all the strokes of this session")
    return predictor, f"{predictor.method}, {'fitted' if fits else 'at the default knobs'}"


def _clock_of(shown, strokes) -> dict:
    """The clock a sweep of ``shown`` is predicted on: with the ``handarm`` method the
    strokes' (``t_s``, ``fs_hz``; the clock its models were identified on and its held-out
    scores are measured on), else the predictor's default."""
    if shown.method == Method.HANDARM and strokes is not None:
        return {"t_s": strokes.t_s, "fs_hz": strokes.fs_hz}
    return {}


def _sweep_of(shown, settings: Settings, strokes=None) -> pd.DataFrame:
    """The face swept by the shown predictor at ``settings.speed_m_s`` (SWEEP.csv): the
    modal methods through ``predict.grid_sweep`` with their knobs, the others through the
    predictor itself (``predict.grid_sweep_of``, on ``_clock_of``)."""
    import predict

    if shown.method in (Method.HANDARM, Method.PLAYER):
        return predict.grid_sweep_of(shown, settings.speed_m_s, nx=settings.sweep_nx,
                                     ny=settings.sweep_ny, block=_SWEEP_BLOCK,
                                     **_clock_of(shown, strokes))
    return _sweep(shown.racket, shown.held_model, shown.knobs.stroke_options(), settings,
                  shown.method)


def _profile(racket, model, fits: dict | None, settings: Settings,
             shown=None, strokes=None) -> Profile:
    """Predicted wrist peak-to-peak along the long axis (the Figure 5 analogue), with each
    method's fitted knobs and frequency scale, and its fitted wrist gain beside it; with
    ``shown`` of the ``handarm`` or ``player`` method, its line too."""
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
    if shown is not None and shown.method in (Method.HANDARM, Method.PLAYER):
        line = predict.centreline_sweep_of(shown, settings.speed_m_s,
                                           step_mm=settings.profile_step_mm,
                                           block=_SWEEP_BLOCK, **_clock_of(shown, strokes))
        values = line["wrist_pp_m_s2"].to_numpy(float)
        if x_mm is None or values.size == np.size(x_mm):
            x_mm = line["x_mm"].to_numpy(float)
            label = Method.PLAYER.value if shown.method == Method.PLAYER else "handarm, fitted"
            pp[label], gains[label] = values, 1.0
    return Profile(speed_m_s=settings.speed_m_s, x_mm=x_mm, pp=pp, gains=gains)


# ------------------------------------------------------------------------------ validation
#: impact points predicted at once by the hand-arm models (their regressors take
#: inputs x poles x points x samples complex numbers)
_CHUNK = 128
#: points along the long axis for the Figure 5 analogue of the validated methods
_AXIS_POINTS = 49


def read_validation(path: str | os.PathLike, racket_id: str) -> dict:
    """A VALIDATION.json file (``wristshock-validation/1``) of racket ``racket_id``.

    Parameters
    ----------
    path : str or os.PathLike
        The file (``wristshock validate``'s output).
    racket_id : str
        The racket the report's recordings are of; the file's ``racket``, when it has one,
        must be the same (case aside).

    Returns
    -------
    dict
        The file's JSON, with at least ``format``, ``methods``, ``floor`` and
        ``default_method``.

    Raises
    ------
    PipelineError
        The file cannot be read or is not JSON, is of another format, lacks one of those
        keys, or is of another racket.
    """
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


def _trained_on(player) -> tuple:
    """The rackets a player was fitted on (its ``fitted_on`` sessions)."""
    return tuple(str(s.get("racket")) for s in (player.fitted_on or {}).get("sessions", []))


def _fitted_on_these(player, source: Path) -> bool:
    """Whether the strokes recording ``source`` is one the player was fitted on (its path,
    or its checksum in the player's provenance)."""
    sessions = (player.fitted_on or {}).get("sessions", [])
    for entry in sessions:
        path = Path(str(entry.get("source", "")))
        if path.is_file() and source.is_file() and os.path.samefile(path, source):
            return True
    checksums = {(s.get("strokes") or {}).get("sha256")
                 for s in (player.provenance or {}).get("sessions", [])}
    return bool(checksums - {None}) and sha256_file(source) in checksums


def _score_player(stroke_set: StrokeSet, shown, sweep, settings: Settings, source: Path,
                  data: dict, scores: pd.DataFrame | None) -> tuple:
    """The given player scoring the strokes (``racket_out.score_player``, no fitting),
    added to the validation's ``data`` as its default method (with ``hand_held``,
    ``warnings`` and the player), its scores to ``scores``, and the player's view."""
    from predict.validation.racket_out import score_player
    from wristshock.players import ViewSettings, player_view

    score = score_player(stroke_set, shown, settings.validation)
    figures = score.result.methods[score.result.default_method]
    notes = list(score.warnings)
    inside = _fitted_on_these(shown.player, source)
    if inside:
        notes.append(f"the player {shown.player.name!r} was fitted on these strokes "
                     f"({source.name}): its figures are in-sample, not held out")
        warnings.warn(notes[-1], UserWarning, stacklevel=2)
    data = {**data, "methods": {"player": figures, **data["methods"]},
            "default_method": "player", "hand_held": score.hand_held, "warnings": notes,
            "player": score.to_dict()["player"]}
    table = stroke_set.table[["x_mm", "y_mm", "speed_m_s"]]
    mine = score.result.scores.join(table, on="stroke")
    scores = mine if scores is None else pd.concat([mine, scores], ignore_index=True)
    view = player_view(shown, ViewSettings(settings.speed_m_s, settings.sweep_nx,
                                           settings.sweep_ny), sweep=sweep,
                       strokes=stroke_set, scores=score.result.scores,
                       figures={"player": figures}, hand_held=score.hand_held,
                       warnings=tuple(notes), trained_on=_trained_on(shown.player),
                       held_out=not inside, source=str(settings.player))
    return data, scores, view


def _validate(stroke_set: StrokeSet, fits: dict, racket, model, sweep: pd.DataFrame,
              profile: Profile, settings: Settings, source: Path, progress: bool,
              given: Path | None = None, *, shown=None) -> tuple:
    """The held-out validation (``cross_validate``, as ``wristshock validate`` runs it; or
    the VALIDATION.json ``given``, with no per-stroke rows), and with its default (validated)
    method and the paper's, each fitted on all the strokes, the peak-to-peak along the long
    axis at the strokes' median speed and, for the default method, over the swept face at
    the sweep's speed (the face's sweep itself when ``shown``, the predictor that swept it,
    is the default method's). With ``shown`` of the ``player`` method (a given player), the
    player scores the strokes too and is the default. Returns the ``ValidationResult`` (None
    for a given file), the ``ValidationSummary`` and the player's view (None without)."""
    import predict
    from predict.validation.compare import reject_uncovered
    from predict.validation.crossval import cross_validate

    base = predict.Predictor(racket, model, method=defaults.FIT_METHOD)
    if given is None:
        # in this process (one racket, as ``report`` of one pair runs it) the folds' fits
        # take the cores; a worker of analyse_many's pool, one racket of several, keeps one
        in_worker = multiprocessing.parent_process() is not None
        result = cross_validate(stroke_set, base, settings.validation,
                                progress=progress,
                                workers=1 if in_worker else settings.jobs or os.cpu_count() or 1)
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
    view = None
    if shown is not None and shown.method == Method.PLAYER:
        data, scores, view = _score_player(stroke_set, shown, sweep, settings, source, data,
                                           scores)
    default = str(data["default_method"])
    work = reject_uncovered(stroke_set, base)
    used = work.select(work.used)
    drawn = [m for m in dict.fromkeys((default, "kawazoe")) if m in data["methods"]]
    fitted = {m: ((shown, None) if m == Method.PLAYER else
                  _validated_predictor(m, fits, used, base, settings)) for m in drawn}
    x_mm = np.linspace(float(np.min(profile.x_mm)), float(np.max(profile.x_mm)), _AXIS_POINTS)
    speed = float(np.median(used.table["speed_m_s"].to_numpy(float)))
    pp: dict = {}
    for method, (predictor, hand_arm) in fitted.items():
        line = _peaks(used, predictor, hand_arm, x_mm, np.zeros_like(x_mm),
                      np.full_like(x_mm, speed))
        for signal, values in line.items():
            pp.setdefault(signal, {})[method] = values
    validated = sweep.copy()
    if shown is None or shown.method != default:
        # the face swept by another method than the validated one: the validated one's
        # peak-to-peak over the same points, on the strokes' clock
        for signal, values in _peaks(used, *fitted[default], sweep["x_mm"].to_numpy(float),
                                     sweep["y_mm"].to_numpy(float),
                                     sweep["speed_m_s"].to_numpy(float)).items():
            validated[f"{signal}_pp_m_s2"] = values
    waves = {m: result.waves[m] for m in drawn if result is not None and m in result.waves}
    summary = ValidationSummary(data=data, strokes=scores,
                                axis=AxisPeaks(speed_m_s=speed, x_mm=x_mm, pp=pp),
                                sweep=validated, source=str(given or source), waves=waves)
    return result, summary, view


def _validated_predictor(method: str, fits: dict, used: StrokeSet, base, settings: Settings):
    """``(predictor, hand_arm)`` of ``method`` fitted on all the used strokes: the pipeline's
    own fit where it has one (``handarm``: a fit with hand-arm models), else the
    cross-validation's in-sample fit (``crossval.fit_method``)."""
    from predict.validation.crossval import fit_method

    if method == Method.HANDARM:
        fit = next((f for f in fits.values() if getattr(f, "hand_arm", None) is not None), None)
        if fit is not None:
            return fit.predictor(), fit.hand_arm
    elif method in fits:
        return fits[method].predictor(), None
    fold = fit_method(used, base, method, settings.validation.n_boot)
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

    Parameters
    ----------
    racket_id : str or None
        The racket's id (the catalogue's, or a recording's racket record's); None: the
        hammer recording's. With ``racket``, its id is used instead.
    hammer : str or os.PathLike
        The hammer-test recording (MCAP).
    strokes : str, os.PathLike or None, optional
        The strokes recording of the same racket; None: the hammer test alone (no fit, no
        comparison with strokes, no validation).
    settings : Settings, optional
        None: ``Settings()``.
    progress : bool, optional
        A bar of the steps on stderr, and the warnings printed.
    racket : predict.Racket, optional
        The racket's properties (``--racket-file``); None: the catalogue's, else the
        recordings'.
    validation : str, os.PathLike or None, optional
        A VALIDATION.json of these strokes (:func:`read_validation`) to report instead of
        running the held-out validation; used even with ``settings.validate`` off.

    Returns
    -------
    Analysis
        The model, the primary method's fit (None without strokes), the sweep (SWEEP.csv's
        table), the :class:`~wristshock.results.RacketResult` with the warnings in its
        ``notes`` and the time of each step (s) in its ``timings_s``, the input files, the
        rendered sections and the ``ValidationResult`` (None without strokes, without
        validation, with a given VALIDATION.json or when the folds could not be fitted);
        ``players`` is None (:func:`analyse_many` sets it).

    Raises
    ------
    PipelineError
        A VALIDATION.json without strokes, strokes of another racket than the hammer
        test's, or a VALIDATION.json that :func:`read_validation` refuses.
    ValueError
        An error of a step (a recording that cannot be read, a racket that cannot be
        named, a primary fit that fails). Too few strokes for the validation's folds is a
        note, not an error.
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
        player = _given_player(settings, racket, model)
        shown, sweep_method = _shown(predictor, fits, settings, player)
        stroke_clock = stroke_set if strokes is not None else None
        sweep = _sweep_of(shown, settings, stroke_clock)
        spots = predict.sweet_spots_of(shown, sweep)
        profile = _profile(racket, model, fits, settings, shown, stroke_clock)
        steps.done("sweep")
        validation, summary, view = None, None, None
        if strokes is not None and (settings.validate or given is not None):
            steps.start("validating")
            try:
                validation, summary, view = _validate(
                    stroke_set, fits, racket, model, sweep, profile, settings, strokes,
                    progress, given, shown=shown)
            except FitError as exc:
                # too few strokes for the folds: the report says so and shows the rest
                warnings.warn(f"{VALIDATION_NOT_RUN}: {exc}", UserWarning, stacklevel=2)
            steps.done("validate")
        else:
            steps.done()
        if player is not None and view is None:
            from wristshock.players import ViewSettings, player_view

            view = player_view(player, ViewSettings(settings.speed_m_s, settings.sweep_nx,
                                                    settings.sweep_ny), sweep=sweep,
                               spots=spots, trained_on=_trained_on(player.player),
                               held_out=racket.racket_id not in _trained_on(player.player),
                               source=str(settings.player))
        result = RacketResult(
            racket=racket_id, model=model, predictor=predictor, hammer_path=hammer,
            strokes_path=strokes, recordings=tuple(infos),
            hits=tables.hit_table(getattr(ident_result, "hits", None)),
            strokes=compared.table if compared else None,
            fits={m: FitSummary.from_fit(f) for m, f in (fits or {}).items()},
            metrics=compared.metrics if compared else None,
            waveforms=compared.waveforms if compared else (), profile=profile,
            sweep=sweep, spots=spots, validation=summary, sweep_method=sweep_method,
            sweep_predictor=shown, player_view=view)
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


@dataclass(frozen=True)
class RacketJob:
    """One racket of a run (:func:`analyse_many`): its id (None: the hammer test's), the
    hammer test, the strokes (None: the hammer test alone), the racket's properties (a
    ``predict.Racket`` from ``--racket-file``; None: the catalogue's or the recordings') and
    a VALIDATION.json to report instead of running the held-out validation (None)."""

    racket_id: str | None
    hammer: str | os.PathLike
    strokes: str | os.PathLike | None = None
    racket: Racket | None = None
    validation: str | os.PathLike | None = None


def analyse_many(jobs: Sequence[RacketJob | tuple], settings: Settings | None = None,
                 progress: bool = False) -> list[Analysis]:
    """``analyse`` for each :class:`RacketJob` (or the tuple of its fields, in order), in
    parallel when cores allow; with two rackets or more with strokes (and
    ``settings.leave_racket_out``, ``settings.validate``, no ``settings.player``), the
    leave-one-racket-out too (``wristshock.players.Plan``: each racket scored by the player
    fitted on the others, the player fitted on every racket), its jobs in the same workers,
    each started as soon as the analyses it needs are done.

    Results come back in the order of ``jobs``, each with the run's players (``players``)
    and, where a player predicted it, its sweep, face maps and sweet spots from that player.
    With ``settings.jobs`` None the number of worker processes is min(jobs, cores); 1 runs in
    this process. ``progress``: a bar of the rackets (and the players' jobs) on stderr (and,
    in this process, of each racket's steps); the warnings of each racket are printed when
    it is done.

    Parameters
    ----------
    jobs : sequence of RacketJob or tuple
        The rackets, each a :class:`RacketJob` or the tuple of its fields in their order
        (``racket_id, hammer[, strokes[, racket[, validation]]]``), as
        :func:`sample_recordings` returns them.
    settings : Settings, optional
        The same for every racket; None: ``Settings()``.
    progress : bool, optional
        Bars on stderr and the warnings printed (above).

    Returns
    -------
    list of Analysis
        One a job, in the order of ``jobs``. When the leave-one-racket-out failed, its
        message is added to every racket's ``notes`` and the analyses keep their own
        sweeps, without players.
    """
    from tqdm import tqdm

    settings = settings or Settings()
    n_workers = settings.jobs or min(len(jobs), os.cpu_count() or 1)
    jobs = [job if isinstance(job, RacketJob) else RacketJob(*job) for job in jobs]
    work = [(j.racket_id, j.hammer, j.strokes, settings, False, j.racket, j.validation)
            for j in jobs]
    plan = _player_plan(work, settings)
    serial = n_workers <= 1 or (len(jobs) <= 1 and plan is None)
    # In worker processes a step bar would interleave with the others': the rackets' bar
    # (here) says how far the run is, and the notes are printed here as each racket ends.
    work = [(*job[:4], progress and serial, *job[5:]) for job in work]
    total = len(work) + (plan.n_jobs if plan is not None else 0)
    bar = tqdm(total=total, desc="rackets" if plan is None else "rackets and players",
               unit="job", file=sys.stderr, disable=not progress)
    analyses: dict[int, Analysis] = {}

    def analysed(i: int, analysis: Analysis) -> None:
        analyses[i] = analysis
        if progress and not serial:
            _print_notes(analysis.result.notes)
        bar.update()

    try:
        if serial:
            for i, job in enumerate(work):
                analysed(i, _run_one(job))
            if plan is not None:
                plan.run_here(analyses)
                bar.update(plan.n_jobs)
        else:
            _run_pool(work, plan, n_workers, analyses, analysed, bar)
    finally:
        bar.close()
    out = [analyses[i] for i in range(len(work))]
    if plan is None:
        return out
    views, run, failed = plan.finish(out)
    if failed is not None:
        warnings.warn(failed, UserWarning, stacklevel=2)
        return [replace(a, result=replace(a.result, notes=a.result.notes + (failed,)))
                for a in out]
    return _with_players(out, views, run, plan)


def _with_players(analyses: list, views: dict, run, plan) -> list:
    """Each analysis with the run's players and its view (job index -> ``PlayerView``): the
    result's sweep, sweet spots and method from the player, the player's line on the
    profile, its face sections drawn again from them; the warnings of the plan's jobs in
    its notes."""
    from wristshock import report_sections

    out = []
    for i, a in enumerate(analyses):
        notes = tuple(n for n in plan.notes_of(i) if n not in a.result.notes)
        a = replace(a, result=replace(a.result, notes=a.result.notes + notes))
        view = views.get(i)
        if view is None:
            out.append(replace(a, players=run))
            continue
        profile = a.result.profile
        if profile is not None and view.axis is not None and len(view.axis):
            line = np.interp(profile.x_mm, view.axis["x_mm"].to_numpy(float),
                             view.axis["wrist_pp_m_s2"].to_numpy(float),
                             left=np.nan, right=np.nan)
            profile = replace(profile, pp={**profile.pp, "player": line},
                              gains={**profile.gains, "player": 1.0})
        r = replace(a.result, sweep=view.sweep, spots=view.spots, sweep_method=view.label,
                    sweep_predictor=view.predictor, player_view=view, profile=profile)
        sections = a.sections
        if sections is not None:
            sections = replace(sections, face=tuple(report_sections.along_face_section(r)
                                                    + report_sections.face_section(r)))
        out.append(replace(a, result=r, sweep=view.sweep, sections=sections, players=run))
    return out


def _player_plan(work: list, settings: Settings):
    """The leave-one-racket-out's jobs (``wristshock.players.Plan``) when the run has one:
    two rackets or more with strokes, validation and leave-racket-out on, no given player,
    each racket once."""
    if not (settings.leave_racket_out and settings.validate) or settings.player is not None:
        return None
    with_strokes = [job[2] is not None for job in work]
    if sum(with_strokes) < 2:
        return None
    import recordings
    from wristshock.players import Plan, ViewSettings

    ids = []
    for racket_id, hammer, _, _, _, racket, _ in work:
        if racket is not None:
            racket_id = racket.racket_id
        ids.append(str(racket_id or recordings.read(hammer).racket_id))
    stroked = [i.upper() for i, has in zip(ids, with_strokes) if has]
    if len(set(stroked)) != len(stroked):
        warnings.warn(f"the leave-one-racket-out validation is not run: a racket's strokes "
                      f"are given more than once ({sorted(stroked)})", UserWarning, stacklevel=3)
        return None
    return Plan(ids, with_strokes, settings.validation,
                ViewSettings(settings.speed_m_s, settings.sweep_nx, settings.sweep_ny))


def _run_pool(work: list, plan, n_workers: int, analyses: dict, analysed, bar) -> None:
    """The analyses and the plan's jobs in one pool of ``n_workers`` processes."""
    from predict.jobs import JobCall, one_blas_thread

    with concurrent.futures.ProcessPoolExecutor(max_workers=n_workers,
                                                initializer=one_blas_thread) as pool:
        futures = {pool.submit(_run_one, job): ("analysis", i) for i, job in enumerate(work)}
        while futures:
            finished, _ = concurrent.futures.wait(
                futures, return_when=concurrent.futures.FIRST_COMPLETED)
            for future in finished:
                key = futures.pop(future)
                if key[0] == "analysis":
                    analysed(key[1], future.result())
                else:
                    try:
                        result, caught, seconds = future.result()
                    except ValueError as exc:
                        plan.fail(key, exc)
                    else:
                        # the job's warnings go to its racket's notes, as an analysis's do
                        new = plan.keep(key, caught)
                        if bar.disable is False:
                            _print_notes(new)
                        plan.record(key, result, seconds)
                    bar.update()
                if plan is not None:
                    for job_key, function, job in plan.ready(analyses):
                        futures[pool.submit(JobCall(function), job)] = job_key


def write_run_outputs(analyses: Sequence[Analysis], directory: str | os.PathLike) -> dict:
    """The run's players in ``directory``: ``validation_racket_out.json`` (VALIDATION.json
    version 2, the leave-one-racket-out) and ``player.json`` (PLAYER.json: the player fitted
    on every racket's strokes); nothing without them.

    Parameters
    ----------
    analyses : sequence of Analysis
        The run's analyses (:func:`analyse_many`); the run's players are the first
        ``players`` that is not None, and each racket's strokes file goes into the
        provenance.
    directory : str or os.PathLike
        The folder written in (made when missing).

    Returns
    -------
    dict
        ``validation_racket_out`` and, when a player was fitted on every racket,
        ``player``: the ``pathlib.Path`` written; empty when the run has no players or no
        leave-one-racket-out result.
    """
    run = next((a.players for a in analyses if a.players is not None), None)
    if run is None or run.result is None:
        return {}
    directory = Path(directory)
    data = run.to_dict()
    data["provenance"] = {"tool": f"wristshock {__version__}", "command": "pipeline",
                          "sessions": [dict(a.inputs.get(Path(str(a.result.strokes_path)).name)
                                            or {}, racket=a.racket)
                                       for a in analyses if a.result.strokes_path is not None]}
    written = {"validation_racket_out": write_json_atomic(
        directory / "validation_racket_out.json", data)}
    if run.player is not None:
        player = replace(run.player, provenance={"tool": f"wristshock {__version__}",
                                                 "command": "pipeline",
                                                 "sessions": data["provenance"]["sessions"]})
        player.save(directory / "player.json")
        written["player"] = directory / "player.json"
    return written


# ------------------------------------------------------------------------------ outputs
def write_outputs(analysis: Analysis, directory: str | os.PathLike) -> dict[str, Path]:
    """``model.json``, ``fit.json`` (when strokes were fitted), ``validation.json`` (when they
    were validated: VALIDATION.json, ``wristshock-validation/1``) and ``sweep.csv`` in
    ``directory``.

    Parameters
    ----------
    analysis : Analysis
        One racket's analysis (:func:`analyse`).
    directory : str or os.PathLike
        The folder written in (made when missing), such as ``out/<racket>``.

    Returns
    -------
    dict of str to pathlib.Path
        ``model``, ``fit``, ``validation``, ``sweep`` -> the file written, for those written.
        The validation written is the one the report shows: the run's, or the VALIDATION.json
        it was given.
    """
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
    """The validation report (``wristshock.report.Report``) of the analysed rackets.

    Parameters
    ----------
    analyses : sequence of Analysis
        The rackets, in the report's order, with their sections rendered where they were
        analysed (the others are rendered here).
    settings : Settings
        The run's settings, recorded in the provenance (:meth:`Settings.to_dict`).
    command : str or None, optional
        The command line that wrote the report, shown in the provenance (None: none shown).
    timings_s : dict or None, optional
        Step name -> seconds, shown with each racket's step times.
    title : str, optional
        The report's title.

    Returns
    -------
    wristshock.report.Report
        The report (``wristshock.report.write_html`` writes it).
    """
    from wristshock import report_sections

    inputs = {}
    for a in analyses:
        inputs.update(a.inputs)
    return report_sections.build_report(
        [a.result for a in analyses], settings=settings.to_dict(), inputs=inputs, title=title,
        command=command, timings_s=timings_s,
        sections={a.racket: a.sections for a in analyses if a.sections is not None},
        runs={a.racket: getattr(a, "players", None) for a in analyses})


__all__ = [
    "RACKETS",
    "VALIDATION_NOT_RUN",
    "Analysis",
    "PipelineError",
    "RacketJob",
    "Settings",
    "analyse",
    "analyse_many",
    "build_report",
    "file_info",
    "write_run_outputs",
    "read_validation",
    "sample_recordings",
    "sha256_file",
    "write_outputs",
]
