"""The shared options of the commands: spelled once, defaults from one home, --help everywhere."""

from __future__ import annotations

import argparse

import pytest

import predict
from predict import defaults
from wristshock import cli, pipeline

LONG_COMMANDS = (["ident"], ["sweep"], ["fit-damping"], ["report"], ["demo"])


def _subcommands(parser: argparse.ArgumentParser, prefix=()) -> list[list[str]]:
    """Every command path of the parser (``["recordings", "info"]``, ``["predict"]`` ...)."""
    out = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                nested = _subcommands(sub, (*prefix, name))
                out.extend(nested or [[*prefix, name]])
    return out


COMMANDS = _subcommands(cli.build_parser())


def _help(argv: list[str], capsys) -> str:
    with pytest.raises(SystemExit) as exit_info:
        cli.main([*argv, "--help"])
    assert exit_info.value.code == 0, (argv, exit_info.value.code)
    return " ".join(capsys.readouterr().out.split())


def test_every_command_is_found():
    names = {" ".join(c) for c in COMMANDS}
    for expected in ("recordings info", "recordings check", "recordings salvage",
                     "recordings import", "ident", "predict", "sweep", "fit-damping", "report",
                     "demo"):
        assert expected in names, sorted(names)


@pytest.mark.parametrize("argv", COMMANDS, ids=" ".join)
def test_help_works_everywhere(argv, capsys):
    assert f"usage: wristshock {' '.join(argv)}" in _help(argv, capsys)


@pytest.mark.parametrize("argv", LONG_COMMANDS, ids=" ".join)
def test_long_commands_can_be_quiet(argv, capsys):
    assert "--no-progress no progress bar on stderr" in _help(argv, capsys)


def test_the_predictors_defaults_are_read_from_predict_defaults(capsys):
    text = _help(["predict"], capsys)
    for words in (f"(default {defaults.ARM_MASS_KG}; 0 = free racket)",
                  f"hand-held damping / modal-test damping (default {defaults.HAND_MULTIPLIER})",
                  f"wrist damping / grip damping (default {defaults.WRIST_MULTIPLIER})",
                  f"default: {defaults.PREDICT_METHOD} with a --fit",
                  f"else {defaults.MODAL_METHOD}", f"(default {defaults.FS_HZ})",
                  f"(default: {defaults.N_SAMPLES} at"):
        assert words in " ".join(text.split()), (words, text)
    args = cli.build_parser().parse_args(["sweep", "--model", "m.json", "--speed", "30",
                                          "-o", "s.csv"])
    # the method and the window: None, for the predictor to choose by what it is given
    assert (args.arm_mass_kg, args.hand_multiplier, args.wrist_multiplier, args.method,
            args.fs_hz, args.n_samples) == (
        defaults.ARM_MASS_KG, defaults.HAND_MULTIPLIER, defaults.WRIST_MULTIPLIER,
        None, defaults.FS_HZ, None), args


def test_a_default_changed_in_its_home_changes_every_command(monkeypatch):
    monkeypatch.setattr(defaults, "HAND_MULTIPLIER", 7.25)
    monkeypatch.setattr(defaults, "FIT_METHOD", "kawazoe")
    parser = cli.build_parser()
    predict_args = parser.parse_args(["predict", "--model", "m.json", "--speed", "30",
                                      "--x-mm", "500", "-o", "w.csv"])
    fit_args = parser.parse_args(["fit-damping", "S.mcap", "--model", "m.json", "-o", "f.json"])
    report_args = parser.parse_args(["report", "--hammer", "H.mcap", "-o", "r.html"])
    assert predict_args.hand_multiplier == 7.25, predict_args
    assert fit_args.method == "kawazoe" and report_args.method == "kawazoe", (fit_args, report_args)


def test_the_fit_and_report_share_the_fits_defaults():
    """The pipeline's settings compose the fit's and the validation's options, so their
    defaults have one home; the command line's defaults give exactly those settings."""
    from predict.validation import FitOptions, ValidationOptions
    from wristshock.commands_validate import _settings

    settings = pipeline.Settings()
    assert settings.fit == FitOptions() and settings.validation == ValidationOptions(), settings
    assert settings.fit.start == predict.Knobs(), settings.fit.start
    parser = cli.build_parser()
    fit_args = parser.parse_args(["fit-damping", "S.mcap", "--model", "m.json", "-o", "f.json"])
    report_args = parser.parse_args(["report", "--hammer", "H.mcap", "-o", "r.html"])
    assert _settings(report_args) == settings, (_settings(report_args), settings)
    fit = settings.fit
    assert (fit_args.n_boot, fit_args.seed, fit_args.fit_wrist_gain, fit_args.fit_frequency,
            fit_args.arm_mass_kg, fit_args.method, fit_args.objective) == (
        fit.n_boot, fit.seed, fit.fit_wrist_gain, fit.fit_frequency, fit.start.arm_mass_kg,
        settings.fit_method, fit.objective), fit_args
    assert settings.methods == defaults.MODAL_METHODS, settings
    # a seed given once seeds the fit's bootstrap and the validation's folds
    seeded = _settings(parser.parse_args(["report", "--hammer", "H.mcap", "-o", "r.html",
                                          "--seed", "7"]))
    assert (seeded.fit.seed, seeded.validation.seed) == (7, 7), seeded


