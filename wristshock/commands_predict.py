"""Subcommands of ``wristshock`` (group: predict): ``predict`` (one stroke), ``sweep`` (the face).

WAVE.csv columns: t_s, force_n, grip_m_s2, wrist_m_s2 (and elbow_m_s2 where the fit's
hand-arm model has an elbow). SWEEP.csv columns: x_mm, y_mm, speed_m_s, reduced_mass_kg,
contact_time_s, cor, rebound_power, grip_pp_m_s2, wrist_pp_m_s2, wrist_wh_rms_m_s2 (and
elbow_pp_m_s2 likewise), energy_capped (docs/guide/files.md; True where the vibration energy was
capped at the energy available: COR 0 there).

The method: with ``--player PLAYER.json`` (from ``wristshock player fit``) the racket coupled to
that player (the ``player`` method: any racket with a MODEL.json and a racket record); with
``--fit FIT.json`` (from ``wristshock fit-damping``) the fitted knobs, and the hand-arm models
when the fit has them (the ``handarm`` method, which validates best on its own session);
without either, ``convolution`` at the given knobs (``predict.defaults``; README "Which
method"). ``--method`` chooses another. A player without an elbow model writes no
``elbow_m_s2`` (``elbow_pp_m_s2``).
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from predict.methods import Method
from wristshock import options
from wristshock.outputs import write_csv
from wristshock.predict_guards import (
    check_model_racket,
    check_speeds,
    check_window,
    contact_time_s,
    model_racket_option,
)

G0 = 9.80665
#: the figures ``sweep --plots DIR`` writes
PLOTS = ("figure4.png", "figure5.png", "face_map.png")


def _write_csv(frame: pd.DataFrame, path: str | os.PathLike) -> Path:
    # nine significant digits: the predictor's round-off, not the binary noise below it
    return write_csv(frame, path, float_format="%.9g")


def _racket(args):
    from predict import Racket
    if args.racket_file is not None:
        racket = Racket.from_toml(args.racket_file)
        if args.racket is not None and args.racket.upper() != racket.racket_id.upper():
            raise ValueError(f"--racket {args.racket!r} differs from the id {racket.racket_id!r} "
                             f"in --racket-file {args.racket_file}")
        return racket
    if args.racket is None:
        raise ValueError("give --racket ID (IS-10, TSL, EOS120A) or --racket-file R.toml")
    return Racket.from_catalog(args.racket)


def _model(args, racket):
    """MODEL.json, refused when it is another racket's (unless --other-racket-model)."""
    from ident import ModalModel
    model = ModalModel.load(args.model)
    check_model_racket(model, racket, args.model, allowed=args.other_racket_model)
    return model


def _checked_predictor(args, racket, model):
    """``_predictor`` after the speed check, without the library's own warning of a model of
    another racket (the command has refused it, or said it once: predict_guards)."""
    check_speeds(args.speed)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="the modal model is of racket")
        return _predictor(args, racket, model)


def _given_knobs(args) -> list[str]:
    """The knob options given other values than their defaults."""
    from predict import defaults

    given = {"--hand-multiplier": (args.hand_multiplier, defaults.HAND_MULTIPLIER),
             "--wrist-multiplier": (args.wrist_multiplier, defaults.WRIST_MULTIPLIER),
             "--arm-mass-kg": (args.arm_mass_kg, defaults.ARM_MASS_KG)}
    return [name for name, (value, default) in given.items() if value != default]


def _player(args):
    """``--player``'s PLAYER.json (None without it); ``--method player`` needs it."""
    if args.player is None:
        if args.method == Method.PLAYER:
            raise ValueError("--method player needs --player PLAYER.json (a player's "
                             "substructure, from wristshock player fit)")
        return None
    from wristshock.commands_player import load_player

    return load_player(args.player)


