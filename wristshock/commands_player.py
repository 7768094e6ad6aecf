"""Subcommands of ``wristshock`` (group: player): ``player fit``.

``wristshock player fit STROKES.mcap... --model MODEL.json... -o PLAYER.json`` identifies one
player's hand-arm substructure (``predict.player``: a passive lumped chain at the grip, with
the wrist's and the elbow's transmissibilities) from the strokes of one racket or several,
each racket coupled to the player through its own modal model (the models in the order of
the strokes). The racket of each recording comes from the catalogue, else from the
recording's racket record (as ``fit-damping`` finds it), or from its ``--racket-file``.
Writes PLAYER.json (``wristshock-player/1``) and prints the parameters with their 95 %
intervals, each racket's predicted hand-held first mode beside Kawazoe's multipliers and the
in-sample NRMSE.

:func:`load_pairs` reads strokes, models and rackets for the commands that take several
(``player fit``, ``validate --leave-racket-out``), with the checks they share.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, replace
from pathlib import Path

from predict import defaults
from recordings.files import sha256_file
from wristshock import __version__, options
from wristshock.predict_guards import check_model_racket

#: Kawazoe's hand-held damping multiplier (zeta' = 2.5 zeta) and wrist multiplier
#: (zeta'' = 3.0 zeta'), the paper's figures the coupling's prediction is shown beside (the
#: predictor's defaults, ``predict.defaults``)
PAPER_HAND_MULTIPLIER = defaults.HAND_MULTIPLIER
PAPER_WRIST_MULTIPLIER = defaults.WRIST_MULTIPLIER


def register(subparsers) -> None:
    """Add this group's subcommands to the ``wristshock`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``wristshock`` parser's subcommands; ``player`` is added, with ``player fit``
        (its ``func`` :func:`run_fit`).
    """
    group = subparsers.add_parser(
        "player", help="a player's hand-arm substructure: fit it to strokes",
        description="A player's hand-arm substructure (PLAYER.json), the racket-independent "
                    "model that predict, sweep, validate and report take with --player.")
    sub = group.add_subparsers(dest="player_command", metavar="COMMAND")
    sub.required = True
    fit = sub.add_parser(
        "fit", help="identify the player from strokes of one racket or several -> PLAYER.json",
        parents=[options.model_files(), options.racket_files(),
                 options.output("PLAYER.json", "where to write the player"), options.progress()],
        description=options.plain_text(__doc__.split("\n\n")[1]))
    fit.add_argument("strokes", nargs="+", metavar="STROKES.mcap", type=options.input_file(),
                     help="strokes recordings (one racket or several; one --model each)")
    fit.add_argument("--name", default=None,
                     help="the player's label (default: the recordings' player, else 'player')")
    fit.set_defaults(func=run_fit)


# ---------------------------------------------------------------------- inputs
@dataclass(frozen=True, eq=False)
class Pair:
    """A strokes recording with its racket's model: the files, the strokes (cut at the grip's
    onsets, ``predict.validation.extract_strokes``) and the predictor of that racket."""

    strokes_path: Path
    model_path: Path
    racket_file: str | None
    strokes: object      # predict.validation.StrokeSet
    predictor: object    # predict.Predictor
    player_label: str = ""

    @property
    def racket(self) -> str:
        return self.predictor.racket.racket_id

    def file_info(self) -> dict:
        return {"strokes": {"path": str(self.strokes_path),
                            "sha256": sha256_file(self.strokes_path)},
                "model": {"path": str(self.model_path), "sha256": sha256_file(self.model_path)},
                "racket": self.racket, "racket_file": self.racket_file}


def check_counts(strokes, models, racket_files=()) -> None:
    """One ``--model`` (and, when given, one ``--racket-file``) a strokes recording.

    Parameters
    ----------
    strokes, models : sequence
        The strokes recordings and the models given for them.
    racket_files : sequence, optional
        The ``--racket-file`` options; empty: none given.

    Raises
    ------
    ValueError
        The counts differ (the message gives both).
    """
    if len(models) != len(strokes):
        raise ValueError(f"give one --model per strokes recording, in their order: got "
                         f"{len(strokes)} STROKES.mcap and {len(models)} --model")
    if racket_files and len(racket_files) != len(strokes):
        raise ValueError(f"give one --racket-file per strokes recording ('-' for one that needs "
                         f"none) or none: got {len(strokes)} STROKES.mcap and "
                         f"{len(racket_files)} --racket-file")


def load_pairs(strokes, models, racket_files=(), *, say=None, coupling: bool = True) -> list:
    """The :class:`Pair` of each strokes recording and its model (same order): the racket
    from ``racket_files`` (``-`` or none: the catalogue, else the recording's racket record),
    a model of another racket refused, and with ``coupling`` the model checked for what the
    coupling to a player needs (``predict.held.CouplingError``, naming the file).

    Parameters
    ----------
    strokes, models : sequence of str or os.PathLike
        The strokes recordings and their models, one model a recording (:func:`check_counts`).
    racket_files : sequence of str, optional
        One racket TOML file a recording (``-`` for one that needs none), or empty.
    say : callable, optional
        Called with a progress line for each recording read (:func:`stderr_progress`); None:
        silent.
    coupling : bool, optional
        Check each model for the coupling to a player (default True).

    Returns
    -------
    list of Pair
        One a recording, in the order given.

    Raises
    ------
    ValueError
        Counts that differ, a racket that cannot be found, a model of another racket, or
        (with ``coupling``) a model the coupling cannot use.
    """
    import predict
    import recordings
    from ident import ModalModel
    from predict.catalog import racket_of_recordings
    from predict.validation import extract_strokes

    check_counts(strokes, models, racket_files)
    pairs = []
    for i, (strokes_path, model_path) in enumerate(zip(strokes, models)):
        strokes_path, model_path = Path(strokes_path), Path(model_path)
        racket_file = racket_files[i] if racket_files else None
        if say:
            say(f"reading {strokes_path} and {model_path}")
        rec = recordings.read(strokes_path)
        model = ModalModel.load(model_path)
        if racket_file not in (None, "-"):
            racket = predict.Racket.from_toml(racket_file)
        else:
            racket = racket_of_recordings(rec.racket_id, [rec])
        check_model_racket(model, racket, model_path,
                           purpose=f"the strokes of {strokes_path} are of",
                           hint="give the models in the order of the strokes")
        predictor = predict.Predictor(racket, model)
        if coupling:
            predictor.held_modes(where=str(model_path))
        pairs.append(Pair(strokes_path=strokes_path, model_path=model_path,
                          racket_file=racket_file, strokes=extract_strokes(rec),
                          predictor=predictor,
                          player_label=str((rec.session or {}).get("player") or "")))
    return pairs


def load_player(path):
    """PLAYER.json (``predict.player.Player.load``: another format or version is refused,
    naming the file and the field).

    Parameters
    ----------
    path : str or os.PathLike
        The PLAYER.json file.

    Returns
    -------
    predict.player.Player

    Raises
    ------
    predict.player.PlayerError
        The file cannot be read or breaks the format.
    """
    from predict.player import Player

    return Player.load(path)


def stderr_progress(enabled: bool):
    """A function that prints a progress line on stderr (None when disabled).

    Parameters
    ----------
    enabled : bool
        False for ``--no-progress``.

    Returns
    -------
    callable or None
        ``say(message)``, which prints ``wristshock: message`` on stderr; None when not
        ``enabled``.
    """
    if not enabled:
        return None

    def say(message: str) -> None:
        print(f"wristshock: {message}", file=sys.stderr, flush=True)

    return say


# ---------------------------------------------------------------------- player fit
def run_fit(args) -> int:
    """Run ``wristshock player fit``: write PLAYER.json and print its :func:`summary`.

    The player's label is ``--name``, else the recordings' player when they name one, else
    ``player``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    int
        The exit status (0).
    """
    from predict.validation.player import fit_player, session_of

    say = stderr_progress(not args.no_progress)
    pairs = load_pairs(args.strokes, args.model, args.racket_file, say=say)
    sessions = [session_of(p.strokes, p.predictor.held_modes()) for p in pairs]
    labels = {p.player_label for p in pairs if p.player_label}
    name = args.name or (labels.pop() if len(labels) == 1 else "player")
    fit = fit_player(sessions, name=name, progress=say)
    player = replace(fit.player, provenance={
        "tool": f"wristshock {__version__}", "command": "player fit",
        "sessions": [p.file_info() for p in pairs]})
    player.save(args.output)
    print(summary(player, pairs))
    print(f"wrote {args.output}")
    return 0


def _interval(value: float, ci) -> str:
    if ci is None:
        return f"{value:.4g}"
    return f"{value:.4g} [{ci[0]:.4g}, {ci[1]:.4g}]"


def hand_held_lines(player, pairs) -> list:
    """Each racket's predicted hand-held first mode beside Kawazoe's multipliers.

    Parameters
    ----------
    player : predict.player.Player
        The fitted player.
    pairs : sequence of Pair
        The recordings it was fitted on; a racket given twice is shown once.

    Returns
    -------
    list of str
        The lines for the terminal, indented: a heading, one line a racket
        (:func:`hand_held_text`), a note on the wrist.
    """
    from predict.validation.racket_out import held_modes_table

    lines = [f"  hand-held first mode of each racket, held by this player (the coupling's "
             f"prediction; Kawazoe's hand-held multiplier {PAPER_HAND_MULTIPLIER:.1f}, wrist "
             f"multiplier {PAPER_WRIST_MULTIPLIER:.1f}):"]
    seen = set()
    for p in pairs:
        if p.racket in seen:
            continue
        seen.add(p.racket)
        lines.append("    " + hand_held_text(p.racket, held_modes_table(
            p.predictor.with_player(player))))
    lines.append(f"    (the wrist rings with the held modes' own damping, seen through the "
                 f"player's transmissibility: the coupled model has no counterpart of the "
                 f"paper's wrist multiplier {PAPER_WRIST_MULTIPLIER:.1f}, its wrist over grip "
                 "damping is 1)")
    return lines


def hand_held_text(racket: str, table: dict) -> str:
    """One racket's first held mode (``held_modes_table``'s first entry) in words.

    Parameters
    ----------
    racket : str
        The racket's id.
    table : dict
        ``predict.validation.racket_out.held_modes_table``: mode label -> ``f_hz``, ``zeta``,
        ``f_free_hz``, ``zeta_free``, ``multiplier`` and, when the player has a covariance,
        ``f_ci95_hz`` and ``zeta_ci95``.

    Returns
    -------
    str
        The free-free and the held frequency (Hz) and damping ratio, and the hand-held
        multiplier, with their 95 % intervals when known, beside Kawazoe's multiplier.
    """
    label, mode = next(iter(table.items()))
    f_ci, z_ci = mode.get("f_ci95_hz"), mode.get("zeta_ci95")
    multiplier = mode["multiplier"]
    m_ci = None if z_ci is None else [z / mode["zeta_free"] for z in z_ci]
    return (f"{racket} {label}: free-free {mode['f_free_hz']:.1f} Hz, zeta "
            f"{mode['zeta_free']:.4f} -> held {_interval(mode['f_hz'], f_ci)} Hz, zeta "
            f"{_interval(mode['zeta'], z_ci)}; hand-held multiplier "
            f"{_interval(multiplier, m_ci)} (Kawazoe {PAPER_HAND_MULTIPLIER:.1f})")


def summary(player, pairs) -> str:
    """The fitted player for the terminal: parameters with intervals, the hand-held first
    modes, the in-sample NRMSE and the timing.

    Parameters
    ----------
    player : predict.player.Player
        The fitted player (its ``fitted_on`` gives the sessions, the NRMSE and the timing).
    pairs : sequence of Pair
        The recordings it was fitted on.

    Returns
    -------
    str
        The lines, without a final newline; the timing in ms.
    """
    from predict.player import PlayerParameters

    fitted_on = player.fitted_on or {}
    sessions = ", ".join(f"{s.get('racket')} {s.get('strokes_used')} strokes"
                         for s in fitted_on.get("sessions", []))
    lines = [f"player {player.name!r} fitted on {len(pairs)} session(s) ({sessions}); signals "
             f"{', '.join(fitted_on.get('signals', []))}"
             + ("" if player.has_elbow else " (no elbow recorded: no elbow model)"),
             "  parameter                 value [95 % interval]"]
    for name in PlayerParameters.names():
        value = getattr(player.parameters, name)
        lines.append(f"  {name:25s} {_interval(value, player.ci95.get(name))}")
    lines += hand_held_lines(player, pairs)
    in_sample = fitted_on.get("nrmse_in_sample") or {}
    if in_sample:
        lines.append("  in-sample median NRMSE: " + "; ".join(
            f"{racket} " + ", ".join(f"{s} {v:.3f}" for s, v in figures.items())
            for racket, figures in in_sample.items()))
    timing = fitted_on.get("timing") or {}
    if timing:
        lines.append(f"  timing: the predictor's time zero {timing['onset_offset_s'] * 1e3:+.2f} "
                     f"ms from the grip's onset (scatter {timing['onset_sd_s'] * 1e3:.2f} ms)")
    return "\n".join(lines)


__all__ = ["Pair", "check_counts", "load_pairs", "load_player", "register", "run_fit",
           "summary"]
