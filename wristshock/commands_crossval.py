"""``wristshock validate``: held-out validation of the predictor against measured strokes.

Without ``--fit`` or ``--player``, K-fold cross-validation over the strokes of the recording
(everything fitted from strokes is fitted on the other folds); with ``--fit``, the given
FIT.json scores every stroke (a new session of the player it was fitted on); with
``--player``, the given PLAYER.json coupled to the racket scores every stroke (no fitting),
with the held racket's predicted modes (``hand_held``) and a warning when the strokes lie
outside what the player was fitted on or look like another player's. Writes VALIDATION.json
(``wristshock-validation/1``) and prints a table.

With ``--leave-racket-out STROKES.mcap... --model MODEL.json...`` (one model a recording, in
their order; two rackets or more): each racket scored by the player fitted on the strokes of
the others, beside the paper's method and the convolution at the default multipliers
(``--per-session`` adds each racket's own K-fold ``handarm``); VALIDATION.json
``wristshock-validation/2`` and a table per racket and method, and the rackets ranked by
their mean wrist peak-to-peak, measured against predicted.
"""

from __future__ import annotations

import argparse
import json
import os
import warnings
from pathlib import Path

from predict.methods import Method
from predict.validation.options import ValidationOptions
from recordings.files import sha256_file, write_text_atomic
from wristshock import __version__, options
from wristshock.predict_guards import check_model_racket


def register(subparsers) -> argparse.ArgumentParser:
    """Add ``wristshock validate`` (module notes).

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``wristshock`` parser's subcommands.

    Returns
    -------
    argparse.ArgumentParser
        The ``validate`` parser; its ``func`` is :func:`run`.
    """
    parser = subparsers.add_parser(
        "validate", help="held-out validation of the predictor against measured strokes",
        description=options.plain_text(__doc__.split("\n\n")[1] + "\n\n"
                                       + __doc__.split("\n\n")[2]),
        parents=[options.model_files(), options.output("VALIDATION.json", "where to write it"),
                 options.racket_files(),
                 options.player_file(what="score every stroke with this player coupled to "
                                          "the racket (no fitting)"),
                 options.jobs("parallel processes: the folds' fits of one racket, or the "
                              "rackets held out with --leave-racket-out (default: at most "
                              "one a core)"),
                 options.progress()])
    parser.add_argument("strokes", metavar="STROKES.mcap", nargs="+", type=options.input_file(),
                        help="a strokes recording (several with --leave-racket-out)")
    parser.add_argument("--racket", metavar="ID", default=None,
                        help="the catalogue racket of the recording (default: the recording's "
                             "racket)")
    parser.add_argument("--folds", type=options.Number(int, low=2),
                        default=ValidationOptions().folds, metavar="K",
                        help="folds of the cross-validation (default %(default)s)")
    parser.add_argument("--fit", metavar="FIT.json", type=options.input_file(),
                        help="score this fit on every stroke instead of cross-validating")
    parser.add_argument("--seed", type=options.seed(), default=ValidationOptions().seed,
                        help="seed of the folds (default %(default)s)")
    parser.add_argument("--leave-racket-out", action="store_true",
                        help="each racket scored by the player fitted on the strokes of the "
                             "others (one --model a recording; VALIDATION.json version 2)")
    parser.add_argument("--per-session", action="store_true",
                        help="with --leave-racket-out: also each racket's own K-fold handarm "
                             "(held out by stroke, fitted on the racket's own strokes), "
                             "shown beside; slower")
    parser.set_defaults(func=run)
    return parser