def _predictor(args, racket, model):
    """The ``predict.Predictor`` the options describe: ``--fit``'s knobs and hand-arm models,
    else the knob options, and ``--player``'s player; ``--method`` None: the default for what
    there is (``player`` with a player)."""
    predictor = _knob_predictor(args, racket, model)
    if predictor.method == Method.PLAYER:
        if _given_knobs(args) and args.fit is None:
            raise ValueError(f"{', '.join(_given_knobs(args))}: the player method's damping and "
                             "arm follow from the player's substructure, not from the paper's "
                             "knobs; give --method kawazoe or convolution to use them")
        # what the coupling needs of the model and the racket, refused naming the model's file
        predictor.held_modes(where=str(args.model))
    return predictor


def _knob_predictor(args, racket, model):
    import predict
    from predict import defaults

    options = {"self_consistent": args.self_consistent}
    player = _player(args)
    if args.fit is None:
        knobs = predict.Knobs(hand_multiplier=args.hand_multiplier,
                              wrist_multiplier=args.wrist_multiplier,
                              arm_mass_kg=args.arm_mass_kg)
        method = args.method or defaults.default_method(False, player is not None)
        if method == Method.HANDARM:
            raise ValueError("--method handarm needs --fit FIT.json: the hand-arm models come "
                             "from a fit to measured strokes (wristshock fit-damping)")
        return predict.Predictor(racket, model, method=method, knobs=knobs, player=player,
                                 **options)
    from predict.validation.result import fitted_predictor, read_fit

    clash = _given_knobs(args)
    if clash:
        raise ValueError(f"{', '.join(clash)} and --fit {args.fit}: the fit's own values are "
                         "used; give one or the other")
    data = read_fit(args.fit)
    base = predict.Predictor(racket, model, method=data.get("method") or defaults.FIT_METHOD,
                             **options)
    fitted, hand_arm = fitted_predictor(data, base, where=str(args.fit))
    method = args.method or defaults.default_method(hand_arm is not None, player is not None)
    if method == Method.PLAYER:
        return fitted.with_player(player)
    if method == Method.HANDARM:
        if hand_arm is None:
            raise ValueError(f"--method handarm: {args.fit} has no hand-arm models (a "
                             "wristshock-fit/1 file, or a fit without them); fit again")
        return fitted.with_hand_arm(hand_arm).with_player(player, "handarm")
    return fitted.with_method(method)


def _warn_player_ranges(predictor, speed_m_s, x_mm=None) -> None:
    """With the player method: a warning when the racket, the speeds or the impact points lie
    outside what the player was fitted on (``predict.validation.racket_out.outside_ranges``)."""
    if predictor.method != Method.PLAYER:
        return
    from predict.validation.racket_out import warn_outside

    warn_outside(predictor.player, predictor.racket, speed_m_s, x_mm)


def _clock(args, predictor):
    """The time axis and rate of the predicted waveforms: ``--fs-hz`` and ``--n-samples``
    (None: the predictor's default window at that rate)."""
    from predict import time_axis

    n = args.n_samples
    if n is None:
        t_default, _ = predictor.default_clock()
        n = int(round((t_default[-1] - t_default[0]) * args.fs_hz)) + 1
    return time_axis(args.fs_hz, n), float(args.fs_hz)


def _modal_kwargs(args, predictor) -> dict:
    """The modal knobs of the paper's figures (Figure 4: the modal model's waveforms)."""
    return {"arm_mass_kg": predictor.knobs.arm_mass_kg, "method": predictor.modal_method,
            "hand_multiplier": predictor.knobs.hand_multiplier,
            "wrist_multiplier": predictor.knobs.wrist_multiplier,
            "self_consistent": args.self_consistent}


def _knobs() -> list[argparse.ArgumentParser]:
    """The options of both commands: the racket, its model and the predictor's knobs."""
    from predict import defaults

    return [options.racket(), options.model_file(), model_racket_option(), options.fitted(),
            options.arm_mass(),
            options.method(default=None, what=f"the predictor's method (default: "
                           f"{defaults.PREDICT_METHOD} with a --fit that has hand-arm models and "
                           f"no --player, {defaults.PLAYER_METHOD} with --player, else "
                           f"{defaults.MODAL_METHOD})"),
            options.multipliers(), options.clock(n_samples_default=None),
            options.player_file(what="the racket coupled to this player's hand and arm (the "
                                "player method, the default with it)")]


