"""The report's first screen: what passed and what failed, per racket, before any detail.

:func:`glance_section` reads the two held-out verdicts that the report's later sections lay
out in full and says them in one sentence and one small table, one row a racket:

- held out by stroke (:mod:`wristshock.report_validation`): the racket's default method, the
  one its own K-fold validates best, judged against :data:`report_validation.TARGETS`;
- held out by racket (:mod:`wristshock.report_players`), where a player is available: the
  player fitted without the racket, judged against :data:`report_players.TARGETS`, and
  whether the rackets rank by wrist shock as measured.

A failed figure is named with its value and its target. Nothing here is computed anew: the
section only restates the verdicts, so that it cannot disagree with them.
"""

from __future__ import annotations

from collections.abc import Sequence

import pandas as pd

from predict.methods import Method
from wristshock import report_players, report_validation
from wristshock.report import Block, Heading, Paragraph, Table
from wristshock.results import RacketResult


def _by_stroke(results: Sequence[RacketResult]) -> dict[str, tuple[str, list[str]]]:
    """racket -> (its default method, the failed figures of that method held out by stroke)."""
    validated = {r.racket: r.validation.data for r in results if r.validation is not None}
    if not validated:
        return {}
    table = report_validation.verdict_table(validated)
    out = {}
    for racket, rows in table.groupby("racket", sort=False):
        default = rows[rows["default"]]
        if len(default):
            out[racket] = (str(default["method"].iloc[0]), report_validation.failures(default))
    return out


def _count(verdicts: dict, noun: str) -> str:
    passed = [r for r, fails in verdicts.items() if not fails]
    return f"meets every target on {len(passed)} of {len(verdicts)} {noun}"


def _nothing_held_out(results: Sequence[RacketResult]) -> list[Block]:
    """The first screen of a report without a held-out verdict: it says so, per racket."""
    rows = [{"racket": r.racket, "modes identified": r.model.n_modes,
             "strokes": "none" if r.strokes is None else str(len(r.strokes)),
             "held out": "not run"} for r in results]
    return [
        Heading("At a glance"),
        Paragraph("Nothing in this report is held out: without a held-out validation, every "
                  "figure comparing prediction and measurement is scored on the strokes that "
                  "fitted it, and validates nothing.", "warning"),
        Table(pd.DataFrame(rows), caption="Per racket, what this report holds."),
    ]


def glance_section(results: Sequence[RacketResult], run=None) -> list[Block]:
    """The verdict at a glance (module notes); without one, a warning that nothing is held
    out.

    Parameters
    ----------
    results : sequence of RacketResult
        The rackets of the report, in its order.
    run : wristshock.players.PlayersRun, optional
        The run's players; its leave-one-racket-out gives the ranking when it has one.

    Returns
    -------
    list of Block
        The heading, one paragraph (a verdict when every target is met and the rackets rank
        as measured, else a warning) and the table, one row a racket.
    """
    stroke = _by_stroke(results)
    views = [r.player_view for r in results if r.player_view is not None]
    player = {v.racket: report_players.failures(v.figures.get("player") or {}) for v in views
              if v.strokes is not None and Method.PLAYER in v.figures}
    if not stroke and not player:
        return _nothing_held_out(results)
    sentences = []
    if stroke:
        methods = sorted({m for m, _ in stroke.values()})
        sentences.append(
            f"Held out by stroke, each racket's validated method ({', '.join(methods)}) "
            + _count({k: f for k, (_, f) in stroke.items()}, "rackets") + ".")
    order = report_players.ranking(views, run) if player else {}
    if player:
        left_out = all(v.left_out for v in views)
        how = "Held out by racket (the player fitted on the other rackets' strokes)" \
            if left_out else "Given one player and no fitting"
        ranked = ""
        if len(order.get("measured") or ()) >= 2:
            same = order["measured"] == order["predicted"]
            ranked = ("; it ranks the rackets by wrist shock as measured" if same else
                      "; it does NOT rank the rackets by wrist shock as measured")
        sentences.append(f"{how}, the player {_count(player, 'rackets')}{ranked}.")
    rows = []
    for r in results:
        row = {"racket": r.racket}
        if stroke:
            method, fails = stroke.get(r.racket, ("", None))
            row["validated method, held out by stroke"] = method or "not validated"
            row["by stroke"] = "" if fails is None else "pass" if not fails else "FAIL"
            row["what fails (by stroke)"] = "; ".join(fails or ())
        if player:
            fails = player.get(r.racket)
            row["player, held out by racket"] = ("no strokes" if fails is None else
                                                 "pass" if not fails else "FAIL")
            row["what fails (player)"] = "; ".join(fails or ())
        rows.append(row)
    everything = all(not f for _, f in stroke.values()) and all(not f for f in player.values())
    if order and order.get("measured") != order.get("predicted"):
        everything = False
    return [
        Heading("At a glance"),
        Paragraph(" ".join(sentences), "verdict" if everything else "warning"),
        Table(pd.DataFrame(rows), caption=(
            "Per racket, the two held-out verdicts of this report, each failed figure with its "
            "value and target; the sections below give every figure, the targets and the "
            "figures behind them.")),
    ]


__all__ = ["glance_section"]
