"""The player's steps of a run: rackets held out one by one in parallel processes, the player
fitted on every racket, and a racket predicted by a player as the report shows it.

``predict.validation.racket_out`` holds the numerics (:func:`~predict.validation.racket_out.
held_out_racket`, one racket scored by the player fitted on the others, and ``combine``);
this module runs its parts in worker processes, as ``pipeline.analyse_many`` runs rackets,
and adds what the report draws (:func:`player_view`: the face swept by the player, the sweet
spots, the long axis, each stroke's measured and predicted peak-to-peak).

A job names its sessions by file (:class:`SessionFiles`: the racket, the strokes recording,
the modal model), so that a worker reads its strokes itself; nothing large is sent to it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from predict.jobs import JobCall, run_jobs
from predict.methods import Method
from wristshock.results import LEAVE_RACKET_OUT

#: the long axis of a player's view, a point every this many millimetres
AXIS_STEP_MM = 5.0


@dataclass(frozen=True, eq=False)
class SessionFiles:
    """One racket's strokes and model: ``racket`` a ``predict.Racket``, ``model`` an
    ``ident.ModalModel``, ``strokes_path`` the strokes recording."""

    racket: object
    strokes_path: Path
    model: object

    @property
    def racket_id(self) -> str:
        return self.racket.racket_id

    def load(self):
        """``(StrokeSet, Predictor)``: the strokes cut at the grip's onsets and the
        predictor of the racket's model."""
        import predict
        import recordings
        from predict.validation import extract_strokes

        strokes = extract_strokes(recordings.read(self.strokes_path))
        return strokes, predict.Predictor(self.racket, self.model)


@dataclass(frozen=True)
class ViewSettings:
    """What a player's view sweeps: the speed, the grid, the step along the long axis."""

    speed_m_s: float = 30.0
    nx: int = 61
    ny: int = 31
    axis_step_mm: float = AXIS_STEP_MM


# ---------------------------------------------------------------------- worker processes
@dataclass(frozen=True, eq=False)
class HeldOutJob:
    """Racket ``index`` of ``files`` scored by the player fitted on the others; with
    ``view``, the player's view of it too."""

    files: tuple
    index: int
    options: object            # predict.validation.ValidationOptions
    view: ViewSettings | None = None


@dataclass(frozen=True, eq=False)
class HeldOutResult:
    """A held-out racket (``racket_out.HeldOut``) and, when asked, the player's view of it."""

    held_out: object
    view: object = None        # wristshock.results.PlayerView


def held_out_job(job: HeldOutJob) -> HeldOutResult:
    """One racket held out (``racket_out.held_out_racket``), in a worker process.

    Parameters
    ----------
    job : HeldOutJob
        The sessions, the racket held out, the validation's options and the view's settings.

    Returns
    -------
    HeldOutResult
        The held-out racket, with the player's view of it when ``job.view`` is given.
    """
    from predict.validation.player import session_of
    from predict.validation.racket_out import held_out_racket

    sessions = [f.load() for f in job.files]
    target = job.files[job.index].racket_id
    coupled = [None if f.racket_id == target else session_of(s, p.held_modes())
               for f, (s, p) in zip(job.files, sessions)]
    held = held_out_racket(sessions, job.index, job.options, coupled=coupled)
    view = None
    if job.view is not None:
        strokes, predictor = sessions[job.index]
        view = player_view(predictor.with_player(held.player), job.view, strokes=strokes,
                           scores=held.scores[held.scores["method"] == Method.PLAYER],
                           figures=held.entry["methods"], hand_held=held.entry["hand_held"],
                           warnings=tuple(held.entry.get("warnings") or ()),
                           trained_on=tuple(held.entry["trained_on"]), held_out=True,
                           source=LEAVE_RACKET_OUT)
    return HeldOutResult(held, view)


@dataclass(frozen=True, eq=False)
class FitJob:
    """The player fitted on the sessions ``train``, all of other rackets than ``racket_id``
    (the one it will score)."""

    train: tuple
    racket_id: str


@dataclass(frozen=True)
class _IdOnly:
    """A stand-in for a session's predictor where only its racket's id is read."""

    racket: object


@dataclass(frozen=True)
class _Id:
    racket_id: str


