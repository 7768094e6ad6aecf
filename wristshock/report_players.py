"""The report's section on one player and every racket, the way the paper compares rackets.

Where a player is available (the demo and ``wristshock report`` with two rackets or more with
strokes: the leave-one-racket-out, each racket predicted by the player fitted on the others'
strokes; or a PLAYER.json given with ``--player``), each racket's :class:`~wristshock.results.
PlayerView` holds what the player predicts for it. :func:`players_section` lays out:

- the held-out table: per racket and method (``player``, the paper's ``kawazoe`` and the
  ``convolution`` at the default multipliers, and the per-session ``handarm`` of the racket's
  own K-fold, held out by stroke) the NRMSE of the grip, the wrist and the elbow and the
  median wrist peak-to-peak ratio, each judged against :data:`TARGETS`;
- the ranking of the rackets by mean wrist peak-to-peak, measured against predicted;
- the held racket's predicted modes (the coupling's) beside Kawazoe's multipliers 2.5 and 3.0;
- the analogue of Kawazoe's Figs. 4 and 5 across rackets: the wrist peak-to-peak along
  the long axis at the sweep's speed (30 m/s) for each racket by its player, beside its
  measured strokes at their own speeds, each with the player's prediction at its speed and
  place (a measured stroke is not scaled to 30 m/s: the contact law is nonlinear in speed,
  so its peak-to-peak does not scale with it);
- the sweet spots of the player method and the player fitted on every racket.

The per-racket face maps and sweeps of the report come from the same views (the pipeline
puts them in each racket's result), and say so.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import pandas as pd

from predict import defaults
from predict.methods import Method
from wristshock.report import Block, Figure, Heading, Paragraph, Table
from wristshock.report import format_number as _fmt
from wristshock.results import PlayerView, RacketResult

#: the player's targets, held out by racket: NRMSE at most ``nrmse``, the median wrist
#: peak-to-peak ratio within ``pp_ratio``
TARGETS = {"grip": {"nrmse": 0.30}, "wrist": {"nrmse": 0.30, "pp_ratio": (0.85, 1.2)},
           "elbow": {"nrmse": 0.35}}
#: Kawazoe's multipliers: the hand-held damping zeta' = 2.5 zeta, the wrist's zeta'' = 3.0 zeta'
#: (the predictor's defaults, ``predict.defaults``)
PAPER_HAND_MULTIPLIER = defaults.HAND_MULTIPLIER
PAPER_WRIST_MULTIPLIER = defaults.WRIST_MULTIPLIER
#: the methods of the held-out table, in its order, with what each is
METHODS = {
    "player": "the player fitted on the other rackets' strokes, coupled to this racket",
    "kawazoe": "the paper's equation 2 at the default multipliers",
    "convolution": "the exact modal response at the default multipliers",
    "handarm_per_session": "the racket's own hand-arm models, its K-fold (held out by stroke)",
}


def _mark(value, verdict) -> str:
    if value is None or not math.isfinite(float(value)):
        return ""
    text = _fmt(float(value), 3)
    return text if verdict is None else f"{text} {'pass' if verdict else 'FAIL'}"


def failures(figures) -> list[str]:
    """``"grip NRMSE 0.316 (target <= 0.3)"`` for each of the player's figures (a racket's
    ``PlayerView.figures["player"]``) that misses its :data:`TARGETS`.

    Parameters
    ----------
    figures : mapping
        Signal -> ``nrmse``, ``pp_ratio`` ...; a figure that is missing or not finite is not
        judged.

    Returns
    -------
    list of str
        One entry a missed target; empty when every judged figure meets its target.
    """
    out = []
    for signal, target in TARGETS.items():
        value = (figures.get(signal) or {}).get("nrmse")
        if value is not None and math.isfinite(value) and value > target["nrmse"]:
            out.append(f"{signal} NRMSE {_fmt(value, 3)} (target <= {_fmt(target['nrmse'])})")
    ratio = (figures.get("wrist") or {}).get("pp_ratio")
    lo, hi = TARGETS["wrist"]["pp_ratio"]
    if ratio is not None and math.isfinite(ratio) and not lo <= ratio <= hi:
        out.append(f"wrist peak-to-peak ratio {_fmt(ratio, 3)} (target {_fmt(lo)} to {_fmt(hi)})")
    return out


def held_out_table(views: Sequence[PlayerView]) -> pd.DataFrame:
    """One row a racket and method: each signal's NRMSE and the wrist's peak-to-peak ratio,
    the judged ones marked; ``verdict`` for the player's rows (every target met).

    Parameters
    ----------
    views : sequence of PlayerView
        The rackets' views, in the report's order.

    Returns
    -------
    pandas.DataFrame
        Columns ``racket``, ``method``, ``grip NRMSE``, ``wrist NRMSE``, ``elbow NRMSE``,
        ``wrist p-p ratio`` (text: the value, with ``pass`` or ``FAIL`` on the player's rows)
        and ``verdict`` (``pass``, ``FAIL``, or empty on the other methods' rows); the
        methods in the order of :data:`METHODS`, then any other.
    """
    rows = []
    for v in views:
        for method in [m for m in METHODS if m in v.figures] + [
                m for m in v.figures if m not in METHODS]:
            figures = v.figures[method]
            judge = method == Method.PLAYER
            row = {"racket": v.racket, "method": method}
            passed = []
            for signal, target in TARGETS.items():
                value = (figures.get(signal) or {}).get("nrmse")
                ok = None if value is None or not judge else bool(value <= target["nrmse"])
                row[f"{signal} NRMSE"] = _mark(value, ok)
                passed.append(ok)
            ratio = (figures.get("wrist") or {}).get("pp_ratio")
            lo, hi = TARGETS["wrist"]["pp_ratio"]
            ok = None if ratio is None or not judge else bool(lo <= ratio <= hi)
            row["wrist p-p ratio"] = _mark(ratio, ok)
            passed.append(ok)
            row["verdict"] = ("" if not judge else
                              "pass" if all(p is not False for p in passed) else "FAIL")
            rows.append(row)
    return pd.DataFrame(rows)


def targets_text() -> str:
    lo, hi = TARGETS["wrist"]["pp_ratio"]
    return ("Targets (each racket held out, judged for the player): grip NRMSE <= "
            f"{_fmt(TARGETS['grip']['nrmse'])}, wrist <= {_fmt(TARGETS['wrist']['nrmse'])}, "
            f"elbow <= {_fmt(TARGETS['elbow']['nrmse'])}, the median wrist peak-to-peak ratio "
            f"(predicted / measured) {_fmt(lo)} to {_fmt(hi)}, and the rackets ranked by mean "
            "wrist peak-to-peak as measured. The other methods are shown for comparison: the "
            "paper's and the convolution know the racket only by its hammer test and the "
            "default multipliers, the per-session handarm was fitted on the racket's own "
            "strokes.")


def ranking(views: Sequence[PlayerView], run=None) -> dict:
    """``measured`` and ``predicted``: the rackets by mean wrist peak-to-peak over their
    strokes (the leave-one-racket-out's own ranking when ``run`` has one).

    Parameters
    ----------
    views : sequence of PlayerView
        The rackets' views, in the report's order.
    run : wristshock.players.PlayersRun, optional
        The run's players; its leave-one-racket-out gives the ranking when it has one.

    Returns
    -------
    dict
        ``measured`` and ``predicted``: the rackets' ids, the gentlest first;
        ``mean_wrist_pp_m_s2``: ``measured`` and ``predicted``, racket -> mean wrist
        peak-to-peak in m/s^2. Views without strokes are left out.
    """
    result = getattr(run, "result", None)
    if result is not None:
        return dict(result.ranking)
    from wristshock.players import mean_pp

    means = {v.racket: mean_pp(v) for v in views if v.strokes is not None}
    measured = {r: m for r, (m, _) in means.items()}
    predicted = {r: p for r, (_, p) in means.items()}
    return {"measured": sorted(measured, key=measured.get),
            "predicted": sorted(predicted, key=predicted.get),
            "mean_wrist_pp_m_s2": {"measured": measured, "predicted": predicted}}


def ranking_paragraph(order: dict) -> Paragraph | None:
    """The ranking in words, and whether the player ranks the rackets as measured.

    Parameters
    ----------
    order : dict
        A :func:`ranking`.

    Returns
    -------
    Paragraph or None
        A verdict when the orders agree, else a warning; None with fewer than two rackets
        measured.
    """
    if len(order.get("measured") or ()) < 2:
        return None
    means = order.get("mean_wrist_pp_m_s2") or {}

    def text(kind):
        return " < ".join(f"{r} ({_fmt(means.get(kind, {}).get(r, math.nan), 3)} m/s^2)"
                          for r in order[kind])

    same = order["measured"] == order["predicted"]
    return Paragraph(
        f"Ranked by mean wrist peak-to-peak over each racket's strokes (the gentlest first): "
        f"measured {text('measured')}; predicted by the player {text('predicted')}: "
        + ("the same order (target met)." if same else "not the same order (target FAILED)."),
        "verdict" if same else "warning")


def hand_held_table(views: Sequence[PlayerView]) -> pd.DataFrame:
    """One row a racket and held mode (the first two): free-free and held f and zeta with
    the held ones' intervals, the predicted hand-held multiplier beside Kawazoe's 2.5.

    Parameters
    ----------
    views : sequence of PlayerView
        The rackets' views, in the report's order.

    Returns
    -------
    pandas.DataFrame
        Frequencies in Hz; the intervals as text, empty when unknown.
    """
    rows = []
    for v in views:
        for label, m in list(v.hand_held.items())[:2]:
            f_ci = m.get("f_ci95_hz") or (math.nan, math.nan)
            z_ci = m.get("zeta_ci95") or (math.nan, math.nan)
            rows.append({"racket": v.racket, "mode": label,
                         "f free-free (Hz)": m["f_free_hz"], "zeta free-free": m["zeta_free"],
                         "f held (Hz)": m["f_hz"], "f held 95 %": _interval(f_ci, 1),
                         "zeta held": m["zeta"], "zeta held 95 %": _interval(z_ci, 3),
                         "multiplier": m["multiplier"],
                         "Kawazoe": PAPER_HAND_MULTIPLIER})
    return pd.DataFrame(rows)


def _interval(ci, digits: int) -> str:
    lo, hi = (float(c) for c in ci)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return ""
    return f"[{lo:.{digits}f}, {hi:.{digits}f}]" if digits < 3 else f"[{lo:.4g}, {hi:.4g}]"


def spots_table(views: Sequence[PlayerView]) -> pd.DataFrame:
    """One row a racket: the sweet spots of its player's sweep, and its mean wrist
    peak-to-peak over the face.

    Parameters
    ----------
    views : sequence of PlayerView
        The rackets' views, in the report's order.

    Returns
    -------
    pandas.DataFrame
        The speed (m/s), the feel's place (mm) and wrist peak-to-peak there (m/s^2), the
        region within 20 % of it, the first mode's node and the centre of percussion (mm
        from the butt), the largest COR, and the mean wrist peak-to-peak (m/s^2).
    """
    rows = []
    for v in views:
        s = v.spots
        rows.append({"racket": v.racket, "speed (m/s)": s.speed_m_s,
                     "feel x (mm)": s.feel_x_mm, "feel y (mm)": s.feel_y_mm,
                     "wrist p-p at feel (m/s^2)": s.feel_wrist_pp_m_s2,
                     "within 20 %": f"{s.feel_region_size:.3g} {s.feel_region_unit}",
                     "first-mode node x (mm)": s.node_x_mm,
                     "centre of percussion x (mm)": s.cop_x_mm, "largest COR": s.max_cor,
                     "mean wrist p-p over the face (m/s^2)": float(
                         v.sweep["wrist_pp_m_s2"].mean())})
    return pd.DataFrame(rows)


def player_table(player) -> pd.DataFrame:
    """The parameters of a player with their 95 % intervals.

    Parameters
    ----------
    player : predict.player.Player
        The player.

    Returns
    -------
    pandas.DataFrame
        Columns ``parameter``, ``value``, ``ci95_lo`` and ``ci95_hi`` (NaN without an
        interval), in ``PlayerParameters.names()`` order; each value in its parameter's unit.
    """
    from predict.player import PlayerParameters

    rows = []
    for name in PlayerParameters.names():
        lo, hi = player.ci95.get(name, (math.nan, math.nan))
        rows.append({"parameter": name, "value": getattr(player.parameters, name),
                     "ci95_lo": lo, "ci95_hi": hi})
    return pd.DataFrame(rows)


# ------------------------------------------------------------------------------ the figure
def rackets_along_axis(views: Sequence[PlayerView]) -> Figure | None:
    """The Figures 4 and 5 analogue across rackets (module notes): per racket a panel with
    the player's wrist peak-to-peak along the long axis at the sweep's speed, its measured
    strokes at their own speeds and the player's prediction for each; a last panel with every
    racket's line from its face centre.

    Parameters
    ----------
    views : sequence of PlayerView
        The rackets' views, in the report's order.

    Returns
    -------
    Figure or None
        The last panel only with two rackets or more; None when no view has a long axis.
    """
    from matplotlib.ticker import FuncFormatter

    from wristshock.figures import RACKET_COLOURS, block, new_figure, readable_log_axis

    usable = [v for v in views if v.axis is not None and len(v.axis)]
    if not usable:
        return None
    n = len(usable) + (1 if len(usable) > 1 else 0)
    fig, axes = new_figure(7.5, 2.9 * n, nrows=n, squeeze=False)
    axes = axes[:, 0]
    speed = usable[0].speed_m_s
    for ax, v in zip(axes, usable):
        colour = RACKET_COLOURS.get(v.racket, "C0")
        ax.plot(v.axis["x_mm"], v.axis["wrist_pp_m_s2"], color=colour, lw=1.4,
                label=f"player, along the long axis at {_fmt(v.speed_m_s)} m/s")
        s = v.strokes
        if s is not None and len(s):
            rows = s[s["signal"] == "wrist"]
            sc = ax.scatter(rows["x_mm"], rows["pp_measured_m_s2"], c=rows["speed_m_s"],
                            cmap="plasma", s=20, edgecolor="k", linewidth=0.4, zorder=4,
                            label="measured strokes (colour: their speed)")
            ax.scatter(rows["x_mm"], rows["pp_predicted_m_s2"], facecolor="none",
                       edgecolor=colour, s=26, linewidth=0.9, zorder=3,
                       label="player's prediction at each stroke's speed and place")
            fig.colorbar(sc, ax=ax, label="speed (m/s)")
        centre = v.predictor.racket.face_centre_mm if v.predictor is not None else None
        if centre:
            ax.axvline(centre, color="0.6", lw=0.8, ls=":")
        ax.set_yscale("log")
        readable_log_axis(ax)
        ax.yaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
        ax.yaxis.set_minor_formatter(FuncFormatter(lambda value, _: ""))
        ax.set_title(f"{v.racket}: {v.label}", fontsize=8)
        ax.set_ylabel("wrist p-p (m/s^2)")
        ax.set_xlabel("impact location x from the butt (mm)")
        ax.legend(fontsize=6)
    if len(usable) > 1:
        ax = axes[-1]
        for v in usable:
            centre = v.predictor.racket.face_centre_mm if v.predictor is not None else 0.0
            ax.plot(v.axis["x_mm"] - centre, v.axis["wrist_pp_m_s2"],
                    color=RACKET_COLOURS.get(v.racket), label=v.racket)
        ax.set_yscale("log")
        readable_log_axis(ax)
        ax.yaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
        ax.yaxis.set_minor_formatter(FuncFormatter(lambda value, _: ""))
        ax.set_xlabel("x from the face centre (mm)")
        ax.set_ylabel("wrist p-p (m/s^2)")
        ax.set_title(f"the rackets along the long axis at {_fmt(speed)} m/s, each by its "
                     "player (Kawazoe's Fig. 5)", fontsize=8)
        ax.legend(fontsize=7)
    return block(fig, (
        f"Wrist peak-to-peak against impact location along the long axis (y = 0) at "
        f"{_fmt(speed)} m/s, each racket predicted by the player method (the player fitted on "
        "the other rackets' strokes where the racket is held out), the analogue of "
        "Kawazoe's Figs. 4 and 5 across rackets; dots: the racket's measured strokes at "
        "their own speeds (colour) and places, whatever their y, not scaled to the line's "
        "speed (the contact law is nonlinear in speed, so a stroke's peak-to-peak does not "
        "scale with it); rings: the player's prediction for each stroke at its own speed and "
        "place. Log scale; the dotted line is the face centre."))


# ------------------------------------------------------------------------------ the section
def players_section(results: Sequence[RacketResult], run=None) -> list[Block]:
    """The section (module notes); empty when no racket has a player's view.

    Parameters
    ----------
    results : sequence of RacketResult
        The rackets of the report, in its order.
    run : wristshock.players.PlayersRun, optional
        The run's players; its leave-one-racket-out gives the ranking when it has one, and
        its player fitted on every racket is tabled when the views are of one.

    Returns
    -------
    list of Block
    """
    views = [r.player_view for r in results if r.player_view is not None]
    if not views:
        return []
    given = not all(v.left_out for v in views)
    blocks: list[Block] = [Heading("One player, every racket" + (
        "" if given else ": each racket held out"))]
    if given:
        blocks.append(Paragraph(
            "Each racket predicted by one player's substructure (PLAYER.json: "
            + "; ".join(f"{v.racket}: {v.label}" for v in views) + "), coupled to the "
            "racket's free-free modes from its hammer test and its racket record (the player "
            "method). With strokes, the player scores them without any fitting."))
    else:
        blocks.append(Paragraph(
            "Each racket is known here only by its hammer test and its racket record: the "
            "player (a passive hand-arm chain at the grip, with the wrist's and the elbow's "
            "transmissibilities) is fitted on the strokes of the other rackets, coupled to this "
            "racket's free-free modes, and scores this racket's strokes, each window placed by "
            "the training rackets' timing, not aligned on the prediction. This is the paper's "
            "purpose: comparing rackets nobody has swung, with one player's arm."))
    blocks.append(Paragraph(targets_text(), "note"))
    table = held_out_table(views)
    if len(table):
        blocks.append(Table(table, caption=(
            "Per racket and method, the median NRMSE over its strokes of the grip, the wrist "
            "and the elbow, and the median wrist peak-to-peak ratio; the player's judged "
            "against the targets. Methods: " + "; ".join(f"{k}: {w}" for k, w in
                                                           METHODS.items()) + ".")))
        for v in views:
            if Method.PLAYER not in v.figures:
                continue
            failed = failures(v.figures["player"])
            blocks.append(Paragraph(
                f"{v.racket}, player: " + ("every target met." if not failed else
                                           "fails " + "; ".join(failed) + "."),
                "verdict" if not failed else "warning"))
    order = ranking(views, run)
    paragraph = ranking_paragraph(order)
    if paragraph is not None:
        blocks.append(paragraph)
    for v in views:
        for note in v.warnings:
            blocks.append(Paragraph(f"{v.racket}: {note}.", "warning"))
    held = hand_held_table(views)
    if len(held):
        blocks.append(Table(held, caption=(
            "The held racket's modes as the coupling of racket and player predicts them (the "
            "first two), with 95 % intervals from the player's covariance; multiplier = held "
            f"over free-free damping ratio, the paper's hand-held multiplier "
            f"({PAPER_HAND_MULTIPLIER:.1f}) predicted per racket and mode. The paper's wrist "
            f"multiplier ({PAPER_WRIST_MULTIPLIER:.1f}) has no counterpart here: the wrist "
            "rings with the held modes' own damping, filtered by the player's "
            "transmissibility."), significant=4))
    figure = rackets_along_axis(views)
    if figure is not None:
        blocks.append(figure)
    blocks.append(Table(spots_table(views), caption=(
        "The sweet spots of each racket from the player method's sweep of the face (the face "
        "maps under 'Wrist shock over the face' are the same sweeps)."), significant=4))
    player = getattr(run, "player", None)
    if player is not None and not given:
        on = ", ".join(str(s.get("racket")) for s in (player.fitted_on or {}).get("sessions", []))
        blocks.append(Table(player_table(player), caption=(
            f"The player fitted on every racket's strokes ({on}; written as player.json), its "
            "parameters with 95 % intervals (sandwich covariance clustered by stroke)."),
            significant=4))
    return blocks


__all__ = ["METHODS", "TARGETS", "failures", "hand_held_table", "held_out_table", "player_table",
           "players_section", "rackets_along_axis", "ranking", "spots_table", "targets_text"]
