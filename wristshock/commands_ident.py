"""Subcommands of `wristshock` (group: ident). Filled in by the ident work."""

from __future__ import annotations


def register(subparsers) -> None:
    """Add this group's subcommands to the `wristshock` parser."""