def fit_job(job: FitJob):
    """``racket_out.fit_without`` in a worker: the ``PlayerFit`` without its sessions (the
    player and the timing are what a scoring needs; the strokes stay in the worker).

    Parameters
    ----------
    job : FitJob
        The training sessions and the racket left out.

    Returns
    -------
    predict.validation.player.PlayerFit
        The fit, named ``fitted without <racket>``, with no sessions.
    """
    from dataclasses import replace

    from predict.validation.racket_out import fit_without

    sessions = [f.load() for f in job.train] + [(None, _IdOnly(_Id(job.racket_id)))]
    return replace(fit_without(sessions, len(sessions) - 1), sessions=())


@dataclass(frozen=True, eq=False)
class ScoreJob:
    """Racket ``index`` of ``files`` scored by ``fit`` (a ``PlayerFit`` of the other
    rackets), and its view with ``view``."""

    files: tuple
    index: int
    fit: object
    options: object
    view: ViewSettings | None = None


def score_job(job: ScoreJob) -> HeldOutResult:
    """``racket_out.held_out_racket`` with its player given, in a worker, and the view.

    Only the scored racket's strokes are read; the other sessions stand for their racket's
    id.

    Parameters
    ----------
    job : ScoreJob
        The sessions, the racket scored, the player's fit, the options and the view's
        settings.

    Returns
    -------
    HeldOutResult
        The held-out racket, with the player's view of it when ``job.view`` is given.
    """
    from predict.validation.racket_out import held_out_racket

    sessions = [(None, _IdOnly(f.racket)) for f in job.files]
    sessions[job.index] = job.files[job.index].load()
    held = held_out_racket(sessions, job.index, job.options, fit=job.fit)
    view = None
    if job.view is not None:
        strokes, predictor = sessions[job.index]
        view = player_view(predictor.with_player(held.player), job.view, strokes=strokes,
                           scores=held.scores[held.scores["method"] == Method.PLAYER],
                           figures=held.entry["methods"], hand_held=held.entry["hand_held"],
                           warnings=tuple(held.entry.get("warnings") or ()),
                           trained_on=tuple(held.entry["trained_on"]), held_out=True,
                           source=LEAVE_RACKET_OUT)
    return HeldOutResult(held, view)


@dataclass(frozen=True, eq=False)
class ViewJob:
    """A racket without strokes (``racket``, ``model``) predicted by ``player``."""

    racket: object
    model: object
    player: object
    view: ViewSettings


def view_job(job: ViewJob):
    """A racket without strokes predicted by the player, in a worker: its :func:`player_view`.

    Parameters
    ----------
    job : ViewJob
        The racket, its model, the player and the view's settings.

    Returns
    -------
    wristshock.results.PlayerView
        Without strokes; trained on the rackets of the player's sessions, held out.
    """
    import predict

    predictor = predict.Predictor(job.racket, job.model, player=job.player)
    trained = tuple(s.get("racket") for s in (job.player.fitted_on or {}).get("sessions", []))
    return player_view(predictor, job.view, trained_on=trained, held_out=True,
                       source=LEAVE_RACKET_OUT)


@dataclass(frozen=True, eq=False)
class AllJob:
    """The player fitted on every session of ``files``, named ``name``."""

    files: tuple
    name: str = "fitted on every racket"


def fit_all_job(job: AllJob):
    """The player fitted on every session (``predict.validation.player.fit_player``).

    Parameters
    ----------
    job : AllJob
        The sessions and the player's name.

    Returns
    -------
    predict.player.Player
    """
    from predict.validation.player import fit_player, session_of

    coupled = []
    for f in job.files:
        strokes, predictor = f.load()
        coupled.append(session_of(strokes, predictor.held_modes()))
    return fit_player(coupled, name=job.name).player


def leave_racket_out(files: Sequence[SessionFiles], options=None, *, per_session=None,
                     workers: int | None = None, progress: Callable | None = None):
    """``racket_out.leave_racket_out`` with its rackets in parallel processes: the
    ``RacketOutResult`` (VALIDATION.json version 2).

    Parameters
    ----------
    files : sequence of SessionFiles
        One session a racket, two rackets or more.
    options : predict.validation.ValidationOptions, optional
        The folds and the seed; None: the defaults.
    per_session : dict, optional
        Racket id -> its own K-fold ``ValidationResult``, whose ``handarm`` figures are
        shown beside (``racket_out.combine``).
    workers : int, optional
        Processes; None: one a racket, at most one a core; 1: in this process
        (``predict.jobs.run_jobs``).
    progress : callable, optional
        Called with a line as each racket is done; None: silent.

    Returns
    -------
    predict.validation.racket_out.RacketOutResult
    """
    from predict.validation.options import ValidationOptions
    from predict.validation.racket_out import combine

    options = options or ValidationOptions()
    files = tuple(files)
    jobs = [HeldOutJob(files, i, options) for i in range(len(files))]

    def done(i, _):
        if progress:
            progress(f"{files[i].racket_id} held out: scored by the player fitted on the others")

    held = run_jobs(held_out_job, jobs, workers=workers, done=done)
    return combine([h.held_out for h in held], options, per_session=per_session)


