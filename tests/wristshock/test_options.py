"""The shared options of the commands: spelled once, defaults from one home, --help everywhere."""

from __future__ import annotations

import argparse

import pytest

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
    from predict.validation import FitOptions

    fit = FitOptions()
    settings = pipeline.Settings()
    assert (settings.n_boot, settings.seed, settings.fit_wrist_gain, settings.fit_frequency,
            settings.fit_arm_mass) == (fit.n_boot, fit.seed, fit.fit_wrist_gain,
                                       fit.fit_frequency, fit.fit_arm_mass), (settings, fit)
    parser = cli.build_parser()
    fit_args = parser.parse_args(["fit-damping", "S.mcap", "--model", "m.json", "-o", "f.json"])
    report_args = parser.parse_args(["report", "--hammer", "H.mcap", "-o", "r.html"])
    for args in (fit_args, report_args):
        assert (args.n_boot, args.seed, args.fit_wrist_gain, args.fit_frequency,
                args.arm_mass_kg, args.method) == (
            settings.n_boot, settings.seed, settings.fit_wrist_gain, settings.fit_frequency,
            settings.arm_mass_kg, settings.fit_method), args
    assert report_args.speed == settings.speed_m_s, report_args
    assert fit_args.objective == fit.objective, fit_args
    assert (settings.hand_multiplier, settings.wrist_multiplier, settings.methods) == (
        defaults.HAND_MULTIPLIER, defaults.WRIST_MULTIPLIER, defaults.MODAL_METHODS), settings