def register(subparsers) -> None:
    """Add this group's subcommands to the ``wristshock`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``wristshock`` parser's subcommands; ``predict`` and ``sweep`` are added, their
        ``func`` :func:`run_predict` and :func:`run_sweep`.
    """
    p = subparsers.add_parser(
        "predict", help="one predicted stroke -> WAVE.csv", parents=_knobs(),
        description="Predict the force, grip, wrist (and elbow) waveforms of one stroke.")
    p.add_argument("--speed", type=options.speed(), required=True, metavar="V",
                   help="ball speed relative to the racket (m/s)")
    p.add_argument("--x-mm", type=float, required=True, help="impact location from the butt (mm)")
    p.add_argument("--y-mm", type=float, default=0.0,
                   help="impact location across the face (mm; default %(default)s)")
    p.add_argument("-o", "--output", type=options.output_file(), required=True,
                   metavar="WAVE.csv",
                   help="the waveforms to write (columns t_s, force_n, grip_m_s2, wrist_m_s2, "
                        "and elbow_m_s2 where the fit has an elbow model)")
    p.set_defaults(func=run_predict)

    s = subparsers.add_parser(
        "sweep", help="the face swept, sweet spots reported -> SWEEP.csv",
        parents=[*_knobs(), options.progress()],
        description="Predict strokes over a grid of the face and report the sweet spots.")
    s.add_argument("--speed", type=options.speed(), nargs="+", required=True, metavar="V",
                   help="ball speed(s) relative to the racket (m/s)")
    s.add_argument("--nx", type=options.Number(int, low=2), default=41,
                   help="grid points along the face (default %(default)s)")
    s.add_argument("--ny", type=options.Number(int, low=1), default=21,
                   help="grid points across the face (default %(default)s)")
    s.add_argument("-o", "--output", type=options.output_file(), required=True,
                   metavar="SWEEP.csv",
                   help="the sweep to write (one row an impact point and speed)")
    s.add_argument("--plots", metavar="DIR", type=options.output_file(folder=True, writes=PLOTS),
                   help="also write figure4.png, figure5.png and face_map.png here")
    s.set_defaults(func=run_sweep)


def run_predict(args) -> int:
    """Run ``wristshock predict``: write WAVE.csv (module notes) and print the stroke's figures.

    The figures: reduced mass (kg), contact time (ms), peak force (N), COR, rebound power and
    each signal's peak-to-peak (m/s^2 and g).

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
        Options that do not go together (the method, the knobs, ``--fit`` and ``--player``),
        no racket, a model of another racket without ``--other-racket-model``, a speed out of
        range, or a time window too short for the contact.
    """
    racket = _racket(args)
    model = _model(args, racket)
    predictor = _checked_predictor(args, racket, model)
    _warn_player_ranges(predictor, args.speed, args.x_mm)
    t_s, fs_hz = _clock(args, predictor)
    check_window(t_s, contact_time_s(racket, predictor.knobs.arm_mass_kg, args.speed,
                                     args.x_mm, args.y_mm), fs_hz=fs_hz)
    batch = predictor.batch(args.speed, args.x_mm, args.y_mm, t_s)
    signals = predictor.signals_of(batch, fs_hz)
    stroke = batch.stroke(0)
    frame = pd.DataFrame({"t_s": t_s, "force_n": stroke.force_n,
                          **{f"{name}_m_s2": signals[name][0] for name in signals}})
    path = _write_csv(frame, args.output)
    pp = {name: float(np.ptp(signals[name][0])) for name in signals}
    shown = ", ".join(f"{name} p-p {value:.0f} m/s^2 ({value / G0:.0f} g)"
                      for name, value in pp.items())
    print(f"{racket.racket_id} at x = {args.x_mm:g} mm, y = {args.y_mm:g} mm, {args.speed:g} m/s "
          f"({predictor.method}): reduced mass {stroke.reduced_mass_kg:.4f} kg, contact "
          f"{stroke.contact_time_s * 1e3:.2f} ms, peak force {stroke.peak_force_n:.0f} N, "
          f"COR {stroke.cor:.3f}, rebound power {stroke.rebound_power:.3f}, {shown}")
    print(f"wrote {path}")
    return 0


