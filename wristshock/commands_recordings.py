"""Subcommands of `wristshock` (group: recordings). Filled in by the recordings work."""

from __future__ import annotations


def register(subparsers) -> None:
    """Add this group's subcommands to the `wristshock` parser."""
