"""The ``wristshock`` command line.

Each group of subcommands lives in its own module (``commands_*.py``) with a
``register(subparsers)`` function that adds its parsers and sets ``func`` on them; ``func``
takes the parsed arguments and returns the exit status.

Errors reach the user as one line on stderr: bad input (any ``ValueError``, which every
project error subclasses, or a missing file) exits 2; a check that failed returns 1 from its
command. A traceback is a bug.
"""

from __future__ import annotations

import argparse
import sys

from wristshock import __version__, commands_ident, commands_predict, commands_recordings
from wristshock import commands_validate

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
    for module in (commands_recordings, commands_ident, commands_predict, commands_validate):
        module.register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        status = args.func(args)
    except (ValueError, FileNotFoundError, IsADirectoryError, PermissionError) as exc:
        print(f"wristshock {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"wristshock {args.command}: interrupted", file=sys.stderr)
        return 130
    return EXIT_OK if status is None else int(status)


if __name__ == "__main__":
    sys.exit(main())
