"""Subcommands of ``wristshock`` (group: validate): ``fit-damping`` (and ``report``, ``demo``).

``register`` adds every subcommand of the group; each has its own ``register_*`` function so
that the pieces can be written (and tested) apart.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

from predict import defaults
from recordings.files import sha256_file
from wristshock import __version__, commands_crossval, options
from wristshock.predict_guards import check_model_racket

#: the files ``report --outputs DIR`` writes (``wristshock.pipeline.write_outputs``)
PAIR_OUTPUTS = ("*/model.json", "*/fit.json", "*/validation.json", "*/sweep.csv")
DEMO_OUTPUTS = PAIR_OUTPUTS


def register(subparsers) -> None:
    """Add this group's subcommands to the ``wristshock`` parser.

    ``fit-damping``, ``validate`` (``wristshock.commands_crossval``), ``report`` and ``demo``.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``wristshock`` parser's subcommands.
    """
    register_fit_damping(subparsers)
    commands_crossval.register(subparsers)
    register_report(subparsers)
    register_demo(subparsers)


# ---------------------------------------------------------------------- fit-damping
def register_fit_damping(subparsers) -> argparse.ArgumentParser:
    """``wristshock fit-damping STROKES.mcap --model MODEL.json -o FIT.json``.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``wristshock`` parser's subcommands.

    Returns
    -------
    argparse.ArgumentParser
        The ``fit-damping`` parser; it runs :func:`run_fit_damping`.
    """
    parser = subparsers.add_parser(
        "fit-damping",
        help="fit the hand-held and wrist damping multipliers to measured strokes",
        parents=[options.model_file(), options.output("FIT.json", "where to write the fit"),
                 options.racket(from_recording=True),
                 options.arm_mass("the start value with --fit-arm-mass"),
                 options.fit_switches(arm_mass=True), options.objective(),
                 options.method(default=defaults.FIT_METHOD, modal=True, what="predictor method the "
                                "multipliers are fitted for"),
                 options.bootstrap(), options.progress()],
        description=(
            "Fit the hand-held damping multiplier (zeta' = a zeta) and the wrist multiplier "
            "(zeta'' = b zeta') of the predictor to the measured grip and wrist signals of a "
            "strokes recording, by nonlinear least squares over all its strokes, with 95 % "
            "intervals from a bootstrap over strokes. Writes FIT.json; prints a summary."
        ),
    )
    parser.add_argument("strokes", metavar="STROKES.mcap", type=options.input_file(),
                        help="a strokes recording")
    parser.set_defaults(func=run_fit_damping)
    return parser


def run_fit_damping(args) -> int:
    """Run ``wristshock fit-damping``: fit the multipliers to the strokes, write FIT.json to
    ``--output`` and print :func:`summary`.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    int
        The exit status, 0; a failure is raised.

    Raises
    ------
    ValueError
        An ``--arm-mass-kg`` outside the fit's bounds with ``--fit-arm-mass``, options the
        fit refuses, a model of another racket than the strokes', too few usable strokes,
        or a recording or model that cannot be read.
    OSError
        A file that cannot be read or written.
    """
    import predict
    import recordings
    from ident import ModalModel
    from predict import Knobs
    from predict.validation import FitOptions, MultiplierFit, extract_strokes
    from predict.validation.options import BOUNDS

    strokes_path = Path(args.strokes)
    model_path = Path(args.model)
    lo, hi = BOUNDS["arm_mass_kg"]
    if args.fit_arm_mass and not lo < args.arm_mass_kg < hi:
        # held, any arm >= 0 (0 = free racket); fitted, it starts within the fit's bounds
        raise ValueError(f"--arm-mass-kg must lie between {lo:g} and {hi:g} kg to start "
                         f"--fit-arm-mass, got {args.arm_mass_kg:g}")
    # the options first: a bad one is refused before any work
    fit_options = FitOptions(fit_arm_mass=args.fit_arm_mass, fit_wrist_gain=args.fit_wrist_gain,
                             fit_frequency=args.fit_frequency, objective=args.objective,
                             start=Knobs(arm_mass_kg=args.arm_mass_kg), n_boot=args.n_boot,
                             seed=args.seed)
    rec = recordings.read(strokes_path)
    model = ModalModel.load(model_path)
    racket = options.racket_of(args, rec)
    # multipliers fitted through another racket's modes would mean nothing
    check_model_racket(model, racket, model_path, purpose="the strokes are fitted for",
                       detail=f" (of {strokes_path.name}: {rec.racket_id!r})",
                       hint="give the model of that racket, or --racket / --racket-file for "
                            "another")
    strokes = extract_strokes(rec)
    provenance = {
        "tool": f"wristshock {__version__}",
        "command": "fit-damping",
        "strokes": {"path": str(strokes_path), "sha256": sha256_file(strokes_path)},
        "model": {"path": str(model_path), "sha256": sha256_file(model_path)},
        "racket": racket.racket_id,
        "racket_file": None if args.racket_file is None else str(args.racket_file),
    }
    fit = MultiplierFit(fit_options).fit(strokes, predict.Predictor(racket, model, method=args.method),
                                     provenance=provenance,
                                     progress=not args.no_progress)
    fit.to_json(args.output)
    print(summary(fit))
    print(f"wrote {args.output}")
    return 0


def summary(fit) -> str:
    """A few lines on the fit, for the terminal.

    Parameters
    ----------
    fit : predict.validation.FitResult
        The fit (:meth:`predict.validation.MultiplierFit.fit`).

    Returns
    -------
    str
        The multipliers, the arm mass (kg), the wrist gain and the wrist phase (degrees),
        each with its 95 % interval (``fixed`` where it has none), the frequency scale, the
        strokes used and rejected, how the intervals were made, the mean NRMSE of the grip
        and the wrist fitted and at the default knobs, and one line a hand-arm model; the
        lines joined by newlines, without a final one.
    """
    def ci(estimate):
        values = estimate.ci95
        return "fixed" if values is None else f"95 % {values[0]:.3g} to {values[1]:.3g}"

    rejected = ", ".join(f"{k} {v}" for k, v in fit.rejected_by_reason.items()) or "none"
    nrmse = fit.nrmse
    lines = [
        f"{fit.racket} ({fit.method}, {fit.options.objective} objective): "
        f"hand-held multiplier {fit.hand_multiplier.value:.3g} ({ci(fit.hand_multiplier)}), "
        f"wrist multiplier {fit.wrist_multiplier.value:.3g} ({ci(fit.wrist_multiplier)})",
        f"  arm mass {fit.arm_mass_kg.value:.3g} kg ({ci(fit.arm_mass_kg)}), wrist gain "
        f"{fit.wrist_gain.value:.3g} ({ci(fit.wrist_gain)}), wrist phase "
        f"{fit.wrist_phase_deg.value:.1f} deg ({ci(fit.wrist_phase_deg)}), frequency scale "
        f"{fit.frequency_scale.value:.4f}",
        f"  strokes: {fit.n_used} used, {fit.n_rejected} rejected ({rejected})",
        f"  95 % intervals: {fit.settings.get('ci_method', '')}",
        f"  mean NRMSE grip {nrmse['fitted']['grip']:.3f} (default "
        f"{nrmse['default']['grip']:.3f}), wrist {nrmse['fitted']['wrist']:.3f} "
        f"(default {nrmse['default']['wrist']:.3f}); wrist in the fit's band and window "
        f"{nrmse['fitted']['wrist_band']:.3f} (default {nrmse['default']['wrist_band']:.3f})",
    ]
    for name, model in (fit.hand_arm.models.items() if fit.hand_arm is not None else ()):
        upper = model.poles_rad_s.imag >= 0
        poles = ", ".join(f"{f:.0f} Hz zeta {z:.2f}" for f, z in
                          sorted(zip(model.f_hz[upper], model.zeta[upper])))
        lines.append(f"  hand-arm transmission to the {name}: {model.n_poles} poles ({poles}); "
                     f"NRMSE on these strokes {model.quality['nrmse_training_median']:.3f}")
    return "\n".join(lines)


# ---------------------------------------------------------------------- report and demo
def _pipeline_options() -> list[argparse.ArgumentParser]:
    """The knobs of ``wristshock.pipeline.Settings`` that a user may want to change."""
    speed = _parser()
    speed.add_argument("--speed", type=options.speed(),
                       default=options.settings_default("speed_m_s"),
                       metavar="V", help="impact speed of the sweep and the along-the-face "
                                         "figures, m/s (default %(default)s, the paper's)")
    return [options.identification(),
            options.method(default=defaults.FIT_METHOD, modal=True,
                           what="the predictor method whose fit is written and swept (every "
                                "method is fitted and compared; the held-out validation also "
                                "scores handarm, the convolution fit with its hand-arm models, "
                                "and the verdict names the method that validates best)"),
            options.arm_mass(), options.fit_switches(), speed, options.bootstrap(),
            options.jobs("parallel processes: the rackets, or one racket's validation folds "
                         "(default: one a racket, at most one a core; a single racket's folds "
                         "one a core)"),
            options.progress()]


def _parser() -> argparse.ArgumentParser:
    return argparse.ArgumentParser(add_help=False)


def _settings(args):
    from predict import Knobs
    from predict.validation import FitOptions, ValidationOptions
    from wristshock.pipeline import Settings

    # the options' rules were checked before the command ran (wristshock.cli.check_values);
    # one seed for the fit's bootstrap and the validation's folds
    fit = FitOptions(start=Knobs(arm_mass_kg=args.arm_mass_kg),
                     fit_wrist_gain=args.fit_wrist_gain, fit_frequency=args.fit_frequency,
                     n_boot=args.n_boot, seed=args.seed)
    return Settings(band_hz=tuple(args.band) if args.band else None, max_order=args.max_order,
                    fit_method=args.method, fit=fit, validation=ValidationOptions(seed=args.seed),
                    speed_m_s=args.speed, jobs=args.jobs)


def register_report(subparsers) -> argparse.ArgumentParser:
    """``wristshock report --hammer H.mcap --strokes S.mcap [...] -o REPORT.html``.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``wristshock`` parser's subcommands.

    Returns
    -------
    argparse.ArgumentParser
        The ``report`` parser; it runs :func:`run_report`.
    """
    parser = subparsers.add_parser(
        "report",
        help="write the validation report (one self-contained HTML file)",
        parents=[options.output("REPORT.html", "where to write the report"),
                 options.player_file(what="every racket predicted by this player (its sweeps, "
                                          "face maps and sweet spots; with strokes, it scores "
                                          "them without fitting and is the default method)"),
                 *_pipeline_options()],
        description=(
            "Identify each hammer test, fit the damping multipliers to its strokes, validate "
            "every method on held-out strokes (as wristshock validate does), sweep the "
            "face, and write one self-contained HTML validation report (figures embedded, "
            "nothing fetched from elsewhere). Give --hammer and --strokes once per racket, in "
            "the same order; --racket names each pair when the recordings do not. With two "
            "rackets or more with strokes, each racket is also scored by the player fitted on "
            "the others' strokes (as wristshock validate --leave-racket-out does), and the "
            "sweeps, face maps and sweet spots come from that player; --player gives one for "
            "every racket instead."
        ),
    )
    parser.add_argument("--hammer", action="append", required=True, metavar="H.mcap",
                        type=options.input_file(),
                        help="a hammer-test recording (repeat for more rackets)")
    parser.add_argument("--strokes", action="append", default=[], metavar="S.mcap",
                        type=options.input_file(),
                        help="the strokes recording of the same racket (repeat, same order)")
    parser.add_argument("--racket", action="append", default=[], metavar="ID",
                        help="racket id of each pair (default: the recording's racket)")
    parser.add_argument("--racket-file", action="append", default=[], metavar="R.toml",
                        type=options.input_file(none="-"),
                        help="the racket's properties of each pair (TOML; '-' for a pair whose "
                             "racket is in the catalogue or in its recordings' racket record; "
                             "default: the catalogue, else the hammer test's or the strokes' "
                             "racket record)")
    parser.add_argument("--outputs", metavar="DIR", default=None,
                        type=options.output_file(folder=True, writes=PAIR_OUTPUTS),
                        help="also write DIR/<racket>/model.json, fit.json, validation.json "
                             "and sweep.csv, and with the leave-one-racket-out "
                             "DIR/validation_racket_out.json and DIR/player.json")
    parser.add_argument("--validation", action="append", default=[], metavar="VALIDATION.json",
                        type=options.input_file(),
                        help="the held-out validation of each --strokes (wristshock validate's "
                             "output, same order) to report instead of running it")
    parser.add_argument("--no-validation", action="store_true",
                        help="skip the held-out validation (every figure is then in-sample)")
    parser.add_argument("--no-leave-racket-out", action="store_true",
                        help="with two rackets or more with strokes, skip the validation "
                             "that scores each racket by the player fitted on the others "
                             "(the sweeps then come from each racket's own fit)")
    parser.set_defaults(func=run_report)
    return parser


def run_report(args) -> int:
    """Run ``wristshock report``: analyse each ``--hammer``/``--strokes`` pair
    (:func:`wristshock.pipeline.analyse_many`), write the ``--outputs`` when asked and the
    HTML report to ``--output``, and print where it is.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    int
        The exit status, 0; a failure is raised.

    Raises
    ------
    ValueError
        Counts of ``--strokes``, ``--racket``, ``--racket-file`` or ``--validation`` that do
        not match, ``--validation`` with ``--no-validation``, or an error of the pipeline.
    FileNotFoundError
        A recording or a ``--validation`` file that does not exist.
    """
    import shlex

    from wristshock import pipeline, report

    hammers = [Path(p) for p in args.hammer]
    strokes = [Path(p) for p in args.strokes]
    if strokes and len(strokes) != len(hammers):
        raise ValueError(f"give one --strokes per --hammer (or none): got {len(hammers)} "
                         f"--hammer and {len(strokes)} --strokes")
    if args.racket and len(args.racket) != len(hammers):
        raise ValueError(f"give one --racket per --hammer (or none): got {len(hammers)} "
                         f"--hammer and {len(args.racket)} --racket")
    given = [Path(p) for p in args.validation]
    if given and len(given) != len(strokes):
        raise ValueError(f"give one --validation per --strokes (or none): got {len(strokes)} "
                         f"--strokes and {len(given)} --validation")
    if given and args.no_validation:
        raise ValueError("--validation and --no-validation exclude each other")
    for path in hammers + strokes:
        if not path.is_file():
            raise FileNotFoundError(f"recording {path} does not exist")
    for path in given:
        if not path.is_file():
            raise FileNotFoundError(f"--validation {path} does not exist")
    output = Path(args.output)
    if args.racket_file and len(args.racket_file) != len(hammers):
        raise ValueError(f"give one --racket-file per --hammer (or none; '-' for a pair that "
                         f"needs none): got {len(hammers)} --hammer and {len(args.racket_file)} "
                         "--racket-file")
    import predict

    if args.player is not None:
        from wristshock.commands_player import load_player

        load_player(args.player)  # a PLAYER.json of another format is refused before any work
    settings = replace(_settings(args), validate=not args.no_validation,
                       leave_racket_out=not args.no_leave_racket_out,
                       player=None if args.player is None else str(args.player))
    racket_ids = args.racket or [None] * len(hammers)
    # every pair's racket now (the recordings' index only), not after an identification; a
    # catalogue racket goes by its id, a described one with its properties
    jobs = []
    for i, h in enumerate(hammers):
        s = strokes[i] if strokes else None
        racket = _pair_racket(racket_ids[i], h, s,
                              args.racket_file[i] if args.racket_file else None)
        in_catalogue = predict.CATALOG.get(racket.racket_id) is racket
        jobs.append(pipeline.RacketJob(racket_ids[i], h, s) if in_catalogue else
                    pipeline.RacketJob(racket.racket_id, h, s, racket))
    if given:
        # the VALIDATION.json of each pair
        jobs = [replace(job, validation=v) for job, v in zip(jobs, given)]
    analyses = pipeline.analyse_many(jobs, settings, progress=not args.no_progress)
    if args.outputs:
        for analysis in analyses:
            pipeline.write_outputs(analysis, Path(args.outputs) / analysis.racket)
        pipeline.write_run_outputs(analyses, Path(args.outputs))
    command = "wristshock " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[1:] else None
    doc = pipeline.build_report(analyses, settings, command=command)
    path = report.write_html(doc, output)
    print(f"wrote {path}")
    return 0


def _pair_racket(racket_id, hammer: Path, strokes: Path | None, racket_file):
    """The racket of a ``--hammer``/``--strokes`` pair: its ``--racket-file``, else the
    catalogue's, else the racket record of either recording (the error names both)."""
    import predict
    import recordings
    from predict.catalog import racket_of_recordings

    if racket_file not in (None, "-"):  # '-' from the command line is None already
        racket = predict.Racket.from_toml(racket_file)
        if racket_id is not None and racket_id.upper() != racket.racket_id.upper():
            raise ValueError(f"--racket {racket_id!r} differs from the racket_id "
                             f"{racket.racket_id!r} of --racket-file {racket_file}")
        return racket
    if racket_id is not None and racket_id.upper() in {k.upper() for k in predict.CATALOG}:
        return predict.Racket.from_catalog(racket_id)
    hammer_rec = recordings.read(hammer)
    strokes_rec = recordings.read(strokes) if strokes is not None else None
    try:
        return racket_of_recordings(racket_id or hammer_rec.racket_id, [hammer_rec, strokes_rec])
    except predict.RacketError as exc:
        message = str(exc)
        if racket_id is not None and message.startswith("racket "):
            message = "--" + message  # the id the user gave: "--racket 'X' is not in ..."
        raise predict.RacketError(message) from None


