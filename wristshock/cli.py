"""The ``wristshock`` command line.

Each group of subcommands lives in its own module (``commands_*.py``) with a
``register(subparsers)`` function that adds its parsers and sets ``func`` on them; ``func``
takes the parsed arguments and returns the exit status.

Errors reach the user as one line on stderr: bad input (any ``ValueError``, which every
project error subclasses, or an ``OSError`` such as a missing file or a read-only folder)
exits 2; a check that failed returns 1 from its command. Warnings are one line each,
``wristshock <command>: warning: ...``. A traceback is a bug.

Before a command runs, :func:`check_values` checks its numeric options (declared with the
type ``wristshock.options.Number``, which carries the rule), and :func:`check_files` its file
options (``InputFile`` and ``OutputFile``): every output can be written, and none is one of the
command's inputs. The errors name the option as the user spells it.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings

from ident.roots import method_for_this_run as roots_method_for_this_run
from wristshock import (
    __version__,
    commands_ident,
    commands_player,
    commands_predict,
    commands_racket,
    commands_recordings,
    commands_validate,
    options,
)

EXIT_OK = 0
EXIT_CHECK_FAILED = 1
EXIT_BAD_INPUT = 2

def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="wristshock",
        description=(
            "Predict the shock a tennis racket sends into the wrist, from hammer-test "
            "modal models, and check it against measured strokes."
        ),
    )
    parser.add_argument("--version", action="version", version=f"wristshock {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    subparsers.required = True
    for module in (commands_recordings, commands_ident, commands_predict, commands_validate,
                   commands_player, commands_racket):
        module.register(subparsers)
    return parser


def _command_name(args: argparse.Namespace) -> str:
    sub = (getattr(args, "recordings_command", None) or getattr(args, "racket_command", None)
           or getattr(args, "player_command", None))
    return f"{args.command} {sub}" if sub else str(args.command)


def check_files(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Check the command's file options before it runs.

    Before the command runs, for every file option of it (``options.file_options``: the
    options whose type is an ``options.InputFile`` or ``options.OutputFile``): every output
    can be written there (``outputs.check_output_file`` / ``check_output_dir``: the folder
    exists or can be made, and a file can be created in it), and no output is one of the
    inputs, the same file by another name (a symbolic or a hard link) included.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The ``wristshock`` parser that parsed ``args`` (its actions give the option types).
    args : argparse.Namespace
        The parsed options.

    Raises
    ------
    ValueError
        An output is one of the inputs (the message names both options).
    OSError
        An output cannot be written (``IsADirectoryError``, ``NotADirectoryError`` or
        ``PermissionError``, whose ``filename`` is the output).
    """
    from wristshock.outputs import check_output_dir, check_output_file

    given = list(options.file_options(parser, args))
    inputs = [(option, path) for option, kind, value in given
              if isinstance(kind, options.InputFile) for path in kind.paths(value)]
    for option, kind, value in given:
        if not isinstance(kind, options.OutputFile):
            continue
        if kind.is_folder(args):
            check_output_dir(value, option)
        for path in kind.files(value, args):
            if not kind.is_folder(args):
                check_output_file(path, option)
            if not path.exists():
                continue
            for input_option, input_path in inputs:
                if os.path.samefile(path, input_path):
                    link = os.path.abspath(path) != os.path.abspath(input_path)
                    raise ValueError(
                        f"{option} {value}" + (f" would write {path}, which" if path != value
                                               else "")
                        + f" is the input {input_option} {input_path}"
                        + (" (the same file by a link)" if link else "")
                        + "; give the output another name; nothing was done")


def check_values(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Check the command's numeric options before it runs.

    Before the command runs, every numeric option with a rule (``options.Number``) follows
    it; the error names the option, the rule and the value.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The ``wristshock`` parser that parsed ``args`` (its actions give the option types).
    args : argparse.Namespace
        The parsed options.

    Raises
    ------
    ValueError
        A value breaks its option's rule.
    """
    for option, kind, value in options.number_options(parser, args):
        problem = kind.problem(value)
        if problem is not None:
            raise ValueError(f"{option} {problem}")


def _describe_os_error(exc: OSError) -> str:
    if exc.filename is None:
        return str(exc)
    where = f"{exc.filename}" + (f" -> {exc.filename2}" if exc.filename2 else "")
    return f"{where}: {exc.strerror or exc}"


def main(argv: list[str] | None = None) -> int:
    """Run one ``wristshock`` command, its errors turned into a line on stderr.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program's name; None: ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status: the command's (0 when it returns None, 1 when a check failed), 2
        after a ``ValueError`` or ``OSError`` (bad input), 130 when interrupted. ``--help``,
        ``--version`` and argparse's own usage errors exit through ``SystemExit`` instead.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    name = _command_name(args)

    def show_warning(message, category, filename, lineno, file=None, line=None):
        print(f"wristshock {name}: warning: {message}", file=sys.stderr)

    previous = warnings.showwarning
    warnings.showwarning = show_warning
    try:
        check_values(parser, args)
        check_files(parser, args)
        # one command, one process: the compiled root finder would cost numba's import and
        # load (about a second, and a compilation on a fresh installation) to save
        # milliseconds; LAPACK's polished roots are the same numbers (ident.roots)
        with roots_method_for_this_run("lapack"):
            status = args.func(args)
    except ValueError as exc:
        print(f"wristshock {name}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:
        print(f"wristshock {name}: error: {_describe_os_error(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"wristshock {name}: interrupted", file=sys.stderr)
        return 130
    finally:
        warnings.showwarning = previous
    return EXIT_OK if status is None else int(status)


if __name__ == "__main__":
    sys.exit(main())
