"""Leave one racket out: each racket scored by a player fitted on the strokes of the others.

The held-out racket is known only by its hammer test (MODEL.json) and its racket record: the
player (``predict.validation.player.fit_player``) is identified from the other sessions, and
the held-out racket's strokes are predicted by that player coupled to its free-free modes
(the ``player`` method), each window cut at the grip's onset moved by the training sessions'
lag between the onset picker and the predictor's time zero (no alignment on the prediction).
Beside it, scored on the same windows: the paper's method (``kawazoe``) and the modal
``convolution`` at the default multipliers (what a racket nobody has swung gets without a
player), and, where given, the per-session ``handarm`` figures of the same racket's own k-fold
validation (held out by stroke, fitted on the racket's own strokes: not a prediction for a
racket nobody has swung, shown for comparison).

Per racket (VALIDATION.json version 2, ``rackets``): the methods' figures as version 1 holds
them, the default (validated) method ``player``, the floor of the player's prediction, and
``hand_held``: the held racket's modes predicted by the coupling (mode label -> ``f_hz``,
``zeta``, their 95 % intervals from the player's covariance, the free-free values and the
multiplier), and ``warnings``: what of the racket and its strokes lies outside the player's
fitted ranges, and whether the player explains them far worse than its own strokes
(:func:`far_worse`). ``ranking``: the rackets ordered by mean wrist peak-to-peak, measured and
predicted by the held-out players, over each session's own strokes.

Each racket's part (:func:`held_out_racket`) is independent of the others', so a caller may
run them in parallel and :func:`combine` them; :func:`leave_racket_out` runs them one after
the other. :func:`score_player` scores a given player on strokes (no fitting), as
``crossval.score_fit`` scores a given fit.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from predict.held import hand_held_modes
from predict.methods import Method
from predict.player import Player, PlayerParameters
from predict.validation.crossval import score_fit
from predict.validation.options import FitError, ValidationOptions
from predict.validation.player import fit_player, session_of

FORMAT = "wristshock-validation/2"
BASELINES = (Method.KAWAZOE.value, Method.CONVOLUTION.value)
#: how far beyond what a player was fitted on it may be applied without a warning: racket
#: mass and pitch inertia (relative), length (relative), speed (m/s), impact point along the
#: face from its centre (mm)
RANGE_SLACK = {"racket_mass_kg": 0.25, "racket_I_GY_kg_m2": 0.25, "racket_length_mm": 0.10,
               "speed_m_s": 5.0, "x_from_face_centre_mm": 30.0}


class PlayerRangeWarning(UserWarning):
    """A player applied outside what it was fitted on, or to strokes it does not explain."""


def mode_labels(n: int) -> list:
    """Labels of a model's modes in frequency order: ``mode 1``, ``mode 2``, ...

    Parameters
    ----------
    n : int
        The number of modes.

    Returns
    -------
    list of str
        ``n`` labels.
    """
    return [f"mode {i + 1}" for i in range(n)]


def outside_ranges(player: Player, racket, speed_m_s=None, x_mm=None) -> list:
    """What of a racket and strokes lies beyond the player's fitted ranges (``RANGE_SLACK``),
    as sentences; empty when the player was fitted over them or records no ranges.

    Parameters
    ----------
    player : predict.player.Player
        The player, with ``fitted_on["ranges"]`` (:func:`predict.validation.player.fitted_on`).
    racket : Racket
        The racket it is applied to: its mass (kg), pitch inertia (kg m^2) and length (mm).
    speed_m_s : float or array_like, optional
        The strokes' impact speeds, m/s; None: not checked.
    x_mm : float or array_like, optional
        The strokes' impact points along the long axis, mm from the butt (checked from the
        face centre); None: not checked.

    Returns
    -------
    list of str
        One sentence a quantity outside its range (widened by ``RANGE_SLACK``).
    """
    ranges = (player.fitted_on or {}).get("ranges") or {}
    found = []

    def check(key, value, relative):
        if key not in ranges or value is None:
            return
        lo, hi = ranges[key]
        slack = RANGE_SLACK[key]
        lo_ok, hi_ok = (lo * (1 - slack), hi * (1 + slack)) if relative else (lo - slack,
                                                                               hi + slack)
        values = np.atleast_1d(np.asarray(value, float))
        bad = values[(values < lo_ok) | (values > hi_ok)]
        if bad.size:
            span = (f"{bad.min():.4g}" if bad.min() == bad.max()
                    else f"{bad.min():.4g} to {bad.max():.4g}")
            found.append(f"{key} {span} against the fitted {lo:.4g} to {hi:.4g}")

    check("racket_mass_kg", racket.mass_kg, True)
    check("racket_I_GY_kg_m2", racket.I_GY_kg_m2, True)
    check("racket_length_mm", float(racket.length_mm), True)
    check("speed_m_s", speed_m_s, False)
    if x_mm is not None:
        check("x_from_face_centre_mm", np.asarray(x_mm, float) - racket.face_centre_mm, False)
    return found


def warn_outside(player: Player, racket, speed_m_s=None, x_mm=None, *, where: str = "") -> None:
    """``outside_ranges`` as one ``PlayerRangeWarning``.

    Parameters
    ----------
    player, racket, speed_m_s, x_mm
        As :func:`outside_ranges`.
    where : str, optional
        A prefix of the message (a file's name and a separator, say).

    Warns
    -----
    PlayerRangeWarning
        Something lies outside the player's fitted ranges.
    """
    found = outside_ranges(player, racket, speed_m_s, x_mm)
    if found:
        warnings.warn(f"{where}the player {player.name!r} is applied outside what it was "
                      f"fitted on: {'; '.join(found)}", PlayerRangeWarning, stacklevel=3)


def held_modes_table(predictor) -> dict:
    """The held racket's modes (mode label -> figures) with 95 % intervals from the player's
    covariance of log-parameters (delta method, numerical derivatives).

    Parameters
    ----------
    predictor : predict.Predictor
        A predictor with a player (its racket's modes, :meth:`~predict.Predictor.held_modes`).

    Returns
    -------
    dict
        ``mode 1``, ... -> ``f_hz`` (Hz), ``zeta``, ``f_free_hz``, ``zeta_free``,
        ``multiplier``, and with the player's covariance ``f_ci95_hz`` and ``zeta_ci95`` (the
        damping's lower bound at least 0).
    """
    player = predictor.player
    modes = predictor.held_modes()
    base = hand_held_modes(modes, player)
    labels = mode_labels(len(base))
    cov = player.covariance_log
    sd_f = sd_z = None
    if cov is not None:
        x0 = np.log(player.parameters.vector())
        step = 1e-3
        grads = []
        for i in range(x0.size):
            x = x0.copy()
            x[i] += step
            moved = hand_held_modes(modes, Player(PlayerParameters.from_vector(np.exp(x)),
                                                  has_elbow=player.has_elbow))
            grads.append(np.stack([(moved["f_hz"] - base["f_hz"]) / step,
                                   (moved["zeta"] - base["zeta"]) / step]))
        g = np.stack(grads, axis=-1)               # (2, n_modes, n_params)
        var = np.einsum("smp,pq,smq->sm", g, cov, g)
        sd_f, sd_z = np.sqrt(np.maximum(var, 0.0))
    out = {}
    for i, label in enumerate(labels):
        row = base.iloc[i]
        entry = {"f_hz": float(row["f_hz"]), "zeta": float(row["zeta"]),
                 "f_free_hz": float(row["f_free_hz"]), "zeta_free": float(row["zeta_free"]),
                 "multiplier": float(row["multiplier"])}
        if sd_f is not None:
            entry["f_ci95_hz"] = [float(row["f_hz"] - 1.96 * sd_f[i]),
                                  float(row["f_hz"] + 1.96 * sd_f[i])]
            entry["zeta_ci95"] = [float(max(row["zeta"] - 1.96 * sd_z[i], 0.0)),
                                  float(row["zeta"] + 1.96 * sd_z[i])]
        out[label] = entry
    return out


@dataclass(frozen=True, eq=False)
class RacketOutResult:
    """Per racket its held-out figures (``rackets``), the ranking, the players fitted."""

    rackets: dict
    ranking: dict
    players: dict                  # held-out racket -> Player fitted on the others
    scores: pd.DataFrame
    options: ValidationOptions
    provenance: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        from dataclasses import asdict

        from recordings.files import jsonable

        return jsonable({"format": FORMAT, "rackets": self.rackets, "ranking": self.ranking,
                         "players": {k: p.to_dict() for k, p in self.players.items()},
                         "options": asdict(self.options), "provenance": self.provenance})


def _mean_pp(scores: pd.DataFrame, method: str, column: str) -> float:
    rows = scores[(scores["method"] == method) & (scores["signal"] == "wrist")]
    return float(rows[column].mean())


@dataclass(frozen=True, eq=False)
class HeldOut:
    """One racket scored by the player fitted on the others' strokes: its entry of
    VALIDATION.json version 2's ``rackets`` (the per-session ``handarm`` is added by
    :func:`combine`), the player, and the held-out scores (one row a method, stroke and
    signal, with ``method`` and ``racket``)."""

    racket: str
    entry: dict
    player: Player
    scores: pd.DataFrame


def _racket_ids(sessions) -> list:
    rackets = [predictor.racket.racket_id for _, predictor in sessions]
    if len(set(rackets)) < 2:
        raise FitError(f"leaving a racket out needs sessions of two rackets or more, got "
                       f"{sorted(set(rackets))}")
    return rackets


def fit_without(sessions, index: int, *, start: PlayerParameters | None = None,
                coupled=None):
    """The player fitted on the sessions of every racket but that of ``sessions[index]``
    (``fit_player``, named ``fitted without <racket>``); ``coupled``: the sessions as
    ``session_of`` makes them, when the caller has them (None where not needed).

    Parameters
    ----------
    sessions : sequence of tuple
        ``(StrokeSet, predict.Predictor)`` pairs, of two rackets or more.
    index : int
        The held-out session.
    start : PlayerParameters, optional
        The fit's start (:func:`predict.validation.player.fit_player`).
    coupled : list, optional
        One ``Session`` (or None for the held-out racket's) a pair of ``sessions``; None:
        made here.

    Returns
    -------
    PlayerFit
        The player fitted on the other rackets' sessions.

    Raises
    ------
    FitError
        The sessions are of fewer than two rackets.
    """
    sessions = list(sessions)
    rackets = _racket_ids(sessions)
    racket = rackets[index]
    if coupled is None:
        coupled = [None if rackets[j] == racket else session_of(s, p.held_modes())
                   for j, (s, p) in enumerate(sessions)]
    train = [c for j, c in enumerate(coupled) if rackets[j] != racket]
    return fit_player(train, start=start, name=f"fitted without {racket}")


def held_out_racket(sessions, index: int, options: ValidationOptions | None = None, *,
                    start: PlayerParameters | None = None, coupled=None,
                    fit=None) -> HeldOut:
    """Racket ``index`` of ``sessions`` (pairs of a ``StrokeSet`` and a ``Predictor``)
    scored by the player fitted on the other rackets' sessions (module notes); ``coupled``:
    the sessions as ``session_of`` makes them, when the caller has them; ``fit``: that
    player's ``PlayerFit`` (:func:`fit_without`) when it is fitted already.

    Parameters
    ----------
    sessions : sequence of tuple
        ``(StrokeSet, predict.Predictor)`` pairs, of two rackets or more.
    index : int
        The held-out session.
    options : ValidationOptions, optional
        The scoring's settings; None: the defaults.
    start : PlayerParameters, optional
        The player fit's start.
    coupled : list, optional
        As :func:`fit_without`.
    fit : PlayerFit, optional
        As above; None: fitted here.

    Returns
    -------
    HeldOut
        The racket's entry of VALIDATION.json version 2 (the methods' figures, floor,
        ``hand_held`` modes, warnings ...), the player and the held-out scores.
    """
    options = options or ValidationOptions()
    sessions = list(sessions)
    rackets = _racket_ids(sessions)
    strokes, predictor = sessions[index]
    racket = rackets[index]
    if fit is None:
        fit = fit_without(sessions, index, start=start, coupled=coupled)
    player = fit.player
    with_player = predictor.with_player(player)
    timing = (fit.onset_offset_s, fit.onset_sd_s)
    table = strokes.table[strokes.used]
    found = outside_ranges(player, predictor.racket, table["speed_m_s"], table["x_mm"])
    methods, floor, frames = {}, {}, []
    for method, p in (("player", with_player),
                      *((m, predictor.with_hand_arm(None, m).with_knobs(**_default_knobs()))
                        for m in BASELINES)):
        with warnings.catch_warnings():
            # the paper's method and the convolution at the default multipliers may cap a
            # stroke's vibration energy (the hammer's shapes on the strings); they are scored
            # as they are, beside the player, and the cap is the modal predictor's own note
            warnings.filterwarnings("ignore", message="vibration energy reached",
                                    category=RuntimeWarning)
            result = score_fit(strokes, p, None, options, onset_alignment=timing)
        methods[method] = result.methods[result.default_method]
        frames.append(result.scores.assign(method=method, racket=racket))
        if method == Method.PLAYER:
            floor = result.floor
    notes = []
    if found:
        notes.append(f"the player {player.name!r} is applied outside what it was fitted on: "
                     + "; ".join(found))
    worse = far_worse(player, racket, methods["player"])
    if worse:
        notes.append(f"{NOT_THIS_PLAYERS}: {'; '.join(worse)}")
    entry = {"source": strokes.path, "n_strokes_used": int(strokes.n_used),
             "trained_on": [r for r in rackets if r != racket],
             "methods": methods, "default_method": "player", "floor": floor,
             "hand_held": held_modes_table(with_player),
             "outside_fitted_ranges": found,
             "player_in_sample": fit.nrmse_in_sample,
             "warnings": notes}
    return HeldOut(racket=racket, entry=entry, player=player,
                   scores=pd.concat(frames, ignore_index=True))


def ranking_of(scores: pd.DataFrame, rackets) -> dict:
    """The rackets ordered by mean wrist peak-to-peak over each session's strokes, measured
    and predicted by the ``player`` method (VALIDATION.json version 2's ``ranking``).

    Parameters
    ----------
    scores : pandas.DataFrame
        The held-out scores (one row a method, stroke and signal, with ``racket``,
        ``pp_measured_m_s2`` and ``pp_predicted_m_s2``).
    rackets : iterable of str
        The racket ids ranked.

    Returns
    -------
    dict
        ``measured`` and ``predicted`` (the ids, gentlest first), ``mean_wrist_pp_m_s2``
        (``measured`` and ``predicted``: id -> m/s^2) and ``order`` (the rule, in words).
    """
    measured = {r: _mean_pp(scores[scores["racket"] == r], "player", "pp_measured_m_s2")
                for r in rackets}
    predicted = {r: _mean_pp(scores[scores["racket"] == r], "player", "pp_predicted_m_s2")
                 for r in rackets}
    return {"measured": sorted(measured, key=measured.get),
            "predicted": sorted(predicted, key=predicted.get),
            "mean_wrist_pp_m_s2": {"measured": measured, "predicted": predicted},
            "order": "ascending mean wrist peak-to-peak (the gentlest racket first)"}


def combine(held, options: ValidationOptions | None = None, *,
            per_session: dict | None = None) -> RacketOutResult:
    """The rackets held out one by one (:func:`held_out_racket`, in any order of work) as one
    result; ``per_session`` maps a racket to its own k-fold validation (an object with
    ``methods``: a ``ValidationResult``), whose ``handarm`` figures are shown beside.

    Parameters
    ----------
    held : iterable of HeldOut
        One a racket.
    options : ValidationOptions, optional
        The settings recorded; None: the defaults.
    per_session : dict, optional
        As above; None: none shown.

    Returns
    -------
    RacketOutResult
        The rackets' entries, the ranking, the players and every score.
    """
    options = options or ValidationOptions()
    out, players = {}, {}
    for h in held:
        entry = dict(h.entry)
        own = (per_session or {}).get(h.racket)
        if own is not None and Method.HANDARM in own.methods:
            entry["methods"] = {**entry["methods"], "handarm_per_session": own.methods["handarm"]}
        out[h.racket] = entry
        players[h.racket] = h.player
    scores = pd.concat([h.scores for h in held], ignore_index=True)
    return RacketOutResult(rackets=out, ranking=ranking_of(scores, out), players=players,
                           scores=scores, options=options)


def leave_racket_out(sessions, options: ValidationOptions | None = None, *,
                     per_session: dict | None = None, start: PlayerParameters | None = None,
                     progress=None) -> RacketOutResult:
    """Each racket of ``sessions`` (pairs of a ``StrokeSet`` cut at the grip's onsets and a
    ``predict.Predictor`` of that racket's model) scored by the player fitted on the others
    (module notes); ``per_session`` maps a racket to its own k-fold ``ValidationResult``,
    whose ``handarm`` figures are shown beside. One racket at a time here; a caller with
    processes to spare runs :func:`held_out_racket` in each and :func:`combine` after.

    Parameters
    ----------
    sessions : iterable of tuple
        ``(StrokeSet, predict.Predictor)`` pairs, of two rackets or more.
    options : ValidationOptions, optional
        The scoring's settings; None: the defaults.
    per_session : dict, optional
        As above.
    start : PlayerParameters, optional
        The player fits' start.
    progress : callable, optional
        Called with a message (str) before each racket.

    Returns
    -------
    RacketOutResult
        As :func:`combine`.

    Raises
    ------
    FitError
        The sessions are of fewer than two rackets.
    """
    options = options or ValidationOptions()
    sessions = list(sessions)
    rackets = _racket_ids(sessions)
    coupled = [session_of(strokes, predictor.held_modes()) for strokes, predictor in sessions]
    held = []
    for i in range(len(sessions)):
        if progress:
            progress(f"player fitted without {rackets[i]}")
        held.append(held_out_racket(sessions, i, options, start=start, coupled=coupled))
    return combine(held, options, per_session=per_session)


# ------------------------------------------------------------------ a given player scored
#: the warning of strokes that the player explains far worse than its own: scored NRMSE
#: above ``FAR_WORSE_FACTOR`` x the in-sample NRMSE + ``FAR_WORSE_MARGIN``
FAR_WORSE_FACTOR = 2.0
FAR_WORSE_MARGIN = 0.1
NOT_THIS_PLAYERS = "these strokes do not look like this player's"


def far_worse(player: Player, racket_id: str, figures: dict) -> list:
    """The signals whose scored NRMSE (``figures``: signal -> ``nrmse``, ...) lies beyond
    ``FAR_WORSE_FACTOR`` x the player's in-sample NRMSE + ``FAR_WORSE_MARGIN``, as phrases.
    The in-sample figure is that of the racket scored when the player was fitted on it,
    else the largest over the rackets it was fitted on; none without in-sample figures
    (a PLAYER.json that records none).

    Parameters
    ----------
    player : predict.player.Player
        The player, with ``fitted_on["nrmse_in_sample"]``.
    racket_id : str
        The racket scored (case-insensitive).
    figures : dict
        Signal -> dict of the scored figures (its ``nrmse``); other values are skipped.

    Returns
    -------
    list of str
        One phrase a signal far worse explained.
    """
    in_sample = (player.fitted_on or {}).get("nrmse_in_sample") or {}
    own = next((v for k, v in in_sample.items() if str(k).upper() == str(racket_id).upper()),
               None)
    found = []
    for signal, scored in figures.items():
        value = scored.get("nrmse") if isinstance(scored, dict) else None
        if value is None or not np.isfinite(value):
            continue
        if own is not None and signal in own:
            reference, where = float(own[signal]), f"on {racket_id}"
        else:
            values = {k: float(v[signal]) for k, v in in_sample.items() if signal in v}
            if not values:
                continue
            reference = max(values.values())
            where = f"the largest over {', '.join(values)}"
        limit = FAR_WORSE_FACTOR * reference + FAR_WORSE_MARGIN
        if value > limit:
            found.append(f"{signal} NRMSE {value:.3g} against the player's in-sample "
                         f"{reference:.3g} ({where}; more than {FAR_WORSE_FACTOR:g} x + "
                         f"{FAR_WORSE_MARGIN:g} = {limit:.3g})")
    return found


@dataclass(frozen=True, eq=False)
class PlayerScore:
    """A given player scoring strokes (no fitting): the figures (``result``, a
    ``ValidationResult`` of the ``player`` method), the held racket's modes (``hand_held``,
    as :func:`held_modes_table`), the ``warnings`` (outside the fitted ranges, strokes far
    worse explained than the player's own) and the ``player``."""

    result: object
    hand_held: dict
    player: Player
    warnings: tuple = ()

    def to_dict(self) -> dict:
        """VALIDATION.json version 1 with ``hand_held``, ``warnings`` and ``player`` (its
        name, the rackets it was fitted on, whether it has an elbow)."""
        from recordings.files import jsonable

        data = self.result.to_dict()
        fitted_on = self.player.fitted_on or {}
        data.update({"hand_held": self.hand_held, "warnings": list(self.warnings),
                     "player": {"name": self.player.name,
                                "fitted_on": [s.get("racket") for s in
                                              fitted_on.get("sessions", [])],
                                "has_elbow": bool(self.player.has_elbow),
                                "nrmse_in_sample": fitted_on.get("nrmse_in_sample")}})
        return jsonable(data)


def score_player(strokes, predictor, options: ValidationOptions | None = None) -> PlayerScore:
    """``predictor`` (the ``player`` method) scores every used stroke of ``strokes`` (cut at
    their onsets) as ``score_fit`` scores a given fit: no fitting, the windows placed by the
    player's own timing (``fitted_on["timing"]``). Warns (``PlayerRangeWarning``) when the
    strokes or the racket lie outside what the player was fitted on, or when its figures are
    far worse than its own in-sample ones (:func:`far_worse`).

    Parameters
    ----------
    strokes : StrokeSet
        The strokes scored.
    predictor : predict.Predictor
        A predictor with the ``player`` method.
    options : ValidationOptions, optional
        The scoring's settings; None: the defaults.

    Returns
    -------
    PlayerScore
        The figures, the held racket's modes, the warnings and the player.

    Raises
    ------
    ValueError
        The predictor has no player or another method.
    FitError
        No stroke left to score.
    """
    player = predictor.player
    if player is None or predictor.method != Method.PLAYER:
        raise ValueError("score_player needs a predictor with the player method (a player)")
    timing = (player.fitted_on or {}).get("timing") or {}
    alignment = (float(timing.get("onset_offset_s") or 0.0),
                 float(timing.get("onset_sd_s") or 0.0))
    result = score_fit(strokes, predictor, None, options, onset_alignment=alignment)
    table = strokes.table[strokes.used]
    notes = []
    found = outside_ranges(player, predictor.racket, table["speed_m_s"], table["x_mm"])
    if found:
        notes.append(f"the player {player.name!r} is applied outside what it was fitted on: "
                     + "; ".join(found))
    worse = far_worse(player, predictor.racket.racket_id, result.methods[result.default_method])
    if worse:
        notes.append(f"{NOT_THIS_PLAYERS} (the player {player.name!r}): " + "; ".join(worse))
    for note in notes:
        warnings.warn(note, PlayerRangeWarning, stacklevel=2)
    return PlayerScore(result=result, hand_held=held_modes_table(predictor), player=player,
                       warnings=tuple(notes))


def _default_knobs() -> dict:
    """The six knobs at their defaults (``predict.Knobs``)."""
    from predict.predictor import Knobs

    return Knobs().values()