# ---------------------------------------------------------------------- a run's players
@dataclass(frozen=True, eq=False)
class PlayersRun:
    """The players of a run: the leave-one-racket-out (``result``, a ``RacketOutResult``;
    None when a player was given), the player fitted on every racket's strokes or the given
    one (``player``), each racket's view (racket -> ``PlayerView``), the jobs' times
    (``timings_s``) and, for a given player, its file (``given``)."""

    result: object
    player: object
    views: dict
    timings_s: dict = field(default_factory=dict)
    given: str | None = None

    def to_dict(self) -> dict:
        """VALIDATION.json version 2 of the leave-one-racket-out (None without one)."""
        return None if self.result is None else self.result.to_dict()


class Plan:
    """The leave-one-racket-out of a run of several rackets, in jobs that start as soon as
    what they need is there: the player fitted without racket k once every other racket is
    analysed (its modal model identified), racket k scored by it once k is too, the player
    fitted on every racket once all are, and a racket without strokes predicted by that one.

    ``ids``: each pipeline job's racket id; ``with_strokes``: which have strokes. The
    analyses are the pipeline's (``Analysis``: ``model``, ``result.racket_spec``,
    ``result.strokes_path``, ``result.validation``), by job index.
    """

    def __init__(self, ids, with_strokes, options, view: ViewSettings):
        self.ids = list(ids)
        self.indices = [i for i, has in enumerate(with_strokes) if has]
        self.strokeless = [i for i, has in enumerate(with_strokes) if not has]
        self.options = options
        self.view = view
        self.pending = ({("all", -1)} | {("fit", k) for k in self.indices}
                        | {("score", k) for k in self.indices}
                        | {("view", k) for k in self.strokeless})
        self.running = 0
        self.fits: dict = {}
        self.scored: dict = {}
        self.views: dict = {}
        self.player = None
        self.error: str | None = None
        self.timings_s: dict = {}
        self.notes: dict = {}      # job index (-1: every racket) -> the jobs' warnings

    @property
    def n_jobs(self) -> int:
        return len(self.pending) + self.running + len(self.timings_s)

    @staticmethod
    def _files(analysis) -> SessionFiles:
        r = analysis.result
        return SessionFiles(r.racket_spec, Path(r.strokes_path), analysis.model)

    def ready(self, analyses: dict) -> list:
        """``(key, function, job)`` of every job that can start now (and is not started).

        The jobs returned count as running from now on; none once a job has failed.

        Parameters
        ----------
        analyses : dict
            Job index -> the pipeline's ``Analysis`` of every racket analysed so far.

        Returns
        -------
        list of tuple
            ``key`` (``(kind, job index)``, kind ``"all"``, ``"fit"``, ``"score"`` or
            ``"view"``), the worker function of this module and its job.
        """
        if self.error is not None:
            return []
        out = []
        done = set(analyses)

        def take(key, function, job):
            self.pending.discard(key)
            self.running += 1
            out.append((key, function, job))

        if ("all", -1) in self.pending and done >= set(self.indices):
            take(("all", -1), fit_all_job,
                 AllJob(tuple(self._files(analyses[i]) for i in self.indices)))
        for k in self.indices:
            others = [i for i in self.indices if i != k]
            if ("fit", k) in self.pending and done >= set(others):
                take(("fit", k), fit_job,
                     FitJob(tuple(self._files(analyses[i]) for i in others), self.ids[k]))
            if ("score", k) in self.pending and k in self.fits and done >= set(self.indices):
                take(("score", k), score_job,
                     ScoreJob(tuple(self._files(analyses[i]) for i in self.indices),
                              self.indices.index(k), self.fits[k], self.options, self.view))
        for k in self.strokeless:
            if ("view", k) in self.pending and self.player is not None and k in done:
                a = analyses[k]
                take(("view", k), view_job, ViewJob(a.result.racket_spec, a.model,
                                                     self.player, self.view))
        return out

    def keep(self, key, caught) -> list:
        """The warnings a job raised (``(category, message)`` pairs), kept for the notes of
        its racket (of every racket for the player fitted on all); the new ones returned as
        notes.

        Parameters
        ----------
        key : tuple
            The job's key, as :meth:`ready` gave it.
        caught : iterable of tuple
            ``(category, message)`` pairs (``predict.jobs.JobCall``).

        Returns
        -------
        list of str
            The notes not kept before, ``"<racket>: <category>: <message>"``.
        """
        kind, k = key
        index = -1 if kind == "all" else k
        racket = "every racket" if index < 0 else self.ids[index]
        kept = self.notes.setdefault(index, [])
        new = []
        for category, message in caught:
            note = f"{racket}: {category.__name__}: {message}"
            if note not in kept:
                kept.append(note)
                new.append(note)
        return new

    def notes_of(self, index: int) -> tuple:
        """The notes of job ``index``'s racket: its jobs' warnings and those of the player
        fitted on every racket.

        Parameters
        ----------
        index : int
            The pipeline job's index.

        Returns
        -------
        tuple of str
            Each note once, in the order kept.
        """
        return tuple(dict.fromkeys([*self.notes.get(index, ()), *self.notes.get(-1, ())]))

    def record(self, key, result, seconds: float) -> None:
        """Keep a finished job's result and its time.

        Parameters
        ----------
        key : tuple
            The job's key, as :meth:`ready` gave it.
        result : object
            What the job's function returned.
        seconds : float
            Its wall-clock time, s.
        """
        self.running -= 1
        kind, k = key
        name = "player fitted on every racket" if kind == "all" else \
            f"player {kind} {self.ids[k]}"
        self.timings_s[name] = seconds
        if kind == "all":
            self.player = result
        elif kind == "fit":
            self.fits[k] = result
        elif kind == "score":
            self.scored[k] = result
        else:
            self.views[k] = result

    def fail(self, key, exc: Exception) -> None:
        """Note that a job failed: no further job starts, and :meth:`finish` says why.

        Parameters
        ----------
        key : tuple
            The job's key, as :meth:`ready` gave it.
        exc : Exception
            What it raised; its message is the note.
        """
        self.running -= 1
        self.error = f"{exc}"

    @property
    def finished(self) -> bool:
        return self.running == 0 and (not self.pending or self.error is not None)

    def run_here(self, analyses: dict) -> None:
        """Every job in this process (no workers).

        A ``ValueError`` of a job is kept (:meth:`fail`); its warnings are kept as notes.

        Parameters
        ----------
        analyses : dict
            Job index -> the pipeline's ``Analysis`` of every racket.
        """
        while True:
            jobs = self.ready(analyses)
            if not jobs:
                return
            for key, function, job in jobs:
                try:
                    result, caught, seconds = JobCall(function)(job)
                except ValueError as exc:
                    self.fail(key, exc)
                    continue
                self.keep(key, caught)
                self.record(key, result, seconds)

    def finish(self, analyses: list) -> tuple[dict, PlayersRun | None, str | None]:
        """The views of the rackets (job index -> ``PlayerView``: the face swept by the
        player fitted on the other rackets), the run's players, and when a job failed, no
        views, no run and the note that says why.

        Parameters
        ----------
        analyses : list
            The pipeline's ``Analysis`` of each job, by job index (their per-session
            validations are shown beside).

        Returns
        -------
        views : dict
            Job index -> ``PlayerView``; empty when a job failed or did not run.
        run : PlayersRun or None
        note : str or None
            :data:`NOT_RUN` and why; None when every job ran.
        """
        from dataclasses import replace

        from predict.validation.racket_out import combine

        if self.error is not None or self.pending or self.running:
            return {}, None, f"{NOT_RUN}: {self.error or 'jobs left unfinished'}"
        held = [self.scored[k].held_out for k in self.indices]
        per_session = {self.scored[k].held_out.racket: analyses[k].result.validation
                       for k in self.indices if analyses[k].result.validation is not None}
        result = combine(held, self.options, per_session=per_session)
        views = {k: self.scored[k].view for k in self.indices}
        views.update(self.views)
        # each view with its racket's methods as combined (the per-session handarm beside)
        views = {k: replace(v, figures=result.rackets.get(v.racket, {}).get("methods",
                                                                          v.figures))
                 for k, v in views.items() if v is not None}
        run = PlayersRun(result=result, player=self.player,
                         views={v.racket: v for v in views.values()},
                         timings_s=dict(self.timings_s))
        return views, run, None