def run(args) -> int:
    """Run ``wristshock validate``: write VALIDATION.json and print its :func:`table`.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options; ``--leave-racket-out`` hands them to :func:`run_leave_racket_out`.

    Returns
    -------
    int
        The exit status (0).

    Raises
    ------
    ValueError
        Options that exclude each other, not one STROKES.mcap with one ``--model`` and at most
        one ``--racket-file``, or a model or racket that does not fit the strokes.
    """
    if args.leave_racket_out:
        return run_leave_racket_out(args)
    if args.per_session:
        raise ValueError("--per-session goes with --leave-racket-out")
    if len(args.strokes) != 1 or len(args.model) != 1:
        raise ValueError(f"validate scores one STROKES.mcap with one --model (several with "
                         f"--leave-racket-out): got {len(args.strokes)} STROKES.mcap and "
                         f"{len(args.model)} --model")
    if args.fit and args.player:
        raise ValueError(f"--fit {args.fit} and --player {args.player} exclude each other: "
                         "a fit's multipliers and hand-arm models, or a player's substructure")
    if len(args.racket_file) > 1:
        raise ValueError(f"give one --racket-file for the one STROKES.mcap: got "
                         f"{len(args.racket_file)}")

    import predict
    import recordings
    from ident import ModalModel
    from predict import defaults
    from predict.catalog import racket_of_recordings
    from predict.validation import extract_strokes
    from predict.validation.crossval import cross_validate, score_fit
    from predict.validation.result import FitResult, read_fit

    strokes_path, model_path = Path(args.strokes[0]), Path(args.model[0])
    racket_file = args.racket_file[0] if args.racket_file else None
    settings = ValidationOptions(folds=args.folds, seed=args.seed)
    given = read_fit(args.fit) if args.fit else None
    player = None
    if args.player:
        from wristshock.commands_player import load_player

        player = load_player(args.player)
    rec = recordings.read(strokes_path)
    model = ModalModel.load(model_path)
    if racket_file not in (None, "-"):
        racket = predict.Racket.from_toml(racket_file)
        if args.racket and args.racket.upper() != racket.racket_id.upper():
            raise ValueError(f"--racket {args.racket!r} differs from the racket_id "
                             f"{racket.racket_id!r} of --racket-file {racket_file}")
    else:
        racket = racket_of_recordings(args.racket or rec.racket_id, [rec])
    check_model_racket(model, racket, model_path, purpose="the strokes are validated for",
                       hint="give the model of that racket")
    strokes = extract_strokes(rec)
    if player is not None:
        from predict.validation.racket_out import score_player

        predictor = predict.Predictor(racket, model, player=player)
        predictor.held_modes(where=str(model_path))
        if "elbow" in strokes.signals and not player.has_elbow:
            warnings.warn(f"{args.player}: model.has_elbow is false (no elbow was recorded "
                          f"where the player was fitted): the elbow of {strokes_path} is not "
                          "scored", UserWarning, stacklevel=2)
        data = score_player(strokes, predictor, settings).to_dict()
    elif given is None:
        base = predict.Predictor(racket, model, method=defaults.FIT_METHOD)
        data = cross_validate(strokes, base, settings, progress=not args.no_progress,
                              workers=args.jobs or os.cpu_count() or 1).to_dict()
    else:
        base = predict.Predictor(racket, model, method=given.get("method") or defaults.FIT_METHOD)
        fit = FitResult.from_dict(given, base, where=str(args.fit))
        data = score_fit(strokes, fit.predictor(hand_arm=False), fit.hand_arm, settings,
                         onset_alignment=fit.onset_alignment()).to_dict()
    data["provenance"] = {"tool": f"wristshock {__version__}", "command": "validate",
                          "strokes": _file(strokes_path), "model": _file(model_path),
                          "fit": None if args.fit is None else str(args.fit),
                          "player": None if args.player is None else _file(args.player),
                          "racket_file": racket_file}
    write_text_atomic(Path(args.output), json.dumps(data, indent=1, allow_nan=False))
    print(table(data))
    print(f"wrote {args.output}")
    return 0


def _file(path) -> dict:
    return {"path": str(path), "sha256": sha256_file(path)}


