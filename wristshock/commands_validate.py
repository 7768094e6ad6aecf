"""Subcommands of `wristshock` (group: validate). Filled in by the validate work."""

from __future__ import annotations


def register(subparsers) -> None:
    """Add this group's subcommands to the `wristshock` parser."""
