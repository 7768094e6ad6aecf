"""The leave-one-racket-out's jobs in a run (``wristshock.players.Plan``): each job starts as
soon as the analyses it needs are done, and a failed job leaves the run without players and
says why. No job is run here: the plan is given made-up analyses and results."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

from wristshock import players


@dataclass(frozen=True)
class _Result:
    racket_spec: object
    strokes_path: Path | None
    validation: object = None
    notes: tuple = ()


@dataclass(frozen=True)
class _Analysis:
    racket: str
    model: str
    result: _Result


def _analysis(racket: str, strokes: bool = True) -> _Analysis:
    return _Analysis(racket, f"model of {racket}", _Result(
        SimpleNamespace(racket_id=racket), Path(f"{racket}_strokes.mcap") if strokes else None))


def _plan(with_strokes=(True, True, True)):
    return players.Plan(["IS-10", "TSL", "EOS120A"], list(with_strokes), options=None,
                        view=players.ViewSettings())


def _keys(jobs) -> set:
    return {key for key, _, _ in jobs}


def test_a_player_fit_starts_once_the_other_rackets_are_analysed():
    plan = _plan()
    analyses = {0: _analysis("IS-10")}
    assert plan.ready(analyses) == []
    analyses[1] = _analysis("TSL")
    jobs = plan.ready(analyses)
    # IS-10 and TSL identified: the player without EOS120A can be fitted, nothing else
    assert _keys(jobs) == {("fit", 2)}, _keys(jobs)
    key, function, job = jobs[0]
    assert function is players.fit_job and job.racket_id == "EOS120A"
    assert [f.racket_id for f in job.train] == ["IS-10", "TSL"]
    assert plan.ready(analyses) == [], "a job is handed out once"
    analyses[2] = _analysis("EOS120A")
    assert _keys(plan.ready(analyses)) == {("all", -1), ("fit", 0), ("fit", 1)}
    # a racket is scored once its player is fitted
    plan.record(("fit", 2), "fit without EOS120A", 1.0)
    jobs = plan.ready(analyses)
    assert _keys(jobs) == {("score", 2)}
    assert jobs[0][2].fit == "fit without EOS120A" and jobs[0][2].index == 2
    assert not plan.finished and plan.running == 4


def test_a_racket_without_strokes_is_predicted_by_the_player_of_every_racket():
    plan = _plan((True, True, False))
    analyses = {i: _analysis(r, strokes=i < 2) for i, r in enumerate(["IS-10", "TSL",
                                                                       "EOS120A"])}
    assert _keys(plan.ready(analyses)) == {("all", -1), ("fit", 0), ("fit", 1)}
    plan.record(("all", -1), "the player of every racket", 2.0)
    jobs = plan.ready(analyses)
    assert _keys(jobs) == {("view", 2)}
    assert jobs[0][2].player == "the player of every racket"


def test_a_failed_job_leaves_the_run_without_players_and_says_why():
    plan = _plan((True, True, False))
    analyses = {i: _analysis(r, strokes=i < 2) for i, r in enumerate(["IS-10", "TSL",
                                                                       "EOS120A"])}
    plan.ready(analyses)
    plan.fail(("fit", 0), ValueError("TSL_strokes.mcap: 2 usable strokes; a player needs "
                                     "at least 3 a session"))
    assert plan.ready(analyses) == [], "nothing more is started"
    views, run, failed = plan.finish([analyses[i] for i in range(3)])
    assert views == {} and run is None
    assert failed == ("the leave-one-racket-out validation was not run: TSL_strokes.mcap: 2 "
                      "usable strokes; a player needs at least 3 a session"), failed


def test_the_jobs_warnings_are_kept_for_their_rackets_notes():
    plan = _plan()
    caught = [(RuntimeWarning, "vibration energy capped"), (UserWarning, "outside the range")]
    assert plan.keep(("score", 1), caught) == ["TSL: RuntimeWarning: vibration energy capped",
                                               "TSL: UserWarning: outside the range"]
    assert plan.keep(("score", 1), caught[:1]) == [], "each note once"
    plan.keep(("all", -1), [(UserWarning, "a weak stroke")])
    assert plan.notes_of(1) == ("TSL: RuntimeWarning: vibration energy capped",
                                "TSL: UserWarning: outside the range",
                                "every racket: UserWarning: a weak stroke")
    assert plan.notes_of(0) == ("every racket: UserWarning: a weak stroke",)