def run_leave_racket_out(args) -> int:
    """``validate --leave-racket-out``: VALIDATION.json version 2 (module notes).

    Writes the file and prints its :func:`racket_out_table`; the held-out players' notes
    become warnings.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    int
        The exit status (0).

    Raises
    ------
    ValueError
        ``--fit``, ``--player`` or ``--racket`` given, ``--jobs`` below 1, fewer than two
        rackets, or a racket given more than once.
    """
    from predict.validation.crossval import cross_validate
    from wristshock.commands_player import load_pairs, stderr_progress
    from wristshock.players import SessionFiles, leave_racket_out

    for given, name in ((args.fit, "--fit"), (args.player, "--player")):
        if given:
            raise ValueError(f"{name} {given} and --leave-racket-out exclude each other: the "
                             "player is fitted on the other rackets' strokes")
    if args.racket:
        raise ValueError("--racket names one racket; with --leave-racket-out each recording's "
                         "racket comes from the catalogue, its racket record or its "
                         "--racket-file (one a recording)")
    if args.jobs is not None and args.jobs < 1:
        raise ValueError(f"--jobs must be >= 1, got {args.jobs}")
    say = stderr_progress(not args.no_progress)
    settings = ValidationOptions(folds=args.folds, seed=args.seed)
    pairs = load_pairs(args.strokes, args.model, args.racket_file, say=say)
    rackets = [p.racket for p in pairs]
    if len(set(rackets)) < 2:
        raise ValueError(f"--leave-racket-out needs the strokes of two rackets or more, got "
                         f"{len(pairs)} recording(s) of {sorted(set(rackets))}")
    twice = sorted({r for r in rackets if rackets.count(r) > 1})
    if twice:
        raise ValueError(f"--leave-racket-out takes one strokes recording a racket: {twice} "
                         "given more than once")
    per_session = {}
    if args.per_session:
        for p in pairs:
            if say:
                say(f"{p.racket}: its own {settings.folds}-fold validation of handarm")
            per_session[p.racket] = cross_validate(p.strokes, p.predictor, settings,
                                                   methods=("handarm",), ablation=False,
                                                   workers=args.jobs or os.cpu_count() or 1)
    if say:
        say(f"fitting {len(pairs)} players, each without one racket")
    files = [SessionFiles(p.predictor.racket, p.strokes_path, p.predictor.model) for p in pairs]
    result = leave_racket_out(files, settings, per_session=per_session, workers=args.jobs,
                              progress=say)
    data = result.to_dict()
    data["provenance"] = {"tool": f"wristshock {__version__}",
                          "command": "validate --leave-racket-out",
                          "sessions": [p.file_info() for p in pairs]}
    for racket, entry in data["rackets"].items():
        for note in entry.get("warnings") or ():
            warnings.warn(f"{racket} held out: {note}", UserWarning, stacklevel=2)
    write_text_atomic(Path(args.output), json.dumps(data, indent=1, allow_nan=False))
    print(racket_out_table(data))
    print(f"wrote {args.output}")
    return 0


def table(data: dict) -> str:
    """The held-out figures as a table for the terminal.

    Parameters
    ----------
    data : dict
        VALIDATION.json version 1 (``wristshock-validation/1``), as :func:`run` writes it.

    Returns
    -------
    str
        The lines of the table, without a final newline: per method and signal the held-out
        NRMSE, the in-sample one, the correlation, the peak-to-peak ratio and rank
        correlation; the floor, and the hand-held modes and the ablation when there are any.
    """
    how = (f"{data['folds']}-fold held out" if data["folds"] else
           "a given player, every stroke" if "hand_held" in data else
           "a given fit, every stroke")
    lines = [f"{data['racket']}: {data['n_strokes_used']} strokes, {how}; default method "
             f"{data['default_method']}",
             f"  {'method':12s} {'signal':6s} {'NRMSE':>6s} {'in-sample':>9s} {'corr':>6s} "
             f"{'p-p ratio':>9s} {'p-p rank':>8s}"]
    for method, signals in data["methods"].items():
        for name, f in signals.items():
            ins = f.get("nrmse_in_sample")
            lines.append(f"  {method:12s} {name:6s} {f['nrmse']:6.3f} "
                         f"{'' if ins is None else f'{ins:9.3f}':>9s} {f['corr']:6.3f} "
                         f"{f['pp_ratio']:9.3f} {f['pp_spearman']:8.3f}")
    floor = ", ".join(f"{k} {v['nrmse']:.3f}" for k, v in data["floor"].items())
    lines.append(f"  floor (annotation errors and sensor noise): {floor}")
    if data.get("hand_held"):
        from wristshock.commands_player import hand_held_text

        lines.append("  held by the player: " + hand_held_text(data["racket"], data["hand_held"]))
    if data.get("ablation"):
        lines.append("  ablation (held-out median NRMSE; each step adds one change):")
        for row in data["ablation"]:
            figures = "  ".join(f"{k} {row[k]:.3f}" for k in ("grip", "wrist", "elbow") if k in row)
            lines.append(f"    {row['step']:13s} {figures}   {row['change']}")
    return "\n".join(lines)