# ------------------------------------------------ every numeric option's rule, by its name
def _leaves(parser, prefix=()):
    out = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                out.extend(_leaves(sub, (*prefix, name)) or [((*prefix, name), sub)])
    return out


def _breaking(rule) -> list[str]:
    """Values that break ``rule`` (an ``options.Number``)."""
    if rule.rising:
        return ["2", "1"]
    if rule.low is not None:
        return [str(rule.kind(rule.low) if rule.low_open else rule.kind(rule.low) - 1)]
    if rule.high is not None:
        return [str(rule.kind(rule.high) + 1)]
    return ["nan"]


def _numbers():
    from wristshock import options

    return [pytest.param(path, action, id=f"{' '.join(path)} {action.option_strings[0]}")
            for path, sub in _leaves(cli.build_parser()) for action in sub._actions
            if isinstance(action.type, options.Number)]


@pytest.mark.parametrize("path, action", _numbers())
def test_every_numeric_rule_is_said_with_the_options_name(path, action, tmp_path):
    """A value that breaks an option's rule is refused before the command runs, by the flag
    the user typed (``--n-boot``), the rule and the value; never the library's name
    (``n_boot``)."""
    from wristshock import options

    parser = cli.build_parser()
    sub = dict(_leaves(parser))[path]
    argv = [*path]
    for other in sub._actions:   # the command's required arguments, any value
        if other.required and other is not action:
            value = (sorted(other.choices)[0] if other.choices else
                     str(tmp_path / "f") if isinstance(other.type, options.FileOption) else "30")
            argv += [other.option_strings[0]] if other.option_strings else []
            argv += [value] * (other.nargs if isinstance(other.nargs, int) else 1)
    bad = _breaking(action.type)
    argv += [action.option_strings[0], *bad]
    with pytest.raises(ValueError) as info:
        cli.check_values(parser, parser.parse_args(argv))
    message = str(info.value)
    assert message.startswith(f"{action.option_strings[0]} must "), message
    assert f"got {' '.join(f'{action.type(v):g}' for v in bad)}" in message, message
    assert "_" not in message.split(" got ")[0], message


def test_the_arm_mass_is_one_rule_everywhere(capsys):
    """0 is the free racket for every command that takes --arm-mass-kg; below 0 is refused by
    the flag's name; --help says so everywhere."""
    from wristshock import options

    parser = cli.build_parser()
    for argv in (["predict", "--model", "m.json", "--speed", "30", "--x-mm", "500", "-o", "w"],
                 ["sweep", "--model", "m.json", "--speed", "30", "-o", "s"],
                 ["fit-damping", "S.mcap", "--model", "m.json", "-o", "f.json"],
                 ["report", "--hammer", "H.mcap", "-o", "r.html"]):
        cli.check_values(parser, parser.parse_args([*argv, "--arm-mass-kg", "0"]))
        with pytest.raises(ValueError, match=r"^--arm-mass-kg must be a finite number >= 0 kg "
                                             r"\(0 = free racket\), got -1$"):
            cli.check_values(parser, parser.parse_args([*argv, "--arm-mass-kg", "-1"]))
        assert "0 = free racket" in _help(argv[:1], capsys), argv
    from predict import Knobs
    from predict.validation import FitOptions

    assert FitOptions(start=Knobs(arm_mass_kg=0.0)).start.arm_mass_kg == 0.0  # a free racket too
    assert isinstance(next(a for a in dict(_leaves(parser))[("fit-damping",)]._actions
                           if "--arm-mass-kg" in a.option_strings).type, options.Number)


def test_synth_seed_is_refused_by_its_name(tmp_path, capsys):
    assert cli.main(["recordings", "synth", "--racket", "TSL", "--kind", "strokes",
                     "-o", str(tmp_path / "s.mcap"), "--seed", "-1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["wristshock recordings synth: error: --seed must be an integer >= 0, got -1"]


@pytest.mark.parametrize("argv, words", [
    (["predict"], "--y-mm Y_MM impact location across the face (mm; default 0.0)"),
    (["recordings", "synth"], "--kind {hammer_test,strokes} what to simulate (required, "
                              "unless --all)"),
    (["recordings", "synth"], "--racket {EOS120A,IS-10,TSL} catalogue racket (this or "
                              "--racket-file is required, unless --all)"),
    (["report"], "the held-out validation also scores handarm, the convolution fit with its "
                 "hand-arm models, and the verdict names the method that validates best"),
    (["demo"], "OUT/<racket>/model.json, fit.json, validation.json, sweep.csv"),
    (["fit-damping"], "bootstrap replicates over strokes, 20 or more (default 400)"),
])
def test_help_says_what_is_used(argv, words, capsys):
    assert words in _help(argv, capsys)


def _parsers(parser, prog=""):
    """Every parser of the command line with its program name."""
    import argparse

    yield parser.prog, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in dict.fromkeys(action.choices.values()):
                yield from _parsers(sub)


def test_no_help_text_shows_rest_markup(monkeypatch):
    """``--help`` is read in a terminal: no double backquotes or :func: roles in it."""
    from wristshock.cli import build_parser

    monkeypatch.setenv("COLUMNS", "100")
    marked = {prog: [line for line in p.format_help().splitlines()
                     if "``" in line or ":func:`" in line or ":mod:`" in line]
              for prog, p in _parsers(build_parser())}
    marked = {k: v for k, v in marked.items() if v}
    assert marked == {}, marked
