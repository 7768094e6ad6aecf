"""The end-to-end pipeline of one racket: recordings -> ident -> fit -> predict -> report data.

:func:`analyse` runs every step for one hammer test (and optionally one stroke session) and
returns an :class:`Analysis`: the modal model, the fit, the sweep, the
:class:`~wristshock.results.RacketResult` that the report lays out and the racket's report
sections, rendered. :func:`analyse_many` runs several rackets, in parallel processes when
there are cores for it; :func:`write_outputs` writes ``model.json``, ``fit.json`` and
``sweep.csv``; :func:`build_report` makes the report. ``wristshock report`` and
``wristshock demo`` are thin wrappers around these.

Steps, each a call into the package that owns it:

1. read the recordings (``recordings.read``), with their checksums for the provenance;
2. identify the hammer test (``ident.identify.identify_detailed``);
3. with strokes: fit the damping multipliers for each method of ``Settings.methods``
   (``predict.validation``), compare the default and the fitted predictor with the measured
   strokes as aligned by the primary fit (``Settings.fit_method``), choose strokes to draw;
4. sweep the face with the primary fitted predictor (``predict.grid_sweep``, sweet spots)
   and predict the long axis with each method's (the Figure 5 analogue);
5. assemble the result (its tables: :mod:`wristshock.tables`) and render the racket's report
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

import pandas as pd

from predict import defaults
from predict.validation.options import FitOptions
from recordings.files import sha256_file, write_text_atomic
from wristshock import tables
from wristshock.outputs import write_csv
from wristshock.results import FitSummary, Profile, RacketResult, RecordingInfo

if TYPE_CHECKING:
    from ident import ModalModel
    from predict import Racket
    from predict.validation import FitResult
    from wristshock.report_sections import RacketSections

RACKETS = ("IS-10", "TSL", "EOS120A")
_FIT = FitOptions()  # the multiplier fit's defaults, read from their one home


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

    def to_dict(self) -> dict:
        data = asdict(self)
        data["band_hz"] = None if self.band_hz is None else [float(v) for v in self.band_hz]
        data["methods"] = list(self.methods)
        data["predictor_defaults"] = _predictor_defaults()
        return data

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

    ``fit`` is the primary method's fit (None without strokes); ``inputs``: file name ->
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

    NAMES = ("identifying", "fitting", "comparing", "sweeping", "drawing")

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
            racket: Racket | None = None) -> Analysis:
    """Every step for one racket (``racket_id`` None: the hammer recording's racket).

    ``racket`` (a ``predict.Racket``, from ``--racket-file``) gives the racket's properties
    and id; without it they come from the catalogue, else from the ``racket`` record of the
    hammer test or of the strokes.

    Warnings of the steps (a fit at the edge of its grid, an implausible modal constant...)
    are not lost and not fatal: each distinct one is kept in the result's ``notes``, which
    the report shows under "Notes and warnings", and, with ``progress``, printed on stderr.
    """
    settings = settings or Settings()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        analysis = _analyse(racket_id, Path(hammer), None if strokes is None else Path(strokes),
                            settings, progress, racket)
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
             progress: bool, racket: Racket | None = None) -> Analysis:
    import predict
    from predict.validation import extract_strokes
    from wristshock import figures
    from wristshock.report_sections import racket_sections

    if racket is not None:
        racket_id = racket.racket_id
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
        result = RacketResult(
            racket=racket_id, model=model, predictor=predictor, hammer_path=hammer,
            strokes_path=strokes, recordings=tuple(infos),
            hits=tables.hit_table(getattr(ident_result, "hits", None)),
            strokes=compared.table if compared else None,
            fits={m: FitSummary.from_fit(f) for m, f in (fits or {}).items()},
            metrics=compared.metrics if compared else None,
            waveforms=compared.waveforms if compared else (), profile=profile,
            sweep=sweep, spots=spots)
        steps.start("drawing")
        # the figures render here, in the worker process
        sections = racket_sections(result, figures.ident_figures(ident_result))
        steps.done("figures")
    finally:
        steps.close()
    return Analysis(racket=racket_id, model=model,
                    fit=fits[settings.fit_method] if fits else None, sweep=sweep,
                    result=replace(result, timings_s=dict(steps.timings_s)), inputs=inputs,
                    sections=sections)


# ------------------------------------------------------------------------------ several rackets
def _run_one(job: tuple) -> Analysis:
    racket_id, hammer, strokes, settings, progress, racket = job
    return analyse(racket_id, hammer, strokes, settings=settings, progress=progress,
                   racket=racket)


def analyse_many(jobs: Sequence[tuple], settings: Settings | None = None,
                 progress: bool = False) -> list[Analysis]:
    """``analyse`` for each ``(racket_id, hammer, strokes)`` or ``(racket_id, hammer, strokes,
    racket)`` (``racket`` a ``predict.Racket`` or None), in parallel when cores allow.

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
    work = [(r, h, s, settings, progress and serial, rest[0] if rest else None)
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
    """``model.json``, ``fit.json`` (when strokes were fitted) and ``sweep.csv`` in ``directory``."""
    directory = Path(directory)
    written = {"model": analysis.model.save(directory / "model.json")}
    if analysis.fit is not None:
        written["fit"] = write_text_atomic(directory / "fit.json", analysis.fit.to_json())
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
    "Analysis",
    "PipelineError",
    "Settings",
    "analyse",
    "analyse_many",
    "build_report",
    "file_info",
    "sample_recordings",
    "sha256_file",
    "write_outputs",
]