#: the note of a run whose leave-one-racket-out could not run
NOT_RUN = "the leave-one-racket-out validation was not run"


def mean_pp(view, signal: str = "wrist") -> tuple[float, float]:
    """The mean measured and predicted peak-to-peak of a view's strokes (NaN without).

    Parameters
    ----------
    view : wristshock.results.PlayerView
        A player's view of a racket.
    signal : str, optional
        ``"grip"``, ``"wrist"`` (the default) or ``"elbow"``.

    Returns
    -------
    measured, predicted : float
        The means over the strokes' rows of ``signal``, m/s^2.
    """
    s = view.strokes
    if s is None or not len(s):
        return float("nan"), float("nan")
    rows = s[s["signal"] == signal]
    return float(rows["pp_measured_m_s2"].mean()), float(rows["pp_predicted_m_s2"].mean())


# ---------------------------------------------------------------------- a player's view
def player_view(predictor, settings: ViewSettings, *, strokes=None, scores=None,
                figures=None, hand_held=None, warnings=(), trained_on=(),
                held_out: bool = False, sweep=None, spots=None, source: str = ""):
    """The racket of ``predictor`` (the ``player`` method) as the report shows it: the face
    swept at ``settings.speed_m_s`` (``sweep``, when the caller has it) with its sweet spots,
    the long axis, and with ``strokes`` and their ``scores`` (the player's rows of a scoring:
    ``stroke``, ``signal``, ``pp_measured_m_s2``, ``pp_predicted_m_s2``, ``nrmse``) each
    stroke's measured and predicted peak-to-peak at its own speed and place.

    Parameters
    ----------
    predictor : predict.Predictor
        The racket coupled to the player.
    settings : ViewSettings
        The speed (m/s), the grid and the step along the axis (mm).
    strokes : predict.validation.StrokeSet, optional
        The racket's strokes (their table gives ``x_mm``, ``y_mm`` and ``speed_m_s``).
    scores : pandas.DataFrame, optional
        The player's held-out scores of them; the view has per-stroke rows only with both.
    figures : mapping, optional
        Method -> signal -> the scored figures (VALIDATION.json's ``methods``).
    hand_held : mapping, optional
        The held modes; None: ``racket_out.held_modes_table`` of ``predictor``.
    warnings : sequence of str, optional
        What the scoring warned of.
    trained_on : sequence of str, optional
        The rackets the player was fitted on.
    held_out : bool, optional
        Whether this racket's strokes were not among them.
    sweep : pandas.DataFrame, optional
        The face already swept at that speed; None: swept here.
    spots : predict.SweetSpots, optional
        Its sweet spots; None: found here.
    source : str, optional
        :data:`~wristshock.results.LEAVE_RACKET_OUT` or the PLAYER.json.

    Returns
    -------
    wristshock.results.PlayerView
    """
    from predict.sweep import centreline_sweep_of, grid_sweep_of, sweet_spots_of
    from predict.validation.racket_out import held_modes_table
    from wristshock.results import PlayerView

    if sweep is None:
        sweep = grid_sweep_of(predictor, settings.speed_m_s, nx=settings.nx, ny=settings.ny)
    axis = centreline_sweep_of(predictor, settings.speed_m_s, step_mm=settings.axis_step_mm)
    per_stroke = None
    if strokes is not None and scores is not None and len(scores):
        table = strokes.table[["x_mm", "y_mm", "speed_m_s"]]
        per_stroke = scores[["stroke", "signal", "nrmse", "pp_measured_m_s2",
                             "pp_predicted_m_s2"]].join(table, on="stroke")
    player = predictor.player
    return PlayerView(
        racket=predictor.racket.racket_id, player=player.name, trained_on=tuple(trained_on),
        held_out=bool(held_out), speed_m_s=float(settings.speed_m_s), sweep=sweep,
        spots=spots if spots is not None else sweet_spots_of(predictor, sweep), axis=axis,
        strokes=per_stroke,
        figures=dict(figures or {}),
        hand_held=dict(hand_held if hand_held is not None else held_modes_table(predictor)),
        warnings=tuple(warnings), predictor=predictor, source=source)


__all__ = ["AXIS_STEP_MM", "AllJob", "FitJob", "HeldOutJob", "HeldOutResult", "Plan",
           "PlayersRun", "ScoreJob", "SessionFiles", "ViewJob", "ViewSettings", "fit_all_job",
           "fit_job", "held_out_job", "leave_racket_out", "mean_pp", "player_view", "run_jobs",
           "score_job", "view_job"]
