"""Sphinx helpers of the wristshock docs, kept small and in one place.

- ``.. package-names:: PACKAGE``: an autosummary table of the names a package exports
  (its ``__all__``), each linked to where it is documented, the module that defines it; the
  list comes from the code, so it cannot go stale.
- ``.. cli-help:: recordings import``: the ``--help`` text of a subcommand, from the parser
  itself (``wristshock.cli.build_parser``), as a literal block.
- the API pages document, in each module, the public names the module defines (not those it
  imports): ``api_names`` (docs/_ext/api_names.py, which needs no Sphinx) says which, for the
  reference and for its test.
"""

from __future__ import annotations

import argparse
import importlib
import os

from api_names import PACKAGES, api_names, home_of, public_names  # noqa: F401 (conf.py's)
from docutils import nodes
from docutils.parsers.rst import Directive
from docutils.statemachine import StringList
from sphinx.ext.autosummary import Autosummary


class PackageNames(Autosummary):
    """``.. package-names:: PACKAGE``: the package's ``__all__``, linked to its homes."""

    required_arguments = 1
    optional_arguments = 0
    has_content = False
    option_spec = {}

    def run(self):
        package = self.arguments[0]
        pkg = importlib.import_module(package)
        names = list(getattr(pkg, "__all__", []))
        self.arguments = []
        self.options = {"nosignatures": True}
        self.content = StringList([f"~{home_of(package, n)}.{n}" for n in names],
                                  source=f"package-names {package}")
        return super().run()


class CliHelp(Directive):
    """``.. cli-help:: SUBCOMMAND...``: the parser's own help text of that subcommand."""

    required_arguments = 0
    optional_arguments = 3
    has_content = False

    def run(self):
        os.environ["COLUMNS"] = "96"
        from wristshock.cli import build_parser

        parser = build_parser()
        for word in self.arguments:
            parser = _subparser(parser, word)
        text = parser.format_help().rstrip()
        block = nodes.literal_block(text, text)
        block["language"] = "text"
        return [block]


def _subparser(parser: argparse.ArgumentParser, word: str) -> argparse.ArgumentParser:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction) and word in action.choices:
            return action.choices[word]
    raise ValueError(f"cli-help: {parser.prog} has no subcommand {word!r}")


def setup(app):
    app.add_directive("package-names", PackageNames)
    app.add_directive("cli-help", CliHelp)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}