def run_sweep(args) -> int:
    """Run ``wristshock sweep``: write SWEEP.csv (module notes) and print the sweet spots.

    One grid of ``--nx`` by ``--ny`` impact points a speed; for each speed the feel (lowest
    wrist peak-to-peak), the first mode's node, the centre of percussion and the largest
    COR, positions in mm. ``--plots`` draws the first speed given.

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
        As :func:`run_predict`.
    """
    from tqdm import tqdm

    from predict import centreline_sweep_of, grid_sweep_of, sweet_spots_of
    # every output was checked before the sweep (wristshock.cli.check_files): a --plots that
    # is a file would fail after the CSV
    racket = _racket(args)
    model = _model(args, racket)
    predictor = _checked_predictor(args, racket, model)
    _warn_player_ranges(predictor, args.speed)
    t_s, fs_hz = _clock(args, predictor)
    # the slowest speed at the face centre first (its contact is about the longest), the
    # sweep's own contacts after it
    check_window(t_s, contact_time_s(racket, predictor.knobs.arm_mass_kg, min(args.speed),
                                     racket.face_centre_mm), fs_hz=fs_hz)
    held = predictor.held_model
    parts, spots = [], {}
    for speed in tqdm(args.speed, desc="sweep", unit="speed", file=sys.stderr,
                      disable=args.no_progress or len(args.speed) < 2):
        frame = grid_sweep_of(predictor, speed, nx=args.nx, ny=args.ny, t_s=t_s, fs_hz=fs_hz)
        parts.append(frame)
        spots[speed] = sweet_spots_of(predictor, frame)
    sweep = pd.concat(parts, ignore_index=True)
    check_window(t_s, sweep["contact_time_s"], fs_hz=fs_hz)
    path = _write_csv(sweep, args.output)
    for speed, s in spots.items():
        node = f"{s.node_x_mm:.0f} mm" if s.node_x_mm == s.node_x_mm else "none on the face"
        print(f"{racket.racket_id} at {speed:g} m/s ({predictor.method}): feel x = "
              f"{s.feel_x_mm:.0f} mm, y = {s.feel_y_mm:.0f} mm (wrist p-p "
              f"{s.feel_wrist_pp_m_s2:.0f} m/s^2, within 20 %: {s.feel_region_size:.1f} "
              f"{s.feel_region_unit}); first-mode node {node}; centre of percussion "
              f"{s.cop_x_mm:.0f} mm; largest COR {s.max_cor:.3f} at x = {s.max_cor_x_mm:.0f} mm, "
              f"y = {s.max_cor_y_mm:.0f} mm")
    n_capped = int(sweep["energy_capped"].sum())
    if n_capped:
        print(f"{n_capped} of {len(sweep)} points have their vibration energy capped at the "
              "energy available (COR 0 there; column energy_capped): the modal constants are "
              "implausibly large for them, so their COR and rebound power mean nothing")
    print(f"wrote {path} ({len(sweep)} points)")
    if args.plots is not None:
        from predict import plot
        speed = args.speed[0]
        line = centreline_sweep_of(predictor, speed, t_s=t_s, fs_hz=fs_hz)
        out = Path(args.plots)
        if predictor.method in (Method.HANDARM, Method.PLAYER):
            # the method's own wrist, not the modal model's under its name
            waves = plot.figure4_of(predictor, speed_m_s=speed, path=out / "figure4.png")
        else:
            waves = plot.figure4(racket, held, speed_m_s=speed, path=out / "figure4.png",
                                 **_modal_kwargs(args, predictor))
        figures = [
            waves,
            plot.figure5({f"{racket.racket_id} ({predictor.method})": line},
                         path=out / "figure5.png"),
            plot.face_map(racket, sweep[sweep["speed_m_s"] == speed], spots[speed],
                          path=out / "face_map.png"),
        ]
        plot.close(*figures)
        print(f"wrote {out / 'figure4.png'}, {out / 'figure5.png'}, {out / 'face_map.png'}")
    return 0