def register_demo(subparsers) -> argparse.ArgumentParser:
    """``wristshock demo [-o out]``.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``wristshock`` parser's subcommands.

    Returns
    -------
    argparse.ArgumentParser
        The ``demo`` parser; it runs :func:`run_demo`.
    """
    parser = subparsers.add_parser(
        "demo",
        help="run everything on the sample recordings and write out/report.html",
        parents=[options.output("OUT", "output directory", required=False, default="out",
                                folder=True, writes=("report.html", *DEMO_OUTPUTS)),
                 options.jobs(), options.progress()],
        description=(
            "Run the whole pipeline (recordings -> ident -> fit -> predict -> report) on the "
            "sample recordings of IS-10, TSL and EOS120A shipped with the package, and the "
            "validation that scores each racket by the player fitted on the others. Writes "
            "OUT/report.html, per racket OUT/<racket>/model.json, fit.json, validation.json, "
            "sweep.csv, and OUT/validation_racket_out.json and OUT/player.json."
        ),
    )
    parser.add_argument("--samples", default=None, metavar="DIR",
                        type=options.input_file(reads=("*.mcap",)),
                        help="directory of the sample recordings (default: the package's)")
    parser.set_defaults(func=run_demo)
    return parser


def run_demo(args) -> int:
    """Run ``wristshock demo`` (:func:`wristshock.demo.run_demo`) and print the files written,
    the time it took and where the report is.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    int
        The exit status, 0; a failure is raised.
    """
    from wristshock import demo, pipeline

    result = demo.run_demo(args.output, samples_dir=args.samples,
                           settings=pipeline.Settings(jobs=args.jobs),
                           progress=not args.no_progress)
    for racket, files in result.outputs.items():
        print(f"{racket}: " + ", ".join(str(p) for p in files.values()))
    if result.run_outputs:
        print("all rackets: " + ", ".join(str(p) for p in result.run_outputs.values()))
    print(f"demo took {result.timings_s['total']:.0f} s")
    print(f"report: {result.report.resolve()}")
    return 0