def _first_mode(entry: dict, method: str) -> str:
    """The held first mode a method assumes or predicts: the player's coupling (with its
    interval), the paper's free-free frequency with the hand-held multiplier's damping."""
    from predict import defaults

    modes = entry.get("hand_held") or {}
    if not modes:
        return ""
    first = next(iter(modes.values()))
    if method == Method.PLAYER:
        f_ci, z_ci = first.get("f_ci95_hz"), first.get("zeta_ci95")
        f = f"{first['f_hz']:.1f}" + ("" if f_ci is None else f" [{f_ci[0]:.1f}, {f_ci[1]:.1f}]")
        z = f"{first['zeta']:.4f}" + ("" if z_ci is None else f" [{z_ci[0]:.4f}, {z_ci[1]:.4f}]")
        return f"{f} Hz, zeta {z}"
    if method in (Method.KAWAZOE, Method.CONVOLUTION):
        return (f"{first['f_free_hz']:.1f} Hz, zeta "
                f"{defaults.HAND_MULTIPLIER * first['zeta_free']:.4f} "
                f"(free-free x {defaults.HAND_MULTIPLIER:g})")
    return ""


def racket_out_table(data: dict) -> str:
    """VALIDATION.json version 2 as a table for the terminal: per racket and method the
    held-out NRMSE of each signal, the wrist's peak-to-peak ratio, the held first mode; the
    ranking.

    Parameters
    ----------
    data : dict
        VALIDATION.json version 2 (``wristshock-validation/2``), as
        :func:`run_leave_racket_out` writes it.

    Returns
    -------
    str
        The lines of the table, without a final newline; the held first mode in Hz, the
        ranking's mean wrist peak-to-peak in m/s^2 (metres per second squared).
    """
    lines = ["leave one racket out: each racket scored by the player fitted on the others' "
             "strokes (held-out medians over its strokes)",
             f"  {'racket':9s} {'method':20s} {'grip':>6s} {'wrist':>6s} {'elbow':>6s} "
             f"{'wrist p-p ratio':>15s}  held first mode"]

    def cell(figures, signal, key="nrmse", width=6, digits=3):
        value = (figures.get(signal) or {}).get(key)
        return f"{'':>{width}s}" if value is None else f"{value:{width}.{digits}f}"

    for racket, entry in data["rackets"].items():
        for method, figures in entry["methods"].items():
            lines.append(f"  {racket:9s} {method:20s} {cell(figures, 'grip')} "
                         f"{cell(figures, 'wrist')} {cell(figures, 'elbow')} "
                         f"{cell(figures, 'wrist', 'pp_ratio', 15, 2)}  "
                         f"{_first_mode(entry, method)}")
        lines.append(f"  {'':9s} trained on {', '.join(entry['trained_on'])}; "
                     f"{entry['n_strokes_used']} strokes scored")
    ranking = data["ranking"]
    means = ranking.get("mean_wrist_pp_m_s2") or {}

    def order(kind):
        return " < ".join(f"{r} ({means.get(kind, {}).get(r, float('nan')):.0f})"
                          for r in ranking[kind])

    same = "the same order" if ranking["measured"] == ranking["predicted"] else "NOT the same order"
    lines.append("ranking by mean wrist peak-to-peak (m/s^2; the gentlest first), "
                 f"{same}:")
    lines.append(f"  measured  {order('measured')}")
    lines.append(f"  predicted {order('predicted')}")
    return "\n".join(lines)
